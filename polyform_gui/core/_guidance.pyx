# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""Pure pursuit for every follower in one compiled loop (`guidance.steer`).

`guidance.steer` calls `steer`; the compiled tick (`_tick`) cimports its core `steer_c`
(declared in ``_guidance.pxd``). The floating-point operations are those of the numpy
expressions it stands for, in the same order, with the engine's sin, cos, atan2 and
hypot (``pf_math.h``; the build turns off contraction into fused multiply-adds).
"""

import numpy as np

cimport cython
cimport numpy as cnp
from libc.math cimport INFINITY, NAN, fabs
from libc.stdint cimport int64_t

from polyform_gui.core._pfmath cimport (
    pf_sincos as sincos,
    pf_atan2 as atan2,
    pf_cos as cos,
    pf_hypot as hypot,
    pf_sin as sin,
)
from numpy cimport npy_bool

cnp.import_array()


cdef inline Py_ssize_t _imin(Py_ssize_t a, Py_ssize_t b) noexcept nogil:
    return b if b < a else a


cdef inline double _min(double a, double b) noexcept nogil:
    """Python's min(a, b): ``a`` unless ``b`` is smaller (so a NaN ``a`` stays)."""
    return b if b < a else a


cdef inline double _max(double a, double b) noexcept nogil:
    """Python's max(a, b): ``a`` unless ``b`` is larger (so a NaN ``a`` stays)."""
    return b if b > a else a


@cython.cdivision(True)  # slow_down, l2, wheel_radius, axle and the peak's floor are > 0
cdef void steer_c(
    const double[:, :, ::1] xy, const double[:, ::1] s, const int64_t[::1] count,
    const int64_t[:, ::1] corner, int64_t[::1] progress, npy_bool[::1] spinning,
    const int64_t[::1] rows, bint by_robot, const double[:, ::1] pose,
    const double[:, ::1] goal, double lookahead, const double[::1] v_max,
    double wheel_radius, double axle, double max_wheel_speed, Py_ssize_t window,
    Py_ssize_t span, double slow_down, double creep, double aligned, double turn_in_place,
    double[::1] v_out, double[::1] w_out, double[::1] cross_out, double[::1] goal_out,
) noexcept nogil:
    """Row i steers follower j = rows[i] from pose[q] to goal[q] at most at v_max[q],
    into the outputs' entry q: q = j with ``by_robot`` (arrays over all robots), else
    q = i (arrays over the rows)."""
    cdef Py_ssize_t K = xy.shape[1], m = rows.shape[0]
    cdef double turn_rate = 2.0 * wheel_radius * max_wheel_speed / axle
    cdef Py_ssize_t i, j, q, u, p, start, near, idx, last
    cdef double px, py, pth, best, d, d2, cut, target_s, tx, ty, dx, dy, c, sn, xl, yl, l2
    cdef double alpha, to_goal, v, w, sign, half, peak, k
    cdef bint spin
    for i in range(m):
        j = rows[i]
        q = j if by_robot else i
        px = pose[q, 0]
        py = pose[q, 1]
        pth = pose[q, 2]
        start = progress[j]
        near = -1
        best = 0.0
        # the nearest point's hypot only where the squared distance says it may be the
        # nearest (1e-12 relative above the least: hypot and the squares are within a
        # few ulps of the true distance); nan anywhere takes the whole loop
        cut = INFINITY
        for u in range(window):
            p = _imin(start + u, K - 1)
            dx = xy[j, p, 0] - px
            dy = xy[j, p, 1] - py
            d2 = dx * dx + dy * dy
            if not d2 < cut:
                if d2 != d2:
                    cut = NAN
                    break
                continue
            cut = d2
        if cut == cut:
            cut = cut * (1.0 + 1e-12) + 1e-300
        for u in range(window):
            p = _imin(start + u, K - 1)
            dx = xy[j, p, 0] - px
            dy = xy[j, p, 1] - py
            if cut == cut and not dx * dx + dy * dy <= cut:
                continue
            d = hypot(dx, dy)
            if d != d:  # np.argmin stops at the first nan
                near = p
                best = d
                break
            if near < 0 or d < best:
                near = p
                best = d
        progress[j] = near
        target_s = s[j, near] + lookahead
        idx = near
        for u in range(span):
            if s[j, _imin(near + u, K - 1)] < target_s:
                idx += 1
        last = count[j] - 1
        idx = _imin(idx, last)
        idx = _imin(idx, corner[j, _imin(near + 1, K - 1)])
        if last <= idx:
            tx = goal[q, 0]
            ty = goal[q, 1]
        else:
            tx = xy[j, idx, 0]
            ty = xy[j, idx, 1]
        dx = tx - px
        dy = ty - py
        sincos(pth, &sn, &c)
        xl = c * dx + sn * dy
        yl = -sn * dx + c * dy
        l2 = _max(xl * xl + yl * yl, 1e-12)
        alpha = atan2(yl, xl)
        to_goal = hypot(goal[q, 0] - px, goal[q, 1] - py)
        v = v_max[q] * _min(_max(to_goal / slow_down, creep), 1.0)
        w = 2.0 * yl / l2 * v
        spin = fabs(alpha) > (aligned if spinning[j] else turn_in_place)
        spinning[j] = spin
        if spin:
            sign = 1.0 if alpha > 0.0 else (-1.0 if alpha < 0.0 else 0.0)
            w = sign * turn_rate * _min(1.0, 2.0 * fabs(alpha))
            v = 0.0
        half = 0.5 * w * axle
        peak = _max(fabs(v + half), fabs(v - half)) / wheel_radius
        k = max_wheel_speed / _max(peak, 1e-300) if peak > max_wheel_speed else 1.0
        v_out[q] = v * k
        w_out[q] = w * k
        cross_out[q] = best
        goal_out[q] = to_goal


def steer(
    const double[:, :, ::1] xy, const double[:, ::1] s, const int64_t[::1] count,
    const int64_t[:, ::1] corner, int64_t[::1] progress, npy_bool[::1] spinning,
    const int64_t[::1] rows, const double[:, ::1] pose, const double[:, ::1] goal,
    double lookahead, const double[::1] v_max, double wheel_radius, double axle,
    double max_wheel_speed, Py_ssize_t window, Py_ssize_t span, double slow_down,
    double creep, double aligned, double turn_in_place,
):
    """`guidance.steer` row by row: (v, w, cross-track, to goal); advances ``progress``
    and ``spinning`` in place."""
    m = rows.shape[0]
    v_out, w_out = np.empty(m), np.empty(m)
    cross_out, goal_out = np.empty(m), np.empty(m)
    steer_c(
        xy, s, count, corner, progress, spinning, rows, False, pose, goal, lookahead, v_max,
        wheel_radius, axle, max_wheel_speed, window, span, slow_down, creep, aligned,
        turn_in_place, v_out, w_out, cross_out, goal_out,
    )
    return v_out, w_out, cross_out, goal_out
