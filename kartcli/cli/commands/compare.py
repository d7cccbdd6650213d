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

from collections.abc import Callable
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
from kartcli.inputs.units import KMH, STANDARD_GRAVITY
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    from rich.text import Text

    from kartcli import dynamics
    from kartcli.inputs.karts import KartConfig

COMPARE_COLUMNS = ("setup", "figure", "value", "delta", "unit")
#: The step-steer ramp of the compared response time and overshoot unless --ramp-time says, s.
DEFAULT_RAMP_TIME = 0.1
#: Differentials whose handling lines are straight, so that no figure needs a point on them.
_STRAIGHT = ("locked", "open")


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
            "kartcli compare reference reference --set rear_track=1.15.",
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

    out = destination("compare", fmt, output, columns, strict)
    warn = out.warn
    speeds = distinct(
        [float(u) for u in values(speed, "speed", "--speed", warn=warn)], "speed", "--speed", speed
    )
    radii = []
    if radius:
        given = [float(r) for r in values(radius, "length", "--radius", warn=warn)]
        radii = distinct(given, "radius", "--radius", radius)
    T = ramp_time(ramp, warn=warn)
    at = None
    if lateral_acceleration is not None:
        at = one_value(lateral_acceleration, "acceleration", "--lateral-acceleration", warn=warn)
    loaded = load(others, sets, warn=warn, base=base)
    configs = list(loaded)
    if sets:
        changed = ", ".join(sets)
        configs[1:] = [replace(c, label=f"{c.label} ({changed})") for c in configs[1:]]
    found = rows(configs, speeds, radii, show_all=show_all, ramp=T, lateral_acceleration=at)
    emit(found, out, configs=loaded)


Figure = Callable[["dynamics.Kart"], object]
#: What an increase and a decrease of a figure mean, in words.
Direction = tuple[str, str]

UNDERSTEER: Direction = ("towards understeer", "towards oversteer")
STABLE: Direction = ("stable up to a higher speed", "unstable from a lower speed")
QUICKER: Direction = ("quicker", "slower")

#: The figures compared at each speed: the registry name, how the table names it at the
#: speed ``{at}``, and what a rise and a fall mean (the step metrics for --ramp-time's ramp).
AT_EACH_SPEED: tuple[tuple[str, str, Direction], ...] = (
    ("yaw_rate_gain", "yaw-rate gain at {at}", ("more responsive", "less responsive")),
    ("natural_frequency", "natural frequency at {at}", QUICKER),
    ("damping_ratio", "damping ratio at {at}", ("more damped", "less damped")),
    (
        "yaw_rate_response_time",
        "yaw-rate response time at {at} (step steer)",
        ("slower", "quicker"),
    ),
    (
        "yaw_rate_overshoot",
        "yaw-rate overshoot at {at} (step steer)",
        ("more overshoot", "less overshoot"),
    ),
    (
        "yaw_rate_peak_ratio",
        "yaw-rate resonance peak ratio at {at}",
        ("more resonant", "less resonant"),
    ),
    ("yaw_rate_phase_1hz", "yaw-rate phase at 1 Hz at {at}", ("less lag", "more lag")),
    ("yaw_rate_bandwidth", "yaw-rate bandwidth at {at}", QUICKER),
)


@dataclass(frozen=True)
class KeyFigure:
    """One compared figure: its row name, the column it is an instance of, how to compute it."""

    name: str
    column: str  #: the COLUMNS entry giving units and meaning
    label: str  #: how the table names it
    compute: Figure
    direction: Direction | None = None


def _of(
    name: str,
    manoeuvre: Manoeuvre = Manoeuvre.CONSTANT_SPEED,
    *,
    ordinary: bool = False,
    ramp: float | None = None,
    **operating_point: float | None,
) -> Figure:
    """A figure of the registry, for the kart or its ordinary counterpart, at one point
    (operating variables given as None are left out); ``ramp`` (s) sets the step-steer
    test of the step metrics."""
    point = {k: v for k, v in operating_point.items() if v is not None}

    def compute(kart: dynamics.Kart) -> object:
        from kartcli.analysis.figures import DEFAULT_TEST, evaluate_at

        test = DEFAULT_TEST if ramp is None else DEFAULT_TEST._replace(ramp_time=ramp)
        vehicle = kart.ordinary() if ordinary else kart
        return evaluate_at(name, vehicle, manoeuvre, point, test)

    return compute


def _ordinary_gradient(kart: dynamics.Kart) -> object:
    from kartcli import dynamics

    return dynamics.understeer_gradient_ordinary(kart)


def key_figures(
    speeds: list[float],
    radii: list[float],
    ramp: float = DEFAULT_RAMP_TIME,
    *,
    lateral_acceleration: float | None = None,
    at_speeds: bool = False,
) -> list[KeyFigure]:
    """The figures a race engineer compares, at the speeds and radii given (SI), the step
    metrics for a steer ramp of ``ramp`` s.

    ``at_speeds`` gives the constant-steer gradient and the locked-axle
    coefficient at each speed (a viscous coupling's depend on it), and
    ``lateral_acceleration`` (m/s²) takes every handling-line figure there.
    """
    from kartcli.analysis.figure_points import label

    steer, radius = Manoeuvre.CONSTANT_STEER, Manoeuvre.CONSTANT_RADIUS
    gradient = "understeer_gradient"
    at_speeds = at_speeds or lateral_acceleration is not None
    said = ""
    ay = {} if lateral_acceleration is None else {"lateral_acceleration": lateral_acceleration}
    if lateral_acceleration is not None:
        said = f" at {lateral_acceleration / STANDARD_GRAVITY:.3g} g"
    figures = [
        KeyFigure(
            "understeer_gradient_ordinary",
            gradient,
            "K0, ordinary vehicle",
            _ordinary_gradient,
            UNDERSTEER,
        )
    ]
    figures += [
        KeyFigure(
            label(gradient, {"speed": u, **ay}),
            gradient,
            f"K, constant speed {u * KMH:g} km/h{said}",
            _of(gradient, speed=u, lateral_acceleration=lateral_acceleration),
            UNDERSTEER,
        )
        for u in speeds
    ]
    if at_speeds:
        figures += [
            KeyFigure(
                label(f"{gradient}_constant_steer", {"speed": u, **ay}),
                gradient,
                f"K, constant steer, at {u * KMH:g} km/h{said}",
                _of(gradient, steer, speed=u, lateral_acceleration=lateral_acceleration),
                UNDERSTEER,
            )
            for u in speeds
        ]
    else:
        figures.append(
            KeyFigure(
                f"{gradient}_constant_steer",
                gradient,
                "K, constant steer",
                _of(gradient, steer),
                UNDERSTEER,
            )
        )
    figures += [
        KeyFigure(
            label("intercept", {"radius": R, **ay}),
            "intercept",
            f"α1 − α2 at a_y = 0, radius {R:g} m{said}",
            _of("intercept", radius, radius=R, lateral_acceleration=lateral_acceleration),
            UNDERSTEER,
        )
        for R in radii
    ]
    if at_speeds:
        figures += [
            KeyFigure(
                label("locked_axle_coefficient", {"speed": u, **ay}),
                "locked_axle_coefficient",
                f"locked-axle coefficient KR at {u * KMH:g} km/h{said}",
                _of("locked_axle_coefficient", speed=u, lateral_acceleration=lateral_acceleration),
            )
            for u in speeds
        ]
    else:
        figures.append(
            KeyFigure(
                "locked_axle_coefficient",
                "locked_axle_coefficient",
                "locked-axle coefficient KR",
                _of("locked_axle_coefficient"),
            )
        )
    figures += [
        KeyFigure(
            "neutral_steer_speed",
            "neutral_steer_speed",
            "neutral-steer speed",
            _of("neutral_steer_speed"),
            ("understeers up to a higher speed", "understeers up to a lower speed"),
        ),
        KeyFigure(
            "critical_speed",
            "critical_speed",
            "critical speed, kart",
            _of("critical_speed"),
            STABLE,
        ),
        KeyFigure(
            "critical_speed_ordinary",
            "critical_speed",
            "critical speed, ordinary vehicle",
            _of("critical_speed", ordinary=True),
            STABLE,
        ),
        KeyFigure(
            "characteristic_speed",
            "characteristic_speed",
            "characteristic speed",
            _of("characteristic_speed"),
            ("peak yaw-rate gain at a higher speed", "peak yaw-rate gain at a lower speed"),
        ),
    ]
    for u in speeds:
        at = f"{u * KMH:g} km/h"
        figures += [
            KeyFigure(
                label(name, {"speed": u}),
                name,
                words.format(at=at),
                _of(name, ramp=ramp, speed=u),
                direction,
            )
            for name, words, direction in AT_EACH_SPEED
        ]
    return figures


def parameters(config: KartConfig) -> dict[str, Value]:
    """Every numeric parameter of a setup in SI, the three ways of placing G and the three axle
    stiffnesses (however the file gave them) included, and the differential."""
    from kartcli.inputs.karts import KEYS, geometry, stiffnesses

    given: dict[str, Value] = {
        **config.values,
        **geometry(config.kart),
        **stiffnesses(config.kart),
        "differential": config.differential,
    }
    return {key: given[key] for key in KEYS if key in given}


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
) -> Result:
    """Rows for every setup: parameters that differ from BASE (all with ``show_all``), then
    the key figures; ``delta`` is the setup's value minus BASE's. Its table is the pivot
    of :func:`to_table`.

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
    shown = [k for k in KEYS if k in params[0] or any(k in p for p in params)]
    if not show_all:
        shown = [k for k in shown if len({p.get(k) for p in params}) > 1]
    from kartcli import dynamics

    curved = any(c.kart.differential not in _STRAIGHT for c in configs)
    figures = key_figures(
        speeds, radii, ramp, lateral_acceleration=lateral_acceleration, at_speeds=curved
    )
    found: list[dict[str, Value]] = []
    for setup, config, p in zip(setups, configs, params, strict=True):
        entries: dict[str, Value] = {k: p.get(k) for k in shown}
        try:
            entries.update({f.name: clean(f.compute(config.kart)) for f in figures})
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
            unit = COLUMNS[name if name in KEYS else _column(figures, name)].si_unit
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
