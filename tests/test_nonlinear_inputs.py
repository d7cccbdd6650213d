"""The nonlinear model's inputs: its kart-file keys, whole Magic Formula tyre blocks beside
the linear model's stiffnesses, the kart built from them, and the one message that says
what a kart file lacks for it. The shipped configs/lot-kart-2016.yaml is fastest-lap's
published Lot kart as ``kartcli import`` writes it."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import pytest

from kartcli.errors import InputError
from kartcli.inputs.karts import from_mapping, load_kart
from kartcli.inputs.nonlinear_kart import nonlinear_parameters
from tests.conftest import complex_step_slope, lateral_force_mf61, longitudinal_force_pac2002

ROOT = Path(__file__).parent.parent
LOT_XML = ROOT / "tests" / "data" / "roberto-lot-kart-2016.xml"
G = 9.80665  # standard gravity: the loads of tyre blocks and of the nonlinear model

BASE = {
    "mass": "165 kg",
    "yaw_inertia": "25 kg m^2",
    "wheelbase": "1045 mm",
    "cg_to_rear_axle": "400 mm",
    "rear_track": "1200 mm",
    "front_track": "1055 mm",
    "cg_height": "250 mm",
    "rear_roll_share": "74 %",
}
#: fastest-lap's Lot kart tyres (tests/data/roberto-lot-kart-2016.xml), typed by hand.
FRONT = {
    "pCy1": 2.13,
    "pDy1": 1.5,
    "pEy1": 0.8,
    "pKy1": 34.1,
    "pKy2": 1.6,
    "pKy4": 2.0,
    "nominal_load": "560 N",
    "lambda_Fz0": 1.6,
}
REAR = {
    "pCy1": 2.3,
    "pDy1": 1.5,
    "pEy1": 0.9,
    "pKy1": 37.6,
    "pKy2": 1.6,
    "pKy4": 2.0,
    "pCx1": 2.3,
    "pDx1": 0.9,
    "pEx1": 0.95,
    "pKx1": 20.0,
    "pKx2": 1.0,
    "pKx3": -0.5,
    "rBx1": 14.0,
    "rCx1": 1.0,
    "rBy1": 12.0,
    "rCy1": 0.6,
    "nominal_load": "560 N",
    "lambda_Fz0": 1.6,
}
TYRES = {"front_tyre": FRONT, "rear_tyre": REAR}


def config(document: Mapping[str, object], overrides: Mapping[str, object] | None = None):
    return from_mapping(document, "kart.yaml", "kart", overrides)


def parameters(document: Mapping[str, object], overrides: Mapping[str, object] | None = None):
    loaded = config(document, overrides)
    where = {key: origin.where for key, origin in loaded.origins.items()}
    return nonlinear_parameters(loaded.kart, loaded.values, loaded.tyres, loaded.source, where)


def refusal(document: Mapping[str, object], overrides: Mapping[str, object] | None = None) -> str:
    with pytest.raises(InputError) as error:
        parameters(document, overrides)
    assert "\n" not in str(error.value) and error.value.status == 2
    return str(error.value)


def test_the_nonlinear_kart_takes_each_key_in_si_and_the_blocks_whole() -> None:
    found = parameters({**BASE, **TYRES, "drag_area": "0.7 m^2", "air_density": "1.18 kg/m3"})
    assert {k: v for k, v in found.items() if k not in ("front", "rear")} == {
        "m": 165.0,
        "J": 25.0,
        "a": pytest.approx(0.645, rel=1e-15),
        "b": 0.4,
        "t2": 1.2,
        "t1": 1.055,
        "h": 0.25,
        "roll_share": 0.74,
        "drag_area": 0.7,
        "air_density": 1.18,
    }
    assert found["front"] == {**FRONT, "nominal_load": 560.0, "lambda_muy": 1.0}
    assert found["rear"] == {**REAR, "nominal_load": 560.0, "lambda_muy": 1.0}


def test_no_drag_and_sea_level_air_unless_given() -> None:
    found = parameters({**BASE, **TYRES})
    assert (found["drag_area"], found["air_density"]) == (0.0, 1.2)
    scaled = parameters({**BASE, **TYRES, "rear_tyre": {**REAR, "lambda_muy": 0.8}})
    assert scaled["rear"]["lambda_muy"] == 0.8 and scaled["front"]["lambda_muy"] == 1.0


def test_one_message_names_everything_the_nonlinear_model_lacks_and_how_to_get_it() -> None:
    linear_only = {
        k: v for k, v in BASE.items() if k not in ("front_track", "cg_height", "rear_roll_share")
    }
    blocks = {
        "front_tyre": {"pKy1": 34.1, "pKy2": 1.6, "pKy4": 2.0, "nominal_load": 560},
        "rear_tyre": {k: v for k, v in REAR.items() if k not in ("pEx1", "rBy1", "rCy1")},
    }
    assert refusal({**linear_only, **blocks}) == (
        "kart.yaml: the nonlinear model needs 'front_track' (front track (t1)); 'cg_height' "
        "(height of G (h)); 'rear_roll_share' (share λ of the roll moment the rear axle takes "
        "(0 to 1)); front_tyre: pCy1, pDy1, pEy1; rear_tyre: pEx1, rBy1, rCy1; write them from "
        "a fastest-lap vehicle file with `kartcli import FILE.xml`, or see the shipped "
        "configs/lot-kart-2016.yaml (`kartcli show lot-kart-2016`) for an example"
    )
    message = refusal({**BASE, "front_cornering_stiffness": 25000, "rear_tyre": REAR})
    assert "needs a 'front_tyre' block (nominal_load, pCy1, pDy1, pEy1, pKy1, pKy2, pKy4);" in (
        message
    )
    # a kart file of the linear model alone (the shipped reference kart)
    reference = load_kart("reference")
    with pytest.raises(
        InputError, match=r"^reference: the nonlinear model needs 'rear_roll_share'"
    ):
        nonlinear_parameters(reference.kart, reference.values, reference.tyres, reference.source)


@pytest.mark.parametrize(
    "override, says",
    [
        (
            {"rear_roll_share": "120 %"},
            "--set rear_roll_share: must lie between 0 and 1 (0 % and 100 %), got 1.2",
        ),
        ({"rear_roll_share": "-0.1"}, "--set rear_roll_share: must lie between 0 and 1"),
        ({"drag_area": "-0.5"}, "--set drag_area: must be zero or greater, got -0.5"),
        ({"air_density": "0"}, "--set air_density: must be greater than zero, got 0"),
        ({"cg_height": "-250 mm"}, "--set cg_height: must be greater than zero, got -0.25"),
        ({"front_track": "0"}, "--set front_track: must be greater than zero, got 0"),
    ],
)
def test_a_nonlinear_value_out_of_range_is_refused_where_it_was_given(
    override: dict[str, object], says: str
) -> None:
    assert refusal({**BASE, **TYRES}, override).startswith(says)


def test_the_share_limits_themselves_are_accepted() -> None:
    assert parameters({**BASE, **TYRES}, {"rear_roll_share": "0"})["roll_share"] == 0.0
    assert parameters({**BASE, **TYRES}, {"rear_roll_share": "100 %"})["roll_share"] == 1.0


def test_a_whole_tyre_gives_the_stiffness_the_file_gives_no_other_way() -> None:
    """Its slope at the static load, standard gravity: the linear model's C1, C2 and Cx2 are
    the nonlinear tyres' slopes at zero slip, checked here against the Magic Formula forces
    written independently (tests/conftest.py) by complex step."""
    kart = config({**BASE, **TYRES}).kart
    front_load, rear_load = 165 * G * 0.4 / 1.045 / 2, 165 * G * 0.645 / 1.045 / 2
    nominal = {"nominal_load": 560.0, "lambda_Fz0": 1.6}
    lateral = ("pCy1", "pDy1", "pEy1", "pKy1", "pKy2", "pKy4")

    def slope(tyre: dict[str, object], load: float) -> float:
        c = {p: tyre[p] for p in lateral}
        return float(complex_step_slope(lambda s: lateral_force_mf61(s, load, **c, **nominal)))

    longitudinal = {p.upper(): REAR[p] for p in ("pCx1", "pDx1", "pEx1", "pKx1", "pKx2", "pKx3")}
    Cx = complex_step_slope(
        lambda k: longitudinal_force_pac2002(k, rear_load, **longitudinal, FZ0=560.0, LFZO=1.6)
    )
    assert pytest.approx(2 * slope(FRONT, front_load), rel=1e-12) == kart.C1
    assert pytest.approx(2 * slope(REAR, rear_load), rel=1e-12) == kart.C2
    assert kart.Cx2 == pytest.approx(2 * float(Cx), rel=1e-12)
    # the friction scale leaves the stiffness alone
    scaled = config({**BASE, **TYRES, "front_tyre": {**FRONT, "lambda_muy": 2.5}}).kart
    assert scaled.C1 == kart.C1


def test_a_key_beside_a_whole_tyre_gives_the_linear_stiffness_and_the_tyre_stays() -> None:
    both = config({**BASE, **TYRES, "front_cornering_stiffness": "25000 N/rad"})
    assert both.kart.C1 == 25000.0
    assert both.tyres["front_tyre"].gives == ()
    assert (
        parameters({**BASE, **TYRES, "front_cornering_stiffness": 25000})["front"]["pCy1"] == 2.13
    )
    # so does a --set of it, and of the rear stiffnesses
    overridden = config({**BASE, **TYRES}, {"rear_tyre_cornering_stiffness": "20000 N/rad"})
    assert overridden.kart.C2 == 40000.0 and overridden.tyres["rear_tyre"].gives == (
        "rear_slip_stiffness",
    )
    set_all = {"rear_cornering_stiffness": "42000", "rear_slip_stiffness": "24000"}
    assert parameters({**BASE, **TYRES}, set_all)["rear"]["rBx1"] == 14.0
    # a block that is no whole tyre is still one of the ways of giving it, once
    with pytest.raises(InputError, match="must be given by exactly one of"):
        config(
            {
                **BASE,
                "front_tyre": {"pKy1": 34.1, "pKy2": 1.6, "pKy4": 2.0, "nominal_load": 560},
                "front_cornering_stiffness": 25000,
                "rear_tyre": REAR,
            }
        )


def test_an_implausible_friction_scale_is_warned_of(cli, tmp_path: Path) -> None:
    import yaml

    path = tmp_path / "kart.yaml"
    path.write_text(yaml.safe_dump({**BASE, **TYRES, "rear_tyre": {**REAR, "lambda_muy": 4}}))
    run = cli("critical-speed", str(path), "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr == f"kartcli: warning: {path}: rear_tyre: lambda_muy 4 is outside 0.3 to 3\n"


def test_the_shipped_lot_kart_is_what_import_writes_from_fastest_laps_file(cli) -> None:
    written = cli("import", str(LOT_XML))
    assert written.exit_code == 0 and written.stderr == ""
    shipped = (ROOT / "configs" / "lot-kart-2016.yaml").read_text(encoding="utf-8").splitlines()
    imported = written.stdout.splitlines()
    body = shipped[shipped.index(imported[0]) :]

    def keys(lines: list[str]) -> list[str]:
        return [line for line in lines if not line.startswith(("name:", "description:"))]

    assert keys(body) == keys(imported)
    from_yaml, from_xml = load_kart("lot-kart-2016"), load_kart(str(LOT_XML))
    assert from_yaml.values == from_xml.values and from_yaml.kart == from_xml.kart
    assert from_yaml.tyres == {
        name: block.__class__(name, block.coefficients, block.gives)
        for name, block in from_xml.tyres.items()
    }


def test_the_shipped_lot_kart_is_the_published_one() -> None:
    """Against the numbers of Lot & Dal Bianco's kart as fastest-lap publishes it, typed by hand."""
    shipped = load_kart("lot-kart-2016")
    found = parameters(
        {
            **{k: v for k, v in BASE.items() if k != "rear_roll_share"},
            "rear_roll_share": shipped.values["rear_roll_share"],
            "drag_area": 0.7,
            "air_density": 1.2,
            "front_tyre": FRONT,
            "rear_tyre": REAR,
        }
    )
    where = {key: origin.where for key, origin in shipped.origins.items()}
    assert (
        nonlinear_parameters(shipped.kart, shipped.values, shipped.tyres, shipped.source, where)
        == found
    )
    assert shipped.values["rear_roll_share"] == pytest.approx(0.73853, abs=1e-5)
