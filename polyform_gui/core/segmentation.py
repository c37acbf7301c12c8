"""Returns to robot clusters (the paper's Step 1, eqs. 9 and 16-21).

`segment_scan` cuts one sweep (eq. 9) into clusters of returns and drops the walls; each
cluster's disc centre comes from the paper's estimator (eqs. 16-19 pick the beam whose
line passes nearest the centre, eqs. 20-21 put the centre r beyond its hit;
`disc_centre_paper`) or from a known-radius circle fit to all its hits, started from the
shortest beam + r (`disc_centre_fit`); range and bearing of that centre are eqs. 12-15.
Who is who is the job of `polyform_gui.core.identification`. The rule of `segment_scan`
runs in one compiled call per sweep (`_segmentation.segment`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _linalg, _segmentation, libm
from .beamline import paper_centre
from .lidar import Scan

ESTIMATORS = ("fit", "paper")

# Default sensor-noise model the leader assumes (the RPLIDAR A1 datasheet, as LidarSpec):
# one standard deviation of a range reading is RANGE_NOISE * range + RANGE_FLOOR.
RANGE_NOISE = 0.01
RANGE_FLOOR = 0.5

# --------------------------------------------------------------------------- clusters


@dataclass(frozen=True, eq=False)
class Cluster:
    """Consecutive returns taken to come from one robot's disc, in the scanner's frame.

    ``partial`` is True when something nearer hides one of its edges (the disc is only
    partly seen, so the paper's shortest-beam estimate is biased).
    """

    beam_indices: NDArray[np.int64]
    ranges: NDArray[np.float64]
    angles: NDArray[np.float64]
    centre_local: tuple[float, float]
    residual: float
    n_hits: int
    partial: bool = False

    @property
    def points(self) -> NDArray[np.float64]:
        """Hit points (eqs. 12-13), (n_hits, 2)."""
        return np.column_stack(
            (self.ranges * libm.cos(self.angles), self.ranges * libm.sin(self.angles))
        )

    @property
    def distance(self) -> float:
        """Centre distance L_ij (eq. 14)."""
        return math.hypot(*self.centre_local)

    @property
    def bearing(self) -> float:
        """Centre bearing theta_ij in the scanner's frame (eq. 15)."""
        return libm.fatan2(self.centre_local[1], self.centre_local[0])


def _sigma(rng: ArrayLike, range_noise: float, range_floor: float) -> NDArray[np.float64]:
    out: NDArray[np.float64] = range_noise * np.asarray(rng, dtype=float) + range_floor
    return out


def _shortest_beam_centre(
    ranges: NDArray[np.float64], angles: NDArray[np.float64], radius: float
) -> NDArray[np.float64]:
    """Eqs. 20-21 on the shortest beam alone: the fit's start, and its fallback with 1-2
    hits or a fit that fails (`disc_centre_paper` chooses the beam by eqs. 16-19)."""
    k = int(np.argmin(ranges))
    d = ranges[k] + radius  # eqs. 20-21: along the shortest beam, r beyond the hit
    return np.array([d * libm.fcos(angles[k]), d * libm.fsin(angles[k])])


def _fit_centre(
    pts: NDArray[np.float64], radius: float, start: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Gauss-Newton for min sum (|p_i - c| - r)^2 from ``start``; the radius is known."""
    return np.asarray(
        _segmentation.fit_centre(
            np.ascontiguousarray(pts, dtype=np.float64),
            float(radius),
            np.array(start, dtype=np.float64),
        )
    )


def _rms_to_circle(pts: NDArray[np.float64], c: NDArray[np.float64], radius: float) -> float:
    """RMS distance of ``pts`` from the circle (c, radius) (`_segmentation.rms_to_circle`)."""
    return float(
        _segmentation.rms_to_circle(
            np.ascontiguousarray(pts, dtype=np.float64), float(c[0]), float(c[1]), float(radius)
        )
    )


def _centre(
    ranges: NDArray[np.float64], angles: NDArray[np.float64], radius: float, estimator: str
) -> NDArray[np.float64]:
    """The cluster's centre by ``estimator`` (`_segmentation.discs` makes the same choice for
    ``"fit"`` inside the segmentation)."""
    if estimator == "paper":
        return paper_centre(ranges, angles, radius)  # eqs. 16-19, then 20-21
    paper = _shortest_beam_centre(ranges, angles, radius)
    if ranges.shape[0] < 3:
        # 1-2 hits do not pin a circle down against noise; keep the paper's estimate
        return paper
    pts = np.column_stack((ranges * libm.cos(angles), ranges * libm.sin(angles)))
    c = _fit_centre(pts, radius, paper)
    # The visible arc faces the scanner, so the centre lies beyond every hit; a fit that
    # flipped to the near side (flat, noisy arc) or wandered off is not a disc centre.
    if (
        not np.all(np.isfinite(c))
        or libm.hypot(*c) < ranges.max()
        or libm.hypot(*(c - paper)) > (2.0 * radius)
    ):
        return paper
    return c


def disc_centre_paper(cluster: Cluster, radius: float) -> tuple[float, float]:
    """The paper's estimate (eqs. 16-21, `beamline.paper_centre`): the beam whose line
    passes nearest the centre, and the centre r beyond its hit."""
    c = paper_centre(cluster.ranges, cluster.angles, radius)
    return float(c[0]), float(c[1])


def disc_centre_fit(cluster: Cluster, radius: float) -> tuple[float, float]:
    """Least-squares centre of a circle of known radius through all hits (Gauss-Newton
    from the paper's estimate); with 1-2 hits, or a degenerate fit, the paper's estimate."""
    c = _centre(cluster.ranges, cluster.angles, radius, "fit")
    return float(c[0]), float(c[1])


def _extent(pts: NDArray[np.float64]) -> float:
    """Largest distance from either end point: the chord span of an arc or a segment
    (`_segmentation._extent`)."""
    if pts.shape[0] < 2:
        return 0.0
    return float(_segmentation._extent(np.ascontiguousarray(pts, dtype=np.float64)))


def _line_rms(pts: NDArray[np.float64]) -> float:
    """RMS distance to the total-least-squares line."""
    lam, _ = _scatter(pts - pts.mean(axis=0))
    return float(math.sqrt(max(lam, 0.0) / pts.shape[0]))


def _scatter(q: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
    """The smaller eigenvalue of the 2 x 2 scatter matrix of centred points ``q`` and its
    unit eigenvector (the normal of the total-least-squares line), in closed form: an
    SVD of the (k, 2) array would build a k x k factor it does not need."""
    # left-to-right sums (`_linalg.dot_product`), as the compiled test adds them: numpy's
    # ``@`` is BLAS's ddot, whose kernel and so whose last bits depend on the CPU
    x, y = np.ascontiguousarray(q[:, 0]), np.ascontiguousarray(q[:, 1])
    sxx, sxy, syy = _linalg.dot_product(x, x), _linalg.dot_product(x, y), _linalg.dot_product(y, y)
    half_tr, det_half = 0.5 * (sxx + syy), math.hypot(0.5 * (sxx - syy), sxy)
    lam = half_tr - det_half
    # eigenvector of [[sxx, sxy], [sxy, syy]] for lam, from whichever row is better scaled
    if abs(sxx - lam) >= abs(syy - lam):
        v = np.array([-sxy, sxx - lam]) if (sxy or sxx - lam) else np.array([1.0, 0.0])
    else:
        v = np.array([syy - lam, -sxy])
    norm = math.hypot(v[0], v[1])
    return lam, (v / norm if norm > 0 else np.array([0.0, 1.0]))


def segment_scan(
    scan: Scan,
    radius: float,
    estimator: str = "fit",
    *,
    range_noise: float = RANGE_NOISE,
    range_floor: float = RANGE_FLOOR,
    max_gap: int = 1,
    dropout: float = 0.0,
) -> list[Cluster]:
    """Cut a sweep into robot clusters and drop the walls, without reading ``scan.target``.

    The rule, in order:

    1. Runs: cyclically consecutive returns (the sweep wraps at 360 degrees), broken where
       more than ``max_gap`` beams in a row are missing or where adjacent ranges jump by
       more than r + 3 sigma: a disc's visible face never spans more than r in range.
       With a sensor that drops returns (``dropout`` > 0, the share of beams lost, as
       ``lidar.dropout``), missing beams break a run only where the arc they leave at the
       nearer of the two ranges is wider than a robot (2 r: something could stand in it):
       dropped returns leave narrow holes in discs and walls alike, and bridging them
       keeps each whole. Without dropout a missing beam is one that met nothing within
       the range, so a hole is a real gap (between two robots, say) and always breaks.
    2. A run longer than a robot (chord > 2r + tol) is walls, or robots against walls or
       against each other. (With dropout, a run with bridged holes is first cut at those
       whose two sides are longer together than a robot, if every part is then a curved
       disc of 3+ returns: robots side by side with a gap that met nothing in range.)
       An iterative end-point fit (tolerance 3 sigma) breaks it into
       straight pieces; every straight piece longer than 2r + tol is a wall and goes, and
       so does a short piece beside one that lies on its line within 4 sigma (noise
       spikes cut walls into bits). What is left is regrouped, and a group still longer
       than a robot is split at its widest gap between neighbouring hits.
    3. A piece is kept as a robot only if a circle of radius r fits it within 3 sigma (an
       end point that spoils the fit is trimmed, up to a third of the points) with its
       centre beyond the hits (up to noise), and
       - with 3+ hits, the circle fits better than a straight line (short wall pieces are
         straight), unless the beams just outside both ends read clearly farther: in a
         convex arena a piece of wall never stands out in front of both neighbours;
       - it is not hidden on both sides by nearer returns (a wall sliver between two
         robots' shadows, or a robot seen through a gap: neither can be placed);
       - with 1-2 hits, it is not hidden on either side: a lone return on a wall seen at a
         grazing angle has one neighbour nearer and one farther, just like a robot peeking
         out from behind another.

    Failure modes: a robot touching a wall and seen along it merges into the wall (lost);
    with 1-2 hits, or noise larger than the curvature over a short piece, a wall piece
    that has a free edge on one side can pass as a robot. `localize` guards against both:
    a lost robot is placed by relay or stays None, and a phantom disc behind a wall is
    never corroborated by the followers' reports.
    """
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator = {estimator!r}: must be one of {ESTIMATORS}")
    r_all = np.asarray(scan.ranges, dtype=float)
    a_all = np.asarray(scan.angles, dtype=float)
    # steps 1-3, compiled: `_segmentation.segment`
    pts_all, order, beg, end, partial, fit, resid = _segmentation.segment(
        r_all,
        a_all,
        float(radius),
        float(range_noise),
        float(range_floor),
        int(max_gap),
        float(dropout),
    )
    clusters: list[Cluster] = []
    for c, (b, e) in enumerate(zip(beg.tolist(), end.tolist(), strict=True)):
        idx = order[b:e]
        rr, aa = r_all[idx], a_all[idx]
        if estimator == "fit":
            centre, residual = (float(fit[c, 0]), float(fit[c, 1])), float(resid[c])
        else:
            cc = _centre(rr, aa, radius, estimator)
            centre, residual = (
                (float(cc[0]), float(cc[1])),
                _rms_to_circle(pts_all[idx], cc, radius),
            )
        clusters.append(
            Cluster(
                beam_indices=idx.copy(),
                ranges=rr,
                angles=aa,
                centre_local=centre,
                residual=residual,
                n_hits=int(idx.shape[0]),
                partial=bool(partial[c]),
            )
        )
    return clusters


def _straight(pts: NDArray[np.float64], rms: float) -> bool:
    """Whether 3+ points lie on a straight line at least as well as on a disc whose fit
    left an RMS of ``rms``."""
    return bool(pts.shape[0] >= 3 and _line_rms(pts) <= rms)


def _disc_test(
    pieces: list[NDArray[np.int64]],
    r_all: NDArray[np.float64],
    a_all: NDArray[np.float64],
    pts_all: NDArray[np.float64],
    sig: NDArray[np.float64],
    radius: float,
) -> tuple[NDArray[np.int64], tuple[NDArray[Any], ...]]:
    """The pieces end to end, and `_segmentation.discs` on them (code, lo, hi, fit, rms,
    residual per piece; lo:hi index the first)."""
    flat = np.concatenate(pieces).astype(np.int64)
    starts = np.concatenate(([0], np.cumsum([len(p) for p in pieces]))).astype(np.int64)
    return flat, _segmentation.discs(
        flat, starts, r_all, a_all, pts_all, np.ascontiguousarray(sig), float(radius)
    )


def _keep_discs(
    pieces: list[NDArray[np.int64]],
    r_all: NDArray[np.float64],
    a_all: NDArray[np.float64],
    pts_all: NDArray[np.float64],
    sig: NDArray[np.float64],
    radius: float,
    estimator: str,
) -> list[Cluster]:
    """Step 3 of `segment_scan`: the pieces a disc fits, as clusters (`_segmentation.discs`,
    compiled: the disc test of rule 3, the edges, the fit estimator's centre).

    - Hidden on both sides, or 1-2 hits hidden on one: a single return on a wall seen
      at a grazing angle looks exactly like this (one neighbour nearer, one farther),
      and so does a robot peeking out; neither can be placed, and both go.
    - Straighter than a disc: a short piece of wall, which goes. Not when both
      neighbours lie clearly beyond: inside a convex arena a piece of wall never stands
      out in front of both its neighbours, so that is a noisy robot.
    """
    if not pieces:
        return []
    flat, (code, lo, hi, fit, rms, resid) = _disc_test(pieces, r_all, a_all, pts_all, sig, radius)
    clusters: list[Cluster] = []
    for p in np.flatnonzero(code).tolist():
        idx = flat[lo[p] : hi[p]]
        if abs(code[p]) == 2 and _straight(pts_all[idx], float(rms[p])):
            continue
        rr, aa = r_all[idx], a_all[idx]
        if estimator == "fit":
            centre, residual = (float(fit[p, 0]), float(fit[p, 1])), float(resid[p])
        else:
            c = _centre(rr, aa, radius, estimator)
            centre, residual = (float(c[0]), float(c[1])), _rms_to_circle(pts_all[idx], c, radius)
        clusters.append(
            Cluster(
                beam_indices=idx.copy(),
                ranges=rr,
                angles=aa,
                centre_local=centre,
                residual=residual,
                n_hits=int(idx.shape[0]),
                partial=bool(code[p] < 0),
            )
        )
    return clusters
