"""Planned visible-tangent paths (step 3) and their DDA rasters (eqs. 26-36).

Every follower's arc + tangent line is one NaN-broken curve; the turn circles are a
second, faint one; tangent points and raster points are scatters. For the permutation
explorer the layer also draws a Heap candidate's estimate-to-vertex lines beside the
chosen assignment's.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui

from .discs import PassiveScatter
from .estimates import circles_xy
from .layer import Layer
from .lines import ColouredPolylines
from .palette import CANDIDATE, CHOSEN, robot_colour

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

Z_CIRCLES = -12.0
Z_PATHS = -10.0
Z_RASTER = -9.0
Z_LINES = -8.0
SAMPLE_DS = 1.0


def _nan_join(parts: Sequence[np.ndarray]) -> np.ndarray:
    """Concatenate (k, 2) polylines with a NaN row after each, for ``connect="finite"``."""
    if not parts:
        return np.empty((0, 2))
    gap = np.full((1, 2), np.nan)
    return np.concatenate([p for part in parts for p in (part, gap)])


def _set_curve(curve: pg.PlotCurveItem, xy: np.ndarray, connect: str) -> None:
    """Set a curve's data, keeping pyqtgraph away from all-NaN arrays (it warns)."""
    if len(xy) == 0 or not np.isfinite(xy).any():
        curve.setData(np.empty(0), np.empty(0), connect=connect)
    else:
        curve.setData(xy[:, 0], xy[:, 1], connect=connect)


class PathsLayer(Layer):
    """Planned paths, turn circles, tangent points, rasters and candidate lines.

    Items: ``paths``, ``circles``, ``candidate`` and ``chosen`` (curves), ``tangents`` and
    ``raster`` (scatters).
    """

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        self.circles = pg.PlotCurveItem(
            pen=pg.mkPen(QtGui.QColor(120, 130, 145, 70), width=1), connect="finite"
        )
        # Line styles, one per kind: planned paths dashed in their robot's colour, trails
        # solid (trails.py), the formation dotted grey (goals.py), Heap candidates dash-dot.
        self.paths = ColouredPolylines(width=1.6, alpha=200, style=QtCore.Qt.PenStyle.DashLine)
        self.tangents = PassiveScatter(size=7, symbol="d", pen=pg.mkPen("w", width=1))
        self.raster = PassiveScatter(
            size=3, symbol="s", pen=None, brush=pg.mkBrush(40, 40, 50, 150)
        )
        cand_pen = pg.mkPen(CANDIDATE, width=1.5, style=QtCore.Qt.PenStyle.DashDotLine)
        self.candidate = pg.PlotCurveItem(pen=cand_pen, connect="pairs")
        self.chosen = pg.PlotCurveItem(pen=pg.mkPen(CHOSEN, width=2.5), connect="pairs")
        self._items: list[pg.GraphicsObject] = [
            self.circles,
            self.paths,
            self.tangents,
            self.raster,
            self.candidate,
            self.chosen,
        ]
        for item, z in zip(
            self._items, (Z_CIRCLES, Z_PATHS, Z_PATHS + 0.5, Z_RASTER, Z_LINES, Z_LINES + 0.5)
        ):
            item.setZValue(z)
            plot_item.addItem(item, ignoreBounds=True)
        self._run: Any | None = None
        self._raster_on = False
        self._raster_xy: np.ndarray | None = None
        self._perm: tuple[int, ...] | None = None
        self._visible = True
        self.set_run(None)

    # -- data -----------------------------------------------------------------------------

    def set_run(self, run: Run | None) -> None:
        """Draw ``run``'s planned paths (None clears the layer); keeps the raster toggle."""
        self._run = run
        self._raster_xy = None
        self._perm = None
        paths = [p for p in (getattr(run, "paths", None) or ()) if p is not None]
        owners = [i + 1 for i, p in enumerate(getattr(run, "paths", None) or ()) if p is not None]
        self.paths.set_lines([np.asarray(p.sample(SAMPLE_DS))[:, :2] for p in paths], owners)
        centres = np.array(
            [p.centre for p in paths if p.centre is not None and p.arc_length > 0.0], dtype=float
        ).reshape(-1, 2)
        radii = [p.turn_radius for p in paths if p.centre is not None and p.arc_length > 0.0]
        rings = [circles_xy(c[None], r)[:-1] for c, r in zip(centres, radii)]
        _set_curve(self.circles, _nan_join(rings), "finite")
        tp = np.array([p.tangent_point for p in paths], dtype=float).reshape(-1, 2)
        if len(tp):
            self.tangents.setData(pos=tp, brush=[pg.mkBrush(robot_colour(i)) for i in owners])
        else:
            self.tangents.setData(pos=np.empty((0, 2)))
        self._draw_raster()
        self.set_candidate_lines(None)

    def set_raster(self, on: bool) -> None:
        """Show (or hide) each path's DDA raster points (eqs. 26-36; the robots steer
        through them with ``motion.path = "raster"``)."""
        self._raster_on = bool(on)
        self._draw_raster()

    def raster_shown(self) -> bool:
        """Whether the raster points are on."""
        return self._raster_on

    def _draw_raster(self) -> None:
        if not self._raster_on or self._run is None:
            self.raster.setData(pos=np.empty((0, 2)))
            return
        if self._raster_xy is None:
            parts = [
                np.asarray(p.raster(1.0, 1.0), dtype=float)
                for p in (getattr(self._run, "paths", None) or ())
                if p is not None
            ]
            self._raster_xy = np.concatenate(parts) if parts else np.empty((0, 2))
        self.raster.setData(pos=self._raster_xy)

    # -- candidates -----------------------------------------------------------------------

    def set_candidate_lines(self, perm: Sequence[int] | None) -> None:
        """Lines from each follower's estimate to its vertex under ``perm`` (perm[i] = goal
        of follower i+1), beside the chosen assignment's; None hides both.
        """
        self._perm = None if perm is None else tuple(int(g) for g in perm)
        run = self._run
        if self._perm is None or run is None:
            _set_curve(self.candidate, np.empty((0, 2)), "pairs")
            _set_curve(self.chosen, np.empty((0, 2)), "pairs")
            return
        starts = self._estimate_xy(run)
        goals = np.asarray(run.goals, dtype=float).reshape(-1, 2)
        _set_curve(self.candidate, self._pairs(starts, goals, self._perm), "pairs")
        chosen = getattr(getattr(run, "assignment", None), "goal_of", None)
        chosen_xy = np.empty((0, 2)) if chosen is None else self._pairs(starts, goals, chosen)
        _set_curve(self.chosen, chosen_xy, "pairs")

    def candidate_perm(self) -> tuple[int, ...] | None:
        """The candidate whose lines are drawn, or None."""
        return self._perm

    @staticmethod
    def _estimate_xy(run: Any) -> np.ndarray:
        ests = run.localization.estimates
        out = np.full((len(ests), 2), np.nan)
        for k, e in enumerate(ests):
            if e is not None:
                out[k] = (e.x, e.y)
        return out

    @staticmethod
    def _pairs(starts: np.ndarray, goals: np.ndarray, perm: Sequence[int]) -> np.ndarray:
        rows = [
            (starts[i], goals[int(g)])
            for i, g in enumerate(perm)
            if i < len(starts) and 0 <= int(g) < len(goals) and np.isfinite(starts[i]).all()
        ]
        return np.array(rows, dtype=float).reshape(-1, 2)
