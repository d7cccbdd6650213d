"""The figures as ratios of polynomials (kartcli.dynamics.rational), and the rules of
dynamics.assemble, against independent routes."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import Polynomial

from kartcli import dynamics
from kartcli.analysis.figures import FIGURES, Evaluation
from kartcli.dynamics.rational import Symbols, rational_form
from kartcli.inputs.karts import assemble, kart_from_keys
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import kart_keys

POINT = {"speed": 17.0, "radius": 25.0, "steer_angle": 0.04}


@st.composite
def karts(draw: st.DrawFn) -> dynamics.Kart:
    """Karts and spool-diff cars, understeering and oversteering, with and without a locked
    axle."""
    return kart_from_keys(**draw(kart_keys(st.sampled_from([0.0, 1e3, 3e4, 3e5]))))


def symbols(kart: dynamics.Kart) -> Symbols:
    return Symbols(kart.m, kart.J, kart.a, kart.b, kart.t2, kart.C1, kart.C2, kart.Cx2)


@pytest.mark.slow
@settings(max_examples=300)
@given(karts(), st.sampled_from(list(Manoeuvre)), st.floats(2.0, 60.0))
def test_every_form_gives_the_registry_figure_where_it_exists(
    kart: dynamics.Kart, manoeuvre: Manoeuvre, speed: float
) -> None:
    point = {**POINT, "speed": speed}
    for name, figure in FIGURES.items():
        form = rational_form(name, manoeuvre, point, symbols(kart))
        # stable is a boolean; a transient metric is a crossing or a root of exponentials;
        # the steering ratio is not a symbol here, nor are the differential's own values;
        # a limit figure is the fold of the nonlinear model's branch, no rational function
        differential = ("steering_wheel_angle_gradient", "locking_factor", "lock_radius")
        if name == "stable" or figure.transient or figure.nonlinear or name in differential:
            assert form is None
            continue
        assert form is not None, name
        grid: dict[str, Any] = dict(point)
        value = float(figure.compute(Evaluation(kart, grid, manoeuvre)))
        if math.isnan(value):
            # where a figure does not exist its form is not a real power of it
            if form.power == 2 and form.denominator != 0:
                assert form.numerator / form.denominator <= 0, name
            continue
        assert value**form.power == pytest.approx(form.numerator / form.denominator, rel=1e-10)


@given(karts(), st.floats(2.0, 60.0))
def test_trace_determinant_and_damping_forms_against_the_state_matrix(
    kart: dynamics.Kart, speed: float
) -> None:
    eigenvalues = np.linalg.eigvals(dynamics.state_matrix(kart, speed))
    s, point = symbols(kart), {"speed": speed}
    trace = rational_form("trace", Manoeuvre.CONSTANT_SPEED, point, s)
    det = rational_form("determinant", Manoeuvre.CONSTANT_SPEED, point, s)
    zeta = rational_form("damping_ratio", Manoeuvre.CONSTANT_SPEED, point, s)
    assert trace is not None and det is not None and zeta is not None
    tr = trace.numerator / trace.denominator
    d = det.numerator / det.denominator
    scale = abs(eigenvalues).max()
    assert tr == pytest.approx(eigenvalues.sum().real, rel=1e-9, abs=1e-12 * scale)
    assert d == pytest.approx(np.prod(eigenvalues).real, rel=1e-8, abs=1e-10 * scale**2)
    if d > 0:
        assert zeta.numerator / zeta.denominator == pytest.approx(tr**2 / (4 * d), rel=1e-9)


def test_forms_are_polynomials_when_a_symbol_is_one() -> None:
    """With the rear track a polynomial, KR is t2² times a constant: degree 2, no t2 term."""
    kart = kart_from_keys(
        mass=165.0,
        yaw_inertia=25.0,
        wheelbase=1.045,
        cg_to_rear_axle=0.4,
        rear_track=1.2,
        front_cornering_stiffness=25000.0,
        rear_cornering_stiffness=42000.0,
        rear_slip_stiffness=24000.0,
    )
    s = symbols(kart)._replace(t2=Polynomial([0.0, 1.0]))
    form = rational_form("locked_axle_coefficient", Manoeuvre.CONSTANT_SPEED, {}, s)
    assert form is not None
    numerator = form.numerator.coef
    assert len(numerator) == 3 and numerator[0] == numerator[1] == 0
    # KR = Cx2 t2² (1/C1 + 1/C2) / (4 l) by hand
    by_hand = 24000.0 * (1 / 25000 + 1 / 42000) / (4 * 1.045)
    assert numerator[2] / form.denominator == pytest.approx(by_hand, rel=1e-14)


VALID = {
    "mass": 165.0,
    "yaw_inertia": 25.0,
    "wheelbase": 1.045,
    "rear_track": 1.2,
    "front_cornering_stiffness": 25000.0,
    "rear_cornering_stiffness": 42000.0,
    "rear_slip_stiffness": 24000.0,
}


@settings(max_examples=200)
@given(
    st.sampled_from(sorted(VALID)),
    st.one_of(st.floats(-2.0, 2.0), st.sampled_from([math.nan, math.inf, 0.0])),
    st.sampled_from(["cg_to_front_axle", "cg_to_rear_axle", "rear_weight_fraction"]),
    st.floats(-0.5, 1.5, allow_nan=False),
)
def test_assemble_marks_exactly_the_elements_kart_from_keys_refuses(
    key: str, factor: float, placement: str, where: float
) -> None:
    """Element by element, a violation is marked where kart_from_keys with that element
    alone raises, and the first rule marked is the one it raises."""
    values = {k: np.full(3, v) for k, v in VALID.items()}
    values[key] = np.array([VALID[key], VALID[key] * factor, 2 * VALID[key]])
    placed = where if placement == "rear_weight_fraction" else where * 1.045
    kart, violations = assemble(**values, **{placement: np.array([0.5, placed, 0.3])})
    marked = np.zeros(3, dtype=bool)
    for violation in violations:
        marked |= np.broadcast_to(violation.where, 3)
    for i in range(3):
        one = {k: float(v[i]) for k, v in values.items()}
        given_place = [0.5, placed, 0.3][i]
        try:
            kart_from_keys(**one, **{placement: given_place})
        except dynamics.ParameterError as error:
            assert marked[i]
            first = next(v for v in violations if np.broadcast_to(v.where, 3)[i])
            assert (first.key, first.rule) == (error.key, error.rule)
        else:
            assert not marked[i]
    assert np.asarray(kart.m).shape == (3,)
