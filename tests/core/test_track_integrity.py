"""Track integrity in the closed loop: the leader notices when a filter follows the
wrong robot (a swap at identification) or no robot at all, and forgets that follower.

Expectations are computed here independently: Mahalanobis distances by scipy, the
chi-square gate by scipy.stats, the beams that see through a disc by a plain loop over
every beam, and the engine's behaviour against the same runs with the checks off.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats
from scipy.spatial.distance import mahalanobis

from polyform_gui.core import estimation, simulation
from polyform_gui.core import scenario as S
from polyform_gui.core.assignment import assign
from polyform_gui.core.formation import formation_goals
from polyform_gui.core.lidar import LidarSpec, measure, true_ranges

R = 10.0


def test_gate_is_the_chi_square_quantile() -> None:
    assert pytest.approx(stats.chi2.isf(1e-6, 3), abs=1e-3) == estimation.CONSISTENCY_GATE


def test_update_distances_match_scipy_mahalanobis() -> None:
    g = np.random.default_rng(4)
    m = 40
    a = g.normal(size=(m, 3, 3))
    cov = a @ a.transpose(0, 2, 1) + 0.1 * np.eye(3)
    prior = g.uniform(-100, 100, (m, 3))
    prior[:, 2] = g.uniform(-math.pi, math.pi, m)
    step = g.normal(size=(m, 3))
    post = prior + step
    post[:, 2] += 2.0 * math.pi * g.integers(-2, 3, m)  # the same heading, turned whole
    got = estimation.update_distances(prior, cov, post)
    for i in range(m):
        want = mahalanobis(step[i], np.zeros(3), np.linalg.inv(cov[i])) ** 2
        assert got[i] == pytest.approx(want, rel=1e-9)
    # a singular covariance is no test, the others still are
    cov[3] = 0.0
    got = estimation.update_distances(prior, cov, post)
    assert got[3] == 0.0
    assert got[4] == pytest.approx(mahalanobis(step[4], np.zeros(3), np.linalg.inv(cov[4])) ** 2)


def _see_through_by_hand(ranges0, mean, cov, j, r, step, noise):
    """Every beam of the leader, one at a time: does it pass within r/2 of follower j's
    estimated centre, and if so did it return, and from beyond the disc's far margin?"""
    lx, ly, lth = mean[0]
    cx, cy = mean[j, 0], mean[j, 1]
    sig = math.sqrt(cov[j, 0, 0] + cov[j, 1, 1])
    back = through = 0
    for b, rho in enumerate(ranges0):
        ang = lth + b * step
        ux, uy = math.cos(ang), math.sin(ang)
        wx, wy = cx - lx, cy - ly
        along = wx * ux + wy * uy
        across = abs(wx * uy - wy * ux)
        if along <= 0 or across > 0.5 * r + 1e-12 or sig > 0.25 * r:
            continue
        if not math.isfinite(rho):
            continue
        entry = along - math.sqrt(r * r - across * across)
        back += 1
        if rho > entry + r + 3 * sig + 3 * noise * entry:
            through += 1
    return back, through


@pytest.mark.parametrize("step_deg", [1.0, 2.0])
def test_leader_misses_counts_the_beams_that_see_through(step_deg: float) -> None:
    spec = LidarSpec(step_deg=step_deg, max_range=600.0, noise_frac=0.01)
    leader = (250.0, 250.0, 0.3)
    present = np.array([leader, (320.0, 260.0, 0.0), (180.0, 170.0, 1.0), (250.0, 360.0, 2.0)])
    g = np.random.default_rng(1)
    cov = np.zeros((4, 3, 3))
    cov[1:] = np.diag([0.5, 0.5, 0.01])
    which = np.array([1, 2, 3])
    # every follower there: the beams end on them
    ranges = measure(true_ranges(present, R, spec, (500.0, 500.0))[0], spec, g)[0]
    back, through = estimation.leader_misses(
        ranges, present, cov, which, R, spec.step_rad, spec.noise_frac, spec.max_range
    )
    for i, j in enumerate(which):
        assert (back[i], through[i]) == _see_through_by_hand(
            ranges, present, cov, j, R, spec.step_rad, spec.noise_frac
        )
    assert (back >= estimation.MISS_BEAMS).all() and (through == 0).all()
    # followers 2 and 3 are not where the leader believes: its beams run on to the walls
    absent = present.copy()
    absent[2] = (60.0, 430.0, 0.0)
    absent[3] = (440.0, 60.0, 0.0)
    clean = measure(true_ranges(absent, R, spec, (500.0, 500.0))[0], spec, g)[0]
    back, through = estimation.leader_misses(
        clean, present, cov, which, R, spec.step_rad, spec.noise_frac, spec.max_range
    )
    assert through[0] == 0
    assert (through[1:] >= estimation.MISS_BEAMS).all() and (through[1:] == back[1:]).all()
    dropped = clean.copy()
    dropped[g.random(dropped.shape) < 0.3] = np.inf  # beams with no return count in neither
    back_d, through_d = estimation.leader_misses(
        dropped, present, cov, which, R, spec.step_rad, spec.noise_frac, spec.max_range
    )
    for i, j in enumerate(which):
        assert (back_d[i], through_d[i]) == _see_through_by_hand(
            dropped, present, cov, j, R, spec.step_rad, spec.noise_frac
        )
    assert (through_d[1:] == back_d[1:]).all() and back_d.sum() < back.sum()
    # too uncertain a position is not looked at
    vague = cov.copy()
    vague[2] = np.diag([9.0, 9.0, 0.01])
    back_v, through_v = estimation.leader_misses(
        clean, present, vague, which, R, spec.step_rad, spec.noise_frac, spec.max_range
    )
    assert (back_v[1], through_v[1]) == (0, 0) and through_v[2] == through[2]


def _swapped(seed: int):
    s = S.random_scenario(5, 150.0, np.random.default_rng(seed))
    true0 = s.poses()
    goals = formation_goals(s)
    a = assign(simulation.cost_matrix(true0[1:, :2], goals), "sum", "exact")
    believed = true0.copy()
    believed[[1, 2]] = believed[[2, 1]]
    return s, goals[a.goal_of], believed


def test_swapped_followers_are_forgotten_before_they_collide(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The leader starts with F1 and F2 swapped (each believed where the other stands).
    With the checks, no run has a collision, and each forgets F1 or F2 within its first
    second; with the checks off the same runs collide."""
    seeds = range(8)
    for seed in seeds:
        s, goals, believed = _swapped(seed)
        ex = simulation.execute(s, goals, believed=believed)
        assert ex.collisions == 0, (seed, [e for e in ex.events if e.kind == "collision"])
        lost = [e for e in ex.events if e.kind == "lost" and e.robot in (1, 2)]
        assert lost and lost[0].t <= 1.0, (seed, lost)
    monkeypatch.setattr(estimation, "CONSISTENCY_GATE", math.inf)
    monkeypatch.setattr(estimation, "MISS_BEAMS", 10**6)
    cases = [_swapped(seed) for seed in seeds]
    blind = [simulation.execute(s, goals, believed=believed) for s, goals, believed in cases]
    assert sum(ex.collisions for ex in blind) >= 3
    assert not any(e.kind == "lost" for ex in blind for e in ex.events)


def test_a_swap_found_again_ends_on_the_right_vertices() -> None:
    """Every follower forgotten is found again, as itself, and every follower ends on
    its own vertex."""
    for seed in range(8):
        s, goals, believed = _swapped(seed)
        ex = simulation.execute(s, goals, believed=believed)
        lost = sorted({e.robot for e in ex.events if e.kind == "lost"})
        found = sorted({e.robot for e in ex.events if e.kind == "found"})
        assert {1, 2} & set(lost) and found == lost, (seed, lost, found)
        final = ex.frames[-1]
        err = np.hypot(*(final[1:, :2] - goals).T)
        assert (err <= s.motion.goal_tolerance).all(), (seed, err)


def test_no_false_alarms_on_ordinary_runs() -> None:
    """Twelve ordinary runs, both localisation modes: no follower is ever forgotten,
    so the checks change nothing where identification was right."""
    for seed in range(12):
        s = S.random_scenario(7, 150.0, np.random.default_rng(40 + seed))
        if seed % 2:
            s = S.validate(dataclasses.replace(s, localization=S.LocalizationSpec("leader")))
        run = simulation.simulate(s, "least-power")
        assert not [e for e in run.events if e.kind == "lost"], seed


def test_the_benchmark_swap_no_longer_collides() -> None:
    """benchmarks/scale.py, 7 followers, trial 275: the first identification swaps F5
    and F6. The leader notices at the first sweep, finds both again, and the run
    succeeds without a collision."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from scale import geometry

    spread, side = geometry(7)
    base = S.Scenario(arena=S.Arena(side, side), solver="exact")
    s = S.random_scenario(7, spread, np.random.default_rng(7275), base=base)
    run = simulation.simulate(s, "least-power")
    est0, true0 = run.estimates[0], s.poses()
    wrong = [j for j in range(1, 8) if math.hypot(*(est0[j, :2] - true0[j, :2])) > 2 * R]
    assert wrong == [5, 6], "the layout no longer starts with a swap"
    assert sorted(e.robot for e in run.events if e.kind == "lost") == [5, 6]
    assert run.metrics.collisions == 0
    assert run.metrics.success, run.metrics.failure
