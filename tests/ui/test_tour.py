"""The defects found touring the window as a new user would, one test each."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
from PySide6 import QtCore, QtGui, QtWidgets
from PySide6.QtCore import Qt

from polyform_gui.core import scenario as sc
from polyform_gui.core.simulation import simulate


@pytest.fixture
def ran(window, qtbot):
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        assert window.run_all(play=False)
    return window


def test_a_click_on_a_robot_in_execute_selects_it(ran, arena_mouse) -> None:
    window, run = ran, ran.document.run
    window.show_phase("execute")
    t = 0.5 * float(run.times[-1])
    window.show_time(t)
    x, y = run.pose_at(t)[3, :2]  # F3 where it is now, its belief ring drawn over it
    assert window.stack.layer_shown("belief")
    arena_mouse.click(float(x), float(y))
    assert window.editor.selected == 3
    assert window.view.selection == 3
    assert window.inspector_panel.title.text() == "Follower F3"


def test_ctrl_5_shows_execute_without_playing(ran) -> None:
    window = ran
    action = window.phase_actions["execute"]
    assert action.shortcut().toString() == "Ctrl+5"
    action.trigger()
    assert window.view.phase == "execute"
    assert not window.playback_panel.is_playing()
    window.phase_actions["scan"].trigger()
    assert window.view.phase == "scan" and not window.playback_panel.is_playing()


def test_cancelling_a_gif_export_encodes_nothing(ran, tmp_path, monkeypatch) -> None:
    """Cancel returns at once: the frames captured are dropped, not encoded (Pillow used
    to quantise them all on the GUI thread, 16 s for a long run)."""
    from PIL import Image

    saved: list[object] = []
    monkeypatch.setattr(Image.Image, "save", lambda self, *a, **k: saved.append(a))
    window = ran
    from polyform_gui.ui import export

    original = export.animate_run

    def cancel_at_three(*args, progress=None, **kwargs):
        def hook(done, total):
            if done == 3:
                window.export_dialog.cancel()
            return progress(done, total)

        return original(*args, progress=hook, **kwargs)

    monkeypatch.setattr(export, "animate_run", cancel_at_three)
    out = tmp_path / "run.gif"
    assert not window.write_animation(out, fps=10, size=(96, 96))
    assert saved == []  # no GIF was encoded
    assert list(tmp_path.iterdir()) == [tmp_path / "settings"] or not out.exists()
    assert "cancelled" in window.statusBar().currentMessage()
    assert window.export_dialog is None


@pytest.mark.parametrize("dialog_shown", [False, True])
def test_ctrl_q_during_an_export_stops_it_and_quits(
    ran, tmp_path, monkeypatch, qtbot, dialog_shown
) -> None:
    """Ctrl+Q is heard while the progress dialog is open (it is window-modal, so the
    window's own shortcut is not) and before it appears: the export stops, nothing is
    written, and the window closes."""
    window = ran
    from polyform_gui.ui import export

    original = export.animate_run
    sizes: list[tuple[int, int]] = []

    def quit_at_two(*args, progress=None, **kwargs):
        def hook(done, total):
            if done == 2:
                dialog = window.export_dialog
                title = dialog.fontMetrics().horizontalAdvance(dialog.windowTitle())
                sizes.append((dialog.minimumWidth(), title))
                target = dialog if dialog_shown else window
                if not dialog_shown:  # as before the dialog appears (it waits 300 ms)
                    dialog.hide()
                target.show()
                target.activateWindow()  # keys go to the active window, as on a desktop
                qtbot.waitUntil(lambda: QtWidgets.QApplication.activeWindow() is target)
                qtbot.keyClick(target, Qt.Key.Key_Q, Qt.KeyboardModifier.ControlModifier)
            return progress(done, total)

        return original(*args, progress=hook, **kwargs)

    monkeypatch.setattr(export, "animate_run", quit_at_two)
    assert not window.write_animation(tmp_path / "run.mp4", fps=10, size=(96, 96))
    assert not (tmp_path / "run.mp4").exists()
    qtbot.waitUntil(lambda: not window.isVisible(), timeout=3000)
    # the dialog is wide enough for its title (it was cut off)
    assert sizes and sizes[0][0] >= sizes[0][1] + 150


@pytest.fixture
def unseen(window, qtbot):
    """A run in which the leader localised no follower (its LIDAR reaches 16 cm)."""
    doc = window.document
    s = doc.scenario
    doc.apply(dataclasses.replace(s, lidar=dataclasses.replace(s.lidar, max_range=16.0)), "x")
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        assert window.run_all(play=False)
    return window


def test_a_run_that_failed_before_assignment_says_so(unseen) -> None:
    window, run = unseen, unseen.document.run
    assert run.metrics.localised == 0 and len(run.times) == 1
    perms = window.permutation_panel
    assert "failed before the assignment" in perms.answer_label.text()
    assert perms.count() == 0 and perms.model.rowCount() == 0  # no 120 candidates at 0.00
    # the outcome names every follower, wrapped in its row, not cut off
    metrics = window.metrics_panel
    text = metrics.summary_text("outcome")
    assert text.startswith("failed: F1 was not localised;") and "F5 was not localised" in text
    metrics.resize(360, 500)
    metrics.tabs.setCurrentIndex(0)
    QtWidgets.QApplication.processEvents()
    table = metrics.summary
    width = table.columnWidth(0)
    needed = table.fontMetrics().boundingRect(
        QtCore.QRect(0, 0, width - 8, 10_000), int(Qt.TextFlag.TextWordWrap), text
    )
    assert table.rowHeight(0) >= needed.height()
    assert table.wordWrap()
    # the timeline's axis reads seconds, with no SI scale for a run of one tick
    axis = window.timeline_panel.plots[window.timeline_panel.shown_tracks()[-1]].getAxis("bottom")
    assert axis.labelString().count("(s)") == 1 and "x0." not in axis.labelString()
    assert axis.autoSIPrefix is False


def test_opening_a_sample_frames_it_resets_the_timeline_and_names_the_window(ran) -> None:
    from polyform_gui.samples import sample_scenarios

    window = ran
    panel = window.timeline_panel
    window.show_time(float(window.document.run.times[-1]))
    window.arena.view_box.setRange(xRange=(0, 30), yRange=(0, 30), padding=0)  # zoomed in
    title, path = next((t, p) for t, p in sample_scenarios() if p.name == "obstacles.json")
    assert window.open_sample(path)
    scenario = window.document.scenario
    assert scenario.obstacles
    # every robot and every obstacle in view
    (x0, x1), (y0, y1) = window.arena.view_box.viewRange()
    from polyform_gui.core.obstacles import bounds

    for r in scenario.robots:
        assert x0 <= r.x <= x1 and y0 <= r.y <= y1
    for o in scenario.obstacles:
        bx0, by0, bx1, by1 = bounds(o)
        assert x0 <= bx0 and bx1 <= x1 and y0 <= by0 and by1 <= y1
    # the timeline back at its start, the window named after the sample
    assert panel.cursor_time() == 0.0
    assert panel.plots[panel.shown_tracks()[0]].getViewBox().viewRange()[0][1] <= 1.1
    assert window.windowTitle() == f"{title}[*] — Polyform"


def _type(qtbot, spin, text: str) -> None:
    spin.setFocus()
    spin.selectAll()
    qtbot.keyClicks(spin, text)
    qtbot.keyClick(spin, Qt.Key.Key_Return)


@pytest.mark.parametrize(
    ("path", "typed", "want"),
    [
        ("lidar.step_deg", "0", "Step (lidar.step_deg) = 0.00 ° is out of range: it must be "
         "0.10 to 45.00 °"),
        ("lidar.min_range", "5000", "Min range (lidar.min_range) = 5000.0 cm is out of range: "
         "it must be 0.0 to 1000.0 cm"),
    ],
)  # fmt: skip
def test_out_of_range_values_are_refused_not_clamped(window, qtbot, path, typed, want) -> None:
    panel = window.scenario_panel
    before = window.document.scenario
    spin = panel._spins[path][0]
    shown = spin.text()
    _type(qtbot, spin, typed)
    assert window.document.scenario == before  # nothing was set, not even a clamped value
    assert panel.error.text() == want
    assert window.statusBar().currentMessage() == f"Refused: {want}"
    assert spin.text() == shown  # the field shows the scenario's value again
    # a value in range is taken as typed
    _type(qtbot, spin, "2")
    from polyform_gui.ui.panels.scenario import get_field

    assert get_field(window.document.scenario, path) == pytest.approx(2.0)
    assert panel.error.text() == ""


def test_layers_headers_and_cells_are_not_cut(window) -> None:
    from polyform_gui.ui.panels.layers import COL_COLOUR, COL_OPACITY

    window.layers_dock.show()
    window.layers_dock.raise_()
    window.resizeDocks([window.layers_dock], [300], Qt.Orientation.Horizontal)
    QtWidgets.QApplication.processEvents()
    table = window.layers_panel.table
    bold = QtGui.QFont(table.horizontalHeader().font())
    bold.setBold(True)
    fm = QtGui.QFontMetrics(bold)
    for col in (COL_OPACITY, COL_COLOUR):
        title = table.horizontalHeaderItem(col).text()
        assert table.columnWidth(col) >= fm.horizontalAdvance(title) + 12, title
    robots = next(r for r in range(table.rowCount()) if table.item(r, COL_COLOUR) is not None)
    cell = table.item(robots, COL_COLOUR).text()
    assert table.columnWidth(COL_COLOUR) >= table.fontMetrics().horizontalAdvance(cell) + 12


def test_empty_plots_say_so_and_empty_comparisons_keep_no_ticks(window, qtbot) -> None:
    from polyform_gui.core import experiments as ex
    from polyform_gui.ui.experiments.plots import LivePlots

    plots = LivePlots()
    qtbot.addWidget(plots)
    plots.reset(ex.make_experiment(ex.PRESETS["fig10a"], trials=1, seed=1), "t")
    assert plots.notes and all(
        n.isVisible() and n.toPlainText() == "no data yet" for n in plots.notes
    )
    # the metrics panel's Compare charts: after a comparison, an empty one shows no old
    # method names and no numbers of the old scale
    metrics = window.metrics_panel
    s = window.document.scenario
    runs = {m: simulate(dataclasses.replace(s, method=m)) for m in ("least-power", "greedy")}
    metrics.set_comparison(runs)
    assert not any(n.isVisible() for n in metrics.notes)
    metrics.set_comparison(None)
    for plot in (metrics.time_plot, metrics.path_plot):
        bottom, left = plot.getAxis("bottom"), plot.getAxis("left")
        assert all(not level for level in bottom._tickLevels)
        assert all(not level for level in left._tickLevels)
    assert all(n.isVisible() for n in metrics.notes)


def test_an_animation_frame_keeps_its_stamp_off_the_axes_and_ends_at_the_end(tmp_path) -> None:
    from polyform_gui.ui.export import (
        draw_frame,
        frame_time,
        offscreen_stack,
        plot_area,
        render_image,
        stamp,
    )

    scenario = sc.default_scenario()
    run = simulate(scenario)
    stack = offscreen_stack(scenario, run, (320, 240))
    frames = 40
    draw_frame(stack, "execute", frames - 1, frames, 10.0)
    assert stack.trails.time() == pytest.approx(float(run.times[-1]))  # the run's end
    assert frame_time(run, 0, frames) == pytest.approx(float(run.times[0]))
    image = render_image(stack.view, 1.0)
    before = QtGui.QImage(image)
    stamp(image, "t = 11.35 s", plot_area(stack.view))
    a = np.frombuffer(before.constBits(), np.uint8).reshape(image.height(), -1)
    b = np.frombuffer(image.constBits(), np.uint8).reshape(image.height(), -1)
    changed = np.argwhere(a != b)
    area = plot_area(stack.view)
    ys, xs = changed[:, 0], changed[:, 1] // 4
    assert len(changed)
    assert xs.min() >= area.left() and xs.max() <= area.right()
    assert ys.min() >= area.top() and ys.max() <= area.bottom()


def test_no_white_box_over_the_arena_corner(ran, tmp_path) -> None:
    """An empty selection label painted a white box over the border's bottom-left."""
    from polyform_gui.ui.export import render_image

    window = ran
    window.show_phase("localise")
    window.editor.select(None)
    window.arena.reset_zoom()
    QtWidgets.QApplication.processEvents()
    image = render_image(window.arena, 1.0).convertToFormat(QtGui.QImage.Format.Format_RGB888)
    corner = window.arena.data_to_widget(0.0, 0.0)
    # along the border, just above and right of the corner: the wall's grey, not white
    for dx, dy in ((0, -6), (0, -10), (6, 0), (10, 0)):
        c = image.pixelColor(corner.x() + dx, corner.y() + dy)
        assert c.lightness() < 200, (dx, dy, c.name())


def test_status_messages_give_coordinates_to_one_decimal(window) -> None:
    o = sc.CircleObstacle(123.456789, 234.56789, 12.345678)
    window.obstacle_editor._document.add_obstacle(o)
    editor = window.obstacle_editor
    from polyform_gui.core.obstacles import describe
    from polyform_gui.ui.document import one_decimal

    text = one_decimal(describe(o))
    assert text == "circle at (123.5, 234.6) r 12.3"
    messages: list[str] = []
    editor.message.connect(messages.append)
    editor.select(0)
    editor.message.emit(f"Obstacle 1: {one_decimal(describe(o))}.")
    assert not any(re.search(r"\d\.\d\d", m) for m in messages)
    assert math.isfinite(o.r) and Path  # (names used)
