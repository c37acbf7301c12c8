"""The formation's goals: the polygon's vertices (robot-sized rings) and its outline."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui

from . import palette
from .labels import LabelsItem


class GoalsLayer:
    """One scatter of vertex rings, one closed outline, and the labels G1..GN."""

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        colour = QtGui.QColor(palette.GOAL)
        outline = pg.mkPen(colour, width=1.5, style=QtCore.Qt.PenStyle.DotLine)
        self.outline = pg.PlotCurveItem(pen=outline)
        self.vertices = pg.ScatterPlotItem(
            pxMode=False, pen=pg.mkPen(colour, width=1.5), brush=pg.mkBrush(255, 255, 255, 0)
        )
        self.outline.setZValue(-10)
        self.vertices.setZValue(-9)
        plot_item.addItem(self.outline)
        plot_item.addItem(self.vertices)
        self.labels = LabelsItem(QtGui.QFont(), colour)  # G1..GN, one item
        self.labels.setZValue(-8)
        plot_item.addItem(self.labels, ignoreBounds=True)
        self._goals = np.zeros((0, 2))
        self._shown = True
        self.colour = palette.GOAL  # the Layers panel may change it

    @property
    def goals(self) -> np.ndarray:
        return self._goals

    def set_goals(self, goals: np.ndarray | None, radius: float, *, preview: bool = False) -> None:
        """Show ``goals`` ((N, 2), or None for none); ``preview`` draws them fainter."""
        g = np.zeros((0, 2)) if goals is None else np.asarray(goals, dtype=float)
        self._goals = g
        alpha = 110 if preview else 255
        colour = QtGui.QColor(self.colour)
        colour.setAlpha(alpha)
        self.vertices.setPen(pg.mkPen(colour, width=1.5))
        self.outline.setPen(pg.mkPen(colour, width=1.5, style=QtCore.Qt.PenStyle.DotLine))
        if len(g) == 0:
            self.vertices.setData(x=[], y=[])
            self.outline.setData(x=[], y=[])
        else:
            self.vertices.setData(x=g[:, 0], y=g[:, 1], size=2.0 * radius)
            closed = np.vstack([g, g[:1]])
            self.outline.setData(x=closed[:, 0], y=closed[:, 1])
        self.labels.set_colour(colour)
        self.labels.set_labels(g, [f"G{k + 1}" for k in range(len(g))])

    def items(self) -> list[pg.GraphicsObject]:
        """Every item of the layer."""
        return [self.outline, self.vertices, self.labels]

    def setVisible(self, visible: bool) -> None:  # noqa: N802 - as the other layers
        self.set_visible(visible)

    def isVisible(self) -> bool:  # noqa: N802
        return self._shown

    def set_visible(self, visible: bool) -> None:
        self._shown = bool(visible)
        for item in self.items():
            item.setVisible(visible)
