"""The matrices A (distances, eq. 10) and B (bearings, eq. 11) as the robots saw them.

Row i is the observer, column j the robot it saw; a pair that was not seen is "—".
Bearings are shown in degrees, in the observer's frame.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

from ..arena.palette import robot_label

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

DASH = "—"
_DISPLAY = QtCore.Qt.ItemDataRole.DisplayRole
_ALIGN = QtCore.Qt.ItemDataRole.TextAlignmentRole
_FOREGROUND = QtCore.Qt.ItemDataRole.ForegroundRole
_TOOLTIP = QtCore.Qt.ItemDataRole.ToolTipRole


class MatrixModel(QtCore.QAbstractTableModel):
    """A square matrix with robot headers (L, F1, ...), nan shown as a dash."""

    def __init__(self, unit: str, digits: int, parent: QtCore.QObject | None = None) -> None:
        super().__init__(parent)
        self._m = np.zeros((0, 0))
        self._unit = unit
        self._digits = digits
        self._grey = QtGui.QBrush(QtGui.QColor(150, 150, 150))

    def set_matrix(self, m: np.ndarray | None) -> None:
        """Show ``m`` (None: empty)."""
        self.beginResetModel()
        self._m = np.zeros((0, 0)) if m is None else np.asarray(m, dtype=float)
        self.endResetModel()

    def matrix(self) -> np.ndarray:
        """The matrix shown."""
        return self._m

    def rowCount(self, parent: QtCore.QModelIndex | None = None) -> int:
        """Observers."""
        return 0 if parent is not None and parent.isValid() else self._m.shape[0]

    def columnCount(self, parent: QtCore.QModelIndex | None = None) -> int:
        """Observed robots."""
        return 0 if parent is not None and parent.isValid() else self._m.shape[1]

    def headerData(
        self, section: int, orientation: QtCore.Qt.Orientation, role: int = _DISPLAY
    ) -> Any:
        """L, F1, F2, ... on both axes."""
        if role == _DISPLAY:
            return robot_label(section)
        if role == _TOOLTIP:
            vertical = orientation == QtCore.Qt.Orientation.Vertical
            return f"{robot_label(section)} ({'observer' if vertical else 'observed'})"
        return None

    def data(self, index: QtCore.QModelIndex, role: int = _DISPLAY) -> Any:
        """The entry, or a dash where the pair was not seen."""
        if not index.isValid():
            return None
        v = float(self._m[index.row(), index.column()])
        if role == _DISPLAY:
            return DASH if math.isnan(v) else f"{v:.{self._digits}f}"
        if role == _ALIGN:
            return int(QtCore.Qt.AlignmentFlag.AlignRight | QtCore.Qt.AlignmentFlag.AlignVCenter)
        if role == _FOREGROUND and math.isnan(v):
            return self._grey
        if role == _TOOLTIP:
            i, j = robot_label(index.row()), robot_label(index.column())
            if math.isnan(v):
                return f"{i} did not see {j}"
            return f"{i} sees {j} at {v:.{self._digits}f}{self._unit}"
        return None


class MatricesPanel(QtWidgets.QWidget):
    """A (eq. 10, distances in cm) and B (eq. 11, bearings in degrees) side by side."""

    def __init__(self, parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self.a_model = MatrixModel(" cm", 1, self)
        self.b_model = MatrixModel("°", 1, self)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        self.a_view = self._view(self.a_model)
        self.b_view = self._view(self.b_model)
        for title, view in (
            ("A — distances (eq. 10), cm; row sees column", self.a_view),
            ("B — bearings (eq. 11), degrees in the observer's frame", self.b_view),
        ):
            label = QtWidgets.QLabel(f"<b>{title}</b>")
            layout.addWidget(label)
            layout.addWidget(view, 1)
        self.set_run(None)

    @staticmethod
    def _view(model: MatrixModel) -> QtWidgets.QTableView:
        v = QtWidgets.QTableView()
        v.setModel(model)
        v.setEditTriggers(QtWidgets.QAbstractItemView.EditTrigger.NoEditTriggers)
        v.horizontalHeader().setSectionResizeMode(QtWidgets.QHeaderView.ResizeMode.Stretch)
        v.horizontalHeader().setMinimumSectionSize(48)
        v.verticalHeader().setSectionResizeMode(QtWidgets.QHeaderView.ResizeMode.Fixed)
        v.verticalHeader().setDefaultSectionSize(v.fontMetrics().height() + 6)
        return v

    def set_run(self, run: Run | None) -> None:
        """Show ``run``'s A and B matrices (None clears)."""
        loc = None if run is None else getattr(run, "localization", None)
        if loc is None:
            self.a_model.set_matrix(None)
            self.b_model.set_matrix(None)
            return
        self.a_model.set_matrix(np.asarray(loc.A, dtype=float))
        self.b_model.set_matrix(np.degrees(np.asarray(loc.B, dtype=float)))
