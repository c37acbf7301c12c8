"""Assignment: Heap order, exhaustive and exact solvers, baselines, against independent answers."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

from polyform_gui.core.assignment import (
    HEAP_LIMIT,
    HeapSearch,
    assign,
    heap_permutation_table,
    heap_permutations,
    heap_trace,
    least_power,
    minimum_time,
)

# A 500 x 500 case with a known answer from a peer project (tests/data/README.md).
REFERENCE = Path(__file__).resolve().parents[1] / "data" / "tswap-den520d-08-cost.npz"
RTOL = 1e-9


# ------------------------------------------------------------------ independent answers


def textbook_heap(n: int) -> list[tuple[int, ...]]:
    """Heap's algorithm, recursive form (Sedgewick 1977), written out independently."""
    a = list(range(n))
    out: list[tuple[int, ...]] = []

    def generate(k: int) -> None:
        if k <= 1:
            out.append(tuple(a))
            return
        for i in range(k - 1):
            generate(k - 1)
            j = i if k % 2 == 0 else 0
            a[j], a[k - 1] = a[k - 1], a[j]
        generate(k - 1)

    generate(n)
    return out


def brute(
    cost: np.ndarray, objective: str, order: list[tuple[int, ...]]
) -> tuple[float, float, int]:
    """Best (sum, max, position in `order`) by enumeration, with the documented tie rules."""
    n = cost.shape[0]
    rows = range(n)
    sums = [math.fsum(cost[i, p[i]] for i in rows) for p in order]
    maxs = [max((cost[i, p[i]] for i in rows), default=0.0) for p in order]
    if objective == "sum":
        s0 = min(sums)
        ties = [k for k, s in enumerate(sums) if s <= s0 + RTOL * s0]
        m0 = min(maxs[k] for k in ties)
        k = next(k for k in ties if maxs[k] == m0)
    else:
        m0 = min(maxs)
        ties = [k for k, m in enumerate(maxs) if m == m0]
        s0 = min(sums[k] for k in ties)
        k = next(k for k in ties if sums[k] <= s0 + RTOL * s0)
    return sums[k], maxs[k], k


def bottleneck_dfs(cost: np.ndarray) -> float:
    """Minimum-time value by binary search over thresholds with Kuhn's augmenting paths."""
    n = cost.shape[0]
    levels = np.unique(cost)

    def perfect(t: float) -> bool:
        adj = [np.flatnonzero(cost[i] <= t).tolist() for i in range(n)]
        owner = [-1] * n

        def augment(i: int, seen: list[bool]) -> bool:
            for g in adj[i]:
                if not seen[g]:
                    seen[g] = True
                    if owner[g] < 0 or augment(owner[g], seen):
                        owner[g] = i
                        return True
            return False

        return all(augment(i, [False] * n) for i in range(n))

    lo, hi = 0, levels.size - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if perfect(float(levels[mid])):
            hi = mid
        else:
            lo = mid + 1
    return float(levels[lo])


def polygon_cost(rng: np.random.Generator, n: int, rounded: bool = False) -> np.ndarray:
    """Distances from random robots to a regular n-gon's vertices: many near and exact ties."""
    ang = 2 * np.pi * np.arange(n) / n
    goals = np.c_[np.cos(ang), np.sin(ang)] * 3.0
    robots = rng.integers(-3, 4, size=(n, 2)).astype(float)
    robots[: n // 2] = 0.0  # robots at the centre are equidistant from every vertex
    c = np.linalg.norm(robots[:, None, :] - goals[None, :, :], axis=2)
    return np.rint(c) if rounded else c


def kinds(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    return [
        rng.random((n, n)),
        polygon_cost(rng, n),
        polygon_cost(rng, n, rounded=True),
        rng.integers(0, 3, size=(n, n)).astype(float),
        np.full((n, n), 2.5),
    ]


# ------------------------------------------------------------------------- Heap order


def test_heap_order_n3_by_hand() -> None:
    expected = [(0, 1, 2), (1, 0, 2), (2, 0, 1), (0, 2, 1), (1, 2, 0), (2, 1, 0)]
    assert list(heap_permutations(3)) == expected
    assert heap_permutation_table(3).tolist() == [list(p) for p in expected]


@pytest.mark.parametrize("n", range(0, 8))
def test_generator_matches_textbook_recursion(n: int) -> None:
    assert list(heap_permutations(n)) == textbook_heap(n)


def test_n0_and_n1() -> None:
    assert list(heap_permutations(0)) == [()]
    assert list(heap_permutations(1)) == [(0,)]
    assert heap_permutation_table(0).shape == (1, 0)


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 7))
def test_heap_permutations_distinct_one_swap_apart(n: int) -> None:
    perms = list(heap_permutations(n))
    assert len(perms) == math.factorial(n)
    assert len(set(perms)) == len(perms)
    assert all(sorted(p) == list(range(n)) for p in perms)
    assert perms[0] == tuple(range(n))
    for p, q in itertools.pairwise(perms):
        assert sum(a != b for a, b in zip(p, q, strict=True)) == 2


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_table_ranges_agree_with_generator(data: st.DataObject) -> None:
    n = data.draw(st.integers(0, 8))
    total = math.factorial(n)
    start = data.draw(st.integers(0, total))
    stop = data.draw(st.integers(start, total))
    table = heap_permutation_table(n, start, stop)
    assert table.shape == (stop - start, n)
    assert table.dtype == np.intp
    expected = list(itertools.islice(heap_permutations(n), start, stop))
    assert [tuple(r) for r in table.tolist()] == expected


def test_table_random_access_large_n() -> None:
    start = 300_000
    rows = heap_permutation_table(9, start, start + 50)
    expected = list(itertools.islice(heap_permutations(9), start, start + 50))
    assert [tuple(r) for r in rows.tolist()] == expected
    # far beyond what the generator can reach: check the one-swap structure instead
    rows = heap_permutation_table(12, 123_456_789, 123_456_792)
    for p in rows:
        assert sorted(p.tolist()) == list(range(12))
    assert all((a != b).sum() == 2 for a, b in itertools.pairwise(rows))
    assert heap_permutation_table(12, math.factorial(12) - 1).shape == (1, 12)


def test_table_rejects_bad_range() -> None:
    with pytest.raises(ValueError, match="stop=7"):
        heap_permutation_table(3, 0, 7)
    with pytest.raises(ValueError, match="-1"):
        heap_permutation_table(-1)


# ----------------------------------------------------------- brute force, both methods


@pytest.mark.parametrize("n", range(1, 9))
def test_against_brute_force(n: int) -> None:
    rng = np.random.default_rng(100 + n)
    order = textbook_heap(n)
    matrices = kinds(rng, n) if n < 8 else kinds(rng, n)[1:3]
    for c in matrices:
        for objective in ("sum", "max"):
            s, m, k = brute(c, objective, order)
            heap = assign(c, objective, "heap")
            exact = assign(c, objective, "exact")
            assert heap.candidates_evaluated == math.factorial(n)
            assert tuple(heap.goal_of.tolist()) == order[k], (objective, c)
            for a in (heap, exact):
                assert a.max_cost == m, (a.method, objective, c)
                assert a.sum_cost == pytest.approx(s, rel=RTOL, abs=0)
                assert sorted(a.goal_of.tolist()) == list(range(n))
                assert a.objective == objective


@settings(max_examples=40, deadline=None)
@given(
    st.integers(1, 6).flatmap(
        lambda n: st.lists(
            st.lists(st.integers(0, 4) | st.floats(0, 10, allow_nan=False), min_size=n, max_size=n),
            min_size=n,
            max_size=n,
        )
    )
)
def test_heap_and_exact_agree(rows: list[list[float]]) -> None:
    c = np.array(rows, dtype=float)
    for objective in ("sum", "max"):
        heap = assign(c, objective, "heap")
        exact = assign(c, objective, "exact")
        assert exact.max_cost == heap.max_cost
        assert exact.sum_cost == pytest.approx(heap.sum_cost, rel=RTOL, abs=0)


def test_convenience_names() -> None:
    c = np.random.default_rng(3).random((5, 5))
    assert least_power(c).sum_cost == assign(c, "sum").sum_cost
    assert minimum_time(c, "exact").max_cost == assign(c, "max").max_cost


# ------------------------------------------------------------------ large n, exact only


@pytest.mark.parametrize("n", [50, 200])
def test_exact_sum_matches_scipy(n: int) -> None:
    c = np.random.default_rng(n).random((n, n))
    r, g = linear_sum_assignment(c)
    ours = assign(c, "sum", "exact")
    assert ours.sum_cost == pytest.approx(c[r, g].sum(), rel=1e-12)
    assert ours.max_cost <= c[r, g].max()


def test_exact_sum_tie_break_on_integer_costs() -> None:
    c = np.random.default_rng(7).integers(0, 4, size=(60, 60)).astype(float)
    r, g = linear_sum_assignment(c)
    ours = assign(c, "sum", "exact")
    assert ours.sum_cost == c[r, g].sum()
    # no min-sum assignment has a smaller maximum: forbid >= ours.max_cost and fail
    below = np.where(c < ours.max_cost, c, np.inf)
    try:
        r2, g2 = linear_sum_assignment(below)
    except ValueError:
        return
    assert below[r2, g2].sum() > ours.sum_cost


@pytest.mark.parametrize("seed", [0, 1])
def test_exact_max_matches_independent_bottleneck(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for c in (rng.random((30, 30)), rng.integers(0, 20, size=(30, 30)).astype(float)):
        ours = assign(c, "max", "exact")
        assert ours.max_cost == bottleneck_dfs(c)
        # and the smallest sum under that maximum
        r, g = linear_sum_assignment(np.where(c <= ours.max_cost, c, np.inf))
        assert ours.sum_cost == pytest.approx(c[r, g].sum(), rel=1e-12)


def test_reference_case_from_peer_project() -> None:
    c = np.load(REFERENCE)["C"].astype(float)
    assert c.shape == (500, 500)
    fast = assign(c, "max", "exact")
    assert (fast.max_cost, fast.sum_cost) == (40.0, 7288.0)
    power = assign(c, "sum", "exact")
    assert power.sum_cost == 7278.0
    assert power.max_cost <= 197.0


# -------------------------------------------------------------------------- baselines


def test_cluster_matching_farthest_first_nearest_free() -> None:
    c = np.array(
        [
            [1.0, 2.0, 9.0],  # nearest goal 1.0
            [5.0, 6.0, 7.0],  # nearest goal 5.0: moves first, takes goal 0
            [1.0, 3.0, 3.0],  # nearest goal 1.0, tie with robot 0, moves after it
        ]
    )
    a = assign(c, method="cluster-matching")
    assert a.order == (1, 0, 2)
    assert a.goal_of.tolist() == [1, 0, 2]
    assert (a.sum_cost, a.max_cost) == (2.0 + 5.0 + 3.0, 5.0)
    assert a.objective == "" and a.method == "cluster-matching"


def test_greedy_takes_cheapest_pairs_first() -> None:
    c = np.array([[1.0, 0.0, 5.0], [0.0, 4.0, 4.0], [2.0, 0.0, 3.0]])
    a = assign(c, method="greedy")
    # zeros at (0,1), (1,0), (2,1): the row-major first two win, robot 2 gets goal 2
    assert a.goal_of.tolist() == [1, 0, 2]
    assert a.order is None and a.objective == ""


@pytest.mark.parametrize("method", ["cluster-matching", "greedy"])
def test_baselines_are_permutations_not_better_than_optimum(method: str) -> None:
    rng = np.random.default_rng(11)
    for c in kinds(rng, 7):
        a = assign(c, method=method)
        assert sorted(a.goal_of.tolist()) == list(range(7))
        assert a.sum_cost >= assign(c, "sum").sum_cost * (1 - RTOL)
        assert a.max_cost >= assign(c, "max").max_cost


# ------------------------------------------------------------------------- HeapSearch


def test_heap_search_steps_in_heap_order() -> None:
    rng = np.random.default_rng(5)
    c = polygon_cost(rng, 5, rounded=True)
    order = textbook_heap(5)
    search = HeapSearch(c)
    assert (search.n, search.total, search.index) == (5, 120, 0)
    for k in range(search.total):
        assert search.index == k
        perm, s, m = search.candidate(search.index)
        assert perm == order[k]
        assert s == math.fsum(c[i, perm[i]] for i in range(5))
        assert m == max(c[i, perm[i]] for i in range(5))
        for objective, best in (("sum", search.best_sum()), ("max", search.best_max())):
            bs, bm, bk = brute(c, objective, order[: k + 1])
            assert best == (bk, bs, bm)
        search.step()
    assert search.index == search.total - 1  # step stops at the last candidate


def test_heap_search_jump_reset_and_trace() -> None:
    c = np.random.default_rng(6).random((7, 7))
    search = HeapSearch(c)
    search.jump(4000)
    assert search.best_sum()[0] == int(search.trace.best_sum_index[4000])
    assert search.best_max() == (
        brute(c, "max", textbook_heap(7)[:4001])[2],
        *brute(c, "max", textbook_heap(7)[:4001])[:2],
    )
    search.step(-10)
    assert search.index == 3990
    search.reset()
    assert search.index == 0 and search.best_sum()[0] == 0
    with pytest.raises(IndexError):
        search.jump(5040)
    final = search.trace
    assert final.sums.shape == (5040,)
    assert int(final.best_sum_index[-1]) == brute(c, "sum", textbook_heap(7))[2]


def test_heap_trace_matches_brute_prefixes() -> None:
    rng = np.random.default_rng(8)
    for c in kinds(rng, 4):
        order = textbook_heap(4)
        trace = heap_trace(c)
        brute_sums = [sum(c[i, p[i]] for i in range(4)) for p in order]
        np.testing.assert_allclose(trace.sums, brute_sums, rtol=1e-12)
        np.testing.assert_array_equal(
            trace.maxs, [max(c[i, p[i]] for i in range(4)) for p in order]
        )
        for k in range(len(order)):
            assert trace.best_sum_index[k] == brute(c, "sum", order[: k + 1])[2]
            assert trace.best_max_index[k] == brute(c, "max", order[: k + 1])[2]


# ----------------------------------------------------------------------------- errors


def test_heap_refuses_large_n() -> None:
    c = np.ones((HEAP_LIMIT + 1, HEAP_LIMIT + 1))
    with pytest.raises(ValueError, match="exact"):
        assign(c, method="heap")
    with pytest.raises(ValueError, match="exact"):
        HeapSearch(c)
    assert assign(c, method="exact").sum_cost == HEAP_LIMIT + 1


@pytest.mark.parametrize(
    ("cost", "match"),
    [
        (np.ones((3, 4)), r"shape \(3, 4\)"),
        (np.ones(3), r"shape \(3,\)"),
        (np.array([[0.0, 1.0], [1.0, np.nan]]), r"NaN at \[1, 1\]"),
        (np.array([[0.0, np.inf], [1.0, 1.0]]), r"inf at \[0, 1\]"),
        (np.array([[0.0, 1.0], [-0.5, 1.0]]), r"-0.5 at \[1, 0\]"),
        (np.array([["a", "b"], ["c", "d"]]), "dtype"),
    ],
)
def test_bad_cost_names_the_problem(cost: np.ndarray, match: str) -> None:
    for method in ("heap", "exact"):
        with pytest.raises(ValueError, match=match):
            assign(cost, "sum", method)


def test_unknown_objective_or_method() -> None:
    c = np.ones((2, 2))
    with pytest.raises(ValueError, match="'time'"):
        assign(c, "time")
    with pytest.raises(ValueError, match="'hungarian'"):
        assign(c, "sum", "hungarian")


def test_empty_and_single() -> None:
    for method in ("heap", "exact", "cluster-matching", "greedy"):
        a = assign(np.zeros((0, 0)), method=method)
        assert a.goal_of.shape == (0,) and a.sum_cost == 0.0
        b = assign([[3.0]], "max", method)
        assert b.goal_of.tolist() == [0] and (b.sum_cost, b.max_cost) == (3.0, 3.0)
