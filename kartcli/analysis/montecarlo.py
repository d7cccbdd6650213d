"""Monte Carlo over the tolerances of kart-file keys: draws, redraws, figures, statistics.

The samples are drawn in blocks of :data:`BLOCK`. Each toleranced key of
each block has its own random stream, a PCG64 generator seeded from
``SeedSequence(seed, spawn_key=(block, crc32(key), 0))``, so a sample
depends on the seed, its index and the key only: not on the chunking, the
order of the ``--tolerance`` options, the other keys toleranced or the
config (every config gets the same random numbers, so that differences
between configs are not noise of the draws). A draw that makes the kart
invalid (a rule of :func:`kartcli.inputs.karts.assemble`: a negative stiffness, a
fraction outside 0–1, G outside the wheelbase) is redrawn, for every
toleranced key of that sample, from a second stream of the block
(``…, 1``), until the sample is valid: the keys keep their independence and
their distributions are truncated to where the model is defined.

Statistics are computed a block at a time, so memory stays flat: means and
standard deviations by Chan's pairwise update; quantiles exactly, as numpy's
default ("linear") of all the values, by selecting the order statistics from
the values themselves when every figure's values fit in :data:`HOLD_BYTES`;
otherwise from the values inside a window around each quantile, placed from
the first block's values, and, for a rank that no window holds (or a study
too big for windows in :data:`WINDOW_BYTES`), by radix selection over further
passes, each of which draws and evaluates the same samples again. Which way
is taken changes the memory and time, not the result.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

from kartcli import dynamics
from kartcli.analysis.figure_points import FigureAt
from kartcli.analysis.result import Result, Value, clean
from kartcli.analysis.study import (
    DEFAULT_FIGURES,
    EVENTS,
    MAX_SAMPLES,
    MAX_SEED,
    MONTECARLO_COLUMNS,
)
from kartcli.analysis.validity import UnreachableTurns
from kartcli.errors import PYTHON, InputError, Spelling
from kartcli.inputs.karts import KEYS, KartConfig, assembled, check_alternatives, freed
from kartcli.inputs.tyre_keys import NUMERIC_SPECS
from kartcli.interrupts import stops_deferred

if TYPE_CHECKING:
    import numpy.typing as npt

    from kartcli.analysis.figures import Units
    from kartcli.dynamics.nonlinear import NonlinearKart

Array: TypeAlias = "npt.NDArray[Any]"

#: Samples per block: each block draws from its own streams (see the module docstring).
BLOCK = 1 << 16
#: Bytes of figure values held at once for exact quantiles; beyond it, more passes.
HOLD_BYTES = 1 << 24
#: Half-width of a quantile's window, in standard deviations of its rank in the first block.
WINDOW_SIGMAS = 6.0
#: Bytes of values all the windows of a config may keep (beyond it, radix selection).
WINDOW_BYTES = 1 << 27
#: Values of one radix-selection bucket gathered to select from (a bucket of more is split).
COLLECT_LIMIT = 1 << 17
#: The quantiles of every figure: the p05, p50 and p95 columns.
QUANTILES = (0.05, 0.5, 0.95)
#: Redraw rounds after which a block is given up: with 1 % of draws valid, a block of
#: 65,536 needs about ln(65,536) / 0.01 = 1,100 rounds.
MAX_ROUNDS = 10_000
#: Below this share of valid first draws a study is refused rather than truncated.
MIN_VALID_SHARE = 0.01


# ---- tolerances ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Tolerance:
    """A tolerance on one kart-file key: ±amount, relative (a fraction) or absolute (SI).

    ``uniform`` draws from value ± spread; ``normal`` takes the spread as one
    standard deviation.
    """

    key: str
    amount: float
    relative: bool
    text: str  #: as given, for messages

    def spread(self, nominal: float) -> float:
        """The half-width (uniform) or standard deviation (normal), SI."""
        return self.amount * abs(nominal) if self.relative else self.amount


# ---- what is computed ---------------------------------------------------------------------


@dataclass(frozen=True)
class Event:
    """A yes/no figure of a sample, whose statistic is a probability.

    ``oversteer@u=U``: K < 0 at U (constant speed); ``unstable@u=U``: the
    critical speed is at or below U; a boolean registry figure (``stable``):
    where it is true.
    """

    label: str
    figure: FigureAt
    kind: str  #: "negative", "at_or_below" or "true"
    threshold: float = 0.0

    def happens(self, values: Array) -> npt.NDArray[np.bool_]:
        """Where the event happens, from the figure's values (NaN: it does not)."""
        if self.kind == "negative":
            return np.asarray(values < 0)
        if self.kind == "at_or_below":
            return np.asarray(values <= self.threshold)
        return np.asarray(values, dtype=bool)


@dataclass(frozen=True)
class EventRule:
    """A named event of a study (``oversteer``): the registry figure that tells it at each
    speed of ``--speed``, the :attr:`Event.kind`, and whether its threshold is that speed
    (m/s; else 0)."""

    figure: str
    kind: str
    at_speed: bool = False

    def threshold(self, speed: float) -> float:
        """The event's threshold at ``speed`` (m/s), in the figure's SI unit."""
        return speed if self.at_speed else 0.0


#: The named events: ``oversteer@u=U`` (K < 0 at U, constant speed) and ``unstable@u=U``
#: (the critical speed at or below U).
EVENT_RULES = {
    "oversteer": EventRule("understeer_gradient", "negative"),
    "unstable": EventRule("critical_speed", "at_or_below", at_speed=True),
}


@dataclass(frozen=True)
class Study:
    """A checked Monte Carlo request, independent of the configs it runs on."""

    tolerances: tuple[Tolerance, ...]
    distribution: str
    samples: int
    seed: int
    figures: tuple[FigureAt, ...]
    events: tuple[Event, ...]
    models: tuple[str, ...]
    #: How messages name the arguments (``--tolerance`` or ``tolerances``).
    spelling: Spelling = field(default=PYTHON, compare=False)

    @property
    def keys(self) -> tuple[str, ...]:
        """The toleranced keys, in the order of :data:`kartcli.inputs.karts.KEYS`, then the
        tyre coefficients'."""
        given = {t.key for t in self.tolerances}
        return tuple(k for k in NUMERIC_SPECS if k in given)

    @property
    def blocks(self) -> int:
        """The number of blocks of :data:`BLOCK` samples (the last one shorter)."""
        return -(-self.samples // BLOCK)

    def block_size(self, index: int) -> int:
        """The samples in block ``index``: :data:`BLOCK`, fewer in the last."""
        return min(BLOCK, self.samples - index * BLOCK)


def check_used(
    tolerances: tuple[Tolerance, ...], configs: list[KartConfig], spelling: Spelling = PYTHON
) -> None:
    """Refuse a tolerance on a key no config's model uses: a differential's own key
    (``rolling_radius``) is ignored by the other differentials, so varying it there
    changes nothing, as for the keys the model never uses (refused when read)."""
    for tolerance in tolerances:
        if all(config.unused(tolerance.key) for config in configs):
            kinds = ", ".join(sorted({config.differential for config in configs}))
            raise InputError(
                f"{spelling('tolerances', key=tolerance.key)}: no config's differential "
                f"({kinds}) uses it; "
                "varying it changes nothing"
            )


def check_tolerances(
    tolerances: list[Tolerance], spelling: Spelling = PYTHON
) -> tuple[Tolerance, ...]:
    """Each key once, at most one way of placing G and one of giving each stiffness."""
    keys = [t.key for t in tolerances]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        said = spelling("tolerances", key=twice[0])
        raise InputError(f"{said}: given twice; give one tolerance per key")
    check_alternatives(keys, spelling("tolerances"), "vary")
    return tuple(tolerances)


# ---- draws --------------------------------------------------------------------------------


@dataclass
class Block:
    """One block of valid samples: the drawn values (SI) and the kart they make."""

    index: int
    values: dict[str, Array]
    kart: dynamics.Kart
    redrawn: int = 0  #: samples whose first draw broke a rule
    broken: dict[tuple[str, str], int] = field(default_factory=dict)  #: first draws, by rule


class Draws:
    """The samples of one config: nominal values, spreads and the streams of each block."""

    def __init__(self, config: KartConfig, study: Study) -> None:
        self.config = config
        self.study = study
        self.base, self.tyres = freed(config, study.keys, "tolerances", study.spelling)
        by_key = {t.key: t for t in study.tolerances}
        self.nominal: dict[str, float] = {}
        self.spread: dict[str, float] = {}
        for key in study.keys:
            nominal = self.base[key]
            tolerance = by_key[key]
            if tolerance.relative and nominal == 0:
                raise InputError(
                    f"{study.spelling.entry('tolerances', key, tolerance.text)}: {key} is 0 in "
                    f"{config.source}, so a "
                    "relative tolerance varies nothing; give an absolute one"
                )
            self.nominal[key] = nominal
            self.spread[key] = tolerance.spread(nominal)

    def _stream(self, block: int, key: str, purpose: int) -> np.random.Generator:
        sequence = np.random.SeedSequence(
            self.study.seed, spawn_key=(block, zlib.crc32(key.encode()), purpose)
        )
        return np.random.Generator(np.random.PCG64(sequence))

    def _draw(self, generator: np.random.Generator, key: str, n: int) -> Array:
        if self.study.distribution == "normal":
            unit = generator.standard_normal(n)
        else:
            unit = 2.0 * generator.random(n) - 1.0
        return self.nominal[key] + self.spread[key] * unit

    def _assemble(self, drawn: dict[str, Array]) -> tuple[dynamics.Kart, list[dynamics.Violation]]:
        values: dict[str, Any] = {**self.base, **drawn}
        built = assembled(values, self.tyres, self.config.differential)
        return built.kart, built.violations

    def block(self, index: int) -> Block:
        """The samples of block ``index``, every one valid."""
        n = self.study.block_size(index)
        keys = self.study.keys
        drawn = {k: self._draw(self._stream(index, k, 0), k, n) for k in keys}
        kart, violations = self._assemble(drawn)
        bad = _broken(violations, n)
        if not bad.any():
            return Block(index, drawn, kart)
        broken = _first_broken(violations, n)
        redrawn = int(bad.sum())
        if n - redrawn < MIN_VALID_SHARE * n:
            (key, rule), _count = max(broken.items(), key=lambda item: item[1])
            raise InputError(
                f"{self.study.spelling('tolerances')}: {redrawn / n:.1%} of the draws for "
                f"{self.config.source} make no valid kart ({key} {rule}); the tolerances reach "
                "far beyond where the model is defined"
            )
        redraws = {k: self._stream(index, k, 1) for k in keys}
        for _round in range(MAX_ROUNDS):
            where = np.flatnonzero(bad)
            fresh = {k: self._draw(redraws[k], k, len(where)) for k in keys}
            _kart, again = self._assemble(fresh)
            still = _broken(again, len(where))
            for key in keys:
                drawn[key][where] = fresh[key]
            bad[where] = still
            if not still.any():
                kart, _violations = self._assemble(drawn)
                return Block(index, drawn, kart, redrawn, broken)
        raise InputError(
            f"{self.study.spelling('tolerances')}: after {MAX_ROUNDS} redraws some samples of "
            f"{self.config.source} still make no valid kart; narrow the tolerances"
        )


def _first_broken(violations: list[dynamics.Violation], n: int) -> dict[tuple[str, str], int]:
    """How many samples break each rule first (a weight split outside 0-1 also puts G
    outside the wheelbase: only the first is counted, as kart_from_keys reports it)."""
    found: dict[tuple[str, str], int] = {}
    left = np.ones(n, dtype=bool)
    for violation in violations:
        hit = np.broadcast_to(violation.where, (n,)) & left
        if hit.any():
            found[violation.key, violation.rule] = int(hit.sum())
            left &= ~hit
    return found


def _broken(violations: list[dynamics.Violation], n: int) -> npt.NDArray[np.bool_]:
    bad = np.zeros(n, dtype=bool)
    for violation in violations:
        bad |= np.broadcast_to(violation.where, (n,))
    return bad


# ---- figures of a block -------------------------------------------------------------------


def models(kart: dynamics.Kart, names: tuple[str, ...]) -> dict[str, dynamics.Kart]:
    """The vehicles ``names`` asks for, by name: the block's ``kart`` and its ``ordinary``
    counterpart."""
    both = {"kart": kart, "ordinary": kart.ordinary()}
    return {name: both[name] for name in names}


def figure_values(
    figure: FigureAt, kart: dynamics.Kart, n: int, nonlinear: NonlinearKart | None = None
) -> Array:
    """A figure of a block of karts as a float array of length n; NaN where it does not
    exist or overflows. ``nonlinear`` is the block's nonlinear model, for a limit figure."""
    values = np.broadcast_to(np.asarray(figure.compute(kart, nonlinear), dtype=float), (n,))
    return np.where(np.isfinite(values), values, np.nan)


def _nonlinear(draws: Draws, block: Block, wanted: list[FigureAt]) -> NonlinearKart | None:
    """The block's nonlinear kart when a limit figure is wanted; a sample outside the
    nonlinear keys' ranges makes the kart's ``m`` NaN there, so its figures are NaN."""
    if not any(figure.figure.nonlinear for figure in wanted):
        return None
    from kartcli.inputs.nonlinear_kart import lenient_nonlinear_kart_of

    values: dict[str, Any] = {**draws.base, **block.values}
    kart, outside = lenient_nonlinear_kart_of(block.kart, values, draws.tyres, draws.config.source)
    if not np.any(outside):
        return kart
    return replace(kart, m=np.where(outside, np.nan, kart.m))


# ---- statistics ---------------------------------------------------------------------------


class Moments:
    """Count, mean and sum of squared deviations of a stream, by Chan's pairwise update.

    The smallest and largest values are kept too, so that a figure the tolerances
    do not move reports its value as the mean and a standard deviation of exactly
    0, not the rounding of summing it many times.
    """

    def __init__(self) -> None:
        self.count = 0
        self._mean = 0.0
        self.m2 = 0.0
        self.low = math.inf
        self.high = -math.inf

    def add(self, values: Array) -> None:
        """Take in a block of values (every one defined)."""
        n = len(values)
        if n == 0:
            return
        mean = float(values.mean())
        m2 = float(np.square(values - mean).sum())
        total = self.count + n
        delta = mean - self._mean
        self._mean += delta * n / total
        self.m2 += m2 + delta * delta * self.count * n / total
        self.count = total
        self.low = min(self.low, float(values.min()))
        self.high = max(self.high, float(values.max()))

    @property
    def constant(self) -> bool:
        """Whether every value taken in is the same."""
        return self.count > 0 and self.low == self.high

    @property
    def mean(self) -> float:
        """The mean of the values taken in (0.0 before any)."""
        return self.low if self.constant else self._mean

    @property
    def std(self) -> float | None:
        """The sample standard deviation (ddof = 1); None for fewer than two values."""
        if self.count < 2:
            return None
        return 0.0 if self.constant else math.sqrt(self.m2 / (self.count - 1))


_SIGN = np.uint64(1 << 63)
_ALL = np.uint64((1 << 64) - 1)
_DIGIT_BITS = 16


def sort_keys(values: Array) -> npt.NDArray[np.uint64]:
    """Unsigned integers in the order of the floats (finite, -0.0 as 0.0)."""
    bits = (values + 0.0).view(np.uint64)
    # a negative float (sign bit set) has every bit flipped, a positive one its sign bit
    flip = (bits >> np.uint64(63)) * _ALL
    flip |= _SIGN
    flip ^= bits
    return flip


def from_keys(keys: npt.NDArray[np.uint64]) -> Array:
    """The floats of :func:`sort_keys`."""
    bits = np.where(keys & _SIGN, keys ^ _SIGN, ~keys)
    return np.asarray(bits, dtype=np.uint64).view(np.float64)


@dataclass
class _Bucket:
    """The keys sharing their top ``bits`` bits with ``prefix``: where some ranks lie."""

    prefix: int
    bits: int
    count: int  #: keys in the bucket
    ranks: dict[int, int]  #: overall rank → rank within the bucket
    collect: bool
    counts: Array | None = None
    collected: list[npt.NDArray[np.uint64]] = field(default_factory=list)

    def member(self, keys: npt.NDArray[np.uint64]) -> npt.NDArray[np.uint64]:
        if self.bits == 0:
            return keys
        top = keys >> np.uint64(64 - self.bits)
        return np.asarray(keys[top == np.uint64(self.prefix)], dtype=np.uint64)


class OrderStatistics:
    """Exact order statistics of a stream of floats seen once per pass, in flat memory.

    Each pass either gathers the values of the buckets that hold the wanted
    ranks and selects from them, or, for a bucket too big to gather, counts
    its values by the next 16 bits of their sort keys and narrows the bucket
    to the digit that holds each rank (radix selection).
    """

    def __init__(self, total: int, ranks: list[int], collect_limit: int) -> None:
        self.values: dict[int, float] = {}
        self.limit = collect_limit
        self.buckets = (
            [_Bucket(0, 0, total, {r: r for r in ranks}, total <= collect_limit)] if ranks else []
        )

    @property
    def done(self) -> bool:
        """Whether every wanted order statistic has been selected."""
        return not self.buckets

    def feed(self, values: Array) -> None:
        """One block's defined values, in the order of the pass."""
        if not self.buckets:
            return
        keys = sort_keys(values)
        for bucket in self.buckets:
            members = bucket.member(keys)
            if bucket.collect:
                bucket.collected.append(members)
                continue
            digits = (members >> np.uint64(64 - bucket.bits - _DIGIT_BITS)) & np.uint64(0xFFFF)
            counts = np.bincount(digits.astype(np.intp), minlength=1 << _DIGIT_BITS)
            bucket.counts = counts if bucket.counts is None else bucket.counts + counts

    def end_pass(self) -> None:
        """Select from the gathered buckets; narrow the counted ones for the next pass."""
        narrower: dict[tuple[int, int], _Bucket] = {}
        for bucket in self.buckets:
            if bucket.collect:
                keys = np.concatenate(bucket.collected) if bucket.collected else np.empty(0, "u8")
                keys.partition(sorted(set(bucket.ranks.values())))
                for rank, position in bucket.ranks.items():
                    self.values[rank] = float(from_keys(keys[position : position + 1])[0])
                continue
            counts = bucket.counts if bucket.counts is not None else np.zeros(1 << _DIGIT_BITS)
            starts = np.cumsum(counts) - counts
            bits = bucket.bits + _DIGIT_BITS
            for rank, within in bucket.ranks.items():
                digit = int(np.searchsorted(starts, within, side="right") - 1)
                prefix = (bucket.prefix << _DIGIT_BITS) | digit
                inner = within - int(starts[digit])
                if bits == 64:  # every key of the bucket is this float
                    self.values[rank] = float(from_keys(np.array([prefix], dtype=np.uint64))[0])
                    continue
                count = int(counts[digit])
                child = narrower.setdefault(
                    (prefix, bits), _Bucket(prefix, bits, count, {}, count <= self.limit)
                )
                child.ranks[rank] = inner
        self.buckets = list(narrower.values())


def quantile_ranks(count: int, quantiles: tuple[float, ...]) -> list[tuple[int, int, float]]:
    """``(previous, next, gamma)`` of each quantile as numpy's "linear" method takes them."""
    found = []
    for q in quantiles:
        virtual = (count - 1) * q
        previous = math.floor(virtual)
        found.append((previous, min(previous + 1, count - 1), virtual - previous))
    return found


def lerp(a: float, b: float, t: float) -> float:
    """numpy's interpolation between order statistics, so that the quantiles equal its own."""
    difference = b - a
    return b - difference * (1 - t) if t >= 0.5 else a + difference * t


@dataclass
class Series:
    """The statistics of one figure of one model of one config."""

    model: str
    figure: FigureAt
    moments: Moments = field(default_factory=Moments)
    order: OrderStatistics | None = None

    def quantiles(self, wanted: tuple[float, ...]) -> list[float | None]:
        """The quantiles ``wanted`` (fractions) of the values, as numpy's default ("linear")
        gives them, in the figure's SI unit; None where no sample has the figure."""
        count = self.moments.count
        if not count or self.order is None:
            return [None] * len(wanted)
        return [
            lerp(self.order.values[i], self.order.values[j], t)
            for i, j, t in quantile_ranks(count, wanted)
        ]


@dataclass
class Tally:
    """The occurrences of one event of one model of one config."""

    model: str
    event: Event
    count: int = 0
    happened: int = 0


@dataclass
class Summary:
    """Everything a study found for one config."""

    config: KartConfig
    samples: int
    series: list[Series]
    tallies: list[Tally]
    redrawn: int = 0
    broken: dict[tuple[str, str], int] = field(default_factory=dict)
    quantiles: tuple[float, ...] = QUANTILES


#: What a pass hands out for each block, when asked: the block and every figure computed.
BlockHook = Callable[[Block, dict[tuple[str, str], Array]], None]


def summarise(
    study: Study,
    config: KartConfig,
    *,
    quantiles: tuple[float, ...] = QUANTILES,
    on_block: BlockHook | None = None,
    unreachable: UnreachableTurns | None = None,
    hold_bytes: int = HOLD_BYTES,
    window_bytes: int = WINDOW_BYTES,
    collect_limit: int = COLLECT_LIMIT,
) -> Summary:
    """The statistics of every figure and event of ``study`` for one config.

    ``on_block`` sees each block of the first pass with every figure and event
    computed (for ``--samples-out``); ``unreachable`` counts the samples whose
    steady figures lie at or above their critical speed.
    """
    draws = Draws(config, study)
    series = [Series(m, f) for f in study.figures for m in study.models]
    tallies = [Tally(m, e) for e in study.events for m in study.models]
    summary = Summary(config, study.samples, series, tallies, quantiles=quantiles)
    held = study.samples * max(len(series), 1) * 8 <= hold_bytes
    steady_speeds = sorted({f.speed for f in study.figures if f.steady and f.speed is not None})
    # pass 1: moments, events and the first look at every quantile
    budget = window_bytes // 8 // max(len(series), 1)
    firsts = [_Pending(s, quantiles, hold=held, budget=budget, limit=collect_limit) for s in series]
    for block, figures in _blocks(draws, study, series, tallies):
        summary.redrawn += block.redrawn
        for rule, count in block.broken.items():
            summary.broken[rule] = summary.broken.get(rule, 0) + count
        if unreachable is not None:
            n = study.block_size(block.index)
            for model, kart in models(block.kart, study.models).items():
                for u in steady_speeds:
                    unreachable.add(f"{config.label} ({model})", kart, np.full(n, u))
        for pending in firsts:
            pending.feed(figures[pending.series.model, pending.series.figure.label], study.samples)
        for tally in tallies:
            happened = figures[tally.model, tally.event.label]
            tally.count += len(happened)
            tally.happened += int(np.count_nonzero(happened))
        if on_block is not None:
            on_block(block, figures)
    for pending in firsts:
        pending.start()
    # further passes: until every order statistic is selected
    open_series = [s for s in series if s.order is not None and not s.order.done]
    while open_series:
        for _block, figures in _blocks(draws, study, open_series, []):
            for s in open_series:
                assert s.order is not None
                values = figures[s.model, s.figure.label]
                s.order.feed(values[~np.isnan(values)])
        for s in open_series:
            assert s.order is not None
            s.order.end_pass()
        open_series = [s for s in open_series if s.order is not None and not s.order.done]
    return summary


class _Pending:
    """Pass 1 of one series: its moments, and what it keeps for the quantiles.

    Every value when the study is small enough to hold (``hold``); otherwise
    the values inside a window around each quantile, placed from the first
    block's values (a window holds the wanted rank unless the first block
    misses it by over :data:`WINDOW_SIGMAS` standard deviations), and every
    value while they are few (a figure that seldom exists). What no window
    holds is left to radix selection over further passes.
    """

    def __init__(
        self, series: Series, quantiles: tuple[float, ...], *, hold: bool, budget: int, limit: int
    ) -> None:
        self.series = series
        self.quantiles = quantiles
        self.hold = hold
        self.budget = budget  #: values the windows may keep
        self.limit = limit
        self.held: list[Array] | None = []
        self.held_count = 0
        self.windows: list[_Window] | None = None

    def feed(self, values: Array, expected: int) -> None:
        """One block's values; ``expected`` is the study's number of samples."""
        defined = values[~np.isnan(values)]
        self.series.moments.add(defined)
        if self.held is not None:
            self.held.append(defined)
            self.held_count += len(defined)
            if not self.hold and self.held_count > self.limit:
                self.held = None  # too many to keep: the windows (or more passes) select
        if self.hold:
            return
        if self.windows is None:
            self.windows = _windows(defined, len(values), expected, self.quantiles, self.budget)
        for window in self.windows:
            window.feed(defined)

    def start(self) -> None:
        """Select what can be selected; leave the rest to radix selection."""
        count = self.series.moments.count
        ranks = sorted({r for i, j, _t in quantile_ranks(count, self.quantiles) for r in (i, j)})
        if not count:
            ranks = []
        order = OrderStatistics(count, [], self.limit)
        if self.held is not None:
            # every value is in hand: select now, without another pass
            values = np.concatenate(self.held) + 0.0 if self.held else np.empty(0)
            if ranks:
                values.partition(ranks)
            order.values = {r: float(values[r]) for r in ranks}
        else:
            for window in self.windows or []:
                order.values.update(window.select(ranks))
            missing = [r for r in ranks if r not in order.values]
            if missing:
                order = OrderStatistics(count, missing, self.limit)
                order.values.update({r: v for w in self.windows or [] for r, v in w.found.items()})
        self.held = None
        self.windows = None
        self.series.order = order


@dataclass
class _Window:
    """The values from ``low`` to ``high`` of a stream, and how many came below ``low``."""

    low: float
    high: float
    below: int = 0
    kept: list[Array] = field(default_factory=list)
    found: dict[int, float] = field(default_factory=dict)

    def feed(self, values: Array) -> None:
        self.below += int(np.count_nonzero(values < self.low))
        self.kept.append(values[(values >= self.low) & (values <= self.high)])

    def select(self, ranks: list[int]) -> dict[int, float]:
        """The ranks (over the whole stream) that fall inside the window, with their values."""
        values = np.concatenate(self.kept) + 0.0 if self.kept else np.empty(0)
        inside = [r for r in ranks if self.below <= r < self.below + len(values)]
        if inside:
            local = [r - self.below for r in inside]
            values.partition(local)
            self.found = {r: float(values[i]) for r, i in zip(inside, local, strict=True)}
        self.kept = []
        return self.found


def _windows(
    first: Array, drawn: int, expected: int, quantiles: tuple[float, ...], budget: int
) -> list[_Window]:
    """Windows around each quantile of ``first`` (the first block's defined values out of
    ``drawn``), merged where they overlap; none when they would hold more than
    ``budget`` of the ``expected`` samples' values, or the first block has too few."""
    n = len(first)
    if n < 1024:
        return []
    ordered = np.sort(first)
    spans: list[tuple[int, int]] = []
    for q in quantiles:
        centre = q * (n - 1)
        half = WINDOW_SIGMAS * math.sqrt(n * q * (1 - q)) + 2
        spans.append((math.floor(centre - half), math.ceil(centre + half) + 1))
    spans.sort()
    merged: list[list[int]] = []
    for low, high in spans:
        if merged and low <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], high)
        else:
            merged.append([low, high])
    share = sum(min(high, n - 1) - max(low, 0) + 1 for low, high in merged) / drawn
    if share * expected > budget:
        return []
    return [
        _Window(
            float(ordered[low]) if low > 0 else -math.inf,
            float(ordered[high]) if high < n - 1 else math.inf,
        )
        for low, high in merged
    ]


def _blocks(
    draws: Draws,
    study: Study,
    series: list[Series],
    tallies: list[Tally],
) -> Iterator[tuple[Block, dict[tuple[str, str], Array]]]:
    """Each block with the figures of ``series`` and events of ``tallies`` computed."""
    wanted = {s.figure.label: s.figure for s in series}
    names = tuple(dict.fromkeys([*(s.model for s in series), *(t.model for t in tallies)]))
    for index in range(study.blocks):
        block = draws.block(index)
        n = study.block_size(index)
        figures: dict[tuple[str, str], Array] = {}
        underlying = [*wanted.values(), *(t.event.figure for t in tallies)]
        limit_kart = _nonlinear(draws, block, underlying) if "kart" in names else None
        for model, kart in models(block.kart, names).items():
            nonlinear = limit_kart if model == "kart" else None
            for label, figure in wanted.items():
                figures[model, label] = figure_values(figure, kart, n, nonlinear)
            for tally in tallies:
                if tally.model != model:
                    continue
                event = tally.event.figure
                values = figures.get((model, event.label))
                if values is None:
                    values = np.broadcast_to(np.asarray(event.compute(kart, nonlinear)), (n,))
                figures[model, tally.event.label] = tally.event.happens(values)
        yield block, figures


def histograms(
    study: Study,
    configs: list[KartConfig],
    edges: dict[str, Array],
) -> dict[tuple[str, str, str], tuple[Array, int, int]]:
    """Counts of each figure's values between ``edges`` (by label), per config and model,
    with the counts below and above; one more pass over the samples."""
    found: dict[tuple[str, str, str], tuple[Array, int, int]] = {}
    series = [Series(m, f) for f in study.figures for m in study.models if f.label in edges]
    for config in configs:
        draws = Draws(config, study)
        for _block, figures in _blocks(draws, study, series, []):
            for s in series:
                values = figures[s.model, s.figure.label]
                values = values[~np.isnan(values)]
                bins = edges[s.figure.label]
                counts, _ = np.histogram(values, bins)
                below = int(np.count_nonzero(values < bins[0]))
                above = int(np.count_nonzero(values > bins[-1]))
                key = (config.label, s.model, s.figure.label)
                before = found.get(key)
                if before is not None:
                    counts = counts + before[0]
                    below += before[1]
                    above += before[2]
                found[key] = (counts, below, above)
    return found


# ---- every sample, for the user's own analysis ----------------------------------------------


def sample_columns(study: Study) -> tuple[str, ...]:
    """The columns of ``--samples-out``: one row per sample and model."""
    return (
        "config",
        "sample",
        "model",
        *study.keys,
        *(f.label for f in study.figures),
        *(e.label for e in study.events),
    )


def sample_expressions(study: Study, configs: list[KartConfig], fmt: str) -> list[Any]:
    """The polars expressions turning :func:`sample_frames` into the rows of
    ``--samples-out`` (:func:`sample_columns`) for ``fmt`` (``csv`` or ``parquet``)."""
    from kartcli.analysis.sweep import finish

    events = [e.label for e in study.events]
    names = {"config": [c.label for c in configs], "model": list(study.models)}
    return finish(sample_columns(study), names, fmt, exact=("sample", *events))


def sample_schema(study: Study) -> dict[str, Any]:
    """The polars types of the columns of :func:`sample_frames`."""
    with stops_deferred():  # a signal there makes polars panic
        import polars as pl

    schema: dict[str, Any] = dict.fromkeys(sample_columns(study), pl.Float64)
    schema |= {"config": pl.UInt32, "sample": pl.Int64, "model": pl.UInt8}
    schema |= dict.fromkeys((e.label for e in study.events), pl.Boolean)
    return schema


def sample_frames(study: Study, configs: list[KartConfig]) -> Iterator[Any]:
    """Every sample of every config as polars frames, a block at a time: the drawn values
    (SI), each figure (SI, NaN where it does not exist) and each event, a row per sample
    and model, the models of a sample together, ``config`` and ``model`` as indices.

    The samples are drawn again, as for another pass of :func:`summarise`.
    """
    with stops_deferred():  # a signal there makes polars panic
        import polars as pl

    series = [Series(m, f) for f in study.figures for m in study.models]
    tallies = [Tally(m, e) for e in study.events for m in study.models]
    n_models = len(study.models)
    for index, config in enumerate(configs):
        draws = Draws(config, study)
        for block, figures in _blocks(draws, study, series, tallies):
            n = study.block_size(block.index)
            rows = n * n_models
            first = block.index * BLOCK
            data: dict[str, Any] = {
                "config": np.full(rows, index, dtype=np.uint32),
                "sample": np.repeat(np.arange(first, first + n, dtype=np.int64), n_models),
                "model": np.tile(np.arange(n_models, dtype=np.uint8), n),
            }
            for key in study.keys:
                data[key] = np.repeat(block.values[key], n_models)
            for label in [f.label for f in study.figures] + [e.label for e in study.events]:
                per_model = [figures[model, label] for model in study.models]
                data[label] = np.stack(per_model, axis=1).reshape(-1)
            yield pl.DataFrame(data)


# ---- a study, as the command line and the library request it ------------------------------


def tolerance(key: str, spec: str | float, spelling: Spelling = PYTHON) -> Tolerance:
    """The tolerance on ``key``: ``±15mm``, ``±20%``, ``+-5kg`` as text, or a number, an
    absolute tolerance in SI.

    ``%`` is always relative to the key's value, also for
    ``rear_weight_fraction``, whose absolute tolerance is a fraction
    (``±0.01`` is one percentage point).

    Raises
    ------
    InputError
        For a key that is not a numeric key the model uses, or a bad amount.
    """
    from kartcli.errors import choices, suggest
    from kartcli.inputs.keys import KEY_LIST
    from kartcli.inputs.units import UnitError, parse_quantity, split_quantity

    said = spelling("tolerances", key=key)
    numeric = [k for k, s in KEYS.items() if s.dimension is not None]
    if "." in key and key not in NUMERIC_SPECS:
        raise InputError(
            f"{said}: not a tyre coefficient{suggest(key, list(NUMERIC_SPECS))}; expected "
            "BLOCK.COEFFICIENT such as rear_tyre.pDy1"
        )
    if key not in NUMERIC_SPECS:
        raise InputError(
            f"{said}: not a numeric kart-file key{suggest(key, numeric)}; "
            f"expected one of {choices(numeric, KEY_LIST)}"
        )
    if not NUMERIC_SPECS[key].used:
        raise InputError(f"{said}: the model does not use {key}; varying it changes nothing")
    if isinstance(spec, str):
        text = spec.strip()
        amount = text.removeprefix("±").removeprefix("+-").removeprefix("+/-").strip()
        quantity = split_quantity(amount)
        if quantity is None:
            raise InputError(f"{said}: expected ±AMOUNT such as ±20% or ±15mm, got {text!r}")
        number, unit = quantity
        if unit.strip() == "%":
            found = Tolerance(key, number / 100, True, text)
        else:
            dimension = NUMERIC_SPECS[key].dimension
            assert dimension is not None
            try:
                si = parse_quantity(amount, dimension)
            except UnitError as error:
                raise InputError(f"{said}: {error}") from None
            found = Tolerance(key, si, False, text)
    else:
        try:
            found = Tolerance(key, float(spec), False, f"±{float(spec)!r}")
        except (TypeError, ValueError):
            raise InputError(f"{said}: expected a number in SI or text such as '±20%'") from None
        text = repr(spec)
    if not (math.isfinite(found.amount) and found.amount > 0):
        raise InputError(f"{said}: the tolerance must be greater than zero, got {text!r}")
    return found


def plan(
    tolerances: list[Tolerance],
    samples: int,
    seed: int,
    speeds: Sequence[float],
    distribution: str,
    figures: Sequence[str] | None,
    model: str,
    spelling: Spelling = PYTHON,
    speeds_said: str | None = None,
    units: Units | None = None,
) -> Study:
    """A checked study, before any config is read.

    Parameters
    ----------
    tolerances : list of Tolerance
        One per key (:func:`tolerance`).
    samples, seed : int
        Samples per config (2 to :data:`MAX_SAMPLES`) and the seed of the streams.
    speeds : sequence of float
        The speeds (m/s) of the figures that need one and of the events.
    distribution : str
        ``uniform`` or ``normal``.
    figures : sequence of str, optional
        Figures of the registry and the events of :data:`EVENTS`; default
        :data:`DEFAULT_FIGURES`.
    model : str
        ``kart``, ``ordinary`` or ``both``.
    spelling : Spelling
        How messages name the arguments; ``speeds_said`` how they name the speeds as given.
    units : mapping, optional
        The unit the speeds were written in (``{"speed": "km/h"}``), which the labels name
        them in (``oversteer@u=60km/h``); SI, bare, without it.
    """
    from kartcli.analysis.figure_points import (
        distinct,
        figure_at,
        label,
        registry_name,
        resolved,
        written_variables,
    )
    from kartcli.manoeuvre import Manoeuvre

    parsed = check_tolerances(tolerances, spelling)
    if isinstance(samples, bool) or not 2 <= samples <= MAX_SAMPLES:
        raise InputError(f"{spelling('samples', value=samples)}: expected 2 to {MAX_SAMPLES:,}")
    if isinstance(seed, bool) or not 0 <= seed <= MAX_SEED:
        raise InputError(
            f"{spelling('seed', value=seed)}: expected a whole number from 0 to 2^128 - 1"
        )
    if distribution not in ("uniform", "normal"):
        raise InputError(
            f"{spelling('distribution', value=distribution)}: expected uniform or normal"
        )
    if model not in ("kart", "ordinary", "both"):
        raise InputError(f"{spelling('model', value=model)}: expected kart, ordinary or both")
    units = dict(units or {})
    speeds = distinct(
        [float(u) for u in speeds],
        "speed",
        speeds_said or spelling("speed"),
        unit=units.get("speed", ""),
    )
    names = DEFAULT_FIGURES if figures is None else tuple(figures)
    chosen: list[FigureAt] = []
    events: list[Event] = []
    constant_speed = Manoeuvre.CONSTANT_SPEED
    for name in names:
        if name in EVENTS:
            rule = EVENT_RULES[name]
            for u in speeds:
                at = figure_at(
                    rule.figure, constant_speed, {"speed": u}, "figures", spelling, units
                )
                named = label(name, {"speed": u}, units)
                events.append(Event(named, at, rule.kind, rule.threshold(u)))
            continue
        figure = resolved(name, constant_speed)
        held = registry_name(name, constant_speed)[1]
        needs_speed = figure is not None and "speed" in figure.needs(held)
        # the speeds apply unless the point is written in: a speed, or a lateral acceleration
        # with a radius or steer angle (understeer_gradient@ay=4.9 alone takes the speeds)
        written = written_variables(name, "figures", spelling)
        placed = "lateral_acceleration" in written and bool(written & {"radius", "steer_angle"})
        each: list[float | None] = [None]
        if needs_speed and "speed" not in written and not placed:
            each = list(speeds)
        for at_speed in each:
            at = figure_at(name, constant_speed, {"speed": at_speed}, "figures", spelling, units)
            if at.boolean:
                events.append(Event(at.label, at, "true"))
            else:
                chosen.append(at)
    # the same figure at the same point, whatever units name it
    same: list[object] = [f.identity for f in chosen]
    same += [(*e.figure.identity, e.label.split("@")[0], e.threshold) for e in events]
    if len(set(same)) != len(same):
        raise InputError(f"{spelling('figures')}: a figure is listed twice")
    nonlinear = any(f.figure.nonlinear for f in [*chosen, *(e.figure for e in events)])
    for tolerance in parsed:  # a key of the nonlinear model alone moves only a limit figure
        if not NUMERIC_SPECS[tolerance.key].linear and not nonlinear:
            raise InputError(
                f"{spelling('tolerances', key=tolerance.key)}: the model does not use "
                f"{tolerance.key}; varying it changes nothing (it is the nonlinear model's: "
                "ask for a limit figure)"
            )
    return Study(
        parsed,
        distribution,
        samples,
        seed,
        tuple(chosen),
        tuple(events),
        ("kart", "ordinary") if model == "both" else (model,),
        spelling,
    )


def rows(
    study: Study, configs: list[KartConfig], *, extra: tuple[float, ...] = ()
) -> tuple[Result, list[Summary]]:
    """The statistics of every figure for every config and model (:data:`MONTECARLO_COLUMNS`,
    SI), and the summaries behind them, with the quantiles ``extra`` too (a plot's range)."""
    from kartcli.analysis.validity import values_of

    steady = [f.label for f in study.figures if f.steady]
    unreachable = UnreachableTurns(values_of(steady)) if steady else None
    quantiles = QUANTILES + extra
    summaries = []
    for config in configs:
        try:
            summary = summarise(study, config, quantiles=quantiles, unreachable=unreachable)
        except dynamics.OperatingPointError as error:
            from kartcli.analysis.figure_points import missing_point

            raise missing_point(config.label, error, study.spelling("figures")) from None
        summaries.append(summary)
    found: list[dict[str, Value]] = []
    for summary in summaries:
        label = summary.config.label
        by_figure: dict[str, list[dict[str, Value]]] = {}
        for series in summary.series:
            moments = series.moments
            p05, p50, p95 = series.quantiles(QUANTILES)
            row: dict[str, Value] = {
                "config": label,
                "model": series.model,
                "figure": series.figure.label,
                "mean": clean(moments.mean) if moments.count else None,
                "std": clean(moments.std),
                "p05": clean(p05),
                "p50": clean(p50),
                "p95": clean(p95),
                "undefined_fraction": (summary.samples - moments.count) / summary.samples,
            }
            by_figure.setdefault(series.figure.label, []).append(row)
        for tally in summary.tallies:
            p = tally.happened / tally.count
            std = (p * (1 - p) * tally.count / (tally.count - 1)) ** 0.5
            row = {
                "config": label,
                "model": tally.model,
                "figure": tally.event.label,
                "mean": p,
                "std": std,
                "p05": None,
                "p50": None,
                "p95": None,
                "undefined_fraction": 0.0,
            }
            by_figure.setdefault(tally.event.label, []).append(row)
        for block in by_figure.values():
            found += block
    tolerances = ", ".join(f"{t.key} {t.text}" for t in study.tolerances)
    spread = "value ± tolerance" if study.distribution == "uniform" else "std = tolerance"
    title = (
        f"Monte Carlo: {study.samples:,} samples per config, {study.distribution} "
        f"({spread}), seed {study.seed}"
    )
    notes = [
        f"tolerances: {tolerances}",
        "mean, std (sample standard deviation), p05/p50/p95 over the samples where the figure "
        "exists; its standard error is std / √(samples × (1 − undefined)). For oversteer@ "
        "(K < 0 at u) and unstable@ (critical speed ≤ u) the mean is the probability.",
    ]
    warnings = [w for summary in summaries for w in redraw_warnings(summary)]
    warnings += unreachable.warnings() if unreachable is not None else []
    return Result(title, MONTECARLO_COLUMNS, found, notes, warnings), summaries


def redraw_warnings(summary: Summary) -> list[str]:
    """One line when some first draws made no valid kart and were redrawn."""
    if not summary.redrawn:
        return []
    rules = "; ".join(
        f"{key} {rule}: {count:,}" for (key, rule), count in sorted(summary.broken.items())
    )
    share = 100 * summary.redrawn / summary.samples
    return [
        f"{summary.config.label}: {summary.redrawn:,} of {summary.samples:,} samples "
        f"({share:.3g} %) were redrawn because their first draw made no valid kart ({rules}); "
        "the distributions are truncated there"
    ]
