"""``kartcli replay``: a logged lap driven by each setup, sample by sample, as steady turns.

Every sample of the chosen laps is the steady turn of each config at the logged
speed and path curvature ``κ = r / u`` (kartcli.analysis.replay; the turn is
``kartcli turn --speed U --radius 1/κ``'s). Rows are long-form like ``compare``'s
(``lap, setup, figure, value, delta, unit``), SI, the delta against the first
config; the table pivots each lap into a column per setup. With a steering
channel the understeer measured from the log is fitted per speed band beside the
model's K. ``--model nonlinear`` replays through the nonlinear steady state
(``kartcli turn --model nonlinear``'s), with the shares of each lap beyond the grip
limit and with the inner rear wheel lifted; the linear model unless asked, as ``turn``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.analysis.result import Result, Value, clean
from kartcli.cli.commands.log import ChannelOption, LapDistanceOption, LapTimesOption
from kartcli.cli.options import (
    Columns,
    Configs,
    Dpi,
    FormatOption,
    Output,
    Plots,
    Sets,
    Size,
    Strict,
    Warnings,
    destination,
    load,
)
from kartcli.errors import InputError, printable
from kartcli.manoeuvre import TurnModel

if TYPE_CHECKING:
    from kartcli.analysis import replay as replaying
    from kartcli.analysis.replay import Array
    from kartcli.inputs.karts import KartConfig
    from kartcli.inputs.logs import Lap, Log

REPLAY_COLUMNS = ("lap", "setup", "figure", "value", "delta", "unit")
#: Lap → the first config's quasi-steady a_y (m/s²), δ − l κ (rad), speed (m/s) and fits.
Scatter = dict[int, tuple["Array", "Array", "Array", list["replaying.Fit"]]]
#: The columns of ``--samples-out`` after ``setup`` (kartcli.analysis.replay.SAMPLE_COLUMNS).
SAMPLE_COLUMNS = (
    "lap",
    "time",
    "distance",
    "speed",
    "curvature",
    "radius",
    "logged_lateral_acceleration",
    "lateral_acceleration",
    "steer_angle",
    "front_slip_angle",
    "rear_slip_angle",
    "locked_axle_moment",
    "tractive_force",
    "axle_scrub_power",
)
#: The plot's size unless --size says, inches.
PLOT_SIZE = (9.0, 5.0)
#: Most laps one plot draws (an axes each).
MAX_PLOTTED_LAPS = 6
#: What a rise and a fall of each lap figure mean, for the table's deltas.
DIRECTIONS: dict[str, tuple[str, str] | None] = {
    "rear_scrub_energy": ("more scrub", "less scrub"),
    "mean_scrub_power": ("more scrub", "less scrub"),
    "peak_scrub_power": ("more scrub", "less scrub"),
    "rear_slip_energy": ("more slip", "less slip"),
    "mean_slip_power": ("more slip", "less slip"),
    "peak_slip_power": ("more slip", "less slip"),
    "cornering_drag_energy": ("more drag", "less drag"),
    "peak_steer_angle": ("more steer", "less steer"),
    "beyond_linear_share": ("more beyond", "less beyond"),
    "grip_limit_share": ("more beyond", "less beyond"),
    "inner_rear_lift_share": ("more lifted", "less lifted"),
}
#: How the table names each lap figure.
LABELS = {
    "lap_time": "lap time",
    "distance": "distance",
    "rear_scrub_energy": "rear scrub energy",
    "mean_scrub_power": "mean scrub power",
    "peak_scrub_power": "peak scrub power",
    "rear_slip_energy": "rear slip energy",
    "mean_slip_power": "mean slip power",
    "peak_slip_power": "peak slip power",
    "cornering_drag_energy": "cornering drag energy",
    "peak_steer_angle": "peak steer angle",
    "beyond_linear_share": "beyond the linear range",
    "grip_limit_share": "beyond the grip limit",
    "inner_rear_lift_share": "inner rear wheel lifted",
    "skipped_share": "samples skipped",
}


def command(
    configs: Configs,
    log_file: Annotated[
        str,
        typer.Option(
            "--log",
            metavar="LOG",
            help="The data-logger export: an AiM Race Studio CSV, or a CSV with channel names.",
            show_default=False,
        ),
    ],
    lap: Annotated[
        str,
        typer.Option(help="best (the fastest timed lap), a lap number or numbers (3,5), or all."),
    ] = "best",
    smooth: Annotated[
        str,
        typer.Option(
            help="Centred moving average of speed and yaw rate before κ = r/u (zero phase); "
            "0 for none."
        ),
    ] = "0.3s",
    steering_ratio: Annotated[
        str | None,
        typer.Option(
            "--steering-ratio",
            metavar="N|auto",
            help="Steering-wheel per road-wheel angle for the measured understeer (default: "
            "each config's steering_ratio); auto estimates it from slow, gentle corners.",
            show_default=False,
        ),
    ] = None,
    plot_column: Annotated[
        str | None,
        typer.Option(
            "--plot",
            metavar="COLUMN",
            help="The sample column -o FILE.png draws over distance (default: "
            "axle_scrub_power; with --model nonlinear, rear_slip_power).",
            show_default=False,
        ),
    ] = None,
    on_map: Annotated[
        bool,
        typer.Option(
            "--map",
            help="-o FILE.png draws the --plot column on the track map (GPS, else speed and "
            "yaw rate integrated), a map per lap and config, rather than over distance.",
        ),
    ] = False,
    model: Annotated[
        TurnModel,
        typer.Option(
            help="linear: the paper's model; nonlinear: Magic Formula tyres, load transfer "
            "and wheel lift, with the shares of a lap beyond the grip limit and lifting."
        ),
    ] = TurnModel.linear,
    samples_out: Annotated[
        Path | None,
        typer.Option(
            "--samples-out",
            metavar="FILE",
            help="Write every replayed sample (.csv, .json or .parquet), SI.",
            show_default=False,
        ),
    ] = None,
    channel: ChannelOption = None,
    lap_times: LapTimesOption = None,
    lap_distance: LapDistanceOption = None,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    dpi: Dpi = None,
    size: Size = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Each sample of logged laps as a steady turn of each config at the logged speed and
    path curvature: per lap, scrub energy and power, cornering drag, peak steer, the share
    beyond the linear range, deltas against the first config; the understeer measured
    from a steering channel beside the model's K."""
    from kartcli.analysis import replay as replaying
    from kartcli.cli.commands.log import read
    from kartcli.cli.destination import check_distinct, check_output_path
    from kartcli.cli.writers import emit

    out = destination(
        "replay",
        fmt,
        output,
        columns,
        strict,
        plots=Plots.instead,
        dpi=dpi,
        size=size,
        plot_size=PLOT_SIZE,
    )
    samples_format = _samples_format(samples_out)
    if samples_out is not None:
        check_output_path(samples_out, "--samples-out")
        check_distinct(("-o", output), ("--samples-out", samples_out))
    nonlinear = model is TurnModel.nonlinear
    if plot_column is None:
        plot_column = "rear_slip_power" if nonlinear else "axle_scrub_power"
    plottable = (replaying.NONLINEAR_SAMPLE_COLUMNS if nonlinear else replaying.SAMPLE_COLUMNS)[3:]
    if plot_column not in plottable:
        from kartcli.errors import suggest

        raise InputError(
            f"--plot {printable(plot_column)}: not a sample column of the {model.value} "
            f"model{suggest(plot_column, list(plottable))}; they are {', '.join(plottable)}"
        )
    window = _smooth(smooth, out.warn)
    ratio = _ratio(steering_ratio)
    karts = load(configs, sets, warn=out.warn)
    if nonlinear:
        from kartcli.analysis.nonlinear import karts as nonlinear_karts

        # every kart built before any work: one lacking what the model needs stops the run
        built = [kart for _, kart in nonlinear_karts(karts)]
    log = read(log_file, channel, lap_times, lap_distance, warn=out.warn)
    laps = chosen_laps(log, lap)
    samples = replaying.path(log, laps, window)
    if nonlinear:
        replayed = [replaying.nonlinear_replay(kart, samples) for kart in built]
        sampled = [replaying.nonlinear_sample_columns(samples, eq) for eq in replayed]
        figures = [replaying.nonlinear_lap_figures(samples, eq) for eq in replayed]
        unconverged = [replaying.unconverged(samples, eq) for eq in replayed]
    else:
        turns = [replaying.replay(config.kart, samples) for config in karts]
        sampled = [replaying.sample_columns(samples, turn) for turn in turns]
        figures = [replaying.lap_figures(samples, turn) for turn in turns]
        unconverged = [0 for _ in turns]
    scatter: Scatter = {}
    found = rows(log, karts, samples, sampled, figures, ratio, scatter, model=model)
    for config, count in zip(karts, unconverged, strict=True):
        if count:
            found.warnings.append(
                f"{config.label}: the nonlinear steady state did not converge at {count:,} "
                "samples (away from the grip limit); they are skipped, with no value"
            )
    inches = out.plot.size if out.plot is not None else PLOT_SIZE
    if out.plot is not None and len(laps) > MAX_PLOTTED_LAPS:
        raise InputError(
            f"-o {output}: a plot draws at most {MAX_PLOTTED_LAPS} laps; pick fewer with --lap"
        )
    if on_map:
        found.drawing = lambda: plot_map(log, karts, samples, sampled, plot_column, inches)
    else:
        found.drawing = lambda: plot(karts, samples, sampled, plot_column, inches, scatter)
    if samples_out is not None:
        write_samples(karts, sampled, samples_out, samples_format)
    emit(found, out, configs=karts)


def _smooth(text: str, warn: Warnings) -> float:
    """``--smooth``: a time, zero (no smoothing) or more, s."""
    from kartcli.cli.options import values

    parsed = values(text, "time", "--smooth", warn=warn, positive=False)
    if len(parsed) != 1 or not parsed[0] >= 0:
        raise InputError(f"--smooth {printable(text)!r}: give one time, 0 or more, e.g. 0.3s")
    return float(parsed[0])


def _samples_format(path: Path | None) -> str:
    if path is None:
        return "csv"
    formats = {".csv": "csv", ".json": "json", ".parquet": "parquet"}
    found = formats.get(path.suffix.lower())
    if found is None:
        raise InputError(
            f"--samples-out {path}: name it .csv, .json or .parquet (its suffix is its format)"
        )
    return found


def _ratio(text: str | None) -> float | str | None:
    """``--steering-ratio``: a ratio, ``auto``, or None (each config's)."""
    if text is None or text.strip().lower() == "auto":
        return None if text is None else "auto"
    from kartcli.inputs.units import UnitError, parse_quantity

    try:
        ratio = parse_quantity(text.strip(), "ratio")
    except UnitError as error:
        raise InputError(f"--steering-ratio {printable(text)!r}: {error}, or auto") from None
    if not ratio > 0:
        raise InputError(f"--steering-ratio {printable(text)!r}: must be positive")
    return ratio


def chosen_laps(log: Log, text: str) -> list[Lap]:
    """``--lap``: ``best``, ``all``, or lap numbers separated by commas."""
    spoken = text.strip().lower()
    if spoken == "all":
        return list(log.laps)
    if spoken == "best":
        best = log.best
        assert best is not None
        return [best]
    numbers = []
    for item in spoken.split(","):
        if not item.strip().isdigit():
            raise InputError(
                f"--lap {printable(text)!r}: expected best, all or lap numbers such as 3 or 3,5"
            )
        numbers.append(int(item))
    return [log.lap(n) for n in dict.fromkeys(numbers)]


def rows(
    log: Log,
    configs: list[KartConfig],
    samples: replaying.Path,
    sampled: list[dict[str, Array]],
    figures: list[dict[int, dict[str, float]]],
    ratio: float | str | None,
    scatter: Scatter | None = None,
    *,
    model: TurnModel = TurnModel.linear,
) -> Result:
    """The long-form rows, lap by lap and setup by setup, deltas against the first setup,
    from each config's sample columns and lap figures (``model``'s); the table is one
    pivot per lap (compare's)."""
    from kartcli.analysis import replay as replaying
    from kartcli.cli.commands.compare import _unique
    from kartcli.inputs.columns import COLUMNS

    setups = _unique([c.label for c in configs])
    notes: list[str] = []
    warnings: list[str] = []
    measured = _measured(
        samples, configs, sampled, ratio, notes, {} if scatter is None else scatter, warnings
    )
    found: list[dict[str, Value]] = []
    labels, column_of = dict(LABELS), {name: name for name in LABELS}
    directions: dict[str, tuple[str, str] | None] = {name: DIRECTIONS.get(name) for name in LABELS}
    for lap in samples.laps:
        base: dict[str, Value] = {}
        for setup, values, extra in zip(setups, figures, measured, strict=True):
            entries: dict[str, Value] = {k: clean(v) for k, v in values[lap.number].items()}
            for name, (measure, label, column) in extra.get(lap.number, {}).items():
                entries[name] = clean(measure)
                labels[name], column_of[name] = label, column
                directions.setdefault(name, ("towards understeer", "towards oversteer"))
            for name, v in entries.items():
                reference = base.setdefault(name, v)
                delta = (
                    v - reference if isinstance(v, float) and isinstance(reference, float) else None
                )
                found.append(
                    {
                        "lap": lap.number,
                        "setup": setup,
                        "figure": name,
                        "value": v,
                        "delta": clean(delta),
                        "unit": COLUMNS[column_of[name]].si_unit,
                    }
                )
    skipped: dict[str, list[str]] = {}
    for setup, values in zip(setups, figures, strict=True):
        laps = ", ".join(str(n) for n, v in values.items() if v["skipped_share"] > 0)
        if laps:
            skipped.setdefault(laps, []).append(setup)
    for laps, which in skipped.items():
        who = "every setup" if len(which) == len(setups) > 1 else ", ".join(which)
        why = (
            "beyond the grip limit"
            if model is TurnModel.nonlinear
            else "no steady turn that can be held"
        )
        warnings.append(
            f"samples skipped on lap {laps} for {who} (below "
            f"{replaying.SPEED_FLOOR * 3.6:.0f} km/h, or {why})"
        )
    if model is TurnModel.nonlinear:
        grip = max((v["grip_limit_share"] for f in figures for v in f.values()), default=0.0)
        if grip > 0:
            warnings.append(
                f"up to {grip:.0%} of a lap's samples are beyond a setup's grip limit: "
                "their values are null, and the lap's energies and peaks are over the rest"
            )
    beyond = max(
        (v.get("beyond_linear_share", 0.0) for f in figures for v in f.values()), default=0.0
    )
    if beyond > 0:
        warnings.append(
            f"up to {beyond:.0%} of a lap's samples are beyond the linear model's range "
            "(|δ| > 10 deg, a slip angle > 5 deg or |a_y| > 0.6 g): read those laps' figures "
            "as the linear model's, not the kart's"
        )
    best = log.best
    notes.insert(
        0,
        f"{log.path}: lap{'s' if len(samples.laps) > 1 else ''} "
        f"{', '.join(str(lap.number) for lap in samples.laps)} "
        f"(best: {best.number if best else '—'}); speed and yaw rate "
        f"{_smoothing(samples)}; {int((~samples.used).sum()):,} samples below "
        f"{replaying.SPEED_FLOOR * 3.6:.0f} km/h skipped; the {model.value} model.",
    )
    result = Result("Replay", REPLAY_COLUMNS, found, notes=notes, warnings=warnings)
    result.layout = lambda colour: _table(result, setups, labels, column_of, directions, colour)
    return result


def _smoothing(samples: replaying.Path) -> str:
    """How speed and yaw rate were smoothed, in words."""
    if samples.window <= 1:
        return "not smoothed"
    return f"smoothed over {samples.window} samples ({samples.window * samples.interval:.3g} s)"


def _measured(
    samples: replaying.Path,
    configs: list[KartConfig],
    sampled: list[dict[str, Array]],
    ratio: float | str | None,
    notes: list[str],
    scatter: Scatter,
    warnings: list[str],
) -> list[dict[int, dict[str, tuple[float, str, str]]]]:
    """For each config, lap → figure → (value, table label, column): the measured
    understeer per speed band and the model's K at the band's mean speed; the first
    config's quasi-steady samples and fits, lap by lap, into ``scatter``."""
    import math

    from kartcli.analysis import replay as replaying
    from kartcli.inputs.units import KMH

    empty: list[dict[int, dict[str, tuple[float, str, str]]]] = [{} for _ in configs]
    if samples.steering is None:
        notes.append("No steering channel: no measured understeer.")
        if ratio is not None:
            warnings.append("--steering-ratio: the log has no steering channel to measure with")
        return empty
    found: list[dict[int, dict[str, tuple[float, str, str]]]] = []
    for config, columns in zip(configs, sampled, strict=True):
        kart = config.kart
        l = float(kart.l)  # noqa: E741
        if ratio == "auto":
            try:
                used, spread, n = replaying.estimate_ratio(samples, columns["steer_angle"])
            except ValueError as error:
                raise InputError(f"--steering-ratio auto: {error}") from None
            notes.append(
                f"{config.label}: steering ratio {used:.4g} ± {spread:.2g} estimated from "
                f"{n:,} slow, gentle corner samples."
            )
        elif isinstance(ratio, float):
            used = ratio
        else:
            used = float(kart.steering_ratio)
            if not math.isfinite(used):
                raise InputError(
                    f"{config.source}: no steering_ratio, which the measured understeer needs; "
                    "give one there, or --steering-ratio N or auto"
                )
        per_lap: dict[int, dict[str, tuple[float, str, str]]] = {}
        for lap in samples.laps:
            mine = replaying.lap_only(samples, lap.number)
            entries: dict[str, tuple[float, str, str]] = {}
            fits = replaying.measured_understeer(mine, l, used)
            if not found:
                steady = replaying.quasi_steady(mine)
                angle = replaying.understeer_angle(mine, l, used)
                scatter[lap.number] = (
                    mine.logged_lateral_acceleration[steady],
                    angle[steady],
                    mine.speed[steady],
                    fits,
                )
            for fit in fits:
                band = f"{fit.low * KMH:.0f}-{fit.high * KMH:.0f}km/h"
                shown = f"{fit.low * KMH:.0f}–{fit.high * KMH:.0f} km/h"
                entries[f"measured_understeer_gradient@band={band}"] = (
                    fit.gradient,
                    f"K measured, {shown} ({fit.samples} samples)",
                    "measured_understeer_gradient",
                )
                entries[f"measured_understeer_interval@band={band}"] = (
                    fit.interval,
                    f"± 95 % of K measured, {shown}",
                    "measured_understeer_interval",
                )
                entries[f"understeer_gradient@u={fit.speed:.4g}"] = (
                    replaying.model_gradient(kart, fit.speed),
                    f"K of the model at {fit.speed * KMH:.4g} km/h",
                    "understeer_gradient",
                )
            if not entries:
                notes.append(
                    f"{config.label}, lap {lap.number}: too few quasi-steady samples in any "
                    "speed band to measure the understeer."
                )
            per_lap[lap.number] = entries
        found.append(per_lap)
    return found


def _table(
    result: Result,
    setups: list[str],
    labels: dict[str, str],
    columns: dict[str, str],
    directions: dict[str, tuple[str, str] | None],
    colour: bool,
) -> str:
    """compare's pivot, one per lap."""
    from kartcli.cli.commands.compare import COMPARE_COLUMNS, Comparison, to_table

    tables = []
    laps = dict.fromkeys(row["lap"] for row in result.rows)
    for lap in laps:
        mine = [
            {k: v for k, v in row.items() if k != "lap"} for row in result.rows if row["lap"] == lap
        ]
        part = Result(f"{result.title}, lap {lap}", COMPARE_COLUMNS, mine)
        tables.append(
            to_table(Comparison(part, setups, labels, columns, directions), colour=colour)
        )
    from kartcli.cli.render import as_text

    notes = as_text("", *result.notes, colour=colour) if result.notes else ""
    return "".join(tables) + notes


def write_samples(
    configs: list[KartConfig],
    sampled: list[dict[str, Array]],
    path: Path,
    fmt: str,
) -> None:
    """Every replayed sample of every config, a row each, SI (the nonlinear model's flags
    true or false; null where a sample has no value), whole or not at all."""
    from kartcli.analysis import replay as replaying
    from kartcli.cli.commands.compare import _unique
    from kartcli.cli.writers import write_frame
    from kartcli.interrupts import stops_deferred

    with stops_deferred():  # a signal there makes polars panic
        import polars as pl

    frames = []
    for setup, columns in zip(_unique([c.label for c in configs]), sampled, strict=True):
        frames.append(pl.DataFrame({"setup": setup, **columns}))
    flags = [name for name in replaying.NONLINEAR_FLAGS if name in sampled[0]]
    frame = (
        pl.concat(frames)
        .fill_nan(None)
        .with_columns(pl.col("lap").cast(pl.Int64), *(pl.col(f).cast(pl.Boolean) for f in flags))
    )
    write_frame(frame, path, fmt, "--samples-out")


def plot(
    configs: list[KartConfig],
    samples: replaying.Path,
    sampled: list[dict[str, Array]],
    column: str,
    size: tuple[float, float],
    scatter: Scatter | None = None,
) -> Any:
    """The chosen sample column over each lap's distance, a line per config; with a steering
    channel, beside each lap the first config's δ − l κ against a_y over the quasi-steady
    samples, coloured by speed, with each band's fit."""
    import numpy as np

    from kartcli.cli.commands.compare import _unique
    from kartcli.cli.plotting import figure
    from kartcli.inputs.columns import COLUMNS
    from kartcli.inputs.units import DEGREE, KMH, STANDARD_GRAVITY

    laps = samples.laps
    measured = bool(scatter)
    fig, axes = figure(
        size, PLOT_SIZE, nrows=len(laps), ncols=2 if measured else 1, squeeze=False, sharex="col"
    )
    declared = COLUMNS[column]
    for row, lap in enumerate(laps):
        axis = axes[row, 0]
        mine = samples.lap == lap.number
        for setup, columns in zip(_unique([c.label for c in configs]), sampled, strict=True):
            shown = np.asarray(columns[column])[mine] * declared.scale
            axis.plot(samples.distance[mine], shown, label=setup)
        axis.set_ylabel(f"{column.replace('_', ' ')}, {declared.table_unit}")
        axis.set_title(f"lap {lap.number} ({lap.time:.3f} s)")
        if measured and scatter is not None and lap.number in scatter:
            x, y, u, fits = scatter[lap.number]
            right = axes[row, 1]
            points = right.scatter(x / STANDARD_GRAVITY, y / DEGREE, c=u * KMH, s=3, cmap="viridis")
            for fit in fits:
                span = np.linspace(x.min(), x.max(), 2)
                right.plot(
                    span / STANDARD_GRAVITY,
                    (fit.intercept + fit.gradient * span) / DEGREE,
                    label=f"{fit.low * KMH:.0f}–{fit.high * KMH:.0f} km/h: "
                    f"{fit.gradient * STANDARD_GRAVITY / DEGREE:.3g} deg/g",
                )
            right.set_ylabel("δ − l κ, deg")
            right.set_title(f"measured understeer, {configs[0].label}")
            right.legend(loc="upper left", fontsize="small")
            fig.colorbar(points, ax=right, label="speed, km/h")
    axes[-1, 0].set_xlabel("distance, m")
    if measured:
        axes[-1, 1].set_xlabel("logged a_y, g")
    axes[0, 0].legend(loc="upper right")
    return fig


def plot_map(
    log: Log,
    configs: list[KartConfig],
    samples: replaying.Path,
    sampled: list[dict[str, Array]],
    column: str,
    size: tuple[float, float],
) -> Any:
    """The chosen sample column on the track map: a map per lap (rows) and config
    (columns), one colour scale for all."""
    import numpy as np

    from kartcli.cli.commands.compare import _unique
    from kartcli.cli.plotting import figure
    from kartcli.inputs.columns import COLUMNS
    from kartcli.inputs.logs import track

    x, y, source = track(log)
    declared = COLUMNS[column]
    shown = [np.asarray(columns[column]) * declared.scale for columns in sampled]
    finite = np.concatenate([values[np.isfinite(values)] for values in shown] or [np.zeros(1)])
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    fig, axes = figure(size, PLOT_SIZE, nrows=len(samples.laps), ncols=len(configs), squeeze=False)
    points = None
    for row, lap in enumerate(samples.laps):
        mine = samples.lap == lap.number
        where = samples.position[mine]
        for col, (setup, values) in enumerate(
            zip(_unique([c.label for c in configs]), shown, strict=True)
        ):
            axis = axes[row, col]
            points = axis.scatter(
                x[where], y[where], c=values[mine], s=2, cmap="viridis", vmin=low, vmax=high
            )
            axis.set_aspect("equal", adjustable="datalim")
            axis.set_title(f"{setup}, lap {lap.number}", fontsize="small")
            axis.set_xticks([])
            axis.set_yticks([])
    fig.colorbar(
        points,
        ax=axes,
        label=f"{column.replace('_', ' ')}, {declared.table_unit} (track: {source})",
    )
    return fig
