"""The first simulated run after a fresh wheel install, as a new user meets it, against
an earlier revision's, side by side in one run.

    python benchmarks/first_run.py [--against REV] [--followers 7]

For this tree and for ``--against`` (default `baseline.LAST_JIT_ENGINE`, whose kernels
numba compiled on first use; ``none`` skips it): build the wheel, install it into a fresh
virtual environment (its dependencies from the package index or pip's cache), then run
``polyform run --random N --seed 1`` three times with an empty HOME and no caches, as a
new user account would, and print each run's wall and CPU seconds, and the environment's
size on disk. Takes minutes: most of it is installing.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import baseline


def _size_mb(path: Path) -> float:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file()) / 1e6


def _install(tree: Path, tmp: Path) -> Path:
    wheels = tmp / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
         "--disable-pip-version-check", "-w", str(wheels), str(tree)],
        check=True,
    )  # fmt: skip
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / ("Scripts" if os.name == "nt" else "bin") / "python"
    wheel = next(wheels.glob("*.whl"))
    subprocess.run(
        [str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", str(wheel)],
        check=True,
    )
    return py


def _first_runs(py: Path, tmp: Path, n: int, times: int = 3) -> list[tuple[float, float]]:
    home = tmp / "home"
    home.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("XDG_", "NUMBA_", "PYTHON"))}
    env.update(HOME=str(home), TMPDIR=str(tmp))
    cli = py.parent / "polyform"
    out = []
    for _ in range(times):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(
            [str(cli), "run", "--random", str(n), "--seed", "1"],
            env=env, cwd=home, check=True, capture_output=True,
        )  # fmt: skip
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        out.append((wall, cpu))
    return out


def _measure(tree: Path, n: int) -> tuple[list[tuple[float, float]], float]:
    with tempfile.TemporaryDirectory(prefix="polyform-first-run-") as d:
        tmp = Path(d)
        py = _install(tree, tmp)
        return _first_runs(py, tmp, n), _size_mb(tmp / "venv")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--against", default=baseline.LAST_JIT_ENGINE)
    ap.add_argument("--followers", type=int, default=7)
    args = ap.parse_args()
    rows = {"this tree": _measure(baseline.ROOT, args.followers)}
    if args.against != "none":
        with baseline.tree(args.against) as where:
            rows[args.against] = _measure(where, args.followers)
    print(f"`polyform run --random {args.followers}` after a fresh wheel install")
    cols = ("1st wall", "1st CPU", "2nd wall", "3rd wall", "env MB")
    print(f"{'engine':>10} " + " ".join(f"{c:>9}" for c in cols))
    for name, (runs, size) in rows.items():
        (w1, c1), (w2, _), (w3, _) = runs
        print(f"{name:>10} {w1:8.2f}s {c1:8.2f}s {w2:8.2f}s {w3:8.2f}s {size:9.0f}")
    if len(rows) == 2:
        (ours, _), (theirs, _) = rows.values()
        print(f"first run: {theirs[0][0] / ours[0][0]:.1f}x faster wall, "
              f"{theirs[0][1] / ours[0][1]:.1f}x less CPU")  # fmt: skip


if __name__ == "__main__":
    main()
