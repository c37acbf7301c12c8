"""Editing the scenario with the mouse on the real arena and through the scenario panel."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PySide6 import QtCore
from PySide6.QtCore import Qt

from polyform_gui.core.scenario import Pose


def data_at(window: object, x: float, y: float) -> tuple[float, float]:
    """The arena point the mouse really lands on for (x, y) (after pixel rounding)."""
    view = window.arena
    pixel = view.data_to_widget(x, y)
    p = view.view_box.mapSceneToView(view.mapToScene(pixel))
    return p.x(), p.y()


def test_drag_moves_a_robot_and_undo_restores_it(window: object, arena_mouse: object) -> None:
    doc = window.document
    before = doc.scenario
    f2 = before.followers[1]
    sx, sy = data_at(window, f2.x, f2.y)
    ex, ey = data_at(window, 400.0, 420.0)
    arena_mouse.drag((f2.x, f2.y), (400.0, 420.0))
    moved = doc.scenario.followers[1]
    assert moved.x == pytest.approx(ex + (f2.x - sx), abs=1e-3)
    assert moved.y == pytest.approx(ey + (f2.y - sy), abs=1e-3)
    assert moved.theta == f2.theta
    assert doc.scenario.followers[0] == before.followers[0]
    assert doc.undo_stack.count() == 1 and doc.undo_stack.undoText() == "Move F2"
    assert window.robots_layer.poses[2][:2] == pytest.approx((moved.x, moved.y))
    doc.undo_stack.undo()
    assert doc.scenario == before
    assert window.robots_layer.poses[2][:2] == pytest.approx((f2.x, f2.y))


def test_shift_drag_turns_a_robot(window: object, arena_mouse: object) -> None:
    doc = window.document
    before = doc.scenario
    f3 = before.followers[2]
    ex, ey = data_at(window, f3.x + 40.0, f3.y + 40.0)
    arena_mouse.drag(
        (f3.x, f3.y), (f3.x + 40.0, f3.y + 40.0), modifiers=Qt.KeyboardModifier.ShiftModifier
    )
    turned = doc.scenario.followers[2]
    assert (turned.x, turned.y) == (f3.x, f3.y)
    assert turned.theta == pytest.approx(math.atan2(ey - f3.y, ex - f3.x), abs=1e-9)
    assert turned.theta == pytest.approx(math.pi / 4, abs=0.05)
    assert doc.undo_stack.undoText() == "Turn F3"
    doc.undo_stack.undo()
    assert doc.scenario == before


def test_ctrl_click_adds_a_follower_facing_the_leader(window: object, arena_mouse: object) -> None:
    doc = window.document
    before = doc.scenario
    x, y = data_at(window, 80.0, 420.0)
    arena_mouse.click(80.0, 420.0, modifiers=Qt.KeyboardModifier.ControlModifier)
    assert doc.scenario.n_followers == before.n_followers + 1
    added = doc.scenario.followers[-1]
    leader = before.leader
    assert (added.x, added.y) == pytest.approx((x, y), abs=1e-3)
    assert added.theta == pytest.approx(math.atan2(leader.y - y, leader.x - x))
    assert window.editor.selected == doc.scenario.n_followers
    assert len(window.robots_layer.poses) == before.n_followers + 2
    doc.undo_stack.undo()
    assert doc.scenario == before
    assert len(window.robots_layer.poses) == before.n_followers + 1
    assert window.editor.selected is None


def test_add_mode_adds_once_then_ends(window: object, arena_mouse: object) -> None:
    doc = window.document
    n = doc.scenario.n_followers
    window.act_add.trigger()
    assert window.editor.add_mode
    arena_mouse.click(420.0, 80.0)
    assert doc.scenario.n_followers == n + 1
    assert not window.editor.add_mode and not window.act_add.isChecked()
    arena_mouse.click(80.0, 80.0)  # a plain click on empty space only deselects
    assert doc.scenario.n_followers == n + 1
    assert window.editor.selected is None


def test_select_and_delete_a_follower(window: object, arena_mouse: object, qtbot: object) -> None:
    doc = window.document
    before = doc.scenario
    f1 = before.followers[0]
    arena_mouse.click(f1.x, f1.y)
    assert window.editor.selected == 1
    assert window.act_delete.isEnabled()
    window.activateWindow()
    window.arena.setFocus()
    qtbot.keyClick(window.arena, Qt.Key.Key_Delete)
    assert doc.scenario.followers == before.followers[1:]
    assert window.editor.selected is None
    doc.undo_stack.undo()
    assert doc.scenario == before


def test_the_leader_cannot_be_deleted(window: object, arena_mouse: object) -> None:
    doc = window.document
    before = doc.scenario
    arena_mouse.click(before.leader.x, before.leader.y)
    assert window.editor.selected == 0
    # Delete stays on for the leader, so that pressing it says why nothing happens.
    assert window.act_delete.isEnabled()
    window.act_delete.trigger()
    assert doc.scenario == before
    message = window.statusBar().currentMessage()
    assert message.startswith("Cannot delete: the leader cannot be deleted: it is the robot")
    assert "scans, localises and supervises" in message
    assert not window.delete_selected()


def test_a_move_onto_another_robot_is_refused(window: object, arena_mouse: object) -> None:
    doc = window.document
    before = doc.scenario
    f1, leader = before.followers[0], before.leader
    arena_mouse.drag((f1.x, f1.y), (leader.x + 3.0, leader.y))
    assert doc.scenario == before
    assert doc.undo_stack.count() == 0
    assert "refused" in window.statusBar().currentMessage()
    assert "overlaps" in window.statusBar().currentMessage()
    assert window.robots_layer.poses == pytest.approx(before.poses())


def test_an_add_outside_the_arena_is_refused(window: object, arena_mouse: object) -> None:
    doc = window.document
    before = doc.scenario
    arena_mouse.click(-8.0, 250.0, modifiers=Qt.KeyboardModifier.ControlModifier)
    assert doc.scenario == before
    assert "outside the arena" in window.statusBar().currentMessage()


def test_dragging_empty_space_pans(window: object, arena_mouse: object) -> None:
    before = window.document.scenario
    (x0, x1), _ = window.arena.view_box.viewRange()
    arena_mouse.drag((60.0, 60.0), (120.0, 60.0))
    (x0b, x1b), _ = window.arena.view_box.viewRange()
    assert window.document.scenario == before
    assert x0b < x0 - 20.0 and x1b < x1 - 20.0


def test_cursor_coordinates_in_the_status_bar(window: object, qtbot: object) -> None:
    from conftest import send_mouse

    p = window.arena.data_to_widget(123.0, 321.0)
    window.arena.scene()._lastMoveEventTime = 0
    send_mouse(window.arena.viewport(), "move", p, buttons=Qt.MouseButton.NoButton)
    x, y = data_at(window, 123.0, 321.0)
    assert window.cursor_label.text() == f"x {x:7.1f}   y {y:7.1f} cm"


# ---------------------------------------------------------------------- scenario panel


def test_panel_edit_is_undoable_and_widgets_follow(window: object) -> None:
    panel = window.scenario_panel
    doc = window.document
    spin = panel.findChild(type(panel._spins["lidar.step_deg"][0]), "lidar.step_deg")
    spin.setValue(2.0)
    assert doc.scenario.lidar.step_deg == 2.0
    noise = panel._spins["lidar.noise_frac"][0]
    noise.setValue(3.0)  # shown in percent
    assert doc.scenario.lidar.noise_frac == pytest.approx(0.03)
    doc.undo_stack.undo()
    doc.undo_stack.undo()
    assert doc.scenario.lidar.step_deg == 1.0
    assert spin.value() == 1.0 and noise.value() == pytest.approx(1.0)


def test_panel_invalid_value_reverts_with_a_message(window: object) -> None:
    panel = window.scenario_panel
    doc = window.document
    before = doc.scenario
    spin = panel._spins["lidar.step_deg"][0]
    spin.setValue(7.0)  # 360 / 7 is not whole
    assert doc.scenario == before
    assert spin.value() == 1.0
    assert "must divide 360" in panel.error.text()
    assert "must divide 360" in window.statusBar().currentMessage()


def test_panel_combos_and_formation(window: object) -> None:
    panel = window.scenario_panel
    doc = window.document
    panel.method.setCurrentText("minimum-time")
    assert doc.scenario.method == "minimum-time"
    panel.radius_auto.setChecked(False)
    assert doc.scenario.formation.radius == pytest.approx(panel.radius.value())
    panel.radius.setValue(90.0)
    assert doc.scenario.formation.radius == 90.0
    panel.centre_auto.setChecked(False)
    panel.centre_x.setValue(240.0)
    assert doc.scenario.formation.centre == (240.0, doc.scenario.leader.y)
    for _ in range(4):
        doc.undo_stack.undo()
    assert doc.scenario.formation.radius is None and doc.scenario.formation.centre is None
    assert panel.radius_auto.isChecked() and not panel.radius.isEnabled()
    doc.undo_stack.undo()
    assert panel.method.currentText() == "least-power"


def test_randomise_replaces_the_robots(window: object) -> None:
    panel = window.scenario_panel
    doc = window.document
    before = doc.scenario
    panel.random_n.setValue(7)
    panel.random_seed.setValue(3)
    panel.randomise_button.click()
    assert doc.scenario.n_followers == 7
    assert doc.scenario.lidar == before.lidar
    assert len(window.robots_layer.poses) == 8
    doc.undo_stack.undo()
    assert doc.scenario == before


def test_every_control_has_a_tooltip(window: object) -> None:
    from PySide6 import QtWidgets

    panel = window.scenario_panel
    kinds = (
        QtWidgets.QAbstractSpinBox,
        QtWidgets.QComboBox,
        QtWidgets.QCheckBox,
        QtWidgets.QLineEdit,
        QtWidgets.QPushButton,
    )
    controls = [
        w
        for w in panel.findChildren(QtWidgets.QWidget)
        if isinstance(w, kinds) and not isinstance(w.parent(), QtWidgets.QAbstractSpinBox)
    ]
    assert len(controls) > 30
    missing = [w.objectName() or type(w).__name__ for w in controls if not w.toolTip()]
    assert missing == []


def test_pose_type_is_the_cores() -> None:
    assert Pose(1.0, 2.0).theta == 0.0
    assert QtCore.QPointF(1.0, 2.0).x() == 1.0


def test_profile_combo_sets_the_profile_in_one_undoable_step(window: object) -> None:
    panel = window.scenario_panel
    doc = window.document
    before = doc.scenario
    panel.profile.setCurrentText("paper")
    s = doc.scenario
    assert (s.profile, s.estimator, s.lidar.noise_frac) == ("paper", "paper", 0.0)
    assert panel.estimator.currentText() == "paper"
    assert panel._spins["lidar.noise_frac"][0].value() == 0.0
    assert doc.undo_stack.undoText() == "Profile paper"
    doc.undo_stack.undo()
    assert doc.scenario == before and panel.profile.currentText() == "polyform"


def test_panel_formation_shape_spacing_and_fit(window: object) -> None:
    from polyform_gui.core.formation import formation_goals

    panel = window.scenario_panel
    doc = window.document
    panel.shape.setCurrentText("wedge")
    assert doc.scenario.formation.shape == "wedge"
    panel.spacing_auto.setChecked(False)
    panel.spacing.setValue(60.0)
    assert doc.scenario.formation.spacing == 60.0 and panel.spacing.isEnabled()
    panel.spacing.setValue(15.0)  # too tight for the wedge: accepted, and said under the form
    assert "formation.spacing: 15" in panel.formation_note.text()
    panel.spacing.setValue(60.0)
    panel.fit.setCurrentText("shift")
    assert doc.scenario.formation.fit == "shift"
    panel.rotation_best.setChecked(True)
    assert doc.scenario.formation.rotation == "best"
    doc.undo_stack.undo()
    assert doc.scenario.formation.rotation == "fixed" and not panel.rotation_best.isChecked()
    # points with none yet: the vertices on show become the points, the goals stay put
    before = formation_goals(doc.scenario)
    panel.shape.setCurrentText("points")
    f = doc.scenario.formation
    assert f.shape == "points" and f.points is not None and len(f.points) == 5
    np.testing.assert_allclose(formation_goals(doc.scenario), before, atol=1e-2)
    doc.undo_stack.undo()
    assert doc.scenario.formation.shape == "wedge" and panel.shape.currentText() == "wedge"
