"""The Python API of logs: kartcli.read_log and Kart.replay equal the command line's."""

from __future__ import annotations

import json
import warnings

import pytest

import kartcli
from tests.test_logs import EXCERPT, SEGMENT_TIMES


def test_read_log_is_the_log_commands(cli) -> None:
    log = kartcli.read_log(EXCERPT)
    rows = json.loads(cli("log", str(EXCERPT), "-f", "json").stdout)
    assert log.laps["lap_time"].to_list() == [r["lap_time"] for r in rows]
    assert log.laps["best"].to_list() == [r["best"] for r in rows]
    assert log.laps["lap_time"].to_list()[1:] == list(SEGMENT_TIMES)
    assert log.info["Venue"] == "SSKC"
    assert log.channels["lateral_acceleration"] == "-GPS LatAcc"
    samples = log.samples
    assert samples.height == 2801
    # the samples from 129.236 s, after the last beacon, are in no lap
    assert samples.filter(samples["time"] >= 129.236)["lap"].null_count() == 216
    assert samples.filter(samples["time"] < 12.104)["lap"].unique().to_list() == [1]


def test_replay_is_the_replay_commands(cli) -> None:
    log = kartcli.read_log("sskc-laps.csv")  # shipped, by its name
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        laps = kartcli.load("narrow-rear").replay(log, lap=[2, 3])
    assert "beyond the linear model's range" in str(said[0].message)
    run = cli("replay", "narrow-rear", "--log", str(EXCERPT), "--lap", "2,3", "-f", "json")
    expected = {(r["lap"], r["figure"]): r["value"] for r in json.loads(run.stdout)}
    for row in laps.iter_rows(named=True):
        for name, value in row.items():
            if name != "lap":
                assert value == expected[(row["lap"], name)], name


def test_a_lap_that_is_not_there() -> None:
    log = kartcli.read_log(EXCERPT)
    with pytest.raises(kartcli.InputError, match="no lap 7; it has laps 1 to 3"):
        kartcli.load("reference").replay(log, lap=7)
    with pytest.raises(kartcli.InputError, match="lap='fastest'"):
        kartcli.load("reference").replay(log, lap="fastest")
