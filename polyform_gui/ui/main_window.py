"""The main window: menus, the phase bar, docks and the status bar. Wiring only.

State lives in the `Document` (scenario, undo stack, run); the window connects the
document's signals to the arena layers and panels, and its actions to the document and to
the background `Task`. Everything that asks the user something goes through one method
(`show_error`, `ask_unsaved`, `ask_open_path`, `ask_save_path`) so tests can replace it.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets
from PySide6.QtCore import QSettings, Qt, Signal

from polyform_gui import __version__
from polyform_gui.core import scenario as sc
from polyform_gui.core.formation import FormationError, formation_goals
from polyform_gui.core.scenario import ScenarioError, atomic_write_text

from .arena.beams import BeamsLayer
from .arena.estimates import EstimatesLayer
from .arena.goals import GoalsLayer
from .arena.paths import PathsLayer
from .arena.robots import RobotEditor, RobotsLayer
from .arena.trails import TrailsLayer
from .arena.view import ArenaView
from .document import Document
from .export import write_picture
from .panels.matrices import MatricesPanel
from .panels.metrics import MetricsPanel
from .panels.permutations import PermutationPanel
from .panels.playback import PlaybackPanel
from .panels.scenario import ScenarioPanel
from .workers import Task

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

PHASES = ("scan", "localise", "assign", "plan", "execute")
PHASE_TITLES = {
    "scan": "Scan",
    "localise": "Localise",
    "assign": "Assign",
    "plan": "Plan",
    "execute": "Execute",
}
PHASE_TIPS = {
    "scan": "Step 1: every robot's RP LIDAR sweep (eq. 9), animated beam by beam.",
    "localise": "Step 1: the leader's estimates of every follower (eqs. 10–21), matrices A and B.",
    "assign": "Step 2: goals and Heap's permutations (eqs. 22–25, 37–38).",
    "plan": "Step 3: visible-tangent paths and their rasters (eqs. 26–36).",
    "execute": "Step 4: the supervised motion, played back.",
}
MAX_RECENT = 8
SCENARIO_FILTER = "Polyform scenario (*.json *.toml *.yaml *.yml);;All files (*)"
SCENARIO_SUFFIXES = (".json", ".toml", ".yaml", ".yml")


class MainWindow(QtWidgets.QMainWindow):
    """Polyform's main window."""

    runFinished = Signal(object)
    runFailed = Signal(str)

    def __init__(self, document: Document | None = None, *, remember_settings: bool = True) -> None:
        super().__init__()
        self.remember_settings = remember_settings
        self.document = document if document is not None else Document(parent=self)
        self.task = Task(self)
        self._phase: str | None = None
        self._pending_phase: str | None = None
        self._task_kind = ""
        self._task_scenario: sc.Scenario | None = None
        self._comparison: dict[str, Run] | None = None
        self._candidate: tuple[int, ...] | None = None
        self.experiments_window: Any = None
        self._pending_play = False
        self.setObjectName("MainWindow")
        self.setAcceptDrops(True)
        self.setDockOptions(
            QtWidgets.QMainWindow.DockOption.AnimatedDocks
            | QtWidgets.QMainWindow.DockOption.AllowTabbedDocks
        )
        self._build_arena()
        self._build_docks()
        self._build_actions()
        self._build_menus()
        self._build_toolbar()
        self._build_status_bar()
        self._connect()
        self._default_state = self.saveState()
        self.resize(1500, 940)
        self._restore_settings()
        self._on_scenario_changed(self.document.scenario)
        self._on_path_changed(self.document.path)
        self._on_run_changed(self.document.run)

    # ================================================================== building

    def _build_arena(self) -> None:
        self.arena = ArenaView()
        self.arena.setObjectName("arena")
        plot = self.arena.plot_item
        self.goals_layer = GoalsLayer(plot)
        self.beams_layer = BeamsLayer(plot)
        self.estimates_layer = EstimatesLayer(plot)
        self.paths_layer = PathsLayer(plot)
        self.trails_layer = TrailsLayer(plot)
        self.robots_layer = RobotsLayer(plot)
        self.editor = RobotEditor(self.arena.view_box, self.robots_layer, self.document, self)
        self.setCentralWidget(self.arena)

    def _dock(
        self, title: str, name: str, widget: QtWidgets.QWidget, area: Qt.DockWidgetArea
    ) -> QtWidgets.QDockWidget:
        dock = QtWidgets.QDockWidget(title, self)
        dock.setObjectName(name)
        dock.setWidget(widget)
        dock.setFeatures(
            QtWidgets.QDockWidget.DockWidgetFeature.DockWidgetMovable
            | QtWidgets.QDockWidget.DockWidgetFeature.DockWidgetClosable
            | QtWidgets.QDockWidget.DockWidgetFeature.DockWidgetFloatable
        )
        self.addDockWidget(area, dock)
        return dock

    def _build_docks(self) -> None:
        left = Qt.DockWidgetArea.LeftDockWidgetArea
        right = Qt.DockWidgetArea.RightDockWidgetArea
        bottom = Qt.DockWidgetArea.BottomDockWidgetArea
        self.scenario_panel = ScenarioPanel(self.document)
        self.permutation_panel = PermutationPanel()
        self.metrics_panel = MetricsPanel()
        self.matrices_panel = MatricesPanel()
        self.playback_panel = PlaybackPanel()
        self.scenario_dock = self._dock("Scenario", "scenarioDock", self.scenario_panel, left)
        self.permutations_dock = self._dock(
            "Permutations", "permutationsDock", self.permutation_panel, right
        )
        self.metrics_dock = self._dock("Metrics", "metricsDock", self.metrics_panel, right)
        self.matrices_dock = self._dock("Matrices", "matricesDock", self.matrices_panel, right)
        self.playback_dock = self._dock("Playback", "playbackDock", self.playback_panel, bottom)
        self.tabifyDockWidget(self.permutations_dock, self.matrices_dock)
        self.permutations_dock.raise_()
        self.setCorner(Qt.Corner.BottomLeftCorner, left)
        self.setCorner(Qt.Corner.BottomRightCorner, right)
        self.resizeDocks(
            [self.scenario_dock, self.permutations_dock], [410, 420], Qt.Orientation.Horizontal
        )
        self.resizeDocks(
            [self.permutations_dock, self.metrics_dock], [560, 300], Qt.Orientation.Vertical
        )
        self.docks = (
            self.scenario_dock,
            self.permutations_dock,
            self.metrics_dock,
            self.matrices_dock,
            self.playback_dock,
        )

    def _action(
        self,
        text: str,
        slot: Callable[..., Any] | None = None,
        shortcut: QtGui.QKeySequence | str | list[QtGui.QKeySequence] | None = None,
        tip: str = "",
        checkable: bool = False,
        icon: QtWidgets.QStyle.StandardPixmap | None = None,
    ) -> QtGui.QAction:
        action = QtGui.QAction(text, self)
        if shortcut is not None:
            if isinstance(shortcut, list):
                action.setShortcuts(shortcut)
            else:
                action.setShortcut(QtGui.QKeySequence(shortcut))
        if tip:
            action.setStatusTip(tip)
            action.setToolTip(tip)
        if icon is not None:
            action.setIcon(self.style().standardIcon(icon))
        action.setCheckable(checkable)
        if slot is not None:
            if checkable:
                action.toggled.connect(slot)
            else:
                action.triggered.connect(lambda _=False: slot())
        return action

    def _build_actions(self) -> None:
        Key = QtGui.QKeySequence.StandardKey  # noqa: N806 - an alias of a Qt enum
        Px = QtWidgets.QStyle.StandardPixmap  # noqa: N806
        self.act_new = self._action(
            "&New",
            self.new_document,
            Key.New,
            "Start again from the built-in scenario.",
            icon=Px.SP_FileIcon,
        )
        self.act_open = self._action(
            "&Open…",
            self.open_dialog,
            Key.Open,
            "Open a scenario file.",
            icon=Px.SP_DialogOpenButton,
        )
        self.act_save = self._action(
            "&Save", self.save, Key.Save, "Save the scenario.", icon=Px.SP_DialogSaveButton
        )
        self.act_save_as = self._action(
            "Save &As…", self.save_as, "Ctrl+Shift+S", "Save the scenario under a new name."
        )
        self.act_export_report = self._action(
            "Report &JSON…", self.export_report, tip="The run's full report as JSON."
        )
        self.act_export_followers = self._action(
            "&Followers CSV…", self.export_followers, tip="One row per follower."
        )
        self.act_export_trajectory = self._action(
            "&Trajectory CSV…", self.export_trajectory, tip="Every robot's pose at every tick."
        )
        self.act_export_png = self._action(
            "Arena &PNG…", self.export_png, tip="The arena as a picture."
        )
        self.act_export_svg = self._action(
            "Arena &SVG…", self.export_svg, tip="The arena as a vector drawing."
        )
        self.act_quit = self._action("&Quit", self.close, Key.Quit, "Quit Polyform.")
        stack = self.document.undo_stack
        self.act_undo = stack.createUndoAction(self, "&Undo")
        self.act_undo.setShortcuts([QtGui.QKeySequence(Key.Undo)])
        self.act_redo = stack.createRedoAction(self, "&Redo")
        self.act_redo.setShortcuts(
            [QtGui.QKeySequence("Ctrl+Shift+Z"), QtGui.QKeySequence("Ctrl+Y")]
        )
        self.act_add = self._action(
            "&Add follower",
            self._on_add_mode_toggled,
            "A",
            "Click the arena to place a follower (or Ctrl-click at any time).",
            checkable=True,
        )
        self.act_delete = self._action(
            "&Delete selected", self.delete_selected, Key.Delete, "Delete the selected follower."
        )
        self.act_randomise = self._action(
            "&Randomise…", self._on_randomise_requested, tip="Scatter the robots at random."
        )
        self.phase_group = QtGui.QActionGroup(self)
        self.phase_group.setExclusive(True)
        self.phase_actions: dict[str, QtGui.QAction] = {}
        for k, phase in enumerate(PHASES, start=1):
            action = self._action(
                PHASE_TITLES[phase], None, f"Ctrl+{k}", PHASE_TIPS[phase], checkable=True
            )
            action.triggered.connect(lambda _=False, p=phase: self.show_phase(p, play=True))
            self.phase_group.addAction(action)
            self.phase_actions[phase] = action
        self.act_run_all = self._action(
            "Run &all",
            self.run_all,
            "F5",
            "Simulate scan to execute, then play it back.",
            icon=Px.SP_MediaPlay,
        )
        self.act_compare = self._action(
            "&Compare methods",
            self.compare_methods,
            "F6",
            "Run every assignment method on this scenario.",
        )
        self.act_cancel = self._action(
            "&Cancel", self.cancel, "Esc", "Stop the running simulation.", icon=Px.SP_BrowserStop
        )
        self.act_cancel.setEnabled(False)
        self.act_experiments = self._action(
            "&Experiments…",
            self.show_experiments,
            "Ctrl+E",
            "Sweep settings over many seeded trials (the paper's Fig. 10 and more).",
        )
        self.act_reset_layout = self._action(
            "&Reset layout", self.reset_layout, tip="Put every panel back where it started."
        )
        self.act_zoom = self._action(
            "&Zoom to arena", self.arena.reset_zoom, "Ctrl+0", "Show the whole arena."
        )
        self.act_raster = self._action(
            "Ra&ster points",
            self._on_raster_toggled,
            tip="Show the DDA raster every path follows (eqs. 26–36).",
            checkable=True,
        )
        self.act_trails = self._action(
            "&Trails",
            self._on_trails_toggled,
            tip="Show the robots' trails while executing.",
            checkable=True,
        )
        self.act_trails.setChecked(True)
        self.act_about = self._action("&About Polyform", self.about)
        self.act_shortcuts = self._action(
            "&Keyboard shortcuts", self.show_shortcuts, Key.HelpContents
        )

    def _build_menus(self) -> None:
        bar = self.menuBar()
        file_menu = bar.addMenu("&File")
        file_menu.addActions([self.act_new, self.act_open])
        self.recent_menu = file_menu.addMenu("Open &Recent")
        self._build_samples_menu(file_menu.addMenu("Open Sa&mple"))
        file_menu.addActions([self.act_save, self.act_save_as])
        file_menu.addSeparator()
        export = file_menu.addMenu("&Export")
        export.addActions(
            [self.act_export_report, self.act_export_followers, self.act_export_trajectory]
        )
        export.addSeparator()
        export.addActions([self.act_export_png, self.act_export_svg])
        file_menu.addSeparator()
        file_menu.addAction(self.act_quit)
        edit = bar.addMenu("&Edit")
        edit.addActions([self.act_undo, self.act_redo])
        edit.addSeparator()
        edit.addActions([self.act_add, self.act_delete, self.act_randomise])
        run = bar.addMenu("&Run")
        run.addActions(list(self.phase_actions.values()))
        run.addSeparator()
        run.addActions([self.act_run_all, self.act_compare, self.act_cancel])
        run.addSeparator()
        run.addAction(self.act_experiments)
        view = bar.addMenu("&View")
        for dock in self.docks:
            view.addAction(dock.toggleViewAction())
        view.addSeparator()
        view.addActions([self.act_raster, self.act_trails, self.act_zoom])
        view.addSeparator()
        view.addAction(self.act_reset_layout)
        help_menu = bar.addMenu("&Help")
        help_menu.addActions([self.act_shortcuts, self.act_about])
        self._rebuild_recent_menu()

    def _build_toolbar(self) -> None:
        files = self.addToolBar("File")
        files.setObjectName("fileToolBar")
        files.addActions([self.act_new, self.act_open, self.act_save])
        phases = self.addToolBar("Phases")
        phases.setObjectName("phaseToolBar")
        phases.setToolButtonStyle(Qt.ToolButtonStyle.ToolButtonTextOnly)
        for k, phase in enumerate(PHASES):
            if k:
                arrow = QtWidgets.QLabel("→")
                arrow.setStyleSheet("color: #6c757d; padding: 0 2px;")
                phases.addWidget(arrow)
            phases.addAction(self.phase_actions[phase])
        phases.addSeparator()
        phases.setToolButtonStyle(Qt.ToolButtonStyle.ToolButtonTextBesideIcon)
        phases.addActions([self.act_run_all, self.act_compare, self.act_cancel])
        self.phase_toolbar = phases

    def _build_status_bar(self) -> None:
        status = self.statusBar()
        self.cursor_label = QtWidgets.QLabel("")
        self.cursor_label.setMinimumWidth(170)
        self.cursor_label.setToolTip("The mouse position in arena units (cm).")
        self.progress = QtWidgets.QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setMaximumWidth(220)
        self.progress.setTextVisible(True)
        self.progress.hide()
        self.cancel_button = QtWidgets.QToolButton()
        self.cancel_button.setDefaultAction(self.act_cancel)
        self.cancel_button.hide()
        status.addPermanentWidget(self.progress)
        status.addPermanentWidget(self.cancel_button)
        status.addPermanentWidget(self.cursor_label)

    def _connect(self) -> None:
        doc = self.document
        doc.scenarioChanged.connect(self._on_scenario_changed)
        doc.pathChanged.connect(self._on_path_changed)
        doc.modifiedChanged.connect(self._on_modified_changed)
        doc.runChanged.connect(self._on_run_changed)
        self.arena.cursorMoved.connect(self._on_cursor_moved)
        self.arena.cursorLeft.connect(self._on_cursor_left)
        self.editor.message.connect(self._on_message)
        self.editor.addModeChanged.connect(self._on_add_mode_changed)
        self.editor.selectionChanged.connect(self._on_selection_changed)
        self.scenario_panel.message.connect(self._on_message)
        self.task.progress.connect(self._on_task_progress)
        self.task.finished.connect(self._on_task_finished)
        self.task.failed.connect(self._on_task_failed)
        self.task.cancelled.connect(self._on_task_cancelled)
        self.task.runningChanged.connect(self._on_task_running)
        self.playback_panel.timeChanged.connect(self._on_time_changed)
        self.playback_panel.sweepChanged.connect(self._on_sweep_changed)
        self.playback_panel.modeChanged.connect(self._on_playback_mode_changed)
        self.permutation_panel.candidateChanged.connect(self._on_candidate_changed)
        self._on_selection_changed(None)

    # ================================================================== settings

    def _restore_settings(self) -> None:
        if not self.remember_settings:
            return
        s = QSettings()
        geometry = s.value("window/geometry")
        if isinstance(geometry, QtCore.QByteArray) and not geometry.isEmpty():
            self.restoreGeometry(geometry)
        state = s.value("window/state")
        if isinstance(state, QtCore.QByteArray) and not state.isEmpty():
            self.restoreState(state)

    def _save_settings(self) -> None:
        if not self.remember_settings:
            return
        s = QSettings()
        s.setValue("window/geometry", self.saveGeometry())
        s.setValue("window/state", self.saveState())
        s.sync()

    def recent_files(self) -> list[str]:
        """The recently opened or saved scenario files, newest first (at most 8)."""
        value = QSettings().value("recentFiles", [])
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list | tuple):  # a corrupt settings file: start afresh
            return []
        return [v for v in value if isinstance(v, str) and v][:MAX_RECENT]

    def _add_recent(self, path: Path) -> None:
        name = str(path.resolve())
        files = [name] + [f for f in self.recent_files() if f != name]
        s = QSettings()
        s.setValue("recentFiles", files[:MAX_RECENT])
        s.setValue("lastFolder", str(path.resolve().parent))
        self._rebuild_recent_menu()

    def last_folder(self) -> str:
        """The folder of the last file opened or saved (the home folder at first)."""
        folder = QSettings().value("lastFolder", "")
        return str(folder) if folder and Path(str(folder)).is_dir() else str(Path.home())

    def _rebuild_recent_menu(self) -> None:
        self.recent_menu.clear()
        files = self.recent_files()
        for k, name in enumerate(files, start=1):
            action = self.recent_menu.addAction(f"&{k} {Path(name).name}")
            action.setToolTip(name)
            action.setStatusTip(name)
            action.triggered.connect(lambda _=False, n=name: self.open_path(n))
        if files:
            self.recent_menu.addSeparator()
            self.recent_menu.addAction("Clear list", self._on_clear_recent)
        self.recent_menu.setEnabled(bool(files))

    def _on_clear_recent(self) -> None:
        QSettings().setValue("recentFiles", [])
        self._rebuild_recent_menu()

    def reset_layout(self) -> None:
        """Every dock back in its first place, all of them shown."""
        self.restoreState(self._default_state)
        for dock in self.docks:
            dock.show()

    # ================================================================== dialogs (testable)

    def show_error(self, title: str, text: str) -> None:
        """Tell the user something failed (tests replace this to read the message)."""
        QtWidgets.QMessageBox.warning(self, title, text)

    def ask_unsaved(self) -> str:
        """Ask what to do with unsaved changes: "save", "discard" or "cancel"."""
        box = QtWidgets.QMessageBox(self)
        box.setIcon(QtWidgets.QMessageBox.Icon.Warning)
        box.setWindowTitle("Unsaved changes")
        box.setText(f"Save the changes to {self.document.display_name()}?")
        box.setInformativeText("Your changes will be lost if you don't save them.")
        buttons = QtWidgets.QMessageBox.StandardButton
        box.setStandardButtons(buttons.Save | buttons.Discard | buttons.Cancel)
        box.setDefaultButton(buttons.Save)
        answer = box.exec()
        return {buttons.Save: "save", buttons.Discard: "discard"}.get(buttons(answer), "cancel")

    def ask_open_path(self) -> str | None:
        """A scenario file to open, or None."""
        name, _ = QtWidgets.QFileDialog.getOpenFileName(
            self, "Open scenario", self.last_folder(), SCENARIO_FILTER
        )
        return name or None

    def ask_save_path(self, title: str, name_filter: str, suggested: str) -> str | None:
        """Where to write a file, or None."""
        start = str(Path(self.last_folder()) / suggested)
        name, _ = QtWidgets.QFileDialog.getSaveFileName(self, title, start, name_filter)
        return name or None

    def confirm_discard(self) -> bool:
        """True when unsaved changes may go (saved first if the user asks)."""
        if not self.document.modified:
            return True
        answer = self.ask_unsaved()
        if answer == "save":
            return self.save()
        return answer == "discard"

    # ================================================================== files

    def new_document(self) -> bool:
        """File ▸ New: the built-in scenario, untitled."""
        if not self.confirm_discard():
            return False
        self._cancel_task()
        self.document.new()
        self._on_message("New scenario.")
        return True

    def open_dialog(self) -> bool:
        if not self.confirm_discard():
            return False
        name = self.ask_open_path()
        return self.open_path(name, confirmed=True) if name else False

    def open_path(self, path: str | os.PathLike[str], *, confirmed: bool = False) -> bool:
        """Open a scenario file; a bad file is reported and nothing changes."""
        if not confirmed and not self.confirm_discard():
            return False
        p = Path(path)
        scenario = self._load_or_report(p, "Cannot open scenario")
        if scenario is None:
            return False
        self._cancel_task()
        self.document.new(scenario, p)
        self._add_recent(p)
        self._on_message(f"Opened {p}.")
        return True

    def show_experiments(self) -> None:
        """The Experiments window (one per main window, kept between uses)."""
        from .experiments import ExperimentsWindow

        if self.experiments_window is None:
            self.experiments_window = ExperimentsWindow(self, base=self.document.scenario)
            self.experiments_window.openScenario.connect(self._on_open_trial)
        else:
            self.experiments_window.set_base(self.document.scenario)
        self.experiments_window.show()
        self.experiments_window.raise_()
        self.experiments_window.activateWindow()

    def _on_open_trial(self, scenario: object) -> None:
        if isinstance(scenario, sc.Scenario) and self.open_scenario(scenario):
            self.raise_()
            self.activateWindow()

    def open_sample(self, path: str | os.PathLike[str]) -> bool:
        """Open a bundled sample as a new, untitled scenario (Save asks where)."""
        if not self.confirm_discard():
            return False
        scenario = self._load_or_report(Path(path), "Cannot open sample")
        return scenario is not None and self.open_scenario(scenario, confirmed=True)

    def _load_or_report(self, path: Path, title: str) -> sc.Scenario | None:
        """The scenario in ``path``, or None after telling the user why not."""
        try:
            return sc.load(path)
        except ScenarioError as exc:
            self.show_error(title, f"Cannot open {path.name}:\n\n{exc}")
            return None

    def open_scenario(self, scenario: sc.Scenario, *, confirmed: bool = False) -> bool:
        """Show ``scenario`` as a new, untitled document (samples, experiment rows)."""
        if not confirmed and not self.confirm_discard():
            return False
        self._cancel_task()
        self.document.new(scenario, None)
        self._on_message(f"Opened {scenario.name or 'scenario'}.")
        return True

    def _build_samples_menu(self, menu: QtWidgets.QMenu) -> None:
        from polyform_gui.samples import sample_scenarios

        for title, path in sample_scenarios():
            action = menu.addAction(title)
            action.setStatusTip(f"Open the sample scenario {path.name}.")
            action.triggered.connect(lambda _=False, p=path: self.open_sample(p))
        self.samples_menu = menu

    def save(self) -> bool:
        if self.document.path is None:
            return self.save_as()
        return self._save_to(self.document.path)

    def save_as(self) -> bool:
        suggested = self.document.display_name()
        if not suggested.endswith(".json"):
            suggested = (self.document.scenario.name or "scenario").replace(" ", "-") + ".json"
        name = self.ask_save_path("Save scenario", SCENARIO_FILTER, suggested)
        if not name:
            return False
        return self._save_to(Path(name))

    def _save_to(self, path: Path) -> bool:
        try:
            self.document.save(path)
        except (OSError, ScenarioError) as exc:
            self.show_error("Cannot save scenario", f"Cannot save {path}:\n\n{exc}")
            return False
        self._add_recent(path)
        self._on_message(f"Saved {path}.")
        return True

    # ================================================================== export

    def _require_run(self, what: str) -> Run | None:
        run = self.document.run
        if run is None:
            self.show_error(f"Cannot export {what}", "There is no run yet: press Run all (F5).")
        return run

    def _export_text(
        self, what: str, suffix: str, name_filter: str, make: Callable[[Run], str]
    ) -> bool:
        run = self._require_run(what)
        if run is None:
            return False
        base = self.document.path.stem if self.document.path else "polyform"
        target = self.ask_save_path(f"Export {what}", name_filter, f"{base}{suffix}")
        if not target:
            return False
        return self.write_text_export(Path(target), make(run), what)

    def write_text_export(self, path: Path, text: str, what: str) -> bool:
        """Write ``text`` atomically; a failure is reported and leaves nothing behind."""
        try:
            atomic_write_text(path, text)
        except OSError as exc:
            self.show_error(f"Cannot export {what}", f"Cannot write {path}:\n\n{exc}")
            return False
        QSettings().setValue("lastFolder", str(path.resolve().parent))
        self._on_message(f"Exported {what} to {path}.")
        return True

    def export_report(self) -> bool:
        from polyform_gui.core.report import report_json

        return self._export_text("report", "-report.json", "JSON (*.json)", report_json)

    def export_followers(self) -> bool:
        from polyform_gui.core.report import followers_csv

        return self._export_text("followers", "-followers.csv", "CSV (*.csv)", followers_csv)

    def export_trajectory(self) -> bool:
        from polyform_gui.core.report import trajectory_csv

        return self._export_text("trajectory", "-trajectory.csv", "CSV (*.csv)", trajectory_csv)

    def export_png(self) -> bool:
        return self._export_picture("PNG", ".png", "PNG image (*.png)")

    def export_svg(self) -> bool:
        return self._export_picture("SVG", ".svg", "SVG drawing (*.svg)")

    def _export_picture(self, kind: str, suffix: str, name_filter: str) -> bool:
        base = self.document.path.stem if self.document.path else "arena"
        target = self.ask_save_path(f"Export arena {kind}", name_filter, base + suffix)
        if not target:
            return False
        return self.write_arena_picture(Path(target))

    def write_arena_picture(self, path: Path) -> bool:
        """Render the arena to ``path`` (.png or .svg) via a temporary name, then rename."""
        try:
            write_picture(
                self.arena.plot_item,
                path,
                title=f"Polyform arena: {self.document.display_name()}",
                width=max(1200, self.arena.width() * 2),
            )
        except ValueError as exc:
            self.show_error("Cannot export arena", str(exc))
            return False
        except OSError as exc:
            self.show_error("Cannot export arena", f"Cannot write {path}:\n\n{exc}")
            return False
        self._on_message(f"Exported the arena to {path}.")
        return True

    # ================================================================== editing

    def delete_selected(self) -> bool:
        return self.editor.delete_selected()

    def _on_add_mode_toggled(self, on: bool) -> None:
        self.editor.set_add_mode(on)
        if on:
            self._on_message("Click the arena where the new follower should stand.")

    def _on_add_mode_changed(self, on: bool) -> None:
        blocker = QtCore.QSignalBlocker(self.act_add)
        self.act_add.setChecked(on)
        del blocker

    def _on_selection_changed(self, index: object) -> None:
        self.act_delete.setEnabled(isinstance(index, int) and index > 0)

    def _on_randomise_requested(self) -> None:
        self.scenario_dock.show()
        self.scenario_dock.raise_()
        self.scenario_panel.focus_randomise()

    # ================================================================== running

    def run_all(self, *, play: bool = True) -> bool:
        """Simulate the scenario in the background, then show (and play) the Execute phase."""
        return self._start_run("execute", play=play)

    def _start_run(self, phase: str, *, play: bool = False) -> bool:
        from polyform_gui.core.simulation import simulate_steps

        scenario = self.document.scenario
        self._pending_phase = phase
        self._pending_play = play
        return self._start_task("run", scenario, lambda: simulate_steps(scenario))

    def compare_methods(self, *, play: bool = False) -> bool:
        """Run every assignment method on this scenario; show them side by side."""
        from polyform_gui.core.simulation import compare_methods

        scenario = self.document.scenario
        self._pending_phase = "execute"
        self._pending_play = play
        return self._start_task("compare", scenario, lambda: compare_methods(scenario))

    def _start_task(self, kind: str, scenario: sc.Scenario, factory: Callable[[], Any]) -> bool:
        if self.task.running:
            self._on_message("A simulation is already running (Esc cancels it).")
            return False
        try:
            formation_goals(scenario)
        except FormationError as exc:
            self.show_error("Cannot run", str(exc))
            return False
        self._task_kind = kind
        self._task_scenario = scenario
        self.task.start(factory)
        return True

    def cancel(self) -> None:
        if self.task.running:
            self.task.cancel()

    def _cancel_task(self) -> None:
        if self.task.running:
            self.task.wait()

    def _on_task_running(self, running: bool) -> None:
        self.act_cancel.setEnabled(running)
        self.progress.setVisible(running)
        self.cancel_button.setVisible(running)
        self.act_run_all.setEnabled(not running)
        self.act_compare.setEnabled(not running)
        if running:
            self.progress.setValue(0)
            self.progress.setFormat("starting…")

    def _on_task_progress(self, phase: str, fraction: float) -> None:
        if np.isfinite(fraction):
            self.progress.setValue(int(round(1000 * min(max(fraction, 0.0), 1.0))))
        self.progress.setFormat(f"{phase} %p%")

    def _on_task_finished(self, result: object) -> None:
        scenario = self._task_scenario
        self._task_scenario = None
        if scenario != self.document.scenario:
            self._on_message("The scenario changed during the run; its result was dropped.")
            self._pending_phase = None
            return
        if self._task_kind == "compare":
            runs = dict(result)  # type: ignore[call-overload]
            self._comparison = runs
            self.metrics_panel.set_comparison(runs)
            run = runs.get(scenario.method) or next(iter(runs.values()))
            self.metrics_dock.show()
            self.metrics_dock.raise_()
        else:
            run = result
        self.document.set_run(run)
        if self._task_kind == "compare":
            self.metrics_panel.tabs.setCurrentIndex(self.metrics_panel.tabs.count() - 1)
        phase = self._pending_phase or "execute"
        self._pending_phase = None
        self.show_phase(phase, play=self._pending_play)
        self._on_message(self._run_summary(run))
        self.runFinished.emit(run)

    def _on_task_failed(self, message: str) -> None:
        self._pending_phase = None
        self._task_scenario = None
        self.show_error("Simulation failed", message)
        self._on_message(f"Simulation failed: {message}")
        self.runFailed.emit(message)

    def _on_task_cancelled(self) -> None:
        self._pending_phase = None
        self._task_scenario = None
        self._on_message("Simulation cancelled.")

    @staticmethod
    def _run_summary(run: Any) -> str:
        m = run.metrics
        verdict = "formation reached" if m.success else f"failed: {m.failure}"
        return (
            f"{run.method}: {verdict} in {m.completion_time:.2f} s, "
            f"total path {m.total_path_length:.0f} cm, {m.waits} waits, "
            f"{m.collisions} collisions."
        )

    # ================================================================== phases

    @property
    def phase(self) -> str | None:
        """The phase on show, or None while editing (no run)."""
        return self._phase

    def show_phase(self, phase: str, *, play: bool = False) -> None:
        """Show ``phase``'s layers of the current run, simulating first if there is none.

        ``play`` starts the phase's animation (the sweep for Scan, the motion for Execute).
        """
        if phase not in PHASES:
            raise ValueError(f"unknown phase {phase!r}; one of {', '.join(PHASES)}")
        run = self.document.run
        if run is None:
            self._check_phase(None)
            if self.task.running:
                self._pending_phase = phase
                self._pending_play = play
            else:
                self._start_run(phase, play=play)
            return
        if self._phase == "scan" and phase != "scan" and self.playback_panel.is_playing():
            # A sweep still playing would pull the view back to Scan at its next beam.
            self.playback_panel.pause()
        self._phase = phase
        self._check_phase(phase)
        if phase in ("scan", "execute"):
            blocker = QtCore.QSignalBlocker(self.playback_panel)
            self.playback_panel.set_mode("sweep" if phase == "scan" else "execute")
            del blocker
            self.playback_dock.show()
        self._apply_phase()
        if play and phase in ("scan", "execute"):
            self.playback_panel.play()

    def _check_phase(self, phase: str | None) -> None:
        for name, action in self.phase_actions.items():
            blocker = QtCore.QSignalBlocker(action)
            action.setChecked(name == phase)
            del blocker

    def _apply_phase(self) -> None:
        run = self.document.run
        phase = self._phase if run is not None else None
        scenario = self.document.scenario
        self.beams_layer.setVisible(phase == "scan")
        self.estimates_layer.setVisible(phase == "localise")
        self.paths_layer.setVisible(phase in ("assign", "plan", "execute"))
        for item in (
            self.paths_layer.paths,
            self.paths_layer.circles,
            self.paths_layer.tangents,
            self.paths_layer.raster,
        ):
            item.setVisible(phase in ("plan", "execute"))
        self.trails_layer.setVisible(phase == "execute" and self.act_trails.isChecked())
        if run is None:
            self.robots_layer.set_poses(scenario.poses())
            self._show_preview_goals()
            return
        self.goals_layer.set_goals(
            run.goals, scenario.robot.radius, preview=phase in ("scan", "localise")
        )
        if phase == "assign":
            self.paths_layer.set_candidate_lines(
                self._candidate or tuple(int(g) for g in run.assignment.goal_of)
            )
            self.permutations_dock.show()
            self.permutations_dock.raise_()
        else:
            self.paths_layer.set_candidate_lines(None)
        if phase == "localise":
            self.matrices_dock.show()
            self.matrices_dock.raise_()
        if phase == "scan":
            self.beams_layer.show_sweep(*self.playback_panel.sweep_state())
        if phase == "execute":
            t = self.playback_panel.time()
            self.trails_layer.set_time(t)
            self.robots_layer.set_poses(run.pose_at(t))
        else:
            self.robots_layer.set_poses(run.trajectory[0])

    def show_time(self, t: float) -> None:
        """Show the run at time ``t`` (the Execute phase's playback position)."""
        self.playback_panel.seek(t)

    def show_sweep(self, robot: int | None, beams: int) -> None:
        """Reveal the first ``beams`` beams of ``robot``'s sweep (None = every robot)."""
        self.playback_panel.set_sweep(robot, beams)

    def _on_time_changed(self, t: float) -> None:
        run = self.document.run
        if run is None:
            return
        self.trails_layer.set_time(t)
        if self._phase == "execute":
            self.robots_layer.set_poses(run.pose_at(t))

    def _on_sweep_changed(self, robot: object, beams: int) -> None:
        if self.document.run is None:
            return
        if self._phase != "scan":
            self._phase = "scan"
            self._check_phase("scan")
            self._apply_phase()
        self.beams_layer.show_sweep(robot if isinstance(robot, int) else None, int(beams))

    def _on_playback_mode_changed(self, mode: str) -> None:
        if self.document.run is not None:
            self.show_phase("scan" if mode == "sweep" else "execute")

    def _on_candidate_changed(self, perm: object) -> None:
        self._candidate = tuple(perm) if perm is not None else None  # type: ignore[arg-type]
        if self._phase == "assign":
            self._apply_phase()

    def _on_raster_toggled(self, on: bool) -> None:
        self.paths_layer.set_raster(on)

    def _on_trails_toggled(self, on: bool) -> None:
        self._apply_phase()

    # ================================================================== document → views

    def _show_preview_goals(self) -> None:
        scenario = self.document.scenario
        try:
            goals = formation_goals(scenario)
        except FormationError:
            goals = None
        self.goals_layer.set_goals(goals, scenario.robot.radius, preview=True)

    def _on_scenario_changed(self, scenario: sc.Scenario) -> None:
        self.arena.set_arena(scenario.arena.width, scenario.arena.height)
        self.robots_layer.set_radius(scenario.robot.radius)
        if self.document.run is None:
            self.robots_layer.set_poses(scenario.poses())
            self._show_preview_goals()

    def _on_run_changed(self, run: Run | None) -> None:
        self._candidate = None
        if run is None:
            self._phase = None
            self._check_phase(None)
            if self._comparison is not None:
                self._comparison = None
                self.metrics_panel.set_comparison(None)
        for view in (
            self.beams_layer,
            self.estimates_layer,
            self.paths_layer,
            self.trails_layer,
            self.permutation_panel,
            self.playback_panel,
            self.metrics_panel,
            self.matrices_panel,
        ):
            view.set_run(run)
        self.paths_layer.set_raster(self.act_raster.isChecked())
        self._apply_phase()

    def _on_path_changed(self, path: object) -> None:
        self._update_title()

    def _on_modified_changed(self, modified: bool) -> None:
        self._update_title()

    def _update_title(self) -> None:
        self.setWindowTitle(f"{self.document.display_name()}[*] — Polyform")
        self.setWindowModified(self.document.modified)

    def _on_cursor_moved(self, x: float, y: float) -> None:
        self.cursor_label.setText(f"x {x:7.1f}   y {y:7.1f} cm")

    def _on_cursor_left(self) -> None:
        self.cursor_label.setText("")

    def _on_message(self, text: str) -> None:
        self.statusBar().showMessage(text, 8000)

    # ================================================================== help

    def about(self) -> None:
        QtWidgets.QMessageBox.about(
            self,
            "About Polyform",
            f"<h3>Polyform {__version__}</h3><p>A leader–follower static polygon formation "
            "simulator: RP LIDAR localisation, Heap-permutation assignment (least power, "
            "minimum time), visible-tangent paths and supervised execution.</p>"
            "<p>It reproduces <i>Static polygon formation in leader-follower robotic system "
            "by utilizing RP LIDAR sensor in unknown environment</i>, whose authors built "
            "their simulator in Visual Basic 2010; see the README for where each of its "
            "equations lives.</p>",
        )

    def shortcut_rows(self) -> list[tuple[str, str]]:
        """(action, keys) for every action that has a shortcut."""
        actions = [
            self.act_new,
            self.act_open,
            self.act_save,
            self.act_save_as,
            self.act_quit,
            self.act_undo,
            self.act_redo,
            self.act_add,
            self.act_delete,
            *self.phase_actions.values(),
            self.act_run_all,
            self.act_compare,
            self.act_cancel,
            self.act_zoom,
            self.act_shortcuts,
        ]
        rows = []
        for action in actions:
            keys = ", ".join(
                k.toString(QtGui.QKeySequence.SequenceFormat.NativeText) for k in action.shortcuts()
            )
            if keys:
                rows.append((action.text().replace("&", "").rstrip("…"), keys))
        rows += [
            ("Move a robot", "drag it"),
            ("Turn a robot", "Shift + drag it"),
            ("Add a follower", "Ctrl + click empty space"),
            ("Pan / zoom", "drag empty space / wheel"),
        ]
        return rows

    def show_shortcuts(self) -> None:
        rows = "".join(f"<tr><td>{a}</td><td><b>{k}</b></td></tr>" for a, k in self.shortcut_rows())
        QtWidgets.QMessageBox.information(
            self, "Keyboard shortcuts", f"<table cellspacing='6'>{rows}</table>"
        )

    # ================================================================== Qt events

    def closeEvent(self, ev: QtGui.QCloseEvent) -> None:  # noqa: N802 - Qt's name
        if not self.confirm_discard():
            ev.ignore()
            return
        self._cancel_task()
        if self.experiments_window is not None:
            self.experiments_window.shutdown()
        self._save_settings()
        ev.accept()

    def dragEnterEvent(self, ev: QtGui.QDragEnterEvent) -> None:  # noqa: N802
        if self._dropped_scenario(ev.mimeData()) is not None:
            ev.acceptProposedAction()
        else:
            ev.ignore()

    def dropEvent(self, ev: QtGui.QDropEvent) -> None:  # noqa: N802
        path = self._dropped_scenario(ev.mimeData())
        if path is None:
            ev.ignore()
            return
        ev.acceptProposedAction()
        if Path(path).is_dir():  # a folder is refused with a message; nothing changes
            self.show_error(
                "Cannot open scenario", f"{path} is a folder; drop a scenario file instead."
            )
            return
        self.open_path(path)

    @staticmethod
    def _dropped_scenario(mime: QtCore.QMimeData) -> str | None:
        """The first local scenario file (or folder, to be refused) dropped."""
        for url in mime.urls():
            name = url.toLocalFile() if url.isLocalFile() else ""
            if name and (name.lower().endswith(SCENARIO_SUFFIXES) or Path(name).is_dir()):
                return name
        return None
