"""Messages of a second day of use (issue 24): numbers written with a decimal comma or
thousands separators, a misspelt config name, a kart file with several problems, whole
numbers written as floats, upper-case formats, and a bare target gradient in SI."""

from __future__ import annotations

from pathlib import Path

import pytest

from kartcli.inputs.units import STANDARD_GRAVITY
from tests.conftest import kart_yaml, read_csv

SHIPPED = (
    "formula-clutch, formula-viscous, lot-kart-2016, narrow-rear, oversteer, reference, "
    "seat-forward"
)
#: What a value written with a decimal comma or thousands separators is told.
SEPARATORS = "use a decimal point and no separators"
SLIP = "a slip stiffness (N, kN; a bare number is N)"


@pytest.mark.parametrize("written", ["11,000 N", "11 000 N", "11,000", "11_000N", "1,04"])
def test_separators_in_a_kart_file(cli, tmp_path: Path, written: str) -> None:
    kart = tmp_path / "kart.yaml"
    kart.write_text(kart_yaml(rear_slip_stiffness=written))
    run = cli("understeer", str(kart), "--speed", "15")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        f"kartcli: error: {kart}: rear_slip_stiffness: expected {SLIP}, got '{written}': "
        f"{SEPARATORS}\n"
    )


def test_a_decimal_comma_in_set_and_in_a_target(cli) -> None:
    run = cli("understeer", "reference", "--speed", "15", "--set", "wheelbase=1,04")
    assert run.stderr == (
        "kartcli: error: --set wheelbase: expected a length (m, mm, cm, km, in, ft; a bare "
        f"number is m), got '1,04': {SEPARATORS}\n"
    )
    run = cli(
        "target", "reference", "--figure", "understeer_gradient@u=15", "--value", "0,5deg/g",
        "--adjust", "rear_track",
    )  # fmt: skip
    assert run.exit_code == 2
    assert run.stderr.startswith("kartcli: error: --value 0,5deg/g: expected understeer_gradient")
    assert run.stderr.endswith(f", got '0,5deg/g': {SEPARATORS}\n")


@pytest.mark.parametrize("name", ["refrence", "Reference", "REFERENCE", "referenc"])
def test_a_misspelt_config_name_gets_did_you_mean(cli, name: str) -> None:
    run = cli("critical-speed", name)
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        f"kartcli: error: {name}: no such file, and no shipped config is called that; did you "
        f"mean 'reference'? (shipped: {SHIPPED})\n"
    )


def test_a_name_like_no_config_gets_the_list_only(cli) -> None:
    run = cli("critical-speed", "trolley")
    assert run.stderr == (
        "kartcli: error: trolley: no such file, and no shipped config is called that "
        f"(shipped: {SHIPPED})\n"
    )


def test_every_problem_of_a_kart_file_a_line_each(cli, tmp_path: Path) -> None:
    kart = tmp_path / "kart.yaml"
    kart.write_text(
        kart_yaml(drop=("yaw_inertia", "rear_track"), mass="-165 kg", front_track="wide")
        + "rear_trak: 1200 mm\n"
    )
    run = cli("understeer", str(kart), "--speed", "15")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr.splitlines() == [
        f"kartcli: error: {kart}: unknown key 'rear_trak' (did you mean 'rear_track'?)",
        f"kartcli: error: {kart}: front_track: expected a length (m, mm, cm, km, in, ft; a "
        "bare number is m), got 'wide'",
        f"kartcli: error: {kart}: missing keys 'yaw_inertia' (yaw moment of inertia about G, "
        "an inertia (kg m²; a bare number is kg m²)), 'rear_track' (rear track (t2), a length "
        "(m, mm, cm, km, in, ft; a bare number is m))",
        f"kartcli: error: {kart}: mass: must be greater than zero, got '-165 kg'",
    ]


def test_every_value_out_of_range_a_line_each(cli, tmp_path: Path) -> None:
    kart = tmp_path / "kart.yaml"
    kart.write_text(kart_yaml(mass="-165", yaw_inertia="0", front_cornering_stiffness="-1"))
    run = cli("understeer", str(kart), "--speed", "15")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr.splitlines() == [
        f"kartcli: error: {kart}: mass: must be greater than zero, got '-165'",
        f"kartcli: error: {kart}: yaw_inertia: must be greater than zero, got '0'",
        f"kartcli: error: {kart}: front_cornering_stiffness: must be greater than zero, got '-1'",
    ]


def test_a_value_that_cannot_be_read_is_not_also_missing(cli, tmp_path: Path) -> None:
    kart = tmp_path / "kart.yaml"
    kart.write_text(kart_yaml(mass="heavy", wheelbase="1045 kg"))
    run = cli("understeer", str(kart), "--speed", "15")
    assert run.exit_code == 2
    lines = [line.removeprefix(f"kartcli: error: {kart}: ") for line in run.stderr.splitlines()]
    assert [line.split(":")[0] for line in lines] == ["mass", "wheelbase"]


def test_samples_written_as_a_float(cli) -> None:
    base = ["montecarlo", "reference", "--tolerance", "mass=±5%", "--seed", "3", "-f", "csv"]
    as_int = cli(*base, "--samples", "2000")
    assert as_int.exit_code == 0, as_int.stderr
    assert cli(*base, "--samples", "2e3").stdout == as_int.stdout
    assert cli(*base, "--samples", "2.0e3").stdout == as_int.stdout
    assert cli(*base[:-2], "--seed", "3e0", "--samples", "2000", "-f", "csv").stdout == (
        as_int.stdout
    )
    refused = cli(*base, "--samples", "2.5")
    assert refused.exit_code == 2 and refused.stdout == ""
    assert "Invalid value for '--samples': '2.5' is not a whole number" in refused.stderr


def test_max_points_written_as_a_float(cli) -> None:
    run = cli("sweep", "reference", "--vary", "speed=1:20:1", "--max-points", "1e1")
    assert run.exit_code == 2
    assert run.stderr == (
        "kartcli: error: --vary speed '1:20:1': more than 10 points; at most 10 allowed (use a "
        "coarser step or raise --max-points)\n"
    )


@pytest.mark.parametrize(
    "args",
    [
        ["understeer", "reference", "--speed", "15"],
        ["sweep", "reference", "--vary", "speed=10,20"],
        ["diagram", "reference", "--speed", "10"],
        ["step-steer", "reference", "--speed", "15"],
        ["frequency-response", "reference", "--speed", "15"],
    ],
)
@pytest.mark.parametrize("spelling", ["CSV", "Csv", "JSON"])
def test_a_format_in_any_case(cli, args: list[str], spelling: str) -> None:
    run = cli(*args, "--format", spelling)
    assert run.exit_code == 0, run.stderr
    assert run.stdout == cli(*args, "--format", spelling.lower()).stdout


TARGET = ["target", "reference", "--figure", "understeer_gradient@u=15", "--adjust", "rear_track"]


def test_a_bare_gradient_target_is_warned_of(cli) -> None:
    run = cli(*TARGET, "--value", "0.5", "-f", "csv")
    # 0.5 rad/(m/s²) in deg/g: 0.5 × (180/π) × g
    in_deg_g = 0.5 * 180 / 3.141592653589793 * STANDARD_GRAVITY
    assert f"{in_deg_g:.1f}" == "280.9"
    assert run.stderr.splitlines()[0] == (
        "kartcli: warning: --value 0.5: read as 0.5 rad/(m/s²) = 280.9 deg/g, beyond any "
        "kart; did you mean '0.5deg/g'?"
    )
    strict = cli(*TARGET, "--value", "0.5", "--strict")
    assert strict.exit_code == 2 and strict.stdout == ""
    assert strict.stderr.startswith("kartcli: error: --strict: --value 0.5: read as")


@pytest.mark.parametrize("value", ["0.5deg/g", "0.002", "0.5 rad/(m/s²)"])
def test_a_plausible_or_unit_given_gradient_target_is_not(cli, value: str) -> None:
    run = cli(*TARGET, "--value", value, "-f", "csv", "--within", "0.3:4")
    assert "warning: --value" not in run.stderr


def test_a_bare_speed_target_is_warned_of_as_other_speeds(cli) -> None:
    run = cli(
        "target", "oversteer", "--figure", "critical_speed", "--value", "300",
        "--adjust", "rear_track", "-f", "csv",
    )  # fmt: skip
    assert run.stderr.splitlines()[0] == (
        "kartcli: warning: --value 300: 300 m/s (1080 km/h) is beyond any kart; did you mean "
        "'300km/h'?"
    )
    _header, rows = read_csv(cli(*TARGET, "--value", "1deg/g", "-f", "csv").stdout)
    assert rows  # a target in deg/g is solved without a warning
