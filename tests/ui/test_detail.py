"""Level of detail at 50-100 followers: robots keep a size on screen, names and numbers
that would overlap are left out (the selected and hovered ones stay), goal numbers sit
outside the polygon, clear of each other and of the rings."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6 import QtCore, QtWidgets

from polyform_gui.ui.arena.discs import MIN_ROBOT_PX
from polyform_gui.ui.arena.labels import place_labels, rects_cover_discs, rects_overlap


def _paint(window) -> None:
    window.arena.viewport().repaint()
    QtWidgets.QApplication.processEvents()


def _to_px(window, xy: np.ndarray) -> np.ndarray:
    vb = window.arena.view_box
    pts = [window.arena.mapFromScene(vb.mapViewToScene(QtCore.QPointF(*p))) for p in xy]
    return np.array([[p.x(), p.y()] for p in pts], dtype=float)


def _rects(placed) -> np.ndarray:
    return np.array([[r.left(), r.top(), r.right(), r.bottom()] for _, _, r in placed])


@pytest.fixture
def crowded(window, runs_at_scale, open_run):
    window.resize(1400, 900)
    open_run(window, runs_at_scale(100), "assign")
    window.zoom_to_arena()
    _paint(window)
    return window


def test_robots_keep_a_size_on_screen(crowded) -> None:
    layer = crowded.robots_layer
    px_per_cm = layer.discs.px_per_unit()
    true_px = 2.0 * layer.radius * px_per_cm
    assert true_px < MIN_ROBOT_PX  # at this zoom a robot is smaller than the minimum
    assert layer.discs.opts["size"] == pytest.approx(MIN_ROBOT_PX)
    # picking follows the disc as drawn
    p = layer.poses[5, :2]
    reach = 0.5 * MIN_ROBOT_PX / px_per_cm
    assert layer.robot_at(p[0] + 0.8 * reach, p[1]) == 5
    # zoomed in until the disc is larger than the minimum, it is the robot's true size
    crowded.arena.fit(layer.poses[5:6, :2], margin=6 * layer.radius)
    _paint(crowded)
    px_per_cm = layer.discs.px_per_unit()
    assert 2 * layer.radius * px_per_cm > MIN_ROBOT_PX
    assert layer.discs.opts["size"] == pytest.approx(2 * layer.radius * px_per_cm)


def test_crowded_names_show_for_the_selected_and_hovered_only(crowded) -> None:
    labels = crowded.robots_layer.labels
    assert labels.mode == "beside"  # "F100" does not fit a 9-pixel disc
    assert {text for _, text, _ in labels.placed_in(crowded.arena)} == {"L"}
    crowded.editor.select(23)
    x, y = crowded.robots_layer.poses[40, :2]
    crowded.stack.set_hover(float(x), float(y))
    _paint(crowded)
    shown = {text for _, text, _ in labels.placed_in(crowded.arena)}
    assert shown == {"L", "F23", "F40"}
    crowded.stack.set_hover(None, None)
    _paint(crowded)
    assert {text for _, text, _ in labels.placed_in(crowded.arena)} == {"L", "F23"}


def test_goal_numbers_clear_of_each_other_the_rings_and_the_centre(crowded) -> None:
    goals = crowded.goals_layer
    placed = goals.labels.placed_in(crowded.arena)
    n = len(goals.goals)
    assert 10 < len(placed) < n  # crowded: some, not all
    rects = _rects(placed)
    overlap = rects_overlap(rects, rects)
    np.fill_diagonal(overlap, False)
    assert not overlap.any()
    rings = _to_px(crowded, goals.goals)
    ring_px = 0.5 * goals.vertices.opts["size"]
    assert not rects_cover_discs(rects, rings, np.full(n, ring_px - 0.5)).any()
    # each number is its goal's and sits farther from the polygon's centre than the goal
    centre = rings.mean(axis=0)
    for (k, text, _), rect in zip(placed, rects):
        assert text == f"G{k + 1}"
        mid = np.array([(rect[0] + rect[2]) / 2, (rect[1] + rect[3]) / 2])
        assert np.hypot(*(mid - centre)) > np.hypot(*(rings[k] - centre))
    # and above the assignment lines that come in to the vertices
    assert goals.labels.zValue() > crowded.paths_layer.chosen.zValue()
    assert goals.labels.zValue() > crowded.paths_layer.candidate.zValue()
    # hovering a hidden number shows it
    hidden = next(k for k in range(n) if k not in {i for i, _, _ in placed})
    gx, gy = goals.goals[hidden]
    crowded.stack.set_hover(float(gx), float(gy))
    _paint(crowded)
    assert f"G{hidden + 1}" in {t for _, t, _ in goals.labels.placed_in(crowded.arena)}


def test_few_robots_are_named_inside_their_discs(window, runs_at_scale, open_run) -> None:
    open_run(window, runs_at_scale(7), "assign")
    window.arena.fit(window.robots_layer.poses[:, :2], margin=40)
    _paint(window)
    labels = window.robots_layer.labels
    placed = labels.placed_in(window.arena)
    assert labels.mode == "centre"
    assert {t for _, t, _ in placed} == {"L", *(f"F{k}" for k in range(1, 8))}
    centres = _to_px(window, window.robots_layer.poses[:, :2])
    for k, _, rect in placed:  # centred on the robot
        assert rect.center().x() == pytest.approx(centres[k, 0], abs=1.5)
        assert rect.center().y() == pytest.approx(centres[k, 1], abs=1.5)


def test_place_labels_by_hand() -> None:
    # three labels on a line, 10 px apart, 30 px wide: centred, the middle one overlaps
    # both neighbours, so the first and the third are kept
    pts = np.array([[0.0, 0.0], [20.0, 0.0], [40.0, 0.0]])
    sizes = np.array([[30.0, 10.0]] * 3)
    assert sorted(place_labels(pts, sizes)) == [0, 2]
    assert sorted(place_labels(pts, sizes, priority=[1])) == [1]
    assert sorted(place_labels(pts, sizes, declutter=False)) == [0, 1, 2]
    # beside a disc of radius 5: the first place is north-east, its corner 7 px out
    where = place_labels(pts[:1], sizes[:1], beside=5.0)
    x0, y0, x1, y1 = where[0]
    corner = np.hypot(x0, y1)
    assert corner == pytest.approx(7.0) and x0 > 0 and y1 < 0
    # facing away from a centre to the west: the first place is east
    where = place_labels(pts[:1], sizes[:1], beside=5.0, outward=np.array([-100.0, 0.0]))
    x0, y0, x1, y1 = where[0]
    assert x0 == pytest.approx(7.0) and (y0 + y1) / 2 == pytest.approx(0.0)
    # a disc to avoid right there pushes it to another place
    where = place_labels(
        pts[:1], sizes[:1], beside=5.0, outward=np.array([-100.0, 0.0]),
        avoid=(np.array([[25.0, 0.0]]), np.array([6.0])),
    )  # fmt: skip
    assert not rects_cover_discs(np.array([where[0]]), np.array([[25.0, 0.0]]), [6.0]).any()
