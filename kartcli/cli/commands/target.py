"""``kartcli target``: the value of a kart-file key that gives a figure the value wanted.

"How much rear track gets the kart neutral at 90 km/h": every root in the
key's range, nearest the current value first; two figures with two keys at
once. The search is :mod:`kartcli.analysis.target`; this module is the command line
over it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer

from kartcli.analysis.result import Result
from kartcli.cli.options import (
    Columns,
    Config,
    FormatOption,
    ManoeuvreOption,
    Output,
    Sets,
    Strict,
    Warnings,
    destination,
    load,
)
from kartcli.errors import InputError, Spelling
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    from kartcli.analysis.target import Goal
    from kartcli.inputs.karts import KartConfig

#: How messages of the analysis name this command's options.
SPELLING = Spelling(
    {
        "figure": "--figure",
        "value": "--value",
        "adjust": "--adjust",
        "within": "--within",
        "speed": "--speed",
        "radius": "--radius",
        "steer_angle": "--steer",
        "manoeuvre": "--manoeuvre",
        "overrides": "--set",
    }
)


def command(
    config: Config,
    figure: Annotated[
        list[str] | None,
        typer.Option(
            metavar="NAME",
            help="A figure of the sweep registry (or understeer_gradient_ordinary), optionally "
            "at a point: understeer_gradient@u=15 (repeatable, one per --adjust).",
        ),
    ] = None,
    value: Annotated[
        list[str] | None,
        typer.Option(
            metavar="V", help="The value wanted, units allowed: 90km/h, 0.5deg/g (one per figure)."
        ),
    ] = None,
    adjust: Annotated[
        list[str] | None,
        typer.Option(
            metavar="KEY",
            help="The kart-file key or tyre coefficient (rear_tyre.pKy1) to change (one per "
            "figure).",
        ),
    ] = None,
    speed: Annotated[str | None, typer.Option(help="Speed of figures that need one.")] = None,
    radius: Annotated[str | None, typer.Option(help="Radius for the intercept.")] = None,
    steer: Annotated[str | None, typer.Option(help="Steer angle for the intercept.")] = None,
    manoeuvre: ManoeuvreOption = Manoeuvre.CONSTANT_SPEED,
    within: Annotated[
        list[str] | None,
        typer.Option(
            metavar="LO:HI",
            help="The range searched, in the key's units, e.g. 1000:1400mm (one per --adjust; "
            "default: the key's plausible range).",
        ),
    ] = None,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """The value of a kart-file key that gives a figure a target value (every root in range)."""
    from kartcli.analysis.target import MAX_KEYS, check_keys
    from kartcli.cli.writers import emit

    out = destination("target", fmt, output, columns, strict)
    figures, values, keys = figure or [], value or [], adjust or []
    if not figures or not values or not keys:
        raise InputError("target needs --figure NAME, --value V and --adjust KEY")
    if not len(figures) == len(values) == len(keys):
        raise InputError(
            f"give as many --figure as --value and --adjust (got {len(figures)} --figure, "
            f"{len(values)} --value, {len(keys)} --adjust)"
        )
    if len(keys) > MAX_KEYS:
        raise InputError(f"--adjust: at most {MAX_KEYS} keys at once")
    ranges = within or []
    if ranges and len(ranges) != len(keys):
        raise InputError("--within: give one range per --adjust, in the same order, or none")
    goals = plan(figures, values, manoeuvre, speed, radius, steer, warn=out.warn)
    check_keys(keys, SPELLING, nonlinear=any(goal.figure.figure.nonlinear for goal in goals))
    (kart,) = load([config], sets, warn=out.warn)
    emit(rows(kart, goals, keys, ranges), out, configs=[kart])


def plan(
    figures: list[str],
    values: list[str],
    manoeuvre: Manoeuvre,
    speed: str | None,
    radius: str | None,
    steer: str | None,
    *,
    warn: Warnings,
) -> list[Goal]:
    """The figures and their targets (SI), checked before any config is read."""
    from kartcli.analysis.target import plan as goals
    from kartcli.cli.options import value as one_value

    given: dict[str, float | None] = {
        "speed": one_value(speed, "speed", "--speed", warn=warn) if speed is not None else None,
        "radius": one_value(radius, "length", "--radius", warn=warn)
        if radius is not None
        else None,
        "steer_angle": _steer(steer, warn) if steer is not None else None,
    }
    written = {"speed": speed, "radius": radius, "steer_angle": steer}
    return goals(
        figures, values, manoeuvre, given, written, SPELLING, lambda message: warn([message])
    )


def _steer(text: str, warn: Warnings) -> float:
    from kartcli.cli.options import values

    parsed = values(text, "angle", "--steer", warn=warn, positive=False)
    if len(parsed) != 1:
        raise InputError(f"--steer {text!r}: give one angle")
    return float(parsed[0])


def rows(config: KartConfig, goals: list[Goal], keys: list[str], ranges: list[str]) -> Result:
    """Every solution, nearest the current values first (:func:`kartcli.analysis.target.rows`),
    laid out in engineering units."""
    from kartcli.analysis import target

    result = target.rows(config, goals, keys, ranges, SPELLING)
    result.layout = lambda colour: to_table(result, colour=colour)
    return result


def to_table(result: Result, *, colour: bool) -> str:
    """The rows with each value in its engineering unit, fitted to a terminal
    (kartcli.cli.render.fitted_text)."""
    from kartcli.analysis.figure_points import column_of
    from kartcli.cli.render import WIDTH, fitted_text
    from kartcli.inputs.columns import KEY, engineering

    headers = ["solution", "parameter", "value", "change", "figure", "target", "achieved"]
    lines = []
    for row in result.rows:
        key, figure = str(row["parameter"]), str(row["figure"])
        column = column_of(figure)
        change = row["change"]
        shown_change = engineering(key, change)
        if isinstance(change, float) and change > 0:
            shown_change = "+" + shown_change
        lines.append(
            [
                str(row["solution"]),
                key,
                engineering(key, row["value"]),
                shown_change,
                figure,
                engineering(column, row["target"]),
                engineering(column, row["achieved"], digits=10),
            ]
        )
    return fitted_text(
        result.title,
        headers,
        lines,
        names=headers,
        ranks=[KEY, KEY, KEY, 1, KEY, 1, 2],
        right=[True, False, True, True, False, True, True],
        notes=result.notes,
        colour=colour,
        width=WIDTH.get(),
    )
