"""Obstacles in the arena: drawn under the robots, and drawn, moved and deleted with the mouse.

`ObstaclesLayer` draws every obstacle of the scenario as one path item each: a circle and
a polygon filled (a light tint of the layer's colour, edged in it), a segment as a thick
line. It lies under everything the runs draw (sweeps, paths, trails), above the arena's
floor, and is painted into exports and animation frames with the rest of the arena.

`ObstacleEditor` is the arena's mouse handler while editing (it passes on to the robots'
`RobotEditor` whatever it does not use). With no tool on, click an obstacle to select it,
drag it to move it, Delete (or its context menu) removes it. The tools
(`ObstacleEditor.set_tool`):

* ``circle``: press at the centre and drag out the radius;
* ``segment``: press at one end and drag to the other;
* ``polygon``: click each vertex; Enter or a double click closes it, Backspace takes the
  last vertex back, Esc gives the shape up;
* ``points``: the formation's vertices, one click per follower (numbered as they come);
  Enter (or a double click) makes them the ``points`` formation, relative to its centre.

Every edit is one undoable step on the `Document`. One the scenario's validation refuses
(outside the arena, on a robot, a polygon whose edges cross) changes nothing: the status
bar gets the validation's one line, and a polygon or points being drawn stay on screen to
be fixed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui, QtWidgets
from PySide6.QtCore import QObject, Signal

from polyform_gui.core import scenario as sc
from polyform_gui.core.obstacles import (
    CircleObstacle,
    Obstacle,
    PolygonObstacle,
    SegmentObstacle,
    clearance,
    describe,
)

from ..document import Document, EditRefused, one_decimal, robot_names
from . import palette
from .labels import LabelsItem
from .layer import Layer

Z_OBSTACLES = -30.0  # above the arena's floor (-100), under sweeps, paths and trails
Z_DRAFT = 19.0  # a shape being drawn, just under the robots
EDGE_PX = 1.5
SEGMENT_PX = 5.0
SELECTED = "#f2a900"  # the robots' selection colour
REFUSED = "#d62828"
HIT_PX = 6.0  # a click this close to an obstacle's outline picks it
TOOLS = ("circle", "polygon", "segment", "points")
TOOL_TITLES = {
    "circle": "circle",
    "polygon": "polygon",
    "segment": "segment",
    "points": "formation points",
}


# --------------------------------------------------------------------------- geometry


def obstacle_path(o: Obstacle) -> QtGui.QPainterPath:
    """The obstacle's outline in arena units (a segment: its line)."""
    path = QtGui.QPainterPath()
    if isinstance(o, CircleObstacle):
        path.addEllipse(QtCore.QPointF(o.x, o.y), o.r, o.r)
    elif isinstance(o, PolygonObstacle):
        path.addPolygon(QtGui.QPolygonF([QtCore.QPointF(x, y) for x, y in o.points]))
        path.closeSubpath()
    else:
        path.moveTo(QtCore.QPointF(*o.a))
        path.lineTo(QtCore.QPointF(*o.b))
    return path


def translated(o: Obstacle, dx: float, dy: float) -> Obstacle:
    """``o`` moved by (dx, dy)."""
    if isinstance(o, CircleObstacle):
        return replace(o, x=o.x + dx, y=o.y + dy)
    if isinstance(o, PolygonObstacle):
        return replace(o, points=tuple((x + dx, y + dy) for x, y in o.points))
    return replace(o, a=(o.a[0] + dx, o.a[1] + dy), b=(o.b[0] + dx, o.b[1] + dy))


def _cosmetic(colour: Any, width: float, style: QtCore.Qt.PenStyle | None = None) -> QtGui.QPen:
    pen = QtGui.QPen(QtGui.QColor(colour), width)
    pen.setCosmetic(True)
    pen.setCapStyle(QtCore.Qt.PenCapStyle.RoundCap)
    pen.setJoinStyle(QtCore.Qt.PenJoinStyle.RoundJoin)
    if style is not None:
        pen.setStyle(style)
    return pen


# --------------------------------------------------------------------------- the layer


class ObstacleItem(QtWidgets.QGraphicsPathItem):
    """One obstacle's shape; ``obstacle`` is what it draws."""

    def __init__(self, obstacle: Obstacle) -> None:
        super().__init__()
        self.obstacle = obstacle
        self.setZValue(Z_OBSTACLES)
        self.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)  # the view box edits

    def set_obstacle(self, obstacle: Obstacle) -> None:
        """Draw ``obstacle`` instead (a circle, polygon or segment)."""
        self.obstacle = obstacle
        self.setPath(obstacle_path(obstacle))


class ObstaclesLayer(Layer):
    """Every obstacle of the scenario, one `ObstacleItem` each, in scenario order."""

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        self._items: list[ObstacleItem] = []
        self._obstacles: tuple[Obstacle, ...] = ()
        self._selected: int | None = None
        self._refused: int | None = None
        self.colour = palette.OBSTACLE  # the Layers panel may change it

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """The obstacles drawn now (during a drag, with the dragged one where it is)."""
        return tuple(item.obstacle for item in self._items)

    def items(self) -> list[ObstacleItem]:
        """One `ObstacleItem` per obstacle, in scenario order."""
        return list(self._items)

    def set_obstacles(self, obstacles: Sequence[Obstacle]) -> None:
        """Draw ``obstacles`` (items are reused; one is made or dropped per change in count)."""
        obstacles = tuple(obstacles)
        while len(self._items) > len(obstacles):
            item = self._items.pop()
            self._plot.removeItem(item)
        while len(self._items) < len(obstacles):
            item = ObstacleItem(obstacles[len(self._items)])
            item.setVisible(self._visible)
            if self._items:
                item.setOpacity(self._items[0].opacity())
                item.setCacheMode(self._items[0].cacheMode())
            self._plot.addItem(item, ignoreBounds=True)
            self._items.append(item)
        for item, o in zip(self._items, obstacles, strict=True):
            if item.path().isEmpty() or item.obstacle != o:
                item.set_obstacle(o)
        self._obstacles = obstacles
        if self._selected is not None and self._selected >= len(obstacles):
            self._selected = None
        self._refused = None
        self._restyle()

    def set_colour(self, colour: str) -> None:
        """Draw the obstacles edged in ``colour``, filled with it translucent (segments: lines)."""
        self.colour = colour
        self._restyle()

    def set_selected(self, index: int | None) -> None:
        """Draw obstacle ``index`` (0-based) as selected, or none with None."""
        if index != self._selected:
            self._selected = index
            self._restyle()

    @property
    def selected(self) -> int | None:
        """The obstacle drawn as selected (0-based index), or None."""
        return self._selected

    @property
    def refused(self) -> int | None:
        """The obstacle drawn with a dashed red edge: where it is dragged would be refused."""
        return self._refused

    def preview(self, index: int, obstacle: Obstacle, refused: bool) -> None:
        """Draw obstacle ``index`` as ``obstacle`` (a drag under way), red when refused."""
        self._items[index].set_obstacle(obstacle)
        self._refused = index if refused else None
        self._restyle()

    def restore(self) -> None:
        """Back to the scenario's obstacles after a drag."""
        self.set_obstacles(self._obstacles)

    def obstacle_at(self, x: float, y: float, tolerance: float) -> int | None:
        """The obstacle under (x, y): the topmost one it is inside, else the nearest whose
        outline is within ``tolerance``; None when hidden or none is that close."""
        if not self._visible or not self._items:
            return None
        obstacles = self.obstacles
        gaps = np.array([float(clearance([o], [(x, y)])[0]) for o in obstacles])
        inside = np.flatnonzero(gaps <= 0.0)
        if inside.size:
            return int(inside[-1])
        k = int(np.argmin(gaps))
        return k if gaps[k] <= tolerance else None

    def _restyle(self) -> None:
        edge = QtGui.QColor(self.colour)
        fill = QtGui.QColor(edge)
        fill.setAlpha(palette.OBSTACLE_FILL_ALPHA)
        for k, item in enumerate(self._items):
            segment = isinstance(item.obstacle, SegmentObstacle)
            colour: Any = edge
            style = None
            if k == self._refused:
                colour, style = REFUSED, QtCore.Qt.PenStyle.DashLine
            elif k == self._selected:
                colour = SELECTED
            width = SEGMENT_PX if segment else EDGE_PX
            if k in (self._selected, self._refused) and not segment:
                width = 3.0
            item.setPen(_cosmetic(colour, width, style))
            item.setBrush(QtGui.QBrush() if segment else QtGui.QBrush(fill))


# --------------------------------------------------------------------------- editing


class _Marks(pg.ScatterPlotItem):
    """The draft's vertex marks: clicks on them go on to the view box, where the editor
    takes them (a double click on the last vertex closes the polygon)."""

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 - pyqtgraph's name
        ev.ignore()


class ObstacleEditor(QObject):
    """Mouse and keys for the obstacles and the drawn formation points (module docstring).

    It takes the view box's handler place and hands on to the one it found there (the
    robots' editor) whatever it does not use: a robot under the mouse always wins.
    """

    message = Signal(str)
    selectionChanged = Signal(object)  # obstacle index or None
    toolChanged = Signal(object)  # tool name or None

    def __init__(
        self,
        view: Any,
        layer: ObstaclesLayer,
        robots: Any,
        robots_layer: Any,
        document: Document,
        parent: QObject | None = None,
    ) -> None:
        super().__init__(parent)
        self._view = view
        self._view_box = view.view_box
        self._layer = layer
        self._robots = robots  # the RobotEditor
        self._robots_layer = robots_layer
        self._document = document
        self._next = self._view_box.handler
        self._view_box.handler = self
        self.enabled = True
        self._tool: str | None = None
        self._selected: int | None = None
        self._vertices: list[tuple[float, float]] = []  # polygon or points being drawn
        self._cursor: tuple[float, float] | None = None
        self._move: tuple[int, QtCore.QPointF] | None = None  # obstacle, where it was grabbed
        self._shape_start: tuple[float, float] | None = None  # circle centre, segment end
        self._menu: QtWidgets.QMenu | None = None
        self._draft = QtWidgets.QGraphicsPathItem()
        self._draft.setZValue(Z_DRAFT)
        self._draft.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
        # the polygon's vertices (dots of a fixed size) and the formation points (rings of
        # a robot's size)
        self._draft_vertices = _Marks(
            size=8.0, pen=pg.mkPen(palette.CHOSEN, width=1.5), brush=pg.mkBrush("#ffffff")
        )
        self._draft_points = _Marks(
            pxMode=False,
            pen=pg.mkPen(palette.CHOSEN, width=2.0, style=QtCore.Qt.PenStyle.DashLine),
            brush=pg.mkBrush(0, 0, 0, 0),
        )
        self._draft_vertices.setZValue(Z_DRAFT + 0.5)
        self._draft_points.setZValue(Z_DRAFT + 0.5)
        self._draft_labels = LabelsItem(QtGui.QFont(), palette.CHOSEN)
        self._draft_labels.setZValue(Z_DRAFT + 0.6)
        plot = view.plot_item
        for item in (self._draft, self._draft_vertices, self._draft_points):
            plot.addItem(item, ignoreBounds=True)
        plot.addItem(self._draft_labels, ignoreBounds=True)
        self._draft_refused = False
        view.scene().sigMouseMoved.connect(self._on_mouse_moved)
        view.installEventFilter(self)
        document.scenarioChanged.connect(self._on_scenario_changed)
        robots.selectionChanged.connect(self._on_robot_selected)
        self._clear_draft()

    # ------------------------------------------------------------------ state

    @property
    def tool(self) -> str | None:
        """The drawing tool on (one of `TOOLS`), or None for selecting and moving."""
        return self._tool

    @property
    def selected(self) -> int | None:
        """The selected obstacle (0-based index in the scenario), or None."""
        return self._selected

    @property
    def vertices(self) -> list[tuple[float, float]]:
        """The polygon's or the formation points' vertices clicked so far."""
        return list(self._vertices)

    @property
    def drawing(self) -> bool:
        """Whether a shape is under way (vertices clicked, or a press-drag not finished)."""
        return bool(self._vertices) or self._shape_start is not None

    def set_tool(self, tool: str | None) -> None:
        """Turn a drawing tool on (one of `TOOLS`) or off (None); what was being drawn
        is given up."""
        if tool is not None and tool not in TOOLS:
            raise ValueError(f"unknown tool {tool!r}; one of {', '.join(TOOLS)}")
        self._vertices = []
        self._shape_start = None
        self._clear_draft()
        if tool == self._tool:
            return
        self._tool = tool
        port = self._view.viewport()
        if tool is None:
            port.unsetCursor()
        else:
            port.setCursor(QtCore.Qt.CursorShape.CrossCursor)
            self.select(None)
            self._robots.set_add_mode(False)
            self._view.setFocus(QtCore.Qt.FocusReason.OtherFocusReason)
            self.message.emit(self._hint())
        self.toolChanged.emit(tool)

    def _hint(self) -> str:
        n = self._document.scenario.n_followers
        return {
            "circle": "Circle: press at its centre and drag out its radius (Esc: done).",
            "segment": "Segment: press at one end and drag to the other (Esc: done).",
            "polygon": "Polygon: click each vertex; Enter or a double click closes it, "
            "Backspace takes the last vertex back, Esc gives it up.",
            "points": f"Formation points: click {n} vertices, one per follower, then Enter "
            "(Backspace takes the last back, Esc gives up).",
        }.get(self._tool or "", "")

    def select(self, index: int | None) -> None:
        """Select obstacle ``index`` (None: none); selecting one clears the robots' selection.
        Emits ``selectionChanged`` on a change."""
        if index != self._selected:
            self._selected = index
            self._layer.set_selected(index)
            if index is not None:
                self._robots.select(None)
            self.selectionChanged.emit(index)

    def delete_selected(self) -> bool:
        """Delete the selected obstacle; False (and a message) when none is selected."""
        k = self._selected
        if k is None:
            self.message.emit("Select an obstacle first (click it), then delete it.")
            return False
        kind = self._document.scenario.obstacles[k].type
        try:
            self._document.remove_obstacle(k)
        except EditRefused as exc:
            self.message.emit(f"Cannot delete: {exc}")
            return False
        self.select(None)
        self.message.emit(f"Deleted {kind} {k + 1}.")
        return True

    # ------------------------------------------------------------------ ArenaHandler

    def _tolerance(self) -> float:
        sx, _ = self._view_box.viewPixelSize()
        return HIT_PX * sx if sx and math.isfinite(sx) else 1.0

    def _robot_at(self, p: QtCore.QPointF) -> int | None:
        if not self._robots_layer.isVisible():
            return None
        return self._robots_layer.robot_at(p.x(), p.y())

    def click(self, ev: Any) -> bool:
        """A click in the arena: a vertex of the polygon or points being drawn, or selecting
        an obstacle (right button: its menu); True when used, else it goes to the robots' editor."""
        if not self.enabled:
            return self._pass_click(ev)
        button = ev.button()
        p = self._view_box.mapSceneToView(ev.scenePos())
        if self._tool in ("polygon", "points"):
            if button == QtCore.Qt.MouseButton.LeftButton:
                ev.accept()
                if ev.double():
                    self.finish()
                else:
                    self.add_vertex(p.x(), p.y())
                return True
            return False
        if self._tool is not None:
            if button == QtCore.Qt.MouseButton.LeftButton:
                ev.accept()
                self.message.emit(self._hint())
                return True
            return False
        ctrl = bool(ev.modifiers() & QtCore.Qt.KeyboardModifier.ControlModifier)
        if self._robot_at(p) is not None or self._robots.add_mode or ctrl:
            return self._pass_click(ev)
        hit = self._layer.obstacle_at(p.x(), p.y(), self._tolerance())
        if button == QtCore.Qt.MouseButton.RightButton:
            if hit is None:
                return self._pass_click(ev)
            ev.accept()
            self.select(hit)
            self._menu = self.context_menu(hit)
            self._menu.popup(QtCore.QPoint(int(ev.screenPos().x()), int(ev.screenPos().y())))
            return True
        if button != QtCore.Qt.MouseButton.LeftButton:
            return self._pass_click(ev)
        if hit is None:
            self.select(None)
            return self._pass_click(ev)
        ev.accept()
        self.select(hit)
        o = self._document.scenario.obstacles[hit]
        what = one_decimal(describe(o))
        self.message.emit(f"Obstacle {hit + 1}: {what}. Drag to move, Delete removes it.")
        return True

    def _pass_click(self, ev: Any) -> bool:
        return bool(self._next is not None and self._next.click(ev))

    def context_menu(self, index: int) -> QtWidgets.QMenu:
        """The menu of obstacle ``index``: Delete."""
        menu = QtWidgets.QMenu(self._view)
        kind = self._document.scenario.obstacles[index].type
        action = menu.addAction(f"Delete {kind} {index + 1}")
        action.setShortcut(QtGui.QKeySequence(QtGui.QKeySequence.StandardKey.Delete))
        action.triggered.connect(lambda _=False, k=index: self._delete(k))
        return menu

    def _delete(self, index: int) -> None:
        self.select(index)
        self.delete_selected()

    def drag(self, ev: Any) -> bool:
        """A left-button drag: draw the circle or segment of the tool on, or move the obstacle
        grabbed (one undoable step at the release); True when used, else it goes on."""
        if not self.enabled or ev.button() != QtCore.Qt.MouseButton.LeftButton:
            return self._pass_drag(ev)
        if self._tool in ("circle", "segment"):
            return self._drag_shape(ev)
        if self._tool is not None:
            return self._pass_drag(ev)  # polygon, points: a drag pans
        if ev.isStart():
            down = self._view_box.mapSceneToView(ev.buttonDownScenePos())
            if self._robot_at(down) is not None:
                return self._pass_drag(ev)
            hit = self._layer.obstacle_at(down.x(), down.y(), self._tolerance())
            if hit is None:
                return self._pass_drag(ev)
            self.select(hit)
            self._move = (hit, down)
        if self._move is None:
            return self._pass_drag(ev)
        ev.accept()
        index, down = self._move
        p = self._view_box.mapSceneToView(ev.scenePos())
        original = self._document.scenario.obstacles[index]
        moved = translated(original, p.x() - down.x(), p.y() - down.y())
        self._layer.preview(index, moved, self._refusal(self._with(index, moved)) is not None)
        if ev.isFinish():
            self._move = None
            try:
                self._document.replace_obstacle(index, moved)
            except EditRefused as exc:
                self.message.emit(f"Move refused: {exc}")
                self._layer.restore()
                return True
            self._layer.restore()
            self.message.emit(f"Moved {moved.type} {index + 1}.")
        return True

    def _pass_drag(self, ev: Any) -> bool:
        return bool(self._next is not None and self._next.drag(ev))

    def _drag_shape(self, ev: Any) -> bool:
        ev.accept()
        if ev.isStart():
            down = self._view_box.mapSceneToView(ev.buttonDownScenePos())
            self._shape_start = (float(down.x()), float(down.y()))
        if self._shape_start is None:  # given up with Esc (or begun before the tool)
            return True
        p = self._view_box.mapSceneToView(ev.scenePos())
        shape = self._pressed_shape(self._shape_start, (float(p.x()), float(p.y())))
        if shape is not None:
            scenario = self._document.scenario
            refused = self._refusal(replace(scenario, obstacles=(*scenario.obstacles, shape)))
            self._show_draft(obstacle_path(shape), refused is not None)
            if not ev.isFinish():
                self.message.emit(_live(shape) + (f"; refused: {refused}" if refused else ""))
        if ev.isFinish():
            self._shape_start = None
            self._clear_draft()
            if shape is None:
                self.message.emit(self._hint())
                return True
            self.add(shape)
        return True

    def _pressed_shape(self, a: tuple[float, float], b: tuple[float, float]) -> Obstacle | None:
        if self._tool == "circle":
            r = math.hypot(b[0] - a[0], b[1] - a[1])
            return CircleObstacle(a[0], a[1], r) if r > 0 else None
        if a == b:
            return None
        return SegmentObstacle(a, b)

    # ------------------------------------------------------------------ edits

    def add(self, obstacle: Obstacle) -> bool:
        """Add ``obstacle`` as one undoable step; False (and the reason) when refused."""
        try:
            k = self._document.add_obstacle(obstacle)
        except EditRefused as exc:
            self.message.emit(f"{obstacle.type.capitalize()} refused: {exc}")
            return False
        self.message.emit(f"Added {obstacle.type} {k + 1}: {one_decimal(describe(obstacle))}.")
        return True

    def add_vertex(self, x: float, y: float) -> None:
        """A vertex of the polygon or of the formation points being drawn."""
        self._vertices.append((float(x), float(y)))
        if self._tool == "points":
            n = self._document.scenario.n_followers
            k = len(self._vertices)
            more = "Enter applies them" if k >= n else f"{n - k} to go"
            self.message.emit(f"Formation point {k} of {n} at ({x:.1f}, {y:.1f}); {more}.")
        self._update_draft()

    def undo_vertex(self) -> None:
        """Take the last vertex back."""
        if self._vertices:
            self._vertices.pop()
            self._update_draft()

    def cancel(self) -> None:
        """Give up the shape being drawn (the tool stays on); with none, leave the tool."""
        if self.drawing:
            self._vertices = []
            self._shape_start = None
            self._clear_draft()
            self.message.emit("Drawing given up.")
        else:
            self.set_tool(None)

    def finish(self) -> bool:
        """Close the polygon, or apply the formation points; False (and why) when refused,
        the vertices kept to be fixed."""
        if self._tool == "polygon":
            if len(self._vertices) < 3:
                self.message.emit(
                    f"Polygon: {len(self._vertices)} vertices; click at least 3, then Enter."
                )
                return False
            done = self.add(PolygonObstacle(tuple(self._vertices)))
        elif self._tool == "points":
            done = self._apply_points()
        else:
            return False
        if done:
            self._vertices = []
            self._clear_draft()
        return done

    def _apply_points(self) -> bool:
        scenario = self._document.scenario
        n, k = scenario.n_followers, len(self._vertices)
        if k != n:
            self.message.emit(
                f"Formation points: {k} drawn for {n} followers; one per follower "
                "(Backspace takes the last back)."
            )
            return False
        try:
            self._document.set_formation_points(relative_points(scenario, self._vertices))
        except EditRefused as exc:
            self.message.emit(f"Formation points refused: {exc}")
            return False
        self.message.emit(f"Formation: {n} drawn points.")
        return True

    def _with(self, index: int, obstacle: Obstacle) -> sc.Scenario:
        s = self._document.scenario
        obstacles = list(s.obstacles)
        obstacles[index] = obstacle
        return replace(s, obstacles=tuple(obstacles))

    @staticmethod
    def _refusal(scenario: sc.Scenario) -> str | None:
        try:
            sc.validate(scenario)
        except sc.ScenarioError as exc:
            return robot_names(str(exc))
        return None

    # ------------------------------------------------------------------ the draft

    def _clear_draft(self) -> None:
        self._draft.setPath(QtGui.QPainterPath())
        self._draft_vertices.setData(x=[], y=[])
        self._draft_points.setData(x=[], y=[])
        self._draft_labels.set_labels(np.zeros((0, 2)), [])

    def _show_draft(self, path: QtGui.QPainterPath, refused: bool) -> None:
        colour = REFUSED if refused else palette.CHOSEN
        self._draft.setPen(_cosmetic(colour, 2.0, QtCore.Qt.PenStyle.DashLine))
        fill = QtGui.QColor(colour)
        fill.setAlpha(40)
        self._draft.setBrush(QtGui.QBrush(fill))
        self._draft.setPath(path)
        self._draft_refused = refused

    @property
    def draft_refused(self) -> bool:
        """Whether the shape drawn so far is marked as one that would be refused."""
        return self._draft_refused

    def _update_draft(self) -> None:
        pts = list(self._vertices)
        if not pts:
            self._clear_draft()
            return
        path = QtGui.QPainterPath()
        if self._tool == "polygon":
            path.moveTo(QtCore.QPointF(*pts[0]))
            for x, y in pts[1:]:
                path.lineTo(QtCore.QPointF(x, y))
            if self._cursor is not None:
                path.lineTo(QtCore.QPointF(*self._cursor))
            refused = False
            if len(pts) >= 3:
                s = self._document.scenario
                shape = PolygonObstacle(tuple(pts))
                refused = self._refusal(replace(s, obstacles=(*s.obstacles, shape))) is not None
            self._show_draft(path, refused)
            self._draft.setBrush(QtGui.QBrush())
            xy = np.array(pts)
            self._draft_vertices.setData(x=xy[:, 0], y=xy[:, 1])
            self._draft_points.setData(x=[], y=[])
            self._draft_labels.set_labels(np.zeros((0, 2)), [])
        else:
            xy = np.array(pts)
            r = self._document.scenario.robot.radius
            self._draft.setPath(path)
            self._draft_vertices.setData(x=[], y=[])
            self._draft_points.setData(x=xy[:, 0], y=xy[:, 1], size=2.0 * r)
            self._draft_labels.set_labels(xy, [f"P{k + 1}" for k in range(len(pts))])

    # ------------------------------------------------------------------ events

    def _on_mouse_moved(self, scene_pos: QtCore.QPointF) -> None:
        if self._tool == "polygon" and self._vertices:
            p = self._view_box.mapSceneToView(scene_pos)
            self._cursor = (float(p.x()), float(p.y()))
            self._update_draft()

    def eventFilter(self, watched: QtCore.QObject, event: QtCore.QEvent) -> bool:  # noqa: N802
        """Enter, Backspace and Esc while a tool is on: the tool's, before any shortcut."""
        kinds = (QtCore.QEvent.Type.ShortcutOverride, QtCore.QEvent.Type.KeyPress)
        if self._tool is None or event.type() not in kinds:
            return False
        key = event.key()  # type: ignore[attr-defined]
        k = QtCore.Qt.Key
        if key not in (k.Key_Return, k.Key_Enter, k.Key_Escape, k.Key_Backspace):
            return False
        if event.type() == QtCore.QEvent.Type.ShortcutOverride:
            event.accept()  # the key comes here as a key press, not to Esc's Cancel
            return True
        if key in (k.Key_Return, k.Key_Enter):
            self.finish()
        elif key == k.Key_Backspace:
            self.undo_vertex()
        else:
            self.cancel()
        return True

    def _on_scenario_changed(self, scenario: object) -> None:
        if self._document.undo_stack.count() == 0 and self.drawing:
            # another document (New, Open): what was being drawn belonged to the last one
            self._vertices = []
            self._shape_start = None
            self._clear_draft()
        n = len(self._document.scenario.obstacles)
        if self._selected is not None and self._selected >= n:
            self.select(None)

    def _on_robot_selected(self, index: object) -> None:
        if index is not None:
            self.select(None)


def _live(shape: Obstacle) -> str:
    """The shape under the mouse in the status bar, to a millimetre."""
    if isinstance(shape, CircleObstacle):
        return f"Circle at ({shape.x:.1f}, {shape.y:.1f}), r {shape.r:.1f}"
    if isinstance(shape, SegmentObstacle):
        (ax, ay), (bx, by) = shape.a, shape.b
        length = math.hypot(bx - ax, by - ay)
        return f"Segment ({ax:.1f}, {ay:.1f}) to ({bx:.1f}, {by:.1f}), length {length:.1f}"
    return describe(shape)


def relative_points(
    scenario: sc.Scenario, drawn: Sequence[tuple[float, float]]
) -> tuple[tuple[float, float], ...]:
    """Arena points as the ``points`` formation holds them: relative to the formation's
    centre (the leader's position unless one is set), turned back by ``rotation_deg``."""
    f = scenario.formation
    cx, cy = f.centre if f.centre is not None else (scenario.leader.x, scenario.leader.y)
    t = -math.radians(f.rotation_deg)
    c, s = math.cos(t), math.sin(t)
    out = []
    for x, y in drawn:
        dx, dy = x - cx, y - cy
        out.append((c * dx - s * dy, s * dx + c * dy))
    return tuple(out)
