"""Every setting of the scenario as a form; each edit is one undoable step on the document.

Widgets never hold the truth: an edit builds a new `Scenario` with `dataclasses.replace`
and hands it to `Document.apply`; the document's ``scenarioChanged`` fills the widgets
back in (with their signals blocked, so nothing loops). A value the scenario refuses is
reported under the form and the widget goes back to the document's value.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from PySide6 import QtCore, QtWidgets
from PySide6.QtCore import Signal

from polyform_gui.core import scenario as sc
from polyform_gui.core.formation import (
    FormationError,
    auto_radius,
    auto_spacing,
    fitting_goals,
)
from polyform_gui.core.plugins import method_names
from polyform_gui.core.scenario import Scenario, ScenarioError, roomy_geometry

from ..document import Document
from .checked import CheckedSpinBox
from .wheel import WheelGuard

MAX_RANDOM_FOLLOWERS = 100


@dataclass(frozen=True)
class _Field:
    """One numeric setting: its dotted path in the scenario and how to show it."""

    path: str
    label: str
    tip: str
    minimum: float
    maximum: float
    step: float = 1.0
    decimals: int = 1
    suffix: str = ""
    scale: float = 1.0  # widget value = scenario value * scale (noise shown in %)


def get_field(s: Any, path: str) -> Any:
    """The value at dotted ``path`` (``"lidar.step_deg"``) of a nested dataclass."""
    for key in path.split("."):
        s = getattr(s, key)
    return s


def replace_field(s: Any, path: str, value: Any) -> Any:
    """A copy of nested dataclass ``s`` with the dotted ``path`` set to ``value``."""
    head, _, rest = path.partition(".")
    if not rest:
        return dataclasses.replace(s, **{head: value})
    return dataclasses.replace(s, **{head: replace_field(getattr(s, head), rest, value)})


_GROUPS: tuple[tuple[str, tuple[_Field, ...]], ...] = (
    (
        "LIDAR (eq. 9)",
        (
            _Field(
                "lidar.step_deg",
                "Step",
                "Angle between beams; must divide 360 degrees.",
                0.1,
                45.0,
                0.5,
                2,
                " °",
            ),
            _Field(
                "lidar.min_range",
                "Min range",
                "Returns nearer than this are lost (RPLIDAR A1: 15 cm).",
                0.0,
                1000.0,
                1.0,
                1,
                " cm",
            ),
            _Field(
                "lidar.max_range",
                "Max range",
                "Beams longer than this see nothing (RPLIDAR A1: 1200 cm).",
                1.0,
                100000.0,
                10.0,
                0,
                " cm",
            ),
            _Field(
                "lidar.noise_frac",
                "Noise",
                "Range noise, standard deviation as a share of the range (RPLIDAR A1: about 1 %).",
                0.0,
                50.0,
                0.1,
                2,
                " %",
                100.0,
            ),
            _Field(
                "lidar.resolution",
                "Resolution",
                "Ranges are rounded to this step (0 = exact).",
                0.0,
                100.0,
                0.1,
                2,
                " cm",
            ),
            _Field(
                "lidar.dropout",
                "Dropout",
                "Chance that a beam returns nothing.",
                0.0,
                0.99,
                0.01,
                2,
            ),
            _Field(
                "lidar.rate_hz",
                "Rate",
                "Sweeps per second (sets the sweep animation speed).",
                0.1,
                100.0,
                0.5,
                1,
                " Hz",
            ),
        ),
    ),
    (
        "Robots (eqs. 1–8)",
        (
            _Field(
                "robot.radius",
                "Radius",
                "Every robot is a disc of this radius.",
                0.5,
                200.0,
                0.5,
                1,
                " cm",
            ),
            _Field(
                "robot.wheel_radius", "Wheel radius", "R in eqs. 4–8.", 0.1, 100.0, 0.1, 1, " cm"
            ),
            _Field(
                "robot.axle_length",
                "Axle length",
                "L, the distance between the wheels (eqs. 6, 8).",
                0.1,
                400.0,
                0.5,
                1,
                " cm",
            ),
            _Field(
                "robot.max_wheel_speed",
                "Max wheel speed",
                "Wheel angular speed limit; top speed is wheel radius times this.",
                0.1,
                1000.0,
                0.5,
                1,
                " rad/s",
            ),
            _Field(
                "robot.turn_radius",
                "Turn radius",
                "Radius of the visible-tangent planner's turn circles (0 turns in place).",
                0.0,
                500.0,
                1.0,
                1,
                " cm",
            ),
        ),
    ),
    (
        "Arena",
        (
            _Field(
                "arena.width",
                "Width",
                "The arena is [0, width] x [0, height]; its walls are visible to the LIDAR.",
                10.0,
                100000.0,
                10.0,
                0,
                " cm",
            ),
            _Field("arena.height", "Height", "The arena's height.", 10.0, 100000.0, 10.0, 0, " cm"),
        ),
    ),
    (
        "Motion and supervision",
        (
            _Field(
                "motion.dt",
                "Time step",
                "Integration and playback tick.",
                0.001,
                5.0,
                0.01,
                3,
                " s",
            ),
            _Field(
                "motion.supervision_interval",
                "Supervision",
                "How often the leader checks every pose (Step 4).",
                0.001,
                10.0,
                0.05,
                3,
                " s",
            ),
            _Field(
                "motion.safety_margin",
                "Safety margin",
                "Robots closer than 2r + this wait.",
                0.0,
                500.0,
                0.5,
                1,
                " cm",
            ),
            _Field(
                "motion.goal_tolerance",
                "Goal tolerance",
                "A follower this close to its goal has arrived.",
                0.01,
                100.0,
                0.1,
                2,
                " cm",
            ),
            _Field(
                "motion.time_limit",
                "Time limit",
                "The run stops here if not every follower has arrived.",
                0.1,
                100000.0,
                10.0,
                1,
                " s",
            ),
        ),
    ),
)


class ScenarioPanel(QtWidgets.QWidget):
    """The scenario dock: robots, LIDAR, formation, motion, assignment, randomise."""

    message = Signal(str)

    def __init__(self, document: Document, parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self._document = document
        self._spins: dict[str, tuple[CheckedSpinBox, _Field]] = {}
        self._labels: dict[QtWidgets.QWidget, str] = {}  # each number field's name
        outer = QtWidgets.QVBoxLayout(self)
        outer.setContentsMargins(0, 0, 0, 0)
        scroll = QtWidgets.QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setFrameShape(QtWidgets.QFrame.Shape.NoFrame)
        outer.addWidget(scroll)
        body = QtWidgets.QWidget()
        scroll.setWidget(body)
        layout = QtWidgets.QVBoxLayout(body)
        layout.setContentsMargins(6, 6, 6, 6)

        self.name_edit = QtWidgets.QLineEdit()
        self.name_edit.setPlaceholderText("(unnamed)")
        self.name_edit.setToolTip("A name for this scenario, saved in the file.")
        self.name_edit.editingFinished.connect(self._on_name_edited)
        self.summary = QtWidgets.QLabel()
        self.summary.setToolTip("Robots in the scenario; edit them on the arena.")
        self.obstacles_summary = QtWidgets.QLabel()
        self.obstacles_summary.setToolTip(
            "Obstacles in the scenario; draw them on the arena (Edit: circle C, polygon P, "
            "segment S), drag to move, Delete to remove."
        )
        self.profile = QtWidgets.QComboBox()
        self.profile.addItems(list(sc.PROFILES))
        self.profile.setObjectName("profile")
        self.profile.setToolTip(
            "Set every field of a profile: 'polyform' (our default: RPLIDAR noise, circle "
            "fit) or 'paper' (the paper's estimator, eqs. 16–21, and exact ranges)."
        )
        self.profile.currentTextChanged.connect(self._on_profile_chosen)
        top = QtWidgets.QFormLayout()
        top.addRow("Name", self.name_edit)
        top.addRow("Profile", self.profile)
        top.addRow("Robots", self.summary)
        top.addRow("Obstacles", self.obstacles_summary)
        layout.addLayout(top)

        layout.addWidget(self._assignment_group())
        layout.addWidget(self._formation_group())
        for title, specs in _GROUPS:
            box = QtWidgets.QGroupBox(title)
            form = QtWidgets.QFormLayout(box)
            for spec in specs:
                form.addRow(spec.label, self._spin(spec))
            if title.startswith("LIDAR"):
                self.estimator = self._combo(
                    "estimator",
                    sc.ESTIMATORS,
                    "How a cluster of returns becomes a disc centre: 'paper' = the beam whose "
                    "line passes nearest the centre, plus the radius (eqs. 16–21), 'fit' = "
                    "the known-radius circle fitted to all hits.",
                )
                form.addRow("Estimator", self.estimator)
            layout.addWidget(box)
        layout.addWidget(self._randomise_group())
        scroll.setMinimumWidth(min(body.sizeHint().width() + 16, 300))
        self.error = QtWidgets.QLabel()
        self.error.setWordWrap(True)
        self.error.setStyleSheet("color: #b00020;")
        self.error.setToolTip("Why the last edit was refused.")
        layout.addWidget(self.error)
        layout.addStretch(1)
        document.scenarioChanged.connect(self._on_scenario_changed)
        self._on_scenario_changed(document.scenario)
        self.scroll = scroll
        self.wheel_guard = WheelGuard(scroll, WheelGuard.fields_of(body))  # see wheel.py

    # ------------------------------------------------------------------ building

    def _spin(self, spec: _Field) -> CheckedSpinBox:
        spin = CheckedSpinBox(spec.minimum, spec.maximum, spec.decimals)
        spin.setSingleStep(spec.step)
        spin.setSuffix(spec.suffix)
        spin.setToolTip(spec.tip)
        spin.setObjectName(spec.path)
        spin.valueChanged.connect(lambda value, s=spec: self._on_spin_changed(s, value))
        self._spins[spec.path] = (spin, spec)
        self._labels[spin] = spec.label
        return spin

    def _combo(self, path: str, items: tuple[str, ...], tip: str) -> QtWidgets.QComboBox:
        combo = QtWidgets.QComboBox()
        combo.addItems(list(items))
        combo.setToolTip(tip)
        combo.setObjectName(path)
        combo.currentTextChanged.connect(lambda text, p=path: self._on_value(p, text))
        return combo

    def _assignment_group(self) -> QtWidgets.QGroupBox:
        box = QtWidgets.QGroupBox("Assignment")
        form = QtWidgets.QFormLayout(box)
        self.method = self._combo(
            "method",
            method_names(),  # built-in methods and installed plugins (core/plugins.py)
            "least-power: minimum total distance (eqs. 23–25); minimum-time: minimum longest "
            "distance (eqs. 37–38); cluster-matching, greedy and capt (minimum sum of squared "
            "distances, synchronised straight lines): baselines.",
        )
        self.solver = self._combo(
            "solver",
            sc.SOLVERS,
            "heap: Heap's permutations, every candidate (the paper); exact: a polynomial "
            "solver with the same answer.",
        )
        self.seed = CheckedSpinBox(0, 2**31 - 1, 0)
        self.seed.setObjectName("seed")
        self.seed.setToolTip("Seed of the run's random draws (LIDAR noise, dropout).")
        self._labels[self.seed] = "Seed"
        self.seed.valueChanged.connect(
            lambda v: self._checked(self.seed) and self._on_value("seed", int(round(v)))
        )
        form.addRow("Method", self.method)
        form.addRow("Solver", self.solver)
        form.addRow("Seed", self.seed)
        return box

    def _length(self, path: str, tip: str, label: str) -> CheckedSpinBox:
        """A spin box for the length at ``path`` (1 .. 100 000 cm), one undo step per edit."""
        spin = CheckedSpinBox(1.0, 100000.0, 1)
        spin.setSuffix(" cm")
        spin.setObjectName(path)
        spin.setToolTip(tip)
        self._labels[spin] = label
        spin.valueChanged.connect(
            lambda v, p=path, w=spin: self._checked(w) and self._on_value(p, float(v), p)
        )
        return spin

    def _formation_group(self) -> QtWidgets.QGroupBox:
        box = QtWidgets.QGroupBox("Formation")
        form = QtWidgets.QFormLayout(box)
        self.shape = QtWidgets.QComboBox()
        self.shape.addItems(list(sc.SHAPES))
        self.shape.setObjectName("formation.shape")
        self.shape.setToolTip(
            "The goal shape around the leader: the paper's regular polygon; circle (the same "
            "vertices, the leader as the centre robot); a line across the direction; a column "
            "along it; a wedge (a V, the leader at its apex); a grid; or points "
            "(formation.points, relative to the centre: from the file, or else the current "
            "shape's vertices to edit there)."
        )
        self.shape.currentTextChanged.connect(self._on_shape_chosen)
        self.fit = self._combo(
            "formation.fit",
            sc.FITS,
            "A formation that would leave the arena: refuse it, or shift it inside.",
        )
        self.spacing_auto = QtWidgets.QCheckBox("auto")
        self.spacing_auto.setToolTip("2.5 robot diameters between neighbouring followers.")
        self.spacing_auto.toggled.connect(self._on_spacing_auto_toggled)
        self.spacing = self._length(
            "formation.spacing",
            "Distance between neighbouring followers (line, column, wedge, grid; the "
            "polygon's side when its radius is automatic).",
            "Spacing",
        )
        spacing_row = QtWidgets.QHBoxLayout()
        spacing_row.addWidget(self.spacing, 1)
        spacing_row.addWidget(self.spacing_auto)
        form.addRow("Shape", self.shape)
        self.radius_auto = QtWidgets.QCheckBox("auto")
        self.radius_auto.setToolTip("Pick a radius that keeps neighbouring goals apart.")
        self.radius_auto.toggled.connect(self._on_radius_auto_toggled)
        self.radius = self._length(
            "formation.radius", "Circumradius of the goal polygon (polygon and circle).", "Radius"
        )
        self.rotation = CheckedSpinBox(-360.0, 360.0, 1)
        self.rotation.setSingleStep(5.0)
        self.rotation.setSuffix(" °")
        self._labels[self.rotation] = "Rotation"
        self.rotation.setObjectName("formation.rotation_deg")
        self.rotation.setToolTip(
            "Polygon: angle of the first goal (G1) from the centre; other shapes: their direction."
        )
        self.rotation.valueChanged.connect(
            lambda v: (
                self._checked(self.rotation)
                and self._on_value("formation.rotation_deg", float(v), "rotation")
            )
        )
        self.centre_auto = QtWidgets.QCheckBox("leader")
        self.centre_auto.setToolTip("Centre the formation on the leader.")
        self.centre_auto.toggled.connect(self._on_centre_auto_toggled)
        self.centre_x = CheckedSpinBox(-100000.0, 100000.0, 1)
        self.centre_y = CheckedSpinBox(-100000.0, 100000.0, 1)
        for spin, axis in ((self.centre_x, "x"), (self.centre_y, "y")):
            spin.setSuffix(" cm")
            spin.setToolTip(f"The formation centre's {axis}.")
            spin.setObjectName(f"formation.centre.{axis}")
            self._labels[spin] = f"Centre {axis}"
            spin.valueChanged.connect(self._on_centre_edited)
        radius_row = QtWidgets.QHBoxLayout()
        radius_row.addWidget(self.radius, 1)
        radius_row.addWidget(self.radius_auto)
        centre_row = QtWidgets.QHBoxLayout()
        centre_row.addWidget(self.centre_x, 1)
        centre_row.addWidget(self.centre_y, 1)
        centre_row.addWidget(self.centre_auto)
        form.addRow("Radius", radius_row)
        form.addRow("Spacing", spacing_row)
        self.rotation_best = QtWidgets.QCheckBox("best")
        self.rotation_best.setObjectName("formation.rotation")
        self.rotation_best.setToolTip(
            "Try 72 rotations from this one (every 5°) and keep the one whose assignment "
            "costs least for the method, from the leader's estimates (the arena previews "
            "the rotation above; the run shows the one chosen)."
        )
        self.rotation_best.toggled.connect(
            lambda on: self._on_value("formation.rotation", "best" if on else "fixed")
        )
        rotation_row = QtWidgets.QHBoxLayout()
        rotation_row.addWidget(self.rotation, 1)
        rotation_row.addWidget(self.rotation_best)
        form.addRow("Rotation", rotation_row)
        form.addRow("Centre", centre_row)
        form.addRow("Fit", self.fit)
        self.formation_note = QtWidgets.QLabel()
        self.formation_note.setWordWrap(True)
        self.formation_note.setStyleSheet("color: #8a5300;")
        form.addRow(self.formation_note)
        return box

    def _randomise_group(self) -> QtWidgets.QGroupBox:
        box = QtWidgets.QGroupBox("Randomise")
        box.setToolTip("Scatter a new leader and followers; every other setting stays.")
        form = QtWidgets.QFormLayout(box)
        self.random_n = CheckedSpinBox(1, MAX_RANDOM_FOLLOWERS, 0)
        self.random_n.setValue(5)
        self.random_n.setToolTip("Number of followers.")
        self.random_spread = CheckedSpinBox(20.0, 100000.0, 1)
        self.random_spread.setValue(200.0)
        self.random_spread.setSuffix(" cm")
        self.random_spread.setToolTip(
            "Side of the square the robots are scattered in, "
            "centred in the arena (the paper: 100, 150, 200)."
        )
        self.random_seed = CheckedSpinBox(0, 2**31 - 1, 0)
        self.random_seed.setToolTip("Seed of the layout; the same seed gives the same layout.")
        self.randomise_button = QtWidgets.QPushButton("Randomise")
        self.randomise_button.setToolTip("Replace the robots by a random layout (undoable).")
        self.randomise_button.clicked.connect(self._on_randomise)
        form.addRow("Followers", self.random_n)
        form.addRow("Spread", self.random_spread)
        form.addRow("Seed", self.random_seed)
        form.addRow(self.randomise_button)
        for spin, label in (
            (self.random_n, "Randomise followers"),
            (self.random_spread, "Randomise spread"),
            (self.random_seed, "Randomise seed"),
        ):
            self._labels[spin] = label
        return box

    def randomise_settings(self) -> tuple[int, float, int]:
        """(followers, spread, seed) of the Randomise group."""
        return (
            int(round(self.random_n.value())),
            float(self.random_spread.value()),
            int(round(self.random_seed.value())),
        )

    def randomise(self, n: int, spread: float, seed: int, *, grow: bool = False) -> bool:
        """Replace the robots by a random layout (one undoable step); False if refused.

        ``grow``: first make the spread and the arena at least `roomy_geometry`'s for
        ``n`` followers (never smaller than they are), in the same undoable step.
        """
        arena = None
        if grow:
            room, side = roomy_geometry(n, self._document.scenario.robot.radius)
            spread = max(spread, room)
            a = self._document.scenario.arena
            if side > min(a.width, a.height):
                arena = replace(a, width=max(a.width, side), height=max(a.height, side))
        for spin, value in ((self.random_n, n), (self.random_spread, spread)):
            spin.setValue(value)
        self.random_seed.setValue(seed)
        before = self._document.scenario
        self._randomise_in(arena)
        return self._document.scenario is not before

    # ------------------------------------------------------------------ document → widgets

    def _on_scenario_changed(self, scenario: Scenario) -> None:
        widgets: list[QtCore.QObject] = [
            self.name_edit,
            self.profile,
            self.method,
            self.solver,
            self.seed,
            self.estimator,
            self.radius,
            self.radius_auto,
            self.shape,
            self.fit,
            self.spacing,
            self.spacing_auto,
            self.rotation,
            self.rotation_best,
            self.centre_auto,
            self.centre_x,
            self.centre_y,
            *(spin for spin, _ in self._spins.values()),
        ]
        blockers = [QtCore.QSignalBlocker(w) for w in widgets]
        try:
            self.name_edit.setText(scenario.name)
            self.profile.setCurrentText(scenario.profile)
            self.summary.setText(f"leader + {scenario.n_followers} followers")
            self.obstacles_summary.setText(obstacle_counts(scenario.obstacles))
            self.method.setCurrentText(scenario.method)
            self.solver.setCurrentText(scenario.solver)
            self.estimator.setCurrentText(scenario.estimator)
            self.seed.setValue(scenario.seed)
            for path, (spin, spec) in self._spins.items():
                spin.setValue(float(get_field(scenario, path)) * spec.scale)
            f = scenario.formation
            self.radius_auto.setChecked(f.radius is None)
            shown = (
                f.radius
                if f.radius is not None
                else auto_radius(scenario.n_followers, scenario.robot.radius)
            )
            self.radius.setValue(shown)
            self.radius.setEnabled(f.radius is not None)
            self.shape.setCurrentText(f.shape)
            self.fit.setCurrentText(f.fit)
            self.spacing_auto.setChecked(f.spacing is None)
            self.spacing.setValue(
                f.spacing if f.spacing is not None else auto_spacing(scenario.robot.radius)
            )
            self.spacing.setEnabled(f.spacing is not None)
            self.rotation.setValue(f.rotation_deg)
            self.rotation_best.setChecked(f.rotation == "best")
            self.centre_auto.setChecked(f.centre is None)
            cx, cy = f.centre if f.centre is not None else (scenario.leader.x, scenario.leader.y)
            self.centre_x.setValue(cx)
            self.centre_y.setValue(cy)
            self.centre_x.setEnabled(f.centre is not None)
            self.centre_y.setEnabled(f.centre is not None)
        finally:
            del blockers
        try:
            fitting_goals(scenario)
            self.formation_note.setText("")
        except FormationError as exc:
            self.formation_note.setText(str(exc))

    # ------------------------------------------------------------------ widgets → document

    def _checked(self, spin: CheckedSpinBox) -> bool:
        """False (and the refusal said, the field put back) when ``spin`` holds a value
        outside its range: nothing is clamped to fit."""
        if not spin.out_of_range():
            return True
        name = self._labels.get(spin, spin.objectName())
        where = f" ({spin.objectName()})" if spin.objectName() else ""
        self._refuse(
            f"{name}{where} = {spin.textFromValue(spin.value())}{spin.suffix()} is out of "
            f"range: it must be {spin.range_text()}"
        )
        return False

    def _on_spin_changed(self, spec: _Field, value: float) -> None:
        spin = self._spins[spec.path][0]
        if self._checked(spin):
            self._on_value(spec.path, float(value) / spec.scale, spec.path)

    def _on_value(self, path: str, value: Any, merge_key: str = "") -> None:
        current = self._document.scenario
        try:
            new = replace_field(current, path, value)
        except (TypeError, ValueError) as exc:
            self._refuse(str(exc))
            return
        self._apply(new, f"Set {path}", merge_key)

    def _on_profile_chosen(self, name: str) -> None:
        try:
            new = sc.apply_profile(self._document.scenario, name)
        except ScenarioError as exc:
            self._refuse(str(exc))
            return
        self._apply(new, f"Profile {name}")

    def _on_name_edited(self) -> None:
        self._on_value("name", self.name_edit.text().strip())

    def _on_radius_auto_toggled(self, auto: bool) -> None:
        value = None if auto else float(self.radius.value())
        self._on_value("formation.radius", value)

    def _on_shape_chosen(self, shape: str) -> None:
        current = self._document.scenario
        f = current.formation
        if shape != "points" or f.points is not None:
            self._on_value("formation.shape", shape)
            return
        # No points yet: start from the vertices on show, relative to the centre.
        try:
            goals = fitting_goals(current)
        except FormationError as exc:
            self._refuse(str(exc))
            return
        centre = f.centre if f.centre is not None else (current.leader.x, current.leader.y)
        turn = -np.radians(f.rotation_deg)
        rel = goals - np.asarray(centre)
        c, s = np.cos(turn), np.sin(turn)
        points = tuple(
            (round(float(c * x - s * y), 3), round(float(s * x + c * y), 3)) for x, y in rel
        )
        spec = dataclasses.replace(f, shape="points", points=points)
        new = dataclasses.replace(current, formation=spec)
        self._apply(new, "Set formation.shape")

    def _on_spacing_auto_toggled(self, auto: bool) -> None:
        value = None if auto else float(self.spacing.value())
        self._on_value("formation.spacing", value)

    def _on_centre_auto_toggled(self, auto: bool) -> None:
        value = None if auto else (float(self.centre_x.value()), float(self.centre_y.value()))
        self._on_value("formation.centre", value)

    def _on_centre_edited(self) -> None:
        if not (self._checked(self.centre_x) and self._checked(self.centre_y)):
            return
        centre = (float(self.centre_x.value()), float(self.centre_y.value()))
        self._on_value("formation.centre", centre, "formation.centre")

    def _on_randomise(self) -> None:
        self._randomise_in(None)

    def _randomise_in(self, arena: sc.Arena | None) -> None:
        """The Randomise group's layout, in ``arena`` (default: the scenario's)."""
        if not all(self._checked(s) for s in (self.random_n, self.random_spread, self.random_seed)):
            return
        rng = np.random.default_rng(int(round(self.random_seed.value())))
        base = self._document.scenario
        try:
            new = sc.random_scenario(
                int(round(self.random_n.value())),
                float(self.random_spread.value()),
                rng,
                base=base if arena is None else replace(base, arena=arena),
            )
        except ScenarioError as exc:
            self._refuse(str(exc))
            return
        self._apply(new, "Randomise")

    def _apply(self, new: Scenario, text: str, merge_key: str = "") -> None:
        try:
            self._document.apply(new, text, merge_key)
        except ScenarioError as exc:
            self._refuse(str(exc))
            return
        self.error.setText("")

    def _refuse(self, reason: str) -> None:
        self.error.setText(reason)
        self.message.emit(f"Refused: {reason}")
        self._on_scenario_changed(self._document.scenario)


def obstacle_counts(obstacles: tuple[Any, ...]) -> str:
    """``2 circles, 1 polygon`` (each kind where it first appears), or ``none``."""
    counts: dict[str, int] = {}
    for o in obstacles:
        counts[o.type] = counts.get(o.type, 0) + 1
    if not counts:
        return "none"
    return ", ".join(f"{k} {kind}{'s' if k > 1 else ''}" for kind, k in counts.items())


class RandomiseDialog(QtWidgets.QDialog):
    """Edit ▸ Randomise…: followers, spread and seed of a new random layout."""

    def __init__(
        self,
        settings: tuple[int, float, int],
        parent: QtWidgets.QWidget | None = None,
        *,
        arena: tuple[float, float] = (500.0, 500.0),
        robot_radius: float = 10.0,
        grow: bool = True,
    ):
        super().__init__(parent)
        self.setWindowTitle("Randomise the robots")
        n, spread, seed = settings
        self.n = QtWidgets.QSpinBox()
        self.n.setRange(1, MAX_RANDOM_FOLLOWERS)
        self.n.setValue(n)
        self.n.setToolTip("Number of followers.")
        self.spread = QtWidgets.QDoubleSpinBox()
        self.spread.setRange(20.0, 100000.0)
        self.spread.setSuffix(" cm")
        self.spread.setValue(spread)
        self.spread.setToolTip(
            "Side of the square the robots are scattered in (the paper: 100-200)."
        )
        self.seed = QtWidgets.QSpinBox()
        self.seed.setRange(0, 2**31 - 1)
        self.seed.setValue(seed)
        self.seed.setToolTip("Seed of the layout; the same seed gives the same layout.")
        self.grow = QtWidgets.QCheckBox("&Grow the arena and spread to fit")
        self.grow.setChecked(grow)
        self.grow.setToolTip(
            "Make the arena, and the spread, at least as large as the followers and their "
            "formation need (the paper's density of seven followers in a 150 square, the "
            "default polygon around the leader); they are never made smaller."
        )
        self.hint = QtWidgets.QLabel()
        self.hint.setWordWrap(True)
        form = QtWidgets.QFormLayout(self)
        form.addRow("&Followers", self.n)
        form.addRow("S&pread", self.spread)
        form.addRow("&Seed", self.seed)
        form.addRow(self.grow)
        form.addRow(self.hint)
        self._arena = arena
        self._robot_radius = robot_radius
        for w in (self.n, self.spread):
            w.valueChanged.connect(self._update_hint)
        self.grow.toggled.connect(self._update_hint)
        self._update_hint()
        buttons = QtWidgets.QDialogButtonBox(
            QtWidgets.QDialogButtonBox.StandardButton.Ok
            | QtWidgets.QDialogButtonBox.StandardButton.Cancel
        )
        buttons.button(QtWidgets.QDialogButtonBox.StandardButton.Ok).setText("Randomise")
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)
        self.n.setFocus()

    def values(self) -> tuple[int, float, int]:
        """(followers, spread, seed) as chosen."""
        return int(self.n.value()), float(self.spread.value()), int(self.seed.value())

    def _update_hint(self) -> None:
        spread, side = roomy_geometry(int(self.n.value()), self._robot_radius)
        w, h = self._arena
        if self.grow.isChecked():
            grown = [f"spread {spread:.0f} cm"] if spread > self.spread.value() else []
            if side > min(w, h):
                grown.append(f"arena {max(w, side):.0f} x {max(h, side):.0f} cm")
            text = f"Will use {' and '.join(grown)}." if grown else ""
        elif side > min(w, h) or spread > self.spread.value():
            text = (
                f"{int(self.n.value())} followers and their formation need about a "
                f"{side:.0f} cm arena and a {spread:.0f} cm spread."
            )
        else:
            text = ""
        self.hint.setText(text)
        self.hint.setVisible(bool(text))
