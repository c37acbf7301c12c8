"""The arena plot: a square-pixel view of the arena rectangle, its grid, and the cursor."""

from __future__ import annotations

import math
from typing import Protocol

import pyqtgraph as pg
from PySide6 import QtCore, QtGui, QtWidgets
from PySide6.QtCore import Signal

ARENA_PEN = "#495057"
ARENA_FILL = "#fbfbfd"
GRID_COLOUR = "#000000"
GRID_ALPHA = 0.15  # as pyqtgraph's showGrid(alpha=0.15)
FIT_PADDING = 0.05  # of the span framed, on each side


class ArenaHandler(Protocol):
    """What the view box asks before panning: editing tools implement this."""

    def click(self, ev: object) -> bool:
        """Handle a click (a `pyqtgraph` MouseClickEvent); True when it was used."""
        ...

    def drag(self, ev: object) -> bool:
        """Handle a drag event (start, moves, finish); True when it was used."""
        ...


class ArenaViewBox(pg.ViewBox):
    """A view box that offers clicks and drags to an `ArenaHandler` before panning."""

    def __init__(self) -> None:
        super().__init__(lockAspect=True, enableMenu=False)
        self.handler: ArenaHandler | None = None

    def mouseClickEvent(self, ev: object) -> None:  # noqa: N802 - pyqtgraph's name
        """Offer the click to the `ArenaHandler` first; if it does not use it, pyqtgraph's."""
        if self.handler is not None and self.handler.click(ev):
            return
        super().mouseClickEvent(ev)

    def mouseDragEvent(self, ev: object, axis: int | None = None) -> None:  # noqa: N802
        """Offer the drag to the `ArenaHandler` first; if it does not use it, pan."""
        if axis is None and self.handler is not None and self.handler.drag(ev):
            return
        super().mouseDragEvent(ev, axis)


class ArenaView(pg.PlotWidget):
    """The central plot: arena units (cm) on both axes, aspect locked, a grid.

    ``cursorMoved(x, y)`` reports the mouse in arena units; ``cursorLeft()`` when it
    leaves the plot area.
    """

    cursorMoved = Signal(float, float)
    cursorLeft = Signal()

    def __init__(self, parent: QtWidgets.QWidget | None = None) -> None:
        self.view_box = ArenaViewBox()
        super().__init__(parent, viewBox=self.view_box)
        self.setAspectLocked(True)
        # The grid and the arena's fill are the view's background, drawn once per zoom
        # and blitted as one opaque picture (as two axis grids and a filled rectangle,
        # they were three layers blended over every repainted pixel of every frame).
        self.showGrid(x=False, y=False)
        for side in ("left", "bottom"):
            axis = self.getPlotItem().getAxis(side)
            axis.setLabel("y" if side == "left" else "x", units=None)
            axis.enableAutoSIPrefix(False)
        self.getPlotItem().getAxis("left").setLabel("y (cm)")
        self.getPlotItem().getAxis("bottom").setLabel("x (cm)")
        self.getPlotItem().hideButtons()
        self._bounds = QtWidgets.QGraphicsRectItem(0.0, 0.0, 1.0, 1.0)
        pen = QtGui.QPen(QtGui.QColor(ARENA_PEN), 2.0)
        pen.setCosmetic(True)
        self._bounds.setPen(pen)
        self._bounds.setBrush(QtGui.QBrush(QtCore.Qt.BrushStyle.NoBrush))
        self._bounds.setZValue(-100)
        self.addItem(self._bounds, ignoreBounds=True)
        self._size = (0.0, 0.0)
        self.scene().sigMouseMoved.connect(self._on_mouse_moved)
        self.view_box.sigTransformChanged.connect(self._on_view_moved)
        self.view_box.sigResized.connect(self._on_view_moved)
        # What was last framed (the arena, or the robots): kept in view as the docks
        # around the arena change its shape, until the user pans or zooms.
        self._framed: tuple[tuple[float, float], tuple[float, float], float] | None = None
        self.view_box.sigResized.connect(self._keep_framed)
        self.view_box.sigRangeChangedManually.connect(self._forget_framed)

    def _keep_framed(self, *_: object) -> None:
        if self._framed is not None:
            self._frame(*self._framed)

    def _frame(self, xr: tuple[float, float], yr: tuple[float, float], padding: float) -> None:
        """Show all of ``xr`` x ``yr`` (plus ``padding`` of each): the range that is too
        short for the view's shape is widened about its centre (pyqtgraph, the aspect
        locked, cuts the other one instead)."""
        (x0, x1), (y0, y1) = xr, yr
        w, h = max(x1 - x0, 1e-9) * (1 + 2 * padding), max(y1 - y0, 1e-9) * (1 + 2 * padding)
        width_px, height_px = self.view_box.width(), self.view_box.height()
        if width_px > 0 and height_px > 0:
            shape = width_px / height_px
            if w / h < shape:
                w = h * shape
            else:
                h = w / shape
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        self.view_box.setRange(
            xRange=(cx - w / 2, cx + w / 2),
            yRange=(cy - h / 2, cy + h / 2),
            padding=0.0,
            update=True,
        )

    def _forget_framed(self, *_: object) -> None:
        self._framed = None

    def _on_view_moved(self, *_: object) -> None:
        self.resetCachedContent()  # the background (grid, fill) follows the zoom

    def drawBackground(self, painter: QtGui.QPainter, rect: QtCore.QRectF) -> None:  # noqa: N802
        """Paint the view's background, then the arena's fill and grid over it."""
        super().drawBackground(painter, rect)
        self.draw_arena_background(painter)

    def draw_arena_background(self, painter: QtGui.QPainter) -> None:
        """The arena's fill and the grid at the axes' ticks (their major and minor levels,
        fainter with each level, as pyqtgraph's grid), in scene coordinates."""
        vb = self.view_box
        if vb.width() <= 0 or vb.height() <= 0:
            return
        (x0, x1), (y0, y1) = vb.viewRange()
        to_scene = vb.childGroup.sceneTransform()
        painter.save()
        try:
            painter.setClipRect(vb.sceneBoundingRect())
            width, height = self._size
            if width > 0 and height > 0:
                painter.setPen(QtCore.Qt.PenStyle.NoPen)
                painter.setBrush(QtGui.QColor(ARENA_FILL))
                painter.drawPolygon(
                    to_scene.map(QtGui.QPolygonF(QtCore.QRectF(0, 0, width, height)))
                )
            painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, False)
            colour = QtGui.QColor(GRID_COLOUR)
            for name, lo, hi, length in (
                ("bottom", x0, x1, vb.width()),
                ("left", y0, y1, vb.height()),
            ):
                levels = self.plot_item.getAxis(name).tickValues(lo, hi, length)
                for i, (_spacing, values) in enumerate(levels):
                    share = min(max(0.05 * length / (len(values) + 1), 0.0), 1.0)
                    colour.setAlpha(int(255 / (i + 1) * GRID_ALPHA * share))
                    pen = QtGui.QPen(colour, 1.0)
                    pen.setCosmetic(True)
                    painter.setPen(pen)
                    for v in values:
                        # on a pixel's centre (scene units are the view's pixels): one
                        # crisp pixel wide in every renderer
                        if name == "bottom":
                            a, b = (
                                to_scene.map(QtCore.QPointF(v, y0)),
                                to_scene.map(QtCore.QPointF(v, y1)),
                            )
                            x = math.floor(a.x()) + 0.5
                            a, b = QtCore.QPointF(x, a.y()), QtCore.QPointF(x, b.y())
                        else:
                            a, b = (
                                to_scene.map(QtCore.QPointF(x0, v)),
                                to_scene.map(QtCore.QPointF(x1, v)),
                            )
                            y = math.floor(a.y()) + 0.5
                            a, b = QtCore.QPointF(a.x(), y), QtCore.QPointF(b.x(), y)
                        painter.drawLine(QtCore.QLineF(a, b))
        finally:
            painter.restore()

    @property
    def plot_item(self) -> pg.PlotItem:
        """The plot item that holds the axes and every layer's items."""
        return self.getPlotItem()

    def set_arena(self, width: float, height: float) -> None:
        """Draw the walls of [0, width] x [0, height] and frame them (only on a change)."""
        if (width, height) == self._size:
            return
        self._size = (width, height)
        self.resetCachedContent()
        self._bounds.setRect(QtCore.QRectF(0.0, 0.0, width, height))
        self.reset_zoom()

    def reset_zoom(self) -> None:
        """Show the whole arena with a small margin."""
        width, height = self._size
        self._framed = ((0.0, width), (0.0, height), 0.04)
        self._frame(*self._framed)

    def fit(self, points: object, margin: float = 0.0) -> None:
        """Zoom to the bounding box of ``points`` ((k, 2) arena units) plus ``margin``."""
        import numpy as np

        xy = np.asarray(points, dtype=float).reshape(-1, 2)
        xy = xy[np.isfinite(xy).all(axis=1)]
        if not len(xy):
            return
        (x0, y0), (x1, y1) = xy.min(axis=0) - margin, xy.max(axis=0) + margin
        # a little more all round: the goals' numbers sit outside the polygon
        self._framed = ((float(x0), float(x1)), (float(y0), float(y1)), FIT_PADDING)
        self._frame(*self._framed)

    def data_to_widget(self, x: float, y: float) -> QtCore.QPoint:
        """Where arena point (x, y) is in viewport pixels (for tests and tooltips)."""
        scene = self.view_box.mapViewToScene(QtCore.QPointF(x, y))
        return self.mapFromScene(scene)

    def _on_mouse_moved(self, scene_pos: QtCore.QPointF) -> None:
        if not self.view_box.sceneBoundingRect().contains(scene_pos):
            self.cursorLeft.emit()
            return
        p = self.view_box.mapSceneToView(scene_pos)
        self.cursorMoved.emit(float(p.x()), float(p.y()))

    def leaveEvent(self, ev: QtCore.QEvent) -> None:  # noqa: N802 - Qt's name
        """Emit ``cursorLeft`` when the mouse leaves the plot."""
        self.cursorLeft.emit()
        super().leaveEvent(ev)
