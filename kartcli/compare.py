"""Setup comparison: key figures of several setups side by side, with deltas from the first.

Rows are long-form and SI (``setup, figure, value, delta, unit``); the table
pivots them into a column per setup. Figures evaluated at a speed or radius
carry it in their name, e.g. ``yaw_rate_gain@u=15`` (m/s) or ``intercept@R=20`` (m).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from kartcli import core
from kartcli.config import KEYS, KartConfig, geometry
from kartcli.manoeuvre import Manoeuvre
from kartcli.render import COLUMNS, Result, Value, as_text, clean

if TYPE_CHECKING:
    from rich.text import Text

COMPARE_COLUMNS = ("setup", "figure", "value", "delta", "unit")

Figure = Callable[[core.Kart], object]


@dataclass(frozen=True)
class KeyFigure:
    """One compared figure: its row name, the column it is an instance of, how to compute it."""

    name: str
    column: str  #: the COLUMNS entry giving units and meaning
    label: str  #: how the table names it
    compute: Figure
    rising: str | None = None  #: what an increase means, in words


def _at(
    figure: Callable[[core.Kart, float], object], value: float
) -> Callable[[core.Kart], object]:
    return lambda kart: figure(kart, value)


def key_figures(speeds: list[float], radii: list[float]) -> list[KeyFigure]:
    """The figures a race engineer compares, at the speeds and radii given (SI)."""
    towards = "towards understeer"
    figures = [
        KeyFigure(
            "understeer_gradient_ordinary",
            "understeer_gradient",
            "K0, ordinary vehicle",
            core.understeer_gradient_ordinary,
            towards,
        ),
    ]
    figures += [
        KeyFigure(
            f"understeer_gradient@u={u:g}",
            "understeer_gradient",
            f"K, constant speed {u * 3.6:g} km/h",
            _at(_constant_speed_gradient, u),
            towards,
        )
        for u in speeds
    ]
    figures.append(
        KeyFigure(
            "understeer_gradient_constant_steer",
            "understeer_gradient",
            "K, constant steer",
            lambda k: core.understeer_gradient(k, Manoeuvre.CONSTANT_STEER),
            towards,
        )
    )
    figures += [
        KeyFigure(
            f"intercept@R={R:g}",
            "intercept",
            f"α1 − α2 at a_y = 0, radius {R:g} m",
            _at(_radius_intercept, R),
            towards,
        )
        for R in radii
    ]
    figures += [
        KeyFigure(
            "locked_axle_coefficient",
            "locked_axle_coefficient",
            "locked-axle coefficient KR",
            core.locked_axle_coefficient,
        ),
        KeyFigure(
            "neutral_steer_speed",
            "neutral_steer_speed",
            "neutral-steer speed",
            core.neutral_steer_speed,
            "understeers up to a higher speed",
        ),
        KeyFigure(
            "critical_speed",
            "critical_speed",
            "critical speed, kart",
            core.critical_speed,
            "stable up to a higher speed",
        ),
        KeyFigure(
            "critical_speed_ordinary",
            "critical_speed",
            "critical speed, ordinary vehicle",
            lambda k: core.critical_speed(k.ordinary()),
            "stable up to a higher speed",
        ),
        KeyFigure(
            "characteristic_speed",
            "characteristic_speed",
            "characteristic speed",
            core.characteristic_speed,
            "peak yaw-rate gain at a higher speed",
        ),
    ]
    for u in speeds:
        at = f"{u * 3.6:g} km/h"
        figures += [
            KeyFigure(
                f"yaw_rate_gain@u={u:g}",
                "yaw_rate_gain",
                f"yaw-rate gain at {at}",
                _at(core.yaw_rate_gain, u),
                "more responsive",
            ),
            KeyFigure(
                f"natural_frequency@u={u:g}",
                "natural_frequency",
                f"natural frequency at {at}",
                _at(_natural_frequency, u),
                "quicker",
            ),
            KeyFigure(
                f"damping_ratio@u={u:g}",
                "damping_ratio",
                f"damping ratio at {at}",
                _at(_damping_ratio, u),
                "more damped",
            ),
        ]
    return figures


def _constant_speed_gradient(kart: core.Kart, u: float) -> object:
    return core.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=u)


def _radius_intercept(kart: core.Kart, R: float) -> object:
    return core.handling_line_intercept(kart, Manoeuvre.CONSTANT_RADIUS, radius=R)


def _natural_frequency(kart: core.Kart, u: float) -> object:
    return core.modes(kart, u).natural_frequency


def _damping_ratio(kart: core.Kart, u: float) -> object:
    return core.modes(kart, u).damping_ratio


def parameters(config: KartConfig) -> dict[str, float]:
    """Every numeric parameter of a setup in SI, the three ways of placing G included."""
    values = {**config.values, **geometry(config.kart)}
    return {key: values[key] for key in KEYS if key in values}


@dataclass
class Comparison:
    """The long-form result, and what the table needs to pivot it."""

    result: Result
    setups: list[str]
    labels: dict[str, str]  #: figure name → table label
    columns: dict[str, str]  #: figure name → COLUMNS entry
    rising: dict[str, str | None]


def compare(
    configs: list[KartConfig], speeds: list[float], radii: list[float], *, show_all: bool = False
) -> Comparison:
    """Rows for every setup: parameters that differ from BASE (all with ``show_all``), then
    the key figures; ``delta`` is the setup's value minus BASE's."""
    setups = _unique([c.label for c in configs])
    params = [parameters(c) for c in configs]
    shown = [k for k in KEYS if k in params[0] or any(k in p for p in params)]
    if not show_all:
        shown = [k for k in shown if len({p.get(k) for p in params}) > 1]
    figures = key_figures(speeds, radii)
    rows: list[dict[str, Value]] = []
    for setup, config, p in zip(setups, configs, params, strict=True):
        values: dict[str, Value] = {k: p.get(k) for k in shown}
        values.update({f.name: clean(f.compute(config.kart)) for f in figures})
        base = rows[: len(values)] if rows else None
        for i, (name, value) in enumerate(values.items()):
            reference = base[i]["value"] if base else value
            delta = (
                value - reference
                if isinstance(value, float) and isinstance(reference, float)
                else None
            )
            unit = COLUMNS[name if name in KEYS else _column(figures, name)].si_unit
            rows.append(
                {
                    "setup": setup,
                    "figure": name,
                    "value": value,
                    "delta": clean(delta),
                    "unit": unit,
                }
            )
    labels = {f.name: f.label for f in figures} | {k: k for k in shown}
    columns = {f.name: f.column for f in figures} | {k: k for k in shown}
    rising = {f.name: f.rising for f in figures} | dict.fromkeys(shown)
    result = Result("Setup comparison", COMPARE_COLUMNS, rows)
    return Comparison(result, setups, labels, columns, rising)


def _column(figures: list[KeyFigure], name: str) -> str:
    return next(f.column for f in figures if f.name == name)


def _unique(labels: list[str]) -> list[str]:
    """Setup labels made unique: a repeated name gets ``#2``, ``#3``."""
    seen: dict[str, int] = {}
    out = []
    for label in labels:
        seen[label] = seen.get(label, 0) + 1
        out.append(label if seen[label] == 1 else f"{label}#{seen[label]}")
    return out


def to_table(comparison: Comparison, *, colour: bool) -> str:
    """The comparison pivoted: a row per figure, value and signed delta per setup."""
    from rich.table import Table

    table = Table(title=comparison.result.title, title_justify="left", header_style="bold")
    table.add_column("figure")
    table.add_column("unit")
    base, *others = comparison.setups
    table.add_column(f"{base} (base)", justify="right")
    for setup in others:
        table.add_column(setup, justify="right")
        table.add_column(f"Δ {setup}", justify="left")
    by_figure: dict[str, dict[str, dict[str, Value]]] = {}
    for row in comparison.result.rows:
        by_figure.setdefault(str(row["figure"]), {})[str(row["setup"])] = row
    for name, cells in by_figure.items():
        column = COLUMNS[comparison.columns[name]]
        line: list[str | Text] = [
            comparison.labels[name],
            column.table_unit,
            _shown(cells[base]["value"], column.scale),
        ]
        for setup in others:
            line.append(_shown(cells[setup]["value"], column.scale))
            line.append(_delta(cells[setup]["delta"], column.scale, comparison.rising[name]))
        table.add_row(*line)
    return as_text(table, colour=colour)


def _shown(value: Value, scale: float) -> str:
    if isinstance(value, float):
        return f"{value * scale:.4g}"
    return "—" if value is None else str(value)


def _delta(delta: Value, scale: float, rising: str | None) -> Text:
    from rich.text import Text

    if not isinstance(delta, float):
        return Text("—")
    if delta == 0:
        return Text("0", style="dim")
    words = ""
    if rising:
        words = f" ({rising})" if delta > 0 else f" ({_opposite(rising)})"
    return Text(f"{delta * scale:+.4g}{words}", style="green" if delta > 0 else "red")


def _opposite(rising: str) -> str:
    opposites = {
        "towards understeer": "towards oversteer",
        "more responsive": "less responsive",
        "quicker": "slower",
        "more damped": "less damped",
        "stable up to a higher speed": "unstable from a lower speed",
        "understeers up to a higher speed": "understeers up to a lower speed",
        "peak yaw-rate gain at a higher speed": "peak yaw-rate gain at a lower speed",
    }
    return opposites[rising]
