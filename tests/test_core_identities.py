"""The identities of docs/model.md ("Identities") as properties, and hand-checked numbers."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from kartcli import dynamics
from kartcli.dynamics import Kart
from kartcli.inputs.karts import kart_from_keys
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import PARAMETER_SETS, kart_keys


@st.composite
def karts(draw: st.DrawFn, locked: bool = True) -> Kart:
    """Karts and spool-diff cars across class rules and beyond, in SI."""
    slip = None if locked else st.just(0.0)
    return kart_from_keys(**draw(kart_keys(slip)))


speeds = st.floats(1.0, 80.0)


@given(karts())
def test_kart_critical_speed_squared_is_ordinary_plus_neutral_steer(kart: Kart) -> None:
    u_cr = dynamics.critical_speed(kart)
    u_cr_c = dynamics.critical_speed(kart.ordinary())
    u_star = dynamics.neutral_steer_speed(kart)
    if dynamics.oversteer_moment(kart) > 0:
        assert_allclose(u_cr**2, u_cr_c**2 + u_star**2, rtol=1e-12)
        assert u_cr > u_cr_c
    else:
        assert math.isnan(u_cr) and math.isnan(u_cr_c) and math.isnan(u_star)


@given(karts())
def test_determinant_changes_sign_at_the_critical_speed_only(kart: Kart) -> None:
    grid = np.geomspace(0.1, 500.0, 4001)
    det = np.asarray(dynamics.determinant(kart, grid))
    changes = grid[1:][np.sign(det[1:]) != np.sign(det[:-1])]
    u_cr = float(dynamics.critical_speed(kart))
    if math.isnan(u_cr):
        assert changes.size == 0 and np.all(det > 0)
    elif u_cr < 499:
        assert changes.size == 1
        assert (
            grid[np.searchsorted(grid, u_cr) - 1] < changes[0] <= grid[np.searchsorted(grid, u_cr)]
        )
        at_u_cr, at_1 = (float(dynamics.determinant(kart, u)) for u in (u_cr, 1.0))
        assert_allclose(at_u_cr, 0, atol=1e-9 * at_1)


@given(karts(), speeds)
def test_trace_is_negative(kart: Kart, u: float) -> None:
    assert dynamics.trace(kart, u) < 0


@given(karts())
def test_constant_speed_gradient_tends_to_K0_and_exceeds_it(kart: Kart) -> None:
    K0 = float(dynamics.understeer_gradient_ordinary(kart))
    slow, fast = (
        float(dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=u))
        for u in (5.0, 1e7)
    )
    assert slow > K0
    # K0's own terms set the scale: K0 itself may be zero for a neutral kart
    scale = kart.m / kart.l * (kart.b / kart.C1 + kart.a / kart.C2)
    assert abs(fast - K0) < 1e-9 * scale
    assert fast - K0 < slow - K0
    assert dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_RADIUS) == K0


@given(karts())
def test_constant_steer_gradient_is_smaller_in_magnitude_with_the_same_sign(kart: Kart) -> None:
    K0 = float(dynamics.understeer_gradient_ordinary(kart))
    K = float(dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_STEER))
    assert abs(K) < abs(K0) or K0 == 0
    assert np.sign(K) == np.sign(K0)


@given(karts(), speeds)
def test_gradient_is_zero_at_the_neutral_steer_speed(kart: Kart, _u: float) -> None:
    u_star = float(dynamics.neutral_steer_speed(kart))
    assume(not math.isnan(u_star))
    K = float(dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=u_star))
    assert abs(K) < 1e-12 * abs(float(dynamics.understeer_gradient_ordinary(kart)))


@given(karts(), speeds, st.floats(-0.05, 0.05))
def test_steady_turn_lies_on_every_handling_line(kart: Kart, u: float, delta: float) -> None:
    assume(dynamics.determinant(kart, u) > 1e-6 and abs(delta) > 1e-6)
    turn = dynamics.steady_turn(kart, u, delta)
    difference = turn.front_slip_angle - turn.rear_slip_angle
    K0 = float(dynamics.understeer_gradient_ordinary(kart))
    KR = dynamics.locked_axle_coefficient(kart)
    scale = abs(delta) + abs(K0 * float(turn.lateral_acceleration))
    # any steady turn: α1 − α2 = K0 a_y + KR / R, and α1 − α2 = δ − l / R
    assert_allclose(
        difference, K0 * turn.lateral_acceleration + KR / turn.radius, atol=1e-9 * scale
    )
    assert_allclose(difference, delta - kart.l / turn.radius, atol=1e-9 * scale)
    K_u = dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=u)
    assert_allclose(difference, K_u * turn.lateral_acceleration, atol=1e-9 * scale)
    K_d = dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_STEER)
    c_d = dynamics.handling_line_intercept(kart, Manoeuvre.CONSTANT_STEER, steer_angle=delta)
    assert_allclose(difference, K_d * turn.lateral_acceleration + c_d, atol=1e-9 * scale)


@given(karts(), speeds, st.floats(0.001, 0.05))
def test_traction_power_balances_tyre_slip_and_axle_scrub(
    kart: Kart, u: float, delta: float
) -> None:
    assume(dynamics.determinant(kart, u) > 1e-6)
    t = dynamics.steady_turn(kart, u, delta)
    slip_power = float(u * (kart.C1 * t.front_slip_angle**2 + kart.C2 * t.rear_slip_angle**2))
    assert_allclose(
        float(t.tractive_force) * u,
        slip_power + float(t.scrub_power),
        rtol=1e-8,
        atol=1e-9 * (slip_power + float(t.scrub_power)),
    )
    assert_allclose(t.scrub_power, kart.Cx2 * kart.t2**2 * t.yaw_rate**2 / (4 * u), rtol=1e-12)


@given(karts(locked=False), speeds, st.sampled_from(["Cx2", "t2"]))
def test_without_the_locked_axle_the_kart_is_the_ordinary_vehicle(
    kart: Kart, u: float, zeroed: str
) -> None:
    from dataclasses import replace

    locked = replace(kart, Cx2=25000.0, t2=kart.t2 or 1.2)
    unlocked = replace(locked, **{zeroed: 0.0})
    ordinary = locked.ordinary()
    for f in (
        dynamics.locked_axle_coefficient,
        dynamics.neutral_steer_speed,
        dynamics.critical_speed,
        dynamics.characteristic_speed,
    ):
        assert_allclose(f(unlocked), f(ordinary), rtol=1e-12, equal_nan=True)
    for m in Manoeuvre:
        assert dynamics.understeer_gradient(unlocked, m, speed=u) == dynamics.understeer_gradient(
            ordinary, m, speed=u
        )
    a, b = dynamics.modes(unlocked, u), dynamics.modes(ordinary, u)
    assert_allclose(
        np.array([a.trace, a.determinant]), np.array([b.trace, b.determinant]), rtol=1e-12
    )
    assert_allclose(
        dynamics.yaw_rate_gain(unlocked, u),
        dynamics.yaw_rate_gain(ordinary, u),
        rtol=1e-12,
        equal_nan=True,
    )


@settings(max_examples=50)
@given(karts(), st.lists(speeds, min_size=1, max_size=20))
def test_vectorised_figures_equal_scalar_ones(kart: Kart, us: list[float]) -> None:
    array = np.array(us)
    vector = np.asarray(dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=array))
    gain = np.asarray(dynamics.yaw_rate_gain(kart, array))
    for i, u in enumerate(us):
        assert vector[i] == dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=u)
        assert_allclose(gain[i], dynamics.yaw_rate_gain(kart, u), rtol=0, equal_nan=True)


def test_characteristic_speed_maximises_the_yaw_rate_gain() -> None:
    kart = PARAMETER_SETS["reference"]
    u_ch = dynamics.characteristic_speed(kart)
    grid = np.linspace(0.5 * u_ch, 1.5 * u_ch, 100_001)
    best = grid[np.argmax(dynamics.yaw_rate_gain(kart, grid))]
    assert_allclose(best, u_ch, rtol=1e-4)


def test_exactly_neutral_vehicle() -> None:
    kart = PARAMETER_SETS["neutral"]
    assert kart.a * kart.C1 == kart.b * kart.C2
    assert dynamics.understeer_gradient_ordinary(kart) == 0
    assert dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_STEER) == 0
    for f in (dynamics.neutral_steer_speed, dynamics.critical_speed, dynamics.characteristic_speed):
        assert math.isnan(f(kart))
    assert dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=10.0) > 0


class TestHandCheckedNumbers:
    """Worked by hand from the formulas of docs/model.md, with the arithmetic written out."""

    def test_reference_kart(self) -> None:
        kart = PARAMETER_SETS["reference"]
        # K0 = (m/l)(b/C1 − a/C2) = (165/1.045)(0.400/25000 − 0.645/42000)
        #    = 157.8947 × (1.6e-5 − 1.535714e-5) = 157.8947 × 6.428571e-7 = 1.015038e-4
        assert_allclose(dynamics.understeer_gradient_ordinary(kart), 1.015038e-4, rtol=1e-6)
        # in deg/g: 1.015038e-4 × 57.29578 × 9.80665 = 0.0570325
        assert_allclose(
            dynamics.understeer_gradient_ordinary(kart) * 180 / math.pi * 9.80665,
            0.0570325,
            rtol=1e-5,
        )
        # KR = Cx2 t2² (1/C1 + 1/C2) / (4 l) = 24000 × 1.44 × (4e-5 + 2.380952e-5) / 4.18
        #    = 34560 × 6.380952e-5 / 4.18 = 0.527573
        assert_allclose(dynamics.locked_axle_coefficient(kart), 0.527573, rtol=1e-6)
        # K at 15 m/s = K0 + KR / 225 = 1.015038e-4 + 2.344772e-3 = 2.446276e-3
        assert_allclose(
            dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed=15.0),
            2.446276e-3,
            rtol=1e-6,
        )
        # a C1 = 16125 < b C2 = 16800: stable at every speed
        assert math.isnan(dynamics.critical_speed(kart))
        # u_ch = √((l + KR)/K0) = √(1.572573 / 1.015038e-4) = √15492.7 = 124.470
        assert_allclose(dynamics.characteristic_speed(kart), 124.470, rtol=1e-5)

    def test_oversteer_kart(self) -> None:
        kart = PARAMETER_SETS["oversteer"]
        a, b = 0.6316 * 1.045, 1.045 * (1 - 0.6316)  # 0.660022, 0.384978
        assert_allclose(np.array([kart.a, kart.b]), np.array([a, b]), rtol=1e-12)
        # a C1 − b C2 = 0.660022 × 32000 − 0.384978 × 34000 = 21120.704 − 13089.252 = 8031.452
        assert_allclose(dynamics.oversteer_moment(kart), 8031.452, rtol=1e-9)
        # u_cr,c² = C1 C2 l² / (m D) = 32000 × 34000 × 1.092025 / (165 × 8031.452)
        #         = 1.1881232e9 / 1325189.6 = 896.570 → 29.9428 m/s
        assert_allclose(dynamics.critical_speed(kart.ordinary()), 29.9428, rtol=1e-5)
        # u*² = Cx2 (C1 + C2) t2² / (4 m D) = 24000 × 66000 × 1.44 / (4 × 165 × 8031.452)
        #     = 2.28096e9 / 5300758.3 = 430.308 → 20.7439 m/s
        assert_allclose(dynamics.neutral_steer_speed(kart), 20.7439, rtol=1e-5)
        # u_cr = √(896.570 + 430.308) = √1326.878 = 36.4263 m/s = 131.135 km/h
        assert_allclose(dynamics.critical_speed(kart), 36.4263, rtol=1e-5)
