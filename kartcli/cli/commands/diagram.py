"""``kartcli diagram``: handling diagrams and K against speed, as plots or points.

Every point is a steady state of the state equations (``dynamics.steady_turn``)
at the speed and steer angle that give the requested lateral acceleration
while holding the manoeuvre's variable; the points therefore lie on the lines
of docs/model.md ("Steady state": slope K, the manoeuvre's intercept) without
being drawn from them. Plots follow the paper: a_y/g upwards, α1 − α2 to the
left, the Ackermann angle l/R to the right, kart solid, ordinary dashed.
"""

from __future__ import annotations

import math
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.analysis.result import Result, Value, clean, largest_magnitude
from kartcli.cli.options import (
    HELD_DEFAULTS,
    Columns,
    Configs,
    Dpi,
    ManoeuvreOption,
    Sets,
    Size,
    Strict,
    destination,
    held,
    load,
    value,
    values,
)
from kartcli.errors import InputError
from kartcli.inputs.units import DEGREE, KMH, STANDARD_GRAVITY
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli import dynamics
    from kartcli.inputs.karts import KartConfig

HANDLING_COLUMNS = (
    "config",
    "model",
    "manoeuvre",
    "held_value",
    "lateral_acceleration",
    "slip_angle_difference",
    "ackermann_angle",
    "steer_angle",
    "speed",
    "radius",
)
GRADIENT_COLUMNS = ("config", "model", "speed", "understeer_gradient")

#: Points along each handling line.
POINTS = 41
#: Speeds of K against u, m/s: from START, every STEP, to STOP or on past the
#: critical and neutral-steer speeds of the karts, so that both are on the plot.
GRADIENT_SPEEDS = (5.0, 40.0, 0.25)
#: Figure sizes, inches, when --size is not given.
HANDLING_SIZE = (9.0, 5.2)
GRADIENT_SIZE = (7.5, 5.2)
#: Slowest speed the default K range of a K-against-u plot is fitted to, m/s (30 km/h):
#: below it K of a kart grows as 1/u² (KR/u² of docs/model.md), to 15 deg/g at the 18 km/h
#: the curves start at, and would flatten every curve at racing speeds.
RACING_SPEED = 30 / KMH


class DiagramKind(StrEnum):
    """What ``diagram`` draws: the handling lines of a manoeuvre, or K against speed."""

    handling = "handling"
    gradient_vs_speed = "gradient-vs-speed"


class DiagramFormat(StrEnum):
    """What ``diagram`` writes: its points (csv, json) or its plot (png, svg, pdf)."""

    csv = "csv"
    json = "json"
    png = "png"
    svg = "svg"
    pdf = "pdf"


def command(
    configs: Configs,
    kind: Annotated[
        DiagramKind, typer.Option(help="handling (a_y/g against α1 − α2 and l/R) or K against u.")
    ] = DiagramKind.handling,
    manoeuvre: ManoeuvreOption = Manoeuvre.CONSTANT_SPEED,
    speed: Annotated[
        str | None,
        typer.Option(
            help="Held speeds (default 8,12,16 m/s); for gradient-vs-speed the range "
            "(default 5:40:0.25 m/s, longer to reach a critical or neutral-steer speed)."
        ),
    ] = None,
    radius: Annotated[str | None, typer.Option(help="Held radii (default 10,20,40 m).")] = None,
    steer: Annotated[
        str | None, typer.Option(help="Held steer angles (default 1,2,3 deg).")
    ] = None,
    max_lateral_acceleration: Annotated[
        str, typer.Option(help="Top of the lines, e.g. 0.5g or 4.9 m/s2.")
    ] = "0.5g",
    lateral_acceleration: Annotated[
        str | None,
        typer.Option(
            help="For gradient-vs-speed: the lateral acceleration at which K is taken, e.g. "
            "0.3g; needed for a clutch differential, whose constant-speed line kinks."
        ),
    ] = None,
    ylim: Annotated[
        str | None,
        typer.Option(
            "--ylim",
            metavar="LO:HI",
            help="For gradient-vs-speed: the K axis, deg/g unless a unit is given "
            "(-1:3, -1:3deg/g, -0.002:0.005rad/(m/s2)); by default K from 30 km/h up.",
        ),
    ] = None,
    sets: Sets = None,
    fmt: Annotated[
        DiagramFormat | None,
        typer.Option(
            "--format",
            "-f",
            case_sensitive=False,
            help="csv/json: the points (SI) instead of a plot; png/svg/pdf: the plot. "
            "By default the -o suffix's.",
        ),
    ] = None,
    output: Annotated[
        Path | None,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="The plot (.png, .svg, .pdf) or the points (.csv, .json); - is stdout.",
        ),
    ] = None,
    dpi: Dpi = None,
    size: Size = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Handling diagrams (the paper's Figs. 5-7) and K against speed (Fig. 3), as plots or data."""
    from kartcli.cli.writers import emit

    out = destination(
        "diagram",
        fmt,
        output,
        columns,
        strict,
        formats=tuple(DiagramFormat),
        default=None,  # a plot, named by the -o suffix
        dpi=dpi,
        size=size,
        plot_size=GRADIENT_SIZE if kind is DiagramKind.gradient_vs_speed else HANDLING_SIZE,
    )
    warn = out.warn
    limits = None
    if ylim is not None:
        if kind is not DiagramKind.gradient_vs_speed:
            raise InputError("--ylim is for --kind gradient-vs-speed (the K axis)")
        if out.plot is None:
            raise InputError(f"--ylim applies to a plot, not to --format {out.format}")
        limits = y_limits(ylim)
    if kind is DiagramKind.gradient_vs_speed:
        if manoeuvre is not Manoeuvre.CONSTANT_SPEED:
            raise InputError(
                "--kind gradient-vs-speed is K of the constant-speed manoeuvre; "
                f"--manoeuvre {manoeuvre.value} does not apply"
            )
        if radius is not None or steer is not None:
            raise InputError("--kind gradient-vs-speed takes --speed only")
        speeds = values(speed, "speed", "--speed", warn=warn) if speed is not None else None
        at = None
        if lateral_acceleration is not None:
            option = "--lateral-acceleration"
            at = value(lateral_acceleration, "acceleration", option, warn=warn)
    else:
        if lateral_acceleration is not None:
            raise InputError(
                "--lateral-acceleration is for --kind gradient-vs-speed; a handling diagram "
                "runs to --max-lateral-acceleration"
            )
        given = {"speed": speed, "radius": radius, "steer_angle": steer}
        # a handling diagram is drawn for a left turn, so steer angles are positive too
        lines = held(manoeuvre, given, HELD_DEFAULTS, warn=warn, positive_steer=True)
        option = "--max-lateral-acceleration"
        top = value(max_lateral_acceleration, "acceleration", option, warn=warn)
    karts = load(configs, sets, warn=warn)
    if kind is DiagramKind.gradient_vs_speed:
        along = gradient_speeds(karts, at) if speeds is None else speeds
        # the default range runs past u_cr on purpose, to show it: no warning for that
        result = gradient_curves(karts, along, at, warn_unreachable=speeds is not None)
    else:
        result = handling_lines(karts, manoeuvre, [float(v) for v in lines], top)
    if out.plot is None:
        emit(result, out, configs=karts)
        return
    figure_size = out.plot.size
    names = display_names(karts)
    if kind is DiagramKind.gradient_vs_speed:
        marks = marked_speeds(karts, at)

        def draw() -> Any:
            return gradient_diagram(result, marks, names, figure_size, limits)
    else:
        kinks = [row for row in result.rows if row.get("_kink")]

        def draw() -> Any:
            return handling_diagram(result, manoeuvre.value, names, figure_size, kinks)

    result.drawing = draw
    emit(result, out, configs=karts)


def y_limits(text: str) -> tuple[float, float]:
    """``--ylim LO:HI``: the K axis in deg/g. A bare number is deg/g; a unit after HI is
    LO's too when LO has none (``-1:3deg/g``); each may have its own (``-1deg/g:0.005rad/g``).
    """
    from kartcli.inputs.columns import parse_value
    from kartcli.inputs.units import UnitError, split_number

    expected = "expected LO:HI in deg/g, e.g. -1:3 or -0.002:0.005rad/(m/s2)"
    parts = text.split(":")
    split = [split_number(part) for part in parts]
    if len(parts) != 2 or None in split:
        raise InputError(f"--ylim {text!r}: {expected}")
    (low, low_unit), (high, high_unit) = split  # type: ignore[misc]
    per_deg_g = STANDARD_GRAVITY / DEGREE  # deg/g per rad/(m/s²)
    ends = []
    for number, unit in ((low, low_unit or high_unit), (high, high_unit)):
        if not unit:  # a bare number is deg/g here, the plot's unit
            ends.append(float(number))
            continue
        try:
            ends.append(parse_value("understeer_gradient", f"{number} {unit}") * per_deg_g)
        except UnitError as error:
            raise InputError(f"--ylim {text!r}: {error}") from None
    if not ends[0] < ends[1]:
        raise InputError(f"--ylim {text!r}: LO must be below HI")
    return ends[0], ends[1]


def display_names(configs: list[KartConfig]) -> dict[str, str]:
    """What a plot calls each config: the file's ``name``, else its label."""
    from kartcli.cli.plotting import config_names

    return config_names(configs)


def gradient_speeds(
    configs: list[KartConfig], lateral_acceleration: float | None = None
) -> npt.NDArray[np.float64]:
    """The default speeds of K against u (:data:`GRADIENT_SPEEDS`), on past the karts'
    critical and neutral-steer speeds, to the next 5 m/s above 1.1 times the highest."""
    import math

    import numpy as np

    start, stop, step = GRADIENT_SPEEDS
    marked = marked_speeds(configs, lateral_acceleration).values()
    marks = [u for speeds in marked for u in speeds.values()]
    if marks:
        stop = max(stop, 5 * math.ceil(1.1 * max(marks) / 5))
    return np.asarray(start + step * np.arange(round((stop - start) / step) + 1), dtype=float)


def operating_points(
    kart: dynamics.Kart,
    manoeuvre: Manoeuvre,
    held_value: float,
    lateral_acceleration: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Speed and steer angle of the steady turns at ``lateral_acceleration`` (SI).

    Constant speed: ``δ = a_y / (a_y/δ gain)``; constant radius: ``u = √(a_y R)``
    and the same gain; constant steer: ``u² = a_y (l + KR) / (δ − K0 a_y)``,
    which exists only while ``δ > K0 a_y``. Points with no steady turn are NaN.
    """
    import numpy as np

    from kartcli import dynamics

    a_y = lateral_acceleration
    if manoeuvre is Manoeuvre.CONSTANT_STEER:
        delta = np.full_like(a_y, held_value)
        K0 = dynamics.understeer_gradient_ordinary(kart)
        KR = dynamics.locked_axle_coefficient(kart)
        with np.errstate(divide="ignore", invalid="ignore"):
            u_squared = a_y * (kart.l + KR) / (held_value - K0 * a_y)
        speed = np.sqrt(np.where(u_squared > 0, u_squared, np.nan))
        return speed, delta
    if manoeuvre is Manoeuvre.CONSTANT_SPEED:
        speed = np.full_like(a_y, held_value)
    else:
        speed = np.sqrt(a_y * held_value)
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = a_y / np.asarray(dynamics.lateral_acceleration_gain(kart, speed))
    return speed, delta


def handling_lines(
    configs: list[KartConfig],
    manoeuvre: Manoeuvre,
    held_values: list[float],
    max_lateral_acceleration: float,
) -> Result:
    """The handling-diagram points of every config, held value and model."""
    import numpy as np

    from kartcli import dynamics
    from kartcli.analysis.validity import UnreachableTurns, small_angle_warnings

    grid = np.linspace(0.0, max_lateral_acceleration, POINTS)
    found: list[dict[str, Value]] = []
    beyond = UnreachableTurns("handling-line points")
    for config in configs:
        for held_value in held_values:
            for model, kart in config.models():
                kink = _kink(kart, manoeuvre, held_value, max_lateral_acceleration)
                a_y = grid if kink is None else np.sort(np.append(grid, kink))
                turn: dynamics.SteadyTurn | dynamics.Turn
                if kart.differential in (dynamics.Differential.LOCKED, dynamics.Differential.OPEN):
                    speed, delta = operating_points(kart, manoeuvre, held_value, a_y)
                    turn = dynamics.steady_turn(kart, speed, delta)
                    radius = None
                else:
                    point = {manoeuvre.held: held_value, "lateral_acceleration": a_y}
                    turn = dynamics.turn(kart, **point, unstable=True)  # type: ignore[arg-type]
                    speed = np.asarray(turn.speed)
                    delta = np.broadcast_to(np.asarray(turn.steer_angle), a_y.shape)
                    radius = np.asarray(turn.radius)
                difference = np.asarray(turn.front_slip_angle) - np.asarray(turn.rear_slip_angle)
                if manoeuvre is Manoeuvre.CONSTANT_RADIUS:
                    # the held radius as given, not u/r rounded on the way back
                    radii = np.full_like(a_y, held_value)
                    ackermann = np.full_like(a_y, kart.l / held_value)
                else:
                    radii = np.broadcast_to(np.asarray(turn.radius), a_y.shape)
                    # l/R as l r / u: zero, not undefined, on the straight line at a_y = 0
                    with np.errstate(divide="ignore", invalid="ignore"):
                        ackermann = kart.l * np.asarray(turn.yaw_rate) / speed
                # no steady turn there: past the constant-steer limit, or at rest
                shown = np.isfinite(delta) & (speed > 0)
                beyond.add(
                    f"{config.label} ({model})",
                    kart,
                    speed[shown],
                    radius=None if radius is None else radius[shown],
                )
                for i in np.flatnonzero(shown):
                    found.append(
                        {
                            "config": config.label,
                            "model": model,
                            "manoeuvre": manoeuvre.value,
                            "held_value": held_value,
                            "lateral_acceleration": clean(np.asarray(turn.lateral_acceleration)[i]),
                            "slip_angle_difference": clean(difference[i]),
                            "ackermann_angle": clean(ackermann[i]),
                            "steer_angle": clean(delta[i]),
                            "speed": clean(speed[i]),
                            "radius": clean(radii[i]),
                        }
                    )
                    if kink is not None and a_y[i] == kink and model == "kart":
                        found[-1]["_kink"] = True
    warnings = beyond.warnings() + small_angle_warnings(
        largest_magnitude(found, "steer_angle"),
        largest_magnitude(found, "slip_angle_difference"),
        largest_magnitude(found, "lateral_acceleration"),
    )
    title = f"Handling diagram, {manoeuvre.value}"
    return Result(title, HANDLING_COLUMNS, found, warnings=warnings)


def _kink(kart: dynamics.Kart, manoeuvre: Manoeuvre, held_value: float, top: float) -> float | None:
    """The lateral acceleration at which a clutch's handling line crosses R_lock, if below ``top``.

    Constant speed u: ``a_y = u² / R_lock``. Constant steer δ: on the locked side
    ``δ = (l + KR) / R_lock + K0 a_y``. A constant-radius line keeps to one side.
    """
    import math

    from kartcli import dynamics

    if kart.differential is not dynamics.Differential.CLUTCH:
        return None
    R_lock = float(dynamics.lock_radius(kart))
    if not 0 < R_lock < math.inf:
        return None
    if manoeuvre is Manoeuvre.CONSTANT_SPEED:
        kink: float = held_value**2 / R_lock
    elif manoeuvre is Manoeuvre.CONSTANT_STEER:
        K0 = float(dynamics.understeer_gradient_ordinary(kart))
        KR = float(dynamics.locked_axle_coefficient(kart, radius=R_lock))  # the spool's
        kink = (held_value - (float(kart.l) + KR) / R_lock) / K0 if K0 != 0 else math.nan
    else:
        return None
    return kink if 0 < kink < top else None


def marked_speeds(
    configs: list[KartConfig], lateral_acceleration: float | None = None
) -> dict[str, dict[str, float]]:
    """The neutral-steer and critical speeds of each kart that has them, to mark on the
    K-against-u plot, m/s: ``{label: {"neutral steer": u*, "critical": u_crit}}``.

    A clutch's curve at ``lateral_acceleration`` crosses zero at u* only if it
    is locked there, in a turn at least R_lock wide.
    """
    from kartcli import dynamics

    marks = {}
    for c in configs:
        u_star = clean(dynamics.neutral_steer_speed(c.kart))
        if isinstance(u_star, float) and c.kart.differential is dynamics.Differential.CLUTCH:
            assert lateral_acceleration is not None
            if u_star**2 / lateral_acceleration < float(dynamics.lock_radius(c.kart)):
                u_star = None
        found = {"neutral steer": u_star, "critical": clean(dynamics.critical_speed(c.kart))}
        marks[c.label] = {name: u for name, u in found.items() if isinstance(u, float)}
    return marks


def gradient_curves(
    configs: list[KartConfig],
    speeds: npt.NDArray[np.float64],
    lateral_acceleration: float | None = None,
    *,
    warn_unreachable: bool = True,
) -> Result:
    """K against u for the constant-speed manoeuvre (the paper's Fig. 3), at
    ``lateral_acceleration`` (m/s²) where the differential kinks the line.

    With ``warn_unreachable``, speeds at or above a critical speed are warned of.

    Raises
    ------
    InputError
        Naming ``--lateral-acceleration`` for a clutch differential without it.
    """
    import numpy as np

    from kartcli import dynamics
    from kartcli.analysis.validity import UnreachableTurns

    found: list[dict[str, Value]] = []
    beyond = UnreachableTurns("understeer gradients")
    for config in configs:
        for model, kart in config.models():
            try:
                K = dynamics.understeer_gradient(
                    kart,
                    Manoeuvre.CONSTANT_SPEED,
                    speed=speeds,
                    lateral_acceleration=lateral_acceleration,
                )
            except dynamics.OperatingPointError as error:
                raise InputError(f"{config.label}: {error}; give --lateral-acceleration") from None
            with np.errstate(divide="ignore"):
                radius = None if lateral_acceleration is None else speeds**2 / lateral_acceleration
            beyond.add(f"{config.label} ({model})", kart, speeds, radius=radius)
            found += [
                {
                    "config": config.label,
                    "model": model,
                    "speed": float(u),
                    "understeer_gradient": clean(k),
                }
                for u, k in zip(speeds, np.broadcast_to(K, speeds.shape), strict=True)
            ]
    title = "Understeer gradient against speed"
    warnings = beyond.warnings() if warn_unreachable else []
    return Result(title, GRADIENT_COLUMNS, found, warnings=warnings)


def held_label(manoeuvre: str, value: float) -> str:
    """The held value as people say it: ``u = 43 km/h``, ``R = 20 m``, ``δ = 2°``."""
    if manoeuvre == "constant-speed":
        return f"u = {value * KMH:.3g} km/h"
    if manoeuvre == "constant-radius":
        return f"R = {value:.3g} m"
    return f"δ = {value / DEGREE:.3g}°"


MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def handling_diagram(
    result: Result,
    manoeuvre: str,
    names: dict[str, str],
    size: tuple[float, float] | None,
    kinks: list[dict[str, Value]] | None = None,
) -> Any:
    """A figure with α1 − α2 (left, growing leftwards) and l/R (right) against a_y/g.

    One config: a colour per held value. Several: a colour per config and a
    marker per held value at the top of each line. The legend, below the axes,
    names the configs by their ``name`` and the held values. ``kinks`` are
    points where a clutch's line crosses R_lock: ringed and labelled.
    """
    from kartcli.cli.plotting import figure, pyplot

    plt = pyplot()
    fig, (left, right) = figure(size, HANDLING_SIZE, ncols=2, sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    configs = list(dict.fromkeys(str(r["config"]) for r in result.rows))
    lines: dict[tuple[str, str, float], list[dict[str, Any]]] = {}
    for row in result.rows:
        key = (str(row["config"]), str(row["model"]), float(row["held_value"]))  # type: ignore[arg-type]
        lines.setdefault(key, []).append(row)
    held_values = list(dict.fromkeys(key[2] for key in lines))
    several = len(configs) > 1
    labelled: dict[tuple[float, str], Any] = {}  # the kart's line of each held value
    for (config, model, line_value), rows in lines.items():
        index = configs.index(config) if several else held_values.index(line_value)
        kart = model == "kart"
        style = {
            "color": colours[index % len(colours)],
            "linestyle": "-" if kart else "--",
            "linewidth": 1.8 if kart else 1.1,
            "marker": MARKERS[held_values.index(line_value) % len(MARKERS)] if several else None,
            "markevery": [-1],
        }
        g = [r["lateral_acceleration"] / STANDARD_GRAVITY for r in rows]
        left.plot([r["slip_angle_difference"] / DEGREE for r in rows], g, **style)
        (drawn,) = right.plot([r["ackermann_angle"] / DEGREE for r in rows], g, **style)
        if kart:
            labelled[(line_value, config)] = drawn
    for kink in kinks or []:
        at = float(kink["lateral_acceleration"]) / STANDARD_GRAVITY  # type: ignore[arg-type]
        ringed = (
            (left, float(kink["slip_angle_difference"]) / DEGREE),  # type: ignore[arg-type]
            (right, float(kink["ackermann_angle"]) / DEGREE),  # type: ignore[arg-type]
        )
        for axes, x in ringed:
            axes.plot([x], [at], marker="o", markersize=7, fillstyle="none", color="black")
        right.annotate(
            f"R_lock = {float(kink['radius']):.3g} m",  # type: ignore[arg-type]
            (ringed[1][1], at),
            xytext=(6, -10),
            textcoords="offset points",
            fontsize=8,
        )
    left.invert_xaxis()
    left.set_xlabel("α1 − α2 (deg)")
    right.set_xlabel("l / R (deg)")
    left.set_ylabel("a_y / g")
    for axes in (left, right):
        axes.grid(True, linewidth=0.4, alpha=0.5)
        axes.axvline(0, color="black", linewidth=0.6)
    left.set_ylim(bottom=0)
    from matplotlib.lines import Line2D

    # where a clutch starts to slip, ringed on the lines
    ring = Line2D([], [], marker="o", fillstyle="none", color="black", linestyle="none")
    slips = [(ring, "clutch starts to slip (R = R_lock)")] if kinks else []
    if several:
        # configs by colour in one column, held values by marker in the other, padded
        # to the same length (matplotlib fills a legend column by column)
        grey = "dimgrey"
        column_1 = [
            (Line2D([], [], color=colours[i % len(colours)]), names.get(c, c))
            for i, c in enumerate(configs)
        ]
        column_2 = [
            (
                Line2D([], [], color=grey, marker=MARKERS[i % len(MARKERS)], linestyle="none"),
                held_label(manoeuvre, v),
            )
            for i, v in enumerate(held_values)
        ] + slips
        length = max(len(column_1), len(column_2))
        blank = (Line2D([], [], linestyle="none"), "")
        entries = [*column_1, *[blank] * (length - len(column_1))]
        entries += [*column_2, *[blank] * (length - len(column_2))]
        columns = 2
    else:
        entries = [(labelled[(v, configs[0])], held_label(manoeuvre, v)) for v in held_values]
        entries += slips
        columns = len(entries)
    fig.legend(
        [handle for handle, _ in entries],
        [text for _, text in entries],
        loc="outside lower center",
        ncol=columns,
        fontsize=8,
        frameon=False,
        title="kart solid, ordinary vehicle dashed",
        title_fontsize=8,
    )
    subject = "" if several else f"{names.get(configs[0], configs[0])}: " if configs else ""
    fig.suptitle(f"{subject}handling diagram, {manoeuvre}")
    return fig


def gradient_diagram(
    result: Result,
    marks: dict[str, dict[str, float]],
    names: dict[str, str],
    size: tuple[float, float] | None,
    limits: tuple[float, float] | None = None,
) -> Any:
    """K against u, kart and ordinary vehicle, with each kart's neutral-steer (dotted) and
    critical (dash-dot) speed marked and labelled.

    The K axis is ``limits`` (deg/g) when given; else it fits every curve from
    :data:`RACING_SPEED` up (all of them when no speed is that high), so that the
    low-speed blow-up of a kart's K does not flatten the rest. The labels
    stand at the top of the axes, each in the first row where it overlaps no
    other, with the axes made taller by the rows used, so that no label covers
    another or a curve. The legend below the axes names each config by colour
    and each line style once, in as many columns as the figure's width holds.
    """
    from matplotlib.transforms import blended_transform_factory

    from kartcli.cli.plotting import figure, fitted_legend, pyplot

    plt = pyplot()
    fig, axes = figure(size, GRADIENT_SIZE)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    configs = list(dict.fromkeys(str(r["config"]) for r in result.rows))
    scale = STANDARD_GRAVITY / DEGREE
    gradients: list[float] = []
    racing = [r for r in result.rows if float(r["speed"]) >= RACING_SPEED]  # type: ignore[arg-type]
    fitted = racing or result.rows
    legend: list[tuple[Any, str]] = []
    for i, config in enumerate(configs):
        colour = colours[i % len(colours)]
        for model, style in (("kart", "-"), ("ordinary", "--")):
            rows = [r for r in result.rows if r["config"] == config and r["model"] == model]
            K = [r["understeer_gradient"] * scale for r in rows]  # type: ignore[operator]
            gradients += [
                r["understeer_gradient"] * scale  # type: ignore[operator]
                for r in fitted
                if r["config"] == config and r["model"] == model
            ]
            (line,) = axes.plot(
                [r["speed"] * KMH for r in rows],  # type: ignore[operator]
                K,
                color=colour,
                linestyle=style,
            )
            if model == "kart":
                legend.append((line, names.get(config, config)))
    fastest = max((float(r["speed"]) for r in result.rows), default=0.0) * KMH  # type: ignore[arg-type]
    labels = []
    on_axes = blended_transform_factory(axes.transData, axes.transAxes)
    for i, config in enumerate(configs):
        colour = colours[i % len(colours)]
        for name, speed in marks.get(config, {}).items():
            if speed * KMH > fastest:
                continue
            line = ":" if name == "neutral steer" else "-."
            axes.axvline(speed * KMH, color=colour, linestyle=line, linewidth=1)
            text = axes.text(
                speed * KMH,
                1.0,
                f"{name} {speed * KMH:.1f} km/h",
                transform=on_axes,
                ha="left",
                va="top",
                fontsize=7.5,
                color=colour,
                bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.85, "pad": 1.0},
            )
            labels.append(text)
    axes.axhline(0, color="black", linewidth=0.6)
    axes.set_xlabel("speed u (km/h)")
    axes.set_ylabel("understeer gradient K (deg/g)")
    axes.grid(True, linewidth=0.4, alpha=0.5)
    for style, text in (
        ("-", "kart"),
        ("--", "ordinary vehicle (K0)"),
        (":", "neutral-steer speed u*"),
        ("-.", "critical speed"),
    ):
        (key,) = axes.plot([], [], color="grey", linestyle=style)
        legend.append((key, text))
    fitted_legend(fig, legend)
    subject = f"{names.get(configs[0], configs[0])}: " if len(configs) == 1 else ""
    fig.suptitle(f"{subject}understeer gradient against speed")
    _stack(fig, axes, labels, [g for g in gradients if math.isfinite(g)], limits)
    return fig


def _stack(
    fig: Any,
    axes: Any,
    labels: list[Any],
    heights: list[float],
    limits: tuple[float, float] | None = None,
) -> None:
    """Put each label in the first row from the top of ``axes`` where it overlaps no label
    already placed, and raise the top of the axes above ``heights`` by the rows used; or
    set the axis to ``limits``, as asked, exactly."""
    if limits is not None:
        axes.set_ylim(*limits)
    if not labels:
        if limits is None and heights:
            axes.set_ylim(*_padded(heights))
        return
    fig.canvas.draw()  # the final layout, in which the labels are measured
    renderer = fig.canvas.get_renderer()
    rows: list[list[tuple[float, float]]] = []
    extents = [label.get_window_extent(renderer) for label in labels]
    row_height = max(e.height for e in extents) * 1.15  # pixels
    for label, extent in sorted(zip(labels, extents, strict=True), key=lambda p: p[1].x0):
        x0, x1 = extent.x0, extent.x1
        if x1 > axes.bbox.x1:  # past the right edge: write it to the left of its line
            label.set_horizontalalignment("right")
            x0, x1 = x0 - extent.width, x1 - extent.width
        row = next(
            (k for k, taken in enumerate(rows) if all(x1 < a or x0 > b for a, b in taken)),
            len(rows),
        )
        if row == len(rows):
            rows.append([])
        rows[row].append((x0 - 4, x1 + 4))
        label.set_y(1.0 - row * row_height / axes.bbox.height - 0.01)
    band = min(0.6, (len(rows) * row_height + 6) / axes.bbox.height)
    if limits is None and heights:
        low, high = _padded(heights)
        axes.set_ylim(low, high + (high - low) * band / (1 - band))


def _padded(heights: list[float]) -> tuple[float, float]:
    """The range of ``heights`` with 5 % of it either side."""
    low, high = min(heights), max(heights)
    span = (high - low) or abs(high) or 1.0
    return low - 0.05 * span, high + 0.05 * span
