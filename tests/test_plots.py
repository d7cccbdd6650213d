"""Plots (issue 12): --dpi and --size, labels of several configs that do not overlap,
the critical speed marked and in range, legends below the axes naming the configs."""

from __future__ import annotations

import itertools
import math
import struct
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from kartcli import dynamics
from kartcli.cli.commands import diagram
from kartcli.inputs.karts import SHIPPED_DIR, KartConfig, load_kart
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import number, read_csv


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


@pytest.mark.parametrize(
    ("args", "pixels"),
    [
        ([], (900, 520)),  # the handling diagram's 9 x 5.2 in at 100 dpi
        (["--dpi", "50"], (450, 260)),
        (["--size", "6x4"], (600, 400)),
        (["--size", "6x4", "--dpi", "150"], (900, 600)),
        (["--size", "20.32x12.7cm"], (800, 500)),
        (["--size", "203.2X127mm", "--dpi", "80"], (640, 400)),
    ],
)
def test_dpi_and_size_set_the_pixels(cli, tmp_path: Path, args, pixels) -> None:
    target = tmp_path / "plot.png"
    run = cli("diagram", "reference", "-o", str(target), *args)
    assert run.exit_code == 0, run.stderr
    assert _png_size(target) == pixels


def test_dpi_on_a_vector_plot_is_warned_of(cli, tmp_path: Path) -> None:
    run = cli("diagram", "reference", "-o", str(tmp_path / "plot.svg"), "--dpi", "300")
    assert run.exit_code == 0
    assert run.stderr == (
        "kartcli: warning: --dpi applies to .png output; a .svg is drawn without one\n"
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["-f", "csv", "--dpi", "200"], "--dpi and --size apply to a plot, not to --format csv"),
        (["-f", "json", "--size", "8x5"], "--dpi and --size apply to a plot, not to --format json"),
        (
            ["-o", "p.png", "--size", "8 by 5"],
            "--size '8 by 5': expected WxH in inches, e.g. 8x5, or 20x12cm",
        ),
        (["-o", "p.png", "--size", "0.5x5"], "--size '0.5x5': each side must be 1 to 50 inches"),
        (
            ["-o", "p.png", "--size", "40x40", "--dpi", "600"],
            "--dpi 600: a 40 x 40 inch plot would be 24000 x 24000 pixels; at most 64 million",
        ),
        (["-o", "p.png", "--dpi", "0"], "Invalid value for '--dpi'"),
        (["-f", "png"], "--format png: a plot needs -o FILE (or -o - for stdout)"),
        (["-o", "p.png", "--columns", "speed"], "--columns: a png plot has no columns"),
    ],
)
def test_bad_plot_settings_are_refused_and_nothing_written(
    cli, tmp_path, monkeypatch, args, message
):
    monkeypatch.chdir(tmp_path)
    run = cli("diagram", "reference", *args)
    assert run.exit_code == 2 and run.stdout == ""
    assert message in run.stderr and len(run.stderr.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_a_plot_to_stdout(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "kartcli", "diagram", "reference", "-f", "svg", "-o", "-"],
        capture_output=True,
        timeout=120,
    )
    assert result.returncode == 0 and result.stderr == b""
    assert result.stdout.startswith(b"<?xml") and b"</svg>" in result.stdout


def _variant(tmp_path: Path, name: str, **replaced: str) -> str:
    text = (SHIPPED_DIR / "oversteer.yaml").read_text()
    text = text.replace("name: Rear-biased oversteer setup", f"name: {name}")
    for old, new in replaced.items():
        text = text.replace(old, new)
    path = tmp_path / f"{name.split()[-1]}.yaml"
    path.write_text(text)
    return str(path)


def _three(tmp_path: Path) -> list[KartConfig]:
    """Three karts whose neutral-steer and critical speeds lie within 3 km/h of each
    other: the labels of the marks would overlap if placed alike."""
    from kartcli.cli.options import Warnings, load

    return load(
        [
            "oversteer",
            _variant(tmp_path, "tracked 1230", **{"rear_track: 1200 mm": "rear_track: 1230 mm"}),
            _variant(tmp_path, "tracked 1150", **{"rear_track: 1200 mm": "rear_track: 1150 mm"}),
        ],
        None,
        warn=Warnings(),
    )


def _extents(figure: Any, artists: list[Any]) -> list[Any]:
    renderer = figure.canvas.get_renderer()
    return [a.get_window_extent(renderer) for a in artists]


def test_marks_of_three_configs_are_labelled_apart_and_clear_of_the_curves(tmp_path) -> None:
    karts = _three(tmp_path)
    result = diagram.gradient_curves(karts, diagram.gradient_speeds(karts))
    names = diagram.display_names(karts)
    figure = diagram.gradient_diagram(result, diagram.marked_speeds(karts), names, None)
    figure.canvas.draw()
    (axes,) = figure.axes
    labels = [t for t in axes.texts]
    texts = [t.get_text() for t in labels]
    assert len(labels) == 6  # a neutral-steer and a critical speed per kart
    for config in karts:
        u_star = dynamics.neutral_steer_speed(config.kart) * 3.6
        u_crit = dynamics.critical_speed(config.kart) * 3.6
        assert f"neutral steer {u_star:.1f} km/h" in texts
        assert f"critical {u_crit:.1f} km/h" in texts
    boxes = _extents(figure, labels)
    for a, b in itertools.combinations(boxes, 2):
        assert not a.overlaps(b)
    # inside the axes, above every curve where it runs under a label (below 30 km/h the
    # curves run off the top of the K axis, which fits racing speeds)
    for line in axes.lines:
        if len(line.get_ydata()) > 2:  # a curve, not a mark or a legend key
            points = axes.transData.transform(line.get_xydata())
            for box in boxes:
                under = points[(points[:, 0] >= box.x0) & (points[:, 0] <= box.x1)]
                assert under.size and (under[:, 1] < box.y0).all()
    for box in boxes:
        assert axes.bbox.x0 <= box.x0 and box.x1 <= axes.bbox.x1 and box.y1 <= axes.bbox.y1


def _clear_of_the_axes(figure) -> None:
    """The legend is inside the figure and covers no axes, tick label or axis label."""
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    (legend,) = figure.legends
    box = legend.get_window_extent(renderer)
    assert figure.bbox.x0 <= box.x0 and box.x1 <= figure.bbox.x1 and box.y0 >= figure.bbox.y0
    for axes in figure.axes:
        assert not box.overlaps(axes.get_tightbbox(renderer))


def test_the_handling_legend_of_three_configs_is_below_the_axes(tmp_path) -> None:
    karts = _three(tmp_path)
    result = diagram.handling_lines(karts, Manoeuvre.CONSTANT_SPEED, [8.0, 12.0, 16.0], 4.9)
    figure = diagram.handling_diagram(result, "constant-speed", diagram.display_names(karts), None)
    _clear_of_the_axes(figure)
    texts = [t.get_text() for t in figure.legends[0].get_texts()]
    assert texts[:3] == ["Rear-biased oversteer setup", "tracked 1230", "tracked 1150"]
    assert "u = 43.2 km/h" in texts


def test_the_gradient_legend_of_three_configs_is_below_the_axes(tmp_path) -> None:
    karts = _three(tmp_path)
    result = diagram.gradient_curves(karts, diagram.gradient_speeds(karts))
    names = diagram.display_names(karts)
    figure = diagram.gradient_diagram(result, diagram.marked_speeds(karts), names, (6.0, 4.0))
    _clear_of_the_axes(figure)


def test_the_default_speeds_reach_past_the_critical_speed(cli, tmp_path) -> None:
    fast = _variant(
        tmp_path,
        "grippy rear",
        **{"rear_cornering_stiffness: 34000": "rear_cornering_stiffness: 36500"},
    )
    u_crit = dynamics.critical_speed(load_kart(fast).kart)
    assert 40 < u_crit < 100  # beyond the 40 m/s the range ends at otherwise
    run = cli("diagram", fast, "--kind", "gradient-vs-speed", "-f", "csv")
    speeds = [number(r["speed"]) for r in read_csv(run.stdout)[1]]
    assert speeds[0] == 5.0 and max(speeds) >= 1.1 * u_crit and max(speeds) % 5 == 0
    stable = cli("diagram", "reference", "--kind", "gradient-vs-speed", "-f", "csv")
    assert max(number(r["speed"]) for r in read_csv(stable.stdout)[1]) == 40.0


def test_a_three_config_plot_is_written(cli, tmp_path) -> None:
    """The file a user opens; the PNG of this run was looked at (see the report)."""
    karts = [
        "oversteer",
        _variant(tmp_path, "tracked 1230", **{"rear_track: 1200 mm": "rear_track: 1230 mm"}),
        _variant(tmp_path, "tracked 1150", **{"rear_track: 1200 mm": "rear_track: 1150 mm"}),
    ]
    target = tmp_path / "three.png"
    run = cli("diagram", *karts, "--kind", "gradient-vs-speed", "-o", str(target))
    assert run.exit_code == 0
    assert _png_size(target) == (750, 520)


PLOTTING_COMMANDS = [
    ("step-steer", "reference", "--speed", "15"),
    ("frequency-response", "reference", "--speed", "15"),
    (
        "montecarlo",
        "reference",
        "--tolerance",
        "rear_track=±5%",
        "--samples",
        "2000",
        "--seed",
        "1",
    ),
]


@pytest.mark.slow  # matplotlib draws nine plots
@pytest.mark.parametrize("command", PLOTTING_COMMANDS, ids=lambda c: c[0])
def test_every_plot_takes_dpi_and_size(cli, tmp_path: Path, command: tuple[str, ...]) -> None:
    target = tmp_path / "plot.png"
    run = cli(*command, "-o", str(target), "--size", "6x4", "--dpi", "50")
    assert run.exit_code == 0, run.stderr
    assert _png_size(target) == (300, 200)
    vector = cli(*command, "-o", str(tmp_path / "plot.svg"), "--dpi", "300")
    assert vector.exit_code == 0
    assert "kartcli: warning: --dpi applies to .png output; a .svg is drawn without one\n" in (
        vector.stderr
    )


@pytest.mark.parametrize("command", PLOTTING_COMMANDS, ids=lambda c: c[0])
def test_dpi_and_size_are_refused_for_data(cli, command: tuple[str, ...]) -> None:
    run = cli(*command, "-f", "csv", "--size", "6x4")
    assert (run.exit_code, run.stdout) == (2, "")
    assert run.stderr == "kartcli: error: --dpi and --size apply to a plot, not to --format csv\n"


def _drawn(cli, monkeypatch, tmp_path: Path, *args: str) -> Any:
    """The matplotlib figure a plotting command hands to be saved."""
    from kartcli.cli import plotting

    drawn: list[Any] = []
    monkeypatch.setattr(plotting, "save", lambda figure, *_, **__: drawn.append(figure))
    run = cli(*args, "-o", str(tmp_path / "plot.png"))
    assert run.exit_code == 0, run.stderr
    (figure,) = drawn
    return figure


FIVE = ["reference", "oversteer", "seat-forward", "narrow-rear", "formula-viscous"]


def test_the_default_k_axis_fits_racing_speeds_not_the_low_speed_blow_up(
    cli, monkeypatch, tmp_path
) -> None:
    """Issue 24: the default range starts at 18 km/h, where the reference kart's K is about
    15 deg/g; the K axis fits K from 30 km/h up, and the curves run off its top below."""
    figure = _drawn(cli, monkeypatch, tmp_path, "diagram", *FIVE[:2], "--kind", "gradient-vs-speed")
    low, high = figure.axes[0].get_ylim()
    per_deg_g = 9.80665 / math.radians(1)
    slowest = None
    for name in FIVE[:2]:
        kart = load_kart(name).kart
        racing = np.arange(30, 163) / 3.6
        for model in (kart, kart.ordinary()):
            K = np.asarray(
                dynamics.understeer_gradient(model, Manoeuvre.CONSTANT_SPEED, speed=racing)
            )
            assert low <= K.min() * per_deg_g and K.max() * per_deg_g <= high
        at_18 = float(dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=5.0))
        slowest = max(slowest or -math.inf, at_18 * per_deg_g)
    assert slowest is not None and slowest > 10 > high  # cut off, not fitted


@pytest.mark.parametrize(
    ("ylim", "expected"),
    [
        ("-1:3", (-1.0, 3.0)),
        ("-1:3deg/g", (-1.0, 3.0)),
        ("-0.5deg/g:2", (-0.5, 2.0)),
        (
            "-0.002:0.005rad/(m/s2)",
            (-0.002 * 9.80665 / math.radians(1), 0.005 * 9.80665 / math.radians(1)),
        ),
    ],
)
def test_ylim_sets_the_k_axis(cli, monkeypatch, tmp_path, ylim, expected) -> None:
    figure = _drawn(
        cli,
        monkeypatch,
        tmp_path,
        "diagram",
        "reference",
        "oversteer",
        "--kind",
        "gradient-vs-speed",
        "--ylim",
        ylim,
    )
    assert figure.axes[0].get_ylim() == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--ylim", "3:-1"], "--ylim '3:-1': LO must be below HI"),
        (
            ["--ylim", "1"],
            "--ylim '1': expected LO:HI in deg/g, e.g. -1:3 or -0.002:0.005rad/(m/s2)",
        ),
        (["--ylim", "a:b"], "--ylim 'a:b': expected LO:HI in deg/g"),
        (["--ylim", "0:2km/h"], "--ylim '0:2km/h': 'km/h' is not a unit of understeer_gradient"),
        (["--ylim", "0:2", "-f", "csv"], "--ylim applies to a plot, not to --format csv"),
    ],
)
def test_bad_ylim_is_one_line_and_exit_2(cli, tmp_path, args, message) -> None:
    target = tmp_path / "k.png"
    run = cli("diagram", "reference", "--kind", "gradient-vs-speed", "-o", str(target), *args)
    if "-f" in args:
        run = cli("diagram", "reference", "--kind", "gradient-vs-speed", *args)
    assert (run.exit_code, run.stdout) == (2, "")
    assert message in run.stderr and len(run.stderr.splitlines()) == 1
    assert not target.exists()


def test_ylim_is_refused_for_a_handling_diagram(cli, tmp_path) -> None:
    run = cli("diagram", "reference", "--ylim", "0:1", "-o", str(tmp_path / "h.png"))
    assert run.exit_code == 2
    assert run.stderr == "kartcli: error: --ylim is for --kind gradient-vs-speed (the K axis)\n"


def test_a_small_plot_of_five_configs_cuts_no_legend(cli, monkeypatch, tmp_path) -> None:
    """Issue 24: --size 16x10cm with five configs cut the legend at both edges."""
    figure = _drawn(
        cli,
        monkeypatch,
        tmp_path,
        "diagram",
        *FIVE,
        "--kind",
        "gradient-vs-speed",
        "--size",
        "16x10cm",
    )
    assert tuple(figure.get_size_inches()) == pytest.approx((16 / 2.54, 10 / 2.54))
    _clear_of_the_axes(figure)
    texts = [t.get_text().replace("\n", " ") for t in figure.legends[0].get_texts()]
    names = [load_kart(name).text["name"] for name in FIVE]
    assert texts[:5] == names
    assert texts[5:] == [
        "kart",
        "ordinary vehicle (K0)",
        "neutral-steer speed u*",
        "critical speed",
    ]


NAMES = {"reference": "Lot & Dal Bianco 2016 kart", "oversteer": "Rear-biased oversteer setup"}


@pytest.mark.parametrize("command", ["step-steer", "frequency-response"])
def test_transient_plots_name_the_configs_by_their_name(cli, monkeypatch, tmp_path, command):
    """Issue 24: the legends showed the file stems (docs/step-steer.png too)."""
    figure = _drawn(
        cli, monkeypatch, tmp_path, command, "reference", "oversteer", "--speed", "80km/h"
    )
    (legend,) = [a.get_legend() for a in figure.axes if a.get_legend() is not None]
    assert [t.get_text() for t in legend.get_texts()] == [
        f"{NAMES['reference']}, 80 km/h",
        f"{NAMES['oversteer']}, 80 km/h",
        "ordinary vehicle (dashed)",
    ]


def test_montecarlo_histograms_in_engineering_units_over_the_inner_quantiles(
    cli, monkeypatch, tmp_path
) -> None:
    """Each histogram's x axis is its figure's table unit over the 0.5-99.5 % quantiles of
    every series drawn in it (5 % wider either side), the samples outside counted in the
    legend, and the configs named by their name: all checked against the samples file."""
    samples = tmp_path / "samples.csv"
    figure = _drawn(
        cli, monkeypatch, tmp_path,
        "montecarlo", "reference", "oversteer",
        "--tolerance", "rear_cornering_stiffness=15%", "--distribution", "normal",
        "--figures", "understeer_gradient,critical_speed", "--speed", "60km/h",
        "--samples", "4000", "--seed", "3", "--samples-out", str(samples),
    )  # fmt: skip
    _, rows = read_csv(samples.read_text())
    assert figure._suptitle.get_text().startswith(f"{NAMES['reference']}; {NAMES['oversteer']}:")
    panels = {a.get_title(): a for a in figure.axes if a.get_visible()}
    counted = 0
    for column, unit, scale in (
        (
            next(c for c in rows[0] if c.startswith("understeer_gradient@")),
            "deg/g",
            9.80665 / math.radians(1),
        ),
        ("critical_speed", "km/h", 3.6),
    ):
        axes = panels[column]
        assert axes.get_xlabel() == unit
        series: dict[tuple[str, str], list[float]] = {}
        for row in rows:
            if row[column] != "":
                series.setdefault((row["config"], row["model"]), []).append(number(row[column]))
        low = min(np.quantile(v, 0.005) for v in series.values())
        high = max(np.quantile(v, 0.995) for v in series.values())
        margin = 0.05 * (high - low)
        left, right = axes.get_xlim()
        assert left == pytest.approx((low - margin) * scale, rel=1e-9)
        assert right == pytest.approx((high + margin) * scale, rel=1e-9)
        texts = [t.get_text() for t in axes.get_legend().get_texts()]
        for (config, model), values in series.items():
            v = np.asarray(values)
            outside = np.count_nonzero((v < low - margin) | (v > high + margin))
            entry = next(t for t in texts if t.startswith(f"{NAMES[config]}, {model}"))
            if outside:
                assert f"{100 * outside / 4000:.2g} % outside" in entry
                counted += 1
            else:
                assert "outside" not in entry
    assert counted  # a normal distribution has samples beyond the range
