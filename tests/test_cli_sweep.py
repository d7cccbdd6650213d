"""`kartcli sweep`: grids, figures, models, formats, streaming."""

from __future__ import annotations

import json

import numpy as np
import polars as pl
import pytest

from kartcli import dynamics
from kartcli.analysis import sweep
from kartcli.analysis.figures import FIGURES
from kartcli.cli import writers
from kartcli.inputs.karts import load_kart
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import maybe_number, number, read_csv, same_stem


def test_grid_is_the_cartesian_product_in_vary_order(cli) -> None:
    run = cli(
        "sweep",
        "reference",
        "oversteer",
        "--vary",
        "speed=10:30:10",
        "--vary",
        "rear_track=1.1,1.2",
        "--figures",
        "understeer_gradient,stable",
        "-f",
        "csv",
    )
    assert run.exit_code == 0
    assert run.stderr == (
        "kartcli: warning: oversteer (ordinary): points at or above the critical speed: 2 of 6 "
        "(from 30 m/s, 108 km/h); no steady turn can be held there, so the values "
        "of understeer_gradient there describe turns that cannot be reached\n"
    )
    header, rows = read_csv(run.stdout)
    assert header == ["config", "speed", "rear_track", "model", "understeer_gradient", "stable"]
    assert len(rows) == 2 * 3 * 2 * 2
    keys = [(r["config"], number(r["speed"]), number(r["rear_track"]), r["model"]) for r in rows]
    expected = [
        (c, s, t, m)
        for c in ("reference", "oversteer")
        for s in (10.0, 20.0, 30.0)
        for t in (1.1, 1.2)
        for m in ("kart", "ordinary")
    ]
    assert keys == expected
    for row in rows:
        base = load_kart(row["config"], {"rear_track": row["rear_track"]}).kart
        kart = base if row["model"] == "kart" else base.ordinary()
        u = number(row["speed"])
        assert number(row["understeer_gradient"]) == dynamics.understeer_gradient(
            kart, Manoeuvre.CONSTANT_SPEED, speed=u
        )
        assert row["stable"] == str(bool(dynamics.modes(kart, u).stable)).lower()


def test_every_figure_against_the_core(cli) -> None:
    run = cli("sweep", "oversteer", "--vary", "speed=5,25,45", "--model", "kart", "-f", "csv")
    header, rows = read_csv(run.stdout)
    assert header[:3] == ["config", "speed", "model"]
    # the transient figures solve a step test per point, the limit figures the nonlinear
    # model's branch to its fold: only when named (below; tests/test_cli_limit.py)
    assert header[3:] == [
        name for name, figure in FIGURES.items() if not (figure.transient or figure.nonlinear)
    ]
    kart = load_kart("oversteer").kart
    for row in rows:
        u = number(row["speed"])
        modes = dynamics.modes(kart, u)
        expected = {
            "understeer_gradient": dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, u),
            "intercept": 0.0,
            "locked_axle_coefficient": dynamics.locked_axle_coefficient(kart),
            "critical_speed": dynamics.critical_speed(kart),
            "neutral_steer_speed": dynamics.neutral_steer_speed(kart),
            "characteristic_speed": None,
            "trace": modes.trace,
            "determinant": modes.determinant,
            "natural_frequency": modes.natural_frequency,
            "damping_ratio": modes.damping_ratio,
            "yaw_rate_gain": dynamics.yaw_rate_gain(kart, u),
            "lateral_acceleration_gain": dynamics.lateral_acceleration_gain(kart, u),
        }
        for name, value in expected.items():
            got = maybe_number(row[name])
            if value is None or np.isnan(value):
                assert got is None, name
            else:
                assert got == value, name
        assert row["stable"] == ("true" if u < 36.4 else "false")


def test_constant_radius_and_steer_figures_need_their_variable(cli) -> None:
    run = cli(
        "sweep",
        "reference",
        "-m",
        "constant-radius",
        "--vary",
        "radius=10,20",
        "--figures",
        "understeer_gradient,intercept",
        "-f",
        "csv",
    )
    _, rows = read_csv(run.stdout)
    KR = dynamics.locked_axle_coefficient(load_kart("reference").kart)
    assert [number(r["intercept"]) for r in rows] == [KR / 10, 0.0, KR / 20, 0.0]
    missing = cli("sweep", "reference", "-m", "constant-steer", "--figures", "intercept")
    assert missing.exit_code == 1
    assert missing.stderr == (
        "kartcli: error: --figures intercept: needs steer_angle for "
        "--manoeuvre constant-steer; add --vary steer_angle=..., e.g. --vary steer_angle=1:3:1deg\n"
    )


def test_varying_a_placement_replaces_the_files(cli) -> None:
    run = cli(
        "sweep",
        "reference",
        "--vary",
        "rear_weight_fraction=55:65:5 %",
        "--figures",
        "critical_speed",
        "--model",
        "ordinary",
        "-f",
        "csv",
    )
    _, rows = read_csv(run.stdout)
    assert [number(r["rear_weight_fraction"]) for r in rows] == [0.55, 0.60, 0.65]
    speeds = []
    for row in rows:
        kart = load_kart("reference", {"rear_weight_fraction": row["rear_weight_fraction"]}).kart
        assert kart.rear_weight_fraction == number(row["rear_weight_fraction"])
        speeds.append(maybe_number(row["critical_speed"]))
        expected = dynamics.critical_speed(kart.ordinary())
        assert speeds[-1] == (None if np.isnan(expected) else expected)
    assert speeds[0] is None and speeds[2] is not None  # moving G back makes it oversteer


def test_json_and_parquet_hold_the_same_rows_as_csv(cli, tmp_path) -> None:
    args = ("sweep", "oversteer", "--vary", "speed=10:40:10", "--vary", "mass=150,170")
    _, rows = read_csv(cli(*args, "-f", "csv").stdout)
    objects = json.loads(cli(*args, "-f", "json").stdout)
    assert len(objects) == len(rows) == 16
    target = tmp_path / "sweep.parquet"
    assert cli(*args, "-f", "parquet", "-o", str(target)).exit_code == 0
    frame = pl.read_parquet(target)
    assert frame.columns == list(rows[0]) == list(objects[0])
    # plain strings for Parquet readers (CSV and JSON are written from an Enum)
    assert frame.schema["config"] == frame.schema["model"] == pl.String
    for csv_row, json_row, parquet_row in zip(
        rows, objects, frame.iter_rows(named=True), strict=True
    ):
        for name, cell in csv_row.items():
            if name in ("config", "model"):
                assert cell == json_row[name] == parquet_row[name]
            elif name == "stable":
                assert (cell == "true") is json_row[name] is parquet_row[name]
            else:
                assert maybe_number(cell) == json_row[name] == parquet_row[name]


def test_config_labels_repeated_and_by_path_in_every_format(cli, tmp_path) -> None:
    monday, tuesday = same_stem(tmp_path, "oversteer", "seat-forward")
    args = ("sweep", monday, "reference", tuesday, "reference", "--vary", "speed=5,9")
    expected = [monday] * 4 + ["reference"] * 4 + [tuesday] * 4 + ["reference"] * 4
    for fmt in ("csv", "json", "parquet"):
        target = tmp_path / f"grid.{fmt}"
        assert cli(*args, "-f", fmt, "-o", str(target)).exit_code == 0
        if fmt == "csv":
            labels = [r["config"] for r in read_csv(target.read_text())[1]]
        elif fmt == "json":
            labels = [o["config"] for o in json.loads(target.read_text())]
        else:
            labels = pl.read_parquet(target)["config"].to_list()
        assert labels == expected, fmt


def test_streams_in_chunks(cli, monkeypatch) -> None:
    whole = cli("sweep", "reference", "--vary", "speed=1:100:1", "-f", "csv").stdout
    monkeypatch.setattr(sweep, "CHUNK_POINTS", dict.fromkeys(sweep.CHUNK_POINTS, 7))
    assert cli("sweep", "reference", "--vary", "speed=1:100:1", "-f", "csv").stdout == whole
    chunked_json = cli("sweep", "reference", "--vary", "speed=1:100:1", "-f", "json").stdout
    assert len(json.loads(chunked_json)) == 200


def test_point_limit_and_table_limit(cli) -> None:
    big = cli(
        "sweep",
        "reference",
        "--vary",
        "speed=1:1000:1",
        "--vary",
        "mass=100:199:1",
        "--max-points",
        "50000",
    )
    assert big.exit_code == 2
    assert big.stderr == (
        "kartcli: error: --vary: the grid has 100,000 points; at most 50,000 "
        "allowed (raise --max-points)\n"
    )
    table = cli("sweep", "reference", "--vary", "speed=1:10000:1")
    assert table.exit_code == 2 and "use --format csv or parquet" in table.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--vary", "sped=1,2"],
            "--vary sped: not a variable; expected a numeric kart-file key, a tyre coefficient "
            "(rear_tyre.pDy1) or speed, radius, steer_angle, lateral_acceleration (did you "
            "mean 'speed'?)",
        ),
        (["--vary", "speed=0:10:1"], "--vary speed: every speed must be greater than zero"),
        (["--vary", "speed=1:10:0"], "--vary speed '1:10:0': the step must not be zero"),
        (["--vary", "mass=-10:10:10"], "--vary mass: must be greater than zero"),
        (["--vary", "speed"], "--vary 'speed': expected NAME=SPEC, e.g. --vary speed=5:40:5"),
        (["--vary", "speed=1,2", "--vary", "speed=3"], "--vary speed: given twice"),
        (
            ["--vary", "rear_weight_fraction=0.6", "--vary", "cg_to_rear_axle=0.4"],
            "--vary: rear_weight_fraction and cg_to_rear_axle both place G; vary only one",
        ),
        (
            ["--vary", "rear_slip_stiffness=1e4", "--vary", "rear_tyre_slip_stiffness=5e3"],
            "--vary: rear_slip_stiffness and rear_tyre_slip_stiffness both give "
            "rear_slip_stiffness; vary only one",
        ),
        (
            ["--vary", "cg_to_front_axle=0.5,2"],
            "--vary cg_to_front_axle: puts G outside the wheelbase",
        ),
        (["--vary", "speed=1", "--figures", "grip"], "--figures grip: unknown figure"),
        (["--vary", "speed=1", "-f", "parquet"], "--format parquet needs -o FILE"),
        (["--vary", "rear_track=1,2m,3kg"], "--vary rear_track: 'kg' is a unit of mass"),
    ],
)
def test_bad_sweeps(cli, args: list[str], message: str) -> None:
    run = cli("sweep", "reference", *args)
    assert run.exit_code == 2, run.stderr
    assert run.stdout == ""
    assert message in run.stderr and len(run.stderr.splitlines()) == 1


def test_sweep_warns_beyond_the_small_angle_range(cli) -> None:
    run = cli(
        "sweep",
        "reference",
        "-m",
        "constant-steer",
        "--vary",
        "steer_angle=1:15:1deg",
        "--figures",
        "intercept",
        "-f",
        "csv",
    )
    assert run.exit_code == 0
    assert run.stderr.splitlines() == [
        "kartcli: warning: a steer angle of 15 deg is beyond the small-angle range of the "
        "linear model (|δ| ≤ 10 deg)",
        "kartcli: warning: α1 − α2 reaches 5.03 deg, beyond the small-slip range of the "
        "linear model (|α1 − α2| ≤ 5 deg)",
    ]


def test_progress_bar_on_a_terminal_stderr(cli, monkeypatch) -> None:
    import sys

    monkeypatch.setattr(writers, "PROGRESS_POINTS", 10)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    run = cli("sweep", "reference", "--vary", "speed=1:100:1", "-f", "csv")
    plain = cli("sweep", "reference", "--vary", "speed=1:99:1", "-f", "csv")
    assert run.stdout.startswith(plain.stdout)  # the bar never touches stdout
    assert len(read_csv(run.stdout)[1]) == 200


def test_no_progress_bar_when_stderr_is_not_a_terminal(cli, monkeypatch) -> None:
    monkeypatch.setattr(writers, "PROGRESS_POINTS", 10)
    run = cli("sweep", "reference", "--vary", "speed=1:100:1", "-f", "csv")
    assert run.stderr == ""


def test_transient_figures_when_named_against_the_core(cli) -> None:
    from kartcli.dynamics import transient

    step = [n for n in sweep.STEP_FIGURES]
    frequency = [n for n, f in FIGURES.items() if f.transient and n not in step]
    run = cli(
        "sweep",
        "oversteer",
        "--vary",
        "speed=10,30,40",
        "--vary",
        "rear_track=1.1,1.2",
        "--figures",
        ",".join(step + frequency),
        "--ramp-time",
        "0.05",
        "--lateral-acceleration",
        "3",
        "-f",
        "csv",
    )
    assert run.exit_code == 0
    header, rows = read_csv(run.stdout)
    assert header == ["config", "speed", "rear_track", "model", *step, *frequency]
    for row in rows:
        base = load_kart("oversteer", {"rear_track": row["rear_track"]}).kart
        kart = base if row["model"] == "kart" else base.ordinary()
        u = number(row["speed"])
        delta_0 = transient.steer_for_lateral_acceleration(kart, u, 3.0)
        test = transient.step_steer(kart, u, delta_0, 0.05)
        response = transient.frequency_response(kart, u)
        expected = {"tb_factor": test.tb_factor}
        for output in ("yaw_rate", "lateral_acceleration"):
            for metric in ("response_time", "peak_time", "overshoot"):
                expected[f"{output}_{metric}"] = getattr(getattr(test, output), metric)
            for metric in ("resonance_frequency", "peak_ratio", "phase_1hz", "bandwidth"):
                expected[f"{output}_{metric}"] = getattr(getattr(response, output), metric)
        for name, value in expected.items():
            got = maybe_number(row[name])
            assert got == (None if np.isnan(value) else pytest.approx(float(value), rel=1e-15))
    # 40 m/s is above the critical speed of both vehicles (36.4 and 29.9 m/s at 1.2 m)
    assert all(row[n] == "" for row in rows if number(row["speed"]) == 40 for n in step)
    lines = run.stderr.splitlines()
    assert len(lines) == 2 and all(
        "no steady state at or above the critical speed" in line for line in lines
    )
    assert lines[0].startswith("kartcli: warning: oversteer (kart): ")
    assert lines[0].endswith(f"the values of {', '.join(step + frequency)} are empty there")


def test_transient_options_need_their_figures(cli) -> None:
    run = cli(
        "sweep",
        "reference",
        "--vary",
        "speed=10",
        "--figures",
        "damping_ratio",
        "--lateral-acceleration",
        "3",
    )
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: --lateral-acceleration applies to the figures tb_factor only\n"
    )


def test_a_sweep_varies_lateral_acceleration_and_the_differential_keys(cli) -> None:
    run = cli(
        "sweep",
        "formula-viscous",
        "--vary",
        "differential_viscous_coefficient=0,50,1e12",
        "--vary",
        "speed=20",
        "--vary",
        "lateral_acceleration=4",
        "--figures",
        "understeer_gradient,locked_axle_coefficient,locking_factor",
        "-m",
        "constant-radius",
        "--model",
        "kart",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    base = load_kart("formula-viscous")
    for row in rows:
        c = number(row["differential_viscous_coefficient"])
        kart = load_kart("formula-viscous", {"differential_viscous_coefficient": c}).kart
        assert number(row["understeer_gradient"]) == dynamics.understeer_gradient(
            kart, Manoeuvre.CONSTANT_RADIUS, speed=20.0, lateral_acceleration=4.0
        )
        assert number(row["locking_factor"]) == dynamics.locking_factor(kart, 20.0)
    factors = [number(r["locking_factor"]) for r in rows]
    assert factors[0] == 0.0 and 0 < factors[1] < factors[2] < 1
    assert factors[2] == pytest.approx(1.0, abs=1e-9)
    assert base.kart.differential.value == "viscous"


def test_a_figure_a_differential_cannot_compute_on_the_grid(cli) -> None:
    # named: refused with the variable to vary (exit 1, as a figure without its variable)
    run = cli(
        "sweep", "formula-clutch", "--vary", "speed=20,40", "--figures", "understeer_gradient"
    )
    assert run.exit_code == 1 and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: --figures understeer_gradient: formula-clutch: the understeer gradient "
        "of constant-speed with a clutch differential needs lateral_acceleration or radius; add "
        "--vary lateral_acceleration=...\n"
    )
    # by default: left out, for every config of the run
    run = cli("sweep", "formula-clutch", "reference", "--vary", "speed=20,40", "-f", "csv")
    header, _ = read_csv(run.stdout)
    assert "understeer_gradient" not in header and "critical_speed" in header
    run = cli("sweep", "reference", "--vary", "speed=20,40", "-f", "csv")
    assert "understeer_gradient" in read_csv(run.stdout)[0]
