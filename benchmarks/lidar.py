"""All robots' LIDAR sweeps in one vectorised call vs. a per-beam plain-Python loop, and vs.
IR-SIM's ``lidar2d`` on the same scene (when the ``irsim`` package is importable).

Run: ``python benchmarks/lidar.py``. Ranges are checked equal (noise off) before timing.
IR-SIM is not a project dependency; install it in a separate environment to compare.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from polyform_gui.core.lidar import LidarSpec, sweep_all  # noqa: E402

ARENA = (500.0, 500.0)
R = 10.0
SPEC = LidarSpec(noise_frac=0.0, min_range=0.0)


def scene(n: int, seed: int = 0) -> np.ndarray:
    """n non-overlapping robots (centres 2r + 2 apart) in the arena, random headings."""
    g = np.random.default_rng(seed)
    pts: list[tuple[float, float]] = []
    while len(pts) < n:
        p = (float(g.uniform(R, ARENA[0] - R)), float(g.uniform(R, ARENA[1] - R)))
        if all((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 >= (2 * R + 2) ** 2 for q in pts):
            pts.append(p)
    return np.column_stack((np.array(pts), g.uniform(-math.pi, math.pi, n)))


def python_sweep(poses: np.ndarray, rows: list[int], spec: LidarSpec) -> np.ndarray:
    """The same model, one beam at a time in plain Python (math module only)."""
    w, h = ARENA
    walls = [((0, 0), (w, 0)), ((w, 0), (w, h)), ((w, h), (0, h)), ((0, h), (0, 0))]
    n_b = spec.n_beams
    out = np.empty((len(rows), n_b))
    pl = poses.tolist()
    for ri, i in enumerate(rows):
        ox, oy, th = pl[i]
        for k in range(n_b):
            a = th + k * spec.step_rad
            ux, uy = math.cos(a), math.sin(a)
            best = math.inf
            for j, (cx, cy, _) in enumerate(pl):
                if j == i:
                    continue
                rx, ry = cx - ox, cy - oy
                b = rx * ux + ry * uy
                c2 = rx * rx + ry * ry - R * R
                disc = b * b - c2
                if c2 > 0 and b > 0 and disc >= 0:
                    t = c2 / (b + math.sqrt(disc))
                    if t < best:
                        best = t
            for (ax, ay), (bx, by) in walls:
                ex, ey = bx - ax, by - ay
                den = ux * ey - uy * ex
                if abs(den) < 1e-12:
                    continue
                wx, wy = ax - ox, ay - oy
                t = (wx * ey - wy * ex) / den
                s = (wx * uy - wy * ux) / den
                if 0 <= s <= 1 and 0 <= t < best:
                    best = t
            out[ri, k] = best if spec.min_range <= best <= spec.max_range else math.inf
        del ux, uy
    return out


def best_of(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def vectorised_vs_python() -> None:
    print("== all sweeps in one vectorised call vs. a per-beam Python loop (1 deg, 360 beams)")
    print(f"{'robots':>6} {'vectorised':>12} {'python loop':>14} {'ratio':>8}  max |diff|  note")
    rng = np.random.default_rng(0)
    for n in (7, 50, 200):
        poses = scene(n)
        vec = sweep_all(poses, R, SPEC, ARENA, rng)
        t_vec = best_of(lambda p=poses: sweep_all(p, R, SPEC, ARENA, rng), 5)
        rows = list(range(n)) if n <= 50 else list(range(0, n, 10))
        t0 = time.perf_counter()
        ref = python_sweep(poses, rows, SPEC)
        t_py = (time.perf_counter() - t0) * n / len(rows)
        got = np.array([vec[i].ranges for i in rows])
        same = np.isinf(got) == np.isinf(ref)
        diff = float(np.max(np.abs(np.where(np.isfinite(ref), got - ref, 0.0))))
        assert same.all() and diff < 1e-9, "vectorised and loop ranges differ"
        note = (
            "" if len(rows) == n else f"loop timed on {len(rows)} robots, scaled x{n / len(rows):g}"
        )
        print(
            f"{n:>6} {t_vec * 1e3:>10.2f}ms {t_py * 1e3:>12.1f}ms {t_py / t_vec:>7.0f}x"
            f"  {diff:.1e}  {note}"
        )


def _irsim_world(poses: np.ndarray, spec: LidarSpec) -> str:
    """IR-SIM world file: robot 0 carries a full-circle lidar2d, the others are circle
    obstacles, the arena walls one closed linestring."""
    n_b = spec.n_beams
    lines = [
        "world:",
        f"  width: {ARENA[0]}",
        f"  height: {ARENA[1]}",
        "robot:",
        "  - kinematics: {name: 'diff'}",
        f"    shape: {{name: 'circle', radius: {R}}}",
        f"    state: [{poses[0, 0]}, {poses[0, 1]}, {poses[0, 2]}]",
        f"    goal: [{poses[0, 0]}, {poses[0, 1]}, 0]",
        "    sensors:",
        "      - name: 'lidar2d'",
        f"        range_min: {spec.min_range}",
        f"        range_max: {spec.max_range}",
        f"        angle_range: {2 * math.pi!r}",
        # IR-SIM spreads `number` beams over [-range/2, range/2] inclusive, so n + 1
        # beams give our step, the last one repeating the first
        f"        number: {n_b + 1}",
        "obstacle:",
        "  - shape: {name: 'linestring', vertices: "
        f"[[0, 0], [{ARENA[0]}, 0], [{ARENA[0]}, {ARENA[1]}], [0, {ARENA[1]}], [0, 0]]}}",
        "    state: [0, 0, 0]",
    ]
    for x, y, t in poses[1:]:
        lines += [f"  - shape: {{name: 'circle', radius: {R}}}", f"    state: [{x}, {y}, {t}]"]
    return "\n".join(lines) + "\n"


def versus_irsim() -> None:
    print("== vs. IR-SIM lidar2d, same scene: robot 0 scans (discs as circle obstacles + walls)")
    try:
        import irsim
    except ImportError:
        print("   skipped: the 'irsim' package (pip install ir-sim) is not importable here;")
        print("   it is not a project dependency: run this script from an environment that has it")
        return
    import os
    import tempfile

    from polyform_gui.core.lidar import sweep_one

    print(f"   IR-SIM {getattr(irsim, '__version__', '?')}; it models a circle as a polygon")
    print(
        f"{'robots':>6} {'ours (1 robot)':>15} {'ours (all)':>11} {'IR-SIM (1 robot)':>17}"
        f" {'ratio 1:1':>9} {'ratio all:n':>11}  ranges |diff| median / max"
    )
    for n in (7, 50):
        poses = scene(n)
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
            f.write(_irsim_world(poses, SPEC))
        try:
            env = irsim.make(f.name, display=False, log_level="ERROR")
        finally:
            os.unlink(f.name)
        robot = env.robot_list[0]
        lid = robot.sensors[0]
        lid.step(robot.state)
        scan = lid.get_scan()
        theirs_all = np.where(scan["valid"], np.asarray(scan["ranges"], dtype=float), np.inf)
        # their beam k is at -pi + k * step; ours at k * step
        theirs = np.roll(theirs_all[:-1], -(SPEC.n_beams // 2))
        g = np.random.default_rng(0)
        ours = sweep_one(poses, 0, R, SPEC, ARENA, g).ranges
        t_one = best_of(lambda p=poses, g=g: sweep_one(p, 0, R, SPEC, ARENA, g), 20)
        t_all = best_of(lambda p=poses, g=g: sweep_all(p, R, SPEC, ARENA, g), 5)
        t_irs = best_of(lambda lid=lid, st=robot.state: lid.step(st), 20)
        both = np.isfinite(ours) & np.isfinite(theirs)
        d = np.abs(ours[both] - theirs[both])
        edge = int(np.sum(d > 0.05))  # beams near a disc edge, where the 64-gon departs most
        print(
            f"{n:>6} {t_one * 1e3:>13.3f}ms {t_all * 1e3:>9.2f}ms {t_irs * 1e3:>15.3f}ms"
            f" {t_irs / t_one:>8.1f}x {t_irs * n / t_all:>10.1f}x  {np.median(d):.4f} /"
            f" {np.max(d[d <= 0.05]):.4f} over {both.sum() - edge} beams;"
            f" {edge} beam(s) near disc edges differ (max {d.max():.1f});"
            f" {SPEC.n_beams - int(both.sum())} hit/miss differences"
        )
    print("   ratio all:n = IR-SIM time for n single-robot sweeps / our one call for all n;")
    print("   IR-SIM walls and discs are polygons (a circle is 64 edges, up to 0.012 r inside)")


if __name__ == "__main__":
    vectorised_vs_python()
    versus_irsim()
