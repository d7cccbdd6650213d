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

from kartcli.analysis.result import Result, Value, clean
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
from kartcli.errors import InputError
from kartcli.manoeuvre import ModelChoice

if TYPE_CHECKING:
    from kartcli.analysis.figure_points import FigureAt
    from kartcli.analysis.montecarlo import Study, Summary, Tolerance
    from kartcli.inputs.karts import KartConfig

MONTECARLO_COLUMNS = (
    "config",
    "model",
    "figure",
    "mean",
    "std",
    "p05",
    "p50",
    "p95",
    "undefined_fraction",
)
#: The figures of a study unless ``--figures`` says otherwise; ``oversteer`` and
#: ``unstable`` are events, the others figures of the sweep registry.
DEFAULT_FIGURES = (
    "understeer_gradient",
    "understeer_gradient_ordinary",
    "neutral_steer_speed",
    "critical_speed",
    "damping_ratio",
    "oversteer",
    "unstable",
)
EVENTS = {
    "oversteer": "K < 0 at the speed (constant speed)",
    "unstable": "critical speed at or below the speed",
}
#: Samples of one study, per config: 10^8 take minutes.
MAX_SAMPLES = 100_000_000
#: Largest seed: what numpy's SeedSequence takes without complaint, and plenty.
MAX_SEED = 2**128 - 1
#: Extra quantiles when plotting: the histograms span the 0.5-99.5 % range of the samples.
PLOT_RANGE = (0.005, 0.995)
HISTOGRAM_BINS = 60


#: Warnings said on stderr, for a plan made outside a command (tests).
ON_STDERR = Warnings()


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
            "units (±500N/rad, ±15mm); repeatable, keys vary independently.",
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
    montecarlo.check_used(study.tolerances, karts)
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
    from kartcli.analysis.figure_points import (
        distinct,
        figure_at,
        label,
        registry_name,
        resolved,
        written_variables,
    )
    from kartcli.inputs.values import written_unit
    from kartcli.manoeuvre import Manoeuvre

    if not tolerances:
        raise InputError("montecarlo needs at least one --tolerance KEY=±SPEC, e.g. mass=±5kg")
    parsed = montecarlo.check_tolerances([parse_tolerance(t) for t in tolerances])
    if not 2 <= samples <= MAX_SAMPLES:
        raise InputError(f"--samples {samples}: expected 2 to {MAX_SAMPLES:,}")
    if seed is None:
        import secrets

        seed = secrets.randbelow(10**12)
    elif not 0 <= seed <= MAX_SEED:
        raise InputError(f"--seed {seed}: expected a whole number from 0 to 2^128 - 1")
    # labels name the speeds in the unit --speed was written in (oversteer@u=60km/h)
    units = {"speed": written_unit(speed, "speed")[0]}
    speeds = distinct(
        [float(u) for u in values(speed, "speed", "--speed", warn=warn)],
        "speed",
        "--speed",
        speed,
        units["speed"],
    )
    names = DEFAULT_FIGURES if figures is None else _names(figures)
    chosen: list[FigureAt] = []
    events: list[montecarlo.Event] = []
    constant_speed = Manoeuvre.CONSTANT_SPEED
    for name in names:
        if name in EVENTS:
            rule = montecarlo.EVENT_RULES[name]
            for u in speeds:
                at = figure_at(rule.figure, constant_speed, {"speed": u}, "--figures", units)
                named = label(name, {"speed": u}, units)
                events.append(montecarlo.Event(named, at, rule.kind, rule.threshold(u)))
            continue
        figure = resolved(name, constant_speed)
        held = registry_name(name, constant_speed)[1]
        needs_speed = figure is not None and "speed" in figure.needs(held)
        # --speed applies unless the point is written in: a speed, or a lateral acceleration
        # with a radius or steer angle (understeer_gradient@ay=4.9 alone takes --speed)
        written = written_variables(name, "--figures")
        placed = "lateral_acceleration" in written and bool(written & {"radius", "steer_angle"})
        each: list[float | None] = [None]
        if needs_speed and "speed" not in written and not placed:
            each = list(speeds)
        for at_speed in each:
            at = figure_at(name, constant_speed, {"speed": at_speed}, "--figures", units)
            if at.boolean:
                events.append(montecarlo.Event(at.label, at, "true"))
            else:
                chosen.append(at)
    # the same figure at the same point, whatever units name it
    same: list[object] = [f.identity for f in chosen]
    same += [(*e.figure.identity, e.label.split("@")[0], e.threshold) for e in events]
    if len(set(same)) != len(same):
        raise InputError("--figures: a figure is listed twice")
    return montecarlo.Study(
        parsed,
        distribution,
        samples,
        seed,
        tuple(chosen),
        tuple(events),
        ("kart", "ordinary") if model == "both" else (model,),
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
    them (``plot`` adds the quantiles the histograms' range is taken from)."""
    from kartcli import dynamics
    from kartcli.analysis import montecarlo
    from kartcli.analysis.validity import UnreachableTurns, values_of

    steady = [f.label for f in study.figures if f.steady]
    unreachable = UnreachableTurns(values_of(steady)) if steady else None
    quantiles = montecarlo.QUANTILES + (PLOT_RANGE if plot else ())
    summaries = []
    for config in configs:
        try:
            summary = montecarlo.summarise(
                study, config, quantiles=quantiles, unreachable=unreachable
            )
        except dynamics.OperatingPointError as error:
            from kartcli.analysis.figure_points import missing_point

            raise missing_point(config.label, error, "--figures") from None
        summaries.append(summary)
    found: list[dict[str, Value]] = []
    for summary in summaries:
        label = summary.config.label
        by_figure: dict[str, list[dict[str, Value]]] = {}
        for series in summary.series:
            moments = series.moments
            p05, p50, p95 = series.quantiles(montecarlo.QUANTILES)
            row: dict[str, Value] = {
                "config": label,
                "model": series.model,
                "figure": series.figure.label,
                "mean": clean(moments.mean) if moments.count else None,
                "std": clean(moments.std),
                "p05": clean(p05),
                "p50": clean(p50),
                "p95": clean(p95),
                "undefined_fraction": (summary.samples - moments.count) / summary.samples,
            }
            by_figure.setdefault(series.figure.label, []).append(row)
        for tally in summary.tallies:
            p = tally.happened / tally.count
            std = (p * (1 - p) * tally.count / (tally.count - 1)) ** 0.5
            row = {
                "config": label,
                "model": tally.model,
                "figure": tally.event.label,
                "mean": p,
                "std": std,
                "p05": None,
                "p50": None,
                "p95": None,
                "undefined_fraction": 0.0,
            }
            by_figure.setdefault(tally.event.label, []).append(row)
        for block in by_figure.values():
            found += block
    tolerances = ", ".join(f"{t.key} {t.text}" for t in study.tolerances)
    spread = "value ± tolerance" if study.distribution == "uniform" else "std = tolerance"
    title = (
        f"Monte Carlo: {study.samples:,} samples per config, {study.distribution} "
        f"({spread}), seed {study.seed}"
    )
    notes = [
        f"tolerances: {tolerances}",
        "mean, std (sample standard deviation), p05/p50/p95 over the samples where the figure "
        "exists; its standard error is std / √(samples × (1 − undefined)). For oversteer@ "
        "(K < 0 at u) and unstable@ (critical speed ≤ u) the mean is the probability.",
    ]
    warnings = [w for summary in summaries for w in redraw_warnings(summary)]
    warnings += unreachable.warnings() if unreachable is not None else []
    result = Result(title, MONTECARLO_COLUMNS, found, notes, warnings)
    result.layout = lambda colour: to_table(result, colour=colour)
    return result, summaries


def redraw_warnings(summary: Summary) -> list[str]:
    """One line when some first draws made no valid kart and were redrawn."""
    if not summary.redrawn:
        return []
    rules = "; ".join(
        f"{key} {rule}: {count:,}" for (key, rule), count in sorted(summary.broken.items())
    )
    share = 100 * summary.redrawn / summary.samples
    return [
        f"{summary.config.label}: {summary.redrawn:,} of {summary.samples:,} samples "
        f"({share:.3g} %) were redrawn because their first draw made no valid kart ({rules}); "
        "the distributions are truncated there"
    ]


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
    """``rear_track=±15mm``, ``front_cornering_stiffness=±20%``, ``mass=+-5kg``.

    ``%`` is always relative to the key's value, also for
    ``rear_weight_fraction``, whose absolute tolerance is a fraction
    (``±0.01`` is one percentage point).

    Raises
    ------
    InputError
        For a key that is not a numeric key the model uses, or a bad amount.
    """
    import math

    from kartcli.analysis.montecarlo import Tolerance
    from kartcli.errors import choices, printable, suggest
    from kartcli.inputs.keys import KEY_LIST, KEYS
    from kartcli.inputs.units import UnitError, parse_quantity, split_quantity

    key, sep, spec = item.partition("=")
    key = key.strip()
    option = f"--tolerance {printable(key)}"
    if not sep or not key:
        raise InputError(
            f"--tolerance {item!r}: expected KEY=±SPEC, e.g. mass=±5kg or "
            "front_cornering_stiffness=±20%"
        )
    numeric = [k for k, s in KEYS.items() if s.dimension is not None]
    if key not in KEYS or KEYS[key].dimension is None:
        raise InputError(
            f"{option}: not a numeric kart-file key{suggest(key, numeric)}; "
            f"expected one of {choices(numeric, KEY_LIST)}"
        )
    if not KEYS[key].used:
        raise InputError(f"{option}: the model does not use {key}; varying it changes nothing")
    text = spec.strip()
    amount = text.removeprefix("±").removeprefix("+-").removeprefix("+/-").strip()
    quantity = split_quantity(amount)
    if quantity is None:
        raise InputError(f"{option}: expected ±AMOUNT such as ±20% or ±15mm, got {text!r}")
    number, unit = quantity
    if unit.strip() == "%":
        tolerance = Tolerance(key, number / 100, True, text)
    else:
        dimension = KEYS[key].dimension
        assert dimension is not None
        try:
            si = parse_quantity(amount, dimension)
        except UnitError as error:
            raise InputError(f"{option}: {error}") from None
        tolerance = Tolerance(key, si, False, text)
    if not (math.isfinite(tolerance.amount) and tolerance.amount > 0):
        raise InputError(f"{option}: the tolerance must be greater than zero, got {text!r}")
    return tolerance
