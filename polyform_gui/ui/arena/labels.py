"""Many short labels (robot and goal names) painted by one item, at a fixed size in pixels.

A pyqtgraph `TextItem` per robot is a text document per robot, positioned and laid out
on every frame: with 50 robots that was a tenth of the frame. This item keeps one
`QStaticText` per distinct string (laid out once) and draws them all, centred on their
points, in one paint.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pyqtgraph as pg
import pyqtgraph.functions as fn
from PySide6 import QtCore, QtGui

PAD_PX = 24.0  # bounding-rect padding around the points: half a label's width, about


class LabelsItem(pg.GraphicsObject):
    """Labels ``texts[i]`` centred on the points ``xy[i]`` (arena units)."""

    def __init__(self, font: QtGui.QFont, colour: Any = "#ffffff") -> None:
        super().__init__()
        self._font = QtGui.QFont(font)
        self._pen = QtGui.QPen(QtGui.QColor(colour))
        self._xy = np.empty((0, 2))
        self._texts: list[str] = []
        self._static: dict[str, QtGui.QStaticText] = {}
        self._rect = QtCore.QRectF()

    def set_colour(self, colour: Any) -> None:
        colour = QtGui.QColor(colour)
        if colour != self._pen.color():
            self._pen = QtGui.QPen(colour)
            self.update()

    def set_labels(self, xy: np.ndarray, texts: Sequence[str]) -> None:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        texts = list(texts)
        if len(xy) == len(self._xy) and texts == self._texts and np.array_equal(xy, self._xy):
            return
        self.prepareGeometryChange()
        self._xy, self._texts = xy.copy(), texts
        if len(xy):
            lo, hi = xy.min(axis=0), xy.max(axis=0)
            self._rect = QtCore.QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        else:
            self._rect = QtCore.QRectF()
        self.update()

    def labels(self) -> list[tuple[str, float, float]]:
        """(text, x, y) of every label drawn."""
        return [(t, float(x), float(y)) for t, (x, y) in zip(self._texts, self._xy)]

    def _text(self, text: str) -> QtGui.QStaticText:
        st = self._static.get(text)
        if st is None:
            st = QtGui.QStaticText(text)
            st.setTextFormat(QtCore.Qt.TextFormat.PlainText)
            st.prepare(QtGui.QTransform(), self._font)
            self._static[text] = st
        return st

    def boundingRect(self) -> QtCore.QRectF:  # noqa: N802 - Qt's name
        if not self._texts:
            return QtCore.QRectF()
        px = self.pixelLength(QtCore.QPointF(1.0, 0.0)) or 0.0
        py = self.pixelLength(QtCore.QPointF(0.0, 1.0)) or 0.0
        return self._rect.adjusted(-PAD_PX * px, -PAD_PX * py, PAD_PX * px, PAD_PX * py)

    def viewTransformChanged(self) -> None:  # noqa: N802 - pyqtgraph's name
        self.prepareGeometryChange()  # the padding is in pixels
        super().viewTransformChanged()

    def paint(self, painter: QtGui.QPainter, option: Any, widget: Any = None) -> None:
        if not self._texts:
            return
        pts = fn.transformCoordinates(painter.transform(), self._xy.T).T
        painter.resetTransform()
        painter.setFont(self._font)
        painter.setPen(self._pen)
        for (x, y), text in zip(pts, self._texts):
            st = self._text(text)
            size = st.size()
            painter.drawStaticText(QtCore.QPointF(x - size.width() / 2, y - size.height() / 2), st)
