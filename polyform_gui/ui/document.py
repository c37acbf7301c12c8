"""The open document: a scenario, its file, an undo stack of scenarios, and the current run.

A `Scenario` is immutable, so an undoable edit is just the scenario before and after it;
undo puts the old one back. Views never change a scenario themselves: they call `apply` (or
one of the edit helpers) and redraw on `scenarioChanged`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

from polyform_gui.core import scenario as sc
from polyform_gui.core.obstacles import Obstacle
from polyform_gui.core.scenario import Pose, Scenario, ScenarioError

if TYPE_CHECKING:
    from polyform_gui.core.run import Run


class EditRefused(ValueError):
    """An edit that would give an invalid scenario; the document is unchanged.

    The text speaks of robots as the arena names them (L, F1, …), with lengths to one
    decimal: the scenario's messages name file fields (``followers[3]``) and echo the
    refused value in full, which is right for a file and noise under a dragged robot.
    """


def one_decimal(text: str) -> str:
    """``text`` with every number of two or more decimals written to one decimal."""
    import re

    return re.sub(r"-?\d+\.\d{2,}", lambda m: f"{float(m.group(0)):.1f}", text)


def robot_names(reason: str) -> str:
    """A scenario message in the arena's words: ``followers[3]`` → F4, ``leader`` → L,
    numbers to one decimal, no echo of the refused pose."""
    import re

    text = re.sub(r"followers\[(\d+)\](\.\w+)?", lambda m: f"F{int(m.group(1)) + 1}", reason)
    text = re.sub(r"\bleader(\.\w+)?\b", "L", text)
    text = re.sub(r"\s*\(got \(.*?\)\)$", "", text)
    text = re.sub(r"\s*\(got [^()]*\)$", "", text)
    return one_decimal(text)


class _ScenarioCommand(QUndoCommand):
    """Replace the document's scenario; undo restores the previous one."""

    _ids: dict[str, int] = {}

    def __init__(
        self, document: Document, before: Scenario, after: Scenario, text: str, merge_key: str
    ) -> None:
        super().__init__(text)
        self._document = document
        self.before = before
        self.after = after
        self._merge_key = merge_key

    def id(self) -> int:  # noqa: A003 - Qt's name
        if not self._merge_key:
            return -1
        return _ScenarioCommand._ids.setdefault(self._merge_key, len(_ScenarioCommand._ids) + 1)

    def mergeWith(self, other: QUndoCommand) -> bool:  # noqa: N802 - Qt's name
        if not isinstance(other, _ScenarioCommand) or other._merge_key != self._merge_key:
            return False
        self.after = other.after
        return True

    def redo(self) -> None:
        self._document._set_scenario(self.after)

    def undo(self) -> None:
        self._document._set_scenario(self.before)


class Document(QObject):
    """The open scenario, where it lives on disk, whether it is saved, and its last run."""

    scenarioChanged = Signal(object)
    pathChanged = Signal(object)
    modifiedChanged = Signal(bool)
    runChanged = Signal(object)
    replaced = Signal(object)  # a new document (File ▸ New, Open, a sample): the scenario

    def __init__(self, scenario: Scenario | None = None, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._scenario = scenario if scenario is not None else sc.default_scenario()
        self._path: Path | None = None
        self._title: str | None = None  # the name of an untitled document (a sample's)
        self._run: Run | None = None
        self.undo_stack = QUndoStack(self)
        self.undo_stack.cleanChanged.connect(self._on_clean_changed)

    # ------------------------------------------------------------------ state

    @property
    def scenario(self) -> Scenario:
        """The current scenario (edits change it through the undo stack; `new` and `open`
        replace it)."""
        return self._scenario

    @property
    def path(self) -> Path | None:
        """The scenario's file (opened from or last saved to); None while untitled."""
        return self._path

    @property
    def modified(self) -> bool:
        """Whether there are edits since the document was last opened or saved."""
        return not self.undo_stack.isClean()

    @property
    def run(self) -> Run | None:
        """The run of the current scenario, or None (cleared whenever the scenario changes)."""
        return self._run

    def display_name(self) -> str:
        """The file name; for a scenario never saved, the name it was opened under (a
        sample's, an experiment trial's), else "Untitled"."""
        if self._path is not None:
            return self._path.name
        return self._title or "Untitled"

    def set_run(self, run: Run | None) -> None:
        """Attach a run; it must have been computed from the current scenario."""
        if run is not None and run.scenario != self._scenario:
            raise ValueError("the run was computed from another scenario")
        self._run = run
        self.runChanged.emit(run)

    # ------------------------------------------------------------------ files

    def new(
        self,
        scenario: Scenario | None = None,
        path: str | os.PathLike[str] | None = None,
        *,
        title: str | None = None,
    ) -> None:
        """Start over with ``scenario`` (default: the built-in one), unmodified, with an
        empty undo stack; ``path`` is its file (None: untitled, shown as ``title`` or
        "Untitled")."""
        scenario = sc.default_scenario() if scenario is None else sc.validate(scenario)
        self._replace_all(scenario, None if path is None else Path(path), title)

    def open(self, path: str | os.PathLike[str]) -> None:
        """Load a scenario file; on `ScenarioError` nothing changes."""
        scenario = sc.load(path)
        self._replace_all(scenario, Path(path))

    def save(self, path: str | os.PathLike[str] | None = None) -> None:
        """Write the scenario (atomically) to ``path`` or its current file.

        Raises `OSError` or `ScenarioError`; on failure the document keeps its old path and
        modified state.
        """
        target = Path(path) if path is not None else self._path
        if target is None:
            raise ValueError("the document has no file yet; give a path")
        sc.save(self._scenario, target)
        self.undo_stack.setClean()
        if target != self._path:
            self._path = target
            self._title = None
            self.pathChanged.emit(target)

    def _replace_all(self, scenario: Scenario, path: Path | None, title: str | None = None) -> None:
        was_modified = self.modified
        self.undo_stack.clear()
        self._path = path
        self._title = title if path is None else None
        self._set_scenario(scenario)
        self.pathChanged.emit(path)
        if was_modified:
            self.modifiedChanged.emit(False)
        self.replaced.emit(scenario)

    # ------------------------------------------------------------------ edits

    def apply(self, new: Scenario, text: str, merge_key: str = "") -> None:
        """Make ``new`` the scenario as one undoable step named ``text``.

        ``new`` is validated first; an invalid one raises `ScenarioError` and changes
        nothing. Consecutive edits with the same non-empty ``merge_key`` (one spin box being
        stepped, say) merge into one undo step. An edit that changes nothing is ignored.
        """
        sc.validate(new)
        if new == self._scenario:
            return
        self.undo_stack.push(_ScenarioCommand(self, self._scenario, new, text, merge_key))

    def move_robot(self, index: int, pose: Pose, text: str | None = None) -> None:
        """Put robot ``index`` (0 = leader) at ``pose``; `EditRefused` if that is invalid."""
        name = "leader" if index == 0 else f"F{index}"
        self._edit(lambda s: s.with_robot(index, pose), text or f"Move {name}")

    def add_follower(self, pose: Pose) -> int:
        """Add a follower at ``pose`` and return its robot index; `EditRefused` if invalid."""
        self._edit(lambda s: s.with_follower_added(pose), "Add follower")
        return self._scenario.n_followers

    def remove_follower(self, index: int) -> None:
        """Remove follower ``index`` (1-based robot index); `EditRefused` if invalid."""
        if index == 0:
            raise EditRefused(
                "the leader cannot be deleted: it is the robot that scans, localises and "
                "supervises the followers, and the formation is placed around it"
            )
        if not 1 <= index <= self._scenario.n_followers:
            raise EditRefused(f"there is no follower F{index}")
        self._edit(lambda s: s.with_follower_removed(index), f"Delete F{index}")

    def add_obstacle(self, obstacle: Obstacle) -> int:
        """Add ``obstacle`` (drawn last, on top) and return its index; `EditRefused` if the
        scenario would be invalid (outside the arena, on a robot, a polygon not simple)."""
        self._edit(
            lambda s: sc.validate(replace(s, obstacles=(*s.obstacles, obstacle))),
            f"Add {obstacle.type}",
        )
        return len(self._scenario.obstacles) - 1

    def replace_obstacle(self, index: int, obstacle: Obstacle, text: str | None = None) -> None:
        """Put ``obstacle`` in place of obstacle ``index`` (a move); `EditRefused` if invalid."""
        self._check_obstacle(index)

        def make(s: Scenario) -> Scenario:
            obstacles = list(s.obstacles)
            obstacles[index] = obstacle
            return sc.validate(replace(s, obstacles=tuple(obstacles)))

        self._edit(make, text or f"Move {obstacle.type} {index + 1}")

    def remove_obstacle(self, index: int) -> None:
        """Delete obstacle ``index``; `EditRefused` if there is none."""
        self._check_obstacle(index)
        kind = self._scenario.obstacles[index].type

        def make(s: Scenario) -> Scenario:
            obstacles = list(s.obstacles)
            del obstacles[index]
            return sc.validate(replace(s, obstacles=tuple(obstacles)))

        self._edit(make, f"Delete {kind} {index + 1}")

    def set_formation_points(self, points: tuple[tuple[float, float], ...]) -> None:
        """Make the formation the ``points`` shape with these vertices (relative to the
        formation's centre, before its rotation), one per follower; `EditRefused` if the
        scenario would be invalid or its formation could not be set up."""
        from polyform_gui.core.formation import FormationError, fitting_goals

        def make(s: Scenario) -> Scenario:
            spec = replace(s.formation, shape="points", points=tuple(points))
            new = sc.validate(replace(s, formation=spec))
            try:
                fitting_goals(new)
            except FormationError as exc:
                raise EditRefused(robot_names(str(exc))) from None
            return new

        self._edit(make, "Draw formation points")

    def _check_obstacle(self, index: int) -> None:
        if not 0 <= index < len(self._scenario.obstacles):
            raise EditRefused(f"there is no obstacle {index + 1}")

    def _edit(self, make: Callable[[Scenario], Scenario], text: str) -> None:
        try:
            new = make(self._scenario)
        except ScenarioError as exc:
            raise EditRefused(robot_names(str(exc))) from None
        self.apply(new, text)

    # ------------------------------------------------------------------ internals

    def _set_scenario(self, scenario: Scenario) -> None:
        self._scenario = scenario
        if self._run is not None and self._run.scenario != scenario:
            self._run = None
            self.runChanged.emit(None)
        self.scenarioChanged.emit(scenario)

    def _on_clean_changed(self, clean: bool) -> None:
        self.modifiedChanged.emit(not clean)
