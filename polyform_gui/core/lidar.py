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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .geometry import TWO_PI, arena_walls, ray_segment_distance

#: target codes in `Scan.target`
NO_RETURN = -1
WALL = -2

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
        return np.arange(self.n_beams) * self.step_rad

    def validate(self) -> LidarSpec:
        """Return self if every field makes sense, else raise ValueError naming the field."""

        def bad(name: str, why: str) -> ValueError:
            return ValueError(f"lidar.{name} = {getattr(self, name)!r}: {why}")

        for name in ("step_deg", "min_range", "max_range", "noise_frac", "resolution"):
            if not math.isfinite(getattr(self, name)):
                raise bad(name, "must be finite")
        if not self.step_deg > 0:
            raise bad("step_deg", "must be positive")
        beams = 360.0 / self.step_deg
        if abs(beams - round(beams)) > 1e-9:
            raise bad("step_deg", "must divide 360 degrees")
        if self.min_range < 0:
            raise bad("min_range", "must be >= 0")
        if not self.max_range > self.min_range:
            raise bad("max_range", "must exceed min_range")
        if self.noise_frac < 0:
            raise bad("noise_frac", "must be >= 0")
        if self.resolution < 0:
            raise bad("resolution", "must be >= 0")
        if not 0.0 <= self.dropout < 1.0:
            raise bad("dropout", "must be in [0, 1)")
        if not self.rate_hz > 0:
            raise bad("rate_hz", "must be positive")
        return self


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
    p = np.asarray(poses, dtype=float)
    if p.ndim == 1 and p.shape[0] == 3:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"poses must have shape (n, 3), got {p.shape}")
    return p


def true_ranges(
    poses: ArrayLike,
    radius: float,
    spec: LidarSpec,
    arena: tuple[float, float],
    rows: ArrayLike | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Noise-free range to the first obstacle and what it is, for the robots in ``rows``.

    Returns (ranges, target), each (len(rows), n_beams); target is -2 for a wall, j for
    robot j, -1 when nothing is hit (only possible outside a closed arena).
    """
    p = _as_poses(poses)
    n = p.shape[0]
    idx = np.arange(n) if rows is None else np.asarray(rows, dtype=int).reshape(-1)
    local = spec.angles
    nb = local.shape[0]
    centres = p[:, :2]
    wa, wb = arena_walls(*arena)
    out_r = np.empty((idx.shape[0], nb))
    out_t = np.empty((idx.shape[0], nb), dtype=np.int64)
    per_row = nb * max(n, 1)
    chunk = max(1, _CHUNK_ELEMENTS // per_row)
    r2 = float(radius) ** 2
    for s in range(0, idx.shape[0], chunk):
        rows_c = idx[s : s + chunk]
        m = rows_c.shape[0]
        ang = p[rows_c, 2:3] + local[None, :]  # (m, nb)
        ux, uy = np.cos(ang), np.sin(ang)
        # One relative vector per (scanner, disc) pair, shared by all beams of the scanner.
        rel = centres[None, :, :] - centres[rows_c, None, :]  # (m, n, 2)
        c2 = np.einsum("mkd,mkd->mk", rel, rel) - r2  # (m, n)
        c2[np.arange(m), rows_c] = -1.0  # own disc: origin "inside", never hit
        b = ux[:, :, None] * rel[:, None, :, 0] + uy[:, :, None] * rel[:, None, :, 1]
        disc = b * b - c2[:, None, :]
        hit = (disc >= 0.0) & (c2[:, None, :] > 0.0) & (b > 0.0)
        t = np.full(b.shape, np.inf)
        np.divide(c2[:, None, :], b + np.sqrt(np.where(hit, disc, 0.0)), out=t, where=hit)
        # Walls: the generic ray-segment test on the flattened beams (only 4 segments).
        o = np.repeat(centres[rows_c], nb, axis=0)
        u = np.column_stack((ux.reshape(-1), uy.reshape(-1)))
        tw = ray_segment_distance(o, u, wa, wb).min(axis=1).reshape(m, nb)
        j = np.argmin(t, axis=2) if n else np.zeros((m, nb), dtype=int)
        td = np.take_along_axis(t, j[:, :, None], axis=2)[:, :, 0] if n else tw + np.inf
        disc_first = td <= tw
        rng_ = np.where(disc_first, td, tw)
        tgt = np.where(disc_first, j, WALL)
        tgt = np.where(np.isfinite(rng_), tgt, NO_RETURN)
        out_r[s : s + m] = rng_
        out_t[s : s + m] = tgt
    return out_r, out_t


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
) -> list[Scan]:
    """Every robot's sweep (eq. 9) in one vectorised pass; robot i's scan is element i."""
    spec.validate()
    p = _as_poses(poses)
    true_r, tgt = true_ranges(p, radius, spec, arena)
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
) -> Scan:
    """Robot ``index``'s sweep among all ``poses`` (the others block its beams)."""
    spec.validate()
    p = _as_poses(poses)
    if not 0 <= index < p.shape[0]:
        raise IndexError(f"robot index {index} out of range for {p.shape[0]} robots")
    true_r, tgt = true_ranges(p, radius, spec, arena, rows=[index])
    meas = measure(true_r[0], spec, rng)
    return Scan(
        angles=spec.angles,
        ranges=meas,
        target=np.where(np.isfinite(meas), tgt[0], NO_RETURN),
        pose=(float(p[index, 0]), float(p[index, 1]), float(p[index, 2])),
    )
