"""Deadlocks of the leader's supervision: the wait-for cycle detector on hand-made graphs,
and scenes that deadlock with the resolutions turned off and finish, without a contact,
with them on."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from polyform_gui.core import scenario as S
from polyform_gui.core import simulation as sim
from polyform_gui.core.obstacles import PolygonObstacle
from polyform_gui.core.supervision import wait_for_cycle


def _graph(n: int, edges: list[tuple[int, int]]) -> np.ndarray:
    g = np.zeros((n, n), dtype=bool)
    for a, b in edges:
        g[a, b] = True
    return g


def _is_cycle(g: np.ndarray, ring: list[int]) -> bool:
    """Distinct robots, each waiting for the next, the last for the first."""
    return len(set(ring)) == len(ring) > 0 and all(
        g[ring[i], ring[(i + 1) % len(ring)]] for i in range(len(ring))
    )


def _has_cycle_brute(g: np.ndarray) -> bool:
    """Some robot reaches itself: the transitive closure by repeated squaring."""
    n = g.shape[0]
    reach = g.copy()
    for _ in range(max(1, math.ceil(math.log2(max(n, 2)))) + 1):
        reach = reach | ((reach.astype(int) @ reach.astype(int)) > 0)
    return bool(np.diag(reach).any())


def test_no_cycle_in_an_empty_graph_or_a_chain() -> None:
    assert wait_for_cycle(np.zeros((0, 0), dtype=bool)) == []
    assert wait_for_cycle(np.zeros((4, 4), dtype=bool)) == []
    # 3 -> 2 -> 1 -> 0 and 3 -> 0: every wait ends at robot 0, who waits for nobody
    assert wait_for_cycle(_graph(4, [(3, 2), (2, 1), (1, 0), (3, 0)])) == []


def test_two_robots_waiting_for_each_other() -> None:
    assert wait_for_cycle(_graph(3, [(1, 2), (2, 1)])) == [1, 2]


def test_a_cycle_of_three_behind_a_tail() -> None:
    # 0 -> 1 -> 2 -> 3 -> 1: robot 0 waits on the cycle 1, 2, 3 without being in it
    g = _graph(5, [(0, 1), (1, 2), (2, 3), (3, 1), (4, 3)])
    assert wait_for_cycle(g) == [1, 2, 3]


def test_a_robot_waiting_for_itself_is_a_cycle_of_one() -> None:
    assert wait_for_cycle(_graph(3, [(0, 1), (2, 2)])) == [2]


def test_of_two_cycles_the_first_met_from_the_lowest_index() -> None:
    g = _graph(6, [(4, 5), (5, 4), (1, 3), (3, 2), (2, 1)])
    assert wait_for_cycle(g) == [1, 3, 2]


def test_the_cycle_found_on_random_graphs_against_brute_force() -> None:
    rng = np.random.default_rng(31)
    found = 0
    for _ in range(400):
        n = int(rng.integers(1, 9))
        g = rng.random((n, n)) < rng.uniform(0.05, 0.3)
        ring = wait_for_cycle(g)
        assert bool(ring) == _has_cycle_brute(g)
        if ring:
            found += 1
            assert _is_cycle(g, ring)
    assert 50 < found < 350  # both kinds of graph were drawn


def _quiet(s: S.Scenario) -> S.Scenario:
    return dataclasses.replace(
        s,
        lidar=dataclasses.replace(s.lidar, noise_frac=0.0),
        robot=dataclasses.replace(s.robot, odometry_noise=S.OdometryNoise(0.0, 0.0)),
    )


def _corridor() -> tuple[S.Scenario, np.ndarray]:
    """Two followers swapping ends through a corridor 36 wide (one robot's clearance
    of 22 fits, two side by side do not), 100 long, between two blocks that span the
    arena: there is no other way."""
    top = PolygonObstacle(((200.0, 268.0), (300.0, 268.0), (300.0, 500.0), (200.0, 500.0)))
    bottom = PolygonObstacle(((200.0, 0.0), (300.0, 0.0), (300.0, 232.0), (200.0, 232.0)))
    s = S.Scenario(
        leader=S.Pose(450.0, 450.0, 0.0),
        followers=(S.Pose(150.0, 250.0, 0.0), S.Pose(350.0, 250.0, math.pi)),
        obstacles=(top, bottom),
    )
    return _quiet(S.validate(s)), np.array([[350.0, 250.0], [150.0, 250.0]])


def _pairwise_min(frames: np.ndarray) -> float:
    xy = frames[:, :, :2]
    d = np.hypot(xy[:, :, None, 0] - xy[:, None, :, 0], xy[:, :, None, 1] - xy[:, None, :, 1])
    n = xy.shape[1]
    d[:, np.arange(n), np.arange(n)] = np.inf
    return float(d.min())


def test_two_robots_swapping_through_a_corridor(monkeypatch: pytest.MonkeyPatch) -> None:
    s, goals = _corridor()
    r = s.robot.radius
    with monkeypatch.context() as mp:
        mp.setattr(sim, "MAX_YIELDS", 0)
        mp.setattr(sim, "DOUBT_RELAXATIONS", 0)
        stuck = sim.execute(s, goals)
    assert "deadlock" in stuck.failure
    ex = sim.execute(s, goals)
    assert ex.failure == ""
    assert ex.collisions == 0 and ex.obstacle_contacts == 0
    assert _pairwise_min(np.array(ex.frames)) >= 2.0 * r
    # both arrived where they were sent, within the goal tolerance
    end = ex.true[1:, :2]
    assert np.hypot(*(end - goals).T).max() <= s.motion.goal_tolerance
    backs = [e.detail for e in ex.events if e.kind == "deadlock"]
    assert backs and "backs off" in backs[0] and "F1 -> F2" in backs[0]


def _fig10_trial(profile: str, cfg: tuple[tuple[str, object], ...], trial: int) -> S.Scenario:
    from polyform_gui.core.experiments import trial_scenario

    base = S.apply_profile(S.default_scenario(), profile)
    s, _ = trial_scenario(base, cfg, trial, 1)
    return s


@pytest.mark.parametrize(
    ("profile", "cfg", "trial", "how"),
    [
        # the leader sees F1, F3, F4 no more (range 60): their doubt grows until each
        # crowds a robot standing far beyond the clearance, and nobody can move (the run
        # then ends with F1 and F2 off their vertices, believed on them: the estimates of
        # robots driven blind that long, not the supervision)
        (
            "paper",
            (
                ("robots", 5),
                ("spread", 200.0),
                ("lidar.max_range", 60.0),
                ("method", "least-power"),
            ),
            2,
            "half the doubt",
        ),
        # cluster matching's queue: the robots queued behind a waiting one go too
        (
            "polyform",
            (("robots", 7), ("spread", 100.0), ("method", "cluster-matching")),
            118,
            "the queue gives way",
        ),
    ],
)
def test_fig10_trials_that_deadlocked_finish(
    profile: str,
    cfg: tuple[tuple[str, object], ...],
    trial: int,
    how: str,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    s = _fig10_trial(profile, cfg, trial)
    with monkeypatch.context() as mp:
        # the resolutions before these: the two re-routes only
        mp.setattr(
            sim._Execution,
            "_resolve_deadlock",
            lambda self, t, active, waits: self._reroute_deadlocked(t, active),
        )
        before = sim.simulate(s)
    assert "deadlock" in before.metrics.failure
    run = sim.simulate(s)
    if profile == "paper":
        assert "deadlock" not in run.metrics.failure
        assert "believed within tolerance" in run.metrics.failure
    else:
        assert run.metrics.success, run.metrics.failure
    assert run.metrics.collisions == 0
    assert run.metrics.min_separation >= 2.0 * s.robot.radius
    assert any(e.kind == "deadlock" and how in e.detail for e in run.events)


def _standing_execution(s: S.Scenario, goals: np.ndarray) -> sim._Execution:
    """`sim.execute`'s set-up without the run: the leader believes every pose."""
    true0 = s.poses()
    n1 = true0.shape[0]
    tracked = np.ones(n1, dtype=bool)
    tracked[0] = False
    cov = np.zeros((n1, 3, 3))
    cov[1:] = np.diag([1e-4, 1e-4, 1e-6])
    goal_xy = np.full((n1, 2), np.nan)
    goal_xy[1:] = goals
    paths = [sim._route_around_leader(s, tuple(true0[k]), goal_xy[k]) for k in range(1, n1)]
    rng = np.random.default_rng(0)
    return sim._Execution(
        s, sim._Sensor(s), rng, true0, true0.copy(), cov, tracked, goal_xy, paths, None
    )


@pytest.mark.parametrize("room", [1.0, 4.0, 8.0])
def test_a_deadlocks_re_route_backs_off_out_of_the_room_it_keeps(room: float) -> None:
    # F1 stands 24 from F2 (clearance 22): inside the room a deadlock's re-route keeps
    # (22 + room) once room > 2. Its route first backs straight away from F2 to
    # 22 + room + 1, and never comes nearer F2 than it starts; with the room routes
    # always keep (1), 24 is outside it and the route goes straight on as before.
    s = _quiet(
        S.validate(
            S.Scenario(
                leader=S.Pose(400.0, 400.0, 0.0),
                followers=(S.Pose(200.0, 200.0, 0.0), S.Pose(224.0, 200.0, 0.0)),
            )
        )
    )
    goals = np.array([[300.0, 200.0], [224.0, 200.0]])
    ex = _standing_execution(s, goals)
    clear = 2.0 * s.robot.radius + s.motion.safety_margin
    ex._reroute(0.0, 1, ex.mean[[2], :2], 0.0, "test", room)
    route = ex.routes[1]
    assert route is not None
    pts = np.array([route.pose_at(u)[:2] for u in np.linspace(0.0, route.length, 400)])
    d = np.hypot(pts[:, 0] - 224.0, pts[:, 1] - 200.0)
    if clear + room > 24.0:
        first = route.parts[0]
        end = np.array(first.pose_at(first.length)[:2])
        # straight back along -x, to clear + room + 1 from F2
        assert end == pytest.approx([224.0 - (clear + room + 1.0), 200.0], abs=1e-6)
        assert d.min() >= 24.0 - 1e-6
        assert d[pts[:, 0] > 224.0].min() >= clear + room - 1e-6  # round F2 with the room
    else:
        assert pts[:, 0].min() >= 200.0 - 1e-6  # no step back: it sets off round F2


def _no_join(monkeypatch: pytest.MonkeyPatch) -> None:
    """Eqs. 16-21 on every arc, as if each were a disc."""
    from polyform_gui.core import identification, paper_localisation

    def as_is(cl, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        return cl

    monkeypatch.setattr(paper_localisation, "join_near", as_is)
    monkeypatch.setattr(identification, "join_near", as_is)


@pytest.mark.parametrize(
    ("cfg", "trial", "without"),
    [
        # F3, lost and never found again, stands 12 from F1's vertex: F1 cannot reach it
        # (a deadlock on the engine before the two arcs were joined, and without them)
        ((("robots", 5), ("spread", 100.0), ("method", "cluster-matching")), 10, "deadlock"),
        # F3 drives past the leader 24 away, inside the LIDAR's minimum range + r: the
        # leader sees two arcs and eqs. 16-21 a disc r to each side of it; F3 is lost
        # and not found again (a deadlock behind it before the arcs were joined)
        ((("robots", 7), ("spread", 100.0), ("method", "least-power")), 4, "not localised"),
    ],
)
def test_paper_trials_deadlocked_by_a_disc_too_near_finish(
    cfg: tuple[tuple[str, object], ...],
    trial: int,
    without: str,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    s = _fig10_trial("paper", cfg, trial)
    with monkeypatch.context() as mp:
        _no_join(mp)
        before = sim.simulate(s)
    assert without in before.metrics.failure
    run = sim.simulate(s)
    assert run.metrics.success, run.metrics.failure
    assert run.metrics.collisions == 0
    assert run.metrics.min_separation >= 2.0 * s.robot.radius


@pytest.mark.parametrize("profile", ["polyform", "paper"])
def test_a_follower_forgotten_after_a_jump_is_kept_clear_of_where_it_was_expected(
    profile: str,
) -> None:
    # A sweep moved F1's estimate 9 units (its covariance 0.01): the leader forgets it.
    # Under the paper's estimator the jump is eqs. 16-21 off (a disc partly hidden, say),
    # so the robot may stand where it was expected: both points are kept clear of. A
    # filter's jump is the filter on another robot's hits: only the new point.
    s = S.validate(
        S.Scenario(
            leader=S.Pose(400.0, 400.0, 0.0),
            followers=(S.Pose(200.0, 200.0, 0.0), S.Pose(300.0, 200.0, 0.0)),
        )
    )
    s = S.apply_profile(s, profile)
    ex = _standing_execution(s, np.array([[200.0, 300.0], [300.0, 300.0]]))
    prior_mean, prior_cov = ex.mean.copy(), ex.cov.copy() + np.diag([0.01, 0.01, 1e-4])
    ex.mean[1, :2] = (209.0, 200.0)
    nb = s.lidar.angles.shape[0]
    ex._forget_inconsistent(1.0, 0.2, prior_mean, prior_cov, np.full(nb, np.inf))
    assert not ex.tracked[1] and ex.tracked[2]
    assert [e.robot for e in ex.events if e.kind == "lost"] == [1]
    want = [[209.0, 200.0], [200.0, 200.0]] if profile == "paper" else [[209.0, 200.0]]
    assert ex.unseen.tolist() == want
