"""Eqs. 16-21, the paper's disc centre, against hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from polyform_gui.core.beamline import beam_line, beam_lines, line_distance, paper_centre


def test_beam_line_as_printed_with_the_slope_corrected() -> None:
    # Through (0, 0) and (3, 4): y = 4/3 x, so m = 4/3, b = -1, n = 0. The point (5, 0) is
    # 5 sin(atan(4/3)) = 5 * 4/5 = 4 from it. Eq. 16's printed slope dx/dy = 3/4 would
    # give |3/4 * 5| / sqrt(9/16 + 1) = 3: the wrong line.
    m, b, n = beam_line((0.0, 0.0), (3.0, 4.0))
    assert (m, b, n) == pytest.approx((4 / 3, -1.0, 0.0))
    assert line_distance((m, b, n), (5.0, 0.0)) == pytest.approx(4.0)
    assert abs(3 / 4 * 5) / math.sqrt(9 / 16 + 1) == pytest.approx(3.0)
    # Through (1, 2) and (3, 6): y = 2x, n = 0; (0, 5) is |0 - 5| / sqrt(5) away.
    line = beam_line((1.0, 2.0), (3.0, 6.0))
    assert line == pytest.approx((2.0, -1.0, 0.0))
    assert line_distance(line, (0.0, 5.0)) == pytest.approx(math.sqrt(5.0))


def test_general_form_is_the_same_line_and_takes_vertical_beams() -> None:
    a = beam_lines(np.array([1.0, 2.0]), np.array([[3.0, 6.0], [2.0, -7.0]]))
    assert line_distance(a[0], (0.0, 5.0)) == pytest.approx(math.sqrt(5.0))
    m, b, n = beam_line((1.0, 2.0), (2.0, -7.0))
    assert line_distance(a[1], (4.0, 4.0)) == pytest.approx(
        abs(m * 4 + b * 4 + n) / math.hypot(m, 1)
    )
    vertical = beam_lines(np.array([2.0, 0.0]), np.array([2.0, 5.0]))
    assert line_distance(vertical, (5.0, 1.0)) == pytest.approx(3.0)
    with pytest.raises(ValueError, match="no slope"):
        beam_line((2.0, 0.0), (2.0, 5.0))


def _ranges(deg: list[float], centre: float = 50.0, r: float = 10.0) -> np.ndarray:
    a = np.radians(deg)
    return centre * np.cos(a) - np.sqrt(r * r - (centre * np.sin(a)) ** 2)


def test_exact_ranges_give_the_centre_on_the_central_beam() -> None:
    # Disc of radius 10 at (50, 0); beams at 0, +-3, +-6 degrees. By hand: 40 at 0 degrees,
    # 50 cos 3 - sqrt(100 - 2500 sin^2 3) = 40.2799 at +-3, 41.2005 at +-6.
    deg = [-6.0, -3.0, 0.0, 3.0, 6.0]
    r = _ranges(deg)
    assert r[[2, 3, 4]] == pytest.approx([40.0, 40.2799, 41.2005], abs=1e-4)
    assert paper_centre(r, np.radians(deg), 10.0) == pytest.approx((50.0, 0.0))


def test_one_short_reading_does_not_move_the_centre() -> None:
    # The +3 degree beam reads 0.5 short (39.78 < 40): the shortest beam alone would put
    # the centre at 49.78 (cos 3, sin 3), 2.6 units off. Beam 0's centre (50, 0) explains
    # every other range exactly (sum of squares 0.25); beam +3's centre does not.
    deg = [-6.0, -3.0, 0.0, 3.0, 6.0]
    r = _ranges(deg)
    r[3] -= 0.5
    shortest = 49.7799 * np.array([math.cos(math.radians(3)), math.sin(math.radians(3))])
    assert math.hypot(*(shortest - (50.0, 0.0))) == pytest.approx(2.6, abs=0.05)
    assert paper_centre(r, np.radians(deg), 10.0) == pytest.approx((50.0, 0.0))


def test_one_or_two_hits_keep_the_shortest_beam() -> None:
    c = paper_centre(np.array([50.0, 51.0]), np.radians([0.0, 1.0]), 10.0)
    assert c == pytest.approx((60.0, 0.0))
