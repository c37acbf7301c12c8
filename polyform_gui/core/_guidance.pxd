# cython: language_level=3
# The compiled core of `_guidance` (pure pursuit along the padded polylines), for compiled
# callers to cimport. Arrays are C-contiguous float64 (double), int64 (int64_t) and numpy
# bools (npy_bool); nothing here allocates, raises or needs the GIL. The core does what
# `_guidance.steer` does, into the buffers it is given.

from libc.stdint cimport int64_t
from numpy cimport npy_bool


cdef void steer_c(
    const double[:, :, ::1] xy, const double[:, ::1] s, const int64_t[::1] count,
    const int64_t[:, ::1] corner, int64_t[::1] progress, npy_bool[::1] spinning,
    const int64_t[::1] rows, bint by_robot, const double[:, ::1] pose,
    const double[:, ::1] goal, double lookahead, const double[::1] v_max,
    double wheel_radius, double axle, double max_wheel_speed, Py_ssize_t window,
    Py_ssize_t span, double slow_down, double creep, double aligned, double turn_in_place,
    double[::1] v_out, double[::1] w_out, double[::1] cross_out, double[::1] goal_out,
) noexcept nogil
