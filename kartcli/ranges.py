"""Value lists and ranges from the command line: ``15``, ``5,10,15``, ``5:40:5``.

A unit may follow each value (``2deg,3deg``) or be written once at the end,
when it applies to every value (``20:140:20km/h``, ``1,2,3 deg``). A bare
number is SI.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from kartcli.errors import InputError
from kartcli.units import UnitError, parse_quantity, split_quantity

#: Default ceiling on the points of one range or one sweep grid.
MAX_POINTS = 50_000_000


def parse_values(
    text: str, dimension: str, option: str, *, max_points: int = MAX_POINTS
) -> npt.NDArray[np.float64]:
    """Parse a value, a list or a ``START:STOP:STEP`` range into SI values.

    The stop value is included when it lies on the grid (to 1e-9 of a step).

    Raises
    ------
    InputError
        Naming ``option`` and what was expected.
    """
    spec = text.strip()
    is_range = ":" in spec
    parts = [p.strip() for p in spec.split(":" if is_range else ",")]
    if is_range and len(parts) != 3:
        raise InputError(f"{option} {text!r}: a range is START:STOP:STEP, e.g. 5:40:5")
    if any(not p for p in parts):
        raise InputError(f"{option} {text!r}: empty value; expected e.g. 5,10,15 or 5:40:5")
    values = [_one(p, dimension, option, _shared_unit(parts)) for p in parts]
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
    count = math.floor(span + 1e-9) + 1
    if count > max_points:
        raise InputError(
            f"{option} {text!r}: {count:,} points; at most {max_points:,} allowed "
            "(use a coarser step or raise --max-points)"
        )
    grid = start + step * np.arange(count, dtype=float)
    if abs(span - round(span)) <= 1e-9:
        grid[-1] = stop
    return grid


def _shared_unit(parts: list[str]) -> str | None:
    """The unit written once at the end, when only the last value carries one."""
    units = [q[1] if (q := split_quantity(p)) else None for p in parts]
    if len(parts) > 1 and units[-1] and not any(units[:-1]):
        return units[-1]
    return None


def _one(part: str, dimension: str, option: str, shared_unit: str | None) -> float:
    quantity = split_quantity(part)
    text = f"{quantity[0]!r} {shared_unit}" if quantity and shared_unit else part
    try:
        return parse_quantity(text, dimension)
    except UnitError as error:
        raise InputError(f"{option}: {error}") from None
