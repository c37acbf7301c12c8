"""The leader's running estimate of every follower: one filter over them all.

State and prediction. Follower j's state is its pose ``(x, y, theta)`` with a 3 x 3
covariance. Between sweeps the leader predicts every follower from the wheel speeds it
commanded, with the same exact arc integration that moves the true robot
(`kinematics.integrate_poses`), and grows the covariance with the odometry model of
`scenario.OdometryNoise`: each wheel's distance has variance ``travel**2 * |distance|``
and the heading an extra ``turn**2 * |angle|``. `odometry_draw` perturbs the true motion
with that same model.

Measurement. A completed sweep is a set of hit points, each in the scanning robot's own
frame. The leader keeps only the hits that lie on a robot's disc where it expects that
robot (`sightings`: the beams whose window can reach the predicted disc, gated by the
predicted uncertainty; a beam that could belong to two robots goes to the one whose
circle it fits best). Every kept hit says one thing exactly: it lies on the circle of
radius r around the robot's centre, i.e. ``| p_a + R(theta_a) q - p_b | = r`` for scanner
a, target b and local hit point q (eqs. 12-13 and the disc model of eqs. 16-21). That
residual depends on a's full pose and b's position, so hits on the leader seen by a
follower carry that follower's heading (the reciprocal bearings of eq. 11), and hits
between followers (the A and B matrices of eqs. 10-11) tie neighbours together.

Joint solve. Each sweep, `correct` (or `correct_joint`) minimises the priors plus all kept hit
residuals over every follower's pose at once (Gauss-Newton, two iterations: an iterated
EKF update, with a Huber weight on each hit against mis-associations). The leader's pose
is the anchor. With ``mode="leader"`` only hits involving the leader are used, every
residual touches one follower, and the solve is one exact 3 x 3 update per follower.
With ``mode="cooperative"`` hits between followers couple them, and `correct_joint` keeps
the followers' full covariance, cross covariances included: the prior of each solve is
the inverse of the predicted full covariance (`predict_joint`: each cross block carried
through the two robots' motion Jacobians since the last sweep), the normal equations are
solved densely (3N unknowns), and the posterior is the whole inverse. A hit between two
followers is then counted once. Keeping each follower's own block alone (`correct`, as
the engine did before) takes the neighbours' estimates as independent of one's own at
every sweep and counts their mutual hits again and again: at the end of seeded runs its
position NEES was 24 at 7 followers, 171 at 20 and 1787 at 30, where 2 is consistent
(`tests/core/test_closed_loop.py` checks the full filter's against chi-square). The
full covariance is kept at every team size the scenario allows (`JOINT_UP_TO`): the
blocks' NEES at 100 followers was over six thousand, and at 150 and 200 they lost runs.

Compiled. The sweep's hits, both corrections and `predict_joint` run in
`polyform_gui.core._estimation` (no numpy between them; `simulation._Sensor.correct`
makes one call a sweep). The functions here are its Python face, with the same
results; the module's docstring says which sums run in which order. The rest (the
prediction, `_residuals`) takes sin, cos and hypot from the engine's own
(`polyform_gui.core.libm`), as the compiled code does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.linalg import LinAlgError
from numpy.typing import NDArray

from . import _estimation, _linalg, libm
from .kinematics import integrate_poses

FloatArray = NDArray[np.float64]

# Hits further than this many sigma from the expected circle are another robot's or a wall's.
_HIT_GATE_SIGMA = 3.0
# Huber threshold (in sigma) for a hit residual in the joint solve.
_HUBER = 2.0
# The most grazing incidence (|cos|) a hit's residual is linearised at (`_residuals`):
# the range residual's derivatives are taken at no smaller |cos|, and a hit point's
# distance to the disc's edge (where the beam misses the estimated disc) has the range
# sigma times |cos(incidence)|, at least this fraction.
_MIN_INCIDENCE = 0.3
# Smallest sigma assumed for one range reading (quantisation, numerical floor).
_SIGMA_FLOOR = 0.05


@dataclass(frozen=True)
class Hits:
    """The hits a sweep contributes: scanner ``a``, target ``b`` (robot indices, 0 is the
    leader), the local hit point ``q`` in the scanner's frame and its range sigma."""

    a: NDArray[np.int64]
    b: NDArray[np.int64]
    q: FloatArray  # (m, 2)
    sigma: FloatArray  # (m,)

    @property
    def size(self) -> int:
        """The number of hits."""
        return int(self.a.shape[0])


def odometry_variances(
    ds_right: FloatArray, ds_left: FloatArray, axle: float, travel: float, turn: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Variances of (distance, heading) and their covariance for commanded wheel
    distances, under the wheel-slip model of `scenario.OdometryNoise`."""
    ar, al = np.abs(ds_right), np.abs(ds_left)
    k = travel * travel
    var_s = 0.25 * k * (ar + al)
    var_th = k * (ar + al) / (axle * axle) + turn * turn * np.abs(ds_right - ds_left) / axle
    cov = 0.5 * k * (ar - al) / axle
    return var_s, var_th, cov


def odometry_draw(
    ds_right: FloatArray,
    ds_left: FloatArray,
    axle: float,
    travel: float,
    turn: float,
    rng: np.random.Generator,
) -> tuple[FloatArray, FloatArray]:
    """The distance and heading change the wheels really produce (slip drawn from ``rng``:
    two normals per robot, always drawn, so the stream does not depend on who moves)."""
    z = rng.standard_normal((2, ds_right.shape[0]))
    ar, al = np.abs(ds_right), np.abs(ds_left)
    r = ds_right + travel * np.sqrt(ar) * z[0]
    l_ = ds_left + travel * np.sqrt(al) * z[1]
    extra = (
        rng.standard_normal(ds_right.shape[0]) * turn * np.sqrt(np.abs(ds_right - ds_left) / axle)
    )
    return 0.5 * (r + l_), (r - l_) / axle + extra


def move(poses: FloatArray, ds: FloatArray, dth: FloatArray) -> FloatArray:
    """Poses after arcs of length ``ds`` turning by ``dth`` (exact, eqs. 1-3)."""
    return integrate_poses(poses, ds, dth, 1.0)


def predict(
    mean: FloatArray,
    cov: FloatArray,
    ds_right: FloatArray,
    ds_left: FloatArray,
    axle: float,
    travel: float,
    turn: float,
) -> tuple[FloatArray, FloatArray]:
    """EKF prediction of every robot over one tick from its commanded wheel distances.

    ``mean`` (n, 3), ``cov`` (n, 3, 3). The mean moves on the exact arc; the covariance
    by the Jacobian of that arc (the chord at the mid heading) plus the odometry noise.
    """
    ds = 0.5 * (ds_right + ds_left)
    dth = (ds_right - ds_left) / axle
    new = move(mean, ds, dth)
    half = 0.5 * dth
    mid = mean[:, 2] + half
    chord = ds * _sinc(half / np.pi)
    c, s = libm.cos(mid), libm.sin(mid)
    n = mean.shape[0]
    F = np.zeros((n, 3, 3))
    F[:, 0, 0] = F[:, 1, 1] = F[:, 2, 2] = 1.0
    F[:, 0, 2] = -chord * s
    F[:, 1, 2] = chord * c
    # noise enters through (ds, dth): G = d(pose) / d(ds, dth), chord ~ ds for small dth
    G = np.zeros((n, 3, 2))
    G[:, 0, 0], G[:, 1, 0] = c, s
    G[:, 0, 1], G[:, 1, 1] = -0.5 * chord * s, 0.5 * chord * c
    G[:, 2, 1] = 1.0
    var_s, var_th, cov_st = odometry_variances(ds_right, ds_left, axle, travel, turn)
    Qu = np.zeros((n, 2, 2))
    Qu[:, 0, 0], Qu[:, 1, 1] = var_s, var_th
    Qu[:, 0, 1] = Qu[:, 1, 0] = cov_st
    P = F @ cov @ F.transpose(0, 2, 1) + G @ Qu @ G.transpose(0, 2, 1)
    return new, P


def _sinc(x: FloatArray) -> FloatArray:
    """``np.sinc``, sin(pi x) / (pi x) with eps in place of 0, through the engine's sin."""
    y = np.pi * np.asarray(x, dtype=np.float64)
    y = np.where(y != 0.0, y, np.finfo(np.float64).eps)
    return np.asarray(libm.sin(y)) / y


def sightings(
    ranges: FloatArray,
    scanners: NDArray[np.int64],
    targets_of: NDArray[np.bool_],
    mean: FloatArray,
    cov: FloatArray,
    radius: float,
    step: float,
    noise_frac: float,
    max_range: float,
) -> Hits:
    """The hits of the sweeps ``ranges[k]`` (taken by robot ``scanners[k]``) that lie on a
    robot's disc where the leader expects that robot.

    ``targets_of[k, b]`` says whether scanner k's hits on robot b are wanted; ``mean`` and
    ``cov`` are the predicted poses (the leader's covariance is zero). A hit is kept when
    its point lies within the gate of robot b's predicted circle: 3 sigma of the range
    noise plus 3 sigma of where the two robots may be relative to each other, at most r.
    """
    mean = np.ascontiguousarray(mean, dtype=np.float64)
    # the pairs, their distances and gates (`_estimation.gate_pairs`: for each wanted pair
    # the relative position D, var = the four position variances + D^2 var(theta_a),
    # gate = min(r, 3 sqrt(var) + 1), kept where r + gate < D < range + r + gate)
    kk, aa, bb, rel, D, gate = _estimation.gate_pairs(
        np.ascontiguousarray(scanners, dtype=np.int64),
        np.ascontiguousarray(targets_of, dtype=np.bool_),
        mean,
        np.ascontiguousarray(cov, dtype=np.float64),
        float(radius),
        float(max_range),
    )
    if kk.size == 0:
        return _no_hits()
    pair, _, q, sig = _estimation.sightings(
        np.ascontiguousarray(ranges, dtype=np.float64),
        kk,
        aa,
        bb,
        rel,
        D,
        gate,
        mean,
        float(radius),
        float(step),
        float(noise_frac),
        _SIGMA_FLOOR,
        _HIT_GATE_SIGMA,
        np.zeros(kk.shape[0], dtype=np.bool_),  # no pair dropped
    )
    return Hits(aa[pair], bb[pair], q, sig)


def _no_hits() -> Hits:
    return Hits(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros(0))


def _residuals(
    x: FloatArray, hits: Hits, radius: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Hit residuals and their Jacobians: e, de/dpose_a (m, 3), de/dxy_b (m, 2), sigma.

    Where the estimate's beam (from scanner a's pose, towards the hit) meets robot b's
    estimated disc, the residual is the range along the beam: the range t at which the
    beam would meet the disc, less the range measured, with the range's own sigma taken
    at t (the noise is proportional to the range: the sigma the reading would have had
    at the predicted range). Its derivatives are taken at an incidence no more grazing
    than |cos| = `_MIN_INCIDENCE`: near the disc's edge t changes too fast with the pose
    for one linear step to follow, and such a hit counts for less. Where the beam misses
    the estimated disc the residual is the hit point's distance to the disc's edge,
    whose sigma is the range sigma times the incidence's cosine, at least
    `_MIN_INCIDENCE`.

    The point-to-edge residual alone is biased at long range: for a beam near the
    disc's edge, the point moves across the edge less than the range does along the
    beam, which pulls far estimates sideways and leaves them more confident than they
    are (``benchmarks/consistency.py --standing``)."""
    a, b, q = hits.a, hits.b, hits.q
    th = x[a, 2]
    c, s = libm.cos(th), libm.sin(th)
    rx = c * q[:, 0] - s * q[:, 1]
    ry = s * q[:, 0] + c * q[:, 1]
    dx = x[a, 0] + rx - x[b, 0]
    dy = x[a, 1] + ry - x[b, 1]
    n = np.maximum(libm.hypot(dx, dy), 1e-9)
    ux, uy = dx / n, dy / n
    e = n - radius
    Ja = np.column_stack((ux, uy, -ux * ry + uy * rx))
    Jb = np.column_stack((-ux, -uy))
    # incidence: the beam direction against the surface normal at the hit
    qn = np.maximum(libm.hypot(q[:, 0], q[:, 1]), 1e-9)
    cos_inc = np.abs((rx * ux + ry * uy) / qn)
    sig = hits.sigma * np.maximum(cos_inc, _MIN_INCIDENCE)
    # the beam's entry into the estimated disc: t = b.c - sqrt((b.c)^2 - |c|^2 + r^2)
    bx, by = rx / qn, ry / qn
    cx, cy = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
    bd = bx * cx + by * cy
    disc = bd * bd - (cx * cx + cy * cy - radius * radius)
    met = disc > 0.0
    t = bd - np.sqrt(np.where(met, disc, 0.0))
    nx = (t * bx - cx) / radius
    ny = (t * by - cy) / radius
    nb = -np.maximum(np.abs(nx * bx + ny * by), _MIN_INCIDENCE)
    ranged = met & (t > 0.0)
    if ranged.any():
        e = np.where(ranged, t - qn, e)
        sig = np.where(ranged, hits.sigma * (t / qn), sig)
        # t's derivatives (implicit, from |c_a + t b - c_b| = r): -n / (n . b) in c_a,
        # n / (n . b) in c_b, -t (n . b_perp) / (n . b) in theta_a; n . b < 0, at least
        # _MIN_INCIDENCE in size
        Ja_r = np.column_stack((-nx / nb, -ny / nb, -t * (nx * -by + ny * bx) / nb))
        Jb_r = np.column_stack((nx / nb, ny / nb))
        Ja = np.where(ranged[:, None], Ja_r, Ja)
        Jb = np.where(ranged[:, None], Jb_r, Jb)
    return e, Ja, Jb, sig


#: Passed on to `_estimation.correct` for its callers' signature: the covariance blocks
#: come from the inverse of the Cholesky factor (`_inverse_blocks`) at every team size.
BLOCK_INVERSE_FROM = 30


# `_cho_factor`, `_cho_solve` and `_inverse_blocks` are the compiled correction's
# linear algebra (`_linalg`'s fixed-order loops, not LAPACK, whose last bits depend on
# the CPU), called from Python with scipy's errors, for the references of the tests and
# ``benchmarks/kernels.py``.


def _cho_factor(a: FloatArray, *, overwrite: bool = False) -> FloatArray:
    """``scipy.linalg.cho_factor(a)[0]``'s factor U (upper, a = U^T U, from a's upper
    triangle; the lower triangle zero), and scipy's errors. ``overwrite``: ignored."""
    if not np.isfinite(a).all():
        raise ValueError("array must not contain infs or NaNs")
    c, info = _linalg.cholesky(a)
    if info > 0:
        raise LinAlgError(f"{info}-th leading minor of the array is not positive definite")
    return c


def _cho_solve(c: FloatArray, b: FloatArray) -> FloatArray:
    """``scipy.linalg.cho_solve((c, False), b)``, b (n,) or (n, k), as `_cho_factor` is
    cho_factor."""
    if not (np.isfinite(b).all() and np.isfinite(c).all()):
        raise ValueError("array must not contain infs or NaNs")
    b = np.asarray(b, dtype=np.float64)
    if b.ndim == 1:
        return _linalg.cho_solve(c, b)
    return np.column_stack([_linalg.cho_solve(c, b[:, k]) for k in range(b.shape[1])])


def _inverse_blocks(c: FloatArray, m: int) -> FloatArray:
    """(m, 3, 3): the diagonal 3 x 3 blocks of ``inv(H)`` from its upper Cholesky factor
    ``c`` (H = U^T U, as `_cho_factor` leaves it): with V = inv(U), upper triangular,
    inv(H) = V V^T, so block i is the product of V's three rows of block i with their
    own transpose (`_linalg.factor_inverse_blocks`)."""
    out, info = _linalg.factor_inverse_blocks(np.triu(c))
    if info != 0:
        raise LinAlgError(f"the factor is singular at its {info}-th diagonal entry")
    if out.shape[0] != m:
        raise ValueError(f"_inverse_blocks: {m} blocks asked of a {c.shape[0]}-row factor")
    return out


#: `_estimation.gauss_newton_terms`' hit arguments: a, b, q, sigma, each hit's two slots
_HitArgs = tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any]]


def _used_hits(
    hits: Hits, tracked: NDArray[np.bool_]
) -> tuple[Hits, NDArray[np.int64], _HitArgs, bool]:
    """The hits a correction uses (`_estimation.update_slots`), the free robots, the
    compiled sums' hit arguments (a, b, q, sigma and each hit's two slots) and whether
    two free robots see each other."""
    use, free, sa, sb, coupled = _estimation.update_slots(
        np.ascontiguousarray(hits.a, dtype=np.int64),
        np.ascontiguousarray(hits.b, dtype=np.int64),
        np.ascontiguousarray(tracked, dtype=np.bool_),
    )
    h = Hits(hits.a[use], hits.b[use], hits.q[use], hits.sigma[use])
    args = (
        np.ascontiguousarray(h.a, dtype=np.int64),
        np.ascontiguousarray(h.b, dtype=np.int64),
        np.ascontiguousarray(h.q, dtype=np.float64),
        np.ascontiguousarray(h.sigma, dtype=np.float64),
        sa.astype(np.int64),
        sb.astype(np.int64),
    )
    return h, free, args, bool(coupled)


def correct(
    mean: FloatArray,
    cov: FloatArray,
    hits: Hits,
    radius: float,
    tracked: NDArray[np.bool_],
    *,
    iterations: int = 2,
) -> tuple[FloatArray, FloatArray, int]:
    """The joint update of every tracked follower from a sweep's ``hits``.

    ``mean`` (n, 3), ``cov`` (n, 3, 3) are the predictions; robot 0 (the leader) and every
    robot not ``tracked`` are held fixed (a hit on or by such a robot still informs the
    other side when the fixed one is the leader; others are dropped). Returns the new
    means, covariances and the number of hits used.

    Each hit's Jacobian row has 5 slots: scanner a's (x, y, theta), target b's (x, y).
    Where no hit joins two free followers, each follower's update is its own 3 x 3 solve
    (the prior ``inv(cov)`` plus its hits, ``iterations`` Gauss-Newton steps, the
    posterior the inverse of the last normal matrix); where hits join them, one dense
    Cholesky solve over all of them, the posterior blocks from the inverted factor.
    Compiled: `_estimation.correct`, which raises what numpy and scipy raise
    (``ValueError`` on a non-finite system, ``LinAlgError`` on one not positive definite
    or singular).
    """
    return _estimation.correct(
        mean, cov, hits.a, hits.b, hits.q, hits.sigma, float(radius), tracked,
        int(iterations), _HUBER, _MIN_INCIDENCE, BLOCK_INVERSE_FROM,
    )  # fmt: skip


#: Up to this many tracked followers the cooperative mode's filter keeps their full
#: covariance (`correct_joint`); beyond, only each follower's block (`correct`). It is
#: every team the scenario allows (`scenario.MAX_FOLLOWERS`): the blocks alone count the
#: followers' mutual hits again at every sweep and are overconfident (position NEES at
#: the end of 20-, 30- and 100-follower runs 171, 1787 and over six thousand, where 2 is
#: consistent), and from 150 followers on they lose runs the full covariance completes.
#: The full one costs two more dense inverses of 3m x 3m a sweep. 0 keeps the blocks
#: alone at every size (what ``benchmarks/consistency.py`` compares against).
JOINT_UP_TO = 500


def _spd_inverse(a: FloatArray, *, symmetric: bool = False) -> FloatArray:
    """The inverse of the symmetric positive definite ``a`` (`_linalg.cholesky` on its
    upper triangle, then `_factor_inverse`), symmetric to the last bit. ``symmetric``:
    ignored (kept for the callers)."""
    return _factor_inverse(_cho_factor(a))


def _factor_inverse(c: FloatArray) -> FloatArray:
    """inv(H) from H's upper Cholesky factor ``c`` (`_linalg.factor_inverse`), both
    triangles filled, in C order."""
    out, info = _linalg.factor_inverse(np.triu(c))
    if info != 0:
        raise LinAlgError(f"the factor is singular at its {info}-th diagonal entry")
    return out


def correct_joint(
    mean: FloatArray,
    cov: FloatArray,
    joint: FloatArray,
    hits: Hits,
    radius: float,
    tracked: NDArray[np.bool_],
    *,
    iterations: int = 2,
) -> tuple[FloatArray, FloatArray, FloatArray, int]:
    """`correct` with the followers' full covariance: one extended Kalman filter over every
    tracked follower together (the cooperative mode's filter).

    ``joint`` (3n, 3n) is the predicted covariance of every robot's pose, robot k in rows
    and columns 3k..3k+2; its diagonal blocks are ``cov``'s, and a follower not tracked
    has zero cross blocks. The prior of the Gauss-Newton steps is the inverse of the
    tracked followers' block of it (symmetrised; a Cholesky factor and inverse), cross
    covariances and all, so a hit between two followers is counted once: a filter that
    kept only ``cov``'s blocks would take its neighbours' estimates as independent of its own at
    every sweep, count what their mutual hits told them again and again, and believe its
    estimates far better than they are (the position NEES of 20 followers, 4 sweeps a
    second for 10-20 s, was in the hundreds). Where that block is not positive definite
    (cross blocks that no longer fit the blocks) the prior is the blocks alone. Each step
    factors the normal matrix plus the prior (Cholesky) and solves; the posterior is the
    whole inverse of the last (`_linalg`'s fixed-order loops throughout). Returns the new
    means, covariance blocks, full covariance (a new array) and the number of hits used. Compiled:
    `_estimation.correct_joint`."""
    return _estimation.correct_joint(
        mean, cov, joint, hits.a, hits.b, hits.q, hits.sigma, float(radius), tracked,
        int(iterations), _HUBER, _MIN_INCIDENCE,
    )  # fmt: skip


def predict_joint(joint: FloatArray, cov: FloatArray, trans: FloatArray) -> FloatArray:
    """The full covariance predicted from the last update's ``joint`` to now: robot i's
    motion since then is the product ``trans[i]`` (3 x 3) of its ticks' Jacobians, so
    the cross block (i, j) is trans[i] joint[i, j] trans[j]^T (the slip of two robots is
    independent), and the diagonal blocks are ``cov``'s, predicted tick by tick with the
    slip added. Compiled: `_estimation.predict_joint` (each product a chain of fused
    multiply-adds, the FMA instruction's or the C library's: the same bits on every
    CPU)."""
    return _estimation.predict_joint(joint, cov, trans)


# --------------------------------------------------------------------- track integrity
#
# Two tests of whether the leader still tracks the robot it believes it does. A filter
# that follows the wrong robot (two followers swapped at identification, say) stays
# confident: every sweep finds a robot where it expects one. What gives it away is
# motion or absence: the robot it follows moves otherwise than this follower was told
# to (`update_distances`), or the follower's estimate drives on where there is no robot
# at all and the leader's own beams pass through it (`leader_misses`).

#: The largest squared Mahalanobis distance, under the predicted covariance, by which
#: one sweep may move an estimate (x, y, theta): chi-square with 3 degrees of freedom at
#: 1e-6 (``scipy.stats.chi2.isf(1e-6, 3)``).
CONSISTENCY_GATE = 30.664
#: The leader's beams that must see through a follower's believed disc (and at least
#: half of those that returned) before the leader believes the follower is not there.
#: Two: at a 1 degree step the inner half of a disc 200 units away spans three beams.
MISS_BEAMS = 2


def update_distances(
    prior_mean: FloatArray, prior_cov: FloatArray, post_mean: FloatArray
) -> FloatArray:
    """(m,): each row's squared Mahalanobis distance from its prior mean (m, 3) to its
    posterior mean under its prior covariance (m, 3, 3), the heading difference wrapped.
    A row whose covariance cannot be solved (singular: an exactly zero pivot) gets 0:
    nothing to test. (`_estimation.update_distances`.)"""
    d2, _ = _estimation.update_distances(
        np.ascontiguousarray(prior_mean, dtype=np.float64),
        np.ascontiguousarray(prior_cov, dtype=np.float64),
        np.ascontiguousarray(post_mean, dtype=np.float64),
    )
    return np.asarray(d2)


def leader_misses(
    ranges0: FloatArray,
    mean: FloatArray,
    cov: FloatArray,
    which: NDArray[np.int64],
    radius: float,
    step: float,
    noise_frac: float,
    max_range: float,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """For followers ``which``, the leader's beams (its sweep ``ranges0``, from its pose
    ``mean[0]``) that pass within r/2 of the follower's estimated centre, and of those
    how many returned from beyond the far side of where the disc would be: past the
    point where the beam enters the disc by more than r + 3 sigma of the estimate's
    position + 3 sigma of the range noise. Such a beam saw through the follower.

    Returns (beams that returned, beams that saw through), one entry per follower. Not
    looked at (0, 0): a follower nearer than 2 r or beyond the range, and one whose
    position is too uncertain (sigma above r / 4: the beams through the inner half of
    where it may be could miss it). Beams with no return (inf: out of range or
    dropped) count in neither. (`_estimation.leader_misses`.)"""
    return _estimation.leader_misses(
        np.ascontiguousarray(ranges0, dtype=np.float64),
        np.ascontiguousarray(mean, dtype=np.float64),
        np.ascontiguousarray(cov, dtype=np.float64),
        np.ascontiguousarray(which, dtype=np.int64),
        float(radius), float(step), float(noise_frac), float(max_range),
    )  # fmt: skip


def ellipse(cov_xy: FloatArray, k: float = 1.0) -> tuple[float, float, float]:
    """The k-sigma ellipse of a 2 x 2 position covariance: semi-axes (major, minor) and
    the major axis's angle (radians)."""
    a, b, c = float(cov_xy[0, 0]), float(cov_xy[0, 1]), float(cov_xy[1, 1])
    mid, rad = 0.5 * (a + c), math.hypot(0.5 * (a - c), b)
    major = math.sqrt(max(mid + rad, 0.0))
    minor = math.sqrt(max(mid - rad, 0.0))
    return k * major, k * minor, 0.5 * libm.fatan2(2.0 * b, a - c)
