"""Simulated RP LIDAR (eq. 9): a 360-degree sweep from the robot's heading, anticlockwise.

`sweep_all` scans every robot of a world in one vectorised pass: all beams of all robots
against all other robots' discs and the four arena walls, by broadcasting (chunked so
the temporaries stay small). The measurement model, in order: true range to the first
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

from .errors import ScenarioError
from .geometry import TWO_PI, arena_walls, as_rows, ray_segment_distance

if TYPE_CHECKING:
    from .obstacles import ObstacleField

#: target codes in `Scan.target`
NO_RETURN = -1
WALL = -2
OBSTACLE = -3

# Elements of one (robots x beams x robots) temporary; bounds memory per chunk (~16 MB).
_CHUNK_ELEMENTS = 2_000_000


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
        return int(round(360.0 / self.step_deg))

    @property
    def step_rad(self) -> float:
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
        return int(self.ranges.shape[0])

    @property
    def step_rad(self) -> float:
        return TWO_PI / self.n_beams

    def points_local(self) -> NDArray[np.float64]:
        """Hit points of the finite returns in the robot's own frame (eqs. 12-13), (k, 2)."""
        ok = np.isfinite(self.ranges)
        r, a = self.ranges[ok], self.angles[ok]
        return np.column_stack((r * np.cos(a), r * np.sin(a)))

    def points(self) -> NDArray[np.float64]:
        """Hit points of the finite returns in the arena frame, (k, 2)."""
        x, y, th = self.pose
        ok = np.isfinite(self.ranges)
        r, a = self.ranges[ok], self.angles[ok] + th
        return np.column_stack((x + r * np.cos(a), y + r * np.sin(a)))


def _as_poses(poses: ArrayLike) -> NDArray[np.float64]:
    return as_rows(poses, 3, "poses")


def _box_exit(
    o: NDArray[np.float64], u: NDArray[np.float64], arena: tuple[float, float]
) -> NDArray[np.float64]:
    """Distance from points inside [0, W] x [0, H] to the walls along u (slab method);
    nan for origins outside the arena, which need the general segment test."""
    w, h = float(arena[0]), float(arena[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(
            u[:, 0] > 0, (w - o[:, 0]) / u[:, 0], np.where(u[:, 0] < 0, -o[:, 0] / u[:, 0], np.inf)
        )
        ty = np.where(
            u[:, 1] > 0, (h - o[:, 1]) / u[:, 1], np.where(u[:, 1] < 0, -o[:, 1] / u[:, 1], np.inf)
        )
    t = np.minimum(tx, ty)
    inside = (o[:, 0] >= 0) & (o[:, 0] <= w) & (o[:, 1] >= 0) & (o[:, 1] <= h)
    return np.where(inside, t, np.nan)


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
    """
    p = _as_poses(poses)
    n = p.shape[0]
    idx = np.arange(n) if rows is None else np.asarray(rows, dtype=int).reshape(-1)
    local = spec.angles
    nb = local.shape[0]
    step = TWO_PI / nb
    centres = p[:, :2]
    wa, wb = arena_walls(*arena)
    out_r = np.empty((idx.shape[0], nb))
    out_t = np.empty((idx.shape[0], nb), dtype=np.int64)
    r2 = float(radius) ** 2
    chunk = max(1, _CHUNK_ELEMENTS // (8 * max(n, 1)))
    for s in range(0, idx.shape[0], chunk):
        rows_c = idx[s : s + chunk]
        m = rows_c.shape[0]
        # walls: every beam against the 4 segments
        ang = p[rows_c, 2:3] + local[None, :]  # (m, nb)
        o = np.repeat(centres[rows_c], nb, axis=0)
        u = np.column_stack((np.cos(ang).reshape(-1), np.sin(ang).reshape(-1)))
        rng_flat = _box_exit(o, u, arena)
        outside = ~np.isfinite(rng_flat)
        if outside.any():  # a robot outside the arena: the general ray-segment test
            rng_flat[outside] = ray_segment_distance(o[outside], u[outside], wa, wb).min(axis=1)
        tgt_flat = np.where(np.isfinite(rng_flat), WALL, NO_RETURN).astype(np.int64)
        if obstacles is not None and not obstacles.empty:
            t_obs = obstacle_ranges(o, u, obstacles)
            closer = t_obs < rng_flat
            rng_flat[closer] = t_obs[closer]
            tgt_flat[closer] = OBSTACLE
        # discs: only the beams that can reach each one
        rel = centres[None, :, :] - centres[rows_c, None, :]  # (m, n, 2)
        c2 = np.einsum("mkd,mkd->mk", rel, rel) - r2
        c2[np.arange(m), rows_c] = -1.0  # own disc: origin "inside", never hit
        ii, jj = np.nonzero(c2 > 0.0)
        if ii.size:
            D = np.sqrt(c2[ii, jj] + r2)
            rx, ry = rel[ii, jj, 0], rel[ii, jj, 1]
            bearing = np.arctan2(ry, rx) - p[rows_c[ii], 2]
            half = np.arcsin(np.minimum(1.0, radius / D)) + 1e-9
            k_lo = np.ceil((bearing - half) / step).astype(np.int64)
            cnt = np.floor((bearing + half) / step).astype(np.int64) - k_lo + 1
            cnt = np.clip(cnt, 0, nb)
            pair = np.repeat(np.arange(ii.size), cnt)
            first = np.repeat(np.cumsum(cnt) - cnt, cnt)
            k = (k_lo[pair] + np.arange(pair.size) - first) % nb
            a = p[rows_c[ii[pair]], 2] + local[k]
            ux, uy = np.cos(a), np.sin(a)
            b = ux * rx[pair] + uy * ry[pair]
            cc = c2[ii[pair], jj[pair]]
            disc = b * b - cc
            hit = (disc >= 0.0) & (b > 0.0)
            t = np.full(b.shape, np.inf)
            np.divide(cc, b + np.sqrt(np.where(hit, disc, 0.0)), out=t, where=hit)
            row = ii[pair] * nb + k
            keep = np.isfinite(t)
            row, t, who = row[keep], t[keep], jj[pair][keep]
            order = np.lexsort((t, row))  # nearest disc first within each beam
            row, t, who = row[order], t[order], who[order]
            lead = np.ones(row.shape, dtype=bool)
            lead[1:] = row[1:] != row[:-1]
            row, t, who = row[lead], t[lead], who[lead]
            closer = t <= rng_flat[row]
            rng_flat[row[closer]] = t[closer]
            tgt_flat[row[closer]] = who[closer]
        out_r[s : s + m] = rng_flat.reshape(m, nb)
        out_t[s : s + m] = tgt_flat.reshape(m, nb)
    return out_r, out_t


def obstacle_ranges(
    origins: NDArray[np.float64], directions: NDArray[np.float64], obstacles: ObstacleField
) -> NDArray[np.float64]:
    """Distance along each ray (origins, unit directions: (M, 2)) to the nearest obstacle:
    circles by the ray-disc formula of `geometry.ray_disc_distance` (a ray starting inside
    a circle sees nothing of it), edges by `geometry.ray_segment_distance`; inf if none."""
    t = np.full(origins.shape[0], np.inf)
    if len(obstacles.circles):
        c = obstacles.circles
        rel = c[None, :, :2] - origins[:, None, :]  # (M, K, 2)
        b = rel[..., 0] * directions[:, 0:1] + rel[..., 1] * directions[:, 1:2]
        c2 = (rel * rel).sum(axis=2) - c[None, :, 2] ** 2
        disc = b * b - c2
        hit = (disc >= 0.0) & (c2 > 0.0) & (b > 0.0)
        tc = np.full(b.shape, np.inf)
        np.divide(c2, b + np.sqrt(np.where(hit, disc, 0.0)), out=tc, where=hit)
        t = np.minimum(t, tc.min(axis=1))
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
