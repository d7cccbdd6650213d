"""``kartcli calibrate``: tyre grip fitted to a log's lateral-acceleration envelope.

The raw a_y and speed samples of the chosen laps at or above ``--min-speed`` fall into
speed bands ``--band-width`` wide; each band with ``--min-samples`` samples gives its
envelope (the ``--quantile`` of |a_y|) and ``s_b``, the factor on λμy of both tyres at
which the nonlinear model's limit at the band's median speed is that envelope; the fit
``s`` is the median of the ``s_b``, its interval a bootstrap over laps
(kartcli.analysis.calibrate). ``--write-config`` writes the kart file with λμy × s.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.cli.commands.log import ChannelOption, LapDistanceOption, LapTimesOption
from kartcli.cli.options import (
    Columns,
    Config,
    Dpi,
    FormatOption,
    Output,
    Plots,
    Sets,
    Size,
    Strict,
    destination,
    load,
)
from kartcli.errors import InputError, printable

if TYPE_CHECKING:
    import numpy.typing as npt

    from kartcli.analysis.calibrate import Calibration
    from kartcli.dynamics.nonlinear import NonlinearKart
    from kartcli.inputs.karts import KartConfig
    from kartcli.inputs.logs import Lap, Log

#: The plot's size unless --size says, inches.
PLOT_SIZE = (9.0, 5.5)
#: Speeds the plot's model curves are drawn at, across the bands.
CURVE_POINTS = 41


def command(
    config: Config,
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
        typer.Option(
            help="The laps whose samples are fitted: all (every lap the beacon markers give, "
            "the first from the recording's start; not what follows the last marker), best, "
            "a lap, a list or a range (3,5 or 3-14)."
        ),
    ] = "all",
    min_speed: Annotated[
        str,
        typer.Option(
            "--min-speed", help="Samples slower than this are left out (a bare number is m/s)."
        ),
    ] = "20km/h",
    band_width: Annotated[
        str,
        typer.Option(
            "--band-width",
            help="Width of the speed bands, [lo, hi) with edges at its multiples (a bare "
            "number is m/s).",
        ),
    ] = "10km/h",
    min_samples: Annotated[
        int,
        typer.Option(
            "--min-samples", min=1, help="A band with fewer samples is reported, not fitted."
        ),
    ] = 100,
    quantile: Annotated[
        float,
        typer.Option(
            help="The quantile of |a_y| that is a band's envelope (numpy's default method)."
        ),
    ] = 0.99,
    bootstrap: Annotated[
        int,
        typer.Option(
            min=0,
            help="Resamples of the laps (with replacement) for the 95 % interval of s; 0 for "
            "none. Fewer than 3 laps give no interval.",
        ),
    ] = 200,
    seed: Annotated[int, typer.Option(help="Seed of the bootstrap's resampling.")] = 0,
    write_config: Annotated[
        Path | None,
        typer.Option(
            "--write-config",
            metavar="OUT.yaml",
            help="Write the kart file with lambda_muy of both tyres × s (full precision), its "
            "name marked (calibrated), every other line as it was.",
            show_default=False,
        ),
    ] = None,
    force: Annotated[
        bool, typer.Option("--force", help="Let --write-config replace an existing file.")
    ] = False,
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
    """Fit one factor s on the tyres' peak lateral friction (lambda_muy of both tyres) so
    that the nonlinear model's grip limit meets a log's lateral-acceleration envelope: per
    speed band its envelope, s_b, the limit before and after and the residual, then s (the
    median of the s_b) with a bootstrap interval over laps and the rms residuals. Front and
    rear cannot be told apart from a_y alone (a steering channel would tell them apart).
    --write-config writes the calibrated kart file; -o FILE.png|svg|pdf draws |a_y| against
    speed with the band envelopes and the model's limit before and after."""

    from kartcli.analysis import calibrate as calibrating
    from kartcli.analysis.nonlinear import karts as nonlinear_karts
    from kartcli.cli.commands.log import read
    from kartcli.cli.destination import check_output_path
    from kartcli.cli.options import value, values
    from kartcli.cli.writers import emit
    from kartcli.errors import NotComputableError

    out = destination(
        "calibrate",
        fmt,
        output,
        columns,
        strict,
        plots=Plots.instead,
        dpi=dpi,
        size=size,
        plot_size=PLOT_SIZE,
    )
    source = _writable(config, write_config, force, sets, output)
    if write_config is not None:
        check_output_path(write_config, "--write-config")
    floor = values(min_speed, "speed", "--min-speed", warn=out.warn, positive=False)
    if len(floor) != 1 or not floor[0] >= 0:
        raise InputError(f"--min-speed {printable(min_speed)!r}: give one speed, 0 or more")
    width = value(band_width, "speed", "--band-width", warn=out.warn)
    if not 0 < quantile <= 1:
        raise InputError(f"--quantile {quantile:g}: must be above 0 and at most 1, e.g. 0.99")
    (loaded,) = load([config], sets, warn=out.warn)
    ((_, kart),) = nonlinear_karts([loaded])
    log = read(log_file, channel, lap_times, lap_distance, warn=out.warn)
    laps = chosen(log, lap)
    speed, a_y, lap_of = calibrating.log_samples(log, laps)
    try:
        fit = calibrating.calibrate(
            kart,
            speed,
            a_y,
            lap_of,
            min_speed=float(floor[0]),
            band_width=width,
            min_samples=min_samples,
            quantile=quantile,
            resamples=bootstrap,
            seed=seed,
        )
    except NotComputableError as error:
        raise InputError(f"{log.path}: {error}") from None
    result = calibrating.rows(loaded.label, fit, log.path)
    inches = out.plot.size if out.plot is not None else PLOT_SIZE
    result.drawing = lambda: plot(kart, fit, speed, a_y, float(floor[0]), inches)
    if write_config is not None and source is not None:
        _write(loaded, kart, fit, source, write_config, log, quantile)
    emit(result, out, configs=[loaded])


def _writable(
    config: str, path: Path | None, force: bool, sets: list[str] | None, output: Path | None
) -> Path | None:
    """The file ``--write-config`` rewrites (the config's own), refusing before any work what
    it cannot write: an existing file without ``--force``, the config itself, a config that
    is no YAML file (stdin, a fastest-lap file), or ``--set`` (whose values the file lacks)."""
    if path is None:
        return None
    from kartcli.cli.destination import check_distinct
    from kartcli.inputs.karts import STDIN, resolve
    from kartcli.inputs.shipped import is_vehicle_file

    option = f"--write-config {path}"
    if config == STDIN or is_vehicle_file(config):
        raise InputError(
            f"{option}: needs a YAML kart file to rewrite; {config} is "
            + ("standard input" if config == STDIN else "a fastest-lap file (kartcli import it)")
        )
    if sets:
        raise InputError(
            f"{option}: the file would not hold the --set values; write them into {config} first"
        )
    source = resolve(config)
    check_distinct(("CONFIG", source), ("--write-config", path), ("-o", output))
    if path.exists() and not force:
        raise InputError(f"{option}: the file exists; give --force to replace it")
    return source


def _write(
    loaded: KartConfig,
    kart: NonlinearKart,
    fit: Calibration,
    source: Path,
    path: Path,
    log: Log,
    quantile: float,
) -> None:
    """The calibrated kart file: λμy of both tyres × s, the name marked, a comment saying
    where s came from; complete or absent."""
    from kartcli.analysis import calibrate as calibrating
    from kartcli.analysis.calibrate import laps_text
    from kartcli.cli.destination import write_text
    from kartcli.inputs.calibrated import calibrated_text, check_calibrated
    from kartcli.inputs.karts import read_text

    lambdas = calibrating.lambdas(kart, fit.factor)
    name = (loaded.text.get("name") or loaded.label) + " (calibrated)"
    where = ", ".join(t for t in (log.info.get("Venue", ""), log.info.get("Date", "")) if t)
    interval = (
        f"95 % interval {fit.interval[0]:.6g} to {fit.interval[1]:.6g} (bootstrap over laps, "
        f"{fit.resamples} resamples, seed {fit.seed})"
        if fit.interval is not None
        else f"no interval ({fit.interval_note})"
    )
    comment = [
        f"Calibrated by kartcli calibrate from the log {Path(log.path).name}"
        + (f" ({where})" if where else "")
        + f", laps {laps_text(fit.laps)}, envelope the {quantile:g} quantile of |a_y|:",
        f"lambda_muy of both tyres × s = {fit.factor!r}; {interval}.",
        f"Every other value is {source.name}'s.",
        "",
    ]
    spec = str(source)
    text = calibrated_text(spec, read_text(spec, source), lambdas, name, comment)
    check_calibrated(spec, loaded, text, lambdas)
    write_text(text, path, "--write-config")


def chosen(log: Log, text: str) -> list[Lap]:
    """``--lap``: ``all``, ``best``, lap numbers and ranges separated by commas (``3-14``)."""
    spoken = text.strip().lower()
    if spoken == "all":
        return list(log.laps)
    if spoken == "best":
        best = log.best
        assert best is not None
        return [best]
    numbers: list[int] = []
    for item in spoken.split(","):
        first, dash, last = item.strip().partition("-")
        if not first.strip().isdigit() or (dash and not last.strip().isdigit()):
            raise InputError(
                f"--lap {printable(text)!r}: expected all, a lap number, numbers or a range "
                "such as 3,5 or 3-14"
            )
        low, high = int(first), int(last) if dash else int(first)
        if high < low:
            raise InputError(f"--lap {printable(text)!r}: the range {item.strip()} runs backwards")
        numbers += range(low, high + 1)
    return [log.lap(n) for n in dict.fromkeys(numbers)]


def plot(
    kart: NonlinearKart,
    fit: Calibration,
    speed: npt.NDArray[Any],
    a_y: npt.NDArray[Any],
    floor: float,
    size: tuple[float, float],
) -> Any:
    """|a_y| in g against speed in km/h: the samples (left and right turns apart), each
    band's envelope, and the model's limit before and after."""
    import numpy as np

    from kartcli.analysis.calibrate import model_limit
    from kartcli.cli.plotting import figure
    from kartcli.inputs.units import KMH, STANDARD_GRAVITY

    fig, axis = figure(size, PLOT_SIZE)
    kept = speed >= floor
    for side, colour, label in ((1, "tab:blue", "left turns"), (-1, "tab:orange", "right turns")):
        mine = kept & (side * a_y > 0)
        axis.scatter(
            speed[mine] * KMH,
            np.abs(a_y[mine]) / STANDARD_GRAVITY,
            s=2,
            alpha=0.25,
            color=colour,
            label=f"samples, {label}",
            rasterized=True,
        )
    labels = {True: "band envelope", False: "band envelope, not fitted"}
    for band in fit.bands:
        axis.plot(
            [band.low * KMH, band.high * KMH],
            [band.envelope / STANDARD_GRAVITY] * 2,
            color="black",
            linestyle="-" if band.used else ":",
            linewidth=2,
            label=labels.pop(band.used, None),
        )
    low = min(band.low for band in fit.bands)
    high = max(band.high for band in fit.bands)
    grid = np.linspace(low, high, CURVE_POINTS)
    for factor, colour, label in (
        (1.0, "tab:red", "model limit, λμy as given"),
        (fit.factor, "tab:green", f"model limit, λμy × {fit.factor:.4g}"),
    ):
        axis.plot(
            grid * KMH,
            model_limit(kart, grid, factor) / STANDARD_GRAVITY,
            color=colour,
            linewidth=2,
            label=label,
        )
    axis.set_xlabel("speed, km/h")
    axis.set_ylabel("|a_y|, g")
    axis.set_title("Lateral acceleration: the log against the model's grip limit")
    axis.legend(loc="lower left", fontsize="small", markerscale=4)
    return fig
