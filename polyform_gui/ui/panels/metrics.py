"""A run's numbers: the summary metrics, each follower's part, and methods side by side.

Efficiency is the paper's measure (Fig. 10): the ideal completion time over the actual
one, in percent.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui, QtWidgets

from polyform_gui.core.replay import is_replayed

from ..arena.palette import COLLISION, method_hex, robot_label
from ..figures import placeholder

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

DASH = "—"
FAILED_BAR = "#d9d9d9"
CHART_MIN_HEIGHT = 220


def method_tick(method: str) -> str:
    """A method's name on two lines at its hyphen, so neighbouring bar labels never touch."""
    return method.replace("-", "\n", 1)


def fmt(value: Any, digits: int = 2, unit: str = "") -> str:
    """A number for a table cell: fixed digits, an em dash for nan/None."""
    if value is None:
        return DASH
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, int | np.integer):
        return f"{int(value)}{unit}"
    v = float(value)
    if math.isnan(v):
        return DASH
    if math.isinf(v):
        return "∞"
    return f"{v:.{digits}f}{unit}"


def _outcome(m: Any) -> str:
    return "success" if m.success else f"failed: {m.failure or 'unknown'}"


# (label, how to read it from a Run) for the summary table
SUMMARY_ROWS: tuple[tuple[str, Callable[[Any], str]], ...] = (
    ("outcome", lambda r: _outcome(r.metrics)),
    ("method / solver", lambda r: f"{r.method} / {r.solver}"),
    ("completion time", lambda r: fmt(r.metrics.completion_time, 2, " s")),
    ("ideal time", lambda r: fmt(r.metrics.ideal_time, 2, " s")),
    ("efficiency", lambda r: fmt(r.metrics.efficiency, 1, " %")),
    ("total path", lambda r: fmt(r.metrics.total_path_length, 1, " cm")),
    ("waits", lambda r: fmt(int(r.metrics.waits))),
    ("min separation", lambda r: fmt(r.metrics.min_separation, 2, " cm")),
    ("collisions", lambda r: fmt(int(r.metrics.collisions))),
    ("obstacle contacts", lambda r: fmt(int(r.metrics.obstacle_contacts))),
    ("localised", lambda r: f"{int(r.metrics.localised)} / {len(r.followers)}"),
    ("localisation error mean", lambda r: fmt(r.metrics.localisation_error_mean, 2, " cm")),
    ("localisation error max", lambda r: fmt(r.metrics.localisation_error_max, 2, " cm")),
    ("heading error mean", lambda r: fmt(r.metrics.heading_error_mean, 2, "°")),
    ("sum cost (eq. 24)", lambda r: fmt(r.metrics.sum_cost, 2, " cm")),
    ("max cost (eq. 37)", lambda r: fmt(r.metrics.max_cost, 2, " cm")),
)

# the rows that compare the leader's first estimates with the truth
TRUTH_ROWS = ("localisation error mean", "localisation error max", "heading error mean")

FOLLOWER_COLUMNS = ("robot", "goal", "path length", "arrival", "waits", "estimate error")

# (label, how to read it from a Run) for the comparison table
COMPARISON_ROWS: tuple[tuple[str, Callable[[Any], str]], ...] = (
    ("completion time (s)", lambda r: fmt(r.metrics.completion_time, 2)),
    ("efficiency (%)", lambda r: fmt(r.metrics.efficiency, 1)),
    ("total path (cm)", lambda r: fmt(r.metrics.total_path_length, 1)),
    ("waits", lambda r: fmt(int(r.metrics.waits))),
    ("collisions", lambda r: fmt(int(r.metrics.collisions))),
    ("obstacle contacts", lambda r: fmt(int(r.metrics.obstacle_contacts))),
    ("success", lambda r: "yes" if r.metrics.success else "no"),
)


def _estimate_error(f: Any) -> float:
    if f.estimated_pose is None:
        return math.nan
    return math.hypot(f.estimated_pose[0] - f.true_pose[0], f.estimated_pose[1] - f.true_pose[1])


def _table(rows: int, columns: int) -> QtWidgets.QTableWidget:
    t = QtWidgets.QTableWidget(rows, columns)
    t.setEditTriggers(QtWidgets.QAbstractItemView.EditTrigger.NoEditTriggers)
    t.setSelectionBehavior(QtWidgets.QAbstractItemView.SelectionBehavior.SelectRows)
    t.setAlternatingRowColors(True)
    t.verticalHeader().setSectionResizeMode(QtWidgets.QHeaderView.ResizeMode.Fixed)
    t.verticalHeader().setDefaultSectionSize(t.fontMetrics().height() + 6)
    return t


def _item(text: str, *, right: bool = True, tip: str = "") -> QtWidgets.QTableWidgetItem:
    it = QtWidgets.QTableWidgetItem(text)
    align = QtCore.Qt.AlignmentFlag.AlignRight if right else QtCore.Qt.AlignmentFlag.AlignLeft
    it.setTextAlignment(align | QtCore.Qt.AlignmentFlag.AlignVCenter)
    if tip:
        it.setToolTip(tip)
    return it


class MetricsPanel(QtWidgets.QWidget):
    """The run's metrics, a per-follower table and a comparison of methods."""

    def __init__(self, parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self.summary = _table(len(SUMMARY_ROWS), 1)
        self.summary.setHorizontalHeaderLabels(["value"])
        self.summary.setVerticalHeaderLabels([label for label, _ in SUMMARY_ROWS])
        self.summary.horizontalHeader().setStretchLastSection(True)
        # The outcome of a failed run names every reason: it wraps in a row as tall as it
        # needs, instead of being cut at the column's edge.
        self.summary.setWordWrap(True)
        self.summary.verticalHeader().setSectionResizeMode(
            0, QtWidgets.QHeaderView.ResizeMode.ResizeToContents
        )

        self.followers = _table(0, len(FOLLOWER_COLUMNS))
        self.followers.setHorizontalHeaderLabels(list(FOLLOWER_COLUMNS))
        self.followers.verticalHeader().hide()
        # Columns as wide as their headers and cells ("path length" used to lose its "p").
        header = self.followers.horizontalHeader()
        header.setSectionResizeMode(QtWidgets.QHeaderView.ResizeMode.ResizeToContents)
        header.setStretchLastSection(True)

        self.comparison = _table(len(COMPARISON_ROWS), 0)
        self.comparison.setVerticalHeaderLabels([label for label, _ in COMPARISON_ROWS])
        self.comparison.horizontalHeader().setSectionResizeMode(
            QtWidgets.QHeaderView.ResizeMode.Stretch
        )
        # five two-line method names fit the dock's width in a slightly smaller font
        head_font = QtGui.QFont(self.comparison.font())
        head_font.setPointSizeF(max(head_font.pointSizeF() - 1.5, 6.0))
        self.comparison.horizontalHeader().setFont(head_font)
        self.comparison.setSizeAdjustPolicy(
            QtWidgets.QAbstractScrollArea.SizeAdjustPolicy.AdjustToContents
        )
        self.comparison.setSizePolicy(
            QtWidgets.QSizePolicy.Policy.Expanding, QtWidgets.QSizePolicy.Policy.Maximum
        )
        self.chart = pg.GraphicsLayoutWidget()
        self.chart.setMinimumHeight(CHART_MIN_HEIGHT)
        self.time_plot = self.chart.addPlot(row=0, col=0, title="completion time (s)")
        self.path_plot = self.chart.addPlot(row=1, col=0, title="total path (cm)")
        tick_font = QtGui.QFont()
        tick_font.setPointSizeF(max(tick_font.pointSizeF() - 1.0, 6.0))
        for p in (self.time_plot, self.path_plot):
            p.setMouseEnabled(x=False, y=False)
            p.hideButtons()
            p.showGrid(x=False, y=True, alpha=0.2)
            p.getAxis("bottom").setStyle(tickFont=tick_font)
            # Room for the two-line method names under the bars.
            p.getAxis("bottom").setHeight(2 * QtGui.QFontMetrics(tick_font).height() + 12)
        self._bars: list[pg.BarGraphItem] = []
        self.notes = [placeholder(p, "no comparison yet") for p in (self.time_plot, self.path_plot)]

        compare = QtWidgets.QWidget()
        cl = QtWidgets.QVBoxLayout(compare)
        cl.setContentsMargins(0, 0, 0, 0)
        cl.addWidget(self.comparison)
        cl.addWidget(self.chart, 1)
        self.compare_hint = QtWidgets.QLabel("Run a comparison to fill this page.")
        self.compare_hint.setStyleSheet("color: #666;")
        cl.addWidget(self.compare_hint)
        # The page scrolls rather than asking the window for its full height.
        compare_scroll = QtWidgets.QScrollArea()
        compare_scroll.setWidgetResizable(True)
        compare_scroll.setFrameShape(QtWidgets.QFrame.Shape.NoFrame)
        compare_scroll.setWidget(compare)

        self.tabs = QtWidgets.QTabWidget()
        self.tabs.addTab(self.summary, "Run")
        self.tabs.addTab(self.followers, "Followers")
        self.tabs.addTab(compare_scroll, "Compare")
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addWidget(self.tabs)
        self._comparison: dict[str, Any] = {}
        self.set_run(None)
        self.set_comparison(None)

    # -- run ------------------------------------------------------------------------------

    def set_run(self, run: Run | None) -> None:
        """Show ``run``'s metrics (None clears)."""
        self.summary.blockSignals(True)
        self.followers.blockSignals(True)
        try:
            # real sweeps (File > Open scans) have no truth to measure an estimate against
            real = run is not None and is_replayed(run)
            for row, (label, read) in enumerate(SUMMARY_ROWS):
                text = DASH if run is None else read(run)
                if real and label in TRUTH_ROWS:
                    text = f"{DASH} (real scans)"
                it = _item(text, right=row > 1)
                if row == 0 and run is not None:
                    colour = "#1b7f3b" if run.metrics.success else COLLISION
                    it.setForeground(QtGui.QBrush(QtGui.QColor(colour)))
                    font = it.font()
                    font.setBold(True)
                    it.setFont(font)
                    it.setToolTip(text)
                self.summary.setItem(row, 0, it)
            fol = () if run is None else tuple(run.followers)
            self.followers.setRowCount(len(fol))
            for row, f in enumerate(fol):
                cells = (
                    robot_label(int(f.robot)),
                    f"G{int(f.goal_index) + 1}",  # as the arena labels the goals
                    fmt(f.path_length, 1, " cm"),
                    fmt(f.arrival_time, 2, " s"),
                    fmt(int(f.waits)),
                    DASH if f.estimated_pose is None or real else fmt(_estimate_error(f), 2, " cm"),
                )
                for col, text in enumerate(cells):
                    tip = "not localised" if col == 5 and f.estimated_pose is None else ""
                    self.followers.setItem(row, col, _item(text, right=col > 1, tip=tip))
        finally:
            self.summary.blockSignals(False)
            self.followers.blockSignals(False)

    def summary_text(self, label: str) -> str:
        """The summary table's cell for ``label`` (for tests and copying)."""
        for row, (name, _) in enumerate(SUMMARY_ROWS):
            if name == label:
                it = self.summary.item(row, 0)
                return "" if it is None else it.text()
        raise KeyError(label)

    # -- comparison -----------------------------------------------------------------------

    def set_comparison(self, runs: dict[str, Any] | None) -> None:
        """One column per method (and one bar per method in the charts); None clears."""
        self._comparison = dict(runs or {})
        names = list(self._comparison)
        t = self.comparison
        t.blockSignals(True)
        try:
            t.setColumnCount(len(names))
            # Long method names break at their hyphens (dropped) so the columns stay narrow.
            t.setHorizontalHeaderLabels([name.replace("-", "\n") for name in names])
            for col, name in enumerate(names):
                run = self._comparison[name]
                for row, (_label, read) in enumerate(COMPARISON_ROWS):
                    t.setItem(row, col, _item(read(run)))
        finally:
            t.blockSignals(False)
        self.compare_hint.setVisible(not names)
        self._draw_bars(names)

    def comparison_text(self, method: str, label: str) -> str:
        """The comparison table's cell for ``method`` and row ``label``."""
        col = list(self._comparison).index(method)
        row = [name for name, _ in COMPARISON_ROWS].index(label)
        it = self.comparison.item(row, col)
        return "" if it is None else it.text()

    def _draw_bars(self, names: list[str]) -> None:
        for plot in (self.time_plot, self.path_plot):
            for bar in self._bars:
                if bar in plot.items:
                    plot.removeItem(bar)
        self._bars = []
        ticks = [[(i, method_tick(name)) for i, name in enumerate(names)]]
        for note in self.notes:
            note.setVisible(not names)
        for plot, read in (
            (self.time_plot, lambda r: r.metrics.completion_time),
            (self.path_plot, lambda r: r.metrics.total_path_length),
        ):
            plot.getAxis("bottom").setTicks(ticks)
            if not names:
                # no old method names, and no numbers of the old scale
                plot.getAxis("left").setTicks([[]])
                plot.setXRange(0.0, 1.0, padding=0)
                plot.setYRange(0.0, 1.0, padding=0)
                continue
            plot.getAxis("left").setTicks(None)
            values = np.array([float(read(self._comparison[n])) for n in names])
            values = np.where(np.isfinite(values), values, 0.0)
            brushes = [
                pg.mkBrush(method_hex(n) if self._comparison[n].metrics.success else FAILED_BAR)
                for n in names
            ]
            bar = pg.BarGraphItem(
                x=np.arange(len(names)),
                height=values,
                width=0.6,
                brushes=brushes,
                pen=pg.mkPen("#333", width=1),
            )
            plot.addItem(bar)
            self._bars.append(bar)
            plot.setXRange(-0.6, len(names) - 0.4, padding=0)
            plot.setYRange(0, max(float(values.max()), 1e-9) * 1.12, padding=0)

    def bar_heights(self) -> list[list[float]]:
        """Heights of the completion-time and total-path bars (for tests)."""
        return [list(np.asarray(b.opts["height"], dtype=float)) for b in self._bars]
