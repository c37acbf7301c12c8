"""Executing planned paths under the leader's supervision (the paper's Step 4).

Each follower drives its visible-tangent path open loop: the wheel commands are those of
the path the leader planned from its *estimate*, so the true trajectory is that path moved
rigidly from the estimated start pose to the true one (differential-drive kinematics are
the same in every frame). Localisation error therefore shows up as an error at arrival,
which the leader corrects in a later round (see `polyform_gui.core.simulation`).

Every ``supervision_interval`` the leader looks at all poses *as it believes them* and
clears followers to move for the next interval, by priority: the follower with the longest
remaining travel time goes first (it decides the completion time), ties by robot index. A
follower waits when its next interval would bring it closer than ``2 r + margin`` to a robot
it is approaching (the leader, a parked or waiting follower where it stands, a cleared one
where it will be). Moving away from a too-close robot is always allowed. When every
unfinished follower is waiting nothing can change any more: the round ends in deadlock.
Contacts are measured on the *true* poses at every tick and are never hidden.
"""

from __future__ import annotations

import math
from collections.abc import Generator, Sequence
from dataclasses import dataclass, field

import numpy as np

from .planning import Path, advance, time_to_traverse
from .routing import Route, route
from .run import Event
from .scenario import Scenario

# Sub-samples of one supervision interval at which separations are predicted.
_LOOKAHEAD_SAMPLES = 4
# How often one follower may be routed around a standstill in one round.
MAX_REPLANS = 8
# Supervision intervals a follower waits before it is routed around who is in its way.
PATIENCE = 10


@dataclass
class Leg:
    """One follower's planned motion in a round: a route in the leader's (believed) frame,
    driven from the follower's true pose."""

    robot: int
    route: Route
    true_start: tuple[float, float, float]

    def __post_init__(self) -> None:
        bx, by, bt = self.route.start
        tx, ty, tt = self.true_start
        self._rot = tt - bt
        self._c, self._s = math.cos(self._rot), math.sin(self._rot)
        self._b = (bx, by)
        self._t = (tx, ty)
        self.part = 0
        self.s = self.route.parts[0].s_min

    @property
    def path(self) -> Path:
        return self.route.parts[self.part]

    @property
    def finished(self) -> bool:
        return self.part == len(self.route.parts) - 1 and self.s >= self.path.length

    def to_true(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        """The true pose reached when the believed pose along the route is ``pose``."""
        dx, dy = pose[0] - self._b[0], pose[1] - self._b[1]
        return (
            self._t[0] + self._c * dx - self._s * dy,
            self._t[1] + self._s * dx + self._c * dy,
            math.remainder(pose[2] + self._rot, 2 * math.pi),
        )

    def remaining_time(self, speed: tuple[float, float, float, float]) -> float:
        rest = sum(time_to_traverse(p, *speed) for p in self.route.parts[self.part + 1 :])
        return time_to_traverse(self.path, *speed, s=self.s) + rest

    def step(
        self, dt: float, speed: tuple[float, float, float, float]
    ) -> tuple[float, float, float]:
        """Advance by ``dt``; returns the believed pose. A junction between two parts ends
        the tick there (the rest of that tick is not carried over)."""
        self.s, pose, _, _ = advance(self.path, self.s, dt, *speed)
        if self.s >= self.path.length and self.part < len(self.route.parts) - 1:
            self.part += 1
            self.s = self.path.s_min
        return (pose[0], pose[1], pose[2])

    def predict(self, taus: np.ndarray, speed: tuple[float, float, float, float]) -> np.ndarray:
        """Believed positions at the times ``taus`` from now, without moving."""
        part, s = self.part, self.s
        out = []
        last = 0.0
        for tau in taus:
            path = self.route.parts[part]
            s, pose, _, _ = advance(path, s, float(tau - last), *speed)
            if s >= path.length and part < len(self.route.parts) - 1:
                part += 1
                s = self.route.parts[part].s_min
            last = float(tau)
            out.append(pose[:2])
        return np.array(out)


@dataclass
class RoundResult:
    """What one round of execution recorded (ticks after its start)."""

    times: list[float] = field(default_factory=list)
    poses: list[np.ndarray] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    finished_at: dict[int, float] = field(default_factory=dict)
    travelled: dict[int, float] = field(default_factory=dict)
    waits: dict[int, int] = field(default_factory=dict)
    min_separation: float = math.inf
    collisions: int = 0
    failure: str = ""
    end_time: float = 0.0


def _speed_args(s: Scenario) -> tuple[float, float, float, float]:
    g = s.robot
    v_max = g.wheel_radius * g.max_wheel_speed
    return v_max, g.wheel_radius, g.axle_length, g.max_wheel_speed


def execute_round(
    scenario: Scenario,
    true_poses: np.ndarray,
    believed: np.ndarray,
    legs: Sequence[Leg],
    t0: float,
    *,
    sequential: Sequence[int] | None = None,
    contacts: set[tuple[int, int]] | None = None,
) -> Generator[float, None, RoundResult]:
    """Drive ``legs`` from time ``t0``; yields the fraction done now and then, returns a
    `RoundResult`. ``true_poses``/``believed`` are (N + 1, 3) at the start of the round
    (robot 0 the leader); ``sequential`` lists robots that move strictly one after another
    (cluster matching). ``contacts`` carries pairs already in contact from a previous round.
    """
    m = scenario.motion
    r = scenario.robot.radius
    clear = 2.0 * r + m.safety_margin
    dt = m.dt
    every = max(1, round(m.supervision_interval / dt))
    horizon = every * dt
    speed = _speed_args(scenario)
    true = true_poses.copy()
    belief = believed.copy()
    res = RoundResult()
    by_robot = {leg.robot: leg for leg in legs}
    done = {k for k, leg in by_robot.items() if leg.route.length == 0 and leg.s == 0}
    for k in done:
        res.finished_at[k] = t0
    res.travelled = {k: 0.0 for k in by_robot}
    res.waits = {k: 0 for k in by_robot}
    replans = {k: 0 for k in by_robot}
    waited: dict[int, int] = {}
    waiting: set[int] = set()
    cleared: list[int] = []
    contacts = set() if contacts is None else contacts
    queue = [k for k in (sequential or []) if k in by_robot]
    total_time = max((leg.remaining_time(speed) for leg in legs), default=0.0) * (
        len(legs) if sequential else 1
    )
    deadline = m.time_limit
    arena = (scenario.arena.width, scenario.arena.height)
    t = t0
    tick = 0
    res.times.append(t)
    res.poses.append(true.copy())
    res.min_separation = min_separation(true)

    while len(done) < len(by_robot):
        if tick % every == 0:
            active = [k for k in by_robot if k not in done]
            if queue:
                active = [next(k for k in queue if k not in done)]
            cleared = _supervise(active, by_robot, belief, clear, horizon, speed)
            if not cleared and queue:
                # One at a time, but the one in the way goes first.
                k = active[0]
                ahead = [
                    j
                    for j in _blockers(k, by_robot, belief, clear, horizon, speed)
                    if j in by_robot and j not in done
                ]
                if ahead:
                    queue.remove(ahead[0])
                    queue.insert(queue.index(k), ahead[0])
                    active = [ahead[0]]
                    cleared = _supervise(active, by_robot, belief, clear, horizon, speed)
            # A follower that has waited a while behind robots standing still (parked,
            # queued or waiting themselves) is routed around them, turning in place;
            # when nobody can move at all, that is tried at once, highest priority first.
            stuck = [k for k in active if k not in cleared]
            if cleared:
                stuck = [k for k in stuck if waited.get(k, 0) >= PATIENCE]
            stuck.sort(key=lambda j: (-by_robot[j].remaining_time(speed), j))
            if queue and not cleared:
                # One at a time: the queued robot in the way may have to go round first.
                stuck += [
                    j
                    for j in _blockers(active[0], by_robot, belief, clear, horizon, speed)
                    if j in by_robot and j not in done and j not in stuck
                ]
            for k in stuck:
                if replans[k] >= MAX_REPLANS:
                    continue
                moving = set(cleared)
                blockers = _blockers(k, by_robot, belief, clear, horizon, speed)
                if any(j in moving for j in blockers):
                    continue
                standing = [j for j in range(len(belief)) if j != k and j not in moving]
                parts = route(
                    tuple(belief[k]),
                    by_robot[k].route.goal,
                    0.0,
                    belief[standing, :2],
                    clear + 1.0,
                    arena,
                    r + 1.0,
                )
                new = Leg(k, Route(parts), tuple(true[k]))
                replans[k] += 1
                if _supervise([k], {k: new}, belief, clear, horizon, speed):
                    by_robot[k] = new
                    waited[k] = 0
                    res.events.append(Event(t, "replan", k, None, f"{len(parts)} parts"))
                    if queue and k not in active:
                        queue.remove(k)
                        queue.insert(queue.index(active[0]), k)
                        active = [k]
                    if not cleared:
                        break
            cleared = _supervise(active, by_robot, belief, clear, horizon, speed)
            for k in active:
                waited[k] = 0 if k in cleared else waited.get(k, 0) + 1
            for k in active:
                if k not in cleared and k not in waiting:
                    waiting.add(k)
                    res.waits[k] += 1
                    res.events.append(Event(t, "wait", k, None, "too close ahead"))
                elif k in cleared and k in waiting:
                    waiting.discard(k)
                    res.events.append(Event(t, "resume", k))
            if not cleared:
                names = ", ".join(f"F{k}" for k in sorted(active))
                res.failure = f"deadlock at t = {t:.2f} s: {names} cannot move without a contact"
                res.events.append(Event(t, "failure", min(active), None, res.failure))
                break
        t = t0 + (tick + 1) * dt
        tick += 1
        for k in cleared:
            leg = by_robot[k]
            pose = leg.step(dt, speed)
            new_true = leg.to_true(pose)
            res.travelled[k] += math.hypot(new_true[0] - true[k, 0], new_true[1] - true[k, 1])
            belief[k] = pose
            true[k] = new_true
            if leg.finished:
                done.add(k)
                res.finished_at[k] = t
                res.events.append(Event(t, "arrival", k))
        cleared = [k for k in cleared if k not in done]
        res.times.append(t)
        res.poses.append(true.copy())
        _check_contacts(true, r, t, contacts, res)
        if t >= deadline - 1e-9 and len(done) < len(by_robot):
            res.failure = f"time limit of {deadline:g} s reached"
            res.events.append(Event(t, "failure", 0, None, res.failure))
            break
        if tick % 20 == 0 and total_time > 0:
            yield min(1.0, (t - t0) / total_time)
    res.end_time = t
    return res


def min_separation(poses: np.ndarray) -> float:
    """The smallest centre-to-centre distance between any two robots of ``poses``."""
    xy = poses[:, :2]
    d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    iu = np.triu_indices(len(xy), 1)
    return float(d[iu].min()) if len(iu[0]) else math.inf


def _check_contacts(
    poses: np.ndarray, r: float, t: float, contacts: set[tuple[int, int]], res: RoundResult
) -> None:
    xy = poses[:, :2]
    d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    iu = np.triu_indices(len(xy), 1)
    res.min_separation = min(res.min_separation, float(d[iu].min()) if len(iu[0]) else math.inf)
    touching = {(int(a), int(b)) for a, b in zip(*iu) if d[a, b] < 2.0 * r - 1e-9}
    for a, b in sorted(touching - contacts):
        res.collisions += 1
        res.events.append(Event(t, "collision", b, a, f"centres {d[a, b]:.2f} apart"))
    contacts.intersection_update(touching)
    contacts.update(touching)


def _lookahead(horizon: float) -> np.ndarray:
    """The times within the next interval at which separations are predicted."""
    return horizon * np.arange(1, _LOOKAHEAD_SAMPLES + 1) / _LOOKAHEAD_SAMPLES


def _blockers(
    k: int,
    legs: dict[int, Leg],
    belief: np.ndarray,
    clear: float,
    horizon: float,
    speed: tuple[float, float, float, float],
) -> list[int]:
    """The robots, standing where they are, that keep ``k`` from moving, nearest first."""
    taus = _lookahead(horizon)
    mine = legs[k].predict(taus, speed)
    here = belief[k, :2]
    out = []
    for j in range(len(belief)):
        if j != k and _crowds(mine, here, belief[j, :2], belief[j, :2], clear):
            out.append((math.hypot(here[0] - belief[j, 0], here[1] - belief[j, 1]), j))
    return [j for _, j in sorted(out)]


def _crowds(
    mine: np.ndarray, here: np.ndarray, other: np.ndarray, there: np.ndarray, clear: float
) -> bool:
    """Whether moving from ``here`` through ``mine`` (predicted positions) closes in below
    ``clear`` on a robot now at ``there`` and then at ``other`` (one position, or one per
    prediction). Moving away from a robot that is already too close never does."""
    other = np.broadcast_to(other, mine.shape)
    gap = float(np.hypot(mine[:, 0] - other[:, 0], mine[:, 1] - other[:, 1]).min())
    now = math.hypot(here[0] - there[0], here[1] - there[1])
    return gap < clear and gap < now - 1e-9


def _supervise(
    active: list[int],
    legs: dict[int, Leg],
    belief: np.ndarray,
    clear: float,
    horizon: float,
    speed: tuple[float, float, float, float],
) -> list[int]:
    """Which of ``active`` may move during the next interval (see the module docstring)."""
    order = sorted(active, key=lambda k: (-legs[k].remaining_time(speed), k))
    taus = _lookahead(horizon)
    predicted = {k: legs[k].predict(taus, speed) for k in order}
    cleared: list[int] = []
    n = len(belief)
    for k in order:
        mine = predicted[k]
        here = belief[k, :2]
        ok = True
        for j in range(n):
            if j == k:
                continue
            other = predicted[j] if j in cleared else belief[j, :2]
            if _crowds(mine, here, other, belief[j, :2], clear):
                ok = False
                break
        if ok:
            cleared.append(k)
    return cleared
