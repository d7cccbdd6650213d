"""Handling-diagram data: steady turns along each manoeuvre's line, from the core.

Every point is a steady state of the state equations (``core.steady_turn``)
at the speed and steer angle that give the requested lateral acceleration
while holding the manoeuvre's variable; the points therefore lie on the lines
of MODEL.md (slope K, the manoeuvre's intercept) without being drawn from them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from kartcli import core
from kartcli.config import KartConfig
from kartcli.core.validity import small_angle_warnings
from kartcli.manoeuvre import Manoeuvre
from kartcli.render import Result, Value, clean, largest_magnitude
from kartcli.reports import models

if TYPE_CHECKING:
    import numpy.typing as npt

HANDLING_COLUMNS = (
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
)
GRADIENT_COLUMNS = ("config", "model", "speed", "understeer_gradient")

#: Points along each handling line.
POINTS = 41


def operating_points(
    kart: core.Kart,
    manoeuvre: Manoeuvre,
    held: float,
    lateral_acceleration: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Speed and steer angle of the steady turns at ``lateral_acceleration`` (SI).

    Constant speed: ``δ = a_y / (a_y/δ gain)``; constant radius: ``u = √(a_y R)``
    and the same gain; constant steer: ``u² = a_y (l + KR) / (δ − K0 a_y)``,
    which exists only while ``δ > K0 a_y``. Points with no steady turn are NaN.
    """
    a_y = lateral_acceleration
    if manoeuvre is Manoeuvre.CONSTANT_STEER:
        delta = np.full_like(a_y, held)
        K0 = core.understeer_gradient_ordinary(kart)
        KR = core.locked_axle_coefficient(kart)
        with np.errstate(divide="ignore", invalid="ignore"):
            u_squared = a_y * (kart.l + KR) / (held - K0 * a_y)
        speed = np.sqrt(np.where(u_squared > 0, u_squared, np.nan))
        return speed, delta
    speed = (
        np.full_like(a_y, held) if manoeuvre is Manoeuvre.CONSTANT_SPEED else np.sqrt(a_y * held)
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = a_y / np.asarray(core.lateral_acceleration_gain(kart, speed))
    return speed, delta


def handling_lines(
    configs: list[KartConfig],
    manoeuvre: Manoeuvre,
    held: list[float],
    max_lateral_acceleration: float,
) -> Result:
    """The handling-diagram points of every config, held value and model."""
    a_y = np.linspace(0.0, max_lateral_acceleration, POINTS)
    rows: list[dict[str, Value]] = []
    for config in configs:
        for value in held:
            for model, kart in models(config):
                speed, delta = operating_points(kart, manoeuvre, value, a_y)
                turn = core.steady_turn(kart, speed, delta)
                difference = np.asarray(turn.front_slip_angle) - np.asarray(turn.rear_slip_angle)
                # l/R as l r / u: zero, not undefined, on the straight line at a_y = 0
                ackermann = kart.l * np.asarray(turn.yaw_rate) / speed
                for i in range(len(a_y)):
                    # no steady turn there: past the constant-steer limit, or at rest
                    if not (np.isfinite(delta[i]) and speed[i] > 0):
                        continue
                    rows.append(
                        {
                            "config": config.label,
                            "model": model,
                            "manoeuvre": manoeuvre.value,
                            "held_value": value,
                            "lateral_acceleration": clean(np.asarray(turn.lateral_acceleration)[i]),
                            "slip_angle_difference": clean(difference[i]),
                            "ackermann_angle": clean(ackermann[i]),
                            "steer_angle": clean(delta[i]),
                            "speed": clean(speed[i]),
                            "radius": clean(np.asarray(turn.radius)[i]),
                        }
                    )
    warnings = small_angle_warnings(
        largest_magnitude(rows, "steer_angle"),
        largest_magnitude(rows, "slip_angle_difference"),
        largest_magnitude(rows, "lateral_acceleration"),
    )
    title = f"Handling diagram, {manoeuvre.value}"
    return Result(title, HANDLING_COLUMNS, rows, warnings=warnings)


def neutral_steer_speeds(configs: list[KartConfig]) -> dict[str, float | None]:
    """u* of each kart, to mark on the K-against-u plot; None where it does not exist."""
    speeds = {c.label: clean(core.neutral_steer_speed(c.kart)) for c in configs}
    return {label: u if isinstance(u, float) else None for label, u in speeds.items()}


def gradient_curves(configs: list[KartConfig], speeds: npt.NDArray[np.float64]) -> Result:
    """K against u for the constant-speed manoeuvre (the paper's Fig. 3)."""
    rows: list[dict[str, Value]] = []
    for config in configs:
        for model, kart in models(config):
            K = core.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=speeds)
            rows += [
                {
                    "config": config.label,
                    "model": model,
                    "speed": float(u),
                    "understeer_gradient": clean(k),
                }
                for u, k in zip(speeds, np.broadcast_to(K, speeds.shape), strict=True)
            ]
    return Result("Understeer gradient against speed", GRADIENT_COLUMNS, rows)
