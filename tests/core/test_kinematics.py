"""Differential drive (eqs. 1–8): hand values, inverses, saturation, exact arc integration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polyform_gui.core import kinematics as K

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
positive = st.floats(0.1, 50.0)
angle = st.floats(-10.0, 10.0)


def _angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def test_body_velocity_by_hand() -> None:
    # R = 2, L = 10, wheels 3 and 1 rad/s: v = 2/2 (3 + 1) = 4, w = 2/10 (3 - 1) = 0.4.
    v, w = K.body_velocity(3.0, 1.0, 2.0, 10.0)
    assert v == pytest.approx(4.0)
    assert w == pytest.approx(0.4)
    assert K.wheel_speeds(4.0, 0.4, 2.0, 10.0) == pytest.approx((3.0, 1.0))


def test_limits_by_hand() -> None:
    assert K.max_speed(3.0, 10.0) == pytest.approx(30.0)
    # Spinning with the wheels at +-10 rad/s: w = 3/15 * 20 = 4 rad/s.
    assert K.max_turn_rate(3.0, 15.0, 10.0) == pytest.approx(4.0)
    # rho = 7.5 = L/2: the inner wheel stands still, the outer one runs at R w_max = 30,
    # and the centre moves at half of that.
    assert K.arc_speed_limit(7.5, 3.0, 15.0, 10.0) == pytest.approx(15.0)
    assert K.arc_speed_limit(0.0, 3.0, 15.0, 10.0) == 0.0
    assert K.arc_speed_limit(math.inf, 3.0, 15.0, 10.0) == pytest.approx(30.0)


@pytest.mark.parametrize("bad", [0.0, -1.0])
def test_bad_geometry_rejected(bad: float) -> None:
    with pytest.raises(ValueError):
        K.body_velocity(1.0, 1.0, bad, 10.0)
    with pytest.raises(ValueError):
        K.wheel_speeds(1.0, 1.0, 2.0, bad)


@settings(max_examples=200, deadline=None)
@given(finite, finite, positive, positive)
def test_wheel_speeds_and_body_velocity_are_inverse(
    a: float, b: float, radius: float, axle: float
) -> None:
    v, w = K.body_velocity(a, b, radius, axle)
    assert K.wheel_speeds(v, w, radius, axle) == pytest.approx((a, b), rel=1e-9, abs=1e-9)
    wr, wl = K.wheel_speeds(a, b, radius, axle)
    assert K.body_velocity(wr, wl, radius, axle) == pytest.approx((a, b), rel=1e-9, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(finite, finite, positive, positive, st.one_of(st.just(0.0), st.floats(1e-3, 100.0)))
def test_saturate_respects_limit_and_keeps_curvature(
    v: float, w: float, radius: float, axle: float, w_max: float
) -> None:
    vs, ws = K.saturate(v, w, radius, axle, w_max)
    wr, wl = K.wheel_speeds(vs, ws, radius, axle)
    assert max(abs(wr), abs(wl)) <= w_max * (1 + 1e-12)
    # Same direction in the (v, w) plane, never amplified.
    assert abs(vs * w - ws * v) <= 1e-9 * (abs(v) + abs(w) + 1) ** 2
    assert vs * v >= 0.0 and ws * w >= 0.0
    assert abs(vs) <= abs(v) and abs(ws) <= abs(w)
    wr0, wl0 = K.wheel_speeds(v, w, radius, axle)
    if max(abs(wr0), abs(wl0)) <= w_max:
        assert (vs, ws) == (v, w)


def test_arc_speed_limit_puts_outer_wheel_at_limit() -> None:
    radius, axle, w_max = 3.0, 15.0, 10.0
    for rho in (1.0, 7.5, 20.0, 300.0):
        v = K.arc_speed_limit(rho, radius, axle, w_max)
        wr, wl = K.wheel_speeds(v, v / rho, radius, axle)
        assert max(abs(wr), abs(wl)) == pytest.approx(w_max)
        assert K.saturate(2 * v, 2 * v / rho, radius, axle, w_max) == pytest.approx((v, v / rho))


@settings(max_examples=200, deadline=None)
@given(finite, finite, angle, st.floats(0.1, 100.0), st.floats(0.01, 3.0), st.floats(0.0, 20.0))
def test_integrate_matches_circle_closed_form(
    x: float, y: float, th: float, v: float, w: float, t: float
) -> None:
    for sign in (1.0, -1.0):
        ww = sign * w
        r = v / ww  # signed radius: the centre is on the left for ww > 0
        cx, cy = x - r * math.sin(th), y + r * math.cos(th)
        ex = cx + r * math.sin(th + ww * t)
        ey = cy - r * math.cos(th + ww * t)
        px, py, pth = K.integrate((x, y, th), v, ww, t)
        assert math.hypot(px - ex, py - ey) <= 1e-9 * max(1.0, abs(r), abs(x), abs(y))
        assert math.hypot(px - cx, py - cy) == pytest.approx(abs(r), rel=1e-9, abs=1e-9)
        assert _angle_diff(pth, th + ww * t) <= 1e-9
        assert -math.pi <= pth < math.pi


def _rk4(pose: tuple[float, float, float], v: float, w: float, t: float, n: int) -> np.ndarray:
    def f(p: np.ndarray) -> np.ndarray:
        return np.array([v * math.cos(p[2]), v * math.sin(p[2]), w])  # eqs. 1–3

    p = np.array(pose, dtype=float)
    h = t / n
    for _ in range(n):
        k1 = f(p)
        k2 = f(p + 0.5 * h * k1)
        k3 = f(p + 0.5 * h * k2)
        k4 = f(p + h * k3)
        p = p + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return p


@pytest.mark.parametrize(
    ("pose", "v", "w", "t"),
    [
        ((0.0, 0.0, 0.0), 10.0, 0.5, 7.0),
        ((5.0, -3.0, 2.0), 25.0, -1.3, 3.0),
        ((1.0, 1.0, -2.5), 4.0, 1e-5, 10.0),
    ],
)
def test_integrate_matches_fine_rk4_and_euler(
    pose: tuple[float, float, float], v: float, w: float, t: float
) -> None:
    exact = np.array(K.integrate(pose, v, w, t))
    ref = _rk4(pose, v, w, t, 2000)
    assert np.hypot(*(exact[:2] - ref[:2])) < 1e-6
    assert _angle_diff(exact[2], ref[2]) < 1e-6
    # Many small exact steps compose to one big one (the flow is a group).
    p = pose
    for _ in range(1000):
        p = K.integrate(p, v, w, t / 1000)
    assert np.hypot(p[0] - exact[0], p[1] - exact[1]) < 1e-9
    # Plain Euler with many steps converges to it too (first order, so a looser bound).
    q = np.array(pose, dtype=float)
    n = 20000
    for _ in range(n):
        q = q + t / n * np.array([v * math.cos(q[2]), v * math.sin(q[2]), w])
    assert np.hypot(*(exact[:2] - q[:2])) < 1e-2 * v * t / 10


def test_straight_line_limit_is_continuous() -> None:
    pose, v, t = (2.0, -1.0, 0.7), 30.0, 5.0
    straight = K.integrate(pose, v, 0.0, t)
    assert straight[0] == pytest.approx(2.0 + v * t * math.cos(0.7), abs=1e-12)
    assert straight[1] == pytest.approx(-1.0 + v * t * math.sin(0.7), abs=1e-12)
    assert straight[2] == pytest.approx(0.7)
    for w in (1e-3, 1e-6, 1e-9, 1e-12, -1e-12, -1e-6):
        x, y, _ = K.integrate(pose, v, w, t)
        # Second-order expansion in w: the heading turns by w t over the trip.
        ex = straight[0] - 0.5 * v * w * t * t * math.sin(0.7)
        ey = straight[1] + 0.5 * v * w * t * t * math.cos(0.7)
        assert math.hypot(x - ex, y - ey) <= v * (w * t) ** 2 * t + 1e-12


def test_integrate_poses_matches_scalar() -> None:
    rng = np.random.default_rng(7)
    poses = rng.uniform(-100, 100, (50, 3))
    v = rng.uniform(0, 30, 50)
    w = rng.uniform(-2, 2, 50)
    w[:5] = 0.0
    w[5:10] = 1e-13
    out = K.integrate_poses(poses, v, w, 0.8)
    ref = np.array([K.integrate(p, a, b, 0.8) for p, a, b in zip(poses, v, w, strict=True)])
    np.testing.assert_allclose(out, ref, atol=1e-10)
    with pytest.raises(ValueError):
        K.integrate_poses(np.zeros(3), 1.0, 0.0, 1.0)
