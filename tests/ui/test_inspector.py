"""The robot inspector: pose edits through the undo stack, how each robot was localised,
its returns highlighted and its estimate error drawn magnified."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PySide6 import QtCore, QtGui, QtWidgets

from polyform_gui.core import scenario as sc
from polyform_gui.samples import resource_path
from polyform_gui.ui.arena.selection import magnify_factor


def _run(window, qtbot, scenario=None):
    if scenario is not None:
        window.document.new(scenario)
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        assert window.run_all(play=False)
    return window.document.run


def _type(spin: QtWidgets.QDoubleSpinBox, value: float) -> None:
    """As a user does: select the field's text, type a number, press Enter."""
    spin.setFocus()
    spin.selectAll()
    spin.lineEdit().setText(f"{value:.1f}")
    QtWidgets.QApplication.sendEvent(
        spin,
        QtGui.QKeyEvent(
            QtCore.QEvent.Type.KeyPress, QtCore.Qt.Key.Key_Return, QtCore.Qt.KeyboardModifier(0)
        ),
    )


def test_the_inspector_is_a_dock_with_a_view_menu_entry(window) -> None:
    assert window.inspector_dock.widget() is window.inspector_panel
    assert window.inspector_dock.toggleViewAction() in window.findChildren(QtGui.QAction)
    view_menu = next(
        m for m in window.menuBar().findChildren(QtWidgets.QMenu) if m.title() == "&View"
    )
    assert window.inspector_dock.toggleViewAction() in view_menu.actions()
    assert "selection" in window.stack.entries  # its arena layer is in the layer list


def test_editing_x_moves_the_robot_and_undo_restores_it(window, qtbot) -> None:
    doc, panel = window.document, window.inspector_panel
    window.editor.select(3)  # as a click on F3 does
    assert window.view.selection == 3 and panel.robot == 3
    before = doc.scenario
    f3 = before.robots[3]
    assert panel.spins["x"].value() == pytest.approx(f3.x, abs=0.05)
    target = round(f3.x + 7.0, 1)
    _type(panel.spins["x"], target)
    moved = doc.scenario.robots[3]
    assert (moved.x, moved.y, moved.theta) == (pytest.approx(target), f3.y, f3.theta)
    assert window.robots_layer.poses[3][0] == pytest.approx(target)  # the arena follows
    assert doc.undo_stack.count() == 1 and doc.undo_stack.text(0) == "Move F3"
    window.activateWindow()
    window.arena.setFocus()
    qtbot.keyClick(window.arena, QtCore.Qt.Key.Key_Z, QtCore.Qt.KeyboardModifier.ControlModifier)
    assert doc.scenario == before
    assert panel.spins["x"].value() == pytest.approx(f3.x, abs=0.05)
    # θ in degrees, through the same stack.
    _type(panel.spins["theta"], 90.0)
    assert doc.scenario.robots[3].theta == pytest.approx(math.pi / 2)
    assert doc.undo_stack.text(doc.undo_stack.index() - 1) == "Turn F3"


def test_a_refused_value_changes_nothing_and_names_the_field(window, qtbot) -> None:
    doc, panel = window.document, window.inspector_panel
    before = doc.scenario
    messages = []
    panel.message.connect(messages.append)
    # Outside the arena.
    window.editor.select(2)
    _type(panel.spins["x"], before.arena.width + 50.0)
    assert doc.scenario == before and doc.undo_stack.count() == 0
    assert len(messages) == 1 and "\n" not in messages[0]
    assert messages[0].startswith("F2 x = 550: move refused")
    assert panel.error.text() == messages[0]
    assert panel.spins["x"].value() == pytest.approx(before.robots[2].x, abs=0.05)
    # Onto another robot: the last follower to the first one's height (checked by hand
    # to overlap it), refused the same way.
    n = before.n_followers
    first, last = before.robots[1], before.robots[n]
    target_y = round(first.y + 5.0, 1)
    assert math.hypot(last.x - first.x, target_y - first.y) < 2 * before.robot.radius
    window.editor.select(n)
    _type(panel.spins["y"], target_y)
    assert doc.scenario == before and doc.undo_stack.count() == 0
    assert messages[-1].startswith(f"F{n} y = {target_y:g}: move refused") and "F1" in messages[-1]
    assert panel.spins["y"].value() == pytest.approx(last.y, abs=0.05)


def test_how_localised_matches_the_run_for_relay_and_direct(window, qtbot) -> None:
    s = sc.load(resource_path("scenarios/occlusion.json"))
    run = _run(window, qtbot, s)
    estimates = run.localization.estimates
    relayed = [j for j, e in enumerate(estimates, 1) if e is not None and e.how == "relay"]
    direct = [j for j, e in enumerate(estimates, 1) if e is not None and e.how == "direct"]
    assert relayed and direct  # the sample hides one follower behind another
    panel = window.inspector_panel
    for j in relayed:
        window.editor.select(j)
        assert panel.fact("how") == f"relayed through F{estimates[j - 1].via}"
    window.editor.select(direct[0])
    assert panel.fact("how") == "direct"
    # Its errors at the start and the end, from the run's own records, by hand.
    fr = next(f for f in run.followers if f.robot == direct[0])
    d0 = math.hypot(fr.estimated_pose[0] - fr.true_pose[0], fr.estimated_pose[1] - fr.true_pose[1])
    assert panel.fact("start").startswith(f"{d0:.2f} cm")
    if fr.final_estimate is not None:
        d1 = math.hypot(
            fr.final_estimate[0] - fr.final_pose[0], fr.final_estimate[1] - fr.final_pose[1]
        )
        assert panel.fact("end").startswith(f"{d1:.2f} cm")
    assert panel.fact("state") == fr.state and panel.fact("replans") == str(fr.replans)
    window.editor.select(0)
    assert panel.fact("how") == "its own pose"


def test_the_magnified_error_arrow_ends_at_true_plus_k_error(window, qtbot) -> None:
    run = _run(window, qtbot)
    j = 3
    window.editor.select(j)
    window.show_phase("localise")
    layer = window.stack.selection
    e = run.localization.estimates[j - 1]
    true = run.trajectory[0][j, :2]
    err = math.hypot(e.x - true[0], e.y - true[1])
    r = run.scenario.robot.radius
    k = layer.factor
    assert k is not None and k >= 1
    # k is 1, 2 or 5 times a power of ten, and draws the error 1.5-6 radii long.
    mantissa = k / 10 ** math.floor(math.log10(k) + 1e-9)
    assert min(abs(mantissa - m) for m in (1, 2, 5)) < 1e-9
    assert 3 * r / math.sqrt(5) <= k * err <= 3 * r * math.sqrt(5) or k == 1
    expected = (true[0] + k * (e.x - true[0]), true[1] + k * (e.y - true[1]))
    assert tuple(layer.tip) == pytest.approx(expected)
    x, y = layer.arrow.getData()
    assert (x[0], y[0]) == pytest.approx(tuple(true)) and (x[1], y[1]) == pytest.approx(expected)
    assert layer.label.toPlainText() == f"error ×{k:g}"
    assert window.inspector_panel.fact("arrow").startswith(f"×{k:g} ")
    # During the execution: the leader's estimate at that tick.
    window.show_phase("execute")
    t = float(run.times[len(run.times) // 3])
    window.show_time(t)
    tick = int(np.searchsorted(run.times, t, side="right")) - 1
    true_t, est_t = run.trajectory[tick][j, :2], run.estimates[tick][j, :2]
    k_t = layer.factor
    assert tuple(layer.tip) == pytest.approx(tuple(true_t + k_t * (est_t - true_t)))


def test_magnify_factor_by_hand() -> None:
    assert magnify_factor(1.5, 10.0) == 20.0  # raw 20
    assert magnify_factor(0.1, 10.0) == 200.0  # raw 300: 200 is nearer than 500 on a log scale
    assert magnify_factor(0.04, 10.0) == 1000.0  # raw 750: nearer 1000 than 500
    assert magnify_factor(45.0, 10.0) == 1.0  # larger than 3 radii: drawn as it is
    assert magnify_factor(0.0, 10.0) == 1.0


def test_the_selected_robots_returns_are_highlighted_in_scan(window, qtbot) -> None:
    run = _run(window, qtbot)
    j = 2
    window.editor.select(j)
    beams = len(run.scans[j].ranges)
    window.show_phase("scan")
    window.show_sweep(None, beams // 2)
    scan = run.scans[j]
    x, y, th = scan.pose[:3]
    rng = np.asarray(scan.ranges[: beams // 2])
    ang = np.asarray(scan.angles[: beams // 2]) + th
    ok = np.isfinite(rng)
    expected = np.column_stack([x + rng[ok] * np.cos(ang[ok]), y + rng[ok] * np.sin(ang[ok])])
    got = window.stack.selection.returns_xy()
    assert len(got) == ok.sum() > 0
    np.testing.assert_allclose(got, expected)
    assert window.stack.layer_shown("selection")
    # Another robot's sweep alone: none of the selected robot's returns.
    window.show_sweep(1, beams)
    assert len(window.stack.selection.returns_xy()) == 0


def test_the_wi_fi_rows_show_the_link_of_the_run(window, qtbot) -> None:
    import dataclasses

    base = window.document.scenario
    _run(window, qtbot)
    panel = window.inspector_panel
    window.editor.select(2)
    assert panel.fact("scans") == "ideal link: all, at once"
    lossy = dataclasses.replace(base, comms=sc.CommsSpec(0.1, 0.3))
    run = _run(window, qtbot, lossy)
    link = run.comms
    assert link is not None and link.scans_lost[2] > 0 and link.commands_lost[2] > 0
    window.editor.select(2)
    scans = panel.fact("scans")
    assert scans.startswith(
        f"{link.scans_used[2]} used, {link.scans_lost[2]} lost of {link.scans_sent[2]}, "
    )
    assert f"newest taken at {link.last_scan[2]:.2f} s" in scans
    # 0.1 s is 2 ticks of 0.05 s
    assert panel.fact("commands") == (
        f"{link.commands_lost[2]} lost of {link.commands_sent[2]}, each 0.10 s late"
    )
    window.editor.select(0)
    assert panel.fact("scans") == "its own (no link)"
