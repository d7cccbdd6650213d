"""Numeric corners through the whole tool: neutral karts, no locked axle, extreme
magnitudes, speeds either side of the critical speed."""

from __future__ import annotations

import json

import numpy as np
import pytest

from kartcli import dynamics
from kartcli.inputs.karts import kart_from_keys, load_kart
from tests.conftest import number, read_csv


@pytest.mark.parametrize("zeroed", ["rear_slip_stiffness=0", "rear_track=0", "differential=open"])
@pytest.mark.parametrize(
    "command",
    [
        ("understeer", "oversteer", "--speed", "5:40:5"),
        ("understeer", "oversteer", "-m", "constant-steer", "--steer", "1deg,3deg"),
        ("understeer", "oversteer", "-m", "constant-radius", "--radius", "15,60"),
        ("understeer", "formula-clutch", "--speed", "20,40", "--lateral-acceleration", "2,6"),
        ("critical-speed", "oversteer"),
        ("critical-speed", "formula-viscous"),
        ("stability", "oversteer", "--speed", "5:60:5"),
        ("turn", "oversteer", "--speed", "5:40:5", "--radius", "-30,20,200"),
        ("turn", "formula-viscous", "--radius", "25,300", "--steer", "3deg,7deg"),
        ("diagram", "oversteer", "-m", "constant-steer", "--steer", "1deg,3deg"),
        ("diagram", "formula-clutch", "--kind", "gradient-vs-speed", "--lateral-acceleration", "3"),
        ("sweep", "formula-viscous", "--vary", "speed=5:60:5", "--vary", "radius=20,200"),
    ],
)
def test_without_the_locked_axle_kart_rows_equal_ordinary_rows(cli, command, zeroed) -> None:
    run = cli(*command, "--set", zeroed, "-f", "csv")
    assert run.exit_code == 0
    _, rows = read_csv(run.stdout)
    karts = [r for r in rows if r["model"] == "kart"]
    ordinary = [r for r in rows if r["model"] == "ordinary"]
    assert len(karts) == len(ordinary) > 0
    # what the differential is, not what it does: the same only for an open one
    about = {"model", "differential_state", "locking_factor", "lock_radius"}
    for kart, plain in zip(karts, ordinary, strict=True):
        assert {k: v for k, v in kart.items() if k not in about} == {
            k: v for k, v in plain.items() if k not in about
        }
        if zeroed == "differential=open":
            assert kart == {**plain, "model": "kart"}


def test_exactly_neutral_kart_through_the_cli(cli, tmp_path) -> None:
    path = tmp_path / "neutral.yaml"
    path.write_text(
        "mass: 160\nyaw_inertia: 24\nwheelbase: 1.04\ncg_to_front_axle: 0.64\n"
        "rear_track: 1.2\nfront_cornering_stiffness: 30000\n"
        "rear_cornering_stiffness: 48000\nrear_slip_stiffness: 20000\n"
    )
    _, rows = read_csv(
        cli("understeer", str(path), "-m", "constant-radius", "--radius", "20", "-f", "csv").stdout
    )
    assert [r["behaviour"] for r in rows] == ["neutral", "neutral"]
    assert {number(r["understeer_gradient"]) for r in rows} == {0.0}
    speeds = json.loads(cli("critical-speed", str(path), "-f", "json").stdout)
    assert all(v is None for r in speeds for k, v in r.items() if k.endswith("_speed"))


def test_either_side_of_the_critical_speed(cli) -> None:
    u_cr = float(dynamics.critical_speed(load_kart("oversteer").kart))
    below, above = u_cr * (1 - 1e-9), u_cr * (1 + 1e-9)
    _, rows = read_csv(
        cli("stability", "oversteer", "--speed", f"{below!r},{above!r}", "-f", "csv").stdout
    )
    kart = [r for r in rows if r["model"] == "kart"]
    assert [r["stable"] for r in kart] == ["true", "false"]
    assert number(kart[0]["determinant"]) > 0 > number(kart[1]["determinant"])
    assert kart[0]["natural_frequency"] != "" and kart[1]["natural_frequency"] == ""
    assert number(kart[1]["eigenvalue_1_re"]) > 0 > number(kart[0]["eigenvalue_1_re"])


@pytest.mark.parametrize(
    "override",
    [
        "mass=1e-200",
        "mass=1e200",
        "yaw_inertia=1e-250",
        "front_cornering_stiffness=1e300",
        "rear_cornering_stiffness=1e-300",
        "rear_slip_stiffness=1e305",
        "wheelbase=1e150",
    ],
)
def test_extreme_magnitudes_give_finite_numbers_or_none_and_no_noise(cli, override) -> None:
    for command in (
        ("stability", "oversteer", "--speed", "1,30,90"),
        ("critical-speed", "oversteer"),
        ("understeer", "oversteer", "--speed", "1,30"),
    ):
        key = override.split("=")[0]
        extra = ("--set", "cg_to_front_axle=0.6e150") if key == "wheelbase" else ()
        run = cli(*command, "--set", override, *extra, "-f", "json")
        assert run.exit_code == 0, run.stderr
        # the implausible values are warned of, and steady turns beyond the critical
        # speed; nothing else (no numpy noise)
        keys = [key, "cg_to_front_axle"] if extra else [key]
        lines = run.stderr.splitlines()
        outside, beyond = lines[: len(keys)], lines[len(keys) :]
        for line, given in zip(outside, keys, strict=True):
            assert line.startswith(f"kartcli: warning: --set {given}: ") and " is outside " in line
        assert all(": points at or above the critical speed: " in b for b in beyond)
        assert not beyond or command[0] == "understeer"
        json.loads(run.stdout, parse_constant=_refuse)


def _refuse(constant: str) -> float:
    raise AssertionError(constant)


def test_modes_of_an_extreme_kart_match_numpy() -> None:
    kart = kart_from_keys(
        mass=1e-200,
        yaw_inertia=25.0,
        wheelbase=1.0,
        cg_to_front_axle=0.6,
        rear_track=1.2,
        front_cornering_stiffness=3e4,
        rear_cornering_stiffness=3e4,
        rear_slip_stiffness=2e4,
    )
    modes = dynamics.modes(kart, 20.0)
    A = dynamics.state_matrix(kart, 20.0) / 1e200  # scale so numpy's solver stays finite
    expected = sorted(np.linalg.eigvals(A) * 1e200, key=lambda z: -z.real)
    np.testing.assert_allclose(
        [complex(modes.eigenvalue_1), complex(modes.eigenvalue_2)], expected, rtol=1e-6
    )


def test_sweep_of_an_overflowing_kart_writes_no_inf(cli) -> None:
    """Found by fuzzing: a denormal mass overflows the state matrix to inf."""
    run = cli(
        "sweep",
        "oversteer",
        "--vary",
        "mass=2.2250738585e-313:1.0:1.0",
        "--vary",
        "speed=10,40",
        "-f",
        "csv",
    )
    assert run.exit_code == 0
    _, rows = read_csv(run.stdout)
    cells = [c.lower() for row in rows for c in row.values()]
    assert not any(c.lstrip("+-") in ("inf", "nan") for c in cells)
    assert rows[0]["determinant"] == ""
