"""The leader's estimates of the followers (eqs. 12-21) against the truth.

Each localised follower gets a ghost disc at the estimated position (translucent fill,
dashed outline of the robot's radius), a heading tick, a thin line from the true centre
to the estimate and a label with the position and heading errors. A follower the leader
could not place is marked with a red ring and "not localised".
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui

from .layer import Layer
from .palette import NOT_LOCALISED, robot_colour, robot_label

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

Z_ESTIMATES = 5.0
CIRCLE_SEGMENTS = 48
DEFAULT_RADIUS = 10.0


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def true_start_poses(run: Any) -> np.ndarray:
    """Every robot's true pose when the scan was taken, (N + 1, 3)."""
    traj = getattr(run, "trajectory", None)
    if traj is not None and len(traj):
        return np.asarray(traj[0], dtype=float)
    return np.array([s.pose for s in run.scans], dtype=float)


def robot_radius(run: Any) -> float:
    """The robots' radius r (arena units)."""
    geom = getattr(getattr(run, "scenario", None), "robot", None)
    return float(getattr(geom, "radius", DEFAULT_RADIUS))


def circles_xy(centres: np.ndarray, radius: float, segments: int = CIRCLE_SEGMENTS) -> np.ndarray:
    """Closed circle polylines around ``centres`` (k, 2), NaN-separated, ((segments+2)*k, 2)."""
    if len(centres) == 0:
        return np.empty((0, 2))
    a = np.linspace(0.0, 2.0 * math.pi, segments + 1)
    ring = np.column_stack([np.cos(a), np.sin(a)]) * radius
    out = np.full((len(centres), segments + 2, 2), np.nan)
    out[:, : segments + 1] = centres[:, None, :] + ring[None]
    return out.reshape(-1, 2)


class EstimatesLayer(Layer):
    """Ghost discs of the leader's follower estimates, with their errors.

    Items: ``fill`` (scatter, pxMode=False), ``outline`` (dashed curve), ``headings`` and
    ``errors`` (pair curves), ``missing`` (scatter of the unlocalised) and one TextItem
    label per follower.
    """

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        self.fill = pg.ScatterPlotItem(pxMode=False, pen=None, symbol="o")
        outline_pen = pg.mkPen(QtGui.QColor(40, 40, 50, 200), width=1.5)
        outline_pen.setStyle(QtCore.Qt.PenStyle.DashLine)
        self.outline = pg.PlotCurveItem(pen=outline_pen, connect="finite")
        self.headings = pg.PlotCurveItem(
            pen=pg.mkPen(QtGui.QColor(40, 40, 50, 220), width=2), connect="pairs"
        )
        error_pen = pg.mkPen(QtGui.QColor(40, 40, 50, 170), width=1)
        self.errors = pg.PlotCurveItem(pen=error_pen, connect="pairs")
        self.missing = pg.ScatterPlotItem(
            pxMode=False,
            symbol="o",
            brush=None,
            pen=pg.mkPen(NOT_LOCALISED, width=2, style=QtCore.Qt.PenStyle.DotLine),
        )
        self._items: list[pg.GraphicsObject] = [
            self.fill,
            self.outline,
            self.headings,
            self.errors,
            self.missing,
        ]
        for item in self._items:
            item.setZValue(Z_ESTIMATES)
            plot_item.addItem(item, ignoreBounds=True)
        self.labels: list[pg.TextItem] = []
        self._visible = True
        self._summary: list[tuple[int, float | None, float | None]] = []
        self.set_run(None)

    def set_run(self, run: Run | None) -> None:
        """Show ``run``'s estimates (None clears the layer)."""
        for label in self.labels:
            self._plot.removeItem(label)
        self.labels = []
        self._summary = []
        empty = np.empty(0)
        if run is None or getattr(run, "localization", None) is None:
            for curve in (self.outline, self.headings, self.errors):
                curve.setData(empty, empty)
            self.fill.setData(pos=np.empty((0, 2)))
            self.missing.setData(pos=np.empty((0, 2)))
            return
        r = robot_radius(run)
        truth = true_start_poses(run)
        est_xy, est_th, est_ids, missing_ids = [], [], [], []
        for k, est in enumerate(run.localization.estimates):
            i = k + 1
            if est is None:
                missing_ids.append(i)
                self._summary.append((i, None, None))
                continue
            est_xy.append((float(est.x), float(est.y)))
            est_th.append(float(est.theta))
            est_ids.append(i)
            d = math.hypot(est.x - truth[i, 0], est.y - truth[i, 1])
            dth = abs(_wrap(float(est.theta) - float(truth[i, 2])))
            self._summary.append((i, d, math.degrees(dth)))
        xy = np.array(est_xy, dtype=float).reshape(-1, 2)
        th = np.array(est_th, dtype=float)

        brushes = [pg.mkBrush(robot_colour(i, 60)) for i in est_ids]
        if len(xy):
            self.fill.setData(pos=xy, size=2.0 * r, brush=brushes)
        else:
            self.fill.setData(pos=np.empty((0, 2)))
        ring = circles_xy(xy, r)
        self.outline.setData(ring[:, 0], ring[:, 1], connect="finite")
        tips = xy + r * np.column_stack([np.cos(th), np.sin(th)])
        heads = np.stack([xy, tips], axis=1).reshape(-1, 2)
        self.headings.setData(heads[:, 0], heads[:, 1], connect="pairs")
        ids = np.array(est_ids, dtype=int)
        errs = np.stack([truth[ids, :2], xy], axis=1).reshape(-1, 2)
        self.errors.setData(errs[:, 0], errs[:, 1], connect="pairs")
        miss = truth[np.array(missing_ids, dtype=int), :2] if missing_ids else np.empty((0, 2))
        self.missing.setData(pos=miss, size=2.6 * r)

        for i, d, deg in self._summary:
            if d is None:
                text, colour, anchor_xy = f"{robot_label(i)} not localised", NOT_LOCALISED, truth[i]
            else:
                text = f"{robot_label(i)} {d:.2f} cm / {deg:.1f}°"
                colour = robot_colour(i).darker(130)
                anchor_xy = xy[est_ids.index(i)]
            label = pg.TextItem(text, color=colour, anchor=(0.0, 1.0))
            label.setZValue(Z_ESTIMATES + 1)
            label.setPos(float(anchor_xy[0]) + 0.8 * r, float(anchor_xy[1]) + 0.8 * r)
            label.setVisible(self._visible)
            self._plot.addItem(label, ignoreBounds=True)
            self.labels.append(label)

    def summary(self) -> list[tuple[int, float | None, float | None]]:
        """Per follower: (robot, position error or None, heading error in degrees or None)."""
        return list(self._summary)

    def items(self) -> list[pg.GraphicsObject]:
        return [*self._items, *self.labels]
