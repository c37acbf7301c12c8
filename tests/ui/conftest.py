"""UI test set-up: settings isolated per test, the application named as the app names it."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from PySide6.QtCore import QSettings  # noqa: E402

from polyform_gui.ui.app import set_application_names  # noqa: E402


@pytest.fixture(autouse=True)
def _every_test_collects_on_the_gui_thread(gui_thread_gc: None) -> None:
    """`gui_thread_gc` (tests/conftest.py) for every UI test."""


@pytest.fixture(autouse=True)
def fresh_settings(tmp_path: Path) -> Iterator[Path]:
    """Point QSettings at a per-test folder so nothing leaks between tests or to the user."""
    folder = tmp_path / "settings"
    folder.mkdir()
    QSettings.setDefaultFormat(QSettings.Format.IniFormat)
    QSettings.setPath(QSettings.Format.IniFormat, QSettings.Scope.UserScope, str(folder))
    set_application_names()
    yield folder
    QSettings().clear()


def send_mouse(
    widget: object,
    kind: str,
    pos: object,
    button: object = None,
    buttons: object = None,
    modifiers: object = None,
) -> None:
    """Deliver one mouse event straight to ``widget`` (press, move or release).

    pytest-qt's helpers do not carry the held buttons on moves, which pyqtgraph needs to
    see a drag, so the event is built here.
    """
    from PySide6 import QtCore, QtGui, QtWidgets

    qt = QtCore.Qt
    types = {
        "press": QtCore.QEvent.Type.MouseButtonPress,
        "move": QtCore.QEvent.Type.MouseMove,
        "release": QtCore.QEvent.Type.MouseButtonRelease,
    }
    button = qt.MouseButton.LeftButton if button is None else button
    if buttons is None:
        buttons = qt.MouseButton.NoButton if kind == "release" else button
    if kind == "move":
        button = qt.MouseButton.NoButton
    modifiers = qt.KeyboardModifier.NoModifier if modifiers is None else modifiers
    local = QtCore.QPointF(pos)
    global_pos = QtCore.QPointF(widget.mapToGlobal(pos))
    event = QtGui.QMouseEvent(types[kind], local, global_pos, button, buttons, modifiers)
    QtWidgets.QApplication.sendEvent(widget, event)


class ArenaMouse:
    """Click and drag on an `ArenaView` at arena (data) coordinates."""

    def __init__(self, view: object, qtbot: object) -> None:
        self.view = view
        self.qtbot = qtbot

    def pixel(self, x: float, y: float) -> object:
        """Data → scene (the view box's mapViewToScene) → viewport pixels."""
        from PySide6 import QtCore

        scene = self.view.view_box.mapViewToScene(QtCore.QPointF(x, y))
        return self.view.mapFromScene(scene)

    def _settle(self) -> None:
        # pyqtgraph drops mouse moves that come faster than its rate limit.
        self.view.scene()._lastMoveEventTime = 0
        self.qtbot.wait(5)

    def click(self, x: float, y: float, modifiers: object = None) -> None:
        port = self.view.viewport()
        p = self.pixel(x, y)
        self._settle()
        send_mouse(port, "move", p, buttons=_no_button(), modifiers=modifiers)
        send_mouse(port, "press", p, modifiers=modifiers)
        send_mouse(port, "release", p, modifiers=modifiers)
        self.qtbot.wait(5)

    def drag(
        self,
        start: tuple[float, float],
        end: tuple[float, float],
        modifiers: object = None,
        steps: int = 6,
    ) -> None:
        port = self.view.viewport()
        self._settle()
        send_mouse(port, "move", self.pixel(*start), buttons=_no_button(), modifiers=modifiers)
        send_mouse(port, "press", self.pixel(*start), modifiers=modifiers)
        for k in range(1, steps + 1):
            f = k / steps
            x = start[0] + f * (end[0] - start[0])
            y = start[1] + f * (end[1] - start[1])
            self._settle()
            send_mouse(port, "move", self.pixel(x, y), modifiers=modifiers)
        send_mouse(port, "release", self.pixel(*end), modifiers=modifiers)
        self.qtbot.wait(5)


def _no_button() -> object:
    from PySide6.QtCore import Qt

    return Qt.MouseButton.NoButton


@pytest.fixture
def window(qtbot: object) -> Iterator[object]:
    """A shown main window with the built-in scenario; closed without prompts at the end."""
    import pyqtgraph as pg

    from polyform_gui.ui.main_window import MainWindow

    pg.setConfigOptions(antialias=True, background="w", foreground="k")
    win = MainWindow()
    win.errors = []
    win.show_error = lambda title, text: win.errors.append((title, text))
    win.ask_unsaved = lambda: "discard"  # tests of the prompt replace this again
    qtbot.addWidget(win)
    win.resize(1400, 900)
    win.show()
    qtbot.waitExposed(win)
    yield win
    win.task.wait()


@pytest.fixture
def arena_mouse(window: object, qtbot: object) -> ArenaMouse:
    return ArenaMouse(window.arena, qtbot)


def scale_run(n: int, seed: int = 7) -> object:
    """A real run of ``n`` followers at the density of benchmarks/scale.py, kept short
    (4-degree LIDAR steps, a 1 s time limit): what the window shows at that size without
    the minutes of a full 100-follower run."""
    import dataclasses
    import math

    import numpy as np

    from polyform_gui.core import scenario as sc
    from polyform_gui.core.formation import auto_radius
    from polyform_gui.core.simulation import simulate

    spread = 150.0 * math.sqrt((n + 1) / 8.0)
    side = max(500.0, 2.0 * (auto_radius(n, 10.0) + spread / 2.0) + 60.0)
    base = sc.Scenario(arena=sc.Arena(side, side), solver="exact")
    s = sc.random_scenario(n, spread, np.random.default_rng(seed), base=base)
    s = dataclasses.replace(
        s,
        motion=dataclasses.replace(s.motion, time_limit=1.0),
        lidar=dataclasses.replace(s.lidar, step_deg=4.0),
    )
    return simulate(s)


_RUNS: dict[int, object] = {}


@pytest.fixture
def runs_at_scale() -> object:
    """``runs_at_scale(n)``: `scale_run(n)`, simulated once per test session."""

    def get(n: int) -> object:
        if n not in _RUNS:
            _RUNS[n] = scale_run(n)
        return _RUNS[n]

    return get


@pytest.fixture
def open_run() -> object:
    """``open_run(window, run, phase="execute")``: show ``run`` in ``window`` as if it had
    just been simulated there."""

    def show(window: object, run: object, phase: str = "execute") -> None:
        from PySide6 import QtWidgets

        window.document.new(run.scenario)
        window.document.set_run(run)
        window.show_phase(phase)
        for _ in range(3):
            QtWidgets.QApplication.processEvents()

    return show
