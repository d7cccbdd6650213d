"""``kartcli frequency-response``: yaw rate and lateral acceleration per unit of sinusoidal steer.

The transfer functions r/δ and a_y/δ of the state equations, their metrics in
closed form (kartcli/dynamics/transient.py; docs/model.md, "Transient response")
or their Bode points.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.analysis.response import (
    BODE_COLUMNS,
    DEFAULT_FREQUENCIES,
    FREQUENCY_COLUMNS,
    OUTPUTS,
    bode,
    frequency_rows,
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
    destination,
    load,
    values,
)
from kartcli.errors import InputError, Spelling
from kartcli.inputs.units import KMH

if TYPE_CHECKING:
    from collections.abc import Sequence

    from kartcli.inputs.karts import KartConfig

__all__ = ["BODE_COLUMNS", "FREQUENCY_COLUMNS", "command", "plot"]

#: How messages of the analysis name this command's options.
SPELLING = Spelling({"history": "--history", "frequency": "--frequency"})

#: The Bode plot's frequencies unless --frequency is given: log-spaced, Hz.
PLOT_FREQUENCIES = (0.05, 20.0, 400)


#: The plot's size in inches when --size is not given.
PLOT_SIZE = (10.0, 6.4)


def command(
    configs: Configs,
    speed: Annotated[
        str, typer.Option(help="Speed(s): 80km/h, a list 40,80km/h or a range 20:120:20km/h.")
    ] = "80km/h",
    history: Annotated[
        bool,
        typer.Option("--history", help="Print Bode points (gain and phase) instead of metrics."),
    ] = False,
    frequency: Annotated[
        str | None,
        typer.Option(
            help="Frequencies of the Bode points and plot, Hz (default 0.05:10:0.05; the plot "
            "0.05 to 20 Hz on a log scale)."
        ),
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
            help="Write to FILE (complete or not at all); FILE.png, .svg or .pdf is a Bode plot.",
            show_default=False,
        ),
    ] = None,
    dpi: Dpi = None,
    size: Size = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Yaw rate and lateral acceleration per steer: resonance, phase, bandwidth, or Bode points."""
    import numpy as np

    from kartcli.cli.writers import emit

    out = destination(
        "frequency-response",
        fmt,
        output,
        columns,
        strict,
        plots=Plots.instead,
        dpi=dpi,
        size=size,
        plot_size=PLOT_SIZE,
    )
    speeds = values(speed, "speed", "--speed", warn=out.warn)
    if frequency is not None and not (history or out.plot is not None):
        raise InputError("--frequency applies to --history and plots (-o FILE.png|svg|pdf)")
    if frequency is not None:
        frequencies = values(frequency, "frequency", "--frequency", warn=out.warn)
    elif out.plot is not None:
        frequencies = np.geomspace(*PLOT_FREQUENCIES[:2], PLOT_FREQUENCIES[2])
    else:
        frequencies = values(DEFAULT_FREQUENCIES, "frequency", "--frequency", warn=out.warn)
    karts = load(configs, sets, warn=out.warn)
    if out.plot is not None:
        points = bode(karts, speeds, frequencies, SPELLING)
        inches = out.plot.size
        points.drawing = lambda: plot(frequency_rows(karts, speeds), points, inches, karts)
        emit(points, out, configs=karts)
        return
    if history:
        result = bode(karts, speeds, frequencies, SPELLING)
        if out.format == "table":
            from kartcli.cli.render import check_table_size

            remedy = "use --format csv or json, or fewer --frequency values"
            check_table_size(len(result.rows), remedy)
    else:
        result = frequency_rows(karts, speeds)
    emit(result, out, configs=karts)


def plot(
    metrics: Result,
    points: Result,
    size: tuple[float, float] = PLOT_SIZE,
    configs: Sequence[KartConfig] = (),
) -> Any:
    """Gain over |H(0)| in dB and phase in degrees against frequency (log), for r/δ and
    a_y/δ: a colour per config and speed, the kart solid, the ordinary vehicle dashed; the
    legend names each of ``configs`` by its ``name`` (its file stem without one)."""
    import math

    from kartcli.cli.plotting import config_names, pyplot
    from kartcli.cli.plotting import figure as new_figure
    from kartcli.inputs.units import DEGREE

    names = config_names(configs)
    plt = pyplot()
    figure, axes = new_figure(size, PLOT_SIZE, nrows=2, ncols=2, sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    steady = {(r["config"], r["model"], r["speed"]): r for r in metrics.rows}
    groups: dict[tuple[Value, Value, Value], list[dict[str, Value]]] = {}
    for row in points.rows:
        groups.setdefault((row["config"], row["model"], row["speed"]), []).append(row)
    colour_of = list(dict.fromkeys((config, speed) for config, _, speed in groups))
    for key, rows_ in groups.items():
        config, model, speed = key
        colour = colours[colour_of.index((config, speed)) % len(colours)]
        kart = model == "kart"
        style = {
            "color": colour,
            "linestyle": "-" if kart else "--",
            "linewidth": 1.6 if kart else 1.1,
        }
        f = [r["frequency"] for r in rows_]
        for column, output in enumerate(OUTPUTS):
            gain_0 = steady[key][f"{output}_gain_steady"]
            assert isinstance(gain_0, float)
            decibels = [20 * math.log10(r[f"{output}_gain"] / gain_0) for r in rows_]  # type: ignore[operator]
            named = names.get(str(config), config)
            label = f"{named}, {float(speed) * KMH:.4g} km/h" if kart else None  # type: ignore[arg-type]
            axes[0, column].plot(f, decibels, **style, label=label)
            degrees = [r[f"{output}_phase"] / DEGREE for r in rows_]  # type: ignore[operator]
            axes[1, column].plot(f, degrees, **style)
    for column, name in enumerate(("yaw rate r/δ", "lateral acceleration a_y/δ")):
        top, bottom = axes[0, column], axes[1, column]
        top.set_title(name, fontsize=10)
        top.set_ylabel("gain / gain at 0 Hz (dB)")
        top.axhline(-3.0103, color="grey", linewidth=0.8, linestyle=":")
        bottom.set_ylabel("phase (deg)")
        bottom.set_xlabel("frequency f (Hz)")
        for ax in (top, bottom):
            ax.set_xscale("log")
            ax.grid(True, which="both", linewidth=0.4, alpha=0.5)
    axes[0, 0].plot([], [], color="grey", linestyle="--", label="ordinary vehicle (dashed)")
    axes[0, 0].legend(fontsize=8, loc="lower left")
    figure.suptitle("Frequency response to steer; dotted: −3 dB (bandwidth)", fontsize=10)
    return figure
