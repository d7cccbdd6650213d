"""Stops that signals ask for, and the regions in which they wait.

kartcli's SIGINT and SIGTERM handlers (:func:`kartcli.cli.process.stop_on_signals`)
call :func:`request_stop`; the analyses, which stream long results, check
:func:`raise_if_stopped` between chunks and import polars inside
:func:`stops_deferred`. Standard library only, so that every layer may use it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

#: The exception a signal asked kartcli to stop with (KeyboardInterrupt for SIGINT,
#: Terminated for SIGTERM), once one has arrived; see :func:`request_stop`.
_stop: list[type[BaseException]] = []
#: How many :func:`stops_deferred` regions are open: within one, a stop is only recorded.
_deferring = [0]


def request_stop(exception: type[BaseException]) -> None:
    """Record that a signal asked to stop, then raise ``exception``.

    The raise can be lost: Python ignores an exception raised in a weakref
    callback or a finaliser (``Exception ignored in: …``), which is where a
    signal arriving during an import or garbage collection lands. The record
    is not lost, and :func:`raise_if_stopped` raises it again before a file
    is completed, so an interrupted output is never left whole.
    """
    _stop.append(exception)
    if not _deferring[0]:
        raise exception


@contextlib.contextmanager
def stops_deferred() -> Iterator[None]:
    """A region in which a signal's stop is recorded but raised only at its end.

    For importing polars: an exception raised in the Python code its start-up
    calls makes it panic, which prints a Rust backtrace on stderr (a Ctrl-C or
    SIGTERM in the first fraction of a second of a sweep's output).
    """
    _deferring[0] += 1
    try:
        yield
    finally:
        _deferring[0] -= 1
    raise_if_stopped()


def stop_requested() -> bool:
    """Whether a signal has asked to stop (see :func:`request_stop`)."""
    return bool(_stop)


def raise_if_stopped() -> None:
    """Raise the stop a signal asked for, if one has (see :func:`request_stop`)."""
    if _stop:
        raise _stop[0]
