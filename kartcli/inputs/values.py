"""Value lists and ranges from the command line: ``15``, ``5,10,15``, ``5:40:5``.

A unit may follow each value (``2deg,3deg``) or be written once at the end,
when it applies to every value (``20:140:20km/h``, ``1,2,3 deg``). A bare
number is SI; one that is implausible in SI but plausible in another unit of
its dimension (``--speed 150``, meant as km/h) is found by :func:`implausible`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

from kartcli.errors import InputError, suggest
from kartcli.inputs.keys import NUMERIC_KEYS
from kartcli.inputs.tyre_keys import COEFFICIENT_KEYS, NUMERIC_SPECS
from kartcli.inputs.units import (
    DIMENSIONS,
    FACTORS,
    Factor,
    UnitError,
    as_float,
    factor,
    parse_quantity,
    split_number,
)
from kartcli.limits import MAX_POINTS
from kartcli.manoeuvre import OPERATING_DIMENSIONS

#: The SI range of each operating quantity for any vehicle kartcli models, a
#: child's kart to a truck with a locked axle: speeds to 360 km/h, steer angles
#: to 45° either way, turn radii of 1 m to 10 km, lateral accelerations of
#: 0.1 g to 5 g. A bare number outside it that some unit would bring inside
#: (``--steer 12``: 12 rad, or 12 deg?) is warned of.
PLAUSIBLE: dict[str, tuple[float, float]] = {
    "speed": (0.0, 100.0),
    "angle": (0.0, math.pi / 4),
    "length": (1.0, 10_000.0),
    "acceleration": (1.0, 50.0),
}


@dataclass(frozen=True)
class LinearRange:
    """``START:STOP:STEP`` without its values in memory: the i-th value on demand.

    The values are ``start + step·i`` in the numbers as written, rounded to the
    decimals written (so ``55:65:5 %`` is exactly 0.55, 0.6, 0.65), times
    ``factor`` to SI; the last is ``stop`` (SI) exactly when STOP lies on the grid.
    A ratio ``factor`` is applied as one division of integers-valued doubles, so
    that ``55:60:1 %`` gives 0.57, the double nearest 57/100.
    """

    start: float
    step: float
    count: int
    factor: Factor
    decimals: int | None
    stop: float | None

    def __len__(self) -> int:
        return self.count

    def take(self, index: npt.NDArray[np.intp]) -> npt.NDArray[np.float64]:
        """The SI values at the given positions."""
        values = index.astype(float)  # a new array: the rest works in place
        values *= self.step
        values += self.start
        if self.decimals is not None and isinstance(self.factor, tuple):
            # the values as integers of the last decimal written, then one division
            numerator, denominator = self.factor
            values *= 10.0**self.decimals
            np.rint(values, out=values)
            if numerator != 1:
                values *= numerator
            values /= denominator * 10.0**self.decimals
        else:
            if self.decimals is not None:
                np.round(values, self.decimals, out=values)
            scale = as_float(self.factor)
            if scale != 1:
                values *= scale
        if self.stop is not None:
            values[index == self.count - 1] = self.stop
        return values

    def __array__(self, dtype: object = None, copy: object = None) -> npt.NDArray[np.float64]:
        return self.take(np.arange(self.count))


#: What a value spec stands for: a list of SI values, or a lazy range.
Values: TypeAlias = "npt.NDArray[np.float64] | LinearRange"


def parse_values(
    text: str, dimension: str, option: str, *, max_points: int = MAX_POINTS
) -> npt.NDArray[np.float64]:
    """Parse a value, a list or a ``START:STOP:STEP`` range into an array of SI values."""
    return np.asarray(parse_spec(text, dimension, option, max_points=max_points))


def checked_values(
    text: str,
    dimension: str,
    option: str,
    *,
    positive: bool = True,
    plausible: tuple[float, float] | None = None,
) -> tuple[npt.NDArray[np.float64], str | None]:
    """The SI values of ``text`` (:func:`parse_values`), all greater than zero when
    ``positive``, and the warning :func:`implausible` gives for them (None without one;
    ``plausible`` overrides the dimension's range)."""
    parsed = parse_values(text, dimension, option)
    if positive and not (parsed > 0).all():
        raise InputError(f"{option} {text!r}: every value must be greater than zero")
    return parsed, implausible(text, parsed, dimension, option, plausible)


def _parts(text: str) -> tuple[list[str], bool]:
    spec = text.strip()
    is_range = ":" in spec
    return [p.strip() for p in spec.split(":" if is_range else ",")], is_range


def parse_spec(
    text: str,
    dimension: str,
    option: str,
    *,
    max_points: int = MAX_POINTS,
    limit_option: str | None = None,
) -> Values:
    """Parse a value, a list or a ``START:STOP:STEP`` range, keeping a range lazy.

    The stop value is included when it lies on the grid (to 1e-9 of a step).
    ``limit_option`` names the option that raises ``max_points``, for the
    message of a range with more points, where the command has one.

    Raises
    ------
    InputError
        Naming ``option`` and what was expected.
    """
    parts, is_range = _parts(text)
    if is_range and len(parts) != 3:
        raise InputError(f"{option} {text!r}: a range is START:STOP:STEP, e.g. 5:40:5")
    if any(not p for p in parts):
        raise InputError(f"{option} {text!r}: empty value; expected e.g. 5,10,15 or 5:40:5")
    shared = _shared_unit(parts)
    values = [_one(p, dimension, option, shared) for p in parts]
    if not is_range:
        if len(values) > max_points:
            raise InputError(f"{option}: {len(values)} values; at most {max_points:,} allowed")
        return np.array(values, dtype=float)
    start, stop, step = values
    if step == 0:
        raise InputError(f"{option} {text!r}: the step must not be zero")
    if stop != start and (stop - start) / step < 0:
        raise InputError(
            f"{option} {text!r}: the step {parts[2]} goes away from STOP; "
            f"use a {'negative' if stop < start else 'positive'} step"
        )
    span = (stop - start) / step
    remedy = f"use a coarser step or raise {limit_option}" if limit_option else "use a coarser step"
    if not span < max_points:  # also catches an infinite span from a tiny step
        raise InputError(
            f"{option} {text!r}: more than {max_points:,} points; at most {max_points:,} allowed "
            f"({remedy})"
        )
    count = math.floor(span + 1e-9) + 1
    if count > max_points:
        raise InputError(
            f"{option} {text!r}: {count:,} points; at most {max_points:,} allowed ({remedy})"
        )
    on_grid = count > 1 and abs(span - (count - 1)) <= 1e-9
    return _grid(parts, shared, dimension, count, stop if on_grid else None)


def _grid(
    parts: list[str], shared: str | None, dimension: str, count: int, stop: float | None
) -> LinearRange:
    """The range in the numbers as written, with the factor to SI (see LinearRange)."""
    written = [q for p in parts if (q := split_number(p)) is not None]
    units = {shared or unit for _, unit in written}
    decimals = [_decimals(p) for p in parts]
    if len(units) == 1:
        (unit,) = units
        to_si = factor(unit, dimension)
        assert to_si is not None  # every part was parsed with it
        start, _, step = (float(number) for number, _ in written)
        rounding = None if None in decimals else max(d for d in decimals if d is not None)
    else:  # each value with its own unit: count in SI
        to_si, rounding = (1, 1), None
        start, _, step = (parse_quantity(p, dimension) for p in parts)
    return LinearRange(start, step, count, to_si, rounding, stop)


_WRITTEN_NUMBER = re.compile(r"\s*[-+]?(\d*)(?:\.(\d*))?([eE])?")


def _decimals(part: str) -> int | None:
    """Digits after the decimal point as written; None for scientific notation."""
    match = _WRITTEN_NUMBER.match(part)
    if match is None or match[3]:
        return None
    return len(match[2] or "")


def _shared_unit(parts: list[str]) -> str | None:
    """The unit written once at the end, when only the last value carries one."""
    units = [q[1] if (q := split_number(p)) else None for p in parts]
    if len(parts) > 1 and units[-1] and not any(units[:-1]):
        return units[-1]
    return None


def _one(part: str, dimension: str, option: str, shared_unit: str | None) -> float:
    quantity = split_number(part)
    text = f"{quantity[0]} {shared_unit}" if quantity and shared_unit else part
    try:
        return parse_quantity(text, dimension)
    except UnitError as error:
        raise InputError(f"{option}: {error}") from None


def written_unit(text: str, dimension: str) -> tuple[str, Factor]:
    """The unit a value spec is written in, with its factor to SI: the shared unit, or
    the one unit every value carries; the SI unit for bare numbers or mixed units."""
    parts, _ = _parts(text)
    units = {q[1] for p in parts if (q := split_number(p)) is not None}
    shared = _shared_unit(parts)
    if shared is not None:
        units = {shared}
    if len(units) == 1:
        (unit,) = units
        to_si = factor(unit, dimension)
        if unit and to_si is not None:
            return unit, to_si
    return DIMENSIONS[dimension].si_unit, (1, 1)


def in_unit(si: float, to_si: Factor) -> float:
    """An SI value in the unit of ``to_si``, exactly back where the factor is a ratio."""
    if isinstance(to_si, tuple):
        return si * to_si[1] / to_si[0]
    return si / to_si


#: The unit an implausible SI value is also shown in, to make it speak.
_SHOWN_IN = {"speed": "km/h", "angle": "deg", "acceleration": "g"}


def implausible(
    text: str,
    values: Values,
    dimension: str,
    option: str,
    plausible: tuple[float, float] | None = None,
) -> str | None:
    """A warning for bare numbers implausible in SI and plausible in another unit.

    ``plausible`` is the SI range (by default :data:`PLAUSIBLE` of the
    dimension); magnitudes are compared, so that negative steer angles are
    judged as positive ones. Values given with a unit are as meant: None, as
    for numbers that no unit of the dimension makes plausible.
    """
    bounds = plausible or PLAUSIBLE.get(dimension)
    parts, _ = _parts(text)
    if bounds is None or len(values) == 0 or any(_has_unit(p) for p in parts):
        return None
    if isinstance(values, LinearRange):  # a range is monotonic: its ends bound it
        values = values.take(np.array([0, len(values) - 1]))
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return None
    low, high = bounds
    largest = float(np.abs(finite).max())
    smallest = 0.0 if finite.min() < 0 < finite.max() else float(np.abs(finite).min())
    if largest <= high and smallest >= low:
        return None
    si_unit = DIMENSIONS[dimension].si_unit
    for unit, to_si in list(FACTORS[dimension].items())[1:]:
        scale = as_float(to_si)
        if low <= smallest * scale and largest * scale <= high:
            beyond = largest > high
            shown = largest if beyond else smallest
            where = "is beyond any kart" if beyond else "is implausibly small for a kart"
            also = _SHOWN_IN.get(dimension)
            said = f" ({_show(in_unit(shown, FACTORS[dimension][also]))} {also})" if also else ""
            return (
                f"{option} {text.strip()}: {_show(shown)} {si_unit}{said} {where}; "
                f"did you mean '{text.strip()}{unit}'?"
            )
    return None


def _has_unit(part: str) -> bool:
    quantity = split_number(part)
    return quantity is None or bool(quantity[1])


def _show(x: float) -> str:
    shown = f"{x:.4g}"
    return f"{x:.0f}" if "e+" in shown else shown


#: What a grid can vary: the numeric kart-file keys and the operating variables.
GRID_VARIABLES = (*NUMERIC_KEYS, *COEFFICIENT_KEYS, *OPERATING_DIMENSIONS)


def unknown_variable(name: str, said: str) -> None:
    """Refuse ``name`` unless it is a variable of the grid; ``said`` names it in the message."""
    if name not in GRID_VARIABLES:
        raise InputError(
            f"{said}: not a variable; expected a numeric kart-file key, a tyre coefficient "
            f"(rear_tyre.pDy1) or speed, radius, steer_angle, lateral_acceleration"
            f"{suggest(name, list(GRID_VARIABLES))}"
        )


def grid_axis(
    name: str, spec: str, *, said: str, max_points: int, limit_option: str
) -> tuple[Values, str | None]:
    """The SI values of one axis written as text (``5:40:5``, ``20:140:20km/h``, ``1,2,3``),
    and the warning for its bare numbers if they are implausible in SI; ``said`` names the
    axis in messages (``--vary speed``), ``limit_option`` the limit on points."""
    unknown_variable(name, said)
    if name in OPERATING_DIMENSIONS:
        values = parse_spec(
            spec, OPERATING_DIMENSIONS[name], said, max_points=max_points, limit_option=limit_option
        )
        return values, implausible(spec, values, OPERATING_DIMENSIONS[name], said)
    dimension = NUMERIC_SPECS[name].dimension
    assert dimension is not None
    values = parse_spec(spec, dimension, said, max_points=max_points, limit_option=limit_option)
    plausible = NUMERIC_SPECS[name].plausible
    return values, (plausible and implausible(spec, values, dimension, said, plausible)) or None
