"""The ``kartcli`` command line: the app and its commands, one line each.

A command is a module of :mod:`kartcli.cli.commands` (its options, its help, its
rows) whose function ``command`` is registered here under its name, as a
:class:`~kartcli.cli.process.KartcliCommand` (see :mod:`kartcli.cli.commands` for
what a command declares and how it writes). Start-up matters (kartcli runs in
shell loops), so this module and the command modules import only typer and light
kartcli modules; numpy, yaml, rich and polars are imported by the work that uses
them. Process plumbing (exit statuses, signals, the quick exit) is in
:mod:`kartcli.cli.process`; :func:`main` builds only the command that was asked
for, because typer converts every registered command's signature on each call.
"""

from __future__ import annotations

import importlib
import keyword
import sys
from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli import __version__
from kartcli.cli import process
from kartcli.cli.process import KartcliCommand, KartcliGroup
from kartcli.errors import ExitStatus

__all__ = ["COMMANDS", "app", "build", "main"]

#: Every command, in the order of the help.
COMMANDS = (
    "show",
    "understeer",
    "turn",
    "critical-speed",
    "limit",
    "handling",
    "stability",
    "step-steer",
    "frequency-response",
    "sweep",
    "diagram",
    "compare",
    "sensitivity",
    "import",
    "check",
    "montecarlo",
    "target",
    "figures",
    "log",
    "replay",
    "calibrate",
)

SETTINGS: dict[str, Any] = {
    "cls": KartcliGroup,
    "name": "kartcli",
    "help": (
        "Steady-state handling and stability of karts and other vehicles with a locked rear "
        "axle (SAE 2002-01-2179). Every command reports the kart and its ordinary "
        "counterpart (the same kart with a differential)."
    ),
    # No command is a usage error on stderr, like any other: stdout is for data.
    "no_args_is_help": False,
    "pretty_exceptions_enable": False,
    "context_settings": {"help_option_names": ["-h", "--help"]},
}


def _version(value: bool) -> None:
    if value:
        from kartcli.cli.destination import write_text

        write_text(f"kartcli {__version__}\n", None)
        raise typer.Exit()


def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """Steady-state handling and stability of locked-axle vehicles."""


def _module_name(command: str) -> str:
    """``critical-speed`` → ``critical_speed``; a keyword gets a trailing ``_`` (``import_``)."""
    name = command.replace("-", "_")
    return f"{name}_" if keyword.iskeyword(name) else name


def build(names: tuple[str, ...] = COMMANDS, *, completion: bool = True) -> typer.Typer:
    """The app with the commands ``names``: only their modules are imported.

    ``completion`` adds ``--install-completion`` and ``--show-completion`` and
    typer's completion for the shells: 1.4 % of the instructions of
    ``--version``, which a command that is run, rather than completed, goes without.
    """
    built = typer.Typer(**SETTINGS, add_completion=completion)
    built.callback()(_root)
    for name in names:
        module = importlib.import_module(f"kartcli.cli.commands.{_module_name(name)}")
        built.command(name, cls=KartcliCommand)(module.command)
    return built


def index() -> typer.Typer:
    """The app as its own help lists it: every command by name and help text, each
    registered without its options.

    ``kartcli --help``, a misspelt command and a TAB on the command's name need no
    more, and typer then converts no command's signature (fifteen conversions are
    a fifth of the instructions of ``kartcli --help``). Running a command always
    goes through :func:`build`, with its real options.
    """
    listed = typer.Typer(**SETTINGS, add_completion=True)
    listed.callback()(_root)
    for name in COMMANDS:
        command = importlib.import_module(f"kartcli.cli.commands.{_module_name(name)}").command

        def entry() -> None:
            """Stands for a command in the list; never run (app_for builds the real one)."""
            raise AssertionError("an index entry is never run")

        entry.__doc__ = command.__doc__
        listed.command(name, cls=KartcliCommand)(entry)
    return listed


if TYPE_CHECKING:
    #: The whole app, every command registered; built on first use.
    app: typer.Typer


def whole_app() -> typer.Typer:
    """The app with every command, built once (:data:`app`)."""
    if "app" not in globals():
        globals()["app"] = build()
    whole: typer.Typer = globals()["app"]
    return whole


def __getattr__(name: str) -> typer.Typer:
    if name != "app":
        raise AttributeError(f"module 'kartcli.cli.app' has no attribute {name!r}")
    return whole_app()


def main() -> None:
    """Console-script entry point: run the command asked for, then :func:`exit_now`."""
    import os

    # a shell asking for completions names the command in its variables, not in argv
    completing = bool(os.environ.get("_KARTCLI_COMPLETE"))
    process.stop_on_signals()
    try:
        app_for(completed_words() if completing else sys.argv[1:], completing=completing)()
        status: object = ExitStatus.OK
    except SystemExit as done:
        status = done.code
    if status == ExitStatus.OK:
        status = process.stopped_status()
    process.exit_now(status)


def completed_words() -> list[str]:
    """The words a shell has typed before the one it asks completions for, as typer's
    completion scripts pass them: ``COMP_WORDS`` and ``COMP_CWORD`` (bash), or
    ``_TYPER_COMPLETE_ARGS`` (zsh, fish, PowerShell)."""
    import os

    from kartcli.cli._click import split_arg_string

    if "COMP_WORDS" in os.environ:
        words = split_arg_string(os.environ["COMP_WORDS"])
        return words[1 : int(os.environ.get("COMP_CWORD", len(words)))]
    typed = os.environ.get("_TYPER_COMPLETE_ARGS", "")
    words = split_arg_string(typed)[1:]
    return words if typed.endswith(" ") else words[:-1]


def app_for(args: list[str], *, completing: bool = False) -> typer.Typer:
    """The app with only the command asked for, when one is named.

    Only that command's module is imported, and typer converts only its
    signature (it converts every registered command's on each call); a shell
    loop calling one command pays for that one, and so does a TAB after the
    command's name (``completing``: only then is shell completion set up for
    a named command). Anything else (no command, ``--help``, a misspelt name)
    gets the :func:`index` of every command, with ``--install-completion`` and
    ``--show-completion``.
    """
    name = next((a for a in args if not a.startswith("-")), None)
    if name in COMMANDS:
        return build((name,), completion=completing)
    if name is None and "--version" in args and "--help" not in args and not completing:
        return build((), completion=False)
    return index()
