"""Rows of the nonlinear steady state: the limit, the handling diagram and steady turns.

The model is :mod:`kartcli.dynamics.nonlinear` (docs/model.md, "Nonlinear steady state");
each kart is built from its file by :func:`kartcli.inputs.nonlinear_kart.nonlinear_kart`,
every one before any work, so that a file lacking what the model needs stops the run at
once. A point beyond the grip limit, or where the kart would tip, is a row of nulls that
says so; a point where the solver did not converge is an error naming the config and the
point, never a number.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from kartcli.analysis.result import Result, Value, clean
from kartcli.errors import NotComputableError
from kartcli.inputs.columns import engineering
from kartcli.inputs.units import KMH, STANDARD_GRAVITY

if TYPE_CHECKING:
    from kartcli.dynamics.nonlinear import Equilibrium, Handling, Limit, NonlinearKart
    from kartcli.inputs.karts import KartConfig

__all__ = [
    "HANDLING_COLUMNS",
    "LIMIT_COLUMNS",
    "TURN_COLUMNS",
    "Curve",
    "handling_rows",
    "karts",
    "limit_rows",
    "turn_rows",
]

LIMIT_COLUMNS = (
    "config",
    "speed",
    "max_lateral_acceleration",
    "steer_at_limit",
    "limit_behaviour",
    "rear_lift_lateral_acceleration",
    "front_lift_lateral_acceleration",
    "understeer_gradient_linear",
    "stable",
    "damping_ratio",
    "natural_frequency",
)

#: The quantities of an equilibrium a handling row shows, as its fields name them.
_HANDLING_FIELDS = (
    "lateral_acceleration",
    "steer_angle",
    "radius",
    "sideslip",
    "front_slip_angle",
    "rear_slip_angle",
    "slip_angle_difference",
)
_WHEEL_FIELDS = (
    "front_inner_load",
    "front_outer_load",
    "rear_inner_load",
    "rear_outer_load",
    "inner_rear_slip_ratio",
    "outer_rear_slip_ratio",
    "inner_rear_longitudinal_force",
    "outer_rear_longitudinal_force",
)
HANDLING_COLUMNS = (
    "config",
    "speed",
    *_HANDLING_FIELDS,
    "understeer_gradient",
    *_WHEEL_FIELDS,
    "tractive_force",
    "locked_axle_moment",
    "rear_slip_power",
    "rear_lift",
    "front_lift",
    "stable",
)
#: ``turn --model nonlinear``: the linear turn's columns with the wheels', and a note.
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
    *_WHEEL_FIELDS,
    "tractive_force",
    "rear_slip_power",
    "rear_lift",
    "front_lift",
    "stable",
    "note",
)
#: The turn columns an equilibrium holds under their own names.
_TURN_FIELDS = tuple(
    c for c in TURN_COLUMNS if c not in ("config", "model", "steering_wheel_angle", "note")
)

#: What a row says where the kart tips over.
TIPS = "no steady turn: the kart tips over (both inner wheels would lift)"


def beyond(limit: float, speed: float) -> str:
    """``no steady turn: beyond the grip limit, 1.43 g at 60 km/h`` (SI in)."""
    if not np.isfinite(limit):
        return "no steady turn: beyond the grip limit"
    return (
        f"no steady turn: beyond the grip limit, {limit / STANDARD_GRAVITY:.3g} g at "
        f"{speed * KMH:.4g} km/h"
    )


def karts(configs: list[KartConfig]) -> list[tuple[KartConfig, NonlinearKart]]:
    """Each config with its nonlinear kart, every one built before any is solved.

    Raises
    ------
    InputError
        For the first config that lacks what the nonlinear model needs (all it lacks).
    """
    from kartcli.inputs.nonlinear_kart import nonlinear_kart

    return [(config, nonlinear_kart(config)) for config in configs]


def _converged(config: KartConfig, status: Any, point: Callable[[int], str]) -> None:
    from kartcli.dynamics.nonlinear import Status

    stalled = np.flatnonzero(np.asarray(status).ravel() == Status.NO_CONVERGENCE)
    if stalled.size:
        raise NotComputableError(
            f"{config.source}: the nonlinear steady state did not converge at "
            f"{point(int(stalled[0]))} (away from the grip limit); kartcli gives no value "
            "rather than a wrong one"
        )


def _speed(value: float) -> str:
    return f"speed {engineering('speed', value)}"


def limit_rows(configs: list[KartConfig], speeds: Any) -> tuple[Result, dict[str, Limit]]:
    """The grip limit of each config at each speed (m/s), with the limits by config label."""
    from kartcli.dynamics import nonlinear

    speeds = np.asarray(speeds, dtype=float).ravel()
    found: list[dict[str, Value]] = []
    notes: list[str] = []
    limits = {}
    for config, kart in karts(configs):
        lim = nonlinear.limit(kart, speeds)
        _converged(config, lim.status, lambda i: _speed(speeds[i]))
        limits[config.label] = lim
        for i, u in enumerate(speeds):
            row: dict[str, Value] = {"config": config.label, "speed": float(u)}
            ok = lim.status[i] == nonlinear.Status.OK
            for column in LIMIT_COLUMNS[2:]:
                row[column] = _limit_value(lim, column, i) if ok else None
            if not ok:
                notes.append(f"{config.label} at {u * KMH:.4g} km/h: {TIPS}")
            found.append(row)
    return Result("Grip limit (nonlinear steady state)", LIMIT_COLUMNS, found, notes), limits


def _limit_value(lim: Limit, column: str, i: int) -> Value:
    at = {
        "limit_behaviour": lim.behaviour,
        "stable": lim.at_limit.stable,
        "damping_ratio": lim.at_limit.damping_ratio,
        "natural_frequency": lim.at_limit.natural_frequency,
    }
    value = at.get(column)
    if value is None:
        value = getattr(lim, column)
    item = np.asarray(value).ravel()[i]
    return str(item) if column == "limit_behaviour" else clean(item)


@dataclass(frozen=True)
class Curve:
    """One handling curve, a config at a speed, for the plot: its rows, its limit (each
    :class:`~kartcli.dynamics.nonlinear.Limit` figure a scalar, SI) and its wheelbase, m
    (the constant-speed manoeuvre lines' slope is −l/u²)."""

    label: str
    speed: float
    rows: list[dict[str, Value]]
    limit: dict[str, Any]
    wheelbase: float


def handling_rows(
    configs: list[KartConfig], speeds: Any, points: int
) -> tuple[Result, list[Curve]]:
    """The handling diagram's points of each config at each speed (m/s): ``points``
    lateral accelerations from 0 to the limit, with the curves for a plot."""
    from kartcli.dynamics import nonlinear

    speeds = np.asarray(speeds, dtype=float).ravel()
    found: list[dict[str, Value]] = []
    notes: list[str] = []
    curves = []
    for config, kart in karts(configs):
        diagram: Handling = nonlinear.handling(kart, speeds, points)
        status = diagram.equilibrium.status
        _converged(config, status, functools.partial(_handling_point, diagram, speeds, points))
        for j, u in enumerate(speeds):
            rows = []
            for k in range(points):
                if status[j, k] != nonlinear.Status.OK:
                    continue
                row: dict[str, Value] = {"config": config.label, "speed": float(u)}
                row |= _equilibrium_row(diagram.equilibrium, HANDLING_COLUMNS[2:], (j, k))
                row["understeer_gradient"] = clean(diagram.understeer_gradient[j, k])
                rows.append(row)
            if not rows:
                notes.append(f"{config.label} at {u * KMH:.4g} km/h: {TIPS}")
            found += rows
            limit = _limit_at(diagram.limit, j)
            curves.append(Curve(config.label, float(u), rows, limit, float(np.asarray(kart.l))))
    title = "Handling diagram (nonlinear steady state, constant speed)"
    return Result(title, HANDLING_COLUMNS, found, notes), curves


def _handling_point(diagram: Handling, speeds: Any, points: int, flat: int) -> str:
    j, k = divmod(flat, points)
    a = diagram.limit.max_lateral_acceleration[j] * k / max(points - 1, 1)
    return f"{_speed(speeds[j])}, lateral_acceleration {engineering('lateral_acceleration', a)}"


def _limit_at(lim: Limit, j: int) -> dict[str, Any]:
    return {
        name: np.asarray(getattr(lim, name)).ravel()[j]
        for name in (
            "max_lateral_acceleration",
            "rear_lift_lateral_acceleration",
            "front_lift_lateral_acceleration",
            "understeer_gradient_linear",
            "behaviour",
        )
    }


def _equilibrium_row(eq: Equilibrium, columns: tuple[str, ...], at: Any) -> dict[str, Value]:
    return {
        column: clean(np.asarray(getattr(eq, column))[at])
        for column in columns
        if column in eq._fields
    }


def turn_rows(configs: list[KartConfig], placed: dict[str, Any]) -> Result:
    """The steady turns at the operating points ``placed`` (any two of speed, radius,
    steer_angle, lateral_acceleration; arrays of one length, SI), one row per point.
    A point beyond the grip limit, or where the kart tips, is a row of nulls but for the
    placing values, with a note saying so."""
    from kartcli.dynamics import nonlinear

    n = len(next(iter(placed.values())))
    found: list[dict[str, Value]] = []
    for config, kart in karts(configs):
        eq = nonlinear.steady_turn(kart, **placed)

        def point(i: int) -> str:
            return ", ".join(f"{name} {engineering(name, placed[name][i])}" for name in placed)

        _converged(config, eq.status, point)
        beyond_at = np.flatnonzero(eq.status == nonlinear.Status.BEYOND_LIMIT)
        limits = {}
        if beyond_at.size and "speed" in placed:
            speeds = placed["speed"][beyond_at]
            reached = nonlinear.limit(kart, speeds).max_lateral_acceleration
            limits = dict(zip(beyond_at.tolist(), np.asarray(reached).ravel(), strict=True))
        ratio = float(np.asarray(config.kart.steering_ratio, dtype=float))
        for i in range(n):
            row: dict[str, Value] = {"config": config.label, "model": "nonlinear"}
            ok = eq.status[i] == nonlinear.Status.OK
            for column in _TURN_FIELDS:
                if ok:
                    row[column] = clean(np.asarray(getattr(eq, column)).ravel()[i])
                else:
                    row[column] = clean(placed[column][i]) if column in placed else None
            steer = row["steer_angle"]
            row["steering_wheel_angle"] = (
                clean(ratio * steer) if ok and isinstance(steer, float) else None
            )
            if ok:
                row["note"] = None
            elif eq.status[i] == nonlinear.Status.TIP:
                row["note"] = TIPS
            else:
                speed = placed["speed"][i] if "speed" in placed else np.nan
                row["note"] = beyond(float(limits.get(i, np.nan)), float(speed))
            found.append({c: row.get(c) for c in TURN_COLUMNS})
    return Result("Steady turn (nonlinear steady state)", TURN_COLUMNS, found)
