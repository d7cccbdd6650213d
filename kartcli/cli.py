"""The ``kartcli`` command line: parse arguments, load karts, call the core, render.

Start-up matters (kartcli runs in shell loops), so this module imports only
typer and the light kartcli modules; numpy, yaml, rich and polars are imported
by the commands that use them. Every failure passes through
:meth:`KartcliGroup.main`, the one place that turns exceptions into messages
and exit statuses.
"""

from __future__ import annotations

import sys
import warnings
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NoReturn

import typer
from typer._click import exceptions as click_exceptions
from typer.core import TyperGroup

from kartcli import __version__
from kartcli.errors import ExitStatus, InputError, KartcliError
from kartcli.manoeuvre import OPERATING_DIMENSIONS, Manoeuvre

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli.config import KartConfig
    from kartcli.render import Result


def fail(message: str, status: int) -> NoReturn:
    """Print one line on stderr and exit with ``status``."""
    sys.stderr.write(f"kartcli: error: {message}\n")
    sys.stderr.flush()
    sys.exit(status)


class KartcliGroup(TyperGroup):
    """Typer's group with kartcli's error handling: one line on stderr, a documented status."""

    def main(  # type: ignore[override]
        self,
        args: list[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        # Floating-point overflow for extreme but valid karts yields inf or NaN,
        # which every output shows as a missing value; numpy's warning would
        # only be noise on stderr.
        warnings.filterwarnings("ignore", category=RuntimeWarning, module="kartcli")
        try:
            status = super().main(
                args, prog_name or "kartcli", complete_var, standalone_mode=False, **extra
            )
        except click_exceptions.UsageError as error:
            command = error.ctx.command_path if error.ctx else "kartcli"
            fail(f"{error.format_message()} (see '{command} --help')", ExitStatus.USAGE)
        except click_exceptions.ClickException as error:
            fail(error.format_message(), ExitStatus.USAGE)
        except typer.Abort:
            fail("aborted", ExitStatus.INTERRUPTED)
        except KartcliError as error:
            if error.status == ExitStatus.BROKEN_PIPE:
                sys.exit(error.status)
            fail(str(error), error.status)
        except BrokenPipeError:
            sys.exit(ExitStatus.BROKEN_PIPE)
        except SystemExit as done:
            # rich and click answer a closed pipe under help with exit status 1,
            # raised while handling the BrokenPipeError; kartcli's status is 141
            if isinstance(done.__context__, BrokenPipeError):
                sys.exit(ExitStatus.BROKEN_PIPE)
            raise
        except OSError as error:
            # Files kartcli reads or writes raise its own errors; what is left is
            # typer printing help or usage to a stdout that cannot take it.
            from kartcli.output import stdout_failed

            failure = stdout_failed(error)
            fail(str(failure), failure.status)
        sys.exit(status if isinstance(status, int) else ExitStatus.OK)


_APP_SETTINGS: dict[str, Any] = {
    "cls": KartcliGroup,
    "name": "kartcli",
    "help": (
        "Steady-state handling and stability of karts and other vehicles with a locked rear "
        "axle (SAE 2002-01-2179). Every command reports the kart and its ordinary "
        "counterpart (the same kart with a differential)."
    ),
    # No command is a usage error on stderr, like any other: stdout is for data.
    "no_args_is_help": False,
    "add_completion": False,
    "pretty_exceptions_enable": False,
    "context_settings": {"help_option_names": ["-h", "--help"]},
}
app = typer.Typer(**_APP_SETTINGS)


class Format(StrEnum):
    table = "table"
    csv = "csv"
    json = "json"


class SweepFormat(StrEnum):
    table = "table"
    csv = "csv"
    json = "json"
    parquet = "parquet"


class ModelChoice(StrEnum):
    kart = "kart"
    ordinary = "ordinary"
    both = "both"


def _version(value: bool) -> None:
    if value:
        from kartcli.output import write_text

        write_text(f"kartcli {__version__}\n", None)
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """Steady-state handling and stability of locked-axle vehicles."""


Configs = Annotated[
    list[str],
    typer.Argument(
        metavar="CONFIG...",
        help="Kart YAML files, or names of shipped configs such as reference or oversteer.",
        show_default=False,
    ),
]
Sets = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        metavar="KEY=VALUE",
        help="Override a kart-file key for this run, units allowed (repeatable).",
    ),
]
FormatOption = Annotated[
    Format, typer.Option("--format", "-f", help="table (engineering units) or csv/json (SI).")
]
Output = Annotated[
    Path | None,
    typer.Option(
        "--output",
        "-o",
        metavar="FILE",
        help="Write to FILE (complete or not at all).",
        show_default=False,
    ),
]


def _load(
    configs: list[str], sets: list[str] | None, *, base: str | None = None
) -> list[KartConfig]:
    """The configs with ``--set`` applied, labelled apart; implausible values are warned of.

    ``base`` (compare's) comes first and takes no ``--set``.
    """
    from kartcli.config import distinct_labels, implausible, load_kart, parse_assignment

    overrides = dict(parse_assignment(item) for item in sets or [])
    loaded = [load_kart(base)] if base is not None else []
    loaded += [load_kart(spec, overrides) for spec in configs]
    _warn(list(dict.fromkeys(w for config in loaded for w in implausible(config))))
    return distinct_labels(loaded)


def _emit(result: Result, fmt: str, output: Path | None) -> None:
    from kartcli.output import write_text
    from kartcli.render import render

    colour = output is None and fmt == "table" and sys.stdout.isatty()
    write_text(render(result, fmt, colour=colour), output)
    _warn(result.warnings)


def _warn(warnings: list[str]) -> None:
    for warning in warnings:
        sys.stderr.write(f"kartcli: warning: {warning}\n")


def _values(
    text: str, dimension: str, option: str, *, positive: bool = True
) -> npt.NDArray[np.float64]:
    from kartcli.ranges import parse_values

    values = parse_values(text, dimension, option)
    if positive and not (values > 0).all():
        raise InputError(f"{option} {text!r}: every value must be greater than zero")
    return values


def _value(text: str, dimension: str, option: str) -> float:
    """An option that takes exactly one positive value."""
    values = _values(text, dimension, option)
    if len(values) != 1:
        raise InputError(f"{option} {text!r}: give one {dimension}")
    return float(values[0])


HELD_OPTIONS = {"speed": "--speed", "radius": "--radius", "steer_angle": "--steer"}


def _held(
    manoeuvre: Manoeuvre,
    given: dict[str, str | None],
    defaults: dict[str, str] | None = None,
    *,
    positive_steer: bool = False,
) -> npt.NDArray[np.float64]:
    """The held values of the manoeuvre's own option, refusing the other two options."""
    needed = manoeuvre.held
    for name, value in given.items():
        if value is not None and name != needed:
            raise InputError(
                f"{HELD_OPTIONS[name]} does not apply to --manoeuvre {manoeuvre.value}"
            )
    text = given[needed] or (defaults or {}).get(needed)
    if text is None:
        raise InputError(f"--manoeuvre {manoeuvre.value} needs {HELD_OPTIONS[needed]}")
    positive = needed != "steer_angle" or positive_steer
    return _values(text, OPERATING_DIMENSIONS[needed], HELD_OPTIONS[needed], positive=positive)


def _precheck(output: Path | None) -> None:
    if output is not None:
        from kartcli.output import check_output_path

        check_output_path(output)


@app.command()
def understeer(
    configs: Configs,
    manoeuvre: Annotated[
        Manoeuvre, typer.Option("--manoeuvre", "-m", help="The quantity held constant.")
    ] = Manoeuvre.CONSTANT_SPEED,
    speed: Annotated[
        str | None, typer.Option(help="Held speed(s) for constant-speed, e.g. 15, 40km/h, 5:30:5.")
    ] = None,
    radius: Annotated[
        str | None, typer.Option(help="Held radius/radii for constant-radius, e.g. 10,20,40.")
    ] = None,
    steer: Annotated[
        str | None, typer.Option(help="Held steer angle(s) for constant-steer; bare = rad, 2deg.")
    ] = None,
    sets: Sets = None,
    fmt: FormatOption = Format.table,
    output: Output = None,
) -> None:
    """Understeer gradient K and handling-line intercept for one manoeuvre."""
    from kartcli import reports

    held = _held(manoeuvre, {"speed": speed, "radius": radius, "steer_angle": steer})
    _precheck(output)
    _emit(reports.understeer(_load(configs, sets), manoeuvre, held), fmt.value, output)


@app.command("critical-speed")
def critical_speed(
    configs: Configs, sets: Sets = None, fmt: FormatOption = Format.table, output: Output = None
) -> None:
    """Critical speed of the kart and of its ordinary counterpart, side by side."""
    from kartcli import reports

    _precheck(output)
    _emit(reports.critical_speed(_load(configs, sets)), fmt.value, output)


@app.command()
def stability(
    configs: Configs,
    speed: Annotated[
        str, typer.Option(help="Speed(s): 15, 5,10,15, or START:STOP:STEP such as 20:140:20km/h.")
    ] = "5:40:5",
    check: Annotated[
        bool, typer.Option("--check", help="Exit 4 if the kart is unstable at any speed given.")
    ] = False,
    sets: Sets = None,
    fmt: FormatOption = Format.table,
    output: Output = None,
) -> None:
    """Eigenvalues, natural frequency and damping of straight running at each speed."""
    from kartcli import reports
    from kartcli.errors import CheckFailed

    speeds = _values(speed, "speed", "--speed")
    _precheck(output)
    result = reports.stability(_load(configs, sets), speeds)
    _emit(result, fmt.value, output)
    if check:
        unstable = [r for r in result.rows if r["model"] == "kart" and not r["stable"]]
        if unstable:
            listed = ", ".join(f"{r['config']} at {r['speed']:g} m/s" for r in unstable[:5])
            more = f" and {len(unstable) - 5} more" if len(unstable) > 5 else ""
            raise CheckFailed(f"--check: the kart is unstable: {listed}{more}")


@app.command()
def show(
    configs: Configs, sets: Sets = None, fmt: FormatOption = Format.table, output: Output = None
) -> None:
    """The parsed parameters in SI and engineering units, with derived a, b and weight split."""
    from kartcli import reports

    _precheck(output)
    _emit(reports.show(_load(configs, sets)), fmt.value, output)


@app.command()
def sweep(
    configs: Configs,
    vary: Annotated[
        list[str] | None,
        typer.Option(
            metavar="NAME=SPEC",
            help="A key, speed, radius or steer_angle and its values: START:STOP:STEP or V1,V2,... "
            "(repeatable: the grid is the cartesian product).",
        ),
    ] = None,
    figures: Annotated[
        str | None,
        typer.Option(help="Comma-separated figures (default: all that the grid allows)."),
    ] = None,
    manoeuvre: Annotated[
        Manoeuvre, typer.Option("--manoeuvre", "-m", help="Manoeuvre for understeer_gradient.")
    ] = Manoeuvre.CONSTANT_SPEED,
    model: Annotated[ModelChoice, typer.Option(help="Which vehicle(s) to report.")] = (
        ModelChoice.both
    ),
    max_points: Annotated[
        int, typer.Option(help="Refuse grids with more points than this, per config.")
    ] = 50_000_000,
    sets: Sets = None,
    fmt: Annotated[
        SweepFormat, typer.Option("--format", "-f", help="table, csv, json or parquet (SI).")
    ] = SweepFormat.table,
    output: Output = None,
) -> None:
    """Evaluate figures over a grid of parameters, speeds, radii or steer angles."""
    from kartcli import sweep as sweeping

    plan = sweeping.plan(
        vary or [], figures, manoeuvre, model.value, max_points=max_points, fmt=fmt.value
    )
    if fmt is SweepFormat.parquet and output is None:
        raise InputError("--format parquet needs -o FILE (Parquet is not written to a terminal)")
    _precheck(output)
    karts = _load(configs, sets)
    if fmt is SweepFormat.table:
        _emit(sweeping.table(plan, karts), "table", output)
    else:
        _warn(sweeping.run(plan, karts, fmt.value, output))


@app.command()
def compare(
    base: Annotated[
        str, typer.Argument(metavar="BASE", help="The setup the others are compared with.")
    ],
    others: Annotated[
        list[str], typer.Argument(metavar="OTHER...", help="Setups to compare with BASE.")
    ],
    speed: Annotated[
        str, typer.Option(help="Speed(s) for K, gains and damping, e.g. 15 or 40,60km/h.")
    ] = "15",
    radius: Annotated[
        str | None, typer.Option(help="Radius/radii for the constant-radius intercept KR/R.")
    ] = None,
    show_all: Annotated[
        bool, typer.Option("--all", help="Show every parameter, not only those that differ.")
    ] = False,
    sets: Annotated[
        list[str] | None,
        typer.Option(
            "--set",
            metavar="KEY=VALUE",
            help="Override a key in every OTHER (not BASE) for this run (repeatable), e.g. "
            "kartcli compare reference reference --set rear_track=1.15.",
        ),
    ] = None,
    fmt: FormatOption = Format.table,
    output: Output = None,
) -> None:
    """Setups side by side: differing parameters and key figures, with deltas from BASE."""
    from kartcli import compare as comparing

    speeds = [float(u) for u in _values(speed, "speed", "--speed")]
    radii = [float(r) for r in _values(radius, "length", "--radius")] if radius else []
    _precheck(output)
    configs = _load(others, sets, base=base)
    if sets:
        from dataclasses import replace

        changed = ", ".join(sets)
        configs[1:] = [replace(c, label=f"{c.label} ({changed})") for c in configs[1:]]
    _emit(comparing.compare(configs, speeds, radii, show_all=show_all), fmt.value, output)


@app.command()
def sensitivity(
    config: Annotated[
        str, typer.Argument(metavar="CONFIG", help="A kart YAML file or shipped config name.")
    ],
    speed: Annotated[
        str, typer.Option(help="Speed for K (constant speed) and the damping ratio.")
    ] = "15",
    sets: Sets = None,
    fmt: FormatOption = Format.table,
    output: Output = None,
) -> None:
    """Derivative and elasticity of K, K0, neutral-steer and critical speed and damping to
    each parameter, ranked by magnitude."""
    from kartcli import sensitivity as sensing

    at = _value(speed, "speed", "--speed")
    _precheck(output)
    (kart,) = _load([config], sets)
    _emit(sensing.sensitivity(kart, at), fmt.value, output)


class DiagramKind(StrEnum):
    handling = "handling"
    gradient_vs_speed = "gradient-vs-speed"


class DataFormat(StrEnum):
    csv = "csv"
    json = "json"


DEFAULT_HELD = {"speed": "8,12,16", "radius": "10,20,40", "steer_angle": "1deg,2deg,3deg"}


@app.command()
def diagram(
    configs: Configs,
    kind: Annotated[
        DiagramKind, typer.Option(help="handling (a_y/g against α1 − α2 and l/R) or K against u.")
    ] = DiagramKind.handling,
    manoeuvre: Annotated[
        Manoeuvre, typer.Option("--manoeuvre", "-m", help="The quantity held constant.")
    ] = Manoeuvre.CONSTANT_SPEED,
    speed: Annotated[
        str | None,
        typer.Option(
            help="Held speeds (default 8,12,16 m/s); for gradient-vs-speed the range "
            "(default 5:40:0.25)."
        ),
    ] = None,
    radius: Annotated[str | None, typer.Option(help="Held radii (default 10,20,40 m).")] = None,
    steer: Annotated[
        str | None, typer.Option(help="Held steer angles (default 1deg,2deg,3deg).")
    ] = None,
    max_lateral_acceleration: Annotated[
        str, typer.Option(help="Top of the lines, e.g. 0.5g or 4.9 m/s2.")
    ] = "0.5g",
    sets: Sets = None,
    fmt: Annotated[
        DataFormat | None,
        typer.Option("--format", "-f", help="Print the points (SI) instead of plotting."),
    ] = None,
    output: Annotated[
        Path | None,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="The plot (.png, .svg, .pdf), or the points with --format.",
        ),
    ] = None,
) -> None:
    """Handling diagrams (the paper's Figs. 5-7) and K against speed (Fig. 3), as plots or data."""
    from kartcli import diagram as diagrams

    if fmt is None and output is None:
        raise InputError("diagram needs -o FILE.png|svg|pdf for a plot, or --format csv|json")
    plot_format = None
    if fmt is None:
        from kartcli.plot import check_plot_path

        assert output is not None
        plot_format = check_plot_path(output)
    _precheck(output)
    karts = _load(configs, sets)
    if kind is DiagramKind.gradient_vs_speed:
        if radius is not None or steer is not None:
            raise InputError("--kind gradient-vs-speed takes --speed only")
        speeds = _values(speed or "5:40:0.25", "speed", "--speed")
        result = diagrams.gradient_curves(karts, speeds)
    else:
        given = {"speed": speed, "radius": radius, "steer_angle": steer}
        # a handling diagram is drawn for a left turn, so steer angles are positive too
        held = _held(manoeuvre, given, DEFAULT_HELD, positive_steer=True)
        top = _value(max_lateral_acceleration, "acceleration", "--max-lateral-acceleration")
        result = diagrams.handling_lines(karts, manoeuvre, [float(v) for v in held], top)
    if plot_format is None:
        assert fmt is not None
        _emit(result, fmt.value, output)
        return
    from kartcli import plot

    assert output is not None
    names = ", ".join(k.label for k in karts)
    if kind is DiagramKind.gradient_vs_speed:
        marks = diagrams.neutral_steer_speeds(karts)
        figure = plot.gradient_diagram(result, marks, f"{names}: K against speed")
    else:
        figure = plot.handling_diagram(result, manoeuvre.value, f"{names}: {manoeuvre.value}")
    plot.save(figure, output, plot_format)
    _warn(result.warnings)


def main() -> None:
    """Console-script entry point.

    The process ends without the interpreter's teardown: with numpy and
    polars loaded, freeing every module at exit costs 40-100 ms (more than
    most commands take to run). Exit handlers still run and the standard
    streams are flushed first; every output file is already closed.
    """
    try:
        _app_for(sys.argv[1:])()
        status: object = ExitStatus.OK
    except SystemExit as done:
        status = done.code
    _exit_now(status)


def _exit_now(status: object) -> NoReturn:
    """``sys.exit(status)`` without tearing the interpreter down."""
    import atexit
    import os

    if isinstance(status, int):
        code = status
    else:
        if status is not None:
            print(status, file=sys.stderr)
        code = 0 if status is None else 1
    atexit._run_exitfuncs()  # what the interpreter would run before its teardown
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except BrokenPipeError:
            code = code or ExitStatus.BROKEN_PIPE
        except OSError as error:
            if stream is sys.stdout:
                from kartcli.output import stdout_failed

                sys.stderr.write(f"kartcli: error: {stdout_failed(error)}\n")
                code = code or ExitStatus.OUTPUT_FAILED
        except ValueError:  # closed by the caller
            pass
    os._exit(code)


def _app_for(args: list[str]) -> typer.Typer:
    """The app with only the command asked for, when one is named.

    Typer converts every command's signature on each call (about 4 ms for
    all of kartcli's); a shell loop calling one command pays for that one.
    Anything else (no command, ``--help``, a misspelt name) gets the whole app.
    """
    name = next((a for a in args if not a.startswith("-")), None)
    chosen = [c for c in app.registered_commands if _command_name(c) == name]
    if not chosen and not (name is None and "--version" in args and "--help" not in args):
        return app
    single = typer.Typer(**_APP_SETTINGS)
    single.registered_callback = app.registered_callback
    single.registered_commands = chosen
    return single


def _command_name(command: Any) -> str:
    return str(command.name or command.callback.__name__.replace("_", "-"))
