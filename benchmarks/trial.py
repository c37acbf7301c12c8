"""Trials per second of the whole pipeline (scan -> execute) and the share of each step.

    python benchmarks/trial.py [--trials 30]

For N = 3..7 followers on random layouts (spread 150), every method in turn; prints
trials per second and, from the Run's own step timings, the share of the time each
pipeline step took.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from polyform_gui.core import scenario as S
from polyform_gui.core.simulation import simulate

STEPS = (
    "scan",
    "localise",
    "assign",
    "plan",
    "execute: steer",
    "execute: supervise",
    "execute: move",
    "execute: sense",
    "execute: record",
)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=30)
    args = ap.parse_args()
    names = [s.removeprefix("execute: ") for s in STEPS]
    print(f"{'N':>2} {'trials/s':>9}  " + "  ".join(f"{s:>9}" for s in names))
    for n in range(3, 8):
        rng = np.random.default_rng(n)
        scenarios = [S.random_scenario(n, 150.0, rng) for _ in range(args.trials)]
        shares = dict.fromkeys(STEPS, 0.0)
        start = time.perf_counter()
        for k, s in enumerate(scenarios):
            run = simulate(s, S.METHODS[k % len(S.METHODS)])
            for step in STEPS:
                shares[step] += run.timings.get(step, 0.0)
        elapsed = time.perf_counter() - start
        total = sum(shares.values())
        cells = "  ".join(f"{100 * shares[s] / total:8.1f}%" for s in STEPS)
        print(f"{n:>2} {args.trials / elapsed:9.1f}  {cells}")


if __name__ == "__main__":
    main()
