"""The Wi-Fi link (`comms`): its scenario keys, lost and delayed scans, delayed commands."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from polyform_gui.core import comms
from polyform_gui.core import scenario as S
from polyform_gui.core.errors import ScenarioError
from polyform_gui.core.simulation import execute, simulate


@pytest.mark.parametrize(
    ("field", "value", "words"),
    [
        ("comms.loss", 1.0, "must be in [0, 1)"),
        ("comms.loss", -0.1, "must be in [0, 1)"),
        ("comms.delay_s", -0.5, "non-negative"),
        ("comms.delay_s", 61.0, "at most 60"),
    ],
)
def test_bad_values_name_the_field_and_the_value(field: str, value: float, words: str) -> None:
    with pytest.raises(ScenarioError) as err:
        S.apply_overrides(S.default_scenario(), {field: value})
    text = str(err.value)
    assert text.startswith(field) and words in text and f"{value:g}" in text


def test_the_default_link_is_ideal_and_makes_no_link() -> None:
    s = S.default_scenario()
    assert s.comms.delay_s == 0.0 and s.comms.loss == 0.0 and s.comms.ideal
    assert not S.apply_overrides(s, {"comms.loss": 0.1}).comms.ideal


def test_command_delay_in_whole_ticks() -> None:
    assert comms.command_delay_ticks(0.0, 0.05) == 0
    assert comms.command_delay_ticks(0.1, 0.05) == 2
    assert comms.command_delay_ticks(0.12, 0.05) == 2  # 2.4 ticks
    assert comms.command_delay_ticks(0.13, 0.05) == 3  # 2.6 ticks
    assert comms.command_delay_ticks(0.5, 0.05) == 10


class _Sense:
    """A correction by hand: each robot's estimate moves by ``shift``, variances halve."""

    shift = np.array([1.0, -2.0, 0.1])

    def __init__(self) -> None:
        self.got: list[np.ndarray] = []
        self.tracked: list[np.ndarray] = []

    def correct(self, ranges, mean, cov, tracked, *, wide):  # noqa: ANN001, ANN201
        self.got.append(ranges.copy())
        self.tracked.append(np.array(tracked, dtype=bool))
        return mean + self.shift, 0.5 * cov, 0


def test_a_lost_scan_is_not_used() -> None:
    # The loss draws are the link generator's first uniforms: those below the loss are
    # the followers whose scans are lost (row 0, the leader's own scan, never is).
    n1, seed, loss = 6, 12345, 0.5
    link = comms.Link(S.CommsSpec(0.0, loss), n1, seed, 0.05)
    u = np.random.default_rng(np.random.SeedSequence([seed, comms.STREAM])).random(n1)
    lost = [k for k in range(1, n1) if u[k] < loss]
    assert 0 < len(lost) < n1 - 1  # this seed loses some and keeps some
    ranges = np.arange(n1 * 4, dtype=float).reshape(n1, 4) + 1.0
    mean = np.zeros((n1, 3))
    cov = np.tile(np.eye(3), (n1, 1, 1))
    link.post(0.0, ranges, mean, cov)
    assert link.due(0.0, True)
    sense = _Sense()
    got, *_ = link.fuse(0.0, sense, mean, cov, np.ones(n1, dtype=bool))
    for k in range(n1):
        if k in lost:
            assert np.isinf(got[k]).all() and np.isinf(sense.got[0][k]).all()
        else:
            assert np.array_equal(got[k], ranges[k])
    assert link.scans_lost.tolist() == [int(k in lost) for k in range(n1)]
    assert link.scans_used.tolist() == [0] + [int(k not in lost) for k in range(1, n1)]


def test_a_delayed_sweep_is_fused_when_it_arrives_and_carried_forward() -> None:
    n1 = 3
    link = comms.Link(S.CommsSpec(0.2, 0.0), n1, 7, 0.05)
    mean0 = np.array([[0.0, 0.0, 0.0], [10.0, 20.0, 0.5], [30.0, 40.0, -0.5]])
    cov0 = np.tile(np.diag([1.0, 1.0, 0.01]), (n1, 1, 1))
    link.post(1.0, np.ones((n1, 4)), mean0, cov0)
    assert not link.due(1.0, True)  # taken now, arrives 0.2 s later
    assert not link.due(1.15, False)
    assert link.due(1.2, False)
    # since the sweep the leader predicted F1 3 right and 4 up, turning 0.2, and its
    # variances grew by 0.5 (x), 0.25 (y) and 0.001 (heading)
    mean = mean0.copy()
    mean[1] += (3.0, 4.0, 0.2)
    cov = cov0.copy()
    cov[1] += np.diag([0.5, 0.25, 0.001])
    _, m, c, *_ = link.fuse(1.2, _Sense(), mean, cov, np.ones(n1, dtype=bool))
    assert m[1] == pytest.approx([10.0 + 1.0 + 3.0, 20.0 - 2.0 + 4.0, 0.5 + 0.1 + 0.2])
    assert m[2] == pytest.approx([31.0, 38.0, -0.4])  # not moved: the correction alone
    assert np.allclose(c[1], np.diag([0.5 + 0.5, 0.5 + 0.25, 0.005 + 0.001]))
    assert np.array_equal(m[0], mean[0])  # the leader's own pose is not corrected
    assert link.last_scan[1] == 1.0 and not link.pending


def test_a_follower_found_while_a_sweep_is_in_flight_takes_no_part_in_it() -> None:
    """A sweep taken before follower 2 was found arrives after it was: the leader had no
    estimate of 2 at the sweep's instant (NaN, a zero covariance), so the correction of
    that instant leaves 2 out, and 2's estimate and covariance now are kept."""
    n1 = 3
    link = comms.Link(S.CommsSpec(0.2, 0.0), n1, 7, 0.05)
    mean0 = np.array([[0.0, 0.0, 0.0], [10.0, 20.0, 0.5], [np.nan, np.nan, np.nan]])
    cov0 = np.tile(np.diag([1.0, 1.0, 0.01]), (n1, 1, 1))
    cov0[2] = 0.0
    link.post(1.0, np.ones((n1, 4)), mean0, cov0)
    mean = mean0.copy()
    mean[2] = (50.0, 60.0, 1.0)  # found at 1.1 s
    cov = cov0.copy()
    cov[2] = np.diag([25.0, 25.0, 0.12])
    sense = _Sense()
    tracked = np.array([False, True, True])
    _, m, c, *_ = link.fuse(1.2, sense, mean, cov, tracked)
    assert sense.tracked[0].tolist() == [False, True, False]
    assert np.array_equal(m[2], mean[2]) and np.array_equal(c[2], cov[2])
    assert m[1] == pytest.approx(mean0[1] + _Sense.shift)


def test_runs_whose_followers_are_found_while_sweeps_are_in_flight_end() -> None:
    """The engine on the class of run above: scans lost and late (loss 0.3, 0.2 s), eight
    followers, some lost and found again while a sweep is on its way. Each run ends (the
    full filter's prior was given a follower with no estimate of the sweep's instant, not
    positive definite: a LinAlgError out of the run), and on this layout a follower is
    found while a sweep taken before it is in flight."""
    rng = np.random.default_rng(5)
    found_in_flight = 0
    for _ in range(11):
        s = S.random_scenario(8, 150.0, rng)
        s = dataclasses.replace(s, comms=S.CommsSpec(0.2, 0.3))
        run = simulate(s, "least-power")  # it ends, success or failure
        sweeps = np.asarray(run.sweep_times)
        for e in run.events:
            if e.kind == "found":
                # a sweep taken up to 0.2 s before, fused at or after the find
                found_in_flight += bool(((sweeps >= e.t - 0.2) & (sweeps < e.t)).any())
    assert found_in_flight > 0


def _one_follower(delay: float) -> S.Scenario:
    s = S.Scenario(leader=S.Pose(400.0, 400.0, 0.0), followers=(S.Pose(100.0, 250.0, 0.0),))
    s = dataclasses.replace(
        s,
        lidar=dataclasses.replace(s.lidar, noise_frac=0.0),
        robot=dataclasses.replace(s.robot, odometry_noise=S.OdometryNoise(0.0, 0.0)),
        comms=S.CommsSpec(delay, 0.0),
    )
    return S.validate(s)


def test_a_command_delayed_by_d_arrives_d_later() -> None:
    # 0.2 s is 4 ticks of 0.05 s: the follower stands for 4 ticks, and its first step
    # (tick 5) is the one the ideal link's follower takes at tick 1: the same command,
    # sent at tick 1 from the same estimate.
    goal = np.array([[300.0, 250.0]])
    ideal = np.array(execute(_one_follower(0.0), goal).frames)
    late = np.array(execute(_one_follower(0.2), goal).frames)
    d = 4
    for k in range(1, d + 1):
        assert np.array_equal(late[k, 1], late[0, 1])
    assert not np.array_equal(ideal[1, 1], ideal[0, 1])
    step_ideal = ideal[1, 1] - ideal[0, 1]
    step_late = late[d + 1, 1] - late[d, 1]
    assert np.allclose(step_late, step_ideal, rtol=0, atol=1e-12)
    assert math.hypot(*step_ideal[:2]) > 0.1


def test_commands_and_losses_are_deterministic() -> None:
    s = dataclasses.replace(_one_follower(0.1), comms=S.CommsSpec(0.1, 0.3))
    goal = np.array([[300.0, 250.0]])
    a, b = execute(s, goal), execute(s, goal)
    assert np.array(a.frames).tobytes() == np.array(b.frames).tobytes()
    assert a.link is not None and b.link is not None
    lost = int(a.link.commands_lost[1])
    sent = int(a.link.commands_sent[1])
    assert lost == int(b.link.commands_lost[1]) and 0.15 * sent < lost < 0.45 * sent
