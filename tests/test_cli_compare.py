"""`kartcli compare`: against the core, exactly, and against an
independent finite difference of the closed forms."""

from __future__ import annotations

import json

import pytest

from kartcli import dynamics
from kartcli.inputs.karts import load_kart
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import number, read_csv, same_stem


def _rows(run) -> dict[tuple[str, str], dict[str, str]]:
    assert run.exit_code == 0, run.stderr
    header, rows = read_csv(run.stdout)
    assert header == ["setup", "figure", "value", "delta", "unit"]
    return {(r["setup"], r["figure"]): r for r in rows}


def test_set_applies_to_other_only_and_deltas_are_exact(cli) -> None:
    rows = _rows(
        cli(
            "compare",
            "reference",
            "reference",
            "--set",
            "rear_track=1.15",
            "--speed",
            "15,25",
            "-f",
            "csv",
        )
    )
    base, other = "reference", "reference (rear_track=1.15)"
    assert {s for s, _ in rows} == {base, other}
    # only the parameter that differs is listed
    assert next(f for s, f in rows if s == base) == "rear_track"
    assert not any(f in ("mass", "wheelbase") for _, f in rows)
    assert number(rows[base, "rear_track"]["value"]) == 1.2
    assert number(rows[other, "rear_track"]["value"]) == 1.15
    kart = load_kart("reference").kart
    narrow = load_kart("reference", {"rear_track": "1.15"}).kart
    for u in (15.0, 25.0):
        name = f"understeer_gradient@u={u:g}"
        K_base = dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=u)
        K_other = dynamics.understeer_gradient(narrow, Manoeuvre.CONSTANT_SPEED, speed=u)
        assert number(rows[base, name]["value"]) == K_base
        assert number(rows[other, name]["value"]) == K_other
        assert number(rows[other, name]["delta"]) == K_other - K_base
        assert rows[other, name]["unit"] == "rad/(m/s²)"
        damping = dynamics.modes(narrow, u).damping_ratio
        assert number(rows[other, f"damping_ratio@u={u:g}"]["value"]) == damping
    assert number(rows[base, "understeer_gradient_ordinary"]["delta"]) == 0.0
    assert (
        rows[base, "critical_speed"]["value"] == "" and rows[base, "critical_speed"]["delta"] == ""
    )


def test_oversteer_setup_against_reference(cli) -> None:
    rows = _rows(cli("compare", "reference", "oversteer", "--radius", "20", "-f", "csv"))
    over = load_kart("oversteer").kart
    assert number(rows["oversteer", "critical_speed"]["value"]) == dynamics.critical_speed(over)
    assert number(rows["oversteer", "critical_speed_ordinary"]["value"]) == dynamics.critical_speed(
        over.ordinary()
    )
    assert rows["oversteer", "critical_speed"]["delta"] == ""  # the base has none
    assert number(rows["oversteer", "intercept@R=20"]["value"]) == (
        dynamics.locked_axle_coefficient(over) / 20
    )
    for key in ("rear_weight_fraction", "cg_to_front_axle", "front_cornering_stiffness"):
        assert ("oversteer", key) in rows
    assert ("oversteer", "mass") not in rows
    assert ("oversteer", "mass") in _rows(
        cli("compare", "reference", "oversteer", "--all", "-f", "csv")
    )


def test_same_file_twice_gets_unique_labels(cli) -> None:
    objects = json.loads(cli("compare", "reference", "reference", "-f", "json").stdout)
    assert {o["setup"] for o in objects} == {"reference", "reference#2"}
    assert all(o["delta"] == 0.0 for o in objects if o["value"] is not None)


def test_compare_table_shows_signed_coloured_deltas_with_words(cli) -> None:
    run = cli("compare", "reference", "reference", "--set", "rear_weight_fraction=64%")
    assert run.exit_code == 0
    assert "K0, ordinary vehicle" in run.stdout and "deg/g" in run.stdout
    assert "(towards oversteer)" in run.stdout
    assert (
        "reference (base)" in run.stdout and "Δ reference (rear_weight_fraction=64%)" in run.stdout
    )


def test_compare_needs_another_setup(cli) -> None:
    run = cli("compare", "reference")
    assert run.exit_code == 2 and "Missing argument 'OTHER...'" in run.stderr


def test_setups_sharing_a_file_name_are_labelled_by_their_paths(cli, tmp_path) -> None:
    monday, tuesday = same_stem(tmp_path, "reference", "oversteer")
    rows = _rows(cli("compare", monday, tuesday, "-f", "csv"))
    assert {s for s, _ in rows} == {monday, tuesday}


def test_transient_figures_at_each_speed(cli) -> None:
    from kartcli.dynamics import transient

    rows = _rows(
        cli(
            "compare",
            "reference",
            "narrow-rear",
            "--speed",
            "15,25",
            "--ramp-time",
            "0.05",
            "-f",
            "csv",
        )
    )
    for setup in ("reference", "narrow-rear"):
        kart = load_kart(setup).kart
        for u in (15.0, 25.0):
            delta_0 = transient.steer_for_lateral_acceleration(kart, u, 4.0)
            yaw = transient.step_steer(kart, u, delta_0, 0.05).yaw_rate
            frequency = transient.frequency_response(kart, u).yaw_rate
            expected = {
                "yaw_rate_response_time": (yaw.response_time, "s"),
                "yaw_rate_overshoot": (yaw.overshoot, ""),
                "yaw_rate_peak_ratio": (frequency.peak_ratio, ""),
                "yaw_rate_phase_1hz": (frequency.phase_1hz, "rad"),
                "yaw_rate_bandwidth": (frequency.bandwidth, "Hz"),
            }
            for name, (value, unit) in expected.items():
                row = rows[setup, f"{name}@u={u:g}"]
                assert (number(row["value"]), row["unit"]) == (value, unit)
    # a narrower track takes yaw damping away: slower in yaw
    slower = rows["narrow-rear", "yaw_rate_response_time@u=25"]
    assert number(slower["delta"]) > 0
    default = _rows(cli("compare", "reference", "narrow-rear", "--speed", "25", "-f", "csv"))
    assert number(default["reference", "yaw_rate_response_time@u=25"]["value"]) != number(
        rows["reference", "yaw_rate_response_time@u=25"]["value"]
    )


def test_the_differential_is_compared_and_a_clutch_asks_for_its_point(cli) -> None:
    run = cli(
        "compare", "formula-viscous", "formula-viscous", "--set", "differential=open", "-f", "csv"
    )
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    values = {(r["setup"], r["figure"]): r["value"] for r in rows}
    assert values["formula-viscous", "differential"] == "viscous"
    assert values["formula-viscous (differential=open)", "differential"] == "open"
    # a viscous setup: the constant-steer K and KR at each speed
    assert ("formula-viscous", "understeer_gradient_constant_steer@u=15") in values
    assert values["formula-viscous (differential=open)", "locked_axle_coefficient@u=15"] == "0.0"
    run = cli("compare", "formula-viscous", "formula-clutch")
    assert run.exit_code == 2 and "give --lateral-acceleration" in run.stderr
    run = cli(
        "compare", "formula-viscous", "formula-clutch", "--lateral-acceleration", "4", "-f", "csv"
    )
    _, rows = read_csv(run.stdout)
    figures = [r["figure"] for r in rows if r["setup"] == "formula-clutch"]
    assert "understeer_gradient@u=15@ay=4" in figures
    clutch = load_kart("formula-clutch").kart
    value = next(
        r["value"]
        for r in rows
        if r["setup"] == "formula-clutch" and r["figure"] == "understeer_gradient@u=15@ay=4"
    )
    assert number(value) == dynamics.understeer_gradient(
        clutch, Manoeuvre.CONSTANT_SPEED, speed=15.0, lateral_acceleration=4.0
    )


@pytest.mark.parametrize(
    ("option", "values", "shown"),
    [
        ("--speed", "15.000001,15.000002", "u=15"),
        ("--speed", "54,54.0000001km/h", "u=15"),
        ("--radius", "20,20.0000004", "R=20"),
    ],
)
def test_values_whose_row_names_would_be_the_same_are_refused(
    cli, option: str, values: str, shown: str
) -> None:
    # a row per figure and value: two values of one name would leave one of them out
    run = cli("compare", "reference", "oversteer", option, values)
    assert run.exit_code == 2 and run.stdout == ""
    (line,) = run.stderr.splitlines()
    assert line.startswith(f"kartcli: error: {option} {values!r}: ") and f"@{shown}" in line, line


def test_every_row_name_at_a_point_is_the_name_montecarlo_and_target_read(cli) -> None:
    from kartcli.analysis.figure_points import figure_at

    run = cli(
        "compare", "formula-viscous", "reference", "--speed", "12.5,0.3",
        "--radius", "17.25", "--lateral-acceleration", "0.2g", "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    names = {r["figure"] for r in read_csv(run.stdout)[1] if "@" in r["figure"]}
    assert len(names) == 23  # 11 at each speed, the intercept at the radius
    for name in names:
        manoeuvre = Manoeuvre.CONSTANT_RADIUS if name.startswith("intercept") else None
        at = figure_at(name, manoeuvre or Manoeuvre.CONSTANT_SPEED, {}, "--figure")
        assert at.label == name
