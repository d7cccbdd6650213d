"""`kartcli critical-speed`: the paper's headline result, kart against ordinary vehicle."""

from __future__ import annotations

import json

from kartcli import dynamics
from kartcli.inputs.karts import load_kart
from tests.conftest import number, read_csv, same_stem, table_headers


def test_csv_columns_and_values(cli) -> None:
    run = cli("critical-speed", "oversteer", "reference", "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""
    header, rows = read_csv(run.stdout)
    assert header == [
        "config",
        "model",
        "critical_speed",
        "neutral_steer_speed",
        "characteristic_speed",
    ]
    assert [(r["config"], r["model"]) for r in rows] == [
        ("oversteer", "kart"),
        ("oversteer", "ordinary"),
        ("reference", "kart"),
        ("reference", "ordinary"),
    ]
    kart = load_kart("oversteer").kart
    assert number(rows[0]["critical_speed"]) == dynamics.critical_speed(kart)
    assert number(rows[1]["critical_speed"]) == dynamics.critical_speed(kart.ordinary())
    assert number(rows[0]["critical_speed"]) > number(rows[1]["critical_speed"])
    assert number(rows[0]["neutral_steer_speed"]) == dynamics.neutral_steer_speed(kart)
    assert rows[0]["characteristic_speed"] == "" and rows[2]["critical_speed"] == ""
    reference = load_kart("reference").kart
    assert number(rows[2]["characteristic_speed"]) == dynamics.characteristic_speed(reference)


def test_json_nulls(cli) -> None:
    rows = json.loads(cli("critical-speed", "reference", "-f", "json").stdout)
    assert rows[0]["critical_speed"] is None and rows[0]["neutral_steer_speed"] is None
    assert isinstance(rows[0]["characteristic_speed"], float)


def test_table_says_in_words_when_stable_at_every_speed(cli) -> None:
    run = cli("critical-speed", "reference", "oversteer")
    assert "critical speed km/h" in table_headers(run.stdout)
    assert "reference: the kart and the ordinary vehicle are stable at every speed" in run.stdout
    assert (
        "oversteer: the kart is stable up to 131.1 km/h, 23.3 km/h above the ordinary "
        "vehicle's 107.8 km/h."
    ) in run.stdout


def test_output_file_gets_the_data_and_stdout_stays_empty(cli, tmp_path) -> None:
    target = tmp_path / "speeds.csv"
    run = cli("critical-speed", "oversteer", "-f", "csv", "-o", str(target))
    assert run.exit_code == 0 and run.stdout == "" and run.stderr == ""
    assert target.read_text() == cli("critical-speed", "oversteer", "-f", "csv").stdout
    assert [p.name for p in tmp_path.iterdir()] == ["speeds.csv"]


def test_files_sharing_a_stem_are_labelled_by_their_paths(cli, tmp_path) -> None:
    monday, tuesday = same_stem(tmp_path, "reference", "oversteer")
    run = cli("critical-speed", monday, tuesday, "reference", "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""
    _, rows = read_csv(run.stdout)
    assert [r["config"] for r in rows] == [monday] * 2 + [tuesday] * 2 + ["reference"] * 2
    # the same file named twice is the same setup and keeps its stem
    _, rows = read_csv(cli("critical-speed", monday, monday, "-f", "csv").stdout)
    assert [r["config"] for r in rows] == ["kart"] * 4
