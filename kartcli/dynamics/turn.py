"""Steady turns in full, and the slopes of the handling lines through them.

A steady turn is fixed by its speed u and curvature ``q = 1/R = r/u``
(docs/model.md, "The steady turn in full"): the two balances

    C1 α1 + C2 α2 = m a_y,        a C1 α1 − b C2 α2 = −Mz2(u, q),

with ``a_y = u² q``, give the slip angles, and the kinematics the steer angle
``δ = l q + α1 − α2`` and sideslip ``β = b q − α2``. :func:`turn` finds
``(u, q)`` from any two of speed, radius, steer angle and lateral acceleration,
whatever the differential, and :func:`line_slopes` differentiates along a
manoeuvre's line through that point. Everything is vectorised.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, NamedTuple, TypeAlias

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

from kartcli.dynamics._arrays import finite_or_nan, scalar_or_array
from kartcli.dynamics.differential import (
    _viscous_factor,
    axle_moment,
    coupling_speed,
    slip_moment,
)
from kartcli.dynamics.errors import OperatingPointError
from kartcli.dynamics.parameters import ArrayLike, Differential, Kart, understeer_gradient_ordinary
from kartcli.dynamics.roots import bracketed_root
from kartcli.dynamics.stability import critical_speed
from kartcli.manoeuvre import Manoeuvre

Array: TypeAlias = "npt.NDArray[np.float64]"

#: The variables that place a steady turn, any two of them.
OPERATING = ("speed", "radius", "steer_angle", "lateral_acceleration")


class Turn(NamedTuple):
    """One steady turn (or an array of them), SI; NaN where it has no steady state.

    Signs as in docs/model.md ("Sign conventions"): a left turn has
    ``r, δ, R, a_y > 0`` and ``Mz2 < 0``.
    """

    speed: ArrayLike  #: u, m/s
    radius: ArrayLike  #: R = u / r, m (NaN in straight running)
    steer_angle: ArrayLike  #: δ, rad
    steering_wheel_angle: ArrayLike  #: steering ratio × δ, rad (NaN without a ratio)
    lateral_acceleration: ArrayLike  #: a_y = u r, m/s²
    yaw_rate: ArrayLike  #: r, rad/s
    lateral_velocity: ArrayLike  #: v, m/s
    sideslip: ArrayLike  #: β = v / u, rad
    front_slip_angle: ArrayLike  #: α1, rad
    rear_slip_angle: ArrayLike  #: α2, rad
    front_lateral_force: ArrayLike  #: Fy1 = C1 α1, N
    rear_lateral_force: ArrayLike  #: Fy2 = C2 α2, N
    locked_axle_moment: ArrayLike  #: Mz2, N m
    inner_rear_longitudinal_force: ArrayLike  #: Fx2/2 + |Mz2|/t2, N
    outer_rear_longitudinal_force: ArrayLike  #: Fx2/2 − |Mz2|/t2, N
    tractive_force: ArrayLike  #: Fx2 = Fy1 δ − m v r, N
    axle_scrub_power: ArrayLike  #: P = −Mz2 r, W
    slipping: npt.NDArray[np.bool_]  #: a clutch differential slips
    exists: npt.NDArray[np.bool_]  #: a steady turn that can be held (below its critical speed)


def locked_axle_coefficient_of_spool(kart: Kart) -> ArrayLike:
    """``KR = Cx2 t2² (1/C1 + 1/C2) / (4 l)``, m: the coefficient of the axle when locked."""
    return kart.Cx2 * kart.t2**2 * (1 / kart.C1 + 1 / kart.C2) / (4 * kart.l)


def _K0(kart: Kart) -> npt.NDArray[np.float64]:
    """K0, rad/(m/s²), as an array."""
    return np.asarray(understeer_gradient_ordinary(kart))


def _compliance(kart: Kart) -> npt.NDArray[np.float64]:
    """``(1/C1 + 1/C2) / l``, rad/(N m): α1 − α2 per unit of −Mz2."""
    return np.asarray((1 / kart.C1 + 1 / kart.C2) / kart.l, dtype=float)


def _slip_offset(kart: Kart) -> Any:
    """``KR / R_lock = (1/C1 + 1/C2) Tp t2 / (2 R0 l)``, rad: the α1 − α2 a slipping clutch adds."""
    return _compliance(kart) * np.asarray(slip_moment(kart), dtype=float)


def _slips(kart: Kart, q: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
    """Whether a clutch slips at curvature q: the locked demand exceeds the preload's moment."""
    return np.asarray(axle_moment(kart, 1.0, q)[1])


def _lambda(kart: Kart, u: npt.NDArray[np.float64]) -> tuple[Array, Array]:
    return _viscous_factor(np.asarray(coupling_speed(kart), dtype=float), u)


# ---- the operating point (u, q) from two of its variables ------------------------------


def _speed_steer(kart: Kart, u: Array, delta: Array) -> Array:
    """q at speed u and steer δ: ``δ = (l + KR_e + K0 u²) q`` branch by branch."""
    KR = np.asarray(locked_axle_coefficient_of_spool(kart), dtype=float)
    K0 = _K0(kart)
    if kart.differential is Differential.CLUTCH:
        locked_D = kart.l + KR + K0 * u**2
        open_D = kart.l + K0 * u**2
        with np.errstate(divide="ignore", invalid="ignore"):
            q_locked = delta / locked_D
            q_slipping = (delta - np.sign(delta) * _slip_offset(kart)) / open_D
        locked = ~_slips(kart, q_locked) & (locked_D > 0)
        slipping = _slips(kart, q_slipping) & (np.sign(q_slipping) == np.sign(delta)) & (open_D > 0)
        return np.where(locked, q_locked, np.where(slipping, q_slipping, np.nan))
    factor: Any = {Differential.LOCKED: 1.0, Differential.OPEN: 0.0}.get(kart.differential)
    if factor is None:
        factor = _lambda(kart, u)[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(delta / (kart.l + factor * KR + K0 * u**2))


def _steer_lateral(kart: Kart, delta: Array, a_y: Array) -> tuple[Array, Array]:
    """(u, q) at steer δ and lateral acceleration a_y: ``δ − K0 a_y = l q + h(u, q)``."""
    KR = np.asarray(locked_axle_coefficient_of_spool(kart), dtype=float)
    w = delta - _K0(kart) * a_y
    with np.errstate(divide="ignore", invalid="ignore"):
        if kart.differential is Differential.VISCOUS:
            # l + λ(u) KR = W u² with W = w / a_y: the left side over u² falls from ∞ to 0
            W = np.where(w / a_y > 0, w / a_y, np.nan)

            def balance(u: Array) -> tuple[Array, Array]:
                factor, slope = _lambda(kart, u)
                return kart.l + factor * KR - W * u**2, slope * KR - 2 * W * u

            # the ends solve it at λ = 0 and λ = 1: met there, up to rounding
            u = bracketed_root(
                balance,
                np.sqrt(kart.l / W),
                np.sqrt((kart.l + KR) / W),
                unbracketed="nearer end",
            )
            return u, a_y / u**2
        if kart.differential is Differential.CLUTCH:
            q_locked = w / (kart.l + KR)
            q_slipping = (w - np.sign(w) * _slip_offset(kart)) / kart.l
            slipping = _slips(kart, q_slipping) & (np.sign(q_slipping) == np.sign(w))
            q = np.where(~_slips(kart, q_locked), q_locked, np.where(slipping, q_slipping, np.nan))
        else:
            q = w / (kart.l + (KR if kart.differential is Differential.LOCKED else 0.0))
        u_squared = a_y / q
        return np.sqrt(np.where(u_squared > 0, u_squared, np.nan)), np.asarray(q)


def _radius_steer(kart: Kart, q: Array, delta: Array, root: str) -> Array:
    """u at curvature q and steer δ: ``δ / q = l + KR_e(u) + K0 u²``.

    Only a viscous coupling makes ``KR_e`` depend on u. With ``K0 < 0`` the
    right side then rises and falls, and a radius and steer may be held at two
    speeds: ``root`` picks the ``"low"`` or the ``"high"`` one.
    """
    K0 = _K0(kart)
    with np.errstate(divide="ignore", invalid="ignore"):
        target = delta / q
        if kart.differential is not Differential.VISCOUS:
            h = -_compliance(kart) * axle_moment(kart, 1.0, q)[0]
            u_squared = (delta - kart.l * q - h) / (K0 * q)
            u = np.sqrt(np.where(u_squared > 0, u_squared, np.nan))
            return np.asarray(u if root == "low" else np.full_like(u, np.nan))
    return _viscous_radius_steer(kart, target, root)


def _viscous_radius_steer(kart: Kart, target: Array, root: str) -> Array:
    """The speed at which ``D(u) = l + λ(u) KR + K0 u²`` equals ``target = δ/q`` (m).

    ``D`` is concave (λ is) with ``D(0) = l``. With ``K0 > 0`` it rises for
    ever: one root when ``target > l``. With ``K0 = 0`` it rises to ``l + KR``
    and ``λ = (target − l)/KR`` in closed form. With ``K0 < 0`` it peaks at
    ``u_peak`` and falls to zero at the critical speed: a target in
    ``(l, D(u_peak)]`` is met on each side of the peak (``"low"`` and
    ``"high"``), one in ``(0, l]`` only beyond it (the ``"low"`` root, the one there is).
    """

    KR = np.asarray(locked_axle_coefficient_of_spool(kart), dtype=float)
    K0, l = _K0(kart), np.asarray(kart.l, dtype=float)  # noqa: E741
    s = np.asarray(coupling_speed(kart), dtype=float)
    crit = np.asarray(critical_speed(kart), dtype=float)
    shape = np.broadcast(target, K0, KR, s, l, crit).shape
    target, K0, KR, s, l, crit = (  # noqa: E741
        np.broadcast_to(x, shape) for x in (target, K0, KR, s, l, crit)
    )

    def excess(u: Array) -> tuple[Array, Array]:
        factor, slope = _viscous_factor(s, u)
        return l + factor * KR + K0 * u**2 - target, slope * KR + 2 * K0 * u

    def rise(u: Array) -> tuple[Array, Array]:
        # D′(u) = KR s/(u + s)² + 2 K0 u, and D″(u) = −2 KR s/(u + s)³ + 2 K0
        _, slope = _viscous_factor(s, u)
        with np.errstate(invalid="ignore"):
            bend = np.where(np.isinf(s), 0.0, -2 * slope * KR / (u + s))
        return slope * KR + 2 * K0 * u, bend + 2 * K0

    with np.errstate(divide="ignore", invalid="ignore"):
        falling = K0 < 0
        # D′(u) ≤ KR/s + 2 K0 u, which is zero at KR / (2 |K0| s): the peak is below that
        bound = np.where(falling & (KR > 0) & np.isfinite(s), KR / (-2 * K0 * s), 0.0)
        # the ends of these brackets are where D′ or D − target vanish in a limit (u = 0,
        # the peak, the critical speed): a root met there is an end, up to rounding
        peak = np.where(
            bound > 0, bracketed_root(rise, np.zeros(shape), bound, unbracketed="nearer end"), 0.0
        )
        reachable = falling & (excess(peak)[0] >= 0)
        twice = reachable & (target > l)
        beyond = falling & (target > 0) & (target <= l)
        if root == "high":
            return bracketed_root(
                excess, np.where(twice, peak, np.nan), crit, unbracketed="nearer end"
            )
        rising = (K0 > 0) & (target > l)
        rising_end = np.sqrt(np.maximum(target - l, 0.0) / K0)
        low = np.where(rising, 0.0, np.where(twice, 0.0, np.where(beyond, peak, np.nan)))
        high = np.where(rising, rising_end, np.where(twice, peak, crit))
        u = bracketed_root(excess, low, high, unbracketed="nearer end")
        fraction = (target - l) / KR
        flat = np.where((fraction > 0) & (fraction < 1), s * fraction / (1 - fraction), np.nan)
        return np.where(K0 == 0, flat, u)


def _operating_point(
    kart: Kart, given: Mapping[str, ArrayLike], root: str = "low"
) -> tuple[Array, Array]:
    """(u, q) from exactly two operating variables (SI); NaN where no turn has them."""
    names = tuple(name for name in OPERATING if name in given)
    if len(names) != 2:
        got = ", ".join(names) or "none"
        raise ValueError(f"a steady turn is placed by two of {', '.join(OPERATING)}; got {got}")
    values = {name: np.asarray(given[name], dtype=float) for name in names}
    u: Any = values.get("speed")
    q: Any = None
    with np.errstate(divide="ignore", invalid="ignore"):
        if "radius" in values:
            q = 1 / values["radius"]
        match names:
            case ("speed", "radius"):
                pass
            case ("speed", "lateral_acceleration"):
                q = values["lateral_acceleration"] / u**2
            case ("speed", "steer_angle"):
                q = _speed_steer(kart, u, values["steer_angle"])
            case ("radius", "lateral_acceleration"):
                u_squared = values["lateral_acceleration"] / q
                u = np.sqrt(np.where(u_squared > 0, u_squared, np.nan))
            case ("radius", "steer_angle"):
                u = _radius_steer(kart, q, values["steer_angle"], root)
            case ("steer_angle", "lateral_acceleration"):
                u, q = _steer_lateral(kart, values["steer_angle"], values["lateral_acceleration"])
    assert u is not None and q is not None
    u, q = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(q, dtype=float))
    return np.where(u > 0, u, np.nan), np.where(u > 0, q, np.nan)


def _effective_coefficient(kart: Kart, u: Array, slipping: npt.NDArray[np.bool_]) -> Any:
    """KR_e: the locked axle's coefficient as the differential passes it on at u (docs/model.md,
    "Differentials"): the slope of ``α1 − α2`` in q at fixed u, and its stability."""
    KR = np.asarray(locked_axle_coefficient_of_spool(kart), dtype=float)
    match kart.differential:
        case Differential.LOCKED:
            return KR + 0 * u
        case Differential.OPEN:
            return 0 * KR * u
        case Differential.VISCOUS:
            return _lambda(kart, u)[0] * KR
        case Differential.CLUTCH:
            return np.where(slipping, 0.0, KR) + 0 * u


def turn(
    kart: Kart,
    *,
    speed: ArrayLike | None = None,
    radius: ArrayLike | None = None,
    steer_angle: ArrayLike | None = None,
    lateral_acceleration: ArrayLike | None = None,
    root: str = "low",
    unstable: bool = False,
) -> Turn:
    """The steady turn placed by exactly two of its operating variables, every quantity.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray, optional
        Forward speed u, m/s (positive).
    radius : float or ndarray, optional
        Turn radius R, m; positive to the left.
    steer_angle : float or ndarray, optional
        Front road-wheel angle δ, rad.
    lateral_acceleration : float or ndarray, optional
        a_y, m/s².
    root : {"low", "high"}
        A viscous coupling with ``K0 < 0`` can hold a radius and steer angle at
        two speeds; ``"high"`` gives the faster (NaN where there is one or none).
    unstable : bool
        Also give the steady states of the equations that cannot be held (at
        or above the branch's critical speed), with ``exists`` false.

    Returns
    -------
    Turn
        NaN throughout where the variables give no turn that can be held: no
        real solution (a radius and steer that need an imaginary speed), or
        one at or above the critical speed of the branch it is on (the locked
        kart's, or for a slipping clutch the ordinary vehicle's).

    Raises
    ------
    ValueError
        Unless exactly two variables are given.
    """
    given = {
        name: value
        for name, value in zip(
            OPERATING, (speed, radius, steer_angle, lateral_acceleration), strict=True
        )
        if value is not None
    }
    u, q = _operating_point(kart, given, root)
    Mz2, slipping = axle_moment(kart, u, q)
    KR_e = _effective_coefficient(kart, u, slipping)
    K0 = _K0(kart)
    exists = np.isfinite(u) & np.isfinite(q) & (kart.l + KR_e + K0 * u**2 > 0)
    m, a, b, l = kart.m, kart.a, kart.b, kart.l  # noqa: E741
    solved = np.isfinite(u) & np.isfinite(q)
    nan = np.where(exists | (unstable & solved), 1.0, np.nan)
    # + 0.0: an open axle's moment is 0, not the −0 of −Cx2 t2² q / 4 with Cx2 = 0
    u, q, Mz2 = u * nan, q * nan, Mz2 * nan + 0.0
    r = u * q
    a_y = u * r
    alpha_1 = (m * b * a_y - Mz2) / (l * kart.C1)
    alpha_2 = (m * a * a_y + Mz2) / (l * kart.C2)
    delta = l * q + alpha_1 - alpha_2
    v = b * r - u * alpha_2
    front = kart.C1 * alpha_1
    Fx2 = front * delta - m * v * r
    t2 = np.asarray(kart.t2, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        difference = np.where(t2 > 0, 2 * np.abs(Mz2) / t2, 0.0 * Mz2)
        R = finite_or_nan(1 / q)
    # the given variables are reported as given, not as recomputed
    shown = {
        "speed": u,
        "radius": np.asarray(R),
        "steer_angle": delta,
        "lateral_acceleration": a_y,
    }
    for name, value in given.items():
        shown[name] = np.broadcast_to(np.asarray(value, dtype=float), u.shape) * nan
    return Turn(
        speed=scalar_or_array(shown["speed"]),
        radius=scalar_or_array(shown["radius"]),
        steer_angle=scalar_or_array(shown["steer_angle"]),
        steering_wheel_angle=scalar_or_array(kart.steering_ratio * shown["steer_angle"]),
        lateral_acceleration=scalar_or_array(shown["lateral_acceleration"]),
        yaw_rate=scalar_or_array(r),
        lateral_velocity=scalar_or_array(v),
        sideslip=scalar_or_array(b * q - alpha_2),
        front_slip_angle=scalar_or_array(alpha_1),
        rear_slip_angle=scalar_or_array(alpha_2),
        front_lateral_force=scalar_or_array(front),
        rear_lateral_force=scalar_or_array(kart.C2 * alpha_2),
        locked_axle_moment=scalar_or_array(Mz2),
        inner_rear_longitudinal_force=scalar_or_array(Fx2 / 2 + difference / 2),
        outer_rear_longitudinal_force=scalar_or_array(Fx2 / 2 - difference / 2),
        tractive_force=scalar_or_array(Fx2),
        axle_scrub_power=scalar_or_array(-Mz2 * r + 0.0),
        slipping=np.asarray(slipping & exists),
        exists=np.asarray(exists),
    )


# ---- slopes along a manoeuvre's line ----------------------------------------------------


class LineSlopes(NamedTuple):
    """Slopes of a manoeuvre's handling line at a point on it, SI (docs/model.md,
    "Gradients along a curved line"); NaN where they do not exist."""

    understeer_gradient: ArrayLike  #: K = d(α1 − α2)/d a_y, rad/(m/s²)
    intercept: ArrayLike  #: α1 − α2 − K a_y: the tangent's α1 − α2 at a_y = 0, rad
    sideslip_gradient: ArrayLike  #: dβ/d a_y, rad/(m/s²)
    steer_angle_gradient: ArrayLike  #: dδ/d a_y, rad/(m/s²)


def _along(
    manoeuvre: Manoeuvre,
    u: Array,
    stiffness: Array,
    slope: Array,
    kart: Kart,
) -> tuple[Array, Array, Array]:
    """dG/da_y, dβ/da_y and dδ/da_y along the manoeuvre, G = α1 − α2.

    At fixed u the axle moment is ``Mz2 = −k(u) q`` with ``k = KR_e / c``
    (``c = (1/C1 + 1/C2)/l``), so every quantity is ``q`` times a function of
    u; their partials are written per unit q (``F̃_u = F_u / q``) and q cancels.
    Moving along the line by ``(du, dq)``: constant speed ``(0, 1)``, constant
    radius ``(1, 0)``, constant steer ``(δ_q, −δ̃_u)`` (so that δ stays put):
    ``dF/da_y = (F̃_u du + F_q dq) / (Ã_u du + A_q dq)`` with ``a_y = u² q``.

    ``stiffness`` is KR_e(u) (m) and ``slope`` its derivative in u (s).
    """
    m, a, b, l, C2 = kart.m, kart.a, kart.b, kart.l, kart.C2  # noqa: E741
    K0 = _K0(kart)
    c = _compliance(kart)
    G_u, G_q = 2 * K0 * u + slope, K0 * u**2 + stiffness
    # β = b q − α2, α2 = (m a u² q − k q)/(l C2), k = KR_e / c
    beta_u = -(2 * m * a * u - slope / c) / (l * C2)
    beta_q = b - (m * a * u**2 - stiffness / c) / (l * C2)
    delta_u, delta_q = G_u, l + G_q
    A_u, A_q = 2 * u, u**2
    with np.errstate(divide="ignore", invalid="ignore"):
        match manoeuvre:
            case Manoeuvre.CONSTANT_SPEED:
                return G_q / A_q, beta_q / A_q, delta_q / A_q
            case Manoeuvre.CONSTANT_RADIUS:
                return G_u / A_u, beta_u / A_u, delta_u / A_u
            case Manoeuvre.CONSTANT_STEER:
                run = A_u * delta_q - A_q * delta_u
                return (
                    (G_u * delta_q - G_q * delta_u) / run,
                    (beta_u * delta_q - beta_q * delta_u) / run,
                    np.zeros_like(run),
                )


def _locked_along(
    manoeuvre: Manoeuvre, u: Array | None, KR_e: Array, kart: Kart
) -> tuple[Array, Array, Array]:
    """:func:`_along` for a speed-independent ``KR_e``, where only constant speed needs u.

    Constant radius: ``K = K0``, ``dβ/da_y = −m a/(l C2)``, ``dδ/da_y = K0``.
    Constant steer: ``K = K0 l/(l + KR_e)``, ``dq/da_y = −K/l``,
    ``dβ/da_y = (b + k/(l C2)) dq/da_y − m a/(l C2)``, ``dδ/da_y = 0``.
    """
    m, a, b, l, C2 = kart.m, kart.a, kart.b, kart.l, kart.C2  # noqa: E741
    K0 = _K0(kart)
    k = KR_e / _compliance(kart)
    if manoeuvre is Manoeuvre.CONSTANT_SPEED:
        assert u is not None
        return _along(manoeuvre, u, KR_e, 0 * KR_e, kart)
    if manoeuvre is Manoeuvre.CONSTANT_RADIUS:
        zero = 0 * KR_e
        return K0 + zero, -m * a / (l * C2) + zero, K0 + zero
    K = K0 * l / (l + KR_e)
    dq = -K / l
    return K, (b + k / (l * C2)) * dq - m * a / (l * C2), 0 * K


def _point_for_line(
    kart: Kart, manoeuvre: Manoeuvre, given: dict[str, Array]
) -> tuple[Array | None, Array | None]:
    """(u, q) of the point on the manoeuvre's line, as far as the given values fix it.

    Two values place the point (the held one first, then lateral acceleration,
    speed, radius, steer angle); one gives only its own coordinate.
    """
    order = (manoeuvre.held, "lateral_acceleration", "speed", "radius", "steer_angle")
    chosen = [name for name in dict.fromkeys(order) if name in given][:2]
    if len(chosen) == 2:
        return _operating_point(kart, {name: given[name] for name in chosen})
    u = np.asarray(given["speed"], dtype=float) if chosen == ["speed"] else None
    with np.errstate(divide="ignore"):
        q = 1 / np.asarray(given["radius"], dtype=float) if chosen == ["radius"] else None
    return u, q


def line_slopes(
    kart: Kart,
    manoeuvre: Manoeuvre | str,
    *,
    speed: ArrayLike | None = None,
    radius: ArrayLike | None = None,
    steer_angle: ArrayLike | None = None,
    lateral_acceleration: ArrayLike | None = None,
    figure: str = "the understeer gradient",
) -> LineSlopes:
    """K, the tangent's intercept, dβ/d a_y and dδ/d a_y along a manoeuvre's line, SI.

    A locked or open differential makes every line straight, so its slopes
    need only what their closed forms do (the speed at constant speed). A
    viscous coupling bends every line (its ``KR_e = λ(u) KR`` changes with
    speed) and needs the point's speed, from ``speed`` or from two of the
    other variables; a clutch kinks the constant-speed and constant-steer
    lines where they cross ``R_lock`` and needs to know which side the point
    is on. The intercept needs the point's curvature too, except at constant
    speed, whose line through the origin is straight at fixed u.

    Raises
    ------
    OperatingPointError
        Naming the variables that would place the point, when it is not placed enough.
    ValueError
        For an unknown manoeuvre.
    """
    manoeuvre = Manoeuvre.parse(manoeuvre)
    given = {
        name: np.asarray(value, dtype=float)
        for name, value in zip(
            OPERATING, (speed, radius, steer_angle, lateral_acceleration), strict=True
        )
        if value is not None
    }
    u, q = _point_for_line(kart, manoeuvre, given)
    KR = np.asarray(locked_axle_coefficient_of_spool(kart), dtype=float)
    kind = kart.differential
    if manoeuvre is Manoeuvre.CONSTANT_SPEED and u is None:
        raise OperatingPointError(figure, f"of {manoeuvre.value}", ("speed",))
    needs = _NEEDS.get((kind, manoeuvre))
    if needs is not None and (u if kind is Differential.VISCOUS else q) is None:
        why = f"of {manoeuvre.value} with a {kind.value} differential"
        raise OperatingPointError(figure, why, needs)
    delta_given = given.get("steer_angle")
    if kind is Differential.VISCOUS:
        assert u is not None
        factor, dfactor = _lambda(kart, u)
        K, beta, delta = _along(manoeuvre, u, factor * KR, dfactor * KR, kart)
        intercept = _intercept(kart, manoeuvre, u, q, K, factor * KR)
    elif kind is Differential.CLUTCH and q is not None:
        slipping = _slips(kart, q)
        held = _locked_along(manoeuvre, u, KR + 0 * q, kart)
        free = _locked_along(manoeuvre, u, 0 * KR + 0 * q, kart)
        K, beta, delta = (np.where(slipping, f, h) for f, h in zip(free, held, strict=True))
        intercept = np.where(
            slipping,
            np.sign(q) * _slip_offset(kart),
            _locked_intercept(kart, manoeuvre, KR + 0 * q, q, delta_given),
        )
    else:
        # locked, open, or a clutch at constant radius without R: slopes alike either side
        KR_e = 0 * KR if kind is Differential.OPEN else KR
        K, beta, delta = _locked_along(manoeuvre, u, KR_e, kart)
        intercept = _locked_intercept(kart, manoeuvre, KR_e, q, delta_given)
        if kind is Differential.CLUTCH:
            intercept = np.full(np.shape(K), np.nan)
    return LineSlopes(
        understeer_gradient=finite_or_nan(K),
        intercept=finite_or_nan(intercept),
        sideslip_gradient=finite_or_nan(beta),
        steer_angle_gradient=finite_or_nan(delta),
    )


#: What places the point where a differential makes the slopes depend on it: a viscous
#: coupling needs the point's speed, a clutch which side of R_lock it is on.
_NEEDS = {
    (Differential.VISCOUS, Manoeuvre.CONSTANT_RADIUS): ("speed", "lateral_acceleration"),
    (Differential.VISCOUS, Manoeuvre.CONSTANT_STEER): ("speed", "lateral_acceleration"),
    (Differential.CLUTCH, Manoeuvre.CONSTANT_SPEED): ("lateral_acceleration", "radius"),
    (Differential.CLUTCH, Manoeuvre.CONSTANT_STEER): ("lateral_acceleration", "speed", "radius"),
}


def _locked_intercept(
    kart: Kart, manoeuvre: Manoeuvre, KR_e: Array, q: Array | None, delta: Array | None
) -> Array:
    """The intercept of a straight line: 0, ``KR_e q`` or ``KR_e δ / (KR_e + l)``; NaN when
    its radius or steer angle is not known."""
    if manoeuvre is Manoeuvre.CONSTANT_SPEED:
        return np.asarray(0 * KR_e)
    if manoeuvre is Manoeuvre.CONSTANT_RADIUS:
        return np.asarray(KR_e * q) if q is not None else np.asarray(np.nan + 0 * KR_e)
    if delta is None:
        return np.asarray(np.nan + 0 * KR_e)
    return np.asarray(KR_e * delta / (KR_e + kart.l))


def _intercept(
    kart: Kart, manoeuvre: Manoeuvre, u: Array, q: Array | None, K: Array, KR_e: Array
) -> Array:
    """``α1 − α2 − K a_y = q (K0 u² + KR_e − K u²)`` of a viscous coupling's curved line;
    zero at constant speed, whose line is straight at fixed u."""
    if manoeuvre is Manoeuvre.CONSTANT_SPEED:
        return np.asarray(0 * K)
    if q is None:
        return np.asarray(np.nan + 0 * K)
    return np.asarray(q * (_K0(kart) * u**2 + KR_e - K * u**2))
