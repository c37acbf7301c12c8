"""Success and completion time against the number of random obstacles (a Fig. 10-style sweep).

    python benchmarks/obstacles.py [--counts 0,2,5,10] [--trials 50] [--trials-at-10 200]
                                   [--seed 1] [--workers 1]

Five followers in the default 500 x 500 arena, spread 200, default settings (least
power, closed loop, cooperative localisation). Every trial is a row of
``polyform experiment --robots 5 --spread 200 --obstacles K --seed 1``: its robots come
from the trial's layout seed, and its K obstacles from the same seed's obstacle stream
(`scenario.with_random_obstacles`), so trial t has the same robots at every K (paired).
A trial whose obstacles cannot be placed is a failed row with its reason.

Per count: trials, success % with its Wilson 95 % interval, mean completion time of the
successful runs with its Student-t 95 % interval, obstacle contacts (total, and runs with
any), followers localised, re-plans per run, the share of followers whose planned route
passes within `NEAR` of an obstacle (it goes round one), the closest any robot's centre
came to an obstacle over every tick of every run (the robot radius is 10), and seconds
per run. Last, per count, the mean difference in completion time from the same trial
without obstacles (paired, over the trials both solved).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from polyform_gui.core import experiments as ex  # noqa: E402
from polyform_gui.core.stats import t_interval, wilson_interval  # noqa: E402

ROBOTS = 5
SPREAD = 200.0
#: A route "goes round an obstacle" when it passes within this of one's surface (the
#: routes keep r + margin + 1 = 13 with the defaults).
NEAR = 18.0


def one(args: tuple[int, int, int]) -> dict:
    """One trial: the experiment row's metrics, plus how many followers' planned routes
    pass within `NEAR` of an obstacle's surface and the closest any robot came to one."""
    from polyform_gui.core.formation import FormationError
    from polyform_gui.core.obstacles import ObstacleField
    from polyform_gui.core.scenario import ScenarioError
    from polyform_gui.core.simulation import simulate

    k, trial, seed = args
    exp = ex.make_experiment(
        {"robots": [ROBOTS], "spread": [SPREAD], "obstacles": [k]}, trials=trial + 1, seed=seed
    )
    t0 = time.perf_counter()
    row = {"trial": trial, "near": 0, "clearance": math.inf}
    try:
        s, _ = ex.trial_scenario(exp.base, exp.configurations()[0], trial, seed)
        run = simulate(s)
    except (ScenarioError, FormationError) as exc:
        row.update(ex.failed_metrics(f"cannot set up: {exc}"))
        row["seconds"] = time.perf_counter() - t0
        return row
    m = run.metrics
    row.update(
        success=m.success,
        failure=m.failure,
        completion_time=m.completion_time,
        obstacle_contacts=m.obstacle_contacts,
        localised=m.localised,
        replans=m.replans,
    )
    if s.obstacles:
        field = ObstacleField.of(s.obstacles)
        for p in run.paths:
            if p is not None and field.clearance(p.sample(1.0)[:, :2]).min() < NEAR:
                row["near"] += 1
        xy = run.trajectory[:, :, :2].reshape(-1, 2)
        row["clearance"] = float(field.clearance(xy).min())
    row["seconds"] = time.perf_counter() - t0
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--counts", default="0,2,5,10")
    parser.add_argument("--trials", type=int, default=50, help="trials per count but 10")
    parser.add_argument("--trials-at-10", type=int, default=200)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args(argv)
    counts = [int(v) for v in args.counts.split(",")]
    jobs = [
        (k, t, args.seed)
        for k in counts
        for t in range(args.trials_at_10 if k == 10 else args.trials)
    ]
    t0 = time.perf_counter()
    if args.workers > 1:
        with ProcessPoolExecutor(args.workers) as pool:
            rows = list(pool.map(one, jobs, chunksize=4))
    else:
        rows = [one(j) for j in jobs]
    wall = time.perf_counter() - t0
    print(f"{ROBOTS} followers, arena 500 x 500, spread {SPREAD:g}, seed {args.seed}")
    head = (
        f"{'obstacles':>9} {'trials':>6} {'success % [95 % CI]':>22} "
        f"{'completion s [95 % CI]':>24} {'contacts':>8} {'runs w/':>7} "
        f"{'localised':>9} {'replans':>7} {'near':>5} {'closest':>7} {'s/run':>6}"
    )
    print(head)
    for k in counts:
        mine = [r for r, j in zip(rows, jobs, strict=True) if j[0] == k]
        n = len(mine)
        ok = [r for r in mine if r["success"]]
        lo, hi = wilson_interval(len(ok), n)
        times = [float(r["completion_time"]) for r in ok]
        if times:
            mean, tlo, thi = t_interval(times)
            ctime = f"{mean:.2f} [{tlo:.2f}, {thi:.2f}]"
        else:
            ctime = "-"
        contacts = sum(int(r["obstacle_contacts"] or 0) for r in mine)
        touched = sum(1 for r in mine if (r["obstacle_contacts"] or 0) > 0)
        found = sum(int(r["localised"] or 0) for r in mine) / (ROBOTS * n)
        replans = sum(int(r["replans"] or 0) for r in mine) / n
        secs = sum(r["seconds"] for r in mine) / n
        near = sum(r["near"] for r in mine) / (ROBOTS * n)
        closest = min(r["clearance"] for r in mine)
        print(
            f"{k:>9} {n:>6} {100.0 * len(ok) / n:>7.1f} [{100 * lo:5.1f}, {100 * hi:5.1f}] "
            f"{ctime:>24} {contacts:>8} {touched:>7} {100 * found:>8.1f}% {replans:>7.2f} "
            f"{100 * near:>4.0f}% {closest:>7.2f} {secs:>6.2f}"
        )
        for r in mine:
            if not r["success"]:
                print(f"{'':>9} trial {r['trial']}: {r['failure']}")
    if 0 in counts:
        base = {r["trial"]: r for r, j in zip(rows, jobs, strict=True) if j[0] == 0}
        for k in counts:
            if k == 0:
                continue
            pairs = [
                float(r["completion_time"]) - float(base[r["trial"]]["completion_time"])
                for r, j in zip(rows, jobs, strict=True)
                if j[0] == k and r["success"] and r["trial"] in base and base[r["trial"]]["success"]
            ]
            if pairs:
                mean, lo, hi = t_interval(pairs, floor=None)
                print(
                    f"completion with {k} obstacles minus without, same layouts: "
                    f"{mean:+.2f} s [{lo:+.2f}, {hi:+.2f}] over {len(pairs)} pairs"
                )
    print(f"{len(rows)} runs in {wall:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
