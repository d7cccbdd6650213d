"""Exit statuses and the errors that map to them.

Every failure a user can cause is a :class:`KartcliError`; the CLI turns it
into one line on stderr and its exit status, in one place
(:class:`kartcli.cli.process.KartcliGroup`). For library users the input errors
are also :class:`ValueError`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from enum import IntEnum


class ExitStatus(IntEnum):
    """The documented exit statuses of kartcli (docs/output.md, "Errors and exit statuses")."""

    OK = 0
    #: A figure was asked for that cannot be computed for this kart.
    NOT_COMPUTABLE = 1
    #: Bad command line, bad kart file, bad value: nothing was computed (``check``
    #: still writes its ``--junit`` report, of the problems).
    USAGE = 2
    #: The output could not be written (disk full, I/O error); no file was left.
    OUTPUT_FAILED = 3
    #: ``stability --check`` found an unstable speed, or ``check`` a requirement not met.
    CHECK_FAILED = 4
    #: Interrupted by Ctrl-C (128 + SIGINT); no partial output file was left.
    INTERRUPTED = 130
    #: The reader of stdout went away (128 + SIGPIPE), as in ``kartcli sweep … | head``.
    BROKEN_PIPE = 141
    #: Terminated (128 + SIGTERM, as ``timeout`` or a cancelled CI job sends); no
    #: partial output file was left.
    TERMINATED = 143


class Terminated(BaseException):
    """SIGTERM, raised in the main thread like KeyboardInterrupt for SIGINT, so that
    an output file being written is removed on the way out (kartcli.cli.process installs
    it for the command line; a library caller keeps its own handling)."""


class KartcliError(Exception):
    """A failure to report to the user as one line, with an exit status."""

    status = ExitStatus.USAGE


class InputError(KartcliError, ValueError):
    """A kart file, option or value is not what kartcli expects.

    ``places`` holds, for each problem (a line of the message) whose place is known, its
    line (1-based) in the file it names: the key of a kart file, the mark of a YAML
    syntax error; ``line`` gives it for an error of one problem. CI annotations point at
    them (``kartcli check``).
    """

    def __init__(self, *args: object, line: int | None = None) -> None:
        super().__init__(*args)
        self.places: dict[str, int] = {str(self): line} if line is not None else {}


class NotComputableError(KartcliError, ValueError):
    """The input is valid but the requested figure does not follow from it."""

    status = ExitStatus.NOT_COMPUTABLE


class OutputError(KartcliError):
    """The output could not be written completely."""

    status = ExitStatus.OUTPUT_FAILED


class CheckFailed(KartcliError):
    """A gate (``stability --check``, ``check``) failed; the data was still written."""

    status = ExitStatus.CHECK_FAILED


class ModelWarning(UserWarning):
    """A result the library computed where the model is doubtful: outside the linear range,
    a steady turn beyond the critical speed, a value in an implausible unit. The command
    line prints these as ``kartcli: warning:`` lines."""


def printable(text: object, limit: int = 40) -> str:
    """User text fit for a one-line message: escaped control characters, at most ``limit``."""
    shown = str(text)
    if not shown.isprintable():
        shown = repr(shown)[1:-1]
    return shown if len(shown) <= limit else shown[: limit - 1] + "…"


def suggest(key: str, choices: tuple[str, ...] | list[str]) -> str:
    """`` (did you mean 'mass'?)`` for a near miss, else the empty string."""
    import difflib  # only a misspelt name needs it

    close = difflib.get_close_matches(key, choices, n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


#: A list of choices a one-line message shows whole; a longer one is cut to its first
#: :data:`SHOWN_CHOICES`, with where the whole list is.
MAX_CHOICES = 12
SHOWN_CHOICES = 10


def choices(names: Sequence[str], see: str) -> str:
    """``a, b, c`` for a short list of valid choices; for a long one (more than
    :data:`MAX_CHOICES`), its first :data:`SHOWN_CHOICES` and ``…; see `kartcli figures```,
    ``see`` saying where the whole list is, so that a one-line error stays readable."""
    if len(names) <= MAX_CHOICES:
        return ", ".join(names)
    return f"{', '.join(names[:SHOWN_CHOICES])}, … ({len(names)} in all); see {see}"


class Spelling:
    """How a message names an argument, one of its entries or its value.

    The library spells them as Python does (``vary['speed']``, ``max_points=0``); the
    command line passes its option names (``--vary speed``, ``--max-points 0``), so that
    one analysis serves both and each caller reads its own words.

    Attributes
    ----------
    options : mapping of str to str
        Each argument's option on the command line; empty for the Python spelling.
    """

    # A plain class, not a dataclass: this module is on every start-up's path
    # (kartcli --version), and dataclasses is not otherwise imported there.
    __slots__ = ("options",)

    def __init__(self, options: Mapping[str, str] | None = None) -> None:
        self.options: Mapping[str, str] = dict(options or {})

    def __call__(self, argument: str, *, key: str | None = None, value: object = None) -> str:
        """``vary``, ``vary['speed']``, ``max_points=0``; ``--vary``, ``--vary speed``, …"""
        option = self.options.get(argument)
        if option is None:
            if key is not None:
                return f"{argument}[{printable(key)!r}]"
            return argument if value is None else f"{argument}={value!r}"
        said = key if key is not None else value
        return option if said is None else f"{option} {printable(said)}"

    def entry(self, argument: str, key: str, example: str) -> str:
        """How to give ``key`` an entry: ``--vary speed=5:40:5``, ``vary={'speed': …}``."""
        option = self.options.get(argument)
        if option is None:
            return f"{argument}={{{key!r}: {example!r}}}"
        return f"{option} {key}={example}"


#: The Python library's spelling of arguments (:class:`Spelling`).
PYTHON = Spelling()
