"""The compiled engine modules against the numpy expressions they replaced, per step.

    python benchmarks/kernels.py [--robots 8,30,100] [--repeat 20]

For each robot count, one scene of the kernel tests' kind (tests/core/test_kernels.py)
and each step both ways in this process: the compiled call the engine makes and its numpy
original (tests/core/reference_kernels.py), checked equal bit for bit, then timed (the
fastest of ``--repeat`` calls each). Steps: every robot's ray casting
(`lidar.true_ranges`, core/_lidar), the sweep's hits on the tracked robots
(`simulation._Sensor.hits`, core/_estimation) and the leader's collision check
(`_supervision.supervise`).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "core"))

import reference_kernels as ref  # noqa: E402
import test_kernels as cases  # noqa: E402

from polyform_gui.core import _supervision, lidar, supervision  # noqa: E402
from polyform_gui.core import scenario as sc  # noqa: E402
from polyform_gui.core import simulation as sim  # noqa: E402


def _best(f: Callable[[], object], repeat: int) -> tuple[float, object]:
    out, best = f(), float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _same(a: object, b: object) -> bool:
    if isinstance(a, tuple | list):
        return all(_same(x, y) for x, y in zip(a, b, strict=True))  # type: ignore[arg-type]
    if hasattr(a, "__dataclass_fields__"):
        return all(_same(getattr(a, k), getattr(b, k)) for k in a.__dataclass_fields__)  # type: ignore[attr-defined]
    return bool(np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True))


def _steps(n: int) -> dict[str, tuple[Callable[[], object], Callable[[], object]]]:
    poses, arena, spec = cases._scene(3, n)
    poses[:, :2] = np.clip(poses[:, :2], cases.R, arena[0] - cases.R)
    ranges, mean, cov, _, spec2 = cases._tracking_case(5, n)
    sensor = sim._Sensor(sc.Scenario(lidar=spec2))
    tracked = np.ones(mean.shape[0], dtype=bool)
    tracked[0] = False
    g = np.random.default_rng(n)
    lines = cases._random_lines(g, n)
    m = np.column_stack((g.uniform(0.0, 40.0 * np.sqrt(n), (n, 2)), g.uniform(-4.0, 4.0, n)))
    a = g.normal(0.0, 0.5, (n, 3, 3))
    c = a @ a.transpose(0, 2, 1)
    tr = np.ones(n, dtype=bool)
    tr[0] = False
    v, w = g.uniform(0.0, 30.0, n), g.uniform(-2.0, 2.0, n)
    active = np.arange(n) > 0
    taus = supervision.lookahead(0.1)
    unseen = np.zeros((0, 2))
    args = (m, tr, c, True, v, w, taus, active, lines.s, lines.count, lines.progress, 30.0)
    tail = (unseen, 2.0, 2.5, 22.0, 21.0)
    return {
        "ray casting": (
            lambda: lidar.true_ranges(poses, cases.R, spec, arena),
            lambda: ref.true_ranges(poses, cases.R, spec, arena),
        ),
        "sweep hits": (
            lambda: sensor.hits(ranges, mean, cov, tracked),
            lambda: ref.sensor_hits(sensor, ranges, mean, cov, tracked),
        ),
        "supervision": (
            lambda: _supervision.supervise(*args, *tail, supervision.SLACK),
            lambda: ref.supervise(*args, *tail),
        ),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--robots", default="8,30,100")
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args()
    print(f"{'robots':>6} {'step':>12} {'compiled ms':>12} {'numpy ms':>9} {'ratio':>7} same")
    for n in (int(v) for v in args.robots.split(",")):
        for name, (ours, theirs) in _steps(n).items():
            t_ours, got = _best(ours, args.repeat)
            t_theirs, want = _best(theirs, args.repeat)
            print(
                f"{n:>6} {name:>12} {1e3 * t_ours:12.3f} {1e3 * t_theirs:9.3f} "
                f"{t_theirs / t_ours:6.1f}x {'yes' if _same(got, want) else 'NO'}"
            )


if __name__ == "__main__":
    main()
