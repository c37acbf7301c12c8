"""The paper's re-localisation at every sweep (Step 1 and Step 4, eqs. 9-21), no filter.

Under ``estimator = "paper"`` each sweep's estimate of every follower is the one eqs.
16-21 give from that sweep alone: the leader's sweep is cut into disc clusters
(`segmentation.segment_scan`, whose centres are `beamline.paper_centre`'s: the beam
chosen by eqs. 16-19, then the hit range plus the radius along it, eqs. 20-21), each
cluster is carried into the arena from the leader's pose (eqs. 12-13) and matched to
the follower expected nearest it (Step 4: "check positions and directions of all
robots"; a cluster farther than its gate from every expected position is not a
follower). The heading comes from the reciprocal bearings (eq. 11): follower j's own
sweep, cut the same way, holds the leader at bearing alpha_j0, so
theta_j = theta_0 + alpha_0j - alpha_j0 + pi.

``localization.matrix`` says whose sightings place a follower:

- ``"leader"``: the leader's row of A (eq. 10) alone; a follower the leader does not
  see in this sweep keeps its prediction (dead reckoning from the commanded wheels);
- ``"paper"``: A as the paper builds it, every follower's distances and bearings to the
  others (L_ij, theta_ij) sent to the leader: a follower the leader does not see is
  placed through a follower placed in this sweep that sees it (eqs. 12-13 from that
  follower's pose), and its heading from their reciprocal bearings.
  A follower placed from a disc partly hidden behind another (whose centre eqs. 16-21
  put up to r to one side) is placed again from a follower that sees it whole, where
  that placement, the follower's own uncertainty included, is the surer (the smaller
  trace of the position's covariance).

d in eqs. 20-21, x0 = x1 + (d + r) cos(theta), is read as ``localization.d`` says:
``"range"``, the chosen beam's range to its hit on the disc's near face, so that d + r
reaches the centre; or ``"centre"``, as the paper defines it ("the distance between the
RP LIDAR of the first robot and the centre of the second robot", that range plus r),
which puts every centre r beyond where it is.

A disc nearer than ``lidar.min_range`` + r shows in a sweep as two arcs with no return
between them: its near face is inside the sensor's minimum range, so the beams toward
its middle return nothing. Eqs. 16-21 would take each arc for a disc (two centres about
r to either side of the one disc, neither of them the robot); the two are taken for
one disc instead (`join_near`), its bearing halfway between the arcs (the disc is
symmetric about it) and its distance the one that puts the arcs' innermost hits on its
face (eq. 19: a beam at angle delta from the centre line meets the disc where the line's
distance from the centre is r).

The covariance handed on is the estimate's own (`_identification.view_arrays`'
bounds on the paper estimator's error along and across the line of sight, taken as
uniform within them), not a filter's: nothing is fused across sweeps.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from . import _identification, libm
from .beamline import paper_centre
from .choices import D_READINGS, MATRICES
from .geometry import wrap_angle
from .lidar import Scan
from .segmentation import Cluster, segment_scan

#: a cluster is matched to an expected follower within this many radii of it, widened by
#: 4 sigma of the expected position
GATE_RADII = 1.5
#: a bound of `_identification.view_arrays` to a standard deviation: the paper's centre
#: is off across the beam by up to half a step, evenly (a uniform error on [-b, b] has
#: a standard deviation of b / sqrt(3))
BOUND_SIGMA = math.sqrt(3.0)


@dataclass(frozen=True, eq=False)
class NearCluster(Cluster):
    """Two arcs of one disc nearer than the minimum range + r (`join_near`): the hits of
    both, in beam order; ``inner`` the positions (in ``ranges``) of the two innermost hits,
    beside the beams that returned nothing."""

    inner: tuple[int, int] = (0, 0)


def _clusters(
    ranges: NDArray[np.float64],
    angles: NDArray[np.float64],
    radius: float,
    noise: float,
    floor: float,
    dropout: float,
    min_range: float = 0.0,
) -> list[Cluster]:
    none = np.full(ranges.shape[0], -1, dtype=np.int64)
    scan = Scan(angles, ranges, none, (math.nan, math.nan, math.nan))
    cl = segment_scan(
        scan, radius, "paper", range_noise=noise, range_floor=max(floor, 1e-9), dropout=dropout
    )
    return join_near(cl, ranges, angles, radius, min_range)


def near_centre(
    ranges: NDArray[np.float64],
    angles: NDArray[np.float64],
    inner: tuple[int, int],
    radius: float,
    turn: float = 0.0,
) -> tuple[float, float]:
    """The centre, in the scanner's frame, of a disc of ``radius`` seen as two arcs
    (hits ``ranges`` at ``angles``, in beam order, the first arc's innermost hit at
    position ``inner[0]`` and the second's at ``inner[1]``): on the bisector of the two
    outer edges (the disc is symmetric about its centre line), at the distance D that
    puts the two innermost hits on the disc's face. A hit at range rho, delta off the
    centre line, lies on the face when D = rho cos(delta) + sqrt(r^2 - rho^2 sin^2(delta))
    (eq. 19's distance of the beam from the centre, r); D is the mean of the two.
    ``turn``: the bisector turned by that much (for the error bounds)."""
    a0, a1 = float(angles[0]), float(angles[-1])
    span = float(wrap_angle(a1 - a0)) % (2.0 * math.pi)
    mid = a0 + 0.5 * span + turn
    dist = 0.0
    for j in inner:
        rho = float(ranges[j])
        delta = float(wrap_angle(float(angles[j]) - mid))
        lat = rho * libm.fsin(delta)
        dist += rho * libm.fcos(delta) + math.sqrt(max(radius * radius - lat * lat, 0.0))
    dist *= 0.5
    return (dist * libm.fcos(mid), dist * libm.fsin(mid))


def join_near(
    cl: list[Cluster],
    ranges: NDArray[np.float64],
    angles: NDArray[np.float64],
    radius: float,
    min_range: float,
) -> list[Cluster]:
    """Clusters with the two arcs of each disc nearer than ``min_range`` + r joined
    (`NearCluster`). Two clusters are such arcs when only beams with no return lie
    between them (in beam order, the sweep wrapping), the hits beside that gap are
    within r of the minimum range (where the face dips inside it), and the disc their
    joined span implies (its outer edges, where the beams graze it, half a step beyond
    the outer hits, up to half a step more) can stand nearer than ``min_range`` + r."""
    nb = ranges.shape[0]
    if nb < 3 or min_range <= 0.0 or len(cl) < 2:
        return cl
    step = 2.0 * math.pi / nb
    ok = np.isfinite(ranges)
    by_start = sorted(range(len(cl)), key=lambda i: int(cl[i].beam_indices[0]))
    used: set[int] = set()
    joined: dict[int, Cluster] = {}
    m = len(by_start)
    for p in range(m):
        i, j = by_start[p], by_start[(p + 1) % m]
        if i == j or i in used or j in used:
            continue
        a, b = cl[i], cl[j]
        last, first = int(a.beam_indices[-1]), int(b.beam_indices[0])
        gap = (first - last - 1) % nb
        if gap < 1 or gap > nb // 2:
            continue
        if any(ok[(last + 1 + g) % nb] for g in range(gap)):
            continue
        if not (a.ranges[-1] < min_range + radius and b.ranges[0] < min_range + radius):
            continue
        width = (int(b.beam_indices[-1]) - int(a.beam_indices[0])) % nb + 1
        # the edges half a step beyond the outer hits, each within half a step: the
        # half-width at most half a step more, and the disc at least this near
        half = 0.5 * width * step + 0.5 * step
        if not 0.0 < half < 0.5 * math.pi:
            continue
        if radius / libm.fsin(half) >= min_range + radius:
            continue
        rr = np.concatenate((a.ranges, b.ranges))
        aa = np.concatenate((a.angles, b.angles))
        inner = (a.ranges.shape[0] - 1, a.ranges.shape[0])
        centre = near_centre(rr, aa, inner, radius)
        joined[i] = NearCluster(
            beam_indices=np.concatenate((a.beam_indices, b.beam_indices)),
            ranges=rr,
            angles=aa,
            centre_local=centre,
            residual=max(a.residual, b.residual),
            n_hits=a.n_hits + b.n_hits,
            partial=False,
            inner=inner,
        )
        used.update((i, j))
    if not joined:
        return cl
    return [joined.get(i, c) for i, c in enumerate(cl) if i in joined or i not in used]


def _recentred(c: Cluster, radius: float, shape: float) -> Cluster:
    """``c`` (told from walls with the robots' ``shape`` radius) centred by eqs. 16-21
    with ``radius``, the leader's estimate of it."""
    if radius == shape:
        return c
    if isinstance(c, NearCluster):
        return replace(c, centre_local=near_centre(c.ranges, c.angles, c.inner, radius))
    centre = paper_centre(c.ranges, c.angles, radius)
    return replace(c, centre_local=(float(centre[0]), float(centre[1])))


def _printed_d(c: Cluster, radius: float) -> Cluster:
    """Eqs. 20-21 with d the distance to the centre: the centre r farther along its beam."""
    x, y = c.centre_local
    k = (math.hypot(x, y) + radius) / max(math.hypot(x, y), 1e-12)
    return replace(c, centre_local=(x * k, y * k))


def _local(cl: Sequence[Cluster]) -> NDArray[np.float64]:
    return np.array([c.centre_local for c in cl], dtype=float).reshape(-1, 2)


def _to_world(pose: NDArray[np.float64], local: NDArray[np.float64]) -> NDArray[np.float64]:
    """Eqs. 12-13: centres in a scanner's frame, carried into the arena from its pose."""
    c, s = libm.cos(float(pose[2])), libm.sin(float(pose[2]))
    x = pose[0] + c * local[:, 0] - s * local[:, 1]
    y = pose[1] + s * local[:, 0] + c * local[:, 1]
    return np.column_stack((x, y))


def _bounds(
    cl: Sequence[Cluster], radius: float, step: float, noise: float, floor: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Bounds on each paper centre's error along and across its line of sight; a
    `NearCluster`'s from its bisector (off by up to half a step) and from how far its
    distance moves when the bisector does."""
    cen = np.ascontiguousarray(_local(cl))
    n_hits = np.array([c.n_hits for c in cl], dtype=np.int64)
    partial = np.array([c.partial for c in cl], dtype=np.uint8)
    _, _, e_rng, e_lat, _ = _identification.view_arrays(
        cen, n_hits, partial, float(radius), float(step), True, float(noise), float(floor)
    )
    for i, c in enumerate(cl):
        if isinstance(c, NearCluster):
            dist = math.hypot(*c.centre_local)
            sig = noise * float(np.max(c.ranges)) + floor
            turned = [
                math.hypot(*near_centre(c.ranges, c.angles, c.inner, radius, h))
                for h in (-0.5 * step, 0.5 * step)
            ]
            e_rng[i] = max(abs(t - dist) for t in turned) + 3.0 * sig
            e_lat[i] = 0.5 * step * dist + 5.0 * sig
    return e_rng, e_lat


def _match(
    world: NDArray[np.float64],
    expected: NDArray[np.float64],
    gate: NDArray[np.float64],
) -> dict[int, int]:
    """Clusters to expected followers (row index -> cluster index), gated, one to one."""
    if world.shape[0] == 0 or expected.shape[0] == 0:
        return {}
    d = libm.hypot(
        world[None, :, 0] - expected[:, None, 0], world[None, :, 1] - expected[:, None, 1]
    )
    big = 1e9
    cost = np.where(d <= gate[:, None], d, big)
    rows, cols = linear_sum_assignment(cost)
    return {int(r): int(c) for r, c in zip(rows, cols, strict=True) if cost[r, c] < big}


def _cov(
    bearing_world: float,
    e_rng: float,
    e_lat: float,
    dist: float,
    e_lat_back: float,
) -> NDArray[np.float64]:
    """The estimate's covariance: along / across the line of sight, and the heading's
    from the two bearings' lateral errors (eq. 11)."""
    c, s = libm.fcos(bearing_world), libm.fsin(bearing_world)
    sr, sl = e_rng / BOUND_SIGMA, e_lat / BOUND_SIGMA
    out = np.zeros((3, 3))
    # rot diag(a, b) rot^T written out: numpy's matmul is BLAS's dgemm, whose last bits
    # (fused multiply-adds or not) depend on the CPU
    a, b = sr * sr, sl * sl
    out[0, 0] = c * a * c + s * b * s
    out[0, 1] = c * a * s - s * b * c
    out[1, 0] = s * a * c - c * b * s
    out[1, 1] = s * a * s + c * b * c
    d = max(dist, 1e-9)
    st = math.hypot(e_lat / d, e_lat_back / d) / BOUND_SIGMA
    out[2, 2] = st * st
    return out


def relocalise(
    ranges: NDArray[np.float64],
    mean: NDArray[np.float64],
    cov: NDArray[np.float64],
    tracked: NDArray[np.bool_],
    angles: NDArray[np.float64],
    radius: float,
    *,
    step: float,
    noise: float,
    floor: float,
    matrix: str = "leader",
    dropout: float = 0.0,
    shape_radius: float | None = None,
    d: str = "range",
    min_range: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], int]:
    """One sweep's estimates of the tracked followers by eqs. 9-21 alone.

    ``ranges`` (n + 1, beams) are every robot's measured ranges, ``mean`` / ``cov`` the
    poses expected now (row 0 the leader, whose pose is known), ``angles`` the beams'
    angles in the scanner's frame. Returns the new means and covariances (a follower
    not placed in this sweep keeps its expected pose and covariance) and how many
    followers this sweep placed. ``radius`` is the one eqs. 20-21 add (known, or the
    leader's estimate, `estimate_radius`); ``shape_radius`` (default ``radius``) the one
    that tells a robot's returns from a wall's (`segmentation.segment_scan`). ``d``:
    how eqs. 20-21's d is read (`D_READINGS`). ``min_range``: the sensor's
    (``lidar.min_range``), below which a disc's face returns nothing (`join_near`; 0:
    no disc is taken for that near).
    """
    if matrix not in MATRICES:
        raise ValueError(f"localization.matrix = {matrix!r}: must be one of {MATRICES}")
    if d not in D_READINGS:
        raise ValueError(f"localization.d = {d!r}: must be one of {D_READINGS}")
    n1 = mean.shape[0]
    mean = mean.copy()
    cov = cov.copy()
    want = [k for k in range(1, n1) if tracked[k]]
    if not want:
        return mean, cov, 0
    expected = mean[want, :2]
    spread = np.sqrt(np.maximum(cov[want, 0, 0] + cov[want, 1, 1], 0.0))
    gate = GATE_RADII * radius + BOUND_SIGMA * spread

    views: dict[int, list[Cluster]] = {}
    shape = radius if shape_radius is None else shape_radius

    def view(i: int) -> list[Cluster]:
        if i not in views:
            views[i] = _clusters(ranges[i], angles, shape, noise, floor, dropout, min_range)
            if d == "centre":
                views[i] = [_printed_d(c, radius) for c in views[i]]
        return views[i]

    placed: dict[int, tuple[int, int]] = {}  # follower -> (scanner, cluster)
    pos: dict[int, NDArray[np.float64]] = {}
    # placed from a disc partly hidden (its centre up to r to one side): a later
    # scanner that sees it whole (matrix "paper") places it again
    hidden: set[int] = set()
    expect = mean.copy()  # the poses expected, as they were before this sweep
    expect_cov = cov.copy()
    scanners = [0]
    poses = {0: mean[0].copy()}
    while scanners:
        i = scanners.pop(0)
        cl = view(i)
        if not cl:
            continue
        world = _to_world(poses[i], _local(cl))
        left = [r for r, k in enumerate(want) if (k not in placed or k in hidden) and k != i]
        got = _match(world, expected[left], gate[left])
        e_rng, e_lat = _bounds(cl, radius, step, noise, floor)
        for row, c in got.items():
            k = want[left[row]]
            if k in placed and cl[c].partial:
                continue  # seen partly hidden again: the first such view stands
            if radius != shape:  # matched on the shape's centres, placed with the estimate
                cl[c] = _recentred(cl[c], radius, shape)
                world[c] = _to_world(poses[i], _local(cl[c : c + 1]))[0]
            again = k in placed
            if again and any(
                j != k and math.hypot(*(pos[j] - world[c])) < GATE_RADII * radius for j in pos
            ):
                continue  # another follower placed there: this disc is that one
            back = _reciprocal(
                view(k), poses[i], world[c], expect[k, 2], radius, shape, step, noise, floor
            )
            bearing_world = libm.fatan2(world[c, 1] - poses[i][1], world[c, 0] - poses[i][0])
            if back is None:
                theta = float(expect[k, 2])  # the scanner is not in k's sweep: its heading stands
                e_back = math.inf
            else:
                alpha_back, e_back = back
                # eq. 11: theta_k = theta_i + alpha_ik - alpha_ki + pi
                alpha_ik = bearing_world - float(poses[i][2])
                theta = float(wrap_angle(float(poses[i][2]) + alpha_ik - alpha_back + math.pi))
            dist = float(math.hypot(*_local(cl)[c]))
            new = _cov(bearing_world, float(e_rng[c]), float(e_lat[c]), dist, e_back)
            if not math.isfinite(e_back):
                new[2, 2] = expect_cov[k, 2, 2]
            if i != 0:  # through a follower: its own pose's uncertainty comes along
                across = np.array([-libm.fsin(bearing_world), libm.fcos(bearing_world)])
                new[:2, :2] += cov[i, :2, :2] + cov[i, 2, 2] * dist * dist * np.outer(
                    across, across
                )
                new[2, 2] += cov[i, 2, 2]
            if again and new[0, 0] + new[1, 1] >= cov[k, 0, 0] + cov[k, 1, 1]:
                continue  # the whole view, through its scanner, is no surer: the first stands
            placed[k] = (i, c)
            pos[k] = world[c]
            if cl[c].partial:
                hidden.add(k)
            else:
                hidden.discard(k)
            mean[k] = (world[c, 0], world[c, 1], theta)
            cov[k] = new
            if matrix == "paper":
                poses[k] = mean[k].copy()
                if not again:
                    scanners.append(k)
    return mean, cov, len(placed)


def _reciprocal(
    cl: Sequence[Cluster],
    scanner_pose: NDArray[np.float64],
    at: NDArray[np.float64],
    heading: float,
    radius: float,
    shape: float,
    step: float,
    noise: float,
    floor: float,
) -> tuple[float, float] | None:
    """The scanner's bearing alpha_ki in follower k's sweep (eq. 11) and its lateral
    error bound: k's cluster that, from ``at`` with the expected ``heading``, lands
    nearest the scanner, within the gate; None if none does."""
    if not cl:
        return None
    pose = np.array([at[0], at[1], heading])
    world = _to_world(pose, _local(cl))
    d = libm.hypot(world[:, 0] - scanner_pose[0], world[:, 1] - scanner_pose[1])
    c = int(np.argmin(d))
    # the heading may be off by a few degrees: allow the arc that turns at this distance
    dist = float(math.hypot(*_local(cl)[c]))
    if d[c] > GATE_RADII * radius + 0.2 * dist:
        return None
    chosen = _recentred(cl[c], radius, shape)
    _, e_lat = _bounds([chosen], radius, step, noise, floor)
    return float(chosen.bearing), float(e_lat[0])


def radius_from_cluster(
    ranges: NDArray[np.float64], angles: NDArray[np.float64], step: float
) -> float:
    """Eq. 19 for the robot's radius from one cluster of consecutive hits.

    Eq. 19 is the distance r from the centre (x0, y0) to a beam's line; for a beam that
    grazes the disc it is the radius. The centre is where eqs. 20-21 put it, on the
    shortest beam k at d_k + r, so a beam at angle delta from beam k passes the centre
    at (d_k + r) |sin delta|, and that equals r when r = d_k s / (1 - s), s = |sin delta|.
    The grazing beam lies between a cluster's outermost hit (which passes within r)
    and the next beam out (which missed: beyond r); each side's estimate is the mean of
    those two bounds, and the cluster's the mean of its two sides. nan with fewer than
    three hits.
    """
    ranges = np.asarray(ranges, dtype=float)
    angles = np.asarray(angles, dtype=float)
    if ranges.shape[0] < 3:
        return math.nan
    k = int(np.argmin(ranges))
    d = float(ranges[k])

    def bound(delta: float) -> float:
        s = abs(libm.fsin(delta))
        return d * s / (1.0 - s) if s < 1.0 else math.inf

    sides = []
    for edge, out in ((angles[0], angles[0] - step), (angles[-1], angles[-1] + step)):
        inner = bound(float(wrap_angle(edge - angles[k])))
        outer = bound(float(wrap_angle(out - angles[k])))
        sides.append(0.5 * (inner + outer))
    return float(np.mean(sides))


def _runs(
    ranges: NDArray[np.float64], angles: NDArray[np.float64], step: float
) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Runs of consecutive returns (the sweep wraps), broken at a missing return or where
    two neighbouring hits are farther apart than three beams' width at their range:
    what the leader can cut without a model of a robot's size."""
    n = ranges.shape[0]
    ok = np.isfinite(ranges)
    start = 0 if ok.all() or not ok.any() else int(np.flatnonzero(~ok)[0])
    order = (np.arange(n) + start) % n
    rng = np.where(ok, ranges, 0.0)
    pts = np.column_stack((rng * libm.cos(angles), rng * libm.sin(angles)))
    out: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
    run: list[int] = []
    for b in order.tolist():
        if ok[b] and run:
            a = run[-1]
            gap = float(math.hypot(*(pts[b] - pts[a])))
            if gap > 3.0 * step * max(ranges[a], ranges[b]):
                out.append((ranges[run], angles[run]))
                run = []
        if ok[b]:
            run.append(b)
        elif run:
            out.append((ranges[run], angles[run]))
            run = []
    if run:
        out.append((ranges[run], angles[run]))
    return out


def _circle_radius(ranges: NDArray[np.float64], angles: NDArray[np.float64]) -> float:
    """The radius of the circle through a run's first, middle and last hits (inf when
    they are in line)."""
    k = [0, ranges.shape[0] // 2, ranges.shape[0] - 1]
    (ax, ay), (bx, by), (cx, cy) = (
        (ranges[j] * libm.fcos(angles[j]), ranges[j] * libm.fsin(angles[j])) for j in k
    )
    den = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    if abs(den) < 1e-12:
        return math.inf
    a2, b2, c2 = ax * ax + ay * ay, bx * bx + by * by, cx * cx + cy * cy
    ux = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / den
    uy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / den
    return math.hypot(ax - ux, ay - uy)


def estimate_radius(
    ranges: NDArray[np.float64],
    angles: NDArray[np.float64],
    nominal: float,
    *,
    step: float,
    most: float = 3.0,
) -> float:
    """The robots' radius as the leader estimates it from its own sweep (eq. 19,
    `radius_from_cluster`), the median over the sweep's runs of 3+ returns (`_runs`)
    that bend like a disc: the circle through a run's ends and middle has a radius
    below ``most`` times ``nominal`` (walls are straight), and both its neighbours
    are farther than it (no edge hidden). With no such run, ``nominal``."""
    est = []
    for rr, aa in _runs(np.asarray(ranges, dtype=float), np.asarray(angles, dtype=float), step):
        if rr.shape[0] < 3 or not _circle_radius(rr, aa) < most * nominal:
            continue
        e = radius_from_cluster(rr, aa, step)
        if math.isfinite(e) and _edges_clear(ranges, angles, rr, aa, step):
            est.append(e)
    return float(np.median(est)) if est else float(nominal)


def _edges_clear(
    ranges: NDArray[np.float64],
    angles: NDArray[np.float64],
    rr: NDArray[np.float64],
    aa: NDArray[np.float64],
    step: float,
) -> bool:
    """Both beams just outside the run returned nothing nearer than the run: its disc's
    edges are seen, not hidden by something in front."""
    n = ranges.shape[0]
    for edge, side in ((aa[0], -1), (aa[-1], 1)):
        b = (int(round(float(edge) / step)) + side) % n
        if np.isfinite(ranges[b]) and ranges[b] < float(np.max(rr)):
            return False
    return True
