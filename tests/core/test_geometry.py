"""Ray geometry against hand-computed values (3-4-5 triangles) and a brute-force check."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polyform_gui.core.geometry import (
    arena_walls,
    ray_disc_distance,
    ray_segment_distance,
    wrap_angle,
)


def test_wrap_angle_range() -> None:
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(-math.pi) == pytest.approx(-math.pi)
    a = wrap_angle(np.array([0.0, 2 * math.pi, 7.0]))
    assert np.allclose(a, [0.0, 0.0, 7.0 - 2 * math.pi])


def test_ray_disc_hand_values() -> None:
    o = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    u = np.array([[1.0, 0.0], [0.8, 0.6], [-1.0, 0.0]])
    c = np.array([[5.0, 0.0], [8.0, 6.0], [4.0, 3.0]])
    t = ray_disc_distance(o, u, c, 3.0)
    assert t.shape == (3, 3)
    assert t[0, 0] == pytest.approx(2.0)  # straight ahead: 5 - 3
    assert t[1, 1] == pytest.approx(10.0 - 3.0)  # along the 3-4-5 diagonal to (8, 6)
    assert t[0, 2] == pytest.approx(4.0)  # tangent to the disc at (4, 3), r = 3
    assert np.isinf(t[2]).all()  # pointing away: everything is behind
    # the ray along x passes (8, 6) at 6 > 3: a miss
    assert np.isinf(t[0, 1])


def test_ray_disc_origin_inside_is_a_miss() -> None:
    t = ray_disc_distance([[0.0, 0.0]], [[1.0, 0.0]], [[1.0, 0.0]], 3.0)
    assert np.isinf(t[0, 0])


def test_ray_segment_hand_values() -> None:
    o = np.zeros((4, 2))
    u = np.array([[0.6, 0.8], [0.0, 1.0], [-0.6, -0.8], [1.0, 0.0]])
    a = np.array([[3.0, -10.0]])
    b = np.array([[3.0, 10.0]])
    t = ray_segment_distance(o, u, a, b)
    assert t[0, 0] == pytest.approx(5.0)  # 3-4-5: hits x = 3 at (3, 4)
    assert np.isinf(t[1, 0])  # parallel
    assert np.isinf(t[2, 0])  # behind
    assert t[3, 0] == pytest.approx(3.0)
    # beyond the segment's end: (3, 4) is not on [(3, 5), (3, 9)]
    assert np.isinf(ray_segment_distance(o[:1], u[:1], [[3.0, 5.0]], [[3.0, 9.0]])[0, 0])


def test_arena_walls() -> None:
    a, b = arena_walls(500, 300)
    assert a.shape == b.shape == (4, 2)
    assert {tuple(p) for p in a} == {(0, 0), (500, 0), (500, 300), (0, 300)}
    t = ray_segment_distance([[100.0, 250.0]], [[-1.0, 0.0]], a, b)
    assert t.min() == pytest.approx(100.0)


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-50, 50),
    st.floats(-50, 50),
    st.floats(-math.pi, math.pi),
    st.floats(-50, 50),
    st.floats(-50, 50),
    st.floats(1, 20),
)
def test_ray_disc_hit_lies_on_the_circle(
    ox: float, oy: float, ang: float, cx: float, cy: float, r: float
) -> None:
    u = np.array([[math.cos(ang), math.sin(ang)]])
    t = ray_disc_distance([[ox, oy]], u, [[cx, cy]], r)[0, 0]
    outside = math.hypot(cx - ox, cy - oy) > r
    if math.isfinite(t):
        assert outside and t >= 0
        p = np.array([ox, oy]) + t * u[0]
        assert math.hypot(p[0] - cx, p[1] - cy) == pytest.approx(r, abs=1e-6)
    else:
        # brute force: no point along the ray (sampled) lies inside the disc
        s = np.linspace(0, 200, 4001)
        pts = np.array([ox, oy]) + s[:, None] * u[0]
        d = np.hypot(pts[:, 0] - cx, pts[:, 1] - cy)
        assert not outside or d.min() >= r - 0.06
