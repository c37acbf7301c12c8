# cython: language_level=3
# The compiled cores of `_kinematics` (the exact arc integration, the true robots' motion
# with wheel slip and the filter's prediction, and the arrival test), for compiled callers
# to cimport. Arrays are C-contiguous float64 (double), int64 (int64_t), int8 (states) and
# numpy bools (npy_bool); nothing here allocates, raises or needs the GIL. Each core does
# what the `_kinematics` function of the same name without "_c" does, into the buffers it
# is given.

cimport cython
from libc.float cimport DBL_EPSILON
from libc.math cimport M_PI, fmod

from polyform_gui.core._pfmath cimport pf_sin as sin
from libc.stdint cimport int8_t
from numpy cimport npy_bool


@cython.cdivision(True)  # y is not 0
cdef inline double sinc(double x) noexcept nogil:
    """``np.sinc`` as numpy computes it: sin(pi x) / (pi x), eps in place of 0."""
    cdef double y = M_PI * x
    if y == 0.0:
        y = DBL_EPSILON  # numpy's float64 eps
    return sin(y) / y


@cython.cdivision(True)  # the remainder is Python's, written out
cdef inline double wrap(double a) noexcept nogil:
    """`geometry.wrap_angle`, Python's float ``%``: ``(a + pi) % (2 pi) - pi``."""
    cdef double b = 2.0 * M_PI
    cdef double r = fmod(a + M_PI, b)
    if r != 0.0:
        if r < 0.0:  # the sign of the divisor, as Python's float modulo has it
            r += b
    else:
        r = 0.0  # Python's +0.0 for a zero remainder of a positive divisor
    return r - M_PI


cdef inline double np_max0(double x) noexcept nogil:
    """``np.maximum(x, 0.0)``: nan stays nan, and -0.0 stays -0.0."""
    return x if (x >= 0.0 or x != x) else 0.0


cdef void move_and_predict_c(
    double[:, ::1] true, double[:, ::1] mean, double[:, :, ::1] cov,
    const npy_bool[::1] tracked, const double[::1] v, const double[::1] w,
    const double[:, ::1] z, const double[::1] z_turn, double[::1] travelled,
    double axle, double dt, double travel, double turn, double[:, :, ::1] trans,
) noexcept nogil

cdef void arrivals_c(
    const double[:, ::1] mean, const double[:, ::1] goal, const double[:, :, ::1] cov,
    int8_t[::1] state, const npy_bool[::1] tracked, bint closed, double stop, double tol,
    double confidence, const npy_bool[::1] wants_to_move, const npy_bool[::1] on_vertex,
    int settling, int arrived, int moving, npy_bool[::1] new, npy_bool[::1] lost,
) noexcept nogil
