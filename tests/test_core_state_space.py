"""The closed forms against independent routes: the state matrix and a time integration.

The state matrix is built here from the force and moment balance of docs/model.md,
term by term, not from the core's own ``state_matrix``; the core's closed
forms must agree with numpy's linear algebra on it and with scipy's
integration of the equations of motion.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from kartcli import dynamics
from kartcli.dynamics import Kart
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import PARAMETER_SETS

SPEEDS = np.array([3.0, 8.0, 15.0, 22.0, 35.0, 60.0])


def forces_rhs(kart: Kart, u: float, delta: float):
    """ẇ from the forces themselves: tyre slips, Fy = C α, Mz2 = −Cx2 t2² r / (4u)."""

    def rhs(_t: float, w: np.ndarray) -> np.ndarray:
        v, r = w
        alpha_1 = delta - (v + kart.a * r) / u
        alpha_2 = -(v - kart.b * r) / u
        Fy1, Fy2 = kart.C1 * alpha_1, kart.C2 * alpha_2
        Mz2 = -kart.Cx2 * kart.t2**2 * r / (4 * u)
        return np.array(
            [(Fy1 + Fy2) / kart.m - u * r, (kart.a * Fy1 - kart.b * Fy2 + Mz2) / kart.J]
        )

    return rhs


def numeric_A_B(kart: Kart, u: float) -> tuple[np.ndarray, np.ndarray]:
    """A and B by differencing the force model (it is linear, so this is exact to rounding)."""
    rhs0 = forces_rhs(kart, u, 0.0)
    A = np.column_stack([rhs0(0, np.array([1.0, 0.0])), rhs0(0, np.array([0.0, 1.0]))])
    B = forces_rhs(kart, u, 1.0)(0, np.zeros(2))
    return A, B


def test_state_matrix_matches_the_force_model(kart: Kart) -> None:
    for u in SPEEDS:
        A, B = numeric_A_B(kart, u)
        assert_allclose(dynamics.state_matrix(kart, u), A, rtol=1e-12, atol=1e-12)
        assert_allclose(dynamics.input_matrix(kart), B, rtol=1e-12)


def test_trace_determinant_and_eigenvalues_match_numpy(kart: Kart) -> None:
    for u in SPEEDS:
        A, _ = numeric_A_B(kart, u)
        assert_allclose(dynamics.trace(kart, u), np.trace(A), rtol=1e-12)
        assert_allclose(dynamics.determinant(kart, u), np.linalg.det(A), rtol=1e-9)
        modes = dynamics.modes(kart, u)
        expected = sorted(np.linalg.eigvals(A), key=lambda z: (-z.real, -z.imag))
        assert_allclose(
            [complex(modes.eigenvalue_1), complex(modes.eigenvalue_2)],
            expected,
            rtol=1e-9,
            atol=1e-9,
        )
        det = np.linalg.det(A)
        if det > 0:
            assert_allclose(modes.natural_frequency, np.sqrt(det), rtol=1e-9)
            assert_allclose(modes.damping_ratio, -np.trace(A) / (2 * np.sqrt(det)), rtol=1e-9)
        else:
            assert np.isnan(modes.natural_frequency) and np.isnan(modes.damping_ratio)
        assert bool(modes.stable) == bool(np.all(np.linalg.eigvals(A).real < 0))


def test_steady_turn_is_minus_A_inverse_B_delta(kart: Kart) -> None:
    delta = np.deg2rad(1.5)
    for u in SPEEDS:
        A, B = numeric_A_B(kart, u)
        if abs(np.linalg.det(A)) < 1e-9:
            continue
        v, r = -np.linalg.solve(A, B * delta)
        turn = dynamics.steady_turn(kart, u, delta)
        assert_allclose(
            np.array([turn.lateral_velocity, turn.yaw_rate]), [v, r], rtol=1e-9, atol=1e-14
        )
        assert_allclose(turn.radius, u / r, rtol=1e-9)
        assert_allclose(turn.lateral_acceleration, u * r, rtol=1e-9)
        assert_allclose(turn.front_slip_angle, delta - (v + kart.a * r) / u, rtol=1e-8, atol=1e-15)
        assert_allclose(turn.rear_slip_angle, -(v - kart.b * r) / u, rtol=1e-8, atol=1e-15)
        assert_allclose(dynamics.yaw_rate_gain(kart, u), r / delta, rtol=1e-9)
        assert_allclose(dynamics.lateral_acceleration_gain(kart, u), u * r / delta, rtol=1e-9)


def _linear_steady(kart: Kart, u: float, delta: float) -> tuple[float, float]:
    """(a_y, α1 − α2) of the steady state, from the linear solve alone."""
    A, B = numeric_A_B(kart, u)
    v, r = -np.linalg.solve(A, B * delta)
    alpha_1 = delta - (v + kart.a * r) / u
    alpha_2 = -(v - kart.b * r) / u
    return u * r, alpha_1 - alpha_2


def _line(points: list[tuple[float, float]]) -> tuple[float, float]:
    """Slope and intercept of the line through the points, checking they are collinear."""
    x, y = np.array(points).T
    slope, intercept = np.polyfit(x, y, 1)
    assert_allclose(slope * x + intercept, y, rtol=1e-7, atol=1e-12)
    return slope, intercept


def _assert_line_is(
    line: tuple[float, float], kart: Kart, manoeuvre: Manoeuvre, **held: float
) -> None:
    """The measured line has the closed-form slope K and intercept of ``manoeuvre``."""
    slope, intercept = line
    assert_allclose(slope, dynamics.understeer_gradient(kart, manoeuvre), rtol=1e-6, atol=1e-10)
    assert_allclose(
        intercept, dynamics.handling_line_intercept(kart, manoeuvre, **held), rtol=1e-7, atol=1e-12
    )


def test_handling_lines_from_the_state_matrix(kart: Kart) -> None:
    """The slope and intercept of each manoeuvre's line in the handling diagram."""
    stable_speeds = [u for u in SPEEDS if dynamics.determinant(kart, u) > 0 and u > 5]
    for u in stable_speeds:  # constant speed: vary δ
        slope, intercept = _line([_linear_steady(kart, u, d) for d in (0.005, 0.01, 0.02)])
        K = dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=u)
        assert_allclose(slope, K, rtol=1e-7)
        assert abs(intercept) < 1e-12
    for R in (8.0, 25.0, 80.0):  # constant radius: vary u, pick δ so that u / r = R
        points = []
        for u in (4.0, 6.0, 9.0):
            A, B = numeric_A_B(kart, u)
            r_per_delta = -np.linalg.solve(A, B)[1]
            points.append(_linear_steady(kart, u, u / (R * r_per_delta)))
        _assert_line_is(_line(points), kart, Manoeuvre.CONSTANT_RADIUS, radius=R)
    for delta in (0.01, 0.03):  # constant steer: vary u
        points = [_linear_steady(kart, u, delta) for u in (4.0, 6.0, 9.0, 12.0)]
        _assert_line_is(_line(points), kart, Manoeuvre.CONSTANT_STEER, steer_angle=delta)


def test_integration_settles_to_the_closed_form_steady_state(kart: Kart) -> None:
    delta = np.deg2rad(1.0)
    for u in (6.0, 15.0):
        if not dynamics.modes(kart, u).stable:
            continue
        slowest = -float(dynamics.modes(kart, u).eigenvalue_1.real)
        t_end = 30 / slowest
        sol = solve_ivp(
            forces_rhs(kart, u, delta),
            (0, t_end),
            [0.0, 0.0],
            method="LSODA",
            rtol=1e-11,
            atol=1e-13,
        )
        assert sol.success
        turn = dynamics.steady_turn(kart, u, delta)
        assert_allclose(
            sol.y[:, -1], np.array([turn.lateral_velocity, turn.yaw_rate]), rtol=1e-6, atol=1e-10
        )


def test_integration_diverges_above_the_critical_speed_and_not_below() -> None:
    for name in ("oversteer", "formula_spool", "wide_light"):
        kart = PARAMETER_SETS[name]
        u_cr = float(dynamics.critical_speed(kart))
        for u, grows in ((0.9 * u_cr, False), (1.1 * u_cr, True)):
            growth = float(dynamics.modes(kart, u).eigenvalue_1.real)
            sol = solve_ivp(
                forces_rhs(kart, u, 0.0), (0, 8 / abs(growth)), [0.1, 0.0], rtol=1e-10, atol=1e-12
            )
            final = np.abs(sol.y[:, -1]).max()
            assert bool(final > 100 * 0.1) == grows, (name, u, final)
            if grows:  # the growth rate is the positive eigenvalue
                rate = np.log(np.abs(sol.y[1, -1] / sol.y[1, -20])) / (sol.t[-1] - sol.t[-20])
                assert_allclose(rate, growth, rtol=1e-3)


@pytest.mark.parametrize("name", ["reference", "oversteer"])
def test_vectorised_over_speed_equals_pointwise(name: str) -> None:
    kart = PARAMETER_SETS[name]
    vector = dynamics.modes(kart, SPEEDS)
    for i, u in enumerate(SPEEDS):
        point = dynamics.modes(kart, float(u))
        assert complex(point.eigenvalue_1) == vector.eigenvalue_1[i]
        assert point.determinant == np.asarray(vector.determinant)[i]
        assert point.stable == vector.stable[i]
