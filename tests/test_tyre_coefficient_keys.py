"""Tyre coefficients as values of their own (``rear_tyre.pDy1``): ``--set``, ``sweep --vary``,
``montecarlo --tolerance`` and ``target --adjust`` take them as they take keys.

The independent route is the kart file itself: each result is checked against the same
command on a copy of the shipped Lot kart with the coefficient edited in its block, which
goes through no coefficient key at all; the linear stiffness against the Magic Formula
slope computed here by hand (docs/model.md, "Tyres")."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from kartcli.errors import ExitStatus
from tests.conftest import read_csv

ROOT = Path(__file__).parent.parent
LOT = ROOT / "configs" / "lot-kart-2016.yaml"
G = 9.80665


def edited(tmp_path: Path, block: str, coefficient: str, value: float, name: str = "") -> str:
    """The shipped Lot kart with ``coefficient`` of ``block`` written as ``value`` (added
    to the block when the file does not give it)."""
    lines = LOT.read_text(encoding="utf-8").splitlines()
    found, inside, done = [], "", False
    for line in lines:
        if not line.startswith(" "):
            if inside == block and not done:
                found.append(f"  {coefficient}: {value!r}")
                done = True
            inside = line.split(":")[0]
        if inside == block and line.strip().startswith(f"{coefficient}:"):
            line, done = f"  {coefficient}: {value!r}", True
        found.append(line)
    if inside == block and not done:
        found.append(f"  {coefficient}: {value!r}")
    path = tmp_path / f"{name or 'lot-edited'}.yaml"
    path.write_text("\n".join(found) + "\n", encoding="utf-8")
    return str(path)


def limit_rows(cli, *args: str) -> list[dict[str, str]]:
    run = cli("limit", *args, "--speed", "60km/h", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    return read_csv(run.stdout)[1]


def limit_of(cli, path: str) -> float:
    return float(limit_rows(cli, path)[0]["max_lateral_acceleration"])


def test_a_set_coefficient_is_the_file_with_it_edited(cli, tmp_path: Path) -> None:
    path = edited(tmp_path, "rear_tyre", "pDy1", 1.6, name="lot-kart-2016")
    by_file = limit_rows(cli, path)
    by_set = limit_rows(cli, "lot-kart-2016", "--set", "rear_tyre.pDy1=1.6")
    assert by_set == by_file
    assert by_set != limit_rows(cli, "lot-kart-2016")  # the peak friction moves the limit


def test_a_relative_coefficient_changes_the_blocks_value(cli, tmp_path: Path) -> None:
    # lambda_muy is 1 unless given: ×1.1 is 1.1
    path = edited(tmp_path, "rear_tyre", "lambda_muy", 1.1)
    relative = limit_rows(cli, "lot-kart-2016", "--set", "rear_tyre.lambda_muy*=1.1")
    assert float(relative[0]["max_lateral_acceleration"]) == pytest.approx(
        limit_of(cli, path), rel=1e-12
    )
    path = edited(tmp_path, "front_tyre", "pDy1", 1.5 - 0.1)
    minus = limit_rows(cli, "lot-kart-2016", "--set", "front_tyre.pDy1-=0.1")
    assert float(minus[0]["max_lateral_acceleration"]) == pytest.approx(
        limit_of(cli, path), rel=1e-12
    )


def magic_formula_slope(pKy1: float, pKy2: float, pKy4: float, Fz0: float, Fz: float) -> float:
    """Kyα = pKy1 Fz0 sin(pKy4 atan(Fz / (Fz0 pKy2))), N/rad (Fz0 with λFz0 applied)."""
    return pKy1 * Fz0 * math.sin(pKy4 * math.atan(Fz / (Fz0 * pKy2)))


def test_the_linear_model_follows_a_stiffness_coefficient(cli) -> None:
    run = cli("show", "lot-kart-2016", "--set", "rear_tyre.pKy1*=1.1", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    rows = {r["parameter"]: r for r in read_csv(run.stdout)[1]}
    # the rear tyre's static load: m g a / (2 l), a = 0.645 m of l = 1.045 m
    Fz = 165.0 * G * 0.645 / 1.045 / 2
    expected = 2 * magic_formula_slope(37.6 * 1.1, 1.6, 2.0, 1.6 * 560.0, Fz)
    assert float(rows["rear_cornering_stiffness"]["value"]) == pytest.approx(expected, rel=1e-12)
    assert rows["rear_tyre.pKy1"]["source"] == "--set"
    # a coefficient of the peak, not the slope, leaves the file's stiffness key alone
    run = cli("show", "lot-kart-2016", "--set", "rear_tyre.pDy1=1.6", "-f", "csv")
    rows = {r["parameter"]: r for r in read_csv(run.stdout)[1]}
    assert float(rows["rear_cornering_stiffness"]["value"]) == 41872.35554949425


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ("reference", "--set", "rear_tyre.pDy1=1.6"),
            "--set rear_tyre.pDy1: reference gives no rear_tyre block; give it there first",
        ),
        (
            ("lot-kart-2016", "--set", "front_tyre.pDx1=1"),
            "--set front_tyre.pDx1: unknown key (did you mean 'front_tyre.pDy1'?)",
        ),
        (
            ("lot-kart-2016", "--set", "rear_tyre.pDy1=-1"),
            "--set rear_tyre.pDy1: must be greater than zero, got -1.0",
        ),
        (
            ("lot-kart-2016", "--set", "rear_tyre.pEy1+=0.5"),
            "--set rear_tyre.pEy1+=0.5: must be at most 1, got 1.4; the Magic Formula's "
            "curvature factor E is at most 1",
        ),
    ],
)
def test_bad_coefficients_are_refused_in_one_line(cli, args: tuple[str, ...], message: str) -> None:
    run = cli("show", *args)
    assert run.exit_code == ExitStatus.USAGE
    assert run.stdout == ""
    assert run.stderr == f"kartcli: error: {message}\n"


def test_a_sweep_over_a_coefficient_is_the_limit_of_each_edited_file(cli, tmp_path: Path) -> None:
    run = cli(
        "sweep",
        "lot-kart-2016",
        "--vary",
        "rear_tyre.pDy1=1.3:1.7:0.1",
        "--vary",
        "speed=60km/h",
        "--figures",
        "max_lateral_acceleration",
        "--model",
        "kart",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    header, rows = read_csv(run.stdout)
    assert header == ["config", "rear_tyre.pDy1", "speed", "model", "max_lateral_acceleration"]
    assert [float(r["rear_tyre.pDy1"]) for r in rows] == pytest.approx([1.3, 1.4, 1.5, 1.6, 1.7])
    for row in rows:
        value = float(row["rear_tyre.pDy1"])
        path = edited(tmp_path, "rear_tyre", "pDy1", value)
        assert float(row["max_lateral_acceleration"]) == pytest.approx(
            limit_of(cli, path), rel=1e-9
        )


def test_a_sweep_refuses_a_coefficient_of_a_block_the_file_lacks(cli) -> None:
    run = cli("sweep", "reference", "--vary", "rear_tyre.pDy1=1.3,1.5", "--vary", "speed=20")
    assert run.exit_code == ExitStatus.USAGE
    assert run.stderr == (
        "kartcli: error: --vary rear_tyre.pDy1: reference gives no rear_tyre block; give it "
        "there first\n"
    )


def test_montecarlo_with_a_peak_friction_tolerance(cli, tmp_path: Path) -> None:
    """P(max a_y < 1.4 g) with ±5 % pDy1: each sample's limit against the limit of its
    own edited file, and the probability counted from those."""
    samples = tmp_path / "samples.csv"
    run = cli(
        "montecarlo",
        "lot-kart-2016",
        "--tolerance",
        "rear_tyre.pDy1=±5%",
        "--figures",
        "max_lateral_acceleration@u=60km/h",
        "--model",
        "kart",
        "--samples",
        "6",
        "--seed",
        "7",
        "--samples-out",
        str(samples),
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    header, rows = read_csv(samples.read_text(encoding="utf-8"))
    assert header == [
        "config",
        "sample",
        "model",
        "rear_tyre.pDy1",
        "max_lateral_acceleration@u=60km/h",
    ]
    independent = []
    for row in rows:
        value = float(row["rear_tyre.pDy1"])
        assert 1.5 * 0.95 <= value <= 1.5 * 1.05
        limit = limit_of(cli, edited(tmp_path, "rear_tyre", "pDy1", value))
        assert float(row["max_lateral_acceleration@u=60km/h"]) == pytest.approx(limit, rel=1e-9)
        independent.append(limit)
    stats = read_csv(run.stdout)[1][0]
    assert float(stats["mean"]) == pytest.approx(sum(independent) / len(independent), rel=1e-9)
    below = sum(limit < 1.4 * G for limit in independent) / len(independent)
    counted = sum(float(r["max_lateral_acceleration@u=60km/h"]) < 1.4 * G for r in rows)
    assert counted / len(rows) == below


def test_target_adjusts_a_stiffness_coefficient(cli, tmp_path: Path) -> None:
    run = cli(
        "target",
        "lot-kart-2016",
        "--figure",
        "understeer_gradient",
        "--value",
        "1deg/g",
        "--adjust",
        "rear_tyre.pKy1",
        "--speed",
        "60km/h",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    (row,) = read_csv(run.stdout)[1]
    assert row["parameter"] == "rear_tyre.pKy1"
    # the edited file's linear gradient: the block gives C2 there, as it does once pKy1 moves
    path = Path(edited(tmp_path, "rear_tyre", "pKy1", float(row["value"])))
    lines = path.read_text(encoding="utf-8").splitlines()
    kept = [line for line in lines if not line.startswith("rear_cornering_stiffness")]
    path.write_text("\n".join(kept) + "\n", encoding="utf-8")
    run = cli(
        "sweep",
        str(path),
        "--vary",
        "speed=60km/h",
        "--figures",
        "understeer_gradient",
        "--model",
        "kart",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    (swept,) = read_csv(run.stdout)[1]
    assert float(swept["understeer_gradient"]) == pytest.approx(math.radians(1) / G, rel=1e-9)


def test_a_nonlinear_coefficient_needs_a_limit_figure_to_adjust(cli) -> None:
    run = cli(
        "target",
        "lot-kart-2016",
        "--figure",
        "understeer_gradient",
        "--value",
        "1deg/g",
        "--adjust",
        "rear_tyre.pDy1",
        "--speed",
        "60km/h",
    )
    assert run.exit_code == ExitStatus.USAGE
    assert run.stderr.startswith(
        "kartcli: error: --adjust rear_tyre.pDy1: it moves only the nonlinear model's figures: "
        "ask for a limit figure; expected one of"
    )


def test_compare_takes_the_limit_figures_where_a_setup_has_the_nonlinear_keys(
    cli, tmp_path: Path
) -> None:
    path = edited(tmp_path, "rear_tyre", "pDy1", 1.6)
    run = cli("compare", "lot-kart-2016", path, "reference", "--speed", "60km/h", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    rows = {(r["setup"], r["figure"]): r for r in read_csv(run.stdout)[1]}
    names = ("max_lateral_acceleration", "steer_at_limit")
    for setup, config in (("lot-kart-2016", "lot-kart-2016"), ("lot-edited", path)):
        (limit,) = limit_rows(cli, config)
        for name in names:
            row = rows[setup, f"{name}@u=60km/h"]
            assert float(row["value"]) == float(limit[name])
    grip = rows["lot-edited", "max_lateral_acceleration@u=60km/h"]
    base = rows["lot-kart-2016", "max_lateral_acceleration@u=60km/h"]
    assert float(grip["delta"]) == float(grip["value"]) - float(base["value"])
    assert grip["unit"] == "m/s²"
    # the coefficient that differs is a parameter row, as a key that differs is
    assert float(rows["lot-edited", "rear_tyre.pDy1"]["value"]) == 1.6
    assert float(rows["lot-kart-2016", "rear_tyre.pDy1"]["value"]) == 1.5
    assert rows["reference", "rear_tyre.pDy1"]["value"] == ""  # it has no tyre blocks
    # the reference kart has no whole tyres: no limit, and no delta to the base
    assert rows["reference", "max_lateral_acceleration@u=60km/h"]["value"] == ""
    assert rows["reference", "max_lateral_acceleration@u=60km/h"]["delta"] == ""
    # the inner wheels of the Lot kart lift at neither end before the limit
    assert rows["lot-kart-2016", "rear_lift_lateral_acceleration@u=60km/h"]["value"] == ""


def test_compare_of_karts_without_the_nonlinear_keys_has_no_limit_rows(cli) -> None:
    run = cli("compare", "reference", "reference", "--set", "mass=170kg", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    assert not any("max_lateral" in r["figure"] for r in read_csv(run.stdout)[1])


def test_sensitivity_of_the_limit_against_the_limits_of_edited_files(cli, tmp_path: Path) -> None:
    """The central difference of ``limit`` itself on kart files edited by ±1 %: the rear
    peak friction, the rear cornering stiffness (its pKy1, the whole tyre) and the mass."""
    run = cli("sensitivity", "lot-kart-2016", "--speed", "60km/h", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    rows = {
        (r["parameter"], r["figure"]): r
        for r in read_csv(run.stdout)[1]
        if r["figure"] == "max_lateral_acceleration@u=60km/h"
    }
    F = limit_of(cli, str(LOT))
    for parameter, block, coefficient, nominal in (
        ("rear_tyre.pDy1", "rear_tyre", "pDy1", 1.5),
        ("rear_cornering_stiffness", "rear_tyre", "pKy1", 37.6),
    ):
        down, up = (
            limit_of(cli, edited(tmp_path, block, coefficient, nominal * s)) for s in (0.99, 1.01)
        )
        row = rows[parameter, "max_lateral_acceleration@u=60km/h"]
        assert row["method"] == "central difference ±1 %"
        assert float(row["value"]) == F
        assert float(row["elasticity"]) == pytest.approx((up - down) / 0.02 / F, abs=1e-6)
    down, up = (
        float(
            limit_rows(cli, "lot-kart-2016", "--set", f"mass={165.0 * s!r}")[0][
                "max_lateral_acceleration"
            ]
        )
        for s in (0.99, 1.01)
    )
    row = rows["mass", "max_lateral_acceleration@u=60km/h"]
    assert float(row["derivative"]) == pytest.approx((up - down) / (0.02 * 165.0), abs=1e-9)
    # the peak friction scales the whole lateral force: a 1 % rise is most of 1 % more grip
    assert (
        0.5 < float(rows["rear_tyre.pDy1", "max_lateral_acceleration@u=60km/h"]["elasticity"]) < 1
    )


def test_sensitivity_of_a_kart_without_the_nonlinear_keys_has_only_analytic_rows(cli) -> None:
    run = cli("sensitivity", "reference", "--speed", "60km/h", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    assert {r["method"] for r in read_csv(run.stdout)[1]} == {"analytic"}


def test_compare_shows_only_the_coefficients_that_differ(cli) -> None:
    run = cli(
        "compare", "lot-kart-2016", "lot-kart-2016", "--set", "rear_tyre.pDy1*=1.1", "-f", "csv"
    )
    assert run.exit_code == 0, run.stderr
    rows = read_csv(run.stdout)[1]
    differing = [r for r in rows if "_tyre." in r["figure"]]
    assert [(r["setup"], r["figure"]) for r in differing] == [
        ("lot-kart-2016", "rear_tyre.pDy1"),
        ("lot-kart-2016 (rear_tyre.pDy1 ×1.1)", "rear_tyre.pDy1"),
    ]
    assert float(differing[1]["value"]) == 1.5 * 1.1


def test_a_stiffness_coefficient_and_its_stiffness_key_are_alternatives(cli) -> None:
    run = cli(
        "sweep", "lot-kart-2016", "--vary", "rear_tyre.pKy1=30,40",
        "--vary", "rear_cornering_stiffness=40000,42000", "--vary", "speed=20",
    )  # fmt: skip
    assert run.exit_code == ExitStatus.USAGE
    assert run.stderr == (
        "kartcli: error: --vary: rear_tyre.pKy1 and rear_cornering_stiffness both give "
        "rear_cornering_stiffness; vary only one\n"
    )
    # two coefficients of one stiffness are one way of giving it
    run = cli(
        "sweep", "lot-kart-2016", "--vary", "rear_tyre.pKy1=30,40",
        "--vary", "rear_tyre.pKy2=1.5,1.6", "--vary", "speed=20", "--figures",
        "understeer_gradient", "--model", "kart", "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    assert len(read_csv(run.stdout)[1]) == 4
