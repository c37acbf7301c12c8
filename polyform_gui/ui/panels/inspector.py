"""The robot inspector: the selected robot's pose, editable, and what the run made of it.

x, y and θ are spin boxes; an edit is one undoable step on the document, the same
`Document.move_robot` a drag in the arena makes (Ctrl+Z undoes it), and a refused value
(outside the arena, on another robot) is reported in one line while the field goes back to
the scenario's value. With a run it shows how the leader localised the robot (directly,
relayed through another follower, or not at all), its estimate error at the start and the
end, its final state and re-plans, and the factor by which the arena magnifies its error.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from PySide6 import QtCore, QtWidgets
from PySide6.QtCore import Signal

from polyform_gui.core.replay import is_replayed
from polyform_gui.core.scenario import Pose

from ..arena.palette import robot_hex, robot_label
from ..arena.selection import error_arrow, estimate_at
from ..document import Document, EditRefused
from ..view_state import ViewState
from .wheel import WheelGuard

if TYPE_CHECKING:
    from polyform_gui.core.run import FollowerResult, Run

_FIELD_NAMES = {"x": "x", "y": "y", "theta": "θ"}


def how_localised(run: Run, robot: int) -> str:
    """How the leader placed follower ``robot``: "direct", "relayed through F<via>" or
    "not localised" (the leader: "its own pose")."""
    if robot == 0:
        return "its own pose"
    e = run.localization.estimates[robot - 1]
    if e is None:
        return "not localised"
    if e.how == "relay" and e.via is not None:
        return f"relayed through {robot_label(e.via)}"
    return "direct"


def pose_error(true: tuple[float, ...], est: tuple[float, ...] | None) -> str:
    """Position and heading error of an estimate, or "—" without one."""
    if est is None or not np.isfinite(est[:3]).all():
        return "—"
    d = math.hypot(est[0] - true[0], est[1] - true[1])
    dth = math.degrees((est[2] - true[2] + math.pi) % (2.0 * math.pi) - math.pi)
    return f"{d:.2f} cm, {dth:+.2f}°"


def comms_text(run: Run, robot: int) -> tuple[str, str]:
    """The inspector's two Wi-Fi rows for ``robot``: its scans, its commands."""
    link = run.comms
    if link is None:
        return "ideal link: all, at once", "ideal link: all, at once"
    if robot == 0:
        return "its own (no link)", "—"
    last = float(link.last_scan[robot])
    newest = "none used" if math.isnan(last) else f"newest taken at {last:.2f} s"
    scans = (
        f"{link.scans_used[robot]} used, {link.scans_lost[robot]} lost of "
        f"{link.scans_sent[robot]}, {link.scans_pending[robot]} in flight; {newest}"
    )
    late = link.command_delay_ticks * run.scenario.motion.dt
    commands = (
        f"{link.commands_lost[robot]} lost of {link.commands_sent[robot]}, each {late:.2f} s late"
    )
    return scans, commands


def follower_result(run: Run, robot: int) -> FollowerResult | None:
    """The run's result for follower ``robot``, or None (the leader, or not in the run)."""
    return next((f for f in run.followers if f.robot == robot), None)


class InspectorPanel(QtWidgets.QWidget):
    """The selected robot (``view.selection``): its pose to edit, its run to read."""

    message = Signal(str)

    def __init__(
        self, document: Document, view: ViewState, parent: QtWidgets.QWidget | None = None
    ) -> None:
        super().__init__(parent)
        self.document = document
        self.view = view
        scroll = QtWidgets.QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setFrameShape(QtWidgets.QFrame.Shape.NoFrame)
        body = QtWidgets.QWidget()
        scroll.setWidget(body)
        outer = QtWidgets.QVBoxLayout(self)
        outer.setContentsMargins(0, 0, 0, 0)
        outer.addWidget(scroll)
        layout = QtWidgets.QVBoxLayout(body)
        self.title = QtWidgets.QLabel()
        font = self.title.font()
        font.setBold(True)
        font.setPointSizeF(font.pointSizeF() * 1.2)
        self.title.setFont(font)
        layout.addWidget(self.title)
        box = QtWidgets.QGroupBox("Pose in the scenario")
        form = QtWidgets.QFormLayout(box)
        self.spins: dict[str, QtWidgets.QDoubleSpinBox] = {}
        for name, label, suffix, tip in (
            ("x", "x", " cm", "Centre x in the arena; Enter moves the robot (Ctrl+Z undoes)."),
            ("y", "y", " cm", "Centre y in the arena; Enter moves the robot (Ctrl+Z undoes)."),
            ("theta", "θ", " °", "Heading, anticlockwise from +x; Enter turns the robot."),
        ):
            spin = QtWidgets.QDoubleSpinBox()
            spin.setObjectName(f"inspector.{name}")
            spin.setDecimals(1)
            spin.setSuffix(suffix)
            spin.setKeyboardTracking(False)
            spin.setToolTip(tip)
            if name == "theta":
                spin.setRange(-180.0, 180.0)
                spin.setSingleStep(5.0)
                spin.setWrapping(True)
            else:
                # Wider than any arena: a value outside it is refused with a message.
                spin.setRange(-1.0e5, 1.0e5)
            spin.valueChanged.connect(lambda v, n=name: self._on_spin(n, v))
            form.addRow(label, spin)
            self.spins[name] = spin
        layout.addWidget(box)
        self.error = QtWidgets.QLabel()
        self.error.setWordWrap(True)
        self.error.setStyleSheet("color: #b00020;")
        layout.addWidget(self.error)
        run_box = QtWidgets.QGroupBox("In the run")
        run_form = QtWidgets.QFormLayout(run_box)
        self.facts: dict[str, QtWidgets.QLabel] = {}
        for key, label, tip in (
            ("how", "Localised", "How the leader placed it from the scans (eqs. 9-21)."),
            (
                "start",
                "Error at start",
                "The leader's first estimate (the scan's, refined by the joint solve) "
                "minus the truth; the run's localisation error.",
            ),
            ("end", "Error at end", "Leader's last estimate minus the truth."),
            ("state", "State", "The follower's state at the end of the run."),
            ("replans", "Re-plans", "How often its path was planned again."),
            (
                "scans",
                "Scans (Wi-Fi)",
                "Its scans sent to the leader over the run (comms.delay_s, comms.loss): "
                "used, lost and still in flight at the end, and when the newest used was "
                "taken.",
            ),
            (
                "commands",
                "Commands (Wi-Fi)",
                "The leader's wheel commands sent to it, one a tick: how many were lost "
                "(it kept driving the one before) and how late each arrived.",
            ),
            (
                "arrow",
                "Error drawn",
                "The arena's arrow: (estimate - true) × k, for the estimate the phase "
                "draws (Localise: the scan's; Execute: the leader's at that tick).",
            ),
        ):
            value = QtWidgets.QLabel("—")
            value.setToolTip(tip)
            value.setTextInteractionFlags(QtCore.Qt.TextInteractionFlag.TextSelectableByMouse)
            run_form.addRow(label, value)
            self.facts[key] = value
        self.run_box = run_box
        layout.addWidget(run_box)
        layout.addStretch(1)
        self.wheel_guard = WheelGuard(scroll, list(self.spins.values()))
        document.scenarioChanged.connect(self._refresh)
        document.runChanged.connect(self._refresh)
        view.selectionChanged.connect(self._refresh)
        view.phaseChanged.connect(self._refresh_arrow)
        view.timeChanged.connect(self._refresh_arrow)
        self._refresh()

    # ------------------------------------------------------------------ reading

    @property
    def robot(self) -> int | None:
        """The robot shown (0 = leader), or None."""
        index = self.view.selection
        if isinstance(index, int) and 0 <= index < len(self.document.scenario.robots):
            return index
        return None

    def fact(self, key: str) -> str:
        """The text shown for ``key`` (how, start, end, state, replans, scans, commands,
        arrow)."""
        return self.facts[key].text()

    # ------------------------------------------------------------------ editing

    def _on_spin(self, name: str, value: float) -> None:
        robot = self.robot
        if robot is None:
            return
        current = self.document.scenario.robots[robot]
        x, y, theta = current.x, current.y, current.theta
        if name == "x":
            x = float(value)
        elif name == "y":
            y = float(value)
        else:
            theta = math.radians(float(value))
        verb = "Turn" if name == "theta" else "Move"
        label = robot_label(robot)
        try:
            self.document.move_robot(robot, Pose(x, y, theta), f"{verb} {label}")
        except EditRefused as exc:
            text = f"{label} {_FIELD_NAMES[name]} = {value:g}: {verb.lower()} refused: {exc}"
            self.error.setText(text)
            self.message.emit(text)
            self._refresh()
            self.error.setText(text)  # _refresh clears it; this edit's reason stays
            return
        self.error.setText("")

    # ------------------------------------------------------------------ showing

    def _refresh(self, *_: object) -> None:
        robot = self.robot
        scenario = self.document.scenario
        self.error.setText("")
        for spin in self.spins.values():
            spin.setEnabled(robot is not None)
        if robot is None:
            self.title.setText("No robot selected: click one in the arena.")
            self.title.setStyleSheet("")
            for spin in self.spins.values():
                spin.blockSignals(True)
                spin.clear()
                spin.blockSignals(False)
            self._show_run(None, None)
            return
        name = "Leader (L)" if robot == 0 else f"Follower {robot_label(robot)}"
        self.title.setText(name)
        self.title.setStyleSheet(f"color: {robot_hex(robot)};")
        pose = scenario.robots[robot]
        deg = math.degrees((pose.theta + math.pi) % (2.0 * math.pi) - math.pi)
        for key, value in (("x", pose.x), ("y", pose.y), ("theta", deg)):
            spin = self.spins[key]
            spin.blockSignals(True)
            spin.setValue(value)
            spin.blockSignals(False)
        self._show_run(self.document.run, robot)

    def _show_run(self, run: Run | None, robot: int | None) -> None:
        self.run_box.setEnabled(run is not None and robot is not None)
        if run is None or robot is None:
            for label in self.facts.values():
                label.setText("—")
            return
        self.facts["how"].setText(how_localised(run, robot))
        result = follower_result(run, robot)
        if result is None:
            for key in ("start", "end", "state", "replans"):
                self.facts[key].setText("—")
        else:
            start = pose_error(result.true_pose, result.estimated_pose)
            if is_replayed(run):  # real sweeps: no truth to measure the estimate against
                start = "— (real scans: no truth)"
            self.facts["start"].setText(start)
            self.facts["end"].setText(pose_error(result.final_pose, result.final_estimate))
            self.facts["state"].setText(result.state or "—")
            self.facts["replans"].setText(str(result.replans))
        scans, commands = comms_text(run, robot)
        self.facts["scans"].setText(scans)
        self.facts["commands"].setText(commands)
        self._refresh_arrow()

    def _refresh_arrow(self, *_: object) -> None:
        run, robot = self.document.run, self.robot
        pair = None
        if run is not None and robot is not None and self.view.phase not in (None, "scan"):
            pair = estimate_at(run, robot, self.view.phase, self.view.time)
        if pair is None or run is None:
            self.facts["arrow"].setText("—")
            return
        _, k = error_arrow(*pair, float(run.scenario.robot.radius))
        err = float(np.hypot(*(pair[1] - pair[0])))
        self.facts["arrow"].setText(f"×{k:g} ({err:.2f} cm as drawn)")

    def sizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt's name
        """The dock's preferred size."""
        return QtCore.QSize(260, 380)
