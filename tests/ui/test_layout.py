"""The window at any number of followers and on any screen: its minimum size, the saved
layout that does not fit, Reset layout."""

from __future__ import annotations

from PySide6 import QtCore, QtWidgets
from PySide6.QtCore import Qt

from polyform_gui.ui.main_window import MainWindow

SMALL_SCREEN = QtCore.QRect(0, 0, 1280, 720)
LARGE_SCREEN = QtCore.QRect(0, 0, 1920, 1080)


def test_a_100_follower_run_fits_1280_by_720(window, runs_at_scale, open_run) -> None:
    run7, run100 = runs_at_scale(7), runs_at_scale(100)
    open_run(window, run7)
    small = window.minimumSizeHint()
    docks7 = {d.objectName(): d.minimumSizeHint().width() for d in window.docks}
    open_run(window, run100)
    assert len(run100.followers) == 100
    hint = window.minimumSizeHint()
    assert hint.width() <= 1280 and hint.height() <= 720, hint
    # no dock gets wider with the number of followers (the permutation of 100 numbers,
    # the 101 x 101 matrices, 100 curves: each elides, wraps or scrolls)
    for dock in window.docks:
        assert dock.minimumSizeHint().width() <= docks7[dock.objectName()] + 4, dock.objectName()
    assert hint.width() <= small.width() + 4


def _fake_screen(monkeypatch, rect: QtCore.QRect) -> None:
    monkeypatch.setattr(MainWindow, "available_geometry", lambda self: QtCore.QRect(rect))


def test_a_layout_that_fits_is_remembered(qtbot, monkeypatch) -> None:
    _fake_screen(monkeypatch, LARGE_SCREEN)
    first = MainWindow()
    qtbot.addWidget(first)
    first.show()
    first.resize(1234, 700)
    first.matrices_dock.close()
    assert first.close()
    second = MainWindow()
    qtbot.addWidget(second)
    second.show()
    assert not second.matrices_dock.isVisible()  # the dock state came back
    assert second.layout_note == ""
    second.close()


def test_a_layout_that_does_not_fit_the_screen_is_not_restored(qtbot, monkeypatch) -> None:
    _fake_screen(monkeypatch, LARGE_SCREEN)
    first = MainWindow()
    qtbot.addWidget(first)
    first.show()
    # four docks side by side: a layout for a wide screen
    first.splitDockWidget(first.permutations_dock, first.matrices_dock, Qt.Orientation.Horizontal)
    first.splitDockWidget(first.matrices_dock, first.metrics_dock, Qt.Orientation.Horizontal)
    first.splitDockWidget(first.metrics_dock, first.inspector_dock, Qt.Orientation.Horizontal)
    first.layers_dock.close()
    QtWidgets.QApplication.processEvents()
    assert first.minimumSizeHint().width() > SMALL_SCREEN.width()
    assert first.close()
    _fake_screen(monkeypatch, SMALL_SCREEN)
    second = MainWindow()
    qtbot.addWidget(second)
    assert second.layout_note  # the status bar says why
    second.show()
    QtWidgets.QApplication.processEvents()
    assert second.minimumSizeHint().width() <= SMALL_SCREEN.width()
    assert second.width() <= SMALL_SCREEN.width() and second.height() <= SMALL_SCREEN.height()
    assert second.layers_dock.isVisible()  # the default layout, every dock shown
    assert second.tabifiedDockWidgets(second.permutations_dock) == [second.matrices_dock]
    QtWidgets.QApplication.processEvents()
    assert "did not fit" in second.statusBar().currentMessage()
    second.close()


def test_reset_layout_always_fits(window, monkeypatch) -> None:
    _fake_screen(monkeypatch, SMALL_SCREEN)
    window.splitDockWidget(
        window.permutations_dock, window.matrices_dock, Qt.Orientation.Horizontal
    )
    window.resize(1900, 1000)
    window.act_reset_layout.trigger()
    QtWidgets.QApplication.processEvents()
    assert window.fits_screen()
    assert window.width() <= SMALL_SCREEN.width() and window.height() <= SMALL_SCREEN.height()
    assert all(d.isVisible() for d in window.docks)


def test_no_stray_tab_bar_over_the_arena(window) -> None:
    """Two groups of tabbed docks in one area left Qt's spare tab bar drawn over the arena."""
    QtWidgets.QApplication.processEvents()
    window.hide_stray_tab_bars()
    arena = QtCore.QRect(window.arena.mapTo(window, QtCore.QPoint(0, 0)), window.arena.size())
    bars = [
        b for b in window.findChildren(QtWidgets.QTabBar) if b.parent() is window and b.isVisible()
    ]
    assert len(bars) == 3  # Scenario | Layers, Permutations | Matrices, Metrics | Inspector
    assert not any(b.geometry().intersects(arena) for b in bars)
