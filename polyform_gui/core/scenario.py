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

import json
import math
import os
import tempfile
import types
import typing
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields, is_dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from .lidar import LidarSpec
from .profiles import DEFAULT as DEFAULT_PROFILE
from .profiles import NAMES as PROFILES
from .profiles import field_tree, profile

FORMAT = "polyform-scenario"
VERSION = 1

ESTIMATORS = ("fit", "paper")
GUIDANCES = ("closed-loop", "open-loop")
LOCALIZATION_MODES = ("leader", "cooperative")
METHODS = ("least-power", "minimum-time", "cluster-matching", "greedy")
SOLVERS = ("heap", "exact")


class ScenarioError(ValueError):
    """A scenario that cannot be used; the message names the field path and the value."""

    def __init__(self, path: str, value: Any, reason: str, file: str = "") -> None:
        self.path = path
        self.value = value
        self.reason = reason
        self.file = file
        text = f"{path}: {reason} (got {_show(value)})" if path else reason
        super().__init__(f"{file}: {text}" if file else text)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


@dataclass(frozen=True)
class Pose:
    """A robot's pose: position and heading (radians, anticlockwise from +x)."""

    x: float
    y: float
    theta: float = 0.0

    def as_tuple(self) -> tuple[float, float, float]:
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
    """A regular polygon with one vertex per follower.

    ``centre`` None means the leader's position; ``radius`` None means automatic (see
    `polyform_gui.core.formation.auto_radius`).
    """

    shape: str = "polygon"
    radius: float | None = None
    rotation_deg: float = 0.0
    centre: tuple[float, float] | None = None


@dataclass(frozen=True)
class MotionSpec:
    """Execution and supervision (the paper's Step 4) settings.

    ``guidance``: ``"closed-loop"`` (the leader re-localises every follower at each sweep
    and steers it from its estimate) or ``"open-loop"`` (the plan driven blind from one
    localisation, then up to ``max_corrections`` correction rounds). ``lookahead`` is the
    pure-pursuit distance along the path; a follower more than ``replan_distance`` off its
    path is re-planned from its estimate.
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


@dataclass(frozen=True)
class LocalizationSpec:
    """How the leader places its followers once they are identified.

    ``"leader"``: from what involves the leader only (its sweep of each follower, and each
    follower's sweep of the leader). ``"cooperative"``: from every mutual sighting of any
    two robots, solved jointly (the A and B matrices of eqs. 10-11).
    """

    mode: str = "cooperative"


@dataclass(frozen=True)
class Scenario:
    """A leader, its followers, and every setting a run needs."""

    leader: Pose = field(default_factory=lambda: Pose(250.0, 250.0, 0.0))
    followers: tuple[Pose, ...] = ()
    arena: Arena = field(default_factory=Arena)
    robot: RobotGeometry = field(default_factory=RobotGeometry)
    lidar: LidarSpec = field(default_factory=LidarSpec)
    formation: FormationSpec = field(default_factory=FormationSpec)
    motion: MotionSpec = field(default_factory=MotionSpec)
    localization: LocalizationSpec = field(default_factory=LocalizationSpec)
    estimator: str = "fit"
    method: str = "least-power"
    solver: str = "heap"
    seed: int = 0
    name: str = ""
    profile: str = DEFAULT_PROFILE

    @property
    def n_followers(self) -> int:
        return len(self.followers)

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
        for axis, value, size in (("x", p.x, w), ("y", p.y, h)):
            if not (r <= value <= size - r):
                raise ScenarioError(
                    f"{name}.{axis}",
                    value,
                    f"robot is outside the arena (allowed {r:g}..{size - r:g} for radius {r:g})",
                )
    xy = np.array([(p.x, p.y) for _, p in named])
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    i, j = np.unravel_index(int(np.argmin(d)), d.shape)
    if d[i, j] < 2 * r:
        a, b = sorted((int(i), int(j)))
        raise ScenarioError(
            named[b][0],
            (named[b][1].x, named[b][1].y),
            f"overlaps {named[a][0]} (centres {d[i, j]:.3g} apart, need at least {2 * r:g})",
        )


def _positive(path: str, value: float, *, zero_ok: bool = False) -> None:
    if value < 0 or (value == 0 and not zero_ok):
        raise ScenarioError(path, value, "must be " + ("non-negative" if zero_ok else "positive"))


def validate(s: Scenario) -> Scenario:
    """Check a scenario's values and return it unchanged; raise `ScenarioError` otherwise."""
    _check_finite(s, "")
    for name in ("width", "height"):
        _positive(f"arena.{name}", getattr(s.arena, name))
    for name in ("radius", "wheel_radius", "axle_length", "max_wheel_speed"):
        _positive(f"robot.{name}", getattr(s.robot, name))
    _positive("robot.turn_radius", s.robot.turn_radius, zero_ok=True)
    lid = s.lidar
    _positive("lidar.step_deg", lid.step_deg)
    beams = 360.0 / lid.step_deg
    if abs(beams - round(beams)) > 1e-9:
        raise ScenarioError("lidar.step_deg", lid.step_deg, "must divide 360 degrees")
    _positive("lidar.min_range", lid.min_range, zero_ok=True)
    if lid.max_range <= lid.min_range:
        raise ScenarioError("lidar.max_range", lid.max_range, "must exceed lidar.min_range")
    _positive("lidar.noise_frac", lid.noise_frac, zero_ok=True)
    _positive("lidar.resolution", lid.resolution, zero_ok=True)
    if not 0.0 <= lid.dropout < 1.0:
        raise ScenarioError("lidar.dropout", lid.dropout, "must be in [0, 1)")
    _positive("lidar.rate_hz", lid.rate_hz)
    if s.formation.shape != "polygon":
        raise ScenarioError("formation.shape", s.formation.shape, "must be 'polygon'")
    if s.formation.radius is not None:
        _positive("formation.radius", s.formation.radius)
    m = s.motion
    for name in ("dt", "supervision_interval", "goal_tolerance", "time_limit"):
        _positive(f"motion.{name}", getattr(m, name))
    _positive("motion.safety_margin", m.safety_margin, zero_ok=True)
    if not 0 <= m.max_corrections <= 100:
        raise ScenarioError("motion.max_corrections", m.max_corrections, "must be in 0..100")
    for name in ("lookahead", "replan_distance"):
        _positive(f"motion.{name}", getattr(m, name))
    for name in ("travel", "turn"):
        _positive(
            f"robot.odometry_noise.{name}", getattr(s.robot.odometry_noise, name), zero_ok=True
        )
    for path, value, choices in (
        ("motion.guidance", m.guidance, GUIDANCES),
        ("localization.mode", s.localization.mode, LOCALIZATION_MODES),
    ):
        if value not in choices:
            raise ScenarioError(path, value, f"must be one of {', '.join(choices)}")
    from .plugins import method_names  # the built-in methods and installed plugins

    for name, allowed in (
        ("estimator", ESTIMATORS),
        ("method", method_names()),
        ("solver", SOLVERS),
        ("profile", PROFILES),
    ):
        if getattr(s, name) not in allowed:
            raise ScenarioError(name, getattr(s, name), f"must be one of {', '.join(allowed)}")
    if s.seed < 0:
        raise ScenarioError("seed", s.seed, "must be non-negative")
    if not s.followers:
        raise ScenarioError("followers", [], "needs at least 1 follower")
    _check_robots(s)
    return s


def _check_finite(obj: Any, path: str) -> None:
    if is_dataclass(obj):
        for f in fields(obj):
            _check_finite(getattr(obj, f.name), f"{path}.{f.name}" if path else f.name)
    elif isinstance(obj, tuple):
        for i, v in enumerate(obj):
            sub = f"{path}[{i}]"
            _check_finite(v, sub)
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise ScenarioError(path, obj, "must be a finite number")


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


def _convert(value: Any, hint: Any, path: str) -> Any:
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
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ScenarioError(path, value, "must be a number")
        out = float(value)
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


def from_dict(data: Any) -> Scenario:
    """Build and validate a scenario from its JSON form."""
    if not isinstance(data, Mapping):
        raise ScenarioError("(top level)", data, "must be a JSON object")
    if data.get("format") != FORMAT:
        raise ScenarioError("format", data.get("format"), f"must be {FORMAT!r}")
    if data.get("version") != VERSION:
        raise ScenarioError("version", data.get("version"), f"unsupported; this reads {VERSION}")
    body = {k: v for k, v in data.items() if k not in ("format", "version")}
    if "followers" not in body:
        raise ScenarioError("followers", None, "is missing")
    if "profile" in body:
        # The named profile's values stand in for the defaults; the file's own fields win.
        name = body["profile"]
        if not isinstance(name, str) or name not in PROFILES:
            raise ScenarioError("profile", name, f"must be one of {', '.join(PROFILES)}")
        body = _merge(field_tree(name), body)
    return validate(_from_mapping(body, Scenario, ""))


def _merge(base: Mapping[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    """``top`` over ``base``, objects merged key by key."""
    out = dict(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def dumps(s: Scenario) -> str:
    return json.dumps(to_dict(s), indent=2) + "\n"


def loads(text: str) -> Scenario:
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise ScenarioError(
            "", None, f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from None
    return from_dict(data)


def _reject_constant(name: str) -> float:
    # NaN and Infinity are not JSON; Python's parser would accept them silently.
    raise ScenarioError("", name, f"{name} is not a valid JSON number")


def load(path: str | os.PathLike[str]) -> Scenario:
    """Read a scenario file; every failure is a `ScenarioError` naming the file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError("", str(p), f"cannot read ({exc})", file=str(p)) from None
    try:
        return loads(text)
    except ScenarioError as exc:
        raise ScenarioError(exc.path, exc.value, exc.reason, file=str(p)) from None


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write to a temporary name in the same folder, then rename over the target."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent or ".")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
        publish(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def publish(tmp: str | os.PathLike[str], target: str | os.PathLike[str]) -> None:
    """Rename a finished temporary file over ``target``, with the usual permissions
    (``mkstemp`` makes owner-only files; the result should honour the umask)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, target)


def save(s: Scenario, path: str | os.PathLike[str]) -> None:
    atomic_write_text(path, dumps(validate(s)))


# --------------------------------------------------------------------------- overrides


def _parse_value(text: str) -> Any:
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except (json.JSONDecodeError, ScenarioError):
        return text


def apply_overrides(s: Scenario, overrides: Mapping[str, Any]) -> Scenario:
    """A copy of ``s`` with fields set by their dotted JSON paths.

    ``{"lidar.step_deg": "2", "followers.0.x": "120"}``; string values are parsed as JSON
    when they can be (so ``2`` is a number and ``null`` is None), else kept as strings.
    ``profile`` applies that profile's values first (`apply_profile`), then the others.
    """
    if "profile" in overrides:
        overrides = dict(overrides)
        s = apply_profile(s, str(overrides.pop("profile")))
    data = to_dict(s)
    for dotted, raw in overrides.items():
        value = _parse_value(raw) if isinstance(raw, str) else raw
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
                    raise ScenarioError(where, value, "is not a known field")
                if last:
                    node[key] = value
                else:
                    node = node[key]
            else:
                raise ScenarioError(where, value, "is not a known field")
    return from_dict(data)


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
    if n_followers < 1:
        raise ScenarioError("n_followers", n_followers, "needs at least 1 follower")
    r = base.robot.radius
    sep = 3.0 * r if min_separation is None else float(min_separation)
    half = spread / 2.0
    cx, cy = base.arena.width / 2.0, base.arena.height / 2.0
    lo_x, hi_x = max(r, cx - half), min(base.arena.width - r, cx + half)
    lo_y, hi_y = max(r, cy - half), min(base.arena.height - r, cy + half)
    if not spread > 0 or hi_x <= lo_x or hi_y <= lo_y:
        raise ScenarioError("spread", spread, "leaves no room for a robot")
    n_robots = n_followers + 1
    too_small = ScenarioError(
        "spread", spread, f"too small to place {n_robots} robots {sep:g} apart"
    )
    # Discs of radius sep/2 around the centres do not overlap and lie inside the box
    # grown by sep/2 on every side: their total area cannot exceed the grown box's.
    if n_robots * math.pi * (sep / 2.0) ** 2 > (hi_x - lo_x + sep) * (hi_y - lo_y + sep):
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
