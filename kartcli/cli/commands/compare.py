"""``kartcli compare``: setups side by side, with deltas from the first.

Rows are long-form and SI (``setup, figure, value, delta, unit``); the table
pivots them into a column per setup. Figures evaluated at a speed or radius
carry it in their name, e.g. ``yaw_rate_gain@u=15`` (m/s) or ``intercept@R=20`` (m).

A viscous coupling or a clutch makes some figures depend on the operating point
(docs/model.md, "Differentials"): when a setup has one, the constant-steer
gradient and the locked-axle coefficient are given at each speed, and with
``--lateral-acceleration`` every handling-line figure is taken at that lateral
acceleration (``understeer_gradient@u=15@ay=4.9``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Annotated

import typer

from kartcli.analysis.result import Result, Value, clean
from kartcli.cli.options import (
    Columns,
    FormatOption,
    Output,
    Strict,
    complete_config,
    destination,
    load,
    ramp_time,
    values,
)
from kartcli.cli.options import value as one_value
from kartcli.errors import InputError
from kartcli.inputs.columns import COLUMNS

if TYPE_CHECKING:
    from rich.text import Text

    from kartcli.analysis.compare import Direction, KeyFigure
    from kartcli.analysis.figures import Units
    from kartcli.inputs.karts import KartConfig

COMPARE_COLUMNS = ("setup", "figure", "value", "delta", "unit")
#: The step-steer ramp of the compared response time and overshoot unless --ramp-time says, s
#: (kartcli.analysis.compare.DEFAULT_RAMP_TIME, which this module does not import at start-up).
DEFAULT_RAMP_TIME = 0.1


def command(
    base: Annotated[
        str,
        typer.Argument(
            metavar="BASE",
            help="The setup the others are compared with.",
            autocompletion=complete_config,
        ),
    ],
    others: Annotated[
        list[str],
        typer.Argument(
            metavar="OTHER...", help="Setups to compare with BASE.", autocompletion=complete_config
        ),
    ],
    speed: Annotated[
        str, typer.Option(help="Speed(s) for K, gains and damping, e.g. 15 or 40,60km/h.")
    ] = "15 m/s",
    radius: Annotated[
        str | None, typer.Option(help="Radius/radii for the constant-radius intercept KR/R.")
    ] = None,
    lateral_acceleration: Annotated[
        str | None,
        typer.Option(
            help="Take the handling-line figures at this lateral acceleration, e.g. 0.4g; "
            "needed for a clutch differential, whose lines kink at R_lock."
        ),
    ] = None,
    show_all: Annotated[
        bool, typer.Option("--all", help="Show every parameter, not only those that differ.")
    ] = False,
    ramp: Annotated[
        str,
        typer.Option(
            "--ramp-time", help="Steer ramp of the step-steer response time and overshoot."
        ),
    ] = "0.1s",
    sets: Annotated[
        list[str] | None,
        typer.Option(
            "--set",
            metavar="KEY=VALUE",
            help="Override a key in every OTHER (not BASE) for this run (repeatable), e.g. "
            "kartcli compare reference reference --set rear_track=1.15; KEY+=VALUE, "
            "KEY-=VALUE and KEY*=FACTOR change the file's value (+=2% on a fraction is 2 "
            "percentage points).",
        ),
    ] = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Setups side by side: differing parameters and key figures, with deltas from BASE."""
    from kartcli.analysis.figure_points import distinct
    from kartcli.cli.writers import emit
    from kartcli.inputs.values import written_unit

    out = destination("compare", fmt, output, columns, strict)
    warn = out.warn
    # row names give each point in the unit its option was written in (@u=60km/h)
    units = {"speed": written_unit(speed, "speed")[0]}
    speeds = distinct(
        [float(u) for u in values(speed, "speed", "--speed", warn=warn)],
        "speed",
        "--speed",
        speed,
        units["speed"],
    )
    radii = []
    if radius:
        units["radius"] = written_unit(radius, "length")[0]
        given = [float(r) for r in values(radius, "length", "--radius", warn=warn)]
        radii = distinct(given, "radius", "--radius", radius, units["radius"])
    T = ramp_time(ramp, warn=warn)
    at = None
    if lateral_acceleration is not None:
        at = one_value(lateral_acceleration, "acceleration", "--lateral-acceleration", warn=warn)
        units["lateral_acceleration"] = written_unit(lateral_acceleration, "acceleration")[0]
    loaded = load(others, sets, warn=warn, base=base)
    configs = list(loaded)
    if sets:
        from kartcli.inputs.karts import assignment_label, parse_assignment

        changed = ", ".join(assignment_label(*parse_assignment(item)) for item in sets)
        configs[1:] = [replace(c, label=f"{c.label} ({changed})") for c in configs[1:]]
    found = rows(
        configs, speeds, radii, show_all=show_all, ramp=T, lateral_acceleration=at, units=units
    )
    emit(found, out, configs=loaded)


def parameters(config: KartConfig) -> dict[str, Value]:
    """Every numeric parameter of a setup in SI, the three ways of placing G and the three axle
    stiffnesses (however the file gave them) included, the differential, and the tyre
    blocks' coefficients (``rear_tyre.pDy1``)."""
    from kartcli.inputs.karts import KEYS, geometry, stiffnesses
    from kartcli.inputs.tyre_keys import COEFFICIENT_KEYS

    given: dict[str, Value] = {
        **config.values,
        **geometry(config.kart),
        **stiffnesses(config.kart),
        "differential": config.differential,
    }
    found = {key: given[key] for key in KEYS if key in given}
    for key, (block, coefficient) in COEFFICIENT_KEYS.items():
        if block in config.tyres and coefficient in config.tyres[block].coefficients:
            found[key] = config.tyres[block].coefficients[coefficient]
    return found


@dataclass
class Comparison:
    """The long-form result, and what the table needs to pivot it."""

    result: Result
    setups: list[str]
    labels: dict[str, str]  #: figure name → table label
    columns: dict[str, str]  #: figure name → COLUMNS entry
    directions: dict[str, Direction | None]


def rows(
    configs: list[KartConfig],
    speeds: list[float],
    radii: list[float],
    *,
    show_all: bool = False,
    ramp: float = DEFAULT_RAMP_TIME,
    lateral_acceleration: float | None = None,
    units: Units | None = None,
) -> Result:
    """Rows for every setup: parameters that differ from BASE (all with ``show_all``), then
    the key figures, named at their points in ``units`` (``@u=60km/h``), else in SI;
    ``delta`` is the setup's value minus BASE's. Its table is the pivot of :func:`to_table`.

    Raises
    ------
    InputError
        Naming ``--lateral-acceleration`` when a setup's differential needs it.
    """
    import numpy as np

    from kartcli.analysis.validity import UnreachableTurns
    from kartcli.inputs.karts import KEYS

    setups = _unique([c.label for c in configs])
    params = [parameters(c) for c in configs]
    shown = list(dict.fromkeys(k for p in params for k in p))
    shown = [k for k in (*KEYS, *COLUMNS) if k in shown]  # in the key table's order
    if not show_all:
        shown = [k for k in shown if len({p.get(k) for p in params}) > 1]
    from kartcli import dynamics
    from kartcli.analysis import compare
    from kartcli.inputs.nonlinear_kart import missing, nonlinear_kart

    curved = any(compare.bends_lines(c.kart) for c in configs)
    # the limit figures where a setup has the nonlinear model's keys; none for the others
    nonlinear = [None if missing(c.values, c.tyres) else nonlinear_kart(c) for c in configs]
    figures = compare.key_figures(
        speeds,
        radii,
        ramp,
        lateral_acceleration=lateral_acceleration,
        at_speeds=curved,
        units=units,
        limit=any(k is not None for k in nonlinear),
    )
    found: list[dict[str, Value]] = []
    for setup, config, p, limit in zip(setups, configs, params, nonlinear, strict=True):
        entries: dict[str, Value] = {k: p.get(k) for k in shown}
        try:
            entries.update(compare.values(figures, config.kart, limit))
        except dynamics.OperatingPointError as error:
            raise InputError(f"{setup}: {error}; give --lateral-acceleration") from None
        base = found[: len(entries)] if found else None
        for i, (name, value) in enumerate(entries.items()):
            reference = base[i]["value"] if base else value
            delta = (
                value - reference
                if isinstance(value, float) and isinstance(reference, float)
                else None
            )
            unit = COLUMNS[name if name in shown else _column(figures, name)].si_unit
            found.append(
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
    directions = {f.name: f.direction for f in figures} | dict.fromkeys(shown)
    beyond = UnreachableTurns("understeer gradients and yaw-rate gains")
    for setup, config in zip(setups, configs, strict=True):
        beyond.add(setup, config.kart, np.asarray(speeds))
    result = Result("Setup comparison", COMPARE_COLUMNS, found, warnings=beyond.warnings())
    comparison = Comparison(result, setups, labels, columns, directions)
    result.layout = lambda colour: to_table(comparison, colour=colour)
    return result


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
    """The comparison pivoted: a row per figure, value and signed delta per setup.

    On a terminal too narrow for a column of values and one of deltas per
    setup, each setup's delta goes under its value, in one column.
    """
    from rich.text import Text

    from kartcli.cli.render import WIDTH, fitted_text
    from kartcli.inputs.columns import scaled

    width = WIDTH.get()
    base, *others = comparison.setups
    by_figure: dict[str, dict[str, dict[str, Value]]] = {}
    for row in comparison.result.rows:
        by_figure.setdefault(str(row["figure"]), {})[str(row["setup"])] = row
    lines: list[tuple[str, str, str, list[tuple[str, Text]]]] = []
    for name, cells in by_figure.items():
        column = COLUMNS[comparison.columns[name]]
        setups = [
            (
                scaled(cells[setup]["value"], column.scale),
                _delta(cells[setup]["delta"], column.scale, comparison.directions[name]),
            )
            for setup in others
        ]
        lines.append(
            (
                comparison.labels[name],
                column.table_unit,
                scaled(cells[base]["value"], column.scale),
                setups,
            )
        )
    title = comparison.result.title
    headers = ["figure", "unit", f"{base} (base)"]
    for setup in others:
        headers += [setup, f"Δ {setup}"]
    wide = [
        [label, unit, value, *(c for pair in setups for c in pair)]
        for label, unit, value, setups in lines
    ]
    shape = {
        "names": headers,
        "ranks": [3, 1, 3, *([2, 1] * len(others))],
        "right": [False, False, True, *([True, False] * len(others))],
    }
    if width is not None:
        from kartcli.cli.render import fit

        plain = [[getattr(c, "plain", c) for c in row] for row in wide]
        sizes = fit(headers, plain, shape["ranks"], width)  # type: ignore[arg-type]
        if sizes is not None and not all(sizes):
            headers = ["figure", "unit", f"{base} (base)", *(f"{s}\nΔ {s}" for s in others)]
            wide = [
                [label, unit, value, *(Text(f"{v}\n").append_text(d) for v, d in setups)]
                for label, unit, value, setups in lines
            ]
            shape = {
                "names": headers,
                "ranks": [3, 1, 3, *([2] * len(others))],
                "right": [False, False, True, *([True] * len(others))],
            }
    return fitted_text(title, headers, wide, colour=colour, width=width, **shape)  # type: ignore[arg-type]


def _delta(delta: Value, scale: float, direction: Direction | None) -> Text:
    from rich.text import Text

    if not isinstance(delta, float):
        return Text("—")
    if delta == 0:
        return Text("0", style="dim")
    words = f" ({direction[0] if delta > 0 else direction[1]})" if direction else ""
    return Text(f"{delta * scale:+.4g}{words}", style="green" if delta > 0 else "red")
