"""The catalogue of bad input: every case exits with its documented status, prints
nothing on stdout, one line on stderr naming where the problem is and what was
expected, and never a traceback."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from kartcli.inputs.karts import KEYS
from tests.conftest import kart_yaml


@dataclass(frozen=True)
class Case:
    content: str | bytes | Callable[[Path], None] | None
    args: tuple[str, ...]
    status: int
    says: tuple[str, ...]


def case(
    content: str | bytes | Callable[[Path], None] | None,
    *args: str,
    status: int = 2,
    says: tuple[str, ...] | str = (),
) -> Case:
    return Case(
        content,
        args or ("critical-speed", "{kart}"),
        status,
        (says,) if isinstance(says, str) else says,
    )


def _big(path: Path) -> None:
    path.write_text(kart_yaml() + "# " + "x" * 10_000_000 + "\n")


def _nested(path: Path) -> None:
    path.write_text(kart_yaml() + "front_track: " + "[" * 50_000 + "]" * 50_000 + "\n")


BILLION_LAUGHS = kart_yaml() + "".join(
    [
        f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]\n" if i else "l0: &l0 [lol]\n"
        for i in range(9)
    ]
)

CASES: dict[str, Case] = {
    # the file itself
    "missing file": case(None, "critical-speed", "{dir}/nope.yaml", says="nope.yaml: no such file"),
    "unknown shipped name": case(
        None,
        "critical-speed",
        "refrence",
        says="refrence: no such file, and no shipped config is called that; did you mean "
        "'reference'? (shipped: "
        "formula-clutch, formula-viscous, lot-kart-2016, narrow-rear, oversteer, reference, "
        "seat-forward)",
    ),
    "directory": case(None, "critical-speed", "{dir}", says="is a directory"),
    "empty file": case("", says="kart.yaml: file is empty; expected a mapping"),
    "only comments": case("# nothing\n", says="file is empty"),
    "binary garbage": case(bytes(range(256)) * 4, says="kart.yaml: not a UTF-8 text file"),
    "control characters": case(
        "mass: \x07165\n", says="kart.yaml:1:7: YAML syntax error: character #x0007 is not allowed"
    ),
    "syntax error": case(
        kart_yaml() + "mass: [165\n",
        says="kart.yaml:10:1: YAML syntax error: did not find expected ',' or ']'",
    ),
    "bad indentation": case("mass: 165\n  wheelbase: 1\n", says="kart.yaml:2:12: YAML syntax"),
    "top-level list": case(
        "- mass: 165\n",
        says="kart.yaml: top level is a list; expected a mapping of kart parameters",
    ),
    "top-level scalar": case("165\n", says="top level is a single value"),
    "10 MB file": case(_big, says="a kart file is at most 1,000,000 bytes"),
    "deep nesting": case(_nested, says="kart.yaml"),
    "billion laughs": case(
        BILLION_LAUGHS,
        says="kart.yaml: unknown keys 'l0', 'l1', 'l2', 'l3', 'l4', 'l5', 'l6', 'l7', 'l8'",
    ),
    "python object tag": case(
        kart_yaml() + "name: !!python/object/apply:os.system [ls]\n",
        says="kart.yaml:9:7: YAML tag !!python/object/apply:os.system is "
        "refused; kart files are plain YAML (safe loader)",
    ),
    "python name tag": case("mass: !!python/name:os.system\n", says="is refused"),
    "duplicate key": case(
        kart_yaml() + "mass: 170 kg\n", says="kart.yaml:9: key 'mass' appears twice"
    ),
    # keys
    "unknown key": case(
        kart_yaml() + "rear_trak: 1.2\n",
        says="kart.yaml: unknown key 'rear_trak' (did you mean 'rear_track'?)",
    ),
    "non-string key": case(kart_yaml() + "1: 2\n", says="kart.yaml: unknown key '1'"),
    "missing several": case(
        kart_yaml(drop=("mass", "yaw_inertia")),
        says="kart.yaml: missing keys 'mass' (kart + driver, a mass (kg, g, "
        "lb; a bare number is kg)), 'yaw_inertia'",
    ),
    "two placements": case(
        kart_yaml(cg_to_front_axle="645 mm"),
        says="G must be placed by exactly one of cg_to_front_axle, "
        "cg_to_rear_axle, rear_weight_fraction; the file gives "
        "cg_to_front_axle and cg_to_rear_axle",
    ),
    "no placement": case(kart_yaml(drop=("cg_to_rear_axle",)), says="the file gives none"),
    # values
    "text for a number": case(
        kart_yaml(mass="heavy"),
        says="kart.yaml: mass: expected a mass (kg, g, lb; a bare number is kg), got 'heavy'",
    ),
    "nan": case(
        kart_yaml(mass=".nan"),
        says="kart.yaml: mass: expected a mass",
    ),
    "inf": case(kart_yaml(mass=".inf"), says="got a non-finite value"),
    "1e400": case(kart_yaml(mass="1e400"), says="got a non-finite value '1e400'"),
    "boolean": case(
        kart_yaml(mass="true"),
        says="mass: expected a mass (kg, g, lb; a bare number is kg), got a boolean (true)",
    ),
    # text under YAML 1.2's rules, which kart files are read by (a boolean in YAML 1.1)
    "yes": case(
        kart_yaml(mass="yes"),
        says="mass: expected a mass (kg, g, lb; a bare number is kg), got 'yes'",
    ),
    "date": case(
        kart_yaml(mass="2024-05-01"),
        says="mass: expected a mass (kg, g, lb; a bare number is kg), got a date",
    ),
    "list value": case(
        kart_yaml(mass="[165, 170]"),
        says="mass: expected a mass",
    ),
    "mapping value": case(kart_yaml(mass="{value: 165}"), says="got a mapping"),
    "null value": case(
        kart_yaml(mass=""),
        says="mass: expected a mass (kg, g, lb; a bare number is kg), got nothing (null)",
    ),
    "text name as a list": case(
        kart_yaml() + "name: [a, b]\n", says="kart.yaml: name: expected text, got list"
    ),
    "wrong dimension": case(
        kart_yaml(wheelbase="3 kg"),
        says="kart.yaml: wheelbase: 'kg' is a unit of mass, not of length",
    ),
    "stiffness in N": case(
        kart_yaml(front_cornering_stiffness="25000 N"),
        says="front_cornering_stiffness: 'N' is a unit of slip stiffness or force, "
        "not of cornering stiffness",
    ),
    "unknown unit": case(
        kart_yaml(rear_track="3 furlong"),
        says="rear_track: unknown unit 'furlong'; expected a length (m, mm, cm, km, in, ft",
    ),
    "percent above 100": case(
        kart_yaml(drop=("cg_to_rear_axle",), rear_weight_fraction="120 %"),
        says="rear_weight_fraction: must lie strictly between 0 and 1",
    ),
    "percent below 0": case(
        kart_yaml(drop=("cg_to_rear_axle",), rear_weight_fraction="-5 %"),
        says="rear_weight_fraction: must lie strictly between 0 and 1",
    ),
    "percent without sign": case(
        kart_yaml(drop=("cg_to_rear_axle",), rear_weight_fraction="61.7"),
        says="got 61.7 (did you mean '61.7 %'?)",
    ),
    "negative mass": case(
        kart_yaml(mass="-165 kg"), says="kart.yaml: mass: must be greater than zero, got '-165 kg'"
    ),
    "zero mass": case(kart_yaml(mass="0"), says="mass: must be greater than zero"),
    "zero yaw inertia": case(kart_yaml(yaw_inertia="0"), says="yaw_inertia: must be greater"),
    "negative wheelbase": case(
        kart_yaml(wheelbase="-1"), says="wheelbase: must be a finite number greater than zero"
    ),
    "zero cornering stiffness": case(
        kart_yaml(front_cornering_stiffness="0 N/deg"),
        says="front_cornering_stiffness: must be greater than zero",
    ),
    "negative rear cornering": case(
        kart_yaml(rear_cornering_stiffness="-1"),
        says="rear_cornering_stiffness: must be greater than zero",
    ),
    "negative rear track": case(
        kart_yaml(rear_track="-1 mm"), says="rear_track: must not be negative"
    ),
    "negative slip stiffness": case(
        kart_yaml(rear_slip_stiffness="-1"), says="rear_slip_stiffness: must not be negative"
    ),
    "G behind the rear axle": case(
        kart_yaml(cg_to_rear_axle="1100 mm"),
        says="kart.yaml: cg_to_rear_axle: puts G outside the wheelbase",
    ),
    "G ahead of the front axle": case(
        kart_yaml(drop=("cg_to_rear_axle",), cg_to_front_axle="-0.1"),
        says="cg_to_front_axle: puts G outside the wheelbase",
    ),
    # --set
    "set without =": case(
        None,
        "critical-speed",
        "reference",
        "--set",
        "mass",
        says="--set 'mass': expected KEY=VALUE",
    ),
    "set unknown key": case(
        None, "critical-speed", "reference", "--set", "weight=1", says="--set weight: unknown key"
    ),
    "set bad value": case(
        None,
        "critical-speed",
        "reference",
        "--set",
        "mass=-5kg",
        says="--set mass: must be greater than zero, got '-5kg'",
    ),
    "set text": case(
        None,
        "critical-speed",
        "reference",
        "--set",
        "mass=lots",
        says="--set mass: expected a mass",
    ),
    "set wrong unit": case(
        None,
        "critical-speed",
        "reference",
        "--set",
        "wheelbase=3kg",
        says="--set wheelbase: 'kg' is a unit of mass",
    ),
    # speed, radius, steer and format options
    "zero speed": case(
        None,
        "stability",
        "reference",
        "--speed",
        "0",
        says="--speed '0': every value must be greater than zero",
    ),
    "speed range backwards": case(
        None, "stability", "reference", "--speed", "10:1:1", says="goes away from STOP"
    ),
    "speed range of two parts": case(
        None, "stability", "reference", "--speed", "1:10", says="a range is START:STOP:STEP"
    ),
    "empty list item": case(None, "stability", "reference", "--speed", "5,,10", says="empty value"),
    "huge range": case(
        None, "stability", "reference", "--speed", "1:1e9:1", says="at most 50,000,000 allowed"
    ),
    "steer in kg": case(
        None,
        "understeer",
        "reference",
        "-m",
        "constant-steer",
        "--steer",
        "2kg",
        says="--steer: 'kg' is a unit of mass",
    ),
    "negative radius": case(
        None,
        "understeer",
        "reference",
        "-m",
        "constant-radius",
        "--radius",
        "-3",
        says="every value must be greater than zero",
    ),
    "unknown format": case(
        None,
        "critical-speed",
        "reference",
        "--format",
        "xml",
        says="Invalid value for '--format' / '-f'",
    ),
    "unknown option": case(
        None, "critical-speed", "reference", "--sped", "1", says="No such option: --sped"
    ),
    "unknown command": case(None, "critical", "reference", says="No such command 'critical'"),
    "no config": case(None, "critical-speed", says="Missing argument 'CONFIG...'"),
    # output paths
    "missing output directory": case(
        None,
        "critical-speed",
        "reference",
        "-o",
        "{dir}/no/such/dir/out.csv",
        says="directory '{dir}/no/such/dir' does not exist",
    ),
    "output is a directory": case(
        None,
        "critical-speed",
        "reference",
        "-o",
        "{dir}",
        says="is a directory; expected a file name",
    ),
    # differentials
    "misspelt differential": case(
        kart_yaml(differential="visous"),
        says="kart.yaml: differential: expected one of locked, open, viscous, clutch, got "
        "'visous' (did you mean 'viscous'?)",
    ),
    "viscous without its coefficient": case(
        kart_yaml(differential="viscous", rolling_radius="139 mm"),
        says="missing key 'differential_viscous_coefficient' (torque per wheel-speed difference "
        "of a viscous coupling (c), a viscous coefficient (N m s/rad, N m/(rad/s), N m/rpm; a "
        "bare number is N m s/rad); needed for differential: viscous)",
    ),
    "clutch without a rolling radius": case(
        kart_yaml(("rolling_radius",), differential="clutch", differential_preload="80 N m"),
        says="missing key 'rolling_radius' (rear tyre rolling radius (R0), a length",
    ),
    "negative preload": case(
        kart_yaml(differential="clutch", differential_preload="-80 N m", rolling_radius="139 mm"),
        says="kart.yaml: differential_preload: must not be negative, got '-80 N m'",
    ),
    "preload in the wrong unit": case(
        kart_yaml(differential="clutch", differential_preload="80 N/rad", rolling_radius="0.14"),
        says="'N/rad' is a unit of cornering stiffness, not of torque",
    ),
    "steering ratio of zero": case(
        kart_yaml(steering_ratio="0"),
        says="kart.yaml: steering_ratio: must be a finite number greater than zero",
    ),
    "set an unknown differential": case(
        None,
        "critical-speed",
        "reference",
        "--set",
        "differential=spool",
        says="--set differential: expected one of locked, open, viscous, clutch, got 'spool'",
    ),
    "vary the differential": case(
        None,
        "sweep",
        "reference",
        "--vary",
        "differential=open",
        says="--vary differential: not a variable",
    ),
    "output where files cannot be made": case(
        None,
        "critical-speed",
        "reference",
        "-o",
        "/proc/kartcli.csv",
        says="-o /proc/kartcli.csv: cannot create",
    ),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input(cli, tmp_path: Path, name: str) -> None:
    bad = CASES[name]
    kart = tmp_path / "kart.yaml"
    if isinstance(bad.content, str):
        kart.write_text(bad.content)
    elif isinstance(bad.content, bytes):
        kart.write_bytes(bad.content)
    elif bad.content is not None:
        bad.content(kart)
    before = sorted(tmp_path.rglob("*"))
    args = [a.format(kart=kart, dir=tmp_path) for a in bad.args]
    run = cli(*args)
    assert run.exit_code == bad.status, run.stderr
    assert run.stdout == ""
    assert "Traceback" not in run.stderr
    assert len(run.stderr.splitlines()) == 1, run.stderr
    assert run.stderr.startswith("kartcli: error: ")
    for fragment in bad.says:
        assert fragment.format(dir=tmp_path) in run.stderr
    assert sorted(tmp_path.rglob("*")) == before  # nothing created, nothing left


@pytest.mark.parametrize("key", [k for k, spec in KEYS.items() if spec.required])
def test_every_required_key_missing_in_turn(cli, tmp_path: Path, key: str) -> None:
    kart = tmp_path / "kart.yaml"
    kart.write_text(kart_yaml(drop=(key,)))
    run = cli("critical-speed", str(kart))
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr.startswith(f"kartcli: error: {kart}: missing key '{key}' (")


def test_catalogue_is_large_enough() -> None:
    assert len(CASES) >= 40


def test_no_command_is_a_usage_error_on_stderr(cli) -> None:
    run = cli()
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == "kartcli: error: Missing command. (see 'kartcli --help')\n"


def test_help_and_version_go_to_stdout(cli) -> None:
    from kartcli import __version__

    assert cli("--version").stdout == f"kartcli {__version__}\n"
    run = cli("--help")
    assert run.exit_code == 0 and run.stderr == ""
    for command in (
        "understeer",
        "critical-speed",
        "stability",
        "sweep",
        "show",
        "compare",
        "sensitivity",
        "diagram",
    ):
        assert command in run.stdout
