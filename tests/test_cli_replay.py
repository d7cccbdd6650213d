"""`kartcli replay`: logged laps through each setup's steady turn, and the understeer
measured from a steering channel."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from kartcli.analysis import replay as replaying
from kartcli.inputs import logs
from kartcli.inputs.karts import load_kart
from tests.conftest import number
from tests.synthetic_logs import aim_text, drive, write
from tests.test_logs import EXCERPT, SEGMENT_TIMES

#: The columns a replayed sample shares with `kartcli turn`'s rows.
TURN_COLUMNS = (
    "lateral_acceleration",
    "steer_angle",
    "front_slip_angle",
    "rear_slip_angle",
    "locked_axle_moment",
    "tractive_force",
    "axle_scrub_power",
)


def _samples(path: Path) -> list[dict[str, str]]:
    with path.open() as file:
        return list(csv.DictReader(file))


def test_every_sample_is_the_turn_of_kartcli_turn_exactly(cli, tmp_path: Path) -> None:
    out = tmp_path / "samples.csv"
    run = cli(
        "replay", "reference", "narrow-rear", "--log", str(EXCERPT), "--samples-out", str(out),
        "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    rows = _samples(out)
    assert {r["setup"] for r in rows} == {"reference", "narrow-rear"}
    assert {r["lap"] for r in rows} == {"3"}  # the best lap
    for row in rows[::97]:
        turn = cli(
            "turn", row["setup"], "--speed", row["speed"], "--radius", row["radius"], "-f", "json"
        )
        assert turn.exit_code == 0, turn.stderr
        expected = json.loads(turn.stdout)[0]
        for column in TURN_COLUMNS:
            assert number(row[column]) == expected[column], (row["time"], column)


def test_scrub_energy_is_the_sum_of_the_sample_power(cli, tmp_path: Path) -> None:
    out = tmp_path / "samples.csv"
    run = cli("replay", "narrow-rear", "--log", str(EXCERPT), "--lap", "2,3",
              "--samples-out", str(out), "-f", "json")  # fmt: skip
    figures = {(r["lap"], r["figure"]): r["value"] for r in json.loads(run.stdout)}
    rows = _samples(out)
    for lap in (2, 3):
        mine = [r for r in rows if r["lap"] == str(lap)]
        power = [number(r["axle_scrub_power"]) for r in mine]
        assert figures[(lap, "rear_scrub_energy")] == pytest.approx(sum(power) * 0.05, rel=1e-12)
        assert figures[(lap, "peak_scrub_power")] == pytest.approx(max(power), rel=1e-15)
        assert figures[(lap, "lap_time")] == SEGMENT_TIMES[lap - 2]
        assert figures[(lap, "mean_scrub_power")] == pytest.approx(
            sum(power) * 0.05 / SEGMENT_TIMES[lap - 2], rel=1e-12
        )
        speeds = [number(r["speed"]) for r in mine]
        assert figures[(lap, "distance")] == pytest.approx(sum(speeds) * 0.05, rel=1e-12)
        # the scrub power is −Mz2 r, and Mz2 = −Cx2 t2² κ / 4 with a locked axle: by hand
        kart = load_kart("narrow-rear").kart
        for r in mine[::50]:
            u, kappa = number(r["speed"]), number(r["curvature"])
            by_hand = kart.Cx2 * kart.t2**2 * kappa / 4 * u * kappa
            assert number(r["axle_scrub_power"]) == pytest.approx(by_hand, rel=1e-9)


def test_deltas_are_against_the_first_config(cli) -> None:
    run = cli("replay", "reference", "narrow-rear", "oversteer", "--log", str(EXCERPT), "-f",
              "json")  # fmt: skip
    rows = json.loads(run.stdout)
    base = {r["figure"]: r["value"] for r in rows if r["setup"] == "reference"}
    for r in rows:
        assert r["delta"] == pytest.approx(r["value"] - base[r["figure"]], abs=0)
    assert {r["unit"] for r in rows if r["figure"] == "rear_scrub_energy"} == {"J"}
    # a narrower rear track scrubs less (Mz2 ∝ t2²): (1.14 / 1.2)² of the reference's
    scrub = {r["setup"]: r["value"] for r in rows if r["figure"] == "rear_scrub_energy"}
    assert scrub["narrow-rear"] == pytest.approx(scrub["reference"] * (1.14 / 1.2) ** 2, rel=1e-9)


def test_the_table_is_compares_pivot_per_lap(cli) -> None:
    run = cli("replay", "reference", "narrow-rear", "--log", str(EXCERPT), "--lap", "all")
    assert run.exit_code == 0
    for lap in (1, 2, 3):
        assert f"lap {lap}\n" in run.stdout
    assert "│ rear scrub energy       │ kJ   │" in run.stdout
    assert "Δ narrow-rear" in run.stdout and "(less scrub)" in run.stdout
    assert "laps 1, 2, 3 (best: 3); speed and yaw rate smoothed over 7 samples" in run.stdout
    assert "No steering channel: no measured understeer." in run.stdout


def test_smoothing_is_zero_phase() -> None:
    # a symmetric window: a ramp is unchanged away from the ends, a peak stays in place
    ramp = np.arange(50.0)
    np.testing.assert_allclose(replaying.smoothed(ramp, 7)[3:-3], ramp[3:-3])
    peak = np.exp(-(((np.arange(101) - 50) / 6.0) ** 2))
    assert int(np.argmax(replaying.smoothed(peak, 9))) == 50
    assert replaying.window(0.3, 0.05) == 7 and replaying.window(0.0, 0.05) == 1


def test_the_plot(cli, tmp_path: Path) -> None:
    out = tmp_path / "replay.png"
    run = cli("replay", "reference", "narrow-rear", "--log", str(EXCERPT), "--plot",
              "steer_angle", "-o", str(out))  # fmt: skip
    assert run.exit_code == 0 and run.stdout == ""
    assert out.read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--lap", "9"], "sskc-laps.csv: no lap 9; it has laps 1 to 3"),
        (["--lap", "fast"], "--lap 'fast': expected best, all or lap numbers such as 3 or 3,5"),
        (["--plot", "scrub"], "--plot scrub: not a sample column"),
        (["--samples-out", "s.txt"], "--samples-out s.txt: name it .csv, .json or .parquet"),
        (["--smooth", "-1s"], "--smooth '-1s': give one time, 0 or more"),
        (["--steering-ratio", "fast"], "--steering-ratio 'fast'"),
    ],
)
def test_bad_options_exit_2_and_write_nothing(
    cli, tmp_path: Path, args: list[str], message: str
) -> None:
    out = tmp_path / "replay.csv"
    run = cli("replay", "reference", "--log", str(EXCERPT), *args, "-o", str(out))
    assert run.exit_code == 2 and run.stdout == "" and not out.exists()
    assert message in run.stderr and run.stderr.count("\n") == 1


# ---- the understeer measured from a steering channel ---------------------------------


def _gradient_by_hand(name: str, u: float) -> float:
    """K = K0 + KR / u² of a locked kart at speed u, from its parameters (docs/model.md):
    K0 = m (b/C1 − a/C2) / l, KR = Cx2 t2² (1/C1 + 1/C2) / (4 l)."""
    k = load_kart(name).kart
    K0 = k.m * (k.b / k.C1 - k.a / k.C2) / k.l
    KR = k.Cx2 * k.t2**2 * (1 / k.C1 + 1 / k.C2) / (4 * k.l)
    return float(K0 + KR / u**2)


def test_the_measured_gradient_covers_the_models_at_95_percent() -> None:
    # fits of synthetic logs of the reference kart, noise on steering and a_y: the 95 %
    # intervals hold the true K in about 95 % of them (at least 80 % of 60 here)
    kart = load_kart("reference").kart
    inside = total = 0
    for seed in range(20):
        channels = drive(kart, noise=0.5, ratio=12.0, seed=seed)
        log = logs.parse_log(aim_text(channels).encode(), "synthetic.csv")
        samples = replaying.path(log, log.laps, 0.0)
        for fit in replaying.measured_understeer(samples, float(kart.l), 12.0):
            truth = _gradient_by_hand("reference", fit.speed)
            inside += abs(fit.gradient - truth) <= fit.interval
            total += 1
    assert total == 60
    assert inside >= 48


def test_replay_reports_the_measured_understeer_beside_the_models(cli, tmp_path: Path) -> None:
    kart = load_kart("reference").kart
    path = write(tmp_path / "steer.csv", aim_text(drive(kart, noise=0.5, ratio=12.0, seed=3)))
    run = cli("replay", "reference", "--log", str(path), "--steering-ratio", "12", "-f", "json")
    assert run.exit_code == 0, run.stderr
    rows = {r["figure"]: r["value"] for r in json.loads(run.stdout)}
    bands = {"20-40km/h": 10.0, "40-60km/h": 15.0, "60-80km/h": 20.0}
    for band, u in bands.items():
        measured = rows[f"measured_understeer_gradient@band={band}"]
        interval = rows[f"measured_understeer_interval@band={band}"]
        model = rows[f"understeer_gradient@u={u:.4g}"]
        assert model == pytest.approx(_gradient_by_hand("reference", u), rel=1e-12)
        assert 0 < interval < 0.05 * model
        assert abs(measured - model) <= 3 * interval


def test_a_config_without_a_steering_ratio_needs_one(cli, tmp_path: Path) -> None:
    kart = load_kart("reference").kart
    path = write(tmp_path / "steer.csv", aim_text(drive(kart, seconds=20)))
    run = cli("replay", "reference", "--log", str(path))
    assert run.exit_code == 2
    assert "no steering_ratio, which the measured understeer needs" in run.stderr
    ratio = cli("replay", "reference", "--log", str(path), "--set", "steering_ratio=12")
    assert ratio.exit_code == 0, ratio.stderr


def test_the_steering_ratio_estimated_from_slow_corners(cli, tmp_path: Path) -> None:
    kart = load_kart("reference").kart
    slow = drive(kart, speeds=(6.0, 15.0), lateral=2.0, noise=0.2, ratio=13.0, seed=5)
    path = write(tmp_path / "slow.csv", aim_text(slow))
    run = cli("replay", "reference", "--log", str(path), "--steering-ratio", "auto")
    assert run.exit_code == 0, run.stderr
    line = next(s for s in run.stdout.splitlines() if "steering ratio" in s)
    estimate, spread = (
        float(x) for x in line.split("ratio ")[1].split(" estimated")[0].split(" ± ")
    )
    assert abs(estimate - 13.0) <= max(spread, 0.05 * 13.0)
    assert math.isfinite(spread) and spread < 1.0


def test_the_sample_columns_are_the_analysis_ones() -> None:
    from kartcli.cli.commands import replay

    assert replay.SAMPLE_COLUMNS == replaying.SAMPLE_COLUMNS


def test_the_plot_with_the_measured_understeer(cli, tmp_path: Path) -> None:
    kart = load_kart("reference").kart
    path = write(tmp_path / "steer.csv", aim_text(drive(kart, noise=0.5, seed=3)))
    out = tmp_path / "measured.png"
    run = cli("replay", "reference", "--log", str(path), "--steering-ratio", "12", "-o", str(out))
    assert run.exit_code == 0 and run.stdout == ""
    assert out.read_bytes().startswith(b"\x89PNG")


def test_a_steering_ratio_without_a_steering_channel_is_warned_of(cli) -> None:
    run = cli("replay", "reference", "--log", str(EXCERPT), "--steering-ratio", "12", "-f", "csv")
    assert run.exit_code == 0
    assert "kartcli: warning: --steering-ratio: the log has no steering channel" in run.stderr
    strict = cli("replay", "reference", "--log", str(EXCERPT), "--steering-ratio", "12",
                 "--strict", "-f", "csv")  # fmt: skip
    assert strict.exit_code == 2 and strict.stdout == ""


def test_the_shipped_steering_example_is_the_models_with_its_noise() -> None:
    # docs/examples/synthetic-steer.csv: the reference kart's steer × 12, 0.5° of noise
    from kartcli.inputs.shipped import EXAMPLES_DIR
    from tests.synthetic_logs import STEER_COMMENT, STEER_EXAMPLE, STEER_MARKERS

    path = EXAMPLES_DIR / "synthetic-steer.csv"
    assert STEER_COMMENT in path.read_text()
    log = logs.read_log(path)
    kart = load_kart("reference").kart
    clean = drive(kart, **{**STEER_EXAMPLE, "noise": 0.0})  # type: ignore[arg-type]
    noise = np.degrees(log.data["steering"] - clean["steering"])
    assert abs(noise.mean()) < 0.05 and 0.45 < noise.std() < 0.55
    np.testing.assert_allclose(log.data["speed"], clean["speed"], rtol=1e-6)
    assert [lap.end for lap in log.laps] == list(STEER_MARKERS)


def test_the_plot_on_the_track_map(cli, tmp_path: Path) -> None:
    out = tmp_path / "map.png"
    run = cli("replay", "reference", "narrow-rear", "--log", str(EXCERPT), "--lap", "2,3",
              "--map", "-o", str(out))  # fmt: skip
    assert run.exit_code == 0 and run.stdout == ""
    assert out.read_bytes().startswith(b"\x89PNG")


def test_a_lap_alone_keeps_its_samples_places_in_the_log() -> None:
    log = logs.read_log(EXCERPT)
    samples = replaying.path(log, log.laps)
    lap = replaying.lap_only(samples, 3)
    np.testing.assert_array_equal(log.time[lap.position], lap.time)
    assert lap.time[0] == pytest.approx(70.75) and lap.laps == (log.laps[2],)
