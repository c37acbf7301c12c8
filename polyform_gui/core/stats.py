"""Intervals and paired tests for summaries and figures (numpy + scipy only).

``wilson_interval`` for a success rate (the Wilson score interval: it stays inside [0, 1]
and keeps its coverage near 0 % and 100 %, where the normal approximation collapses to a
zero-width bar); ``t_interval`` for a mean of a few trials (Student's t with n - 1 degrees
of freedom rather than the normal 1.96, which is too narrow below about 30 trials).
Methods run on the same layouts (paired trials, see `experiments`) are compared pair by
pair: McNemar's test on success (the exact binomial test, whatever the number of
discordant pairs), a paired t-test and the Wilcoxon signed-rank test on completion time
(pairs with a zero difference dropped, scipy's ``zero_method="wilcox"``).

Conventions: rates are *fractions* in [0, 1] (multiply by 100 for percent); every
function returns nan where the data cannot say (no trials, one value); intervals of
quantities that cannot be negative (times, lengths, efficiencies) are clipped at 0.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as _st


def _z(confidence: float) -> float:
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence: must be in (0, 1) (got {confidence!r})")
    return float(_st.norm.ppf(0.5 + confidence / 2.0))


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a success rate, as fractions in [0, 1].

    With ``p = successes / n`` and ``z`` the normal quantile of the confidence, the
    interval is centred at ``(p + z^2/2n) / (1 + z^2/n)`` with half-width
    ``z sqrt(p(1-p)/n + z^2/4n^2) / (1 + z^2/n)``; it is exactly 0 (1) at its low (high)
    end when no (every) trial succeeds.

    Parameters
    ----------
    successes : int
        Trials that succeeded, 0 to ``n``.
    n : int
        Trials.
    confidence : float, optional
        In (0, 1); 0.95 by default.

    Returns
    -------
    low, high : float
        The interval's ends as fractions; (nan, nan) for ``n = 0``.

    Raises
    ------
    ValueError
        If ``successes`` is not in 0..n, or ``confidence`` not in (0, 1).

    Examples
    --------
    >>> [round(v, 4) for v in wilson_interval(9, 10)]
    [0.5958, 0.9821]
    >>> low, high = wilson_interval(0, 5)
    >>> low, round(high, 4)
    (0.0, 0.4345)
    """
    if n < 0 or successes < 0 or successes > n:
        raise ValueError(f"successes: must be in 0..n (got {successes} of {n})")
    if n == 0:
        return (math.nan, math.nan)
    z = _z(confidence)
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / denom
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom
    # At p = 0 (p = 1) the bound is exactly 0 (1); rounding would leave 1e-17 off it.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return (low, high)


def t_interval(
    values: Iterable[float],
    confidence: float = 0.95,
    *,
    floor: float | None = 0.0,
) -> tuple[float, float, float]:
    """Mean and Student-t interval of ``values``, non-finite entries dropped.

    The interval is ``mean +- t s / sqrt(n)``, with ``t`` Student's quantile at
    ``(1 + confidence) / 2`` with ``n - 1`` degrees of freedom and ``s`` the sample
    standard deviation.

    Parameters
    ----------
    values : iterable of float
        The sample.
    confidence : float, optional
        In (0, 1); 0.95 by default.
    floor : float or None, optional, keyword-only
        Both bounds are clipped at this (default 0, for times and lengths); None for
        signed quantities such as paired differences.

    Returns
    -------
    mean, low, high : float
        One value gives ``(value, nan, nan)``, none gives nan throughout.

    Raises
    ------
    ValueError
        If ``confidence`` is not in (0, 1).

    Examples
    --------
    >>> [round(v, 4) for v in t_interval([1, 2, 3, 4])]
    [2.5, 0.4457, 4.5543]
    >>> [round(v, 4) for v in t_interval([-1, -2, 1], floor=None)]
    [-0.6667, -4.4612, 3.1279]
    >>> t_interval([5.0])
    (5.0, nan, nan)
    """
    _z(confidence)  # checks the confidence
    x = np.asarray(list(values), dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return (math.nan, math.nan, math.nan)
    mean = float(x.mean())
    if x.size == 1:
        return (mean, math.nan, math.nan)
    half = float(_st.t.ppf(0.5 + confidence / 2.0, x.size - 1)) * float(x.std(ddof=1))
    half /= math.sqrt(x.size)
    low, high = mean - half, mean + half
    if floor is not None:
        low, high = max(floor, low), max(floor, high)
    return (mean, low, high)


@dataclass(frozen=True)
class McNemar:
    """McNemar's test on paired successes of methods a and b.

    Attributes
    ----------
    pairs : int
        Pairs compared.
    a_only : int
        Pairs where a succeeded and b failed.
    b_only : int
        Pairs where b succeeded and a failed.
    p_value : float
        Two-sided p-value of the exact binomial test.
    """

    pairs: int
    a_only: int  # pairs where a succeeded and b failed
    b_only: int  # pairs where b succeeded and a failed
    p_value: float


def mcnemar(a_success: Sequence[bool], b_success: Sequence[bool]) -> McNemar:
    """McNemar's test: do a and b succeed equally often on the same layouts?

    Only the discordant pairs count. The p-value is the exact two-sided binomial test of
    ``a_only`` out of ``a_only + b_only`` at 1/2 (`scipy.stats.binomtest`), however many
    discordant pairs there are: no chi-square approximation. No discordant pair gives
    p = 1.

    Parameters
    ----------
    a_success, b_success : sequence of bool
        Whether a, and b, succeeded on each layout, in the same order.

    Returns
    -------
    McNemar
        The counts and the p-value.

    Raises
    ------
    ValueError
        If the two sequences differ in length.

    Examples
    --------
    Three layouts only a solved, none only b solved: exact, p = 2 / 2**3:

    >>> mcnemar([True, True, True, False], [False, False, False, False])
    McNemar(pairs=4, a_only=3, b_only=0, p_value=0.25)
    >>> round(mcnemar([True] * 30 + [False] * 10, [False] * 30 + [True] * 10).p_value, 5)
    0.00222
    """
    a = np.asarray(a_success, dtype=bool)
    b = np.asarray(b_success, dtype=bool)
    if a.shape != b.shape:
        raise ValueError(f"mcnemar: {a.size} and {b.size} results are not pairs")
    n10, n01 = int(np.sum(a & ~b)), int(np.sum(~a & b))
    k = n10 + n01
    if k == 0:
        return McNemar(int(a.size), n10, n01, 1.0)
    p = float(_st.binomtest(n10, k, 0.5).pvalue)
    return McNemar(int(a.size), n10, n01, min(1.0, p))


@dataclass(frozen=True)
class PairedDifference:
    """a - b over pairs where both have a value: mean with its t interval, and p-values.

    Attributes
    ----------
    pairs : int
        Pairs where both have a value.
    mean, low, high : float
        The mean difference and its Student-t interval (not clipped).
    t_p_value : float
        The paired t-test's p-value (`scipy.stats.ttest_rel`).
    wilcoxon_p_value : float
        The Wilcoxon signed-rank test's p-value (`scipy.stats.wilcoxon`), zero
        differences dropped.
    """

    pairs: int
    mean: float
    low: float
    high: float
    t_p_value: float  # paired t-test (scipy.stats.ttest_rel)
    wilcoxon_p_value: float  # Wilcoxon signed-rank (scipy.stats.wilcoxon), zeros dropped


def paired_difference(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, confidence: float = 0.95
) -> PairedDifference:
    """Compare paired values of a and b (e.g. completion times on the same layouts).

    Pairs with a nan on either side (a failed run has no completion time) are dropped.
    Differences that are all equal have no spread: p = 1 when they are 0, else 0.

    Parameters
    ----------
    a, b : sequence of float or numpy.ndarray
        The paired values, in the same order.
    confidence : float, optional
        Of the interval; 0.95 by default.

    Returns
    -------
    PairedDifference
        The mean of ``a - b`` with its interval and both tests' p-values (nan with fewer
        than two pairs).

    Raises
    ------
    ValueError
        If ``a`` and ``b`` differ in length.

    Examples
    --------
    >>> d = paired_difference([5, 6, 7, float("nan")], [4, 4, 6, 1])
    >>> d.pairs, round(d.mean, 4), round(d.low, 4), round(d.high, 4)
    (3, 1.3333, -0.1009, 2.7676)
    >>> round(d.t_p_value, 4), d.wilcoxon_p_value
    (0.0572, 0.25)
    """
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.shape != y.shape:
        raise ValueError(f"paired_difference: {x.size} and {y.size} values are not pairs")
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    d = x - y
    mean, low, high = t_interval(d, confidence, floor=None)
    if d.size < 2:
        return PairedDifference(int(d.size), mean, low, high, math.nan, math.nan)
    if np.all(d == d[0]):
        p = 1.0 if d[0] == 0 else 0.0
        return PairedDifference(int(d.size), mean, low, high, p, p)
    t_p = float(_st.ttest_rel(x, y).pvalue)
    nz = d[d != 0]
    w_p = float(_st.wilcoxon(nz).pvalue) if nz.size else 1.0
    return PairedDifference(int(d.size), mean, low, high, t_p, w_p)
