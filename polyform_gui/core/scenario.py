"""The scenario: everything a run starts from, as immutable plain data.

A `Scenario` is frozen: an edit makes a new one (`dataclasses.replace`), so an undo stack is
a list of scenarios and nothing is ever half-changed. The JSON format (``format`` =
``"polyform-scenario"``, ``version`` = 1) mirrors the dataclasses field by field;
`load`/`save` round-trip exactly. Every way a file can be wrong raises one `ScenarioError`
whose message names the field path and the bad value.

Units: lengths in arena units (1 unit = 1 cm, the paper's "pixel"), times in seconds,
headings ``theta`` in radians anticlockwise from +x, fields ending in ``_deg`` in degrees.
"""

from __future__ import annotations

import functools
import json
import math
import os
import re
import types
import typing
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields, is_dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from . import libm, outputs

# The choices, the error and the obstacle shapes are re-exported: they are the scenario's.
from .choices import D_READINGS as D_READINGS
from .choices import ESTIMATORS as ESTIMATORS
from .choices import FITS as FITS
from .choices import GUIDANCES as GUIDANCES
from .choices import LOCALIZATION_MODES as LOCALIZATION_MODES
from .choices import MATRICES as MATRICES
from .choices import METHODS as METHODS
from .choices import PATHS as PATHS
from .choices import RADII as RADII
from .choices import ROTATIONS as ROTATIONS
from .choices import SHAPES as SHAPES
from .choices import SOLVERS as SOLVERS
from .errors import ScenarioError as ScenarioError
from .lidar import MAX_RANGE, LidarSpec
from .obstacles import (  # noqa: F401 - the obstacle shapes are parts of a scenario
    MAX_OBSTACLES,
    TYPES,
    CircleObstacle,
    Obstacle,
    PolygonObstacle,
    SegmentObstacle,
)
from .obstacles import check as check_obstacles
from .profiles import DEFAULT as DEFAULT_PROFILE
from .profiles import NAMES, field_tree, profile

FORMAT = "polyform-scenario"
VERSION = 1
#: The obstacle shapes by their ``type``, and the profiles' names.
OBSTACLE_TYPES = TYPES
PROFILES = NAMES


# ---- limits: every one bounds memory or time, and each refusal names its limit.
#: Followers per scenario (the exact solvers and vectorised sweeps stay fast up to here).
MAX_FOLLOWERS = 500
#: Ticks per run, ``motion.time_limit / motion.dt`` (the trajectory keeps every tick).
MAX_TICKS = 100_000
#: Robot-ticks per run, ``(followers + 1) * ticks``: the trajectory's size (~120 MB).
MAX_ROBOT_TICKS = 5_000_000
#: Every length (arena sides, robot sizes, ranges, radii, margins), in arena units (1 km).
MAX_LENGTH = MAX_RANGE
#: The largest heading a pose may have, in radians either way: the engine's sine and
#: cosine reduce an angle exactly up to 2^20 pi/2, about 1.6e6 (pf_math.h), and no
#: layout needs more.
MAX_HEADING = 1e6
#: Wheel speed limit in rad/s.
MAX_WHEEL_SPEED = 10_000.0
#: Correction rounds after the first move.
MAX_CORRECTIONS = 100
#: The longest Wi-Fi delay a scenario may have (s).
MAX_COMMS_DELAY = 60.0
#: Seeds are 0 .. 2**63 - 1.
MAX_SEED = 2**63 - 1
#: Characters in ``name`` (and any other string field).
MAX_NAME = 200
#: Bytes in a scenario file, and nesting depth of its objects and lists.
MAX_FILE_BYTES = 1_048_576
MAX_DEPTH = 16
#: Digits in one integer literal of a file (a longer one is refused before it is parsed).
MAX_DIGITS = 40


@dataclass(frozen=True)
class Pose:
    """A robot's pose: position and heading (radians, anticlockwise from +x)."""

    x: float
    y: float
    theta: float = 0.0

    def as_tuple(self) -> tuple[float, float, float]:
        """The pose as ``(x, y, theta)``: arena units and radians."""
        return (self.x, self.y, self.theta)


@dataclass(frozen=True)
class Arena:
    """The rectangle [0, width] x [0, height]; its walls are visible to the LIDAR."""

    width: float = 500.0
    height: float = 500.0


@dataclass(frozen=True)
class OdometryNoise:
    """Wheel slip: how far the true motion strays from the commanded one.

    Each wheel's distance over a tick gets a Gaussian error of variance
    ``travel**2 * |distance|`` (so ``travel`` is the standard deviation after one unit,
    growing as the square root of the distance: units**0.5), and the heading an extra one
    of variance ``turn**2 * |angle turned|`` (radians**0.5). The leader's filter predicts
    with the same model, so this is both the truth's noise and the filter's process noise.
    """

    travel: float = 0.05
    turn: float = 0.02


@dataclass(frozen=True)
class RobotGeometry:
    """Every robot is the same differential-drive disc (eqs. 1-8).

    ``max_wheel_speed`` is the wheels' angular speed limit in rad/s, so the top linear speed
    is ``wheel_radius * max_wheel_speed``. ``turn_radius`` is the radius of the visible-tangent
    planner's turn circles (0 turns in place).
    """

    radius: float = 10.0
    wheel_radius: float = 3.0
    axle_length: float = 16.0
    max_wheel_speed: float = 10.0
    turn_radius: float = 15.0
    odometry_noise: OdometryNoise = field(default_factory=OdometryNoise)


@dataclass(frozen=True)
class FormationSpec:
    """The goal shape, one vertex per follower (`polyform_gui.core.formation`).

    ``shape`` is one of `SHAPES`: the paper's regular ``polygon`` (also ``circle``, the same
    vertices with the leader as the centre robot), ``line``, ``column``, ``wedge``, ``grid``,
    or ``points``. ``centre`` None means the leader's position; ``radius`` None means
    automatic (see `polyform_gui.core.formation.auto_radius`; polygon and circle only);
    ``spacing`` is the distance between neighbouring followers (None: 2.5 robot diameters;
    for the polygon, its side when no radius is given); ``points`` are the ``points``
    shape's vertices relative to the centre, one per follower. ``rotation`` ``"fixed"``
    turns the shape by ``rotation_deg``; ``"best"`` tries `formation.ROTATION_STEPS`
    rotations from it round the circle and keeps the one whose assignment costs least
    for the run's method, from the leader's estimates. ``fit`` says what happens
    when a vertex would leave the arena: ``"refuse"`` (the run cannot be set up) or
    ``"shift"`` (the whole formation is moved inside the arena, keeping its shape).
    """

    shape: str = "polygon"
    radius: float | None = None
    rotation_deg: float = 0.0
    centre: tuple[float, float] | None = None
    fit: str = "refuse"
    spacing: float | None = None
    points: tuple[tuple[float, float], ...] | None = None
    rotation: str = "fixed"


@dataclass(frozen=True)
class MotionSpec:
    """Execution and supervision (the paper's Step 4) settings.

    ``guidance``: ``"closed-loop"`` (the leader re-localises every follower at each sweep
    and steers it from its estimate) or ``"open-loop"`` (the plan driven blind from one
    localisation, then up to ``max_corrections`` correction rounds). ``lookahead`` is the
    pure-pursuit distance along the path; a follower more than ``replan_distance`` off its
    path is re-planned from its estimate. A follower has arrived once its estimate plus
    ``arrival_sigma`` standard deviations (major axis) is within ``goal_tolerance`` of
    its vertex (0: the estimate alone). ``path``: ``"continuous"`` (the follower steers
    along the planned arcs and lines) or ``"raster"`` (it steers through the points of
    the path's DDA raster, eqs. 26-36, rounded to ``lidar.resolution``).
    """

    dt: float = 0.05
    supervision_interval: float = 0.1
    safety_margin: float = 2.0
    goal_tolerance: float = 2.0
    time_limit: float = 120.0
    max_corrections: int = 3
    guidance: str = "closed-loop"
    lookahead: float = 12.0
    replan_distance: float = 6.0
    path: str = "continuous"
    arrival_sigma: float = 4.0


@dataclass(frozen=True)
class LocalizationSpec:
    """How the leader places its followers once they are identified.

    ``"leader"``: from what involves the leader only (its sweep of each follower, and each
    follower's sweep of the leader). ``"cooperative"``: from every mutual sighting of any
    two robots, solved jointly (the A and B matrices of eqs. 10-11).

    ``follower_range``: in the closed loop's joint update, a follower's hits on another
    follower farther than this are not used (its hits on the leader, and the leader's
    hits, always are). At long range a hit's position across the beam pins the
    scanner's heading hard while its match to a robot is least sure: a heading a few
    degrees off can match a far crowd's hits to the wrong neighbours and then hold
    itself there. A value of at least ``lidar.max_range`` uses every hit.

    ``matrix`` (the paper's estimator, ``estimator = "paper"``, only): whose sightings
    place a follower at each sweep. ``"leader"``: the leader's own (row 0 of A, eq. 10);
    ``"paper"``: A as the paper builds it from every follower's scan, so a follower the
    leader does not see is placed through one that sees it
    (`polyform_gui.core.paper_localisation`).

    ``radius`` (the paper's estimator only): the radius eqs. 20-21 add to the range,
    ``"known"`` (``robot.radius``) or ``"estimated"`` by eq. 19 from the leader's first
    sweep (`paper_localisation.estimate_radius`). ``d``: d in eqs. 20-21, x0 = x1 +
    (d + r) cos(theta): ``"range"`` (the chosen beam's range to its hit, so that d + r
    reaches the centre) or ``"centre"`` (as the paper defines it, the distance to the
    centre, which puts every estimate r too far; `paper_localisation.D_READINGS`).
    """

    mode: str = "cooperative"
    follower_range: float = 250.0
    matrix: str = "leader"
    radius: str = "known"
    d: str = "range"


@dataclass(frozen=True)
class CommsSpec:
    """The Wi-Fi between the leader and its followers (the paper's robots talk over it).

    Each follower's scan of a sweep goes to the leader, and each tick's wheel command
    from the leader to its follower, as one message: lost with probability ``loss`` and
    otherwise arriving ``delay_s`` seconds later. The leader corrects at each sweep with
    the newest scan of each follower that has arrived (none: that follower's scan is
    missing from the sweep), as if it had been taken then; a follower drives the newest
    command that has arrived (none yet: it stands) and keeps driving it when the next is
    lost. The losses are drawn from a generator of their own, seeded by the scenario's
    seed. The default (0, 0) is the ideal link: every message, at once.
    """

    delay_s: float = 0.0
    loss: float = 0.0

    @property
    def ideal(self) -> bool:
        """Whether the link is ideal: no delay and no loss (then it changes nothing)."""
        return self.delay_s == 0.0 and self.loss == 0.0


@dataclass(frozen=True)
class Scenario:
    """A leader, its followers, and every setting a run needs."""

    leader: Pose = field(default_factory=lambda: Pose(250.0, 250.0, 0.0))
    followers: tuple[Pose, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    arena: Arena = field(default_factory=Arena)
    robot: RobotGeometry = field(default_factory=RobotGeometry)
    lidar: LidarSpec = field(default_factory=LidarSpec)
    formation: FormationSpec = field(default_factory=FormationSpec)
    motion: MotionSpec = field(default_factory=MotionSpec)
    localization: LocalizationSpec = field(default_factory=LocalizationSpec)
    comms: CommsSpec = field(default_factory=CommsSpec)
    estimator: str = "fit"
    method: str = "least-power"
    solver: str = "heap"
    seed: int = 0
    name: str = ""
    profile: str = DEFAULT_PROFILE

    @property
    def n_followers(self) -> int:
        """Number of followers (robots other than the leader)."""
        return len(self.followers)

    def __repr__(self) -> str:
        """One line (name, followers, arena, method, formation, seed), not every field of every
        part (`to_dict` has them all)."""
        from .display import scenario_repr

        return scenario_repr(self)

    def _repr_html_(self) -> str:
        """Jupyter's view: the main settings beside an SVG picture of the layout."""
        from .display import scenario_html

        return scenario_html(self)

    @property
    def robots(self) -> tuple[Pose, ...]:
        """The leader first, then the followers (robot index 0 is the leader)."""
        return (self.leader, *self.followers)

    def poses(self) -> np.ndarray:
        """All robots' poses as an (n + 1, 3) array, leader first."""
        return np.array([p.as_tuple() for p in self.robots], dtype=float)

    def with_robot(self, index: int, pose: Pose) -> Scenario:
        """A copy with robot ``index`` (0 = leader) moved to ``pose``, validated."""
        if index == 0:
            new = replace(self, leader=pose)
        else:
            followers = list(self.followers)
            followers[index - 1] = pose
            new = replace(self, followers=tuple(followers))
        return validate(new)

    def with_follower_added(self, pose: Pose) -> Scenario:
        """A copy with a follower at ``pose`` appended as the last robot, validated."""
        return validate(replace(self, followers=(*self.followers, pose)))

    def with_follower_removed(self, index: int) -> Scenario:
        """A copy without follower ``index`` (1-based robot index)."""
        followers = list(self.followers)
        del followers[index - 1]
        return validate(replace(self, followers=tuple(followers)))


# --------------------------------------------------------------------------- validation


def _check_robots(s: Scenario) -> None:
    r = s.robot.radius
    w, h = s.arena.width, s.arena.height
    named = [("leader", s.leader)] + [(f"followers[{i}]", p) for i, p in enumerate(s.followers)]
    for name, p in named:
        if abs(p.theta) > MAX_HEADING:
            raise ScenarioError(
                f"{name}.theta", p.theta, f"must be within ±{MAX_HEADING:g} (radians)"
            )
        for axis, value, size in (("x", p.x, w), ("y", p.y, h)):
            if not (r <= value <= size - r):
                raise ScenarioError(
                    f"{name}.{axis}",
                    value,
                    f"robot is outside the arena (allowed {r:g}..{size - r:g} for radius {r:g})",
                )
    xy = np.array([(p.x, p.y) for _, p in named])
    d = libm.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    i, j = np.unravel_index(int(np.argmin(d)), d.shape)
    if d[i, j] < 2 * r:
        a, b = sorted((int(i), int(j)))
        raise ScenarioError(
            named[b][0],
            (named[b][1].x, named[b][1].y),
            f"overlaps {named[a][0]} (centres {d[i, j]:.3g} apart, need at least {2 * r:g})",
        )


def _positive(path: str, value: float, *, zero_ok: bool = False, most: float = MAX_LENGTH) -> None:
    if value < 0 or (value == 0 and not zero_ok):
        raise ScenarioError(path, value, "must be " + ("non-negative" if zero_ok else "positive"))
    if value > most:
        raise ScenarioError(path, value, f"must be at most {most:g}")


def validate(s: Scenario, *, robots: bool = True) -> Scenario:
    """Check a scenario's values and return it unchanged; raise `ScenarioError` otherwise.

    ``robots=False`` skips the checks of the leader's and followers' places (for a base
    scenario whose robots a random layout is about to replace).
    """
    _check_types(s, "")
    for name in ("width", "height"):
        _positive(f"arena.{name}", getattr(s.arena, name))
    for name in ("radius", "wheel_radius", "axle_length"):
        _positive(f"robot.{name}", getattr(s.robot, name))
    _positive("robot.max_wheel_speed", s.robot.max_wheel_speed, most=MAX_WHEEL_SPEED)
    _positive("robot.turn_radius", s.robot.turn_radius, zero_ok=True)
    s.lidar.validate()  # the one LIDAR check (lidar.lidar_problem)
    f = s.formation
    if f.shape not in SHAPES:
        raise ScenarioError("formation.shape", f.shape, f"must be one of {', '.join(SHAPES)}")
    if f.radius is not None:
        _positive("formation.radius", f.radius)
    if f.spacing is not None:
        _positive("formation.spacing", f.spacing)
    if abs(f.rotation_deg) > 1e6:
        raise ScenarioError("formation.rotation_deg", f.rotation_deg, "must be within ±1e6")
    if f.centre is not None:
        for k, v in enumerate(f.centre):
            if abs(v) > MAX_LENGTH:
                raise ScenarioError(f"formation.centre[{k}]", v, f"must be within ±{MAX_LENGTH:g}")
    if f.fit not in FITS:
        raise ScenarioError("formation.fit", f.fit, f"must be one of {', '.join(FITS)}")
    if f.rotation not in ROTATIONS:
        raise ScenarioError(
            "formation.rotation", f.rotation, f"must be one of {', '.join(ROTATIONS)}"
        )
    m = s.motion
    for name in ("dt", "supervision_interval", "goal_tolerance", "time_limit"):
        _positive(f"motion.{name}", getattr(m, name), most=1e6)
    _positive("motion.safety_margin", m.safety_margin, zero_ok=True)
    if not 0 <= m.max_corrections <= MAX_CORRECTIONS:
        raise ScenarioError(
            "motion.max_corrections", m.max_corrections, f"must be in 0..{MAX_CORRECTIONS}"
        )
    ticks = m.time_limit / m.dt
    if ticks > MAX_TICKS:
        raise ScenarioError(
            "motion.dt",
            m.dt,
            f"gives {ticks:.3g} ticks (motion.time_limit / motion.dt); at most {MAX_TICKS} "
            f"are allowed, so dt >= {m.time_limit / MAX_TICKS:.3g} for a time limit of "
            f"{m.time_limit:g}",
        )
    for name in ("lookahead", "replan_distance"):
        _positive(f"motion.{name}", getattr(m, name))
    _positive("motion.arrival_sigma", m.arrival_sigma, zero_ok=True, most=100.0)
    _positive("localization.follower_range", s.localization.follower_range)
    _positive("comms.delay_s", s.comms.delay_s, zero_ok=True, most=MAX_COMMS_DELAY)
    if not 0.0 <= s.comms.loss < 1.0:
        raise ScenarioError("comms.loss", s.comms.loss, "must be in [0, 1) (a probability)")
    for name in ("travel", "turn"):
        _positive(
            f"robot.odometry_noise.{name}", getattr(s.robot.odometry_noise, name), zero_ok=True
        )
    for path, value, choices in (
        ("motion.guidance", m.guidance, GUIDANCES),
        ("localization.mode", s.localization.mode, LOCALIZATION_MODES),
        ("localization.matrix", s.localization.matrix, MATRICES),
        ("localization.radius", s.localization.radius, RADII),
        ("localization.d", s.localization.d, D_READINGS),
        ("motion.path", m.path, PATHS),
    ):
        if value not in choices:
            raise ScenarioError(path, value, f"must be one of {', '.join(choices)}")
    for name, allowed in (
        ("estimator", ESTIMATORS),
        ("method", METHODS),
        ("solver", SOLVERS),
        ("profile", PROFILES),
    ):
        if name == "method" and s.method not in METHODS:
            # only then the installed plugins, whose entry points take a while to list
            from .plugins import method_names

            allowed = method_names()
        if getattr(s, name) not in allowed:
            raise ScenarioError(name, getattr(s, name), f"must be one of {', '.join(allowed)}")
    if not 0 <= s.seed <= MAX_SEED:
        raise ScenarioError("seed", s.seed, "must be in 0..2**63-1")
    if len(s.name) > MAX_NAME:
        raise ScenarioError("name", s.name, f"must be at most {MAX_NAME} characters")
    if robots:
        if not s.followers:
            raise ScenarioError("followers", [], "needs at least 1 follower")
        if s.n_followers > MAX_FOLLOWERS:
            raise ScenarioError(
                "followers", f"{s.n_followers} followers", f"at most {MAX_FOLLOWERS} are allowed"
            )
        robot_ticks = (s.n_followers + 1) * ticks
        if robot_ticks > MAX_ROBOT_TICKS:
            raise ScenarioError(
                "motion.time_limit",
                m.time_limit,
                f"with dt {m.dt:g} and {s.n_followers + 1} robots gives {robot_ticks:.3g} "
                f"robot-ticks; at most {MAX_ROBOT_TICKS:.3g} are allowed",
            )
        _check_robots(s)
    named = [("leader", s.leader)] + [(f"followers[{i}]", p) for i, p in enumerate(s.followers)]
    check_obstacles(
        s.obstacles,
        s.arena.width,
        s.arena.height,
        [(name, p.x, p.y) for name, p in named] if robots else (),
        s.robot.radius,
        max_length=MAX_LENGTH,
    )
    _check_points(s, robots)
    return s


def _check_points(s: Scenario, robots: bool) -> None:
    """``formation.points``: given for the ``points`` shape, one per follower, within the
    length limit, and no two closer than ``2 r + motion.safety_margin``."""
    pts = s.formation.points
    if s.formation.shape != "points":
        return
    if pts is None:
        raise ScenarioError("formation.points", None, "is required for shape 'points'")
    for k, (x, y) in enumerate(pts):
        if abs(x) > MAX_LENGTH or abs(y) > MAX_LENGTH:
            raise ScenarioError(f"formation.points[{k}]", [x, y], f"must be within ±{MAX_LENGTH:g}")
    if robots and len(pts) != s.n_followers:
        raise ScenarioError(
            "formation.points",
            [list(p) for p in pts],
            f"has {len(pts)} points; needs one per follower ({s.n_followers})",
        )
    need = 2.0 * s.robot.radius + s.motion.safety_margin
    if len(pts) >= 2:
        xy = np.array(pts, dtype=float)
        d = libm.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
        d[np.tril_indices(len(xy))] = np.inf
        i, j = np.unravel_index(int(np.argmin(d)), d.shape)
        if d[i, j] < need - 1e-9:
            raise ScenarioError(
                f"formation.points[{j}]",
                [pts[j][0], pts[j][1]],
                f"is {d[i, j]:.3g} from formation.points[{i}]; points need at least "
                f"{need:g} between them (2 r + motion.safety_margin)",
            )


_NUMBER_TYPES = {float: "a number", int: "a whole number", str: "a string"}


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    """The resolved type hints of a scenario dataclass (resolving them costs more than
    checking a whole scenario)."""
    return typing.get_type_hints(cls)


def _check_types(obj: Any, path: str) -> None:
    """Exact types, finite numbers (a scenario built in code gets the file's checks)."""
    if is_dataclass(obj):
        hints = _hints(typing.cast(type, type(obj)))
        for f in fields(obj):
            sub = f"{path}.{f.name}" if path else f.name
            value = getattr(obj, f.name)
            hint = hints[f.name]
            if hint in _NUMBER_TYPES:
                _check_scalar(value, hint, sub)
            else:
                _check_types(value, sub)
    elif isinstance(obj, tuple):
        for i, v in enumerate(obj):
            sub = f"{path}[{i}]"
            if isinstance(v, int | float | bool):
                _check_scalar(v, float, sub)
            else:
                _check_types(v, sub)
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise ScenarioError(path, obj, "must be a finite number")


def _check_scalar(value: Any, hint: type, path: str) -> None:
    if hint is str:
        ok = isinstance(value, str)
    elif hint is int:
        ok = isinstance(value, int | np.integer) and not isinstance(value, bool)
    else:
        ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(
            value, bool | np.bool_
        )
    if not ok:
        raise ScenarioError(path, value, f"must be {_NUMBER_TYPES[hint]}")
    if hint is float and not math.isfinite(float(value)):
        raise ScenarioError(path, value, "must be a finite number")


# --------------------------------------------------------------------------- JSON


def to_dict(s: Scenario) -> dict[str, Any]:
    """The JSON-ready form of a scenario (format, version, then every field)."""

    def plain(obj: Any) -> Any:
        if is_dataclass(obj):
            return {f.name: plain(getattr(obj, f.name)) for f in fields(obj)}
        if isinstance(obj, tuple):
            return [plain(v) for v in obj]
        return obj

    body = plain(s)
    return {"format": FORMAT, "version": VERSION, **body}


def _obstacle(value: Any, path: str) -> Obstacle:
    """One obstacle from its JSON form: its ``type`` picks the shape."""
    if not isinstance(value, Mapping):
        raise ScenarioError(path, value, "must be an object")
    if "type" not in value:
        raise ScenarioError(f"{path}.type", None, "is missing")
    kind = value["type"]
    cls = OBSTACLE_TYPES.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise ScenarioError(f"{path}.type", kind, f"must be one of {', '.join(OBSTACLE_TYPES)}")
    obstacle: Obstacle = _from_mapping({k: v for k, v in value.items() if k != "type"}, cls, path)
    return obstacle


def _convert(value: Any, hint: Any, path: str) -> Any:
    if hint == Obstacle:
        return _obstacle(value, path)
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        (hint,) = (a for a in args if a is not type(None))
    if value is None:
        raise ScenarioError(path, value, "is required")
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if isinstance(hint, type) and is_dataclass(hint):
        return _from_mapping(value, hint, path)
    if origin is tuple:
        if not isinstance(value, list):
            raise ScenarioError(path, value, "must be a list")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(v, args[0], f"{path}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ScenarioError(path, value, f"must be a list of {len(args)} numbers")
        pairs = enumerate(zip(value, args))
        return tuple(_convert(v, a, f"{path}[{i}]") for i, (v, a) in pairs)
    if isinstance(value, _LongNumber):
        raise ScenarioError(path, value, f"is too large ({value.digits} digits)")
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ScenarioError(path, value, "must be a number")
        try:
            out = float(value)
        except OverflowError:
            raise ScenarioError(path, value, "is too large") from None
        if not math.isfinite(out):
            raise ScenarioError(path, value, "must be a finite number")
        return out
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(path, value, "must be a whole number")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ScenarioError(path, value, "must be a string")
        if len(value) > MAX_NAME:
            raise ScenarioError(path, value, f"must be at most {MAX_NAME} characters")
        return value
    raise TypeError(f"unsupported field type {hint!r} at {path}")  # a programming error


def _from_mapping(data: Any, cls: type, path: str) -> Any:
    if not isinstance(data, Mapping):
        raise ScenarioError(path or "(top level)", data, "must be an object")
    hints = typing.get_type_hints(cls)
    known = {f.name for f in fields(cls)}
    for key in data:
        if key not in known:
            where = f"{path}.{key}" if path else str(key)
            raise ScenarioError(where, data[key], "is not a known field")
    kwargs = {}
    for f in fields(cls):
        if f.name in data:
            where = f"{path}.{f.name}" if path else f.name
            kwargs[f.name] = _convert(data[f.name], hints[f.name], where)
    required = [
        f.name
        for f in fields(cls)
        if f.name not in data and f.default is MISSING and f.default_factory is MISSING
    ]
    if required:
        where = f"{path}.{required[0]}" if path else required[0]
        raise ScenarioError(where, None, "is missing")
    return cls(**kwargs)


def from_dict(data: Any, *, robots: bool = True) -> Scenario:
    """Build and validate a scenario from its JSON form."""
    if not isinstance(data, Mapping):
        raise ScenarioError("(top level)", data, "must be a JSON object")
    if data.get("format") != FORMAT:
        raise ScenarioError("format", data.get("format"), f"must be {FORMAT!r}")
    version = data.get("version")
    if type(version) is not int or version != VERSION:  # exact: true is not 1
        raise ScenarioError("version", version, f"unsupported; this reads {VERSION}")
    body = {k: v for k, v in data.items() if k not in ("format", "version")}
    if "followers" not in body:
        raise ScenarioError("followers", None, "is missing")
    if "profile" in body:
        # The named profile's values stand in for the defaults; the file's own fields win.
        name = body["profile"]
        if not isinstance(name, str) or name not in PROFILES:
            raise ScenarioError("profile", name, f"must be one of {', '.join(PROFILES)}")
        body = _merge(field_tree(name), body)
    return validate(_from_mapping(body, Scenario, ""), robots=robots)


def _merge(base: Mapping[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    """``top`` over ``base``, objects merged key by key."""
    out = dict(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


class _LongNumber:
    """An integer literal longer than `MAX_DIGITS`: kept unparsed so the field's check can
    name it (Python refuses to convert more than 4300 digits, with a message of its own)."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.digits = len(text.lstrip("+-"))

    def __repr__(self) -> str:
        return f"{self.text[:12]}...({self.digits} digits)"


def _parse_int(text: str) -> int | _LongNumber:
    return _LongNumber(text) if len(text) > MAX_DIGITS else int(text)


def _reject_constant(name: str) -> float:
    # NaN and Infinity are not JSON; Python's parser would accept them silently.
    raise ScenarioError("", name, f"{name} is not a valid JSON number")


_JSON_TOKENS = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def _check_depth(text: str) -> None:
    """Refuse objects and lists nested deeper than `MAX_DEPTH` before the parser recurses."""
    depth = 0
    for m in _JSON_TOKENS.finditer(text):
        c = m.group()
        if c in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                line = text.count("\n", 0, m.start()) + 1
                raise ScenarioError(
                    "", None, f"nested deeper than {MAX_DEPTH} levels at line {line}"
                )
        elif c in "]}":
            depth -= 1


def _check_size(text: str) -> None:
    if len(text) > MAX_FILE_BYTES:
        raise ScenarioError(
            "", None, f"too large ({len(text)} characters; at most {MAX_FILE_BYTES})"
        )


#: File formats by suffix; anything else is read as JSON.
FORMATS = {".json": "json", ".toml": "toml", ".yaml": "yaml", ".yml": "yaml"}


def format_of(path: str | os.PathLike[str]) -> str:
    """The file format of ``path`` by its suffix (`FORMATS`); ``json`` for any other suffix."""
    return FORMATS.get(Path(path).suffix.lower(), "json")


def dumps(s: Scenario, fmt: str = "json") -> str:
    """The scenario as file text: ``json`` (default), ``toml`` or ``yaml``."""
    data = to_dict(s)
    if fmt == "toml":
        return _toml_dumps(data)
    if fmt == "yaml":
        import yaml

        text: str = yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
        return text
    return json.dumps(data, indent=2) + "\n"


def loads(text: str, fmt: str = "json") -> Scenario:
    """Parse and validate scenario text; every failure is a `ScenarioError`."""
    _check_size(text)
    if fmt == "toml":
        data = _toml_loads(text)
    elif fmt == "yaml":
        data = _yaml_loads(text)
    else:
        _check_depth(text)
        # NaN and Infinity are not JSON (Python's parser takes them): read as floats, so
        # that the checks name the field that holds one (must be finite, or a string)
        constants: list[str] = []

        def constant(name: str) -> float:
            constants.append(name)
            return float(name)

        try:
            data = json.loads(text, parse_constant=constant, parse_int=_parse_int)
        except json.JSONDecodeError as exc:
            raise ScenarioError(
                "", None, f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
            ) from None
        except RecursionError:
            raise ScenarioError("", None, f"nested deeper than {MAX_DEPTH} levels") from None
    if fmt in ("toml", "yaml"):
        _check_data_depth(data)
        return from_dict(data)
    scenario = from_dict(data)
    if constants:  # where no check looks (a field that is ignored, say): refused still
        _reject_constant(constants[0])
    return scenario


def _check_data_depth(data: Any) -> None:
    stack = [(data, 0)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, Mapping | list):
            if depth >= MAX_DEPTH:
                raise ScenarioError("", None, f"nested deeper than {MAX_DEPTH} levels")
            children = node.values() if isinstance(node, Mapping) else node
            stack.extend((c, depth + 1) for c in children)


_INT_LIMIT = re.compile(r"Exceeds the limit \((\d+) digits\) for integer string conversion")
_LONG_DIGITS = re.compile(r"[0-9_]{4000,}")


def _refuse_int_limit(exc: ValueError, text: str) -> None:
    """tomllib and PyYAML convert integers with int(), which refuses more than 4300
    digits in words of its own: say it as a scenario error, naming the line of the first
    run of digits that long (the parser stopped at a number, not at a string or a
    comment, but the text is not tokenised again here to say which)."""
    m = _INT_LIMIT.search(str(exc))
    if m is None:
        return
    run = _LONG_DIGITS.search(text)
    where = f"line {text.count(chr(10), 0, run.start()) + 1}: " if run else ""
    raise ScenarioError(
        "", None, f"{where}a number of more than {m.group(1)} digits is too large"
    ) from None


def _long_ints_kept(node: Any) -> Any:
    """``node`` with every integer longer than `MAX_DIGITS` digits as a `_LongNumber`, as
    JSON's parser leaves it, so the field's check names the field (only numbers count:
    a long run of digits in a string or a comment is the string's business)."""
    if isinstance(node, Mapping):
        return {k: _long_ints_kept(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_long_ints_kept(v) for v in node]
    if isinstance(node, int) and not isinstance(node, bool) and abs(node) >= 10**MAX_DIGITS:
        return _LongNumber(str(node))
    return node


def _toml_loads(text: str) -> Any:
    import tomllib

    try:
        return _long_ints_kept(tomllib.loads(text))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("", None, f"not valid TOML: {exc}") from None
    except ValueError as exc:
        _refuse_int_limit(exc, text)
        raise
    except RecursionError:
        raise ScenarioError("", None, f"nested deeper than {MAX_DEPTH} levels") from None


def _yaml_loads(text: str) -> Any:
    import yaml

    class Loader(yaml.SafeLoader):  # type: ignore[misc]  # (PyYAML has no types)
        """Safe YAML without aliases (a few lines of anchors can expand to gigabytes)."""

        def compose_node(self, parent: Any, index: Any) -> Any:
            if self.check_event(yaml.AliasEvent):
                mark = self.peek_event().start_mark
                raise ScenarioError(
                    "", None, f"YAML aliases are not allowed (line {mark.line + 1})"
                )
            return super().compose_node(parent, index)

    try:
        return _long_ints_kept(yaml.load(text, Loader=Loader))  # noqa: S506 - SafeLoader
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1} column {mark.column + 1}" if mark else ""
        raise ScenarioError("", None, f"not valid YAML: {problem}{where}") from None
    except RecursionError:
        raise ScenarioError("", None, f"nested deeper than {MAX_DEPTH} levels") from None
    except ValueError as exc:
        _refuse_int_limit(exc, text)
        raise


def _without_none(node: Any) -> Any:
    if isinstance(node, Mapping):
        return {k: _without_none(v) for k, v in node.items() if v is not None}
    if isinstance(node, list):
        return [_without_none(v) for v in node]
    return node


def _toml_dumps(data: Mapping[str, Any]) -> str:
    """The scenario dict as TOML, written by ``tomli-w``: scalars, then one table per part
    (``[robot]``, ``[robot.odometry_noise]``); lists of small objects (the followers) as
    inline tables. TOML has no null: fields that are None are left out (they default to
    None), so `loads` gives back the same scenario."""
    import tomli_w

    text: str = tomli_w.dumps(_without_none(data))
    return text


def load(path: str | os.PathLike[str]) -> Scenario:
    """Read a scenario file (JSON, TOML or YAML by suffix); every failure is a
    `ScenarioError` naming the file."""
    p = Path(path)
    try:
        if p.is_dir():
            raise ScenarioError("", None, "is a folder, not a scenario file")
        with p.open("rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
        if len(raw) > MAX_FILE_BYTES:
            raise ScenarioError("", None, f"too large (more than {MAX_FILE_BYTES} bytes)")
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            line = raw.count(b"\n", 0, exc.start) + 1
            raise ScenarioError(
                "", None, f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at line {line})"
            ) from None
        return loads(text, format_of(p))
    except OSError as exc:
        raise ScenarioError("", None, f"cannot read ({exc.strerror or exc})", file=str(p)) from None
    except ValueError as exc:  # ScenarioError, or an embedded NUL byte in the name
        if isinstance(exc, ScenarioError):
            raise ScenarioError(exc.path, exc.value, exc.reason, file=str(p)) from None
        raise ScenarioError("", None, f"cannot read ({exc})", file=repr(str(p))) from None


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write by the output rules of `polyform_gui.core.outputs` (temp-and-rename for a
    regular file, in place for a device or FIFO); `OutputError` (an OSError) on failure."""
    outputs.write_text(path, text)


publish = outputs.publish


def save(s: Scenario, path: str | os.PathLike[str]) -> None:
    """Write the scenario in the format its suffix names (JSON by default)."""
    atomic_write_text(path, dumps(validate(s), format_of(path)))


# --------------------------------------------------------------------------- overrides


def parse_value(text: str) -> Any:
    """A command-line value: JSON when it parses (``2``, ``null``), else the text itself."""
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_int=_parse_int)
    except (json.JSONDecodeError, ScenarioError, RecursionError):
        return text


def apply_overrides(s: Scenario, overrides: Mapping[str, Any], *, robots: bool = True) -> Scenario:
    """A copy of ``s`` with fields set by their dotted JSON paths.

    ``{"lidar.step_deg": "2", "followers.0.x": "120"}``; string values are parsed as JSON
    when they can be (so ``2`` is a number and ``null`` is None), else kept as strings.
    ``profile`` applies that profile's values first (`apply_profile`), then the others.
    ``robots=False`` skips the robots' checks (see `validate`).
    """
    if "profile" in overrides:
        overrides = dict(overrides)
        s = apply_profile(s, str(overrides.pop("profile")))
    data = to_dict(s)
    for dotted, raw in overrides.items():
        value = parse_value(raw) if isinstance(raw, str) else raw
        keys = dotted.split(".")
        node: Any = data
        for depth, key in enumerate(keys):
            where = ".".join(keys[: depth + 1])
            last = depth == len(keys) - 1
            if isinstance(node, list):
                if not key.isdigit() or int(key) >= len(node):
                    raise ScenarioError(where, key, f"no such index (there are {len(node)})")
                if last:
                    node[int(key)] = value
                else:
                    node = node[int(key)]
            elif isinstance(node, dict):
                if key not in node or key in ("format", "version"):
                    raise _unknown_field(dotted, value, data)
                if last:
                    if isinstance(node[key], dict) and not isinstance(value, Mapping):
                        raise _group_set_whole(where, value, node[key])
                    node[key] = value
                else:
                    node = node[key]
            else:
                raise _unknown_field(dotted, value, data)
    return from_dict(data, robots=robots)


def field_paths(data: Mapping[str, Any], prefix: str = "") -> list[str]:
    """Every settable dotted path of a scenario's JSON form (lists of robots and obstacles
    are one field each; their items are reached by index, ``followers.0.x``)."""
    out: list[str] = []
    for key, value in data.items():
        if key in ("format", "version"):
            continue
        path = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.extend(field_paths(value, path + "."))
        else:
            out.append(path)
    return out


def _unknown_field(dotted: str, value: Any, data: Mapping[str, Any]) -> ScenarioError:
    """The refusal of an unknown dotted path: the whole path, and the nearest known ones."""
    import difflib

    known = field_paths(data)
    close = difflib.get_close_matches(dotted, known, n=2, cutoff=0.8)
    hint = f"; did you mean {' or '.join(close)}?" if close else ""
    if not close and dotted.split(".")[0] in ("robots", "n_followers"):
        hint = "; the number of followers is the layout's (followers= in a random layout)"
    return ScenarioError(dotted, value, f"is not a known field{hint}")


def _group_set_whole(where: str, value: Any, group: Mapping[str, Any]) -> ScenarioError:
    """The refusal of one value for a group of fields (``robot = 5``)."""
    names = ", ".join(f"{where}.{k}" for k in list(group)[:4])
    more = ", ..." if len(group) > 4 else ""
    hint = " (the number of followers is followers)" if where == "robot" else ""
    return ScenarioError(
        where, value, f"is a group of fields, not one value: set {names}{more}{hint}"
    )


def apply_profile(s: Scenario, name: str) -> Scenario:
    """A copy of ``s`` with every field of profile ``name`` set, and ``profile = name``."""
    if name not in PROFILES:
        raise ScenarioError("profile", name, f"must be one of {', '.join(PROFILES)}")
    data = to_dict(s)
    for dotted, value in profile(name).fields.items():
        node = data
        *parents, last = dotted.split(".")
        for key in parents:
            node = node[key]
        node[last] = value
    data["profile"] = name
    return from_dict(data)


# --------------------------------------------------------------------------- layouts


def default_scenario() -> Scenario:
    """The built-in scenario: five followers scattered around a leader (spread 200).

    Least power and minimum time choose different assignments here, so the two
    objectives can be told apart at a glance.
    """
    deg = math.radians
    followers = (
        Pose(175.7, 172.7, deg(-40.0)),
        Pose(280.7, 320.7, deg(15.0)),
        Pose(293.3, 244.1, deg(66.0)),
        Pose(233.0, 219.8, deg(45.0)),
        Pose(162.8, 240.9, deg(87.0)),
    )
    return validate(
        Scenario(leader=Pose(288.8, 278.3, deg(-71.0)), followers=followers, name="five followers")
    )


def roomy_geometry(n_followers: int, robot_radius: float = 10.0) -> tuple[float, float]:
    """(spread, arena side) with room for ``n_followers`` at random and their formation.

    The spread keeps the density of the paper's seven followers in a 150 square,
    ``150 sqrt((n + 1) / 8)`` for radius-10 robots (scaled with the radius); the side holds
    that square with the default polygon (`formation.auto_radius`) centred anywhere in it,
    with 30 to spare on each side, and is at least the default 500. The geometry of
    ``benchmarks/scale.py``, and of Edit > Randomise's "grow the arena".
    """
    from .formation import auto_radius  # formation imports this module

    spread = 150.0 * math.sqrt((n_followers + 1) / 8.0) * (robot_radius / 10.0)
    side = max(500.0, 2.0 * (auto_radius(n_followers, robot_radius) + spread / 2.0) + 60.0)
    return spread, side


def random_scenario(
    n_followers: int,
    spread: float,
    rng: np.random.Generator,
    *,
    base: Scenario | None = None,
    min_separation: float | None = None,
    max_tries: int = 10_000,
    max_restarts: int = 5,
) -> Scenario:
    """A leader and ``n_followers`` placed uniformly in a ``spread``-sided square.

    The square is centred in the arena (the paper's spreads 100/150/200). Robots keep
    centres at least ``min_separation`` apart (default three radii, so that every LIDAR
    return is beyond the default minimum range); headings are uniform. Settings other than
    the robots come from ``base`` (default: `Scenario()`); the scenario's seed is drawn from
    ``rng`` so one generator decides everything.

    Placement is sequential rejection sampling. Early robots can leave no room for the
    rest (a dense square "jams"), so when one robot is rejected ``max_tries`` times in a
    row the placement starts again, up to ``max_restarts`` times (a feasible square rarely
    needs more than one restart: 9 followers in a 100-square take at most 2 in 200 seeds);
    a layout that cannot fit by area alone is refused at once.
    """
    base = base or Scenario()
    if isinstance(n_followers, bool) or not 1 <= n_followers <= MAX_FOLLOWERS:
        raise ScenarioError("followers", n_followers, f"must be in 1..{MAX_FOLLOWERS}")
    if isinstance(spread, bool) or not (math.isfinite(spread) and 0 < spread <= MAX_LENGTH):
        raise ScenarioError("spread", spread, f"must be a number in (0, {MAX_LENGTH:g}]")
    r = base.robot.radius
    sep = 3.0 * r if min_separation is None else float(min_separation)
    half = spread / 2.0
    w, h = base.arena.width, base.arena.height
    cx, cy = w / 2.0, h / 2.0
    lo_x, hi_x = max(r, cx - half), min(w - r, cx + half)
    lo_y, hi_y = max(r, cy - half), min(h - r, cy + half)
    # A square wider than the arena is cut to it: then the arena, not the spread, is what
    # is too small, and the message says so.
    cut = spread > min(w, h) - 2 * r
    value: Any
    if cut:
        where, value = "arena", f"{w:g} x {h:g}"
        why = f"(the spread {spread:g} is cut to the arena) "
    else:
        where, value, why = "spread", spread, ""
    if hi_x <= lo_x or hi_y <= lo_y:
        raise ScenarioError(where, value, f"{why}leaves no room for a robot")
    n_robots = n_followers + 1
    too_small = ScenarioError(
        where, value, f"{why}too small to place {n_robots} robots {sep:g} apart"
    )
    # Discs of radius sep/2 around the centres do not overlap and lie inside the box
    # grown by sep/2 on every side: their total area cannot exceed the grown box's.
    if n_robots * math.pi * (sep / 2.0) * (sep / 2.0) > (hi_x - lo_x + sep) * (hi_y - lo_y + sep):
        raise too_small
    placed: list[tuple[float, float]] = []
    tries = restarts = 0
    while len(placed) < n_robots:
        tries += 1
        if tries > max_tries:
            restarts += 1
            if restarts > max_restarts:
                raise too_small
            placed, tries = [], 0
            continue
        x, y = float(rng.uniform(lo_x, hi_x)), float(rng.uniform(lo_y, hi_y))
        if all(math.hypot(x - px, y - py) >= sep for px, py in placed):
            placed.append((x, y))
            tries = 0
    thetas = rng.uniform(-math.pi, math.pi, size=n_followers + 1)
    poses = [Pose(x, y, float(t)) for (x, y), t in zip(placed, thetas)]
    seed = int(rng.integers(0, 2**31 - 1))
    return validate(
        replace(
            base,
            leader=poses[0],
            followers=tuple(poses[1:]),
            seed=seed,
            name=f"random {n_followers} followers, spread {spread:g}",
        )
    )


#: Random obstacles are placed in the layout's square grown by this on every side.
OBSTACLE_REGION_MARGIN = 50.0
# The stream of a seed that random obstacles are drawn from (the robots use the seed itself,
# so a layout keeps its robots whatever the number of obstacles).
_OBSTACLE_STREAM = 0x0B57


def obstacle_rng(seed: int) -> np.random.Generator:
    """The generator random obstacles of layout seed ``seed`` are drawn from."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), _OBSTACLE_STREAM]))


def obstacle_gap(s: Scenario) -> float:
    """How far random obstacles keep from the walls and each other: a robot's width of
    passage, 2 (r + motion.safety_margin), plus 4."""
    return 2.0 * (s.robot.radius + s.motion.safety_margin) + 4.0


def obstacle_keep_gap(s: Scenario) -> float:
    """How far random obstacles keep from every robot's disc where it starts: r +
    motion.safety_margin + 2, a little more than routes keep (r + margin + 1). (From the
    formation's vertices, where robots stand at the end and others pass them, they keep
    `obstacle_gap`.)"""
    return s.robot.radius + s.motion.safety_margin + 2.0


def with_random_obstacles(
    s: Scenario, k: int, rng: np.random.Generator, spread: float | None = None
) -> Scenario:
    """``s`` with ``k`` random obstacles in place of its own (`obstacles.random_obstacles`):
    centres uniform in the square of side ``spread`` (default: the one holding the robots)
    grown by `OBSTACLE_REGION_MARGIN`, centred in the arena and cut to it; each
    `obstacle_gap` clear of the walls, the others and every formation vertex's disc, and
    `obstacle_keep_gap` of every robot's disc. A field that cannot be placed raises
    `ScenarioError` (path ``obstacles``)."""
    from .formation import FormationError, formation_goals
    from .obstacles import random_obstacles

    if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k <= MAX_OBSTACLES:
        raise ScenarioError("obstacles", k, f"must be a whole number in 0..{MAX_OBSTACLES}")
    s = replace(s, obstacles=())
    if k == 0:
        return s
    w, h = s.arena.width, s.arena.height
    xy = s.poses()[:, :2]
    if spread is None:
        spread = float(2.0 * np.max(np.abs(xy - [w / 2.0, h / 2.0])))
    half = spread / 2.0 + OBSTACLE_REGION_MARGIN
    region = (
        max(0.0, w / 2 - half),
        max(0.0, h / 2 - half),
        min(w, w / 2 + half),
        min(h, h / 2 + half),
    )
    try:
        goals = formation_goals(s)
    except FormationError:
        goals = np.zeros((0, 2))  # the run refuses the formation itself, with its reason
    keep = np.vstack((xy, goals))
    gaps = np.r_[np.full(len(xy), obstacle_keep_gap(s)), np.full(len(goals), obstacle_gap(s))]
    try:
        placed = random_obstacles(
            k,
            rng,
            w,
            h,
            keep,
            s.robot.radius,
            obstacle_gap(s),
            region=region,
            keep_gap=gaps,
        )
    except ValueError as exc:
        raise ScenarioError("obstacles", k, str(exc)) from None
    return validate(replace(s, obstacles=placed))
