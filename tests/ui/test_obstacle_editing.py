"""Obstacles in the arena: drawn from the scenario, exported, and edited with the mouse and
keys (every edit one undo step, a refused one changing nothing), and the formation's points
drawn in the arena."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PySide6 import QtCore, QtGui
from PySide6.QtCore import Qt

from polyform_gui.core import scenario as sc
from polyform_gui.core.formation import formation_goals
from polyform_gui.core.obstacles import CircleObstacle, PolygonObstacle, SegmentObstacle
from polyform_gui.ui.arena import palette
from polyform_gui.ui.document import robot_names

SAMPLE = Path(__file__).parents[2] / "resources" / "scenarios" / "obstacles.json"


@pytest.fixture
def sample() -> sc.Scenario:
    return sc.load(SAMPLE)


@pytest.fixture
def editing(window: object, sample: sc.Scenario) -> object:
    """The window on the obstacles sample, unmodified, no run."""
    window.document.new(sample, SAMPLE)
    window.arena.reset_zoom()
    window.arena.scene()._lastMoveEventTime = 0
    return window


def landed(window: object, x: float, y: float) -> tuple[float, float]:
    """The arena point the mouse really lands on for (x, y) (after pixel rounding)."""
    view = window.arena
    p = view.view_box.mapSceneToView(view.mapToScene(view.data_to_widget(x, y)))
    return p.x(), p.y()


def key(window: object, qtbot: object, k: Qt.Key) -> None:
    window.activateWindow()
    window.arena.setFocus()
    qtbot.keyClick(window.arena, k)


def status(window: object) -> str:
    return window.statusBar().currentMessage()


# --------------------------------------------------------------------------- the layer


def test_the_layer_draws_every_obstacle_of_the_sample(editing: object, sample) -> None:
    items = editing.obstacles_layer.items()
    assert len(sample.obstacles) == 4
    assert [i.obstacle for i in items] == list(sample.obstacles)
    c0, c1, poly, seg = items
    # circles: their bounding box is the centre +- r, and the path passes through x + r
    rect = c0.path().boundingRect()
    assert (rect.left(), rect.top(), rect.width(), rect.height()) == pytest.approx(
        (145.0, 315.0, 40.0, 40.0)
    )
    assert c0.path().contains(QtCore.QPointF(165.0, 335.0))
    assert not c0.path().contains(QtCore.QPointF(165.0 + 21.0, 335.0))
    assert c1.path().boundingRect().center().toTuple() == pytest.approx((345.0, 165.0))
    # the polygon: its four vertices, closed, filled
    poly_pts = [(320.0, 330.0), (370.0, 340.0), (355.0, 380.0), (315.0, 365.0)]
    polygon = poly.path().toFillPolygon()
    assert [p.toTuple() for p in polygon][:4] == poly_pts
    assert poly.brush().style() != Qt.BrushStyle.NoBrush
    # the segment: a thick line from a to b, not filled
    seg_path = seg.path()
    assert seg_path.elementCount() == 2
    assert (seg_path.elementAt(0).x, seg_path.elementAt(0).y) == (120.0, 190.0)
    assert (seg_path.elementAt(1).x, seg_path.elementAt(1).y) == (185.0, 140.0)
    assert seg.pen().widthF() >= 4.0 and seg.brush().style() == Qt.BrushStyle.NoBrush
    # under the robots and the paths, above the arena's floor
    assert all(i.zValue() < editing.robots_layer.discs.zValue() for i in items)
    assert all(i.zValue() < editing.paths_layer.paths.zValue() for i in items)
    assert all(i.isVisible() for i in items)
    assert items[0].pen().color().name() == palette.OBSTACLE


def test_the_layer_follows_edits_and_its_toggle(editing: object, sample) -> None:
    doc = editing.document
    doc.remove_obstacle(1)
    assert [i.obstacle for i in editing.obstacles_layer.items()] == [
        sample.obstacles[k] for k in (0, 2, 3)
    ]
    doc.undo_stack.undo()
    assert len(editing.obstacles_layer.items()) == 4
    assert editing.obstacles_layer.items()[1].obstacle == sample.obstacles[1]
    row = editing.layers_panel._rows["obstacles"]
    editing.layers_panel.table.item(row, 0).setCheckState(Qt.CheckState.Unchecked)
    assert not any(i.isVisible() for i in editing.obstacles_layer.items())
    doc.add_obstacle(CircleObstacle(250.0, 60.0, 10.0))  # a new item keeps the layer hidden
    assert len(editing.obstacles_layer.items()) == 5
    assert not any(i.isVisible() for i in editing.obstacles_layer.items())
    editing.layers_panel.table.item(row, 0).setCheckState(Qt.CheckState.Checked)
    assert all(i.isVisible() for i in editing.obstacles_layer.items())


def _pixel(image: QtGui.QImage, view: object, x: float, y: float, scale: float) -> np.ndarray:
    q = view.data_to_widget(x, y)
    c = image.pixelColor(int(round(q.x() * scale)), int(round(q.y() * scale)))
    return np.array([c.red(), c.green(), c.blue()], dtype=float)


FLOOR = np.array(QtGui.QColor("#fbfbfd").getRgb()[:3], dtype=float)
EDGE = np.array(QtGui.QColor(palette.OBSTACLE).getRgb()[:3], dtype=float)


def _tint(image: QtGui.QImage, view: object, x: float, y: float) -> float:
    """How far the pixel at arena (x, y) is from the floor towards the obstacles' edge
    colour: 0 bare floor, 1 the edge colour, the fill's alpha inside a filled obstacle."""
    px = _pixel(image, view, x, y, image.width() / view.width())
    return float(np.dot(FLOOR - px, FLOOR - EDGE) / np.dot(FLOOR - EDGE, FLOOR - EDGE))


FILL = palette.OBSTACLE_FILL_ALPHA / 255.0
INSIDE = ((165.0, 335.0), (345.0, 165.0), (340.0, 355.0))  # both circles, the polygon


@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_exports_draw_the_obstacles(tmp_path: Path, sample, suffix: str) -> None:
    from polyform_gui.ui.export import offscreen_stack, write_picture

    stack = offscreen_stack(sample, None, (500, 500))
    out = tmp_path / f"arena{suffix}"

    def picture() -> QtGui.QImage:
        write_picture(stack.view, out)
        if suffix == ".png":
            return QtGui.QImage(str(out))
        from PySide6.QtSvg import QSvgRenderer

        image = QtGui.QImage(1000, 1000, QtGui.QImage.Format.Format_ARGB32)
        image.fill(QtGui.QColor("white"))
        painter = QtGui.QPainter(image)
        QSvgRenderer(str(out)).render(painter)
        painter.end()
        return image

    image = picture()
    for x, y in INSIDE:  # inside: the fill, a tint between the floor and the edge
        assert _tint(image, stack.view, x, y) == pytest.approx(FILL, abs=0.05), (x, y)
    assert _tint(image, stack.view, 152.5, 165.0) > 0.8  # on the segment's middle
    assert abs(_tint(image, stack.view, 152.5, 185.0)) < 0.03  # beside it, bare floor
    stack.set_layer("obstacles", on=False)
    image = picture()
    assert abs(_tint(image, stack.view, 165.0, 335.0)) < 0.03


def test_animation_frames_draw_the_obstacles(sample) -> None:
    from polyform_gui.core.simulation import simulate
    from polyform_gui.ui.export import draw_frame, offscreen_stack, render_image

    run = simulate(sample)
    stack = offscreen_stack(sample, run, (400, 400))
    draw_frame(stack, "execute", 0, 10, 25.0)
    image = render_image(stack.view, 1.0)
    for x, y in INSIDE:
        assert _tint(image, stack.view, x, y) == pytest.approx(FILL, abs=0.05), (x, y)


# --------------------------------------------------------------------------- drawing


def test_a_circle_by_press_drag(editing: object, arena_mouse: object, sample) -> None:
    doc = editing.document
    editing.act_tool_circle.trigger()
    assert editing.obstacle_editor.tool == "circle"
    assert editing.act_tool_circle.isChecked()
    arena_mouse.drag((250.0, 80.0), (280.0, 120.0))
    cx, cy = landed(editing, 250.0, 80.0)
    ex, ey = landed(editing, 280.0, 120.0)
    assert len(doc.scenario.obstacles) == 5
    added = doc.scenario.obstacles[-1]
    assert isinstance(added, CircleObstacle)
    assert (added.x, added.y) == pytest.approx((cx, cy), abs=1e-6)
    assert added.r == pytest.approx(math.hypot(ex - cx, ey - cy), abs=1e-6)
    assert added.r == pytest.approx(50.0, abs=1.0)  # the 30-40-50 drag, to a pixel
    assert doc.scenario.obstacles[:4] == sample.obstacles
    assert doc.modified and editing.isWindowModified()
    assert doc.undo_stack.count() == 1 and doc.undo_stack.undoText() == "Add circle"
    assert len(editing.obstacles_layer.items()) == 5
    editing.act_undo.trigger()
    assert sc.to_dict(doc.scenario) == sc.to_dict(sample)
    assert not doc.modified
    editing.act_redo.trigger()
    assert doc.scenario.obstacles[-1] == added


def test_a_segment_by_press_drag(editing: object, arena_mouse: object, sample) -> None:
    doc = editing.document
    editing.set_tool("segment")
    arena_mouse.drag((300.0, 60.0), (380.0, 90.0))
    seg = doc.scenario.obstacles[-1]
    assert isinstance(seg, SegmentObstacle)
    assert seg.a == pytest.approx(landed(editing, 300.0, 60.0), abs=1e-6)
    assert seg.b == pytest.approx(landed(editing, 380.0, 90.0), abs=1e-6)
    assert doc.undo_stack.undoText() == "Add segment"
    doc.undo_stack.undo()
    assert sc.to_dict(doc.scenario) == sc.to_dict(sample)


def test_a_polygon_by_clicks_closed_with_enter(
    editing: object, arena_mouse: object, qtbot: object, sample
) -> None:
    doc = editing.document
    editing.act_tool_polygon.trigger()
    corners = [(60.0, 40.0), (160.0, 40.0), (110.0, 90.0)]
    for x, y in corners:
        arena_mouse.click(x, y)
    assert len(editing.obstacle_editor.vertices) == 3
    assert len(doc.scenario.obstacles) == 4  # nothing until it is closed
    key(editing, qtbot, Qt.Key.Key_Return)
    poly = doc.scenario.obstacles[-1]
    assert isinstance(poly, PolygonObstacle)
    assert np.array(poly.points) == pytest.approx(
        np.array([landed(editing, x, y) for x, y in corners]), abs=1e-6
    )
    assert editing.obstacle_editor.vertices == []
    assert editing.obstacle_editor.tool == "polygon"  # the tool stays on for the next one
    assert doc.undo_stack.count() == 1
    doc.undo_stack.undo()
    assert sc.to_dict(doc.scenario) == sc.to_dict(sample)


def test_a_double_click_closes_the_polygon(editing: object, arena_mouse: object) -> None:
    from conftest import send_mouse

    doc = editing.document
    editing.set_tool("polygon")
    arena_mouse.click(420.0, 200.0)
    arena_mouse.click(470.0, 200.0)
    port = editing.arena.viewport()
    p = arena_mouse.pixel(445.0, 260.0)
    send_mouse(port, "press", p)
    send_mouse(port, "release", p)
    event = QtGui.QMouseEvent(
        QtCore.QEvent.Type.MouseButtonDblClick,
        QtCore.QPointF(p),
        QtCore.QPointF(port.mapToGlobal(p)),
        Qt.MouseButton.LeftButton,
        Qt.MouseButton.LeftButton,
        Qt.KeyboardModifier.NoModifier,
    )
    QtCore.QCoreApplication.sendEvent(port, event)
    send_mouse(port, "release", p)
    poly = doc.scenario.obstacles[-1]
    assert isinstance(poly, PolygonObstacle) and len(poly.points) == 3
    assert poly.points[2] == pytest.approx(landed(editing, 445.0, 260.0), abs=1e-6)


def test_backspace_and_escape_while_drawing(
    editing: object, arena_mouse: object, qtbot: object, sample
) -> None:
    editing.set_tool("polygon")
    for x, y in ((60.0, 40.0), (160.0, 40.0), (110.0, 90.0)):
        arena_mouse.click(x, y)
    key(editing, qtbot, Qt.Key.Key_Backspace)
    assert editing.obstacle_editor.vertices == [
        pytest.approx(landed(editing, 60.0, 40.0)),
        pytest.approx(landed(editing, 160.0, 40.0)),
    ]
    key(editing, qtbot, Qt.Key.Key_Escape)  # gives the shape up, the tool stays
    assert editing.obstacle_editor.vertices == []
    assert editing.obstacle_editor.tool == "polygon"
    key(editing, qtbot, Qt.Key.Key_Escape)  # then leaves the tool
    assert editing.obstacle_editor.tool is None
    assert not editing.act_tool_polygon.isChecked()
    assert editing.document.scenario == sample and editing.document.undo_stack.count() == 0


# --------------------------------------------------------------------------- move, delete


def test_drag_moves_an_obstacle_and_undo_restores_it(
    editing: object, arena_mouse: object, sample
) -> None:
    doc = editing.document
    sx, sy = landed(editing, 160.0, 330.0)
    ex, ey = landed(editing, 200.0, 300.0)
    arena_mouse.drag((160.0, 330.0), (200.0, 300.0))
    moved = doc.scenario.obstacles[0]
    assert isinstance(moved, CircleObstacle)
    assert (moved.x, moved.y) == pytest.approx((165.0 + ex - sx, 335.0 + ey - sy), abs=1e-6)
    assert moved.r == 20.0
    assert doc.scenario.obstacles[1:] == sample.obstacles[1:]
    assert doc.scenario.robots == sample.robots  # the robots did not move; nor did the view
    assert editing.obstacle_editor.selected == 0
    assert doc.undo_stack.undoText() == "Move circle 1"
    assert editing.obstacles_layer.items()[0].obstacle == moved
    doc.undo_stack.undo()
    assert sc.to_dict(doc.scenario) == sc.to_dict(sample)
    assert editing.obstacles_layer.items()[0].obstacle == sample.obstacles[0]


def test_drag_moves_a_polygon_by_its_inside(editing: object, arena_mouse: object, sample) -> None:
    doc = editing.document
    sx, sy = landed(editing, 340.0, 350.0)
    ex, ey = landed(editing, 300.0, 330.0)
    arena_mouse.drag((340.0, 350.0), (300.0, 330.0))
    moved = doc.scenario.obstacles[2]
    dx, dy = ex - sx, ey - sy
    assert np.array(moved.points) == pytest.approx(
        np.array(sample.obstacles[2].points) + (dx, dy), abs=1e-6
    )


def test_select_and_delete_with_the_delete_key(
    editing: object, arena_mouse: object, qtbot: object, sample
) -> None:
    doc = editing.document
    arena_mouse.click(152.5, 165.0)  # the segment's middle
    assert editing.obstacle_editor.selected == 3
    assert editing.obstacles_layer.selected == 3
    assert editing.editor.selected is None
    assert editing.act_delete.isEnabled()
    key(editing, qtbot, Qt.Key.Key_Delete)
    assert doc.scenario.obstacles == sample.obstacles[:3]
    assert doc.scenario.followers == sample.followers
    assert editing.obstacle_editor.selected is None
    assert doc.undo_stack.undoText() == "Delete segment 4"
    editing.act_undo.trigger()
    assert sc.to_dict(doc.scenario) == sc.to_dict(sample)


def test_the_context_menu_deletes(editing: object, arena_mouse: object, sample) -> None:
    doc = editing.document
    menu = editing.obstacle_editor.context_menu(2)
    (action,) = menu.actions()
    assert action.text() == "Delete polygon 3"
    action.trigger()
    assert doc.scenario.obstacles == tuple(sample.obstacles[k] for k in (0, 1, 3))
    doc.undo_stack.undo()
    assert doc.scenario == sample


def test_a_right_click_selects_and_opens_the_menu(editing: object, arena_mouse: object) -> None:
    from conftest import send_mouse

    port = editing.arena.viewport()
    p = arena_mouse.pixel(345.0, 165.0)
    send_mouse(port, "press", p, button=Qt.MouseButton.RightButton)
    send_mouse(port, "release", p, button=Qt.MouseButton.RightButton)
    menu = editing.obstacle_editor._menu
    assert editing.obstacle_editor.selected == 1
    assert menu is not None and menu.actions()[0].text() == "Delete circle 2"
    menu.close()


def test_a_click_on_a_robot_still_selects_the_robot(editing: object, arena_mouse: object) -> None:
    arena_mouse.click(152.5, 165.0)
    assert editing.obstacle_editor.selected == 3
    f1 = editing.document.scenario.followers[0]
    arena_mouse.click(f1.x, f1.y)
    assert editing.editor.selected == 1
    assert editing.obstacle_editor.selected is None
    assert editing.obstacles_layer.selected is None


# --------------------------------------------------------------------------- refused


def _refusal(scenario: sc.Scenario, extra: object) -> str:
    with pytest.raises(sc.ScenarioError) as info:
        sc.validate(replace(scenario, obstacles=(*scenario.obstacles, extra)))
    return robot_names(str(info.value))


def test_a_circle_on_a_robot_is_refused(editing: object, arena_mouse: object, sample) -> None:
    doc = editing.document
    editing.set_tool("circle")
    arena_mouse.drag((100.0, 370.0), (100.0, 395.0))  # F1 stands at (100, 400)
    cx, cy = landed(editing, 100.0, 370.0)
    ex, ey = landed(editing, 100.0, 395.0)
    expected = _refusal(sample, CircleObstacle(cx, cy, math.hypot(ex - cx, ey - cy)))
    assert "overlaps F1" in expected
    assert status(editing) == f"Circle refused: {expected}"
    assert doc.scenario == sample and doc.undo_stack.count() == 0 and not doc.modified
    assert len(editing.obstacles_layer.items()) == 4


def test_a_circle_outside_the_arena_is_refused(
    editing: object, arena_mouse: object, sample
) -> None:
    editing.set_tool("circle")
    arena_mouse.drag((480.0, 250.0), (480.0, 280.0))  # r 30 from x 480 crosses the wall
    assert "outside the arena" in status(editing)
    assert status(editing).startswith("Circle refused: obstacles[4].x")
    assert editing.document.scenario == sample


def test_a_self_crossing_polygon_is_refused_and_kept(
    editing: object, arena_mouse: object, qtbot: object, sample
) -> None:
    doc = editing.document
    editing.set_tool("polygon")
    bow_tie = [(40.0, 30.0), (140.0, 80.0), (140.0, 30.0), (40.0, 80.0)]
    for x, y in bow_tie:
        arena_mouse.click(x, y)
    assert editing.obstacle_editor.draft_refused  # marked before Enter
    key(editing, qtbot, Qt.Key.Key_Return)
    pts = tuple(landed(editing, x, y) for x, y in bow_tie)
    expected = _refusal(sample, PolygonObstacle(pts))
    assert "is not simple: edge 0-1 crosses edge 2-3" in expected
    assert status(editing) == f"Polygon refused: {expected}"
    assert doc.scenario == sample and doc.undo_stack.count() == 0
    # nothing is lost: the vertices stay, to be fixed
    assert len(editing.obstacle_editor.vertices) == 4
    for _ in range(3):
        key(editing, qtbot, Qt.Key.Key_Backspace)
    assert len(editing.obstacle_editor.vertices) == 1
    for x, y in ((140.0, 30.0), (140.0, 80.0), (40.0, 80.0)):
        arena_mouse.click(x, y)
    assert not editing.obstacle_editor.draft_refused
    key(editing, qtbot, Qt.Key.Key_Return)
    poly = doc.scenario.obstacles[-1]
    assert isinstance(poly, PolygonObstacle) and len(poly.points) == 4
    assert doc.undo_stack.count() == 1


def test_a_move_onto_a_robot_is_refused(editing: object, arena_mouse: object, sample) -> None:
    doc = editing.document
    leader = sample.leader
    arena_mouse.drag((345.0, 165.0), (leader.x + 10.0, leader.y - 10.0))
    assert doc.scenario == sample and doc.undo_stack.count() == 0
    assert status(editing).startswith("Move refused: obstacles[1]: overlaps L at (250, 250)")
    assert editing.obstacles_layer.items()[1].obstacle == sample.obstacles[1]
    assert editing.obstacles_layer.refused is None


# --------------------------------------------------------------------------- formation points


def test_drawn_formation_points_land_in_the_scenario(
    editing: object, arena_mouse: object, qtbot: object, sample
) -> None:
    doc = editing.document
    editing.act_tool_points.trigger()
    drawn = [(250.0, 330.0), (320.0, 280.0), (300.0, 200.0), (200.0, 200.0), (180.0, 280.0)]
    for x, y in drawn[:4]:
        arena_mouse.click(x, y)
    key(editing, qtbot, Qt.Key.Key_Return)  # four for five followers: refused
    assert "4 drawn for 5 followers" in status(editing)
    assert doc.scenario == sample
    arena_mouse.click(*drawn[4])
    key(editing, qtbot, Qt.Key.Key_Return)
    f = doc.scenario.formation
    assert f.shape == "points"
    leader = sample.leader
    expected = [(x - leader.x, y - leader.y) for x, y in (landed(editing, *p) for p in drawn)]
    assert np.array(f.points) == pytest.approx(np.array(expected), abs=1e-6)
    assert formation_goals(doc.scenario) == pytest.approx(
        np.array([landed(editing, *p) for p in drawn]), abs=1e-6
    )
    assert doc.undo_stack.undoText() == "Draw formation points"
    assert editing.scenario_panel.shape.currentText() == "points"
    doc.undo_stack.undo()
    assert sc.to_dict(doc.scenario) == sc.to_dict(sample)


def test_points_are_relative_to_a_turned_centre(editing: object, sample) -> None:
    from polyform_gui.ui.arena.obstacles import relative_points

    spec = replace(sample.formation, centre=(200.0, 100.0), rotation_deg=90.0)
    s = replace(sample, formation=spec)
    rel = relative_points(s, [(200.0, 150.0), (170.0, 100.0)])
    # turned back a quarter: (0, 50) -> (50, 0), (-30, 0) -> (0, 30)
    assert np.array(rel) == pytest.approx(np.array([(50.0, 0.0), (0.0, 30.0)]), abs=1e-12)


def test_formation_points_inside_an_obstacle_are_refused(
    editing: object, arena_mouse: object, qtbot: object, sample
) -> None:
    doc = editing.document
    editing.set_tool("points")
    drawn = [(165.0, 335.0), (320.0, 280.0), (300.0, 200.0), (200.0, 200.0), (250.0, 330.0)]
    for x, y in drawn:
        arena_mouse.click(x, y)
    key(editing, qtbot, Qt.Key.Key_Return)
    assert status(editing).startswith("Formation points refused: formation: vertex 1")
    assert "obstacles[0]" in status(editing)
    assert doc.scenario == sample
    assert len(editing.obstacle_editor.vertices) == 5


def test_the_scenario_dock_counts_the_obstacles(editing: object, sample) -> None:
    label = editing.scenario_panel.obstacles_summary
    assert label.text() == "2 circles, 1 polygon, 1 segment"
    editing.document.remove_obstacle(3)
    editing.document.remove_obstacle(2)
    editing.document.remove_obstacle(1)
    assert label.text() == "1 circle"
    editing.document.remove_obstacle(0)
    assert label.text() == "none"


def test_typing_a_tool_letter_in_a_field_does_not_pick_the_tool(
    editing: object, qtbot: object
) -> None:
    name = editing.scenario_panel.name_edit
    editing.scenario_dock.raise_()
    editing.activateWindow()
    name.setFocus()
    name.selectAll()
    qtbot.keyClicks(name, "Cops")
    assert name.text() == "Cops"
    assert editing.obstacle_editor.tool is None
    editing.arena.setFocus()
    qtbot.keyClick(editing.arena, Qt.Key.Key_P)  # in the arena the letter is the shortcut
    assert editing.obstacle_editor.tool == "polygon"
    assert editing.arena.viewport().cursor().shape() == Qt.CursorShape.CrossCursor


def test_opening_another_scenario_drops_the_draft(
    editing: object, arena_mouse: object, sample
) -> None:
    editing.set_tool("polygon")
    arena_mouse.click(60.0, 40.0)
    arena_mouse.click(160.0, 40.0)
    assert len(editing.obstacle_editor.vertices) == 2
    editing.document.new(sample)
    assert editing.obstacle_editor.vertices == []


def test_a_circle_being_dragged_shows_its_radius_and_a_refusal(
    editing: object, arena_mouse: object
) -> None:
    from conftest import send_mouse

    editing.set_tool("circle")
    port = editing.arena.viewport()
    arena_mouse._settle()
    send_mouse(port, "press", arena_mouse.pixel(250.0, 150.0))
    for y in (160.0, 170.0, 180.0):
        arena_mouse._settle()
        send_mouse(port, "move", arena_mouse.pixel(250.0, y))
    cx, cy = landed(editing, 250.0, 150.0)
    r = math.hypot(*np.subtract(landed(editing, 250.0, 180.0), (cx, cy)))
    assert status(editing) == f"Circle at ({cx:.1f}, {cy:.1f}), r {r:.1f}"
    assert not editing.obstacle_editor.draft_refused
    for y in (210.0, 245.0):  # r 95 comes within 10 of the leader at (250, 250)
        arena_mouse._settle()
        send_mouse(port, "move", arena_mouse.pixel(250.0, y))
    assert editing.obstacle_editor.draft_refused
    assert "; refused: obstacles[4]: overlaps L at (250, 250)" in status(editing)
    send_mouse(port, "release", arena_mouse.pixel(250.0, 245.0))
    assert len(editing.document.scenario.obstacles) == 4
    assert status(editing).startswith("Circle refused: obstacles[4]: overlaps L")


def test_escape_during_a_press_drag_gives_the_shape_up(
    editing: object, arena_mouse: object, qtbot: object, sample
) -> None:
    from conftest import send_mouse

    editing.set_tool("segment")
    port = editing.arena.viewport()
    arena_mouse._settle()
    send_mouse(port, "press", arena_mouse.pixel(300.0, 60.0))
    for x in (320.0, 340.0):
        arena_mouse._settle()
        send_mouse(port, "move", arena_mouse.pixel(x, 70.0))
    assert editing.obstacle_editor.drawing
    key(editing, qtbot, Qt.Key.Key_Escape)
    assert not editing.obstacle_editor.drawing
    arena_mouse._settle()
    send_mouse(port, "move", arena_mouse.pixel(380.0, 90.0))
    send_mouse(port, "release", arena_mouse.pixel(380.0, 90.0))
    assert editing.document.scenario == sample
    assert editing.obstacle_editor.tool == "segment"
    assert editing.obstacle_editor._draft.path().isEmpty()
