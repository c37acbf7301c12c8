"""Faults in interactive use: each gives a message and loses nothing."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from PySide6 import QtCore, QtGui

from polyform_gui.core.scenario import default_scenario, load, save


def _edited(window: object) -> object:
    doc = window.document
    doc.apply(dataclasses.replace(doc.scenario, seed=doc.scenario.seed + 5), "Set seed")
    return doc.scenario


@pytest.mark.parametrize("target", ["/proc/polyform-test.json", "/dev/full"])
def test_save_to_an_unwritable_or_full_place_keeps_the_edits(window, target) -> None:
    edited = _edited(window)
    window.ask_save_path = lambda title, name_filter, suggested: target
    assert not window.save_as()
    ((title, text),) = window.errors
    assert title == "Cannot save scenario" and target in text
    assert window.document.scenario == edited and window.document.modified
    assert window.document.path is None


def test_export_to_a_full_device_is_reported(window) -> None:
    assert not window.write_text_export(Path("/dev/full"), "x" * 100, "report")
    ((title, text),) = window.errors
    assert "/dev/full" in text and "space" in text.lower()
    window.errors.clear()
    assert not window.write_arena_picture(Path("/proc/polyform-arena.png"))
    assert "/proc" in window.errors[0][1]


def test_a_deleted_recent_file_gives_a_message(window, tmp_path) -> None:
    path = tmp_path / "gone.json"
    save(default_scenario(), path)
    assert window.open_path(path)
    path.unlink()
    before = window.document.scenario
    assert not window.open_path(str(path.resolve()))
    ((title, text),) = window.errors
    assert "gone.json" in text and "cannot read" in text
    assert window.document.scenario == before
    assert str(path.resolve()) in window.recent_files()  # kept: it may come back


def test_a_corrupt_settings_file_is_survived(qtbot, fresh_settings) -> None:
    from PySide6.QtCore import QSettings

    from polyform_gui.ui.main_window import MainWindow

    ini = Path(QSettings().fileName())
    ini.parent.mkdir(parents=True, exist_ok=True)
    # Binary junk, a half header, and values of the wrong types (a number where the
    # recent files' list should be, a number as the last folder, a short geometry).
    junk = b"\x00\xff[Gen\n[General]\nrecentFiles=7\nlastFolder=3.5\n"
    ini.write_bytes(junk + b"window\\geometry=12\n\xfe=\n")
    win = MainWindow()
    qtbot.addWidget(win)
    win.errors = []
    win.show_error = lambda title, text: win.errors.append((title, text))
    recent = win.recent_files()
    assert all(isinstance(f, str) for f in recent)
    assert Path(win.last_folder()).is_dir()
    for name in recent:  # whatever survived is just a file that cannot be opened
        assert not win.open_path(name)
    assert len(win.errors) == len(recent)
    win.document.undo_stack.setClean()
    win.close()


def _drop(window, path) -> None:
    """Drop ``path`` on the window as a file manager would."""
    mime = QtCore.QMimeData()
    mime.setUrls([QtCore.QUrl.fromLocalFile(str(path))])
    args = (
        QtCore.QPointF(5.0, 5.0),
        QtCore.Qt.DropAction.CopyAction,
        mime,
        QtCore.Qt.MouseButton.NoButton,
        QtCore.Qt.KeyboardModifier.NoModifier,
    )
    window.dropEvent(QtGui.QDropEvent(*args))


def test_a_folder_dropped_on_the_window_gives_a_message(window, tmp_path) -> None:
    folder = tmp_path / "scenarios"
    folder.mkdir()
    before = window.document.scenario
    _drop(window, folder)
    ((title, text),) = window.errors
    assert "scenarios" in text and "folder" in text
    assert window.document.scenario == before


def test_a_toml_scenario_can_be_dropped(window, tmp_path) -> None:
    src = tmp_path / "dropped.toml"
    save(dataclasses.replace(default_scenario(), seed=77), src)
    _drop(window, src)
    assert window.document.scenario == load(src)


def test_recent_files_of_the_wrong_type_are_dropped(window) -> None:
    from PySide6.QtCore import QSettings

    QSettings().setValue("recentFiles", 7)  # iterating an int would raise
    assert window.recent_files() == []
    QSettings().setValue("recentFiles", ["/a.json", 3, None, ""])
    assert window.recent_files() == ["/a.json"]
