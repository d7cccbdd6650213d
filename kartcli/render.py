"""Rendering results: rich tables for people, CSV and JSON (SI) for machines.

Every output column is declared once in :data:`COLUMNS` with its SI unit (the
unit of CSV and JSON) and the engineering unit its table shows. Missing
quantities are ``null`` in JSON, empty in CSV and ``—`` in tables.
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

from kartcli.units import STANDARD_GRAVITY

_DEG = 180 / math.pi
_KMH = 3.6


class Column(NamedTuple):
    """An output column: SI unit in machine formats, ``table_unit`` = SI × ``scale``."""

    si_unit: str
    table_unit: str
    scale: float = 1.0
    meaning: str = ""
    digits: int = 4  #: significant digits in tables


def _text(meaning: str) -> Column:
    return Column("", "", 1.0, meaning)


COLUMNS: dict[str, Column] = {
    "config": _text("config file stem; the config as named when two different files share a stem"),
    "model": _text("kart, or ordinary (the same kart with a differential: Cx2 = 0)"),
    "manoeuvre": _text("constant-speed, constant-radius or constant-steer"),
    "behaviour": _text("understeer, neutral or oversteer (sign of the understeer gradient)"),
    "speed": Column("m/s", "km/h", _KMH, "forward speed u"),
    "radius": Column("m", "m", 1.0, "turn radius R"),
    "steer_angle": Column("rad", "deg", _DEG, "front wheel steer angle δ"),
    "understeer_gradient": Column(
        "rad/(m/s²)", "deg/g", _DEG * STANDARD_GRAVITY, "K = d(α1 − α2)/d a_y"
    ),
    "intercept": Column("rad", "deg", _DEG, "α1 − α2 of the handling line at a_y = 0"),
    "locked_axle_coefficient": Column("m", "mm", 1e3, "KR, the locked axle's extra wheelbase"),
    "critical_speed": Column("m/s", "km/h", _KMH, "speed above which running straight is unstable"),
    "neutral_steer_speed": Column("m/s", "km/h", _KMH, "u*: below it the kart understeers"),
    "characteristic_speed": Column("m/s", "km/h", _KMH, "speed of maximum yaw-rate gain"),
    "trace": Column("1/s", "1/s", 1.0, "tr A"),
    "determinant": Column("1/s²", "1/s²", 1.0, "det A"),
    "eigenvalue_1_re": Column("1/s", "1/s", 1.0, "λ1 (the larger real part), real part"),
    "eigenvalue_1_im": Column("1/s", "1/s", 1.0, "λ1, imaginary part"),
    "eigenvalue_2_re": Column("1/s", "1/s", 1.0, "λ2, real part"),
    "eigenvalue_2_im": Column("1/s", "1/s", 1.0, "λ2, imaginary part"),
    "natural_frequency": Column("rad/s", "Hz", 1 / (2 * math.pi), "ωn = √det A"),
    "damping_ratio": Column("", "", 1.0, "ζ = −tr A / (2 ωn); above 1 when overdamped"),
    "stable": _text("true when both eigenvalues have negative real parts"),
    "yaw_rate_gain": Column("1/s", "1/s", 1.0, "steady r/δ"),
    "lateral_acceleration_gain": Column(
        "m/s²/rad", "g/deg", 1 / (STANDARD_GRAVITY * _DEG), "steady a_y/δ"
    ),
    "held_value": _text("the manoeuvre's held speed (m/s), radius (m) or steer angle (rad)"),
    "lateral_acceleration": Column("m/s²", "g", 1 / STANDARD_GRAVITY, "a_y = u r"),
    "slip_angle_difference": Column("rad", "deg", _DEG, "α1 − α2"),
    "ackermann_angle": Column("rad", "deg", _DEG, "l / R"),
    "parameter": _text("kart-file key, or a derived quantity"),
    "value": Column("", "", 1.0, "in SI (`unit` column)", digits=8),
    "engineering": _text("the value in engineering units, as tables show it"),
    "unit": _text("SI unit of `value`"),
    "source": _text("where the value came from: the file, --set, or derived"),
    "setup": _text("as `config`, made unique (#2) when a file is compared with itself"),
    "figure": _text("parameter key or figure name; @u= and @R= give the speed (m/s) or radius (m)"),
    "delta": Column("", "", 1.0, "value minus the base setup's, in the row's unit", digits=6),
    "derivative": Column("", "", 1.0, "dF/dp in SI units of the figure per SI unit of p", digits=6),
    "elasticity": Column("", "", 1.0, "(p/F) dF/dp: % change of the figure per % of p", digits=4),
    "method": _text("analytic, or central difference (Richardson-extrapolated)"),
    # Kart-file keys, as they appear in sweep columns.
    "mass": Column("kg", "kg"),
    "yaw_inertia": Column("kg m²", "kg m²"),
    "wheelbase": Column("m", "mm", 1e3),
    "cg_to_front_axle": Column("m", "mm", 1e3),
    "cg_to_rear_axle": Column("m", "mm", 1e3),
    "rear_weight_fraction": Column("", "%", 100.0),
    "rear_track": Column("m", "mm", 1e3),
    "front_cornering_stiffness": Column("N/rad", "N/deg", 1 / _DEG),
    "rear_cornering_stiffness": Column("N/rad", "N/deg", 1 / _DEG),
    "rear_slip_stiffness": Column("N", "N"),
    "front_track": Column("m", "mm", 1e3),
    "cg_height": Column("m", "mm", 1e3),
    "rolling_radius": Column("m", "mm", 1e3),
}

Value = str | float | bool | None


@dataclass
class Result:
    """What a command computed: rows of SI values under named columns."""

    title: str
    columns: Sequence[str]
    rows: list[dict[str, Value]]
    notes: list[str] = field(default_factory=list)
    #: Said on stderr: results outside the range the linear model is valid for.
    warnings: list[str] = field(default_factory=list)
    #: A table of another shape than a row per row (compare's pivot), given colour or not.
    layout: Callable[[bool], str] | None = None


def clean(value: object) -> Value:
    """A JSON-able value: Python floats, NaN and ±inf as None (does not exist)."""
    if value is None or isinstance(value, str | bool):
        return value
    if hasattr(value, "dtype") and value.dtype == bool:  # numpy bool
        return bool(value)
    number = float(value)  # type: ignore[arg-type]
    return number if math.isfinite(number) else None


def csv_cell(value: Value) -> str:
    """CSV text of one value: shortest round-trip floats, true/false, empty for missing."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if any(c in value for c in ',"\n\r'):
        return '"' + value.replace('"', '""') + '"'
    return value


def to_csv(result: Result) -> str:
    lines = [",".join(result.columns)]
    lines += [",".join(csv_cell(row[c]) for c in result.columns) for row in result.rows]
    return "\n".join(lines) + "\n"


def to_json(result: Result) -> str:
    import json

    rows = [
        json.dumps({c: row[c] for c in result.columns}, allow_nan=False, ensure_ascii=False)
        for row in result.rows
    ]
    return "[\n" + ",\n".join(rows) + ("\n]\n" if rows else "]\n")


def header(name: str) -> str:
    """Table header with its engineering unit, e.g. ``speed (km/h)``."""
    unit = COLUMNS[name].table_unit
    return f"{name} ({unit})" if unit else name


def table_cell(name: str, value: Value) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    column = COLUMNS[name]
    shown = value * column.scale
    return f"{shown:.{column.digits}g}" if shown != 0 else "0"


def to_table(result: Result, *, colour: bool) -> str:
    """A rich table as text; colour only for a terminal."""
    from rich.table import Table

    table = Table(title=result.title, title_justify="left", header_style="bold")
    # A column with no value in any row (radius in a constant-speed table) only
    # takes width from people; machine formats keep every column.
    shown = [c for c in result.columns if any(row[c] is not None for row in result.rows)]
    for name in shown:
        numeric = COLUMNS[name].si_unit != "" or name == "damping_ratio"
        table.add_column(header(name), justify="right" if numeric else "left")
    for row in result.rows:
        table.add_row(*(table_cell(c, row[c]) for c in shown))
    return as_text(table, *result.notes, colour=colour)


def as_text(table: object, *notes: str, colour: bool) -> str:
    """A rich renderable and plain notes as text at natural width; colour for a terminal."""
    from rich.console import Console

    buffer = io.StringIO()
    console = Console(file=buffer, force_terminal=colour, width=10_000, no_color=not colour)
    console.print(table, crop=False)
    for note in notes:
        console.print(note, highlight=False, markup=False)
    return "\n".join(line.rstrip() for line in buffer.getvalue().splitlines()) + "\n"


def largest_magnitude(rows: list[dict[str, Value]], column: str) -> float:
    """The largest |value| of a float column, 0 when it has none."""
    return max((abs(v) for r in rows if isinstance(v := r.get(column), float)), default=0.0)


def render(result: Result, fmt: str, *, colour: bool = False) -> str:
    """The result as text in ``fmt``: ``table``, ``csv`` or ``json``."""
    if fmt == "csv":
        return to_csv(result)
    if fmt == "json":
        return to_json(result)
    if result.layout is not None:
        return result.layout(colour)
    return to_table(result, colour=colour)
