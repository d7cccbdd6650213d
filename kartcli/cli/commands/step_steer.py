"""``kartcli step-steer``: the ISO 7401 ramp-step steer test, its metrics or time histories.

The front steer angle ramps from 0 to δ0 in T and is held. Every metric is
taken from the closed-form response (kartcli/dynamics/transient.py; docs/model.md,
"Transient response"), its times measured from t50 = T/2, when the steer is
at half its final value.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.analysis.response import (
    DEFAULT_TIME_STEP,
    HISTORY_COLUMNS,
    STEP_COLUMNS,
    Level,
    histories,
    step_rows,
)
from kartcli.analysis.result import Result, Value
from kartcli.cli.options import (
    Columns,
    Configs,
    Dpi,
    Format,
    Plots,
    Sets,
    Size,
    Strict,
    Warnings,
    destination,
    load,
    nonzero,
    ramp_time,
    value,
    values,
)
from kartcli.errors import InputError, Spelling
from kartcli.inputs.units import KMH

if TYPE_CHECKING:
    from collections.abc import Sequence

    from kartcli.inputs.karts import KartConfig

__all__ = ["HISTORY_COLUMNS", "STEP_COLUMNS", "command", "plot", "steer_level"]

#: How messages of the analysis name this command's options.
SPELLING = Spelling(
    {
        "history": "--history",
        "time_step": "--time-step",
        "duration": "--duration",
        "steer_angle": "--steer",
        "lateral_acceleration": "--lateral-acceleration",
    }
)

#: The plot's size in inches when --size is not given.
PLOT_SIZE = (10.0, 4.2)


def command(
    configs: Configs,
    speed: Annotated[
        str, typer.Option(help="Speed(s): 80km/h, a list 40,80km/h or a range 20:120:20km/h.")
    ] = "80km/h",
    steer: Annotated[
        str | None,
        typer.Option(help="Final front steer angle δ0, e.g. 1.5deg (instead of the next)."),
    ] = None,
    lateral_acceleration: Annotated[
        str | None,
        typer.Option(
            help="Steady lateral acceleration that sets δ0 for each vehicle and speed "
            "(default 4m/s2, ISO 7401's usual level)."
        ),
    ] = None,
    ramp: Annotated[
        str,
        typer.Option("--ramp-time", help="Time the steer takes to reach δ0; 0 is an ideal step."),
    ] = "0.1s",
    history: Annotated[
        bool,
        typer.Option("--history", help="Print the time histories instead of the metrics."),
    ] = False,
    duration: Annotated[
        str | None,
        typer.Option(
            help="Length of the histories and plots (default: until the slowest mode has "
            "decayed to 1 %, at most 30 s)."
        ),
    ] = None,
    time_step: Annotated[
        str | None, typer.Option(help="Time step of the histories and plots (default 1ms).")
    ] = None,
    sets: Sets = None,
    fmt: Annotated[
        Format | None,
        typer.Option(
            "--format",
            "-f",
            case_sensitive=False,
            help="table (engineering units, default) or csv/json (SI).",
        ),
    ] = None,
    output: Annotated[
        Path | None,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="Write to FILE (complete or not at all); FILE.png, .svg or .pdf plots the "
            "normalised yaw rate and lateral acceleration.",
            show_default=False,
        ),
    ] = None,
    dpi: Dpi = None,
    size: Size = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """ISO 7401 step steer: response and peak times, overshoot, TB factor, or time histories."""
    from kartcli.cli.writers import emit

    out = destination(
        "step-steer",
        fmt,
        output,
        columns,
        strict,
        plots=Plots.instead,
        dpi=dpi,
        size=size,
        plot_size=PLOT_SIZE,
    )
    warn = out.warn
    speeds = values(speed, "speed", "--speed", warn=warn)
    level = steer_level(steer, lateral_acceleration, warn)
    T = ramp_time(ramp, warn=warn)
    timed = history or not out.rows
    if not timed and (duration is not None or time_step is not None):
        given = "--duration" if duration is not None else "--time-step"
        raise InputError(f"{given} applies to --history and plots (-o FILE.png|svg|pdf)")
    length = value(duration, "time", "--duration", warn=warn) if duration is not None else None
    step = DEFAULT_TIME_STEP
    if time_step is not None:
        step = value(time_step, "time", "--time-step", warn=warn)
    karts = load(configs, sets, warn=warn)
    if out.plot is not None:
        metrics = step_rows(karts, speeds, level, T)
        curves = histories(karts, speeds, level, T, length, step, SPELLING)
        metrics.warnings = list(dict.fromkeys(metrics.warnings + curves.warnings))
        inches = out.plot.size
        metrics.drawing = lambda: plot(metrics, curves, level, T, inches, karts)
        emit(metrics, out, configs=karts)
        return
    if history:
        result = histories(karts, speeds, level, T, length, step, SPELLING)
        if out.format == "table":
            from kartcli.cli.render import check_table_size

            check_table_size(len(result.rows), "use --format csv or json, or a longer --time-step")
    else:
        result = step_rows(karts, speeds, level, T)
    emit(result, out, configs=karts)


def steer_level(steer: str | None, lateral_acceleration: str | None, warn: Warnings) -> Level:
    """δ0 from ``--steer`` or ``--lateral-acceleration`` (default 4 m/s²), nonzero, SI."""
    angle = nonzero(steer, "angle", "--steer", warn=warn) if steer is not None else None
    given = None
    if lateral_acceleration is not None:
        option = "--lateral-acceleration"
        given = nonzero(lateral_acceleration, "acceleration", option, warn=warn)
    from kartcli.analysis.response import level

    return level(angle, given, SPELLING)


def plot(
    metrics: Result,
    curves: Result,
    level: Level,
    ramp_time: float,
    size: tuple[float, float] = PLOT_SIZE,
    configs: Sequence[KartConfig] = (),
) -> Any:
    """r/r_ss and a_y/a_y,ss against time: a colour per config and speed, the kart solid and
    the ordinary vehicle dashed, the 90 % line and each response time marked.

    ``metrics`` (from :func:`kartcli.analysis.response.step_rows`) gives the steady values
    and response times; a curve without a steady value (at or above the critical speed)
    is left out. The legend names each of ``configs`` by its ``name`` (its file stem
    without one).
    """
    from kartcli.cli.plotting import config_names, pyplot
    from kartcli.cli.plotting import figure as new_figure

    names = config_names(configs)
    plt = pyplot()
    figure, (yaw_axes, lateral_axes) = new_figure(size, PLOT_SIZE, nrows=1, ncols=2, sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    tests = {(r["config"], r["model"], r["speed"]): r for r in metrics.rows}
    groups: dict[tuple[Value, Value, Value], list[dict[str, Value]]] = {}
    for row in curves.rows:
        groups.setdefault((row["config"], row["model"], row["speed"]), []).append(row)
    colour_of = list(dict.fromkeys((config, speed) for config, _, speed in groups))
    t50 = ramp_time / 2
    panels = (
        (yaw_axes, "yaw_rate", "yaw rate r / r_ss"),
        (lateral_axes, "lateral_acceleration", "lateral acceleration a_y / a_y,ss"),
    )
    for key, rows_ in groups.items():
        config, model, speed = key
        test = tests[key]
        colour = colours[colour_of.index((config, speed)) % len(colours)]
        kart = model == "kart"
        style = {
            "color": colour,
            "linestyle": "-" if kart else "--",
            "linewidth": 1.6 if kart else 1.1,
        }
        times = [r["time"] for r in rows_]
        for axes, name, _ in panels:
            steady = test[f"{name}_steady"]
            if not isinstance(steady, float):
                continue
            named = names.get(str(config), config)
            label = f"{named}, {float(speed) * KMH:.4g} km/h" if kart else None  # type: ignore[arg-type]
            axes.plot(times, [r[name] / steady for r in rows_], **style, label=label)  # type: ignore[operator]
            response_time = test[f"{name}_response_time"]
            if isinstance(response_time, float):
                axes.plot(
                    [t50 + response_time],
                    [0.9],
                    marker="o",
                    color=colour,
                    markersize=5,
                    fillstyle="full" if kart else "none",
                )
    for axes, _, title in panels:
        axes.axhline(1.0, color="black", linewidth=0.6)
        axes.axhline(0.9, color="grey", linewidth=0.8, linestyle=":")
        axes.set_xlabel("time t (s)")
        axes.set_ylabel(title)
        axes.set_ylim(bottom=0)
        axes.grid(True, linewidth=0.4, alpha=0.5)
    yaw_axes.plot([], [], color="grey", linestyle="--", label="ordinary vehicle (dashed)")
    yaw_axes.legend(fontsize=8, loc="lower right")
    figure.suptitle(
        f"Step steer, {level.describe()}, ramp {ramp_time:g} s; dotted: 90 %, "
        "dots: response times (from t50 = T/2)",
        fontsize=10,
    )
    return figure
