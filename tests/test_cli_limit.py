"""`kartcli limit`: the grip limit of the nonlinear steady state, per config and speed.

Checked against routes of their own: the linear model's constant-speed understeer
gradient (`kartcli understeer`, another code) for a kart whose two models share their
tyres; the existence of steady turns just below the limit and none just above it; the
limit's steer against the handling diagram's last point; the physics of the equilibrium
at the limit (vertical and roll balance of the loads)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from kartcli.errors import ExitStatus
from tests.conftest import number, read_csv

ROOT = Path(__file__).parent.parent
G = 9.80665

LIMIT_HEADER = [
    "config",
    "speed",
    "max_lateral_acceleration",
    "steer_at_limit",
    "limit_behaviour",
    "rear_lift_lateral_acceleration",
    "front_lift_lateral_acceleration",
    "understeer_gradient_linear",
    "stable",
    "damping_ratio",
    "natural_frequency",
]


def same_tyres(tmp_path: Path, *extra: str) -> str:
    """The shipped Lot kart without its stiffness keys and without drag: the linear model
    then takes the tyre blocks' slopes at the static loads (standard gravity), the very
    tyres of the nonlinear model, so the two must agree at a_y → 0."""
    lines = (ROOT / "configs" / "lot-kart-2016.yaml").read_text(encoding="utf-8").splitlines()
    kept = [
        line
        for line in lines
        if not line.startswith(("front_cornering", "rear_cornering", "rear_slip", "drag_area"))
    ]
    path = tmp_path / "lot-same-tyres.yaml"
    path.write_text("\n".join([*kept, *extra]) + "\n", encoding="utf-8")
    return str(path)


def limit_csv(cli, *args: str) -> list[dict[str, str]]:
    run = cli("limit", *args, "-f", "csv")
    assert run.exit_code == 0, run.stderr
    assert run.stderr == ""
    header, rows = read_csv(run.stdout)
    assert header == LIMIT_HEADER
    return rows


def test_the_linear_gradient_is_the_linear_models(cli, tmp_path: Path) -> None:
    kart = same_tyres(tmp_path)
    rows = limit_csv(cli, kart, "--speed", "30,60,90km/h")
    linear = cli("understeer", kart, "--speed", "30,60,90km/h", "-f", "csv")
    assert linear.exit_code == 0
    _, expected = read_csv(linear.stdout)
    gradients = [number(r["understeer_gradient"]) for r in expected if r["model"] == "kart"]
    assert [number(r["speed"]) for r in rows] == pytest.approx([30 / 3.6, 60 / 3.6, 90 / 3.6])
    for row, K in zip(rows, gradients, strict=True):
        assert number(row["understeer_gradient_linear"]) == pytest.approx(K, rel=1e-9)


def test_there_are_steady_turns_just_below_the_limit_and_none_just_above(cli) -> None:
    rows = limit_csv(cli, "lot-kart-2016", "--speed", "40,60km/h")
    for row in rows:
        speed, top = number(row["speed"]), number(row["max_lateral_acceleration"])
        assert 1.0 * G < top < 2.0 * G  # a kart on slicks: between 1 and 2 g
        below, above = 0.995 * top, 1.005 * top
        turn = cli(
            "turn", "lot-kart-2016", "--model", "nonlinear", "--speed", f"{speed!r}",
            "--lateral-acceleration", f"{below!r},{above!r}", "-f", "json",
        )  # fmt: skip
        assert turn.exit_code == 0, turn.stderr
        held, beyond = json.loads(turn.stdout)
        assert held["note"] is None and held["steer_angle"] is not None
        assert beyond["steer_angle"] is None
        assert beyond["note"] == (
            f"no steady turn: beyond the grip limit, {top / G:.3g} g at {speed * 3.6:.4g} km/h"
        )


def test_the_limit_is_the_handling_diagrams_last_point(cli) -> None:
    rows = limit_csv(cli, "lot-kart-2016", "--speed", "60km/h")
    diagram = cli("handling", "lot-kart-2016", "--speed", "60km/h", "--points", "5", "-f", "csv")
    _, points = read_csv(diagram.stdout)
    last = points[-1]
    limit = rows[0]
    assert number(last["lateral_acceleration"]) == number(limit["max_lateral_acceleration"])
    assert number(last["steer_angle"]) == number(limit["steer_at_limit"])
    assert last["stable"] == limit["stable"]


def test_rows_are_si_in_csv_and_json_and_engineering_units_in_tables(cli) -> None:
    rows = limit_csv(cli, "lot-kart-2016", "--speed", "60km/h")
    as_json = cli("limit", "lot-kart-2016", "--speed", "60km/h", "-f", "json")
    (found,) = json.loads(as_json.stdout)
    assert list(found) == LIMIT_HEADER
    assert found["speed"] == pytest.approx(60 / 3.6, rel=1e-15)
    assert found["max_lateral_acceleration"] == number(rows[0]["max_lateral_acceleration"])
    assert found["rear_lift_lateral_acceleration"] is None  # the Lot kart's λ: no lift
    assert found["limit_behaviour"] in ("tip", "unstable", "understeer", "oversteer")
    table = cli("limit", "lot-kart-2016", "--speed", "60km/h")
    assert table.exit_code == 0
    cells = table.stdout.splitlines()[-2]
    g = found["max_lateral_acceleration"] / G
    assert f"{g:.4g}" in cells and "lot-kart-2016" in cells


def test_a_high_roll_share_lifts_the_inner_rear_wheel_before_the_limit(cli, tmp_path) -> None:
    """With λ = 0.95 and G high the inner rear wheel lifts. The lift acceleration is
    checked by its own route: the handling rows just before it have the inner rear
    wheel loaded, those after it unloaded; and loads balance the weight and the roll
    moment m a_y h in every row (vertical and roll equilibrium of the rigid kart)."""
    kart = same_tyres(tmp_path)
    sets = ("--set", "rear_roll_share=0.95", "--set", "cg_height=330mm")
    (row,) = limit_csv(cli, kart, "--speed", "50km/h", *sets)
    lift = number(row["rear_lift_lateral_acceleration"])
    assert 0 < lift < number(row["max_lateral_acceleration"])
    diagram = cli("handling", kart, "--speed", "50km/h", "--points", "60", *sets, "-f", "csv")
    _, points = read_csv(diagram.stdout)
    m, h, t1, t2 = 165.0, 0.33, 1.055, 1.2
    for point in points:
        ay = number(point["lateral_acceleration"])
        loads = {k: number(point[k]) for k in point if k.endswith("_load")}
        assert sum(loads.values()) == pytest.approx(m * G, rel=1e-9)
        roll = (loads["front_outer_load"] - loads["front_inner_load"]) * t1 / 2 + (
            loads["rear_outer_load"] - loads["rear_inner_load"]
        ) * t2 / 2
        assert roll == pytest.approx(m * ay * h, rel=1e-9, abs=1e-6)
        lifted = point["rear_lift"] == "true"
        assert lifted == (ay > lift), (ay, lift)
        if lifted:
            assert loads["rear_inner_load"] == 0.0


def test_a_kart_without_the_nonlinear_coefficients_stops_before_any_work(cli) -> None:
    run = cli("limit", "lot-kart-2016", "reference", "--speed", "60km/h")
    assert run.exit_code == ExitStatus.USAGE and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: reference: the nonlinear model needs 'rear_roll_share' (share λ of "
        "the roll moment the rear axle takes (0 to 1)); a 'front_tyre' block (nominal_load, "
        "pCy1, pDy1, pEy1, pKy1, pKy2, pKy4); a 'rear_tyre' block (nominal_load, pCy1, pDy1, "
        "pEy1, pKy1, pKy2, pKy4, pCx1, pDx1, pEx1, pKx1, pKx2, pKx3, rBx1, rCx1, rBy1, rCy1); "
        "write them from a fastest-lap vehicle file with `kartcli import FILE.xml`, or see the "
        "shipped configs/lot-kart-2016.yaml (`kartcli show lot-kart-2016`) for an example\n"
    )


def test_no_convergence_is_an_error_naming_the_config_and_the_point(cli, monkeypatch) -> None:
    from kartcli.dynamics import nonlinear

    real = nonlinear.limit

    def stalls(kart, speed):
        found = real(kart, speed)
        status = found.status.copy()
        status[-1] = nonlinear.Status.NO_CONVERGENCE
        return found._replace(status=status)

    monkeypatch.setattr(nonlinear, "limit", stalls)
    run = cli("limit", "lot-kart-2016", "--speed", "40,60km/h", "-o", "-")
    assert run.exit_code == ExitStatus.NOT_COMPUTABLE and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: lot-kart-2016: the nonlinear steady state did not converge at speed "
        "60 km/h (away from the grip limit); kartcli gives no value rather than a wrong one\n"
    )


def test_a_bad_speed_is_refused(cli) -> None:
    run = cli("limit", "lot-kart-2016", "--speed", "-10km/h")
    assert run.exit_code == ExitStatus.USAGE and run.stdout == ""
    assert run.stderr.startswith("kartcli: error: --speed")


def test_sweep_takes_the_limit_figures_as_limit_gives_them(cli) -> None:
    run = cli(
        "sweep", "lot-kart-2016", "--vary", "speed=40,60km/h", "--vary",
        "rear_roll_share=0.74,0.95", "--vary", "cg_height=330mm", "--figures",
        "max_lateral_acceleration,steer_at_limit,rear_lift_lateral_acceleration", "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    rows = [r for r in json.loads(run.stdout) if r["model"] == "kart"]
    ordinary = [r for r in json.loads(run.stdout) if r["model"] == "ordinary"]
    assert all(r["max_lateral_acceleration"] is None for r in ordinary)
    for row in rows:
        share = row["rear_roll_share"]
        (limit,) = json.loads(
            cli(
                "limit", "lot-kart-2016", "--speed", f"{row['speed']!r}", "--set",
                f"rear_roll_share={share!r}", "--set", "cg_height=330mm", "-f", "json",
            ).stdout
        )  # fmt: skip
        for name in ("max_lateral_acceleration", "steer_at_limit"):
            assert row[name] == pytest.approx(limit[name], rel=1e-9), name
        lift = limit["rear_lift_lateral_acceleration"]
        assert (row["rear_lift_lateral_acceleration"] is None) == (lift is None)
        if lift is not None:
            assert row["rear_lift_lateral_acceleration"] == pytest.approx(lift, rel=1e-9)
    assert any(r["rear_lift_lateral_acceleration"] is not None for r in rows)


def test_a_sweep_of_a_limit_figure_needs_the_nonlinear_keys_and_is_not_taken_by_default(
    cli,
) -> None:
    run = cli("sweep", "reference", "--vary", "speed=40km/h", "--figures",
              "max_lateral_acceleration")  # fmt: skip
    assert run.exit_code == ExitStatus.USAGE and run.stdout == ""
    assert run.stderr.startswith("kartcli: error: reference: the nonlinear model needs")
    default = cli("sweep", "lot-kart-2016", "--vary", "speed=40km/h", "-f", "csv")
    assert default.exit_code == 0 and "max_lateral_acceleration" not in default.stdout


def test_check_judges_the_limit_figures_of_configs_together(cli, tmp_path: Path) -> None:
    """Two configs stacked as check stacks them: each judged on its own limit (as `limit`
    gives it), a wheel that does not lift counting as +∞, and a miss exits 4."""
    club = tmp_path / "club.yaml"
    assert cli("import", "club-kart.xml", "-o", str(club)).exit_code == 0
    spec = tmp_path / "limits.yaml"
    spec.write_text(
        "configs: [lot-kart-2016, club.yaml]\nrequirements:\n"
        "  - figure: max_lateral_acceleration\n    speed: 40,60km/h\n    min: 1.35 g\n"
        "  - figure: rear_lift_lateral_acceleration\n    speed: 60km/h\n    min: 1.2 g\n"
    )
    run = cli("check", str(spec), "-f", "csv")
    assert run.exit_code == ExitStatus.CHECK_FAILED
    _, rows = read_csv(run.stdout)
    for config, name in (("lot-kart-2016", "lot-kart-2016"), ("club", str(club))):
        limits = limit_csv(cli, name, "--speed", "40,60km/h")
        judged = [r for r in rows if r["config"] == config]
        for row, limit in zip(judged[:2], limits, strict=True):
            assert number(row["value"]) == pytest.approx(
                number(limit["max_lateral_acceleration"]), rel=1e-6
            )
            assert row["passed"] == ("true" if number(row["value"]) >= 1.35 * G else "false")
        lift = judged[2]
        assert lift["value"] == "" and lift["passed"] == "true"
        assert lift["note"] == (
            "none (the inner rear wheel does not lift before the grip limit): counts as +∞"
        )
    spec.write_text(spec.read_text().replace("club.yaml", "reference"))
    refused = cli("check", str(spec))
    assert refused.exit_code == ExitStatus.USAGE and refused.stdout == ""
    assert "reference: the nonlinear model needs" in refused.stderr


def test_target_finds_the_roll_share_that_lifts_the_inner_rear_wheel_at_an_acceleration(
    cli,
) -> None:
    """The issue's question, "what rear_roll_share makes it lift at 1.3 g": the share found
    gives that lift acceleration when `limit` is run with it."""
    sets = ("--set", "cg_height=330mm")
    run = cli(
        "target", "lot-kart-2016", "--figure", "rear_lift_lateral_acceleration", "--speed",
        "60km/h", "--value", "1.3g", "--adjust", "rear_roll_share", *sets, "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    (solution,) = json.loads(run.stdout)
    share = solution["value"]
    assert 0.74 < share < 0.95 and solution["parameter"] == "rear_roll_share"
    (row,) = limit_csv(
        cli, "lot-kart-2016", "--speed", "60km/h", *sets, "--set", f"rear_roll_share={share!r}"
    )
    assert number(row["rear_lift_lateral_acceleration"]) == pytest.approx(1.3 * G, rel=1e-6)
    refused = cli(
        "target", "lot-kart-2016", "--figure", "critical_speed", "--value", "30",
        "--adjust", "rear_roll_share",
    )  # fmt: skip
    assert refused.exit_code == ExitStatus.USAGE
    assert refused.stderr.startswith("kartcli: error: --adjust rear_roll_share: the model does")


def test_montecarlo_samples_the_limit_figures_as_limit_gives_them(cli, tmp_path) -> None:
    """Each sample's max_lateral_acceleration is the limit of the kart with that sample's
    values, as `limit --set` gives it; a key of the nonlinear model alone is refused
    without a limit figure."""
    samples = tmp_path / "samples.csv"
    run = cli(
        "montecarlo", "lot-kart-2016", "--tolerance", "rear_roll_share=±0.05", "--tolerance",
        "cg_height=±20mm", "--figures", "max_lateral_acceleration", "--speed", "60km/h",
        "--samples", "4", "--seed", "7", "--model", "kart", "--samples-out", str(samples),
        "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    _, drawn = read_csv(samples.read_text())
    assert len(drawn) == 4
    column = next(c for c in drawn[0] if c.startswith("max_lateral_acceleration"))
    for sample in drawn[:2]:
        sets = [f"rear_roll_share={sample['rear_roll_share']}", f"cg_height={sample['cg_height']}"]
        (row,) = limit_csv(cli, "lot-kart-2016", "--speed", "60km/h", "--set", sets[0],
                           "--set", sets[1])  # fmt: skip
        assert number(sample[column]) == pytest.approx(
            number(row["max_lateral_acceleration"]), rel=1e-6
        )
    refused = cli("montecarlo", "lot-kart-2016", "--tolerance", "cg_height=±20mm")
    assert refused.exit_code == ExitStatus.USAGE
    assert refused.stderr == (
        "kartcli: error: --tolerance cg_height: the model does not use cg_height; varying it "
        "changes nothing (it is the nonlinear model's: ask for a limit figure)\n"
    )


def test_a_sweep_where_the_solver_stalls_names_the_config_and_the_point(cli, monkeypatch) -> None:
    from kartcli.dynamics import nonlinear

    real = nonlinear.limit

    def stalls(kart, speed):
        found = real(kart, speed)
        return found._replace(status=np.full_like(found.status, nonlinear.Status.NO_CONVERGENCE))

    monkeypatch.setattr(nonlinear, "limit", stalls)
    run = cli("sweep", "lot-kart-2016", "--vary", "speed=60km/h", "--figures",
              "max_lateral_acceleration", "-f", "csv")  # fmt: skip
    assert run.exit_code == ExitStatus.NOT_COMPUTABLE
    assert run.stderr == (
        "kartcli: error: lot-kart-2016: max_lateral_acceleration: the nonlinear steady state "
        "did not converge at speed 16.6667 m/s (away from the grip limit); kartcli gives no "
        "value rather than a wrong one\n"
    )
