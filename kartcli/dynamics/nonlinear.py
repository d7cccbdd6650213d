"""The nonlinear steady state: four Magic Formula tyres, load transfer, the locked
axle and inner-wheel lift (docs/model.md, "Nonlinear steady state").

A planar rigid kart with its wheels at ``x = a`` (front), ``x = −b`` (rear) and
``y = ±t1/2``, ``±t2/2``, in steady cornering at forward speed ``u``, lateral
velocity ``v`` and yaw rate ``r``. The unknowns of an equilibrium are
``z = (u, v, r, δ, ε)``, where ``w = u (1 + ε)`` is the peripheral speed of the
locked rear axle's wheels. Three balances (longitudinal, lateral, yaw) and two
given operating variables (any two of speed, radius, steer, lateral
acceleration) fix them.

Equilibria are found by continuation from straight running, a = 0: the given
variables other than speed are moved from zero to their values in steps, each
solved by Newton's method from the last, the step halved where it fails. A
branch that cannot be followed further has reached its fold (the grip limit)
or the kart tips. Newton's Jacobians are forward differences of the one statement
of each equation; the stability matrix, an output, is taken by the complex step, so
it is exact to rounding.

Every function is vectorised over points (lanes): the kart's numeric fields
may be arrays that broadcast against the points, so a sweep of setups is one
call.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from enum import IntEnum, StrEnum
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from kartcli.dynamics.magic_formula import MagicFormulaTyre
from kartcli.dynamics.parameters import ArrayLike, Kart
from kartcli.dynamics.stability import Modes

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = [
    "Equilibrium",
    "Handling",
    "Limit",
    "LimitBehaviour",
    "NonlinearKart",
    "Status",
    "handling",
    "limit",
    "linear_kart",
    "linear_stiffnesses",
    "state_matrix",
    "steady_turn",
]

#: Standard gravity, m/s² (the static loads of kartcli's tyre blocks use it).
STANDARD_GRAVITY = 9.80665

#: Newton's method: iterations per step and the residual (relative to the weight) it stops at.
NEWTON_ITERATIONS = 12
NEWTON_TOLERANCE = 1e-12
#: Continuation: first step and smallest step, as shares of the way to the target.
FIRST_STEP = 0.05
MAX_STEP = 0.2
SMALLEST_STEP = 1e-6
#: Toward an estimated fold, a step goes at most this share of the way.
FOLD_APPROACH = 0.7
#: The complex step, relative to each unknown's scale (the stability matrix).
COMPLEX_STEP = 1e-30
#: The forward difference, relative to each unknown's scale (Newton's Jacobians).
DIFFERENCE_STEP = 1e-7
#: A stalled branch is at a fold when its Jacobian is this close to singular
#: (smallest singular value over largest, unknowns and residuals scaled).
FOLD_CONDITION = 1e-2


@dataclass(frozen=True)
class NonlinearKart:
    """A kart for the nonlinear steady state, SI.

    Parameters
    ----------
    m : float or ndarray
        Mass of kart and driver, kg.
    J : float or ndarray
        Yaw moment of inertia about the vertical through G, kg m².
    a, b : float or ndarray
        Distance of G from the front and from the rear axle, m.
    t1, t2 : float or ndarray
        Front and rear track, m.
    h : float or ndarray
        Height of G above the ground, m.
    roll_share : float or ndarray
        λ, the share of the roll moment ``m a_y h`` the rear axle carries (0 to 1).
    front, rear : MagicFormulaTyre
        Each axle's tyre (both tyres of an axle alike).
    drag_area : float or ndarray
        ``CdA``, m².
    air_density : float or ndarray
        ρ, kg/m³.
    g : float or ndarray
        Gravitational acceleration, m/s².
    """

    m: ArrayLike
    J: ArrayLike
    a: ArrayLike
    b: ArrayLike
    t1: ArrayLike
    t2: ArrayLike
    h: ArrayLike
    roll_share: ArrayLike
    front: MagicFormulaTyre
    rear: MagicFormulaTyre
    drag_area: ArrayLike = 0.0
    air_density: ArrayLike = 1.2
    g: ArrayLike = STANDARD_GRAVITY

    @property
    def l(self) -> ArrayLike:  # noqa: E743 - the wheelbase is l in every textbook
        """Wheelbase ``a + b``, m."""
        return self.a + self.b

    def static_loads(self) -> tuple[ArrayLike, ArrayLike]:
        """Static loads on one front and one rear tyre, N: ``m g b / 2l``, ``m g a / 2l``."""
        weight = np.multiply(self.m, self.g)
        return weight * self.b / (2 * self.l), weight * self.a / (2 * self.l)


def linear_stiffnesses(kart: NonlinearKart) -> tuple[Any, Any, Any]:
    """``(C1, C2, Cx2)``: the axle stiffnesses of the tyres at their static loads, SI.

    The linear model of the same kart (docs/model.md, "Tyre stiffness from Magic
    Formula coefficients") is the nonlinear one linearised at straight running.
    """
    front_load, rear_load = kart.static_loads()
    return (
        2 * kart.front.cornering_stiffness(front_load),
        2 * kart.rear.cornering_stiffness(rear_load),
        2 * kart.rear.slip_stiffness(rear_load),
    )


def linear_kart(kart: NonlinearKart) -> Kart:
    """The linear model's kart of the same geometry, with :func:`linear_stiffnesses`."""
    C1, C2, Cx2 = linear_stiffnesses(kart)
    return Kart(m=kart.m, J=kart.J, a=kart.a, b=kart.b, t2=kart.t2, C1=C1, C2=C2, Cx2=Cx2)


class Status(IntEnum):
    """How an equilibrium was found, or why there is none."""

    OK = 0
    BEYOND_LIMIT = 1  #: the branch from straight running folds before the point
    TIP = 2  #: both inner wheels would lift: the kart rolls over
    NO_CONVERGENCE = 3  #: the solver stalled away from any fold


class LimitBehaviour(StrEnum):
    """What ends the equilibrium branch (docs/model.md, "The limit")."""

    TIP = "tip"
    UNSTABLE = "unstable"
    UNDERSTEER = "understeer"
    OVERSTEER = "oversteer"


class Equilibrium(NamedTuple):
    """Steady states, SI, each field an array over the points; NaN where ``status`` is not OK.

    "Inner" wheels are on the side of the turn centre (the left in a left turn).
    """

    status: npt.NDArray[np.int64]
    speed: Any  #: u, m/s
    lateral_velocity: Any  #: v, m/s
    yaw_rate: Any  #: r, rad/s
    steer_angle: Any  #: δ, rad
    rear_wheel_speed: Any  #: w = ω2 R0, m/s
    radius: Any  #: R = V / r, m (V = √(u² + v²)); inf in straight running
    lateral_acceleration: Any  #: a_y = u r, m/s²
    sideslip: Any  #: β = atan(v / u), rad
    front_slip_angle: Any  #: α1 at the front axle's centre, rad
    rear_slip_angle: Any  #: α2 at the rear axle's centre, rad
    slip_angle_difference: Any  #: α1 − α2, rad
    front_inner_load: Any  #: N
    front_outer_load: Any  #: N
    rear_inner_load: Any  #: N
    rear_outer_load: Any  #: N
    inner_rear_slip_ratio: Any  #: κ = w / Vx − 1
    outer_rear_slip_ratio: Any
    inner_rear_longitudinal_force: Any  #: N
    outer_rear_longitudinal_force: Any  #: N
    front_lateral_force: Any  #: both front tyres, in body axes, N
    rear_lateral_force: Any  #: both rear tyres, N
    tractive_force: Any  #: both rear tyres' longitudinal forces, N
    locked_axle_moment: Any  #: Σ −y Fx over the rear wheels, N m
    rear_slip_power: Any  #: Σ Fx (w − Vx) over the rear wheels, W
    rear_lift: npt.NDArray[np.bool_]  #: the inner rear wheel is off the ground
    front_lift: npt.NDArray[np.bool_]  #: the inner front wheel is off the ground
    eigenvalues: npt.NDArray[np.complex128]  #: of the (v, r) dynamics, shape (..., 2)
    stable: npt.NDArray[np.bool_]
    damping_ratio: Any
    natural_frequency: Any  #: rad/s


class Limit(NamedTuple):
    """The grip limit at each speed, SI (docs/model.md, "The limit")."""

    speed: Any  #: m/s
    max_lateral_acceleration: Any  #: the largest a_y with an equilibrium, m/s²
    steer_at_limit: Any  #: rad
    behaviour: npt.NDArray[np.str_]  #: LimitBehaviour values
    rear_lift_lateral_acceleration: (
        Any  #: where the inner rear wheel lifts (NaN: not before the limit), m/s²
    )
    front_lift_lateral_acceleration: Any  #: m/s²
    understeer_gradient_linear: Any  #: the a_y → 0 value, rad/(m/s²)
    at_limit: Equilibrium
    status: npt.NDArray[np.int64]


class Handling(NamedTuple):
    """Equilibria from straight running to the limit at each speed (the handling diagram)."""

    equilibrium: Equilibrium  #: shape (speeds, points)
    understeer_gradient: Any  #: local dδ/da_y − l d(1/R)/da_y at constant speed, rad/(m/s²)
    limit: Limit


# --- lanes: every numeric field as an array over the points ---------------------


def _lanes(kart: NonlinearKart, shape: tuple[int, ...]) -> NonlinearKart:
    """The kart with every numeric field (tyres' too) broadcast to ``shape`` and flattened:
    one lane per point."""

    def spread(obj: Any) -> Any:
        values = {}
        for f in fields(obj):
            value = getattr(obj, f.name)
            if isinstance(value, MagicFormulaTyre):
                values[f.name] = spread(value)
            else:
                values[f.name] = np.broadcast_to(np.asarray(value, dtype=float), shape).reshape(-1)
        return replace(obj, **values)

    return spread(kart)  # type: ignore[no-any-return]


def _subset(kart: NonlinearKart, index: Any) -> NonlinearKart:
    """The lanes ``index`` of a kart made by :func:`_lanes`."""

    def take(obj: Any) -> Any:
        values = {}
        for f in fields(obj):
            value = getattr(obj, f.name)
            values[f.name] = take(value) if isinstance(value, MagicFormulaTyre) else value[index]
        return replace(obj, **values)

    return take(kart)  # type: ignore[no-any-return]


# --- the equations ---------------------------------------------------------------


class _Wheels(NamedTuple):
    """Loads (left, right), slips and forces of the four wheels, and tipping."""

    front_loads: tuple[Any, Any]
    rear_loads: tuple[Any, Any]
    rear_margin: Any  #: the inner rear load before any wheel lifts, N
    front_margin: Any  #: the inner front load before any wheel lifts, N
    tips: Any
    rear_lift: Any
    front_lift: Any
    front_alpha: tuple[Any, Any]
    rear_alpha: tuple[Any, Any]
    rear_kappa: tuple[Any, Any]
    front_fy: tuple[Any, Any]  #: in wheel axes
    rear_fx: tuple[Any, Any]
    rear_fy: tuple[Any, Any]
    rear_vx: tuple[Any, Any]


def _loads(kart: NonlinearKart, u: Any, v: Any, r: Any) -> tuple[Any, ...]:
    """Wheel loads (FL, FR, RL, RR), N, with lift, and the margins and flags.

    Longitudinal transfer ``m a_x h / l`` to the rear with ``a_x = −v r``; the roll
    moment ``m a_y h`` (``a_y = u r``) shared λ rear, 1 − λ front; an inner wheel
    whose load would go below zero lifts and the other axle takes the rest.
    """
    m, g, h, l = kart.m, kart.g, kart.h, kart.l  # noqa: E741
    a_x = -v * r
    a_y = u * r
    Fz1 = m * g * kart.b / l - m * a_x * h / l
    Fz2 = m * g * kart.a / l + m * a_x * h / l
    M = m * a_y * h
    side = np.where(np.real(M) >= 0, 1.0, -1.0)  # +1: the left wheels are inner
    dR = kart.roll_share * M / kart.t2
    dF = (1 - kart.roll_share) * M / kart.t1
    rear_margin = Fz2 / 2 - side * dR
    front_margin = Fz1 / 2 - side * dF
    rear_over = np.real(rear_margin) < 0
    front_over = np.real(front_margin) < 0
    rear_lift = rear_over & ~front_over
    front_lift = front_over & ~rear_over
    dR_lift = side * Fz2 / 2
    dF_rear_lift = (M - side * Fz2 * kart.t2 / 2) / kart.t1
    dF_lift = side * Fz1 / 2
    dR_front_lift = (M - side * Fz1 * kart.t1 / 2) / kart.t2
    dR = np.where(rear_lift, dR_lift, np.where(front_lift, dR_front_lift, dR))
    dF = np.where(rear_lift, dF_rear_lift, np.where(front_lift, dF_lift, dF))
    tips = (rear_over & front_over) | (
        rear_lift & (np.real(Fz1 / 2 - side * dF) < 0)
        | front_lift & (np.real(Fz2 / 2 - side * dR) < 0)
    )
    return (
        Fz1 / 2 - dF,
        Fz1 / 2 + dF,
        Fz2 / 2 - dR,
        Fz2 / 2 + dR,
        rear_margin,
        front_margin,
        tips,
        rear_lift,
        front_lift,
    )


def _wheels(kart: NonlinearKart, z: Any) -> _Wheels:
    """Every wheel's load, slips and forces at the unknowns ``z = (u, v, r, δ, ε)``."""
    u, v, r, delta, eps = z
    FL, FR, RL, RR, rear_margin, front_margin, tips, rear_lift, front_lift = _loads(kart, u, v, r)
    w = u * (1 + eps)
    half1, half2 = kart.t1 / 2, kart.t2 / 2
    front_alpha = tuple(delta - np.arctan((v + r * kart.a) / (u - r * y)) for y in (half1, -half1))
    rear_vx = (u - r * half2, u + r * half2)
    rear_alpha = tuple(-np.arctan((v - r * kart.b) / vx) for vx in rear_vx)
    rear_kappa = tuple(w / vx - 1 for vx in rear_vx)
    zero = 0 * u
    front_fy = tuple(
        kart.front.forces(Fz, alpha, zero)[1]
        for Fz, alpha in zip((FL, FR), front_alpha, strict=True)
    )
    rear = [
        kart.rear.forces(Fz, alpha, kappa)
        for Fz, alpha, kappa in zip((RL, RR), rear_alpha, rear_kappa, strict=True)
    ]
    return _Wheels(
        (FL, FR),
        (RL, RR),
        rear_margin,
        front_margin,
        tips,
        rear_lift,
        front_lift,
        front_alpha,
        rear_alpha,
        rear_kappa,
        front_fy,
        (rear[0][0], rear[1][0]),
        (rear[0][1], rear[1][1]),
        rear_vx,
    )


def _balances(kart: NonlinearKart, z: Any) -> Any:
    """The three balances at ``z``, shape ``(3, n)``: longitudinal and lateral over the
    weight, yaw over weight × wheelbase; NaN where the kart tips.

    ``ΣFx − ½ ρ CdA u² + m v r``, ``ΣFy − m u r``, ``Σ (x Fy − y Fx)`` about G.
    """
    u, v, r, delta, _ = z
    wheels = _wheels(kart, z)
    cos, sin = np.cos(delta), np.sin(delta)
    fyl, fyr = wheels.front_fy
    half1, half2 = kart.t1 / 2, kart.t2 / 2
    front_x = -(fyl + fyr) * sin
    front_y = (fyl + fyr) * cos
    rxl, rxr = wheels.rear_fx
    ryl, ryr = wheels.rear_fy
    drag = 0.5 * kart.air_density * kart.drag_area * u * u
    weight = kart.m * kart.g
    longitudinal = front_x + rxl + rxr - drag + kart.m * v * r
    lateral = front_y + ryl + ryr - kart.m * u * r
    yaw = (
        kart.a * front_y
        - half1 * (-fyl * sin)
        + half1 * (-fyr * sin)
        - kart.b * (ryl + ryr)
        - half2 * rxl
        + half2 * rxr
    )
    out = np.stack([longitudinal / weight, lateral / weight, yaw / (weight * kart.l)])
    return np.where(wheels.tips, np.nan, out)


def _constraints(kart: NonlinearKart, z: Any, kinds: tuple[str, str], targets: Any) -> Any:
    """The two given operating variables as residuals, shape ``(2, n)``."""
    u, v, r, delta, _ = z
    rows = []
    for kind, target in zip(kinds, targets, strict=True):
        if kind == "speed":
            rows.append((u - target) / np.maximum(np.real(target), 1.0))
        elif kind == "lateral_acceleration":
            rows.append((u * r - target) / kart.g)
        elif kind == "curvature":
            rows.append((r / np.sqrt(u * u + v * v) - target) * kart.l)
        elif kind == "steer_angle":
            rows.append(delta - target)
        elif kind == "rear_margin":
            rows.append((_wheels(kart, z).rear_margin - target) / (kart.m * kart.g))
        elif kind == "front_margin":
            rows.append((_wheels(kart, z).front_margin - target) / (kart.m * kart.g))
        else:  # pragma: no cover - the kinds are this module's own
            raise ValueError(kind)
    return np.stack(rows)


def _residual(kart: NonlinearKart, z: Any, kinds: tuple[str, str], targets: Any) -> Any:
    return np.concatenate([_balances(kart, z), _constraints(kart, z, kinds, targets)])


def _scales(kart: NonlinearKart, z: Any) -> Any:
    """Each unknown's scale: speeds by u, the yaw rate by u / l, angles and slip by 1."""
    u = np.maximum(np.abs(np.real(z[0])), 1.0)
    one = np.ones_like(u)
    return np.stack([u, u, u / kart.l, one, one])


def _jacobian(
    kart: NonlinearKart, tiled: NonlinearKart, z: Any, kinds: tuple[str, str], targets: Any
) -> tuple[Any, Any]:
    """The residual and its Jacobian in scaled unknowns, by forward differences: ``(F, J)``,
    shapes ``(5, n)`` and ``(n, 5, 5)``. ``tiled`` is the kart's lanes six times over: the
    point and its five neighbours are one evaluation.

    Differences (good to about 1e-8) are enough for Newton's steps, whose residual is
    computed exactly; :func:`state_matrix`, an output, takes the complex step.
    """
    n = z.shape[1]
    scale = _scales(kart, z)
    steps = np.zeros((6, 5, n))  # [point, unknown, lane]: the point itself, then each unknown moved
    for j in range(5):
        steps[j + 1, j] = DIFFERENCE_STEP * scale[j]
    points = (z[None] + steps).transpose(1, 0, 2).reshape(5, 6 * n)
    value = _residual(tiled, points, kinds, np.tile(targets, 6)).reshape(5, 6, n)
    F = value[:, 0]
    J = ((value[:, 1:] - F[:, None]) / DIFFERENCE_STEP).transpose(
        2, 0, 1
    )  # [lane, residual, unknown]
    return F, J


def _tiled(kart: NonlinearKart, n: int) -> NonlinearKart:
    return _subset(kart, np.tile(np.arange(n), 6))


def _newton(
    kart: NonlinearKart, z: Any, kinds: tuple[str, str], targets: Any
) -> tuple[Any, npt.NDArray[np.bool_]]:
    """Newton's method from ``z``, keeping each lane's Jacobian while it serves: ``(z, converged)``.

    A lane's Jacobian is taken afresh when a step with an old one does not
    halve the residual. A lane is given up when a step with a fresh Jacobian
    fails to halve it, or it turns non-finite: near a fold a continuation
    step that Newton cannot take quickly is halved instead.
    """
    z = np.array(z, dtype=float)
    n = z.shape[1]
    F = _residual(kart, z, kinds, targets)
    size = np.max(np.abs(F), axis=0)
    alive = np.isfinite(size)
    converged = alive & (size < NEWTON_TOLERANCE)
    inverse = np.zeros((n, 5, 5))
    current = np.zeros(n, dtype=bool)  # the lane's Jacobian is of its present point
    has_inverse = np.zeros(n, dtype=bool)
    strikes = np.zeros(n, dtype=np.int64)
    for _ in range(NEWTON_ITERATIONS):
        refresh = np.flatnonzero(alive & ~converged & ~has_inverse)
        if refresh.size:
            sub = _subset(kart, refresh)
            _, J = _jacobian(
                sub, _tiled(sub, refresh.size), z[:, refresh], kinds, targets[:, refresh]
            )
            finite = np.all(np.isfinite(J), axis=(1, 2))
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                usable = finite & (
                    np.abs(np.linalg.det(np.where(finite[:, None, None], J, np.eye(5)))) > 1e-300
                )
            alive[refresh[~usable]] = False
            good = refresh[usable]
            inverse[good] = np.linalg.inv(J[usable])
            has_inverse[good] = True
            current[good] = True
        index = np.flatnonzero(alive & ~converged)
        if index.size == 0:
            break
        # taking the lanes apart costs more than it saves while most still work
        sub = kart if index.size == n else _subset(kart, index)
        dz = -np.einsum("nij,jn->in", inverse[index], F[:, index]) * _scales(sub, z[:, index])
        # a step of more than about a third of a radian in an angle is no Newton step
        worst = np.max(np.abs(dz[3:]), axis=0)
        dz *= np.where(worst > 0.3, 0.3 / np.maximum(worst, 1e-300), 1.0)
        z[:, index] += dz
        F[:, index] = _residual(sub, z[:, index], kinds, targets[:, index])
        new_size = np.max(np.abs(F[:, index]), axis=0)
        finite = np.isfinite(new_size)
        # a fresh Jacobian must at least halve the residual; an old one is renewed
        # once it no longer divides it by four
        slow = finite & (new_size >= 0.25 * size[index])
        strikes[index] += finite & (new_size >= 0.5 * size[index]) & current[index]
        alive[index] &= finite & (strikes[index] < 1)
        has_inverse[index] &= ~slow
        current[index] = False
        size[index] = np.where(finite, new_size, np.inf)
        converged[index] = alive[index] & (size[index] < NEWTON_TOLERANCE)
    return z, converged


def _conditioning(kart: NonlinearKart, z: Any, kinds: tuple[str, str], targets: Any) -> Any:
    """Smallest over largest singular value of the scaled Jacobian at ``z``."""
    _, J = _jacobian(kart, _tiled(kart, z.shape[1]), z, kinds, targets)
    singular = np.linalg.svd(np.where(np.isfinite(J), J, 0.0), compute_uv=False)
    return singular[:, -1] / np.maximum(singular[:, 0], 1e-300)


class _Path(NamedTuple):
    """The end of a continuation: unknowns, how far each lane got, and the history."""

    z: Any
    reached: npt.NDArray[np.bool_]
    conditioning: Any  #: of the Jacobian at the last accepted point
    tipped: npt.NDArray[np.bool_]  #: the last failed attempt tipped the kart
    history: list[tuple[npt.NDArray[np.int64], Any]]  #: (lanes, z) of each accepted step


def _continue(
    kart: NonlinearKart,
    kinds: tuple[str, str],
    start: Any,
    end: Any,
    z0: Any,
    *,
    keep_history: bool = False,
) -> _Path:
    """Follow the equilibria from ``z0`` (solving ``start``) to ``end``, lane by lane.

    The targets move as ``start + t (end − start)``, ``t`` from 0 to 1; a step that
    fails is halved, and a lane whose step falls below :data:`SMALLEST_STEP` stops.
    Where the last three points say that a fold is ahead (:func:`_fold_ahead`), a
    step goes at most :data:`FOLD_APPROACH` of the way to it, so the fold is
    approached geometrically rather than by halvings; a step of
    :data:`SMALLEST_STEP` that fails there confirms it, one that succeeds means the
    estimate was wrong, and the lane goes on by halvings alone.
    """
    n = z0.shape[1]
    z, ok = _newton(kart, z0, kinds, start)
    t = np.zeros(n)
    step = np.full(n, FIRST_STEP)
    reached = np.zeros(n, dtype=bool)
    stalled = ~ok
    previous = z.copy()
    previous_t = np.full(n, np.nan)
    older = z.copy()
    older_t = np.full(n, np.nan)
    trust = np.ones(n, dtype=bool)  # the fold estimate has not been proved wrong
    probing = np.zeros(n, dtype=bool)  # the step is the smallest, toward an estimated fold
    tipped = np.zeros(n, dtype=bool)
    history: list[tuple[npt.NDArray[np.int64], Any]] = []
    if keep_history:
        index = np.flatnonzero(ok)
        history.append((index, z[:, index].copy()))
    while True:
        active = np.flatnonzero(~reached & ~stalled)
        if active.size == 0:
            break
        lanes = _subset(kart, active)
        t_try = np.minimum(t[active] + step[active], 1.0)
        targets = start[:, active] + t_try * (end[:, active] - start[:, active])
        # secant predictor along the branch, from the last two accepted points
        span = t[active] - previous_t[active]
        slope = np.where(
            np.isfinite(span) & (span > 0),
            (z[:, active] - previous[:, active]) / np.where(span > 0, span, 1.0),
            0.0,
        )
        guess = z[:, active] + slope * (t_try - t[active])
        z_new, converged = _newton(lanes, guess, kinds, targets)
        good = active[converged]
        older[:, good] = previous[:, good]
        older_t[good] = previous_t[good]
        previous[:, good] = z[:, good]
        previous_t[good] = t[good]
        z[:, good] = z_new[:, converged]
        t[good] = t_try[converged]
        step[good] = np.minimum(step[good] * 1.5, MAX_STEP)
        reached[good] = t[good] >= 1.0
        trust[good] &= ~probing[good]
        probing[good] = False
        aiming = good[trust[good] & ~reached[good] & np.isfinite(older_t[good])]
        if aiming.size:
            fold = _fold_ahead(
                np.stack([older_t[aiming], previous_t[aiming], t[aiming]]),
                np.stack([older[:, aiming], previous[:, aiming], z[:, aiming]]),
                _scales(_subset(kart, aiming), z[:, aiming]),
            )
            room = FOLD_APPROACH * (fold - t[aiming])
            near = room < SMALLEST_STEP
            step[aiming] = np.where(near, SMALLEST_STEP, np.minimum(step[aiming], room))
            probing[aiming] = near
        if keep_history and good.size:
            history.append((good, z[:, good].copy()))
        bad = active[~converged]
        if bad.size:
            tips = _wheels(_subset(kart, bad), z_new[:, ~converged]).tips
            tipped[bad] = np.asarray(tips, dtype=bool) | _tips_beyond(
                _subset(kart, bad), z[:, bad], targets[:, ~converged], kinds
            )
            step[bad] /= 2
            stalled[bad] = step[bad] < SMALLEST_STEP * (1 - 1e-9)
            probing[bad] = False
    conditioning = np.full(n, np.nan)
    stopped = np.flatnonzero(~reached)
    if stopped.size:
        at = t[stopped]
        targets = start[:, stopped] + at * (end[:, stopped] - start[:, stopped])
        conditioning[stopped] = _conditioning(_subset(kart, stopped), z[:, stopped], kinds, targets)
    return _Path(z, reached, conditioning, tipped, history)


def _fold_ahead(t: Any, z: Any, scale: Any) -> Any:
    """Where ``t`` has its maximum along the branch through three points, or inf.

    ``t`` (3, n) and the unknowns ``z`` (3, 5, n) of the last three accepted points.
    The branch is parametrised by the scaled unknown that moved most in the last
    step (near a fold, the one along the null direction); ``t`` is fitted as a
    parabola in it, and its vertex counts when the parabola is concave and the
    vertex lies ahead.
    """
    moved = np.abs((z[2] - z[1]) / scale)
    j = np.argmax(moved, axis=0)
    lanes = np.arange(z.shape[2])
    sigma = z[:, j, lanes] / scale[j, lanes]
    with np.errstate(divide="ignore", invalid="ignore"):
        f01 = (t[1] - t[0]) / (sigma[1] - sigma[0])
        f12 = (t[2] - t[1]) / (sigma[2] - sigma[1])
        c2 = (f12 - f01) / (sigma[2] - sigma[0])
        vertex = (sigma[1] + sigma[2]) / 2 - f12 / (2 * c2)
        peak = t[2] + f12 * (vertex - sigma[2]) + c2 * (vertex - sigma[2]) * (vertex - sigma[1])
    ahead = (c2 < 0) & ((vertex - sigma[2]) * (sigma[2] - sigma[1]) > 0) & (peak > t[2])
    return np.where(ahead & np.isfinite(peak), peak, np.inf)


def _tips_beyond(kart: NonlinearKart, z: Any, targets: Any, kinds: tuple[str, str]) -> Any:
    """Whether a lateral acceleration asked for is past the tipping one at ``z``'s transfer."""
    u, v, r = z[0], z[1], z[2]
    a_tip = _tip_acceleration(kart, v * r)
    if "lateral_acceleration" in kinds:
        wanted = np.abs(targets[kinds.index("lateral_acceleration")])
    else:
        wanted = np.abs(u * r)
    return np.asarray(wanted >= a_tip * (1 - 1e-6))


def _tip_acceleration(kart: NonlinearKart, v_r: Any) -> Any:
    """|a_y| at which both inner wheels leave the ground, at the longitudinal transfer
    of ``a_x = −v r``: the roll moment ``Fz1 t1/2 + Fz2 t2/2`` over ``m h``."""
    m, g, h, l = kart.m, kart.g, kart.h, kart.l  # noqa: E741
    a_x = -np.abs(v_r)
    Fz1 = m * g * kart.b / l - m * a_x * h / l
    Fz2 = m * g * kart.a / l + m * a_x * h / l
    return (Fz1 * kart.t1 / 2 + Fz2 * kart.t2 / 2) / (m * h)


# --- results ----------------------------------------------------------------------


def state_matrix(kart: NonlinearKart, z: Any) -> Any:
    """The (v, r) dynamics linearised at the equilibria ``z``, shape ``(n, 2, 2)``, SI.

    ``m (v̇ + u r) = ΣFy`` and ``J ṙ = ΣMz`` with ``u``, ``w`` and ``δ`` held and the
    loads following the state (``a_y = u r``, ``a_x = −v r``); by the complex step.
    """
    u = z[0]
    rows = []
    for j, scale in ((1, np.maximum(np.abs(u), 1.0)), (2, np.maximum(np.abs(u), 1.0) / kart.l)):
        # w is held: ε = w / u − 1 does not move with v or r, since u does not
        step = np.zeros_like(z, dtype=complex)
        step[j] = 1j * COMPLEX_STEP * scale
        value = _balances(kart, z + step)
        d = np.imag(value) / (COMPLEX_STEP * scale)
        rows.append(np.stack([d[1] * kart.g, d[2] * kart.m * kart.g * kart.l / kart.J]))
    A = np.stack(rows, axis=-1)  # (2, n, 2): [equation, point, variable]
    return A.transpose(1, 0, 2)


def _equilibrium(kart: NonlinearKart, z: Any, status: Any) -> Equilibrium:
    """Every output quantity at the unknowns ``z`` (NaN where ``status`` is not OK)."""
    ok = status == Status.OK
    z = np.where(ok, z, np.nan)
    u, v, r, delta, eps = z
    with np.errstate(invalid="ignore", divide="ignore"):
        wheels = _wheels(kart, z)
        side = np.where(r >= 0, 1, 0)  # 1: the left wheels are inner
        FL, FR = wheels.front_loads
        RL, RR = wheels.rear_loads

        def inner(left: Any, right: Any) -> Any:
            return np.where(side == 1, left, right)

        def outer(left: Any, right: Any) -> Any:
            return np.where(side == 1, right, left)

        w = u * (1 + eps)
        V = np.sqrt(u * u + v * v)
        radius = np.where(r != 0, V / np.where(r != 0, r, 1.0), np.inf)
        alpha1 = delta - np.arctan((v + kart.a * r) / u)
        alpha2 = -np.arctan((v - kart.b * r) / u)
        rxl, rxr = wheels.rear_fx
        ryl, ryr = wheels.rear_fy
        fyl, fyr = wheels.front_fy
        vxl, vxr = wheels.rear_vx
        kl, kr = wheels.rear_kappa
        A = state_matrix(kart, np.where(ok, z, 0.0))
    A = np.where(ok[:, None, None], A, 0.0)
    modes = Modes(np.trace(A, axis1=1, axis2=2), np.linalg.det(A))
    eigenvalues = np.stack([modes.eigenvalue_1, modes.eigenvalue_2], axis=-1)
    nan = np.where(ok, 1.0, np.nan)
    return Equilibrium(
        status=np.asarray(status, dtype=np.int64),
        speed=u,
        lateral_velocity=v,
        yaw_rate=r,
        steer_angle=delta,
        rear_wheel_speed=w,
        radius=np.where(ok, radius, np.nan),
        lateral_acceleration=u * r,
        sideslip=np.arctan(v / u),
        front_slip_angle=alpha1,
        rear_slip_angle=alpha2,
        slip_angle_difference=alpha1 - alpha2,
        front_inner_load=inner(FL, FR),
        front_outer_load=outer(FL, FR),
        rear_inner_load=inner(RL, RR),
        rear_outer_load=outer(RL, RR),
        inner_rear_slip_ratio=inner(kl, kr),
        outer_rear_slip_ratio=outer(kl, kr),
        inner_rear_longitudinal_force=inner(rxl, rxr),
        outer_rear_longitudinal_force=outer(rxl, rxr),
        front_lateral_force=(fyl + fyr) * np.cos(delta),
        rear_lateral_force=ryl + ryr,
        tractive_force=rxl + rxr,
        locked_axle_moment=-(kart.t2 / 2) * (rxl - rxr),
        rear_slip_power=rxl * (w - vxl) + rxr * (w - vxr),
        rear_lift=ok & np.asarray(wheels.rear_lift, dtype=bool),
        front_lift=ok & np.asarray(wheels.front_lift, dtype=bool),
        eigenvalues=np.where(ok[:, None], eigenvalues, np.nan),
        stable=ok & np.asarray(modes.stable, dtype=bool),
        damping_ratio=np.asarray(modes.damping_ratio) * nan,
        natural_frequency=np.asarray(modes.natural_frequency) * nan,
    )


def _statuses(path: _Path) -> npt.NDArray[np.int64]:
    status = np.full(path.z.shape[1], int(Status.NO_CONVERGENCE), dtype=np.int64)
    status[path.reached] = Status.OK
    stalled = ~path.reached
    at_fold = stalled & (path.conditioning < FOLD_CONDITION)
    status[at_fold] = Status.BEYOND_LIMIT
    status[stalled & path.tipped] = Status.TIP
    return status


def _flat(value: Any, shape: tuple[int, ...]) -> Any:
    return np.broadcast_to(np.asarray(value, dtype=float), shape).reshape(-1)


def _shaped(eq: Equilibrium, shape: tuple[int, ...]) -> Equilibrium:
    return Equilibrium._make(
        np.reshape(value, shape + np.shape(value)[1:]) if np.ndim(value) else value for value in eq
    )


def _kart_shape(kart: NonlinearKart) -> tuple[int, ...]:
    shapes = [
        np.shape(getattr(kart, f.name)) for f in fields(kart) if f.name not in ("front", "rear")
    ]
    for tyre in (kart.front, kart.rear):
        shapes += [np.shape(getattr(tyre, f.name)) for f in fields(tyre)]
    return tuple(np.broadcast_shapes(*shapes))


def _linear_guess(kart: NonlinearKart, kinds: tuple[str, str], values: Any) -> Any:
    """Unknowns near the linear model's steady state for two given variables (no speed).

    Only for continuations that cannot start from straight running at a known
    speed: the linear model's steady state (docs/model.md, "The steady turn in
    full"), from the tyres' static stiffnesses.
    """
    from kartcli.dynamics.turn import turn

    linear = linear_kart(kart)
    given: dict[str, Any] = {}
    for kind, value in zip(kinds, values, strict=True):
        if kind == "curvature":
            given["radius"] = 1 / value
        else:
            given[kind] = value
    state = turn(linear, **given)
    return np.stack(
        [
            np.asarray(state.speed, dtype=float),
            np.asarray(state.lateral_velocity, dtype=float),
            np.asarray(state.yaw_rate, dtype=float),
            np.asarray(state.steer_angle, dtype=float),
            np.zeros(np.shape(state.speed)),
        ]
    )


#: The share of the way a continuation without a given speed starts from.
START_WITHOUT_SPEED = 1e-3


def steady_turn(
    kart: NonlinearKart,
    *,
    speed: ArrayLike | None = None,
    radius: ArrayLike | None = None,
    steer_angle: ArrayLike | None = None,
    lateral_acceleration: ArrayLike | None = None,
) -> Equilibrium:
    """The equilibria placed by exactly two operating variables, by continuation from
    straight running (docs/model.md, "Nonlinear steady state").

    Parameters
    ----------
    kart : NonlinearKart
    speed : float or ndarray, optional
        Forward speed u, m/s (positive).
    radius : float or ndarray, optional
        Radius of G's path ``R = V / r``, m; positive to the left.
    steer_angle : float or ndarray, optional
        Front road-wheel angle δ, rad.
    lateral_acceleration : float or ndarray, optional
        ``a_y = u r``, m/s².

    Returns
    -------
    Equilibrium
        Shaped as the broadcast of the kart's fields and the given variables.
        ``status`` says which points are beyond the grip limit or tip.

    Raises
    ------
    ValueError
        Unless exactly two variables are given.
    """
    given = {
        name: value
        for name, value in (
            ("speed", speed),
            ("curvature", None if radius is None else 1 / np.asarray(radius, dtype=float)),
            ("steer_angle", steer_angle),
            ("lateral_acceleration", lateral_acceleration),
        )
        if value is not None
    }
    if len(given) != 2:
        raise ValueError(
            "a steady turn needs exactly two of speed, radius, steer_angle, lateral_acceleration"
        )
    kinds: tuple[str, str] = tuple(given)  # type: ignore[assignment]
    shape = tuple(np.broadcast_shapes(_kart_shape(kart), *(np.shape(v) for v in given.values())))
    lanes = _lanes(kart, shape)
    end = np.stack([_flat(value, shape) for value in given.values()])
    if "speed" in kinds:
        z, status = _along_branches(lanes, kinds, end)
    else:
        start = START_WITHOUT_SPEED * end
        z0 = _linear_guess(lanes, kinds, start)
        path = _continue(lanes, kinds, start, end, np.where(np.isfinite(z0), z0, 0.0))
        z, status = path.z, _statuses(path)
    return _shaped(_equilibrium(lanes, z, status), shape)


def _value(z: Any, kind: str) -> Any:
    """The operating variable ``kind`` (not speed) at the unknowns ``z``."""
    u, v, r, delta = z[0], z[1], z[2], z[3]
    if kind == "lateral_acceleration":
        return u * r
    if kind == "curvature":
        return r / np.sqrt(u * u + v * v)
    return delta


def _parameters(kart: NonlinearKart) -> Any:
    """Every numeric field of a kart made by :func:`_lanes`, shape ``(n, fields)``."""
    columns = [getattr(kart, f.name) for f in fields(kart) if f.name not in ("front", "rear")]
    for tyre in (kart.front, kart.rear):
        columns += [getattr(tyre, f.name) for f in fields(tyre)]
    return np.stack(columns, axis=1)


def _along_branches(kart: NonlinearKart, kinds: tuple[str, str], end: Any) -> tuple[Any, Any]:
    """Equilibria at a given speed and one other variable, lane by lane: ``(z, status)``.

    Lanes of one kart, one speed and one turn direction lie on one branch, so the
    branch is followed once, to the farthest of their targets, and each lane is
    solved from the branch's last point below its own target. A lane past where
    the branch ends takes the branch's status (beyond the limit, or tipped).
    """
    kind = kinds[1]
    u, target = end
    n = u.size
    sign = np.where(target < 0, -1.0, 1.0)
    rows = np.column_stack([sign, u, _parameters(kart)])
    _, first, group = np.unique(rows, axis=0, return_index=True, return_inverse=True)
    group = np.reshape(group, -1)
    farthest = np.zeros(first.size)
    np.maximum.at(farthest, group, np.abs(target))
    branches = _subset(kart, first)
    ub = u[first]
    zero = 0 * ub
    path = _continue(
        branches,
        kinds,
        np.stack([ub, zero]),
        np.stack([ub, sign[first] * farthest]),
        np.stack([ub, zero, zero, zero, zero]),
        keep_history=True,
    )
    statuses = _statuses(path)
    reach = np.abs(_value(path.z, kind))
    # the accepted points of every branch, (steps, 5, branches), and their |variable|
    z_hist = np.full((len(path.history), 5, first.size), np.nan)
    for k, (index, zk) in enumerate(path.history):
        z_hist[k, :, index] = zk.T
    along = np.abs(_value(z_hist.transpose(1, 0, 2), kind))  # (steps, branches)
    z = np.full((5, n), np.nan)
    status = statuses[group].copy()
    within = path.reached[group] | (np.abs(target) <= reach[group])
    lanes = np.flatnonzero(within)
    if lanes.size:
        candidates = along[:, group[lanes]]
        below = np.where(
            np.isfinite(candidates) & (candidates <= np.abs(target[lanes])), candidates, -np.inf
        )
        k = np.argmax(below, axis=0)
        z0 = z_hist[k, :, group[lanes]].T
        start = np.stack([u[lanes], _value(z0, kind)])
        solved = _continue(_subset(kart, lanes), kinds, start, end[:, lanes], z0)
        z[:, lanes] = solved.z
        status[lanes] = _statuses(solved)
    return z, status


def _speed_lanes(
    kart: NonlinearKart, speed: ArrayLike
) -> tuple[tuple[int, ...], NonlinearKart, Any]:
    shape = tuple(np.broadcast_shapes(_kart_shape(kart), np.shape(speed)))
    return shape, _lanes(kart, shape), _flat(speed, shape)


def _limit_lanes(kart: NonlinearKart, u: Any) -> tuple[Limit, _Path]:
    """The limit of each lane (flat), and the branch's path to it."""
    n = u.size
    mu = np.maximum(
        np.abs(kart.front.pDy1 * kart.front.lambda_muy),
        np.abs(kart.rear.pDy1 * kart.rear.lambda_muy),
    )
    # past any equilibrium: the lateral forces cannot exceed μ times the weight by this much
    far = 2.0 * mu * kart.g + kart.g
    kinds = ("speed", "lateral_acceleration")
    start = np.stack([u, 0 * u])
    end = np.stack([u, far])
    z0 = np.stack([u, 0 * u, 0 * u, 0 * u, 0 * u])
    path = _continue(kart, kinds, start, end, z0, keep_history=True)
    z = path.z
    status = np.where(path.reached, int(Status.NO_CONVERGENCE), int(Status.OK)).astype(np.int64)
    away = ~path.reached & ~path.tipped & (path.conditioning >= FOLD_CONDITION)
    status[away] = Status.NO_CONVERGENCE
    at_limit = _equilibrium(kart, z, status)
    a_max = np.where(status == Status.OK, u * z[2], np.nan)

    # the history of the branch: a_y, steer, stability and lift margins of each accepted step
    steps = len(path.history)
    a_hist = np.full((steps, n), np.nan)
    delta_hist = np.full((steps, n), np.nan)
    stable_hist = np.ones((steps, n), dtype=bool)
    rear_hist = np.full((steps, n), np.nan)
    front_hist = np.full((steps, n), np.nan)
    z_hist = np.full((steps, 5, n), np.nan)
    for k, (index, zk) in enumerate(path.history):
        sub = _subset(kart, index)
        a_hist[k, index] = zk[0] * zk[2]
        delta_hist[k, index] = zk[3]
        A = state_matrix(sub, zk)
        stable_hist[k, index] = Modes(np.trace(A, axis1=1, axis2=2), np.linalg.det(A)).stable
        wheels = _wheels(sub, zk)
        rear_hist[k, index] = np.real(wheels.rear_margin)
        front_hist[k, index] = np.real(wheels.front_margin)
        z_hist[k, :, index] = zk.T

    unstable = np.any(~stable_hist & np.isfinite(a_hist), axis=0)
    # dδ/da_y just below the fold, from the last two accepted points
    order = np.argsort(np.where(np.isfinite(a_hist), a_hist, -np.inf), axis=0)
    last, before = order[-1], order[-2] if steps > 1 else order[-1]
    cols = np.arange(n)
    slope = (delta_hist[last, cols] - delta_hist[before, cols]) / (
        a_hist[last, cols] - a_hist[before, cols]
    )
    behaviour = np.where(slope > 0, LimitBehaviour.UNDERSTEER.value, LimitBehaviour.OVERSTEER.value)
    behaviour = np.where(unstable, LimitBehaviour.UNSTABLE.value, behaviour)
    behaviour = np.where(path.tipped & ~path.reached, LimitBehaviour.TIP.value, behaviour)
    behaviour = np.where(status == Status.OK, behaviour, "")

    lifts = []
    for margin_hist, kind in ((rear_hist, "rear_margin"), (front_hist, "front_margin")):
        lifts.append(
            _lift(kart, u, z_hist, a_hist, margin_hist, kind)
            * np.where(status == Status.OK, 1, np.nan)
        )
    rear_lift_a, front_lift_a = lifts
    # the inner wheel that lifts second tips the kart: that is not a lift of its own
    rear_lift_a = np.where(front_lift_a < rear_lift_a, np.nan, rear_lift_a)
    front_lift_a = np.where(rear_lift_a < front_lift_a, np.nan, front_lift_a)

    result = Limit(
        speed=u,
        max_lateral_acceleration=a_max,
        steer_at_limit=at_limit.steer_angle,
        behaviour=behaviour,
        rear_lift_lateral_acceleration=rear_lift_a,
        front_lift_lateral_acceleration=front_lift_a,
        understeer_gradient_linear=_linear_gradient(kart, u),
        at_limit=at_limit,
        status=status,
    )
    return result, path


def _lift(
    kart: NonlinearKart, u: Any, z_hist: Any, a_hist: Any, margin_hist: Any, kind: str
) -> Any:
    """The a_y at which an inner wheel's load reaches zero along the branch (NaN: never),
    solved for exactly from the last accepted point before it."""
    n = u.size
    crossed = np.isfinite(margin_hist) & (margin_hist <= 0)
    found = np.any(crossed, axis=0)
    result = np.full(n, np.nan)
    if not found.any():
        return result
    a_sorted = np.where(np.isfinite(a_hist), a_hist, np.inf)
    first = np.argmax(crossed & np.isfinite(a_hist), axis=0)
    lanes = np.flatnonzero(found)
    # the accepted point just below the crossing: largest a_y with a positive margin
    below = np.where(
        np.isfinite(margin_hist) & (margin_hist > 0) & (a_sorted < a_sorted[first, np.arange(n)]),
        a_sorted,
        -np.inf,
    )
    k = np.argmax(below, axis=0)[lanes]
    z0 = z_hist[k, :, lanes].T
    sub = _subset(kart, lanes)
    wheels = _wheels(sub, z0)
    margin = np.real(wheels.rear_margin if kind == "rear_margin" else wheels.front_margin)
    ul = u[lanes]
    # from the margin there down to zero, so that no Newton step crosses the lift
    path = _continue(sub, ("speed", kind), np.stack([ul, margin]), np.stack([ul, 0 * ul]), z0)
    result[lanes] = np.where(path.reached, path.z[0] * path.z[2], np.nan)
    return result


def _linear_gradient(kart: NonlinearKart, u: Any) -> Any:
    """The constant-speed understeer gradient of the linearised kart at ``u``, rad/(m/s²)."""
    from kartcli.dynamics.steady_state import understeer_gradient

    return np.asarray(
        understeer_gradient(linear_kart(kart), "constant-speed", speed=u), dtype=float
    )


def limit(kart: NonlinearKart, speed: ArrayLike) -> Limit:
    """The grip limit at each speed: the largest |a_y| with an equilibrium, found by
    following the branch from straight running to its fold (docs/model.md, "The limit").

    Left turns; the model is symmetric. Shaped as the broadcast of the kart's
    fields and ``speed``.
    """
    shape, lanes, u = _speed_lanes(kart, speed)
    result, _ = _limit_lanes(lanes, u)
    return _shaped_limit(result, shape)


def _shaped_limit(result: Limit, shape: tuple[int, ...]) -> Limit:
    return Limit._make(
        _shaped(value, shape) if isinstance(value, Equilibrium) else np.reshape(value, shape)
        for value in result
    )


def handling(kart: NonlinearKart, speed: ArrayLike, points: int = 200) -> Handling:
    """The equilibria at ``points`` lateral accelerations from 0 to the limit at each speed.

    Each point is solved from the branch's nearest accepted point below it, so the
    whole diagram is the one branch :func:`limit` follows. ``understeer_gradient``
    is the local ``dδ/da_y − l d(1/R)/da_y`` at constant speed, by differences
    along the points (second order inside, first order at the ends).
    """
    shape, lanes, u = _speed_lanes(kart, speed)
    n = u.size
    lim, path = _limit_lanes(lanes, u)
    fraction = np.linspace(0.0, 1.0, points)
    has_limit = lim.status == Status.OK
    a_max = np.where(has_limit, lim.max_lateral_acceleration, 0.0)
    lane = np.repeat(np.arange(n), points)
    many = _subset(lanes, lane)
    end = np.stack([u[lane], (a_max[:, None] * fraction[None, :]).reshape(-1)])
    zs, status = _along_branches(many, ("speed", "lateral_acceleration"), end)
    # the limit itself is where the branch folds: the limit's own last point
    at_end = np.tile(fraction == 1.0, n)
    zs[:, at_end] = path.z[:, lane[at_end]]
    status[at_end] = lim.status[lane[at_end]]
    status[~has_limit[lane]] = lim.status[lane[~has_limit[lane]]]
    flat = _equilibrium(many, zs, status)
    eq = _shaped(flat, (n, points))
    l = np.asarray(lanes.l)[:, None]  # noqa: E741
    with np.errstate(invalid="ignore", divide="ignore"):
        d_ay = np.gradient(eq.lateral_acceleration, axis=1)
        gradient = (
            np.gradient(eq.steer_angle, axis=1) - l * np.gradient(1 / eq.radius, axis=1)
        ) / d_ay
    lim_shaped = _shaped_limit(lim, shape)
    return Handling(
        _shaped(flat, (*shape, points)),
        np.reshape(gradient, (*shape, points)),
        lim_shaped,
    )
