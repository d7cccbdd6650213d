"""`kartcli montecarlo`: rows, formats, seeds, samples out, histograms and errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from kartcli import dynamics
from kartcli.inputs.karts import kart_from_keys, load_kart
from tests.conftest import maybe_number, number, read_csv

STIFFNESSES = (
    "--tolerance",
    "front_cornering_stiffness=±15%",
    "--tolerance",
    "rear_cornering_stiffness=±15%",
)


def test_rows_columns_and_order(cli) -> None:
    run = cli(
        "montecarlo", "oversteer", *STIFFNESSES, "--samples", "2000", "--seed", "1", "-f", "csv"
    )
    assert run.exit_code == 0 and run.stderr == ""
    header, rows = read_csv(run.stdout)
    assert header == [
        "config",
        "model",
        "figure",
        "mean",
        "std",
        "p05",
        "p50",
        "p95",
        "undefined_fraction",
    ]
    figures = [r["figure"] for r in rows[::2]]
    assert figures == [
        "understeer_gradient@u=15",
        "understeer_gradient_ordinary",
        "neutral_steer_speed",
        "critical_speed",
        "damping_ratio@u=15",
        "oversteer@u=15",
        "unstable@u=15",
    ]
    assert [r["model"] for r in rows] == ["kart", "ordinary"] * 7
    by = {(r["model"], r["figure"]): r for r in rows}
    # the ordinary vehicle has no neutral-steer speed in any sample
    nothing = by["ordinary", "neutral_steer_speed"]
    assert nothing["mean"] == nothing["p50"] == "" and number(nothing["undefined_fraction"]) == 1
    # events: a probability and its spread, no quantiles
    event = by["kart", "unstable@u=15"]
    assert event["p05"] == event["p50"] == event["p95"] == "" and event["mean"] == "0.0"
    # K0 is the ordinary vehicle's K at any speed
    assert (
        by["ordinary", "understeer_gradient@u=15"]["mean"]
        == by["kart", "understeer_gradient_ordinary"]["mean"]
    )
    # quantiles in order, within the extremes a ±15 % study can reach
    for row in rows:
        if row["p05"]:
            assert number(row["p05"]) <= number(row["p50"]) <= number(row["p95"])
    kart = load_kart("oversteer").kart
    u_cr = by["kart", "critical_speed"]
    nominal = dynamics.critical_speed(kart)
    assert number(u_cr["p05"]) < nominal < number(u_cr["p95"])


def test_json_and_csv_agree_and_the_table_is_in_engineering_units(cli) -> None:
    args = ("montecarlo", "oversteer", *STIFFNESSES, "--samples", "3000", "--seed", "9")
    _, rows = read_csv(cli(*args, "-f", "csv").stdout)
    records = json.loads(cli(*args, "-f", "json").stdout)
    for row, record in zip(rows, records, strict=True):
        for key, cell in row.items():
            text = key in ("config", "model", "figure")
            assert record[key] == (cell if text else maybe_number(cell))
    table = cli(*args).stdout
    assert "seed 9" in table and "3,000 samples" in table
    speed = next(r for r in records if r["figure"] == "critical_speed" and r["model"] == "kart")
    line = next(t for t in table.splitlines() if "critical_speed" in t and "│ kart" in t)
    assert "km/h" in line and f"{speed['p50'] * 3.6:.4g}" in line
    event = next(r for r in records if r["figure"] == "oversteer@u=15" and r["model"] == "kart")
    line = next(t for t in table.splitlines() if "oversteer@u=15" in t and "│ kart" in t)
    assert "%" in line and f"{event['mean'] * 100:.4g}" in line


def test_a_figure_named_with_its_manoeuvre_is_shown_in_its_columns_unit(cli) -> None:
    args = (
        "montecarlo", "reference", "--tolerance", "mass=±1kg", "--samples", "100", "--seed", "1",
        "--model", "kart", "--figures", "understeer_gradient_constant_steer",
    )  # fmt: skip
    (record,) = json.loads(cli(*args, "-f", "json").stdout)
    line = next(t for t in cli(*args).stdout.splitlines() if "constant_steer" in t)
    deg_per_g = 9.80665 * 180 / math.pi
    assert "deg/g" in line and f"{record['p50'] * deg_per_g:.4g}" in line


def test_a_figure_named_with_a_manoeuvre_that_needs_a_speed_takes_speed(cli) -> None:
    common = ("--tolerance", "mass=±1kg", "--samples", "100", "--seed", "1", "-f", "csv")
    named = cli("montecarlo", "reference", *common, "--speed", "10,20",
                "--figures", "understeer_gradient_constant_speed")  # fmt: skip
    plain = cli("montecarlo", "reference", *common, "--speed", "10,20",
                "--figures", "understeer_gradient")  # fmt: skip
    assert (named.exit_code, plain.exit_code) == (0, 0), named.stderr
    assert named.stdout == plain.stdout
    assert [r["figure"] for r in read_csv(named.stdout)[1]] == [
        "understeer_gradient@u=10", "understeer_gradient@u=10",
        "understeer_gradient@u=20", "understeer_gradient@u=20",
    ]  # fmt: skip


def test_the_same_seed_gives_the_same_output_and_another_does_not(cli) -> None:
    args = ("montecarlo", "oversteer", *STIFFNESSES, "--samples", "70000", "-f", "csv")
    first = cli(*args, "--seed", "123")
    assert first.stdout == cli(*args, "--seed", "123").stdout
    assert first.stdout != cli(*args, "--seed", "124").stdout
    # the tolerances in another order draw the same samples
    swapped = (*STIFFNESSES[2:], *STIFFNESSES[:2])
    again = cli(
        "montecarlo", "oversteer", *swapped, "--samples", "70000", "-f", "csv", "--seed", "123"
    )
    assert again.stdout == first.stdout


def test_without_a_seed_the_seed_is_printed_and_repeats_the_run(cli) -> None:
    args = ("montecarlo", "reference", "--tolerance", "mass=±5kg", "--samples", "500", "-f", "csv")
    run = cli(*args)
    assert run.exit_code == 0
    (line,) = run.stderr.splitlines()
    assert line.startswith("kartcli: seed ") and line.endswith("to repeat this run)")
    seed = line.split()[2]
    assert cli(*args, "--seed", seed).stdout == run.stdout


def test_speeds_events_and_registry_figures(cli) -> None:
    run = cli(
        "montecarlo", "oversteer", *STIFFNESSES, "--samples", "4000", "--seed", "2",
        "--speed", "90,120km/h", "--figures", "natural_frequency,stable,unstable", "-f", "json",
    )  # fmt: skip
    records = json.loads(run.stdout)
    names = list(dict.fromkeys(r["figure"] for r in records))
    assert names == [
        "natural_frequency@u=90km/h",
        "natural_frequency@u=120km/h",
        "stable@u=90km/h",
        "stable@u=120km/h",
        "unstable@u=90km/h",
        "unstable@u=120km/h",
    ]
    by = {(r["model"], r["figure"]): r for r in records}
    # straight running is stable exactly when the critical speed is above the speed
    for model in ("kart", "ordinary"):
        for u in ("90km/h", "120km/h"):
            stable, unstable = by[model, f"stable@u={u}"], by[model, f"unstable@u={u}"]
            assert stable["mean"] + unstable["mean"] == pytest.approx(1, abs=1e-12)
    # ωn exists where straight running is stable, so its undefined share is the unstable one
    high = by["kart", "natural_frequency@u=120km/h"]
    assert high["undefined_fraction"] == pytest.approx(by["kart", "unstable@u=120km/h"]["mean"])
    # the warning counts the samples whose steady turn at 120 km/h cannot be held: none here,
    # as no figure of a steady turn was asked for
    assert "critical speed" not in run.stderr


def test_steady_figures_beyond_a_samples_critical_speed_are_warned_of(cli) -> None:
    run = cli(
        "montecarlo",
        "oversteer",
        *STIFFNESSES,
        "--samples",
        "5000",
        "--seed",
        "4",
        "--speed",
        "120km/h",
        "-f",
        "json",
    )
    assert run.exit_code == 0
    unstable = {
        r["model"]: r["mean"] for r in json.loads(run.stdout) if r["figure"].startswith("unstable")
    }
    lines = run.stderr.splitlines()
    assert len(lines) == 2
    for line, model in zip(lines, ("kart", "ordinary"), strict=True):
        assert line.startswith(f"kartcli: warning: oversteer ({model}): points at or above")
        count = int(line.split(": ")[4].split(" of ")[0].replace(",", ""))
        assert count == round(unstable[model] * 5000)


def test_a_placement_tolerance_places_g_that_way(cli, tmp_path) -> None:
    """reference places G by cg_to_rear_axle; a tolerance on the weight split keeps the
    wheelbase and draws the split."""
    import polars as pl

    path = tmp_path / "s.csv"
    run = cli(
        "montecarlo", "reference", "--tolerance", "rear_weight_fraction=±0.02",
        "--samples", "3000", "--seed", "8", "--samples-out", str(path), "--model", "kart",
        "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    frame = pl.read_csv(path)
    f = frame["rear_weight_fraction"].to_numpy()
    nominal = 0.645 / 1.045
    assert np.all(np.abs(f - nominal) <= 0.02) and f.std() > 0.01
    # K0 of each sample from its weight split alone
    kart = kart_from_keys(
        mass=165.0, yaw_inertia=25.0, wheelbase=1.045, rear_weight_fraction=f,
        rear_track=1.2, front_cornering_stiffness=25000.0, rear_cornering_stiffness=42000.0,
        rear_slip_stiffness=24000.0,
    )  # fmt: skip
    k0 = frame["understeer_gradient_ordinary"].to_numpy()
    assert np.array_equal(k0, dynamics.understeer_gradient_ordinary(kart))


def test_samples_out_csv(cli, tmp_path) -> None:
    path = tmp_path / "samples.csv"
    run = cli(
        "montecarlo", "oversteer", *STIFFNESSES, "--samples", "10", "--seed", "3",
        "--samples-out", str(path), "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0
    header, rows = read_csv(path.read_text())
    assert header == [
        "config",
        "sample",
        "model",
        "front_cornering_stiffness",
        "rear_cornering_stiffness",
        "understeer_gradient@u=15",
        "understeer_gradient_ordinary",
        "neutral_steer_speed",
        "critical_speed",
        "damping_ratio@u=15",
        "oversteer@u=15",
        "unstable@u=15",
    ]
    assert [(r["sample"], r["model"]) for r in rows[:4]] == [
        ("0", "kart"),
        ("0", "ordinary"),
        ("1", "kart"),
        ("1", "ordinary"),
    ]
    assert len(rows) == 20 and rows[1]["neutral_steer_speed"] == ""
    assert {r["oversteer@u=15"] for r in rows} <= {"true", "false"}
    first = rows[0]
    kart = load_kart(
        "oversteer",
        {
            "front_cornering_stiffness": first["front_cornering_stiffness"],
            "rear_cornering_stiffness": first["rear_cornering_stiffness"],
        },
    ).kart
    assert number(first["critical_speed"]) == dynamics.critical_speed(kart)


@pytest.mark.slow
def test_histograms(cli, tmp_path) -> None:
    path = tmp_path / "h.png"
    run = cli(
        "montecarlo",
        "oversteer",
        *STIFFNESSES,
        "--samples",
        "3000",
        "--seed",
        "1",
        "-o",
        str(path),
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    assert path.read_bytes().startswith(b"\x89PNG")
    # the rows still go to stdout
    assert run.stdout.startswith("config,model,figure")
    svg = tmp_path / "h.svg"
    assert (
        cli(
            "montecarlo",
            "oversteer",
            *STIFFNESSES,
            "--samples",
            "300",
            "--seed",
            "1",
            "-o",
            str(svg),
        ).exit_code
        == 0
    )
    assert b"<svg" in svg.read_bytes()


def test_rows_to_a_file(cli, tmp_path) -> None:
    path = tmp_path / "rows.csv"
    args = ("montecarlo", "oversteer", *STIFFNESSES, "--samples", "300", "--seed", "1", "-f", "csv")
    assert cli(*args, "-o", str(path)).stdout == ""
    assert path.read_text() == cli(*args).stdout


def test_redrawn_samples_are_warned_of(cli) -> None:
    run = cli(
        "montecarlo", "oversteer", "--tolerance", "rear_weight_fraction=±0.3",
        "--distribution", "normal", "--samples", "20000", "--seed", "1", "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0
    line, beyond = run.stderr.splitlines()
    assert beyond.startswith("kartcli: warning: oversteer (ordinary): points at or above")
    assert line.startswith("kartcli: warning: oversteer: ")
    assert "were redrawn because their first draw made no valid kart" in line
    count = int(line.split(": ")[3].split(" of ")[0].replace(",", ""))
    assert line.endswith(
        "(rear_weight_fraction must lie strictly between 0 and 1 (0 % and 100 %): "
        f"{count:,}); the distributions are truncated there"
    )
    from scipy import stats

    outside = stats.norm(0.6316, 0.3).cdf(0) + stats.norm(0.6316, 0.3).sf(1)
    assert abs(count / 20000 - outside) < 4 * math.sqrt(outside * (1 - outside) / 20000)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((), "montecarlo needs at least one --tolerance KEY=±SPEC"),
        (
            ("--tolerance", "mas=±5kg"),
            "--tolerance mas: not a numeric kart-file key (did you mean 'mass'?)",
        ),
        (("--tolerance", "name=±5"), "--tolerance name: not a numeric kart-file key"),
        (
            ("--tolerance", "cg_height=±5mm"),
            "--tolerance cg_height: the model does not use cg_height",
        ),
        (("--tolerance", "mass"), "--tolerance 'mass': expected KEY=±SPEC"),
        (("--tolerance", "mass=±five"), "--tolerance mass: expected ±AMOUNT such as ±20% or ±15mm"),
        (("--tolerance", "mass=±5mm"), "--tolerance mass: 'mm' is a unit of length, not of mass"),
        (("--tolerance", "mass=±0%"), "--tolerance mass: the tolerance must be greater than zero"),
        (("--tolerance", "mass=±1kg", "--tolerance", "mass=±2kg"), "--tolerance mass: given twice"),
        (
            ("--tolerance", "rear_weight_fraction=±0.01", "--tolerance", "cg_to_rear_axle=±5mm"),
            "rear_weight_fraction and cg_to_rear_axle both place G",
        ),
        (("--tolerance", "mass=±1kg", "--samples", "1"), "--samples 1: expected 2 to 100,000,000"),
        (("--tolerance", "mass=±1kg", "--seed", "-1"), "--seed -1: expected a whole number"),
        (("--tolerance", "mass=±1kg", "--speed", "0"), "--speed '0': every value must be greater"),
        (
            ("--tolerance", "mass=±1kg", "--figures", "critical_sped"),
            "unknown figure (did you mean 'critical_speed'?)",
        ),
        (
            ("--tolerance", "mass=±1kg", "--figures", "oversteer,oversteer"),
            "--figures: a figure is listed twice",
        ),
        (
            ("--tolerance", "mass=±1kg", "--samples-out", "x.txt"),
            "--samples-out x.txt: expected a .parquet or .csv",
        ),
        (
            ("--tolerance", "rear_weight_fraction=±500"),
            "of the draws for oversteer make no valid kart",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_2(cli, args: tuple[str, ...], message: str) -> None:
    run = (
        cli("montecarlo", "oversteer", *args, "--seed", "1")
        if "--seed" not in args
        else cli("montecarlo", "oversteer", *args)
    )
    assert run.exit_code == 2, run.stderr
    assert run.stdout == ""
    (line,) = run.stderr.splitlines()
    assert line.startswith("kartcli: error: ") and message in line


def test_relative_tolerance_of_a_key_at_zero_is_refused(cli) -> None:
    run = cli(
        "montecarlo",
        "reference",
        "--set",
        "rear_slip_stiffness=0",
        "--tolerance",
        "rear_slip_stiffness=±10%",
        "--seed",
        "1",
    )
    assert run.exit_code == 2
    assert (
        "rear_slip_stiffness is 0 in reference, so a relative tolerance varies nothing"
        in run.stderr
    )
    absolute = cli(
        "montecarlo",
        "reference",
        "--set",
        "rear_slip_stiffness=0",
        "--tolerance",
        "rear_slip_stiffness=±1000N",
        "--samples",
        "100",
        "--seed",
        "1",
        "-f",
        "csv",
    )
    assert absolute.exit_code == 0
    assert "were redrawn" in absolute.stderr  # half the draws are negative


def test_nothing_is_written_when_a_path_is_bad(cli, tmp_path) -> None:
    missing = tmp_path / "no" / "s.parquet"
    run = cli("montecarlo", "oversteer", *STIFFNESSES, "--seed", "1", "--samples-out", str(missing))
    assert run.exit_code == 2 and "does not exist" in run.stderr and run.stdout == ""


def test_stiffnesses_from_tyre_blocks_move_with_each_samples_load(cli, tmp_path) -> None:
    """With Magic Formula tyre blocks, a sample's mass sets its tyres' loads and so its
    stiffnesses: each sample is the kart `--set mass=...` gives."""
    import polars as pl

    path = tmp_path / "s.csv"
    config = "docs/examples/club-kart-tyres.yaml"
    run = cli(
        "montecarlo", config, "--tolerance", "mass=±10%", "--samples", "50", "--seed", "6",
        "--samples-out", str(path), "--model", "kart", "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    frame = pl.read_csv(path)
    for row in frame.head(5).iter_rows(named=True):
        kart = load_kart(config, {"mass": row["mass"]}).kart
        assert row["understeer_gradient_ordinary"] == dynamics.understeer_gradient_ordinary(kart)
        assert row["critical_speed"] is None or row["critical_speed"] == dynamics.critical_speed(
            kart
        )
    assert frame["understeer_gradient_ordinary"].to_numpy().std() > 0


def test_a_tolerance_per_tyre_on_a_kart_given_per_axle(cli, tmp_path) -> None:
    """reference gives C1 for the axle; ±500 N/rad on one tyre's stiffness is ±1000 on the
    axle's."""
    import polars as pl

    path = tmp_path / "s.csv"
    run = cli(
        "montecarlo", "reference", "--tolerance", "front_tyre_cornering_stiffness=±500N/rad",
        "--samples", "2000", "--seed", "6", "--samples-out", str(path), "--model", "kart",
        "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    frame = pl.read_csv(path)
    per_tyre = frame["front_tyre_cornering_stiffness"].to_numpy()
    assert per_tyre.min() >= 12000 and per_tyre.max() < 13000
    kart = kart_from_keys(
        mass=165.0, yaw_inertia=25.0, wheelbase=1.045, cg_to_rear_axle=0.4, rear_track=1.2,
        front_cornering_stiffness=2 * per_tyre, rear_cornering_stiffness=42000.0,
        rear_slip_stiffness=24000.0,
    )  # fmt: skip
    assert np.array_equal(
        frame["understeer_gradient_ordinary"].to_numpy(),
        dynamics.understeer_gradient_ordinary(kart),
    )
    both = cli(
        "montecarlo", "reference", "--tolerance", "front_tyre_cornering_stiffness=±1%",
        "--tolerance", "front_cornering_stiffness=±1%", "--seed", "1",
    )  # fmt: skip
    assert both.exit_code == 2
    assert "front_tyre_cornering_stiffness and front_cornering_stiffness both give" in both.stderr


def test_a_differential_varied_and_a_figure_at_a_point_on_its_line(cli) -> None:
    run = cli(
        "montecarlo",
        "formula-clutch",
        "--tolerance",
        "differential_preload=±50%",
        "--samples",
        "4000",
        "--seed",
        "3",
        "--model",
        "kart",
        "--figures",
        "understeer_gradient@u=20@ay=3,lock_radius",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    by = {r["figure"]: r for r in rows}
    kart = load_kart("formula-clutch").kart
    # R = u²/a_y = 133 m: locked where R_lock (111 m at 150 N m) is below it, slipping above
    low, high = (
        dynamics.understeer_gradient(
            load_kart("formula-clutch", {"differential_preload": tp}).kart,
            dynamics.Manoeuvre.CONSTANT_SPEED,
            speed=20.0,
            lateral_acceleration=3.0,
        )
        for tp in (75.0, 225.0)
    )
    assert low == dynamics.understeer_gradient_ordinary(kart) and high > low
    assert low < number(by["understeer_gradient@u=20@ay=3"]["mean"]) < high
    assert number(by["lock_radius"]["p50"]) == pytest.approx(
        float(dynamics.lock_radius(kart)), rel=0.05
    )
    run = cli(
        "montecarlo",
        "formula-clutch",
        "--tolerance",
        "differential_preload=±50%",
        "--samples",
        "100",
        "--seed",
        "3",
    )
    assert run.exit_code == 2
    assert run.stderr == (
        "kartcli: error: formula-clutch: the understeer gradient of constant-speed with a "
        "clutch differential needs lateral_acceleration or radius; write it into the "
        "figure's name in --figures (@ay=VALUE or @R=VALUE)\n"
    )


def test_a_figure_with_a_lateral_acceleration_written_in_takes_the_speeds_of_speed(cli) -> None:
    args = ("formula-clutch", "--tolerance", "differential_preload=±50%", "--samples", "200")
    common = ("--seed", "3", "--model", "kart", "-f", "csv")
    run = cli(
        "montecarlo", *args, *common, "--speed", "20,30", "--figures", "understeer_gradient@ay=3"
    )
    assert run.exit_code == 0, run.stderr
    written = cli(
        "montecarlo",
        *args,
        *common,
        "--figures",
        "understeer_gradient@u=20@ay=3,understeer_gradient@u=30@ay=3",
    )
    assert written.exit_code == 0, written.stderr
    assert [r["figure"] for r in read_csv(run.stdout)[1]] == [
        "understeer_gradient@u=20@ay=3",
        "understeer_gradient@u=30@ay=3",
    ]
    assert run.stdout == written.stdout
    # a radius written in with the lateral acceleration is not replaced by --speed's values
    radius = "understeer_gradient@R=30@ay=3"
    whole = cli("montecarlo", *args, *common, "--speed", "20,30", "--figures", radius)
    assert (whole.exit_code, whole.stdout) == (1, "")
    assert whole.stderr.startswith("kartcli: error: --figures understeer_gradient: needs speed")


def test_speeds_whose_row_names_would_be_the_same_are_refused_naming_the_speed(cli) -> None:
    for speeds, problem in (
        ("15.000001,15.000002", "15.000001 and 15.000002 m/s would both name rows @u=15"),
        ("54km/h,15m/s", "15 m/s is listed twice"),
    ):
        run = cli("montecarlo", "reference", "--tolerance", "mass=±1kg", "--speed", speeds)
        assert run.exit_code == 2 and run.stdout == ""
        (line,) = run.stderr.splitlines()
        assert line.startswith(f"kartcli: error: --speed {speeds!r}: {problem}"), line


def test_the_samples_file_must_not_be_the_output_file(cli, tmp_path) -> None:
    target = tmp_path / "out.csv"
    run = cli(
        "montecarlo",
        "reference",
        "--tolerance",
        "rear_track=±5%",
        "--samples",
        "100",
        "--seed",
        "1",
        "-o",
        str(target),
        "--samples-out",
        str(tmp_path / "." / "out.csv"),
    )
    assert (run.exit_code, run.stdout) == (2, "")
    assert run.stderr == (
        f"kartcli: error: --samples-out {tmp_path / '.' / 'out.csv'}: is also the -o file; "
        "give two files\n"
    )
    assert not target.exists()
