"""What ``-o`` names decides how it is written (issue 12): a symlink's target, straight
into a FIFO or a device, a descriptor by name, stdout for ``-``; and the format follows
the suffix unless ``--format`` says otherwise."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from kartcli.inputs.karts import SHIPPED_DIR
from tests.conftest import read_csv

KARTCLI = [sys.executable, "-m", "kartcli"]
CSV_HEADER = "config,model,critical_speed,neutral_steer_speed,characteristic_speed"


def _files(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


def test_a_symlink_is_followed_and_its_target_written(cli, tmp_path: Path) -> None:
    elsewhere = tmp_path / "results"
    elsewhere.mkdir()
    target = elsewhere / "speeds.csv"
    target.write_text("old\n")
    target.chmod(0o640)
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    run = cli("critical-speed", "reference", "-o", str(link))
    assert run.exit_code == 0, run.stderr
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text().splitlines()[0] == CSV_HEADER
    assert target.stat().st_mode & 0o777 == 0o640  # the target keeps its mode
    # written beside the target and renamed over it: nothing else left anywhere
    assert _files(elsewhere) == ["speeds.csv"] and _files(tmp_path) == ["link.csv", "results"]


def test_a_dangling_symlink_gets_its_target_created(cli, tmp_path: Path) -> None:
    (tmp_path / "out").mkdir()
    link = tmp_path / "latest.json"
    link.symlink_to("out/today.json")
    run = cli("critical-speed", "reference", "-o", str(link))
    assert run.exit_code == 0, run.stderr
    assert link.is_symlink()
    assert json.loads((tmp_path / "out" / "today.json").read_text())[0]["config"] == "reference"


def test_a_symlink_into_a_missing_directory_is_refused_before_work(cli, tmp_path) -> None:
    link = tmp_path / "x.csv"
    link.symlink_to(tmp_path / "nowhere" / "x.csv")
    run = cli("critical-speed", "reference", "-o", str(link))
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        f"kartcli: error: -o {link} (a link to {tmp_path / 'nowhere' / 'x.csv'}): directory "
        f"'{tmp_path / 'nowhere'}' does not exist\n"
    )


def test_a_fifo_is_written_through_and_stays_a_fifo(cli, tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received: list[bytes] = []

    def reader() -> None:
        with open(fifo, "rb") as pipe:  # blocks until kartcli opens the FIFO
            received.append(pipe.read())

    thread = threading.Thread(target=reader, daemon=True)
    thread.start()
    run = cli("critical-speed", "reference", "-f", "csv", "-o", str(fifo))
    thread.join(timeout=30)
    assert run.exit_code == 0, run.stderr
    assert not thread.is_alive() and received
    assert received[0].decode().splitlines()[0] == CSV_HEADER
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    assert _files(tmp_path) == ["pipe"]


def _device(tmp_path: Path, name: str, minor: int) -> Path:
    """A character device like /dev/null (minor 3) or /dev/full (7): made in ``tmp_path``
    when the tests run as root (who could replace the real one), else the real one."""
    if os.geteuid() != 0:
        return Path(f"/dev/{name}")
    device = tmp_path / name
    os.mknod(device, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    return device


def test_a_full_device_is_a_failed_write_and_stays_a_device(cli, tmp_path: Path) -> None:
    full = _device(tmp_path, "full", 7)
    run = cli("critical-speed", "reference", "-f", "csv", "-o", str(full))
    assert run.exit_code == 3 and run.stdout == ""
    assert run.stderr == f"kartcli: error: -o {full}: writing failed: No space left on device\n"
    assert stat.S_ISCHR(full.lstat().st_mode)


def test_the_null_device_takes_the_output_and_stays_a_device(cli, tmp_path: Path) -> None:
    null = _device(tmp_path, "null", 3)
    run = cli("sweep", "reference", "--vary", "speed=1:100:1", "-o", str(null), "-f", "csv")
    assert run.exit_code == 0 and run.stdout == "" and run.stderr == ""
    assert stat.S_ISCHR(null.lstat().st_mode)
    assert [p.name for p in null.parent.iterdir() if p.name.endswith(".part")] == []


def test_a_directory_is_a_usage_error(cli, tmp_path: Path) -> None:
    run = cli("critical-speed", "reference", "-o", str(tmp_path))
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == f"kartcli: error: -o {tmp_path}: is a directory; expected a file name\n"


def test_dash_is_stdout(cli) -> None:
    run = cli("critical-speed", "reference", "-f", "csv", "-o", "-")
    assert run.exit_code == 0
    assert run.stdout.splitlines()[0] == CSV_HEADER


def test_dev_stdout_is_written_through_the_descriptor(tmp_path: Path) -> None:
    """``-o /dev/stdout`` appends to what stdout is, as a shell redirect does; it neither
    replaces /dev/stdout (a symlink) nor truncates the file stdout was opened on."""
    log = tmp_path / "log.txt"
    log.write_text("earlier\n")
    with log.open("ab") as appended:
        result = subprocess.run(
            [*KARTCLI, "critical-speed", "reference", "-f", "csv", "-o", "/dev/stdout"],
            stdout=appended,
            stderr=subprocess.PIPE,
            timeout=60,
        )
    assert result.returncode == 0 and result.stderr == b""
    assert log.read_text().splitlines()[:2] == ["earlier", CSV_HEADER]
    assert os.path.islink("/dev/stdout")


def test_a_descriptor_by_name_is_written_through(tmp_path: Path) -> None:
    read_end, write_end = os.pipe()
    with subprocess.Popen(
        [*KARTCLI, "critical-speed", "reference", "-f", "csv", "-o", f"/dev/fd/{write_end}"],
        pass_fds=[write_end],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    ) as process:
        os.close(write_end)
        with os.fdopen(read_end, "rb") as pipe:
            received = pipe.read()
        stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 0 and stdout == b"" and stderr == b""
    assert received.decode().splitlines()[0] == CSV_HEADER


# ---- the format follows the suffix -------------------------------------------------


@pytest.mark.parametrize(
    ("command", "first_key"),
    [
        (["stability", "oversteer"], "config"),
        (["critical-speed", "reference"], "config"),
        (["compare", "reference", "oversteer"], "setup"),
        (["sensitivity", "reference"], "parameter"),
        (["diagram", "reference"], "config"),
        (["sweep", "reference", "--vary", "speed=5:40:5"], "config"),
        (["check", str(SHIPPED_DIR / "requirements.yaml")], "config"),
    ],
)
def test_json_suffix_writes_json(cli, tmp_path: Path, command: list[str], first_key: str) -> None:
    target = tmp_path / "out.json"
    run = cli(*command, "-o", str(target))
    assert run.exit_code == 0, run.stderr
    rows = json.loads(target.read_text())
    assert next(iter(rows[0])) == first_key


def test_a_big_sweep_to_a_csv_file_is_csv_not_a_refused_table(cli, tmp_path: Path) -> None:
    target = tmp_path / "big.csv"
    run = cli("sweep", "reference", "--vary", "speed=1:20000:1", "-o", str(target))
    assert run.exit_code == 0, run.stderr
    header, rows = read_csv(target.read_text())
    assert header[:3] == ["config", "speed", "model"] and len(rows) == 40_000


def test_a_long_step_steer_history_to_a_csv_file_is_csv(cli, tmp_path: Path) -> None:
    target = tmp_path / "history.csv"
    run = cli(
        "step-steer", "reference", "--speed", "80km/h", "--history",
        "--time-step", "0.1ms", "--duration", "2s", "-o", str(target),
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    assert len(read_csv(target.read_text())[1]) == 40_002  # too many for a table


def test_parquet_suffix_writes_parquet(cli, tmp_path: Path) -> None:
    target = tmp_path / "grid.parquet"
    run = cli("sweep", "reference", "--vary", "speed=5:40:5", "-o", str(target))
    assert run.exit_code == 0, run.stderr
    data = target.read_bytes()
    assert data[:4] == b"PAR1" and data[-4:] == b"PAR1"


def test_a_diagram_to_csv_writes_its_points(cli, tmp_path: Path) -> None:
    target = tmp_path / "points.csv"
    run = cli("diagram", "reference", "-o", str(target))
    assert run.exit_code == 0, run.stderr
    assert read_csv(target.read_text())[0][:4] == ["config", "model", "manoeuvre", "held_value"]


def test_an_unknown_suffix_keeps_the_default_format(cli, tmp_path: Path) -> None:
    target = tmp_path / "speeds.txt"
    assert cli("critical-speed", "reference", "-o", str(target)).exit_code == 0
    assert target.read_text().startswith("Critical speed")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["stability", "reference", "-f", "csv", "-o", "out.json"],
            "-o out.json: the suffix .json says json, but --format is csv; drop --format or "
            "name the file for it",
        ),
        (
            ["stability", "reference", "-f", "table", "-o", "out.csv"],
            "-o out.csv: the suffix .csv says csv, but --format is table; drop --format or "
            "name the file for it",
        ),
        (
            ["stability", "reference", "-o", "out.parquet"],
            "-o out.parquet: stability does not write parquet (it writes table, csv, json); "
            "use another suffix or --format",
        ),
        (
            ["diagram", "reference", "-f", "csv", "-o", "plot.png"],
            "-o plot.png: the suffix .png says png, but --format is csv; drop --format or "
            "name the file for it",
        ),
        (
            ["sweep", "reference", "--vary", "speed=1", "-f", "json", "-o", "x.parquet"],
            "-o x.parquet: the suffix .parquet says parquet, but --format is json; drop "
            "--format or name the file for it",
        ),
    ],
)
def test_a_format_contradicting_the_suffix_is_refused_before_work(
    cli, tmp_path: Path, monkeypatch, args: list[str], message: str
) -> None:
    monkeypatch.chdir(tmp_path)
    run = cli(*args)
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == f"kartcli: error: {message}\n"
    assert _files(tmp_path) == []


def test_an_explicit_format_agreeing_with_the_suffix_is_fine(cli, tmp_path: Path) -> None:
    target = tmp_path / "out.CSV"
    assert cli("critical-speed", "reference", "-f", "csv", "-o", str(target)).exit_code == 0
    assert target.read_text().splitlines()[0] == CSV_HEADER
