"""The analytic derivatives of kartcli.dynamics.derivatives, checked by independent routes.

- mpmath: each figure from its closed form in docs/model.md ("State matrix A
  and input B", "Steady state", "Stability of straight running"), evaluated
  at 50 digits and differentiated numerically with ``mpmath.diff``,
  at ordinary speeds and at 99 %, 99.9 % and 101 % of the critical speed;
- Richardson central differences of the core's own figures on random karts,
  away from the stability and neutral-steer boundaries;
- the near-critical case of issue 11, and identities the derivatives obey.

``python -m tests.test_sensitivity_derivatives`` prints the worst errors measured.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import mpmath
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from kartcli import dynamics
from kartcli.dynamics import Kart, derivatives
from kartcli.dynamics.derivatives import PARAMETERS, Partials
from kartcli.inputs.karts import kart_from_keys
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import (
    COORDINATES,
    KEY_OF_COORDINATE,
    PARAMETER_SETS,
    exact_coordinates,
    exact_state_matrix,
)

#: A road car with a welded differential: the one set here with complex
#: eigenvalues (ζ < 1 above about 6 m/s), so the oscillatory branch is checked too.
UNDERDAMPED = kart_from_keys(
    mass=1500.0,
    yaw_inertia=2500.0,
    wheelbase=2.6,
    cg_to_front_axle=1.1,
    rear_track=1.5,
    front_cornering_stiffness=80000.0,
    rear_cornering_stiffness=120000.0,
    rear_slip_stiffness=100000.0,
)
KARTS = {**PARAMETER_SETS, "underdamped": UNDERDAMPED}

#: Speeds by how close det A is to zero: its relative rounding grows as
#: 1 / |1 − u²/u_cr²| (500 at 99.9 %), in det itself as in every derivative of it.
REGIMES = {
    "ordinary": ((3.0, "3 m/s"), (10.0, "10 m/s"), (25.0, "25 m/s")),
    "near": ((0.99, "0.99 u_cr"), (1.01, "1.01 u_cr")),
    "nearer": ((0.999, "0.999 u_cr"),),
}
#: Normwise relative error allowed: a little above the worst measured
#: (3.4e-15, 9.1e-14 and 8.2e-13 on numpy 2.4, x86-64).
TOLERANCE = {"ordinary": 5e-15, "near": 1.2e-13, "nearer": 1e-12}

DIGITS = 50


# ---- the independent route: closed forms at 50 digits -------------------------------


def _exact_figures(c: dict[str, Any]) -> dict[str, Any]:
    """Every figure from docs/model.md; tr and det from the entries of A, not the closed form."""
    m, _J, l, f, t2, C1, C2, Cx2, u = (c[name] for name in COORDINATES)  # noqa: E741
    a, b = f * l, (1 - f) * l
    A11, A12, A21, A22 = exact_state_matrix(c)
    tr, det = A11 + A22, A11 * A22 - A12 * A21
    K0 = (m / l) * (b / C1 - a / C2)
    KR = Cx2 * t2**2 / (4 * l) * (1 / C1 + 1 / C2)
    D = a * C1 - b * C2
    steady = l + KR + K0 * u**2
    return {
        "understeer_gradient": K0 + KR / u**2,
        "understeer_gradient_ordinary": K0,
        "understeer_gradient_constant_steer": K0 * l / (KR + l),
        "locked_axle_coefficient": KR,
        "neutral_steer_speed": mpmath.sqrt(Cx2 * (C1 + C2) * t2**2 / (4 * m * D)),
        "critical_speed": mpmath.sqrt((C1 * C2 * l**2 + (C1 + C2) * Cx2 * t2**2 / 4) / (m * D)),
        "characteristic_speed": mpmath.sqrt((l + KR) / K0),
        "trace": tr,
        "determinant": det,
        "natural_frequency": mpmath.sqrt(det),
        "damping_ratio": -tr / (2 * mpmath.sqrt(det)),
        "yaw_rate_gain": u / steady,
        "lateral_acceleration_gain": u**2 / steady,
        # λ1 has the larger real part, as in dynamics.Modes; mpmath's √ of a negative is +i√|x|
        "eigenvalue_1": tr / 2 + mpmath.sqrt(tr**2 / 4 - det),
        "eigenvalue_2": tr / 2 - mpmath.sqrt(tr**2 / 4 - det),
    }


def _exact_derivative(kart: Kart, speed: float, figure: str, coordinate: str) -> Any:
    with mpmath.workdps(DIGITS):
        c = exact_coordinates(kart, speed)
        return mpmath.diff(lambda x: _exact_figures({**c, coordinate: x})[figure], c[coordinate])


def _ours(kart: Kart, speed: float) -> dict[str, Partials[Any]]:
    figures: dict[str, Partials[Any]] = dict(derivatives.sensitivities(kart, speed, COORDINATES))
    jacobian = derivatives.coordinate_jacobian(kart)
    lambda_1, lambda_2 = derivatives.eigenvalues(kart, speed)
    figures["eigenvalue_1"] = lambda_1.chain(jacobian)
    figures["eigenvalue_2"] = lambda_2.chain(jacobian)
    return figures


def _gradient_error(ours: Partials[Any], exact: dict[str, Any], at: dict[str, Any]) -> float:
    """``max_q |Δ(∂F/∂q)| |q| / max_q |∂F/∂q| |q|``: the relative error of the gradient
    in elasticity units, so that a derivative that is zero or cancels to rounding
    is judged against the figure's overall sensitivity, not against itself."""
    norm = max(abs(exact[q] * at[q]) for q in exact)
    return float(max(abs((ours[q] - exact[q]) * at[q]) for q in exact) / norm)


def _cases() -> list[tuple[str, str, str, float]]:
    """``(kart, regime, label, speed)``; the near regimes only for karts with a u_cr."""
    cases = []
    for name, kart in KARTS.items():
        u_cr = dynamics.critical_speed(kart)
        for regime, speeds in REGIMES.items():
            if regime != "ordinary" and math.isnan(u_cr):
                continue
            for factor, label in speeds:
                u = factor if regime == "ordinary" else factor * float(u_cr)
                cases.append((name, regime, label, u))
    return cases


CASES = _cases()


def measured_errors(name: str, speed: float) -> dict[str, float]:
    """Normwise error of each existing figure's gradient against mpmath, by figure.

    Also checks on the way that the figure exists where the core says it does,
    that its value agrees, and that a derivative mpmath finds exactly zero is
    exactly zero here.
    """
    kart = KARTS[name]
    errors = {}
    for figure, ours in _ours(kart, speed).items():
        if np.isnan(ours.value):
            assert all(np.isnan(ours[q]) for q in COORDINATES), figure
            continue
        exact = {q: _exact_derivative(kart, speed, figure, q) for q in COORDINATES}
        with mpmath.workdps(DIGITS):
            at = exact_coordinates(kart, speed)
            value = _exact_figures(at)[figure]
            # K0 of the neutral set is 0 here and 7e-20 in exact arithmetic
            size = max(abs(value), *(abs(exact[q] * at[q]) for q in COORDINATES))
            assert abs(ours.value - value) <= 1e-12 * size, figure
        for q in COORDINATES:
            if exact[q] == 0:
                assert ours[q] == 0, (figure, q)
        errors[figure] = _gradient_error(ours, exact, at)
    return errors


@pytest.mark.parametrize(
    ("name", "regime", "speed"),
    [(name, regime, u) for name, regime, _, u in CASES],
    ids=[f"{name}-{label}" for name, _, label, _ in CASES],
)
def test_derivatives_agree_with_50_digit_closed_forms(name: str, regime: str, speed: float) -> None:
    errors = measured_errors(name, speed)
    # ζ and ωn must be there next to the critical speed, which is the point
    if regime != "ordinary" and speed < dynamics.critical_speed(KARTS[name]):
        assert {"damping_ratio", "natural_frequency"} <= errors.keys()
    assert errors.keys() >= {"trace", "determinant", "understeer_gradient"}
    worst = max(errors, key=errors.__getitem__)
    assert errors[worst] <= TOLERANCE[regime], (worst, errors[worst])


def test_issue_11_damping_ratio_next_to_the_critical_speed() -> None:
    """Oversteer at 36.4 m/s, 99.93 % of u_cr: a fixed stencil gave −5418 and four blanks."""
    kart, u = PARAMETER_SETS["oversteer"], 36.4
    assert 0.999 < u / dynamics.critical_speed(kart) < 1
    zeta = derivatives.sensitivities(kart, u)["damping_ratio"]
    exact = _exact_derivative(kart, u, "damping_ratio", "t2")
    assert round(exact) == -5661
    # det is 0.14 % of its terms here, so its rounding is ~700 times eps: measured 5.8e-14
    # with the weight fraction 63.16 × 0.01 = 0.6315999999999999, and 2.1e-13 with 0.6316,
    # the double nearest 63.16 %, which kartcli.inputs.units now reads
    assert zeta["t2"] == pytest.approx(float(exact), rel=3e-13, abs=0)
    for parameter in PARAMETERS:
        assert math.isfinite(zeta[parameter]), parameter


# ---- Richardson central differences of the core's figures ---------------------------

STEP = np.finfo(float).eps ** 0.2


def _core_figures(kart: Kart, speed: Any) -> dict[str, Any]:
    """The figures as the core computes them, to be differenced."""
    modes = dynamics.modes(kart, speed)
    return {
        "understeer_gradient": dynamics.understeer_gradient(
            kart, Manoeuvre.CONSTANT_SPEED, speed=speed
        ),
        "understeer_gradient_ordinary": dynamics.understeer_gradient_ordinary(kart),
        "understeer_gradient_constant_steer": dynamics.understeer_gradient(
            kart, Manoeuvre.CONSTANT_STEER
        ),
        "locked_axle_coefficient": dynamics.locked_axle_coefficient(kart),
        "neutral_steer_speed": dynamics.neutral_steer_speed(kart),
        "critical_speed": dynamics.critical_speed(kart),
        "characteristic_speed": dynamics.characteristic_speed(kart),
        "trace": modes.trace,
        "determinant": modes.determinant,
        "natural_frequency": modes.natural_frequency,
        "damping_ratio": modes.damping_ratio,
        "yaw_rate_gain": dynamics.yaw_rate_gain(kart, speed),
        "lateral_acceleration_gain": dynamics.lateral_acceleration_gain(kart, speed),
        "eigenvalue_1": modes.eigenvalue_1,
        "eigenvalue_2": modes.eigenvalue_2,
    }


def _richardson(values: dict[str, float], speed: float) -> dict[str, dict[str, Any]]:
    """dF/dq by central differences at ±h and ±2h, extrapolated, for every figure and q."""
    offsets = np.array([-2.0, -1.0, 1.0, 2.0])
    result: dict[str, dict[str, Any]] = {}
    for q in COORDINATES:
        if q == "speed":
            h = STEP * speed
            F = _core_figures(kart_from_keys(**values), speed + offsets * h)
        else:
            key = KEY_OF_COORDINATE[q]
            h = STEP * values[key]
            varied: dict[str, Any] = {**values, key: values[key] + offsets * h}
            F = _core_figures(kart_from_keys(**varied), speed)
        for figure, f in F.items():
            f = np.broadcast_to(f, offsets.shape)
            d1, d2 = (f[2] - f[1]) / (2 * h), (f[3] - f[0]) / (4 * h)
            result.setdefault(figure, {})[q] = (4 * d1 - d2) / 3
    return result


@st.composite
def karts_and_speeds(draw: st.DrawFn) -> tuple[dict[str, float], float]:
    """A parameter set with each parameter scaled by 0.7-1.4 (the weight split by
    0.85-1.15), clearly over- or understeering, at a speed below 70 % of u_cr."""
    symbols = derivatives.parameter_values(KARTS[draw(st.sampled_from(sorted(KARTS)))])
    seed = {KEY_OF_COORDINATE[symbol]: value for symbol, value in symbols.items()}
    values = {
        key: float(value)
        * draw(st.floats(0.85, 1.15) if key == "rear_weight_fraction" else st.floats(0.7, 1.4))
        for key, value in seed.items()
    }
    kart = kart_from_keys(**values)
    # near a C1 = b C2, u_cr and u* grow without bound and the stencil's own
    # truncation error, not the derivative's, would set the tolerance
    oversteer = float(dynamics.oversteer_moment(kart))
    assume(abs(oversteer) >= 0.1 * float(kart.a * kart.C1 + kart.b * kart.C2))
    u_cr = float(dynamics.critical_speed(kart))
    if math.isnan(u_cr):
        return values, draw(st.floats(2.0, 60.0))
    return values, draw(st.floats(0.1, 0.7)) * u_cr


@pytest.mark.slow  # Richardson differences of every figure, hypothesis: about 2 s
@given(karts_and_speeds())
def test_derivatives_agree_with_richardson_central_differences(
    case: tuple[dict[str, float], float],
) -> None:
    values, u = case
    kart = kart_from_keys(**values)
    difference = _richardson(values, u)
    at = {q: {**values, "speed": u}[KEY_OF_COORDINATE[q]] for q in COORDINATES}
    zeta = float(dynamics.modes(kart, u).damping_ratio)
    for figure, ours in _ours(kart, u).items():
        # the eigenvalues are not differentiable at the repeated root ζ = 1, and near it
        # the stencil's higher derivatives grow without bound: its error, not ours, exceeds
        # the tolerance (1.1e-7 was drawn at |ζ − 1| = 0.06); mpmath checks them there
        if np.isnan(ours.value) or (figure.startswith("eigen") and abs(zeta - 1) < 0.25):
            continue
        # the stencil's truncation error (worst 3.9e-8 in 4000 draws) sets the tolerance
        assert _gradient_error(ours, difference[figure], at) < 1e-7, figure


# ---- identities ----------------------------------------------------------------------


@given(karts_and_speeds())
def test_critical_speed_derivatives_obey_ucr2_equals_ucrc2_plus_ustar2(
    case: tuple[dict[str, float], float],
) -> None:
    """``u_cr² = u_cr,c² + u*²`` differentiated: ``u_cr du_cr = u_cr,c du_cr,c + u* du*``."""
    values, _ = case
    kart = kart_from_keys(**values)
    assume(dynamics.oversteer_moment(kart) > 0)
    u_cr, u_star = derivatives.critical_speed(kart), derivatives.neutral_steer_speed(kart)
    u_crc = derivatives.critical_speed(kart.ordinary())
    for x in derivatives.SYMBOLS:
        # u_cr,c has no Cx2 in it; the ordinary kart's u_cr[Cx2] is u_cr's slope at Cx2 = 0
        ordinary = 0.0 if x == "Cx2" else float(u_crc.value * u_crc[x])
        left = float(u_cr.value * u_cr[x])
        locked = float(u_star.value * u_star[x])
        right = ordinary + locked
        scale = abs(ordinary) + abs(locked)
        assert abs(left - right) <= 1e-14 * scale, x


def test_coordinates_and_structural_zeros_on_the_reference_kart() -> None:
    """No J in any steady-state figure; K0 of degree 0 in (a, b), so not in l with f held."""
    s = derivatives.sensitivities(PARAMETER_SETS["reference"], 15.0, COORDINATES)
    for figure in ("understeer_gradient", "characteristic_speed", "yaw_rate_gain"):
        assert s[figure]["J"] == 0
    assert s["understeer_gradient_ordinary"]["l"] == 0
    assert s["locked_axle_coefficient"]["speed"] == 0
    assert s["understeer_gradient_ordinary"]["Cx2"] == 0


def test_vectorised_over_speeds_and_karts() -> None:
    kart = PARAMETER_SETS["oversteer"]
    u_cr = dynamics.critical_speed(kart)
    speeds = np.array([5.0, 20.0, 0.99 * u_cr, 0.999 * u_cr, 1.01 * u_cr])
    stiffness = np.array([[30000.0], [34000.0], [40000.0]])
    karts = replace(kart, C2=stiffness)
    grid = derivatives.sensitivities(karts, speeds)
    for i, C2 in enumerate(stiffness[:, 0]):
        for j, u in enumerate(speeds):
            one = derivatives.sensitivities(replace(kart, C2=float(C2)), float(u))
            for figure, partials in one.items():
                np.testing.assert_allclose(
                    np.broadcast_to(grid[figure].value, (3, 5))[i, j],
                    partials.value,
                    rtol=4e-16,
                    equal_nan=True,
                )
                for p in PARAMETERS:
                    np.testing.assert_allclose(
                        np.broadcast_to(grid[figure][p], (3, 5))[i, j],
                        partials[p],
                        rtol=4e-16,
                        equal_nan=True,
                    )


@pytest.mark.parametrize("name", ["oversteer", "formula_spool", "wide_light"])
def test_at_the_critical_speed_itself_a_figure_has_all_its_derivatives_or_none(
    name: str,
) -> None:
    """det A and the gains' denominator round to 0 or to either side of it at u_cr:
    no warning, and never a value without derivatives or the reverse."""
    kart = KARTS[name]
    for figure, partials in _ours(kart, float(dynamics.critical_speed(kart))).items():
        finite = [np.isfinite(partials[q]) for q in COORDINATES]
        assert all(finite) if np.isfinite(partials.value) else not any(finite), figure


def test_manoeuvre_by_enum_or_spelling_and_nothing_else() -> None:
    kart = PARAMETER_SETS["reference"]
    by_enum = derivatives.understeer_gradient(kart, Manoeuvre.CONSTANT_STEER)
    assert derivatives.understeer_gradient(kart, "constant-steer") == by_enum
    with pytest.raises(ValueError, match="'constant-speed', 'constant-radius', 'constant-steer'"):
        derivatives.understeer_gradient(kart, "constant_speed", speed=10.0)
    with pytest.raises(ValueError, match="needs a speed"):
        derivatives.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED)


def test_unknown_sensitivity_parameter() -> None:
    with pytest.raises(ValueError, match="unknown sensitivity parameter 'cg_height'"):
        derivatives.sensitivities(PARAMETER_SETS["reference"], 10.0, ("m", "cg_height"))


if __name__ == "__main__":
    worst: dict[str, tuple[float, str, str]] = {}
    for name, regime, label, u in CASES:
        for figure, error in measured_errors(name, u).items():
            if error > worst.get(regime, (-1.0, "", ""))[0]:
                worst[regime] = (error, f"{name} at {label}", figure)
    for regime, (error, where, figure) in worst.items():
        print(f"{regime:9} worst {error:.2e} ({figure}, {where}); asserted ≤ {TOLERANCE[regime]:g}")
