"""Trials per second of the whole pipeline (scan -> execute) and the share of each step.

    python benchmarks/trial.py [--trials 30]

For N = 3..7 followers on random layouts (spread 150), every method in turn; prints
trials per second of the closed loop (the default) and, on the same layouts in the same
run, of the open loop (the engine before the closed loop), their ratio, and, from the
closed-loop Runs' own step timings, the share of the time each pipeline step took.
"""

from __future__ import annotations

import argparse
import dataclasses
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


def _rate(scenarios: list[S.Scenario], shares: dict[str, float] | None) -> float:
    start = time.perf_counter()
    for k, s in enumerate(scenarios):
        run = simulate(s, S.METHODS[k % len(S.METHODS)])
        if shares is not None:
            for step in STEPS:
                shares[step] += run.timings.get(step, 0.0)
    return len(scenarios) / (time.perf_counter() - start)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=30)
    args = ap.parse_args()
    names = [s.removeprefix("execute: ") for s in STEPS]
    print(
        f"{'N':>2} {'closed/s':>9} {'open/s':>7} {'ratio':>6}  "
        + "  ".join(f"{s:>9}" for s in names)
    )
    for n in range(3, 8):
        rng = np.random.default_rng(n)
        closed = [S.random_scenario(n, 150.0, rng) for _ in range(args.trials)]
        opened = [
            dataclasses.replace(s, motion=dataclasses.replace(s.motion, guidance="open-loop"))
            for s in closed
        ]
        shares = dict.fromkeys(STEPS, 0.0)
        rate_c = _rate(closed, shares)
        rate_o = _rate(opened, None)
        total = sum(shares.values())
        cells = "  ".join(f"{100 * shares[s] / total:8.1f}%" for s in STEPS)
        print(f"{n:>2} {rate_c:9.1f} {rate_o:7.1f} {rate_c / rate_o:5.2f}x  {cells}")


if __name__ == "__main__":
    main()
