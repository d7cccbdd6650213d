"""Numbers on the command line (issue 12): a bare number is SI, warned of when it is
implausible in SI but plausible in another unit; units are read exactly from the
decimal written; the usual spellings are accepted."""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from kartcli.analysis.result import Result
from kartcli.cli.writers import to_json
from kartcli.inputs.units import parse_quantity
from kartcli.inputs.values import parse_values
from tests.conftest import kart_yaml, read_csv


@pytest.mark.parametrize(
    ("args", "warning"),
    [
        (
            ["stability", "reference", "--speed", "150"],
            "--speed 150: 150 m/s (540 km/h) is beyond any kart; did you mean '150km/h'?",
        ),
        (
            ["stability", "reference", "--speed", "20:140:20"],
            "--speed 20:140:20: 140 m/s (504 km/h) is beyond any kart; "
            "did you mean '20:140:20km/h'?",
        ),
        (
            ["understeer", "reference", "-m", "constant-steer", "--steer", "12"],
            "--steer 12: 12 rad (687.5 deg) is beyond any kart; did you mean '12deg'?",
        ),
        (
            ["understeer", "reference", "-m", "constant-radius", "--radius", "20000"],
            "--radius 20000: 20000 m is beyond any kart; did you mean '20000mm'?",
        ),
        (
            ["diagram", "reference", "--max-lateral-acceleration", "0.5"],
            "--max-lateral-acceleration 0.5: 0.5 m/s² (0.05099 g) is implausibly small for a "
            "kart; did you mean '0.5g'?",
        ),
        (
            ["sweep", "reference", "--vary", "speed=100:200:50"],
            "--vary speed 100:200:50: 200 m/s (720 km/h) is beyond any kart; "
            "did you mean '100:200:50km/h'?",
        ),
        (
            ["sweep", "reference", "--vary", "rear_track=1100:1300:100"],
            "--vary rear_track 1100:1300:100: 1300 m is beyond any kart; "
            "did you mean '1100:1300:100mm'?",
        ),
    ],
)
def test_a_bare_number_in_the_wrong_unit_is_warned_of(cli, args, warning) -> None:
    run = cli(*args, "-f", "csv")
    assert run.exit_code == 0, run.stderr
    assert run.stderr.splitlines()[0] == f"kartcli: warning: {warning}"
    assert run.stdout.startswith("config,")  # computed as given, in SI


@pytest.mark.parametrize(
    "args",
    [
        ["stability", "reference", "--speed", "150km/h"],  # a unit: as meant
        ["stability", "reference", "--speed", "40"],  # plausible as m/s
        ["stability", "reference", "--speed", "0.001:10000:100"],  # no unit makes it plausible
        ["understeer", "reference", "-m", "constant-steer", "--steer", "-0.2,0.2"],
        ["sweep", "reference", "--vary", "rear_track=1.1:1.3:0.1"],
    ],
)
def test_plausible_or_unitful_values_are_not_warned_of(cli, args) -> None:
    run = cli(*args, "-f", "csv")
    assert run.exit_code == 0
    assert "did you mean" not in run.stderr


def test_millimetres_in_a_kart_file_are_exact(cli, tmp_path: Path) -> None:
    path = tmp_path / "kart.yaml"
    path.write_text(kart_yaml(rear_track="1390 mm", wheelbase="1045 mm"))
    rows = read_csv(cli("show", str(path), "-f", "csv").stdout)[1]
    values = {r["parameter"]: r["value"] for r in rows}
    assert values["rear_track"] == "1.39" and values["wheelbase"] == "1.045"


def test_a_percentage_range_is_exact(cli) -> None:
    run = cli(
        "sweep", "reference", "--vary", "rear_weight_fraction=55:60:1%",
        "--figures", "critical_speed", "--model", "kart", "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    column = [r["rear_weight_fraction"] for r in read_csv(run.stdout)[1]]
    assert column == ["0.55", "0.56", "0.57", "0.58", "0.59", "0.6"]


EXACT_UNITS = {
    "mm": ("length", Fraction(1, 1000)),
    "cm": ("length", Fraction(1, 100)),
    "km": ("length", Fraction(1000)),
    "in": ("length", Fraction(254, 10_000)),
    "ft": ("length", Fraction(3048, 10_000)),
    "g": ("mass", Fraction(1, 1000)),
    "lb": ("mass", Fraction(45_359_237, 10**8)),
    "%": ("fraction", Fraction(1, 100)),
    "km/h": ("speed", Fraction(1, 36) * 10),
    "mph": ("speed", Fraction(1_609_344, 3_600_000)),
    "kN": ("slip stiffness", Fraction(1000)),
    "g ": ("acceleration", Fraction(980_665, 100_000)),
}
decimals = st.decimals(min_value=-(10**6), max_value=10**6, places=4, allow_nan=False)


@given(decimals, st.sampled_from(sorted(EXACT_UNITS)))
def test_units_with_a_rational_factor_round_once(number, unit) -> None:
    """The decimal as written times the exact factor, rounded once (Fraction rounds
    correctly): never the double product of two roundings."""
    dimension, factor = EXACT_UNITS[unit]
    text = f"{number} {unit.strip()}"
    assert parse_quantity(text, dimension) == float(Fraction(str(number)) * factor)


@given(
    st.integers(-5000, 5000),
    st.integers(1, 400),
    st.integers(1, 300),
    st.sampled_from(["mm", "%", "km/h", "cm"]),
)
def test_range_values_are_exactly_the_decimals_they_stand_for(start, count, step, unit) -> None:
    dimension, factor = {"%": ("fraction", Fraction(1, 100))}.get(
        unit, EXACT_UNITS.get(unit, ("length", Fraction(1)))
    )
    stop = start + (count - 1) * step
    spec = f"{start / 10}:{stop / 10}:{step / 10}{unit}"
    expected = [float(Fraction(start + i * step, 10) * factor) for i in range(count)]
    assert parse_values(spec, dimension, "--x").tolist() == expected


@pytest.mark.parametrize(
    ("text", "dimension", "same_as"),
    [
        ("150 lbs", "mass", "150 lb"),
        ("40 kmh", "speed", "40 km/h"),
        ("40 km/hr", "speed", "40 km/h"),
        ("40 kph", "speed", "40 km/h"),
        ("40 KPH", "speed", "40 km/h"),
        ("25 mi/h", "speed", "25 mph"),
        ("220 N/°", "cornering stiffness", "220 N/deg"),
        ("3.8 kN/°", "cornering stiffness", "3.8 kN/deg"),
        ("2°", "angle", "2 deg"),
        ("25 kg·m²", "inertia", "25 kg m^2"),
        ("9.8 m/s^2", "acceleration", "9.8 m/s²"),
    ],
)
def test_common_spellings_are_accepted(text: str, dimension: str, same_as: str) -> None:
    assert parse_quantity(text, dimension) == parse_quantity(same_as, dimension)


def test_a_kart_file_takes_the_spellings_too(cli, tmp_path: Path) -> None:
    path = tmp_path / "kart.yaml"
    path.write_text(kart_yaml(mass="364 lbs", front_cornering_stiffness="436 N/°"))
    rows = read_csv(cli("show", str(path), "-f", "csv").stdout)[1]
    values = {r["parameter"]: float(r["value"]) for r in rows}
    assert values["mass"] == pytest.approx(364 * 0.45359237, rel=1e-15)
    assert values["front_cornering_stiffness"] == pytest.approx(436 * 180 / 3.141592653589793)


def test_json_writes_a_float_column_as_floats_even_from_ints() -> None:
    result = Result("t", ("config", "speed", "damping_ratio"), [
        {"config": "a", "speed": 0, "damping_ratio": 1},  # ints, as a command might make them
    ])  # fmt: skip
    text = to_json(result)
    assert '"speed": 0.0' in text and '"damping_ratio": 1.0' in text
    assert json.loads(text) == [{"config": "a", "speed": 0.0, "damping_ratio": 1.0}]
