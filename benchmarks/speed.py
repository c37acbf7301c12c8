"""The closed loop's speed goals end to end on one core, this engine against an earlier
one, side by side in one run.

    python benchmarks/speed.py [--seeds 5] [--sizes 50,100] [--repeat 3] [--rounds 2]
                               [--against REV]

Goals (issue 29): one 50-follower run in at most 0.5 s, one 100-follower run in at most
2 s. For each size, ``--seeds`` seeded layouts at the scale benchmark's density
(scale.py), default settings (closed loop, cooperative localisation, least power, exact
solver), run end to end by `simulate` in a fresh interpreter for each engine: this tree
and ``--against`` (default `baseline.LAST_JIT_ENGINE`, the last engine numba compiled on
first use; ``none`` skips it). Seconds per run (min, median, max over the layouts), how
many succeeded, the median's ratio to the goal and to the other engine, and this
engine's three costliest pipeline steps. Runs are deterministic, so each layout is
timed by the fastest of ``--repeat`` runs in each of ``--rounds`` interpreters per
engine: on a shared machine the slower ones measure the neighbours, not the code; the
two engines' interpreters take turns, round after round (the other engine built first),
so that a machine that slows down meanwhile slows both; times are CPU seconds of the
measuring process (time.process_time). The 7-follower trial rate is benchmarks/trial.py's.
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
from pathlib import Path
from typing import cast

import baseline

GOALS = {50: 0.5, 100: 2.0}

MEASURE = """
import json, time
import numpy as np
from scale import geometry
from polyform_gui.core import scenario as S
from polyform_gui.core.simulation import simulate
try:  # a numba engine: compile (or load from its cache) every kernel before timing
    from polyform_gui.core import kernels
    kernels.warm()
except ImportError:
    pass
n, seeds, repeat = {n}, {seeds}, {repeat}
spread, side = geometry(n)
base = S.Scenario(arena=S.Arena(side, side), solver="exact")
simulate(S.random_scenario(n, spread, np.random.default_rng(1), base=base), "least-power")
secs, ok, timings = [], 0, {{}}
for k in range(seeds):
    s = S.random_scenario(n, spread, np.random.default_rng(1000 * n + k), base=base)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        run = simulate(s, "least-power")
        best = min(best, time.process_time() - t0)
    secs.append(best)
    ok += bool(run.metrics.success)
    for step, v in run.timings.items():
        timings[step] = timings.get(step, 0.0) + v
print(json.dumps({{"secs": secs, "ok": ok, "timings": timings}}))
"""


def _top(timings: dict[str, float]) -> str:
    total = sum(timings.values()) or 1.0
    top = sorted(timings.items(), key=lambda kv: -kv[1])[:3]
    return ", ".join(f"{k.removeprefix('execute: ')} {100 * v / total:.0f}%" for k, v in top)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--sizes", default="50,100")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--against", default=baseline.LAST_JIT_ENGINE)
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    sizes = [int(v) for v in args.sizes.split(",")]

    def measure(where: Path, into: dict[int, dict]) -> None:
        for n in sizes:
            code = MEASURE.format(n=n, seeds=args.seeds, repeat=args.repeat)
            got = cast(dict, baseline.run_in(where, code))
            if n in into:  # each layout's fastest over the rounds
                got["secs"] = [min(a, b) for a, b in zip(into[n]["secs"], got["secs"], strict=True)]
                got["timings"] = into[n]["timings"]
            into[n] = got

    ours: dict[int, dict] = {}
    theirs: dict[int, dict] = {}
    with contextlib.ExitStack() as stack:
        where = None if args.against == "none" else stack.enter_context(baseline.tree(args.against))
        for _ in range(args.rounds):  # the two engines take turns, round after round
            measure(baseline.ROOT, ours)
            if where is not None:
                measure(where, theirs)
    head = f"{'N':>4} {'min s':>6} {'median':>6} {'max s':>6} {'goal':>5} {'med/goal':>8} {'ok':>5}"
    if theirs:
        head += f" {args.against + ' med':>12} {'speed-up':>8} {'ok':>5}"
    print(head + "  time")
    for n in sizes:
        secs = ours[n]["secs"]
        med, goal = statistics.median(secs), GOALS.get(n, float("nan"))
        row = (
            f"{n:>4} {min(secs):6.2f} {med:6.2f} {max(secs):6.2f} {goal:5.1f} "
            f"{med / goal:7.2f}x {ours[n]['ok']:>2}/{args.seeds}"
        )
        if theirs:
            their_med = statistics.median(theirs[n]["secs"])
            row += f" {their_med:12.2f} {their_med / med:7.2f}x {theirs[n]['ok']:>2}/{args.seeds}"
        print(row + "  " + _top(ours[n]["timings"]))


if __name__ == "__main__":
    main()
