"""The leader localises its followers from their LIDAR reports (paper, Step 1, eqs. 9-21).

Each robot's sweep is first cut into disc clusters (`polyform_gui.core.segmentation`).
Then `localize` identifies who is where. The leader knows only its own pose. Its clusters
are unlabelled, and so are the ones in each follower's report, including the one that is
the leader. A hypothesis "follower j is the robot at spot s, and j's cluster k is the
robot a that saw s" is feasible when the two centre distances agree (the distance matrix
A is symmetric, eq. 10); it fixes j's heading from the reciprocal bearings (eq. 11),
theta_j = theta_a + alpha_aj - alpha_ja + pi. The hypothesis is scored 1 + (j's other
clusters that, carried into the arena with that pose, land on robots already seen) -
(those that land where a placed robot's nearest beam went past) - (robots already seen
that j's nearest beam went past), and it is rejected outright when it contradicts free
space beyond doubt (a beam that must hit the robot wherever it is within its error bound
read past it); the hypotheses free space refutes are found for all of a follower's at once
(`_not_refuted`), so only the plausible few are scored one by one. Followers and spots
are matched globally
(`scipy.optimize.linear_sum_assignment`, gated), and a match is kept only if it is forced,
i.e. forbidding it lowers the best total score, and has at least one corroboration
(`MIN_SCORE`). When a round accepts nothing so, a follower is still placed where one
hypothesis is clearly better than every rival by its residual (`_lone_matches`): a
leader that sees a single follower, the rest hidden behind it, can then place it, and
the others through it. A follower that fits several spots equally well (a symmetric
layout) stays None rather than being guessed. Localised followers become anchors for the
next round, which places the followers the leader cannot see through them ("relay");
rounds repeat until nothing new. Then each pose is refined by weighted least squares
over all its identified mutual sightings. Last, a placement that leaves most of the
follower's own clusters on no placed robot (`_unexplained`: a chance match in a crowd)
is forgotten, and the rounds run again without that follower.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree

from . import _identification, libm
from .geometry import wrap_angle
from .lidar import Scan
from .segmentation import (
    ESTIMATORS,
    RANGE_FLOOR,
    RANGE_NOISE,
    Cluster,
    _sigma,
    segment_scan,
)

# Least score (1 + corroborated sightings - sightings contradicted) for a match.
MIN_SCORE = 2
#: An uncorroborated hypothesis stands (`_lone_matches`) only where its residual
#: relative to its gate (`_Hyp.quality`) is this many times smaller than each rival's,
#: and by `TIE_MARGIN` at least, or no larger with a higher score (`_clearly_better`).
#: Looked at on the 45 layouts of 3-10 followers (seeds 0-999 of the scale benchmark's
#: geometry) where identification had left followers unplaced: of 171 hypotheses free
#: space did not refute, the right ones' quality was 0.003-0.45 (two above 1, beside a
#: right rival at another sighting of the same robot), the 113 wrong ones' 0.08-1.7,
#: mostly mirror images (two followers at a similar distance from the anchor,
#: swapped); these bounds accepted none of the wrong.
TIE_RATIO = 3.0
TIE_MARGIN = 0.1

# --------------------------------------------------------------------------- localisation


@dataclass(frozen=True)
class Estimate:
    """A follower's estimated pose. ``how`` is "direct" (matched to one of the leader's own
    clusters) or "relay" (placed through follower ``via``, already localised)."""

    x: float
    y: float
    theta: float
    how: str
    via: int | None
    residual: float


@dataclass(frozen=True, eq=False)
class Localization:
    """The leader's picture (eqs. 10-11).

    ``estimates[j - 1]`` is follower j's estimate, None when it could not be placed
    unambiguously. ``A[i, j]`` / ``B[i, j]`` are the centre distance / bearing (robot i's
    frame) of robot j as robot i measured it, nan where i's report has no identified
    cluster for j (or i is not localised); the diagonal of A is 0.
    """

    estimates: tuple[Estimate | None, ...]
    A: NDArray[np.float64]
    B: NDArray[np.float64]
    clusters: tuple[tuple[Cluster, ...], ...]

    @property
    def n_localised(self) -> int:
        return sum(e is not None for e in self.estimates)


@dataclass
class _View:
    """One robot's clusters as arrays: local centres, distances, bearings, gates."""

    centres: NDArray[np.float64]  # (m, 2)
    dist: NDArray[np.float64]
    bear: NDArray[np.float64]
    e_rng: NDArray[np.float64]  # bound on the centre's error along the line of sight
    e_lat: NDArray[np.float64]  # ... and across it
    gate: NDArray[np.float64]  # bound on the centre's position error, at most 1.5 r
    partial: NDArray[np.bool_]
    n_hits: NDArray[np.int64]
    scan: Scan


@dataclass
class _Spot:
    """A robot seen by an anchor and not yet identified."""

    xy: NDArray[np.float64]
    obs: list[tuple[int, int]]  # (anchor robot, its cluster index)
    gate: float


@dataclass
class _Hyp:
    score: int
    quality: float  # smaller is better, tie-break only
    pose: tuple[float, float, float]
    anchor: int
    cluster_k: int
    residual: float
    weak: bool = False  # the distance match uses a partly hidden cluster


def _error_bounds(
    cl: Sequence[Cluster],
    radius: float,
    step: float,
    estimator: str,
    range_noise: float,
    range_floor: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Bounds (about 4 sigma) on each centre estimate's error along and across the beam.

    Measured on simulated sweeps: a fit to 3+ hits is off by at most ~4 sigma of a
    range reading. The paper's estimate is off sideways by up to half a step (the shortest
    beam need not point at the centre, eqs. 20-21) and too far by the matching sagitta;
    with 1-2 hits the one beam may graze the disc anywhere, up to r either way.
    """
    if not cl:
        return np.zeros(0), np.zeros(0)
    cen = np.array([c.centre_local for c in cl], dtype=float)
    D = libm.hypot(cen[:, 0], cen[:, 1])
    sig = _sigma(D, range_noise, range_floor)
    n = np.array([c.n_hits for c in cl])
    part = np.array([c.partial for c in cl], dtype=bool)
    half_w = libm.arcsin(np.minimum(1.0, radius / np.maximum(D, radius)))
    eps = np.where(n < 3, np.minimum(half_w, step), 0.5 * step)  # shortest beam's offset
    sag = np.minimum(radius, D**2 * eps**2 / (2.0 * radius))
    lat = np.minimum(radius, D * eps)
    p_rng, p_lat = sag + 3.0 * sig, np.where(part, np.maximum(lat, 0.6 * radius), lat) + 5.0 * sig
    if estimator == "paper":
        return p_rng, p_lat
    fit = n >= 3
    return np.where(fit, 4.0 * sig, p_rng), np.where(fit, 4.0 * sig, p_lat)


def localize(
    scans: Sequence[Scan],
    radius: float,
    estimator: str = "fit",
    leader_pose: tuple[float, float, float] | None = None,
    *,
    range_noise: float = RANGE_NOISE,
    range_floor: float = RANGE_FLOOR,
    anchors: dict[int, tuple[float, float, float]] | None = None,
    clutter: bool = False,
    dropout: float = 0.0,
) -> Localization:
    """Estimate every follower's pose from all robots' sweeps (Step 1, eqs. 9-21).

    ``scans[0]`` is the leader's; its ``pose`` (or ``leader_pose``) is the only pose read.
    ``range_noise`` / ``range_floor`` are the noise model the leader assumes for gates.
    ``anchors`` are followers whose poses the leader already knows (its estimates while
    they drive): they are placed from the start and held fixed, and only the others are
    looked for; their entries in ``estimates`` stay None. ``clutter``: the scene holds
    things besides robots (obstacles), so a follower's cluster that lands where another
    placed robot also saw something is explained by it (`_unexplained`). ``dropout``:
    the share of returns the sensor drops (``lidar.dropout``), for `segment_scan`.
    """
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator = {estimator!r}: must be one of {ESTIMATORS}")
    if len(scans) < 1:
        raise ValueError("localize needs at least the leader's scan")
    n1 = len(scans)
    lp = tuple(float(v) for v in (leader_pose if leader_pose is not None else scans[0].pose))
    clusters = tuple(
        tuple(
            segment_scan(
                s,
                radius,
                estimator,
                range_noise=range_noise,
                range_floor=range_floor,
                dropout=dropout,
            )
        )
        for s in scans
    )
    views = []
    for s, cl in zip(scans, clusters, strict=True):
        cen = np.array([c.centre_local for c in cl], dtype=float).reshape(-1, 2)
        e_rng, e_lat = _error_bounds(cl, radius, s.step_rad, estimator, range_noise, range_floor)
        views.append(
            _View(
                centres=cen,
                dist=libm.hypot(cen[:, 0], cen[:, 1]),
                bear=libm.arctan2(cen[:, 1], cen[:, 0]),
                e_rng=e_rng,
                e_lat=e_lat,
                gate=np.minimum(libm.hypot(e_rng, e_lat), 1.5 * radius),
                partial=np.array([c.partial for c in cl], dtype=bool),
                n_hits=np.array([c.n_hits for c in cl], dtype=np.int64),
                scan=s,
            )
        )
    ctx = _Context(views, radius, range_noise, range_floor)

    poses: dict[int, tuple[float, float, float]] = {0: lp}  # type: ignore[dict-item]
    for j, pose in (anchors or {}).items():
        if not 0 < j < n1:
            raise ValueError(f"anchors: robot {j} is not a follower of these {n1} scans")
        poses[j] = (float(pose[0]), float(pose[1]), float(pose[2]))
    found: dict[int, Estimate] = {}
    barred: set[int] = set()
    while True:
        while True:
            accepted = _round(ctx, poses, barred)
            if not accepted:
                break
            for j, h in accepted.items():
                poses[j] = h.pose
                found[j] = Estimate(
                    x=h.pose[0],
                    y=h.pose[1],
                    theta=h.pose[2],
                    how="direct" if h.anchor == 0 else "relay",
                    via=None if h.anchor == 0 else h.anchor,
                    residual=h.residual,
                )
        ident = _identify(ctx, poses)
        seen = _seen_by(ident)
        for _ in range(2):
            for j in sorted(found):
                pose, res = _refine(ctx, poses, ident, j, seen.get(j, []))
                poses[j] = pose
                e = found[j]
                found[j] = Estimate(pose[0], pose[1], pose[2], e.how, e.via, res)
        ident = _identify(ctx, poses)
        wrong = _unexplained(ctx, poses, found, clutter)
        if not wrong:
            break
        # a pose that leaves most of the follower's own sightings on no robot is a chance
        # match in a crowd: forget it (and look again for the others without it)
        for j in wrong:
            del found[j], poses[j]
        barred.update(wrong)
    A, B = _matrices(ctx, ident, n1)
    return Localization(
        estimates=tuple(found.get(j) for j in range(1, n1)), A=A, B=B, clusters=clusters
    )


class _Context:
    def __init__(
        self, views: list[_View], radius: float, range_noise: float, range_floor: float
    ) -> None:
        self.views = views
        self.r = radius
        self.noise = range_noise
        self.floor = range_floor
        self.ranges = np.array([v.scan.ranges for v in views], dtype=float)
        # every view's per-cluster values end to end, robot i's from offset[i]: lookups
        # of many (robot, cluster) pairs at once
        sizes = [v.centres.shape[0] for v in views]
        self.offset = np.concatenate(([0], np.cumsum(sizes, dtype=np.int64)))
        self.flat_dist = np.concatenate([v.dist for v in views])
        self.flat_rng = np.concatenate([v.e_rng for v in views])
        self.flat_bear = np.concatenate([v.bear for v in views])
        self.flat_lat = np.concatenate([v.e_lat for v in views])
        self.flat_gate = np.concatenate([v.gate for v in views])
        self._world: dict[int, tuple[tuple[float, float, float], NDArray[np.float64]]] = {}

    def world(self, i: int, pose: tuple[float, float, float]) -> NDArray[np.float64]:
        """Robot i's cluster centres in the arena frame under ``pose`` (eqs. 12-13).

        The answer for each robot's latest pose is kept (read-only): the rounds and the
        refinement ask for the same placed robots' centres many times over."""
        hit = self._world.get(i)
        if hit is not None and hit[0] == pose:
            return hit[1]
        v = self.views[i]
        c, s = math.cos(pose[2]), math.sin(pose[2])
        x = pose[0] + c * v.centres[:, 0] - s * v.centres[:, 1]
        y = pose[1] + s * v.centres[:, 0] + c * v.centres[:, 1]
        out = np.column_stack((x, y))
        out.flags.writeable = False
        self._world[i] = (pose, out)
        return out

    def free(
        self,
        i: int,
        pose: tuple[float, float, float],
        pts: NDArray[np.float64],
        unc: NDArray[np.float64],
        strict: bool = True,
    ) -> NDArray[np.bool_]:
        """Which world points robot i's beams clearly passed through (no robot there).

        ``unc`` bounds how far each point may be from the robot it stands for. Only beams
        that would hit that robot wherever it is within the bound are asked; one of them
        reading clearly beyond it is proof. No return (inf) proves nothing (dropout).
        With ``strict=False`` the beam nearest the point's bearing decides alone, whatever
        ``unc``: a hint (the robot may sit beside that beam), not a proof.
        """
        return self.free_many([i], {i: pose}, pts, unc, strict)

    def free_many(
        self,
        robots: Sequence[int],
        poses: dict[int, tuple[float, float, float]],
        pts: NDArray[np.float64],
        unc: NDArray[np.float64],
        strict: bool = True,
    ) -> NDArray[np.bool_]:
        """`free` for several scanning robots at once: True where any of them proves
        (or, with ``strict=False``, hints) that a point is empty."""
        P = pts.shape[0]
        if P == 0 or not robots:
            return np.zeros(P, dtype=bool)
        idx = np.asarray(robots, dtype=np.int64)
        pose = np.array([poses[i] for i in robots], dtype=float)  # (m, 3)
        return self.free_any(idx, pose, pts, np.asarray(unc, dtype=float).reshape(-1), strict)

    def free_any(
        self,
        scanners: NDArray[np.int64],
        poses: NDArray[np.float64],
        pts: NDArray[np.float64],
        unc: NDArray[np.float64],
        strict: bool = True,
        margin: float = 0.0,
    ) -> NDArray[np.bool_]:
        """Per point, `free_pairs` for every one of ``scanners`` (at ``poses``), any of
        them: the same answer as the pairs tiled out, without tiling them."""
        if pts.shape[0] == 0:
            return np.zeros(0, dtype=bool)
        return np.asarray(
            _identification.free_any(*_kernel_args(self, scanners, poses, pts, unc, strict, margin))
        )

    def free_pairs(
        self,
        scanner: NDArray[np.int64],
        pose: NDArray[np.float64],
        pts: NDArray[np.float64],
        unc: NDArray[np.float64],
        strict: bool = True,
        margin: float = 0.0,
    ) -> NDArray[np.bool_]:
        """`free` pair by pair: does robot ``scanner[i]``'s sweep, taken from
        ``pose[i]``, prove (or hint) that ``pts[i]`` (within ``unc[i]``) is empty?

        A hint with ``margin`` > 0 holds only where it would hold however the pose is
        rounded: every threshold moved by ``margin`` against it, and no hint at all for a
        point that falls halfway between two beams."""
        if pts.shape[0] == 0:
            return np.zeros(0, dtype=bool)
        return np.asarray(
            _identification.free_pairs(*_kernel_args(self, scanner, pose, pts, unc, strict, margin))
        )

    def beams_through_references(
        self,
        j: int,
        h_r: NDArray[np.int64],
        q_r: NDArray[np.int64],
        pose: NDArray[np.float64],
        dtheta: NDArray[np.float64],
        g_ac: NDArray[np.float64],
        ref_xy: NDArray[np.float64],
        ref_g: NDArray[np.float64],
        bound: NDArray[np.int64],
    ) -> tuple[NDArray[np.bool_], NDArray[np.int64]]:
        """`_identification.beams_through_references` on this context's sweeps."""
        f64 = np.float64
        proved, hints = _identification.beams_through_references(
            self.ranges,
            int(j),
            np.ascontiguousarray(h_r, dtype=np.int64),
            np.ascontiguousarray(q_r, dtype=np.int64),
            np.ascontiguousarray(pose, dtype=f64),
            np.ascontiguousarray(dtheta, dtype=f64),
            np.ascontiguousarray(g_ac, dtype=f64),
            np.ascontiguousarray(ref_xy, dtype=f64),
            np.ascontiguousarray(ref_g, dtype=f64),
            np.ascontiguousarray(bound, dtype=np.int64),
            float(self.r),
            float(self.noise),
            float(self.floor),
            _REFUTE_MARGIN,
        )
        return np.asarray(proved), np.asarray(hints)


def _kernel_args(
    ctx: _Context,
    scanners: NDArray[np.int64],
    poses: NDArray[np.float64],
    pts: NDArray[np.float64],
    unc: NDArray[np.float64],
    strict: bool,
    margin: float,
) -> tuple[
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    float,
    float,
    float,
    bool,
    float,
]:
    """The arguments of `_identification.free_pairs` and `_identification.free_any`, as
    they type them."""
    return (
        ctx.ranges,
        np.ascontiguousarray(scanners, dtype=np.int64).reshape(-1),
        np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 3),
        np.ascontiguousarray(pts, dtype=np.float64).reshape(-1, 2),
        np.ascontiguousarray(unc, dtype=np.float64).reshape(-1),
        float(ctx.r),
        float(ctx.noise),
        float(ctx.floor),
        bool(strict),
        float(margin),
    )


#: A placed follower whose own sweep leaves at least `UNEXPLAINED_LIMIT` clusters on no
#: placed robot, and fewer than `EXPLAINED_SHARE` of them on one, is taken for a chance
#: match and forgotten. Checked on 255 seeded layouts of 3-50 followers at the scale
#: benchmark's density (30 of them with 10 % of the beams lost): of 1,770 right placements
#: one (among 50 followers) was forgotten, and both misplacements (by 90-250) were; a
#: forgotten follower is looked for again while the others drive (closed loop).
UNEXPLAINED_LIMIT = 3
EXPLAINED_SHARE = 0.6


def _unexplained(
    ctx: _Context,
    poses: dict[int, tuple[float, float, float]],
    found: dict[int, Estimate],
    clutter: bool = False,
) -> list[int]:
    """Placed followers whose own clusters mostly land on no placed robot (within the
    gate `_identify` uses; a disc split in two by a lost beam is explained twice). With
    ``clutter`` a cluster landing on another placed robot's cluster (a thing both saw:
    an obstacle stands still and looks the same from everywhere) is explained too."""
    ids = sorted(poses)
    xy = np.array([poses[i][:2] for i in ids], dtype=float)
    seen_by = {i: ctx.world(i, poses[i]) for i in ids} if clutter else {}
    out = []
    for j in sorted(found):
        v = ctx.views[j]
        m = v.centres.shape[0]
        if m < UNEXPLAINED_LIMIT:
            continue
        w = ctx.world(j, poses[j])
        d = libm.hypot(w[:, None, 0] - xy[None, :, 0], w[:, None, 1] - xy[None, :, 1])
        d[:, ids.index(j)] = np.inf
        if clutter:
            others = [seen_by[i] for i in ids if i != j]
            pts = np.vstack(others) if others else np.zeros((0, 2))
            if len(pts):
                dc = libm.hypot(w[:, None, 0] - pts[None, :, 0], w[:, None, 1] - pts[None, :, 1])
                d = np.hstack((d, dc))
        gate = np.minimum(v.gate + 0.5 * ctx.r, 1.5 * ctx.r)
        seen = int(np.sum(d.min(axis=1) <= gate))
        if m - seen >= UNEXPLAINED_LIMIT and seen < EXPLAINED_SHARE * m:
            out.append(j)
    return out


def _round(
    ctx: _Context, poses: dict[int, tuple[float, float, float]], barred: set[int] | None = None
) -> dict[int, _Hyp]:
    """One round: match the not-yet-localised followers (but the ``barred``) to spots
    seen by the anchors; when no match is corroborated, the lone ones (`_lone_matches`)."""
    n1 = len(ctx.views)
    known = sorted(poses)
    unknown = [j for j in range(1, n1) if j not in poses and j not in (barred or ())]
    if not unknown:
        return {}
    known_xy = np.array([poses[i][:2] for i in known], dtype=float)

    # Spots: anchors' clusters that are not a robot already placed, merged across anchors.
    spots: list[_Spot] = []
    for a in known:
        v = ctx.views[a]
        w = ctx.world(a, poses[a])
        if w.shape[0] == 0:
            continue
        dk = libm.hypot(known_xy[None, :, 0] - w[:, None, 0], known_xy[None, :, 1] - w[:, None, 1])
        placed = (dk <= np.minimum(v.gate + 0.5 * ctx.r, 1.5 * ctx.r)[:, None]).any(axis=1)
        for c in np.flatnonzero(~placed).tolist():  # not a robot already placed
            g = float(v.gate[c])
            for s in spots:
                if math.hypot(*(s.xy - w[c])) <= max(g, s.gate):
                    s.obs.append((a, c))
                    break
            else:
                spots.append(_Spot(w[c].copy(), [(a, c)], g))
    if not spots:
        return {}
    spot_xy = np.array([s.xy for s in spots])
    spot_g = np.array([s.gate for s in spots])

    hyps: dict[tuple[int, int], _Hyp] = {}
    # A hypothesis none of whose other sightings can land on any robot seen scores at
    # most 1, below MIN_SCORE: with more than one follower or spot in play it can never
    # be accepted, so a vectorised test finds them first and only the rest are evaluated.
    prune = not (len(unknown) == 1 and len(spots) == 1)
    refs = np.vstack((known_xy, spot_xy))
    # every anchor's sighting of every spot, (spot, anchor, cluster), spot by spot
    obs = np.array([(si, a, c) for si, s in enumerate(spots) for a, c in s.obs], dtype=np.int64)
    ac = ctx.offset[obs[:, 1]] + obs[:, 2]
    obs_dist, obs_rng = ctx.flat_dist[ac], ctx.flat_rng[ac]
    feasible: dict[int, list[tuple[int, int, int, int]]] = {}
    evaluated: dict[tuple[int, int, int, int, int], _Hyp | None] = {}  # for `_lone_matches`
    for j in unknown:
        vj = ctx.views[j]
        if vj.centres.shape[0] == 0:
            continue
        # j's clusters k as far from j as the anchor's sighting is from the anchor
        o, ks = np.nonzero(
            np.abs(vj.dist[None, :] - obs_dist[:, None])
            <= libm.hypot(obs_rng[:, None], vj.e_rng[None, :])
        )
        cand = list(zip(*(x.tolist() for x in (obs[o, 0], obs[o, 1], obs[o, 2], ks)), strict=True))
        if not cand:
            continue
        feasible[j] = cand
        hopeful = _could_corroborate(ctx, poses, j, cand, refs) if prune else None
        by_spot: dict[int, list[tuple[int, int, int]]] = {}
        for h_i, (si, a, c, k) in enumerate(cand):
            if hopeful is None or hopeful[h_i]:
                by_spot.setdefault(si, []).append((a, c, k))
        if prune and by_spot:
            by_spot = _not_refuted(ctx, poses, known, known_xy, spot_xy, spot_g, j, by_spot)
        for si, todo in by_spot.items():
            best: _Hyp | None = None
            for a, c, k in todo:
                h = _evaluate(ctx, poses, known, known_xy, spot_xy, spot_g, si, j, a, c, k)
                evaluated[(j, si, a, c, k)] = h
                if h is not None and (
                    best is None or (h.score, -h.quality) > (best.score, -best.quality)
                ):
                    best = h
            if best is not None:
                hyps[(j, si)] = best
    lone_args = (ctx, poses, known, known_xy, spot_xy, spot_g, feasible, evaluated)
    if not hyps:
        return _lone_matches(*lone_args) if prune else {}

    rows = unknown
    nr, ns = len(rows), len(spots)
    score = np.full((nr, ns), -np.inf)
    qual = np.zeros((nr, ns))
    for (j, si), h in hyps.items():
        score[rows.index(j), si] = h.score
        qual[rows.index(j), si] = h.quality
    chosen, total = _assign(score, qual)
    accepted: dict[int, _Hyp] = {}
    for ri, si in chosen:
        forbidden = score.copy()
        forbidden[ri, si] = -np.inf
        _, alt = _assign(forbidden, qual)
        # One corroboration at least, unless a lone follower meets a lone spot (a team of
        # one, or the last follower left): a distance alone matches by chance too often.
        h = hyps[(rows[ri], si)]
        need = 1 if (nr == 1 and ns == 1) else MIN_SCORE
        if h.weak:
            need += 1  # the reciprocal sighting rests on a partly hidden disc: ask for more
        if total - alt >= 1 and h.score >= need:
            accepted[rows[ri]] = hyps[(rows[ri], si)]
    if not accepted and prune:
        return _lone_matches(*lone_args)
    return accepted


def _clearly_better(h: _Hyp, g: _Hyp) -> bool:
    """Is hypothesis ``h`` clearly better than ``g``? Its gate-relative residual
    (`_Hyp.quality`) is at least `TIE_RATIO` times smaller, by `TIE_MARGIN` at least, or
    it is no larger and ``h`` has the higher score."""
    if h.score > g.score and h.quality <= g.quality:
        return True
    return g.quality >= TIE_RATIO * h.quality + TIE_MARGIN


def _lone_matches(
    ctx: _Context,
    poses: dict[int, tuple[float, float, float]],
    known: list[int],
    known_xy: NDArray[np.float64],
    spot_xy: NDArray[np.float64],
    spot_g: NDArray[np.float64],
    feasible: dict[int, list[tuple[int, int, int, int]]],
    evaluated: dict[tuple[int, int, int, int, int], _Hyp | None],
) -> dict[int, _Hyp]:
    """The matches a round may make when none is corroborated (`MIN_SCORE`): follower j
    at the pose of a hypothesis that free space does not refute, that rests on no partly
    hidden disc, and that is `_clearly_better` than each rival: j's hypotheses that put
    it elsewhere (r away or more) or turned otherwise (by 0.5 rad or more), and the
    other followers' that put them where both cannot stand (within 2 r). The hypotheses
    tried are every one whose distances fit (``feasible``), not only those that could
    be corroborated; ``evaluated`` holds those the round scored already, by (j, spot, a,
    c, k).

    The robot at a spot sees its anchor back (eq. 10), so its own hypothesis is among the
    spot's, and the distances of the two ends agree to the noise; another follower's fit
    by chance is off by more, and where it lands its other sightings rarely escape free
    space. Without this a leader that sees a single follower, the others hidden behind
    it, could place nobody: that follower's other sightings land on robots the leader
    has not seen, so nothing corroborates it, and the run failed at once (7 of 1,000
    layouts of 3 followers at the scale benchmark's density). Asked only when a round
    accepts nothing else."""
    hyps: list[tuple[int, _Hyp]] = []
    for j, cand in feasible.items():
        for si, a, c, k in cand:
            key = (j, si, a, c, k)
            if key in evaluated:
                h = evaluated[key]
            else:
                h = _evaluate(ctx, poses, known, known_xy, spot_xy, spot_g, si, j, a, c, k)
            if h is not None:
                hyps.append((j, h))

    def rival(j: int, h: _Hyp, jj: int, g: _Hyp) -> bool:
        apart = math.dist(g.pose[:2], h.pose[:2])
        if jj != j:
            return apart < 2.0 * ctx.r
        return apart >= ctx.r or abs(float(wrap_angle(g.pose[2] - h.pose[2]))) >= 0.5

    out: dict[int, _Hyp] = {}
    for j, h in hyps:
        if h.weak or not all(
            _clearly_better(h, g) for jj, g in hyps if g is not h and rival(j, h, jj, g)
        ):
            continue
        best = out.get(j)
        if best is None or h.quality < best.quality:
            out[j] = h
    return out


def _could_corroborate(
    ctx: _Context,
    poses: dict[int, tuple[float, float, float]],
    j: int,
    cand: list[tuple[int, int, int, int]],
    refs: NDArray[np.float64],
) -> NDArray[np.bool_]:
    """For each hypothesis (spot, anchor a, a's cluster c, j's cluster k) of follower j:
    could one of j's other clusters, carried into the arena with the pose it implies,
    land within 1.5 r (the widest gate `_evaluate` uses) of a robot seen?"""
    vj = ctx.views[j]
    arr = np.array([(a, c, k) for _, a, c, k in cand], dtype=np.int64)
    a_i, c_i, k_i = arr[:, 0], arr[:, 1], arr[:, 2]
    pa = _pose_table(poses, len(ctx.views))[a_i]
    ac = ctx.offset[a_i] + c_i
    dist_a, bear_a = ctx.flat_dist[ac], ctx.flat_bear[ac]
    theta = pa[:, 2] + bear_a - vj.bear[k_i] + math.pi
    dirw = pa[:, 2] + bear_a
    d = 0.5 * (dist_a + vj.dist[k_i])
    px, py = pa[:, 0] + d * libm.cos(dirw), pa[:, 1] + d * libm.sin(dirw)
    c, s = libm.cos(theta), libm.sin(theta)
    cx, cy = vj.centres[:, 0], vj.centres[:, 1]
    wx = px[:, None] + c[:, None] * cx[None, :] - s[:, None] * cy[None, :]  # (H, m)
    wy = py[:, None] + s[:, None] * cx[None, :] + c[:, None] * cy[None, :]
    H, m = wx.shape
    p, q = _pairs_within(wx, wy, refs, 1.5 * ctx.r)
    gap = libm.hypot(wx.reshape(-1)[p] - refs[q, 0], wy.reshape(-1)[p] - refs[q, 1])
    near = np.zeros(H * m, dtype=bool)
    near[p[gap <= 1.5 * ctx.r]] = True
    near = near.reshape(H, m)
    near[np.arange(len(cand)), k_i] = False  # cluster k is the anchor itself
    return np.asarray(near.any(axis=1))


def _pose_table(poses: dict[int, tuple[float, float, float]], n1: int) -> NDArray[np.float64]:
    """``poses`` as an (n1, 3) array, NaN for the robots not placed."""
    out = np.full((n1, 3), np.nan)
    for i, p in poses.items():
        out[i] = p
    return out


def _pairs_within(
    wx: NDArray[np.float64], wy: NDArray[np.float64], refs: NDArray[np.float64], radius: float
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """(flat index into ``wx``, row of ``refs``) of every pair that may be within
    ``radius``: the candidates of a grid lookup (`_identification.pairs_within`), a hair
    wider than ``radius``, for the caller to decide exactly with its own arithmetic."""
    if refs.shape[0] == 0 or wx.size == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    p, q = _identification.pairs_within(
        np.ascontiguousarray(wx, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(wy, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(refs, dtype=np.float64),
        float(radius * (1.0 + 1e-6) + 1e-6),
    )
    return np.asarray(p), np.asarray(q)


# How much `_not_refuted` widens every bound, so that rounding can never make it refute a
# hypothesis that `_evaluate` would keep.
_REFUTE_MARGIN = 1e-7
# Scanners asked first about each point (the nearest); the rest only for what is left.
_FIRST_SCANNERS = 6


def _not_refuted(
    ctx: _Context,
    poses: dict[int, tuple[float, float, float]],
    known: list[int],
    known_xy: NDArray[np.float64],
    spot_xy: NDArray[np.float64],
    spot_g: NDArray[np.float64],
    j: int,
    by_spot: dict[int, list[tuple[int, int, int]]],
) -> dict[int, list[tuple[int, int, int]]]:
    """``by_spot`` without the hypotheses `_evaluate` would reject for free space, found for
    all of follower j's hypotheses at once.

    `_evaluate` rejects a hypothesis when a placed robot's beams prove one of j's
    unmatched claims (or j's own spot) empty, or when j's beams, from the hypothesised
    pose, prove a reference robot that no claim matched empty. A claim farther than its
    tolerance from every reference cannot be matched, and a reference farther than every
    claim's tolerance cannot be used, whatever order the matching takes; so testing only
    those, with every bound widened by `_REFUTE_MARGIN`, refutes a subset of what
    `_evaluate` rejects. Most wrong hypotheses of a large team go here, in a handful of
    array operations instead of one evaluation each.
    """
    items = [(si, a, c, k) for si, todo in by_spot.items() for a, c, k in todo]
    H = len(items)
    vj = ctx.views[j]
    m = vj.centres.shape[0]
    r = ctx.r
    arr = np.array(items, dtype=np.int64).reshape(H, 4)
    si_i, a_i, c_i, k_i = arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3]
    pa = _pose_table(poses, len(ctx.views))[a_i].reshape(H, 3)
    ac = ctx.offset[a_i] + c_i
    u_d, al_a = ctx.flat_dist[ac], ctx.flat_bear[ac]
    lat_a, g_ac = ctx.flat_lat[ac], ctx.flat_gate[ac]
    theta = np.asarray(wrap_angle(pa[:, 2] + al_a - vj.bear[k_i] + math.pi), dtype=float)
    dirw = pa[:, 2] + al_a
    dist = 0.5 * (u_d + vj.dist[k_i])
    px, py = pa[:, 0] + dist * libm.cos(dirw), pa[:, 1] + dist * libm.sin(dirw)
    dtheta = libm.hypot(lat_a, vj.e_lat[k_i]) / np.maximum(u_d, 1e-9)
    cs, sn = libm.cos(theta), libm.sin(theta)
    cx, cy = vj.centres[:, 0], vj.centres[:, 1]
    wx = px[:, None] + cs[:, None] * cx[None, :] - sn[:, None] * cy[None, :]  # (H, m)
    wy = py[:, None] + sn[:, None] * cx[None, :] + cs[:, None] * cy[None, :]
    claim = np.ones((H, m), dtype=bool)
    claim[np.arange(H), k_i] = False  # cluster k is the anchor itself
    unc = np.sqrt(
        vj.gate[None, :] ** 2 + (vj.dist[None, :] * dtheta[:, None]) ** 2 + g_ac[:, None] ** 2
    )
    # references: placed robots but the anchor, spots but the hypothesis's own
    n_k = len(known)
    ref_xy = np.vstack((known_xy, spot_xy))
    ref_g = np.concatenate((np.full(n_k, 0.5 * r), spot_g))
    known_idx = np.asarray(known, dtype=np.int64)
    is_ref = np.ones((H, ref_xy.shape[0]), dtype=bool)
    is_ref[:, :n_k] = known_idx[None, :] != a_i[:, None]
    is_ref[np.arange(H), n_k + si_i] = False
    n_ref = ref_xy.shape[0]
    p, q = _pairs_within(wx, wy, ref_xy, 1.5 * r * (1.0 + _REFUTE_MARGIN) + _REFUTE_MARGIN)
    h_p = p // m
    gap = libm.hypot(wx.reshape(-1)[p] - ref_xy[q, 0], wy.reshape(-1)[p] - ref_xy[q, 1])
    tol = np.minimum(1.5 * r, np.sqrt(unc.reshape(-1)[p] ** 2 + ref_g[q] ** 2))
    near = (gap <= tol * (1.0 + _REFUTE_MARGIN) + _REFUTE_MARGIN) & is_ref[h_p, q]
    near &= claim.reshape(-1)[p]
    claim_near = np.zeros(H * m, dtype=bool)
    claim_near[p[near]] = True
    claim_near = claim_near.reshape(H, m)
    ref_near = np.zeros(H * n_ref, dtype=bool)
    ref_near[h_p[near] * n_ref + q[near]] = True
    ref_near = ref_near.reshape(H, n_ref)
    lone_claim = claim & ~claim_near  # (H, m): cannot be matched
    lone_ref = is_ref & ~ref_near  # (H, R): cannot be used
    refuted = np.zeros(H, dtype=bool)
    # `_evaluate`'s score, 1 + matched - odd - missed, is at most 1 + (matches possible)
    # - (lone claims a placed robot's nearest beam went past) - (lone references j's
    # nearest beam went past); below 1 it is rejected
    can_claim = (claim & claim_near).sum(axis=1)
    can_ref = ref_near.sum(axis=1)
    bound = 1 + np.minimum(can_claim, can_ref)
    # placed robots' beams through j's lone claims, or through j's spot
    h_c, k_c = np.nonzero(lone_claim)
    pts = np.concatenate((np.column_stack((wx[h_c, k_c], wy[h_c, k_c])), np.column_stack((px, py))))
    p_unc = np.concatenate((unc[h_c, k_c], g_ac)) * (1.0 + _REFUTE_MARGIN) + _REFUTE_MARGIN
    owner = np.concatenate((h_c, np.arange(H)))
    P = owner.size
    if P and n_k:
        known_pose = np.array([poses[i] for i in known], dtype=float)
        if n_k > _FIRST_SCANNERS:
            # the nearest few scanners refute most wrong hypotheses; every scanner is
            # asked only about the points of those left
            # (a point whose bound reaches a robot's radius can never be proven empty:
            # no beam hits a robot anywhere within it; those are not asked)
            sel = np.flatnonzero(r - p_unc > 0.0)
            if sel.size:
                _, nearest = cKDTree(known_xy).query(pts[sel], k=_FIRST_SCANNERS)
                nearest = nearest.reshape(-1)
                hit = ctx.free_pairs(
                    known_idx[nearest],
                    known_pose[nearest],
                    np.repeat(pts[sel], _FIRST_SCANNERS, axis=0),
                    np.repeat(p_unc[sel], _FIRST_SCANNERS),
                )
                refuted[owner[sel[hit.reshape(-1, _FIRST_SCANNERS).any(axis=1)]]] = True
            keep = ~refuted[owner]
            pts, p_unc, owner = pts[keep], p_unc[keep], owner[keep]
            h_c = h_c[keep[: h_c.size]]
            P = owner.size
        refuted[owner[ctx.free_any(known_idx, known_pose, pts, p_unc)]] = True
    # j's beams, from the hypothesised pose, through a reference no claim can match: one
    # proof refutes; the soft evidence only lowers the bound, and the bound only
    # matters while a hypothesis stands, so it is counted for those still standing and
    # no further than their bound (`_identification.beams_through_references`), which refutes
    # exactly the same hypotheses as every pair tested.
    h_r, q_r = np.nonzero(lone_ref & ~refuted[:, None])
    if h_r.size:
        proved, hints = ctx.beams_through_references(
            j, h_r, q_r, np.column_stack((px, py, theta)), dtheta, g_ac, ref_xy, ref_g, bound
        )
        refuted |= proved
        bound -= hints
    if P and n_k and h_c.size:
        n_c = h_c.size
        live = ~refuted[h_c] & (bound[h_c] >= 1)
        odd = ctx.free_any(
            known_idx, known_pose, pts[:n_c][live], p_unc[:n_c][live],
            strict=False, margin=_REFUTE_MARGIN,
        )  # fmt: skip
        bound -= np.bincount(h_c[live][odd], minlength=H)
    refuted |= bound < 1
    out: dict[int, list[tuple[int, int, int]]] = {}
    for h_i in np.flatnonzero(~refuted):
        out.setdefault(int(si_i[h_i]), []).append((int(a_i[h_i]), int(c_i[h_i]), int(k_i[h_i])))
    return out


def _assign(
    score: NDArray[np.float64], qual: NDArray[np.float64]
) -> tuple[list[tuple[int, int]], int]:
    """Max-total-score matching of rows to columns (a row may stay unmatched, score 0).

    Returns the matched pairs and the integer total; ``qual`` only breaks ties.
    """
    nr, ns = score.shape
    feas = np.isfinite(score)
    tie = 1e-3 / (1.0 + nr)
    # tanh by the C library (math.tanh), not numpy's, whose last bits vary by CPU
    tanh = np.array([math.tanh(v) for v in qual.ravel().tolist()]).reshape(qual.shape)
    gain = np.where(feas, score - tie * tanh, 0.0)
    big = 1e6
    cost = np.full((nr, ns + nr), big)
    cost[:, :ns] = np.where(feas, -gain, big)
    cost[np.arange(nr), ns + np.arange(nr)] = 0.0  # "not here": each row's own dummy
    ri, ci = linear_sum_assignment(cost)
    pairs = [(int(r), int(c)) for r, c in zip(ri, ci, strict=True) if c < ns and feas[r, c]]
    return pairs, int(sum(score[r, c] for r, c in pairs))


def _evaluate(
    ctx: _Context,
    poses: dict[int, tuple[float, float, float]],
    known: list[int],
    known_xy: NDArray[np.float64],
    spot_xy: NDArray[np.float64],
    spot_g: NDArray[np.float64],
    si: int,
    j: int,
    a: int,
    c: int,
    k: int,
) -> _Hyp | None:
    """Score "j is at spot si, seen as anchor a's cluster c; j's cluster k is a"."""
    va, vj = ctx.views[a], ctx.views[j]
    pa = poses[a]
    u_d, q_d = float(va.dist[c]), float(vj.dist[k])
    alpha_aj, alpha_ja = float(va.bear[c]), float(vj.bear[k])
    theta = float(wrap_angle(pa[2] + alpha_aj - alpha_ja + math.pi))  # reciprocal bearings
    dirw = pa[2] + alpha_aj
    dist = 0.5 * (u_d + q_d)  # both ends measured the same centre distance (eq. 10)
    pose = (pa[0] + dist * math.cos(dirw), pa[1] + dist * math.sin(dirw), theta)

    # j's other sightings, carried into the arena with this pose
    others = np.array([i for i in range(vj.centres.shape[0]) if i != k], dtype=int)
    wj = ctx.world(j, pose)[others]
    dj = vj.dist[others]
    g_ac = float(va.gate[c])
    dtheta = math.hypot(va.e_lat[c], vj.e_lat[k]) / max(u_d, 1e-9)  # bearings at both ends

    # references: placed robots except the anchor, and the other spots
    ref_mask_k = np.array([i != a for i in known], dtype=bool)
    ref_xy = np.vstack((known_xy[ref_mask_k], np.delete(spot_xy, si, axis=0)))
    ref_g = np.concatenate((np.full(int(ref_mask_k.sum()), 0.5 * ctx.r), np.delete(spot_g, si)))
    used = np.zeros(ref_xy.shape[0], dtype=bool)
    matched = np.zeros(others.shape[0], dtype=bool)
    errs = [u_d - q_d]
    # how far each of j's claims may be off: its own centre error, j's heading error
    # swung over its distance, and j's position error
    unc_claim = np.sqrt(vj.gate[others] ** 2 + (dj * dtheta) ** 2 + g_ac**2)
    if others.size and ref_xy.shape[0]:
        dmat = libm.hypot(wj[:, None, 0] - ref_xy[None, :, 0], wj[:, None, 1] - ref_xy[None, :, 1])
        tol = np.minimum(1.5 * ctx.r, np.sqrt(unc_claim[:, None] ** 2 + ref_g[None, :] ** 2))
        ratio = dmat / tol
        for p in np.argsort(ratio.min(axis=1)):
            q = int(np.argmin(np.where(used, np.inf, ratio[p])))
            if not used[q] and ratio[p, q] <= 1.0:
                used[q] = matched[p] = True
                errs.append(float(dmat[p, q]))

    # Free space: what j claims must not be where a placed robot's beams went through...
    probe = np.vstack((wj[~matched], np.array(pose[:2])[None, :]))
    probe_unc = np.concatenate((unc_claim[~matched], [g_ac]))
    if np.any(ctx.free_many(known, poses, probe, probe_unc)):
        return None
    # ...and j's beams must not go through a robot already seen.
    unseen = ref_xy[~used]
    if unseen.shape[0]:
        d_un = libm.hypot(*(unseen - np.array(pose[:2])).T)
        unc_un = np.sqrt(ref_g[~used] ** 2 + (d_un * dtheta) ** 2 + g_ac**2)
        if np.any(ctx.free(j, pose, unseen, unc_un)):
            return None
    # Softer evidence against: claims where some placed robot's nearest beam went past,
    # and robots already seen where j's nearest beam went past. A right pose scores
    # about 0 here; a wrong one lands claims in the open, where beams went through.
    odd = ctx.free_many(known, poses, probe[:-1], probe_unc[:-1], strict=False)
    missed = 0
    if unseen.shape[0]:
        missed = int(ctx.free(j, pose, unseen, unc_un, strict=False).sum())
    score = 1 + int(matched.sum()) - int(odd.sum()) - missed
    if score < 1:
        return None
    res = float(np.sqrt(np.mean(np.square(errs))))
    return _Hyp(
        score=score,
        quality=res / max(g_ac, 1e-9),
        pose=pose,
        anchor=a,
        cluster_k=int(k),
        residual=res,
        weak=bool(va.partial[c] or vj.partial[k]),
    )


def _identify(
    ctx: _Context, poses: dict[int, tuple[float, float, float]]
) -> dict[int, list[tuple[int, int]]]:
    """For each placed robot, (its cluster, the placed robot it is) pairs, by proximity."""
    ids = sorted(poses)
    xy = np.array([poses[i][:2] for i in ids], dtype=float)
    out: dict[int, list[tuple[int, int]]] = {}
    for col, i in enumerate(ids):
        v = ctx.views[i]
        w = ctx.world(i, poses[i])
        pairs: list[tuple[int, int]] = []
        taken: set[int] = set()
        if w.shape[0]:
            # every cluster against every placed robot but i, nearest robot per cluster
            d = libm.hypot(xy[None, :, 0] - w[:, None, 0], xy[None, :, 1] - w[:, None, 1])
            d[:, col] = np.inf
            nearest = np.argmin(d, axis=1)
            gap = d[np.arange(d.shape[0]), nearest]
            lim = np.minimum(v.gate + 0.5 * ctx.r, 1.5 * ctx.r)
            for c in np.argsort(v.dist).tolist():  # nearer clusters are the better measured
                m = int(nearest[c])
                if gap[c] <= lim[c] and ids[m] not in taken:
                    taken.add(ids[m])
                    pairs.append((int(c), ids[m]))
        out[i] = pairs
    return out


def _sigma_cluster(ctx: _Context, i: int, c: int) -> float:
    """How far robot i's centre estimate of its cluster c may be off (for weights)."""
    v = ctx.views[i]
    s = float(v.gate[c])
    if v.partial[c]:
        s *= 3.0  # one edge hidden: the shortest beam need not point at the centre
    if v.n_hits[c] < 3:
        s *= 2.0  # the paper's estimate: off by up to half a beam step sideways
    return s


def _seen_by(ident: dict[int, list[tuple[int, int]]]) -> dict[int, list[tuple[int, int]]]:
    """For each robot identified, (who saw it, that one's cluster) in ``ident``'s order."""
    out: dict[int, list[tuple[int, int]]] = {}
    for i, pairs in ident.items():
        for c, m in pairs:
            if m != i:
                out.setdefault(m, []).append((i, c))
    return out


def _refine(
    ctx: _Context,
    poses: dict[int, tuple[float, float, float]],
    ident: dict[int, list[tuple[int, int]]],
    j: int,
    seen: list[tuple[int, int]],
) -> tuple[tuple[float, float, float], float]:
    """Weighted least squares of follower j's pose over every identified mutual sighting:
    others' views of j (eqs. 12-13 in the arena frame; ``seen`` says who saw j, as
    `_seen_by` lists them) and j's views of them."""
    # (world centre of j as robot i saw it, sigma)
    seen_by = [(ctx.world(i, poses[i])[c], _sigma_cluster(ctx, i, c)) for i, c in seen]
    sees = [
        (np.array(poses[m][:2]), ctx.views[j].centres[c], _sigma_cluster(ctx, j, c))
        for c, m in ident.get(j, [])
    ]
    p0 = np.array(poses[j], dtype=float)
    if not sees or len(seen_by) + len(sees) < 2:
        return poses[j], float("nan")
    # the rows: two per sighting of j (x, y of j against where i saw it), then two per
    # sighting by j (where j sees m against where m is, in j's frame), each over sigma;
    # Gauss-Newton solved as numpy's lstsq solves it, compiled (`_identification.refine`)
    got = _identification.refine(
        p0,
        np.array([w for w, _ in seen_by], dtype=float).reshape(-1, 2),
        np.array([s for _, s in seen_by], dtype=float),
        np.array([m for m, _, _ in sees], dtype=float).reshape(-1, 2),
        np.array([c for _, c, _ in sees], dtype=float).reshape(-1, 2),
        np.array([s for _, _, s in sees], dtype=float),
        float(ctx.r),
    )
    if got is None:  # a refinement that wanders off: the sightings disagree
        return poses[j], float("nan")
    p, res = got
    return (float(p[0]), float(p[1]), float(wrap_angle(p[2]))), float(res)


def _matrices(
    ctx: _Context, ident: dict[int, list[tuple[int, int]]], n1: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A and B (eqs. 10-11): each placed robot's measurement of each robot identified."""
    A = np.full((n1, n1), np.nan)
    B = np.full((n1, n1), np.nan)
    np.fill_diagonal(A, 0.0)
    for i, pairs in ident.items():
        v = ctx.views[i]
        for c, m in pairs:
            A[i, m] = v.dist[c]
            B[i, m] = v.bear[c]
    return A, B


def localization_errors(
    loc: Localization, true_poses: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Position and absolute heading errors per follower (nan where not localised).

    ``true_poses`` is (N + 1, 3) with the leader first, or (N, 3) followers only.
    """
    tp = np.asarray(true_poses, dtype=float).reshape(-1, 3)
    n = len(loc.estimates)
    if tp.shape[0] == n + 1:
        tp = tp[1:]
    if tp.shape[0] != n:
        raise ValueError(f"true_poses has {tp.shape[0]} rows for {n} followers")
    pos = np.full(n, np.nan)
    head = np.full(n, np.nan)
    for j, e in enumerate(loc.estimates):
        if e is None:
            continue
        pos[j] = math.hypot(e.x - tp[j, 0], e.y - tp[j, 1])
        head[j] = abs(float(wrap_angle(e.theta - tp[j, 2])))
    return pos, head
