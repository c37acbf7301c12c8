# cython: language_level=3
# The compiled cores of `_segmentation` (the disc test of a sweep's pieces), for compiled
# callers to cimport. Points are C-contiguous (m, 2) float64 given as a pointer to their
# first value; ``work`` is scratch space of the length each core names. Nothing here
# allocates, raises or needs the GIL; each core does what the `_segmentation` function
# of the same name without "_c" does.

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
# work: 8 times the longest piece
cdef void discs_c(
    const int64_t[::1] flat, const int64_t[::1] starts, const double[::1] r_all,
    const double[::1] a_all, const double[:, ::1] pts_all, const double[::1] sig,
    double radius, int64_t[::1] code, int64_t[::1] lo_out, int64_t[::1] hi_out,
    double[:, ::1] fit, double[::1] rms_out, double[::1] resid, double[::1] work,
) noexcept nogil
