"""`kartcli diagram`: the points against the closed forms, and the plots as files."""

from __future__ import annotations

import math
import sys

import pytest

from kartcli.inputs.karts import load_kart
from tests.conftest import number, read_csv

COLUMNS = [
    "config",
    "model",
    "manoeuvre",
    "held_value",
    "lateral_acceleration",
    "slip_angle_difference",
    "ackermann_angle",
    "steer_angle",
    "speed",
    "radius",
]


def _line(kart, model: str, manoeuvre: str, held: float) -> tuple[float, float]:
    """Slope K and intercept of the manoeuvre's line, from the formulas of docs/model.md."""
    l = kart.a + kart.b  # noqa: E741
    K0 = kart.m / l * (kart.b / kart.C1 - kart.a / kart.C2)
    KR = kart.Cx2 * kart.t2**2 / (4 * l) * (1 / kart.C1 + 1 / kart.C2) if model == "kart" else 0
    if manoeuvre == "constant-speed":
        return K0 + KR / held**2, 0.0
    if manoeuvre == "constant-radius":
        return K0, KR / held
    return K0 * l / (KR + l), KR * held / (KR + l)


@pytest.mark.parametrize(
    ("manoeuvre", "option", "values"),
    [
        ("constant-speed", "--speed", "8,12,16"),
        ("constant-radius", "--radius", "10,20,40"),
        ("constant-steer", "--steer", "1deg,2deg,3deg"),
    ],
)
@pytest.mark.parametrize("config", ["reference", "oversteer"])
def test_points_lie_on_the_manoeuvre_lines(cli, manoeuvre, option, values, config) -> None:
    run = cli("diagram", config, "-m", manoeuvre, option, values, "-f", "csv")
    assert run.exit_code == 0, run.stderr
    header, rows = read_csv(run.stdout)
    assert header == COLUMNS
    kart = load_kart(config).kart
    held_seen = set()
    for row in rows:
        held = number(row["held_value"])
        held_seen.add(held)
        a_y = number(row["lateral_acceleration"])
        difference = number(row["slip_angle_difference"])
        K, intercept = _line(kart, row["model"], manoeuvre, held)
        assert difference == pytest.approx(K * a_y + intercept, rel=1e-9, abs=1e-13)
        speed, steer = number(row["speed"]), number(row["steer_angle"])
        assert number(row["ackermann_angle"]) + difference == pytest.approx(
            steer, rel=1e-9, abs=1e-13
        )
        assert {"constant-speed": speed, "constant-steer": steer}.get(
            manoeuvre, number(row["radius"] or "nan")
        ) == pytest.approx(held, rel=1e-9)
        if row["radius"]:
            assert a_y == pytest.approx(speed**2 / number(row["radius"]), rel=1e-9)
    assert len(held_seen) == 3
    assert max(number(r["lateral_acceleration"]) for r in rows) == pytest.approx(0.5 * 9.80665)


def test_gradient_against_speed_points(cli) -> None:
    _, rows = read_csv(
        cli(
            "diagram", "oversteer", "--kind", "gradient-vs-speed", "--speed", "5:40:5", "-f", "csv"
        ).stdout
    )
    kart = load_kart("oversteer").kart
    K0, KR = _line(kart, "kart", "constant-radius", 1.0)
    for row in rows:
        u = number(row["speed"])
        expected = K0 + (KR if row["model"] == "kart" else 0) / u**2
        assert number(row["understeer_gradient"]) == pytest.approx(expected, rel=1e-12)
    assert len(rows) == 16


def test_gradient_against_speed_warns_past_u_cr_only_for_speeds_given(cli) -> None:
    # the default range is carried past u_cr to draw it; a --speed past it is the user's
    default = cli("diagram", "oversteer", "--kind", "gradient-vs-speed", "-f", "csv", "--strict")
    assert (default.exit_code, default.stderr) == (0, "")
    assert max(number(row["speed"]) for row in read_csv(default.stdout)[1]) > 36.5
    given = cli(
        "diagram", "oversteer", "--kind", "gradient-vs-speed", "--speed", "30,40", "-f", "csv"
    )
    assert given.exit_code == 0
    assert [line.partition(": points")[0] for line in given.stderr.splitlines()] == [
        "kartcli: warning: oversteer (kart)",
        "kartcli: warning: oversteer (ordinary)",
    ]


@pytest.mark.parametrize(
    ("suffix", "magic"), [(".png", b"\x89PNG\r\n\x1a\n"), (".svg", b"<?xml"), (".pdf", b"%PDF-")]
)
@pytest.mark.parametrize(
    "kind",
    [
        ("-m", "constant-speed"),
        ("-m", "constant-radius"),
        ("-m", "constant-steer"),
        ("--kind", "gradient-vs-speed"),
    ],
)
def test_every_kind_renders(cli, tmp_path, suffix, magic, kind) -> None:
    target = tmp_path / f"plot{suffix}"
    run = cli("diagram", "reference", "oversteer", *kind, "-o", str(target))
    assert run.exit_code == 0, run.stderr
    assert run.stdout == ""
    # K against u runs past oversteer's critical speeds by default, which the plot marks
    assert run.stderr == ""
    data = target.read_bytes()
    assert data.startswith(magic) and len(data) > 5000
    if suffix == ".svg":
        assert b"<svg" in data and b"Dal Bianco 2016 kart" in data  # the name in the legend
    assert [p.name for p in tmp_path.iterdir()] == [target.name]


def test_plot_failure_leaves_no_file(cli, tmp_path, monkeypatch) -> None:
    import matplotlib.figure

    def failing(self, *args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", failing)
    target = tmp_path / "plot.png"
    run = cli("diagram", "reference", "-o", str(target))
    assert run.exit_code == 3
    assert run.stderr == f"kartcli: error: -o {target}: writing failed: No space left on device\n"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "args",
    [
        ["diagram", "reference"],
        ["diagram", "reference", "oversteer", "--kind", "gradient-vs-speed"],
        ["step-steer", "reference"],
        ["frequency-response", "reference"],
        ["montecarlo", "reference", "--tolerance", "front_cornering_stiffness=±10%"],
    ],
    ids=["handling", "gradient-vs-speed", "step-steer", "frequency-response", "montecarlo"],
)
def test_missing_matplotlib_names_the_extra(cli, tmp_path, monkeypatch, args) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    run = cli(*args, "-o", str(tmp_path / "plot.png"))
    assert run.exit_code == 1
    assert run.stderr == (
        "kartcli: error: plotting needs matplotlib, which is not installed: "
        "pip install 'kartcli[plot]'\n"
    )
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([], "diagram needs -o FILE.png|svg|pdf for a plot, or --format csv|json"),
        (["-o", "plot.jpg"], "-o plot.jpg: a plot is written as .png, .svg, .pdf"),
        (["--radius", "10", "-f", "csv"], "--radius does not apply to --manoeuvre constant-speed"),
        (
            ["--max-lateral-acceleration", "0.5kg", "-f", "csv"],
            "--max-lateral-acceleration: 'kg' is a unit of mass",
        ),
        (
            ["--kind", "gradient-vs-speed", "--radius", "3", "-f", "csv"],
            "--kind gradient-vs-speed takes --speed only",
        ),
    ],
)
def test_bad_diagram_arguments(cli, args, message) -> None:
    run = cli("diagram", "reference", *args)
    assert run.exit_code == 2 and run.stdout == ""
    assert message in run.stderr and len(run.stderr.splitlines()) == 1


def test_beyond_the_linear_range_warns(cli) -> None:
    run = cli("diagram", "reference", "--max-lateral-acceleration", "0.8g", "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr.splitlines() == [
        "kartcli: warning: a steer angle of 11.1 deg is beyond the small-angle range of the "
        "linear model (|δ| ≤ 10 deg)",
        "kartcli: warning: lateral acceleration up to 0.8 g is beyond the linear range of the "
        "model (≤ 0.6 g)",
    ]
    assert math.isclose(
        max(number(r["lateral_acceleration"]) for r in read_csv(run.stdout)[1]), 0.8 * 9.80665
    )


def test_tight_radius_warns_of_large_slip_angles(cli) -> None:
    tight = cli("diagram", "reference", "-m", "constant-radius", "--radius", "3", "-f", "csv")
    assert tight.exit_code == 0
    assert (
        "kartcli: warning: α1 − α2 reaches 10.1 deg, beyond the small-slip range of the "
        "linear model (|α1 − α2| ≤ 5 deg)"
    ) in tight.stderr.splitlines()
    assert cli("diagram", "reference", "-f", "csv").stderr == ""


def test_a_clutch_line_has_a_point_at_its_kink(cli) -> None:
    """At constant speed u the line crosses R_lock at a_y = u² / R_lock: slope K0 + KR/u²
    below it (locked), K0 above (slipping); the point itself is on the line."""
    from kartcli import dynamics

    run = cli("diagram", "formula-clutch", "--speed", "20", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    kart = load_kart("formula-clutch").kart
    R_lock = float(dynamics.lock_radius(kart))
    line = [r for r in rows if r["model"] == "kart"]
    assert len(line) == 42  # the 41 points of a line and the kink
    kink = next(i for i, r in enumerate(line) if number(r["lateral_acceleration"]) == 400 / R_lock)
    assert number(line[kink]["radius"]) == pytest.approx(R_lock, rel=1e-12)
    K0 = float(dynamics.understeer_gradient_ordinary(kart))
    KR = float(dynamics.locked_axle_coefficient(kart, radius=R_lock))

    def slope(i: int, j: int) -> float:
        d = number(line[j]["slip_angle_difference"]) - number(line[i]["slip_angle_difference"])
        return d / (
            number(line[j]["lateral_acceleration"]) - number(line[i]["lateral_acceleration"])
        )

    assert slope(kink - 1, kink) == pytest.approx(K0 + KR / 400, rel=1e-9)
    assert slope(kink, kink + 1) == pytest.approx(K0, rel=1e-9)


def test_gradient_against_speed_of_a_clutch_needs_its_lateral_acceleration(cli) -> None:
    run = cli("diagram", "formula-clutch", "--kind", "gradient-vs-speed", "-f", "csv")
    assert run.exit_code == 2
    assert "give --lateral-acceleration" in run.stderr
    run = cli(
        "diagram",
        "formula-clutch",
        "--kind",
        "gradient-vs-speed",
        "--lateral-acceleration",
        "3",
        "--speed",
        "15,25",
        "-f",
        "csv",
    )
    _, rows = read_csv(run.stdout)
    # R = u²/a_y: 75 m (slipping, K0) and 208 m (locked)
    from kartcli import dynamics

    kart = load_kart("formula-clutch").kart
    kart_rows = [number(r["understeer_gradient"]) for r in rows if r["model"] == "kart"]
    assert kart_rows[0] == dynamics.understeer_gradient_ordinary(kart)
    assert kart_rows[1] > kart_rows[0]


@pytest.mark.parametrize("config", ["reference", "formula-viscous", "formula-clutch"])
def test_a_constant_radius_line_reports_its_radius_and_ackermann_angle_exactly(cli, config) -> None:
    run = cli("diagram", config, "-m", "constant-radius", "--radius", "10", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    wheelbase = load_kart(config).kart.l
    assert {row["model"] for row in rows} == {"kart", "ordinary"}
    assert {(row["radius"], number(row["ackermann_angle"])) for row in rows} == {
        ("10.0", wheelbase / 10.0)
    }
