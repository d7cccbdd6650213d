"""What a command computes: rows of SI values under named columns, and maybe a drawing.

Columns are declared in :mod:`kartcli.inputs.columns`; :mod:`kartcli.cli.writers` writes
a :class:`Result` as a table, CSV or JSON, or its drawing as a plot.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, cast

Value = str | int | float | bool | None


@dataclass
class Result:
    """Rows of SI values (None where a quantity does not exist), with a title and notes."""

    title: str
    columns: Sequence[str]
    rows: list[dict[str, Value]]
    notes: list[str] = field(default_factory=list)
    #: Said on stderr: results outside the range the linear model is valid for.
    warnings: list[str] = field(default_factory=list)
    #: A table of another shape than a row per row (compare's pivot), given colour or not.
    layout: Callable[[bool], str] | None = None
    #: The plot of the rows, drawn only when one is written: a matplotlib figure.
    drawing: Callable[[], Any] | None = None


def row_values(shape: tuple[int, ...], array: Any) -> list[Any]:
    """An array (or a scalar, broadcast to ``shape``) as (nested) lists of row values:
    floats, None for NaN and ±inf (a quantity that does not exist)."""
    import numpy as np

    values = np.broadcast_to(np.asarray(array, dtype=float), shape)
    finite = np.isfinite(values)
    if finite.all():
        return cast(list[Any], values.tolist())
    found = values.astype(object)
    found[~finite] = None
    return cast(list[Any], found.tolist())


def clean(value: object) -> Value:
    """A JSON-able value: Python floats (ints stay ints), NaN and ±inf as None (does not
    exist)."""
    if value is None or isinstance(value, str | int):  # bool is an int
        return value
    if hasattr(value, "dtype") and value.dtype == bool:  # numpy bool
        return bool(value)
    number = float(value)  # type: ignore[arg-type]
    return number if math.isfinite(number) else None


def largest_magnitude(rows: list[dict[str, Value]], column: str) -> float:
    """The largest |value| of a float column, 0 when it has none."""
    return max((abs(v) for r in rows if isinstance(v := r.get(column), float)), default=0.0)
