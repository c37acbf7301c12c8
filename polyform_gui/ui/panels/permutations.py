"""The Heap permutation explorer (eqs. 23-25, 37-38; the paper's Fig. 5).

Every candidate of Heap's scan is one row: which vertex each follower takes, its sum
(least power, eq. 24) and maximum (minimum time, eq. 37), and the best of each so far.
Rows are built on demand from blocks of the Heap table, so 8! = 40 320 (or 10!) rows
scroll as fluidly as ten. A plot below shows every candidate's sum and maximum with the
running bests, the current candidate and the chosen one.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui, QtWidgets

from polyform_gui.core.assignment import HEAP_LIMIT, heap_permutation_table

from ..arena.palette import CHOSEN
from .elided import ElidedLabel

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

BLOCK_ROWS = 512
CACHE_BLOCKS = 64
RAW_PLOT_LIMIT = 5000
# Above RAW_PLOT_LIMIT candidates a line through every one is a solid band (9! = 362,880):
# each bin's mean is drawn as the line and its range as a faint band behind it.
BAND_BINS = 300
SUM_COLOUR = "#0072b2"
MAX_COLOUR = "#d55e00"
OBJECTIVE_NAMES = {"sum": "least power (eqs. 24–25)", "max": "minimum time (eqs. 37–38)"}

_DISPLAY = QtCore.Qt.ItemDataRole.DisplayRole
_TOOLTIP = QtCore.Qt.ItemDataRole.ToolTipRole
_ALIGN = QtCore.Qt.ItemDataRole.TextAlignmentRole
_FONT = QtCore.Qt.ItemDataRole.FontRole
_BACKGROUND = QtCore.Qt.ItemDataRole.BackgroundRole


def perm_compact(perm: tuple[int, ...]) -> str:
    """``[3 1 2]``: the goal vertex (1-based, G1, G2, ... in the arena) of F1, F2, ... ."""
    return "[" + " ".join(str(g + 1) for g in perm) + "]"


def perm_long(perm: tuple[int, ...]) -> str:
    """``F1→G3  F2→G1 …``: each follower with its goal vertex, as the arena labels them."""
    return "  ".join(f"F{i + 1}→G{g + 1}" for i, g in enumerate(perm))


def perm_lines(perm: tuple[int, ...], per_line: int = 8) -> str:
    """`perm_long` broken into lines of ``per_line`` followers (for a tooltip)."""
    pairs = [f"F{i + 1}→G{g + 1}" for i, g in enumerate(perm)]
    return "\n".join("  ".join(pairs[k : k + per_line]) for k in range(0, len(pairs), per_line))


def unlocalised(run: Any) -> list[int]:
    """The followers (1-based) the leader could not localise: their costs are all 0, so
    the assignment gave them whatever vertex was left (eqs. 22-25 need a position)."""
    loc = getattr(run, "localization", None)
    if loc is None:
        return []
    return [k + 1 for k, e in enumerate(loc.estimates) if e is None]


def chosen_index(trace: Any, objective: str) -> int | None:
    """Heap index of the candidate the objective chose, from the trace's running bests."""
    if trace is None or objective not in ("sum", "max"):
        return None
    idx = trace.best_sum_index if objective == "sum" else trace.best_max_index
    return int(idx[-1]) if len(idx) else None


class HeapCandidatesModel(QtCore.QAbstractTableModel):
    """All n! Heap candidates of a cost matrix as table rows, built on demand.

    With a trace the sums, maxima and running bests are read from it; without one (n
    above the trace limit) sums and maxima are computed per block and the running bests
    are left blank. ``set_single`` shows one fixed row (the exact solver's answer).
    """

    # The permutation comes last: it is the one column whose width grows with N (elided
    # in its cell, whole in the tooltip), so the numbers stay in view.
    COLUMNS = ("#", "sum", "max", "best sum", "best max", "goals of F1, F2, …")
    COL_INDEX, COL_SUM, COL_MAX, COL_BEST_SUM, COL_BEST_MAX, COL_PERM = range(6)
    TIPS = (
        "Heap index of the candidate",
        "Sum of the followers' distances to their goals (least power, eq. 24)",
        "Longest distance of a follower to its goal (minimum time, eq. 37)",
        "Smallest sum among the candidates so far",
        "Smallest maximum among the candidates so far",
        "The goal vertex (G1, G2, ... in the arena) of each follower, F1 first",
    )

    def __init__(self, parent: QtCore.QObject | None = None) -> None:
        super().__init__(parent)
        self._n = 0
        self._rows = 0
        self._cost: np.ndarray | None = None
        self._trace: Any | None = None
        self._chosen: int | None = None
        self._single: tuple[tuple[int, ...], float, float] | None = None
        self._blocks: OrderedDict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = OrderedDict()
        self._bold = QtGui.QFont()
        self._bold.setBold(True)
        self._chosen_brush = QtGui.QBrush(QtGui.QColor(255, 214, 102, 150))

    # -- filling --------------------------------------------------------------------------

    def set_candidates(
        self, cost: np.ndarray | None, trace: Any | None = None, chosen: int | None = None
    ) -> None:
        """Rows for every Heap candidate of ``cost`` (None: no rows)."""
        self.beginResetModel()
        self._blocks.clear()
        self._single = None
        self._trace = trace
        self._chosen = chosen
        if cost is None or np.asarray(cost).shape[0] == 0:
            self._cost, self._n, self._rows = None, 0, 0
        else:
            self._cost = np.asarray(cost, dtype=float)
            self._n = int(self._cost.shape[0])
            if self._n > HEAP_LIMIT:
                raise ValueError(f"n = {self._n} is above the Heap limit ({HEAP_LIMIT})")
            self._rows = math.factorial(self._n)
        self.endResetModel()

    def set_single(self, perm: tuple[int, ...], sum_cost: float, max_cost: float) -> None:
        """One row: a fixed assignment (above the Heap limit)."""
        self.beginResetModel()
        self._blocks.clear()
        self._cost, self._trace, self._chosen = None, None, 0
        self._n = len(perm)
        self._rows = 1
        self._single = (tuple(int(g) for g in perm), float(sum_cost), float(max_cost))
        self.endResetModel()

    @property
    def n(self) -> int:
        """Followers (the permutation length)."""
        return self._n

    @property
    def chosen(self) -> int | None:
        """Row of the chosen candidate, when known."""
        return self._chosen

    def is_single(self) -> bool:
        """Whether the model shows one fixed answer instead of the Heap scan."""
        return self._single is not None

    # -- access ---------------------------------------------------------------------------

    def _block(self, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        hit = self._blocks.get(b)
        if hit is not None:
            self._blocks.move_to_end(b)
            return hit
        assert self._cost is not None
        start = b * BLOCK_ROWS
        stop = min(start + BLOCK_ROWS, self._rows)
        perms = heap_permutation_table(self._n, start, stop)
        if self._trace is not None:
            sums = np.asarray(self._trace.sums[start:stop], dtype=float)
            maxs = np.asarray(self._trace.maxs[start:stop], dtype=float)
        else:
            vals = self._cost[np.arange(self._n)[None, :], perms]
            sums, maxs = vals.sum(axis=1), vals.max(axis=1)
        entry = (perms, sums, maxs)
        self._blocks[b] = entry
        if len(self._blocks) > CACHE_BLOCKS:
            self._blocks.popitem(last=False)
        return entry

    def candidate(self, row: int) -> tuple[tuple[int, ...], float, float]:
        """Row's permutation (perm[i] = vertex of follower i+1), sum and maximum."""
        if self._single is not None:
            return self._single
        if not 0 <= row < self._rows:
            raise IndexError(f"row {row} outside 0..{self._rows - 1}")
        perms, sums, maxs = self._block(row // BLOCK_ROWS)
        k = row % BLOCK_ROWS
        return tuple(int(g) for g in perms[k]), float(sums[k]), float(maxs[k])

    def best_so_far(self, row: int) -> tuple[float, float] | None:
        """Best sum and best maximum among candidates 0..row (None without a trace)."""
        if self._single is not None:
            return self._single[1], self._single[2]
        t = self._trace
        if t is None:
            return None
        return float(t.sums[t.best_sum_index[row]]), float(t.maxs[t.best_max_index[row]])

    def _improves(self, row: int, column: int) -> bool:
        """Whether ``row`` sets a new running best in ``column``."""
        t = self._trace
        if t is None or row == 0:
            return False
        idx = t.best_sum_index if column == self.COL_BEST_SUM else t.best_max_index
        return int(idx[row]) == row

    # -- Qt model -------------------------------------------------------------------------

    def rowCount(self, parent: QtCore.QModelIndex | None = None) -> int:
        """Candidates shown (n!, or 1 for a fixed answer)."""
        if parent is not None and parent.isValid():
            return 0
        return self._rows

    def columnCount(self, parent: QtCore.QModelIndex | None = None) -> int:
        """The six columns of `COLUMNS`."""
        if parent is not None and parent.isValid():
            return 0
        return len(self.COLUMNS)

    def headerData(
        self, section: int, orientation: QtCore.Qt.Orientation, role: int = _DISPLAY
    ) -> Any:
        """Column titles."""
        if orientation == QtCore.Qt.Orientation.Horizontal and role == _DISPLAY:
            return self.COLUMNS[section]
        if orientation == QtCore.Qt.Orientation.Horizontal and role == _TOOLTIP:
            return self.TIPS[section]
        return None

    def data(self, index: QtCore.QModelIndex, role: int = _DISPLAY) -> Any:
        """Cell text, tooltip, alignment and emphasis (chosen row, new bests)."""
        if not index.isValid():
            return None
        row, col = index.row(), index.column()
        if role == _ALIGN:
            if col == self.COL_PERM:
                return int(QtCore.Qt.AlignmentFlag.AlignLeft | QtCore.Qt.AlignmentFlag.AlignVCenter)
            return int(QtCore.Qt.AlignmentFlag.AlignRight | QtCore.Qt.AlignmentFlag.AlignVCenter)
        if role == _BACKGROUND:
            return self._chosen_brush if row == self._chosen else None
        if role == _FONT:
            if row == self._chosen or (
                col in (self.COL_BEST_SUM, self.COL_BEST_MAX) and self._improves(row, col)
            ):
                return self._bold
            return None
        if role not in (_DISPLAY, _TOOLTIP):
            return None
        perm, s, m = self.candidate(row)
        if role == _TOOLTIP:
            tip = perm_lines(perm)
            return tip + ("\nchosen" if row == self._chosen else "")
        if col == self.COL_INDEX:
            return "—" if self._single is not None else str(row)
        if col == self.COL_PERM:
            return perm_compact(perm)
        if col == self.COL_SUM:
            return f"{s:.2f}"
        if col == self.COL_MAX:
            return f"{m:.2f}"
        best = self.best_so_far(row)
        if best is None:
            return "—"
        return f"{best[0] if col == self.COL_BEST_SUM else best[1]:.2f}"


def _step_xy(x: np.ndarray, y: np.ndarray, x_end: float) -> tuple[np.ndarray, np.ndarray]:
    """A step polyline holding ``y[k]`` from ``x[k]`` to ``x[k+1]`` (the last to x_end)."""
    xs = np.repeat(np.append(x, x_end), 2)[1:-1]
    ys = np.repeat(y, 2)
    return xs, ys


def _bins(values: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per-bin centre, minimum, mean and maximum of ``values`` in about ``bins`` bins."""
    size = math.ceil(len(values) / bins)
    n_full = len(values) // size
    head = values[: n_full * size].reshape(n_full, size)
    lo, mean, hi = head.min(axis=1), head.mean(axis=1), head.max(axis=1)
    centres = np.arange(n_full) * size + 0.5 * (size - 1)
    if n_full * size < len(values):
        tail = values[n_full * size :]
        lo, hi = np.append(lo, tail.min()), np.append(hi, tail.max())
        mean = np.append(mean, tail.mean())
        centres = np.append(centres, n_full * size + 0.5 * (len(tail) - 1))
    return centres, lo, mean, hi


class PermutationPanel(QtWidgets.QWidget):
    """Step, jump and play through Heap's candidates; emits the current one.

    ``candidateChanged`` carries the current permutation (a tuple, perm[i] = vertex of
    follower i+1) or None.
    """

    candidateChanged = QtCore.Signal(object)

    def __init__(self, parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self._run: Any | None = None
        self._current: int | None = None
        self._syncing = False
        self._carry = 0.0
        self.model = HeapCandidatesModel(self)

        self.answer_label = QtWidgets.QLabel("No run")
        self.answer_label.setWordWrap(True)
        # The chosen permutation on one line of its own, elided (whole in the tooltip):
        # 100 numbers on one line made the dock as wide as three screens.
        self.perm_label = ElidedLabel()
        self.perm_label.setStyleSheet("color: #555;")
        self.perm_label.hide()
        self.message_label = QtWidgets.QLabel()
        self.message_label.setWordWrap(True)
        self.message_label.setStyleSheet("color: #8a4b00;")
        self.message_label.hide()

        self.table = QtWidgets.QTableView()
        self.table.setModel(self.model)
        self.table.setSelectionBehavior(QtWidgets.QAbstractItemView.SelectionBehavior.SelectRows)
        self.table.setSelectionMode(QtWidgets.QAbstractItemView.SelectionMode.SingleSelection)
        self.table.setEditTriggers(QtWidgets.QAbstractItemView.EditTrigger.NoEditTriggers)
        self.table.setAlternatingRowColors(True)
        self.table.setWordWrap(False)
        vh = self.table.verticalHeader()
        vh.setSectionResizeMode(QtWidgets.QHeaderView.ResizeMode.Fixed)
        vh.setDefaultSectionSize(self.fontMetrics().height() + 6)
        vh.hide()
        self.table.setTextElideMode(QtCore.Qt.TextElideMode.ElideRight)
        hh = self.table.horizontalHeader()
        hh.setSectionResizeMode(QtWidgets.QHeaderView.ResizeMode.Interactive)
        hh.setStretchLastSection(True)
        hh.setMinimumSectionSize(24)
        self._fit_columns(5)
        self.table.selectionModel().currentRowChanged.connect(self._on_row_changed)

        style = self.style()
        sp = QtWidgets.QStyle.StandardPixmap

        def button(icon: QtWidgets.QStyle.StandardPixmap, tip: str) -> QtWidgets.QToolButton:
            b = QtWidgets.QToolButton()
            b.setIcon(style.standardIcon(icon))
            b.setToolTip(tip)
            b.setAutoRaise(True)
            return b

        self.first_button = button(sp.SP_MediaSkipBackward, "First candidate")
        self.prev_button = button(sp.SP_MediaSeekBackward, "Previous candidate")
        self.next_button = button(sp.SP_MediaSeekForward, "Next candidate")
        self.last_button = button(sp.SP_MediaSkipForward, "Last candidate")
        self.play_button = button(sp.SP_MediaPlay, "Play through the candidates")
        self.play_button.setCheckable(True)
        self.jump_spin = QtWidgets.QSpinBox()
        self.jump_spin.setToolTip("Jump to a candidate (Heap index)")
        self.jump_spin.setKeyboardTracking(False)
        self.jump_spin.setPrefix("# ")
        self.rate_spin = QtWidgets.QSpinBox()
        self.rate_spin.setRange(1, 1_000_000)
        self.rate_spin.setValue(10)
        self.rate_spin.setSuffix(" /s")
        self.rate_spin.setToolTip("Candidates per second while playing")
        self.first_button.clicked.connect(self._on_first)
        self.prev_button.clicked.connect(self._on_prev)
        self.next_button.clicked.connect(self._on_next)
        self.last_button.clicked.connect(self._on_last)
        self.play_button.toggled.connect(self._on_play_toggled)
        self.jump_spin.valueChanged.connect(self._on_jump)

        controls = QtWidgets.QHBoxLayout()
        controls.setContentsMargins(0, 0, 0, 0)
        for w in (self.first_button, self.prev_button, self.next_button, self.last_button):
            controls.addWidget(w)
        controls.addSpacing(8)
        controls.addWidget(self.jump_spin)
        controls.addSpacing(8)
        controls.addWidget(self.play_button)
        controls.addWidget(self.rate_spin)
        controls.addStretch(1)

        self.plot = pg.PlotWidget()
        self.plot.setMinimumHeight(150)
        pi = self.plot.getPlotItem()
        pi.setLabel("bottom", "candidate (Heap order)")
        pi.setLabel("left", "cost (cm)")
        pi.showGrid(x=False, y=True, alpha=0.2)
        # The legend is a line of text above the plot: inside it covered a quarter of the
        # curves and the cursor.
        self.legend_label = QtWidgets.QLabel(
            " &nbsp; ".join(
                f"<span style='color:{c}; white-space:nowrap'>{'━' if bold else '─'} {name}</span>"
                for c, bold, name in (
                    (SUM_COLOUR, False, "sum (eq. 24)"),
                    (MAX_COLOUR, False, "max (eq. 37)"),
                    (SUM_COLOUR, True, "best sum so far"),
                    (MAX_COLOUR, True, "best max so far"),
                    ("#b8860b", True, "★ chosen"),
                )
            )
        )
        self.legend_label.setWordWrap(True)
        self.legend_label.setToolTip(
            "Every candidate's sum and max in Heap order, and the best of each so far; "
            "above 5,000 candidates a line per bin mean with the bin's range as a band."
        )
        self.sum_curve = pi.plot(pen=pg.mkPen(SUM_COLOUR + "80", width=1))
        self.max_curve = pi.plot(pen=pg.mkPen(MAX_COLOUR + "80", width=1))
        self._bands: list[tuple[pg.PlotCurveItem, pg.PlotCurveItem, pg.FillBetweenItem]] = []
        for colour in (SUM_COLOUR, MAX_COLOUR):
            lo, hi = pg.PlotCurveItem(pen=None), pg.PlotCurveItem(pen=None)
            band = pg.FillBetweenItem(lo, hi, brush=pg.mkBrush(colour + "30"))
            band.setZValue(-5)
            pi.addItem(band)
            self._bands.append((lo, hi, band))
        self.best_sum_curve = pi.plot(pen=pg.mkPen(SUM_COLOUR, width=2.5))
        self.best_max_curve = pi.plot(pen=pg.mkPen(MAX_COLOUR, width=2.5))
        self.chosen_marker = pg.ScatterPlotItem(
            symbol="star", size=16, pen=pg.mkPen(CHOSEN, width=1), brush=pg.mkBrush("#ffd166")
        )
        pi.addItem(self.chosen_marker)
        self.cursor = pg.InfiniteLine(angle=90, movable=False, pen=pg.mkPen("#333", width=1))
        self.cursor.setVisible(False)
        pi.addItem(self.cursor, ignoreBounds=True)

        self._timer = QtCore.QTimer(self)
        self._timer.setInterval(30)
        self._timer.timeout.connect(self._on_tick)
        self._clock = QtCore.QElapsedTimer()

        top = QtWidgets.QWidget()
        top_layout = QtWidgets.QVBoxLayout(top)
        top_layout.setContentsMargins(0, 0, 0, 0)
        top_layout.addWidget(self.answer_label)
        top_layout.addWidget(self.perm_label)
        top_layout.addWidget(self.message_label)
        top_layout.addWidget(self.table, 1)
        top_layout.addLayout(controls)
        splitter = QtWidgets.QSplitter(QtCore.Qt.Orientation.Vertical)
        splitter.addWidget(top)
        plot_box = QtWidgets.QWidget()
        plot_layout = QtWidgets.QVBoxLayout(plot_box)
        plot_layout.setContentsMargins(0, 0, 0, 0)
        plot_layout.setSpacing(0)
        plot_layout.addWidget(self.legend_label)
        plot_layout.addWidget(self.plot, 1)
        splitter.addWidget(plot_box)
        splitter.setStretchFactor(0, 3)
        splitter.setStretchFactor(1, 2)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addWidget(splitter)
        self.set_run(None)

    # -- public ---------------------------------------------------------------------------

    def set_run(self, run: Run | None) -> None:
        """Show ``run``'s Heap scan (or the exact answer above the Heap limit)."""
        self.pause()
        self._run = run
        self._current = None
        self._syncing = True
        try:
            self._fill(run)
        finally:
            self._syncing = False
        self._update_controls()
        self._draw_plot()

    def count(self) -> int:
        """Candidates in the explorer."""
        return 0 if self.model.is_single() else self.model.rowCount()

    def current(self) -> int | None:
        """Index of the current candidate, or None."""
        return self._current

    def current_candidate(self) -> tuple[tuple[int, ...], float, float] | None:
        """(permutation, sum, max) of the current candidate, or None."""
        return None if self._current is None else self.model.candidate(self._current)

    def set_current(self, index: int | None) -> None:
        """Make candidate ``index`` current (clamped; None: none) and emit it."""
        n = self.count()
        if index is not None:
            index = None if n == 0 else min(max(int(index), 0), n - 1)
        if index == self._current:
            return
        self._current = index
        self._syncing = True
        try:
            sel = self.table.selectionModel()
            if index is None:
                sel.clearSelection()
                self.cursor.setVisible(False)
            else:
                mi = self.model.index(index, 0)
                flags = (
                    QtCore.QItemSelectionModel.SelectionFlag.ClearAndSelect
                    | QtCore.QItemSelectionModel.SelectionFlag.Rows
                )
                sel.setCurrentIndex(mi, flags)
                self.table.scrollTo(mi, QtWidgets.QAbstractItemView.ScrollHint.EnsureVisible)
                self.cursor.setValue(index)
                self.cursor.setVisible(True)
            self.jump_spin.blockSignals(True)
            self.jump_spin.setValue(0 if index is None else index)
            self.jump_spin.blockSignals(False)
        finally:
            self._syncing = False
        self._update_controls()
        perm = None if index is None else self.model.candidate(index)[0]
        self.candidateChanged.emit(perm)

    def step(self, k: int = 1) -> None:
        """Move ``k`` candidates on (back if negative)."""
        if self.count() == 0:
            return
        base = -1 if self._current is None else self._current
        self.set_current(base + int(k))

    def play(self) -> None:
        """Play through the candidates at the rate of the rate box."""
        if self.count() == 0:
            return
        if self._current is not None and self._current >= self.count() - 1:
            self.set_current(0)
        self._carry = 0.0
        self._clock.start()
        self._timer.start()
        self.play_button.blockSignals(True)
        self.play_button.setChecked(True)
        self.play_button.setIcon(
            self.style().standardIcon(QtWidgets.QStyle.StandardPixmap.SP_MediaPause)
        )
        self.play_button.blockSignals(False)

    def pause(self) -> None:
        """Stop playing."""
        self._timer.stop()
        self.play_button.blockSignals(True)
        self.play_button.setChecked(False)
        self.play_button.setIcon(
            self.style().standardIcon(QtWidgets.QStyle.StandardPixmap.SP_MediaPlay)
        )
        self.play_button.blockSignals(False)

    def is_playing(self) -> bool:
        """Whether the explorer is playing."""
        return self._timer.isActive()

    def set_rate(self, per_second: int) -> None:
        """Candidates per second while playing."""
        self.rate_spin.setValue(int(per_second))

    def _fit_columns(self, n: int) -> None:
        """Columns as wide as their title (in the header's bold font) and their widest
        value for ``n`` followers, measured from the text, not from 40,320 rows
        (ResizeToContents would read them all). The permutation, last, takes the rest."""
        header = self.table.horizontalHeader()
        head_font = QtGui.QFont(header.font())
        head_font.setBold(True)  # some styles draw the header bold; leave room for it
        fm = QtGui.QFontMetrics(head_font)
        cells = self.table.fontMetrics()
        bold = QtGui.QFont(self.table.font())
        bold.setBold(True)
        bold_fm = QtGui.QFontMetrics(bold)
        n = max(n, 1)
        widest = {HeapCandidatesModel.COL_INDEX: str(math.factorial(min(n, HEAP_LIMIT)))}
        for col, title in enumerate(HeapCandidatesModel.COLUMNS):
            if col == HeapCandidatesModel.COL_PERM:
                sample = perm_compact(tuple(range(10, 10 + min(n, HEAP_LIMIT))))
            else:
                sample = widest.get(col, "99999.99")
            width = max(fm.horizontalAdvance(title), bold_fm.horizontalAdvance(sample))
            width = max(width, cells.horizontalAdvance(sample))
            self.table.setColumnWidth(col, width + 24)

    # -- filling --------------------------------------------------------------------------

    def _fill(self, run: Any | None) -> None:
        self.message_label.hide()
        self.perm_label.hide()
        self.table.setEnabled(True)
        if run is None or getattr(run, "cost", None) is None:
            self.model.set_candidates(None)
            self.answer_label.setText("No run")
            return
        cost = np.asarray(run.cost, dtype=float)
        n = int(cost.shape[0])
        self._fit_columns(n)
        a = run.assignment
        objective = getattr(a, "objective", "")
        perm = tuple(int(g) for g in a.goal_of)
        what = OBJECTIVE_NAMES.get(objective, f"{getattr(a, 'method', '')} (baseline)")
        missing = unlocalised(run)
        if missing and len(missing) == n:
            # Nothing to assign from: every cost is 0 and any candidate is as good.
            self.model.set_candidates(None)
            self.table.setEnabled(False)
            self.answer_label.setText(
                f"<b>No assignment</b>: the leader localised none of the {n} followers, "
                "so the run failed before the assignment (eqs. 22–25 need their positions)."
            )
            return
        answer = f"<b>{what}</b>: sum {a.sum_cost:.2f} cm, max {a.max_cost:.2f} cm"
        self.perm_label.set_full_text(f"goals of F1, F2, …: {perm_compact(perm)}", perm_lines(perm))
        self.perm_label.show()
        notes = []
        if missing:
            names = ", ".join(f"F{k}" for k in missing[:8]) + (" …" if len(missing) > 8 else "")
            notes.append(
                f"{len(missing)} of {n} followers not localised by the scan ({names}): "
                "they cost 0 everywhere and took the vertices left over"
            )
        if n > HEAP_LIMIT:
            self.model.set_single(perm, a.sum_cost, a.max_cost)
            notes.append(
                f"N = {n} is above the Heap limit ({HEAP_LIMIT}): exact solver's answer shown"
            )
            self.message_label.setText("\n".join(notes))
            self.message_label.show()
            self.answer_label.setText(answer)
            return
        trace = getattr(run, "trace", None)
        chosen = chosen_index(trace, objective)
        self.model.set_candidates(cost, trace, chosen)
        total = math.factorial(n)
        where = "" if chosen is None else f" — candidate #{chosen} of {total}"
        self.answer_label.setText(answer + where)
        if trace is None:
            notes.append(
                f"{total} candidates computed on demand; no trace kept, so no running bests"
            )
        if notes:
            self.message_label.setText("\n".join(notes))
            self.message_label.show()

    def _update_controls(self) -> None:
        n = self.count()
        on = n > 0
        for w in (
            self.first_button,
            self.prev_button,
            self.next_button,
            self.last_button,
            self.play_button,
            self.jump_spin,
            self.rate_spin,
        ):
            w.setEnabled(on)
        self.jump_spin.blockSignals(True)
        self.jump_spin.setRange(0, max(n - 1, 0))
        self.jump_spin.blockSignals(False)
        cur = self._current
        self.prev_button.setEnabled(on and cur is not None and cur > 0)
        self.first_button.setEnabled(on and cur != 0)
        self.next_button.setEnabled(on and (cur is None or cur < n - 1))
        self.last_button.setEnabled(on and cur != n - 1)

    def _draw_plot(self) -> None:
        run = self._run
        trace = None if run is None else getattr(run, "trace", None)
        curves = (self.sum_curve, self.max_curve, self.best_sum_curve, self.best_max_curve)
        if trace is None or len(trace.sums) == 0:
            for c in curves:
                c.setData([], [])
            for lo, hi, band in self._bands:
                lo.setData([], [])
                hi.setData([], [])
                band.setVisible(False)
            self.chosen_marker.setData(pos=np.empty((0, 2)))
            self.cursor.setVisible(False)
            self.plot.setVisible(False)
            return
        self.plot.setVisible(True)
        sums = np.asarray(trace.sums, dtype=float)
        maxs = np.asarray(trace.maxs, dtype=float)
        total = len(sums)
        if total <= RAW_PLOT_LIMIT:
            x = np.arange(total, dtype=float)
            self.sum_curve.setData(x, sums)
            self.max_curve.setData(x, maxs)
            for lo, hi, band in self._bands:
                lo.setData([], [])
                hi.setData([], [])
                band.setVisible(False)
        else:
            for curve, values, (lo, hi, band) in zip(
                (self.sum_curve, self.max_curve), (sums, maxs), self._bands
            ):
                centres, v_lo, v_mean, v_hi = _bins(values, BAND_BINS)
                curve.setData(centres, v_mean)
                lo.setData(centres, v_lo)
                hi.setData(centres, v_hi)
                band.setVisible(True)
        for curve, idx, vals in (
            (self.best_sum_curve, np.asarray(trace.best_sum_index), sums),
            (self.best_max_curve, np.asarray(trace.best_max_index), maxs),
        ):
            change = np.flatnonzero(np.diff(idx) != 0) + 1
            at = np.concatenate(([0], change))
            curve.setData(*_step_xy(at.astype(float), vals[idx[at]], float(total - 1)))
        chosen = self.model.chosen
        if chosen is None:
            self.chosen_marker.setData(pos=np.empty((0, 2)))
        else:
            self.chosen_marker.setData(
                pos=np.array([[chosen, sums[chosen]], [chosen, maxs[chosen]]], dtype=float)
            )
        self.plot.getPlotItem().setXRange(0, max(total - 1, 1), padding=0.02)

    # -- slots ----------------------------------------------------------------------------

    def _on_row_changed(self, current: QtCore.QModelIndex, _previous: QtCore.QModelIndex) -> None:
        if self._syncing or not current.isValid() or self.model.is_single():
            return
        self.set_current(current.row())

    def _on_first(self) -> None:
        self.set_current(0)

    def _on_prev(self) -> None:
        self.step(-1)

    def _on_next(self) -> None:
        self.step(1)

    def _on_last(self) -> None:
        self.set_current(self.count() - 1)

    def _on_jump(self, value: int) -> None:
        self.set_current(value)

    def _on_play_toggled(self, on: bool) -> None:
        if on:
            self.play()
        else:
            self.pause()

    def _on_tick(self) -> None:
        elapsed = self._clock.restart() / 1000.0
        self._carry += elapsed * self.rate_spin.value()
        k = int(self._carry)
        if k <= 0:
            return
        self._carry -= k
        self.step(k)
        if self._current is not None and self._current >= self.count() - 1:
            self.pause()
