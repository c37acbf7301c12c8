"""Identification in crowds: the batched refutation against scoring every hypothesis.

    python benchmarks/identification.py [--sizes 10,30,50,100]

For each N, one seeded layout at the scale benchmark's density (see scale.py) and one
noisy sweep per robot; `identification.localize` as it is, and with the batched
free-space refutation turned off (every hypothesis scored one by one, the way before it),
in the same run. Checks that both place every follower the same, bit for bit, and prints
both times and their ratio.
"""

from __future__ import annotations

import argparse
import time
from unittest import mock

import numpy as np
from scale import geometry

from polyform_gui.core import identification
from polyform_gui.core import scenario as S
from polyform_gui.core.lidar import sweep_all


def _keep_all(ctx, poses, known, known_xy, spot_xy, spot_g, j, by_spot):  # type: ignore[no-untyped-def]
    return by_spot


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="10,30,50,100")
    args = ap.parse_args()
    print(f"{'N':>4} {'batched s':>10} {'one by one s':>13} {'ratio':>6}  placed  same")
    for n in (int(v) for v in args.sizes.split(",")):
        spread, side = geometry(n)
        base = S.Scenario(arena=S.Arena(side, side))
        s = S.random_scenario(n, spread, np.random.default_rng(1000 * n), base=base)
        scans = sweep_all(
            s.poses(), s.robot.radius, s.lidar, (side, side), np.random.default_rng(0)
        )
        t0 = time.perf_counter()
        fast = identification.localize(scans, s.robot.radius, range_noise=s.lidar.noise_frac)
        t1 = time.perf_counter()
        with mock.patch.object(identification, "_not_refuted", _keep_all):
            plain = identification.localize(scans, s.robot.radius, range_noise=s.lidar.noise_frac)
        t2 = time.perf_counter()
        same = fast.estimates == plain.estimates and np.array_equal(fast.A, plain.A, equal_nan=True)
        print(
            f"{n:>4} {t1 - t0:10.2f} {t2 - t1:13.2f} {(t2 - t1) / (t1 - t0):5.1f}x"
            f"  {fast.n_localised:>3}/{n:<3} {'yes' if same else 'NO'}"
        )


if __name__ == "__main__":
    main()
