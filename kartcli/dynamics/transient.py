"""Transient response to steer: ramp-step steer (ISO 7401) and frequency response.

Every output y of the state equations ``ẇ = A w + B δ`` (docs/model.md,
"Transient response") is a second-order transfer function from the front
steer angle δ,

    H(s) = (n2 s² + n1 s + n0) / (s² − tr s + det),

built here from :func:`~kartcli.dynamics.stability.state_matrix` and
:func:`~kartcli.dynamics.stability.input_matrix`, so a change of the state matrix
flows through. The state's own numerators are ``B s − adj(A) B``; lateral
acceleration ``a_y = v̇ + u r`` is ``s H_v + u H_r`` and carries the direct
term ``n2 = C1 / m``; sideslip at G is ``β = v / u``.

Time responses are closed forms in the two functions

    F(t) = e^{σt} sinh(qt) / q,    W(t) = 1 − F'(t),    σ = tr/2,  q² = σ² − det,

(``q`` imaginary when underdamped), which are smooth through the repeated
eigenvalue ``q = 0``. Every metric time is an exact crossing or stationary
point of that closed form: the response is split into intervals on which it
is monotone (bounded by stationary points in closed form, or by the zeros of
the step response during the ramp) and each crossing is refined by a
safeguarded Newton iteration to 1e-13 s. Every function is vectorised over
broadcastable arrays of kart parameters, speeds, steer angles and ramp times;
the only Python loops run over iterations and intervals, never over points.

A quantity that does not exist (any metric at or above the critical speed,
where there is no steady state) is NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple, TypeAlias

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Callable

    import numpy.typing as npt

from kartcli.dynamics._arrays import scalar_or_array
from kartcli.dynamics.parameters import ArrayLike, Kart
from kartcli.dynamics.roots import bracketed_root
from kartcli.dynamics.stability import (
    critical_speed,
    determinant,
    input_matrix,
    state_matrix,
    steady_state_exists,
    trace,
)

Array: TypeAlias = "npt.NDArray[np.float64]"

#: Fraction of the steady value that defines the response time (ISO 7401).
RESPONSE_LEVEL = 0.9
#: Relative excess ``max(y/y_ss) − 1`` at or below which a response has no peak and no
#: overshoot: rounding level, where the last overshoot before critical damping dies out
#: (docs/model.md, "Step-steer metrics").
OVERSHOOT_THRESHOLD = 1e-9
#: Default duration of the steer ramp, s (ISO 7401 asks for 0.05 s to 0.15 s).
DEFAULT_RAMP_TIME = 0.1
#: Default steady lateral acceleration of a step-steer test, m/s² (ISO 7401's usual level).
DEFAULT_LATERAL_ACCELERATION = 4.0
#: Share of its initial amplitude to which the slowest mode must decay in the default duration.
SETTLED = 0.01
#: Longest default duration of a time history, s.
MAX_DURATION = 30.0
#: Frequency of the reported phase, Hz.
PHASE_FREQUENCY = 1.0

#: Absolute tolerance of every refined time, s.
_TIME_TOLERANCE = 1e-13
_MAX_ITERATIONS = 200
#: Ramps shorter than this (s) are analysed as ideal steps: their metrics move by less than T.
_SHORTEST_RAMP = 1e-12


# ---------------------------------------------------------------------------
# Transfer functions


class TransferFunction(NamedTuple):
    """``H(s) = (n2 s² + n1 s + n0) / (s² − tr s + det)`` from δ (rad) to one output, SI.

    Parameters
    ----------
    n2, n1, n0 : float or ndarray
        Numerator coefficients; ``n2`` is the direct term (output per rad at
        ``t = 0+`` of a step), in the output's unit per rad times s², s, 1.
    trace, determinant : float or ndarray
        ``tr A`` (1/s) and ``det A`` (1/s²) of the state matrix.
    """

    n2: ArrayLike
    n1: ArrayLike
    n0: ArrayLike
    trace: ArrayLike
    determinant: ArrayLike

    @property
    def steady_gain(self) -> ArrayLike:
        """``H(0) = n0 / det``, output per rad; NaN where ``det = 0`` (the critical speed)."""
        n0, det = _floats(self.n0, self.determinant)
        with np.errstate(divide="ignore", invalid="ignore"):
            gain = n0 / det
        return scalar_or_array(np.where(np.isfinite(gain), gain, np.nan))

    def __call__(self, s: npt.ArrayLike) -> npt.NDArray[np.complex128]:
        """``H(s)`` at complex ``s`` (1/s), broadcast against the coefficients."""
        s = np.asarray(s, dtype=complex)
        numerator = (np.asarray(self.n2) * s + self.n1) * s + self.n0
        return np.asarray(numerator / ((s - self.trace) * s + self.determinant))

    def gain(self, frequency: ArrayLike) -> ArrayLike:
        """``|H(j 2π f)|`` at ``frequency`` f (Hz), output per rad.

        The moduli by ``hypot``, which does not square: ``det A`` grows as 1/u², so
        its square overflows below 1e-77 m/s.
        """
        omega = 2 * np.pi * np.asarray(frequency, dtype=float)
        n2, n1, n0, tr, det = _floats(*self)
        x = omega**2
        numerator = np.hypot(n0 - n2 * x, n1 * omega)
        denominator = np.hypot(det - x, tr * omega)
        return scalar_or_array(numerator / denominator)

    def phase(self, frequency: ArrayLike) -> ArrayLike:
        """Phase of ``H(j 2π f)``, rad, continuous from ``f = 0`` (negative: the output lags).

        The imaginary parts ``n1 ω`` and ``−tr ω`` of numerator and denominator
        keep one sign for ``ω > 0`` (``n1 > 0`` for yaw rate and lateral
        acceleration, ``tr < 0`` always), so each ``atan2`` stays on one side
        of the real axis and the difference is already unwrapped.
        """
        omega = 2 * np.pi * np.asarray(frequency, dtype=float)
        n2, n1, n0, tr, det = _floats(*self)
        x = omega**2
        phase = np.arctan2(n1 * omega, n0 - n2 * x) - np.arctan2(-tr * omega, det - x)
        # atan2 of overflowed coefficients (a speed below 1e-154 m/s) is no phase at all
        finite = np.isfinite(n2) & np.isfinite(n1) & np.isfinite(n0) & np.isfinite(tr)
        return scalar_or_array(np.where(finite & np.isfinite(det), phase, np.nan))


class SteerTransferFunctions(NamedTuple):
    """The transfer functions from the front steer angle δ to each output."""

    lateral_velocity: TransferFunction  #: v/δ, m/s per rad
    yaw_rate: TransferFunction  #: r/δ, 1/s
    lateral_acceleration: TransferFunction  #: a_y/δ = (v̇ + u r)/δ, m/s² per rad
    sideslip: TransferFunction  #: β/δ = v/(u δ), rad per rad


def transfer_functions(kart: Kart, speed: ArrayLike) -> SteerTransferFunctions:
    """Transfer functions from δ to v, r, ``a_y = v̇ + u r`` and ``β = v/u`` at ``speed`` (m/s).

    ``(sI − A)⁻¹ B = [B s − adj(A) B] / (s² − tr s + det)``, so the state's
    numerators come from A and B without cancellation; ``a_y`` is
    ``s H_v + u H_r``, with the direct term ``C1 / m`` and ``n0 = u n0_r``
    exactly.
    """
    u = np.asarray(speed, dtype=float)
    A = state_matrix(kart, u)
    B = input_matrix(kart)
    tr = np.asarray(trace(kart, u), dtype=float)
    det = np.asarray(determinant(kart, u), dtype=float)
    A11, A12, A21, A22 = A[..., 0, 0], A[..., 0, 1], A[..., 1, 0], A[..., 1, 1]
    B1, B2 = B[..., 0], B[..., 1]
    # −adj(A) B: the constant terms of the state's numerators.
    n0_v = A12 * B2 - A22 * B1
    n0_r = A21 * B1 - A11 * B2
    zero = np.zeros(np.broadcast_shapes(np.shape(n0_v), np.shape(tr)))

    def tf(second: Array, first: Array, constant: Array) -> TransferFunction:
        coefficients = np.broadcast_arrays(second + zero, first + zero, constant + zero, tr, det)
        return TransferFunction(*(scalar_or_array(c) for c in coefficients))

    return SteerTransferFunctions(
        lateral_velocity=tf(zero, B1, n0_v),
        yaw_rate=tf(zero, B2, n0_r),
        lateral_acceleration=tf(B1, n0_v + u * B2, u * n0_r),
        sideslip=tf(zero, B1 / u, n0_v / u),
    )


def has_steady_state(kart: Kart, speed: ArrayLike) -> npt.NDArray[np.bool_]:
    """Below the critical speed: a steady state exists and is approached.

    ``det A > 0`` (``tr A < 0`` at every forward speed), and ``u < u_cr`` too,
    so that the critical speed itself, where ``det A`` rounds to either sign,
    never counts as stable.
    """
    u = np.asarray(speed, dtype=float)
    u_cr = np.asarray(critical_speed(kart))
    return np.asarray(steady_state_exists(kart, u) & ~(u >= u_cr))


def steer_for_lateral_acceleration(
    kart: Kart, speed: ArrayLike, lateral_acceleration: ArrayLike
) -> ArrayLike:
    """Front steer angle (rad) whose steady state at ``speed`` (m/s) gives ``lateral_acceleration``.

    ``δ0 = a_y / H_ay(0)``, m/s² over m/s² per rad. NaN at or above the
    critical speed, where there is no steady state.
    """
    gain = np.asarray(transfer_functions(kart, speed).lateral_acceleration.steady_gain)
    a_y = np.asarray(lateral_acceleration, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        steer = a_y / gain
    return scalar_or_array(np.where(has_steady_state(kart, speed), steer, np.nan))


# ---------------------------------------------------------------------------
# The two modal functions and signals built on them


class _Mode:
    """The pair of eigenvalues of A as the functions ``F`` and ``W = 1 − F'``.

    ``F`` is the impulse response of ``1 / (s² − tr s + det)``:
    ``F = e^{σt} sin(ωt)/ω`` when underdamped (``q² = σ² − det = −ω² < 0``),
    ``F = e^{λ1 t} t φ(2qt)`` with ``φ(x) = (1 − e^{−x})/x`` otherwise, which
    stays exact through ``q → 0``. ``W`` is written as a sum of terms of one
    sign for small t, so that a short ramp loses no digits.
    """

    def __init__(self, trace: ArrayLike, determinant: ArrayLike) -> None:
        tr, det = np.broadcast_arrays(*_floats(trace, determinant))
        self.trace, self.determinant = tr, det
        self.sigma = tr / 2
        q2 = self.sigma**2 - det
        self.oscillatory = q2 < 0
        self.omega = np.sqrt(np.where(self.oscillatory, -q2, 0.0))  #: damped frequency, rad/s
        self.q = np.sqrt(np.where(self.oscillatory, 0.0, q2))
        self.lambda_2 = self.sigma - self.q  # the faster real eigenvalue, < 0 when tr < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            # det / λ2, not σ + q, which cancels near the critical speed.
            self.lambda_1 = det / self.lambda_2
        #: Re λ1, the decay rate of the slowest mode, 1/s.
        self.decay_rate = np.where(self.oscillatory, self.sigma, self.lambda_1)
        self._any_oscillatory = bool(self.oscillatory.any())
        self._all_oscillatory = bool(self.oscillatory.all())

    _ARRAYS = (
        "trace",
        "determinant",
        "sigma",
        "oscillatory",
        "omega",
        "q",
        "lambda_1",
        "lambda_2",
        "decay_rate",
    )

    def _select(
        self, key: npt.NDArray[np.bool_] | npt.NDArray[np.intp] | tuple[object, ...]
    ) -> _Mode:
        """The same modes at ``array[key]`` of every array, without recomputing them."""
        mode = object.__new__(_Mode)
        for name in self._ARRAYS:
            setattr(mode, name, getattr(self, name)[key])
        mode._any_oscillatory = bool(mode.oscillatory.any())
        mode._all_oscillatory = bool(mode.oscillatory.all())
        return mode

    def take(self, index: npt.NDArray[np.bool_] | npt.NDArray[np.intp]) -> _Mode:
        return self._select(index)

    def column(self) -> _Mode:
        return self._select((..., None))

    def basis(self, t: Array) -> tuple[Array, Array]:
        """``(F(t), W(t))`` at times ``t ≥ 0`` (s); F in s, W dimensionless."""
        t = np.asarray(t, dtype=float)
        F = W = np.zeros(np.broadcast_shapes(t.shape, self.sigma.shape))
        with np.errstate(over="ignore", invalid="ignore", under="ignore"):
            if self._any_oscillatory:
                omega = np.where(self.oscillatory, self.omega, 1.0)
                decay = np.exp(self.sigma * t)
                F_osc = decay * np.sin(omega * t) / omega
                one_minus_E = -np.expm1(self.sigma * t) + 2 * decay * np.sin(omega * t / 2) ** 2
                W_osc = one_minus_E - self.sigma * F_osc
                F, W = F_osc, W_osc
            if not self._all_oscillatory:
                F_real = np.exp(self.lambda_1 * t) * t * _phi(2 * self.q * t)
                one_minus_E = -(np.expm1(self.lambda_1 * t) + np.expm1(self.lambda_2 * t)) / 2
                W_real = one_minus_E - self.sigma * F_real
                if self._any_oscillatory:
                    F = np.where(self.oscillatory, F, F_real)
                    W = np.where(self.oscillatory, W, W_real)
                else:
                    F, W = F_real, W_real
        return F, W

    def impulse(self, t: Array) -> tuple[Array, Array]:
        """``(F(t), F'(t))`` at ``t ≥ 0`` (s), each to full relative precision: ``F' = E + σF``
        with ``E = e^{σt} cos(ωt)`` or ``(e^{λ1 t} + e^{λ2 t})/2``, not ``1 − W``."""
        t = np.asarray(t, dtype=float)
        F, _ = self.basis(t)
        E = np.zeros_like(F)
        with np.errstate(over="ignore", invalid="ignore", under="ignore"):
            if self._any_oscillatory:
                omega = np.where(self.oscillatory, self.omega, 1.0)
                E = np.exp(self.sigma * t) * np.cos(omega * t)
            if not self._all_oscillatory:
                E_real = (np.exp(self.lambda_1 * t) + np.exp(self.lambda_2 * t)) / 2
                E = np.where(self.oscillatory, E, E_real) if self._any_oscillatory else E_real
        return F, E + self.sigma * F

    def basis_over_t(self, t: Array) -> tuple[Array, Array]:
        """``(F(t)/t, W(t)/t)`` at ``t ≥ 0`` (s), with their limits ``(1, −tr)`` at ``t = 0``.

        Written with ``(e^x − 1)/x``, ``sin(x)/x`` and ``φ``, so a ramp of any
        length, down to zero, neither overflows nor loses digits.
        """
        t = np.asarray(t, dtype=float)
        F = W = np.zeros(np.broadcast_shapes(t.shape, self.sigma.shape))
        with np.errstate(over="ignore", invalid="ignore", under="ignore"):
            if self._any_oscillatory:
                omega = np.where(self.oscillatory, self.omega, 1.0)
                decay = np.exp(self.sigma * t)
                F_osc = decay * np.sinc(omega * t / np.pi)
                half = omega * t / 2
                one_minus_E = -self.sigma * _exprel(self.sigma * t) + decay * omega * np.sin(
                    half
                ) * np.sinc(half / np.pi)
                F, W = F_osc, one_minus_E - self.sigma * F_osc
            if not self._all_oscillatory:
                F_real = np.exp(self.lambda_1 * t) * _phi(2 * self.q * t)
                one_minus_E = (
                    -(
                        self.lambda_1 * _exprel(self.lambda_1 * t)
                        + self.lambda_2 * _exprel(self.lambda_2 * t)
                    )
                    / 2
                )
                W_real = one_minus_E - self.sigma * F_real
                if self._any_oscillatory:
                    F = np.where(self.oscillatory, F, F_real)
                    W = np.where(self.oscillatory, W, W_real)
                else:
                    F, W = F_real, W_real
        return F, W

    def envelope_time(self, level: Array, constant: Array, linear: Array) -> Array:
        """A time after which ``e^{Re λ1 t} (constant + linear t) ≤ level``, s (stable modes).

        Bounds any ``Δ F'(t) + b F(t)``, since ``|F| ≤ t e^{Re λ1 t}`` and
        ``|F'| ≤ (1 + |σ| t) e^{Re λ1 t}``: take ``constant = |Δ|`` and
        ``linear = |Δ σ| + |b|``.
        """
        rate = -self.decay_rate
        t = np.maximum(np.log(np.maximum(constant + linear / rate, level) / level), 1.0) / rate
        for _ in range(_MAX_ITERATIONS):
            too_early = np.exp(-rate * t) * (constant + linear * t) > level
            if not too_early.any():
                return np.asarray(t)
            t = np.where(too_early, 2 * t, t)
        raise ArithmeticError("no envelope bound found")  # pragma: no cover - rate > 0 always


@dataclass(frozen=True)
class _Signal:
    """``f(t) = c0 + c1 t + cw W(t) + cf F(t)`` for one mode; the fields broadcast."""

    mode: _Mode
    c0: Array
    c1: Array
    cw: Array
    cf: Array

    def __call__(self, t: Array) -> Array:
        F, W = self.mode.basis(t)
        return np.asarray(self.c0 + self.c1 * t + self.cw * W + self.cf * F)

    def derivative(self) -> _Signal:
        """``f'`` from ``F' = 1 − W`` and ``W' = −F'' = tr W − tr + det F``."""
        tr, det = self.mode.trace, self.mode.determinant
        return _Signal(
            self.mode,
            self.c1 - self.cw * tr + self.cf,
            np.zeros_like(self.c1),
            self.cw * tr - self.cf,
            self.cw * det,
        )

    def scaled(self, factor: Array | float, offset: Array | float = 0.0) -> _Signal:
        """``factor · f + offset``."""
        return _Signal(
            self.mode,
            factor * self.c0 + offset,
            factor * self.c1,
            factor * self.cw,
            factor * self.cf,
        )

    def take(self, index: npt.NDArray[np.bool_] | npt.NDArray[np.intp]) -> _Signal:
        return _Signal(
            self.mode.take(index), self.c0[index], self.c1[index], self.cw[index], self.cf[index]
        )

    def column(self) -> _Signal:
        return _Signal(
            self.mode.column(),
            self.c0[..., None],
            self.c1[..., None],
            self.cw[..., None],
            self.cf[..., None],
        )

    @property
    def limit(self) -> Array:
        """``f(∞)`` of a signal without a linear term (stable modes)."""
        return self.c0 + self.cw

    def excess(self, t: Array) -> Array:
        """``f(t) − f(∞) = −cw F'(t) + cf F(t)`` of a signal without a linear term, to full
        relative precision however small it has decayed."""
        F, F_prime = self.mode.impulse(t)
        return np.asarray(-self.cw * F_prime + self.cf * F)

    def stationary_point(self, k: int) -> Array:
        """The k-th (from 0) stationary point ``t ≥ 0`` of a signal without a linear term, s.

        ``f' = α F' + β F`` with ``α = cf − cw tr``, ``β = cw det``. Underdamped,
        its zeros are ``(θ0 + kπ)/ω`` with ``tan θ0 = −α ω / (α σ + β)``;
        otherwise there is at most one, ``e^{2qt} = 1 + 2q t_c`` with
        ``t_c = −α / (α λ1 + β)``, i.e. ``t = t_c log(1 + 2q t_c)/(2q t_c)``.
        NaN where there is none.
        """
        m = self.mode
        alpha = self.cf - self.cw * m.trace
        beta = self.cw * m.determinant
        result = np.full(np.broadcast_shapes(np.shape(alpha), m.sigma.shape), np.nan)
        with np.errstate(divide="ignore", invalid="ignore"):
            if m._any_oscillatory:
                omega = np.where(m.oscillatory, m.omega, 1.0)
                theta_0 = np.mod(np.arctan2(alpha * omega, -(alpha * m.sigma + beta)), np.pi)
                result = np.where(m.oscillatory, (theta_0 + k * np.pi) / omega, result)
            if k == 0 and not m._all_oscillatory:
                t_c = -alpha / (alpha * m.lambda_1 + beta)
                z = 2 * m.q * t_c
                log_ratio = np.where(z > 0, np.log1p(z) / np.where(z > 0, z, 1.0), 1.0)
                t_real = np.where(np.isfinite(t_c) & (t_c >= 0), t_c * log_ratio, np.nan)
                result = np.where(m.oscillatory, result, t_real)
        return result


def _refine(f: _Signal, lo: Array, hi: Array) -> Array:
    """The root of ``f`` in each bracket ``[lo, hi]`` (``f(lo)``, ``f(hi)`` of opposite
    signs), s: :func:`kartcli.dynamics.roots.bracketed_root` to :data:`_TIME_TOLERANCE`."""
    slope = f.derivative()

    def at(index: npt.NDArray[np.intp]) -> Callable[[Array], tuple[Array, Array]]:
        value, rate = f.take(index), slope.take(index)
        return lambda t: (value(t), rate(t))

    def with_slope(t: Array) -> tuple[Array, Array]:
        return f(t), slope(t)

    return bracketed_root(with_slope, lo, hi, tolerance=_TIME_TOLERANCE, subset=at)


def _zeros(f: _Signal, end: Array, first_only: bool) -> list[Array]:
    """Zeros of a signal without a linear term on ``(0, end]``, in order; NaN-padded, 1-D.

    Between consecutive stationary points the signal is monotone, so each
    interval holds at most one zero. The transient's extrema shrink (the
    envelope decays), so once an extremum lies nearer the limit than the
    limit is to zero, no later zero exists. A zero at ``t = 0`` itself is not
    reported. An infinite ``end`` is replaced by an envelope bound.
    """
    n = f.c0.shape[0]
    limit = f.limit
    if np.isinf(end).any():
        delta, slope = -f.cw, f.cf
        bound = f.mode.envelope_time(
            np.abs(limit) / 2, np.abs(delta), np.abs(delta * f.mode.sigma) + np.abs(slope)
        )
        end = np.where(np.isinf(end), bound, end)
    lo = np.zeros(n)
    f_lo = f(lo)
    active = np.ones(n, dtype=bool)
    zeros: list[Array] = []
    k = 0
    while active.any():
        stationary = f.stationary_point(k)
        # A stationary point at or before lo (t = 0 itself) bounds an empty interval.
        interior = stationary < end
        hi = np.where(interior, np.maximum(stationary, lo), end)
        f_hi = f(hi)
        crosses = active & (((f_lo < 0) & (f_hi >= 0)) | ((f_lo > 0) & (f_hi <= 0)))
        zero = np.full(n, np.nan)
        if crosses.any():
            zero[crosses] = _refine(f.take(crosses), lo[crosses], hi[crosses])
        zeros.append(zero)
        if first_only:
            active &= ~crosses
        active &= interior & (np.abs(f_hi - limit) >= np.abs(limit))
        lo, f_lo = hi, f_hi
        k += 1
        if k > 100_000:  # pragma: no cover - the envelope decays, so this is never reached
            raise ArithmeticError("too many monotone intervals")
    return zeros


# ---------------------------------------------------------------------------
# The ramp-step response


class _RampStep(NamedTuple):
    """Response of one output to ``δ = min(t/T, 1)`` (unit δ0): during and after the ramp.

    ``ramp(t)`` for ``0 ≤ t ≤ T`` is ``[H0 t + H'(0) W(t) + G F(t)] / T`` (the
    unit-ramp response over T, ``G = n2 + H'(0) tr − H0``); ``hold(τ)`` for
    ``τ = t − T ≥ 0`` is ``H0 + Δ F'(τ) + (ẏ(T+) − tr Δ) F(τ)`` from the value
    ``H0 + Δ`` and slope ``ẏ(T+)`` at the end of the ramp. For ``T = 0`` the
    hold is the step response, from ``n2`` with slope ``n1 + n2 tr``.
    """

    steady: Array  # H0
    slope_gain: Array  # H'(0), s per rad × output unit
    g: Array  # G = n2 + H'(0) tr − H0
    step: _Signal  # unit step response
    ramp: _Signal
    hold: _Signal
    ramp_time: Array


def _ramp_step(tf: TransferFunction, ramp_time: ArrayLike) -> _RampStep:
    n2, n1, n0, tr, det, T = np.broadcast_arrays(*_floats(*tf, ramp_time))
    mode = _Mode(tr, det)
    # At the critical speed det is 0 and H0, H1 infinite: there is no steady state,
    # and every coefficient that follows is NaN, as the figures are there.
    with np.errstate(divide="ignore", invalid="ignore"):
        H0 = n0 / det
        H1 = (n1 * det + n0 * tr) / det**2  # H'(0)
        G = n2 + H1 * tr - H0
        markov_1 = n1 + n2 * tr  # initial slope of the step response
        D0 = n2 - H0
        step = _Signal(mode, n2, np.zeros_like(T), -D0, markov_1 - tr * D0)
        # The ramp as a signal is used only where T ≥ _SHORTEST_RAMP, so 1/T stays finite.
        T_ = np.where(T >= _SHORTEST_RAMP, T, 1.0)
        ramp = _Signal(mode, np.zeros_like(T), H0 / T_, H1 / T_, G / T_)
        # Value and slope at the end of the ramp, from F(T)/T and W(T)/T: exact down to
        # T = 0, where they are the step's n2 − H0 and n1 + n2 tr.
        F_T, W_T = mode.basis_over_t(T)
        delta = H1 * W_T + G * F_T
        slope = -D0 * W_T + (markov_1 - tr * D0) * F_T
        hold = _Signal(mode, H0 + delta, np.zeros_like(T), -delta, slope - tr * delta)
    return _RampStep(H0, H1, G, step, ramp, hold, T)


def ramp_step_response(
    tf: TransferFunction, steer_angle: ArrayLike, ramp_time: ArrayLike, time: ArrayLike
) -> ArrayLike:
    """Response of one output to ``δ(t) = δ0 min(t/T, 1)`` at ``time`` (s), in closed form.

    Zero before ``t = 0``; at ``t = 0`` of an ideal step (``T = 0``) the value
    is the one at ``0+``, ``n2 δ0``. Broadcasts ``tf``, ``steer_angle`` (rad),
    ``ramp_time`` (s) and ``time``.
    """
    t = np.asarray(time, dtype=float)
    rs = _ramp_step(tf, ramp_time)
    T = rs.ramp_time
    # During the ramp, (t/T) [H0 + H'(0) W(t)/t + G F(t)/t]: finite for any T > 0.
    t_ramp = np.clip(t, 0.0, T)
    F_t, W_t = rs.step.mode.basis_over_t(t_ramp)
    with np.errstate(divide="ignore", invalid="ignore"):
        fraction = np.where(T > 0, t_ramp / np.where(T > 0, T, 1.0), 0.0)
    during = fraction * (rs.steady + rs.slope_gain * W_t + rs.g * F_t)
    after = rs.hold(np.clip(t - T, 0.0, None))
    unit = np.where(t < 0, 0.0, np.where(t < rs.ramp_time, during, after))
    return scalar_or_array(np.asarray(steer_angle, dtype=float) * unit)


# ---------------------------------------------------------------------------
# Step-steer metrics


class StepMetrics(NamedTuple):
    """ISO 7401 step-steer metrics of one output (SI); times from t50 = T/2."""

    steady: ArrayLike  #: steady value after the step, output unit
    response_time: ArrayLike  #: t50 to the first reaching of 90 % of steady, s (may be < 0)
    #: t50 to the global maximum, s; NaN when it never exceeds steady by more than
    #: :data:`OVERSHOOT_THRESHOLD`
    peak_time: ArrayLike
    #: (maximum − steady) / steady; 0 when that is at most :data:`OVERSHOOT_THRESHOLD`
    overshoot: ArrayLike


class StepSteer(NamedTuple):
    """A ramp-step steer test at one speed (SI)."""

    steer_angle: ArrayLike  #: δ0, rad
    ramp_time: ArrayLike  #: T, s
    yaw_rate: StepMetrics  #: r, rad/s
    lateral_acceleration: StepMetrics  #: a_y = v̇ + u r, m/s²
    sideslip_steady: ArrayLike  #: β = v/u at G in the steady state, rad
    tb_factor: ArrayLike  #: yaw-rate peak time × |steady sideslip|, s·rad; NaN without a peak


def step_metrics(
    tf: TransferFunction,
    steer_angle: ArrayLike,
    ramp_time: ArrayLike = DEFAULT_RAMP_TIME,
    stable: npt.NDArray[np.bool_] | None = None,
) -> StepMetrics:
    """Step-steer metrics of one output for ``δ(t) = δ0 min(t/T, 1)``.

    Parameters
    ----------
    tf : TransferFunction
        From δ to the output.
    steer_angle : float or ndarray
        δ0, rad (either sign; the metrics follow the response towards its
        steady value).
    ramp_time : float or ndarray
        T, s; 0 is an ideal step.
    stable : bool or ndarray, optional
        Where a steady state exists; by default ``tr < 0`` and ``det > 0``.

    Returns
    -------
    StepMetrics
        The steady value ``δ0 H(0)`` and, from ``t50 = T/2``: the first time
        the response reaches 90 % of it; the time of its global maximum over
        ``t ≥ 0`` (the end of the ramp, or ``0+`` for an ideal step, when
        that is the maximum) when the maximum exceeds the steady value by
        more than :data:`OVERSHOOT_THRESHOLD` of it; the overshoot
        ``(max − steady)/steady``, 0 at or below that threshold. NaN without a
        steady state or with ``δ0 = 0``.
    """
    delta_0 = np.asarray(steer_angle, dtype=float)
    T = np.asarray(ramp_time, dtype=float)
    shape = np.broadcast_shapes(*(np.shape(c) for c in tf), delta_0.shape, T.shape)
    rs = _ramp_step(TransferFunction(*(np.broadcast_to(c, shape) for c in tf)), T)
    steady = delta_0 * rs.steady
    ok = np.isfinite(steady) & (steady != 0)
    tr, det = np.asarray(tf.trace), np.asarray(tf.determinant)
    ok &= np.asarray((tr < 0) & (det > 0) if stable is None else stable)
    ok = np.broadcast_to(ok, shape).ravel()
    response_time, peak_time, overshoot = (np.full(ok.shape, np.nan) for _ in range(3))
    if ok.any():
        times = _normalised_metrics(_flatten(rs).take_points(ok))
        response_time[ok], peak_time[ok], overshoot[ok] = times
    return StepMetrics(
        steady=scalar_or_array(np.broadcast_to(steady, shape)),
        response_time=scalar_or_array(response_time.reshape(shape)),
        peak_time=scalar_or_array(peak_time.reshape(shape)),
        overshoot=scalar_or_array(overshoot.reshape(shape)),
    )


class _FlatRampStep(NamedTuple):
    """A :class:`_RampStep` with every array 1-D and normalised by its steady value."""

    step: _Signal
    ramp: _Signal
    hold: _Signal
    ramp_time: Array

    def take_points(self, index: npt.NDArray[np.bool_]) -> _FlatRampStep:
        return _FlatRampStep(
            self.step.take(index),
            self.ramp.take(index),
            self.hold.take(index),
            self.ramp_time[index],
        )


def _flatten(rs: _RampStep, normalised: bool = True) -> _FlatRampStep:
    """Ravel every array and, when ``normalised``, divide the signals by H0 (their steady
    value per unit δ0)."""
    mode = rs.step.mode
    flat_mode = _Mode(mode.trace.ravel(), mode.determinant.ravel())
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = 1 / rs.steady.ravel() if normalised else np.ones(rs.steady.size)

    def flat(s: _Signal) -> _Signal:
        return _Signal(
            flat_mode,
            s.c0.ravel() * scale,
            s.c1.ravel() * scale,
            s.cw.ravel() * scale,
            s.cf.ravel() * scale,
        )

    return _FlatRampStep(flat(rs.step), flat(rs.ramp), flat(rs.hold), rs.ramp_time.ravel())


class _Instants(NamedTuple):
    """Where a response whose steady value is 1 reaches 90 % and peaks (absolute times, s)."""

    t_90: Array
    #: t_90 is the start of the response (an ideal step, or the end of a ramp too short to
    #: analyse, already above 90 %), not a crossing: it does not move with the kart.
    t_90_pinned: npt.NDArray[np.bool_]
    peak_at: Array
    #: max of y − 1; the peak exists where it is above :data:`OVERSHOOT_THRESHOLD`
    peak_excess: Array
    #: The peak is a stationary point (ẏ = 0), not the start or the end of the ramp.
    peak_stationary: npt.NDArray[np.bool_]


def _normalised_metrics(rs: _FlatRampStep) -> tuple[Array, Array, Array]:
    """Response time, peak time and overshoot of a response whose steady value is 1."""
    instants = _instants(rs)
    t_50 = rs.ramp_time / 2
    exceeds = instants.peak_excess > OVERSHOOT_THRESHOLD
    return (
        instants.t_90 - t_50,
        np.where(exceeds, instants.peak_at - t_50, np.nan),
        np.where(exceeds, instants.peak_excess, 0.0),
    )


def _instants(rs: _FlatRampStep) -> _Instants:
    """The first 90 % crossing and the global maximum of a response whose steady value is 1."""
    T = rs.ramp_time
    n = T.shape[0]
    is_ramp = T >= _SHORTEST_RAMP
    t_90 = np.full(n, np.nan)
    peak_excess = np.full(n, -np.inf)  # max of y/y_ss − 1
    peak_at = np.zeros(n)
    peak_stationary = np.zeros(n, dtype=bool)

    # During the ramp, y' is the step response over T: y is monotone between its zeros.
    if is_ramp.any():
        index = np.flatnonzero(is_ramp)
        step, ramp, T_r = rs.step.take(index), rs.ramp.take(index), T[index]
        zeros = _zeros(step, T_r, first_only=False)
        bounds = np.column_stack([np.zeros_like(T_r), *zeros, T_r])
        bounds = np.fmax.accumulate(bounds, axis=1)  # a missing zero repeats the bound before it
        values = ramp.column()(bounds)
        best = np.argmax(values, axis=1)
        rows = np.arange(index.size)
        peak_excess[index] = values[rows, best] - 1
        peak_at[index] = bounds[rows, best]
        peak_stationary[index] = (best > 0) & (best < bounds.shape[1] - 1)
        reaches = values >= RESPONSE_LEVEL
        crosses = np.asarray(reaches.any(axis=1))
        if crosses.any():
            first = np.argmax(reaches, axis=1)[crosses]
            rows_c = rows[crosses]
            t_90[index[crosses]] = _refine(
                ramp.take(crosses).scaled(1.0, -RESPONSE_LEVEL),
                bounds[rows_c, first - 1],
                bounds[rows_c, first],
            )

    # After the ramp (or from 0+ for an ideal step) the extrema are in closed form. Their
    # excess over 1 is evaluated as Δ F' + b F, not as y − 1, so that a stationary point
    # long after the step (just below critical damping) is not decided by rounding.
    hold = rs.hold
    candidates = [np.zeros(n), hold.stationary_point(0), hold.stationary_point(1)]
    for tau in candidates:
        excess = np.where(np.isnan(tau), -np.inf, hold.excess(np.nan_to_num(tau)))
        better = excess > peak_excess
        peak_excess = np.where(better, excess, peak_excess)
        peak_at = np.where(better, T + tau, peak_at)
        peak_stationary = np.where(better, tau > 0, peak_stationary)
    pending = np.isnan(t_90)
    starts_above = pending & (hold(np.zeros(n)) >= RESPONSE_LEVEL)
    t_90[starts_above] = T[starts_above]
    pending &= ~starts_above
    if pending.any():
        zeros = _zeros(
            hold.take(pending).scaled(1.0, -RESPONSE_LEVEL),
            np.full(int(pending.sum()), np.inf),
            first_only=True,
        )
        t_90[pending] = T[pending] + np.fmin.reduce(np.column_stack(zeros), axis=1)
    return _Instants(t_90, starts_above, peak_at, peak_excess, peak_stationary)


def step_steer(
    kart: Kart,
    speed: ArrayLike,
    steer_angle: ArrayLike,
    ramp_time: ArrayLike = DEFAULT_RAMP_TIME,
) -> StepSteer:
    """The ISO 7401 ramp-step steer test, ``δ(t) = δ0 min(t/T, 1)``, at ``speed`` (m/s).

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    steer_angle : float or ndarray
        Final front steer angle δ0, rad (see :func:`steer_for_lateral_acceleration`).
    ramp_time : float or ndarray
        Duration T of the steer ramp, s; 0 is an ideal step.

    Returns
    -------
    StepSteer
        Steady values and, for yaw rate and lateral acceleration, response
        time, peak time and overshoot (see :func:`step_metrics`); the TB
        factor is the yaw-rate peak time times the magnitude of the steady
        sideslip angle. Every metric is NaN at or above the critical speed.
    """
    tfs = transfer_functions(kart, speed)
    stable = has_steady_state(kart, speed)
    delta_0 = np.asarray(steer_angle, dtype=float)
    yaw = step_metrics(tfs.yaw_rate, delta_0, ramp_time, stable)
    lateral = step_metrics(tfs.lateral_acceleration, delta_0, ramp_time, stable)
    sideslip = np.where(stable, delta_0 * np.asarray(tfs.sideslip.steady_gain), np.nan)
    shape = np.shape(yaw.steady)
    return StepSteer(
        steer_angle=scalar_or_array(np.broadcast_to(delta_0, shape)),
        ramp_time=scalar_or_array(np.broadcast_to(np.asarray(ramp_time, dtype=float), shape)),
        yaw_rate=yaw._replace(steady=scalar_or_array(np.where(stable, yaw.steady, np.nan))),
        lateral_acceleration=lateral._replace(
            steady=scalar_or_array(np.where(stable, lateral.steady, np.nan))
        ),
        sideslip_steady=scalar_or_array(np.broadcast_to(sideslip, shape)),
        tb_factor=scalar_or_array(np.asarray(yaw.peak_time) * np.abs(sideslip)),
    )


def slip_angle_difference(kart: Kart, speed: ArrayLike) -> TransferFunction:
    """The transfer function from δ to the slip-angle difference ``α1 − α2``, rad per rad.

    ``α1 − α2 = δ − l r / u`` at every instant (docs/model.md, "Slip angles"),
    so it is ``1 − (l/u) H_r`` over the same ``p(s)``: ``n2 = 1``,
    ``n1 = −tr − (l/u) n1_r``, ``n0 = det − (l/u) n0_r``.
    """
    u = np.asarray(speed, dtype=float)
    yaw = transfer_functions(kart, u).yaw_rate
    n1_r, n0_r, tr, det = _floats(yaw.n1, yaw.n0, yaw.trace, yaw.determinant)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        reach = np.asarray(kart.l, dtype=float) / u  # l/u, s
        n1 = -tr - reach * n1_r
        n0 = det - reach * n0_r
    coefficients = np.broadcast_arrays(np.ones_like(n0), n1, n0, tr, det)
    return TransferFunction(*(scalar_or_array(c) for c in coefficients))


def peak_magnitude(
    tf: TransferFunction,
    steer_angle: ArrayLike,
    ramp_time: ArrayLike = DEFAULT_RAMP_TIME,
    stable: npt.NDArray[np.bool_] | None = None,
) -> ArrayLike:
    """The largest magnitude ``sup |y(t)|`` over ``t ≥ 0`` of the response to
    ``δ(t) = δ0 min(t/T, 1)``, exactly: no time grid.

    During the ramp ``ẏ`` is the step response over T, so ``y`` is monotone
    between the step response's zeros and its extremes there are at those
    zeros and at T. After the ramp the extrema alternate about the steady
    value inside a decaying envelope, so the largest and the smallest are
    among ``τ = 0`` and the first two stationary points; where the response
    creeps up to its steady value instead, that value, approached as
    ``t → ∞``, is the supremum (docs/model.md, "Step-steer metrics").

    Parameters
    ----------
    tf : TransferFunction
        From δ to the output.
    steer_angle : float or ndarray
        δ0, rad.
    ramp_time : float or ndarray
        T, s; 0 is an ideal step (then the value at ``0+`` counts).
    stable : bool or ndarray, optional
        Where a steady state exists; by default ``tr < 0`` and ``det > 0``.

    Returns
    -------
    float or ndarray
        ``sup |y|`` in the output's unit; NaN without a steady state, where the
        response diverges (or at the critical speed, where it grows without bound).
    """
    delta_0 = np.asarray(steer_angle, dtype=float)
    T = np.asarray(ramp_time, dtype=float)
    shape = np.broadcast_shapes(*(np.shape(c) for c in tf), delta_0.shape, T.shape)
    rs = _ramp_step(TransferFunction(*(np.broadcast_to(c, shape) for c in tf)), T)
    tr, det = np.asarray(tf.trace), np.asarray(tf.determinant)
    ok = np.isfinite(delta_0 * rs.steady) & np.isfinite(rs.ramp_time)
    ok &= np.asarray((tr < 0) & (det > 0) if stable is None else stable)
    ok = np.broadcast_to(ok, shape).ravel()
    peak = np.full(ok.shape, np.nan)
    if ok.any():
        per_unit = _largest_magnitude(_flatten(rs, normalised=False).take_points(ok))
        peak[ok] = np.abs(np.broadcast_to(delta_0, shape).ravel()[ok]) * per_unit
    return scalar_or_array(peak.reshape(shape))


def _largest_magnitude(rs: _FlatRampStep) -> Array:
    """``sup |y|`` over ``t ≥ 0`` per unit δ0 of each (stable) response, 1-D."""
    T = rs.ramp_time
    hold = rs.hold
    largest = np.abs(hold.limit)
    is_ramp = T >= _SHORTEST_RAMP
    if is_ramp.any():
        index = np.flatnonzero(is_ramp)
        step, ramp, T_r = rs.step.take(index), rs.ramp.take(index), T[index]
        zeros = _zeros(step, T_r, first_only=False)
        bounds = np.column_stack([np.zeros_like(T_r), *zeros, T_r])
        bounds = np.fmax.accumulate(bounds, axis=1)  # a missing zero repeats the bound before it
        values = np.abs(ramp.column()(bounds))
        largest[index] = np.fmax(largest[index], values.max(axis=1))
    for tau in (np.zeros(T.shape), hold.stationary_point(0), hold.stationary_point(1)):
        value = np.abs(hold.limit + hold.excess(np.nan_to_num(tau)))
        largest = np.where(np.isnan(tau), largest, np.fmax(largest, value))
    return largest


# ---------------------------------------------------------------------------
# Time histories


class StepSteerHistory(NamedTuple):
    """Time histories of a ramp-step steer (SI), broadcast over points and times."""

    time: ArrayLike  #: t, s
    steer_angle: ArrayLike  #: δ(t), rad
    lateral_velocity: ArrayLike  #: v, m/s
    yaw_rate: ArrayLike  #: r, rad/s
    lateral_acceleration: ArrayLike  #: a_y = v̇ + u r, m/s²
    sideslip: ArrayLike  #: β = v/u, rad


def step_steer_history(
    kart: Kart,
    speed: ArrayLike,
    steer_angle: ArrayLike,
    ramp_time: ArrayLike,
    time: ArrayLike,
) -> StepSteerHistory:
    """The closed-form response to ``δ(t) = δ0 min(t/T, 1)`` at times ``time`` (s).

    Parameters broadcast against each other (give ``time`` a trailing axis of
    its own to get a history per point). Above the critical speed the linear
    response diverges and is returned as such; at exactly ``det A = 0`` it
    is NaN.
    """
    t = np.asarray(time, dtype=float)
    delta_0 = np.asarray(steer_angle, dtype=float)
    T = np.asarray(ramp_time, dtype=float)
    tfs = transfer_functions(kart, speed)
    ramping = np.clip(t, 0.0, T) / np.where(T > 0, T, 1.0)  # t/T during the ramp, ≤ 1
    steer = delta_0 * np.where(T > 0, ramping, t >= 0)
    outputs = [np.asarray(ramp_step_response(tf, delta_0, T, t)) for tf in tfs]
    shape = np.broadcast_shapes(steer.shape, *(o.shape for o in outputs))
    v, r, a_y, beta = (scalar_or_array(np.broadcast_to(o, shape)) for o in outputs)
    return StepSteerHistory(
        time=scalar_or_array(np.broadcast_to(t, shape)),
        steer_angle=scalar_or_array(np.broadcast_to(steer, shape)),
        lateral_velocity=v,
        yaw_rate=r,
        lateral_acceleration=a_y,
        sideslip=beta,
    )


def default_duration(kart: Kart, speed: ArrayLike, ramp_time: ArrayLike) -> ArrayLike:
    """The ramp plus the time for the slowest mode to decay to 1 %, at most 30 s.

    ``T + ln(100) / (−Re λ1)``; 30 s where no mode decays (at or above the
    critical speed).
    """
    mode = _Mode(trace(kart, speed), determinant(kart, speed))
    T = np.asarray(ramp_time, dtype=float)
    rate = -mode.decay_rate
    with np.errstate(divide="ignore", invalid="ignore"):
        duration = T + math.log(1 / SETTLED) / rate
    duration = np.where(rate > 0, np.minimum(duration, MAX_DURATION), MAX_DURATION)
    return scalar_or_array(np.where(has_steady_state(kart, speed), duration, MAX_DURATION))


# ---------------------------------------------------------------------------
# Frequency response


class FrequencyMetrics(NamedTuple):
    """Frequency-response metrics of one transfer function (SI; frequencies in Hz)."""

    gain_steady: ArrayLike  #: |H(0)|, output per rad
    resonance_frequency: ArrayLike  #: f of the global maximum of |H| above |H(0)|, Hz; or NaN
    peak_ratio: ArrayLike  #: sup |H| / |H(0)|: 1 when |H| never exceeds |H(0)|
    phase_1hz: ArrayLike  #: phase of H at 1 Hz, rad; negative when the output lags
    bandwidth: ArrayLike  #: lowest f with |H| = |H(0)|/√2, Hz; NaN when it never falls that low


class FrequencyResponse(NamedTuple):
    """Frequency-response metrics of yaw rate and lateral acceleration to steer."""

    yaw_rate: FrequencyMetrics
    lateral_acceleration: FrequencyMetrics


def frequency_metrics(
    tf: TransferFunction, stable: npt.NDArray[np.bool_] | None = None
) -> FrequencyMetrics:
    """Resonance, peak ratio, phase at 1 Hz and bandwidth of ``H(jω)``, exactly.

    With ``x = ω²``, ``|H|² = N(x)/P(x)`` is a ratio of quadratics,
    ``N = n2² x² + (n1² − 2 n0 n2) x + n0²`` and
    ``P = x² + (tr² − 2 det) x + det²``. Its stationary points are the roots
    of the quadratic ``N'P − NP'`` (the cubic terms cancel), the half-power
    point the lowest positive root of ``N − |H(0)|² P / 2``. When the
    supremum of |H| is its high-frequency limit ``|n2|`` (lateral
    acceleration through the direct term, often), the resonance frequency is
    NaN and the peak ratio is ``|n2| / |H(0)|``.

    Parameters
    ----------
    tf : TransferFunction
    stable : bool or ndarray, optional
        Where a steady state exists; by default ``tr < 0`` and ``det > 0``.
        Every metric is NaN elsewhere.
    """
    n2, n1, n0, tr, det = np.broadcast_arrays(*_floats(*tf))
    ok = (tr < 0) & (det > 0) if stable is None else np.asarray(stable)
    # Coefficients that overflowed (a speed of 1e-160 m/s, det A ~ 1/u²) give no metric.
    finite = np.isfinite(n2) & np.isfinite(n1) & np.isfinite(n0) & np.isfinite(tr)
    ok = np.broadcast_to(ok, n0.shape) & (n0 != 0) & finite & np.isfinite(det)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        gain_0 = np.abs(n0 / det)  # not √(n0²/det²): det² overflows first
        # |H|² = (a x² + b x + c) / (x² + B x + C)
        a, b, c = n2**2, n1**2 - 2 * n0 * n2, n0**2
        B, C = tr**2 - 2 * det, det**2
        gain_0_squared = c / C
        roots = _positive_roots(a * B - b, 2 * (a * C - c), b * C - c * B)
        values = [
            np.where(np.isnan(x), -np.inf, ((a * x + b) * x + c) / ((x + B) * x + C)) for x in roots
        ]
        finite_best = np.maximum(values[0], values[1])
        finite_at = np.where(values[0] >= values[1], roots[0], roots[1])
        resonant = (finite_best > gain_0_squared) & (finite_best > a)
        rising = ~resonant & (a > gain_0_squared)
        peak_squared = np.where(resonant, finite_best, np.where(rising, a, gain_0_squared))
        peak_ratio = np.sqrt(peak_squared / gain_0_squared)
        k = gain_0_squared / 2
        half_power = _positive_roots(a - k, b - k * B, c / 2)[0]
    to_hz = 1 / (2 * np.pi)
    phase = tf.phase(PHASE_FREQUENCY)

    def masked(value: npt.ArrayLike) -> ArrayLike:
        return scalar_or_array(np.where(ok, value, np.nan))

    return FrequencyMetrics(
        gain_steady=masked(gain_0),
        resonance_frequency=masked(np.where(resonant, np.sqrt(finite_at) * to_hz, np.nan)),
        peak_ratio=masked(peak_ratio),
        phase_1hz=masked(phase),
        bandwidth=masked(np.sqrt(half_power) * to_hz),
    )


def _positive_roots(a: Array, b: Array, c: Array) -> tuple[Array, Array]:
    """The real roots ``x > 0`` of ``a x² + b x + c``, smaller first, NaN where missing.

    ``q = −(b + sign(b) √(b² − 4ac))/2`` gives the roots ``q/a`` and ``c/q``
    without cancellation; a vanishing ``a`` leaves the one root ``−c/b``.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        discriminant = b**2 - 4 * a * c
        real = discriminant >= 0
        q = -(b + np.copysign(np.sqrt(np.where(real, discriminant, 0.0)), b)) / 2
        x1, x2 = q / a, c / q
        x1 = np.where(real & np.isfinite(x1) & (x1 > 0), x1, np.nan)
        x2 = np.where(real & np.isfinite(x2) & (x2 > 0), x2, np.nan)
    return np.fmin(x1, x2), np.where(np.isnan(x1) | np.isnan(x2), np.nan, np.fmax(x1, x2))


def frequency_response(kart: Kart, speed: ArrayLike) -> FrequencyResponse:
    """Frequency-response metrics of ``r/δ`` and ``a_y/δ`` at ``speed`` (m/s).

    NaN at or above the critical speed. See :func:`frequency_metrics`.
    """
    tfs = transfer_functions(kart, speed)
    stable = has_steady_state(kart, speed)
    return FrequencyResponse(
        yaw_rate=frequency_metrics(tfs.yaw_rate, stable),
        lateral_acceleration=frequency_metrics(tfs.lateral_acceleration, stable),
    )


def _phi(x: Array) -> Array:
    """``(1 − e^{−x}) / x`` for ``x ≥ 0``, 1 at 0."""
    x = np.asarray(x)
    safe = np.where(x > 0, x, 1.0)
    return np.where(x > 0, -np.expm1(-safe) / safe, 1.0)


def _exprel(x: Array) -> Array:
    """``(e^x − 1) / x``, 1 at 0."""
    x = np.asarray(x)
    safe = np.where(x != 0, x, 1.0)
    return np.where(x != 0, np.expm1(safe) / safe, 1.0)


def _floats(*values: ArrayLike) -> list[Array]:
    return [np.asarray(v, dtype=float) for v in values]


# ---------------------------------------------------------------------------
# Derivatives with respect to the transfer-function coefficients

#: The coefficients every transient metric depends on (with the ramp time).
COEFFICIENTS = ("n2", "n1", "n0", "trace", "determinant")


class CoefficientPartials(NamedTuple):
    """A metric and its partial derivatives by :data:`COEFFICIENTS`, SI."""

    value: Array
    d: dict[str, Array]


def _exact_gq(mode: _Mode, t: Array) -> Array:
    """``∂F/∂q² = e^{σt} t³ S'(q² t²)`` (s³), with ``S(z) = sinh(√z)/√z``, ``S' = (C − S)/(2z)``.

    The series ``S'(z) = Σ k z^(k−1)/(2k+1)!`` for ``|z| < 1/2`` (where ``C − S``
    cancels), ``(t E − F)/(2 q²)`` with E and F in their overflow-free forms beyond.
    """
    t = np.asarray(t, dtype=float)
    q2 = mode.sigma**2 - mode.determinant
    z = q2 * t**2
    F, F_prime = mode.impulse(t)
    E = F_prime - mode.sigma * F
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        far = (t * E - F) / (2 * np.where(q2 != 0, q2, 1.0))
        series = np.zeros_like(z)
        power = np.ones_like(z)
        factorial = 6.0  # (2k + 1)! for k = 1
        for k in range(1, 12):
            series = series + k * power / factorial
            power = power * z
            factorial *= (2 * k + 2) * (2 * k + 3)
        near = np.exp(mode.sigma * t) * t**3 * series
    return np.asarray(np.where(np.abs(z) < 0.5, near, far))


class _BasisPartials(NamedTuple):
    """F, F' and their partials by tr and det at one set of times."""

    F: Array
    F_prime: Array
    dF: dict[str, Array]  # by "trace", "determinant"
    dF_prime: dict[str, Array]


def _basis_partials(mode: _Mode, t: Array) -> _BasisPartials:
    """``∂/∂σ`` and ``∂/∂q²`` of F and F', as partials by tr and det.

    ``∂F/∂σ = t F``, ``∂F/∂q² = e^{σt} t³ S'``; ``∂F'/∂σ = t F' + F``,
    ``∂F'/∂q² = t F/2 + σ ∂F/∂q²``; with σ = tr/2 and q² = tr²/4 − det,
    ``∂/∂tr = ∂/∂σ / 2 + σ ∂/∂q²`` and ``∂/∂det = −∂/∂q²``.
    """
    t = np.asarray(t, dtype=float)
    F, F_prime = mode.impulse(t)
    gq = _exact_gq(mode, t)
    sigma = mode.sigma
    dF_sigma, dF_q2 = t * F, gq
    dFp_sigma, dFp_q2 = t * F_prime + F, t * F / 2 + sigma * gq
    return _BasisPartials(
        F,
        F_prime,
        {"trace": dF_sigma / 2 + sigma * dF_q2, "determinant": -dF_q2},
        {"trace": dFp_sigma / 2 + sigma * dFp_q2, "determinant": -dFp_q2},
    )


def _over_ramp_partials(mode: _Mode, T: Array) -> _BasisPartials:
    """As :func:`_basis_partials` for ``F(T)/T`` and ``W(T)/T``, exact down to ``T = 0``
    (returned in the F and F' fields)."""
    fT, wT = mode.basis_over_t(T)
    F_T, Fp_T = mode.impulse(T)
    sigma = mode.sigma
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        z = (sigma**2 - mode.determinant) * T**2
        series = np.zeros_like(z)
        power = np.ones_like(z)
        factorial = 6.0
        for k in range(1, 12):
            series = series + k * power / factorial
            power = power * z
            factorial *= (2 * k + 2) * (2 * k + 3)
        gq_over_T = np.where(
            np.abs(z) < 0.5,
            np.exp(sigma * T) * T**2 * series,
            _exact_gq(mode, T) / np.where(T > 0, T, 1.0),
        )
    d_fT_sigma, d_fT_q2 = F_T, gq_over_T
    # W = 1 − F': ∂W/∂σ / T = −(F'(T) + F(T)/T), ∂W/∂q² / T = −(F(T)/2 + σ ∂F/∂q² / T)
    d_wT_sigma, d_wT_q2 = -(Fp_T + fT), -(F_T / 2 + sigma * gq_over_T)
    return _BasisPartials(
        fT,
        wT,
        {"trace": d_fT_sigma / 2 + sigma * d_fT_q2, "determinant": -d_fT_q2},
        {"trace": d_wT_sigma / 2 + sigma * d_wT_q2, "determinant": -d_wT_q2},
    )


def _unit(name: str, shape: tuple[int, ...]) -> dict[str, Array]:
    """The partials of the coefficient ``name`` itself: 1 by itself, 0 by the others."""
    return {c: np.full(shape, 1.0 if c == name else 0.0) for c in COEFFICIENTS}


def _response_partials(
    p: dict[str, Array], T: Array, t: Array
) -> tuple[Array, Array, Array, dict[str, Array], dict[str, Array]]:
    """``y``, ``ẏ``, ``ÿ`` of the response over its steady value at ``t`` (s), and the partials
    ``∂y/∂c``, ``∂ẏ/∂c`` at fixed t for every coefficient c (1-D arrays).

    Ramp (``t < T``): ``y = (t + h W + g F)/T``, ``ẏ = ŝ/T`` with the step response
    ``ŝ = 1 + D0 F' + c1 F``; hold: ``y = 1 + Δ F'(τ) + b F(τ)``, ``ẏ = α F' + β F``,
    where ``h = n1/n0 + tr/det``, ``g = n2 det/n0 + h tr − 1``, ``D0 = n2 det/n0 − 1``,
    ``c1 = (n1 + n2 tr) det/n0 − tr D0``, ``Δ = h W(T)/T + g F(T)/T``,
    ``α = −D0 W(T)/T + c1 F(T)/T``, ``b = α − tr Δ``, ``β = −Δ det``.
    """
    n2, n1, n0, tr, det = (p[c] for c in COEFFICIENTS)
    shape = n0.shape
    one = {c: _unit(c, shape) for c in COEFFICIENTS}
    mode = _Mode(tr, det)
    ratio = det / n0  # 1/H0
    d_ratio = {c: one["determinant"][c] / n0 - det / n0**2 * one["n0"][c] for c in COEFFICIENTS}
    h = n1 / n0 + tr / det
    d_h = {
        c: one["n1"][c] / n0
        - n1 / n0**2 * one["n0"][c]
        + one["trace"][c] / det
        - tr / det**2 * one["determinant"][c]
        for c in COEFFICIENTS
    }
    g = n2 * ratio + h * tr - 1
    d_g = {
        c: one["n2"][c] * ratio + n2 * d_ratio[c] + d_h[c] * tr + h * one["trace"][c]
        for c in COEFFICIENTS
    }
    D0 = n2 * ratio - 1
    d_D0 = {c: one["n2"][c] * ratio + n2 * d_ratio[c] for c in COEFFICIENTS}
    m1 = (n1 + n2 * tr) * ratio
    d_m1 = {
        c: (one["n1"][c] + tr * one["n2"][c] + n2 * one["trace"][c]) * ratio
        + (n1 + n2 * tr) * d_ratio[c]
        for c in COEFFICIENTS
    }
    c1 = m1 - tr * D0
    d_c1 = {c: d_m1[c] - D0 * one["trace"][c] - tr * d_D0[c] for c in COEFFICIENTS}
    ends = _over_ramp_partials(mode, T)  # F(T)/T in .F, W(T)/T in .F_prime
    fT, wT = ends.F, ends.F_prime
    delta = h * wT + g * fT
    d_delta = {
        c: d_h[c] * wT + h * ends.dF_prime.get(c, 0.0) + d_g[c] * fT + g * ends.dF.get(c, 0.0)
        for c in COEFFICIENTS
    }
    alpha = -D0 * wT + c1 * fT
    d_alpha = {
        c: -d_D0[c] * wT - D0 * ends.dF_prime.get(c, 0.0) + d_c1[c] * fT + c1 * ends.dF.get(c, 0.0)
        for c in COEFFICIENTS
    }
    b = alpha - tr * delta
    d_b = {c: d_alpha[c] - tr * d_delta[c] - delta * one["trace"][c] for c in COEFFICIENTS}
    beta = -delta * det
    d_beta = {c: -det * d_delta[c] - delta * one["determinant"][c] for c in COEFFICIENTS}

    ramping = t < T
    T_ = np.where(T > 0, T, 1.0)
    at = _basis_partials(mode, np.where(ramping, t, t - T))
    F, Fp = at.F, at.F_prime
    dF = {c: at.dF.get(c, np.zeros(shape)) for c in COEFFICIENTS}
    dFp = {c: at.dF_prime.get(c, np.zeros(shape)) for c in COEFFICIENTS}
    W = 1 - Fp
    Fpp = tr * Fp - det * F  # F'' from the characteristic equation
    y = np.where(ramping, (t + h * W + g * F) / T_, 1 + delta * Fp + b * F)
    y_rate = np.where(ramping, (1 + D0 * Fp + c1 * F) / T_, alpha * Fp + beta * F)
    y_curvature = np.where(ramping, (D0 * Fpp + c1 * Fp) / T_, alpha * Fpp + beta * Fp)
    d_y = {
        c: np.where(
            ramping,
            (d_h[c] * W - h * dFp[c] + d_g[c] * F + g * dF[c]) / T_,
            d_delta[c] * Fp + delta * dFp[c] + d_b[c] * F + b * dF[c],
        )
        for c in COEFFICIENTS
    }
    d_y_rate = {
        c: np.where(
            ramping,
            (d_D0[c] * Fp + D0 * dFp[c] + d_c1[c] * F + c1 * dF[c]) / T_,
            d_alpha[c] * Fp + alpha * dFp[c] + d_beta[c] * F + beta * dF[c],
        )
        for c in COEFFICIENTS
    }
    return y, y_rate, y_curvature, d_y, d_y_rate


def step_metric_partials(
    tf: TransferFunction, ramp_time: ArrayLike = DEFAULT_RAMP_TIME
) -> dict[str, CoefficientPartials]:
    """``response_time``, ``peak_time`` and ``overshoot`` of one output and their partials by
    :data:`COEFFICIENTS`, exact: implicit differentiation of the closed form.

    ``dt90 = −(∂y/∂c) / ẏ`` at the crossing; the overshoot moves with ``∂y/∂c`` at the
    peak (ẏ = 0 there, or the peak is the end of the ramp, whose time is fixed); an
    interior peak's time with ``−(∂ẏ/∂c) / ÿ``. 1-D arrays for each point of ``tf``
    (broadcast with ``ramp_time``); NaN where the metric does not exist.
    """
    T = np.asarray(ramp_time, dtype=float)
    shape = np.broadcast_shapes(*(np.shape(c) for c in tf), T.shape)
    coefficients = [np.broadcast_to(np.asarray(c, dtype=float), shape).ravel() for c in tf]
    T_flat = np.broadcast_to(T, shape).ravel()
    rs = _ramp_step(TransferFunction(*coefficients), T_flat)
    ok = np.isfinite(rs.steady) & (rs.steady != 0) & (coefficients[3] < 0) & (coefficients[4] > 0)
    n = T_flat.size
    results = {
        name: CoefficientPartials(np.full(n, np.nan), {c: np.full(n, np.nan) for c in COEFFICIENTS})
        for name in ("response_time", "peak_time", "overshoot")
    }
    if not ok.any():
        return results
    flat = _flatten(rs).take_points(ok)
    instants = _instants(flat)
    p = {c: np.asarray(v[ok]) for c, v in zip(COEFFICIENTS, coefficients, strict=True)}
    T_ok = T_flat[ok]
    _, rate, _, d_y, _ = _response_partials(p, T_ok, instants.t_90)
    moving = ~instants.t_90_pinned
    t_50 = T_ok / 2
    results["response_time"].value[ok] = instants.t_90 - t_50
    for c in COEFFICIENTS:
        results["response_time"].d[c][ok] = np.where(moving, -d_y[c] / rate, 0.0)
    exceeds = instants.peak_excess > OVERSHOOT_THRESHOLD
    _, _, curvature, d_peak, d_peak_rate = _response_partials(p, T_ok, instants.peak_at)
    results["overshoot"].value[ok] = np.where(exceeds, instants.peak_excess, 0.0)
    results["peak_time"].value[ok] = np.where(exceeds, instants.peak_at - t_50, np.nan)
    for c in COEFFICIENTS:
        results["overshoot"].d[c][ok] = np.where(exceeds, d_peak[c], 0.0)
        moves = np.where(instants.peak_stationary, -d_peak_rate[c] / curvature, 0.0)
        results["peak_time"].d[c][ok] = np.where(exceeds, moves, np.nan)
    return results


def frequency_metric_partials(tf: TransferFunction) -> dict[str, CoefficientPartials]:
    """``resonance_frequency``, ``peak_ratio``, ``phase_1hz`` and ``bandwidth`` and their
    partials by :data:`COEFFICIENTS`, exact: the roots of the quadratics in ``x = ω²``
    differentiated implicitly, ``dx = −(∂Q/∂c) / Q'(x)``; the peak ratio with ``x`` held
    (``d|H|²/dx = 0`` at the resonance). 1-D arrays; NaN where the metric does not exist.
    """
    n2, n1, n0, tr, det = (np.asarray(c, dtype=float).ravel() for c in np.broadcast_arrays(*tf))
    shape = n0.shape
    one = {c: _unit(c, shape) for c in COEFFICIENTS}
    metrics = frequency_metrics(TransferFunction(n2, n1, n0, tr, det))
    # |H|² = (a x² + b x + c) / (x² + B x + C) and the partials of its five coefficients
    a, b, c, B, C = n2**2, n1**2 - 2 * n0 * n2, n0**2, tr**2 - 2 * det, det**2
    da = {k: 2 * n2 * one["n2"][k] for k in COEFFICIENTS}
    db = {
        k: 2 * n1 * one["n1"][k] - 2 * (n0 * one["n2"][k] + n2 * one["n0"][k]) for k in COEFFICIENTS
    }
    dc = {k: 2 * n0 * one["n0"][k] for k in COEFFICIENTS}
    dB = {k: 2 * tr * one["trace"][k] - 2 * one["determinant"][k] for k in COEFFICIENTS}
    dC = {k: 2 * det * one["determinant"][k] for k in COEFFICIENTS}
    to_hz = 1 / (2 * np.pi)
    results: dict[str, CoefficientPartials] = {}
    with np.errstate(divide="ignore", invalid="ignore"):
        gain_0_squared = c / C
        d_gain_0_squared = {k: dc[k] / C - c / C**2 * dC[k] for k in COEFFICIENTS}
        # resonance: a root of Q = (aB − b) x² + 2 (aC − c) x + (bC − cB)
        f_res = np.asarray(metrics.resonance_frequency, dtype=float)
        x = (2 * np.pi * f_res) ** 2
        Q_x = 2 * (a * B - b) * x + 2 * (a * C - c)
        dx = {
            k: -(
                (da[k] * B + a * dB[k] - db[k]) * x**2
                + 2 * (da[k] * C + a * dC[k] - dc[k]) * x
                + (db[k] * C + b * dC[k] - dc[k] * B - c * dB[k])
            )
            / Q_x
            for k in COEFFICIENTS
        }
        results["resonance_frequency"] = CoefficientPartials(
            f_res, {k: to_hz * dx[k] / (2 * np.sqrt(x)) for k in COEFFICIENTS}
        )
        # peak ratio: √(|H|²(x*) / |H(0)|²), |H|² stationary at x*; or |n2| / |H(0)|; or 1
        ratio = np.asarray(metrics.peak_ratio, dtype=float)
        N, P = (a * x + b) * x + c, (x + B) * x + C
        resonant = np.isfinite(f_res)
        rising = ~resonant & (ratio > 1)
        d_ratio = {}
        for k in COEFFICIENTS:
            d_peak_squared = np.where(
                resonant,
                ((da[k] * x + db[k]) * x + dc[k]) / P - N / P**2 * ((dB[k]) * x + dC[k]),
                da[k],
            )
            peak_squared = np.where(resonant, N / P, a)
            d_ln = d_peak_squared / peak_squared - d_gain_0_squared[k] / gain_0_squared
            d_ratio[k] = np.where(resonant | rising, ratio * d_ln / 2, 0.0)
        results["peak_ratio"] = CoefficientPartials(ratio, d_ratio)
        # phase at 1 Hz: atan2(n1 ω, n0 − n2 ω²) − atan2(−tr ω, det − ω²)
        w = 2 * np.pi * PHASE_FREQUENCY
        re_N, im_N = n0 - n2 * w**2, n1 * w
        re_P, im_P = det - w**2, -tr * w
        N2, P2 = re_N**2 + im_N**2, re_P**2 + im_P**2
        d_phase = {
            k: (re_N * w * one["n1"][k] - im_N * (one["n0"][k] - w**2 * one["n2"][k])) / N2
            - (re_P * (-w) * one["trace"][k] - im_P * one["determinant"][k]) / P2
            for k in COEFFICIENTS
        }
        results["phase_1hz"] = CoefficientPartials(
            np.asarray(metrics.phase_1hz, dtype=float), d_phase
        )
        # bandwidth: the lowest root of R = N − k P with k = |H(0)|²/2
        f_bw = np.asarray(metrics.bandwidth, dtype=float)
        xb = (2 * np.pi * f_bw) ** 2
        kk = gain_0_squared / 2
        R_x = 2 * (a - kk) * xb + (b - kk * B)
        d_xb = {
            k: -(
                (da[k] * xb + db[k]) * xb
                + dc[k]
                - d_gain_0_squared[k] / 2 * ((xb + B) * xb + C)
                - kk * (dB[k] * xb + dC[k])
            )
            / R_x
            for k in COEFFICIENTS
        }
        results["bandwidth"] = CoefficientPartials(
            f_bw, {k: to_hz * d_xb[k] / (2 * np.sqrt(xb)) for k in COEFFICIENTS}
        )
    # no derivative where the metric does not exist (at or above the critical speed)
    return {
        name: CoefficientPartials(
            r.value, {k: np.where(np.isnan(r.value), np.nan, d) for k, d in r.d.items()}
        )
        for name, r in results.items()
    }
