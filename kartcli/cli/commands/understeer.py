"""``kartcli understeer``: the understeer gradient and intercept of one manoeuvre.

With ISO 4138's steering-wheel angle and sideslip gradients along the same
line. Where a differential bends the line (a viscous coupling) or kinks it (a
clutch), every gradient is the local slope at the point ``--lateral-acceleration``
places on it (docs/model.md, "Gradients along a curved line"), and a kart that
needs that point asks for it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.analysis.result import Result, Value, row_values
from kartcli.cli.options import (
    HELD_DEFAULTS,
    Columns,
    Configs,
    FormatOption,
    ManoeuvreOption,
    Output,
    Sets,
    Strict,
    destination,
    held,
    load,
    values,
)
from kartcli.errors import InputError
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli import dynamics
    from kartcli.inputs.karts import KartConfig

UNDERSTEER_COLUMNS = (
    "config",
    "model",
    "manoeuvre",
    "speed",
    "radius",
    "steer_angle",
    "lateral_acceleration",
    "understeer_gradient",
    "intercept",
    "behaviour",
    "steering_wheel_angle_gradient",
    "sideslip_gradient",
    "locked_axle_coefficient",
    "neutral_steer_speed",
)

#: |K| below this fraction of the magnitude of its terms reads as neutral steer.
NEUTRAL_TOLERANCE = 1e-9


def command(
    configs: Configs,
    manoeuvre: ManoeuvreOption = Manoeuvre.CONSTANT_SPEED,
    speed: Annotated[
        str | None,
        typer.Option(help="Held speed(s) for constant-speed, e.g. 40km/h (default 8,12,16 m/s)."),
    ] = None,
    radius: Annotated[
        str | None,
        typer.Option(help="Held radius/radii for constant-radius (default 10,20,40 m)."),
    ] = None,
    steer: Annotated[
        str | None,
        typer.Option(
            help="Held steer angle(s) for constant-steer; bare = rad (default 1,2,3 deg)."
        ),
    ] = None,
    lateral_acceleration: Annotated[
        str | None,
        typer.Option(
            help="Where on the line, e.g. 0.3g or 1:5:1 m/s2: needed where a viscous or clutch "
            "differential bends the line."
        ),
    ] = None,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Understeer gradient K, handling-line intercept, and ISO 4138's steering-wheel angle
    and sideslip gradients for one manoeuvre."""
    from kartcli.cli.writers import emit

    out = destination("understeer", fmt, output, columns, strict)
    given = {"speed": speed, "radius": radius, "steer_angle": steer}
    held_values = held(manoeuvre, given, HELD_DEFAULTS, warn=out.warn)
    along = None
    if lateral_acceleration is not None:
        option = "--lateral-acceleration"
        along = values(lateral_acceleration, "acceleration", option, warn=out.warn, positive=False)
    karts = load(configs, sets, warn=out.warn)
    emit(rows(karts, manoeuvre, held_values, along), out, configs=karts)


def behaviour(gradient: npt.ArrayLike, scale: npt.ArrayLike) -> npt.NDArray[np.object_]:
    """``understeer``, ``neutral`` or ``oversteer`` from the sign of K, elementwise; None
    where K is not reported (NaN, or infinite: a speed so small that ``KR/u²`` overflows).

    ``scale`` is the size of the terms K is made of, so that a K that is zero
    up to rounding (at the neutral-steer speed, say) reads as neutral.
    """
    import numpy as np

    K = np.asarray(gradient, dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):
        neutral = np.abs(K) <= NEUTRAL_TOLERANCE * np.asarray(scale, dtype=float)
    named = np.where(neutral, "neutral", np.where(K > 0, "understeer", "oversteer"))
    shown = named.astype(object)
    shown[~np.isfinite(K)] = None
    return shown


def rows(
    configs: list[KartConfig],
    manoeuvre: Manoeuvre,
    values: npt.NDArray[np.float64],
    lateral_accelerations: npt.NDArray[np.float64] | None = None,
) -> Result:
    """Understeer gradient and handling-line intercept for one manoeuvre at held values, and
    at each lateral acceleration when given (then the point's speed, radius and steer too).

    Rows run over configs, held values, lateral accelerations and models, in
    that order; each vehicle's rows are one array evaluation.

    Raises
    ------
    InputError
        Naming ``--lateral-acceleration``, for a kart whose differential makes a
        gradient depend on where on the line it is taken.
    """
    import numpy as np

    from kartcli import dynamics
    from kartcli.analysis.validity import UnreachableTurns, small_angle_warnings

    held = np.asarray(values, dtype=float)
    point: dict[str, npt.NDArray[np.float64]] = {manoeuvre.held: held}
    if lateral_accelerations is not None:
        # every held value with every lateral acceleration, the latter varying fastest
        grid = np.meshgrid(held, np.asarray(lateral_accelerations, dtype=float), indexing="ij")
        point = {manoeuvre.held: grid[0].ravel(), "lateral_acceleration": grid[1].ravel()}
    found: list[dict[str, Value]] = []
    beyond = UnreachableTurns("understeer gradients")
    largest = {"steer_angle": 0.0, "intercept": 0.0, "lateral_acceleration": 0.0}
    for config in configs:
        columns: dict[str, dict[str, list[Value]]] = {}
        for model, kart in config.models():
            try:
                with np.errstate(all="ignore"):
                    arrays = _columns(kart, manoeuvre, point)
            except dynamics.OperatingPointError as error:
                raise InputError(f"{config.label}: {error}; give --lateral-acceleration") from None
            # Points with a speed: held, or placed by the lateral acceleration. A missing
            # radius (NaN) counts as no radius: a clutch's turn then counts as locked.
            speed, radius = arrays["speed"], arrays["radius"]
            placed = np.isfinite(speed)
            if placed.any():
                where = f"{config.label} ({model})"
                beyond.add(where, kart, speed[placed], radius=radius[placed])
            for name in largest:
                magnitude = np.abs(arrays[name])
                magnitude = magnitude[np.isfinite(magnitude)]
                if magnitude.size:
                    largest[name] = max(largest[name], float(magnitude.max()))
            columns[model] = {name: _cells(array) for name, array in arrays.items()}
        for i in range(point[manoeuvre.held].size):
            for model, cells in columns.items():
                row: dict[str, Value] = {
                    "config": config.label,
                    "model": model,
                    "manoeuvre": manoeuvre.value,
                }
                row.update((name, cells[name][i]) for name in UNDERSTEER_COLUMNS[3:])
                found.append(row)
    warnings = beyond.warnings() + small_angle_warnings(
        largest["steer_angle"], largest["intercept"], largest["lateral_acceleration"]
    )
    return Result(
        f"Understeer gradient, {manoeuvre.value}", UNDERSTEER_COLUMNS, found, warnings=warnings
    )


def _columns(
    kart: dynamics.Kart, manoeuvre: Manoeuvre, point: dict[str, npt.NDArray[np.float64]]
) -> dict[str, npt.NDArray[Any]]:
    """The columns ``UNDERSTEER_COLUMNS[3:]`` at every point (held values, and lateral
    accelerations if any), SI; NaN where a quantity does not exist."""
    import numpy as np

    from kartcli import dynamics

    shape = next(iter(point.values())).shape

    def full(value: object) -> npt.NDArray[np.float64]:
        return np.broadcast_to(np.asarray(value, dtype=float), shape)

    K = full(dynamics.understeer_gradient(kart, manoeuvre, **point))
    KR = full(dynamics.locked_axle_coefficient(kart, **point))
    scale = full(kart.m / kart.l * (kart.b / kart.C1 + kart.a / kart.C2))
    if kart.differential not in (dynamics.Differential.LOCKED, dynamics.Differential.OPEN):
        scale = scale + np.abs(K - np.asarray(dynamics.understeer_gradient_ordinary(kart)))
    elif manoeuvre is Manoeuvre.CONSTANT_SPEED:
        scale = scale + KR / np.square(point["speed"])
    shown = {name: full(point.get(name, np.nan)) for name in ("speed", "radius", "steer_angle")}
    if "lateral_acceleration" in point:
        turn = dynamics.turn(kart, **point, unstable=True)  # type: ignore[arg-type]
        shown = {name: full(getattr(turn, name)) for name in shown}
    return {
        **shown,
        "lateral_acceleration": full(point.get("lateral_acceleration", np.nan)),
        "understeer_gradient": K,
        "intercept": full(dynamics.handling_line_intercept(kart, manoeuvre, **point)),
        "behaviour": behaviour(K, scale),
        "steering_wheel_angle_gradient": full(
            dynamics.steering_wheel_angle_gradient(kart, manoeuvre, **point)
        ),
        "sideslip_gradient": full(dynamics.sideslip_gradient(kart, manoeuvre, **point)),
        "locked_axle_coefficient": KR,
        "neutral_steer_speed": full(dynamics.neutral_steer_speed(kart)),
    }


def _cells(array: npt.NDArray[Any]) -> list[Value]:
    """A column as row values: floats (None for NaN and ±inf), or the strings of ``behaviour``."""

    if array.dtype == object:
        return list(array.tolist())
    return row_values(array.shape, array)
