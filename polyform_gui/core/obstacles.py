"""Obstacles: the shapes a scenario may hold, their geometry, and random fields of them.

Three shapes, each a frozen dataclass whose ``type`` names it in the file:

* ``{"type": "circle", "x": ..., "y": ..., "r": ...}``: a disc;
* ``{"type": "polygon", "points": [[x, y], ...]}``: a simple polygon (at least three
  points, no two edges crossing or touching except neighbours at their shared point),
  solid inside;
* ``{"type": "segment", "a": [x, y], "b": [x, y]}``: a thin wall.

The LIDAR sees circles and every edge (`lidar.true_ranges`); the planner goes round them
inflated by the robot's radius plus a margin (`routing`); the simulation counts a contact
whenever a robot's disc overlaps one (`clearance`).

Random fields for sweeps (`random_obstacles`): each obstacle is a circle with probability
`CIRCLE_SHARE` (radius uniform in `CIRCLE_RADIUS`), otherwise a segment or a polygon with
equal chances (a segment of length uniform in `SEGMENT_LENGTH`, a regular polygon of 3 to 5
vertices, circumradius uniform in `POLYGON_RADIUS`, both at a uniform angle). Each is
centred uniformly in a region and redrawn until it keeps a gap from the walls, every
robot's disc, every formation vertex's disc and every obstacle already placed
(`scenario.with_random_obstacles` says which region and gap).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import libm
from .errors import ScenarioError

FloatArray = NDArray[np.float64]

#: Obstacles per scenario, and vertices per polygon (each bounds the LIDAR's work per beam).
MAX_OBSTACLES = 500
MAX_POLYGON_POINTS = 100

# ---- random fields
CIRCLE_SHARE = 0.7
CIRCLE_RADIUS = (8.0, 25.0)
SEGMENT_LENGTH = (20.0, 60.0)
POLYGON_RADIUS = (10.0, 25.0)
POLYGON_SIDES = (3, 5)
#: Draws per obstacle before a random field gives up.
MAX_DRAWS = 2000


@dataclass(frozen=True)
class CircleObstacle:
    """A disc of radius ``r`` centred at (x, y).

    Attributes
    ----------
    type : str
        ``"circle"``.
    x, y : float
        The centre, in arena units.
    r : float
        The radius, positive.
    """

    type: str = field(default="circle", init=False)
    x: float
    y: float
    r: float


@dataclass(frozen=True)
class PolygonObstacle:
    """A simple polygon, solid inside: its vertices in order (either way round).

    Attributes
    ----------
    type : str
        ``"polygon"``.
    points : tuple of (x, y)
        Its vertices in order (either way round), at least 3, edges not crossing.
    """

    type: str = field(default="polygon", init=False)
    points: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class SegmentObstacle:
    """A thin wall from ``a`` to ``b``.

    Attributes
    ----------
    type : str
        ``"segment"``.
    a, b : tuple of float
        The two ends (x, y).
    """

    type: str = field(default="segment", init=False)
    a: tuple[float, float]
    b: tuple[float, float]


Obstacle = CircleObstacle | PolygonObstacle | SegmentObstacle
#: The shapes by their ``type`` name, in file order.
TYPES: dict[str, type] = {
    "circle": CircleObstacle,
    "polygon": PolygonObstacle,
    "segment": SegmentObstacle,
}


# --------------------------------------------------------------------------- geometry


def edges(obstacle: Obstacle) -> FloatArray:
    """The straight edges of ``obstacle``.

    Parameters
    ----------
    obstacle : CircleObstacle, PolygonObstacle or SegmentObstacle
        The obstacle.

    Returns
    -------
    numpy.ndarray
        Shape (m, 4): rows ``ax, ay, bx, by``; a polygon's m edges in order, a segment's
        one, none for a circle.

    Examples
    --------
    >>> square = PolygonObstacle(((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)))
    >>> edges(square)[:2].tolist()
    [[0.0, 0.0, 10.0, 0.0], [10.0, 0.0, 10.0, 10.0]]
    """
    if isinstance(obstacle, SegmentObstacle):
        return np.array([[*obstacle.a, *obstacle.b]], dtype=float)
    if isinstance(obstacle, PolygonObstacle):
        p = np.array(obstacle.points, dtype=float)
        return np.hstack((p, np.roll(p, -1, axis=0)))
    return np.zeros((0, 4))


def point_segment_distance(xy: ArrayLike, seg: ArrayLike) -> FloatArray:
    """Distances from points to segments.

    Parameters
    ----------
    xy : array_like
        Shape (n, 2).
    seg : array_like
        Shape (m, 4): rows ``ax, ay, bx, by``.

    Returns
    -------
    numpy.ndarray
        Shape (n, m).

    Examples
    --------
    >>> point_segment_distance([[0.0, 5.0], [15.0, 0.0]], [[0.0, 0.0, 10.0, 0.0]]).tolist()
    [[5.0], [5.0]]
    """
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    s = np.asarray(seg, dtype=float).reshape(-1, 4)
    a, ab = s[:, :2], s[:, 2:] - s[:, :2]
    l2 = np.maximum((ab * ab).sum(axis=1), 1e-300)
    ap = p[:, None, :] - a[None, :, :]
    t = np.clip((ap * ab[None]).sum(axis=2) / l2[None], 0.0, 1.0)
    d = ap - t[..., None] * ab[None]
    out: FloatArray = libm.hypot(d[..., 0], d[..., 1])
    return out


def inside_polygon(xy: ArrayLike, points: ArrayLike) -> NDArray[np.bool_]:
    """Whether each point is inside the polygon (the even-odd rule).

    Parameters
    ----------
    xy : array_like
        Shape (n, 2).
    points : array_like
        The polygon's vertices in order, shape (k, 2).

    Returns
    -------
    numpy.ndarray
        Shape (n,), bool. A point on an edge may count either way.

    Examples
    --------
    >>> square = PolygonObstacle(((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)))
    >>> inside_polygon([[5.0, 5.0], [15.0, 5.0]], square.points).tolist()
    [True, False]
    """
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    v = np.asarray(points, dtype=float).reshape(-1, 2)
    a, b = v, np.roll(v, -1, axis=0)
    x, y = p[:, None, 0], p[:, None, 1]
    straddle = (a[None, :, 1] > y) != (b[None, :, 1] > y)
    dy = np.where(straddle, b[None, :, 1] - a[None, :, 1], 1.0)
    cross_x = a[None, :, 0] + (y - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / dy
    return np.asarray((straddle & (x < cross_x)).sum(axis=1) % 2 == 1)


@dataclass(frozen=True)
class ObstacleField:
    """Every obstacle of a scenario as arrays, for vectorised distance tests.

    Attributes
    ----------
    circles : numpy.ndarray
        Shape (k, 3): rows x, y, r.
    segments : numpy.ndarray
        Shape (m, 4): every polygon edge and every segment, rows ``ax, ay, bx, by``.
    polygons : tuple of numpy.ndarray
        Each polygon's vertices.
    source : tuple of obstacles
        The obstacles, in the scenario's order.

    Examples
    --------
    >>> square = PolygonObstacle(((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)))
    >>> field = ObstacleField.of([CircleObstacle(50.0, 50.0, 10.0), square])
    >>> len(field), field.circles.tolist(), field.segments.shape
    (5, [[50.0, 50.0, 10.0]], (4, 4))
    """

    circles: FloatArray
    segments: FloatArray
    polygons: tuple[FloatArray, ...]
    source: tuple[Obstacle, ...] = ()

    @classmethod
    def of(cls, obstacles: Sequence[Obstacle]) -> ObstacleField:
        """The arrays of a scenario's obstacles.

        Parameters
        ----------
        obstacles : sequence of obstacles
            Circles, polygons and segments, in any mix.

        Returns
        -------
        ObstacleField
        """
        circles = [(o.x, o.y, o.r) for o in obstacles if isinstance(o, CircleObstacle)]
        segs = [edges(o) for o in obstacles if not isinstance(o, CircleObstacle)]
        polys = tuple(
            np.array(o.points, dtype=float) for o in obstacles if isinstance(o, PolygonObstacle)
        )
        return cls(
            np.array(circles, dtype=float).reshape(-1, 3),
            np.vstack(segs) if segs else np.zeros((0, 4)),
            polys,
            tuple(obstacles),
        )

    def __len__(self) -> int:
        """Number of circles plus wall segments (a polygon counts one per edge)."""
        return len(self.circles) + len(self.segments)

    @property
    def empty(self) -> bool:
        """True when there is no obstacle."""
        return len(self) == 0

    def clearance(self, xy: ArrayLike) -> FloatArray:
        """Each point's distance to the nearest obstacle's surface.

        Parameters
        ----------
        xy : array_like
            Shape (n, 2).

        Returns
        -------
        numpy.ndarray
            Shape (n,): negative inside a circle, 0 inside a polygon; inf without
            obstacles.

        Examples
        --------
        >>> square = PolygonObstacle(((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)))
        >>> field = ObstacleField.of([CircleObstacle(50.0, 50.0, 10.0), square])
        >>> field.clearance([[50.0, 70.0], [5.0, 5.0], [50.0, 50.0], [20.0, 5.0]]).tolist()
        [10.0, 0.0, -10.0, 10.0]
        """
        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        out = np.full(p.shape[0], np.inf)
        if len(self.circles):
            c = self.circles
            d = libm.hypot(p[:, None, 0] - c[None, :, 0], p[:, None, 1] - c[None, :, 1])
            out = np.minimum(out, (d - c[None, :, 2]).min(axis=1))
        if len(self.segments):
            out = np.minimum(out, point_segment_distance(p, self.segments).min(axis=1))
        for poly in self.polygons:
            out = np.where(inside_polygon(p, poly), np.minimum(out, 0.0), out)
        return out

    def away(self, xy: ArrayLike) -> FloatArray:
        """The way out: for each point, the unit vector from the nearest obstacle's
        nearest surface point to it.

        Parameters
        ----------
        xy : array_like
            Shape (n, 2).

        Returns
        -------
        numpy.ndarray
            Shape (n, 2); +x for a point on a segment or at a circle's centre.
        """
        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        best = np.full(p.shape[0], np.inf)
        out = np.tile([1.0, 0.0], (p.shape[0], 1))
        if len(self.circles):
            c = self.circles
            rel = p[:, None, :] - c[None, :, :2]
            d = libm.hypot(rel[..., 0], rel[..., 1])
            gap = d - c[None, :, 2]
            j = np.argmin(gap, axis=1)
            rows = np.arange(p.shape[0])
            dj = np.maximum(d[rows, j], 1e-12)
            out = np.where((d[rows, j] > 1e-12)[:, None], rel[rows, j] / dj[:, None], out)
            best = gap[rows, j]
        if len(self.segments):
            e = self.segments
            a, ab = e[:, :2], e[:, 2:] - e[:, :2]
            ap = p[:, None, :] - a[None]
            u = np.clip(
                (ap * ab[None]).sum(axis=2) / np.maximum((ab * ab).sum(axis=1), 1e-300), 0, 1
            )
            rel = ap - u[..., None] * ab[None]
            d = libm.hypot(rel[..., 0], rel[..., 1])
            j = np.argmin(d, axis=1)
            rows = np.arange(p.shape[0])
            closer = (d[rows, j] < best) & (d[rows, j] > 1e-12)
            vec = rel[rows, j] / np.maximum(d[rows, j], 1e-12)[:, None]
            out = np.where(closer[:, None], vec, out)
        return out

    def per_obstacle(self, xy: ArrayLike) -> FloatArray:
        """Each point's `clearance` from each obstacle.

        Parameters
        ----------
        xy : array_like
            Shape (n, 2).

        Returns
        -------
        numpy.ndarray
            Shape (n, k), the obstacles in the scenario's order.
        """
        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        return np.column_stack([_one(o).clearance(p) for o in self.source]).reshape(p.shape[0], -1)


def _one(o: Obstacle) -> ObstacleField:
    return ObstacleField.of([o])


def clearance(obstacles: Sequence[Obstacle], xy: ArrayLike) -> FloatArray:
    """`ObstacleField.clearance` of a list of obstacles.

    Parameters
    ----------
    obstacles : sequence of obstacles
        Circles, polygons and segments.
    xy : array_like
        Shape (n, 2).

    Returns
    -------
    numpy.ndarray
        Shape (n,): each point's distance to the nearest obstacle's surface.

    Examples
    --------
    >>> clearance([CircleObstacle(0.0, 0.0, 1.0)], [[3.0, 4.0]]).tolist()
    [4.0]
    """
    return ObstacleField.of(obstacles).clearance(xy)


def _segments_cross(s: FloatArray, t: FloatArray) -> NDArray[np.bool_]:
    """(m, k): whether segment s[i] and t[j] (rows ax, ay, bx, by) touch or cross."""

    def orient(a: FloatArray, b: FloatArray, c: FloatArray) -> FloatArray:
        return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (
            c[..., 0] - a[..., 0]
        )

    p, q = s[:, None, :2], s[:, None, 2:]
    r, u = t[None, :, :2], t[None, :, 2:]
    d1, d2 = orient(p, q, r), orient(p, q, u)
    d3, d4 = orient(r, u, p), orient(r, u, q)
    proper = (d1 * d2 < 0) & (d3 * d4 < 0)
    # a touch: an end point on the other segment (collinear and within its box)
    near = point_segment_distance(s[:, :2], t) < 1e-9
    near |= point_segment_distance(s[:, 2:], t) < 1e-9
    near |= (point_segment_distance(t[:, :2], s) < 1e-9).T
    near |= (point_segment_distance(t[:, 2:], s) < 1e-9).T
    return np.asarray(proper | near)


def core_distance(a: Obstacle, b: Obstacle) -> float:
    """The distance between two obstacles' surfaces.

    Parameters
    ----------
    a, b : obstacles
        Circles, polygons or segments.

    Returns
    -------
    float
        0 when they touch or overlap (or one holds the other).

    Examples
    --------
    >>> square = PolygonObstacle(((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)))
    >>> core_distance(CircleObstacle(0.0, 0.0, 1.0), CircleObstacle(10.0, 0.0, 2.0))
    7.0
    >>> core_distance(square, CircleObstacle(13.0, 5.0, 1.0))
    2.0
    """
    pa, ra = _core(a)
    pb, rb = _core(b)
    if (
        isinstance(pa, np.ndarray)
        and pa.shape == (2,)
        and isinstance(pb, np.ndarray)
        and (pb.shape == (2,))
    ):
        d = float(libm.hypot(*(pa - pb)))
    elif isinstance(pa, np.ndarray) and pa.shape == (2,):
        d = _point_to(pa, b)
    elif isinstance(pb, np.ndarray) and pb.shape == (2,):
        d = _point_to(pb, a)
    else:
        ea, eb = edges(a), edges(b)
        if _segments_cross(ea, eb).any():
            d = 0.0
        else:
            d = float(
                min(
                    point_segment_distance(ea[:, :2], eb).min(),
                    point_segment_distance(eb[:, :2], ea).min(),
                )
            )
            for x, y in ((a, b), (b, a)):
                if isinstance(x, PolygonObstacle) and inside_polygon(edges(y)[:1, :2], x.points)[0]:
                    d = 0.0
    return max(0.0, d - ra - rb)


def _core(o: Obstacle) -> tuple[FloatArray | None, float]:
    if isinstance(o, CircleObstacle):
        return np.array([o.x, o.y]), o.r
    return None, 0.0


def _point_to(p: FloatArray, o: Obstacle) -> float:
    e = edges(o)
    d = float(point_segment_distance(p, e).min())
    if isinstance(o, PolygonObstacle) and inside_polygon(p, o.points)[0]:
        return 0.0
    return d


def bounds(o: Obstacle) -> tuple[float, float, float, float]:
    """The obstacle's bounding box.

    Parameters
    ----------
    o : obstacle
        A circle, polygon or segment.

    Returns
    -------
    tuple of float
        x min, y min, x max, y max.

    Examples
    --------
    >>> bounds(CircleObstacle(5.0, 5.0, 2.0))
    (3.0, 3.0, 7.0, 7.0)
    """
    if isinstance(o, CircleObstacle):
        return (o.x - o.r, o.y - o.r, o.x + o.r, o.y + o.r)
    e = edges(o).reshape(-1, 2)
    lo, hi = e.min(axis=0), e.max(axis=0)
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def describe(o: Obstacle) -> str:
    """A few words naming an obstacle in messages.

    Parameters
    ----------
    o : obstacle
        A circle, polygon or segment.

    Returns
    -------
    str

    Examples
    --------
    >>> describe(CircleObstacle(120.0, 80.0, 15.0))
    'circle at (120, 80) r 15'
    >>> describe(SegmentObstacle((0.0, 0.0), (3.0, 4.0)))
    'segment (0, 0)-(3, 4)'
    """
    if isinstance(o, CircleObstacle):
        return f"circle at ({o.x:g}, {o.y:g}) r {o.r:g}"
    if isinstance(o, SegmentObstacle):
        return f"segment ({o.a[0]:g}, {o.a[1]:g})-({o.b[0]:g}, {o.b[1]:g})"
    x0, y0, x1, y1 = bounds(o)
    return f"polygon around ({(x0 + x1) / 2:.4g}, {(y0 + y1) / 2:.4g})"


# --------------------------------------------------------------------------- validation


def polygon_problem(points: Sequence[Sequence[float]]) -> str:
    """Why ``points`` is not a simple polygon, in words.

    Parameters
    ----------
    points : sequence of (x, y)
        The vertices in order.

    Returns
    -------
    str
        ``""`` when it is a simple polygon; else the reason: too few points, a repeated
        point, two edges that cross or touch (or neighbours that fold back), no area.

    Examples
    --------
    >>> polygon_problem([(0, 0), (10, 0), (10, 10), (0, 10)])
    ''
    >>> polygon_problem([(0, 0), (10, 10), (10, 0), (0, 10)])
    'is not simple: edge 0-1 crosses edge 2-3'
    """
    n = len(points)
    if n < 3:
        return f"has {n} points; a polygon needs at least 3"
    p = np.array(points, dtype=float)
    e = np.hstack((p, np.roll(p, -1, axis=0)))
    length = libm.hypot(e[:, 2] - e[:, 0], e[:, 3] - e[:, 1])
    if (length < 1e-9).any():
        k = int(np.argmax(length < 1e-9))
        return f"points {k} and {(k + 1) % n} are the same point"
    cross = _segments_cross(e, e)
    idx = np.arange(n)
    cross[idx, idx] = False
    # neighbouring edges share an end point and may touch there only: not fold back
    # along each other
    nxt = (idx + 1) % n
    u, v = e[:, 2:] - e[:, :2], e[nxt, 2:] - e[nxt, :2]
    parallel = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]) <= 1e-12 * length * length[nxt]
    folded = parallel & ((u * v).sum(axis=1) < 0)
    cross[idx, nxt] = folded
    cross[nxt, idx] = folded
    if cross.any():
        ij = np.unravel_index(int(np.argmax(cross)), cross.shape)
        i, j = sorted((int(ij[0]), int(ij[1])))
        return f"is not simple: edge {i}-{(i + 1) % n} crosses edge {j}-{(j + 1) % n}"
    area = 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))
    if abs(area) < 1e-9:
        return "has no area (every point on one line)"
    return ""


def check(
    obstacles: Sequence[Obstacle],
    width: float,
    height: float,
    robots: Sequence[tuple[str, float, float]] = (),
    radius: float = 0.0,
    *,
    max_length: float = math.inf,
) -> None:
    """Check a scenario's obstacles; refuse the first bad one.

    Parameters
    ----------
    obstacles : sequence of obstacles
        At most `MAX_OBSTACLES`.
    width, height : float
        The arena [0, width] x [0, height].
    robots : sequence of (name, x, y), optional
        The robots, whose discs no obstacle may overlap.
    radius : float, optional
        The robots' radius.
    max_length : float, optional, keyword-only
        The largest circle radius allowed.

    Raises
    ------
    ScenarioError
        For the first obstacle that is malformed (a radius not positive, a polygon that
        is not simple, a segment of no length, too many points), outside the arena, or
        over a robot's disc; its path is ``obstacles[k]`` or a field of it.

    Examples
    --------
    >>> check([CircleObstacle(5.0, 50.0, 10.0)], 100.0, 100.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    polyform_gui.core.errors.ScenarioError: obstacles[0].x: puts the circle outside the arena ...
    """
    if len(obstacles) > MAX_OBSTACLES:
        raise ScenarioError(
            "obstacles", f"{len(obstacles)} obstacles", f"at most {MAX_OBSTACLES} are allowed"
        )
    for k, o in enumerate(obstacles):
        where = f"obstacles[{k}]"
        if isinstance(o, CircleObstacle):
            if not o.r > 0:
                raise ScenarioError(f"{where}.r", o.r, "must be positive")
            if o.r > max_length:
                raise ScenarioError(f"{where}.r", o.r, f"must be at most {max_length:g}")
            for axis, v, size in (("x", o.x, width), ("y", o.y, height)):
                if not (o.r <= v <= size - o.r):
                    raise ScenarioError(
                        f"{where}.{axis}",
                        v,
                        f"puts the circle outside the arena (allowed {o.r:g}..{size - o.r:g} "
                        f"for r {o.r:g})",
                    )
        elif isinstance(o, SegmentObstacle):
            for name, (x, y) in (("a", o.a), ("b", o.b)):
                _inside(f"{where}.{name}", x, y, width, height)
            if math.hypot(o.b[0] - o.a[0], o.b[1] - o.a[1]) < 1e-9:
                raise ScenarioError(f"{where}.b", list(o.b), "is the same point as a")
        elif isinstance(o, PolygonObstacle):
            if len(o.points) > MAX_POLYGON_POINTS:
                raise ScenarioError(
                    f"{where}.points",
                    f"{len(o.points)} points",
                    f"at most {MAX_POLYGON_POINTS} are allowed",
                )
            for i, (x, y) in enumerate(o.points):
                _inside(f"{where}.points[{i}]", x, y, width, height)
            why = polygon_problem(o.points)
            if why:
                raise ScenarioError(f"{where}.points", [list(p) for p in o.points], why)
        else:  # a programming error: from_dict builds only the shapes above
            raise TypeError(f"not an obstacle: {o!r}")
    if robots and obstacles:
        xy = np.array([(x, y) for _, x, y in robots], dtype=float)
        for k, o in enumerate(obstacles):
            gap = clearance([o], xy)
            i = int(np.argmin(gap))
            if gap[i] < radius - 1e-9:
                name, x, y = robots[i]
                raise ScenarioError(
                    f"obstacles[{k}]",
                    _plain(o),
                    f"overlaps {name} at ({x:g}, {y:g}) (its centre is "
                    + ("inside the obstacle" if gap[i] <= 0 else f"{gap[i]:.3g} from it")
                    + f"; it must be at least {radius:g} from every obstacle)",
                )


def _inside(path: str, x: float, y: float, width: float, height: float) -> None:
    if not (0.0 <= x <= width and 0.0 <= y <= height):
        raise ScenarioError(path, [x, y], f"is outside the arena (0..{width:g} x 0..{height:g})")


def _plain(o: Obstacle) -> dict[str, object]:
    if isinstance(o, CircleObstacle):
        return {"type": o.type, "x": o.x, "y": o.y, "r": o.r}
    if isinstance(o, SegmentObstacle):
        return {"type": o.type, "a": list(o.a), "b": list(o.b)}
    return {"type": o.type, "points": [list(p) for p in o.points]}


def vertex_problem(
    goals: ArrayLike, obstacles: Sequence[Obstacle], need: float
) -> tuple[int, int, float] | None:
    """The first formation vertex too close to an obstacle.

    Parameters
    ----------
    goals : array_like
        The vertices, shape (n, 2).
    obstacles : sequence of obstacles
        The scenario's obstacles.
    need : float
        How far each vertex must be from every obstacle's surface.

    Returns
    -------
    tuple of (int, int, float) or None
        The vertex's index, the obstacle's index and the gap; None when every vertex is
        clear.

    Examples
    --------
    >>> vertex_problem([[0.0, 0.0], [50.0, 62.0]], [CircleObstacle(50.0, 50.0, 10.0)], 12.0)
    (1, 0, 2.0)
    """
    xy = np.asarray(goals, dtype=float).reshape(-1, 2)
    for j, o in enumerate(obstacles):
        gap = clearance([o], xy)
        bad = np.flatnonzero(gap < need - 1e-9)
        if bad.size:
            return int(bad[0]), j, float(gap[bad[0]])
    return None


# --------------------------------------------------------------------------- random fields


def random_obstacle(
    rng: np.random.Generator, region: tuple[float, float, float, float]
) -> Obstacle:
    """One obstacle of the random field (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of randomness.
    region : tuple of float
        x min, y min, x max, y max: the centre is uniform in it.

    Returns
    -------
    CircleObstacle, SegmentObstacle or PolygonObstacle
        A circle with probability `CIRCLE_SHARE`, else a segment or a regular polygon
        with equal chances.
    """
    kind = rng.random()
    x, y = float(rng.uniform(region[0], region[2])), float(rng.uniform(region[1], region[3]))
    if kind < CIRCLE_SHARE:
        return CircleObstacle(x, y, float(rng.uniform(*CIRCLE_RADIUS)))
    angle = float(rng.uniform(0.0, 2.0 * math.pi))
    if kind < CIRCLE_SHARE + (1.0 - CIRCLE_SHARE) / 2.0:
        half = float(rng.uniform(*SEGMENT_LENGTH)) / 2.0
        dx, dy = half * libm.fcos(angle), half * libm.fsin(angle)
        return SegmentObstacle((x - dx, y - dy), (x + dx, y + dy))
    sides = int(rng.integers(POLYGON_SIDES[0], POLYGON_SIDES[1] + 1))
    rad = float(rng.uniform(*POLYGON_RADIUS))
    a = angle + 2.0 * math.pi * np.arange(sides) / sides
    pts = tuple((float(x + rad * libm.fcos(t)), float(y + rad * libm.fsin(t))) for t in a)
    return PolygonObstacle(pts)


def random_obstacles(
    k: int,
    rng: np.random.Generator,
    width: float,
    height: float,
    keep_clear: ArrayLike,
    radius: float,
    gap: float,
    region: tuple[float, float, float, float] | None = None,
    keep_gap: ArrayLike | None = None,
) -> tuple[Obstacle, ...]:
    """``k`` random obstacles (see the module docstring), redrawn until they keep clear.

    Parameters
    ----------
    k : int
        Obstacles to place.
    rng : numpy.random.Generator
        The source of randomness.
    width, height : float
        The arena.
    keep_clear : array_like
        Shape (n, 2): the centres of discs to keep clear of (the robots and the
        formation's vertices).
    radius : float
        Those discs' radius.
    gap : float
        Each obstacle keeps at least this from the walls and every other obstacle.
    region : tuple of float, optional
        x min, y min, x max, y max of the centres (default: the arena).
    keep_gap : array_like, optional
        How far from the discs each obstacle keeps: one for all or one per point
        (default ``gap``).

    Returns
    -------
    tuple of obstacles
        ``k`` of them.

    Raises
    ------
    ValueError
        When one cannot be placed in `MAX_DRAWS` draws.

    Examples
    --------
    >>> import numpy as np
    >>> field = random_obstacles(3, np.random.default_rng(2), 500.0, 500.0, [[250.0, 250.0]],
    ...                          10.0, 28.0)
    >>> len(field), bool(clearance(field, [[250.0, 250.0]])[0] >= 10.0 + 28.0)
    (3, True)
    """
    near = np.broadcast_to(
        np.asarray(gap if keep_gap is None else keep_gap, dtype=float),
        (len(np.asarray(keep_clear).reshape(-1, 2)),),
    )
    pts = np.asarray(keep_clear, dtype=float).reshape(-1, 2)
    box = (0.0, 0.0, width, height) if region is None else region
    placed: list[Obstacle] = []
    for i in range(k):
        for _ in range(MAX_DRAWS):
            o = random_obstacle(rng, box)
            x0, y0, x1, y1 = bounds(o)
            if x0 < gap or y0 < gap or x1 > width - gap or y1 > height - gap:
                continue
            if len(pts) and (clearance([o], pts) < radius + near).any():
                continue
            if any(core_distance(o, p) < gap for p in placed):
                continue
            placed.append(o)
            break
        else:
            raise ValueError(
                f"cannot place obstacle {i + 1} of {k} in {MAX_DRAWS} draws "
                f"(each {gap:g} clear of the walls and the others, and clear of the "
                "robots and vertices)"
            )
    return tuple(placed)
