# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""Identification's free-space tests in compiled loops: does a sweep prove (or hint)
that a point is empty, pair by pair or over many scanners at once; the hypotheses'
beams through the reference robots; and the (point, reference) pairs within a radius.

`identification` calls these; the cores (``*_c``, declared in ``_identification.pxd``)
take C-contiguous buffers. The floating-point operations are those of the numpy
expressions they stand for, in the same order, with the C library's hypot, atan2, asin,
sin and sqrt (the build turns off contraction into fused multiply-adds).
"""

import numpy as np

cimport cython
cimport numpy as cnp
from libc.math cimport (
    INFINITY, M_PI, NAN, asin, atan2, ceil, copysign, cos, fabs, floor, fmod, hypot, isfinite,
    rint, sin, sqrt,
)
from libc.stdint cimport int64_t
from scipy.linalg.cython_blas cimport ddot
from scipy.linalg.cython_lapack cimport dgelsd

from polyform_gui.core._segmentation cimport np_mean_c, py_hypot

cnp.import_array()


cdef inline double _min(double a, double b) noexcept nogil:
    """Python's min(a, b): ``a`` unless ``b`` is smaller (so a NaN ``a`` stays)."""
    return b if b < a else a


cdef inline double _max(double a, double b) noexcept nogil:
    """Python's max(a, b): ``a`` unless ``b`` is larger."""
    return b if b > a else a


@cython.cdivision(True)
cdef inline int64_t _mod(int64_t a, int64_t n) noexcept nogil:
    """Python's ``a % n`` for n > 0 (never negative)."""
    cdef int64_t k = a % n
    return k + n if k < 0 else k


cdef inline double _fmod_py(double a, double b) noexcept nogil:
    """Python's float ``a % b`` (the sign of ``b``; a zero is +0 for b > 0)."""
    cdef double m = fmod(a, b)
    if m != 0.0:
        if (b < 0.0) != (m < 0.0):
            m += b
    else:
        m = copysign(0.0, b)
    return m


cdef inline double _wrap(double a) noexcept nogil:
    """`geometry.wrap_angle`: into [-pi, pi)."""
    return _fmod_py(a + M_PI, 2.0 * M_PI) - M_PI


@cython.cdivision(True)
cdef bint free_one_c(
    const double[:, ::1] ranges, Py_ssize_t row, double ox, double oy, double oth,
    double x, double y, double u, double radius, double noise, double floor_,
) noexcept nogil:
    cdef Py_ssize_t nb = ranges.shape[1]
    cdef double step = 2.0 * M_PI / <double>nb
    cdef double rx = x - ox
    cdef double ry = y - oy
    cdef double d = hypot(rx, ry)
    cdef double lateral = radius - u
    cdef double beta, half, far, rr
    cdef int64_t lo, cnt, q
    if not (lateral > 0.0 and 2.0 * radius + u <= d):
        return False
    beta = atan2(ry, rx) - oth
    half = asin(_min(1.0, _max(lateral, 0.0) / _max(d, 1e-12)))
    lo = <int64_t>ceil((beta - half) / step)
    cnt = <int64_t>floor((beta + half) / step) - lo + 1
    if cnt < 0:
        cnt = 0
    if cnt > nb:
        cnt = nb
    far = d + u + 0.5 * radius + 3.0 * (noise * d + floor_)
    for q in range(cnt):
        rr = ranges[row, _mod(lo + q, nb)]
        if isfinite(rr) and rr > far:
            return True
    return False


@cython.cdivision(True)
cdef bint hint_one_c(
    const double[:, ::1] ranges, Py_ssize_t row, double ox, double oy, double oth,
    double x, double y, double radius, double noise, double floor_, double margin,
) noexcept nogil:
    cdef Py_ssize_t nb = ranges.shape[1]
    cdef double step = 2.0 * M_PI / <double>nb
    cdef double rx = x - ox
    cdef double ry = y - oy
    cdef double d = hypot(rx, ry)
    cdef double beta = atan2(ry, rx) - oth
    cdef int64_t k = <int64_t>rint(beta / step)
    cdef double off = fabs(_wrap(beta - <double>k * step))
    cdef double rr = ranges[row, _mod(k, nb)]
    cdef double far = d + radius + 3.0 * (noise * d + floor_)
    cdef double frac
    cdef bint hint = d * sin(off) <= radius - margin and 2.0 * radius + margin <= d
    hint = hint and isfinite(rr) and rr > far + margin
    if hint and margin > 0.0:
        # math.floor gives an integer: the same double for every finite quotient
        frac = beta / step - <double>(<int64_t>floor(beta / step))
        hint = fabs(frac - 0.5) > 1e-6
    return hint


cdef bint says_free_c(
    const double[:, ::1] ranges, Py_ssize_t row, double ox, double oy, double oth,
    double x, double y, double u, double radius, double noise, double floor_,
    bint strict, double margin,
) noexcept nogil:
    if strict:
        return free_one_c(ranges, row, ox, oy, oth, x, y, u, radius, noise, floor_)
    return hint_one_c(ranges, row, ox, oy, oth, x, y, radius, noise, floor_, margin)


cdef void free_pairs_c(
    const double[:, ::1] ranges, const int64_t[::1] scanner, const double[:, ::1] pose,
    const double[:, ::1] pts, const double[::1] unc, double radius, double noise,
    double floor_, bint strict, double margin, unsigned char[::1] out,
) noexcept nogil:
    cdef Py_ssize_t i
    for i in range(pts.shape[0]):
        out[i] = says_free_c(
            ranges, scanner[i], pose[i, 0], pose[i, 1], pose[i, 2], pts[i, 0], pts[i, 1],
            unc[i], radius, noise, floor_, strict, margin,
        )


cdef void free_any_c(
    const double[:, ::1] ranges, const int64_t[::1] scanner, const double[:, ::1] pose,
    const double[:, ::1] pts, const double[::1] unc, double radius, double noise,
    double floor_, bint strict, double margin, unsigned char[::1] out,
) noexcept nogil:
    cdef Py_ssize_t i, t
    for i in range(pts.shape[0]):
        out[i] = 0
        if strict and not radius - unc[i] > 0.0:
            continue  # no beam hits a robot anywhere within unc of the point: no proof
        for t in range(scanner.shape[0]):
            if says_free_c(
                ranges, scanner[t], pose[t, 0], pose[t, 1], pose[t, 2], pts[i, 0], pts[i, 1],
                unc[i], radius, noise, floor_, strict, margin,
            ):
                out[i] = 1
                break


cdef void beams_through_references_c(
    const double[:, ::1] ranges, Py_ssize_t j, const int64_t[::1] h_r,
    const int64_t[::1] q_r, const double[:, ::1] pose, const double[::1] dtheta,
    const double[::1] g_ac, const double[:, ::1] ref_xy, const double[::1] ref_g,
    const int64_t[::1] bound, double radius, double noise, double floor_, double margin,
    unsigned char[::1] proved, int64_t[::1] hints,
) noexcept nogil:
    cdef Py_ssize_t n = h_r.shape[0], i = 0, e, t, h, q
    cdef double px, py, th, d_un, u_un, a, b, c
    cdef int64_t cnt
    for h in range(pose.shape[0]):
        proved[h] = 0
        hints[h] = 0
    while i < n:
        h = h_r[i]
        e = i
        while e < n and h_r[e] == h:
            e += 1
        px = pose[h, 0]
        py = pose[h, 1]
        th = pose[h, 2]
        for t in range(i, e):
            q = q_r[t]
            d_un = hypot(ref_xy[q, 0] - px, ref_xy[q, 1] - py)
            a = ref_g[q]
            b = d_un * dtheta[h]
            c = g_ac[h]
            u_un = sqrt(a * a + b * b + c * c)
            if free_one_c(
                ranges, j, px, py, th, ref_xy[q, 0], ref_xy[q, 1],
                u_un * (1.0 + margin) + margin, radius, noise, floor_,
            ):
                proved[h] = 1
                break
        if not proved[h]:
            cnt = 0
            for t in range(i, e):
                if cnt >= bound[h]:
                    break
                q = q_r[t]
                if hint_one_c(
                    ranges, j, px, py, th, ref_xy[q, 0], ref_xy[q, 1],
                    radius, noise, floor_, margin,
                ):
                    cnt += 1
            hints[h] = cnt
        i = e


@cython.cdivision(True)
cdef tuple pairs_within_c(
    const double[::1] px, const double[::1] py, const double[:, ::1] refs, double radius
):
    cdef Py_ssize_t n_r = refs.shape[0], n_p = px.shape[0]
    cdef Py_ssize_t q, i, k, nx, ny, cx, cy, gx, gy, m = 0, cap = 16
    cdef double x, y, x0, y0, x1, y1, cell
    if n_r == 0 or n_p == 0 or not radius >= 0.0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    x0 = y0 = INFINITY
    x1 = y1 = -INFINITY
    for q in range(n_r):
        x = refs[q, 0]
        y = refs[q, 1]
        if isfinite(x) and isfinite(y):
            x0 = _min(x0, x)
            y0 = _min(y0, y)
            x1 = _max(x1, x)
            y1 = _max(y1, y)
    if not x0 <= x1:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    # at most 256 cells a side, and a little wider than the radius, so a pair within it
    # is never more than one cell apart, however the divisions round
    cell = _max(_max(_max(radius, (x1 - x0) / 256.0), (y1 - y0) / 256.0), 1e-9) * (1.0 + 1e-6)
    nx = <Py_ssize_t>((x1 - x0) / cell) + 1
    ny = <Py_ssize_t>((y1 - y0) / cell) + 1
    head_a = np.full(nx * ny, -1, np.int64)
    nxt_a = np.full(n_r, -1, np.int64)
    cdef int64_t[::1] head = head_a
    cdef int64_t[::1] nxt = nxt_a
    for q in range(n_r - 1, -1, -1):
        x = refs[q, 0]
        y = refs[q, 1]
        if isfinite(x) and isfinite(y):
            k = (min(<Py_ssize_t>((x - x0) / cell), nx - 1) * ny
                 + min(<Py_ssize_t>((y - y0) / cell), ny - 1))
            nxt[q] = head[k]
            head[k] = q
    out_p_a = np.empty(cap, np.int64)
    out_q_a = np.empty(cap, np.int64)
    cdef int64_t[::1] out_p = out_p_a
    cdef int64_t[::1] out_q = out_q_a
    for i in range(n_p):
        x = px[i]
        y = py[i]
        if not (x0 - cell <= x <= x1 + cell and y0 - cell <= y <= y1 + cell):
            continue  # also NaN: no ref within radius
        cx = <Py_ssize_t>((x - x0) / cell + 1.0) - 1  # floor, for x a little left of x0 too
        cy = <Py_ssize_t>((y - y0) / cell + 1.0) - 1
        for gx in range(max(cx - 1, 0), min(cx + 2, nx)):
            for gy in range(max(cy - 1, 0), min(cy + 2, ny)):
                q = head[gx * ny + gy]
                while q >= 0:
                    if hypot(x - refs[q, 0], y - refs[q, 1]) <= radius:
                        if m == cap:
                            cap *= 2
                            out_p_a = np.concatenate((out_p_a, np.empty(m, np.int64)))
                            out_q_a = np.concatenate((out_q_a, np.empty(m, np.int64)))
                            out_p = out_p_a
                            out_q = out_q_a
                        out_p[m] = i
                        out_q[m] = q
                        m += 1
                    q = nxt[q]
    return out_p_a[:m].copy(), out_q_a[:m].copy()


# --------------------------------------------------------------------------- refinement


cdef inline double _dot(const double* x, const double* y, int n) noexcept nogil:
    """numpy's ``x @ y`` of two contiguous vectors: ddot, added to 0."""
    cdef int one = 1
    return 0.0 + ddot(&n, <double*>x, &one, <double*>y, &one)


@cython.cdivision(True)
cdef int refine_c(
    double* p, const double* w_b, const double* s_b, Py_ssize_t nb, const double* pm,
    const double* q, const double* s_s, Py_ssize_t ns, double radius, double* res_out,
    double* work, int* iwork, int lwork,
) except -1 nogil:
    """`identification._refine`'s weighted least squares of a pose ``p`` (3, in place,
    its heading not wrapped) over nb sightings of it (world points ``w_b``, sigmas
    ``s_b``) and ns sightings by it (``q`` in its frame of the robots at ``pm``, sigmas
    ``s_s``): ten Gauss-Newton steps at most, each solved as numpy's lstsq solves it
    (LAPACK dgelsd, m = 2 (nb + ns) >= 4 rows). Returns 1 with the RMS error in
    ``res_out``, or 0 when the pose wandered more than ``radius`` off (or is not
    finite). ``work`` holds 9 m + 3 + ``lwork`` doubles, ``lwork`` and ``iwork`` as
    dgelsd's workspace query asks."""
    cdef int m = <int>(2 * nb + 2 * ns), n3 = 3, one = 1, ldb, rank, info
    cdef Py_ssize_t i, r, it
    cdef double* J = work  # (m, 3) in column-major order, as LAPACK takes it
    cdef double* A = work + 3 * m
    cdef double* B = work + 6 * m
    cdef double* res = work + 7 * m
    cdef double* sv = work + 8 * m
    cdef double* err = work + 8 * m + 3
    cdef double* lw = work + 9 * m + 3
    cdef double p0x = p[0], p0y = p[1], cs, sn, d0, d1, rcond, e
    ldb = m if m > 3 else 3
    rcond = 2.220446049250313e-16 * <double>(m if m > 3 else 3)  # numpy's eps max(m, n)
    for i in range(3 * m):
        J[i] = 0.0
    for i in range(nb):
        J[2 * i] = 1.0 / s_b[i]  # column 0, row 2 i
        J[m + 2 * i + 1] = 1.0 / s_b[i]  # column 1, row 2 i + 1
    for it in range(10):
        for i in range(nb):
            res[2 * i] = (p[0] - w_b[2 * i]) / s_b[i]
            res[2 * i + 1] = (p[1] - w_b[2 * i + 1]) / s_b[i]
        cs = cos(p[2])
        sn = sin(p[2])
        for i in range(ns):
            d0 = pm[2 * i] - p[0]
            d1 = pm[2 * i + 1] - p[1]
            r = 2 * nb + 2 * i
            J[r] = -cs / s_s[i]
            J[m + r] = -sn / s_s[i]
            J[2 * m + r] = (-sn * d0 + cs * d1) / s_s[i]
            J[r + 1] = sn / s_s[i]
            J[m + r + 1] = -cs / s_s[i]
            J[2 * m + r + 1] = (-cs * d0 - sn * d1) / s_s[i]
            res[r] = (cs * d0 + sn * d1 - q[2 * i]) / s_s[i]
            res[r + 1] = (-sn * d0 + cs * d1 - q[2 * i + 1]) / s_s[i]
        for i in range(3 * m):
            A[i] = J[i]
        for i in range(m):
            B[i] = -res[i]
        dgelsd(&m, &n3, &one, A, &m, B, &ldb, sv, &rcond, &rank, lw, &lwork, iwork, &info)
        if info != 0:
            with gil:
                raise np.linalg.LinAlgError("SVD did not converge in Linear Least Squares")
        p[0] = p[0] + B[0]
        p[1] = p[1] + B[1]
        p[2] = p[2] + B[2]
        if _dot(B, B, 3) < 1e-18:
            break
    # a refinement that wanders off means the sightings disagree: keep the matched pose
    if not (isfinite(p[0]) and isfinite(p[1]) and isfinite(p[2])):
        return 0
    # (math.hypot, as the numpy code this stands for had it: `_segmentation.py_hypot`)
    if py_hypot(p[0] - p0x, p[1] - p0y) > radius:
        return 0
    for i in range(nb):
        err[i] = py_hypot(p[0] - w_b[2 * i], p[1] - w_b[2 * i + 1])
    cs = cos(p[2])
    sn = sin(p[2])
    for i in range(ns):
        d0 = pm[2 * i] - p[0]
        d1 = pm[2 * i + 1] - p[1]
        err[nb + i] = py_hypot(cs * d0 + sn * d1 - q[2 * i], -sn * d0 + cs * d1 - q[2 * i + 1])
    for i in range(nb + ns):
        e = err[i]
        err[i] = e * e
    res_out[0] = sqrt(np_mean_c(err, nb + ns))
    return 1


def refine(p0, w_b, s_b, pm, q, s_s, double radius):
    """`identification._refine`'s least squares from pose ``p0`` over the sightings of
    the robot (world points ``w_b`` (nb, 2), sigmas ``s_b``) and by it (``q`` (ns, 2) in
    its frame of the robots at ``pm``, sigmas ``s_s``): ``(pose, rms)``, the pose's
    heading not wrapped, or None when the pose wandered more than ``radius`` off."""
    p = np.array(p0, dtype=np.float64).reshape(-1)
    cdef const double[:, ::1] wv = _c_f64(w_b, 2)
    cdef const double[::1] sbv = _c_f64(s_b, 1)
    cdef const double[:, ::1] pmv = _c_f64(pm, 2)
    cdef const double[:, ::1] qv = _c_f64(q, 2)
    cdef const double[::1] ssv = _c_f64(s_s, 1)
    cdef double[::1] pv = p
    cdef Py_ssize_t nb = wv.shape[0], ns = qv.shape[0]
    cdef int m = <int>(2 * (nb + ns)), n3 = 3, one = 1, lwork = -1, ldb, rank, info, niw
    cdef double query, rcond, res = NAN
    cdef int iquery
    if pv.shape[0] != 3 or wv.shape[1] != 2 or pmv.shape[0] != ns or qv.shape[1] != 2:
        raise ValueError("refine: a pose (3), and (n, 2) sightings")
    if sbv.shape[0] != nb or ssv.shape[0] != ns or m < 3:
        raise ValueError("refine: one sigma per sighting, and two sightings at least")
    ldb = m
    rcond = 2.220446049250313e-16 * <double>m
    cdef double dummy[4]
    dgelsd(&m, &n3, &one, dummy, &m, dummy, &ldb, dummy, &rcond, &rank, &query, &lwork,
           &iquery, &info)
    lwork = <int>query
    niw = iquery if iquery > 1 else 1
    cdef double[::1] work = np.empty(lwork + 9 * m + 3)
    cdef int[::1] iwork = np.empty(niw, dtype=np.intc)
    ok = refine_c(
        &pv[0], &wv[0, 0] if nb else NULL, &sbv[0] if nb else NULL, nb, &pmv[0, 0], &qv[0, 0],
        &ssv[0], ns, radius, &res, &work[0], &iwork[0], lwork,
    )
    return (p, res) if ok else None


# --------------------------------------------------------------------------- Python


def _c_f64(a, ndim):
    out = np.ascontiguousarray(a, dtype=np.float64)
    if out.ndim != ndim:
        raise ValueError(f"expected a {ndim}-D array, got shape {out.shape}")
    return out


def _c_i64(a, ndim):
    out = np.ascontiguousarray(a, dtype=np.int64)
    if out.ndim != ndim:
        raise ValueError(f"expected a {ndim}-D array, got shape {out.shape}")
    return out


def _check_beams(const double[:, ::1] ranges):
    if ranges.shape[1] == 0:
        raise ZeroDivisionError("float division by zero")  # the beams' step, 2 pi / 0


def _free_one(ranges, row, ox, oy, oth, x, y, u, radius, noise, floor):
    """The strict test for one pair: scanner ``row`` at (ox, oy, oth), point (x, y)."""
    r = _c_f64(ranges, 2)
    _check_beams(r)
    return bool(free_one_c(r, row, ox, oy, oth, x, y, u, radius, noise, floor))


def _hint_one(ranges, row, ox, oy, oth, x, y, radius, noise, floor, margin):
    """The hint for one pair: the beam nearest the point's bearing reads beyond it."""
    r = _c_f64(ranges, 2)
    _check_beams(r)
    return bool(hint_one_c(r, row, ox, oy, oth, x, y, radius, noise, floor, margin))


def _says_free(ranges, row, o, x, y, u, radius, noise, floor, strict, margin):
    """One pair's proof (``strict``) or hint, scanner ``row`` at pose ``o``."""
    r = _c_f64(ranges, 2)
    _check_beams(r)
    return bool(
        says_free_c(r, row, o[0], o[1], o[2], x, y, u, radius, noise, floor, strict, margin)
    )


def _pair_args(ranges, scanner, pose, pts, unc):
    r = _c_f64(ranges, 2)
    s = _c_i64(scanner, 1)
    p = _c_f64(pose, 2)
    q = _c_f64(pts, 2)
    u = _c_f64(unc, 1)
    if q.shape[0] and (r.shape[1] == 0):
        _check_beams(r)
    return r, s, p, q, u


def free_pairs(ranges, scanner, pose, pts, unc, radius, noise, floor, strict, margin):
    """`identification._Context.free_pairs` pair by pair: with ``strict``, does one of
    the beams that would hit a robot anywhere within ``unc[i]`` of ``pts[i]`` read
    clearly beyond it? Otherwise the hint: the beam nearest the point's bearing reads
    clearly beyond it, by ``margin`` against it, and (with ``margin`` > 0) the point is
    not halfway between two beams."""
    r, s, p, q, u = _pair_args(ranges, scanner, pose, pts, unc)
    out = np.zeros(q.shape[0], np.bool_)
    free_pairs_c(r, s, p, q, u, radius, noise, floor, strict, margin, out.view(np.uint8))
    return out


def free_any(ranges, scanner, pose, pts, unc, radius, noise, floor, strict, margin):
    """Per point, whether any of the scanners ``scanner`` (at ``pose``) proves it empty
    (or hints so): `free_pairs` over every (scanner, point) pair, then any over the
    scanners, stopping at the first that says so."""
    r, s, p, q, u = _pair_args(ranges, scanner, pose, pts, unc)
    out = np.zeros(q.shape[0], np.bool_)
    free_any_c(r, s, p, q, u, radius, noise, floor, strict, margin, out.view(np.uint8))
    return out


def beams_through_references(
    ranges, j, h_r, q_r, pose, dtheta, g_ac, ref_xy, ref_g, bound, radius, noise, floor,
    margin,
):
    """Robot j's beams, from each hypothesised pose ``pose[h]``, against the reference
    robots no claim of hypothesis h can match: the pairs (``h_r``, ``q_r``), grouped by
    h (``h_r`` non-decreasing), as `identification._not_refuted` tests them.

    Returns (proved, hints), one entry per hypothesis: whether one reference is proven
    empty (the strict `free_pairs`, its bound widened by ``margin``), and, for the
    hypotheses not so refuted, how many references the nearest beam hints empty (the
    loose `free_pairs` with ``margin``), counted no further than ``bound[h]``: the
    caller only asks whether the bound drops below 1, which the full count and the
    capped one answer alike. A pair's bound is sqrt(g_q^2 + (d dtheta_h)^2 + g_ac_h^2),
    d the distance from the hypothesised position to the reference."""
    r = _c_f64(ranges, 2)
    hr = _c_i64(h_r, 1)
    if hr.shape[0]:
        _check_beams(r)
    pz = _c_f64(pose, 2)
    proved = np.zeros(pz.shape[0], np.bool_)
    hints = np.zeros(pz.shape[0], np.int64)
    beams_through_references_c(
        r, j, hr, _c_i64(q_r, 1), pz, _c_f64(dtheta, 1), _c_f64(g_ac, 1), _c_f64(ref_xy, 2),
        _c_f64(ref_g, 1), _c_i64(bound, 1), radius, noise, floor, margin,
        proved.view(np.uint8), hints,
    )
    return proved, hints


def pairs_within(px, py, refs, radius):
    """Every (point index, row of ``refs``) pair with ``hypot(px - x, py - y) <= radius``,
    point by point and, for each point, in no particular order of ``refs``: the points
    are looked up in a grid of cells at least ``radius`` wide over ``refs``. Points or
    refs that are not finite pair with nothing."""
    return pairs_within_c(_c_f64(px, 1), _c_f64(py, 1), _c_f64(refs, 2), radius)
