"""Defects a new user met, each pinned: the wheel over the form, menus, messages, dialogs."""

from __future__ import annotations

import re

import pytest
from PySide6 import QtCore, QtGui, QtWidgets


def _wheel(widget: QtWidgets.QWidget, notches: int) -> None:
    pos = QtCore.QPointF(widget.width() / 2, widget.height() / 2)
    glob = QtCore.QPointF(widget.mapToGlobal(pos.toPoint()))
    for _ in range(abs(notches)):
        ev = QtGui.QWheelEvent(
            pos,
            glob,
            QtCore.QPoint(0, 0),
            QtCore.QPoint(0, -120 if notches > 0 else 120),
            QtCore.Qt.MouseButton.NoButton,
            QtCore.Qt.KeyboardModifier.NoModifier,
            QtCore.Qt.ScrollPhase.NoScrollPhase,
            False,
        )
        QtWidgets.QApplication.sendEvent(widget, ev)


def test_the_wheel_scrolls_the_scenario_form_instead_of_editing_it(window, qtbot) -> None:
    panel = window.scenario_panel
    window.scenario_dock.resize(380, 300)
    window.resizeDocks([window.scenario_dock], [300], QtCore.Qt.Orientation.Vertical)
    qtbot.wait(20)
    bar = panel.scroll.verticalScrollBar()
    assert bar.maximum() > 0  # the form is taller than the dock
    spin = panel.findChild(QtWidgets.QDoubleSpinBox, "robot.radius")
    panel.scroll.ensureWidgetVisible(spin)
    before_value, before_bar = spin.value(), bar.value()
    doc = window.document
    scenario = doc.scenario
    _wheel(spin, 12)
    assert spin.value() == before_value
    assert doc.scenario is scenario and doc.undo_stack.count() == 0
    assert bar.value() != before_bar  # the form scrolled instead
    # Once the field has focus (a click, Tab) the wheel edits it, as a user expects.
    spin.setFocus()
    qtbot.waitUntil(spin.hasFocus)
    _wheel(spin, -2)
    assert spin.value() == pytest.approx(before_value + 2 * spin.singleStep())
    assert doc.scenario.robot.radius == pytest.approx(spin.value())


def test_edit_randomise_opens_a_dialog_and_randomises(window) -> None:
    asked = []

    def ask():
        asked.append(True)
        return 9, 150.0, 4

    window.ask_randomise = ask
    window.act_randomise.trigger()
    assert asked
    assert window.document.scenario.n_followers == 9
    window.document.undo_stack.undo()
    assert window.document.scenario.n_followers == 5
    window.ask_randomise = lambda: None  # cancelled: nothing changes
    window.act_randomise.trigger()
    assert window.document.undo_stack.count() == 1


def test_the_randomise_dialog_is_a_real_dialog(window, qtbot) -> None:
    seen = []

    def accept() -> None:
        dialog = QtWidgets.QApplication.activeModalWidget()
        seen.append(type(dialog).__name__)
        dialog.n.setValue(6)
        dialog.accept()

    QtCore.QTimer.singleShot(50, accept)
    assert window.ask_randomise()[0] == 6
    assert seen == ["RandomiseDialog"]


def test_menus_have_one_mnemonic_per_letter(window) -> None:
    for top in window.menuBar().actions():
        letters = []
        for action in top.menu().actions():
            m = re.search(r"&(\w)", action.text())
            if m:
                letters.append(m.group(1).lower())
        assert len(letters) == len(set(letters)), (top.text(), letters)


def test_phase_tooltips_differ_and_the_phase_bar_stays(window) -> None:
    tips = [a.toolTip() for a in window.phase_actions.values()]
    assert len({t.split(":")[0] for t in tips}) == len(tips)
    menu = window.createPopupMenu()
    assert window.phase_toolbar.toggleViewAction() not in menu.actions()
    assert not window.phase_toolbar.toggleViewAction().isEnabled()


def test_shortcuts_list_every_shortcut_of_the_menus(window) -> None:
    rows = dict(window.shortcut_rows())
    assert rows["Experiments"] == "Ctrl+E"
    listed = set(rows.values())
    for action in window.findChildren(QtGui.QAction):
        keys = ", ".join(
            k.toString(QtGui.QKeySequence.SequenceFormat.NativeText) for k in action.shortcuts()
        )
        if keys and action.isVisible() and action.associatedObjects():
            assert keys in listed, action.text()


def test_a_refused_drag_is_marked_and_said_plainly(window, arena_mouse) -> None:
    doc = window.document
    f1, leader = doc.scenario.followers[0], doc.scenario.leader
    marked = []
    layer = window.robots_layer
    original = layer.set_conflict

    def spy(index):
        marked.append(index)
        original(index)

    layer.set_conflict = spy
    arena_mouse.drag((f1.x, f1.y), (leader.x + 3.0, leader.y))
    assert 1 in marked and layer.conflict is None  # marked during the drag, cleared after
    message = window.statusBar().currentMessage()
    assert "F1" in message and "L" in message and "overlaps" in message
    assert "followers[" not in message and "got" not in message
    assert not re.search(r"\d+\.\d{2,}", message)  # no 275.1456453949388


def test_randomise_grows_the_arena_to_hold_a_hundred_followers_and_their_polygon(
    window,
) -> None:
    import math

    before = window.document.scenario
    window.ask_randomise = lambda: (100, 150.0, 3, True)
    window.act_randomise.trigger()
    s = window.document.scenario
    assert s.n_followers == 100
    side = min(s.arena.width, s.arena.height)
    # The default polygon of 100 vertices, 2.5 robot diameters apart, by hand:
    radius = 2.5 * 2 * s.robot.radius / (2 * math.sin(math.pi / 100))
    # It fits around the leader, and every robot is inside the arena.
    assert s.leader.x - radius >= 0 and s.leader.x + radius <= s.arena.width
    assert s.leader.y - radius >= 0 and s.leader.y + radius <= s.arena.height
    for p in (s.leader, *s.followers):
        assert s.robot.radius <= p.x <= s.arena.width - s.robot.radius
        assert s.robot.radius <= p.y <= s.arena.height - s.robot.radius
    assert side > 2 * radius
    assert "arena grown to" in window.statusBar().currentMessage()
    assert not window.scenario_panel.error.text()  # nothing refused
    # One undoable step gives back the arena and the robots.
    window.document.undo_stack.undo()
    assert window.document.scenario == before


def test_randomise_without_growing_refuses_a_crowd_the_arena_cannot_hold(window) -> None:
    before = window.document.scenario
    window.ask_randomise = lambda: (100, 300.0, 3, False)
    window.act_randomise.trigger()
    assert window.document.scenario == before
    assert "spread" in window.statusBar().currentMessage()


def test_the_randomise_dialog_says_what_growing_will_use(window, qtbot) -> None:
    from polyform_gui.ui.panels.scenario import RandomiseDialog

    dialog = RandomiseDialog((5, 150.0, 0), window, arena=(500.0, 500.0), grow=True)
    qtbot.addWidget(dialog)
    assert not dialog.hint.text()  # five followers fit as they are
    dialog.n.setValue(100)
    assert "arena" in dialog.hint.text() and "spread" in dialog.hint.text()
    dialog.grow.setChecked(False)
    assert "need about" in dialog.hint.text()
