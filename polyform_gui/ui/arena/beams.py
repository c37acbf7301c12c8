"""The LIDAR sweep layer (eq. 9): every beam as one ``connect="pairs"`` curve.

A sweep starts at the robot's heading and goes anticlockwise; revealing the first
``beams`` beams replays it. Misses are drawn to the arena's edge (or the range limit,
whichever is nearer) so a 12 m range does not dwarf a 5 m arena.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
import pyqtgraph.functions as fn
from pyqtgraph.Qt.internals import PrimitiveArray
from PySide6 import QtCore, QtGui

from .layer import Layer
from .palette import robot_colour

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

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
HIT_SIZE_PX = 4.0


class HitsItem(pg.GraphicsObject):
    """The LIDAR returns revealed so far: round dots of a fixed pixel size, one colour per
    scanning robot.

    Each robot's returns are kept in beam order, so "the first ``beams`` beams" is a prefix
    of its array. A frame concatenates those prefixes and paints every dot in one
    ``drawPixmapFragments`` call from a small atlas of one pre-rendered dot per colour (how
    pyqtgraph's scatter paints, without the per-point records a scatter rebuilds on every
    change, which cost several milliseconds a frame with 50 robots).
    """

    def __init__(self, size_px: float = HIT_SIZE_PX) -> None:
        super().__init__()
        self._size = float(size_px)
        self._xy: list[np.ndarray] = []  # per robot (k, 2): its finite returns, beam order
        self._upto: list[np.ndarray] = []  # per robot: returns among its first b beams
        self._colours: list[QtGui.QColor] = []
        self._shown: list[int] = []  # returns drawn per robot
        self._drawn_xy = np.empty((0, 2))
        self._drawn_owner = np.empty(0, dtype=np.intp)
        self._rect = QtCore.QRectF()
        self._has_returns = False
        self._atlas: QtGui.QPixmap | None = None
        self._atlas_dpr = 0.0
        self._fragments = PrimitiveArray(QtGui.QPainter.PixmapFragment, 10)

    def set_returns(self, hit_pos: list[np.ndarray], colours: list[QtGui.QColor]) -> None:
        """Each robot's returns per beam (nan for a miss) and its colour; nothing shown."""
        self._xy, self._upto = [], []
        for hp in hit_pos:
            ok = np.isfinite(hp[:, 0])
            self._xy.append(np.ascontiguousarray(hp[ok], dtype=np.float64))
            self._upto.append(np.concatenate([[0], np.cumsum(ok)]))
        self._colours = list(colours)
        self._atlas = None
        self.prepareGeometryChange()
        every = [xy for xy in self._xy if len(xy)]
        self._has_returns = bool(every)  # a single return has a null (zero-size) rect
        if every:
            allxy = np.concatenate(every)
            lo, hi = allxy.min(axis=0), allxy.max(axis=0)
            self._rect = QtCore.QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        else:
            self._rect = QtCore.QRectF()
        self._shown = [-1] * len(self._xy)
        self.reveal(None, 0)

    def reveal(self, robot: int | None, beams: int) -> None:
        """Show the returns of the first ``beams`` beams of ``robot`` (None: every robot)."""
        shown = [
            int(upto[min(max(beams, 0), len(upto) - 1)]) if robot is None or r == robot else 0
            for r, upto in enumerate(self._upto)
        ]
        if shown == self._shown:
            return
        self._shown = shown
        parts = [xy[:k] for xy, k in zip(self._xy, shown) if k]
        self._drawn_xy = np.concatenate(parts) if parts else np.empty((0, 2))
        self._drawn_owner = np.repeat(np.arange(len(shown), dtype=np.intp), shown)
        self.update()

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """The dots drawn: their (x, y) and the index of the robot that scanned each."""
        return self._drawn_xy, self._drawn_owner

    def colours(self) -> list[QtGui.QColor]:
        """The colour of each robot's dots."""
        return list(self._colours)

    def __len__(self) -> int:
        """Number of dots drawn now (the returns revealed so far)."""
        return len(self._drawn_xy)

    def _dot_atlas(self, dpr: float) -> QtGui.QPixmap:
        """One antialiased dot per colour, side by side, at the screen's pixel ratio."""
        if self._atlas is None or self._atlas_dpr != dpr:
            cell = int(math.ceil((self._size + 2) * dpr))
            pix = QtGui.QPixmap(max(cell * len(self._colours), 1), cell)
            pix.fill(QtCore.Qt.GlobalColor.transparent)
            painter = QtGui.QPainter(pix)
            painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, True)
            painter.setPen(QtCore.Qt.PenStyle.NoPen)
            d = self._size * dpr
            for i, colour in enumerate(self._colours):
                painter.setBrush(QtGui.QBrush(colour))
                painter.drawEllipse(QtCore.QRectF(i * cell + (cell - d) / 2, (cell - d) / 2, d, d))
            painter.end()
            pix.setDevicePixelRatio(dpr)
            self._atlas, self._atlas_dpr = pix, dpr
        return self._atlas

    # -- QGraphicsItem --------------------------------------------------------------------

    def boundingRect(self) -> QtCore.QRectF:  # noqa: N802 - Qt's name
        """The extent of every return of the sweep (revealed or not), padded by the dot size in
        pixels at the current zoom; empty when there is no return."""
        if not self._has_returns:
            return QtCore.QRectF()
        # Dots are a few pixels wide whatever the zoom: pad by that many pixels.
        px = self.pixelLength(QtCore.QPointF(1.0, 0.0)) or 0.0
        py = self.pixelLength(QtCore.QPointF(0.0, 1.0)) or 0.0
        pad = self._size
        return self._rect.adjusted(-pad * px, -pad * py, pad * px, pad * py)

    def viewTransformChanged(self) -> None:  # noqa: N802 - pyqtgraph's name
        """Recompute the bounds on a zoom: their pixel padding is a different length in units."""
        self.prepareGeometryChange()  # the pixel padding changed with the zoom
        super().viewTransformChanged()

    def paint(self, painter: QtGui.QPainter, option: Any, widget: Any = None) -> None:
        """Stamp the revealed dots from a pixmap atlas, one cell per robot's colour, in device
        pixels; exports and SVG get one vector ellipse per dot instead."""
        n = len(self._drawn_xy)
        if n == 0:
            return
        export = getattr(self, "_exportOpts", False)
        engine = painter.paintEngine()
        if export is not False or (engine is not None and engine.type() == engine.Type.SVG):
            self._paint_vector(painter, export.get("resolutionScale", 1.0) if export else 1.0)
            return
        dpr = float(widget.devicePixelRatioF()) if widget is not None else 1.0
        atlas = self._dot_atlas(dpr)
        cell = atlas.height()
        xy = fn.transformCoordinates(painter.transform(), self._drawn_xy.T)
        xy = fn.clip_array(xy, -(2.0**30), 2.0**30)
        painter.resetTransform()
        self._fragments.resize(n)
        frags = self._fragments.ndarray()
        frags[:, 0:2] = xy.T  # the centre of each dot, in device pixels
        frags[:, 2] = self._drawn_owner * cell  # its colour's cell in the atlas
        frags[:, 3] = 0.0
        frags[:, 4:6] = cell
        frags[:, 6:10] = (1.0 / dpr, 1.0 / dpr, 0.0, 1.0)
        painter.drawPixmapFragments(*self._fragments.drawargs(), atlas)

    def _paint_vector(self, painter: QtGui.QPainter, scale: float) -> None:
        """Exports (SVG, or an image at another resolution): one ellipse per dot."""
        xy = fn.transformCoordinates(painter.transform(), self._drawn_xy.T).T
        painter.resetTransform()
        painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, True)
        painter.setPen(QtCore.Qt.PenStyle.NoPen)
        d = self._size * scale
        for r, colour in enumerate(self._colours):
            mine = xy[self._drawn_owner == r]
            if not len(mine):
                continue
            painter.setBrush(QtGui.QBrush(colour))
            for x, y in mine:
                painter.drawEllipse(QtCore.QRectF(x - d / 2, y - d / 2, d, d))


class BeamsLayer(Layer):
    """All robots' LIDAR sweeps: faint rays (one curve), the current beam, the returns so far.

    Items: ``rays`` (PlotCurveItem, pairs), ``current`` (PlotCurveItem, pairs) and
    ``hits`` (one `HitsItem`, coloured by the scanning robot).
    """

    def __init__(self, plot_item: pg.PlotItem, max_rays: int | None = MAX_RAYS) -> None:
        self._plot = plot_item
        self.max_rays = max_rays
        self.rays = pg.PlotCurveItem(connect="pairs", antialias=False)
        self.current = pg.PlotCurveItem(connect="pairs")
        self.hits = HitsItem()
        for item, z in ((self.rays, Z_BEAMS), (self.current, Z_CURRENT), (self.hits, Z_HITS)):
            item.setZValue(z)
            plot_item.addItem(item, ignoreBounds=True)
        self._segments: list[np.ndarray] = []  # per robot (n_beams, 2, 2): origin, end
        self._hit_pos: list[np.ndarray] = []  # per robot (n_beams, 2), nan for misses
        self._n_beams = 0
        self._seg_bm: np.ndarray | None = None
        self._robot: int | None = None
        self._beams = 0
        self._items = [self.rays, self.current, self.hits]
        self.set_run(None)

    # -- data -----------------------------------------------------------------------------

    def set_run(self, run: Run | None) -> None:
        """Take a run's scans; shows the complete sweep of all robots."""
        self._segments, self._hit_pos = [], []
        self._n_beams = 0
        self._seg_bm = None
        if run is not None and getattr(run, "scans", None):
            bounds = _arena_bounds(run)
            max_range = _max_range(run)
            for scan in run.scans:
                seg, hit = self._scan_geometry(scan, bounds, max_range)
                self._segments.append(seg)
                self._hit_pos.append(hit)
            self._n_beams = max(len(s) for s in self._segments)
            if all(len(s) == self._n_beams for s in self._segments):
                # Beam-major copy: "the first k beams of every robot" is one slice.
                self._seg_bm = np.stack(self._segments, axis=1)  # (beams, robots, 2, 2)
        self.hits.set_returns(
            self._hit_pos, [robot_colour(i, 220) for i in range(len(self._hit_pos))]
        )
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
        self.hits.reveal(robot, beams)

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

    def _clear(self, robot: int | None = None) -> None:
        empty = np.empty(0)
        self.rays.setData(empty, empty, connect="pairs")
        self.current.setData(empty, empty, connect="pairs")
        self.hits.reveal(robot, 0)

    def ray_data(self) -> tuple[np.ndarray, np.ndarray]:
        """The rays curve's x and y (two points per beam)."""
        x, y = self.rays.getData()
        return (np.empty(0), np.empty(0)) if x is None else (x, y)
