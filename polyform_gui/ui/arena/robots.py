"""The robots: one scatter of discs (data-sized), one heading curve, labels, and editing.

Editing with the mouse (every edit is one undoable step on the `Document`):

* drag a robot to move it; Shift-drag a robot to turn it (it faces the cursor);
* click a robot to select it, then Delete removes it (the leader cannot be removed);
* Ctrl-click empty space, or click it while "Add follower" mode is on, to add a follower
  (facing the leader);
* dragging empty space pans, the wheel zooms.

An edit that would put a robot outside the arena or on another one is refused: the
scenario stays as it was and `RobotEditor.message` says why.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui
from PySide6.QtCore import QObject, Signal

from polyform_gui.core.scenario import Pose

from ..document import Document, EditRefused
from . import palette
from .discs import MIN_ROBOT_PX, UnitDiscs
from .labels import LabelsItem
from .view import ArenaViewBox

SELECTED = "#f2a900"
CONFLICT = "#d62828"
PICK_PX = 4.0  # a click this close to a small disc's edge still picks it


class _Discs(UnitDiscs):
    """A scatter that leaves clicks to the view box, where `RobotEditor` handles them."""

    def mouseClickEvent(self, ev: object) -> None:  # noqa: N802 - pyqtgraph's name
        ev.ignore()


class RobotsLayer:
    """All robots as one scatter of discs in arena units (`UnitDiscs`)."""

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        self.discs = _Discs(min_px=MIN_ROBOT_PX, symbol="o")
        self.headings = pg.PlotCurveItem(connect="pairs", pen=pg.mkPen(palette.LEADER, width=2.0))
        self.discs.setZValue(20)
        self.headings.setZValue(21)
        plot_item.addItem(self.discs)
        plot_item.addItem(self.headings)
        font = QtGui.QFont()
        font.setBold(True)
        font.setPointSizeF(8.0)
        # Inside the discs while the names fit there (those clear of each other); when the
        # discs are too small, only the leader's, the selected and the hovered robot's,
        # beside their discs.
        self.labels = LabelsItem(font, "#ffffff", placement="auto", declutter=True)
        self.labels.min_radius_px = MIN_ROBOT_PX / 2.0
        self.labels.always = (0,)  # the leader's "L"
        self.labels.setZValue(22)
        plot_item.addItem(self.labels, ignoreBounds=True)
        self._shown = True
        self._names: list[str] = []
        self._poses = np.zeros((0, 3))
        self._radius = 10.0
        self._selected: int | None = None
        self._hovered: int | None = None
        self._conflict: int | None = None
        self._style_key: tuple[int, int | None, int | None] | None = None
        self._drawn: tuple[object, ...] | None = None  # what the discs were last set with
        self._style_cache: tuple[list[Any], list[Any], list[str]] = ([], [], [])

    @property
    def poses(self) -> np.ndarray:
        """The poses drawn now, (N + 1, 3), leader first."""
        return self._poses

    @property
    def radius(self) -> float:
        """The robots' radius drawn, in arena units."""
        return self._radius

    def set_radius(self, radius: float) -> None:
        """Draw the robots with radius ``radius`` (arena units)."""
        self._radius = float(radius)
        self._redraw()

    def set_poses(self, poses: np.ndarray) -> None:
        """Draw the robots at ``poses`` ((N + 1, 3): x, y, theta), leader first."""
        self._poses = np.array(poses, dtype=float).reshape(-1, 3)
        if self._selected is not None and self._selected >= len(self._poses):
            self._selected = None
        self._redraw()

    def items(self) -> list[pg.GraphicsObject]:
        """Every item of the layer (the labels made so far included)."""
        return [self.discs, self.headings, self.labels]

    def setVisible(self, visible: bool) -> None:  # noqa: N802 - as the other layers
        """Show or hide the discs, the heading lines and the labels."""
        self._shown = bool(visible)
        for item in self.items():
            item.setVisible(self._shown)

    def isVisible(self) -> bool:  # noqa: N802
        """Whether the layer is shown."""
        return self._shown

    def set_selected(self, index: int | None) -> None:
        """Draw robot ``index`` (0 = leader) with the selection rim, or none with None."""
        self._selected = index
        self._redraw()

    @property
    def hovered(self) -> int | None:
        """The robot under the mouse (`set_hovered`), or None."""
        return self._hovered

    def set_hovered(self, index: int | None) -> None:
        """The robot under the mouse: its label is drawn whatever it would cover."""
        if index != self._hovered:
            self._hovered = index
            self._set_priority()

    def _set_priority(self) -> None:
        n = len(self._poses)
        first = [i for i in (self._selected, self._hovered) if i is not None and 0 <= i < n]
        self.labels.set_priority(list(dict.fromkeys(first)))

    def drawn_radius(self) -> float:
        """The discs' radius as drawn, in arena units (at least `MIN_ROBOT_PX` across)."""
        vb = self.discs.getViewBox()
        if vb is None:
            return self._radius
        return max(self._radius, 0.5 * self.discs.min_px / self.discs.px_per_unit())

    @property
    def conflict(self) -> int | None:
        """The robot drawn with a red rim because where it is dragged would be refused."""
        return self._conflict

    def set_conflict(self, index: int | None) -> None:
        """Draw robot ``index`` with the dashed red rim of a refused edit, or none with None."""
        if index != self._conflict:
            self._conflict = index
            self._redraw()

    def robot_at(self, x: float, y: float, slack_px: float = 0.0) -> int | None:
        """The robot whose disc as drawn contains (x, y), or is within ``slack_px``
        pixels of it (the nearest if several), or None."""
        if len(self._poses) == 0:
            return None
        d = np.hypot(self._poses[:, 0] - x, self._poses[:, 1] - y)
        k = int(np.argmin(d))
        reach = self.drawn_radius()
        if slack_px and self.discs.getViewBox() is not None:
            reach += slack_px / self.discs.px_per_unit()
        return k if d[k] <= reach else None

    def _redraw(self) -> None:
        p = self._poses
        n = len(p)
        r = self._radius
        brushes, pens, symbols = self._style(n)
        size = self.discs.set_units_size(2.0 * r)
        drawn = (self._style_key, size, len(self.discs.data))
        if drawn == self._drawn and n:
            self.discs.move(p[:, 0], p[:, 1])  # a playback frame: the robots only move
        else:
            self.discs.setData(
                x=p[:, 0], y=p[:, 1], size=size, brush=brushes, pen=pens, symbol=symbols
            )
            self._drawn = (self._style_key, size, len(self.discs.data))
        if n:
            c, s = np.cos(p[:, 2]), np.sin(p[:, 2])
            r = self.drawn_radius()  # the ticks scale with the disc as drawn
            start = p[:, :2] + 0.55 * r * np.column_stack((c, s))
            end = p[:, :2] + 1.6 * r * np.column_stack((c, s))
            seg = np.empty((2 * n, 2))
            seg[0::2], seg[1::2] = start, end
            self.headings.setData(x=seg[:, 0], y=seg[:, 1])
        else:
            self.headings.setData(x=[], y=[])
        if len(self._names) != n:
            self._names = [palette.robot_label(i) for i in range(n)]
        self.labels.set_radius(self._radius)
        self.labels.set_labels(p[:, :2], self._names)
        self.labels.set_avoid(p[:, :2], self._radius, MIN_ROBOT_PX / 2.0)
        self._set_priority()

    def _style(self, n: int) -> tuple[list[Any], list[Any], list[str]]:
        """Brushes, pens and symbols for ``n`` robots; made again only when the number of
        robots or the selection changes, not on every animation frame."""
        key = (n, self._selected, self._conflict)
        if key != self._style_key:
            brushes = [pg.mkBrush(palette.robot_colour(i)) for i in range(n)]
            pens = []
            for i in range(n):
                if i == self._conflict:
                    pens.append(pg.mkPen(CONFLICT, width=4.0, style=QtCore.Qt.PenStyle.DashLine))
                elif i == self._selected:
                    pens.append(pg.mkPen(SELECTED, width=3.5))
                elif i == 0:
                    pens.append(pg.mkPen("#000000", width=2.5))
                else:
                    pens.append(pg.mkPen("#ffffff", width=1.0))
            symbols = ["s" if i == 0 else "o" for i in range(n)]
            self._style_cache = (brushes, pens, symbols)
            self._style_key = key
        return self._style_cache


class RobotEditor(QObject):
    """Mouse editing of the robots; writes every change to the `Document`."""

    message = Signal(str)
    selectionChanged = Signal(object)
    addModeChanged = Signal(bool)

    def __init__(
        self,
        view_box: ArenaViewBox,
        layer: RobotsLayer,
        document: Document,
        parent: QObject | None = None,
    ) -> None:
        super().__init__(parent)
        self._view_box = view_box
        self._layer = layer
        self._document = document
        self._selected: int | None = None
        self._add_mode = False
        self._drag: tuple[int, str, QtCore.QPointF] | None = None  # robot, mode, grab offset
        self.enabled = True
        view_box.handler = self
        document.scenarioChanged.connect(self._on_scenario_changed)

    # ------------------------------------------------------------------ state

    @property
    def selected(self) -> int | None:
        """The selected robot (0 = leader), or None."""
        return self._selected

    @property
    def add_mode(self) -> bool:
        """Whether a click on empty space adds a follower there."""
        return self._add_mode

    def set_add_mode(self, on: bool) -> None:
        """Turn the add-follower mode on or off; emits ``addModeChanged`` on a change."""
        if on != self._add_mode:
            self._add_mode = on
            self.addModeChanged.emit(on)

    def select(self, index: int | None) -> None:
        """Select robot ``index`` (0 = leader, None: none); ``selectionChanged`` on a change."""
        if index != self._selected:
            self._selected = index
            self._layer.set_selected(index)
            self.selectionChanged.emit(index)

    def delete_selected(self) -> bool:
        """Remove the selected follower; False (and a message) when that is not possible."""
        if self._selected is None:
            self.message.emit("Select a follower first (click it), then delete it.")
            return False
        try:
            self._document.remove_follower(self._selected)
        except EditRefused as exc:
            self.message.emit(f"Cannot delete: {exc}")
            return False
        self.select(None)
        return True

    def add_at(self, x: float, y: float) -> bool:
        """Add a follower at (x, y) facing the leader; False (and a message) if refused."""
        leader = self._document.scenario.leader
        theta = math.atan2(leader.y - y, leader.x - x)
        try:
            index = self._document.add_follower(Pose(float(x), float(y), theta))
        except EditRefused as exc:
            self.message.emit(f"Cannot add a follower there: {exc}")
            return False
        self.select(index)
        self.message.emit(f"Added F{index} at ({x:.1f}, {y:.1f}).")
        return True

    # ------------------------------------------------------------------ ArenaHandler

    def click(self, ev: object) -> bool:
        """A left click: select the robot under it; on empty space add a follower there (add
        mode or Ctrl) or clear the selection. True when used."""
        if not self.enabled or ev.button() != QtCore.Qt.MouseButton.LeftButton:
            return False
        p = self._view_box.mapSceneToView(ev.scenePos())
        hit = self._layer.robot_at(p.x(), p.y())
        ev.accept()
        ctrl = bool(ev.modifiers() & QtCore.Qt.KeyboardModifier.ControlModifier)
        if hit is not None:
            self.select(hit)
        elif self._add_mode or ctrl:
            self.add_at(p.x(), p.y())
            self.set_add_mode(False)
        else:
            self.select(None)
        return True

    def drag(self, ev: object) -> bool:
        """A left-button drag that starts on a robot: move it (Shift: turn it to face the
        cursor), previewed, one undoable step at the release. True when used."""
        if not self.enabled or ev.button() != QtCore.Qt.MouseButton.LeftButton:
            return False
        if ev.isStart():
            down = self._view_box.mapSceneToView(ev.buttonDownScenePos())
            hit = self._layer.robot_at(down.x(), down.y())
            if hit is None:
                return False
            shift = bool(ev.modifiers() & QtCore.Qt.KeyboardModifier.ShiftModifier)
            centre = self._layer.poses[hit]
            offset = QtCore.QPointF(centre[0] - down.x(), centre[1] - down.y())
            self._drag = (hit, "rotate" if shift else "move", offset)
            self.select(hit)
        if self._drag is None:
            return False
        ev.accept()
        index, mode, offset = self._drag
        p = self._view_box.mapSceneToView(ev.scenePos())
        pose = self._dragged_pose(index, mode, offset, p)
        preview = self._layer.poses.copy()
        preview[index] = pose.as_tuple()
        self._layer.set_poses(preview)
        self._layer.set_conflict(index if self._would_refuse(index, pose) else None)
        if ev.isFinish():
            self._drag = None
            self._layer.set_conflict(None)
            verb = "Turn" if mode == "rotate" else "Move"
            name = palette.robot_label(index)
            try:
                self._document.move_robot(index, pose, f"{verb} {name}")
            except EditRefused as exc:
                self.message.emit(f"{verb} refused: {exc}")
                self._layer.set_poses(self._document.scenario.poses())
        return True

    def _would_refuse(self, index: int, pose: Pose) -> bool:
        """Whether putting robot ``index`` at ``pose`` would be refused (marked while dragging)."""
        try:
            self._document.scenario.with_robot(index, pose)
        except ValueError:
            return True
        return False

    def _dragged_pose(
        self, index: int, mode: str, offset: QtCore.QPointF, p: QtCore.QPointF
    ) -> Pose:
        current = self._document.scenario.robots[index]
        if mode == "rotate":
            x, y = self._layer.poses[index][:2]
            theta = math.atan2(p.y() - y, p.x() - x)
            return Pose(current.x, current.y, theta)
        return Pose(float(p.x() + offset.x()), float(p.y() + offset.y()), current.theta)

    def _on_scenario_changed(self, scenario: object) -> None:
        n = len(self._document.scenario.robots)
        if self._selected is not None and self._selected >= n:
            self.select(None)
