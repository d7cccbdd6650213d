"""Tyre stiffnesses in kart files: per axle, per tyre, or from Magic Formula tyre blocks,
exactly one way each; what `show` lists for each; how --set and --vary replace them."""

from __future__ import annotations

from pathlib import Path

import pytest

from kartcli import dynamics
from kartcli.errors import InputError
from kartcli.inputs.karts import from_mapping, load_kart
from tests.conftest import (
    complex_step_slope,
    lateral_force_mf61,
    longitudinal_force_pac2002,
    read_csv,
)

G = 9.80665  # standard gravity, the loads of a kart file's tyre blocks

BASE = {
    "mass": "165 kg",
    "yaw_inertia": "25 kg m^2",
    "wheelbase": "1045 mm",
    "cg_to_rear_axle": "400 mm",
    "rear_track": "1200 mm",
}
AXLES = {
    "front_cornering_stiffness": "25000 N/rad",
    "rear_cornering_stiffness": "42000 N/rad",
    "rear_slip_stiffness": "24000 N",
}
#: The tyres of kartcli's club kart (docs/examples/club-kart.xml).
FRONT_TYRE = {"pKy1": 31.8, "pKy2": 1.45, "pKy4": 1.85, "nominal_load": "480 N", "lambda_Fz0": 1.5}
REAR_TYRE = {
    "pKy1": 38.0,
    "pKy2": 1.55,
    "pKy4": 1.9,
    "pKx1": 22.5,
    "pKx2": 2.5,
    "pKx3": -0.3,
    "nominal_load": "0.52 kN",
    "lambda_Fz0": 1.5,
}
#: Their nominal loads Fz0, N, as numbers.
NOMINAL_LOAD = {"front": 480.0, "rear": 520.0}
BLOCKS = {"front_tyre": FRONT_TYRE, "rear_tyre": REAR_TYRE}


def kart(**keys: object) -> dict[str, object]:
    return {**BASE, **keys}


def refusal(document: dict[str, object]) -> str:
    with pytest.raises(InputError) as error:
        from_mapping(document, "kart.yaml", "kart")
    return str(error.value)


def write(tmp_path: Path, document: dict[str, object], name: str = "kart.yaml") -> str:
    import yaml

    path = tmp_path / name
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return str(path)


def static_tyre_loads(m: float, a: float, b: float) -> tuple[float, float]:
    """Per tyre, front and rear: the axle loads from the force and moment balance, halved."""
    return m * G * b / (a + b) / 2, m * G * a / (a + b) / 2


def slopes_of_the_blocks(m: float, a: float, b: float) -> dict[str, float]:
    """Axle stiffnesses of BLOCKS' tyres at the static loads, as slopes of their forces."""
    front, rear = static_tyre_loads(m, a, b)
    shape = {"pCy1": 1.5, "pDy1": 1.4, "pEy1": 0.3}

    def lateral(tyre: dict[str, object], Fz: float, Fz0: float) -> float:
        c = {p: float(tyre[p]) for p in ("pKy1", "pKy2", "pKy4")}  # type: ignore[arg-type]
        nominal = {"nominal_load": Fz0, "lambda_Fz0": 1.5}
        force = lambda alpha: lateral_force_mf61(alpha, Fz, **c, **shape, **nominal)  # noqa: E731
        return float(complex_step_slope(force))

    def longitudinal(Fz: float) -> float:
        return float(
            complex_step_slope(
                lambda kappa: longitudinal_force_pac2002(
                    kappa,
                    Fz,
                    PCX1=1.6,
                    PDX1=1.2,
                    PEX1=0.4,
                    PKX1=22.5,
                    PKX2=2.5,
                    PKX3=-0.3,
                    FZ0=NOMINAL_LOAD["rear"],
                    LFZO=1.5,
                )
            )
        )

    return {
        "front_cornering_stiffness": 2 * lateral(FRONT_TYRE, front, NOMINAL_LOAD["front"]),
        "rear_cornering_stiffness": 2 * lateral(REAR_TYRE, rear, NOMINAL_LOAD["rear"]),
        "rear_slip_stiffness": 2 * longitudinal(rear),
    }


# Per-tyre keys --------------------------------------------------------------------------


def test_a_tyre_key_gives_half_the_axle() -> None:
    per_tyre = from_mapping(
        kart(
            front_tyre_cornering_stiffness="218 N/deg",
            rear_tyre_cornering_stiffness="21 kN/rad",
            rear_tyre_slip_stiffness="12000 N",
        ),
        "kart.yaml",
        "kart",
    )
    axle = from_mapping(
        kart(
            front_cornering_stiffness="436 N/deg",
            rear_cornering_stiffness="42 kN/rad",
            rear_slip_stiffness="24000 N",
        ),
        "kart.yaml",
        "kart",
    )
    assert per_tyre.kart == axle.kart
    assert dynamics.understeer_gradient_ordinary(
        per_tyre.kart
    ) == dynamics.understeer_gradient_ordinary(axle.kart)


@pytest.mark.parametrize(
    "axle, tyre, block",
    [
        ("front_cornering_stiffness", "front_tyre_cornering_stiffness", "front_tyre"),
        ("rear_cornering_stiffness", "rear_tyre_cornering_stiffness", "rear_tyre"),
        ("rear_slip_stiffness", "rear_tyre_slip_stiffness", "rear_tyre"),
    ],
)
def test_each_stiffness_is_given_exactly_one_way(axle: str, tyre: str, block: str) -> None:
    others = {k: v for k, v in AXLES.items() if k != axle}
    meaning = {
        "front_cornering_stiffness": "whole front axle (C1)",
        "rear_cornering_stiffness": "whole rear axle (C2)",
        "rear_slip_stiffness": "whole rear axle, per unit slip (Cx2)",
    }[axle]
    name = {
        "front_cornering_stiffness": "the front cornering stiffness (C1)",
        "rear_cornering_stiffness": "the rear cornering stiffness (C2)",
        "rear_slip_stiffness": "the rear slip stiffness (Cx2)",
    }[axle]
    assert refusal(kart(**others, **{axle: "1000", tyre: "1000"})) == (
        f"kart.yaml: {name} must be given by exactly one of {axle}, {tyre}, {block}; "
        f"the file gives {axle} and {tyre}"
    )
    both = kart(**others, **{tyre: "1000", block: BLOCKS[block]})
    if block == "rear_tyre":  # the block gives the other rear stiffness too
        both = {
            **BASE,
            "front_cornering_stiffness": "25000 N/rad",
            tyre: "1000",
            block: BLOCKS[block],
        }
    assert f"the file gives {tyre} and {block}" in refusal(both)
    missing = refusal(kart(**others))
    assert missing.startswith(f"kart.yaml: missing key '{axle}' ({meaning}, a ")
    assert missing.endswith(f"; or '{tyre}' for one tyre, or a '{block}' block)")


def test_show_lists_the_given_and_the_derived_stiffness(cli, tmp_path: Path) -> None:
    path = write(
        tmp_path,
        kart(
            front_tyre_cornering_stiffness="12500 N/rad",
            rear_cornering_stiffness="42000 N/rad",
            rear_tyre_slip_stiffness="12000 N",
        ),
    )
    run = cli("show", path, "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""
    _, rows = read_csv(run.stdout)
    shown = {r["parameter"]: (r["value"], r["unit"], r["source"]) for r in rows}
    assert shown["front_tyre_cornering_stiffness"] == ("12500.0", "N/rad", "file")
    assert shown["front_cornering_stiffness"] == (
        "25000.0",
        "N/rad",
        "derived: 2 × front_tyre_cornering_stiffness",
    )
    assert shown["rear_cornering_stiffness"] == ("42000.0", "N/rad", "file")
    assert shown["rear_tyre_cornering_stiffness"] == (
        "21000.0",
        "N/rad",
        "derived: rear_cornering_stiffness / 2",
    )
    assert shown["rear_slip_stiffness"][0] == "24000.0"
    assert [r["parameter"] for r in rows][-3:] == [
        "front_cornering_stiffness",
        "rear_tyre_cornering_stiffness",
        "rear_slip_stiffness",
    ]


def test_an_implausible_tyre_value_suggests_the_unit(cli, tmp_path: Path) -> None:
    document = {k: v for k, v in kart(**AXLES).items() if k != "front_cornering_stiffness"}
    path = write(tmp_path, {**document, "front_tyre_cornering_stiffness": 218})
    run = cli("critical-speed", path, "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr == (
        f"kartcli: warning: {path}: front_tyre_cornering_stiffness: 218 N/rad is outside 500 to "
        "5,000,000 N/rad; did you mean '218 kN/rad' or '218 N/deg'?\n"
    )


# Tyre blocks ----------------------------------------------------------------------------


def test_tyre_blocks_are_linearised_at_the_static_loads() -> None:
    config = from_mapping(kart(**BLOCKS), "kart.yaml", "kart")
    expected = slopes_of_the_blocks(165.0, 0.645, 0.4)
    given = {
        "front_cornering_stiffness": config.kart.C1,
        "rear_cornering_stiffness": config.kart.C2,
    }
    given["rear_slip_stiffness"] = config.kart.Cx2
    assert given == pytest.approx(expected, rel=1e-12)
    front, rear = static_tyre_loads(165.0, 0.645, 0.4)
    loads = {s.key: s.load for s in config.linearised}
    assert loads == pytest.approx(
        {
            "front_cornering_stiffness": front,
            "rear_cornering_stiffness": rear,
            "rear_slip_stiffness": rear,
        },
        rel=1e-15,
    )


def test_show_prints_the_coefficients_the_loads_and_the_stiffnesses(cli, tmp_path: Path) -> None:
    rear = {k: v for k, v in REAR_TYRE.items() if k != "lambda_Fz0"}
    path = write(tmp_path, kart(front_tyre=FRONT_TYRE, rear_tyre={**rear, "lambda_Fz0": 1.5}))
    run = cli("show", path, "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""
    _, rows = read_csv(run.stdout)
    shown = {r["parameter"]: r for r in rows}
    assert [
        (k, shown[k]["value"], shown[k]["unit"]) for k in shown if k.startswith("front_tyre.")
    ] == [
        ("front_tyre.pKy1", "31.8", ""),
        ("front_tyre.pKy2", "1.45", ""),
        ("front_tyre.pKy4", "1.85", ""),
        ("front_tyre.nominal_load", "480.0", "N"),
        ("front_tyre.lambda_Fz0", "1.5", ""),
    ]
    assert shown["rear_tyre.nominal_load"]["value"] == "520.0"  # given as 0.52 kN
    front, rear_load = static_tyre_loads(165.0, 0.645, 0.4)
    assert float(shown["front_tyre_load"]["value"]) == pytest.approx(front, rel=1e-15)
    assert shown["front_tyre_load"]["source"] == "derived: m g b / 2l, g = 9.80665 m/s²"
    assert float(shown["rear_tyre_load"]["value"]) == pytest.approx(rear_load, rel=1e-15)
    assert shown["rear_tyre_load"]["source"] == "derived: m g a / 2l, g = 9.80665 m/s²"
    expected = slopes_of_the_blocks(165.0, 0.645, 0.4)
    for axle, tyre, block, load in (
        ("front_cornering_stiffness", "front_tyre_cornering_stiffness", "front_tyre", front),
        ("rear_cornering_stiffness", "rear_tyre_cornering_stiffness", "rear_tyre", rear_load),
        ("rear_slip_stiffness", "rear_tyre_slip_stiffness", "rear_tyre", rear_load),
    ):
        assert float(shown[tyre]["value"]) == pytest.approx(expected[axle] / 2, rel=1e-12)
        assert shown[tyre]["source"] == f"derived: {block} at {load:.1f} N"
        assert float(shown[axle]["value"]) == pytest.approx(expected[axle], rel=1e-12)
        assert shown[axle]["source"] == f"derived: 2 × {tyre}"


def test_lambda_fz0_defaults_to_one(cli, tmp_path: Path) -> None:
    block = {k: v for k, v in FRONT_TYRE.items() if k != "lambda_Fz0"}
    config = from_mapping(
        kart(front_tyre=block, **{k: v for k, v in AXLES.items() if "front" not in k}), "k", "k"
    )
    scaled = from_mapping(
        kart(
            front_tyre={**block, "lambda_Fz0": 1.0},
            **{k: v for k, v in AXLES.items() if "front" not in k},
        ),
        "k",
        "k",
    )
    assert config.kart == scaled.kart
    path = write(
        tmp_path, kart(front_tyre=block, **{k: v for k, v in AXLES.items() if "front" not in k})
    )
    _, rows = read_csv(cli("show", path, "-f", "csv").stdout)
    assert {r["parameter"]: r["source"] for r in rows}["front_tyre.lambda_Fz0"] == "default"


def test_a_rear_block_may_give_one_rear_stiffness() -> None:
    lateral = {k: v for k, v in REAR_TYRE.items() if not k.startswith("pKx")}
    config = from_mapping(
        kart(front_tyre=FRONT_TYRE, rear_tyre=lateral, rear_slip_stiffness="24 kN"), "k", "k"
    )
    assert config.kart.Cx2 == 24000.0
    assert config.tyres["rear_tyre"].gives == ("rear_cornering_stiffness",)


def test_stiffness_follows_the_load_under_set_and_vary(cli, tmp_path: Path) -> None:
    path = write(tmp_path, kart(**BLOCKS))
    heavier = load_kart(path, {"mass": "200 kg"})
    expected = slopes_of_the_blocks(200.0, 0.645, 0.4)
    C1 = heavier.kart.C1
    assert expected["front_cornering_stiffness"] == pytest.approx(C1, rel=1e-12)
    swept = cli(
        "sweep",
        path,
        "--vary",
        "mass=165,200",
        "--figures",
        "locked_axle_coefficient",
        "--model",
        "kart",
        "-f",
        "csv",
    )
    assert swept.exit_code == 0, swept.stderr
    _, rows = read_csv(swept.stdout)
    for row, m in zip(rows, (165.0, 200.0), strict=True):
        one = load_kart(path, {"mass": m})
        assert float(row["locked_axle_coefficient"]) == dynamics.locked_axle_coefficient(one.kart)
    assert rows[0]["locked_axle_coefficient"] != rows[1]["locked_axle_coefficient"]


def test_set_and_vary_of_a_stiffness_replace_the_block(cli, tmp_path: Path) -> None:
    path = write(tmp_path, kart(**BLOCKS))
    config = load_kart(path, {"rear_slip_stiffness": "30 kN"})
    assert config.kart.Cx2 == 30000.0
    assert config.tyres["rear_tyre"].gives == ("rear_cornering_stiffness",)
    assert config.kart.C2 == load_kart(path).kart.C2  # the block still gives C2
    per_tyre = load_kart(path, {"front_tyre_cornering_stiffness": "13000 N/rad"})
    assert per_tyre.kart.C1 == 26000.0 and "front_tyre" not in per_tyre.tyres
    swept = cli(
        "sweep",
        path,
        "--vary",
        "front_tyre_cornering_stiffness=12000,13000",
        "--figures",
        "locked_axle_coefficient",
        "--model",
        "kart",
        "-f",
        "csv",
    )
    _, rows = read_csv(swept.stdout)
    for row, K in zip(rows, (12000.0, 13000.0), strict=True):
        one = load_kart(path, {"front_tyre_cornering_stiffness": K})
        assert float(row["locked_axle_coefficient"]) == dynamics.locked_axle_coefficient(one.kart)
    run = cli(
        "sweep",
        path,
        "--vary",
        "front_tyre_cornering_stiffness=12000",
        "--vary",
        "front_cornering_stiffness=24000",
        "-f",
        "csv",
    )
    assert run.exit_code == 2 and run.stderr == (
        "kartcli: error: --vary: front_tyre_cornering_stiffness and front_cornering_stiffness "
        "both give front_cornering_stiffness; vary only one\n"
    )


def test_a_block_cannot_be_set_on_the_command_line(cli) -> None:
    run = cli("show", "reference", "--set", "front_tyre=1")
    assert run.exit_code == 2 and run.stderr == (
        "kartcli: error: --set front_tyre: a tyre block is given in the kart file; set "
        "front_tyre_cornering_stiffness or front_cornering_stiffness, or a coefficient as "
        "front_tyre.pDy1, instead\n"
    )


def test_compare_shows_the_stiffnesses_a_block_gives(cli, tmp_path: Path) -> None:
    path = write(tmp_path, kart(**BLOCKS))
    _, rows = read_csv(cli("compare", "reference", path, "-f", "csv").stdout)
    mine = {r["figure"]: r for r in rows if r["setup"] == "kart"}
    expected = slopes_of_the_blocks(165.0, 0.645, 0.4)
    for key in ("front_cornering_stiffness", "rear_cornering_stiffness", "rear_slip_stiffness"):
        assert float(mine[key]["value"]) == pytest.approx(expected[key], rel=1e-12)


BLOCK_CASES = {
    "not a mapping": (
        {"front_tyre": "31.8"},
        "kart.yaml: front_tyre: expected a mapping of Magic Formula coefficients (pKy1, pKy2, "
        "pKy4, nominal_load, lambda_Fz0, pCy1, pDy1, pEy1, lambda_muy), got str",
    ),
    "unknown coefficient": (
        {"front_tyre": {**FRONT_TYRE, "pKy3": 0.1}},
        "kart.yaml: front_tyre: unknown coefficient 'pKy3' (did you mean 'pKy4'?); a front_tyre "
        "block takes pKy1, pKy2, pKy4, nominal_load, lambda_Fz0, pCy1, pDy1, pEy1, lambda_muy",
    ),
    "combined slip at the front": (
        {"front_tyre": {**FRONT_TYRE, "rBy1": 10.0}},
        "kart.yaml: front_tyre: unknown coefficient 'rBy1'",
    ),
    "zero peak factor": (
        {"front_tyre": {**FRONT_TYRE, "pDy1": 0}},
        "kart.yaml: front_tyre: pDy1: must be greater than zero, got 0",
    ),
    "negative shape factor": (
        {"front_tyre": {**FRONT_TYRE, "pCy1": -1.7}},
        "kart.yaml: front_tyre: pCy1: must be greater than zero, got -1.7",
    ),
    "curvature above one": (
        {"front_tyre": {**FRONT_TYRE, "pEy1": 1.5}},
        "kart.yaml: front_tyre: pEy1: must be at most 1, got 1.5; the Magic Formula's "
        "curvature factor E is at most 1",
    ),
    "zero friction scale": (
        {"front_tyre": {**FRONT_TYRE, "lambda_muy": 0}},
        "kart.yaml: front_tyre: lambda_muy: must be greater than zero, got 0",
    ),
    "longitudinal at the front": (
        {"front_tyre": {**FRONT_TYRE, "pKx1": 22.5}},
        "kart.yaml: front_tyre: unknown coefficient 'pKx1'",
    ),
    "text coefficient": (
        {"front_tyre": {**FRONT_TYRE, "pKy1": "31.8"}},
        "kart.yaml: front_tyre: pKy1: expected a number, got '31.8'",
    ),
    "boolean coefficient": (
        {"front_tyre": {**FRONT_TYRE, "pKy4": True}},
        "kart.yaml: front_tyre: pKy4: expected a number, got 'True'",
    ),
    "no nominal load": (
        {"front_tyre": {k: v for k, v in FRONT_TYRE.items() if k != "nominal_load"}},
        "kart.yaml: front_tyre: missing nominal_load, the tyre's nominal vertical load Fz0 (N)",
    ),
    "load in kg": (
        {"front_tyre": {**FRONT_TYRE, "nominal_load": "49 kg"}},
        "kart.yaml: front_tyre: nominal_load: 'kg' is a unit of mass, not of force",
    ),
    "zero load": (
        {"front_tyre": {**FRONT_TYRE, "nominal_load": 0}},
        "kart.yaml: front_tyre: nominal_load: must be greater than zero, got 0",
    ),
    "negative scale": (
        {"front_tyre": {**FRONT_TYRE, "lambda_Fz0": -1}},
        "kart.yaml: front_tyre: lambda_Fz0: must be greater than zero, got -1",
    ),
    "part of a stiffness": (
        {"front_tyre": {k: v for k, v in FRONT_TYRE.items() if k != "pKy4"}},
        "kart.yaml: front_tyre: has pKy1, pKy2 but not pKy4; the cornering stiffness needs "
        "pKy1, pKy2, pKy4",
    ),
    "no stiffness": (
        {"front_tyre": {"nominal_load": 480}},
        "kart.yaml: front_tyre: gives no stiffness; expected pKy1, pKy2, pKy4",
    ),
    "pky2 zero": (
        {"front_tyre": {**FRONT_TYRE, "pKy2": 0}},
        "kart.yaml: front_tyre: pKy2: must not be zero; it divides the load in Kyα",
    ),
    "iso-signed pky1": (
        {"front_tyre": {**FRONT_TYRE, "pKy1": -31.8}},
        "kart.yaml: front_tyre: pKy1 -31.8, pKy2 1.45, pKy4 1.85 give a cornering stiffness of "
        "-11643.2 N/rad per tyre at Fz = 309.7 N; expected a positive one",
    ),
}


@pytest.mark.parametrize("block, says", BLOCK_CASES.values(), ids=BLOCK_CASES.keys())
def test_bad_blocks_are_refused_naming_the_block(block: dict[str, object], says: str) -> None:
    others = {k: v for k, v in AXLES.items() if k != "front_cornering_stiffness"}
    message = refusal(kart(**others, **block))
    assert message.startswith(says), message


def test_a_block_stiffness_outside_the_plausible_range_is_warned_of(cli, tmp_path: Path) -> None:
    others = {k: v for k, v in AXLES.items() if k != "front_cornering_stiffness"}
    path = write(tmp_path, kart(**others, front_tyre={**FRONT_TYRE, "pKy1": 0.001}))
    run = cli("critical-speed", path, "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr.startswith(
        f"kartcli: warning: {path}: front_tyre: gives front_cornering_stiffness 0.732"
    )
    assert run.stderr.endswith("N/rad, outside 1,000 to 10,000,000 N/rad (at 309.7 N per tyre)\n")
