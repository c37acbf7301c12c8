"""The compiled kernels decide bit for bit as the numpy expressions they replaced.

Each case draws a random scene (robots anywhere, some touching, some outside the arena,
noisy and lossy sweeps, random uncertainties) and compares the engine's function with
its numpy original in `reference_kernels` with ``assert_array_equal``: not close, equal.
The exception is what passes through a solve or an inverse: the engine's linear algebra
is `_linalg`'s fixed-order loops, the references' numpy's and scipy's LAPACK, and the
two agree to rounding (`assert_close_to_lapack`; `test_linalg` checks `_linalg` itself).

Bit for bit holds on every CPU: the references compute sin, cos, arctan2, arcsin and
hypot with `polyform_gui.core.libm` (the C library's, as the compiled kernels do), not
with numpy's own vectorised versions, whose last bits differ where the CPU has AVX-512
(`test_libm` checks libm against the C library itself, through Python's math module).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
import reference_kernels as ref

from polyform_gui.core import (
    _estimation,
    _identification,
    _kinematics,
    _segmentation,
    _supervision,
    estimation,
    guidance,
    identification,
    libm,
    lidar,
    routing,
    segmentation,
    supervision,
)
from polyform_gui.core.guidance import SAMPLE
from polyform_gui.core.lidar import LidarSpec

R = 10.0
SEEDS = range(12)

#: How close a result that passes through a solve or an inverse must be to LAPACK's:
#: both are backward stable, so they differ by a few units in the last place (2.2e-16)
#: times the condition of what was solved and the steps taken. The corrections' normal
#: matrices are well conditioned (each prior's information is on the diagonal), and
#: 1e-12 of the array's largest entry leaves a margin of over 4000 eps for that, while a
#: wrong sum, sign or index moves results by far more.
LAPACK_RTOL = 1e-12


def assert_close_to_lapack(got: np.ndarray, exp: np.ndarray) -> None:
    got, exp = np.asarray(got), np.asarray(exp)
    assert got.shape == exp.shape
    scale = float(np.abs(exp).max()) if exp.size else 0.0
    np.testing.assert_allclose(got, exp, rtol=LAPACK_RTOL, atol=LAPACK_RTOL * scale)


def _scene(seed: int, n: int | None = None) -> tuple[np.ndarray, tuple[float, float], LidarSpec]:
    g = np.random.default_rng(seed)
    n = int(g.integers(2, 40)) if n is None else n
    side = float(g.choice([200.0, 500.0, 900.0]))
    lo, hi = (-30.0, side + 30.0) if seed % 4 == 3 else (R, side - R)
    poses = np.column_stack((g.uniform(lo, hi, (n, 2)), g.uniform(-4.0, 4.0, n)))
    if n > 3:  # two robots touching, one exactly on a beam's bearing from another
        poses[1, :2] = poses[0, :2] + (2.0 * R, 0.0)
        poses[2, :2] = poses[0, :2] + (0.0, 3.0 * R)
        poses[0, 2] = 0.0
    if n > 5:  # two robots on one spot: every beam that hits one ties with the other
        poses[5] = poses[4]
    step = float(g.choice([0.5, 1.0, 2.0, 3.0]))
    spec = LidarSpec(
        step_deg=step,
        max_range=float(g.choice([150.0, 6000.0])),
        noise_frac=float(g.choice([0.0, 0.01])),
        dropout=float(g.choice([0.0, 0.1])),
    )
    return poses, (side, side), spec


@pytest.mark.parametrize("seed", SEEDS)
def test_ray_casting_equals_numpy(seed: int) -> None:
    poses, arena, spec = _scene(seed)
    rows = None if seed % 2 else np.random.default_rng(seed).permutation(len(poses))[:5]
    got_r, got_t = lidar.true_ranges(poses, R, spec, arena, rows)
    want_r, want_t = ref.true_ranges(poses, R, spec, arena, rows)
    np.testing.assert_array_equal(got_r, want_r)
    np.testing.assert_array_equal(got_t, want_t)
    assert (got_t >= 0).any()  # the case does test discs


def _tracking_case(seed: int, n: int | None = None):  # type: ignore[no-untyped-def]
    g = np.random.default_rng(100 + seed)
    count = int(g.integers(3, 30))
    poses, arena, spec = _scene(seed, count if n is None else n)
    poses[:, :2] = np.clip(poses[:, :2], R, arena[0] - R)
    true_r, _ = lidar.true_ranges(poses, R, spec, arena)
    ranges = lidar.measure(true_r, spec, g)
    n = poses.shape[0]
    mean = poses + g.normal(0.0, 0.5, poses.shape) * (g.random((n, 1)) < 0.7)
    a = g.normal(0.0, 1.0, (n, 3, 3)) * np.array([1.0, 1.0, 0.02])[None, :, None]
    cov = a @ a.transpose(0, 2, 1) + np.eye(3) * 1e-4
    cov[0] = 0.0
    if n > 4:  # two robots predicted on one spot: their hits tie
        mean[4], cov[4] = mean[3], cov[3]
    want = g.random((n, n)) < 0.8
    np.fill_diagonal(want, False)
    return ranges, mean, cov, want, spec


def _reference_hits(ranges, mean, cov, want, spec):  # type: ignore[no-untyped-def]
    """The numpy sightings of a `_tracking_case`: every robot wanting ``want``'s targets."""
    rows = want.any(axis=1)
    scanners = np.arange(mean.shape[0])
    return ref.sightings(
        ranges[rows], scanners[rows], want[rows], mean, cov, R, spec.step_rad, 0.01, spec.max_range
    )


@pytest.mark.parametrize("seed", SEEDS)
def test_sightings_equal_numpy(seed: int) -> None:
    ranges, mean, cov, want, spec = _tracking_case(seed)
    rows = want.any(axis=1)
    scanners = np.arange(mean.shape[0])
    args = (ranges[rows], scanners[rows], want[rows], mean, cov, R, spec.step_rad)
    got = estimation.sightings(*args, 0.01, spec.max_range)
    exp = ref.sightings(*args, 0.01, spec.max_range)
    assert exp.size > 0
    for name in ("a", "b", "q", "sigma"):
        np.testing.assert_array_equal(getattr(got, name), getattr(exp, name))


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("cooperative", [True, False])
def test_joint_correction_equals_numpy(seed: int, cooperative: bool) -> None:
    ranges, mean, cov, want, spec = _tracking_case(seed)
    if not cooperative:
        lead = np.zeros_like(want)
        lead[0], lead[:, 0] = want[0], want[:, 0]
        want = lead
    hits = _reference_hits(ranges, mean, cov, want, spec)
    tracked = np.random.default_rng(seed).random(mean.shape[0]) < 0.8
    tracked[0] = False
    got = estimation.correct(mean, cov, hits, R, tracked)
    exp = ref.correct(mean, cov, hits, R, tracked)
    assert got[2] == exp[2]
    assert_close_to_lapack(got[0], exp[0])
    assert_close_to_lapack(got[1], exp[1])


@pytest.mark.parametrize("seed", range(4))
def test_joint_correction_of_many_followers_equals_numpy(seed: int) -> None:
    """45 followers all coupled: the covariance blocks from the inverse of the factor, as
    close to scipy's solve against the identity as `LAPACK_RTOL` says."""
    ranges, mean, cov, want, spec = _tracking_case(seed, 45)
    spec = dataclasses.replace(spec, max_range=6000.0)
    hits = _reference_hits(ranges, mean, cov, want, spec)
    tracked = np.ones(mean.shape[0], dtype=bool)
    tracked[0] = False
    assert tracked.sum() >= estimation.BLOCK_INVERSE_FROM
    got = estimation.correct(mean, cov, hits, R, tracked)
    exp = ref.correct(mean, cov, hits, R, tracked)
    assert got[2] == exp[2] > 0
    assert_close_to_lapack(got[0], exp[0])
    assert_close_to_lapack(got[1], exp[1])


def _twelve_robot_hits() -> tuple[np.ndarray, np.ndarray, estimation.Hits, np.ndarray]:
    """A 12-robot tracking case's poses, covariance blocks, numpy's hits and the tracked
    mask (every follower)."""
    ranges, mean, cov, want, spec = _tracking_case(3, 12)
    rows = want.any(axis=1)
    hits = ref.sightings(
        ranges[rows], np.arange(12)[rows], want[rows], mean, cov, R, spec.step_rad, 0.01,
        spec.max_range,
    )  # fmt: skip
    tracked = np.ones(12, dtype=bool)
    tracked[0] = False
    return mean, cov, hits, tracked


def test_a_joint_correction_that_cannot_be_solved_raises_as_numpy() -> None:
    """Where the normal equations hold a nan, or are not positive definite, the compiled
    update hands back to numpy and scipy, which raise what they raised."""
    from scipy.linalg import LinAlgError

    mean, cov, hits, tracked = _twelve_robot_hits()
    bad = hits.q.copy()
    bad[0, 0] = np.nan
    nan_hits = estimation.Hits(hits.a, hits.b, bad, hits.sigma)
    for fn in (estimation.correct, ref.correct):
        with pytest.raises(ValueError, match="infs or NaNs"):
            fn(mean, cov, nan_hits, R, tracked)
    neg = cov.copy()
    neg[1:] = -np.eye(3) * 1e6  # negative priors: not positive definite
    for fn in (estimation.correct, ref.correct):
        with pytest.raises(LinAlgError, match="not positive definite"):
            fn(mean, neg, hits, R, tracked)


@pytest.mark.parametrize("shape", [(36,), (36, 33), (33, 33), (3, 12, 12)])
def test_a_joint_covariance_of_the_wrong_shape_is_refused(shape: tuple[int, ...]) -> None:
    """The full covariance must be 3n x 3n for n robots (here 12): anything else is a
    ValueError naming it, not memory read past the array."""
    mean, cov, hits, tracked = _twelve_robot_hits()
    joint = np.zeros((36, 36))
    for k in range(12):
        joint[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = cov[k]
    x, _, _, used = estimation.correct_joint(mean, cov, joint, hits, R, tracked)
    assert used > 0 and np.isfinite(x).all()  # the right shape is taken
    with pytest.raises(ValueError, match="joint"):
        estimation.correct_joint(mean, cov, np.zeros(shape), hits, R, tracked)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize(("strict", "margin"), [(True, 0.0), (False, 0.0), (False, 1e-7)])
def test_free_space_test_equals_numpy(seed: int, strict: bool, margin: float) -> None:
    g = np.random.default_rng(200 + seed)
    poses, arena, spec = _scene(seed)
    true_r, _ = lidar.true_ranges(poses, R, spec, arena)
    ctx = SimpleNamespace(ranges=lidar.measure(true_r, spec, g), r=R, noise=0.01, floor=0.03)
    k = 4000
    scanner = g.integers(0, poses.shape[0], k)
    pose = poses[scanner] + g.normal(0.0, 0.3, (k, 3))
    pts = np.where(
        (g.random(k) < 0.5)[:, None],
        poses[g.integers(0, poses.shape[0], k), :2] + g.normal(0.0, 3.0, (k, 2)),
        g.uniform(0.0, arena[0], (k, 2)),
    )
    pts[:50] = (
        pose[:50, :2]
        + 40.0
        * np.column_stack(  # exactly on a beam, or halfway
            (
                np.cos(pose[:50, 2] + np.arange(50) * spec.step_rad / 2),
                np.sin(pose[:50, 2] + np.arange(50) * spec.step_rad / 2),
            )
        )
    )
    unc = g.uniform(0.0, 1.2 * R, k)
    got = identification._Context.free_pairs(ctx, scanner, pose, pts, unc, strict, margin)  # type: ignore[arg-type]
    exp = ref.free_pairs(ctx, scanner, pose, pts, unc, strict, margin)  # type: ignore[arg-type]
    assert exp.any() and not exp.all()
    np.testing.assert_array_equal(got, exp)


@pytest.mark.parametrize("seed", SEEDS)
def test_beams_through_references_refute_as_numpy(seed: int) -> None:
    # Hypothesised poses of robot j near its true pose or anywhere, references at robots
    # or anywhere: the same proofs as numpy's pair-by-pair test, and hint counts that
    # agree wherever they can matter (capped at the bound, they leave the same
    # hypotheses standing).
    g = np.random.default_rng(700 + seed)
    poses, arena, spec = _scene(seed)
    spec = dataclasses.replace(spec, max_range=6000.0)  # beams that return, to hint
    true_r, _ = lidar.true_ranges(poses, R, spec, arena)
    ctx = identification._Context.__new__(identification._Context)
    ctx.ranges, ctx.r, ctx.noise, ctx.floor = lidar.measure(true_r, spec, g), R, 0.01, 0.03
    n = poses.shape[0]
    j = int(g.integers(1, n))
    H = 200
    pose = np.where(
        (g.random(H) < 0.5)[:, None],
        poses[j] + g.normal(0.0, 0.5, (H, 3)) * np.array([1.0, 1.0, 0.01]),
        np.column_stack((g.uniform(0.0, arena[0], (H, 2)), g.uniform(-3.0, 3.0, H))),
    )
    ref_xy = np.vstack((poses[:, :2], g.uniform(0.0, arena[0], (20, 2))))
    ref_g = g.uniform(0.0, 0.5 * R, ref_xy.shape[0])
    pick = g.random((H, ref_xy.shape[0])) < 0.6
    h_r, q_r = np.nonzero(pick)
    dtheta = g.uniform(0.0, 0.01, H)
    # a third of the hypotheses can be proven wrong; the others' bounds pass r: hints only
    g_ac = np.where(g.random(H) < 0.3, g.uniform(0.0, 0.3 * R, H), g.uniform(R, 1.5 * R, H))
    args = (j, h_r, q_r, pose, dtheta, g_ac, ref_xy, ref_g)
    want_proved, want_hints = ref.beams_through_references(ctx, *args, np.ones(H, np.int64))  # type: ignore[arg-type]
    # bounds one below, at and one above each full count: the cap's every side
    bound = np.maximum(want_hints + g.integers(-1, 2, H), 1)
    proved, hints = identification._Context.beams_through_references(ctx, *args, bound)
    assert want_proved.any() and not want_proved.all()
    assert (want_hints[~want_proved] >= bound[~want_proved]).any()  # the count stops
    assert (want_hints[~want_proved] < bound[~want_proved]).any()
    np.testing.assert_array_equal(proved, want_proved)
    np.testing.assert_array_equal(bound - hints < 1, bound - want_hints < 1)
    small = want_hints < bound
    np.testing.assert_array_equal(hints[small], want_hints[small])
    np.testing.assert_array_equal(hints[~small & ~proved], bound[~small & ~proved])


@pytest.mark.parametrize("seed", SEEDS)
def test_circle_fit_equals_numpy(seed: int) -> None:
    g = np.random.default_rng(300 + seed)
    for _ in range(40):
        m = int(g.integers(2, 40))
        c = g.uniform(-200.0, 200.0, 2)
        ang = g.uniform(-1.0, 1.0) + g.uniform(0.0, math.pi * g.uniform(0.05, 1.0), m)
        pts = c + R * np.column_stack((np.cos(ang), np.sin(ang))) + g.normal(0.0, 0.2, (m, 2))
        if m == 2:
            pts[1] = pts[0] * 1.5  # both hits on one ray: no sideways information
        start = c + g.normal(0.0, 3.0, 2)
        np.testing.assert_array_equal(
            segmentation._fit_centre(pts, R, start), ref._fit_centre(pts, R, start)
        )


@pytest.mark.parametrize("seed", SEEDS)
def test_crowding_equals_numpy(seed: int) -> None:
    g = np.random.default_rng(400 + seed)
    n = int(g.integers(2, 40))
    here = g.uniform(0.0, 200.0, (n, 2))
    here[1] = here[0] + (2.0 * R + 1.0, 0.0)
    future = here[:, None, :] + np.cumsum(g.normal(0.0, 3.0, (n, 4, 2)), axis=1)
    stand = g.random(n) < 0.3
    future[stand] = here[stand][:, None, :]
    movers = g.random(n) < 0.6
    movers[0] = True  # robot 0 drives straight at robot 1
    future[0] = here[0] + np.outer(np.arange(1, 5), here[1] - here[0]) / 8.0
    doubt = None if seed % 2 else g.uniform(0.0, 3.0, n)
    if doubt is not None and n > 2:
        doubt[2] = np.nan  # an unknown doubt: nothing it is compared with holds
    got = supervision.crowding(here, future, movers, 22.0, 20.5, doubt)
    exp = ref.crowding(here, future, movers, 22.0, 20.5, doubt)
    assert exp[0].any() and exp[1].any()
    np.testing.assert_array_equal(got[0], exp[0])
    np.testing.assert_array_equal(got[1], exp[1])


def _random_lines(g: np.random.Generator, n: int) -> guidance.Polylines:
    lines = []
    for j in range(n):
        k = int(g.integers(0, 120)) if j else 0  # row 0 (the leader) has no path
        heading = np.cumsum(np.where(g.random(k) < 0.05, g.uniform(-2.0, 2.0, k), 0.02))
        steps = np.column_stack((np.cos(heading), np.sin(heading))) * SAMPLE
        lines.append(g.uniform(50.0, 150.0, 2) + np.cumsum(steps, axis=0))
    return guidance.make_polylines(lines, n)


@pytest.mark.parametrize("seed", SEEDS)
def test_steering_equals_numpy(seed: int) -> None:
    g = np.random.default_rng(500 + seed)
    n = int(g.integers(8, 30))
    lines = _random_lines(g, n)
    rows = np.flatnonzero(lines.count > 0)
    lines.progress[rows] = g.integers(0, np.maximum(lines.count[rows], 1))
    assert lines.spinning is not None
    lines.spinning[:] = g.random(n) < 0.3
    at = lines.xy[rows, lines.progress[rows]]
    ahead = lines.xy[rows, np.minimum(lines.progress[rows] + 5, lines.xy.shape[1] - 1)]
    facing = np.arctan2(ahead[:, 1] - at[:, 1], ahead[:, 0] - at[:, 0])  # half face ahead
    heading = np.where(np.arange(rows.size) % 2 == 0, facing, g.uniform(-4.0, 4.0, rows.size))
    pose = np.column_stack((at + g.normal(0.0, 0.5, at.shape), heading))
    goal = lines.xy[rows, np.maximum(lines.count[rows] - 1, 0)] + g.normal(0.0, 0.5, at.shape)
    v_max = 30.0 if seed % 2 else g.uniform(5.0, 30.0, rows.size)
    ours, theirs = copy.deepcopy(lines), copy.deepcopy(lines)
    got = guidance.steer(ours, rows, pose, goal, 12.0, v_max, 3.0, 16.0, 10.0)
    exp = ref.steer(theirs, rows, pose, goal, 12.0, v_max, 3.0, 16.0, 10.0)
    for name in ("v", "w", "cross_track", "to_goal"):
        np.testing.assert_array_equal(getattr(got, name), getattr(exp, name))
    np.testing.assert_array_equal(ours.progress, theirs.progress)
    np.testing.assert_array_equal(ours.spinning, theirs.spinning)
    assert theirs.spinning.any() and not theirs.spinning.all()


@pytest.mark.parametrize("seed", SEEDS)
def test_motion_and_prediction_equal_numpy(seed: int) -> None:
    g = np.random.default_rng(600 + seed)
    n = int(g.integers(1, 30))
    true = np.column_stack((g.uniform(0.0, 500.0, (n, 2)), g.uniform(-4.0, 4.0, n)))
    mean = true + g.normal(0.0, 0.5, true.shape)
    a = g.normal(0.0, 1.0, (n, 3, 3))
    cov = a @ a.transpose(0, 2, 1)
    tracked = g.random(n) < 0.7
    v = np.where(g.random(n) < 0.2, 0.0, g.uniform(-30.0, 30.0, n))
    w = np.where(g.random(n) < 0.3, 0.0, g.uniform(-3.0, 3.0, n))
    z, z_turn = g.standard_normal((2, n)), g.standard_normal(n)
    travelled = g.uniform(0.0, 100.0, n)
    ours = [x.copy() for x in (true, mean, cov, travelled)]
    theirs = [x.copy() for x in (true, mean, cov, travelled)]
    trans = g.normal(0.0, 1.0, (n, 3, 3))
    kept = trans.copy()
    _kinematics.move_and_predict(
        ours[0], ours[1], ours[2], tracked, v, w, z, z_turn, ours[3], 16.0, 0.05, 0.05, 0.02,
        kept,
    )  # fmt: skip
    ref.move_and_predict(
        theirs[0], theirs[1], theirs[2], tracked, v, w, z, z_turn, theirs[3], 16.0, 0.05, 0.05, 0.02
    )
    for got, exp, before in zip(ours, theirs, (true, mean, cov, travelled), strict=True):
        np.testing.assert_array_equal(got, exp)
        assert not np.array_equal(exp, before)
    # the prediction's Jacobian (eq. of the arc's chord at the mid heading), multiplied in
    dr, dl = (v + 8.0 * w) * 0.05, (v - 8.0 * w) * 0.05
    half = 0.5 * (dr - dl) / 16.0
    chord = 0.5 * (dr + dl) * np.sinc(half / np.pi)
    mid = mean[:, 2] + half
    F = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    F[:, 0, 2], F[:, 1, 2] = -chord * np.sin(mid), chord * np.cos(mid)
    want = np.where(tracked[:, None, None], F @ trans, trans)
    np.testing.assert_allclose(kept, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize(("strict", "margin"), [(True, 0.0), (False, 1e-7)])
def test_free_space_over_many_scanners_equals_the_pairs_tiled(
    seed: int, strict: bool, margin: float
) -> None:
    g = np.random.default_rng(700 + seed)
    poses, arena, spec = _scene(seed)
    true_r, _ = lidar.true_ranges(poses, R, spec, arena)
    ctx = SimpleNamespace(ranges=lidar.measure(true_r, spec, g), r=R, noise=0.01, floor=0.03)
    scanners = g.permutation(poses.shape[0])[: max(1, poses.shape[0] // 2)]
    at = poses[scanners] + g.normal(0.0, 0.3, (scanners.size, 3))
    k = 500
    pts = np.where(
        (g.random(k) < 0.5)[:, None],
        poses[g.integers(0, poses.shape[0], k), :2] + g.normal(0.0, 3.0, (k, 2)),
        g.uniform(0.0, arena[0], (k, 2)),
    )
    unc = g.uniform(0.0, 1.2 * R, k)
    m = scanners.size
    tiled = ref.free_pairs(
        ctx, np.repeat(scanners, k), np.repeat(at, k, axis=0), np.tile(pts, (m, 1)),
        np.tile(unc, m), strict, margin,
    ).reshape(m, k).any(axis=0)  # fmt: skip
    got = identification._Context.free_any(ctx, scanners, at, pts, unc, strict, margin)  # type: ignore[arg-type]
    assert tiled.any() and not tiled.all()
    np.testing.assert_array_equal(got, tiled)


@pytest.mark.parametrize("seed", SEEDS)
def test_pairs_within_finds_exactly_the_pairs_brute_force_finds(seed: int) -> None:
    g = np.random.default_rng(800 + seed)
    for _ in range(30):
        scale = float(g.choice([1.0, 50.0, 5000.0]))
        pts = g.normal(0.0, scale, (int(g.integers(0, 400)), 2))
        refs = g.normal(0.0, scale, (int(g.integers(0, 80)), 2))
        if refs.shape[0] > 3:
            refs[1] = refs[0]  # two refs on one spot
            refs[2, 0] = refs[0, 0] + 1e6 * scale  # one far off: a grid wider than 256 cells
        if pts.shape[0] > 3:
            pts[0] = np.nan
            pts[1, 1] = np.inf
            if refs.shape[0]:
                pts[2] = refs[-1]  # on a ref, at distance 0
        radius = float(g.choice([0.0, 0.01, 0.3, 3.0])) * scale
        p, q = _identification.pairs_within(pts[:, 0].copy(), pts[:, 1].copy(), refs, radius)
        d = np.hypot(pts[:, None, 0] - refs[None, :, 0], pts[:, None, 1] - refs[None, :, 1])
        want = sorted(zip(*(a.tolist() for a in np.nonzero(d <= radius)), strict=True))
        assert sorted(zip(p.tolist(), q.tolist(), strict=True)) == want


def _same_clusters(got: list, want: list) -> None:  # type: ignore[type-arg]
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(g.beam_indices, w.beam_indices)
        np.testing.assert_array_equal(g.ranges, w.ranges)
        np.testing.assert_array_equal(g.angles, w.angles)
        assert g.centre_local == w.centre_local
        assert g.residual == w.residual
        assert (g.n_hits, g.partial) == (w.n_hits, w.partial)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("estimator", ["fit", "paper"])
def test_disc_test_equals_numpy(seed: int, estimator: str) -> None:
    """`_segmentation.discs` (via `segmentation._keep_discs`) against the numpy step 3 it
    replaced: on random stretches of real sweeps (walls, discs, both, trimmed), and in
    `segment_scan` on every sweep of the scene."""
    from unittest import mock

    g = np.random.default_rng(900 + seed)
    poses, arena, spec = _scene(seed)
    true_r, _ = lidar.true_ranges(poses, R, spec, arena)
    ranges = lidar.measure(true_r, spec, g)
    kept = 0
    for row in range(min(6, ranges.shape[0])):
        r_all = ranges[row]
        a_all = spec.angles
        fin = np.isfinite(r_all)
        pts_all = np.zeros((r_all.shape[0], 2))
        pts_all[fin, 0] = r_all[fin] * libm.cos(a_all[fin])
        pts_all[fin, 1] = r_all[fin] * libm.sin(a_all[fin])
        sig = np.where(fin, 0.01 * np.where(fin, r_all, 0.0) + 0.5, np.inf)
        fi = np.flatnonzero(fin)
        if fi.size == 0:
            continue
        pieces = []
        for _ in range(60):
            start = int(g.integers(0, fi.size))
            idx = fi[start : start + int(g.integers(1, 40))]
            assert segmentation._extent(pts_all[idx]) == ref._extent(pts_all[idx])
            pieces.append(idx)
        args = (r_all, a_all, pts_all, sig, R, estimator)
        got = segmentation._keep_discs(pieces, *args)
        _same_clusters(got, ref.keep_discs(pieces, *args))
        kept += len(got)
        scans = lidar.sweep_all(poses, R, spec, arena, np.random.default_rng(seed))
    for scan in scans:
        got = segmentation.segment_scan(scan, R, estimator)
        with mock.patch.object(segmentation, "_keep_discs", ref.keep_discs):
            want = segmentation.segment_scan(scan, R, estimator)
        _same_clusters(got, want)
    assert kept > 0
    # one robot half behind another: a partly hidden cluster
    poses = np.array([[100.0, 100.0, 0.0], [150.0, 100.0, 0.0], [200.0, 120.0, 0.0]])
    scan = lidar.sweep_all(poses, R, LidarSpec(), (400.0, 400.0), np.random.default_rng(1))[0]
    got = segmentation.segment_scan(scan, R, estimator)
    with mock.patch.object(segmentation, "_keep_discs", ref.keep_discs):
        _same_clusters(got, segmentation.segment_scan(scan, R, estimator))
    assert any(c.partial for c in got)


def test_numpy_mean_is_matched_bit_for_bit() -> None:
    g = np.random.default_rng(5)
    for n in [*range(1, 300), 1000, 4099]:
        a = g.normal(0.0, 1.0, n) * float(g.choice([1.0, 1e9]))
        assert _segmentation.np_mean(a) == np.mean(a)


@pytest.mark.parametrize("seed", SEEDS)
def test_close_pairs_equal_the_separation_matrix(seed: int) -> None:
    poses, _, _ = _scene(seed)
    if seed % 5 == 4:
        poses[-1, 0] = np.nan
    d = supervision.separations(poses)
    low, a, b, dist = _supervision.close_pairs(np.ascontiguousarray(poses[:, :2]), 2.0 * R - 1e-9)
    want = float(d.min())
    assert (math.isnan(low) and math.isnan(want)) or low == want
    pairs = sorted(zip(a.tolist(), b.tolist(), strict=True))
    assert pairs == sorted(supervision.contacts(d, R))
    assert len(pairs) > 0 or poses.shape[0] < 4
    np.testing.assert_array_equal(dist, d[a, b])


def test_the_cholesky_calls_agree_with_scipys() -> None:
    """`estimation._cho_factor` and `_cho_solve` (`_linalg`'s loops) against scipy's
    cho_factor and cho_solve (LAPACK) on matrices of condition about 4 (a a^T + n I),
    so 1e-12 is a thousand times the rounding either makes; the upper triangle is read,
    as scipy reads it, and scipy's errors are raised."""
    from scipy.linalg import LinAlgError, cho_factor, cho_solve

    g = np.random.default_rng(12)
    for n in (1, 3, 21, 150):
        a = g.normal(size=(n, n))
        h = a @ a.T + n * np.eye(n)
        h[0, -1] += 1e-3  # not exactly symmetric, as the assembled normal equations are not
        b = g.normal(size=n)
        c = estimation._cho_factor(h)
        assert_close_to_lapack(c, np.triu(cho_factor(h)[0]))
        assert_close_to_lapack(estimation._cho_solve(c, b), cho_solve(cho_factor(h), b))
        assert_close_to_lapack(
            estimation._cho_solve(c, np.eye(n)), cho_solve(cho_factor(h), np.eye(n))
        )
    with pytest.raises(LinAlgError, match="2-th leading minor"):
        estimation._cho_factor(np.array([[1.0, 2.0], [2.0, 1.0]]))
    with pytest.raises(ValueError, match="infs or NaNs"):
        estimation._cho_factor(np.array([[1.0, np.nan], [0.0, 1.0]]))
    with pytest.raises(ValueError, match="infs or NaNs"):
        estimation._cho_solve(np.eye(2), np.array([np.inf, 0.0]))


@pytest.mark.parametrize("seed", SEEDS)
def test_predicted_positions_equal_numpy(seed: int) -> None:
    g = np.random.default_rng(1000 + seed)
    n = int(g.integers(1, 30))
    pose = np.column_stack((g.uniform(-500.0, 500.0, (n, 2)), g.uniform(-4.0, 4.0, n)))
    v = g.uniform(-30.0, 30.0, n) * (g.random(n) < 0.8)
    w = g.uniform(-3.0, 3.0, n) * (g.random(n) < 0.7)  # some straight, some turning in place
    taus = supervision.lookahead(float(g.choice([0.1, 0.5, 2.0])))
    np.testing.assert_array_equal(
        supervision.predict_positions(pose, v, w, taus), ref.predict_positions(pose, v, w, taus)
    )


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("closed", [True, False])
def test_arrival_states_equal_numpy(seed: int, closed: bool) -> None:
    from polyform_gui.core import simulation as sim

    g = np.random.default_rng(1100 + seed)
    n, tol = 40, 2.0
    goal = g.uniform(0.0, 100.0, (n, 2))
    mean = np.column_stack((goal + g.normal(0.0, 1.5, (n, 2)), g.uniform(-3.0, 3.0, n)))
    a = g.normal(0.0, 0.3, (n, 3, 3)) * (g.random((n, 1, 1)) < 0.8)
    cov = a @ a.transpose(0, 2, 1)
    cov[3, 0, 1] = cov[3, 1, 0] = 5.0  # not positive definite: the clipped square roots
    cov[4, 0, 0] = np.nan
    codes = [sim.MOVING, sim.WAITING, sim.REPLANNING, sim.SETTLING, sim.ARRIVED, sim.LOST]
    state = g.choice(codes, n).astype(np.int8)
    state[0] = sim.LEADER
    state[5], mean[5, :2] = sim.ARRIVED, goal[5] + 5.0  # an estimate that left the tolerance
    state[6], mean[6, :2] = sim.MOVING, goal[6]  # one on its vertex, and sure of it
    cov[6] = np.eye(3) * 0.01
    tracked = state != sim.LOST
    tracked[0] = False
    got_state, want_state = state.copy(), state.copy()
    got = _kinematics.arrivals(
        mean, goal, cov, got_state, tracked, closed, sim.STOP_FRACTION * tol, tol,
        sim.CONFIDENCE_SIGMA, sim._WANTS_TO_MOVE, sim._ON_VERTEX,
        sim.SETTLING, sim.ARRIVED, sim.MOVING,
    )  # fmt: skip
    want = ref.arrivals(mean, goal, cov, want_state, tracked, closed, tol)
    np.testing.assert_array_equal(got_state, want_state)
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])
    assert want[0].size > 0 and (want[1].size > 0 or not closed)
    assert (got_state != state).any()


@pytest.mark.parametrize("seed", SEEDS)
def test_leader_misses_count_as_numpy(seed: int) -> None:
    """The leader's beams through each follower's estimated disc, and those that saw
    beyond it: estimates on their robots, beside them and where no robot is; some too
    uncertain, some beyond the range, one inside 2 r of the leader."""
    g = np.random.default_rng(1200 + seed)
    poses, arena, spec = _scene(seed, int(g.integers(4, 30)))
    poses[:, :2] = np.clip(poses[:, :2], R, arena[0] - R)
    true_r, _ = lidar.true_ranges(poses, R, spec, arena)
    ranges0 = lidar.measure(true_r, spec, g)[0]
    n = poses.shape[0]
    mean = poses.copy()
    off = g.random(n) < 0.4  # estimates where no robot may be
    mean[off, :2] += g.uniform(-4.0 * R, 4.0 * R, (int(off.sum()), 2))
    mean[1, :2] = mean[0, :2] + (1.5 * R, 0.0)  # too near the leader to look at
    a = g.normal(0.0, 1.0, (n, 3, 3)) * g.choice([0.1, 1.0, 5.0], (n, 1, 1))
    cov = a @ a.transpose(0, 2, 1)
    cov[2, 0, 0] = -cov[2, 1, 1] - 1.0  # a negative variance: clipped at 0
    which = np.arange(1, n)
    got = estimation.leader_misses(
        ranges0, mean, cov, which, R, spec.step_rad, spec.noise_frac, spec.max_range
    )
    want = ref.leader_misses(
        ranges0, mean, cov, which, R, spec.step_rad, spec.noise_frac, spec.max_range
    )
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])
    assert got[0].dtype == want[0].dtype == np.int64
    assert want[0].sum() > 0 or spec.max_range < 200.0


@pytest.mark.parametrize("seed", SEEDS)
def test_clear_to_move_decides_as_numpy(seed: int) -> None:
    """The priority rule over random conflicts, with ties in the remaining times (by
    index), zeros of both signs and nan (last, as np.lexsort puts it)."""
    g = np.random.default_rng(1300 + seed)
    for _ in range(20):
        n = int(g.integers(1, 25))
        vs_f = g.random((n, n)) < g.choice([0.05, 0.2, 0.5])
        vs_s = g.random((n, n)) < g.choice([0.05, 0.2, 0.5])
        movers = g.random(n) < 0.7
        np.fill_diagonal(vs_f, False)
        np.fill_diagonal(vs_s, False)
        vs_f[~movers], vs_s[~movers] = False, False
        remaining = g.choice([0.0, -0.0, 1.0, 2.5, np.nan, 7.0], n) * (g.random(n) < 0.5)
        remaining += g.choice([0.0, 3.0], n)
        got = _supervision.clear_to_move(vs_f, vs_s, movers, remaining)
        np.testing.assert_array_equal(got, supervision.clear_to_move(vs_f, vs_s, movers, remaining))


@pytest.mark.parametrize("seed", SEEDS)
def test_supervision_check_equals_numpy(seed: int) -> None:
    """The engine's whole check of a scene without obstacles (`_supervision.supervise`):
    robots crowded together on random paths, some not known (nan), some seen but not
    identified, closed and open loop, against the numpy it replaced."""
    g = np.random.default_rng(1400 + seed)
    n = int(g.integers(4, 30))
    lines = _random_lines(g, n)
    lines.progress[:] = g.integers(0, np.maximum(lines.count, 1))
    mean = np.column_stack((g.uniform(0.0, 120.0, (n, 2)), g.uniform(-4.0, 4.0, n)))
    tracked = g.random(n) < 0.8
    tracked[0] = False  # the leader: never tracked, always known
    mean[~tracked & (np.arange(n) > 0) & (g.random(n) < 0.5)] = np.nan
    a = g.normal(0.0, 0.5, (n, 3, 3))
    cov = a @ a.transpose(0, 2, 1)
    cov[1, 0, 1] = cov[1, 1, 0] = 9.0  # not positive definite: the clipped roots
    cov[3, :2, :2] = [[-1.0, 0.2], [0.2, -1.0]]  # negative variances: the major axis too
    v = g.uniform(0.0, 30.0, n)
    w = g.uniform(-2.0, 2.0, n) * (g.random(n) < 0.5)
    active = (g.random(n) < 0.7) & (np.arange(n) > 0)
    # robot 1 drives at robot 2, which stands
    tracked[1:4], active[1], active[2], v[1], w[1] = True, True, False, 30.0, 0.0
    mean[2] = (60.0, 60.0, 0.0)
    mean[1] = (60.0 + 2.0 * R + 1.0, 60.0, math.pi)
    unseen = g.uniform(0.0, 120.0, (int(g.integers(0, 4)), 2))
    taus = supervision.lookahead(0.1)
    for closed in (True, False):
        args = (mean, tracked, cov, closed, v, w, taus, active)
        got = _supervision.supervise(
            *args, lines.s, lines.count, lines.progress, 30.0, unseen, 2.0, 2.5, 22.0, 21.0,
            supervision.SLACK,
        )  # fmt: skip
        want = ref.supervise(
            *args, lines.s, lines.count, lines.progress, 30.0, unseen, 2.0, 2.5, 22.0, 21.0
        )
        for x, y in zip(got, want, strict=True):
            np.testing.assert_array_equal(x, y)
        assert want[1].any() and not want[0][:n][active].all()  # there were conflicts


@pytest.mark.parametrize("seed", SEEDS)
def test_the_engines_sweep_equals_lidars(seed: int) -> None:
    """`simulation._Sensor.sweep` (`_lidar.sweep_ranges` and `_lidar.apply_noise` in an
    arena without obstacles) gives `lidar.true_ranges` then `lidar.measure`, bit for bit,
    from the same generator, which it leaves where they leave it; with a robot outside
    the arena it asks them."""
    from polyform_gui.core import scenario as sc
    from polyform_gui.core import simulation as sim

    poses, arena, spec = _scene(seed)
    g = np.random.default_rng(1500 + seed)
    spec = dataclasses.replace(
        spec,
        resolution=float(g.choice([0.0, 0.5, 1.0])),
        min_range=float(g.choice([0.0, 15.0])),
    )
    s = sc.Scenario(arena=sc.Arena(*arena), lidar=spec)
    sensor = sim._Sensor(s)
    a, b = np.random.default_rng(seed), np.random.default_rng(seed)
    got = sensor.sweep(poses, a)
    true_r, _ = lidar.true_ranges(poses, s.robot.radius, spec, arena)
    want = lidar.measure(true_r, spec, b)
    np.testing.assert_array_equal(got, want)
    assert a.random() == b.random()
    assert np.isfinite(want).any() and (np.isinf(want).any() or spec.max_range > 5000.0)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_engines_sweeps_keep_only_what_stood_still(seed: int) -> None:
    """Sweep after sweep, the engine keeps the walls' ranges of each robot standing where
    it stood (`_lidar.sweep_ranges`' kept rows): with some robots moved a little each
    time (one turning on the spot, one by a last bit), one leaving the arena and coming
    back to where it was, every sweep equals `lidar.true_ranges` then `lidar.measure`
    bit for bit."""
    from polyform_gui.core import scenario as sc
    from polyform_gui.core import simulation as sim

    g = np.random.default_rng(1550 + seed)
    n = int(g.integers(4, 30))
    side = float(g.choice([200.0, 500.0]))
    poses = np.column_stack((g.uniform(R, side - R, (n, 2)), g.uniform(-4.0, 4.0, n)))
    spec = LidarSpec(step_deg=float(g.choice([1.0, 2.0])), noise_frac=0.01)
    s = sc.Scenario(arena=sc.Arena(side, side), lidar=spec)
    sensor = sim._Sensor(s)
    start = poses.copy()
    for k in range(6):
        if k > 0:
            moved = g.random(n) < 0.4
            poses = poses.copy()
            poses[moved] += g.normal(0.0, 1.0, (int(moved.sum()), 3)) * (0.5, 0.5, 0.05)
            poses[n - 2, 2] += 0.01  # a turn on the spot
            poses[n - 1, 0] = np.nextafter(poses[n - 1, 0], np.inf)  # the smallest step
        if k == 3:
            poses[0, :2] = (-5.0, side / 2.0)  # outside: the general test
        if k == 4:
            poses[0] = start[0]  # back where it stood before it left
        a, b = np.random.default_rng(seed + k), np.random.default_rng(seed + k)
        got = sensor.sweep(poses, a)
        true_r, _ = lidar.true_ranges(poses, s.robot.radius, spec, (side, side))
        np.testing.assert_array_equal(got, lidar.measure(true_r, spec, b))
        assert a.random() == b.random()
        assert sensor._kept is not None  # what the next sweep compares with: these poses
        np.testing.assert_array_equal(sensor._kept[0], poses)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("mode", ["cooperative", "leader"])
def test_the_engines_hits_equal_numpy(seed: int, mode: str) -> None:
    """`simulation._Sensor.hits` (`_estimation.sweep_hits`) against its numpy original: the
    pairs looked at, the resolution's floor on sigma and the followers' range."""
    from polyform_gui.core import scenario as sc
    from polyform_gui.core import simulation as sim

    ranges, mean, cov, _, spec = _tracking_case(seed)
    g = np.random.default_rng(1600 + seed)
    spec = dataclasses.replace(spec, resolution=float(g.choice([0.0, 1.0])))
    follower_range = float(g.choice([60.0, 150.0, 1e9]))
    s = sc.Scenario(
        lidar=spec, localization=sc.LocalizationSpec(mode, follower_range=follower_range)
    )
    sensor = sim._Sensor(s)
    tracked = g.random(mean.shape[0]) < 0.8
    tracked[0] = False
    got = sensor.hits(ranges, mean, cov, tracked)
    want = ref.sensor_hits(sensor, ranges, mean, cov, tracked)
    assert want.size > 0
    for name in ("a", "b", "q", "sigma"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
        assert getattr(got, name).dtype == getattr(want, name).dtype


@pytest.mark.parametrize("seed", SEEDS)
def test_a_far_followers_hits_still_take_their_beams_from_the_leader(seed: int) -> None:
    """Follower 1 looks at the leader and at follower 2 predicted almost on one spot, 40-80
    units off, beyond the followers' range: every hit on follower 2 is dropped, and the
    engine does not collect them (`_estimation.sightings`' dropped pairs). Where such a hit
    has the smaller residual, the beam is follower 2's and keeps no hit at all: the
    leader's hits are as few as the numpy original's, fewer than with follower 2 not
    tracked."""
    from polyform_gui.core import scenario as sc
    from polyform_gui.core import simulation as sim

    g = np.random.default_rng(1650 + seed)
    d, ang = g.uniform(40.0, 80.0), g.uniform(-np.pi, np.pi)
    u = np.array([np.cos(ang), np.sin(ang)])
    poses = np.zeros((3, 3))
    poses[1] = (250.0, 250.0, g.uniform(-np.pi, np.pi))
    poses[2, :2] = poses[1, :2] + d * u
    poses[0, :2] = poses[2, :2] + g.normal(0.0, 0.4, 2)  # the leader, on follower 2's spot
    spec = LidarSpec(step_deg=float(g.choice([0.5, 1.0])), noise_frac=0.01)
    true_r, _ = lidar.true_ranges(poses, R, spec, (500.0, 500.0))
    ranges = lidar.measure(true_r, spec, g)
    mean = poses.copy()
    mean[2, :2] += g.normal(0.0, 0.3, 2)
    cov = np.zeros((3, 3, 3))
    cov[1:] = np.diag([0.04, 0.04, 1e-4])
    s = sc.Scenario(lidar=spec, localization=sc.LocalizationSpec(follower_range=d - 2 * R - 5))
    sensor = sim._Sensor(s)
    tracked = np.array([False, True, True])
    got = sensor.hits(ranges, mean, cov, tracked)
    want = ref.sensor_hits(sensor, ranges, mean, cov, tracked)
    for name in ("a", "b", "q", "sigma"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
    assert not ((want.a == 1) & (want.b == 2)).any()  # follower 2's hits: all dropped
    alone = ref.sensor_hits(sensor, ranges, mean, cov, np.array([False, True, False]))
    on_leader = int(((want.a == 1) & (want.b == 0)).sum())
    assert 0 < on_leader < int(((alone.a == 1) & (alone.b == 0)).sum())


@pytest.mark.parametrize("seed", SEEDS)
def test_update_distances_equal_numpy(seed: int) -> None:
    """The squared Mahalanobis distances of the track check (a 3 x 3 solve with partial
    pivoting, `_linalg.solve3`) against numpy's solve (LAPACK's gesv): headings across
    the wrap, covariances from tiny to large; a singular covariance gets 0, as numpy's
    row-by-row fallback gives it. Each row within a few eps times its covariance's
    condition number (a backward-stable solve's bound; the draws reach 7e4)."""
    g = np.random.default_rng(1700 + seed)
    m = int(g.integers(1, 40))
    prior = np.column_stack((g.uniform(0.0, 500.0, (m, 2)), g.uniform(-3.2, 3.2, m)))
    post = prior + g.normal(0.0, 1.0, (m, 3)) * g.choice([1e-3, 1.0, 10.0], (m, 1))
    post[:, 2] = np.where(g.random(m) < 0.3, -prior[:, 2], post[:, 2])  # across +-pi
    a = g.normal(0.0, 1.0, (m, 3, 3)) * g.choice([1e-3, 1.0, 30.0], (m, 1, 1))
    cov = a @ a.transpose(0, 2, 1) + np.eye(3) * 1e-6
    tol = 64 * np.finfo(float).eps * np.linalg.cond(cov)
    got = estimation.update_distances(prior, cov, post)
    want = ref.update_distances(prior, cov, post)
    assert (np.abs(got - want) <= tol * np.abs(want)).all()
    if m > 2:
        cov[1] = 0.0  # singular
        got = estimation.update_distances(prior, cov, post)
        want = ref.update_distances(prior, cov, post)
        ok = np.arange(m) != 1
        assert (np.abs(got - want)[ok] <= (tol * np.abs(want))[ok]).all()
        assert got[1] == want[1] == 0.0 and (got > 0).sum() == m - 1


@pytest.mark.parametrize("seed", SEEDS)
def test_merged_pairs_equal_numpy(seed: int) -> None:
    g = np.random.default_rng(1800 + seed)
    n = int(g.integers(0, 40))
    xy = g.uniform(0.0, 60.0, (n, 2))
    if n > 3:
        xy[3] = xy[2]  # two on one spot
    got = _estimation.merged_pairs(np.ascontiguousarray(xy), R)
    want = ref.merged_pairs(xy, R)
    for x, y in zip(got, want, strict=True):
        np.testing.assert_array_equal(x, y)
    assert got[0].size > 0 or n < 4


@pytest.mark.parametrize("seed", range(4))
def test_a_range_rules_out_only_beams_the_gate_turns_down(seed: int) -> None:
    """`_estimation._range_rules_out` skips a beam on its range alone (the triangle
    inequality: the point lies at least |rho - dist| from the disc's centre). Every beam
    it skips must be one `_gated_hit` rejects, above all where the bound is tight: a
    beam pointing at the centre, its range a hair beyond the gate's edge on either side
    (the range at which |rho - dist| equals radius + gate + 3 sigma(rho))."""
    g = np.random.default_rng(500 + seed)
    nb = 360
    step = 2.0 * math.pi / nb
    beam_dir = np.empty((nb, 2))
    have = np.zeros(nb, np.bool_)
    noise, floor, gsig = 0.01, 0.05, 3.0
    ruled = tight = 0
    for _ in range(4000):
        mean = np.zeros((2, 3))
        mean[0] = g.uniform(0, 1000), g.uniform(0, 1000), g.uniform(-math.pi, math.pi)
        beam = int(g.integers(nb))
        off = float(g.normal(0.0, 0.3 * step)) if g.random() < 0.3 else 0.0
        ang = mean[0, 2] + beam * step + off  # the beam's world direction, often the centre's
        d0 = float(g.uniform(2.5 * R, 800.0))
        mean[1, :2] = mean[0, :2] + d0 * np.array([math.cos(ang), math.sin(ang)])
        dist = math.hypot(mean[1, 0] - mean[0, 0], mean[1, 1] - mean[0, 1])
        gate = float(g.uniform(0.5, R))
        side = 1.0 if g.random() < 0.5 else -1.0
        # the edge: |rho - dist| = R + gate + gsig * max(noise * rho, floor), solved for rho
        edge = (dist + side * (R + gate)) / (1.0 - side * gsig * noise)
        if noise * edge < floor:
            edge = dist + side * (R + gate + gsig * floor)
        rel = float(g.choice([0.0, 1e-15, 1e-12, 1e-10, 1e-8, 1e-6, 1e-3, 0.1]))
        rho = edge * (1.0 + side * rel)
        if rho <= 0:
            continue
        c, s = math.cos(mean[0, 2]), math.sin(mean[0, 2])
        if _estimation._range_rules_out(rho, dist, R, gate, noise, floor, gsig):
            ruled += 1
            tight += rel <= 1e-6
            ok = _estimation._gated_hit(
                rho, beam, step, beam_dir, have, mean, 0, 1, c, s, R, gate, noise, floor, gsig
            )[0]
            assert not ok, (rho, dist, gate, rel)
    assert ruled > 1000 and tight > 100  # it does skip beams, some right at the edge


@pytest.mark.parametrize("seed", range(4))
def test_the_transposed_normal_equations_are_the_same_sums(seed: int) -> None:
    """`_estimation.gauss_newton_terms(..., transposed=True)` is H's transpose to the bit and
    the same g: `estimation.correct_joint` hands its transpose to LAPACK as H."""
    ranges, mean, cov, want, spec = _tracking_case(seed)
    hits = _reference_hits(ranges, mean, cov, want, spec)
    tracked = np.ones(mean.shape[0], dtype=bool)
    tracked[0] = False
    h, free, args, _ = estimation._used_hits(hits, tracked)
    assert h.size > 0
    x = np.ascontiguousarray(mean, dtype=np.float64)
    size = 3 * free.size
    consts = (R, size, estimation._HUBER, estimation._MIN_INCIDENCE)
    H, g = _estimation.gauss_newton_terms(x, *args, *consts)
    Ht, gt = _estimation.gauss_newton_terms(x, *args, *consts, True)
    assert not np.array_equal(H, H.T)  # the sums' rounding makes H not quite symmetric
    np.testing.assert_array_equal(Ht, H.T)
    np.testing.assert_array_equal(gt, g)


@pytest.mark.parametrize("seed", range(6))
def test_the_upper_sums_are_the_transposed_ones_where_the_factor_reads(seed: int) -> None:
    """The joint correction sums a hit's terms into the memory's upper triangle alone (row
    <= column, all that the Cholesky factor and the solves read): there, the same bits as
    the whole transposed sums; below it, nothing added."""
    ranges, mean, cov, want, spec = _tracking_case(seed)
    hits = _reference_hits(ranges, mean, cov, want, spec)
    tracked = np.ones(mean.shape[0], dtype=bool)
    tracked[0] = False
    h, free, args, _ = estimation._used_hits(hits, tracked)
    sa, sb = np.asarray(args[-2]), np.asarray(args[-1])
    # hits whose target's slot is below the scanner's, above it, and with the leader
    assert (sa > sb).any() and ((sb > sa) & (sa >= 0)).any() and ((sa < 0) | (sb < 0)).any()
    x = np.ascontiguousarray(mean, dtype=np.float64)
    size = 3 * free.size
    consts = (R, estimation._HUBER, estimation._MIN_INCIDENCE)
    Ht, gt = np.zeros((size, size)), np.zeros(size)
    Hu, gu = np.zeros((size, size)), np.zeros(size)
    _estimation._gauss_newton_sums(Ht, gt, True, x, *args, *consts)
    _estimation._gauss_newton_sums(Hu, gu, True, x, *args, *consts, upper=True)
    np.testing.assert_array_equal(np.triu(Hu), np.triu(Ht))
    assert not np.tril(Hu, -1).any() and np.tril(Ht, -1).any()
    np.testing.assert_array_equal(gu, gt)


@pytest.mark.parametrize("n", [3, 40, 301])
def test_the_in_place_inverse_is_the_copying_one(n: int) -> None:
    """`estimation._spd_inverse(a, symmetric=True)` factors a's transpose in place: the
    same numbers to the bit as the copying path, symmetric, and the inverse (scipy)."""
    from scipy import linalg

    g = np.random.default_rng(n)
    b = g.normal(size=(n, n))
    a = b @ b.T + n * np.eye(n)
    a = 0.5 * (a + a.T)
    plain = estimation._spd_inverse(a.copy())
    fast = estimation._spd_inverse(a.copy(), symmetric=True)
    np.testing.assert_array_equal(fast, plain)
    np.testing.assert_array_equal(fast, fast.T)
    assert fast.flags.c_contiguous
    np.testing.assert_allclose(fast, linalg.inv(a), rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize("seed", SEEDS)
def test_leader_only_a_follower_beside_the_leader_keeps_its_returns(seed: int) -> None:
    """Leader-only, a follower's sweep looks for the leader alone, but another follower
    standing beside the leader (as the scanner sees them) still claims the beams it
    explains best: with the scanner's own pose uncertain (1-sigma 4 units, so its gate
    on the leader is the whole radius) none of the hits taken for the leader's lies on
    the other follower's disc, checked against the true poses; there are hits on the
    leader's disc itself. (Looking for the leader alone took the other's returns for
    the leader's in 20 of 24 such layouts.)"""
    from polyform_gui.core import scenario as sc
    from polyform_gui.core import simulation as sim

    g = np.random.default_rng(1700 + seed)
    ang = g.uniform(-np.pi, np.pi)
    u, v = np.array([np.cos(ang), np.sin(ang)]), np.array([-np.sin(ang), np.cos(ang)])
    poses = np.zeros((3, 3))
    poses[0, :2] = (250.0, 250.0)
    poses[1, :2] = poses[0, :2] + g.uniform(120.0, 180.0) * u  # the scanner
    # follower 2 beside the leader, 1-4 units clear of it, towards the scanner's side
    phi = g.uniform(0.7, 1.4) * g.choice([-1, 1])
    poses[2, :2] = poses[0, :2] + (2 * R + g.uniform(1.0, 4.0)) * (
        np.cos(phi) * u + np.sin(phi) * v
    )
    poses[:, 2] = g.uniform(-np.pi, np.pi, 3)
    spec = LidarSpec(noise_frac=0.002)  # 0.3 units at 150: the discs' returns apart
    true_r, _ = lidar.true_ranges(poses, R, spec, (500.0, 500.0))
    ranges = lidar.measure(true_r, spec, g)
    mean = poses.copy()
    cov = np.zeros((3, 3, 3))
    cov[1] = np.diag([16.0, 16.0, 1e-3])
    cov[2] = np.diag([0.04, 0.04, 1e-4])
    s = sc.Scenario(lidar=spec, localization=sc.LocalizationSpec("leader"))
    got = sim._Sensor(s).hits(ranges, mean, cov, np.array([False, True, True]))
    mine = got.a == 1
    assert np.all(got.b[mine] == 0)
    th = poses[1, 2]
    q = got.q[mine]
    w = poses[1, :2] + np.column_stack(
        (np.cos(th) * q[:, 0] - np.sin(th) * q[:, 1], np.sin(th) * q[:, 0] + np.cos(th) * q[:, 1])
    )
    on_other = np.hypot(*(w - poses[2, :2]).T) < R + 1.0
    assert not on_other.any(), int(on_other.sum())
    assert np.sum(np.abs(np.hypot(*(w - poses[0, :2]).T) - R) < 1.0) > 0


@pytest.mark.parametrize("seed", range(24))
def test_the_route_through_the_visibility_graph_equals_numpy(seed: int) -> None:
    # standing robots at random, some crowding the start or the goal (an allowed distance
    # below the clearance), some rings crossing the arena's edge, some goals walled in
    g = np.random.default_rng(seed)
    k = int(g.integers(1, 11))
    obs = g.uniform(20.0, 480.0, (k, 2))
    start = [*g.uniform(20.0, 480.0, 2), g.uniform(-np.pi, np.pi)]
    goal = (float(g.uniform(20.0, 480.0)), float(g.uniform(20.0, 480.0)))
    if seed % 3 == 0:  # a robot right beside the start, another beside the goal
        obs[0] = np.asarray(start[:2]) + g.uniform(-15.0, 15.0, 2)
        obs[-1] = np.asarray(goal) + g.uniform(-15.0, 15.0, 2)
    if seed % 4 == 1:  # the goal ringed by robots: often nothing connects
        ang = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
        obs = np.asarray(goal) + 25.0 * np.column_stack((np.cos(ang), np.sin(ang)))
    clear = float(g.uniform(20.0, 35.0))
    args = (start, goal, obs, clear, (500.0, 500.0), float(g.uniform(5.0, 15.0)))
    nodes = routing._graph_nodes(*args)
    want = ref.shortest_waypoints(nodes, obs, routing._allowed(start, goal, obs, clear))
    got = routing._shortest_waypoints(*args)
    assert got == want
    if got is not None:  # and the way ends at the goal, each leg clear of every robot
        pts = np.array([start[:2], *got])
        assert got[-1] == goal
        allowed = routing._allowed(start, goal, obs, clear)
        gaps = routing._segment_gaps(pts[:-1], pts[1:], obs)
        assert (gaps >= allowed[None, :]).all()


def _fma(a: float, b: float, c: float) -> float:
    """a * b + c rounded once, as an IEEE fused multiply-add: exact rational arithmetic,
    then Python's correctly rounded int / int (float(Fraction))."""
    from fractions import Fraction

    return float(Fraction(a) * Fraction(b) + Fraction(c))


@pytest.mark.parametrize("n", [1, 2, 5])
def test_the_predicted_joint_covariance_is_each_entrys_fused_chain(n: int) -> None:
    """`_estimation.predict_joint`'s cross block (i, j) is trans[i] joint[i, j]
    trans[j]^T, each product entry a fused multiply-add chain from the first term's
    product, + 0.0 (so no -0.0), whatever vector code the CPU runs: equal, bit for bit,
    to that chain in exact rational arithmetic, correctly rounded; the diagonal blocks
    are cov's; and close to numpy's products."""
    g = np.random.default_rng(40 + n)
    joint = g.normal(size=(3 * n, 3 * n)) * 10.0 ** g.integers(-3, 4, size=(3 * n, 3 * n))
    cov = g.normal(size=(n, 3, 3))
    trans = g.normal(size=(n, 3, 3))
    trans[0, 1] = 0.0  # products of zeros: a -0.0 chain must come out +0.0
    joint[0, :] = -0.0
    got = _estimation.predict_joint(joint, cov, trans)

    def chain(x: np.ndarray, y: list[float]) -> float:  # x[0] y[0], then two fused steps
        return _fma(x[2], y[2], _fma(x[1], y[1], x[0] * y[0])) + 0.0

    exp = np.empty((3 * n, 3 * n))
    for i in range(n):
        for j in range(n):
            if i == j:
                exp[3 * i : 3 * i + 3, 3 * j : 3 * j + 3] = cov[i]
                continue
            blk = joint[3 * i : 3 * i + 3, 3 * j : 3 * j + 3]
            t = [[chain(trans[i, a], list(blk[:, c])) for c in range(3)] for a in range(3)]
            for a in range(3):
                for d in range(3):
                    exp[3 * i + a, 3 * j + d] = chain(trans[j, d], t[a])
    np.testing.assert_array_equal(got, exp)
    assert not np.signbit(got[got == 0.0]).any()
    blocks = joint.reshape(n, 3, n, 3).transpose(0, 2, 1, 3)
    near = np.einsum("iab,ijbc,jdc->ijad", trans, blocks, trans)
    near = near.transpose(0, 2, 1, 3).reshape(3 * n, 3 * n)
    off = ~np.kron(np.eye(n, dtype=bool), np.ones((3, 3), dtype=bool))
    np.testing.assert_allclose(got[off], near[off], rtol=1e-12, atol=1e-12 * np.abs(near).max())
    with pytest.raises(ValueError, match="joint"):
        _estimation.predict_joint(joint[:-1, :-1], cov, trans)


@pytest.mark.parametrize("size", [0, 1, 3, 4, 5, 17, 1000])
def test_the_finiteness_pass_finds_every_infinity_and_nan(size: int) -> None:
    """`_estimation._all_finite` (the matrix passes' check, run in vector registers) is
    numpy's ``isfinite(a).all()`` for a non-finite value at every position, and keeps
    -0.0, subnormals and the largest doubles finite."""
    a = np.linspace(-1.0, 1.0, size)
    if size:
        a[0] = -0.0
        a[-1] = np.finfo(float).max
        a[size // 2] = 5e-324
    assert _estimation._all_finite(a)
    for k in range(size):
        for bad in (np.nan, np.inf, -np.inf):
            b = a.copy()
            b[k] = bad
            assert not _estimation._all_finite(b), (k, bad)
