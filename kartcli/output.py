"""Where output goes: stdout, or a file that is either complete or absent.

A file is written to a temporary sibling and renamed over the target only
once everything is written and flushed, so an error, a full disk or Ctrl-C
never leaves a partial file behind. The directory must already exist: kartcli
creates nothing but the named file.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from kartcli.errors import ExitStatus, InputError, KartcliError, OutputError


class BrokenPipe(KartcliError):
    """The reader of stdout went away; end quietly."""

    status = ExitStatus.BROKEN_PIPE


def check_output_path(path: Path) -> None:
    """Refuse, before any work is done, an output path that cannot be written."""
    directory = path.parent
    if path.is_dir():
        raise InputError(f"-o {path}: is a directory; expected a file name")
    if not directory.is_dir():
        raise InputError(f"-o {path}: directory '{directory}' does not exist")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise InputError(f"-o {path}: directory '{directory}' is not writable")


@contextlib.contextmanager
def open_output(path: Path | None) -> Iterator[BinaryIO]:
    """A binary stream to ``path`` (atomically) or to stdout when ``path`` is None."""
    if path is None:
        with _stdout() as stream:
            yield stream
        return
    import tempfile  # 10 ms to import: only when writing a file

    check_output_path(path)
    try:
        fd, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    except OSError as error:
        raise InputError(f"-o {path}: cannot create a file there: {error.strerror}") from None
    try:
        os.fchmod(fd, _mode(path))
        with os.fdopen(fd, "wb") as stream:
            yield stream
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except OSError as error:
        _unlink(temporary)
        raise OutputError(f"-o {path}: writing failed: {_reason(error)}") from None
    except BaseException:
        _unlink(temporary)
        raise


@contextlib.contextmanager
def _stdout() -> Iterator[BinaryIO]:
    stream = sys.stdout.buffer
    try:
        yield stream
        stream.flush()
    except BrokenPipeError:
        _silence_stdout()
        raise BrokenPipe("") from None


def _silence_stdout() -> None:
    # Python flushes stdout again at exit; point it at /dev/null so that
    # the closed pipe does not produce a second error there.
    devnull = os.open(os.devnull, os.O_WRONLY)
    with contextlib.suppress(OSError, ValueError):
        os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)


def _mode(path: Path) -> int:
    """The permissions the file would get from a plain open(): mkstemp's are 0600.

    A file being replaced keeps its own mode.
    """
    try:
        return path.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _reason(error: OSError) -> str:
    """The system's words for a failed write, also when polars raised it.

    Polars' own writer raises OSError("File too large (os error 27)") without
    an errno; the number is read back so both writers report alike.
    """
    if error.strerror:
        return error.strerror
    match = re.search(r"\(os error (\d+)\)$", str(error))
    return os.strerror(int(match[1])) if match else str(error)


def _unlink(name: str) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(name)


def write_text(text: str, path: Path | None) -> None:
    """Write a whole rendered result."""
    with open_output(path) as stream:
        stream.write(text.encode())
