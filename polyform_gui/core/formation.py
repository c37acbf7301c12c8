"""Goal shapes: the vertices the followers form around the leader (Fig. 2 and beyond).

``formation.shape`` picks one; every shape is laid out around the formation's centre (the
leader's position unless ``formation.centre`` is given), turned by ``rotation_deg``
(``u = (cos rot, sin rot)`` is the formation's direction, ``p`` = ``u`` turned a quarter
anticlockwise), with neighbouring followers ``spacing`` apart:

* ``polygon``: the paper's regular polygon, vertex k at angle rot + 2 pi k / n, radius
  ``formation.radius`` (else the one whose side is ``spacing``, else `auto_radius`);
* ``circle``: the same vertices, named for what the followers make: a circle with a robot
  at its centre, which is the leader (the leader always stands in the middle here);
* ``line``: on the line through the centre along ``p`` (across the direction), at
  offsets +-1, +-2, ... spacings (an odd follower out on the +p side), the leader in the gap;
* ``column``: the same along ``u``, the leader in the middle of the file;
* ``wedge``: a V whose apex is the leader, two arms behind it (along -u) at
  `WEDGE_HALF_ANGLE` either side, followers every ``spacing`` along each arm, alternately
  on the +p and the -p arm;
* ``grid``: the square lattice of ``spacing`` with k = ceil(sqrt(n)) columns and rows
  centred on the centre (for odd k its middle point, the leader's, is left out, and k
  grows by one when the rest is too few), the n points nearest the centre;
* ``points``: ``formation.points``, one [x, y] per follower relative to the centre
  (turned by ``rotation_deg`` as well).

With ``formation.rotation = "best"`` the run tries `ROTATION_STEPS` rotations, from
``rotation_deg`` round the circle, and keeps the cheapest for its method
(`best_rotation`).

``spacing`` None means `auto_spacing`: the polygon's automatic neighbour distance, 2.5
robot diameters. Every shape must keep its vertices ``2 r + motion.safety_margin`` apart
and clear of the leader (the polygon keeps its stricter two diameters between
neighbours), and inside the arena, or with ``formation.fit = "shift"`` be moved inside it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from . import libm
from .assignment import assign
from .errors import FormationError as FormationError
from .obstacles import describe, vertex_problem
from .scenario import Scenario

MIN_RADIUS = 60.0
#: The wedge's arms make this angle with the formation's backward direction.
WEDGE_HALF_ANGLE = 45.0
#: Neighbouring vertices of the automatic spacing, in robot diameters.
AUTO_DIAMETERS = 2.5
#: ``formation.rotation = "best"`` tries this many rotations (every 5 degrees).
ROTATION_STEPS = 72


def auto_radius(n: int, robot_radius: float) -> float:
    """A circumradius that keeps neighbouring vertices 2.5 robot diameters apart.

    At least `MIN_RADIUS`, so a small formation still leaves the leader room in the middle.

    Parameters
    ----------
    n : int
        Vertices (followers).
    robot_radius : float
        Every robot's radius.

    Returns
    -------
    float
        The circumradius, ``max(MIN_RADIUS, auto_spacing(r) / (2 sin(pi / n)))``.

    Examples
    --------
    Five followers of radius 10 fit in the minimum; twelve need more:

    >>> auto_radius(5, 10.0)
    60.0
    >>> round(auto_radius(12, 10.0), 3)
    96.593
    """
    if n < 2:
        return MIN_RADIUS
    return max(MIN_RADIUS, auto_spacing(robot_radius) / (2.0 * libm.fsin(math.pi / n)))


def auto_spacing(robot_radius: float) -> float:
    """The automatic distance between neighbouring followers of the line, column, wedge
    and grid: `AUTO_DIAMETERS` robot diameters, the polygon's for many followers.

    Parameters
    ----------
    robot_radius : float
        Every robot's radius.

    Returns
    -------
    float
        The spacing, in arena units.

    Examples
    --------
    >>> auto_spacing(10.0)
    50.0
    """
    return AUTO_DIAMETERS * 2.0 * robot_radius


def regular_polygon(
    n: int, centre: tuple[float, float], radius: float, rotation_deg: float = 0.0
) -> np.ndarray:
    """The ``n`` vertices of a regular polygon, anticlockwise from angle ``rotation_deg``.

    Vertex k sits at angle ``rotation + 2 pi k / n`` from the centre (the paper's Fig. 2).

    Parameters
    ----------
    n : int
        Vertices, at least 1.
    centre : tuple of float
        The polygon's centre (x, y).
    radius : float
        The circumradius, positive and finite.
    rotation_deg : float, optional
        The first vertex's angle, in degrees anticlockwise from +x.

    Returns
    -------
    numpy.ndarray
        Shape (n, 2).

    Raises
    ------
    FormationError
        If ``n < 1`` or the radius is not a positive number.

    Examples
    --------
    >>> regular_polygon(4, (0.0, 0.0), 10.0).round(6).tolist()
    [[10.0, 0.0], [0.0, 10.0], [-10.0, 0.0], [-0.0, -10.0]]
    """
    if n < 1:
        raise FormationError(f"a formation needs at least 1 vertex (got {n})")
    if not (math.isfinite(radius) and radius > 0):
        raise FormationError(f"formation radius must be a positive number (got {radius!r})")
    angles = math.radians(rotation_deg) + 2.0 * math.pi * np.arange(n) / n
    return np.column_stack(
        (centre[0] + radius * libm.cos(angles), centre[1] + radius * libm.sin(angles))
    )


def _slots(n: int) -> np.ndarray:
    """Offsets 1, -1, 2, -2, ... (n of them, in spacings), sorted: the line's and column's."""
    k = np.arange(n)
    return np.sort(np.where(k % 2 == 0, k // 2 + 1, -(k // 2 + 1))).astype(float)


def local_shape(shape: str, n: int, spacing: float, points: object = None) -> np.ndarray:
    """The vertices of ``shape`` in the formation's own frame.

    The frame has the centre at the origin, the formation's direction u along +x and p
    along +y (see the module docstring). Not for the polygon and the circle
    (`regular_polygon`).

    Parameters
    ----------
    shape : str
        ``"line"``, ``"column"``, ``"wedge"``, ``"grid"`` or ``"points"``.
    n : int
        Vertices, at least 1.
    spacing : float
        The distance between neighbouring followers.
    points : sequence of [x, y], optional
        The vertices of ``"points"``, one per follower.

    Returns
    -------
    numpy.ndarray
        Shape (n, 2).

    Raises
    ------
    FormationError
        If ``n < 1``, the number of points is not ``n``, or the shape has no local
        layout.

    Examples
    --------
    A line of three across the direction, the odd one out on the +p side; a wedge of
    two, one on each arm behind the leader:

    >>> local_shape("line", 3, 50.0).tolist()
    [[0.0, -50.0], [0.0, 50.0], [0.0, 100.0]]
    >>> local_shape("wedge", 2, 50.0).round(3).tolist()
    [[-35.355, 35.355], [-35.355, -35.355]]
    >>> local_shape("grid", 4, 50.0).tolist()
    [[-25.0, -25.0], [-25.0, 25.0], [25.0, -25.0], [25.0, 25.0]]
    """
    if n < 1:
        raise FormationError(f"a formation needs at least 1 vertex (got {n})")
    if shape == "line":
        return np.column_stack((np.zeros(n), spacing * _slots(n)))
    if shape == "column":
        return np.column_stack((spacing * _slots(n), np.zeros(n)))
    if shape == "wedge":
        k = np.arange(n)
        along = spacing * (k // 2 + 1)
        sign = np.where(k % 2 == 0, 1.0, -1.0)
        a = math.radians(WEDGE_HALF_ANGLE)
        return np.column_stack((-along * libm.fcos(a), sign * along * libm.fsin(a)))
    if shape == "grid":
        side = math.isqrt(n - 1) + 1 if n > 1 else 1  # ceil(sqrt(n))
        if side % 2 == 1 and side * side - 1 < n:
            side += 1
        idx = np.arange(side) - (side - 1) / 2.0
        a, b = np.meshgrid(idx, idx, indexing="ij")
        a, b = a.ravel(), b.ravel()
        keep = (a != 0.0) | (b != 0.0)
        a, b = a[keep], b[keep]
        order = np.lexsort((b, a, np.round(a * a + b * b, 9)))[:n]
        out: np.ndarray = spacing * np.column_stack((a[order], b[order]))
        return out
    if shape == "points":
        if points is None or len(points) != n:  # type: ignore[arg-type]
            count = 0 if points is None else len(points)  # type: ignore[arg-type]
            raise FormationError(
                f"formation.points: {count} points for {n} followers; give one per follower"
            )
        return np.array(points, dtype=float).reshape(-1, 2)
    raise FormationError(f"formation.shape: no local layout for {shape!r}")


def shape_vertices(
    shape: str,
    n: int,
    centre: tuple[float, float],
    *,
    spacing: float,
    rotation_deg: float = 0.0,
    radius: float | None = None,
    points: object = None,
) -> np.ndarray:
    """The goals of ``shape`` around ``centre``, turned by ``rotation_deg``.

    Parameters
    ----------
    shape : str
        Any ``formation.shape``.
    n : int
        Vertices, at least 1.
    centre : tuple of float
        The formation's centre (x, y).
    spacing : float, keyword-only
        The distance between neighbouring followers (not for the polygon and circle).
    rotation_deg : float, optional, keyword-only
        The polygon's first vertex angle; for the other shapes the direction the
        formation faces. Degrees anticlockwise from +x.
    radius : float, optional, keyword-only
        The polygon's and circle's circumradius (required for them).
    points : sequence of [x, y], optional, keyword-only
        The vertices of ``"points"``, relative to the centre.

    Returns
    -------
    numpy.ndarray
        Shape (n, 2), in arena coordinates.

    Raises
    ------
    FormationError
        As `local_shape` and `regular_polygon`.

    Examples
    --------
    A column of two facing +y (rotation 90 degrees), centred on (100, 100):

    >>> shape_vertices("column", 2, (100.0, 100.0), spacing=50.0, rotation_deg=90).round(6).tolist()
    [[100.0, 50.0], [100.0, 150.0]]
    """
    if shape in ("polygon", "circle"):
        assert radius is not None
        return regular_polygon(n, centre, radius, rotation_deg)
    local = local_shape(shape, n, spacing, points)
    c, s = libm.fcos(math.radians(rotation_deg)), libm.fsin(math.radians(rotation_deg))
    x, y = local[:, 0], local[:, 1]
    return np.column_stack((centre[0] + c * x - s * y, centre[1] + s * x + c * y))


def polygon_radius(scenario: Scenario) -> float:
    """The polygon's (and circle's) circumradius for ``scenario``.

    Parameters
    ----------
    scenario : Scenario
        Its ``formation.radius``, ``formation.spacing``, follower count and robot radius.

    Returns
    -------
    float
        ``formation.radius``, else the radius whose side is ``formation.spacing``, else
        `auto_radius`.

    Examples
    --------
    >>> from polyform_gui.core.scenario import Pose, Scenario
    >>> polygon_radius(Scenario(followers=(Pose(100, 100), Pose(400, 100), Pose(250, 400))))
    60.0
    """
    spec = scenario.formation
    n = scenario.n_followers
    if spec.radius is not None:
        return spec.radius
    if spec.spacing is not None and n >= 2:
        return spec.spacing / (2.0 * libm.fsin(math.pi / n))
    return auto_radius(n, scenario.robot.radius)


def _closest_pair(goals: np.ndarray) -> tuple[int, int, float]:
    """The two nearest vertices (i < j) and their distance; (0, 0, inf) for one vertex."""
    if len(goals) < 2:
        return 0, 0, math.inf
    d = libm.hypot(*(goals[:, None, :] - goals[None, :, :]).transpose(2, 0, 1))
    d[np.tril_indices(len(goals))] = np.inf
    i, j = np.unravel_index(int(np.argmin(d)), d.shape)
    return int(i), int(j), float(d[i, j])


def _shift_inside(goals: np.ndarray, w: float, h: float, r: float, what: str) -> np.ndarray:
    """The formation moved by the smallest translation that keeps every robot inside the
    arena (``formation.fit = "shift"``); one too wide for the arena is refused."""
    lo, hi = goals.min(axis=0), goals.max(axis=0)
    shift = np.zeros(2)
    for axis, size in ((0, w), (1, h)):
        if hi[axis] - lo[axis] > size - 2 * r + 1e-9:
            raise FormationError(
                f"formation: the {what} is wider than the arena "
                f"({w:g} x {h:g}) even when shifted; shrink it"
            )
        shift[axis] = max(r - lo[axis], 0.0) - max(hi[axis] - (size - r), 0.0)
    out: np.ndarray = goals + shift
    return out


def formation_goals(scenario: Scenario) -> np.ndarray:
    """The goal of every vertex for ``scenario``, checked for spacing and arena bounds.

    The centre is the leader's position unless the scenario gives one. With
    ``formation.fit = "shift"`` a formation that leaves the arena is first moved inside it
    by the smallest translation.

    Parameters
    ----------
    scenario : Scenario
        The followers, the formation spec, the robot radius, the arena, the leader and
        the obstacles.

    Returns
    -------
    numpy.ndarray
        Shape (n, 2): vertex k's goal, in arena coordinates.

    Raises
    ------
    FormationError
        Vertices too close (polygon and circle: two robot diameters between neighbours;
        every other shape: ``2 r + motion.safety_margin`` between any two), a vertex whose
        robot would not fit inside the arena, a vertex on the leader, or a vertex less than
        ``r + motion.safety_margin`` from an obstacle; the message names the field or the
        vertex and the value.

    Examples
    --------
    Three followers around the default leader at (250, 250), on a polygon of the
    automatic radius 60:

    >>> from polyform_gui.core.scenario import Pose, Scenario
    >>> s = Scenario(followers=(Pose(100, 100), Pose(400, 100), Pose(250, 400)))
    >>> formation_goals(s).round(2).tolist()
    [[310.0, 250.0], [220.0, 301.96], [220.0, 198.04]]
    """
    spec = scenario.formation
    n = scenario.n_followers
    r = scenario.robot.radius
    gap_min = 2.0 * r + scenario.motion.safety_margin
    centre = spec.centre if spec.centre is not None else (scenario.leader.x, scenario.leader.y)
    spacing = spec.spacing if spec.spacing is not None else auto_spacing(r)
    if spec.shape in ("polygon", "circle"):
        radius = polygon_radius(scenario)
        what = f"{spec.shape} (radius {radius:g})"
        if n >= 2:
            side = 2.0 * radius * libm.fsin(math.pi / n)
            if side < 4.0 * r - 1e-9:
                name = "formation.radius" if spec.radius is not None else "formation.spacing"
                value = spec.radius if spec.radius is not None else spacing
                raise FormationError(
                    f"{name}: {value:g} puts vertices {side:.3g} apart; "
                    f"{n} followers need at least {4.0 * r:g} (two robot diameters), "
                    f"so a radius of at least {2.0 * r / libm.fsin(math.pi / n):.4g}"
                )
    else:
        radius = None
        what = f"{spec.shape} (spacing {spacing:g})" if spec.shape != "points" else "points"
    goals = shape_vertices(
        spec.shape,
        n,
        centre,
        spacing=spacing,
        rotation_deg=spec.rotation_deg,
        radius=radius,
        points=spec.points,
    )
    if spec.shape not in ("polygon", "circle"):
        i, j, d = _closest_pair(goals)
        if d < gap_min - 1e-9:
            if spec.shape == "points":
                raise FormationError(
                    f"formation.points: points {i + 1} and {j + 1} are {d:.3g} apart; "
                    f"they need at least {gap_min:g} (2 r + motion.safety_margin)"
                )
            raise FormationError(
                f"formation.spacing: {spacing:g} puts vertices {i + 1} and {j + 1} "
                f"{d:.3g} apart; they need at least {gap_min:g} (2 r + motion.safety_margin)"
            )
    w, h = scenario.arena.width, scenario.arena.height
    if spec.fit == "shift":
        goals = _shift_inside(goals, w, h, r, what)
    for k, (x, y) in enumerate(goals):
        if not (r <= x <= w - r and r <= y <= h - r):
            raise FormationError(
                f"formation: vertex {k + 1} at ({x:.1f}, {y:.1f}) leaves the arena "
                f"({w:g} x {h:g}); move the centre, shrink the {what} "
                'or set formation.fit = "shift"'
            )
    leader = np.array([scenario.leader.x, scenario.leader.y])
    gap = libm.hypot(*(goals - leader).T)
    k = int(np.argmin(gap))
    need = 2.0 * r if spec.shape in ("polygon", "circle") else gap_min
    if gap[k] < need - 1e-9:
        raise FormationError(
            f"formation: vertex {k + 1} at ({goals[k][0]:.1f}, {goals[k][1]:.1f}) is on the "
            f"leader ({gap[k]:.3g} from its centre, need {need:g})"
        )
    if scenario.obstacles:
        clear = r + scenario.motion.safety_margin
        hit = vertex_problem(goals, scenario.obstacles, clear)
        if hit is not None:
            k, j, gap_k = hit
            where = "inside" if gap_k <= 0 else f"{gap_k:.3g} from"
            # With rotation "best" already set, every rotation has been or will be tried.
            fix = (
                (
                    "move the points"
                    if spec.shape == "points"
                    else f"move the centre or shrink the {what}"
                )
                if spec.rotation == "best"
                else 'move the centre, turn the formation or set formation.rotation = "best"'
            )
            raise FormationError(
                f"formation: vertex {k + 1} at ({goals[k][0]:.1f}, {goals[k][1]:.1f}) is "
                f"{where} obstacles[{j}] ({describe(scenario.obstacles[j])}); a vertex needs "
                f"{clear:g} clear (r + motion.safety_margin): {fix}"
            )
    return goals


def rotation_score(cost: np.ndarray, method: str) -> tuple[float, float]:
    """What a rotation's goals cost ``method``; smaller is better.

    Parameters
    ----------
    cost : numpy.ndarray
        The cost matrix (eq. 22), followers x vertices.
    method : str
        The run's method.

    Returns
    -------
    tuple of float
        Minimum time: its largest distance, then the sum; CAPT: its sum of squared
        distances, then the largest distance; every other method: least power's sum,
        then the largest distance. Compared first key first.

    Examples
    --------
    >>> import numpy as np
    >>> cost = np.array([[1.0, 5.0], [2.0, 1.0]])
    >>> rotation_score(cost, "least-power"), rotation_score(cost, "minimum-time")
    ((2.0, 1.0), (1.0, 2.0))
    """
    if method == "minimum-time":
        a = assign(cost, "max", "exact")
        return (a.max_cost, a.sum_cost)
    if method == "capt":
        a = assign(cost, "sum", "capt")
        picked = cost[np.arange(cost.shape[0]), a.goal_of]
        return (math.fsum((picked * picked).tolist()), a.max_cost)
    a = assign(cost, "sum", "exact")
    return (a.sum_cost, a.max_cost)


def best_rotation(
    scenario: Scenario, positions: np.ndarray, method: str, steps: int = ROTATION_STEPS
) -> tuple[float, np.ndarray]:
    """The rotation whose goals cost ``method`` least (``formation.rotation = "best"``).

    Tries ``rotation_deg + 360 k / steps`` for k = 0 .. steps - 1 and scores each with
    `rotation_score`. Rotations the formation cannot take (it would leave the arena, sit
    on the leader or on an obstacle) are skipped. Ties keep the first.

    Parameters
    ----------
    scenario : Scenario
        The scenario whose formation is turned.
    positions : numpy.ndarray
        Shape (n, 2): the followers' positions as the leader estimates them; a NaN row is
        a follower not found, which costs nothing anywhere.
    method : str
        The run's method.
    steps : int, optional
        Rotations tried (`ROTATION_STEPS`, every 5 degrees).

    Returns
    -------
    rotation_deg : float
        The best rotation, in degrees.
    goals : numpy.ndarray
        Shape (n, 2): its goals.

    Raises
    ------
    FormationError
        The first rotation's, when no rotation can be taken.
    """
    spec = scenario.formation
    pos = np.asarray(positions, dtype=float).reshape(-1, 2)
    known = np.isfinite(pos).all(axis=1)
    xy = np.where(known[:, None], pos, 0.0)
    best: tuple[tuple[float, float], float, np.ndarray] | None = None
    first_error: FormationError | None = None
    for k in range(steps):
        rot = spec.rotation_deg + 360.0 * k / steps
        try:
            goals = formation_goals(replace(scenario, formation=replace(spec, rotation_deg=rot)))
        except FormationError as exc:
            first_error = first_error or exc
            continue
        cost = libm.hypot(xy[:, None, 0] - goals[None, :, 0], xy[:, None, 1] - goals[None, :, 1])
        cost[~known] = 0.0
        score = rotation_score(cost, method)
        if best is None or _better(score, best[0]):
            best = (score, rot, goals)
    if best is None:
        assert first_error is not None
        raise _no_rotation(spec.rotation_deg, steps, first_error)
    return best[1], best[2]


def _no_rotation(rotation_deg: float, steps: int, first: FormationError) -> FormationError:
    return FormationError(
        f"formation.rotation: none of the {steps} rotations tried (every "
        f"{360.0 / steps:g} degrees) can be taken; at {rotation_deg:g} degrees: {first}"
    )


def fitting_goals(scenario: Scenario, steps: int = ROTATION_STEPS) -> np.ndarray:
    """The formation's goals as a run can take them: `formation_goals`, or with
    ``formation.rotation = "best"`` those of the first rotation tried (as `best_rotation`
    tries them) that can be taken, so a formation is refused only when none can.

    Raises
    ------
    FormationError
        The formation's, or when no rotation can be taken, one saying so.
    """
    spec = scenario.formation
    if spec.rotation != "best":
        return formation_goals(scenario)
    first_error: FormationError | None = None
    for k in range(steps):
        rot = spec.rotation_deg + 360.0 * k / steps
        try:
            return formation_goals(replace(scenario, formation=replace(spec, rotation_deg=rot)))
        except FormationError as exc:
            first_error = first_error or exc
    assert first_error is not None
    raise _no_rotation(spec.rotation_deg, steps, first_error)


def _better(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """``a`` smaller than ``b`` beyond rounding (relative 1e-9), first key first."""
    for x, y in zip(a, b, strict=True):
        if x < y - 1e-9 * max(1.0, abs(y)):
            return True
        if x > y + 1e-9 * max(1.0, abs(y)):
            return False
    return False
