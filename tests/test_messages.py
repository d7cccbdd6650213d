"""Clearer messages (issue 12): --check names every unstable config in the unit the
speeds were given in, a figure that needs a speed says so, a kind that ignores the
manoeuvre refuses it, and understeer has diagram's defaults."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from kartcli.inputs.karts import SHIPPED_DIR
from tests.conftest import number, read_csv


def _more_oversteer(tmp_path: Path) -> Path:
    path = tmp_path / "tail-heavy.yaml"
    path.write_text(
        (SHIPPED_DIR / "oversteer.yaml")
        .read_text()
        .replace("rear_weight_fraction: 63.16 %", "rear_weight_fraction: 66 %")
    )
    return path


def test_check_names_every_unstable_config_in_the_unit_given(cli, tmp_path: Path) -> None:
    tail_heavy = _more_oversteer(tmp_path)
    run = cli(
        "stability", "reference", "oversteer", str(tail_heavy),
        "--speed", "60:150:5km/h", "--check", "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 4
    assert run.stdout.startswith("config,")  # the data is still written
    assert run.stderr == (
        "kartcli: error: --check: the kart is unstable: oversteer at 135, 140, 145, 150 km/h; "
        "tail-heavy at 7 speeds from 120 km/h to 150 km/h\n"
    )


def test_check_in_si_when_the_speeds_were(cli) -> None:
    run = cli("stability", "oversteer", "--speed", "30,37.5,40", "--check", "-f", "csv")
    assert (
        run.stderr == "kartcli: error: --check: the kart is unstable: oversteer at 37.5, 40 m/s\n"
    )


@pytest.mark.parametrize("figure", ["yaw_rate_gain", "damping_ratio", "stable"])
def test_a_figure_of_each_speed_asks_for_speeds_not_a_manoeuvre(cli, figure: str) -> None:
    run = cli("sweep", "reference", "--figures", figure, "-m", "constant-radius")
    assert run.exit_code == 1 and run.stdout == ""
    assert run.stderr == (
        f"kartcli: error: --figures {figure}: needs speed; add --vary speed=..., "
        "e.g. --vary speed=5:40:5\n"
    )


@pytest.mark.parametrize("manoeuvre", ["constant-radius", "constant-steer"])
def test_gradient_against_speed_refuses_another_manoeuvre(cli, manoeuvre: str) -> None:
    run = cli("diagram", "reference", "--kind", "gradient-vs-speed", "-m", manoeuvre, "-f", "csv")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: --kind gradient-vs-speed is K of the constant-speed manoeuvre; "
        f"--manoeuvre {manoeuvre} does not apply\n"
    )
    said = cli("diagram", "reference", "--kind", "gradient-vs-speed", "-m", "constant-speed",
               "-f", "csv")  # fmt: skip
    assert said.exit_code == 0


@pytest.mark.parametrize(
    ("manoeuvre", "column", "expected"),
    [
        ("constant-speed", "speed", [8.0, 12.0, 16.0]),
        ("constant-radius", "radius", [10.0, 20.0, 40.0]),
        ("constant-steer", "steer_angle", [math.radians(d) for d in (1, 2, 3)]),
    ],
)
def test_understeer_has_the_defaults_diagram_has(cli, manoeuvre, column, expected) -> None:
    run = cli("understeer", "reference", "-m", manoeuvre, "-f", "csv")
    assert run.exit_code == 0, run.stderr
    held = list(dict.fromkeys(number(r[column]) for r in read_csv(run.stdout)[1]))
    assert held == pytest.approx(expected, rel=1e-15)
    diagram = read_csv(cli("diagram", "reference", "-m", manoeuvre, "-f", "csv").stdout)[1]
    assert list(dict.fromkeys(number(r["held_value"]) for r in diagram)) == held
    from kartcli.cli.options import HELD_DEFAULTS  # the one place both take them from

    assert set(HELD_DEFAULTS) == {"speed", "radius", "steer_angle"}


def test_only_a_command_with_max_points_is_told_to_raise_it(cli) -> None:
    run = cli("understeer", "reference", "--speed", "1:100000000:1")
    assert (run.exit_code, run.stdout) == (2, "")
    assert run.stderr == (
        "kartcli: error: --speed '1:100000000:1': more than 50,000,000 points; at most "
        "50,000,000 allowed (use a coarser step)\n"
    )
    run = cli("sweep", "reference", "--vary", "speed=1:100000000:1")
    assert run.exit_code == 2 and run.stderr.endswith(
        "(use a coarser step or raise --max-points)\n"
    )
