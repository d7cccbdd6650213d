"""The transient closed forms against independent routes.

The state equations are built here from the tyre forces, not from the core's
state matrix. Histories are checked against
``scipy.signal.lsim`` (exact for the piecewise-linear ramp input), every
step-steer metric against a tight ``solve_ivp`` integration sampled densely and
refined on its dense output, and the frequency response against the direct
complex evaluation ``C (jωI − A)⁻¹ B + D`` with numpy's linear algebra.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy import signal
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from kartcli import dynamics
from kartcli.dynamics import Kart
from kartcli.dynamics import transient as tr
from tests.conftest import PARAMETER_SETS, SALOON_SPOOL

#: Two underdamped vehicles (the karts are overdamped at most speeds): a saloon
#: with a spool and the same saloon without its locked axle's slip stiffness.
UNDERDAMPED: dict[str, Kart] = {
    "saloon": replace(SALOON_SPOOL, Cx2=0.0),
    "saloon_spool": SALOON_SPOOL,
}
VEHICLES: dict[str, Kart] = {**PARAMETER_SETS, **UNDERDAMPED}
OUTPUTS = ("lateral_velocity", "yaw_rate", "lateral_acceleration", "sideslip")


def models(kart: Kart) -> list[Kart]:
    return [kart, kart.ordinary()]


def stable_speeds(kart: Kart) -> list[float]:
    """Speeds across the range, plus one just below the critical speed when there is one."""
    u_cr = float(dynamics.critical_speed(kart))
    speeds = [u for u in (4.0, 11.0, 22.0, 33.0) if not u >= 0.97 * u_cr]
    return speeds + ([0.99 * u_cr] if math.isfinite(u_cr) else [])


def numeric_A_B(kart: Kart, u: float) -> tuple[np.ndarray, np.ndarray]:
    """A and B by differencing the force balance (linear, so exact to rounding):
    α1 = δ − (v + a r)/u, α2 = −(v − b r)/u, Fy = C α, Mz2 = −Cx2 t2² r/(4u)."""

    def rates(v: float, r: float, delta: float) -> np.ndarray:
        Fy1 = kart.C1 * (delta - (v + kart.a * r) / u)
        Fy2 = kart.C2 * (-(v - kart.b * r) / u)
        Mz2 = -kart.Cx2 * kart.t2**2 * r / (4 * u)
        return np.array(
            [(Fy1 + Fy2) / kart.m - u * r, (kart.a * Fy1 - kart.b * Fy2 + Mz2) / kart.J]
        )

    A = np.column_stack([rates(1.0, 0.0, 0.0), rates(0.0, 1.0, 0.0)])
    return A, rates(0.0, 0.0, 1.0)


def output_matrices(kart: Kart, u: float) -> tuple[np.ndarray, np.ndarray]:
    """C and D of v, r, a_y = (Fy1 + Fy2)/m and β = v/u, from the tyre forces."""
    C1, C2, m, a, b = kart.C1, kart.C2, kart.m, kart.a, kart.b
    C = np.array(
        [[1.0, 0.0], [0.0, 1.0], [-(C1 + C2) / (m * u), (b * C2 - a * C1) / (m * u)], [1 / u, 0.0]]
    )
    D = np.array([0.0, 0.0, C1 / m, 0.0])
    return C, D


def slowest_rate(kart: Kart, u: float) -> float:
    A, _ = numeric_A_B(kart, u)
    return float(-np.linalg.eigvals(A).real.max())


# ---------------------------------------------------------------------------
# Transfer functions


def test_transfer_functions_match_scipy_ss2tf() -> None:
    for kart in VEHICLES.values():
        for model in models(kart):
            for u in (3.0, 15.0, 40.0):
                A, B = numeric_A_B(model, u)
                C, D = output_matrices(model, u)
                numerators, denominator = signal.ss2tf(A, B[:, None], C, D[:, None])
                tfs = tr.transfer_functions(model, u)
                characteristic = [1.0, -float(tfs.yaw_rate.trace), float(tfs.yaw_rate.determinant)]
                assert_allclose(characteristic, denominator)
                for name, expected in zip(OUTPUTS, numerators, strict=True):
                    tf = getattr(tfs, name)
                    scale = np.abs(expected).max()
                    coefficients = [float(tf.n2), float(tf.n1), float(tf.n0)]
                    assert_allclose(coefficients, expected, rtol=1e-9, atol=1e-12 * scale)


def test_steer_for_lateral_acceleration_gives_it_in_the_steady_state() -> None:
    for kart in VEHICLES.values():
        for model in models(kart):
            for u in stable_speeds(model):
                delta = tr.steer_for_lateral_acceleration(model, u, 4.0)
                A, B = numeric_A_B(model, u)
                C, D = output_matrices(model, u)
                w = -np.linalg.solve(A, B * delta)
                assert_allclose(C[2] @ w + D[2] * delta, 4.0, rtol=1e-9)


def test_no_steady_state_at_or_above_the_critical_speed() -> None:
    kart = PARAMETER_SETS["oversteer"]
    u_cr = float(dynamics.critical_speed(kart))
    speeds = np.array([u_cr, 1.01 * u_cr, 2 * u_cr])
    assert np.isnan(tr.steer_for_lateral_acceleration(kart, speeds, 4.0)).all()
    step = tr.step_steer(kart, speeds, 0.01, 0.1)
    for metrics in (step.yaw_rate, step.lateral_acceleration):
        for value in metrics:
            assert np.isnan(value).all()
    assert np.isnan(step.sideslip_steady).all() and np.isnan(step.tb_factor).all()
    for frequency_metrics in tr.frequency_response(kart, speeds):
        for value in frequency_metrics:
            assert np.isnan(value).all()
    assert np.all(np.asarray(tr.default_duration(kart, speeds, 0.1)) == tr.MAX_DURATION)
    below = tr.step_steer(kart, 0.98 * u_cr, 0.01, 0.1)
    assert np.isfinite(below.yaw_rate.response_time)


# ---------------------------------------------------------------------------
# Histories against lsim


def lsim_history(
    kart: Kart, u: float, delta_0: float, T: float, dt: float, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """v, r, a_y, β at t = 0, dt, …, (n − 1) dt from lsim: first-order hold is exact for a ramp
    whose end T lies on the grid."""
    A, B = numeric_A_B(kart, u)
    C, D = output_matrices(kart, u)
    t = dt * np.arange(n)
    steer = delta_0 * (np.clip(t / T, 0, 1) if T > 0 else np.ones_like(t))
    _, y, _ = signal.lsim(signal.StateSpace(A, B[:, None], C, D[:, None]), steer, t)
    return t, y.T


def assert_history_matches_lsim(kart: Kart, u: float, T: float, duration: float) -> None:
    delta_0 = 0.02
    dt = 1e-3
    n = round(duration / dt) + 1
    t, expected = lsim_history(kart, u, delta_0, T, dt, n)
    history = tr.step_steer_history(kart, u, delta_0, T, t)
    for name, column in zip(OUTPUTS, expected, strict=True):
        scale = np.abs(column).max()
        assert_allclose(getattr(history, name), column, rtol=1e-9, atol=1e-11 * scale, err_msg=name)
    assert_allclose(history.steer_angle, delta_0 * (np.clip(t / T, 0, 1) if T > 0 else 1.0))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(VEHICLES))
def test_histories_match_lsim(name: str) -> None:
    for model in models(VEHICLES[name]):
        for u in stable_speeds(model):
            for T in (0.0, 0.1, 0.35):
                duration = min(tr.MAX_DURATION, T + 10 / slowest_rate(model, u))
                assert_history_matches_lsim(model, u, T, duration)


def test_history_above_the_critical_speed_diverges_as_lsim_does() -> None:
    for name in ("oversteer", "formula_spool"):
        kart = PARAMETER_SETS[name]
        u = 1.2 * float(dynamics.critical_speed(kart))
        assert_history_matches_lsim(kart, u, 0.1, 3.0)


def test_history_before_the_steer_is_zero_and_ideal_step_starts_at_its_direct_term() -> None:
    kart = PARAMETER_SETS["reference"]
    history = tr.step_steer_history(kart, 20.0, 0.02, 0.0, np.array([-0.5, 0.0]))
    for name in OUTPUTS:
        assert getattr(history, name)[0] == 0.0
    a_y, r, steer = (
        np.asarray(x) for x in (history.lateral_acceleration, history.yaw_rate, history.steer_angle)
    )
    assert a_y[1] == pytest.approx(kart.C1 * 0.02 / kart.m, rel=1e-14)
    assert r[1] == 0.0 and steer[1] == 0.02


# ---------------------------------------------------------------------------
# Step-steer metrics against solve_ivp


@dataclass
class Integrated:
    """The ramp-step response of ``ẇ = A w + B δ``, ``y = C w + D δ`` by solve_ivp
    (DOP853, rtol 1e-13), ramp and hold integrated apart."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    delta_0: float
    T: float

    @classmethod
    def of(cls, kart: Kart, u: float, delta_0: float, T: float) -> Integrated:
        return cls(*numeric_A_B(kart, u), *output_matrices(kart, u), delta_0, T)

    def __post_init__(self) -> None:
        A, B = self.A, self.B
        self.t_end = self.T + 25 / float(-np.linalg.eigvals(A).real.max())
        options = {"method": "DOP853", "rtol": 1e-13, "atol": 1e-16, "dense_output": True}
        self.segments = []
        start = np.zeros(B.size)
        if self.T > 0:
            ramp = solve_ivp(
                lambda t, w: A @ w + B * self.delta_0 * t / self.T, (0, self.T), start, **options
            )
            self.segments.append(ramp)
            start = ramp.y[:, -1]
        self.segments.append(
            solve_ivp(
                lambda _t, w: A @ w + B * self.delta_0, (self.T, self.t_end), start, **options
            )
        )

    def steer(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """δ and δ̇ at t (δ̇ from the left at T)."""
        if self.T == 0:
            return np.full_like(t, self.delta_0), np.zeros_like(t)
        ramping = t <= self.T
        return (
            self.delta_0 * np.minimum(t / self.T, 1),
            np.where(ramping, self.delta_0 / self.T, 0.0),
        )

    def evaluate(self, output: int, t: np.ndarray, segment: int) -> tuple[np.ndarray, np.ndarray]:
        """y and ẏ = C ẇ + D δ̇ of one output on one segment."""
        w = self.segments[segment].sol(t)
        delta, delta_rate = self.steer(t)
        if segment == len(self.segments) - 1:
            delta_rate = np.zeros_like(t)
        w_dot = self.A @ w + self.B[:, None] * delta
        return self.C[output] @ w + self.D[output] * delta, (
            self.C[output] @ w_dot + self.D[output] * delta_rate
        )

    def metrics(self, output: int) -> tuple[float, float, float, float]:
        """Steady value, response time, peak time (NaN without overshoot) and overshoot."""
        w_ss = -np.linalg.solve(self.A, self.B * self.delta_0)
        steady = float(self.C[output] @ w_ss + self.D[output] * self.delta_0)
        grids = []
        for k, seg in enumerate(self.segments):
            t0, t1 = seg.t[0], seg.t[-1]
            grids.append((k, np.linspace(t0, t1, 2001 if k < len(self.segments) - 1 else 40001)))
        samples = [(k, g, self.evaluate(output, g, k)[0] / steady) for k, g in grids]

        def y(k: int) -> Callable[[float], float]:
            return lambda t: float(self.evaluate(output, np.array([t]), k)[0][0] / steady)

        def y_rate(k: int) -> Callable[[float], float]:
            return lambda t: float(self.evaluate(output, np.array([t]), k)[1][0] / steady)

        t_90 = math.nan
        for k, g, values in samples:
            reached = np.flatnonzero(values >= tr.RESPONSE_LEVEL)
            if reached.size:
                i = reached[0]
                t_90 = (
                    g[0]
                    if i == 0
                    else brentq(
                        lambda t, k=k: y(k)(t) - tr.RESPONSE_LEVEL, g[i - 1], g[i], xtol=1e-15
                    )
                )
                break
        best_value, best_time = -math.inf, math.nan
        for k, g, values in samples:
            i = int(np.argmax(values))
            value, time = values[i], g[i]
            if 0 < i < g.size - 1:
                lo, hi = g[i - 1], g[i + 1]
                if y_rate(k)(lo) > 0 > y_rate(k)(hi):
                    time = brentq(y_rate(k), lo, hi, xtol=1e-15)
                    value = y(k)(time)
            if value > best_value:
                best_value, best_time = value, time
        t_50 = self.T / 2
        return steady, t_90 - t_50, best_time - t_50, best_value - 1

    def largest_magnitude(self, output: int) -> float:
        """sup |y| over t ≥ 0: the largest |y| of dense samples of each segment, refined by
        brentq where ẏ changes sign about it, or |y_ss|, which y approaches."""
        w_ss = -np.linalg.solve(self.A, self.B * self.delta_0)
        best = abs(float(self.C[output] @ w_ss + self.D[output] * self.delta_0))
        for k, seg in enumerate(self.segments):
            g = np.linspace(seg.t[0], seg.t[-1], 2001 if k < len(self.segments) - 1 else 40001)
            values = self.evaluate(output, g, k)[0]
            i = int(np.argmax(np.abs(values)))
            best = max(best, abs(float(values[i])))
            if 0 < i < g.size - 1:

                def rate(t: float, k: int = k) -> float:
                    return float(self.evaluate(output, np.array([t]), k)[1][0])

                if rate(g[i - 1]) * rate(g[i + 1]) < 0:
                    at = brentq(rate, g[i - 1], g[i + 1], xtol=1e-15)
                    best = max(best, abs(float(self.evaluate(output, np.array([at]), k)[0][0])))
        return best


#: The largest differences seen, for the report; asserted against the bounds below.
# s; the issue asks for 1e-6 s. 4.5e-8 seen (3e-9 of a 13.76 s response time) at 0.99 u_cr
# of the oversteer kart's ordinary counterpart, ramp 0.1 s, whose slow mode makes the time
# the least well conditioned, once its 63.16 % rear weight reads as 0.6316 exactly (with
# 0.6315999999999999 all were below 1e-8)
TIME_TOLERANCE = 1e-7
OVERSHOOT_TOLERANCE = 1e-9


def floats(metrics: tr.StepMetrics) -> tuple[float, float, float, float]:
    """Steady value, response time, peak time and overshoot of one point, as floats."""
    steady, response_time, peak_time, overshoot = (float(x) for x in metrics)
    return steady, response_time, peak_time, overshoot


def assert_metrics_match(model: Kart, u: float, T: float) -> None:
    delta_0 = float(tr.steer_for_lateral_acceleration(model, u, 4.0))
    step = tr.step_steer(model, u, delta_0, T)
    integrated = Integrated.of(model, u, delta_0, T)
    context = f"u={u}, T={T}"
    for output, metrics in ((1, step.yaw_rate), (2, step.lateral_acceleration)):
        steady, response_time, peak_time, overshoot = integrated.metrics(output)
        ours = floats(metrics)
        assert_allclose(ours[0], steady, rtol=1e-9, err_msg=context)
        assert abs(ours[1] - response_time) < TIME_TOLERANCE, (context, output)
        if ours[3] > 1e-7:
            assert abs(ours[2] - peak_time) < TIME_TOLERANCE, (context, output)
            assert abs(ours[3] - overshoot) < OVERSHOOT_TOLERANCE, (context, output)
        elif ours[3] == 0:
            assert math.isnan(ours[2])
            # no peak at or below the threshold: the integration's excess is that small too
            assert overshoot < tr.OVERSHOOT_THRESHOLD + 1e-10, (context, output, overshoot)
        else:  # a tiny overshoot: its time is ill-conditioned, its size is not
            assert abs(ours[3] - overshoot) < OVERSHOOT_TOLERANCE, (context, output)
    A, _ = numeric_A_B(model, u)
    w_ss = -np.linalg.solve(A, numeric_A_B(model, u)[1] * delta_0)
    assert_allclose(step.sideslip_steady, w_ss[0] / u, rtol=1e-9)
    if math.isnan(float(step.yaw_rate.peak_time)):
        assert math.isnan(step.tb_factor)
    else:
        assert_allclose(step.tb_factor, step.yaw_rate.peak_time * abs(w_ss[0] / u), rtol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(VEHICLES))
def test_step_metrics_match_the_integrated_response(name: str) -> None:
    for model in models(VEHICLES[name]):
        for u in stable_speeds(model):
            for T in (0.0, 0.1):
                assert_metrics_match(model, u, T)


@pytest.mark.parametrize(("name", "u"), [("saloon", 30.0), ("reference", 8.0), ("oversteer", 25.0)])
def test_step_metrics_with_a_long_ramp(name: str, u: float) -> None:
    for model in models(VEHICLES[name]):
        assert_metrics_match(model, u, 0.6)


@pytest.mark.parametrize("T", [0.0, 0.4, 2.0])
def test_a_lightly_damped_response_that_swings_below_zero(T: float) -> None:
    """ζ = 0.05 and a zero near the origin: the step response overshoots 15-fold and swings
    negative, so during a long ramp the response has interior maxima and minima, and after
    it several extrema before the global one. Realised independently by scipy's tf2ss."""
    tf = tr.TransferFunction(0.0, 150.0, 100.0, -1.0, 100.0)
    A, B, C, D = signal.tf2ss([150.0, 100.0], [1.0, 1.0, 100.0])
    integrated = Integrated(A, B[:, 0], C, D[:, 0], 1.0, T)
    steady, response_time, peak_time, overshoot = integrated.metrics(0)
    ours = floats(tr.step_metrics(tf, 1.0, T))
    assert_allclose(ours[0], steady, rtol=1e-12)
    assert abs(ours[1] - response_time) < TIME_TOLERANCE
    assert abs(ours[2] - peak_time) < TIME_TOLERANCE
    assert abs(ours[3] - overshoot) < 1e-8 * overshoot
    step_response = np.asarray(tr.ramp_step_response(tf, 1.0, 0.0, np.linspace(0, 3, 3001)))
    assert step_response.min() < 0 < 10 < step_response.max()


def test_lateral_acceleration_reaches_90_percent_before_t50_at_kart_speeds() -> None:
    """The direct term C1 δ/m exceeds the steady value: a negative response time."""
    kart = PARAMETER_SETS["reference"]
    u = 5.0
    step = tr.step_steer(kart, u, 0.01, 0.1)
    assert step.lateral_acceleration.response_time < 0
    assert kart.C1 / kart.m > float(tr.transfer_functions(kart, u).lateral_acceleration.steady_gain)
    ideal = tr.step_steer(kart, u, 0.01, 0.0)
    assert ideal.lateral_acceleration.response_time == 0.0
    assert ideal.lateral_acceleration.peak_time == 0.0
    assert_allclose(
        ideal.lateral_acceleration.overshoot,
        kart.C1 / kart.m / tr.transfer_functions(kart, u).lateral_acceleration.steady_gain - 1,
        rtol=1e-12,
    )
    assert_metrics_match(kart, u, 0.1)


def high_precision_output(
    kart: Kart, u: float, delta_0: float, T: float, output: int
) -> Callable[[mpmath.mpf], mpmath.mpf]:
    """y(t)/y_ss − 0.9 of r (output 1) or a_y (2) after the ramp, by mpmath's matrix
    exponential at 40 digits, from the kart's parameters."""
    mp = mpmath.mp
    m, J, a, b, t2, C1, C2, Cx2 = (
        mp.mpf(float(x))
        for x in (kart.m, kart.J, kart.a, kart.b, kart.t2, kart.C1, kart.C2, kart.Cx2)
    )
    u_, d0, T_ = mp.mpf(u), mp.mpf(delta_0), mp.mpf(T)
    D = a * C1 - b * C2
    A = mp.matrix(
        [
            [-(C1 + C2) / (m * u_), -D / (m * u_) - u_],
            [-D / (J * u_), -(a**2 * C1 + b**2 * C2 + Cx2 * t2**2 / 4) / (J * u_)],
        ]
    )
    B = mp.matrix([C1 / m, a * C1 / J])
    c = [None, mp.matrix([[0, 1]]), mp.matrix([[-(C1 + C2) / (m * u_), -D / (m * u_)]])][output]
    d = [None, mp.mpf(0), C1 / m][output]
    M = mp.zeros(4, 4)
    for i in range(2):
        M[i, 0], M[i, 1], M[i, 2] = A[i, 0], A[i, 1], B[i]
    M[2, 3] = 1
    at_T = mp.expm(M * T_) * mp.matrix([0, 0, 0, d0 / T_])
    hold_start = mp.matrix([at_T[0], at_T[1], at_T[2], 0])
    steady = (c * (-(mp.inverse(A) * B) * d0))[0] + d * d0

    def level(t: mpmath.mpf) -> mpmath.mpf:
        z = mp.expm(M * (t - T_)) * hold_start
        return ((c * mp.matrix([z[0], z[1]]))[0] + d * z[2]) / steady - mp.mpf("0.9")

    return level


@pytest.mark.parametrize("name", ["oversteer", "wide_light"])
def test_response_time_just_below_the_critical_speed_in_high_precision(name: str) -> None:
    """At 0.999 u_cr the slow mode λ1 → 0 and the response takes minutes to reach 90 %.
    Double precision routes are good to only about 1e-7 s there (a scipy matrix exponential
    was off by 2e-7 s), so the crossing is bracketed on lsim and refined at 40 digits.
    (At 0.99 u_cr the solve_ivp check above applies.)"""
    for model in models(PARAMETER_SETS[name]):
        u = 0.999 * float(dynamics.critical_speed(model))
        delta_0 = float(tr.steer_for_lateral_acceleration(model, u, 4.0))
        step = tr.step_steer(model, u, delta_0, 0.1)
        A, B = numeric_A_B(model, u)
        C, D = output_matrices(model, u)
        steady = C @ -np.linalg.solve(A, B * delta_0) + D * delta_0
        n = round(12 / slowest_rate(model, u) / 0.1)
        grid, outputs = lsim_history(model, u, delta_0, 0.1, 0.1, n)
        sampled = outputs / steady[:, None]
        for output, metrics in ((1, step.yaw_rate), (2, step.lateral_acceleration)):
            i = int(np.argmax(sampled[output] >= tr.RESPONSE_LEVEL))
            with mpmath.workdps(40):
                level = high_precision_output(model, u, delta_0, 0.1, output)
                t_90 = float(mpmath.findroot(level, (grid[i - 1], grid[i]), solver="anderson"))
            assert abs(float(metrics.response_time) - (t_90 - 0.05)) < 1e-9
            assert metrics.overshoot == 0.0 and sampled[output].max() < 1


def test_the_first_crossing_when_a_y_dips_back_below_90_percent() -> None:
    """From 15.01 to 15.05 m/s the reference kart's a_y reaches 90 % just before the end of
    the ramp, falls back below it when the steer stops growing, and crosses again about
    9 ms later: the response time is the first crossing."""
    kart = PARAMETER_SETS["reference"]
    u = 15.03
    delta_0 = float(tr.steer_for_lateral_acceleration(kart, u, 4.0))
    t = np.linspace(0.0, 0.2, 20001)
    a_y = np.asarray(tr.step_steer_history(kart, u, delta_0, 0.1, t).lateral_acceleration) / 4.0
    above = a_y >= tr.RESPONSE_LEVEL
    assert np.count_nonzero(np.diff(above.astype(int))) == 3  # up, down, up
    first = t[np.argmax(above)]
    response_time = float(tr.step_steer(kart, u, delta_0, 0.1).lateral_acceleration.response_time)
    assert first - 1e-5 <= response_time + 0.05 <= first
    assert_metrics_match(kart, u, 0.1)


# ---------------------------------------------------------------------------
# Repeated eigenvalue: critical damping


# ---------------------------------------------------------------------------
# Peak magnitudes: the linear-range warnings of step-steer


def slip_row(kart: Kart, u: float) -> tuple[np.ndarray, float]:
    """C and D of α1 − α2 from the tyre kinematics, α1 = δ − (v + a r)/u, α2 = −(v − b r)/u."""
    front = np.array([-1 / u, -kart.a / u]), 1.0
    rear = np.array([-1 / u, kart.b / u]), 0.0
    return front[0] - rear[0], front[1] - rear[1]


def test_slip_angle_difference_matches_scipy_ss2tf() -> None:
    for kart in VEHICLES.values():
        for model in models(kart):
            for u in (3.0, 15.0, 40.0):
                A, B = numeric_A_B(model, u)
                C, D = slip_row(model, u)
                numerator, denominator = signal.ss2tf(A, B[:, None], C[None, :], [[D]])
                tf = tr.slip_angle_difference(model, u)
                assert_allclose([1.0, -float(tf.trace), float(tf.determinant)], denominator)
                scale = np.abs(numerator).max()
                coefficients = [float(tf.n2), float(tf.n1), float(tf.n0)]
                assert_allclose(coefficients, numerator[0], rtol=1e-9, atol=1e-12 * scale)


def test_the_slip_response_is_the_steer_less_l_r_over_u() -> None:
    kart = PARAMETER_SETS["oversteer"]
    u = np.array([[4.0], [18.0]])
    t = np.linspace(0.0, 3.0, 301)
    history = tr.step_steer_history(kart, u, 0.03, 0.2, t)
    slip = tr.ramp_step_response(tr.slip_angle_difference(kart, u), 0.03, 0.2, t)
    expected = np.asarray(history.steer_angle) - kart.l * np.asarray(history.yaw_rate) / u
    assert_allclose(slip, expected, rtol=1e-12, atol=1e-15)


def assert_peaks_match(model: Kart, u: float, T: float) -> None:
    """sup |r|, |a_y| and |α1 − α2| against the integrated response, to 1e-9."""
    delta_0 = float(tr.steer_for_lateral_acceleration(model, u, 4.0))
    A, B = numeric_A_B(model, u)
    C, D = output_matrices(model, u)
    C_slip, D_slip = slip_row(model, u)
    integrated = Integrated(A, B, np.vstack([C, C_slip]), np.append(D, D_slip), delta_0, T)
    tfs = tr.transfer_functions(model, u)
    stable = tr.has_steady_state(model, u)
    outputs = ((1, tfs.yaw_rate), (2, tfs.lateral_acceleration))
    for output, tf in (*outputs, (4, tr.slip_angle_difference(model, u))):
        expected = integrated.largest_magnitude(output)
        ours = float(tr.peak_magnitude(tf, delta_0, T, stable))
        assert_allclose(ours, expected, rtol=1e-9, err_msg=f"u={u}, T={T}, output {output}")


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(VEHICLES))
def test_peak_magnitudes_match_the_integrated_response(name: str) -> None:
    for model in models(VEHICLES[name]):
        for u in stable_speeds(model):
            for T in (0.0, 0.1, 0.6):
                assert_peaks_match(model, u, T)


@pytest.mark.parametrize(
    ("name", "u", "T"), [("reference", 8.0, 0.1), ("oversteer", 5.0, 0.1), ("saloon", 30.0, 0.6)]
)
def test_peak_magnitudes_at_a_few_points(name: str, u: float, T: float) -> None:
    """Among them the oversteer kart's ordinary counterpart at 5 m/s, whose α1 − α2 peaks
    during the ramp, above both its value at the end of the ramp and its steady value."""
    for model in models(VEHICLES[name]):
        assert_peaks_match(model, u, T)
    ordinary = PARAMETER_SETS["oversteer"].ordinary()
    slip = tr.slip_angle_difference(ordinary, 5.0)
    peak = float(tr.peak_magnitude(slip, 1.0, 0.1))
    assert peak > 1.5 * max(
        abs(float(slip.steady_gain)), float(tr.ramp_step_response(slip, 1, 0.1, 0.1))
    )


@pytest.mark.parametrize("T", [0.0, 0.4])
def test_a_response_whose_largest_magnitude_is_its_lowest_swing(T: float) -> None:
    """ζ = 0.5 and a zero at s = +2/3: the response first swings the wrong way, to several
    times its steady value, so sup |y| is the minimum's magnitude, twice the maximum's.
    Realised independently by scipy's tf2ss."""
    tf = tr.TransferFunction(0.0, -150.0, 100.0, -10.0, 100.0)
    A, B, C, D = signal.tf2ss([-150.0, 100.0], [1.0, 10.0, 100.0])
    integrated = Integrated(A, B[:, 0], C, D[:, 0], 1.0, T)
    peak = float(tr.peak_magnitude(tf, 1.0, T))
    assert_allclose(peak, integrated.largest_magnitude(0), rtol=1e-9)
    step = tr.step_metrics(tf, 1.0, T)
    assert peak > 2 * (1 + float(step.overshoot)) * float(step.steady)


def test_no_peak_magnitude_without_a_steady_state() -> None:
    kart = PARAMETER_SETS["oversteer"]
    u = np.array([20.0, float(dynamics.critical_speed(kart)), 50.0])
    peak = np.asarray(
        tr.peak_magnitude(
            tr.slip_angle_difference(kart, u), 0.01, 0.1, tr.has_steady_state(kart, u)
        )
    )
    assert np.isfinite(peak[0]) and np.isnan(peak[1:]).all()


def critical_damping_speed(kart: Kart) -> float:
    def margin(u: float) -> float:
        return float(dynamics.trace(kart, u)) ** 2 / 4 - float(dynamics.determinant(kart, u))

    return float(brentq(margin, 20.0, 40.0, xtol=1e-14))


def test_critically_damped_response_is_smooth_and_matches_the_integration() -> None:
    """The ordinary reference vehicle passes ζ = 1 near 30 m/s."""
    ordinary = PARAMETER_SETS["reference"].ordinary()
    u_c = critical_damping_speed(ordinary)
    for u in (u_c * (1 - 1e-9), u_c, u_c * (1 + 1e-9), u_c * (1 + 1e-4)):
        assert_history_matches_lsim(ordinary, u, 0.1, 3.0)
        assert_metrics_match(ordinary, u, 0.1)


@pytest.mark.parametrize(
    ("excess", "has_peak"), [(1e-6, True), (1e-8, True), (1e-10, False), (1e-13, False)]
)
def test_an_overshoot_of_rounding_level_is_no_peak(excess: float, has_peak: bool) -> None:
    """H = 1 / (s² + 2ζ s + 1), an ideal step: the textbook overshoot e^{−πζ/√(1−ζ²)} at
    τ = π/√(1−ζ²). Above the documented threshold (1e-9 of the steady value) it is
    reported; at or below it there is no peak time and the overshoot is 0."""
    assert tr.OVERSHOOT_THRESHOLD == 1e-9  # docs/model.md, "Step-steer metrics"
    log = math.log(1 / excess)
    zeta = log / math.hypot(math.pi, log)
    tf = tr.TransferFunction(0.0, 0.0, 1.0, -2 * zeta, 1.0)
    metrics = tr.step_metrics(tf, 1.0, 0.0)
    if has_peak:
        assert metrics.overshoot == pytest.approx(excess, rel=1e-6)
        assert metrics.peak_time == pytest.approx(math.pi / math.sqrt(1 - zeta**2), rel=1e-9)
    else:
        assert metrics.overshoot == 0.0 and math.isnan(metrics.peak_time)
    partials = tr.step_metric_partials(tf, 0.0)
    assert bool(partials["overshoot"].value[0] > 0) is has_peak
    assert bool(np.isnan(partials["peak_time"].value[0])) is not has_peak


def test_exact_repeated_eigenvalue_against_the_textbook_closed_form() -> None:
    """H = a² / (s + a)²: step response 1 − e^{−at}(1 + at), no overshoot, t90 from the
    equation (1 + x) e^{−x} = 0.1 with x = a t."""
    a = 7.0
    tf = tr.TransferFunction(0.0, 0.0, a**2, -2 * a, a**2)
    t = np.linspace(0, 3, 301)
    assert_allclose(
        tr.ramp_step_response(tf, 1.0, 0.0, t), 1 - np.exp(-a * t) * (1 + a * t), atol=1e-15
    )
    x_90 = brentq(lambda x: (1 + x) * np.exp(-x) - 0.1, 1.0, 10.0, xtol=1e-15)
    metrics = tr.step_metrics(tf, 1.0, 0.0)
    assert metrics.response_time == pytest.approx(x_90 / a, abs=1e-13)
    assert metrics.overshoot == 0.0 and math.isnan(metrics.peak_time)
    # A unit ramp of length T: (1/T)[t − 2/a + (2/a + t) e^{−at}] during it.
    T = 0.2
    during = t[t < T]
    expected = (during - 2 / a + (2 / a + during) * np.exp(-a * during)) / T
    assert_allclose(tr.ramp_step_response(tf, 1.0, T, during), expected, atol=1e-14)


# ---------------------------------------------------------------------------
# Frequency response against C (jωI − A)⁻¹ B + D


def direct_response(kart: Kart, u: float, output: int, omega: np.ndarray) -> np.ndarray:
    A, B = numeric_A_B(kart, u)
    C, D = output_matrices(kart, u)
    M = 1j * omega[:, None, None] * np.eye(2) - A
    x = np.linalg.solve(M, np.broadcast_to(B, (omega.size, 2))[..., None])[..., 0]
    return np.asarray(x @ C[output] + D[output])


def direct_gain_slope(kart: Kart, u: float, output: int, omega: float) -> float:
    """d|H|²/dω = 2 Re(conj(H) dH/dω), dH/dω = −j C (jωI − A)⁻² B."""
    A, B = numeric_A_B(kart, u)
    C, _ = output_matrices(kart, u)
    M = 1j * omega * np.eye(2) - A
    x = np.linalg.solve(M, B)
    dH = -1j * C[output] @ np.linalg.solve(M, x)
    H = direct_response(kart, u, output, np.array([omega]))[0]
    return float(2 * (np.conj(H) * dH).real)


def direct_metrics(kart: Kart, u: float, output: int) -> tuple[float, ...]:
    """|H(0)|, resonance (Hz, NaN), peak ratio, phase at 1 Hz and bandwidth, numerically."""
    omega = np.concatenate([[0.0], np.geomspace(1e-3, 1e5, 40001)])
    H = direct_response(kart, u, output, omega)
    gain = np.abs(H)
    gain_0 = gain[0]
    _, D = output_matrices(kart, u)
    i = int(np.argmax(gain))
    resonance = math.nan
    peak = max(gain[i], abs(D[output]))
    if 0 < i < omega.size - 1 and gain[i] > gain_0 and gain[i] > abs(D[output]):
        w = brentq(
            lambda x: direct_gain_slope(kart, u, output, x), omega[i - 1], omega[i + 1], xtol=1e-14
        )
        resonance = w / (2 * np.pi)
        peak = abs(direct_response(kart, u, output, np.array([w]))[0])
    below = np.flatnonzero(gain < gain_0 / np.sqrt(2))
    bandwidth = math.nan
    if below.size:
        j = below[0]

        def half_power(x: float) -> float:
            value = abs(direct_response(kart, u, output, np.array([x]))[0]) ** 2
            return float(value - gain_0**2 / 2)

        bandwidth = brentq(half_power, omega[j - 1], omega[j], xtol=1e-14) / (2 * np.pi)
    phase_grid = np.linspace(0, 2 * np.pi, 20001)
    phase = np.unwrap(np.angle(direct_response(kart, u, output, phase_grid)))[-1]
    return gain_0, resonance, peak / gain_0, phase, bandwidth


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(VEHICLES))
def test_frequency_metrics_match_the_direct_evaluation(name: str) -> None:
    seen_rising = seen_resonance = False
    for model in models(VEHICLES[name]):
        for u in stable_speeds(model):
            response = tr.frequency_response(model, u)
            for output, metrics in ((1, response.yaw_rate), (2, response.lateral_acceleration)):
                expected = direct_metrics(model, u, output)
                context = f"{name} u={u} output={output}"
                assert_allclose(metrics.gain_steady, expected[0], rtol=1e-10, err_msg=context)
                assert_allclose(
                    metrics.resonance_frequency, expected[1], rtol=1e-9, err_msg=context
                )
                assert_allclose(metrics.peak_ratio, expected[2], rtol=1e-9, err_msg=context)
                assert_allclose(metrics.phase_1hz, expected[3], rtol=1e-10, err_msg=context)
                assert_allclose(metrics.bandwidth, expected[4], rtol=1e-9, err_msg=context)
                resonance = float(metrics.resonance_frequency)
                seen_resonance |= not math.isnan(resonance)
                seen_rising |= math.isnan(resonance) and float(metrics.peak_ratio) > 1
    if name == "saloon":
        assert seen_resonance
    if name == "reference":
        assert seen_rising


def test_bode_points_match_the_direct_evaluation() -> None:
    frequency = np.arange(0.05, 10.0001, 0.05)
    for kart in (PARAMETER_SETS["reference"], UNDERDAMPED["saloon"]):
        for model in models(kart):
            tfs = tr.transfer_functions(model, 20.0)
            for output, name in ((1, "yaw_rate"), (2, "lateral_acceleration")):
                tf = getattr(tfs, name)
                grid = np.concatenate([[0.0], frequency])
                H = direct_response(model, 20.0, output, 2 * np.pi * grid)
                assert_allclose(tf.gain(frequency), np.abs(H[1:]), rtol=1e-11)
                assert_allclose(tf.phase(frequency), np.unwrap(np.angle(H))[1:], atol=1e-11)
                assert_allclose(tf(2j * np.pi * frequency), H[1:], rtol=1e-11)


def test_gain_and_phase_at_speeds_whose_determinant_squared_overflows() -> None:
    """At 1e-150 m/s det A is about 1e299: |H(jω)| from the same coefficients in mpmath,
    where nothing overflows; where the coefficients themselves overflow, no value."""
    tfs = tr.transfer_functions(PARAMETER_SETS["reference"], 1e-150)
    mpmath.mp.dps = 30
    for tf in (tfs.yaw_rate, tfs.lateral_acceleration):
        n2, n1, n0, trace, det = (mpmath.mpf(float(c)) for c in tf)
        for f in (0.1, 1.0, 10.0):
            s = 2j * mpmath.pi * f
            expected = abs((n2 * s**2 + n1 * s + n0) / (s**2 - trace * s + det))
            assert_allclose(tf.gain(f), float(expected), rtol=1e-14)
            assert math.isfinite(tf.phase(f))
    with np.errstate(all="ignore"):  # 1/u overflows: the state matrix holds infinities
        overflowed = tr.transfer_functions(PARAMETER_SETS["reference"], 1e-320).yaw_rate
        metrics = tr.frequency_response(PARAMETER_SETS["reference"], 1e-320).yaw_rate
        assert math.isnan(overflowed.gain(1.0)) and math.isnan(overflowed.phase(1.0))
    assert all(math.isnan(m) for m in metrics)


# ---------------------------------------------------------------------------
# Vectorisation


def test_arrays_of_karts_and_speeds_equal_pointwise_results() -> None:
    names = ["reference", "oversteer", "wide_light"]
    fields = ("m", "J", "a", "b", "t2", "C1", "C2", "Cx2")
    stacked = Kart(
        **{f: np.array([getattr(PARAMETER_SETS[n], f) for n in names])[:, None] for f in fields}
    )
    speeds = np.array([5.0, 15.0, 25.0, 45.0])
    step = tr.step_steer(stacked, speeds, 0.015, 0.1)
    frequency = tr.frequency_response(stacked, speeds)
    for i, name in enumerate(names):
        for j, u in enumerate(speeds):
            point = tr.step_steer(PARAMETER_SETS[name], float(u), 0.015, 0.1)
            for field in ("yaw_rate", "lateral_acceleration"):
                assert_allclose(
                    np.array(getattr(step, field))[:, i, j],
                    np.array(getattr(point, field)),
                    rtol=1e-14,
                )
            assert_allclose(np.asarray(step.tb_factor)[i, j], point.tb_factor, rtol=1e-14)
            point_f = tr.frequency_response(PARAMETER_SETS[name], float(u))
            assert_allclose(
                np.array(frequency.yaw_rate)[:, i, j], np.array(point_f.yaw_rate), rtol=1e-14
            )
    response_time = np.asarray(step.yaw_rate.response_time)
    assert response_time.shape == (3, 4)
    assert np.isnan(response_time[1, 3])  # oversteer above its critical speed


def test_a_sweep_of_many_speeds_and_ramp_times_in_one_call() -> None:
    kart = PARAMETER_SETS["reference"]
    speeds = np.linspace(2.0, 60.0, 2000)
    ramps = np.array([0.0, 0.05, 0.1, 0.3])[:, None]
    step = tr.step_steer(kart, speeds, 0.01, ramps)
    response_time = np.asarray(step.yaw_rate.response_time)
    overshoot = np.asarray(step.lateral_acceleration.overshoot)
    assert response_time.shape == (4, 2000)
    assert np.isfinite(response_time).all()
    for k in (0, 500, 1999):
        for r in range(4):
            point = tr.step_steer(kart, float(speeds[k]), 0.01, float(ramps[r, 0]))
            assert_allclose(response_time[r, k], point.yaw_rate.response_time)
            assert_allclose(overshoot[r, k], point.lateral_acceleration.overshoot)


def test_default_duration_is_the_slowest_mode_settled_to_one_percent() -> None:
    for kart in VEHICLES.values():
        for model in models(kart):
            for u in stable_speeds(model):
                expected = min(0.1 + math.log(100) / slowest_rate(model, u), tr.MAX_DURATION)
                assert_allclose(tr.default_duration(model, u, 0.1), expected, rtol=1e-9)


# ---------------------------------------------------------------------------
# Properties


@st.composite
def operating_points(draw: st.DrawFn) -> tuple[Kart, float]:
    kart = draw(st.sampled_from(sorted(VEHICLES)))
    model = VEHICLES[kart] if draw(st.booleans()) else VEHICLES[kart].ordinary()
    u_cr = float(dynamics.critical_speed(model))
    top = 0.995 * u_cr if math.isfinite(u_cr) else 70.0
    return model, draw(st.floats(1.0, top))


@settings(max_examples=60)
@given(
    point=operating_points(),
    delta_0=st.floats(1e-3, 0.2),
    sign=st.sampled_from([-1.0, 1.0]),
    T=st.floats(0.0, 1.0),
)
def test_ramp_response_settles_to_the_steady_state(
    point: tuple[Kart, float], delta_0: float, sign: float, T: float
) -> None:
    model, u = point
    A, B = numeric_A_B(model, u)
    C, D = output_matrices(model, u)
    w_ss = -np.linalg.solve(A, B * sign * delta_0)
    late = T + 45 / slowest_rate(model, u)
    history = tr.step_steer_history(model, u, sign * delta_0, T, late)
    expected = C @ w_ss + D * sign * delta_0
    for name, value in zip(OUTPUTS, expected, strict=True):
        assert_allclose(getattr(history, name), value, rtol=1e-8, atol=1e-14, err_msg=name)


@settings(max_examples=60)
@given(point=operating_points(), delta_0=st.floats(1e-3, 0.2))
def test_metrics_do_not_depend_on_the_size_or_sign_of_the_steer(
    point: tuple[Kart, float], delta_0: float
) -> None:
    model, u = point
    small = tr.step_steer(model, u, 1e-3, 0.1)
    other = tr.step_steer(model, u, -delta_0, 0.1)
    for a, b in (
        (small.yaw_rate, other.yaw_rate),
        (small.lateral_acceleration, other.lateral_acceleration),
    ):
        assert_allclose(b.steady, -a.steady * delta_0 / 1e-3, rtol=1e-12)
        assert_allclose(b.response_time, a.response_time, rtol=1e-9, atol=1e-12)
        assert_allclose(b.peak_time, a.peak_time, rtol=1e-9, atol=1e-12)
        assert_allclose(b.overshoot, a.overshoot, rtol=1e-9, atol=1e-13)


@pytest.mark.slow
@settings(max_examples=60)
@given(point=operating_points())
def test_the_ideal_step_is_the_limit_of_a_short_ramp(point: tuple[Kart, float]) -> None:
    model, u = point
    T = 1e-7
    ideal = tr.step_steer(model, u, 0.01, 0.0)
    short = tr.step_steer(model, u, 0.01, T)
    for a, b in (
        (ideal.yaw_rate, short.yaw_rate),
        (ideal.lateral_acceleration, short.lateral_acceleration),
    ):
        (_, a_response, a_peak, a_overshoot), (_, b_response, b_peak, b_overshoot) = (
            floats(a),
            floats(b),
        )
        assert abs(a_response - b_response) < 1e-6
        # A ramp of 1e-7 s moves the response by about T |tr| (up to 3e-5 at 1 m/s).
        assert_allclose(b_overshoot, a_overshoot, rtol=1e-4, atol=1e-5)
        if a_overshoot > 1e-4:
            assert abs(a_peak - b_peak) < 1e-6
    # To second order in T, a short ramp is the ideal step delayed by T/2.
    t = np.linspace(1e-3, 2.0, 50)
    for name in OUTPUTS:
        step = getattr(tr.step_steer_history(model, u, 0.01, 0.0, t - T / 2), name)
        ramp = getattr(tr.step_steer_history(model, u, 0.01, T, t), name)
        assert_allclose(ramp, step, rtol=1e-7, atol=1e-9 * np.abs(step).max())


@pytest.mark.slow
@settings(max_examples=40)
@given(point=operating_points(), T=st.floats(0.01, 0.5))
def test_the_ramp_response_is_the_step_response_averaged_over_the_ramp(
    point: tuple[Kart, float], T: float
) -> None:
    """Superposition: δ = (δ0/T)[ρ(t) − ρ(t − T)], so y_T(t) = (1/T) ∫ y_step(t − s) ds
    over s ∈ [0, T]."""
    model, u = point
    t = np.array([0.3 * T, T, 1.7 * T, 3 * T + 0.5])
    for name in ("yaw_rate", "lateral_acceleration"):
        tf = getattr(tr.transfer_functions(model, u), name)
        ramp = np.asarray(tr.ramp_step_response(tf, 1.0, T, t))
        for time, value in zip(t, ramp, strict=True):
            upper = min(time, T)  # the step response is zero before it starts
            integral, _ = quad(
                lambda s, time=time, tf=tf: float(tr.ramp_step_response(tf, 1.0, 0.0, time - s)),
                0.0,
                upper,
                epsabs=0.0,
                epsrel=1e-13,
                limit=500,
            )
            assert_allclose(value, integral / T, rtol=1e-10, atol=1e-13 * abs(tf.steady_gain))


@settings(max_examples=60)
@given(point=operating_points(), f=st.floats(1e-3, 100.0))
def test_resonance_is_the_global_maximum_and_bandwidth_the_first_half_power_point(
    point: tuple[Kart, float], f: float
) -> None:
    model, u = point
    tfs = tr.transfer_functions(model, u)
    response = tr.frequency_response(model, u)
    for name in ("yaw_rate", "lateral_acceleration"):
        tf, metrics = getattr(tfs, name), getattr(response, name)
        gain = tf.gain(f)
        assert gain <= metrics.peak_ratio * metrics.gain_steady * (1 + 1e-12)
        if not math.isnan(metrics.resonance_frequency):
            assert_allclose(
                tf.gain(metrics.resonance_frequency),
                metrics.peak_ratio * metrics.gain_steady,
                rtol=1e-12,
            )
        if not math.isnan(metrics.bandwidth):
            assert_allclose(
                tf.gain(metrics.bandwidth), metrics.gain_steady / np.sqrt(2), rtol=1e-10
            )
            if f < metrics.bandwidth * (1 - 1e-9):
                assert gain > metrics.gain_steady / np.sqrt(2)
        else:
            assert gain >= metrics.gain_steady / np.sqrt(2) * (1 - 1e-12)


def test_without_the_locked_axle_term_the_kart_is_its_ordinary_counterpart() -> None:
    kart = PARAMETER_SETS["reference"]
    no_track = Kart(**{**kart.__dict__, "t2": 0.0})
    speeds = np.array([5.0, 20.0, 35.0])
    a = tr.step_steer(no_track, speeds, 0.01, 0.1)
    b = tr.step_steer(kart.ordinary(), speeds, 0.01, 0.1)
    for x, y in zip(
        a.yaw_rate + a.lateral_acceleration, b.yaw_rate + b.lateral_acceleration, strict=True
    ):
        assert_allclose(x, y, rtol=1e-13)


@pytest.mark.slow
@settings(max_examples=60)
@given(
    point=operating_points(),
    delta_0=st.floats(-0.2, 0.2).filter(lambda d: abs(d) > 1e-4),
    T=st.floats(0.0, 1.0),
)
def test_no_instant_of_the_response_exceeds_its_peak_magnitude(
    point: tuple[Kart, float], delta_0: float, T: float
) -> None:
    """The warnings' peaks are never below the response, and are reached: on 20,001 instants
    of the ramp and 200,001 of the hold (out to 40 time constants) the largest |y| comes
    within 1e-4 of the peak, or the peak is the steady value, approached from one side."""
    model, u = point
    end = T + 40 / slowest_rate(model, u)
    t = np.concatenate([np.linspace(0.0, T, 20001), T + np.linspace(0.0, end - T, 200001)])
    tfs = tr.transfer_functions(model, u)
    for tf in (tfs.lateral_acceleration, tr.slip_angle_difference(model, u)):
        peak = float(tr.peak_magnitude(tf, delta_0, T))
        dense = np.abs(np.asarray(tr.ramp_step_response(tf, delta_0, T, t)))
        steady = abs(delta_0 * float(tf.steady_gain))
        assert dense.max() <= peak * (1 + 1e-12)
        assert peak <= max(dense.max(), steady) * (1 + 1e-4)
