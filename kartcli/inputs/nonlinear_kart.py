"""The nonlinear model's kart from a kart file: :func:`nonlinear_kart`.

The nonlinear steady state (docs/model.md, "Nonlinear steady state") needs more than the
paper's linear model: both tracks, the height of G, the rear axle's share λ of the roll
moment, the drag, and whole Magic Formula tyres rather than their slopes. The keys that
give them are declared in :data:`kartcli.inputs.keys.KEYS` (each with the field of
:class:`~kartcli.dynamics.nonlinear.NonlinearKart` it gives), the tyre coefficients in
:data:`kartcli.inputs.tyre_keys.TYRE_COEFFICIENTS`; what the two models share (the mass,
the yaw inertia, G's place along the wheelbase, the rear track) is taken from the linear
model's kart, so that the two can never disagree.

The static loads are taken with :data:`kartcli.inputs.tyre_keys.GRAVITY`, the gravity a
tyre block is linearised with, so that the nonlinear model's slopes at zero slip and
static load are the linear model's stiffnesses of the same blocks.

Every value may be an array (a sweep's): the kart broadcasts.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from kartcli.errors import InputError
from kartcli.inputs.keys import KEYS, NONLINEAR_KEYS
from kartcli.inputs.tyre_keys import (
    BLOCKS,
    GRAVITY,
    TYRE_COEFFICIENTS,
    TyreBlock,
    with_coefficients,
)

if TYPE_CHECKING:
    from kartcli.dynamics import ArrayLike, Kart
    from kartcli.dynamics.nonlinear import NonlinearKart
    from kartcli.inputs.karts import KartConfig

__all__ = [
    "HOW",
    "SHARED",
    "missing",
    "nonlinear_kart",
    "nonlinear_kart_of",
    "nonlinear_parameters",
]

#: Where the coefficients the nonlinear model needs come from, for its message.
HOW = (
    "write them from a fastest-lap vehicle file with `kartcli import FILE.xml`, or see the "
    "shipped configs/lot-kart-2016.yaml (`kartcli show lot-kart-2016`) for an example"
)

#: The fields of the nonlinear model's kart that are the linear model's own symbols.
SHARED = ("m", "J", "a", "b", "t2")

#: The front and the rear tyre block, by the field of the nonlinear kart each gives.
_TYRES = dict(zip(("front", "rear"), BLOCKS, strict=True))

#: Each nonlinear key's rule: what a value must satisfy, and how messages say it.
_RULES: dict[str, tuple[Callable[[Any], Any], str]] = {
    "fraction": (lambda x: (x >= 0) & (x <= 1), "must lie between 0 and 1 (0 % and 100 %)"),
    "area": (lambda x: x >= 0, "must be zero or greater"),
}
_POSITIVE: tuple[Callable[[Any], Any], str] = (lambda x: x > 0, "must be greater than zero")


def missing(values: Mapping[str, Any], tyres: Mapping[str, TyreBlock]) -> list[str]:
    """What the nonlinear model needs that ``values`` and ``tyres`` do not give, each as
    messages name it: ``'rear_roll_share' (share λ …)``, ``front_tyre: pCy1, pDy1, pEy1``."""
    found = [
        f"'{key}' ({KEYS[key].meaning})"
        for key in NONLINEAR_KEYS.values()
        if KEYS[key].default is None and key not in values
    ]
    for block in BLOCKS:
        if block not in tyres:
            found.append(f"a '{block}' block ({', '.join(TYRE_COEFFICIENTS[block])})")
        elif tyres[block].missing:
            found.append(f"{block}: {', '.join(tyres[block].missing)}")
    return found


def nonlinear_parameters(
    kart: Kart,
    values: Mapping[str, ArrayLike],
    tyres: Mapping[str, TyreBlock],
    source: str,
    where: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """The arguments of :class:`~kartcli.dynamics.nonlinear.NonlinearKart`, SI, with each
    tyre's as a mapping of :class:`~kartcli.dynamics.magic_formula.MagicFormulaTyre`'s.

    Parameters
    ----------
    kart : Kart
        The linear model's kart of the same keys: ``m``, ``J``, ``a``, ``b``, ``t2``.
    values : mapping
        The kart's numeric keys, SI (floats or arrays).
    tyres : mapping
        Its tyre blocks.
    source : str
        The kart as messages name it (``kart.yaml``).
    where : mapping, optional
        How messages name each key given (``kart.yaml: cg_height``, ``--set cg_height``).

    Raises
    ------
    InputError
        One, naming everything missing and how to get it; or a value outside its range,
        naming where it was given.
    """
    values, tyres = with_coefficients(values, tyres)  # rear_tyre.pDy1 into its block
    problems = missing(values, tyres)
    if problems:
        raise InputError(f"{source}: the nonlinear model needs {'; '.join(problems)}; {HOW}")
    found: dict[str, Any] = {symbol: getattr(kart, symbol) for symbol in SHARED}
    for symbol, key in NONLINEAR_KEYS.items():
        spec = KEYS[key]
        value: Any = values.get(key, spec.default)
        rule, says = _RULES.get(spec.dimension or "", _POSITIVE)
        with np.errstate(invalid="ignore"):
            bad = ~(np.isfinite(value) & rule(np.asarray(value, dtype=float)))
        if np.any(bad):
            at = (where or {}).get(key, f"{source}: {key}")
            raise InputError(f"{at}: {says}, got {np.asarray(value)[bad].ravel()[0]:g}")
        found[symbol] = value
    found |= {field: tyres[block].magic_formula() for field, block in _TYRES.items()}
    return found


def lenient_nonlinear_kart_of(
    kart: Kart, values: Mapping[str, ArrayLike], tyres: Mapping[str, TyreBlock], source: str
) -> tuple[NonlinearKart, Any]:
    """As :func:`nonlinear_kart_of` for a solver or a sampler, whose values may leave the
    nonlinear keys' ranges: the kart with each such element replaced by a valid value,
    and a boolean array marking them (their figures are to be discarded).

    Raises
    ------
    InputError
        When the kart lacks what the nonlinear model needs.
    """
    bad: Any = False
    fixed = dict(values)
    for key in NONLINEAR_KEYS.values():
        spec = KEYS[key]
        if key not in values:
            continue
        rule, _ = _RULES.get(spec.dimension or "", _POSITIVE)
        value = np.asarray(values[key], dtype=float)
        with np.errstate(invalid="ignore"):
            outside = ~(np.isfinite(value) & rule(value))
        bad = bad | outside
        fixed[key] = np.where(outside, 0.5 if spec.dimension == "fraction" else 1.0, value)
    return nonlinear_kart_of(kart, fixed, tyres, source), bad


def nonlinear_kart_of(
    kart: Kart,
    values: Mapping[str, ArrayLike],
    tyres: Mapping[str, TyreBlock],
    source: str,
    where: Mapping[str, str] | None = None,
) -> NonlinearKart:
    """The nonlinear model's kart of key values (:func:`nonlinear_parameters`), its static
    loads taken with :data:`~kartcli.inputs.tyre_keys.GRAVITY`.

    Raises
    ------
    InputError
        As :func:`nonlinear_parameters`.
    """
    from kartcli.dynamics.magic_formula import MagicFormulaTyre
    from kartcli.dynamics.nonlinear import NonlinearKart

    parameters = nonlinear_parameters(kart, values, tyres, source, where)
    for field in _TYRES:
        parameters[field] = MagicFormulaTyre(**parameters[field])
    return NonlinearKart(**parameters, g=GRAVITY)


def nonlinear_kart(config: KartConfig) -> NonlinearKart:
    """The nonlinear model's kart of a loaded kart file (with its ``--set``).

    Raises
    ------
    InputError
        Naming the file, everything it lacks for the nonlinear model and how to get it
        (``kartcli import``, ``configs/lot-kart-2016.yaml``); or a value out of range.
    """
    where = {key: origin.where for key, origin in config.origins.items()}
    return nonlinear_kart_of(config.kart, config.values, config.tyres, config.source, where)


def stacked(karts: list[NonlinearKart]) -> NonlinearKart:
    """The karts as one kart of column arrays (kart i in row i, each field of it and of its
    tyres ``(n, 1)``), broadcasting over points: as ``check`` judges configs together."""
    import dataclasses

    def stack(items: list[Any]) -> Any:
        first = items[0]
        if dataclasses.is_dataclass(first) and not isinstance(first, type):
            fields = {
                f.name: stack([getattr(i, f.name) for i in items])
                for f in dataclasses.fields(first)
            }
            return dataclasses.replace(first, **fields)
        return np.array([float(item) for item in items])[:, np.newaxis]

    found: NonlinearKart = stack(karts)
    return found
