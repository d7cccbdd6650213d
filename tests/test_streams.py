"""Streams and signals, with kartcli as a real process: closed pipes, Ctrl-C, full disks."""

from __future__ import annotations

import errno
import os
import resource
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import kartcli
from kartcli import interrupts
from kartcli.analysis import sweep
from kartcli.cli import destination, writers
from kartcli.errors import OutputError

KARTCLI = [sys.executable, "-m", "kartcli"]
LONG_SWEEP = [
    "sweep",
    "reference",
    "--vary",
    "speed=0.001:10000:0.001",
    "--figures",
    "understeer_gradient,determinant,stable,damping_ratio,natural_frequency",
]


def _files(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


@pytest.mark.slow  # a sweep of 10^7 points in a real process
def test_output_closed_early_ends_quietly() -> None:
    with subprocess.Popen(
        [*KARTCLI, *LONG_SWEEP, "-f", "csv"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    ) as process:
        assert process.stdout is not None and process.stderr is not None
        header = process.stdout.readline()
        process.stdout.close()  # as `| head -1` does
        stderr = process.stderr.read()
        assert process.wait(timeout=60) == 141
    assert header.startswith(b"config,speed,model,understeer_gradient")
    assert stderr == b""


@pytest.mark.parametrize(
    "args",
    [["--help"], ["sweep", "--help"], ["--version"], ["critical-speed", "reference", "-f", "csv"]],
)
def test_a_pipe_closed_before_output_exits_141(args: list[str]) -> None:
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before kartcli writes anything
    try:
        result = subprocess.run(
            [*KARTCLI, *args], stdout=write_end, stderr=subprocess.PIPE, timeout=60
        )
    finally:
        os.close(write_end)
    assert (result.returncode, result.stderr) == (141, b"")


@pytest.mark.slow  # a sweep of 10^7 points in a real process
def test_shell_pipe_into_head() -> None:
    script = f"{' '.join(KARTCLI)} {' '.join(LONG_SWEEP)} -f csv | head -3"
    result = subprocess.run(["bash", "-c", script], capture_output=True, timeout=60)
    assert result.returncode == 0 and result.stderr == b""
    assert len(result.stdout.splitlines()) == 3


@pytest.mark.slow  # a sweep of 10^7 points in a real process
@pytest.mark.parametrize("fmt", ["csv", "json", "parquet"])
@pytest.mark.parametrize(
    ("sent", "status"),
    [(signal.SIGINT, 130), (signal.SIGTERM, 143)],  # SIGTERM: as `timeout` and a cancelled CI job
    ids=["ctrl-c", "sigterm"],
)
def test_a_signal_exits_with_its_status_and_leaves_no_file(
    tmp_path: Path, fmt: str, sent: signal.Signals, status: int
) -> None:
    target = tmp_path / f"sweep.{fmt}"
    with subprocess.Popen(
        [*KARTCLI, *LONG_SWEEP, "-f", fmt, "-o", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    ) as process:
        deadline = time.monotonic() + 60
        while not any(n.endswith(".part") for n in _files(tmp_path)):  # writing has started
            assert time.monotonic() < deadline and process.poll() is None
            time.sleep(0.02)  # polls the state; the sweep takes seconds to write
        process.send_signal(sent)
        stdout, stderr = process.communicate(timeout=30)
    assert process.returncode == status, stderr.decode()
    assert stdout == b""
    assert b"Traceback" not in stderr
    if sent is signal.SIGTERM:
        assert stderr == b"kartcli: error: terminated\n"
    assert _files(tmp_path) == []


def _limit_file_size() -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))


@pytest.mark.slow  # a sweep of 10^7 points in a real process
@pytest.mark.parametrize("fmt", ["csv", "json", "parquet"])
def test_full_disk_leaves_no_file(tmp_path: Path, fmt: str) -> None:
    """A file-size limit makes writes fail with EFBIG, as a full disk fails with ENOSPC.

    Parquet is written by polars' streaming engine, whose threads call back
    into Python; the process must still end with one line and status 3, not
    a traceback or an abort.
    """
    target = tmp_path / f"sweep.{fmt}"
    result = subprocess.run(
        [*KARTCLI, *LONG_SWEEP, "-f", fmt, "-o", str(target)],
        capture_output=True,
        preexec_fn=_limit_file_size,
        timeout=60,
    )
    assert result.returncode == 3
    assert result.stdout == b""
    assert result.stderr.decode() == (
        f"kartcli: error: -o {target}: writing failed: File too large\n"
    )
    assert _files(tmp_path) == []


def test_writer_raising_no_space_leaves_no_file(cli, tmp_path: Path, monkeypatch) -> None:
    def failing(frames, stream, _to_file) -> None:
        stream.write(b"config,speed\n")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(writers, "write_csv", failing)
    target = tmp_path / "out.csv"
    run = cli("sweep", "reference", "--vary", "speed=1:10:1", "-f", "csv", "-o", str(target))
    assert run.exit_code == 3 and run.stdout == ""
    assert run.stderr == f"kartcli: error: -o {target}: writing failed: No space left on device\n"
    assert _files(tmp_path) == []


def test_existing_file_survives_a_failed_write(cli, tmp_path: Path, monkeypatch) -> None:
    target = tmp_path / "out.csv"
    target.write_text("previous results\n")

    def failing(*_args) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(writers, "write_csv", failing)
    run = cli("sweep", "reference", "--vary", "speed=1:10:1", "-f", "csv", "-o", str(target))
    assert run.exit_code == 130
    assert target.read_text() == "previous results\n"
    assert _files(tmp_path) == ["out.csv"]


@pytest.mark.parametrize("fmt", ["csv", "json", "parquet", "table"])
def test_output_file_is_replaced_whole(cli, tmp_path: Path, fmt: str) -> None:
    target = tmp_path / f"out.{fmt}"
    target.write_text("old")
    run = cli("sweep", "reference", "--vary", "speed=1:3:1", "-f", fmt, "-o", str(target))
    assert run.exit_code == 0 and run.stdout == ""
    assert target.read_bytes() != b"old" and target.stat().st_size > 100
    assert _files(tmp_path) == [target.name]


def test_a_new_output_file_gets_the_usual_permissions(cli, tmp_path: Path) -> None:
    umask = os.umask(0o022)
    try:
        target = tmp_path / "new.csv"
        assert cli("critical-speed", "reference", "-f", "csv", "-o", str(target)).exit_code == 0
        assert target.stat().st_mode & 0o777 == 0o644
        target.chmod(0o600)
        assert cli("critical-speed", "reference", "-f", "csv", "-o", str(target)).exit_code == 0
        assert target.stat().st_mode & 0o777 == 0o600  # a replaced file keeps its mode
    finally:
        os.umask(umask)


def test_a_failed_write_back_fails_the_output(tmp_path: Path, monkeypatch) -> None:
    """An error that the background write-back meets (EIO) is not lost: the
    kernel reports it once, so the final fsync alone could miss it."""
    failed = threading.Event()

    def failing_sync(fd: int) -> None:
        failed.set()
        raise OSError(errno.EIO, os.strerror(errno.EIO))

    monkeypatch.setattr(destination._Writeback, "INTERVAL", 0.001)
    monkeypatch.setattr(os, "fdatasync", failing_sync)
    target = tmp_path / "out.csv"
    failure = pytest.raises(OutputError, match=r"writing failed: Input/output error$")
    with failure, destination.open_output(target) as stream:
        stream.write(b"rows\n")
        assert failed.wait(timeout=60)  # the write-back has met the error
    assert _files(tmp_path) == []


def test_write_back_while_writing_keeps_every_byte(tmp_path: Path, monkeypatch) -> None:
    """Every other block is written only after a write-back of what came before,
    so writes and write-backs interleave however busy the machine is."""
    synced = threading.Semaphore(0)
    real_sync = os.fdatasync

    def sync(fd: int) -> None:
        real_sync(fd)
        synced.release()

    monkeypatch.setattr(destination._Writeback, "INTERVAL", 0.001)
    monkeypatch.setattr(os, "fdatasync", sync)
    target = tmp_path / "out.bin"
    blocks = [bytes([i]) * 65536 for i in range(64)]
    with destination.open_output(target) as stream:
        for i, block in enumerate(blocks):
            stream.write(block)
            stream.flush()
            if i % 2:
                assert synced.acquire(timeout=60)
    assert target.read_bytes() == b"".join(blocks)


def test_read_ahead_passes_on_the_producers_error() -> None:
    def items():
        yield 1
        yield 2
        raise ValueError("chunk 3")

    seen = []
    with pytest.raises(ValueError, match="chunk 3"):
        for item in writers._ahead(items()):
            seen.append(item)
    assert seen == [1, 2]


def test_read_ahead_stops_when_the_consumer_does() -> None:
    produced = []

    def items():
        for i in range(100):
            produced.append(i)
            yield i

    before = threading.active_count()
    ahead = writers._ahead(items())
    assert next(ahead) == 0
    ahead.close()
    assert produced == [0, 1]  # one item in hand, one read ahead, no more
    assert threading.active_count() == before


def _limit_file_size_to_1k() -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (1024, 1024))


@pytest.mark.parametrize(
    "args",
    [
        ["show", "reference"],
        ["show", "reference", "-f", "json"],
        ["sweep", "reference", "--vary", "speed=0.01:100:0.01", "-f", "csv"],
        ["sweep", "reference", "--vary", "speed=0.01:100:0.01", "-f", "json"],
        ["--help"],  # printed by typer, not by kartcli's writers
        ["sweep", "--help"],
    ],
)
def test_stdout_on_a_full_disk_fails_clearly(tmp_path: Path, args: list[str]) -> None:
    """One large write that the system takes only in part is an error, not a
    silently shortened output with status 0."""
    with (tmp_path / "out").open("wb") as stdout:
        result = subprocess.run(
            [*KARTCLI, *args],
            stdout=stdout,
            stderr=subprocess.PIPE,
            preexec_fn=_limit_file_size_to_1k,
            timeout=60,
        )
    assert result.returncode == 3
    assert result.stderr.decode() == "kartcli: error: stdout: writing failed: File too large\n"


def test_a_single_write_cut_short_leaves_no_file(tmp_path: Path) -> None:
    """A table is one write, larger than the file's buffer."""
    target = tmp_path / "out.txt"
    result = subprocess.run(
        [*KARTCLI, "sweep", "reference", "--vary", "speed=1:100:1", "-o", str(target)],
        capture_output=True,
        preexec_fn=_limit_file_size_to_1k,
        timeout=60,
    )
    assert result.returncode == 3
    assert (
        result.stderr.decode() == f"kartcli: error: -o {target}: writing failed: File too large\n"
    )
    assert _files(tmp_path) == []


def test_short_writes_are_continued_and_no_progress_is_an_error() -> None:
    written = bytearray()

    def grudging(view: memoryview) -> int:
        written.extend(view[:3])
        return min(3, len(view))

    assert destination._write_whole(grudging, b"0123456789") == 10
    assert bytes(written) == b"0123456789"
    with pytest.raises(OSError, match="accepted no more bytes"):
        destination._write_whole(lambda _view: 0, b"x")


def _close_stdout() -> None:
    os.close(1)


@pytest.mark.parametrize("args", [["--version"], ["critical-speed", "reference", "-f", "csv"]])
def test_output_to_a_closed_stdout_fails_clearly(args: list[str]) -> None:
    result = subprocess.run(
        [*KARTCLI, *args], stderr=subprocess.PIPE, preexec_fn=_close_stdout, timeout=60
    )
    assert result.returncode == 3
    assert result.stderr.decode() == (
        "kartcli: error: stdout: is closed; nothing can be written there (use -o FILE)\n"
    )


def test_a_closed_stdout_does_not_matter_with_o(tmp_path: Path) -> None:
    target = tmp_path / "cs.csv"
    result = subprocess.run(
        [*KARTCLI, "critical-speed", "reference", "-f", "csv", "-o", str(target)],
        stderr=subprocess.PIPE,
        preexec_fn=_close_stdout,
        timeout=60,
    )
    assert result.returncode == 0 and result.stderr == b""
    assert target.read_text().startswith("config,model,critical_speed,")


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_a_stop_swallowed_by_a_callback_still_leaves_no_file(tmp_path: Path, monkeypatch) -> None:
    """A signal that lands in a weakref callback (as during an import) raises there, and
    Python ignores the exception ("Exception ignored in: ..."); the output must still not
    be completed. Run-to-run, one Ctrl-C in ten suites arrived that way."""
    import weakref

    monkeypatch.setattr(interrupts, "_stop", [])

    class Thing:
        pass

    target = tmp_path / "out.csv"
    with pytest.raises(KeyboardInterrupt), destination.open_output(target) as stream:
        stream.write(b"rows\n")
        thing = Thing()
        reference = weakref.ref(thing, lambda _ref: interrupts.request_stop(KeyboardInterrupt))
        del thing  # the callback raises KeyboardInterrupt, which Python swallows
        assert reference() is None
        stream.write(b"more rows\n")  # the program carries on, unaware
    assert _files(tmp_path) == []


def test_a_stop_that_comes_back_as_another_exception_exits_as_the_signal(
    cli, tmp_path: Path, monkeypatch
) -> None:
    """polars, imported while a Ctrl-C lands, panics on the KeyboardInterrupt raised in its
    startup hook: a PanicException (a BaseException) comes out instead. Seen once in ten
    suites run with both cores busy."""

    class PanicException(BaseException):  # as pyo3 defines it
        pass

    def interrupted_import(*_args: object, **_kwargs: object) -> None:
        try:
            interrupts.request_stop(KeyboardInterrupt)
        except KeyboardInterrupt as error:
            raise PanicException("called `Result::unwrap()` on an `Err` value") from error

    monkeypatch.setattr(interrupts, "_stop", [])
    monkeypatch.setattr(sweep, "finishing", interrupted_import)
    target = tmp_path / "sweep.parquet"
    run = cli("sweep", "reference", "--vary", "speed=5:40:1", "-o", str(target))
    assert (run.exit_code, run.stderr) == (130, "kartcli: error: aborted\n")
    assert _files(tmp_path) == []


def test_a_run_whose_stop_was_swallowed_is_not_a_success(monkeypatch) -> None:
    from kartcli.cli import process

    monkeypatch.setattr(interrupts, "_stop", [KeyboardInterrupt])
    assert process.stopped_status() == 130
    monkeypatch.setattr(interrupts, "_stop", [])
    assert process.stopped_status() == 0


def test_a_stop_in_a_deferred_region_is_raised_at_its_end(monkeypatch) -> None:
    monkeypatch.setattr(interrupts, "_stop", [])
    reached = []
    with pytest.raises(KeyboardInterrupt), interrupts.stops_deferred():
        interrupts.request_stop(KeyboardInterrupt)  # as the signal handler does
        reached.append("the rest of the region")
    assert reached == ["the rest of the region"]
    monkeypatch.setattr(interrupts, "_stop", [])
    with interrupts.stops_deferred():  # nothing asked to stop: nothing raised
        pass
    with pytest.raises(KeyboardInterrupt):
        interrupts.request_stop(KeyboardInterrupt)  # outside a region: raised at once


def test_every_import_of_polars_defers_stops() -> None:
    """polars panics, with a Rust backtrace on stderr, on an exception raised in the
    Python code its start-up calls: seen with a SIGTERM once in ten suites."""
    import ast

    unguarded = []
    for path in sorted(Path(kartcli.__file__).parent.rglob("*.py")):
        tree = ast.parse(path.read_text())
        guarded = {
            id(node)
            for block in ast.walk(tree)
            if isinstance(block, ast.With)
            and any("stops_deferred" in ast.unparse(item.context_expr) for item in block.items)
            for node in ast.walk(block)
        }
        typing_only = {
            id(node)
            for block in ast.walk(tree)
            if isinstance(block, ast.If) and ast.unparse(block.test) == "TYPE_CHECKING"
            for node in ast.walk(block)
        }
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            else:
                continue
            polars = any(n == "polars" or n.startswith("polars.") for n in names)
            if polars and id(node) not in guarded | typing_only:
                unguarded.append(f"{path.name}:{node.lineno}")
    assert unguarded == []
