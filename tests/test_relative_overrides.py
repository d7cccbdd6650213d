"""Relative overrides (issue 24): ``--set KEY+=VALUE``, ``KEY-=VALUE`` and ``KEY*=FACTOR``
change the value the file (and the ``--set`` before) gives, on every command that takes
``--set`` and in ``kartcli.load``; a leading ``+`` on a value is refused, since it would set
the key rather than add to it."""

from __future__ import annotations

import math

import pytest

import kartcli
from tests.conftest import read_csv

#: A run of each command that takes --set, in CSV where it has a format; the shipped karts
#: (and requirements.yaml's) all weigh 165 kg, so that mass*=2 is mass=330kg for each.
RUNS = {
    "show": ["show", "reference", "-f", "csv"],
    "understeer": ["understeer", "reference", "--speed", "15", "-f", "csv"],
    "turn": ["turn", "reference", "--radius", "10", "--speed", "8", "-f", "csv"],
    "critical-speed": ["critical-speed", "oversteer", "-f", "csv"],
    "stability": ["stability", "reference", "--speed", "20", "-f", "csv"],
    "step-steer": ["step-steer", "reference", "--speed", "15", "-f", "csv"],
    "frequency-response": ["frequency-response", "reference", "--speed", "15", "-f", "csv"],
    "sweep": ["sweep", "reference", "--vary", "speed=10,20", "-f", "csv"],
    "diagram": ["diagram", "reference", "--speed", "10", "-f", "csv"],
    "target": [
        "target", "reference", "--figure", "understeer_gradient@u=15", "--value", "1deg/g",
        "--adjust", "rear_track", "-f", "csv",
    ],
    "montecarlo": [
        "montecarlo", "reference", "--tolerance", "rear_track=±5mm", "--samples", "200",
        "--seed", "1", "-f", "csv",
    ],
    "sensitivity": ["sensitivity", "reference", "--speed", "15", "-f", "csv"],
    "check": ["check", "requirements.yaml", "-f", "csv"],
    "compare": ["compare", "reference", "reference", "-f", "csv"],
}  # fmt: skip


@pytest.mark.parametrize("command", list(RUNS))
def test_a_factor_is_the_value_it_gives_on_every_command(cli, command: str) -> None:
    relative = cli(*RUNS[command], "--set", "mass*=2")
    absolute = cli(*RUNS[command], "--set", "mass=330kg")
    assert relative.exit_code == absolute.exit_code, relative.stderr
    assert relative.exit_code in (0, 4), relative.stderr
    if command == "compare":  # the label shows the change: the setups differ in name only
        assert "reference (mass ×2)," in relative.stdout
        assert relative.stdout.replace("reference (mass ×2)", "reference (mass=330kg)") == (
            absolute.stdout
        )
    else:
        assert relative.stdout == absolute.stdout
    assert relative.stdout != cli(*RUNS[command]).stdout  # the override did change the kart


def _values(run_stdout: str) -> dict[str, float]:
    _header, rows = read_csv(run_stdout)
    return {
        row["parameter"]: float(row["value"])
        for row in rows
        if row["parameter"] not in ("name", "description")
    }


def test_plus_and_minus_change_a_length_in_the_unit_written(cli) -> None:
    wider = _values(cli("show", "reference", "--set", "rear_track+=20mm", "-f", "csv").stdout)
    narrower = _values(cli("show", "reference", "--set", "rear_track-=1cm", "-f", "csv").stdout)
    assert wider["rear_track"] == pytest.approx(1.220, rel=1e-15)  # the file's 1200 mm
    assert narrower["rear_track"] == pytest.approx(1.190, rel=1e-15)


def test_a_fraction_changes_by_percentage_points(cli) -> None:
    # reference: wheelbase 1045 mm, G 400 mm ahead of the rear axle, a = 645 mm, so
    # 645/1045 on the rear; two points more move G 2 % of 1045 mm = 20.9 mm back
    run = cli("show", "reference", "--set", "rear_weight_fraction+=2%", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    found = _values(run.stdout)
    assert found["rear_weight_fraction"] == pytest.approx(645 / 1045 + 0.02, rel=1e-14)
    assert found["cg_to_rear_axle"] == pytest.approx(0.400 - 0.0209, rel=1e-13)


def test_a_stiffness_given_per_axle_changes_per_tyre(cli) -> None:
    # the file gives the whole front axle, 25000 N/rad: one tyre is 12500 N/rad, + 10 N/deg
    run = cli("show", "reference", "--set", "front_tyre_cornering_stiffness+=10N/deg", "-f", "csv")
    found = _values(run.stdout)
    assert found["front_tyre_cornering_stiffness"] == pytest.approx(12500 + 10 * 180 / math.pi)
    assert found["front_cornering_stiffness"] == pytest.approx(25000 + 20 * 180 / math.pi)


def test_overrides_apply_in_order(cli) -> None:
    run = cli("show", "reference", "--set", "mass=170kg", "--set", "mass*=1.5", "-f", "csv")
    assert _values(run.stdout)["mass"] == 255.0
    run = cli("show", "reference", "--set", "mass*=1.5", "--set", "mass=170kg", "-f", "csv")
    assert _values(run.stdout)["mass"] == 170.0


def test_compare_labels_show_each_change(cli) -> None:
    run = cli(
        "compare", "reference", "reference", "--set", "rear_track+=20mm",
        "--set", "rear_track-=+5 mm", "--set", "rear_weight_fraction+=2%", "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    _header, rows = read_csv(run.stdout)
    label = "reference (rear_track +20 mm, rear_track -5 mm, rear_weight_fraction +2 % points)"
    assert {row["setup"] for row in rows} == {"reference", label}
    track = next(r for r in rows if r["setup"] == label and r["figure"] == "rear_track")
    assert float(track["value"]) == pytest.approx(1.215) and float(track["delta"]) == (
        pytest.approx(0.015)
    )


@pytest.mark.parametrize(
    ("given", "says"),
    [
        (
            "rear_weight_fraction=+2%",
            "--set rear_weight_fraction: a leading + sets rear_weight_fraction to 2%, it does "
            "not add it; write --set rear_weight_fraction+=2% to add 2%, or drop the + to set it",
        ),
        (
            "rear_track=+20mm",
            "--set rear_track: a leading + sets rear_track to 20mm, it does not add it; write "
            "--set rear_track+=20mm to add 20mm, or drop the + to set it",
        ),
        (
            "steering_ratio*=1.1",
            "--set steering_ratio*=1.1: reference gives no steering_ratio to change; set it "
            "with --set steering_ratio=VALUE",
        ),
        ("name+=x", "--set name+=: name is text; += changes a number"),
        ("mass*=2kg", "--set mass*=2kg: expected a factor such as 1.05, got '2kg'"),
        ("mass*=much", "--set mass*=: expected a factor such as 1.05, got 'much'"),
        (
            "rear_weight_fraction+=2",
            "--set rear_weight_fraction+=2: a bare number is a fraction (2 is 200%); did you "
            "mean +=2% (percentage points)?",
        ),
        (
            "rear_track+=20N",
            "--set rear_track+=20N: 'N' is a unit of slip stiffness or force, not of length; "
            "expected a length (m, mm, cm, km, in, ft; a bare number is m)",
        ),
        ("mass-=200kg", "--set mass: must be greater than zero, got -35 kg from mass-=200kg"),
    ],
)
def test_bad_relative_overrides_get_one_line(cli, given: str, says: str) -> None:
    run = cli("understeer", "reference", "--speed", "15", "--set", given)
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == f"kartcli: error: {says}\n"


def test_the_library_takes_relative_overrides_as_text() -> None:
    assert kartcli.load("reference", rear_track="+=20 mm").parameters["rear_track"] == 1.22
    assert kartcli.load("reference", mass="*=2").parameters["mass"] == 330.0
    with pytest.raises(ValueError, match=r"write rear_track='\+=20 mm' to add 20 mm"):
        kartcli.load("reference", rear_track="+20 mm")


def test_a_bare_change_implausible_in_si_suggests_units(cli) -> None:
    # reference's 1.2 m track plus 20 m is no kart's; 20 mm, 20 cm and 20 in would be
    run = cli("understeer", "reference", "--speed", "15", "--set", "rear_track+=20", "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr == (
        "kartcli: warning: --set rear_track: 21.2 m is outside 0.3 to 4 m; did you mean "
        "'+=20 mm' or '+=20 cm' or '+=20 in'?\n"
    )
