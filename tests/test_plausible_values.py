"""Values far outside what any vehicle has: used as given, warned of once on stderr,
with the units that would make a bare number plausible."""

from __future__ import annotations

import pytest

from kartcli import dynamics
from kartcli.inputs.karts import KEYS, implausible, load_kart, shipped_configs
from tests.conftest import PARAMETER_SETS, kart_yaml, number, read_csv


def test_a_bare_number_in_the_wrong_unit_is_computed_and_warned_of(cli) -> None:
    run = cli("critical-speed", "reference", "--set", "wheelbase=1045", "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr == (
        "kartcli: warning: --set wheelbase: 1,045 m is outside 0.3 to 15 m; "
        "did you mean '1045 mm' or '1045 cm'?\n"
    )
    _, rows = read_csv(run.stdout)
    kart = load_kart("reference", {"wheelbase": "1045"}).kart
    assert kart.l == 1045.0
    assert number(rows[0]["critical_speed"]) == dynamics.critical_speed(kart)


def test_a_file_gets_one_line_per_value_in_file_order(cli, tmp_path) -> None:
    path = tmp_path / "drawing.yaml"
    path.write_text(
        kart_yaml(mass="165000", front_cornering_stiffness="436", rear_slip_stiffness="24 N")
    )
    run = cli("show", str(path), "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr.splitlines() == [
        f"kartcli: warning: {path}: mass: 165,000 kg is outside 20 to 60,000 kg; "
        "did you mean '165000 g'?",
        f"kartcli: warning: {path}: front_cornering_stiffness: 436 N/rad is outside "
        "1,000 to 10,000,000 N/rad; did you mean '436 kN/rad' or '436 N/deg'?",
        # a unit was given: nothing to suggest
        f"kartcli: warning: {path}: rear_slip_stiffness: 24 N is outside 1,000 to 10,000,000 N",
    ]


def test_a_ratio_is_warned_of_without_a_unit(cli) -> None:
    run = cli("show", "reference", "--set", "steering_ratio=1e9", "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr == "kartcli: warning: --set steering_ratio: 1e+09 is outside 0.5 to 40\n"


def test_the_same_file_twice_is_warned_of_once(cli, tmp_path) -> None:
    path = tmp_path / "wide.yaml"
    path.write_text(kart_yaml(rear_track="1200"))
    run = cli("critical-speed", str(path), str(path), "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr == (
        f"kartcli: warning: {path}: rear_track: 1,200 m is outside 0.3 to 4 m; "
        "did you mean '1200 mm'?\n"
    )
    assert len(read_csv(run.stdout)[1]) == 4


@pytest.mark.parametrize("key", [k for k, s in KEYS.items() if s.plausible])
def test_the_range_ends_are_plausible_and_just_beyond_is_not(key: str) -> None:
    low, high = KEYS[key].plausible or (0.0, 0.0)
    for value, warned in ((low, False), (high, False), (low * 0.99, True), (high * 1.01, True)):
        # G placed by weight fraction, so that any wheelbase builds a kart; a key that
        # places G does so itself, in a wheelbase 0.5 m longer than it
        overrides = {key: repr(value), "rear_weight_fraction": "0.4"}
        if KEYS[key].places_g:
            overrides = {key: repr(value), "wheelbase": repr(value + 0.5)}
        config = load_kart("reference", overrides)
        assert config.values[key] == value
        warnings = [w for w in implausible(config) if w.startswith(f"--set {key}: ")]
        assert bool(warnings) is warned, (key, value)


@pytest.mark.parametrize("config", shipped_configs())
def test_shipped_configs_are_plausible(config: str) -> None:
    assert implausible(load_kart(config)) == []


@pytest.mark.parametrize("name", sorted(PARAMETER_SETS))
def test_the_parameter_sets_of_the_tests_are_plausible(name: str) -> None:
    kart = PARAMETER_SETS[name]
    given = {
        "mass": kart.m,
        "yaw_inertia": kart.J,
        "wheelbase": kart.l,
        "rear_track": kart.t2,
        "front_cornering_stiffness": kart.C1,
        "rear_cornering_stiffness": kart.C2,
        "rear_slip_stiffness": kart.Cx2,
    }
    overrides = {k: repr(float(v)) for k, v in given.items()}
    config = load_kart("reference", {**overrides, "rear_weight_fraction": "0.4"})
    assert implausible(config) == []


#: Keys the model takes at exactly 0: no locked axle, no coupling, a clutch without preload.
ZERO_ALLOWED = [
    "rear_slip_stiffness",
    "rear_tyre_slip_stiffness",
    "rear_track",
    "differential_viscous_coefficient",
    "differential_preload",
]


@pytest.mark.parametrize("key", ZERO_ALLOWED)
def test_an_exact_zero_is_no_unit_mistake_and_is_not_warned_of(cli, key: str) -> None:
    # rear_slip_stiffness 0 is the README's own way to the ordinary counterpart
    run = cli("critical-speed", "reference", "--set", f"{key}=0", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    assert run.stderr == ""
    kart = load_kart("reference", {key: "0"})
    assert implausible(kart) == []
    # just above 0 is still outside the range, and warned of
    assert len(implausible(load_kart("reference", {key: "1e-3"}))) == 1


def test_every_numeric_key_has_a_plausible_range() -> None:
    """A value in the wrong unit is warned of for every key that takes a number."""
    for key, spec in KEYS.items():
        if spec.dimension is not None:
            assert spec.plausible is not None, key
            low, high = spec.plausible
            assert 0 < low < high, key


def test_a_percentage_written_as_a_fraction_is_warned_of(cli) -> None:
    """``0.58 %`` meant as 58 % is a rear weight fraction of 0.0058: no vehicle has it."""
    run = cli("show", "reference", "--set", "rear_weight_fraction=0.58 %", "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr == (
        "kartcli: warning: --set rear_weight_fraction: 0.0058 is outside 0.1 to 0.9\n"
    )
    config = load_kart("reference", {"rear_weight_fraction": "58 %"})
    assert implausible(config) == []
