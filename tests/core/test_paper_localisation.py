"""The paper's re-localisation at every sweep (eqs. 9-21, no filter): hand-made sweeps
whose answers are worked out here by ray-disc geometry, and the simulator under the
paper's estimator."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from polyform_gui.core import paper_localisation as pl
from polyform_gui.core.scenario import (
    LocalizationSpec,
    ScenarioError,
    apply_profile,
    default_scenario,
    random_scenario,
    validate,
)
from polyform_gui.core.simulation import simulate

R = 10.0
STEP = math.radians(1.0)
ANGLES = np.arange(360) * STEP


def ray_cast(
    pose: tuple[float, float, float], discs: list[tuple[float, float]], radius: float = R
) -> np.ndarray:
    """Each beam's range to the nearest disc of radius R (inf if none), by the quadratic
    |o + t u - c| = radius, smallest positive root."""
    x, y, th = pose
    out = np.full(ANGLES.shape[0], np.inf)
    for k, a in enumerate(ANGLES):
        ux, uy = math.cos(th + a), math.sin(th + a)
        for cx, cy in discs:
            fx, fy = cx - x, cy - y
            along = fx * ux + fy * uy
            perp2 = fx * fx + fy * fy - along * along
            if along > 0 and perp2 <= radius * radius:
                out[k] = min(out[k], along - math.sqrt(radius * radius - perp2))
    return out


def sweeps(poses: list[tuple[float, float, float]], radius: float = R) -> np.ndarray:
    return np.array(
        [
            ray_cast(p, [(q[0], q[1]) for j, q in enumerate(poses) if j != i], radius)
            for i, p in enumerate(poses)
        ]
    )


def run(ranges, mean, matrix="leader", cov=4.0):
    n1 = mean.shape[0]
    c = np.tile(np.diag([cov, cov, 0.05]), (n1, 1, 1))
    return pl.relocalise(
        ranges, mean, c, np.ones(n1, dtype=bool), ANGLES, R, step=STEP, noise=0.0,
        floor=1e-6, matrix=matrix,
    )  # fmt: skip


def test_centre_is_the_shortest_beams_hit_plus_the_radius():
    # follower off every beam: centre at bearing atan2(20, 60) = 18.43 degrees
    leader, fol = (0.0, 0.0, 0.0), (60.0, 20.0, math.radians(200.0))
    ranges = sweeps([leader, fol])
    k = int(np.argmin(ranges[0]))  # with exact ranges, the beam nearest the centre
    D = math.hypot(60.0, 20.0)
    delta = math.atan2(20.0, 60.0) - math.radians(k)
    e = D * math.sin(delta)
    hit = D * math.cos(delta) - math.sqrt(R * R - e * e)  # ray-disc, by hand
    want = (hit + R) * np.array([math.cos(math.radians(k)), math.sin(math.radians(k))])
    assert k == 18
    guess = np.array([[0.0, 0.0, 0.0], [58.0, 22.0, 3.3]])
    mean, cov, placed = run(ranges, guess)
    assert placed == 1
    assert mean[1, :2] == pytest.approx(want, abs=1e-9)
    # heading from the reciprocal bearings (eq. 11): the follower's beam nearest the
    # leader's direction (world 198.43 deg, so 358.43 deg in its frame: beam 358)
    k_back = int(np.argmin(ranges[1]))
    assert k_back == 358
    theta = math.radians(k) - math.radians(k_back) + math.pi
    assert math.cos(mean[1, 2] - theta) == pytest.approx(1.0, abs=1e-12)
    # the estimate is the beam's, not the truth: off by about D * (half a step) at most
    off = math.hypot(*(mean[1, :2] - np.array(fol[:2])))
    assert 0.1 < off < D * STEP
    # its covariance: along / across the beam from the paper estimator's bounds
    assert cov[1, 0, 0] > 0 and cov[1, 1, 1] > 0


def test_exact_on_a_beam_and_a_follower_the_leader_does_not_see():
    leader, f1, f2 = (0.0, 0.0, 0.0), (50.0, 0.0, math.pi / 2), (50.0, 40.0, 0.0)
    ranges = sweeps([leader, f1, f2])
    # the leader does not see F2 (its beams there return nothing)
    toward = math.degrees(math.atan2(40.0, 50.0))
    ranges[0, int(toward) - 12 : int(toward) + 13] = np.inf
    guess = np.array([[0.0, 0.0, 0.0], [51.0, 1.0, 1.5], [49.0, 41.0, 0.1]])
    mean, _, placed = run(ranges, guess, "leader")
    assert placed == 1
    # F1: beam 0 hits it at 40, centre 40 + 10 along it; F1's beam 90 (world 180) sees
    # the leader: theta_1 = 0 + 0 - pi/2 + pi
    assert mean[1] == pytest.approx([50.0, 0.0, math.pi / 2], abs=1e-9)
    assert mean[2] == pytest.approx(guess[2])  # not seen: its expected pose stands
    mean, _, placed = run(ranges, guess, "paper")
    assert placed == 2
    # through F1: F1's beam 0 (world 90 deg) hits F2 at 30, so F2 at (50, 0) + 40 (0, 1);
    # F2's beam 270 (world 270) sees F1: theta_2 = pi/2 + 0 - 3 pi/2 + pi = 0
    assert mean[2, :2] == pytest.approx([50.0, 40.0], abs=1e-9)
    assert math.cos(mean[2, 2]) == pytest.approx(1.0, abs=1e-12)


def test_a_cluster_far_from_every_expected_pose_is_not_matched():
    leader, fol = (0.0, 0.0, 0.0), (60.0, 0.0, math.pi)
    ranges = sweeps([leader, fol])
    guess = np.array([[0.0, 0.0, 0.0], [0.0, 80.0, 0.0]])  # expected 100 away
    mean, _, placed = run(ranges, guess, cov=1.0)
    assert placed == 0
    assert mean[1] == pytest.approx(guess[1])


def test_matrix_is_checked_by_name():
    with pytest.raises(ValueError, match="localization.matrix = 'both'"):
        run(sweeps([(0.0, 0.0, 0.0), (50.0, 0.0, 0.0)]), np.zeros((2, 3)), "both")
    s = replace(default_scenario(), localization=LocalizationSpec(matrix="both"))
    with pytest.raises(ScenarioError, match="localization.matrix.*both"):
        validate(s)


def _on_a_leader_beam(est: np.ndarray, leader: np.ndarray, step: float) -> bool:
    a = math.atan2(est[1] - leader[1], est[0] - leader[0]) - leader[2]
    q = a / step
    return abs(q - round(q)) < 1e-6


@pytest.mark.parametrize("estimator", ["paper", "fit"])
def test_every_sweeps_estimate_is_eqs_16_21s(estimator):
    """Under the paper's estimator with the leader's matrix, each estimate right after a
    sweep that found the follower lies on one of the leader's beam lines (eqs. 20-21
    put the centre on the chosen beam): no filter moves it off. The circle fit's do not."""
    base = apply_profile(default_scenario(), "paper")
    s = random_scenario(4, 150.0, np.random.default_rng(3), base=base)
    s = replace(s, estimator=estimator, localization=replace(s.localization, matrix="leader"))
    r = simulate(s, "least-power")
    assert r.estimates is not None and r.sweep_times is not None
    step = s.lidar.step_rad
    frames = [int(np.argmin(np.abs(r.times - t))) for t in r.sweep_times[1:]]
    on = [
        _on_a_leader_beam(r.estimates[f, k], r.estimates[f, 0], step)
        for f in frames
        for k in range(1, s.n_followers + 1)
        if np.isfinite(r.estimates[f, k, 0])
    ]
    assert len(on) > 50
    share = sum(on) / len(on)
    if estimator == "paper":
        assert share > 0.9
    else:
        assert share < 0.1


def test_radius_by_eq_19_worked_by_hand():
    # a disc of radius 10 centred 50 ahead: beams -11 .. 11 degrees hit it (asin(10 / 50)
    # = 11.54 deg), the shortest (beam 0) at d = 40. Eq. 19 with the centre at d + r on
    # beam 0: a beam at delta passes it at (d + r) sin(delta), = r when
    # r = d s / (1 - s): 9.4321 for the last hit (11 deg), 10.4994 for the first miss
    # (12 deg); each side's estimate is their mean, 9.9658 (by hand: 40 x 0.190809 /
    # 0.809191 and 40 x 0.207912 / 0.792088)
    ranges = sweeps([(0.0, 0.0, 0.0), (50.0, 0.0, 0.0)])[0]
    assert np.flatnonzero(np.isfinite(ranges)).tolist() == [*range(12), *range(349, 360)]
    got = pl.estimate_radius(ranges, ANGLES, 10.0, step=STEP)
    assert got == pytest.approx(0.5 * (9.43209 + 10.49942), abs=1e-4)


@pytest.mark.parametrize("true_radius", [6.0, 9.0, 15.0])
def test_radius_is_estimated_not_assumed(true_radius):
    """Discs of another radius than the nominal 10: the estimate follows them (within
    5 % at a 1 degree step, 50-70 units away)."""
    poses = [(0.0, 0.0, 0.0), (50.0, 20.0, 0.0), (-60.0, 10.0, 0.0), (10.0, -70.0, 0.0)]
    ranges = sweeps(poses, true_radius)[0]
    got = pl.estimate_radius(ranges, ANGLES, 10.0, step=STEP)
    assert got == pytest.approx(true_radius, rel=0.05)
    assert abs(got - 10.0) > 0.5


def test_radius_is_checked_by_name():
    s = replace(default_scenario(), localization=LocalizationSpec(radius="guessed"))
    with pytest.raises(ScenarioError, match="localization.radius.*guessed"):
        validate(s)


def test_d_read_as_the_range_or_as_the_distance_to_the_centre():
    # the follower 50 ahead: beam 0 meets its near face at 40. Read as that range, d + r
    # = 50 is the centre; read as the paper defines d (the distance to the centre, 50),
    # eqs. 20-21 put the centre at 50 + 10 = 60
    ranges = sweeps([(0.0, 0.0, 0.0), (50.0, 0.0, math.pi)])
    guess = np.array([[0.0, 0.0, 0.0], [52.0, 1.0, 3.0]])
    c = np.tile(np.diag([4.0, 4.0, 0.05]), (2, 1, 1))
    ones = np.ones(2, dtype=bool)
    for d, x in (("range", 50.0), ("centre", 60.0)):
        mean, _, _ = pl.relocalise(
            ranges, guess, c, ones, ANGLES, R, step=STEP, noise=0.0, floor=1e-6, d=d
        )
        assert mean[1, :2] == pytest.approx([x, 0.0], abs=1e-9)
    with pytest.raises(ValueError, match="localization.d = 'surface'"):
        pl.relocalise(
            ranges, guess, c, ones, ANGLES, R, step=STEP, noise=0.0, floor=0.0, d="surface"
        )
    s = replace(default_scenario(), localization=LocalizationSpec(d="surface"))
    with pytest.raises(ScenarioError, match="localization.d.*surface"):
        validate(s)


# --------------------------------------------------------------------------- too near


MIN_RANGE = 15.0


def near_sweeps(poses: list[tuple[float, float, float]]) -> np.ndarray:
    """`sweeps` with the returns nearer than the sensor's minimum range lost (inf), as
    `lidar.measure` loses them."""
    ranges = sweeps(poses)
    ranges[ranges < MIN_RANGE] = np.inf
    return ranges


def _off(centre_local: tuple[float, float], scanner, truth) -> float:
    """How far a centre in the scanner's frame lands from ``truth`` in the arena."""
    x, y, th = scanner
    u, w = centre_local
    gx, gy = x + math.cos(th) * u - math.sin(th) * w, y + math.sin(th) * u + math.cos(th) * w
    return math.hypot(gx - truth[0], gy - truth[1])


@pytest.mark.parametrize(
    ("dist", "bearing_deg"),
    [(22.85, 10.0), (21.0, 0.3), (24.5, 359.6), (23.0, 181.7), (20.6, 95.0), (24.9, 270.2)],
)
def test_a_disc_inside_the_minimum_range_is_one_disc_where_it_stands(dist, bearing_deg):
    # The near face (dist - R < 15) returns nothing: the sweep holds two arcs with no
    # return between them (bearings near 0 wrap the sweep's end into its start).
    b = math.radians(bearing_deg)
    leader, truth = (0.0, 0.0, 0.0), (dist * math.cos(b), dist * math.sin(b))
    ranges = near_sweeps([leader, (*truth, 1.0)])[0]
    assert np.isinf(ranges[round(bearing_deg) % 360])  # the middle: nothing returned
    two = pl._clusters(ranges, ANGLES, R, 0.0, 1e-6, 0.0)
    assert len(two) == 2  # eqs. 16-21 alone: two discs to either side (r off at 21-23)
    assert min(_off(c.centre_local, leader, truth) for c in two) > 1.5
    one = pl._clusters(ranges, ANGLES, R, 0.0, 1e-6, 0.0, MIN_RANGE)
    assert len(one) == 1 and isinstance(one[0], pl.NearCluster)
    # the bisector is off by at most half a step: across, dist * step / 2 (0.22 at 25)
    assert _off(one[0].centre_local, leader, truth) < 0.3
    e_rng, e_lat = pl._bounds(one, R, STEP, 0.0, 1e-6)
    c = np.array(one[0].centre_local)
    u = np.array(truth) / dist
    err = c - np.array(truth)
    assert abs(err @ u) <= e_rng[0] + 1e-9
    assert abs(err[0] * -u[1] + err[1] * u[0]) <= e_lat[0] + 1e-9


def test_discs_with_nothing_between_them_beyond_the_minimum_range_stay_two():
    # two followers 60 away, 30 degrees apart: the beams between them return nothing
    # (no walls here), but their faces are far beyond the minimum range
    leader = (0.0, 0.0, 0.0)
    a, b = (60.0, 0.0), (60.0 * math.cos(0.5), 60.0 * math.sin(0.5))
    ranges = near_sweeps([leader, (*a, 0.0), (*b, 0.0)])[0]
    cl = pl._clusters(ranges, ANGLES, R, 0.0, 1e-6, 0.0, MIN_RANGE)
    assert len(cl) == 2 and not any(isinstance(c, pl.NearCluster) for c in cl)
    assert sorted(round(_off(c.centre_local, leader, p), 6) < 1.0 for c, p in zip(cl, (a, b)))


def test_a_follower_inside_the_minimum_range_is_placed_where_it_stands():
    # the follower 22.4 from the leader: each sees the other as two arcs
    leader, fol = (100.0, 100.0, 0.3), (120.0, 110.0, math.radians(200.0))
    ranges = near_sweeps([leader, fol])
    guess = np.array([[*leader], [118.0, 112.0, math.radians(195.0)]])
    c = np.tile(np.diag([4.0, 4.0, 0.05]), (2, 1, 1))
    kw = dict(step=STEP, noise=0.0, floor=1e-6)
    tracked = np.ones(2, dtype=bool)
    off, _, _ = pl.relocalise(ranges, guess, c, tracked, ANGLES, R, **kw)
    assert math.hypot(off[1, 0] - fol[0], off[1, 1] - fol[1]) > 0.4 * R
    mean, cov, placed = pl.relocalise(
        ranges, guess, c, tracked, ANGLES, R, min_range=MIN_RANGE, **kw
    )
    assert placed == 1
    assert math.hypot(mean[1, 0] - fol[0], mean[1, 1] - fol[1]) < 0.3
    # eq. 11 from the two bisectors, each within half a step
    assert abs(math.remainder(mean[1, 2] - fol[2], 2 * math.pi)) < STEP
    assert np.all(np.linalg.eigvalsh(cov[1, :2, :2]) > 0)


def test_identification_places_a_follower_inside_the_minimum_range():
    from polyform_gui.core import identification as loc
    from polyform_gui.core.lidar import Scan

    poses = [(100.0, 100.0, 0.0), (121.0, 104.0, 2.0), (100.0, 160.0, -1.0)]
    ranges = near_sweeps(poses)
    none = np.full(ANGLES.shape[0], -1, dtype=np.int64)
    scans = [Scan(ANGLES, ranges[i], none, poses[i]) for i in range(3)]
    kw = dict(range_noise=0.0, range_floor=1e-6)
    found = loc.localize(scans, R, "paper", min_range=MIN_RANGE, **kw).estimates
    assert found[0] is not None and found[1] is not None
    assert math.hypot(found[0].x - 121.0, found[0].y - 104.0) < 0.3
    assert math.hypot(found[1].x - 100.0, found[1].y - 160.0) < 0.3
    plain = loc.localize(scans, R, "paper", **kw).estimates
    assert plain[0] is None or math.hypot(plain[0].x - 121.0, plain[0].y - 104.0) > 0.4 * R


def test_a_disc_partly_hidden_from_the_leader_is_placed_from_a_follower_that_sees_it_whole():
    # F1 (50 ahead of the leader) hides the lower part of F2 (at 80, 14) from it: eqs.
    # 16-21 on the leader's partial arc put F2 several units off. F1's sweep sees F2
    # whole, 33 away, and F1's own pose is sure (placed by the leader, 50 away).
    leader, f1, f2 = (0.0, 0.0, 0.0), (50.0, 0.0, 0.4), (80.0, 14.0, 2.0)
    ranges = sweeps([leader, f1, f2])
    guess = np.array([leader, (51.0, 1.0, 0.38), (79.0, 13.0, 2.05)])
    only_leader, _, _ = run(ranges, guess, matrix="leader")
    assert math.hypot(only_leader[2, 0] - f2[0], only_leader[2, 1] - f2[1]) > 2.0
    mean, cov, placed = run(ranges, guess, matrix="paper")
    assert placed == 2
    assert math.hypot(mean[1, 0] - f1[0], mean[1, 1] - f1[1]) < 0.5
    # through F1: its sweep's error (half a step across at 33) and F1's own pose error
    assert math.hypot(mean[2, 0] - f2[0], mean[2, 1] - f2[1]) < 1.0
    assert cov[2, 0, 0] + cov[2, 1, 1] < 4.0
