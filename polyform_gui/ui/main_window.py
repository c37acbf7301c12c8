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
from polyform_gui.core.scenario import ScenarioError, atomic_write_text

from . import actions
from .arena.robots import RobotEditor
from .arena.stack import ArenaStack
from .document import Document
from .export import write_picture
from .panels.matrices import MatricesPanel
from .panels.metrics import MetricsPanel
from .panels.permutations import PermutationPanel
from .panels.playback import PlaybackPanel
from .panels.scenario import ScenarioPanel
from .runner import Runner
from .view_state import ViewState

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
    "scan": "Scan (step 1): every robot's RP LIDAR sweep (eq. 9), animated beam by beam.",
    "localise": "Localise (step 1): the leader's estimate of every follower (eqs. 10–21), "
    "matrices A and B.",
    "assign": "Assign (step 2): goals and Heap's permutations (eqs. 22–25, 37–38).",
    "plan": "Plan (step 3): visible-tangent paths and their rasters (eqs. 26–36).",
    "execute": "Execute (step 4): the supervised motion, played back.",
}
MAX_RECENT = 8
SCENARIO_FILTER = "Polyform scenario (*.json);;All files (*)"


class MainWindow(QtWidgets.QMainWindow):
    """Polyform's main window."""

    runFinished = Signal(object)
    runFailed = Signal(str)

    def __init__(self, document: Document | None = None, *, remember_settings: bool = True) -> None:
        super().__init__()
        self.remember_settings = remember_settings
        self.document = document if document is not None else Document(parent=self)
        self.view = ViewState(self)
        self.runner = Runner(self.document, self)
        self.task = self.runner.task
        self.experiments_window: Any = None
        self.setObjectName("MainWindow")
        self.setAcceptDrops(True)
        self.setDockOptions(
            QtWidgets.QMainWindow.DockOption.AnimatedDocks
            | QtWidgets.QMainWindow.DockOption.AllowTabbedDocks
        )
        self._build_arena()
        self._build_docks()
        self._build_actions()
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
        self.stack = ArenaStack()
        self.arena = self.stack.view
        self.arena.setObjectName("arena")
        self.goals_layer = self.stack.goals
        self.beams_layer = self.stack.beams
        self.estimates_layer = self.stack.estimates
        self.paths_layer = self.stack.paths
        self.trails_layer = self.stack.trails
        self.robots_layer = self.stack.robots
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

    def _build_actions(self) -> None:
        """Every action and menu from the table in actions.py; the window fills the parts
        that depend on it (undo, recent files, samples, phases, docks)."""

        def undo(menu: QtWidgets.QMenu) -> None:
            stack = self.document.undo_stack
            self.act_undo = stack.createUndoAction(self, "&Undo")
            self.act_undo.setShortcuts([QtGui.QKeySequence(QtGui.QKeySequence.StandardKey.Undo)])
            self.act_redo = stack.createRedoAction(self, "&Redo")
            self.act_redo.setShortcuts(
                [QtGui.QKeySequence("Ctrl+Shift+Z"), QtGui.QKeySequence("Ctrl+Y")]
            )
            menu.addActions([self.act_undo, self.act_redo])

        def phases(menu: QtWidgets.QMenu) -> None:
            self.phase_group = QtGui.QActionGroup(self)
            self.phase_actions: dict[str, QtGui.QAction] = {}
            for k, phase in enumerate(PHASES, start=1):
                action = QtGui.QAction(PHASE_TITLES[phase], self)
                action.setShortcut(QtGui.QKeySequence(f"Ctrl+{k}"))
                action.setToolTip(PHASE_TIPS[phase])
                action.setStatusTip(PHASE_TIPS[phase])
                action.setCheckable(True)
                action.triggered.connect(lambda _=False, p=phase: self.show_phase(p, play=True))
                self.phase_group.addAction(action)
                self.phase_actions[phase] = action
            menu.addActions(list(self.phase_actions.values()))

        def recent(menu: QtWidgets.QMenu) -> None:
            self.recent_menu = menu.addMenu("Open &Recent")

        def samples(menu: QtWidgets.QMenu) -> None:
            self._build_samples_menu(menu.addMenu("Open Sa&mple"))

        def docks(menu: QtWidgets.QMenu) -> None:
            menu.addActions([dock.toggleViewAction() for dock in self.docks])

        actions.build(
            self,
            {"undo": undo, "phases": phases, "recent": recent, "samples": samples, "docks": docks},
        )
        self.act_cancel.setEnabled(False)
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
        phases.toggleViewAction().setEnabled(False)  # the phase bar cannot be hidden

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
        self.task.runningChanged.connect(self._on_task_running)
        self.runner.finished.connect(self._on_runner_finished)
        self.runner.failed.connect(self.runFailed)
        self.runner.error.connect(self._on_runner_error)
        self.runner.message.connect(self._on_message)
        # Panels write to the view state; the arena and the other panels listen to it.
        view = self.view
        self.playback_panel.timeChanged.connect(view.set_time)
        self.playback_panel.sweepChanged.connect(view.set_sweep)
        self.playback_panel.modeChanged.connect(self._on_playback_mode_changed)
        self.permutation_panel.candidateChanged.connect(view.set_candidate)
        self.editor.selectionChanged.connect(view.set_selection)
        view.phaseChanged.connect(self._on_phase_changed)
        view.timeChanged.connect(self.stack.set_time)
        view.sweepChanged.connect(self._on_sweep_changed)
        view.candidateChanged.connect(self._on_candidate_changed)
        view.comparisonChanged.connect(self.metrics_panel.set_comparison)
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
        return [str(v) for v in (value or [])][:MAX_RECENT]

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

    def export_pdf(self) -> bool:
        return self._export_picture("PDF", ".pdf", "PDF document (*.pdf)")

    def export_animation(self) -> bool:
        """File ▸ Export ▸ Animation: the execution (or the sweep, from Scan) as MP4/GIF."""
        run = self._require_run("animation")
        if run is None:
            return False
        base = self.document.path.stem if self.document.path else "polyform"
        target = self.ask_save_path(
            "Export animation", "MP4 video (*.mp4);;Animated GIF (*.gif)", base + ".mp4"
        )
        if not target:
            return False
        phase = "scan" if self.view.phase == "scan" else "execute"
        return self.write_animation(Path(target), phase=phase)

    def write_animation(
        self,
        path: Path,
        *,
        phase: str = "execute",
        fps: float = 25.0,
        size: tuple[int, int] = (800, 800),
    ) -> bool:
        """Write the run's animation frame by frame, with a progress dialog and Cancel."""
        from .export import animate_run

        run = self.document.run
        if run is None:
            return False
        dialog = QtWidgets.QProgressDialog("Writing frames…", "Cancel", 0, 100, self)
        dialog.setWindowTitle("Export animation")
        dialog.setWindowModality(Qt.WindowModality.WindowModal)
        dialog.setMinimumDuration(300)

        def progress(done: int, total: int) -> bool:
            dialog.setMaximum(total)
            dialog.setValue(done)
            QtWidgets.QApplication.processEvents()
            return not dialog.wasCanceled()

        try:
            frames = animate_run(
                run.scenario, run, path, phase=phase, fps=fps, size=size, progress=progress
            )
        except (ValueError, OSError) as exc:
            self.show_error("Cannot export animation", f"Cannot write {path}:\n\n{exc}")
            return False
        finally:
            dialog.reset()
            dialog.deleteLater()
        if frames is None:
            self._on_message("Animation export cancelled; nothing was written.")
            return False
        QSettings().setValue("lastFolder", str(path.resolve().parent))
        self._on_message(f"Exported {frames} frames to {path}.")
        return True

    def _export_picture(self, kind: str, suffix: str, name_filter: str) -> bool:
        base = self.document.path.stem if self.document.path else "arena"
        target = self.ask_save_path(f"Export arena {kind}", name_filter, base + suffix)
        if not target:
            return False
        return self.write_arena_picture(Path(target))

    def write_arena_picture(self, path: Path) -> bool:
        """Render the arena as on screen to ``path`` (.png, .svg or .pdf), atomically."""
        try:
            write_picture(self.arena, path, title=f"Polyform arena: {self.document.display_name()}")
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

    def ask_randomise(self) -> tuple[int, float, int] | None:
        """Followers, spread and seed for a random layout, or None (tests replace this)."""
        from .panels.scenario import RandomiseDialog

        dialog = RandomiseDialog(self.scenario_panel.randomise_settings(), self)
        ok = dialog.exec() == QtWidgets.QDialog.DialogCode.Accepted
        values = dialog.values()
        dialog.deleteLater()
        return values if ok else None

    def _on_randomise_requested(self) -> bool:
        values = self.ask_randomise()
        if values is None:
            return False
        done = self.scenario_panel.randomise(*values)
        if done:
            self._on_message(
                f"Randomised: {values[0]} followers in {values[1]:g} cm, seed {values[2]}."
            )
        return done

    # ================================================================== running

    def run_all(self, *, play: bool = True) -> bool:
        """Simulate the scenario in the background, then show (and play) the Execute phase."""
        return self.runner.run("execute", play=play)

    def compare_methods(self, *, play: bool = False) -> bool:
        """Run every assignment method on this scenario; show them side by side."""
        return self.runner.compare(play=play)

    def cancel(self) -> None:
        self.runner.cancel()

    def _cancel_task(self) -> None:
        self.runner.wait()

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

    def _on_runner_error(self, title: str, text: str) -> None:
        self.show_error(title, text)

    def _on_runner_finished(self, kind: str, result: object, phase: str, play: bool) -> None:
        scenario = self.document.scenario
        if kind == "compare":
            runs = dict(result)  # type: ignore[call-overload]
            run = runs.get(scenario.method) or next(iter(runs.values()))
        else:
            runs, run = None, result
        self.document.set_run(run)
        if runs is not None:
            self.view.set_comparison(runs)
            self.metrics_dock.show()
            self.metrics_dock.raise_()
            self.metrics_panel.tabs.setCurrentIndex(self.metrics_panel.tabs.count() - 1)
        self.show_phase(phase, play=play)
        self._on_message(self._run_summary(run))
        self.runFinished.emit(run)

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
        return self.view.phase

    def show_phase(self, phase: str, *, play: bool = False) -> None:
        """Show ``phase``'s layers of the current run, simulating first if there is none.

        ``play`` starts the phase's animation (the sweep for Scan, the motion for Execute).
        """
        if phase not in PHASES:
            raise ValueError(f"unknown phase {phase!r}; one of {', '.join(PHASES)}")
        if self.document.run is None:
            self._check_phase(None)
            self.runner.show_when_done(phase, play=play)
            return
        if self.view.phase == "scan" and phase != "scan" and self.playback_panel.is_playing():
            # A sweep still playing would pull the view back to Scan at its next beam.
            self.playback_panel.pause()
        if phase in ("scan", "execute"):
            blocker = QtCore.QSignalBlocker(self.playback_panel)
            self.playback_panel.set_mode("sweep" if phase == "scan" else "execute")
            del blocker
            self.playback_dock.show()
        self.view.set_phase(phase)
        if play and phase in ("scan", "execute"):
            self.playback_panel.play()

    def _check_phase(self, phase: str | None) -> None:
        for name, action in self.phase_actions.items():
            blocker = QtCore.QSignalBlocker(action)
            action.setChecked(name == phase)
            del blocker

    def _on_phase_changed(self, phase: object) -> None:
        self._check_phase(phase if isinstance(phase, str) else None)
        self._apply_phase()
        if phase == "assign":
            self.permutations_dock.show()
            self.permutations_dock.raise_()
        if phase == "localise":
            self.matrices_dock.show()
            self.matrices_dock.raise_()

    def _apply_phase(self) -> None:
        """Every layer as the view state says (a phase, a candidate, the trails toggle)."""
        view = self.view
        self.stack.trails_on = self.act_trails.isChecked()
        self.stack.show(view.phase, time=view.time, sweep=view.sweep, candidate=view.candidate)

    def show_time(self, t: float) -> None:
        """Show the run at time ``t`` (the Execute phase's playback position)."""
        self.playback_panel.seek(t)

    def show_sweep(self, robot: int | None, beams: int) -> None:
        """Reveal the first ``beams`` beams of ``robot``'s sweep (None = every robot)."""
        self.playback_panel.set_sweep(robot, beams)

    def _on_sweep_changed(self, robot: object, beams: int) -> None:
        if self.document.run is None:
            return
        if self.view.phase != "scan":
            self.view.set_phase("scan")
        self.beams_layer.show_sweep(robot if isinstance(robot, int) else None, int(beams))

    def _on_playback_mode_changed(self, mode: str) -> None:
        if self.document.run is not None:
            self.show_phase("scan" if mode == "sweep" else "execute")

    def _on_candidate_changed(self, perm: object) -> None:
        if self.view.phase == "assign":
            self._apply_phase()

    def toggle_play(self) -> None:
        """Space: play or pause the phase's animation (the sweep, or the execution)."""
        if self.document.run is None:
            return
        if self.view.phase not in ("scan", "execute"):
            self.show_phase("execute")
        if self.playback_panel.is_playing():
            self.playback_panel.pause()
        else:
            self.playback_panel.play()

    def step_forward(self) -> None:
        """Right arrow: one beam (Scan) or one tick (otherwise) on."""
        self._step(1)

    def step_back(self) -> None:
        """Left arrow: one beam or one tick back."""
        self._step(-1)

    def _step(self, k: int) -> None:
        if self.document.run is None:
            return
        if self.view.phase not in ("scan", "execute"):
            self.show_phase("execute")
        self.playback_panel.step(k)

    def zoom_to_arena(self) -> None:
        self.arena.reset_zoom()

    def fit_to_robots(self) -> None:
        """Zoom to the robots and the goals (a crowded scene fills a fifth of the arena)."""
        poses = self.robots_layer.poses
        points = [poses[:, :2]] if len(poses) else []
        if len(self.goals_layer.goals):
            points.append(self.goals_layer.goals)
        if points:
            self.arena.fit(np.concatenate(points), margin=3.0 * self.robots_layer.radius)

    def _on_raster_toggled(self, on: bool) -> None:
        self.paths_layer.set_raster(on)

    def _on_trails_toggled(self, on: bool) -> None:
        self._apply_phase()

    # ================================================================== document → views

    def _on_scenario_changed(self, scenario: sc.Scenario) -> None:
        self.stack.set_scenario(scenario)

    def _on_run_changed(self, run: Run | None) -> None:
        blockers = [QtCore.QSignalBlocker(self.view)]
        self.view.reset(run)
        if run is None:
            self.view.set_comparison(None)
        del blockers
        self._check_phase(self.view.phase)
        self.metrics_panel.set_comparison(self.view.comparison)
        self.stack.set_run(run, raster=self.act_raster.isChecked())
        for view in (
            self.permutation_panel,
            self.playback_panel,
            self.metrics_panel,
            self.matrices_panel,
        ):
            view.set_run(run)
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
        """(action, keys) for every action that has a shortcut, in menu order."""
        rows: list[tuple[str, str]] = []
        seen: set[int] = set()

        def walk(actions: list[QtGui.QAction]) -> None:
            for action in actions:
                if action.menu() is not None:
                    walk(action.menu().actions())
                    continue
                if id(action) in seen:
                    continue
                seen.add(id(action))
                keys = ", ".join(
                    k.toString(QtGui.QKeySequence.SequenceFormat.NativeText)
                    for k in action.shortcuts()
                )
                if keys:
                    rows.append((action.text().replace("&", "").rstrip("…"), keys))

        walk(self.menuBar().actions())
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

    def createPopupMenu(self) -> QtWidgets.QMenu:  # noqa: N802 - Qt's name
        """The docks' and toolbars' menu, without the phase bar: hidden, only Reset layout
        brought it back."""
        menu = super().createPopupMenu()
        if menu is not None:
            menu.removeAction(self.phase_toolbar.toggleViewAction())
        return menu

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
        self.open_path(path)

    @staticmethod
    def _dropped_scenario(mime: QtCore.QMimeData) -> str | None:
        for url in mime.urls():
            if url.isLocalFile() and url.toLocalFile().lower().endswith(".json"):
                return url.toLocalFile()
        return None
