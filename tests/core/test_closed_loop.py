"""The closed loop: guidance, the filter, cooperative localisation, vectorised supervision.

Every expectation is computed here independently: by geometry, by a plain loop, by
scipy's least squares, or by the chi-square distribution.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import optimize, stats

from polyform_gui.core import scenario as S
from polyform_gui.core.estimation import Hits, correct, predict, sightings
from polyform_gui.core.formation import auto_radius
from polyform_gui.core.guidance import make_polylines, polyline, steer, wheel_distances
from polyform_gui.core.lidar import LidarSpec, measure, true_ranges
from polyform_gui.core.routing import Route, plan_path
from polyform_gui.core.simulation import simulate
from polyform_gui.core.supervision import clear_to_move, crowding

R = 10.0


def _quiet(s: S.Scenario) -> S.Scenario:
    return dataclasses.replace(
        s,
        lidar=dataclasses.replace(s.lidar, noise_frac=0.0),
        robot=dataclasses.replace(s.robot, odometry_noise=S.OdometryNoise(0.0, 0.0)),
    )


# --------------------------------------------------------------------------- guidance


@pytest.mark.parametrize(
    ("start", "goal"),
    [
        ((100.0, 100.0, 0.0), (300.0, 100.0)),  # straight ahead
        ((100.0, 100.0, 0.0), (200.0, 250.0)),  # arc to the left, then a line
        ((100.0, 100.0, math.pi / 2), (250.0, 60.0)),  # arc to the right
    ],
)
def test_pure_pursuit_tracks_a_visible_tangent_path(start, goal) -> None:
    # Drive the exact kinematics (no noise) with the controller and measure how far the
    # robot's centre ever strays from the planned path (sampled finely, independently).
    g = S.RobotGeometry()
    route = Route([plan_path(start, goal, g.turn_radius)])
    lines = make_polylines([polyline(route)], 1)
    fine = route.sample(0.05)[:, :2]
    pose = np.array([start], dtype=float)
    v_max = g.wheel_radius * g.max_wheel_speed
    worst = 0.0
    dt = 0.05
    for _ in range(2000):
        st = steer(
            lines, np.array([0]), pose, np.array([goal]), 12.0, v_max, g.wheel_radius,
            g.axle_length, g.max_wheel_speed,
        )  # fmt: skip
        # wheel limits hold
        wr = (st.v + 0.5 * st.w * g.axle_length) / g.wheel_radius
        wl = (st.v - 0.5 * st.w * g.axle_length) / g.wheel_radius
        assert max(abs(wr[0]), abs(wl[0])) <= g.max_wheel_speed + 1e-9
        dr, dl = wheel_distances(st.v, st.w, g.axle_length, dt)
        pose, _ = predict(pose, np.zeros((1, 3, 3)), dr, dl, g.axle_length, 0.0, 0.0)
        worst = max(worst, float(np.hypot(*(fine - pose[0, :2]).T).min()))
        if math.hypot(pose[0, 0] - goal[0], pose[0, 1] - goal[1]) <= 0.5:
            break
    else:
        pytest.fail("the controller never reached the goal")
    # stated bound: within 1.5 units of the path (pure pursuit cuts the turn-circle arc
    # by about lookahead**2 / (8 rho) less a little, 1.2 units for rho = 15, l = 12)
    assert worst <= 1.5


# --------------------------------------------------------------------------- the filter


def test_joint_correction_matches_scipy_least_squares() -> None:
    # The joint solve (Gauss-Newton steps from the prior) against scipy's least_squares
    # (its own finite-difference Jacobian) on the same cost: priors plus the hits' range
    # residuals (point-to-edge where the beam grazes or misses), unit Huber weights on
    # hits whose residuals stay inside the Huber threshold.
    g = np.random.default_rng(3)
    truth = np.array([[250.0, 250.0, 0.3], [300.0, 260.0, 1.0], [270.0, 310.0, -2.0]])
    spec = LidarSpec(noise_frac=0.0)
    ranges, _ = true_ranges(truth, R, spec, (500.0, 500.0))
    ranges = measure(ranges, dataclasses.replace(spec, noise_frac=0.002), g)
    mean = truth + np.array([[0, 0, 0], [0.8, -0.6, 0.03], [-0.5, 0.7, -0.02]])
    cov = np.zeros((3, 3, 3))
    cov[1:] = np.diag([1.0, 1.0, 0.01])
    want = np.ones((3, 3), dtype=bool)
    np.fill_diagonal(want, False)
    hits = sightings(ranges, np.arange(3), want, mean, cov, R, spec.step_rad, 0.01, 1200.0)
    assert hits.size > 30
    tracked = np.array([False, True, True])
    x, P, used = correct(mean, cov, hits, R, tracked, iterations=8)
    assert used == hits.size

    def res(theta: np.ndarray) -> np.ndarray:
        # written from the geometry: the beam from scanner a through its hit meets disc
        # b at t = along - sqrt(r^2 - off^2) (along: the centre's distance along the
        # beam, off: its distance from it); where it does, the residual is t less the
        # range read, with the reading's sigma at t; elsewhere the hit's distance to the
        # edge, sigma times the cosine of the incidence (at least 0.3). The solve takes a
        # beam entering more grazing than the cosine 0.3 with the derivatives at 0.3:
        # its fixed point is the least squares' with that hit weighted by cos / 0.3.
        p = mean.copy()
        p[1:] = theta.reshape(2, 3)
        a, b, q = hits.a, hits.b, hits.q
        c, s = np.cos(p[a, 2]), np.sin(p[a, 2])
        wx = p[a, 0] + c * q[:, 0] - s * q[:, 1]
        wy = p[a, 1] + s * q[:, 0] + c * q[:, 1]
        rho = np.hypot(q[:, 0], q[:, 1])
        ang = p[a, 2] + np.arctan2(q[:, 1], q[:, 0])
        vx, vy = p[b, 0] - p[a, 0], p[b, 1] - p[a, 1]
        along = vx * np.cos(ang) + vy * np.sin(ang)
        off = np.abs(-vx * np.sin(ang) + vy * np.cos(ang))
        entry_cos = np.sqrt(np.clip(R**2 - off**2, 0.0, None)) / R
        t = along - R * entry_cos
        ranged = (off < R) & (t > 0)
        edge = np.hypot(wx - p[b, 0], wy - p[b, 1])
        # the incidence at the hit: the beam against the outward normal there
        inc = np.abs(((wx - p[b, 0]) * np.cos(ang) + (wy - p[b, 1]) * np.sin(ang)) / edge)
        e = np.where(
            ranged,
            (t - rho) / (hits.sigma * t / rho) * np.sqrt(np.minimum(entry_cos / 0.3, 1.0)),
            (edge - R) / (hits.sigma * np.maximum(inc, 0.3)),
        )
        prior = (p[1:] - mean[1:]) / np.sqrt(np.diagonal(cov[1:], axis1=1, axis2=2))
        return np.concatenate((e, prior.reshape(-1)))

    ref = optimize.least_squares(res, mean[1:].reshape(-1), xtol=1e-12, ftol=1e-12)
    # the sigma used in the solve depends on the pose through the incidence, so the two
    # agree to the precision that small dependence allows
    np.testing.assert_allclose(x[1:].reshape(-1), ref.x, atol=5e-4)
    assert np.abs(x[1:, :2] - truth[1:, :2]).max() < 0.1


def test_two_sweeps_in_turn_count_as_both_at_once() -> None:
    """The cooperative filter keeps the followers' cross covariances, so two sweeps of
    standing followers corrected one after the other leave the covariance that both
    sweeps' hits give in one update (information adds up, each hit counted once); the
    blocks alone, the others taken as independent after the first sweep, end far more
    confident than the hits allow."""
    from polyform_gui.core.estimation import correct_joint

    g = np.random.default_rng(5)
    truth = np.array(
        [[250.0, 250.0, 0.3], [290.0, 255.0, 1.0], [265.0, 295.0, -2.0], [300.0, 300.0, 2.5]]
    )
    spec = LidarSpec(noise_frac=0.0)
    exact, _ = true_ranges(truth, R, spec, (500.0, 500.0))
    noisy = dataclasses.replace(spec, noise_frac=0.01)
    mean = truth + g.normal(0.0, 0.3, truth.shape) * np.array([[0.0], [1.0], [1.0], [1.0]]) * (
        1,
        1,
        0.02,
    )
    cov = np.zeros((4, 3, 3))
    cov[1:] = np.diag([1.0, 1.0, 0.01])
    want = ~np.eye(4, dtype=bool)
    tracked = np.array([False, True, True, True])
    sweeps = []
    for _ in range(2):
        r = measure(exact, noisy, g)
        sweeps.append(sightings(r, np.arange(4), want, mean, cov, R, spec.step_rad, 0.01, 1e9))
    both = Hits(
        *(np.concatenate([getattr(h, f) for h in sweeps]) for f in ("a", "b", "q", "sigma"))
    )

    def joint(c: np.ndarray) -> np.ndarray:
        out = np.zeros((12, 12))
        for k in range(4):
            out[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = c[k]
        return out

    x1, c1, j1, _ = correct_joint(mean, cov, joint(cov), sweeps[0], R, tracked, iterations=8)
    x2, c2, j2, _ = correct_joint(x1, c1, j1, sweeps[1], R, tracked, iterations=8)
    xb, cb, jb, _ = correct_joint(mean, cov, joint(cov), both, R, tracked, iterations=8)
    np.testing.assert_allclose(j2, jb, rtol=0.02, atol=1e-5)
    np.testing.assert_allclose(x2, xb, atol=2e-3)
    # the blocks alone: the second sweep's prior forgets how the first tied them
    _, p1, _ = correct(mean, cov, sweeps[0], R, tracked, iterations=8)
    _, p2, _ = correct(x1, p1, sweeps[1], R, tracked, iterations=8)
    assert (
        np.trace(p2[1:, :2, :2], axis1=1, axis2=2).sum()
        < 0.8 * np.trace(cb[1:, :2, :2], axis1=1, axis2=2).sum()
    )


@pytest.mark.parametrize("m", [1, 4, 30, 57])
def test_covariance_blocks_equal_the_whole_inverse(m: int) -> None:
    # The diagonal 3 x 3 blocks a large team's covariance is read from, against numpy's
    # inverse of the whole matrix; scipy's factor leaves the lower triangle as it was,
    # which the blocks must not read.
    from scipy.linalg import cho_factor

    from polyform_gui.core.estimation import _inverse_blocks

    g = np.random.default_rng(m)
    n = 3 * m
    a = g.normal(size=(n, n)) * np.repeat([1.0, 1.0, 30.0] * m, 1)[None, :]
    H = a @ a.T + 0.1 * np.eye(n)
    c, lower = cho_factor(H)
    assert not lower and np.abs(np.tril(c, -1)).max() > 0
    full = np.linalg.inv(H)
    want = np.stack([full[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] for i in range(m)])
    got = _inverse_blocks(c, m)
    scale = np.abs(want).max(axis=(1, 2))[:, None, None]
    np.testing.assert_allclose(got / scale, want / scale, rtol=0, atol=1e-9)


def _nees_runs(
    mode: str,
    n_runs: int,
    n: int = 4,
    spread: float = 180.0,
    *,
    base: S.Scenario | None = None,
    seed: int = 11,
) -> np.ndarray:
    """NEES of every tracked follower's position in the middle and at the end of seeded
    runs of ``n`` followers (on ``base``, in localisation ``mode``)."""
    out = []
    rng = np.random.default_rng(seed)
    base = dataclasses.replace(base or S.Scenario(), localization=S.LocalizationSpec(mode))
    for _ in range(n_runs):
        s = S.random_scenario(n, spread, rng, base=base)
        run = simulate(s)
        assert run.estimates is not None and run.covariances is not None
        for k in range(1, s.n_followers + 1):
            # at a time in the middle of the execution and at the end
            for t_idx in (len(run.times) // 2, len(run.times) - 1):
                m = run.estimates[t_idx, k]
                if not np.isfinite(m).all():
                    continue
                P = run.covariances[t_idx, k, :2, :2]
                e = run.trajectory[t_idx, k, :2] - m[:2]
                out.append(float(e @ np.linalg.solve(P, e)))
    return np.array(out)


def test_filter_error_is_consistent_with_its_covariance() -> None:
    # Leader-only: every residual touches one follower, so each filter is an exact
    # (iterated) EKF and its position NEES should follow chi-square with 2 dof: the
    # mean within the 99 % interval of the mean of that many chi2(2) draws.
    nees = _nees_runs("leader", 12)
    n = nees.size
    assert n >= 60
    lo = stats.chi2.ppf(0.005, 2 * n) / n
    hi = stats.chi2.ppf(0.995, 2 * n) / n
    assert lo <= nees.mean() <= hi, (nees.mean(), lo, hi)


def test_a_far_standing_follower_swept_again_and_again_stays_consistent() -> None:
    # The sensor model alone: the leader and one follower standing 250 units apart (the
    # range noise 2.5 units, half the robot's radius), the leader-only filter corrected
    # by 80 sweeps of both. The same beams meet the disc at the same places each sweep,
    # so any bias of the residual does not average out while the covariance shrinks:
    # the position NEES over 60 layouts must stay within the 99 % interval of the mean
    # of 60 chi2(2) draws. (A hit point's distance to the disc's edge as the residual
    # of every hit gave 9.9 here.)
    from polyform_gui.core.simulation import _Sensor

    base = S.Scenario(arena=S.Arena(1000, 1000), localization=S.LocalizationSpec("leader"))
    sense = _Sensor(base)
    tracked = np.array([False, True])
    nees = []
    for seed in range(60):
        rng = np.random.default_rng(100 + seed)
        ang = rng.uniform(-math.pi, math.pi)
        true = np.array(
            [
                [500.0, 500.0, rng.uniform(-3, 3)],
                [500 + 250 * math.cos(ang), 500 + 250 * math.sin(ang), rng.uniform(-3, 3)],
            ]
        )
        mean = true.copy()
        mean[1, :2] += rng.normal(0, 0.5, 2)
        mean[1, 2] += rng.normal(0, 0.01)
        cov = np.zeros((2, 3, 3))
        cov[1] = np.diag([0.25, 0.25, 1e-4])
        for _ in range(80):
            mean, cov, used = sense.correct(sense.sweep(true, rng), mean, cov, tracked, wide=False)
            assert used > 0
        e = true[1, :2] - mean[1, :2]
        nees.append(float(e @ np.linalg.solve(cov[1, :2, :2], e)))
    k = len(nees)
    lo = stats.chi2.ppf(0.005, 2 * k) / k
    hi = stats.chi2.ppf(0.995, 2 * k) / k
    assert lo <= np.mean(nees) <= hi, (np.mean(nees), lo, hi)


@pytest.mark.parametrize(("n", "spread"), [(4, 180.0), (7, 150.0), (12, 200.0)])
def test_cooperative_filter_is_consistent_with_its_covariance(n: int, spread: float) -> None:
    # Cooperative: one filter over all followers, their cross covariances kept
    # (`estimation.correct_joint`), so a hit between two followers counts once. The
    # position NEES's mean no higher than the top of the 99 % interval of that many
    # chi2(2) draws' mean (never overconfident), and at least 1.4: the filter is a
    # little conservative at these short ranges (1.5-1.8 here, the 1-sigma it claims at
    # most 1.2 times the error's). The blocks alone (each follower's covariance, the
    # others' taken as independent of it at every sweep) count the mutual hits again
    # and again: 7.0 and 17 here, at 7 and 12 followers.
    nees = _nees_runs("cooperative", 10, n, spread)
    k = nees.size
    assert k >= 8 * n
    hi = stats.chi2.ppf(0.995, 2 * k) / k
    assert 1.4 <= nees.mean() <= hi, (nees.mean(), hi)


@pytest.mark.parametrize(("n", "runs"), [(20, 6), (30, 3)])
def test_a_large_formation_stays_consistent_with_its_covariance(n: int, runs: int) -> None:
    # At the scale benchmark's density (spread 150 sqrt((n + 1) / 8), the arena round
    # the automatic formation) the formation's far side is 160-240 units from the
    # leader. The followers of one run share their errors, so their NEES are not
    # independent draws and chi-square's interval for the mean is too strict: the mean
    # must stay below 3.5 (consistent: 2) and at most 2 % above 13.8 (chi-square's one
    # in a thousand). The point-to-edge residual of every hit gave 5.8 and 10.8 % at 20.
    spread = 150.0 * math.sqrt((n + 1) / 8.0)
    side = max(500.0, 2.0 * (auto_radius(n, 10.0) + spread / 2.0) + 60.0)
    base = S.Scenario(arena=S.Arena(side, side), solver="exact")
    values = _nees_runs("cooperative", runs, n, spread, base=base, seed=21)
    assert values.size >= runs * n
    assert values.mean() < 3.5, values.mean()
    assert np.mean(values > 13.8) <= 0.02, np.mean(values > 13.8)


def test_a_team_of_a_hundred_and_more_keeps_its_cross_covariances() -> None:
    # Past 60 followers the filter used to keep each follower's own block alone, whose
    # NEES at 100 followers was over a thousand; now the full covariance is kept at any
    # size the scenario allows. Two sweeps of a standing 120-follower layout: the
    # filter's joint covariance holds every robot, its diagonal blocks are the
    # returned covariances, and neighbours that see each other are correlated.
    from polyform_gui.core import estimation
    from polyform_gui.core.simulation import _one_blas_thread, _Sensor

    assert estimation.JOINT_UP_TO >= S.MAX_FOLLOWERS
    _one_blas_thread()
    n = 120
    base = S.Scenario(arena=S.Arena(1500.0, 1500.0))
    s = S.random_scenario(n, 600.0, np.random.default_rng(11), base=base)
    sense = _Sensor(s)
    g = np.random.default_rng(12)
    true = s.poses()
    mean = true + np.column_stack(
        (g.normal(0, 0.5, n + 1), g.normal(0, 0.5, n + 1), g.normal(0, 0.01, n + 1))
    )
    mean[0] = true[0]
    cov = np.zeros((n + 1, 3, 3))
    cov[1:] = np.diag([0.25, 0.25, 1e-4])
    tracked = np.ones(n + 1, dtype=bool)
    tracked[0] = False
    for _ in range(2):
        mean, cov, used = sense.correct(sense.sweep(true, g), mean, cov, tracked, wide=False)
        assert used > 0
    joint = sense.joint
    assert joint is not None and joint.shape == (3 * (n + 1), 3 * (n + 1))
    blocks = joint.reshape(n + 1, 3, n + 1, 3)
    for k in range(1, n + 1):
        np.testing.assert_allclose(blocks[k, :, k, :], cov[k], rtol=1e-12, atol=1e-15)
    d = np.hypot(*(true[1:, None, :2] - true[None, 1:, :2]).T)
    near = [(i, j) for i in range(n) for j in range(i + 1, n) if d[i, j] < 40.0]
    assert len(near) > 20
    coupled = [np.abs(blocks[i + 1, :2, j + 1, :2]).max() > 1e-9 for i, j in near]
    assert np.mean(coupled) > 0.9


def test_cooperative_beats_leader_only_on_a_chain() -> None:
    # A chain of followers going away from the leader: the far end sees the leader only
    # at long range (1 % range noise), or not at all when nearer followers hide it.
    # Its neighbours see it at 30 units. Cooperative localisation should place it far
    # better than the leader alone does.
    leader = S.Pose(40.0, 250.0, 0.0)
    followers = tuple(
        S.Pose(80.0 + 30.0 * k, 250.0 + (4.0 if k % 2 else -4.0), 0.5 * k) for k in range(12)
    )
    errs = {}
    for mode in ("leader", "cooperative"):
        s = S.validate(
            S.Scenario(
                leader=leader,
                followers=followers,
                localization=S.LocalizationSpec(mode),
                arena=S.Arena(500.0, 500.0),
            )
        )
        from polyform_gui.core.simulation import _one_blas_thread, _Sensor

        _one_blas_thread()
        sense = _Sensor(s)
        true = s.poses()
        g = np.random.default_rng(5)
        mean = true + np.column_stack(
            (g.normal(0, 2.0, 13), g.normal(0, 2.0, 13), g.normal(0, 0.05, 13))
        )
        mean[0] = true[0]
        cov = np.zeros((13, 3, 3))
        cov[1:] = np.diag([4.0, 4.0, 0.0025])
        tracked = np.ones(13, dtype=bool)
        tracked[0] = False
        for _ in range(5):  # five sweeps of a standing chain
            mean, cov, _ = sense.correct(sense.sweep(true, g), mean, cov, tracked, wide=False)
        errs[mode] = np.hypot(*(mean[1:, :2] - true[1:, :2]).T)
    far = slice(8, 12)
    assert errs["cooperative"][far].mean() < 0.5 * errs["leader"][far].mean()


# --------------------------------------------------------------------------- supervision


def _reference(here, future, movers, clear, hard, remaining):
    """The priority rule of supervision.py as a plain loop over robots and pairs."""
    n = len(here)
    order = sorted((k for k in range(n) if movers[k]), key=lambda k: (-remaining[k], k))
    cleared: list[int] = []
    for k in order:
        ok = True
        for j in range(n):
            if j == k:
                continue
            now = math.dist(here[k], here[j])
            # j where it stands, and where it goes if cleared first (it may stop instead)
            places = [[here[j]] * len(future[k])] + ([future[j]] if j in cleared else [])
            for other in places:
                gap = min(math.dist(a, b) for a, b in zip(future[k], other, strict=True))
                if (gap < hard and gap < now - 1e-9) or (gap < clear and gap < now - 0.5):
                    ok = False
            if not ok:
                break
        if ok:
            cleared.append(k)
    return sorted(cleared)


def test_vectorised_supervision_decides_as_a_plain_loop() -> None:
    g = np.random.default_rng(0)
    checked = blocked = 0
    for _ in range(300):
        n = int(g.integers(2, 12))
        here = g.uniform(0, 120, (n, 2))
        movers = g.random(n) < 0.7
        step = g.normal(0, 6, (n, 2))
        future = here[:, None, :] + step[:, None, :] * (np.arange(1, 5) / 4)[None, :, None]
        future[~movers] = here[~movers, None, :]
        remaining = np.round(g.uniform(0, 5, n), 1)  # ties happen
        vs_f, vs_s = crowding(here, future, movers, 22.0, 21.0)
        got = sorted(np.flatnonzero(clear_to_move(vs_f, vs_s, movers, remaining)).tolist())
        want = _reference(here.tolist(), future.tolist(), movers, 22.0, 21.0, remaining)
        assert got == want
        checked += 1
        blocked += int(movers.sum()) - len(want)
    assert checked == 300 and blocked > 50  # the cases do exercise the rule


@pytest.mark.parametrize(("gap", "cleared"), [(22.5, False), (24.0, False), (26.0, True)])
def test_a_follower_behind_a_moving_one_keeps_room_for_it_to_stop(gap, cleared) -> None:
    # j drives ahead of k, both 3 units an interval, j first (longer to go). If j stops
    # at the next tick (it arrives, or turns on the spot at a corner of its path), k,
    # cleared for the whole interval, ends gap - 3 from it: the discs (r = 10) overlap
    # below 20, and k would come within hard = 21 of where j stands.
    here = np.array([[0.0, 0.0], [gap, 0.0]])
    taus = np.arange(1, 5) / 4
    future = here[:, None, :] + np.array([3.0, 0.0])[None, None, :] * taus[None, :, None]
    movers = np.array([True, True])
    remaining = np.array([1.0, 2.0])  # j (row 1) has further to go: cleared first
    vs_f, vs_s = crowding(here, future, movers, 22.0, 21.0)
    ok = clear_to_move(vs_f, vs_s, movers, remaining)
    assert ok[1]
    worst = gap - 3.0  # k's end of interval against j stopped now
    assert bool(ok[0]) is cleared
    assert cleared == (worst >= 22.0 or (worst >= 21.0 and worst >= gap - 0.5))
    assert not vs_f[0, 1]  # counting on j moving on, k would have gone


# --------------------------------------------------------------------------- whole runs


def test_closed_loop_runs_arrive_with_small_error() -> None:
    rng = np.random.default_rng(7)
    ok = 0
    for _ in range(10):
        s = S.random_scenario(6, 150.0, rng)
        run = simulate(s)
        m = run.metrics
        ok += m.success
        if m.success:
            assert m.truly_arrived == m.believed_arrived == s.n_followers
            assert m.arrival_error_mean < 0.5
            assert run.sweep_times is not None and len(run.sweep_times) == m.sweeps
            # sweeps every 1 / rate seconds (to the tick)
            gaps = np.diff(run.sweep_times)
            assert np.all(np.abs(gaps - 1 / s.lidar.rate_hz) <= s.motion.dt + 1e-9)
    assert ok >= 9


def test_open_loop_is_kept_and_differs() -> None:
    s = S.default_scenario()
    closed = simulate(s)
    opened = simulate(
        dataclasses.replace(s, motion=dataclasses.replace(s.motion, guidance="open-loop"))
    )
    assert opened.metrics.sweeps < closed.metrics.sweeps
    assert closed.metrics.success


@pytest.mark.parametrize(
    ("field", "value", "needle"),
    [
        ("robot.odometry_noise.travel", "-0.1", "robot.odometry_noise.travel"),
        ("robot.odometry_noise.turn", "-1", "robot.odometry_noise.turn"),
        ("lidar.rate_hz", "0", "lidar.rate_hz"),
        ("motion.guidance", '"closed"', "motion.guidance"),
        ("localization.mode", '"both"', "localization.mode"),
        ("motion.lookahead", "0", "motion.lookahead"),
        ("motion.replan_distance", "-2", "motion.replan_distance"),
        ("localization.follower_range", "0", "localization.follower_range"),
        ("localization.follower_range", "-50", "localization.follower_range"),
        ("localization.follower_range", "nan", "localization.follower_range"),
    ],
)
def test_new_fields_are_validated(field, value, needle) -> None:
    with pytest.raises(S.ScenarioError) as info:
        S.apply_overrides(S.default_scenario(), {field: value})
    assert str(info.value).startswith(needle)
    assert "\n" not in str(info.value)


def test_hits_only_on_expected_discs() -> None:
    # Sightings keep the beams that hit the disc where it is expected and nothing else:
    # checked against the ground-truth target of every beam.
    truth = np.array([[250.0, 250.0, 0.0], [320.0, 250.0, 0.0], [250.0, 330.0, 1.0]])
    spec = LidarSpec(noise_frac=0.0)
    ranges, target = true_ranges(truth, R, spec, (500.0, 500.0))
    cov = np.zeros((3, 3, 3))
    cov[1:] = np.diag([1.0, 1.0, 0.01])
    want = np.ones((3, 3), dtype=bool)
    np.fill_diagonal(want, False)
    h: Hits = sightings(ranges, np.arange(3), want, truth, cov, R, spec.step_rad, 0.0, 1200.0)
    beams = np.rint(np.arctan2(h.q[:, 1], h.q[:, 0]) / spec.step_rad).astype(int) % 360
    assert np.all(target[h.a, beams] == h.b)
    for a in range(3):
        for b in range(3):
            if a != b:
                assert np.sum((h.a == a) & (h.b == b)) == np.sum(target[a] == b)


def test_doubt_widens_the_clearance() -> None:
    # Two robots 26 apart; the mover closes to 23 within the interval. With clear = 22 it
    # may; with a doubt of 1.5 units on each (clear 25 for this pair) it must wait.
    here = np.array([[0.0, 0.0], [26.0, 0.0]])
    future = np.array([[[1.0, 0.0], [2.0, 0.0], [2.5, 0.0], [3.0, 0.0]], [[26.0, 0.0]] * 4])
    movers = np.array([True, False])
    vs_f, vs_s = crowding(here, future, movers, 22.0, 21.0)
    assert not vs_s[0, 1]
    vs_f, vs_s = crowding(here, future, movers, 22.0, 21.0, np.array([1.5, 1.5]))
    assert vs_s[0, 1] and not vs_s[1, 0]


# --------------------------------------------------------------------------- late search


def _crowd_with_a_hidden_follower() -> S.Scenario:
    """20 followers at the scale benchmark's density; with this seed the first sweep
    leaves one follower unidentified (checked by the tests that use it)."""
    spread = 150.0 * math.sqrt(21 / 8.0)
    side = max(500.0, 2.0 * (auto_radius(20, R) + spread / 2.0) + 60.0)
    base = S.Scenario(arena=S.Arena(side, side), solver="exact")
    return S.random_scenario(20, spread, np.random.default_rng(66), base=base)


def test_a_follower_hidden_at_the_start_is_found_while_the_others_drive(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Closed loop: a follower the first sweep could not identify is looked for again,
    found through a tracked follower, and driven to the vertex it was left; without the
    search the same run fails on it."""
    from polyform_gui.core import simulation

    s = _crowd_with_a_hidden_follower()
    run = simulate(s, "least-power")
    hidden = [j + 1 for j, e in enumerate(run.localization.estimates) if e is None]
    assert len(hidden) == 1, "the layout no longer hides a follower at the start"
    j = hidden[0]
    found = [e for e in run.events if e.kind == "found"]
    assert [e.robot for e in found] == [j]
    assert found[0].t >= simulation.SEARCH_TIMES[0] - 1e-9
    goal = run.goals[run.assignment.goal_of[j - 1]]
    final = run.trajectory[-1, j, :2]
    assert math.hypot(*(final - goal)) <= s.motion.goal_tolerance
    assert run.metrics.success, run.metrics.failure
    assert run.metrics.localised == 19  # the start's count, as reported

    monkeypatch.setattr(simulation, "SEARCH_TIMES", (1e9,))
    monkeypatch.setattr(simulation, "DEADLOCK_SEARCH", False)  # nor when the rest is stuck
    blind = simulate(s, "least-power")
    assert not blind.metrics.success
    assert f"F{j} was not localised" in blind.metrics.failure


def test_localize_with_anchors_looks_only_for_the_others() -> None:
    """Anchors are held where they are and reported as None; the one follower left is
    placed near its true pose; an anchor that is not a follower is refused."""
    from polyform_gui.core.identification import localize
    from polyform_gui.core.lidar import sweep_all

    s = _crowd_with_a_hidden_follower()
    poses = s.poses()
    scans = sweep_all(poses, R, s.lidar, (s.arena.width, s.arena.height), np.random.default_rng(3))
    anchors = {k: tuple(poses[k]) for k in range(1, 21) if k != 5}
    got = localize(scans, R, anchors=anchors)
    assert [k + 1 for k, e in enumerate(got.estimates) if e is not None] == [5]
    e = got.estimates[4]
    assert e is not None and math.hypot(e.x - poses[5, 0], e.y - poses[5, 1]) < 2.0
    with pytest.raises(ValueError, match="anchors: robot 21"):
        localize(scans, R, anchors={21: (0.0, 0.0, 0.0)})


def test_robots_seen_but_not_identified_are_kept_clear_of(monkeypatch: pytest.MonkeyPatch) -> None:
    """Three followers of which the first sweep identifies two: the third stands where
    the scans saw it until found, and the two moving keep clear of it; told nothing of
    it, one drives into it before it is found."""
    from polyform_gui.core import simulation

    spread = 150.0 * math.sqrt(4 / 8.0)
    base = S.Scenario(solver="exact")
    s = S.random_scenario(3, spread, np.random.default_rng(10671), base=base)
    run = simulate(s, "least-power")
    assert run.metrics.localised == 2, "the layout no longer hides a follower"
    assert run.metrics.collisions == 0
    assert run.metrics.success, run.metrics.failure
    hidden = [j + 1 for j, e in enumerate(run.localization.estimates) if e is None]
    assert sorted(e.robot for e in run.events if e.kind == "found") == hidden
    est0 = run.estimates[0]
    spots = simulation._unseen_robots(
        run.localization, est0, np.isfinite(est0).all(axis=1), s.robot.radius
    )
    true0 = s.poses()
    for j in hidden:  # each hidden follower stands on one of the points kept clear of
        assert np.min(np.hypot(*(spots - true0[j, :2]).T)) < 0.5 * s.robot.radius

    monkeypatch.setattr(simulation, "_unseen_robots", lambda *a: np.zeros((0, 2)))
    blind = simulate(s, "least-power")
    assert blind.metrics.collisions >= 1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_two_estimates_on_one_disc_are_forgotten_and_found_again(
    monkeypatch: pytest.MonkeyPatch, seed: int
) -> None:
    """After the sixth correction (the start's included) F2's estimate is put on F1's
    disc (as a contact can make its hits go to the wrong estimate). The leader sees two
    estimates where one robot stands, forgets both, finds them again at the next sweep,
    and the run succeeds. With the rule turned off the jump is still caught; with every
    check off F2 follows F1's hits and the run fails."""
    from polyform_gui.core import estimation, simulation

    real = simulation._Sensor.correct
    calls = {"n": 0}

    def latched(self, ranges, mean, cov, tracked, *, wide):  # type: ignore[no-untyped-def]
        m, c, k = real(self, ranges, mean, cov, tracked, wide=wide)
        calls["n"] += 1
        if calls["n"] == 6:
            m, c = m.copy(), c.copy()
            m[2], c[2] = m[1] + (0.3, 0.0, 0.0), c[1]
        return m, c, k

    monkeypatch.setattr(simulation._Sensor, "correct", latched)
    s = S.random_scenario(5, 150.0, np.random.default_rng(seed))
    run = simulate(s, "least-power")
    lost = [e for e in run.events if e.kind == "lost"]
    assert sorted((e.robot, e.other) for e in lost) == [(1, 2), (2, 1)]
    t_lost = lost[0].t
    assert t_lost == pytest.approx(run.sweep_times[5])  # the sixth correction's sweep
    found = [e for e in run.events if e.kind == "found" and e.t > t_lost]
    assert sorted(e.robot for e in found) == [1, 2]
    assert run.metrics.success, run.metrics.failure
    for j in (1, 2):
        goal = run.goals[run.assignment.goal_of[j - 1]]
        assert math.hypot(*(run.trajectory[-1, j, :2] - goal)) <= s.motion.goal_tolerance

    # without the rule, the jump itself gives F2 away (`estimation.update_distances`)
    calls["n"] = 0
    monkeypatch.setattr(simulation, "_MERGED", 0.0)
    moved = simulate(s, "least-power")
    lost = [e for e in moved.events if e.kind == "lost"]
    assert [(e.robot, e.t) for e in lost] == [(2, pytest.approx(moved.sweep_times[5]))]
    assert "sigma" in lost[0].detail
    assert moved.metrics.success, moved.metrics.failure

    calls["n"] = 0
    monkeypatch.setattr(estimation, "CONSISTENCY_GATE", math.inf)
    monkeypatch.setattr(estimation, "MISS_BEAMS", 10**6)
    blind = simulate(s, "least-power")
    assert not [e for e in blind.events if e.kind == "lost"]
    assert not blind.metrics.success


def test_far_hits_between_followers_are_left_out_of_the_joint_update() -> None:
    """With ``localization.follower_range`` below the LIDAR's range, the hits a follower
    takes of another follower farther than it are dropped, and only those: every hit
    by the leader or of the leader stays, whatever its range; at the LIDAR's range
    nothing is dropped."""
    from polyform_gui.core import simulation

    poses = np.array(
        [[250.0, 250.0, 0.0], [100.0, 250.0, 0.3], [470.0, 330.0, 2.0], [130.0, 300.0, -1.0]]
    )
    lidar = dataclasses.replace(S.LidarSpec(), noise_frac=0.0)
    base = S.Scenario(lidar=lidar, localization=S.LocalizationSpec(follower_range=lidar.max_range))
    ranges, _ = true_ranges(poses, R, base.lidar, (500.0, 500.0))
    cov = np.zeros((4, 3, 3))
    cov[1:] = np.diag([0.01, 0.01, 1e-5])
    tracked = np.array([False, True, True, True])
    everything = simulation._Sensor(base).hits(ranges, poses, cov, tracked)
    limit = 200.0
    near = dataclasses.replace(base, localization=S.LocalizationSpec(follower_range=limit))
    kept = simulation._Sensor(near).hits(ranges, poses, cov, tracked)
    rho = np.hypot(everything.q[:, 0], everything.q[:, 1])
    far = (everything.a != 0) & (everything.b != 0) & (rho > limit)
    assert far.any() and (~far).any()
    assert ((everything.a == 0) & (rho > limit)).any()  # the leader's far hits are kept
    for name in ("a", "b", "q", "sigma"):
        np.testing.assert_array_equal(getattr(kept, name), getattr(everything, name)[~far])


@pytest.mark.parametrize("reroutes", [0, 2])
def test_a_deadlock_is_routed_round_with_more_room(
    reroutes: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The scale benchmark's 7-follower trial 77 (least power): at 12.9 s F6 can move
    nowhere without coming too close to a standing robot, and nobody else can move.
    Without the deadlock's re-route (none allowed, nor the later resolutions) the run
    fails there; with it, F6 is routed round with 2 units of room, and every follower
    arrives with no contact. (The
    layout was trial 128, minimum time, until followers held the speed they were cleared
    at between checks, which changed how that run approached its deadlock.)"""
    from polyform_gui.core import simulation as sim

    monkeypatch.setattr(sim, "DEADLOCK_REROUTES", reroutes)
    for later in ("MAX_YIELDS", "DOUBT_RELAXATIONS"):  # the resolutions after the re-routes
        monkeypatch.setattr(sim, later, 0)
    spread, side = 150.0, 500.0  # benchmarks/scale.py's geometry(7)
    base = S.Scenario(arena=S.Arena(side, side), solver="exact")
    s = S.random_scenario(7, spread, np.random.default_rng(1000 * 7 + 77), base=base)
    run = simulate(s, "least-power")
    rerouted = [e for e in run.events if e.kind == "replan" and "nobody could move" in e.detail]
    if reroutes == 0:
        assert not run.metrics.success
        assert "deadlock" in run.metrics.failure and not rerouted
    else:
        assert run.metrics.success and run.metrics.collisions == 0
        assert [e.robot for e in rerouted] == [6] and "2 units of room" in rerouted[0].detail


def test_a_follower_cleared_while_turning_on_the_spot_does_not_set_off_unchecked(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Fig. 10(b), cluster matching, spread 100, trial 177: F1 turns on the spot 21.07
    from F3 when it is cleared (speed 0, so the check sees no approach); driving off at
    full speed at the next tick, before the next check, it touched F3. Held to the speed
    it was cleared at until then, no robot touches another, and the run succeeds."""
    from polyform_gui.core import experiments as ex
    from polyform_gui.core import simulation

    exp = ex.make_experiment({"robots": [7], "spread": [100.0]}, trials=200, seed=1)
    (cfg,) = [c for c, t in exp.row_keys() if t == 177]
    s, _ = ex.trial_scenario(exp.base, cfg, 177, exp.seed)
    run = simulate(s, "cluster-matching")
    assert run.metrics.collisions == 0 and run.metrics.success, run.metrics.failure
    gaps = np.hypot(*(run.trajectory[:, 1, :2] - run.trajectory[:, 3, :2]).T)
    assert gaps.min() >= 2 * s.robot.radius

    monkeypatch.setattr(simulation, "HOLD_CLEARED_SPEED", False)
    loose = simulate(s, "cluster-matching")
    assert loose.metrics.collisions >= 1
