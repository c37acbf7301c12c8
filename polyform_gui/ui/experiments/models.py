"""The summary and raw-rows tables of a sweep (Qt item models)."""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from typing import Any

from PySide6 import QtCore, QtGui
from PySide6.QtCore import Qt

from ...core.experiments import (
    Experiment,
    Row,
    summarise,
)
from ..figures import method_colour
from .fields import DASH, cell_text, column_label, format_value, swatch

# Raw rows table: the metrics shown after the configuration, trial and seed.
ROW_METRICS = (
    ("success", "success"),
    ("completion_time", "completion (s)"),
    ("efficiency", "efficiency (%)"),
    ("total_path_length", "total path (cm)"),
    ("waits", "waits"),
    ("collisions", "collisions"),
    ("min_separation", "min separation (cm)"),
    ("failure", "failure"),
)

SUMMARY_STATS = (
    ("trials", "trials done"),
    ("success_pct", "success (%) [95 % CI]"),
    ("completion", "completion time (s) [95 % CI]"),
    ("efficiency_mean", "efficiency (%)"),
)


class SummaryModel(QtCore.QAbstractTableModel):
    """One line per configuration, in grid order: trials done, success, time, efficiency."""

    def __init__(self, parent: QtCore.QObject | None = None) -> None:
        super().__init__(parent)
        self._columns: tuple[str, ...] = ()
        self._configs: list[tuple[tuple[str, Any], ...]] = []
        self._stats: dict[tuple[Any, ...], dict[str, Any]] = {}
        self._trials = 0

    def reset(self, exp: Experiment | None) -> None:
        """Show every configuration of ``exp`` with no trials done yet."""
        self.beginResetModel()
        self._columns = exp.columns if exp else ()
        self._configs = exp.configurations() if exp else []
        self._trials = exp.trials if exp else 0
        self._stats = {}
        self.endResetModel()

    def update(self, rows: Sequence[Row]) -> None:
        """Recompute the statistics from all rows so far (``rows`` with nan, not None)."""
        self._stats = {
            tuple(s[c] for c in self._columns): s for s in summarise(rows, self._columns)
        }
        if self._configs:
            last = self.index(len(self._configs) - 1, self.columnCount() - 1)
            self.dataChanged.emit(self.index(0, 0), last)

    def stats(self, row: int) -> dict[str, Any] | None:
        """The summary of line ``row`` (None before its first trial)."""
        return self._stats.get(tuple(v for _, v in self._configs[row]))

    def rowCount(self, parent: QtCore.QModelIndex | None = None) -> int:  # noqa: N802
        """One row per configuration of the grid."""
        return 0 if parent is not None and parent.isValid() else len(self._configs)

    def columnCount(self, parent: QtCore.QModelIndex | None = None) -> int:  # noqa: N802
        """The grid's columns, then one per summary statistic (`SUMMARY_STATS`)."""
        if parent is not None and parent.isValid():
            return 0
        return len(self._columns) + len(SUMMARY_STATS) if self._columns else 0

    def headerData(  # noqa: N802
        self, section: int, orientation: Qt.Orientation, role: int = Qt.ItemDataRole.DisplayRole
    ) -> Any:
        """The column titles, and a tooltip saying how each statistic is computed."""
        if orientation != Qt.Orientation.Horizontal:
            return None
        n = len(self._columns)
        if role == Qt.ItemDataRole.DisplayRole:
            if section < n:
                return column_label(self._columns[section])
            return SUMMARY_STATS[section - n][1]
        if role == Qt.ItemDataRole.ToolTipRole and section >= n:
            return {
                "trials": "Trials finished for this configuration, of those asked for",
                "success_pct": "Share of trials where every follower reached its goal "
                "without a collision, with its Wilson 95 % confidence interval",
                "completion": "Mean completion time of the successful trials, with its "
                "Student-t 95 % confidence interval",
                "efficiency_mean": "Mean efficiency over all trials: ideal time over "
                "actual time, in percent (Fig. 10)",
            }[SUMMARY_STATS[section - n][0]]
        return None

    def data(self, index: QtCore.QModelIndex, role: int = Qt.ItemDataRole.DisplayRole) -> Any:
        """A configuration's values (the method with its colour), then its statistics so far,
        right-aligned, and grey until its first trial finishes."""
        if not index.isValid():
            return None
        config = self._configs[index.row()]
        n = len(self._columns)
        col = index.column()
        if col < n:
            name, value = config[col]
            if role == Qt.ItemDataRole.DisplayRole:
                return cell_text(name, value)
            if role == Qt.ItemDataRole.DecorationRole and name == "method":
                return swatch(method_colour(str(value)))
            return None
        stat = SUMMARY_STATS[col - n][0]
        s = self.stats(index.row())
        if role == Qt.ItemDataRole.TextAlignmentRole:
            return Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter
        if role == Qt.ItemDataRole.ForegroundRole and s is None:
            return QtGui.QBrush(QtGui.QColor("#999999"))
        if role != Qt.ItemDataRole.DisplayRole:
            return None
        if stat == "trials":
            return f"{s['trials'] if s else 0} / {self._trials}"
        if s is None:
            return DASH
        if stat == "completion":
            mean = s["completion_time_mean"]
            low, high = s["completion_time_low"], s["completion_time_high"]
            if not math.isfinite(mean):
                return DASH
            if not (math.isfinite(low) and math.isfinite(high)):
                return f"{mean:.2f}"
            return f"{mean:.2f} [{low:.2f}, {high:.2f}]"
        if stat == "success_pct":
            low, high = s["success_low"], s["success_high"]
            return f"{s[stat]:.1f} [{low:.1f}, {high:.1f}]"
        return format_value(float(s[stat]), 1)


class RowsModel(QtCore.QAbstractTableModel):
    """Every finished trial, one line each, kept in the CSV's order (grid, then trial)."""

    def __init__(self, parent: QtCore.QObject | None = None) -> None:
        super().__init__(parent)
        self._columns: tuple[str, ...] = ()
        self._order: dict[tuple[Any, ...], int] = {}
        self._keys: list[tuple[int, int]] = []
        self._rows: list[Row] = []

    def reset(self, exp: Experiment | None, rows: Sequence[Row] = ()) -> None:
        """Empty the table for ``exp`` (then ``rows``, when a sweep resumes)."""
        self.beginResetModel()
        self._columns = exp.columns if exp else ()
        self._order = {
            tuple(v for _, v in c): i for i, c in enumerate(exp.configurations() if exp else [])
        }
        self._keys, self._rows = [], []
        for row in rows:
            self._insert(row)
        self.endResetModel()

    def _key(self, row: Row) -> tuple[int, int]:
        return (self._order[tuple(row[c] for c in self._columns)], int(row["trial"]))

    def _insert(self, row: Row) -> int:
        key = self._key(row)
        at = bisect.bisect(self._keys, key)
        self._keys.insert(at, key)
        self._rows.insert(at, row)
        return at

    def add(self, rows: Sequence[Row]) -> None:
        """Insert newly finished rows in their places."""
        for row in rows:
            at = bisect.bisect(self._keys, self._key(row))
            self.beginInsertRows(QtCore.QModelIndex(), at, at)
            self._insert(row)
            self.endInsertRows()

    def row(self, i: int) -> Row:
        """The ``i``-th line's row (configuration, trial, seed, metrics)."""
        return self._rows[i]

    @property
    def headers(self) -> list[str]:
        """The column titles: the grid's fields, trial, layout seed, then the metrics."""
        return [
            *(column_label(c) for c in self._columns),
            "trial",
            "layout seed",
            *(label for _, label in ROW_METRICS),
        ]

    def rowCount(self, parent: QtCore.QModelIndex | None = None) -> int:  # noqa: N802
        """One row per finished trial."""
        return 0 if parent is not None and parent.isValid() else len(self._rows)

    def columnCount(self, parent: QtCore.QModelIndex | None = None) -> int:  # noqa: N802
        """The grid's columns, trial and seed, then one per metric (`ROW_METRICS`)."""
        if parent is not None and parent.isValid() or not self._columns:
            return 0
        return len(self._columns) + 2 + len(ROW_METRICS)

    def headerData(  # noqa: N802
        self, section: int, orientation: Qt.Orientation, role: int = Qt.ItemDataRole.DisplayRole
    ) -> Any:
        """The column titles (a tooltip on the seed's), and row numbers from 1."""
        if (
            role == Qt.ItemDataRole.ToolTipRole
            and orientation == Qt.Orientation.Horizontal
            and self._name(section) == "seed"
        ):
            return (
                "The seed of the trial's random layout; the run's sensor-noise seed is the "
                "scenario's own (the Scenario dock's Seed), the same for every trial"
            )
        if role != Qt.ItemDataRole.DisplayRole:
            return None
        if orientation == Qt.Orientation.Horizontal:
            return self.headers[section]
        return str(section + 1)

    def _name(self, col: int) -> str:
        n = len(self._columns)
        if col < n:
            return self._columns[col]
        if col < n + 2:
            return ("trial", "seed")[col - n]
        return ROW_METRICS[col - n - 2][0]

    def data(self, index: QtCore.QModelIndex, role: int = Qt.ItemDataRole.DisplayRole) -> Any:
        """A trial's cell: numbers right-aligned, the method with its colour, a failed trial's
        success in red, and a tooltip saying that a double click opens the trial."""
        if not index.isValid():
            return None
        row = self._rows[index.row()]
        name = self._name(index.column())
        value = row.get(name)
        if role == Qt.ItemDataRole.DisplayRole:
            if name == "failure" and not value:
                return ""
            return cell_text(name, value)
        if role == Qt.ItemDataRole.DecorationRole and name == "method":
            return swatch(method_colour(str(value)))
        if role == Qt.ItemDataRole.ForegroundRole and name == "success" and not value:
            return QtGui.QBrush(QtGui.QColor("#C0392B"))
        if role == Qt.ItemDataRole.TextAlignmentRole and isinstance(value, int | float):
            return Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter
        if role == Qt.ItemDataRole.ToolTipRole:
            return "Double-click to open this trial in the arena"
        return None
