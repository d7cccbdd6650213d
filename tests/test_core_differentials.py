"""Differentials between open and locked (docs/model.md, "Differentials"), by independent routes.

- The steady turn solved directly at the wheels: the two rear wheel speeds are
  unknowns beside v and r, each tyre's force follows its own longitudinal slip,
  and the differential's law (locked, open, viscous, clutch) closes the set;
  scipy's root finder solves it, sharing no code with ``kartcli.dynamics.turn``.
- The critical speed with a viscous coupling as the zero crossing of the
  largest eigenvalue of a state matrix assembled from the same wheel model.
- The speeds the core finds by root finding against 50-digit mpmath roots of
  the equations as docs/model.md writes them.
- The limits: a viscous coupling with c → ∞ is locked and with c → 0 open; a
  clutch with Tp → ∞ is locked.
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
from numpy.testing import assert_allclose
from scipy.optimize import brentq, root

from kartcli import dynamics
from kartcli.dynamics import Differential, Kart, OperatingPointError
from kartcli.inputs.karts import kart_from_keys
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import PARAMETER_SETS, kart_keys

#: A Formula 4 class car (the numbers of configs/formula-viscous.yaml).
FORMULA = kart_from_keys(
    mass=570.0,
    yaw_inertia=850.0,
    wheelbase=2.75,
    rear_weight_fraction=0.58,
    rear_track=1.46,
    front_cornering_stiffness=58000.0,
    rear_cornering_stiffness=86000.0,
    rear_slip_stiffness=80000.0,
)
OVERSTEER = PARAMETER_SETS["oversteer"]


def with_differential(kart: Kart, kind: str, **extra: float) -> Kart:
    defaults = {"R0": 0.14 if kart.l < 1.5 else 0.285}
    if kind == "viscous":
        defaults["c"] = 12.0 if kart.l < 1.5 else 100.0
    if kind == "clutch":
        defaults["Tp"] = 60.0 if kart.l < 1.5 else 150.0
    return replace(kart, differential=kind, **{**defaults, **extra}).validate()


DIFFERENTIALS = ("locked", "open", "viscous", "clutch")
VEHICLES = {"formula": FORMULA, "oversteer": OVERSTEER, "reference": PARAMETER_SETS["reference"]}


# ---- the wheel model, solved directly ----------------------------------------------------


def wheel_equations(
    kart: Any,
    u: float,
    r: float,
    v: float,
    delta: float,
    w21: float,
    w22: float,
    law: str,
    turning: float,
) -> list[float]:
    """The lateral, yaw and longitudinal balances and the differential's law, as residuals.

    Each rear tyre slips by ``κ = (ω R0 − V)/u`` (the model's small-slip form,
    docs/model.md "The locked-axle moment Mz2") and pushes ``(Cx2/2) κ``; with
    no wheel inertia its half-shaft torque is that force times R0. ``turning``
    is the sign of the turn (+1 left), for a slipping clutch's torque.
    """
    m, J, a, b, t2, R0 = kart.m, kart.J, kart.a, kart.b, kart.t2, kart.R0
    alpha_1 = delta - (v + a * r) / u
    alpha_2 = -(v - b * r) / u
    Fy1, Fy2 = kart.C1 * alpha_1, kart.C2 * alpha_2
    Fx21 = kart.Cx2 / 2 * (w21 * R0 - (u - r * t2 / 2)) / u
    Fx22 = kart.Cx2 / 2 * (w22 * R0 - (u + r * t2 / 2)) / u
    Mz2 = t2 / 2 * (Fx22 - Fx21)
    T21, T22 = Fx21 * R0, Fx22 * R0
    torque = kart.Cx2 * R0 * 1e-3  # a scale for the torque residuals
    if law == "locked":
        closure = (w21 - w22) * R0
    elif law == "open":
        closure = (T21 - T22) / torque
    elif law == "viscous":
        # c (ω_outer − ω_inner) added to the inner half-shaft and taken from the outer
        closure = ((T21 - T22) - 2 * kart.c * (w22 - w21)) / torque
    else:  # slipping clutch: the preload's torque difference, to the inner wheel
        closure = ((T21 - T22) - kart.Tp * turning) / torque
    return [
        (m * u * r - Fy1 - Fy2) / (m * 10),
        (a * Fy1 - b * Fy2 + Mz2) / (J * 10),
        (Fx21 + Fx22 - (Fy1 * delta - m * v * r)) / (m * 10),
        closure,
    ]


def solve_wheels(kart: Kart, guess_speed: float, **point: float) -> dict[str, Any] | None:
    """The steady turn at two of speed, radius, steer_angle, lateral_acceleration, at the wheels.

    Unknowns: v, the two wheel speeds, and whichever of u, r, δ the point does
    not fix. A clutch is tried locked, then slipping, and the branch whose
    torque and wheel speeds agree with it kept. None when neither solves.
    """
    laws = {
        "locked": ["locked"],
        "open": ["open"],
        "viscous": ["viscous"],
        "clutch": ["locked", "slipping"],
    }[kart.differential.value]
    for law in laws:
        found = _solve(kart, point, law, guess_speed)
        if found is None:
            continue
        if kart.differential is Differential.CLUTCH:
            difference = found["T21"] - found["T22"]
            if law == "locked" and abs(difference) > kart.Tp:
                continue
            if law == "slipping" and (found["w22"] - found["w21"]) * found["turning"] <= 0:
                continue
        found["law"] = law
        return found
    return None


def _solve(
    kart: Kart, point: dict[str, float], law: str, guess_speed: float
) -> dict[str, Any] | None:
    names = frozenset(point)
    turning = math.copysign(1.0, next(v for k, v in point.items() if k != "speed"))

    def unpack(x: np.ndarray) -> tuple[float, float, float, float, float, float]:
        v, w21, w22, p = x
        if names == {"speed", "steer_angle"}:
            u, r, delta = point["speed"], p, point["steer_angle"]
        elif names == {"speed", "radius"}:
            u, delta = point["speed"], p
            r = u / point["radius"]
        elif names == {"radius", "steer_angle"}:
            u, delta = p, point["steer_angle"]
            r = u / point["radius"]
        else:
            assert names == {"steer_angle", "lateral_acceleration"}
            u, delta = p, point["steer_angle"]
            r = point["lateral_acceleration"] / u
        return u, r, v, delta, w21, w22

    def residuals(x: np.ndarray) -> list[float]:
        u, r, v, delta, w21, w22 = unpack(x)
        return wheel_equations(kart, u, r, v, delta, w21, w22, law, turning)

    u0 = point.get("speed", guess_speed)
    first = {
        frozenset({"speed", "steer_angle"}): point.get("steer_angle", 0.0) * u0 / kart.l,
        frozenset({"speed", "radius"}): kart.l / point.get("radius", 1.0),
    }.get(names, guess_speed)
    x0 = np.array([0.0, u0 / kart.R0, u0 / kart.R0, first])
    solution = root(residuals, x0, method="hybr", options={"xtol": 1e-15, "maxfev": 20000})
    u, r, v, delta, w21, w22 = unpack(solution.x)
    # a turn at walking pace or faster; the equations divide by u and are degenerate at 0
    if np.max(np.abs(residuals(solution.x))) > 1e-10 or not u > 0.1:
        return None
    a, b, t2, R0 = kart.a, kart.b, kart.t2, kart.R0
    alpha_1 = delta - (v + a * r) / u
    alpha_2 = -(v - b * r) / u
    Fx21 = kart.Cx2 / 2 * (w21 * R0 - (u - r * t2 / 2)) / u
    Fx22 = kart.Cx2 / 2 * (w22 * R0 - (u + r * t2 / 2)) / u
    inner, outer = (Fx21, Fx22) if r > 0 else (Fx22, Fx21)
    return {
        "speed": u,
        "radius": u / r,
        "steer_angle": delta,
        "lateral_acceleration": u * r,
        "yaw_rate": r,
        "sideslip": v / u,
        "front_slip_angle": alpha_1,
        "rear_slip_angle": alpha_2,
        "front_lateral_force": kart.C1 * alpha_1,
        "rear_lateral_force": kart.C2 * alpha_2,
        "locked_axle_moment": t2 / 2 * (Fx22 - Fx21),
        "inner_rear_longitudinal_force": inner,
        "outer_rear_longitudinal_force": outer,
        "tractive_force": Fx21 + Fx22,
        "dissipated": _dissipated(kart, u, r, w21, w22, Fx21, Fx22),
        "T21": Fx21 * R0,
        "T22": Fx22 * R0,
        "w21": w21,
        "w22": w22,
        "turning": turning,
    }


def _dissipated(kart: Any, u: Any, r: Any, w21: Any, w22: Any, Fx21: Any, Fx22: Any) -> float:
    """The power lost at the rear, less the mean slip's ``Fx2 κ̄ u``: each tyre's force
    times its sliding speed ``ω R0 − V``, and the differential's own loss
    ``(T21 − T22)(ω22 − ω21)/2`` (its input power ``T ω̄`` less what it delivers)."""
    R0, t2 = kart.R0, kart.t2
    mean_slip = (Fx21 + Fx22) / kart.Cx2
    tyres = Fx21 * (w21 * R0 - (u - r * t2 / 2)) + Fx22 * (w22 * R0 - (u + r * t2 / 2))
    differential = (Fx21 - Fx22) * R0 * (w22 - w21) / 2
    return float(tyres - (Fx21 + Fx22) * mean_slip * u + differential)


COLUMNS = (
    "speed",
    "radius",
    "steer_angle",
    "lateral_acceleration",
    "yaw_rate",
    "sideslip",
    "front_slip_angle",
    "rear_slip_angle",
    "front_lateral_force",
    "rear_lateral_force",
    "locked_axle_moment",
    "inner_rear_longitudinal_force",
    "outer_rear_longitudinal_force",
    "tractive_force",
)

POINTS = (
    {"speed": 16.7, "steer_angle": 0.09},
    {"speed": 12.0, "radius": 25.0},
    {"speed": 30.0, "radius": -150.0},
    {"speed": 45.0, "radius": 400.0},
    {"steer_angle": 0.03, "lateral_acceleration": 8.0},
    {"radius": 25.0, "steer_angle": 0.14},
)


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
@pytest.mark.parametrize("kind", DIFFERENTIALS)
@pytest.mark.parametrize("point", POINTS, ids=lambda p: ",".join(p))
def test_turn_equals_the_wheel_equations_solved_directly(vehicle, kind, point) -> None:
    kart = with_differential(VEHICLES[vehicle], kind)
    if vehicle != "formula":  # a kart's corners are tighter
        point = {k: v / 2.5 if k == "radius" else v for k, v in point.items()}
    turn = dynamics.turn(kart, **point)
    if not bool(turn.exists):
        # no turn to hold: the wheel equations have none, or only one that is unstable
        direct = solve_wheels(kart, point.get("speed", 15.0), **point)
        assert direct is None or largest_eigenvalue(kart, direct["speed"], direct["law"]) >= 0
        return
    direct = solve_wheels(kart, float(turn.speed), **point)
    assert direct is not None, (vehicle, kind, point)
    assert largest_eigenvalue(kart, direct["speed"], direct["law"]) < 0
    scale = {"force": float(kart.m) * 9.80665, "moment": float(kart.m * kart.l) * 9.80665}
    for column in COLUMNS:
        atol = 1e-12 * (scale["moment"] if column == "locked_axle_moment" else scale["force"])
        assert_allclose(getattr(turn, column), direct[column], rtol=1e-9, atol=atol, err_msg=column)
    assert bool(turn.slipping) == (direct["law"] == "slipping")
    assert_allclose(turn.axle_scrub_power, direct["dissipated"], rtol=1e-8, atol=1e-9)


# ---- stability from the wheel model -----------------------------------------------------


def wheel_state_matrix(kart: Any, u: float, law: str) -> np.ndarray:
    """A for small perturbations (v, r) of straight running (or of a slipping clutch's
    turn, whose moment is the preload's whatever r does), from the wheel model.

    The wheel speeds at each (v, r) solve the differential's law with their
    mean held at ``u / R0``: a linear 2 × 2 system, solved by numpy.
    """
    R0, t2, a, b = kart.R0, kart.t2, kart.a, kart.b

    def moment(r: float) -> float:
        if law in ("slipping", "open"):
            return 0.0
        # rows: the law, then the mean wheel speed; unknowns w21, w22
        k = kart.Cx2 / 2 * R0 / u  # dFx/dω
        if law == "locked":
            matrix, rhs = [[1.0, -1.0], [0.5, 0.5]], [0.0, u / R0]
        else:  # viscous: (Fx21 − Fx22) R0 − 2c (ω22 − ω21) = 0
            base = kart.Cx2 / 2 * (r * t2) / u * R0  # (Fx21 − Fx22) R0 at equal wheel speeds
            matrix = [[k * R0 + 2 * kart.c, -k * R0 - 2 * kart.c], [0.5, 0.5]]
            rhs = [-base, u / R0]
        w21, w22 = np.linalg.solve(np.array(matrix), np.array(rhs))
        Fx21 = kart.Cx2 / 2 * (w21 * R0 - (u - r * t2 / 2)) / u
        Fx22 = kart.Cx2 / 2 * (w22 * R0 - (u + r * t2 / 2)) / u
        return float(t2 / 2 * (Fx22 - Fx21))

    def rhs(v: float, r: float) -> np.ndarray:
        Fy1 = kart.C1 * -(v + a * r) / u
        Fy2 = kart.C2 * -(v - b * r) / u
        return np.array([(Fy1 + Fy2) / kart.m - u * r, (a * Fy1 - b * Fy2 + moment(r)) / kart.J])

    return np.column_stack([rhs(1.0, 0.0), rhs(0.0, 1.0)])


def largest_eigenvalue(kart: Kart, u: float, law: str) -> float:
    if math.isnan(kart.R0):
        kart = replace(kart, R0=0.2)
    return float(np.max(np.linalg.eigvals(wheel_state_matrix(kart, u, law)).real))


@pytest.mark.parametrize("c", [0.5, 3.0, 12.0, 60.0, 1e4])
def test_viscous_critical_speed_is_where_the_largest_eigenvalue_crosses_zero(c: float) -> None:
    kart = with_differential(OVERSTEER, "viscous", c=c)
    crossing = brentq(lambda u: largest_eigenvalue(kart, u, "viscous"), 5.0, 200.0, xtol=1e-14)
    assert_allclose(dynamics.critical_speed(kart), crossing, rtol=1e-13)
    # between the open and the locked critical speeds, and the state matrix agrees
    assert (
        dynamics.critical_speed(OVERSTEER.ordinary())
        < crossing
        < dynamics.critical_speed(OVERSTEER)
    )
    for u in (10.0, crossing, 50.0):
        assert_allclose(
            dynamics.state_matrix(kart, u),
            wheel_state_matrix(kart, u, "viscous"),
            rtol=1e-12,
            atol=1e-12,
        )


def test_a_clutch_runs_straight_locked_and_an_open_axle_as_the_ordinary_vehicle() -> None:
    clutch = with_differential(OVERSTEER, "clutch")
    crossing = brentq(lambda u: largest_eigenvalue(clutch, u, "locked"), 5.0, 200.0, xtol=1e-14)
    assert_allclose(dynamics.critical_speed(clutch), crossing, rtol=1e-11)
    opened = with_differential(OVERSTEER, "open")
    crossing = brentq(lambda u: largest_eigenvalue(opened, u, "open"), 5.0, 200.0, xtol=1e-14)
    assert_allclose(dynamics.critical_speed(opened), crossing, rtol=1e-11)
    # a slipping turn has the ordinary vehicle's stability: none above u_cr,c
    u_open = dynamics.critical_speed(OVERSTEER.ordinary())
    tight = dynamics.turn(clutch, speed=np.array([0.99, 1.01]) * u_open, radius=10.0)
    assert tight.slipping.tolist() == [True, False] and tight.exists.tolist() == [True, False]
    wide = dynamics.turn(clutch, speed=1.01 * u_open, radius=2000.0)
    assert bool(wide.exists) and not bool(wide.slipping)


def test_a_viscous_coupling_holds_one_radius_and_steer_at_two_speeds() -> None:
    """With K0 < 0, D(u) = l + λ(u) KR + K0 u² rises from l and falls to 0 at u_cr."""
    kart = with_differential(OVERSTEER, "viscous", c=12.0)
    radius = 20.0
    speeds = np.linspace(0.5, float(dynamics.critical_speed(kart)), 20001)
    D = np.asarray(dynamics.turn(kart, speed=speeds, radius=radius).steer_angle) * radius
    peak = float(D.max())
    assert kart.l < peak  # the curve rises first: two speeds for a target in between
    delta = (kart.l + peak) / 2 / radius
    low, high = (
        dynamics.turn(kart, radius=radius, steer_angle=delta, root=r) for r in ("low", "high")
    )
    assert 0 < float(low.speed) < speeds[D.argmax()] < float(high.speed)
    for found in (low, high):
        direct = solve_wheels(kart, float(found.speed), radius=radius, steer_angle=float(delta))
        assert direct is not None
        assert_allclose(found.speed, direct["speed"], rtol=1e-10)
        assert largest_eigenvalue(kart, direct["speed"], "viscous") < 0
    # at or below l only the faster one exists, and it is the "low" root
    single = dynamics.turn(kart, radius=radius, steer_angle=0.9 * kart.l / radius)
    assert speeds[D.argmax()] < float(single.speed)
    assert math.isnan(
        dynamics.turn(kart, radius=radius, steer_angle=0.9 * kart.l / radius, root="high").speed
    )
    # above the peak there is none
    assert not bool(dynamics.turn(kart, radius=radius, steer_angle=1.01 * peak / radius).exists)


# ---- roots against 50-digit arithmetic ----------------------------------------------------

mpmath.mp.dps = 50


def _mp(kart: Kart) -> dict[str, Any]:
    """The kart's values as exact mpmath numbers, and K0, KR and s from them."""
    x = {
        name: mpmath.mpf(float(getattr(kart, name)))
        for name in ("m", "J", "a", "b", "t2", "C1", "C2", "Cx2", "R0", "c")
    }
    x["l"] = x["a"] + x["b"]
    x["K0"] = x["m"] / x["l"] * (x["b"] / x["C1"] - x["a"] / x["C2"])
    x["KR"] = x["Cx2"] * x["t2"] ** 2 * (1 / x["C1"] + 1 / x["C2"]) / (4 * x["l"])
    x["s"] = x["Cx2"] * x["R0"] ** 2 / (4 * x["c"])
    return x


def _positive_roots(coefficients: list[Any]) -> list[float]:
    found = mpmath.polyroots(coefficients, maxsteps=200, extraprec=200, asc=False)
    return sorted(
        float(mpmath.re(z)) for z in found if abs(mpmath.im(z)) < 1e-30 and mpmath.re(z) > 0
    )


VISCOUS = {
    f"{name} c={c:g}": with_differential(kart, "viscous", c=c)
    for name, kart in (
        ("oversteer", OVERSTEER),
        ("formula", FORMULA),
        ("reference", PARAMETER_SETS["reference"]),
        ("wide", PARAMETER_SETS["wide_light"]),
    )
    for c in (0.3, 10.0, 100.0, 5e4)
}


@pytest.mark.parametrize("name", sorted(VISCOUS))
def test_speeds_of_a_viscous_coupling_are_exact_to_1e_12(name: str) -> None:
    """u_cr: (u + s)(C1 C2 l² − m D u²) + E u = 0; u_ch: K0 u²(u + s)² = l (u + s)² + KR u²;
    u*: K0 u (u + s) + KR = 0 (docs/model.md, "Speeds with a viscous coupling")."""
    kart = VISCOUS[name]
    x = _mp(kart)
    S0 = x["C1"] * x["C2"] * x["l"] ** 2
    E = (x["C1"] + x["C2"]) * x["Cx2"] * x["t2"] ** 2 / 4
    mD = x["m"] * (x["a"] * x["C1"] - x["b"] * x["C2"])
    s, K0, KR, l = x["s"], x["K0"], x["KR"], x["l"]  # noqa: E741
    critical = _positive_roots([mD, mD * s, -(S0 + E), -S0 * s])
    characteristic = _positive_roots([K0, 2 * K0 * s, K0 * s**2 - l - KR, -2 * l * s, -l * s**2])
    # K0 u² + K0 s u + KR = 0
    neutral = _positive_roots([K0, K0 * s, KR])
    for figure, roots in (
        (dynamics.critical_speed, critical),
        (dynamics.neutral_steer_speed, neutral),
    ):
        value = float(figure(kart))
        if roots:
            assert len(roots) == 1
            assert_allclose(value, roots[0], rtol=1e-12)
        else:
            assert math.isnan(value)
    u_ch = float(dynamics.characteristic_speed(kart))
    if K0 > 0:
        # the quartic has the one positive root that is the gain's maximum
        (expected,) = characteristic
        assert_allclose(u_ch, expected, rtol=1e-12)
    else:
        assert math.isnan(u_ch)


@pytest.mark.parametrize("name", sorted(VISCOUS))
def test_speed_of_a_radius_and_steer_with_a_viscous_coupling_is_exact(name: str) -> None:
    """D(u) = δ/q: K0 u³ + K0 s u² + (l + KR − δ/q) u + (l − δ/q) s = 0."""
    kart = VISCOUS[name]
    x = _mp(kart)
    s, K0, KR, l = x["s"], x["K0"], x["KR"], x["l"]  # noqa: E741
    radius = 25.0 * float(l)
    for share in (0.5, 0.99, 1.01, 1.2, 1.6):
        target = share * float(l + KR / 3)
        delta = target / radius
        Dt = mpmath.mpf(delta) * radius
        roots = _positive_roots([K0, K0 * s, l + KR - Dt, (l - Dt) * s])
        u_cr = float(dynamics.critical_speed(kart))
        roots = [u for u in roots if math.isnan(u_cr) or u < u_cr]
        found = [
            float(dynamics.turn(kart, radius=radius, steer_angle=delta, root=r).speed)
            for r in ("low", "high")
        ]
        found = [u for u in found if not math.isnan(u)]
        assert len(found) == len(roots), (share, found, roots)
        assert_allclose(found, roots, rtol=1e-12)


# ---- the limits: open and locked at either end ------------------------------------------


def _figures(kart: Kart) -> dict[str, float]:
    """Every figure of a kart at a few operating points, flattened."""
    found = {
        "critical_speed": dynamics.critical_speed(kart),
        "neutral_steer_speed": dynamics.neutral_steer_speed(kart),
        "characteristic_speed": dynamics.characteristic_speed(kart),
        "damping_ratio": dynamics.modes(kart, 20.0).damping_ratio,
        "yaw_rate_gain": dynamics.yaw_rate_gain(kart, 20.0),
    }
    for manoeuvre, point in (
        (Manoeuvre.CONSTANT_SPEED, {"speed": 20.0, "lateral_acceleration": 5.0}),
        (Manoeuvre.CONSTANT_RADIUS, {"radius": 40.0, "lateral_acceleration": 5.0}),
        (Manoeuvre.CONSTANT_STEER, {"steer_angle": 0.05, "lateral_acceleration": 5.0}),
    ):
        slopes = dynamics.line_slopes(kart, manoeuvre, **point)  # type: ignore[arg-type]
        for name, value in slopes._asdict().items():
            found[f"{name}, {manoeuvre.value}"] = value
    turn = dynamics.turn(kart, speed=20.0, radius=40.0)
    for name in COLUMNS:
        found[f"turn {name}"] = getattr(turn, name)
    return {name: float(value) for name, value in found.items()}


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
def test_a_viscous_coupling_tends_to_locked_and_to_open(vehicle: str) -> None:
    """The distance to the locked kart shrinks like 1/c, and c = 0 is the open differential."""
    base = VEHICLES[vehicle]
    locked = _figures(with_differential(base, "locked"))
    opened = _figures(with_differential(base, "open"))
    stiff = (1e4, 1e7, 1e10)
    near = {c: _figures(with_differential(base, "viscous", c=c)) for c in stiff}
    for name, value in locked.items():
        if math.isnan(value):
            assert all(math.isnan(f[name]) for f in near.values()), name
            continue
        scale = max(abs(value), abs(opened[name]), 1e-300)
        gaps = [abs(near[c][name] - value) / scale for c in stiff]
        assert gaps[2] < 1e-7, name
        if gaps[0] > 1e-9:  # measurably apart: then a thousandfold closer for each 1000 × c
            assert_allclose(gaps[1] / gaps[0], 1e-3, rtol=0.05, err_msg=name)
    weak = _figures(with_differential(base, "viscous", c=0.0))
    for name, value in opened.items():
        if math.isnan(value):
            assert math.isnan(weak[name]), name
        else:
            scale = max(abs(value), abs(locked[name]), 1e-300)
            assert abs(weak[name] - value) <= 1e-13 * scale, name


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
def test_a_clutch_with_a_huge_preload_is_locked(vehicle: str) -> None:
    base = VEHICLES[vehicle]
    locked = _figures(with_differential(base, "locked"))
    held = _figures(with_differential(base, "clutch", Tp=1e15))
    for name, value in locked.items():
        if math.isnan(value):
            assert math.isnan(held[name]), name
        else:
            assert_allclose(held[name], value, rtol=1e-12, atol=1e-15, err_msg=name)


def test_open_is_the_ordinary_vehicle_to_the_last_bit() -> None:
    for base in VEHICLES.values():
        opened, ordinary = _figures(with_differential(base, "open")), _figures(base.ordinary())
        assert opened.keys() == ordinary.keys()
        for name in opened:
            assert opened[name] == ordinary[name] or (
                math.isnan(opened[name]) and math.isnan(ordinary[name])
            ), name


# ---- identities as properties --------------------------------------------------------------


@st.composite
def differential_karts(draw: st.DrawFn) -> Kart:
    kind = draw(st.sampled_from(DIFFERENTIALS))
    kart = kart_from_keys(
        **draw(kart_keys()),
        differential=kind,
        rolling_radius=draw(st.floats(0.1, 0.35)),
        differential_viscous_coefficient=draw(st.floats(0.0, 2000.0)),
        differential_preload=draw(st.floats(0.0, 2000.0)),
    )
    return kart


operating = st.sampled_from(
    [
        ("speed", "radius"),
        ("speed", "steer_angle"),
        ("speed", "lateral_acceleration"),
        ("radius", "steer_angle"),
        ("radius", "lateral_acceleration"),
        ("steer_angle", "lateral_acceleration"),
    ]
)
VALUES = {
    "speed": st.floats(1.0, 60.0),
    "radius": st.one_of(st.floats(4.0, 2000.0), st.floats(-2000.0, -4.0)),
    "steer_angle": st.one_of(st.floats(0.001, 0.2), st.floats(-0.2, -0.001)),
    "lateral_acceleration": st.one_of(st.floats(0.05, 15.0), st.floats(-15.0, -0.05)),
}


@pytest.mark.slow
@given(differential_karts(), operating, st.data())
def test_every_steady_turn_balances_forces_moments_and_power(kart, names, data) -> None:
    point = {name: data.draw(VALUES[name], label=name) for name in names}
    turn = dynamics.turn(kart, **point)
    assume(bool(turn.exists))
    m_a_y = kart.m * turn.lateral_acceleration
    forces = (turn.front_lateral_force, turn.rear_lateral_force, m_a_y)
    force = max(abs(float(f)) for f in forces)
    assert_allclose(
        turn.front_lateral_force + turn.rear_lateral_force, m_a_y, rtol=1e-12, atol=1e-12 * force
    )
    moment = max(abs(kart.a * turn.front_lateral_force), abs(kart.b * turn.rear_lateral_force))
    assert (
        abs(
            kart.a * turn.front_lateral_force
            - kart.b * turn.rear_lateral_force
            + turn.locked_axle_moment
        )
        <= 1e-12 * moment
    )
    # traction power = lateral slip power of both axles + the axle's scrub
    lateral = turn.speed * (kart.C1 * turn.front_slip_angle**2 + kart.C2 * turn.rear_slip_angle**2)
    power = turn.tractive_force * turn.speed
    assert_allclose(
        power, lateral + turn.axle_scrub_power, rtol=1e-9, atol=1e-12 * force * float(turn.speed)
    )
    assert turn.axle_scrub_power >= 0 and turn.tractive_force >= -1e-12 * force
    # the inner rear tyre drives harder than the outer, by 2|Mz2|/t2
    assert_allclose(
        turn.inner_rear_longitudinal_force - turn.outer_rear_longitudinal_force,
        2 * np.abs(turn.locked_axle_moment) / float(kart.t2),
        rtol=1e-12,
        atol=1e-12 * force,
    )
    # reversing the turn flips every signed quantity
    mirrored = dynamics.turn(kart, **{n: v if n == "speed" else -v for n, v in point.items()})
    assert_allclose(mirrored.locked_axle_moment, -turn.locked_axle_moment, rtol=1e-12)
    assert_allclose(mirrored.speed, turn.speed, rtol=1e-12)


@pytest.mark.slow
@given(differential_karts(), st.sampled_from(list(Manoeuvre)), st.data())
def test_line_slopes_are_the_derivatives_of_the_steady_turns_along_the_line(
    kart, manoeuvre, data
) -> None:
    """K, dβ/da_y and dδ/da_y against central differences of :func:`dynamics.turn` along the line,
    and the intercept against the tangent through the point."""
    held = {
        "speed": data.draw(st.floats(3.0, 50.0)),
        "radius": data.draw(st.floats(8.0, 500.0)),
        "steer_angle": data.draw(st.floats(0.005, 0.12)),
    }[manoeuvre.held]
    a_y = data.draw(st.floats(0.5, 10.0))
    h = 1e-4 * a_y

    def at(acceleration: float) -> Any:
        return dynamics.turn(kart, **{manoeuvre.held: held, "lateral_acceleration": acceleration})

    middle, ahead, behind = at(a_y), at(a_y + h), at(a_y - h)
    assume(all(bool(t.exists) for t in (middle, ahead, behind)))
    # not across a clutch's kink
    assume(bool(ahead.slipping) == bool(behind.slipping))
    slopes = dynamics.line_slopes(
        kart, manoeuvre, **{manoeuvre.held: held, "lateral_acceleration": a_y}
    )

    def derivative(f: Any) -> Any:
        return (f(ahead) - f(behind)) / (2 * h)

    def difference(t: Any) -> Any:
        return t.front_slip_angle - t.rear_slip_angle

    scale = kart.m / kart.l * (kart.b / kart.C1 + kart.a / kart.C2)
    K = derivative(difference)
    assert_allclose(slopes.understeer_gradient, K, rtol=1e-5, atol=1e-6 * scale)
    assert_allclose(
        slopes.sideslip_gradient, derivative(lambda t: t.sideslip), rtol=1e-5, atol=1e-6 * scale
    )
    assert_allclose(
        slopes.steer_angle_gradient,
        derivative(lambda t: t.steer_angle),
        rtol=1e-5,
        atol=1e-6 * scale,
    )
    tangent = difference(middle) - slopes.understeer_gradient * a_y
    assert_allclose(slopes.intercept, tangent, rtol=1e-9, atol=1e-12)


def test_curved_lines_ask_for_their_operating_point() -> None:
    viscous = with_differential(OVERSTEER, "viscous")
    clutch = with_differential(OVERSTEER, "clutch")
    with pytest.raises(OperatingPointError) as raised:
        dynamics.understeer_gradient(viscous, Manoeuvre.CONSTANT_RADIUS)
    assert raised.value.needs == ("speed", "lateral_acceleration")
    with pytest.raises(OperatingPointError) as raised:
        dynamics.understeer_gradient(clutch, Manoeuvre.CONSTANT_SPEED, speed=15.0)
    assert raised.value.needs == ("lateral_acceleration", "radius")
    with pytest.raises(OperatingPointError):
        dynamics.locked_axle_coefficient(viscous)
    # what does not depend on the point is given without one
    assert dynamics.understeer_gradient(clutch, Manoeuvre.CONSTANT_RADIUS) == pytest.approx(
        dynamics.understeer_gradient_ordinary(clutch), rel=1e-15
    )
    assert dynamics.understeer_gradient(
        viscous, Manoeuvre.CONSTANT_SPEED, speed=15.0
    ) == pytest.approx(
        dynamics.understeer_gradient(
            dynamics.linearised(viscous, 15.0), Manoeuvre.CONSTANT_SPEED, speed=15.0
        ),
        rel=1e-14,
    )


def test_vectorised_equals_pointwise() -> None:
    kart = with_differential(OVERSTEER, "viscous")
    c = np.array([0.0, 1.0, 12.0, 1e5])
    karts = replace(kart, c=c)
    for figure in (
        dynamics.critical_speed,
        dynamics.neutral_steer_speed,
        dynamics.characteristic_speed,
    ):
        array = figure(karts)
        single = [float(figure(replace(kart, c=float(x)))) for x in c]
        assert_allclose(np.asarray(array), single, rtol=0, atol=0, equal_nan=True)
    speeds = np.array([5.0, 15.0, 30.0])
    for kind in DIFFERENTIALS:
        k = with_differential(FORMULA, kind)
        together = dynamics.turn(k, speed=speeds[:, None], radius=np.array([20.0, 200.0]))
        for i, u in enumerate(speeds):
            for j, R in enumerate((20.0, 200.0)):
                alone = dynamics.turn(k, speed=u, radius=R)
                for name in COLUMNS:
                    assert np.asarray(getattr(together, name))[i, j] == getattr(alone, name) or (
                        math.isnan(getattr(alone, name))
                    ), (kind, name)


PAIRS: tuple[dict[str, Any], ...] = (
    {"speed": 16.0, "radius": 30.0},
    {"speed": 16.0, "steer_angle": 0.1},
    {"speed": 16.0, "lateral_acceleration": 5.0},
    {"radius": 30.0, "steer_angle": 0.11},
    {"radius": 30.0, "lateral_acceleration": 5.0},
    {"steer_angle": 0.1, "lateral_acceleration": 5.0},
)


@pytest.mark.parametrize("kind", ["viscous", "clutch"])
def test_arrays_of_karts_equal_each_kart_alone(kind: str) -> None:
    """A kart of arrays (as montecarlo and sweep build) gives, element by element, what each
    kart gives alone: every core function that takes a differential."""
    from kartcli.dynamics import derivatives

    n = 5
    Cx2 = np.linspace(40e3, 120e3, n)
    R0 = np.linspace(0.25, 0.30, n)
    own = (
        {"c": np.array([0.0, 20.0, 100.0, 300.0, 1e4])}
        if kind == "viscous"
        else {"Tp": np.array([0.0, 50.0, 150.0, 400.0, 1e4])}
    )
    karts = replace(FORMULA, Cx2=Cx2, R0=R0, differential=kind, **own).validate()

    def alone(i: int) -> Kart:
        return replace(
            karts, Cx2=float(Cx2[i]), R0=float(R0[i]), **{k: float(v[i]) for k, v in own.items()}
        )

    def same(together: Any, single: Any, what: str) -> None:
        together = np.broadcast_to(np.asarray(together, dtype=float), (n,))
        for i in range(n):
            assert together[i] == float(single(i)) or (
                math.isnan(together[i]) and math.isnan(float(single(i)))
            ), (what, i)

    for figure in (
        dynamics.critical_speed,
        dynamics.neutral_steer_speed,
        dynamics.characteristic_speed,
    ):
        same(figure(karts), lambda i, f=figure: f(alone(i)), figure.__name__)
    same(dynamics.determinant(karts, 20.0), lambda i: dynamics.determinant(alone(i), 20.0), "det")
    for pair in PAIRS:
        together = dynamics.turn(karts, **pair)
        for column in COLUMNS:
            same(
                getattr(together, column),
                lambda i, c=column, p=pair: getattr(dynamics.turn(alone(i), **p), c),
                column,
            )
    for manoeuvre in Manoeuvre:
        point: dict[str, Any] = {
            manoeuvre.held: {"speed": 16.0, "radius": 30.0, "steer_angle": 0.1}[manoeuvre.held],
            "lateral_acceleration": 5.0,
        }
        slopes = dynamics.line_slopes(karts, manoeuvre, **point)
        for name in slopes._fields:
            same(
                getattr(slopes, name),
                lambda i, f=name, m=manoeuvre, p=point: getattr(
                    dynamics.line_slopes(alone(i), m, **p), f
                ),
                f"{name} {manoeuvre}",
            )
        same(
            dynamics.locked_axle_coefficient(karts, **point),
            lambda i, p=point: dynamics.locked_axle_coefficient(alone(i), **p),
            "KR",
        )
    found = derivatives.sensitivities(karts, 20.0, lateral_acceleration=3.0)
    each = [derivatives.sensitivities(alone(i), 20.0, lateral_acceleration=3.0) for i in range(n)]
    for name, partials in found.items():
        for parameter in derivatives.PARAMETERS:
            same(partials[parameter], lambda i, f=name, p=parameter: each[i][f][p], name)
