"""Steering every follower along its planned path from the leader's estimate.

Each follower's route (visible-tangent paths, Step 3) is sampled into a polyline every
`SAMPLE` units; all polylines sit in one padded array, so one tick of guidance is a few
numpy calls over all followers:

* progress: the nearest polyline point to the estimate within a window ahead of the last
  one (progress never goes back), and the cross-track error to it;
* pure pursuit: the point ``lookahead`` further along the polyline (the goal itself near
  the end), turned into a curvature ``kappa = 2 y / l**2`` in the robot's frame, with
  ``v`` the top speed slowed near the goal; a target more than `TURN_IN_PLACE` off the
  heading is faced first by turning in place;
* wheel limits: ``(v, w)`` scaled down together so both wheels stay within
  ``max_wheel_speed`` (`kinematics.saturate`, vectorised), which keeps the curvature.

Arrival and re-planning are decided by the caller (`simulation`) from what this module
returns: the distance from the estimate to the goal and the cross-track error.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from . import _guidance, libm
from .geometry import wrap_angle
from .routing import Route

FloatArray = NDArray[np.float64]

# Polyline spacing (arena units).
SAMPLE = 1.0
#: The rounding constant c of eqs. 32, 33 and 36 for ``motion.path = "raster"``: whole
#: units (the paper's pixels), as the window draws the raster.
RASTER_C = 1.0
#: How many raster points each side of a point tell its direction (`set_line`): over 8
#: points a staircase's rounding turns the chord by under 8 degrees.
RASTER_SPAN = 8
# How many samples ahead of the last progress point the nearest point is looked for.
_WINDOW = 24
# A target further off the heading than this is faced first, turning in place until it
# is within ALIGNED of the heading.
TURN_IN_PLACE = math.radians(35.0)
ALIGNED = math.radians(3.0)
# Where a path turns by more than this between two samples there is a corner (a route's
# waypoint): the lookahead stops there, so the robot drives up to it and turns, instead
# of cutting it.
CORNER = math.radians(20.0)
# Within this distance of the goal the speed falls linearly to a creep.
_SLOW_DOWN = 10.0
_CREEP = 0.15


@dataclass
class Polylines:
    """Every follower's path as points ``xy[j, :count[j]]`` with arc lengths ``s``."""

    xy: FloatArray  # (n, K, 2), padded with the last point
    s: FloatArray  # (n, K), padded with the total length
    count: NDArray[np.int64]  # (n,)
    progress: NDArray[np.int64]  # (n,) index of the last progress point
    corner: NDArray[np.int64]  # (n, K) index of the first corner at or after each point
    spinning: NDArray[np.bool_] | None = None  # (n,) turning in place towards the target

    def __post_init__(self) -> None:
        """No follower spinning on the spot unless told."""
        if self.spinning is None:
            self.spinning = np.zeros(self.count.shape[0], dtype=bool)

    @property
    def length(self) -> FloatArray:
        """Each follower's whole path length (its last raster point's arc length)."""
        return self.s[np.arange(self.s.shape[0]), np.maximum(self.count - 1, 0)]

    def remaining(self) -> FloatArray:
        """Path length left beyond each follower's progress point."""
        rows = np.arange(self.s.shape[0])
        return self.length - self.s[rows, self.progress]


def polyline(route: Route | None, raster: bool = False) -> FloatArray:
    """A route's points every `SAMPLE` units, start and goal included, (k, 2).

    ``raster`` (``motion.path = "raster"``): the route's DDA raster instead (eqs. 26-36,
    `planning.Path.raster` with step `SAMPLE` and rounding constant `RASTER_C`, the
    points the window draws): the follower steers through the rounded points, not along
    the arcs and lines they were drawn from."""
    if route is None:
        return np.zeros((0, 2))
    if raster:
        return np.asarray(route.raster(SAMPLE, RASTER_C), dtype=float)
    pts = [part.sample_xy(SAMPLE) for part in route.parts]
    xy = np.concatenate(pts)
    step = libm.hypot(*np.diff(xy, axis=0).T)
    keep = np.concatenate(([True], step > 1e-9))  # in-place turns repeat a point
    return xy[keep]


def make_polylines(lines: Sequence[FloatArray], n: int, span: int = 1) -> Polylines:
    """Pad ``lines`` (one per follower, possibly empty) into one `Polylines` (``span``:
    `set_line`'s)."""
    K = max([len(p) for p in lines] + [1])
    xy = np.zeros((n, K, 2))
    s = np.zeros((n, K))
    count = np.zeros(n, dtype=np.int64)
    corner = np.zeros((n, K), dtype=np.int64)
    for j, p in enumerate(lines):
        set_line(xy, s, count, corner, j, p, span)
    return Polylines(xy, s, count, np.zeros(n, dtype=np.int64), corner)


def set_line(
    xy: FloatArray,
    s: FloatArray,
    count: NDArray[np.int64],
    corner: NDArray[np.int64],
    j: int,
    p: FloatArray,
    span: int = 1,
) -> None:
    """Write follower j's polyline ``p`` into the padded arrays.

    ``span``: a corner is where the direction from the point ``span`` points back to
    this one and the direction from this one to the point ``span`` points on differ by
    more than `CORNER` (with ``span`` > 1, only the sharpest point of each such run,
    and none within ``span`` points of either end):
    1 for sampled arcs and lines, `RASTER_SPAN` for a raster, whose rounded points turn
    by up to 45 degrees at every step of a staircase without the path turning."""
    k = len(p)
    count[j] = k
    K = xy.shape[1]
    if k == 0:
        corner[j] = 0
        return
    xy[j, :k] = p
    xy[j, k:] = p[-1]
    seg = np.diff(p, axis=0)
    acc = np.concatenate(([0.0], np.cumsum(libm.hypot(seg[:, 0], seg[:, 1]))))
    s[j, :k] = acc
    s[j, k:] = acc[-1]
    # a corner: a point where the direction turns by more than CORNER (a waypoint)
    is_corner = np.zeros(K, dtype=bool)
    if span == 1:
        heading = libm.arctan2(seg[:, 1], seg[:, 0])
        turn = np.abs(wrap_angle(np.diff(heading))) if k > 2 else np.zeros(0)
        is_corner[1 : k - 1] = turn > CORNER
    elif k > 2:
        is_corner[1 : k - 1] = _chord_corners(p, span)
    is_corner[k - 1 :] = True
    idx = np.where(is_corner, np.arange(K), K - 1)
    corner[j] = np.minimum.accumulate(idx[::-1])[::-1]


def _chord_corners(p: FloatArray, span: int) -> NDArray[np.bool_]:
    """Points 1 .. k-2 of ``p`` where the chords ``span`` points back and on turn by more
    than `CORNER`, the sharpest of each run of such points only, and none within
    ``span`` points of either end."""
    k = len(p)
    i = np.arange(1, k - 1)
    back = p[i] - p[np.maximum(i - span, 0)]
    on = p[np.minimum(i + span, k - 1)] - p[i]
    turn = np.abs(
        wrap_angle(libm.arctan2(on[:, 1], on[:, 0]) - libm.arctan2(back[:, 1], back[:, 0]))
    )
    # within span of either end a chord is one rounded step or a few: no direction
    over = (turn > CORNER) & (i >= span) & (i <= k - 1 - span)
    left = np.concatenate(([-1.0], turn[:-1]))
    right = np.concatenate((turn[1:], [-1.0]))
    return over & (turn >= left) & (turn > right)


def replace_line(lines: Polylines, j: int, p: FloatArray, span: int = 1) -> Polylines:
    """``lines`` with follower j's path replaced by ``p`` (grows the padding if needed)."""
    xy, s, count, corner = lines.xy, lines.s, lines.count, lines.corner
    if len(p) > xy.shape[1]:
        extra = len(p) - xy.shape[1]
        K = xy.shape[1]
        xy = np.concatenate((xy, np.repeat(xy[:, -1:], extra, axis=1)), axis=1)
        s = np.concatenate((s, np.repeat(s[:, -1:], extra, axis=1)), axis=1)
        last = np.minimum(corner[:, -1:], K - 1)
        corner = np.concatenate((corner, np.repeat(last, extra, axis=1)), axis=1)
        corner = np.where(corner == K - 1, len(p) - 1, corner)
    set_line(xy, s, count, corner, j, p, span)
    progress = lines.progress.copy()
    progress[j] = 0
    return Polylines(xy, s, count, progress, corner, lines.spinning)


@dataclass(frozen=True)
class Steering:
    """One tick's guidance for the followers asked about."""

    v: FloatArray
    w: FloatArray
    cross_track: FloatArray
    to_goal: FloatArray


def steer(
    lines: Polylines,
    rows: NDArray[np.int64],
    pose: FloatArray,
    goal: FloatArray,
    lookahead: float,
    v_max: float | FloatArray,
    wheel_radius: float,
    axle: float,
    max_wheel_speed: float,
) -> Steering:
    """Pure pursuit for the followers ``rows`` (indices into ``lines``) at estimated poses
    ``pose`` (len(rows), 3) towards their goals ``goal`` (len(rows), 2), at most at
    ``v_max`` (one for all, or one per row). Advances their progress points in place
    (compiled: `_guidance.steer`)."""
    assert lines.spinning is not None
    m = rows.shape[0]
    vm = np.asarray(v_max, dtype=np.float64)
    # one writable contiguous array either way, so the kernel has one signature
    vm = np.full(m, float(vm)) if vm.ndim == 0 else np.array(np.broadcast_to(vm, (m,)))
    v, w, cross, to_goal = _guidance.steer(
        lines.xy,
        lines.s,
        lines.count,
        lines.corner,
        lines.progress,
        lines.spinning,
        np.ascontiguousarray(rows, dtype=np.int64),
        np.ascontiguousarray(pose, dtype=np.float64),
        np.ascontiguousarray(goal, dtype=np.float64),
        float(lookahead),
        np.ascontiguousarray(vm),
        float(wheel_radius),
        float(axle),
        float(max_wheel_speed),
        _WINDOW,
        int(math.ceil(lookahead / SAMPLE)) + 2,
        _SLOW_DOWN,
        _CREEP,
        ALIGNED,
        TURN_IN_PLACE,
    )
    return Steering(v, w, cross, to_goal)


def saturate(
    v: FloatArray, w: FloatArray, wheel_radius: float, axle: float, max_wheel_speed: float
) -> tuple[FloatArray, FloatArray]:
    """`kinematics.saturate` over arrays: scale each (v, w) so both wheels are within
    ``max_wheel_speed``, keeping the curvature."""
    half = 0.5 * w * axle
    peak = np.maximum(np.abs(v + half), np.abs(v - half)) / wheel_radius
    k = np.where(peak > max_wheel_speed, max_wheel_speed / np.maximum(peak, 1e-300), 1.0)
    return v * k, w * k


def wheel_distances(
    v: FloatArray, w: FloatArray, axle: float, dt: float
) -> tuple[FloatArray, FloatArray]:
    """The distances the right and left wheels' rims travel in ``dt`` (eqs. 7-8)."""
    half = 0.5 * w * axle
    return (v + half) * dt, (v - half) * dt
