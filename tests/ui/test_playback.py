"""Playback: execution time and the beam-by-beam sweep, driven by wall time."""

from __future__ import annotations

import time

import numpy as np
import pytest

from polyform_gui.core.scenario import default_scenario
from polyform_gui.core.simulation import simulate
from polyform_gui.ui.panels.playback import SPEEDS, SWEEP_SECONDS, PlaybackPanel


@pytest.fixture(scope="module")
def run():
    return simulate(default_scenario(), rng=np.random.default_rng(0))


@pytest.fixture
def panel(qtbot, run):
    p = PlaybackPanel()
    qtbot.addWidget(p)
    p.show()
    p.set_run(run)
    return p


def test_initial_state(panel, run):
    assert panel.mode() == "execute"
    assert panel.time() == 0.0
    assert panel.end_time() == pytest.approx(float(run.times[-1]))
    assert panel.time_label.text() == f"t = 0.00 s / {run.times[-1]:.2f} s"
    assert panel.time_slider.maximum() == len(run.times) - 1
    assert [panel.speed_combo.itemData(i) for i in range(panel.speed_combo.count())] == list(SPEEDS)
    assert panel.speed() == 1.0
    n_beams = run.scans[0].n_beams
    assert panel.sweep_state() == (None, n_beams)
    assert panel.rate_spin.value() == round(n_beams / SWEEP_SECONDS)
    labels = [panel.robot_combo.itemText(i) for i in range(panel.robot_combo.count())]
    assert labels == ["All", "L"] + [f"F{i}" for i in range(1, len(run.scans))]


def test_play_reaches_the_end(panel, qtbot, run):
    panel.set_speed(8.0)
    assert panel.speed() == 8.0
    times: list[float] = []
    panel.timeChanged.connect(times.append)
    panel.play()
    assert panel.is_playing()
    assert panel.play_button.isChecked()
    qtbot.waitUntil(lambda: not panel.is_playing(), timeout=5000)
    assert panel.time() == pytest.approx(float(run.times[-1]))
    assert panel.time_slider.value() == panel.time_slider.maximum()
    assert times and times[-1] == pytest.approx(float(run.times[-1]))
    assert all(b >= a for a, b in zip(times, times[1:]))
    assert not panel.play_button.isChecked()


def test_playback_speed_follows_wall_time(panel, qtbot, run):
    panel.set_speed(1.0)
    panel.play()
    t0 = time.perf_counter()
    qtbot.wait(400)
    panel.pause()
    wall = time.perf_counter() - t0
    assert 0.2 <= panel.time() <= wall + 0.1


def test_seek_emits_and_moves_the_slider(panel, qtbot, run):
    mid = float(run.times[len(run.times) // 2])
    with qtbot.waitSignal(panel.timeChanged) as blocker:
        panel.seek(mid)
    assert blocker.args == [pytest.approx(mid)]
    assert panel.time_slider.value() == len(run.times) // 2
    assert panel.time_label.text().startswith(f"t = {mid:.2f} s")
    with qtbot.waitSignal(panel.timeChanged):
        panel.seek(1e9)
    assert panel.time() == pytest.approx(float(run.times[-1]))
    panel.seek(-5.0)
    assert panel.time() == 0.0
    panel.seek_end()
    assert panel.time_slider.value() == panel.time_slider.maximum()


def test_scrub_step_and_reset(panel, qtbot, run):
    with qtbot.waitSignal(panel.timeChanged) as blocker:
        panel.time_slider.setValue(10)
    assert blocker.args == [pytest.approx(float(run.times[10]))]
    panel.step_button.click()
    assert panel.time() == pytest.approx(float(run.times[11]))
    panel.reset_button.click()
    assert panel.time() == 0.0


def test_play_from_end_restarts(panel, qtbot):
    panel.seek_end()
    panel.play()
    assert panel.time() < panel.end_time()
    panel.pause()


def test_sweep_mode_plays_beam_by_beam(panel, qtbot, run):
    panel.set_mode("sweep")
    assert panel.pages.currentIndex() == 0
    panel.set_sweep_rate(3000)
    got: list[tuple[object, int]] = []
    panel.sweepChanged.connect(lambda r, b: got.append((r, b)))
    panel.play()
    assert panel.is_playing()
    qtbot.waitUntil(lambda: not panel.is_playing(), timeout=5000)
    n_beams = run.scans[0].n_beams
    assert got[0][1] < n_beams
    assert got[-1] == (None, n_beams)
    assert all(b >= a for (_, a), (_, b) in zip(got, got[1:]))
    assert panel.beam_slider.value() == n_beams


def test_sweep_robot_selector_and_slider(panel, qtbot):
    panel.set_mode("sweep")
    with qtbot.waitSignal(panel.sweepChanged) as blocker:
        panel.robot_combo.setCurrentIndex(3)  # F2
    assert blocker.args[0] == 2
    with qtbot.waitSignal(panel.sweepChanged) as blocker:
        panel.beam_slider.setValue(40)
    assert blocker.args == [2, 40]
    assert panel.beam_label.text().startswith("beam 40 / ")
    with qtbot.waitSignal(panel.sweepChanged) as blocker:
        panel.set_sweep(None, 7)
    assert blocker.args == [None, 7]
    assert panel.robot_combo.currentText() == "All"


def test_mode_switch_pauses_and_tabs_follow(panel, qtbot):
    panel.play()
    panel.set_mode("sweep")
    assert not panel.is_playing()
    assert panel.mode_tabs.currentIndex() == 0
    with qtbot.waitSignal(panel.modeChanged) as blocker:
        panel.mode_tabs.setCurrentIndex(1)
    assert blocker.args == ["execute"]
    assert panel.mode() == "execute"
    with pytest.raises(ValueError):
        panel.set_mode("rewind")


def test_set_run_does_not_emit(qtbot, run):
    p = PlaybackPanel()
    qtbot.addWidget(p)
    with qtbot.assertNotEmitted(p.timeChanged), qtbot.assertNotEmitted(p.sweepChanged):
        p.set_run(run)
        p.set_run(None)
    assert p.time_label.text() == "t = 0.00 s / 0.00 s"
    assert not p.play_button.isEnabled()
    p.play()
    assert not p.is_playing()
