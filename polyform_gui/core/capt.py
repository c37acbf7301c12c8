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

from . import guidance, libm
from .routing import Route
from .scenario import Scenario

FloatArray = NDArray[np.float64]

#: The separation CAPT's guarantee needs between every two starts and every two goals,
#: in robot radii.
SEPARATION_RADII = 2.0 * math.sqrt(2.0)


@dataclass(frozen=True)
class Condition:
    """Whether CAPT's collision-free condition holds for these starts and goals.

    Attributes
    ----------
    holds : bool
        True when both gaps are larger than ``need``.
    start_gap : float
        The smallest distance between two starts (inf for one robot).
    goal_gap : float
        The smallest distance between two goals (inf for one robot).
    need : float
        ``2 sqrt(2) r``: both gaps must be larger.
    """

    holds: bool
    start_gap: float  # the smallest distance between two starts (inf for one robot)
    goal_gap: float  # the smallest distance between two goals
    need: float  # 2 sqrt(2) r: both gaps must be larger

    def detail(self) -> str:
        """One line for the run's ``capt`` event.

        Returns
        -------
        str
            Whether the condition holds, both gaps and the separation needed.

        Examples
        --------
        >>> line = condition([[0, 0], [100, 0]], [[50, 50], [50, -50]], 10.0).detail()
        >>> line.startswith("condition holds: starts 100.00 and goals 100.00 apart at least")
        True
        >>> line.endswith("need more than 28.28 (2 sqrt 2 r)")
        True
        """
        word = "holds" if self.holds else "fails"
        return (
            f"condition {word}: starts {self.start_gap:.2f} and goals {self.goal_gap:.2f} "
            f"apart at least, need more than {self.need:.2f} (2 sqrt 2 r)"
        )


def _min_gap(xy: FloatArray) -> float:
    if len(xy) < 2:
        return math.inf
    rel = xy[:, None, :] - xy[None, :, :]
    d = libm.hypot(rel[..., 0], rel[..., 1])
    d[np.tril_indices(len(xy))] = np.inf
    return float(d.min())


def condition(starts: ArrayLike, goals: ArrayLike, radius: float) -> Condition:
    """CAPT's collision-free condition (its Theorem) for discs of ``radius``.

    Every two starts and every two goals must be more than ``2 sqrt(2) radius`` apart;
    then robots driven along straight lines that start and arrive together never come
    closer than ``2 radius``.

    Parameters
    ----------
    starts, goals : array_like
        The robots' start positions and their goals, each of shape (n, 2).
    radius : float
        Every robot's radius.

    Returns
    -------
    Condition
        Whether it holds, with the smallest gaps and the separation needed.

    Examples
    --------
    >>> c = condition([[0, 0], [100, 0]], [[50, 50], [50, -50]], 10.0)
    >>> c.holds, c.start_gap, round(c.need, 2)
    (True, 100.0, 28.28)
    >>> condition([[0, 0], [20, 0]], [[50, 50], [50, -50]], 10.0).holds
    False
    """
    s = np.asarray(starts, dtype=float).reshape(-1, 2)
    g = np.asarray(goals, dtype=float).reshape(-1, 2)
    need = SEPARATION_RADII * radius
    sg, gg = _min_gap(s), _min_gap(g)
    return Condition(bool(sg > need and gg > need), sg, gg, need)


def turn_time(angle: float, turn_rate: float) -> float:
    """How long the guidance turns in place to face a target ``angle`` off the heading.

    Nothing within `guidance.TURN_IN_PLACE`; else full rate down to half a radian, then a
    rate proportional to the angle left, until within `guidance.ALIGNED`.

    Parameters
    ----------
    angle : float
        The angle to turn through, in radians (either sign).
    turn_rate : float
        The full turning rate in place, in rad/s (``2 R w_max / L``).

    Returns
    -------
    float
        Seconds.

    Examples
    --------
    A turn of 1.5 rad at 3.75 rad/s: 1 rad at full rate, then the exponential approach
    from 0.5 rad down to `guidance.ALIGNED` (3 degrees) at half the rate's time constant:

    >>> round(turn_time(1.5, 3.75), 4)
    0.5675
    >>> turn_time(0.01, 3.75)
    0.0
    """
    a = abs(angle)
    if a <= guidance.TURN_IN_PLACE or turn_rate <= 0:
        return 0.0
    fast = max(a - 0.5, 0.0) / turn_rate
    slow = libm.flog(min(a, 0.5) / guidance.ALIGNED) / (2.0 * turn_rate)
    return fast + max(slow, 0.0)


def slow_down_extra(stop: float) -> float:
    """The extra distance, at top speed, that slowing down near the goal costs.

    Within `guidance._SLOW_DOWN` of the goal the guidance's speed falls linearly with the
    distance left, down to a creep; this is the time spent in that zone times the top
    speed, less the distance covered there, for a follower that stops ``stop`` from the
    goal.

    Parameters
    ----------
    stop : float
        Where the follower stops, as a distance from the goal (clipped to the zone).

    Returns
    -------
    float
        The extra distance, in arena units (0 when it stops outside the zone).

    Examples
    --------
    >>> round(slow_down_extra(0.5), 4)
    16.1379
    >>> slow_down_extra(100.0)
    0.0
    """
    zone, creep = guidance._SLOW_DOWN, guidance._CREEP
    knee = creep * zone
    stop = min(max(stop, 0.0), zone)
    slowed = zone * libm.flog(zone / max(knee, stop))  # where v = v_top * d / zone
    if stop < knee:
        slowed += (knee - stop) / creep  # where v = v_top * creep
    return slowed - (zone - stop)


def synchronised_speeds(
    lengths: ArrayLike, turns: ArrayLike, v_max: float, extra: float
) -> FloatArray:
    """Top speeds that make every follower arrive at once.

    Follower i takes ``turns[i] + (lengths[i] + extra) / v_i``: its turn in place, then its
    line at speed ``v_i``, the slowing down near the goal worth ``extra`` more distance.
    The follower that takes longest drives at ``v_max``; the others are slowed to match.

    Parameters
    ----------
    lengths : array_like
        Each follower's route length, shape (n,).
    turns : array_like
        Each follower's time turning in place, in seconds, shape (n,).
    v_max : float
        The top speed, ``R w_max``.
    extra : float
        The distance the slowing down near the goal adds (`slow_down_extra`).

    Returns
    -------
    numpy.ndarray
        Shape (n,): each follower's top speed, at most ``v_max``.

    Examples
    --------
    Routes of 100 and 50 units at a top speed of 30: the short one drives at half
    speed. When the long one first turns for 1 s, the short one has 4.33 s for its 50:

    >>> synchronised_speeds([100, 50], [0, 0], 30.0, 0.0).tolist()
    [30.0, 15.0]
    >>> synchronised_speeds([100, 50], [1.0, 0], 30.0, 0.0).round(4).tolist()
    [30.0, 11.5385]
    """
    length = np.asarray(lengths, dtype=float) + extra
    turn = np.asarray(turns, dtype=float)
    if length.size == 0:
        return np.zeros(0)
    total = float(np.max(turn + length / v_max))
    left = np.maximum(total - turn, 1e-9)
    out: FloatArray = np.minimum(v_max, length / left)
    return out


def speeds(scenario: Scenario, routes: Sequence[Route | None], stop_fraction: float) -> FloatArray:
    """Every robot's top speed for a CAPT run, so that all followers arrive together.

    Parameters
    ----------
    scenario : Scenario
        Gives the robots' geometry (wheel radius, wheel limit, axle) and the goal
        tolerance.
    routes : sequence of Route or None
        One per follower, None for a follower not found.
    stop_fraction : float
        Followers stop within this fraction of the goal tolerance.

    Returns
    -------
    numpy.ndarray
        Shape (n + 1,): row 0 the leader's, then one per follower. The leader and the
        followers without a route keep the wheels' limit ``R w_max``.
    """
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
