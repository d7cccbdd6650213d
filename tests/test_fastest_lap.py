"""Reading fastest-lap vehicle files: the kart they give, where each value came from, and
every way a file can be refused. The files are kartcli's own club kart
(docs/examples/club-kart.xml) changed element by element."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from kartcli.errors import ExitStatus, InputError
from kartcli.inputs.fastest_lap import KART_TYPE, is_vehicle_file, parse_vehicle, read_vehicle
from kartcli.inputs.karts import build, load_kart
from kartcli.limits import MAX_FILE_BYTES
from tests.conftest import (
    CLUB_KART,
    G_FASTEST_LAP,
    expected_stiffnesses,
    vehicle_xml,
    write_vehicle,
)

STIFFNESSES = ("front_cornering_stiffness", "rear_cornering_stiffness", "rear_slip_stiffness")


def imported(text: str, name: str = "kart.xml") -> dict[str, float | str]:
    return {k: v.value for k, v in parse_vehicle(text.encode(), name).keys.items()}


def refusal(text: str | bytes, name: str = "kart.xml") -> str:
    """The one-line message a vehicle file is refused with."""
    data = text.encode() if isinstance(text, str) else text
    with pytest.raises(InputError) as error:
        parse_vehicle(data, name)
    message = str(error.value)
    assert "\n" not in message and error.value.status == ExitStatus.USAGE
    return message


def line_of(text: str, fragment: str) -> int:
    return text[: text.index(fragment)].count("\n") + 1


# The kart a file gives ---------------------------------------------------------------------


def test_geometry_is_read_in_fastest_laps_chassis_frame() -> None:
    """Origin at G, x forward: a is the front axle's x, b minus the rear axle's."""
    values = imported(
        vehicle_xml({"chassis/front_axle": "0.66 0 0.13", "chassis/rear_axle": "-0.37 0 0.13"})
    )
    assert values["wheelbase"] == pytest.approx(1.03, rel=1e-15)
    assert values["cg_to_rear_axle"] == 0.37
    assert values["cg_height"] == 0.27


@pytest.mark.parametrize(
    "changes",
    [
        {},
        {"chassis/mass": "290.0"},  # a rental kart's weight: rear loads beyond the nominal
        {"chassis/front_axle": "0.55 0 0.1", "chassis/rear_axle": "-0.5 0 0.1"},
        {"rear-tire/lateral/pure/pKy4": "1.7", "front-tire/lambdaFz0": "1.0"},
        {"rear-tire/longitudinal/pure/pKx2": "-3.0", "rear-tire/longitudinal/pure/pKx3": "0.8"},
        {"front-tire/nominal-vertical-load": "250", "front-tire/lateral/pure/pKy2": "0.9"},
    ],
    ids=["club-kart", "heavy", "g-back", "pky4", "pkx", "light-nominal"],
)
def test_axle_stiffnesses_are_twice_the_tyre_slope_at_the_static_load(
    changes: dict[str, str],
) -> None:
    xml = vehicle_xml(changes)
    values = imported(xml)
    expected = expected_stiffnesses(xml)
    for key in STIFFNESSES:
        assert values[key] == pytest.approx(expected[key], rel=1e-12), key


def test_every_key_says_where_it_came_from() -> None:
    vehicle = parse_vehicle(CLUB_KART.encode(), "club-kart.xml")
    sources = {key: item.source for key, item in vehicle.keys.items()}
    assert sources["mass"] == "vehicle/chassis/mass"
    assert sources["yaw_inertia"] == "vehicle/chassis/inertia/Izz"
    assert sources["rear_track"] == "vehicle/rear-axle/track"
    assert sources["front_track"] == "vehicle/front-axle/track"
    assert sources["rolling_radius"].startswith("vehicle/rear-tire/radius")
    assert "vehicle/chassis" in sources["wheelbase"] and "0.628" in sources["wheelbase"]
    assert "rear_axle" in sources["cg_to_rear_axle"] and "com" in sources["cg_height"]
    front_load = 172 * G_FASTEST_LAP * 0.412 / 1.04 / 2
    rear_load = 172 * G_FASTEST_LAP * 0.628 / 1.04 / 2
    assert "vehicle/front-tire lateral" in sources["front_cornering_stiffness"]
    assert f"at Fz = {front_load:.1f} N per tyre" in sources["front_cornering_stiffness"]
    assert f"at Fz = {rear_load:.1f} N per tyre" in sources["rear_cornering_stiffness"]
    assert "vehicle/rear-tire longitudinal" in sources["rear_slip_stiffness"]
    assert f"at Fz = {rear_load:.1f} N per tyre" in sources["rear_slip_stiffness"]
    assert all(sources.values())
    loads = {s.key: s.load for s in vehicle.stiffnesses}
    assert loads == pytest.approx(
        {
            "front_cornering_stiffness": front_load,
            "rear_cornering_stiffness": rear_load,
            "rear_slip_stiffness": rear_load,
        },
        rel=1e-15,
    )
    for stiffness in vehicle.stiffnesses:
        assert vehicle.keys[stiffness.key].value == 2 * stiffness.per_tyre


def test_imported_keys_make_a_valid_kart() -> None:
    vehicle = parse_vehicle(CLUB_KART.encode(), "kart.xml")
    config = build("kart.xml", "kart", vehicle.values(), vehicle.text(), {})
    assert vehicle.keys["front_cornering_stiffness"].value == config.kart.C1
    assert config.kart.a == pytest.approx(0.628, rel=1e-15)
    assert config.text["name"] == "kart"


def test_the_ordinary_counterpart_of_a_vehicle_file_keeps_where_its_other_keys_came_from() -> None:
    config = load_kart("docs/examples/club-kart.xml")
    ordinary = config.ordinary()
    assert ordinary.kart == config.kart.ordinary()
    assert ordinary.values["rear_slip_stiffness"] == 0.0 and ordinary.differential == "open"
    assert ordinary.sources == {
        key: element for key, element in config.sources.items() if key != "rear_slip_stiffness"
    }
    assert [s.key for s in ordinary.linearised] == [
        "front_cornering_stiffness",
        "rear_cornering_stiffness",
    ]


def test_elements_kartcli_does_not_use_may_be_absent() -> None:
    xml = vehicle_xml(
        {
            "chassis/aerodynamics": None,
            "rear-axle/engine": None,
            "rear-axle/brakes": None,
            "front-axle/beta-steering": None,
            "front-tire/longitudinal": None,
            "chassis/inertia/Ixx": None,
        }
    )
    # without its aerodynamics the kart has no drag: the nonlinear model's defaults
    nonlinear_only = ("drag_area", "air_density")
    assert imported(xml) == {
        k: v for k, v in imported(CLUB_KART).items() if k not in nonlinear_only
    }
    springs = vehicle_xml({"front-axle/stiffness": None, "rear-axle/stiffness": None})
    assert imported(springs) == {
        k: v for k, v in imported(CLUB_KART).items() if k != "rear_roll_share"
    }


def test_fastest_laps_own_vector_format_comments_and_declared_encodings_are_read() -> None:
    """fastest-lap writes vectors comma-separated; comments may sit inside values."""
    xml = vehicle_xml({"chassis/com": "0.0, 0.0, -0.27", "chassis/rear_axle": " -0.412,0.0,0.13 "})
    assert imported(xml) == imported(CLUB_KART)
    commented = CLUB_KART.replace("<mass>172.0</mass>", "<mass>172.0<!-- with driver --></mass>")
    assert imported(commented) == imported(CLUB_KART)
    utf16 = ('<?xml version="1.0" encoding="UTF-16"?>\n' + CLUB_KART).encode("utf-16")
    assert {k: v.value for k, v in parse_vehicle(utf16, "kart.xml").keys.items()} == imported(
        CLUB_KART
    )


def test_read_vehicle_reads_a_file(tmp_path: Path) -> None:
    path = write_vehicle(tmp_path, CLUB_KART, "club-kart.xml")
    vehicle = read_vehicle(path)
    assert vehicle.source == path
    assert vehicle.keys["name"].value == "club-kart"
    assert (
        is_vehicle_file(path) and is_vehicle_file("KART.XML") and not is_vehicle_file("kart.yaml")
    )


# Refusals ----------------------------------------------------------------------------------


def test_a_vehicle_that_is_not_a_kart_is_refused_saying_what_kartcli_reads() -> None:
    message = refusal(vehicle_xml(attributes={".": {"type": "f1-3dof"}}))
    assert message == (
        "kart.xml:1: vehicle: type 'f1-3dof' is not a kart; kartcli reads fastest-lap vehicles "
        f"of type '{KART_TYPE}' (a kart, locked rear axle) only"
    )
    assert "no type attribute" in refusal(vehicle_xml(attributes={".": {"type": None}}))
    assert refusal("<track><x>1</x></track>") == (
        "kart.xml:1: root element is <track>; expected a fastest-lap vehicle file, "
        '<vehicle type="kart-6dof">'
    )


ELEMENT_CASES: dict[str, tuple[dict[str, str | None], str]] = {
    "unknown": (
        {"chassis/masss": "172"},
        "vehicle/chassis/masss: unknown element; a fastest-lap kart-6dof vehicle has no such "
        "parameter (did you mean 'mass'?)",
    ),
    "unknown-coefficient": (
        {"rear-tire/lateral/pure/pKy3": "0.1"},
        "vehicle/rear-tire/lateral/pure/pKy3: unknown element",
    ),
    "missing": (
        {"chassis/mass": None},
        "vehicle/chassis: missing element <mass>, which kartcli needs",
    ),
    "missing-tyre": ({"front-tire": None}, "vehicle: missing element <front-tire>"),
    "missing-coefficient": (
        {"rear-tire/longitudinal/pure/pKx3": None},
        "vehicle/rear-tire/longitudinal/pure: missing element <pKx3>",
    ),
    "not-a-number": (
        {"chassis/mass": "172 kg"},
        "vehicle/chassis/mass: expected a number, got '172 kg'",
    ),
    "nan": (
        {"chassis/inertia/Izz": "nan"},
        "vehicle/chassis/inertia/Izz: expected a number, got 'nan'",
    ),
    "infinite": ({"chassis/mass": "1e999"}, "vehicle/chassis/mass: 1e999 is not finite"),
    "empty": ({"rear-axle/track": ""}, "vehicle/rear-axle/track: expected a number, got ''"),
    "zero-mass": ({"chassis/mass": "0"}, "vehicle/chassis/mass: is 0; must be greater than zero"),
    "negative-track": (
        {"front-axle/track": "-1.07"},
        "vehicle/front-axle/track: is -1.07; must be greater than zero",
    ),
    "vector-length": (
        {"chassis/com": "0 -0.27"},
        "vehicle/chassis/com: expected three numbers x y z in m, got '0 -0.27'",
    ),
    "g-off-road-origin": (
        {"chassis/com": "0.1 0 -0.27"},
        "vehicle/chassis/com: x = 0.1 m; expected 0 (fastest-lap's road frame is under G)",
    ),
    "axle-off-centre": (
        {"chassis/front_axle": "0.628 0.02 0.142"},
        "vehicle/chassis/front_axle: y = 0.02 m; expected 0",
    ),
    "front-axle-behind-g": (
        {"chassis/front_axle": "-0.628 0 0.142"},
        "vehicle/chassis/front_axle: x = -0.628 m; expected G behind the front axle, x > 0 "
        "(x points forward from G)",
    ),
    "rear-axle-ahead-of-g": (
        {"chassis/rear_axle": "0.412 0 0.13"},
        "vehicle/chassis/rear_axle: x = 0.412 m; expected G ahead of the rear axle, x < 0",
    ),
    "g-below-road": (
        {"chassis/com": "0 0 0.27"},
        "vehicle/chassis/com: z = 0.27 m; expected G above the road, z < 0 (z points down)",
    ),
    "no-lateral-peak": (
        {"front-tire/lateral/pure/pDy1": "0"},
        "vehicle/front-tire/lateral/pure/pDy1: is 0; must be greater than zero "
        "(with pDy1 = 0 fastest-lap's tyre gives no force)",
    ),
    "no-longitudinal-force": (
        {"rear-tire/longitudinal/pure/pDx1": "0.0"},
        "vehicle/rear-tire/longitudinal/pure/pDx1: is 0; must be greater than zero",
    ),
    "iso-signed-pky1": (
        {"rear-tire/lateral/pure/pKy1": "-38.0"},
        "vehicle/rear-tire/lateral/pure: pKy1 -38, pKy2 1.55, pKy4 1.9 give a cornering "
        "stiffness of -20370.4 N/rad at Fz = 509.4 N; expected a positive one (fastest-lap's "
        "pKy1 is positive, unlike an ISO-signed MF-Tyre PKY1)",
    ),
    "pky2-zero": (
        {"front-tire/lateral/pure/pKy2": "0"},
        "vehicle/front-tire/lateral/pure/pKy2: is 0; it divides the load in Kyα",
    ),
    "negative-slip-stiffness": (
        {"rear-tire/longitudinal/pure/pKx1": "-20"},
        "vehicle/rear-tire/longitudinal/pure: pKx1 -20, pKx2 2.5, pKx3 -0.3 give a slip "
        "stiffness of",
    ),
    "zero-nominal-load": (
        {"rear-tire/nominal-vertical-load": "0"},
        "vehicle/rear-tire/nominal-vertical-load: is 0; must be greater than zero",
    ),
}


@pytest.mark.parametrize("changes, says", ELEMENT_CASES.values(), ids=ELEMENT_CASES.keys())
def test_bad_elements_are_refused_naming_the_element(
    changes: dict[str, str | None], says: str
) -> None:
    message = refusal(vehicle_xml(changes))
    assert message.startswith("kart.xml:") and says in message


def test_the_line_of_the_element_is_given() -> None:
    xml = CLUB_KART.replace("<mass>172.0</mass>", "<mass>heavy</mass>")
    assert refusal(xml).startswith(f"kart.xml:{line_of(xml, '<mass>')}: vehicle/chassis/mass:")


def test_a_repeated_element_is_refused() -> None:
    xml = CLUB_KART.replace("<mass>172.0</mass>", "<mass>172.0</mass>\n        <mass>180.0</mass>")
    first = line_of(xml, "<mass>")
    assert (
        refusal(xml)
        == f"kart.xml:{first + 1}: vehicle/chassis/mass: appears twice (first on line {first})"
    )


def test_units_fastest_lap_would_ignore_are_refused() -> None:
    track = CLUB_KART.replace('<track units="m">1.18</track>', '<track units="mm">1180</track>')
    line = line_of(track, 'units="mm"')
    assert refusal(track) == (
        f"kart.xml:{line}: vehicle/rear-axle/track: units 'mm' are "
        "ignored by fastest-lap, which reads the number in m; give it in m"
    )
    mass = CLUB_KART.replace("<mass>172.0</mass>", '<mass units="lb">379.2</mass>')
    assert refusal(mass).endswith("which reads the number in kg; give it in kg")
    coefficient = CLUB_KART.replace("<pKy1>38.0</pKy1>", '<pKy1 units="deg">38.0</pKy1>')
    assert refusal(coefficient).endswith(
        "vehicle/rear-tire/lateral/pure/pKy1: units 'deg' are ignored by fastest-lap; "
        "the value is a dimensionless coefficient"
    )


def test_units_that_agree_with_fastest_lap_are_accepted() -> None:
    xml = CLUB_KART.replace("<mass>172.0</mass>", '<mass units="kg">172.0</mass>').replace(
        "<Izz>26.4</Izz>", '<Izz units="kg.m2">26.4</Izz>'
    )
    assert imported(xml) == imported(CLUB_KART)


def test_attributes_that_change_the_tyre_model_are_refused() -> None:
    assert "kartcli needs type 'normal'" in refusal(
        vehicle_xml(attributes={"rear-tire": {"type": "only lateral"}})
    )
    message = refusal(vehicle_xml(attributes={"front-tire": {"model": "tire-pacejka-simple"}}))
    assert message.endswith(
        "vehicle/front-tire: model 'tire-pacejka-simple' is not read; kartcli reads fastest-lap's "
        "Magic Formula tyre, model 'tire-pacejka'"
    )


def test_text_and_elements_in_the_wrong_place_are_refused() -> None:
    assert "vehicle/chassis: holds elements, not a value; got '5'" in refusal(
        CLUB_KART.replace('<chassis model="chassis-car">', '<chassis model="chassis-car">5')
    )
    assert "vehicle/chassis/mass: holds a value, not elements; got <kg>" in refusal(
        CLUB_KART.replace("<mass>172.0</mass>", "<mass><kg>172</kg></mass>")
    )


BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE vehicle [
  <!ENTITY lol "lol">
  <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
  <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
  <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
  <!ENTITY lol9 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
]>
<vehicle type="kart-6dof"><chassis><mass>&lol9;</mass></chassis></vehicle>
"""

EXTERNAL_ENTITY = """<?xml version="1.0"?>
<!DOCTYPE vehicle [<!ENTITY secret SYSTEM "file:///etc/passwd">]>
<vehicle type="kart-6dof"><chassis><mass>&secret;</mass></chassis></vehicle>
"""


@pytest.mark.parametrize(
    "text",
    [
        BILLION_LAUGHS,
        EXTERNAL_ENTITY,
        '<!DOCTYPE vehicle SYSTEM "http://example.com/v.dtd"><vehicle/>',
    ],
)
def test_document_type_declarations_are_refused_before_any_entity(text: str) -> None:
    assert refusal(text) == (
        f"kart.xml:{line_of(text, '<!DOCTYPE')}: a document type declaration (<!DOCTYPE>) is "
        "refused; fastest-lap vehicle files have none"
    )


@pytest.mark.parametrize(
    "text, says",
    [
        (b"", "kart.xml:1:1: XML error: no element found; expected a fastest-lap vehicle file"),
        (
            b"mass: 172 kg\n",
            "kart.xml:1:1: XML error: syntax error; expected a fastest-lap vehicle file",
        ),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "kart.xml:1:1: XML error: not well-formed (invalid token)"),
        (CLUB_KART.encode() + b"<vehicle/>", "XML error: junk after document element"),
        (
            b'<vehicle type="kart-6dof"><chassis><mass>&x;</mass></chassis></vehicle>',
            "kart.xml:1:42: XML error: undefined entity",
        ),
        (b'<vehicle type="kart-6dof"><chassis>', "XML error: no element found"),
    ],
    ids=["empty", "yaml", "binary", "junk", "entity", "truncated"],
)
def test_text_that_is_not_xml_is_refused(text: bytes, says: str) -> None:
    assert says in refusal(text)


def test_files_are_refused_above_the_size_limit(tmp_path: Path) -> None:
    path = write_vehicle(tmp_path, CLUB_KART + "<!--" + "x" * MAX_FILE_BYTES + "-->")
    with pytest.raises(
        InputError,
        match=r"kart.xml: file is 1,00\d,\d+ bytes; a vehicle file is at most 1,000,000 bytes",
    ):
        read_vehicle(path)


def test_paths_that_are_not_files_are_refused(tmp_path: Path) -> None:
    with pytest.raises(
        InputError, match=r"missing.xml: no such file; expected a fastest-lap vehicle file \(XML\)$"
    ):
        read_vehicle(str(tmp_path / "missing.xml"))
    (tmp_path / "dir.xml").mkdir()
    with pytest.raises(InputError, match=r"dir.xml: is not a file"):
        read_vehicle(str(tmp_path / "dir.xml"))


def test_every_refusal_names_the_file_first() -> None:
    for changes, _ in ELEMENT_CASES.values():
        assert refusal(vehicle_xml(changes), "setups/club.xml").startswith("setups/club.xml:")


def test_rounding_of_sources_matches_the_values() -> None:
    """The per-tyre figure in a stiffness's comment is the value halved, as printed."""
    vehicle = parse_vehicle(CLUB_KART.encode(), "kart.xml")
    for stiffness in vehicle.stiffnesses:
        per_tyre = f"{float(vehicle.keys[stiffness.key].value) / 2:,.0f}"
        assert vehicle.keys[stiffness.key].source.startswith(f"2 × {per_tyre} ")
        assert math.isclose(stiffness.axle, float(vehicle.keys[stiffness.key].value))
        assert np.isfinite(stiffness.load)


def test_the_python_api_loads_a_vehicle_file(tmp_path: Path) -> None:
    import kartcli

    path = write_vehicle(tmp_path, CLUB_KART, "club.xml")
    kart = kartcli.load(path, rear_track="1.15 m")
    assert kart.label == "club" and kart.parameters["rear_track"] == 1.15
    assert (
        parse_vehicle(CLUB_KART.encode(), "club.xml").values()["front_cornering_stiffness"]
        == kart.model.C1
    )


# The nonlinear model's keys ----------------------------------------------------------------


def fastest_lap_roll_moment(kc: float, ka: float, kt: float, track: float) -> float:
    """The roll moment of one fastest-lap axle at a unit roll angle, N m/rad, from the
    equations its axle_car_6dof.h states (wl = zsym − zasym + sl, wr = zsym + zasym + sr,
    kc sl + ka (sl − sr) + kt wl = 0, kc sr + ka (sr − sl) + kt wr = 0, zasym = t φ / 2),
    solved here as a linear system; each tyre pushes kt w, the left one at y = −t/2."""
    zasym = track / 2  # φ = 1 rad, zsym = 0
    # in sl, sr: (kc + ka + kt) sl − ka sr = kt zasym, −ka sl + (kc + ka + kt) sr = −kt zasym
    matrix = np.array([[kc + ka + kt, -ka], [-ka, kc + ka + kt]])
    sl, sr = np.linalg.solve(matrix, [kt * zasym, -kt * zasym])
    wl, wr = -zasym + sl, zasym + sr
    return float(kt * wr * track / 2 - kt * wl * track / 2)


@pytest.mark.parametrize("antiroll", ["0.0", "4.0e3"])
def test_the_rear_roll_share_is_the_rear_axles_share_of_fastest_laps_roll_stiffness(
    antiroll: str,
) -> None:
    xml = vehicle_xml({"front-axle/stiffness/antiroll": antiroll})
    front = fastest_lap_roll_moment(15.5e3, float(antiroll), 52.0e3, 1.07)
    rear = fastest_lap_roll_moment(52.0e3, 0.0, 58.0e3, 1.18)
    assert imported(xml)["rear_roll_share"] == pytest.approx(rear / (front + rear), rel=1e-13)


def test_the_lot_karts_roll_share_by_hand() -> None:
    """fastest-lap's Lot kart (tests/data/roberto-lot-kart-2016.xml): per wheel the tyre's
    radial spring in series with the chassis one, 1/k = 1/kc + 1/kt; λ = k2 t2² / Σ k t²."""
    k1 = 1 / (1 / 17.7e3 + 1 / 64.5e3)  # 13,888.7 N/m
    k2 = 1 / (1 / 60.0e3 + 1 / 61.3e3)  # 30,321.5 N/m
    share = k2 * 1.2**2 / (k1 * 1.055**2 + k2 * 1.2**2)
    assert share == pytest.approx(0.73853, abs=1e-5)
    values = imported(LOT_KART.read_text(encoding="utf-8"))
    assert values["rear_roll_share"] == pytest.approx(share, rel=1e-14)
    assert values["drag_area"] == pytest.approx(0.7, rel=1e-15) and values["air_density"] == 1.2


LOT_KART = Path(__file__).parent / "data" / "roberto-lot-kart-2016.xml"


def test_the_tyre_blocks_are_the_files_magic_formula_element_by_element() -> None:
    import xml.etree.ElementTree as ET

    root = ET.fromstring(CLUB_KART)
    vehicle = parse_vehicle(CLUB_KART.encode(), "kart.xml")
    for block, tyre in (("front_tyre", "front-tire"), ("rear_tyre", "rear-tire")):
        expected = {
            "nominal_load": float(root.findtext(f"{tyre}/nominal-vertical-load", "")),
            "lambda_Fz0": float(root.findtext(f"{tyre}/lambdaFz0", "")),
        }
        directions = ["lateral"] + (["longitudinal"] if block == "rear_tyre" else [])
        kinds = ["pure"] + (["combined"] if block == "rear_tyre" else [])
        for direction in directions:
            for kind in kinds:
                for element in root.findall(f"{tyre}/{direction}/{kind}/*"):
                    expected[element.tag] = float(element.text or "")
        got = vehicle.tyres[block]
        assert {p: i.value for p, i in got.items()} == expected
        assert got["pCy1"].source == f"vehicle/{tyre}/lateral/pure/pCy1"
    assert len(vehicle.tyres["rear_tyre"]) == 2 + 6 + 6 + 4


def test_drag_is_cd_times_area_at_the_files_air_density() -> None:
    values = imported(vehicle_xml({"chassis/aerodynamics/cd": "0.9"}))
    assert values["drag_area"] == pytest.approx(0.9 * 0.55, rel=1e-15)
    assert values["air_density"] == 1.225


NONLINEAR_CASES: dict[str, tuple[dict[str, str | None], str]] = {
    "lift": (
        {"chassis/aerodynamics/cl": "-0.3"},
        "vehicle/chassis/aerodynamics/cl: is -0.3; kartcli's nonlinear model has no "
        "aerodynamic lift (expected 0)",
    ),
    "negative-cd": (
        {"chassis/aerodynamics/cd": "-0.1"},
        "vehicle/chassis/aerodynamics/cd: must be zero or greater",
    ),
    "no-density": (
        {"chassis/aerodynamics/rho": "0"},
        "vehicle/chassis/aerodynamics/rho: is 0; must be greater than zero",
    ),
    "curvature": (
        {"rear-tire/lateral/pure/pEy1": "1.2"},
        "vehicle/rear-tire/lateral/pure/pEy1: is 1.2; the Magic Formula's E is at most 1",
    ),
    "missing-combined": (
        {"rear-tire/lateral/combined/rCy1": None},
        "vehicle/rear-tire/lateral/combined: missing element <rCy1>, which kartcli needs",
    ),
    "missing-radial-stiffness": (
        {"front-tire/radial-stiffness": None},
        "vehicle/front-tire: missing element <radial-stiffness>",
    ),
    "zero-chassis-stiffness": (
        {"rear-axle/stiffness/chassis": "0"},
        "vehicle/rear-axle/stiffness/chassis: is 0; must be greater than zero",
    ),
    "negative-antiroll": (
        {"rear-axle/stiffness/antiroll": "-1"},
        "vehicle/rear-axle/stiffness/antiroll: is -1; must be zero or greater",
    ),
}


@pytest.mark.parametrize("changes, says", NONLINEAR_CASES.values(), ids=NONLINEAR_CASES.keys())
def test_bad_elements_of_the_nonlinear_model_are_refused_naming_the_element(
    changes: dict[str, str | None], says: str
) -> None:
    message = refusal(vehicle_xml(changes))
    assert message.startswith("kart.xml:") and says in message, message
