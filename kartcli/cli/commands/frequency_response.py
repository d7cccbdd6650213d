"""``kartcli frequency-response``: yaw rate and lateral acceleration per unit of sinusoidal steer.

The transfer functions r/δ and a_y/δ of the state equations, their metrics in
closed form (kartcli/dynamics/transient.py; docs/model.md, "Transient response")
or their Bode points.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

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
    destination,
    load,
    values,
)
from kartcli.errors import InputError
from kartcli.inputs.units import KMH

if TYPE_CHECKING:
    from collections.abc import Sequence

    import numpy as np
    import numpy.typing as npt

    from kartcli.inputs.karts import KartConfig

OUTPUTS = ("yaw_rate", "lateral_acceleration")
METRICS = ("gain_steady", "resonance_frequency", "peak_ratio", "phase_1hz", "bandwidth")
FREQUENCY_COLUMNS = (
    "config",
    "model",
    "speed",
    *(f"{output}_{metric}" for output in OUTPUTS for metric in METRICS),
)
BODE_COLUMNS = (
    "config",
    "model",
    "speed",
    "frequency",
    "yaw_rate_gain",
    "yaw_rate_phase",
    "lateral_acceleration_gain",
    "lateral_acceleration_phase",
)
#: Bode points one run may write (about 1 kB of memory each).
MAX_BODE_ROWS = 500_000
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
        frequencies = values("0.05:10:0.05", "frequency", "--frequency", warn=out.warn)
    karts = load(configs, sets, warn=out.warn)
    if out.plot is not None:
        points = bode(karts, speeds, frequencies)
        inches = out.plot.size
        points.drawing = lambda: plot(rows(karts, speeds), points, inches, karts)
        emit(points, out, configs=karts)
        return
    if history:
        result = bode(karts, speeds, frequencies)
        if out.format == "table":
            from kartcli.cli.render import check_table_size

            remedy = "use --format csv or json, or fewer --frequency values"
            check_table_size(len(result.rows), remedy)
    else:
        result = rows(karts, speeds)
    emit(result, out, configs=karts)


def rows(configs: list[KartConfig], speeds: npt.NDArray[np.float64]) -> Result:
    """The frequency-response metrics of every config, speed and model (SI; Hz)."""
    from kartcli.analysis.validity import NoSteadyState
    from kartcli.dynamics import transient

    found: list[dict[str, Value]] = []
    missing = NoSteadyState("the frequency-response metrics are empty there")
    listed: list[Value] = speeds.tolist()
    for config in configs:
        columns: dict[str, list[tuple[Value, ...]]] = {}
        for model, kart in config.models():
            response = transient.frequency_response(kart, speeds)
            missing.add(f"{config.label} ({model})", kart, speeds)
            metrics = [
                row_values(speeds.shape, getattr(getattr(response, output), metric))
                for output in OUTPUTS
                for metric in METRICS
            ]
            columns[model] = list(zip(*metrics, strict=True))
        for i, u in enumerate(listed):
            for model, cells in columns.items():
                row: dict[str, Value] = {"config": config.label, "model": model, "speed": u}
                row.update(zip(FREQUENCY_COLUMNS[3:], cells[i], strict=True))
                found.append(row)
    return Result(
        "Frequency response to steer", FREQUENCY_COLUMNS, found, warnings=missing.warnings()
    )


def bode(
    configs: list[KartConfig],
    speeds: npt.NDArray[np.float64],
    frequencies: npt.NDArray[np.float64],
) -> Result:
    """Gain (SI) and unwrapped phase (rad) of r/δ and a_y/δ at each frequency (Hz).

    At or above the critical speed the sinusoidal steady state does not exist:
    those points are left out, with a warning.
    """
    from kartcli.analysis.validity import NoSteadyState
    from kartcli.dynamics import transient

    total = 0
    missing = NoSteadyState("no sinusoidal steady state either, so no Bode points there")
    kept: list[tuple[str, str, Any, npt.NDArray[np.float64]]] = []
    for config in configs:
        for model, kart in config.models():
            missing.add(f"{config.label} ({model})", kart, speeds)
            u = speeds[transient.has_steady_state(kart, speeds)]
            kept.append((config.label, model, kart, u))
            total += u.size * frequencies.size
    if total > MAX_BODE_ROWS:
        raise InputError(
            f"--history: {total:,} rows; at most {MAX_BODE_ROWS:,}: fewer --frequency values"
        )
    curves: dict[tuple[str, float, str], dict[str, list[Value]]] = {}
    for label, model, kart, u in kept:
        tfs = transient.transfer_functions(kart, u[:, None])
        for output in OUTPUTS:
            tf = getattr(tfs, output)
            shape = (u.size, frequencies.size)
            gain, phase = (
                row_values(shape, tf.gain(frequencies)),
                row_values(shape, tf.phase(frequencies)),
            )
            for i, speed in enumerate(u.tolist()):
                columns = curves.setdefault((label, speed, model), {})
                columns[f"{output}_gain"] = gain[i]
                columns[f"{output}_phase"] = phase[i]
    found: list[dict[str, Value]] = []
    listed: list[Value] = frequencies.tolist()
    for label in dict.fromkeys(label for label, *_ in kept):
        for speed in speeds:
            for model in ("kart", "ordinary"):
                cells = curves.get((label, float(speed), model))
                if cells is None:
                    continue
                head: dict[str, Value] = {"config": label, "model": model, "speed": float(speed)}
                found += [
                    head | {"frequency": f} | {name: cells[name][k] for name in BODE_COLUMNS[4:]}
                    for k, f in enumerate(listed)
                ]
    return Result(
        "Frequency response to steer, Bode points", BODE_COLUMNS, found, warnings=missing.warnings()
    )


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
