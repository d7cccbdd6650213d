"""Stability of straight running: the state matrix, its eigenvalues, critical speed.

The state equations ``ẇ = A w + B δ`` with ``w = [v, r]`` (docs/model.md,
"State equations"). The locked axle only adds the yaw damping
``Cx2 t2² / (4 J u)`` to ``A22``; a differential passes on ``λ(u)`` of it
(docs/model.md, "Differentials"), so every function here works on the
:func:`~kartcli.dynamics.differential.linearised` kart at its speed.
"""

from __future__ import annotations

import functools
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

from kartcli.dynamics._arrays import scalar_or_array
from kartcli.dynamics.differential import coupling_speed, linearised, lock_radius
from kartcli.dynamics.parameters import ArrayLike, Differential, Kart, oversteer_moment
from kartcli.dynamics.roots import bracketed_root


def state_matrix(kart: Kart, speed: ArrayLike) -> npt.NDArray[np.float64]:
    """The state matrix ``A`` for the state ``[v, r]``, shape ``(..., 2, 2)``, SI.

    Of straight running at ``speed`` (m/s): a clutch differential is locked
    there, a viscous coupling passes on ``λ(u) Cx2``.
    """
    u = np.asarray(speed, dtype=float)
    kart = linearised(kart, u)
    m, J, C1, C2 = kart.m, kart.J, kart.C1, kart.C2
    A11 = -(C1 + C2) / (m * u)
    A12 = -oversteer_moment(kart) / (m * u) - u
    A21 = -oversteer_moment(kart) / (J * u)
    A22 = -_yaw_damping(kart) / (J * u)
    A11, A12, A21, A22 = np.broadcast_arrays(A11, A12, A21, A22)
    return np.stack([np.stack([A11, A12], -1), np.stack([A21, A22], -1)], -2)


def input_matrix(kart: Kart) -> npt.NDArray[np.float64]:
    """The input vector ``B = [C1/m, a C1/J]`` for the steer angle, shape ``(..., 2)``."""
    first, second = np.broadcast_arrays(
        np.asarray(kart.C1 / kart.m, dtype=float), np.asarray(kart.a * kart.C1 / kart.J)
    )
    return np.stack([first, second], -1)


def trace(kart: Kart, speed: ArrayLike) -> ArrayLike:
    """``tr A``, 1/s; negative for every forward speed."""
    u = np.asarray(speed, dtype=float)
    kart = linearised(kart, u)
    return scalar_or_array(-(kart.C1 + kart.C2) / (kart.m * u) - _yaw_damping(kart) / (kart.J * u))


def _yaw_damping(kart: Kart) -> ArrayLike:
    """``a² C1 + b² C2 + Cx2 t2² / 4``, N m²: the last term is the locked axle's."""
    return kart.a**2 * kart.C1 + kart.b**2 * kart.C2 + kart.Cx2 * kart.t2**2 / 4


def determinant(kart: Kart, speed: ArrayLike) -> ArrayLike:
    """``det A = [C1 C2 l² + (C1 + C2) Cx2 t2²/4] / (m J u²) − (a C1 − b C2) / J``, 1/s²,
    with ``λ(u) Cx2`` for ``Cx2`` (docs/model.md, "Differentials")."""
    u = np.asarray(speed, dtype=float)
    kart = linearised(kart, u)
    return scalar_or_array(
        _stiffness_sum(kart) / (kart.m * kart.J * u**2) - oversteer_moment(kart) / kart.J
    )


def _stiffness_sum(kart: Kart) -> ArrayLike:
    """``C1 C2 l² + (C1 + C2) Cx2 t2² / 4``, N²."""
    return kart.C1 * kart.C2 * kart.l**2 + (kart.C1 + kart.C2) * kart.Cx2 * kart.t2**2 / 4


def critical_speed(kart: Kart) -> ArrayLike:
    """Speed above which straight running is unstable, m/s; NaN when stable at every speed.

    ``u_cr² = [C1 C2 l² + (C1 + C2) Cx2 t2²/4] / (m (a C1 − b C2))`` exists
    only when ``a C1 > b C2``, and equals ``u_cr,c² + u*²``. A clutch
    differential is locked in straight running, an open one gives ``u_cr,c``;
    with a viscous coupling ``Cx2`` is ``λ(u) Cx2`` and ``u_cr`` is the one
    root of ``m J u² det A(u) = 0`` between ``u_cr,c`` and the locked
    kart's ``u_cr`` (docs/model.md, "Critical speed with a differential").
    """
    if kart.differential is Differential.VISCOUS:
        return _viscous_critical_speed(kart)
    kart = linearised(kart)
    D = np.asarray(oversteer_moment(kart), dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return scalar_or_array(
            np.where(D > 0, np.sqrt(_stiffness_sum(kart) / (kart.m * D)), np.nan)
        )


def _viscous_critical_speed(kart: Kart) -> ArrayLike:
    """The root of ``S(u) − m (a C1 − b C2) u²`` with ``S = C1 C2 l² + (C1 + C2) λ(u) Cx2 t2²/4``.

    Multiplied by ``u + s`` it is a cubic whose coefficients change sign once, so
    it has one positive root (Descartes); ``0 ≤ λ ≤ 1`` puts it between the
    open (``λ = 0``) and the locked (``λ = 1``) critical speed, which bracket it.
    """
    D = np.asarray(oversteer_moment(kart), dtype=float)
    open_speed = np.asarray(critical_speed(replace(kart, differential=Differential.OPEN)))
    locked_speed = np.asarray(critical_speed(replace(kart, differential=Differential.LOCKED)))
    s = np.asarray(coupling_speed(kart), dtype=float)
    C1, C2, l, t2, Cx2, m = kart.C1, kart.C2, kart.l, kart.t2, kart.Cx2, kart.m  # noqa: E741
    coupled = np.asarray((C1 + C2) * Cx2 * t2**2 / 4, dtype=float)

    def polynomial(u: npt.NDArray[np.float64]) -> tuple[Any, Any]:
        with np.errstate(divide="ignore", invalid="ignore"):
            factor = np.where(np.isinf(s), 0.0, u / (u + s))
            slope = np.where(np.isinf(s), 0.0, (1 - factor) / (u + s))
        value = C1 * C2 * l**2 + coupled * factor - m * D * u**2
        return value, coupled * slope - 2 * m * D * u

    # the ends are the roots at λ = 0 and λ = 1: the root is an end, up to rounding, where
    # the coupling is no coupling or a locked axle at that speed
    root = bracketed_root(polynomial, open_speed, locked_speed, unbracketed="nearer end")
    return scalar_or_array(root)


def steady_state_exists(
    kart: Kart, speed: ArrayLike, radius: ArrayLike | None = None
) -> npt.NDArray[np.bool_]:
    """Where a steady turn at ``speed`` can be held: below the critical speed (``det A > 0``).

    Above it the steady state of the equations still exists but is unstable,
    so no real turn settles there; at it the gains diverge. A clutch
    differential slipping in a turn tighter than its lock radius has no yaw
    damping from the axle: with ``radius`` (m) given, such a turn is held only
    below the ordinary vehicle's critical speed. At the rounded ``u_cr`` that
    :func:`critical_speed` returns, ``det A`` is a rounding error of either sign,
    so a speed at or above that ``u_cr`` counts as beyond whatever its sign.
    """
    u = np.asarray(speed, dtype=float)

    def below(vehicle: Kart) -> npt.NDArray[np.bool_]:
        return (np.asarray(determinant(vehicle, u)) > 0) & ~(
            u >= np.asarray(critical_speed(vehicle))
        )

    exists = below(kart)
    if kart.differential is Differential.CLUTCH and radius is not None:
        slipping = np.abs(np.asarray(radius, dtype=float)) < np.asarray(lock_radius(kart))
        exists = np.where(slipping, below(kart.ordinary()), exists)
    return np.asarray(exists)


class Modes:
    """Eigenvalues of ``A`` and what they say (SI); ``λ1`` has the larger real part.

    Built from ``tr A`` and ``det A``; each other quantity is computed the
    first time it is read, so a sweep of ``ζ`` never forms complex eigenvalues.
    """

    def __init__(self, trace: ArrayLike, determinant: ArrayLike) -> None:
        tr, det = np.broadcast_arrays(
            np.asarray(trace, dtype=float), np.asarray(determinant, dtype=float)
        )
        self._tr, self._det = tr, det
        self.trace = scalar_or_array(tr)  #: tr A, 1/s
        self.determinant = scalar_or_array(det)  #: det A, 1/s²

    @functools.cached_property
    def natural_frequency(self) -> ArrayLike:
        """``ωn = √det``, rad/s; NaN when ``det ≤ 0``."""
        return scalar_or_array(np.sqrt(np.where(self._det > 0, self._det, np.nan)))

    @functools.cached_property
    def damping_ratio(self) -> ArrayLike:
        """``ζ = −tr / (2 √det)``; NaN when ``det ≤ 0``."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return scalar_or_array(-self._tr / (2 * np.asarray(self.natural_frequency)))

    @functools.cached_property
    def stable(self) -> npt.NDArray[np.bool_]:
        """Both real parts negative: ``tr < 0`` and ``det > 0``."""
        return (self._tr < 0) & (self._det > 0)

    @functools.cached_property
    def _eigenvalues(self) -> tuple[npt.NDArray[np.complex128], npt.NDArray[np.complex128]]:
        """``λ = tr/2 ± √(tr²/4 − det)``, the real roots without cancellation.

        The larger-magnitude real root comes first, the other as ``det / λ``.
        """
        tr, det = self._tr, self._det
        half = tr / 2
        # tr²/4 − det scaled by s² so that neither square overflows for extreme karts.
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.maximum(np.abs(half), np.sqrt(np.abs(det)))
            s = np.where(s > 0, s, 1.0)
            scaled = (half / s) ** 2 - (det / s) / s
        root = s * np.sqrt(np.abs(scaled))
        real_roots = scaled >= 0
        # tr < 0, so half - root is the larger-magnitude real root.
        big = half - root
        with np.errstate(divide="ignore", invalid="ignore"):
            small = np.where(big != 0, det / big, 0.0)
        lambda_1 = np.where(real_roots, small + 0j, half + root * 1j)
        lambda_2 = np.where(real_roots, big + 0j, half - root * 1j)
        return lambda_1, lambda_2

    @property
    def eigenvalue_1(self) -> npt.NDArray[np.complex128]:
        """λ1, 1/s: the larger real part."""
        return self._eigenvalues[0]

    @property
    def eigenvalue_2(self) -> npt.NDArray[np.complex128]:
        """λ2, 1/s."""
        return self._eigenvalues[1]


def modes(kart: Kart, speed: ArrayLike) -> Modes:
    """The modes of straight running at ``speed``: eigenvalues, ωn and ζ, in closed form.

    An overdamped pair gives two real eigenvalues and ``ζ > 1``; after the
    critical speed ``det < 0`` and there is no natural frequency.
    """
    return Modes(trace(kart, speed), determinant(kart, speed))
