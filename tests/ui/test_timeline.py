"""The timeline: one cursor from the sweep through the execution, linked per-robot plots."""

from __future__ import annotations

import math

import numpy as np
import pytest

from polyform_gui.core.run import STATE_CODES
from polyform_gui.ui.panels.timeline import TRACKS, distance_to_goal, speed, wheel_speeds


@pytest.fixture
def ran(window, qtbot):
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        assert window.run_all(play=False)
    return window


def test_tracks_against_hand_computations(ran) -> None:
    run = ran.document.run
    t, traj = run.times, run.trajectory
    k = len(t) // 2
    i = 2  # follower F3
    goal = run.goals[run.assignment.goal_of[i - 1]]
    assert distance_to_goal(run)[k, i - 1] == pytest.approx(math.dist(traj[k, i, :2], goal))
    step = math.dist(traj[k + 1, i, :2], traj[k, i, :2]) / (t[k + 1] - t[k])
    assert abs(speed(run)[k, i - 1]) == pytest.approx(step, rel=1e-6, abs=1e-9)
    # Wheels: R (wr + wl) / 2 is the speed; R (wr - wl) / L the turn rate.
    wheels = wheel_speeds(run)
    n = len(run.followers)
    g = run.scenario.robot
    wr, wl = wheels[k, i - 1], wheels[k, n + i - 1]
    assert g.wheel_radius * (wr + wl) / 2 == pytest.approx(speed(run)[k, i - 1])
    dth = (traj[k + 1, i, 2] - traj[k, i, 2] + math.pi) % (2 * math.pi) - math.pi
    assert g.wheel_radius * (wr - wl) / g.axle_length == pytest.approx(dth / (t[k + 1] - t[k]))
    # The robots end still, at their goals (the run succeeded).
    if run.metrics.success:
        assert np.all(distance_to_goal(run)[-1] <= run.scenario.motion.goal_tolerance + 1e-9)


def test_one_cursor_from_the_sweep_to_the_execution(ran) -> None:
    window = ran
    panel, view, run = window.timeline_panel, window.view, window.document.run
    assert set(panel.plots) == {t.name for t in TRACKS}
    assert len(panel.curves["distance"]) == len(run.followers)
    # The view's time moves every plot's cursor.
    t = float(run.times[len(run.times) // 2])
    window.show_time(t)
    assert all(c.value() == pytest.approx(t) for c in panel.cursors)
    # Dragging the cursor into the shaded sweep shows Scan at that share of the sweep.
    sweep_s = 1.0 / run.scenario.lidar.rate_hz
    panel.cursors[1].setValue(-0.25 * sweep_s)
    beams = len(run.scans[0].ranges)
    assert view.phase == "scan" and view.sweep == (None, round(0.75 * beams))
    assert window.beams_layer.state() == (None, round(0.75 * beams))
    assert window.playback_panel.mode() == "sweep"
    # And past 0 the execution at that time, the robots where the run had them.
    panel.cursors[2].setValue(float(run.times[10]))
    assert view.phase == "execute" and view.time == pytest.approx(float(run.times[10]))
    np.testing.assert_allclose(window.robots_layer.poses, run.pose_at(float(run.times[10])))
    assert window.playback_panel.time() == pytest.approx(float(run.times[10]))
    # The selected robot's curves are drawn thicker.
    window.editor.select(2)
    widths = {c.robot: c.opts["pen"].widthF() for c in panel.curves["speed"]}
    assert widths[2] > max(w for r, w in widths.items() if r != 2)


def test_estimate_error_track_and_sweep_ticks(ran) -> None:
    from polyform_gui.ui.panels.timeline import estimate_error

    panel, run = ran.timeline_panel, ran.document.run
    k = len(run.times) // 2
    i = 3
    want = math.dist(run.estimates[k, i, :2], run.trajectory[k, i, :2])
    assert estimate_error(run)[k, i - 1] == pytest.approx(want)
    # one tick per completed sweep, at its time
    xs, _ = panel.sweep_marks.getData()
    np.testing.assert_allclose(np.sort(xs), np.sort(run.sweep_times))
    assert len(xs) == run.metrics.sweeps


def test_belief_layer_follows_the_estimates(ran) -> None:
    from polyform_gui.ui.arena.belief import _SEGMENTS, MAGNIFY, STATE_COLOURS

    window, run = ran, ran.document.run
    layer = window.stack.belief
    k = len(run.times) // 3
    t = float(run.times[k])
    window.show_time(t)
    # the ghost outlines are circles of the robot's radius around the estimates: centred
    # on them, as wide in pixels as 2 r is in the view's own cm-to-pixel mapping
    x, y = layer.ghosts.getData()
    r = run.scenario.robot.radius
    est = run.estimates[k, 1:, :2]
    np.testing.assert_allclose(np.column_stack((x, y)), est, atol=1e-9)
    vb = window.arena.plot_item.vb
    px_per_cm = 1.0 / vb.viewPixelSize()[0]
    assert layer.ghosts.opts["size"] == pytest.approx(2 * r * px_per_cm)
    # the ellipse of follower 1: MAGNIFY x its 1-sigma major axis from the estimate, at most
    ex, ey = layer.ellipses.getData()
    first = np.column_stack((ex, ey))[: _SEGMENTS + 1]
    cov = run.covariances[k, 1, :2, :2]
    major = math.sqrt(max(np.linalg.eigvalsh(cov)))
    reach = np.hypot(first[:, 0] - est[0, 0], first[:, 1] - est[0, 1]).max()
    assert reach == pytest.approx(MAGNIFY * major, rel=1e-6)
    # ring colours are the states at that tick
    states = layer.states_at(t)
    codes = {v: n for n, v in STATE_CODES.items()}
    assert states == {j: codes[int(c)] for j, c in enumerate(run.states[k]) if j > 0}
    pens = [p.color().name() for p in layer.rings.data["pen"]]
    assert pens == [STATE_COLOURS[states[j]] for j in range(1, len(run.followers) + 1)]
