# cython: language_level=3
# The compiled cores of `_identification` (the free-space tests of identification), for
# compiled callers to cimport. Arrays are C-contiguous float64 (double), int64 (int64_t)
# and numpy.bool_ seen as bytes (unsigned char, 0 or 1). The free-space cores need no
# GIL and raise nothing; each does what the `_identification` function of the same name
# without "_c" does, into the buffers it is given.

from libc.stdint cimport int64_t


cdef bint free_one_c(
    const double[:, ::1] ranges, Py_ssize_t row, double ox, double oy, double oth,
    double x, double y, double u, double radius, double noise, double floor,
) noexcept nogil

cdef bint hint_one_c(
    const double[:, ::1] ranges, Py_ssize_t row, double ox, double oy, double oth,
    double x, double y, double radius, double noise, double floor, double margin,
) noexcept nogil

cdef bint says_free_c(
    const double[:, ::1] ranges, Py_ssize_t row, double ox, double oy, double oth,
    double x, double y, double u, double radius, double noise, double floor,
    bint strict, double margin,
) noexcept nogil

cdef void free_pairs_c(
    const double[:, ::1] ranges, const int64_t[::1] scanner, const double[:, ::1] pose,
    const double[:, ::1] pts, const double[::1] unc, double radius, double noise,
    double floor, bint strict, double margin, unsigned char[::1] out,
) noexcept nogil

cdef void free_any_c(
    const double[:, ::1] ranges, const int64_t[::1] scanner, const double[:, ::1] pose,
    const double[:, ::1] pts, const double[::1] unc, double radius, double noise,
    double floor, bint strict, double margin, unsigned char[::1] out,
) noexcept nogil

cdef void beams_through_references_c(
    const double[:, ::1] ranges, Py_ssize_t j, const int64_t[::1] h_r,
    const int64_t[::1] q_r, const double[:, ::1] pose, const double[::1] dtheta,
    const double[::1] g_ac, const double[:, ::1] ref_xy, const double[::1] ref_g,
    const int64_t[::1] bound, double radius, double noise, double floor, double margin,
    unsigned char[::1] proved, int64_t[::1] hints,
) noexcept nogil

# Allocates its answer (as many pairs as there are): needs the GIL.
cdef tuple pairs_within_c(
    const double[::1] px, const double[::1] py, const double[:, ::1] refs, double radius
)

# `identification._refine`'s least squares: p (3) in place; work 9 m + 3 doubles
# (m = 2 (nb + ns) >= 4), iwork and lwork unused; 1 placed, 0 wandered off;
# LinAlgError -> -1
cdef int refine_c(
    double* p, const double* w_b, const double* s_b, Py_ssize_t nb, const double* pm,
    const double* q, const double* s_s, Py_ssize_t ns, double radius, double* res_out,
    double* work, int* iwork, int lwork,
) except -1 nogil
