"""The closed loop's speed goals, end to end, on one core.

    python benchmarks/speed.py [--seeds 5] [--sizes 50,100] [--trials 30] [--repeat 3]

Goals (issue 10): one 50-follower run in at most 2 s, one 100-follower run in at most
6 s, and 7-follower trials ten times as fast as the open-loop engine before the closed
loop (7-9 trials/s then; 70-90 wanted).

For each size, ``--seeds`` seeded layouts at the scale benchmark's density (scale.py),
default settings (closed loop, cooperative localisation, least power, exact solver), run
end to end by `simulate` one after another in this process: seconds per run (min,
median, max over the layouts), how many succeeded, and each pipeline step's share of the
time. Then ``--trials`` 7-follower trials (spread 150, every method in turn, as
trial.py) per second. Each figure is printed beside its goal with their ratios (median
and max against the goal). Runs are deterministic, so each layout is run ``--repeat``
times and timed by its fastest run, and the trial rate by the fastest pass over the
trials: on a shared or virtual machine the slower repeats measure the neighbours, not
the code. The kernels are compiled (or loaded from numba's cache) before anything is
timed.

Last, the floor under the 7-follower rate: the same trials once more with every call
into `polyform_gui.core.kernels` timed, and the rate the trials would run at if nothing
but those compiled calls took any time (the pipeline's numpy, scipy and Python at zero
cost), for the identification at the start and for the rest of the run.
"""

from __future__ import annotations

import argparse
import functools
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from scale import geometry

from polyform_gui.core import identification, kernels
from polyform_gui.core import scenario as S
from polyform_gui.core.simulation import simulate

GOALS = {50: 2.0, 100: 6.0}
RATE_GOAL = 70.0  # 7-follower trials per second


def _shares(timings: dict[str, float]) -> str:
    total = sum(timings.values()) or 1.0
    top = sorted(timings.items(), key=lambda kv: -kv[1])[:5]
    return ", ".join(f"{k.removeprefix('execute: ')} {100 * v / total:.0f}%" for k, v in top)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--sizes", default="50,100")
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    reps = max(1, args.repeat)
    warm = S.random_scenario(3, 150.0, np.random.default_rng(0))
    simulate(warm, warm.method)  # compile or load every kernel once
    print(
        f"{'N':>4} {'min s':>6} {'median':>6} {'max s':>6} {'goal':>5} {'med/goal':>8} "
        f"{'max/goal':>8} {'ok':>5}  time"
    )
    for n in (int(v) for v in args.sizes.split(",")):
        spread, side = geometry(n)
        base = S.Scenario(arena=S.Arena(side, side), solver="exact")
        secs: list[float] = []
        ok = 0
        timings: dict[str, float] = {}
        for k in range(args.seeds):
            s = S.random_scenario(n, spread, np.random.default_rng(1000 * n + k), base=base)
            best = float("inf")
            for _ in range(reps):
                t0 = time.perf_counter()
                run = simulate(s, "least-power")
                best = min(best, time.perf_counter() - t0)
            secs.append(best)
            ok += bool(run.metrics.success)
            for step, v in run.timings.items():
                timings[step] = timings.get(step, 0.0) + v
        med = statistics.median(secs)
        goal = GOALS.get(n, float("nan"))
        print(
            f"{n:>4} {min(secs):6.2f} {med:6.2f} {max(secs):6.2f} {goal:5.1f} "
            f"{med / goal:7.2f}x {max(secs) / goal:7.2f}x {ok:>2}/{args.seeds}  {_shares(timings)}"
        )
    rng = np.random.default_rng(7)
    trials = [S.random_scenario(7, 150.0, rng) for _ in range(args.trials)]
    timings = {}
    fastest = float("inf")
    for rep in range(reps):
        t0 = time.perf_counter()
        for k, s in enumerate(trials):
            run = simulate(s, S.METHODS[k % len(S.METHODS)])
            if rep == 0:
                for step, v in run.timings.items():
                    timings[step] = timings.get(step, 0.0) + v
        fastest = min(fastest, time.perf_counter() - t0)
    rate = len(trials) / fastest
    print(
        f"7-follower trials: {rate:.1f}/s, goal {RATE_GOAL:.0f}/s "
        f"({rate / RATE_GOAL:.2f}x of it)  {_shares(timings)}"
    )
    floor(trials)


def floor(trials: list[S.Scenario]) -> None:
    """Time every call into the compiled kernels over ``trials``, apart inside and
    outside the identification at the start, and print the rate they alone allow."""
    spent = {"identification": 0.0, "rest": 0.0}
    each: dict[str, float] = {}
    inside = [False]

    def timed(fn: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(fn)
        def call(*args: Any, **kw: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kw)
            finally:
                dt = time.perf_counter() - t0
                spent["identification" if inside[0] else "rest"] += dt
                each[fn.__name__] = each.get(fn.__name__, 0.0) + dt

        return call

    def marked(fn: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(fn)
        def call(*args: Any, **kw: Any) -> Any:
            inside[0] = True
            try:
                return fn(*args, **kw)
            finally:
                inside[0] = False

        return call

    names = [n for n, f in vars(kernels).items() if hasattr(f, "py_func")]
    saved = {n: getattr(kernels, n) for n in names}
    localize = identification.localize
    try:
        for n in names:
            setattr(kernels, n, timed(saved[n]))
        identification.localize = marked(localize)
        t0 = time.perf_counter()
        for k, s in enumerate(trials):
            simulate(s, S.METHODS[k % len(S.METHODS)])
        total = time.perf_counter() - t0
    finally:
        for n in names:
            setattr(kernels, n, saved[n])
        identification.localize = localize
    compiled = sum(spent.values())
    per = 1000.0 / len(trials)
    print(
        f"7-follower trials, compiled kernels only: {per * compiled:.1f} ms a trial of "
        f"{per * total:.1f} (identification {per * spent['identification']:.1f}, the rest "
        f"{per * spent['rest']:.1f}): at most {len(trials) / compiled:.0f} trials/s, "
        f"{len(trials) / spent['rest']:.0f}/s without the identification"
    )
    top = sorted(each.items(), key=lambda kv: -kv[1])[:6]
    print("  of which " + ", ".join(f"{k} {per * v:.1f} ms" for k, v in top))


if __name__ == "__main__":
    main()
