"""`kartcli turn`: one steady turn, every quantity; machine output, nulls, errors, table."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from kartcli import dynamics
from kartcli.inputs.karts import load_kart
from tests.conftest import maybe_number, number, read_csv, table_headers

COLUMNS = [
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
    "inner_rear_longitudinal_force",
    "outer_rear_longitudinal_force",
    "tractive_force",
    "axle_scrub_power",
    "differential_state",
]
NUMERIC = COLUMNS[2:-1]


def test_csv_is_the_core_turn_to_the_last_bit(cli) -> None:
    run = cli(
        "turn",
        "formula-viscous",
        "formula-clutch",
        "oversteer",
        "--speed",
        "40,60km/h",
        "--radius",
        "25,300",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    header, rows = read_csv(run.stdout)
    assert header == COLUMNS
    # a config, then each point (speed slowest, radius fastest), kart before ordinary
    points = [(u, R) for u in (40 / 3.6, 60 / 3.6) for R in (25.0, 300.0)]
    expected = [
        (config, model, u, R)
        for config in ("formula-viscous", "formula-clutch", "oversteer")
        for u, R in points
        for model in ("kart", "ordinary")
    ]
    assert [(r["config"], r["model"], number(r["speed"]), number(r["radius"])) for r in rows] == (
        expected
    )
    karts = {name: load_kart(name) for name in ("formula-viscous", "formula-clutch", "oversteer")}
    for row in rows:
        config = karts[row["config"]]
        kart = config.kart if row["model"] == "kart" else config.kart.ordinary()
        turn = dynamics.turn(kart, speed=number(row["speed"]), radius=number(row["radius"]))
        for column in NUMERIC:
            value = getattr(turn, column)
            assert maybe_number(row[column]) == (None if math.isnan(value) else value), column
    states = {(r["config"], r["model"], r["radius"]): r["differential_state"] for r in rows}
    assert states["formula-viscous", "kart", "25.0"] == "viscous"
    assert states["formula-clutch", "kart", "25.0"] == "slipping"  # R_lock = 111 m
    assert states["formula-clutch", "kart", "300.0"] == "locked"
    assert states["oversteer", "kart", "25.0"] == "locked"
    assert {s for (_c, model, _r), s in states.items() if model == "ordinary"} == {"open"}


def test_the_steering_wheel_angle_is_the_ratio_times_the_steer(cli) -> None:
    run = cli("turn", "formula-clutch", "--speed", "20", "--lateral-acceleration", "4", "-f", "csv")
    _, rows = read_csv(run.stdout)
    for row in rows:
        assert number(row["steering_wheel_angle"]) == 11 * number(row["steer_angle"])
    # no steering ratio in the file: no steering-wheel angle
    run = cli("turn", "reference", "--speed", "10", "--steer", "2deg", "-f", "csv")
    _, rows = read_csv(run.stdout)
    assert {r["steering_wheel_angle"] for r in rows} == {""}


@pytest.mark.parametrize(
    "placed",
    [
        ("--speed", "15", "--steer", "3deg"),
        ("--speed", "15", "--lateral-acceleration", "0.4g"),
        ("--radius", "20", "--lateral-acceleration", "0.4g"),
        ("--steer", "3deg", "--lateral-acceleration", "0.4g"),
        ("--radius", "20", "--steer", "6deg"),
    ],
)
def test_every_pair_of_options_places_the_same_kind_of_turn(cli, placed) -> None:
    """Each pair through the CLI gives the turn the core gives for those values; the turn
    then placed by its own speed and radius is the same turn."""
    run = cli("turn", "reference", *placed, "-f", "json")
    assert run.exit_code == 0, run.stderr
    rows = json.loads(run.stdout)
    assert [list(r) for r in rows] == [COLUMNS, COLUMNS]
    kart = load_kart("reference").kart
    again = dynamics.turn(kart, speed=rows[0]["speed"], radius=rows[0]["radius"])
    for column in ("steer_angle", "lateral_acceleration", "sideslip", "locked_axle_moment"):
        assert rows[0][column] == pytest.approx(float(getattr(again, column)), rel=1e-12)


def test_a_turn_that_cannot_be_held_is_a_row_of_nulls_with_a_warning(cli) -> None:
    # above the oversteer kart's critical speed (36.4 m/s), and an ordinary vehicle's (29.9 m/s)
    run = cli("turn", "oversteer", "--speed", "20,33,40", "--radius", "50", "-f", "json")
    assert run.exit_code == 0
    rows = json.loads(run.stdout)
    by = {(r["model"], r["speed"]): r for r in rows}
    assert by["kart", 33.0]["steer_angle"] is not None
    for model, speed in (("ordinary", 33.0), ("kart", 40.0), ("ordinary", 40.0)):
        row = by[model, speed]
        assert row["radius"] == 50.0  # the values given stay
        assert all(row[c] is None for c in COLUMNS[4:]), (model, speed)
    assert run.stderr.splitlines()[:2] == [
        "kartcli: warning: oversteer (kart): 1 of 3 operating points have no steady turn that "
        "can be held (no real solution, or at or above the critical speed); their rows are empty",
        "kartcli: warning: oversteer (ordinary): 2 of 3 operating points have no steady turn "
        "that can be held (no real solution, or at or above the critical speed); their rows are "
        "empty",
    ]


def test_slip_angles_beyond_the_small_slip_range_are_warned_of_when_their_difference_is_not(
    cli,
) -> None:
    # soft tyres, G midway and no locked axle: α1 = α2 = m a_y / (2 C), 7.7 deg at 0.5 g
    soft = {
        "front_cornering_stiffness": "3000",
        "rear_cornering_stiffness": "3000",
        "rear_weight_fraction": "0.5",
        "rear_slip_stiffness": "0",
    }
    sets = [word for key, value in soft.items() for word in ("--set", f"{key}={value}")]
    run = cli("turn", "reference", *sets, "--radius", "20", "--lateral-acceleration", "0.5g")
    assert run.exit_code == 0
    kart = load_kart("reference", soft).kart
    turn = dynamics.turn(kart, radius=20.0, lateral_acceleration=0.5 * 9.80665)
    largest = math.degrees(max(abs(float(turn.front_slip_angle)), abs(float(turn.rear_slip_angle))))
    assert largest > 5 and abs(float(turn.front_slip_angle - turn.rear_slip_angle)) < 1e-12
    assert run.stderr.splitlines() == [
        f"kartcli: warning: a slip angle reaches {largest:.3g} deg, beyond the small-slip range "
        "of the linear model (|α1|, |α2| ≤ 5 deg)"
    ]


def test_a_radius_and_steer_that_need_an_imaginary_speed_are_nulls(cli) -> None:
    # less steer than the locked kart's low-speed l + KR needs, and it understeers: no speed
    run = cli("turn", "reference", "--radius", "10", "--steer", "8deg", "-f", "csv")
    _, rows = read_csv(run.stdout)
    assert rows[0]["speed"] == "" and rows[0]["steer_angle"] == repr(math.radians(8))
    assert rows[1]["speed"] != ""  # the ordinary vehicle (wheelbase l) can
    assert "reference (kart): 1 of 1 operating points have no steady turn" in run.stderr


def test_a_viscous_coupling_holds_a_radius_and_steer_at_two_speeds(cli) -> None:
    sets = ("--set", "differential=viscous", "--set", "differential_viscous_coefficient=12")
    run = cli("turn", "oversteer", *sets, "--radius", "20", "--steer", "3.21deg", "-f", "csv")
    assert run.exit_code == 0
    _, rows = read_csv(run.stdout)
    assert [r["model"] for r in rows] == ["kart", "kart", "ordinary"]
    slow, fast = (number(r["speed"]) for r in rows[:2])
    assert slow < fast
    kart = load_kart(
        "oversteer", {"differential": "viscous", "differential_viscous_coefficient": 12}
    )
    for u in (slow, fast):
        assert float(dynamics.turn(kart.kart, speed=u, radius=20.0).steer_angle) == pytest.approx(
            math.radians(3.21), rel=1e-12
        )
    assert "1 pairs of radius and steer angle are held at two speeds" in run.stderr


def test_an_open_differential_is_the_ordinary_vehicle_to_the_last_bit(cli) -> None:
    run = cli(
        "turn",
        "oversteer",
        "--set",
        "differential=open",
        "--speed",
        "5:30:5",
        "--steer",
        "-2deg,1deg,4deg",
        "-f",
        "csv",
    )
    _, rows = read_csv(run.stdout)
    karts, ordinary = rows[::2], rows[1::2]
    assert [r["model"] for r in karts] == ["kart"] * 18
    for kart, plain in zip(karts, ordinary, strict=True):
        assert {k: v for k, v in kart.items() if k != "model"} == {
            k: v for k, v in plain.items() if k != "model"
        }


def test_left_and_right_turns_mirror(cli) -> None:
    left = read_csv(
        cli("turn", "formula-clutch", "--speed", "25", "--radius", "80", "-f", "csv").stdout
    )[1]
    right = read_csv(
        cli("turn", "formula-clutch", "--speed", "25", "--radius", "-80", "-f", "csv").stdout
    )[1]
    for a, b in zip(left, right, strict=True):
        for column in ("steer_angle", "sideslip", "locked_axle_moment", "yaw_rate"):
            assert number(b[column]) == -number(a[column])
        for column in (
            "inner_rear_longitudinal_force",
            "outer_rear_longitudinal_force",
            "tractive_force",
            "axle_scrub_power",
        ):
            assert number(b[column]) == number(a[column])
        assert a["differential_state"] == b["differential_state"]


def test_the_table_is_in_engineering_units(cli) -> None:
    run = cli("turn", "formula-viscous", "--speed", "60km/h", "--radius", "25")
    assert run.exit_code == 0
    headers = table_headers(run.stdout)  # each column's short name over its unit
    for shown in (
        "speed km/h",
        "steer deg",
        "steering wheel angle deg",
        "a_y g",
        "yaw rate deg/s",
        "locked axle moment N m",
        "scrub power W",
    ):
        assert shown in headers
    kart = load_kart("formula-viscous").kart
    turn = dynamics.turn(kart, speed=60 / 3.6, radius=25.0)
    assert f"{math.degrees(turn.yaw_rate):.4g}" in run.stdout
    # beyond the linear range: 1.13 g
    assert "lateral acceleration up to 1.1 g is beyond the linear range" in run.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ("--speed", "15"),
            "turn needs exactly two of --speed, --radius, --steer, "
            "--lateral-acceleration; got --speed",
        ),
        (("--speed", "15", "--radius", "20", "--steer", "2deg"), "got --speed, --radius, --steer"),
        (("--speed", "0", "--radius", "20"), "--speed '0': every value must be greater than zero"),
        (("--speed", "10", "--radius", "0,20"), "--radius '0,20': a radius must not be zero"),
        (("--speed", "10", "--radius", "20kg"), "'kg' is a unit of mass, not of length"),
    ],
)
def test_bad_operating_points_exit_2(cli, args, message) -> None:
    run = cli("turn", "reference", *args)
    assert run.exit_code == 2
    assert run.stdout == ""
    assert message in run.stderr and len(run.stderr.splitlines()) == 1


def test_vectorised_rows_equal_single_turns(cli) -> None:
    together = read_csv(
        cli(
            "turn", "formula-clutch", "--speed", "10:50:10", "--steer", "1deg,5deg", "-f", "csv"
        ).stdout
    )[1]
    for row in together:
        alone = read_csv(
            cli(
                "turn",
                "formula-clutch",
                "--speed",
                row["speed"],
                "--steer",
                row["steer_angle"],
                "-f",
                "csv",
            ).stdout
        )[1]
        match = next(r for r in alone if r["model"] == row["model"])
        assert match == row
    assert np.isfinite([number(r["steer_angle"]) for r in together]).all()
