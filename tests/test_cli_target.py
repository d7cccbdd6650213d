"""`kartcli target`: every root in range, each fed back through --set giving the target to
1e-10, by the closed form and by the bracketing search alike; systems of two; errors."""

from __future__ import annotations

import json
import math

import pytest

from kartcli import dynamics
from kartcli.analysis import target as target_search
from kartcli.inputs.karts import load_kart
from tests.conftest import number, read_csv

#: (config, options) of one figure with one key: every form of docs/model.md, and the
#: ways of placing G.
CASES = {
    "neutral steer by weight split": (
        "reference",
        "--figure neutral_steer_speed --value 90km/h --adjust rear_weight_fraction",
    ),
    "K at 15 m/s by rear track": (
        "reference",
        "--figure understeer_gradient --speed 15 --value 0.5deg/g --adjust rear_track",
    ),
    "critical speed by wheelbase (two roots)": (
        "oversteer",
        "--figure critical_speed --value 150km/h --adjust wheelbase",
    ),
    "critical speed by C2": (
        "oversteer",
        "--figure critical_speed --value 120km/h --adjust rear_cornering_stiffness",
    ),
    "damping by weight split (degree 4)": (
        "oversteer",
        "--figure damping_ratio --speed 20 --value 1.2 --adjust rear_weight_fraction",
    ),
    "characteristic speed by C1": (
        "reference",
        "--figure characteristic_speed --value 300km/h --adjust front_cornering_stiffness",
    ),
    "yaw-rate gain by rear track": (
        "reference",
        "--figure yaw_rate_gain --speed 20 --value 8 --adjust rear_track",
    ),
    "constant-steer K by mass": (
        "reference",
        "--figure understeer_gradient_constant_steer --value 0.03deg/g --adjust mass",
    ),
    "intercept by Cx2": (
        "reference",
        "-m constant-radius --figure intercept --radius 20 --value 1deg "
        "--adjust rear_slip_stiffness",
    ),
    "natural frequency by inertia": (
        "oversteer",
        "--figure natural_frequency --speed 20 --value 4Hz --adjust yaw_inertia",
    ),
    "KR by wheelbase, G held from the rear axle": (
        "reference",
        "--figure locked_axle_coefficient --value 400mm --adjust wheelbase",
    ),
    "K0 by the distance of G from the front axle": (
        "oversteer",
        "--figure understeer_gradient_ordinary --value 0.1deg/g --adjust cg_to_front_axle",
    ),
    "neutral steer by mass": (
        "oversteer",
        "--figure neutral_steer_speed --value 60km/h --adjust mass",
    ),
    "trace by C2": (
        "reference",
        "--figure trace --speed 10 --value -150 --adjust rear_cornering_stiffness",
    ),
    "determinant by C1": (
        "oversteer",
        "--figure determinant --speed 30 --value 100 --adjust front_cornering_stiffness",
    ),
    "a_y gain by cg_to_rear_axle": (
        "oversteer",
        "--figure lateral_acceleration_gain --speed 25 --value 400 --adjust cg_to_rear_axle",
    ),
}


def target(cli, config: str, options: str, *extra: str) -> list[dict[str, str]]:
    run = cli("target", config, *options.split(), *extra, "-f", "csv")
    assert run.exit_code == 0, run.stderr
    header, rows = read_csv(run.stdout)
    assert header == [
        "config",
        "solution",
        "parameter",
        "value",
        "figure",
        "target",
        "achieved",
        "change",
    ]
    return rows


def fed_back(cli, config: str, key: str, value: str, options: str) -> float:
    """The figure computed by `kartcli sweep` with the key set to the solution."""
    words = options.split()
    name = words[words.index("--figure") + 1].split("@")[0]
    manoeuvre = words[words.index("-m") + 1] if "-m" in words else "constant-speed"
    if name == "understeer_gradient_constant_steer":
        name, manoeuvre = "understeer_gradient", "constant-steer"
    if name == "understeer_gradient_ordinary":
        name, manoeuvre = "understeer_gradient", "constant-radius"
    vary = []
    for option, variable in (("--speed", "speed"), ("--radius", "radius")):
        if option in words:
            vary += ["--vary", f"{variable}={words[words.index(option) + 1]}"]
    run = cli(
        "sweep", config, "--set", f"{key}={value}", *vary, "--figures", name,
        "-m", manoeuvre, "--model", "kart", "-f", "csv",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    return float(rows[0][name])


@pytest.fixture(params=["closed form", "bracketing"])
def path(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Each case by both routes: the bracketing search when no closed form is offered."""
    if request.param == "bracketing":
        monkeypatch.setattr(target_search, "rational_form", lambda *_args: None)
    return str(request.param)


@pytest.mark.parametrize("case", list(CASES))
def test_every_root_fed_back_through_set_gives_the_target(cli, case: str, path: str) -> None:
    config, options = CASES[case]
    rows = target(cli, config, options)
    current = load_kart(config)
    for row in rows:
        wanted = number(row["target"])
        assert wanted is not None
        achieved = fed_back(cli, config, row["parameter"], row["value"], options)
        assert abs(achieved - wanted) <= 1e-10 * abs(wanted), (row, achieved)
        assert number(row["achieved"]) == pytest.approx(wanted, rel=1e-10)
        key = row["parameter"]
        given = {**current.values, **_geometry(current)}
        assert number(row["change"]) == pytest.approx(number(row["value"]) - given[key], abs=1e-12)
    # nearest the current value first
    changes = [abs(number(r["change"])) for r in rows]
    assert changes == sorted(changes)
    assert [r["solution"] for r in rows] == [str(i) for i in range(1, len(rows) + 1)]


def _geometry(config) -> dict[str, float]:
    from kartcli.inputs.karts import geometry

    return geometry(config.kart)


@pytest.mark.parametrize("case", list(CASES))
def test_closed_form_and_bracketing_find_the_same_roots(cli, monkeypatch, case: str) -> None:
    config, options = CASES[case]
    closed = [number(r["value"]) for r in target(cli, config, options)]
    monkeypatch.setattr(target_search, "rational_form", lambda *_args: None)
    bracketed = [number(r["value"]) for r in target(cli, config, options)]
    assert bracketed == pytest.approx(closed, rel=1e-9)


def test_two_roots_of_the_critical_speed_in_the_wheelbase(cli) -> None:
    """u_cr² = (C1 C2 l² + c) / (m l d) with the weight split held: a quadratic in l."""
    rows = target(cli, "oversteer", CASES["critical speed by wheelbase (two roots)"][1])
    assert [round(number(r["value"]), 4) for r in rows] == [1.7186, 0.305]
    # the same roots by the quadratic formula, by hand
    C1, C2, Cx2, t2, m, f = 32000.0, 34000.0, 24000.0, 1.2, 165.0, 0.6316
    c = (C1 + C2) * Cx2 * t2**2 / 4
    d = f * C1 - (1 - f) * C2
    u2 = (150 / 3.6) ** 2
    A, B = C1 * C2, -m * d * u2
    roots = sorted((-B + s * math.sqrt(B * B - 4 * A * c)) / (2 * A) for s in (1, -1))
    assert sorted(number(r["value"]) for r in rows) == pytest.approx(roots, rel=1e-12)


@pytest.mark.parametrize("route", ["closed form", "bracketing"])
def test_a_target_the_figure_only_touches_is_one_root(cli, monkeypatch, route: str) -> None:
    """The lowest critical speed over the wheelbase, at l* = √(c / (C1 C2)), is a double
    root: found once, by either route."""
    if route == "bracketing":
        monkeypatch.setattr(target_search, "rational_form", lambda *_args: None)
    C1, C2, Cx2, t2, m, f = 32000.0, 34000.0, 24000.0, 1.2, 165.0, 0.6316
    c = (C1 + C2) * Cx2 * t2**2 / 4
    d = f * C1 - (1 - f) * C2
    lowest = math.sqrt(2 * math.sqrt(C1 * C2 * c) / (m * d))
    rows = target(
        cli, "oversteer", f"--figure critical_speed --value {lowest!r} --adjust wheelbase"
    )
    assert len(rows) == 1
    assert number(rows[0]["value"]) == pytest.approx(math.sqrt(c / (C1 * C2)), rel=1e-6)
    assert number(rows[0]["achieved"]) == pytest.approx(lowest, rel=1e-10)


def test_within_bounds_the_search(cli) -> None:
    options = CASES["critical speed by wheelbase (two roots)"][1]
    rows = target(cli, "oversteer", options, "--within", "1000:2000mm")
    assert len(rows) == 1 and round(number(rows[0]["value"]), 4) == 1.7186


@pytest.mark.parametrize(
    ("key", "within", "searched"),
    [
        ("rear_track", "-1:1", "0:1"),  # a track is not negative
        ("rear_weight_fraction", "-0.5:1.5", "0:1"),
        ("cg_to_rear_axle", "-1:5", "0:1.045"),  # G inside the wheelbase
    ],
)
def test_within_is_clipped_to_where_the_key_makes_a_kart(
    cli, key: str, within: str, searched: str
) -> None:
    # the table's note says the range searched
    options = f"--figure critical_speed --value 33 --adjust {key}"
    run = cli("target", "oversteer", *options.split(), "--within", within)
    clipped = cli("target", "oversteer", *options.split(), "--within", searched)
    assert run.exit_code == clipped.exit_code == 0, run.stderr
    assert run.stdout == clipped.stdout and "searched: " in run.stdout


def test_a_range_where_no_value_makes_a_kart_is_refused(cli) -> None:
    run = cli("target", "oversteer", *ONE.split(), "--adjust", "rear_track", "--within=-2:-1")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: --within -2:-1: no rear_track in it makes a kart; rear_track is "
        "from 0 mm\n"
    )


def test_an_operating_value_no_figure_uses_is_refused(cli) -> None:
    # the speed written into the figure is the one it is taken at
    run = cli(
        "target", "reference", "--figure", "understeer_gradient@u=15", "--speed", "20",
        "--value", "0.5deg/g", "--adjust", "rear_track",
    )  # fmt: skip
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: --speed 20: no --figure takes it (understeer_gradient@u=15 has its "
        "own); give it once\n"
    )
    run = cli("target", "reference", *ONE.split(), "--adjust", "mass", "--radius", "20")
    assert (
        run.exit_code == 2 and run.stderr == "kartcli: error: --radius 20: no --figure needs it\n"
    )
    used = cli(
        "target", "oversteer", "--figure", "understeer_gradient@u=15", "--figure",
        "damping_ratio", "--speed", "20", "--value", "0.5deg/g", "--value", "0.9",
        "--adjust", "rear_track", "--adjust", "rear_weight_fraction", "-f", "csv",
    )  # fmt: skip
    assert used.exit_code in (0, 1), used.stderr
    assert "no --figure takes it" not in used.stderr


def test_a_figure_named_with_its_manoeuvre_is_shown_in_its_columns_unit(cli) -> None:
    options = "--figure understeer_gradient_constant_steer --value 0.03deg/g --adjust mass"
    line = next(
        t
        for t in cli("target", "reference", *options.split()).stdout.splitlines()
        if "│" in t and "mass" in t
    )
    assert "0.03 deg/g" in line


def test_the_table_shows_engineering_units(cli) -> None:
    run = cli("target", "reference", *CASES["neutral steer by weight split"][1].split())
    assert run.exit_code == 0
    assert "70.7 %" in run.stdout and "+8.981 %" in run.stdout and "90 km/h" in run.stdout
    assert "closed form (a polynomial of degree 1 in rear_weight_fraction)" in run.stdout


def test_json_rows(cli) -> None:
    run = cli(
        "target",
        "oversteer",
        *CASES["critical speed by wheelbase (two roots)"][1].split(),
        "-f",
        "json",
    )
    records = json.loads(run.stdout)
    assert [r["solution"] for r in records] == [1, 2]
    assert all(r["figure"] == "critical_speed" for r in records)
    assert [r["target"] for r in records] == pytest.approx([150 / 3.6] * 2, rel=1e-15)


def test_no_root_in_range_is_exit_1_with_what_the_range_reaches(cli) -> None:
    run = cli(
        "target",
        "oversteer",
        "--figure",
        "critical_speed",
        "--value",
        "120km/h",
        "--adjust",
        "wheelbase",
    )
    assert run.exit_code == 1 and run.stdout == ""
    (line,) = run.stderr.splitlines()
    assert line.startswith(
        "kartcli: error: no wheelbase from 300 mm to 15000 mm gives critical_speed = 120 km/h; "
        "it reaches "
    )
    # the lowest critical speed over the wheelbase by hand, and the speed at the longest one
    C1, C2, Cx2, t2, m, f = 32000.0, 34000.0, 24000.0, 1.2, 165.0, 0.6316
    c = (C1 + C2) * Cx2 * t2**2 / 4
    d = f * C1 - (1 - f) * C2
    lowest = math.sqrt(2 * math.sqrt(C1 * C2 * c) / (m * d)) * 3.6
    longest = dynamics.critical_speed(load_kart("oversteer", {"wheelbase": 15.0}).kart) * 3.6
    assert (
        f"it reaches {lowest:.4g} km/h to {longest:.4g} km/h (for wheelbase 300 mm to 15000 mm)"
        in line
    )


def test_a_figure_that_exists_nowhere_in_range(cli) -> None:
    run = cli(
        "target",
        "reference",
        "--figure",
        "neutral_steer_speed",
        "--value",
        "60km/h",
        "--adjust",
        "rear_track",
    )
    assert run.exit_code == 1
    assert run.stderr == (
        "kartcli: error: no rear_track from 300 mm to 4000 mm gives neutral_steer_speed = "
        "60 km/h: neutral_steer_speed does not exist anywhere in that range\n"
    )


def test_a_figure_reachable_in_part_of_the_range_only(cli) -> None:
    run = cli(
        "target",
        "reference",
        "--figure",
        "neutral_steer_speed",
        "--value",
        "5km/h",
        "--adjust",
        "rear_weight_fraction",
    )
    assert run.exit_code == 1
    assert "; elsewhere neutral_steer_speed does not exist" in run.stderr
    # u* exists where a C1 > b C2, above the weight split C2 / (C1 + C2) = 62.69 %
    assert "(for rear_weight_fraction 62.7 % to 99.98 %)" in run.stderr


def test_a_figure_that_does_not_depend_on_the_key(cli) -> None:
    run = cli(
        "target",
        "oversteer",
        "--figure",
        "critical_speed",
        "--value",
        "140km/h",
        "--adjust",
        "yaw_inertia",
    )
    assert run.exit_code == 1
    assert run.stderr == (
        "kartcli: error: critical_speed does not depend on yaw_inertia: it is 131.1 km/h for "
        "every yaw_inertia from 1 kg m² to 1000000 kg m²\n"
    )


TWO = (
    "--figure neutral_steer_speed --value 90km/h --figure understeer_gradient@u=15 "
    "--value 0.5deg/g --adjust rear_track --adjust rear_weight_fraction"
)


def test_two_figures_with_two_keys_fed_back_through_set(cli) -> None:
    rows = target(cli, "oversteer", TWO)
    assert len(rows) == 2 and {r["solution"] for r in rows} == {"1"}
    sets = [f"{r['parameter']}={r['value']}" for r in rows]
    run = cli(
        "sweep", "oversteer", "--set", sets[0], "--set", sets[1], "--vary", "speed=15",
        "--figures", "neutral_steer_speed,understeer_gradient", "--model", "kart", "-f", "csv",
    )  # fmt: skip
    _, (swept,) = read_csv(run.stdout)
    assert abs(number(swept["neutral_steer_speed"]) - 25.0) <= 1e-10 * 25.0
    wanted = 0.5 * math.pi / 180 / 9.80665
    assert abs(number(swept["understeer_gradient"]) - wanted) <= 1e-10 * wanted


def test_a_singular_system_is_exit_1(cli) -> None:
    run = cli(
        "target", "oversteer", "--figure", "neutral_steer_speed", "--value", "90km/h",
        "--figure", "critical_speed", "--value", "140km/h",
        "--adjust", "mass", "--adjust", "yaw_inertia",
    )  # fmt: skip
    assert run.exit_code == 1
    assert run.stderr == (
        "kartcli: error: singular system: neither neutral_steer_speed nor critical_speed "
        "depends on yaw_inertia\n"
    )
    together = cli(
        "target", "oversteer", "--figure", "understeer_gradient_ordinary", "--value", "-0.5deg/g",
        "--figure", "understeer_gradient@u=15", "-m", "constant-radius", "--value", "-0.5deg/g",
        "--adjust", "mass", "--adjust", "rear_weight_fraction",
    )  # fmt: skip
    assert together.exit_code == 2  # the same figure twice


def test_figures_that_move_together_are_singular(cli) -> None:
    """K0 and the characteristic-speed-free K0·l/l: K0 and KR·0 … use K0 and the constant-
    radius intercept, which depends on neither mass nor the weight split."""
    run = cli(
        "target", "reference", "--figure", "understeer_gradient_ordinary", "--value", "0.1deg/g",
        "--figure", "intercept@R=20", "-m", "constant-radius", "--value", "1deg",
        "--adjust", "mass", "--adjust", "rear_weight_fraction",
    )  # fmt: skip
    assert run.exit_code == 1
    assert (
        "singular system: intercept@R=20 depends on none of mass and rear_weight_fraction"
        in run.stderr
    )


def test_two_targets_no_values_reach(cli) -> None:
    run = cli(
        "target", "oversteer", "--figure", "neutral_steer_speed", "--value", "120km/h",
        "--figure", "critical_speed", "--value", "100km/h",
        "--adjust", "rear_track", "--adjust", "rear_weight_fraction",
    )  # fmt: skip
    # u_cr² = u_cr,c² + u*²: the critical speed is always above the neutral-steer speed
    assert run.exit_code == 1
    assert run.stderr.startswith(
        "kartcli: error: no rear_track and rear_weight_fraction within their ranges give "
        "neutral_steer_speed = 120 km/h, critical_speed = 100 km/h; the closest found: "
    )


ONE = "--figure critical_speed --value 30"
BAD = [
    (ONE, 2, "target needs --figure NAME, --value V and --adjust KEY"),
    (f"{ONE} --value 40 --adjust mass", 2, "give as many --figure as --value and --adjust"),
    (
        "--figure critical_sped --value 30 --adjust mass",
        2,
        "--figure critical_sped: unknown figure (did you mean 'critical_speed'?)",
    ),
    ("--figure stable --value 1 --adjust mass", 2, "--figure stable: is yes or no"),
    (
        "--figure understeer_gradient --value 1deg/g --adjust mass",
        1,
        "--figure understeer_gradient: needs speed for --manoeuvre constant-speed; give --speed",
    ),
    (
        "--figure critical_speed --value 30mm --adjust mass",
        2,
        "--value 30mm: 'mm' is not a unit of critical_speed; expected critical_speed in m/s "
        "(a bare number), km/h or mph, or any length unit over any time unit",
    ),
    (
        "--figure critical_speed --value fast --adjust mass",
        2,
        "--value fast: expected critical_speed in m/s (a bare number), km/h or mph, or "
        "any length unit over any time unit, got 'fast'",
    ),
    (f"{ONE} --adjust cg_height", 2, "--adjust cg_height: the model does not use it"),
    (f"{ONE} --adjust mas", 2, "--adjust mas: not a numeric key (did you mean 'mass'?)"),
    (f"{ONE} --adjust mass --within 200:100", 2, "--within 200:100: LO must be below HI"),
    (f"{ONE} --adjust mass --within 100", 2, "--within 100: expected LO:HI"),
    (
        f"{ONE} --adjust mass --within 1:2m",
        2,
        "--within 1:2m (mass): 'm' is a unit of length, not of mass",
    ),
    (
        f"{ONE} --figure neutral_steer_speed --value 20 --adjust rear_weight_fraction "
        "--adjust cg_to_rear_axle",
        2,
        "--adjust: rear_weight_fraction and cg_to_rear_axle both place G",
    ),
    (
        f"{ONE} --figure critical_speed --value 20 --adjust mass --adjust rear_track",
        2,
        "--figure: a figure is given twice",
    ),
]


@pytest.mark.parametrize(
    ("written", "si"),
    [
        ("41666mm/s", 41.666),  # any length over any time, as check's requirements take
        ("0.01rad/g", 0.01 / 9.80665),
        ("150 kph", 150 / 3.6),
    ],
)
def test_a_value_takes_every_unit_a_requirement_takes(cli, written: str, si: float) -> None:
    figure = "understeer_gradient --speed 15" if "rad" in written else "critical_speed"
    adjust = "rear_track" if "rad" in written else "wheelbase"
    options = f"--figure {figure} --adjust {adjust} --value"
    rows, bare = (
        target(cli, "reference", options, written),
        target(cli, "reference", options, repr(si)),
    )
    assert [float(r["target"]) for r in rows] == pytest.approx([si] * len(bare), rel=1e-15)
    values = [float(r["value"]) for r in bare]
    assert [float(r["value"]) for r in rows] == pytest.approx(values, rel=1e-12)


@pytest.mark.parametrize(("args", "status", "message"), BAD)
def test_bad_input_is_one_line(cli, args: str, status: int, message: str) -> None:
    run = cli("target", "oversteer", *args.split())
    assert run.exit_code == status, run.stderr
    assert run.stdout == ""
    (line,) = run.stderr.splitlines()
    assert line.startswith("kartcli: error: ") and message in line, line


def test_steady_figures_at_a_solution_beyond_its_critical_speed_are_warned_of(cli) -> None:
    """K at 120 km/h made −0.6 deg/g by the rear track: K(U) = K0 (1 − u*²/U²) and
    u_cr² = u_cr,c² + u*², so below K0 (u_cr,c / U)² = −0.53 deg/g the critical speed is
    below U, and that K describes turns no kart can hold."""
    run = cli(
        "target",
        "oversteer",
        "--figure",
        "understeer_gradient",
        "--speed",
        "120km/h",
        "--value",
        "-0.6deg/g",
        "--adjust",
        "rear_track",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    kart = load_kart("oversteer", {"rear_track": rows[0]["value"]}).kart
    assert dynamics.critical_speed(kart) < 120 / 3.6
    assert (
        "kartcli: warning: oversteer (solution 1): points at or above the critical speed"
        in run.stderr
    )


def test_a_kart_whose_stiffnesses_come_from_tyre_blocks(cli) -> None:
    """The blocks' stiffnesses move with the mass (their loads), which no closed form here
    knows: the bracketing search solves it, and --set mass gives the target back."""
    config = "docs/examples/club-kart-tyres.yaml"
    run = cli(
        "target", config, "--figure", "understeer_gradient_ordinary", "--value", "0.1deg/g",
        "--adjust", "mass",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    assert "bracketing" in run.stdout
    rows = target(
        cli, config, "--figure understeer_gradient_ordinary --value 0.1deg/g --adjust mass"
    )
    wanted = 0.1 * math.pi / 180 / 9.80665
    for row in rows:
        kart = load_kart(config, {"mass": row["value"]}).kart
        achieved = float(dynamics.understeer_gradient_ordinary(kart))
        assert abs(achieved - wanted) <= 1e-10 * wanted


def test_the_coefficient_of_a_viscous_coupling_for_a_gradient(cli) -> None:
    """No closed form with a differential: the scan finds the root, and the kart rebuilt with
    it gives the target."""
    run = cli(
        "target",
        "formula-viscous",
        "--figure",
        "understeer_gradient@u=20",
        "--value",
        "0.5deg/g",
        "--adjust",
        "differential_viscous_coefficient",
        "--within",
        "1:2000",
        "-f",
        "csv",
    )
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    (row,) = rows
    c = number(row["value"])
    kart = load_kart("formula-viscous", {"differential_viscous_coefficient": c}).kart
    assert dynamics.understeer_gradient(kart, "constant-speed", speed=20.0) == pytest.approx(
        math.radians(0.5) / 9.80665, rel=1e-9
    )


def test_a_figure_that_stays_at_its_target_gives_the_ends_of_the_stretch(cli) -> None:
    args = ("--figure", "yaw_rate_overshoot@u=20", "--value", "0", "--adjust", "yaw_inertia")
    run = cli("target", "reference", *args, "--within", "10:100", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    low, high = sorted(number(r["value"]) for r in rows)
    assert high == 100.0  # the stretch runs on to the end of the range
    assert run.stderr == (
        f"kartcli: warning: yaw_rate_overshoot@u=20 is 0 % for every yaw_inertia from "
        f"{low:.4g} kg m² to 100 kg m²; the solutions are its ends\n"
    )

    def overshoot(yaw_inertia: float) -> float:
        sweep = cli(
            "sweep", "reference", "--set", f"yaw_inertia={yaw_inertia!r}", "--vary", "speed=20",
            "--figures", "yaw_rate_overshoot", "--model", "kart", "-f", "csv",
        )  # fmt: skip
        return number(read_csv(sweep.stdout)[1][0]["yaw_rate_overshoot"])

    # the lower end is where the overshoot leaves 0: none there, some just below
    assert overshoot(low) == 0.0 < overshoot(low * (1 - 1e-9))


def test_a_point_a_clutch_needs_is_asked_for_naming_the_config(cli) -> None:
    args = ("--value", "0.1deg/g", "--adjust", "differential_preload")
    run = cli("target", "formula-clutch", "--figure", "understeer_gradient@u=20", *args)
    assert (run.exit_code, run.stdout) == (2, "")
    assert run.stderr == (
        "kartcli: error: formula-clutch: the understeer gradient of constant-speed with a "
        "clutch differential needs lateral_acceleration or radius; write it into the "
        "figure's name in --figure (@ay=VALUE or @R=VALUE)\n"
    )
    # placed, the point is searched: K is K0 while the clutch slips and the locked K once
    # the preload holds it, so 0.1 deg/g (below K0) is out of reach
    placed = cli("target", "formula-clutch", "--figure", "understeer_gradient@u=20@ay=3", *args)
    assert placed.exit_code == 1
    assert placed.stderr.startswith(
        "kartcli: error: no differential_preload from 1 N m to 20000 N m gives "
        "understeer_gradient@u=20@ay=3 = 0.1 deg/g; it reaches 0.1592 deg/g"
    )
