"""Is the leader's covariance honest? Position NEES of the cooperative filter, side by side.

    python benchmarks/consistency.py [--sizes 4,7,10,20,30] [--layouts 6]

For each size, ``--layouts`` seeded layouts at the scale benchmark's density (scale.py),
default settings (closed loop, cooperative localisation, least power, exact solver), run
twice: with the followers' full covariance (`estimation.correct_joint`, the default up
to `estimation.JOINT_UP_TO` tracked followers) and with each follower's own block alone
(`estimation.correct`, what the engine did before; forced by setting `JOINT_UP_TO` to 0).
For every follower the leader tracks, in the middle of the run and at its end, the
position NEES e^T P^-1 e (e: the estimate's position error against the truth, P: its
2 x 2 covariance). A consistent filter's NEES follows chi-square with 2 degrees of
freedom: mean 2, and above 13.8 one time in a thousand. Also printed: the mean error and
the mean claimed 1-sigma at the end. The layouts are the same for both filters.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from scale import geometry

from polyform_gui.core import estimation
from polyform_gui.core import scenario as S
from polyform_gui.core.simulation import simulate


def nees(n: int, layouts: int) -> tuple[list[float], list[float], list[float], list[float]]:
    """(NEES in the middle, NEES at the end, error at the end, 1-sigma at the end)."""
    spread, side = geometry(n)
    base = S.Scenario(arena=S.Arena(side, side), solver="exact")
    mid: list[float] = []
    end: list[float] = []
    err: list[float] = []
    sig: list[float] = []
    for k in range(layouts):
        s = S.random_scenario(n, spread, np.random.default_rng(1000 * n + k), base=base)
        run = simulate(s, "least-power")
        last = len(run.times) - 1
        for t_idx, out in ((last // 2, mid), (last, end)):
            for f in range(1, n + 1):
                m = run.estimates[t_idx, f]
                if not np.isfinite(m).all():
                    continue
                P = run.covariances[t_idx, f, :2, :2]
                e = run.trajectory[t_idx, f, :2] - m[:2]
                out.append(float(e @ np.linalg.solve(P, e)))
                if t_idx == last:
                    err.append(float(np.hypot(*e)))
                    sig.append(math.sqrt(float(np.trace(P)) / 2.0))
    return mid, end, err, sig


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="4,7,10,20,30")
    ap.add_argument("--layouts", type=int, default=6)
    args = ap.parse_args()
    up_to = estimation.JOINT_UP_TO
    print(
        f"{'N':>4} {'filter':12} {'NEES mid':>9} {'NEES end':>9} {'median':>7} "
        f"{'> 13.8':>7} {'err end':>8} {'1-sigma':>8}"
    )
    for n in (int(v) for v in args.sizes.split(",")):
        for name, limit in (("full", up_to), ("blocks", 0)):
            estimation.JOINT_UP_TO = limit
            try:
                mid, end, err, sig = nees(n, args.layouts)
            finally:
                estimation.JOINT_UP_TO = up_to
            e = np.array(end)
            label = name if n <= up_to or name == "blocks" else "blocks (>60)"
            print(
                f"{n:>4} {label:12} {np.mean(mid):9.1f} {e.mean():9.1f} {np.median(e):7.1f} "
                f"{np.mean(e > 13.8):7.1%} {np.mean(err):8.3f} {np.mean(sig):8.3f}"
            )


if __name__ == "__main__":
    main()
