"""The paper's disc-centre estimator, eqs. 16-21: beam lines first, then range + radius.

Eqs. 16-19 as printed (Step 1, item 4 a-b):

    m = (x2 - x1) / (y2 - y1)                  (16)
    b = -1                                     (17)
    y = m x + n,  n = y - m x                  (18)
    r = |m x0 + b y0 + n| / sqrt(m^2 + 1)      (19)

(16) is the slope inverted: the line through (x1, y1) and (x2, y2) written y = m x + n,
as (18) writes it, has m = (y2 - y1) / (x2 - x1). With it, (17) is the coefficient of y
in the general form m x + b y + n = 0 of that line, and (19) is the distance from the
point (x0, y0) to the line (sqrt(m^2 + b^2) = sqrt(m^2 + 1)). A beam along the y axis has
no slope; `beam_lines` uses the general form a x + b y + c = 0 with (a, b, c) =
(y2 - y1, x1 - x2, x2 y1 - x1 y2), the same line and the same distances (eq. 18 times
x2 - x1), and `beam_line` gives the printed (m, -1, n) wherever it exists.

What the paper does with them: "the laser beam with the most limited distance provides
exact guidance of the robot position due to the robot has a circle shape" — the beam
whose line passes through the centre of the disc, where eq. 19 is 0. Eqs. 20-21 then put
the centre on that beam, r beyond its hit: (x0, y0) = (x1, y1) + (d + r)(cos t, sin t).
As printed, eq. 19 needs the centre (x0, y0) it is meant to find. We use it the one way
it can run: every beam of the cluster proposes the centre eqs. 20-21 would give on it,
and eq. 19 tells, for each proposed centre, which of the other beams' lines pass within r
of it and at what range each would meet the disc. The beam whose centre explains the
cluster's ranges best is kept. With exact ranges that is the paper's shortest beam (the
beam nearest the centre is the shortest); with noisy ranges the shortest of many beams
is biased short and no longer the beam nearest the centre, while this choice is not.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import libm


def beam_line(p1: tuple[float, float], p2: tuple[float, float]) -> tuple[float, float, float]:
    """Eqs. 16-18 as printed, slope corrected: (m, b, n) with m x + b y + n = 0, b = -1.

    A line parallel to the y axis has no such form; ValueError says so (use `beam_lines`).
    """
    (x1, y1), (x2, y2) = p1, p2
    if x2 == x1:
        raise ValueError("beam_line: a beam along the y axis has no slope m (eq. 16)")
    m = (y2 - y1) / (x2 - x1)  # eq. 16 prints (x2 - x1) / (y2 - y1)
    b = -1.0  # eq. 17
    n = y1 - m * x1  # eq. 18 at (x1, y1)
    return (m, b, n)


def beam_lines(p1: ArrayLike, p2: ArrayLike) -> NDArray[np.float64]:
    """Eqs. 16-18 in general form for many beams: rows (a, b, c), a x + b y + c = 0."""
    p = np.broadcast_arrays(np.asarray(p1, dtype=float), np.asarray(p2, dtype=float))
    (x1, y1), (x2, y2) = p[0].T, p[1].T
    return np.stack((y2 - y1, x1 - x2, x2 * y1 - x1 * y2), axis=-1)


def line_distance(line: ArrayLike, point: ArrayLike) -> NDArray[np.float64]:
    """Eq. 19: |a x0 + b y0 + c| / sqrt(a^2 + b^2) (= the printed form when b = -1).

    ``line`` (..., 3) and ``point`` (..., 2) broadcast against each other.
    """
    ln, pt = np.asarray(line, dtype=float), np.asarray(point, dtype=float)
    num = np.abs(ln[..., 0] * pt[..., 0] + ln[..., 1] * pt[..., 1] + ln[..., 2])
    out: NDArray[np.float64] = num / libm.hypot(ln[..., 0], ln[..., 1])
    return out


def paper_centre(
    ranges: NDArray[np.float64], angles: NDArray[np.float64], radius: float
) -> NDArray[np.float64]:
    """The paper's disc centre from one cluster, in the scanner's frame (eqs. 16-21).

    Step 1 (eqs. 16-19): beam k's line from the scanner (the origin) through its hit, and
    the centre c_k that eqs. 20-21 put on it. For each c_k, eq. 19 gives beam j's distance
    e_kj from c_k; a disc of radius r at c_k would meet beam j at range
    (c_k . u_j) - sqrt(r^2 - e_kj^2), or not at all when e_kj > r (counted as off by r).
    The beam whose c_k leaves the least sum of squared range differences is chosen.
    Step 2 (eqs. 20-21): the centre is c_k of that beam, r beyond its hit.
    With one or two hits there is nothing to compare: the shortest beam, as printed.
    """
    ranges = np.asarray(ranges, dtype=float)
    angles = np.asarray(angles, dtype=float)
    u = np.column_stack((libm.cos(angles), libm.sin(angles)))
    if ranges.shape[0] < 3:
        k = int(np.argmin(ranges))
        out: NDArray[np.float64] = (ranges[k] + radius) * u[k]
        return out
    hits = ranges[:, None] * u
    lines = beam_lines(np.zeros(2), hits)  # eqs. 16-18, one line per beam
    cand = (ranges + radius)[:, None] * u  # eqs. 20-21 on every beam
    e = line_distance(lines[None, :, :], cand[:, None, :])  # eq. 19: (candidate, beam)
    # cand @ u.T written out: numpy's matmul is BLAS's dgemm, whose last bits depend on
    # the CPU (fused multiply-adds or not); two products and one sum are the same anywhere
    along = cand[:, 0:1] * u[None, :, 0] + cand[:, 1:2] * u[None, :, 1]
    meet = along - np.sqrt(np.maximum(radius * radius - e * e, 0.0))
    off = np.where(e <= radius, ranges[None, :] - meet, radius)
    score = np.sum(off * off, axis=1)
    k = int(np.lexsort((ranges, score))[0])  # ties: the shorter beam, as the paper
    best: NDArray[np.float64] = cand[k].copy()
    return best
