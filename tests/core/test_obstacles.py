"""Obstacles in scenarios: the format, its checks, and the shapes' geometry."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from schema_check import schema_validator

from polyform_gui.core import obstacles as ob
from polyform_gui.core import scenario as sc
from polyform_gui.core.formation import FormationError, formation_goals

SHAPES = (
    sc.CircleObstacle(100.0, 400.0, 20.0),
    sc.PolygonObstacle(((400.0, 100.0), (450.0, 100.0), (440.0, 150.0))),
    sc.SegmentObstacle((50.0, 50.0), (50.0, 120.0)),
)


def _with(*obstacles: ob.Obstacle) -> sc.Scenario:
    return replace(sc.default_scenario(), obstacles=tuple(obstacles))


@pytest.mark.parametrize("fmt", ["json", "toml", "yaml"])
def test_obstacles_round_trip_through_every_format(fmt: str) -> None:
    s = sc.validate(_with(*SHAPES))
    text = sc.dumps(s, fmt)
    back = sc.loads(text, fmt)
    assert back == s
    assert [o.type for o in back.obstacles] == ["circle", "polygon", "segment"]


def test_the_file_form_is_the_documented_one() -> None:
    data = sc.to_dict(sc.validate(_with(*SHAPES)))
    assert data["obstacles"] == [
        {"type": "circle", "x": 100.0, "y": 400.0, "r": 20.0},
        {"type": "polygon", "points": [[400.0, 100.0], [450.0, 100.0], [440.0, 150.0]]},
        {"type": "segment", "a": [50.0, 50.0], "b": [50.0, 120.0]},
    ]
    assert not list(schema_validator("scenario").iter_errors(data))
    bad = {**data, "obstacles": [{"type": "star", "x": 1.0}]}
    assert list(schema_validator("scenario").iter_errors(bad))
    no_type = {**data, "obstacles": [{"x": 1.0, "y": 1.0, "r": 1.0}]}
    assert list(schema_validator("scenario").iter_errors(no_type))


def test_a_scenario_without_obstacles_reads_as_before() -> None:
    data = sc.to_dict(sc.default_scenario())
    del data["obstacles"]
    assert sc.from_dict(data).obstacles == ()


def test_set_can_give_obstacles_from_the_command_line() -> None:
    s = sc.apply_overrides(
        sc.default_scenario(), {"obstacles": '[{"type": "circle", "x": 60, "y": 60, "r": 5}]'}
    )
    assert s.obstacles == (sc.CircleObstacle(60.0, 60.0, 5.0),)


@pytest.mark.parametrize(
    ("obstacle", "path", "words"),
    [
        (sc.CircleObstacle(400.0, 400.0, -3.0), "obstacles[0].r", "must be positive (got -3.0)"),
        (sc.CircleObstacle(math.nan, 400.0, 3.0), "obstacles[0].x", "finite"),
        (sc.CircleObstacle(8.0, 400.0, 10.0), "obstacles[0].x", "outside the arena"),
        (sc.CircleObstacle(175.0, 180.0, 3.0), "obstacles[0]", "overlaps followers[0]"),
        (sc.SegmentObstacle((0.0, 0.0), (-1.0, 5.0)), "obstacles[0].b", "outside the arena"),
        (sc.SegmentObstacle((5.0, 5.0), (5.0, 5.0)), "obstacles[0].b", "same point"),
        (
            sc.PolygonObstacle(((10.0, 10.0), (50.0, 50.0), (50.0, 10.0), (10.0, 50.0))),
            "obstacles[0].points",
            "not simple",
        ),
        (sc.PolygonObstacle(((10.0, 10.0), (50.0, 50.0))), "obstacles[0].points", "at least 3"),
    ],
)
def test_bad_obstacles_are_refused_naming_the_field(obstacle, path, words) -> None:
    with pytest.raises(sc.ScenarioError) as err:
        sc.validate(_with(obstacle))
    assert err.value.path == path
    assert words in str(err.value)
    assert "\n" not in str(err.value)


def test_a_robot_just_clear_of_an_obstacle_is_accepted() -> None:
    # follower 0 at (175.7, 172.7), radius 10: a circle whose surface is 10.01 away
    f = sc.default_scenario().followers[0]
    sc.validate(_with(sc.CircleObstacle(f.x + 15.01, f.y, 5.0)))
    with pytest.raises(sc.ScenarioError, match="overlaps followers"):
        sc.validate(_with(sc.CircleObstacle(f.x + 14.99, f.y, 5.0)))
    # a robot inside a polygon (far from every edge) overlaps it too
    square = sc.PolygonObstacle(((f.x - 30, f.y - 30), (f.x + 30, f.y - 30), (f.x + 30, f.y - 25)))
    sc.validate(_with(square))
    big = sc.PolygonObstacle(
        ((f.x - 12, f.y - 12), (f.x + 12, f.y - 12), (f.x + 12, f.y + 12), (f.x - 12, f.y + 12))
    )
    with pytest.raises(sc.ScenarioError, match="inside the obstacle"):
        sc.validate(_with(big))


def test_a_formation_vertex_on_an_obstacle_is_refused() -> None:
    s = sc.default_scenario()
    goals = formation_goals(s)
    gx, gy = goals[2]
    # clear of the vertex by r + margin (12) and a hair: accepted
    formation_goals(_with(sc.CircleObstacle(gx, gy + 12.0 + 5.0 + 0.01, 5.0)))
    with pytest.raises(FormationError, match=r"vertex 3 .* obstacles\[0\]"):
        formation_goals(_with(sc.CircleObstacle(gx, gy + 12.0 + 5.0 - 0.01, 5.0)))


def test_clearance_matches_hand_values() -> None:
    field = ob.ObstacleField.of(
        [
            sc.CircleObstacle(0.0, 0.0, 5.0),
            sc.SegmentObstacle((100.0, 0.0), (100.0, 50.0)),
            sc.PolygonObstacle(((200.0, 0.0), (260.0, 0.0), (260.0, 40.0), (200.0, 40.0))),
        ]
    )
    pts = [(13.0, 0.0), (3.0, 4.0), (90.0, 25.0), (100.0, 60.0), (230.0, 20.0), (230.0, 50.0)]
    want = [8.0, 0.0, 10.0, 10.0, 0.0, 10.0]
    # (3, 4) is on the circle; (230, 20) is inside the polygon; (90, 25) sees the circle 80 off
    np.testing.assert_allclose(field.clearance(pts), want, atol=1e-12)


def test_the_way_out_points_from_the_nearest_surface() -> None:
    field = ob.ObstacleField.of(
        [sc.CircleObstacle(0.0, 0.0, 5.0), sc.SegmentObstacle((100.0, 0.0), (100.0, 50.0))]
    )
    pts = [(13.0, 0.0), (0.0, -9.0), (90.0, 25.0), (104.0, 53.0)]
    want = [(1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.8, 0.6)]
    np.testing.assert_allclose(field.away(pts), want, atol=1e-12)


@pytest.mark.parametrize(
    ("points", "simple"),
    [
        (((0, 0), (4, 0), (4, 3)), True),
        (((0, 0), (4, 0), (4, 4), (2, 1), (0, 4)), True),  # concave, an arrowhead
        (((0, 0), (4, 4), (4, 0), (0, 4)), False),  # bow tie
        (((0, 0), (4, 0), (2, 0)), False),  # folds back on one line
        (((0, 0), (4, 0), (4, 4), (0, 4), (4, 0)), False),  # a point visited twice
        (((0, 0), (4, 0), (4, 4), (2, 0), (0, 4)), False),  # touches an edge
    ],
)
def test_polygon_simplicity_against_hand_cases(points, simple: bool) -> None:
    assert (ob.polygon_problem(points) == "") is simple


def test_random_obstacles_keep_their_gaps_and_repeat_by_seed() -> None:
    keep = np.array([[250.0, 250.0], [100.0, 100.0], [400.0, 380.0]])
    a = ob.random_obstacles(10, np.random.default_rng(5), 500.0, 500.0, keep, 10.0, 24.0)
    b = ob.random_obstacles(10, np.random.default_rng(5), 500.0, 500.0, keep, 10.0, 24.0)
    assert a == b and len(a) == 10
    assert {o.type for o in a} <= {"circle", "polygon", "segment"}
    assert ob.clearance(a, keep).min() >= 10.0 + 24.0
    for i, o in enumerate(a):
        x0, y0, x1, y1 = ob.bounds(o)
        assert min(x0, y0) >= 24.0 and max(x1, y1) <= 500.0 - 24.0
        # brute force: points on o's outline are >= 24 from every other obstacle
        outline = _outline(o)
        others = [p for j, p in enumerate(a) if j != i]
        assert ob.clearance(others, outline).min() >= 24.0 - 1e-9


def test_random_obstacles_that_cannot_fit_say_so() -> None:
    with pytest.raises(ValueError, match="cannot place obstacle"):
        ob.random_obstacles(
            50, np.random.default_rng(0), 120.0, 120.0, np.zeros((0, 2)), 10.0, 24.0
        )


def _outline(o: ob.Obstacle) -> np.ndarray:
    if isinstance(o, sc.CircleObstacle):
        a = np.linspace(0.0, 2.0 * math.pi, 720, endpoint=False)
        return np.column_stack((o.x + o.r * np.cos(a), o.y + o.r * np.sin(a)))
    e = ob.edges(o)
    t = np.linspace(0.0, 1.0, 200)[:, None]
    return np.vstack([a + t * (b - a) for a, b in zip(e[:, :2], e[:, 2:], strict=True)])
