"""Figure labels keep the user's units (issue 24): ``understeer_gradient@u=60km/h`` for
``--speed 60km/h``, in every command that names figures at a point, with the values SI."""

from __future__ import annotations

import json
import math

import pytest

from kartcli.analysis.figure_points import figure_at
from kartcli.analysis.figures import label
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import number, read_csv

CONSTANT_SPEED = Manoeuvre.CONSTANT_SPEED

#: Points (SI, computed here from the unit's definition) and the units they were given in,
#: with the label a person reads: the number as given, the unit spelt one way.
WRITTEN = [
    ({"speed": 60 / 3.6}, {"speed": "km/h"}, "damping_ratio@u=60km/h"),
    ({"speed": 60 / 3.6}, {"speed": "kph"}, "damping_ratio@u=60km/h"),
    ({"speed": 60 * 0.44704}, {"speed": "mph"}, "damping_ratio@u=60mph"),
    # the SI unit and a bare number are named in SI, bare
    ({"speed": 60 / 3.6}, {"speed": "m/s"}, "damping_ratio@u=16.6667"),
    ({"speed": 15.0}, {}, "damping_ratio@u=15"),
    ({"radius": 20.0}, {"radius": "ft"}, "intercept@R=65.6168ft"),
    ({"steer_angle": math.pi / 90}, {"steer_angle": "°"}, "intercept@delta=2deg"),
    (
        {"speed": 15.0, "lateral_acceleration": 0.4 * 9.80665},
        {"speed": "km/h", "lateral_acceleration": "g"},
        "understeer_gradient@u=54km/h@ay=0.4g",
    ),
]


@pytest.mark.parametrize(("point", "units", "expected"), WRITTEN)
def test_a_label_names_its_point_in_the_unit_given(point, units, expected) -> None:
    name = expected.split("@")[0]
    assert label(name, point, units) == expected


@pytest.mark.parametrize(("point", "units", "expected"), WRITTEN)
def test_a_label_in_units_reads_back_as_its_point_and_itself(point, units, expected) -> None:
    manoeuvre = {
        "radius": Manoeuvre.CONSTANT_RADIUS,
        "steer_angle": Manoeuvre.CONSTANT_STEER,
    }.get(next(iter(point)), CONSTANT_SPEED)
    at = figure_at(expected, manoeuvre, {}, "--figure")
    assert at.label == expected
    read = dict(at.point)
    assert read.keys() == point.keys()
    for variable, si in point.items():
        assert read[variable] == pytest.approx(si, rel=5e-6)  # to 6 significant digits


def _csv_rows(run) -> list[dict[str, str]]:
    assert run.exit_code == 0, run.stderr
    return read_csv(run.stdout)[1]


def test_compare_names_its_rows_in_the_speed_given_and_keeps_the_values_si(cli) -> None:
    in_kmh = _csv_rows(cli("compare", "reference", "narrow-rear", "--speed", "54km/h", "-f", "csv"))
    in_si = _csv_rows(cli("compare", "reference", "narrow-rear", "--speed", "15", "-f", "csv"))
    names = [r["figure"] for r in in_kmh]
    assert "understeer_gradient@u=54km/h" in names and "damping_ratio@u=54km/h" in names
    assert not any("@u=15" in n for n in names)
    # 54 km/h is 15 m/s: the same values, in SI, under the names given
    assert [r["figure"].replace("@u=54km/h", "@u=15") for r in in_kmh] == [
        r["figure"] for r in in_si
    ]
    assert [r["value"] for r in in_kmh] == [r["value"] for r in in_si]
    records = json.loads(
        cli("compare", "reference", "narrow-rear", "--speed", "54km/h", "-f", "json").stdout
    )
    assert [r["figure"] for r in records] == names


def test_compare_names_a_radius_and_a_lateral_acceleration_as_given(cli) -> None:
    run = cli(
        "compare", "formula-clutch", "formula-viscous", "--speed", "60km/h", "--radius", "25m",
        "--lateral-acceleration", "0.4g", "-f", "csv",
    )  # fmt: skip
    names = {r["figure"] for r in _csv_rows(run)}
    assert "understeer_gradient@u=60km/h@ay=0.4g" in names
    assert "intercept@R=25@ay=0.4g" in names  # metres are SI: bare


def test_sensitivity_names_its_figures_at_the_speed_given(cli) -> None:
    rows = _csv_rows(cli("sensitivity", "reference", "--speed", "60km/h", "-f", "csv"))
    names = list(dict.fromkeys(r["figure"] for r in rows))
    assert names[0] == "understeer_gradient@u=60km/h"
    assert "yaw_rate_bandwidth@u=60km/h" in names
    assert "critical_speed" in names  # a figure at no point has no point in its name
    table = cli("sensitivity", "reference", "--speed", "60km/h").stdout
    assert "understeer_gradient@u=60km/h" in table and "16.6667" not in table


def test_target_names_its_figure_as_given_and_reaches_the_same_si_value(cli) -> None:
    common = ("--value", "0.5deg/g", "--adjust", "rear_track", "-f", "csv")
    by_option = _csv_rows(
        cli("target", "reference", "--figure", "understeer_gradient", "--speed", "54km/h", *common)
    )
    written = _csv_rows(
        cli("target", "reference", "--figure", "understeer_gradient@u=54kph", *common)
    )
    in_si = _csv_rows(
        cli("target", "reference", "--figure", "understeer_gradient", "--speed", "15", *common)
    )
    assert by_option[0]["figure"] == written[0]["figure"] == "understeer_gradient@u=54km/h"
    assert in_si[0]["figure"] == "understeer_gradient@u=15"
    assert number(by_option[0]["value"]) == number(in_si[0]["value"])
    table = cli("target", "reference", "--figure", "understeer_gradient@u=54km/h", *common[:-2])
    assert "understeer_gradient@u=54km/h" in table.stdout


def test_montecarlo_names_rows_samples_and_histograms_as_given(cli, monkeypatch, tmp_path) -> None:
    import kartcli.cli.plotting as plotting

    drawn = []
    monkeypatch.setattr(plotting, "save", lambda figure, *args, **kwargs: drawn.append(figure))
    args: tuple[str, ...] = ("montecarlo", "oversteer", "--tolerance", "mass=±5kg")
    args += ("--samples", "50", "--seed", "1", "--speed", "54,120km/h")
    rows = _csv_rows(cli(*args, "--figures", "damping_ratio,oversteer,unstable", "-f", "csv"))
    names = list(dict.fromkeys(r["figure"] for r in rows))
    assert names == [
        "damping_ratio@u=54km/h",
        "damping_ratio@u=120km/h",
        "oversteer@u=54km/h",
        "oversteer@u=120km/h",
        "unstable@u=54km/h",
        "unstable@u=120km/h",
    ]
    samples = tmp_path / "samples.csv"
    cli(*args, "--figures", "damping_ratio", "--samples-out", str(samples), "-f", "csv")
    assert "damping_ratio@u=54km/h" in samples.read_text().splitlines()[0].split(",")
    run = cli(*args, "--figures", "damping_ratio", "-o", str(tmp_path / "spread.png"))
    assert run.exit_code == 0, run.stderr
    (figure,) = drawn
    titles = [ax.get_title() for ax in figure.axes if ax.get_visible()]
    assert titles == ["damping_ratio@u=54km/h", "damping_ratio@u=120km/h"]


def test_one_figure_at_one_point_is_listed_once_whatever_its_units(cli) -> None:
    args = ("montecarlo", "reference", "--tolerance", "mass=±5kg", "--samples", "50")
    run = cli(*args, "--speed", "54km/h", "--figures", "damping_ratio,damping_ratio@u=15")
    assert run.exit_code == 2 and "listed twice" in run.stderr
    run = cli(
        "target", "reference",
        "--figure", "understeer_gradient@u=54km/h", "--value", "1deg/g",
        "--figure", "understeer_gradient@u=15", "--value", "1deg/g",
        "--adjust", "rear_track", "--adjust", "mass",
    )  # fmt: skip
    assert run.exit_code == 2 and "given twice" in run.stderr


def test_a_requirement_of_a_figure_named_at_its_point_says_how_to_write_it(cli, tmp_path) -> None:
    """A row name copied from another command into a spec is read as what it names: the
    figure, and its point as the requirement's fields."""
    spec = tmp_path / "spec.yaml"
    spec.write_text(
        "configs: [reference]\nrequirements:\n  - figure: understeer_gradient@u=60km/h@ay=0.4g\n"
        "    min: 0.2 deg/g\n"
    )
    run = cli("check", str(spec))
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        f"kartcli: error: {spec}:3: requirement 1: figure 'understeer_gradient@u=60km/h@ay=0.4g' "
        "names its point; write figure: understeer_gradient with the point as fields "
        "(speed: 60km/h, lateral_acceleration: 0.4g)\n"
    )
    # as it says: the same requirement, written so, is met
    spec.write_text(
        "configs: [reference]\nrequirements:\n  - figure: understeer_gradient\n"
        "    speed: 60km/h\n    lateral_acceleration: 0.4g\n    min: 0.2 deg/g\n"
    )
    assert cli("check", str(spec)).exit_code == 0
