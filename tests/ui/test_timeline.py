"""The timeline: one cursor from the sweep through the execution, linked per-robot plots."""

from __future__ import annotations

import math

import numpy as np
import pytest

from polyform_gui.core.run import STATE_CODES
from polyform_gui.ui.panels.timeline import (
    PLOT_MIN_HEIGHT,
    SWEEP_SHARE,
    TRACKS,
    VIEW_MIN_HEIGHT,
    distance_to_goal,
    peak_decimate,
    speed,
    wheel_speeds,
)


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
    assert panel.tracks["distance"].robots == [f.robot for f in run.followers]
    # The view's time moves every shown plot's cursor.
    t = float(run.times[len(run.times) // 2])
    window.show_time(t)
    assert all(panel.cursors[n].value() == pytest.approx(t) for n in panel.shown_tracks())
    # The sweep's span before 0 is wide enough to scrub into: at least SWEEP_SHARE of
    # the run, and never narrower than the sweep's own duration.
    sweep_s = 1.0 / run.scenario.lidar.rate_hz
    span = panel.sweep_span()
    assert span == pytest.approx(max(sweep_s, SWEEP_SHARE * float(run.times[-1])))
    # Dragging the cursor into the shaded sweep shows Scan at that share of the sweep.
    panel.cursors[panel.shown_tracks()[-1]].setValue(-0.25 * span)
    beams = len(run.scans[0].ranges)
    assert view.phase == "scan" and view.sweep == (None, round(0.75 * beams))
    assert window.beams_layer.state() == (None, round(0.75 * beams))
    assert window.playback_panel.mode() == "sweep"
    # And past 0 the execution at that time, the robots where the run had them.
    panel.cursors[panel.shown_tracks()[0]].setValue(float(run.times[10]))
    assert view.phase == "execute" and view.time == pytest.approx(float(run.times[10]))
    np.testing.assert_allclose(window.robots_layer.poses, run.pose_at(float(run.times[10])))
    assert window.playback_panel.time() == pytest.approx(float(run.times[10]))
    # The selected robot's curves are drawn thicker.
    window.editor.select(2)
    track = panel.tracks["speed"]
    widths = {track.robots[j]: track.pen(j).widthF() for j in range(len(track.robots))}
    assert widths[2] > max(w for r, w in widths.items() if r != 2)


def test_peak_decimation_keeps_every_extreme() -> None:
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 10.0, 5003)
    v = rng.normal(size=(len(t), 3)).cumsum(axis=0)
    v[100:300, 1] = np.nan  # a gap in one curve
    v[:, 2] = np.nan  # a curve with nothing to draw
    xs, ys = peak_decimate(t, v, 2.0, 7.0, 200)
    inside = (t >= 2.0) & (t <= 7.0)
    # about two points a pixel column, not the 2,500 ticks in view
    assert len(xs) <= 2 * 200 + 2 * int(np.ceil(inside.sum() / 200)) + 2
    # the range drawn covers the range in view, to the tick either side
    assert xs[0] <= 2.0 and xs[-1] >= 7.0 and xs[0] >= t[0] and xs[-1] <= 7.0 + 0.01
    for j in (0, 1):
        want = v[inside, j]
        got = ys[(xs >= 2.0 - 0.01) & (xs <= 7.0 + 0.01), j]
        # every extreme of the curve in view is among the points drawn
        assert np.nanmax(got) >= np.nanmax(want) and np.nanmin(got) <= np.nanmin(want)
        assert np.nanmax(got) <= np.nanmax(v[:, j]) and np.nanmin(got) >= np.nanmin(v[:, j])
    assert np.isnan(ys[:, 2]).all()
    # brute force on one bin: its two points are its minimum and its maximum
    k = int(np.ceil(inside.sum() / 200))
    i0 = int(np.searchsorted(t, 2.0)) - 1
    first = v[i0 : i0 + k, 0]
    assert (ys[0, 0], ys[1, 0]) == (first.min(), first.max())


def test_playback_repaints_only_the_cursor(ran, qtbot) -> None:
    """Moving through the run redraws no curve: the plots blit their cached pixmaps and
    only the strips the cursor leaves and enters are painted."""
    from PySide6 import QtCore, QtWidgets

    window, run = ran, ran.document.run
    panel = window.timeline_panel
    window.show_phase("execute")
    port = panel.graphics.viewport()
    port.repaint()
    painted: list[int] = []
    for track in panel.tracks.values():
        original = track.paint

        def counting(p, *a, _orig=original):
            painted.append(1)
            return _orig(p, *a)

        track.paint = counting
    regions: list[QtCore.QRect] = []

    class Spy(QtCore.QObject):
        def eventFilter(self, obj, ev):  # noqa: N802
            if ev.type() == QtCore.QEvent.Type.Paint:
                regions.append(ev.region().boundingRect())
            return False

    spy = Spy()
    port.installEventFilter(spy)
    for k in range(1, 11):
        window.show_time(float(run.times[-1]) * k / 11)
        QtWidgets.QApplication.processEvents()  # Qt paints what changed
        QtWidgets.QApplication.processEvents()
    port.removeEventFilter(spy)
    assert regions
    assert painted == []  # no curve stroked again
    x0 = min(r.left() for r in regions)
    assert all(r.width() <= 0.5 * port.width() for r in regions)  # never the whole plot
    # the last frame's strips are the cursor's, a few pixels wide each side
    cursor = panel.cursors[panel.shown_tracks()[0]]
    at = panel.graphics.mapFromScene(cursor.mapToScene(QtCore.QPointF(0.0, 0.0))).x()
    assert regions[-1].left() <= at <= regions[-1].right() and x0 >= 0


def test_curves_are_downsampled_and_clipped_to_the_view(ran) -> None:
    window, run = ran, ran.document.run
    panel = window.timeline_panel
    track, plot = panel.tracks["distance"], panel.plots["distance"]
    panel._fit_curves()
    width = round(plot.getViewBox().width())
    assert 0 < track.points_drawn <= len(track.robots) * (2 * width + 4)
    # zoomed into a tenth of the run, only (about) that tenth is kept
    t_end = float(run.times[-1])
    plot.setXRange(0.4 * t_end, 0.5 * t_end, padding=0)
    panel._fit_curves()
    xs = track._paths[0]
    rect = xs.boundingRect()
    assert rect.left() >= 0.4 * t_end - 0.05 * t_end and rect.right() <= 0.5 * t_end + 0.05 * t_end


def test_plots_are_chosen_and_stay_readable(ran) -> None:
    window = ran
    panel = window.timeline_panel
    assert panel.shown_tracks() == ["distance", "error"]
    panel.buttons["speed"].click()
    assert panel.shown_tracks() == ["distance", "speed", "error"]
    panel.show_track("distance", False)
    panel.show_track("error", False)
    panel.show_track("speed", False)  # the last plot stays
    assert panel.shown_tracks() == ["speed"]
    assert panel.buttons["speed"].isChecked() and not panel.buttons["error"].isChecked()
    for name in ("distance", "wheels", "error"):
        panel.show_track(name)
    assert panel.shown_tracks() == [t.name for t in TRACKS]
    # every plot keeps a readable height (the panel scrolls), its title above its curves
    assert panel.graphics.minimumHeight() >= len(TRACKS) * PLOT_MIN_HEIGHT
    window.timeline_panel.graphics.resize(600, panel.graphics.minimumHeight())
    from PySide6 import QtWidgets

    QtWidgets.QApplication.processEvents()
    for name in panel.shown_tracks():
        plot = panel.plots[name]
        vb = plot.getViewBox().sceneBoundingRect()
        title = plot.titleLabel.sceneBoundingRect()
        assert vb.height() >= VIEW_MIN_HEIGHT - 1
        assert title.bottom() <= vb.top() + 1  # the title is off the curves
    # seconds, never scaled to ms or ks
    axis = panel.plots[panel.shown_tracks()[-1]].getAxis("bottom")
    assert "x0" not in axis.labelString() and "(s)" in axis.labelString()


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
    for j in range(1, len(run.followers) + 1):
        assert layer.ring_state(run.trajectory[k][j, :2]) == states[j]
    for code, rings in layer.rings.items():  # each state's rings in its colour
        name = {v: n for n, v in STATE_CODES.items()}[code]
        assert rings.opts["pen"].color().name() == STATE_COLOURS.get(name, "#999999")
