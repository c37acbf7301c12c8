"""Simulated RP LIDAR (eq. 9): a 360-degree sweep from the robot's heading, anticlockwise.

`sweep_all` scans every robot of a world in one pass: all beams of all robots against
the four arena walls and, for each other robot's disc, the few beams that can reach it
(compiled loops in `_lidar`). The measurement model, in order: true range to the first
obstacle; Gaussian noise with standard deviation ``noise_frac * range``; rounding to
``resolution``; readings outside [min_range, max_range] are lost; each remaining return is
lost with probability ``dropout``. "Lost" means inf, as an RP LIDAR reports no return.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _lidar, libm
from .errors import ScenarioError
from .geometry import TWO_PI, arena_walls, as_rows, ray_disc_distance, ray_segment_distance

if TYPE_CHECKING:
    from .obstacles import ObstacleField

#: target codes in `Scan.target`
NO_RETURN = -1
WALL = -2
OBSTACLE = -3


@dataclass(frozen=True)
class LidarSpec:
    """What one robot's RP LIDAR is. Distances are in arena units (1 unit = 1 cm).

    Defaults model the RPLIDAR A1 datasheet: 1 degree resolution at 5.5 Hz, range
    0.15-12 m, range noise about 1 % of the range.
    """

    step_deg: float = 1.0
    min_range: float = 15.0
    max_range: float = 1200.0
    noise_frac: float = 0.01
    resolution: float = 0.0
    dropout: float = 0.0
    rate_hz: float = 5.5

    @property
    def n_beams(self) -> int:
        """Beams per sweep: 360 degrees over ``step_deg``, rounded to an integer."""
        return int(round(360.0 / self.step_deg))

    @property
    def step_rad(self) -> float:
        """The angle between neighbouring beams, in radians."""
        return math.radians(self.step_deg)

    @property
    def angles(self) -> NDArray[np.float64]:
        """Beam angles in the robot frame (eq. 9): beam k at k * step from the heading."""
        return np.arange(self.n_beams, dtype=np.float64) * self.step_rad

    def validate(self) -> LidarSpec:
        """Return self if every field makes sense, else raise `ScenarioError` naming the
        field (``lidar.step_deg: must divide 360 degrees (got 7.0)``)."""
        problem = lidar_problem(self)
        if problem is not None:
            name, value, reason = problem
            raise ScenarioError(f"lidar.{name}", value, reason)
        return self


#: The finest step allowed: 3600 beams per sweep bounds every sweep's memory and time.
MIN_STEP_DEG = 0.1
#: The longest range allowed, in arena units (1 km); the arena's limit is the same.
MAX_RANGE = 100_000.0
#: Sweeps per second allowed (a sweep takes 1 / rate_hz of simulated time).
RATE_HZ_RANGE = (0.1, 1000.0)


def lidar_problem(spec: LidarSpec) -> tuple[str, object, str] | None:
    """The first field of ``spec`` that cannot be used, as (field, value, reason), or None.

    The one place the LIDAR spec is checked: `LidarSpec.validate` and scenario validation
    both report what this returns.
    """
    for name in (
        "step_deg",
        "min_range",
        "max_range",
        "noise_frac",
        "resolution",
        "dropout",
        "rate_hz",
    ):
        value = getattr(spec, name)
        if isinstance(value, bool) or not isinstance(value, int | float):
            return name, value, "must be a number"
        if not math.isfinite(value):
            return name, value, "must be a finite number"
    if not spec.step_deg > 0:
        return "step_deg", spec.step_deg, "must be positive"
    if spec.step_deg < MIN_STEP_DEG:
        return (
            "step_deg",
            spec.step_deg,
            f"must be at least {MIN_STEP_DEG:g} (at most {round(360 / MIN_STEP_DEG)} beams "
            "per sweep)",
        )
    if spec.step_deg > 360.0:  # not one beam a sweep
        return "step_deg", spec.step_deg, "must divide 360 degrees (at most 360)"
    beams = 360.0 / spec.step_deg
    if abs(beams - round(beams)) > 1e-9:
        return "step_deg", spec.step_deg, "must divide 360 degrees"
    if spec.min_range < 0:
        return "min_range", spec.min_range, "must be non-negative"
    if not spec.max_range > spec.min_range:
        return "max_range", spec.max_range, "must exceed lidar.min_range"
    if spec.max_range > MAX_RANGE:
        return "max_range", spec.max_range, f"must be at most {MAX_RANGE:g}"
    if spec.noise_frac < 0:
        return "noise_frac", spec.noise_frac, "must be non-negative"
    if spec.noise_frac > 1:
        return "noise_frac", spec.noise_frac, "must be at most 1"
    if spec.resolution < 0:
        return "resolution", spec.resolution, "must be non-negative"
    if spec.resolution > MAX_RANGE:
        return "resolution", spec.resolution, f"must be at most {MAX_RANGE:g}"
    if not 0.0 <= spec.dropout < 1.0:
        return "dropout", spec.dropout, "must be in [0, 1)"
    lo, hi = RATE_HZ_RANGE
    if not lo <= spec.rate_hz <= hi:
        return "rate_hz", spec.rate_hz, f"must be in {lo:g}..{hi:g}"
    return None


@dataclass(frozen=True, eq=False)
class Scan:
    """One robot's sweep (eq. 9): ranges per beam in the robot frame.

    ``target`` is the ground truth per beam (-1 no return, -2 wall, j >= 0 robot j). It is
    for display and tests only: the localiser never reads it. ``pose`` is the scanning
    robot's true pose, for display; the localiser reads it only for the leader.
    """

    angles: NDArray[np.float64]
    ranges: NDArray[np.float64]
    target: NDArray[np.int64]
    pose: tuple[float, float, float]

    @property
    def n_beams(self) -> int:
        """Number of beams in this sweep (the length of ``ranges``)."""
        return int(self.ranges.shape[0])

    @property
    def step_rad(self) -> float:
        """The angle between neighbouring beams, in radians: 2 pi over `n_beams`."""
        return TWO_PI / self.n_beams

    def points_local(self) -> NDArray[np.float64]:
        """Hit points of the finite returns in the robot's own frame (eqs. 12-13), (k, 2)."""
        ok = np.isfinite(self.ranges)
        r, a = self.ranges[ok], self.angles[ok]
        return np.column_stack((r * libm.cos(a), r * libm.sin(a)))

    def points(self) -> NDArray[np.float64]:
        """Hit points of the finite returns in the arena frame, (k, 2)."""
        x, y, th = self.pose
        ok = np.isfinite(self.ranges)
        r, a = self.ranges[ok], self.angles[ok] + th
        return np.column_stack((x + r * libm.cos(a), y + r * libm.sin(a)))


def _as_poses(poses: ArrayLike) -> NDArray[np.float64]:
    return as_rows(poses, 3, "poses")


def true_ranges(
    poses: ArrayLike,
    radius: float,
    spec: LidarSpec,
    arena: tuple[float, float],
    rows: ArrayLike | None = None,
    obstacles: ObstacleField | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Noise-free range to the first obstacle and what it is, for the robots in ``rows``.

    Returns (ranges, target), each (len(rows), n_beams); target is -2 for a wall, -3 for
    one of ``obstacles`` (circles, and every polygon edge and segment, all exact), j for
    robot j, -1 when nothing is hit (only possible outside a closed arena).

    A disc at distance D can only be hit by the beams within asin(r / D) of its bearing,
    so instead of every beam against every disc (n_beams x n per robot) only those beams
    are intersected: a few per pair instead of hundreds. The ray-disc formula is the one
    of `geometry.ray_disc_distance`; the index window is padded and the exact test decides.
    The walls and discs are `_lidar.box_exit` and `_lidar.cast_discs`.
    """
    p = np.ascontiguousarray(_as_poses(poses))
    n = p.shape[0]
    idx = np.arange(n) if rows is None else np.asarray(rows, dtype=np.int64).reshape(-1)
    local = np.ascontiguousarray(spec.angles, dtype=np.float64)
    out_r, cos_a, sin_a = _lidar.box_exit(p, idx, local, float(arena[0]), float(arena[1]))
    outside = ~np.isfinite(out_r)
    if outside.any():  # a robot outside the arena: the general ray-segment test
        wa, wb = arena_walls(*arena)
        ang = p[idx, 2:3] + local[None, :]
        o = np.broadcast_to(p[idx, None, :2], ang.shape + (2,))[outside]
        u = np.column_stack((libm.cos(ang[outside]), libm.sin(ang[outside])))
        out_r[outside] = ray_segment_distance(o, u, wa, wb).min(axis=1)
    out_t = np.where(np.isfinite(out_r), WALL, NO_RETURN).astype(np.int64)
    if obstacles is not None and not obstacles.empty:
        ang = p[idx, 2:3] + local[None, :]
        o = np.repeat(p[idx, :2], local.shape[0], axis=0)
        u = np.column_stack((libm.cos(ang).reshape(-1), libm.sin(ang).reshape(-1)))
        t_obs = obstacle_ranges(o, u, obstacles).reshape(out_r.shape)
        closer = t_obs < out_r
        out_r[closer] = t_obs[closer]
        out_t[closer] = OBSTACLE
    _lidar.cast_discs(p, idx, local, float(radius), out_r, out_t, cos_a, sin_a)
    return out_r, out_t


def obstacle_ranges(
    origins: NDArray[np.float64], directions: NDArray[np.float64], obstacles: ObstacleField
) -> NDArray[np.float64]:
    """Distance along each ray (origins, unit directions: (M, 2)) to the nearest obstacle:
    circles by `geometry.ray_disc_distance` (a ray starting inside a circle sees nothing
    of it), edges by `geometry.ray_segment_distance`; inf if none."""
    t = np.full(origins.shape[0], np.inf)
    if len(obstacles.circles):
        c = obstacles.circles
        t = np.minimum(t, ray_disc_distance(origins, directions, c[:, :2], c[:, 2]).min(axis=1))
    if len(obstacles.segments):
        seg = obstacles.segments
        ts = ray_segment_distance(origins, directions, seg[:, :2], seg[:, 2:])
        t = np.minimum(t, ts.min(axis=1))
    return t


def measure(
    ranges: NDArray[np.float64], spec: LidarSpec, rng: np.random.Generator
) -> NDArray[np.float64]:
    """Apply the sensor model to true ranges: noise, rounding, range window, dropout.

    Draws only what the spec needs, so with noise_frac = dropout = 0 ``rng`` is untouched.
    """
    r = np.array(ranges, dtype=float)
    finite = np.isfinite(r)
    if spec.noise_frac > 0:
        z = rng.standard_normal(r.shape)
        r = np.where(finite, r + spec.noise_frac * np.where(finite, r, 0.0) * z, r)
    if spec.resolution > 0:
        with np.errstate(invalid="ignore"):
            r = np.where(finite, np.round(r / spec.resolution) * spec.resolution, r)
    r[(r < spec.min_range) | (r > spec.max_range)] = np.inf
    if spec.dropout > 0:
        r[rng.random(r.shape) < spec.dropout] = np.inf
    return r


def sweep_all(
    poses: ArrayLike,
    radius: float,
    spec: LidarSpec,
    arena: tuple[float, float],
    rng: np.random.Generator,
    obstacles: ObstacleField | None = None,
) -> list[Scan]:
    """Every robot's sweep (eq. 9) in one vectorised pass; robot i's scan is element i."""
    spec.validate()
    p = _as_poses(poses)
    true_r, tgt = true_ranges(p, radius, spec, arena, obstacles=obstacles)
    meas = measure(true_r, spec, rng)
    tgt = np.where(np.isfinite(meas), tgt, NO_RETURN)
    angles = spec.angles
    return [
        Scan(
            angles=angles.copy(),
            ranges=meas[i],
            target=tgt[i],
            pose=(float(p[i, 0]), float(p[i, 1]), float(p[i, 2])),
        )
        for i in range(p.shape[0])
    ]


def sweep_one(
    poses: ArrayLike,
    index: int,
    radius: float,
    spec: LidarSpec,
    arena: tuple[float, float],
    rng: np.random.Generator,
    obstacles: ObstacleField | None = None,
) -> Scan:
    """Robot ``index``'s sweep among all ``poses`` (the others block its beams)."""
    spec.validate()
    p = _as_poses(poses)
    if not 0 <= index < p.shape[0]:
        raise IndexError(f"robot index {index} out of range for {p.shape[0]} robots")
    true_r, tgt = true_ranges(p, radius, spec, arena, rows=[index], obstacles=obstacles)
    meas = measure(true_r[0], spec, rng)
    return Scan(
        angles=spec.angles,
        ranges=meas,
        target=np.where(np.isfinite(meas), tgt[0], NO_RETURN),
        pose=(float(p[index, 0]), float(p[index, 1]), float(p[index, 2])),
    )
