"""Re-localising followers the leader has just moved, from a fresh round of scans.

After a round of motion the leader knows roughly where every follower should be (where it
sent them), so identification is no longer the hard part of `localize`: each follower is
the cluster nearest to where it is expected, within a gate. That matters because the
formation itself is the worst case for identification by distances alone (a regular
polygon around the leader looks the same from every vertex). Positions come from the
leader's own clusters, or through a follower already tracked that sees the missing one;
headings from reciprocal bearings (eq. 11) to robots whose positions are known. A follower
found nowhere near where it should be is reported as None, never guessed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from .geometry import wrap_angle
from .identification import Estimate
from .lidar import Scan
from .segmentation import RANGE_NOISE, Cluster, segment_scan

# A heading more than this far from the expected one is not the same robot's view.
_HEADING_GATE = math.radians(45.0)


def _to_world(pose: Sequence[float], c: Cluster) -> tuple[float, float]:
    x, y, th = pose
    cx, cy = c.centre_local
    return (x + math.cos(th) * cx - math.sin(th) * cy, y + math.sin(th) * cx + math.cos(th) * cy)


def _match(
    spots: list[tuple[float, float]],
    wanted: list[int],
    prior: Sequence[Sequence[float]],
    gate: float,
) -> dict[int, tuple[float, float]]:
    """Robots in ``wanted`` matched to ``spots`` near their prior positions, within ``gate``."""
    if not spots or not wanted:
        return {}
    s = np.array(spots)
    p = np.array([prior[k][:2] for k in wanted], dtype=float)
    d = np.hypot(p[:, None, 0] - s[None, :, 0], p[:, None, 1] - s[None, :, 1])
    big = 1e9
    rows, cols = linear_sum_assignment(np.where(d <= gate, d, big))
    return {wanted[i]: spots[j] for i, j in zip(rows, cols) if d[i, j] <= gate}


def _heading(
    k: int,
    xy: tuple[float, float],
    clusters: list[Cluster],
    known: dict[int, tuple[float, float]],
    prior_theta: float,
) -> float | None:
    """Robot k's heading from its bearings to robots at known positions (eq. 11)."""
    votes: list[float] = []
    for c in clusters:
        for j, (px, py) in known.items():
            if j == k:
                continue
            dist = math.hypot(px - xy[0], py - xy[1])
            if abs(c.distance - dist) > max(2.0, 0.05 * dist):
                continue
            theta = float(wrap_angle(math.atan2(py - xy[1], px - xy[0]) - c.bearing))
            if abs(float(wrap_angle(theta - prior_theta))) <= _HEADING_GATE:
                votes.append(theta)
    if not votes:
        return None
    # Circular mean of the consistent votes, about the expected heading.
    off = np.array([wrap_angle(v - prior_theta) for v in votes])
    return float(wrap_angle(prior_theta + off.mean()))


def track(
    scans: Sequence[Scan],
    radius: float,
    estimator: str,
    prior: Sequence[Sequence[float]],
    *,
    gate: float | None = None,
    range_noise: float = RANGE_NOISE,
) -> tuple[Estimate | None, ...]:
    """Estimates of followers 1..N near their expected poses ``prior`` (robot 0 first).

    The leader's pose is ``scans[0].pose``. ``gate`` (default two robot radii) is how far
    from its expected position a follower may be found.
    """
    gate = 2.0 * radius if gate is None else gate
    n = len(scans) - 1
    clusters = [segment_scan(s, radius, estimator, range_noise=range_noise) for s in scans]
    lx, ly, lth = (float(v) for v in scans[0].pose)
    leader = (lx, ly, lth)
    found: dict[int, tuple[float, float]] = {0: (leader[0], leader[1])}
    how: dict[int, tuple[str, int | None]] = {}
    poses: dict[int, tuple[float, float, float]] = {0: leader}  # robots with full poses
    direct = _match([_to_world(leader, c) for c in clusters[0]], list(range(1, n + 1)), prior, gate)
    for k, xy in direct.items():
        found[k] = xy
        how[k] = ("direct", None)
    changed = True
    while changed:
        changed = False
        for k in sorted(found):
            if k in poses:
                continue
            th = _heading(k, found[k], clusters[k], found, float(prior[k][2]))
            if th is not None:
                poses[k] = (*found[k], th)
                changed = True
        missing = [k for k in range(1, n + 1) if k not in found]
        for j in sorted(poses):
            if j == 0 or not missing:
                continue
            via = _match([_to_world(poses[j], c) for c in clusters[j]], missing, prior, gate)
            for k, xy in via.items():
                found[k] = xy
                how[k] = ("relay", j)
                changed = True
            missing = [k for k in missing if k not in via]
    out: list[Estimate | None] = []
    for k in range(1, n + 1):
        if k not in poses:
            out.append(None)
            continue
        x, y, th = poses[k]
        kind, through = how[k]
        px, py = prior[k][0], prior[k][1]
        out.append(Estimate(x, y, th, f"tracked-{kind}", through, math.hypot(x - px, y - py)))
    return tuple(out)
