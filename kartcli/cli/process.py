"""The process around the commands: exceptions to exit statuses, and a quick exit.

Everything here is about being a well-behaved shell program, not about karts:

- :class:`KartcliGroup` is the one place where an exception becomes one line
  on stderr and a documented exit status (kartcli.errors.ExitStatus), so no
  user error ever shows a traceback;
- :class:`KartcliCommand` gives every command help paragraphs without stray
  line breaks, and option names in full however narrow the terminal;
- :func:`stop_on_signals` turns SIGINT and SIGTERM into exceptions that leave no
  partial output file, and :func:`stopped_status` makes a swallowed one a failure;
- :func:`exit_now` ends the process without the interpreter's teardown,
  which with numpy and polars loaded costs more than most commands take.
"""

from __future__ import annotations

import contextlib
import inspect  # typer has imported it already
import re
import sys
import warnings
from collections.abc import Iterator
from typing import Any, NoReturn

import typer
from typer.core import TyperCommand, TyperGroup

from kartcli.cli import _click as click
from kartcli.errors import ExitStatus, KartcliError, Terminated

#: click's exit code for a usage error, which gets a pointer to the help.
_USAGE_ERROR = 2


def fail(message: str, status: int) -> NoReturn:
    """Print the message on stderr, a ``kartcli: error:`` line per problem, and exit."""
    for line in message.splitlines() or [""]:
        sys.stderr.write(f"kartcli: error: {line}\n")
    sys.stderr.flush()
    sys.exit(status)


def reflow(text: str | None) -> str | None:
    """Help text with each paragraph on one line, for the help to wrap to the terminal.

    Rich help keeps the line breaks of a docstring, which wrapped at 100 columns
    break again at 80 (``\\b`` paragraphs are kept as written, as click does).
    """
    if not text:
        return text
    paragraphs = re.split(r"\n\s*\n", inspect.cleandoc(text))
    return "\n\n".join(
        p if p.startswith("\b") else " ".join(line.strip() for line in p.splitlines())
        for p in paragraphs
    )


class KartcliCommand(TyperCommand):
    """A typer command as every kartcli command is shown: the help reflowed
    (:func:`reflow`), and in the rich help the option names never wrap, so that
    ``--max-lateral-acceleration`` is shown whole at 80 columns.

    The options every command shares (``--columns``, ``--strict``) are
    parameters of its function, like its own (kartcli.cli.options).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.help = reflow(self.help)

    def format_help(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """The help, with every option's name whole however narrow the terminal."""
        with _whole_option_names():
            super().format_help(ctx, formatter)


@contextlib.contextmanager
def _whole_option_names() -> Iterator[None]:
    """Typer's option tables, with the columns of names and switches kept from wrapping.

    Typer lets rich size every column alike, and on a narrow terminal rich cuts
    the longest names (``--max-lateral-acceler…``); the types and the help
    wrap instead, the help folding a word longer than its column.

    A monkeypatch, because typer offers no public way: its rich help builds
    the tables inside ``rich_utils`` with no hook for their columns (typer 0.28
    has no setting for it, and rich_markup_mode only changes the markup), so the
    ``Table`` it builds them with is swapped for the time of one help. Typer is
    pinned below 0.29, whose rich_utils builds these tables; a test renders
    every command's help at 80 columns.
    """
    from rich.table import Table
    from rich.text import Text
    from typer import rich_utils

    class OptionsTable(Table):
        def add_row(self, *renderables: Any, **kwargs: Any) -> None:
            # the help is the last cell: a word too long for it (a list of figure
            # names) folds onto the next line rather than is cut
            for part in getattr(renderables[-1], "renderables", []) if renderables else []:
                if isinstance(part, Text):
                    part.overflow = "fold"
            super().add_row(*renderables, **kwargs)
            # the last two columns are the types and the help
            for column in self.columns[:-2]:
                column.no_wrap = True

    original = getattr(rich_utils, "Table")  # noqa: B009 - not re-exported by typer
    setattr(rich_utils, "Table", OptionsTable)  # noqa: B010
    try:
        yield
    finally:
        setattr(rich_utils, "Table", original)  # noqa: B010


class KartcliGroup(TyperGroup):
    """Typer's group with kartcli's error handling: one line on stderr, a documented status;
    its help, like each command's, with the option names whole."""

    def format_help(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """The help, with every option's name whole however narrow the terminal."""
        with _whole_option_names():
            super().format_help(ctx, formatter)

    def main(  # type: ignore[override]
        self,
        args: list[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        """Run the command line: every failure one stderr line and its exit status."""
        # Floating-point overflow for extreme but valid karts yields inf or NaN,
        # which every output shows as a missing value; numpy's warning would
        # only be noise on stderr.
        warnings.filterwarnings("ignore", category=RuntimeWarning, module="kartcli")
        try:
            status = super().main(
                args, prog_name or "kartcli", complete_var, standalone_mode=False, **extra
            )
        except typer.TyperException as error:  # click's usage and parameter errors
            context = getattr(error, "ctx", None)
            hint = ""
            if getattr(error, "exit_code", None) == _USAGE_ERROR:
                hint = f" (see '{context.command_path if context else 'kartcli'} --help')"
            fail(f"{error.format_message()}{hint}", ExitStatus.USAGE)
        except Terminated:
            fail("terminated", ExitStatus.TERMINATED)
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
            from kartcli.cli.destination import stdout_failed

            failure = stdout_failed(error)
            fail(str(failure), failure.status)
        except BaseException:
            # A signal's exception can come back as another: polars, imported while a
            # Ctrl-C lands, panics on it (pyo3's PanicException, a BaseException). The
            # output has been cleaned up on the way; the status is the signal's.
            from kartcli.interrupts import stop_requested

            if not stop_requested():
                raise
            sys.exit(stopped_status())
        sys.exit(status if isinstance(status, int) else ExitStatus.OK)


def stopped_status() -> int:
    """The status of a run that a signal asked to stop but that finished anyway, the
    exception having been swallowed on the way (kartcli.cli.interrupts.request_stop): its
    output is not to be trusted, so it is not a success."""
    from kartcli.interrupts import raise_if_stopped

    try:
        raise_if_stopped()
    except KeyboardInterrupt:
        sys.stderr.write("kartcli: error: aborted\n")
        return ExitStatus.INTERRUPTED
    except Terminated:
        sys.stderr.write("kartcli: error: terminated\n")
        return ExitStatus.TERMINATED
    return ExitStatus.OK


def stop_on_signals() -> None:
    """SIGINT raises KeyboardInterrupt as usual and SIGTERM raises
    :class:`~kartcli.errors.Terminated` (the default would end the process at
    once, leaving the temporary file of an output being written); both are also
    recorded, so that one swallowed on the way still stops the output
    (kartcli.cli.interrupts.request_stop)."""
    import signal

    from kartcli.interrupts import request_stop

    def interrupt(_signum: int, _frame: object) -> None:
        request_stop(KeyboardInterrupt)

    def terminate(_signum: int, _frame: object) -> None:
        request_stop(Terminated)

    signal.signal(signal.SIGINT, interrupt)
    signal.signal(signal.SIGTERM, terminate)


def exit_now(status: object) -> NoReturn:
    """``sys.exit(status)`` without tearing the interpreter down.

    Freeing every module at exit costs 40-100 ms with numpy and polars
    loaded. Exit handlers still run and the standard streams are flushed
    first; every output file is already closed.
    """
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
                from kartcli.cli.destination import stdout_failed

                sys.stderr.write(f"kartcli: error: {stdout_failed(error)}\n")
                code = code or ExitStatus.OUTPUT_FAILED
        except ValueError:  # closed by the caller
            pass
    os._exit(code)
