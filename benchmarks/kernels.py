"""The compiled kernels against the numpy expressions they replaced: whole runs.

    python benchmarks/kernels.py [--sizes 7,20,50,100] [--repeat 3]

For each N, one seeded layout at the scale benchmark's density (see scale.py), run end
to end by `simulate` twice in the same process: as it is (the ray casting and the sensor
model, sightings, the joint correction and its Cholesky solves, free-space tests,
candidate pairs, circle fits and disc tests, the supervision checks, steering and
motion, the track checks (the leader's beams through each follower, the update's
Mahalanobis distances, estimates on one disc): compiled, in
`polyform_gui.core.kernels`), and with the numpy (and k-d tree) originals of those steps
(`tests/core/reference_kernels.py`) patched in.
Checks that both runs are the same bit for bit (trajectory, estimates, covariances,
events, metrics) and prints both times, their ratio, and where the compiled run's time
goes. Each side is the best of ``--repeat`` runs; the kernels are compiled (or loaded
from numba's cache) before timing.

Then the joint correction's covariance for m tracked followers, on one core: its 3 x 3
diagonal blocks read from the whole inverse (a Cholesky solve against the identity, as
below `estimation.BLOCK_INVERSE_FROM`) against the blocks alone from the inverted factor
(`estimation._inverse_blocks`, from it on), their ratio and their largest difference.
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import math
import sys
import time
from pathlib import Path
from unittest import mock

import numpy as np
from scale import geometry

from polyform_gui.core import estimation, identification, kernels, segmentation, simulation
from polyform_gui.core import scenario as S

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "core"))
import reference_kernels as ref  # noqa: E402


def _numpy_patches() -> list[mock._patch]:  # type: ignore[type-arg]
    return [
        mock.patch.object(simulation, "true_ranges", ref.true_ranges),
        mock.patch.object(simulation, "correct", ref.correct),
        mock.patch.object(simulation, "crowding", ref.crowding),
        mock.patch.object(identification._Context, "free_pairs", ref.free_pairs),
        mock.patch.object(
            identification._Context, "beams_through_references", ref.beams_through_references
        ),
        mock.patch.object(segmentation, "_fit_centre", ref._fit_centre),
        mock.patch.object(segmentation, "_keep_discs", ref.keep_discs),
        mock.patch.object(segmentation, "_rms_to_circle", ref.rms_to_circle),
        mock.patch.object(identification, "_pairs_within", ref.pairs_within),
        mock.patch.object(simulation, "steer", ref.steer),
        mock.patch.object(kernels, "move_and_predict", ref.move_and_predict),
        mock.patch.object(estimation, "leader_misses", ref.leader_misses),
        mock.patch.object(kernels, "supervise", ref.supervise),
        mock.patch.object(simulation._Sensor, "sweep", ref.sensor_sweep),
        mock.patch.object(simulation._Sensor, "hits", ref.sensor_hits),
        mock.patch.object(estimation, "update_distances", ref.update_distances),
        mock.patch.object(kernels, "merged_pairs", ref.merged_pairs),
    ]


def _digest(run: simulation.Run) -> str:
    h = hashlib.sha256()
    for a in (run.trajectory, run.estimates, run.covariances, run.times):
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(repr(run.metrics).encode())
    h.update(repr(run.events).encode())
    return h.hexdigest()


def _best(s: S.Scenario, repeat: int, numpy: bool) -> tuple[float, simulation.Run]:
    best, run = math.inf, None
    for _ in range(repeat):
        patches = _numpy_patches() if numpy else []
        for p in patches:
            p.start()
        try:
            t0 = time.perf_counter()
            run = simulation.simulate(s, s.method)
            best = min(best, time.perf_counter() - t0)
        finally:
            for p in patches:
                p.stop()
    assert run is not None
    return best, run


def _whole_blocks(c: np.ndarray, m: int) -> np.ndarray:
    from polyform_gui.core import estimation as E

    ii = 3 * np.arange(m)[:, None, None] + np.arange(3)[None, :, None]
    jj = 3 * np.arange(m)[:, None, None] + np.arange(3)[None, None, :]
    return E._cho_solve(c, np.eye(3 * m))[ii, jj]


def _blocks_table(repeat: int) -> None:
    from threadpoolctl import threadpool_limits

    from polyform_gui.core import estimation as E

    print(f"\n{'m':>4} {'whole ms':>9} {'blocks ms':>9} {'ratio':>6}  max rel diff")
    with threadpool_limits(1, user_api="blas"):
        for m in (10, 20, 30, 50, 100):
            g = np.random.default_rng(m)
            a = g.normal(size=(3 * m, 3 * m))
            H = a @ a.T + 3 * m * np.eye(3 * m)
            c = E._cho_factor(H)
            whole = functools.partial(_whole_blocks, c, m)
            blocks = functools.partial(E._inverse_blocks, c, m)
            times, outs = [], []
            for f in (whole, blocks):
                best = math.inf
                for _ in range(max(repeat, 1) * 20):
                    t0 = time.perf_counter()
                    out = f()
                    best = min(best, time.perf_counter() - t0)
                times.append(best)
                outs.append(out)
            diff = float(np.abs(outs[0] - outs[1]).max() / np.abs(outs[0]).max())
            print(
                f"{m:>4} {1e3 * times[0]:9.3f} {1e3 * times[1]:9.3f} "
                f"{times[0] / times[1]:5.2f}x  {diff:.1e}"
            )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="7,20,50,100")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    warm = S.random_scenario(3, 150.0, np.random.default_rng(0))
    simulation.simulate(warm, warm.method)  # compile or load every kernel once
    print(f"{'N':>4} {'kernels s':>10} {'numpy s':>8} {'ratio':>6}  same  kernels run: top steps")
    for n in (int(v) for v in args.sizes.split(",")):
        spread, side = geometry(n)
        base = S.Scenario(arena=S.Arena(side, side), solver="exact" if n > 7 else "heap")
        s = S.random_scenario(n, spread, np.random.default_rng(1000 * n), base=base)
        t_k, run_k = _best(s, args.repeat, numpy=False)
        t_n, run_n = _best(s, args.repeat, numpy=True)
        same = _digest(run_k) == _digest(run_n)
        total = sum(run_k.timings.values()) or 1.0
        top = sorted(run_k.timings.items(), key=lambda kv: -kv[1])[:4]
        steps = ", ".join(f"{k.removeprefix('execute: ')} {100 * v / total:.0f}%" for k, v in top)
        flag = "yes" if same else "NO"
        print(f"{n:>4} {t_k:10.2f} {t_n:8.2f} {t_n / t_k:5.1f}x  {flag:>4}  {steps}")
        if not same:
            raise SystemExit(f"N = {n}: the compiled run differs from the numpy run")
    _blocks_table(args.repeat)


if __name__ == "__main__":
    main()
