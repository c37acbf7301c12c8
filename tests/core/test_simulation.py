"""The whole run: checked against geometry and brute force computed here, not by the code."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from polyform_gui.core import report, simulation
from polyform_gui.core import scenario as S
from polyform_gui.core.simulation import execute, simulate

METHODS = S.METHODS


@pytest.fixture(scope="module")
def default_runs() -> dict:
    s = S.default_scenario()
    return {m: simulate(s, m) for m in METHODS}


def _brute(cost: np.ndarray) -> tuple[float, float]:
    """(min sum, min max) over all permutations."""
    n = len(cost)
    sums, maxs = [], []
    for p in itertools.permutations(range(n)):
        c = [cost[i, p[i]] for i in range(n)]
        sums.append(sum(c))
        maxs.append(max(c))
    return min(sums), min(maxs)


@pytest.mark.parametrize("method", METHODS)
def test_default_scenario_every_follower_arrives(default_runs, method) -> None:
    run = default_runs[method]
    m = run.metrics
    assert m.success, m.failure
    assert m.collisions == 0
    tol = run.scenario.motion.goal_tolerance
    final = run.trajectory[-1]
    for i, g in enumerate(run.assignment.goal_of):
        gx, gy = run.goals[g]
        assert math.hypot(final[i + 1, 0] - gx, final[i + 1, 1] - gy) <= tol
    assert sorted(run.assignment.goal_of.tolist()) == list(range(run.scenario.n_followers))


@pytest.mark.parametrize("method", METHODS)
def test_same_seed_same_bytes(default_runs, method) -> None:
    again = simulate(S.default_scenario(), method)
    assert report.report_json(again) == report.report_json(default_runs[method])
    assert report.trajectory_csv(again) == report.trajectory_csv(default_runs[method])


def test_cost_matrix_is_eq22_from_the_estimates(default_runs) -> None:
    run = default_runs["least-power"]
    for i, f in enumerate(run.followers):
        ex, ey, _ = f.estimated_pose
        for g, (gx, gy) in enumerate(run.goals):
            assert run.cost[i, g] == pytest.approx(math.sqrt((gy - ey) ** 2 + (gx - ex) ** 2))


def test_objectives_against_brute_force(default_runs) -> None:
    lp, mt = default_runs["least-power"], default_runs["minimum-time"]
    np.testing.assert_array_equal(lp.cost, mt.cost)
    best_sum, best_max = _brute(lp.cost)
    assert lp.assignment.sum_cost == pytest.approx(best_sum)
    assert mt.assignment.max_cost == pytest.approx(best_max)
    assert mt.assignment.max_cost <= lp.assignment.max_cost + 1e-9
    assert lp.assignment.sum_cost <= mt.assignment.sum_cost + 1e-9
    assert lp.assignment.candidates_evaluated == math.factorial(5)


def test_efficiency_definition(default_runs) -> None:
    for run in default_runs.values():
        s = run.scenario
        v = s.robot.wheel_radius * s.robot.max_wheel_speed
        true = s.poses()[1:, :2]
        cost = np.hypot(*(true[:, None, :] - run.goals[None, :, :]).transpose(2, 0, 1))
        ideal = _brute(cost)[1] / v
        m = run.metrics
        assert m.ideal_time == pytest.approx(ideal)
        assert m.efficiency == pytest.approx(100 * ideal / m.completion_time)
        # a follower stops once within a quarter of the tolerance of its vertex: it may
        # arrive that much sooner than the straight line at top speed
        slack = 0.25 * s.motion.goal_tolerance / v
        assert 0 < m.efficiency <= 100.0 * ideal / (ideal - slack) + 1e-6


def test_sequential_baseline_is_slower(default_runs) -> None:
    cm = default_runs["cluster-matching"].metrics
    assert cm.completion_time > default_runs["minimum-time"].metrics.completion_time


def test_wheel_limit_and_arrivals(default_runs) -> None:
    for run in default_runs.values():
        arrivals = [f.arrival_time for f in run.followers]
        assert run.metrics.completion_time == pytest.approx(max(arrivals))
    # without wheel slip the true motion is the commanded one: never above top speed
    s = _quiet(S.default_scenario())
    run = simulate(s, "least-power")
    assert run.metrics.success, run.metrics.failure
    v = s.robot.wheel_radius * s.robot.max_wheel_speed
    step = np.hypot(*np.diff(run.trajectory[:, :, :2], axis=0).transpose(2, 0, 1))
    dt = np.diff(run.times)
    assert np.all(step <= v * dt[:, None] + 1e-9)
    assert np.all(step[:, 0] == 0)  # the leader stays put


def _quiet(s: S.Scenario) -> S.Scenario:
    """``s`` without sensor noise or wheel slip."""
    import dataclasses

    return dataclasses.replace(
        s,
        lidar=dataclasses.replace(s.lidar, noise_frac=0.0),
        robot=dataclasses.replace(s.robot, odometry_noise=S.OdometryNoise(0.0, 0.0)),
    )


def test_trajectory_starts_at_the_truth(default_runs) -> None:
    run = default_runs["least-power"]
    np.testing.assert_array_equal(run.trajectory[0], run.scenario.poses())
    assert run.trajectory.shape == (len(run.times), 6, 3)


def _pairwise_min(traj: np.ndarray) -> float:
    xy = traj[:, :, :2]
    d = np.hypot(*(xy[:, :, None, :] - xy[:, None, :, :]).transpose(3, 0, 1, 2))
    n = traj.shape[1]
    d[:, np.arange(n), np.arange(n)] = np.inf
    return float(d.min())


def test_random_scenarios_collisions_never_hidden() -> None:
    rng = np.random.default_rng(2024)
    outcomes = []
    for k in range(100):
        n = 3 + k % 5
        spread = (100.0, 150.0, 200.0)[k % 3]
        s = S.random_scenario(n, spread, rng)
        run = simulate(s, METHODS[k % 4])
        closest = _pairwise_min(run.trajectory)
        r = s.robot.radius
        assert run.metrics.min_separation == pytest.approx(closest)
        if closest < 2 * r:
            assert run.metrics.collisions > 0 and not run.metrics.success
        else:
            assert run.metrics.collisions == 0
        outcomes.append(run.metrics.success)
    assert sum(outcomes) >= 90


def test_supervision_makes_a_crossing_follower_wait() -> None:
    # Two followers whose straight paths cross at the same moment: without supervision the
    # discs would meet at (200, 250) after 100 / 30 s.
    s = _quiet(
        S.validate(
            S.Scenario(
                leader=S.Pose(60.0, 60.0, 0.0),
                followers=(S.Pose(100.0, 250.0, 0.0), S.Pose(200.0, 150.0, math.pi / 2)),
            )
        )
    )
    ex = execute(s, np.array([[300.0, 250.0], [200.0, 350.0]]))
    traj = np.array(ex.frames)
    assert ex.failure == ""
    assert ex.wait_count.sum() >= 1
    hard = 2 * s.robot.radius + 0.5 * s.motion.safety_margin
    assert _pairwise_min(traj) >= hard - 0.5
    tol = s.motion.goal_tolerance
    assert math.hypot(*(traj[-1, 1, :2] - [300.0, 250.0])) <= tol
    assert math.hypot(*(traj[-1, 2, :2] - [200.0, 350.0])) <= tol
    # The one that waited arrives later than its free-running time.
    free = 200.0 / (s.robot.wheel_radius * s.robot.max_wheel_speed)
    assert np.nanmax(ex.arrived_at) > free + s.motion.dt


def test_deadlock_is_a_failure_not_a_hang() -> None:
    # A follower whose goal is taken by a robot that never moves (the leader) cannot
    # arrive; the run ends with a reason instead of running to the time limit.
    s = _quiet(
        S.validate(
            S.Scenario(leader=S.Pose(300.0, 250.0, 0.0), followers=(S.Pose(100.0, 250.0, 0.0),))
        )
    )
    ex = execute(s, np.array([[295.0, 250.0]]))
    assert "deadlock" in ex.failure
    assert ex.end_time < s.motion.time_limit
    assert ex.collisions == 0


def test_supervision_only_knows_what_the_leader_believes(monkeypatch: pytest.MonkeyPatch) -> None:
    # F2 stands on F1's way. Known to the leader, F1 is routed around it; unknown (NaN,
    # as for a follower the leader could not localise) and never looked for again, F1
    # drives into it, and the contact is counted rather than hidden. Looked for again
    # (the default), F2 is found in the first search and F1 keeps clear of it.
    s = _quiet(
        S.validate(
            S.Scenario(
                leader=S.Pose(60.0, 60.0, 0.0),
                followers=(S.Pose(100.0, 250.0, 0.0), S.Pose(200.0, 250.0, 0.0)),
            )
        )
    )
    goals = np.array([[300.0, 250.0], [200.0, 250.0]])
    known = execute(s, goals)
    assert known.collisions == 0 and known.failure == ""
    assert _pairwise_min(np.array(known.frames)) >= 2 * s.robot.radius
    unknown = s.poses()
    unknown[2] = np.nan
    searched = execute(s, goals, believed=unknown)
    assert [(e.kind, e.robot) for e in searched.events if e.kind == "found"] == [("found", 2)]
    assert searched.collisions == 0
    assert _pairwise_min(np.array(searched.frames)) >= 2 * s.robot.radius
    monkeypatch.setattr(simulation, "SEARCH_TIMES", (1e9,))
    blind = execute(s, goals, believed=unknown)
    assert blind.collisions >= 1
    assert _pairwise_min(np.array(blind.frames)) < 2 * s.robot.radius
