"""`kartcli step-steer`: the ISO 7401 metrics and histories, their options, warnings, plots."""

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

COLUMNS = [
    "config",
    "model",
    "speed",
    "steer_angle",
    "yaw_rate_steady",
    "lateral_acceleration_steady",
    "sideslip_steady",
    "yaw_rate_response_time",
    "yaw_rate_peak_time",
    "yaw_rate_overshoot",
    "lateral_acceleration_response_time",
    "lateral_acceleration_peak_time",
    "lateral_acceleration_overshoot",
    "tb_factor",
]
HISTORY = [
    "config",
    "model",
    "speed",
    "time",
    "steer_angle",
    "lateral_velocity",
    "yaw_rate",
    "lateral_acceleration",
    "sideslip",
]
METRICS = {
    "yaw_rate_response_time": ("yaw_rate", "response_time"),
    "yaw_rate_peak_time": ("yaw_rate", "peak_time"),
    "yaw_rate_overshoot": ("yaw_rate", "overshoot"),
    "lateral_acceleration_response_time": ("lateral_acceleration", "response_time"),
    "lateral_acceleration_peak_time": ("lateral_acceleration", "peak_time"),
    "lateral_acceleration_overshoot": ("lateral_acceleration", "overshoot"),
}


def vehicle(row: dict[str, str]) -> dynamics.Kart:
    kart = load_kart(row["config"]).kart
    return kart if row["model"] == "kart" else kart.ordinary()


def cell(value: object) -> float | None:
    as_float = float(value)  # type: ignore[arg-type]
    return None if math.isnan(as_float) else as_float


def test_csv_at_the_default_lateral_acceleration(cli) -> None:
    """4 m/s² in the steady state: r = a_y/u, δ0 from the steady-state gain of
    docs/model.md ("Steady state"), β from the steady turn, the times from the core."""
    run = cli("step-steer", "reference", "oversteer", "--speed", "40,80,140km/h", "-f", "csv")
    assert run.exit_code == 0
    header, rows = read_csv(run.stdout)
    assert header == COLUMNS
    assert [(r["config"], r["model"]) for r in rows[:4]] == [
        ("reference", "kart"),
        ("reference", "ordinary"),
        ("reference", "kart"),
        ("reference", "ordinary"),
    ]
    assert [round(number(r["speed"]) * KMH, 9) for r in rows[::2]] == [40, 80, 140] * 2
    for row in rows:
        kart, u = vehicle(row), number(row["speed"])
        if row["config"] == "oversteer" and u * KMH > 131:  # above the critical speed
            assert all(row[c] == "" for c in COLUMNS[3:])
            continue
        delta_0 = number(row["steer_angle"])
        assert delta_0 == pytest.approx(
            4.0 / dynamics.lateral_acceleration_gain(kart, u), rel=1e-12
        )
        assert number(row["lateral_acceleration_steady"]) == pytest.approx(4.0, rel=1e-12)
        assert number(row["yaw_rate_steady"]) == pytest.approx(4.0 / u, rel=1e-12)
        turn = dynamics.steady_turn(kart, u, delta_0)
        assert number(row["sideslip_steady"]) == pytest.approx(
            float(turn.lateral_velocity) / u, rel=1e-9
        )
        test = transient.step_steer(kart, u, delta_0, 0.1)
        for column, (output, metric) in METRICS.items():
            assert maybe_number(row[column]) == cell(getattr(getattr(test, output), metric))
        assert maybe_number(row["tb_factor"]) == cell(test.tb_factor)
    assert run.stderr == (
        "kartcli: warning: oversteer (kart): no steady state at or above the critical speed "
        "(1 of 3 points, from 38.89 m/s, 140 km/h): the step-steer metrics are empty there\n"
        "kartcli: warning: oversteer (ordinary): no steady state at or above the critical speed "
        "(1 of 3 points, from 38.89 m/s, 140 km/h): the step-steer metrics are empty there\n"
    )


def test_json_has_nulls_where_nothing_exists(cli) -> None:
    run = cli("step-steer", "reference", "--speed", "40km/h", "-f", "json")
    rows = json.loads(run.stdout)
    assert [list(r) for r in rows] == [COLUMNS, COLUMNS]
    kart = rows[0]
    # no overshoot of r at 40 km/h: no peak time, no TB factor, overshoot exactly 0
    assert kart["yaw_rate_overshoot"] == 0.0
    assert kart["yaw_rate_peak_time"] is None and kart["tb_factor"] is None
    # the direct term C1 δ/m carries a_y over its steady value at the end of the ramp
    assert kart["lateral_acceleration_peak_time"] == pytest.approx(0.05, abs=1e-12)


def test_a_given_steer_angle_and_its_mirror_image(cli) -> None:
    left = read_csv(cli("step-steer", "oversteer", "--steer", "1.5deg", "-f", "csv").stdout)[1]
    right = read_csv(cli("step-steer", "oversteer", "--steer", "-1.5deg", "-f", "csv").stdout)[1]
    for a, b in zip(left, right, strict=True):
        assert number(a["steer_angle"]) == math.radians(1.5) == -number(b["steer_angle"])
        for column in ("yaw_rate_steady", "lateral_acceleration_steady", "sideslip_steady"):
            assert number(b[column]) == pytest.approx(-number(a[column]), rel=1e-14)
        for column in METRICS:
            if a[column] == "":
                assert b[column] == ""
            else:
                assert number(b[column]) == pytest.approx(number(a[column]), rel=1e-12, abs=1e-15)


def test_ideal_step_at_kart_speed_starts_above_90_percent(cli) -> None:
    """T = 0: a_y jumps to C1 δ0/m, above its steady value at 20 km/h: response time 0,
    the peak at 0+, and the overshoot the direct term's excess."""
    _, rows = read_csv(
        cli(
            "step-steer",
            "reference",
            "--speed",
            "20km/h",
            "--steer",
            "1deg",
            "--ramp-time",
            "0",
            "-f",
            "csv",
        ).stdout
    )
    kart = load_kart("reference").kart
    for row in rows:
        model = vehicle(row)
        assert number(row["lateral_acceleration_response_time"]) == 0.0
        assert number(row["lateral_acceleration_peak_time"]) == 0.0
        direct = model.C1 * math.radians(1) / model.m
        assert number(row["lateral_acceleration_overshoot"]) == pytest.approx(
            direct / number(row["lateral_acceleration_steady"]) - 1, rel=1e-12
        )
    assert number(rows[0]["lateral_acceleration_overshoot"]) > 1
    assert kart.Cx2 > 0


def test_history_on_the_default_duration(cli) -> None:
    run = cli("step-steer", "reference", "--history", "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""
    header, rows = read_csv(run.stdout)
    assert header == HISTORY
    kart = load_kart("reference").kart
    u = 80 / KMH
    duration = max(
        float(transient.default_duration(kart, u, 0.1)),
        float(transient.default_duration(kart.ordinary(), u, 0.1)),
    )
    count = math.floor(duration / 1e-3 * (1 + 1e-12)) + 1
    assert len(rows) == 2 * count
    times = [number(r["time"]) for r in rows[:count]]
    assert times == (1e-3 * np.arange(count)).tolist()
    assert [r["model"] for r in rows[count - 1 : count + 1]] == ["kart", "ordinary"]
    for model, block in (("kart", rows[:count]), ("ordinary", rows[count:])):
        vehicle_ = kart if model == "kart" else kart.ordinary()
        delta_0 = 4.0 / dynamics.lateral_acceleration_gain(vehicle_, u)
        history = transient.step_steer_history(vehicle_, u, delta_0, 0.1, np.array(times))
        for column in HISTORY[4:]:
            assert [number(r[column]) for r in block] == np.asarray(
                getattr(history, column)
            ).tolist()
    # the ramp reaches δ0 at 0.1 s and holds it
    assert number(rows[50]["steer_angle"]) == pytest.approx(number(rows[100]["steer_angle"]) / 2)
    assert number(rows[100]["steer_angle"]) == number(rows[count - 1]["steer_angle"])


def test_history_duration_and_time_step(cli) -> None:
    run = cli(
        "step-steer",
        "oversteer",
        "--steer",
        "1deg",
        "--history",
        "--duration",
        "0.5s",
        "--time-step",
        "100ms",
        "-f",
        "csv",
    )
    _, rows = read_csv(run.stdout)
    assert [number(r["time"]) for r in rows] == [0.0, 0.1, 0.2, 0.30000000000000004, 0.4, 0.5] * 2


def test_history_above_the_critical_speed(cli) -> None:
    """With --lateral-acceleration no steer gives a steady state: those curves are left out;
    with --steer the curve diverges, and both say so."""
    given_a_y = cli(
        "step-steer",
        "oversteer",
        "--speed",
        "100,140km/h",
        "--history",
        "--duration",
        "1",
        "--time-step",
        "0.5",
        "-f",
        "csv",
    )
    _, rows = read_csv(given_a_y.stdout)
    assert {round(number(r["speed"]) * KMH) for r in rows} == {100}
    assert given_a_y.stderr == "".join(
        f"kartcli: warning: oversteer ({model}): no steady state at or above the critical "
        "speed (1 of 2 points, from 38.89 m/s, 140 km/h): no steer angle gives that steady "
        "state, so no history there\n"
        for model in ("kart", "ordinary")
    )
    given_steer = cli(
        "step-steer",
        "oversteer",
        "--speed",
        "140km/h",
        "--steer",
        "0.5deg",
        "--history",
        "--duration",
        "2",
        "--time-step",
        "1",
        "-f",
        "csv",
    )
    _, rows = read_csv(given_steer.stdout)
    assert len(rows) == 6
    # away from its (unstable) equilibrium the response grows by e^λ1 from 1 s to 2 s, the
    # other mode (λ2 = −39/s) having died away
    kart = load_kart("oversteer").kart
    A, B = dynamics.state_matrix(kart, 140 / KMH), dynamics.input_matrix(kart)
    r_equilibrium = -np.linalg.solve(A, B * math.radians(0.5))[1]
    ratio = (number(rows[2]["yaw_rate"]) - r_equilibrium) / (
        number(rows[1]["yaw_rate"]) - r_equilibrium
    )
    assert ratio == pytest.approx(math.exp(np.linalg.eigvals(A).real.max()), rel=1e-9)
    assert "the response diverges there" in given_steer.stderr


def test_small_angle_warnings_include_the_transient_peaks(cli) -> None:
    """At 20 km/h 4 m/s² takes 11.7° of steer, and the direct term lifts a_y to 3.2 g."""
    run = cli("step-steer", "reference", "--speed", "20km/h", "--ramp-time", "0", "-f", "csv")
    assert run.exit_code == 0
    _, rows = read_csv(run.stdout)
    peak = max(
        abs(number(r["lateral_acceleration_steady"]))
        * (1 + number(r["lateral_acceleration_overshoot"]))
        for r in rows
    )
    assert f"lateral acceleration up to {peak / 9.80665:.2g} g" in run.stderr
    assert run.stderr.splitlines() == [
        "kartcli: warning: a steer angle of 11.7 deg is beyond the small-angle range of the "
        "linear model (|δ| ≤ 10 deg)",
        "kartcli: warning: α1 − α2 reaches 11.7 deg, beyond the small-slip range of the linear "
        "model (|α1 − α2| ≤ 5 deg)",
        "kartcli: warning: lateral acceleration up to 3.2 g is beyond the linear range of the "
        "model (≤ 0.6 g)",
    ]


def test_the_slip_warning_is_the_supremum_of_the_response(cli) -> None:
    """The ordinary vehicle's α1 − α2 = δ − l r/u rises to its steady value without
    overshoot, so its supremum is that value, which no instant of the history exceeds and
    a history cut off at the default duration (1 % settled) never quite reaches."""
    args = ("step-steer", "oversteer", "--speed", "20", "--steer", "8deg")
    run = cli(*args, "-f", "csv")
    assert run.exit_code == 0
    _, rows = read_csv(run.stdout)
    wheelbase = float(load_kart("oversteer").kart.l)
    steady = max(
        abs(number(r["steer_angle"]) - wheelbase * number(r["yaw_rate_steady"]) / 20.0)
        for r in rows
    )
    assert run.stderr.splitlines()[0] == (
        f"kartcli: warning: α1 − α2 reaches {math.degrees(steady):.3g} deg, beyond the "
        "small-slip range of the linear model (|α1 − α2| ≤ 5 deg)"
    )
    _, history = read_csv(cli(*args, "--history", "-f", "csv").stdout)
    sampled = max(
        abs(number(r["steer_angle"]) - wheelbase * number(r["yaw_rate"]) / 20.0) for r in history
    )
    assert 0.98 * steady < sampled < steady


def test_a_diverging_response_has_no_peak_to_warn_of(cli) -> None:
    """Above the critical speed a --steer response grows without bound: its metrics are
    empty and said to be, and the linear-range warnings are those of the responses that
    settle (at 100 km/h: α1 − α2 within 5°, a_y beyond 0.6 g)."""
    run = cli("step-steer", "oversteer", "--speed", "100,140km/h", "--steer", "0.5deg", "-f", "csv")
    assert run.exit_code == 0
    _, rows = read_csv(run.stdout)
    peak = max(
        abs(number(r["lateral_acceleration_steady"]))
        * (1 + number(r["lateral_acceleration_overshoot"]))
        for r in rows
        if r["lateral_acceleration_steady"]
    )
    assert run.stderr.splitlines() == [
        *(
            f"kartcli: warning: oversteer ({model}): no steady state at or above the critical "
            "speed (1 of 2 points, from 38.89 m/s, 140 km/h): the step-steer metrics are empty "
            "there"
            for model in ("kart", "ordinary")
        ),
        f"kartcli: warning: lateral acceleration up to {peak / 9.80665:.2g} g is beyond the "
        "linear range of the model (≤ 0.6 g)",
    ]


@pytest.mark.slow
def test_many_speeds_take_memory_for_their_rows_only() -> None:
    """20,000 speeds: the computation's temporaries beyond the rows it returns stay under
    16 MB, about 10 MB per chunk of speeds (a history per speed for the warnings took
    330 kB a speed, 6.6 GB)."""
    import tracemalloc

    from kartcli.analysis import response
    from kartcli.cli.options import Warnings, load

    karts = load(["reference"], None, warn=Warnings())
    speeds = np.arange(1.0, 20001.0)
    tracemalloc.start()
    try:
        result = response.step_rows(karts, speeds, response.Level(None, 4.0), 0.1)
        held, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(result.rows) == 40_000
    assert peak - held < 16e6, (held, peak)


def test_without_the_locked_axle_the_kart_rows_are_the_ordinary_rows(cli) -> None:
    _, rows = read_csv(
        cli(
            "step-steer",
            "oversteer",
            "--speed",
            "30,60,90km/h",
            "--set",
            "rear_slip_stiffness=0",
            "-f",
            "csv",
        ).stdout
    )
    for kart, ordinary in zip(rows[::2], rows[1::2], strict=True):
        assert {k: v for k, v in kart.items() if k != "model"} == {
            k: v for k, v in ordinary.items() if k != "model"
        }


def test_table_in_engineering_units(cli) -> None:
    run = cli("step-steer", "reference", "--speed", "80km/h")
    assert run.exit_code == 0
    lines = run.stdout.splitlines()
    assert lines[0] == (
        "Step steer, δ0 for a steady 4 m/s² (0.408 g), ramp 0.1 s (times from t50 = T/2): "
        "Lot & Dal Bianco 2016 kart (reference)"
    )
    headers = table_headers(run.stdout)  # each column's name over its unit
    for header in (
        "steer deg",
        "yaw rate steady deg/s",
        "yaw rate overshoot %",
        "tb factor s·deg",
        "a_y steady g",
    ):
        assert header in headers
    assert "a_y peak time s" not in headers  # empty in every row


@pytest.mark.parametrize("suffix", ["png", "svg", "pdf"])
def test_plot(cli, tmp_path, suffix: str) -> None:
    path = tmp_path / f"step.{suffix}"
    run = cli("step-steer", "reference", "oversteer", "--speed", "60,100km/h", "-o", str(path))
    assert run.exit_code == 0 and run.stdout == ""
    magic = {"png": b"\x89PNG", "svg": b"<?xml", "pdf": b"%PDF"}[suffix]
    assert path.read_bytes().startswith(magic)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ("--steer", "1deg", "--lateral-acceleration", "3"),
            "--steer and --lateral-acceleration both set the steer angle: give one",
        ),
        (("--steer", "0"), "--steer '0': must not be zero (a step of nothing has no response)"),
        (("--steer", "1deg,2deg"), "--steer '1deg,2deg': give one angle"),
        (("--ramp-time", "-0.1"), "--ramp-time '-0.1': must not be negative (0 is an ideal step)"),
        (
            ("--ramp-time", "0.1m"),
            "--ramp-time: 'm' is a unit of length, not of time; expected a time (s, ms; a "
            "bare number is s)",
        ),
        (("--duration", "2"), "--duration applies to --history and plots (-o FILE.png|svg|pdf)"),
        (
            ("--history", "--time-step", "0"),
            "--time-step '0': every value must be greater than zero",
        ),
        (
            ("--history", "--duration", "0.4", "--time-step", "1e-7", "-f", "csv"),
            "--history: 8,000,002 rows (4,000,001 times per curve); at most 500,000: raise "
            "--time-step or shorten --duration",
        ),
        (
            ("--history", "--duration", "10"),
            "--format table: 20,002 rows is too many for a table "
            "(at most 10,000); use --format csv or json, or a longer --time-step",
        ),
        (
            ("-o", "x.png", "-f", "csv"),
            "-o x.png is a plot; --format csv is for data: drop one of them",
        ),
    ],
)
def test_bad_options_are_one_line_and_exit_2(cli, args, message: str) -> None:
    run = cli("step-steer", "reference", *args)
    assert (run.exit_code, run.stdout, run.stderr) == (2, "", f"kartcli: error: {message}\n")


def test_an_overshoot_of_rounding_level_has_no_peak(cli) -> None:
    """Near critical damping the reference kart's a_y overshoots by 1e-19 to 1e-10 (issue 24:
    shown as 5.551e-12 % with a peak seconds later): below the documented threshold of 1e-9
    of the steady value there is no peak time, no TB factor from it, and the overshoot is 0."""
    run = cli("step-steer", "reference", "--speed", "60:75:1", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    rows = read_csv(run.stdout)[1]
    assert len(rows) == 32
    for row in rows:
        for output in ("yaw_rate", "lateral_acceleration"):
            overshoot = number(row[f"{output}_overshoot"])
            peak = row[f"{output}_peak_time"]
            assert overshoot == 0 or overshoot > transient.OVERSHOOT_THRESHOLD, row
            assert (peak == "") is (overshoot == 0), row
        assert (row["tb_factor"] == "") is (row["yaw_rate_peak_time"] == "")
    kart = {number(r["speed"]): r for r in rows if r["model"] == "kart"}
    for u in (61.0, 62.0, 63.0):  # 5.5e-19, 3.3e-13 and 8.7e-11 before
        assert kart[u]["lateral_acceleration_peak_time"] == ""
        assert kart[u]["lateral_acceleration_overshoot"] == "0.0"
    table = cli("step-steer", "reference", "--speed", "60:75:1").stdout
    assert "e-1" not in table and "e-2" not in table
