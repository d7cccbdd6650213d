"""`kartcli check`: requirements judged for every config, the ∞ rule, exit statuses,
JUnit XML and GitHub annotations."""

from __future__ import annotations

import math
import re
import textwrap
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from kartcli import dynamics
from kartcli.analysis.figures import FIGURES, evaluate
from kartcli.inputs.karts import SHIPPED_DIR, load_kart
from kartcli.inputs.units import KMH
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import Run, number, read_csv
from tests.test_output_paths import _device

ROOT = Path(__file__).parent.parent
COLUMNS = [
    "config",
    "requirement",
    "figure",
    "model",
    "manoeuvre",
    "speed",
    "radius",
    "steer_angle",
    "lateral_acceleration",
    "value",
    "unit",
    "min",
    "max",
    "equals",
    "passed",
    "note",
]


def spec(directory: Path, body: str, configs: str = "[reference, oversteer]") -> str:
    path = directory / "spec.yaml"
    path.write_text(f"configs: {configs}\nrequirements:\n{textwrap.dedent(body)}")
    return str(path)


def check_csv(cli, *args: str) -> tuple[Run, list[dict[str, str]]]:
    run = cli("check", *args, "-f", "csv")
    header, rows = read_csv(run.stdout)
    assert header == COLUMNS, run.stderr
    return run, rows


def element(found: ET.Element | None) -> ET.Element:
    assert found is not None
    return found


def passed(rows: list[dict[str, str]]) -> dict[str, list[bool]]:
    """``passed`` of each config's rows, in order."""
    found: dict[str, list[bool]] = {}
    for row in rows:
        found.setdefault(row["config"], []).append(row["passed"] == "true")
    return found


# -- values and verdicts -------------------------------------------------------------------


def test_rows_hold_each_configs_figure_at_each_point(cli, tmp_path) -> None:
    body = """\
      - figure: understeer_gradient
        speed: 10:30:10
        min: -1
      - figure: critical_speed
        model: both
        min: 0
      - figure: intercept
        manoeuvre: constant-radius
        radius: [10, 20]
        min: -1
    """
    path = spec(tmp_path, body, "[reference, seat-forward, narrow-rear, oversteer]")
    run, rows = check_csv(cli, path)
    assert run.exit_code == 0 and run.stderr == ""
    assert len(rows) == 4 * (3 + 2 + 2)
    for row in rows:
        kart = load_kart(row["config"]).kart
        vehicle = kart if row["model"] == "kart" else kart.ordinary()
        point = {k: number(row[k]) for k in ("speed", "radius") if row[k]}
        manoeuvre = row["manoeuvre"] or Manoeuvre.CONSTANT_SPEED
        expected = float(evaluate(row["figure"], vehicle, manoeuvre, **point))
        if math.isnan(expected):
            assert (
                row["value"] == "" and row["note"] == "none (stable at every speed): counts as +∞"
            )
        else:
            assert number(row["value"]) == pytest.approx(expected, rel=1e-15), row
    # and the critical speed against its closed form, from the kart file's numbers
    m, C1, C2, Cx2, t2, wheelbase = 165, 32000, 34000, 24000, 1.2, 1.045
    a = 0.6316 * wheelbase  # rear_weight_fraction: 63.16 %
    b = wheelbase - a
    stiffness = C1 * C2 * wheelbase**2 + (C1 + C2) * Cx2 * t2**2 / 4
    closed = math.sqrt(stiffness / (m * (a * C1 - b * C2)))
    (oversteer,) = [
        r
        for r in rows
        if r["config"] == "oversteer" and r["figure"] == "critical_speed" and r["model"] == "kart"
    ]
    assert number(oversteer["value"]) == pytest.approx(closed, rel=1e-12)
    assert [r["manoeuvre"] for r in rows[:3]] == ["constant-speed"] * 3
    assert {r["manoeuvre"] for r in rows if r["figure"] == "critical_speed"} == {""}


def _oversteer_critical_speed() -> float:
    return float(dynamics.critical_speed(load_kart("oversteer").kart))


@pytest.mark.parametrize(
    ("condition", "holds"),
    [
        ("min: {u!r}", True),  # inclusive
        ("max: {u!r}", True),
        ("min: {above!r}", False),
        ("max: {below!r}", False),
        ("min: {below!r}\n    max: {above!r}", True),
        ("min: 100 km/h\n    max: 130 km/h", False),
        ("min: 131 km/h\n    max: 132 km/h", True),
        ("equals: {u!r}", True),
        ("equals: {kmh!r} km/h", True),  # equal to 9 significant digits, whatever the unit
        ("equals: {off!r}", False),
    ],
)
def test_each_condition_kind(cli, tmp_path, condition, holds) -> None:
    u = _oversteer_critical_speed()
    text = condition.format(
        u=u,
        above=float(np.nextafter(u, np.inf)),
        below=float(np.nextafter(u, 0)),
        kmh=u * KMH,
        off=u * (1 + 1e-8),
    )
    path = spec(tmp_path, f"  - figure: critical_speed\n    {text}\n", "[oversteer]")
    run, rows = check_csv(cli, path)
    assert passed(rows) == {"oversteer": [holds]}
    assert run.exit_code == (0 if holds else 4)


def test_equals_for_a_yes_no_figure(cli, tmp_path) -> None:
    body = """\
      - figure: stable
        speed: 30,40
        equals: true
      - figure: stable
        model: ordinary
        speed: 30,40
        equals: false
    """
    run, rows = check_csv(cli, spec(tmp_path, body, "[oversteer]"))
    # u_cr is 36.4 m/s for the kart, 29.9 m/s for its ordinary counterpart
    assert passed(rows) == {"oversteer": [True, False, True, True]}
    assert [r["value"] for r in rows] == ["true", "false", "false", "false"]
    assert [r["equals"] for r in rows] == ["true", "true", "false", "false"]
    assert run.exit_code == 4


# -- the ∞ rule and figures that do not exist -------------------------------------------


@pytest.mark.parametrize(
    ("figure", "config", "model", "condition", "holds", "note"),
    [
        (
            "critical_speed",
            "reference",
            "kart",
            "min: 1000 km/h",
            True,
            "none (stable at every speed): counts as +∞",
        ),
        (
            "critical_speed",
            "reference",
            "kart",
            "max: 1000 km/h",
            False,
            "none (stable at every speed): counts as +∞",
        ),
        (
            "critical_speed",
            "reference",
            "ordinary",
            "min: 1000 km/h",
            True,
            "none (stable at every speed): counts as +∞",
        ),
        (
            "neutral_steer_speed",
            "reference",
            "kart",
            "min: 60 km/h",
            True,
            "none (understeers at every speed): counts as +∞",
        ),
        (
            "neutral_steer_speed",
            "reference",
            "kart",
            "max: 1000 km/h",
            False,
            "none (understeers at every speed): counts as +∞",
        ),
        (
            "neutral_steer_speed",
            "oversteer",
            "ordinary",
            "min: 1 km/h",
            False,
            "none (oversteers at every speed): counts as 0 km/h",
        ),
        (
            "neutral_steer_speed",
            "oversteer",
            "ordinary",
            "max: 1 km/h",
            True,
            "none (oversteers at every speed): counts as 0 km/h",
        ),
        (
            "neutral_steer_speed",
            "oversteer",
            "ordinary",
            "equals: 0",
            True,
            "none (oversteers at every speed): counts as 0 km/h",
        ),
        (
            "characteristic_speed",
            "oversteer",
            "kart",
            "min: 0",
            False,
            "none (the ordinary vehicle does not understeer (K0 <= 0))",
        ),
        (
            "characteristic_speed",
            "oversteer",
            "kart",
            "max: 1e9",
            False,
            "none (the ordinary vehicle does not understeer (K0 <= 0))",
        ),
    ],
)
def test_a_figure_that_does_not_exist_is_judged_by_what_its_absence_means(
    cli, tmp_path, figure, config, model, condition, holds, note
) -> None:
    path = spec(
        tmp_path, f"  - figure: {figure}\n    model: {model}\n    {condition}\n", f"[{config}]"
    )
    run, rows = check_csv(cli, path)
    (row,) = rows
    assert (row["passed"], row["value"], row["note"]) == (str(holds).lower(), "", note)
    assert run.exit_code == (0 if holds else 4)


def test_at_and_above_the_critical_speed_nothing_of_a_steady_turn_or_a_mode_passes(
    cli, tmp_path
) -> None:
    body = """\
      - figure: damping_ratio
        speed: 30,40
        min: 0
      - figure: damping_ratio
        speed: 30,40
        max: 100
      - figure: understeer_gradient
        speed: 30,40
        min: -1
        max: 1
      - figure: yaw_rate_gain
        speed: 30,40
        max: 1e9
    """
    run, rows = check_csv(cli, spec(tmp_path, body, "[oversteer]"))
    assert passed(rows) == {"oversteer": [True, False, True, False, True, False, True, False]}
    beyond = "none (at or above the critical speed: det A <= 0, no oscillating mode)"
    steady = "no steady turn at or above the critical speed (131.1 km/h)"
    assert [r["note"] for r in rows[1::2]] == [beyond, beyond, steady, steady]
    # the steady turn's figures are still reported, as sweep reports them
    kart = load_kart("oversteer").kart
    assert number(rows[5]["value"]) == float(
        dynamics.understeer_gradient(kart, "constant-speed", 40.0)
    )
    assert run.exit_code == 4


def test_a_vehicle_neutral_at_every_speed_has_no_neutral_steer_speed_to_count(
    cli, tmp_path
) -> None:
    # a C1 = b C2: K0 = 0, and the ordinary vehicle has KR = 0 too
    (tmp_path / "neutral.yaml").write_text(
        "mass: 160\nyaw_inertia: 24\nwheelbase: 1.04\ncg_to_front_axle: 0.64\nrear_track: 1.2\n"
        "front_cornering_stiffness: 30000\nrear_cornering_stiffness: 48000\n"
        "rear_slip_stiffness: 20000\n"
    )
    body = """\
      - figure: neutral_steer_speed
        model: both
        min: 0
      - figure: critical_speed
        model: ordinary
        min: 1e6
    """
    run, rows = check_csv(cli, spec(tmp_path, body, "[neutral.yaml]"))
    assert [(r["model"], r["passed"], r["note"]) for r in rows] == [
        ("kart", "true", "none (understeers at every speed): counts as +∞"),
        ("ordinary", "false", "none (neutral at every speed)"),
        ("ordinary", "true", "none (stable at every speed): counts as +∞"),
    ]
    assert run.exit_code == 4


def test_a_steering_wheel_angle_gradient_without_a_steering_ratio_says_so(cli, tmp_path) -> None:
    body = "  - figure: steering_wheel_angle_gradient\n    speed: 15\n    min: 1 deg/g\n"
    run, rows = check_csv(cli, spec(tmp_path, body, "[reference]"))
    assert [(r["passed"], r["note"]) for r in rows] == [
        ("false", "none (no steering_ratio in the kart file)")
    ]
    assert run.exit_code == 4


def test_a_figure_without_a_declared_absence_fails_where_it_does_not_exist(
    cli, tmp_path, monkeypatch
) -> None:
    nowhere = replace(
        FIGURES["trace"], compute=lambda e: np.full(np.shape(e.grid["speed"]), np.nan)
    )
    monkeypatch.setitem(FIGURES, "trace", nowhere)
    run, rows = check_csv(
        cli, spec(tmp_path, "  - figure: trace\n    speed: 10\n    max: 0\n", "[reference]")
    )
    assert [(r["passed"], r["note"]) for r in rows] == [
        ("false", "none (the figure does not exist here)")
    ]
    assert run.exit_code == 4


@pytest.mark.parametrize(
    ("name", "manoeuvre"),
    [(n, m) for n, f in FIGURES.items() for m in ({f.needs(m): m for m in Manoeuvre}.values())],
)
def test_every_figure_of_the_registry_can_be_checked(cli, tmp_path, name, manoeuvre) -> None:
    figure = FIGURES[name]
    point = {"speed": "10:30:10", "radius": "20,40", "steer_angle": "1 deg"}
    fields = "".join(f"    {v}: {point[v]}\n" for v in figure.needs(manoeuvre))
    condition = "equals: true" if figure.boolean else "min: -1e300"
    body = (
        f"  - figure: {name}\n    manoeuvre: {manoeuvre.value}\n    model: both\n"
        f"{fields}    {condition}\n"
    )
    configs = "[reference, oversteer]"
    if figure.nonlinear:  # karts with the nonlinear model's keys
        copy = tmp_path / "lot-copy.yaml"
        copy.write_text((SHIPPED_DIR / "lot-kart-2016.yaml").read_text(encoding="utf-8"))
        configs = "[lot-kart-2016, lot-copy.yaml]"
    run, rows = check_csv(cli, spec(tmp_path, body, configs))
    counts = {"speed": 3, "radius": 2, "steer_angle": 1}  # the values of ``point``
    points = math.prod(counts[v] for v in figure.needs(manoeuvre))
    assert len(rows) == 2 * 2 * points  # two configs, two models
    assert run.exit_code in (0, 4)


def test_one_array_evaluation_per_requirement_and_model_whatever_the_configs(
    cli, tmp_path, monkeypatch
) -> None:
    calls: dict[str, int] = {}
    for name in ("stable", "critical_speed"):
        original = FIGURES[name]

        def counted(e, name=name, original=original):
            calls[name] = calls.get(name, 0) + 1
            return original.compute(e)

        monkeypatch.setitem(FIGURES, name, replace(original, compute=counted))
    configs = []
    for i in range(20):
        path = tmp_path / f"setup-{i}.yaml"
        path.write_text(
            (SHIPPED_DIR / "oversteer.yaml").read_text().replace("1200 mm", f"{1100 + 10 * i} mm")
        )
        configs.append(path.name)
    body = (
        "  - {figure: stable, speed: '5:40:1', equals: true}\n"
        "  - {figure: critical_speed, model: both, min: 120 km/h}\n"
    )
    _run, rows = check_csv(cli, spec(tmp_path, body, f"[{', '.join(configs)}]"))
    assert calls == {"stable": 1, "critical_speed": 2}
    assert len(rows) == 20 * (36 + 2)
    # each config's row is its own kart's: the critical speed rises with the rear track
    speeds = [
        number(r["value"]) for r in rows if r["figure"] == "critical_speed" and r["model"] == "kart"
    ]
    assert speeds == sorted(speeds) and len(set(speeds)) == 20
    first = load_kart(str(tmp_path / "setup-0.yaml")).kart
    assert speeds[0] == float(dynamics.critical_speed(first))


def test_beyond_the_small_angle_range_a_warning_as_sweep_gives(cli, tmp_path) -> None:
    body = """\
      - figure: intercept
        manoeuvre: constant-radius
        radius: 5,50
        max: 10 deg
      - figure: intercept
        manoeuvre: constant-steer
        steer_angle: 12 deg
        max: 10 deg
    """
    run, rows = check_csv(cli, spec(tmp_path, body, "[reference]"))
    assert run.exit_code == 0
    largest = max(number(r["value"]) for r in rows)
    assert run.stderr.splitlines() == [
        "kartcli: warning: a steer angle of 12 deg is beyond the small-angle range of the linear "
        "model (|δ| ≤ 10 deg)",
        f"kartcli: warning: α1 − α2 reaches {math.degrees(largest):.3g} deg, beyond the "
        "small-slip range of the linear model (|α1 − α2| ≤ 5 deg)",
    ]


# -- exit statuses and what people read -----------------------------------------------------


TOP_SPEED = str(ROOT / "docs" / "examples" / "top-speed.yaml")


def test_a_failed_requirement_exits_4_with_one_line_naming_the_failures(cli) -> None:
    run = cli("check", TOP_SPEED)
    assert run.exit_code == 4
    assert run.stderr == (
        "kartcli: error: check: 3 of 8 failed: oversteer: stable to top speed; "
        "oversteer: critical_speed ≥ 140 km/h; oversteer: neutral_steer_speed (both) ≥ 60 km/h\n"
    )
    lines = run.stdout.splitlines()
    assert lines[-1] == "5 passed, 3 failed (2 configs × 4 requirements)"
    (stable,) = [line for line in lines if "oversteer │ stable to top speed" in line]
    assert (
        "│ no " in stable and "speed 133.2 km/h" in stable and "FAILED at 4 of 36 points" in stable
    )


def test_the_shipped_requirements_hold_for_the_shipped_configs(cli) -> None:
    run = cli("check", str(ROOT / "configs" / "requirements.yaml"))
    assert run.exit_code == 0 and run.stderr == ""
    assert run.stdout.splitlines()[-1] == "24 passed, 0 failed (4 configs × 6 requirements)"


def test_set_changes_every_config(cli, tmp_path) -> None:
    path = spec(tmp_path, "  - figure: critical_speed\n    min: 140 km/h\n")
    assert cli("check", path).exit_code == 4
    run = cli("check", path, "--set", "rear_weight_fraction=40 %")
    assert run.exit_code == 0, run.stderr


def test_every_bad_config_is_reported(cli, tmp_path) -> None:
    (tmp_path / "heavy.yaml").write_text("mass: -1\n")
    (tmp_path / "typo.yaml").write_text(
        (SHIPPED_DIR / "reference.yaml").read_text() + "rear_trak: 1\n"
    )
    path = spec(
        tmp_path, "  - {figure: critical_speed, min: 0}\n", "[reference, heavy.yaml, typo.yaml]"
    )
    run = cli("check", path)
    assert run.exit_code == 2 and run.stdout == ""
    lines = run.stderr.splitlines()
    # heavy.yaml's every problem: keys missing, G not placed, the mass out of range
    assert len(lines) == 4
    assert all(line.startswith(f"kartcli: error: {tmp_path}/heavy.yaml: ") for line in lines[:3])
    assert (
        lines[2]
        == f"kartcli: error: {tmp_path}/heavy.yaml: mass: must be greater than zero, got '-1'"
    )
    assert (
        lines[3] == f"kartcli: error: {tmp_path}/typo.yaml: unknown key 'rear_trak' "
        "(did you mean 'rear_track'?)"
    )
    assert cli("check", path.replace("spec", "nope")).exit_code == 2
    assert (
        cli(
            "check",
            spec(tmp_path, "  - {figure: stable, speed: 5, equals: true}\n"),
            "--set",
            "mass",
        ).exit_code
        == 2
    )


def test_more_rows_than_a_check_may_hold_are_refused_before_any_work(
    cli, tmp_path, monkeypatch
) -> None:
    from kartcli import limits

    monkeypatch.setattr(limits, "MAX_CHECK_ROWS", 2 * 2 * 36 - 1)
    body = "  - {figure: stable, model: both, speed: '5:40:1', equals: true}\n"
    path = spec(tmp_path, body)
    run = cli("check", path, "--junit", str(tmp_path / "report.xml"))
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        f"kartcli: error: {path}: 144 rows (configs × models × operating points); at most 143 "
        "allowed: use coarser ranges, or kartcli sweep for a sweep\n"
    )
    # nothing was computed; the report says why
    too_many = (
        "144 rows (configs × models × operating points); at most 143 allowed: use coarser "
        "ranges, or kartcli sweep for a sweep"
    )
    assert junit_errors(tmp_path / "report.xml") == [
        (
            path,
            path,
            f"{path}: {too_many}",
            too_many,
            "bad requirements file",
            f"{path}: {too_many}\n",
        )
    ]
    monkeypatch.setattr(limits, "MAX_CHECK_ROWS", 2 * 2 * 36)
    assert cli("check", path).exit_code == 4  # computed: oversteer is unstable from 36.4 m/s


def test_json_and_output_file(cli, tmp_path) -> None:
    out = tmp_path / "rows.json"
    run = cli("check", TOP_SPEED, "-f", "json", "-o", str(out))
    assert run.exit_code == 4 and run.stdout == ""
    import json

    rows = json.loads(out.read_text())
    assert len(rows) == 2 * (36 + 1 + 1 + 2)
    assert rows[0] | {"speed": None} == {
        "config": "reference",
        "requirement": "stable to top speed",
        "figure": "stable",
        "model": "kart",
        "manoeuvre": None,
        "speed": None,
        "radius": None,
        "steer_angle": None,
        "lateral_acceleration": None,
        "value": True,
        "unit": "",
        "min": None,
        "max": None,
        "equals": True,
        "passed": True,
        "note": None,
    }
    (kart,) = [r for r in rows if r["config"] == "oversteer" and r["figure"] == "critical_speed"]
    assert kart["min"] == pytest.approx(140 / KMH, rel=1e-15) and kart["unit"] == "m/s"


# -- JUnit XML --------------------------------------------------------------------------------


def test_junit_report_is_valid_and_counts_right(cli, tmp_path) -> None:
    import xmlschema

    report = tmp_path / "report.xml"
    run = cli("check", TOP_SPEED, "--junit", str(report), "-f", "csv")
    assert run.exit_code == 4
    xmlschema.XMLSchema(ROOT / "tests" / "data" / "junit.xsd").validate(report)
    root = ET.parse(report).getroot()
    assert (root.tag, root.get("tests"), root.get("failures"), root.get("errors")) == (
        "testsuites",
        "8",
        "3",
        "0",
    )
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == ["reference", "oversteer"]
    assert [(s.get("tests"), s.get("failures")) for s in suites] == [("4", "0"), ("4", "3")]
    assert {s.get("file") for s in suites} == {TOP_SPEED}
    for suite in suites:
        cases = suite.findall("testcase")
        assert int(suite.get("failures", "")) == sum(c.find("failure") is not None for c in cases)
        assert [c.get("name") for c in cases] == [
            "stable to top speed",
            "critical_speed ≥ 140 km/h",
            "understeer_gradient (constant-speed) between 0.2 deg/g and 1.5 deg/g at speed 15 m/s",
            "neutral_steer_speed (both) ≥ 60 km/h",
        ]
        assert {c.get("classname") for c in cases} == {suite.get("name")}
    failures = {c.get("name"): c.find("failure") for c in suites[1].findall("testcase")}
    stable = element(failures["stable to top speed"])
    assert stable.get("message") == (
        "stable must be yes; got no at speed 133.2 km/h, no at speed 136.8 km/h, "
        "no at speed 140.4 km/h, no at speed 144 km/h (4 of 36 points)"
    )
    lines = requirement_lines(TOP_SPEED)
    assert str(stable.text).splitlines()[:2] == [
        f"{TOP_SPEED}:{lines[0]}: stable to top speed",
        "oversteer (kart) at speed 133.2 km/h: stable no; required = yes",
    ]
    critical = element(failures["critical_speed ≥ 140 km/h"])
    u = _oversteer_critical_speed()
    assert critical.get("message") == "critical_speed must be ≥ 140 km/h; got 131.1 km/h"
    assert critical.text == (
        f"{TOP_SPEED}:{lines[1]}: critical_speed ≥ 140 km/h\n"
        f"oversteer (kart): critical_speed 131.1 km/h ({u!r} m/s); required ≥ 140 km/h\n"
    )
    neutral = element(failures["neutral_steer_speed (both) ≥ 60 km/h"])
    assert neutral.get("message") == (
        "neutral_steer_speed must be ≥ 60 km/h; got none (oversteers at every speed): counts as "
        "0 km/h (ordinary) (1 of 2 points of kart and ordinary)"
    )
    assert (
        failures[
            "understeer_gradient (constant-speed) between 0.2 deg/g and 1.5 deg/g at speed 15 m/s"
        ]
        is None
    )


def test_junit_report_of_a_passing_run(cli, tmp_path) -> None:
    import xmlschema

    report = tmp_path / "report.xml"
    run = cli("check", str(ROOT / "configs" / "requirements.yaml"), "--junit", str(report))
    assert run.exit_code == 0
    xmlschema.XMLSchema(ROOT / "tests" / "data" / "junit.xsd").validate(report)
    root = ET.parse(report).getroot()
    assert (root.get("tests"), root.get("failures")) == ("24", "0")
    assert root.find(".//failure") is None


def test_junit_escapes_what_xml_cannot_hold(cli, tmp_path) -> None:
    import xmlschema

    odd = tmp_path / 'a&b<"c>\x1b.yaml'
    odd.write_text((SHIPPED_DIR / "oversteer.yaml").read_text())
    path = spec(
        tmp_path,
        "  - name: 'fast & <stable> \"always\"'\n    figure: critical_speed\n    min: 140 km/h\n",
        "['a&b<\"c>*.yaml']",
    )
    report = tmp_path / "report.xml"
    assert cli("check", path, "--junit", str(report)).exit_code == 4
    xmlschema.XMLSchema(ROOT / "tests" / "data" / "junit.xsd").validate(report)
    root = ET.parse(report).getroot()
    assert element(root.find("testsuite")).get("name") == 'a&b<"c>\\x1b'
    assert element(root.find(".//testcase")).get("name") == 'fast & <stable> "always"'


def test_junit_is_written_whole_or_not_at_all(cli, tmp_path) -> None:
    report = tmp_path / "report.xml"
    report.write_text("the last report")
    bad = spec(tmp_path, "  - figure: stabel\n    min: 1\n")
    assert cli("check", bad, "--junit", str(report)).exit_code == 2
    # the last report replaced whole by this one's, of the problem, and nothing else left
    assert ET.parse(report).getroot().get("errors") == "1"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.xml", "spec.yaml"]
    # a report that cannot be written: the problems all the same, then why there is none
    full = _device(tmp_path, "full", 7)
    run = cli("check", bad, "--junit", str(full))
    assert run.exit_code == 3 and run.stdout == ""
    assert run.stderr.splitlines()[1:] == [
        f"kartcli: error: --junit {full}: writing failed: No space left on device"
    ]
    assert run.stderr.startswith(f"kartcli: error: {bad}:3: requirement 1: unknown figure 'stabel'")
    report.write_text("the last report")
    missing = tmp_path / "no" / "report.xml"
    run = cli("check", TOP_SPEED, "--junit", str(missing))
    assert run.exit_code == 2 and run.stdout == ""
    assert (
        run.stderr
        == f"kartcli: error: --junit {missing}: directory '{missing.parent}' does not exist\n"
    )
    same = cli("check", TOP_SPEED, "--junit", str(report), "-o", str(report))
    assert same.exit_code == 2 and "is also the -o file; give two files" in same.stderr
    assert report.read_text() == "the last report"


# -- a check that cannot run: the report and the annotations of its problems -----------------

JUNIT_XSD = ROOT / "tests" / "data" / "junit.xsd"


def junit_errors(report: Path) -> list[tuple[str, str, str, str, str, str]]:
    """The errors of a report that is valid JUnit, in which every case is an error (nothing
    was computed): (suite, its file, case, error message, type, text) of each case."""
    import xmlschema

    xmlschema.XMLSchema(JUNIT_XSD).validate(report)
    root = ET.parse(report).getroot()
    found = []
    for suite in root.findall("testsuite"):
        cases = suite.findall("testcase")
        assert (suite.get("tests"), suite.get("errors"), suite.get("failures")) == (
            str(len(cases)),
            str(len(cases)),
            "0",
        )
        for case in cases:
            error = element(case.find("error"))
            assert case.get("classname") == suite.get("name") and case.find("failure") is None
            found.append(
                (
                    str(suite.get("name")),
                    str(suite.get("file")),
                    str(case.get("name")),
                    str(error.get("message")),
                    str(error.get("type")),
                    str(error.text),
                )
            )
    assert (root.get("tests"), root.get("errors"), root.get("failures")) == (
        str(len(found)),
        str(len(found)),
        "0",
    )
    return found


def line_of(path: Path | str, text: str, occurrence: int = 0) -> int:
    """The line (1-based) of a file where ``text`` stands, its ``occurrence``-th time."""
    lines = Path(path).read_text().splitlines()
    return [i for i, line in enumerate(lines, start=1) if text in line][occurrence]


def test_a_bad_requirements_file_still_writes_the_junit_report(cli, tmp_path) -> None:
    path = spec(
        tmp_path,
        "  - figure: critical_speed\n    min: 1 knot\n  - figure: critical_speed\n",
        "[reference]",
    )
    report = tmp_path / "report.xml"
    run = cli("check", path, "--junit", str(report))
    knot = (
        "requirement 1 (critical_speed): min: 'knot' is not a unit of critical_speed; expected "
        "critical_speed in m/s (a bare number), km/h or mph, or any length unit over any time unit"
    )
    condition = "requirement 2 (critical_speed): no condition; give min, max or equals"
    lines = line_of(path, "1 knot"), line_of(path, "- figure: critical_speed", 1)
    assert lines == (4, 5)
    printed = [f"{path}:{lines[0]}: {knot}", f"{path}:{lines[1]}: {condition}"]
    assert (run.exit_code, run.stdout) == (2, "")
    assert run.stderr == "".join(f"kartcli: error: {line}\n" for line in printed)
    kind = "bad requirements file"
    assert junit_errors(report) == [
        (path, path, printed[0], knot, kind, f"{printed[0]}\n"),
        (path, path, printed[1], condition, kind, f"{printed[1]}\n"),
    ]
    properties = {p.get("name"): p.get("value") for p in ET.parse(report).iter("property")}
    assert properties == {"requirements": path}


def _bad_configs(directory: Path) -> tuple[str, Path, Path]:
    """A requirements file naming the shipped reference and two kart files with a problem
    each: a negative mass (a rule of the model) and a misspelt key (an unknown one)."""
    reference = (SHIPPED_DIR / "reference.yaml").read_text()
    heavy, typo = directory / "heavy.yaml", directory / "typo.yaml"
    heavy.write_text(re.sub(r"(?m)^mass: 165 kg", "mass: -165 kg", reference))
    typo.write_text(reference + "rear_trak: 1\n")
    path = spec(
        directory, "  - {figure: critical_speed, min: 0}\n", "[reference, heavy.yaml, typo.yaml]"
    )
    return path, heavy, typo


def test_bad_configs_still_write_the_junit_report_with_their_keys_lines(cli, tmp_path) -> None:
    path, heavy, typo = _bad_configs(tmp_path)
    report = tmp_path / "report.xml"
    run = cli("check", path, "--junit", str(report))
    negative, unknown = (
        "mass: must be greater than zero, got '-165 kg'",
        "unknown key 'rear_trak' (did you mean 'rear_track'?)",
    )
    assert (run.exit_code, run.stdout) == (2, "")
    assert run.stderr == (
        f"kartcli: error: {heavy}: {negative}\nkartcli: error: {typo}: {unknown}\n"
    )
    mass, trak = line_of(heavy, "mass: -165 kg"), line_of(typo, "rear_trak")
    assert (mass, trak) == (8, len(typo.read_text().splitlines()))
    assert junit_errors(report) == [
        (
            "heavy",
            str(heavy),
            f"{heavy}: {negative}",
            negative,
            "bad config",
            f"{heavy}:{mass}: {negative}\n",
        ),
        (
            "typo",
            str(typo),
            f"{typo}: {unknown}",
            unknown,
            "bad config",
            f"{typo}:{trak}: {unknown}\n",
        ),
    ]
    suites = ET.parse(report).getroot().findall("testsuite")
    assert [{p.get("name"): p.get("value") for p in s.iter("property")} for s in suites] == [
        {"config": str(heavy), "requirements": path},
        {"config": str(typo), "requirements": path},
    ]


def test_bad_configs_are_annotated_on_their_own_files_at_the_keys(
    cli, tmp_path, monkeypatch
) -> None:
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    path, heavy, typo = _bad_configs(tmp_path)
    run = cli("check", path)
    assert run.exit_code == 2
    assert run.stderr.splitlines()[:2] == [
        f"::error file={heavy},line=8,title=kartcli check%3A bad config::mass: must be greater "
        "than zero, got '-165 kg'",
        f"::error file={typo},line={line_of(typo, 'rear_trak')},title=kartcli check%3A bad "
        "config::unknown key 'rear_trak' (did you mean 'rear_track'?)",
    ]
    monkeypatch.setenv("GITHUB_WORKSPACE", str(tmp_path))
    files = [line.split(",")[0] for line in cli("check", path).stderr.splitlines()[:2]]
    assert files == ["::error file=heavy.yaml", "::error file=typo.yaml"]


@pytest.mark.parametrize(
    ("old", "new", "marks"),
    [
        ("wheelbase: 1045 mm", "wheelbase: 1045 kg", "wheelbase: 1045 kg"),  # a unit
        ("cg_to_rear_axle: 400 mm", "cg_to_rear_axle: 1400 mm", "cg_to_rear_axle"),  # a rule
        ("rolling_radius: 139 mm", "rolling_radius: 139 mm\nmass: 170 kg", "mass: 170 kg"),
        ("cg_height: 250 mm", "\tcg_height: 250 mm", "\tcg_height"),  # YAML syntax
    ],
)
def test_a_bad_configs_annotation_is_on_the_line_of_its_problem(
    cli, tmp_path, monkeypatch, old, new, marks
) -> None:
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    kart = tmp_path / "kart.yaml"
    kart.write_text((SHIPPED_DIR / "reference.yaml").read_text().replace(old, new))
    run = cli("check", spec(tmp_path, "  - {figure: critical_speed, min: 0}\n", "[kart.yaml]"))
    assert run.exit_code == 2
    annotation, printed = run.stderr.splitlines()
    assert annotation.startswith(
        f"::error file={kart},line={line_of(kart, marks)},title=kartcli check%3A bad config::"
    )
    assert printed.startswith(f"kartcli: error: {kart}")


def test_every_problem_of_a_kart_file_is_annotated_on_its_own_line(
    cli, tmp_path, monkeypatch
) -> None:
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    kart = tmp_path / "kart.yaml"
    reference = (SHIPPED_DIR / "reference.yaml").read_text()
    wrong = reference.replace("mass: 165 kg", "mass: -165 kg").replace(
        "wheelbase: 1045 mm", "wheelbase: 1045 kg"
    )
    kart.write_text(wrong + "rear_trak: 1\n")
    report = tmp_path / "report.xml"
    path = spec(tmp_path, "  - {figure: critical_speed, min: 0}\n", "[kart.yaml]")
    run = cli("check", path, "--junit", str(report))
    problems = [
        (line_of(kart, "rear_trak"), "unknown key 'rear_trak' (did you mean 'rear_track'?)"),
        (
            line_of(kart, "wheelbase: 1045 kg"),
            "wheelbase: 'kg' is a unit of mass, not of length; expected a length (m, mm, cm, "
            "km, in, ft; a bare number is m)",
        ),
        (line_of(kart, "mass: -165 kg"), "mass: must be greater than zero, got '-165 kg'"),
    ]
    assert run.exit_code == 2
    assert run.stderr.splitlines() == [
        f"::error file={kart},line={line},title=kartcli check%3A bad config::{text}"
        for line, text in problems
    ] + [f"kartcli: error: {kart}: {text}" for _, text in problems]
    assert [(file, text) for _, file, _, _, _, text in junit_errors(report)] == [
        (str(kart), f"{kart}:{line}: {text}\n") for line, text in problems
    ]


@pytest.mark.parametrize(
    ("written", "at", "problem"),
    [
        # the tab, on line 4 of the file (after configs, requirements and the item's first)
        (
            "  - figure: stable\n\tequals: true\n",
            4,
            "found a tab character that violates indentation",
        ),
        # a list opened on line 4 and never closed: the end of the file, line 5, says so
        ("  - figure: stable\n    equals: [true\n", 5, "did not find expected ',' or ']'"),
    ],
)
def test_a_yaml_syntax_error_is_annotated_on_its_line(
    cli, tmp_path, monkeypatch, written, at, problem
) -> None:
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    path = spec(tmp_path, written, "[reference]")
    report = tmp_path / "report.xml"
    run = cli("check", path, "--junit", str(report))
    assert run.exit_code == 2
    lines = run.stderr.splitlines()
    assert lines[0] == (
        f"::error file={path},line={at},title=kartcli check%3A bad requirements file::YAML "
        f"syntax error: {problem}"
    )
    assert re.fullmatch(
        rf"kartcli: error: {re.escape(path)}:{at}:\d+: YAML syntax error: .*", lines[1]
    )
    ((*_, message, kind, text),) = junit_errors(report)
    assert (message, kind, text) == (
        f"YAML syntax error: {problem}",
        "bad requirements file",
        f"{path}:{at}: YAML syntax error: {problem}\n",
    )


def test_an_options_problem_is_annotated_on_the_job_and_reported(
    cli, tmp_path, monkeypatch
) -> None:
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    path = spec(tmp_path, "  - {figure: critical_speed, min: 0}\n")
    report = tmp_path / "report.xml"
    run = cli("check", path, "--set", "mass", "--junit", str(report))
    problem = (
        "--set 'mass': expected KEY=VALUE (or KEY+=VALUE, KEY-=VALUE, KEY*=FACTOR), e.g. --set "
        "mass=170kg"
    )
    assert run.exit_code == 2
    assert run.stderr == (
        f"::error title=kartcli check%3A bad input::{problem}\nkartcli: error: {problem}\n"
    )
    assert junit_errors(report) == [(path, path, problem, problem, "bad input", f"{problem}\n")]


def test_a_kart_file_for_the_requirements_file_is_told_in_one_line(
    cli, tmp_path, monkeypatch
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mykart.yaml").write_text((SHIPPED_DIR / "reference.yaml").read_text())
    run = cli("check", "mykart.yaml")
    example = "{configs: [mykart.yaml], requirements: [{figure: critical_speed, min: 100 km/h}]}"
    assert (run.exit_code, run.stdout) == (2, "")
    assert run.stderr == (
        "kartcli: error: mykart.yaml: a kart file, not a requirements file; check takes one "
        f"such as {example}\n"
    )
    # what it shows is a requirements file, which checks that kart
    Path("spec.yaml").write_text(run.stderr.rstrip("\n").partition(" such as ")[2])
    passing, rows = check_csv(cli, "spec.yaml")
    assert passing.exit_code == 0, passing.stderr
    assert [(r["config"], r["figure"], r["passed"]) for r in rows] == [
        ("mykart", "critical_speed", "true")
    ]
    shipped = cli("check", str(SHIPPED_DIR / "oversteer.yaml"))
    assert shipped.stderr.endswith(
        " such as {configs: [oversteer], requirements: [{figure: critical_speed, min: 100 km/h}]}\n"
    )
    assert len(shipped.stderr.splitlines()) == 1


# -- GitHub Actions annotations ---------------------------------------------------------------


def requirement_lines(path: str) -> list[int]:
    """The line of each requirement of a file: where its ``- `` item starts."""
    text = Path(path).read_text().splitlines()
    return [i for i, line in enumerate(text, start=1) if re.match(r"  - ", line)]


def test_github_annotations_point_at_the_failing_requirements(cli, monkeypatch) -> None:
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    run = cli("check", TOP_SPEED, "-f", "csv")
    assert run.exit_code == 4
    lines = requirement_lines(TOP_SPEED)
    annotations = [line for line in run.stderr.splitlines() if line.startswith("::")]
    assert annotations == [
        f"::error file={TOP_SPEED},line={lines[0]},title=oversteer%3A stable to top speed::stable "
        "must be yes; got no at speed 133.2 km/h, no at speed 136.8 km/h, no at speed 140.4 km/h, "
        "no at speed 144 km/h (4 of 36 points)",
        f"::error file={TOP_SPEED},line={lines[1]},title=oversteer%3A critical_speed ≥ 140 km/h::"
        "critical_speed must be ≥ 140 km/h; got 131.1 km/h",
        f"::error file={TOP_SPEED},line={lines[3]},title=oversteer%3A neutral_steer_speed (both) ≥ "
        "60 km/h::neutral_steer_speed must be ≥ 60 km/h; got none (oversteers at every speed): "
        "counts as 0 km/h (ordinary) (1 of 2 points of kart and ordinary)",
    ]
    assert lines == [5, 9, 11, 16]


def test_annotations_name_the_file_relative_to_the_checkout(cli, monkeypatch, tmp_path) -> None:
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    monkeypatch.setenv("GITHUB_WORKSPACE", str(ROOT))
    monkeypatch.chdir(tmp_path)  # the job's working directory need not be the checkout's
    inside = cli("check", TOP_SPEED, "-f", "csv")
    outside = cli(
        "check", spec(tmp_path, "  - figure: critical_speed\n    min: 1e6\n"), "-f", "csv"
    )
    assert (inside.exit_code, outside.exit_code) == (4, 4)
    files = [
        {line.split(",")[0] for line in run.stderr.splitlines() if line.startswith("::")}
        for run in (inside, outside)
    ]
    assert files == [
        {"::error file=docs/examples/top-speed.yaml"},
        {f"::error file={tmp_path / 'spec.yaml'}"},
    ]


def test_no_annotations_outside_github_actions(cli) -> None:
    run = cli("check", TOP_SPEED, "-f", "csv")
    assert run.exit_code == 4 and "::" not in run.stderr


def test_github_annotations_for_a_bad_file_and_their_escapes(cli, tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    path = spec(
        tmp_path,
        "  - figure: critical_speed\n    min: 1 knot\n"
        "  - name: '50%, or: more'\n    figure: critical_speed\n    min: 140 km/h\n",
        "[oversteer]",
    )
    run = cli("check", path)
    assert run.exit_code == 2
    assert run.stderr.splitlines()[0] == (
        f"::error file={path},line=4,title=kartcli check%3A bad requirements file::requirement 1 "
        "(critical_speed): min: 'knot' is not a unit of critical_speed; expected critical_speed in "
        "m/s (a bare number), km/h or mph, or any length unit over any time unit"
    )
    Path(path).write_text(Path(path).read_text().replace("1 knot", "1 km/h"))
    run = cli("check", path)
    assert run.exit_code == 4
    assert f"::error file={path},line=5,title=oversteer%3A 50%25%2C or%3A more::" in run.stderr


# -- the documentation: docs/commands/check.md and docs/ci.md --------------------------------


PAGES = (ROOT / "docs" / "commands" / "check.md").read_text() + (
    ROOT / "docs" / "ci.md"
).read_text()


def between(marker: str) -> str:
    return PAGES.split(f"<!-- {marker} -->\n")[1].split(f"<!-- /{marker} -->")[0]


def test_the_docs_show_the_shipped_requirements_file_as_it_is() -> None:
    shown = between("requirements.yaml").removeprefix("```yaml\n").removesuffix("```\n")
    assert shown == (ROOT / "configs" / "requirements.yaml").read_text()


def test_the_docs_show_the_errors_of_the_bad_example_as_they_are(cli, monkeypatch) -> None:
    monkeypatch.chdir(ROOT)
    block = between("check-errors").removeprefix("```text\n").removesuffix("```\n")
    command, _, shown = block.partition("\n")
    run = cli(*command.removeprefix("$ kartcli ").split())
    assert run.exit_code == 2 and run.stderr == shown


def example(marker: str) -> tuple[list[str], dict[str, str], str]:
    """A ``text`` block of the docs: its command's arguments, the environment it sets, and
    what it prints on stderr."""
    block = between(marker).removeprefix("```text\n").removesuffix("```\n")
    command, _, shown = block.partition("\n")
    words = command.removeprefix("$ ").split()
    env = dict(word.split("=", 1) for word in words[: words.index("kartcli")])
    return words[words.index("kartcli") + 1 :], env, shown


def test_the_docs_show_a_check_that_cannot_run_as_it_runs(cli, tmp_path, monkeypatch) -> None:
    """From a clone (the example files where the repository has them), as a GitHub job."""
    (tmp_path / "docs" / "examples").mkdir(parents=True)
    for name in ("bad-configs.yaml", "bad-kart.yaml"):
        (tmp_path / "docs" / "examples" / name).write_text(
            (ROOT / "docs" / "examples" / name).read_text()
        )
    monkeypatch.chdir(tmp_path)
    args, env, shown = example("check-cannot-run")
    assert env == {"GITHUB_ACTIONS": "true"}
    run = cli(*args, env=env)
    assert (run.exit_code, run.stdout, run.stderr) == (2, "", shown)
    report = between("check-cannot-run-report").removeprefix("```xml\n").removesuffix("```\n")
    assert (tmp_path / "kartcli-check.xml").read_text() == report
    assert len(junit_errors(tmp_path / "kartcli-check.xml")) == 1
    # the line annotated is the key's
    line = re.search(r"line=(\d+)", shown)
    assert line and int(line[1]) == line_of("docs/examples/bad-kart.yaml", "cg_to_rear_axle:")


def test_the_docs_show_stability_check_annotations_as_they_are(cli, tmp_path, monkeypatch) -> None:
    (tmp_path / "configs").mkdir()
    (tmp_path / "configs" / "oversteer.yaml").write_text(
        (SHIPPED_DIR / "oversteer.yaml").read_text()
    )
    monkeypatch.chdir(tmp_path)
    args, env, shown = example("stability-check")
    run = cli(*args, env=env)
    assert (run.exit_code, run.stdout, run.stderr) == (4, "", shown)
    # above oversteer's critical speed (131.1 km/h) of the speeds given: 140 and 150 km/h
    assert _oversteer_critical_speed() * KMH == pytest.approx(131.1, abs=0.05)
    assert "unstable at 140, 150 km/h" in shown


def test_the_docs_show_a_kart_file_given_for_the_requirements_as_it_is(
    cli, tmp_path, monkeypatch
) -> None:
    monkeypatch.chdir(tmp_path)  # reference.yaml is the shipped file, as from any directory
    args, env, shown = example("check-kart-file")
    run = cli(*args, env=env)
    assert (run.exit_code, run.stdout, run.stderr) == (2, "", shown)


def test_the_exit_status_docs_say_a_bad_check_still_writes_its_report() -> None:
    table = (ROOT / "docs" / "output.md").read_text().split("<!-- exit-codes -->")[1]
    (usage,) = [line for line in table.splitlines() if line.startswith("| 2 |")]
    assert usage.endswith(
        "nothing was computed or written, but `check`'s `--junit` report, which then holds the "
        "problems |"
    )


def test_the_docs_ci_jobs_run_what_ci_runs() -> None:
    command = "kartcli check configs/requirements.yaml --junit kartcli-check.xml"
    for marker in ("github-actions", "gitlab-ci"):
        job = yaml.safe_load(between(marker).removeprefix("```yaml\n").removesuffix("```\n"))
        assert command in str(job)
    github = yaml.safe_load(
        between("github-actions").removeprefix("```yaml\n").removesuffix("```\n")
    )
    steps = github["jobs"]["check"]["steps"]
    assert (
        steps[-1]["with"]["report_paths"] == "kartcli-check.xml" and steps[-1]["if"] == "always()"
    )
    gitlab = yaml.safe_load(between("gitlab-ci").removeprefix("```yaml\n").removesuffix("```\n"))
    assert gitlab["setups"]["artifacts"] == {
        "when": "always",
        "reports": {"junit": "kartcli-check.xml"},
    }
    assert "kartcli check configs/requirements.yaml" in (ROOT / ".ci" / "run").read_text()


def test_transient_figures_as_requirements(cli, tmp_path) -> None:
    """Step-steer and frequency metrics are figures like any other: judged against the core,
    missing at or above the critical speed, a bandwidth that never falls 3 dB counts as +∞."""
    from kartcli.dynamics import transient

    body = """\
      - figure: yaw_rate_response_time
        speed: 80 km/h
        max: 100 ms
      - figure: yaw_rate_bandwidth
        speed: [22.2, 40]
        min: 2
      - figure: lateral_acceleration_bandwidth
        speed: 5
        min: 100
      - figure: yaw_rate_peak_time
        speed: 40 km/h
        max: 1
    """
    run, rows = check_csv(cli, spec(tmp_path, body))
    by = {(r["config"], r["figure"], r["speed"]): r for r in rows}
    kart = load_kart("reference").kart
    u = 80 / KMH
    row = by[("reference", "yaw_rate_response_time", str(u))]
    delta_0 = transient.steer_for_lateral_acceleration(kart, u, 4.0)
    expected = float(transient.step_steer(kart, u, delta_0, 0.1).yaw_rate.response_time)
    assert (number(row["value"]), row["passed"], row["unit"]) == (expected, "true", "s")
    assert by[("oversteer", "yaw_rate_bandwidth", "40.0")]["note"] == (
        "none (at or above the critical speed: no steady state to respond to)"
    )
    assert by[("oversteer", "yaw_rate_bandwidth", "40.0")]["passed"] == "false"
    rising = by[("reference", "lateral_acceleration_bandwidth", "5.0")]
    assert (rising["value"], rising["passed"], rising["note"]) == (
        "",
        "true",
        "none (|H| never falls to |H(0)|/√2): counts as +∞",
    )
    no_peak = by[("reference", "yaw_rate_peak_time", str(40 / KMH))]
    assert (no_peak["passed"], no_peak["note"]) == (
        "false",
        "none (the response never exceeds its steady value)",
    )
    assert run.exit_code == 4


def test_configs_of_every_differential_in_one_file(cli, tmp_path) -> None:
    """Configs of one differential are judged as one kart of arrays, each differential apart,
    and the rows come back in the file's order, equal to the core's figures."""
    body = """\
      - figure: understeer_gradient
        manoeuvre: constant-radius
        radius: 25
        lateral_acceleration: [3, 5]
        min: -1
      - figure: critical_speed
        min: 0
    """
    configs = "[formula-viscous, reference, formula-clutch, oversteer]"
    run, rows = check_csv(cli, spec(tmp_path, body, configs))
    assert run.exit_code == 0, run.stderr
    assert [r["config"] for r in rows] == (
        ["formula-viscous"] * 3 + ["reference"] * 3 + ["formula-clutch"] * 3 + ["oversteer"] * 3
    )
    for row in (r for r in rows if r["figure"] == "understeer_gradient"):
        kart = load_kart(row["config"]).kart
        assert number(row["value"]) == dynamics.understeer_gradient(
            kart,
            Manoeuvre.CONSTANT_RADIUS,
            radius=25.0,
            lateral_acceleration=number(row["lateral_acceleration"]),
        )
    # a viscous coupling's constant-radius gradient needs the point: refused without it
    run = cli(
        "check",
        spec(
            tmp_path,
            "  - figure: understeer_gradient\n    manoeuvre: constant-radius\n    min: 0\n",
            "[formula-viscous]",
        ),
    )
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: requirement understeer_gradient on formula-viscous: the understeer "
        "gradient of constant-radius with a viscous differential needs speed or "
        "lateral_acceleration; give it lateral_acceleration and radius\n"
    )
