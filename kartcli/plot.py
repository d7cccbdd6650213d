"""Plots of handling diagrams with matplotlib, an optional extra (``kartcli[plot]``).

Rendered headless (Agg) from the rows of :mod:`kartcli.diagram`, in the
paper's convention: a_y/g upwards, α1 − α2 to the left, the Ackermann angle
l/R to the right, kart lines solid and the ordinary vehicle's dashed.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from kartcli.errors import InputError, NotComputableError
from kartcli.output import open_output
from kartcli.render import Result
from kartcli.units import STANDARD_GRAVITY

FORMATS = (".png", ".svg", ".pdf")
_DEG = 180 / math.pi


def check_plot_path(path: Path) -> str:
    """The plot format from the file suffix, refusing anything else before work starts."""
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise InputError(
            f"-o {path}: a plot is written as {', '.join(FORMATS)}; for the points use "
            "--format csv or json"
        )
    return suffix[1:]


def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError:
        raise NotComputableError(
            "plotting needs matplotlib, which is not installed: pip install 'kartcli[plot]'"
        ) from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def held_label(manoeuvre: str, value: float) -> str:
    """The held value as people say it: ``u = 43 km/h``, ``R = 20 m``, ``δ = 2°``."""
    if manoeuvre == "constant-speed":
        return f"u = {value * 3.6:.3g} km/h"
    if manoeuvre == "constant-radius":
        return f"R = {value:.3g} m"
    return f"δ = {value * _DEG:.3g}°"


MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def handling_diagram(result: Result, manoeuvre: str, title: str) -> Any:
    """A figure with α1 − α2 (left, growing leftwards) and l/R (right) against a_y/g.

    One config: a colour per held value. Several: a colour per config and a
    marker per held value at the top of each line. The legend names each line.
    """
    plt = _pyplot()
    figure, (left, right) = plt.subplots(
        1, 2, sharey=True, figsize=(9, 4.8), gridspec_kw={"wspace": 0.05}
    )
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    configs = list(dict.fromkeys(str(r["config"]) for r in result.rows))
    lines: dict[tuple[str, str, float], list[dict[str, Any]]] = {}
    for row in result.rows:
        key = (str(row["config"]), str(row["model"]), float(row["held_value"]))  # type: ignore[arg-type]
        lines.setdefault(key, []).append(row)
    held_values = list(dict.fromkeys(key[2] for key in lines))
    for (config, model, held), rows in lines.items():
        several = len(configs) > 1
        index = configs.index(config) if several else held_values.index(held)
        kart = model == "kart"
        label = held_label(manoeuvre, held)
        style = {
            "color": colours[index % len(colours)],
            "linestyle": "-" if kart else "--",
            "linewidth": 1.8 if kart else 1.1,
            "marker": MARKERS[held_values.index(held) % len(MARKERS)] if several else None,
            "markevery": [-1],
        }
        g = [r["lateral_acceleration"] / STANDARD_GRAVITY for r in rows]
        left.plot([r["slip_angle_difference"] * _DEG for r in rows], g, **style)
        right.plot(
            [r["ackermann_angle"] * _DEG for r in rows],
            g,
            **style,
            label=(f"{config}: {label}" if several else label) if kart else None,
        )
    right.plot([], [], color="grey", linestyle="--", label="ordinary vehicle (dashed)")
    left.invert_xaxis()
    left.set_xlabel("α1 − α2 (deg)")
    right.set_xlabel("l / R (deg)")
    left.set_ylabel("a_y / g")
    for axes in (left, right):
        axes.grid(True, linewidth=0.4, alpha=0.5)
        axes.axvline(0, color="black", linewidth=0.6)
    left.set_ylim(bottom=0)
    figure.legend(
        loc="lower center",
        ncol=min(4, len(lines) // 2 + 1),
        fontsize=8,
        bbox_to_anchor=(0.5, -0.1),
        frameon=False,
    )
    figure.suptitle(title)
    return figure


def gradient_diagram(result: Result, neutral_speeds: dict[str, float | None], title: str) -> Any:
    """K against u, kart and ordinary vehicle, with the neutral-steer speed marked."""
    plt = _pyplot()
    figure, axes = plt.subplots(figsize=(7, 4.5))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    configs = list(dict.fromkeys(str(r["config"]) for r in result.rows))
    scale = _DEG * STANDARD_GRAVITY
    for i, config in enumerate(configs):
        colour = colours[i % len(colours)]
        for model, style in (("kart", "-"), ("ordinary", "--")):
            rows = [r for r in result.rows if r["config"] == config and r["model"] == model]
            axes.plot(
                [r["speed"] * 3.6 for r in rows],  # type: ignore[operator]
                [r["understeer_gradient"] * scale for r in rows],  # type: ignore[operator]
                color=colour,
                linestyle=style,
                label=f"{config}, {'kart' if model == 'kart' else 'ordinary vehicle (K0)'}",
            )
        u_star = neutral_speeds.get(config)
        if u_star is not None:
            axes.axvline(u_star * 3.6, color=colour, linestyle=":", linewidth=1)
            axes.annotate(
                f"neutral steer {u_star * 3.6:.1f} km/h",
                (u_star * 3.6, 0),
                xytext=(4, 24),
                textcoords="offset points",
                fontsize=8,
                color=colour,
            )
    axes.axhline(0, color="black", linewidth=0.6)
    axes.set_xlabel("speed u (km/h)")
    axes.set_ylabel("understeer gradient K (deg/g)")
    axes.grid(True, linewidth=0.4, alpha=0.5)
    axes.legend(fontsize=8)
    axes.set_title(title)
    return figure


def save(figure: Any, path: Path, fmt: str) -> None:
    """Write the plot whole or not at all."""
    plt = _pyplot()
    try:
        with open_output(path) as stream:
            figure.savefig(stream, format=fmt, dpi=90, bbox_inches="tight", metadata=_metadata(fmt))
    finally:
        plt.close(figure)


def _metadata(fmt: str) -> dict[str, Any]:
    # No creation date, so that the same command makes the same file.
    return {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}[fmt]
