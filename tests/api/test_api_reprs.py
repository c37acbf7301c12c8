"""Runs, metrics and scenarios show themselves in one short line and as notebook HTML."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import replace

import numpy as np
import pytest

from polyform_gui import api
from polyform_gui.core.display import short

SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def run() -> api.Run:
    return api.simulate(api.sample("occlusion"))


@pytest.fixture(scope="module")
def failed() -> api.Run:
    # Two seconds are too short for anyone to arrive: a failure with a long reason.
    s = api.make_scenario(**_poses(api.sample("occlusion")), **{"motion.time_limit": 2})
    return api.simulate(s)


def _poses(s: api.Scenario) -> dict:
    return {"leader": s.leader, "followers": s.followers, "base": s}


def test_a_run_prints_in_one_short_line(run) -> None:
    text = repr(run)
    assert len(text) < 300 and "\n" not in text
    assert text.startswith("<Run least-power/heap: 5 followers, success in ")
    shown = float(re.search(r"success in ([0-9.]+) s", text).group(1))
    # 4 significant digits of the completion time
    assert shown == pytest.approx(run.metrics.completion_time, rel=5e-4)
    assert len(re.sub(r"[^0-9]", "", f"{shown}").lstrip("0")) <= 4


def test_a_failed_run_says_why_and_stays_short(failed) -> None:
    m = failed.metrics
    assert not m.success and len(m.failure) > 40
    text = repr(failed)
    assert len(text) < 300 and "failed after 2 s: time limit" in text and "..." in text
    assert m.failure[:30] in text


def test_floats_are_shown_rounded() -> None:
    assert 97 * 0.05 == 4.8500000000000005  # what summed ticks give
    assert short(97 * 0.05) == "4.85"
    assert short(96.428571) == "96.43" and short(0.000123456) == "0.0001235"
    assert short(123456.7) == "123457" and short(math.nan) == "nan" and short(3) == "3"
    assert short(True) == "True"


def test_metrics_repr_rounds_and_cuts(run) -> None:
    m = replace(run.metrics, completion_time=97 * 0.05, efficiency=200 / 3)
    text = repr(m)
    assert "completion_time=4.85," in text and "efficiency=66.67," in text
    assert "4.8500000000000005" not in text and len(text) < 300
    html = m._repr_html_()
    # every metric has a row
    assert html.count("<tr>") == len(m.__dataclass_fields__)


def test_scenario_repr_is_one_line() -> None:
    s = api.random_scenario(40, spread=300, seed=2)
    text = repr(s)
    assert text.startswith("<Scenario 'random 40 followers, spread 300': 40 followers")
    assert len(text) < 300 and "seed" in text
    assert "<svg" in s._repr_html_()


def test_the_html_picture_shows_where_the_run_ended(run) -> None:
    html = run._repr_html_()
    assert "<table" in html and "<svg" in html and len(html) < 100_000
    svg = ET.fromstring(re.search(r"<svg.*</svg>", html, re.S).group(0))
    circles = svg.findall(f".//{SVG}circle")
    filled = [c for c in circles if c.get("fill") != "none"]
    rings = [c for c in circles if c.get("fill") == "none"]
    assert len(filled) == 6 and len(rings) == 5  # leader + 5 followers, 5 vertices
    centres = np.array([[float(c.get("cx")), float(c.get("cy"))] for c in filled])
    np.testing.assert_allclose(centres, run.trajectory[-1, :, :2], atol=0.06)
    goals = np.array([[float(c.get("cx")), float(c.get("cy"))] for c in rings])
    np.testing.assert_allclose(goals, run.goals, atol=0.06)
    # the leader is drawn dark, the followers in the app's colours
    from polyform_gui.colours import FOLLOWERS, LEADER

    assert [c.get("fill") for c in filled] == [LEADER, *FOLLOWERS[:5]]
    # one path per robot
    assert len(svg.findall(f".//{SVG}polyline")) == 6


def test_the_picture_colours_are_the_apps() -> None:
    from polyform_gui import colours
    from polyform_gui.ui.arena import palette

    assert colours.LEADER == palette.LEADER
    assert colours.FOLLOWERS == palette.FOLLOWERS
    assert colours.GOAL == palette.GOAL
