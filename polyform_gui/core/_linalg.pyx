# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False, cdivision=True
"""The engine's linear algebra: Cholesky factor, solve and inverse, small dense solves,
least squares and dot products, in plain C loops whose order is fixed.

Why not BLAS and LAPACK. OpenBLAS, behind numpy and scipy, picks its kernels by the CPU
(``OPENBLAS_CORETYPE``: SSE3, AVX, AVX2 with fused multiply-adds, AVX-512; NEON on
aarch64) and splits large products between threads, and each kernel adds its terms in
its own order, with or without fused multiply-adds. Their results differ in the last
bits, and the engine's decisions (a gate, a wait, a re-plan) amplify the last bits into
another run. The loops here do the same operations in the same order on every CPU:

- every sum is a plain left-to-right sum (`dot`), never split across lanes or threads;
- the updates of whole rows (``row[j] -= f * other[j]``) are element by element: a
  compiler may run them in vector registers, which changes nothing, since each element
  sees the same two operations in the same order;
- ``-ffp-contract=off`` (setup.py) keeps the compiler from fusing a multiply and an add,
  and ``sqrt`` is IEEE-exact everywhere.

Layouts. Matrices are row-major. The Cholesky routines factor A = U^T U with U upper
(row k of U is contiguous, so the elimination updates whole rows), read A's upper
triangle, and leave the lower triangle alone; for a symmetric matrix in C order that is
the same memory LAPACK's column-major ``uplo="U"`` reads. `lstsq` takes its matrix
column-major (columns are what one-sided Jacobi rotates).

The ``def`` functions at the end are the Python face, for tests and benchmarks.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport fabs, isfinite, sqrt
from libc.stdlib cimport free, malloc
from libc.string cimport memcpy

cnp.import_array()


cdef double dot(const double* x, Py_ssize_t sx, const double* y, Py_ssize_t sy,
                Py_ssize_t n) noexcept nogil:
    cdef double s = 0.0
    cdef Py_ssize_t k
    for k in range(n):
        s = s + x[k * sx] * y[k * sy]
    return s


cdef extern from *:
    """
    /* Row updates of four rows at once: dst[j] -= f0 r0[j], then f1 r1[j], f2 r2[j],
       f3 r3[j] (pf_sub4), or += (pf_add4), for j0 <= j < n; each element sees its four
       operations in this order, whatever width of vector register runs them, so the
       AVX2 code and the baseline (pf_clones.h) give the same bits. */
    #include "pf_clones.h"
    PF_CLONES_AVX2 static void pf_sub4(double* __restrict dst, const double* __restrict r0,
                                  const double* __restrict r1, const double* __restrict r2,
                                  const double* __restrict r3, double f0, double f1,
                                  double f2, double f3, Py_ssize_t j0, Py_ssize_t n) {
        for (Py_ssize_t j = j0; j < n; j++) {
            double t = dst[j];
            t = t - f0 * r0[j];
            t = t - f1 * r1[j];
            t = t - f2 * r2[j];
            t = t - f3 * r3[j];
            dst[j] = t;
        }
    }
    PF_CLONES_AVX2 static void pf_sub8(double* __restrict dst, const double* __restrict r,
                                  Py_ssize_t stride, const double* __restrict f,
                                  Py_ssize_t j0, Py_ssize_t n) {
        /* the same for eight rows r, r + stride, ... r + 7 stride, factors f[0..7] */
        const double *r0 = r, *r1 = r + stride, *r2 = r + 2 * stride, *r3 = r + 3 * stride;
        const double *r4 = r + 4 * stride, *r5 = r + 5 * stride, *r6 = r + 6 * stride;
        const double *r7 = r + 7 * stride;
        double f0 = f[0], f1 = f[1], f2 = f[2], f3 = f[3], f4 = f[4], f5 = f[5],
               f6 = f[6], f7 = f[7];
        for (Py_ssize_t j = j0; j < n; j++) {
            double t = dst[j];
            t = t - f0 * r0[j];
            t = t - f1 * r1[j];
            t = t - f2 * r2[j];
            t = t - f3 * r3[j];
            t = t - f4 * r4[j];
            t = t - f5 * r5[j];
            t = t - f6 * r6[j];
            t = t - f7 * r7[j];
            dst[j] = t;
        }
    }
    PF_CLONES_AVX2 static void pf_add4(double* __restrict dst, const double* __restrict r0,
                                  const double* __restrict r1, const double* __restrict r2,
                                  const double* __restrict r3, double f0, double f1,
                                  double f2, double f3, Py_ssize_t j0, Py_ssize_t n) {
        for (Py_ssize_t j = j0; j < n; j++) {
            double t = dst[j];
            t = t + f0 * r0[j];
            t = t + f1 * r1[j];
            t = t + f2 * r2[j];
            t = t + f3 * r3[j];
            dst[j] = t;
        }
    }
    /* Four rows of the inverse at once (chol_inverse): entries (i0 + r, j0 + c), r < 4,
       c < 8, of sum over k >= i0 + r of W[k, i0 + r] W[k, j0 + c], added in the order of
       k from 0.0 (the first term added to 0.0, as the row by row loop does), W = V^T in
       the lower triangle of u (row k of W is row k of u), into out[8 r + c]. Columns
       beyond a row's diagonal are computed and not used. */
    PF_CLONES_AVX2 static void pf_tile4x8(const double* __restrict u, Py_ssize_t n, Py_ssize_t i0,
                                     Py_ssize_t j0, double* __restrict out) {
        double a0[8], a1[8], a2[8], a3[8];
        const double* w = u + i0 * n;
        for (int c = 0; c < 8; c++)
            a0[c] = 0.0 + w[i0] * w[j0 + c];
        w += n;
        for (int c = 0; c < 8; c++) {
            a0[c] = a0[c] + w[i0] * w[j0 + c];
            a1[c] = 0.0 + w[i0 + 1] * w[j0 + c];
        }
        w += n;
        for (int c = 0; c < 8; c++) {
            a0[c] = a0[c] + w[i0] * w[j0 + c];
            a1[c] = a1[c] + w[i0 + 1] * w[j0 + c];
            a2[c] = 0.0 + w[i0 + 2] * w[j0 + c];
        }
        w += n;
        for (int c = 0; c < 8; c++)
            a3[c] = 0.0;
        for (Py_ssize_t k = i0 + 3; k < n; k++, w += n) {
            double f0 = w[i0], f1 = w[i0 + 1], f2 = w[i0 + 2], f3 = w[i0 + 3];
            for (int c = 0; c < 8; c++) {
                double x = w[j0 + c];
                a0[c] = a0[c] + f0 * x;
                a1[c] = a1[c] + f1 * x;
                a2[c] = a2[c] + f2 * x;
                a3[c] = a3[c] + f3 * x;
            }
        }
        for (int c = 0; c < 8; c++) {
            out[c] = a0[c];
            out[8 + c] = a1[c];
            out[16 + c] = a2[c];
            out[24 + c] = a3[c];
        }
    }
    """
    void _tile4x8 "pf_tile4x8"(const double* u, Py_ssize_t n, Py_ssize_t i0, Py_ssize_t j0,
                               double* out) noexcept nogil
    void _sub4 "pf_sub4"(double* dst, const double* r0, const double* r1, const double* r2,
                         const double* r3, double f0, double f1, double f2, double f3,
                         Py_ssize_t j0, Py_ssize_t n) noexcept nogil
    void _sub8 "pf_sub8"(double* dst, const double* r, Py_ssize_t stride, const double* f,
                         Py_ssize_t j0, Py_ssize_t n) noexcept nogil
    void _add4 "pf_add4"(double* dst, const double* r0, const double* r1, const double* r2,
                         const double* r3, double f0, double f1, double f2, double f3,
                         Py_ssize_t j0, Py_ssize_t n) noexcept nogil


cdef int chol_factor(double* a, Py_ssize_t n) noexcept nogil:
    # right-looking, eight rows at a time: rows k0..k0+7 of U from the reduced rows (each
    # reducing the next ones of the eight), then every row below reduced by the outer
    # products of those eight, in one pass (upper triangle only). Each entry sees the
    # subtractions of rows 0, 1, 2, ... in that order.
    cdef Py_ssize_t k0 = 0, kb, k, i, j
    cdef double d, f
    cdef double* rk
    cdef double* ri
    cdef double fs[8]
    while k0 < n:
        kb = n - k0 if n - k0 < 8 else 8
        for k in range(k0, k0 + kb):
            rk = a + k * n
            d = rk[k]
            if not (d > 0.0) or not isfinite(d):
                return <int>(k + 1)
            d = sqrt(d)
            rk[k] = d
            f = 1.0 / d
            for j in range(k + 1, n):
                rk[j] = rk[j] * f
            for i in range(k + 1, k0 + kb):
                f = rk[i]
                ri = a + i * n
                for j in range(i, n):
                    ri[j] = ri[j] - f * rk[j]
        if kb == 8:
            rk = a + k0 * n
            for i in range(k0 + 8, n):
                for j in range(8):
                    fs[j] = rk[j * n + i]
                _sub8(a + i * n, rk, n, fs, i, n)
        k0 += kb
    return 0


cdef void chol_solve(const double* u, Py_ssize_t n, double* b) noexcept nogil:
    cdef Py_ssize_t k, j
    cdef double y
    cdef const double* rk
    # U^T y = b: y[k] from b[k], then row k of U times y[k] off the rest of b
    for k in range(n):
        rk = u + k * n
        y = b[k] / rk[k]
        b[k] = y
        for j in range(k + 1, n):
            b[j] = b[j] - rk[j] * y
    # U x = y, from the last row up
    for k in range(n - 1, -1, -1):
        rk = u + k * n
        b[k] = (b[k] - dot(rk + k + 1, 1, b + k + 1, 1, n - k - 1)) / rk[k]


cdef int _upper_inverse(double* u, Py_ssize_t n, double* row) noexcept nogil:
    """U (upper) becomes V = inv(U) in place, from the last row up: row i of V is
    (e_i - sum over k > i, in order, of U[i, k] V[k, :]) / U[i, i], four rows k of V in
    one pass."""
    cdef Py_ssize_t i, k, j
    cdef double f, f0, f1, f2, f3, d
    cdef double* ri
    cdef const double* v0
    for i in range(n - 1, -1, -1):
        ri = u + i * n
        d = ri[i]
        if d == 0.0:
            return <int>(i + 1)
        for j in range(i, n):
            row[j] = 0.0
        row[i] = 1.0
        k = i + 1
        while k + 4 <= n:
            v0 = u + k * n  # rows k..k+3 of V, zero left of their diagonals
            f0 = ri[k]
            f1 = ri[k + 1]
            f2 = ri[k + 2]
            f3 = ri[k + 3]
            row[k] = row[k] - f0 * v0[k]
            row[k + 1] = row[k + 1] - f0 * v0[k + 1]
            row[k + 1] = row[k + 1] - f1 * v0[n + k + 1]
            row[k + 2] = row[k + 2] - f0 * v0[k + 2]
            row[k + 2] = row[k + 2] - f1 * v0[n + k + 2]
            row[k + 2] = row[k + 2] - f2 * v0[2 * n + k + 2]
            _sub4(row, v0, v0 + n, v0 + 2 * n, v0 + 3 * n, f0, f1, f2, f3, k + 3, n)
            k += 4
        while k < n:
            f = ri[k]
            v0 = u + k * n
            for j in range(k, n):
                row[j] = row[j] - f * v0[j]
            k += 1
        f = 1.0 / d
        for j in range(i, n):
            ri[j] = row[j] * f
    return 0


cdef int chol_inverse(double* u, Py_ssize_t n, double* row) noexcept nogil:
    # inv(A) = V V^T with V = inv(U) upper. With W = V^T (lower, written over the lower
    # triangle), entry (i, j), j <= i, is the sum over k >= i of W[k, i] W[k, j], added
    # in the order of k from 0.0. Four rows i at a time (`pf_tile4x8`, eight columns a
    # tile, the last tile shifted left to end at column n), into a buffer that then takes
    # their place: rows i..i+3 of W are not needed after rows i..i+3 of the inverse.
    # The rows left over (and all of them below eight, or without memory for the buffer)
    # one at a time: the rows k >= i of W times W[k, i], added up four rows at a time.
    # The upper triangle is then mirrored.
    cdef int info = _upper_inverse(u, n, row)
    cdef Py_ssize_t i = 0, j, k, j0, js, r
    cdef double f
    cdef const double* wk
    cdef double tile[32]
    cdef double* buf
    if info != 0:
        return info
    for i in range(n):
        for j in range(i + 1, n):
            u[j * n + i] = u[i * n + j]
    i = 0
    buf = <double*>malloc(4 * n * sizeof(double)) if n >= 8 else NULL
    if buf != NULL:
        while i + 4 <= n:
            j0 = 0
            while j0 < i + 4:
                js = j0 if j0 + 8 <= n else n - 8
                _tile4x8(u, n, i, js, tile)
                for r in range(4):
                    memcpy(buf + r * n + js, tile + 8 * r, 8 * sizeof(double))
                j0 += 8
            for r in range(4):
                memcpy(u + (i + r) * n, buf + r * n, (i + r + 1) * sizeof(double))
            i += 4
        free(buf)
    while i < n:
        for j in range(i + 1):
            row[j] = 0.0
        k = i
        while k + 4 <= n:
            wk = u + k * n
            _add4(row, wk, wk + n, wk + 2 * n, wk + 3 * n, wk[i], wk[n + i], wk[2 * n + i],
                  wk[3 * n + i], 0, i + 1)
            k += 4
        while k < n:
            wk = u + k * n
            f = wk[i]
            for j in range(i + 1):
                row[j] = row[j] + f * wk[j]
            k += 1
        for j in range(i + 1):
            u[i * n + j] = row[j]
        i += 1
    for i in range(n):
        for j in range(i + 1, n):
            u[i * n + j] = u[j * n + i]
    return 0


cdef int chol_inverse_blocks(double* u, Py_ssize_t n, double* out, double* row) noexcept nogil:
    cdef int info = _upper_inverse(u, n, row)
    cdef Py_ssize_t m = n // 3, b, r, c, i, j
    cdef double v
    if info != 0:
        return info
    for b in range(m):
        for r in range(3):
            i = 3 * b + r
            for c in range(r, 3):
                j = 3 * b + c
                v = dot(u + i * n + j, 1, u + j * n + j, 1, n - j)
                out[9 * b + 3 * r + c] = v
                out[9 * b + 3 * c + r] = v
    return 0


cdef int lu_solve(double* a, Py_ssize_t n, double* b, Py_ssize_t nrhs) noexcept nogil:
    cdef Py_ssize_t k, i, j, p
    cdef double big, t, f
    cdef double* rk
    cdef double* ri
    cdef int info = 0
    for k in range(n):
        p = k
        big = fabs(a[k * n + k])
        for i in range(k + 1, n):
            t = fabs(a[i * n + k])
            if t > big:
                big = t
                p = i
        if p != k:
            for j in range(n):
                t = a[k * n + j]
                a[k * n + j] = a[p * n + j]
                a[p * n + j] = t
            for j in range(nrhs):
                t = b[k * nrhs + j]
                b[k * nrhs + j] = b[p * nrhs + j]
                b[p * nrhs + j] = t
        rk = a + k * n
        if rk[k] == 0.0:
            if info == 0:
                info = <int>(k + 1)
            continue
        for i in range(k + 1, n):
            ri = a + i * n
            f = ri[k] / rk[k]
            ri[k] = f
            if f == 0.0:
                continue
            for j in range(k + 1, n):
                ri[j] = ri[j] - f * rk[j]
            for j in range(nrhs):
                b[i * nrhs + j] = b[i * nrhs + j] - f * b[k * nrhs + j]
    if info != 0:
        return info
    for k in range(n - 1, -1, -1):
        rk = a + k * n
        for j in range(nrhs):
            t = b[k * nrhs + j]
            for i in range(k + 1, n):
                t = t - rk[i] * b[i * nrhs + j]
            b[k * nrhs + j] = t / rk[k]
    return 0


cdef int solve3(const double* a, Py_ssize_t row_stride, double* b,
                Py_ssize_t nrhs) noexcept nogil:
    cdef double lu[9]
    cdef int r, c
    for r in range(3):
        for c in range(3):
            lu[3 * r + c] = a[r * row_stride + c]
    return lu_solve(lu, 3, b, nrhs)


cdef int lstsq(double* a, Py_ssize_t m, Py_ssize_t n, double* b, double rcond,
               double* x) noexcept nogil:
    # one-sided Jacobi (Hestenes): rotate pairs of A's columns until every pair is
    # orthogonal to working precision, accumulating the rotations in V; then A V = U S
    # with S the columns' norms, and x = V S^+ U^T b.
    cdef double v[64]
    cdef double coef[8]
    cdef double alpha, beta, gamma, zeta, t, c, s, ap, aq, smax, cut
    cdef double* cp
    cdef double* cq
    cdef Py_ssize_t p, q, i, j, sweep
    cdef bint rotated
    cdef int rank = 0
    if n > 8:
        return -1
    for i in range(n * n):
        v[i] = 0.0
    for i in range(n):
        v[i * n + i] = 1.0
    for sweep in range(60):
        rotated = False
        for p in range(n - 1):
            cp = a + p * m
            for q in range(p + 1, n):
                cq = a + q * m
                alpha = dot(cp, 1, cp, 1, m)
                beta = dot(cq, 1, cq, 1, m)
                gamma = dot(cp, 1, cq, 1, m)
                if gamma == 0.0 or fabs(gamma) <= 1e-15 * sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = 1.0 / (fabs(zeta) + sqrt(1.0 + zeta * zeta))
                if zeta < 0.0:
                    t = -t
                c = 1.0 / sqrt(1.0 + t * t)
                s = c * t
                for i in range(m):
                    ap = cp[i]
                    aq = cq[i]
                    cp[i] = c * ap - s * aq
                    cq[i] = s * ap + c * aq
                for i in range(n):  # V's columns p and q (V row-major, n x n)
                    ap = v[i * n + p]
                    aq = v[i * n + q]
                    v[i * n + p] = c * ap - s * aq
                    v[i * n + q] = s * ap + c * aq
        if not rotated:
            break
    else:
        return -1
    smax = 0.0
    for j in range(n):
        coef[j] = sqrt(dot(a + j * m, 1, a + j * m, 1, m))
        if coef[j] > smax:
            smax = coef[j]
    cut = rcond * smax
    for j in range(n):
        s = coef[j]
        if s > cut and s > 0.0:
            coef[j] = dot(a + j * m, 1, b, 1, m) / (s * s)
            rank += 1
        else:
            coef[j] = 0.0
    for i in range(n):
        x[i] = dot(v + i * n, 1, coef, 1, n)
    return rank


# ---------------------------------------------------------------- the Python face


def _square(a, name):
    arr = np.array(a, dtype=np.float64, order="C", copy=True)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1]:
        raise ValueError(f"{name}: a square matrix, not shape {arr.shape}")
    return arr


def cholesky(a):
    """(U, info): U upper with a = U^T U from ``a``'s upper triangle (its lower triangle
    zero), and 0; or info = k >= 1 where the k-th leading minor is not positive
    definite (U then undefined)."""
    arr = _square(a, "cholesky")
    cdef double[:, ::1] v = arr
    cdef Py_ssize_t n = arr.shape[0]
    cdef int info = 0
    if n:
        info = chol_factor(&v[0, 0], n)
    return np.triu(arr), info


def cho_solve(u, b):
    """The solution of U^T U x = b for U from `cholesky`."""
    cdef const double[:, ::1] uv = np.ascontiguousarray(u, dtype=np.float64)
    x = np.array(b, dtype=np.float64, copy=True).reshape(-1)
    cdef double[::1] xv = x
    if xv.shape[0] != uv.shape[0] or uv.shape[0] != uv.shape[1]:
        raise ValueError("cho_solve: U (n, n) and b (n,)")
    if xv.shape[0]:
        chol_solve(&uv[0, 0], uv.shape[0], &xv[0])
    return x


def spd_inverse(a):
    """(inv(a), info) of the symmetric positive definite ``a`` (its upper triangle read),
    symmetric to the bit; info as `cholesky`'s (the inverse then undefined)."""
    arr = _square(a, "spd_inverse")
    cdef double[:, ::1] v = arr
    cdef Py_ssize_t n = arr.shape[0]
    cdef int info = 0
    cdef double* row
    if n == 0:
        return arr, 0
    info = chol_factor(&v[0, 0], n)
    if info != 0:
        return arr, info
    row = <double*>malloc(n * sizeof(double))
    if row == NULL:
        raise MemoryError()
    chol_inverse(&v[0, 0], n, row)
    free(row)
    return arr, 0


def _factor(u, name):
    arr = _square(u, name)
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: the factor must be finite")
    return arr


def factor_inverse(u):
    """(inv(U^T U), info) from U (upper, as `cholesky` returns it; its lower triangle is
    not read), both triangles, symmetric to the bit; info k >= 1: U[k-1, k-1] is 0."""
    arr = _factor(u, "factor_inverse")
    cdef double[:, ::1] v = arr
    cdef Py_ssize_t n = arr.shape[0]
    cdef int info
    if n == 0:
        return arr, 0
    cdef double* row = <double*>malloc(n * sizeof(double))
    if row == NULL:
        raise MemoryError()
    info = chol_inverse(&v[0, 0], n, row)
    free(row)
    return arr, info


def factor_inverse_blocks(u):
    """(blocks (m, 3, 3), info): the diagonal 3 x 3 blocks of inv(U^T U) from U (3 m x
    3 m, upper, as `cholesky` returns it); info as `factor_inverse`'s."""
    arr = _factor(u, "factor_inverse_blocks")
    cdef double[:, ::1] v = arr
    cdef Py_ssize_t n = arr.shape[0]
    if n % 3:
        raise ValueError(f"factor_inverse_blocks: a side that is a multiple of 3, not {n}")
    out = np.zeros((n // 3, 3, 3))
    cdef double[:, :, ::1] ov = out
    cdef int info
    if n == 0:
        return out, 0
    cdef double* row = <double*>malloc(n * sizeof(double))
    if row == NULL:
        raise MemoryError()
    info = chol_inverse_blocks(&v[0, 0], n, &ov[0, 0, 0], row)
    free(row)
    return out, info


def spd_inverse_blocks(a):
    """(blocks (m, 3, 3), info): the diagonal 3 x 3 blocks of inv(a), a (3 m, 3 m)
    symmetric positive definite; info as `cholesky`'s."""
    arr = _square(a, "spd_inverse_blocks")
    cdef double[:, ::1] v = arr
    cdef Py_ssize_t n = arr.shape[0]
    if n % 3:
        raise ValueError(f"spd_inverse_blocks: a side that is a multiple of 3, not {n}")
    out = np.zeros((n // 3, 3, 3))
    cdef double[:, :, ::1] ov = out
    cdef int info = 0
    cdef double* row
    if n == 0:
        return out, 0
    info = chol_factor(&v[0, 0], n)
    if info != 0:
        return out, info
    row = <double*>malloc(n * sizeof(double))
    if row == NULL:
        raise MemoryError()
    chol_inverse_blocks(&v[0, 0], n, &ov[0, 0, 0], row)
    free(row)
    return out, 0


def solve(a, b):
    """(x, info): a x = b by Gaussian elimination with partial pivoting, b (n,) or
    (n, k); info k >= 1 where the k-th pivot is exactly zero."""
    arr = _square(a, "solve")
    bb = np.array(b, dtype=np.float64, order="C", copy=True)
    if bb.shape[0] != arr.shape[0] or bb.ndim not in (1, 2):
        raise ValueError(f"solve: b with {arr.shape[0]} rows, not shape {bb.shape}")
    x = bb.reshape(arr.shape[0], -1)
    cdef double[:, ::1] av = arr
    cdef double[:, ::1] xv = x
    cdef int info = 0
    if arr.shape[0] and x.shape[1]:
        info = lu_solve(&av[0, 0], arr.shape[0], &xv[0, 0], x.shape[1])
    return x.reshape(bb.shape), info


def least_squares(a, b, double rcond=-1.0):
    """(x, rank): the minimal-norm least-squares solution of a x = b, a (m, n) with
    n <= 8; ``rcond`` < 0: eps * max(m, n), numpy's lstsq's default."""
    A = np.asfortranarray(np.array(a, dtype=np.float64, copy=True))
    bb = np.array(b, dtype=np.float64, copy=True).reshape(-1)
    if A.ndim != 2 or A.shape[1] > 8 or bb.shape[0] != A.shape[0]:
        raise ValueError(f"least_squares: a (m, n <= 8) and b (m,), not {A.shape}, {bb.shape}")
    cdef Py_ssize_t m = A.shape[0], n = A.shape[1]
    if rcond < 0.0:
        rcond = np.finfo(np.float64).eps * max(m, n)
    flat = A.reshape(-1, order="F")
    cdef double[::1] av = flat
    cdef double[::1] bv = bb
    x = np.zeros(n)
    cdef double[::1] xv = x
    cdef int rank = 0
    if m and n:
        rank = lstsq(&av[0], m, n, &bv[0], rcond, &xv[0])
    return x, rank


def dot_product(x, y):
    """x[0] y[0] + x[1] y[1] + ..., added left to right."""
    cdef const double[::1] xv = np.ascontiguousarray(x, dtype=np.float64).reshape(-1)
    cdef const double[::1] yv = np.ascontiguousarray(y, dtype=np.float64).reshape(-1)
    if xv.shape[0] != yv.shape[0]:
        raise ValueError(f"dot_product: two vectors of one length, not {xv.shape[0]} and {yv.shape[0]}")
    if xv.shape[0] == 0:
        return 0.0
    return dot(&xv[0], 1, &yv[0], 1, xv.shape[0])
