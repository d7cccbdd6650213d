"""Steady-state cornering: understeer gradients, handling lines and gains.

The equations are those of docs/model.md, "Steady state". In any steady turn

    α1 − α2 = K0 a_y + KR / R,     δ = (l + KR) / R + K0 a_y,

so the locked axle acts like a longer, speed-independent wheelbase ``l + KR``.
A quantity that does not exist for a kart (a neutral-steer speed of an
understeering vehicle, say) is returned as NaN.

A differential scales the locked axle's moment (docs/model.md,
"Differentials"): figures of straight running and small steer use the
:func:`~kartcli.dynamics.differential.linearised` kart; where the handling line
bends (a viscous coupling) or kinks (a clutch), the gradients are the local
slopes of :func:`kartcli.dynamics.turn.line_slopes` at the operating point given.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any, NamedTuple, cast

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

from kartcli.dynamics._arrays import finite_or_nan, scalar_or_array
from kartcli.dynamics.differential import (
    axle_moment,
    coupling_speed,
    linearised,
    locking_factor,
    locking_factor_slope,
)
from kartcli.dynamics.errors import OperatingPointError
from kartcli.dynamics.parameters import (
    ArrayLike,
    Differential,
    Kart,
    understeer_gradient_ordinary,
)
from kartcli.dynamics.roots import bracketed_root
from kartcli.dynamics.turn import OPERATING, _operating_point, line_slopes, turn
from kartcli.manoeuvre import Manoeuvre

#: The differentials whose handling lines are straight: their gradients are closed forms.
_STRAIGHT = (Differential.LOCKED, Differential.OPEN)


def locked_axle_coefficient(
    kart: Kart,
    speed: ArrayLike | None = None,
    radius: ArrayLike | None = None,
    *,
    steer_angle: ArrayLike | None = None,
    lateral_acceleration: ArrayLike | None = None,
) -> ArrayLike:
    """``KR = Cx2 t2² (1/C1 + 1/C2) / (4 l)``, rad·m: the locked axle's extra wheelbase.

    With a differential, the part of it that acts at the operating point,
    ``KR_e = μ KR`` with ``μ = Mz2 / Mz2(locked)``: 0 for an open differential,
    ``λ(u)`` for a viscous coupling (needs ``speed``), and for a clutch 1 in
    turns at least ``R_lock`` wide and ``|R| / R_lock`` in tighter ones (needs
    ``radius``, or two operating variables that fix it). Then always
    ``α1 − α2 = K0 a_y + KR_e / R``.

    Raises
    ------
    OperatingPointError
        When a viscous coupling has no speed or a clutch no radius.
    """
    spool = kart.Cx2 * kart.t2**2 * (1 / kart.C1 + 1 / kart.C2) / (4 * kart.l)
    match kart.differential:
        case Differential.LOCKED:
            return spool
        case Differential.OPEN:
            return 0 * spool

    given = {
        name: value
        for name, value in zip(
            OPERATING, (speed, radius, steer_angle, lateral_acceleration), strict=True
        )
        if value is not None
    }
    why = f"with a {kart.differential.value} differential"
    if kart.differential is Differential.VISCOUS:
        u = speed if speed is not None or len(given) < 2 else _operating_point(kart, given)[0]
        if u is None:
            raise OperatingPointError("the locked-axle coefficient", why, ("speed",))
        return scalar_or_array(np.asarray(spool) * np.asarray(locking_factor(kart, u)))
    if radius is not None:
        q = 1 / np.asarray(radius, dtype=float)
    elif len(given) >= 2:
        q = _operating_point(kart, dict(list(given.items())[:2]))[1]
    else:
        raise OperatingPointError(
            "the locked-axle coefficient", why, ("radius", "lateral_acceleration")
        )
    moment = axle_moment(kart, 1.0, q)[0]
    demand = -np.asarray(kart.Cx2 * kart.t2**2, dtype=float) / 4 * q
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(demand != 0, moment / demand, 1.0)
    return scalar_or_array(np.asarray(spool) * share)


def understeer_gradient(
    kart: Kart,
    manoeuvre: Manoeuvre | str,
    speed: ArrayLike | None = None,
    *,
    radius: ArrayLike | None = None,
    steer_angle: ArrayLike | None = None,
    lateral_acceleration: ArrayLike | None = None,
) -> ArrayLike:
    """Understeer gradient ``K = d(α1 − α2)/d a_y`` of the given manoeuvre, rad/(m/s²).

    Parameters
    ----------
    kart : Kart
    manoeuvre : Manoeuvre or str
        A member or its spelling (``"constant-speed"``). Constant speed gives
        ``K0 + KR/u²``; constant radius ``K0``; constant steer angle
        ``K0 l / (KR + l)`` (docs/model.md, "Steady state").
    speed : float or ndarray, optional
        Forward speed u, m/s; needed for the constant-speed manoeuvre only,
        and by a viscous coupling in every manoeuvre.
    radius, steer_angle, lateral_acceleration : float or ndarray, optional
        The operating point on the line (m, rad, m/s²), for a differential
        whose line is curved or kinked there (docs/model.md, "Gradients along
        a curved line"); a locked or open axle ignores them.

    Raises
    ------
    ValueError
        For an unknown manoeuvre, or constant speed without a speed.
    OperatingPointError
        A ValueError: when the differential needs a point on the line that
        the values given do not fix.
    """
    if kart.differential not in _STRAIGHT:
        slopes = line_slopes(
            kart,
            manoeuvre,
            speed=speed,
            radius=radius,
            steer_angle=steer_angle,
            lateral_acceleration=lateral_acceleration,
        )
        return slopes.understeer_gradient
    kart = linearised(kart)
    K0 = understeer_gradient_ordinary(kart)
    KR = locked_axle_coefficient(kart)
    match Manoeuvre.parse(manoeuvre):
        case Manoeuvre.CONSTANT_SPEED:
            if speed is None:
                raise ValueError("the constant-speed understeer gradient needs a speed")
            return K0 + KR / np.square(speed)
        case Manoeuvre.CONSTANT_RADIUS:
            return K0 + 0 * KR
        case Manoeuvre.CONSTANT_STEER:
            return K0 * kart.l / (KR + kart.l)


def sideslip_gradient(
    kart: Kart,
    manoeuvre: Manoeuvre | str,
    speed: ArrayLike | None = None,
    *,
    radius: ArrayLike | None = None,
    steer_angle: ArrayLike | None = None,
    lateral_acceleration: ArrayLike | None = None,
) -> ArrayLike:
    """ISO 4138's sideslip angle gradient ``dβ/d a_y`` along the manoeuvre's line, rad/(m/s²).

    ``β = b/R − α2``: at constant radius ``−m a / (l C2)``; at constant speed
    ``b/u² − (m a − Cx2 t2²/(4u²)) / (l C2)`` for a locked axle (docs/model.md,
    "Gradients along a curved line"). Arguments and errors as
    :func:`understeer_gradient`.
    """

    return line_slopes(
        kart,
        manoeuvre,
        speed=speed,
        radius=radius,
        steer_angle=steer_angle,
        lateral_acceleration=lateral_acceleration,
        figure="the sideslip gradient",
    ).sideslip_gradient


def steering_wheel_angle_gradient(
    kart: Kart,
    manoeuvre: Manoeuvre | str,
    speed: ArrayLike | None = None,
    *,
    radius: ArrayLike | None = None,
    steer_angle: ArrayLike | None = None,
    lateral_acceleration: ArrayLike | None = None,
) -> ArrayLike:
    """ISO 4138's steering-wheel angle gradient, ``steering_ratio · dδ/d a_y`` along the
    manoeuvre's line, rad/(m/s²); NaN without a steering ratio.

    ``dδ/d a_y`` is ``K0`` at constant radius, ``(l + KR)/u² + K0`` at constant
    speed for a locked axle, and zero at constant steer, where δ is what is
    held. Arguments and errors as :func:`understeer_gradient`.
    """

    slope = line_slopes(
        kart,
        manoeuvre,
        speed=speed,
        radius=radius,
        steer_angle=steer_angle,
        lateral_acceleration=lateral_acceleration,
        figure="the steering-wheel angle gradient",
    ).steer_angle_gradient
    return scalar_or_array(np.asarray(kart.steering_ratio) * np.asarray(slope))


def handling_line_intercept(
    kart: Kart,
    manoeuvre: Manoeuvre | str,
    radius: ArrayLike | None = None,
    steer_angle: ArrayLike | None = None,
    *,
    speed: ArrayLike | None = None,
    lateral_acceleration: ArrayLike | None = None,
) -> ArrayLike:
    """``α1 − α2`` at zero lateral acceleration on the manoeuvre's handling line, rad.

    Zero for constant speed, ``KR / R`` for constant radius (R in m) and
    ``KR δ / (KR + l)`` for constant steer angle (δ in rad). Where a
    differential bends or kinks the line, the intercept of its tangent at the
    operating point, ``α1 − α2 − K a_y`` (docs/model.md, "Gradients along a
    curved line").

    Raises
    ------
    ValueError
        For an unknown manoeuvre, or a missing radius or steer angle.
    OperatingPointError
        A ValueError: when the differential needs a point the values do not fix.
    """
    if kart.differential not in _STRAIGHT:
        held = Manoeuvre.parse(manoeuvre).held
        if held != "speed" and {"radius": radius, "steer_angle": steer_angle}[held] is None:
            raise ValueError(
                f"the {Manoeuvre.parse(manoeuvre).value} handling line needs a "
                f"{held.replace('_', ' ')}"
            )
        slopes = line_slopes(
            kart,
            manoeuvre,
            speed=speed,
            radius=radius,
            steer_angle=steer_angle,
            lateral_acceleration=lateral_acceleration,
            figure="the intercept",
        )
        return slopes.intercept
    kart = linearised(kart)
    KR = locked_axle_coefficient(kart)
    match Manoeuvre.parse(manoeuvre):
        case Manoeuvre.CONSTANT_SPEED:
            return 0 * KR
        case Manoeuvre.CONSTANT_RADIUS:
            if radius is None:
                raise ValueError("the constant-radius handling line needs a radius")
            return cast(ArrayLike, KR / np.asarray(radius, dtype=float))
        case Manoeuvre.CONSTANT_STEER:
            if steer_angle is None:
                raise ValueError("the constant-steer handling line needs a steer angle")
            return cast(ArrayLike, KR * np.asarray(steer_angle, dtype=float) / (KR + kart.l))


def neutral_steer_speed(kart: Kart) -> ArrayLike:
    """Speed below which the kart understeers in the constant-speed manoeuvre, m/s.

    ``u* = √(−KR / K0)``; it exists only when the ordinary vehicle oversteers
    (``a C1 > b C2``) and the locked axle acts (``KR > 0``), NaN otherwise.
    A clutch is the locked kart's at small lateral acceleration; a viscous
    coupling's ``K0 + λ(u) KR / u² = 0`` is the quadratic
    ``K0 u² + K0 s u + KR = 0``, whose positive root is
    ``u* = 2 (KR/|K0|) / (s + √(s² + 4 KR/|K0|))`` (docs/model.md,
    "Speeds with a viscous coupling").
    """
    if kart.differential is Differential.VISCOUS:
        return _viscous_neutral_steer_speed(kart)
    kart = linearised(kart)
    K0 = np.asarray(understeer_gradient_ordinary(kart))
    KR = np.asarray(locked_axle_coefficient(kart))
    exists = (K0 < 0) & (KR > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return scalar_or_array(np.where(exists, np.sqrt(-KR / K0), np.nan))


def _viscous_neutral_steer_speed(kart: Kart) -> ArrayLike:
    K0 = np.asarray(understeer_gradient_ordinary(kart))
    KR = np.asarray(locked_axle_coefficient(replace(kart, differential=Differential.LOCKED)))
    s = np.asarray(coupling_speed(kart), dtype=float)
    exists = (K0 < 0) & (KR > 0) & np.isfinite(s)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = -KR / K0
        # the root without cancellation: s ≫ √ratio as the coupling weakens
        u = 2 * ratio / (s + np.sqrt(s**2 + 4 * ratio))
        return scalar_or_array(np.where(exists, u, np.nan))


def characteristic_speed(kart: Kart) -> ArrayLike:
    """Speed of maximum yaw-rate gain, ``u_ch = √((l + KR) / K0)``, m/s; NaN unless K0 > 0.

    A clutch is the locked kart's (small steer), an open differential the
    ordinary vehicle's. With a viscous coupling the gain ``u / D(u)``,
    ``D = l + λ(u) KR + K0 u²``, is largest where ``D = u D′``, i.e.
    ``K0 u² = l + λ(u)² KR`` (as ``λ − u λ′ = λ²``): its one root lies
    between the open and the locked ``u_ch`` (docs/model.md, "Speeds with a
    viscous coupling").
    """
    if kart.differential is Differential.VISCOUS:
        return _viscous_characteristic_speed(kart)
    kart = linearised(kart)
    K0 = np.asarray(understeer_gradient_ordinary(kart))
    KR = locked_axle_coefficient(kart)
    with np.errstate(divide="ignore", invalid="ignore"):
        return scalar_or_array(np.where(K0 > 0, np.sqrt((kart.l + KR) / K0), np.nan))


def _viscous_characteristic_speed(kart: Kart) -> ArrayLike:
    K0 = np.asarray(understeer_gradient_ordinary(kart))
    KR = np.asarray(locked_axle_coefficient(replace(kart, differential=Differential.LOCKED)))
    l = np.asarray(kart.l, dtype=float)  # noqa: E741

    def stationary(u: npt.NDArray[np.float64]) -> tuple[Any, Any]:
        factor = np.asarray(locking_factor(kart, u))
        slope = np.asarray(locking_factor_slope(kart, u))
        return K0 * u**2 - l - KR * factor**2, 2 * K0 * u - 2 * KR * factor * slope

    with np.errstate(divide="ignore", invalid="ignore"):
        low = np.where(K0 > 0, np.sqrt(l / K0), np.nan)
        high = np.where(K0 > 0, np.sqrt((l + KR) / K0), np.nan)
    # the ends are the open (λ = 0) and locked (λ = 1) u_ch: met there, up to rounding
    return scalar_or_array(bracketed_root(stationary, low, high, unbracketed="nearer end"))


def _steady_denominator(kart: Kart, speed: ArrayLike) -> ArrayLike:
    """``l + KR + K0 u²``, m: zero at the critical speed, where the gains diverge; with
    ``λ(u) Cx2`` for ``Cx2`` (small steer: a clutch is locked)."""
    kart = linearised(kart, speed)
    return (
        kart.l
        + locked_axle_coefficient(kart)
        + understeer_gradient_ordinary(kart) * np.square(speed)
    )


def yaw_rate_gain(kart: Kart, speed: ArrayLike) -> ArrayLike:
    """Steady-state yaw-rate gain ``r/δ = u / (l + KR + K0 u²)``, 1/s.

    Infinite gains at the critical speed come back as NaN.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return finite_or_nan(np.asarray(speed) / _steady_denominator(kart, speed))


def lateral_acceleration_gain(kart: Kart, speed: ArrayLike) -> ArrayLike:
    """Steady-state lateral-acceleration gain ``a_y/δ = u² / (l + KR + K0 u²)``, m/s² per rad."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return finite_or_nan(np.square(speed) / _steady_denominator(kart, speed))


class SteadyTurn(NamedTuple):
    """A steady turn at constant speed and steer angle (SI; docs/model.md, "Steady state")."""

    speed: ArrayLike  #: u, m/s
    steer_angle: ArrayLike  #: δ, rad
    lateral_velocity: ArrayLike  #: v, m/s
    yaw_rate: ArrayLike  #: r, rad/s
    radius: ArrayLike  #: R = u / r, m
    lateral_acceleration: ArrayLike  #: a_y = u r, m/s²
    front_slip_angle: ArrayLike  #: α1, rad
    rear_slip_angle: ArrayLike  #: α2, rad
    locked_axle_moment: ArrayLike  #: Mz2, N m
    tractive_force: ArrayLike  #: Fx2 = Fy1 δ − m v r, N
    scrub_power: ArrayLike  #: P = −Mz2 r, W


def steady_turn(kart: Kart, speed: ArrayLike, steer_angle: ArrayLike) -> SteadyTurn:
    """Solve the steady state ``w = −A⁻¹ B δ`` in closed form.

    From ``δ = (l + KR)/R + K0 a_y`` the yaw rate is ``r = δ · yaw_rate_gain``;
    the rear slip angle follows from the yaw balance
    ``a C1 α1 − b C2 α2 = −Mz2`` together with ``C1 α1 + C2 α2 = m a_y``, and
    the kinematics ``α2 = −(v − b r)/u`` give v. A viscous coupling is the
    locked kart with ``λ(u) Cx2``; a clutch is solved branch by branch by
    :func:`kartcli.dynamics.turn.turn`, NaN where no steady turn can be held.
    """
    u = np.asarray(speed, dtype=float)
    delta = np.asarray(steer_angle, dtype=float)
    if kart.differential is Differential.CLUTCH:
        full = turn(kart, speed=u, steer_angle=delta)
        return SteadyTurn(
            speed=full.speed,
            steer_angle=full.steer_angle,
            lateral_velocity=full.lateral_velocity,
            yaw_rate=full.yaw_rate,
            radius=full.radius,
            lateral_acceleration=full.lateral_acceleration,
            front_slip_angle=full.front_slip_angle,
            rear_slip_angle=full.rear_slip_angle,
            locked_axle_moment=full.locked_axle_moment,
            tractive_force=full.tractive_force,
            scrub_power=full.axle_scrub_power,
        )
    kart = linearised(kart, u)
    r = delta * yaw_rate_gain(kart, u)
    a_y = u * r
    Mz2 = -kart.Cx2 * kart.t2**2 * r / (4 * u)
    alpha_2 = (kart.a * kart.m * a_y + Mz2) / (kart.l * kart.C2)
    alpha_1 = (kart.m * a_y - kart.C2 * alpha_2) / kart.C1
    v = kart.b * r - u * alpha_2
    with np.errstate(divide="ignore"):
        R = finite_or_nan(u / r)
    return SteadyTurn(
        speed=scalar_or_array(u),
        steer_angle=scalar_or_array(delta),
        lateral_velocity=v,
        yaw_rate=r,
        radius=R,
        lateral_acceleration=a_y,
        front_slip_angle=alpha_1,
        rear_slip_angle=alpha_2,
        locked_axle_moment=Mz2,
        tractive_force=kart.C1 * alpha_1 * delta - kart.m * v * r,
        scrub_power=-Mz2 * r,
    )
