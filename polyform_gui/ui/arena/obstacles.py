"""The scenario's obstacles, drawn read-only: discs and polygons filled, walls as lines."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import pyqtgraph as pg
from PySide6 import QtCore, QtGui, QtWidgets

from polyform_gui.core.obstacles import CircleObstacle, Obstacle, PolygonObstacle

from .layer import Layer

OBSTACLE = "#6b6b6b"


class ObstaclesLayer(Layer):
    """One path item holding every obstacle's outline (circles, polygons, segments)."""

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self.shapes = QtWidgets.QGraphicsPathItem()
        self.shapes.setZValue(-11)
        plot_item.addItem(self.shapes, ignoreBounds=True)
        self._items = [self.shapes]
        self._obstacles: tuple[Obstacle, ...] = ()
        self.colour = OBSTACLE
        self._style()

    def _style(self) -> None:
        colour = QtGui.QColor(self.colour)
        pen = QtGui.QPen(colour, 2.0)
        pen.setCosmetic(True)
        fill = QtGui.QColor(colour)
        fill.setAlpha(90)
        self.shapes.setPen(pen)
        self.shapes.setBrush(QtGui.QBrush(fill))

    def set_colour(self, colour: str) -> None:
        self.colour = colour
        self._style()

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        return self._obstacles

    def set_obstacles(self, obstacles: Sequence[Obstacle]) -> None:
        self._obstacles = tuple(obstacles)
        path = QtGui.QPainterPath()
        path.setFillRule(QtCore.Qt.FillRule.WindingFill)
        for o in self._obstacles:
            if isinstance(o, CircleObstacle):
                path.addEllipse(QtCore.QPointF(o.x, o.y), o.r, o.r)
            elif isinstance(o, PolygonObstacle):
                path.addPolygon(QtGui.QPolygonF([QtCore.QPointF(x, y) for x, y in o.points]))
                path.closeSubpath()
            else:
                path.moveTo(*o.a)
                path.lineTo(*o.b)
        self.shapes.setPath(path)

    def items(self) -> list[Any]:
        return list(self._items)
