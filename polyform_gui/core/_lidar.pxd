# cython: language_level=3
# The compiled cores of `_lidar` (every robot's sweep), for compiled callers to cimport.
# Arrays are C-contiguous float64 (double) and int64 (int64_t); nothing here allocates,
# raises or needs the GIL. Each core does what the `_lidar` function of the same name
# without "_c" does, into the buffers it is given.

from libc.stdint cimport int64_t


cdef void box_row_c(
    double ox, double oy, double th, const double[::1] local, double w, double h,
    double[::1] out, double[::1] cos_a, double[::1] sin_a,
) noexcept nogil

cdef void box_exit_c(
    const double[:, ::1] p, const int64_t[::1] rows, const double[::1] local,
    double w, double h, double[:, ::1] out, double[:, ::1] cos_a, double[:, ::1] sin_a,
) noexcept nogil

cdef void cast_discs_c(
    const double[:, ::1] p, const int64_t[::1] rows, const double[::1] local,
    double radius, double[:, ::1] ranges, int64_t[:, ::1] target,
    const double[:, ::1] cos_a, const double[:, ::1] sin_a, double[::1] best,
) noexcept nogil

cdef bint sweep_ranges_c(
    const double[:, ::1] p, const double[::1] local, double w, double h, double radius,
    double[:, ::1] kept_p, double[:, ::1] walls, double[:, ::1] cos_a, double[:, ::1] sin_a,
    double[:, ::1] ranges, int64_t[:, ::1] target, double[::1] best,
) noexcept nogil

cdef void apply_noise_c(
    double[:, ::1] r, const double[:, ::1] z, double noise_frac, double resolution,
    double min_range, double max_range,
) noexcept nogil
