"""`kartcli show`: the parsed parameters, so that unit mistakes are caught."""

from __future__ import annotations

from tests.conftest import read_csv


def test_show_lists_si_values_and_derived_split(cli) -> None:
    run = cli("show", "reference", "--set", "mass=170kg", "-f", "csv")
    header, rows = read_csv(run.stdout)
    assert header == ["config", "parameter", "value", "unit", "engineering", "source"]
    by_key = {r["parameter"]: r for r in rows}
    assert by_key["mass"]["value"] == "170.0" and by_key["mass"]["source"] == "--set"
    assert by_key["wheelbase"] == {
        "config": "reference",
        "parameter": "wheelbase",
        "value": "1.045",
        "unit": "m",
        "engineering": "1045 mm",
        "source": "file",
    }
    assert by_key["cg_to_front_axle"]["source"] == "derived"
    assert float(by_key["cg_to_front_axle"]["value"]) == 1.045 - 0.4
    assert by_key["front_cornering_stiffness"]["engineering"] == "436.332 N/deg"
    assert by_key["rear_weight_fraction"]["engineering"] == "61.7225 %"
    assert by_key["cg_height"]["source"] == "file (nonlinear model)"


def test_show_table(cli) -> None:
    run = cli("show", "oversteer")
    assert run.exit_code == 0
    assert "63.16 %" in run.stdout and "rear_weight_fraction" in run.stdout


def test_a_differential_key_for_another_differential_is_unused(cli) -> None:
    run = cli("show", "formula-viscous", "--set", "differential=locked", "-f", "csv")
    _, rows = read_csv(run.stdout)
    source = {r["parameter"]: r["source"] for r in rows}
    assert source["differential_viscous_coefficient"] == "file (unused by the model)"
    assert source["rolling_radius"] == "file (unused by the model)"
    assert source["differential"] == "--set"
    _, rows = read_csv(cli("show", "formula-viscous", "-f", "csv").stdout)
    source = {r["parameter"]: r["source"] for r in rows}
    assert source["rolling_radius"] == "file"
    assert source["steering_ratio"] == "file"
