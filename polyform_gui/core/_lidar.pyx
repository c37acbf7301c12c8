# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""Every robot's sweep (eq. 9) in compiled loops: the arena's walls, the other robots'
discs, and the sensor model's noise, rounding and range window.

`lidar.true_ranges` and the closed loop's sweep (`simulation._Sensor.sweep`) call these;
the cores (``*_c``, declared in ``_lidar.pxd``) take C-contiguous buffers and need no
GIL, for a compiled tick to cimport. The floating-point operations are those of the
numpy expressions they stand for, in the same order, with the engine's cos, sin,
atan2 and asin (``pf_math.h``), sqrt (the build turns off contraction into fused multiply-adds).
"""

import numpy as np

cimport cython
cimport numpy as cnp
from libc.math cimport INFINITY, NAN, M_PI, ceil, floor, isfinite, rint, sqrt
from libc.stdint cimport int64_t

from polyform_gui.core._pfmath cimport (
    pf_sincos as sincos,
    pf_asin as asin,
    pf_atan2 as atan2,
    pf_cos as cos,
    pf_sin as sin,
)

cnp.import_array()


cdef inline double _min(double a, double b) noexcept nogil:
    """Python's min(a, b): ``a`` unless ``b`` is smaller (so a NaN ``a`` stays)."""
    return b if b < a else a


@cython.cdivision(True)
cdef inline int64_t _mod(int64_t a, int64_t n) noexcept nogil:
    """Python's ``a % n`` for n > 0 (never negative)."""
    cdef int64_t k = a % n
    return k + n if k < 0 else k


@cython.cdivision(True)
cdef void box_row_c(
    double ox, double oy, double th, const double[::1] local, double w, double h,
    double[::1] out, double[::1] cos_a, double[::1] sin_a,
) noexcept nogil:
    cdef Py_ssize_t k, nb = local.shape[0]
    cdef double a, ux, uy, tx, ty
    cdef bint inside = ox >= 0.0 and ox <= w and oy >= 0.0 and oy <= h
    for k in range(nb):
        a = th + local[k]
        sincos(a, &uy, &ux)
        cos_a[k] = ux
        sin_a[k] = uy
        if not inside:
            out[k] = NAN
            continue
        if ux > 0.0:
            tx = (w - ox) / ux
        elif ux < 0.0:
            tx = -ox / ux
        else:
            tx = INFINITY
        if uy > 0.0:
            ty = (h - oy) / uy
        elif uy < 0.0:
            ty = -oy / uy
        else:
            ty = INFINITY
        out[k] = _min(tx, ty)


cdef void box_exit_c(
    const double[:, ::1] p, const int64_t[::1] rows, const double[::1] local,
    double w, double h, double[:, ::1] out, double[:, ::1] cos_a, double[:, ::1] sin_a,
) noexcept nogil:
    cdef Py_ssize_t r, i
    for r in range(rows.shape[0]):
        i = rows[r]
        box_row_c(p[i, 0], p[i, 1], p[i, 2], local, w, h, out[r], cos_a[r], sin_a[r])


@cython.cdivision(True)
cdef inline void _cast_row(
    const double[:, ::1] p, Py_ssize_t i, double radius, double step, double[::1] ranges,
    int64_t[::1] target, const double[::1] cos_a, const double[::1] sin_a, double[::1] best,
) noexcept nogil:
    """`cast_discs` for scanner i: its row of ``ranges`` and ``target``."""
    cdef Py_ssize_t n = p.shape[0], nb = best.shape[0]
    cdef Py_ssize_t j, k
    cdef int64_t lo, cnt, q
    cdef double ox = p[i, 0], oy = p[i, 1], th = p[i, 2]
    cdef double r2 = radius * radius
    cdef double rx, ry, c2, d, bearing, half, ux, uy, b, disc, t
    for k in range(nb):
        best[k] = INFINITY
    for j in range(n):
        if j == i:
            continue
        rx = p[j, 0] - ox
        ry = p[j, 1] - oy
        c2 = (rx * rx + ry * ry) - r2
        if not c2 > 0.0:
            continue
        d = sqrt(c2 + r2)
        bearing = atan2(ry, rx) - th
        half = asin(_min(1.0, radius / d)) + 1e-9
        lo = <int64_t>ceil((bearing - half) / step)
        cnt = <int64_t>floor((bearing + half) / step) - lo + 1
        if cnt < 0:
            cnt = 0
        if cnt > nb:
            cnt = nb
        for q in range(cnt):
            k = _mod(lo + q, nb)
            ux = cos_a[k]
            uy = sin_a[k]
            b = ux * rx + uy * ry
            disc = b * b - c2
            if disc >= 0.0 and b > 0.0:
                t = c2 / (b + sqrt(disc))
                if t < best[k]:
                    best[k] = t
                    if t <= ranges[k]:
                        ranges[k] = t
                        target[k] = j


@cython.cdivision(True)  # the callers ask for at least one beam
cdef void cast_discs_c(
    const double[:, ::1] p, const int64_t[::1] rows, const double[::1] local,
    double radius, double[:, ::1] ranges, int64_t[:, ::1] target,
    const double[:, ::1] cos_a, const double[:, ::1] sin_a, double[::1] best,
) noexcept nogil:
    cdef Py_ssize_t r
    cdef double step = 2.0 * M_PI / <double>local.shape[0]
    for r in range(rows.shape[0]):
        _cast_row(p, rows[r], radius, step, ranges[r], target[r], cos_a[r], sin_a[r], best)


@cython.cdivision(True)  # the callers ask for at least one beam
cdef bint sweep_ranges_c(
    const double[:, ::1] p, const double[::1] local, double w, double h, double radius,
    double[:, ::1] kept_p, double[:, ::1] walls, double[:, ::1] cos_a, double[:, ::1] sin_a,
    double[:, ::1] ranges, int64_t[:, ::1] target, double[::1] best,
) noexcept nogil:
    cdef Py_ssize_t i, k, n = p.shape[0], nb = local.shape[0]
    cdef double step = 2.0 * M_PI / <double>nb
    for i in range(n):
        if not (p[i, 0] == kept_p[i, 0] and p[i, 1] == kept_p[i, 1] and p[i, 2] == kept_p[i, 2]):
            box_row_c(p[i, 0], p[i, 1], p[i, 2], local, w, h, walls[i], cos_a[i], sin_a[i])
            kept_p[i, 0] = p[i, 0]
            kept_p[i, 1] = p[i, 1]
            kept_p[i, 2] = p[i, 2]
    for i in range(n):
        for k in range(nb):
            ranges[i, k] = walls[i, k]
    for i in range(n):
        if not (p[i, 0] >= 0.0 and p[i, 0] <= w and p[i, 1] >= 0.0 and p[i, 1] <= h):
            return False
    for i in range(n):
        for k in range(nb):
            target[i, k] = -2  # every beam that returns meets a wall
    for i in range(n):
        _cast_row(p, i, radius, step, ranges[i], target[i], cos_a[i], sin_a[i], best)
    return True


@cython.cdivision(True)
cdef void apply_noise_c(
    double[:, ::1] r, const double[:, ::1] z, double noise_frac, double resolution,
    double min_range, double max_range,
) noexcept nogil:
    cdef Py_ssize_t i, k
    cdef double v
    for i in range(r.shape[0]):
        for k in range(r.shape[1]):
            v = r[i, k]
            if isfinite(v):
                if noise_frac > 0:
                    v = v + noise_frac * v * z[i, k]
                if resolution > 0:
                    v = rint(v / resolution) * resolution
            if v < min_range or v > max_range:
                v = INFINITY
            r[i, k] = v


# --------------------------------------------------------------------------- Python


def _c_f64(a, ndim):
    out = np.ascontiguousarray(a, dtype=np.float64)
    if out.ndim != ndim:
        raise ValueError(f"expected a {ndim}-D array, got shape {out.shape}")
    return out


def _c_i64(a, ndim):
    out = np.ascontiguousarray(a, dtype=np.int64)
    if out.ndim != ndim:
        raise ValueError(f"expected a {ndim}-D array, got shape {out.shape}")
    return out


def _step_of(Py_ssize_t nb):
    if nb == 0:
        raise ZeroDivisionError("float division by zero")  # the beams' step, 2 pi / 0


def box_exit(p, rows, local, double w, double h):
    """(len(rows), beams): distance to the walls of [0, w] x [0, h] along each beam (the
    slab method); nan for a robot outside the arena, which needs the general segment
    test. Also each beam's direction (cosine, sine), for `cast_discs`."""
    cdef const double[:, ::1] p_ = _c_f64(p, 2)
    cdef const int64_t[::1] rows_ = _c_i64(rows, 1)
    cdef const double[::1] local_ = _c_f64(local, 1)
    cdef Py_ssize_t m = rows_.shape[0], nb = local_.shape[0]
    out = np.empty((m, nb))
    cos_a = np.empty((m, nb))
    sin_a = np.empty((m, nb))
    box_exit_c(p_, rows_, local_, w, h, out, cos_a, sin_a)
    return out, cos_a, sin_a


def _in_place(a, dtype):
    """A C-contiguous ``dtype`` buffer for ``a``, which is written back to if it is a copy."""
    if not isinstance(a, np.ndarray) or a.dtype != dtype:
        raise TypeError(f"expected a {np.dtype(dtype)} array to write into, got {type(a).__name__}"
                        f" {getattr(a, 'dtype', '')}")
    return a if a.flags.c_contiguous else np.ascontiguousarray(a)


def cast_discs(p, rows, local, double radius, ranges, target, cos_a, sin_a):
    """Shorten ``ranges`` (len(rows), beams) in place to the nearest robot disc each beam
    hits, and set ``target`` to that robot. Only the beams within asin(r / D) (padded by
    1e-9) of a disc's bearing are intersected, as in `lidar.true_ranges`; a disc ties
    with a wall in the disc's favour and with another disc in the lower index's.
    ``cos_a``, ``sin_a`` are the beams' directions as `box_exit` gives them."""
    cdef const double[::1] local_ = _c_f64(local, 1)
    _step_of(local_.shape[0])
    r_buf = _in_place(ranges, np.float64)
    t_buf = _in_place(target, np.int64)
    cast_discs_c(
        _c_f64(p, 2), _c_i64(rows, 1), local_, radius, r_buf, t_buf,
        _c_f64(cos_a, 2), _c_f64(sin_a, 2), np.empty(local_.shape[0]),
    )
    if r_buf is not ranges:
        ranges[...] = r_buf
    if t_buf is not target:
        target[...] = t_buf


def sweep_ranges(p, local, double w, double h, double radius, kept_p, walls, cos_a, sin_a):
    """Every robot's noise-free ranges in an arena without obstacles: `box_exit`, then
    `cast_discs`, as `lidar.true_ranges` calls them. The second value is False when a
    robot stands outside the arena: then the ranges are not all computed, and the
    caller asks `lidar.true_ranges`, which has the general test for it.

    ``kept_p`` (n, 3) and ``walls``, ``cos_a``, ``sin_a`` (n, beams) are the poses of the
    last call and `box_exit`'s answers for them, updated here in place: a robot whose
    pose is the same, bit for bit, keeps its row (a robot standing still; a nan pose is
    never the same), the others' rows are computed again."""
    cdef const double[:, ::1] p_ = _c_f64(p, 2)
    cdef const double[::1] local_ = _c_f64(local, 1)
    cdef Py_ssize_t n = p_.shape[0], nb = local_.shape[0]
    _step_of(nb)
    bufs = [_in_place(a, np.float64) for a in (kept_p, walls, cos_a, sin_a)]
    ranges = np.empty((n, nb))
    target = np.empty((n, nb), dtype=np.int64)
    inside = sweep_ranges_c(
        p_, local_, w, h, radius, bufs[0], bufs[1], bufs[2], bufs[3], ranges, target,
        np.empty(nb),
    )
    for a, b in zip((kept_p, walls, cos_a, sin_a), bufs):
        if b is not a:
            a[...] = b
    return ranges, bool(inside)


def apply_noise(r, z, double noise_frac, double resolution, double min_range, double max_range):
    """`lidar.measure`'s arithmetic, in place, up to its dropout: each finite range plus
    ``noise_frac`` of itself times its normal draw ``z`` (when ``noise_frac`` > 0),
    rounded to ``resolution`` (when > 0), and lost (inf) outside [min, max]."""
    r_buf = _in_place(r, np.float64)
    if r_buf.ndim != 2:
        raise ValueError(f"expected a 2-D array, got shape {r_buf.shape}")
    z_ = _c_f64(z, 2)
    if noise_frac > 0 and (z_.shape[0] < r_buf.shape[0] or z_.shape[1] < r_buf.shape[1]):
        raise ValueError(f"z has shape {z_.shape}, the ranges {r_buf.shape}")
    apply_noise_c(r_buf, z_, noise_frac, resolution, min_range, max_range)
    if r_buf is not r:
        r[...] = r_buf
