"""Is the leader's covariance honest? Position NEES of the cooperative filter, side by side.

    python benchmarks/consistency.py [--sizes 4,7,10,20,30,50,100] [--layouts 6]

For each size, ``--layouts`` seeded layouts at the scale benchmark's density (scale.py),
default settings (closed loop, cooperative localisation, least power, exact solver), run
twice: with the followers' full covariance (`estimation.correct_joint`, the default at
every team size, `estimation.JOINT_UP_TO`) and with each follower's own block alone
(`estimation.correct`, what the engine did before; forced by setting `JOINT_UP_TO` to 0).
For every follower the leader tracks, in the middle of the run and at its end, the
position NEES e^T P^-1 e (e: the estimate's position error against the truth, P: its
2 x 2 covariance). A consistent filter's NEES follows chi-square with 2 degrees of
freedom: mean 2, and above 13.8 one time in a thousand. Also printed: the mean error and
the mean claimed 1-sigma at the end. The layouts are the same for both filters.

    python benchmarks/consistency.py --standing [--sweeps 40] [--layouts 150]

The filter's sensor model alone: the leader and one follower standing ``d`` apart (30,
80, 160 and 250 units; heading and bearing drawn per layout), the follower's estimate
started 0.3 units off with that sigma, and the leader-only filter corrected by
``--sweeps`` sweeps of both. Printed: the mean error along the line of sight (radial)
and across it (tangential) with its standard error, each one's RMS beside the RMS of
the 1-sigma the filter claims in that direction, and the position NEES.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from scale import geometry

from polyform_gui.core import estimation
from polyform_gui.core import scenario as S
from polyform_gui.core.simulation import _Sensor, simulate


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


def standing(sweeps: int, layouts: int) -> None:
    """The table of ``--standing`` (module docstring)."""
    print(
        f"{'d':>5} {'radial mean':>11} {'(se)':>8} {'rms':>7} {'1-sigma':>7} "
        f"{'tangential rms':>14} {'1-sigma':>7} {'NEES':>5}"
    )
    base = S.Scenario(arena=S.Arena(1000, 1000), localization=S.LocalizationSpec("leader"))
    sense = _Sensor(base)
    tracked = np.array([False, True])
    for d in (30.0, 80.0, 160.0, 250.0):
        er, et, sr, st, nees = [], [], [], [], []
        for seed in range(layouts):
            rng = np.random.default_rng(seed)
            ang = rng.uniform(-math.pi, math.pi)
            true = np.array(
                [
                    [500.0, 500.0, rng.uniform(-3, 3)],
                    [500 + d * math.cos(ang), 500 + d * math.sin(ang), rng.uniform(-3, 3)],
                ]
            )
            mean = true.copy()
            mean[1, :2] += rng.normal(0, 0.3, 2)
            mean[1, 2] += rng.normal(0, 0.01)
            cov = np.zeros((2, 3, 3))
            cov[1] = np.diag([0.09, 0.09, 1e-4])
            for _ in range(sweeps):
                mean, cov, _ = sense.correct(sense.sweep(true, rng), mean, cov, tracked, wide=False)
            e = true[1, :2] - mean[1, :2]
            rad = np.array([math.cos(ang), math.sin(ang)])
            tan = np.array([-rad[1], rad[0]])
            P = cov[1, :2, :2]
            er.append(float(e @ rad))
            et.append(float(e @ tan))
            sr.append(float(rad @ P @ rad))
            st.append(float(tan @ P @ tan))
            nees.append(float(e @ np.linalg.solve(P, e)))
        r, t = np.array(er), np.array(et)
        print(
            f"{d:5.0f} {r.mean():+11.4f} {r.std() / math.sqrt(r.size):8.4f} "
            f"{math.sqrt(np.mean(r**2)):7.4f} {math.sqrt(np.mean(sr)):7.4f} "
            f"{math.sqrt(np.mean(t**2)):14.4f} {math.sqrt(np.mean(st)):7.4f} "
            f"{np.mean(nees):5.2f}"
        )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="4,7,10,20,30,50,100")
    ap.add_argument("--layouts", type=int, default=None, help="6; 150 with --standing")
    ap.add_argument("--standing", action="store_true", help="the sensor model alone")
    ap.add_argument("--sweeps", type=int, default=40, help="with --standing")
    args = ap.parse_args()
    if args.standing:
        standing(args.sweeps, args.layouts or 150)
        return
    args.layouts = args.layouts or 6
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
            label = name if n <= up_to or name == "blocks" else f"blocks (>{up_to})"
            print(
                f"{n:>4} {label:12} {np.mean(mid):9.1f} {e.mean():9.1f} {np.median(e):7.1f} "
                f"{np.mean(e > 13.8):7.1%} {np.mean(err):8.3f} {np.mean(sig):8.3f}"
            )


if __name__ == "__main__":
    main()
