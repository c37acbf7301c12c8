"""Formation shapes beyond the polygon: vertices by hand, spacing up to 100 followers, bad
``formation.points`` refused, fit and arena checks for every shape, and one run each."""

from __future__ import annotations

import dataclasses
import itertools
import json
import math

import numpy as np
import pytest
from scipy.spatial.distance import pdist

from polyform_gui import cli
from polyform_gui.core import formation as F
from polyform_gui.core import scenario as S
from polyform_gui.core.simulation import simulate

SHAPES = ("line", "column", "wedge", "grid", "circle", "points")
H = 50.0 * math.sqrt(0.5)  # a wedge arm's step along each axis at 45 degrees, spacing 50


def _scenario(shape: str, n: int = 4, **formation) -> S.Scenario:
    """``n`` followers in a row near the bottom, the leader at (250, 250)."""
    followers = tuple(S.Pose(60.0 + 45.0 * k, 40.0) for k in range(n))
    spec = S.FormationSpec(shape=shape, **formation)
    return dataclasses.replace(
        S.default_scenario(), leader=S.Pose(250.0, 250.0), followers=followers, formation=spec
    )


# The n = 4 layouts by hand: spacing 50 (the automatic 2.5 diameters of r = 10), centre
# (250, 250), rotation 0 (the formation faces +x; the line runs across it along y).
BY_HAND = {
    "line": [(250, 150), (250, 200), (250, 300), (250, 350)],
    "column": [(150, 250), (200, 250), (300, 250), (350, 250)],
    "wedge": [
        (250 - H, 250 + H),
        (250 - H, 250 - H),
        (250 - 2 * H, 250 + 2 * H),
        (250 - 2 * H, 250 - 2 * H),
    ],  # fmt: skip
    "grid": [(225, 225), (225, 275), (275, 225), (275, 275)],
}


@pytest.mark.parametrize("shape", sorted(BY_HAND))
def test_four_followers_by_hand(shape: str) -> None:
    goals = F.formation_goals(S.validate(_scenario(shape)))
    np.testing.assert_allclose(goals, BY_HAND[shape], atol=1e-9)


def test_rotation_turns_the_shape_about_the_centre() -> None:
    # Facing +y, the line runs along x: offsets -2, -1, 1, 2 spacings along (-1, 0).
    s = _scenario("line", rotation_deg=90.0, spacing=30.0)
    np.testing.assert_allclose(
        F.formation_goals(s), [(310, 250), (280, 250), (220, 250), (190, 250)], atol=1e-9
    )
    # A column of three facing -x: the odd one out ahead, i.e. at -x.
    s = _scenario("column", n=3, rotation_deg=180.0)
    np.testing.assert_allclose(
        F.formation_goals(s), [(300, 250), (200, 250), (150, 250)], atol=1e-9
    )


def test_grid_of_eight_is_the_square_ring_round_the_leader() -> None:
    got = F.formation_goals(_scenario("grid", n=8, spacing=40.0))
    ring = {(250 + 40 * a, 250 + 40 * b) for a in (-1, 0, 1) for b in (-1, 0, 1)} - {(250, 250)}
    assert {(round(x, 9), round(y, 9)) for x, y in got} == ring


def test_circle_is_the_polygon_round_the_leader() -> None:
    for n in (3, 5, 12):
        s = _scenario("circle", n=n, rotation_deg=17.0)
        poly = F.regular_polygon(n, (250.0, 250.0), F.auto_radius(n, 10.0), 17.0)
        np.testing.assert_allclose(F.formation_goals(s), poly, atol=1e-12)


def test_points_are_placed_round_the_centre_and_turned() -> None:
    pts = ((60.0, 0.0), (0.0, 40.0), (-30.0, -30.0))
    s = _scenario("points", n=3, points=pts, centre=(100.0, 120.0))
    np.testing.assert_allclose(F.formation_goals(s), [(160, 120), (100, 160), (70, 90)])
    s = _scenario("points", n=3, points=pts, centre=(100.0, 120.0), rotation_deg=90.0)
    np.testing.assert_allclose(F.formation_goals(s), [(100, 180), (60, 120), (130, 90)])


def test_polygon_side_from_spacing() -> None:
    s = _scenario("polygon", n=6, spacing=70.0)  # a hexagon's side is its radius
    goals = F.formation_goals(s)
    np.testing.assert_allclose(np.hypot(*(goals - (250.0, 250.0)).T), 70.0)


@pytest.mark.parametrize("shape", ["line", "column", "wedge", "grid", "circle", "polygon"])
def test_default_spacing_keeps_every_two_vertices_and_the_leader_apart(shape: str) -> None:
    # A huge arena, so that only spacing is tested; 2 r + margin = 22.
    big = S.Arena(width=20000.0, height=20000.0)
    for n in (*range(1, 30), 50, 99, 100):
        s = dataclasses.replace(_scenario(shape, n=n), arena=big, leader=S.Pose(10000.0, 10000.0))
        goals = F.formation_goals(s)
        assert goals.shape == (n, 2)
        if n >= 2:
            assert pdist(goals).min() >= 22.0 - 1e-9, (shape, n)
        lead = np.hypot(goals[:, 0] - 10000.0, goals[:, 1] - 10000.0)
        assert lead.min() >= 22.0 - 1e-9, (shape, n)


def test_grid_is_as_square_as_possible() -> None:
    big = S.Arena(width=20000.0, height=20000.0)
    for n, side in ((4, 2), (8, 3), (9, 4), (16, 4), (100, 10)):
        s = dataclasses.replace(_scenario("grid", n=n), arena=big, leader=S.Pose(1e4, 1e4))
        g = F.formation_goals(s)
        extent = (g.max(axis=0) - g.min(axis=0)) / 50.0 + 1
        assert extent.max() <= side + 1e-9, (n, extent)


def test_too_small_spacing_is_refused_naming_it() -> None:
    with pytest.raises(F.FormationError, match=r"^formation.spacing: 20 puts vertices 1 and 2"):
        F.formation_goals(_scenario("column", spacing=20.0))


def _load(points) -> S.Scenario:
    data = S.to_dict(_scenario("points", n=3))
    data["formation"]["points"] = points
    return S.loads(json.dumps(data).replace('"BIG"', "1e999"))  # JSON has no infinity


@pytest.mark.parametrize(
    ("points", "message"),
    [
        (
            [[60, 0], [0, 60]],
            "formation.points: has 2 points; needs one per follower (3) "
            "(got [[60.0, 0.0], [0.0, 60.0]])",
        ),
        ([[60, 0], [0, 60], [0, 70]], "formation.points[2]: is 10 from formation.points[1]"),
        ([[60, 0], [0, 60], ["BIG", 0]], "formation.points[2][0]: must be a finite number"),
        ([[60, 0], [0, 60], [0]], "formation.points[2]: must be a list of 2 numbers"),
        ([[60, 0], [0, 60], ["a", 0]], "formation.points[2][0]: must be a number"),
        (None, "formation.points: is required for shape 'points'"),
    ],
)
def test_bad_points_are_refused_in_one_line_naming_the_field(points, message) -> None:
    with pytest.raises(S.ScenarioError) as err:
        _load(points)
    text = str(err.value)
    assert text.startswith(message) and "\n" not in text


def test_points_outside_the_arena_are_refused_naming_the_vertex() -> None:
    s = _scenario("points", n=3, points=((60.0, 0.0), (0.0, 60.0), (0.0, -245.0)))
    with pytest.raises(F.FormationError, match=r"vertex 3 at \(250.0, 5.0\) leaves the arena"):
        F.formation_goals(S.validate(s))


@pytest.mark.parametrize("shape", SHAPES)
def test_every_shape_leaves_the_arena_or_shifts_inside(shape: str) -> None:
    pts = ((-60.0, 30.0), (0.0, 60.0), (0.0, -60.0), (-60.0, 90.0)) if shape == "points" else None
    s = dataclasses.replace(_scenario(shape, points=pts), leader=S.Pose(15.0, 250.0))
    if shape in ("line", "column", "circle"):  # slanted, or shifted it would hit the leader
        s = dataclasses.replace(s, formation=dataclasses.replace(s.formation, rotation_deg=45))
    with pytest.raises(F.FormationError, match="leaves the arena"):
        F.formation_goals(s)
    inside = dataclasses.replace(s, formation=dataclasses.replace(s.formation, fit="shift"))
    goals = F.formation_goals(inside)
    r = s.robot.radius
    assert goals.min() == pytest.approx(r)  # moved just inside, no further
    assert goals.max() <= 500.0 - r
    # the same shape, translated: every distance between two vertices is kept
    unshifted = F.shape_vertices(
        shape,
        4,
        (s.leader.x, s.leader.y),
        spacing=50.0,
        rotation_deg=s.formation.rotation_deg,
        radius=F.auto_radius(4, r),
        points=pts,
    )
    np.testing.assert_allclose(pdist(goals), pdist(unshifted), atol=1e-9)


def test_shape_set_from_the_command_line(capsys) -> None:
    assert cli.main(["run", "--set", "formation.shape=wedge", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["scenario"]["formation"]["shape"] == "wedge"
    s = S.from_dict(doc["scenario"])
    np.testing.assert_allclose(doc["goals"], F.formation_goals(s))
    assert cli.main(["run", "--set", "formation.shape=star"]) == 2
    assert "formation.shape: must be one of polygon, circle" in capsys.readouterr().err


@pytest.mark.parametrize("shape", SHAPES)
def test_five_followers_form_every_shape(shape: str) -> None:
    s = S.default_scenario()
    pts = ((60.0, 0.0), (0.0, 60.0), (-60.0, 0.0), (0.0, -60.0), (45.0, 45.0))
    f = dataclasses.replace(s.formation, shape=shape, points=pts if shape == "points" else None)
    s = S.validate(dataclasses.replace(s, formation=f))
    run = simulate(s)
    assert run.metrics.success, run.metrics.failure
    assert run.metrics.collisions == 0
    final = run.trajectory[-1, 1:, :2]
    goals = F.formation_goals(s)[run.assignment.goal_of]
    assert np.hypot(*(final - goals).T).max() <= s.motion.goal_tolerance


def _brute(cost: np.ndarray, key) -> float:
    n = cost.shape[0]
    return min(key(cost[np.arange(n), list(p)]) for p in itertools.permutations(range(n)))


def test_best_rotation_finds_a_square_turned_by_30_degrees() -> None:
    s = _scenario("polygon", radius=60.0, rotation="best")
    a = np.radians(30.0 + 90.0 * np.arange(4))
    at = np.column_stack((250 + 60 * np.cos(a), 250 + 60 * np.sin(a)))
    rot, goals = F.best_rotation(s, at, "least-power")
    assert rot % 90.0 == pytest.approx(30.0)
    np.testing.assert_allclose(sorted(map(tuple, goals)), sorted(map(tuple, at)), atol=1e-9)


@pytest.mark.parametrize(
    ("method", "key"),
    [
        ("least-power", lambda d: math.fsum(d)),
        ("minimum-time", lambda d: d.max()),
        ("capt", lambda d: math.fsum(d * d)),
    ],
)
@pytest.mark.parametrize("shape", ["wedge", "grid", "polygon"])
def test_best_rotation_is_the_brute_force_best_of_the_72(method, key, shape) -> None:
    rng = np.random.default_rng(7)
    s = _scenario(shape, n=5, rotation="best")
    at = rng.uniform(150, 350, (5, 2))
    rot, goals = F.best_rotation(s, at, method)
    scores = []
    for k in range(72):
        turned = dataclasses.replace(s.formation, rotation_deg=5.0 * k)
        g = F.formation_goals(dataclasses.replace(s, formation=turned))
        scores.append(_brute(np.hypot(*(at[:, None, :] - g[None, :, :]).transpose(2, 0, 1)), key))
    chosen = _brute(np.hypot(*(at[:, None, :] - goals[None, :, :]).transpose(2, 0, 1)), key)
    assert chosen == pytest.approx(min(scores), rel=1e-12)
    assert rot == pytest.approx(5.0 * int(np.argmin(np.round(scores, 9))))


def test_a_run_with_the_best_rotation_costs_no_more_than_the_fixed_one() -> None:
    s = S.default_scenario()
    best = dataclasses.replace(s, formation=dataclasses.replace(s.formation, rotation="best"))
    fixed_run, best_run = simulate(s), simulate(best)
    assert best_run.metrics.success, best_run.metrics.failure
    assert best_run.assignment.sum_cost <= fixed_run.assignment.sum_cost + 1e-9
    (event,) = [e for e in best_run.events if e.kind == "formation"]
    rot = float(event.detail.split()[1])
    turned = dataclasses.replace(s.formation, rotation_deg=rot)
    np.testing.assert_allclose(
        best_run.goals, F.formation_goals(dataclasses.replace(s, formation=turned))
    )
