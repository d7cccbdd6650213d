"""``kartcli step-steer``: the ISO 7401 ramp-step steer test, its metrics or time histories.

The front steer angle ramps from 0 to δ0 in T and is held. Every metric is
taken from the closed-form response (kartcli/dynamics/transient.py; docs/model.md,
"Transient response"), its times measured from t50 = T/2, when the steer is
at half its final value.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NamedTuple

import typer

from kartcli.analysis.result import Result, Value, row_values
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
from kartcli.errors import InputError
from kartcli.inputs.units import DEGREE, KMH, STANDARD_GRAVITY

if TYPE_CHECKING:
    from collections.abc import Sequence

    import numpy as np
    import numpy.typing as npt

    from kartcli.inputs.karts import KartConfig

STEP_COLUMNS = (
    "config",
    "model",
    "speed",
    "steer_angle",
    "yaw_rate_steady",
    "lateral_acceleration_steady",
    "sideslip_steady",
    "yaw_rate_response_time",
    "yaw_rate_peak_time",
    "yaw_rate_overshoot",
    "lateral_acceleration_response_time",
    "lateral_acceleration_peak_time",
    "lateral_acceleration_overshoot",
    "tb_factor",
)
HISTORY_COLUMNS = (
    "config",
    "model",
    "speed",
    "time",
    "steer_angle",
    "lateral_velocity",
    "yaw_rate",
    "lateral_acceleration",
    "sideslip",
)

#: Rows of ``--history`` one run may write: a kart and its ordinary counterpart at
#: five speeds for 30 s at 1 ms make 300,010 (310 MB, the rows being Python objects);
#: beyond this, raise --time-step.
MAX_HISTORY_ROWS = 500_000
#: Time step of the histories and plots unless --time-step says otherwise, s.
DEFAULT_TIME_STEP = 1e-3
#: Speeds whose metrics are computed at once: the closed forms hold about 1.25 kB of
#: temporaries per speed (the peaks 1 kB), so a long range is taken in pieces of this
#: many, about 10 MB at a time.
CHUNK = 8192


class Level(NamedTuple):
    """What sets δ0: a steer angle (rad) or a steady lateral acceleration (m/s²)."""

    steer_angle: float | None
    lateral_acceleration: float | None

    def describe(self) -> str:
        """The level as people say it, for the title: ``δ0 = 2 deg`` or the a_y it gives."""
        if self.steer_angle is not None:
            return f"δ0 = {self.steer_angle / DEGREE:.4g} deg"
        a_y = self.lateral_acceleration
        assert a_y is not None
        return f"δ0 for a steady {a_y:.4g} m/s² ({a_y / STANDARD_GRAVITY:.3g} g)"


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
        metrics = rows(karts, speeds, level, T)
        curves = histories(karts, speeds, level, T, length, step)
        metrics.warnings = list(dict.fromkeys(metrics.warnings + curves.warnings))
        inches = out.plot.size
        metrics.drawing = lambda: plot(metrics, curves, level, T, inches, karts)
        emit(metrics, out, configs=karts)
        return
    if history:
        result = histories(karts, speeds, level, T, length, step)
        if out.format == "table":
            from kartcli.cli.render import check_table_size

            check_table_size(len(result.rows), "use --format csv or json, or a longer --time-step")
    else:
        result = rows(karts, speeds, level, T)
    emit(result, out, configs=karts)


def steer_level(steer: str | None, lateral_acceleration: str | None, warn: Warnings) -> Level:
    """δ0 from ``--steer`` or ``--lateral-acceleration`` (default 4 m/s²), nonzero, SI."""
    from kartcli.dynamics.transient import DEFAULT_LATERAL_ACCELERATION

    if steer is not None and lateral_acceleration is not None:
        raise InputError("--steer and --lateral-acceleration both set the steer angle: give one")
    if steer is not None:
        return Level(nonzero(steer, "angle", "--steer", warn=warn), None)
    if lateral_acceleration is None:
        return Level(None, DEFAULT_LATERAL_ACCELERATION)
    option = "--lateral-acceleration"
    return Level(None, nonzero(lateral_acceleration, "acceleration", option, warn=warn))


def steer_angles(
    kart: Any, speeds: npt.NDArray[np.float64], level: Level
) -> npt.NDArray[np.float64]:
    """δ0 at each speed, rad: as given, or for the steady lateral acceleration (NaN at or above
    the critical speed, where no steady state gives it)."""
    import numpy as np

    from kartcli.dynamics import transient

    if level.steer_angle is not None:
        return np.full(speeds.shape, level.steer_angle)
    assert level.lateral_acceleration is not None
    return np.asarray(
        transient.steer_for_lateral_acceleration(kart, speeds, level.lateral_acceleration),
        dtype=float,
    )


def rows(
    configs: list[KartConfig], speeds: npt.NDArray[np.float64], level: Level, ramp_time: float
) -> Result:
    """The step-steer metrics of every config, speed and model (SI)."""
    from kartcli.analysis.validity import NoSteadyState, small_angle_warnings

    found: list[dict[str, Value]] = []
    missing = NoSteadyState("the step-steer metrics are empty there")
    largest = {"steer": 0.0, "slip": 0.0, "lateral": 0.0}
    listed: list[Value] = speeds.tolist()
    for config in configs:
        columns: dict[str, list[tuple[Value, ...]]] = {}
        for model, kart in config.models():
            missing.add(f"{config.label} ({model})", kart, speeds)
            columns[model] = []
            for start in range(0, speeds.size, CHUNK):
                u = speeds[start : start + CHUNK]
                delta_0 = steer_angles(kart, u, level)
                columns[model] += _metrics(kart, u, delta_0, ramp_time)
                _peaks(largest, kart, u, delta_0, ramp_time)
        for i, speed in enumerate(listed):
            for model, cells in columns.items():
                row: dict[str, Value] = {"config": config.label, "model": model, "speed": speed}
                row.update(zip(STEP_COLUMNS[3:], cells[i], strict=True))
                found.append(row)
    warnings = missing.warnings() + small_angle_warnings(
        largest["steer"], largest["slip"], largest["lateral"]
    )
    title = f"Step steer, {level.describe()}, ramp {ramp_time:g} s (times from t50 = T/2)"
    return Result(title, STEP_COLUMNS, found, warnings=warnings)


def _metrics(
    kart: Any,
    speeds: npt.NDArray[np.float64],
    delta_0: npt.NDArray[np.float64],
    ramp_time: float,
) -> list[tuple[Value, ...]]:
    """The values of ``STEP_COLUMNS[3:]`` at each speed (SI), None where they do not exist."""
    from kartcli.dynamics import transient

    test = transient.step_steer(kart, speeds, delta_0, ramp_time)
    yaw, lateral = test.yaw_rate, test.lateral_acceleration
    metrics = (
        test.steer_angle,
        yaw.steady,
        lateral.steady,
        test.sideslip_steady,
        yaw.response_time,
        yaw.peak_time,
        yaw.overshoot,
        lateral.response_time,
        lateral.peak_time,
        lateral.overshoot,
        test.tb_factor,
    )
    return list(zip(*(row_values(speeds.shape, m) for m in metrics), strict=True))


def _peaks(
    largest: dict[str, float],
    kart: Any,
    speeds: npt.NDArray[np.float64],
    delta_0: npt.NDArray[np.float64],
    ramp_time: float,
) -> None:
    """Record the largest |δ0|, |α1 − α2| and |a_y| of the responses, for the warnings.

    The peaks are the exact suprema over the whole response, from the closed
    form's extrema (:func:`kartcli.dynamics.transient.peak_magnitude`), of a_y and
    of ``α1 − α2 = δ − l r/u``. A response without a steady state (at or above
    the critical speed) has no metrics and no peak: it diverges, and is warned
    of as such.
    """
    import numpy as np

    from kartcli.dynamics import transient

    given = np.abs(delta_0[np.isfinite(delta_0)])
    if given.size:
        largest["steer"] = max(largest["steer"], float(given.max()))
    stable = transient.has_steady_state(kart, speeds)
    for key, tf in (
        ("slip", transient.slip_angle_difference(kart, speeds)),
        ("lateral", transient.transfer_functions(kart, speeds).lateral_acceleration),
    ):
        peak = np.asarray(transient.peak_magnitude(tf, delta_0, ramp_time, stable))
        finite = peak[np.isfinite(peak)]
        if finite.size:
            largest[key] = max(largest[key], float(finite.max()))


def histories(
    configs: list[KartConfig],
    speeds: npt.NDArray[np.float64],
    level: Level,
    ramp_time: float,
    duration: float | None,
    time_step: float,
) -> Result:
    """The time histories (SI) on one time grid ``0, Δt, 2Δt, …`` up to ``duration``.

    The default duration is the longest of the vehicles' (the slowest mode
    decayed to 1 %, at most 30 s), so that every curve shares the time axis.
    A series without δ0 (``--lateral-acceleration`` at or above the critical
    speed) is left out; above the critical speed a ``--steer`` response
    diverges. Both are warned of.
    """
    import numpy as np

    from kartcli.analysis.validity import NoSteadyState
    from kartcli.dynamics import transient

    series = [
        (config.label, model, kart, steer_angles(kart, speeds, level))
        for config in configs
        for model, kart in config.models()
    ]
    if duration is None:
        lengths = [
            float(np.max(np.asarray(transient.default_duration(kart, speeds[shown], ramp_time))))
            for *_, kart, delta_0 in series
            if (shown := np.isfinite(delta_0)).any()
        ]
        duration = max(lengths, default=transient.MAX_DURATION)
    count = int(np.floor(duration / time_step * (1 + 1e-12))) + 1
    total = count * sum(int(np.isfinite(delta_0).sum()) for *_, delta_0 in series)
    if total > MAX_HISTORY_ROWS:
        raise InputError(
            f"--history: {total:,} rows ({count:,} times per curve); at most "
            f"{MAX_HISTORY_ROWS:,}: raise --time-step or shorten --duration"
        )
    t = time_step * np.arange(count, dtype=float)
    if level.steer_angle is None:
        beyond = NoSteadyState("no steer angle gives that steady state, so no history there")
    else:
        beyond = NoSteadyState(
            "the response diverges there; the linear model only holds near straight running"
        )
    curves: dict[tuple[str, float, str], dict[str, list[Value]]] = {}
    for label, model, kart, delta_0 in series:
        beyond.add(f"{label} ({model})", kart, speeds)
        shown = np.isfinite(delta_0)
        u = speeds[shown]
        response = transient.step_steer_history(
            kart, u[:, None], delta_0[shown][:, None], ramp_time, t
        )
        listed = {
            name: row_values((u.size, count), getattr(response, name))
            for name in HISTORY_COLUMNS[4:]
        }
        for i, speed in enumerate(u.tolist()):
            curves[(label, speed, model)] = {name: cells[i] for name, cells in listed.items()}
    found: list[dict[str, Value]] = []
    times: list[Value] = t.tolist()
    for label in dict.fromkeys(label for label, *_ in series):
        for speed in speeds:
            for model in ("kart", "ordinary"):
                cells = curves.get((label, float(speed), model))
                if cells is None:
                    continue
                head: dict[str, Value] = {"config": label, "model": model, "speed": float(speed)}
                found += [
                    head | {"time": time} | {name: cells[name][k] for name in HISTORY_COLUMNS[4:]}
                    for k, time in enumerate(times)
                ]
    title = f"Step steer histories, {level.describe()}, ramp {ramp_time:g} s"
    return Result(title, HISTORY_COLUMNS, found, warnings=beyond.warnings())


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

    ``metrics`` (from :func:`rows`) gives the steady values and response times;
    a curve without a steady value (at or above the critical speed) is left out. The
    legend names each of ``configs`` by its ``name`` (its file stem without one).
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
