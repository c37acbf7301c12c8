"""The formation's goals: the polygon's vertices (robot-sized rings), its outline and
their numbers G1..GN.

The numbers are those of the permutation explorer ("goals of F1, F2, …"), so a
permutation can be read off the picture. Each sits outside its ring on the side away
from the formation's centre, where no assignment line comes in, and above the lines;
where the vertices crowd (50-100 followers) a number that would cover another is left
out, except the one under the mouse (`set_hovered`). The rings keep a minimum size on
screen, as the robots do.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui

from . import palette
from .discs import MIN_ROBOT_PX, UnitDiscs
from .labels import LabelsItem

Z_OUTLINE = -10.0
Z_VERTICES = -9.0
Z_LABELS = -6.0  # above the candidate and chosen lines (paths.py, -8 and -7.5)


class _Rings(UnitDiscs):
    """The vertex rings leave clicks to the view box (they are not editable here)."""

    def mouseClickEvent(self, ev: object) -> None:  # noqa: N802 - pyqtgraph's name
        ev.ignore()


class GoalsLayer:
    """One scatter of vertex rings, one closed outline, and the labels G1..GN."""

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        colour = QtGui.QColor(palette.GOAL)
        self.outline = pg.PlotCurveItem(pen=self._outline_pen(colour))
        self.vertices = _Rings(
            min_px=MIN_ROBOT_PX, pen=pg.mkPen(colour, width=1.5), brush=pg.mkBrush(255, 255, 255, 0)
        )
        self.outline.setZValue(Z_OUTLINE)
        self.vertices.setZValue(Z_VERTICES)
        plot_item.addItem(self.outline)
        plot_item.addItem(self.vertices)
        font = QtGui.QFont()
        font.setPointSizeF(max(font.pointSizeF() - 1.0, 7.0))
        self.labels = LabelsItem(
            font, colour, placement="beside", box=QtGui.QColor(255, 255, 255, 200), declutter=True
        )
        self.labels.min_radius_px = MIN_ROBOT_PX / 2.0
        self.labels.places = 3  # the three places facing away from the centre
        self.labels.setZValue(Z_LABELS)
        plot_item.addItem(self.labels, ignoreBounds=True)
        self._goals = np.zeros((0, 2))
        self._radius = 10.0
        self._shown = True
        self._hovered: int | None = None
        self.colour = palette.GOAL  # the Layers panel may change it

    @staticmethod
    def _outline_pen(colour: QtGui.QColor) -> QtGui.QPen:
        # Thin and dotted: a shape, not a path (planned paths are dashed, candidate lines
        # dash-dotted, trails solid).
        return pg.mkPen(colour, width=1.2, style=QtCore.Qt.PenStyle.DotLine)

    @property
    def goals(self) -> np.ndarray:
        """The goals drawn now, (N, 2) arena units; goal k is labelled G(k + 1)."""
        return self._goals

    def set_goals(self, goals: np.ndarray | None, radius: float, *, preview: bool = False) -> None:
        """Show ``goals`` ((N, 2), or None for none); ``preview`` draws them fainter."""
        g = np.zeros((0, 2)) if goals is None else np.asarray(goals, dtype=float)
        self._goals = g
        self._radius = float(radius)
        alpha = 110 if preview else 255
        colour = QtGui.QColor(self.colour)
        colour.setAlpha(alpha)
        self.vertices.setPen(pg.mkPen(colour, width=1.5))
        self.outline.setPen(self._outline_pen(colour))
        if len(g) == 0:
            self.vertices.setData(x=[], y=[])
            self.outline.setData(x=[], y=[])
        else:
            size = self.vertices.set_units_size(2.0 * radius)
            self.vertices.setData(x=g[:, 0], y=g[:, 1], size=size)
            closed = np.vstack([g, g[:1]])
            self.outline.setData(x=closed[:, 0], y=closed[:, 1])
        label_colour = QtGui.QColor(self.colour).darker(115)
        label_colour.setAlpha(max(alpha, 170))
        self.labels.set_colour(label_colour)
        self.labels.set_radius(radius)
        self.labels.set_labels(g, [f"G{k + 1}" for k in range(len(g))])
        self.labels.set_avoid(g, radius, MIN_ROBOT_PX / 2.0)
        self.labels.set_outward(g.mean(axis=0) if len(g) > 2 else None)
        self._set_priority()

    def goal_at(self, x: float, y: float, slack_px: float = 4.0) -> int | None:
        """The goal whose ring as drawn is at (x, y) (within ``slack_px``), or None."""
        if len(self._goals) == 0 or self.vertices.getViewBox() is None:
            return None
        d = np.hypot(self._goals[:, 0] - x, self._goals[:, 1] - y)
        k = int(np.argmin(d))
        reach = 0.5 * self.vertices.size_units() + slack_px / self.vertices.px_per_unit()
        return k if d[k] <= reach else None

    def set_hovered(self, index: int | None) -> None:
        """The goal under the mouse: its number is drawn whatever it would cover."""
        if index != self._hovered:
            self._hovered = index
            self._set_priority()

    def _set_priority(self) -> None:
        h = self._hovered
        self.labels.set_priority([h] if h is not None and 0 <= h < len(self._goals) else [])

    def items(self) -> list[pg.GraphicsObject]:
        """Every item of the layer."""
        return [self.outline, self.vertices, self.labels]

    def setVisible(self, visible: bool) -> None:  # noqa: N802 - as the other layers
        """Show or hide the rings, the outline and the labels (as `set_visible`)."""
        self.set_visible(visible)

    def isVisible(self) -> bool:  # noqa: N802
        """Whether the layer is shown."""
        return self._shown

    def set_visible(self, visible: bool) -> None:
        """Show or hide the rings, the outline and the labels."""
        self._shown = bool(visible)
        for item in self.items():
            item.setVisible(visible)
