"""The document: undoable edits of immutable scenarios, files, and the run going stale."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from PySide6.QtCore import QSettings

from polyform_gui.core.scenario import Pose, ScenarioError, default_scenario, load, save
from polyform_gui.ui.document import Document, EditRefused


class FakeRun:
    """Just enough of a Run for the document: the scenario it was computed from."""

    def __init__(self, scenario: object) -> None:
        self.scenario = scenario


def test_settings_are_isolated(fresh_settings: Path) -> None:
    s = QSettings()
    s.setValue("probe", 1)
    s.sync()
    assert Path(s.fileName()).is_relative_to(fresh_settings)


def test_apply_undo_redo_restores_each_scenario(qtbot: object) -> None:
    doc = Document()
    first = doc.scenario
    second = dataclasses.replace(first, seed=7)
    seen: list[object] = []
    doc.scenarioChanged.connect(seen.append)
    with qtbot.waitSignal(doc.modifiedChanged) as blocker:
        doc.apply(second, "Set seed")
    assert blocker.args == [True]
    assert doc.scenario == second and doc.modified
    doc.undo_stack.undo()
    assert doc.scenario == first and not doc.modified
    doc.undo_stack.redo()
    assert doc.scenario == second
    assert seen == [second, first, second]


def test_invalid_apply_changes_nothing() -> None:
    doc = Document()
    before = doc.scenario
    bad = dataclasses.replace(before, seed=-1)
    with pytest.raises(ScenarioError, match="seed"):
        doc.apply(bad, "bad")
    assert doc.scenario is before
    assert doc.undo_stack.count() == 0


def test_no_op_edit_is_not_recorded() -> None:
    doc = Document()
    doc.apply(doc.scenario, "nothing")
    assert doc.undo_stack.count() == 0


def test_merge_key_merges_consecutive_edits() -> None:
    doc = Document()
    first = doc.scenario
    for seed in (1, 2, 3):
        doc.apply(dataclasses.replace(doc.scenario, seed=seed), "Set seed", "seed")
    assert doc.undo_stack.count() == 1
    doc.undo_stack.undo()
    assert doc.scenario == first


def test_edit_helpers_refuse_without_change() -> None:
    doc = Document()
    before = doc.scenario
    leader = before.leader
    with pytest.raises(EditRefused, match="overlaps"):
        doc.move_robot(1, Pose(leader.x + 5.0, leader.y, 0.0))
    with pytest.raises(EditRefused, match="outside the arena"):
        doc.add_follower(Pose(-50.0, 20.0, 0.0))
    with pytest.raises(EditRefused, match="leader"):
        doc.remove_follower(0)
    assert doc.scenario is before
    assert doc.undo_stack.count() == 0


def test_edit_helpers_apply_and_undo() -> None:
    doc = Document()
    s0 = doc.scenario
    doc.move_robot(2, Pose(400.0, 400.0, 1.0))
    assert doc.scenario.followers[1] == Pose(400.0, 400.0, 1.0)
    index = doc.add_follower(Pose(60.0, 60.0, 0.5))
    assert index == s0.n_followers + 1
    doc.remove_follower(1)
    assert doc.scenario.n_followers == s0.n_followers
    assert doc.scenario.followers[0] == s0.followers[1].__class__(400.0, 400.0, 1.0)
    for _ in range(3):
        doc.undo_stack.undo()
    assert doc.scenario == s0


def test_run_is_cleared_when_the_scenario_changes(qtbot: object) -> None:
    doc = Document()
    run = FakeRun(doc.scenario)
    doc.set_run(run)  # type: ignore[arg-type]
    assert doc.run is run
    with qtbot.waitSignal(doc.runChanged) as blocker:
        doc.apply(dataclasses.replace(doc.scenario, seed=3), "Set seed")
    assert blocker.args == [None]
    assert doc.run is None


def test_a_run_of_another_scenario_is_refused() -> None:
    doc = Document()
    with pytest.raises(ValueError, match="another scenario"):
        doc.set_run(FakeRun(dataclasses.replace(doc.scenario, seed=9)))  # type: ignore[arg-type]


def test_save_and_open_round_trip(tmp_path: Path, qtbot: object) -> None:
    doc = Document()
    doc.apply(dataclasses.replace(doc.scenario, seed=11, name="saved"), "edit")
    target = tmp_path / "a.json"
    with qtbot.waitSignal(doc.pathChanged):
        doc.save(target)
    assert not doc.modified and doc.path == target
    assert load(target) == doc.scenario
    other = Document()
    other.open(target)
    assert other.scenario == doc.scenario and other.path == target and not other.modified
    assert other.undo_stack.count() == 0


def test_open_bad_file_leaves_everything(tmp_path: Path) -> None:
    doc = Document()
    doc.apply(dataclasses.replace(doc.scenario, seed=5), "edit")
    before = doc.scenario
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(ScenarioError, match="bad.json"):
        doc.open(bad)
    assert doc.scenario is before and doc.modified and doc.path is None


def test_save_to_unwritable_folder_keeps_state(tmp_path: Path) -> None:
    doc = Document()
    doc.apply(dataclasses.replace(doc.scenario, seed=5), "edit")
    with pytest.raises(OSError):
        doc.save(tmp_path / "missing" / "x.json")
    assert doc.modified and doc.path is None


def test_new_resets_to_default(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    save(dataclasses.replace(default_scenario(), seed=4), path)
    doc = Document()
    doc.open(path)
    doc.apply(dataclasses.replace(doc.scenario, seed=8), "edit")
    doc.new()
    assert doc.scenario == default_scenario()
    assert doc.path is None and not doc.modified and doc.undo_stack.count() == 0
