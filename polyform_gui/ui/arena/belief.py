"""The leader's belief during execution: where it thinks each follower is, how sure it is,
and what it is doing with it.

At the current time each localised follower gets a ghost disc (dashed, the robot's
radius) at the leader's estimate, its 1-sigma position ellipse drawn `MAGNIFY` times
larger than it is (the factor is printed: a real ellipse is a few hundredths of a
robot's radius once the filter has settled), and a ring whose colour is the follower's
state (`STATE_COLOURS`: moving, waiting, re-planning, settling on its vertex, arrived).
"""

from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui

from polyform_gui.core.run import STATE_CODES, Run

from .discs import MIN_ROBOT_PX, UnitDiscs
from .layer import Layer

Z_BELIEF = 5.5
MAGNIFY = 20.0
_SEGMENTS = 24  # enough for an ellipse a few pixels across
CAPTION = f"leader's belief: 1-σ ellipses ×{MAGNIFY:g}"

#: ring colour per follower state (names of `core.run.STATE_CODES`)
STATE_COLOURS = {
    "moving": "#1f77b4",
    "waiting": "#f4a261",
    "replanning": "#7b2cbf",
    "settling": "#e9c46a",
    "arrived": "#2a9d8f",
    "lost": "#d62828",
}


def ellipse_xy(centres: np.ndarray, covs: np.ndarray, k: float) -> np.ndarray:
    """Closed k-sigma ellipse polylines of 2 x 2 covariances ``covs`` around ``centres``,
    NaN-separated, ((segments + 2) * n, 2); the axes as `ellipse` gives them, for all
    followers at once."""
    if len(centres) == 0:
        return np.empty((0, 2))
    covs = np.asarray(covs, dtype=float)
    a_, b_, c_ = covs[:, 0, 0], covs[:, 0, 1], covs[:, 1, 1]
    mid, rad = 0.5 * (a_ + c_), np.hypot(0.5 * (a_ - c_), b_)
    major = k * np.sqrt(np.maximum(mid + rad, 0.0))
    minor = k * np.sqrt(np.maximum(mid - rad, 0.0))
    angle = 0.5 * np.arctan2(2.0 * b_, a_ - c_)
    a = np.linspace(0.0, 2.0 * math.pi, _SEGMENTS + 1)
    ex = major[:, None] * np.cos(a)[None]
    ey = minor[:, None] * np.sin(a)[None]
    ca, sa = np.cos(angle)[:, None], np.sin(angle)[:, None]
    out = np.full((len(centres), _SEGMENTS + 2, 2), np.nan)
    out[:, : _SEGMENTS + 1, 0] = centres[:, 0, None] + ca * ex - sa * ey
    out[:, : _SEGMENTS + 1, 1] = centres[:, 1, None] + sa * ex + ca * ey
    return out.reshape(-1, 2)


class BeliefLayer(Layer):
    """Ghost discs, magnified covariance ellipses and state rings at the current time."""

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        ghost_pen = pg.mkPen(QtGui.QColor(40, 40, 50, 170), width=1.2)
        ghost_pen.setStyle(QtCore.Qt.PenStyle.DashLine)
        # Dashed rings of the robot's radius, stamped from one sprite (a dashed pen over
        # 50 circles each frame cost more than the rest of the layer).
        self.ghosts = UnitDiscs(min_px=MIN_ROBOT_PX, symbol="o", brush=None, pen=ghost_pen)
        self.ellipses = pg.PlotCurveItem(
            pen=pg.mkPen(QtGui.QColor(20, 20, 30, 230), width=1.0), connect="finite"
        )
        # One scatter of rings a state, each with its one pen: a follower changing state
        # moves between two of them (per-ring pens rebuilt 50 sprites' styles whenever
        # any follower changed state: nearly every frame, most of the layer's time).
        self._names = {v: k for k, v in STATE_CODES.items()}
        self.rings: dict[int, UnitDiscs] = {
            code: UnitDiscs(
                min_px=1.3 * MIN_ROBOT_PX,
                symbol="o",
                brush=None,
                pen=pg.mkPen(STATE_COLOURS.get(name, "#999999"), width=3),
            )
            for code, name in sorted(self._names.items())
        }
        self.caption = pg.TextItem(CAPTION, color="#333", anchor=(0, 0))
        self._items = [self.ghosts, self.ellipses, *self.rings.values(), self.caption]
        for item in self._items:
            item.setZValue(Z_BELIEF)
            plot_item.addItem(item, ignoreBounds=True)
        self._run: Run | None = None
        self._ghost_size = 0.0
        self._ring_size = 0.0
        self.set_run(None)

    def set_run(self, run: Run | None) -> None:
        """Show ``run``'s estimates and covariances (at time 0); a run without them, or None,
        clears the layer and its caption."""
        self._ring_size = 0.0
        self._run = run if run is not None and run.estimates is not None else None
        if self._run is None:
            empty = np.empty(0)
            self.ghosts.setData(pos=np.empty((0, 2)))
            self.ellipses.setData(empty, empty)
            for rings in self.rings.values():
                rings.setData(pos=np.empty((0, 2)))
            # the layer's visibility is the stack's (its phase); with nothing to show,
            # the caption says nothing
            self.caption.setText("")
            return
        self.caption.setText(CAPTION)
        self.caption.setPos(0.0, float(self._run.scenario.arena.height))
        self.set_time(0.0)

    def states_at(self, t: float) -> dict[int, str]:
        """Each follower's state name at time ``t`` (robot index -> name)."""
        run = self._run
        if run is None or run.states is None:
            return {}
        k = self._tick(t)
        return {j: self._names[int(c)] for j, c in enumerate(run.states[k]) if j > 0}

    def _tick(self, t: float) -> int:
        assert self._run is not None
        k = int(np.searchsorted(self._run.times, t, side="right")) - 1
        return min(max(k, 0), len(self._run.times) - 1)

    def set_time(self, t: float) -> None:
        """Move the ghost discs, the covariance ellipses (magnified `MAGNIFY` times) and the
        state rings to the tick at ``t`` seconds of execution; the leader has none."""
        run = self._run
        if run is None or run.estimates is None or run.covariances is None:
            return
        k = self._tick(t)
        est = run.estimates[k]
        ok = np.isfinite(est).all(axis=1)
        ok[0] = False  # the leader knows where it is
        idx = np.flatnonzero(ok)
        xy = est[idx, :2]
        r = float(run.scenario.robot.radius)
        size = self.ghosts.set_units_size(2.0 * r)
        if len(xy) and len(xy) == len(self.ghosts.data) and size == self._ghost_size:
            self.ghosts.move(xy[:, 0], xy[:, 1])
        else:
            self.ghosts.setData(pos=xy, size=size)
            self._ghost_size = size
        ell = ellipse_xy(xy, run.covariances[k][idx, :2, :2], MAGNIFY)
        self.ellipses.setData(ell[:, 0], ell[:, 1], connect="finite")
        states = run.states[k] if run.states is not None else np.zeros(len(est), dtype=int)
        true_xy = run.trajectory[k][idx, :2]
        codes = states[idx]
        resized = False
        for code, rings in self.rings.items():
            size = rings.set_units_size(2.6 * r)
            resized = resized or size != self._ring_size
            mine = true_xy[codes == code]
            if len(mine) and len(mine) == len(rings.data) and size == self._ring_size:
                rings.move(mine[:, 0], mine[:, 1])  # the same followers in this state
            elif len(mine) or len(rings.data):
                rings.setData(pos=mine, size=size)
        if resized:
            self._ring_size = next(iter(self.rings.values())).size_px()

    def ring_state(self, robot_xy: np.ndarray) -> str | None:
        """The state whose ring is drawn at ``robot_xy`` (None: no ring there)."""
        for code, rings in self.rings.items():
            if len(rings.data):
                d = np.hypot(rings.data["x"] - robot_xy[0], rings.data["y"] - robot_xy[1])
                if d.min() < 1e-9:
                    return self._names.get(code)
        return None
