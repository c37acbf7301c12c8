"""The summary figure: its panels follow the CSV, and the success axis shows the spread."""

from __future__ import annotations

import math

import pyqtgraph as pg
import pytest

from polyform_gui.core.results import METRIC_COLUMNS
from polyform_gui.ui.figures import PANELS, build_figure, success_range


@pytest.mark.parametrize(
    ("rates", "bottom"),
    [
        ([99.5, 98.7, 100.0], 95.0),
        ([96.0, 100.0], 95.0),
        ([95.0], 90.0),
        ([62.0], 60.0),
        ([0.5], 0.0),
        ([], 0.0),
        ([float("nan"), 97.0], 95.0),
    ],
)
def test_success_range_starts_a_multiple_of_five_below_the_lowest(rates, bottom) -> None:
    lo, hi = success_range(rates)
    assert lo == bottom and lo % 5 == 0
    assert hi > 100.0  # the 100 % points are not drawn on the frame
    assert all(lo < r < hi for r in rates if math.isfinite(r))


def _csv(rows: list[tuple[int, str, bool, float]]) -> str:
    head = ",".join(("robots", "method", "trial", "seed", *METRIC_COLUMNS))
    lines = []
    for t, (n, m, ok, ct) in enumerate(rows):
        cells = dict.fromkeys(METRIC_COLUMNS, "")
        cells.update(success="true" if ok else "false", efficiency="50.0")
        cells["completion_time"] = str(ct) if ok else ""
        lines.append(",".join([str(n), m, str(t), str(t), *cells.values()]))
    return "\n".join([head, *lines]) + "\n"


def test_the_success_panel_is_zoomed_to_the_rates(qtbot) -> None:
    # 20 trials per (robots, method): 19, 20, 18 and 20 successes -> 95, 100, 90, 100 %.
    rows = []
    for n, m, fails in (
        (3, "least-power", 1),
        (3, "greedy", 0),
        (4, "least-power", 2),
        (4, "greedy", 0),
    ):
        rows += [(n, m, k >= fails, 5.0 + k % 3) for k in range(20)]
    win = build_figure(_csv(rows), "t")
    qtbot.addWidget(win)
    plots = [item for item in win.ci.items if isinstance(item, pg.PlotItem)]
    assert len(plots) == len(PANELS)  # one swept variable, one row of panels
    success = plots[0]
    ys = sorted(float(y) for curve in success.listDataItems() for y in curve.getData()[1])
    assert ys == [90.0, 95.0, 100.0, 100.0]
    # Each rate has its Wilson 95 % interval as a bar, and the axis holds the bars: the
    # lowest end is 18 of 20's, worked out here from the formula.
    z, n, p = 1.959963984540054, 20, 0.9
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    low = 100.0 * (centre - half)  # 69.9 %
    bars = [item for item in success.items if isinstance(item, pg.ErrorBarItem)]
    assert len(bars) == 2  # one a method
    bottoms = sorted(
        float(y - b) for bar in bars for y, b in zip(bar.opts["y"], bar.opts["bottom"])
    )
    assert bottoms[0] == pytest.approx(low, abs=1e-6)
    (x0, x1), (y0, y1) = success.getViewBox().viewRange()
    assert y0 == 5.0 * math.floor((low - 1.0) / 5.0) == 65.0 and y1 > 100.0


def test_figure_and_window_intervals_are_wilson_and_student_t() -> None:
    from scipy import stats as st

    from polyform_gui.ui.figures import parse_rows, summary

    # Two successful trials, 5.0 s and 7.6 s: t(0.975, 1) * s / sqrt(2) = 12.706 * 1.3,
    # clipped at 0 below (a 1.96 s / sqrt(n) bar said 6.30 +- 2.55).
    text = _csv([(3, "least-power", True, 5.0), (3, "least-power", True, 7.6)])
    (_, rows) = parse_rows(text)
    s = summary(rows, "robots")["least-power"][3.0]
    assert s["completion_mean"] == pytest.approx(6.3)
    assert s["completion_high"] == pytest.approx(6.3 + st.t.ppf(0.975, 1) * 1.3)
    assert s["completion_low"] == 0.0
    ci = st.binomtest(2, 2).proportion_ci(method="wilson")
    assert (s["success_low"], s["success_high"]) == pytest.approx((100 * ci.low, 100 * ci.high))


def test_methods_at_the_same_value_sit_side_by_side_and_bars_stay_above_zero(qtbot) -> None:
    # Both methods succeed every time (100 %); greedy's times are skewed so that
    # mean - 1.96 sd / sqrt(n) would be below 0 for a normal-theory bar.
    rows = []
    for n in (3, 4):
        rows += [(n, "least-power", True, 5.0 + k % 3) for k in range(6)]
        rows += [(n, "greedy", True, 0.1 if k else 30.0) for k in range(6)]
    win = build_figure(_csv(rows), "t")
    qtbot.addWidget(win)
    plots = [item for item in win.ci.items if isinstance(item, pg.PlotItem)]
    success, completion = plots[0], plots[1]
    xs = {
        curve.name(): tuple(float(v) for v in curve.getData()[0])
        for curve in success.listDataItems()
    }
    assert set(xs) == {"least-power", "greedy"}
    assert all(a != b for a, b in zip(xs["least-power"], xs["greedy"]))  # dodged
    # Both lines are at 100 and inside the axis, not on its edge.
    y0, y1 = success.getViewBox().viewRange()[1]
    assert y1 - 100.0 >= 1.0
    bars = [item for item in completion.items if isinstance(item, pg.ErrorBarItem)]
    assert bars
    for bar in bars:
        y = bar.opts["y"]
        bottom = bar.opts["bottom"]
        assert (y - bottom >= -1e-12).all()
    # And the two methods have different marker shapes as well as colours.
    symbols = {curve.opts["symbol"] for curve in success.listDataItems()}
    assert len(symbols) == 2
