"""Goal shapes: the regular polygon the followers form around the leader (Fig. 2)."""

from __future__ import annotations

import math

import numpy as np

from .scenario import Scenario

MIN_RADIUS = 60.0


class FormationError(ValueError):
    """A formation that cannot be used (vertices too close, or outside the arena)."""


def auto_radius(n: int, robot_radius: float) -> float:
    """A circumradius that keeps neighbouring vertices 2.5 robot diameters apart.

    At least `MIN_RADIUS`, so a small formation still leaves the leader room in the middle.
    """
    if n < 2:
        return MIN_RADIUS
    return max(MIN_RADIUS, 2.5 * 2.0 * robot_radius / (2.0 * math.sin(math.pi / n)))


def regular_polygon(
    n: int, centre: tuple[float, float], radius: float, rotation_deg: float = 0.0
) -> np.ndarray:
    """The ``n`` vertices of a regular polygon, anticlockwise from angle ``rotation_deg``.

    Returns an (n, 2) array; vertex k sits at angle rotation + 2*pi*k/n from the centre.
    """
    if n < 1:
        raise FormationError(f"a formation needs at least 1 vertex (got {n})")
    if not (math.isfinite(radius) and radius > 0):
        raise FormationError(f"formation radius must be a positive number (got {radius!r})")
    angles = math.radians(rotation_deg) + 2.0 * math.pi * np.arange(n) / n
    return np.column_stack(
        (centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles))
    )


def _shift_inside(goals: np.ndarray, w: float, h: float, r: float, radius: float) -> np.ndarray:
    """The polygon moved by the smallest translation that keeps every robot inside the
    arena (``formation.fit = "shift"``); one too wide for the arena is refused."""
    lo, hi = goals.min(axis=0), goals.max(axis=0)
    shift = np.zeros(2)
    for axis, size in ((0, w), (1, h)):
        if hi[axis] - lo[axis] > size - 2 * r + 1e-9:
            raise FormationError(
                f"formation: the polygon (radius {radius:g}) is wider than the arena "
                f"({w:g} x {h:g}) even when shifted; shrink the radius"
            )
        shift[axis] = max(r - lo[axis], 0.0) - max(hi[axis] - (size - r), 0.0)
    return goals + shift


def formation_goals(scenario: Scenario) -> np.ndarray:
    """The goal of every vertex for ``scenario``, checked for spacing and arena bounds.

    The centre is the leader's position unless the scenario gives one. Vertices closer than
    two robot diameters, or a vertex whose robot would not fit inside the arena, raise
    `FormationError` naming the value; with ``formation.fit = "shift"`` a polygon that
    leaves the arena is first moved inside it (then a vertex on the leader is refused).
    """
    spec = scenario.formation
    n = scenario.n_followers
    r = scenario.robot.radius
    centre = spec.centre if spec.centre is not None else (scenario.leader.x, scenario.leader.y)
    radius = spec.radius if spec.radius is not None else auto_radius(n, r)
    goals = regular_polygon(n, centre, radius, spec.rotation_deg)
    if n >= 2:
        side = 2.0 * radius * math.sin(math.pi / n)
        if side < 4.0 * r - 1e-9:
            raise FormationError(
                f"formation.radius: {radius:g} puts vertices {side:.3g} apart; "
                f"{n} followers need at least {4.0 * r:g} (two robot diameters), "
                f"so a radius of at least {2.0 * r / math.sin(math.pi / n):.4g}"
            )
    w, h = scenario.arena.width, scenario.arena.height
    if spec.fit == "shift":
        goals = _shift_inside(goals, w, h, r, radius)
    for k, (x, y) in enumerate(goals):
        if not (r <= x <= w - r and r <= y <= h - r):
            raise FormationError(
                f"formation: vertex {k + 1} at ({x:.1f}, {y:.1f}) leaves the arena "
                f"({w:g} x {h:g}); move the centre, shrink the radius ({radius:g}) "
                'or set formation.fit = "shift"'
            )
    leader = np.array([scenario.leader.x, scenario.leader.y])
    gap = np.hypot(*(goals - leader).T)
    k = int(np.argmin(gap))
    if gap[k] < 2.0 * r:
        raise FormationError(
            f"formation: vertex {k + 1} at ({goals[k][0]:.1f}, {goals[k][1]:.1f}) is on the "
            f"leader ({gap[k]:.3g} from its centre, need {2.0 * r:g})"
        )
    return goals
