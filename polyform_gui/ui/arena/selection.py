"""The selected robot, as the inspector sees it: its returns and its estimate error.

In the Scan phase the selected robot's own LIDAR returns (those of the beams revealed so
far) are drawn as large outlined dots over everyone's small ones. From Localise on, the
leader's estimate error of the selected follower is drawn magnified: an arrow from the
true centre to ``true + k (estimate - true)``, with ``k`` chosen (1, 2 or 5 × 10^n) so the
arrow is about three robot radii long, and printed beside it ("error ×20"). Before the
execution the estimate is the localisation's (eqs. 12-21); during it, the leader's
estimate at that tick when the run kept one (closed loop).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui

from .discs import PassiveScatter
from .layer import Layer
from .palette import robot_colour

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

Z_SELECTION = 24.0
ARROW_RADII = 3.0  # the magnified error is drawn about this many robot radii long
RETURN_SIZE_PX = 9.0
LABEL_FILL = QtGui.QColor(255, 255, 255, 200)


def magnify_factor(error: float, radius: float, radii: float = ARROW_RADII) -> float:
    """The factor (1, 2 or 5 × 10^n, at least 1) that draws an error of ``error`` about
    ``radii`` robot radii long; nearest on a log scale."""
    if not (math.isfinite(error) and error > 0.0):
        return 1.0
    raw = radii * radius / error
    if raw <= 1.0:
        return 1.0
    decade = 10.0 ** math.floor(math.log10(raw))
    return min((m * decade for m in (1.0, 2.0, 5.0, 10.0)), key=lambda k: abs(math.log(k / raw)))


def estimate_at(
    run: Run, robot: int, phase: str | None, t: float
) -> tuple[np.ndarray, np.ndarray] | None:
    """(true xy, estimated xy) of follower ``robot`` as ``phase`` shows it at time ``t``;
    None for the leader, a follower not localised, or an execution without estimates."""
    if robot <= 0 or robot > len(run.localization.estimates):
        return None
    if phase == "execute":
        if run.estimates is None:
            return None
        k = int(np.searchsorted(run.times, t, side="right")) - 1
        k = min(max(k, 0), len(run.times) - 1)
        est = np.asarray(run.estimates[k][robot, :2], dtype=float)
        if not np.isfinite(est).all():
            return None
        return np.asarray(run.trajectory[k][robot, :2], dtype=float), est
    e = run.localization.estimates[robot - 1]
    if e is None:
        return None
    return np.asarray(run.trajectory[0][robot, :2], dtype=float), np.array([e.x, e.y])


def error_arrow(true_xy: np.ndarray, est_xy: np.ndarray, radius: float) -> tuple[np.ndarray, float]:
    """The magnified arrow's tip ``true + k (est - true)`` and ``k``."""
    d = np.asarray(est_xy, dtype=float) - np.asarray(true_xy, dtype=float)
    k = magnify_factor(float(np.hypot(*d)), radius)
    return np.asarray(true_xy, dtype=float) + k * d, k


class SelectionLayer(Layer):
    """The selected robot's returns (Scan) and magnified estimate error (from Localise)."""

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self.returns = PassiveScatter(pxMode=True, symbol="o", size=RETURN_SIZE_PX)
        self.arrow = pg.PlotCurveItem(connect="pairs", pen=pg.mkPen("#111111", width=2.5))
        self.label = pg.TextItem("", color="#111111", anchor=(0.0, 1.0), fill=None)
        font = QtGui.QFont()
        font.setBold(True)
        self.label.setFont(font)
        self._items = [self.returns, self.arrow, self.label]
        for item in self._items:
            item.setZValue(Z_SELECTION)
            plot_item.addItem(item, ignoreBounds=True)
        self._run: Run | None = None
        self._robot: int | None = None
        self._phase: str | None = None
        self._time = 0.0
        self._sweep: tuple[int | None, int] = (None, 0)
        self.factor: float | None = None  # k of the arrow drawn now
        self.tip: np.ndarray | None = None  # its end, in arena units
        self._redraw()

    def set_run(self, run: Run | None) -> None:
        """The run whose returns and estimates are shown (None: none)."""
        self._run = run
        self._redraw()

    def set_selection(self, robot: int | None) -> None:
        """The robot whose returns and error are shown (None: nothing drawn)."""
        self._robot = robot
        self._redraw()

    def show(
        self, phase: str | None, time: float, sweep: tuple[int | None, int] | None = None
    ) -> None:
        """Draw for ``phase`` at ``time`` seconds: in Scan the robot's returns among the
        beams ``sweep`` reveals (kept from the last call if None), in the later phases its
        estimate's error as an arrow magnified k times."""
        self._phase, self._time = phase, float(time)
        if sweep is not None:
            self._sweep = sweep
        self._redraw()

    def _redraw(self) -> None:
        run, robot = self._run, self._robot
        self._draw_returns(run, robot)
        self.factor, self.tip = None, None
        pair = None
        if run is not None and robot is not None and self._phase not in (None, "scan"):
            pair = estimate_at(run, robot, self._phase, self._time)
        if pair is None or run is None:
            self.arrow.setData([], [])
            if self.label.toPlainText():
                self.label.setText("")
            # An empty label would still paint its white box (at the arena's corner).
            self.label.fill = QtGui.QBrush(QtCore.Qt.BrushStyle.NoBrush)
            return
        self.label.fill = QtGui.QBrush(LABEL_FILL)
        true_xy, est_xy = pair
        tip, k = error_arrow(true_xy, est_xy, float(run.scenario.robot.radius))
        self.factor, self.tip = k, tip
        pts = [true_xy, tip]
        d = tip - true_xy
        length = float(np.hypot(*d))
        if length > 0:
            u = d / length
            head = min(0.35 * length, 0.8 * float(run.scenario.robot.radius))
            for s in (1.0, -1.0):  # two barbs at ±25°
                c, sn = math.cos(math.radians(155.0)), s * math.sin(math.radians(155.0))
                pts += [tip, tip + head * np.array([c * u[0] - sn * u[1], sn * u[0] + c * u[1]])]
        xy = np.array(pts)
        self.arrow.setData(xy[:, 0], xy[:, 1], connect="pairs")
        text = f"error ×{k:g}"
        if self.label.toPlainText() != text:  # a text layout costs more than the arrow
            self.label.setText(text)
        # Beyond the tip, on the side it points to (away from the robot and its label).
        ux, uy = (d / length) if length > 0 else (1.0, 1.0)
        self.label.setAnchor((0.0 if ux >= 0 else 1.0, 1.0 if uy >= 0 else 0.0))
        self.label.setPos(float(tip[0]), float(tip[1]))

    def _draw_returns(self, run: Run | None, robot: int | None) -> None:
        if run is None or robot is None or self._phase != "scan" or robot >= len(run.scans):
            if len(self.returns.data):
                self.returns.setData(pos=np.empty((0, 2)))
            return
        swept, beams = self._sweep
        scan = run.scans[robot]
        if swept is not None and swept != robot:
            beams = 0
        x, y, theta = (float(v) for v in scan.pose[:3])
        ranges = np.asarray(scan.ranges, dtype=float)[:beams]
        angles = np.asarray(scan.angles, dtype=float)[:beams] + theta
        ok = np.isfinite(ranges)
        pos = np.column_stack(
            [x + ranges[ok] * np.cos(angles[ok]), y + ranges[ok] * np.sin(angles[ok])]
        )
        self.returns.setData(
            pos=pos, brush=pg.mkBrush(robot_colour(robot)), pen=pg.mkPen("#111111", width=1.2)
        )

    def returns_xy(self) -> np.ndarray:
        """The highlighted returns, (k, 2)."""
        x, y = self.returns.getData()
        return np.column_stack([x, y]) if x is not None and len(x) else np.empty((0, 2))
