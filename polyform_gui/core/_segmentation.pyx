# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""Segmentation's disc test in compiled loops (the paper's Step 1, eqs. 16-21): the
known-radius circle fit, its RMS, a piece's extent, and step 3 of
`segmentation.segment_scan` for every piece of a sweep at once.

`segmentation` calls these; the cores (``*_c``, declared in ``_segmentation.pxd``) take
pointers and scratch space and need no GIL. The floating-point operations are those of
the numpy expressions they stand for, in the same order: the means add up as numpy's
pairwise sum does, the fit's dot products go through BLAS (``ddot``, as numpy's ``@``),
and hypot, cos, sin and sqrt are the C library's (the build turns off contraction into
fused multiply-adds).
"""

import numpy as np

cimport cython
cimport numpy as cnp
from libc.math cimport INFINITY, NAN, cos, fabs, hypot, isfinite, sin, sqrt
from libc.stdint cimport int64_t
from scipy.linalg.cython_blas cimport ddot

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
    """numpy's dot product of two contiguous vectors: BLAS ddot."""
    cdef int n_ = <int>n, one = 1
    return ddot(&n_, <double*>x, &one, <double*>y, &one)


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


cdef void discs_c(
    const int64_t[::1] flat, const int64_t[::1] starts, const double[::1] r_all,
    const double[::1] a_all, const double[:, ::1] pts_all, const double[::1] sig,
    double radius, int64_t[::1] code, int64_t[::1] lo_out, int64_t[::1] hi_out,
    double[:, ::1] fit, double[::1] rms_out, double[::1] resid, double[::1] work,
) noexcept nogil:
    cdef Py_ssize_t P = starts.shape[0] - 1, n = r_all.shape[0]
    cdef Py_ssize_t p, m, edge, i, c
    cdef const int64_t* cur
    cdef DiscFit a
    cdef double rn, re, margin, fx, fy
    cdef bint near0, near1, far0, far1
    cdef double* w = &work[0]
    for p in range(P):
        code[p] = 0
        lo_out[p] = 0
        hi_out[p] = 0
        fit[p, 0] = NAN
        fit[p, 1] = NAN
        rms_out[p] = NAN
        resid[p] = NAN
    for p in range(P):
        a = accept_disc_c(
            &flat[0] + starts[p], starts[p + 1] - starts[p], &r_all[0], &a_all[0],
            &pts_all[0, 0], &sig[0], radius, w,
        )
        if a.lo < 0:
            continue
        cur = &flat[0] + starts[p] + a.lo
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
            continue
        c = 2 if (not (far0 and far1) and m >= 3) else 1
        code[p] = -c if (near0 or near1) else c
        lo_out[p] = starts[p] + a.lo
        hi_out[p] = starts[p] + a.hi
        rms_out[p] = a.rms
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
        fit[p, 0] = fx
        fit[p, 1] = fy
        for i in range(m):
            w[2 * i] = pts_all[cur[i], 0]
            w[2 * i + 1] = pts_all[cur[i], 1]
        resid[p] = rms_to_circle_c(w, m, fx, fy, radius, w + 2 * m)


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
