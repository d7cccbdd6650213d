"""``kartcli sweep``: figures over a grid of parameters, speeds, radii or steer angles.

The grid and its chunks are :mod:`kartcli.analysis.sweep`, its writers
:mod:`kartcli.cli.writers`; this module reads the options into typed values and hands
them over.
"""

from __future__ import annotations

from enum import StrEnum
from typing import TYPE_CHECKING, Annotated

import typer

from kartcli.cli.options import (
    Columns,
    Configs,
    Output,
    Sets,
    Strict,
    destination,
    load,
    nonzero,
    ramp_time,
    whole_number,
)
from kartcli.errors import InputError, Spelling, printable
from kartcli.limits import MAX_POINTS
from kartcli.manoeuvre import Manoeuvre, ModelChoice

if TYPE_CHECKING:
    from kartcli.cli.options import Warnings
    from kartcli.inputs.values import Values


class SweepFormat(StrEnum):
    """The formats of a sweep: the table of the shared formats, and Parquet."""

    table = "table"
    csv = "csv"
    json = "json"
    parquet = "parquet"


def command(
    configs: Configs,
    vary: Annotated[
        list[str] | None,
        typer.Option(
            metavar="NAME=SPEC",
            help="A key, tyre coefficient (rear_tyre.pDy1), speed, radius or steer_angle and "
            "its values: START:STOP:STEP or V1,V2,... (repeatable: the grid is the cartesian "
            "product).",
        ),
    ] = None,
    figures: Annotated[
        str | None,
        typer.Option(help="Comma-separated figures (default: all that the grid allows)."),
    ] = None,
    manoeuvre: Annotated[
        Manoeuvre, typer.Option("--manoeuvre", "-m", help="Manoeuvre for understeer_gradient.")
    ] = Manoeuvre.CONSTANT_SPEED,
    model: Annotated[ModelChoice, typer.Option(help="Which vehicle(s) to report.")] = (
        ModelChoice.both
    ),
    max_points: Annotated[
        int,
        typer.Option(
            metavar="N",
            parser=whole_number,
            help="Refuse grids with more points than this, per config (1e6 allowed).",
        ),
    ] = MAX_POINTS,
    ramp: Annotated[
        str | None,
        typer.Option(
            "--ramp-time",
            help="Steer ramp of the step-steer figures (default 0.1s; 0 is an ideal step).",
        ),
    ] = None,
    lateral_acceleration: Annotated[
        str | None,
        typer.Option(help="Steady lateral acceleration of the step test, for tb_factor (4m/s2)."),
    ] = None,
    sets: Sets = None,
    fmt: Annotated[
        SweepFormat | None,
        typer.Option(
            "--format",
            "-f",
            case_sensitive=False,
            help="table, csv, json or parquet (SI); by default the -o suffix's, else table.",
            show_default=False,  # None when not given, so that the -o suffix can decide
        ),
    ] = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Evaluate figures over a grid of parameters, speeds, radii or steer angles."""
    from kartcli.analysis import sweep
    from kartcli.analysis.figures import DEFAULT_TEST, Transient
    from kartcli.cli.writers import emit, emit_sweep

    out = destination("sweep", fmt, output, columns, strict, formats=tuple(SweepFormat))
    warn = out.warn
    option = "--lateral-acceleration"
    test = Transient(
        ramp_time(ramp, warn=warn) if ramp is not None else DEFAULT_TEST.ramp_time,
        nonzero(lateral_acceleration, "acceleration", option, warn=warn)
        if lateral_acceleration is not None
        else DEFAULT_TEST.lateral_acceleration,
    )
    sweep.check_max_points(max_points, SPELLING)  # before the axes are read against it
    axes = grid_axes(vary or [], max_points, warn)
    plan = sweep.plan(
        axes,
        _names(figures),
        manoeuvre,
        model.value,
        max_points=max_points,
        fmt=out.format,
        test=test,
        spelling=SPELLING,
    )
    for option, given, uses in (
        ("--ramp-time", ramp, sweep.STEP_FIGURES),
        ("--lateral-acceleration", lateral_acceleration, ("tb_factor",)),
    ):
        if given is not None and not set(plan.figures) & set(uses):
            raise InputError(f"{option} applies to the figures {', '.join(uses)} only")
    karts = load(configs, sets, warn=warn)
    if out.format == "table":
        from kartcli.cli.render import check_table_size

        rows = plan.points * len(plan.models) * len(karts)
        check_table_size(rows, "use --format csv or parquet with -o FILE")
        emit(sweep.table(plan, karts), out, configs=karts)
        return
    emit_sweep(plan, karts, out)


def grid_axes(items: list[str], max_points: int, warn: Warnings) -> dict[str, Values]:
    """The ``--vary NAME=SPEC`` options as the SI values of each axis, in order; the
    warnings for bare numbers implausible in SI go to ``warn`` as they are read."""
    from kartcli.inputs.values import grid_axis, unknown_variable

    axes: dict[str, Values] = {}
    for item in items:
        name, _, spec = item.partition("=")
        name = name.strip()
        said = f"--vary {printable(name)}"
        if name:
            unknown_variable(name, said)  # a misspelt name first, as it is the likelier slip
        if name in axes:
            raise InputError(f"{said}: given twice; list every value in one SPEC")
        if not spec.strip():
            raise InputError(f"--vary {item!r}: expected NAME=SPEC, e.g. --vary speed=5:40:5")
        values, warning = grid_axis(
            name, spec, said=said, max_points=max_points, limit_option="--max-points"
        )
        warn([warning] if warning else [])
        axes[name] = values
    return axes


def _names(figures: str | None) -> list[str] | None:
    """``--figures a,b`` as a list of names (None when not given)."""
    if figures is None:
        return None
    names = [n.strip() for n in figures.split(",") if n.strip()]
    if not names:
        raise InputError("--figures: expected a comma-separated list of figures")
    return names


#: The names of :func:`kartcli.analysis.sweep.plan`'s arguments in messages: its options.
SPELLING = Spelling(
    {
        "vary": "--vary",
        "figures": "--figures",
        "manoeuvre": "--manoeuvre",
        "max_points": "--max-points",
    }
)
