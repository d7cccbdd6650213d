"""What every command shares: its option types, loading configs, parsing values, and
where its output goes.

A command module (kartcli/cli/commands/) declares its parameters with the types
here, resolves its output once (:func:`destination`, from its ``--format``,
``-o``, ``--columns``, ``--strict`` and the plot options) into a
:class:`Destination`, and hands its :class:`~kartcli.analysis.result.Result`
to :func:`kartcli.cli.writers.emit`, so that these options read and behave
alike in every command without code of its own:

- the format follows the ``-o`` suffix unless ``--format`` is given (a
  ``--format`` that contradicts the suffix is a usage error), ``-o -`` is stdout;
- ``-o FILE.png``, ``.svg`` or ``.pdf`` is a plot where the command draws one;
- ``-`` as a CONFIG is YAML read from stdin; several bad configs are all reported;
- a bare number implausible in SI and plausible in another unit is warned of;
- ``--strict`` (``KARTCLI_STRICT=1``) turns every warning into an error before
  anything is written (:class:`Warnings`, which the parsers here are handed);
- a table on a terminal fits its width; ``--columns`` picks the columns.

Like the command modules, this one imports only typer and light kartcli
modules; numpy, yaml and rich come with the work that needs them.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from enum import Enum, StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, NamedTuple

import typer

from kartcli.errors import InputError, printable
from kartcli.manoeuvre import OPERATING_DIMENSIONS, Manoeuvre

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli.inputs.karts import KartConfig


class Format(StrEnum):
    """The formats of a command's rows: a table in engineering units, or CSV/JSON in SI."""

    table = "table"
    csv = "csv"
    json = "json"


#: The format each ``-o`` suffix stands for (when ``--format`` is not given).
SUFFIX_FORMATS = {
    ".csv": "csv",
    ".json": "json",
    ".parquet": "parquet",
    ".png": "png",
    ".svg": "svg",
    ".pdf": "pdf",
}
#: The formats of plots.
PLOT_FORMATS = ("png", "svg", "pdf")
#: The formats of a command with the shared ``--format`` (:class:`Format`).
EMITTED_FORMATS = ("table", "csv", "json")
#: Row formats that are not text, written to a file only.
BINARY_FORMATS = ("parquet",)


def _shipped_names(incomplete: str) -> list[str]:
    from kartcli.inputs.shipped import shipped_configs

    return [name for name in shipped_configs() if name.startswith(incomplete)]


#: What a CONFIG file is named, for completion: kart files and fastest-lap vehicle files.
CONFIG_SUFFIXES = (".yaml", ".yml", ".xml")


def complete_config(incomplete: str) -> list[str]:
    """Shell completion of a CONFIG: shipped config names, config files and directories."""
    names = [] if "/" in incomplete else _shipped_names(incomplete)
    folder, slash, start = incomplete.rpartition("/")
    prefix = folder + slash  # "" in the working directory, "/" at the root
    try:
        entries = sorted(Path(prefix or ".").iterdir())
    except OSError:
        entries = []
    for entry in entries:
        if not entry.name.startswith(start) or (entry.name.startswith(".") and not start):
            continue
        if entry.is_dir():
            names.append(f"{prefix}{entry.name}/")
        elif entry.suffix.lower() in CONFIG_SUFFIXES:
            names.append(f"{prefix}{entry.name}")
    return names


def _complete_set(incomplete: str) -> list[str]:
    from kartcli.inputs.keys import NUMERIC_KEYS

    return [f"{key}=" for key in NUMERIC_KEYS if key.startswith(incomplete)]


Configs = Annotated[
    list[str],
    typer.Argument(
        metavar="CONFIG...",
        help=(
            "Kart YAML files, fastest-lap vehicle files (.xml), names of shipped configs "
            "such as reference or oversteer, or - for YAML on stdin."
        ),
        show_default=False,
        autocompletion=complete_config,
    ),
]
Config = Annotated[
    str,
    typer.Argument(
        metavar="CONFIG",
        help="A kart YAML file, a fastest-lap vehicle file (.xml), a shipped config name, "
        "or - for YAML on stdin.",
        autocompletion=complete_config,
    ),
]
Sets = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        metavar="KEY=VALUE",
        help="Override a kart-file key for this run, units allowed (repeatable, in order); "
        "KEY+=VALUE, KEY-=VALUE and KEY*=FACTOR change the file's value (+=2% on a fraction "
        "is 2 percentage points); a tyre coefficient is BLOCK.COEFFICIENT "
        "(rear_tyre.pDy1=1.6).",
        autocompletion=_complete_set,
    ),
]
FormatOption = Annotated[
    Format | None,
    typer.Option(
        "--format",
        "-f",
        case_sensitive=False,  # --format CSV as --format csv
        help="table (engineering units) or csv/json (SI); by default the -o suffix's "
        "(.csv, .json), else table.",
        # None when not given, so that the -o suffix can decide; the help says "else table"
        show_default=False,
    ),
]
Output = Annotated[
    Path | None,
    typer.Option(
        "--output",
        "-o",
        metavar="FILE",
        help="Write to FILE (complete or not at all); its suffix sets the format; - is stdout.",
        show_default=False,
    ),
]
ManoeuvreOption = Annotated[
    Manoeuvre, typer.Option("--manoeuvre", "-m", help="The quantity held constant.")
]
Dpi = Annotated[
    int | None,
    typer.Option(
        "--dpi",
        min=1,
        help="Pixels per inch of a raster plot (.png); default 100.",
        show_default=False,
    ),
]
Size = Annotated[
    str | None,
    typer.Option(
        "--size",
        metavar="WxH",
        help="Plot size in inches, e.g. 8x5 (or with a unit: 20x12cm, 200x120mm).",
        show_default=False,
    ),
]


def _complete_columns(incomplete: str) -> list[str]:
    from kartcli.inputs.columns import COLUMNS as DECLARED

    done, _, start = incomplete.rpartition(",")
    prefix = f"{done}," if done else ""
    return [f"{prefix}{name}" for name in DECLARED if name.startswith(start)]


def whole_number(text: str | int) -> int:
    """An integer option's value: ``100000``, ``100_000`` or a whole number written as a
    float, ``1e5`` or ``1.0e5`` (typer hands the default over as it is).

    Raises
    ------
    typer.BadParameter
        For text that is no number, or a number with a fraction (``1.5e0``).
    """
    if isinstance(text, int):
        return text
    written = text.strip()
    try:
        return int(written)
    except ValueError:
        pass
    try:
        number = float(written)
    except ValueError:
        raise typer.BadParameter(f"{printable(text)!r} is not a whole number") from None
    if not number.is_integer():  # False for inf and nan too
        raise typer.BadParameter(f"{printable(text)!r} is not a whole number") from None
    return int(number)


#: ``--columns``, last but one option of every command with a ``--format``.
Columns = Annotated[
    list[str] | None,
    typer.Option(
        "--columns",
        metavar="NAME,...",
        autocompletion=_complete_columns,
        help="Only these output columns, in this order, their names separated by "
        "commas (table, CSV and JSON).",
        show_default=False,
    ),
]
#: ``--strict``, the last option of every command.
Strict = Annotated[
    bool,
    typer.Option(
        "--strict",
        envvar="KARTCLI_STRICT",
        show_envvar=False,  # the help names it
        help="Every warning is an error: exit 2, nothing written (or KARTCLI_STRICT=1).",
        show_default=False,
    ),
]

#: The held values a manoeuvre defaults to, where a command has defaults (diagram, understeer).
HELD_DEFAULTS = {"speed": "8,12,16 m/s", "radius": "10,20,40 m", "steer_angle": "1,2,3 deg"}


# NamedTuples rather than frozen dataclasses: this module is imported by every command
# that runs, and the three dataclasses cost 1.5 ms of its start-up (2 % of `turn`'s).


class Warnings(NamedTuple):
    """What one run does with its warnings: a ``kartcli: warning:`` line each on stderr,
    or with ``--strict`` the error (exit status 2) that stops the run before anything
    is written. The parsers of this module are handed one (``warn=``)."""

    strict: bool = False

    def __call__(self, warnings: Sequence[str]) -> None:
        """Give the warnings: as lines on stderr, or with ``--strict`` as the error."""
        if not warnings:
            return
        if self.strict:
            raise InputError("\n".join(f"--strict: {warning}" for warning in warnings))
        for warning in warnings:
            sys.stderr.write(f"kartcli: warning: {warning}\n")

    def refuse(self, warnings: Sequence[str]) -> None:
        """With ``--strict``, the warnings as the error that stops the run, to be called
        before anything is written; nothing without it (they are given after the output)."""
        if self.strict:
            self(warnings)


class Plot(NamedTuple):
    """A drawing to write: its format (png, svg, pdf), where (None: stdout), its pixels
    per inch (None: :data:`kartcli.cli.plotting.DEFAULT_DPI`) and its size in inches
    (``--size``, else the command's own ``plot_size``, resolved once here)."""

    format: str
    path: Path | None
    dpi: int | None
    size: tuple[float, float]


class Destination(NamedTuple):
    """Where and how a command's output is written, resolved once (:func:`destination`).

    ``format`` is that of the rows (table, csv, json, parquet), or the plot's when
    only a plot is written; ``path`` is None for stdout; ``columns`` those of
    ``--columns`` (None: all); ``plot`` the drawing written instead of the rows
    (:attr:`rows` false) or beside them (montecarlo's histograms, the rows then
    going to stdout); ``plot_warnings`` what the plot options are warned of, given
    with the result's.
    """

    command: str
    format: str
    path: Path | None
    columns: tuple[str, ...] | None = None
    strict: bool = False
    plot: Plot | None = None
    plot_warnings: tuple[str, ...] = ()

    @property
    def rows(self) -> bool:
        """Whether rows are written (and not only a plot)."""
        return self.format not in PLOT_FORMATS

    @property
    def warn(self) -> Warnings:
        """What this run does with its warnings (``--strict``)."""
        return Warnings(self.strict)

    def pick(self, available: Sequence[str]) -> list[str]:
        """The columns written: those of ``--columns`` (each one of ``available``), or all."""
        if self.columns is None:
            return list(available)
        for name in self.columns:
            if name not in available:
                from kartcli.errors import choices, suggest

                listed = choices(available, "the header of --format csv without --columns")
                raise InputError(
                    f"--columns {printable(name)}: not a column of this output"
                    f"{suggest(name, list(available))}; its columns are {listed}"
                )
        return list(self.columns)


class Plots(StrEnum):
    """How a command plots, when its ``--format`` names no plot format."""

    #: Not at all: a plot suffix is a format it does not write.
    never = "never"
    #: ``-o FILE.png|svg|pdf`` is a plot instead of the rows (step-steer, frequency-response).
    instead = "instead"
    #: ``-o FILE.png|svg|pdf`` is a plot, and the rows go to stdout (montecarlo).
    beside = "beside"


def destination(
    command: str,
    fmt: Enum | str | None,
    path: Path | None,
    columns: Sequence[str] | None = None,
    strict: bool = False,
    *,
    formats: Sequence[str] = EMITTED_FORMATS,
    default: str | None = "table",
    plots: Plots = Plots.never,
    named_by_suffix: bool = True,
    dpi: int | None = None,
    size: str | None = None,
    plot_size: tuple[float, float] = (0.0, 0.0),
) -> Destination:
    """A command's output, resolved once, before any work, from its options.

    ``fmt`` is ``--format`` (None when not given), which takes ``formats``;
    ``path`` is ``-o``; ``default`` the format when neither ``--format`` nor a
    known ``-o`` suffix names one (None: a plot, whose suffix must then be given,
    as for diagram); ``named_by_suffix`` false keeps the suffix from naming a
    format (import's kart file is YAML whatever its name); ``dpi``, ``size``
    (as given) and ``plot_size`` (inches, when ``--size`` is not given) are a plot's.

    The format follows the ``-o`` suffix unless ``--format`` is given; a
    ``--format`` that contradicts a known suffix, a suffix for a format the
    command does not write, Parquet to stdout, an ``-o`` that cannot be written
    (:func:`kartcli.cli.destination.check_output_path`), an unknown
    ``--columns`` name and plot options that do not apply are usage errors here.
    With ``--strict`` the plot options' warnings are refused here too.
    """
    # here, not at the top: kartcli --help imports every command module, and this one,
    # and has no use for the -o rules (2-3 ms of its start-up)
    from kartcli.cli.destination import check_output_path, is_stdout

    chosen = fmt.value if isinstance(fmt, Enum) else fmt
    named = named_by_suffix and path is not None and not is_stdout(path)
    suffix = path.suffix.lower() if named and path is not None else ""
    by_suffix = SUFFIX_FORMATS.get(suffix)
    plot = None
    if plots is not Plots.never and by_suffix in PLOT_FORMATS and by_suffix not in formats:
        assert path is not None and by_suffix is not None
        if plots is Plots.instead and chosen is not None:
            raise InputError(
                f"-o {path} is a plot; --format {chosen} is for data: drop one of them"
            )
        plot = by_suffix
        written = by_suffix if plots is Plots.instead else chosen or default
    elif by_suffix is not None and chosen is not None and chosen != by_suffix:
        raise InputError(
            f"-o {path}: the suffix {suffix} says {by_suffix}, but --format is "
            f"{chosen}; drop --format or name the file for it"
        )
    elif by_suffix is not None and chosen is None and by_suffix not in formats:
        raise InputError(
            f"-o {path}: {command} does not write {by_suffix} (it writes "
            f"{', '.join(formats)}); use another suffix or --format"
        )
    else:
        written = chosen or by_suffix or default
        if written in PLOT_FORMATS:
            plot = written
    if written is None:  # a plot, by the suffix
        if path is None or is_stdout(path):
            raise InputError(
                f"{command} needs -o FILE.png|svg|pdf for a plot, or --format csv|json"
            )
        from kartcli.cli import plotting

        written = plot = plotting.check_plot_path(path)
    if written in BINARY_FORMATS and is_stdout(path):
        raise InputError("--format parquet needs -o FILE (Parquet is not written to stdout)")
    if plot or written in PLOT_FORMATS or dpi is not None or size is not None:
        from kartcli.cli import plotting  # only where a plot, --dpi or --size is in play

        inches, plot_warnings = plotting.settings(plot or written, path, dpi, size, plot_size)
    else:
        inches, plot_warnings = plot_size, []
    Warnings(strict).refuse(plot_warnings)
    picked = _column_names(columns)
    if picked is not None and written in PLOT_FORMATS:
        raise InputError(
            f"--columns: a {written} plot has no columns; they are the points' (csv, json)"
        )
    if path is not None:
        check_output_path(path)
    drawing = None if plot is None else Plot(plot, path, dpi, inches)
    rows_path = None if plot is not None and written not in PLOT_FORMATS else path
    return Destination(command, written, rows_path, picked, strict, drawing, tuple(plot_warnings))


def _column_names(given: Sequence[str] | None) -> tuple[str, ...] | None:
    """The names ``--columns`` gives, refusing, before any work, a name that is no column
    of any output."""
    if not given:
        return None
    names = [n.strip() for item in given for n in item.split(",") if n.strip()]
    if not names:
        raise InputError("--columns: expected column names, e.g. --columns config,speed")
    if len(set(names)) != len(names):
        raise InputError("--columns: a column is listed twice")
    from kartcli.inputs.columns import COLUMNS as DECLARED

    for name in names:
        if name not in DECLARED:
            from kartcli.errors import suggest

            raise InputError(
                f"--columns {printable(name)}: no such column{suggest(name, list(DECLARED))}"
            )
    return tuple(names)


def load(
    configs: list[str], sets: list[str] | None, *, warn: Warnings, base: str | None = None
) -> list[KartConfig]:
    """The configs with ``--set`` applied, labelled apart; implausible values are warned of.

    ``base`` (compare's) comes first and takes no ``--set``. ``-`` is read from
    stdin once, however often it is named. Every config that cannot be loaded
    is reported, a line each, before the error is raised.
    """
    from kartcli.inputs.karts import (
        STDIN,
        distinct_labels,
        implausible,
        load_kart,
        parse_assignment,
        read_stdin,
    )

    overrides = [parse_assignment(item) for item in sets or []]  # in order: relative ones
    named: list[tuple[str, list[tuple[str, str]]]] = [(base, [])] if base is not None else []
    named += [(spec, overrides) for spec in configs]
    stdin = read_stdin() if any(spec == STDIN for spec, _ in named) else None
    loaded: list[KartConfig] = []
    problems: list[InputError] = []
    for spec, given in named:
        try:
            loaded.append(load_kart(spec, given, data=stdin if spec == STDIN else None))
        except InputError as error:
            problems.append(error)
    if problems:
        joined = InputError("\n".join(dict.fromkeys(str(problem) for problem in problems)))
        for problem in problems:
            joined.places |= problem.places  # where each problem is, for CI annotations
        raise joined
    warn(list(dict.fromkeys(w for config in loaded for w in implausible(config))))
    return distinct_labels(loaded)


def values(
    text: str,
    dimension: str,
    option: str,
    *,
    warn: Warnings,
    positive: bool = True,
    plausible: tuple[float, float] | None = None,
) -> npt.NDArray[np.float64]:
    """The SI values of an option that takes a value, a list or a range.

    Bare numbers implausible in SI but plausible in another unit (``--speed
    150``) are handed to ``warn`` (:func:`kartcli.inputs.values.implausible`;
    ``plausible`` overrides the dimension's range).
    """
    from kartcli.inputs.values import checked_values

    parsed, warning = checked_values(
        text, dimension, option, positive=positive, plausible=plausible
    )
    warn([warning] if warning else [])
    return parsed


def value(
    text: str,
    dimension: str,
    option: str,
    *,
    warn: Warnings,
    plausible: tuple[float, float] | None = None,
) -> float:
    """The SI value of an option that takes exactly one positive value."""
    parsed = values(text, dimension, option, warn=warn, plausible=plausible)
    if len(parsed) != 1:
        raise InputError(f"{option} {text!r}: give one {dimension}")
    return float(parsed[0])


def nonzero(text: str, dimension: str, option: str, *, warn: Warnings) -> float:
    """One value of either sign (a right turn is negative), not zero."""
    parsed = values(text, dimension, option, warn=warn, positive=False)
    if len(parsed) != 1:
        raise InputError(f"{option} {text!r}: give one {dimension}")
    if parsed[0] == 0:
        raise InputError(f"{option} {text!r}: must not be zero (a step of nothing has no response)")
    return float(parsed[0])


def ramp_time(text: str, *, warn: Warnings) -> float:
    """``--ramp-time``: how long the steer takes to reach δ0, zero (an ideal step) or more, s."""
    parsed = values(text, "time", "--ramp-time", warn=warn, positive=False)
    if len(parsed) != 1:
        raise InputError(f"--ramp-time {text!r}: give one time")
    if not parsed[0] >= 0:
        raise InputError(f"--ramp-time {text!r}: must not be negative (0 is an ideal step)")
    return float(parsed[0])


def spoken(si: Sequence[float], text: str, dimension: str) -> str:
    """SI values in the unit ``text`` gave them in: ``40, 45 km/h`` for ``--speed 40,45km/h``."""
    from kartcli.inputs.values import in_unit, written_unit

    unit, to_si = written_unit(text, dimension)
    shown = [f"{in_unit(x, to_si):.6g}" for x in si]
    return f"{', '.join(shown)} {unit}".rstrip()


HELD_OPTIONS = {"speed": "--speed", "radius": "--radius", "steer_angle": "--steer"}


def held(
    manoeuvre: Manoeuvre,
    given: dict[str, str | None],
    defaults: dict[str, str] | None = None,
    *,
    warn: Warnings,
    positive_steer: bool = False,
) -> npt.NDArray[np.float64]:
    """The held values of the manoeuvre's own option, refusing the other two options."""
    needed = manoeuvre.held
    for name, text in given.items():
        if text is not None and name != needed:
            raise InputError(
                f"{HELD_OPTIONS[name]} does not apply to --manoeuvre {manoeuvre.value}"
            )
    text = given[needed] or (defaults or {}).get(needed)
    if text is None:
        raise InputError(f"--manoeuvre {manoeuvre.value} needs {HELD_OPTIONS[needed]}")
    positive = needed != "steer_angle" or positive_steer
    dimension = OPERATING_DIMENSIONS[needed]
    return values(text, dimension, HELD_OPTIONS[needed], warn=warn, positive=positive)
