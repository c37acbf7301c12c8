"""The leader's estimates of the followers (eqs. 12-21) against the truth.

Each localised follower gets a ghost disc at the estimated position (translucent fill,
dashed outline of the robot's radius), a heading tick, a thin line from the true centre
to the estimate and a label with the position and heading errors. A follower the leader
could not place is marked with a red ring and "not localised". Real sweeps (a replayed
log) have no truth: their labels give the estimate's sigma, and no error line is drawn.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui

from polyform_gui.core.replay import is_replayed

from .discs import MIN_ROBOT_PX, UnitDiscs
from .labels import LabelsItem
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

    Items: ``fill`` (the ghosts: translucent discs with a dashed rim, of the robot's
    radius and at least a robot's size on screen), ``headings`` and ``errors`` (pair
    curves), ``missing`` (rings round the unlocalised) and ``labels``: one label a
    follower ("F3 0.12 cm / 0.4°"), each beside its ghost where it covers no other label
    and no robot (true or estimated); the ones that cannot be placed so are left out,
    except the selected robot's (`set_priority`).
    """

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        outline_pen = pg.mkPen(QtGui.QColor(40, 40, 50, 200), width=1.5)
        outline_pen.setStyle(QtCore.Qt.PenStyle.DashLine)
        self.fill = UnitDiscs(min_px=MIN_ROBOT_PX, pen=outline_pen, symbol="o")
        self.headings = pg.PlotCurveItem(
            pen=pg.mkPen(QtGui.QColor(40, 40, 50, 220), width=2), connect="pairs"
        )
        error_pen = pg.mkPen(QtGui.QColor(40, 40, 50, 170), width=1)
        self.errors = pg.PlotCurveItem(pen=error_pen, connect="pairs")
        self.missing = UnitDiscs(
            min_px=1.3 * MIN_ROBOT_PX,
            symbol="o",
            brush=None,
            pen=pg.mkPen(NOT_LOCALISED, width=2, style=QtCore.Qt.PenStyle.DotLine),
        )
        font = QtGui.QFont()
        font.setPointSizeF(max(font.pointSizeF() - 1.0, 7.0))
        self.labels = LabelsItem(
            font, "#333333", placement="beside", box=QtGui.QColor(255, 255, 255, 215),
            declutter=True,
        )  # fmt: skip
        self.labels.min_radius_px = MIN_ROBOT_PX / 2.0
        self._items: list[pg.GraphicsObject] = [
            self.fill,
            self.headings,
            self.errors,
            self.missing,
        ]
        for item in self._items:
            item.setZValue(Z_ESTIMATES)
            plot_item.addItem(item, ignoreBounds=True)
        self.labels.setZValue(Z_ESTIMATES + 1)
        plot_item.addItem(self.labels, ignoreBounds=True)
        self._visible = True
        self._summary: list[tuple[int, float | None, float | None]] = []
        self._label_robots: list[int] = []
        self.set_run(None)

    def set_run(self, run: Run | None) -> None:
        """Show ``run``'s estimates (None clears the layer)."""
        self._summary = []
        self._label_robots = []
        empty = np.empty(0)
        if run is None or getattr(run, "localization", None) is None:
            for curve in (self.headings, self.errors):
                curve.setData(empty, empty)
            self.fill.setData(pos=np.empty((0, 2)))
            self.missing.setData(pos=np.empty((0, 2)))
            self.labels.set_labels(np.empty((0, 2)), [])
            return
        r = robot_radius(run)
        truth = true_start_poses(run)
        # Real sweeps (File > Open scans) have no truth: their labels give the estimate's
        # spread (sigma) instead of an error.
        real = is_replayed(run)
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
            self.fill.setData(pos=xy, size=self.fill.set_units_size(2.0 * r), brush=brushes)
        else:
            self.fill.setData(pos=np.empty((0, 2)))
        tips = xy + r * np.column_stack([np.cos(th), np.sin(th)])
        heads = np.stack([xy, tips], axis=1).reshape(-1, 2)
        self.headings.setData(heads[:, 0], heads[:, 1], connect="pairs")
        ids = np.array(est_ids, dtype=int)
        errs = np.stack([xy if real else truth[ids, :2], xy], axis=1).reshape(-1, 2)
        self.errors.setData(errs[:, 0], errs[:, 1], connect="pairs")
        miss = truth[np.array(missing_ids, dtype=int), :2] if missing_ids else np.empty((0, 2))
        self.missing.setData(pos=miss, size=self.missing.set_units_size(2.6 * r))

        texts, anchors, colours = [], [], []
        for i, d, deg in self._summary:
            if d is None:
                texts.append(f"{robot_label(i)} not localised")
                colours.append(QtGui.QColor(NOT_LOCALISED))
                anchors.append(truth[i, :2])
            elif real:
                res = run.localization.estimates[i - 1].residual
                sigma = f"σ {res:.2f} cm" if math.isfinite(res) else "one sighting"
                texts.append(f"{robot_label(i)} {sigma}")
                colours.append(robot_colour(i).darker(130))
                anchors.append(xy[est_ids.index(i)])
            else:
                texts.append(f"{robot_label(i)} {d:.2f} cm / {deg:.1f}°")
                colours.append(robot_colour(i).darker(130))
                anchors.append(xy[est_ids.index(i)])
            self._label_robots.append(i)
        self.labels.set_radius(r)
        self.labels.set_labels(np.array(anchors, dtype=float).reshape(-1, 2), texts, colours)
        # no label covers a robot where it stood or where the leader put it
        self.labels.set_avoid(np.vstack([truth[:, :2], xy]), r, MIN_ROBOT_PX / 2.0)

    def set_priority(self, robot: int | None) -> None:
        """Always draw robot ``robot``'s label (the selected robot's), first."""
        rows = [k for k, i in enumerate(self._label_robots) if i == robot]
        self.labels.set_priority(rows)

    def label_texts(self) -> list[str]:
        """Every label's text, follower by follower (drawn or not)."""
        return [t for t, _, _ in self.labels.labels()]

    def summary(self) -> list[tuple[int, float | None, float | None]]:
        """Per follower: (robot, position error or None, heading error in degrees or None)."""
        return list(self._summary)

    def items(self) -> list[pg.GraphicsObject]:
        """Every item of the layer: the ghosts, their headings, the error lines, the missing
        marks and the labels."""
        return [*self._items, self.labels]
