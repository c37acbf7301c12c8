"""Formation goals: regular polygon vertices by hand, spacing and arena checks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from polyform_gui.core import formation as F
from polyform_gui.core import scenario as S


def test_square_by_hand() -> None:
    v = F.regular_polygon(4, (100.0, 200.0), 10.0, 0.0)
    np.testing.assert_allclose(v, [[110, 200], [100, 210], [90, 200], [100, 190]], atol=1e-12)


def test_rotation_and_equal_sides() -> None:
    n, rad = 7, 80.0
    v = F.regular_polygon(n, (0.0, 0.0), rad, 30.0)
    assert math.degrees(math.atan2(v[0, 1], v[0, 0])) == pytest.approx(30.0)
    sides = np.hypot(*(v - np.roll(v, -1, axis=0)).T)
    np.testing.assert_allclose(sides, 2 * rad * math.sin(math.pi / n))
    np.testing.assert_allclose(np.hypot(*v.T), rad)


def test_default_goals_centred_on_leader() -> None:
    s = S.default_scenario()
    g = F.formation_goals(s)
    assert g.shape == (5, 2)
    np.testing.assert_allclose(g.mean(axis=0), [s.leader.x, s.leader.y], atol=1e-9)


def test_given_centre() -> None:
    s = S.default_scenario()
    s = dataclasses.replace(s, formation=S.FormationSpec(radius=70.0, centre=(200.0, 220.0)))
    np.testing.assert_allclose(F.formation_goals(s)[0], [270.0, 220.0])


def test_auto_radius_keeps_spacing() -> None:
    for n in range(2, 40):
        rad = F.auto_radius(n, 10.0)
        assert 2 * rad * math.sin(math.pi / n) >= 40.0 - 1e-9


def test_too_tight() -> None:
    s = dataclasses.replace(S.default_scenario(), formation=S.FormationSpec(radius=25.0))
    with pytest.raises(F.FormationError, match="radius: 25"):
        F.formation_goals(s)


def test_leaves_arena() -> None:
    s = S.default_scenario()
    s = dataclasses.replace(s, formation=S.FormationSpec(radius=245.0))
    with pytest.raises(F.FormationError, match="leaves the arena"):
        F.formation_goals(s)


def _ringed(rotation: str) -> S.Scenario:
    """Five followers whose default polygon (radius 60 round the leader) is ringed by eight
    discs of radius 25 at 60 from the leader: each covers +-24.6 degrees of the circle
    (asin(25/60)), eight of them all of it, so no rotation keeps every vertex clear."""
    from polyform_gui.core.obstacles import CircleObstacle

    base = S.default_scenario()
    cx, cy = 250.0, 250.0
    ring = tuple(
        CircleObstacle(
            cx + 60.0 * math.cos(math.radians(45 * k)),
            cy + 60.0 * math.sin(math.radians(45 * k)),
            25.0,
        )
        for k in range(8)
    )
    followers = tuple(
        S.Pose(
            cx + 150.0 * math.cos(math.radians(72 * k)),
            cy + 150.0 * math.sin(math.radians(72 * k)),
            0.0,
        )
        for k in range(5)
    )
    return dataclasses.replace(
        base,
        leader=S.Pose(cx, cy, 0.0),
        followers=followers,
        obstacles=ring,
        formation=dataclasses.replace(base.formation, rotation=rotation),
    )


def test_a_vertex_on_an_obstacle_suggests_the_best_rotation_only_when_it_is_not_set() -> None:
    with pytest.raises(F.FormationError, match='set formation.rotation = "best"'):
        F.formation_goals(_ringed("fixed"))
    with pytest.raises(F.FormationError) as err:
        F.formation_goals(_ringed("best"))
    assert "rotation" not in str(err.value).split("):")[-1]  # the fix offered is another
    assert "move the centre or shrink" in str(err.value)


def test_no_rotation_that_fits_says_how_many_were_tried() -> None:
    scenario = _ringed("best")
    xy = np.array([[p.x, p.y] for p in scenario.followers])
    with pytest.raises(F.FormationError) as err:
        F.best_rotation(scenario, xy, "least-power")
    text = str(err.value)
    assert f"none of the {F.ROTATION_STEPS} rotations" in text
    assert 'set formation.rotation = "best"' not in text
    assert "obstacles[" in text


def test_best_rotation_is_refused_only_when_no_rotation_can_be_taken() -> None:
    from polyform_gui.core.obstacles import CircleObstacle

    ringed = _ringed("best")
    one = dataclasses.replace(ringed, obstacles=(CircleObstacle(310.0, 250.0, 10.0),))
    with pytest.raises(F.FormationError):
        F.formation_goals(
            dataclasses.replace(one, formation=dataclasses.replace(one.formation, rotation="fixed"))
        )
    goals = F.fitting_goals(one)

    # By hand: the disc is at angle 0, 60 from the leader, where vertex 1 of the polygon
    # of radius 60 sits at rotation 0. A vertex at angle a is 2 * 60 * sin(|a| / 2) from
    # the disc's centre and needs 10 + 10 + 2 (its radius, the robot's, the margin): the
    # first rotation of 5, 10, ... degrees where all five vertices are that far.
    def clear(rot: float) -> bool:
        return all(
            2 * 60 * math.sin(abs(math.remainder(math.radians(rot + 72 * k), 2 * math.pi)) / 2)
            >= 22.0
            for k in range(5)
        )

    rot = next(5.0 * k for k in range(72) if clear(5.0 * k))
    assert rot == 25.0
    angles = [math.radians(rot + 72 * k) for k in range(5)]
    expected = [(250 + 60 * math.cos(a), 250 + 60 * math.sin(a)) for a in angles]
    np.testing.assert_allclose(goals, expected, atol=1e-9)
    assert min(math.dist(g, (310.0, 250.0)) for g in goals) > 10.0 + 10.0 + 2.0
    with pytest.raises(F.FormationError, match="none of the 72 rotations"):
        F.fitting_goals(ringed)
