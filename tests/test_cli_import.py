"""`kartcli import`: a kart file from a fastest-lap vehicle file; and every command taking
such a file directly as a CONFIG, as the kart file it imports to."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from kartcli.inputs.karts import KEYS, load_kart
from tests.conftest import CLUB_KART, expected_stiffnesses, read_csv, vehicle_xml, write_vehicle

STIFFNESS_LINE = re.compile(
    r"(?P<key>\w+_stiffness): (?P<value>[0-9.]+) (?P<unit>N/rad|N) +# (?P<comment>.*)"
)


@pytest.fixture
def club(tmp_path: Path) -> str:
    """kartcli's own club kart in fastest-lap's layout, as the README imports it."""
    return write_vehicle(tmp_path, CLUB_KART, "club-kart.xml")


def test_import_writes_every_key_with_where_it_came_from(cli, club: str) -> None:
    run = cli("import", club)
    assert run.exit_code == 0 and run.stderr == ""
    lines = run.stdout.splitlines()
    assert lines[:6] == [
        "# Kart file written by kartcli import from the fastest-lap vehicle club-kart.xml.",
        "# Values in SI, as fastest-lap keeps them; each comment says where a value came from.",
        "# Tyre stiffnesses: the Magic Formula slope at zero slip at each tyre's static load,",
        "# the axle's share of m g (g = 9.81 m/s², fastest-lap's) halved; an axle's is twice "
        "a tyre's.",
        "# The tyre blocks are the whole Magic Formula tyres of the nonlinear model (limit,",
        "# handling, turn --model nonlinear); the linear model takes the stiffnesses above.",
    ]
    blocks = lines.index(
        "front_tyre:                                          # vehicle/front-tire: "
        "Magic Formula, the nonlinear model's front tyre"
    )
    share = lines[blocks - 3]
    assert share.startswith("rear_roll_share: 0.73632645331632")
    assert share.endswith(
        "# k2 t2² / (k1 t1² + k2 t2²) = 0.7363, k = kt (kc + 2 ka) / (kc + 2 ka + kt) per "
        "wheel: vehicle/*-axle/stiffness/chassis, antiroll, vehicle/*-tire/radial-stiffness"
    )
    assert lines[blocks - 2 : blocks] == [
        "drag_area: 0.4675 m²                                 # vehicle/chassis/aerodynamics: "
        "cd × area = 0.85 × 0.55 m²",
        "air_density: 1.225 kg/m³                             # vehicle/chassis/aerodynamics/rho",
    ]
    assert lines[blocks + 1 : blocks + 4] == [
        "  nominal_load: 480.0 N                              # "
        "vehicle/front-tire/nominal-vertical-load",
        "  lambda_Fz0: 1.5                                    # vehicle/front-tire/lambdaFz0",
        "  pCy1: 1.7                                          # "
        "vehicle/front-tire/lateral/pure/pCy1",
    ]
    assert lines[blocks + 9] == (
        "rear_tyre:                                           # vehicle/rear-tire: Magic Formula, "
        "the nonlinear model's rear tyres"
    )
    assert len(lines) == blocks + 9 + 1 + 18
    exact = [line for line in lines[6 : blocks - 3] if not STIFFNESS_LINE.fullmatch(line)]
    assert exact == [
        'name: "club-kart"                                    # the file name',
        'description: "fastest-lap vehicle club-kart.xml; tyre stiffnesses linearised at the '
        'static loads"  # written by kartcli',
        "mass: 172.0 kg                                       # vehicle/chassis/mass",
        "yaw_inertia: 26.4 kg m²                              # vehicle/chassis/inertia/Izz",
        "wheelbase: 1.04 m                                    # vehicle/chassis: front_axle x − "
        "rear_axle x = 0.628 − (−0.412) m",
        "cg_to_rear_axle: 0.412 m                             # −(vehicle/chassis/rear_axle x): "
        "x points forward from G",
        "rear_track: 1.18 m                                   # vehicle/rear-axle/track",
        "front_track: 1.07 m                                  # vehicle/front-axle/track",
        "cg_height: 0.27 m                                    # −(vehicle/chassis/com z): z "
        "points down",
        "rolling_radius: 0.14 m                               # vehicle/rear-tire/radius (R0)",
    ]
    stiffness = {m["key"]: m for m in map(STIFFNESS_LINE.fullmatch, lines[4:]) if m}
    assert list(stiffness) == [
        "front_cornering_stiffness",
        "rear_cornering_stiffness",
        "rear_slip_stiffness",
    ]
    expected = expected_stiffnesses(CLUB_KART)
    front_load = 172 * 9.81 * 0.412 / 1.04 / 2
    rear_load = 172 * 9.81 * 0.628 / 1.04 / 2
    comments = {
        "front_cornering_stiffness": f"2 × {expected['front_cornering_stiffness'] / 2:,.0f} "
        f"N/rad: vehicle/front-tire lateral pKy1, pKy2, pKy4 at Fz = {front_load:.1f} N per "
        "tyre (m g b / 2l, g = 9.81 m/s²)",
        "rear_cornering_stiffness": f"2 × {expected['rear_cornering_stiffness'] / 2:,.0f} "
        f"N/rad: vehicle/rear-tire lateral pKy1, pKy2, pKy4 at Fz = {rear_load:.1f} N per "
        "tyre (m g a / 2l, g = 9.81 m/s²)",
        "rear_slip_stiffness": f"2 × {expected['rear_slip_stiffness'] / 2:,.0f} N: "
        f"vehicle/rear-tire longitudinal pKx1, pKx2, pKx3 at Fz = {rear_load:.1f} N per tyre "
        "(m g a / 2l, g = 9.81 m/s²)",
    }
    for key, line in stiffness.items():
        assert float(line["value"]) == pytest.approx(expected[key], rel=1e-12)
        assert line["comment"] == comments[key]


def test_the_written_file_is_the_kart_of_the_vehicle_file(cli, club: str, tmp_path: Path) -> None:
    target = tmp_path / "club-kart.yaml"
    run = cli("import", club, "-o", str(target))
    assert run.exit_code == 0 and run.stdout == "" and run.stderr == ""
    assert target.read_text() == cli("import", club).stdout
    shown = cli("show", str(target), "-f", "json")
    assert shown.exit_code == 0 and shown.stderr == ""
    from_yaml = load_kart(str(target))
    from_xml = load_kart(club)
    assert from_yaml.values == from_xml.values  # every float exactly
    assert from_yaml.kart == from_xml.kart
    values = {r["parameter"]: r["value"] for r in json.loads(shown.stdout)}
    assert values == {
        r["parameter"]: r["value"]
        for r in json.loads(cli("show", club, "-f", "json").stdout)
        if r["parameter"] not in ("front_tyre_load", "rear_tyre_load")  # the file's loads
    }


def test_a_file_name_cannot_write_keys_into_the_kart_file(cli, tmp_path: Path) -> None:
    # the header comment names the vehicle file; a line break in the name stays in it
    name = "kart\nsteering_ratio: 99\n\u2028mass: 1\n#.xml"
    vehicle = write_vehicle(tmp_path, CLUB_KART, name)
    run = cli("import", vehicle)
    assert run.exit_code == 0, run.stderr
    header = [
        line
        for line in run.stdout.splitlines()
        if line.split(":")[0] not in KEYS and not line.startswith("  ")  # a tyre's coefficient
    ]
    assert all(line.startswith("# ") for line in header), header
    assert "kart\\nsteering_ratio: 99\\n\\u2028mass: 1\\n#.xml" in run.stdout
    written = tmp_path / "kart.yaml"
    written.write_text(run.stdout)
    plain = load_kart(write_vehicle(tmp_path, CLUB_KART, "plain.xml"))
    imported = load_kart(str(written))
    assert "steering_ratio" not in imported.values
    assert imported.values == plain.values


def test_every_command_reads_a_vehicle_file_as_its_import(cli, club: str, tmp_path: Path) -> None:
    (tmp_path / "yaml").mkdir()
    imported = tmp_path / "yaml" / "club-kart.yaml"
    cli("import", club, "-o", str(imported))
    for args in (
        ("critical-speed",),
        ("understeer", "--speed", "10:20:5"),
        ("stability", "--speed", "10,20"),
        ("sweep", "--vary", "speed=10,20", "--vary", "rear_track=1.1,1.2"),
        ("sensitivity",),
        ("compare", "reference"),
    ):
        xml = cli(*args, club, "-f", "json")
        assert xml.exit_code == 0 and xml.stderr == "", (args, xml.stderr)
        assert xml.stdout == cli(*args, str(imported), "-f", "json").stdout, args


def test_compare_reference_with_the_vehicle_file(cli, club: str) -> None:
    """compare lists each parameter in which the imported kart differs from reference: the
    file's values, G placed by its axles, and the stiffnesses of its tyres."""
    run = cli("compare", "reference", club, "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""
    _, rows = read_csv(run.stdout)
    imported = {r["figure"]: r for r in rows if r["setup"] == "club-kart"}
    a, b = 0.628, 0.412  # the file's chassis/front_axle x and −(chassis/rear_axle x)
    expected = {
        "mass": 172.0,
        "yaw_inertia": 26.4,
        "wheelbase": a + b,
        "cg_to_front_axle": a,
        "cg_to_rear_axle": b,
        "rear_weight_fraction": a / (a + b),
        "rear_track": 1.18,
        **expected_stiffnesses(CLUB_KART),
        "front_track": 1.07,
        "cg_height": 0.27,
        # 1/k = 1/kc + 1/kt per wheel, chassis and tyre springs in series; λ = k2 t2² / Σ k t²
        "rear_roll_share": 1.18**2
        / (1 / 52e3 + 1 / 58e3)
        / (1.07**2 / (1 / 15.5e3 + 1 / 52e3) + 1.18**2 / (1 / 52e3 + 1 / 58e3)),
        "drag_area": 0.85 * 0.55,
        "air_density": 1.225,
        "rolling_radius": 0.14,
    }
    shipped = load_kart("reference")
    l_ref = shipped.values["wheelbase"]
    a_ref = l_ref - shipped.values["cg_to_rear_axle"]
    reference = shipped.values | {"cg_to_front_axle": a_ref, "rear_weight_fraction": a_ref / l_ref}
    assert [f for f in imported if f in KEYS] == list(expected)
    for key, value in expected.items():
        assert float(imported[key]["value"]) == pytest.approx(value, rel=1e-12), key
        if key not in reference:  # reference gives no nonlinear model
            continue
        delta = float(imported[key]["delta"])
        assert delta == pytest.approx(value - reference[key], rel=1e-9, abs=1e-15), key


def test_import_errors_are_one_line_and_write_nothing(cli, tmp_path: Path) -> None:
    f1 = write_vehicle(tmp_path, vehicle_xml(attributes={".": {"type": "f1-3dof"}}), "car.xml")
    target = tmp_path / "car.yaml"
    run = cli("import", f1, "-o", str(target))
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        f"kartcli: error: {f1}:1: vehicle: type 'f1-3dof' is not a kart; kartcli reads "
        "fastest-lap vehicles of type 'kart-6dof' (a kart, locked rear axle) only\n"
    )
    assert not target.exists()
    target.write_text("kept\n")
    typo = write_vehicle(tmp_path, vehicle_xml({"chassis/mas": "165"}), "typo.xml")
    run = cli("import", typo, "-o", str(target))
    assert run.exit_code == 2 and target.read_text() == "kept\n"
    assert run.stderr.startswith(f"kartcli: error: {typo}:")
    assert run.stderr.endswith(
        "vehicle/chassis/mas: unknown element; a fastest-lap kart-6dof vehicle has no such "
        "parameter (did you mean 'mass'?)\n"
    )


def test_a_vehicle_file_that_is_not_a_kart_is_refused_by_every_command(cli, tmp_path: Path) -> None:
    f1 = write_vehicle(tmp_path, vehicle_xml(attributes={".": {"type": "f1-3dof"}}), "car.xml")
    for command in ("critical-speed", "show", "compare"):
        args = (command, "reference", f1) if command == "compare" else (command, f1)
        run = cli(*args)
        assert run.exit_code == 2 and run.stdout == ""
        assert "type 'f1-3dof' is not a kart" in run.stderr and len(run.stderr.splitlines()) == 1


def test_import_refuses_a_missing_file_and_a_bad_output(cli, club: str, tmp_path: Path) -> None:
    run = cli("import", str(tmp_path / "none.xml"))
    assert run.exit_code == 2 and run.stderr == (
        f"kartcli: error: {tmp_path / 'none.xml'}: no such file; expected a fastest-lap "
        "vehicle file (XML)\n"
    )
    run = cli("import", club, "-o", str(tmp_path / "missing" / "kart.yaml"))
    assert run.exit_code == 2 and "does not exist" in run.stderr


def test_set_overrides_a_vehicle_files_value(cli, club: str) -> None:
    run = cli("show", club, "--set", "rear_track=1.15m", "-f", "csv")
    _, rows = read_csv(run.stdout)
    by_key = {r["parameter"]: r for r in rows}
    assert by_key["rear_track"]["value"] == "1.15" and by_key["rear_track"]["source"] == "--set"
    assert by_key["mass"]["source"] == "vehicle/chassis/mass"
    assert by_key["front_tyre_load"]["source"] == (
        "vehicle/front-tire: m g b / 2l of the file, g = 9.81 m/s²"
    )


def test_implausible_values_of_a_vehicle_file_name_the_element(cli, tmp_path: Path) -> None:
    heavy = write_vehicle(tmp_path, vehicle_xml({"chassis/mass": "165000"}), "heavy.xml")
    run = cli("critical-speed", heavy, "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr.startswith(
        f"kartcli: warning: {heavy}: vehicle/chassis/mass: 165,000 kg is outside 20 to 60,000 kg"
    )


def test_import_help(cli) -> None:
    run = cli("import", "--help")
    assert run.exit_code == 0 and "FILE.xml" in run.stdout and "--output" in run.stdout
