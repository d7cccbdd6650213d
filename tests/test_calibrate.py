"""Calibrating λμy from a log's envelope (kartcli.analysis.calibrate), on synthetic logs of a
known kart whose λμy is scaled by a known factor, each band's envelope at that kart's
limit by construction."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from kartcli.analysis.calibrate import Calibration, calibrate, scaled
from kartcli.dynamics.nonlinear import limit
from kartcli.errors import NotComputableError
from tests.test_nonlinear import LOT

TRUE_FACTOR = 1.15
MEDIANS = np.array([25.0, 35.0, 45.0, 55.0, 65.0]) / 3.6


def synthetic_log(
    factor: float, medians: np.ndarray = MEDIANS, per_band: int = 400, laps: int = 8, seed: int = 1
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Samples whose band medians are ``medians`` and whose 99 % quantile of |a_y| is the
    limit of LOT with λμy × factor at that median: 10 % of each band's samples at the
    limit, the rest below it, speeds symmetric about the median within the band.
    Synthetic (kartcli's own model), not measured."""
    rng = np.random.default_rng(seed)
    limits = limit(scaled(LOT, factor), medians).max_lateral_acceleration
    speed, a_y, lap = [], [], []
    for median, top in zip(medians, limits, strict=True):
        spread = rng.uniform(0.0, 1.0 / 3.6, per_band // 2)
        speed.append(np.concatenate([median - spread, median + spread]))
        share = np.concatenate(
            [np.ones(per_band // 10), rng.uniform(0, 0.99, per_band - per_band // 10)]
        )
        a_y.append(top * share * rng.choice([-1.0, 1.0], per_band))
        lap.append(rng.integers(1, laps + 1, per_band))
    return np.concatenate(speed), np.concatenate(a_y), np.concatenate(lap), limits


@pytest.fixture(scope="module")
def fitted() -> tuple[Calibration, np.ndarray]:
    speed, a_y, lap, limits = synthetic_log(TRUE_FACTOR)
    return calibrate(LOT, speed, a_y, lap, resamples=40, seed=3), limits


@pytest.mark.slow
def test_the_factor_is_recovered(fitted: tuple[Calibration, np.ndarray]) -> None:
    result, _ = fitted
    assert abs(result.factor / TRUE_FACTOR - 1) < 0.02
    assert_allclose(result.factor, TRUE_FACTOR, rtol=1e-5)
    assert result.interval is not None
    low, high = result.interval
    assert low <= result.factor <= high
    assert low <= TRUE_FACTOR * (1 + 1e-5) and high >= TRUE_FACTOR * (1 - 1e-5)


@pytest.mark.slow
def test_each_band_is_fitted_and_the_after_values_are_the_calibrated_limit(
    fitted: tuple[Calibration, np.ndarray],
) -> None:
    result, limits = fitted
    used = [band for band in result.bands if band.used]
    assert len(used) == MEDIANS.size
    assert_allclose([b.median_speed for b in used], MEDIANS, rtol=1e-12)
    assert_allclose([b.envelope for b in used], limits, rtol=1e-12)
    assert_allclose([b.factor for b in used], TRUE_FACTOR, rtol=1e-5)
    again = limit(scaled(LOT, result.factor), MEDIANS).max_lateral_acceleration
    assert_allclose([b.limit_after for b in used], again, rtol=0)
    before = limit(LOT, MEDIANS).max_lateral_acceleration
    assert_allclose([b.limit_before for b in used], before, rtol=0)
    assert result.rms_after < 1e-3 < result.rms_before
    # edges at multiples of the 10 km/h width, half-open
    assert [round(b.low * 3.6, 9) for b in used] == [20.0, 30.0, 40.0, 50.0, 60.0]


def test_lambda_muy_one_is_the_kart_as_given() -> None:
    one = limit(scaled(LOT, 1.0), MEDIANS)
    assert_allclose(
        one.max_lateral_acceleration, limit(LOT, MEDIANS).max_lateral_acceleration, rtol=0
    )


def test_fewer_than_two_bands_says_which_bands_there_were() -> None:
    speed, a_y, lap, _ = synthetic_log(1.0, medians=MEDIANS[:1])
    with pytest.raises(NotComputableError, match=r"found 1 \(20-30 km/h: 400 samples\)"):
        calibrate(LOT, speed, a_y, lap)


def test_a_band_with_few_samples_is_not_used() -> None:
    speed, a_y, lap, _ = synthetic_log(1.0, medians=MEDIANS[:1])
    few = np.full(5, 45 / 3.6)
    with pytest.raises(
        NotComputableError,
        match=r"found 1 \(20-30 km/h: 400 samples; 40-50 km/h: 5 samples, fewer than 100\)",
    ):
        calibrate(LOT, np.r_[speed, few], np.r_[a_y, 0 * few], np.r_[lap, np.ones(5, int)])


def test_an_envelope_out_of_reach_names_the_bound() -> None:
    """m/s² labelled g: every envelope 9.8 times too large."""
    speed, a_y, lap, _ = synthetic_log(1.0)
    with pytest.raises(NotComputableError, match=r"from 0\.3 to 3.*unit its column says"):
        calibrate(LOT, speed, a_y * 9.80665, lap, resamples=0)


def test_fewer_than_three_laps_give_no_interval() -> None:
    speed, a_y, lap, _ = synthetic_log(1.0, medians=MEDIANS[:2], laps=2)
    result = calibrate(LOT, speed, a_y, lap)
    assert result.interval is None and "at least 3 laps" in result.interval_note
    assert math.isfinite(result.factor)


def test_slow_samples_are_left_out() -> None:
    speed, a_y, lap, _ = synthetic_log(1.0, medians=MEDIANS[:3])
    result = calibrate(replace(LOT), speed, a_y, lap, min_speed=30 / 3.6, resamples=0)
    assert [round(b.low * 3.6) for b in result.bands] == [30, 40]
