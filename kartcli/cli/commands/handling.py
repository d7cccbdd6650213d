"""``kartcli handling``: the handling diagram of the nonlinear steady state (the paper's Fig. 4).

At each speed the steady turns from straight running to the grip limit
(docs/model.md, "Nonlinear steady state"): steer, radius, slip angles and their
difference, the local understeer gradient, the four wheel loads, the rear tyres' slip
and forces, and which inner wheel is off the ground. ``-o FILE.png|svg|pdf`` draws
α1 − α2 against a_y/g with the constant-speed manoeuvre lines of a few steer angles,
the linear model's line, the lift and the limit.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.cli.options import (
    Columns,
    Configs,
    Dpi,
    FormatOption,
    Output,
    Plots,
    Sets,
    Size,
    Strict,
    destination,
    load,
    values,
)
from kartcli.inputs.units import DEGREE, KMH, STANDARD_GRAVITY

if TYPE_CHECKING:
    from kartcli.analysis.nonlinear import Curve

#: The plot's size unless --size says, inches.
HANDLING_SIZE = (7.0, 5.0)
#: The steer angles of the manoeuvre lines: at these shares of the limit's lateral
#: acceleration along the curve.
LINE_SHARES = (0.25, 0.5, 0.75)


def command(
    configs: Configs,
    speed: Annotated[str, typer.Option(help="Speed(s) of the diagram, e.g. 60km/h or 40,60km/h.")],
    points: Annotated[
        int, typer.Option(min=2, max=2000, help="Points from a_y = 0 to the limit per speed.")
    ] = 50,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    dpi: Dpi = None,
    size: Size = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """The handling diagram at each --speed (nonlinear steady state): the steady turns from
    straight running to the grip limit, with slip angles, local understeer gradient, wheel
    loads, the rear tyres' slip and forces and inner-wheel lift; -o FILE.png|svg|pdf
    draws α1 − α2 against a_y/g."""
    from kartcli.analysis.nonlinear import handling_rows
    from kartcli.cli.writers import emit

    out = destination(
        "handling",
        fmt,
        output,
        columns,
        strict,
        plots=Plots.instead,
        dpi=dpi,
        size=size,
        plot_size=HANDLING_SIZE,
    )
    speeds = values(speed, "speed", "--speed", warn=out.warn)
    karts = load(configs, sets, warn=out.warn)
    result, curves = handling_rows(karts, speeds, points)
    if out.plot is not None:
        names = {c.label: c.text.get("name", c.label) for c in karts}
        inches = out.plot.size

        def draw() -> Any:
            return handling_diagram(curves, names, inches)

        result.drawing = draw
    emit(result, out, configs=karts)


def handling_diagram(
    curves: list[Curve], names: dict[str, str], size: tuple[float, float] | None
) -> Any:
    """α1 − α2 (deg) against a_y/g: each curve from straight running to its limit (ringed),
    the linear model's line K a_y (dotted), the constant-speed manoeuvre lines
    α1 − α2 = δ − l a_y/u² of a few steer angles (thin; each crosses the curve at its
    steady turn), and where an inner wheel lifts (triangles)."""
    import numpy as np

    from kartcli.cli.plotting import figure, pyplot

    plt = pyplot()
    fig, axes = figure(size, HANDLING_SIZE)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    top = 0.0
    for index, curve in enumerate(curves):
        colour = colours[index % len(colours)]
        if not curve.rows:
            continue
        ay = np.array([float(r["lateral_acceleration"] or 0.0) for r in curve.rows])
        diff = np.array([float(r["slip_angle_difference"] or 0.0) for r in curve.rows])
        steer = np.array([float(r["steer_angle"] or 0.0) for r in curve.rows])
        g = ay / STANDARD_GRAVITY
        top = max(top, float(g.max()))
        label = f"{names.get(curve.label, curve.label)}, {curve.speed * KMH:.4g} km/h"
        axes.plot(diff / DEGREE, g, color=colour, linewidth=1.8, label=label)
        axes.plot(
            [diff[-1] / DEGREE], [g[-1]], marker="o", markersize=7, fillstyle="none", color=colour
        )
        K = float(curve.limit["understeer_gradient_linear"])
        if np.isfinite(K):  # near a_y = 0, where it holds
            near = ay <= 0.6 * ay[-1]
            axes.plot(K * ay[near] / DEGREE, g[near], color=colour, linestyle=":", linewidth=1.0)
        u2 = curve.speed**2
        for share in LINE_SHARES:
            delta = float(np.interp(share * ay[-1], ay, steer))
            line = delta - curve.wheelbase * ay / u2
            axes.plot(line / DEGREE, g, color=colour, linewidth=0.6, alpha=0.6)
            axes.annotate(
                f"δ = {delta / DEGREE:.2g}°",
                (line[0] / DEGREE, 0.0),
                fontsize=7,
                color=colour,
                xytext=(2, 3 + 9 * index),
                textcoords="offset points",
            )
        for lifted, marker in (
            ("rear_lift_lateral_acceleration", "^"),
            ("front_lift_lateral_acceleration", "v"),
        ):
            lift = float(curve.limit[lifted])
            if np.isfinite(lift):
                at = float(np.interp(lift, ay, diff))
                axes.plot(
                    [at / DEGREE],
                    [lift / STANDARD_GRAVITY],
                    marker=marker,
                    color=colour,
                    markersize=7,
                    linestyle="none",
                )
    from matplotlib.lines import Line2D

    grey = "dimgrey"
    key = [
        (Line2D([], [], color=grey, linestyle=":"), "linear model, K a_y"),
        (Line2D([], [], color=grey, linewidth=0.6), "constant-speed lines δ − l a_y/u²"),
        (Line2D([], [], color=grey, marker="o", fillstyle="none", linestyle="none"), "limit"),
        (Line2D([], [], color=grey, marker="^", linestyle="none"), "inner rear wheel lifts"),
        (Line2D([], [], color=grey, marker="v", linestyle="none"), "inner front wheel lifts"),
    ]
    handles, labels = axes.get_legend_handles_labels()
    axes.legend(
        [*handles, *(h for h, _ in key)],
        [*labels, *(t for _, t in key)],
        fontsize=7,
        loc="best",
        frameon=False,
    )
    axes.set_xlabel("α1 − α2 (deg)")
    axes.set_ylabel("a_y / g")
    axes.set_ylim(0, top * 1.08 if top > 0 else 1)
    axes.axvline(0, color="black", linewidth=0.6)
    axes.grid(True, linewidth=0.4, alpha=0.5)
    axes.invert_xaxis()  # understeer to the left, as the paper draws it
    fig.suptitle("Handling diagram, nonlinear steady state (constant speed)")
    return fig
