"""Intervals against independent computations: scipy's own Wilson interval and hand values."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from polyform_gui.core.stats import t_interval, wilson_interval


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
