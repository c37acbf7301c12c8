"""The LIDAR sees obstacles exactly, and the leader does not take one for a follower."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from polyform_gui.core import identification as loc
from polyform_gui.core import scenario as sc
from polyform_gui.core.lidar import OBSTACLE, WALL, LidarSpec, sweep_all, true_ranges
from polyform_gui.core.obstacles import ObstacleField

SPEC = LidarSpec(step_deg=1.0, noise_frac=0.0)
ARENA = (500.0, 500.0)
FIELD = ObstacleField.of(
    [
        sc.CircleObstacle(200.0, 100.0, 20.0),
        sc.SegmentObstacle((100.0, 150.0), (300.0, 150.0)),
        sc.PolygonObstacle(((20.0, 70.0), (60.0, 70.0), (60.0, 130.0), (20.0, 130.0))),
    ]
)


def _ranges(pose=(100.0, 100.0, 0.0), others=(), field=FIELD):
    poses = np.array([pose, *others], dtype=float)
    r, t = true_ranges(poses, 10.0, SPEC, ARENA, rows=[0], obstacles=field)
    return r[0], t[0]


def test_ranges_to_a_circle_a_segment_and_a_polygon_match_hand_values() -> None:
    r, t = _ranges()
    # beam k points at k degrees from the heading (+x)
    assert r[0] == pytest.approx(80.0, abs=1e-9)  # circle: 200 - 20 - 100
    assert r[90] == pytest.approx(50.0, abs=1e-9)  # segment y = 150
    assert r[45] == pytest.approx(50.0 * math.sqrt(2.0), abs=1e-9)  # segment at x = 150
    assert r[180] == pytest.approx(40.0, abs=1e-9)  # polygon's edge x = 60
    assert r[270] == pytest.approx(100.0, abs=1e-9)  # nothing: the wall y = 0
    # 10 degrees off the circle's centre line: d cos a - sqrt(r^2 - (d sin a)^2)
    a = math.radians(10.0)
    assert r[10] == pytest.approx(100 * math.cos(a) - math.sqrt(400 - (100 * math.sin(a)) ** 2))
    assert t[[0, 45, 90, 180, 10]].tolist() == [OBSTACLE] * 5
    assert t[270] == WALL


def test_a_robot_in_front_of_an_obstacle_hides_it_and_the_reverse() -> None:
    r, t = _ranges(others=[(150.0, 100.0, 0.0)])
    assert r[0] == pytest.approx(40.0) and t[0] == 1  # the robot, 50 - 10
    r, t = _ranges(pose=(100.0, 100.0, 0.0), others=[(250.0, 100.0, 0.0)])
    assert r[0] == pytest.approx(80.0) and t[0] == OBSTACLE  # the circle hides it


def test_a_scanner_inside_a_circle_does_not_see_it() -> None:
    inside = ObstacleField.of([sc.CircleObstacle(100.0, 100.0, 30.0)])
    r, t = _ranges(field=inside)
    assert r[0] == pytest.approx(400.0) and t[0] == WALL


def test_every_beam_matches_ray_marching_on_a_random_scene() -> None:
    rng = np.random.default_rng(7)
    obstacles = [sc.CircleObstacle(*rng.uniform(80, 420, 2), rng.uniform(8, 25)) for _ in range(4)]
    obstacles += [
        sc.SegmentObstacle(tuple(rng.uniform(50, 450, 2)), tuple(rng.uniform(50, 450, 2)))
        for _ in range(3)
    ]
    obstacles.append(sc.PolygonObstacle(((300.0, 60.0), (360.0, 80.0), (330.0, 30.0))))
    field = ObstacleField.of(obstacles)
    solid = ObstacleField.of([o for o in obstacles if o.type != "segment"])
    segs = [o for o in obstacles if o.type == "segment"]
    pose = (250.0, 250.0, 0.3)
    r, _ = _ranges(pose=pose, field=field)
    step = 0.01
    t = np.arange(0.0, 800.0, step)
    for k in range(0, 360, 7):
        a = pose[2] + math.radians(k)
        pts = np.column_stack((pose[0] + t * math.cos(a), pose[1] + t * math.sin(a)))
        # inside a disc or polygon, past a wall, or the ray crossed a segment's line
        # within the segment between two samples
        gone = (
            (solid.clearance(pts) <= 0.0)
            | (pts[:, 0] >= 500) | (pts[:, 1] >= 500) | (pts[:, 0] <= 0) | (pts[:, 1] <= 0)
        )  # fmt: skip
        for o in segs:
            (ax, ay), (bx, by) = o.a, o.b
            side = np.sign((bx - ax) * (pts[:, 1] - ay) - (by - ay) * (pts[:, 0] - ax))
            u = ((pts[:, 0] - ax) * (bx - ax) + (pts[:, 1] - ay) * (by - ay)) / (
                (bx - ax) ** 2 + (by - ay) ** 2
            )
            crossed = np.zeros(len(pts), dtype=bool)
            crossed[1:] = (side[1:] != side[:-1]) & (u[1:] >= 0) & (u[1:] <= 1)
            gone |= crossed
        first = t[np.argmax(gone)]
        assert abs(r[k] - first) <= step + 1e-9, k


def test_sweep_all_passes_the_obstacles_through() -> None:
    poses = np.array([(100.0, 100.0, 0.0), (400.0, 400.0, 0.0)])
    scans = sweep_all(poses, 10.0, SPEC, ARENA, np.random.default_rng(0), obstacles=FIELD)
    assert scans[0].ranges[0] == pytest.approx(80.0)
    plain = sweep_all(poses, 10.0, SPEC, ARENA, np.random.default_rng(0))
    assert plain[0].ranges[0] == pytest.approx(400.0) and plain[0].target[0] == WALL


# --------------------------------------------------------------------------- identification


def _decoy_scene() -> sc.Scenario:
    """Four followers round the leader, the last one hidden from it behind the first,
    and a circle of a robot's radius in plain view where no follower is."""
    p = sc.Pose
    return sc.validate(
        sc.Scenario(
            leader=p(250.0, 250.0, 0.0),
            followers=(
                p(330.0, 262.0, 2.0),
                p(238.0, 340.0, -1.0),
                p(160.0, 228.0, 0.5),
                p(400.0, 285.0, 3.0),
            ),
            obstacles=(sc.CircleObstacle(272.0, 165.0, 10.0),),
        )
    )


@pytest.mark.parametrize("seed", range(6))
def test_a_robot_sized_circle_is_not_taken_for_a_follower(seed: int) -> None:
    s = _decoy_scene()
    field = ObstacleField.of(s.obstacles)
    rng = np.random.default_rng(seed)
    scans = sweep_all(s.poses(), 10.0, s.lidar, ARENA, rng, obstacles=field)
    located = loc.localize(scans, 10.0, range_noise=s.lidar.noise_frac, clutter=True)
    # the leader sees the decoy as a disc of a robot's size, as it sees its followers
    dx, dy = 272.0 - 250.0, 165.0 - 250.0
    assert any(
        math.hypot(x - dx, y - dy) < 3.0 for x, y in (c.centre_local for c in located.clusters[0])
    )
    for j, (e, truth) in enumerate(zip(located.estimates, s.followers, strict=True), start=1):
        assert e is not None, f"F{j} not placed"
        assert math.hypot(e.x - truth.x, e.y - truth.y) < 3.0, f"F{j} misplaced"
    assert located.estimates[3].how == "relay"


def test_random_scenes_with_robot_sized_circles_never_put_a_follower_on_one() -> None:
    placed = 0
    for seed in range(12):
        s = sc.random_scenario(5, 200.0, np.random.default_rng(seed))
        rng = np.random.default_rng([seed, 1])
        decoys: list[sc.CircleObstacle] = []
        while len(decoys) < 3:  # robot-sized circles in free places near the robots
            x, y = rng.uniform(120.0, 380.0, 2)
            gap = np.hypot(s.poses()[:, 0] - x, s.poses()[:, 1] - y).min()
            if gap > 35.0 and all(math.hypot(x - d.x, y - d.y) > 35.0 for d in decoys):
                decoys.append(sc.CircleObstacle(float(x), float(y), 10.0))
        s = sc.validate(replace(s, obstacles=tuple(decoys)))
        scans = sweep_all(
            s.poses(), 10.0, s.lidar, ARENA, np.random.default_rng(s.seed),
            obstacles=ObstacleField.of(s.obstacles),
        )  # fmt: skip
        located = loc.localize(scans, 10.0, range_noise=s.lidar.noise_frac, clutter=True)
        for e, truth in zip(located.estimates, s.followers, strict=True):
            if e is None:
                continue
            placed += 1
            assert math.hypot(e.x - truth.x, e.y - truth.y) < 5.0, seed
            assert min(math.hypot(e.x - d.x, e.y - d.y) for d in decoys) > 10.0, seed
    assert placed >= 0.9 * 12 * 5  # and almost every follower is found


def test_without_clutter_a_scene_of_obstacles_forgets_right_placements() -> None:
    # why the flag exists: robots that see many obstacles look like chance matches
    s = sc.random_scenario(5, 200.0, np.random.default_rng(3))
    s = sc.with_random_obstacles(s, 10, sc.obstacle_rng(3), 200.0)
    field = ObstacleField.of(s.obstacles)
    scans = sweep_all(
        s.poses(), 10.0, s.lidar, ARENA, np.random.default_rng(s.seed), obstacles=field
    )
    plain = loc.localize(scans, 10.0, range_noise=s.lidar.noise_frac)
    aware = loc.localize(scans, 10.0, range_noise=s.lidar.noise_frac, clutter=True)
    assert aware.n_localised == 5
    for e, truth in zip(aware.estimates, s.followers, strict=True):
        assert e is not None and math.hypot(e.x - truth.x, e.y - truth.y) < 3.0
    assert plain.n_localised < aware.n_localised


def test_a_scene_without_obstacles_localises_as_before() -> None:
    s = replace(sc.default_scenario(), obstacles=())
    scans = sweep_all(s.poses(), 10.0, s.lidar, ARENA, np.random.default_rng(1))
    a = loc.localize(scans, 10.0, range_noise=s.lidar.noise_frac)
    b = loc.localize(scans, 10.0, range_noise=s.lidar.noise_frac, clutter=True)
    assert a.estimates == b.estimates
