# cython: language_level=3
# The compiled cores of `_supervision` (the leader's collision checks, the priority rule
# and the contacts between the true robots), for compiled callers to cimport. Arrays are
# C-contiguous float64 (double), int64 (int64_t) and numpy bools (npy_bool); nothing here
# allocates, raises or needs the GIL. Each core does what the `_supervision` function of
# the same name without "_c" does, into the buffers it is given.

from libc.math cimport INFINITY, NAN
from libc.stdint cimport int64_t
from numpy cimport npy_bool


cdef inline double nanmin_step(double m, double d) noexcept nogil:
    """One step of ``np.min``: nan wins, as it does there."""
    if m != m or d != d:
        return NAN
    return d if d < m else m


cdef inline double nan_to_num(double x) noexcept nogil:
    """``np.nan_to_num(x)``: nan to 0, infinities to the largest finite floats."""
    if x != x:
        return 0.0
    if x == INFINITY:
        return 1.7976931348623157e308
    if x == -INFINITY:
        return -1.7976931348623157e308
    return x


cdef inline bint before(double ra, int64_t ia, double rb, int64_t ib) noexcept nogil:
    """Whether (-ra, ia) sorts before (-rb, ib) as ``np.lexsort`` sorts (nan last)."""
    cdef double a = -ra, b = -rb
    if a != a:
        return b != b and ia < ib
    if b != b:
        return True
    return a < b or (a == b and ia < ib)


cdef void predict_positions_c(
    const double[:, ::1] pose, const double[::1] v, const double[::1] w,
    const double[::1] taus, double[:, :, ::1] out,
) noexcept nogil

cdef double close_pairs_c(
    const double[:, ::1] xy, double limit, int64_t[::1] pa, int64_t[::1] pb,
    double[::1] pd, Py_ssize_t *count,
) noexcept nogil

cdef void crowding_c(
    const double[:, ::1] here, const double[:, :, ::1] future, const npy_bool[::1] movers,
    double clear, double hard, const double[::1] doubt, double slack,
    npy_bool[:, ::1] vs_future, npy_bool[:, ::1] vs_standing,
) noexcept nogil

cdef void clear_to_move_c(
    const npy_bool[:, ::1] vs_future, const npy_bool[:, ::1] vs_standing,
    const npy_bool[::1] movers, const double[::1] remaining, npy_bool[::1] cleared,
    int64_t[::1] order, int64_t[::1] rank, npy_bool[::1] conflicted,
) noexcept nogil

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
) noexcept nogil
