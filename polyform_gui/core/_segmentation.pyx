# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""Segmentation's disc test in compiled loops (the paper's Step 1, eqs. 16-21): the
known-radius circle fit, its RMS, a piece's extent, and step 3 of
`segmentation.segment_scan` for every piece of a sweep at once.

`segmentation` calls these; the cores (``*_c``, declared in ``_segmentation.pxd``) take
pointers and scratch space and need no GIL. The floating-point operations are those of
the numpy expressions they stand for, in the same order: the means add up as numpy's
pairwise sum does, and hypot, cos and sin are the engine's (``pf_math.h``; the build
turns off contraction into fused multiply-adds). The dot products (the fit's, the line's scatter and distances)
are `_linalg.dot`'s left-to-right sums, not BLAS, whose kernel and so whose last bits
depend on the CPU.
"""

import numpy as np

cimport cython
cimport numpy as cnp
from libc.math cimport INFINITY, M_PI, NAN, fabs, isfinite, sqrt
from libc.stdlib cimport free, malloc
from libc.stdint cimport int64_t

from polyform_gui.core._pfmath cimport (
    pf_sincos as sincos,
    pf_cos as cos,
    pf_hypot as hypot,
    pf_sin as sin,
)
from polyform_gui.core._linalg cimport dot

cnp.import_array()


cdef inline double _max(double a, double b) noexcept nogil:
    """Python's max(a, b): ``a`` unless ``b`` is larger (so a NaN ``a`` stays)."""
    return b if b > a else a


@cython.cdivision(True)
cdef inline Py_ssize_t _mod(Py_ssize_t a, Py_ssize_t n) noexcept nogil:
    """Python's ``a % n`` for n > 0 (never negative)."""
    cdef Py_ssize_t k = a % n
    return k + n if k < 0 else k


cdef inline double _dot(const double* x, const double* y, Py_ssize_t n) noexcept nogil:
    """The dot product of two contiguous vectors, added left to right."""
    return dot(x, 1, y, 1, n)


cdef double block_sum_c(const double* a, Py_ssize_t lo, Py_ssize_t n) noexcept nogil:
    cdef double res, r0, r1, r2, r3, r4, r5, r6, r7
    cdef Py_ssize_t i
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0 = a[lo]
    r1 = a[lo + 1]
    r2 = a[lo + 2]
    r3 = a[lo + 3]
    r4 = a[lo + 4]
    r5 = a[lo + 5]
    r6 = a[lo + 6]
    r7 = a[lo + 7]
    i = 8
    while i < n - (n % 8):
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


cdef double pairwise_sum_c(const double* a, Py_ssize_t lo, Py_ssize_t n) noexcept nogil:
    cdef Py_ssize_t half
    if n <= 128:
        return block_sum_c(a, lo, n)
    half = n // 2
    half -= half % 8
    return pairwise_sum_c(a, lo, half) + pairwise_sum_c(a, lo + half, n - half)


@cython.cdivision(True)
cdef double np_mean_c(const double* a, Py_ssize_t n) noexcept nogil:
    return pairwise_sum_c(a, 0, n) / <double>n


@cython.cdivision(True)
cdef void fit_centre_c(
    const double* pts, Py_ssize_t m, double radius, double* c, double* work
) noexcept nogil:
    cdef double* ux = work
    cdef double* uy = work + m
    cdef double* f = work + 2 * m
    cdef double dx, dy, n, a, b, e, gx, gy, det, sx, sy
    cdef Py_ssize_t it, i
    for it in range(20):
        for i in range(m):
            dx = pts[2 * i] - c[0]
            dy = pts[2 * i + 1] - c[1]
            n = hypot(dx, dy)
            n = n if n > 1e-12 else 1e-12
            f[i] = n - radius
            ux[i] = dx / n
            uy[i] = dy / n
        a = _dot(ux, ux, m)
        b = _dot(ux, uy, m)
        e = _dot(uy, uy, m)
        gx = _dot(ux, f, m)
        gy = _dot(uy, f, m)
        det = a * e - b * b
        if det <= 1e-12 * _max(a * e, 1e-300):
            break
        sx = (e * gx - b * gy) / det
        sy = (a * gy - b * gx) / det
        c[0] += sx
        c[1] += sy
        if sx * sx + sy * sy < 1e-16:
            break


cdef double rms_to_circle_c(
    const double* pts, Py_ssize_t m, double cx, double cy, double radius, double* work
) noexcept nogil:
    cdef Py_ssize_t i
    cdef double e
    for i in range(m):
        e = hypot(pts[2 * i] - cx, pts[2 * i + 1] - cy) - radius
        work[i] = e * e
    return sqrt(np_mean_c(work, m))


cdef double extent_c(const double* pts, Py_ssize_t m) noexcept nogil:
    cdef double a = -INFINITY, b = -INFINITY
    cdef Py_ssize_t i, z = 2 * (m - 1)
    if m < 2:
        return 0.0
    for i in range(m):
        a = _max(a, hypot(pts[2 * i] - pts[0], pts[2 * i + 1] - pts[1]))
        b = _max(b, hypot(pts[2 * i] - pts[z], pts[2 * i + 1] - pts[z + 1]))
    return _max(a, b)


cdef DiscFit accept_disc_c(
    const int64_t* idx, Py_ssize_t n, const double* r_all, const double* a_all,
    const double* pts_all, const double* sig, double radius, double* work,
) noexcept nogil:
    cdef DiscFit out
    cdef Py_ssize_t trims = max(0, n // 3), lo = 0, hi = n, m, i, k_min, t
    cdef double sqrt2 = sqrt(2.0)
    cdef double r_max, s_max, d, rms, tol, tol_len, e
    cdef double paper[2]
    cdef double c[2]
    cdef const int64_t* cur
    cdef double* pts = work
    cdef double* sg = work + 2 * n
    cdef double* res = work + 3 * n
    cdef double* sq = work + 4 * n
    cdef double* fit_work = work + 5 * n
    out.lo = -1
    out.hi = -1
    out.rms = out.cx = out.cy = out.px = out.py = out.r_max = NAN
    if n == 0:
        return out
    for t in range(trims + 1):
        m = hi - lo
        cur = idx + lo
        k_min = 0
        r_max = -INFINITY
        s_max = -INFINITY
        for i in range(m):
            pts[2 * i] = pts_all[2 * cur[i]]
            pts[2 * i + 1] = pts_all[2 * cur[i] + 1]
            sg[i] = sig[cur[i]]
            if r_all[cur[i]] < r_all[cur[k_min]]:
                k_min = i
            r_max = _max(r_max, r_all[cur[i]])
            s_max = _max(s_max, sg[i])
        d = r_all[cur[k_min]] + radius  # eqs. 20-21, the fit's start
        paper[0] = d * cos(a_all[cur[k_min]])
        paper[1] = d * sin(a_all[cur[k_min]])
        c[0] = paper[0]
        c[1] = paper[1]
        if m >= 2:
            fit_centre_c(pts, m, radius, c, fit_work)
        for i in range(m):
            e = hypot(pts[2 * i] - c[0], pts[2 * i + 1] - c[1]) - radius
            res[i] = e
            sq[i] = e * e
        rms = sqrt(np_mean_c(sq, m))
        tol = 3.0 * np_mean_c(sg, m)
        tol_len = 2.0 * radius + 3.0 * sqrt2 * s_max
        if rms <= tol and hypot(c[0], c[1]) >= r_max - tol and extent_c(pts, m) <= tol_len:
            out.lo = lo
            out.hi = hi
            out.rms = rms
            out.cx = c[0]
            out.cy = c[1]
            out.px = paper[0]
            out.py = paper[1]
            out.r_max = r_max
            return out
        if m < 3:
            break
        if fabs(res[0]) >= fabs(res[m - 1]):
            lo += 1
        else:
            hi -= 1
    return out


cdef int64_t disc_piece_c(
    const int64_t* idx, Py_ssize_t n_idx, const double* r_all, const double* a_all,
    const double* pts_all, const double* sig, Py_ssize_t n, double radius, double* work,
    Py_ssize_t* lo, Py_ssize_t* hi, double* fit, double* rms, double* resid,
) noexcept nogil:
    cdef DiscFit a = accept_disc_c(idx, n_idx, r_all, a_all, pts_all, sig, radius, work)
    cdef const int64_t* cur
    cdef Py_ssize_t m, edge, i
    cdef int64_t c
    cdef double rn, re, margin, fx, fy
    cdef bint near0, near1, far0, far1
    if a.lo < 0:
        return 0
    cur = idx + a.lo
    m = a.hi - a.lo
    # `segmentation._edges`: the beam just outside each end, clearly nearer / beyond
    edge = cur[0]
    rn = r_all[_mod(edge - 1, n)]
    re = r_all[edge]
    margin = 0.5 * radius + 3.0 * sig[edge]
    near0 = isfinite(rn) and rn < re - margin
    far0 = (not isfinite(rn)) or rn > re + margin
    edge = cur[m - 1]
    rn = r_all[_mod(edge + 1, n)]
    re = r_all[edge]
    margin = 0.5 * radius + 3.0 * sig[edge]
    near1 = isfinite(rn) and rn < re - margin
    far1 = (not isfinite(rn)) or rn > re + margin
    if (near0 and near1) or ((near0 or near1) and m < 3):
        return 0
    c = 2 if (not (far0 and far1) and m >= 3) else 1
    lo[0] = a.lo
    hi[0] = a.hi
    rms[0] = a.rms
    # `segmentation._centre` ("fit"): the shortest beam + r, or the fit if it is fit
    fx = a.px
    fy = a.py
    if m >= 3 and not (
        not (isfinite(a.cx) and isfinite(a.cy))
        or hypot(a.cx, a.cy) < a.r_max
        or hypot(a.cx - a.px, a.cy - a.py) > (2.0 * radius)
    ):
        fx = a.cx
        fy = a.cy
    fit[0] = fx
    fit[1] = fy
    for i in range(m):
        work[2 * i] = pts_all[2 * cur[i]]
        work[2 * i + 1] = pts_all[2 * cur[i] + 1]
    resid[0] = rms_to_circle_c(work, m, fx, fy, radius, work + 2 * m)
    return -c if (near0 or near1) else c


cdef void discs_c(
    const int64_t[::1] flat, const int64_t[::1] starts, const double[::1] r_all,
    const double[::1] a_all, const double[:, ::1] pts_all, const double[::1] sig,
    double radius, int64_t[::1] code, int64_t[::1] lo_out, int64_t[::1] hi_out,
    double[:, ::1] fit, double[::1] rms_out, double[::1] resid, double[::1] work,
) noexcept nogil:
    cdef Py_ssize_t P = starts.shape[0] - 1, n = r_all.shape[0], p, lo, hi
    cdef double f[2]
    cdef double rms, res
    for p in range(P):
        code[p] = disc_piece_c(
            &flat[0] + starts[p], starts[p + 1] - starts[p], &r_all[0], &a_all[0],
            &pts_all[0, 0], &sig[0], n, radius, &work[0], &lo, &hi, f, &rms, &res,
        )
        if code[p] == 0:
            lo_out[p] = 0
            hi_out[p] = 0
            fit[p, 0] = NAN
            fit[p, 1] = NAN
            rms_out[p] = NAN
            resid[p] = NAN
            continue
        lo_out[p] = starts[p] + lo
        hi_out[p] = starts[p] + hi
        fit[p, 0] = f[0]
        fit[p, 1] = f[1]
        rms_out[p] = rms
        resid[p] = res


# --------------------------------------------------------------------------- lines
# The straight-line tests of `segmentation.segment_scan` (a total-least-squares line and
# the distances from it), their dot products added left to right.


cdef inline double _dot2(const double* x, const double* y, Py_ssize_t k) noexcept nogil:
    """``q[:, a] @ q[:, b]`` of a (k, 2) array, added left to right."""
    return dot(x, 2, y, 2, k)


@cython.cdivision(True)
cdef void mean_rows_c(const double* pts, Py_ssize_t k, double* m) noexcept nogil:
    """numpy's ``pts.mean(axis=0)`` of (k, 2) points (k >= 1): the rows added in order."""
    cdef double s0 = pts[0], s1 = pts[1]
    cdef Py_ssize_t i
    for i in range(1, k):
        s0 = s0 + pts[2 * i]
        s1 = s1 + pts[2 * i + 1]
    m[0] = s0 / <double>k
    m[1] = s1 / <double>k


@cython.cdivision(True)
cdef double scatter_c(const double* q, Py_ssize_t k, double* nrm) noexcept nogil:
    cdef double sxx = _dot2(q, q, k), sxy = _dot2(q, q + 1, k), syy = _dot2(q + 1, q + 1, k)
    cdef double half_tr = 0.5 * (sxx + syy)
    cdef double det_half = py_hypot(0.5 * (sxx - syy), sxy)  # math.hypot
    cdef double lam = half_tr - det_half
    cdef double v0, v1, norm
    # eigenvector of [[sxx, sxy], [sxy, syy]] for lam, from whichever row is better scaled
    if fabs(sxx - lam) >= fabs(syy - lam):
        if sxy != 0.0 or sxx - lam != 0.0:
            v0 = -sxy
            v1 = sxx - lam
        else:
            v0 = 1.0
            v1 = 0.0
    else:
        v0 = syy - lam
        v1 = -sxy
    norm = py_hypot(v0, v1)  # math.hypot
    if norm > 0:
        nrm[0] = v0 / norm
        nrm[1] = v1 / norm
    else:
        nrm[0] = 0.0
        nrm[1] = 1.0
    return lam


cdef void centred_c(const double* pts, Py_ssize_t k, const double* m, double* q) noexcept nogil:
    cdef Py_ssize_t i
    for i in range(k):
        q[2 * i] = pts[2 * i] - m[0]
        q[2 * i + 1] = pts[2 * i + 1] - m[1]


cdef double tls_line_c(
    const double* pts, Py_ssize_t k, double* m, double* nrm, double* work
) noexcept nogil:
    mean_rows_c(pts, k, m)
    centred_c(pts, k, m, work)
    return scatter_c(work, k, nrm)


cdef double line_dev_c(
    const double* pts, Py_ssize_t k, const double* m, const double* nrm, double* work
) noexcept nogil:
    cdef double* q = work
    cdef double* y = work + 2 * k
    cdef double out, v
    cdef Py_ssize_t i
    centred_c(pts, k, m, q)
    # (k, 2) @ (2,): each row's two products, added in order
    for i in range(k):
        y[i] = 0.0 + q[2 * i] * nrm[0] + q[2 * i + 1] * nrm[1]
    out = fabs(y[0])
    for i in range(1, k):
        v = fabs(y[i])
        if not v <= out:  # numpy's max: a NaN wins
            if v > out or v != v:
                out = v
        if out != out:
            break
    return out


@cython.cdivision(True)
cdef double line_rms_c(const double* pts, Py_ssize_t k, double* work) noexcept nogil:
    cdef double m[2]
    cdef double nrm[2]
    cdef double lam = tls_line_c(pts, k, m, nrm, work)
    return sqrt(_max(lam, 0.0) / <double>k)


cdef bint straight_c(const double* pts, Py_ssize_t k, double rms, double* work) noexcept nogil:
    return k >= 3 and line_rms_c(pts, k, work) <= rms


# --------------------------------------------------------------------------- a sweep
# `segmentation.segment_scan` on one sweep: runs, pieces no longer than a robot, and the
# pieces a disc fits. Every piece is a stretch order[s:e] of the sweep's finite beams
# (in sweep order, from just after the first break).


cdef struct Sweep:
    const double* r
    const double* a
    const double* pts
    const double* sig
    const int64_t* order
    Py_ssize_t n
    double radius
    int64_t max_gap
    double dropout
    int64_t* ps  # the pieces found: order[ps[p]:pe[p]]
    int64_t* pe
    Py_ssize_t count


cdef inline void _emit(Sweep* S, Py_ssize_t s, Py_ssize_t e) noexcept nogil:
    S.ps[S.count] = s
    S.pe[S.count] = e
    S.count += 1


cdef inline void _gather(const Sweep* S, Py_ssize_t s, Py_ssize_t e, double* P) noexcept nogil:
    cdef Py_ssize_t i, b
    for i in range(e - s):
        b = S.order[s + i]
        P[2 * i] = S.pts[2 * b]
        P[2 * i + 1] = S.pts[2 * b + 1]


cdef inline double _sig_max(const Sweep* S, Py_ssize_t s, Py_ssize_t e) noexcept nogil:
    cdef double out = S.sig[S.order[s]]
    cdef Py_ssize_t i
    for i in range(s + 1, e):
        out = _max(out, S.sig[S.order[i]])
    return out


cdef inline double _tol_len(const Sweep* S, Py_ssize_t s, Py_ssize_t e) noexcept nogil:
    """2 r + 3 sqrt(2) sigma: the longest chord a robot's returns can span."""
    return 2.0 * S.radius + 3.0 * sqrt(2.0) * _sig_max(S, s, e)


cdef inline Py_ssize_t _argmax(const double* v, Py_ssize_t k) noexcept nogil:
    """numpy's argmax: the first largest value, or the first NaN."""
    cdef Py_ssize_t i, best = 0
    if v[0] != v[0]:
        return 0
    for i in range(1, k):
        if v[i] != v[i]:
            return i
        if v[i] > v[best]:
            best = i
    return best


@cython.cdivision(True)
cdef void _douglas_peucker(
    const double* P, Py_ssize_t m, const double* eps, unsigned char* keep, double* dev,
    double* diff, Py_ssize_t* stack,
) noexcept nogil:
    """`segmentation._douglas_peucker`: marks in ``keep`` (m) the vertices of the
    iterative end-point fit, ``eps`` (m) the tolerance per point; ``dev``, ``diff`` (m)
    and ``stack`` (4 m + 4) are scratch. Which vertices it finds does not depend on the
    order the stretches are looked at."""
    cdef Py_ssize_t top, i, j, t, b
    cdef double ax, ay, abx, aby, L
    for t in range(m):
        keep[t] = 0
    keep[0] = 1
    keep[m - 1] = 1
    stack[0] = 0
    stack[1] = m - 1
    top = 1
    while top > 0:
        top -= 1
        i = stack[2 * top]
        j = stack[2 * top + 1]
        if j - i < 2:
            continue
        ax = P[2 * i]
        ay = P[2 * i + 1]
        abx = P[2 * j] - ax
        aby = P[2 * j + 1] - ay
        L = py_hypot(abx, aby)  # math.hypot
        for t in range(i + 1, j):
            if L < 1e-12:
                dev[t] = hypot(P[2 * t] - ax, P[2 * t + 1] - ay)
            else:
                dev[t] = fabs(abx * (P[2 * t + 1] - ay) - aby * (P[2 * t] - ax)) / L
            diff[t] = dev[t] - eps[t]
        b = i + 1 + _argmax(diff + i + 1, j - i - 1)
        if dev[b] > eps[b]:
            keep[b] = 1
            stack[2 * top] = i
            stack[2 * top + 1] = b
            stack[2 * top + 2] = b
            stack[2 * top + 3] = j
            top += 2


cdef int _discs_apart(Sweep* S, Py_ssize_t s, Py_ssize_t e) except -1 nogil:
    """`segment_scan`'s robots side by side in a run with bridged holes: 1 when order[s:e]
    is cut at the holes whose two sides cannot be one robot into discs of 3+ returns
    each (emitted), 0 when that is not what the run is."""
    cdef Py_ssize_t m = e - s, k, ng = 0, g, lo, hi, a, b
    cdef const int64_t* idx = S.order + s
    cdef Py_ssize_t* gs
    cdef double* work
    cdef double f[2]
    cdef double rms, res
    cdef int64_t code
    cdef int out = 1
    gs = <Py_ssize_t*>malloc(2 * (m + 1) * sizeof(Py_ssize_t))
    work = <double*>malloc(8 * m * sizeof(double))
    if gs == NULL or work == NULL:
        free(gs)
        free(work)
        with gil:
            raise MemoryError()
    # the parts between holes wider than max_gap, merged while two still fit one robot
    gs[0] = 0
    a = 0
    for k in range(1, m + 1):
        if k < m and _mod(idx[k] - idx[k - 1], S.n) <= S.max_gap + 1:
            continue
        if k == m and a == 0:
            out = 0  # no hole: nothing to cut at
            break
        if ng == 0:
            gs[1] = k
            ng = 1
        else:
            _gather(S, s + gs[2 * ng - 2], s + k, work)
            if extent_c(work, k - gs[2 * ng - 2]) <= _tol_len(S, s + gs[2 * ng - 2], s + k):
                gs[2 * ng - 1] = k  # one robot with returns dropped inside: keep it whole
            else:
                gs[2 * ng] = a
                gs[2 * ng + 1] = k
                ng += 1
        a = k
    if out and ng < 2:
        out = 0
    g = 0
    while out and g < ng:
        if gs[2 * g + 1] - gs[2 * g] < 3:
            out = 0  # 1-2 returns tell a disc from a bit of wall too weakly
        g += 1
    g = 0
    while out and g < ng:
        _gather(S, s + gs[2 * g], s + gs[2 * g + 1], work)
        if extent_c(work, gs[2 * g + 1] - gs[2 * g]) > _tol_len(S, s + gs[2 * g], s + gs[2 * g + 1]):
            out = 0  # a part longer than a robot (two touching, a wall): step 2 as ever
        g += 1
    g = 0
    while out and g < ng:
        # a disc, and curved like one whatever its neighbours read
        a = s + gs[2 * g]
        b = s + gs[2 * g + 1]
        code = disc_piece_c(S.order + a, b - a, S.r, S.a, S.pts, S.sig, S.n, S.radius, work,
                            &lo, &hi, f, &rms, &res)
        if code == 0:
            out = 0
        else:
            _gather(S, a + lo, a + hi, work)
            if straight_c(work, hi - lo, rms, work + 2 * (hi - lo)):
                out = 0
        g += 1
    if out:
        for g in range(ng):
            _emit(S, s + gs[2 * g], s + gs[2 * g + 1])
    free(gs)
    free(work)
    return out


cdef int _split(Sweep* S, Py_ssize_t s, Py_ssize_t e) except -1 nogil:
    """`segment_scan`'s step 2 on order[s:e]: its pieces no longer than a robot, in
    order (`_emit`)."""
    cdef Py_ssize_t m = e - s, i, t, v, nv, g, g1, q, cut, nl = 0
    cdef double* P
    cdef double* buf
    cdef double* eps
    cdef double* dev
    cdef double* diff
    cdef double* lines
    cdef double* work
    cdef unsigned char* keep
    cdef unsigned char* wall
    cdef Py_ssize_t* seg
    cdef Py_ssize_t* verts
    cdef Py_ssize_t* stack
    cdef double lim
    cdef bint skip
    cdef int rc = 0
    P = <double*>malloc(2 * m * sizeof(double))
    if P == NULL:
        with gil:
            raise MemoryError()
    _gather(S, s, e, P)
    if extent_c(P, m) <= _tol_len(S, s, e):
        _emit(S, s, e)
        free(P)
        return 0
    if S.dropout > 0.0 and _discs_apart(S, s, e):
        free(P)
        return 0
    # doubles: eps, dev, diff (m each), lines (4 per wall line, < m), work (3 m)
    buf = <double*>malloc(10 * m * sizeof(double))
    # bytes: keep, wall; indices: seg, verts (m each), stack (4 m + 4)
    keep = <unsigned char*>malloc(2 * m)
    seg = <Py_ssize_t*>malloc((6 * m + 4) * sizeof(Py_ssize_t))
    if buf == NULL or keep == NULL or seg == NULL:
        free(P)
        free(buf)
        free(keep)
        free(seg)
        with gil:
            raise MemoryError()
    eps = buf
    dev = buf + m
    diff = buf + 2 * m
    lines = buf + 3 * m
    work = buf + 7 * m
    wall = keep + m
    verts = seg + m
    stack = seg + 2 * m
    for i in range(m):
        eps[i] = 3.0 * S.sig[S.order[s + i]]
    _douglas_peucker(P, m, eps, keep, dev, diff, stack)
    nv = 0
    for i in range(m):
        if keep[i]:
            verts[nv] = i
            nv += 1
        wall[i] = 0
        seg[i] = -1
    for v in range(nv - 1):
        i = verts[v]
        t = verts[v + 1]
        if py_hypot(P[2 * t] - P[2 * i], P[2 * t + 1] - P[2 * i + 1]) > _tol_len(
            S, s + i, s + t + 1
        ):  # math.hypot
            for q in range(i, t + 1):
                wall[q] = 1
                seg[q] = nl
            tls_line_c(P + 2 * i, t - i + 1, lines + 4 * nl, lines + 4 * nl + 2, work)
            nl += 1
    g = 0
    while g < m and rc == 0:
        if wall[g]:
            g += 1
            continue
        g1 = g
        while g1 + 1 < m and not wall[g1 + 1]:
            g1 += 1
        # A short piece between (or next to) wall pieces and on their line is the wall
        # too: noise spikes make the end-point fit cut a wall into short bits.
        lim = 4.0 * _sig_max(S, s + g, s + g1 + 1)
        skip = False
        for q in range(2):
            t = g - 1 if q == 0 else g1 + 1
            if 0 <= t < m and seg[t] >= 0 and not skip:
                t = seg[t]
                skip = line_dev_c(P + 2 * g, g1 - g + 1, lines + 4 * t, lines + 4 * t + 2,
                                  work) <= lim
        if not skip:
            if extent_c(P + 2 * g, g1 - g + 1) <= _tol_len(S, s + g, s + g1 + 1):
                _emit(S, s + g, s + g1 + 1)
            else:
                for q in range(g, g1):
                    diff[q - g] = hypot(P[2 * q + 2] - P[2 * q], P[2 * q + 3] - P[2 * q + 1])
                cut = _argmax(diff, g1 - g) + 1
                rc = _split(S, s + g, s + g + cut)
                if rc == 0:
                    rc = _split(S, s + g + cut, s + g1 + 1)
        g = g1 + 1
    free(P)
    free(buf)
    free(keep)
    free(seg)
    return rc


@cython.cdivision(True)
cdef Py_ssize_t segment_c(
    const double* r, const double* a, Py_ssize_t n, double radius, double range_noise,
    double range_floor, int64_t max_gap, double dropout, double* pts, double* sig,
    int64_t* order, int64_t* beg, int64_t* end, int64_t* code, double* fit, double* resid,
) except -1 nogil:
    """`segmentation.segment_scan`'s rule on one sweep (ranges ``r``, angles ``a``, n
    beams): fills the hit points ``pts`` (n, 2; 0 where no return), the sigma ``sig`` (n)
    and ``order`` (the finite beams from just after the first break), and returns how
    many clusters it keeps; cluster c is order[beg[c]:end[c]], ``code`` 1 whole or -1
    partly hidden, with the fit estimator's centre ``fit`` (2 each) and the RMS distance
    ``resid`` of its hits from that circle. Each output holds n at most."""
    cdef Py_ssize_t nf = 0, i, k, first, b, cnt, p, lo, hi
    cdef int64_t gap, nx
    cdef double dr, jump, arc, best, rms, res, mn, sn, cs
    cdef double step_arc = 2.0 * M_PI / <double>n
    cdef double f[2]
    cdef unsigned char* brk
    cdef int64_t* fi
    cdef int64_t* ps
    cdef double* work
    cdef Sweep S
    cdef int64_t c
    for i in range(n):
        if isfinite(r[i]):
            sincos(a[i], &sn, &cs)
            pts[2 * i] = r[i] * cs
            pts[2 * i + 1] = r[i] * sn
            sig[i] = range_noise * r[i] + range_floor
            nf += 1
        else:
            pts[2 * i] = 0.0
            pts[2 * i + 1] = 0.0
            sig[i] = INFINITY
    if nf == 0:
        return 0
    fi = <int64_t*>malloc(3 * nf * sizeof(int64_t))
    brk = <unsigned char*>malloc(nf)
    work = <double*>malloc(8 * nf * sizeof(double))
    if fi == NULL or brk == NULL or work == NULL:
        free(fi)
        free(brk)
        free(work)
        with gil:
            raise MemoryError()
    ps = fi + nf
    k = 0
    for i in range(n):
        if isfinite(r[i]):
            fi[k] = i
            k += 1
    # 1. runs, cyclically: broken at holes and at jumps no disc's face can make
    cnt = 0
    for k in range(nf):
        nx = fi[k + 1] if k + 1 < nf else fi[0]
        gap = _mod(nx - fi[k], n)
        if gap == 0:
            gap = n  # a single return is its own neighbour
        dr = fabs(r[nx] - r[fi[k]])
        jump = radius + 3.0 * sqrt(2.0) * _max(sig[fi[k]], sig[nx])
        brk[k] = gap > max_gap + 1
        if dropout > 0.0:
            mn = r[fi[k]] if r[fi[k]] <= r[nx] else r[nx]
            arc = <double>gap * step_arc * mn
            brk[k] = brk[k] and arc > 2.0 * radius
        brk[k] = brk[k] or dr > jump
        cnt += brk[k]
    if cnt == 0:  # a closed ring of returns: open it at its widest step
        b = 0
        best = fabs(r[fi[1 % nf]] - r[fi[0]])
        for k in range(1, nf):
            nx = fi[k + 1] if k + 1 < nf else fi[0]
            dr = fabs(r[nx] - r[fi[k]])
            if dr > best:
                best = dr
                b = k
        brk[b] = 1
    first = 0
    while not brk[first]:
        first += 1
    for k in range(nf):
        order[k] = fi[(k + first + 1) % nf]
    S.r = r
    S.a = a
    S.pts = pts
    S.sig = sig
    S.order = order
    S.n = n
    S.radius = radius
    S.max_gap = max_gap
    S.dropout = dropout
    S.ps = ps
    S.pe = ps + nf
    S.count = 0
    # 2. pieces no longer than a robot, run by run
    b = 0
    for k in range(nf):
        if brk[(k + first + 1) % nf]:
            if _split(&S, b, k + 1) < 0:
                free(fi)
                free(brk)
                free(work)
                return -1
            b = k + 1
    # 3. the pieces a disc fits, not straighter than a disc unless both neighbours lie
    # clearly beyond
    cnt = 0
    for p in range(S.count):
        c = disc_piece_c(order + S.ps[p], S.pe[p] - S.ps[p], r, a, pts, sig, n, radius,
                         work, &lo, &hi, f, &rms, &res)
        if c == 0:
            continue
        if c == 2 or c == -2:
            _gather(&S, S.ps[p] + lo, S.ps[p] + hi, work)
            if straight_c(work, hi - lo, rms, work + 2 * (hi - lo)):
                continue
        beg[cnt] = S.ps[p] + lo
        end[cnt] = S.ps[p] + hi
        code[cnt] = -1 if c < 0 else 1
        fit[2 * cnt] = f[0]
        fit[2 * cnt + 1] = f[1]
        resid[cnt] = res
        cnt += 1
    free(fi)
    free(brk)
    free(work)
    return cnt



# --------------------------------------------------------------------------- Python


def _c_f64(a, ndim):
    out = np.ascontiguousarray(a, dtype=np.float64)
    if out.ndim != ndim:
        raise ValueError(f"expected a {ndim}-D array, got shape {out.shape}")
    return out


def _points(pts):
    out = _c_f64(pts, 2)
    if out.shape[1] != 2:
        raise ValueError(f"expected points of shape (m, 2), got {out.shape}")
    return out


def _empty_mean(Py_ssize_t n):
    if n == 0:
        raise ZeroDivisionError("division by zero")  # the mean of nothing


def fit_centre(pts, double radius, start):
    """`segmentation._fit_centre`: Gauss-Newton for min sum (|p_i - c| - r)^2 from
    ``start`` (the dot products through BLAS, as numpy's ``@`` does them)."""
    cdef const double[:, ::1] p = _points(pts)
    c = np.array(start, dtype=np.float64)  # a copy, of start's shape
    cdef double[::1] cv = c.reshape(-1)
    cdef double[::1] work
    cdef Py_ssize_t m = p.shape[0]
    if cv.shape[0] < 2:
        raise ValueError(f"start must hold two values, got shape {c.shape}")
    work = np.empty(3 * m + 1)
    fit_centre_c(&p[0, 0] if m else NULL, m, radius, &cv[0], &work[0])
    return c


def _block_sum(a, Py_ssize_t lo, Py_ssize_t n):
    """numpy's sum of at most 128 values: in order below 8, else eight running sums."""
    cdef const double[::1] v = _c_f64(a, 1)
    if n > 0 and (lo < 0 or lo + n > v.shape[0]):
        raise IndexError(f"values {lo}..{lo + n} of {v.shape[0]}")
    return block_sum_c(&v[0] if v.shape[0] else NULL, lo, n)


def _pairwise_sum(a, Py_ssize_t lo, Py_ssize_t n):
    """``np.sum(a[lo:lo + n])`` of a contiguous float64 array, as numpy adds it up: a
    block of up to 128 directly (`_block_sum`), a longer stretch as the sum of its two
    halves (the first a multiple of 8 long), numpy's recursion."""
    cdef const double[::1] v = _c_f64(a, 1)
    if n > 0 and (lo < 0 or lo + n > v.shape[0]):
        raise IndexError(f"values {lo}..{lo + n} of {v.shape[0]}")
    return pairwise_sum_c(&v[0] if v.shape[0] else NULL, lo, n)


def np_mean(a):
    """``np.mean`` of a contiguous 1-D float64 array, bit for bit."""
    cdef const double[::1] v = _c_f64(a, 1)
    _empty_mean(v.shape[0])
    return np_mean_c(&v[0], v.shape[0])


def rms_to_circle(pts, double cx, double cy, double radius):
    """`segmentation._rms_to_circle`: the RMS distance of ``pts`` from the circle."""
    cdef const double[:, ::1] p = _points(pts)
    cdef Py_ssize_t m = p.shape[0]
    _empty_mean(m)
    cdef double[::1] work = np.empty(m)
    return rms_to_circle_c(&p[0, 0], m, cx, cy, radius, &work[0])


def _extent(pts):
    """`segmentation._extent`: the largest distance from either end point."""
    cdef const double[:, ::1] p = _points(pts)
    if p.shape[0] < 2:
        return 0.0
    return extent_c(&p[0, 0], p.shape[0])


def _sweep_arrays(r_all, a_all, pts_all, sig):
    r = _c_f64(r_all, 1)
    a = _c_f64(a_all, 1)
    p = _points(pts_all)
    s = _c_f64(sig, 1)
    n = r.shape[0]
    if a.shape[0] != n or p.shape[0] != n or s.shape[0] != n:
        raise ValueError(
            f"a sweep's arrays must have one row per beam: ranges {r.shape}, angles "
            f"{a.shape}, points {p.shape}, sigma {s.shape}"
        )
    return r, a, p, s


def _check_index(const int64_t[::1] idx, Py_ssize_t n):
    cdef Py_ssize_t i
    for i in range(idx.shape[0]):
        if idx[i] < 0 or idx[i] >= n:
            raise IndexError(f"beam index {idx[i]} out of range for {n} beams")


def accept_disc(idx, r_all, a_all, pts_all, sig, double radius):
    """The disc test of `segmentation._accept_disc` up to its last step: ``(lo, hi, rms,
    cx, cy, px, py, r_max)``, where ``idx[lo:hi]`` is the piece (trimmed at its ends) a
    disc fits, with the fit's RMS and centre, the fit's start (the shortest beam + r,
    eqs. 20-21) and the piece's longest range; ``lo = hi = -1`` if none does. Whether a
    straight line fits as well (a BLAS dot product in numpy) is left to the caller."""
    cdef const int64_t[::1] ix = np.ascontiguousarray(idx, dtype=np.int64).reshape(-1)
    r, a, p, s = _sweep_arrays(r_all, a_all, pts_all, sig)
    cdef const double[::1] rv = r, av = a, sv = s
    cdef const double[:, ::1] pv = p
    cdef Py_ssize_t n = ix.shape[0]
    _empty_mean(n)
    _check_index(ix, rv.shape[0])
    cdef double[::1] work = np.empty(8 * n)
    cdef DiscFit f = accept_disc_c(
        &ix[0], n, &rv[0], &av[0], &pv[0, 0], &sv[0], radius, &work[0]
    )
    return int(f.lo), int(f.hi), f.rms, f.cx, f.cy, f.px, f.py, f.r_max


def discs(flat, starts, r_all, a_all, pts_all, sig, double radius):
    """Step 3 of `segmentation.segment_scan` for every piece ``flat[starts[p]:starts[p +
    1]]``: ``(code, lo, hi, fit, rms, residual)`` per piece. ``code`` 0 drops the piece
    (no disc fits, or it is hidden on both sides, or with 1-2 hits on one), 1 keeps
    ``flat[lo:hi]`` (`accept_disc`'s trimmed piece), 2 keeps it unless a straight line
    fits it as well as the disc (RMS ``rms``; the BLAS dot products of that test stay
    in numpy), and -1 or -2 say the same of a piece partly hidden (one edge nearer).
    ``fit`` (P, 2) is the circle-fit estimator's centre (`segmentation._centre`: the
    fit, or the shortest beam + r when the fit is unfit or 1-2 hits) and ``residual``
    the RMS distance of the piece from that circle."""
    fl = np.ascontiguousarray(flat, dtype=np.int64).reshape(-1)
    st = np.ascontiguousarray(starts, dtype=np.int64).reshape(-1)
    r, a, p, s = _sweep_arrays(r_all, a_all, pts_all, sig)
    if st.shape[0] < 1:
        raise ValueError("starts must hold at least one offset")
    P = st.shape[0] - 1
    sizes = np.diff(st)
    if P and (st[0] < 0 or st[P] > fl.shape[0] or (sizes < 0).any()):
        raise ValueError(f"starts {st} do not cut the {fl.shape[0]} indices into pieces")
    if P and (sizes == 0).any():
        raise ZeroDivisionError("division by zero")  # an empty piece: the mean of nothing
    _check_index(fl, r.shape[0])
    code = np.zeros(P, np.int64)
    lo_out = np.zeros(P, np.int64)
    hi_out = np.zeros(P, np.int64)
    fit = np.full((P, 2), np.nan)
    rms_out = np.full(P, np.nan)
    resid = np.full(P, np.nan)
    work = np.empty(8 * int(sizes.max()) if P else 1)
    if fl.shape[0] == 0:
        fl = np.zeros(1, np.int64)  # no piece: nothing is read
    discs_c(fl, st, r, a, p, s, radius, code, lo_out, hi_out, fit, rms_out, resid, work)
    return code, lo_out, hi_out, fit, rms_out, resid


def segment(r_all, a_all, double radius, double range_noise, double range_floor, int64_t max_gap,
            double dropout):
    """`segmentation.segment_scan`'s rule on one sweep (its ranges and beam angles):
    ``(pts, order, beg, end, partial, fit, residual)``: the hit points (n, 2), and per
    cluster kept, its beams ``order[beg:end]``, whether it is partly hidden, the fit
    estimator's centre (`segmentation._centre` with ``"fit"``) and the RMS distance of its
    hits from that circle."""
    cdef const double[::1] r = _c_f64(r_all, 1)
    cdef const double[::1] a = _c_f64(a_all, 1)
    cdef Py_ssize_t n = r.shape[0], k
    if a.shape[0] != n:
        raise ValueError(f"ranges {r.shape} and angles {a.shape} must have one entry per beam")
    pts = np.zeros((n, 2))
    sig = np.empty(n)
    order = np.empty(n, np.int64)
    beg = np.empty(n, np.int64)
    end = np.empty(n, np.int64)
    code = np.empty(n, np.int64)
    fit = np.empty((n, 2))
    resid = np.empty(n)
    cdef double[:, ::1] pv = pts
    cdef double[::1] sv = sig, rv = resid
    cdef double[:, ::1] fv = fit
    cdef int64_t[::1] ov = order, bv = beg, ev = end, cv = code
    if n == 0:
        k = 0
    else:
        k = segment_c(
            &r[0], &a[0], n, radius, range_noise, range_floor, max_gap, dropout, &pv[0, 0],
            &sv[0], &ov[0], &bv[0], &ev[0], &cv[0], &fv[0, 0], &rv[0],
        )
    return pts, order, beg[:k], end[:k], code[:k] < 0, fit[:k], resid[:k]
