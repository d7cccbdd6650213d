"""Requirements files (kartcli.analysis.requirements): values read as written, configs found
relative to the file, and every problem of a bad file reported at once, on its line."""

from __future__ import annotations

import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml

from kartcli.analysis.requirements import Requirement, SpecError, read_spec
from kartcli.errors import InputError
from kartcli.inputs.karts import SHIPPED_DIR, shipped_configs
from kartcli.inputs.units import DEGREE, KMH, STANDARD_GRAVITY


def spec(directory: Path, body: str, configs: str = "[reference]", name: str = "spec.yaml") -> str:
    """A requirements file in ``directory`` with the given configs and requirements."""
    path = directory / name
    path.write_text(f"configs: {configs}\nrequirements:\n{textwrap.dedent(body)}")
    return str(path)


def only(path: str) -> Requirement:
    (requirement,) = read_spec(path).requirements
    return requirement


def problems(path: str) -> list[tuple[int | None, str]]:
    with pytest.raises(SpecError) as raised:
        read_spec(path)
    return [(p.line, p.message) for p in raised.value.problems]


# -- values read as the command line reads them ----------------------------------------


def test_an_unquoted_range_is_a_range_not_a_base_60_integer(tmp_path) -> None:
    body = "  - figure: stable\n    speed: 5:40:1\n    equals: true\n"
    path = spec(tmp_path, body)
    # the trap is real: YAML 1.1, as PyYAML's safe loader reads it
    assert yaml.safe_load(Path(path).read_text())["requirements"][0]["speed"] == 20401
    np.testing.assert_array_equal(only(path).operating["speed"], np.arange(5.0, 41.0))


@pytest.mark.parametrize(
    ("written", "expected"),
    [
        ("15:25:5 km/h", np.array([15, 20, 25]) / KMH),
        ("'5:40:35'", [5.0, 40.0]),
        ("15", [15.0]),
        ("15,25", [15.0, 25.0]),
        ("20 km/h, 30 km/h", np.array([20, 30]) / KMH),
        ("[10, 36 km/h, 20:30:10]", [10.0, 10.0, 20.0, 30.0]),  # each item alone: 10 is m/s
        ("1:30", None),  # base 60 in YAML 1.1, a malformed range here
        ("1_000", None),  # an int in YAML 1.1, not a number on the command line
        ("0x10", None),
    ],
)
def test_operating_values_as_on_the_command_line(tmp_path, written, expected) -> None:
    path = spec(tmp_path, f"  - figure: yaw_rate_gain\n    speed: {written}\n    min: 0\n")
    if expected is None:
        ((line, message),) = problems(path)
        assert line == 4 and message.startswith("requirement 1 (yaw_rate_gain): speed")
    else:
        np.testing.assert_allclose(only(path).operating["speed"], expected, rtol=1e-15)


def test_conditions_take_the_figures_units(tmp_path) -> None:
    body = """\
      - figure: understeer_gradient
        speed: 15
        min: 0.2 deg/g
        max: 0.004 rad/(m/s^2)
      - figure: critical_speed
        min: 140 km/h
        max: 100 mph
      - figure: natural_frequency
        speed: 15
        min: 2 Hz
      - figure: damping_ratio
        speed: 15
        min: 70 %
      - figure: locked_axle_coefficient
        equals: 4.5 mm
      - figure: lateral_acceleration_gain
        speed: 15
        max: 0.5 g/deg
    """
    found = read_spec(spec(tmp_path, body)).requirements
    assert found[0].minimum == pytest.approx(0.2 * DEGREE / STANDARD_GRAVITY, rel=1e-15)
    assert found[0].maximum == 0.004
    assert found[1].minimum == pytest.approx(140 / 3.6, rel=1e-15)
    assert found[1].maximum == 44.704
    assert found[2].minimum == pytest.approx(2 * 2 * np.pi, rel=1e-15)
    assert found[3].minimum == pytest.approx(0.7, rel=1e-15)
    assert found[4].equals == pytest.approx(0.0045, rel=1e-15)
    assert found[5].maximum == pytest.approx(0.5 * STANDARD_GRAVITY / DEGREE, rel=1e-15)


def test_defaults_and_names(tmp_path) -> None:
    body = """\
      - figure: critical_speed
        min: 140 km/h
      - name: K at town speeds
        figure: understeer_gradient
        speed: 10:20:5
        min: 0.2 deg/g
        max: 1.5 deg/g
      - figure: neutral_steer_speed
        model: both
        max: 60
      - figure: intercept
        manoeuvre: constant-radius
        radius: 20
        min: 0
      - figure: stable
        speed: 15
        equals: yes
    """
    found = read_spec(spec(tmp_path, body)).requirements
    assert [r.name for r in found] == [
        "critical_speed ≥ 140 km/h",
        "K at town speeds",
        "neutral_steer_speed (both) ≤ 60 m/s",
        "intercept (constant-radius) ≥ 0 rad at radius 20 m",
        "stable = true at speed 15 m/s",
    ]
    assert [r.line for r in found] == [3, 5, 10, 13, 17]
    assert [r.models for r in found] == [("kart",)] * 2 + [("kart", "ordinary")] + [("kart",)] * 2
    assert found[4].equals is True
    assert found[1].shows_manoeuvre and not found[0].shows_manoeuvre


# -- configs: names, paths and globs relative to the file -------------------------------


def test_configs_are_relative_to_the_file_not_the_working_directory(tmp_path, monkeypatch) -> None:
    setups = tmp_path / "repo" / "setups"
    (setups / "monday").mkdir(parents=True)
    for name in ("b.yaml", "a.yaml", "monday/c.yaml", "notes.txt"):
        (setups / name).write_text((SHIPPED_DIR / "reference.yaml").read_text())
    (tmp_path / "repo" / "extra.yaml").write_text("")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    path = spec(
        tmp_path / "repo",
        "  - figure: critical_speed\n    min: 0\n",
        configs="[oversteer, 'setups/*.yaml', setups/a.yaml, 'setups/**/*.yaml', extra.yaml]",
    )
    base = tmp_path / "repo"
    assert read_spec(path).configs == (
        "oversteer",
        str(base / "setups/a.yaml"),
        str(base / "setups/b.yaml"),
        str(base / "setups/monday/c.yaml"),  # ** reaches down; a.yaml and b.yaml come once
        str(base / "extra.yaml"),
    )


def test_a_glob_never_takes_the_requirements_file_for_a_config(tmp_path) -> None:
    (tmp_path / "kart.yaml").write_text((SHIPPED_DIR / "reference.yaml").read_text())
    path = spec(tmp_path, "  - figure: critical_speed\n    min: 0\n", configs="['*.yaml']")
    assert read_spec(path).configs == (str(tmp_path / "kart.yaml"),)


def test_the_shipped_requirements_file_is_not_a_shipped_config(cli) -> None:
    assert (SHIPPED_DIR / "requirements.yaml").is_file()
    assert "requirements" not in shipped_configs()
    run = cli("show", "requirements")
    assert run.exit_code == 2
    assert "requirements: no such file, and no shipped config is called that" in run.stderr


# -- every problem, on its line ----------------------------------------------------------


BAD: dict[str, tuple[str, list[tuple[int | None, str]]]] = {
    "unknown key": (
        "configs: [reference]\nextras: 1\nrequirements:\n  - {figure: critical_speed, min: 0}\n",
        [(2, "unknown key 'extras'; a requirements file has configs, requirements")],
    ),
    "no configs, no requirements": (
        "name: x\n",
        [
            (None, "no 'configs'; a requirements file has configs and requirements"),
            (None, "no 'requirements'; a requirements file has configs and requirements"),
            (1, "unknown key 'name'; a requirements file has configs, requirements"),
        ],
    ),
    "empty configs and requirements": (
        "configs: []\nrequirements: []\n",
        [
            (1, "configs: the list is empty; expected config names, paths or globs"),
            (2, "requirements: expected a list of requirements, got an empty list"),
        ],
    ),
    "configs that do not exist": (
        "configs:\n  - referense\n  - setups/*.yaml\n  - kart.yml\n  -\n"
        "requirements:\n  - {figure: critical_speed, min: 0}\n",
        [
            (
                2,
                "configs: 'referense': no such file in DIR, and no shipped config is called "
                "that; did you mean 'reference'? (shipped: formula-clutch, formula-viscous, "
                "lot-kart-2016, narrow-rear, oversteer, reference, seat-forward)",
            ),
            (3, "configs: 'setups/*.yaml' matches no file in DIR"),
            (4, "configs: 'kart.yml': no such file in DIR"),
            (5, "configs: no value given"),
        ],
    ),
    "requirements not a list": (
        "configs: [reference]\nrequirements: {figure: stable}\n",
        [(2, "requirements: expected a list of requirements, got no list")],
    ),
    "a requirement that is not a mapping": (
        "configs: [reference]\nrequirements:\n  - critical_speed\n",
        [
            (
                3,
                "requirement 1: expected a mapping of fields (name, figure, model, manoeuvre, "
                "speed, radius, steer_angle, lateral_acceleration, min, max, equals, log, lap)",
            )
        ],
    ),
    "fields": (
        "configs: [reference]\nrequirements:\n"
        "  - figure: critical_speed\n    mni: 3\n    min: 1\n"
        "  - min: 1\n"
        "  - figure: critcal_speed\n    min: 1\n"
        "  - figure: critical_speed\n    model: al\n    min: 1\n"
        "  - figure: understeer_gradient\n    manoeuvre: skidpad\n    min: 1\n",
        [
            (
                4,
                "requirement 1: unknown field 'mni' (did you mean 'min'?); a requirement has "
                "name, figure, model, manoeuvre, speed, radius, steer_angle, "
                "lateral_acceleration, min, max, equals, log, lap",
            ),
            (6, "requirement 2: no 'figure'; expected one of FIGURES"),
            (
                7,
                "requirement 3: unknown figure 'critcal_speed' (did you mean "
                "'critical_speed'?); expected one of FIGURES",
            ),
            (10, "requirement 4 (critical_speed): model 'al': expected kart, ordinary, both"),
            (
                13,
                "requirement 5 (understeer_gradient): unknown manoeuvre 'skidpad'; expected "
                "one of 'constant-speed', 'constant-radius', 'constant-steer'",
            ),
        ],
    ),
    "operating values": (
        "configs: [reference]\nrequirements:\n"
        "  - figure: understeer_gradient\n    min: 1\n"
        "  - figure: critical_speed\n    speed: 15\n    min: 1\n"
        "  - figure: intercept\n    manoeuvre: constant-steer\n    radius: 20\n    min: 0\n"
        "  - figure: stable\n    speed: 15 kg\n    equals: true\n"
        "  - figure: stable\n    speed: -5,5\n    equals: true\n"
        "  - figure: stable\n    speed: []\n    equals: true\n"
        "  - figure: intercept\n    manoeuvre: constant-steer\n    steer_angle: -1 deg\n"
        "    min: -1\n",
        [
            (
                3,
                "requirement 1 (understeer_gradient): understeer_gradient at constant-speed "
                "needs 'speed' (a value, list or range)",
            ),
            (6, "requirement 2 (critical_speed): critical_speed does not depend on speed"),
            (
                8,
                "requirement 3 (intercept): intercept at constant-steer needs 'steer_angle' "
                "(a value, list or range)",
            ),
            (
                10,
                "requirement 3 (intercept): intercept at constant-steer does not depend on "
                "radius; it takes steer_angle",
            ),
            (
                13,
                "requirement 4 (stable): speed: 'kg' is a unit of mass, not of speed; "
                "expected a speed (m/s, km/h, mph; a bare number is m/s)",
            ),
            (16, "requirement 5 (stable): speed '-5,5': every value must be greater than zero"),
            (19, "requirement 6 (stable): speed: the list is empty"),
        ],
    ),
    "conditions": (
        "configs: [reference]\nrequirements:\n"
        "  - figure: critical_speed\n"
        "  - figure: critical_speed\n    min: 1\n    equals: 2\n"
        "  - figure: critical_speed\n    min: 140 knots\n    max: 3 deg\n"
        "  - figure: critical_speed\n    min: 50\n    max: 40\n"
        "  - figure: stable\n    speed: 15\n    min: 1\n"
        "  - figure: stable\n    speed: 15\n    equals: 'true'\n"
        "  - figure: critical_speed\n    equals: true\n"
        "  - figure: critical_speed\n    max:\n",
        [
            (3, "requirement 1 (critical_speed): no condition; give min, max or equals"),
            (6, "requirement 2 (critical_speed): equals cannot go with min or max"),
            (
                8,
                "requirement 3 (critical_speed): min: 'knots' is not a unit of critical_speed; "
                "expected critical_speed in m/s (a bare number), km/h or mph, or any length "
                "unit over any time unit",
            ),
            (
                9,
                "requirement 3 (critical_speed): max: 'deg' is not a unit of critical_speed; "
                "expected critical_speed in m/s (a bare number), km/h or mph, or any length "
                "unit over any time unit",
            ),
            (12, "requirement 4 (critical_speed): max is below min; nothing could pass"),
            (
                15,
                "requirement 5 (stable): stable is true or false; give equals: true or "
                "equals: false, not min",
            ),
            (18, "requirement 6 (stable): equals: expected true or false"),
            (
                20,
                "requirement 7 (critical_speed): equals: critical_speed is a number, not true "
                "or false",
            ),
            (22, "requirement 8 (critical_speed): max: no value given"),
        ],
    ),
    "values beside an unknown manoeuvre or figure": (
        "configs: [reference]\nrequirements:\n"
        "  - figure: understeer_gradient\n    manoeuvre: constant-sped\n"
        "    speed: 15:25:0 km/h\n    min: 0.1 kg\n"
        "  - figure: nope\n    speed: -3\n    min: 1\n",
        [
            (
                4,
                "requirement 1 (understeer_gradient): unknown manoeuvre 'constant-sped'; "
                "expected one of 'constant-speed', 'constant-radius', 'constant-steer'",
            ),
            (
                5,
                "requirement 1 (understeer_gradient): speed '15:25:0 km/h': the step must not "
                "be zero",
            ),
            (
                6,
                "requirement 1 (understeer_gradient): min: 'kg' is not a unit of "
                "understeer_gradient; expected understeer_gradient in rad/(m/s²) (a bare number) "
                "or deg/g, or any angle unit over any acceleration unit",
            ),
            (7, "requirement 2: unknown figure 'nope'; expected one of FIGURES"),
            (8, "requirement 2: speed '-3': every value must be greater than zero"),
        ],
    ),
    "names alike": (
        "configs: [reference]\nrequirements:\n"
        "  - {figure: critical_speed, min: 1}\n"
        "  - {name: fast, figure: critical_speed, min: 2}\n"
        "  - {figure: critical_speed, min: 1}\n"
        "  - {name: fast, figure: critical_speed, min: 3}\n",
        [
            (
                5,
                "requirement 3: named 'critical_speed ≥ 1 m/s' like requirement 1 (line 3); "
                "names must differ",
            ),
            (6, "requirement 4: named 'fast' like requirement 2 (line 4); names must differ"),
        ],
    ),
    "repeated keys and tags": (
        "configs: [reference]\nrequirements:\n"
        "  - figure: critical_speed\n    min: 1\n    min: 2\n"
        "  - !!python/object:os.system {figure: stable}\n"
        "  - figure: !custom critical_speed\n    min: 1\n",
        [
            (5, "key 'min' appears twice"),
            (6, "YAML tag !!python/object:os.system is refused; requirements files are plain YAML"),
            (7, "YAML tag !custom is refused; requirements files are plain YAML"),
        ],
    ),
    "empty file": ("# nothing\n", [(None, "file is empty; expected 'configs' and 'requirements'")]),
    "a list": (
        "- figure: stable\n",
        [(1, "top level is a list; expected 'configs' and 'requirements'")],
    ),
}


@pytest.mark.parametrize("case", list(BAD))
def test_every_problem_of_a_file_on_its_line(tmp_path, case) -> None:
    from kartcli.analysis.figures import FIGURES, LAP_FIGURES

    text, expected = BAD[case]
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    directory = "the current directory" if path.parent == Path() else f"'{tmp_path}'"
    # the first ten figures, and where the rest are: a line stays readable
    known = len(FIGURES) + len(LAP_FIGURES)  # and those of a logged lap
    listed = f"{', '.join(list(FIGURES)[:10])}, … ({known} in all); see `kartcli figures`"
    wanted = [
        (line, m.replace("DIR", directory).replace("FIGURES", listed)) for line, m in expected
    ]
    assert problems(str(path)) == wanted


def test_the_cli_prints_every_problem_and_computes_nothing(cli, tmp_path) -> None:
    text, expected = BAD["conditions"]
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    junit = tmp_path / "report.xml"
    run = cli("check", str(path), "--junit", str(junit))
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr.splitlines() == [
        f"kartcli: error: {path}:{line}: {message}" for line, message in expected
    ]
    # the report holds the problems, and only them: an error each, with its line
    root = ET.parse(junit).getroot()
    assert (root.get("tests"), root.get("errors"), root.get("failures")) == (
        str(len(expected)),
        str(len(expected)),
        "0",
    )
    assert [str(e.text) for e in root.iter("error")] == [
        f"{path}:{line}: {message}\n" for line, message in expected
    ]


@pytest.mark.parametrize(
    ("content", "says"),
    [
        (
            "configs: [reference\n",
            "spec.yaml:2:1: YAML syntax error: did not find expected ',' or ']'",
        ),
        (
            b"configs: \xff\n",
            "spec.yaml: not a UTF-8 text file (byte 9); expected a YAML requirements file",
        ),
        ("x" * 1_000_001, "spec.yaml: file is 1,000,001 bytes; a requirements file is at most"),
        (None, "spec.yaml: no such file; expected a YAML requirements file"),
    ],
    ids=["syntax", "not utf-8", "too big", "missing"],
)
def test_files_that_are_not_yaml_requirements(cli, tmp_path, monkeypatch, content, says) -> None:
    monkeypatch.chdir(tmp_path)
    if isinstance(content, bytes):
        Path("spec.yaml").write_bytes(content)
    elif content is not None:
        Path("spec.yaml").write_text(content)
    run = cli("check", "spec.yaml")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr.startswith(f"kartcli: error: {says}")
    assert len(run.stderr.splitlines()) == 1


def test_a_directory_is_not_a_requirements_file(tmp_path) -> None:
    with pytest.raises(InputError, match="is not a file; expected a YAML requirements file"):
        read_spec(str(tmp_path))


def test_aliases_are_read_and_checked_once(tmp_path) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(
        "configs: &karts [reference, oversteer]\nrequirements:\n"
        "  - {figure: stable, speed: &speeds 5:30:5, equals: true}\n"
        "  - {figure: damping_ratio, speed: *speeds, min: 0.5}\n"
    )
    first, second = read_spec(str(path)).requirements
    np.testing.assert_array_equal(first.operating["speed"], second.operating["speed"])


def test_more_operating_points_than_a_run_allows(tmp_path) -> None:
    path = spec(
        tmp_path, "  - figure: stable\n    speed: 0.000001:100:0.000001\n    equals: true\n"
    )
    ((line, message),) = problems(path)
    assert line == 4
    assert message == (
        "requirement 1 (stable): speed '0.000001:100:0.000001': more than 50,000,000 points; "
        "at most 50,000,000 allowed (use a coarser step)"
    )


def test_the_shipped_file_reads_as_its_comments_say() -> None:
    path = SHIPPED_DIR / "requirements.yaml"
    damping = read_spec(str(path)).requirements[4]
    assert damping.figure == "damping_ratio"
    np.testing.assert_array_equal(damping.operating["speed"], [5.0, 10, 15, 20, 25, 30])
    assert "base-60 integer 19805" in path.read_text()
    assert yaml.safe_load(path.read_text())["requirements"][4]["speed"] == 19805
