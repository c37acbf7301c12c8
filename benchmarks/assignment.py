"""Assignment solvers measured side by side, answers checked equal.

    python benchmarks/assignment.py

Each line is one ratio measured in this run (best of a few repeats, time.perf_counter):
the vectorised Heap scan against a plain-Python loop over itertools.permutations, the
exact solvers against the Heap scan, and the exact solvers against a direct call of
scipy.optimize.linear_sum_assignment.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from typing import TypeVar

import numpy as np
from scipy.optimize import linear_sum_assignment

from polyform_gui.core.assignment import assign

T = TypeVar("T")
SEED = 20240601


def best_of(fn: Callable[[], T], repeats: int) -> tuple[float, T]:
    """Smallest wall time over repeats, and the last result."""
    best = math.inf
    result: T
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def python_loop(cost: np.ndarray) -> tuple[float, float]:
    """Least-power sum and minimum-time maximum by a plain loop over all n! permutations."""
    rows = cost.tolist()
    n = len(rows)
    best_sum = math.inf
    best_max = math.inf
    for p in itertools.permutations(range(n)):
        vals = [rows[i][p[i]] for i in range(n)]
        s = sum(vals)
        m = max(vals)
        best_sum = min(best_sum, s)
        best_max = min(best_max, m)
    return best_sum, best_max


def heap_both(cost: np.ndarray) -> tuple[float, float]:
    return assign(cost, "sum", "heap").sum_cost, assign(cost, "max", "heap").max_cost


def exact_both(cost: np.ndarray) -> tuple[float, float]:
    return assign(cost, "sum", "exact").sum_cost, assign(cost, "max", "exact").max_cost


def scipy_sum(cost: np.ndarray) -> float:
    r, c = linear_sum_assignment(cost)
    return float(cost[r, c].sum())


def same(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return math.isclose(a[0], b[0], rel_tol=1e-9) and a[1] == b[1]


def main() -> None:
    rng = np.random.default_rng(SEED)

    for n in (8, 9, 10):
        cost = rng.random((n, n))
        t_vec, ans_vec = best_of(lambda c=cost: heap_both(c), 3)
        t_py, ans_py = best_of(lambda c=cost: python_loop(c), 1 if n == 10 else 2)
        assert same(ans_vec, ans_py), (n, ans_vec, ans_py)
        print(
            f"heap n={n}: vectorised {t_vec:.3f} s, python loop {t_py:.2f} s, "
            f"ratio {t_py / t_vec:.0f}x (same answer, both objectives)"
        )

    cost = rng.random((10, 10))
    t_heap, ans_heap = best_of(lambda: heap_both(cost), 3)
    t_exact, ans_exact = best_of(lambda: exact_both(cost), 5)
    assert same(ans_heap, ans_exact), (ans_heap, ans_exact)
    print(
        f"exact vs heap n=10: exact {t_exact * 1e3:.2f} ms, heap {t_heap:.3f} s, "
        f"ratio {t_heap / t_exact:.0f}x (same answer, both objectives)"
    )

    for n in (100, 1000):
        cost = rng.random((n, n))
        reps = 7 if n == 100 else 5
        t_scipy, s_scipy = best_of(lambda c=cost: scipy_sum(c), reps)
        t_sum, a_sum = best_of(lambda c=cost: assign(c, "sum", "exact"), reps)
        assert math.isclose(a_sum.sum_cost, s_scipy, rel_tol=1e-12), (a_sum.sum_cost, s_scipy)
        print(
            f"exact min-sum n={n}: ours {t_sum * 1e3:.1f} ms, scipy LSA {t_scipy * 1e3:.1f} ms, "
            f"ratio {t_sum / t_scipy:.2f}x (goal <= 1.5x; same sum)"
        )
        t_max, a_max = best_of(lambda c=cost: assign(c, "max", "exact"), reps)
        # The check: no assignment keeps every cost below our maximum.
        below = np.where(cost < a_max.max_cost, cost, np.inf)
        try:
            linear_sum_assignment(below)
            raise AssertionError("a smaller maximum exists")
        except ValueError:
            pass
        print(
            f"exact min-max n={n}: ours {t_max * 1e3:.1f} ms, scipy LSA (min-sum) "
            f"{t_scipy * 1e3:.1f} ms, ratio {t_max / t_scipy:.2f}x (goal <= 10x; max verified)"
        )


if __name__ == "__main__":
    main()
