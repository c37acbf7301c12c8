"""The main window: menus, the phase bar, docks and the status bar. Wiring only.

State lives in the `Document` (scenario, undo stack, run); the window connects the
document's signals to the arena layers and panels, and its actions to the document and to
the background `Task`. Everything that asks the user something goes through one method
(`show_error`, `ask_unsaved`, `ask_open_path`, `ask_save_path`) so tests can replace it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets
from PySide6.QtCore import Qt, Signal

from polyform_gui import __version__
from polyform_gui.core import scenario as sc

from . import actions
from .arena.obstacles import TOOLS, ObstacleEditor
from .arena.robots import RobotEditor
from .arena.stack import ArenaStack
from .document import Document
from .files import SCENARIO_SUFFIXES, FileCommands
from .panels.inspector import InspectorPanel
from .panels.layers import LayersPanel
from .panels.matrices import MatricesPanel
from .panels.metrics import MetricsPanel
from .panels.permutations import PermutationPanel
from .panels.playback import PlaybackPanel
from .panels.scenario import ScenarioPanel
from .panels.timeline import TimelinePanel
from .phases import PhaseCommands
from .runner import Runner, run_summary
from .scans import ScanCommands
from .view_state import PHASES, ViewState

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

GROW_ARENA_KEY = "randomise/growArena"  # Edit > Randomise remembers its "grow the arena"


class MainWindow(FileCommands, ScanCommands, PhaseCommands, QtWidgets.QMainWindow):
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
        self.layout_note = ""  # why the saved layout was not restored, if it was not
        self.fit_to_screen()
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
        self.obstacles_layer = self.stack.obstacles
        self.obstacle_editor = ObstacleEditor(
            self.arena, self.obstacles_layer, self.editor, self.robots_layer, self.document, self
        )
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
        # The side docks run the window's full height; the playback and the timeline sit
        # under the arena only. (Set before any dock is added: set after tabifying, the
        # layout is rebuilt and leaves stray tab bars drawn over the arena.)
        self.setCorner(Qt.Corner.BottomLeftCorner, left)
        self.setCorner(Qt.Corner.BottomRightCorner, right)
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
        self.timeline_panel = TimelinePanel(self.view)
        self.timeline_dock = self._dock("Timeline", "timelineDock", self.timeline_panel, bottom)
        self.layers_panel = LayersPanel(self.stack)
        self.layers_dock = self._dock("Layers", "layersDock", self.layers_panel, left)
        self.inspector_panel = InspectorPanel(self.document, self.view)
        self.inspector_dock = self._dock("Inspector", "inspectorDock", self.inspector_panel, right)
        self.tabifyDockWidget(self.metrics_dock, self.inspector_dock)
        self.metrics_dock.raise_()
        self.tabifyDockWidget(self.scenario_dock, self.layers_dock)
        self.scenario_dock.raise_()
        self.tabifyDockWidget(self.permutations_dock, self.matrices_dock)
        self.permutations_dock.raise_()
        self.resizeDocks(
            [self.scenario_dock, self.permutations_dock], [410, 420], Qt.Orientation.Horizontal
        )
        self.resizeDocks(
            [self.permutations_dock, self.metrics_dock], [560, 300], Qt.Orientation.Vertical
        )
        self.splitDockWidget(self.playback_dock, self.timeline_dock, Qt.Orientation.Vertical)
        self.resizeDocks(
            [self.playback_dock, self.timeline_dock], [66, 262], Qt.Orientation.Vertical
        )
        self.docks = (
            self.scenario_dock,
            self.layers_dock,
            self.inspector_dock,
            self.timeline_dock,
            self.permutations_dock,
            self.metrics_dock,
            self.matrices_dock,
            self.playback_dock,
        )
        for dock in self.docks:
            dock.dockLocationChanged.connect(self._schedule_stray_check)
            dock.topLevelChanged.connect(self._schedule_stray_check)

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
                action = QtGui.QAction(actions.PHASE_TITLES[phase], self)
                action.setShortcut(QtGui.QKeySequence(f"Ctrl+{k}"))
                action.setToolTip(actions.PHASE_TIPS[phase])
                action.setStatusTip(actions.PHASE_TIPS[phase])
                action.setCheckable(True)
                # Showing a phase only shows it: Space (or Run all) plays it.
                action.triggered.connect(lambda _=False, p=phase: self.show_phase(p))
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
        self.tool_actions = {tool: getattr(self, f"act_tool_{tool}") for tool in TOOLS}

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
        draw = self.addToolBar("Draw")
        draw.setObjectName("drawToolBar")
        draw.setToolButtonStyle(Qt.ToolButtonStyle.ToolButtonTextOnly)
        titles = {"circle": "Circle", "polygon": "Polygon", "segment": "Segment"}
        for tool, title in (*titles.items(), ("points", "Formation points")):
            if tool == "points":
                draw.addSeparator()
            action = self.tool_actions[tool]
            action.setIconText(title)  # the button's word; the menu keeps the full text
            draw.addAction(action)
        self.draw_toolbar = draw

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
        self._build_replay_label()
        status.addPermanentWidget(self.progress)
        status.addPermanentWidget(self.cancel_button)
        status.addPermanentWidget(self.cursor_label)

    def _connect(self) -> None:
        doc = self.document
        doc.scenarioChanged.connect(self._on_scenario_changed)
        doc.pathChanged.connect(self._on_path_changed)
        doc.modifiedChanged.connect(self._on_modified_changed)
        doc.runChanged.connect(self._on_run_changed)
        doc.replaced.connect(self._on_document_replaced)
        self.arena.cursorMoved.connect(self._on_cursor_moved)
        self.arena.cursorLeft.connect(self._on_cursor_left)
        self.editor.message.connect(self._on_message)
        self.editor.addModeChanged.connect(self._on_add_mode_changed)
        self.editor.selectionChanged.connect(self._on_selection_changed)
        self.obstacle_editor.message.connect(self._on_message)
        self.obstacle_editor.selectionChanged.connect(self._on_selection_changed)
        self.obstacle_editor.toolChanged.connect(self._on_tool_changed)
        self.scenario_panel.message.connect(self._on_message)
        self.inspector_panel.message.connect(self._on_message)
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
        view.selectionChanged.connect(self.stack.set_selection)
        view.phaseChanged.connect(self._on_phase_changed)
        self.layers_panel.layerChanged.connect(self._on_layer_changed)
        view.timeChanged.connect(self.stack.set_time)
        view.timeChanged.connect(self._on_view_time)
        view.sweepChanged.connect(self._on_sweep_changed)
        view.candidateChanged.connect(self._on_candidate_changed)
        view.comparisonChanged.connect(self.metrics_panel.set_comparison)
        self._on_selection_changed(None)

    # ================================================================== experiments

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

    # ================================================================== editing

    def delete_selected(self) -> bool:
        """Delete the selected obstacle, or else the selected follower."""
        if self.obstacle_editor.selected is not None:
            return self.obstacle_editor.delete_selected()
        return self.editor.delete_selected()

    def _on_add_mode_toggled(self, on: bool) -> None:
        self.editor.set_add_mode(on)
        if on:
            self.obstacle_editor.set_tool(None)
            self._on_message("Click the arena where the new follower should stand.")

    def set_tool(self, tool: str | None) -> None:
        """Turn a drawing tool on (circle, polygon, segment, points) or every tool off."""
        self.obstacle_editor.set_tool(tool)

    def _on_tool_toggled(self, tool: str, on: bool) -> None:
        if on:
            self.set_tool(tool)
        elif self.obstacle_editor.tool == tool:
            self.set_tool(None)

    def _on_circle_tool(self, on: bool) -> None:
        self._on_tool_toggled("circle", on)

    def _on_polygon_tool(self, on: bool) -> None:
        self._on_tool_toggled("polygon", on)

    def _on_segment_tool(self, on: bool) -> None:
        self._on_tool_toggled("segment", on)

    def _on_points_tool(self, on: bool) -> None:
        self._on_tool_toggled("points", on)

    def _on_tool_changed(self, tool: object) -> None:
        for name, action in self.tool_actions.items():
            blocker = QtCore.QSignalBlocker(action)
            action.setChecked(name == tool)
            del blocker

    def _on_add_mode_changed(self, on: bool) -> None:
        blocker = QtCore.QSignalBlocker(self.act_add)
        self.act_add.setChecked(on)
        del blocker

    def _on_selection_changed(self, index: object) -> None:
        robot = self.editor.selected
        # The leader selected: Delete stays on, to say why the leader cannot go.
        self.act_delete.setEnabled(self.obstacle_editor.selected is not None or robot is not None)

    def ask_randomise(self) -> tuple[int, float, int] | tuple[int, float, int, bool] | None:
        """Followers, spread, seed and whether to grow the arena to fit, for a random
        layout, or None if cancelled (tests replace this; a 3-tuple does not grow)."""
        from .panels.scenario import RandomiseDialog

        s = self.document.scenario
        settings = QtCore.QSettings()
        dialog = RandomiseDialog(
            self.scenario_panel.randomise_settings(),
            self,
            arena=(s.arena.width, s.arena.height),
            robot_radius=s.robot.radius,
            grow=settings.value(GROW_ARENA_KEY, True, type=bool),
        )
        ok = dialog.exec() == QtWidgets.QDialog.DialogCode.Accepted
        values = (*dialog.values(), dialog.grow.isChecked())
        if ok:
            settings.setValue(GROW_ARENA_KEY, values[3])
        dialog.deleteLater()
        return values if ok else None

    def _on_randomise_requested(self) -> bool:
        values = self.ask_randomise()
        if values is None:
            return False
        n, spread, seed = values[:3]
        grow = bool(values[3]) if len(values) > 3 else False
        arena = self.document.scenario.arena
        done = self.scenario_panel.randomise(n, spread, seed, grow=grow)
        if done:
            s = self.document.scenario
            used = self.scenario_panel.randomise_settings()[1]
            text = f"Randomised: {n} followers in {used:.1f} cm, seed {seed}"
            if s.arena != arena:
                text += f"; the arena grown to {s.arena.width:.0f} x {s.arena.height:.0f} cm"
                self.zoom_to_arena()
            self._on_message(text + ".")
        return done

    # ================================================================== running

    def run_all(self, *, play: bool = True) -> bool:
        """Simulate the scenario in the background, then show (and play) the Execute phase."""
        return self.runner.run("execute", play=play)

    def compare_methods(self, *, play: bool = False) -> bool:
        """Run every assignment method on this scenario; show them side by side."""
        return self.runner.compare(play=play)

    def cancel(self) -> None:
        """Run ▸ Cancel (Esc): stop the simulation running in the background."""
        self.runner.cancel()

    def _cancel_task(self) -> None:
        self.runner.wait()

    def _on_task_running(self, running: bool) -> None:
        self.act_cancel.setEnabled(running)
        self.progress.setVisible(running)
        self.cancel_button.setVisible(running)
        self.act_run_all.setEnabled(not running)
        self.act_compare.setEnabled(not running)
        self.act_open_scans.setEnabled(not running)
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
        if kind == "replay":
            self._on_replay_finished(result)
            return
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
        self._on_message(run_summary(run))
        self.runFinished.emit(run)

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
            self.timeline_panel,
            self.metrics_panel,
            self.matrices_panel,
        ):
            view.set_run(run)
        self._apply_phase()

    def _on_document_replaced(self, scenario: object) -> None:
        """A file, a sample or a trial opened: frame what it holds, name it."""
        self.fit_to_robots()  # kept framed as the window is laid out (ArenaView.fit)
        self._update_title()

    def _on_path_changed(self, path: object) -> None:
        self._update_title()

    def _on_modified_changed(self, modified: bool) -> None:
        self._update_title()

    def _update_title(self) -> None:
        self.setWindowTitle(f"{self.document.display_name()}[*] — Polyform")
        self.setWindowModified(self.document.modified)

    def _on_cursor_moved(self, x: float, y: float) -> None:
        self.cursor_label.setText(f"x {x:7.1f}   y {y:7.1f} cm")
        self.stack.set_hover(x, y)

    def _on_cursor_left(self) -> None:
        self.cursor_label.setText("")
        self.stack.set_hover(None, None)

    def _on_message(self, text: str) -> None:
        self.statusBar().showMessage(text, 8000)

    # ================================================================== help

    def about(self) -> None:
        """Help ▸ About: the version and the paper the app implements."""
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
        return actions.shortcut_rows(self.menuBar())

    def show_shortcuts(self) -> None:
        """Help ▸ Keyboard shortcuts: every action with its keys."""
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

    def showEvent(self, ev: QtGui.QShowEvent) -> None:  # noqa: N802 - Qt's name
        """Once shown: look for Qt's stray tab bar and say why a saved layout was not restored."""
        super().showEvent(ev)
        self._schedule_stray_check()
        if self.layout_note:
            note, self.layout_note = self.layout_note, ""
            QtCore.QTimer.singleShot(0, lambda: self._on_message(note))

    def closeEvent(self, ev: QtGui.QCloseEvent) -> None:  # noqa: N802 - Qt's name
        """Stop an animation export first; ask about unsaved changes; stop the background
        work and the Experiments window, save the settings and close."""
        if self.export_dialog is not None:
            # Quit during an animation export: stop the export, then close (the frames
            # are drawn in this window's event loop, which must not go away under them).
            self.quit_after_export = True
            self.export_dialog.cancel()
            ev.ignore()
            return
        if not self.confirm_discard():
            ev.ignore()
            return
        self._cancel_task()
        if self.experiments_window is not None:
            self.experiments_window.shutdown()
        self._save_settings()
        ev.accept()

    def dragEnterEvent(self, ev: QtGui.QDragEnterEvent) -> None:  # noqa: N802
        """Accept a scenario file dragged over the window."""
        if self._dropped_scenario(ev.mimeData()) is not None:
            ev.acceptProposedAction()
        else:
            ev.ignore()

    def dropEvent(self, ev: QtGui.QDropEvent) -> None:  # noqa: N802
        """Open the scenario file dropped on the window."""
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
