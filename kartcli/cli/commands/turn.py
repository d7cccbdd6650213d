"""``kartcli turn``: one steady turn, every quantity (docs/model.md, "The steady turn in full").

The turn is placed by any two of speed, radius, steer angle and lateral
acceleration, each a value, a list or a range; the rows are their product, the
kart and its ordinary counterpart at each. A combination with no steady turn
that can be held (a radius and steer that need an imaginary speed, a speed at
or above the critical speed) is a row of nulls with a warning.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer

from kartcli.analysis.result import Result, Value, clean, largest_magnitude
from kartcli.cli.options import (
    Columns,
    Configs,
    FormatOption,
    Output,
    Sets,
    Strict,
    Warnings,
    destination,
    load,
)
from kartcli.errors import InputError
from kartcli.manoeuvre import TurnModel

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli import dynamics
    from kartcli.inputs.karts import KartConfig

TURN_COLUMNS = (
    "config",
    "model",
    "speed",
    "radius",
    "steer_angle",
    "steering_wheel_angle",
    "lateral_acceleration",
    "yaw_rate",
    "sideslip",
    "front_slip_angle",
    "rear_slip_angle",
    "front_lateral_force",
    "rear_lateral_force",
    "locked_axle_moment",
    "inner_rear_longitudinal_force",
    "outer_rear_longitudinal_force",
    "tractive_force",
    "axle_scrub_power",
    "differential_state",
)

#: The options that place the turn, by operating variable, with their dimensions.
PLACING = {
    "speed": ("--speed", "speed"),
    "radius": ("--radius", "length"),
    "steer_angle": ("--steer", "angle"),
    "lateral_acceleration": ("--lateral-acceleration", "acceleration"),
}


def command(
    configs: Configs,
    speed: Annotated[
        str | None, typer.Option(help="Speed(s), e.g. 60km/h, 40,60,80km/h or 10:40:10.")
    ] = None,
    radius: Annotated[
        str | None, typer.Option(help="Turn radius/radii, e.g. 25 or 25,300; negative turns right.")
    ] = None,
    steer: Annotated[
        str | None, typer.Option(help="Front road-wheel steer angle(s); bare = rad, 2deg.")
    ] = None,
    lateral_acceleration: Annotated[
        str | None, typer.Option(help="Lateral acceleration(s), e.g. 0.8g or 3:9:3 m/s2.")
    ] = None,
    model: Annotated[
        TurnModel,
        typer.Option(
            help="linear: the paper's model, kart and ordinary vehicle; nonlinear: Magic "
            "Formula tyres, load transfer and wheel lift, to the grip limit."
        ),
    ] = TurnModel.linear,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """One steady turn placed by any two of --speed, --radius, --steer and
    --lateral-acceleration: steer, slip angles, axle forces, the locked axle's moment,
    the rear tyres' drive and braking, traction and scrubbed power; with --model nonlinear
    the wheel loads, slip ratios and lift too."""
    from kartcli.cli.writers import emit

    out = destination("turn", fmt, output, columns, strict)
    given = {
        "speed": speed,
        "radius": radius,
        "steer_angle": steer,
        "lateral_acceleration": lateral_acceleration,
    }
    placed = operating_points(
        {name: text for name, text in given.items() if text is not None}, warn=out.warn
    )
    karts = load(configs, sets, warn=out.warn)
    if model is TurnModel.nonlinear:
        from kartcli.analysis.nonlinear import turn_rows

        emit(turn_rows(karts, placed), out, configs=karts)
        return
    emit(rows(karts, placed), out, configs=karts)


def operating_points(
    given: dict[str, str], *, warn: Warnings
) -> dict[str, npt.NDArray[np.float64]]:
    """The SI values of exactly two placing options, as the two columns of their product.

    Raises
    ------
    InputError
        Unless exactly two are given, or for a speed that is not positive or a radius of zero.
    """
    import numpy as np

    from kartcli.cli.options import values

    if len(given) != 2:
        named = ", ".join(PLACING[name][0] for name in given) or "none"
        raise InputError(
            "turn needs exactly two of --speed, --radius, --steer, --lateral-acceleration; "
            f"got {named}"
        )
    parsed = {}
    for name, text in given.items():
        option, dimension = PLACING[name]
        parsed[name] = values(text, dimension, option, warn=warn, positive=name == "speed")
        if name == "radius" and not (parsed[name] != 0).all():
            raise InputError(f"--radius {text!r}: a radius must not be zero (negative turns right)")
    first, second = parsed
    product = np.meshgrid(parsed[first], parsed[second], indexing="ij")
    return {first: product[0].ravel(), second: product[1].ravel()}


def _state(differential: str, slipping: bool) -> str:
    """The ``differential_state`` of a row: the differential, or ``slipping`` for a clutch."""
    if differential == "clutch":
        return "slipping" if slipping else "locked"
    return differential


def rows(configs: list[KartConfig], placed: dict[str, npt.NDArray[np.float64]]) -> Result:
    """Every quantity of the steady turn at each operating point, kart and ordinary vehicle.

    A viscous coupling on a car whose ordinary counterpart oversteers can hold
    one radius and steer angle at two speeds; the faster turn is a second row
    after the first.
    """
    from kartcli.analysis.validity import small_angle_warnings

    points = len(next(iter(placed.values())))
    found: list[dict[str, Value]] = []
    missing: dict[str, int] = {}
    twice = 0
    for config in configs:
        turns: dict[str, list[dynamics.Turn]] = {}
        for model, kart in config.models():
            turns[model] = [_turn(kart, placed, "low")]
            if set(placed) == {"radius", "steer_angle"}:
                faster = _turn(kart, placed, "high")
                turns[model].append(faster)
                twice += int(faster.exists.sum())
            missing[f"{config.label} ({model})"] = int((~turns[model][0].exists).sum())
        for i in range(points):
            for model, kart in config.models():
                for n, turn in enumerate(turns[model]):
                    if n == 0 or turn.exists[i]:
                        found.append(_row(config.label, model, kart, turn, i, placed))
    warnings = [
        f"{where}: {count:,} of {points:,} operating points have no steady turn that can be "
        "held (no real solution, or at or above the critical speed); their rows are empty"
        for where, count in missing.items()
        if count
    ]
    if twice:
        warnings.append(
            f"{twice:,} pairs of radius and steer angle are held at two speeds (a viscous "
            "coupling, the ordinary counterpart oversteering): the faster turn is a second row"
        )
    differences = [
        abs(a - b)
        for row in found
        if isinstance(a := row["front_slip_angle"], float)
        and isinstance(b := row["rear_slip_angle"], float)
    ]
    warnings += small_angle_warnings(
        largest_magnitude(found, "steer_angle"),
        max(differences, default=0.0),
        largest_magnitude(found, "lateral_acceleration"),
        slip_angle=max(
            largest_magnitude(found, "front_slip_angle"),
            largest_magnitude(found, "rear_slip_angle"),
        ),
    )
    return Result("Steady turn", TURN_COLUMNS, found, warnings=warnings)


def _turn(
    kart: dynamics.Kart, placed: dict[str, npt.NDArray[np.float64]], root: str
) -> dynamics.Turn:
    from kartcli import dynamics

    return dynamics.turn(
        kart,
        speed=placed.get("speed"),
        radius=placed.get("radius"),
        steer_angle=placed.get("steer_angle"),
        lateral_acceleration=placed.get("lateral_acceleration"),
        root=root,
    )


def _row(
    label: str,
    model: str,
    kart: dynamics.Kart,
    turn: dynamics.Turn,
    i: int,
    placed: dict[str, npt.NDArray[np.float64]],
) -> dict[str, Value]:
    """One row; where no turn can be held, only the placing values are filled in."""
    import numpy as np

    exists = bool(turn.exists[i])
    row: dict[str, Value] = {"config": label, "model": model}
    for column in TURN_COLUMNS[2:-1]:
        if exists:
            row[column] = clean(np.asarray(getattr(turn, column)).reshape(-1)[i])
        else:
            row[column] = clean(placed[column][i]) if column in placed else None
    slipping = bool(turn.slipping[i])
    row["differential_state"] = _state(kart.differential.value, slipping) if exists else None
    return row
