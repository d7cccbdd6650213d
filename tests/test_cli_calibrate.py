"""`kartcli calibrate`: λμy fitted to a log's lateral-acceleration envelope.

The logs are synthetic AiM exports of the shipped Lot kart whose λμy is scaled by a
known factor, each speed band's 99 % quantile of |a_y| at that kart's limit by
construction (the limit computed by kartcli.dynamics.nonlinear, the samples placed
around it here); the written config is checked through other commands (`limit`,
`show`)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from kartcli.analysis.calibrate import scaled
from kartcli.dynamics.nonlinear import limit
from kartcli.errors import ExitStatus
from kartcli.inputs.karts import load_kart
from kartcli.inputs.nonlinear_kart import nonlinear_kart
from tests.conftest import read_csv
from tests.synthetic_logs import AIM, aim_text, write

ROOT = Path(__file__).parent.parent
LOT = ROOT / "configs" / "lot-kart-2016.yaml"
G = 9.80665
TRUE_FACTOR = 1.15
#: Each band's median speed, m/s: one per 10 km/h band from 20 km/h.
MEDIANS = np.array([25.0, 35.0, 45.0, 55.0, 65.0]) / 3.6
RATE = 20.0
PER_LAP = 60  #: samples of each band in each lap
LAPS = 6

HEADER = [
    "config",
    "part",
    "band_low",
    "band_high",
    "median_speed",
    "sample_count",
    "used",
    "envelope",
    "envelope_left",
    "envelope_right",
    "grip_factor",
    "grip_factor_low",
    "grip_factor_high",
    "limit_before",
    "limit_after",
    "residual_before",
    "residual_after",
    "share_above_limit",
    "note",
]


def _lot() -> Path:
    return LOT


def channels(
    factor: float, laps: int = LAPS, medians: np.ndarray = MEDIANS, tail: int = 0, seed: int = 1
) -> tuple[dict[str, np.ndarray], list[float], np.ndarray]:
    """A drive of ``laps`` laps, each with PER_LAP samples in each band around its median
    speed, 10 % of them at the limit of the Lot kart with λμy × ``factor``, the rest
    below; ``tail`` samples after the last marker (slow running in the pits: no lap).
    The channels (SI, by role), the beacon markers (s) and the limits (m/s²)."""
    rng = np.random.default_rng(seed)
    kart = nonlinear_kart(load_kart(str(_lot())))
    tops = limit(scaled(kart, factor), medians).max_lateral_acceleration
    speed, a_y = [], []
    for _ in range(laps):
        for median, top in zip(medians, tops, strict=True):
            spread = rng.uniform(0.01, 1.0, PER_LAP // 2) / 3.6
            speed.append(np.concatenate([median - spread, median + spread]))
            share = np.concatenate(
                [np.ones(PER_LAP // 10), rng.uniform(0.05, 0.99, PER_LAP - PER_LAP // 10)]
            )
            a_y.append(top * share * rng.choice([-1.0, 1.0], PER_LAP))
    speed.append(np.full(tail, 4.0))
    a_y.append(np.full(tail, 0.5))
    u, ay = np.concatenate(speed), np.concatenate(a_y)
    t = np.arange(u.size) / RATE
    lap_time = PER_LAP * medians.size / RATE
    markers = [lap_time * (k + 1) - 0.5 / RATE for k in range(laps)]
    return {"time": t, "speed": u, "lateral_acceleration": ay, "yaw_rate": ay / u}, markers, tops


def run_json(cli, *args: str) -> list[dict[str, Any]]:
    run = cli("calibrate", *args, "-f", "json")
    assert run.exit_code == 0, run.stderr
    rows: list[dict[str, Any]] = json.loads(run.stdout)
    return rows


@pytest.fixture
def synthetic(tmp_path: Path) -> Path:
    found, markers, _ = channels(TRUE_FACTOR, tail=20)
    # a marker ends each lap, the first lap from t = 0; slow running after the last
    return write(tmp_path / "log.csv", aim_text(found, markers=markers))


def test_the_factor_is_recovered_within_its_interval_and_two_percent(cli, synthetic) -> None:
    rows = run_json(cli, str(_lot()), "--log", str(synthetic), "--bootstrap", "40")
    fit = rows[-1]
    assert fit["part"] == "fit" and [r["part"] for r in rows[:-1]] == ["band"] * MEDIANS.size
    assert abs(fit["grip_factor"] / TRUE_FACTOR - 1) < 0.02
    assert fit["grip_factor"] == pytest.approx(TRUE_FACTOR, rel=1e-4)
    low, high = fit["grip_factor_low"], fit["grip_factor_high"]
    assert low <= fit["grip_factor"] <= high
    assert low <= TRUE_FACTOR * (1 + 1e-4) and high >= TRUE_FACTOR * (1 - 1e-4)
    bands = rows[:-1]
    assert [round(b["band_low"] * 3.6, 9) for b in bands] == [20.0, 30.0, 40.0, 50.0, 60.0]
    assert [round(b["band_high"] * 3.6, 9) for b in bands] == [30.0, 40.0, 50.0, 60.0, 70.0]
    assert [b["sample_count"] for b in bands] == [PER_LAP * LAPS] * MEDIANS.size
    assert fit["sample_count"] == PER_LAP * LAPS * MEDIANS.size
    assert all(b["used"] for b in bands)
    for b in bands:
        assert b["grip_factor"] == pytest.approx(TRUE_FACTOR, rel=1e-4)
        assert b["residual_after"] == pytest.approx(b["envelope"] - b["limit_after"], abs=1e-12)
    # SI: the median speeds in m/s, the envelopes in m/s²
    np.testing.assert_allclose([b["median_speed"] for b in bands], MEDIANS, rtol=1e-6)
    _, _, tops = channels(TRUE_FACTOR)
    np.testing.assert_allclose([b["envelope"] for b in bands], tops, rtol=1e-5)
    rms = math.sqrt(np.mean([b["residual_before"] ** 2 for b in bands]))
    assert fit["residual_before"] == pytest.approx(rms, rel=1e-12)


def test_csv_has_the_documented_columns_and_si(cli, synthetic) -> None:
    run = cli("calibrate", str(_lot()), "--log", str(synthetic), "--bootstrap", "0", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    header, rows = read_csv(run.stdout)
    assert header == HEADER
    assert rows[-1]["part"] == "fit" and rows[-1]["grip_factor_low"] == ""
    assert "no bootstrap asked for" in rows[-1]["note"]
    assert float(rows[0]["band_low"]) == pytest.approx(20 / 3.6, rel=1e-12)


def test_the_written_config_gives_the_after_values_exactly(cli, synthetic, tmp_path) -> None:
    out = tmp_path / "calibrated.yaml"
    source = _lot()
    before = source.read_bytes()
    rows = run_json(cli, str(source), "--log", str(synthetic), "--bootstrap", "0",
                    "--write-config", str(out))  # fmt: skip
    assert source.read_bytes() == before  # the input untouched
    bands = [r for r in rows if r["part"] == "band" and r["used"]]
    speeds = ",".join(repr(b["median_speed"]) for b in bands)
    run = cli("limit", str(out), "--speed", speeds, "-f", "json")
    assert run.exit_code == 0, run.stderr
    limits = [r["max_lateral_acceleration"] for r in json.loads(run.stdout)]
    assert limits == [b["limit_after"] for b in bands]  # exactly
    again = cli("limit", str(source), "--speed", speeds, "-f", "json")
    assert [r["max_lateral_acceleration"] for r in json.loads(again.stdout)] == [
        b["limit_before"] for b in bands
    ]
    text = out.read_text()
    s = rows[-1]["grip_factor"]
    assert text.count(f"lambda_muy: {s!r}\n") == 2  # the shipped blocks give no λμy: 1 × s
    assert "log.csv (Synthetic, Monday, January 1, 2024), laps 1-6" in text
    assert "0.99 quantile" in text and repr(s) in text


def test_the_written_config_round_trips_through_show(cli, synthetic, tmp_path) -> None:
    out = tmp_path / "calibrated.yaml"
    rows = run_json(cli, str(_lot()), "--log", str(synthetic), "--bootstrap", "0",
                    "--write-config", str(out))  # fmt: skip
    s = rows[-1]["grip_factor"]
    shown = json.loads(cli("show", str(out), "-f", "json").stdout)
    given = json.loads(cli("show", str(_lot()), "-f", "json").stdout)
    by = {r["parameter"]: r for r in shown}
    assert by["front_tyre.lambda_muy"]["value"] == s
    assert by["rear_tyre.lambda_muy"]["value"] == s
    assert by["name"]["value"] == "Lot & Dal Bianco 2016 kart (fastest-lap) (calibrated)"
    changed = {"name", "front_tyre.lambda_muy", "rear_tyre.lambda_muy"}

    def rest(found: list[dict[str, Any]]) -> list[tuple[Any, ...]]:
        return [
            (r["parameter"], r["value"], r["unit"]) for r in found if r["parameter"] not in changed
        ]

    assert rest(shown) == rest(given)


def test_an_existing_file_is_refused_without_force(cli, synthetic, tmp_path) -> None:
    out = tmp_path / "calibrated.yaml"
    out.write_text("kept\n")
    args = ("calibrate", str(_lot()), "--log", str(synthetic), "--bootstrap", "0",
            "--write-config", str(out))  # fmt: skip
    run = cli(*args)
    assert run.exit_code == ExitStatus.USAGE and run.stdout == ""
    assert "exists; give --force" in run.stderr
    assert out.read_text() == "kept\n"
    run = cli(*args, "--force")
    assert run.exit_code == 0, run.stderr
    assert "(calibrated)" in out.read_text()


def test_the_config_itself_is_never_rewritten(cli, synthetic, tmp_path) -> None:
    config = tmp_path / "kart.yaml"
    config.write_text(_lot().read_text())
    run = cli("calibrate", str(config), "--log", str(synthetic), "--write-config",
              str(config), "--force")  # fmt: skip
    assert run.exit_code == ExitStatus.USAGE
    assert config.read_text() == _lot().read_text()


def test_lambda_muy_one_given_is_the_file_without_it(cli, tmp_path) -> None:
    text = _lot().read_text()
    ones = text.replace("  nominal_load: 560.0 N", "  lambda_muy: 1\n  nominal_load: 560.0 N")
    assert ones.count("lambda_muy: 1") == 2
    one = write(tmp_path / "lot-kart-2016.yaml", ones)
    for command in (["limit", "--speed", "20,40,60,80km/h"], ["understeer"]):
        with_one = cli(command[0], str(one), *command[1:], "-f", "json")
        without = cli(command[0], str(_lot()), *command[1:], "-f", "json")
        assert with_one.exit_code == 0, with_one.stderr
        assert with_one.stdout == without.stdout


def test_a_log_in_the_wrong_unit_fails_naming_the_bound(cli, tmp_path) -> None:
    found, markers, _ = channels(1.0)
    names = dict(AIM, lateral_acceleration=("GPS LatAcc", "g", -1.0))  # m/s² labelled g
    log = write(tmp_path / "wrong.csv", aim_text(found, markers=markers[:-1], names=names))
    run = cli("calibrate", str(_lot()), "--log", str(log))
    assert run.exit_code == ExitStatus.USAGE and run.stdout == ""
    assert "from 0.3 to 3" in run.stderr and "unit its column says" in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1


def test_fewer_than_two_bands_name_the_bands(cli, synthetic) -> None:
    run = cli("calibrate", str(_lot()), "--log", str(synthetic), "--min-speed", "60km/h")
    assert run.exit_code == ExitStatus.USAGE and run.stdout == ""
    assert "found 1 (60-70 km/h: 360 samples)" in run.stderr
    run = cli("calibrate", str(_lot()), "--log", str(synthetic), "--min-samples", "400")
    assert run.exit_code == ExitStatus.USAGE
    assert "20-30 km/h: 360 samples, fewer than 400" in run.stderr


def test_a_config_without_the_magic_formula_fails_as_limit_does(cli, synthetic) -> None:
    run = cli("calibrate", "reference", "--log", str(synthetic))
    same = cli("limit", "reference")
    assert run.exit_code == same.exit_code == ExitStatus.USAGE
    assert run.stderr == same.stderr and run.stdout == ""


def test_a_log_without_lateral_acceleration_fails_as_replay_does(cli, tmp_path) -> None:
    found, markers, _ = channels(1.0, laps=2)
    names = {k: v for k, v in AIM.items() if k != "lateral_acceleration"}
    found = {k: v for k, v in found.items() if k != "lateral_acceleration"}
    log = write(tmp_path / "no-ay.csv", aim_text(found, markers=markers[:-1], names=names))
    run = cli("calibrate", str(_lot()), "--log", str(log))
    same = cli("replay", str(_lot()), "--log", str(log))
    assert run.exit_code == same.exit_code == ExitStatus.USAGE
    assert run.stderr == same.stderr and "lateral" in run.stderr.lower()


def test_the_default_laps_take_the_first_segment_and_leave_the_tail(cli, tmp_path) -> None:
    """With samples after the last marker (no lap), the fit counts every sample before it:
    the first lap from the recording's start included."""
    found, markers, _ = channels(TRUE_FACTOR, tail=400)
    # the tail at 4 m/s is below the speed floor anyway: make it fast, at a band's speed
    found["speed"][-400:] = MEDIANS[2]
    found["yaw_rate"] = found["lateral_acceleration"] / found["speed"]
    log = write(tmp_path / "tail.csv", aim_text(found, markers=markers))
    rows = run_json(cli, str(_lot()), "--log", str(log), "--bootstrap", "0")
    assert [r["sample_count"] for r in rows[:-1]] == [PER_LAP * LAPS] * MEDIANS.size


@pytest.mark.slow
def test_lap_takes_a_range_and_a_list(cli, synthetic) -> None:
    rows = run_json(cli, str(_lot()), "--log", str(synthetic), "--lap", "2-4", "--bootstrap", "0")
    assert rows[-1]["sample_count"] == 3 * PER_LAP * MEDIANS.size
    rows = run_json(cli, str(_lot()), "--log", str(synthetic), "--lap", "1,3-4,6",
                    "--bootstrap", "0")  # fmt: skip
    assert rows[-1]["sample_count"] == 4 * PER_LAP * MEDIANS.size
    table = cli("calibrate", str(_lot()), "--log", str(synthetic), "--lap", "2-4",
                "--bootstrap", "0").stdout  # fmt: skip
    assert "laps 2-4;" in table
    bad = cli("calibrate", str(_lot()), "--log", str(synthetic), "--lap", "4-2")
    assert bad.exit_code == ExitStatus.USAGE and "runs backwards" in bad.stderr
    missing = cli("calibrate", str(_lot()), "--log", str(synthetic), "--lap", "9")
    assert missing.exit_code == ExitStatus.USAGE and "no lap 9" in missing.stderr


def test_fewer_than_three_laps_give_a_null_interval_and_say_why(cli, synthetic) -> None:
    rows = run_json(cli, str(_lot()), "--log", str(synthetic), "--lap", "1,2")
    fit = rows[-1]
    assert fit["grip_factor_low"] is None and fit["grip_factor_high"] is None
    assert "at least 3 laps" in fit["note"]


def test_band_width_and_min_speed_take_units_and_bare_si(cli, synthetic) -> None:
    rows = run_json(cli, str(_lot()), "--log", str(synthetic), "--band-width", "5.555555555555555",
                    "--min-speed", "30km/h", "--bootstrap", "0")  # fmt: skip
    assert [round(r["band_low"] * 3.6, 6) for r in rows[:-1]] == [20.0, 40.0, 60.0]
    assert [r["sample_count"] for r in rows[:-1]] == [PER_LAP * LAPS, 2 * PER_LAP * LAPS,
                                                       PER_LAP * LAPS]  # fmt: skip


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".svg", b"<?xml")])
def test_the_plot_is_written(cli, synthetic, tmp_path, suffix, magic) -> None:
    out = tmp_path / f"calibrate{suffix}"
    run = cli("calibrate", str(_lot()), "--log", str(synthetic), "--bootstrap", "0", "-o", str(out))
    assert run.exit_code == 0, run.stderr
    assert out.read_bytes().startswith(magic)


@pytest.mark.slow
def test_the_library_gives_the_command_s_numbers(cli, synthetic) -> None:
    import kartcli

    rows = run_json(cli, str(_lot()), "--log", str(synthetic), "--bootstrap", "30", "--seed", "4")
    found = kartcli.load(str(_lot())).calibrate(kartcli.read_log(synthetic), bootstrap=30, seed=4)
    assert found.factor == rows[-1]["grip_factor"]
    assert found.interval == (rows[-1]["grip_factor_low"], rows[-1]["grip_factor_high"])
    assert found.bands.to_dicts() == rows
    used = [r for r in rows if r["part"] == "band" and r["used"]]
    after = found.kart.limit(np.array([r["median_speed"] for r in used]))
    assert after["max_lateral_acceleration"].to_list() == [r["limit_after"] for r in used]
    assert found.kart.name.endswith(" (calibrated)")
