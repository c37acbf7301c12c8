"""Arena layers: beams, estimates, paths and trails accept runs and draw what they say."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pyqtgraph as pg
import pytest
from PySide6 import QtCore

from polyform_gui.core.run import Event
from polyform_gui.core.scenario import default_scenario
from polyform_gui.core.simulation import simulate
from polyform_gui.ui.arena.beams import BeamsLayer, miss_lengths
from polyform_gui.ui.arena.estimates import EstimatesLayer
from polyform_gui.ui.arena.palette import LEADER, robot_colour, robot_hex, robot_label
from polyform_gui.ui.arena.paths import PathsLayer
from polyform_gui.ui.arena.trails import TrailsLayer


@pytest.fixture(scope="module")
def run():
    """The built-in scenario, simulated once for the module."""
    return simulate(default_scenario(), rng=np.random.default_rng(0))


@pytest.fixture
def plot(qtbot):
    """An arena-like plot widget, shown offscreen, framing the built-in scenario's arena
    as the arena view does (at pyqtgraph's first range, 0 to 1, a robot's disc would be
    thousands of pixels across, and its sprite seconds to render)."""
    w = pg.PlotWidget()
    w.setAspectLocked(True)
    w.resize(400, 400)
    arena = default_scenario().arena
    w.getPlotItem().getViewBox().setRange(
        xRange=(0, arena.width), yRange=(0, arena.height), padding=0
    )
    qtbot.addWidget(w)
    w.show()
    return w


def _pairs(curve: pg.PlotCurveItem) -> int:
    x, _ = curve.getData()
    return 0 if x is None else len(x) // 2


def _scatter_count(item: object) -> int:
    """Dots drawn by a scatter or by the beams layer's returns item."""
    if isinstance(item, pg.ScatterPlotItem):
        return len(item.data)
    return len(item.points()[0])


def _hit_colours(item: object) -> list[str]:
    """The colour name of every dot drawn, from the robot that scanned it."""
    colours = item.colours()
    return [colours[o].name() for o in item.points()[1]]


def _with_missing_and_collision(run):
    """The run with F2 unlocalised and a wait and a collision added (for drawing only)."""
    ests = list(run.localization.estimates)
    ests[1] = None
    loc = dataclasses.replace(run.localization, estimates=tuple(ests))
    t_mid = float(run.times[len(run.times) // 2])
    events = (
        *run.events,
        Event(t=float(run.times[3]), kind="wait", robot=1, other=3),
        Event(t=t_mid, kind="collision", robot=2, other=4),
    )
    return dataclasses.replace(run, localization=loc, events=events)


# -- palette ------------------------------------------------------------------------------


def _lab(hex_colour: str) -> np.ndarray:
    """CIELAB (D65) of an sRGB colour, from the standard formulas (not Qt's)."""
    rgb = np.array([int(hex_colour[k : k + 2], 16) for k in (1, 3, 5)]) / 255.0
    lin = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    m = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
    xyz = m @ lin / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > 0.008856, np.cbrt(xyz), 7.787 * xyz + 16 / 116)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def test_palette_leader_dark_and_followers_distinct():
    assert robot_hex(0) == LEADER
    assert robot_colour(0).lightness() < 80
    # 24 followers, every pair at least 20 Delta-E (CIE76) apart, and from the leader.
    labs = [_lab(robot_hex(i)) for i in range(0, 25)]
    nearest = min(
        float(np.linalg.norm(labs[i] - labs[j])) for i in range(25) for j in range(i + 1, 25)
    )
    assert nearest >= 20.0
    assert robot_hex(9) != robot_hex(1)  # nine followers: F1 and F9 were both blue
    assert len({robot_hex(i) for i in range(1, 50)}) == 49  # past 24: lighter tints
    assert robot_colour(3, 100).alpha() == 100
    assert [robot_label(i) for i in range(3)] == ["L", "F1", "F2"]


# -- beams --------------------------------------------------------------------------------


def test_beams_reveal_count_for_one_robot(plot, run):
    layer = BeamsLayer(plot.getPlotItem())
    layer.set_run(run)
    n_beams = run.scans[0].n_beams
    assert layer.n_beams == n_beams
    for robot, beams in ((0, 1), (2, 100), (3, n_beams)):
        layer.show_sweep(robot, beams)
        assert _pairs(layer.rays) == beams
        x, _ = layer.ray_data()
        assert len(x) == 2 * beams
        assert _pairs(layer.current) == 1
        finite = int(np.isfinite(run.scans[robot].ranges[:beams]).sum())
        assert _scatter_count(layer.hits) == finite
        assert layer.state() == (robot, beams)


def test_beams_sweep_all_robots(plot, run):
    layer = BeamsLayer(plot.getPlotItem())
    layer.set_run(run)
    robots = len(run.scans)
    layer.show_sweep(None, 50)
    assert _pairs(layer.rays) == 50 * robots
    assert _pairs(layer.current) == robots
    finite = sum(int(np.isfinite(s.ranges[:50]).sum()) for s in run.scans)
    assert _scatter_count(layer.hits) == finite
    # hits are coloured by the scanning robot
    brushes = set(_hit_colours(layer.hits))
    assert brushes <= {robot_colour(i).name() for i in range(robots)}
    assert len(brushes) > 1


def test_beams_playing_forward_appends_returns(plot, run):
    layer = BeamsLayer(plot.getPlotItem())
    layer.set_run(run)

    def hits_of(robot, beams):
        scans = run.scans if robot is None else (run.scans[robot],)
        pts = [s.points()[: int(np.isfinite(s.ranges[:beams]).sum())] for s in scans]
        return sorted(tuple(np.round(p, 9)) for p in np.concatenate(pts))

    for robot in (None, 2):
        layer.show_sweep(robot, 1)
        for beams in (13, 60, 60, 200, 360, 90, 250):  # forward, still, back, forward
            layer.show_sweep(robot, beams)
            xy = layer.hits.points()[0]
            got = sorted(tuple(np.round(p, 9)) for p in xy)
            assert got == hits_of(robot, beams)
            assert _pairs(layer.rays) == beams * (len(run.scans) if robot is None else 1)
    layer.show_sweep(None, 100)
    colours = _hit_colours(layer.hits)
    leader_hits = int(np.isfinite(run.scans[0].ranges[:100]).sum())
    assert colours.count(robot_colour(0).name()) == leader_hits


def test_beams_rays_end_on_hits(plot, run):
    layer = BeamsLayer(plot.getPlotItem())
    layer.set_run(run)
    layer.show_sweep(1, run.scans[1].n_beams)
    x, y = layer.ray_data()
    ends = np.column_stack([x[1::2], y[1::2]])
    ok = np.isfinite(run.scans[1].ranges)
    np.testing.assert_allclose(ends[ok], run.scans[1].points(), atol=1e-9)
    starts = np.column_stack([x[0::2], y[0::2]])
    np.testing.assert_allclose(starts, np.tile(run.scans[1].pose[:2], (len(starts), 1)))


def test_beams_clamp_and_clear(plot, run):
    layer = BeamsLayer(plot.getPlotItem())
    layer.set_run(run)
    layer.show_sweep(None, 10_000)
    assert layer.state()[1] == layer.n_beams
    layer.show_sweep(0, 0)
    assert _pairs(layer.rays) == 0
    assert _scatter_count(layer.hits) == 0
    layer.show_sweep(99, 5)  # unknown robot: all robots
    assert layer.state() == (None, 5)
    layer.set_run(None)
    assert layer.n_beams == 0
    assert _pairs(layer.rays) == 0
    plot.grab()


def test_misses_are_clipped_to_the_arena():
    origin = np.array([100.0, 50.0])
    a = np.radians([0.0, 90.0, 180.0, 270.0, 45.0])
    d = np.column_stack([np.cos(a), np.sin(a)])
    lengths = miss_lengths(origin, d, (0.0, 0.0, 500.0, 200.0), 1200.0)
    np.testing.assert_allclose(lengths, [400.0, 150.0, 100.0, 50.0, 150.0 * math.sqrt(2)])
    assert miss_lengths(origin, d, (0.0, 0.0, 500.0, 200.0), 60.0).max() == 60.0
    assert miss_lengths(origin, d, None, 1200.0).max() <= 1200.0


def test_beams_draw_misses(plot, run):
    scan = run.scans[0]
    ranges = scan.ranges.copy()
    ranges[::2] = np.inf
    run2 = dataclasses.replace(run, scans=(dataclasses.replace(scan, ranges=ranges),))
    layer = BeamsLayer(plot.getPlotItem())
    layer.set_run(run2)
    layer.show_sweep(0, scan.n_beams)
    x, y = layer.ray_data()
    assert _pairs(layer.rays) == scan.n_beams
    assert _scatter_count(layer.hits) == int(np.isfinite(ranges).sum())
    arena = run.scenario.arena
    mx, my = x[1::2][::2], y[1::2][::2]  # the ends of the missed beams
    assert np.all((mx >= -1e-9) & (mx <= arena.width + 1e-9))
    assert np.all((my >= -1e-9) & (my <= arena.height + 1e-9))
    on_wall = np.minimum.reduce([mx, my, arena.width - mx, arena.height - my])
    np.testing.assert_allclose(on_wall, 0.0, atol=1e-9)


def test_returns_are_painted_where_they_are_in_their_robots_colours(plot, qtbot):
    from types import SimpleNamespace

    from PySide6 import QtCore

    # Two robots, each with a single return at a known point (every other beam misses).
    def scan(x, y, hit_at):
        ranges = np.full(360, np.inf)
        ranges[hit_at] = 60.0
        return SimpleNamespace(pose=(x, y, 0.0), angles=np.radians(np.arange(360.0)), ranges=ranges)

    run = SimpleNamespace(scans=(scan(100.0, 100.0, 0), scan(300.0, 300.0, 90)), scenario=None)
    layer = BeamsLayer(plot.getPlotItem())
    layer.set_run(run)
    layer.rays.setVisible(False)
    layer.current.setVisible(False)
    vb = plot.getPlotItem().getViewBox()
    vb.setRange(xRange=(0, 400), yRange=(0, 400), padding=0)
    qtbot.wait(20)
    expected = {(160.0, 100.0): robot_colour(0, 220), (300.0, 360.0): robot_colour(1, 220)}
    image = plot.grab().toImage()
    for (x, y), colour in expected.items():
        pixel = plot.mapFromScene(vb.mapViewToScene(QtCore.QPointF(x, y)))
        got = image.pixelColor(pixel)
        back = image.pixelColor(pixel + QtCore.QPoint(8, 8))  # only background there
        a = colour.alphaF()  # the dot is translucent: expect it blended over the background
        want = [a * c + (1 - a) * b for c, b in zip(colour.getRgb()[:3], back.getRgb()[:3])]
        assert sum(abs(g - w) for g, w in zip(got.getRgb()[:3], want)) < 30, (
            (x, y),
            got.name(),
            colour.name(),
            back.name(),
        )
        assert got.name() != back.name()
    layer.show_sweep(1, 360)  # one robot: the other's dot goes
    qtbot.wait(20)
    image = plot.grab().toImage()
    pixel = plot.mapFromScene(vb.mapViewToScene(QtCore.QPointF(160.0, 100.0)))
    assert image.pixelColor(pixel).name() == image.pixelColor(pixel + QtCore.QPoint(8, 8)).name()


def test_returns_export_to_svg_as_vector_dots(plot, run, tmp_path):
    from polyform_gui.ui.export import write_picture

    layer = BeamsLayer(plot.getPlotItem())
    layer.set_run(run)
    layer.show_sweep(2, 90)
    finite = int(np.isfinite(run.scans[2].ranges[:90]).sum())
    target = tmp_path / "sweep.svg"
    write_picture(plot.getPlotItem(), target)
    text = target.read_text(encoding="utf-8")
    assert "<image" not in text  # no bitmap per dot
    assert text.count("<ellipse") + text.count("<circle") >= finite


def test_beams_visibility(plot, run):
    layer = BeamsLayer(plot.getPlotItem())
    layer.set_run(run)
    layer.setVisible(False)
    assert not layer.isVisible()
    assert not layer.rays.isVisible() and not layer.hits.isVisible()
    layer.setVisible(True)
    assert layer.rays.isVisible() and layer.current.isVisible()


# -- estimates ----------------------------------------------------------------------------


def test_estimates_ghosts_lines_and_labels(plot, run):
    layer = EstimatesLayer(plot.getPlotItem())
    layer.set_run(run)
    n = len(run.localization.estimates)
    localised = sum(e is not None for e in run.localization.estimates)
    assert _scatter_count(layer.fill) == localised
    # the ghosts are the robot's size in arena units (or the minimum on screen)
    px_per_cm = layer.fill.px_per_unit()
    r = run.scenario.robot.radius
    assert layer.fill.opts["size"] == pytest.approx(max(2 * r * px_per_cm, layer.fill.min_px))
    assert _pairs(layer.errors) == localised
    assert _pairs(layer.headings) == localised
    assert len(layer.label_texts()) == n
    est = run.localization.estimates[0]
    truth = run.trajectory[0, 1]
    d = math.hypot(est.x - truth[0], est.y - truth[1])
    assert layer.label_texts()[0].startswith(f"F1 {d:.2f} cm / ")
    plot.grab()


def test_estimate_labels_cover_no_label_and_no_robot(plot, run):
    """Placed in pixels at paint time: no two labels overlap, none covers a robot where it
    stands or where the leader put it (each rectangle against each disc, by hand)."""
    from polyform_gui.ui.arena.labels import rects_cover_discs, rects_overlap

    layer = EstimatesLayer(plot.getPlotItem())
    layer.set_run(run)
    plot.getPlotItem().getViewBox().setRange(xRange=(150, 400), yRange=(150, 400), padding=0)
    plot.grab()
    placed = layer.labels.placed()
    assert placed  # the view has room for some
    rects = np.array([[r.left(), r.top(), r.right(), r.bottom()] for _, _, r in placed])
    overlap = rects_overlap(rects, rects)
    np.fill_diagonal(overlap, False)
    assert not overlap.any()
    vb = plot.getPlotItem().getViewBox()
    truth = run.trajectory[0, :, :2]
    est = np.array([(e.x, e.y) for e in run.localization.estimates if e is not None])
    centres = np.vstack([truth, est])
    port = [plot.mapFromScene(vb.mapViewToScene(pg.Point(*c))) for c in centres]
    px = np.array([[p.x(), p.y()] for p in port], dtype=float)
    radius_px = run.scenario.robot.radius * layer.fill.px_per_unit()
    for k, (row, _, _) in enumerate(placed):
        cover = rects_cover_discs(rects[k : k + 1], px, np.full(len(px), radius_px - 1.0))[0]
        anchor = layer.labels.labels()[row][1:]
        own = np.hypot(*(centres - np.array(anchor)).T) < 1e-6
        assert not cover[~own].any(), placed[k][1]


def test_estimates_not_localised_marked(plot, run):
    layer = EstimatesLayer(plot.getPlotItem())
    layer.set_run(_with_missing_and_collision(run))
    assert _scatter_count(layer.missing) == 1
    np.testing.assert_allclose(layer.missing.data["x"][0], run.trajectory[0, 2, 0])
    assert "F2 not localised" in layer.label_texts()
    assert layer.summary()[1] == (2, None, None)
    layer.set_run(None)
    assert layer.label_texts() == []
    assert _scatter_count(layer.fill) == 0
    plot.grab()


def test_estimates_visibility_includes_labels(plot, run):
    layer = EstimatesLayer(plot.getPlotItem())
    layer.set_run(run)
    layer.setVisible(False)
    assert not layer.labels.isVisible()
    layer.set_run(run)  # the labels follow the layer's visibility
    assert not layer.labels.isVisible()
    layer.setVisible(True)
    assert layer.labels.isVisible()


# -- paths --------------------------------------------------------------------------------


def test_paths_curve_circles_tangents(plot, run):
    layer = PathsLayer(plot.getPlotItem())
    layer.set_run(run)
    x, y = layer.paths.getData()
    n_paths = sum(p is not None for p in run.paths)
    assert int(np.isnan(x).sum()) == n_paths  # one break after each path
    expected = sum(len(p.sample(1.0)) for p in run.paths if p is not None)
    assert int(np.isfinite(x).sum()) == expected
    assert _scatter_count(layer.tangents) == n_paths
    arcs = sum(1 for p in run.paths if p is not None and p.arc_length > 0)
    cx, _ = layer.circles.getData()
    assert (0 if cx is None else int(np.isnan(cx).sum())) == arcs
    plot.grab()


def test_paths_raster_toggle(plot, run):
    layer = PathsLayer(plot.getPlotItem())
    layer.set_run(run)
    assert _scatter_count(layer.raster) == 0
    layer.set_raster(True)
    assert layer.raster_shown()
    expected = sum(len(p.raster(1.0, 1.0)) for p in run.paths if p is not None)
    assert _scatter_count(layer.raster) == expected
    layer.set_raster(False)
    assert _scatter_count(layer.raster) == 0
    layer.set_raster(True)
    layer.set_run(None)
    assert _scatter_count(layer.raster) == 0
    layer.set_run(run)  # the toggle is kept across runs
    assert _scatter_count(layer.raster) == expected


def test_paths_candidate_lines(plot, run):
    layer = PathsLayer(plot.getPlotItem())
    layer.set_run(run)
    n = len(run.goals)
    perm = tuple(range(n))
    layer.set_candidate_lines(perm)
    assert layer.candidate_perm() == perm
    assert _pairs(layer.candidate) == n
    assert _pairs(layer.chosen) == n
    x, y = layer.candidate.getData()
    ends = np.column_stack([x[1::2], y[1::2]])
    np.testing.assert_allclose(ends, run.goals[list(perm)])
    cx, cy = layer.chosen.getData()
    np.testing.assert_allclose(
        np.column_stack([cx[1::2], cy[1::2]]), run.goals[run.assignment.goal_of]
    )
    est = run.localization.estimates[0]
    assert (x[0], y[0]) == pytest.approx((est.x, est.y))
    layer.set_candidate_lines(None)
    assert _pairs(layer.candidate) == 0 and _pairs(layer.chosen) == 0


def test_paths_skip_unlocalised_candidate(plot, run):
    layer = PathsLayer(plot.getPlotItem())
    layer.set_run(_with_missing_and_collision(run))
    layer.set_candidate_lines(tuple(range(len(run.goals))))
    assert _pairs(layer.candidate) == len(run.goals) - 1


# -- trails -------------------------------------------------------------------------------


def test_trails_up_to_t(plot, run):
    layer = TrailsLayer(plot.getPlotItem())
    layer.set_run(run)
    robots = run.trajectory.shape[1]
    assert layer.trail_points() <= 2 * robots  # t = 0: the start (and its copy)
    t_end = float(run.times[-1])
    layer.set_time(t_end)
    x, y = layer.trails.getData()
    assert int(np.isnan(x).sum()) == robots
    assert layer.trail_points() >= len(run.times) * robots
    # every robot's last point is its final pose
    ends = np.flatnonzero(np.isnan(x)) - 1
    np.testing.assert_allclose(np.column_stack([x[ends], y[ends]]), run.trajectory[-1, :, :2])
    mid = float(run.times[len(run.times) // 2])
    layer.set_time(mid)
    x, y = layer.trails.getData()
    ends = np.flatnonzero(np.isnan(x)) - 1
    np.testing.assert_allclose(np.column_stack([x[ends], y[ends]]), run.pose_at(mid)[:, :2])
    assert layer.time() == mid
    plot.grab()


def test_trails_take_their_robots_colours(plot, run):
    layer = TrailsLayer(plot.getPlotItem())
    layer.set_run(run)
    t_end = float(run.times[-1])
    layer.set_time(t_end)
    vb = plot.getPlotItem().getViewBox()
    vb.setRange(xRange=(0, 500), yRange=(0, 500), padding=0)
    image = plot.grab().toImage()
    # Halfway along each follower's trail (where it moved at least a radius) the pixel is
    # the follower's colour, not one grey for every trail.
    checked = 0
    for i in range(1, run.trajectory.shape[1]):
        path = run.trajectory[:, i, :2]
        if np.hypot(*(path[-1] - path[0])) < 20:
            continue
        x, y = path[len(path) // 2]
        p = plot.mapFromScene(vb.mapViewToScene(QtCore.QPointF(float(x), float(y))))
        want = robot_colour(i)
        near = [
            image.pixelColor(p + QtCore.QPoint(dx, dy))
            for dx in range(-1, 2)
            for dy in range(-1, 2)
        ]
        best = min(
            abs(c.red() - want.red()) + abs(c.green() - want.green()) + abs(c.blue() - want.blue())
            for c in near
        )
        assert best < 90, (i, [c.name() for c in near], want.name())
        checked += 1
    assert checked >= 3


def test_trails_mark_waits_and_collisions(plot, run):
    layer = TrailsLayer(plot.getPlotItem())
    layer.set_run(_with_missing_and_collision(run))
    assert _scatter_count(layer.waits) == 0
    assert _scatter_count(layer.collisions) == 0
    layer.set_time(float(run.times[-1]))
    assert _scatter_count(layer.waits) == 1 + sum(e.kind == "wait" for e in run.events)
    assert _scatter_count(layer.collisions) == 1 + sum(e.kind == "collision" for e in run.events)
    assert layer.collisions.opts["symbol"] == "x"
    plot.grab()
    layer.set_run(None)
    assert layer.trail_points() == 0
    layer.set_time(3.0)
    assert layer.trail_points() == 0


def test_trails_decimate_long_runs(plot, run):
    times = np.linspace(0.0, 100.0, 20_001)
    traj = np.zeros((len(times), 3, 3))
    traj[:, 1, 0] = times
    traj[:, 2, 1] = times
    long_run = dataclasses.replace(run, times=times, trajectory=traj, events=())
    layer = TrailsLayer(plot.getPlotItem())
    layer.set_run(long_run)
    layer.set_time(50.0)
    assert layer.trail_points() < 3 * 2000
    x, y = layer.trails.getData()
    ends = np.flatnonzero(np.isnan(x)) - 1
    assert x[ends[1]] == pytest.approx(50.0)
    assert y[ends[2]] == pytest.approx(50.0)


def test_all_layers_together_render(plot, run):
    pi = plot.getPlotItem()
    layers = [BeamsLayer(pi), EstimatesLayer(pi), PathsLayer(pi), TrailsLayer(pi)]
    for layer in layers:
        layer.set_run(run)
    layers[0].show_sweep(None, 120)
    layers[2].set_raster(True)
    layers[3].set_time(float(run.times[-1]) / 2)
    image = plot.grab().toImage()
    assert image.width() > 0
    for layer in layers:
        layer.set_run(None)
    plot.grab()


def test_many_sweeps_are_thinned_to_the_ray_budget(plot) -> None:
    from types import SimpleNamespace

    from polyform_gui.core.lidar import LidarSpec, sweep_all
    from polyform_gui.ui.arena.beams import BeamsLayer

    rng = np.random.default_rng(0)
    xy = np.column_stack([np.arange(30) * 15.0 + 25.0, np.full(30, 250.0), np.zeros(30)])
    scans = sweep_all(xy, 5.0, LidarSpec(noise_frac=0.0), (500.0, 500.0), rng)
    run = SimpleNamespace(scans=tuple(scans), scenario=None)
    layer = BeamsLayer(plot.getPlotItem(), max_rays=1000)
    layer.set_run(run)
    layer.show_sweep(None, 360)
    drawn = _pairs(layer.rays)
    assert drawn <= 1000 and drawn >= 1000 // 2  # 30 x 360 = 10,800 rays thinned
    assert _pairs(layer.current) == 30  # every robot's current beam still shown
    hits = sum(int(np.isfinite(s.ranges).sum()) for s in scans)
    assert _scatter_count(layer.hits) == hits  # and every return
    layer.show_sweep(3, 360)
    assert _pairs(layer.rays) == 360  # one robot's sweep is never thinned


def test_returns_bounds_cover_a_single_return_before_it_is_shown(plot) -> None:
    from PySide6 import QtCore, QtGui

    from polyform_gui.ui.arena.beams import HitsItem

    item = HitsItem()
    plot.getPlotItem().addItem(item)
    hits = np.array([[np.nan, np.nan], [100.0, 200.0]])  # one return, on beam 1
    item.set_returns([hits], [QtGui.QColor("red")])
    # The bounds do not change as the sweep plays, so they must hold it from the start.
    assert item.boundingRect().contains(QtCore.QPointF(100.0, 200.0))
    item.reveal(None, 1)
    assert len(item) == 0
    item.reveal(None, 2)
    assert len(item) == 1 and item.boundingRect().contains(QtCore.QPointF(100.0, 200.0))


def test_every_kind_of_line_has_its_own_style(plot, run):
    from polyform_gui.ui.arena.goals import GoalsLayer

    pi = plot.getPlotItem()
    goals, paths, trails = GoalsLayer(pi), PathsLayer(pi), TrailsLayer(pi)
    goals.set_goals(run.goals, 10.0)
    paths.set_run(run)
    trails.set_run(run)
    styles = {
        "formation": goals.outline.opts["pen"].style(),
        "planned path": paths.paths.pen(1).style(),
        "candidate": paths.candidate.opts["pen"].style(),
        "trail": trails.trails.pen(1).style(),
    }
    assert len(set(styles.values())) == len(styles), styles
    # Planned paths and trails are in their robot's colour; the two robots differ.
    assert paths.paths.pen(1).color().rgb() == robot_colour(1).rgb()
    assert trails.trails.pen(2).color().rgb() == robot_colour(2).rgb()
    assert paths.chosen.opts["pen"].color().rgb() != paths.candidate.opts["pen"].color().rgb()


def test_obstacles_layer_draws_every_shape(plot) -> None:
    from polyform_gui.core import scenario as sc
    from polyform_gui.ui.arena.obstacles import ObstaclesLayer

    layer = ObstaclesLayer(plot.getPlotItem())
    layer.set_obstacles(
        [
            sc.CircleObstacle(100.0, 400.0, 20.0),
            sc.PolygonObstacle(((300.0, 100.0), (350.0, 100.0), (340.0, 150.0))),
            sc.SegmentObstacle((50.0, 50.0), (50.0, 120.0)),
        ]
    )
    disc, triangle, wall = layer.items()  # one item per obstacle, in the scenario's order
    box = disc.path().boundingRect() | triangle.path().boundingRect() | wall.path().boundingRect()
    assert (box.left(), box.top(), box.right(), box.bottom()) == pytest.approx(
        (50.0, 50.0, 350.0, 420.0)
    )
    assert disc.path().contains(QtCore.QPointF(100.0, 400.0))  # inside the disc
    assert triangle.path().contains(QtCore.QPointF(330.0, 110.0))  # inside the triangle
    assert not any(i.path().contains(QtCore.QPointF(200.0, 200.0)) for i in layer.items())
    assert layer.obstacle_at(330.0, 110.0, tolerance=1.0) == 1
    assert layer.obstacle_at(51.5, 80.0, tolerance=2.0) == 2  # beside the wall
    assert layer.obstacle_at(200.0, 200.0, tolerance=2.0) is None
    layer.set_obstacles([])
    assert layer.items() == []
