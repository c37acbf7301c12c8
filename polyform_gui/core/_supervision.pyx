# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""The leader's collision checks in compiled loops (`supervision`): every mover's
predicted positions, which pairs crowd each other, the priority rule, the whole check of
a scene without obstacles, and the contacts between the true robots.

`supervision` and `simulation` call the Python functions; the compiled tick (`_tick`)
cimports their cores (``*_c``, declared in ``_supervision.pxd``). The floating-point
operations are those of the numpy expressions they stand for, in the same order, with
the engine's sin, cos and hypot (``pf_math.h``; the build turns off contraction into fused
multiply-adds).
"""

import numpy as np

cimport cython
cimport numpy as cnp
from libc.math cimport INFINITY, M_PI, NAN, isfinite, sqrt
from libc.stdint cimport int64_t
from libc.stdlib cimport free, malloc

from polyform_gui.core._pfmath cimport (
    pf_sincos as sincos,
    pf_cos as cos,
    pf_hypot as hypot,
    pf_sin as sin,
)
from numpy cimport npy_bool

from polyform_gui.core._kinematics cimport np_max0, sinc

cnp.import_array()


@cython.cdivision(True)  # by pi
cdef void predict_positions_c(
    const double[:, ::1] pose, const double[::1] v, const double[::1] w,
    const double[::1] taus, double[:, :, ::1] out,
) noexcept nogil:
    cdef Py_ssize_t i, t, n = pose.shape[0], m = taus.shape[0]
    cdef double a, mid, chord, sn, cs
    for i in range(n):
        for t in range(m):
            a = w[i] * taus[t]
            mid = pose[i, 2] + 0.5 * a
            chord = v[i] * taus[t] * sinc(0.5 * a / M_PI)
            sincos(mid, &sn, &cs)
            out[i, t, 0] = pose[i, 0] + chord * cs
            out[i, t, 1] = pose[i, 1] + chord * sn


def predict_positions(
    const double[:, ::1] pose, const double[::1] v, const double[::1] w,
    const double[::1] taus,
):
    """`supervision.predict_positions`: (n, S, 2) positions after driving (v, w) for each
    of ``taus``, by `kinematics.integrate_poses`' arithmetic."""
    out = np.empty((pose.shape[0], taus.shape[0], 2))
    predict_positions_c(pose, v, w, taus, out)
    return out


cdef double close_pairs_c(
    const double[:, ::1] xy, double limit, int64_t[::1] pa, int64_t[::1] pb,
    double[::1] pd, Py_ssize_t *count,
) noexcept nogil:
    """The smallest distance, and the pairs closer than ``limit`` into pa, pb, pd (as
    many as they hold; ``count`` says how many there are).

    With every coordinate finite, the distance (hypot) of a pair is computed only where
    its squared distance could make it the smallest so far or one closer than ``limit``:
    a squared distance more than 1e-12 (relative) above a bound rules its hypot out, as
    hypot and the squares are within a few ulps of the true distance. The result is the
    hypot loop's."""
    cdef Py_ssize_t a, b, n = xy.shape[0], c = 0, cap = pa.shape[0]
    cdef double d, dx, dy, d2, low = INFINITY, cut = INFINITY, lim2
    cdef bint finite = True
    for a in range(n):
        finite = finite and isfinite(xy[a, 0]) and isfinite(xy[a, 1])
    if not finite:
        for a in range(n):
            for b in range(a + 1, n):
                d = hypot(xy[a, 0] - xy[b, 0], xy[a, 1] - xy[b, 1])
                low = nanmin_step(low, d)
                if d < limit:
                    if c < cap:
                        pa[c] = a
                        pb[c] = b
                        pd[c] = d
                    c += 1
        count[0] = c
        return low
    lim2 = limit * limit * (1.0 + 1e-12) + 1e-300 if limit > 0.0 else 0.0
    for a in range(n):
        for b in range(a + 1, n):
            dx = xy[a, 0] - xy[b, 0]
            dy = xy[a, 1] - xy[b, 1]
            d2 = dx * dx + dy * dy
            if d2 > cut and d2 > lim2:
                continue
            d = hypot(dx, dy)
            if d < low:
                low = d
                cut = d * d * (1.0 + 1e-12) + 1e-300
            if d < limit:
                if c < cap:
                    pa[c] = a
                    pb[c] = b
                    pd[c] = d
                c += 1
    count[0] = c
    return low


def close_pairs(const double[:, ::1] xy, double limit):
    """The smallest centre distance of the robots at ``xy`` (nan if one is nan, as
    ``np.min`` of `supervision.separations` gives it), and the pairs (a < b) closer than
    ``limit``, in row order, with their distances."""
    cdef Py_ssize_t n = xy.shape[0], c = 0
    cap = n * (n - 1) // 2 if n > 1 else 0
    pa = np.empty(cap, np.int64)
    pb = np.empty(cap, np.int64)
    pd = np.empty(cap)
    low = close_pairs_c(xy, limit, pa, pb, pd, &c)
    return low, pa[:c].copy(), pb[:c].copy(), pd[:c].copy()


cdef void _boxes(
    const double[:, ::1] here, const double[:, :, ::1] future, double *box,
) noexcept nogil:
    """Per robot i, box[8 i:8 i + 8]: the box of its predicted positions (x low, x high,
    y low, y high), then that box grown to hold where it stands; nan where one of those
    coordinates is not finite."""
    cdef Py_ssize_t i, t, c, n = future.shape[0], steps = future.shape[1]
    cdef double lo, hi, x, h
    cdef bint finite
    for i in range(n):
        for c in range(2):
            lo = INFINITY
            hi = -INFINITY
            h = here[i, c]
            finite = isfinite(h) and steps > 0
            for t in range(steps):
                x = future[i, t, c]
                finite = finite and isfinite(x)
                lo = x if x < lo else lo
                hi = x if x > hi else hi
            if not finite:
                lo = NAN
                hi = NAN
            box[8 * i + 2 * c] = lo
            box[8 * i + 2 * c + 1] = hi
            box[8 * i + 4 + 2 * c] = h if h < lo else lo
            box[8 * i + 4 + 2 * c + 1] = h if h > hi else hi


cdef inline double _gap(double klo, double khi, double jlo, double jhi) noexcept nogil:
    """How far apart two intervals are (0 where they overlap; nan from a nan)."""
    if klo != klo or khi != khi or jlo != jlo or jhi != jhi:
        return NAN
    if klo > jhi:
        return klo - jhi
    if jlo > khi:
        return jlo - khi
    return 0.0


cdef void crowding_c(
    const double[:, ::1] here, const double[:, :, ::1] future, const npy_bool[::1] movers,
    double clear, double hard, const double[::1] doubt, double slack,
    npy_bool[:, ::1] vs_future, npy_bool[:, ::1] vs_standing,
) noexcept nogil:
    """A pair whose two boxes (of the mover's predicted positions; of the other's
    standing and predicted ones) are farther apart than both distances it is judged by
    (with a 1e-9 relative margin for rounding) crowds neither way, and is not looked at
    closer; a pair with a coordinate that is not finite always is. The result is the
    whole loop's."""
    cdef Py_ssize_t k, j, t, n = future.shape[0], steps = future.shape[1]
    cdef bint widen = doubt.shape[0] > 0
    cdef double now, gs, gf, fx, fy, cl, hd, extra, top, gx, gy
    # without memory for the boxes every pair is looked at closer
    cdef double *box = <double *>malloc(8 * n * sizeof(double)) if n > 0 else NULL
    for k in range(n):
        for j in range(n):
            vs_future[k, j] = False
            vs_standing[k, j] = False
    if box != NULL:
        _boxes(here, future, box)
    for k in range(n):
        if not movers[k]:
            continue
        for j in range(n):
            if j == k:
                continue
            cl = clear
            hd = hard
            if widen:
                extra = doubt[k] + doubt[j]
                cl = clear + extra
                hd = hard + extra
            top = cl if cl > hd else hd
            if box != NULL and top == top and top < INFINITY:
                # k's predicted positions against where j stands and will be
                gx = _gap(box[8 * k], box[8 * k + 1], box[8 * j + 4], box[8 * j + 5])
                gy = _gap(box[8 * k + 2], box[8 * k + 3], box[8 * j + 6], box[8 * j + 7])
                top = top * (1.0 + 1e-9) + 1e-9
                if gx == gx and gy == gy and gx * gx + gy * gy > top * top:
                    continue  # farther apart than both distances, all the interval
            now = hypot(here[k, 0] - here[j, 0], here[k, 1] - here[j, 1])
            gs = INFINITY
            gf = INFINITY
            for t in range(steps):
                fx = future[k, t, 0]
                fy = future[k, t, 1]
                gs = nanmin_step(gs, hypot(fx - here[j, 0], fy - here[j, 1]))
                gf = nanmin_step(gf, hypot(fx - future[j, t, 0], fy - future[j, t, 1]))
            vs_standing[k, j] = (gs < hd and gs < now - 1e-9) or (gs < cl and gs < now - slack)
            vs_future[k, j] = (gf < hd and gf < now - 1e-9) or (gf < cl and gf < now - slack)
    free(box)


def crowding(
    const double[:, ::1] here, const double[:, :, ::1] future, const npy_bool[::1] movers,
    double clear, double hard, const double[::1] doubt, double slack,
):
    """`supervision.crowding` (``doubt`` of length 0 for none): the closest approach of
    each mover's predicted positions to every other robot's (future) and standing
    (here) position, against ``hard`` and ``clear`` widened by the two doubts."""
    n = future.shape[0]
    vs_future = np.zeros((n, n), np.bool_)
    vs_standing = np.zeros((n, n), np.bool_)
    crowding_c(here, future, movers, clear, hard, doubt, slack, vs_future, vs_standing)
    return vs_future, vs_standing


cdef void clear_to_move_c(
    const npy_bool[:, ::1] vs_future, const npy_bool[:, ::1] vs_standing,
    const npy_bool[::1] movers, const double[::1] remaining, npy_bool[::1] cleared,
    int64_t[::1] order, int64_t[::1] rank, npy_bool[::1] conflicted,
) noexcept nogil:
    cdef Py_ssize_t n = movers.shape[0], i, p, r, k, j, cnt = 0
    cdef bint ok, earlier
    for i in range(n):  # insertion sort, stable: a few robots, mostly in order
        if not movers[i]:
            continue
        p = cnt
        while p > 0 and before(remaining[i], i, remaining[order[p - 1]], order[p - 1]):
            order[p] = order[p - 1]
            p -= 1
        order[p] = i
        cnt += 1
    for i in range(n):
        rank[i] = n
    for r in range(cnt):
        rank[order[r]] = r
    for k in range(n):
        conflicted[k] = False
        for j in range(n):
            if vs_future[k, j] or vs_standing[k, j]:
                conflicted[k] = True
                break
        cleared[k] = movers[k] and not conflicted[k]
    for r in range(cnt):
        k = order[r]
        if not conflicted[k]:
            continue
        ok = True
        for j in range(n):
            earlier = cleared[j] and rank[j] < rank[k]
            if (vs_future[k, j] and earlier) or vs_standing[k, j]:
                ok = False
                break
        cleared[k] = ok


def clear_to_move(
    const npy_bool[:, ::1] vs_future, const npy_bool[:, ::1] vs_standing,
    const npy_bool[::1] movers, const double[::1] remaining,
):
    """`supervision.clear_to_move`: the movers cleared by the priority rule (the longest
    remaining travel first, ties by index)."""
    n = movers.shape[0]
    cleared = np.zeros(n, np.bool_)
    clear_to_move_c(
        vs_future, vs_standing, movers, remaining, cleared, np.empty(n, np.int64),
        np.empty(n, np.int64), np.empty(n, np.bool_),
    )
    return cleared


@cython.cdivision(True)  # v_max > 0 (the scenario's validation)
cdef void supervise_c(
    const double[:, ::1] mean, const npy_bool[::1] tracked, const double[:, :, ::1] cov,
    bint closed, const double[::1] v, const double[::1] w, const double[::1] taus,
    const npy_bool[::1] active, const double[:, ::1] s, const int64_t[::1] count,
    const int64_t[::1] progress, double v_max, const double[:, ::1] unseen,
    const double[::1] doubt_sigma, const double[::1] priority, double unseen_doubt,
    double clear, double hard, double slack, double[:, ::1] here, double[:, :, ::1] future, double[::1] doubt,
    double[::1] remaining, npy_bool[::1] movers, npy_bool[:, ::1] vs_future,
    npy_bool[:, ::1] vs_standing, npy_bool[::1] cleared, int64_t[::1] order,
    int64_t[::1] rank, npy_bool[::1] conflicted,
) noexcept nogil:
    cdef Py_ssize_t n1 = mean.shape[0], u = unseen.shape[0], ns = taus.shape[0]
    cdef Py_ssize_t n = n1 + u, i, c, t, last
    cdef double px, py, pth, a, mid, chord, sn, cs, c00, c01, c11, tr, det, major
    for i in range(n1):
        for c in range(3):
            here[i, c] = mean[i, c] if (tracked[i] or i == 0) else NAN
    for i in range(u):
        here[n1 + i, 0] = unseen[i, 0]
        here[n1 + i, 1] = unseen[i, 1]
        here[n1 + i, 2] = 0.0
    for i in range(n):
        if i < n1 and active[i]:
            # `predict_positions` from the known pose (nan as 0, as np.nan_to_num has it)
            px = nan_to_num(here[i, 0])
            py = nan_to_num(here[i, 1])
            pth = nan_to_num(here[i, 2])
            for t in range(ns):
                a = w[i] * taus[t]
                mid = pth + 0.5 * a
                chord = v[i] * taus[t] * sinc(0.5 * a / M_PI)
                sincos(mid, &sn, &cs)
                future[i, t, 0] = px + chord * cs
                future[i, t, 1] = py + chord * sn
        else:
            for t in range(ns):
                future[i, t, 0] = here[i, 0]
                future[i, t, 1] = here[i, 1]
        doubt[i] = 0.0
        remaining[i] = 0.0
        movers[i] = False
        if i >= n1:
            doubt[i] = unseen_doubt
            continue
        movers[i] = active[i]
        if closed and tracked[i]:
            c00 = cov[i, 0, 0]
            c01 = cov[i, 0, 1]
            c11 = cov[i, 1, 1]
            tr = c00 + c11
            det = c00 * c11 - c01 * c01
            major = 0.5 * tr + sqrt(np_max0(0.25 * tr * tr - det))
            doubt[i] = doubt_sigma[i] * sqrt(np_max0(major))
        last = count[i] - 1 if count[i] - 1 > 0 else 0
        remaining[i] = (s[i, last] - s[i, progress[i]]) / v_max + priority[i]
    crowding_c(here, future, movers, clear, hard, doubt, slack, vs_future, vs_standing)
    clear_to_move_c(vs_future, vs_standing, movers, remaining, cleared, order, rank, conflicted)


def supervise(
    const double[:, ::1] mean, const npy_bool[::1] tracked, const double[:, :, ::1] cov,
    bint closed, const double[::1] v, const double[::1] w, const double[::1] taus,
    const npy_bool[::1] active, const double[:, ::1] s, const int64_t[::1] count,
    const int64_t[::1] progress, double v_max, const double[:, ::1] unseen,
    doubt_sigma, double unseen_doubt, double clear, double hard, double slack,
    priority=0.0,
):
    """The leader's check of a scene without obstacles, as the engine's numpy made it:
    the known robots where the leader believes them (the others nan) and then the robots
    seen but not identified (``unseen``, standing), each mover's predicted positions,
    the doubts (closed loop: `doubt_sigma` standard deviations of the major axis, one
    number for every robot or one per known robot), the
    remaining travel times (plus ``priority``, per known robot or one number: seconds
    added to rank a follower ahead of others), `crowding` and `clear_to_move`. Returns (cleared, the
    crowding of standing robots, here, remaining), rows of the known robots first."""
    n = mean.shape[0] + unseen.shape[0]
    sig = np.ascontiguousarray(
        np.broadcast_to(np.asarray(doubt_sigma, dtype=np.float64), (mean.shape[0],))
    )
    pri = np.ascontiguousarray(
        np.broadcast_to(np.asarray(priority, dtype=np.float64), (mean.shape[0],))
    )
    here = np.empty((n, 3))
    remaining = np.empty(n)
    vs_standing = np.empty((n, n), np.bool_)
    cleared = np.empty(n, np.bool_)
    supervise_c(
        mean, tracked, cov, closed, v, w, taus, active, s, count, progress, v_max, unseen,
        sig, pri, unseen_doubt, clear, hard, slack, here,
        np.empty((n, taus.shape[0], 2)), np.empty(n), remaining, np.empty(n, np.bool_),
        np.empty((n, n), np.bool_), vs_standing, cleared, np.empty(n, np.int64),
        np.empty(n, np.int64), np.empty(n, np.bool_),
    )
    return cleared, vs_standing, here, remaining


def _sinc(double x):
    """`_kinematics.sinc` (``np.sinc``) for one float."""
    return sinc(x)


def _nanmin_step(double m, double d):
    """`nanmin_step` (one step of ``np.min``) for two floats."""
    return nanmin_step(m, d)


def _nan_to_num(double x):
    """`nan_to_num` (``np.nan_to_num``) for one float."""
    return nan_to_num(x)


def _before(double ra, int64_t ia, double rb, int64_t ib):
    """`before` (``np.lexsort``'s order of (-r, i)) for two pairs."""
    return before(ra, ia, rb, ib)
