"""kartcli.analysis.target: polynomial roots, and every root found for targets with a known root."""

from __future__ import annotations

import contextlib
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from kartcli.analysis import target
from kartcli.analysis.figure_points import figure_at
from kartcli.analysis.target import real_roots
from kartcli.errors import NotComputableError
from kartcli.inputs.karts import KEYS, from_mapping
from kartcli.manoeuvre import Manoeuvre


@pytest.mark.parametrize(
    ("coefficients", "roots"),
    [
        ([-2.0, 1.0], [2.0]),
        ([6.0, -5.0, 1.0], [2.0, 3.0]),  # (x − 2)(x − 3)
        ([1e-20, 1.0, 1.0], [-1.0, -1e-20]),  # a tiny root without cancellation
        ([1.0, -2.0, 1.0], [1.0]),  # a double root, once
        ([1.0, 0.0, 1.0], []),  # complex only
        ([-6.0, 11.0, -6.0, 1.0], [1.0, 2.0, 3.0]),
        ([0.0, 0.0, 1.0, -2.0, 1.0], [0.0, 1.0]),  # x² (x − 1)²: doubles by eigenvalues
        ([5.0], []),
    ],
)
def test_real_roots(coefficients: list[float], roots: list[float]) -> None:
    found = real_roots(np.array(coefficients))
    distinct = sorted({round(x, 6) for x in found})
    assert distinct == pytest.approx(roots, rel=1e-6, abs=1e-12)
    if coefficients == [1e-20, 1.0, 1.0]:
        assert min(found, key=abs) == pytest.approx(-1e-20, rel=1e-12)


FIGURES_AT = [
    ("understeer_gradient", Manoeuvre.CONSTANT_SPEED),
    ("understeer_gradient", Manoeuvre.CONSTANT_RADIUS),
    ("understeer_gradient", Manoeuvre.CONSTANT_STEER),
    ("neutral_steer_speed", Manoeuvre.CONSTANT_SPEED),
    ("critical_speed", Manoeuvre.CONSTANT_SPEED),
    ("characteristic_speed", Manoeuvre.CONSTANT_SPEED),
    ("damping_ratio", Manoeuvre.CONSTANT_SPEED),
    ("natural_frequency", Manoeuvre.CONSTANT_SPEED),
    ("yaw_rate_gain", Manoeuvre.CONSTANT_SPEED),
    ("locked_axle_coefficient", Manoeuvre.CONSTANT_SPEED),
]
# a differential's own keys and the steering ratio change no figure of these locked karts
ADJUSTABLE = [
    k
    for k, s in KEYS.items()
    if s.dimension is not None and s.linear and not s.required_for and k != "steering_ratio"
]


@pytest.mark.slow
@settings(max_examples=150, deadline=None)
@given(
    st.sampled_from(FIGURES_AT),
    st.sampled_from(ADJUSTABLE),
    st.floats(0.05, 0.95),
    st.sampled_from(["rear_weight_fraction", "cg_to_rear_axle"]),
    st.floats(0.55, 0.68),
    st.floats(25000.0, 40000.0),
    st.booleans(),
)
def test_a_value_known_to_give_the_target_is_among_the_roots(
    figure: tuple[str, Manoeuvre],
    key: str,
    where: float,
    placement: str,
    split: float,
    front: float,
    bracketing: bool,
) -> None:
    """The target is the figure at a chosen value p* of the key; whatever else is found,
    p* must be, and every root must give the target to 1e-10 (by the closed form, or the
    bracketing search when it is not offered one)."""
    from unittest import mock

    offered = mock.patch.object(target, "rational_form", lambda *_args: None)
    with offered if bracketing else contextlib.nullcontext():
        check_known_root(figure, key, where, placement, split, front)


def check_known_root(
    figure: tuple[str, Manoeuvre],
    key: str,
    where: float,
    placement: str,
    split: float,
    front: float,
) -> None:
    geometry = {"rear_weight_fraction": split, "cg_to_rear_axle": (1 - split) * 1.045}
    config = from_mapping(
        {
            "mass": 165.0,
            "yaw_inertia": 25.0,
            "wheelbase": 1.045,
            placement: geometry[placement],
            "rear_track": 1.2,
            "front_cornering_stiffness": front,
            "rear_cornering_stiffness": 34000.0,
            "rear_slip_stiffness": 24000.0,
        },
        "kart",
        "kart",
    )
    name, manoeuvre = figure
    at = figure_at(name, manoeuvre, {"speed": 20.0}, "--figure")
    setup = target.Setup(config, [key])
    low, high = target.default_range(setup, key, [key])
    if low > 0 and high / low > 10:
        chosen = low * (high / low) ** where
    else:
        chosen = low + where * (high - low)
    value = float(setup.figure(at, {key: np.array([chosen])})[0])
    assume(math.isfinite(value) and value != 0)
    unknown = target.Unknown(key, setup.current(key), low, high)
    try:
        answer = target.solve_one(setup, target.Goal(at, value), unknown)
    except NotComputableError as error:
        # only a figure that does not depend on the key may have no root
        assert "does not depend on" in str(error)
        return
    roots = [s.values[0] for s in answer.solutions]
    for solution in answer.solutions:
        assert abs(solution.achieved[0] - value) <= 1e-10 * abs(value)
    nearest = min(roots, key=lambda r: abs(r - chosen))
    # p* itself, or a point where the figure is as flat as rounding (a double root)
    slope_scale = (high - low) * 1e-7
    assert abs(nearest - chosen) <= max(1e-7 * abs(chosen), slope_scale), (roots, chosen)


def test_a_flat_figure_away_from_its_target_gives_no_candidate_roots() -> None:
    scan = np.linspace(1.0, 100.0, 4097)
    flat = target._bracketed(lambda p: np.zeros_like(p), scan, target=0.05, scale=0.05)
    assert flat == ([], [])
    # one that only touches its target, at 50, is found there
    touching, flats = target._bracketed(
        lambda p: 0.05 - (p - 50.0) ** 2, scan, target=0.05, scale=0.05
    )
    assert len(touching) == 1 and touching[0] == pytest.approx(50.0, abs=1e-6) and flats == []


def test_a_figure_that_stays_at_its_target_gives_the_ends_of_that_stretch() -> None:
    scan = np.linspace(1.0, 100.0, 4097)

    def figure(p: np.ndarray) -> np.ndarray:  # 0 from 20 to 70, as an overshoot that stays 0
        return np.where(p < 20.0, 20.0 - p, np.where(p > 70.0, p - 70.0, 0.0))

    candidates, flats = target._bracketed(figure, scan, target=0.0, scale=1.0)
    assert (candidates, flats) == ([20.0, 70.0], [(20.0, 70.0)])
