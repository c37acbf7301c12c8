# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""Identification's free-space tests in compiled loops: does a sweep prove (or hint)
that a point is empty, pair by pair or over many scanners at once; the hypotheses'
beams through the reference robots; and the (point, reference) pairs within a radius.

`identification` calls these; the cores (``*_c``, declared in ``_identification.pxd``)
take C-contiguous buffers. The floating-point operations are those of the numpy
expressions they stand for, in the same order, with the engine's hypot, atan2, asin and
sin (``pf_math.h``), sqrt (the build turns off contraction into fused multiply-adds).
"""

import numpy as np

cimport cython
cimport numpy as cnp
from libc.math cimport (
    INFINITY, M_PI, NAN, ceil, copysign, fabs, floor, fmod, isfinite, rint, sqrt,
)
from libc.stdint cimport int64_t

from polyform_gui.core._pfmath cimport (
    pf_asin as asin,
    pf_atan2 as atan2,
    pf_cos as cos,
    pf_hypot as hypot,
    pf_sin as sin,
    pf_tanh as tanh,
)
from polyform_gui.core._linalg cimport dot, lstsq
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
    """``x @ y`` of two contiguous vectors, added left to right."""
    return dot(x, 1, y, 1, n)


@cython.cdivision(True)
cdef int refine_c(
    double* p, const double* w_b, const double* s_b, Py_ssize_t nb, const double* pm,
    const double* q, const double* s_s, Py_ssize_t ns, double radius, double* res_out,
    double* work, int* iwork, int lwork,
) except -1 nogil:
    """`identification._refine`'s weighted least squares of a pose ``p`` (3, in place,
    its heading not wrapped) over nb sightings of it (world points ``w_b``, sigmas
    ``s_b``) and ns sightings by it (``q`` in its frame of the robots at ``pm``, sigmas
    ``s_s``): ten Gauss-Newton steps at most, each the minimal-norm least-squares step
    with numpy's lstsq's cut-off (`_linalg.lstsq`, a one-sided Jacobi SVD in a fixed
    order, m = 2 (nb + ns) >= 4 rows). Returns 1 with the RMS error in ``res_out``, or
    0 when the pose wandered more than ``radius`` off (or is not finite). ``work``
    holds 9 m + 3 doubles (``iwork`` and ``lwork``: unused, kept for the callers)."""
    cdef int m = <int>(2 * nb + 2 * ns), rank
    cdef Py_ssize_t i, r, it
    cdef double* J = work  # (m, 3) in column-major order
    cdef double* A = work + 3 * m
    cdef double* B = work + 6 * m
    cdef double* res = work + 7 * m
    cdef double* sv = work + 8 * m
    cdef double* err = work + 8 * m + 3
    cdef double p0x = p[0], p0y = p[1], cs, sn, d0, d1, rcond, e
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
        rank = lstsq(A, m, 3, B, rcond, sv)
        if rank < 0:
            with gil:
                raise np.linalg.LinAlgError("SVD did not converge in Linear Least Squares")
        p[0] = p[0] + sv[0]
        p[1] = p[1] + sv[1]
        p[2] = p[2] + sv[2]
        if _dot(sv, sv, 3) < 1e-18:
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
    cdef int m = <int>(2 * (nb + ns))
    cdef double res = NAN
    if pv.shape[0] != 3 or wv.shape[1] != 2 or pmv.shape[0] != ns or qv.shape[1] != 2:
        raise ValueError("refine: a pose (3), and (n, 2) sightings")
    if sbv.shape[0] != nb or ssv.shape[0] != ns or m < 3:
        raise ValueError("refine: one sigma per sighting, and two sightings at least")
    cdef double[::1] work = np.empty(9 * m + 3)
    cdef int iwork = 0
    ok = refine_c(
        &pv[0], &wv[0, 0] if nb else NULL, &sbv[0] if nb else NULL, nb, &pmv[0, 0], &qv[0, 0],
        &ssv[0], ns, radius, &res, &work[0], &iwork, 0,
    )
    return (p, res) if ok else None


# --------------------------------------------------------------------------- hypotheses

cdef inline double py_square(double x) noexcept nogil:
    """x squared, by one correctly rounded product (not the C library's pow, whose
    last bit differs from the product's in about one square in a thousand, and between
    glibc's code for CPUs with and without FMA)."""
    return x * x


cdef inline double _np_min(double a, double b) noexcept nogil:
    """numpy's minimum(a, b): a NaN either side wins."""
    if a != a or b != b:
        return NAN
    return b if b < a else a


@cython.cdivision(True)
cdef inline int64_t _free_count(
    const double[:, ::1] ranges, const int64_t[::1] scanner, const double[:, ::1] spose,
    const double* px, const double* py, const double* unc, Py_ssize_t n, double radius,
    double noise, double floor_, bint strict, bint first,
) noexcept nogil:
    """How many of the n points (px, py; bounds unc) any scanner proves (or hints)
    empty, as `free_any_c` decides each; with ``first``, 1 at the first such point."""
    cdef Py_ssize_t i, t
    cdef int64_t count = 0
    for i in range(n):
        if strict and not radius - unc[i] > 0.0:
            continue
        for t in range(scanner.shape[0]):
            if says_free_c(
                ranges, scanner[t], spose[t, 0], spose[t, 1], spose[t, 2], px[i], py[i],
                unc[i], radius, noise, floor_, strict, 0.0,
            ):
                count += 1
                break
        if first and count:
            return 1
    return count


@cython.cdivision(True)
def evaluate(
    const double[:, ::1] ranges, const int64_t[::1] offset, const double[:, ::1] cen,
    const double[::1] dist, const double[::1] bear, const double[::1] lat,
    const double[::1] gate, const unsigned char[::1] partial, const int64_t[::1] known,
    const double[:, ::1] known_pose, const double[:, ::1] spot_xy, const double[::1] spot_g,
    Py_ssize_t si, Py_ssize_t j, Py_ssize_t a, Py_ssize_t c, Py_ssize_t k, double radius,
    double noise, double floor_,
):
    """`identification._evaluate`: score "j is at spot si, seen as anchor a's cluster c;
    j's cluster k is a" from the per-cluster values of every view end to end (robot i's
    from ``offset[i]``), the placed robots ``known`` (their poses ``known_pose``) and the
    spots. ``(score, quality, pose, residual, weak)``, or None when free space refutes it
    or its score is below 1. The same arithmetic as the numpy it stands for: math.hypot
    where that had it (`_segmentation.py_hypot`), the engine's (``pf_math.h``) elsewhere, a square
    by one product."""
    cdef Py_ssize_t n_k = known.shape[0], n_s = spot_xy.shape[0]
    cdef Py_ssize_t oa = offset[a] + c, oj = offset[j], mj = offset[j + 1] - offset[j]
    cdef Py_ssize_t M = mj - 1 if mj > 0 else 0, R, i, p, q, t, b, n_err, n_probe
    cdef Py_ssize_t row_a = -1
    cdef double pa0, pa1, pa2, u_d, q_d, theta, dirw, dd, px, py, cs, sn, g_ac, g_ac2
    cdef double dtheta, r15 = 1.5 * radius, e, best, res, x, y
    cdef int64_t matched_n = 0, odd, missed = 0, score
    for i in range(n_k):
        if known[i] == a:
            row_a = i
    if row_a < 0:
        raise ValueError(f"anchor {a} is not among the placed robots")
    pa0 = known_pose[row_a, 0]
    pa1 = known_pose[row_a, 1]
    pa2 = known_pose[row_a, 2]
    u_d = dist[oa]
    q_d = dist[oj + k]
    theta = _wrap(pa2 + bear[oa] - bear[oj + k] + M_PI)  # reciprocal bearings
    dirw = pa2 + bear[oa]
    dd = 0.5 * (u_d + q_d)  # both ends measured the same centre distance (eq. 10)
    px = pa0 + dd * cos(dirw)
    py = pa1 + dd * sin(dirw)
    g_ac = gate[oa]
    g_ac2 = py_square(g_ac)
    dtheta = py_hypot(lat[oa], lat[oj + k]) / (1e-9 if 1e-9 > u_d else u_d)
    # j's other sightings in the arena under this pose (`_Context.world`), their bounds
    wj_a = np.empty((M + 1, 2))
    unc_a = np.empty(M + 1)
    cdef double[:, ::1] wj = wj_a
    cdef double[::1] unc = unc_a
    cs = cos(theta)
    sn = sin(theta)
    p = 0
    for i in range(mj):
        if i == k:
            continue
        wj[p, 0] = px + cs * cen[oj + i, 0] - sn * cen[oj + i, 1]
        wj[p, 1] = py + sn * cen[oj + i, 0] + cs * cen[oj + i, 1]
        e = dist[oj + i] * dtheta
        unc[p] = sqrt(gate[oj + i] * gate[oj + i] + e * e + g_ac2)
        p += 1
    # references: placed robots but the anchor, then the spots but si
    R = (n_k - 1) + (n_s - 1)
    ref_a = np.empty((R if R > 0 else 0, 2))
    refg_a = np.empty(R if R > 0 else 0)
    cdef double[:, ::1] ref = ref_a
    cdef double[::1] ref_g = refg_a
    t = 0
    for i in range(n_k):
        if i != row_a:
            ref[t, 0] = known_pose[i, 0]
            ref[t, 1] = known_pose[i, 1]
            ref_g[t] = 0.5 * radius
            t += 1
    for i in range(n_s):
        if i != si:
            ref[t, 0] = spot_xy[i, 0]
            ref[t, 1] = spot_xy[i, 1]
            ref_g[t] = spot_g[i]
            t += 1
    used_a = np.zeros(R if R > 0 else 0, np.uint8)
    matched_a = np.zeros(M + 1, np.uint8)
    err_a = np.empty(M + 1)
    cdef unsigned char[::1] used = used_a
    cdef unsigned char[::1] matched = matched_a
    cdef double[::1] err = err_a
    cdef double[:, ::1] dmat
    cdef double[:, ::1] ratio
    cdef double[::1] rmin
    cdef const int64_t[::1] order
    err[0] = u_d - q_d
    n_err = 1
    if M and R:
        dmat_a = np.empty((M, R))
        ratio_a = np.empty((M, R))
        rmin_a = np.empty(M)
        dmat = dmat_a
        ratio = ratio_a
        rmin = rmin_a
        for p in range(M):
            for q in range(R):
                dmat[p, q] = hypot(wj[p, 0] - ref[q, 0], wj[p, 1] - ref[q, 1])
                ratio[p, q] = dmat[p, q] / _np_min(
                    r15, sqrt(unc[p] * unc[p] + ref_g[q] * ref_g[q])
                )
            best = ratio[p, 0]  # numpy's min: a NaN wins
            for q in range(1, R):
                if best != best:
                    break
                x = ratio[p, q]
                if x != x or x < best:
                    best = x
            rmin[p] = best
        # the claims, surest first (numpy's argsort, ties as it breaks them)
        order = np.ascontiguousarray(np.argsort(rmin_a), dtype=np.int64)
        for i in range(M):
            p = order[i]
            b = 0
            best = INFINITY if used[0] else ratio[p, 0]
            if best == best:
                for q in range(1, R):
                    x = INFINITY if used[q] else ratio[p, q]
                    if x != x:
                        b = q
                        break
                    if x < best:
                        best = x
                        b = q
            if not used[b] and ratio[p, b] <= 1.0:
                used[b] = 1
                matched[p] = 1
                matched_n += 1
                err[n_err] = dmat[p, b]
                n_err += 1
    # Free space: what j claims must not be where a placed robot's beams went through
    # (j's spot last), and j's beams must not go through a robot already seen
    pr_x = np.empty(M + 1)
    pr_y = np.empty(M + 1)
    pr_u = np.empty(M + 1)
    cdef double[::1] prx = pr_x, pry = pr_y, pru = pr_u
    n_probe = 0
    for p in range(M):
        if not matched[p]:
            prx[n_probe] = wj[p, 0]
            pry[n_probe] = wj[p, 1]
            pru[n_probe] = unc[p]
            n_probe += 1
    prx[n_probe] = px
    pry[n_probe] = py
    pru[n_probe] = g_ac
    if _free_count(ranges, known, known_pose, &prx[0], &pry[0], &pru[0], n_probe + 1, radius,
                   noise, floor_, True, True):
        return None
    un_x = np.empty(R + 1)
    un_y = np.empty(R + 1)
    un_u = np.empty(R + 1)
    cdef double[::1] unx = un_x, uny = un_y, unu = un_u
    cdef Py_ssize_t n_un = 0
    for q in range(R):
        if not used[q]:
            unx[n_un] = ref[q, 0]
            uny[n_un] = ref[q, 1]
            e = hypot(ref[q, 0] - px, ref[q, 1] - py) * dtheta
            unu[n_un] = sqrt(ref_g[q] * ref_g[q] + e * e + g_ac2)
            n_un += 1
    cdef int64_t[::1] jj = np.array([j], dtype=np.int64)
    jpose_a = np.array([[px, py, theta]])
    cdef double[:, ::1] jpose = jpose_a
    if n_un and _free_count(ranges, jj, jpose, &unx[0], &uny[0], &unu[0], n_un, radius,
                            noise, floor_, True, True):
        return None
    # Softer evidence against: claims where some placed robot's nearest beam went past,
    # and robots already seen where j's nearest beam went past
    odd = _free_count(ranges, known, known_pose, &prx[0], &pry[0], &pru[0], n_probe, radius,
                      noise, floor_, False, False)
    if n_un:
        missed = _free_count(ranges, jj, jpose, &unx[0], &uny[0], &unu[0], n_un, radius,
                             noise, floor_, False, False)
    score = 1 + matched_n - odd - missed
    if score < 1:
        return None
    for i in range(n_err):
        e = err[i]
        err[i] = e * e
    res = sqrt(np_mean_c(&err[0], n_err))
    return (
        int(score), res / (1e-9 if 1e-9 > g_ac else g_ac), (px, py, theta), res,
        bool(partial[oa] or partial[oj + k]),
    )


# --------------------------------------------------------------------------- pruning


cdef inline void _hyp_pose(
    const double[:, ::1] pose_tab, const int64_t[::1] offset, const double[::1] dist,
    const double[::1] bear, Py_ssize_t j, Py_ssize_t a, Py_ssize_t c, Py_ssize_t k,
    bint wrap, double* out,
) noexcept nogil:
    """The pose "j's cluster k is anchor a, seen as a's cluster c" gives j (eqs. 10-11):
    x, y, heading (wrapped to [-pi, pi) with ``wrap``), as the numpy of
    `identification._could_corroborate` and `_not_refuted` computes it."""
    cdef Py_ssize_t oa = offset[a] + c
    cdef double d = 0.5 * (dist[oa] + dist[offset[j] + k])
    cdef double dirw = pose_tab[a, 2] + bear[oa]
    out[2] = pose_tab[a, 2] + bear[oa] - bear[offset[j] + k] + M_PI
    if wrap:
        out[2] = _wrap(out[2])
    out[0] = pose_tab[a, 0] + d * cos(dirw)
    out[1] = pose_tab[a, 1] + d * sin(dirw)


def could_corroborate(
    const int64_t[::1] offset, const double[:, ::1] cen, const double[::1] dist,
    const double[::1] bear, const double[:, ::1] pose_tab, Py_ssize_t j,
    const int64_t[::1] a_i, const int64_t[::1] c_i, const int64_t[::1] k_i,
    const double[:, ::1] refs, double radius,
):
    """`identification._could_corroborate`: for each hypothesis (anchor a_i, its cluster
    c_i, j's cluster k_i) of follower j, could one of j's other clusters, carried into the
    arena with the pose it implies, land within 1.5 r of one of ``refs``?"""
    cdef Py_ssize_t H = a_i.shape[0], oj = offset[j], m = offset[j + 1] - offset[j]
    cdef Py_ssize_t h, i, t, n
    cdef double pose[3]
    cdef double cs, sn, lim = 1.5 * radius
    out_a = np.zeros(H, dtype=np.bool_)
    cdef unsigned char[::1] out = out_a.view(np.uint8)
    if H == 0 or m == 0 or refs.shape[0] == 0:
        return out_a
    wx_a = np.empty(H * m)
    wy_a = np.empty(H * m)
    cdef double[::1] wx = wx_a, wy = wy_a
    for h in range(H):
        _hyp_pose(pose_tab, offset, dist, bear, j, a_i[h], c_i[h], k_i[h], False, pose)
        cs = cos(pose[2])
        sn = sin(pose[2])
        for i in range(m):
            wx[h * m + i] = pose[0] + cs * cen[oj + i, 0] - sn * cen[oj + i, 1]
            wy[h * m + i] = pose[1] + sn * cen[oj + i, 0] + cs * cen[oj + i, 1]
    # the candidates of a grid lookup a hair wider, decided exactly
    p_a, q_a = pairs_within_c(wx, wy, refs, lim * (1.0 + 1e-6) + 1e-6)
    cdef const int64_t[::1] p = p_a, q = q_a
    for t in range(p.shape[0]):
        h = p[t] // m
        i = p[t] - h * m
        if i != k_i[h] and hypot(wx[p[t]] - refs[q[t], 0], wy[p[t]] - refs[q[t], 1]) <= lim:
            out[h] = 1  # cluster k is the anchor itself
    return out_a


cdef inline bint _is_ref(
    Py_ssize_t q, Py_ssize_t h, const int64_t[::1] known, const int64_t[::1] a_i,
    const int64_t[::1] si_i, Py_ssize_t n_k,
) noexcept nogil:
    """Is reference q one for hypothesis h (not its anchor, not its own spot)?"""
    if q < n_k:
        return known[q] != a_i[h]
    return q - n_k != si_i[h]


cdef inline bint _proves_any(
    const double[:, ::1] ranges, const int64_t[::1] known, const double[:, ::1] known_pose,
    double x, double y, double u, double radius, double noise, double floor_,
) noexcept nogil:
    """`free_any_c` strict for one point: does a placed robot's sweep prove it empty?"""
    cdef Py_ssize_t t
    if not radius - u > 0.0:
        return False  # no beam hits a robot anywhere within u of the point: no proof
    for t in range(known.shape[0]):
        if free_one_c(ranges, known[t], known_pose[t, 0], known_pose[t, 1], known_pose[t, 2],
                      x, y, u, radius, noise, floor_):
            return True
    return False


@cython.cdivision(True)
cdef void _near_pairs(
    p_a, q_a, const double[::1] wx, const double[::1] wy, const double[::1] unc,
    const double[:, ::1] ref, const double[::1] ref_g, const int64_t[::1] known,
    const int64_t[::1] a_i, const int64_t[::1] si_i, const int64_t[::1] k_i, Py_ssize_t m,
    Py_ssize_t n_k, Py_ssize_t n_ref, double lim, double wide, double margin,
    unsigned char[::1] claim_near, unsigned char[::1] ref_near,
):
    """Marks the claims (h, i) and references (h, q) of the candidate pairs (flat claim
    index p, reference q) that lie within tolerance of each other (widened)."""
    cdef const int64_t[::1] p = p_a, q = q_a
    cdef Py_ssize_t t, h, i, r
    cdef double gap, tol
    for t in range(p.shape[0]):
        h = p[t] // m
        i = p[t] - h * m
        r = q[t]
        if i == k_i[h] or not _is_ref(r, h, known, a_i, si_i, n_k):
            continue  # cluster k is the anchor itself; r is no reference of h
        gap = hypot(wx[p[t]] - ref[r, 0], wy[p[t]] - ref[r, 1])
        tol = _np_min(lim, sqrt(unc[p[t]] * unc[p[t]] + ref_g[r] * ref_g[r]))
        if gap <= tol * wide + margin:
            claim_near[p[t]] = 1
            ref_near[h * n_ref + r] = 1


@cython.cdivision(True)
def not_refuted(
    const double[:, ::1] ranges, const int64_t[::1] offset, const double[:, ::1] cen,
    const double[::1] dist, const double[::1] bear, const double[::1] lat,
    const double[::1] gate, const double[:, ::1] pose_tab, const int64_t[::1] known,
    const double[:, ::1] known_pose, const double[:, ::1] spot_xy, const double[::1] spot_g,
    Py_ssize_t j, const int64_t[::1] si_i, const int64_t[::1] a_i, const int64_t[::1] c_i,
    const int64_t[::1] k_i, double radius, double noise, double floor_, double margin,
):
    """`identification._not_refuted`'s test, for follower j's hypotheses h (spot si_i,
    anchor a_i, its cluster c_i, j's cluster k_i) at once: which ones free space refutes
    (True), every bound widened by ``margin``. A claim of j farther than its tolerance
    from every reference cannot be matched, and a reference farther than every claim's
    cannot be used: a placed robot's beams proving such a claim (or j's spot) empty
    refute h, and so do j's beams proving such a reference empty; and h goes when its
    best possible score, 1 + min(matchable claims, usable references) - the lone claims
    a placed robot's nearest beam went past - the lone references j's nearest beam went
    past, is below 1. The proofs and hints are `free_one_c` and `hint_one_c`."""
    cdef Py_ssize_t H = a_i.shape[0], oj = offset[j], m = offset[j + 1] - offset[j]
    cdef Py_ssize_t n_k = known.shape[0], n_ref = n_k + spot_xy.shape[0]
    cdef Py_ssize_t h, i, t, q, e, oa, cnt
    cdef double cs, sn, dt, u, g, x, tol, lim = 1.5 * radius, d_un, b, u_un
    cdef double wide = 1.0 + margin
    cdef bint proved
    cdef int64_t can_claim, can_ref, hints, odd
    refuted_a = np.zeros(H, dtype=np.bool_)
    cdef unsigned char[::1] refuted = refuted_a.view(np.uint8)
    if H == 0:
        return refuted_a
    hp_a = np.empty((H, 3))
    dth_a = np.empty(H)
    gac_a = np.empty(H)
    wx_a = np.empty(H * m + 1)
    wy_a = np.empty(H * m + 1)
    unc_a = np.empty(H * m + 1)
    ref_a = np.empty((n_ref, 2))
    refg_a = np.empty(n_ref)
    cn_a = np.zeros(H * m + 1, np.uint8)  # claim (h, i) within tolerance of a reference
    rn_a = np.zeros(H * n_ref + 1, np.uint8)  # reference (h, q) within a claim's
    bound_a = np.empty(H, np.int64)
    cdef double[:, ::1] hp = hp_a, ref = ref_a
    cdef double[::1] dth = dth_a, gac = gac_a, wx = wx_a, wy = wy_a, unc = unc_a, ref_g = refg_a
    cdef unsigned char[::1] claim_near = cn_a, ref_near = rn_a
    cdef int64_t[::1] bound = bound_a
    cdef double pose[3]
    for h in range(H):
        _hyp_pose(pose_tab, offset, dist, bear, j, a_i[h], c_i[h], k_i[h], True, pose)
        hp[h, 0] = pose[0]
        hp[h, 1] = pose[1]
        hp[h, 2] = pose[2]
        oa = offset[a_i[h]] + c_i[h]
        x = dist[oa]
        dth[h] = hypot(lat[oa], lat[oj + k_i[h]]) / (x if x >= 1e-9 or x != x else 1e-9)
        g = gate[oa]
        gac[h] = g
        cs = cos(pose[2])
        sn = sin(pose[2])
        for i in range(m):
            wx[h * m + i] = pose[0] + cs * cen[oj + i, 0] - sn * cen[oj + i, 1]
            wy[h * m + i] = pose[1] + sn * cen[oj + i, 0] + cs * cen[oj + i, 1]
            b = dist[oj + i] * dth[h]
            unc[h * m + i] = sqrt(gate[oj + i] * gate[oj + i] + b * b + g * g)
    # references: placed robots (but the anchor), then spots (but the hypothesis's own)
    for q in range(n_k):
        ref[q, 0] = known_pose[q, 0]
        ref[q, 1] = known_pose[q, 1]
        ref_g[q] = 0.5 * radius
    for q in range(n_ref - n_k):
        ref[n_k + q, 0] = spot_xy[q, 0]
        ref[n_k + q, 1] = spot_xy[q, 1]
        ref_g[n_k + q] = spot_g[q]
    if m and n_ref:
        p_a, q_a = pairs_within_c(
            wx_a[: H * m], wy_a[: H * m], ref, (lim * wide + margin) * (1.0 + 1e-6) + 1e-6
        )
        _near_pairs(p_a, q_a, wx, wy, unc, ref, ref_g, known, a_i, si_i, k_i, m, n_k, n_ref,
                    lim, wide, margin, claim_near, ref_near)
    for h in range(H):
        can_claim = 0
        for i in range(m):
            can_claim += claim_near[h * m + i]
        can_ref = 0
        for q in range(n_ref):
            can_ref += ref_near[h * n_ref + q]
        bound[h] = 1 + (can_claim if can_claim < can_ref else can_ref)
    # placed robots' beams through j's spot or its lone claims: one proof refutes
    for h in range(H):
        if _proves_any(ranges, known, known_pose, hp[h, 0], hp[h, 1], gac[h] * wide + margin,
                       radius, noise, floor_):
            refuted[h] = 1
            continue
        for i in range(m):
            if i != k_i[h] and not claim_near[h * m + i] and _proves_any(
                ranges, known, known_pose, wx[h * m + i], wy[h * m + i],
                unc[h * m + i] * wide + margin, radius, noise, floor_,
            ):
                refuted[h] = 1
                break
    # j's beams, from the hypothesised pose, through a reference no claim can match: one
    # proof refutes; the hints are counted no further than the bound
    # (`beams_through_references_c`, pair by pair)
    for h in range(H):
        if refuted[h]:
            continue
        proved = False
        for q in range(n_ref):
            if _is_ref(q, h, known, a_i, si_i, n_k) and not ref_near[h * n_ref + q]:
                d_un = hypot(ref[q, 0] - hp[h, 0], ref[q, 1] - hp[h, 1])
                b = d_un * dth[h]
                u_un = sqrt(ref_g[q] * ref_g[q] + b * b + gac[h] * gac[h])
                if free_one_c(ranges, j, hp[h, 0], hp[h, 1], hp[h, 2], ref[q, 0], ref[q, 1],
                              u_un * wide + margin, radius, noise, floor_):
                    proved = True
                    break
        if proved:
            refuted[h] = 1
            continue
        hints = 0
        for q in range(n_ref):
            if hints >= bound[h]:
                break
            if _is_ref(q, h, known, a_i, si_i, n_k) and not ref_near[h * n_ref + q]:
                if hint_one_c(ranges, j, hp[h, 0], hp[h, 1], hp[h, 2], ref[q, 0], ref[q, 1],
                              radius, noise, floor_, margin):
                    hints += 1
        bound[h] -= hints
    # placed robots' nearest beams past j's lone claims: each lowers the bound
    for h in range(H):
        if refuted[h] or bound[h] < 1:
            continue
        odd = 0
        for i in range(m):
            if i != k_i[h] and not claim_near[h * m + i]:
                for t in range(n_k):
                    if hint_one_c(ranges, known[t], known_pose[t, 0], known_pose[t, 1],
                                  known_pose[t, 2], wx[h * m + i], wy[h * m + i], radius,
                                  noise, floor_, margin):
                        odd += 1
                        break
        bound[h] -= odd
    for h in range(H):
        if bound[h] < 1:
            refuted[h] = 1
    return refuted_a



# --------------------------------------------------------------------------- views, rounds


cdef inline double _np_max(double a, double b) noexcept nogil:
    """numpy's maximum(a, b): a NaN either side wins."""
    if a != a or b != b:
        return NAN
    return b if b > a else a


@cython.cdivision(True)
def view_arrays(
    const double[:, ::1] cen, const int64_t[::1] n_hits, const unsigned char[::1] partial,
    double radius, double step, bint paper, double range_noise, double range_floor,
):
    """One robot's clusters as `identification._View` holds them: ``(dist, bear, e_rng,
    e_lat, gate)``, the centres' distances and bearings (eqs. 14-15) and the bounds of
    `identification._error_bounds` on their errors along and across the line of sight
    (``paper``: the paper's estimator's), and the gate, their hypot capped at 1.5 r."""
    cdef Py_ssize_t m = cen.shape[0], i
    cdef double D, sig, half_w, eps, sag, lat, p_rng, p_lat
    dist_a = np.empty(m)
    bear_a = np.empty(m)
    rng_a = np.empty(m)
    lat_a = np.empty(m)
    gate_a = np.empty(m)
    cdef double[::1] dist = dist_a, bear = bear_a, e_rng = rng_a, e_lat = lat_a, gate = gate_a
    for i in range(m):
        D = hypot(cen[i, 0], cen[i, 1])
        dist[i] = D
        bear[i] = atan2(cen[i, 1], cen[i, 0])
        sig = range_noise * D + range_floor
        half_w = asin(_np_min(1.0, radius / _np_max(D, radius)))
        eps = _np_min(half_w, step) if n_hits[i] < 3 else 0.5 * step  # shortest beam's offset
        sag = _np_min(radius, D * D * (eps * eps) / (2.0 * radius))
        lat = _np_min(radius, D * eps)
        p_rng = sag + 3.0 * sig
        p_lat = (_np_max(lat, 0.6 * radius) if partial[i] else lat) + 5.0 * sig
        if not paper and n_hits[i] >= 3:
            p_rng = 4.0 * sig
            p_lat = 4.0 * sig
        e_rng[i] = p_rng
        e_lat[i] = p_lat
        gate[i] = _np_min(hypot(p_rng, p_lat), 1.5 * radius)
    return dist_a, bear_a, rng_a, lat_a, gate_a


cdef inline void _world(
    const double[:, ::1] cen, Py_ssize_t o, Py_ssize_t m, double x, double y, double th,
    double* out,
) noexcept nogil:
    """`identification._Context.world`: clusters o..o+m in the arena frame (eqs. 12-13)."""
    cdef double cs = cos(th), sn = sin(th)
    cdef Py_ssize_t i
    for i in range(m):
        out[2 * i] = x + cs * cen[o + i, 0] - sn * cen[o + i, 1]
        out[2 * i + 1] = y + sn * cen[o + i, 0] + cs * cen[o + i, 1]


def identify(
    const int64_t[::1] offset, const double[:, ::1] cen, const double[::1] gate,
    const int64_t[::1] dist_order, const int64_t[::1] ids, const double[:, ::1] pose,
    double radius,
):
    """`identification._identify`: for each placed robot ``ids[col]`` (at ``pose[col]``),
    its (cluster, placed robot) pairs: each cluster, nearer ones first (``dist_order``,
    every view's argsort of its distances end to end), names the placed robot nearest it
    (but itself) if that one is within its gate and not named yet."""
    cdef Py_ssize_t n = ids.shape[0], col, i, c, t, mm, best_m, o, m
    cdef double d, best, lim
    out = []
    w_a = np.empty(2 * (cen.shape[0] + 1))
    taken_a = np.zeros(n, np.uint8)
    cdef double[::1] w = w_a
    cdef unsigned char[::1] taken = taken_a
    for col in range(n):
        i = ids[col]
        o = offset[i]
        m = offset[i + 1] - o
        pairs = []
        if m:
            _world(cen, o, m, pose[col, 0], pose[col, 1], pose[col, 2], &w[0])
            taken[:] = 0
            for t in range(m):
                c = dist_order[o + t]
                # the nearest placed robot but i (numpy's argmin: the first, or a NaN)
                best_m = 0
                best = INFINITY if col == 0 else hypot(pose[0, 0] - w[2 * c], pose[0, 1] - w[2 * c + 1])
                for mm in range(1, n):
                    if best != best:
                        break
                    d = INFINITY if mm == col else hypot(pose[mm, 0] - w[2 * c], pose[mm, 1] - w[2 * c + 1])
                    if d != d or d < best:
                        best = d
                        best_m = mm
                lim = _np_min(gate[o + c] + 0.5 * radius, 1.5 * radius)
                if best <= lim and not taken[best_m]:
                    taken[best_m] = 1
                    pairs.append((int(c), int(ids[best_m])))
        out.append(pairs)
    return out


def unexplained_counts(
    const int64_t[::1] offset, const double[:, ::1] cen, const double[::1] gate,
    const int64_t[::1] ids, const double[:, ::1] pose, const int64_t[::1] which,
    bint clutter, double radius,
):
    """For each placed robot ``ids[col]`` with col in ``which``: how many of its clusters
    land within their gate (`identification._identify`'s) of another placed robot, or,
    with ``clutter``, of another placed robot's cluster (`identification._unexplained`)."""
    cdef Py_ssize_t n = ids.shape[0], total = 0, col, i, o, m, c, mm, t, u, nw
    cdef double best, d
    for col in range(n):
        total += offset[ids[col] + 1] - offset[ids[col]]
    wall_a = np.empty(2 * total + 2)  # every placed robot's clusters in the arena
    wcol_a = np.empty(total + 1, np.int64)
    cdef double[::1] wall = wall_a
    cdef int64_t[::1] wcol = wcol_a
    nw = 0
    for col in range(n):
        o = offset[ids[col]]
        m = offset[ids[col] + 1] - o
        _world(cen, o, m, pose[col, 0], pose[col, 1], pose[col, 2], &wall[2 * nw])
        for t in range(m):
            wcol[nw + t] = col
        nw += m
    counts_a = np.zeros(which.shape[0], np.int64)
    cdef int64_t[::1] counts = counts_a
    cdef Py_ssize_t start
    for u in range(which.shape[0]):
        col = which[u]
        i = ids[col]
        o = offset[i]
        m = offset[i + 1] - o
        start = 0
        for t in range(n):
            if t == col:
                break
            start += offset[ids[t] + 1] - offset[ids[t]]
        for c in range(m):
            # numpy's min over the row: the placed robots (i's own column inf), then the
            # others' clusters; a NaN wins
            best = INFINITY if col == 0 else hypot(wall[2 * (start + c)] - pose[0, 0],
                                                   wall[2 * (start + c) + 1] - pose[0, 1])
            for mm in range(1, n):
                d = INFINITY if mm == col else hypot(wall[2 * (start + c)] - pose[mm, 0],
                                                     wall[2 * (start + c) + 1] - pose[mm, 1])
                if best == best and (d != d or d < best):
                    best = d
            if clutter:
                for t in range(nw):
                    if wcol[t] == col:
                        continue
                    d = hypot(wall[2 * (start + c)] - wall[2 * t],
                              wall[2 * (start + c) + 1] - wall[2 * t + 1])
                    if best == best and (d != d or d < best):
                        best = d
            if best <= _np_min(gate[o + c] + 0.5 * radius, 1.5 * radius):
                counts[u] += 1
    return counts_a


def spots(
    const int64_t[::1] offset, const double[:, ::1] cen, const double[::1] gate,
    const int64_t[::1] known, const double[:, ::1] known_pose, double radius,
):
    """`identification._round`'s spots: the placed robots' clusters that are no robot
    already placed (none within the cluster's gate), merged across anchors (a cluster
    within max(gates) of a spot is that spot's, the first such spot's). ``(spot_xy,
    spot_g, obs)``: each spot where its first sighting put it, that sighting's gate, and
    every sighting (spot, anchor, cluster), spot by spot."""
    cdef Py_ssize_t n_k = known.shape[0], t, a, o, m, c, mm, s, ns = 0, total = 0
    cdef double g, lim
    cdef bint placed
    for t in range(n_k):
        total += offset[known[t] + 1] - offset[known[t]]
    sxy_a = np.empty((total + 1, 2))
    sg_a = np.empty(total + 1)
    w_a = np.empty(2 * (cen.shape[0] + 1))
    cdef double[:, ::1] sxy = sxy_a
    cdef double[::1] sg = sg_a, w = w_a
    members = []
    for t in range(n_k):
        a = known[t]
        o = offset[a]
        m = offset[a + 1] - o
        if m == 0:
            continue
        _world(cen, o, m, known_pose[t, 0], known_pose[t, 1], known_pose[t, 2], &w[0])
        for c in range(m):
            lim = _np_min(gate[o + c] + 0.5 * radius, 1.5 * radius)
            placed = False
            for mm in range(n_k):
                if hypot(known_pose[mm, 0] - w[2 * c], known_pose[mm, 1] - w[2 * c + 1]) <= lim:
                    placed = True
                    break
            if placed:
                continue  # a robot already placed
            g = gate[o + c]
            for s in range(ns):
                if py_hypot(sxy[s, 0] - w[2 * c], sxy[s, 1] - w[2 * c + 1]) <= (
                    sg[s] if sg[s] > g else g
                ):  # math.hypot, and Python's max(g, s.gate)
                    members[s].append((a, c))
                    break
            else:
                sxy[ns, 0] = w[2 * c]
                sxy[ns, 1] = w[2 * c + 1]
                sg[ns] = g
                members.append([(a, c)])
                ns += 1
    obs = [(s, a, c) for s in range(ns) for a, c in members[s]]
    return sxy_a[:ns].copy(), sg_a[:ns].copy(), np.array(obs, dtype=np.int64).reshape(-1, 3)


def feasible(
    const int64_t[::1] offset, const double[::1] dist, const double[::1] rng,
    const int64_t[:, ::1] obs, Py_ssize_t j,
):
    """`identification._round`'s hypotheses for follower j: every (spot, anchor a, a's
    cluster c, j's cluster k), sighting by sighting, whose two centre distances agree
    within the hypot of their bounds along the line of sight (eq. 10)."""
    cdef Py_ssize_t n_o = obs.shape[0], oj = offset[j], m = offset[j + 1] - offset[j], t, k
    cdef Py_ssize_t ac
    out = []
    for t in range(n_o):
        ac = offset[obs[t, 1]] + obs[t, 2]
        for k in range(m):
            if fabs(dist[oj + k] - dist[ac]) <= hypot(rng[ac], rng[oj + k]):
                out.append((int(obs[t, 0]), int(obs[t, 1]), int(obs[t, 2]), int(k)))
    return out


cdef inline double _sigma_cluster(
    const double[::1] gate, const unsigned char[::1] partial, const int64_t[::1] n_hits,
    Py_ssize_t oc,
) noexcept nogil:
    """`identification._sigma_cluster` of the cluster at flat index oc."""
    cdef double s = gate[oc]
    if partial[oc]:
        s *= 3.0
    if n_hits[oc] < 3:
        s *= 2.0
    return s


def refine_sightings(
    const int64_t[::1] offset, const double[:, ::1] cen, const double[::1] gate,
    const unsigned char[::1] partial, const int64_t[::1] n_hits, const double[:, ::1] pose_tab,
    Py_ssize_t j, const int64_t[::1] seen_i, const int64_t[::1] seen_c,
    const int64_t[::1] sees_c, const int64_t[::1] sees_m, double radius,
):
    """`identification._refine` of follower j from its sightings by others (robot
    seen_i's cluster seen_c) and of others (its cluster sees_c is robot sees_m):
    `refine` on the world points and sigmas they give; None when it wandered off."""
    cdef Py_ssize_t nb = seen_i.shape[0], ns = sees_c.shape[0], t, i, c, o
    cdef double cs, sn
    w_b = np.empty((nb, 2))
    s_b = np.empty(nb)
    pm = np.empty((ns, 2))
    q = np.empty((ns, 2))
    s_s = np.empty(ns)
    cdef double[:, ::1] wv = w_b, pmv = pm, qv = q
    cdef double[::1] sbv = s_b, ssv = s_s
    for t in range(nb):
        i = seen_i[t]
        c = seen_c[t]
        o = offset[i] + c
        cs = cos(pose_tab[i, 2])
        sn = sin(pose_tab[i, 2])
        wv[t, 0] = pose_tab[i, 0] + cs * cen[o, 0] - sn * cen[o, 1]
        wv[t, 1] = pose_tab[i, 1] + sn * cen[o, 0] + cs * cen[o, 1]
        sbv[t] = _sigma_cluster(gate, partial, n_hits, o)
    for t in range(ns):
        o = offset[j] + sees_c[t]
        pmv[t, 0] = pose_tab[sees_m[t], 0]
        pmv[t, 1] = pose_tab[sees_m[t], 1]
        qv[t, 0] = cen[o, 0]
        qv[t, 1] = cen[o, 1]
        ssv[t] = _sigma_cluster(gate, partial, n_hits, o)
    return refine(pose_tab[j], w_b, s_b, pm, q, s_s, radius)


def assign_cost(const double[:, ::1] score, const double[:, ::1] qual):
    """`identification._assign`'s cost matrix (nr, ns + nr): minus each feasible (finite)
    score less a tie-break of at most 1e-3 / (1 + nr) by tanh of its quality (the engine's
    tanh, `libm.ftanh`), 1e6 where infeasible, and each row's own "not here"
    column at 0."""
    cdef Py_ssize_t nr = score.shape[0], ns = score.shape[1], r, c
    cdef double tie = 1e-3 / (1.0 + <double>nr), big = 1e6
    cost_a = np.full((nr, ns + nr), big)
    cdef double[:, ::1] cost = cost_a
    for r in range(nr):
        for c in range(ns):
            if isfinite(score[r, c]):
                cost[r, c] = -(score[r, c] - tie * tanh(qual[r, c]))
        cost[r, ns + r] = 0.0
    return cost_a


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
