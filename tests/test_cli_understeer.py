"""`kartcli understeer`: columns, values against the core, units, errors."""

from __future__ import annotations

import json
import math

import pytest

from kartcli import dynamics
from kartcli.inputs.karts import load_kart
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import number, read_csv, table_headers

COLUMNS = [
    "config",
    "model",
    "manoeuvre",
    "speed",
    "radius",
    "steer_angle",
    "lateral_acceleration",
    "understeer_gradient",
    "intercept",
    "behaviour",
    "steering_wheel_angle_gradient",
    "sideslip_gradient",
    "locked_axle_coefficient",
    "neutral_steer_speed",
]


def test_constant_speed_csv_matches_the_core_exactly(cli) -> None:
    run = cli("understeer", "oversteer", "--speed", "10,20.743872423973475,30", "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr == (
        "kartcli: warning: oversteer (ordinary): points at or above the critical speed: 1 of 3 "
        "(from 30 m/s, 108 km/h); no steady turn can be held there, so the understeer "
        "gradients there describe turns that cannot be reached\n"
    )
    header, rows = read_csv(run.stdout)
    assert header == COLUMNS
    kart = load_kart("oversteer").kart
    assert [(r["model"], number(r["speed"])) for r in rows] == [
        ("kart", 10.0),
        ("ordinary", 10.0),
        ("kart", 20.743872423973475),
        ("ordinary", 20.743872423973475),
        ("kart", 30.0),
        ("ordinary", 30.0),
    ]
    for row in rows:
        vehicle = kart if row["model"] == "kart" else kart.ordinary()
        u = number(row["speed"])
        assert number(row["understeer_gradient"]) == dynamics.understeer_gradient(
            vehicle, Manoeuvre.CONSTANT_SPEED, speed=u
        )
        assert number(row["intercept"]) == 0.0
        assert row["radius"] == row["steer_angle"] == ""
        assert number(row["locked_axle_coefficient"]) == dynamics.locked_axle_coefficient(vehicle)
    assert [r["behaviour"] for r in rows] == [
        "understeer",
        "oversteer",
        "neutral",
        "oversteer",
        "oversteer",
        "oversteer",
    ]
    assert number(rows[0]["neutral_steer_speed"]) == dynamics.neutral_steer_speed(kart)
    assert rows[1]["neutral_steer_speed"] == ""


def test_constant_radius_intercept_is_KR_over_R(cli) -> None:
    run = cli("understeer", "reference", "-m", "constant-radius", "--radius", "10,40", "-f", "csv")
    _, rows = read_csv(run.stdout)
    kart = load_kart("reference").kart
    KR = dynamics.locked_axle_coefficient(kart)
    assert [number(r["intercept"]) for r in rows] == [KR / 10, 0.0, KR / 40, 0.0]
    K0 = dynamics.understeer_gradient_ordinary(kart)
    assert {number(r["understeer_gradient"]) for r in rows} == {K0}
    assert {r["speed"] for r in rows} == {""}


def test_constant_steer_takes_degrees_and_radians(cli) -> None:
    degrees = cli("understeer", "reference", "-m", "constant-steer", "--steer", "2deg", "-f", "csv")
    radians = cli(
        "understeer",
        "reference",
        "-m",
        "constant-steer",
        "--steer",
        repr(math.radians(2)),
        "-f",
        "csv",
    )
    assert degrees.stdout == radians.stdout
    _, rows = read_csv(degrees.stdout)
    kart = load_kart("reference").kart
    KR = dynamics.locked_axle_coefficient(kart)
    assert number(rows[0]["steer_angle"]) == math.radians(2)
    assert number(rows[0]["intercept"]) == KR * math.radians(2) / (KR + kart.l)
    assert number(rows[0]["understeer_gradient"]) == dynamics.understeer_gradient(
        kart, Manoeuvre.CONSTANT_STEER
    )


def test_speed_units_and_shared_unit(cli) -> None:
    kmh = cli("understeer", "reference", "--speed", "36,72 km/h", "-f", "csv")
    si = cli("understeer", "reference", "--speed", "10,20", "-f", "csv")
    assert kmh.stdout == si.stdout


def test_json_has_the_csv_columns_and_nulls(cli) -> None:
    run = cli("understeer", "reference", "--speed", "15", "-f", "json")
    rows = json.loads(run.stdout)
    assert [list(r) for r in rows] == [COLUMNS, COLUMNS]
    assert rows[0]["radius"] is None and rows[0]["neutral_steer_speed"] is None
    assert rows[0]["behaviour"] == "understeer"


def test_table_shows_engineering_units(cli) -> None:
    run = cli("understeer", "reference", "--speed", "15")
    assert run.exit_code == 0
    headers = table_headers(run.stdout)
    for head in ("speed km/h", "K deg/g", "intercept deg", "KR mm"):
        assert head in headers
    K = dynamics.understeer_gradient(
        load_kart("reference").kart, Manoeuvre.CONSTANT_SPEED, speed=15
    )
    assert f"{K * 180 / math.pi * 9.80665:.4g}" in run.stdout
    assert " 54 " in run.stdout  # 15 m/s


def test_set_overrides_one_key(cli) -> None:
    run = cli("understeer", "reference", "--speed", "15", "--set", "rear_track=0", "-f", "csv")
    _, rows = read_csv(run.stdout)
    assert rows[0]["understeer_gradient"] == rows[1]["understeer_gradient"]
    assert number(rows[0]["locked_axle_coefficient"]) == 0.0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--speed", "0"], "--speed '0': every value must be greater than zero"),
        (["--speed", "-5"], "--speed '-5': every value must be greater than zero"),
        (["--radius", "10"], "--radius does not apply to --manoeuvre constant-speed"),
        (["--speed", "15kg"], "--speed: 'kg' is a unit of mass, not of speed"),
        (
            ["--speed", "fast"],
            "--speed: expected a speed (m/s, km/h, mph; a bare number is m/s), got 'fast'",
        ),
        (["-m", "sideways", "--speed", "1"], "Invalid value for '--manoeuvre' / '-m'"),
    ],
)
def test_bad_arguments(cli, args: list[str], message: str) -> None:
    run = cli("understeer", "reference", *args)
    assert run.exit_code == 2
    assert run.stdout == ""
    assert message in run.stderr
    assert len(run.stderr.splitlines()) == 1


def test_beyond_the_small_angle_range_warns_on_stderr(cli) -> None:
    small = cli("understeer", "reference", "-m", "constant-radius", "--radius", "20", "-f", "csv")
    assert small.exit_code == 0 and small.stderr == ""
    tight = cli("understeer", "reference", "-m", "constant-radius", "--radius", "3,20", "-f", "csv")
    assert tight.exit_code == 0
    assert tight.stderr == (
        "kartcli: warning: α1 − α2 reaches 10.1 deg, beyond the small-slip range of the "
        "linear model (|α1 − α2| ≤ 5 deg)\n"
    )
    assert len(read_csv(tight.stdout)[1]) == 4  # the data is still all there
    steer = cli("understeer", "reference", "-m", "constant-steer", "--steer", "12deg")
    assert steer.stderr.startswith("kartcli: warning: a steer angle of 12 deg is beyond")


def test_iso_gradients_of_a_locked_kart_against_the_steady_state_gains(cli) -> None:
    """dδ/da_y at constant speed is 1/(a_y/δ); dβ/da_y is (β/δ)/(a_y/δ) with β/δ of
    docs/model.md ("Sideslip"); at constant radius ratio × K0 and −m a/(l C2)."""
    run = cli(
        "understeer", "oversteer", "--set", "steering_ratio=12:1", "--speed", "8,15,25", "-f", "csv"
    )
    _, rows = read_csv(run.stdout)
    kart = load_kart("oversteer", {"steering_ratio": 12}).kart
    for row in (r for r in rows if r["model"] == "kart"):
        u = number(row["speed"])
        gain = dynamics.lateral_acceleration_gain(kart, u)
        assert number(row["steering_wheel_angle_gradient"]) == pytest.approx(12 / gain, rel=1e-13)
        l, a, b, m, C2 = kart.l, kart.a, kart.b, kart.m, kart.C2  # noqa: E741
        beta_over_delta = (b + kart.Cx2 * kart.t2**2 / (4 * l * C2) - m * a * u**2 / (l * C2)) / (
            l
            + dynamics.locked_axle_coefficient(kart)
            + dynamics.understeer_gradient_ordinary(kart) * u**2
        )
        assert number(row["sideslip_gradient"]) == pytest.approx(beta_over_delta / gain, rel=1e-12)
    radius = cli(
        "understeer",
        "oversteer",
        "--set",
        "steering_ratio=12",
        "-m",
        "constant-radius",
        "--radius",
        "20",
        "-f",
        "csv",
    )
    _, rows = read_csv(radius.stdout)
    K0 = dynamics.understeer_gradient_ordinary(kart)
    assert {number(r["steering_wheel_angle_gradient"]) for r in rows} == {12 * K0}
    assert {number(r["sideslip_gradient"]) for r in rows} == {-kart.m * kart.a / (kart.l * kart.C2)}
    steer = cli(
        "understeer",
        "oversteer",
        "--set",
        "steering_ratio=12",
        "-m",
        "constant-steer",
        "--steer",
        "2deg",
        "-f",
        "csv",
    )
    _, rows = read_csv(steer.stdout)
    assert {number(r["steering_wheel_angle_gradient"]) for r in rows} == {0.0}


def test_without_a_steering_ratio_there_is_no_steering_wheel_angle_gradient(cli) -> None:
    _, rows = read_csv(cli("understeer", "reference", "--speed", "15", "-f", "csv").stdout)
    assert {r["steering_wheel_angle_gradient"] for r in rows} == {""}
    assert all(r["sideslip_gradient"] != "" for r in rows)


def test_a_curved_line_asks_for_its_point(cli) -> None:
    run = cli("understeer", "formula-viscous", "-m", "constant-radius", "--radius", "25")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: formula-viscous: the understeer gradient of constant-radius with a "
        "viscous differential needs speed or lateral_acceleration; give --lateral-acceleration\n"
    )
    run = cli("understeer", "formula-clutch", "--speed", "20")
    assert run.exit_code == 2 and "give --lateral-acceleration" in run.stderr
    # a clutch's constant-radius line has the slope K0 on either side of R_lock
    run = cli(
        "understeer", "formula-clutch", "-m", "constant-radius", "--radius", "25", "-f", "csv"
    )
    assert run.exit_code == 0


def test_the_point_places_speed_radius_and_steer_and_the_local_slope(cli) -> None:
    run = cli(
        "understeer",
        "formula-viscous",
        "-m",
        "constant-radius",
        "--radius",
        "25",
        "--lateral-acceleration",
        "0.3g,0.5g",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    kart = load_kart("formula-viscous").kart
    for row in (r for r in rows if r["model"] == "kart"):
        a_y = number(row["lateral_acceleration"])
        assert number(row["speed"]) == pytest.approx(math.sqrt(a_y * 25), rel=1e-15)
        turn = dynamics.turn(kart, radius=25.0, lateral_acceleration=a_y)
        assert number(row["steer_angle"]) == turn.steer_angle
        # K is the local slope: K0 + KR λ′(u)/(2u), larger than K0
        assert number(row["understeer_gradient"]) > dynamics.understeer_gradient_ordinary(kart)
    # a clutch at constant speed: the locked slope below u²/R_lock, K0 above
    run = cli(
        "understeer",
        "formula-clutch",
        "--speed",
        "20",
        "--lateral-acceleration",
        "3,4",
        "-f",
        "csv",
    )
    _, rows = read_csv(run.stdout)
    clutch = load_kart("formula-clutch").kart
    locked, slipping = (number(r["understeer_gradient"]) for r in rows if r["model"] == "kart")
    assert 20**2 / 4 < dynamics.lock_radius(clutch) < 20**2 / 3
    assert slipping == dynamics.understeer_gradient_ordinary(clutch)
    assert locked == pytest.approx(
        dynamics.understeer_gradient(
            dynamics.linearised(clutch), Manoeuvre.CONSTANT_SPEED, speed=20.0
        ),
        rel=1e-14,
    )


@pytest.mark.parametrize("speed", ["1e308", "1.7976931348623157e308", "1e-320", "5e-324"])
def test_extreme_speeds_give_numbers_or_missing_values(cli, speed: str) -> None:
    """u² overflows or 1/u² does: K = K0 + KR/u² is K0 at the top (KR/u² underflows to 0)
    and does not exist at the bottom, nor then does its sign."""
    run = cli("understeer", "reference", "--speed", speed, "-f", "json")
    assert run.exit_code == 0 and run.stderr == ""
    rows = json.loads(run.stdout)
    kart = load_kart("reference").kart
    K0 = dynamics.understeer_gradient_ordinary(kart)
    for row in rows:
        assert all(v is None or isinstance(v, str) or math.isfinite(v) for v in row.values())
        if float(speed) > 1:
            assert (row["understeer_gradient"], row["behaviour"]) == (K0, "understeer")
        else:
            assert row["understeer_gradient"] is None and row["behaviour"] is None


def test_rows_run_over_held_values_then_lateral_accelerations_then_models(cli) -> None:
    """Each vehicle's rows are one array evaluation; they come out in the order of the
    loops they replace, every row equal to the core at its own point."""
    run = cli(
        "understeer",
        "formula-viscous",
        "-m",
        "constant-radius",
        "--radius",
        "20,40",
        "--lateral-acceleration",
        "2,4,6",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    expected = [(R, a_y, m) for R in (20, 40) for a_y in (2, 4, 6) for m in ("kart", "ordinary")]
    assert [
        (number(r["radius"]), number(r["lateral_acceleration"]), r["model"]) for r in rows
    ] == expected
    kart = load_kart("formula-viscous").kart
    for row in rows:
        vehicle = kart if row["model"] == "kart" else kart.ordinary()
        R, a_y = number(row["radius"]), number(row["lateral_acceleration"])
        constant_radius = Manoeuvre.CONSTANT_RADIUS
        assert number(row["understeer_gradient"]) == dynamics.understeer_gradient(
            vehicle, constant_radius, radius=R, lateral_acceleration=a_y
        )
        assert number(row["intercept"]) == dynamics.handling_line_intercept(
            vehicle, constant_radius, radius=R, lateral_acceleration=a_y
        )
        assert (
            number(row["speed"]) == dynamics.turn(vehicle, radius=R, lateral_acceleration=a_y).speed
        )


def test_behaviour_from_the_sign_of_the_gradient() -> None:
    from kartcli.cli.commands.understeer import behaviour

    named = behaviour([2e-3, -2e-3, 0.0, 1e-15, math.nan, math.inf, -math.inf], [1e-3] * 7).tolist()
    assert named == ["understeer", "oversteer", "neutral", "neutral", None, None, None]
