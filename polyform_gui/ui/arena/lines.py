"""Lines in their robots' colours, many robots to one graphics item."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import pyqtgraph as pg
import pyqtgraph.functions as fn
from PySide6 import QtCore, QtGui

from .palette import robot_colour


class ColouredPolylines(pg.GraphicsObject):
    """One polyline per robot, each with its own pen, painted by one item.

    A curve item has one pen, so trails in their robots' colours would otherwise take one
    item per robot; this keeps the layer at one item and builds each path only when the
    data change (not on every repaint).
    """

    def __init__(
        self,
        width: float = 2.0,
        alpha: int = 220,
        style: QtCore.Qt.PenStyle = QtCore.Qt.PenStyle.SolidLine,
    ) -> None:
        super().__init__()
        self._width = width
        self._alpha = alpha
        self._style = style
        self._paths: list[QtGui.QPainterPath] = []
        self._pens: dict[int, QtGui.QPen] = {}
        self._owners: list[int] = []
        self._lines: list[np.ndarray] = []
        self._rect = QtCore.QRectF()
        self._growing: np.ndarray | None = None  # set_growing's samples
        self._kept = 0
        self._tails = np.empty((0, 4))  # per robot: last kept sample -> the tail point

    def pen(self, robot: int) -> QtGui.QPen:
        """The pen robot ``robot``'s line is drawn with (its colour, this item's style)."""
        if robot not in self._pens:
            pen = QtGui.QPen(robot_colour(robot, self._alpha), self._width)
            pen.setCosmetic(True)
            pen.setStyle(self._style)
            self._pens[robot] = pen
        return self._pens[robot]

    def set_lines(self, lines: Sequence[np.ndarray], owners: Iterable[int]) -> None:
        """One (k, 2) polyline per robot in ``owners``, in that robot's colour; NaN rows
        break a line."""
        self.prepareGeometryChange()
        self._growing = None
        self._lines = [np.asarray(line, dtype=float).reshape(-1, 2) for line in lines]
        self._owners = [int(i) for i in owners]
        self._paths = []
        for line in self._lines:
            good = np.isfinite(line).all(axis=1)
            if good.sum() < 2:
                self._paths.append(QtGui.QPainterPath())
                continue
            self._paths.append(fn.arrayToQPath(line[:, 0], line[:, 1], connect="finite"))
        finite = np.concatenate(self._lines) if self._lines else np.empty((0, 2))
        finite = finite[np.isfinite(finite).all(axis=1)]
        if len(finite):
            lo, hi = finite.min(axis=0), finite.max(axis=0)
            self._rect = QtCore.QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        else:
            self._rect = QtCore.QRectF()
        self.update()

    def set_growing(
        self, samples: np.ndarray, kept: int, tail: np.ndarray, restart: bool = False
    ) -> None:
        """Lines that grow as a playback goes on: robot r's is its first ``kept`` rows of
        ``samples`` (robots, samples, 2), then ``tail[r]``. Moving forward only extends
        the paths made so far (a playback frame adds a point or two per robot instead of
        building every path again); going back, or ``restart``, builds them anew."""
        n = len(samples)
        kept = max(int(kept), 1)
        if restart or kept < self._kept or len(self._paths) != n or self._growing is None:
            self._paths = []
            for line in samples[:, :kept]:
                path = QtGui.QPainterPath()
                path.moveTo(float(line[0, 0]), float(line[0, 1]))
                if kept > 1:
                    path.addPath(fn.arrayToQPath(line[:, 0], line[:, 1], connect="all"))
                self._paths.append(path)
        else:
            for path, line in zip(self._paths, samples[:, self._kept : kept]):
                for x, y in line:
                    path.lineTo(float(x), float(y))
        self.prepareGeometryChange()
        self._growing = samples
        self._kept = kept
        self._owners = list(range(n))
        self._tails = np.concatenate([samples[:, kept - 1], np.asarray(tail, float)], axis=1)
        self._lines = []
        shown = np.concatenate([samples[:, :kept].reshape(-1, 2), np.asarray(tail, float)])
        if len(shown):
            lo, hi = shown.min(axis=0), shown.max(axis=0)
            self._rect = QtCore.QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        else:
            self._rect = QtCore.QRectF()
        self.update()

    def getData(self) -> tuple[np.ndarray, np.ndarray]:  # noqa: N802 - like a curve's
        """Every robot's points, robot after robot, a NaN row between them."""
        if self._growing is not None:
            g, k = self._growing, self._kept
            lines = [np.vstack([g[r, :k], self._tails[r, 2:]]) for r in range(len(g))]
            rows = np.concatenate([np.vstack([ln, np.full((1, 2), np.nan)]) for ln in lines])
            return rows[:, 0], rows[:, 1]
        if not self._lines:
            return np.empty(0), np.empty(0)
        rows = np.concatenate([np.vstack([line, np.full((1, 2), np.nan)]) for line in self._lines])
        return rows[:, 0], rows[:, 1]

    def boundingRect(self) -> QtCore.QRectF:  # noqa: N802 - Qt's name
        return self._rect

    def paint(self, painter: QtGui.QPainter, option: object, widget: object = None) -> None:
        painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, True)
        growing = self._growing is not None
        for k, (path, robot) in enumerate(zip(self._paths, self._owners)):
            painter.setPen(self.pen(robot))
            if not path.isEmpty():
                painter.drawPath(path)
            if growing:
                x0, y0, x1, y1 = self._tails[k]
                painter.drawLine(QtCore.QLineF(x0, y0, x1, y1))
