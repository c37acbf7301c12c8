"""Confidence intervals for summaries and figures (numpy + scipy only).

``wilson_interval`` for a success rate (the Wilson score interval: it stays inside [0, 1]
and keeps its coverage near 0 % and 100 %, where the normal approximation collapses to a
zero-width bar); ``t_interval`` for a mean of a few trials (Student's t with n - 1 degrees
of freedom rather than the normal 1.96, which is too narrow below about 30 trials).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from scipy import stats as _st


def _check_confidence(confidence: float) -> None:
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence: must be in (0, 1) (got {confidence!r})")


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval ``(low, high)`` of a proportion, both in [0, 1].

    NaN for both when ``n`` is 0 (no trials, no rate).
    """
    _check_confidence(confidence)
    if n < 0 or not 0 <= successes <= max(n, 0):
        raise ValueError(f"successes: must be in 0..n (got {successes} of {n})")
    if n == 0:
        return (math.nan, math.nan)
    z = float(_st.norm.ppf(0.5 + confidence / 2.0))
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / denom
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom
    # The formula gives exactly 0 or 1 at the extremes in exact arithmetic.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return (low, high)


def t_interval(values: Iterable[float], confidence: float = 0.95) -> tuple[float, float, float]:
    """``(mean, low, high)``: the mean of ``values`` and its Student-t interval.

    Non-finite values are dropped. With no values all three are NaN; with one value the
    interval is NaN (no spread to estimate) and the mean is that value.
    """
    _check_confidence(confidence)
    x = np.asarray(list(values), dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return (math.nan, math.nan, math.nan)
    mean = float(x.mean())
    if x.size == 1:
        return (mean, math.nan, math.nan)
    sem = float(x.std(ddof=1)) / math.sqrt(x.size)
    half = float(_st.t.ppf(0.5 + confidence / 2.0, df=x.size - 1)) * sem
    return (mean, mean - half, mean + half)
