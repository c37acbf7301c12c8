"""The leader's collision checks (the paper's Step 4), vectorised over all robots.

Every ``supervision_interval`` the leader looks at all poses *as it believes them* and
clears followers to move for the next interval, by priority: the follower with the longest
remaining travel time goes first (it decides the completion time), ties by robot index.

A follower k "crowds" robot j when, driving its current command for the next interval
(positions predicted at `LOOKAHEAD_SAMPLES` instants), it would come closer than
``clear = 2 r + margin`` to j *and* closer than the two are now (by more than `SLACK`, or
at all within ``hard = 2 r + margin / 2``): moving away from a too-close robot is always
allowed. j is taken where it stands now and, if it was cleared before k (higher
priority), where it will be too: a cleared robot may stop or turn on the spot at any
tick before the next check (it arrives, or meets a corner of its path), and the one
behind must not have counted on its moving away. k is cleared when it crowds no one.

All pairwise tests are two (n, n) boolean matrices computed at once (`crowding`); only
followers with a conflict in their row go through the priority rule one by one
(`clear_to_move`), so the cost per check is a handful of numpy calls plus a loop over the
few followers in conflict. A robot whose position the leader does not know (NaN) is no
obstacle it knows of. Contacts are measured on the true poses at every tick
(`contacts`), and never hidden.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from . import _supervision, libm

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

LOOKAHEAD_SAMPLES = 4
# How much closer than it is now a robot may come to another within ``clear`` in one
# interval (see `crowding`).
SLACK = 0.5
# Supervision intervals a follower waits before it is routed around who is in its way.
PATIENCE = 10
# How often one follower may be routed around a standstill.
MAX_REPLANS = 8


def lookahead(horizon: float) -> FloatArray:
    """The instants within the next interval at which separations are predicted."""
    return horizon * np.arange(1, LOOKAHEAD_SAMPLES + 1) / LOOKAHEAD_SAMPLES


def predict_positions(
    pose: FloatArray, v: FloatArray, w: FloatArray, taus: FloatArray
) -> FloatArray:
    """Positions (n, S, 2) after driving (v, w) for each of the times ``taus`` (exact arcs,
    `kinematics.integrate_poses` compiled: `_supervision.predict_positions`)."""
    return np.asarray(
        _supervision.predict_positions(
            np.ascontiguousarray(pose, dtype=np.float64),
            np.ascontiguousarray(v, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(w, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(taus, dtype=np.float64).reshape(-1),
        )
    )


def crowding(
    here: FloatArray,
    future: FloatArray,
    movers: BoolArray,
    clear: float,
    hard: float,
    doubt: FloatArray | None = None,
) -> tuple[BoolArray, BoolArray]:
    """``(vs_future, vs_standing)``: [k, j] is True when mover k, going through its
    predicted positions ``future[k]``, crowds j where j will be (``future[j]``) or where it
    stands (``here[j]``). Rows of robots that do not move are all False.

    Crowding is coming closer than ``hard`` at all, or closer than ``clear`` by more than
    `SLACK`: robots stop at about ``clear`` from each other, so one that then drives round
    a standing one (nearly tangent to its clearance circle, with estimates that jitter by
    a few tenths) is not held up by a hair's approach; ``hard`` (above 2 r) bounds what
    that slack can ever lose. ``doubt`` (per robot, arena units) widens both distances
    for a pair by the sum of the two robots' doubts: the leader keeps robots apart by
    what it believes plus how unsure it is. (Compiled: `_supervision.crowding`.)"""
    d = np.zeros(0) if doubt is None else np.ascontiguousarray(doubt, dtype=np.float64)
    vs_future, vs_standing = _supervision.crowding(
        np.ascontiguousarray(here, dtype=np.float64),
        np.ascontiguousarray(future, dtype=np.float64),
        np.ascontiguousarray(movers, dtype=np.bool_),
        float(clear),
        float(hard),
        d,
        SLACK,
    )
    return vs_future, vs_standing


def crowding_fixed(
    here: FloatArray,
    future: FloatArray,
    movers: BoolArray,
    clearance: Callable[[FloatArray], FloatArray],
    clear: float,
    hard: float,
    doubt: FloatArray | None = None,
) -> BoolArray:
    """Per robot: mover k, going through ``future[k]``, crowds an obstacle, by the rule of
    `crowding` with ``clearance`` (points (p, 2) -> distance to the nearest obstacle's
    surface) for the distance: obstacles are robots that never move. ``clear`` and
    ``hard`` are centre-to-surface distances (r + margin, r + margin / 2)."""
    n, s = future.shape[0], future.shape[1]
    out = np.zeros(n, dtype=bool)
    rows = np.flatnonzero(movers & np.isfinite(here[:, 0]))
    if rows.size == 0:
        return out
    now = clearance(here[rows, :2])
    ahead = clearance(future[rows].reshape(-1, 2)).reshape(rows.size, s).min(axis=1)
    extra = 0.0 if doubt is None else doubt[rows]
    c, h = clear + extra, hard + extra
    out[rows] = ((ahead < h) & (ahead < now - 1e-9)) | ((ahead < c) & (ahead < now - SLACK))
    return out


def clear_to_move(
    vs_future: BoolArray, vs_standing: BoolArray, movers: BoolArray, remaining: FloatArray
) -> BoolArray:
    """Which movers may go, by the priority rule of the module docstring."""
    n = movers.shape[0]
    idx = np.flatnonzero(movers)
    order = idx[np.lexsort((idx, -remaining[idx]))]
    rank = np.full(n, n, dtype=np.int64)
    rank[order] = np.arange(order.size)
    conflicted: BoolArray = np.asarray(vs_future.any(axis=1) | vs_standing.any(axis=1))
    cleared = movers & ~conflicted
    for k in order[conflicted[order]]:
        before = cleared & (rank < rank[k])
        cleared[k] = not (vs_future[k] & before).any() and not vs_standing[k].any()
    return cleared


def blockers(k: int, vs_standing: BoolArray, here: FloatArray) -> NDArray[np.int64]:
    """The robots, standing where they are, that keep ``k`` from moving, nearest first."""
    js = np.flatnonzero(vs_standing[k])
    d = libm.hypot(here[js, 0] - here[k, 0], here[js, 1] - here[k, 1])
    return js[np.argsort(d, kind="stable")]


def wait_for_cycle(waits: BoolArray) -> list[int]:
    """A cycle of the wait-for graph ``waits`` ((n, n), [k, j] True when k waits for j),
    as its robots in order (k0 waits for k1 ... waits for k0), or [] when it has none.

    The search starts at robot 0, then at each robot not yet reached in index order, and
    follows each robot's edges in index order (depth first): the cycle found is the
    first one met that way, so the same graph always gives the same cycle. A robot that
    waits for itself is a cycle of one."""
    adj = np.asarray(waits, dtype=bool)
    n = adj.shape[0]
    state = [0] * n  # 0 not reached, 1 on the current path, 2 done
    for root in range(n):
        if state[root]:
            continue
        path = [root]
        nexts = [iter(np.flatnonzero(adj[root]).tolist())]
        state[root] = 1
        while path:
            j = next(nexts[-1], None)
            if j is None:
                state[path.pop()] = 2
                nexts.pop()
            elif state[j] == 1:
                return path[path.index(j) :]
            elif state[j] == 0:
                state[j] = 1
                path.append(j)
                nexts.append(iter(np.flatnonzero(adj[j]).tolist()))
    return []


def separations(poses: FloatArray) -> FloatArray:
    """(n, n) centre distances, with inf on the diagonal."""
    xy = poses[:, :2]
    d = libm.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    np.fill_diagonal(d, np.inf)
    return d


def min_separation(poses: FloatArray) -> float:
    """The smallest centre-to-centre distance between any two robots of ``poses``."""
    if poses.shape[0] < 2:
        return float("inf")
    return float(separations(poses).min())


def contacts(d: FloatArray, radius: float) -> set[tuple[int, int]]:
    """The pairs (a < b) whose discs overlap, from a `separations` matrix."""
    a, b = np.nonzero(np.triu(d < 2.0 * radius - 1e-9, 1))
    return set(zip(a.tolist(), b.tolist(), strict=True))
