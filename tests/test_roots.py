"""kartcli.dynamics.roots, the one root finder and minimiser, against independent routes.

scipy.optimize (brentq, minimize_scalar) solves the same functions one element at a
time; kartcli's functions solve them all at once, in the bracket each is given.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import optimize

from kartcli.dynamics import roots

EPS = float(np.finfo(float).eps)

#: Kepler's equation ``x − e sin x = M``: one root in [0, π] for 0 ≤ M ≤ π, e < 1; its
#: Newton iteration from the middle of the bracket overshoots for e near 1.
keplers = st.lists(
    st.tuples(st.floats(0.0, 0.999), st.floats(0.0, math.pi)), min_size=1, max_size=40
)


def kepler(e: np.ndarray, M: np.ndarray):
    def f(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return x - e * np.sin(x) - M, 1 - e * np.cos(x)

    return f


@pytest.mark.slow  # a hundred hypothesis examples against scipy, about a second
@given(keplers)
def test_roots_of_keplers_equation_agree_with_brentq(cases: list[tuple[float, float]]) -> None:
    e, M = (np.array(c) for c in zip(*cases, strict=True))
    found = roots.bracketed_root(kepler(e, M), np.zeros_like(e), np.full_like(e, math.pi))
    for ei, Mi, x in zip(e, M, found, strict=True):
        expected = optimize.brentq(
            lambda t, ei=ei, Mi=Mi: t - ei * math.sin(t) - Mi,
            0.0,
            math.pi,
            xtol=1e-300,
            rtol=4 * EPS,
        )
        assert x == pytest.approx(expected, rel=8 * EPS, abs=1e-300), (ei, Mi)


@given(
    st.lists(
        st.tuples(st.floats(-1e3, 1e3), st.floats(0.0, 50.0), st.floats(1e-3, 1e3)),
        min_size=1,
        max_size=40,
    )
)
def test_roots_where_newton_alone_diverges_agree_with_brentq(
    cases: list[tuple[float, float, float]],
) -> None:
    """``arctan(k (x − r)) + c (x − r)³``: Newton from far off the root runs away (arctan),
    or creeps (the cubic's flat middle for k small); the bracket [r − 2000, r + 3000] holds it."""
    r, c, k = (np.array(v) for v in zip(*cases, strict=True))

    def f(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = x - r
        return np.arctan(k * d) + c * d**3, k / (1 + (k * d) ** 2) + 3 * c * d**2

    found = roots.bracketed_root(f, r - 2000.0, r + 3000.0)
    for ri, ci, ki, x in zip(r, c, k, found, strict=True):
        expected = optimize.brentq(
            lambda t, ri=ri, ci=ci, ki=ki: math.atan(ki * (t - ri)) + ci * (t - ri) ** 3,
            ri - 2000.0,
            ri + 3000.0,
            # a root near 0 is wanted to 1e-12 only (abs below): an xtol of 1e-300 there
            # leaves brentq short of its 100 iterations, a RuntimeError of the reference
            xtol=1e-15,
            rtol=4 * EPS,
            maxiter=1000,
        )
        assert x == pytest.approx(expected, rel=8 * EPS, abs=1e-12), (ri, ci, ki)


@pytest.mark.slow  # a hundred hypothesis examples against scipy, about a second
@given(keplers, st.sampled_from([1e-3, 1e-6, 1e-9, 1e-13]))
def test_an_absolute_tolerance_is_met(cases: list[tuple[float, float]], tolerance: float) -> None:
    e, M = (np.array(c) for c in zip(*cases, strict=True))
    found = roots.bracketed_root(
        kepler(e, M), np.zeros_like(e), np.full_like(e, math.pi), tolerance=tolerance
    )
    exact = roots.bracketed_root(kepler(e, M), np.zeros_like(e), np.full_like(e, math.pi))
    assert np.all(np.abs(found - exact) <= tolerance)


def test_newton_cycling_is_broken_by_bisection() -> None:
    """``x³ − 2x + 2``: Newton from 0 cycles 0, 1, 0, 1 … for ever; the bracket ends it."""

    def f(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return x**3 - 2 * x + 2, 3 * x**2 - 2

    found = roots.bracketed_root(f, np.array([-3.0, -2.0]), np.array([1.0, 3.0]))
    expected = optimize.brentq(lambda x: x**3 - 2 * x + 2, -3.0, 1.0, rtol=4 * EPS)
    np.testing.assert_allclose(found, expected, rtol=4 * EPS)


def test_a_function_without_a_slope_is_bisected() -> None:
    def f(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.cos(x) - x, np.full_like(x, np.nan)

    found = roots.bracketed_root(f, np.array(0.0), np.array(1.0))
    expected = optimize.brentq(lambda x: math.cos(x) - x, 0.0, 1.0, rtol=4 * EPS)
    assert float(found) == pytest.approx(expected, rel=4 * EPS)


def test_what_is_no_root_is_nan_unless_an_end_is_asked_for() -> None:
    calls = []

    def f(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        calls.append(x.shape)
        return x**2 - 4, 2 * x

    low = np.array([[0.0, 3.0, np.nan, 2.0, 1.0]])
    high = np.array([[3.0, 5.0, 3.0, 2.0, 1.0]])
    found = roots.bracketed_root(f, low, high)
    # the root; no sign change; a NaN end; an exact root at equal ends; equal ends elsewhere
    np.testing.assert_array_equal(found[0, 2:], [np.nan, 2.0, 1.0])
    assert found[0, 0] == pytest.approx(2.0, rel=4 * EPS) and np.isnan(found[0, 1])
    assert found.shape == (1, 5) and set(calls) == {(1, 5)}
    nearer = roots.bracketed_root(f, low, high, unbracketed="nearer end")
    assert nearer[0, 1] == 3.0  # |f(3)| = 5 < |f(5)| = 21
    # the bracket may be given either way round
    swapped = roots.bracketed_root(f, high, low)
    assert swapped[0, 0] == pytest.approx(2.0, rel=4 * EPS)


def test_a_nan_inside_the_bracket_counts_as_the_sign_at_its_high_end() -> None:
    """Where f does not exist in part of the bracket, the sign change next to ``low`` is found."""

    def f(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        value = np.where(x < 2.5, x - 1.5, np.nan)
        return value, np.ones_like(x)

    found = roots.bracketed_root(f, np.array(0.0), np.array(2.0))
    assert float(found) == 1.5
    # NaN at an end: no bracket
    assert np.isnan(roots.bracketed_root(f, np.array(0.0), np.array(3.0)))


@pytest.mark.slow  # a hundred hypothesis examples against scipy, about a second
@given(st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=30))
def test_the_edge_of_a_set_is_two_adjacent_doubles_either_side(edges: list[float]) -> None:
    edge = np.array(edges)
    found = roots.boundary(lambda x: x <= edge, edge - 1e6 - 1, edge + 1e6 + 1)
    assert np.all(found.inside <= edge) and np.all(found.outside > edge)
    assert np.all(np.nextafter(found.inside, np.inf) == found.outside)


def test_the_sign_change_of_a_function_without_a_slope() -> None:
    g = np.cos
    low, high = np.array([1.0, 4.0]), np.array([2.0, 5.0])
    sign = np.sign(g(low))
    found = roots.boundary(lambda x: np.sign(g(x)) == sign, low, high)
    np.testing.assert_allclose(found.inside, [math.pi / 2, 3 * math.pi / 2], rtol=2 * EPS)
    assert np.all(np.sign(g(found.inside)) == sign) and np.all(np.sign(g(found.outside)) != sign)


unimodal = st.lists(
    st.tuples(st.floats(-100.0, 100.0), st.floats(0.1, 10.0), st.floats(0.0, 1.0)),
    min_size=1,
    max_size=30,
)


@pytest.mark.slow  # a hundred hypothesis examples against scipy, about a second
@given(unimodal)
def test_minima_agree_with_minimize_scalar(cases: list[tuple[float, float, float]]) -> None:
    """``cosh(k (x − m)) + c (x − m)⁴`` on [m − 3, m + 5]: one minimum, at m."""
    m, k, c = (np.array(v) for v in zip(*cases, strict=True))

    def f(x: np.ndarray) -> np.ndarray:
        value: np.ndarray = np.cosh(k * (x - m)) + c * (x - m) ** 4
        return value

    found = roots.bracketed_minimum(f, m - 3.0, m + 5.0)
    np.testing.assert_array_equal(found.value, f(found.x))
    for mi, ki, ci, x, value in zip(m, k, c, found.x, found.value, strict=True):
        theirs = optimize.minimize_scalar(
            lambda t, mi=mi, ki=ki, ci=ci: math.cosh(ki * (t - mi)) + ci * (t - mi) ** 4,
            bounds=(mi - 3.0, mi + 5.0),
            method="bounded",
            options={"xatol": 1e-12},
        )
        # x is known to about √ε (f is flat to rounding there); f(x) to rounding
        assert x == pytest.approx(theirs.x, abs=1e-7 * max(1.0, abs(mi)) / ki)
        assert value <= theirs.fun * (1 + 4 * EPS)


def test_golden_section_search_evaluates_each_interval_once_a_step_in_one_call() -> None:
    calls = []

    def g(x: np.ndarray) -> np.ndarray:
        calls.append(x.size)
        distance: np.ndarray = (x - np.round(x)) ** 2 + 0.5  # minima at the integers, never 0
        return distance

    lowest = roots.bracketed_minimum(g, np.array([0.6, 2.7, 9.8]), np.array([1.3, 3.2, 10.1]))
    np.testing.assert_allclose(lowest.x, [1.0, 3.0, 10.0], atol=1e-7)
    np.testing.assert_array_equal(lowest.value, [0.5, 0.5, 0.5])
    # one new point per interval per step (two at first), all intervals in one call
    assert set(calls) == {3} and len(calls) < 100


def test_a_minimum_stops_at_its_tolerance_and_where_f_is_nan_moves_away() -> None:
    def f(x: np.ndarray) -> np.ndarray:
        return np.where(x > 2.0, np.nan, (x - 1.0) ** 2)

    found = roots.bracketed_minimum(f, np.array([0.0, 0.0]), np.array([3.0, 3.0]), tolerance=1e-3)
    np.testing.assert_allclose(found.x, 1.0, atol=1e-3)
    # a bracket where f does not exist gives NaN for its value
    nowhere = roots.bracketed_minimum(f, np.array(2.5), np.array(3.0))
    assert np.isnan(nowhere.value)


def test_what_has_not_converged_is_an_error_not_a_number(monkeypatch) -> None:
    """The documented failure mode: no element leaves unconverged (here with too few steps)."""
    monkeypatch.setattr(roots, "MAX_ITERATIONS", 3)
    e, M = np.array([0.9, 0.5]), np.array([0.1, 2.0])
    with pytest.raises(ArithmeticError, match="did not converge at 2 points"):
        roots.bracketed_root(kepler(e, M), np.zeros(2), np.full(2, math.pi))
    with pytest.raises(ArithmeticError, match="bisection did not converge"):
        roots.boundary(lambda x: x <= 0.3, np.zeros(2), np.ones(2))
    with pytest.raises(ArithmeticError, match="golden-section search did not converge"):
        roots.bracketed_minimum(np.cos, np.full(2, 2.0), np.full(2, 4.0))


def test_a_scalar_bracket_is_broadcast_over_the_functions_own_shape() -> None:
    c = np.array([1.0, 2.0, 3.0])

    def f(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return x**2 - c, 2 * x + 0 * c

    found = roots.bracketed_root(f, np.array(0.0), np.array(2.0))
    np.testing.assert_allclose(found, np.sqrt(c), rtol=4 * EPS)
