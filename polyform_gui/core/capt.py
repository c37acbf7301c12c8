"""CAPT, the concurrent assignment and planning of trajectories (a baseline).

Turpin, Michael and Kumar, "CAPT: Concurrent assignment and planning of trajectories for
multiple robots", The International Journal of Robotics Research 33(1), 2014. CAPT assigns
the goals by the minimum sum of squared distances (`assignment.assign` with method
``"capt"``) and drives every robot along the straight line from its start to its goal,
all starting together and all arriving together: each robot's speed is proportional to
its distance, the longest at top speed. When every two starts and every two goals are
more than ``2 sqrt(2) r`` apart, no two robots ever come closer than ``2 r`` (its
Theorem: `condition`).

Here the straight line is the planner's route with turn radius 0 (a turn in place, then
the line; round the leader when the line would cross it, as for every method), and the
synchrony is a per-follower speed limit (`synchronised_speeds`) that makes the time the
guidance will take, the turn in place and the slowing down near the goal included, the
same for everyone. The leader's supervision stays on: a run whose condition fails may wait
rather than collide, and a follower told to wait falls out of step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import guidance
from .routing import Route
from .scenario import Scenario

FloatArray = NDArray[np.float64]

#: The separation CAPT's guarantee needs between every two starts and every two goals,
#: in robot radii.
SEPARATION_RADII = 2.0 * math.sqrt(2.0)


@dataclass(frozen=True)
class Condition:
    """Whether CAPT's collision-free condition holds for these starts and goals."""

    holds: bool
    start_gap: float  # the smallest distance between two starts (inf for one robot)
    goal_gap: float  # the smallest distance between two goals
    need: float  # 2 sqrt(2) r: both gaps must be larger

    def detail(self) -> str:
        """One line for the run's ``capt`` event."""
        word = "holds" if self.holds else "fails"
        return (
            f"condition {word}: starts {self.start_gap:.2f} and goals {self.goal_gap:.2f} "
            f"apart at least, need more than {self.need:.2f} (2 sqrt 2 r)"
        )


def _min_gap(xy: FloatArray) -> float:
    if len(xy) < 2:
        return math.inf
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    d[np.tril_indices(len(xy))] = np.inf
    return float(d.min())


def condition(starts: ArrayLike, goals: ArrayLike, radius: float) -> Condition:
    """CAPT's condition for the (n, 2) ``starts`` and ``goals`` of discs of ``radius``:
    every two starts and every two goals more than ``2 sqrt(2) radius`` apart."""
    s = np.asarray(starts, dtype=float).reshape(-1, 2)
    g = np.asarray(goals, dtype=float).reshape(-1, 2)
    need = SEPARATION_RADII * radius
    sg, gg = _min_gap(s), _min_gap(g)
    return Condition(bool(sg > need and gg > need), sg, gg, need)


def turn_time(angle: float, turn_rate: float) -> float:
    """How long the guidance turns in place to face a target ``angle`` (rad) off the
    heading: nothing within `guidance.TURN_IN_PLACE`, else full rate down to half a radian
    and then a rate proportional to the angle left, until within `guidance.ALIGNED`."""
    a = abs(angle)
    if a <= guidance.TURN_IN_PLACE or turn_rate <= 0:
        return 0.0
    fast = max(a - 0.5, 0.0) / turn_rate
    slow = math.log(min(a, 0.5) / guidance.ALIGNED) / (2.0 * turn_rate)
    return fast + max(slow, 0.0)


def slow_down_extra(stop: float) -> float:
    """The extra distance, at top speed, that the guidance's slowing down near the goal
    costs (within `guidance._SLOW_DOWN` the speed falls linearly to a creep) when it stops
    ``stop`` from the goal: the slowed time times the speed, less the distance."""
    zone, creep = guidance._SLOW_DOWN, guidance._CREEP
    knee = creep * zone
    stop = min(max(stop, 0.0), zone)
    slowed = zone * math.log(zone / max(knee, stop))  # where v = v_top * d / zone
    if stop < knee:
        slowed += (knee - stop) / creep  # where v = v_top * creep
    return slowed - (zone - stop)


def synchronised_speeds(
    lengths: ArrayLike, turns: ArrayLike, v_max: float, extra: float
) -> FloatArray:
    """Top speeds that make everyone arrive at once: follower i takes ``turns[i] +
    (lengths[i] + extra) / v_i`` (turn in place, then its line at ``v_i`` with the
    slowing down near the goal worth ``extra`` more), the slowest of them at ``v_max``."""
    length = np.asarray(lengths, dtype=float) + extra
    turn = np.asarray(turns, dtype=float)
    if length.size == 0:
        return np.zeros(0)
    total = float(np.max(turn + length / v_max))
    left = np.maximum(total - turn, 1e-9)
    return np.minimum(v_max, length / left)


def speeds(scenario: Scenario, routes: Sequence[Route | None], stop_fraction: float) -> FloatArray:
    """Every robot's top speed for a CAPT run whose followers drive ``routes`` (one per
    follower, None for one not found), stopping within ``stop_fraction`` of the goal
    tolerance: all arrive together. The leader (row 0) and followers without a route keep
    the wheels' limit."""
    g = scenario.robot
    v_max = g.wheel_radius * g.max_wheel_speed
    rate = 2.0 * g.wheel_radius * g.max_wheel_speed / g.axle_length  # turning in place
    have = [k for k, p in enumerate(routes) if p is not None]
    lengths = [routes[k].length for k in have]  # type: ignore[union-attr]
    turns = [turn_time(routes[k].parts[0].in_place_turn, rate) for k in have]  # type: ignore[union-attr]
    extra = slow_down_extra(stop_fraction * scenario.motion.goal_tolerance)
    out = np.full(len(routes) + 1, v_max)
    out[[k + 1 for k in have]] = synchronised_speeds(lengths, turns, v_max, extra)
    return out
