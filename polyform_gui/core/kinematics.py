"""Differential-drive kinematics (paper Section 2, eqs. 1–8) and exact arc integration.

Wheel speeds are angular (rad/s), the wheel radius ``R`` and the axle length ``L`` (the
distance between the two wheels) are in arena units, so ``v`` comes out in arena units
per second and ``w`` in rad/s.

Eq. 8 is used exactly as the paper prints it, ``w = R/L (w_r - w_l)``. With ``L`` the wheel
separation this is also the textbook form: the wheels' rim speeds ``R w_r`` and ``R w_l``
differ by ``w L``, so the ``R/L`` factor is correct as written.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polyform_gui.core import libm
from polyform_gui.core.geometry import wrap_angle

Pose = tuple[float, float, float]


def _check_geometry(wheel_radius: float, axle_length: float) -> None:
    if not wheel_radius > 0.0:
        raise ValueError(f"wheel_radius must be positive, got {wheel_radius!r}")
    if not axle_length > 0.0:
        raise ValueError(f"axle_length must be positive, got {axle_length!r}")


def body_velocity(
    w_right: float, w_left: float, wheel_radius: float, axle_length: float
) -> tuple[float, float]:
    """Linear and angular body velocity from the wheel speeds (eqs. 7–8)."""
    _check_geometry(wheel_radius, axle_length)
    v = 0.5 * wheel_radius * (w_right + w_left)
    w = wheel_radius / axle_length * (w_right - w_left)
    return v, w


def wheel_speeds(
    v: float, w: float, wheel_radius: float, axle_length: float
) -> tuple[float, float]:
    """Right and left wheel speeds giving the body velocity ``(v, w)``: eqs. 7–8 inverted."""
    _check_geometry(wheel_radius, axle_length)
    half_turn = 0.5 * w * axle_length
    return (v + half_turn) / wheel_radius, (v - half_turn) / wheel_radius


def max_speed(wheel_radius: float, max_wheel_speed: float) -> float:
    """Top linear speed, both wheels at the limit (eq. 7): ``R * w_max``."""
    return wheel_radius * max_wheel_speed


def max_turn_rate(wheel_radius: float, axle_length: float, max_wheel_speed: float) -> float:
    """Top in-place turning rate, wheels at ``±w_max`` (eq. 8): ``2 R w_max / L``."""
    _check_geometry(wheel_radius, axle_length)
    return 2.0 * wheel_radius * max_wheel_speed / axle_length


def arc_speed_limit(
    turn_radius: float, wheel_radius: float, axle_length: float, max_wheel_speed: float
) -> float:
    """Top linear speed on an arc of radius ``turn_radius`` (eqs. 7–8).

    With ``w = v / rho`` the outer wheel needs ``v (1 + L / (2 rho)) / R``
    (from :func:`wheel_speeds`), so ``v <= w_max R / (1 + L / (2 rho))``.
    ``turn_radius = inf`` gives :func:`max_speed`; ``0`` gives 0 (pure rotation).
    """
    _check_geometry(wheel_radius, axle_length)
    if turn_radius < 0.0:
        raise ValueError(f"turn_radius must be non-negative, got {turn_radius!r}")
    if turn_radius == 0.0:
        return 0.0
    return max_wheel_speed * wheel_radius / (1.0 + axle_length / (2.0 * turn_radius))


def saturate(
    v: float, w: float, wheel_radius: float, axle_length: float, max_wheel_speed: float
) -> tuple[float, float]:
    """Scale ``(v, w)`` down uniformly so that both wheel speeds are within ``±w_max``.

    Scaling both by one factor keeps the curvature ``w / v``, so a saturated robot still
    follows its planned arc, only slower.
    """
    if max_wheel_speed < 0.0:
        raise ValueError(f"max_wheel_speed must be non-negative, got {max_wheel_speed!r}")
    w_r, w_l = wheel_speeds(v, w, wheel_radius, axle_length)
    peak = max(abs(w_r), abs(w_l))
    if peak <= max_wheel_speed:
        return v, w
    k = max_wheel_speed / peak
    return v * k, w * k


def _sinc(u: float) -> float:
    # sin(u)/u is accurate for any u != 0; the series only avoids the 0/0.
    if abs(u) < 1e-4:
        u2 = u * u
        return 1.0 - u2 / 6.0 + u2 * u2 / 120.0
    return libm.fsin(u) / u


def integrate(pose: Pose | ArrayLike, v: float, w: float, dt: float) -> Pose:
    """Exact pose after ``dt`` at constant ``(v, w)``: eqs. 1–3 integrated in closed form.

    ``x += v/w (sin(t + w dt) - sin t)`` and ``y -= v/w (cos(t + w dt) - cos t)`` are
    rewritten with the half-angle identities as ``v dt sinc(w dt / 2)`` times
    ``(cos, sin)(t + w dt / 2)``, which has no 0/0 at ``w = 0`` and keeps full accuracy
    for tiny ``w`` (the straight-line limit is the same formula). The heading is wrapped
    to ``[-pi, pi)``.
    """
    x, y, theta = (float(c) for c in np.asarray(pose, dtype=float).reshape(3))
    a = w * dt
    mid = theta + 0.5 * a
    chord = v * dt * _sinc(0.5 * a)
    return (x + chord * libm.fcos(mid), y + chord * libm.fsin(mid), float(wrap_angle(theta + a)))


def _sinc_pi(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """``np.sinc(x)``, sin(pi x) / (pi x) with eps in place of a zero pi x, as numpy
    computes it, with the engine's sin (`libm`)."""
    y = np.pi * np.asarray(x, dtype=float)
    y = np.where(y, y, np.finfo(np.float64).eps)
    return np.asarray(libm.sin(y) / y)


def integrate_poses(
    poses: ArrayLike, v: ArrayLike, w: ArrayLike, dt: ArrayLike
) -> NDArray[np.float64]:
    """Vectorised :func:`integrate`: ``poses`` is ``(n, 3)``; ``v``, ``w``, ``dt`` broadcast."""
    p = np.asarray(poses, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"poses must have shape (n, 3), got {p.shape}")
    v_ = np.asarray(v, dtype=float)
    dt_ = np.asarray(dt, dtype=float)
    a = np.asarray(w, dtype=float) * dt_
    mid = p[:, 2] + 0.5 * a
    chord = v_ * dt_ * _sinc_pi(0.5 * a / np.pi)
    out = np.empty_like(p)
    out[:, 0] = p[:, 0] + chord * libm.cos(mid)
    out[:, 1] = p[:, 1] + chord * libm.sin(mid)
    out[:, 2] = wrap_angle(p[:, 2] + a)
    return out
