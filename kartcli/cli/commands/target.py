"""``kartcli target``: the value of a kart-file key that gives a figure the value wanted.

"How much rear track gets the kart neutral at 90 km/h": every root in the
key's range, nearest the current value first; two figures with two keys at
once. The search is :mod:`kartcli.analysis.target`; this module is the command line
over it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer

from kartcli.analysis.result import Result, Value, clean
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
from kartcli.errors import InputError, printable
from kartcli.manoeuvre import OPERATING_DIMENSIONS, Manoeuvre

if TYPE_CHECKING:
    from kartcli.analysis.figure_points import FigureAt
    from kartcli.analysis.target import Goal
    from kartcli.inputs.karts import KartConfig

TARGET_COLUMNS = (
    "config",
    "solution",
    "parameter",
    "value",
    "figure",
    "target",
    "achieved",
    "change",
)
#: Keys solved for at once, at most.
MAX_KEYS = 3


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
        typer.Option(metavar="KEY", help="The kart-file key to change (one per figure)."),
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
    _check_keys(keys)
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
    from kartcli.analysis.figure_points import figure_at, resolved
    from kartcli.analysis.target import Goal
    from kartcli.cli.options import value as one_value
    from kartcli.inputs.values import written_unit

    given: dict[str, float | None] = {
        "speed": one_value(speed, "speed", "--speed", warn=warn) if speed is not None else None,
        "radius": one_value(radius, "length", "--radius", warn=warn)
        if radius is not None
        else None,
        "steer_angle": _steer(steer, warn) if steer is not None else None,
    }
    # a label names a point in the unit its option was written in (@u=60km/h)
    units = {
        variable: written_unit(text, OPERATING_DIMENSIONS[variable])[0]
        for variable, text in (("speed", speed), ("radius", radius), ("steer_angle", steer))
        if text is not None
    }
    goals = []
    for text, wanted in zip(figures, values, strict=True):
        name = text.split("@")[0].strip()
        # a yes/no figure is refused before its point is read: it has no value to reach
        figure = resolved(text, manoeuvre)
        if figure is not None and figure.boolean:
            raise InputError(
                f"--figure {printable(name)}: is yes or no, not a number; target a number such "
                "as the critical_speed instead"
            )
        at = figure_at(text, manoeuvre, given, "--figure", units)
        goals.append(Goal(at, target_value(wanted, at)))
        warning = bare_target(wanted, at.column, goals[-1].target)
        warn([warning] if warning else [])
    same = [g.figure.identity for g in goals]
    if len(set(same)) != len(same):
        raise InputError("--figure: a figure is given twice")
    options: dict[str, tuple[str, str | None]] = {
        "speed": ("--speed", speed),
        "radius": ("--radius", radius),
        "steer_angle": ("--steer", steer),
    }
    for variable, (option, written) in options.items():
        if written is None or any(variable in g.figure.taken for g in goals):
            continue
        own = [g.figure.label for g in goals if variable in dict(g.figure.point)]
        problem = "no --figure needs it"
        if own:
            has = "has" if len(own) == 1 else "have"
            problem = f"no --figure takes it ({', '.join(own)} {has} its own); give it once"
        raise InputError(f"{option} {printable(written)}: {problem}")
    return goals


def _steer(text: str, warn: Warnings) -> float:
    from kartcli.cli.options import values

    parsed = values(text, "angle", "--steer", warn=warn, positive=False)
    if len(parsed) != 1:
        raise InputError(f"--steer {text!r}: give one angle")
    return float(parsed[0])


def target_value(text: str, figure: FigureAt) -> float:
    """``90km/h`` or ``0.5deg/g``: a target in SI, as a requirement of ``kartcli check``
    takes it (:func:`kartcli.inputs.columns.parse_value`); a bare number is SI."""
    from kartcli.inputs.columns import parse_value
    from kartcli.inputs.units import UnitError

    try:
        return parse_value(figure.column, text)
    except UnitError as error:
        raise InputError(f"--value {printable(text)}: {error}") from None


#: The magnitude, rad/(m/s²), that no vehicle's handling gradient (K, the sideslip and the
#: steering-wheel angle gradients) reaches: 112 deg/g. A bare --value beyond it that deg/g
#: would bring within is warned of, as a bare option value in the wrong unit is.
PLAUSIBLE_GRADIENT = 0.2
#: The dimension of values.PLAUSIBLE that a column's SI unit says a bare target is judged in.
_PLAUSIBLE_BY_UNIT = {"m/s": "speed", "m/s²": "acceleration"}


def bare_target(text: str, column: str, si: float) -> str | None:
    """The warning for a bare ``--value`` implausible as SI but plausible in the column's
    table unit (``0.5`` for K: 0.5 rad/(m/s²) = 280.9 deg/g, meant as ``0.5deg/g``); None
    for a value with a unit, or one that no unit makes plausible."""
    from kartcli.inputs.columns import COLUMNS
    from kartcli.inputs.units import split_quantity

    quantity = split_quantity(text)
    if quantity is None or quantity[1]:
        return None
    spec = COLUMNS[column]
    if spec.si_unit == "rad/(m/s²)":
        if abs(si) <= PLAUSIBLE_GRADIENT or abs(si) / spec.scale > PLAUSIBLE_GRADIENT:
            return None
        written = text.strip()
        return (
            f"--value {written}: read as {si:g} {spec.si_unit} = {si * spec.scale:.1f} "
            f"{spec.table_unit}, beyond any kart; did you mean '{written}{spec.table_unit}'?"
        )
    dimension = _PLAUSIBLE_BY_UNIT.get(spec.si_unit)
    if dimension is None:
        return None
    import numpy as np

    from kartcli.inputs.values import implausible

    return implausible(text, np.array([si]), dimension, "--value")


def _check_keys(keys: list[str]) -> None:
    from kartcli.errors import choices, suggest
    from kartcli.inputs.karts import KEYS
    from kartcli.inputs.keys import KEY_LIST

    numeric = [k for k, s in KEYS.items() if s.dimension is not None and s.used]
    for key in keys:
        if key not in numeric:
            hint = suggest(key, numeric)
            unused = key in KEYS and KEYS[key].dimension is not None
            reason = "the model does not use it" if unused else f"not a numeric key{hint}"
            raise InputError(
                f"--adjust {printable(key)}: {reason}; expected one of {choices(numeric, KEY_LIST)}"
            )
    if len(set(keys)) != len(keys):
        raise InputError("--adjust: a key is given twice")


def within_range(text: str, key: str) -> tuple[float, float]:
    """``1000:1400mm``: LO and HI in SI, a unit written once at the end applying to both."""
    from kartcli.inputs.karts import KEYS
    from kartcli.inputs.units import UnitError, parse_quantity, split_quantity

    option = f"--within {printable(text)}"
    parts = [p.strip() for p in text.split(":")]
    if len(parts) != 2 or not all(parts):
        raise InputError(f"{option}: expected LO:HI, e.g. 1.0:1.4 or 1000:1400mm")
    dimension = KEYS[key].dimension
    assert dimension is not None
    first, second = (split_quantity(p) for p in parts)
    if first is not None and second is not None and not first[1] and second[1]:
        parts[0] = f"{parts[0]} {second[1]}"  # 1000:1400mm: the unit is both ends'

    try:
        low, high = (parse_quantity(p, dimension) for p in parts)
    except UnitError as error:
        raise InputError(f"{option} ({key}): {error}") from None
    if not low < high:
        raise InputError(f"{option}: LO must be below HI")
    return low, high


def rows(config: KartConfig, goals: list[Goal], keys: list[str], ranges: list[str]) -> Result:
    """Every solution, nearest the current values first: a row per key of each solution."""
    import numpy as np

    from kartcli import dynamics
    from kartcli.analysis import target
    from kartcli.analysis.validity import UnreachableTurns, values_of
    from kartcli.inputs.columns import engineering

    setup = target.Setup(config, keys)
    unknowns = []
    for i, key in enumerate(keys):
        if ranges:
            low, high = within_range(ranges[i], key)
            option = f"--within {printable(ranges[i])}"
            low, high = target.clipped(setup, key, keys, low, high, option)
        else:
            low, high = target.default_range(setup, key, keys)
        unknowns.append(target.Unknown(key, setup.current(key), low, high))
    try:
        if len(keys) == 1:
            answer = target.solve_one(setup, goals[0], unknowns[0])
        else:
            answer = target.solve_many(setup, goals, unknowns)
    except dynamics.OperatingPointError as error:
        from kartcli.analysis.figure_points import missing_point

        raise missing_point(config.label, error, "--figure") from None
    found: list[dict[str, Value]] = []
    steady = [g for g in goals if g.figure.steady]
    beyond = UnreachableTurns(values_of(g.figure.label for g in steady)) if steady else None
    for number, solution in enumerate(answer.solutions, start=1):
        for unknown, goal, new, achieved in zip(
            unknowns, goals, solution.values, solution.achieved, strict=True
        ):
            found.append(
                {
                    "config": config.label,
                    "solution": number,
                    "parameter": unknown.key,
                    "value": clean(new),
                    "figure": goal.figure.label,
                    "target": clean(goal.target),
                    "achieved": clean(achieved),
                    "change": clean(new - unknown.current),
                }
            )
        if beyond is not None:
            free = {u.key: np.array([v]) for u, v in zip(unknowns, solution.values, strict=True)}
            kart = setup.kart(free)
            for goal in steady:
                speed = goal.figure.speed
                if speed is not None:
                    beyond.add(f"{config.label} (solution {number})", kart, np.array([speed]))
    ranges_text = ", ".join(
        f"{u.key} {engineering(u.key, u.low)} to {engineering(u.key, u.high)}" for u in unknowns
    )
    notes = [
        f"searched: {ranges_text}; found by {answer.method}; each solution gives its "
        f"figure{'s' if len(goals) > 1 else ''} to 1e-10 relative"
    ]
    title = f"Target for {config.label}"
    warnings = answer.warnings + (beyond.warnings() if beyond is not None else [])
    result = Result(title, TARGET_COLUMNS, found, notes, warnings)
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
