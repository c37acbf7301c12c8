"""Opening, saving, recent files, the unsaved-changes prompt, drops, and exports."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
from pathlib import Path

import pytest
from PySide6 import QtCore, QtGui
from PySide6.QtCore import QSettings

from polyform_gui.core.scenario import default_scenario, load, save


def scenario_file(folder: Path, name: str = "five.json", seed: int = 3) -> Path:
    path = folder / name
    save(dataclasses.replace(default_scenario(), seed=seed, name=name), path)
    return path


def edit(window: object) -> None:
    doc = window.document
    doc.apply(dataclasses.replace(doc.scenario, seed=doc.scenario.seed + 1), "Set seed")


def test_open_then_save_as_round_trip(window: object, tmp_path: Path) -> None:
    src = scenario_file(tmp_path)
    assert window.open_path(src)
    assert window.document.scenario == load(src)
    assert window.windowTitle().startswith("five.json")
    edit(window)
    assert window.isWindowModified()
    target = tmp_path / "copy.json"
    window.ask_save_path = lambda title, name_filter, suggested: str(target)
    assert window.save_as()
    assert load(target) == window.document.scenario
    assert not window.document.modified and not window.isWindowModified()
    assert window.document.path == target
    assert window.recent_files()[:2] == [str(target.resolve()), str(src.resolve())]
    assert QSettings().value("lastFolder") == str(tmp_path.resolve())


def test_save_without_a_path_asks_for_one(window: object, tmp_path: Path) -> None:
    asked: list[str] = []

    def ask(title: str, name_filter: str, suggested: str) -> str:
        asked.append(suggested)
        return str(tmp_path / "new.json")

    window.ask_save_path = ask
    assert window.save()
    assert asked and asked[0].endswith(".json")
    assert (tmp_path / "new.json").is_file()


@pytest.mark.parametrize(
    ("content", "reason"),
    [
        ("{not json", "not valid JSON"),
        ('{"format": "polyform-scenario", "version": 1, "followers": []}', "followers"),
        ('{"format": "something-else"}', "format"),
    ],
)
def test_a_bad_file_is_reported_and_changes_nothing(
    window: object, tmp_path: Path, content: str, reason: str
) -> None:
    edit(window)
    before = window.document.scenario
    bad = tmp_path / "broken.json"
    bad.write_text(content, encoding="utf-8")
    assert not window.open_path(bad)
    assert window.document.scenario == before
    assert window.document.modified and window.document.path is None
    ((title, text),) = window.errors
    assert "broken.json" in text and reason in text
    assert window.recent_files() == []


def test_a_missing_file_is_reported(window: object, tmp_path: Path) -> None:
    assert not window.open_path(tmp_path / "nowhere.json")
    assert "nowhere.json" in window.errors[0][1]


def test_save_into_a_missing_folder_is_reported(window: object, tmp_path: Path) -> None:
    edit(window)
    window.ask_save_path = lambda *a: str(tmp_path / "no" / "such" / "x.json")
    assert not window.save_as()
    assert "x.json" in window.errors[0][1]
    assert window.document.modified and window.document.path is None


def test_recent_files_keep_eight_newest_first(window: object, tmp_path: Path) -> None:
    paths = [scenario_file(tmp_path, f"s{k}.json", seed=k) for k in range(10)]
    for p in paths:
        assert window.open_path(p)
    recent = window.recent_files()
    assert recent == [str(p.resolve()) for p in reversed(paths)][:8]
    actions = [a for a in window.recent_menu.actions() if a.text().startswith("&")]
    assert len(actions) == 8
    actions[3].trigger()
    assert window.document.path == paths[-4].resolve() or window.document.path == paths[-4]


@pytest.mark.parametrize(("answer", "proceeds"), [("cancel", False), ("discard", True)])
def test_unsaved_changes_prompt_on_new(window: object, answer: str, proceeds: bool) -> None:
    edit(window)
    edited = window.document.scenario
    asked: list[bool] = []
    window.ask_unsaved = lambda: asked.append(True) or answer
    assert window.new_document() is proceeds
    assert asked == [True]
    assert (window.document.scenario == default_scenario()) is proceeds
    assert (window.document.scenario == edited) is not proceeds


def test_unsaved_prompt_save_writes_then_opens(window: object, tmp_path: Path) -> None:
    edit(window)
    edited = window.document.scenario
    target = tmp_path / "kept.json"
    other = scenario_file(tmp_path, "other.json", seed=40)
    window.ask_unsaved = lambda: "save"
    window.ask_save_path = lambda *a: str(target)
    assert window.open_path(other)
    assert load(target) == edited
    assert window.document.scenario == load(other)


def test_no_prompt_when_nothing_changed(window: object) -> None:
    window.ask_unsaved = lambda: pytest.fail("asked without changes")
    assert window.new_document()


def test_close_can_be_cancelled(window: object) -> None:
    edit(window)
    window.ask_unsaved = lambda: "cancel"
    assert not window.close()
    assert window.isVisible()
    window.ask_unsaved = lambda: "discard"


def test_dropping_a_scenario_opens_it(window: object, tmp_path: Path) -> None:
    src = scenario_file(tmp_path, "dropped.json", seed=21)
    mime = QtCore.QMimeData()
    mime.setUrls([QtCore.QUrl.fromLocalFile(str(src))])
    pos = QtCore.QPointF(200.0, 200.0)
    action = QtCore.Qt.DropAction.CopyAction
    buttons, mods = QtCore.Qt.MouseButton.NoButton, QtCore.Qt.KeyboardModifier.NoModifier
    enter = QtGui.QDragEnterEvent(pos, action, mime, buttons, mods)
    window.dragEnterEvent(enter)
    assert enter.isAccepted()
    drop = QtGui.QDropEvent(pos, action, mime, buttons, mods)
    window.dropEvent(drop)
    assert window.document.scenario == load(src)


def test_dropping_something_else_is_ignored(window: object, tmp_path: Path) -> None:
    other = tmp_path / "notes.txt"
    other.write_text("hello", encoding="utf-8")
    mime = QtCore.QMimeData()
    mime.setUrls([QtCore.QUrl.fromLocalFile(str(other))])
    enter = QtGui.QDragEnterEvent(
        QtCore.QPointF(5.0, 5.0),
        QtCore.Qt.DropAction.CopyAction,
        mime,
        QtCore.Qt.MouseButton.NoButton,
        QtCore.Qt.KeyboardModifier.NoModifier,
    )
    window.dragEnterEvent(enter)
    assert not enter.isAccepted()


# ---------------------------------------------------------------------- exports


def test_arena_png_and_svg(window: object, tmp_path: Path) -> None:
    png, svg = tmp_path / "arena.png", tmp_path / "arena.svg"
    window.ask_save_path = lambda *a: str(png)
    assert window.export_png()
    image = QtGui.QImage(str(png))
    assert image.width() >= 1000 and image.height() >= 500
    window.ask_save_path = lambda *a: str(svg)
    assert window.export_svg()
    assert svg.read_text(encoding="utf-8").lstrip().startswith("<?xml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arena.png", "arena.svg", "settings"]


@pytest.mark.parametrize("kind", ["png", "svg"])
def test_arena_export_to_unwritable_place(window: object, tmp_path: Path, kind: str) -> None:
    # A "folder" that is a file cannot be written into, even with root's permissions.
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("x", encoding="utf-8")
    window.ask_save_path = lambda *a: str(blocker / f"arena.{kind}")
    assert not (window.export_png() if kind == "png" else window.export_svg())
    ((title, text),) = window.errors
    assert f"arena.{kind}" in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["not-a-folder", "settings"]


def test_text_export_needs_a_run(window: object, tmp_path: Path) -> None:
    window.ask_save_path = lambda *a: pytest.fail("asked for a path without a run")
    assert not window.export_report()
    assert "no run" in window.errors[0][1]


@pytest.fixture
def ran(window: object, qtbot: object) -> object:
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        assert window.run_all(play=False)
    return window


def test_report_and_csv_exports(ran: object, tmp_path: Path) -> None:
    window = ran
    report, followers, trajectory = (tmp_path / n for n in ("r.json", "f.csv", "t.csv"))
    window.ask_save_path = lambda *a: str(report)
    assert window.export_report()
    data = json.loads(report.read_text(encoding="utf-8"))
    assert data["format"] == "polyform-report"
    window.ask_save_path = lambda *a: str(followers)
    assert window.export_followers()
    rows = list(csv.DictReader(io.StringIO(followers.read_text(encoding="utf-8"))))
    assert len(rows) == window.document.scenario.n_followers
    window.ask_save_path = lambda *a: str(trajectory)
    assert window.export_trajectory()
    assert trajectory.read_text(encoding="utf-8").startswith("t,robot,x,y,theta")
    assert window.errors == []


def test_text_export_to_unwritable_place_writes_nothing(ran: object, tmp_path: Path) -> None:
    window = ran
    target = tmp_path / "missing-folder" / "r.json"
    window.ask_save_path = lambda *a: str(target)
    assert not window.export_report()
    assert "r.json" in window.errors[0][1]
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "settings") == []


def test_gui_report_is_byte_identical_to_the_cli(ran: object, tmp_path: Path, capsys) -> None:
    from polyform_gui import cli

    window = ran
    gui_report, cli_report = tmp_path / "gui.json", tmp_path / "cli.json"
    scenario_file = tmp_path / "s.json"
    save(window.document.scenario, scenario_file)
    window.ask_save_path = lambda *a: str(gui_report)
    assert window.export_report()
    assert cli.main(["run", str(scenario_file), "--json", str(cli_report)]) == 0
    assert gui_report.read_bytes() == cli_report.read_bytes()
