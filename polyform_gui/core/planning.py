"""Visible-tangent paths (paper Step 3) and their DDA rasters (eqs. 26–36).

A path is: an optional turn in place, an arc on one of the two turn circles touching the
start pose, then the tangent line from that circle to the goal. Both parts are exactly
integrable, so :func:`advance` drives a robot along a path with saturated wheel speeds
and closed-form integration and lands on :meth:`Path.pose_at` to rounding.

Path parameter ``s``: ``0 .. length`` is the distance travelled by the robot centre.
An in-place turn moves no distance, so it is indexed by negative ``s`` in radians,
``s_min = -|in_place_turn| .. 0`` (the rotation still to do is ``-s``). For paths
without an in-place turn ``s_min == 0`` and ``s`` is plain arc length.

Geometric facts worth knowing: the two turn circles touch each other at the start
position, so a goal can never be strictly inside both. The in-place fallback is
therefore reached only with ``turn_radius == 0`` (and in the degenerate case of a
goal within rounding of the start, which gives a zero-length path). A goal close behind
the robot lies inside one circle and is reached by a long loop on the other one; that is
what the paper's visible tangent method prescribes for a robot that must keep moving.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from polyform_gui.core import libm
from polyform_gui.core.geometry import wrap_angle
from polyform_gui.core.kinematics import (
    arc_speed_limit,
    integrate,
    max_speed,
    max_turn_rate,
)

TWO_PI = 2.0 * math.pi

# A sweep this close to a full turn is the rounding image of a zero sweep (a goal dead
# ahead); snapping keeps the robot from looping once around for nothing.
_SWEEP_EPS = 1e-13
# Relative tolerance for "the goal is on the turn circle" (tangent length 0).
_ON_CIRCLE_RTOL = 1e-12
# Goals closer than this to the start are the start itself.
_SAME_POINT = 1e-12
# Slack when deciding that a segment ends within the current time step.
_TIME_EPS = 1e-12

Pose = tuple[float, float, float]
Point = tuple[float, float]


@dataclass(frozen=True)
class Path:
    """An in-place turn (fallback), an arc on a turn circle, then a straight line.

    Parametrised by ``s`` in ``[s_min, length]`` as described in the module docstring.
    Made by `visible_tangent_path` and `candidate_paths`.

    Attributes
    ----------
    start : tuple of float
        The start pose (x, y, theta).
    goal : tuple of float
        The goal (x, y).
    turn_radius : float
        The turn circles' radius.
    direction : int
        +1 for an anticlockwise (left) arc, -1 clockwise (right), 0 for no arc.
    centre : tuple of float or None
        The turn circle's centre, None without an arc.
    arc_angle : float
        The arc's signed swept angle in radians, 0 without an arc.
    tangent_point : tuple of float
        Where the arc ends and the line begins.
    arc_length, line_length : float
        The two parts' lengths.
    in_place_turn : float
        The signed angle turned in place before moving (the fallback), else 0.

    Examples
    --------
    From the origin facing +x to (0, 50) with turn circles of radius 15: a left arc
    of 2.01 rad, then the tangent line, of length sqrt(35**2 - 15**2):

    >>> p = visible_tangent_path((0.0, 0.0, 0.0), (0.0, 50.0), 15.0)
    >>> p.direction, round(p.arc_angle, 4), round(p.line_length, 4)
    (1, 2.0137, 31.6228)
    >>> [round(v, 4) for v in p.tangent_point]
    [13.5526, 21.4286]
    """

    start: Pose
    goal: Point
    turn_radius: float
    direction: int  # +1 anticlockwise (left) arc, -1 clockwise (right), 0 no arc
    centre: Point | None
    arc_angle: float  # signed swept angle of the arc, 0 if none
    tangent_point: Point  # where the arc ends and the line begins
    arc_length: float
    line_length: float
    in_place_turn: float = 0.0  # signed angle turned in place before moving

    @property
    def length(self) -> float:
        """Distance travelled by the robot centre (the in-place turn adds nothing).

        Returns
        -------
        float
            ``arc_length + line_length``.
        """
        return self.arc_length + self.line_length

    @property
    def s_min(self) -> float:
        """First value of the path parameter.

        Returns
        -------
        float
            ``-abs(in_place_turn)`` (radians), 0 without an in-place turn.
        """
        return -abs(self.in_place_turn)

    def heading_at_end(self) -> float:
        """Heading after the turn and the arc, kept along the tangent line.

        Returns
        -------
        float
            Radians, in [-pi, pi).
        """
        return float(wrap_angle(self.start[2] + self.in_place_turn + self.arc_angle))

    def pose_at(self, s: float) -> Pose:
        """Pose at path parameter ``s``.

        Parameters
        ----------
        s : float
            The path parameter, clamped to ``[s_min, length]``.

        Returns
        -------
        tuple of float
            (x, y, theta). At the end it is the goal exactly.

        Examples
        --------
        >>> p = visible_tangent_path((0.0, 0.0, 0.0), (100.0, 0.0), 15.0)
        >>> p.pose_at(40.0), p.pose_at(1e9)
        ((40.0, 0.0, 0.0), (100.0, 0.0, 0.0))
        """
        x0, y0, th0 = self.start
        s = min(max(float(s), self.s_min), self.length)
        if s < 0.0:
            heading = th0 + self.in_place_turn - math.copysign(s, self.in_place_turn)
            return (x0, y0, float(wrap_angle(heading)))
        if s < self.arc_length:
            assert self.centre is not None
            a = self.direction * s / self.turn_radius
            cx, cy = self.centre
            rx, ry = x0 - cx, y0 - cy
            ca, sa = libm.fcos(a), libm.fsin(a)
            return (cx + ca * rx - sa * ry, cy + sa * rx + ca * ry, float(wrap_angle(th0 + a)))
        if s >= self.length:
            return (self.goal[0], self.goal[1], self.heading_at_end())
        # Interpolating between the tangent point and the goal, rather than stepping
        # along the heading, makes the line end on the goal bit for bit.
        u = (s - self.arc_length) / self.line_length
        tx, ty = self.tangent_point
        gx, gy = self.goal
        return (tx + u * (gx - tx), ty + u * (gy - ty), self.heading_at_end())

    def sample(self, ds: float) -> NDArray[np.float64]:
        """Poses every ``ds`` of distance, both ends included.

        With an in-place turn the start pose (heading before the turn) comes first.

        Parameters
        ----------
        ds : float
            The distance between samples, positive.

        Returns
        -------
        numpy.ndarray
            Shape (k, 3): (x, y, theta) rows.

        Raises
        ------
        ValueError
            If ``ds`` is not positive.

        Examples
        --------
        >>> visible_tangent_path((0.0, 0.0, 0.0), (100.0, 0.0), 15.0).sample(40.0).tolist()
        [[0.0, 0.0, 0.0], [40.0, 0.0, 0.0], [80.0, 0.0, 0.0], [100.0, 0.0, 0.0]]
        """
        if not ds > 0.0:
            raise ValueError(f"ds must be positive, got {ds!r}")
        n = math.ceil(self.length / ds - 1e-9) if self.length > 0.0 else 0
        s = np.minimum(np.arange(n + 1) * ds, self.length)
        s[-1] = self.length
        poses = [self.pose_at(float(v)) for v in s]
        if self.in_place_turn != 0.0:
            poses.insert(0, self.pose_at(self.s_min))
        return np.array(poses, dtype=float).reshape(-1, 3)

    def sample_xy(self, ds: float) -> NDArray[np.float64]:
        """``sample(ds)[:, :2]``, the same numbers, without a Python call per point.

        Parameters
        ----------
        ds : float
            The distance between samples, positive.

        Returns
        -------
        numpy.ndarray
            Shape (k, 2).

        Raises
        ------
        ValueError
            If ``ds`` is not positive.
        """
        if not ds > 0.0:
            raise ValueError(f"ds must be positive, got {ds!r}")
        n = math.ceil(self.length / ds - 1e-9) if self.length > 0.0 else 0
        s = np.minimum(np.arange(n + 1) * ds, self.length)
        s[-1] = self.length
        out = np.empty((s.shape[0], 2))
        # as `pose_at`: these s lie in [0, length] already, so its clamp changes none
        on_arc = s < self.arc_length
        at_end = ~on_arc & (s >= self.length)
        on_line = ~on_arc & ~at_end
        if on_arc.any():
            assert self.centre is not None
            cx, cy = self.centre
            rx, ry = self.start[0] - cx, self.start[1] - cy
            arc = []
            for v in s[on_arc].tolist():
                a = self.direction * v / self.turn_radius
                ca, sa = libm.fcos(a), libm.fsin(a)
                arc.append((cx + ca * rx - sa * ry, cy + sa * rx + ca * ry))
            out[on_arc] = arc
        out[at_end] = self.goal
        if on_line.any():
            u = (s[on_line] - self.arc_length) / self.line_length
            tx, ty = self.tangent_point
            gx, gy = self.goal
            out[on_line, 0] = tx + u * (gx - tx)
            out[on_line, 1] = ty + u * (gy - ty)
        if self.in_place_turn != 0.0:
            out = np.vstack((np.array([self.start[:2]], dtype=float), out))
        return out

    def raster(self, step: float = 1.0, c: float = 1.0) -> NDArray[np.float64]:
        """DDA points from start to goal: the arc (eqs. 33–36), then the tangent line
        (eqs. 26–32), every point rounded to a multiple of ``c``.

        Arc points are ``<= step`` apart (angle increment ``<= step / turn_radius``), line
        points ``step`` apart in the larger coordinate; after rounding, ``<= step + c``.
        Consecutive duplicates made by the rounding are dropped.

        Parameters
        ----------
        step : float, optional
            The raster step, positive; 1 by default.
        c : float, optional
            The rounding constant of eqs. 32, 33 and 36 (0: no rounding); 1 by default.

        Returns
        -------
        numpy.ndarray
            Shape (k, 2); the last point is the goal.

        Raises
        ------
        ValueError
            If ``step`` is not positive or ``c`` is negative.

        Examples
        --------
        >>> visible_tangent_path((0.0, 0.0, 0.0), (100.0, 0.0), 15.0).raster(step=25.0).tolist()
        [[0.0, 0.0], [25.0, 0.0], [50.0, 0.0], [75.0, 0.0], [100.0, 0.0]]
        """
        _check_step(step, c)
        pieces: list[NDArray[np.float64]] = []
        if self.arc_length > 0.0:
            assert self.centre is not None
            pieces.append(_arc_points(self.centre, self.start[:2], self.arc_angle, step))
        line = _line_points(self.tangent_point, self.goal, step)
        if pieces:
            line = line[1:]  # the tangent point already closes the arc
        pieces.append(line)
        pts = np.concatenate(pieces, axis=0)
        pts[-1] = self.goal
        pts = _round_to(pts, c)
        # Rounding can land neighbours on the same cell; a repeated waypoint is no step.
        keep = np.ones(len(pts), dtype=bool)
        keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
        return pts[keep]


def _check_step(step: float, c: float) -> None:
    if not step > 0.0:
        raise ValueError(f"step must be positive, got {step!r}")
    if not c >= 0.0:
        raise ValueError(f"rounding constant c must be non-negative, got {c!r}")


def _round_to(points: NDArray[np.float64], c: float) -> NDArray[np.float64]:
    """``Round(x, y, c)`` of eqs. 32, 33, 36: nearest multiple of ``c`` (``c = 0``: none)."""
    if c == 0.0:
        return points
    return np.round(points / c) * c


def _steps(extent: float, step: float) -> int:
    # The slack stops 0.30000000000000004 / 0.1 from becoming 4 steps instead of 3.
    return max(1, math.ceil(extent / step - 1e-9)) if extent > 0.0 else 0


def _line_points(a: ArrayLike, b: ArrayLike, step: float) -> NDArray[np.float64]:
    a_ = np.asarray(a, dtype=float)
    b_ = np.asarray(b, dtype=float)
    # Eqs. 26–27 print dx = x_s - x_t, which walks away from the target; the increment
    # has to point from A to B. Eq. 28 takes max(dx, dy); the magnitudes are meant,
    # counted in raster steps.
    d = b_ - a_
    j = _steps(float(np.max(np.abs(d))), step)
    if j == 0:
        return a_.reshape(1, 2).copy()
    inc = d / j  # eqs. 29–30
    # a + k inc is eq. 31's running sum without its accumulated rounding.
    pts = a_ + np.arange(j + 1)[:, None] * inc
    pts[-1] = b_
    out: NDArray[np.float64] = pts
    return out


def _arc_points(
    centre: ArrayLike, start: ArrayLike, angle: float, step: float
) -> NDArray[np.float64]:
    c_ = np.asarray(centre, dtype=float)
    r = np.asarray(start, dtype=float) - c_
    rho = float(libm.hypot(r[0], r[1]))
    n = _steps(abs(angle) * rho, step)
    if n == 0:
        out: NDArray[np.float64] = (c_ + r).reshape(1, 2)
        return out
    # Eqs. 34–35 as printed, x += (x0 - x) dtheta, pull the point towards the centre
    # instead of round it, and even the textbook DDA step x' = x - (y - y0) dtheta
    # spirals outwards by sqrt(1 + dtheta^2) per step. The radius vector is therefore
    # rotated exactly, by k dtheta with dtheta = angle / n <= step / rho, so every point
    # is on the circle and the last one is the tangent point.
    a = np.arange(n + 1) * (angle / n)
    ca, sa = libm.cos(a), libm.sin(a)
    return np.column_stack((c_[0] + ca * r[0] - sa * r[1], c_[1] + sa * r[0] + ca * r[1]))


def dda_line(a: ArrayLike, b: ArrayLike, step: float = 1.0, c: float = 1.0) -> NDArray[np.float64]:
    """DDA line from ``a`` to ``b`` (eqs. 26–32).

    ``J`` (eq. 28) is the larger coordinate difference in steps; the increments (eqs.
    29–30) point from ``a`` to ``b`` (eqs. 26–27 as printed subtract the wrong way).

    Parameters
    ----------
    a, b : array_like
        The end points (x, y).
    step : float, optional
        The raster step, positive; 1 by default.
    c : float, optional
        The rounding constant (0: no rounding); 1 by default.

    Returns
    -------
    numpy.ndarray
        Shape (J + 1, 2), each point rounded to a multiple of ``c``.

    Raises
    ------
    ValueError
        If ``step`` is not positive or ``c`` is negative.

    Examples
    --------
    >>> dda_line((0.0, 0.0), (5.0, 2.0)).tolist()
    [[0.0, 0.0], [1.0, 0.0], [2.0, 1.0], [3.0, 1.0], [4.0, 2.0], [5.0, 2.0]]
    """
    _check_step(step, c)
    return _round_to(_line_points(a, b, step), c)


def dda_arc(
    centre: ArrayLike, start: ArrayLike, angle: float, step: float = 1.0, c: float = 1.0
) -> NDArray[np.float64]:
    """DDA arc (eqs. 33–36) from ``start`` swept by signed ``angle`` about ``centre``.

    The radius vector is rotated by equal exact steps of at most ``step / radius``, so
    every point is on the circle (eqs. 34–35 as printed pull the point towards the
    centre).

    Parameters
    ----------
    centre, start : array_like
        The circle's centre and the arc's first point (x, y).
    angle : float
        The signed swept angle, radians (positive anticlockwise).
    step : float, optional
        The largest distance between points before rounding; 1 by default.
    c : float, optional
        The rounding constant (0: no rounding); 1 by default.

    Returns
    -------
    numpy.ndarray
        Shape (k, 2), each point rounded to a multiple of ``c``.

    Raises
    ------
    ValueError
        If ``step`` is not positive or ``c`` is negative.

    Examples
    --------
    A quarter of the circle of radius 10, in steps of at most 5:

    >>> import math
    >>> dda_arc((0.0, 0.0), (10.0, 0.0), math.pi / 2, step=5.0).tolist()
    [[10.0, 0.0], [9.0, 4.0], [7.0, 7.0], [4.0, 9.0], [0.0, 10.0]]
    """
    _check_step(step, c)
    return _round_to(_arc_points(centre, start, angle, step), c)


# --------------------------------------------------------------------------- planning


def _as_pose(pose: ArrayLike) -> Pose:
    x, y, th = (float(v) for v in np.asarray(pose, dtype=float).reshape(3))
    if not all(math.isfinite(v) for v in (x, y, th)):
        raise ValueError(f"start pose must be finite, got {pose!r}")
    return (x, y, th)


def _as_point(p: ArrayLike) -> Point:
    x, y = (float(v) for v in np.asarray(p, dtype=float).reshape(2))
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"goal must be finite, got {p!r}")
    return (x, y)


def _check_radius(turn_radius: float) -> float:
    rho = float(turn_radius)
    if not (math.isfinite(rho) and rho >= 0.0):
        raise ValueError(f"turn_radius must be finite and non-negative, got {turn_radius!r}")
    return rho


def _circle_path(start: Pose, goal: Point, rho: float, direction: int) -> Path | None:
    """Arc on the left (+1) or right (-1) turn circle, then the tangent line to the goal."""
    x, y, th = start
    gx, gy = goal
    # Left centre p + rho (-sin, cos), right centre p + rho (sin, -cos).
    cx = x - direction * rho * libm.fsin(th)
    cy = y + direction * rho * libm.fcos(th)
    dx, dy = gx - cx, gy - cy
    dist = math.hypot(dx, dy)
    if dist < rho * (1.0 - _ON_CIRCLE_RTOL):
        return None  # the goal is inside this circle: no tangent reaches it
    ell = math.sqrt(max((dist - rho) * (dist + rho), 0.0))
    # Leaving the circle in the direction of travel, the goal is seen from the centre at
    # the tangent point's angle advanced by atan2(ell, rho) in the turning sense.
    phi_start = th - direction * 0.5 * math.pi
    phi_tangent = libm.fatan2(dy, dx) - direction * libm.fatan2(ell, rho)
    sweep = (direction * (phi_tangent - phi_start)) % TWO_PI
    if sweep > TWO_PI - _SWEEP_EPS:
        sweep = 0.0
    arc_angle = direction * sweep
    # The tangent point is the start rotated about the centre, so it is on the circle and
    # consistent with pose_at() however the angles above rounded.
    rx, ry = x - cx, y - cy
    ca, sa = libm.fcos(arc_angle), libm.fsin(arc_angle)
    tangent = (cx + ca * rx - sa * ry, cy + sa * rx + ca * ry)
    return Path(
        start=start,
        goal=goal,
        turn_radius=rho,
        direction=direction,
        centre=(cx, cy),
        arc_angle=arc_angle,
        tangent_point=tangent,
        arc_length=rho * sweep,
        line_length=math.hypot(gx - tangent[0], gy - tangent[1]),
    )


def _turn_then_line(start: Pose, goal: Point, rho: float) -> Path:
    """Fallback: turn in place to face the goal, then go straight (zero-length if there)."""
    x, y, th = start
    gx, gy = goal
    dist = math.hypot(gx - x, gy - y)
    turn = 0.0 if dist <= _SAME_POINT else float(wrap_angle(libm.fatan2(gy - y, gx - x) - th))
    return Path(
        start=start,
        goal=goal,
        turn_radius=rho,
        direction=0,
        centre=None,
        arc_angle=0.0,
        tangent_point=(x, y),
        arc_length=0.0,
        line_length=dist if dist > _SAME_POINT else 0.0,
        in_place_turn=turn,
    )


def candidate_paths(start_pose: ArrayLike, goal_xy: ArrayLike, turn_radius: float) -> list[Path]:
    """The feasible visible-tangent candidates, left first, then right (Step 3, Fig. 6).

    When neither circle can reach the goal (``turn_radius == 0``, or the goal is the
    start) the list holds the single in-place fallback path instead, so it is never empty.

    Parameters
    ----------
    start_pose : array_like
        (x, y, theta), finite.
    goal_xy : array_like
        (x, y), finite.
    turn_radius : float
        The turn circles' radius, finite and non-negative.

    Returns
    -------
    list of Path
        One or two paths.

    Raises
    ------
    ValueError
        If a pose, the goal or the radius is not finite (or the radius negative).

    Examples
    --------
    >>> [p.direction for p in candidate_paths((0.0, 0.0, 0.0), (0.0, 50.0), 15.0)]
    [1, -1]
    """
    start = _as_pose(start_pose)
    goal = _as_point(goal_xy)
    rho = _check_radius(turn_radius)
    if rho == 0.0 or math.hypot(goal[0] - start[0], goal[1] - start[1]) <= _SAME_POINT:
        return [_turn_then_line(start, goal, rho)]
    paths = [p for d in (1, -1) if (p := _circle_path(start, goal, rho, d)) is not None]
    return paths or [_turn_then_line(start, goal, rho)]


def visible_tangent_path(start_pose: ArrayLike, goal_xy: ArrayLike, turn_radius: float) -> Path:
    """The shorter of the two visible-tangent candidates (Step 3); ties go left.

    A chosen path with no arc (goal dead ahead) is reported with ``direction = 0``; with
    ``turn_radius = 0`` the path turns in place, then drives straight.

    Parameters
    ----------
    start_pose : array_like
        (x, y, theta), finite.
    goal_xy : array_like
        (x, y), finite.
    turn_radius : float
        The turn circles' radius, finite and non-negative.

    Returns
    -------
    Path
        The shorter candidate.

    Raises
    ------
    ValueError
        If a pose, the goal or the radius is not finite (or the radius negative).

    Examples
    --------
    A goal dead ahead needs no arc; with no turn circle, the robot turns in place:

    >>> p = visible_tangent_path((0.0, 0.0, 0.0), (100.0, 0.0), 15.0)
    >>> p.direction, p.arc_length, p.line_length
    (0, 0.0, 100.0)
    >>> q = visible_tangent_path((0.0, 0.0, 0.0), (0.0, 10.0), 0.0)
    >>> round(q.in_place_turn, 6), q.line_length
    (1.570796, 10.0)
    """
    paths = candidate_paths(start_pose, goal_xy, turn_radius)
    best = paths[0]
    for p in paths[1:]:
        # Rounding must not flip a tie (goal straight ahead) to the right.
        if p.length < best.length - 1e-12 * max(1.0, best.length):
            best = p
    if best.direction != 0 and best.arc_angle == 0.0:
        best = dataclasses.replace(best, direction=0, centre=None)
    return best


# --------------------------------------------------------------------------- tracking


def command_along(
    path: Path,
    s: float,
    v_max: float,
    wheel_radius: float,
    axle_length: float,
    max_wheel_speed: float,
) -> tuple[float, float]:
    """Fastest ``(v, w)`` allowed at parameter ``s`` within the wheel limit (eqs. 7–8).

    In-place turn: ``v = 0``, ``abs(w) = 2 R w_max / L``. Arc: ``w = direction v / rho``
    with ``v`` capped by :func:`~polyform_gui.core.kinematics.arc_speed_limit`. Line:
    ``w = 0``, ``v <= R w_max``. At the end of the path: ``(0, 0)``.

    Parameters
    ----------
    path : Path
        The path followed.
    s : float
        The path parameter.
    v_max : float
        The speed limit of the robot centre.
    wheel_radius : float
        R of eqs. 4-8.
    axle_length : float
        L of eqs. 4-8.
    max_wheel_speed : float
        The wheels' limit, in rad/s.

    Returns
    -------
    v, w : float
        The linear and angular speed.

    Examples
    --------
    On an arc of radius 15 (R = 3, L = 16, 10 rad/s) the outer wheel limits the speed
    to ``30 / (1 + 16 / 30)``:

    >>> p = visible_tangent_path((0.0, 0.0, 0.0), (0.0, 50.0), 15.0)
    >>> [round(x, 4) for x in command_along(p, 1.0, 30.0, 3.0, 16.0, 10.0)]
    [19.5652, 1.3043]
    """
    if s < 0.0 and s >= path.s_min and path.in_place_turn != 0.0:
        rate = max_turn_rate(wheel_radius, axle_length, max_wheel_speed)
        return 0.0, math.copysign(rate, path.in_place_turn)
    if 0.0 <= s < path.arc_length:
        v = min(
            v_max, arc_speed_limit(path.turn_radius, wheel_radius, axle_length, max_wheel_speed)
        )
        return v, path.direction * v / path.turn_radius
    if path.arc_length <= s < path.length:
        return min(v_max, max_speed(wheel_radius, max_wheel_speed)), 0.0
    return 0.0, 0.0


def _segments(path: Path) -> list[float]:
    """Parameter values where the command changes: turn end, arc end, line end."""
    return [0.0, path.arc_length, path.length]


def advance(
    path: Path,
    s: float,
    dt: float,
    v_max: float,
    wheel_radius: float,
    axle_length: float,
    max_wheel_speed: float,
) -> tuple[float, Pose, float, float]:
    """Move along ``path`` for ``dt`` seconds at the fastest allowed speed.

    The pose comes from exact integration
    (:func:`~polyform_gui.core.kinematics.integrate`) of the commands of
    :func:`command_along`; a step that crosses from the turn to the arc or from the arc
    to the line is split at the junction.

    Parameters
    ----------
    path : Path
        The path followed.
    s : float
        The path parameter at the start of the step.
    dt : float
        Seconds, non-negative.
    v_max : float
        The speed limit of the robot centre.
    wheel_radius : float
        R of eqs. 4-8.
    axle_length : float
        L of eqs. 4-8.
    max_wheel_speed : float
        The wheels' limit, in rad/s.

    Returns
    -------
    new_s : float
        The path parameter at the end of the step.
    pose : tuple of float
        (x, y, theta) at the end of the step.
    v, w : float
        The command in force at the end of the step, ``(0, 0)`` once the goal is
        reached.

    Raises
    ------
    ValueError
        If ``dt`` is negative.

    Examples
    --------
    >>> p = visible_tangent_path((0.0, 0.0, 0.0), (100.0, 0.0), 15.0)
    >>> advance(p, 0.0, 1.0, 30.0, 3.0, 16.0, 10.0)
    (30.0, (30.0, 0.0, 0.0), 30.0, 0.0)
    """
    if dt < 0.0:
        raise ValueError(f"dt must be non-negative, got {dt!r}")
    s = min(max(float(s), path.s_min), path.length)
    pose = path.pose_at(s)
    left = float(dt)
    v = w = 0.0
    while left > 0.0 and s < path.length:
        v, w = command_along(path, s, v_max, wheel_radius, axle_length, max_wheel_speed)
        rate = abs(w) if s < 0.0 else v
        if rate <= 0.0:
            break
        end = next(b for b in _segments(path) if b > s)
        need = (end - s) / rate
        if need <= left + _TIME_EPS:
            # Land on the junction from the path itself, so rounding from integration
            # never carries over from one part to the next.
            s, pose, left = end, path.pose_at(end), left - need
        else:
            s, pose, left = s + rate * left, integrate(pose, v, w, left), 0.0
    if s >= path.length:
        return path.length, path.pose_at(path.length), 0.0, 0.0
    v, w = command_along(path, s, v_max, wheel_radius, axle_length, max_wheel_speed)
    return s, pose, v, w


def time_to_traverse(
    path: Path,
    v_max: float,
    wheel_radius: float,
    axle_length: float,
    max_wheel_speed: float,
    s: float | None = None,
) -> float:
    """Exact time :func:`advance` needs from ``s`` to the goal.

    Parameters
    ----------
    path : Path
        The path followed.
    v_max : float
        The speed limit of the robot centre.
    wheel_radius : float
        R of eqs. 4-8.
    axle_length : float
        L of eqs. 4-8.
    max_wheel_speed : float
        The wheels' limit, in rad/s.
    s : float, optional
        Where to start; ``path.s_min`` by default.

    Returns
    -------
    float
        Seconds; inf if some remaining part cannot be travelled (zero speed limit).

    Examples
    --------
    A quarter turn in place at ``2 R w_max / L`` = 3.75 rad/s, then 10 units at 30:

    >>> p = visible_tangent_path((0.0, 0.0, 0.0), (0.0, 10.0), 0.0)
    >>> round(time_to_traverse(p, 30.0, 3.0, 16.0, 10.0), 6)
    0.752212
    """
    s = path.s_min if s is None else min(max(float(s), path.s_min), path.length)
    total = 0.0
    while s < path.length:
        v, w = command_along(path, s, v_max, wheel_radius, axle_length, max_wheel_speed)
        rate = abs(w) if s < 0.0 else v
        if rate <= 0.0:
            return math.inf
        end = next(b for b in _segments(path) if b > s)
        total += (end - s) / rate
        s = end
    return total
