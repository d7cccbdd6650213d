"""`kartcli handling`: the nonlinear handling diagram from straight running to the limit,
and `kartcli turn --model nonlinear`.

Checked against routes of their own: the balances of the rigid kart in every row (the
weight on the four wheels, the lateral force m a_y, α1 − α2 the difference of the
columns), the local gradient against the linear model's at a_y → 0, and the nonlinear
turn at a small lateral acceleration against the linear model's (`kartcli turn`,
another code) for a kart whose two models share their tyres."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from kartcli.errors import ExitStatus
from tests.conftest import number, read_csv
from tests.test_cli_limit import same_tyres

G = 9.80665

HANDLING_HEADER = [
    "config",
    "speed",
    "lateral_acceleration",
    "steer_angle",
    "radius",
    "sideslip",
    "front_slip_angle",
    "rear_slip_angle",
    "slip_angle_difference",
    "understeer_gradient",
    "front_inner_load",
    "front_outer_load",
    "rear_inner_load",
    "rear_outer_load",
    "inner_rear_slip_ratio",
    "outer_rear_slip_ratio",
    "inner_rear_longitudinal_force",
    "outer_rear_longitudinal_force",
    "tractive_force",
    "locked_axle_moment",
    "rear_slip_power",
    "rear_lift",
    "front_lift",
    "stable",
]


def handling_csv(cli, *args: str) -> list[dict[str, str]]:
    run = cli("handling", *args, "-f", "csv")
    assert run.exit_code == 0, run.stderr
    assert run.stderr == ""
    header, rows = read_csv(run.stdout)
    assert header == HANDLING_HEADER
    return rows


def test_the_diagram_runs_from_straight_running_to_the_limit_at_each_speed(cli) -> None:
    rows = handling_csv(cli, "lot-kart-2016", "--speed", "40,60km/h", "--points", "7")
    assert [number(r["speed"]) for r in rows] == pytest.approx([40 / 3.6] * 7 + [60 / 3.6] * 7)
    limits = read_csv(cli("limit", "lot-kart-2016", "--speed", "40,60km/h", "-f", "csv").stdout)[1]
    for n, limit in enumerate(limits):
        line = rows[7 * n : 7 * (n + 1)]
        top = number(limit["max_lateral_acceleration"])
        assert [number(r["lateral_acceleration"]) for r in line] == pytest.approx(
            [top * k / 6 for k in range(7)], rel=1e-9, abs=1e-12
        )
        assert number(line[0]["steer_angle"]) == 0.0 and line[0]["radius"] == ""  # straight


def test_every_row_balances_the_weight_and_the_lateral_force(cli) -> None:
    rows = handling_csv(cli, "lot-kart-2016", "--speed", "50km/h", "--points", "9")
    m = 165.0
    for row in rows:
        loads = [number(row[k]) for k in HANDLING_HEADER if k.endswith("_load")]
        assert sum(loads) == pytest.approx(m * G, rel=1e-9)
        difference = number(row["front_slip_angle"]) - number(row["rear_slip_angle"])
        assert number(row["slip_angle_difference"]) == pytest.approx(difference, abs=1e-15)
        radius = row["radius"]
        if radius:  # a_y = V²/R · cos β... = u r; r = V/R with V = u / cos β
            u = number(row["speed"])
            V = u / __import__("math").cos(number(row["sideslip"]))
            assert number(row["lateral_acceleration"]) == pytest.approx(
                u * V / number(radius), rel=1e-9
            )


def test_the_local_gradient_at_straight_running_is_the_linear_models(cli, tmp_path) -> None:
    kart = same_tyres(tmp_path)
    rows = handling_csv(cli, kart, "--speed", "60km/h", "--points", "400")
    linear = read_csv(cli("understeer", kart, "--speed", "60km/h", "-f", "csv").stdout)[1]
    K = number(linear[0]["understeer_gradient"])
    # a first-order difference over the first step: within a few % of the tangent
    assert number(rows[0]["understeer_gradient"]) == pytest.approx(K, rel=0.03)
    assert number(rows[1]["understeer_gradient"]) == pytest.approx(K, rel=0.03)


def test_a_plot_is_written_and_nothing_else(cli, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    target = tmp_path / "handling.png"
    run = cli("handling", "lot-kart-2016", "club-kart.xml", "--speed", "60km/h", "-o", str(target))
    assert run.exit_code == 0 and run.stdout == "" and run.stderr == ""
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    refused = cli("handling", "lot-kart-2016", "--speed", "60km/h", "-o", str(target), "-f", "csv")
    assert refused.exit_code == ExitStatus.USAGE and "drop one of them" in refused.stderr


def test_handling_needs_a_speed_and_the_nonlinear_coefficients(cli) -> None:
    missing = cli("handling", "lot-kart-2016")
    assert missing.exit_code == ExitStatus.USAGE and "--speed" in missing.stderr
    run = cli("handling", "club-kart-tyres.yaml", "--speed", "60km/h")
    assert run.exit_code == ExitStatus.USAGE and run.stdout == ""
    assert run.stderr.startswith(
        "kartcli: error: club-kart-tyres.yaml: the nonlinear model needs 'front_track'"
    )
    assert "front_tyre: pCy1, pDy1, pEy1;" in run.stderr and len(run.stderr.splitlines()) == 1


# turn --model nonlinear ----------------------------------------------------------------


TURN_HEADER = [
    "config",
    "model",
    "speed",
    "radius",
    "steer_angle",
    "steering_wheel_angle",
    "lateral_acceleration",
    "yaw_rate",
    "sideslip",
    "front_slip_angle",
    "rear_slip_angle",
    "front_lateral_force",
    "rear_lateral_force",
    "locked_axle_moment",
    "front_inner_load",
    "front_outer_load",
    "rear_inner_load",
    "rear_outer_load",
    "inner_rear_slip_ratio",
    "outer_rear_slip_ratio",
    "inner_rear_longitudinal_force",
    "outer_rear_longitudinal_force",
    "tractive_force",
    "rear_slip_power",
    "rear_lift",
    "front_lift",
    "stable",
    "note",
]


def test_a_gentle_nonlinear_turn_is_the_linear_models(cli, tmp_path) -> None:
    """The issue's check: at a_y = 1e-4 g the steer for the turn's radius within 1e-6 of
    the linear model's, for a kart without drag whose two models share their tyres."""
    kart = same_tyres(tmp_path)
    ay = 1e-4 * G
    nonlinear = cli(
        "turn", kart, "--model", "nonlinear", "--speed", "60km/h",
        "--lateral-acceleration", f"{ay!r}", "-f", "csv",
    )  # fmt: skip
    assert nonlinear.exit_code == 0, nonlinear.stderr
    header, (row,) = read_csv(nonlinear.stdout)
    assert header == TURN_HEADER and row["model"] == "nonlinear" and row["note"] == ""
    radius = row["radius"]
    linear = cli("turn", kart, "--speed", "60km/h", "--radius", radius, "-f", "csv")
    kart_row = next(r for r in read_csv(linear.stdout)[1] if r["model"] == "kart")
    assert number(row["steer_angle"]) == pytest.approx(number(kart_row["steer_angle"]), rel=1e-6)


def test_the_lateral_forces_carry_the_kart_round_the_turn(cli) -> None:
    run = cli(
        "turn", "lot-kart-2016", "--model", "nonlinear", "--speed", "40,60km/h",
        "--lateral-acceleration", "0.4g,0.8g,1.2g", "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0 and run.stderr == ""
    rows = json.loads(run.stdout)
    assert len(rows) == 6
    for row in rows:
        # body axes: Σ Fy = m u r = m a_y
        force = row["front_lateral_force"] + row["rear_lateral_force"]
        assert force == pytest.approx(165.0 * row["lateral_acceleration"], rel=1e-9)
        assert row["lateral_acceleration"] == pytest.approx(row["speed"] * row["yaw_rate"])


def test_a_turn_beyond_the_limit_is_a_row_that_says_so(cli) -> None:
    run = cli(
        "turn", "lot-kart-2016", "--model", "nonlinear", "--speed", "60km/h",
        "--lateral-acceleration", "1g,2g", "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0 and run.stderr == ""
    held, beyond = json.loads(run.stdout)
    limit = json.loads(cli("limit", "lot-kart-2016", "--speed", "60km/h", "-f", "json").stdout)[0][
        "max_lateral_acceleration"
    ]
    assert held["note"] is None
    assert beyond == {
        **dict.fromkeys(TURN_HEADER),
        "config": "lot-kart-2016",
        "model": "nonlinear",
        "speed": pytest.approx(60 / 3.6, rel=1e-15),
        "lateral_acceleration": 2 * G,
        "note": f"no steady turn: beyond the grip limit, {limit / G:.3g} g at 60 km/h",
    }


def test_the_nonlinear_turn_needs_its_coefficients(cli) -> None:
    run = cli("turn", "reference", "--model", "nonlinear", "--speed", "60km/h", "--radius", "30")
    assert run.exit_code == ExitStatus.USAGE and run.stdout == ""
    assert run.stderr.startswith("kartcli: error: reference: the nonlinear model needs")
