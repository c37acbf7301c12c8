"""Routes round obstacles: the tangent graph's shortest paths, checked against hand
values and a brute-force reference, and driven runs that never touch an obstacle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from polyform_gui.core import experiments as ex
from polyform_gui.core import scenario as sc
from polyform_gui.core.obstacles import ObstacleField
from polyform_gui.core.routing import (
    Inflated,
    Route,
    obstacle_route,
    tangent_graph_path,
    tangent_waypoints,
)
from polyform_gui.core.simulation import execute, simulate
from polyform_gui.samples import resource_path

ARENA = (500.0, 500.0)
R = 12.0


def _graph(obstacles, start, goal, grow=R):
    inflated = Inflated.of(ObstacleField.of(obstacles), grow)
    return tangent_graph_path(start, goal, inflated, ARENA, 0.0), inflated


def test_round_one_circle_is_two_tangents_and_an_arc() -> None:
    tp, _ = _graph([sc.CircleObstacle(250.0, 250.0, 30.0)], (100.0, 250.0), (400.0, 250.0))
    d, rho = 150.0, 30.0 + R
    want = 2.0 * math.sqrt(d * d - rho * rho) + rho * (math.pi - 2.0 * math.acos(rho / d))
    assert tp is not None and tp.length == pytest.approx(want, rel=1e-12)
    assert len(tp.visits) == 1


def test_round_a_square_is_the_rounded_corner_path() -> None:
    square = sc.PolygonObstacle(((200.0, 200.0), (300.0, 200.0), (300.0, 300.0), (200.0, 300.0)))
    tp, _ = _graph([square], (150.0, 250.0), (350.0, 250.0))
    # start to the corner circle at (200, 300): tangent, arc to the top edge's offset
    # line, 100 along it, and the mirror image to the goal
    d = math.hypot(50.0, 50.0)
    tangent = math.sqrt(d * d - R * R)
    turn = math.radians(45.0) + math.asin(R / d)  # from the tangent's heading to +x
    want = 2.0 * (tangent + R * turn) + 100.0
    assert tp is not None and tp.length == pytest.approx(want, rel=1e-12)


def test_a_clear_line_is_the_straight_path() -> None:
    tp, _ = _graph([sc.CircleObstacle(250.0, 400.0, 30.0)], (100.0, 250.0), (400.0, 250.0))
    assert tp is not None and tp.length == pytest.approx(300.0) and tp.visits == ()


def test_a_walled_off_goal_has_no_path() -> None:
    box = [
        sc.SegmentObstacle((200.0, 200.0), (300.0, 200.0)),
        sc.SegmentObstacle((300.0, 200.0), (300.0, 300.0)),
        sc.SegmentObstacle((300.0, 300.0), (200.0, 300.0)),
        sc.SegmentObstacle((200.0, 300.0), (200.0, 200.0)),
    ]
    tp, _ = _graph(box, (100.0, 250.0), (250.0, 250.0))
    assert tp is None


def _brute_force(inflated: Inflated, start, goal, n: int = 360) -> float:
    """A reference: Dijkstra over the visibility graph of points spaced round every
    inflated circle (just outside it, so that chords between neighbours stay outside),
    every pair joined when densely sampled points of the chord are free. Its length is
    at least the true shortest path's and tends to it as n grows."""
    from scipy.sparse.csgraph import dijkstra

    c = inflated.circles
    grow = 1.0 / math.cos(math.pi / n) + 1e-6
    ang = 2.0 * math.pi * np.arange(n) / n
    pts = [np.array([start, goal])]
    for x, y, rho in c:
        pts.append(np.column_stack((x + grow * rho * np.cos(ang), y + grow * rho * np.sin(ang))))
    nodes = np.vstack(pts)
    nodes = nodes[_free(inflated, nodes) | (np.arange(len(nodes)) < 2)]
    m = len(nodes)
    w = np.zeros((m, m))
    ii, jj = np.triu_indices(m, 1)
    t = np.linspace(0.0, 1.0, 60)
    for chunk in range(0, len(ii), 20000):
        a, b = ii[chunk : chunk + 20000], jj[chunk : chunk + 20000]
        length = np.hypot(*(nodes[b] - nodes[a]).T)
        seg = nodes[a][:, None, :] + t[None, :, None] * (nodes[b] - nodes[a])[:, None, :]
        ok = _free(inflated, seg.reshape(-1, 2)).reshape(len(a), -1).all(axis=1)
        # 60 samples are denser than the circles' radius only for short chords; a long
        # one is checked exactly against every circle too
        gap = _segment_point_gap(nodes[a], nodes[b], c[:, :2])
        ok &= (gap >= c[None, :, 2] * (1 - 1e-9)).all(axis=1)
        w[a[ok], b[ok]] = length[ok]
    dist = dijkstra(w, directed=False, indices=0)
    return float(dist[1])


def _free(inflated: Inflated, xy: np.ndarray) -> np.ndarray:
    c = inflated.circles
    d = np.hypot(xy[:, None, 0] - c[None, :, 0], xy[:, None, 1] - c[None, :, 1])
    ok = (d >= c[None, :, 2] * (1 - 1e-9)).all(axis=1)
    if len(inflated.walls):
        e = inflated.walls
        a, ab = e[:, :2], e[:, 2:] - e[:, :2]
        ap = xy[:, None, :] - a[None]
        u = np.clip((ap * ab[None]).sum(2) / (ab * ab).sum(1)[None], 0.0, 1.0)
        gap = np.hypot(*(ap - u[..., None] * ab[None]).transpose(2, 0, 1))
        ok &= (gap >= inflated.wall_radius[None, :] * (1 - 1e-9)).all(axis=1)
    return ok


def _segment_point_gap(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    ab = b - a
    ap = p[None, :, :] - a[:, None, :]
    u = np.clip((ap * ab[:, None, :]).sum(2) / np.maximum((ab * ab).sum(1), 1e-300)[:, None], 0, 1)
    return np.hypot(*(ap - u[..., None] * ab[:, None, :]).transpose(2, 0, 1))


CASES = [
    (
        "two circles",
        [sc.CircleObstacle(200.0, 250.0, 25.0), sc.CircleObstacle(300.0, 262.0, 30.0)],
        (100.0, 250.0),
        (420.0, 255.0),
    ),
    (
        "circle and wall",
        [sc.CircleObstacle(180.0, 230.0, 20.0), sc.SegmentObstacle((260.0, 180.0), (280.0, 330.0))],
        (100.0, 250.0),
        (400.0, 260.0),
    ),
    (
        "three circles in a row",
        [
            sc.CircleObstacle(180.0, 240.0, 15.0),
            sc.CircleObstacle(250.0, 265.0, 22.0),
            sc.CircleObstacle(320.0, 235.0, 15.0),
        ],
        (100.0, 250.0),
        (400.0, 250.0),
    ),
]


@pytest.mark.parametrize(("name", "obstacles", "start", "goal"), CASES, ids=[c[0] for c in CASES])
def test_the_tangent_graph_path_is_the_shortest_way(name, obstacles, start, goal) -> None:
    tp, inflated = _graph(obstacles, start, goal)
    assert tp is not None
    ref = _brute_force(inflated, start, goal)
    # the reference is a valid path, so never shorter; and it converges to the shortest
    assert tp.length <= ref + 1e-9
    assert ref <= tp.length * (1.0 + 2e-3)
    # the path itself: its arcs and tangents keep out of every inflated shape
    pts = _path_points(tp)
    assert _free(inflated, pts).all()
    seg_len = np.hypot(*np.diff(pts, axis=0).T).sum()
    assert seg_len == pytest.approx(tp.length, rel=1e-3)


def _path_points(tp) -> np.ndarray:
    """Points every ~0.2 along the tangent path (lines and arcs)."""
    out = [tp.points[:1]]
    p = tp.points
    k = 0
    visits = {entry: (ci, leave, sweep) for ci, entry, leave, sweep in tp.visits}
    while k < len(p) - 1:
        if k in visits:
            ci, leave, sweep = visits[k]
            cx, cy, rho = tp.circles[ci]
            a0 = math.atan2(p[k, 1] - cy, p[k, 0] - cx)
            th = a0 + np.linspace(0.0, sweep, max(2, int(abs(sweep) * rho / 0.2)))
            out.append(np.column_stack((cx + rho * np.cos(th), cy + rho * np.sin(th))))
            k = leave
            continue
        t = np.linspace(0.0, 1.0, max(2, int(np.hypot(*(p[k + 1] - p[k])) / 0.2)))[:, None]
        out.append(p[k] + t * (p[k + 1] - p[k]))
        k += 1
    return np.vstack(out)


def test_the_driven_route_keeps_the_inflated_radius() -> None:
    obstacles = CASES[0][1]
    inflated = Inflated.of(ObstacleField.of(obstacles), R)
    parts = obstacle_route((100.0, 250.0, 1.0), (420.0, 255.0), 15.0, inflated, ARENA, 11.0)
    assert parts is not None
    route = Route(parts)
    pts = route.sample(0.25)[:, :2]
    assert ObstacleField.of(obstacles).clearance(pts).min() >= R - 1e-6
    assert route.goal == (420.0, 255.0)
    # corners: the arcs' circumscribed polylines are at most 1 / cos(22.5 deg) longer
    tp, _ = _graph(obstacles, (100.0, 250.0), (420.0, 255.0))
    corners = tangent_waypoints(tp)
    poly = np.vstack(([100.0, 250.0], corners))
    assert np.hypot(*np.diff(poly, axis=0).T).sum() <= tp.length / math.cos(math.radians(22.5))


# --------------------------------------------------------------------------- driven runs


def _min_clearance(s: sc.Scenario, trajectory: np.ndarray) -> float:
    field = ObstacleField.of(s.obstacles)
    return float(field.clearance(trajectory[:, :, :2].reshape(-1, 2)).min())


def test_the_sample_runs_to_success_without_touching_an_obstacle() -> None:
    s = sc.load(resource_path("scenarios/obstacles.json"))
    kinds = {o.type for o in s.obstacles}
    assert kinds == {"circle", "polygon", "segment"}
    run = simulate(s)
    assert run.metrics.success, run.metrics.failure
    assert run.metrics.obstacle_contacts == 0
    assert _min_clearance(s, run.trajectory) >= s.robot.radius
    detours = [p for p in run.paths if p is not None and len(p.parts) > 1]
    assert len(detours) >= 2  # the obstacles stand in the way


@pytest.mark.parametrize("trial", range(8))
def test_random_fields_of_ten_obstacles_are_never_touched(trial: int) -> None:
    exp = ex.make_experiment({"robots": [5], "obstacles": [10]}, trials=8, seed=11)
    s, _ = ex.trial_scenario(exp.base, exp.configurations()[0], trial, exp.seed)
    assert len(s.obstacles) == 10
    run = simulate(s)
    # every tick of every robot, the leader's included
    assert _min_clearance(s, run.trajectory) >= s.robot.radius
    assert run.metrics.obstacle_contacts == 0


def test_same_scenario_and_seed_give_the_same_run() -> None:
    s = sc.load(resource_path("scenarios/obstacles.json"))
    a, b = simulate(s), simulate(s)
    assert np.array_equal(a.trajectory, b.trajectory)
    assert a.metrics == b.metrics


def test_a_contact_is_counted_once_however_long_it_lasts() -> None:
    # the leader believes F1 is 30 units north of where it is: its route misses the
    # circle, but the true robot drives through it
    p = sc.Pose
    s = sc.validate(
        sc.Scenario(
            leader=p(250.0, 250.0, 0.0),
            followers=(p(100.0, 250.0, 0.0),),
            obstacles=(sc.CircleObstacle(170.0, 250.0, 12.0),),
            motion=sc.MotionSpec(guidance="open-loop", max_corrections=0),
        )
    )
    believed = s.poses()
    believed[1, 1] += 40.0
    ex_ = execute(s, np.array([[330.0, 250.0]]), believed=believed)
    field = ObstacleField.of(s.obstacles)
    frames = np.array(ex_.frames)
    touching = field.clearance(frames[:, 1, :2]) < s.robot.radius
    starts = int(np.sum(touching[1:] & ~touching[:-1]) + touching[0])
    assert touching.sum() > 10  # a contact many ticks long ...
    assert ex_.obstacle_contacts == starts == 1  # ... counted once
    kinds = [e.kind for e in ex_.events]
    assert kinds.count("obstacle") == 1


@pytest.mark.parametrize("unseen", [False, True])
def test_a_follower_about_to_crowd_an_obstacle_stands_with_robots_unidentified(
    unseen: bool,
) -> None:
    """Supervision holds a follower driving at an obstacle, whether or not robots seen
    but not identified stand elsewhere in the arena (their rows once cleared it again)."""
    from polyform_gui.core import simulation as sim
    from polyform_gui.core.supervision import lookahead

    p = sc.Pose
    s = sc.validate(
        sc.Scenario(
            leader=p(250.0, 250.0, 0.0),
            followers=(p(100.0, 250.0, 0.0), p(100.0, 400.0, 0.0)),
            obstacles=(sc.CircleObstacle(118.0, 250.0, 5.0),),
        )
    )
    true0 = s.poses()
    n1 = true0.shape[0]
    tracked = np.array([False, True, True])
    cov = np.zeros((n1, 3, 3))
    cov[1:] = np.diag([1e-4, 1e-4, 1e-6])
    goal = np.array([[np.nan, np.nan], [330.0, 250.0], [330.0, 400.0]])
    fixed = sim._fixed_obstacles(s, ObstacleField.of(s.obstacles))
    paths = [sim._route_around_leader(s, tuple(true0[k]), goal[k], None, fixed) for k in (1, 2)]
    run = sim._Execution(
        s, sim._Sensor(s), np.random.default_rng(0), true0, true0.copy(), cov, tracked,
        goal, paths, None,
    )  # fmt: skip
    if unseen:
        run.unseen = np.array([[400.0, 100.0]])
    v = np.array([0.0, 30.0, 30.0])  # both drive east at top speed
    w = np.zeros(n1)
    active = np.array([False, True, True])
    m, g = s.motion, s.robot
    clear = 2.0 * g.radius + m.safety_margin
    ok = run._supervise(0.0, active, v, w, lookahead(m.supervision_interval), clear, 30.0)
    gap = 118.0 - 5.0 - 100.0  # centre to the obstacle's surface, now
    assert gap - 30.0 * m.supervision_interval < g.radius + m.safety_margin  # it would crowd
    assert ok.tolist() == [False, False, True]
