"""The Python API: the command line's numbers, exactly, and clear errors."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import kartcli
from kartcli.manoeuvre import Manoeuvre

SHIPPED = [
    "reference",
    "oversteer",
    "narrow-rear",
    "seat-forward",
    "formula-viscous",
    "formula-clutch",
]


def cli_json(cli, *args: str) -> list[dict[str, object]]:
    run = cli(*args, "-f", "json")
    assert run.exit_code == 0, run.stderr
    rows: list[dict[str, object]] = json.loads(run.stdout)
    return rows


def same(api: float, cli: object) -> bool:
    """Equal to the last bit; a figure that does not exist is nan here and null there."""
    return (cli is None and math.isnan(api)) or api == cli


@pytest.mark.parametrize("name", SHIPPED)
def test_speeds_equal_the_critical_speed_command(cli, name: str) -> None:
    kart = kartcli.load(name)
    rows = {r["model"]: r for r in cli_json(cli, "critical-speed", name)}
    for model, vehicle in (("kart", kart), ("ordinary", kart.ordinary())):
        row = rows[model]
        assert same(vehicle.critical_speed(), row["critical_speed"])
        assert same(vehicle.neutral_steer_speed(), row["neutral_steer_speed"])
        assert same(vehicle.characteristic_speed(), row["characteristic_speed"])


@pytest.mark.parametrize(
    ("manoeuvre", "option", "held", "keyword"),
    [
        ("constant-speed", "--speed", [8.0, 15.0, 30.0], "speed"),
        ("constant-radius", "--radius", [10.0, 40.0], "radius"),
        ("constant-steer", "--steer", [0.02, 0.05], "steer_angle"),
    ],
)
def test_gradients_and_intercepts_equal_the_understeer_command(
    cli, manoeuvre: str, option: str, held: list[float], keyword: str
) -> None:
    kart = kartcli.load("oversteer")
    spec = ",".join(repr(v) for v in held)
    rows = cli_json(cli, "understeer", "oversteer", "-m", manoeuvre, option, spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # oversteer passes its critical speed at 30 m/s
        for row in rows:
            vehicle = kart if row["model"] == "kart" else kart.ordinary()
            value = row[keyword]
            assert isinstance(value, float)
            speed = value if keyword == "speed" else None
            assert vehicle.understeer_gradient(manoeuvre, speed=speed) == row["understeer_gradient"]
            if keyword != "speed":
                assert vehicle.intercept(manoeuvre, **{keyword: value}) == row["intercept"]


def test_stability_equals_the_stability_command(cli) -> None:
    kart = kartcli.load("oversteer")
    speeds = np.array([5.0, 20.0, 36.0, 40.0])
    rows = cli_json(cli, "stability", "oversteer", "--speed", "5,20,36,40")
    for model, vehicle in (("kart", kart), ("ordinary", kart.ordinary())):
        modes = vehicle.stability(speeds)
        mine = [r for r in rows if r["model"] == model]
        assert [r["stable"] for r in mine] == np.asarray(modes.stable).tolist()
        frequency, damping = np.asarray(modes.natural_frequency), np.asarray(modes.damping_ratio)
        for i, row in enumerate(mine):
            assert same(frequency[i], row["natural_frequency"])
            assert same(damping[i], row["damping_ratio"])
            for k in (1, 2):
                re, im = row[f"eigenvalue_{k}_re"], row[f"eigenvalue_{k}_im"]
                assert isinstance(re, float) and isinstance(im, float)
                assert modes.eigenvalues[i, k - 1] == complex(re, im)


def test_a_scalar_speed_gives_python_scalars() -> None:
    modes = kartcli.load("reference").stability(15.0)
    assert type(modes.natural_frequency) is float and type(modes.damping_ratio) is float
    assert modes.stable is True and modes.eigenvalues.shape == (2,)
    assert type(kartcli.load("reference").understeer_gradient(speed=15.0)) is float


def test_sweep_equals_the_sweep_command(cli) -> None:
    args = ["--vary", "speed=5:40:5", "--vary", "rear_track=1.1,1.3"]
    figures = ["understeer_gradient", "critical_speed", "damping_ratio", "stable"]
    rows = cli_json(cli, "sweep", "reference", "oversteer", *args, "--figures", ",".join(figures))
    with pytest.warns(kartcli.ModelWarning, match="at or above the critical speed"):
        table = kartcli.sweep(
            ["reference", "oversteer"],
            vary={"speed": "5:40:5", "rear_track": [1.1, 1.3]},
            figures=figures,
        )
    assert table.columns == list(rows[0])
    assert table.to_dicts() == rows


def test_sweep_takes_kart_objects_and_one_model() -> None:
    mine = kartcli.load("reference", rear_track="1100 mm")
    table = kartcli.sweep([mine], vary={"speed": [10.0, 20.0]}, model="kart")
    assert table["config"].to_list() == ["reference", "reference"]
    assert table["model"].to_list() == ["kart", "kart"]
    expected = [mine.understeer_gradient(speed=u) for u in (10.0, 20.0)]
    assert table["understeer_gradient"].to_list() == expected


def test_from_dict_reads_the_keys_of_a_kart_file_with_units() -> None:
    keys = {
        "mass": "165 kg",
        "yaw_inertia": 25,
        "wheelbase": "1045 mm",
        "rear_weight_fraction": "63.16 %",
        "rear_track": 1.2,
        "front_cornering_stiffness": "32 kN/rad",
        "rear_cornering_stiffness": 34000,
        "rear_slip_stiffness": "24 kN",
    }
    mine = kartcli.Kart.from_dict(keys, name="mine")
    assert mine.label == "mine" and mine.name == "mine"
    assert mine.critical_speed() == kartcli.load("oversteer").critical_speed()


def test_overrides_are_those_of_set(cli) -> None:
    narrow = kartcli.load("oversteer", rear_track="1150 mm")
    [row] = [
        r
        for r in cli_json(cli, "critical-speed", "oversteer", "--set", "rear_track=1150 mm")
        if r["model"] == "kart"
    ]
    assert narrow.critical_speed() == row["critical_speed"]
    assert narrow.parameters["rear_track"] == pytest.approx(1.15, rel=1e-15)


@pytest.mark.parametrize("spelling", ["constant_speed", "Constant-Speed", "speed", 3, None])
def test_an_unknown_manoeuvre_is_a_value_error_naming_the_spellings(spelling: object) -> None:
    kart = kartcli.load("reference")
    with pytest.raises(ValueError, match="expected one of 'constant-speed', 'constant-radius'"):
        kart.understeer_gradient(spelling, speed=10.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="unknown manoeuvre"):
        kart.intercept(spelling, radius=10.0)  # type: ignore[arg-type]


def test_the_core_accepts_the_enum_or_its_spelling_and_nothing_else() -> None:
    from kartcli import dynamics

    kart = kartcli.load("oversteer").model
    for manoeuvre in Manoeuvre:
        expected = dynamics.understeer_gradient(kart, manoeuvre, speed=15.0)
        assert dynamics.understeer_gradient(kart, manoeuvre.value, speed=15.0) == expected
    with pytest.raises(ValueError, match="unknown manoeuvre 'constant_steer'"):
        dynamics.understeer_gradient(kart, "constant_steer")
    with pytest.raises(ValueError, match="unknown manoeuvre"):
        dynamics.handling_line_intercept(kart, "radius", radius=10.0)


def test_bad_input_raises_input_error_with_the_cli_message(tmp_path) -> None:
    with pytest.raises(kartcli.InputError, match=r"^nope: no such file"):
        kartcli.load("nope")
    with pytest.raises(ValueError, match=r"^override rear_track: 'kg' is a unit of mass"):
        kartcli.load("reference", rear_track="1150 kg")
    with pytest.raises(kartcli.InputError, match=r"^override rear_trak: unknown key"):
        kartcli.load("reference", rear_trak=1.1)
    with pytest.raises(kartcli.InputError, match=r"^mine: missing keys 'mass' \(kart \+ driver"):
        kartcli.Kart.from_dict({}, name="mine")
    with pytest.raises(ValueError, match="unknown figure 'yaw'"):
        kartcli.load("reference").figure("yaw")
    with pytest.raises(ValueError, match="needs speed"):
        kartcli.load("reference").figure("damping_ratio")


@pytest.mark.parametrize("speed", [0.0, -5.0, float("nan"), float("inf"), [10.0, 0.0]])
@pytest.mark.parametrize(
    "call",
    [
        lambda k, u: k.stability(u),
        lambda k, u: k.yaw_rate_gain(u),
        lambda k, u: k.lateral_acceleration_gain(u),
        lambda k, u: k.understeer_gradient("constant-speed", u),
        lambda k, u: k.figure("damping_ratio", speed=u),
        lambda k, u: k.turn(speed=u, radius=20.0),
    ],
    ids=["stability", "yaw_rate_gain", "lateral_acceleration_gain", "gradient", "figure", "turn"],
)
def test_a_speed_that_is_not_positive_is_refused_as_on_the_command_line(call, speed) -> None:
    with pytest.raises(kartcli.InputError, match=r"^speed .*: every value must be a finite"):
        call(kartcli.load("reference"), speed)


@pytest.mark.parametrize("speed", [b"20", ["a"], {"u": 20}])
def test_a_speed_that_is_not_a_number_is_refused_in_one_line(speed) -> None:
    with pytest.raises(kartcli.InputError, match=r"^speed .*: expected a number or an array"):
        kartcli.load("reference").yaw_rate_gain(speed)


@pytest.mark.parametrize(
    ("speed", "message"),
    [
        ("fast", "speed: expected a speed (m/s, km/h, mph; a bare number is m/s), got 'fast'"),
        ("20 kg", "speed: 'kg' is a unit of mass, not of speed"),
        ("0 km/h", "speed '0 km/h': every value must be greater than zero"),
    ],
)
def test_a_speed_in_text_is_read_as_the_command_line_reads_it(speed, message) -> None:
    with pytest.raises(kartcli.InputError) as raised:
        kartcli.load("reference").yaw_rate_gain(speed)
    assert str(raised.value).startswith(message)


def test_a_long_array_of_speeds_is_named_by_its_first_bad_value() -> None:
    speeds = np.linspace(-1.0, 40.0, 2000)
    with pytest.raises(kartcli.InputError) as raised:
        kartcli.load("reference").yaw_rate_gain(speeds)
    assert str(raised.value) == "speed -1.0: every value must be a finite number greater than zero"


def test_from_dict_of_something_else_is_a_type_error() -> None:
    with pytest.raises(
        TypeError, match=r"^from_dict: expected a mapping of kart-file keys, got list"
    ):
        kartcli.Kart.from_dict([1, 2])  # type: ignore[arg-type]


def test_implausible_values_warn() -> None:
    with pytest.warns(kartcli.ModelWarning, match=r"override wheelbase: 1,045 m is outside"):
        kartcli.load("reference", wheelbase=1045)


def test_figure_reaches_the_registry() -> None:
    kart = kartcli.load("oversteer")
    assert kart.figure("stable", speed=20.0) is True
    assert kart.figure("critical_speed") == kart.critical_speed()
    assert kart.figure("intercept", "constant-radius", radius=20.0) == kart.intercept(
        "constant-radius", radius=20.0
    )


@pytest.mark.parametrize("name", ["formula-viscous", "formula-clutch", "reference"])
def test_a_turn_equals_the_turn_command(cli, name: str) -> None:
    kart = kartcli.load(name)
    rows = cli_json(cli, "turn", name, "--speed", "25", "--radius", "40,400")
    for row in (r for r in rows if r["model"] == "kart"):
        turn = kart.turn(speed=25.0, radius=float(row["radius"]))  # type: ignore[arg-type]
        for column in (
            "steer_angle",
            "sideslip",
            "locked_axle_moment",
            "axle_scrub_power",
            "inner_rear_longitudinal_force",
            "tractive_force",
        ):
            assert same(float(getattr(turn, column)), row[column]), column
    with pytest.raises(ValueError, match="placed by two of"):
        kart.turn(speed=25.0)


ORDINARY_FIGURES = ["yaw_rate_gain", "understeer_gradient", "critical_speed", "damping_ratio"]


@pytest.mark.parametrize("name", [*SHIPPED, "docs/examples/club-kart-tyres.yaml"])
def test_the_ordinary_counterpart_is_the_same_in_a_sweep_as_in_its_figures(name: str) -> None:
    # a tyre block that gives rear_slip_stiffness must not bring the locked axle back when
    # the sweep rebuilds the kart from the counterpart's keys
    kart = kartcli.load(name)
    ordinary = kart.ordinary()
    assert ordinary.model == kart.model.ordinary()
    vary = {"speed": [8.0, 15.0]}
    alone = kartcli.sweep([ordinary], vary, ORDINARY_FIGURES, model="kart")
    paired = kartcli.sweep([kart], vary, ORDINARY_FIGURES, model="ordinary")
    assert alone.drop("model").to_dicts() == paired.drop("model").to_dicts()
    for row in alone.to_dicts():
        speed = float(row["speed"])
        assert same(float(ordinary.yaw_rate_gain(speed)), row["yaw_rate_gain"])
        assert same(float(ordinary.understeer_gradient(speed=speed)), row["understeer_gradient"])
        assert same(ordinary.critical_speed(), row["critical_speed"])


@pytest.mark.parametrize(
    ("arguments", "error", "message"),
    [
        (
            {"vary": {"sped": [10.0]}},
            kartcli.InputError,
            r"^vary\['sped'\]: not a variable; expected a numeric kart-file key, a tyre "
            r"coefficient \(rear_tyre\.pDy1\) or speed, radius, steer_angle, "
            r"lateral_acceleration \(did you mean 'speed'\?\)$",
        ),
        ({"vary": {"speed": [10.0]}, "max_points": 0}, ValueError, r"^max_points=0: must be"),
        ({"vary": {"speed": "5:25:5"}, "max_points": 0}, ValueError, r"^max_points=0: must be"),
        ({"vary": {"speed": []}}, kartcli.InputError, r"^vary\['speed'\]: expected a list of one"),
        (
            {"vary": {"speed": 10.0}},
            kartcli.InputError,
            r"^vary\['speed'\]: expected a list of one",
        ),
        (
            {"vary": {"speed": [[10.0, 20.0]]}},
            kartcli.InputError,
            r"^vary\['speed'\]: expected a list of one",
        ),
        (
            {"vary": {"speed": [10.0, -1.0]}},
            kartcli.InputError,
            r"^vary\['speed'\]: every speed must be greater than zero$",
        ),
        (
            {"vary": {"speed": "5:40:5", "mass": "100:200:10"}, "max_points": 50},
            kartcli.InputError,
            r"^vary: the grid has 88 points; at most 50 allowed \(raise max_points\)$",
        ),
        (
            {"vary": {"cg_to_rear_axle": [0.4], "rear_weight_fraction": [0.6]}},
            kartcli.InputError,
            r"^vary: cg_to_rear_axle and rear_weight_fraction both place G; vary only one$",
        ),
        (
            {"vary": {"speed": [10.0]}, "figures": ["yaw"]},
            kartcli.InputError,
            r"^figures\['yaw'\]: unknown figure",
        ),
        (
            {"vary": {"speed": [10.0]}, "figures": ["intercept"], "manoeuvre": "constant-steer"},
            kartcli.NotComputableError,
            r"^figures\['intercept'\]: needs steer_angle for manoeuvre='constant-steer'; add "
            r"vary=\{'steer_angle': '...'\}, e.g. vary=\{'steer_angle': '1:3:1deg'\}$",
        ),
        ({"vary": {"mass": [-1.0]}}, kartcli.InputError, r"^vary\['mass'\]: must be greater"),
        (
            {"vary": {"speed": "5:40:5 kg"}},
            kartcli.InputError,
            r"^vary\['speed'\]",
        ),
    ],
)
def test_sweep_errors_name_the_python_arguments(arguments, error, message) -> None:
    """The library's errors speak of its own arguments, not of the command line's options
    (`--vary sped`), which `kartcli sweep` keeps (tests/test_cli_sweep.py)."""
    with pytest.raises(error, match=message):
        kartcli.sweep(["reference"], **arguments)


def test_sweep_takes_arrays_of_si_values_as_they_are() -> None:
    """Numbers are taken as SI values, without a round trip through text."""
    speeds = np.array([0.1 + 0.2, 1 / 3])  # no short decimal spelling
    table = kartcli.sweep(["reference"], {"speed": speeds}, ["yaw_rate_gain"], model="kart")
    assert table["speed"].to_list() == speeds.tolist()
    expected = kartcli.load("reference").yaw_rate_gain(speeds)
    np.testing.assert_array_equal(table["yaw_rate_gain"].to_numpy(), expected)


def test_sweep_takes_one_config_as_it_takes_a_list() -> None:
    """A path string is one config, not an iterable of one-letter names."""
    one = kartcli.sweep("reference", {"speed": [10.0]}, ["yaw_rate_gain"])
    listed = kartcli.sweep(["reference"], {"speed": [10.0]}, ["yaw_rate_gain"])
    assert one.equals(listed)
    kart = kartcli.load("reference")
    assert kartcli.sweep(kart, {"speed": [10.0]}, ["yaw_rate_gain"]).equals(listed)


def test_dir_lists_only_the_public_names() -> None:
    assert dir(kartcli) == sorted(kartcli.__all__)
    assert {"Any", "TYPE_CHECKING", "annotations"}.isdisjoint(dir(kartcli))


def test_sweep_takes_one_figure_by_its_name() -> None:
    """A figure's name is one figure, not a list of one-letter names."""
    one = kartcli.sweep("reference", {"speed": [10.0]}, "critical_speed")
    assert one.equals(kartcli.sweep("reference", {"speed": [10.0]}, ["critical_speed"]))


def test_the_nonlinear_figures_are_the_command_lines(cli) -> None:
    """Kart.limit, Kart.handling and Kart.turn(model="nonlinear") give what limit, handling
    and turn --model nonlinear write, as DataFrames (limit, handling) in SI."""
    kart = kartcli.load("lot-kart-2016")
    limit = kart.limit(np.array([40 / 3.6, 60 / 3.6]))
    assert limit.to_dicts() == cli_json(cli, "limit", "lot-kart-2016", "--speed", "40,60km/h")
    handling = kart.handling(60 / 3.6, points=4)
    assert handling.to_dicts() == cli_json(
        cli, "handling", "lot-kart-2016", "--speed", "60km/h", "--points", "4"
    )
    turn = kart.turn(speed=60 / 3.6, lateral_acceleration=np.array([5.0, 30.0]), model="nonlinear")
    (held, beyond) = cli_json(
        cli, "turn", "lot-kart-2016", "--model", "nonlinear", "--speed", "60km/h",
        "--lateral-acceleration", "5,30m/s2",
    )  # fmt: skip
    assert float(turn.steer_angle[0]) == held["steer_angle"]
    assert math.isnan(turn.steer_angle[1]) and beyond["steer_angle"] is None
    assert list(turn.status) == [0, 1]  # OK, beyond the limit


def test_the_nonlinear_model_of_a_kart_without_its_keys_is_refused() -> None:
    kart = kartcli.load("reference")
    with pytest.raises(kartcli.InputError, match=r"^reference: the nonlinear model needs"):
        kart.limit(15.0)
    with pytest.raises(ValueError, match="unknown model 'nonlinar'"):
        kart.turn(speed=15.0, radius=30.0, model="nonlinar")  # type: ignore[call-overload]
    with pytest.raises(kartcli.InputError, match="points 1: expected a whole number"):
        kartcli.load("lot-kart-2016").handling(15.0, points=1)
