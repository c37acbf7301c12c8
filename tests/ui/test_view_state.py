"""The view-state model: panels write to it, the arena and the panels follow it."""

from __future__ import annotations

import numpy as np
import pytest

from polyform_gui.core.scenario import default_scenario
from polyform_gui.core.simulation import simulate
from polyform_gui.ui.view_state import ViewState


def test_setters_emit_once_per_real_change(qtbot) -> None:
    view = ViewState()
    seen: list[tuple[str, object]] = []
    view.phaseChanged.connect(lambda p: seen.append(("phase", p)))
    view.timeChanged.connect(lambda t: seen.append(("time", t)))
    view.candidateChanged.connect(lambda c: seen.append(("candidate", c)))
    view.selectionChanged.connect(lambda i: seen.append(("selection", i)))
    view.set_phase("plan")
    view.set_phase("plan")
    view.set_time(1.5)
    view.set_time(1.5)
    view.set_candidate([2, 0, 1])
    view.set_candidate((2, 0, 1))
    view.set_selection(3)
    assert seen == [("phase", "plan"), ("time", 1.5), ("candidate", (2, 0, 1)), ("selection", 3)]
    with pytest.raises(ValueError, match="unknown phase 'fly'"):
        view.set_phase("fly")
    run = simulate(default_scenario())
    view.reset(run)
    assert view.candidate is None and view.time == float(run.times[0])
    assert view.sweep == (None, len(run.scans[0].ranges)) and view.phase == "plan"
    view.reset(None)
    assert view.phase is None and view.selection == 3  # the selection is the scenario's


@pytest.fixture
def ran(window, qtbot):
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        assert window.run_all(play=False)
    return window


def test_panels_write_the_model_and_the_arena_follows(ran) -> None:
    window, run = ran, ran.document.run
    view = window.view
    # The playback's time goes through the model to the robots.
    t = float(run.times[len(run.times) // 3])
    window.show_time(t)
    assert view.time == t
    np.testing.assert_allclose(window.robots_layer.poses, run.pose_at(t))
    # The model's time moves the arena without the playback panel being asked.
    view.set_time(float(run.times[-1]))
    np.testing.assert_allclose(window.robots_layer.poses, run.trajectory[-1])
    # The permutation explorer's candidate is the model's, and the lines follow it.
    window.show_phase("assign")
    window.permutation_panel.set_current(5)
    perm = window.permutation_panel.current_candidate()[0]
    assert view.candidate == perm == window.paths_layer.candidate_perm()
    # A sweep step from the playback switches the model to Scan.
    window.show_sweep(2, 30)
    assert view.phase == "scan" and view.sweep == (2, 30)
    assert window.beams_layer.state() == (2, 30)
    # Selecting a robot on the arena is the model's selection.
    window.editor.select(3)
    assert view.selection == 3
    # An edit drops the run: the model goes back to editing.
    window.document.move_robot(3, window.document.scenario.robots[3].__class__(300.0, 400.0, 0.0))
    assert view.phase is None and window.document.run is None


def test_space_plays_and_arrows_step_one_frame(ran, qtbot) -> None:
    from PySide6 import QtCore

    window, run = ran, ran.document.run
    window.show_time(float(run.times[3]))
    window.arena.setFocus()
    qtbot.keyClick(window.arena, QtCore.Qt.Key.Key_Right)
    assert window.view.time == float(run.times[4])
    qtbot.keyClick(window.arena, QtCore.Qt.Key.Key_Left)
    qtbot.keyClick(window.arena, QtCore.Qt.Key.Key_Left)
    assert window.view.time == float(run.times[2])
    qtbot.keyClick(window.arena, QtCore.Qt.Key.Key_Space)
    assert window.playback_panel.is_playing()
    qtbot.keyClick(window.arena, QtCore.Qt.Key.Key_Space)
    assert not window.playback_panel.is_playing()
    # In Scan a frame is one beam.
    window.show_phase("scan")
    window.show_sweep(None, 10)
    qtbot.keyClick(window.arena, QtCore.Qt.Key.Key_Right)
    assert window.view.sweep == (None, 11)
    keys = dict(window.shortcut_rows())
    assert keys["Play / pause"] == "Space" and keys["Step forward"] == "Right"


def test_fit_to_robots_zooms_to_them(ran) -> None:
    window = ran
    window.fit_to_robots()
    (x0, x1), (y0, y1) = window.arena.view_box.viewRange()
    xy = window.robots_layer.poses[:, :2]
    assert x0 <= xy[:, 0].min() and xy[:, 0].max() <= x1
    assert y0 <= xy[:, 1].min() and xy[:, 1].max() <= y1
    side = window.document.scenario.arena.width
    assert min(x1 - x0, y1 - y0) < 0.8 * side  # closer than the whole arena


def test_export_animation_from_the_window(ran, tmp_path) -> None:
    window, run = ran, ran.document.run
    out = tmp_path / "run.gif"
    assert window.write_animation(out, fps=4, size=(64, 48))
    from PIL import Image

    with Image.open(out) as gif:
        assert gif.n_frames == round(4 * float(run.times[-1] - run.times[0]))
        assert gif.size == (64, 48)
    # The menu's path to the file asked for: the frames at the size and rate above (the
    # menu's own 25 fps at 800 x 800 would be hundreds of full frames, the same check).
    window.ask_save_path = lambda *a: str(tmp_path / "b.gif")
    write, asked = window.write_animation, []

    def small(path, **kwargs):
        asked.append((path, kwargs))
        return write(path, **kwargs, fps=4, size=(64, 48))

    window.write_animation = small
    assert window.export_animation()
    assert asked == [(tmp_path / "b.gif", {"phase": "execute"})]
    with Image.open(tmp_path / "b.gif") as gif:
        assert gif.n_frames == round(4 * float(run.times[-1] - run.times[0]))
