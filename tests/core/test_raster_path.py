"""``motion.path = "raster"``: the followers steer through the DDA raster (eqs. 26-36)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from polyform_gui.core import guidance
from polyform_gui.core.planning import visible_tangent_path
from polyform_gui.core.routing import Route
from polyform_gui.core.scenario import (
    MotionSpec,
    Pose,
    ScenarioError,
    default_scenario,
    validate,
)
from polyform_gui.core.simulation import simulate


def test_the_polyline_is_the_raster_worked_by_hand():
    # start at the origin facing (5, 2): no arc, the line alone. Eqs. 26-31 in the
    # larger coordinate: J = 5 steps of (1, 0.4): y = 0, .4, .8, 1.2, 1.6, 2, rounded
    # to whole units (c = 1): 0, 0, 1, 1, 2, 2
    route = Route((visible_tangent_path((0.0, 0.0, math.atan2(2.0, 5.0)), (5.0, 2.0), 15.0),))
    got = guidance.polyline(route, raster=True)
    assert got.tolist() == [[0, 0], [1, 0], [2, 1], [3, 1], [4, 2], [5, 2]]
    smooth = guidance.polyline(route)
    # the sampled line instead: every point on y = 0.4 x
    assert np.allclose(smooth[:, 1], 0.4 * smooth[:, 0])


def _corners(p: np.ndarray, span: int) -> list[int]:
    lines = guidance.make_polylines([p], 1, span)
    c = lines.corner[0, : len(p)]
    return sorted({int(v) for v in c})


def test_a_staircase_has_no_corner_and_an_l_has_one():
    # the raster of the line from (0, 0) to (40, 20): 41 points, steps of (1, 0) and
    # (1, 1) alternating (45 degree turns at every point)
    stairs = np.column_stack((np.arange(41.0), np.round(np.arange(41.0) / 2.0 + 1e-9)))
    assert _corners(stairs, 1) != [40]  # point to point, every step looks like a corner
    assert _corners(stairs, guidance.RASTER_SPAN) == [40]  # the end only
    # 30 units east, then 30 north: the one corner at index 30
    ell = np.vstack(
        (np.column_stack((np.arange(31.0), np.zeros(31))), [[30.0, y] for y in range(1, 31)])
    )
    assert _corners(ell, guidance.RASTER_SPAN) == [30, 60]
    assert _corners(ell, 1) == [30, 60]


def test_path_is_checked_by_name():
    s = replace(default_scenario(), motion=MotionSpec(path="pixels"))
    with pytest.raises(ScenarioError, match="motion.path.*pixels"):
        validate(s)


def test_a_run_on_the_raster_drives_through_its_points():
    """One follower sent 120 units along a slope of 1/3: on the raster its true track
    keeps within the raster's rounding (half a unit each way) of the line, and it
    differs from the continuous run's."""
    base = default_scenario()
    s = replace(
        base,
        leader=Pose(60.0, 400.0, 0.0),
        followers=(Pose(100.0, 100.0, math.atan2(1.0, 3.0)),),
        formation=replace(base.formation, shape="points", points=((0.0, 0.0),)),
    )
    s = replace(s, formation=replace(s.formation, centre=(220.0, 140.0)))
    runs = {}
    for path in ("continuous", "raster"):
        run = simulate(replace(s, motion=replace(s.motion, path=path)), "least-power")
        assert run.metrics.success, run.metrics.failure
        runs[path] = run.trajectory[:, 1, :2]
    assert not np.array_equal(runs["continuous"], runs["raster"])
    for xy in runs.values():
        # distance to the line through (100, 100) with direction (3, 1)
        d = np.abs((xy[:, 0] - 100.0) * 1.0 - (xy[:, 1] - 100.0) * 3.0) / math.sqrt(10.0)
        assert d.max() < 2.0
