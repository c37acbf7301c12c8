"""The compiled tick (`_tick.Tick`) against the loop it replaced: the same steps in
Python, one compiled function at a time (steering, the check, the motion and prediction,
the contacts, the arrival test), from the same generator. Every run must give the same
trajectory, estimates, covariances, states and events, bit for bit: the tick's own
bookkeeping of the check and of arrivals, and where it leaves them to Python, decide as
the Python did."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Generator

import numpy as np
import pytest

from polyform_gui.core import _kinematics, _supervision
from polyform_gui.core import scenario as S
from polyform_gui.core import simulation as sim
from polyform_gui.core.formation import auto_radius
from polyform_gui.core.guidance import steer
from polyform_gui.core.supervision import lookahead


class _PythonLoop(sim._Execution):
    """`_Execution` whose tick loop is Python calling one compiled step at a time."""

    def _active(self) -> np.ndarray:
        act = sim._WANTS_TO_MOVE[self.state]
        if self.queue:
            head = next((k for k in self.queue if act[k]), None)
            only = np.zeros_like(act)
            if head is not None:
                only[head] = True
            for k in self.promoted:
                only[k] = act[k]
            act = only
        return act

    def _contacts_and_closest(self, t: float) -> None:
        low, _, _, _ = _supervision.close_pairs(
            np.ascontiguousarray(self.true[:, :2]), 2.0 * self.s.robot.radius - 1e-9
        )
        if self.n1 > 1:
            self.min_sep = min(self.min_sep, float(low))
        self._contacts(t)

    def run(self, clock: object) -> Generator[float, None, None]:  # noqa: C901
        s, m, g = self.s, self.s.motion, self.s.robot
        dt = m.dt
        every = max(1, round(m.supervision_interval / dt))
        taus = lookahead(every * dt)
        clear = 2.0 * g.radius + m.safety_margin
        v_max = g.wheel_radius * g.max_wheel_speed
        period = 1.0 / s.lidar.rate_hz
        next_sweep = period
        tol = m.goal_tolerance
        odo = g.odometry_noise
        idle = 0
        v = np.zeros(self.n1)
        w = np.zeros(self.n1)
        self._check_arrivals(0.0, tol)
        for tick in range(1, int(math.floor(m.time_limit / dt + 1e-9)) + 1):
            t = tick * dt
            active = self._active()
            if not active.any():
                if self.closed:
                    if self._done():
                        break
                elif not self._correction_round(t, tol):
                    break
                active = self._active()
            rows = np.flatnonzero(active)
            st = steer(
                self.lines, rows, self.mean[rows], self.goal[rows], m.lookahead,
                v_max if self.speed is None else self.speed[rows], g.wheel_radius,
                g.axle_length, g.max_wheel_speed,
            )  # fmt: skip
            v[:] = 0.0
            w[:] = 0.0
            v[rows], w[rows] = st.v, st.w
            if (tick - 1) % every == 0:
                ok = self._supervise(t - dt, active, v, w, taus, clear, v_max)
                self.cleared_speed = np.where(ok, v, 0.0)
                idle = 0 if ok.any() or not active.any() else idle + 1
                if idle >= sim._DEADLOCK and self._resolve_deadlock(t - dt, active, self._waits):
                    idle = 0
                if idle >= sim._DEADLOCK:
                    names = ", ".join(f"F{k}" for k in np.flatnonzero(active))
                    why = f"deadlock at t = {t - dt:.2f} s: {names} cannot move without a contact"
                    self._fail(t - dt, why)
                    break
            go = self.cleared & active
            v[~go] = 0.0
            w[~go] = 0.0
            if sim.HOLD_CLEARED_SPEED:
                np.minimum(v, self.cleared_speed, out=v)
            self._replan_if_off(t - dt, rows, st.cross_track, go)
            z = self.rng.standard_normal((2, self.n1))
            z_turn = np.asarray(self.rng.standard_normal(self.n1))
            _kinematics.move_and_predict(
                self.true, self.mean, self.cov, self.tracked, v, w, z, z_turn, self.travelled,
                g.axle_length, dt, odo.travel, odo.turn, self.sense.trans,
            )  # fmt: skip
            self._contacts_and_closest(t)
            if self.closed and t >= next_sweep - 1e-9:
                next_sweep += period
                ranges = self.sense.sweep(self.true, self.rng)
                prior_mean, prior_cov = self.mean, self.cov
                self.mean, self.cov, _ = self.sense.correct(
                    ranges, self.mean, self.cov, self.tracked, wide=False
                )
                if self.sense.paper:  # as the engine: two sweeps' estimates, two errors
                    prior_cov = prior_cov + self.cov
                self.sweep_times.append(t)
                self._forget_merged(t, period)
                self._forget_inconsistent(t, period, prior_mean, prior_cov, ranges[0])
                if t >= self.search_at - 1e-9 and not self.tracked[1:].all():
                    self._search(t, ranges)
            self._check_arrivals(t, tol)
            self._record(t)
            self.end_time = t
            if tick % 20 == 0:
                yield 0.0
            if self.closed and self._done():
                break
        else:
            if not self._done():
                self._fail(self.end_time, f"time limit of {m.time_limit:g} s reached")


def _layout(n: int, seed: int, **motion: object) -> S.Scenario:
    spread = 150.0 * math.sqrt((n + 1) / 8.0)
    side = max(500.0, 2.0 * (auto_radius(n, 10.0) + spread / 2.0) + 60.0)
    base = S.Scenario(
        arena=S.Arena(side, side),
        solver="exact",
        motion=dataclasses.replace(S.MotionSpec(), **motion),  # type: ignore[arg-type]
    )
    return S.random_scenario(n, spread, np.random.default_rng(seed), base=base)


def _same_runs(s: S.Scenario, method: str, monkeypatch: pytest.MonkeyPatch) -> sim.Run:
    ours = sim.simulate(s, method)
    with monkeypatch.context() as mp:
        mp.setattr(sim, "_Execution", _PythonLoop)
        theirs = sim.simulate(s, method)
    for name in ("times", "trajectory", "estimates", "covariances", "states", "sweep_times"):
        a, b = getattr(ours, name), getattr(theirs, name)
        assert a.shape == b.shape and a.tobytes() == b.tobytes(), name
    assert ours.events == theirs.events
    assert repr(ours.metrics) == repr(theirs.metrics)  # (nan fields compare unequal)
    return theirs


@pytest.mark.parametrize(
    ("n", "seed", "method", "motion"),
    [
        (7, 7001, "least-power", {}),
        (7, 7002, "minimum-time", {"guidance": "open-loop"}),
        (10, 10003, "cluster-matching", {}),  # one at a time, queued robots let go early
        (12, 12004, "capt", {}),  # per-robot speeds
        (20, 20005, "greedy", {"guidance": "open-loop"}),
    ],
)
def test_the_compiled_tick_runs_as_the_python_loop(
    n: int, seed: int, method: str, motion: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    run = _same_runs(_layout(n, seed, **motion), method, monkeypatch)
    kinds = {e.kind for e in run.events}
    assert "arrival" in kinds and len(run.times) > 50


def test_the_compiled_tick_waits_reroutes_and_deadlocks_as_the_python_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The scale benchmark's 7-follower trial 77 deadlocks (no resolution allowed), and a
    follower cleared while turning on the spot touches another when not held to the
    speed it was cleared at: waits, resumes, re-routes, the deadlock and a contact."""
    from polyform_gui.core import experiments as ex

    for name in ("DEADLOCK_REROUTES", "DOUBT_RELAXATIONS", "MAX_YIELDS"):
        monkeypatch.setattr(sim, name, 0)
    base = S.Scenario(arena=S.Arena(500.0, 500.0), solver="exact")
    s77 = S.random_scenario(7, 150.0, np.random.default_rng(7077), base=base)
    run = _same_runs(s77, "least-power", monkeypatch)
    assert "deadlock" in run.metrics.failure
    assert {"wait", "resume", "replan"} <= {e.kind for e in run.events}
    exp = ex.make_experiment({"robots": [7], "spread": [100.0]}, trials=200, seed=1)
    (cfg,) = [c for c, t in exp.row_keys() if t == 177]
    s177, _ = ex.trial_scenario(exp.base, cfg, 177, exp.seed)
    monkeypatch.setattr(sim, "HOLD_CLEARED_SPEED", False)
    run = _same_runs(s177, "cluster-matching", monkeypatch)
    assert any(e.kind == "collision" for e in run.events)


def test_the_compiled_tick_with_obstacles_and_leader_only_runs_as_the_python_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    s = _layout(10, 10007)
    s = S.with_random_obstacles(s, 4, S.obstacle_rng(s.seed))
    assert len(s.obstacles) == 4  # the obstacle path of the check is the one compared
    _same_runs(s, "least-power", monkeypatch)  # asserts the two runs equal, byte for byte
    lone = dataclasses.replace(_layout(8, 8008), localization=S.LocalizationSpec("leader"))
    _same_runs(lone, "minimum-time", monkeypatch)


def test_the_compiled_tick_resolves_deadlocks_as_the_python_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A paper-profile Fig. 10 trial whose followers out of the leader's range deadlock
    on their growing doubt: the resolutions (the doubt halved for the robots of the
    deadlock, per robot in the compiled check) give the same run in both loops."""
    from polyform_gui.core import experiments as ex

    base = S.apply_profile(S.default_scenario(), "paper")
    cfg = (("robots", 5), ("spread", 200.0), ("lidar.max_range", 60.0), ("method", "least-power"))
    s, _ = ex.trial_scenario(base, cfg, 2, 1)
    run = _same_runs(s, "least-power", monkeypatch)
    assert any(e.kind == "deadlock" for e in run.events)
