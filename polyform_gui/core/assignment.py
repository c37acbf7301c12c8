"""Goal assignment: Heap's permutation scan (eqs. 23-25, 37-38), exact solvers, baselines.

Convention. A permutation ``p`` sends robot ``i`` to goal ``p[i]``; ``C[i, g]`` is the
distance of eq. 22 from robot ``i`` to goal ``g``. The paper's k-th scan value
``S_k = [p_..]`` (eq. 23) is the row of per-robot distances ``[C[0, p[0]], ..., C[n-1,
p[n-1]]]`` for the k-th permutation ``p`` in Heap order, so that

* least power (eq. 24-25): minimise ``L_sum = sum_i C[i, p[i]]``, objective ``"sum"``;
* minimum time (eq. 37-38): minimise ``L_max = max_i C[i, p[i]]``, objective ``"max"``.

Tie rules, shared by every method so that ``"heap"`` and ``"exact"`` report the same
``(sum_cost, max_cost)``:

* ``"sum"``: the smallest sum, then the smallest maximum, then the first in Heap order;
* ``"max"``: the smallest maximum, then the smallest sum, then the first in Heap order.

A maximum is one entry of ``C``, so maxima are compared exactly. A sum is rounded in
floating point differently by every summation order, so sums are compared after rounding
to ``SUM_BITS`` = 30 significant bits (a relative 2**-30, about 1e-9): two assignments
whose sums agree to that precision are a tie. ``sum_cost`` itself is reported correctly
rounded (``math.fsum``), whatever method found the assignment.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csr_array
from scipy.sparse.csgraph import maximum_bipartite_matching

__all__ = [
    "HEAP_LIMIT",
    "METHODS",
    "OBJECTIVES",
    "SUM_BITS",
    "TRACE_LIMIT",
    "Assignment",
    "HeapSearch",
    "HeapTrace",
    "assign",
    "heap_permutation_table",
    "heap_permutations",
    "heap_trace",
    "least_power",
    "minimum_time",
]

HEAP_LIMIT: int = 11
"""Largest number of robots the exhaustive Heap scan accepts (11! = 39 916 800)."""

TRACE_LIMIT: int = 10
"""Largest n for which a full :class:`HeapTrace` is kept in memory (10!: about 90 MB)."""

SUM_BITS: int = 30
"""Significant bits kept when sums are compared for ties (relative 2**-30)."""

OBJECTIVES: tuple[str, ...] = ("sum", "max")
METHODS: tuple[str, ...] = ("heap", "exact", "cluster-matching", "greedy", "capt")

# Rows of the permutation table handled at once by the vectorised scan; keeps the
# working set of one chunk to a few tens of MB whatever n is.
_CHUNK_ROWS = 1 << 21

IntArray = NDArray[np.intp]
FloatArray = NDArray[np.float64]


# --------------------------------------------------------------------------- Heap order


def heap_permutations(n: int) -> Iterator[tuple[int, ...]]:
    """Yield all ``n!`` permutations of ``range(n)`` in Heap's order (iterative form).

    The first is the identity and each next one differs from the previous by one swap:
    at level ``i`` the swap is ``a[0] <-> a[i]`` for even ``i`` and ``a[c[i]] <-> a[i]``
    for odd ``i``, ``c`` being the loop counters of the non-recursive algorithm.

    Parameters
    ----------
    n : int
        A non-negative whole number.

    Yields
    ------
    tuple of int
        Each permutation, ``p[i]`` being the goal of robot ``i``.

    Raises
    ------
    ValueError
        If ``n`` is not a non-negative integer.

    Examples
    --------
    >>> list(heap_permutations(3))
    [(0, 1, 2), (1, 0, 2), (2, 0, 1), (0, 2, 1), (1, 2, 0), (2, 1, 0)]
    """
    n = _check_n(n)
    a = list(range(n))
    c = [0] * n
    yield tuple(a)
    i = 1
    while i < n:
        if c[i] < i:
            j = 0 if i % 2 == 0 else c[i]
            a[j], a[i] = a[i], a[j]
            yield tuple(a)
            c[i] += 1
            i = 1
        else:
            c[i] = 0
            i += 1


@cache
def _block_starts(k: int) -> IntArray:
    """State of the first k positions at the start of each of the k level-k blocks.

    Heap's algorithm at level k runs the level k-1 sequence k times, position k-1 fixed
    during each run, with one swap between runs. Swaps act on positions, so a run that
    starts from state ``s`` visits ``s[T]`` where ``T`` is the level k-1 table started
    from the identity; its end state is ``s[T[-1]]``.
    """
    starts = np.empty((k, k), dtype=np.intp)
    starts[0] = np.arange(k)
    if k <= 1:
        starts.setflags(write=False)
        return starts
    last = _table(k - 1, 1, math.factorial(k - 1) - 1, math.factorial(k - 1))[0]
    for j in range(1, k):
        s = starts[j - 1].copy()
        s[: k - 1] = s[: k - 1][last]
        other = 0 if (k - 1) % 2 == 0 else j - 1
        s[other], s[k - 1] = s[k - 1], s[other]
        starts[j] = s
    starts.setflags(write=False)
    return starts


def _table(n: int, m: int, start: int, stop: int) -> IntArray:
    """Rows ``start..stop-1`` of T(n, m): the state at the start of each level-m block.

    T(n, m) has ``n!/m!`` rows; T(n, 1) is the whole Heap table. Built by blocks from
    T(n-1, m), so a range costs about ``rows * n`` gathers and no row before ``start``.
    """
    m = max(m, 1)
    if n <= m:
        return np.arange(n, dtype=np.intp)[None, :].repeat(stop - start, axis=0)
    size = math.factorial(n - 1) // math.factorial(m)
    starts = _block_starts(n)
    out = np.empty((stop - start, n), dtype=np.intp)
    j0, j1 = start // size, (stop - 1) // size
    full: IntArray | None = None
    pos = 0
    for j in range(j0, j1 + 1):
        lo = max(start - j * size, 0)
        hi = min(stop - j * size, size)
        if lo == 0 and hi == size:
            if full is None:
                full = _table(n - 1, m, 0, size)
            sub = full
        else:
            sub = _table(n - 1, m, lo, hi)
        rows = slice(pos, pos + hi - lo)
        out[rows, : n - 1] = starts[j, : n - 1][sub]
        out[rows, n - 1] = starts[j, n - 1]
        pos += hi - lo
    return out


def heap_permutation_table(n: int, start: int = 0, stop: int | None = None) -> IntArray:
    """Rows ``start .. stop - 1`` of the Heap-order permutation table.

    Row ``r`` equals the r-th tuple of :func:`heap_permutations`. Built block by block
    from the table of n-1 (see ``_block_starts``), so any range is cheap to reach.

    Parameters
    ----------
    n : int
        A non-negative whole number.
    start : int, optional
        The first row, 0 by default.
    stop : int, optional
        One past the last row, ``n!`` by default.

    Returns
    -------
    numpy.ndarray
        Integer array of shape (stop - start, n).

    Raises
    ------
    ValueError
        If ``n`` is not a non-negative integer, or not ``0 <= start <= stop <= n!``.

    Examples
    --------
    >>> heap_permutation_table(3, 2, 4).tolist()
    [[2, 0, 1], [0, 2, 1]]
    """
    n = _check_n(n)
    total = math.factorial(n)
    stop = total if stop is None else int(stop)
    start = int(start)
    if not 0 <= start <= stop <= total:
        raise ValueError(f"need 0 <= start <= stop <= n! = {total}, got start={start}, stop={stop}")
    if start == stop:
        return np.empty((0, n), dtype=np.intp)
    return _table(n, 1, start, stop)


# ------------------------------------------------------------------------- vectorised scan


def _block_level(n: int) -> int:
    """Largest m <= n whose block of m! rows fits one chunk."""
    m = 1
    while m < n and math.factorial(m + 1) <= _CHUNK_ROWS:
        m += 1
    return min(m, n)


def _scan_blocks(cost: FloatArray, states: IntArray, m: int) -> tuple[FloatArray, FloatArray]:
    """Sums and maxima (eqs. 24, 37) of every row of the level-m blocks starting at states.

    Descends the block structure instead of materialising the table: the goal at
    position k-1 is fixed over each level-k block, so its cost is gathered once per
    block, about e * (rows) gathers in all instead of n * rows.
    """
    n = cost.shape[0]
    fixed = cost[np.arange(m, n), states[:, m:]]
    part_sum = fixed.sum(axis=1)
    part_max = fixed.max(axis=1) if n > m else np.zeros(states.shape[0])
    # Goals fit in int8 (n <= HEAP_LIMIT): an eighth of the memory traffic of intp.
    x = states[:, :m].astype(np.int8)
    last = 2 if m >= 2 else 0
    for k in range(m, last, -1):
        st = _block_starts(k)
        vals = cost[k - 1][x[:, st[:, k - 1]]]
        part_sum = (part_sum[:, None] + vals).ravel()
        part_max = np.maximum(part_max[:, None], vals).ravel()
        if k > 1:
            x = x[:, st[:, : k - 1]].reshape(-1, k - 1)
    if last == 2:
        # The last two levels in one go: each pair of rows is (x0, x1) then (x1, x0).
        x0, x1 = x[:, 0], x[:, 1]
        a, b = cost[0][x0], cost[1][x1]
        c, d = cost[1][x0], cost[0][x1]
        sums = np.empty((x.shape[0], 2))
        maxs = np.empty((x.shape[0], 2))
        np.add(part_sum, b, out=sums[:, 0])
        sums[:, 0] += a
        np.add(part_sum, c, out=sums[:, 1])
        sums[:, 1] += d
        np.maximum(part_max, np.maximum(a, b), out=maxs[:, 0])
        np.maximum(part_max, np.maximum(c, d), out=maxs[:, 1])
        part_sum, part_max = sums.ravel(), maxs.ravel()
    return part_sum, part_max


def _scan(cost: FloatArray, start: int, stop: int) -> Iterator[tuple[int, FloatArray, FloatArray]]:
    """Yield ``(first row, sums, maxs)`` chunks covering Heap rows ``start..stop-1``."""
    n = cost.shape[0]
    if n == 0:
        yield 0, np.zeros(1), np.zeros(1)
        return
    m = _block_level(n)
    bsize = math.factorial(m)
    per = max(1, _CHUNK_ROWS // bsize)
    u_stop = -(-stop // bsize)
    for a in range(start // bsize, u_stop, per):
        b = min(a + per, u_stop)
        sums, maxs = _scan_blocks(cost, _table(n, m, a, b), m)
        lo = max(start - a * bsize, 0)
        hi = min(stop - a * bsize, (b - a) * bsize)
        yield a * bsize + lo, sums[lo:hi], maxs[lo:hi]


def _sum_key(x: ArrayLike) -> FloatArray:
    """Round to SUM_BITS significant bits; monotone, so it keeps the order of sums."""
    mant, expo = np.frexp(np.asarray(x, dtype=np.float64))
    out: FloatArray = np.ldexp(np.rint(mant * float(1 << SUM_BITS)), expo - SUM_BITS)
    return out


def _keys(objective: str, sums: FloatArray, maxs: FloatArray) -> tuple[FloatArray, FloatArray]:
    skey = _sum_key(sums)
    return (skey, maxs) if objective == "sum" else (maxs, skey)


def _best_in_range(cost: FloatArray, start: int, stop: int, objective: str) -> int:
    """Index of the best Heap candidate among rows start..stop-1 under the tie rules."""
    best: tuple[float, float, int] | None = None
    for first, sums, maxs in _scan(cost, start, stop):
        a, b = _keys(objective, sums, maxs)
        i = int(np.argmin(np.where(a == a.min(), b, np.inf)))
        cand = (float(a[i]), float(b[i]), first + i)
        if best is None or cand < best:
            best = cand
    assert best is not None
    return best[2]


def _running_best(a: FloatArray, b: FloatArray) -> IntArray:
    """Index of the lexicographic minimum of (a, b, index) over every prefix."""
    if a.size == 0:
        return np.zeros(0, dtype=np.intp)
    run_a = np.minimum.accumulate(a)
    # Only positions that tie the running minimum of a can become the best.
    cand = np.flatnonzero(a == run_a)
    ac, bc = a[cand], b[cand]
    segment = np.concatenate(([0], np.cumsum(ac[1:] < ac[:-1])))
    _, rank_b = np.unique(bc, return_inverse=True)
    rank_b = rank_b.astype(np.int64)
    # A strictly smaller a starts a new segment that must beat everything before it.
    key = rank_b - segment.astype(np.int64) * (int(rank_b.max()) + 1)
    run = np.minimum.accumulate(key)
    record = np.empty(cand.size, dtype=bool)
    record[0] = True
    record[1:] = key[1:] < run[:-1]
    best_c = np.maximum.accumulate(np.where(record, cand, 0))
    full = np.zeros(a.size, dtype=np.intp)
    full[cand] = best_c
    return np.maximum.accumulate(full)


@dataclass(frozen=True, eq=False)
class HeapTrace:
    """All n! Heap candidates in order: eq. 24 sums, eq. 37 maxima, running bests.

    Sums here are accumulated in floating point, so they may differ from ``math.fsum`` in
    the last bits. The arrays are read-only.

    Attributes
    ----------
    sums : numpy.ndarray
        Shape (n!,): candidate k's sum of costs (eq. 24).
    maxs : numpy.ndarray
        Shape (n!,): candidate k's largest cost (eq. 37).
    best_sum_index : numpy.ndarray
        Shape (n!,): the best candidate among 0..k for least power, with the module's
        tie rules.
    best_max_index : numpy.ndarray
        Shape (n!,): the same for minimum time.
    """

    sums: FloatArray
    maxs: FloatArray
    best_sum_index: IntArray
    best_max_index: IntArray


def heap_trace(cost: ArrayLike) -> HeapTrace:
    """Scan every Heap candidate of ``cost`` and keep the running bests (eqs. 23-25, 37-38).

    Parameters
    ----------
    cost : array_like
        The square cost matrix of eq. 22, robots x goals, finite and non-negative.

    Returns
    -------
    HeapTrace
        Every candidate's sum and maximum and the best so far under each objective.

    Raises
    ------
    ValueError
        If ``cost`` is not a square finite non-negative matrix, or has more than
        `TRACE_LIMIT` rows.

    Examples
    --------
    >>> t = heap_trace([[6.0, 2.0, 7.0], [7.0, 9.0, 8.0], [3.0, 3.0, 6.0]])
    >>> t.sums.tolist(), t.maxs.tolist()
    ([21.0, 15.0, 17.0, 17.0, 13.0, 19.0], [9.0, 7.0, 7.0, 8.0, 8.0, 9.0])
    >>> t.best_sum_index.tolist(), t.best_max_index.tolist()
    ([0, 1, 1, 1, 4, 4], [0, 1, 1, 1, 1, 1])
    """
    c = _validate(cost)
    n = c.shape[0]
    if n > TRACE_LIMIT:
        raise ValueError(
            f"heap_trace keeps all n! candidates; n = {n} exceeds TRACE_LIMIT = {TRACE_LIMIT}"
        )
    total = math.factorial(n)
    sums = np.empty(total)
    maxs = np.empty(total)
    for first, s, m in _scan(c, 0, total):
        sums[first : first + s.size] = s
        maxs[first : first + m.size] = m
    best_sum = _running_best(*_keys("sum", sums, maxs))
    best_max = _running_best(*_keys("max", sums, maxs))
    for arr in (sums, maxs, best_sum, best_max):
        arr.setflags(write=False)
    return HeapTrace(sums, maxs, best_sum, best_max)


# ------------------------------------------------------------------------------ results


@dataclass(frozen=True, eq=False)
class Assignment:
    """Which goal each robot takes, and what it costs (eqs. 24 and 37).

    Not comparable with ``==`` (arrays inside).

    Attributes
    ----------
    goal_of : numpy.ndarray
        ``goal_of[i]`` is the goal (column) of robot (row) i.
    sum_cost : float
        The sum of the chosen costs, correctly rounded (``math.fsum``).
    max_cost : float
        The largest chosen cost.
    objective : str
        ``"sum"`` or ``"max"``; ``""`` for the baselines, which optimise neither.
    method : str
        The method that found it (see `METHODS`).
    candidates_evaluated : int
        ``n!`` for Heap's scan, ``n`` for the greedy baselines, 0 for the exact solvers.
    order : tuple of int or None
        The movement order when robots move one after another (cluster matching), else
        None.
    """

    goal_of: IntArray
    sum_cost: float
    max_cost: float
    objective: str
    method: str
    candidates_evaluated: int
    order: tuple[int, ...] | None = field(default=None)


def _result(
    c: FloatArray,
    goal_of: ArrayLike,
    objective: str,
    method: str,
    evaluated: int,
    order: tuple[int, ...] | None = None,
) -> Assignment:
    g = np.asarray(goal_of, dtype=np.intp).copy()
    g.setflags(write=False)
    vals = c[np.arange(c.shape[0]), g]
    return Assignment(
        goal_of=g,
        sum_cost=math.fsum(vals.tolist()),
        max_cost=float(vals.max()) if vals.size else 0.0,
        objective=objective,
        method=method,
        candidates_evaluated=evaluated,
        order=order,
    )


# ----------------------------------------------------------------------- exact solvers


def _perfect_matching(n: int, rows: IntArray, cols: IntArray) -> IntArray | None:
    """Hopcroft-Karp on the given edges; the goal of each robot, or None if not perfect."""
    graph = csr_array((np.ones(rows.size, dtype=np.int8), (rows, cols)), shape=(n, n))
    match = maximum_bipartite_matching(graph, perm_type="column")
    return match if bool((match >= 0).all()) else None


def _bottleneck(
    n: int, rows: IntArray, cols: IntArray, vals: FloatArray, lower: float = -np.inf
) -> tuple[float, IntArray] | None:
    """Smallest t such that the edges with value <= t hold a perfect matching, and one."""
    order = np.argsort(vals, kind="stable")
    rows, cols, vals = rows[order], cols[order], vals[order]
    levels = np.unique(vals[vals >= lower])
    if levels.size == 0:
        return None

    def feasible(t: float) -> IntArray | None:
        k = int(np.searchsorted(vals, t, side="right"))
        return _perfect_matching(n, rows[:k], cols[:k])

    hi = levels.size - 1
    best = feasible(float(levels[hi]))
    if best is None:
        return None
    lo = 0
    while lo < hi:
        mid = (lo + hi) // 2
        found = feasible(float(levels[mid]))
        if found is None:
            lo = mid + 1
        else:
            hi, best = mid, found
    return float(levels[hi]), best


def _lsa(c: FloatArray) -> IntArray | None:
    """Min-sum assignment (entries inf are forbidden), or None when infeasible."""
    try:
        _, cols = linear_sum_assignment(c)
    except ValueError:
        return None
    out: IntArray | None = cols.astype(np.intp)
    return out


def _potentials(c: FloatArray, sigma: IntArray, limit: float) -> FloatArray | None:
    """Robot potentials d making sigma's reduced costs non-negative (LP duals), or None.

    Shortest paths from a virtual source in the exchange graph (robot i takes the goal
    of robot i'), by Bellman-Ford restricted to the edges whose cost is <= limit and
    relaxing only from nodes that improved. The caller verifies feasibility on all
    edges, so restricting the edges can only cost a retry, never a wrong answer.
    """
    n = c.shape[0]
    holder = np.empty(n, dtype=np.intp)
    holder[sigma] = np.arange(n)
    own = c[np.arange(n), sigma]
    rows, cols = np.nonzero(c <= limit)
    dst = holder[cols]
    keep = rows != dst
    rows, dst = rows[keep], dst[keep]
    w = c[rows, cols[keep]] - own[dst]
    indptr = np.searchsorted(rows, np.arange(n + 1))
    d = np.zeros(n)
    active = np.arange(n)
    for _ in range(n + 1):
        counts = indptr[active + 1] - indptr[active]
        if counts.sum() == 0:
            return d
        starts = np.repeat(indptr[active] - np.cumsum(counts) + counts, counts)
        e = starts + np.arange(counts.sum())
        new = d.copy()
        np.minimum.at(new, dst[e], d[rows[e]] + w[e])
        improved = new < d
        if not improved.any():
            return d
        d = new
        active = np.flatnonzero(improved)
    return None  # a negative cycle: sigma was not optimal to rounding


def _reduced_costs(c: FloatArray, sigma: IntArray) -> tuple[FloatArray, float] | None:
    """Reduced costs C - u - v >= 0 (to rounding) with zeros on sigma, and that rounding."""
    n = c.shape[0]
    own = c[np.arange(n), sigma]
    scale = float(c.max()) if c.size else 0.0
    for limit in (2.0 * float(own.max()), np.inf):
        d = _potentials(c, sigma, limit)
        if d is None:
            continue
        # Duals u = -d, v[sigma[i]] = own[i] + d[i]: tight on sigma, feasible iff the
        # shortest-path inequalities hold on every edge.
        v = np.empty(n)
        v[sigma] = own + d
        red = c + d[:, None] - v[None, :]
        # Potentials are sums of up to n costs; allow their rounding, not more.
        noise = 1e-12 * n * max(scale, float(np.abs(d).max()), 1e-300)
        if red.min() >= -noise:
            return red, noise
    return None


def _exact_sum(c: FloatArray) -> IntArray:
    """Least power (eqs. 24-25) with ties by the smaller maximum, by LSA and LP duality.

    Every min-sum assignment uses only edges with zero reduced cost, so the smallest
    maximum among them is a bottleneck matching on those few edges (Hopcroft-Karp).
    A threshold search with restricted LSA calls backs up the rare float-tie cases.
    """
    n = c.shape[0]
    sigma = _lsa(c)
    assert sigma is not None
    if n <= 1:
        return sigma
    ar = np.arange(n)
    key = _sum_key(math.fsum(c[ar, sigma].tolist()))
    m0 = float(c[ar, sigma].max())
    reduced = _reduced_costs(c, sigma)
    t_lo = -np.inf
    if reduced is not None:
        red, noise = reduced
        s_star = float(key)
        # Sums with equal keys differ by less than 2**(1-SUM_BITS) relative.
        r_gen, c_gen = np.nonzero(red <= 2.0 ** (2 - SUM_BITS) * s_star + noise)
        v_gen = c[r_gen, c_gen]
        below = v_gen < m0
        # Usually sigma's maximum is forced: one matching below it settles that.
        if _perfect_matching(n, r_gen[below], c_gen[below]) is None:
            return sigma
        found = _bottleneck(n, r_gen, c_gen, v_gen)
        if found is not None:
            t_lo = found[0]
            if t_lo == m0:
                return sigma
            r_str, c_str = np.nonzero(red <= noise)
            strict = _bottleneck(n, r_str, c_str, c[r_str, c_str])
            if strict is not None:
                t1, g1 = strict
                if t1 == t_lo and _sum_key(math.fsum(c[ar, g1].tolist())) == key:
                    return g1
    # Fallback: smallest threshold whose restricted LSA still reaches the min-sum key.
    levels = np.unique(c[(c >= t_lo) & (c < m0)])
    best = sigma
    lo, hi = 0, levels.size
    while lo < hi:
        mid = (lo + hi) // 2
        g = _lsa(np.where(c <= levels[mid], c, np.inf))
        if g is not None and _sum_key(math.fsum(c[ar, g].tolist())) == key:
            hi, best = mid, g
        else:
            lo = mid + 1
    return best


def _exact_max(c: FloatArray) -> IntArray:
    """Minimum time (eqs. 37-38) with ties by the smaller sum.

    Bottleneck threshold by binary search over the distinct costs between the largest
    row/column minimum and the min-sum solution's maximum, each step one Hopcroft-Karp
    matching; then LSA with the costs above the threshold forbidden.
    """
    n = c.shape[0]
    sigma = _lsa(c)
    assert sigma is not None
    if n <= 1:
        return sigma
    upper = float(c[np.arange(n), sigma].max())
    lower = max(float(c.min(axis=1).max()), float(c.min(axis=0).max()))
    rows, cols = np.nonzero(c <= upper)
    found = _bottleneck(n, rows, cols, c[rows, cols], lower)
    assert found is not None
    t = found[0]
    g = _lsa(np.where(c <= t, c, np.inf))
    return found[1] if g is None else g


# ---------------------------------------------------------------------------- baselines


def _cluster_matching(c: FloatArray) -> tuple[IntArray, tuple[int, ...]]:
    """Reconstruction of the cluster matching baseline [10] (not specified in the paper).

    Followers move one after another, the one farthest from the formation first (the
    largest distance to its nearest goal, ties by lower index); each takes the nearest
    goal still free (ties by lower goal index).
    """
    n = c.shape[0]
    order = np.lexsort((np.arange(n), -c.min(axis=1))) if n else np.zeros(0, np.intp)
    free = np.ones(n, dtype=bool)
    goal_of = np.empty(n, dtype=np.intp)
    for i in order:
        g = int(np.argmin(np.where(free, c[i], np.inf)))
        goal_of[i] = g
        free[g] = False
    return goal_of, tuple(int(i) for i in order)


def _capt(c: FloatArray) -> IntArray:
    """CAPT's assignment (Turpin, Michael and Kumar, IJRR 2014): the minimum sum of squared
    distances, solved exactly (`scipy.optimize.linear_sum_assignment` on ``c ** 2``)."""
    rows, cols = linear_sum_assignment(c * c)
    goal_of = np.empty(c.shape[0], dtype=np.intp)
    goal_of[rows] = cols
    return goal_of


def _greedy(c: FloatArray) -> IntArray:
    """Greedy baseline: take the globally cheapest remaining pair, ties by row then column."""
    n = c.shape[0]
    goal_of = np.full(n, -1, dtype=np.intp)
    taken = np.zeros(n, dtype=bool)
    left = n
    for flat in np.argsort(c, axis=None, kind="stable"):
        if left == 0:
            break
        i, g = divmod(int(flat), n)
        if goal_of[i] < 0 and not taken[g]:
            goal_of[i] = g
            taken[g] = True
            left -= 1
    return goal_of


# -------------------------------------------------------------------------------- API


def assign(cost: ArrayLike, objective: str = "sum", method: str = "heap") -> Assignment:
    """Assign each robot (row) a goal (column) of the square cost matrix of eq. 22.

    See the module docstring for the tie rules, which every method shares.

    Parameters
    ----------
    cost : array_like
        The square cost matrix, robots x goals, finite and non-negative.
    objective : {"sum", "max"}, optional
        ``"sum"`` is least power (eqs. 24-25), ``"max"`` minimum time (eqs. 37-38).
    method : {"heap", "exact", "cluster-matching", "greedy", "capt"}, optional
        ``"heap"`` scans all n! candidates in Heap order (vectorised, n <= `HEAP_LIMIT`);
        ``"exact"`` gives the same costs in polynomial time
        (`scipy.optimize.linear_sum_assignment` for the sum, a bottleneck threshold search
        with bipartite matchings for the maximum); ``"cluster-matching"``, ``"greedy"`` and
        ``"capt"`` (minimum sum of squared distances) are baselines and ignore the
        objective.

    Returns
    -------
    Assignment
        Each robot's goal and the costs.

    Raises
    ------
    ValueError
        If ``cost`` is not a square matrix of finite non-negative numbers, the objective
        or method is unknown, or ``method="heap"`` with more than `HEAP_LIMIT` robots.

    Examples
    --------
    Least power takes the smallest sum, minimum time the smallest largest cost (and
    then the smallest sum):

    >>> cost = [[6.0, 2.0, 7.0], [7.0, 9.0, 8.0], [3.0, 3.0, 6.0]]
    >>> a = assign(cost, "sum")
    >>> a.goal_of.tolist(), a.sum_cost, a.max_cost, a.candidates_evaluated
    ([1, 2, 0], 13.0, 8.0, 6)
    >>> b = assign(cost, "max", "exact")
    >>> b.goal_of.tolist(), b.sum_cost, b.max_cost
    ([1, 0, 2], 15.0, 7.0)

    Cluster matching moves the robot farthest from the formation first, each to its
    nearest free goal:

    >>> c = assign(cost, method="cluster-matching")
    >>> c.goal_of.tolist(), c.order
    ([2, 0, 1], (1, 2, 0))
    """
    _check_choice("objective", objective, OBJECTIVES)
    _check_choice("method", method, METHODS)
    c = _validate(cost)
    n = c.shape[0]
    if method == "heap":
        if n > HEAP_LIMIT:
            raise ValueError(
                f"method='heap' scans n! candidates and accepts n <= HEAP_LIMIT = {HEAP_LIMIT},"
                f" got n = {n}; use method='exact'"
            )
        total = math.factorial(n)
        best = _best_in_range(c, 0, total, objective)
        perm = heap_permutation_table(n, best, best + 1)[0]
        return _result(c, perm, objective, method, total)
    if method == "exact":
        goal_of = _exact_sum(c) if objective == "sum" else _exact_max(c)
        return _result(c, goal_of, objective, method, 0)
    if method == "cluster-matching":
        goal_of, order = _cluster_matching(c)
        return _result(c, goal_of, "", method, n, order)
    if method == "capt":
        return _result(c, _capt(c), "", method, 0)
    return _result(c, _greedy(c), "", method, n)


def least_power(cost: ArrayLike, method: str = "heap") -> Assignment:
    """Least power formation (eqs. 24-25): ``assign(cost, "sum", method)``.

    Parameters
    ----------
    cost : array_like
        The square cost matrix, robots x goals.
    method : str, optional
        ``"heap"`` (the paper's) or ``"exact"``, or a baseline (see `assign`).

    Returns
    -------
    Assignment
        The assignment of the smallest sum of costs (then the smallest maximum).

    Raises
    ------
    ValueError
        As `assign`.

    Examples
    --------
    >>> least_power([[6.0, 2.0, 7.0], [7.0, 9.0, 8.0], [3.0, 3.0, 6.0]]).goal_of.tolist()
    [1, 2, 0]
    """
    return assign(cost, "sum", method)


def minimum_time(cost: ArrayLike, method: str = "heap") -> Assignment:
    """Minimum time formation (eqs. 37-38): ``assign(cost, "max", method)``.

    Parameters
    ----------
    cost : array_like
        The square cost matrix, robots x goals.
    method : str, optional
        ``"heap"`` (the paper's) or ``"exact"``, or a baseline (see `assign`).

    Returns
    -------
    Assignment
        The assignment of the smallest largest cost (then the smallest sum).

    Raises
    ------
    ValueError
        As `assign`.

    Examples
    --------
    >>> minimum_time([[6.0, 2.0, 7.0], [7.0, 9.0, 8.0], [3.0, 3.0, 6.0]]).goal_of.tolist()
    [1, 0, 2]
    """
    return assign(cost, "max", method)


class HeapSearch:
    """Step-through Heap scan for the GUI: one candidate at a time, best so far.

    The running bests come from :func:`heap_trace`, computed on first use, so jumps are
    O(1) afterwards; above `TRACE_LIMIT` they are scanned over the prefix instead.

    Parameters
    ----------
    cost : array_like
        The square cost matrix, robots x goals (copied).

    Attributes
    ----------
    n : int
        Robots.
    total : int
        Candidates, ``n!``.
    index : int
        The current candidate, 0 .. total - 1.

    Raises
    ------
    ValueError
        If ``cost`` is not a valid cost matrix or has more than `HEAP_LIMIT` rows.

    Examples
    --------
    >>> h = HeapSearch([[6.0, 2.0, 7.0], [7.0, 9.0, 8.0], [3.0, 3.0, 6.0]])
    >>> h.total, h.candidate(4)
    (6, ((1, 2, 0), 13.0, 8.0))
    >>> h.step(2)
    >>> h.index, h.best_sum(), h.best_max()
    (2, (1, 15.0, 7.0), (1, 15.0, 7.0))
    >>> h.step(10)
    >>> h.index, h.done, h.best_sum()
    (5, True, (4, 13.0, 8.0))
    """

    def __init__(self, cost: ArrayLike) -> None:
        self._cost = _validate(cost, copy=True)
        self.n: int = self._cost.shape[0]
        if self.n > HEAP_LIMIT:
            raise ValueError(
                f"HeapSearch accepts n <= HEAP_LIMIT = {HEAP_LIMIT}, got n = {self.n};"
                " use assign(..., method='exact')"
            )
        self.total: int = math.factorial(self.n)
        self.index: int = 0
        self._trace: HeapTrace | None = None

    @property
    def trace(self) -> HeapTrace:
        """Every candidate's sum and maximum (`heap_trace`), computed on first use."""
        if self._trace is None:
            self._trace = heap_trace(self._cost)
        return self._trace

    @property
    def done(self) -> bool:
        """True at the last candidate."""
        return self.index == self.total - 1

    def candidate(self, i: int) -> tuple[tuple[int, ...], float, float]:
        """Candidate i in Heap order.

        Parameters
        ----------
        i : int
            The candidate's index, 0 .. total - 1.

        Returns
        -------
        permutation : tuple of int
            Each robot's goal.
        sum : float
            Its sum of costs (eq. 24), correctly rounded.
        max : float
            Its largest cost (eq. 37).

        Raises
        ------
        IndexError
            If ``i`` is outside 0 .. total - 1.
        """
        i = self._check_index(i)
        perm = heap_permutation_table(self.n, i, i + 1)[0]
        vals = self._cost[np.arange(self.n), perm]
        top = float(vals.max()) if vals.size else 0.0
        return tuple(int(g) for g in perm), math.fsum(vals.tolist()), top

    def step(self, k: int = 1) -> None:
        """Move ``k`` candidates on (back if negative), stopping at the first or the last.

        Parameters
        ----------
        k : int, optional
            Candidates to move, 1 by default.
        """
        self.index = min(max(self.index + int(k), 0), self.total - 1)

    def jump(self, i: int) -> None:
        """Make candidate ``i`` the current one.

        Parameters
        ----------
        i : int
            The candidate's index, 0 .. total - 1.

        Raises
        ------
        IndexError
            If ``i`` is outside 0 .. total - 1.
        """
        self.index = self._check_index(i)

    def reset(self) -> None:
        """Back to the first candidate."""
        self.index = 0

    def best_sum(self) -> tuple[int, float, float]:
        """The best least-power candidate among 0 .. index.

        Returns
        -------
        index : int
            Its index in Heap order.
        sum, max : float
            Its sum of costs and its largest cost.
        """
        return self._best("sum")

    def best_max(self) -> tuple[int, float, float]:
        """The best minimum-time candidate among 0 .. index.

        Returns
        -------
        index : int
            Its index in Heap order.
        sum, max : float
            Its sum of costs and its largest cost.
        """
        return self._best("max")

    def _best(self, objective: str) -> tuple[int, float, float]:
        if self.n <= TRACE_LIMIT:
            t = self.trace
            idx = t.best_sum_index if objective == "sum" else t.best_max_index
            i = int(idx[self.index])
        else:
            i = _best_in_range(self._cost, 0, self.index + 1, objective)
        _, s, m = self.candidate(i)
        return i, s, m

    def _check_index(self, i: int) -> int:
        i = int(i)
        if not 0 <= i < self.total:
            raise IndexError(f"candidate index must be in [0, {self.total}), got {i}")
        return i


# ----------------------------------------------------------------------------- checks


def _check_n(n: int) -> int:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise ValueError(f"n must be a non-negative integer, got {n!r}")
    return int(n)


def _check_choice(name: str, value: str, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")


def _validate(cost: ArrayLike, copy: bool = False) -> FloatArray:
    """Return cost as a float array, or raise ValueError naming what is wrong."""
    arr = np.asarray(cost)
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"cost must hold real numbers, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1]:
        raise ValueError(f"cost must be a square matrix (robots x goals), got shape {arr.shape}")
    c = np.array(arr, dtype=np.float64) if copy else np.asarray(arr, dtype=np.float64)
    # One pass over the matrix in the normal case; locate the culprit only on failure.
    if not np.isfinite(c).all():
        bad = np.isnan(c)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise ValueError(f"cost has NaN at [{i}, {j}]")
        i, j = np.argwhere(np.isinf(c))[0]
        raise ValueError(f"cost must be finite, got {c[i, j]} at [{i}, {j}]")
    if c.size and c.min() < 0:
        i, j = np.argwhere(c < 0)[0]
        raise ValueError(f"cost must be non-negative, got {c[i, j]} at [{i}, {j}]")
    if copy:
        c.setflags(write=False)
    return c
