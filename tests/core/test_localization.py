"""Localisation (Step 1, eqs. 9-21): accuracy, identification, relays, walls, symmetry."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from polyform_gui.core.geometry import ray_disc_distance
from polyform_gui.core.identification import localization_errors, localize
from polyform_gui.core.lidar import WALL, LidarSpec, Scan, sweep_all
from polyform_gui.core.segmentation import (
    ESTIMATORS,
    Cluster,
    disc_centre_fit,
    disc_centre_paper,
    segment_scan,
)

ARENA = (500.0, 500.0)
R = 10.0


def layout(
    g: np.random.Generator,
    n: int = 5,
    *,
    half: float = 100.0,
    sep: float = 30.0,
    box: tuple[float, float, float, float] | None = None,
) -> np.ndarray:
    """Leader at (250, 250) heading 0, followers uniform in a square, centres >= sep apart."""
    lo_x, hi_x, lo_y, hi_y = box or (250 - half, 250 + half, 250 - half, 250 + half)
    pts = [(250.0, 250.0)] if box is None else []
    while len(pts) < n + 1:
        p = (g.uniform(lo_x, hi_x), g.uniform(lo_y, hi_y))
        if all(math.hypot(p[0] - q[0], p[1] - q[1]) >= sep for q in pts):
            pts.append(p)
    th = np.concatenate(([0.0], g.uniform(-math.pi, math.pi, n)))
    return np.column_stack((np.array(pts), th))


def run(poses: np.ndarray, spec: LidarSpec, seed: int = 0, estimator: str = "fit"):
    scans = sweep_all(poses, R, spec, ARENA, np.random.default_rng(seed))
    loc = localize(scans, R, estimator)
    return scans, loc, *localization_errors(loc, poses)


def assert_right_or_none(pos: np.ndarray, head: np.ndarray, tol: float, tol_deg: float) -> None:
    ok = ~np.isnan(pos)
    assert np.all(pos[ok] < tol), pos
    assert np.all(np.degrees(head[ok]) < tol_deg), np.degrees(head)


# ------------------------------------------------------------------ disc centres


def _cluster(ranges: np.ndarray, angles: np.ndarray) -> Cluster:
    return Cluster(np.arange(len(ranges)), ranges, angles, (0.0, 0.0), 0.0, len(ranges))


def test_disc_centre_estimators_hand_geometry() -> None:
    # disc centred at (100, 0): beams at 0, +-1, +-2 degrees from the origin
    ang = np.radians(np.arange(-2, 3, 1.0))
    d = 100 * np.cos(ang) - np.sqrt(R**2 - (100 * np.sin(ang)) ** 2)
    c = _cluster(d, ang)
    assert disc_centre_paper(c, R) == pytest.approx((100.0, 0.0))  # shortest beam hits d - r
    assert disc_centre_fit(c, R) == pytest.approx((100.0, 0.0), abs=1e-9)
    # centre 0.4 degrees off the nearest beam: the paper's estimate errs sideways by
    # about d sin(0.4 deg) = 0.7, the fit does not
    rot = math.radians(0.4)
    centre = np.array([[100 * math.cos(rot), 100 * math.sin(rot)]])
    ang = np.radians(np.arange(-6, 7, 1.0))
    u = np.column_stack((np.cos(ang), np.sin(ang)))
    d = ray_disc_distance(np.zeros((len(ang), 2)), u, centre, R)[:, 0]
    ok = np.isfinite(d)
    c2 = _cluster(d[ok], ang[ok])
    assert disc_centre_fit(c2, R) == pytest.approx(tuple(centre[0]), abs=1e-9)
    px, py = disc_centre_paper(c2, R)
    assert math.hypot(px - centre[0, 0], py - centre[0, 1]) == pytest.approx(
        100 * math.sin(rot), rel=0.05
    )


def test_fit_falls_back_to_paper_with_two_hits() -> None:
    c = _cluster(np.array([50.0, 51.0]), np.radians([0.0, 1.0]))
    assert disc_centre_fit(c, R) == disc_centre_paper(c, R)


def test_unknown_estimator() -> None:
    scans = sweep_all([[250, 250, 0.0]], R, LidarSpec(), ARENA, np.random.default_rng(0))
    with pytest.raises(ValueError, match="estimator"):
        localize(scans, R, "median")
    assert ESTIMATORS == ("fit", "paper")


# ------------------------------------------------------------------ segmentation


def test_segment_wraps_around_360() -> None:
    # a robot straight ahead is hit by beams 355..359 and 0..5: one cluster, not two
    scans = sweep_all(
        [[250, 250, 0.0], [330, 250, 0.0]],
        R,
        LidarSpec(noise_frac=0.0),
        ARENA,
        np.random.default_rng(0),
    )
    cl = segment_scan(scans[0], R)
    assert len(cl) == 1
    assert set(cl[0].beam_indices) == set(np.flatnonzero(scans[0].target == 1))
    assert cl[0].centre_local == pytest.approx((80.0, 0.0), abs=1e-6)


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_segmentation_drops_walls_near_walls_and_corners(noise: float) -> None:
    g = np.random.default_rng(11)
    spec = LidarSpec(noise_frac=noise)
    boxes = [(15, 70, 15, 485), (15, 130, 15, 130), (370, 485, 370, 485), (15, 485, 430, 485)]
    wall_clusters = robot_clusters = 0
    for t in range(40):
        poses = layout(g, 6, sep=25, box=boxes[t % 4])
        scans = sweep_all(poses, R, spec, ARENA, g)
        for s in scans:
            for c in segment_scan(s, R):
                tg = s.target[c.beam_indices]
                if np.mean(tg == WALL) > 0.5:
                    wall_clusters += 1
                else:
                    robot_clusters += 1
    assert robot_clusters > 500
    # noise-free: no wall piece survives; with noise, a rare one may (localize copes)
    assert wall_clusters <= (0 if noise == 0 else robot_clusters // 50)


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_no_estimate_on_a_wall(noise: float) -> None:
    g = np.random.default_rng(12)
    boxes = [(15, 70, 15, 485), (15, 130, 15, 130), (370, 485, 370, 485), (15, 485, 430, 485)]
    n_loc = 0
    for t in range(40):
        poses = layout(g, 6, sep=25, box=boxes[t % 4])
        _, loc, pos, head = run(poses, LidarSpec(noise_frac=noise), seed=t)
        assert_right_or_none(pos, head, 1.0 if noise == 0 else 5.0, 1.0 if noise == 0 else 5.0)
        for e in loc.estimates:
            if e is not None:
                assert R * 0.5 < e.x < ARENA[0] - R * 0.5 and R * 0.5 < e.y < ARENA[1] - R * 0.5
        n_loc += int(np.sum(~np.isnan(pos)))
    assert n_loc > 0.6 * 40 * 6


# ------------------------------------------------------------------ accuracy


def test_noise_free_one_degree_every_visible_follower_exact() -> None:
    spec = LidarSpec(noise_frac=0.0)
    for seed in range(50):
        poses = layout(np.random.default_rng(seed))
        scans, loc, pos, head = run(poses, spec, seed)
        seen = set(scans[0].target[scans[0].target >= 0].tolist())
        for j in range(1, len(poses)):
            if j in seen:
                assert loc.estimates[j - 1] is not None, (seed, j)
        assert_right_or_none(pos, head, 0.5, 1.0)


def test_matrices_a_and_b_noise_free() -> None:
    poses = layout(np.random.default_rng(5))
    scans, loc, pos, _ = run(poses, LidarSpec(noise_frac=0.0))
    n1 = len(poses)
    assert loc.A.shape == loc.B.shape == (n1, n1)
    assert np.all(np.diag(loc.A) == 0.0)
    for i in range(n1):
        for j in range(n1):
            if i == j or np.isnan(loc.A[i, j]):
                continue
            d = poses[j, :2] - poses[i, :2]
            assert loc.A[i, j] == pytest.approx(math.hypot(*d), abs=1e-6)  # eq. 14
            bearing = math.atan2(d[1], d[0]) - poses[i, 2]  # eq. 15 in robot i's frame
            assert math.cos(loc.B[i, j] - bearing) == pytest.approx(1.0, abs=1e-9)
    seen = np.isfinite(loc.A)
    assert seen[0, 1:].sum() >= 3
    # eq. 10 is symmetric wherever both robots saw each other
    both = seen & seen.T
    np.testing.assert_allclose(loc.A[both], loc.A.T[both], atol=1e-6)


def step_and_estimator_errors(n_scenarios: int) -> dict[tuple[float, str], np.ndarray]:
    """Position errors over seeded default-like scenarios with the default noise."""
    keys = [(1.0, "fit"), (3.0, "fit"), (3.0, "paper")]
    out: dict[tuple[float, str], list[float]] = {k: [] for k in keys}
    for seed in range(n_scenarios):
        poses = layout(np.random.default_rng(seed))
        for step in (1.0, 3.0):
            spec = LidarSpec(step_deg=step)
            scans = sweep_all(poses, R, spec, ARENA, np.random.default_rng(seed))
            for est in ESTIMATORS:
                if (step, est) in out:
                    pos, _ = localization_errors(localize(scans, R, est), poses)
                    out[(step, est)] += list(pos)
    return {k: np.array(v) for k, v in out.items()}


def check_step_and_estimator(err: dict[tuple[float, str], np.ndarray]) -> None:
    one, three, paper = err[(1.0, "fit")], err[(3.0, "fit")], err[(3.0, "paper")]
    assert np.nanmean(three) > np.nanmean(one)  # coarser steps, larger errors
    assert np.nanmean(three) < 0.7 * np.nanmean(paper)  # the fit beats the paper's estimate
    assert np.mean(np.isnan(one)) < 0.02 and np.mean(np.isnan(three)) < 0.05
    assert np.nanmax(three) < 10.0 and np.nanmax(paper) < 20.0  # no identity swaps


def test_error_grows_with_step_and_fit_beats_paper() -> None:
    check_step_and_estimator(step_and_estimator_errors(60))


@pytest.mark.slow
def test_error_grows_with_step_and_fit_beats_paper_200() -> None:
    check_step_and_estimator(step_and_estimator_errors(200))


# ------------------------------------------------------------------ identification


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_hidden_follower_placed_by_relay(noise: float) -> None:
    # F2 is behind F1 as the leader looks; F3 and F1 see it
    poses = np.array(
        [[250, 250, 0.0], [300, 250, 0.5], [350, 250, 2.0], [350, 330, -1.0], [180, 320, 0.7]]
    )
    for seed in range(4):
        scans, loc, pos, head = run(poses, LidarSpec(noise_frac=noise), seed)
        assert 2 not in scans[0].target
        assert_right_or_none(pos, head, 1.0, 1.0)
        e = loc.estimates[1]
        assert e is not None and e.how == "relay" and e.via in (1, 3, 4)


def test_follower_nobody_sees_is_none() -> None:
    poses = np.array([[100, 100, 0.0], [160, 100, 0.5], [130, 160, 2.0], [420, 420, 1.0]])
    spec = LidarSpec(noise_frac=0.0, max_range=150.0)
    scans, loc, pos, _ = run(poses, spec)
    assert loc.estimates[2] is None
    assert pos[:2] == pytest.approx([0.0, 0.0], abs=1e-6)


def polygon(n: int, radius: float, angles_deg: np.ndarray | None = None, spin: float = 0.0):
    ang = np.radians(angles_deg) if angles_deg is not None else 2 * np.pi * np.arange(n) / n
    ang = ang + spin
    rows = [[250.0, 250.0, 0.3]]
    rows += [
        [250 + radius * math.cos(a), 250 + radius * math.sin(a), 1.0 + 0.7 * i]
        for i, a in enumerate(ang)
    ]
    return np.array(rows)


@pytest.mark.parametrize("noise", [0.0, 0.01])
@pytest.mark.parametrize(("n", "radius", "spin"), [(5, 80, 0.0), (4, 120, 0.3), (6, 100, 1.0)])
def test_regular_polygon_right_or_none(noise: float, n: int, radius: float, spin: float) -> None:
    # Every follower sees the same picture from every vertex: unlabelled range scans
    # cannot tell the followers apart, so they must come back None, never swapped.
    for seed in range(3):
        _, loc, pos, head = run(polygon(n, radius, spin=spin), LidarSpec(noise_frac=noise), seed)
        assert_right_or_none(pos, head, 3.0, 2.0)


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_equal_distances_disambiguated_by_the_others(noise: float) -> None:
    # all followers 90 from the leader, irregular angles: distances to the leader match
    # every cluster, but each follower's view of the others fits one place only
    poses = polygon(5, 90, np.array([0, 50, 130, 200, 290]))
    for seed in range(3):
        _, loc, pos, head = run(poses, LidarSpec(noise_frac=noise), seed)
        assert_right_or_none(pos, head, 1.0, 1.0)
        assert loc.n_localised == 5


def test_localiser_reads_no_ground_truth() -> None:
    poses = layout(np.random.default_rng(21), 6)
    scans = sweep_all(poses, R, LidarSpec(), ARENA, np.random.default_rng(0))
    blind = [scans[0]] + [
        replace(s, target=np.full_like(s.target, -7), pose=(np.nan, np.nan, np.nan))
        for s in scans[1:]
    ]
    a, b = localize(scans, R), localize(blind, R)
    for ea, eb in zip(a.estimates, b.estimates, strict=True):
        assert ea == eb
    # and the leader's pose may come from the argument instead
    c = localize(
        [replace(scans[0], pose=(0.0, 0.0, 0.0))] + blind[1:], R, leader_pose=scans[0].pose
    )
    assert c.estimates == a.estimates


def test_robust_to_dropout_and_resolution() -> None:
    spec = LidarSpec(dropout=0.1, resolution=1.0)
    n_loc = 0
    for seed in range(20):
        poses = layout(np.random.default_rng(seed + 500))
        _, _, pos, head = run(poses, spec, seed)
        assert_right_or_none(pos, head, 5.0, 5.0)
        n_loc += int(np.sum(~np.isnan(pos)))
    assert n_loc >= 0.9 * 20 * 5


def test_localization_errors_shapes() -> None:
    poses = layout(np.random.default_rng(1))
    _, loc, pos, head = run(poses, LidarSpec(noise_frac=0.0))
    assert pos.shape == head.shape == (5,)
    p2, h2 = localization_errors(loc, poses[1:])
    np.testing.assert_array_equal(pos, p2)
    with pytest.raises(ValueError):
        localization_errors(loc, poses[:3])


def test_single_follower() -> None:
    poses = np.array([[250, 250, 0.0], [320, 260, 1.0]])
    _, loc, pos, head = run(poses, LidarSpec())
    assert loc.estimates[0] is not None and loc.estimates[0].how == "direct"
    assert pos[0] < 1.0 and math.degrees(head[0]) < 1.0


def test_scan_type_is_plain_data() -> None:
    scans = sweep_all([[250, 250, 0.0]], R, LidarSpec(), ARENA, np.random.default_rng(0))
    assert isinstance(scans[0], Scan)
    loc = localize(scans, R)
    assert loc.estimates == () and loc.A.shape == (1, 1)


def _crowd_scans(n: int, seed: int) -> tuple[list[Scan], float]:
    """A crowd of n followers at the density of seven in a 150-square, one noisy sweep each."""
    g = np.random.default_rng(seed)
    half = 75.0 * math.sqrt((n + 1) / 8.0)
    side = 2.0 * half + 200.0
    c = side / 2.0
    poses = layout(g, n, sep=2.0 * R + 5.0, box=(c - half, c + half, c - half, c + half))
    scans = sweep_all(poses, R, LidarSpec(), (side, side), g)
    return list(scans), side


@pytest.mark.parametrize(("n", "seeds"), [(3, range(12)), (5, range(8)), (15, [2]), (25, [4])])
def test_batched_refutation_decides_as_one_evaluation_each(
    monkeypatch: pytest.MonkeyPatch, n: int, seeds: range
) -> None:
    """The batched free-space refutation only skips hypotheses the one-by-one evaluation
    rejects: with it turned off, every estimate and the matrices A and B are the same,
    bit for bit (small teams, where few corroborations decide, and crowds)."""
    from polyform_gui.core import identification as ident

    layouts = [_crowd_scans(n, seed)[0] for seed in seeds]
    fast = [localize(scans, R) for scans in layouts]
    calls: list[int] = []

    def keep_all(ctx, poses, known, known_xy, spot_xy, spot_g, j, by_spot):  # type: ignore[no-untyped-def]
        calls.append(j)
        return by_spot

    monkeypatch.setattr(ident, "_not_refuted", keep_all)
    plain = [localize(scans, R) for scans in layouts]
    assert calls, "the refutation was never asked"
    for f, p in zip(fast, plain, strict=True):
        assert f.estimates == p.estimates
        assert np.array_equal(f.A, p.A, equal_nan=True)
        assert np.array_equal(f.B, p.B, equal_nan=True)


def test_free_pairs_is_free_many_pair_by_pair() -> None:
    """`free_pairs` on the cross product of scanners and points answers what `free_many`
    answers for each point (any scanner), strict and soft, on a noisy crowd."""
    from polyform_gui.core import identification as ident

    scans, side = _crowd_scans(12, 5)
    ctx = ident._Context(
        [
            ident._View(
                np.zeros((0, 2)),
                np.zeros(0),
                np.zeros(0),
                np.zeros(0),
                np.zeros(0),
                np.zeros(0),
                np.zeros(0, bool),
                np.zeros(0, np.int64),
                s,
            )  # fmt: skip
            for s in scans
        ],
        R,
        0.01,
        0.5,
    )
    g = np.random.default_rng(9)
    pts = g.uniform(0.0, side, (300, 2))
    unc = g.uniform(0.0, 1.5 * R, 300)
    poses = {i: tuple(float(v) for v in s.pose) for i, s in enumerate(scans)}
    robots = list(poses)
    for strict in (True, False):
        many = ctx.free_many(robots, poses, pts, unc, strict)
        ref = np.zeros(300, dtype=bool)
        for p in range(300):
            for i in robots:
                ref[p] |= bool(ctx.free(i, poses[i], pts[p : p + 1], unc[p : p + 1], strict)[0])
        assert np.array_equal(many, ref)
        assert many.any() and not many.all()


@pytest.mark.parametrize(("n", "layout_seed", "scan_seed"), [(15, 1159, 4), (30, 2311, 1)])
def test_crowd_chance_matches_are_forgotten(n: int, layout_seed: int, scan_seed: int) -> None:
    """In a crowd (the scale benchmark's density) a wrong pose can land a follower's
    claims on robots by chance; the placement is kept only if the follower's own sweep
    is mostly explained by it, so every placement is right (within 2 r) or None, and the
    robot whose spot the wrong pose had taken is placed. These layouts misplaced a
    follower by 90-250 units before."""
    from polyform_gui.core import scenario as S
    from polyform_gui.core.formation import auto_radius

    spread = 150.0 * math.sqrt((n + 1) / 8.0)
    side = max(500.0, 2.0 * (auto_radius(n, R) + spread / 2.0) + 60.0)
    s = S.random_scenario(
        n, spread, np.random.default_rng(layout_seed), base=S.Scenario(arena=S.Arena(side, side))
    )
    poses = s.poses()
    scans = sweep_all(poses, R, s.lidar, (side, side), np.random.default_rng(scan_seed))
    got = localize(scans, R)
    pos, _ = localization_errors(got, poses)
    placed = ~np.isnan(pos)
    assert np.all(pos[placed] < 2.0 * R), pos
    assert placed.sum() >= n - 1


@pytest.mark.parametrize("dropout", [0.2, 0.35])
def test_dropped_returns_do_not_split_a_disc(dropout: float) -> None:
    """With a fifth to a third of the returns lost, every robot a sweep sees with 8 or
    more returns (by the simulator's ground truth per beam) is one cluster, centred
    within 5 units of the truth; no robot is two clusters. Before holes narrower than a
    robot were bridged, most discs came out in two or three pieces. (A disc partly hidden
    by a nearer robot: within 6.)"""
    from polyform_gui.core import scenario as S

    seen = 0
    for seed in range(6):
        s = S.random_scenario(7, 150.0, np.random.default_rng(3000 + seed))
        spec = replace(s.lidar, dropout=dropout)
        poses = s.poses()
        scans = sweep_all(poses, 10.0, spec, (500.0, 500.0), np.random.default_rng(seed))
        for i, sc in enumerate(scans):
            x, y, th = poses[i]
            cl = segment_scan(sc, 10.0, dropout=dropout)
            centres = np.array(
                [
                    (
                        x + math.cos(th) * c.centre_local[0] - math.sin(th) * c.centre_local[1],
                        y + math.sin(th) * c.centre_local[0] + math.cos(th) * c.centre_local[1],
                    )
                    for c in cl
                ]
            ).reshape(-1, 2)
            partial = np.array([c.partial for c in cl], dtype=bool)
            counts = np.bincount(sc.target[sc.target >= 0], minlength=8)
            for j in range(8):
                near = np.hypot(*(centres - poses[j, :2]).T) if len(centres) else np.zeros(0)
                assert (near < 10.0).sum() <= 1, (seed, i, j, np.sort(near)[:3])
                if j != i and counts[j] >= 8:
                    seen += 1
                    k = int(np.argmin(near))
                    # 1 % range noise: a few units at 100-300 (as without dropout)
                    assert near[k] < (6.0 if partial[k] else 5.0), (seed, i, j, near[k])
    assert seen >= 150


def test_runs_with_a_fifth_of_the_returns_lost_localise_everyone() -> None:
    """Ten seven-follower runs with `lidar.dropout` = 0.2: the leader identifies every
    follower at the start and every run succeeds (before, four of these ten identified
    nobody: split discs and wall slivers between dropped returns)."""
    from polyform_gui.core import scenario as S
    from polyform_gui.core.simulation import simulate

    for seed in range(10):
        s = S.random_scenario(7, 150.0, np.random.default_rng(3000 + seed))
        s = replace(s, lidar=replace(s.lidar, dropout=0.2))
        run = simulate(s, "least-power")
        assert run.metrics.localised == 7, (seed, run.metrics.failure)
        assert run.metrics.success, (seed, run.metrics.failure)


@pytest.mark.parametrize("gap", [5.0, 8.0, 12.0, 16.0])
@pytest.mark.parametrize("dropout", [0.0, 0.1])
def test_robots_side_by_side_with_nothing_in_range_between_stay_two(
    gap: float, dropout: float
) -> None:
    """Two robots side by side 100 units off, their facing edges ``gap`` apart, the beams
    between them meeting nothing within the 150-unit range. Without dropout a missing
    beam is such a gap and always breaks the run; with dropout the narrow hole is bridged
    (it could be dropped returns), and the run, straight within the noise at that range,
    would go as a wall: it is cut again at the hole, both sides being discs. Either way
    two clusters, each centred within 1.5 units of its robot. (Gaps of 5 units or more:
    narrower, one beam at most passes, and ``max_gap`` joins the two with or without
    dropout.)"""
    d = 100.0
    poses = np.array(
        [
            [250.0, 250.0, 0.0],
            [250.0 + d, 250.0 - R - gap / 2, 0.0],
            [250.0 + d, 250.0 + R + gap / 2, 0.0],
        ]
    )
    spec = LidarSpec(max_range=150.0, noise_frac=0.01)
    for seed in range(4):
        sc = sweep_all(poses, R, spec, (500.0, 500.0), np.random.default_rng(seed))[0]
        between = np.isinf(
            sc.ranges[np.abs(((sc.angles + math.pi) % (2 * math.pi)) - math.pi) < 0.02]
        )
        assert between.any()  # the beams through the gap return nothing
        cl = segment_scan(sc, R, dropout=dropout)
        centres = np.array([c.centre_local for c in cl]).reshape(-1, 2) + poses[0, :2]
        assert len(cl) == 2, (seed, centres)
        for j in (1, 2):
            assert np.hypot(*(centres - poses[j, :2]).T).min() < 1.5, (seed, j, centres)


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_a_leader_that_sees_one_follower_places_it_and_the_rest_through_it(noise: float) -> None:
    # F1 stands 32 from the leader and hides F2 and F3 behind it, so the leader's sweep
    # holds one robot: nothing but F1's own distance and bearings can place F1, and F2,
    # F3 only through F1. Placing nobody here failed the run at once.
    poses = np.array(
        [[200, 250, 0.4], [232, 250, 2.0], [280, 262, -1.0], [285, 240, 0.5]], dtype=float
    )
    for seed in range(4):
        scans, loc, pos, head = run(poses, LidarSpec(noise_frac=noise), seed)
        assert set(scans[0].target[scans[0].target >= 0].tolist()) == {1}, "premise"
        assert loc.n_localised == 3, seed
        assert_right_or_none(pos, head, 1.0, 2.0)
        assert loc.estimates[0].how == "direct"
        assert {loc.estimates[1].how, loc.estimates[2].how} == {"relay"}


def test_tight_three_follower_layouts_are_localised_and_never_swapped() -> None:
    """Three followers packed round the leader (the scale benchmark's density, 106-unit
    square): the leader often sees one or two of them, and two followers at about the
    same distance from it fit each other's place by distance. Of 200 seeded layouts,
    every follower is placed within 2 of where it stands in all but at most one (all of
    them today; before, 5 left followers unplaced, one all three), and none is placed
    wrongly."""
    from polyform_gui.core import scenario as S

    base = S.Scenario()
    unplaced = 0
    for seed in range(200):
        rng = np.random.default_rng(3000 + seed)
        s = S.random_scenario(3, 150.0 * math.sqrt(0.5), rng, base=base)
        truth = np.array(s.poses())
        scans = sweep_all(truth, R, s.lidar, ARENA, np.random.default_rng(s.seed))
        loc = localize(scans, R, s.estimator, range_noise=s.lidar.noise_frac)
        pos, head = localization_errors(loc, truth)
        assert np.all(pos[~np.isnan(pos)] < 2.0) and np.all(head[~np.isnan(head)] < 0.1), seed
        unplaced += loc.n_localised < 3
    assert unplaced <= 1


def test_a_corroborated_hypothesis_beats_two_weak_ones_that_tie_it() -> None:
    """Five followers (the scale benchmark's density, layout seed 6685): the leader sees
    two. F1's hypothesis at one of them is corroborated (score 2, residual 1.5); F1 at
    the other (on a partly hidden disc, residual 3.4) plus F4 at the first (residual 9.1)
    score as much together, so the match is not forced, and the leader used to place
    nobody. The higher score with the smaller residual wins it; all five are placed."""
    from polyform_gui.core import scenario as S

    spread = 150.0 * math.sqrt(6 / 8.0)
    s = S.random_scenario(5, spread, np.random.default_rng(6685), base=S.Scenario())
    truth = np.array(s.poses())
    scans = sweep_all(truth, R, s.lidar, ARENA, np.random.default_rng(s.seed))
    loc = localize(scans, R, s.estimator, range_noise=s.lidar.noise_frac)
    assert len(loc.clusters[0]) == 2, "premise: the leader sees two followers"
    pos, head = localization_errors(loc, truth)
    assert loc.n_localised == 5
    assert np.all(pos < 2.0) and np.all(head < 0.1)
