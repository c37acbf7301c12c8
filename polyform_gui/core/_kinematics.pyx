# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""One tick's motion in compiled loops (paper eqs. 1-8): the true robots driven on their
exact arcs with the wheel slip, the leader's estimates predicted on the commanded arcs
with their covariances (`estimation.predict`), and the arrival test on the estimates.

The compiled tick (`_tick`) cimports the cores (``*_c``, declared in ``_kinematics.pxd``);
`simulation` calls the Python functions of the same name without "_c". The floating-point
operations are those of the numpy expressions they stand for, in the same order, with the
engine's sin, cos and hypot (``pf_math.h``) and sqrt (the build turns off contraction
into fused multiply-adds). The covariance's 3 x 3 products were ``np.dot``'s, one BLAS ``dgemm``
each: here each entry is the chain of fused multiply-adds OpenBLAS's kernel made of it
(`_dot3`, `_dot2`), through the C library's ``fma``, exact on every CPU.
"""

import numpy as np

cimport cython
cimport numpy as cnp
from libc.math cimport M_PI, fabs, fma, sqrt
from libc.stdint cimport int8_t

from polyform_gui.core._pfmath cimport (
    pf_sincos as sincos,
    pf_cos as cos,
    pf_hypot as hypot,
    pf_sin as sin,
)
from numpy cimport npy_bool

cnp.import_array()


cdef inline double _dot3(
    const double *a, Py_ssize_t sa, const double *b, Py_ssize_t sb
) noexcept nogil:
    """One entry of OpenBLAS's ``dgemm`` with three terms (a[0] b[0] + a[sa] b[sb] + a[2 sa]
    b[2 sb]) as its Haswell kernel computes it (the one the numba engine's ``np.dot`` ran
    where the two were compared): a fused multiply-add chain from the first term, stored
    into the zeroed output (``+ 0.0``: -0.0 becomes +0.0). ``fma`` is the C library's,
    exact on every CPU."""
    return fma(a[2 * sa], b[2 * sb], fma(a[sa], b[sb], a[0] * b[0])) + 0.0


cdef inline double _dot2(
    const double *a, Py_ssize_t sa, const double *b, Py_ssize_t sb
) noexcept nogil:
    """`_dot3` with two terms."""
    return fma(a[sa], b[sb], a[0] * b[0]) + 0.0


@cython.cdivision(True)  # axle > 0 (the scenario's validation)
cdef void move_and_predict_c(
    double[:, ::1] true, double[:, ::1] mean, double[:, :, ::1] cov,
    const npy_bool[::1] tracked, const double[::1] v, const double[::1] w,
    const double[:, ::1] z, const double[::1] z_turn, double[::1] travelled,
    double axle, double dt, double travel, double turn, double[:, :, ::1] trans,
) noexcept nogil:
    cdef Py_ssize_t i, p, q, n = true.shape[0]
    cdef bint keep = trans.shape[0] > 0
    cdef double k2 = travel * travel
    cdef double half, dr, dl, ar, al, r, left, extra, ds, dth
    cdef double x0, y0, th0, a, mid, chord, x1, y1, mx, my, mth, hd, c, s
    # row-major 3 x 3 (F), 3 x 2 (G), 2 x 2 (Q) and the products, as numpy lays them out
    cdef double F[9]
    cdef double G[6]
    cdef double Q[4]
    cdef double FP[9]
    cdef double FPF[9]
    cdef double GQ[6]
    cdef double GQG[9]
    cdef double FT[9]
    cdef double *P
    for i in range(n):
        half = 0.5 * w[i] * axle
        dr = (v[i] + half) * dt
        dl = (v[i] - half) * dt
        ar = fabs(dr)
        al = fabs(dl)
        r = dr + travel * sqrt(ar) * z[0, i]
        left = dl + travel * sqrt(al) * z[1, i]
        extra = z_turn[i] * turn * sqrt(fabs(dr - dl) / axle)
        ds = 0.5 * (r + left)
        dth = (r - left) / axle + extra
        x0 = true[i, 0]
        y0 = true[i, 1]
        th0 = true[i, 2]
        a = dth * 1.0
        mid = th0 + 0.5 * a
        chord = ds * 1.0 * sinc(0.5 * a / M_PI)
        sincos(mid, &s, &c)
        x1 = x0 + chord * c
        y1 = y0 + chord * s
        true[i, 0] = x1
        true[i, 1] = y1
        true[i, 2] = wrap(th0 + a)
        travelled[i] += hypot(x1 - x0, y1 - y0)
        if not tracked[i]:
            continue
        ds = 0.5 * (dr + dl)
        dth = (dr - dl) / axle
        mx = mean[i, 0]
        my = mean[i, 1]
        mth = mean[i, 2]
        a = dth * 1.0
        mid = mth + 0.5 * a
        chord = ds * 1.0 * sinc(0.5 * a / M_PI)
        sincos(mid, &s, &c)
        mean[i, 0] = mx + chord * c
        mean[i, 1] = my + chord * s
        mean[i, 2] = wrap(mth + a)
        hd = 0.5 * dth
        mid = mth + hd
        chord = ds * sinc(hd / M_PI)
        sincos(mid, &s, &c)
        for p in range(9):
            F[p] = 0.0
        F[0] = F[4] = F[8] = 1.0
        F[2] = -chord * s
        F[5] = chord * c
        for p in range(6):
            G[p] = 0.0
        G[0] = c
        G[2] = s
        G[1] = -0.5 * chord * s
        G[3] = 0.5 * chord * c
        G[5] = 1.0
        Q[0] = 0.25 * k2 * (ar + al)
        Q[3] = k2 * (ar + al) / (axle * axle) + turn * turn * fabs(dr - dl) / axle
        Q[1] = 0.5 * k2 * (ar - al) / axle
        Q[2] = Q[1]
        # np.dot(np.dot(F, P), F.T) + np.dot(np.dot(G, Q), G.T), each product's entries
        # as the BLAS dgemm np.dot called makes them (`_dot3`, `_dot2`)
        P = &cov[i, 0, 0]
        for p in range(3):
            for q in range(3):
                FP[3 * p + q] = _dot3(&F[3 * p], 1, &P[q], 3)
        for p in range(3):
            for q in range(3):
                FPF[3 * p + q] = _dot3(&FP[3 * p], 1, &F[3 * q], 1)
        for p in range(3):
            for q in range(2):
                GQ[2 * p + q] = _dot2(&G[2 * p], 1, &Q[q], 2)
        for p in range(3):
            for q in range(3):
                GQG[3 * p + q] = _dot2(&GQ[2 * p], 1, &G[2 * q], 1)
        for p in range(3):
            for q in range(3):
                cov[i, p, q] = FPF[3 * p + q] + GQG[3 * p + q]
        if keep:
            P = &trans[i, 0, 0]
            for p in range(3):
                for q in range(3):
                    FT[3 * p + q] = _dot3(&F[3 * p], 1, &P[q], 3)
            for p in range(3):
                for q in range(3):
                    trans[i, p, q] = FT[3 * p + q]


def move_and_predict(
    double[:, ::1] true, double[:, ::1] mean, double[:, :, ::1] cov,
    const npy_bool[::1] tracked, const double[::1] v, const double[::1] w,
    const double[:, ::1] z, const double[::1] z_turn, double[::1] travelled,
    double axle, double dt, double travel, double turn, double[:, :, ::1] trans,
):
    """One tick's motion, in place: the wheel distances of (v, w) over ``dt``
    (`guidance.wheel_distances`), the slip drawn as ``z`` (2, n) and ``z_turn`` (n,)
    (`estimation.odometry_draw`), the true poses moved on their exact arcs and the
    distance added to ``travelled``; then every tracked robot's estimate predicted
    from the commanded distances (`estimation.predict`), and its prediction's Jacobian
    multiplied into ``trans`` (n, 3, 3; empty: not kept), the product since the last
    joint update (`estimation.predict_joint`)."""
    move_and_predict_c(
        true, mean, cov, tracked, v, w, z, z_turn, travelled, axle, dt, travel, turn, trans
    )


cdef void arrivals_c(
    const double[:, ::1] mean, const double[:, ::1] goal, const double[:, :, ::1] cov,
    int8_t[::1] state, const npy_bool[::1] tracked, bint closed, double stop, double tol,
    double confidence, const npy_bool[::1] wants_to_move, const npy_bool[::1] on_vertex,
    int settling, int arrived, int moving, npy_bool[::1] new, npy_bool[::1] lost,
) noexcept nogil:
    cdef Py_ssize_t k, n = mean.shape[0]
    cdef double d, c00, c01, c11, tr, det, major
    cdef int st
    cdef bint reached, sure, settle, arrive, lost_it
    for k in range(n):
        new[k] = False
        lost[k] = False
        if not tracked[k]:
            continue
        d = hypot(mean[k, 0] - goal[k, 0], mean[k, 1] - goal[k, 1])
        st = state[k]
        reached = wants_to_move[st] and d <= stop
        if closed:
            c00 = cov[k, 0, 0]
            c01 = cov[k, 0, 1]
            c11 = cov[k, 1, 1]
            tr = c00 + c11
            det = c00 * c11 - c01 * c01
            major = 0.5 * tr + sqrt(np_max0(0.25 * tr * tr - det))
            sure = d + confidence * sqrt(np_max0(major)) <= tol
            settle = st == settling or reached
            if reached:
                st = settling
            arrive = settle and sure
            lost_it = on_vertex[st] and d > tol
        else:
            arrive = reached
            lost_it = False
        new[k] = arrive and st != arrived
        if arrive:
            st = arrived
        if lost_it:
            st = moving
        state[k] = <int8_t>st
        lost[k] = lost_it


def arrivals(
    const double[:, ::1] mean, const double[:, ::1] goal, const double[:, :, ::1] cov,
    int8_t[::1] state, const npy_bool[::1] tracked, bint closed, double stop, double tol,
    double confidence, const npy_bool[::1] wants_to_move, const npy_bool[::1] on_vertex,
    int settling, int arrived, int moving,
):
    """`simulation._Execution._check_arrivals`' state changes, made in ``state``: the
    tracked followers that arrive now and those whose estimate left the tolerance, each
    in index order. ``stop`` is the distance at which a mover stops (settles); closed
    loop, a settling follower arrives when its estimate is within ``tol`` by
    ``confidence`` standard deviations of its major axis (`simulation._major_sigma`)."""
    n = mean.shape[0]
    new = np.zeros(n, np.bool_)
    lost = np.zeros(n, np.bool_)
    arrivals_c(
        mean, goal, cov, state, tracked, closed, stop, tol, confidence, wants_to_move,
        on_vertex, settling, arrived, moving, new, lost,
    )
    return np.flatnonzero(new), np.flatnonzero(lost)


def _sinc(double x):
    """`sinc` (``np.sinc``) for one float."""
    return sinc(x)


def _wrap(double a):
    """`wrap` (`geometry.wrap_angle`) for one float."""
    return wrap(a)


def _np_max0(double x):
    """`np_max0` (``np.maximum(x, 0.0)``) for one float."""
    return np_max0(x)
