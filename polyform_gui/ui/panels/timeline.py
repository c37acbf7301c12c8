"""One timeline for the whole run: the sweep, then the execution, under one cursor.

The x axis is time in seconds: the LIDAR sweep occupies [-1/rate, 0) (shaded "scan"),
the execution [0, end]. Per-robot plots over time share it: each follower's distance to
its goal, its speed, its wheel speeds (eqs. 4–8 solved for the wheels from the
executed motion) and how far the leader's estimate of it is from the truth, with a tick
at every LIDAR sweep (each one a re-localisation of every follower). Dragging the
cursor writes the view state (into the sweep it shows Scan at that share of the sweep,
after 0 Execute at that time); the view state's time and sweep move the cursor. Each
track is one `Track`: a new per-robot quantity over time is one more entry in `TRACKS`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtWidgets

from ..arena.palette import robot_colour

if TYPE_CHECKING:
    from polyform_gui.core.run import Run


def _velocities(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """Forward speed v and turn rate w of every robot between ticks, (T, N + 1) each."""
    t = np.asarray(run.times, dtype=float)
    traj = np.asarray(run.trajectory, dtype=float)
    if len(t) < 2:
        zeros = np.zeros(traj.shape[:2])
        return zeros, zeros
    dt = np.diff(t)[:, None]
    d = np.diff(traj[:, :, :2], axis=0)
    heading = traj[:-1, :, 2]
    v = (d[..., 0] * np.cos(heading) + d[..., 1] * np.sin(heading)) / dt
    dth = (np.diff(traj[:, :, 2], axis=0) + np.pi) % (2 * np.pi) - np.pi
    w = dth / dt
    # Values hold from a tick to the next; the last tick repeats the last step.
    return np.vstack([v, v[-1:]]), np.vstack([w, w[-1:]])


def distance_to_goal(run: Run) -> np.ndarray:
    """Each follower's distance to its goal at every tick, (T, N)."""
    goals = np.asarray(run.goals, dtype=float)
    goal_of = np.asarray(run.assignment.goal_of, dtype=int)
    xy = np.asarray(run.trajectory, dtype=float)[:, 1:, :2]
    return np.hypot(*(xy - goals[goal_of][None]).transpose(2, 0, 1))


def speed(run: Run) -> np.ndarray:
    """Each follower's forward speed (units/s) at every tick, (T, N)."""
    return _velocities(run)[0][:, 1:]


def wheel_speeds(run: Run) -> np.ndarray:
    """Right then left wheel angular speeds (rad/s) of each follower, (T, 2N): eqs. 4–8,
    v = R (wr + wl) / 2 and w = R (wr - wl) / L, solved for wr and wl."""
    v, w = _velocities(run)
    geom = run.scenario.robot
    r, half = float(geom.wheel_radius), 0.5 * float(geom.axle_length)
    right = (v + w * half) / r
    left = (v - w * half) / r
    return np.hstack([right[:, 1:], left[:, 1:]])


def estimate_error(run: Run) -> np.ndarray:
    """Distance from the leader's estimate of each follower to the truth at every tick,
    (T, N); NaN where the leader has no estimate (a follower it never localised)."""
    if run.estimates is None:
        return np.full((len(run.times), len(run.followers)), np.nan)
    est = np.asarray(run.estimates, dtype=float)[:, 1:, :2]
    xy = np.asarray(run.trajectory, dtype=float)[:, 1:, :2]
    return np.hypot(*(est - xy).transpose(2, 0, 1))


@dataclass(frozen=True)
class Track:
    """One plot of the timeline: ``values(run)`` is (T, N) or (T, 2N) for two per robot."""

    name: str
    label: str
    values: Callable[[Run], np.ndarray]
    two_per_robot: bool = False


TRACKS: tuple[Track, ...] = (
    Track("distance", "to goal (cm)", distance_to_goal),
    Track("speed", "speed (cm/s)", speed),
    Track("wheels", "wheels (rad/s)", wheel_speeds, two_per_robot=True),
    Track("error", "estimate error (cm); ticks: sweeps", estimate_error),
)


class TimelinePanel(pg.GraphicsLayoutWidget):
    """Linked per-robot plots over time with one cursor; writes and follows a `ViewState`."""

    def __init__(self, view: Any, parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self.setBackground("w")
        self.view = view
        self._run: Run | None = None
        self._scan_seconds = 0.0
        self._beams = 0
        self._moving = False
        self.plots: dict[str, pg.PlotItem] = {}
        self.cursors: list[pg.InfiniteLine] = []
        self.curves: dict[str, list[pg.PlotDataItem]] = {}
        self.scan_regions: list[pg.LinearRegionItem] = []
        # when a LIDAR sweep completed (the leader re-localised everyone), as ticks on the
        # estimate-error plot's zero line
        self.sweep_marks = pg.ScatterPlotItem(
            symbol="t1", size=7, pen=None, brush=pg.mkBrush(70, 70, 90, 200)
        )
        first: pg.PlotItem | None = None
        for k, track in enumerate(TRACKS):
            plot = self.addPlot(row=k, col=0)
            # The track's name in its plot's corner: a vertical label does not fit a short
            # plot, and a title would take a third of its height.
            name = pg.TextItem(track.label, color="#333", anchor=(0, 0))
            name.setParentItem(plot.getViewBox())
            name.setPos(4, 0)
            name.setZValue(20)
            plot.showGrid(x=True, y=True, alpha=0.2)
            plot.setMouseEnabled(x=True, y=False)
            plot.hideButtons()
            plot.getAxis("left").setWidth(56)
            if first is None:
                first = plot
            else:
                plot.setXLink(first)
            if k < len(TRACKS) - 1:
                plot.getAxis("bottom").setStyle(showValues=False)
            else:
                plot.setLabel("bottom", "time (s): the sweep (shaded) before 0", color="k")
            region = pg.LinearRegionItem(movable=False, brush=pg.mkBrush(120, 140, 170, 40))
            region.setZValue(-10)
            plot.addItem(region, ignoreBounds=True)
            self.scan_regions.append(region)
            cursor = pg.InfiniteLine(angle=90, movable=True, pen=pg.mkPen("#222", width=1.5))
            cursor.sigPositionChanged.connect(self._on_cursor_dragged)
            plot.addItem(cursor, ignoreBounds=True)
            self.cursors.append(cursor)
            self.plots[track.name] = plot
            self.curves[track.name] = []
        self.setToolTip(
            "Each follower over time, in its colour; drag the cursor (the shaded part is the "
            "LIDAR sweep) or press Space and the arrows"
        )
        view.timeChanged.connect(self._on_time)
        view.sweepChanged.connect(self._on_sweep)
        view.selectionChanged.connect(self._on_selection)
        self.set_run(None)

    # -- run ------------------------------------------------------------------------------

    def set_run(self, run: Run | None) -> None:
        """Draw ``run``'s tracks (None clears them)."""
        self._run = run
        for name, curves in self.curves.items():
            for c in curves:
                self.plots[name].removeItem(c)
            curves.clear()
        if run is None or len(run.times) == 0:
            self._scan_seconds, self._beams = 0.0, 0
            self.sweep_marks.setData([], [])
            for region in self.scan_regions:
                region.setVisible(False)
            return
        self._scan_seconds = 1.0 / float(run.scenario.lidar.rate_hz)
        self._beams = max((len(s.ranges) for s in run.scans), default=0)
        t = np.asarray(run.times, dtype=float)
        n = len(run.followers)
        for track in TRACKS:
            values = track.values(run)
            plot = self.plots[track.name]
            for j in range(values.shape[1]):
                if not np.isfinite(values[:, j]).any():
                    continue  # nothing to draw (a follower the leader never localised)
                robot = 1 + (j % n)
                pen = pg.mkPen(robot_colour(robot), width=1.2)
                if track.two_per_robot and j >= n:
                    pen.setStyle(QtCore.Qt.PenStyle.DashLine)  # the left wheel
                curve = plot.plot(t, values[:, j], pen=pen)
                curve.robot = robot
                self.curves[track.name].append(curve)
        sweeps = np.asarray(run.sweep_times if run.sweep_times is not None else [], dtype=float)
        err_plot = self.plots["error"]
        self.sweep_marks.setData(sweeps, np.zeros_like(sweeps))
        if self.sweep_marks not in err_plot.items:
            err_plot.addItem(self.sweep_marks)
        for region in self.scan_regions:
            region.setRegion((-self._scan_seconds, 0.0))
            region.setVisible(True)
        self.plots[TRACKS[0].name].setXRange(-self._scan_seconds, float(t[-1]), padding=0.02)
        self._on_selection(self.view.selection)
        self._place(self.view.time)

    # -- cursor ---------------------------------------------------------------------------

    def cursor_time(self) -> float:
        return float(self.cursors[0].value())

    def _place(self, x: float) -> None:
        self._moving = True
        try:
            for c in self.cursors:
                c.setValue(x)
        finally:
            self._moving = False

    def _on_time(self, t: float) -> None:
        if self.view.phase != "scan":
            self._place(t)

    def _on_sweep(self, robot: object, beams: int) -> None:
        if self.view.phase == "scan" and self._beams:
            self._place(-self._scan_seconds * (1.0 - beams / self._beams))

    def _on_cursor_dragged(self, line: pg.InfiniteLine) -> None:
        if self._moving or self._run is None:
            return
        x = float(line.value())
        self._place(x)
        if x < 0.0 and self._scan_seconds > 0:
            share = min(max(1.0 + x / self._scan_seconds, 0.0), 1.0)
            self.view.set_phase("scan")
            self.view.set_sweep(None, round(share * self._beams))
        else:
            t_end = float(self._run.times[-1])
            self.view.set_phase("execute")
            self.view.set_time(min(max(x, 0.0), t_end))

    def _on_selection(self, index: object) -> None:
        for curves in self.curves.values():
            for c in curves:
                pen = c.opts["pen"]
                pen.setWidthF(3.0 if c.robot == index else 1.2)
                c.setPen(pen)
