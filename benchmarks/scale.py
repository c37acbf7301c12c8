"""Success, time per run and localisation error from 3 to 100 followers.

    python benchmarks/scale.py [--trials 50] [--big-trials 10] [--sizes 3,5,7,10,20,30,50,100]
                               [--workers 2] [--first-trial 0] [--default-only]
                               [--closed-only]

Cells: every size N crossed with both objectives (least power, minimum time), guidance
(closed vs open loop) and localisation (leader-only vs cooperative), at default noise.
The arena and the spread grow with N so that the formation fits and the density of the
start layout stays that of 7 followers in a 150-square (printed per size): spread =
150 sqrt((N + 1) / 8), arena side = max(500, 2 (formation radius + spread / 2) + 60).
Trials are seeded (trial k of size N draws its layout from seed 1000 N + k, or
1000 N + F + k with ``--first-trial F``, to run other layouts), so every cell of one
size runs the same layouts.

Per cell: success % with its Wilson 95 % interval, mean completion time of the successful
runs, localisation error (mean and p95 over followers) at the start and at arrival, and
seconds per run (one core each). Last, where the time of a closed-loop cooperative run
goes, per pipeline step.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from polyform_gui.core import scenario as S  # noqa: E402
from polyform_gui.core.formation import auto_radius  # noqa: E402

METHODS = ("least-power", "minimum-time")
GUIDANCE = ("closed-loop", "open-loop")
MODES = ("leader", "cooperative")


def geometry(n: int) -> tuple[float, float]:
    """(spread, arena side) for n followers, as in the module docstring."""
    spread = 150.0 * math.sqrt((n + 1) / 8.0)
    side = max(500.0, 2.0 * (auto_radius(n, 10.0) + spread / 2.0) + 60.0)
    return spread, side


def trial(args: tuple[int, int, str, str, str]) -> dict:
    n, k, method, guidance, mode = args  # k: the seed's offset, 1000 n + k
    from polyform_gui.core.simulation import simulate

    spread, side = geometry(n)
    base = S.Scenario(
        arena=S.Arena(side, side),
        solver="exact",
        motion=dataclasses.replace(S.MotionSpec(), guidance=guidance),
        localization=S.LocalizationSpec(mode),
    )
    s = S.random_scenario(n, spread, np.random.default_rng(1000 * n + k), base=base)
    t0 = time.perf_counter()
    run = simulate(s, method)
    sec = time.perf_counter() - t0
    m = run.metrics
    start = [
        math.hypot(f.estimated_pose[0] - f.true_pose[0], f.estimated_pose[1] - f.true_pose[1])
        for f in run.followers
        if f.estimated_pose is not None
    ]
    end = [
        math.hypot(f.final_estimate[0] - f.final_pose[0], f.final_estimate[1] - f.final_pose[1])
        for f in run.followers
        if f.final_estimate is not None
    ]
    return {
        "success": m.success,
        "localised_all": m.localised == n,
        "collisions": m.collisions,
        "time": m.completion_time,
        "start": start,
        "end": end,
        "sec": sec,
        "timings": run.timings,
        "failure": m.failure,
    }


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (100 * max(0.0, c - h), 100 * min(1.0, c + h))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=50, help="trials per cell up to N = 30")
    ap.add_argument("--big-trials", type=int, default=10, help="trials per cell at N >= 50")
    ap.add_argument("--sizes", default="3,5,7,10,20,30,50,100")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--first-trial",
        type=int,
        default=0,
        help="trial k of size N draws its layout from seed 1000 N + FIRST_TRIAL + k",
    )
    ap.add_argument("--closed-only", action="store_true", help="skip the open-loop cells")
    ap.add_argument(
        "--default-only",
        action="store_true",
        help="only the default cells (closed loop, cooperative), both objectives",
    )
    args = ap.parse_args()
    if args.first_trial < 0 or args.first_trial + max(args.trials, args.big_trials) > 1000:
        ap.error("--first-trial: the seeds 1000 N + FIRST_TRIAL + k must stay below 1000 (N + 1)")
    sizes = [int(v) for v in args.sizes.split(",")]
    guidance = GUIDANCE[:1] if args.closed_only or args.default_only else GUIDANCE
    modes = ("cooperative",) if args.default_only else MODES
    print(f"{'N':>4} {'spread':>7} {'arena':>7}")
    for n in sizes:
        spread, side = geometry(n)
        print(f"{n:>4} {spread:7.1f} {side:7.1f}")
    print()
    head = (
        f"{'N':>4} {'method':<13}{'guidance':<12}{'loc':<12}{'success %':>10} {'95 % CI':>13}"
        f" {'time s':>7} {'err0':>6} {'p95':>6} {'err1':>6} {'p95':>6} {'s/run':>6}  failures"
    )
    print(head)
    step_time: dict[str, float] = {}
    first = args.first_trial
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for n in sizes:
            trials = args.trials if n <= 30 else args.big_trials
            for g in guidance:
                for mode in modes:
                    for method in METHODS:
                        jobs = [(n, first + k, method, g, mode) for k in range(trials)]
                        rows = list(pool.map(trial, jobs))
                        ok = sum(r["success"] for r in rows)
                        lo, hi = wilson(ok, trials)
                        t = [r["time"] for r in rows if r["success"]]
                        e0 = np.concatenate([r["start"] for r in rows]) if rows else np.zeros(0)
                        e1 = np.concatenate([r["end"] for r in rows]) if rows else np.zeros(0)
                        sec = np.mean([r["sec"] for r in rows])
                        bad = [r for r in rows if r["collisions"] and r["localised_all"]]
                        why = {}
                        for r in rows:
                            if not r["success"]:
                                key = r["failure"].split(";")[0].split(" at t")[0][:40]
                                why[key] = why.get(key, 0) + 1
                        print(
                            f"{n:>4} {method:<13}{g:<12}{mode:<12}{100 * ok / trials:10.1f}"
                            f" {f'{lo:.1f}-{hi:.1f}':>13} {np.mean(t) if t else math.nan:7.2f}"
                            f" {e0.mean():6.2f} {np.percentile(e0, 95):6.2f}"
                            f" {e1.mean():6.3f} {np.percentile(e1, 95):6.3f} {sec:6.2f}"
                            f"  collisions with all localised: {len(bad)}; {why}",
                            flush=True,
                        )
                        if g == "closed-loop" and mode == "cooperative":
                            for r in rows:
                                for kk, v in r["timings"].items():
                                    step_time[f"{n}:{kk}"] = step_time.get(f"{n}:{kk}", 0) + v
    print("\nwhere the time of a closed-loop cooperative run goes (share per step):")
    for n in sizes:
        tot = sum(v for k, v in step_time.items() if k.startswith(f"{n}:"))
        parts = {k.split(":", 1)[1]: v / tot for k, v in step_time.items() if k.startswith(f"{n}:")}
        print(f"{n:>4} " + "  ".join(f"{k} {100 * v:4.1f}%" for k, v in parts.items()))


if __name__ == "__main__":
    main()
