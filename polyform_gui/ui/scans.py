"""File > Open scans...: real LIDAR logs replayed in the window.

The logs are read and localised as `polyform replay` does (`core.replay.replay_steps`).
The window then shows them as a run: a scenario is built with the leader in the middle
of the arena, heading +x, and each localised follower where the leader's estimate puts
it (`core.replay.arena_poses`); followers the leader could not place are left out (there
is nowhere to put them), and the window says so. That scenario is simulated as usual, with
a noise-free LIDAR, so Assign, Plan and Execute work from the estimates (which vertex each
real follower gets, and how it would get there). Then the run's sweeps and localisation are
replaced by the real ones (`core.replay.placed_scans` and the replay's `Localization`,
moved into the arena), so Scan draws the real returns beam by beam and Localise the
leader's estimates from them. Real sweeps have no ground truth, so no estimate error is
shown for them.

Why this design: every phase view draws a `Run`, and a run of the estimated scene is what
Assign, Plan and Execute need, so nothing in the views has to know about logs; only the
parts with no truth (estimate errors) ask `core.replay.is_replayed`.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Generator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from PySide6 import QtWidgets

from polyform_gui.core import replay as rp
from polyform_gui.core import scenario as sc
from polyform_gui.core.formation import auto_radius
from polyform_gui.core.identification import Estimate, Localization
from polyform_gui.core.scenario import Pose, ScenarioError

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

LOG_FILTER = (
    "LIDAR logs (*.bag *.db3 *.mcap metadata.yaml *.csv *.json);;"
    "ROS bags (*.bag *.db3 *.mcap metadata.yaml);;RPLIDAR CSV (*.csv);;"
    "Polyform scan JSON (*.json);;All files (*)"
)
#: The smallest arena side, as the default scenario's.
MIN_SIDE = 500.0
#: Room left between the farthest robot or vertex and the arena's wall (cm).
MARGIN = 60.0


@dataclass(frozen=True)
class ScanRequest:
    """What File > Open scans asks for: the logs, the leader, the robots' radius (cm) and
    which complete sweep of each log (from 0)."""

    paths: tuple[str, ...]
    leader: str
    radius: float = 10.0
    sweep: int = 0


@dataclass(frozen=True, eq=False)
class Replayed:
    """A replay shown as a run. ``kept[i]`` is the replay's robot index of the scenario's
    robot i (0, the leader, first); ``left_out`` the followers not localised."""

    replay: rp.Replay
    scenario: sc.Scenario
    run: Run
    kept: tuple[int, ...]
    left_out: tuple[rp.FollowerPose, ...]
    files: tuple[str, ...]
    leader_pose: tuple[float, float, float]

    @property
    def title(self) -> str:
        """The document's name: "replayed from" the logs' names."""
        return "replayed from " + ", ".join(Path(f).name for f in self.files)

    def source_of(self, robot: int) -> str:
        """The log source (topic, file) of the scenario's robot ``robot`` (0 = leader)."""
        return self.replay.scans.sources[self.kept[robot]]

    def summary(self) -> str:
        """One line for the status bar: what was localised, who was left out and why."""
        n = len(self.replay.followers)
        names = ", ".join(
            f"{'L' if i == 0 else f'F{i}'} {self.source_of(i)}" for i in range(len(self.kept))
        )
        text = (
            f"Replayed {self.replay.scans.sources[0]} and {n} follower log(s): "
            f"{len(self.kept) - 1} of {n} localised ({names})."
        )
        for f in self.left_out:
            text += f" Left out {f.source}: {f.reason}."
        return text


def leader_pose(side: float) -> tuple[float, float, float]:
    """Where the leader stands in an arena of ``side``: the middle, heading +x (so the
    leader's frame is the arena's, moved)."""
    return (side / 2.0, side / 2.0, 0.0)


def replayed_scenario(
    rep: rp.Replay, name: str = ""
) -> tuple[sc.Scenario, tuple[int, ...], tuple[float, float, float]]:
    """The scenario of a replay: its localised followers where the leader puts them, in a
    square arena big enough for them and the default polygon around the leader; the
    replay's robot index of each scenario robot; the leader's pose.

    `ScenarioError` when no follower was localised (or the estimates overlap)."""
    kept = (0, *(j for j, f in enumerate(rep.followers, start=1) if f.localised))
    n = len(kept) - 1
    r = rep.radius
    if n == 0:
        why = "; ".join(f"{f.source}: {f.reason}" for f in rep.followers)
        raise ScenarioError("followers", 0, f"no follower could be localised ({why})")
    rel = rp.arena_poses(rep)[list(kept)]  # the leader at the origin
    extent = max(float(np.max(np.abs(rel[:, :2]))), auto_radius(n, r))
    side = max(MIN_SIDE, math.ceil(2.0 * (extent + r) + 2.0 * MARGIN))
    lp = leader_pose(side)
    poses = rp.arena_poses(rep, lp)[list(kept)]
    base = sc.default_scenario()
    scenario = dataclasses.replace(
        base,
        leader=Pose(*lp),
        followers=tuple(Pose(float(x), float(y), float(t)) for x, y, t in poses[1:]),
        arena=sc.Arena(float(side), float(side)),
        robot=dataclasses.replace(base.robot, radius=float(r)),
        # noise-free, so the simulated estimates the assignment starts from are the replay's
        lidar=dataclasses.replace(base.lidar, noise_frac=0.0, dropout=0.0),
        estimator=rep.estimator,
        name=name,
    )
    return sc.validate(scenario), kept, lp


def arena_localization(
    rep: rp.Replay, kept: Sequence[int], pose: tuple[float, float, float]
) -> Localization:
    """The replay's localisation for the robots ``kept``, with the estimates moved from
    the leader's frame into the arena (the leader at ``pose``) and the relays renumbered."""
    loc = rep.localization
    placed = rp.arena_poses(rep, pose)
    index = {j: i for i, j in enumerate(kept)}
    estimates: list[Estimate | None] = []
    for j in kept[1:]:
        e = loc.estimates[j - 1]
        assert e is not None  # kept holds the localised followers only
        x, y, t = (float(v) for v in placed[j])
        via = None if e.via is None else index.get(e.via)
        estimates.append(Estimate(x, y, t, e.how, via, e.residual))
    ix = np.ix_(list(kept), list(kept))
    return Localization(
        estimates=tuple(estimates),
        A=np.asarray(loc.A)[ix].copy(),
        B=np.asarray(loc.B)[ix].copy(),
        clusters=tuple(loc.clusters[j] for j in kept),
    )


def replayed_run(
    run: Run, rep: rp.Replay, kept: Sequence[int], pose: tuple[float, float, float]
) -> Run:
    """``run`` (of `replayed_scenario`) with the real sweeps and the replay's localisation."""
    scans = rp.placed_scans(rep, pose)
    return dataclasses.replace(
        run,
        scans=tuple(scans[j] for j in kept),
        localization=arena_localization(rep, kept, pose),
    )


def replay_document_steps(
    request: ScanRequest,
) -> Generator[tuple[str, float], None, Replayed | str]:
    """Read, localise and simulate ``request`` as the window's long work: yields
    ``(phase, share)``, returns the `Replayed`, or the one-line reason a log was refused."""
    from polyform_gui.core.simulation import simulate_steps

    try:
        steps = rp.replay_steps(
            list(request.paths), request.leader, request.radius, sweep=request.sweep
        )
        while True:
            try:
                phase, share = next(steps)
            except StopIteration as done:
                rep: rp.Replay = done.value
                break
            if phase == "read":
                yield ("reading logs", 0.4 * share)
            else:
                yield ("localising", 0.4)
        files = tuple(dict.fromkeys(request.paths))
        scenario, kept, pose = replayed_scenario(
            rep, "replayed from " + ", ".join(Path(f).name for f in files)
        )
    except (rp.ScanError, ScenarioError) as exc:
        return str(exc)
    sim = simulate_steps(scenario)
    while True:
        try:
            phase, share = next(sim)
        except StopIteration as done:
            run: Run = done.value
            break
        yield (f"simulating: {phase}", 0.5 + 0.5 * share if math.isfinite(share) else 0.5)
    left_out = tuple(f for f in rep.followers if not f.localised)
    return Replayed(rep, scenario, replayed_run(run, rep, kept, pose), kept, left_out, files, pose)


# --------------------------------------------------------------------------- the dialog


def list_sources(paths: Sequence[str]) -> tuple[list[str], str]:
    """The robots' source names of ``paths`` as `core.replay.read_logs` names them, for
    the leader's combo, and the first problem found ("" if none). A bag is read as far as
    its first message of each topic; a CSV is one robot and is not read here."""
    streams: list[rp.Stream] = []
    problem = ""
    for p in paths:
        try:
            kind = rp.log_kind(p)
            if kind == "csv":
                streams.append(rp.Stream(file=p, name="", sweeps=()))
            elif kind == "bag":
                streams += rp.read_bag(p, max_sweeps=1)
            else:
                streams += rp.read_scans_json(p)
        except rp.ScanError as exc:
            problem = problem or str(exc)
    return [s.source for s in rp.label_streams(streams)], problem


class OpenScansDialog(QtWidgets.QDialog):
    """Pick the logs, the leader among the robots they hold, the radius and the sweep."""

    def __init__(
        self, parent: QtWidgets.QWidget | None = None, *, folder: str = "", radius: float = 10.0
    ) -> None:
        super().__init__(parent)
        self.setWindowTitle("Open scans")
        self._folder = folder
        layout = QtWidgets.QVBoxLayout(self)
        intro = QtWidgets.QLabel(
            "One log per robot, or one log with a topic per robot: ROS 1 or ROS 2 bags "
            "(sensor_msgs/LaserScan), RPLIDAR CSV logs, Polyform scan JSON."
        )
        intro.setWordWrap(True)
        layout.addWidget(intro)
        self.logs = QtWidgets.QListWidget()
        self.logs.setSelectionMode(QtWidgets.QAbstractItemView.SelectionMode.ExtendedSelection)
        layout.addWidget(self.logs)
        buttons = QtWidgets.QHBoxLayout()
        self.add_files = QtWidgets.QPushButton("Add &files…")
        self.add_folder = QtWidgets.QPushButton("Add bag f&older…")
        self.remove = QtWidgets.QPushButton("&Remove")
        for b in (self.add_files, self.add_folder, self.remove):
            buttons.addWidget(b)
        buttons.addStretch(1)
        layout.addLayout(buttons)
        form = QtWidgets.QFormLayout()
        self.leader = QtWidgets.QComboBox()
        self.leader.setToolTip("The robot whose sweep localises the others.")
        self.radius = QtWidgets.QDoubleSpinBox()
        self.radius.setRange(1.0, 200.0)
        self.radius.setDecimals(1)
        self.radius.setSuffix(" cm")
        self.radius.setValue(radius)
        self.radius.setToolTip("Every robot's radius: the size of disc the leader looks for.")
        self.sweep = QtWidgets.QSpinBox()
        self.sweep.setRange(0, 1_000_000)
        self.sweep.setToolTip("Which complete sweep of each log, counting from 0.")
        form.addRow("&Leader:", self.leader)
        form.addRow("Robot &radius:", self.radius)
        form.addRow("&Sweep:", self.sweep)
        layout.addLayout(form)
        self.problem = QtWidgets.QLabel("")
        self.problem.setWordWrap(True)
        self.problem.setStyleSheet("color: #b00020;")
        layout.addWidget(self.problem)
        box = QtWidgets.QDialogButtonBox(
            QtWidgets.QDialogButtonBox.StandardButton.Open
            | QtWidgets.QDialogButtonBox.StandardButton.Cancel
        )
        self.open_button = box.button(QtWidgets.QDialogButtonBox.StandardButton.Open)
        box.accepted.connect(self.accept)
        box.rejected.connect(self.reject)
        layout.addWidget(box)
        self.add_files.clicked.connect(self._on_add_files)
        self.add_folder.clicked.connect(self._on_add_folder)
        self.remove.clicked.connect(self._on_remove)
        self.resize(560, 420)
        self._refresh()

    def paths(self) -> list[str]:
        """The log files in the list, in the order shown."""
        return [self.logs.item(i).text() for i in range(self.logs.count())]

    def add_paths(self, paths: Sequence[str | os.PathLike[str]]) -> None:
        """Add logs to the list (each once) and read the robots they hold."""
        have = set(self.paths())
        for p in paths:
            name = os.fspath(p)
            if name and name not in have:
                self.logs.addItem(name)
                have.add(name)
        self._refresh()

    def request(self) -> ScanRequest | None:
        """What the dialog asks for, or None while it names no log or no leader."""
        paths = self.paths()
        leader = self.leader.currentText()
        if not paths or not leader:
            return None
        return ScanRequest(tuple(paths), leader, float(self.radius.value()), self.sweep.value())

    def _on_add_files(self) -> None:
        names, _ = QtWidgets.QFileDialog.getOpenFileNames(
            self, "Add LIDAR logs", self._folder, LOG_FILTER
        )
        if names:
            self._folder = str(Path(names[0]).parent)
            self.add_paths(names)

    def _on_add_folder(self) -> None:
        name = QtWidgets.QFileDialog.getExistingDirectory(self, "Add a ROS 2 bag", self._folder)
        if name:
            self._folder = str(Path(name).parent)
            self.add_paths([name])

    def _on_remove(self) -> None:
        for item in self.logs.selectedItems():
            self.logs.takeItem(self.logs.row(item))
        self._refresh()

    def _refresh(self) -> None:
        previous = self.leader.currentText()
        sources, problem = list_sources(self.paths())
        self.leader.clear()
        self.leader.addItems(sources)
        # the one asked for before, else a robot named "leader", else the first
        pick = previous if previous in sources else ""
        if not pick:
            pick = next((s for s in sources if "leader" in s.lower()), "")
        if pick:
            self.leader.setCurrentText(pick)
        self.problem.setText(problem)
        self.remove.setEnabled(self.logs.count() > 0)
        self.open_button.setEnabled(len(sources) >= 2 and not problem)


# --------------------------------------------------------------------------- the window


class ScanCommands:
    """File > Open scans of the main window (a mixin of `MainWindow`)."""

    document: Any
    runner: Any
    statusBar: Any
    replayed: Replayed | None = None
    replay_label: QtWidgets.QLabel
    _replacing: sc.Scenario | None = None  # the scenario an Open scans under way replaces

    # the window's, from FileCommands, PhaseCommands and MainWindow (annotations only,
    # so that they do not shadow them)
    confirm_discard: Callable[[], bool]
    show_error: Callable[[str, str], None]
    last_folder: Callable[[], str]
    show_phase: Callable[..., None]
    _on_message: Callable[[str], None]

    def _build_replay_label(self) -> None:
        self.replay_label = QtWidgets.QLabel("")
        self.replay_label.setStyleSheet("color: #8a5a00; padding: 0 6px;")
        self.replay_label.hide()
        self.statusBar().addPermanentWidget(self.replay_label)
        self.document.runChanged.connect(self._update_replay_label)

    def open_scans_dialog(self) -> bool:
        """File > Open scans: ask for the logs, then replay them in the background."""
        if not self.confirm_discard():
            return False
        request = self.ask_open_scans()
        if request is None:
            return False
        return self.open_scans(
            request.paths,
            request.leader,
            radius=request.radius,
            sweep=request.sweep,
            confirmed=True,
        )

    def ask_open_scans(self) -> ScanRequest | None:
        """The logs, leader, radius and sweep to open, or None (tests replace this)."""
        dialog = OpenScansDialog(
            self,  # type: ignore[arg-type]
            folder=self.last_folder(),
            radius=float(self.document.scenario.robot.radius),
        )
        ok = dialog.exec() == QtWidgets.QDialog.DialogCode.Accepted
        request = dialog.request()
        dialog.deleteLater()
        return request if ok else None

    def open_scans(
        self,
        paths: Sequence[str | os.PathLike[str]],
        leader: str,
        *,
        radius: float = 10.0,
        sweep: int = 0,
        confirmed: bool = False,
    ) -> bool:
        """Replay ``paths`` with ``leader`` on the window's worker (progress, Esc cancels);
        the document is replaced once it is done. False if it did not start."""
        if not confirmed and not self.confirm_discard():
            return False
        request = ScanRequest(tuple(os.fspath(p) for p in paths), leader, float(radius), sweep)
        started = bool(self.runner.replay(lambda: replay_document_steps(request)))
        if started:  # the scenario the user agreed to replace
            self._replacing = self.document.scenario
        return started

    def _on_replay_finished(self, result: object) -> None:
        if isinstance(result, str):
            self.show_error("Cannot open scans", result)
            self._on_message(f"Cannot open scans: {result}")
            return
        assert isinstance(result, Replayed)
        edited = self.document.scenario is not self._replacing
        if edited and self.document.modified and not self.confirm_discard():  # while reading
            self._on_message("The replayed scans were not opened; the scenario is unchanged.")
            return
        self.replayed = result
        self.document.new(result.scenario, None, title=result.title)
        self.document.set_run(result.run)
        self.show_phase("localise")
        self._on_message(result.summary())

    def _update_replay_label(self, run: object) -> None:
        rep = self.replayed
        shown = rep is not None and run is rep.run
        if shown and rep is not None:
            self.replay_label.setText(f"{rep.title}: real sweeps, no ground truth")
            self.replay_label.setToolTip(rep.summary())
        self.replay_label.setVisible(shown)
        if not shown and run is not None:
            self.replayed = None
