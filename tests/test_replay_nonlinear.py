"""Replayed laps through the nonlinear steady state (issue 22's model): the shares of a
lap beyond the kart's grip limit and with its inner rear wheel lifted."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from kartcli.analysis import replay as replaying
from kartcli.dynamics import nonlinear
from kartcli.inputs import logs
from kartcli.inputs.karts import load_kart
from kartcli.inputs.nonlinear_kart import nonlinear_kart
from kartcli.inputs.shipped import SHIPPED_DIR
from tests.conftest import number
from tests.synthetic_logs import aim_text, drive
from tests.test_logs import EXCERPT
from tests.test_nonlinear import LIFTER


def test_the_shares_beyond_the_limit_and_lifting_agree_with_the_limit() -> None:
    # a synthetic drive at 15 m/s, a_y swinging ±1.6 g over 20 s: above the kart's limit
    # (about 1.4 g) near each peak; LIFTER lifts its inner rear wheel before its limit
    u = 15.0
    channels = drive(
        load_kart("reference").kart, speeds=(u,), seconds=20, rate=20, lateral=1.6 * 9.80665
    )
    log = logs.parse_log(aim_text(channels).encode(), "synthetic.csv")
    samples = replaying.path(log, log.laps, 0.0)
    shares = replaying.nonlinear_figures(LIFTER, samples)[1]
    limit = nonlinear.limit(LIFTER, u)
    peak = float(limit.max_lateral_acceleration)
    lift = float(limit.rear_lift_lateral_acceleration)
    assert 0 < lift < peak < 1.6 * 9.80665
    # another route: the samples' curvature against the curvatures of the fold (the
    # limit's equilibrium) and of the lift (the turn placed by its a_y): the model's
    # radius is G's path's, V / r, so its a_y = u r is not quite u² κ
    fold = 1 / float(limit.at_limit.radius)
    lifting = 1 / float(nonlinear.steady_turn(LIFTER, speed=u, lateral_acceleration=lift).radius)
    kappa = np.abs(samples.curvature)
    assert shares["grip_limit_share"] == np.mean(kappa > fold)
    assert shares["inner_rear_lift_share"] == np.mean((kappa > lifting) & (kappa <= fold))
    # and a third: the time a sine spends above a level, 1 − (2/π) asin(level / amplitude)
    amplitude = 1.6 * 9.80665

    def above(level: float) -> float:
        return 1 - 2 / math.pi * math.asin(level / amplitude)

    assert abs(shares["grip_limit_share"] - above(peak)) < 0.02
    assert abs(shares["inner_rear_lift_share"] - (above(lift) - above(peak))) < 0.02


# ---- `kartcli replay --model nonlinear` and Kart.replay(..., model="nonlinear") -------

#: The equilibrium's columns a nonlinear sample shares with `kartcli turn --model nonlinear`.
NONLINEAR_TURN_COLUMNS = (
    "lateral_acceleration", "steer_angle", "yaw_rate", "sideslip", "front_slip_angle",
    "rear_slip_angle", "front_lateral_force", "rear_lateral_force", "locked_axle_moment",
    "front_inner_load", "front_outer_load", "rear_inner_load", "rear_outer_load",
    "inner_rear_slip_ratio", "outer_rear_slip_ratio", "inner_rear_longitudinal_force",
    "outer_rear_longitudinal_force", "tractive_force", "rear_slip_power",
)  # fmt: skip
FLAGS = ("rear_lift", "front_lift", "stable")


def _tall(tmp_path: Path) -> Path:
    """The shipped Lot kart with G 0.45 m high: its inner rear wheel lifts on the SSKC lap."""
    text = (SHIPPED_DIR / "lot-kart-2016.yaml").read_text()
    assert "\ncg_height: 0.25 m" in text
    path = tmp_path / "tall.yaml"
    path.write_text(text.replace("\ncg_height: 0.25 m", "\ncg_height: 0.45 m"))
    return path


def _csv(path: Path) -> list[dict[str, str]]:
    with path.open() as file:
        return list(csv.DictReader(file))


def test_every_nonlinear_sample_is_the_turn_of_kartcli_turn_exactly(cli, tmp_path: Path) -> None:
    tall = _tall(tmp_path)
    out = tmp_path / "samples.csv"
    run = cli(
        "replay", "lot-kart-2016", str(tall), "--log", str(EXCERPT), "--model", "nonlinear",
        "--samples-out", str(out), "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    rows = _csv(out)
    spec = {"lot-kart-2016": "lot-kart-2016", "tall": str(tall)}
    assert {r["setup"] for r in rows} == set(spec)
    assert set(rows[0]) == {"setup", *replaying.NONLINEAR_SAMPLE_COLUMNS}
    beyond = [r for r in rows if r["steer_angle"] == ""]
    lifted = [r for r in rows if r["rear_lift"] == "true"]
    assert beyond and lifted
    for row in rows[::97] + beyond[::61] + lifted[::23]:
        turn = cli(
            "turn", spec[row["setup"]], "--model", "nonlinear", "--speed", row["speed"],
            "--radius", row["radius"], "-f", "json",
        )  # fmt: skip
        assert turn.exit_code == 0, turn.stderr
        expected = json.loads(turn.stdout)[0]
        if expected["note"] is not None:  # beyond the grip limit: nulls, never a number
            assert expected["note"].startswith("no steady turn: ")  # beyond, or tipping
            assert all(row[c] == "" for c in (*NONLINEAR_TURN_COLUMNS, *FLAGS)), row["time"]
            continue
        for column in NONLINEAR_TURN_COLUMNS:
            assert number(row[column]) == expected[column], (row["time"], column)
        for column in FLAGS:
            assert row[column] == str(expected[column]).lower(), (row["time"], column)


def _independent_shares(
    kart: nonlinear.NonlinearKart, rows: list[dict[str, str]]
) -> tuple[float, float]:
    """The shares of ``rows`` (samples) beyond the grip limit and with the inner rear wheel
    lifted, from the model's limit at each sample's speed: beyond where |κ| exceeds the
    curvature of the limit's own equilibrium (the fold); lifted where it is within that
    and beyond the curvature of the turn placed by the limit's lift a_y."""
    u = np.array([number(r["speed"]) for r in rows])
    kappa = np.abs([number(r["curvature"]) for r in rows])
    limit = nonlinear.limit(kart, u)
    fold = 1 / np.abs(np.asarray(limit.at_limit.radius))
    lift = np.asarray(limit.rear_lift_lateral_acceleration)
    lifting = np.full(len(u), np.inf)
    some = np.isfinite(lift)
    if some.any():
        turn = nonlinear.steady_turn(kart, speed=u[some], lateral_acceleration=lift[some])
        lifting[some] = 1 / np.abs(np.asarray(turn.radius))
    return float(np.mean(kappa > fold)), float(np.mean((kappa > lifting) & (kappa <= fold)))


def test_the_shares_are_the_models_limit_at_each_samples_speed(cli, tmp_path: Path) -> None:
    tall = _tall(tmp_path)
    out = tmp_path / "samples.csv"
    run = cli(
        "replay", "lot-kart-2016", str(tall), "--log", str(EXCERPT), "--model", "nonlinear",
        "--lap", "2,3", "--samples-out", str(out), "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    figures = {(r["setup"], r["lap"], r["figure"]): r["value"] for r in json.loads(run.stdout)}
    samples = _csv(out)
    for setup, spec in (("lot-kart-2016", "lot-kart-2016"), ("tall", str(tall))):
        kart = nonlinear_kart(load_kart(spec))
        for lap in (2, 3):
            mine = [r for r in samples if r["setup"] == setup and r["lap"] == str(lap)]
            grip, lift = _independent_shares(kart, mine)
            assert figures[(setup, lap, "grip_limit_share")] == pytest.approx(grip, abs=1e-12)
            assert figures[(setup, lap, "inner_rear_lift_share")] == pytest.approx(lift, abs=1e-12)
            # the slip energy is the sum of the power of the samples within the limit
            power = [number(r["rear_slip_power"]) for r in mine if r["rear_slip_power"]]
            assert figures[(setup, lap, "rear_slip_energy")] == pytest.approx(
                sum(power) * 0.05, rel=1e-12
            )
            assert figures[(setup, lap, "peak_slip_power")] == max(power)
            assert figures[(setup, lap, "skipped_share")] == pytest.approx(
                1 - len(power) / len(mine), abs=1e-12
            )
    assert figures[("tall", 3, "inner_rear_lift_share")] > 0
    assert (
        figures[("lot-kart-2016", 3, "grip_limit_share")] < figures[("tall", 3, "grip_limit_share")]
    )
    assert "beyond a setup's grip limit" in run.stderr


def test_the_default_model_is_the_linear_one(cli) -> None:
    run = cli("replay", "lot-kart-2016", "--log", str(EXCERPT), "-f", "json")
    assert run.exit_code == 0, run.stderr
    figures = [r["figure"] for r in json.loads(run.stdout)]
    assert figures == list(replaying.LAP_FIGURES)
    run = cli(
        "replay", "lot-kart-2016", "--log", str(EXCERPT), "--model", "nonlinear", "-f", "json"
    )
    assert [r["figure"] for r in json.loads(run.stdout)] == list(replaying.NONLINEAR_LAP_FIGURES)


def test_a_config_lacking_the_nonlinear_models_keys_stops_before_any_work(
    cli, tmp_path: Path
) -> None:
    out = tmp_path / "samples.csv"
    # the log does not exist: the config's error comes first, before the log is read
    run = cli("replay", "lot-kart-2016", "reference", "--log", str(tmp_path / "none.csv"),
              "--model", "nonlinear", "--samples-out", str(out))  # fmt: skip
    assert run.exit_code == 2
    assert run.stdout == ""
    assert len(run.stderr.splitlines()) == 1
    assert run.stderr.startswith(
        "kartcli: error: reference: the nonlinear model needs 'rear_roll_share'"
    )
    assert not out.exists()


def test_plot_columns_are_the_models(cli, tmp_path: Path) -> None:
    run = cli("replay", "reference", "--log", str(EXCERPT), "--plot", "rear_inner_load",
              "-o", str(tmp_path / "p.png"))  # fmt: skip
    assert run.exit_code == 2
    assert "not a sample column of the linear model" in run.stderr
    assert not (tmp_path / "p.png").exists()
    run = cli("replay", "lot-kart-2016", "--log", str(EXCERPT), "--model", "nonlinear",
              "--plot", "rear_inner_load", "-o", str(tmp_path / "p.png"))  # fmt: skip
    assert run.exit_code == 0, run.stderr
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"


def test_the_api_replays_through_the_nonlinear_model_as_the_command(cli) -> None:
    import kartcli

    log = kartcli.read_log(EXCERPT)
    with pytest.warns(kartcli.ModelWarning, match="beyond the grip limit"):
        laps = kartcli.load("lot-kart-2016").replay(log, lap=[2, 3], model="nonlinear")
    assert laps.columns == ["lap", *replaying.NONLINEAR_LAP_FIGURES]
    run = cli("replay", "lot-kart-2016", "--log", str(EXCERPT), "--lap", "2,3",
              "--model", "nonlinear", "-f", "json")  # fmt: skip
    for row in json.loads(run.stdout):
        (value,) = laps.filter(laps["lap"] == row["lap"])[row["figure"]].to_list()
        assert value == row["value"], row
    with pytest.raises(ValueError, match="unknown model"):
        kartcli.load("lot-kart-2016").replay(log, model="magic")
    with pytest.raises(kartcli.InputError, match="the nonlinear model needs"):
        kartcli.load("reference").replay(log, model="nonlinear")
