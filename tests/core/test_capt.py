"""CAPT (Turpin, Michael and Kumar 2014): the squared-distance assignment against a brute
force, the collision-free condition on hand cases, and synchronised arrivals."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from polyform_gui.core import capt
from polyform_gui.core import scenario as S
from polyform_gui.core.assignment import assign
from polyform_gui.core.simulation import cost_matrix, simulate


@pytest.mark.parametrize("n", range(1, 8))
def test_assignment_is_the_brute_force_minimum_of_squared_distances(n: int) -> None:
    rng = np.random.default_rng(100 + n)
    for _ in range(3):
        c = cost_matrix(rng.uniform(0, 300, (n, 2)), rng.uniform(0, 300, (n, 2)))
        sq = c**2
        best = min(
            math.fsum(sq[i, p[i]] for i in range(n)) for p in itertools.permutations(range(n))
        )
        got = assign(c, "sum", "capt")
        assert sorted(got.goal_of.tolist()) == list(range(n))
        assert math.fsum(sq[np.arange(n), got.goal_of]) == pytest.approx(best, rel=1e-12)
        assert got.sum_cost == pytest.approx(math.fsum(c[np.arange(n), got.goal_of]))


def test_squares_break_a_tie_of_the_sum_on_a_hand_case() -> None:
    # Robots at 0 and 1 on a line, goals at 3 and 2: in order (0 -> 2, 1 -> 3) and crossed
    # (0 -> 3, 1 -> 2) both sum to 4, but the squares are 4 + 4 = 8 against 9 + 1 = 10.
    c = cost_matrix(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[3.0, 0.0], [2.0, 0.0]]))
    assert c[0, 1] + c[1, 0] == c[0, 0] + c[1, 1] == 4.0
    assert assign(c, "sum", "capt").goal_of.tolist() == [1, 0]


def test_condition_by_hand() -> None:
    r = 10.0  # 2 sqrt 2 r = 28.284...
    held = capt.condition([(0, 0), (29, 0)], [(100, 0), (100, 30)], r)
    assert held.holds and held.start_gap == pytest.approx(29.0) and held.goal_gap == 30.0
    assert held.need == pytest.approx(28.2842712, abs=1e-6)
    starts_close = capt.condition([(0, 0), (28, 0)], [(100, 0), (100, 30)], r)
    assert not starts_close.holds and starts_close.start_gap == pytest.approx(28.0)
    goals_close = capt.condition([(0, 0), (0, 40)], [(50, 0), (70, 20)], r)  # 28.28 apart
    assert not goals_close.holds and goals_close.goal_gap == pytest.approx(math.sqrt(800))
    assert "fails" in goals_close.detail() and "holds" in held.detail()


def test_slow_down_extra_against_a_fine_integration_of_the_speed_law() -> None:
    # v = v_top * clip(d / 10, 0.15, 1) from d = 10 down to the stop, by small steps
    for stop in (0.5, 1.0, 3.0):
        d, t, dt = 10.0, 0.0, 1e-5
        while d > stop:
            d -= min(max(d / 10.0, 0.15), 1.0) * dt
            t += dt
        assert capt.slow_down_extra(stop) == pytest.approx(t - (10.0 - stop), rel=1e-3)


def test_synchronised_speeds_equalise_the_modelled_times() -> None:
    lengths, turns = np.array([100.0, 40.0, 0.0, 250.0]), np.array([0.0, 0.5, 0.0, 0.2])
    v = capt.synchronised_speeds(lengths, turns, 30.0, 16.0)
    times = turns + (lengths + 16.0) / v
    np.testing.assert_allclose(times, times[3])
    assert v.max() == pytest.approx(30.0) and (v <= 30.0).all()


def _quiet(s: S.Scenario) -> S.Scenario:
    """No sensor noise and no wheel slip."""
    return dataclasses.replace(
        s,
        lidar=dataclasses.replace(s.lidar, noise_frac=0.0),
        robot=dataclasses.replace(s.robot, odometry_noise=S.OdometryNoise(0.0, 0.0)),
    )


@pytest.mark.parametrize("guidance", ["closed-loop", "open-loop"])
def test_followers_arrive_together_without_noise(guidance: str) -> None:
    s = _quiet(S.default_scenario())
    s = dataclasses.replace(s, motion=dataclasses.replace(s.motion, guidance=guidance))
    run = simulate(s, "capt")
    assert run.metrics.success and run.metrics.waits == 0
    arrivals = np.array([f.arrival_time for f in run.followers])
    # every follower within two ticks of the others (a tick is the arrival test's grain)
    assert arrivals.max() - arrivals.min() <= 2 * s.motion.dt + 1e-9
    # while the same followers under least power arrive seconds apart
    other = np.array([f.arrival_time for f in simulate(s, "least-power").followers])
    assert other.max() - other.min() > 1.0
    # straight lines: each path is the start-goal distance, give or take the stop
    for f in run.followers:
        straight = math.dist(f.true_pose[:2], f.goal)
        assert f.path_length == pytest.approx(straight, abs=s.motion.goal_tolerance)
    (event,) = [e for e in run.events if e.kind == "capt"]
    assert event.t == 0.0 and event.detail.startswith("condition holds")


def test_a_run_whose_condition_fails_says_so_and_counts_collisions() -> None:
    s = S.default_scenario()
    # two followers 25 apart (< 28.28): the condition fails
    f = list(s.followers)
    f[1] = S.Pose(f[0].x + 25.0, f[0].y, 0.0)
    s = S.validate(dataclasses.replace(s, followers=tuple(f)))
    run = simulate(s, "capt")
    (event,) = [e for e in run.events if e.kind == "capt"]
    assert event.detail.startswith("condition fails: starts 25.00")
    assert run.metrics.collisions == sum(1 for e in run.events if e.kind == "collision")
