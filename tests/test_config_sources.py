"""Where configs come from (issue 12): ``-`` for YAML on stdin, FIFOs such as process
substitution gives, and every bad config of a run reported, a line each."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import threading
from pathlib import Path

from kartcli.inputs.karts import SHIPPED_DIR
from kartcli.limits import MAX_FILE_BYTES
from tests.conftest import kart_yaml, read_csv

REFERENCE = (SHIPPED_DIR / "reference.yaml").read_text()


def test_dash_reads_the_config_from_stdin_labelled_stdin(cli) -> None:
    piped = cli("critical-speed", "-", "-f", "csv", input=REFERENCE)
    named = cli("critical-speed", "reference", "-f", "csv")
    assert piped.exit_code == 0, piped.stderr
    _, rows = read_csv(piped.stdout)
    _, expected = read_csv(named.stdout)
    assert [r["config"] for r in rows] == ["stdin", "stdin"]
    assert [{**r, "config": "reference"} for r in rows] == expected


def test_stdin_with_set_and_beside_other_configs(cli) -> None:
    run = cli(
        "stability", "reference", "-", "--speed", "20", "--set", "rear_track=1.1",
        "-f", "csv", input=REFERENCE,
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    assert [r["config"] for r in read_csv(run.stdout)[1]] == ["reference"] * 2 + ["stdin"] * 2


def test_dash_twice_reads_stdin_once(cli) -> None:
    run = cli("compare", "-", "-", "--set", "rear_track=1140mm", "-f", "csv", input=REFERENCE)
    assert run.exit_code == 0, run.stderr
    rows = read_csv(run.stdout)[1]
    assert {r["setup"] for r in rows} == {"stdin", "stdin (rear_track=1140mm)"}
    track = [r["value"] for r in rows if r["figure"] == "rear_track"]
    assert track == ["1.2", "1.14"]


def test_bad_yaml_on_stdin_is_named_dash(cli) -> None:
    run = cli("critical-speed", "-", input="mass: [\n")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr.startswith("kartcli: error: -:2:1: YAML syntax error")


def test_empty_and_oversized_stdin(cli) -> None:
    empty = cli("critical-speed", "-", input="")
    assert empty.stderr == (
        "kartcli: error: -: file is empty; expected a mapping of kart parameters\n"
    )
    big = cli("critical-speed", "-", input=kart_yaml() + "#" * MAX_FILE_BYTES)
    assert big.exit_code == 2
    assert big.stderr == (
        "kartcli: error: -: file has more than 1,000,000 bytes; a kart file is at most "
        "1,000,000 bytes\n"
    )


def test_a_fifo_is_read_as_a_config(cli, tmp_path: Path) -> None:
    fifo = tmp_path / "kart.yaml"
    os.mkfifo(fifo)

    def writer() -> None:
        with open(fifo, "w") as pipe:  # blocks until kartcli opens it to read
            pipe.write(REFERENCE)

    thread = threading.Thread(target=writer, daemon=True)
    thread.start()
    run = cli("critical-speed", str(fifo), "-f", "csv")
    thread.join(timeout=30)
    assert run.exit_code == 0, run.stderr
    assert [r["config"] for r in read_csv(run.stdout)[1]] == ["kart", "kart"]


def test_process_substitution_and_a_pipe_from_sed() -> None:
    """As a shell user writes them: ``<(sed …)`` and ``sed … | kartcli … -``."""
    kartcli = f"{sys.executable} -m kartcli"
    reference = SHIPPED_DIR / "reference.yaml"
    narrow = f"sed 's/^rear_track: .*/rear_track: 1140 mm/' {reference}"
    script = (
        f"{kartcli} critical-speed <({narrow}) -f csv | tail -n +2 | cut -d, -f2,5; "
        f"{narrow} | {kartcli} critical-speed - -f csv | tail -n +2 | cut -d, -f1"
    )
    result = subprocess.run(
        [shutil.which("bash") or "bash", "-c", script], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0 and result.stderr == ""
    narrow_rear = read_csv(
        subprocess.run(
            [sys.executable, "-m", "kartcli", "critical-speed", "narrow-rear", "-f", "csv"],
            capture_output=True,
            text=True,
            timeout=60,
        ).stdout
    )[1]
    expected = [f"{r['model']},{r['characteristic_speed']}" for r in narrow_rear]
    assert result.stdout.splitlines() == [*expected, "stdin", "stdin"]


def test_every_bad_config_is_reported_a_line_each(cli, tmp_path: Path) -> None:
    heavy = tmp_path / "heavy.yaml"
    heavy.write_text(kart_yaml(mass="-1 kg"))
    typo = tmp_path / "typo.yaml"
    typo.write_text(kart_yaml() + "rear_trak: 1.2\n")
    run = cli("critical-speed", str(heavy), "reference", str(typo), "missing.yaml")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr.splitlines() == [
        f"kartcli: error: {heavy}: mass: must be greater than zero, got '-1 kg'",
        f"kartcli: error: {typo}: unknown key 'rear_trak' (did you mean 'rear_track'?)",
        "kartcli: error: missing.yaml: no such file",
    ]


def test_a_bad_set_is_reported_once_for_all_configs(cli) -> None:
    run = cli("critical-speed", "reference", "oversteer", "--set", "mass=-5")
    assert run.exit_code == 2
    assert run.stderr == "kartcli: error: --set mass: must be greater than zero, got '-5'\n"
