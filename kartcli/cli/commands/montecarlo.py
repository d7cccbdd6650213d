"""``kartcli montecarlo``: how sure is the answer, when the kart's values have tolerances.

Each ``--tolerance`` key is drawn independently (uniform within ± the
tolerance, or normal with it as the standard deviation), invalid draws are
redrawn, and every figure's statistics are taken over the samples where it
exists. The draws, the chunking and the statistics are
:mod:`kartcli.analysis.montecarlo`; this module is the command line over them, its
table and its histograms.
"""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.analysis.result import Result
from kartcli.analysis.study import DEFAULT_FIGURES, EVENTS, MONTECARLO_COLUMNS
from kartcli.cli.options import (
    Columns,
    Configs,
    Dpi,
    FormatOption,
    Plots,
    Sets,
    Size,
    Strict,
    Warnings,
    destination,
    load,
    values,
    whole_number,
)
from kartcli.errors import InputError, Spelling
from kartcli.manoeuvre import ModelChoice

__all__ = ["MONTECARLO_COLUMNS", "command", "draw", "plan", "rows", "to_table"]

if TYPE_CHECKING:
    from kartcli.analysis.montecarlo import Study, Summary, Tolerance
    from kartcli.inputs.karts import KartConfig

#: Extra quantiles when plotting: the histograms span the 0.5-99.5 % range of the samples.
PLOT_RANGE = (0.005, 0.995)
HISTOGRAM_BINS = 60


#: Warnings said on stderr, for a plan made outside a command (tests).
ON_STDERR = Warnings()
#: How messages of the analysis name this command's options.
SPELLING = Spelling(
    {
        "tolerances": "--tolerance",
        "samples": "--samples",
        "seed": "--seed",
        "speed": "--speed",
        "distribution": "--distribution",
        "figures": "--figures",
        "model": "--model",
        "manoeuvre": "--manoeuvre",
        "overrides": "--set",
    }
)


class Distribution(StrEnum):
    """How a toleranced key is drawn: uniform within ± the tolerance, or normal with the
    tolerance as its standard deviation."""

    uniform = "uniform"
    normal = "normal"


def command(
    configs: Configs,
    tolerance: Annotated[
        list[str] | None,
        typer.Option(
            metavar="KEY=±SPEC",
            help="A kart-file key and its tolerance, relative (±20%) or absolute in the key's "
            "units (±500N/rad, ±15mm), or a tyre coefficient (rear_tyre.pDy1=±5%); repeatable, "
            "keys vary independently.",
        ),
    ] = None,
    samples: Annotated[
        int,
        typer.Option(
            metavar="N",
            parser=whole_number,
            help="Samples per config (a whole number: 100000, 100_000 or 1e5).",
        ),
    ] = 100_000,
    seed: Annotated[
        int | None,
        typer.Option(
            metavar="N",
            parser=whole_number,
            help="Seed of the random streams: the same seed gives the same output, bit for "
            "bit, with the same numpy. Without it the seed used is printed on stderr.",
            show_default=False,
        ),
    ] = None,
    speed: Annotated[
        str, typer.Option(help="Speed(s) of K, damping and the events, e.g. 15 or 90,120km/h.")
    ] = "15 m/s",
    distribution: Annotated[
        Distribution,
        typer.Option(help="uniform: value ± tolerance; normal: the tolerance is one std."),
    ] = Distribution.uniform,
    figures: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated figures of the sweep registry and the events oversteer, "
            f"unstable (default: {','.join(DEFAULT_FIGURES)})."
        ),
    ] = None,
    model: Annotated[ModelChoice, typer.Option(help="Which vehicle(s) to report.")] = (
        ModelChoice.both
    ),
    samples_out: Annotated[
        Path | None,
        typer.Option(
            metavar="FILE",
            help="Write every sample (drawn values and figures) to FILE.parquet or FILE.csv.",
            show_default=False,
        ),
    ] = None,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Annotated[
        Path | None,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="Write the rows to FILE, or histograms to FILE.png, .svg or .pdf (the rows "
            "then go to stdout).",
            show_default=False,
        ),
    ] = None,
    dpi: Dpi = None,
    size: Size = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Statistics of the figures when kart values have tolerances (Monte Carlo)."""
    from kartcli.analysis import montecarlo
    from kartcli.cli.destination import check_output_path
    from kartcli.cli.writers import emit

    warn = Warnings(strict)  # the plan's warnings come before the output is known
    study = plan(
        tolerance or [],
        samples,
        seed,
        speed,
        distribution.value,
        figures,
        model.value,
        warn=warn,
    )
    panels = len(study.figures) + (1 if study.events else 0)
    out = destination(
        "montecarlo",
        fmt,
        output,
        columns,
        strict,
        plots=Plots.beside,  # histograms to -o FILE.png, the rows to stdout
        dpi=dpi,
        size=size,
        plot_size=histogram_size(panels),
    )
    out_format = _samples_format(samples_out, output)
    if samples_out is not None:
        check_output_path(samples_out, "--samples-out")
    karts = load(configs, sets, warn=warn)
    montecarlo.check_used(study.tolerances, karts, SPELLING)
    if seed is None:
        warn_seed(study.seed)
    result, summaries = rows(study, karts, plot=out.plot is not None)
    # before the samples file, the plot and the rows
    out.warn.refuse([*out.plot_warnings, *result.warnings])
    if samples_out is not None:
        from kartcli.cli.writers import write_samples

        write_samples(study, karts, samples_out, out_format)
    if out.plot is not None:
        inches = out.plot.size
        result.drawing = lambda: draw(study, karts, summaries, inches)
    emit(result, out, configs=karts)


def _samples_format(samples_out: Path | None, output: Path | None) -> str:
    if samples_out is None:
        return ""
    suffix = samples_out.suffix.lower()
    if suffix not in (".parquet", ".csv"):
        raise InputError(f"--samples-out {samples_out}: expected a .parquet or .csv file name")
    from kartcli.cli.destination import check_distinct

    check_distinct(("-o", output), ("--samples-out", samples_out))
    return suffix[1:]


def warn_seed(seed: int) -> None:
    """Say on stderr which seed a run without ``--seed`` used, so that it can be repeated."""
    import sys

    sys.stderr.write(f"kartcli: seed {seed} (give --seed {seed} to repeat this run)\n")


def plan(
    tolerances: list[str],
    samples: int,
    seed: int | None,
    speed: str,
    distribution: str,
    figures: str | None,
    model: str,
    *,
    warn: Warnings = ON_STDERR,
) -> Study:
    """Parse and check the options before any config is read; draw a seed when none is given.

    What is implausible in them is handed to ``warn`` (default: said on stderr)."""
    from kartcli.analysis import montecarlo
    from kartcli.inputs.values import written_unit

    if not tolerances:
        raise InputError("montecarlo needs at least one --tolerance KEY=±SPEC, e.g. mass=±5kg")
    parsed = [parse_tolerance(t) for t in tolerances]
    if seed is None:
        import secrets

        seed = secrets.randbelow(10**12)
    speeds = values(speed, "speed", "--speed", warn=warn)
    names = None if figures is None else _names(figures)
    # labels name the speeds in the unit --speed was written in (oversteer@u=60km/h)
    units = {"speed": written_unit(speed, "speed")[0]}
    return montecarlo.plan(
        parsed,
        samples,
        seed,
        speeds.tolist(),
        distribution,
        names,
        model,
        SPELLING,
        f"--speed {speed!r}",
        units,
    )


def _names(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise InputError("--figures: expected a comma-separated list of figures")
    return names


def rows(
    study: Study, configs: list[KartConfig], *, plot: bool = False
) -> tuple[Result, list[Summary]]:
    """The statistics of every figure for every config and model, and the summaries behind
    them (``plot`` adds the quantiles the histograms' range is taken from), laid out in
    engineering units (:func:`kartcli.analysis.montecarlo.rows`)."""
    from kartcli.analysis import montecarlo

    result, summaries = montecarlo.rows(study, configs, extra=PLOT_RANGE if plot else ())
    result.layout = lambda colour: to_table(result, colour=colour)
    return result, summaries


def unit_of(label: str) -> tuple[str, float]:
    """The table unit and scale of a row's figure: its column's, or % for an event."""
    from kartcli.analysis.figures import FIGURES, column_of
    from kartcli.inputs.columns import COLUMNS

    base = column_of(label)
    if base in EVENTS or (base in FIGURES and FIGURES[base].boolean):
        return "%", 100.0
    column = COLUMNS.get(base)
    return (column.table_unit, column.scale) if column is not None else ("", 1.0)


def to_table(result: Result, *, colour: bool) -> str:
    """The rows with each figure in its engineering unit, events in %; fitted to a
    terminal (kartcli.cli.render.fitted_text), the outer quantiles going first."""
    from kartcli.cli.render import WIDTH, fitted_text
    from kartcli.inputs.columns import KEY, scaled

    headers = ["config", "model", "figure", "unit", "mean", "std", "p05", "p50", "p95"]
    headers.append("undefined\n%")
    lines = []
    for row in result.rows:
        unit, scale = unit_of(str(row["figure"]))
        cells = [scaled(row[c], scale) for c in ("mean", "std", "p05", "p50", "p95")]
        cells.append(scaled(row["undefined_fraction"], 100.0))
        lines.append([str(row["config"]), str(row["model"]), str(row["figure"]), unit, *cells])
    return fitted_text(
        result.title,
        headers,
        lines,
        names=[*headers[:-1], "undefined_fraction"],
        ranks=[KEY, KEY, KEY, 1, 2, 1, 0, 1, 0, 0],
        right=[False] * 4 + [True] * 6,
        notes=result.notes,
        colour=colour,
        width=WIDTH.get(),
    )


def histogram_size(panels: int) -> tuple[float, float]:
    """The default size in inches of ``panels`` histograms, two to a row."""
    columns = 2 if panels > 1 else 1
    return (6.0 * columns, 3.2 * -(-panels // columns))


def draw(
    study: Study,
    configs: list[KartConfig],
    summaries: list[Summary],
    size: tuple[float, float] | None = None,
) -> Any:
    """Histograms of every figure, kart solid and ordinary dashed, and the events' odds,
    as a matplotlib figure ``size`` inches (default two panels to a row).

    Each histogram is in its figure's engineering unit (its column's table unit) over
    the range of the 0.5 % to 99.5 % quantiles of every series in it, widened by 5 %
    either side; the share of a series' samples outside that range is said in its
    legend entry, which names the config by its ``name``.
    """
    import numpy as np

    from kartcli.analysis import montecarlo
    from kartcli.cli.plotting import config_names, pyplot
    from kartcli.cli.plotting import figure as new_figure

    edges: dict[str, Any] = {}
    for figure in study.figures:
        ends = [
            q
            for summary in summaries
            for series in summary.series
            if series.figure.label == figure.label
            for q in series.quantiles(PLOT_RANGE)
            if q is not None
        ]
        if ends:
            low, high = min(ends), max(ends)
            if high == low:
                low, high = low - 0.5 * abs(low or 1.0), high + 0.5 * abs(high or 1.0)
            margin = 0.05 * (high - low)
            edges[figure.label] = np.linspace(low - margin, high + margin, HISTOGRAM_BINS + 1)
    counts = montecarlo.histograms(study, configs, edges)
    plt = pyplot()
    panels = list(edges) + (["events"] if study.events else [])
    columns = 2 if len(panels) > 1 else 1
    rows_ = -(-len(panels) // columns)
    figure, axes = new_figure(
        size, histogram_size(len(panels)), nrows=rows_, ncols=columns, squeeze=False
    )
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    styles = {"kart": "-", "ordinary": "--"}
    names = config_names(configs)
    for ax, label in zip(axes.flat, panels, strict=False):
        if label == "events":
            _events_panel(ax, summaries, colours, names)
            continue
        unit, scale = unit_of(label)
        bins = edges[label]
        for c, config in enumerate(configs):
            summary = summaries[c]
            for model in study.models:
                found = counts.get((config.label, model, label))
                if found is None or not found[0].sum():
                    continue
                share, below, above = found
                name = f"{names[config.label]}, {model}" if len(configs) > 1 else model
                missing = [
                    f"{100 * (study.samples - s.moments.count) / study.samples:.2g} % undefined"
                    for s in summary.series
                    if s.model == model
                    and s.figure.label == label
                    and s.moments.count < study.samples
                ]
                if below + above:
                    missing.append(f"{100 * (below + above) / study.samples:.2g} % outside")
                if missing:
                    name += f" ({', '.join(missing)})"
                ax.stairs(
                    100 * share / study.samples,
                    bins * scale,
                    color=colours[c % len(colours)],
                    linestyle=styles[model],
                    label=name,
                )
        ax.set_xlim(bins[0] * scale, bins[-1] * scale)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel(unit)
        ax.set_ylabel("% of samples")
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(panels) :]:
        ax.set_visible(False)
    named = "; ".join(names[c.label] for c in configs)
    figure.suptitle(f"{named}: {study.samples:,} samples, {study.distribution}, seed {study.seed}")
    return figure


def _events_panel(
    ax: Any, summaries: list[Summary], colours: list[str], names: dict[str, str]
) -> None:
    labels, odds, colour, hatch = [], [], [], []
    for c, summary in enumerate(summaries):
        for tally in summary.tallies:
            prefix = f"{names[summary.config.label]}, " if len(summaries) > 1 else ""
            labels.append(f"{prefix}{tally.model} {tally.event.label}")
            odds.append(100 * tally.happened / tally.count)
            colour.append(colours[c % len(colours)])
            hatch.append("//" if tally.model == "ordinary" else "")
    positions = list(range(len(labels)))
    bars = ax.barh(positions, odds, color=colour)
    for bar, pattern in zip(bars, hatch, strict=True):
        bar.set_hatch(pattern)
    ax.set_yticks(positions, labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlim(0, 100)
    ax.set_xlabel("% of samples")
    ax.set_title("events", fontsize=9)


def parse_tolerance(item: str) -> Tolerance:
    """``rear_track=±15mm``, ``front_cornering_stiffness=±20%``, ``mass=+-5kg``
    (:func:`kartcli.analysis.montecarlo.tolerance`).

    Raises
    ------
    InputError
        For a key that is not a numeric key the model uses, or a bad amount.
    """
    from kartcli.analysis.montecarlo import tolerance

    key, sep, spec = item.partition("=")
    key = key.strip()
    if not sep or not key:
        raise InputError(
            f"--tolerance {item!r}: expected KEY=±SPEC, e.g. mass=±5kg or "
            "front_cornering_stiffness=±20%"
        )
    return tolerance(key, spec, SPELLING)
