"""Intervals against independent computations: scipy's own Wilson interval and hand values."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from polyform_gui.core import stats as pstats
from polyform_gui.core.stats import t_interval, wilson_interval

sst = stats  # scipy.stats, in the paired-test cases below


@pytest.mark.parametrize(("k", "n"), [(0, 10), (1, 10), (7, 10), (10, 10), (197, 200), (0, 1)])
@pytest.mark.parametrize("confidence", [0.9, 0.95, 0.99])
def test_wilson_matches_scipy_binomtest(k: int, n: int, confidence: float) -> None:
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    low, high = wilson_interval(k, n, confidence)
    assert low == pytest.approx(ci.low, abs=1e-12)
    assert high == pytest.approx(ci.high, abs=1e-12)
    assert 0.0 <= low <= k / n <= high <= 1.0


def test_wilson_by_hand_for_eight_of_ten() -> None:
    # z = 1.959964; centre = (0.8 + z^2/20) / (1 + z^2/10); half as in Wilson (1927).
    z = 1.959963984540054
    centre = (0.8 + z * z / 20) / (1 + z * z / 10)
    half = z * math.sqrt(0.8 * 0.2 / 10 + z * z / 400) / (1 + z * z / 10)
    assert wilson_interval(8, 10) == pytest.approx((centre - half, centre + half))
    assert wilson_interval(8, 10) == pytest.approx((0.4901625, 0.9433178), abs=1e-7)


def test_wilson_edge_cases() -> None:
    assert all(math.isnan(v) for v in wilson_interval(0, 0))
    assert wilson_interval(5, 5)[1] == 1.0 and wilson_interval(0, 5)[0] == 0.0
    with pytest.raises(ValueError, match="successes"):
        wilson_interval(6, 5)
    with pytest.raises(ValueError, match="confidence"):
        wilson_interval(1, 5, 1.0)


def test_t_interval_by_hand() -> None:
    values = [2.0, 4.0, 4.0, 5.0, 10.0]  # mean 5, sample sd sqrt(9) = 3
    mean, low, high = t_interval(values)
    t_975_4 = 2.7764451051977987  # tables: t(0.975, 4 df)
    half = t_975_4 * 3.0 / math.sqrt(5)
    assert (mean, low, high) == pytest.approx((5.0, 5.0 - half, 5.0 + half), rel=1e-12)


def test_t_interval_matches_scipy_interval_and_is_wider_than_normal() -> None:
    x = np.random.default_rng(3).normal(10.0, 2.0, size=12)
    mean, low, high = t_interval(x, 0.9)
    ref = stats.t.interval(0.9, df=11, loc=x.mean(), scale=stats.sem(x))
    assert (low, high) == pytest.approx(ref, rel=1e-12) and mean == pytest.approx(x.mean())
    normal = 1.6448536269514722 * stats.sem(x)
    assert high - mean > normal


def test_t_interval_small_samples() -> None:
    assert all(math.isnan(v) for v in t_interval([]))
    mean, low, high = t_interval([3.0, math.nan])
    assert mean == 3.0 and math.isnan(low) and math.isnan(high)


def test_t_interval_two_trials_is_wide() -> None:
    # Two completion times 5.0 and 7.6: s = 2.6/sqrt(2), s/sqrt(n) = 1.3; t(0.975, 1) = 12.7062.
    # The normal interval said 6.30 +- 2.55; the t interval is +-16.52, clipped at 0 below.
    mean, lo, hi = pstats.t_interval([5.0, 7.6])
    assert mean == pytest.approx(6.3)
    assert hi == pytest.approx(6.3 + 12.7062047 * 1.3, abs=1e-6)
    assert lo == 0.0
    mean, lo, hi = pstats.t_interval([5.0, 7.6], floor=None)
    assert lo == pytest.approx(6.3 - 12.7062047 * 1.3, abs=1e-6)


def test_mcnemar_exact_small_counts() -> None:
    # a wins 6 discordant pairs, b wins 1: exact two-sided binomial of 6 out of 7 at 1/2
    # = 2 * (C(7,6) + C(7,7)) / 2^7 = 16/128.
    a = [True] * 6 + [False] * 1 + [True] * 10 + [False] * 3
    b = [False] * 6 + [True] * 1 + [True] * 10 + [False] * 3
    res = pstats.mcnemar(a, b)
    assert (res.a_only, res.b_only, res.pairs) == (6, 1, 20)
    assert res.p_value == pytest.approx(16 / 128)
    assert res.p_value == pytest.approx(sst.binomtest(6, 7, 0.5).pvalue)
    assert pstats.mcnemar([True, False], [True, False]).p_value == 1.0


def test_mcnemar_is_exact_however_many_discordant_pairs() -> None:
    # 30 against 10: the two-sided binomial tail 2 * sum_{k <= 10} C(40, k) / 2^40, by
    # exact integer arithmetic, not the chi-square approximation (0.00266)
    a = [True] * 30 + [False] * 10
    b = [False] * 30 + [True] * 10
    res = pstats.mcnemar(a, b)
    tail = 2 * sum(math.comb(40, k) for k in range(11)) / 2**40
    assert res.p_value == pytest.approx(tail, rel=1e-12)
    assert res.p_value == pytest.approx(0.0022214, abs=1e-6)
    chi = (abs(30 - 10) - 1) ** 2 / 40
    assert abs(res.p_value - math.erfc(math.sqrt(chi / 2))) > 1e-4
    for n10, n01 in ((24, 1), (25, 0), (13, 12), (60, 41), (3, 97)):
        r = pstats.mcnemar([True] * n10 + [False] * n01, [False] * n10 + [True] * n01)
        assert r.p_value == pytest.approx(sst.binomtest(n10, n10 + n01, 0.5).pvalue, rel=1e-12)


def test_paired_difference_matches_scipy() -> None:
    rng = np.random.default_rng(8)
    a = rng.normal(6.0, 1.0, size=25)
    b = a - 0.4 + rng.normal(0.0, 0.5, size=25)
    a[3] = math.nan  # a failed run has no time: the pair is dropped
    res = pstats.paired_difference(a, b)
    keep = np.isfinite(a)
    assert res.pairs == 24
    assert res.t_p_value == pytest.approx(sst.ttest_rel(a[keep], b[keep]).pvalue)
    assert res.wilcoxon_p_value == pytest.approx(sst.wilcoxon(a[keep] - b[keep]).pvalue)
    d = a[keep] - b[keep]
    half = sst.t.ppf(0.975, d.size - 1) * d.std(ddof=1) / math.sqrt(d.size)
    assert (res.mean, res.low, res.high) == pytest.approx(
        (d.mean(), d.mean() - half, d.mean() + half)
    )


def test_paired_difference_degenerate() -> None:
    res = pstats.paired_difference([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    assert res.t_p_value == 1.0 and res.wilcoxon_p_value == 1.0
    res = pstats.paired_difference([1.0], [2.0])
    assert res.pairs == 1 and math.isnan(res.t_p_value)
