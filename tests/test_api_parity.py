"""The Python API at parity with the command line: the transient responses, target,
montecarlo, sensitivity and check give the rows of the command's JSON output, exactly;
values may be text with units; messages name the Python arguments, never an option."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import kartcli


def cli_rows(cli, *args: str, exit_code: int = 0) -> list[dict[str, Any]]:
    """The JSON rows of a command run in the test's ``cli`` fixture."""
    run = cli(*args, "-f", "json")
    assert run.exit_code == exit_code, run.stderr
    rows: list[dict[str, Any]] = json.loads(run.stdout)
    return rows


def api_rows(frame: Any) -> list[dict[str, Any]]:
    """A frame's rows as JSON reads them back: JSON writes every float to the last bit."""
    rows: list[dict[str, Any]] = json.loads(json.dumps(frame.to_dicts()))
    return rows


def test_step_steer_metrics_equal_the_command(cli) -> None:
    frame = kartcli.load("oversteer").step_steer("40,80km/h", steer_angle="0.3deg", ramp_time=0.2)
    command = cli_rows(
        cli, "step-steer", "oversteer", "--speed", "40,80km/h", "--steer", "0.3deg",
        "--ramp-time", "0.2s",
    )  # fmt: skip
    assert len(command) == 4
    assert api_rows(frame) == command
    assert frame.columns == list(command[0])


def test_step_steer_at_a_lateral_acceleration_equals_the_command(cli) -> None:
    # formula-clutch at 150 km/h is beyond no critical speed; the default level is 4 m/s²
    frame = kartcli.load("formula-clutch").step_steer([20.0, 150 / 3.6])
    command = cli_rows(cli, "step-steer", "formula-clutch", "--speed", "20,41.666666666666664")
    assert api_rows(frame) == command


def test_step_steer_histories_equal_the_command(cli) -> None:
    kart = kartcli.load("reference")
    frame = kart.step_steer(15.0, history=True, duration="2 s", time_step=0.01)
    command = cli_rows(
        cli, "step-steer", "reference", "--speed", "15", "--history", "--duration", "2s",
        "--time-step", "10ms",
    )  # fmt: skip
    # two models, 201 times from 0 to 2 s
    assert frame.height == len(command) == 402
    assert api_rows(frame) == command


def test_frequency_response_metrics_and_bode_points_equal_the_command(cli) -> None:
    kart = kartcli.load("formula-viscous")
    metrics = cli_rows(cli, "frequency-response", "formula-viscous", "--speed", "60,120km/h")
    assert api_rows(kart.frequency_response("60,120 km/h")) == metrics
    bode = cli_rows(
        cli, "frequency-response", "formula-viscous", "--speed", "90km/h", "--history",
        "--frequency", "0.5,1,2",
    )  # fmt: skip
    frame = kart.frequency_response("90 km/h", history=True, frequency=[0.5, 1.0, 2.0])
    assert frame.height == len(bode) == 6
    assert api_rows(frame) == bode
    # the default frequencies are those of the command: 0.05 to 10 Hz in steps of 0.05
    assert kart.frequency_response(25.0, history=True).height == 2 * 200


def test_target_equals_the_command(cli) -> None:
    frame = kartcli.target(
        "reference",
        "understeer_gradient@u=90km/h",
        "0.5 deg/g",
        "rear_track",
        within=(1.0, "1.4 m"),
    )
    command = cli_rows(
        cli, "target", "reference", "--figure", "understeer_gradient@u=90km/h", "--value",
        "0.5deg/g", "--adjust", "rear_track", "--within", "1000:1400mm",
    )  # fmt: skip
    assert command and api_rows(frame) == command
    assert frame["solution"].dtype.is_integer()


def test_target_of_two_figures_with_two_keys_equals_the_command(cli) -> None:
    frame = kartcli.target(
        "oversteer",
        ["neutral_steer_speed", "understeer_gradient"],
        ["90 km/h", "0.5 deg/g"],
        ["rear_track", "rear_weight_fraction"],
        speed="54 km/h",
    )
    command = cli_rows(
        cli, "target", "oversteer", "--figure", "neutral_steer_speed", "--value", "90km/h",
        "--figure", "understeer_gradient", "--value", "0.5deg/g", "--adjust", "rear_track",
        "--adjust", "rear_weight_fraction", "--speed", "54km/h",
    )  # fmt: skip
    assert command and api_rows(frame) == command


def test_montecarlo_equals_the_command(cli) -> None:
    frame = kartcli.montecarlo(
        ["reference", "oversteer"],
        {"mass": "±5kg", "rear_track": 0.015, "front_cornering_stiffness": "±10%"},
        samples=3000,
        seed=7,
        speed="54,72km/h",
        distribution="normal",
    )
    command = cli_rows(
        cli, "montecarlo", "reference", "oversteer", "--tolerance", "mass=±5kg", "--tolerance",
        "rear_track=±15mm", "--tolerance", "front_cornering_stiffness=±10%", "--samples",
        "3000", "--seed", "7", "--speed", "54,72km/h", "--distribution", "normal",
    )  # fmt: skip
    assert command and api_rows(frame) == command


def test_montecarlo_of_chosen_figures_and_one_model_equals_the_command(cli) -> None:
    frame = kartcli.montecarlo(
        "reference", {"mass": "±5kg"}, samples=500, seed=1, figures="critical_speed", model="kart"
    )
    command = cli_rows(
        cli, "montecarlo", "reference", "--tolerance", "mass=±5kg", "--samples", "500",
        "--seed", "1", "--figures", "critical_speed", "--model", "kart",
    )  # fmt: skip
    assert len(command) == 1 and api_rows(frame) == command


@pytest.mark.parametrize(
    ("config", "python", "options"),
    [
        ("reference", {"speed": "54 km/h"}, ["--speed", "54km/h"]),
        (
            "formula-clutch",
            {"speed": 20.0, "ramp_time": "0.2 s", "lateral_acceleration": "0.4 g"},
            ["--speed", "20", "--ramp-time", "0.2s", "--lateral-acceleration", "0.4g"],
        ),
    ],
)
def test_sensitivity_equals_the_command(cli, config: str, python: dict[str, Any], options) -> None:
    command = cli_rows(cli, "sensitivity", config, *options)
    assert command and api_rows(kartcli.sensitivity(config, **python)) == command


@pytest.mark.parametrize(("spec", "exit_code"), [("requirements.yaml", 0), ("top-speed.yaml", 4)])
def test_check_equals_the_command(cli, spec: str, exit_code: int) -> None:
    command = cli_rows(cli, "check", spec, exit_code=exit_code)
    frame = kartcli.check(spec)
    assert command and api_rows(frame) == command
    assert bool(frame["passed"].all()) is (exit_code == 0)


def test_check_of_a_bad_spec_raises_every_problem(tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text("configs: [reference]\nrequirements:\n  - figure: no_such_figure\n    min: 1\n")
    with pytest.raises(kartcli.InputError, match="no_such_figure"):
        kartcli.check(spec)


# ---- speeds, radii and lengths: numbers in SI, or text with units ---------------------------


def test_every_operating_value_may_be_text_with_units() -> None:
    # 54 km/h is 15 m/s, 2500 cm is 25 m, 0.5 g is 4.903325 m/s², 2 deg is π/90 rad
    reference = kartcli.load("reference")
    assert reference.understeer_gradient("constant-speed", "54 km/h") == pytest.approx(
        reference.understeer_gradient("constant-speed", 15.0), rel=1e-14
    )
    kart = kartcli.load("formula-clutch")
    by_text = kart.turn(speed="54km/h", radius="2500 cm")
    by_number = kart.turn(speed=15.0, radius=25.0)
    assert float(by_text.steer_angle) == pytest.approx(float(by_number.steer_angle), rel=1e-14)
    slipping = kart.understeer_gradient(
        "constant-radius", radius="25 m", lateral_acceleration="0.5 g"
    )
    assert slipping == pytest.approx(
        kart.understeer_gradient("constant-radius", radius=25.0, lateral_acceleration=4.903325),
        rel=1e-14,
    )
    assert reference.intercept("constant-steer", steer_angle="2 deg") == pytest.approx(
        reference.intercept("constant-steer", steer_angle=math.pi / 90), rel=1e-14
    )
    assert kart.figure("damping_ratio", speed="72 km/h") == pytest.approx(
        kart.figure("damping_ratio", speed=20.0), rel=1e-14
    )
    assert kart.yaw_rate_gain("40,80 km/h") == pytest.approx(
        kart.yaw_rate_gain(np.array([40.0, 80.0]) / 3.6), rel=1e-14
    )
    assert kart.stability("72km/h").damping_ratio == pytest.approx(
        kart.stability(20.0).damping_ratio, rel=1e-14
    )


def test_a_bare_number_in_text_is_si_and_warned_of_when_implausible_at_the_caller() -> None:
    kart = kartcli.load("reference")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert kart.yaw_rate_gain("20") == kart.yaw_rate_gain(20.0)
        assert not caught
        kart.yaw_rate_gain("150")
    (warning,) = caught
    assert issubclass(warning.category, kartcli.ModelWarning)
    assert "did you mean '150km/h'" in str(warning.message)
    assert warning.filename == __file__  # the caller's line, not kartcli's


def test_row_names_give_a_speed_written_as_text_in_its_unit_and_a_number_bare() -> None:
    # 54 km/h is 15 m/s: the same rows, named @u=54km/h (as --speed 54km/h names them) or @u=15
    def named(frame: Any, suffix: str) -> list[dict[str, Any]]:
        return [
            r | {"figure": str(r["figure"]).replace(suffix, "@u=SPEED")} for r in frame.to_dicts()
        ]

    for make in (
        lambda speed: kartcli.sensitivity("reference", speed),
        lambda speed: kartcli.target(
            "reference", "understeer_gradient", "0.5 deg/g", "rear_track", speed=speed
        ),
        lambda speed: kartcli.montecarlo(
            "reference",
            {"mass": "±5kg"},
            samples=200,
            seed=3,
            speed=speed,
            figures=["understeer_gradient", "damping_ratio", "oversteer"],
        ),
    ):
        in_kmh, in_si = make("54 km/h"), make(15.0)
        assert "understeer_gradient@u=54km/h" in in_kmh["figure"].to_list()
        assert "understeer_gradient@u=15" in in_si["figure"].to_list()
        assert named(in_kmh, "@u=54km/h") == named(in_si, "@u=15")


def test_a_bare_target_implausible_in_si_is_warned_of_by_its_argument() -> None:
    with warnings.catch_warnings(record=True) as caught, pytest.raises(kartcli.NotComputableError):
        warnings.simplefilter("always")
        kartcli.target("reference", "understeer_gradient", "0.5", "rear_track", speed=15.0)
    (warning,) = caught
    # 0.5 rad/(m/s²) × 180/π deg/rad × 9.80665 (m/s²)/g = 280.9 deg/g
    assert str(warning.message) == (
        "value='0.5': read as 0.5 rad/(m/s²) = 280.9 deg/g, beyond any kart; "
        "did you mean '0.5deg/g'?"
    )
    assert warning.filename == __file__


# ---- messages name the Python arguments ------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: kartcli.target("reference", "intercept", 0.01, "rear_track",
                                   manoeuvre="constant-radius"),
            "figure='intercept': needs radius for manoeuvre='constant-radius'; give radius or "
            "write intercept@R=VALUE",
        ),
        (
            lambda: kartcli.target("reference", "understeer_gradient@u=15", 0.001, "mass",
                                   speed=20.0),
            "speed=20.0: no figure takes it (understeer_gradient@u=15 has its own); give it once",
        ),
        (
            lambda: kartcli.target("reference", "critical_speed", "90 km/h", "masss"),
            "adjust='masss': not a numeric key (did you mean 'mass'?)",
        ),
        (
            lambda: kartcli.target("reference", "critical_speed", "90 km/h", "mass",
                                   within="1:2:3kg"),
            "within='1:2:3kg': expected LO:HI",
        ),
        (
            lambda: kartcli.target("reference", "critical_speed", "90 dB", "mass"),
            "value='90 dB': ",
        ),
        (
            lambda: kartcli.montecarlo("reference", {"mass": "±5kg"}, samples=1),
            "samples=1: expected 2 to 100,000,000",
        ),
        (
            lambda: kartcli.montecarlo("reference", {"rear_weight_fraction": "±1%",
                                                     "cg_to_rear_axle": 0.005}),
            "tolerances: rear_weight_fraction and cg_to_rear_axle both place G; vary only one",
        ),
        (
            lambda: kartcli.montecarlo("reference", {"mas": "±5kg"}),
            "tolerances['mas']: not a numeric kart-file key (did you mean 'mass'?)",
        ),
        (
            lambda: kartcli.montecarlo("reference", {"mass": "±5kg"}, figures=["stabel"]),
            "figures='stabel': unknown figure (did you mean 'stable'?)",
        ),
        (
            lambda: kartcli.montecarlo("reference", {"mass": "±5kg"}, speed=[15.0, 15.0]),
            "speed: 15 m/s is listed twice",
        ),
        (
            lambda: kartcli.montecarlo("reference", {"differential_viscous_coefficient": 10.0}),
            "tolerances['differential_viscous_coefficient']: no config's differential (locked) "
            "uses it",
        ),
        (
            lambda: kartcli.montecarlo("reference", {"steering_ratio": "±5%"}),
            "tolerances['steering_ratio']: reference gives no steering_ratio; give it there or "
            "with overrides={'steering_ratio': 'VALUE'}",
        ),
        (
            lambda: kartcli.sensitivity("formula-clutch", 20.0),
            "; give lateral_acceleration",
        ),
        (
            lambda: kartcli.load("reference").step_steer(
                "10:40:1", history=True, duration=30.0, time_step=1e-4
            ),
            "raise time_step or shorten duration",
        ),
        (
            lambda: kartcli.load("reference").frequency_response(
                "10:40:0.1", history=True, frequency="0.001:10:0.001"
            ),
            "history: 6,020,000 rows; at most 500,000: fewer frequency values",
        ),
        (
            lambda: kartcli.load("reference").step_steer(20.0, steer_angle=0.01,
                                                          lateral_acceleration=4.0),
            "steer_angle and lateral_acceleration both set the steer angle: give one",
        ),
        (
            lambda: kartcli.load("reference").step_steer(20.0, duration=2.0),
            "duration applies to history=True",
        ),
    ],
)  # fmt: skip
def test_messages_name_the_python_arguments_not_the_options(call, message: str) -> None:
    with pytest.raises(ValueError) as raised:
        call()
    text = str(raised.value)
    assert message in text
    assert "--" not in text, text


def test_a_fastest_lap_file_loads_as_the_command_line_reads_it(cli) -> None:
    kart = kartcli.load("club-kart.xml")
    (row,) = [r for r in cli_rows(cli, "critical-speed", "club-kart.xml") if r["model"] == "kart"]
    assert kart.label == row["config"] == "club-kart"
    for figure in ("critical_speed", "neutral_steer_speed", "characteristic_speed"):
        value = getattr(kart, figure)()
        assert (math.isnan(value) and row[figure] is None) or value == row[figure], figure
    assert any(isinstance(row[f], float) for f in ("critical_speed", "characteristic_speed"))


def test_the_new_names_are_public_and_lazy() -> None:
    for name in ("check", "montecarlo", "sensitivity", "target"):
        assert name in dir(kartcli) and callable(getattr(kartcli, name))
