"""Routes: chains of visible-tangent paths that keep clear of robots standing still.

The paper's visible-tangent path (Step 3) is one turn and one straight line; it knows
nothing of other robots. The leader stands still in the middle of the formation, and
when every follower is waiting the others stand still too, so a route around them is a
matter of geometry: where the visible-tangent path would pass within ``clear`` of a
standing robot, the route is the shortest way through a visibility graph of waypoints
around the standing robots (the discrete cousin of the tangent graph of discs).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .planning import Path, candidate_paths

Pose = tuple[float, float, float]
Point = tuple[float, float]

# How far beside an obstacle a waypoint goes, in units of the clearance.
_WAYPOINT_FACTOR = 1.1
# Waypoints around each obstacle of the visibility graph.
_RING = 12
_SAMPLE = 2.0


def plan_path(start: Pose, goal: Point, turn_radius: float) -> Path:
    """The visible-tangent path (Step 3); a hop shorter than the turn circle's diameter
    (a correction) turns in place instead of looping around a turn circle."""
    rho = turn_radius
    if math.hypot(goal[0] - start[0], goal[1] - start[1]) < 2.0 * rho:
        rho = 0.0
    return min(candidate_paths(start, goal, rho), key=lambda p: p.length)


def _segment_gaps(a: np.ndarray, b: np.ndarray, obs: np.ndarray) -> np.ndarray:
    """(E, K) closest distances from segments a[e]-b[e] to points obs[k]."""
    ab = b - a
    l2 = np.maximum((ab**2).sum(axis=1), 1e-300)
    ao = obs[None, :, :] - a[:, None, :]
    t = np.clip((ao * ab[:, None, :]).sum(axis=2) / l2[:, None], 0.0, 1.0)
    closest = a[:, None, :] + t[:, :, None] * ab[:, None, :]
    return np.hypot(*(obs[None, :, :] - closest).transpose(2, 0, 1))


def _path_gap(path: Path, obs: np.ndarray) -> np.ndarray:
    pts = path.sample(_SAMPLE)[:, :2]
    return np.hypot(pts[:, None, 0] - obs[None, :, 0], pts[:, None, 1] - obs[None, :, 1]).min(0)


def _allowed(start: Sequence[float], goal: Point, obs: np.ndarray, clear: float) -> np.ndarray:
    """Per obstacle, how close a route may come: ``clear``, or less when the start or the
    goal is already closer (moving away from a too-close robot is always allowed)."""
    ds = np.hypot(obs[:, 0] - start[0], obs[:, 1] - start[1])
    dg = np.hypot(obs[:, 0] - goal[0], obs[:, 1] - goal[1])
    return np.minimum(clear, np.minimum(ds, dg)) - 1e-9


def _shortest_waypoints(
    start: Sequence[float],
    goal: Point,
    obs: np.ndarray,
    clear: float,
    arena: Point,
    margin: float,
) -> list[Point] | None:
    """Dijkstra over a visibility graph: start, goal and points around each obstacle's
    clearance circle (a tangent graph of discs, discretised). None when nothing connects."""
    ring = _WAYPOINT_FACTOR * clear / math.cos(math.pi / _RING)
    ang = 2.0 * math.pi * np.arange(_RING) / _RING
    unit = np.stack((np.cos(ang), np.sin(ang)), 1)
    around = (obs[:, None, :] + ring * unit[None]).reshape(-1, 2)
    inside = (
        (around[:, 0] >= margin)
        & (around[:, 0] <= arena[0] - margin)
        & (around[:, 1] >= margin)
        & (around[:, 1] <= arena[1] - margin)
    )
    nodes = np.vstack(([start[:2], goal], around[inside]))
    allowed = _allowed(start, goal, obs, clear)
    node_gap = np.hypot(*(nodes[:, None, :] - obs[None]).transpose(2, 0, 1))
    node_ok = (node_gap >= allowed[None, :]).all(axis=1)
    node_ok[:2] = True
    nodes = nodes[node_ok]
    m = len(nodes)
    ii, jj = np.triu_indices(m, 1)
    ok = (_segment_gaps(nodes[ii], nodes[jj], obs) >= allowed[None, :]).all(axis=1)
    w = np.full((m, m), np.inf)
    lengths = np.hypot(*(nodes[jj] - nodes[ii]).T)
    w[ii[ok], jj[ok]] = lengths[ok]
    w[jj[ok], ii[ok]] = lengths[ok]
    dist = np.full(m, np.inf)
    prev = np.full(m, -1)
    dist[0] = 0.0
    seen = np.zeros(m, dtype=bool)
    for _ in range(m):
        u = int(np.argmin(np.where(seen, np.inf, dist)))
        if not math.isfinite(dist[u]) or u == 1:
            break
        seen[u] = True
        cand = dist[u] + w[u]
        better = cand < dist
        dist[better] = cand[better]
        prev[better] = u
    if not math.isfinite(dist[1]):
        return None
    chain = []
    u = 1
    while u != 0:
        chain.append((float(nodes[u, 0]), float(nodes[u, 1])))
        u = int(prev[u])
    return chain[::-1]


def route(
    start: Pose,
    goal: Point,
    turn_radius: float,
    obstacles: Sequence[Point] | np.ndarray,
    clear: float,
    arena: Point,
    margin: float,
) -> list[Path]:
    """Paths from ``start`` to ``goal`` that keep ``clear`` from every obstacle they can.

    The visible-tangent path itself when it is clear; otherwise the shortest way through
    a visibility graph around the obstacles, turning in place at each waypoint. ``margin``
    keeps waypoints that far inside the arena. Returns at least one path, ending on the
    goal (the plain visible-tangent path when no way round exists).
    """
    obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    obs = obs[np.isfinite(obs).all(axis=1)]  # robots whose place is unknown are no help
    direct = plan_path(start, goal, turn_radius)
    if len(obs) == 0:
        return [direct]
    allowed = _allowed(start, goal, obs, clear)
    if (_path_gap(direct, obs) >= allowed).all():
        return [direct]
    points = _shortest_waypoints(start, goal, obs, clear, arena, margin)
    if points is None:
        return [direct]
    parts = []
    pose = start
    for p in points:
        part = plan_path(pose, p, 0.0)
        parts.append(part)
        pose = part.pose_at(part.length)
    return parts


def clearance_of(paths: Sequence[Path], obstacles: np.ndarray) -> float:
    """The closest the route comes to any obstacle (inf without obstacles)."""
    obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    if len(obs) == 0:
        return math.inf
    pts = np.concatenate([p.sample(_SAMPLE)[:, :2] for p in paths])
    d = np.hypot(pts[:, None, 0] - obs[None, :, 0], pts[:, None, 1] - obs[None, :, 1])
    return float(d.min())


class Route:
    """A chain of paths driven one after another; it reads like a single `Path`.

    ``length``, ``pose_at``, ``sample`` and ``raster`` run over the whole chain; the turn
    circle fields (``centre``, ``turn_radius``, ``direction``, ``tangent_point``) are the
    first part's, which is where the robot turns off its start pose.
    """

    def __init__(self, parts: Sequence[Path]) -> None:
        if not parts:
            raise ValueError("a route needs at least one path")
        self.parts: tuple[Path, ...] = tuple(parts)
        first = self.parts[0]
        self.start = first.start
        self.goal = self.parts[-1].goal
        self.turn_radius = first.turn_radius
        self.direction = first.direction
        self.centre = first.centre
        self.arc_angle = first.arc_angle
        self.tangent_point = first.tangent_point
        self.arc_length = sum(p.arc_length for p in self.parts)
        self.line_length = sum(p.line_length for p in self.parts)
        self.waypoints: tuple[Point, ...] = tuple(p.goal for p in self.parts[:-1])

    @property
    def length(self) -> float:
        return self.arc_length + self.line_length

    def pose_at(self, s: float) -> Pose:
        """Pose after travelling distance ``s`` along the chain (clamped)."""
        s = max(0.0, float(s))
        for p in self.parts[:-1]:
            if s <= p.length:
                return p.pose_at(s)
            s -= p.length
        return self.parts[-1].pose_at(s)

    def sample(self, ds: float) -> np.ndarray:
        return np.concatenate([p.sample(ds) for p in self.parts])

    def raster(self, step: float = 1.0, c: float = 1.0) -> np.ndarray:
        pieces = [p.raster(step, c) for p in self.parts]
        return np.concatenate([pieces[0]] + [q[1:] for q in pieces[1:]])

    def __repr__(self) -> str:
        return f"Route({len(self.parts)} parts, length {self.length:.2f})"
