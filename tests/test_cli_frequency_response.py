"""`kartcli frequency-response`: the metrics, Bode points, plots, warnings and errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from kartcli import dynamics
from kartcli.dynamics import transient
from kartcli.inputs.karts import load_kart
from kartcli.inputs.units import KMH
from tests.conftest import maybe_number, number, read_csv, table_headers

OUTPUTS = ("yaw_rate", "lateral_acceleration")
METRICS = ("gain_steady", "resonance_frequency", "peak_ratio", "phase_1hz", "bandwidth")
COLUMNS = ["config", "model", "speed", *(f"{o}_{m}" for o in OUTPUTS for m in METRICS)]
BODE = [
    "config",
    "model",
    "speed",
    "frequency",
    "yaw_rate_gain",
    "yaw_rate_phase",
    "lateral_acceleration_gain",
    "lateral_acceleration_phase",
]


def vehicle(row: dict[str, str]) -> dynamics.Kart:
    kart = load_kart(row["config"]).kart
    return kart if row["model"] == "kart" else kart.ordinary()


def direct(kart: dynamics.Kart, u: float, f: float) -> tuple[complex, complex]:
    """r/δ and a_y/δ at f Hz by the linear algebra of C (jωI − A)⁻¹ B + D."""
    A, B = dynamics.state_matrix(kart, u), dynamics.input_matrix(kart)
    w = np.linalg.solve(2j * np.pi * f * np.eye(2) - A, B)
    a_y = kart.C1 * (-(w[0] + kart.a * w[1]) / u + 1) + kart.C2 * (-(w[0] - kart.b * w[1]) / u)
    return complex(w[1]), complex(a_y / kart.m)


def test_csv_metrics(cli) -> None:
    run = cli(
        "frequency-response", "reference", "oversteer", "--speed", "30,80,140km/h", "-f", "csv"
    )
    assert run.exit_code == 0
    header, rows = read_csv(run.stdout)
    assert header == COLUMNS
    for row in rows:
        kart, u = vehicle(row), number(row["speed"])
        if row["config"] == "oversteer" and u * KMH > 131:
            assert all(row[c] == "" for c in COLUMNS[3:])
            continue
        response = transient.frequency_response(kart, u)
        for output in OUTPUTS:
            for metric in METRICS:
                expected = float(getattr(getattr(response, output), metric))
                got = maybe_number(row[f"{output}_{metric}"])
                assert got == (None if math.isnan(expected) else expected)
        # the steady gains are the steady-state gains of docs/model.md, "Steady state"
        assert number(row["yaw_rate_gain_steady"]) == pytest.approx(
            dynamics.yaw_rate_gain(kart, u), rel=1e-12
        )
        r, a_y = direct(kart, u, 1.0)
        assert number(row["yaw_rate_phase_1hz"]) == pytest.approx(np.angle(r), abs=1e-12)
        assert number(row["lateral_acceleration_phase_1hz"]) == pytest.approx(
            np.angle(a_y), abs=1e-12
        )
    assert run.stderr.count("the frequency-response metrics are empty there") == 2


def test_rising_lateral_acceleration_at_low_speed(cli) -> None:
    """At 30 km/h |a_y/δ| rises to the direct term C1/m: no resonance, peak ratio the limit."""
    rows = json.loads(
        cli("frequency-response", "reference", "--speed", "30km/h", "-f", "json").stdout
    )
    kart = load_kart("reference").kart
    for row in rows:
        model = vehicle(row)
        assert row["lateral_acceleration_resonance_frequency"] is None
        assert row["lateral_acceleration_peak_ratio"] == pytest.approx(
            model.C1 / model.m / row["lateral_acceleration_gain_steady"], rel=1e-12
        )
        assert row["lateral_acceleration_bandwidth"] is None
    assert kart.C1 > 0


def test_bode_points(cli) -> None:
    run = cli(
        "frequency-response",
        "reference",
        "--speed",
        "60km/h",
        "--history",
        "--frequency",
        "0.5,1,2.5",
        "-f",
        "csv",
    )
    assert run.exit_code == 0 and run.stderr == ""
    header, rows = read_csv(run.stdout)
    assert header == BODE
    assert [(r["model"], number(r["frequency"])) for r in rows] == [
        (m, f) for m in ("kart", "ordinary") for f in (0.5, 1.0, 2.5)
    ]
    for row in rows:
        kart, u, f = vehicle(row), number(row["speed"]), number(row["frequency"])
        r, a_y = direct(kart, u, f)
        assert number(row["yaw_rate_gain"]) == pytest.approx(abs(r), rel=1e-12)
        assert number(row["yaw_rate_phase"]) == pytest.approx(np.angle(r), abs=1e-12)
        assert number(row["lateral_acceleration_gain"]) == pytest.approx(abs(a_y), rel=1e-12)
        assert number(row["lateral_acceleration_phase"]) == pytest.approx(np.angle(a_y), abs=1e-12)


def test_default_bode_grid_and_the_phase_unwrapped(cli) -> None:
    _, rows = read_csv(
        cli(
            "frequency-response", "oversteer", "--speed", "100km/h", "--history", "-f", "csv"
        ).stdout
    )
    kart_rows = [r for r in rows if r["model"] == "kart"]
    assert [number(r["frequency"]) for r in kart_rows] == pytest.approx(
        np.arange(1, 201) * 0.05, rel=1e-12
    )
    phase = np.array([number(r["yaw_rate_phase"]) for r in kart_rows])
    assert (np.diff(phase) < 0).all() and phase[-1] > -math.pi


def test_above_the_critical_speed_no_bode_points(cli) -> None:
    run = cli(
        "frequency-response",
        "oversteer",
        "--speed",
        "100,140km/h",
        "--history",
        "--frequency",
        "1",
        "-f",
        "csv",
    )
    _, rows = read_csv(run.stdout)
    assert [round(number(r["speed"]) * KMH) for r in rows] == [100, 100]
    assert run.stderr == "".join(
        f"kartcli: warning: oversteer ({model}): no steady state at or above the critical speed "
        "(1 of 2 points, from 38.89 m/s, 140 km/h): no sinusoidal steady state either, so no "
        "Bode points there\n"
        for model in ("kart", "ordinary")
    )


def test_speeds_that_overflow_give_missing_values_not_nan(cli) -> None:
    """At 1e-150 m/s det A (~1/u²) is finite but its square is not: the gains are still
    |H(jω)|, to the relative precision of the direct evaluation. At 5e-324 m/s the
    coefficients themselves overflow: the point is kept, every value missing."""
    run = cli(
        "frequency-response",
        "reference",
        "--speed",
        "5e-324,1e-150",
        "--history",
        "--frequency",
        "1",
        "-f",
        "json",
    )
    assert run.exit_code == 0 and run.stderr == ""
    rows = json.loads(run.stdout)
    assert [(r["speed"], r["model"]) for r in rows] == [
        (u, m) for u in (5e-324, 1e-150) for m in ("kart", "ordinary")
    ]
    for row in rows[:2]:
        assert all(row[c] is None for c in BODE[4:])
    for row in rows[2:]:
        tf = transient.transfer_functions(vehicle(row), 1e-150).yaw_rate
        _, n1, n0, trace, det = (float(c) for c in tf)
        s = 2j * np.pi
        # numerator and denominator scaled by 1/det before they are multiplied out
        expected = abs((n1 * s + n0) / det / ((s * s - trace * s) / det + 1))
        assert row["yaw_rate_gain"] == pytest.approx(expected, rel=1e-13)
        assert math.isfinite(row["yaw_rate_phase"])


def test_table_in_engineering_units(cli) -> None:
    run = cli("frequency-response", "reference", "--speed", "80km/h")
    headers = table_headers(run.stdout)  # each column's name over its unit
    for column in (
        "yaw rate phase 1hz deg",
        "yaw rate bandwidth Hz",
        "lateral acceleration gain steady g/deg",
        "yaw rate peak ratio",
    ):
        assert column in headers


@pytest.mark.parametrize("suffix", ["png", "svg"])
def test_bode_plot(cli, tmp_path, suffix: str) -> None:
    path = tmp_path / f"bode.{suffix}"
    run = cli(
        "frequency-response", "reference", "oversteer", "--speed", "50,100km/h", "-o", str(path)
    )
    assert run.exit_code == 0 and run.stdout == "" and run.stderr == ""
    assert path.read_bytes().startswith(b"\x89PNG" if suffix == "png" else b"<?xml")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--frequency", "1"), "--frequency applies to --history and plots (-o FILE.png|svg|pdf)"),
        (
            ("--history", "--frequency", "0,1"),
            "--frequency '0,1': every value must be greater than zero",
        ),
        (
            ("--history", "--frequency", "1rad"),
            "--frequency: 'rad' is a unit of angle, not of frequency; expected a frequency (Hz, "
            "kHz; a bare number is Hz)",
        ),
        (
            ("--history", "--frequency", "0.001:100:0.001"),
            "--format table: 200,000 rows is too many for a table (at most 10,000); use --format "
            "csv or json, or fewer --frequency values",
        ),
        (
            ("-o", "bode.pdf", "-f", "json"),
            "-o bode.pdf is a plot; --format json is for data: drop one of them",
        ),
    ],
)
def test_bad_options_are_one_line_and_exit_2(cli, args, message: str) -> None:
    run = cli("frequency-response", "reference", *args)
    assert (run.exit_code, run.stdout, run.stderr) == (2, "", f"kartcli: error: {message}\n")
