"""Steady turns at or above the critical speed: computed, written, and warned of.

oversteer: u_cr = 36.43 m/s for the kart and 29.94 m/s for the ordinary vehicle.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest

import kartcli

KART = (
    "kartcli: warning: oversteer (kart): points at or above the critical speed: {n} of {total} "
    "(from {lowest}); no steady turn can be held there, so the {figures} there describe turns "
    "that cannot be reached"
)


def warning(vehicle: str, n: int, total: int, lowest: str, figures: str) -> str:
    return KART.replace("(kart)", f"({vehicle})").format(
        n=n, total=total, lowest=lowest, figures=figures
    )


def test_understeer_warns_per_vehicle_and_still_writes_every_row(cli) -> None:
    run = cli("understeer", "oversteer", "--speed", "20,30,40", "-f", "csv")
    assert run.exit_code == 0
    assert len(run.stdout.splitlines()) == 1 + 6
    assert run.stderr.splitlines() == [
        warning("kart", 1, 3, "40 m/s, 144 km/h", "understeer gradients"),
        warning("ordinary", 2, 3, "30 m/s, 108 km/h", "understeer gradients"),
    ]


def test_exactly_at_the_critical_speed_is_unreachable(cli) -> None:
    u_cr = kartcli.load("oversteer").critical_speed()
    run = cli("understeer", "oversteer", "--speed", repr(u_cr), "-f", "json")
    assert run.exit_code == 0
    assert run.stderr.splitlines()[0] == warning(
        "kart", 1, 1, f"{u_cr:.4g} m/s, {u_cr * 3.6:.4g} km/h", "understeer gradients"
    )


@pytest.mark.parametrize("manoeuvre", ["constant-radius", "constant-steer"])
def test_understeer_without_a_speed_has_nothing_to_warn_of(cli, manoeuvre: str) -> None:
    held = ("--radius", "20") if manoeuvre == "constant-radius" else ("--steer", "0.02")
    run = cli("understeer", "oversteer", "-m", manoeuvre, *held, "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""


def test_below_the_critical_speeds_there_is_no_warning(cli) -> None:
    run = cli("understeer", "oversteer", "--speed", "10,29", "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""


@pytest.mark.parametrize("fmt", ["table", "csv", "json"])
def test_sweep_warns_for_figures_of_the_steady_turn_only(cli, fmt: str) -> None:
    steady = cli(
        "sweep", "oversteer", "--vary", "speed=30:40:5", "--figures", "yaw_rate_gain", "-f", fmt
    )
    assert steady.exit_code == 0
    assert steady.stderr.splitlines() == [
        warning("kart", 1, 3, "40 m/s, 144 km/h", "values of yaw_rate_gain"),
        warning("ordinary", 3, 3, "30 m/s, 108 km/h", "values of yaw_rate_gain"),
    ]
    # modes above the critical speed say that it is unstable: nothing unreachable
    modes = cli(
        "sweep", "oversteer", "--vary", "speed=30:40:5", "--figures", "damping_ratio", "-f", fmt
    )
    assert modes.exit_code == 0 and modes.stderr == ""


def test_sweep_counts_points_against_each_points_own_critical_speed(cli) -> None:
    # a wider rear track raises u_cr: at 36.6 m/s only the narrow kart is beyond it
    run = cli(
        "sweep",
        "oversteer",
        "--vary",
        "rear_track=1.2,1.3",
        "--vary",
        "speed=36.6",
        "--figures",
        "understeer_gradient",
        "--model",
        "kart",
        "-f",
        "csv",
    )
    assert run.exit_code == 0
    assert run.stderr.splitlines() == [
        warning("kart", 1, 2, "36.6 m/s, 131.8 km/h", "values of understeer_gradient")
    ]


def test_constant_radius_diagram_warns_where_the_line_passes_the_critical_speed(cli) -> None:
    # at R = 300 m, 0.5 g needs u = 38.4 m/s, beyond both vehicles' critical speeds
    run = cli("diagram", "oversteer", "-m", "constant-radius", "--radius", "300", "-f", "csv")
    assert run.exit_code == 0
    lines = run.stderr.splitlines()
    assert [line.partition(": points")[0] for line in lines] == [
        "kartcli: warning: oversteer (kart)",
        "kartcli: warning: oversteer (ordinary)",
    ]
    assert all(
        line.endswith("the handling-line points there describe turns that cannot be reached")
        for line in lines
    )


def test_compare_warns_for_its_figures_at_a_speed(cli) -> None:
    run = cli("compare", "reference", "oversteer", "--speed", "15,40", "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr.splitlines() == [
        "kartcli: warning: oversteer: points at or above the critical speed: 1 of 2 (from 40 "
        "m/s, 144 km/h); no steady turn can be held there, so the understeer gradients and "
        "yaw-rate gains there describe turns that cannot be reached"
    ]


def test_the_library_issues_the_same_warning() -> None:
    with pytest.warns(kartcli.ModelWarning) as caught:
        kartcli.sweep(["oversteer"], vary={"speed": [30.0, 40.0]}, figures=["yaw_rate_gain"])
    assert [str(w.message) for w in caught] == [
        warning("kart", 1, 2, "40 m/s, 144 km/h", "values of yaw_rate_gain").removeprefix(
            "kartcli: warning: "
        ),
        warning("ordinary", 2, 2, "30 m/s, 108 km/h", "values of yaw_rate_gain").removeprefix(
            "kartcli: warning: "
        ),
    ]


@pytest.mark.parametrize("kind", ["UnreachableTurns", "NoSteadyState"])
def test_a_kart_of_arrays_at_one_speed_is_counted_element_by_element(kind: str) -> None:
    # rear tracks of the oversteer kart whose critical speeds lie either side of 34 m/s
    import numpy as np

    from kartcli import dynamics
    from kartcli.analysis import validity
    from kartcli.inputs.karts import kart_of, load_kart

    config = load_kart("oversteer")
    values: dict[str, Any] = {**config.values, "rear_track": np.array([0.9, 1.2, 1.5])}
    kart, _ = kart_of(values, config.tyres)
    beyond = np.asarray(dynamics.critical_speed(kart)) <= 34.0
    assert beyond.tolist() == [True, False, False]
    tally = getattr(validity, kind)("figures")
    tally.add("oversteer", kart, 34.0)
    tally.add("oversteer", kart, np.array([20.0, 40.0, 20.0]))
    (line,) = tally.warnings()
    assert line.startswith("oversteer: ") and "2 of 6" in line and "from 34 m/s, 122.4 km/h" in line


@pytest.mark.parametrize(
    ("call", "said"),
    [
        (lambda k: k.yaw_rate_gain(40.0), "yaw-rate gains"),
        (lambda k: k.lateral_acceleration_gain([20.0, 40.0]), "lateral-acceleration gains"),
        (lambda k: k.understeer_gradient("constant-speed", speed=40.0), "understeer gradients"),
        # u = √(a_y R) = √(4 × 400) = 40 m/s
        (
            lambda k: k.understeer_gradient(
                "constant-radius", radius=400.0, lateral_acceleration=4.0
            ),
            "understeer gradients",
        ),
        (lambda k: k.figure("yaw_rate_gain", speed=40.0), "values of yaw_rate_gain"),
        (
            lambda k: k.figure(
                "understeer_gradient", "constant-radius", radius=400.0, lateral_acceleration=4.0
            ),
            "values of understeer_gradient",
        ),
    ],
    ids=[
        "yaw-rate",
        "lateral-acceleration",
        "constant-speed",
        "constant-radius",
        "figure",
        "figure-constant-radius",
    ],
)
def test_the_figures_of_a_library_kart_warn_beyond_the_critical_speed(call, said) -> None:
    kart = kartcli.load("oversteer")
    with pytest.warns(kartcli.ModelWarning) as caught:
        call(kart)
    assert [str(w.message) for w in caught] == [
        "oversteer: points at or above the critical speed: 1 of "
        f"{2 if 'lateral-acceleration' in said else 1} (from 40 m/s, 144 km/h); no steady "
        f"turn can be held there, so the {said} there describe turns that cannot be reached"
    ]
    assert caught[0].filename == __file__  # pointing at the caller, not into kartcli


def test_the_figures_of_a_library_kart_are_quiet_inside_the_linear_range() -> None:
    kart = kartcli.load("oversteer")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        kart.yaw_rate_gain(np.array([10.0, 30.0]))
        # a scalar speed with an array of radii broadcasts as the figure does
        viscous = kartcli.load("formula-viscous")
        K = viscous.understeer_gradient("constant-speed", 20.0, radius=np.array([10.0, 20.0]))
        assert np.shape(K) == (2,)
        kart.understeer_gradient("constant-steer", steer_angle=np.array([0.05, np.inf]))
        kart.understeer_gradient("constant-steer", steer_angle=0.05)
        kart.figure("understeer_gradient", speed=20.0)


def test_a_library_kart_warns_of_steer_and_lateral_acceleration_beyond_the_linear_range() -> None:
    kart = kartcli.load("reference")
    with pytest.warns(kartcli.ModelWarning) as caught:
        kart.understeer_gradient("constant-steer", steer_angle=0.5)
        kart.figure("understeer_gradient", "constant-radius", radius=10.0, lateral_acceleration=9.0)
    assert [str(w.message) for w in caught] == [
        "a steer angle of 28.6 deg is beyond the small-angle range of the linear model "
        "(|δ| ≤ 10 deg)",
        "lateral acceleration up to 0.92 g is beyond the linear range of the model (≤ 0.6 g)",
    ]


def test_the_rounded_critical_speed_itself_is_beyond_whatever_the_sign_of_det_a() -> None:
    # at the float u_cr, det A rounds positive about as often as negative
    from kartcli import dynamics
    from kartcli.inputs.karts import load_kart

    positive = 0
    for rear_track in np.linspace(1.0, 1.3, 31):
        for mass in (150.0, 165.0, 180.0):
            kart = load_kart("oversteer", {"rear_track": rear_track, "mass": mass}).kart
            u_cr = float(dynamics.critical_speed(kart))
            positive += bool(dynamics.determinant(kart, u_cr) > 0)
            assert not dynamics.steady_state_exists(kart, u_cr)
            assert dynamics.steady_state_exists(kart, np.nextafter(u_cr, 0) * (1 - 1e-12))
    assert positive > 0  # the case the sign alone gets wrong is among them
