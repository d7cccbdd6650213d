"""What every command shares: its option types, loading configs, parsing values, emitting.

A command module (kartcli/cli/commands/) declares its parameters with the types
here and hands its :class:`~kartcli.analysis.result.Result` to :func:`emit`, so that
``--set``, ``--format``, ``-o``, ``--columns`` and ``--strict`` read and behave
alike in every command without code of its own:

- the format follows the ``-o`` suffix unless ``--format`` is given (a
  ``--format`` that contradicts the suffix is a usage error), ``-o -`` is stdout;
- ``-`` as a CONFIG is YAML read from stdin; several bad configs are all reported;
- a bare number implausible in SI and plausible in another unit is warned of;
- ``--strict`` (``KARTCLI_STRICT=1``) turns every warning into an error before
  anything is written;
- a table on a terminal fits its width; ``--columns`` picks the columns.

``--strict`` (every command) and ``--columns`` (every command with a
``--format``) are added by :class:`kartcli.cli.process.KartcliCommand`
(:func:`shared_parameters`); their values are read from the click context.
Like the command modules, this one imports only typer and light kartcli
modules; numpy, yaml and rich come with the work that needs them.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from enum import Enum, StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.cli import _click as click
from kartcli.cli._click import STRING, ParameterSource, get_current_context
from kartcli.errors import InputError, printable
from kartcli.manoeuvre import OPERATING_DIMENSIONS, Manoeuvre

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli.analysis.result import Result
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
#: What :func:`emit` writes, for a command with no ``--format`` of its own.
EMITTED_FORMATS = ("table", "csv", "json")

#: Context keys under which the shared options keep their values.
STRICT = "kartcli.strict"
COLUMNS = "kartcli.columns"
LOADED = "kartcli.configs"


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
        help="Override a kart-file key for this run, units allowed (repeatable).",
        autocompletion=_complete_set,
    ),
]
FormatOption = Annotated[
    Format,
    typer.Option(
        "--format",
        "-f",
        help="table (engineering units) or csv/json (SI); by default the -o suffix's "
        "(.csv, .json), else table.",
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

#: The held values a manoeuvre defaults to, where a command has defaults (diagram, understeer).
HELD_DEFAULTS = {"speed": "8,12,16 m/s", "radius": "10,20,40 m", "steer_angle": "1,2,3 deg"}


def _context() -> click.Context | None:
    return get_current_context(silent=True)


def _remember(ctx: click.Context, param: click.Parameter, value: Any) -> Any:
    ctx.meta[f"kartcli.{param.name}"] = value
    return value


def _complete_columns(_ctx: Any, _args: list[str], incomplete: str) -> list[str]:
    from kartcli.inputs.columns import COLUMNS as DECLARED

    done, _, start = incomplete.rpartition(",")
    prefix = f"{done}," if done else ""
    return [f"{prefix}{name}" for name in DECLARED if name.startswith(start)]


def shared_parameters() -> list[click.Parameter]:
    """``--columns`` and ``--strict``, which :class:`kartcli.cli.process.KartcliCommand` adds to
    the commands (``--columns`` to those with a ``--format``); their values go to the
    context, for :func:`emit` and :func:`warn`."""
    from typer.core import TyperOption

    return [
        TyperOption(
            param_decls=["--columns"],
            type=STRING,
            multiple=True,
            metavar="NAME,...",
            expose_value=False,
            callback=_remember,
            autocompletion=_complete_columns,
            help="Only these output columns, in this order, their names separated by "
            "commas (table, CSV and JSON).",
        ),
        TyperOption(
            param_decls=["--strict"],
            is_flag=True,
            default=False,
            envvar="KARTCLI_STRICT",
            expose_value=False,
            callback=_remember,
            help="Every warning is an error: exit 2, nothing written (or KARTCLI_STRICT=1).",
        ),
    ]


def strict() -> bool:
    """Whether warnings are errors: ``--strict`` or ``KARTCLI_STRICT=1``."""
    ctx = _context()
    if ctx is not None and STRICT in ctx.meta:
        return bool(ctx.meta[STRICT])
    return os.environ.get("KARTCLI_STRICT", "").strip().lower() not in ("", "0", "false", "no")


def selected_columns() -> list[str] | None:
    """The ``--columns`` given, or None."""
    ctx = _context()
    given = ctx.meta.get(COLUMNS) if ctx is not None else None
    if not given:
        return None
    names = [n.strip() for item in given for n in item.split(",") if n.strip()]
    if not names:
        raise InputError("--columns: expected column names, e.g. --columns config,speed")
    if len(set(names)) != len(names):
        raise InputError("--columns: a column is listed twice")
    return names


def columns(available: Sequence[str]) -> list[str]:
    """The output columns: those of ``--columns`` (each one of ``available``), or all."""
    chosen = selected_columns()
    if chosen is None:
        return list(available)
    for name in chosen:
        if name not in available:
            from kartcli.errors import suggest

            raise InputError(
                f"--columns {printable(name)}: not a column of this output"
                f"{suggest(name, list(available))}; its columns are {', '.join(available)}"
            )
    return chosen


def _check_column_names() -> None:
    """Refuse, before any work, a ``--columns`` name that is no column of any output."""
    from kartcli.inputs.columns import COLUMNS as DECLARED

    for name in selected_columns() or []:
        if name not in DECLARED:
            from kartcli.errors import suggest

            raise InputError(
                f"--columns {printable(name)}: no such column{suggest(name, list(DECLARED))}"
            )


def load(
    configs: list[str], sets: list[str] | None, *, base: str | None = None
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

    overrides = dict(parse_assignment(item) for item in sets or [])
    named: list[tuple[str, dict[str, str]]] = [(base, {})] if base is not None else []
    named += [(spec, overrides) for spec in configs]
    stdin = read_stdin() if any(spec == STDIN for spec, _ in named) else None
    loaded: list[KartConfig] = []
    problems: list[str] = []
    for spec, given in named:
        try:
            loaded.append(load_kart(spec, given, data=stdin if spec == STDIN else None))
        except InputError as error:
            problems.append(str(error))
    if problems:
        raise InputError("\n".join(dict.fromkeys(problems)))
    warn(list(dict.fromkeys(w for config in loaded for w in implausible(config))))
    labelled = distinct_labels(loaded)
    ctx = _context()
    if ctx is not None:
        ctx.meta.setdefault(LOADED, []).extend(labelled)
    return labelled


def _value(fmt: object) -> str | None:
    return fmt.value if isinstance(fmt, Enum) else (None if fmt is None else str(fmt))


def _format_parameter(ctx: click.Context) -> click.Parameter | None:
    return next((p for p in ctx.command.params if "--format" in getattr(p, "opts", ())), None)


def output_format(fmt: object, output: Path | None, *, plots_elsewhere: bool = False) -> str | None:
    """The format to write: the ``-o`` suffix's unless ``--format`` was given.

    ``fmt`` is the command's ``--format`` value (its default when not given).
    An explicit ``--format`` contradicting a known suffix, and a suffix for a
    format the command does not write, are usage errors; an unknown suffix
    keeps ``fmt``. ``plots_elsewhere`` lets a plot suffix the ``--format``
    does not name pass: a command that plots by the suffix itself
    (:func:`kartcli.cli.plotting.plot_or_data`) never emits rows there.
    """
    chosen = _value(fmt)
    ctx = _context()
    from kartcli.cli.destination import is_stdout

    if ctx is None or output is None or is_stdout(output):
        return chosen
    by_suffix = SUFFIX_FORMATS.get(output.suffix.lower())
    if by_suffix is None:
        return chosen
    parameter = _format_parameter(ctx)
    choices = getattr(getattr(parameter, "type", None), "choices", None)
    writable = [str(c) for c in choices] if choices else list(EMITTED_FORMATS)
    if plots_elsewhere and by_suffix in PLOT_FORMATS and by_suffix not in writable:
        return chosen
    given = False
    if parameter is not None and parameter.name is not None:
        source = ctx.get_parameter_source(parameter.name)
        given = source not in (None, ParameterSource.DEFAULT)
    if given:
        if chosen != by_suffix:
            raise InputError(
                f"-o {output}: the suffix {output.suffix} says {by_suffix}, but --format is "
                f"{chosen}; drop --format or name the file for it"
            )
        return chosen
    if by_suffix not in writable:
        raise InputError(
            f"-o {output}: {ctx.info_name} does not write {by_suffix} (it writes "
            f"{', '.join(writable)}); use another suffix or --format"
        )
    return by_suffix


def precheck(output: Path | None, option: str = "-o") -> None:
    """Refuse, before any work is done, an output path that cannot be written, a format
    that contradicts its suffix and an unknown ``--columns`` name.

    ``option`` names the path in messages; a second output (``--junit``) is only checked
    for being writable.
    """
    ctx = _context()
    if ctx is not None and option == "-o":
        parameter = _format_parameter(ctx)
        if parameter is not None and parameter.name in ctx.params:
            output_format(ctx.params[parameter.name], output, plots_elsewhere=True)
    _check_column_names()
    if output is not None:
        from kartcli.cli.destination import check_output_path

        check_output_path(output, option)


def titled(result: Result) -> str:
    """The result's title with the ``name`` of each config loaded: what a table shows."""
    ctx = _context()
    loaded: list[KartConfig] = ctx.meta.get(LOADED, []) if ctx is not None else []
    named = {}
    for config in loaded:
        name = config.text.get("name", "").strip()
        named[config.label] = f"{name} ({config.label})" if name and name != config.label else ""
    described = [text for text in named.values() if text]
    return f"{result.title}: {'; '.join(described)}" if described else result.title


def terminal_width() -> int | None:
    """Columns of the terminal stdout is, or None when it is a pipe or a file."""
    if sys.stdout is None or not sys.stdout.isatty():
        return None
    import shutil

    return shutil.get_terminal_size().columns  # COLUMNS when set, else the terminal's


def colour_allowed() -> bool:
    """Colour on a terminal, unless NO_COLOR is set (no-color.org) or TERM is dumb."""
    return not os.environ.get("NO_COLOR") and os.environ.get("TERM") != "dumb"


def emit(result: Result, fmt: object, output: Path | None) -> None:
    """Write ``result`` in ``fmt`` (or the format of the ``-o`` suffix) to ``output``
    (stdout when None or ``-``), then its warnings; with ``--strict`` a warning is
    an error raised before anything is written."""
    from kartcli.cli.destination import is_stdout, write_text
    from kartcli.cli.render import render

    chosen = output_format(fmt, output) or "table"
    if chosen not in EMITTED_FORMATS:
        raise InputError(f"--format {chosen}: this output is written as table, csv or json")
    picked = columns(result.columns)
    every_column = selected_columns() is not None
    if every_column:
        result.columns, result.layout = picked, None
    refuse_if_strict(result.warnings)
    width = terminal_width() if is_stdout(output) and chosen == "table" else None
    colour = width is not None and colour_allowed()
    if chosen == "table":
        result.title = titled(result)
    text = render(result, chosen, colour=colour, width=width, every_column=every_column)
    write_text(text, output)
    warn(result.warnings)


def emit_plot(
    draw: Callable[[], Any],
    fmt: str,
    output: Path,
    *,
    warnings: Sequence[str] = (),
    dpi: int | None = None,
) -> None:
    """Draw and write a plot as :func:`emit` writes a table: with ``--strict`` the
    ``warnings`` are checked before anything is drawn, the file is whole or absent,
    then the warnings are printed."""
    from kartcli.cli.plotting import save

    if selected_columns() is not None:
        raise InputError(
            f"--columns: a {fmt} plot has no columns; they are the points' (csv, json)"
        )
    refuse_if_strict(warnings)
    save(draw(), output, fmt, dpi=dpi)
    warn(list(warnings))


def refuse_if_strict(warnings: Sequence[str]) -> None:
    """With ``--strict``, the warnings as the error that stops the command, to be called
    before anything is written; nothing without it (they are printed after the output)."""
    if strict():
        warn(list(warnings))


def warn(warnings: list[str]) -> None:
    """Each warning as one ``kartcli: warning:`` line on stderr; with ``--strict`` each is
    an error line instead, and the command stops with exit status 2."""
    if not warnings:
        return
    if strict():
        raise InputError("\n".join(f"--strict: {warning}" for warning in warnings))
    for warning in warnings:
        sys.stderr.write(f"kartcli: warning: {warning}\n")


def values(
    text: str,
    dimension: str,
    option: str,
    *,
    positive: bool = True,
    plausible: tuple[float, float] | None = None,
) -> npt.NDArray[np.float64]:
    """The SI values of an option that takes a value, a list or a range.

    Bare numbers implausible in SI but plausible in another unit (``--speed
    150``) are warned of (:func:`kartcli.inputs.values.implausible`; ``plausible``
    overrides the dimension's range).
    """
    from kartcli.inputs.values import checked_values

    parsed, warning = checked_values(
        text, dimension, option, positive=positive, plausible=plausible
    )
    warn([warning] if warning else [])
    return parsed


def value(
    text: str, dimension: str, option: str, *, plausible: tuple[float, float] | None = None
) -> float:
    """The SI value of an option that takes exactly one positive value."""
    parsed = values(text, dimension, option, plausible=plausible)
    if len(parsed) != 1:
        raise InputError(f"{option} {text!r}: give one {dimension}")
    return float(parsed[0])


def nonzero(text: str, dimension: str, option: str) -> float:
    """One value of either sign (a right turn is negative), not zero."""
    parsed = values(text, dimension, option, positive=False)
    if len(parsed) != 1:
        raise InputError(f"{option} {text!r}: give one {dimension}")
    if parsed[0] == 0:
        raise InputError(f"{option} {text!r}: must not be zero (a step of nothing has no response)")
    return float(parsed[0])


def ramp_time(text: str) -> float:
    """``--ramp-time``: how long the steer takes to reach δ0, zero (an ideal step) or more, s."""
    parsed = values(text, "time", "--ramp-time", positive=False)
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
    return values(text, OPERATING_DIMENSIONS[needed], HELD_OPTIONS[needed], positive=positive)
