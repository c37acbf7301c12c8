"""The main window: docks, menus, settings, phases, and a real run through the worker."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from PySide6.QtCore import Qt

from polyform_gui.ui.main_window import PHASES, MainWindow


def menu_texts(window: MainWindow, title: str) -> list[str]:
    for action in window.menuBar().actions():
        if action.text().replace("&", "") == title:
            return [a.text().replace("&", "") for a in action.menu().actions() if a.text()]
    raise AssertionError(f"no menu {title}")


def test_menus_have_the_expected_entries(window: MainWindow) -> None:
    assert menu_texts(window, "File")[:7] == [
        "New",
        "Open…",
        "Open Recent",
        "Open Sample",
        "Open scans…",
        "Save",
        "Save As…",
    ]
    assert {"Undo", "Redo", "Add follower", "Delete selected", "Randomise…"} <= set(
        t.split(" ")[0] if t.startswith(("Undo", "Redo")) else t for t in menu_texts(window, "Edit")
    )
    assert menu_texts(window, "Run") == [
        "Scan",
        "Localise",
        "Assign",
        "Plan",
        "Execute",
        "Run all",
        "Compare methods",
        "Cancel",
        "Experiments…",
    ]
    view = menu_texts(window, "View")
    for dock in ("Scenario", "Permutations", "Metrics", "Matrices", "Playback"):
        assert dock in view
    assert {"Raster points", "Trails", "Reset layout"} <= set(view)


def test_standard_shortcuts(window: MainWindow) -> None:
    keys = {a: k for a, k in window.shortcut_rows()}
    assert keys["New"] == "Ctrl+N" and keys["Open"] == "Ctrl+O" and keys["Save"] == "Ctrl+S"
    assert keys["Save As"] == "Ctrl+Shift+S" and "Ctrl+Shift+Z" in keys["Redo"]
    assert keys["Undo"] == "Ctrl+Z" and keys["Delete selected"] == "Del"
    assert keys["Run all"] == "F5" and keys["Cancel"] == "Esc"


def test_docks_close_and_reset_layout_restores_them(window: MainWindow) -> None:
    assert window.dockWidgetArea(window.scenario_dock) == Qt.DockWidgetArea.LeftDockWidgetArea
    assert window.dockWidgetArea(window.playback_dock) == Qt.DockWidgetArea.BottomDockWidgetArea
    assert window.dockWidgetArea(window.metrics_dock) == Qt.DockWidgetArea.RightDockWidgetArea
    window.metrics_dock.toggleViewAction().trigger()
    assert not window.metrics_dock.isVisible()
    window.removeDockWidget(window.scenario_dock)
    window.act_reset_layout.trigger()
    assert all(d.isVisible() for d in window.docks)
    assert window.dockWidgetArea(window.scenario_dock) == Qt.DockWidgetArea.LeftDockWidgetArea


def test_title_shows_the_modified_flag(window: MainWindow) -> None:
    assert window.windowTitle() == "Untitled[*] — Polyform"
    assert not window.isWindowModified()
    doc = window.document
    doc.apply(dataclasses.replace(doc.scenario, seed=99), "Set seed")
    assert window.isWindowModified()
    doc.undo_stack.undo()
    assert not window.isWindowModified()


def test_preview_goals_follow_the_scenario(window: MainWindow) -> None:
    from polyform_gui.core.formation import formation_goals

    doc = window.document
    assert window.goals_layer.goals == pytest.approx(formation_goals(doc.scenario))
    doc.apply(
        dataclasses.replace(
            doc.scenario, formation=dataclasses.replace(doc.scenario.formation, rotation_deg=30.0)
        ),
        "Rotate",
    )
    assert window.goals_layer.goals == pytest.approx(formation_goals(doc.scenario))


# ---------------------------------------------------------------------- running


@pytest.fixture
def ran(window: MainWindow, qtbot: object) -> MainWindow:
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        assert window.run_all(play=False)
    return window


def test_run_all_finishes_and_playback_ends_on_the_goals(ran: MainWindow) -> None:
    window = ran
    run = window.document.run
    assert run is not None and run.scenario == window.document.scenario
    assert window.phase == "execute"
    assert window.phase_actions["execute"].isChecked()
    assert not window.progress.isVisible() and not window.act_cancel.isEnabled()
    assert window.robots_layer.poses == pytest.approx(run.trajectory[0])
    window.playback_panel.seek_end()
    poses = window.robots_layer.poses
    assert poses == pytest.approx(run.trajectory[-1])
    goal_of = [f.goal_index for f in run.followers]
    gap = np.hypot(*(poses[1:, :2] - run.goals[goal_of]).T)
    tolerance = window.document.scenario.motion.goal_tolerance
    assert run.metrics.success
    assert gap.max() <= tolerance + 1e-9
    assert "formation reached" in window.statusBar().currentMessage()


def test_playing_reaches_the_end(ran: MainWindow, qtbot: object) -> None:
    window = ran
    panel = window.playback_panel
    panel.set_speed(max(8.0, panel.speed()))
    panel.play()
    qtbot.waitUntil(lambda: panel.time() >= panel.end_time(), timeout=20_000)
    assert window.robots_layer.poses == pytest.approx(window.document.run.trajectory[-1])


def test_each_phase_shows_its_layers(ran: MainWindow) -> None:
    window = ran
    # the selected robot's marks and the obstacles, in every phase
    always = {"robots", "goals", "selection", "obstacles"}
    expected = {
        "scan": always | {"sweep"},
        "localise": always | {"estimates"},
        "assign": always | {"candidates"},
        "plan": always | {"paths"},
        "execute": always | {"paths", "trails", "belief"},
    }
    stack = window.stack
    for phase in PHASES:
        window.phase_actions[phase].trigger()
        assert window.phase == phase
        shown = {name for name in stack.entries if stack.layer_shown(name)}
        assert shown == expected[phase], phase
        # Every item of a layer follows it (a hidden layer draws nothing).
        for name, entry in stack.entries.items():
            assert {item.isVisible() for item in entry.parts()} <= {name in shown}, name
        window.playback_panel.pause()
    window.show_phase("assign")
    assert window.paths_layer.candidate_perm() == tuple(window.document.run.assignment.goal_of)
    assert not window.paths_layer.paths.isVisible()


def test_scan_sweep_follows_the_playback_panel(ran: MainWindow) -> None:
    window = ran
    window.show_phase("scan")
    window.show_sweep(1, 30)
    assert window.beams_layer.state() == (1, 30)


def test_an_edit_makes_the_run_stale(ran: MainWindow) -> None:
    window = ran
    doc = window.document
    doc.apply(dataclasses.replace(doc.scenario, seed=doc.scenario.seed + 1), "Set seed")
    assert doc.run is None and window.phase is None
    assert not any(a.isChecked() for a in window.phase_actions.values())
    assert window.robots_layer.poses == pytest.approx(doc.scenario.poses())


def test_a_phase_without_a_run_simulates_first(window: MainWindow, qtbot: object) -> None:
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        window.show_phase("plan")
    assert window.phase == "plan"
    assert window.stack.layer_shown("paths") and not window.stack.layer_shown("trails")


def test_cancel_stops_the_run(window: MainWindow, qtbot: object) -> None:
    with qtbot.waitSignal(window.task.cancelled, timeout=60_000):
        window.run_all(play=False)
        assert window.progress.isVisible() or not window.task.running
        window.act_cancel.trigger()
    assert window.document.run is None
    assert "cancelled" in window.statusBar().currentMessage()


def test_a_result_for_an_old_scenario_is_dropped(window: MainWindow, qtbot: object) -> None:
    doc = window.document
    with qtbot.waitSignal(window.task.finished, timeout=60_000):
        window.run_all(play=False)
        doc.apply(dataclasses.replace(doc.scenario, seed=doc.scenario.seed + 5), "Set seed")
    assert doc.run is None
    assert "dropped" in window.statusBar().currentMessage()


def test_an_impossible_formation_is_reported(window: MainWindow) -> None:
    doc = window.document
    spec = dataclasses.replace(doc.scenario.formation, radius=5.0)
    doc.apply(dataclasses.replace(doc.scenario, formation=spec), "Tiny")
    assert not window.run_all()
    assert "formation" in window.errors[0][1]


def test_compare_methods_fills_the_comparison(window: MainWindow, qtbot: object) -> None:
    with qtbot.waitSignal(window.runFinished, timeout=120_000):
        assert window.compare_methods()
    from polyform_gui.core.simulation import METHODS

    assert set(window.view.comparison) == set(METHODS)
    assert window.document.run.method == window.document.scenario.method
    # The table shows each method's own run of the same scenario, computed here anew.
    from polyform_gui.core.simulation import simulate

    panel = window.metrics_panel
    for method in METHODS:
        fresh = simulate(window.document.scenario, method)
        shown = panel.comparison_text(method, "completion time (s)")
        assert shown == f"{fresh.metrics.completion_time:.2f}"
        assert panel.comparison_text(method, "total path (cm)") == (
            f"{fresh.metrics.total_path_length:.1f}"
        )


def test_open_sample_is_an_untitled_copy(window: MainWindow) -> None:
    from polyform_gui.core import scenario as sc
    from polyform_gui.samples import sample_scenarios

    win = window
    titles = [a.text() for a in win.samples_menu.actions()]
    assert titles == [t for t, _ in sample_scenarios()] and len(titles) >= 4
    title, path = next((t, p) for t, p in sample_scenarios() if p.name == "occlusion.json")
    win.samples_menu.actions()[titles.index(title)].trigger()
    assert win.document.scenario == sc.load(path)
    assert win.document.path is None  # Save must not overwrite the bundled file


def test_experiments_window_opens_a_trial_in_the_arena(window: MainWindow) -> None:
    from polyform_gui.core import experiments as ex

    window.act_experiments.trigger()
    exp_win = window.experiments_window
    assert exp_win is not None and exp_win.isVisible()
    config = (("robots", 4), ("spread", 150.0), ("method", "greedy"))
    scenario, _ = ex.trial_scenario(window.document.scenario, config, 3, 1)
    exp_win.openScenario.emit(scenario)
    assert window.document.scenario == scenario and window.document.path is None
    window.act_experiments.trigger()
    assert window.experiments_window is exp_win  # one window, reused
    exp_win.shutdown()
    exp_win.close()


def test_every_control_has_a_tooltip(window: MainWindow) -> None:
    from PySide6 import QtWidgets

    kinds = (
        QtWidgets.QAbstractButton,
        QtWidgets.QAbstractSpinBox,
        QtWidgets.QComboBox,
        QtWidgets.QLineEdit,
        QtWidgets.QSlider,
    )
    missing = []
    for kind in kinds:
        for widget in window.findChildren(kind):
            parent = widget.parentWidget()
            if widget.objectName().startswith("qt_") or not widget.isVisibleTo(window):
                continue  # Qt's own parts (dock buttons, a spin box's line edit)
            if isinstance(parent, QtWidgets.QAbstractSpinBox | QtWidgets.QComboBox):
                continue
            if not widget.toolTip():
                missing.append(f"{type(widget).__name__} in {type(parent).__name__}")
    assert missing == []


def test_leaving_a_playing_sweep_stays_left(ran: MainWindow, qtbot: object) -> None:
    ran.show_phase("scan", play=True)
    assert ran.playback_panel.is_playing()
    ran.show_phase("localise")
    qtbot.wait(300)  # the sweep's timer would have revealed more beams by now
    assert ran.view.phase == "localise"
    assert ran.stack.layer_shown("estimates") and not ran.stack.layer_shown("sweep")
