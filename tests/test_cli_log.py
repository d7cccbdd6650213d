"""`kartcli log`: a data-logger export's session, channels and laps."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from kartcli.inputs.karts import load_kart
from tests.conftest import number, read_csv
from tests.synthetic_logs import aim_text, drive, write
from tests.test_logs import EXCERPT, SEGMENT_TIMES

G = 9.80665


def _samples() -> dict[str, list[float]]:
    """The excerpt's samples as the file has them, read with the csv module."""
    import csv

    lines = EXCERPT.read_text().splitlines()
    names = lines[14].split(",")
    rows = [dict(zip(names, row, strict=True)) for row in csv.reader(lines[17:])]
    return {name: [float(r[name]) for r in rows] for name in ("Time", "GPS Speed", "GPS LatAcc")}


def test_csv_rows_are_the_laps(cli) -> None:
    run = cli("log", str(EXCERPT), "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""
    header, rows = read_csv(run.stdout)
    assert header == [
        "lap",
        "lap_start",
        "lap_time",
        "best",
        "distance",
        "top_speed",
        "peak_lateral_acceleration",
    ]
    assert [r["lap"] for r in rows] == ["1", "2", "3"]
    assert [r["best"] for r in rows] == ["false", "false", "true"]
    assert [number(r["lap_time"]) for r in rows[1:]] == list(SEGMENT_TIMES)
    raw = _samples()
    t = np.array(raw["Time"])
    lap = (t >= 70.726) & (t < 129.236)  # the third lap, by its beacon markers
    assert number(rows[2]["top_speed"]) == pytest.approx(max(np.array(raw["GPS Speed"])[lap]) / 3.6)
    peak = max(abs(np.array(raw["GPS LatAcc"])[lap])) * G
    assert number(rows[2]["peak_lateral_acceleration"]) == pytest.approx(peak)
    # Σ u dt over the lap, against the trapezoidal integral of the samples: within a metre
    distance = np.trapezoid(np.array(raw["GPS Speed"])[lap] / 3.6, t[lap])
    assert number(rows[2]["distance"]) == pytest.approx(distance, abs=1.5)


def test_json_and_the_table(cli) -> None:
    rows = json.loads(cli("log", str(EXCERPT), "-f", "json").stdout)
    assert rows[2]["best"] is True and rows[0]["lap_start"] == 0.0
    table = cli("log", str(EXCERPT)).stdout
    assert "SSKC, vehicle 143, Sunday, June 19, 2022 3:42 PM: AiM export, 20 Hz" in table
    assert "lateral_acceleration = -GPS LatAcc (g); yaw_rate = -GPS Gyro (deg/s)" in table
    assert "No steering channel" in table


def test_a_shipped_log_by_its_name(cli) -> None:
    assert (
        cli("log", "sskc-laps.csv", "-f", "csv").stdout
        == cli("log", str(EXCERPT), "-f", "csv").stdout
    )


def test_the_plot(cli, tmp_path: Path) -> None:
    out = tmp_path / "map.png"
    run = cli("log", str(EXCERPT), "-o", str(out))
    assert run.exit_code == 0 and run.stdout == "" and run.stderr == ""
    assert out.read_bytes().startswith(b"\x89PNG")


def test_a_generic_csv_with_lap_times_and_channels(cli, tmp_path: Path) -> None:
    channels = drive(load_kart("reference").kart, seconds=5)
    lines = ["when,vel [km/h],lat,yaw"]
    for t, u, a, r in zip(
        *(channels[k] for k in ("time", "speed", "lateral_acceleration", "yaw_rate")),
        strict=True,
    ):
        lines.append(f"{float(t)!r},{float(u) * 3.6!r},{float(a)!r},{float(r)!r}")
    path = write(tmp_path / "logger.csv", "\n".join(lines) + "\n")
    run = cli(
        "log", str(path), "--channel", "time=when", "--channel", "lateral_acceleration=lat",
        "--channel", "yaw_rate=yaw", "--channel", "speed=vel", "--lap-times", "4,0:06.5",
        "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    assert [(r["lap_start"], r["lap_time"]) for r in rows] == [("0.0", "4.0"), ("4.0", "6.5")]
    assert number(rows[0]["top_speed"]) == pytest.approx(10.0)


def test_the_segment_times_are_checked(cli, tmp_path: Path) -> None:
    channels = drive(load_kart("reference").kart, seconds=5)
    text = aim_text(channels, markers=[6.0]).replace("0:06.000", "0:06.500")
    run = cli("log", str(write(tmp_path / "wrong.csv", text)), "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr == (
        "kartcli: warning: lap 1: 6 s from the beacon markers, 6.5 s in the Segment Times\n"
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--channel", "yaw_rate"],
            "--channel 'yaw_rate': expected ROLE=NAME, e.g. yaw_rate=GyroZ",
        ),
        (["--lap-times", "58,x"], "--lap-times '58,x': expected lap times in s or m:ss.sss"),
        (["--channel", "steer=GyroZ"], "--channel steer: no such role (did you mean 'steering'?)"),
    ],
)
def test_bad_options_are_one_line(cli, args: list[str], message: str) -> None:
    run = cli("log", str(EXCERPT), *args)
    assert run.exit_code == 2 and run.stdout == ""
    assert message in run.stderr and run.stderr.count("\n") == 1


def test_bad_logs_exit_2_and_write_nothing(cli, tmp_path: Path) -> None:
    out = tmp_path / "laps.csv"
    xrk = write(tmp_path / "session.xrk", "x")
    run = cli("log", str(xrk), "-o", str(out))
    assert run.exit_code == 2 and not out.exists() and run.stdout == ""
    assert run.stderr == (
        f"kartcli: error: {xrk}: an AiM binary file (.xrk); export CSV from Race Studio\n"
    )
    run = cli("log", str(tmp_path / "missing.csv"))
    assert run.exit_code == 2 and "cannot read the log" in run.stderr


def test_laps_by_distance(cli, tmp_path: Path) -> None:
    # 100 s at a steady 10 m/s: a lap of 300 m ends every 30 s, and what is left is no lap
    channels = drive(load_kart("reference").kart, speeds=(10.0,), seconds=100)
    path = write(tmp_path / "steady.csv", aim_text(channels))
    run = cli("log", str(path), "--lap-distance", "0.3km", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    found = [(number(r["lap_start"]), number(r["lap_time"])) for r in rows]
    assert found == [pytest.approx(lap, abs=1e-9) for lap in [(0, 30), (30, 30), (60, 30)]]
    too_long = cli("log", str(path), "--lap-distance", "2km")
    assert too_long.exit_code == 2
    assert "--lap-distance: the log covers 999.5 m, less than one lap of 2000 m" in too_long.stderr
