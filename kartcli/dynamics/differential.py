"""What the rear differential does to the axle moment Mz2 (docs/model.md, "Differentials").

Wheel inertia is neglected, so the differential adds no state: at each speed and
turn curvature it only sets how much of the locked axle's moment reaches the
kart.

- ``locked``: ``Mz2 = −Cx2 t2² r / (4u)``, the kart of SAE 2002-01-2179.
- ``open``: ``Mz2 = 0``, the ordinary vehicle.
- ``viscous``: ``Mz2 = −λ(u) Cx2 t2² r / (4u)`` with
  ``λ(u) = u / (u + s)`` and ``s = Cx2 R0² / (4c)``, a speed: the coupling's
  compliance in series with the tyres' longitudinal compliance, so at a given
  speed a locked axle with ``Cx2`` replaced by ``λ(u) Cx2``.
- ``clutch``: locked while the torque difference a locked axle needs,
  ``Cx2 t2 R0 |r| / (2u)``, is at most the preload ``Tp``, that is in turns of
  radius ``R ≥ R_lock = Cx2 t2 R0 / (2 Tp)``; in tighter turns it slips and
  ``Mz2 = −Tp t2 sgn(r) / (2 R0)``. Straight running is locked (for ``Tp > 0``).

Functions of straight running (the state matrix and everything derived from it)
use :func:`linearised`, the locked kart with the slip stiffness the differential
passes on for small perturbations at that speed.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, TypeAlias

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

from kartcli.dynamics._arrays import scalar_or_array
from kartcli.dynamics.parameters import ArrayLike, Differential, Kart

Array: TypeAlias = "npt.NDArray[np.float64]"


def coupling_speed(kart: Kart) -> ArrayLike:
    """``s = Cx2 R0² / (4c)``, m/s: the speed at which a viscous coupling passes on half
    the locked moment; infinite for ``c = 0``. NaN unless the differential is viscous."""
    if kart.differential is not Differential.VISCOUS:
        return scalar_or_array(np.full(np.shape(kart.Cx2), np.nan))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return scalar_or_array(
            np.asarray(kart.Cx2 * np.square(kart.R0), dtype=float) / (4 * np.asarray(kart.c))
        )


def _viscous_factor(
    s: npt.NDArray[np.float64], u: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """``λ = u / (u + s)`` and ``λ′ = dλ/du = (1 − λ) / (u + s)``, 1/(m/s).

    Written so that ``s = ∞`` (no coupling) gives ``λ = λ′ = 0`` and ``u = s = 0``
    (no tyre slip stiffness) gives ``λ = 0`` rather than NaN.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        total = u + s
        factor = np.where(total > 0, u / total, 0.0)
        slope = np.where(total > 0, (1 - factor) / total, 0.0)
    factor = np.where(np.isinf(s), 0.0, factor)
    slope = np.where(np.isinf(s), 0.0, slope)
    return factor, slope


def locking_factor(kart: Kart, speed: ArrayLike) -> ArrayLike:
    """λ: the fraction of the locked axle's moment passed on in straight running, at ``speed``.

    1 for a locked axle and a clutch with preload, 0 for an open differential
    (and a clutch without preload), ``u / (u + s)`` for a viscous coupling.
    """
    u = np.asarray(speed, dtype=float)
    match kart.differential:
        case Differential.LOCKED:
            factor = np.ones(np.broadcast(u, np.asarray(kart.Cx2)).shape)
        case Differential.OPEN:
            factor = np.zeros(np.broadcast(u, np.asarray(kart.Cx2)).shape)
        case Differential.VISCOUS:
            factor, _ = _viscous_factor(np.asarray(coupling_speed(kart), dtype=float), u)
        case Differential.CLUTCH:
            factor = np.broadcast_to(
                np.where(np.asarray(kart.Tp) > 0, 1.0, 0.0), np.broadcast(u, kart.Tp).shape
            ).copy()
    return scalar_or_array(factor)


def locking_factor_slope(kart: Kart, speed: ArrayLike) -> ArrayLike:
    """dλ/du, s/m: ``s / (u + s)²`` for a viscous coupling, 0 for the others."""
    u = np.asarray(speed, dtype=float)
    if kart.differential is Differential.VISCOUS:
        _, slope = _viscous_factor(np.asarray(coupling_speed(kart), dtype=float), u)
        return scalar_or_array(slope)
    return scalar_or_array(np.zeros(np.broadcast(u, np.asarray(kart.Cx2)).shape))


def linearised(kart: Kart, speed: ArrayLike | None = None) -> Kart:
    """The locked kart that behaves as ``kart`` does for small perturbations of straight
    running at ``speed``: ``Cx2`` replaced by ``λ(u) Cx2``.

    A locked kart comes back as itself, so its figures are unchanged to the last
    bit; an open differential (and a clutch without preload) as ``Cx2 = 0``,
    the ordinary vehicle's arithmetic exactly. A viscous kart needs ``speed``.

    Raises
    ------
    ValueError
        For a viscous coupling without a speed.
    """
    match kart.differential:
        case Differential.LOCKED:
            return kart
        case Differential.OPEN:
            stiffness: ArrayLike = np.zeros_like(kart.Cx2) if np.ndim(kart.Cx2) else 0.0
        case Differential.CLUTCH:
            stiffness = scalar_or_array(np.where(np.asarray(kart.Tp) > 0, kart.Cx2, 0.0))
        case Differential.VISCOUS:
            if speed is None:
                raise ValueError("a viscous coupling's slip stiffness needs a speed")
            stiffness = scalar_or_array(
                np.asarray(kart.Cx2, dtype=float) * np.asarray(locking_factor(kart, speed))
            )
    return replace(kart, Cx2=stiffness, differential=Differential.LOCKED)


def effective_slip_stiffness(kart: Kart, speed: ArrayLike) -> ArrayLike:
    """``λ(u) Cx2``, N: the rear slip stiffness a locked axle would need to give the
    kart's yaw damping in straight running at ``speed``.

    For a viscous coupling it equals ``1 / (1/Cx2 + R0² / (4 c u))``: the tyres'
    longitudinal compliance and the coupling's in series.
    """
    return scalar_or_array(
        np.asarray(kart.Cx2, dtype=float) * np.asarray(locking_factor(kart, speed))
    )


def lock_radius(kart: Kart) -> ArrayLike:
    """``R_lock = Cx2 t2 R0 / (2 Tp)``, m: a clutch differential stays locked in turns at
    least this wide. Infinite without preload; NaN for the other differentials."""
    if kart.differential is not Differential.CLUTCH:
        return scalar_or_array(np.full(np.shape(kart.Cx2), np.nan))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        R = np.asarray(kart.Cx2 * kart.t2 * kart.R0, dtype=float) / (2 * np.asarray(kart.Tp))
    # Cx2 t2 = 0 needs no torque difference at all: locked in every turn
    return scalar_or_array(np.where(np.asarray(kart.Cx2 * kart.t2) == 0, 0.0, R))


def slip_moment(kart: Kart) -> ArrayLike:
    """``Tp t2 / (2 R0)``, N m: the magnitude of ``Mz2`` of a slipping clutch."""
    return scalar_or_array(np.asarray(kart.Tp * kart.t2, dtype=float) / (2 * np.asarray(kart.R0)))


def axle_moment(
    kart: Kart, speed: ArrayLike, curvature: ArrayLike
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """``Mz2`` (N m) in a steady turn of curvature ``q = 1/R = r/u`` (1/m) at ``speed``
    (m/s), and where a clutch slips.

    A locked axle needs ``Mz2 = −Cx2 t2² q / 4``; a clutch passes that on up to
    its capacity ``Tp t2 / (2 R0)`` and slips beyond it.
    """
    u = np.asarray(speed, dtype=float)
    q = np.asarray(curvature, dtype=float)
    demand = -np.asarray(kart.Cx2 * np.square(kart.t2), dtype=float) / 4 * q
    slipping: npt.NDArray[np.bool_] = np.zeros((), dtype=bool)
    match kart.differential:
        case Differential.LOCKED:
            moment = demand
        case Differential.OPEN:
            moment = 0.0 * demand
        case Differential.VISCOUS:
            moment = demand * np.asarray(locking_factor(kart, u))
        case Differential.CLUTCH:
            capacity = np.asarray(slip_moment(kart), dtype=float)
            slipping = np.abs(demand) > capacity
            moment = np.where(slipping, -np.sign(q) * capacity, demand)
    shape = np.broadcast_shapes(np.shape(moment), np.shape(slipping), u.shape)
    return (
        np.broadcast_to(moment, shape).astype(float),
        np.broadcast_to(slipping, shape).copy(),
    )
