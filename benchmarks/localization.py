"""Localisation accuracy (Step 1, eqs. 9-21): position and heading errors for LIDAR steps
of 1, 2 and 3 degrees, the paper's estimator (eqs. 16-21) vs. the known-radius circle fit,
noise on (RPLIDAR A1: 1 % of range) and off, over many seeded random scenarios.

Run: ``python benchmarks/localization.py [n_scenarios] [n_runs]`` (defaults 300, 40). A
scenario is the leader at (250, 250) heading 0 and 5 followers uniform in the 200 x 200
square around it, centres at least 30 apart, random headings; r = 10 in a 500 x 500
arena. This first part is the first look alone (`identification.localize`).

The second part is whole runs under the ``paper`` profile (`simulate`, least power,
5 followers, spread 200, ``n_runs`` seeds per row), the estimator switched between the
circle fit (``fit``, the filter at every sweep) and the paper's (``paper``, eqs. 16-21
from each sweep alone, `paper_localisation`): the mean distance between each follower's
final estimate and its true final position, the same at the first look, the share of
runs that succeeded, for LIDAR steps of 1 and 3 degrees, with the profile's exact ranges
and with 1 % range noise. The ratio is paper / fit (not given where the fit's error is
below 0.001: exact ranges leave it none).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from polyform_gui.core.identification import ESTIMATORS, localization_errors, localize  # noqa: E402
from polyform_gui.core.lidar import LidarSpec, sweep_all  # noqa: E402
from polyform_gui.core.scenario import (  # noqa: E402
    apply_profile,
    default_scenario,
    random_scenario,
)
from polyform_gui.core.simulation import simulate  # noqa: E402

ARENA = (500.0, 500.0)
R = 10.0
N_FOLLOWERS = 5


def scenario(seed: int) -> np.ndarray:
    g = np.random.default_rng(seed)
    pts = [(250.0, 250.0)]
    while len(pts) < N_FOLLOWERS + 1:
        p = (float(g.uniform(150, 350)), float(g.uniform(150, 350)))
        if all(math.hypot(p[0] - q[0], p[1] - q[1]) >= 30.0 for q in pts):
            pts.append(p)
    th = np.concatenate(([0.0], g.uniform(-math.pi, math.pi, N_FOLLOWERS)))
    return np.column_stack((np.array(pts), th))


def main(n: int) -> None:
    print(f"{n} scenarios x {N_FOLLOWERS} followers; errors over the localised followers")
    print(
        f"{'noise':>5} {'step':>4} {'estimator':>9} {'pos mean':>9} {'pos p95':>8} {'pos max':>8}"
        f" {'head mean':>10} {'head p95':>9} {'localised':>9} {'wrong':>5} {'ms/trial':>8}"
    )
    t_all = time.perf_counter()
    for noise in (0.01, 0.0):
        for step in (1.0, 2.0, 3.0):
            spec = LidarSpec(step_deg=step, noise_frac=noise)
            pos: dict[str, list[float]] = {e: [] for e in ESTIMATORS}
            head: dict[str, list[float]] = {e: [] for e in ESTIMATORS}
            spent = dict.fromkeys(ESTIMATORS, 0.0)
            for seed in range(n):
                poses = scenario(seed)
                scans = sweep_all(poses, R, spec, ARENA, np.random.default_rng(seed))
                for est in ESTIMATORS:
                    t0 = time.perf_counter()
                    loc = localize(scans, R, est)
                    spent[est] += time.perf_counter() - t0
                    p, h = localization_errors(loc, poses)
                    pos[est] += list(p)
                    head[est] += list(np.degrees(h))
            for est in ESTIMATORS:
                p, h = np.array(pos[est]), np.array(head[est])
                ok = ~np.isnan(p)
                wrong = int(np.sum(p[ok] > 2 * R))  # placed on the wrong robot or nowhere
                print(
                    f"{noise:>5.2f} {step:>3.0f}° {est:>9} {p[ok].mean():>9.3f}"
                    f" {np.percentile(p[ok], 95):>8.3f} {p[ok].max():>8.2f}"
                    f" {h[ok].mean():>9.3f}° {np.percentile(h[ok], 95):>8.3f}°"
                    f" {ok.mean():>9.1%} {wrong:>5d} {spent[est] / n * 1e3:>8.1f}"
                )
    print("position errors in arena units (px = cm), headings in degrees; 'wrong' = error > 2r")
    print(f"total {time.perf_counter() - t_all:.0f} s")


def closed_loop(n_runs: int) -> None:
    """Whole runs under the paper profile: final estimate errors, fit vs paper."""
    print()
    print(f"paper profile, whole runs: {n_runs} seeds x {N_FOLLOWERS} followers, least power")
    print(
        f"{'noise':>5} {'step':>4} {'estimator':>9} {'final err':>9} {'first err':>9}"
        f" {'success':>7} {'s/run':>6} {'ratio':>6}"
    )
    base = apply_profile(default_scenario(), "paper")
    for noise in (0.0, 0.01):
        for step in (1.0, 3.0):
            final: dict[str, float] = {}
            for est in ESTIMATORS:
                errs, first, ok = [], [], 0
                t0 = time.perf_counter()
                for seed in range(n_runs):
                    s = random_scenario(N_FOLLOWERS, 200.0, np.random.default_rng(seed), base=base)
                    lidar = replace(s.lidar, step_deg=step, noise_frac=noise)
                    s = replace(s, estimator=est, seed=seed, lidar=lidar)
                    m = simulate(s, "least-power").metrics
                    errs.append(m.arrival_error_mean)
                    first.append(m.localisation_error_mean)
                    ok += int(m.success)
                spent = (time.perf_counter() - t0) / n_runs
                final[est] = float(np.nanmean(errs))
                ratio = ""
                if est == "paper":  # exact ranges leave the fit no error to divide by
                    fit = final["fit"]
                    ratio = f"{final['paper'] / fit:>6.1f}" if fit > 1e-3 else f"{'-':>6}"
                print(
                    f"{noise:>5.2f} {step:>3.0f}° {est:>9} {final[est]:>9.3f}"
                    f" {np.nanmean(first):>9.3f} {ok / n_runs:>7.0%} {spent:>6.2f} {ratio}"
                )
    print("errors in arena units; final err: final estimate vs true final position")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300)
    closed_loop(int(sys.argv[2]) if len(sys.argv) > 2 else 40)
