"""Streams and signals, with kartcli as a real process: closed pipes, Ctrl-C, full disks."""

from __future__ import annotations

import errno
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from kartcli import sweep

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


def test_shell_pipe_into_head() -> None:
    script = f"{' '.join(KARTCLI)} {' '.join(LONG_SWEEP)} -f csv | head -3"
    result = subprocess.run(["bash", "-c", script], capture_output=True, timeout=60)
    assert result.returncode == 0 and result.stderr == b""
    assert len(result.stdout.splitlines()) == 3


def test_ctrl_c_exits_130_and_leaves_no_file(tmp_path: Path) -> None:
    target = tmp_path / "sweep.csv"
    with subprocess.Popen(
        [*KARTCLI, *LONG_SWEEP, "-f", "csv", "-o", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    ) as process:
        deadline = time.monotonic() + 30
        while not any(n.endswith(".part") for n in _files(tmp_path)):  # writing has started
            assert time.monotonic() < deadline and process.poll() is None
            time.sleep(0.02)
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=30)
    assert process.returncode == 130
    assert stdout == b""
    assert b"Traceback" not in stderr
    assert _files(tmp_path) == []


def _limit_file_size() -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))


def test_full_disk_leaves_no_file(tmp_path: Path) -> None:
    """A file-size limit makes writes fail with EFBIG, as a full disk fails with ENOSPC."""
    target = tmp_path / "sweep.csv"
    result = subprocess.run(
        [*KARTCLI, *LONG_SWEEP, "-f", "csv", "-o", str(target)],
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

    monkeypatch.setattr(sweep, "_write_csv", failing)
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

    monkeypatch.setattr(sweep, "_write_csv", failing)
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
