"""The live summary plots of a sweep (the panels of ``polyform figure``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtWidgets
from PySide6.QtCore import Qt

from ...core.experiments import (
    Experiment,
    Row,
)
from ..figures import (
    PANELS,
    dodge,
    error_bars,
    method_colour,
    method_symbol,
    placeholder,
    success_range,
    summary,
)
from .fields import cell_text, column_label, plotted_variables


@dataclass
class _Series:
    curve: pg.PlotDataItem
    bars: pg.ErrorBarItem | None


class LivePlots(pg.GraphicsLayoutWidget):
    """The summary panels of ``polyform figure``, kept up to date as rows arrive.

    One row of panels per swept variable (success %, completion time with its 95 % CI,
    efficiency), one line per method, in the method's colour everywhere. The panels are
    made once per sweep and their data replaced, so zoom and pan survive an update.
    """

    def __init__(self, parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self.setBackground("w")
        self._title: Any = None
        self._panels: list[tuple[str, str, dict[Any, float], dict[str, _Series]]] = []
        self._success_ranges: dict[str, tuple[float, float]] = {}  # last set, per variable
        self._offsets: dict[tuple[str, str], dict[str, float]] = {}
        self._legend_samples: list[pg.PlotDataItem] = []
        self.notes: list[Any] = []  # "no data yet", one a panel, until its first rows
        self.setToolTip("Summary of the trials so far; drag to pan, wheel to zoom")

    def reset(self, exp: Experiment | None, title: str = "") -> None:
        """New, empty panels for ``exp``'s swept variables and methods."""
        self.clear()
        self._panels = []
        self._success_ranges = {}
        self._offsets = {}
        self._legend_samples = []
        self.notes = []
        self._title = None
        if exp is None:
            return
        grid = dict(exp.grid)
        methods = [str(m) for m in grid.get("method", (exp.base.method,))]
        self._title = self.addLabel(title, colspan=len(PANELS), size="12pt", color="k")
        self.nextRow()
        # One legend for all panels, in a row of its own: inside a panel it hides data.
        legend = pg.LegendItem(colCount=len(methods), labelTextColor="k", frame=False)
        self.addItem(legend, colspan=len(PANELS))
        self.ci.layout.setAlignment(legend, Qt.AlignmentFlag.AlignHCenter)
        self.nextRow()
        for x in plotted_variables(exp):
            values = sorted(grid[x], key=lambda v: (isinstance(v, str), v))
            numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
            pos = {v: (float(v) if numeric else float(i)) for i, v in enumerate(values)}
            lo, hi = min(pos.values()), max(pos.values())
            pad = 0.12 * (hi - lo) if hi > lo else 0.5
            for first, (key, label, err) in enumerate(PANELS):
                plot = self.addPlot()
                plot.showGrid(x=True, y=True, alpha=0.25)
                plot.setLabel("bottom", column_label(x), color="k")
                plot.setLabel("left", label, color="k")
                for ax in ("left", "bottom"):
                    plot.getAxis(ax).setPen("k")
                    plot.getAxis(ax).setTextPen("k")
                plot.getAxis("bottom").setTicks([[(p, cell_text(x, v)) for v, p in pos.items()]])
                plot.setXRange(lo - pad, hi + pad, padding=0)
                if key in ("success_pct", "efficiency_mean"):
                    plot.setYRange(-2, 105, padding=0)
                series: dict[str, _Series] = {}
                for m in methods:
                    colour = method_colour(m)
                    curve = plot.plot(
                        [],
                        [],
                        pen=pg.mkPen(colour, width=2),
                        symbol=method_symbol(m),
                        symbolBrush=colour,
                        symbolPen=colour,
                        symbolSize=7,
                    )
                    bars = None
                    if err:
                        bars = pg.ErrorBarItem(beam=0.0, pen=pg.mkPen(colour, width=1.5))
                        bars.setVisible(False)
                        plot.addItem(bars)
                    series[m] = _Series(curve, bars)
                    if first == 0 and not self._panels:
                        # A sample item of its own: the curve's sample stays grey until the
                        # curve has data.
                        sample = pg.PlotDataItem(
                            [0.0],
                            [0.0],
                            pen=pg.mkPen(colour, width=2),
                            symbol=method_symbol(m),
                            symbolBrush=colour,
                            symbolPen=colour,
                            symbolSize=7,
                        )
                        legend.addItem(sample, m)
                        self._legend_samples.append(sample)
                self.notes.append(placeholder(plot))
                gaps = np.diff(sorted(pos.values()))
                step = 0.08 * (float(gaps.min()) if len(gaps) else 1.0)
                self._offsets[(x, key)] = dodge(methods, step)
                self._panels.append((x, key, pos, series))
            self.nextRow()

    def set_title(self, text: str) -> None:
        """The line above the panels (the sweep and how many trials it holds)."""
        if self._title is not None:
            self._title.setText(text, size="12pt", color="k")

    def update_rows(self, rows: Sequence[Row]) -> None:
        """Redraw every panel from all rows so far (``rows`` with nan, not None)."""
        by_x: dict[str, dict[str, dict[Any, dict[str, float]]]] = {}
        for (x, key, pos, series), note in zip(self._panels, self.notes):
            if x not in by_x:
                by_x[x] = summary(rows, x) if rows else {}
            data = by_x[x]
            err = next(e for k, _, e in PANELS if k == key)
            shown: list[float] = []
            lows: list[float] = []
            for m, s in series.items():
                per_x = data.get(m, {})
                xs = [v for v in pos if v in per_x]
                xv = np.array([pos[v] for v in xs], dtype=float) + self._offsets[(x, key)][m]
                yv = np.array([per_x[v][key] for v in xs], dtype=float)
                good = np.isfinite(yv)
                s.curve.setData(xv[good], yv[good])
                shown.extend(yv[good].tolist())
                if key == "success_pct":
                    lows.extend(per_x[v]["success_low"] for v, ok in zip(xs, good) if ok)
                if s.bars is not None and err:
                    top, bottom = error_bars(per_x, xs, key)
                    if good.any():
                        s.bars.setData(x=xv[good], y=yv[good], top=top[good], bottom=bottom[good])
                    s.bars.setVisible(bool(good.any()))
            note.setVisible(not shown)
            if key == "success_pct" and series:
                # As in `polyform figure`: zoomed to the rates, which sit near 100, with
                # room for their intervals. Set only when they move the range, so a zoom
                # of the user's survives.
                wanted = success_range(shown, lows)
                view = next(iter(series.values())).curve.getViewBox()
                if view is not None and self._success_ranges.get(x) != wanted:
                    self._success_ranges[x] = wanted
                    view.setYRange(*wanted, padding=0)
