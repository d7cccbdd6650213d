"""Generated kart files and arguments never produce a traceback or a non-finite number."""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from kartcli.cli.app import app
from kartcli.inputs.karts import KEYS
from tests.conftest import BASE, read_csv

# Hundreds of generated runs each: CI runs them, the quick loop (-m "not slow") does not.
pytestmark = pytest.mark.slow

UNITS = [
    "",
    " kg",
    " mm",
    " m",
    " N/rad",
    " N/deg",
    " %",
    " km/h",
    " deg",
    " kg m^2",
    " N",
    " furlong",
    "kg",
    " g",
]

scalars = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**30), 10**30),
    st.booleans(),
    st.none(),
    st.text(max_size=20),
    st.builds(lambda x, u: f"{x}{u}", st.floats(-1e6, 1e6), st.sampled_from(UNITS)),
    st.dates(),
)
values = st.one_of(
    scalars,
    st.lists(scalars, max_size=3),
    st.dictionaries(st.text(max_size=5), scalars, max_size=2),
)
keys = st.one_of(st.sampled_from(list(KEYS)), st.text(max_size=12))


def _check(args: list[str]) -> None:
    result = CliRunner().invoke(app, args)
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        args,
        result.exception,
    )
    assert "Traceback" not in result.stderr
    if result.exit_code == 0:
        if "json" in args:
            json.loads(result.stdout, parse_constant=_refuse)
        else:
            _, rows = read_csv(result.stdout)
            for row in rows:
                for cell in row.values():
                    assert cell.strip().lower().lstrip("+-") not in ("nan", "inf", "infinity")
    else:
        assert result.exit_code in (1, 2, 4), (args, result.exit_code, result.stderr)
        # one line per problem (a kart file reports all of them), each a whole message
        lines = result.stderr.splitlines()
        assert 1 <= len(lines) <= 8, result.stderr
        assert all(line.startswith(("kartcli: error: ", "kartcli: warning: ")) for line in lines)
        assert any(line.startswith("kartcli: error: ") for line in lines) or result.exit_code == 4
        if result.exit_code != 4:
            assert result.stdout == ""


def _refuse(constant: str) -> float:
    raise AssertionError(f"non-finite number {constant} in the output")


def _yaml(document: object) -> str:
    return yaml.safe_dump(document, allow_unicode=True)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    changes=st.dictionaries(keys, values, max_size=4),
    dropped=st.sets(st.sampled_from(list(BASE)), max_size=2),
)
def test_generated_kart_files(changes: dict[str, object], dropped: set[str]) -> None:
    document: dict[str, object] = {k: v for k, v in BASE.items() if k not in dropped}
    document.update(changes)
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / "kart.yaml"
        path.write_text(_yaml(document))
        _check(["critical-speed", str(path), "-f", "json"])
        _check(["understeer", str(path), "--speed", "12", "-f", "json"])
        _check(["stability", str(path), "--speed", "30", "-f", "csv"])


#: Numbers at the edges of double precision, and any float (NaN, ±inf and −0 included).
EDGES = [0.0, -0.0, 5e-324, 1e-320, 2.2250738585072014e-308, 1e-160, 1e154, 1e308, 1.8e308]
numbers = st.one_of(st.sampled_from(EDGES), st.floats(allow_nan=True, allow_infinity=True))
SPEC_UNITS = ["", "km/h", " m/s", "mph", " m", "mm", "deg", " rad", "g", " kg", "%"]
#: What a user might type for a value option: any short text, one to three numbers, or a
#: range of at most five steps (so that no run evaluates millions of points).
specs = st.one_of(
    st.text(max_size=20),
    st.builds(
        lambda xs, unit: ",".join(repr(x) for x in xs) + unit,
        st.lists(numbers, min_size=1, max_size=3),
        st.sampled_from(SPEC_UNITS),
    ),
    st.builds(
        lambda start, step, count, unit: f"{start!r}:{start + count * step!r}:{step!r}{unit}",
        numbers,
        numbers,
        st.integers(0, 5),
        st.sampled_from(SPEC_UNITS),
    ),
)

#: Every command that takes --speed, --radius or --steer, set up so that the option applies,
#: with the option each is given SPEC for.
SPEC_TARGETS = [
    (["understeer", "reference"], "--speed"),
    (["understeer", "reference", "-m", "constant-radius"], "--radius"),
    (["understeer", "reference", "-m", "constant-steer"], "--steer"),
    (["understeer", "formula-clutch", "--lateral-acceleration", "0.3g"], "--speed"),
    (["turn", "reference", "--radius", "20"], "--speed"),
    (["turn", "reference", "--speed", "12"], "--radius"),
    (["turn", "reference", "--speed", "12"], "--steer"),
    (["stability", "oversteer"], "--speed"),
    (["step-steer", "reference", "oversteer"], "--speed"),
    (["step-steer", "reference", "--speed", "15"], "--steer"),
    (["frequency-response", "oversteer"], "--speed"),
    (["frequency-response", "reference", "--history", "--frequency", "0.5,2"], "--speed"),
    (["diagram", "reference", "-f", "csv"], "--speed"),
    (["diagram", "reference", "-m", "constant-radius", "-f", "csv"], "--radius"),
    (["diagram", "reference", "-m", "constant-steer", "-f", "csv"], "--steer"),
    (["diagram", "reference", "--kind", "gradient-vs-speed", "-f", "csv"], "--speed"),
    (["compare", "reference", "oversteer"], "--speed"),
    (["compare", "reference", "oversteer"], "--radius"),
    (["sensitivity", "reference"], "--speed"),
    (
        [
            *("montecarlo", "reference", "--samples", "20", "--seed", "1"),
            *("--tolerance", "mass=±5kg", "--figures", "understeer_gradient,damping_ratio"),
        ],
        "--speed",
    ),
    (
        [
            *("target", "reference", "--figure", "understeer_gradient"),
            *("--value", "1deg/g", "--adjust", "rear_track"),
        ],
        "--speed",
    ),
    (
        [
            *("target", "reference", "-m", "constant-radius", "--figure", "intercept"),
            *("--value", "0.5deg", "--adjust", "rear_track"),
        ],
        "--radius",
    ),
    (
        [
            *("target", "reference", "-m", "constant-steer", "--figure", "intercept"),
            *("--value", "0.1deg", "--adjust", "rear_track"),
        ],
        "--steer",
    ),
]


@pytest.mark.parametrize(
    ("base", "option"), SPEC_TARGETS, ids=[f"{a[0]} {o}" for a, o in SPEC_TARGETS]
)
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=specs, fmt=st.sampled_from(["csv", "json"]))
def test_generated_value_specs(base: list[str], option: str, spec: str, fmt: str) -> None:
    """Any --speed, --radius or --steer gives rows of finite numbers and missing values, or
    one error line: never a traceback, never NaN or inf."""
    format_given = "-f" in base
    _check([*base, f"{option}={spec}", *([] if format_given else ["-f", fmt])])


@settings(max_examples=300, deadline=None)
@given(st.sampled_from([*KEYS, "speed", "bogus"]), st.text(max_size=16))
def test_generated_set_values(key: str, value: str) -> None:
    _check(["critical-speed", "oversteer", "--set", f"{key}={value}", "-f", "json"])


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(
        [
            "speed",
            "radius",
            "steer_angle",
            "mass",
            "rear_weight_fraction",
            "wheelbase",
            "cg_to_rear_axle",
            "rear_track",
        ]
    ),
    st.one_of(
        st.text(max_size=16),
        st.builds(
            lambda a, b, c: f"{a}:{b}:{c}", st.floats(-50, 50), st.floats(-50, 50), st.floats(-5, 5)
        ),
    ),
    st.sampled_from(["csv", "json"]),
)
def test_generated_vary_specs(name: str, spec: str, fmt: str) -> None:
    _check(
        [
            "sweep",
            "oversteer",
            "--vary",
            f"{name}={spec}",
            "--vary",
            "speed=10,40",
            "--max-points",
            "100000",
            "-f",
            fmt,
        ]
    )


def test_non_finite_check_catches_nan() -> None:
    """The oracle itself: a NaN in JSON output would fail the fuzz checks above."""
    try:
        json.loads("[NaN]", parse_constant=_refuse)
    except AssertionError:
        return
    raise AssertionError("NaN was accepted")


def test_output_never_contains_nan_for_a_vehicle_at_its_critical_speed() -> None:
    from kartcli import dynamics
    from kartcli.inputs.karts import load_kart

    u_cr = dynamics.critical_speed(load_kart("oversteer").kart)
    result = CliRunner().invoke(
        app, ["sweep", "oversteer", "--vary", f"speed={u_cr!r}", "--model", "kart", "-f", "json"]
    )
    row = json.loads(result.stdout, parse_constant=_refuse)[0]
    assert math.isclose(row["determinant"], 0.0, abs_tol=1e-9)
    assert row["stable"] is False
