"""The Experiments window: edit a sweep grid, run it in the background, watch it fill.

The grid editor builds the same `Experiment` the ``polyform experiment`` command builds
(a preset, then the fields on top), so a sweep run here and one run on the command line
write the same CSV bytes. The sweep is `run_experiment` on a `Task` (the shared worker
thread); the executor is made and closed on that thread, so neither a process pool's
start nor a Dask connection blocks the GUI. Rows arrive in batches: the summary table,
the raw rows table and the plots (the summary panels of ``polyform figure``) update at
most four times a second. Cancel keeps every finished row; Run on the same grid then
resumes, skipping the rows already done (DESIGN.md section 6).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import queue
import re
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from PySide6 import QtCore, QtGui, QtWidgets
from PySide6.QtCore import QSettings, Qt, Signal

from ...core.experiments import (
    PRESETS,
    Experiment,
    ExperimentError,
    Progress,
    Row,
    done_keys,
    make_experiment,
    row_key,
    rows_to_csv,
    trial_scenario,
    write_results,
)
from ...core.plugins import method_names
from ...core.scenario import ESTIMATORS, SOLVERS, Scenario
from ...core.scenario import default_scenario as _default_scenario
from ..figures import export_widget_image, method_colour
from ..workers import Task
from .fields import (
    DASH,
    executor_spec,
    format_duration,
    format_ints,
    format_numbers,
    parse_numbers,
    parse_robots,
    plain_row,
    swatch,
)
from .models import RowsModel, SummaryModel
from .plots import LivePlots
from .sweep import SweepRequest, batch_plan, sweep_steps

SETTINGS_GROUP = "experiments"
LAST_FOLDER_KEY = "lastFolder"  # one last folder for the whole app (the main window's)
CUSTOM = "custom"
# Presets whose fields the grid form holds (fig10d sweeps lidar.max_range: command line only).
PRESET_NAMES = (
    CUSTOM,
    *(n for n, p in PRESETS.items() if set(p) <= {"robots", "spread", "lidar.step_deg", "method"}),
)
REFRESH_MS = 250  # live views redraw at most 4 times a second

# (label, executor spec) in the executor combo; "dask" takes the address field.
EXECUTORS = (
    ("Process pool", "process"),
    ("Inline (one thread, no pool)", "inline"),
    ("Dask, local cluster", "dask-local"),
    ("Dask scheduler at address", "dask"),
)

_EXCEPTION_PREFIX = re.compile(r"^(?:[A-Za-z_][\w.]*\.)?[A-Z]\w*(?:Error|Exception): ")


def _sweep_choice(values: Sequence[str], tip: str) -> QtWidgets.QComboBox:
    """A combo of each value alone (data ``[v]``) and, last, all of them swept together."""
    combo = QtWidgets.QComboBox()
    for v in values:
        combo.addItem(v, [v])
    combo.addItem(" + ".join(values), list(values))
    combo.setToolTip(tip)
    return combo


class ExperimentsWindow(QtWidgets.QMainWindow):
    """Sweeps over followers, spread, LIDAR step and methods, with live results.

    ``openScenario(Scenario)`` asks the main window to load one trial in the arena.
    """

    openScenario = Signal(object)  # noqa: N815 - Qt signal naming
    runStarted = Signal()  # noqa: N815
    runEnded = Signal(str)  # noqa: N815 - "finished", "cancelled" or "failed"

    def __init__(
        self, parent: QtWidgets.QWidget | None = None, base: Scenario | None = None
    ) -> None:
        super().__init__(parent)
        if parent is not None:
            self.setWindowFlag(Qt.WindowType.Window, True)
        self.setWindowTitle("Experiments — Polyform")
        self._base = base or _default_scenario()
        self.task = Task(self)
        self._inbox: queue.SimpleQueue[Progress] = queue.SimpleQueue()
        self._exp: Experiment | None = None
        self._rows: list[Row] = []
        self._plain: list[Row] = []
        self._keys: set[tuple[Any, ...]] = set()
        self._started = 0.0
        self._session_start_rows = 0
        self._dirty = False
        self._restoring = False
        self._build()
        self._connect()
        self._restore_settings()
        self._on_fields_changed()
        self._on_task_running(False)
        app = QtCore.QCoreApplication.instance()
        if app is not None:
            app.aboutToQuit.connect(self._on_about_to_quit)

    # ------------------------------------------------------------------ building

    def _build(self) -> None:
        editor = QtWidgets.QWidget()
        side = QtWidgets.QVBoxLayout(editor)
        side.setContentsMargins(10, 10, 10, 10)
        side.setSpacing(8)

        grid_box = QtWidgets.QGroupBox("Grid")
        form = QtWidgets.QFormLayout(grid_box)
        form.setFieldGrowthPolicy(QtWidgets.QFormLayout.FieldGrowthPolicy.AllNonFixedFieldsGrow)
        self.preset_combo = QtWidgets.QComboBox()
        self.preset_combo.addItems(PRESET_NAMES)
        self.preset_combo.setToolTip(
            "Fill the grid with one of the paper's sweeps: fig10a (5 followers) and fig10b "
            "(7 followers) over spreads 100, 150, 200; fig10c over 3-7 followers and LIDAR "
            "steps 1°, 2°, 3°. Editing a field makes the grid custom."
        )
        form.addRow("Preset", self.preset_combo)
        self.robots_edit = QtWidgets.QLineEdit()
        self.robots_edit.setPlaceholderText("3-7 or 3,5,7")
        self.robots_edit.setToolTip(
            "Numbers of followers to sweep: a range such as 3-7, a list such as 3,5,7, or both"
        )
        form.addRow("Followers", self.robots_edit)
        self.spread_edit = QtWidgets.QLineEdit()
        self.spread_edit.setPlaceholderText("100,150,200")
        self.spread_edit.setToolTip(
            "Sides of the square the followers are scattered in (cm), comma-separated"
        )
        form.addRow("Spreads", self.spread_edit)
        self.step_edit = QtWidgets.QLineEdit()
        self.step_edit.setPlaceholderText(f"not swept ({self._base.lidar.step_deg:g}°)")
        self.step_edit.setToolTip(
            "LIDAR angular steps in degrees to sweep, e.g. 1,2,3 (each must divide 360); "
            "leave empty to keep the base scenario's step"
        )
        form.addRow("LIDAR steps (°)", self.step_edit)
        self.methods_list = QtWidgets.QListWidget()
        self.methods_list.setToolTip("The assignment methods to compare; one line per method")
        for m in method_names():  # built-in methods and installed plugins
            item = QtWidgets.QListWidgetItem(swatch(method_colour(m)), m)
            item.setFlags(item.flags() | Qt.ItemFlag.ItemIsUserCheckable)
            item.setCheckState(Qt.CheckState.Unchecked)
            item.setToolTip(
                {
                    "least-power": "Least power: minimum sum of distances (eqs. 23-25)",
                    "minimum-time": "Minimum time: minimum largest distance (eqs. 37-38)",
                    "cluster-matching": "Cluster matching baseline [10]: one follower at "
                    "a time, each to the nearest free vertex",
                    "greedy": "Greedy: repeatedly the closest free follower-goal pair",
                    "capt": "CAPT (Turpin et al. 2014): minimum sum of squared distances, "
                    "straight lines, all arriving together",
                }.get(m, m)
            )
            self.methods_list.addItem(item)
        rows_h = self.methods_list.sizeHintForRow(0) * self.methods_list.count()
        self.methods_list.setFixedHeight(rows_h + 2 * self.methods_list.frameWidth() + 4)
        form.addRow("Methods", self.methods_list)
        self.solver_combo = _sweep_choice(
            SOLVERS,
            "How least power and minimum time search the permutations: heap scans all n! "
            "(the paper), exact is the polynomial solver; both sweeps the two",
        )
        form.addRow("Solver", self.solver_combo)
        self.estimator_combo = _sweep_choice(
            ESTIMATORS,
            "How a follower's centre is found from its LIDAR hits: fit the known-radius "
            "circle to all hits, or the paper's central beam plus radius (eqs. 16-21)",
        )
        form.addRow("Estimator", self.estimator_combo)
        side.addWidget(grid_box)

        run_box = QtWidgets.QGroupBox("Trials and execution")
        run_form = QtWidgets.QFormLayout(run_box)
        run_form.setFieldGrowthPolicy(QtWidgets.QFormLayout.FieldGrowthPolicy.AllNonFixedFieldsGrow)
        self.trials_spin = QtWidgets.QSpinBox()
        self.trials_spin.setRange(1, 1_000_000)
        self.trials_spin.setValue(200)
        self.trials_spin.setToolTip(
            "Random layouts per configuration; every method and setting sees the same layouts"
        )
        run_form.addRow("Trials", self.trials_spin)
        self.seed_spin = QtWidgets.QSpinBox()
        self.seed_spin.setRange(0, 2**31 - 1)
        self.seed_spin.setValue(1)
        self.seed_spin.setToolTip(
            "Experiment seed: the same seed gives the same layouts and the same CSV"
        )
        run_form.addRow("Seed", self.seed_spin)
        self.executor_combo = QtWidgets.QComboBox()
        for label, spec in EXECUTORS:
            self.executor_combo.addItem(label, spec)
        self.executor_combo.setToolTip(
            "Where the trials run: a pool of worker processes on this machine, inline on "
            "one background thread, a local Dask cluster, or a running Dask scheduler. "
            "The results are the same whichever runs them."
        )
        run_form.addRow("Executor", self.executor_combo)
        self.address_edit = QtWidgets.QLineEdit()
        self.address_edit.setPlaceholderText("HOST:PORT, e.g. localhost:8786")
        self.address_edit.setToolTip("The Dask scheduler's address (dask-scheduler prints it)")
        run_form.addRow("Scheduler", self.address_edit)
        self.workers_spin = QtWidgets.QSpinBox()
        self.workers_spin.setRange(1, max(256, 4 * (os.cpu_count() or 1)))
        self.workers_spin.setValue(os.cpu_count() or 1)
        self.workers_spin.setToolTip(
            f"Worker processes for the pool or the local cluster "
            f"(this machine has {os.cpu_count() or 1} cores)"
        )
        run_form.addRow("Workers", self.workers_spin)
        side.addWidget(run_box)

        self.size_label = QtWidgets.QLabel()
        self.size_label.setWordWrap(True)
        self.size_label.setToolTip("Configurations in the grid times trials per configuration")
        font = self.size_label.font()
        font.setBold(True)
        self.size_label.setFont(font)
        side.addWidget(self.size_label)

        buttons = QtWidgets.QHBoxLayout()
        self.run_button = QtWidgets.QPushButton("Run")
        self.run_button.setToolTip(
            "Run the sweep in the background; after a cancel, runs only the rows not done"
        )
        self.run_button.setDefault(True)
        self.cancel_button = QtWidgets.QPushButton("Cancel")
        self.cancel_button.setToolTip("Stop after the trials running now; finished rows stay")
        buttons.addWidget(self.run_button)
        buttons.addWidget(self.cancel_button)
        side.addLayout(buttons)

        self.progress_bar = QtWidgets.QProgressBar()
        self.progress_bar.setRange(0, 1)
        self.progress_bar.setValue(0)
        self.progress_bar.setFormat("no sweep yet")
        self.progress_bar.setToolTip("Trials finished of the whole grid")
        side.addWidget(self.progress_bar)
        self.eta_label = QtWidgets.QLabel("")
        self.eta_label.setToolTip("Time since Run and the estimated time left")
        side.addWidget(self.eta_label)
        self.status_label = QtWidgets.QLabel("")
        self.status_label.setWordWrap(True)
        self.status_label.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.status_label.setToolTip("What the last action did, or why it was refused")
        side.addWidget(self.status_label)

        side.addStretch(1)
        exports = QtWidgets.QGridLayout()
        self.export_csv_button = QtWidgets.QPushButton("Export CSV…")
        self.export_csv_button.setToolTip(
            "Write the finished rows as CSV, sorted by configuration and trial (the same "
            "bytes as polyform experiment)"
        )
        self.export_plots_button = QtWidgets.QPushButton("Export plots…")
        self.export_plots_button.setToolTip("Write the plots as PNG or SVG")
        self.open_button = QtWidgets.QPushButton("Open in arena")
        self.open_button.setToolTip(
            "Load the selected trial's scenario in the main window (or double-click a row)"
        )
        exports.addWidget(self.export_csv_button, 0, 0)
        exports.addWidget(self.export_plots_button, 0, 1)
        exports.addWidget(self.open_button, 1, 0, 1, 2)
        side.addLayout(exports)

        scroll = QtWidgets.QScrollArea()
        scroll.setWidget(editor)
        scroll.setWidgetResizable(True)
        scroll.setFrameShape(QtWidgets.QFrame.Shape.NoFrame)
        scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        scroll.setMinimumWidth(editor.sizeHint().width() + 20)

        self.plots = LivePlots()
        self.summary_model = SummaryModel(self)
        self.summary_view = self._table(self.summary_model)
        self.summary_view.setToolTip("Per configuration: the trials so far")
        self.rows_model = RowsModel(self)
        self.rows_view = self._table(self.rows_model)
        self.rows_view.verticalHeader().setVisible(True)
        self.rows_view.setToolTip("One line per trial; double-click one to open it in the arena")
        self.tabs = QtWidgets.QTabWidget()
        self.tabs.addTab(self.summary_view, "Summary")
        self.tabs.addTab(self.rows_view, "Trials")
        self.splitter = QtWidgets.QSplitter(Qt.Orientation.Vertical)
        self.splitter.addWidget(self.plots)
        self.splitter.addWidget(self.tabs)
        self.splitter.setStretchFactor(0, 3)
        self.splitter.setStretchFactor(1, 2)

        main = QtWidgets.QSplitter(Qt.Orientation.Horizontal)
        main.addWidget(scroll)
        main.addWidget(self.splitter)
        main.setStretchFactor(0, 0)
        main.setStretchFactor(1, 1)
        main.setCollapsible(0, False)
        self.setCentralWidget(main)
        self.statusBar().showMessage("Choose a preset or edit the grid, then press Run.")
        self.resize(1400, 900)

        self._refresh_timer = QtCore.QTimer(self)
        self._refresh_timer.setInterval(REFRESH_MS)

    @staticmethod
    def _table(model: QtCore.QAbstractTableModel) -> QtWidgets.QTableView:
        view = QtWidgets.QTableView()
        view.setModel(model)
        view.setAlternatingRowColors(True)
        view.setSelectionBehavior(QtWidgets.QAbstractItemView.SelectionBehavior.SelectRows)
        view.setSelectionMode(QtWidgets.QAbstractItemView.SelectionMode.SingleSelection)
        view.setEditTriggers(QtWidgets.QAbstractItemView.EditTrigger.NoEditTriggers)
        view.verticalHeader().setVisible(False)
        view.verticalHeader().setDefaultSectionSize(22)
        view.horizontalHeader().setStretchLastSection(True)
        view.horizontalHeader().setDefaultAlignment(Qt.AlignmentFlag.AlignLeft)
        return view

    def _connect(self) -> None:
        self.preset_combo.currentTextChanged.connect(self._on_preset_chosen)
        for edit in (self.robots_edit, self.spread_edit, self.step_edit, self.address_edit):
            edit.textChanged.connect(self._on_fields_changed)
        self.methods_list.itemChanged.connect(self._on_fields_changed)
        for combo in (self.solver_combo, self.estimator_combo, self.executor_combo):
            combo.currentIndexChanged.connect(self._on_fields_changed)
        for spin in (self.trials_spin, self.seed_spin, self.workers_spin):
            spin.valueChanged.connect(self._on_fields_changed)
        self.run_button.clicked.connect(self._on_run)
        self.cancel_button.clicked.connect(self._on_cancel)
        self.export_csv_button.clicked.connect(self._on_export_csv)
        self.export_plots_button.clicked.connect(self._on_export_plots)
        self.open_button.clicked.connect(self._on_open_selected)
        self.rows_view.doubleClicked.connect(self._on_row_double_clicked)
        self.rows_view.selectionModel().selectionChanged.connect(self._on_selection_changed)
        self.task.progress.connect(self._on_task_progress)
        self.task.finished.connect(self._on_task_finished)
        self.task.failed.connect(self._on_task_failed)
        self.task.cancelled.connect(self._on_task_cancelled)
        self.task.runningChanged.connect(self._on_task_running)
        self._refresh_timer.timeout.connect(self._on_refresh_timer)

    # ------------------------------------------------------------------ dialogs (testable)

    def show_error(self, title: str, text: str) -> None:
        """Tell the user something failed (tests replace this to read the message)."""
        QtWidgets.QMessageBox.warning(self, title, text)

    def ask_save_path(self, title: str, name_filter: str, suggested: str) -> str | None:
        """Where to write a file, or None (tests replace this)."""
        start = str(Path(self.last_folder()) / suggested)
        name, _ = QtWidgets.QFileDialog.getSaveFileName(self, title, start, name_filter)
        return name or None

    def last_folder(self) -> str:
        """The folder of the last export (the home folder at first)."""
        folder = str(QSettings().value(LAST_FOLDER_KEY, "") or "")
        return folder if folder and Path(folder).is_dir() else str(Path.home())

    # ------------------------------------------------------------------ the grid

    @property
    def base(self) -> Scenario:
        """The scenario every trial starts from (arena, robots, LIDAR, motion)."""
        return self._base

    def set_base(self, scenario: Scenario) -> None:
        """Start future sweeps from ``scenario``'s settings (its followers are not used)."""
        self._base = scenario
        self.step_edit.setPlaceholderText(f"not swept ({scenario.lidar.step_deg:g}°)")
        self._on_fields_changed()

    def checked_methods(self) -> list[str]:
        """The methods ticked in the list, in the list's order."""
        out = []
        for i in range(self.methods_list.count()):
            item = self.methods_list.item(i)
            if item.checkState() == Qt.CheckState.Checked:
                out.append(item.text())
        return out

    def set_methods(self, methods: Sequence[str]) -> None:
        """Tick exactly ``methods``."""
        wanted = set(methods)
        blocked = self.methods_list.blockSignals(True)
        for i in range(self.methods_list.count()):
            item = self.methods_list.item(i)
            state = Qt.CheckState.Checked if item.text() in wanted else Qt.CheckState.Unchecked
            item.setCheckState(state)
        self.methods_list.blockSignals(blocked)
        self._on_fields_changed()

    def grid(self) -> dict[str, list[Any]]:
        """The grid the fields describe, in the command line's order; `ExperimentError`
        names the first bad field."""
        grid: dict[str, list[Any]] = {
            "robots": parse_robots(self.robots_edit.text()),
            "spread": parse_numbers("spread", self.spread_edit.text()),
        }
        steps = parse_numbers("lidar.step_deg", self.step_edit.text(), required=False)
        if steps:
            grid["lidar.step_deg"] = steps
        # A single setting equal to the base's is not a column (as on the command line).
        estimators = list(self.estimator_combo.currentData() or [])
        if estimators != [self._base.estimator]:
            grid["estimator"] = estimators
        solvers = list(self.solver_combo.currentData() or [])
        if solvers != [self._base.solver]:
            grid["solver"] = solvers
        methods = self.checked_methods()
        if not methods:
            raise ExperimentError("method: tick at least one method")
        grid["method"] = methods
        return grid

    def experiment(self) -> Experiment:
        """The checked experiment of the fields (`ExperimentError` before any work)."""
        try:
            return make_experiment(
                self.grid(), self.trials_spin.value(), self.seed_spin.value(), self._base
            )
        except ExperimentError as exc:
            raise ExperimentError(
                str(exc).replace("use --solver exact", "choose the exact solver")
            ) from None

    def executor_spec(self) -> str:
        """The executor the fields ask for, as `make_executor` spells it."""
        return executor_spec(str(self.executor_combo.currentData()), self.address_edit.text())

    def apply_preset(self, name: str) -> None:
        """Fill the grid fields from ``PRESETS[name]`` (trials, seed, executor unchanged)."""
        preset = PRESETS[name]
        self._restoring = True
        try:
            self.robots_edit.setText(format_ints(preset.get("robots", (5,))))
            self.spread_edit.setText(format_numbers(preset.get("spread", (200.0,))))
            self.step_edit.setText(format_numbers(preset.get("lidar.step_deg", ())))
            self.solver_combo.setCurrentIndex(self.solver_combo.findText(self._base.solver))
            self.estimator_combo.setCurrentIndex(
                self.estimator_combo.findText(self._base.estimator)
            )
        finally:
            self._restoring = False
        self.set_methods(preset.get("method", (self._base.method,)))

    def matching_preset(self) -> str:
        """The preset whose grid the fields hold, or ``"custom"``."""
        try:
            grid = {k: tuple(v) for k, v in self.grid().items()}
        except ExperimentError:
            return CUSTOM
        for name, preset in PRESETS.items():
            if grid == {k: tuple(v) for k, v in preset.items()}:
                return name
        return CUSTOM

    def _on_preset_chosen(self, name: str) -> None:
        if name in PRESETS and not self._restoring:
            self.apply_preset(name)

    def _on_fields_changed(self, *_: Any) -> None:
        if self._restoring:
            return
        dask = self.executor_combo.currentData() == "dask"
        self.address_edit.setEnabled(dask and not self.task.running)
        self.workers_spin.setEnabled(
            self.executor_combo.currentData() in ("process", "dask-local") and not self.task.running
        )
        preset = self.matching_preset()
        if self.preset_combo.currentText() != preset:
            blocked = self.preset_combo.blockSignals(True)
            self.preset_combo.setCurrentText(preset)
            self.preset_combo.blockSignals(blocked)
        self.size_label.setText(self.size_text())
        self._save_settings()

    def size_text(self) -> str:
        """ "Size: 9 configurations × 200 trials = 1800 runs", or what is wrong."""
        try:
            grid = self.grid()
        except ExperimentError as exc:
            return f"Size: {DASH} ({exc})"
        configs = math.prod(len(v) for v in grid.values())
        trials = self.trials_spin.value()
        c = "configuration" if configs == 1 else "configurations"
        t = "trial" if trials == 1 else "trials"
        return f"Size: {configs} {c} × {trials} {t} = {configs * trials} runs"

    # ------------------------------------------------------------------ settings

    _FIELDS = (
        "robots",
        "spread",
        "lidar_steps",
        "methods",
        "solver",
        "estimator",
        "trials",
        "seed",
        "workers",
        "executor",
        "dask_address",
    )

    def _save_settings(self) -> None:
        if self._restoring:
            return
        s = QSettings()
        s.beginGroup(SETTINGS_GROUP)
        s.setValue("robots", self.robots_edit.text())
        s.setValue("spread", self.spread_edit.text())
        s.setValue("lidar_steps", self.step_edit.text())
        s.setValue("methods", ",".join(self.checked_methods()))
        s.setValue("solver", self.solver_combo.currentText())
        s.setValue("estimator", self.estimator_combo.currentText())
        s.setValue("trials", str(self.trials_spin.value()))
        s.setValue("seed", str(self.seed_spin.value()))
        s.setValue("workers", str(self.workers_spin.value()))
        s.setValue("executor", str(self.executor_combo.currentData()))
        s.setValue("dask_address", self.address_edit.text())
        s.endGroup()

    def _restore_settings(self) -> None:
        s = QSettings()
        s.beginGroup(SETTINGS_GROUP)
        saved = {k: s.value(k) for k in self._FIELDS if s.contains(k)}
        geometry = s.value("geometry")
        splitter = s.value("splitter")
        s.endGroup()
        if not saved:
            self.apply_preset("fig10a")
        else:
            self._restoring = True
            try:
                self.robots_edit.setText(str(saved.get("robots", "5")))
                self.spread_edit.setText(str(saved.get("spread", "200")))
                self.step_edit.setText(str(saved.get("lidar_steps", "")))
                for combo, key in (
                    (self.solver_combo, "solver"),
                    (self.estimator_combo, "estimator"),
                ):
                    i = combo.findText(str(saved.get(key, "")))
                    if i >= 0:
                        combo.setCurrentIndex(i)
                for spin, key in (
                    (self.trials_spin, "trials"),
                    (self.seed_spin, "seed"),
                    (self.workers_spin, "workers"),
                ):
                    with contextlib.suppress(ValueError):
                        spin.setValue(int(str(saved.get(key, spin.value()))))
                i = self.executor_combo.findData(str(saved.get("executor", "process")))
                if i >= 0:
                    self.executor_combo.setCurrentIndex(i)
                self.address_edit.setText(str(saved.get("dask_address", "")))
            finally:
                self._restoring = False
            methods = [m for m in str(saved.get("methods", "")).split(",") if m]
            self.set_methods(methods)
        if isinstance(geometry, QtCore.QByteArray):
            self.restoreGeometry(geometry)
        if isinstance(splitter, QtCore.QByteArray):
            self.splitter.restoreState(splitter)

    def _save_geometry(self) -> None:
        s = QSettings()
        s.setValue(f"{SETTINGS_GROUP}/geometry", self.saveGeometry())
        s.setValue(f"{SETTINGS_GROUP}/splitter", self.splitter.saveState())

    # ------------------------------------------------------------------ results

    @property
    def current_experiment(self) -> Experiment | None:
        """The experiment whose rows the window holds (None before the first run)."""
        return self._exp

    @property
    def rows(self) -> list[Row]:
        """The finished rows, in the order they arrived."""
        return list(self._rows)

    def csv_text(self) -> str:
        """The rows as CSV, exactly as ``polyform experiment`` writes them."""
        if self._exp is None:
            raise ExperimentError("there are no results yet: press Run")
        return rows_to_csv(self._exp, self._rows)

    def _title_text(self) -> str:
        if self._exp is None:
            return ""
        preset = self.preset_combo.currentText()
        name = preset if preset != CUSTOM else "custom grid"
        return f"{name} — {len(self._rows)} of {self._exp.size} trials, seed {self._exp.seed}"

    def _reset_results(self, exp: Experiment, rows: Sequence[Row] = ()) -> None:
        self._exp = exp
        self._rows = list(rows)
        self._plain = [plain_row(r) for r in self._rows]
        self._keys = {row_key(r, exp.columns) for r in self._rows}
        self.summary_model.reset(exp)
        self.rows_model.reset(exp, self._rows)
        self.plots.reset(exp, self._title_text())
        self.summary_view.resizeColumnsToContents()
        self._refresh_views()

    def _take_rows(self) -> int:
        """Move the batches the worker has queued into the tables; how many rows came."""
        new: list[Row] = []
        while True:
            try:
                prog = self._inbox.get_nowait()
            except queue.Empty:
                break
            assert self._exp is not None
            for row in prog.rows:
                key = row_key(row, self._exp.columns)
                if key not in self._keys:  # a resumed sweep never repeats a row
                    self._keys.add(key)
                    new.append(row)
        if new:
            self._rows.extend(new)
            self._plain.extend(plain_row(r) for r in new)
            self.rows_model.add(new)
            self._dirty = True
            self._update_progress()
        return len(new)

    def _refresh_views(self) -> None:
        self._dirty = False
        self.summary_model.update(self._plain)
        self.plots.update_rows(self._plain)
        self.plots.set_title(self._title_text())
        self._update_progress()

    def _update_progress(self) -> None:
        total = self._exp.size if self._exp else 1
        self.progress_bar.setFormat("%v / %m runs" if self._exp else "no sweep yet")
        self.progress_bar.setRange(0, max(total, 1))
        self.progress_bar.setValue(len(self._rows))
        if not self.task.running:
            return
        elapsed = time.monotonic() - self._started
        ran = len(self._rows) - self._session_start_rows
        text = f"{format_duration(elapsed)} elapsed"
        if ran > 0:
            left = elapsed / ran * (total - len(self._rows))
            text += f" · ETA {format_duration(left)} · {ran / max(elapsed, 1e-9):.1f} runs/s"
        self.eta_label.setText(text)

    def _set_status(self, text: str, *, error: bool = False) -> None:
        self.status_label.setStyleSheet("color: #B03A2E;" if error else "")
        self.status_label.setText(text)
        self.statusBar().showMessage(text.splitlines()[0] if text else "")

    # ------------------------------------------------------------------ running

    def start(self) -> bool:
        """Check the grid and start the sweep in the background; False when refused."""
        if self.task.running:
            return False
        try:
            exp = self.experiment()
            spec = self.executor_spec()
        except ExperimentError as exc:
            self._set_status(f"Not started: {exc}", error=True)
            return False
        resume = self._exp == exp and 0 < len(self._rows) < exp.size
        if resume:
            skip = frozenset(done_keys(exp, self._rows))
            self._set_status(
                f"Resuming: {len(self._rows)} rows kept, {exp.size - len(self._rows)} to run."
            )
        else:
            skip = frozenset()
            self._reset_results(exp)
            self._set_status(f"Running {exp.size} trials…")
        workers = self.workers_spin.value()
        batch, pending = batch_plan(spec, exp.size - len(skip), workers)
        request = SweepRequest(exp, spec, workers, skip, batch, pending)
        self._inbox = queue.SimpleQueue()
        inbox = self._inbox
        self._started = time.monotonic()
        self._session_start_rows = len(self._rows)
        self.task.start(lambda: sweep_steps(request, inbox))
        self._refresh_timer.start()
        self._update_progress()
        self.runStarted.emit()
        return True

    def cancel(self) -> None:
        """Stop after the batches running now; the finished rows stay."""
        if self.task.running:
            self.task.cancel()
            self._set_status("Cancelling after the trials running now…")

    def _on_run(self) -> None:
        self.start()

    def _on_cancel(self) -> None:
        self.cancel()

    def _on_task_progress(self, _phase: str, _fraction: float) -> None:
        self._take_rows()

    def _on_refresh_timer(self) -> None:
        self._take_rows()
        if self._dirty:
            self._refresh_views()

    def _end_run(self) -> None:
        self._refresh_timer.stop()
        self._take_rows()
        self._refresh_views()
        elapsed = time.monotonic() - self._started
        self.eta_label.setText(f"{format_duration(elapsed)} elapsed")
        self.summary_view.resizeColumnsToContents()
        self.rows_view.resizeColumnsToContents()

    def _on_task_finished(self, _result: object) -> None:
        self._end_run()
        ran = len(self._rows) - self._session_start_rows
        elapsed = time.monotonic() - self._started
        self._set_status(
            f"Finished: {len(self._rows)} rows ({ran} run in {elapsed:.1f} s). "
            "Double-click a trial to open it in the arena."
        )
        self.runEnded.emit("finished")

    def _on_task_cancelled(self) -> None:
        self._end_run()
        total = self._exp.size if self._exp else 0
        self._set_status(
            f"Cancelled: {len(self._rows)} of {total} rows kept; export them, or press Run "
            "to run the rest."
        )
        self.runEnded.emit("cancelled")

    def _on_task_failed(self, message: str) -> None:
        self._end_run()
        text = _EXCEPTION_PREFIX.sub("", message, count=1)
        self._set_status(f"Failed: {text} ({len(self._rows)} rows kept)", error=True)
        self.show_error("Experiment failed", text)
        self.runEnded.emit("failed")

    def _on_task_running(self, running: bool) -> None:
        editors: tuple[QtWidgets.QWidget, ...] = (
            self.preset_combo,
            self.robots_edit,
            self.spread_edit,
            self.step_edit,
            self.methods_list,
            self.solver_combo,
            self.estimator_combo,
            self.trials_spin,
            self.seed_spin,
            self.executor_combo,
        )
        for w in editors:
            w.setEnabled(not running)
        self.run_button.setEnabled(not running)
        self.cancel_button.setEnabled(running)
        self._on_fields_changed()
        self._on_selection_changed()

    # ------------------------------------------------------------------ exports

    def _suggested_name(self, suffix: str) -> str:
        preset = self.preset_combo.currentText()
        stem = preset if preset != CUSTOM else "experiment"
        trials = self._exp.trials if self._exp else self.trials_spin.value()
        return f"{stem}-{trials}-trials{suffix}"

    def _remember_folder(self, path: Path) -> None:
        QSettings().setValue(LAST_FOLDER_KEY, str(path.resolve().parent))

    def write_csv(self, path: str | os.PathLike[str]) -> bool:
        """Write the rows to ``path`` (atomically); a failure is shown, naming the file."""
        p = Path(path)
        if not self._rows:
            self.show_error("Cannot export CSV", "There are no rows yet: press Run.")
            return False
        try:
            if self._exp is None:
                raise ExperimentError("there are no results yet: press Run")
            write_results(p, self._exp, self._rows)  # with its provenance file
        except OSError as exc:
            self.show_error("Cannot export CSV", f"Cannot write {p}:\n\n{exc.strerror or exc}")
            return False
        self._remember_folder(p)
        self._set_status(f"Wrote {len(self._rows)} rows to {p.name}.")
        return True

    def write_plots(self, path: str | os.PathLike[str]) -> bool:
        """Write the plots to ``path`` (PNG or SVG by its suffix); a failure is shown."""
        p = Path(path)
        if self._exp is None:
            self.show_error("Cannot export plots", "There are no results yet: press Run.")
            return False
        if p.suffix.lower() not in (".png", ".svg"):
            self.show_error("Cannot export plots", f"{p.name}: use a .png or .svg name.")
            return False
        try:
            export_widget_image(self.plots, p)
        except (OSError, ValueError) as exc:
            reason = getattr(exc, "strerror", None) or exc
            self.show_error("Cannot export plots", f"Cannot write {p}:\n\n{reason}")
            return False
        self._remember_folder(p)
        self._set_status(f"Wrote the plots to {p.name}.")
        return True

    def _on_export_csv(self) -> None:
        if not self._rows:
            self.show_error("Cannot export CSV", "There are no rows yet: press Run.")
            return
        path = self.ask_save_path("Export CSV", "CSV files (*.csv)", self._suggested_name(".csv"))
        if path:
            if not Path(path).suffix:
                path += ".csv"
            self.write_csv(path)

    def _on_export_plots(self) -> None:
        if self._exp is None:
            self.show_error("Cannot export plots", "There are no results yet: press Run.")
            return
        path = self.ask_save_path(
            "Export plots", "PNG image (*.png);;SVG drawing (*.svg)", self._suggested_name(".png")
        )
        if path:
            if not Path(path).suffix:
                path += ".png"
            self.write_plots(path)

    # ------------------------------------------------------------------ opening a trial

    def scenario_of_row(self, i: int) -> Scenario:
        """The scenario of the ``i``-th line of the trials table (`trial_scenario`)."""
        assert self._exp is not None
        row = self.rows_model.row(i)
        config = tuple((name, row[name]) for name in self._exp.columns)
        scenario, _ = trial_scenario(self._exp.base, config, int(row["trial"]), self._exp.seed)
        return scenario

    def open_row(self, i: int) -> None:
        """Emit `openScenario` with the ``i``-th trial's scenario."""
        if self._exp is None or not 0 <= i < self.rows_model.rowCount():
            return
        scenario = self.scenario_of_row(i)
        seed = self.rows_model.row(i)["seed"]
        # The table's seed is the trial's layout seed; the scenario's own seed (the Scenario
        # dock's) is the sensor-noise seed, shared by every trial. The name says both.
        scenario = dataclasses.replace(
            scenario, name=f"{scenario.name}; layout seed {seed}, noise seed {scenario.seed}"
        )
        self.openScenario.emit(scenario)
        self._set_status(f"Opened {scenario.name} in the arena.")

    def _selected_row(self) -> int | None:
        rows = self.rows_view.selectionModel().selectedRows()
        return rows[0].row() if rows else None

    def _on_selection_changed(self, *_: Any) -> None:
        self.open_button.setEnabled(self._selected_row() is not None)

    def _on_open_selected(self) -> None:
        i = self._selected_row()
        if i is not None:
            self.open_row(i)

    def _on_row_double_clicked(self, index: QtCore.QModelIndex) -> None:
        if index.isValid():
            self.open_row(index.row())

    # ------------------------------------------------------------------ closing

    def shutdown(self) -> None:
        """Cancel a running sweep and wait for its thread (keeps the rows)."""
        if self.task.running:
            self.task.wait()
            self._end_run()
            self._set_status(f"Cancelled: {len(self._rows)} rows kept.")

    def _on_about_to_quit(self) -> None:
        self.shutdown()

    def closeEvent(self, event: QtGui.QCloseEvent) -> None:  # noqa: N802
        """Cancel a running sweep (`shutdown`), then save the settings and the window geometry."""
        self.shutdown()
        self._save_settings()
        self._save_geometry()
        super().closeEvent(event)
