"""The ways a kart file gives a tyre stiffness: the axle, one tyre, or a Magic Formula tyre.

The model takes axle stiffnesses (docs/model.md, "Units people use": an axle's
stiffness is twice a tyre's). A kart file gives each of the three exactly
once, in one of three ways, as G is placed in one of three:

- the axle key (``front_cornering_stiffness``),
- the tyre key, half the axle (``front_tyre_cornering_stiffness``),
- a tyre block of Magic Formula coefficients (``front_tyre: {pKy1: …}``),
  linearised at the tyre's static load: the axle's share of the weight
  (``m g b / l`` front, ``m g a / l`` rear, standard gravity), halved.

The linearisations are :mod:`kartcli.dynamics.tyres`'s. A block's stiffness follows
the kart's mass and G: ``--set mass=…`` and ``sweep --vary mass=…`` move the
loads and so the stiffnesses; ``sensitivity`` differentiates with the axle
stiffnesses held, as it does for every parameter.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, NamedTuple

from kartcli.errors import InputError, printable
from kartcli.inputs.keys import KEYS
from kartcli.inputs.units import STANDARD_GRAVITY, UnitError, parse_quantity

if TYPE_CHECKING:
    from kartcli.dynamics import ArrayLike

__all__ = [
    "BLOCKS",
    "GRAVITY",
    "NAMES",
    "PER_TYRE",
    "STIFFNESS_KEYS",
    "TYRE_KEY",
    "WAYS",
    "TyreBlock",
    "TyreStiffness",
    "parse_block",
    "without_other_ways",
]

#: The model's three axle stiffnesses: the keys a tyre block can give.
STIFFNESS_KEYS = tuple(key for key, spec in KEYS.items() if spec.tyre_block is not None)

#: Each one-tyre key and the axle key it is half of.
PER_TYRE = {key: spec.half_of for key, spec in KEYS.items() if spec.half_of is not None}
#: The one-tyre key of each axle key.
TYRE_KEY = {axle: tyre for tyre, axle in PER_TYRE.items()}

#: Each tyre block and the axle stiffnesses it can give.
BLOCKS = {
    block: tuple(axle for axle in STIFFNESS_KEYS if KEYS[axle].tyre_block == block)
    for block in dict.fromkeys(KEYS[axle].tyre_block or "" for axle in STIFFNESS_KEYS)
}

#: The ways of giving each axle stiffness; a kart gives exactly one.
WAYS = {axle: (axle, TYRE_KEY[axle], KEYS[axle].tyre_block or "") for axle in STIFFNESS_KEYS}

#: Each axle stiffness as messages name it: "the front cornering stiffness (C1)".
NAMES = {axle: f"the {axle.replace('_', ' ')} ({KEYS[axle].symbol})" for axle in STIFFNESS_KEYS}

#: Gravity for the static loads of a tyre block, m/s².
GRAVITY = STANDARD_GRAVITY

#: The Magic Formula coefficients of a tyre's stiffness of each kind.
_COEFFICIENTS = {
    "cornering stiffness": ("pKy1", "pKy2", "pKy4"),
    "slip stiffness": ("pKx1", "pKx2", "pKx3"),
}

#: What each axle stiffness is, in words: its dimension.
WHAT = {axle: KEYS[axle].dimension or "" for axle in STIFFNESS_KEYS}

#: The coefficients of each stiffness, in a block.
COEFFICIENTS = {axle: _COEFFICIENTS[WHAT[axle]] for axle in STIFFNESS_KEYS}


class TyreStiffness(NamedTuple):
    """A tyre stiffness linearised at a static load (SI).

    ``per_tyre`` is the Magic Formula slope at ``load`` (N on one tyre) of the
    axle stiffness ``key``; ``tyre`` says which tyre model it came from.
    """

    key: str
    per_tyre: float
    load: float
    tyre: str

    @property
    def axle(self) -> float:
        """The whole axle's stiffness: two tyres."""
        return 2.0 * self.per_tyre


@dataclass(frozen=True)
class TyreBlock:
    """A kart file's ``front_tyre`` or ``rear_tyre``: Magic Formula coefficients.

    Attributes
    ----------
    name : str
        ``front_tyre`` or ``rear_tyre``.
    coefficients : dict
        As given, numbers (``nominal_load`` in N); ``lambda_Fz0`` is 1 when not given.
    gives : tuple of str
        The axle stiffnesses it gives: those whose coefficients are all there,
        less any that ``--set`` or ``--vary`` gives another way.
    """

    name: str
    coefficients: dict[str, float]
    gives: tuple[str, ...]

    def per_tyre(self, key: str, load: ArrayLike) -> ArrayLike:
        """One tyre's stiffness ``key`` at ``load`` (N, scalar or array): N/rad or N."""
        from kartcli.dynamics.tyres import cornering_stiffness, slip_stiffness

        c = self.coefficients
        nominal = {"nominal_load": c["nominal_load"], "lambda_Fz0": c["lambda_Fz0"]}
        if WHAT[key] == "slip stiffness":
            return slip_stiffness(load, pKx1=c["pKx1"], pKx2=c["pKx2"], pKx3=c["pKx3"], **nominal)
        return cornering_stiffness(load, pKy1=c["pKy1"], pKy2=c["pKy2"], pKy4=c["pKy4"], **nominal)

    def describe(self, key: str) -> str:
        """``pKy1 38, pKy2 1.55, pKy4 1.9``: the coefficients of one stiffness, for messages."""
        return ", ".join(f"{p} {self.coefficients[p]:g}" for p in COEFFICIENTS[key])


def _allowed(name: str) -> tuple[str, ...]:
    found = [p for key in BLOCKS[name] for p in COEFFICIENTS[key]]
    return (*dict.fromkeys(found), "nominal_load", "lambda_Fz0")


def parse_block(name: str, raw: object, where: str) -> TyreBlock:
    """A tyre block from a kart file's mapping; ``where`` (``kart.yaml: front_tyre``) in messages.

    Raises
    ------
    InputError
        Not a mapping, an unknown or non-numeric coefficient, a stiffness's
        coefficients given in part, no stiffness at all, a load or scale that is
        not positive.
    """
    allowed = _allowed(name)
    listing = ", ".join(allowed)
    if not isinstance(raw, Mapping):
        raise InputError(
            f"{where}: expected a mapping of Magic Formula coefficients ({listing}), "
            f"got {type(raw).__name__ if raw is not None else 'nothing'}"
        )
    coefficients: dict[str, float] = {}
    for key, value in raw.items():
        if not isinstance(key, str) or key not in allowed:
            from kartcli.errors import suggest

            hint = suggest(str(key), list(allowed))
            raise InputError(
                f"{where}: unknown coefficient '{printable(key)}'{hint}; a {name} block takes "
                f"{listing}"
            )
        if key == "nominal_load":
            try:
                coefficients[key] = parse_quantity(value, "force")
            except UnitError as error:
                raise InputError(f"{where}: nominal_load: {error}") from None
        elif isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(f"{where}: {key}: expected a number, got {printable(str(value))!r}")
        elif not math.isfinite(value):
            raise InputError(f"{where}: {key}: expected a finite number, got {value}")
        else:
            coefficients[key] = float(value)
    if "nominal_load" not in coefficients:
        raise InputError(f"{where}: missing nominal_load, the tyre's nominal vertical load Fz0 (N)")
    coefficients.setdefault("lambda_Fz0", 1.0)
    for key in ("nominal_load", "lambda_Fz0"):
        if not coefficients[key] > 0:
            raise InputError(f"{where}: {key}: must be greater than zero, got {raw[key]!r}")
    gives = []
    for axle in BLOCKS[name]:
        present = [p for p in COEFFICIENTS[axle] if p in coefficients]
        if len(present) == len(COEFFICIENTS[axle]):
            gives.append(axle)
        elif present:
            absent = [p for p in COEFFICIENTS[axle] if p not in coefficients]
            raise InputError(
                f"{where}: has {', '.join(present)} but not {', '.join(absent)}; the "
                f"{WHAT[axle]} needs {', '.join(COEFFICIENTS[axle])}"
            )
    if not gives:
        needed = " or ".join(", ".join(COEFFICIENTS[axle]) for axle in BLOCKS[name])
        raise InputError(f"{where}: gives no stiffness; expected {needed}")
    if "pKy2" in coefficients and coefficients["pKy2"] == 0:
        raise InputError(f"{where}: pKy2: must not be zero; it divides the load in Kyα")
    return TyreBlock(name, coefficients, tuple(gives))


def without_other_ways(
    key: str, values: dict[str, float], tyres: dict[str, TyreBlock]
) -> tuple[dict[str, float], dict[str, TyreBlock]]:
    """``values`` and ``tyres`` less the other ways of giving the stiffness that ``key`` gives.

    For a ``--set`` or ``--vary`` of a stiffness key, which replaces the way the
    file gives it; any other key leaves both as they are.
    """
    axle = PER_TYRE.get(key, key)
    if axle not in WAYS:
        return values, tyres
    keep = {k: v for k, v in values.items() if k == key or k not in WAYS[axle]}
    blocks = {}
    for name, block in tyres.items():
        gives = tuple(g for g in block.gives if g != axle)
        if gives:
            blocks[name] = replace(block, gives=gives) if gives != block.gives else block
    return keep, blocks
