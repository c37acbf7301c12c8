"""Executed trails (step 4): where every robot has been up to the playback time.

All trails are one item that draws each robot's polyline in the robot's colour; waits so
far are one scatter (amber rings where the robot held), collisions another (big red
crosses).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pyqtgraph as pg

from .discs import CachedBoundsScatter
from .layer import Layer
from .lines import ColouredPolylines
from .palette import COLLISION, WAIT

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

Z_TRAILS = -15.0
Z_WAITS = 8.0
Z_COLLISIONS = 9.0
MAX_TRAIL_POINTS = 1500


class TrailsLayer(Layer):
    """Each robot's trail up to ``t``, its waits and the collisions so far.

    Items: ``trails`` (`ColouredPolylines`, each robot in its colour), ``waits`` and
    ``collisions`` (scatters).
    """

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        self.trails = ColouredPolylines(width=2.5, alpha=210)
        self.waits = CachedBoundsScatter(
            symbol="o", size=14, brush=None, pen=pg.mkPen(WAIT, width=2.5)
        )
        self.collisions = CachedBoundsScatter(
            symbol="x", size=22, pen=pg.mkPen("w", width=1), brush=pg.mkBrush(COLLISION)
        )
        self._items: list[pg.GraphicsObject] = [self.trails, self.waits, self.collisions]
        for item, z in zip(self._items, (Z_TRAILS, Z_WAITS, Z_COLLISIONS)):
            item.setZValue(z)
            plot_item.addItem(item, ignoreBounds=True)
        self._times = np.zeros(0)
        self._xy = np.zeros((0, 0, 2))  # (robots, samples + 1, 2), a NaN row at the end
        self._sample_index = np.zeros(0, dtype=int)  # tick of every kept sample
        self._traj = np.zeros((0, 0, 3))
        self._wait_t = np.zeros(0)
        self._wait_xy = np.zeros((0, 2))
        self._hit_t = np.zeros(0)
        self._hit_xy = np.zeros((0, 2))
        self._t = 0.0
        self._shown_marks = (-1, -1)  # waits and collisions drawn
        self._restart = True
        self._visible = True
        self.set_run(None)

    def set_run(self, run: Run | None) -> None:
        """Take ``run``'s trajectory and events; shows the state at t = 0."""
        if run is None or len(getattr(run, "times", ())) == 0:
            self._times = np.zeros(0)
            self._xy = np.zeros((0, 0, 2))
            self._sample_index = np.zeros(0, dtype=int)
            self._traj = np.zeros((0, 0, 3))
            self._wait_t, self._wait_xy = np.zeros(0), np.zeros((0, 2))
            self._hit_t, self._hit_xy = np.zeros(0), np.zeros((0, 2))
            self.set_time(0.0)
            return
        times = np.asarray(run.times, dtype=float)
        traj = np.asarray(run.trajectory, dtype=float)
        # Long runs keep every k-th tick (and the last); set_time adds the exact current pose.
        stride = max(1, int(np.ceil(len(times) / MAX_TRAIL_POINTS)))
        idx = np.arange(0, len(times), stride)
        if idx[-1] != len(times) - 1:
            idx = np.append(idx, len(times) - 1)
        self._times, self._sample_index = times, idx
        self._shown_marks = (-1, -1)
        self._traj = traj
        xy = np.full((traj.shape[1], len(idx) + 1, 2), np.nan)
        xy[:, :-1] = traj[idx, :, :2].transpose(1, 0, 2)
        self._xy = xy
        self._restart = True
        waits, hits = [], []
        for ev in getattr(run, "events", ()):
            if ev.kind == "wait":
                waits.append((ev.t, *self._pose(ev.t)[ev.robot, :2]))
            elif ev.kind == "collision":
                p = self._pose(ev.t)
                xy_hit = p[ev.robot, :2]
                if ev.other is not None and 0 <= ev.other < len(p):
                    xy_hit = 0.5 * (xy_hit + p[ev.other, :2])
                hits.append((ev.t, *xy_hit))
        w = np.array(waits, dtype=float).reshape(-1, 3)
        h = np.array(hits, dtype=float).reshape(-1, 3)
        self._wait_t, self._wait_xy = w[:, 0], w[:, 1:]
        self._hit_t, self._hit_xy = h[:, 0], h[:, 1:]
        self.set_time(0.0)

    def _pose(self, t: float) -> np.ndarray:
        k = int(np.searchsorted(self._times, t, side="right")) - 1
        return self._traj[min(max(k, 0), len(self._times) - 1)]

    def set_time(self, t: float) -> None:
        """Show the trails, waits and collisions up to time ``t``."""
        self._t = float(t)
        if len(self._times) == 0:
            self._restart = True
            self.trails.set_lines([], [])
            self.waits.setData(pos=np.empty((0, 2)))
            self.collisions.setData(pos=np.empty((0, 2)))
            self._shown_marks = (0, 0)
            return
        tick = max(int(np.searchsorted(self._times, t, side="right")) - 1, 0)
        kept = int(np.searchsorted(self._sample_index, tick, side="right"))
        # The kept samples, then the exact pose now.
        self.trails.set_growing(self._xy, kept, self._traj[tick, :, :2], restart=self._restart)
        self._restart = False
        # the markers so far: set again only when one more (or fewer) is due
        waits = int(np.count_nonzero(self._wait_t <= t))
        hits = int(np.count_nonzero(self._hit_t <= t))
        if waits != self._shown_marks[0]:
            self.waits.setData(pos=self._wait_xy[self._wait_t <= t])
        if hits != self._shown_marks[1]:
            self.collisions.setData(pos=self._hit_xy[self._hit_t <= t])
        self._shown_marks = (waits, hits)

    def time(self) -> float:
        """The time shown."""
        return self._t

    def trail_points(self) -> int:
        """Finite points in the trails curve (for tests)."""
        x, _ = self.trails.getData()
        return 0 if x is None else int(np.isfinite(x).sum())
