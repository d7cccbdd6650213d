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
from typing import TYPE_CHECKING, Any, NamedTuple

from kartcli.errors import InputError, printable
from kartcli.inputs.keys import KEYS, KeySpec
from kartcli.inputs.units import STANDARD_GRAVITY, UnitError, parse_quantity

if TYPE_CHECKING:
    from kartcli.dynamics import ArrayLike

__all__ = [
    "BLOCKS",
    "COEFFICIENT_KEYS",
    "COEFFICIENT_SPECS",
    "GRAVITY",
    "LAMBDA_MUY",
    "NAMES",
    "PER_TYRE",
    "STIFFNESS_KEYS",
    "TYRE_COEFFICIENTS",
    "TYRE_KEY",
    "WAYS",
    "TyreBlock",
    "TyreStiffness",
    "coefficient_of",
    "parse_block",
    "with_coefficients",
    "without_other_ways",
    "yielding",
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

#: The coefficients a tyre's stiffness of each kind is proportional to, together:
#: ``Kyα ∝ pKy1``, ``Kxκ ∝ (pKx1, pKx2)`` (docs/model.md, "Tyres").
_PROPORTIONAL = {"cornering stiffness": ("pKy1",), "slip stiffness": ("pKx1", "pKx2")}

#: What each axle stiffness is, in words: its dimension.
WHAT = {axle: KEYS[axle].dimension or "" for axle in STIFFNESS_KEYS}

#: The coefficients of each stiffness, in a block.
COEFFICIENTS = {axle: _COEFFICIENTS[WHAT[axle]] for axle in STIFFNESS_KEYS}

#: The coefficient keys each axle stiffness is proportional to (``rear_tyre.pKy1``):
#: scaling them together scales the stiffness at every load.
PROPORTIONAL = {
    axle: tuple(f"{KEYS[axle].tyre_block}.{p}" for p in _PROPORTIONAL[WHAT[axle]])
    for axle in STIFFNESS_KEYS
}

#: The shape, peak and curvature factors of the force whose slope each kind of stiffness
#: is: with them a block is the nonlinear model's tyre, whose force is
#: ``D sin(C atan(B s − E (B s − atan(B s))))`` (docs/model.md, "Tyres").
_FORCE = {
    "cornering stiffness": ("pCy1", "pDy1", "pEy1"),
    "slip stiffness": ("pCx1", "pDx1", "pEx1"),
}
#: The combined-slip weights of a tyre with forces both ways, ``cos(rC atan(rB s))``.
_COMBINED = ("rBx1", "rCx1", "rBy1", "rCy1")
#: Factors that divide ``B = K / (C D)``, and the peak friction: positive.
_POSITIVE = ("pCy1", "pDy1", "pCx1", "pDx1")
#: Curvature factors: the Magic Formula is a single hump for ``E ≤ 1`` (Pacejka 2012, §4.3.2).
_CURVATURE = ("pEy1", "pEx1")
#: The optional scale of the lateral peak friction, ``Dy = pDy1 λμy Fz``, and its plausible
#: range: it leaves the cornering stiffness alone (``By = Kyα / (Cy Dy)``).
LAMBDA_MUY = "lambda_muy"
LAMBDA_MUY_PLAUSIBLE = (0.3, 3.0)


def _kinds(block: str) -> tuple[str, ...]:
    return tuple(dict.fromkeys(WHAT[axle] for axle in BLOCKS[block]))


#: Each block's coefficients the nonlinear model needs, in the order a kart file gives
#: them: a front tyre's lateral ones, a rear tyre's both ways and their combined-slip
#: weights, and the nominal load.
TYRE_COEFFICIENTS = {
    block: (
        "nominal_load",
        *(p for kind in _kinds(block) for p in (*_FORCE[kind], *_COEFFICIENTS[kind])),
        *(_COMBINED if len(_kinds(block)) > 1 else ()),
    )
    for block in BLOCKS
}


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
        """``pKy1 38, pKy2 1.55, pKy4 1.9``: the coefficients of one stiffness, for messages
        (one varied over an array is named alone)."""
        return ", ".join(
            f"{p} {c:g}" if isinstance(c := self.coefficients[p], float | int) else p
            for p in COEFFICIENTS[key]
        )

    @property
    def missing(self) -> tuple[str, ...]:
        """The coefficients the nonlinear model needs that the block does not give."""
        return tuple(p for p in TYRE_COEFFICIENTS[self.name] if p not in self.coefficients)

    @property
    def is_tyre(self) -> bool:
        """Whether it gives the nonlinear model's tyre: a whole Magic Formula."""
        return not self.missing

    def magic_formula(self) -> dict[str, float]:
        """The arguments of :class:`kartcli.dynamics.magic_formula.MagicFormulaTyre`, SI:
        every coefficient the block gives, ``lambda_muy`` 1 unless given."""
        return {LAMBDA_MUY: 1.0} | self.coefficients


def _allowed(name: str) -> tuple[str, ...]:
    found = [p for key in BLOCKS[name] for p in COEFFICIENTS[key]]
    force = [p for p in TYRE_COEFFICIENTS[name] if p not in found and p != "nominal_load"]
    return (*dict.fromkeys(found), "nominal_load", "lambda_Fz0", *force, LAMBDA_MUY)


#: Each coefficient of a tyre block as a value of its own, ``rear_tyre.pDy1``: the block and
#: the coefficient. ``--set``, ``sweep --vary``, ``montecarlo --tolerance`` and ``target
#: --adjust`` take them as they take keys; a block's ``gives`` is no key of its own.
COEFFICIENT_KEYS = {f"{block}.{p}": (block, p) for block in BLOCKS for p in _allowed(block)}


def _coefficient_spec(block: str, coefficient: str) -> KeySpec:
    """What a coefficient is as a key: a pure number (the nominal load a force, N); the
    linear model uses those its stiffnesses come from."""
    stiffness = coefficient in ("nominal_load", "lambda_Fz0") or any(
        coefficient in COEFFICIENTS[axle] for axle in BLOCKS[block]
    )
    return KeySpec(
        "force" if coefficient == "nominal_load" else "ratio",
        f"the {block.replace('_', ' ')}'s Magic Formula {coefficient}",
        required=False,
        header=f"{block}.{coefficient}",
        linear=stiffness,
    )


#: Each coefficient key's :class:`~kartcli.inputs.keys.KeySpec`, for what reads its values
#: and shows its column.
COEFFICIENT_SPECS = {key: _coefficient_spec(*where) for key, where in COEFFICIENT_KEYS.items()}


#: What a value of each key that takes a number is: the kart-file keys and the coefficients.
NUMERIC_SPECS = {
    **{key: spec for key, spec in KEYS.items() if spec.dimension is not None},
    **COEFFICIENT_SPECS,
}


def moves(key: str) -> tuple[str, ...]:
    """The axle stiffnesses the coefficient key ``key`` can move, whatever the block gives:
    a stiffness's own coefficients, and the nominal load and its scale every stiffness of
    the block."""
    block, coefficient = COEFFICIENT_KEYS[key]
    return tuple(
        axle
        for axle in BLOCKS[block]
        if coefficient in ("nominal_load", "lambda_Fz0") or coefficient in COEFFICIENTS[axle]
    )


def stiffnesses_of(key: str, block: TyreBlock) -> tuple[str, ...]:
    """The axle stiffnesses of ``block`` that the coefficient key ``key`` moves: those whose
    coefficients it is one of, and every one the block has the coefficients of for its
    nominal load and its scale ``lambda_Fz0``."""
    _name, coefficient = COEFFICIENT_KEYS[key]
    complete = [
        axle
        for axle in BLOCKS[block.name]
        if all(p in block.coefficients for p in COEFFICIENTS[axle])
    ]
    if coefficient in ("nominal_load", "lambda_Fz0"):
        return tuple(complete)
    return tuple(axle for axle in complete if coefficient in COEFFICIENTS[axle])


def coefficient_of(key: str, tyres: Mapping[str, TyreBlock], source: str, said: str) -> float:
    """The value of the coefficient key ``key`` (``rear_tyre.pDy1``) in ``tyres``, SI;
    ``said`` names the key in messages (``--set rear_tyre.pDy1``), ``source`` the kart.

    Raises
    ------
    InputError
        When the kart gives no such block, or the block no such coefficient.
    """
    name, coefficient = COEFFICIENT_KEYS[key]
    if name not in tyres:
        raise InputError(f"{said}: {source} gives no {name} block; give it there first")
    given = tyres[name].magic_formula()  # lambda_muy and lambda_Fz0 are 1 unless given
    if coefficient not in given:
        raise InputError(f"{said}: the {name} block of {source} gives no {coefficient}")
    return given[coefficient]


#: The rules of a coefficient's values, as :func:`parse_block` says them.
_RULES = {
    **dict.fromkeys(
        ("nominal_load", "lambda_Fz0", LAMBDA_MUY, *_POSITIVE), "must be greater than zero"
    ),
    **dict.fromkeys(_CURVATURE, "must be at most 1"),
    "pKy2": "must not be zero",
}


def coefficient_rule(coefficient: str, value: ArrayLike) -> tuple[str, Any] | None:
    """The rule of ``coefficient`` (:func:`parse_block`'s) and where ``value`` (scalar or
    array) breaks it; None for a coefficient without one."""
    import numpy as np

    rule = _RULES.get(coefficient)
    if rule is None:
        return None
    x = np.asarray(value, dtype=float)
    with np.errstate(invalid="ignore"):
        if rule.startswith("must be greater"):
            ok = x > 0
        elif rule.startswith("must be at most"):
            ok = x <= 1
        else:
            ok = x != 0
    return rule, ~(ok & np.isfinite(x))


def with_coefficients(
    values: Mapping[str, ArrayLike], tyres: Mapping[str, TyreBlock]
) -> tuple[dict[str, ArrayLike], dict[str, TyreBlock]]:
    """``values`` less its coefficient keys (:data:`COEFFICIENT_KEYS`), and ``tyres`` with
    their values (floats or arrays, which then broadcast) in the blocks they name. What a
    block gives is left as it is: :func:`without_other_ways` has made the block give the
    stiffnesses a coefficient key moves."""
    plain = {k: v for k, v in values.items() if k not in COEFFICIENT_KEYS}
    blocks = dict(tyres)
    for key, value in values.items():
        if key in COEFFICIENT_KEYS:
            name, coefficient = COEFFICIENT_KEYS[key]
            block = blocks[name]
            blocks[name] = replace(block, coefficients=block.coefficients | {coefficient: value})  # type: ignore[arg-type]
    return plain, blocks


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
    for key in ("nominal_load", "lambda_Fz0", LAMBDA_MUY, *_POSITIVE):
        if key in coefficients and not coefficients[key] > 0:
            raise InputError(f"{where}: {key}: must be greater than zero, got {raw[key]!r}")
    for key in _CURVATURE:
        if key in coefficients and not coefficients[key] <= 1:
            raise InputError(
                f"{where}: {key}: must be at most 1, got {raw[key]!r}; the Magic Formula's "
                "curvature factor E is at most 1"
            )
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
    if key in COEFFICIENT_KEYS:
        block = tyres.get(COEFFICIENT_KEYS[key][0])
        if block is None:
            return values, tyres
        # the block gives again what the coefficient moves, as the mass moves it
        moved = stiffnesses_of(key, block)
        ways = {way for axle in moved for way in WAYS[axle][:2]}
        keep = {k: v for k, v in values.items() if k not in ways}
        gives = (*block.gives, *(axle for axle in moved if axle not in block.gives))
        others = _without({n: b for n, b in tyres.items() if n != block.name}, moved)
        return keep, {**others, block.name: replace(block, gives=gives)}
    axle = PER_TYRE.get(key, key)
    if axle not in WAYS:
        return values, tyres
    keep = {k: v for k, v in values.items() if k == key or k not in WAYS[axle]}
    return keep, _without(tyres, (axle,))


def _without(tyres: Mapping[str, TyreBlock], axles: tuple[str, ...]) -> dict[str, TyreBlock]:
    """``tyres`` giving none of ``axles``: a block left giving nothing is dropped, but for
    one that is the nonlinear model's tyre."""
    blocks = {}
    for name, block in tyres.items():
        gives = tuple(g for g in block.gives if g not in axles)
        if gives or block.is_tyre:
            blocks[name] = replace(block, gives=gives) if gives != block.gives else block
    return blocks


def yielding(values: Mapping[str, float], tyres: Mapping[str, TyreBlock]) -> dict[str, TyreBlock]:
    """``tyres`` with each whole Magic Formula tyre giving no stiffness that a key gives.

    A kart file may give a stiffness by its key beside a tyre block that is the nonlinear
    model's tyre (``kartcli import`` writes both, the stiffness linearised at fastest-lap's
    gravity): the key gives the linear model's stiffness, as a ``--set`` of it would. A
    block that is no such tyre stays one of the ways of giving the stiffness, and giving
    it twice is refused.
    """
    given = tuple(a for a in STIFFNESS_KEYS if a in values or TYRE_KEY[a] in values)
    return {
        name: _without({name: block}, given)[name] if block.is_tyre else block
        for name, block in tyres.items()
    }
