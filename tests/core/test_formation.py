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
