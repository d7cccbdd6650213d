"""`kartcli figures`: every figure of the registry, its units, what it needs and what it
is, in a table, CSV and JSON; a figure declared in the registry is listed with nothing
else to change."""

from __future__ import annotations

import dataclasses
import json

import pytest

from kartcli.analysis import figures as registry
from kartcli.analysis.figure_points import figure_at
from kartcli.errors import NotComputableError
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import read_csv

#: Rows checked by hand against docs/model.md and the units of the columns' definitions.
BY_HAND = {
    "understeer_gradient": {
        "si_unit": "rad/(m/s²)",
        "table_unit": "deg/g",
        "needs": "speed at constant-speed; nothing at constant-radius or constant-steer",
        "on_line": "true",
    },
    "understeer_gradient_ordinary": {
        "si_unit": "rad/(m/s²)",
        "table_unit": "deg/g",
        "needs": "nothing",
        "on_line": "false",
    },
    "intercept": {
        "si_unit": "rad",
        "table_unit": "deg",
        "needs": "nothing at constant-speed; radius at constant-radius; steer_angle at "
        "constant-steer",
        "on_line": "true",
    },
    "critical_speed": {"si_unit": "m/s", "table_unit": "km/h", "needs": "nothing"},
    "natural_frequency": {"si_unit": "rad/s", "table_unit": "Hz", "needs": "speed"},
    "yaw_rate_overshoot": {"si_unit": "", "table_unit": "%", "needs": "speed"},
    "stable": {"si_unit": "", "table_unit": "", "needs": "speed", "on_line": "false"},
}


def test_every_figure_and_alias_is_listed_once_in_the_registrys_order(cli) -> None:
    run = cli("figures", "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""
    header, rows = read_csv(run.stdout)
    assert header == ["figure", "si_unit", "table_unit", "needs", "on_line", "meaning"]
    names = [r["figure"] for r in rows]
    expected = []
    for figure in registry.FIGURES.values():
        expected += [figure.name, *(a.name for a in figure.aliases)]
    assert names == expected + list(registry.LAP_FIGURES)  # then a logged lap's
    assert len(names) > 30  # the whole registry, not a sample
    for row in rows:
        assert row["meaning"] and "\n" not in row["meaning"]


def test_the_rows_say_what_was_checked_by_hand(cli) -> None:
    rows = {r["figure"]: r for r in read_csv(cli("figures", "-f", "csv").stdout)[1]}
    for name, expected in BY_HAND.items():
        assert {k: rows[name][k] for k in expected} == expected, name


def test_every_name_listed_is_taken_at_the_point_it_says_it_needs(cli) -> None:
    """What a row says a figure needs is what ``target`` and ``montecarlo`` ask for: given
    it, the name reads; at constant speed without it, it is refused."""
    rows = read_csv(cli("figures", "-f", "csv").stdout)[1]
    point: dict[str, float | None] = {"speed": 10.0, "radius": 20.0, "steer_angle": 0.02}
    for row in rows:
        if row["needs"].startswith("a logged lap"):  # check's, with log and lap
            assert row["figure"] in registry.LAP_FIGURES
            continue
        at = figure_at(row["figure"], Manoeuvre.CONSTANT_SPEED, point, "--figure")
        if row["needs"] in ("speed", "nothing"):
            assert [v for v, _ in at.point] == ([] if row["needs"] == "nothing" else ["speed"])
        if row["needs"].startswith("speed"):
            with pytest.raises(NotComputableError, match="needs speed"):
                figure_at(row["figure"], Manoeuvre.CONSTANT_SPEED, {}, "--figure")


def test_json_and_table_hold_the_rows_of_the_csv(cli) -> None:
    rows = read_csv(cli("figures", "-f", "csv").stdout)[1]
    records = json.loads(cli("figures", "-f", "json").stdout)
    assert [r["figure"] for r in records] == [r["figure"] for r in rows]
    assert all(isinstance(r["on_line"], bool) for r in records)
    assert [r["needs"] for r in records] == [r["needs"] for r in rows]
    table = cli("figures").stdout
    for row in rows:
        assert row["figure"] in table
    assert "@u=60km/h" in table  # the note on naming a figure at a point


def test_a_figure_declared_in_the_registry_is_listed(cli, monkeypatch) -> None:
    """Adding a figure stays one declaration (with its column): the command lists what
    the registry holds."""
    from kartcli.inputs.columns import COLUMNS, Column

    added = dataclasses.replace(
        registry.FIGURES["critical_speed"],
        name="declared_here",
        description="a figure declared for this test only",
        needs=registry.SPEED,
    )
    monkeypatch.setitem(COLUMNS, "declared_here", Column("m/s", "km/h", 3.6))
    monkeypatch.setitem(registry.FIGURES, "declared_here", added)
    rows = read_csv(cli("figures", "-f", "csv").stdout)[1]
    assert rows[-1 - len(registry.LAP_FIGURES)] == {
        "figure": "declared_here",
        "si_unit": "m/s",
        "table_unit": "km/h",
        "needs": "speed",
        "on_line": "false",
        "meaning": "a figure declared for this test only",
    }


def test_the_output_goes_where_o_says(cli, tmp_path) -> None:
    path = tmp_path / "figures.json"
    run = cli("figures", "-o", str(path))
    assert run.exit_code == 0 and run.stdout == ""
    assert json.loads(path.read_text())[0]["figure"] == "understeer_gradient"
