"""The LIDAR sweep layer (eq. 9): every beam as one ``connect="pairs"`` curve.

A sweep starts at the robot's heading and goes anticlockwise; revealing the first
``beams`` beams replays it. Misses are drawn to the arena's edge (or the range limit,
whichever is nearer) so a 12 m range does not dwarf a 5 m arena.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtGui

from .layer import Layer
from .palette import robot_colour

Z_BEAMS = -20.0
Z_CURRENT = -19.0
Z_HITS = -18.0
FALLBACK_MISS_LENGTH = 300.0


def miss_lengths(
    origin: np.ndarray,
    directions: np.ndarray,
    bounds: tuple[float, float, float, float] | None,
    max_range: float,
) -> np.ndarray:
    """Visual length of missed beams: to the box ``bounds`` (x0, y0, x1, y1), at most the range.

    ``origin`` is (2,) and ``directions`` (k, 2) unit vectors; returns (k,).
    """
    if bounds is None:
        return np.full(len(directions), min(max_range, FALLBACK_MISS_LENGTH))
    x0, y0, x1, y1 = bounds
    lo = np.array([x0, y0]) - origin
    hi = np.array([x1, y1]) - origin
    with np.errstate(divide="ignore", invalid="ignore"):
        t_lo = lo / directions
        t_hi = hi / directions
    # The exit distance along each axis is the positive one of the two slab crossings.
    t_exit = np.where(directions > 0, t_hi, np.where(directions < 0, t_lo, np.inf))
    length = np.min(t_exit, axis=1)
    length = np.where(np.isfinite(length) & (length > 0), length, 0.0)
    return np.minimum(length, max_range)


def _arena_bounds(run: Any) -> tuple[float, float, float, float] | None:
    arena = getattr(getattr(run, "scenario", None), "arena", None)
    if arena is None:
        return None
    return (0.0, 0.0, float(arena.width), float(arena.height))


def _max_range(run: Any) -> float:
    lidar = getattr(getattr(run, "scenario", None), "lidar", None)
    return float(getattr(lidar, "max_range", FALLBACK_MISS_LENGTH))


# Most faint rays drawn at once when every robot's sweep is shown (see `_ray_arrays`).
MAX_RAYS = 3000


class BeamsLayer(Layer):
    """All robots' LIDAR sweeps: faint rays (one curve), the current beam, the returns so far.

    Items: ``rays`` (PlotCurveItem, pairs), ``current`` (PlotCurveItem, pairs) and
    ``hits`` (one ScatterPlotItem, coloured by the scanning robot).
    """

    def __init__(self, plot_item: pg.PlotItem, max_rays: int | None = MAX_RAYS) -> None:
        self._plot = plot_item
        self.max_rays = max_rays
        self.rays = pg.PlotCurveItem(connect="pairs", antialias=False)
        self.current = pg.PlotCurveItem(connect="pairs")
        self.hits = pg.ScatterPlotItem(size=4, pen=None, symbol="o", pxMode=True)
        for item, z in ((self.rays, Z_BEAMS), (self.current, Z_CURRENT), (self.hits, Z_HITS)):
            item.setZValue(z)
            plot_item.addItem(item, ignoreBounds=True)
        self._segments: list[np.ndarray] = []  # per robot (n_beams, 2, 2): origin, end
        self._hit_pos: list[np.ndarray] = []  # per robot (n_beams, 2), nan for misses
        self._hit_brush: list[QtGui.QBrush] = []
        self._n_beams = 0
        self._seg_bm: np.ndarray | None = None
        self._hit_bm: np.ndarray | None = None
        self._brushes = np.empty(0, dtype=object)
        self._hits_state: tuple[int | None, int] = (None, 0)
        self._robot: int | None = None
        self._beams = 0
        self._items = [self.rays, self.current, self.hits]
        self.set_run(None)

    # -- data -----------------------------------------------------------------------------

    def set_run(self, run: Any | None) -> None:
        """Take a run's scans; shows the complete sweep of all robots."""
        self._segments, self._hit_pos, self._hit_brush = [], [], []
        self._n_beams = 0
        self._seg_bm = self._hit_bm = None
        if run is not None and getattr(run, "scans", None):
            bounds = _arena_bounds(run)
            max_range = _max_range(run)
            for i, scan in enumerate(run.scans):
                seg, hit = self._scan_geometry(scan, bounds, max_range)
                self._segments.append(seg)
                self._hit_pos.append(hit)
                self._hit_brush.append(pg.mkBrush(robot_colour(i, 220)))
            self._n_beams = max(len(s) for s in self._segments)
            if all(len(s) == self._n_beams for s in self._segments):
                # Beam-major copies: "the first k beams of every robot" is one slice.
                self._seg_bm = np.stack(self._segments, axis=1)  # (beams, robots, 2, 2)
                self._hit_bm = np.stack(self._hit_pos, axis=1)  # (beams, robots, 2)
        self._brushes = np.empty(len(self._hit_brush), dtype=object)
        self._brushes[:] = self._hit_brush
        self._hits_state = (None, 0)
        self.show_sweep(None, self._n_beams)

    @staticmethod
    def _scan_geometry(
        scan: Any, bounds: tuple[float, float, float, float] | None, max_range: float
    ) -> tuple[np.ndarray, np.ndarray]:
        x, y, theta = (float(v) for v in scan.pose[:3])
        angles = np.asarray(scan.angles, dtype=float) + theta
        ranges = np.asarray(scan.ranges, dtype=float)
        directions = np.column_stack([np.cos(angles), np.sin(angles)])
        origin = np.array([x, y])
        hit = np.isfinite(ranges)
        length = np.where(hit, ranges, 0.0)
        if not hit.all():
            length[~hit] = miss_lengths(origin, directions[~hit], bounds, max_range)
        seg = np.empty((len(ranges), 2, 2))
        seg[:, 0] = origin
        seg[:, 1] = origin + directions * length[:, None]
        hit_pos = np.where(hit[:, None], seg[:, 1], np.nan)
        return seg, hit_pos

    @property
    def n_beams(self) -> int:
        """Beams in one sweep (0 without a run)."""
        return self._n_beams

    @property
    def n_robots(self) -> int:
        """Robots whose sweeps this layer holds."""
        return len(self._segments)

    def state(self) -> tuple[int | None, int]:
        """The sweep shown: (robot or None for all, beams revealed)."""
        return self._robot, self._beams

    # -- drawing --------------------------------------------------------------------------

    def show_sweep(self, robot: int | None, beams: int) -> None:
        """Reveal the first ``beams`` beams of ``robot``'s sweep (None: every robot's)."""
        if robot is not None and not 0 <= robot < len(self._segments):
            robot = None
        beams = int(min(max(beams, 0), self._n_beams))
        self._robot, self._beams = robot, beams
        if beams == 0 or not self._segments:
            self._clear(robot)
            return
        rays, current = self._ray_arrays(robot, beams)
        if robot is None:
            colour, cur_colour = QtGui.QColor(90, 100, 115, 40), QtGui.QColor(40, 40, 50, 200)
        else:
            colour, cur_colour = robot_colour(robot, 70), robot_colour(robot, 230)
        self.rays.setData(
            rays[:, 0],
            rays[:, 1],
            connect="pairs",
            pen=pg.mkPen(colour, width=1),
            skipFiniteCheck=True,
        )
        self.current.setData(
            current[:, 0],
            current[:, 1],
            connect="pairs",
            pen=pg.mkPen(cur_colour, width=2),
            skipFiniteCheck=True,
        )
        prev_robot, prev_beams = self._hits_state
        if prev_robot == robot and 0 < prev_beams <= beams:
            # A sweep playing forward only adds returns: append them, keep the others.
            if beams > prev_beams:
                pos, brushes = self._hit_arrays(robot, prev_beams, beams)
                if len(pos):
                    self.hits.addPoints(pos=pos, brush=brushes)
        else:
            pos, brushes = self._hit_arrays(robot, 0, beams)
            self.hits.setData(pos=pos, brush=brushes)
        self._hits_state = (robot, beams)

    def _ray_arrays(self, robot: int | None, beams: int) -> tuple[np.ndarray, np.ndarray]:
        """Rays (2 points per beam) and current beams of the first ``beams`` beams."""
        if robot is not None:
            seg = self._segments[robot]
            return seg[:beams].reshape(-1, 2), seg[beams - 1].reshape(-1, 2)
        if self._seg_bm is not None:
            # Every robot's sweep at once draws more rays than the arena has pixels to show
            # them; past the budget only every k-th beam's rays are drawn (returns, and the
            # current beams, are all shown), which keeps 50 robots near 60 frames/s.
            step = 1
            n_robots = self._seg_bm.shape[1]
            if self.max_rays and beams * n_robots > self.max_rays:
                step = math.ceil(beams * n_robots / self.max_rays)
            rays = self._seg_bm[:beams:step].reshape(-1, 2)
            return rays, self._seg_bm[beams - 1].reshape(-1, 2)
        rays = np.concatenate([s[:beams] for s in self._segments]).reshape(-1, 2)
        current = np.concatenate([s[beams - 1 : beams] for s in self._segments]).reshape(-1, 2)
        return rays, current

    def _hit_arrays(self, robot: int | None, lo: int, hi: int) -> tuple[np.ndarray, np.ndarray]:
        """Returns of beams lo..hi-1 (finite only) and their scanning robots' brushes."""
        if robot is not None:
            p = self._hit_pos[robot][lo:hi]
            p = p[np.isfinite(p[:, 0])]
            brushes = np.empty(len(p), dtype=object)
            brushes[:] = [self._hit_brush[robot]] * len(p)
            return p, brushes
        if self._hit_bm is not None:
            block = self._hit_bm[lo:hi]  # (k, robots, 2)
            ok = np.isfinite(block[:, :, 0])
            owner = np.broadcast_to(np.arange(block.shape[1]), ok.shape)[ok]
            return block[ok], self._brushes[owner]
        parts, owners = [], []
        for r, hp in enumerate(self._hit_pos):
            p = hp[lo:hi]
            p = p[np.isfinite(p[:, 0])]
            parts.append(p)
            owners.append(np.full(len(p), r))
        return np.concatenate(parts), self._brushes[np.concatenate(owners)]

    def _clear(self, robot: int | None = None) -> None:
        empty = np.empty(0)
        self.rays.setData(empty, empty, connect="pairs")
        self.current.setData(empty, empty, connect="pairs")
        self.hits.setData(pos=np.empty((0, 2)))
        self._hits_state = (robot, 0)

    def ray_data(self) -> tuple[np.ndarray, np.ndarray]:
        """The rays curve's x and y (two points per beam)."""
        x, y = self.rays.getData()
        return (np.empty(0), np.empty(0)) if x is None else (x, y)
