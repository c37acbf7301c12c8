"""Metrics, comparison and the A/B matrices panels show the runs' numbers."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from PySide6.QtCore import Qt

from polyform_gui.core.scenario import METHODS, default_scenario
from polyform_gui.core.simulation import simulate
from polyform_gui.ui.panels.matrices import MatricesPanel
from polyform_gui.ui.panels.metrics import COMPARISON_ROWS, MetricsPanel, fmt


@pytest.fixture(scope="module")
def runs():
    s = default_scenario()
    return {m: simulate(s, m, np.random.default_rng(0)) for m in METHODS}


@pytest.fixture
def panel(qtbot):
    p = MetricsPanel()
    qtbot.addWidget(p)
    p.resize(500, 600)
    p.show()
    return p


def test_fmt():
    assert fmt(math.nan) == "—"
    assert fmt(None) == "—"
    assert fmt(3) == "3"
    assert fmt(True) == "yes"
    assert fmt(1.23456, 2, " s") == "1.23 s"
    assert fmt(math.inf) == "∞"


def test_run_summary(panel, runs):
    run = runs["least-power"]
    m = run.metrics
    panel.set_run(run)
    assert panel.summary_text("outcome") == ("success" if m.success else f"failed: {m.failure}")
    assert panel.summary_text("completion time") == f"{m.completion_time:.2f} s"
    assert panel.summary_text("efficiency") == f"{m.efficiency:.1f} %"
    assert panel.summary_text("total path") == f"{m.total_path_length:.1f} cm"
    assert panel.summary_text("waits") == str(m.waits)
    assert panel.summary_text("collisions") == str(m.collisions)
    assert panel.summary_text("localised") == f"{m.localised} / {len(run.followers)}"
    assert panel.summary_text("min separation") == f"{m.min_separation:.2f} cm"
    assert panel.summary_text("localisation error max") == f"{m.localisation_error_max:.2f} cm"
    assert panel.summary_text("heading error mean") == f"{m.heading_error_mean:.2f}°"
    assert panel.summary_text("sum cost (eq. 24)") == f"{m.sum_cost:.2f} cm"
    assert panel.summary_text("max cost (eq. 37)") == f"{m.max_cost:.2f} cm"
    assert panel.summary_text("obstacle contacts") == "0"
    touched = dataclasses.replace(run, metrics=dataclasses.replace(m, obstacle_contacts=3))
    panel.set_run(touched)
    assert panel.summary_text("obstacle contacts") == "3"
    panel.set_run(None)
    assert panel.summary_text("completion time") == "—"
    assert panel.followers.rowCount() == 0
    with pytest.raises(KeyError):
        panel.summary_text("nonsense")


def test_failure_reason_shown(panel, runs):
    run = runs["least-power"]
    failed = dataclasses.replace(
        run, metrics=dataclasses.replace(run.metrics, success=False, failure="F2 was not localised")
    )
    panel.set_run(failed)
    assert panel.summary_text("outcome") == "failed: F2 was not localised"


def test_follower_table(panel, runs):
    run = runs["minimum-time"]
    panel.set_run(run)
    t = panel.followers
    assert t.rowCount() == len(run.followers)
    for row, f in enumerate(run.followers):
        assert t.item(row, 0).text() == f"F{f.robot}"
        assert t.item(row, 1).text() == f"G{f.goal_index + 1}"  # as the arena names goals
        assert t.item(row, 2).text() == f"{f.path_length:.1f} cm"
        assert t.item(row, 3).text() == fmt(f.arrival_time, 2, " s")
        assert t.item(row, 4).text() == str(f.waits)
        err = math.hypot(f.estimated_pose[0] - f.true_pose[0], f.estimated_pose[1] - f.true_pose[1])
        assert t.item(row, 5).text() == f"{err:.2f} cm"


def test_follower_headers_are_not_truncated(panel, runs):
    panel.set_run(runs["least-power"])
    panel.tabs.setCurrentIndex(1)
    panel.resize(420, 400)
    panel.grab()
    header = panel.followers.horizontalHeader()
    fm = header.fontMetrics()
    for col in range(panel.followers.columnCount()):
        text = panel.followers.horizontalHeaderItem(col).text()
        assert header.sectionSize(col) >= fm.horizontalAdvance(text) + 4, text


def test_compare_chart_labels_do_not_touch_and_use_method_colours(panel, runs):
    from PySide6 import QtGui

    from polyform_gui.ui.arena import palette

    panel.set_comparison(runs)
    panel.tabs.setCurrentIndex(2)
    panel.resize(360, 600)
    panel.grab()
    axis = panel.time_plot.getAxis("bottom")
    ticks = axis._tickLevels[0]
    fm = QtGui.QFontMetrics(axis.style["tickFont"] or axis.font())
    view = panel.time_plot.getViewBox()
    px_per_bar = view.width() / (view.viewRange()[0][1] - view.viewRange()[0][0])
    for _, text in ticks:
        widest = max(fm.horizontalAdvance(line) for line in text.split("\n"))
        assert widest < px_per_bar - 4, (text, widest, px_per_bar)
    bars = panel._bars[0]
    got = [b.color().name() for b in bars.opts["brushes"]]
    want = [palette.method_hex(m) if r.metrics.success else "#d9d9d9" for m, r in runs.items()]
    assert got == want
    robots = {palette.robot_hex(i) for i in range(0, 25)}
    assert not robots & set(palette.METHODS.values())


def test_comparison_table_and_bars(panel, runs):
    panel.set_comparison(runs)
    t = panel.comparison
    assert t.columnCount() == len(runs)
    heads = [t.horizontalHeaderItem(c).text().replace("\n", "-") for c in range(t.columnCount())]
    assert heads == list(runs)
    assert t.rowCount() == len(COMPARISON_ROWS)
    for name, run in runs.items():
        m = run.metrics
        assert panel.comparison_text(name, "completion time (s)") == f"{m.completion_time:.2f}"
        assert panel.comparison_text(name, "efficiency (%)") == f"{m.efficiency:.1f}"
        assert panel.comparison_text(name, "total path (cm)") == f"{m.total_path_length:.1f}"
        assert panel.comparison_text(name, "waits") == str(m.waits)
        assert panel.comparison_text(name, "collisions") == str(m.collisions)
        assert panel.comparison_text(name, "success") == ("yes" if m.success else "no")
    heights = panel.bar_heights()
    assert heights[0] == pytest.approx([r.metrics.completion_time for r in runs.values()])
    assert heights[1] == pytest.approx([r.metrics.total_path_length for r in runs.values()])
    assert not panel.compare_hint.isVisible() or panel.tabs.currentIndex() != 2
    panel.tabs.setCurrentIndex(2)
    panel.grab()
    panel.set_comparison(None)
    assert panel.comparison.columnCount() == 0
    assert panel.bar_heights() == []
    # a smaller comparison after a bigger one leaves no stale bars or columns
    panel.set_comparison(dict(list(runs.items())[:2]))
    assert panel.comparison.columnCount() == 2
    assert [len(h) for h in panel.bar_heights()] == [2, 2]
    assert len(panel.time_plot.items) == 1


def test_matrices_panel(qtbot, runs):
    run = runs["least-power"]
    p = MatricesPanel()
    qtbot.addWidget(p)
    p.set_run(run)
    n = run.localization.A.shape[0]
    for model, expected in (
        (p.a_model, run.localization.A),
        (p.b_model, np.degrees(run.localization.B)),
    ):
        assert model.rowCount() == n and model.columnCount() == n
        heads = [model.headerData(i, Qt.Orientation.Horizontal) for i in range(n)]
        assert heads == ["L"] + [f"F{i}" for i in range(1, n)]
        assert model.headerData(0, Qt.Orientation.Vertical) == "L"
        for i in range(n):
            for j in range(n):
                text = model.data(model.index(i, j))
                v = expected[i, j]
                assert text == ("—" if math.isnan(v) else f"{v:.1f}")
    p.set_run(None)
    assert p.a_model.rowCount() == 0
    p.grab()


def test_matrices_show_dash_for_unseen(qtbot, runs):
    run = runs["least-power"]
    A = run.localization.A.copy()
    A[1, 2] = np.nan
    loc = dataclasses.replace(run.localization, A=A)
    p = MatricesPanel()
    qtbot.addWidget(p)
    p.set_run(dataclasses.replace(run, localization=loc))
    assert p.a_model.data(p.a_model.index(1, 2)) == "—"
