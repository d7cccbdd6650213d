"""Where output goes: stdout, or a file that is either complete or absent.

A regular file is written to a temporary sibling and renamed over the target
only once everything is written and on the disk (fsync), so an error, a full
disk, Ctrl-C or a power cut never leaves a partial file behind. The
directory must already exist: kartcli creates nothing but the named file.

What ``-o PATH`` names decides how it is written:

- ``-`` is stdout;
- a symlink is followed, and its target (the last link's, which need not
  exist yet) is written as a regular file, beside the target, so the link stays;
- a file descriptor by name (``/dev/stdout``, ``/dev/fd/3``, ``/proc/self/fd/N``)
  is written through that descriptor, as stdout is;
- a FIFO, a character device (``/dev/null``) or another file that is not
  regular is opened and written through directly: no temporary file, no rename;
- a directory or a socket is a usage error, before any work.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import os
import re
import stat
import sys
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

from kartcli.errors import ExitStatus, InputError, KartcliError, OutputError
from kartcli.interrupts import raise_if_stopped

#: What ``-o`` takes for stdout.
STDOUT = "-"


class BrokenPipe(KartcliError):
    """The reader of stdout went away; end quietly."""

    status = ExitStatus.BROKEN_PIPE


def is_stdout(path: Path | str | None) -> bool:
    """Whether ``-o`` names stdout: not given, or ``-``."""
    return path is None or str(path) == STDOUT


#: A descriptor by name; compiled on first use (not by --version, which never needs it).
_DESCRIPTOR = r"/(?:proc/(?:self|thread-self|\d+)/fd|dev/fd)/(\d+)"


def descriptor(path: Path) -> int | None:
    """The file descriptor ``path`` names through its links (``/dev/stdout`` is 1), if any."""
    name = os.path.abspath(path)
    for _ in range(40):  # the system's own limit on links followed
        match = re.fullmatch(_DESCRIPTOR, name)
        if match is not None:
            owner = name.split("/")[2]
            if name.startswith("/proc/") and owner.isdigit() and int(owner) != os.getpid():
                return None  # another process's descriptor: a path like any other
            return int(match[1])
        if not os.path.islink(name):
            return None
        name = os.path.abspath(os.path.join(os.path.dirname(name), os.readlink(name)))
    return None


def _target(path: Path) -> Path:
    """The file a regular write replaces: ``path`` with every symlink followed."""
    return Path(os.path.realpath(path))


def check_output_path(path: Path, option: str = "-o") -> None:
    """Refuse, before any work is done, an output path that cannot be written.

    ``option`` names the path in messages (``-o``, or ``--junit`` for a second output).
    """
    if is_stdout(path) or descriptor(path) is not None:
        return
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        mode = None
    except OSError as error:
        raise InputError(f"{option} {path}: cannot use it: {error.strerror}") from None
    if mode is not None and stat.S_ISDIR(mode):
        raise InputError(f"{option} {path}: is a directory; expected a file name")
    if mode is not None and stat.S_ISSOCK(mode):
        raise InputError(f"{option} {path}: is a socket; expected a file name")
    if mode is not None and not stat.S_ISREG(mode):
        if not os.access(path, os.W_OK):
            raise InputError(f"{option} {path}: is not writable")
        return
    target = _target(path)
    directory = target.parent
    shown = f"{option} {path}"
    if target != path.absolute():
        shown += f" (a link to {target})"
    if not directory.is_dir():
        raise InputError(f"{shown}: directory '{directory}' does not exist")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise InputError(f"{shown}: directory '{directory}' is not writable")


@contextlib.contextmanager
def open_output(path: Path | None, option: str = "-o") -> Iterator[Stream]:
    """A binary stream to ``path`` (see the module's rules) or to stdout for None or ``-``.

    ``option`` names the path in messages.
    """
    number = None if path is None or is_stdout(path) else descriptor(path)
    if path is None or is_stdout(path) or number == 1:
        with _stdout() as stream:
            yield stream
        return
    check_output_path(path, option)
    if number is not None:
        opener: Callable[[], BinaryIO] = functools.partial(_duplicate, number)
    elif _special(path):
        opener = functools.partial(_open, path)
    else:
        with _atomic(path, _target(path), option) as stream:
            yield stream
        return
    with _through(path, opener, option) as stream:
        yield stream


def _open(path: Path) -> BinaryIO:
    return open(path, "wb")  # closed by _through


def _duplicate(number: int) -> BinaryIO:
    return os.fdopen(os.dup(number), "wb")


def _special(path: Path) -> bool:
    """Whether ``path`` is an existing file that is not regular (a FIFO, a device)."""
    try:
        return not stat.S_ISREG(path.stat().st_mode)
    except FileNotFoundError:
        return False


@contextlib.contextmanager
def _atomic(path: Path, target: Path, option: str) -> Iterator[Stream]:
    """Written to a temporary file beside ``target``, renamed over it when complete."""
    # The name is chosen before the file is made, so that an interrupt at any
    # moment after the file exists finds the name to remove in the handlers below.
    temporary = target.parent / f".{target.name}.{os.urandom(6).hex()}.part"
    try:
        try:
            fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
        except OSError as error:
            raise InputError(
                f"{option} {path}: cannot create a file there: {error.strerror}"
            ) from None
        os.fchmod(fd, _mode(target))
        with os.fdopen(fd, "wb") as file:
            with _Writeback(fd):
                yield Stream(file, regular=True)
            file.flush()
            os.fsync(fd)
        raise_if_stopped()  # a stop that was swallowed on the way must not complete the file
        os.replace(temporary, target)
    except OSError as error:
        _unlink(temporary)
        raise OutputError(f"{option} {path}: writing failed: {_reason(error)}") from None
    except BaseException:
        _unlink(temporary)
        raise


@contextlib.contextmanager
def _through(path: Path, opener: Callable[[], BinaryIO], option: str) -> Iterator[Stream]:
    """Written straight into a FIFO, a device or a descriptor: there is nothing to rename.

    A FIFO's reader that goes away is a closed pipe, as for stdout.
    """
    try:
        file = opener()
    except OSError as error:
        raise OutputError(f"{option} {path}: cannot open it: {_reason(error)}") from None
    try:
        with file:
            yield Stream(file)
            file.flush()
    except BrokenPipeError:
        raise BrokenPipe("") from None
    except OSError as error:
        raise OutputError(f"{option} {path}: writing failed: {_reason(error)}") from None


class _Writeback:
    """Sends what is already written to the disk while more is being written.

    The fsync before the rename then waits only for the last moments of
    output: for a 120 MB sweep it drops from about 60 ms to 10 ms. A failed
    write-back is raised when the block ends, as the fsync would raise it.
    """

    INTERVAL = 0.05  #: s between write-backs

    def __init__(self, fd: int) -> None:
        self._fd = fd
        self._stop = threading.Event()
        self._error: OSError | None = None
        self._thread = threading.Thread(target=self._run, name="kartcli-writeback", daemon=True)

    def _run(self) -> None:
        sync = getattr(os, "fdatasync", os.fsync)  # macOS has no fdatasync
        while not self._stop.wait(self.INTERVAL):
            try:
                sync(self._fd)
            except OSError as error:
                self._error = error
                return

    def __enter__(self) -> None:
        self._thread.start()

    def __exit__(self, exc_type: type[BaseException] | None, *_exc: object) -> None:
        self._stop.set()
        self._thread.join()
        if exc_type is None and self._error is not None:
            raise self._error


def _write_whole(write: Callable[[memoryview], int | None], data: bytes | memoryview) -> int:
    """Write every byte of ``data`` with ``write``, or raise.

    ``io.BufferedWriter.write`` returns a short count, and no error, when
    the system takes only part of a large write (a full disk, a file-size
    limit); the error comes with the next write, and there may be none.
    """
    view = memoryview(data).cast("B")
    total = len(view)
    while view:
        written = write(view)
        if not written:
            raise OSError(errno.EIO, "the system accepted no more bytes")
        view = view[written:]
    return total


class Stream:
    """An output stream whose ``write`` writes every byte or raises.

    ``file`` is the binary file underneath, for a writer that writes to it
    itself: polars writes to a real file's descriptor directly (only when
    given the file object of the ``io`` module) and checks every write. ``regular``
    says that it is a regular file, which such a writer may write itself; into
    stdout, a FIFO or a device it writes through Python, which sees a closed pipe.
    """

    def __init__(self, file: BinaryIO, *, regular: bool = False) -> None:
        self.file = file
        self.regular = regular

    def write(self, data: bytes | memoryview, /) -> int:
        """Write every byte of ``data`` (or raise OSError); returns the number written."""
        return _write_whole(self.file.write, data)

    def flush(self) -> None:
        """Flush the file's buffer to the system."""
        self.file.flush()

    def tell(self) -> int:
        """The position in the file, bytes (for writers that seek, such as a PNG encoder)."""
        return self.file.tell()

    def seek(self, offset: int, whence: int = os.SEEK_SET, /) -> int:
        """Move to ``offset`` bytes from ``whence``, as :meth:`io.IOBase.seek`."""
        return self.file.seek(offset, whence)


@contextlib.contextmanager
def _stdout() -> Iterator[Stream]:
    if sys.stdout is None:  # started with stdout closed (`>&-`)
        raise OutputError("stdout: is closed; nothing can be written there (use -o FILE)")
    sys.stdout.flush()
    stream = Stream(sys.stdout.buffer)
    try:
        yield stream
        stream.flush()
    except BrokenPipeError:
        _silence_stdout()
        raise BrokenPipe("") from None
    except OSError as error:
        _silence_stdout()
        raise stdout_failed(error) from None


def stdout_failed(error: OSError) -> OutputError:
    """The error for a write to stdout that the system refused (a full disk)."""
    return OutputError(f"stdout: writing failed: {_reason(error)}")


def _silence_stdout() -> None:
    # stdout is flushed again at exit; point it at /dev/null so that a
    # closed pipe or a full disk does not produce a second error there.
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
    """The system's words for a failed write, also when polars raised it."""
    if error.strerror:
        return error.strerror
    found = system_error(str(error))
    return found.strerror if found is not None and found.strerror else str(error)


def system_error(message: str) -> OSError | None:
    """The system error a library names in its message, if it names one.

    Polars raises OSError("File too large (os error 27)") without an errno,
    or a ComputeError ending in the same words; the number is read back so
    that every writer reports a full disk alike.
    """
    match = re.search(r"\(os error (\d+)\)$", message)
    if match is None:
        return None
    code = int(match[1])
    return OSError(code, os.strerror(code))


def _unlink(name: str | Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(name)


def write_text(text: str, path: Path | None, option: str = "-o") -> None:
    """Write a whole rendered result; ``option`` names ``path`` in messages."""
    with open_output(path, option) as stream:
        stream.write(text.encode())


def check_distinct(*outputs: tuple[str, Path | None]) -> None:
    """Refuse two output options naming one file, where one would replace the other.

    ``outputs`` are (option, path) pairs, e.g. ``("-o", output), ("--junit", junit)``;
    a path of None is an option not given.
    """
    named = [(option, path) for option, path in outputs if path is not None]
    for i, (option, path) in enumerate(named):
        for other, earlier in named[:i]:
            same = (
                path.samefile(earlier)
                if path.exists() and earlier.exists()
                else os.path.abspath(path) == os.path.abspath(earlier)
            )
            if same:
                raise InputError(f"{option} {path}: is also the {other} file; give two files")
