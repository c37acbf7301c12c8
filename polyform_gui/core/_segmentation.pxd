# cython: language_level=3
# The compiled cores of `_segmentation` (a sweep cut into robot clusters), for compiled
# callers to cimport. Points are C-contiguous (m, 2) float64 given as a pointer to their
# first value; ``work`` is scratch space of the length each core names. None needs the
# GIL, and only segment_c allocates (its scratch) or raises (MemoryError); each does
# what the `_segmentation` function of the same name without "_c" does.

cimport cython
from libc.math cimport NAN, fabs, frexp, isinf, isnan, ldexp, sqrt
from libc.stdint cimport int64_t


cdef struct DiscFit:
    # `accept_disc`'s answer: idx[lo:hi] is the piece a disc fits (lo = hi = -1: none),
    # with the fit's RMS and centre, its start (shortest beam + r) and the longest range
    Py_ssize_t lo
    Py_ssize_t hi
    double rms
    double cx
    double cy
    double px
    double py
    double r_max

cdef double block_sum_c(const double* a, Py_ssize_t lo, Py_ssize_t n) noexcept nogil
cdef double pairwise_sum_c(const double* a, Py_ssize_t lo, Py_ssize_t n) noexcept nogil
cdef double np_mean_c(const double* a, Py_ssize_t n) noexcept nogil
# c: the start in, the centre out (2 values); work: 3 m
cdef void fit_centre_c(
    const double* pts, Py_ssize_t m, double radius, double* c, double* work
) noexcept nogil
# work: m
cdef double rms_to_circle_c(
    const double* pts, Py_ssize_t m, double cx, double cy, double radius, double* work
) noexcept nogil
cdef double extent_c(const double* pts, Py_ssize_t m) noexcept nogil
# work: 8 n
cdef DiscFit accept_disc_c(
    const int64_t* idx, Py_ssize_t n, const double* r_all, const double* a_all,
    const double* pts_all, const double* sig, double radius, double* work,
) noexcept nogil
# one piece idx[:n_idx] of a sweep of n beams: its code (0 dropped, +-1 kept, +-2 kept
# unless straight, negative partly hidden) and, kept, idx[lo:hi] its trimmed piece, fit
# (2 values) the fit estimator's centre, the fit's RMS and the residual; work: 8 n_idx
cdef int64_t disc_piece_c(
    const int64_t* idx, Py_ssize_t n_idx, const double* r_all, const double* a_all,
    const double* pts_all, const double* sig, Py_ssize_t n, double radius, double* work,
    Py_ssize_t* lo, Py_ssize_t* hi, double* fit, double* rms, double* resid,
) noexcept nogil
# work: 8 times the longest piece
cdef void discs_c(
    const int64_t[::1] flat, const int64_t[::1] starts, const double[::1] r_all,
    const double[::1] a_all, const double[:, ::1] pts_all, const double[::1] sig,
    double radius, int64_t[::1] code, int64_t[::1] lo_out, int64_t[::1] hi_out,
    double[:, ::1] fit, double[::1] rms_out, double[::1] resid, double[::1] work,
) noexcept nogil
# Straight lines through k points: the mean of the rows; the scatter's smaller
# eigenvalue (returned) and its unit eigenvector nrm (2) of centred points q; the
# total-least-squares line (m, nrm) (work: 2 k); the largest distance from it (work:
# 3 k); the RMS distance from it (work: 2 k); fitting as well as a disc of RMS rms.
cdef void mean_rows_c(const double* pts, Py_ssize_t k, double* m) noexcept nogil
cdef double scatter_c(const double* q, Py_ssize_t k, double* nrm) noexcept nogil
cdef double tls_line_c(
    const double* pts, Py_ssize_t k, double* m, double* nrm, double* work
) noexcept nogil
cdef double line_dev_c(
    const double* pts, Py_ssize_t k, const double* m, const double* nrm, double* work
) noexcept nogil
cdef double line_rms_c(const double* pts, Py_ssize_t k, double* work) noexcept nogil
cdef bint straight_c(const double* pts, Py_ssize_t k, double rms, double* work) noexcept nogil
# `segmentation.segment_scan` on one sweep (allocates its scratch; MemoryError -> -1)
cdef Py_ssize_t segment_c(
    const double* r, const double* a, Py_ssize_t n, double radius, double range_noise,
    double range_floor, int64_t max_gap, double dropout, double* pts, double* sig,
    int64_t* order, int64_t* beg, int64_t* end, int64_t* code, double* fit, double* resid,
) except -1 nogil


@cython.cdivision(True)  # h > 0 and mx > 0 where they divide
cdef inline double py_hypot(double x, double y) noexcept nogil:
    # Python 3.11's math.hypot(x, y) (Modules/mathmodule.c, vector_norm): not the C
    # library's hypot, whose last bit may differ. Every step is a correctly rounded
    # addition, multiplication or square root, or exact (frexp, ldexp, splitting by
    # 2^27 + 1), so the answer is the same on every IEEE machine.
    cdef double v0 = fabs(x), v1 = fabs(y), mx = 0.0, scale, csum = 1.0, oldcsum
    cdef double frac1 = 0.0, frac2 = 0.0, frac3 = 0.0, t, hi, lo, h, z
    cdef double T27 = 134217729.0  # 2^27 + 1
    cdef int max_e, i
    if v0 > mx:
        mx = v0
    if v1 > mx:
        mx = v1
    if isinf(mx):
        return mx
    if isnan(v0) or isnan(v1):
        return NAN
    if mx == 0.0:
        return mx
    frexp(mx, &max_e)
    if max_e >= -1023:
        scale = ldexp(1.0, -max_e)
        for i in range(2):
            z = (v0 if i == 0 else v1) * scale
            t = z * T27
            hi = t - (t - z)
            lo = z - hi
            z = hi * hi
            oldcsum = csum
            csum += z
            frac1 += (oldcsum - csum) + z
            z = 2.0 * hi * lo
            oldcsum = csum
            csum += z
            frac2 += (oldcsum - csum) + z
            frac3 += lo * lo
        h = sqrt(csum - 1.0 + (frac1 + frac2 + frac3))
        z = h
        t = z * T27
        hi = t - (t - z)
        lo = z - hi
        z = -hi * hi
        oldcsum = csum
        csum += z
        frac1 += (oldcsum - csum) + z
        z = -2.0 * hi * lo
        oldcsum = csum
        csum += z
        frac2 += (oldcsum - csum) + z
        z = -lo * lo
        oldcsum = csum
        csum += z
        frac3 += (oldcsum - csum) + z
        z = csum - 1.0 + (frac1 + frac2 + frac3)
        return (h + z / (2.0 * h)) / scale
    # a subnormal largest value: ldexp(1.0, -max_e) would overflow; divide by it instead
    for i in range(2):
        z = (v0 if i == 0 else v1) / mx
        z = z * z
        oldcsum = csum
        csum += z
        frac1 += (oldcsum - csum) + z
    return mx * sqrt(csum - 1.0 + frac1)
