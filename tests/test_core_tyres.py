"""The Magic Formula linearisations against the slope at zero slip of the force they
linearise, written here from the Magic Formula equations (MF 6.1 and MF 5.2 /
PAC2002), and the static loads against the balance of forces and moments."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from kartcli.dynamics.tyres import cornering_stiffness, slip_stiffness, static_axle_loads
from tests.conftest import (
    central_difference_slope,
    complex_step_slope,
    lateral_force_mf61,
    lateral_force_pac2002,
    longitudinal_force_pac2002,
)

#: The two tyres of kartcli's club kart (docs/examples/club-kart.xml).
FRONT = {"pCy1": 1.7, "pDy1": 1.4, "pEy1": 0.5, "pKy1": 31.8, "pKy2": 1.45, "pKy4": 1.85}
FRONT_NOMINAL = {"nominal_load": 480.0, "lambda_Fz0": 1.5}
REAR = {"pCy1": 1.8, "pDy1": 1.35, "pEy1": 0.6, "pKy1": 38.0, "pKy2": 1.55, "pKy4": 1.9}
REAR_X = {"pCx1": 1.9, "pDx1": 1.05, "pEx1": 0.8, "pKx1": 22.5, "pKx2": 2.5, "pKx3": -0.3}
REAR_NOMINAL = {"nominal_load": 520.0, "lambda_Fz0": 1.5}
#: The club kart's rear tyre, longitudinally, in PAC2002's own names.
REAR_PAC2002 = {
    "PCX1": 1.9, "PDX1": 1.05, "PEX1": 0.8, "PKX1": 22.5, "PKX2": 2.5, "PKX3": -0.3,
    "FZ0": 520.0, "LFZO": 1.5,
}  # fmt: skip

#: Light to heavy: the club kart's static loads per tyre and both tyres' Fz0′ among them.
LOADS = np.array([50.0, 200.0, 334.2, 509.4, 720.0, 780.0, 1500.0, 3000.0])


@pytest.mark.parametrize(
    "tyre, nominal", [(FRONT, FRONT_NOMINAL), (REAR, REAR_NOMINAL)], ids=["front", "rear"]
)
def test_cornering_stiffness_is_the_slope_of_the_mf61_force(
    tyre: dict[str, float], nominal: dict[str, float]
) -> None:
    K = cornering_stiffness(LOADS, **{k: tyre[k] for k in ("pKy1", "pKy2", "pKy4")}, **nominal)

    def force(alpha):
        return lateral_force_mf61(alpha, LOADS, **tyre, **nominal)

    assert np.shape(K) == LOADS.shape
    np.testing.assert_allclose(K, complex_step_slope(force), rtol=1e-13)
    np.testing.assert_allclose(K, central_difference_slope(force), rtol=1e-8)


def test_cornering_stiffness_with_pky4_two_is_the_pac2002_slope() -> None:
    """λFz0 multiplies the nominal load inside and outside the sine, as PAC2002 has it."""
    K = cornering_stiffness(LOADS, pKy1=38.0, pKy2=1.55, pKy4=2.0, nominal_load=520, lambda_Fz0=1.5)
    slope = complex_step_slope(
        lambda alpha: lateral_force_pac2002(
            alpha, LOADS, PCY1=1.8, PDY1=1.35, PEY1=0.6, PKY1=38.0, PKY2=1.55, FZ0=520, LFZO=1.5
        )
    )
    np.testing.assert_allclose(K, slope, rtol=1e-13)


def test_slip_stiffness_is_the_slope_of_the_pac2002_force() -> None:
    K = slip_stiffness(LOADS, pKx1=22.5, pKx2=2.5, pKx3=-0.3, **REAR_NOMINAL)

    def force(kappa):
        return longitudinal_force_pac2002(kappa, LOADS, **REAR_PAC2002)

    np.testing.assert_allclose(K, complex_step_slope(force), rtol=1e-13)
    np.testing.assert_allclose(K, central_difference_slope(force), rtol=1e-8)


def test_fastest_lap_combined_slip_weights_leave_the_slopes_unchanged() -> None:
    """fastest-lap's combined forces are the pure ones times cos(rC atan(rB s)) of the other
    slip, which is 1 when that slip is zero: the slope at zero slip is K for both."""
    Fz = 509.4

    def combined_lateral(alpha):
        kappa = 0.0
        G = np.cos(0.9 * np.arctan(10.0 * kappa))
        return G * lateral_force_mf61(alpha, Fz, **REAR, **REAR_NOMINAL)

    def combined_longitudinal(kappa):
        alpha = 0.0
        G = np.cos(1.1 * np.arctan(12.0 * alpha))
        return G * longitudinal_force_pac2002(kappa, Fz, **REAR_PAC2002)

    K_alpha = cornering_stiffness(Fz, pKy1=38.0, pKy2=1.55, pKy4=1.9, **REAR_NOMINAL)
    K_kappa = slip_stiffness(Fz, pKx1=22.5, pKx2=2.5, pKx3=-0.3, **REAR_NOMINAL)
    assert K_alpha == pytest.approx(float(complex_step_slope(combined_lateral)), rel=1e-13)
    assert K_kappa == pytest.approx(float(complex_step_slope(combined_longitudinal)), rel=1e-13)


@given(
    Fz=st.floats(10.0, 5000.0),
    pKy1=st.floats(5.0, 60.0),
    pKy2=st.floats(0.5, 4.0),
    pKy4=st.floats(1.0, 2.5),
    nominal_load=st.floats(200.0, 5000.0),
    lambda_Fz0=st.floats(0.5, 2.0),
    pCy1=st.floats(1.1, 2.5),
    pDy1=st.floats(0.5, 2.0),
    pEy1=st.floats(-2.0, 0.99),
)
def test_cornering_stiffness_is_the_slope_for_any_tyre(
    Fz: float,
    pKy1: float,
    pKy2: float,
    pKy4: float,
    nominal_load: float,
    lambda_Fz0: float,
    pCy1: float,
    pDy1: float,
    pEy1: float,
) -> None:
    coefficients = {"pKy1": pKy1, "pKy2": pKy2, "pKy4": pKy4}
    nominal = {"nominal_load": nominal_load, "lambda_Fz0": lambda_Fz0}
    stiffness = cornering_stiffness(Fz, **coefficients, **nominal)
    slope = complex_step_slope(
        lambda alpha: lateral_force_mf61(
            alpha, Fz, pCy1=pCy1, pDy1=pDy1, pEy1=pEy1, **coefficients, **nominal
        )
    )
    assert stiffness == pytest.approx(float(slope), rel=1e-12)


@given(
    Fz=st.floats(10.0, 5000.0),
    pKx1=st.floats(5.0, 60.0),
    pKx2=st.floats(-5.0, 5.0),
    pKx3=st.floats(-1.0, 1.0),
    nominal_load=st.floats(200.0, 5000.0),
    lambda_Fz0=st.floats(0.5, 2.0),
)
def test_slip_stiffness_is_the_slope_for_any_tyre(
    Fz: float, pKx1: float, pKx2: float, pKx3: float, nominal_load: float, lambda_Fz0: float
) -> None:
    stiffness = slip_stiffness(
        Fz, pKx1=pKx1, pKx2=pKx2, pKx3=pKx3, nominal_load=nominal_load, lambda_Fz0=lambda_Fz0
    )
    slope = complex_step_slope(
        lambda kappa: longitudinal_force_pac2002(
            kappa,
            Fz,
            PCX1=1.6,
            PDX1=1.2,
            PEX1=0.5,
            PKX1=pKx1,
            PKX2=pKx2,
            PKX3=pKx3,
            FZ0=nominal_load,
            LFZO=lambda_Fz0,
        )
    )
    assert stiffness == pytest.approx(float(slope), rel=1e-12, abs=1e-9 * Fz)


def test_stiffness_at_the_scaled_nominal_load() -> None:
    """At Fz = Fz0′: Kyα = pKy1 Fz0′ sin(pKy4 atan(1/pKy2)) and Kxκ = pKx1 Fz0′ (dfz = 0)."""
    Fz0p = 1.5 * 520.0
    assert cornering_stiffness(
        Fz0p, pKy1=38.0, pKy2=1.55, pKy4=1.9, **REAR_NOMINAL
    ) == pytest.approx(38.0 * Fz0p * np.sin(1.9 * np.arctan(1 / 1.55)), rel=1e-15)
    assert slip_stiffness(Fz0p, pKx1=22.5, pKx2=2.5, pKx3=-0.3, **REAR_NOMINAL) == pytest.approx(
        22.5 * Fz0p, rel=1e-15
    )


def test_stiffnesses_broadcast_over_loads_and_coefficients() -> None:
    loads = np.array([[300.0], [500.0]])
    pKy1 = np.array([30.0, 35.0, 40.0])
    K = cornering_stiffness(loads, pKy1=pKy1, pKy2=1.55, pKy4=1.9, **REAR_NOMINAL)
    assert np.shape(K) == (2, 3)
    np.testing.assert_allclose(
        np.asarray(K)[1, 2],
        cornering_stiffness(500.0, pKy1=40.0, pKy2=1.55, pKy4=1.9, **REAR_NOMINAL),
    )
    assert isinstance(slip_stiffness(500.0, pKx1=22.5, pKx2=2.5, pKx3=-0.3, **REAR_NOMINAL), float)


@given(
    m=st.floats(20.0, 60_000.0),
    a=st.floats(0.05, 5.0),
    b=st.floats(0.05, 5.0),
    g=st.sampled_from([9.81, 9.80665]),
)
def test_static_axle_loads_balance_weight_and_pitch_moment(
    m: float, a: float, b: float, g: float
) -> None:
    front, rear = static_axle_loads(m, a, b, g)
    assert float(front) + float(rear) == pytest.approx(m * g, rel=1e-12)
    # Pitch moment about G: the front load acts a ahead, the rear load b behind.
    assert float(front) * a == pytest.approx(float(rear) * b, rel=1e-12)


def test_static_axle_loads_of_the_reference_kart() -> None:
    """By hand: 165 kg × 9.81 m/s² = 1618.65 N, 0.4/1.045 of it on the front axle."""
    front, rear = static_axle_loads(165.0, 0.645, 0.4, 9.81)
    assert front == pytest.approx(1618.65 * 0.4 / 1.045, rel=1e-15)
    assert rear == pytest.approx(1618.65 * 0.645 / 1.045, rel=1e-15)
