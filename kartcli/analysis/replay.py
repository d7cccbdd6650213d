"""A logged lap replayed through a setup: every sample as a steady turn, and what it costs.

Each sample of a lap is taken as the steady turn (docs/model.md, "The steady turn
in full") at the logged speed u and the path curvature ``κ = r / u``, r the
logged yaw rate, both smoothed first by a centred moving average of
``smooth`` seconds (zero phase: a symmetric window shifts nothing in time). The
turn is :func:`kartcli.dynamics.turn` at ``speed=u, radius=1/κ``, the same call
``kartcli turn --speed U --radius R`` makes, so a replayed sample equals that
turn exactly. Samples slower than :data:`SPEED_FLOOR`, and those with no steady
turn that can be held (at or above a critical speed), are skipped and counted.

The integrals are sums over the samples, each standing for one sampling
interval ``dt`` (a log's samples are evenly spaced; kartcli.inputs.logs checks it):
``rear_scrub_energy = Σ P dt`` with P the axle's scrub power ``−Mz2 r``, and
``cornering_drag_energy = Σ Fx2 u dt`` over the corners, the samples with
``|a_y| ≥`` :data:`CORNER_LATERAL_ACCELERATION`.

The nonlinear steady state (docs/model.md, "Nonlinear steady state";
:func:`nonlinear_replay`, for a :class:`kartcli.dynamics.nonlinear.NonlinearKart`)
places each sample the same way, by :func:`kartcli.dynamics.nonlinear.steady_turn` at
``speed=u, radius=1/κ`` as ``kartcli turn --model nonlinear`` does; a sample beyond the
kart's own grip limit at its speed, or tipping, has no values and is counted
(:func:`nonlinear_lap_figures`: the shares of a lap beyond the limit and with the inner
rear wheel lifted, and the energy the rear tyres' slips dissipate).

The understeer measured from a steering channel (:func:`measured_understeer`) is
``δ − l κ`` against the logged a_y, fitted over the quasi-steady samples per
speed band, with a 95 % confidence interval.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from kartcli import dynamics
from kartcli.analysis.validity import (
    MAX_LATERAL_ACCELERATION,
    MAX_SLIP_ANGLE,
    MAX_STEER_ANGLE,
)
from kartcli.inputs.units import KMH, STANDARD_GRAVITY

if TYPE_CHECKING:
    import numpy.typing as npt

    from kartcli.dynamics.nonlinear import Equilibrium, NonlinearKart
    from kartcli.inputs.logs import Lap, Log

    Array = npt.NDArray[np.float64]

#: The smoothing of speed and yaw rate unless said otherwise: a centred moving average, s.
DEFAULT_SMOOTH = 0.3
#: Samples slower than this are skipped (no curvature to speak of at a standstill), m/s.
SPEED_FLOOR = 3.0
#: A sample is in a corner from this lateral acceleration, m/s² (0.1 g).
CORNER_LATERAL_ACCELERATION = 0.1 * STANDARD_GRAVITY

#: The per-lap figures, in the order they are given (the registry's names where they are).
LAP_FIGURES = (
    "lap_time",
    "distance",
    "rear_scrub_energy",
    "mean_scrub_power",
    "peak_scrub_power",
    "cornering_drag_energy",
    "peak_steer_angle",
    "beyond_linear_share",
    "skipped_share",
)

#: The columns of a replayed sample, SI.
SAMPLE_COLUMNS = (
    "lap",
    "time",
    "distance",
    "speed",
    "curvature",
    "radius",
    "logged_lateral_acceleration",
    "lateral_acceleration",
    "steer_angle",
    "front_slip_angle",
    "rear_slip_angle",
    "locked_axle_moment",
    "tractive_force",
    "axle_scrub_power",
)


def smoothed(values: Array, samples: int) -> Array:
    """A centred moving average over ``samples`` (odd) samples; at the ends, over those there
    are. Symmetric, so of zero phase."""
    if samples <= 1:
        return values
    kernel = np.ones(samples)
    total = np.convolve(values, kernel, mode="same")
    count = np.convolve(np.ones_like(values), kernel, mode="same")
    return np.asarray(total / count)


def window(smooth: float, interval: float) -> int:
    """The odd number of samples nearest ``smooth`` seconds at ``interval`` s (1: none)."""
    n = round(smooth / interval)
    return max(1, n + 1 - n % 2) if n > 1 else 1


class Path(NamedTuple):
    """The samples of the laps replayed: where, how fast, how curved (SI)."""

    lap: npt.NDArray[np.int64]  #: lap number of each sample
    position: npt.NDArray[np.intp]  #: each sample's index in the log
    time: Array  #: s, from the log
    distance: Array  #: m, along each lap from its start
    speed: Array  #: u, m/s, smoothed
    curvature: Array  #: κ = r / u, 1/m, smoothed
    radius: Array  #: 1 / κ, m, the radius the turn is placed by
    logged_lateral_acceleration: Array  #: m/s², as logged
    steering: Array | None  #: steering-wheel angle, rad, as logged (None: no channel)
    used: npt.NDArray[np.bool_]  #: at or above the speed floor
    interval: float  #: dt, s
    laps: tuple[Lap, ...]
    window: int  #: samples of the moving average (1: not smoothed)


def path(log: Log, laps: Sequence[Lap], smooth: float = DEFAULT_SMOOTH) -> Path:
    """The replayed samples of ``laps``: speed and yaw rate smoothed over the whole log
    (so a lap's ends are smoothed like its middle), then cut into the laps."""
    dt = log.interval
    n = window(smooth, dt)
    u_all = smoothed(log.data["speed"], n)
    r_all = smoothed(log.data["yaw_rate"], n)
    pieces = [log.samples(lap) for lap in laps]
    index = np.concatenate([np.arange(s.start, s.stop) for s in pieces])
    lap = np.concatenate(
        [np.full(s.stop - s.start, lap.number) for s, lap in zip(pieces, laps, strict=True)]
    )
    u, r = u_all[index], r_all[index]
    used = u >= SPEED_FLOOR
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = np.where(used, r / u, np.nan)
        radius = 1 / kappa
    distance = np.concatenate([np.cumsum(u_all[s]) * dt - u_all[s][0] * dt for s in pieces])
    steering = log.data.get("steering")
    return Path(
        lap.astype(np.int64),
        index,
        log.time[index],
        distance,
        u,
        kappa,
        radius,
        log.data["lateral_acceleration"][index],
        None if steering is None else steering[index],
        used,
        dt,
        tuple(laps),
        n,
    )


def lap_only(samples: Path, number: int) -> Path:
    """The samples of lap ``number`` alone."""
    mine = samples.lap == number
    arrays = ("lap", "position", "time", "distance", "speed", "curvature", "radius")
    cut = {name: getattr(samples, name)[mine] for name in arrays}
    steering = None if samples.steering is None else samples.steering[mine]
    return samples._replace(
        **cut,
        logged_lateral_acceleration=samples.logged_lateral_acceleration[mine],
        steering=steering,
        used=samples.used[mine],
        laps=tuple(lap for lap in samples.laps if lap.number == number),
    )


def replay(kart: dynamics.Kart, samples: Path) -> dynamics.Turn:
    """Every sample as the kart's steady turn at its speed and radius (NaN where skipped)."""
    u = np.where(samples.used, samples.speed, np.nan)
    return dynamics.turn(kart, speed=u, radius=samples.radius)


def sample_columns(samples: Path, turn: dynamics.Turn) -> dict[str, Array]:
    """The columns of :data:`SAMPLE_COLUMNS` of every sample replayed, SI (NaN: skipped)."""
    held = np.asarray(turn.exists) & samples.used

    def of(values: object) -> Array:
        return np.where(held, np.asarray(values, dtype=float), np.nan)

    return {
        "lap": samples.lap.astype(float),
        "time": samples.time,
        "distance": samples.distance,
        "speed": samples.speed,
        "curvature": samples.curvature,
        "radius": samples.radius,
        "logged_lateral_acceleration": samples.logged_lateral_acceleration,
        "lateral_acceleration": of(turn.lateral_acceleration),
        "steer_angle": of(turn.steer_angle),
        "front_slip_angle": of(turn.front_slip_angle),
        "rear_slip_angle": of(turn.rear_slip_angle),
        "locked_axle_moment": of(turn.locked_axle_moment),
        "tractive_force": of(turn.tractive_force),
        "axle_scrub_power": of(turn.axle_scrub_power),
    }


def beyond_linear(turn: dynamics.Turn) -> npt.NDArray[np.bool_]:
    """Samples beyond the linear model's range (kartcli.analysis.validity's limits)."""
    a1, a2 = np.asarray(turn.front_slip_angle), np.asarray(turn.rear_slip_angle)
    with np.errstate(invalid="ignore"):
        return np.asarray(
            (np.abs(np.asarray(turn.steer_angle)) > MAX_STEER_ANGLE)
            | (np.abs(a1) > MAX_SLIP_ANGLE)
            | (np.abs(a2) > MAX_SLIP_ANGLE)
            | (np.abs(a1 - a2) > MAX_SLIP_ANGLE)
            | (np.abs(np.asarray(turn.lateral_acceleration)) > MAX_LATERAL_ACCELERATION)
        )


def lap_figures(samples: Path, turn: dynamics.Turn) -> dict[int, dict[str, float]]:
    """The figures of :data:`LAP_FIGURES` for each lap, SI (NaN where none exists)."""
    exists = np.asarray(turn.exists) & samples.used
    return _figures(
        samples,
        exists,
        np.asarray(turn.axle_scrub_power),
        np.asarray(turn.lateral_acceleration),
        np.asarray(turn.tractive_force),
        np.asarray(turn.steer_angle),
        {"beyond_linear_share": (beyond_linear(turn) & exists, None)},
    )


def _figures(
    samples: Path,
    exists: npt.NDArray[np.bool_],
    scrub_power: Array,
    lateral_acceleration: Array,
    tractive_force: Array,
    steer_angle: Array,
    shares: dict[str, tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_] | None]],
    energy_names: tuple[str, str, str] = (
        "rear_scrub_energy",
        "mean_scrub_power",
        "peak_scrub_power",
    ),
) -> dict[int, dict[str, float]]:
    """Each lap's figures from its samples' turns (``exists``: a turn is held there):
    those of :data:`LAP_FIGURES` but the linear model's share, the energy of
    ``scrub_power`` and its mean and peak named by ``energy_names``, then each of
    ``shares`` (name → (the samples counted, the samples they are a share of; None: all
    the lap's)), then ``skipped_share``."""
    dt = samples.interval
    power = np.where(exists, scrub_power, 0.0)
    with np.errstate(invalid="ignore"):
        corner = exists & (np.abs(lateral_acceleration) >= CORNER_LATERAL_ACCELERATION)
    drag = np.where(corner, tractive_force * samples.speed, 0.0)
    steer = np.where(exists, np.abs(steer_angle), np.nan)
    found: dict[int, dict[str, float]] = {}
    for lap in samples.laps:
        mine = samples.lap == lap.number
        count = int(mine.sum())
        energy = float(power[mine].sum() * dt)
        held = exists[mine]
        total_name, mean_name, peak_name = energy_names
        figures = {
            "lap_time": lap.time,
            "distance": float(samples.speed[mine].sum() * dt) if count else math.nan,
            total_name: energy,
            mean_name: energy / lap.time,
            peak_name: float(power[mine].max()) if held.any() else math.nan,
            "cornering_drag_energy": float(drag[mine].sum() * dt),
            "peak_steer_angle": float(np.nanmax(steer[mine])) if held.any() else math.nan,
        }
        for name, (counted, among) in shares.items():
            of = mine if among is None else mine & among
            total = int(of.sum())
            figures[name] = float((counted & of).sum() / total) if total else math.nan
        figures["skipped_share"] = float((~held).sum() / count) if count else math.nan
        found[lap.number] = figures
    return found


# ---- the nonlinear model (issue 22): the grip limit and the inner rear wheel ----------

#: The per-lap figures of the nonlinear model's shares.
NONLINEAR_FIGURES = ("grip_limit_share", "inner_rear_lift_share")
#: The energy a nonlinear replay's rear tyres dissipate in longitudinal slip, its mean and
#: its peak power: all of ``rear_slip_power``, ``Σ Fx (w − Vx)``. Not the linear model's
#: ``rear_scrub_energy``: there the axle's ``−Mz2 r`` is all the slip power; here drag
#: and load transfer add a mean drive slip, and ``−Mz2 r`` alone may change sign.
SLIP_ENERGY = ("rear_slip_energy", "mean_slip_power", "peak_slip_power")
#: The per-lap figures of a nonlinear replay, in the order they are given.
NONLINEAR_LAP_FIGURES = (
    *LAP_FIGURES[:2],
    *SLIP_ENERGY,
    *LAP_FIGURES[5:7],
    *NONLINEAR_FIGURES,
    "skipped_share",
)
#: The equilibrium's fields a nonlinear sample carries under their own names.
_EQUILIBRIUM_COLUMNS = (
    "lateral_acceleration",
    "steer_angle",
    "yaw_rate",
    "sideslip",
    "front_slip_angle",
    "rear_slip_angle",
    "front_lateral_force",
    "rear_lateral_force",
    "locked_axle_moment",
    "front_inner_load",
    "front_outer_load",
    "rear_inner_load",
    "rear_outer_load",
    "inner_rear_slip_ratio",
    "outer_rear_slip_ratio",
    "inner_rear_longitudinal_force",
    "outer_rear_longitudinal_force",
    "tractive_force",
)
#: The true-or-false columns of a nonlinear sample.
NONLINEAR_FLAGS = ("rear_lift", "front_lift", "stable")
#: The columns of a sample replayed through the nonlinear model, SI: the path's and the
#: equilibrium's (those of ``kartcli turn --model nonlinear``).
NONLINEAR_SAMPLE_COLUMNS = (
    *SAMPLE_COLUMNS[:7],
    *_EQUILIBRIUM_COLUMNS,
    "rear_slip_power",
    *NONLINEAR_FLAGS,
)


def nonlinear_replay(kart: NonlinearKart, samples: Path) -> Equilibrium:
    """Every sample as the kart's nonlinear steady turn at its speed and radius, the call
    ``kartcli turn --model nonlinear --speed U --radius R`` makes (NaN speed where
    skipped). Samples at distinct speeds lie on distinct branches from straight running,
    each followed once, and equal that turn exactly; samples at one repeated speed share
    a branch, and agree with it to the solver's tolerance."""
    from kartcli.dynamics import nonlinear

    u = np.where(samples.used, samples.speed, np.nan)
    with np.errstate(invalid="ignore"):
        return nonlinear.steady_turn(kart, speed=u, radius=samples.radius)


def held(samples: Path, equilibrium: Equilibrium) -> npt.NDArray[np.bool_]:
    """The samples at or above the speed floor with an equilibrium (status OK)."""
    from kartcli.dynamics import nonlinear

    return np.asarray(samples.used & (np.asarray(equilibrium.status) == nonlinear.Status.OK))


def unconverged(samples: Path, equilibrium: Equilibrium) -> int:
    """How many samples the solver stalled at away from any fold (skipped, never a value)."""
    from kartcli.dynamics import nonlinear

    status = np.asarray(equilibrium.status)
    return int((samples.used & (status == nonlinear.Status.NO_CONVERGENCE)).sum())


def nonlinear_sample_columns(samples: Path, equilibrium: Equilibrium) -> dict[str, Array]:
    """The columns of :data:`NONLINEAR_SAMPLE_COLUMNS` of every sample replayed, SI (NaN:
    skipped, beyond the grip limit, tipping or not converged; the flags as 1 and 0)."""
    ok = held(samples, equilibrium)

    def of(values: object) -> Array:
        return np.where(ok, np.asarray(values, dtype=float), np.nan)

    found = {name: getattr(samples, name) for name in SAMPLE_COLUMNS[1:7]}
    found = {"lap": samples.lap.astype(float), **found}
    found["logged_lateral_acceleration"] = samples.logged_lateral_acceleration
    for name in _EQUILIBRIUM_COLUMNS:
        found[name] = of(getattr(equilibrium, name))
    found["rear_slip_power"] = of(equilibrium.rear_slip_power)
    for name in NONLINEAR_FLAGS:
        found[name] = of(getattr(equilibrium, name))
    return found


def nonlinear_shares(
    samples: Path, equilibrium: Equilibrium
) -> dict[str, tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_] | None]]:
    """The samples beyond the grip limit (no equilibrium on the branch from straight
    running, or tipping) and with the inner rear wheel lifted, each as a share of the
    samples at or above the speed floor (for :func:`_figures`)."""
    from kartcli.dynamics import nonlinear

    status = np.asarray(equilibrium.status)
    beyond = samples.used & np.isin(status, [nonlinear.Status.BEYOND_LIMIT, nonlinear.Status.TIP])
    lifted = held(samples, equilibrium) & np.asarray(equilibrium.rear_lift)
    return {
        "grip_limit_share": (np.asarray(beyond), samples.used),
        "inner_rear_lift_share": (np.asarray(lifted), samples.used),
    }


def nonlinear_lap_figures(samples: Path, equilibrium: Equilibrium) -> dict[int, dict[str, float]]:
    """The figures of :data:`NONLINEAR_LAP_FIGURES` for each lap, SI: those of
    :func:`lap_figures` from the equilibria within the grip limit, the energy that of
    their ``rear_slip_power`` (:data:`SLIP_ENERGY`), and the shares of
    :func:`nonlinear_shares`."""
    columns = nonlinear_sample_columns(samples, equilibrium)
    return _figures(
        samples,
        held(samples, equilibrium),
        columns["rear_slip_power"],
        columns["lateral_acceleration"],
        columns["tractive_force"],
        columns["steer_angle"],
        nonlinear_shares(samples, equilibrium),
        SLIP_ENERGY,
    )


def nonlinear_figures(kart: NonlinearKart, samples: Path) -> dict[int, dict[str, float]]:
    """For each lap, the shares of :data:`NONLINEAR_FIGURES` of its samples (at or above
    the speed floor): beyond the kart's own grip limit at their speed and curvature (no
    equilibrium on the branch from straight running, or tipping) and with the inner rear
    wheel lifted, by the nonlinear steady state at each sample's speed and radius."""
    figures = nonlinear_lap_figures(samples, nonlinear_replay(kart, samples))
    return {n: {k: v[k] for k in NONLINEAR_FIGURES} for n, v in figures.items()}


# ---- the understeer measured from a steering channel ---------------------------------

#: Quasi-steady samples: |da_y/dt| below this, m/s³.
MAX_JERK = 5.0
#: Quasi-steady samples: |du/dt| below this, m/s².
MAX_SPEED_CHANGE = 1.0
#: Samples measured from this speed, m/s.
MEASURE_SPEED = 8.0
#: Samples measured from this |a_y|, m/s² (0.15 g): below it the steer is mostly noise.
MEASURE_LATERAL = 0.15 * STANDARD_GRAVITY
#: The speed bands' edges unless said otherwise, m/s: 20 km/h wide from 20 to 120 km/h.
SPEED_BANDS = tuple(v / KMH for v in (20.0, 40.0, 60.0, 80.0, 100.0, 120.0))
#: Fewest samples a band is fitted from.
MIN_FIT_SAMPLES = 20
#: Estimating the steering ratio: samples slower than this, m/s …
RATIO_SPEED = 8.0
#: … with |a_y| below this, m/s² (0.3 g), where the tyres' share K0 a_y is small …
RATIO_LATERAL = 0.3 * STANDARD_GRAVITY
#: … and curved enough that the ratio is not noise over a straight, 1/m (R ≤ 50 m).
RATIO_CURVATURE = 1 / 50


class Fit(NamedTuple):
    """The measured understeer gradient of one speed band, SI."""

    low: float  #: band's lowest speed, m/s
    high: float  #: band's highest speed, m/s
    samples: int  #: quasi-steady samples fitted
    speed: float  #: their mean speed, m/s
    gradient: float  #: K, rad/(m/s²): the slope of δ − l κ against a_y
    interval: float  #: half-width of its 95 % confidence interval, rad/(m/s²)
    intercept: float  #: δ − l κ at a_y = 0, rad


def quasi_steady(samples: Path) -> npt.NDArray[np.bool_]:
    """The samples near a steady state: a_y and u changing slowly, speed and |a_y| above
    their floors (:data:`MAX_JERK`, :data:`MAX_SPEED_CHANGE`, :data:`MEASURE_SPEED`,
    :data:`MEASURE_LATERAL`), and within one lap (the derivatives do not span laps)."""
    a_y, u, dt = samples.logged_lateral_acceleration, samples.speed, samples.interval
    same = np.ones(len(u), dtype=bool)
    if len(u) > 2:
        same[1:-1] = (samples.lap[2:] == samples.lap[:-2]) & (samples.lap[1:-1] == samples.lap[2:])
    jerk = np.gradient(a_y, dt)
    change = np.gradient(u, dt)
    return np.asarray(
        same
        & samples.used
        & (np.abs(jerk) < MAX_JERK)
        & (np.abs(change) < MAX_SPEED_CHANGE)
        & (u >= MEASURE_SPEED)
        & (np.abs(a_y) >= MEASURE_LATERAL)
    )


def understeer_angle(samples: Path, wheelbase: float, ratio: float) -> Array:
    """``δ − l κ``, rad: the steer beyond the kinematic, δ the steering-wheel angle / ratio."""
    assert samples.steering is not None
    return np.asarray(samples.steering / ratio - wheelbase * samples.curvature)


def estimate_ratio(samples: Path, steer: Array) -> tuple[float, float, int]:
    """The steering ratio from slow, gentle, curved samples: the median of the logged
    steering over ``steer``, the model's road-wheel angle at each sample (rad; there,
    ``δ ≈ (l + KR) κ``, the locked axle's share included), with the spread (half the
    interquartile range) and the count.

    Raises
    ------
    ValueError
        With fewer than :data:`MIN_FIT_SAMPLES` such samples.
    """
    assert samples.steering is not None
    with np.errstate(invalid="ignore", divide="ignore"):
        pick = (
            samples.used
            & (samples.speed < RATIO_SPEED)
            & (np.abs(samples.logged_lateral_acceleration) < RATIO_LATERAL)
            & (np.abs(samples.curvature) >= RATIO_CURVATURE)
        )
        ratios = samples.steering[pick] / steer[pick]
    ratios = ratios[np.isfinite(ratios) & (ratios > 0)]
    if len(ratios) < MIN_FIT_SAMPLES:
        raise ValueError(
            f"{len(ratios)} slow, gentle, curved samples (below {RATIO_SPEED * KMH:.0f} km/h, "
            f"|a_y| below {RATIO_LATERAL / STANDARD_GRAVITY:.1f} g, R at most "
            f"{1 / RATIO_CURVATURE:.0f} m); at least {MIN_FIT_SAMPLES} are needed"
        )
    q1, median, q3 = np.percentile(ratios, [25, 50, 75])
    return float(median), float((q3 - q1) / 2), len(ratios)


def measured_understeer(
    samples: Path, wheelbase: float, ratio: float, bands: Sequence[float] = SPEED_BANDS
) -> list[Fit]:
    """The gradient of ``δ − l κ`` against the logged a_y, by least squares over the
    quasi-steady samples of each speed band ``[bands[i], bands[i+1])`` with at least
    :data:`MIN_FIT_SAMPLES`.

    The 95 % interval is Student's t on the slope's standard error, with the samples
    counted as ``n (1 − ρ) / (1 + ρ)`` independent ones, ρ the lag-one autocorrelation of
    the residuals in time: neighbouring samples of a logged corner are far from
    independent.
    """
    y_all = understeer_angle(samples, wheelbase, ratio)
    steady = quasi_steady(samples) & np.isfinite(y_all)
    fits = []
    for low, high in itertools.pairwise(bands):
        pick = steady & (samples.speed >= low) & (samples.speed < high)
        n = int(pick.sum())
        if n < MIN_FIT_SAMPLES:
            continue
        x, y = samples.logged_lateral_acceleration[pick], y_all[pick]
        slope, intercept, half = _slope(x, y)
        fits.append(Fit(low, high, n, float(samples.speed[pick].mean()), slope, half, intercept))
    return fits


def _slope(x: Array, y: Array) -> tuple[float, float, float]:
    """Least-squares slope, intercept and the slope's 95 % half-interval (see above)."""
    n = len(x)
    xm, ym = x.mean(), y.mean()
    sxx = float(((x - xm) ** 2).sum())
    slope = float(((x - xm) * (y - ym)).sum() / sxx)
    intercept = float(ym - slope * xm)
    residual = y - intercept - slope * x
    rho = float(np.corrcoef(residual[:-1], residual[1:])[0, 1]) if n > 3 else 0.0
    rho = min(max(rho if math.isfinite(rho) else 0.0, 0.0), 0.99)
    effective = max(n * (1 - rho) / (1 + rho), 3.0)
    variance = float((residual**2).sum() / (n - 2))
    standard_error = math.sqrt(variance / sxx * n / effective)
    return slope, intercept, student_t(effective - 2) * standard_error


def student_t(dof: float) -> float:
    """Student's t two-sided 95 % quantile for ``dof`` degrees of freedom (at least 1):
    the normal quantile's Cornish–Fisher expansion in 1/ν (within 0.2 % from ν = 3)."""
    nu = max(dof, 1.0)
    z = 1.959963984540054
    g1 = (z**3 + z) / 4
    g2 = (5 * z**5 + 16 * z**3 + 3 * z) / 96
    g3 = (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / 384
    g4 = (79 * z**9 + 776 * z**7 + 1482 * z**5 - 1920 * z**3 - 945 * z) / 92160
    return z + g1 / nu + g2 / nu**2 + g3 / nu**3 + g4 / nu**4


def model_gradient(kart: dynamics.Kart, speed: float) -> float:
    """The model's constant-speed understeer gradient K at ``speed`` (m/s), rad/(m/s²)."""
    from kartcli.manoeuvre import Manoeuvre

    slopes = dynamics.line_slopes(kart, Manoeuvre.CONSTANT_SPEED, speed=speed)
    return float(np.asarray(slopes.understeer_gradient))
