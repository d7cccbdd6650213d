"""The analytic derivatives of the transient figures against a 50-digit independent route.

kartcli differentiates each step-steer and frequency-response metric implicitly
through the coefficients of its transfer function (kartcli/dynamics/transient.py,
``step_metric_partials``, ``frequency_metric_partials``) and chains them to the
kart's parameters (kartcli/dynamics/derivatives.py, ``transient_figures``). Here every
metric is instead recomputed at 50 digits from the kart's parameters: the state
matrix built entry by entry, the response to the ramp-step as a sum of residues
at the eigenvalues (not the F, W closed form), its crossing and peak found by
``mpmath.findroot``, the frequency response as complex arithmetic with its maximum
and half-power point found by root-finding, and the whole differentiated by
``mpmath.diff``. Only the starting points of the root-finding come from kartcli.

``python -m tests.test_transient_derivatives`` prints the worst errors measured.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import mpmath
import pytest

from kartcli import dynamics
from kartcli.dynamics import Kart, derivatives
from kartcli.dynamics import transient as tr
from tests.conftest import (
    COORDINATES,
    PARAMETER_SETS,
    SALOON_SPOOL,
    exact_coordinates,
    exact_state_matrix,
)

DIGITS = 50
A_Y = 4  # m/s², the steady lateral acceleration of the step test
#: A welded-differential saloon: complex eigenvalues, a yaw-rate resonance.
UNDERDAMPED = SALOON_SPOOL
#: (kart, speed m/s, ramp time s): overdamped and underdamped, kart and ordinary, the
#: direct term of a_y above and below its steady value, ideal step and ramp, 99 % of u_cr.
CASES = [
    ("reference", PARAMETER_SETS["reference"], 8.0, 0.1),
    ("reference", PARAMETER_SETS["reference"], 22.0, 0.1),
    ("reference ordinary", PARAMETER_SETS["reference"].ordinary(), 33.0, 0.0),
    ("oversteer", PARAMETER_SETS["oversteer"], 20.0, 0.0),
    ("oversteer 0.99 u_cr", PARAMETER_SETS["oversteer"], 0.99 * 36.42631902235539, 0.1),
    ("saloon spool", UNDERDAMPED, 30.0, 0.1),
    ("saloon spool", UNDERDAMPED, 45.0, 0.0),
]
#: Normwise relative error of a gradient allowed (elasticity units, as in
#: test_sensitivity_derivatives); the worst measured is printed by the __main__ block.
TOLERANCE = 1e-9
STEP = ("response_time", "peak_time", "overshoot")
FREQUENCY = ("resonance_frequency", "peak_ratio", "phase_1hz", "bandwidth")


class Exact:
    """One output's transfer function at 50 digits, from the parameters entry by entry."""

    def __init__(self, c: dict[str, Any], output: str) -> None:
        m, J, l, f, _t2, C1, C2, _Cx2, u = (c[name] for name in COORDINATES)  # noqa: E741
        a, b = f * l, (1 - f) * l
        A11, A12, A21, A22 = exact_state_matrix(c)
        B1, B2 = C1 / m, a * C1 / J
        # (sI − A)⁻¹ B by Cramer's rule; a_y = (Fy1 + Fy2)/m from the tyre forces
        self.tr, self.det = A11 + A22, A11 * A22 - A12 * A21
        v_num = (B1, A12 * B2 - A22 * B1)  # coefficients of s¹, s⁰
        self.v_steady = v_num[1]  # v/δ at s = 0, times det
        r_num = (B2, A21 * B1 - A11 * B2)
        if output == "yaw_rate":
            self.num = (mpmath.mpf(0), *r_num)
        else:
            # a_y = [C1 δ − (C1 + C2) v/u + (b C2 − a C1) r/u]/m, so with δ times p(s):
            cv, cr = -(C1 + C2) / (m * u), (b * C2 - a * C1) / (m * u)
            direct = C1 / m
            self.num = (
                direct,
                cv * v_num[0] + cr * r_num[0] - direct * self.tr,
                cv * v_num[1] + cr * r_num[1] + direct * self.det,
            )
        root = mpmath.sqrt(self.tr**2 / 4 - self.det)
        self.lambdas = (self.tr / 2 + root, self.tr / 2 - root)
        self.H0 = self.num[2] / self.det

    def N(self, s: Any) -> Any:
        return (self.num[0] * s + self.num[1]) * s + self.num[2]

    def H(self, s: Any) -> Any:
        return self.N(s) / ((s - self.tr) * s + self.det)

    def step(self, t: Any) -> Any:
        """Unit step response over H0: residues at 0 and at the two eigenvalues."""
        l1, l2 = self.lambdas
        total = self.H0
        for li, lj in ((l1, l2), (l2, l1)):
            total += self.N(li) * mpmath.exp(li * t) / (li * (li - lj))
        return mpmath.re(total) / self.H0

    def ramp_unit(self, t: Any) -> Any:
        """Unit ramp response over H0: H0 t + H'(0) + Σ N(λ) e^{λt}/(λ² (λ − λ'))."""
        l1, l2 = self.lambdas
        H1 = (self.num[1] * self.det + self.num[2] * self.tr) / self.det**2
        total = self.H0 * t + H1
        for li, lj in ((l1, l2), (l2, l1)):
            total += self.N(li) * mpmath.exp(li * t) / (li**2 * (li - lj))
        return mpmath.re(total) / self.H0

    def response(self, t: Any, T: Any) -> Any:
        if T == 0:
            return self.step(t)
        if t <= T:
            return self.ramp_unit(t) / T
        return (self.ramp_unit(t) - self.ramp_unit(t - T)) / T

    def impulse(self, t: Any) -> Any:
        """d/dt of :meth:`step` for t > 0 (the direct term's jump at 0 left out)."""
        l1, l2 = self.lambdas
        total = sum(self.N(li) * mpmath.exp(li * t) / (li - lj) for li, lj in ((l1, l2), (l2, l1)))
        return mpmath.re(total) / self.H0

    def rate(self, t: Any, T: Any) -> Any:
        if T == 0:
            return self.impulse(t)
        if t <= T:
            return self.step(t) / T  # the ramp response's slope is the step response
        return (self.step(t) - self.step(t - T)) / T

    def gain_squared(self, omega: Any) -> Any:
        return abs(self.H(1j * omega)) ** 2

    def gain_squared_slope(self, omega: Any) -> Any:
        """d|H(jω)|²/dω = 2 Re(conj(H) j H'(jω)), H' = N'/p − N p'/p²."""
        s = 1j * omega
        p = (s - self.tr) * s + self.det
        dN = 2 * self.num[0] * s + self.num[1]
        dH = dN / p - self.N(s) * (2 * s - self.tr) / p**2
        return 2 * mpmath.re(mpmath.conj(self.H(s)) * 1j * dH)


def exact_metrics(
    c: dict[str, Any], output: str, T: float, starts: dict[str, float]
) -> dict[str, Any]:
    """The metrics at 50 digits; ``starts`` are kartcli's values, used only to start the
    root-finding on the right root (and to know which metrics exist)."""
    e = Exact(c, output)
    Tm = mpmath.mpf(T)
    found: dict[str, Any] = {}
    t_90 = starts["response_time"] + T / 2
    if t_90 > 0:  # a crossing, not an ideal step that starts above 90 %
        found["response_time"] = (
            mpmath.findroot(lambda t: e.response(t, Tm) - mpmath.mpf("0.9"), t_90) - Tm / 2
        )
    if math.isnan(starts["peak_time"]):
        found["overshoot"] = mpmath.mpf(0)
    else:
        t_peak = starts["peak_time"] + T / 2
        if t_peak > T * (1 + 1e-9):  # a stationary point after the ramp
            t_peak = mpmath.findroot(lambda t: e.rate(t, Tm), t_peak)
            found["peak_time"] = t_peak - Tm / 2
        else:  # the end of the ramp (or 0+): fixed in time
            t_peak = Tm
            found["peak_time"] = Tm / 2
        found["overshoot"] = e.response(t_peak, Tm) - 1
        if output == "yaw_rate":  # TB factor: peak time × |β| in the steady turn at 4 m/s²
            sideslip = Exact(c, "lateral_acceleration")
            beta = A_Y * e.v_steady / (c["speed"] * sideslip.num[2])
            found["tb_factor"] = (t_peak - Tm / 2) * abs(beta)
    if not math.isnan(starts["resonance_frequency"]):
        omega = mpmath.findroot(e.gain_squared_slope, 2 * math.pi * starts["resonance_frequency"])
        found["resonance_frequency"] = omega / (2 * mpmath.pi)
        found["peak_ratio"] = mpmath.sqrt(e.gain_squared(omega)) / abs(e.H0)
    elif starts["peak_ratio"] > 1:  # rising to the direct term
        found["peak_ratio"] = abs(e.num[0]) / abs(e.H0)
    else:
        found["peak_ratio"] = mpmath.mpf(1)
    found["phase_1hz"] = mpmath.arg(e.H(2j * mpmath.pi))
    if not math.isnan(starts["bandwidth"]):
        omega = mpmath.findroot(
            lambda w: e.gain_squared(w) - e.H0**2 / 2, 2 * math.pi * starts["bandwidth"]
        )
        found["bandwidth"] = omega / (2 * mpmath.pi)
    return found


def gradient_error(kart: Kart, speed: float, T: float) -> dict[str, float]:
    """The normwise relative error of each metric's gradient (elasticity units)."""
    ours = derivatives.transient_sensitivities(kart, speed, COORDINATES, T)
    errors = {}
    with mpmath.workdps(DIGITS):
        c = exact_coordinates(kart, speed)
        for output in ("yaw_rate", "lateral_acceleration"):
            starts = {name: float(ours[f"{output}_{name}"].value) for name in STEP + FREQUENCY}
            base = exact_metrics(c, output, T, starts)
            for name, exact_value in base.items():
                figure = ours[name if name == "tb_factor" else f"{output}_{name}"]
                assert float(figure.value) == pytest.approx(
                    float(exact_value), rel=1e-11, abs=1e-14
                )
                exact = {
                    q: mpmath.diff(
                        lambda x, q=q, output=output, name=name, starts=starts: exact_metrics(
                            {**c, q: x}, output, T, starts
                        )[name],
                        c[q],
                    )
                    for q in COORDINATES
                }
                norm = max(abs(exact[q] * c[q]) for q in COORDINATES)
                worst = max(abs((figure.d[q] - exact[q]) * c[q]) for q in COORDINATES)
                key = name if name == "tb_factor" else f"{output}_{name}"
                errors[key] = float(worst / norm) if norm else float(worst)
    return errors


@pytest.mark.slow
@pytest.mark.parametrize(
    ("label", "kart", "speed", "T"), CASES, ids=[f"{c[0]}-{c[2]:.4g}" for c in CASES]
)
def test_transient_derivatives_agree_with_50_digits(
    label: str, kart: Kart, speed: float, T: float
) -> None:
    errors = gradient_error(kart, speed, T)
    assert len(errors) >= 10, (label, sorted(errors))
    worst = max(errors, key=errors.__getitem__)
    assert errors[worst] < TOLERANCE, (label, worst, errors[worst])


def shifted(kart: Kart, u: float, output: str, symbol: str, shift: float) -> tr.TransferFunction:
    """The transfer function with one symbol (or the speed) moved by ``shift``."""
    if symbol == "u":
        return getattr(tr.transfer_functions(kart, u + shift), output)  # type: ignore[no-any-return]
    moved = replace(kart, **{symbol: float(getattr(kart, symbol)) + shift})
    return getattr(tr.transfer_functions(moved, u), output)  # type: ignore[no-any-return]


def test_coefficient_partials_match_the_transfer_functions() -> None:
    """The hand-written coefficients of derivatives.transfer_function equal those the core
    builds from the state matrix, and their partials a central difference of them."""
    karts = (PARAMETER_SETS["reference"], UNDERDAMPED, PARAMETER_SETS["oversteer"].ordinary())
    for kart in karts:
        for u in (5.0, 25.0):
            for output in ("yaw_rate", "lateral_acceleration"):
                ours = derivatives.transfer_function(kart, u, output)
                tf = getattr(tr.transfer_functions(kart, u), output)
                for name, value in zip(tr.COEFFICIENTS, tf, strict=True):
                    assert float(ours[name].value) == pytest.approx(float(value), rel=1e-12)
                for symbol in ("m", "J", "a", "b", "t2", "C1", "C2", "Cx2", "u"):
                    x = u if symbol == "u" else float(getattr(kart, symbol))
                    h = 1e-5 * (x or 1.0)

                    plus_h = shifted(kart, u, output, symbol, h)
                    minus_h = shifted(kart, u, output, symbol, -h)
                    for name, plus, minus in zip(tr.COEFFICIENTS, plus_h, minus_h, strict=True):
                        numeric = (float(plus) - float(minus)) / (2 * h)
                        scale = abs(float(ours[name].value)) / (abs(x) or 1.0)
                        assert float(ours[name][symbol]) == pytest.approx(
                            numeric, rel=1e-6, abs=1e-8 * scale
                        ), (output, name, symbol)


def test_no_derivative_at_or_above_the_critical_speed() -> None:
    kart = PARAMETER_SETS["oversteer"]
    figures = derivatives.transient_sensitivities(kart, 1.01 * float(dynamics.critical_speed(kart)))
    for figure in figures.values():
        assert math.isnan(float(figure.value))
        assert all(math.isnan(float(v)) for v in figure.d.values())


if __name__ == "__main__":
    for label, kart, speed, T in CASES:
        errors = gradient_error(kart, speed, T)
        worst = max(errors, key=errors.__getitem__)
        print(f"{label:22s} u={speed:7.3f} T={T}: worst {worst} {errors[worst]:.2e}")
