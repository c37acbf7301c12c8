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

    def getData(self) -> tuple[np.ndarray, np.ndarray]:  # noqa: N802 - like a curve's
        """Every robot's points, robot after robot, a NaN row between them."""
        if not self._lines:
            return np.empty(0), np.empty(0)
        rows = np.concatenate([np.vstack([line, np.full((1, 2), np.nan)]) for line in self._lines])
        return rows[:, 0], rows[:, 1]

    def boundingRect(self) -> QtCore.QRectF:  # noqa: N802 - Qt's name
        return self._rect

    def paint(self, painter: QtGui.QPainter, option: object, widget: object = None) -> None:
        painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, True)
        for path, robot in zip(self._paths, self._owners):
            if not path.isEmpty():
                painter.setPen(self.pen(robot))
                painter.drawPath(path)
