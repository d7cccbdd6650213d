"""Tyre grip from a log: the factor on λμy that makes the model's limit the log's envelope.

docs/commands/calibrate.md states the method; in short:

- the samples at or above a speed floor fall into speed bands ``[k w, (k+1) w)``;
  a band with enough samples is used, and its envelope is a quantile of |a_y|;
- one factor ``s`` multiplies λμy of both axles' tyres. For each used band,
  ``s_b`` is the factor at which the model's ``max_lateral_acceleration`` at the
  band's median speed equals the envelope (the limit grows with the factor, so a
  bracketed solve in :data:`FACTOR_RANGE`); ``s`` is the median of the ``s_b``,
  robust to the bands where the kart was not at its limit;
- its 95 % interval is a bootstrap over whole laps: resamples of the used laps
  drawn with replacement, each refitted by the same rule. The refits read the
  model's limit from a table over each band's speeds and the factor range,
  interpolated (:data:`TABLE_SPEEDS`, :data:`TABLE_FACTORS`); the fit itself solves
  the model exactly.

Front and rear grip cannot be told apart from lateral acceleration alone: the
one factor scales both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from kartcli.dynamics import nonlinear
from kartcli.dynamics.nonlinear import NonlinearKart
from kartcli.dynamics.roots import bracketed_root
from kartcli.errors import NotComputableError

if TYPE_CHECKING:
    from kartcli.inputs.logs import Lap, Log

__all__ = [
    "CALIBRATE_COLUMNS",
    "FACTOR_RANGE",
    "Band",
    "Calibration",
    "calibrate",
    "lambdas",
    "laps_text",
    "log_samples",
    "model_limit",
    "rows",
    "scaled",
]

#: The columns of ``kartcli calibrate``: a row per band, then the fit's.
CALIBRATE_COLUMNS = (
    "config",
    "part",
    "band_low",
    "band_high",
    "median_speed",
    "sample_count",
    "used",
    "envelope",
    "envelope_left",
    "envelope_right",
    "grip_factor",
    "grip_factor_low",
    "grip_factor_high",
    "limit_before",
    "limit_after",
    "residual_before",
    "residual_after",
    "share_above_limit",
    "note",
)

#: The factors on λμy the fit searches.
FACTOR_RANGE = (0.3, 3.0)
#: The bootstrap's table of the model's limit: speeds across each band, factors
#: (log-spaced) across the range.
TABLE_SPEEDS = 5
TABLE_FACTORS = 25
#: The factor is solved to this (absolute); the limit itself is good to about 1e-6.
FACTOR_TOLERANCE = 1e-6
#: The speed resolution of the share of samples above the calibrated limit, m/s (1 km/h).
SHARE_RESOLUTION = 1 / 3.6


def scaled(kart: NonlinearKart, factor: Any) -> NonlinearKart:
    """The kart with λμy of both tyres multiplied by ``factor`` (float or array)."""
    return replace(
        kart,
        front=replace(kart.front, lambda_muy=np.multiply(kart.front.lambda_muy, factor)),
        rear=replace(kart.rear, lambda_muy=np.multiply(kart.rear.lambda_muy, factor)),
    )


@dataclass(frozen=True)
class Band:
    """One speed band of the log, SI (m/s, m/s²); NaN where a value does not exist."""

    low: float
    high: float
    samples: int
    used: bool
    why_not: str  #: why a band is not used ("" when used)
    median_speed: float
    envelope: float  #: the quantile of |a_y| over both turn directions
    envelope_left: float  #: of a_y over the left turns (a_y > 0)
    envelope_right: float  #: of −a_y over the right turns
    factor: float  #: s_b
    limit_before: float  #: the model's limit at the median speed, as given
    limit_after: float  #: calibrated
    residual_before: float  #: envelope − limit_before
    residual_after: float


@dataclass(frozen=True)
class Calibration:
    """The fit: the factor, its interval, the bands, and how well the model fits."""

    factor: float
    interval: tuple[float, float] | None
    interval_note: str  #: why there is no interval ("" when there is one)
    bands: list[Band]
    laps: list[int]  #: the laps whose samples were used
    rms_before: float  #: of the used bands' residuals, m/s²
    rms_after: float
    share_above: float  #: of the used bands' samples above the calibrated limit at their speed
    resamples: int
    seed: int


def model_limit(kart: NonlinearKart, speed: Any, factor: Any) -> npt.NDArray[np.float64]:
    """The model's ``max_lateral_acceleration`` at each (speed, factor), m/s² (NaN where
    there is no limit: the kart tips, or the solve stalled)."""
    result = nonlinear.limit(scaled(kart, factor), speed)
    value = np.where(result.status == nonlinear.Status.OK, result.max_lateral_acceleration, np.nan)
    return np.asarray(value, dtype=float)


class _Bands:
    """The bands of a set of samples: edges, counts, medians and envelopes."""

    def __init__(
        self, speed: npt.NDArray[np.float64], a_y: npt.NDArray[np.float64], width: float,
        quantile: float, min_samples: int,
    ) -> None:  # fmt: skip
        index = np.floor(speed / width).astype(np.int64)
        self.keys, inverse, self.counts = np.unique(index, return_inverse=True, return_counts=True)
        order = np.argsort(inverse, kind="stable")
        splits = np.cumsum(self.counts)[:-1]
        self.speeds = np.split(speed[order], splits)
        self.a_y = np.split(a_y[order], splits)
        self.median = np.array([np.median(s) for s in self.speeds])
        self.envelope = np.array([np.quantile(np.abs(a), quantile) for a in self.a_y])
        self.used = self.counts >= min_samples


def calibrate(
    kart: NonlinearKart,
    speed: npt.ArrayLike,
    lateral_acceleration: npt.ArrayLike,
    lap: npt.ArrayLike,
    *,
    min_speed: float = 20 / 3.6,
    band_width: float = 10 / 3.6,
    min_samples: int = 100,
    quantile: float = 0.99,
    resamples: int = 200,
    seed: int = 0,
) -> Calibration:
    """Fit one factor on λμy of both tyres to a log's lateral-acceleration envelope.

    Parameters
    ----------
    kart : NonlinearKart
        The kart as given (its λμy the starting values).
    speed, lateral_acceleration : array_like
        The log's samples, m/s and m/s² (left turns positive), not smoothed.
    lap : array_like of int
        Each sample's lap number (the laps the user chose).
    min_speed : float
        Samples below it are left out, m/s.
    band_width : float
        The width of the speed bands, m/s.
    min_samples : int
        A band with fewer samples is not used.
    quantile : float
        The quantile of |a_y| that is a band's envelope (numpy's default method).
    resamples : int
        Bootstrap resamples of the laps; 0 for no interval.
    seed : int
        Of the bootstrap's generator.

    Raises
    ------
    NotComputableError
        Fewer than two used bands (saying which bands there were and why each
        was left out), or no used band with a factor in :data:`FACTOR_RANGE`.
    """
    u = np.asarray(speed, dtype=float)
    a_y = np.asarray(lateral_acceleration, dtype=float)
    laps = np.asarray(lap, dtype=np.int64)
    keep = np.isfinite(u) & np.isfinite(a_y) & (u >= min_speed)
    u, a_y, laps = u[keep], a_y[keep], laps[keep]
    if u.size == 0:
        raise NotComputableError(
            f"no samples at or above the speed floor of {min_speed * 3.6:g} km/h"
        )
    bands = _Bands(u, a_y, band_width, quantile, min_samples)
    used = np.flatnonzero(bands.used)
    if used.size < 2:
        found = "; ".join(
            f"{k * band_width * 3.6:g}-{(k + 1) * band_width * 3.6:g} km/h: {c} samples"
            + ("" if c >= min_samples else f", fewer than {min_samples}")
            for k, c in zip(bands.keys, bands.counts, strict=True)
        )
        raise NotComputableError(
            f"the fit needs at least two speed bands with {min_samples} samples or more; "
            f"found {used.size} ({found})"
        )
    factors = _band_factors(kart, bands.median[used], bands.envelope[used])
    solved = np.isfinite(factors)
    if not solved.any():
        low, high = FACTOR_RANGE
        reach = model_limit(kart, bands.median[used], high)
        worst = int(np.argmax(bands.envelope[used] - reach))
        raise NotComputableError(
            f"no speed band's envelope is within the model's reach for a factor on lambda_muy "
            f"from {low:g} to {high:g}: at {bands.median[used][worst] * 3.6:.1f} km/h the "
            f"envelope is {bands.envelope[used][worst] / 9.80665:.3g} g and the model reaches "
            f"{reach[worst] / 9.80665:.3g} g at factor {high:g}; is the lateral acceleration in "
            f"the unit its column says?"
        )
    factor = float(np.median(factors[solved]))

    # the model before and after at each band's median speed, and each sample's speed
    medians = bands.median
    before = model_limit(kart, medians, 1.0)
    after = model_limit(kart, medians, factor)
    s_b = np.full(bands.keys.size, np.nan)
    s_b[used] = factors
    residual_before = bands.envelope - before
    residual_after = bands.envelope - after
    fitted = used[solved]
    rms_before = float(np.sqrt(np.mean(residual_before[fitted] ** 2)))
    rms_after = float(np.sqrt(np.mean(residual_after[fitted] ** 2)))
    share = _share_above(kart, factor, bands, fitted)

    interval, note = _interval(
        kart, u, a_y, laps, bands, band_width, quantile, min_samples, resamples, seed, factor
    )
    rows = []
    for i, key in enumerate(bands.keys):
        a = bands.a_y[i]
        left, right = a[a > 0], -a[a < 0]
        why = ""
        if not bands.used[i]:
            why = f"{bands.counts[i]} samples, fewer than {min_samples}"
        elif not math.isfinite(s_b[i]):
            why = f"out of reach of factors {FACTOR_RANGE[0]:g} to {FACTOR_RANGE[1]:g}"
        rows.append(
            Band(
                low=float(key * band_width),
                high=float((key + 1) * band_width),
                samples=int(bands.counts[i]),
                used=not why,
                why_not=why,
                median_speed=float(medians[i]),
                envelope=float(bands.envelope[i]),
                envelope_left=float(np.quantile(left, quantile)) if left.size else math.nan,
                envelope_right=float(np.quantile(right, quantile)) if right.size else math.nan,
                factor=float(s_b[i]),
                limit_before=float(before[i]),
                limit_after=float(after[i]),
                residual_before=float(residual_before[i]),
                residual_after=float(residual_after[i]),
            )
        )
    return Calibration(
        factor=factor,
        interval=interval,
        interval_note=note,
        bands=rows,
        laps=sorted({int(x) for x in laps}),
        rms_before=rms_before,
        rms_after=rms_after,
        share_above=share,
        resamples=resamples,
        seed=seed,
    )


def _band_factors(
    kart: NonlinearKart, speed: npt.NDArray[np.float64], envelope: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """Each band's ``s_b`` (NaN where no factor in range reaches its envelope)."""
    low, high = FACTOR_RANGE
    step = 1e-3  # relative, for the slope: well above the limit's own ~1e-6

    def f(s: npt.NDArray[np.float64]) -> tuple[Any, Any]:
        both = model_limit(
            kart, np.concatenate([speed, speed]), np.concatenate([s, s * (1 + step)])
        )
        value, moved = both[: s.size], both[s.size :]
        return value - envelope, (moved - value) / (s * step)

    return bracketed_root(
        f, np.full(speed.size, low), np.full(speed.size, high), tolerance=FACTOR_TOLERANCE
    )


def _share_above(kart: NonlinearKart, factor: float, bands: _Bands, fitted: Any) -> float:
    """The share of the fitted bands' samples whose |a_y| exceeds the calibrated limit at
    their own speed, to :data:`SHARE_RESOLUTION`."""
    speeds = np.concatenate([bands.speeds[i] for i in fitted])
    a_y = np.concatenate([bands.a_y[i] for i in fitted])
    grid = np.round(speeds / SHARE_RESOLUTION)
    levels, where = np.unique(grid, return_inverse=True)
    limits = model_limit(kart, levels * SHARE_RESOLUTION, factor)
    return float(np.mean(np.abs(a_y) > limits[np.reshape(where, -1)]))


def _interval(
    kart: NonlinearKart,
    u: npt.NDArray[np.float64],
    a_y: npt.NDArray[np.float64],
    laps: npt.NDArray[np.int64],
    bands: _Bands,
    width: float,
    quantile: float,
    min_samples: int,
    resamples: int,
    seed: int,
    factor: float,
) -> tuple[tuple[float, float] | None, str]:
    """The bootstrap's 2.5 and 97.5 percentiles of the refitted factor, or why there are none.

    The refits read the tabulated limit; each is shifted by ``factor`` (the exact fit) less
    the table's fit of all the samples, so that the table's interpolation error (about
    1e-5 of the factor) does not leave the fit outside an interval as narrow as that.
    """
    used_keys = bands.keys[bands.used]
    in_used = np.isin(np.floor(u / width).astype(np.int64), used_keys)
    lap_numbers = np.unique(laps[in_used])
    if resamples <= 0:
        return None, "no bootstrap asked for (--bootstrap 0)"
    if lap_numbers.size < 3:
        return (
            None,
            f"a bootstrap over laps needs at least 3 laps; the samples have {lap_numbers.size}",
        )
    # the table of the model's limit: each band's speeds by the factors
    factors = np.geomspace(*FACTOR_RANGE, TABLE_FACTORS)
    speeds = np.concatenate(
        [np.linspace(k * width, (k + 1) * width, TABLE_SPEEDS) for k in used_keys]
    )
    table = model_limit(kart, np.repeat(speeds, factors.size), np.tile(factors, speeds.size))
    table = table.reshape(used_keys.size, TABLE_SPEEDS, factors.size)

    rng = np.random.default_rng(seed)
    per_lap = [np.flatnonzero(laps == n) for n in lap_numbers]

    def refit(index: npt.NDArray[np.int64]) -> float | None:
        resample = _Bands(u[index], a_y[index], width, quantile, min_samples)
        s_b = []
        for key, median, envelope, ok in zip(
            resample.keys, resample.median, resample.envelope, resample.used, strict=True
        ):
            where = np.flatnonzero(used_keys == key)
            if not ok or where.size == 0:
                continue
            b = int(where[0])
            band_speeds = speeds[b * TABLE_SPEEDS : (b + 1) * TABLE_SPEEDS]
            at_speed = np.array(
                [np.interp(median, band_speeds, table[b, :, j]) for j in range(factors.size)]
            )
            if np.all(np.isfinite(at_speed)) and at_speed[0] <= envelope <= at_speed[-1]:
                s_b.append(float(np.interp(envelope, at_speed, factors)))
        return float(np.median(s_b)) if s_b else None

    whole = refit(np.arange(u.size))
    shift = factor - whole if whole is not None else 0.0
    refits = []
    for _ in range(resamples):
        drawn = rng.integers(0, lap_numbers.size, lap_numbers.size)
        found = refit(np.concatenate([per_lap[d] for d in drawn]))
        if found is not None:
            refits.append(found + shift)
    if len(refits) < resamples // 2:
        return None, f"only {len(refits)} of {resamples} resamples could be refitted"
    low, high = np.percentile(refits, [2.5, 97.5])
    return (float(low), float(high)), ""


def lambdas(kart: NonlinearKart, factor: float) -> dict[str, float]:
    """λμy of each tyre block (``front_tyre``, ``rear_tyre``) times ``factor``, as
    :func:`scaled` computes them: what a calibrated kart file holds."""
    from kartcli.inputs.tyre_keys import BLOCKS

    tyres = (kart.front, kart.rear)
    return {
        block: float(np.multiply(tyre.lambda_muy, factor))
        for block, tyre in zip(BLOCKS, tyres, strict=True)
    }


def log_samples(
    log: Log, laps: list[Lap]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """The raw (not smoothed) speed (m/s) and a_y (m/s²) of the samples of ``laps``, with
    each sample's lap number."""
    picks = [log.samples(each) for each in laps]
    index = np.concatenate([np.arange(p.start, p.stop) for p in picks])
    lap = np.concatenate(
        [np.full(p.stop - p.start, each.number) for p, each in zip(picks, laps, strict=True)]
    )
    return log.data["speed"][index], log.data["lateral_acceleration"][index], lap


def laps_text(laps: list[int]) -> str:
    """``1-3, 5, 7-15``: lap numbers with their runs as ranges."""
    runs: list[list[int]] = []
    for n in sorted(laps):
        if runs and n == runs[-1][-1] + 1:
            runs[-1].append(n)
        else:
            runs.append([n])
    return ", ".join(f"{r[0]}-{r[-1]}" if len(r) > 2 else ", ".join(map(str, r)) for r in runs)


def rows(label: str, fit: Calibration, source: str) -> Any:
    """The rows of ``kartcli calibrate``: one per band, then the fit's (SI, the columns of
    :data:`CALIBRATE_COLUMNS`), as a :class:`~kartcli.analysis.result.Result`; ``source``
    (the log as the user named it) goes in its notes."""
    from kartcli.analysis.result import Result, Value, clean

    found: list[dict[str, Value]] = []
    for band in fit.bands:
        found.append(
            {
                "config": label,
                "part": "band",
                "band_low": clean(band.low),
                "band_high": clean(band.high),
                "median_speed": clean(band.median_speed),
                "sample_count": band.samples,
                "used": band.used,
                "envelope": clean(band.envelope),
                "envelope_left": clean(band.envelope_left),
                "envelope_right": clean(band.envelope_right),
                "grip_factor": clean(band.factor),
                "grip_factor_low": None,
                "grip_factor_high": None,
                "limit_before": clean(band.limit_before),
                "limit_after": clean(band.limit_after),
                "residual_before": clean(band.residual_before),
                "residual_after": clean(band.residual_after),
                "share_above_limit": None,
                "note": band.why_not or None,
            }
        )
    used = [band for band in fit.bands if band.used]
    low, high = fit.interval if fit.interval is not None else (None, None)
    found.append(
        {
            "config": label,
            "part": "fit",
            "band_low": None,
            "band_high": None,
            "median_speed": None,
            "sample_count": sum(band.samples for band in used),
            "used": None,
            "envelope": None,
            "envelope_left": None,
            "envelope_right": None,
            "grip_factor": clean(fit.factor),
            "grip_factor_low": clean(low),
            "grip_factor_high": clean(high),
            "limit_before": None,
            "limit_after": None,
            "residual_before": clean(fit.rms_before),
            "residual_after": clean(fit.rms_after),
            "share_above_limit": clean(fit.share_above),
            "note": f"median of {len(used)} s_b"
            + (f"; no interval: {fit.interval_note}" if fit.interval is None else ""),
        }
    )
    interval = (
        f"95 % interval {low:.4g} to {high:.4g} (bootstrap: {fit.resamples} resamples of the "
        f"laps, seed {fit.seed})"
        if low is not None and high is not None
        else f"no interval: {fit.interval_note}"
    )
    notes = [
        f"{source}: laps {laps_text(fit.laps)}; λμy of both tyres × {fit.factor:.4g}, {interval}.",
        "Front and rear grip cannot be told apart from lateral acceleration alone: one factor "
        "scales both (a steering channel would tell them apart).",
    ]
    return Result("Tyre grip calibrated from a log", CALIBRATE_COLUMNS, found, notes=notes)
