"""The nonlinear steady state (docs/model.md, "Nonlinear steady state") against routes
of its own: the equations written out again here, wheel by wheel in plain Python
and solved by scipy; the linear model at a_y → 0; central differences of those
equations for the stability matrix; loads by hand; and the limit against a scan."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import root

from kartcli.dynamics import stability
from kartcli.dynamics.magic_formula import MagicFormulaTyre
from kartcli.dynamics.nonlinear import (
    NonlinearKart,
    Status,
    handling,
    limit,
    linear_stiffnesses,
    state_matrix,
    steady_turn,
)
from kartcli.dynamics.parameters import Kart
from kartcli.dynamics.steady_state import understeer_gradient
from kartcli.dynamics.turn import turn
from kartcli.dynamics.tyres import cornering_stiffness, slip_stiffness

G = 9.80665

#: fastest-lap's roberto-lot-kart-2016.xml (MIT): tyres, mass, geometry, drag.
REAR = MagicFormulaTyre(
    nominal_load=560, lambda_Fz0=1.6, pCx1=2.3, pDx1=0.9, pEx1=0.95, pKx1=20.0, pKx2=1.0,
    pKx3=-0.5, rBx1=14.0, rCx1=1.0, pCy1=2.3, pDy1=1.5, pEy1=0.9, pKy1=37.6, pKy2=1.6,
    pKy4=2.0, rBy1=12.0, rCy1=0.6,
)  # fmt: skip
FRONT = MagicFormulaTyre(
    nominal_load=560, lambda_Fz0=1.6, pCy1=2.13, pDy1=1.5, pEy1=0.8, pKy1=34.1, pKy2=1.6,
    pKy4=2.0,
)  # fmt: skip
LOT = NonlinearKart(
    m=165.0, J=25.0, a=0.645, b=0.4, t1=1.055, t2=1.2, h=0.25, roll_share=0.81,
    front=FRONT, rear=REAR, drag_area=0.7, air_density=1.2,
)  # fmt: skip
#: The same kart lifting its inner rear wheel: G higher, more roll moment at the rear.
LIFTER = replace(LOT, h=0.34, roll_share=0.95, drag_area=0.0)
#: Lifting its inner front wheel first: most of the roll moment at the front.
FRONT_LIFTER = replace(LOT, h=0.34, roll_share=0.2, drag_area=0.0)


# --- the equations again, one wheel at a time -----------------------------------


def mf_force(tyre: MagicFormulaTyre, Fz: Any, alpha: Any, kappa: Any) -> tuple[Any, Any]:
    """The tyre's (Fx, Fy), from the formulas of docs/model.md ("Tyres")."""
    if Fz <= 0:
        return 0.0, 0.0
    c = tyre
    Fz0 = c.lambda_Fz0 * c.nominal_load
    dfz = (Fz - Fz0) / Fz0
    Fx0: Any = 0.0
    if c.pDx1 != 0:
        Kx = Fz * (c.pKx1 + c.pKx2 * dfz) * math.exp(c.pKx3 * dfz)
        Bx = Kx / (c.pCx1 * c.pDx1 * Fz)
        x = Bx * kappa
        Fx0 = c.pDx1 * Fz * math.sin(c.pCx1 * math.atan(x - c.pEx1 * (x - math.atan(x))))
    Ky = c.pKy1 * Fz0 * math.sin(c.pKy4 * math.atan(Fz / (Fz0 * c.pKy2)))
    Dy = c.pDy1 * c.lambda_muy * Fz
    By = Ky / (c.pCy1 * Dy)
    y = By * alpha
    Fy0 = Dy * math.sin(c.pCy1 * math.atan(y - c.pEy1 * (y - math.atan(y))))
    Fx = math.cos(c.rCx1 * math.atan(c.rBx1 * alpha)) * Fx0
    Fy = math.cos(c.rCy1 * math.atan(c.rBy1 * kappa)) * Fy0
    return Fx, Fy


def loads(k: NonlinearKart, u: float, v: float, r: float) -> dict[str, Any] | None:
    """Wheel loads by the rules of "Loads", left (y > 0) and right; None when it tips."""
    l = k.a + k.b  # noqa: E741
    ax, ay = -v * r, u * r
    Fz1 = k.m * k.g * k.b / l - k.m * ax * k.h / l
    Fz2 = k.m * k.g * k.a / l + k.m * ax * k.h / l
    M = k.m * ay * k.h
    s = 1.0 if M >= 0 else -1.0
    dF = (1 - k.roll_share) * M / k.t1
    dR = k.roll_share * M / k.t2
    rear_out = Fz2 / 2 - s * dR < 0
    front_out = Fz1 / 2 - s * dF < 0
    if rear_out and front_out:
        return None
    if rear_out:
        dR = s * Fz2 / 2
        dF = (M - s * Fz2 * k.t2 / 2) / k.t1
        if Fz1 / 2 - s * dF < 0:
            return None
    elif front_out:
        dF = s * Fz1 / 2
        dR = (M - s * Fz1 * k.t1 / 2) / k.t2
        if Fz2 / 2 - s * dR < 0:
            return None
    return {"FL": Fz1 / 2 - dF, "FR": Fz1 / 2 + dF, "RL": Fz2 / 2 - dR, "RR": Fz2 / 2 + dR}


def balances(k: NonlinearKart, u: float, v: float, r: float, delta: float, w: float) -> list[Any]:
    """ΣFx − drag + m v r, ΣFy − m u r, ΣMz: each wheel resolved in body axes."""
    Fz = loads(k, u, v, r)
    assert Fz is not None
    X: Any = 0.0
    Y: Any = 0.0
    N: Any = 0.0
    wheels = [
        ("FL", k.a, k.t1 / 2, True),
        ("FR", k.a, -k.t1 / 2, True),
        ("RL", -k.b, k.t2 / 2, False),
        ("RR", -k.b, -k.t2 / 2, False),
    ]
    for name, x, y, front in wheels:
        vx, vy = u - r * y, v + r * x
        steer = delta if front else 0.0
        alpha = steer - math.atan(vy / vx)
        kappa: Any = 0.0 if front else w / vx - 1
        fx_w, fy_w = mf_force(k.front if front else k.rear, Fz[name], alpha, kappa)
        if front:
            fx_w = 0.0
        fx = fx_w * math.cos(steer) - fy_w * math.sin(steer)
        fy = fx_w * math.sin(steer) + fy_w * math.cos(steer)
        X += fx
        Y += fy
        N += x * fy - y * fx
    drag = 0.5 * k.air_density * k.drag_area * u * u
    return [X - drag + k.m * v * r, Y - k.m * u * r, N]


def scipy_turn(k: NonlinearKart, u: float, ay: float, guess: list[float]) -> np.ndarray:
    """(v, δ, w) at speed u and lateral acceleration ay, by scipy's hybrid method."""
    r = ay / u

    def f(x: np.ndarray) -> list[Any]:
        v, delta, w = x
        m, g, l = k.m, k.g, k.a + k.b  # noqa: E741
        X, Y, N = balances(k, u, v, r, delta, w)
        return [X / (m * g), Y / (m * g), N / (m * g * l)]

    sol = root(f, guess, method="hybr", tol=1e-14)
    # hybr may report that it cannot improve further: the residual says whether it is there
    assert max(abs(e) for e in f(sol.x)) < 1e-11
    return np.asarray(sol.x)


# --- tyres -------------------------------------------------------------------------


@pytest.mark.parametrize("tyre", [FRONT, REAR])
@pytest.mark.parametrize(
    ("Fz", "alpha", "kappa"),
    [(400.0, 0.05, 0.0), (700.0, -0.12, 0.03), (250.0, 0.3, -0.08), (900.0, 0.001, 0.2)],
)
def test_magic_formula_forces_match_the_formulas(
    tyre: MagicFormulaTyre, Fz: float, alpha: float, kappa: float
) -> None:
    Fx, Fy = tyre.forces(np.array([Fz]), np.array([alpha]), np.array([kappa]))
    assert_allclose([Fx[0], Fy[0]], mf_force(tyre, Fz, alpha, kappa), rtol=1e-13, atol=1e-12)


def test_a_lifted_tyre_carries_nothing() -> None:
    Fx, Fy = REAR.forces(np.array([0.0, -10.0]), np.array([0.1, 0.1]), np.array([0.05, 0.05]))
    assert_allclose(np.r_[Fx, Fy], 0.0, atol=0)


@pytest.mark.parametrize("load", [200.0, 500.0, 800.0])
def test_slopes_at_zero_slip_are_the_linear_stiffnesses(load: float) -> None:
    """The slopes the linear model takes (dynamics.tyres) are the forces' own at zero slip."""
    h = 1e-7
    _, Fy = REAR.forces(np.array([load, load]), np.array([h, -h]), np.zeros(2))
    Fx, _ = REAR.forces(np.array([load, load]), np.zeros(2), np.array([h, -h]))
    Ky = cornering_stiffness(load, pKy1=37.6, pKy2=1.6, pKy4=2.0, nominal_load=560, lambda_Fz0=1.6)
    Kx = slip_stiffness(load, pKx1=20.0, pKx2=1.0, pKx3=-0.5, nominal_load=560, lambda_Fz0=1.6)
    assert_allclose((Fy[0] - Fy[1]) / (2 * h), Ky, rtol=1e-7)
    assert_allclose((Fx[0] - Fx[1]) / (2 * h), Kx, rtol=1e-7)


def test_lambda_muy_scales_the_peak_and_leaves_the_cornering_stiffness() -> None:
    grippier = replace(REAR, lambda_muy=1.2)
    alphas = np.linspace(0, 0.4, 4001)
    loads_ = np.full_like(alphas, 500.0)
    _, base = REAR.forces(loads_, alphas, 0 * alphas)
    _, more = grippier.forces(loads_, alphas, 0 * alphas)
    assert_allclose(more.max() / base.max(), 1.2, rtol=1e-6)
    assert_allclose(grippier.cornering_stiffness(500.0), REAR.cornering_stiffness(500.0), rtol=0)


# --- loads ---------------------------------------------------------------------------


def test_loads_by_hand() -> None:
    """At 1 g, no sideslip (a_x = 0): the static shares and λ of the roll moment."""
    u = 15.0
    eq = steady_turn(replace(LOT, drag_area=0.0), speed=u, lateral_acceleration=G)
    v, r = float(eq.lateral_velocity), float(eq.yaw_rate)
    ax = -v * r
    l = 1.045  # noqa: E741
    Fz2 = 165 * G * 0.645 / l + 165 * ax * 0.25 / l
    Fz1 = 165 * G * 0.4 / l - 165 * ax * 0.25 / l
    roll = 165 * G * 0.25
    assert_allclose(float(eq.rear_inner_load), Fz2 / 2 - 0.81 * roll / 1.2, rtol=1e-12)
    assert_allclose(float(eq.rear_outer_load), Fz2 / 2 + 0.81 * roll / 1.2, rtol=1e-12)
    assert_allclose(float(eq.front_inner_load), Fz1 / 2 - 0.19 * roll / 1.055, rtol=1e-12)
    total = eq.front_inner_load + eq.front_outer_load + eq.rear_inner_load + eq.rear_outer_load
    assert_allclose(float(total), 165 * G, rtol=1e-13)
    # the numbers themselves, from the static split alone (a_x is small): 499.4 N less 271.0 N
    assert 226 < float(eq.rear_inner_load) < 231


def test_the_inner_rear_wheel_lifts_where_its_load_reaches_zero() -> None:
    lim = limit(LIFTER, 15.0)
    a_lift = float(lim.rear_lift_lateral_acceleration)
    assert math.isfinite(a_lift) and a_lift < float(lim.max_lateral_acceleration)
    assert math.isnan(float(lim.front_lift_lateral_acceleration))
    just = steady_turn(
        LIFTER, speed=15.0, lateral_acceleration=np.array([a_lift * 0.999, a_lift * 1.001])
    )
    assert just.rear_inner_load[0] > 0 and not just.rear_lift[0]
    assert just.rear_inner_load[1] == 0 and just.rear_lift[1]
    # by hand: the rear axle's load over λ of the roll moment's arm, at the state's a_x
    at = steady_turn(LIFTER, speed=15.0, lateral_acceleration=a_lift)
    ax = -float(at.lateral_velocity * at.yaw_rate)
    Fz2 = 165 * G * 0.645 / 1.045 + 165 * ax * 0.34 / 1.045
    assert_allclose(a_lift, Fz2 * 1.2 / (2 * 0.95 * 165 * 0.34), rtol=1e-9)


def test_which_inner_wheel_lifts_first_follows_the_roll_share() -> None:
    """The front one when λ < a t2 / (a t2 + b t1) (docs/model.md, "Loads")."""
    threshold = 0.645 * 1.2 / (0.645 * 1.2 + 0.4 * 1.055)
    assert 0.2 < threshold < 0.95
    lim = limit(FRONT_LIFTER, 15.0)
    assert math.isfinite(float(lim.front_lift_lateral_acceleration))
    assert math.isnan(float(lim.rear_lift_lateral_acceleration))


def test_a_kart_that_tips_says_so() -> None:
    tall = replace(LOT, h=0.8, drag_area=0.0)
    lim = limit(tall, 15.0)
    assert str(lim.behaviour) == "tip"
    eq = steady_turn(
        tall, speed=15.0, lateral_acceleration=float(lim.max_lateral_acceleration) * 1.05
    )
    assert eq.status == Status.TIP


# --- against scipy -----------------------------------------------------------------


@pytest.mark.parametrize("kart", [LOT, LIFTER], ids=["lot", "lifter"])
def test_equilibria_match_a_scipy_root_solve(kart: NonlinearKart) -> None:
    rng = np.random.default_rng(22)
    speeds = rng.uniform(8.0, 28.0, 12)
    lim = limit(kart, speeds)
    shares = rng.uniform(0.05, 0.98, 12)
    ay = shares * lim.max_lateral_acceleration * rng.choice([-1, 1], 12)
    eq = steady_turn(kart, speed=speeds, lateral_acceleration=ay)
    assert np.all(eq.status == Status.OK)
    for i in range(12):
        guess = [float(eq.lateral_velocity[i]) * 0.9, float(eq.steer_angle[i]) * 1.1, speeds[i]]
        v, delta, w = scipy_turn(kart, speeds[i], ay[i], guess)
        assert_allclose(
            [eq.lateral_velocity[i], eq.steer_angle[i], eq.rear_wheel_speed[i]],
            [v, delta, w],
            rtol=1e-9,
            atol=1e-11,
        )


def test_no_equilibrium_past_the_limit_from_any_start() -> None:
    """scipy from a spread of starts finds no steady turn 0.5 % past the limit."""
    u = 16.0
    lim = float(limit(LOT, u).max_lateral_acceleration)
    r = 1.005 * lim / u
    rng = np.random.default_rng(5)

    def f(x: np.ndarray) -> list[float]:
        X, Y, N = balances(LOT, u, x[0], r, x[1], x[2])
        return [X / (165 * G), Y / (165 * G), N / (165 * G * 1.045)]

    for _ in range(40):
        start = [rng.uniform(-1.5, 1.0), rng.uniform(-0.3, 0.3), u * rng.uniform(0.95, 1.1)]
        sol = root(f, start, method="hybr")
        assert max(abs(e) for e in f(sol.x)) > 1e-6


def test_the_limit_against_a_scan() -> None:
    """A scan in a_y, each point solved by scipy from the last, stops where kartcli's limit is."""
    u = 16.0
    lim = float(limit(LOT, u).max_lateral_acceleration)
    guess = [0.0, 0.0, u]
    reached = 0.0
    for ay in np.linspace(0.0, 1.02 * lim, 205)[1:]:

        def f(x: np.ndarray, ay: float = ay) -> list[float]:
            X, Y, N = balances(LOT, u, x[0], ay / u, x[1], x[2])
            return [X / (165 * G), Y / (165 * G), N / (165 * G * 1.045)]

        sol = root(f, guess, method="hybr", tol=1e-14)
        if max(abs(e) for e in f(sol.x)) > 1e-10:
            break
        guess, reached = list(sol.x), ay
    step = 1.02 * lim / 204
    assert lim - step <= reached <= lim


# --- the linear model at a_y → 0 --------------------------------------------------


def linear_twin(kart: NonlinearKart) -> Kart:
    # built here from the stiffnesses, not by linear_kart, which the model itself uses
    C1, C2, Cx2 = linear_stiffnesses(kart)
    return Kart(m=kart.m, J=kart.J, a=kart.a, b=kart.b, t2=kart.t2, C1=C1, C2=C2, Cx2=Cx2)


@pytest.mark.parametrize("u", [8.0, 16.67, 27.0])
def test_straight_running_is_the_linear_model(u: float) -> None:
    kart = replace(LOT, drag_area=0.0)
    lin = linear_twin(kart)
    eq = steady_turn(kart, speed=u, lateral_acceleration=0.0)
    assert_allclose(eq.rear_wheel_speed, u, rtol=1e-14)
    A = state_matrix(kart, np.array([[u], [0.0], [0.0], [0.0], [0.0]]))[0]
    assert_allclose(A, stability.state_matrix(lin, u), rtol=1e-9)
    assert_allclose(
        np.sort_complex(eq.eigenvalues),
        np.sort_complex(
            [stability.modes(lin, u).eigenvalue_1, stability.modes(lin, u).eigenvalue_2]
        ),
        rtol=1e-9,
    )
    K = float(limit(kart, u).understeer_gradient_linear)
    assert_allclose(K, understeer_gradient(lin, "constant-speed", speed=u), rtol=1e-12)
    # the local gradient of the diagram at its first points
    H = handling(kart, u, points=401)
    assert_allclose(H.understeer_gradient[1], K, rtol=2e-3)
    # a small turn: the steer for its radius
    small = steady_turn(kart, speed=u, lateral_acceleration=1e-4 * G)
    assert_allclose(
        small.steer_angle, turn(lin, speed=u, radius=small.radius).steer_angle, rtol=1e-6
    )


def test_drag_makes_the_rear_tyres_drive_in_a_straight_line() -> None:
    eq = steady_turn(LOT, speed=20.0, lateral_acceleration=0.0)
    drag = 0.5 * 1.2 * 0.7 * 20.0**2
    assert_allclose(eq.tractive_force, drag, rtol=1e-10)
    assert eq.inner_rear_slip_ratio > 0


# --- stability ------------------------------------------------------------------------


@pytest.mark.parametrize("share", [0.3, 0.7, 0.95])
def test_the_stability_matrix_against_central_differences(share: float) -> None:
    """∂(ΣFy/m − u r, ΣMz/J)/∂(v, r), u, w and δ held, from the equations written here."""
    u = 15.0
    lim = float(limit(LOT, u).max_lateral_acceleration)
    eq = steady_turn(LOT, speed=u, lateral_acceleration=share * lim)
    v, r, delta, w = (
        float(x) for x in (eq.lateral_velocity, eq.yaw_rate, eq.steer_angle, eq.rear_wheel_speed)
    )
    z = np.array([[u], [v], [r], [delta], [w / u - 1]])
    A = state_matrix(LOT, z)[0]

    def f(v: float, r: float) -> np.ndarray:
        _, Y, N = balances(LOT, u, v, r, delta, w)
        return np.array([Y / 165.0, N / 25.0])

    hv, hr = 1e-6, 1e-6
    dv = (f(v + hv, r) - f(v - hv, r)) / (2 * hv)
    dr = (f(v, r + hr) - f(v, r - hr)) / (2 * hr)
    assert_allclose(A, np.column_stack([dv, dr]), rtol=1e-6, atol=1e-6)
    assert bool(eq.stable) == bool(np.all(np.linalg.eigvals(A).real < 0))


def test_a_vectorised_sweep_of_setups_is_each_setup_alone() -> None:
    shares = np.array([0.6, 0.8, 0.95])
    swept = limit(replace(LIFTER, roll_share=shares), 15.0)
    for i, share in enumerate(shares):
        one = limit(replace(LIFTER, roll_share=float(share)), 15.0)
        assert_allclose(swept.max_lateral_acceleration[i], one.max_lateral_acceleration, rtol=1e-12)
        assert_allclose(
            swept.rear_lift_lateral_acceleration[i], one.rear_lift_lateral_acceleration, rtol=1e-12
        )


def test_kart_fields_of_any_shape_broadcast_with_the_speeds() -> None:
    shares = np.array([[0.6, 0.7], [0.8, 0.95]])
    speeds = np.array([12.0, 20.0])
    grid = limit(replace(LIFTER, roll_share=shares), speeds)
    assert grid.max_lateral_acceleration.shape == (2, 2)
    for i in range(2):
        for j in range(2):
            one = limit(replace(LIFTER, roll_share=float(shares[i, j])), speeds[j])
            assert_allclose(
                grid.max_lateral_acceleration[i, j], one.max_lateral_acceleration, rtol=1e-12
            )
    turns = steady_turn(replace(LIFTER, roll_share=shares), speed=speeds, lateral_acceleration=5.0)
    assert turns.steer_angle.shape == (2, 2)
