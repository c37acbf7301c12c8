"""Visible-tangent paths, DDA rasters and path tracking, checked against hand geometry."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from polyform_gui.core import kinematics as K
from polyform_gui.core import planning as P
from polyform_gui.core import routing

coord = st.floats(-200.0, 200.0, allow_nan=False)
heading = st.floats(-4.0, 4.0)
radius = st.one_of(st.just(0.0), st.floats(0.5, 50.0))

# A small robot: wheel radius 3 cm, axle 15 cm, wheels up to 10 rad/s (30 cm/s).
WHEEL, AXLE, W_MAX, V_MAX = 3.0, 15.0, 10.0, 100.0


def _angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def _hand_candidate(
    start: tuple[float, float, float], goal: tuple[float, float], rho: float, d: int
) -> tuple[float, float] | None:
    """(arc angle, total length) of one candidate, by elementary geometry.

    The two tangent points from the goal are the centre plus rho times the unit vector to
    the goal rotated by +-acos(rho / D); the right one is where the travel direction
    (the radius turned by +-90 degrees) points at the goal.
    """
    x, y, th = start
    n = np.array([-math.sin(th), math.cos(th)]) * d
    c = np.array([x, y]) + rho * n
    g = np.array(goal)
    dist = float(np.linalg.norm(g - c))
    if dist < rho:
        return None
    u = (g - c) / dist
    options = []
    for sgn in (1, -1):
        a = sgn * math.acos(min(rho / dist, 1.0))
        ca, sa = math.cos(a), math.sin(a)
        r = np.array([u[0] * ca - u[1] * sa, u[0] * sa + u[1] * ca])
        travel = d * np.array([-r[1], r[0]])
        options.append((float(np.dot(travel, g - (c + rho * r))), r))
    # The other tangent point is where the robot would have to drive backwards.
    best = max(options, key=lambda o: o[0])[1]
    r0 = (np.array([x, y]) - c) / rho
    cross = r0[0] * best[1] - r0[1] * best[0]
    sweep = (d * math.atan2(cross, float(np.dot(r0, best)))) % (2 * math.pi)
    return d * sweep, rho * sweep + math.sqrt(max(dist * dist - rho * rho, 0.0))


# ------------------------------------------------------------------ hand geometry


def test_goal_straight_ahead_is_a_pure_line() -> None:
    th = 0.3
    goal = (5 + 40 * math.cos(th), 5 + 40 * math.sin(th))
    p = P.visible_tangent_path((5.0, 5.0, th), goal, 10.0)
    assert p.direction == 0 or p.arc_angle == 0.0
    assert p.arc_angle == 0.0 and p.arc_length == 0.0 and p.in_place_turn == 0.0
    assert p.line_length == pytest.approx(40.0, abs=1e-12)
    assert p.length == pytest.approx(40.0, abs=1e-12)
    assert p.heading_at_end() == pytest.approx(th)


@pytest.mark.parametrize("rho", [1.0, 10.0, 37.5])
def test_quarter_arcs_left_and_right(rho: float) -> None:
    left = P.visible_tangent_path((0.0, 0.0, 0.0), (rho, rho), rho)
    assert left.direction == 1
    assert left.centre == pytest.approx((0.0, rho))
    assert left.arc_angle == pytest.approx(math.pi / 2)
    assert left.arc_length == pytest.approx(math.pi * rho / 2)
    assert left.line_length == pytest.approx(0.0, abs=1e-9)
    assert left.tangent_point == pytest.approx((rho, rho))
    assert left.heading_at_end() == pytest.approx(math.pi / 2)

    right = P.visible_tangent_path((0.0, 0.0, 0.0), (rho, -rho), rho)
    assert right.direction == -1
    assert right.centre == pytest.approx((0.0, -rho))
    assert right.arc_angle == pytest.approx(-math.pi / 2)
    assert right.arc_length == pytest.approx(math.pi * rho / 2)
    assert right.line_length == pytest.approx(0.0, abs=1e-9)
    assert right.heading_at_end() == pytest.approx(-math.pi / 2)


def test_half_turn_then_line() -> None:
    # Facing +x, rho = 10, goal (-20, 20): the left circle (centre (0, 10)) is left at its
    # top (0, 20) after half a turn, then a 20 cm line westwards.
    p = P.visible_tangent_path((0.0, 0.0, 0.0), (-20.0, 20.0), 10.0)
    assert p.direction == 1
    assert p.arc_angle == pytest.approx(math.pi)
    assert p.tangent_point == pytest.approx((0.0, 20.0), abs=1e-12)
    assert p.line_length == pytest.approx(20.0)
    assert p.length == pytest.approx(10 * math.pi + 20)


def test_candidates_left_first_and_both_drawn() -> None:
    paths = P.candidate_paths((0.0, 0.0, 0.0), (30.0, 40.0), 10.0)
    assert [p.direction for p in paths] == [1, -1]
    assert all(p.centre is not None for p in paths)


def test_goal_close_behind_loops_on_the_only_feasible_circle() -> None:
    # (-1, 0.5) is inside the left circle (distance ~9.55 from (0, 10)), so only the
    # right circle reaches it: almost a full clockwise turn, then a short line.
    start, goal, rho = (0.0, 0.0, 0.0), (-1.0, 0.5), 10.0
    assert math.hypot(-1.0, 0.5 - 10.0) < rho
    paths = P.candidate_paths(start, goal, rho)
    assert [p.direction for p in paths] == [-1]
    p = P.visible_tangent_path(start, goal, rho)
    hand = _hand_candidate(start, goal, rho, -1)
    assert hand is not None
    assert p.direction == -1 and p.arc_angle == pytest.approx(hand[0])
    assert p.arc_angle < -math.pi and p.length == pytest.approx(hand[1])
    assert p.in_place_turn == 0.0


def test_goal_dead_behind_is_a_tie_and_goes_left() -> None:
    p = P.visible_tangent_path((0.0, 0.0, 0.0), (-5.0, 0.0), 10.0)
    lengths = [c.length for c in P.candidate_paths((0.0, 0.0, 0.0), (-5.0, 0.0), 10.0)]
    assert lengths[0] == pytest.approx(lengths[1])
    assert p.direction == 1


def test_zero_turn_radius_turns_in_place_then_goes_straight() -> None:
    p = P.visible_tangent_path((1.0, 2.0, 0.0), (1.0, 7.0), 0.0)
    assert p.direction == 0 and p.centre is None and p.arc_length == 0.0
    assert p.in_place_turn == pytest.approx(math.pi / 2)
    assert p.line_length == pytest.approx(5.0) and p.length == pytest.approx(5.0)
    assert p.s_min == pytest.approx(-math.pi / 2)
    assert p.pose_at(p.s_min) == pytest.approx((1.0, 2.0, 0.0))
    assert p.pose_at(-math.pi / 4) == pytest.approx((1.0, 2.0, math.pi / 4))
    assert p.pose_at(0.0) == pytest.approx((1.0, 2.0, math.pi / 2))
    assert p.pose_at(2.5) == pytest.approx((1.0, 4.5, math.pi / 2))
    assert P.candidate_paths((1.0, 2.0, 0.0), (1.0, 7.0), 0.0) == [p]
    # Turning right is shorter for a goal on the right.
    q = P.visible_tangent_path((0.0, 0.0, 0.0), (0.0, -3.0), 0.0)
    assert q.in_place_turn == pytest.approx(-math.pi / 2)


def test_goal_at_start_is_a_zero_length_path() -> None:
    for rho in (0.0, 10.0):
        p = P.visible_tangent_path((3.0, 4.0, 1.0), (3.0, 4.0), rho)
        assert p.length == 0.0 and p.in_place_turn == 0.0 and p.s_min == 0.0
        assert p.pose_at(0.0) == pytest.approx((3.0, 4.0, 1.0))
        assert p.raster(1.0, 1.0).tolist() == [[3.0, 4.0]]
        assert P.advance(p, 0.0, 1.0, V_MAX, WHEEL, AXLE, W_MAX)[0] == 0.0
        assert P.time_to_traverse(p, V_MAX, WHEEL, AXLE, W_MAX) == 0.0


@pytest.mark.parametrize("bad", [-1.0, math.inf, math.nan])
def test_bad_turn_radius_rejected(bad: float) -> None:
    with pytest.raises(ValueError):
        P.visible_tangent_path((0.0, 0.0, 0.0), (1.0, 1.0), bad)


# ------------------------------------------------------------------ random geometry


@settings(max_examples=300, deadline=None)
@given(coord, coord, heading, coord, coord, radius)
def test_every_path_is_continuous_and_ends_at_its_goal(
    x: float, y: float, th: float, gx: float, gy: float, rho: float
) -> None:
    p = P.visible_tangent_path((x, y, th), (gx, gy), rho)
    end = p.pose_at(p.length)
    assert math.hypot(end[0] - gx, end[1] - gy) <= 1e-9
    first = p.pose_at(p.s_min)
    assert first[:2] == pytest.approx((x, y), abs=1e-12) and _angle_diff(first[2], th) < 1e-12
    # Following the end heading from the tangent point for line_length lands on the goal.
    h = p.heading_at_end()
    tx, ty = p.tangent_point
    scale = max(1.0, abs(gx), abs(gy), abs(x), abs(y), rho)
    reach = (tx + p.line_length * math.cos(h), ty + p.line_length * math.sin(h))
    assert math.hypot(reach[0] - gx, reach[1] - gy) <= 1e-9 * scale
    # The arc closes on the tangent point, and samples have no gaps.
    assert p.pose_at(p.arc_length)[:2] == pytest.approx(p.tangent_point, abs=1e-9 * scale)
    ds = max(p.length / 20, 0.5)
    pts = p.sample(ds)
    gaps = np.hypot(*np.diff(pts[:, :2], axis=0).T)
    assert np.all(gaps <= ds * (1 + 1e-9))
    assert pts[-1, :2] == pytest.approx((gx, gy), abs=1e-9)


@settings(max_examples=300, deadline=None)
@given(coord, coord, heading, coord, coord, st.floats(0.5, 50.0))
def test_tangent_point_geometry_and_shorter_choice(
    x: float, y: float, th: float, gx: float, gy: float, rho: float
) -> None:
    start = (x, y, th)
    assume(math.hypot(gx - x, gy - y) > 1e-6)
    for p in P.candidate_paths(start, (gx, gy), rho):
        assert p.centre is not None
        cx, cy = p.centre
        tx, ty = p.tangent_point
        assert math.hypot(tx - cx, ty - cy) == pytest.approx(rho, rel=1e-12)
        assert math.hypot(x - cx, y - cy) == pytest.approx(rho, rel=1e-12)
        h = p.heading_at_end()
        assert _angle_diff(h, th + p.arc_angle) < 1e-12
        # The travel direction at the tangent point is the radius turned by 90 degrees
        # in the turning sense, and the end heading.
        rx, ry = (tx - cx) / rho, (ty - cy) / rho
        travel = (-p.direction * ry, p.direction * rx)
        assert travel == pytest.approx((math.cos(h), math.sin(h)), abs=1e-9)
        if p.line_length > 1e-3:
            lx, ly = (gx - tx) / p.line_length, (gy - ty) / p.line_length
            assert abs(rx * lx + ry * ly) < 1e-7  # the line is perpendicular to the radius
            assert (lx, ly) == pytest.approx(travel, abs=1e-7)
    # Independent lengths for both sides; the chosen path is the shorter one.
    hands = {d: _hand_candidate(start, (gx, gy), rho, d) for d in (1, -1)}
    feasible = {d: v for d, v in hands.items() if v is not None}
    assume(feasible)
    # Goals within rounding of a circle may be judged either way; skip that sliver.
    for d in (1, -1):
        n = np.array([-math.sin(th), math.cos(th)]) * d
        dist = math.hypot(gx - x - rho * n[0], gy - y - rho * n[1])
        assume(abs(dist - rho) > 1e-9 * max(rho, 1.0))
    cands = {p.direction: p for p in P.candidate_paths(start, (gx, gy), rho)}
    assert set(cands) == set(feasible)
    for d, (arc, length) in feasible.items():
        # A goal within rounding of dead ahead may sweep 0 or a full turn; the hand test
        # above pins that case to 0.
        assume(1e-6 < abs(arc) < 2 * math.pi - 1e-6)
        assert _angle_diff(cands[d].arc_angle, arc) < 1e-6
        assert cands[d].length == pytest.approx(length, rel=1e-9, abs=1e-6 * rho)
    best = P.visible_tangent_path(start, (gx, gy), rho)
    assert best.length == pytest.approx(min(v[1] for v in feasible.values()), rel=1e-9, abs=1e-6)
    shortest = min(p.length for p in cands.values())
    # Lengths equal to rounding are a tie, and ties go left.
    assert best.length <= shortest + 1e-12 * max(1.0, shortest)
    if len(cands) == 2 and cands[1].length <= cands[-1].length:
        assert best.direction in (0, 1)


# ------------------------------------------------------------------ DDA rasters


def test_dda_line_hand_example() -> None:
    # A = (0, 0), B = (10, 4), step 1: J = max(10, 4) = 10, Inc = (1, 0.4), J + 1 points.
    pts = P.dda_line((0.0, 0.0), (10.0, 4.0), 1.0, 0.0)
    assert pts.shape == (11, 2)
    np.testing.assert_allclose(np.diff(pts, axis=0), np.tile([1.0, 0.4], (10, 1)), atol=1e-12)
    np.testing.assert_allclose(pts[[0, -1]], [[0, 0], [10, 4]])
    rounded = P.dda_line((0.0, 0.0), (10.0, 4.0), 1.0, 1.0)
    assert rounded[:, 0].tolist() == list(range(11))
    assert rounded[:, 1].tolist() == [0, 0, 1, 1, 2, 2, 2, 3, 3, 4, 4]
    # The same through a straight path.
    p = P.visible_tangent_path((0.0, 0.0, math.atan2(4, 10)), (10.0, 4.0), 5.0)
    assert p.direction == 0
    np.testing.assert_array_equal(p.raster(1.0, 1.0), rounded)


def test_dda_line_step_count_and_direction() -> None:
    pts = P.dda_line((5.0, 5.0), (-1.0, 2.0), 0.5, 0.0)  # J = 6 / 0.5 = 12
    assert len(pts) == 13
    np.testing.assert_allclose(pts[1] - pts[0], [-0.5, -0.25])
    assert len(P.dda_line((0.0, 0.0), (0.3, 0.0), 0.1, 0.0)) == 4  # no spurious extra step


def test_dda_arc_points_on_circle() -> None:
    pts = P.dda_arc((0.0, 10.0), (0.0, 0.0), math.pi / 2, 1.0, 0.0)
    assert len(pts) == math.ceil(5 * math.pi) + 1
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1] - 10), 10.0, rtol=1e-12)
    np.testing.assert_allclose(pts[-1], [10.0, 10.0], atol=1e-12)
    assert np.all(np.max(np.abs(np.diff(pts, axis=0)), axis=1) <= 1.0)
    cw = P.dda_arc((0.0, -10.0), (0.0, 0.0), -math.pi / 2, 1.0, 0.0)
    np.testing.assert_allclose(cw[-1], [10.0, -10.0], atol=1e-12)


@settings(max_examples=150, deadline=None)
@given(
    coord,
    coord,
    heading,
    coord,
    coord,
    radius,
    st.sampled_from([0.5, 1.0, 2.5]),
    st.sampled_from([0.0, 0.5, 1.0, 2.0]),
)
def test_raster_properties(
    x: float, y: float, th: float, gx: float, gy: float, rho: float, step: float, c: float
) -> None:
    p = P.visible_tangent_path((x, y, th), (gx, gy), rho)
    pts = p.raster(step, c)
    assert pts.ndim == 2 and pts.shape[1] == 2
    tol = c / 2 + 1e-9
    assert np.all(np.abs(pts[0] - (x, y)) <= tol)
    assert np.all(np.abs(pts[-1] - (gx, gy)) <= tol)
    cheb = np.max(np.abs(np.diff(pts, axis=0)), axis=1) if len(pts) > 1 else np.zeros(0)
    assert np.all(cheb <= step + c + 1e-9)
    if c > 0:
        np.testing.assert_allclose(pts / c, np.round(pts / c), atol=1e-9)
    else:
        # Unrounded: the arc points are on the circle and the line points are collinear.
        exact = p.raster(step, 0.0)
        if p.arc_length > 0:
            assert p.centre is not None
            n_arc = math.ceil(p.arc_length / step - 1e-9) + 1
            arc = exact[:n_arc]
            np.testing.assert_allclose(np.hypot(*(arc - p.centre).T), rho, rtol=1e-9)
            line = exact[n_arc - 1 :]
        else:
            line = exact
        if p.line_length > 0:
            d = np.array(p.goal) - np.array(p.tangent_point)
            rel = line - np.array(p.tangent_point)
            cross = rel[:, 0] * d[1] - rel[:, 1] * d[0]
            assert np.all(np.abs(cross) <= 1e-9 * max(1.0, float(np.dot(d, d))))


def test_bad_raster_arguments_rejected() -> None:
    p = P.visible_tangent_path((0.0, 0.0, 0.0), (10.0, 0.0), 1.0)
    with pytest.raises(ValueError):
        p.raster(0.0)
    with pytest.raises(ValueError):
        p.raster(1.0, -1.0)


# ------------------------------------------------------------------ tracking


def _run(path: P.Path, dt: float) -> tuple[int, float]:
    """Drive the whole path in steps of dt, checking every step; return (steps, time)."""
    s, steps = path.s_min, 0
    pose = path.pose_at(s)
    while s < path.length:
        s, pose, v, w = P.advance(path, s, dt, V_MAX, WHEEL, AXLE, W_MAX)
        steps += 1
        ref = path.pose_at(s)
        assert math.hypot(pose[0] - ref[0], pose[1] - ref[1]) < 1e-9
        assert _angle_diff(pose[2], ref[2]) < 1e-9
        wr, wl = K.wheel_speeds(v, w, WHEEL, AXLE)
        assert max(abs(wr), abs(wl)) <= W_MAX * (1 + 1e-12)
        assert steps < 100_000
    assert pose[:2] == path.goal
    return steps, steps * dt


TRACKED = [
    ((0.0, 0.0, 0.0), (30.0, 40.0), 10.0),
    ((0.0, 0.0, 0.0), (-1.0, 0.5), 10.0),
    ((10.0, -5.0, 2.0), (-60.0, 20.0), 25.0),
    ((0.0, 0.0, 1.0), (-40.0, -30.0), 0.0),
    ((0.0, 0.0, 0.0), (50.0, 0.0), 10.0),
    ((0.0, 0.0, 0.0), (10.0, -10.0), 10.0),
]


@pytest.mark.parametrize(("start", "goal", "rho"), TRACKED)
@pytest.mark.parametrize("dt", [0.05, 0.37])
def test_advance_reaches_goal_at_time_to_traverse(
    start: tuple[float, float, float], goal: tuple[float, float], rho: float, dt: float
) -> None:
    path = P.visible_tangent_path(start, goal, rho)
    total = P.time_to_traverse(path, V_MAX, WHEEL, AXLE, W_MAX)
    steps, _ = _run(path, dt)
    assert (steps - 1) * dt < total <= steps * dt + 1e-9
    assert P.advance(path, path.s_min, total, V_MAX, WHEEL, AXLE, W_MAX)[0] == path.length
    assert P.advance(path, path.s_min, total - 1e-6, V_MAX, WHEEL, AXLE, W_MAX)[0] < path.length


def test_time_to_traverse_by_hand() -> None:
    # Quarter arc, rho = 10: v = 30 / (1 + 15 / 20) = 120 / 7, time = 5 pi / v.
    arc = P.visible_tangent_path((0.0, 0.0, 0.0), (10.0, 10.0), 10.0)
    assert P.time_to_traverse(arc, V_MAX, WHEEL, AXLE, W_MAX) == pytest.approx(
        5 * math.pi * 7 / 120
    )
    line = P.visible_tangent_path((0.0, 0.0, 0.0), (60.0, 0.0), 10.0)
    assert P.time_to_traverse(line, V_MAX, WHEEL, AXLE, W_MAX) == pytest.approx(2.0)
    assert P.time_to_traverse(line, 20.0, WHEEL, AXLE, W_MAX) == pytest.approx(3.0)
    assert P.time_to_traverse(line, 0.0, WHEEL, AXLE, W_MAX) == math.inf
    # Quarter turn in place at 2 R w_max / L = 4 rad/s, then 30 cm at 30 cm/s.
    spin = P.visible_tangent_path((0.0, 0.0, 0.0), (0.0, 30.0), 0.0)
    assert P.time_to_traverse(spin, V_MAX, WHEEL, AXLE, W_MAX) == pytest.approx(math.pi / 8 + 1.0)


def test_one_step_across_the_arc_line_junction_is_split() -> None:
    path = P.visible_tangent_path((0.0, 0.0, 0.0), (30.0, 40.0), 10.0)
    t_arc = P.time_to_traverse(path, V_MAX, WHEEL, AXLE, W_MAX) - path.line_length / 30.0
    s, pose, v, w = P.advance(path, 0.0, t_arc + 0.5, V_MAX, WHEEL, AXLE, W_MAX)
    assert s == pytest.approx(path.arc_length + 15.0)
    assert (v, w) == (30.0, 0.0)
    assert pose == pytest.approx(path.pose_at(s), abs=1e-9)
    # Within the arc, the integrated pose is the point on the circle.
    s, pose, v, w = P.advance(path, 0.0, 0.3, V_MAX, WHEEL, AXLE, W_MAX)
    assert w == pytest.approx(v / 10.0)
    assert K.integrate(path.start, v, w, 0.3) == pytest.approx(pose, abs=1e-12)
    assert pose == pytest.approx(path.pose_at(s), abs=1e-12)


def test_command_along_each_part() -> None:
    spin = P.visible_tangent_path((0.0, 0.0, 0.0), (0.0, -30.0), 0.0)
    assert P.command_along(spin, spin.s_min, V_MAX, WHEEL, AXLE, W_MAX) == (0.0, -4.0)
    assert P.command_along(spin, 1.0, V_MAX, WHEEL, AXLE, W_MAX) == (30.0, 0.0)
    assert P.command_along(spin, spin.length, V_MAX, WHEEL, AXLE, W_MAX) == (0.0, 0.0)
    right = P.visible_tangent_path((0.0, 0.0, 0.0), (10.0, -10.0), 10.0)
    v, w = P.command_along(right, 1.0, V_MAX, WHEEL, AXLE, W_MAX)
    assert v == pytest.approx(120 / 7) and w == pytest.approx(-v / 10)


def test_sample_includes_both_ends() -> None:
    p = P.visible_tangent_path((0.0, 0.0, 0.0), (30.0, 40.0), 10.0)
    pts = p.sample(1.0)
    assert pts[0] == pytest.approx((0.0, 0.0, 0.0))
    assert pts[-1] == pytest.approx((30.0, 40.0, p.heading_at_end()))
    assert len(pts) == math.ceil(p.length) + 1
    spin = P.visible_tangent_path((0.0, 0.0, 0.0), (0.0, 5.0), 0.0).sample(1.0)
    assert spin[0] == pytest.approx((0.0, 0.0, 0.0))
    assert spin[1] == pytest.approx((0.0, 0.0, math.pi / 2))
    assert len(spin) == 7


@settings(max_examples=40, deadline=None)
@given(
    st.floats(-100.0, 100.0),
    st.floats(-100.0, 100.0),
    heading,
    st.floats(-100.0, 100.0),
    st.floats(-100.0, 100.0),
    radius,
    st.floats(0.05, 2.0),
)
def test_advance_tracks_random_paths(
    x: float, y: float, th: float, gx: float, gy: float, rho: float, dt: float
) -> None:
    path = P.visible_tangent_path((x, y, th), (gx, gy), rho)
    total = P.time_to_traverse(path, V_MAX, WHEEL, AXLE, W_MAX)
    steps, _ = _run(path, dt)
    assert (steps - 1) * dt < total + 1e-9 and total <= steps * dt + 1e-9


def test_sample_xy_gives_sample_positions_bit_for_bit() -> None:
    g = np.random.default_rng(11)
    cases = 0
    for _ in range(400):
        start = (*g.uniform(-300.0, 300.0, 2), float(g.uniform(-4.0, 4.0)))
        goal = tuple(g.uniform(-300.0, 300.0, 2))
        if g.random() < 0.1:  # a goal on the turn circle, beside the start, or on it
            goal = (start[0] + 1e-13, start[1])
        path = routing.plan_path(start, goal, float(g.choice([0.0, 5.0, 20.0, 80.0])))
        path = path if g.random() < 0.7 else dataclasses.replace(path, in_place_turn=0.7)
        for ds in (0.3, 1.0, 7.0):
            np.testing.assert_array_equal(path.sample_xy(ds), path.sample(ds)[:, :2])
            cases += path.arc_length > 0.0 and path.line_length > 0.0
    assert cases > 100
    with pytest.raises(ValueError, match="ds must be positive"):
        P.visible_tangent_path((0.0, 0.0, 0.0), (10.0, 0.0), 5.0).sample_xy(0.0)
