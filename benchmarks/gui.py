"""Arena frame time with every robot's LIDAR sweep on (DESIGN.md section 5).

Builds synthetic run-like data (random robots, ranges, a random-walk trajectory), then
times frames offscreen: each frame moves the robots, reveals more of the sweep, extends
the trails and paints the view once (``processEvents()``, with a forced ``viewport().repaint()`` if
Qt did not paint). The layered
arena (one item per layer: robots, beams, trails) is measured side by side with a naive
one that makes pyqtgraph items per robot (rays, hits, trail and disc for each robot) and,
for few robots, one item per beam. Both draw the same segments; the counts are checked.

Then the whole arena as the app builds it (`ArenaStack`, every layer of the layer list),
on a real seeded run of 50 followers, in the Execute phase: once with the phase's default
layers, once with every layer on (sweep and returns, estimates and their labels, Heap
candidate lines, planned paths and rasters, belief, trails, labels, the selected robot's
error arrow), side by side. The issue's goal: a frame in at most 8 ms (over 60 fps).

``--window``: the whole application window as a user has it, on a real X display: the
app's `MainWindow` at 1500 x 940 with every default dock shown, a seeded run of 7, 50 and
100 followers (the sizes of benchmarks/scale.py) played at 1x in Execute from three
places spread over the run, three seconds each. It reports the wall-clock intervals
between two paints of the arena (median and 95th percentile; the goal: p95 <= 16.7 ms,
60 fps, at 7 and 50 followers, <= 33 ms at 100) and the GUI thread's CPU time between
them, which other processes do not inflate. With DISPLAY unset it starts its own Xvfb
(``apt-get install xvfb``); or run it under ``xvfb-run -a -s "-screen 0 1920x1080x24"``.

Run: ``python benchmarks/gui.py [--frames 30] [--robots 7 50 200] [--layers-only]``,
``python benchmarks/gui.py --window [--followers 7 50 100] [--segments 3] [--seconds 3]``.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import subprocess
import sys
import time
from types import SimpleNamespace

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import numpy as np  # noqa: E402
import pyqtgraph as pg  # noqa: E402
from PySide6 import QtCore, QtWidgets  # noqa: E402

from polyform_gui.ui.arena.beams import MAX_RAYS, BeamsLayer  # noqa: E402
from polyform_gui.ui.arena.palette import robot_colour  # noqa: E402
from polyform_gui.ui.arena.trails import TrailsLayer  # noqa: E402

try:  # the application's robots layer when it is there, else a stand-in
    from polyform_gui.ui.arena.robots import RobotsLayer
except ImportError:  # pragma: no cover - only while the package is being assembled
    RobotsLayer = None  # type: ignore[assignment,misc]

N_BEAMS = 360
TICKS = 400
RADIUS = 10.0
TARGET_MS = 1000.0 / 60.0
PER_BEAM_LIMIT = 7  # the one-item-per-beam baseline is only built for this many robots


def synthetic_run(n_robots: int, rng: np.random.Generator) -> SimpleNamespace:
    """Random robots in an arena sized for them, random ranges, a random walk."""
    side = max(500.0, 70.0 * math.sqrt(n_robots))
    xy = rng.uniform(0.1 * side, 0.9 * side, size=(n_robots, 2))
    theta = rng.uniform(-math.pi, math.pi, size=n_robots)
    angles = np.arange(N_BEAMS) * (2.0 * math.pi / N_BEAMS)
    scans = []
    for i in range(n_robots):
        ranges = rng.uniform(2.0 * RADIUS, 0.5 * side, size=N_BEAMS)
        ranges[rng.random(N_BEAMS) < 0.1] = np.inf
        scans.append(SimpleNamespace(angles=angles, ranges=ranges, pose=(*xy[i], theta[i])))
    times = np.arange(TICKS) * 0.05
    steps = rng.normal(0.0, 0.8, size=(TICKS, n_robots, 2))
    steps[0] = 0.0
    traj = np.zeros((TICKS, n_robots, 3))
    traj[:, :, :2] = xy[None] + np.cumsum(steps, axis=0)
    traj[:, :, 2] = theta[None]
    arena = SimpleNamespace(width=side, height=side)
    return SimpleNamespace(
        scenario=SimpleNamespace(arena=arena, lidar=SimpleNamespace(max_range=1200.0)),
        scans=tuple(scans),
        times=times,
        trajectory=traj,
        events=(),
        side=side,
    )


def _plot(side: float) -> pg.PlotWidget:
    w = pg.PlotWidget()
    w.setAspectLocked(True)
    w.resize(800, 800)
    w.setXRange(0, side)
    w.setYRange(0, side)
    w.show()
    return w


class StandInRobots:
    """One scatter of data-sized discs, as the application's robots layer draws them."""

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self.discs = pg.ScatterPlotItem(pxMode=False, symbol="o", size=2 * RADIUS)
        plot_item.addItem(self.discs)

    def set_radius(self, radius: float) -> None:
        self.discs.setSize(2 * radius)

    def set_poses(self, poses: np.ndarray) -> None:
        n = len(poses)
        self.discs.setData(pos=poses[:, :2], brush=[pg.mkBrush(robot_colour(i)) for i in range(n)])


class LayeredArena:
    """The application's way: one item per layer."""

    def __init__(self, run: SimpleNamespace, max_rays: int | None = None) -> None:
        self.widget = _plot(run.side)
        pi = self.widget.getPlotItem()
        self.robots = (RobotsLayer or StandInRobots)(pi)
        self.robots.set_radius(RADIUS)
        self.beams = BeamsLayer(pi, max_rays=max_rays)
        self.beams.set_run(run)
        self.trails = TrailsLayer(pi)
        self.trails.set_run(run)
        self.run = run

    def frame(self, k: int, beams: int) -> int:
        self.robots.set_poses(self.run.trajectory[k])
        self.beams.show_sweep(None, beams)
        self.trails.set_time(float(self.run.times[k]))
        return len(self.beams.ray_data()[0]) // 2


class NaiveArena:
    """Items per robot (and, for few robots, per beam): what the layers replace."""

    def __init__(self, run: SimpleNamespace, per_beam: bool) -> None:
        self.widget = _plot(run.side)
        pi = self.widget.getPlotItem()
        self.run = run
        self.per_beam = per_beam
        ref = BeamsLayer(pg.PlotItem())  # the same ray geometry as the layered arena
        ref.set_run(run)
        self.segments = ref._segments
        self.hit_pos = ref._hit_pos
        self.rays: list[list[pg.PlotDataItem]] = []
        self.hits: list[pg.PlotDataItem] = []
        self.trails: list[pg.PlotDataItem] = []
        self.discs: list[pg.ScatterPlotItem] = []
        for i in range(len(run.scans)):
            c = robot_colour(i)
            faint = robot_colour(i, 60)
            if per_beam:
                items = [pi.plot(pen=pg.mkPen(faint)) for _ in range(N_BEAMS)]
            else:
                items = [pi.plot(pen=pg.mkPen(faint), connect="pairs")]
            self.rays.append(items)
            self.hits.append(
                pi.plot(pen=None, symbol="o", symbolSize=4, symbolBrush=c, symbolPen=None)
            )
            self.trails.append(pi.plot(pen=pg.mkPen(c, width=1.5)))
            disc = pg.ScatterPlotItem(pxMode=False, size=2 * RADIUS, brush=pg.mkBrush(c))
            pi.addItem(disc)
            self.discs.append(disc)

    def frame(self, k: int, beams: int) -> int:
        traj = self.run.trajectory
        drawn = 0
        for i in range(len(self.rays)):
            seg = self.segments[i]
            if self.per_beam:
                for b, item in enumerate(self.rays[i]):
                    if b < beams:
                        item.setData(seg[b, :, 0], seg[b, :, 1])
                        drawn += 1
                    else:
                        item.setData([], [])
            else:
                s = seg[:beams].reshape(-1, 2)
                self.rays[i][0].setData(s[:, 0], s[:, 1], connect="pairs")
                drawn += beams
            h = self.hit_pos[i][:beams]
            h = h[np.isfinite(h[:, 0])]
            self.hits[i].setData(h[:, 0], h[:, 1])
            self.trails[i].setData(traj[: k + 1, i, 0], traj[: k + 1, i, 1])
            self.discs[i].setData(pos=traj[k, i : i + 1, :2])
        return drawn


class PaintCounter(QtCore.QObject):
    """Counts the viewport's paint events, so every timed frame is known to be drawn."""

    def __init__(self, widget: pg.PlotWidget) -> None:
        super().__init__(widget)
        self.paints = 0
        widget.viewport().installEventFilter(self)

    def eventFilter(self, obj: QtCore.QObject, event: QtCore.QEvent) -> bool:  # noqa: N802
        if event.type() == QtCore.QEvent.Type.Paint:
            self.paints += 1
        return False


def draw(arena: LayeredArena | NaiveArena, counter: PaintCounter) -> None:
    """Let Qt deliver the scene's changes and paint once; force the paint if it did not."""
    before = counter.paints
    QtWidgets.QApplication.processEvents()
    if counter.paints == before:
        arena.widget.viewport().repaint()


def time_frames(arena: LayeredArena | NaiveArena, frames: int) -> float:
    """Median milliseconds per frame (update + paint) over ``frames`` frames after a warm-up.

    The sweep advances 12 beams a frame (a 360-beam sweep in 30 frames, 0.5 s at 60 fps),
    the trails one tick.
    """
    counter = PaintCounter(arena.widget)
    per_frame = max(1, N_BEAMS // 30)
    counts = []
    for k in range(2):
        arena.frame(k, per_frame * (k + 1))
        draw(arena, counter)
    samples, cpu = [], []
    for k in range(frames):
        beams = min(N_BEAMS, per_frame * (k + 3))
        t0, c0 = time.perf_counter(), time.thread_time()
        counts.append(arena.frame(min(k + 2, TICKS - 1), beams))
        draw(arena, counter)
        samples.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
    # The median resists other processes' bursts on a shared machine; the CPU time of
    # this thread (offscreen, Qt paints on it) does not count time spent waiting for a core.
    dt = float(np.median(samples)) * 1000.0
    arena.counts = counts  # type: ignore[union-attr]
    arena.cpu_ms = float(np.median(cpu)) * 1000.0  # type: ignore[union-attr]
    return dt


GOAL_MS = 8.0


def real_run(n_followers: int = 50, seed: int = 0) -> tuple[object, float]:
    """A seeded run of ``n_followers`` in a layout as dense as the paper's seven (the
    sizes of benchmarks/scale.py), and the seconds it took."""
    from polyform_gui.core import scenario as sc
    from polyform_gui.core.formation import auto_radius
    from polyform_gui.core.simulation import simulate

    spread = 150.0 * math.sqrt((n_followers + 1) / 8.0)
    side = max(500.0, 2.0 * (auto_radius(n_followers, 10.0) + spread / 2.0) + 60.0)
    base = sc.Scenario(arena=sc.Arena(side, side), solver="exact")
    scenario = sc.random_scenario(
        n_followers, spread, np.random.default_rng(1000 * n_followers + seed), base=base
    )
    t0 = time.perf_counter()
    run = simulate(scenario, "least-power")
    return run, time.perf_counter() - t0


class StackArena:
    """The app's arena (`ArenaStack`) playing a real run's execution, ``stride`` ticks a
    frame (the trails grow as they do over the whole run)."""

    def __init__(self, run: object, every_layer: bool) -> None:
        from polyform_gui.ui.arena.stack import ArenaStack

        self.stack = ArenaStack()
        self.widget = self.stack.view
        self.widget.resize(800, 800)
        self.run = run
        self.stack.set_scenario(run.scenario)  # type: ignore[attr-defined]
        self.stack.set_run(run, raster=every_layer)  # type: ignore[arg-type]
        if every_layer:
            for entry in self.stack.entries.values():
                entry.on = True
                entry.phases = (*entry.phases, "execute")
            if hasattr(self.stack, "set_selection"):  # the inspector's robot
                self.stack.set_selection(1)
        self.stack.show("execute", time=0.0)
        if every_layer:  # the chosen assignment's lines, as Assign draws them
            goal_of = run.assignment.goal_of  # type: ignore[attr-defined]
            self.stack.paths.set_candidate_lines(tuple(int(g) for g in goal_of))
        self.widget.show()
        self.shown = sorted(n for n in self.stack.entries if self.stack.layer_shown(n))

    stride = 1  # ticks a frame: set so that the timed frames span the whole run

    def frame(self, k: int, beams: int) -> int:
        times = self.run.times  # type: ignore[attr-defined]
        self.stack.set_time(float(times[min(k * self.stride, len(times) - 1)]))
        return 0


def layers_table(frames: int, n_followers: int = 50, reps: int = 3) -> None:
    """Default layers vs every layer, on the app's arena, printed side by side."""
    run, sec = real_run(n_followers)
    print(
        f"the app's arena (ArenaStack), 800x800, a real run of {n_followers} followers "
        f"(seeded, simulated in {sec:.1f} s), Execute phase, frames spread over the run; "
        f"goal <= {GOAL_MS:g} ms"
    )
    best: dict[bool, tuple[float, float, list[str]]] = {}
    for _ in range(reps):  # interleaved; the best of each resists the other processes
        for every in (False, True):
            arena = StackArena(run, every)
            arena.stride = max(1, len(run.times) // (frames + 2))  # type: ignore[attr-defined]
            ms = time_frames(arena, frames)  # type: ignore[arg-type]
            arena.widget.close()
            cpu = arena.cpu_ms  # type: ignore[attr-defined]
            old = best.get(every)
            best[every] = (
                min(ms, old[0]) if old else ms,
                min(cpu, old[1]) if old else cpu,
                arena.shown,
            )
    (ms_d, cpu_d, shown_d), (ms_e, cpu_e, shown_e) = best[False], best[True]
    print(f"best of {reps} interleaved runs of {frames} frames (median each)")
    print("ms/frame: wall clock; cpu ms: this thread's CPU time (load-independent)")
    print(
        f"{'layers':>8} {'ms/frame':>9} {'fps':>6} {'cpu ms':>7} {'cpu fps':>8} {'<=8?':>5}  drawn"
    )
    for name, ms, cpu, shown in (
        ("default", ms_d, cpu_d, shown_d),
        ("every", ms_e, cpu_e, shown_e),
    ):
        ok = "yes" if cpu <= GOAL_MS else "no"
        print(
            f"{name:>8} {ms:9.2f} {1000.0 / ms:6.1f} {cpu:7.2f} {1000.0 / cpu:8.1f} {ok:>5}  "
            f"{', '.join(shown)}"
        )
    print(f"every / default: {ms_e / ms_d:.2f}x wall, {cpu_e / cpu_d:.2f}x cpu")


# ---------------------------------------------------------------------- the whole window

WINDOW_SIZE = (1500, 940)
WINDOW_GOALS_MS = {7: 1000.0 / 60.0, 50: 1000.0 / 60.0, 100: 1000.0 / 30.0}
XVFB_SCREEN = "1920x1080x24"


def start_xvfb() -> subprocess.Popen[bytes]:
    """An Xvfb server on a free display number; DISPLAY is set to it. Raises SystemExit
    with the reason when Xvfb is not installed or does not start."""
    exe = shutil.which("Xvfb")
    if exe is None:
        raise SystemExit(
            "--window needs an X display: DISPLAY is unset and Xvfb is not installed "
            "(apt-get install xvfb), or run it under xvfb-run -a -s '-screen 0 1920x1080x24'"
        )
    for number in range(90, 200):
        if os.path.exists(f"/tmp/.X11-unix/X{number}") or os.path.exists(f"/tmp/.X{number}-lock"):
            continue
        proc = subprocess.Popen(
            [exe, f":{number}", "-screen", "0", XVFB_SCREEN, "-nolisten", "tcp"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        for _ in range(100):  # up to 5 s for the socket to appear
            if os.path.exists(f"/tmp/.X11-unix/X{number}"):
                os.environ["DISPLAY"] = f":{number}"
                return proc
            if proc.poll() is not None:
                break
            time.sleep(0.05)
        proc.kill()
        proc.wait()
    raise SystemExit("--window: Xvfb did not start on any display from :90 to :199")


class PaintClock(QtCore.QObject):
    """The wall-clock time and this thread's CPU time at each paint of a widget."""

    def __init__(self, widget: QtWidgets.QWidget) -> None:
        super().__init__(widget)
        self.stamps: list[tuple[float, float]] = []
        self.recording = False
        widget.installEventFilter(self)

    def eventFilter(self, obj: QtCore.QObject, event: QtCore.QEvent) -> bool:  # noqa: N802
        if self.recording and event.type() == QtCore.QEvent.Type.Paint:
            self.stamps.append((time.perf_counter(), time.thread_time()))
        return False


def _wait(seconds: float) -> None:
    """Run the event loop for ``seconds`` of wall time."""
    loop = QtCore.QEventLoop()
    QtCore.QTimer.singleShot(round(1000 * seconds), loop.quit)
    loop.exec()


def window_playback(
    n_followers: int, segments: int, seconds: float, size: tuple[int, int]
) -> dict[str, object]:
    """Open the app's `MainWindow` (default docks) on a run of ``n_followers``, play it at
    1x from ``segments`` places spread over the run, ``seconds`` each, and time the
    intervals between the arena's paints (wall clock) and this thread's CPU per frame."""
    from polyform_gui.ui.main_window import MainWindow

    run, sim_s = real_run(n_followers)
    window = MainWindow(remember_settings=False)
    window.resize(*size)
    window.show()
    window.document.new(run.scenario)  # type: ignore[attr-defined]
    window.document.set_run(run)
    window.show_phase("execute")
    window.playback_panel.set_speed(1.0)
    _wait(0.5)  # the first paints of every dock
    clock = PaintClock(window.arena.viewport())
    t_end = float(run.times[-1])  # type: ignore[attr-defined]
    walls: list[float] = []
    cpus: list[float] = []
    for k in range(segments):
        start = t_end * (0.05 + 0.9 * k / max(segments, 1))
        window.show_time(start)
        window.playback_panel.play()
        _wait(0.25)  # the jump's own repaint is not a playback frame
        clock.stamps.clear()
        clock.recording = True
        _wait(seconds)
        clock.recording = False
        window.playback_panel.pause()
        stamps = np.array(clock.stamps).reshape(-1, 2)
        walls.extend(np.diff(stamps[:, 0]) * 1000.0)
        cpus.extend(np.diff(stamps[:, 1]) * 1000.0)
    screen = window.screen().size() if window.screen() is not None else None
    minimum = window.minimumSizeHint()
    out = {
        "n": n_followers,
        "sim_s": sim_s,
        "frames": len(walls),
        "median": float(np.median(walls)) if walls else math.nan,
        "p95": float(np.percentile(walls, 95)) if walls else math.nan,
        "cpu": float(np.median(cpus)) if cpus else math.nan,
        "size": (window.width(), window.height()),
        "minimum": (minimum.width(), minimum.height()),
        "screen": None if screen is None else (screen.width(), screen.height()),
    }
    window.document.undo_stack.setClean()
    window.close()
    window.deleteLater()
    QtWidgets.QApplication.processEvents()
    return out


def window_table(followers: list[int], segments: int, seconds: float) -> None:
    """The whole window's frame intervals at each size of ``followers``, printed."""
    platform = QtWidgets.QApplication.platformName()
    print(
        f"the whole window (MainWindow, every default dock shown), {WINDOW_SIZE[0]}x"
        f"{WINDOW_SIZE[1]}, on {platform} display {os.environ.get('DISPLAY', '?')}, "
        f"Execute played at 1x: {segments} stretches of {seconds:g} s spread over each run"
    )
    print("interval: wall-clock time between two paints of the arena; cpu: this thread's")
    print("CPU time between them (median); goal: p95 <= 16.7 ms (60 fps) at 7 and 50")
    print("followers, <= 33 ms (30 fps) at 100")
    print()
    print(
        f"{'followers':>9} {'frames':>6} {'median ms':>9} {'p95 ms':>7} {'fps':>6} "
        f"{'cpu ms':>7} {'goal':>5} {'met?':>4}  {'window':>9} {'minimum':>9}"
    )
    for n in followers:
        r = window_playback(n, segments, seconds, WINDOW_SIZE)
        goal = WINDOW_GOALS_MS.get(n, 1000.0 / 30.0)
        met = "yes" if r["p95"] <= goal else "no"  # type: ignore[operator]
        w, h = r["size"]  # type: ignore[misc]
        mw, mh = r["minimum"]  # type: ignore[misc]
        print(
            f"{n:9d} {r['frames']:6d} {r['median']:9.1f} {r['p95']:7.1f} "
            f"{1000.0 / r['median']:6.1f} {r['cpu']:7.1f} {goal:5.1f} {met:>4}  "  # type: ignore[operator]
            f"{f'{w}x{h}':>9} {f'{mw}x{mh}':>9}"
        )
        sys.stdout.flush()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--robots", type=int, nargs="+", default=[7, 50, 200])
    parser.add_argument(
        "--layers-only", action="store_true", help="only the every-layer table (50 followers)"
    )
    parser.add_argument(
        "--window",
        action="store_true",
        help="the whole window on an X display (Xvfb started when DISPLAY is unset)",
    )
    parser.add_argument(
        "--followers", type=int, nargs="+", default=[7, 50, 100], help="--window: run sizes"
    )
    parser.add_argument(
        "--segments", type=int, default=3, help="--window: stretches played per run"
    )
    parser.add_argument(
        "--seconds", type=float, default=3.0, help="--window: seconds of each stretch"
    )
    args = parser.parse_args(argv)
    xvfb = None
    if args.window:
        if not os.environ.get("DISPLAY"):
            xvfb = start_xvfb()
        os.environ["QT_QPA_PLATFORM"] = "xcb"  # a real display, not the offscreen default
    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(sys.argv[:1])
    pg.setConfigOptions(antialias=True, background="w", foreground="k")
    if args.window:
        try:
            from polyform_gui.ui.app import set_application_names

            set_application_names()
            window_table(args.followers, args.segments, args.seconds)
        finally:
            if xvfb is not None:
                xvfb.terminate()
                xvfb.wait()
        return 0
    if args.layers_only:
        layers_table(args.frames)
        return 0
    robots_impl = "RobotsLayer" if RobotsLayer is not None else "stand-in scatter"
    print(f"arena frame time, offscreen, 800x800, {N_BEAMS} beams per robot, sweeps on;")
    print(f"robots drawn with {robots_impl}; {args.frames} frames each; 60 fps = 16.7 ms")
    print(f"'app': as the app draws it (at most {MAX_RAYS} faint rays); 'all rays': every ray;")
    print("the per-robot and per-beam ratios compare like with like (every ray drawn)")
    print()
    header = f"{'robots':>6} {'app ms':>7} {'fps':>6} {'60fps?':>7} {'all rays ms':>12} "
    header += f"{'per-robot ms':>13} {'ratio':>6} {'per-beam ms':>12} {'ratio':>6}"
    print(header)
    for n in args.robots:
        run = synthetic_run(n, np.random.default_rng(n))
        layered = LayeredArena(run)
        ms_all = time_frames(layered, args.frames)
        layered.widget.close()
        app_arena = LayeredArena(run, max_rays=MAX_RAYS)  # as the app draws it
        ms = time_frames(app_arena, args.frames)
        app_arena.widget.close()
        naive = NaiveArena(run, per_beam=False)
        ms_naive = time_frames(naive, args.frames)
        naive.widget.close()
        if layered.counts != naive.counts:  # type: ignore[attr-defined]
            raise SystemExit(f"segment counts differ for {n} robots")
        per_beam = ""
        if n <= PER_BEAM_LIMIT:
            pb = NaiveArena(run, per_beam=True)
            ms_pb = time_frames(pb, max(5, args.frames // 3))
            pb.widget.close()
            per_beam = f"{ms_pb:12.1f} {ms_pb / ms_all:5.1f}x"
        else:
            per_beam = f"{'(skipped)':>12} {'':>6}"
        ok = "yes" if ms <= TARGET_MS else "no"
        print(
            f"{n:6d} {ms:7.2f} {1000.0 / ms:6.1f} {ok:>7} {ms_all:12.2f} "
            f"{ms_naive:13.2f} {ms_naive / ms_all:5.1f}x {per_beam}"
        )
        app.processEvents()
    print()
    layers_table(args.frames)
    return 0


if __name__ == "__main__":
    sys.exit(main())
