"""kartcli.sampling: draws, redraws and exact streaming statistics, against independent
estimates (analytic probabilities and means, numpy on the same samples)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, stats

from kartcli.analysis import montecarlo
from kartcli.analysis.montecarlo import (
    BLOCK,
    Moments,
    OrderStatistics,
    from_keys,
    lerp,
    quantile_ranks,
    sort_keys,
)
from kartcli.cli.commands import montecarlo as montecarlo_command
from kartcli.errors import InputError
from kartcli.inputs.karts import load_kart


def study(
    tolerances: list[str],
    samples: int,
    seed: int = 7,
    distribution: str = "uniform",
    figures: str | None = None,
    speed: str = "15",
) -> montecarlo.Study:
    return montecarlo_command.plan(tolerances, samples, seed, speed, distribution, figures, "both")


def draws(
    config: str, s: montecarlo.Study, sets: dict[str, object] | None = None
) -> dict[str, np.ndarray]:
    """Every drawn value of every key, block by block."""
    source = montecarlo.Draws(load_kart(config, sets), s)
    blocks = [source.block(i) for i in range(s.blocks)]
    return {k: np.concatenate([b.values[k] for b in blocks]) for k in s.keys}


# ---- order statistics ----------------------------------------------------------------------


@given(st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=2, max_size=200))
def test_sort_keys_order_like_the_floats_and_come_back(values: list[float]) -> None:
    x = np.array(values)
    keys = sort_keys(x)
    order = np.argsort(keys, kind="stable")
    assert np.all(np.diff(x[order]) >= 0)
    assert np.array_equal(from_keys(keys), x + 0.0)


@pytest.mark.slow
@settings(max_examples=60)
@given(
    st.lists(
        st.one_of(
            st.floats(allow_nan=False, allow_infinity=False, width=64),
            st.sampled_from([0.0, -0.0, 1.0, 1.0 + 2**-52, -1e-300, 5e-324]),
        ),
        min_size=1,
        max_size=400,
    ),
    st.integers(1, 7),
    st.integers(1, 60),
)
def test_radix_selection_gives_the_order_statistics_of_sorting(
    values: list[float], chunks: int, limit: int
) -> None:
    """Fed in chunks, pass after pass, with buckets small enough to need several passes."""
    x = np.array(values) + 0.0
    ranks = sorted({0, len(x) - 1, len(x) // 2, len(x) // 3})
    selection = OrderStatistics(len(x), ranks, limit)
    passes = 0
    while not selection.done:
        for part in np.array_split(x, chunks):
            selection.feed(part)
        selection.end_pass()
        passes += 1
        assert passes <= 5
    ordered = np.sort(x)
    assert {r: selection.values[r] for r in ranks} == {r: float(ordered[r]) for r in ranks}


@given(st.integers(2, 10_000), st.floats(0.0, 1.0))
def test_quantiles_from_order_statistics_are_numpys(count: int, q: float) -> None:
    x = np.random.default_rng(count).standard_normal(count)
    ordered = np.sort(x)
    ((i, j, t),) = quantile_ranks(count, (q,))
    assert lerp(float(ordered[i]), float(ordered[j]), t) == np.quantile(x, q)


def test_chan_moments_equal_numpys_over_chunks() -> None:
    x = np.random.default_rng(3).normal(1e6, 3.0, 100_003)
    moments = Moments()
    for part in np.array_split(x, 17):
        moments.add(part)
    assert moments.count == len(x)
    assert moments.mean == pytest.approx(np.mean(x), rel=1e-15)
    assert moments.std == pytest.approx(np.std(x, ddof=1), rel=1e-12)


def test_a_constant_stream_has_its_value_as_mean_and_no_spread() -> None:
    value = 0.1 + 0.2  # a value whose sums round
    moments = Moments()
    for _ in range(7):
        moments.add(np.full(100_001, value))
    summed = np.full(700_007, value)
    assert np.std(summed, ddof=1) > 0  # what summing gives: rounding, not spread
    assert (moments.mean, moments.std) == (value, 0.0)


def test_a_tolerance_on_a_key_no_config_uses_is_refused(cli) -> None:
    run = cli("montecarlo", "reference", "oversteer", "--tolerance", "rolling_radius=±5mm")
    assert (run.exit_code, run.stdout) == (2, "")
    assert run.stderr == (
        "kartcli: error: --tolerance rolling_radius: no config's differential (locked) uses "
        "it; varying it changes nothing\n"
    )
    used = cli(
        "montecarlo", "reference", "formula-viscous", "--tolerance", "rolling_radius=±5mm",
        "--samples", "100", "--seed", "1", "-f", "csv",
    )  # fmt: skip
    assert used.exit_code == 0, used.stderr


def test_a_figure_the_tolerances_do_not_move_reports_a_spread_of_zero(cli) -> None:
    # the yaw inertia plays no part in a steady turn
    run = cli(
        "montecarlo", "reference", "--tolerance", "yaw_inertia=±10%", "--seed", "1",
        "--samples", "20000", "--figures", "critical_speed,understeer_gradient", "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    rows = json.loads(run.stdout)
    gradient = [r for r in rows if r["figure"] == "understeer_gradient@u=15"]
    assert [r["std"] for r in gradient] == [0.0, 0.0]
    assert {r["undefined_fraction"] for r in rows} == {0.0, 1.0}


@pytest.mark.slow
def test_every_way_of_selecting_gives_the_same_statistics(monkeypatch) -> None:
    """Holding every value, windows from the first block, windows that miss (radix for the
    ranks they miss) and radix selection alone: bit for bit the same."""
    s = study(["front_cornering_stiffness=±15%", "rear_cornering_stiffness=±15%"], 200_000)
    config = load_kart("oversteer")

    def statistics(
        hold_bytes: int = montecarlo.HOLD_BYTES,
        window_bytes: int = montecarlo.WINDOW_BYTES,
        collect_limit: int = montecarlo.COLLECT_LIMIT,
    ) -> list[object]:
        summary = montecarlo.summarise(
            s,
            config,
            hold_bytes=hold_bytes,
            window_bytes=window_bytes,
            collect_limit=collect_limit,
        )
        return [
            (x.moments.mean, x.moments.std, x.quantiles((0.05, 0.5, 0.95))) for x in summary.series
        ]

    held = statistics(hold_bytes=1 << 40)
    assert statistics(hold_bytes=0) == held
    assert statistics(hold_bytes=0, window_bytes=0, collect_limit=1000) == held
    monkeypatch.setattr(montecarlo, "WINDOW_SIGMAS", 0.0)
    assert statistics(hold_bytes=0) == held


# ---- draws -------------------------------------------------------------------------------


def test_uniform_draws_lie_within_the_tolerance_and_fill_it() -> None:
    s = study(["rear_track=±15mm", "front_cornering_stiffness=±20%"], 50_000)
    drawn = draws("reference", s)
    assert drawn["rear_track"].min() >= 1.2 - 0.015 and drawn["rear_track"].max() < 1.2 + 0.015
    assert stats.kstest((drawn["rear_track"] - 1.185) / 0.03, "uniform").pvalue > 1e-4
    c1 = drawn["front_cornering_stiffness"]
    assert 20000 <= c1.min() < 20010 and 29990 < c1.max() < 30000


def test_keys_are_drawn_independently() -> None:
    s = study(["mass=±10%", "rear_track=±10%"], 100_000)
    drawn = draws("reference", s)
    r = np.corrcoef(drawn["mass"], drawn["rear_track"])[0, 1]
    assert abs(r) < 4 / math.sqrt(100_000)


def test_a_keys_draws_do_not_depend_on_the_other_keys_or_the_option_order() -> None:
    one = draws("reference", study(["mass=±10%"], 70_000))
    two = draws("reference", study(["rear_track=±5mm", "mass=±10%"], 70_000))
    assert np.array_equal(one["mass"], two["mass"])


def test_a_sample_depends_on_its_index_not_on_how_many_are_drawn() -> None:
    """The first samples of a long run are a short run's; block 1 does not depend on block 0."""
    short = draws("reference", study(["mass=±10%"], 100))
    long = draws("reference", study(["mass=±10%"], BLOCK + 5000))
    longer = draws("reference", study(["mass=±10%"], 2 * BLOCK))
    assert np.array_equal(short["mass"], long["mass"][:100])
    assert np.array_equal(long["mass"][BLOCK:], longer["mass"][BLOCK : BLOCK + 5000])


def test_normal_draws_that_break_a_rule_are_redrawn_and_truncate_the_distribution() -> None:
    """rear_weight_fraction 0.6316 with a standard deviation of 0.3: about 11 % of first
    draws fall outside 0-1; every one is redrawn, so the draws follow the truncated normal."""
    s = study(["rear_weight_fraction=±0.3"], 200_000, distribution="normal")
    source = montecarlo.Draws(load_kart("oversteer"), s)
    blocks = [source.block(i) for i in range(s.blocks)]
    f = np.concatenate([b.values["rear_weight_fraction"] for b in blocks])
    assert f.min() > 0 and f.max() < 1
    truncated = stats.truncnorm((0 - 0.6316) / 0.3, (1 - 0.6316) / 0.3, 0.6316, 0.3)
    assert abs(f.mean() - truncated.mean()) < 4 * truncated.std() / math.sqrt(len(f))
    assert stats.kstest(f, truncated.cdf).pvalue > 1e-4
    redrawn = sum(b.redrawn for b in blocks)
    untruncated = stats.norm(0.6316, 0.3)
    outside = untruncated.cdf(0) + untruncated.sf(1)
    assert abs(redrawn / len(f) - outside) < 4 * math.sqrt(outside * (1 - outside) / len(f))


def test_a_study_that_leaves_almost_no_valid_kart_is_refused() -> None:
    s = study(["rear_weight_fraction=±500"], 1000)  # 0.1 % of the draws lie within 0-1
    with pytest.raises(InputError, match="make no valid kart"):
        montecarlo.Draws(load_kart("oversteer"), s).block(0)


# ---- statistics against analytic values --------------------------------------------------


def oversteer_probability(a: float, b: float, c1: float, c2: float, r: float) -> float:
    """P(a C1 > b C2) for C1, C2 uniform within ±r of c1, c2: the ordinary vehicle
    oversteers (K0 < 0), by integrating P(C1 > b C2 / a) over C2."""
    low, high = c1 * (1 - r), c1 * (1 + r)

    def above(c2_value: float) -> float:
        return min(max((high - b * c2_value / a) / (high - low), 0.0), 1.0)

    value, _error = integrate.quad(above, c2 * (1 - r), c2 * (1 + r), limit=200, epsabs=1e-13)
    return float(value) / (2 * r * c2)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_probability_of_oversteer_within_four_standard_errors(cli, seed: int) -> None:
    """The reference kart with C2 = 40 kN/rad is near neutral: a C1 = 16125 N, b C2 = 16000 N."""
    import json

    n = 200_000
    run = cli(
        "montecarlo", "reference", "--set", "rear_cornering_stiffness=40000",
        "--tolerance", "front_cornering_stiffness=±15%",
        "--tolerance", "rear_cornering_stiffness=±15%",
        "--samples", str(n), "--seed", str(seed), "--model", "ordinary", "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    row = next(r for r in json.loads(run.stdout) if r["figure"] == "oversteer@u=15")
    p = oversteer_probability(0.645, 0.4, 25000.0, 40000.0, 0.15)
    assert 0.4 < p < 0.6
    assert abs(row["mean"] - p) < 4 * math.sqrt(p * (1 - p) / n)
    assert row["std"] == pytest.approx(math.sqrt(row["mean"] * (1 - row["mean"]) * n / (n - 1)))


def test_mean_of_k0_within_four_standard_errors(cli) -> None:
    """E[K0] = (m/l)(b E[1/C1] − a E[1/C2]), E[1/C] = ln(hi/lo)/(hi − lo) for uniform C."""
    import json

    n = 100_000
    run = cli(
        "montecarlo", "reference",
        "--tolerance", "front_cornering_stiffness=±20%",
        "--tolerance", "rear_cornering_stiffness=±2000N/rad",
        "--samples", str(n), "--seed", "11", "--model", "kart", "-f", "json",
    )  # fmt: skip
    row = next(r for r in json.loads(run.stdout) if r["figure"] == "understeer_gradient_ordinary")

    def inverse(lo: float, hi: float) -> float:
        return math.log(hi / lo) / (hi - lo)

    m, l, a, b = 165.0, 1.045, 0.645, 0.4  # noqa: E741 - the wheelbase is l
    expected = (m / l) * (b * inverse(20000, 30000) - a * inverse(40000, 44000))
    assert abs(row["mean"] - expected) < 4 * row["std"] / math.sqrt(n)
    assert row["undefined_fraction"] == 0.0


def test_statistics_equal_numpys_on_the_samples_written(cli, tmp_path) -> None:
    """--samples-out gives every sample; numpy's mean, std and quantiles of them are the rows."""
    import json

    import polars as pl

    path = tmp_path / "samples.parquet"
    run = cli(
        "montecarlo", "oversteer",
        "--tolerance", "front_cornering_stiffness=±15%",
        "--tolerance", "rear_cornering_stiffness=±15%",
        "--samples", "150000", "--seed", "5", "--speed", "120km/h",
        "--samples-out", str(path), "-f", "json",
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    frame = pl.read_parquet(path)
    assert frame.height == 2 * 150_000
    for row in json.loads(run.stdout):
        column = frame.filter(pl.col("model") == row["model"])[row["figure"]]
        if column.dtype == pl.Boolean:
            assert row["mean"] == column.mean()
            continue
        x = column.drop_nulls().to_numpy()
        assert row["undefined_fraction"] == 1 - len(x) / 150_000
        if not len(x):
            assert row["mean"] is None
            continue
        assert row["mean"] == pytest.approx(np.mean(x), rel=1e-13)
        assert row["std"] == pytest.approx(np.std(x, ddof=1), rel=1e-10)
        assert [row["p05"], row["p50"], row["p95"]] == list(np.quantile(x, [0.05, 0.5, 0.95]))
