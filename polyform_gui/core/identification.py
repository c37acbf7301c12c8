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

The arithmetic over arrays runs compiled (`_identification`: the views' bounds, the
spots, the feasible hypotheses, the batched refutation, the scoring, the proximity
identification, the refinement); Python holds the rounds' control flow, the assignment
and the results. Identification runs once at the start and at the closed loop's rare
searches, so it is not part of the compiled tick.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

from . import _identification, libm
from .geometry import wrap_angle
from .lidar import Scan
from .paper_localisation import join_near
from .segmentation import (
    ESTIMATORS,
    RANGE_FLOOR,
    RANGE_NOISE,
    Cluster,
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
        """Followers the scans placed."""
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
class _Hyp:
    score: int
    quality: float  # smaller is better, tie-break only
    pose: tuple[float, float, float]
    anchor: int
    cluster_k: int
    residual: float
    weak: bool = False  # the distance match uses a partly hidden cluster


def _view(
    scan: Scan,
    cl: Sequence[Cluster],
    radius: float,
    estimator: str,
    range_noise: float,
    range_floor: float,
) -> _View:
    """One robot's clusters as arrays, with bounds (about 4 sigma) on each centre
    estimate's error along and across the beam (`_identification.view_arrays`).

    Measured on simulated sweeps: a fit to 3+ hits is off by at most ~4 sigma of a
    range reading. The paper's estimate is off sideways by up to half a step (the shortest
    beam need not point at the centre, eqs. 20-21) and too far by the matching sagitta;
    with 1-2 hits the one beam may graze the disc anywhere, up to r either way.
    """
    cen = np.array([c.centre_local for c in cl], dtype=float).reshape(-1, 2)
    partial = np.array([c.partial for c in cl], dtype=bool)
    n_hits = np.array([c.n_hits for c in cl], dtype=np.int64)
    dist, bear, e_rng, e_lat, gate = _identification.view_arrays(
        cen,
        n_hits,
        partial.view(np.uint8),
        float(radius),
        float(scan.step_rad),
        estimator == "paper",
        float(range_noise),
        float(range_floor),
    )
    return _View(
        centres=cen,
        dist=dist,
        bear=bear,
        e_rng=e_rng,
        e_lat=e_lat,
        gate=gate,
        partial=partial,
        n_hits=n_hits,
        scan=scan,
    )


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
    min_range: float = 0.0,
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
    ``min_range`` (the paper's estimator): the sensor's minimum range; a disc that near
    shows as two arcs, taken for one disc (`paper_localisation.join_near`).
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
    if estimator == "paper" and min_range > 0.0:
        clusters = tuple(
            tuple(
                join_near(list(cl), np.asarray(s.ranges), np.asarray(s.angles), radius, min_range)
            )
            for s, cl in zip(scans, clusters, strict=True)
        )
    views = [
        _view(s, cl, radius, estimator, range_noise, range_floor)
        for s, cl in zip(scans, clusters, strict=True)
    ]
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
        self.flat_cen = np.ascontiguousarray(
            np.concatenate([v.centres for v in views]).reshape(-1, 2), dtype=np.float64
        )
        self.flat_partial = np.concatenate([v.partial for v in views]).astype(np.uint8)
        self.flat_nhits = np.concatenate([v.n_hits for v in views]).astype(np.int64)
        # each view's clusters nearest first (numpy's argsort, ties as it breaks them)
        self.dist_order = np.concatenate(
            [np.argsort(v.dist) for v in views] + [np.zeros(0, dtype=np.int64)]
        ).astype(np.int64)
        self._world: dict[int, tuple[tuple[float, float, float], NDArray[np.float64]]] = {}

    def world(self, i: int, pose: tuple[float, float, float]) -> NDArray[np.float64]:
        """Robot i's cluster centres in the arena frame under ``pose`` (eqs. 12-13).

        The answer for each robot's latest pose is kept (read-only): the rounds and the
        refinement ask for the same placed robots' centres many times over."""
        hit = self._world.get(i)
        if hit is not None and hit[0] == pose:
            return hit[1]
        v = self.views[i]
        c, s = libm.fcos(pose[2]), libm.fsin(pose[2])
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
    cand = [j for j in sorted(found) if ctx.views[j].centres.shape[0] >= UNEXPLAINED_LIMIT]
    if not cand:
        return []
    seen = _identification.unexplained_counts(
        ctx.offset,
        ctx.flat_cen,
        ctx.flat_gate,
        np.asarray(ids, dtype=np.int64),
        np.array([poses[i] for i in ids], dtype=float).reshape(-1, 3),
        np.array([ids.index(j) for j in cand], dtype=np.int64),
        bool(clutter),
        ctx.r,
    ).tolist()
    out = []
    for j, n_seen in zip(cand, seen, strict=True):
        m = ctx.views[j].centres.shape[0]
        if m - n_seen >= UNEXPLAINED_LIMIT and n_seen < EXPLAINED_SHARE * m:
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

    # Spots: anchors' clusters that are not a robot already placed, merged across anchors;
    # every anchor's sighting of every spot, (spot, anchor, cluster), spot by spot
    spot_xy, spot_g, obs = _identification.spots(
        ctx.offset,
        ctx.flat_cen,
        ctx.flat_gate,
        np.asarray(known, dtype=np.int64),
        np.array([poses[i] for i in known], dtype=float).reshape(-1, 3),
        ctx.r,
    )
    if spot_xy.shape[0] == 0:
        return {}
    n_spots = spot_xy.shape[0]

    hyps: dict[tuple[int, int], _Hyp] = {}
    # A hypothesis none of whose other sightings can land on any robot seen scores at
    # most 1, below MIN_SCORE: with more than one follower or spot in play it can never
    # be accepted, so a vectorised test finds them first and only the rest are evaluated.
    prune = not (len(unknown) == 1 and n_spots == 1)
    refs = np.vstack((known_xy, spot_xy))
    feasible: dict[int, list[tuple[int, int, int, int]]] = {}
    evaluated: dict[tuple[int, int, int, int, int], _Hyp | None] = {}  # for `_lone_matches`
    for j in unknown:
        vj = ctx.views[j]
        if vj.centres.shape[0] == 0:
            continue
        # j's clusters k as far from j as the anchor's sighting is from the anchor
        cand = _identification.feasible(ctx.offset, ctx.flat_dist, ctx.flat_rng, obs, j)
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
    nr, ns = len(rows), n_spots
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
    arr = np.array([(a, c, k) for _, a, c, k in cand], dtype=np.int64).reshape(-1, 3)
    return _identification.could_corroborate(
        ctx.offset,
        ctx.flat_cen,
        ctx.flat_dist,
        ctx.flat_bear,
        _pose_table(poses, len(ctx.views)),
        j,
        np.ascontiguousarray(arr[:, 0]),
        np.ascontiguousarray(arr[:, 1]),
        np.ascontiguousarray(arr[:, 2]),
        np.ascontiguousarray(refs, dtype=np.float64).reshape(-1, 2),
        ctx.r,
    )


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
    `_evaluate` rejects. Most wrong hypotheses of a large team go here, all of j's in one
    compiled call (`_identification.not_refuted`) instead of one evaluation each.
    """
    items = [(si, a, c, k) for si, todo in by_spot.items() for a, c, k in todo]
    arr = np.array(items, dtype=np.int64).reshape(-1, 4)
    refuted = _identification.not_refuted(
        ctx.ranges,
        ctx.offset,
        ctx.flat_cen,
        ctx.flat_dist,
        ctx.flat_bear,
        ctx.flat_lat,
        ctx.flat_gate,
        _pose_table(poses, len(ctx.views)),
        np.asarray(known, dtype=np.int64),
        np.array([poses[i] for i in known], dtype=float).reshape(-1, 3),
        np.ascontiguousarray(spot_xy, dtype=float).reshape(-1, 2),
        np.ascontiguousarray(spot_g, dtype=float),
        j,
        np.ascontiguousarray(arr[:, 0]),
        np.ascontiguousarray(arr[:, 1]),
        np.ascontiguousarray(arr[:, 2]),
        np.ascontiguousarray(arr[:, 3]),
        ctx.r,
        ctx.noise,
        ctx.floor,
        _REFUTE_MARGIN,
    )
    out: dict[int, list[tuple[int, int, int]]] = {}
    for (si, a, c, k), gone in zip(items, refuted.tolist(), strict=True):
        if not gone:
            out.setdefault(si, []).append((a, c, k))
    return out


def _assign(
    score: NDArray[np.float64], qual: NDArray[np.float64]
) -> tuple[list[tuple[int, int]], int]:
    """Max-total-score matching of rows to columns (a row may stay unmatched, score 0).

    Returns the matched pairs and the integer total; ``qual`` only breaks ties.
    """
    ns = score.shape[1]
    feas = np.isfinite(score)
    # each row's own dummy column is "not here"; the tie-break's tanh is the engine's own
    # (`libm`: numpy's and the C library's last bits vary by CPU)
    cost = _identification.assign_cost(
        np.ascontiguousarray(score, dtype=np.float64), np.ascontiguousarray(qual, dtype=np.float64)
    )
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
    """Score "j is at spot si, seen as anchor a's cluster c; j's cluster k is a".

    j's pose follows from the anchor's pose and the reciprocal bearings (eqs. 10-11). Its
    other sightings, carried into the arena with it, are matched to the references (the
    placed robots but the anchor, the other spots) surest first; it is refuted when a
    placed robot's beams prove an unmatched claim (or j's spot) empty, or j's beams a
    reference no claim matched; its score is 1 + matched - the claims a placed robot's
    nearest beam went past - the references j's nearest beam went past. Compiled
    (`_identification.evaluate`)."""
    got = _identification.evaluate(
        ctx.ranges,
        ctx.offset,
        ctx.flat_cen,
        ctx.flat_dist,
        ctx.flat_bear,
        ctx.flat_lat,
        ctx.flat_gate,
        ctx.flat_partial,
        np.asarray(known, dtype=np.int64),
        np.array([poses[i] for i in known], dtype=float).reshape(-1, 3),
        np.ascontiguousarray(spot_xy, dtype=float),
        np.ascontiguousarray(spot_g, dtype=float),
        si,
        j,
        a,
        c,
        k,
        ctx.r,
        ctx.noise,
        ctx.floor,
    )
    if got is None:
        return None
    score, quality, pose, res, weak = got
    return _Hyp(
        score=score,
        quality=quality,
        pose=pose,
        anchor=a,
        cluster_k=int(k),
        residual=res,
        weak=weak,
    )


def _identify(
    ctx: _Context, poses: dict[int, tuple[float, float, float]]
) -> dict[int, list[tuple[int, int]]]:
    """For each placed robot, (its cluster, the placed robot it is) pairs, by proximity:
    each cluster, nearer ones first, names the placed robot (but itself) nearest where
    it lands, if within its gate and not named yet (`_identification.identify`)."""
    ids = sorted(poses)
    pairs = _identification.identify(
        ctx.offset,
        ctx.flat_cen,
        ctx.flat_gate,
        ctx.dist_order,
        np.asarray(ids, dtype=np.int64),
        np.array([poses[i] for i in ids], dtype=float).reshape(-1, 3),
        ctx.r,
    )
    return dict(zip(ids, pairs, strict=True))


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
    sees = ident.get(j, [])
    if not sees or len(seen) + len(sees) < 2:
        return poses[j], float("nan")
    # the rows: two per sighting of j (x, y of j against where i saw it, eqs. 12-13 in the
    # arena frame), then two per sighting by j (where j sees m against where m is, in j's
    # frame), each over its sigma (the gate, tripled partly hidden, doubled with 1-2 hits);
    # Gauss-Newton solved as numpy's lstsq solves it (`_identification.refine_sightings`)
    got = _identification.refine_sightings(
        ctx.offset,
        ctx.flat_cen,
        ctx.flat_gate,
        ctx.flat_partial,
        ctx.flat_nhits,
        _pose_table(poses, len(ctx.views)),
        j,
        np.array([i for i, _ in seen], dtype=np.int64),
        np.array([c for _, c in seen], dtype=np.int64),
        np.array([c for c, _ in sees], dtype=np.int64),
        np.array([m for _, m in sees], dtype=np.int64),
        ctx.r,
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
