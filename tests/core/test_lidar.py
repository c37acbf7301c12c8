"""The simulated RP LIDAR (eq. 9) against hand-computed geometry and sensor statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from polyform_gui.core.geometry import arena_walls, ray_disc_distance, ray_segment_distance
from polyform_gui.core.lidar import NO_RETURN, WALL, LidarSpec, sweep_all, sweep_one

ARENA = (500.0, 500.0)
R = 10.0
EXACT = LidarSpec(noise_frac=0.0)


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


def test_disc_straight_ahead_hit_by_beam_zero_at_d_minus_r() -> None:
    spec = LidarSpec(noise_frac=0.0, max_range=100.0)  # walls out of range: misses are inf
    scans = sweep_all([[200, 250, 0.0], [260, 250, 1.3]], R, spec, ARENA, rng())
    s = scans[0]
    assert s.ranges[0] == pytest.approx(60.0 - R)
    assert s.target[0] == 1
    hit = np.flatnonzero(np.isfinite(s.ranges))
    # the disc subtends +-asin(r/d) = +-9.6 degrees: beams -9..9
    assert set(hit) == set(range(0, 10)) | set(range(351, 360))
    assert np.all(s.target[np.isinf(s.ranges)] == NO_RETURN)


@pytest.mark.parametrize(
    ("step", "n"), [(1, 360), (2, 180), (3, 120), (5, 72), (7.5, 48), (0.5, 720)]
)
def test_beam_count(step: float, n: int) -> None:
    spec = LidarSpec(step_deg=step, noise_frac=0.0)
    s = sweep_one([[250, 250, 0.0]], 0, R, spec, ARENA, rng())
    assert s.ranges.shape == s.angles.shape == s.target.shape == (n,)
    assert s.angles[1] == pytest.approx(math.radians(step))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("step_deg", 7.0),
        ("step_deg", 0.0),
        ("dropout", 1.0),
        ("max_range", 10.0),
        ("noise_frac", -1.0),
    ],
)
def test_validate_names_the_field(field: str, value: float) -> None:
    spec = LidarSpec(**{field: value})
    with pytest.raises(ValueError, match=field):
        spec.validate()
    with pytest.raises(ValueError, match=field):
        sweep_all([[250, 250, 0.0]], R, spec, ARENA, rng())


@pytest.mark.parametrize("heading_deg", [0, 30, 90, 181, -45])
def test_first_beam_along_heading_anticlockwise(heading_deg: float) -> None:
    # other robot at world bearing 75 degrees, 80 away
    b = math.radians(75)
    poses = [
        [250, 250, math.radians(heading_deg)],
        [250 + 80 * math.cos(b), 250 + 80 * math.sin(b), 0],
    ]
    s = sweep_all(poses, R, EXACT, ARENA, rng())[0]
    k = (75 - heading_deg) % 360  # beam k points k degrees anticlockwise of the heading
    assert s.target[int(k)] == 1
    assert s.ranges[int(k)] == pytest.approx(70.0)


def test_occluded_disc_never_appears() -> None:
    poses = [[100, 250, 0.0], [150, 250, 0.0], [250, 250, 0.0]]
    s = sweep_all(poses, R, EXACT, ARENA, rng())[0]
    assert 2 not in s.target
    assert 1 in s.target


@pytest.mark.parametrize(
    ("heading", "expect"), [(math.pi, 100.0), (0.0, 400.0), (math.pi / 2, 250.0)]
)
def test_wall_distance(heading: float, expect: float) -> None:
    s = sweep_one([[100, 250, heading]], 0, R, EXACT, ARENA, rng())
    assert s.ranges[0] == pytest.approx(expect)
    assert s.target[0] == WALL


def test_own_disc_does_not_block() -> None:
    s = sweep_one([[250, 250, 0.3]], 0, R, EXACT, ARENA, rng())
    assert np.all(s.target == WALL)
    assert np.all(s.ranges >= 250.0 - 1e-9)


def test_min_range_drops_close_returns() -> None:
    s = sweep_all([[250, 250, 0.0], [270, 250, 0.0]], R, EXACT, ARENA, rng())[0]
    assert np.isinf(s.ranges[0])  # 10 < min_range = 15
    assert s.target[0] == NO_RETURN


def test_matches_geometry_per_beam() -> None:
    g = rng(3)
    poses = np.column_stack((g.uniform(20, 480, (12, 2)), g.uniform(-math.pi, math.pi, 12)))
    spec = LidarSpec(step_deg=2.0, noise_frac=0.0, min_range=0.0)
    scans = sweep_all(poses, R, spec, ARENA, rng())
    wa, wb = arena_walls(*ARENA)
    for i, s in enumerate(scans):
        ang = poses[i, 2] + s.angles
        u = np.column_stack((np.cos(ang), np.sin(ang)))
        o = np.repeat(poses[i : i + 1, :2], len(ang), axis=0)
        others = np.delete(poses[:, :2], i, axis=0)
        t = np.minimum(
            ray_disc_distance(o, u, others, R).min(axis=1),
            ray_segment_distance(o, u, wa, wb).min(axis=1),
        )
        np.testing.assert_allclose(s.ranges, t, rtol=1e-12)


def test_sweep_one_equals_sweep_all_row() -> None:
    poses = [[100, 100, 0.2], [200, 150, 1.0], [300, 120, -2.0]]
    all_ = sweep_all(poses, R, EXACT, ARENA, rng())
    one = sweep_one(poses, 1, R, EXACT, ARENA, rng())
    np.testing.assert_array_equal(one.ranges, all_[1].ranges)
    np.testing.assert_array_equal(one.target, all_[1].target)
    assert one.pose == all_[1].pose


def test_noise_free_output_independent_of_rng() -> None:
    poses = [[100, 100, 0.2], [200, 150, 1.0], [300, 120, -2.0]]
    a = sweep_all(poses, R, EXACT, ARENA, rng(1))
    b = sweep_all(poses, R, EXACT, ARENA, rng(2))
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.ranges, y.ranges)


def test_noise_is_one_percent_of_range() -> None:
    poses = [[250, 250, 0.0], [330, 260, 0.0]]
    truth = sweep_all(poses, R, EXACT, ARENA, rng())[0].ranges
    g = rng(7)
    rel = np.array(
        [
            sweep_all(poses, R, LidarSpec(noise_frac=0.01), ARENA, g)[0].ranges / truth - 1
            for _ in range(100)
        ]
    )
    assert rel.std() == pytest.approx(0.01, rel=0.05)  # 36 000 draws: ~0.4 % standard error
    assert abs(rel.mean()) < 5e-4


def test_dropout_fraction() -> None:
    g = rng(8)
    spec = LidarSpec(noise_frac=0.0, dropout=0.2)
    lost = [
        np.isinf(sweep_one([[250, 250, 0.0]], 0, R, spec, ARENA, g).ranges).mean()
        for _ in range(50)
    ]
    assert np.mean(lost) == pytest.approx(0.2, abs=0.01)  # 18 000 beams: sd 0.003


def test_resolution_rounds() -> None:
    spec = LidarSpec(noise_frac=0.01, resolution=2.0)
    s = sweep_all([[250, 250, 0.0], [330, 260, 0.0]], R, spec, ARENA, rng(9))[0]
    f = s.ranges[np.isfinite(s.ranges)]
    np.testing.assert_allclose(f / 2.0, np.round(f / 2.0))


def test_points_in_arena_frame() -> None:
    s = sweep_all([[100, 250, math.pi / 2], [160, 250, 0.0]], R, EXACT, ARENA, rng())[0]
    p = s.points()
    assert p.shape == (np.isfinite(s.ranges).sum(), 2)
    on_disc = s.target[np.isfinite(s.ranges)] == 1
    d = np.hypot(p[on_disc, 0] - 160, p[on_disc, 1] - 250)
    np.testing.assert_allclose(d, R, atol=1e-9)
    walls = p[~on_disc]
    near_wall = np.minimum.reduce([walls[:, 0], 500 - walls[:, 0], walls[:, 1], 500 - walls[:, 1]])
    np.testing.assert_allclose(near_wall, 0.0, atol=1e-9)
