"""The Heap permutation explorer: Heap order, sums/maxima, running bests, big n, limits."""

from __future__ import annotations

import math
import time
from types import SimpleNamespace

import numpy as np
import pytest
from PySide6 import QtGui
from PySide6.QtCore import Qt

from polyform_gui.core.assignment import HEAP_LIMIT, assign, heap_trace
from polyform_gui.core.scenario import default_scenario
from polyform_gui.core.simulation import simulate
from polyform_gui.ui.panels.permutations import (
    HeapCandidatesModel,
    PermutationPanel,
    perm_compact,
    perm_long,
)

M = HeapCandidatesModel


def heap_order(n: int) -> list[tuple[int, ...]]:
    """Heap's algorithm, the recursive textbook form (independent of the core's)."""
    a = list(range(n))
    out: list[tuple[int, ...]] = []

    def generate(k: int) -> None:
        if k <= 1:
            out.append(tuple(a))
            return
        generate(k - 1)
        for i in range(k - 1):
            if k % 2 == 0:
                a[i], a[k - 1] = a[k - 1], a[i]
            else:
                a[0], a[k - 1] = a[k - 1], a[0]
            generate(k - 1)

    generate(n)
    return out


def brute(cost: np.ndarray) -> tuple[list[tuple[int, ...]], np.ndarray, np.ndarray]:
    """Every Heap candidate with its sum and maximum, by plain Python."""
    n = cost.shape[0]
    perms = heap_order(n)
    sums = np.array([math.fsum(cost[i, p[i]] for i in range(n)) for p in perms])
    maxs = np.array([max(cost[i, p[i]] for i in range(n)) for p in perms])
    return perms, sums, maxs


def fake_run(cost: np.ndarray, objective: str = "sum", *, trace: bool = True):
    """The Run attributes the explorer reads, built around ``cost``."""
    n = cost.shape[0]
    method = "heap" if n <= HEAP_LIMIT else "exact"
    return SimpleNamespace(
        cost=cost,
        assignment=assign(cost, objective, method),
        trace=heap_trace(cost) if trace and n <= 10 else None,
    )


def random_cost(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(10.0, 300.0, size=(n, n)).round(1)


@pytest.fixture
def panel(qtbot):
    p = PermutationPanel()
    qtbot.addWidget(p)
    p.resize(600, 700)
    p.show()
    return p


def _cell(model: HeapCandidatesModel, row: int, col: int) -> str:
    return model.data(model.index(row, col))


def test_independent_heap_is_heap():
    # the textbook recursion: each next permutation is one swap away, all distinct
    perms = heap_order(5)
    assert len(set(perms)) == 120
    for a, b in zip(perms, perms[1:]):
        assert sum(x != y for x, y in zip(a, b)) == 2


def test_model_rows_are_heap_order_with_sums_and_maxima():
    cost = random_cost(5)
    perms, sums, maxs = brute(cost)
    model = HeapCandidatesModel()
    run = fake_run(cost)
    model.set_candidates(cost, run.trace)
    assert model.rowCount() == 120
    assert model.columnCount() == 6
    for r in range(120):
        perm, s, m = model.candidate(r)
        assert perm == perms[r]
        assert s == pytest.approx(sums[r], rel=1e-12)
        assert m == maxs[r]
        assert _cell(model, r, M.COL_INDEX) == str(r)
        assert _cell(model, r, M.COL_PERM) == perm_compact(perms[r])
        assert _cell(model, r, M.COL_SUM) == f"{sums[r]:.2f}"
        assert _cell(model, r, M.COL_MAX) == f"{maxs[r]:.2f}"


def test_best_so_far_columns_are_prefix_minima():
    cost = random_cost(6, seed=3)
    _, sums, maxs = brute(cost)
    best_sum = np.minimum.accumulate(sums)
    best_max = np.minimum.accumulate(maxs)
    model = HeapCandidatesModel()
    model.set_candidates(cost, heap_trace(cost))
    for r in range(720):
        bs, bm = model.best_so_far(r)
        assert bs == pytest.approx(best_sum[r], rel=1e-12)
        assert bm == best_max[r]
        assert _cell(model, r, M.COL_BEST_SUM) == f"{best_sum[r]:.2f}"
        assert _cell(model, r, M.COL_BEST_MAX) == f"{best_max[r]:.2f}"


def test_without_trace_rows_are_computed_and_bests_blank():
    cost = random_cost(5, seed=1)
    perms, sums, maxs = brute(cost)
    model = HeapCandidatesModel()
    model.set_candidates(cost, None)
    assert model.rowCount() == 120
    for r in (0, 1, 57, 119):
        perm, s, m = model.candidate(r)
        assert perm == perms[r]
        assert s == pytest.approx(sums[r])
        assert m == maxs[r]
        assert _cell(model, r, M.COL_BEST_SUM) == "—"


def test_tooltip_names_followers_and_vertices():
    cost = random_cost(3)
    model = HeapCandidatesModel()
    model.set_candidates(cost, heap_trace(cost))
    tip = model.data(model.index(1, M.COL_PERM), Qt.ItemDataRole.ToolTipRole)
    assert tip.startswith(perm_long(heap_order(3)[1]))
    # the goals as the arena labels them (G1, G2, ...), so the two can be matched
    assert perm_long((2, 0, 1)) == "F1→G3  F2→G1  F3→G2"
    assert perm_compact((2, 0, 1)) == "[3 1 2]"


def test_stepping_emits_candidates_in_heap_order(panel, qtbot):
    cost = random_cost(4, seed=2)
    perms, sums, maxs = brute(cost)
    panel.set_run(fake_run(cost))
    got: list[object] = []
    panel.candidateChanged.connect(got.append)
    assert panel.current() is None
    for k in range(24):
        panel.next_button.click()
        assert panel.current() == k
        perm, s, m = panel.current_candidate()
        assert perm == perms[k]
        assert s == pytest.approx(sums[k])
        assert m == maxs[k]
        sel = panel.table.selectionModel().selectedRows()
        assert [i.row() for i in sel] == [k]
    assert got == perms
    assert not panel.next_button.isEnabled()
    panel.prev_button.click()
    assert panel.current() == 22
    assert got[-1] == perms[22]
    panel.first_button.click()
    assert panel.current() == 0


def test_clicking_a_row_makes_it_current(panel, qtbot):
    cost = random_cost(4, seed=2)
    panel.set_run(fake_run(cost))
    with qtbot.waitSignal(panel.candidateChanged) as blocker:
        panel.table.selectRow(7)
    assert panel.current() == 7
    assert blocker.args == [heap_order(4)[7]]


def test_n8_model_is_lazy_and_fast(panel):
    cost = random_cost(8, seed=5)
    perms, sums, maxs = brute(cost)
    run = fake_run(cost)
    t0 = time.perf_counter()
    panel.set_run(run)
    assert time.perf_counter() - t0 < 1.0
    model = panel.model
    assert model.rowCount() == 40320
    t0 = time.perf_counter()
    for r in range(40320 - 200, 40320):
        for c in range(6):
            _cell(model, r, c)
    assert time.perf_counter() - t0 < 0.5
    for r in (0, 1, 20000, 40318, 40319):
        perm, s, m = model.candidate(r)
        assert perm == perms[r]
        assert s == pytest.approx(sums[r])
        assert m == maxs[r]
    bs, bm = model.best_so_far(40319)
    assert bs == pytest.approx(sums.min())
    assert bm == maxs.min()


def test_jump_and_last(panel):
    cost = random_cost(8, seed=5)
    perms, _, _ = brute(cost)
    panel.set_run(fake_run(cost))
    panel.jump_spin.setValue(31415)
    assert panel.current() == 31415
    assert panel.current_candidate()[0] == perms[31415]
    assert panel.cursor.value() == 31415
    panel.last_button.click()
    assert panel.current() == 40319
    assert panel.jump_spin.value() == 40319
    assert panel.current_candidate()[0] == perms[-1]
    rect = panel.table.visualRect(panel.model.index(40319, 0))
    assert panel.table.viewport().rect().intersects(rect)  # scrolled to
    panel.set_current(10**9)
    assert panel.current() == 40319
    panel.set_current(None)
    assert panel.current() is None


@pytest.mark.parametrize("objective", ["sum", "max"])
def test_chosen_candidate_and_answer(panel, objective):
    cost = random_cost(6, seed=7)
    run = fake_run(cost, objective)
    panel.set_run(run)
    chosen = panel.model.chosen
    assert chosen is not None
    assert panel.model.candidate(chosen)[0] == tuple(run.assignment.goal_of)
    text = panel.answer_label.text()
    assert f"{run.assignment.sum_cost:.2f}" in text
    assert f"{run.assignment.max_cost:.2f}" in text
    assert f"#{chosen}" in text
    pos = panel.chosen_marker.data
    assert len(pos) == 2 and pos["x"][0] == chosen


def test_plot_curves_and_best_steps(panel):
    cost = random_cost(5, seed=9)
    _, sums, maxs = brute(cost)
    panel.set_run(fake_run(cost))
    x, y = panel.sum_curve.getData()
    np.testing.assert_allclose(y, sums)
    bx, by = panel.best_sum_curve.getData()
    assert np.all(np.diff(by) <= 0)  # monotone
    assert by[-1] == pytest.approx(sums.min())
    assert bx[-1] == 119
    _, my = panel.best_max_curve.getData()
    assert my[-1] == maxs.min()


def test_plot_decimates_many_candidates(panel):
    cost = random_cost(8, seed=5)
    _, sums, _ = brute(cost)
    panel.set_run(fake_run(cost))
    x, y = panel.sum_curve.getData()
    assert len(x) < 1000  # bin means, not a solid band of 40,320 zig-zags
    lo, hi, band = panel._bands[0]
    assert band.isVisible()
    assert lo.getData()[1].min() == pytest.approx(sums.min())
    assert hi.getData()[1].max() == pytest.approx(sums.max())
    # Each bin's mean lies inside its band, and the means average to the mean of all sums.
    assert np.all(lo.getData()[1] <= y + 1e-9) and np.all(y <= hi.getData()[1] + 1e-9)
    assert np.average(y, weights=np.diff(np.append(x, len(sums))).clip(1)) == pytest.approx(
        sums.mean(), rel=0.01
    )


def test_legend_sits_outside_the_plot_and_columns_fit(panel):
    cost = random_cost(8, seed=5)
    panel.set_run(fake_run(cost))
    assert panel.plot.getPlotItem().legend is None
    for name in ("sum (eq. 24)", "max (eq. 37)", "best sum so far", "best max so far"):
        assert name in panel.legend_label.text()
    header = panel.table.horizontalHeader()
    bold = QtGui.QFont(header.font())
    bold.setBold(True)
    fm = QtGui.QFontMetrics(bold)
    for col, title in enumerate(panel.model.COLUMNS):
        assert panel.table.columnWidth(col) >= fm.horizontalAdvance(title) + 8, title
    # The widest permutation of 8 followers fits its column (the last, which stretches).
    widest = max(
        (
            panel.model.data(panel.model.index(r, M.COL_PERM))
            for r in range(0, panel.model.rowCount(), 997)
        ),
        key=len,
    )
    assert len(M.COLUMNS) - 1 == M.COL_PERM
    assert panel.table.columnWidth(M.COL_PERM) >= panel.table.fontMetrics().horizontalAdvance(
        widest
    )
    # The chosen permutation has a line of its own, whole in the tooltip.
    perm = tuple(int(g) for g in panel._run.assignment.goal_of)
    assert panel.perm_label.full_text().endswith(perm_compact(perm))
    assert "F1→G" in panel.perm_label.toolTip()


def test_a_permutation_of_100_followers_never_widens_the_panel(panel):
    cost = random_cost(100, seed=2)
    run = fake_run(cost)
    panel.set_run(run)
    perm = tuple(int(g) for g in run.assignment.goal_of)
    text = perm_compact(perm)
    assert panel.fontMetrics().horizontalAdvance(text) > 1000  # far wider than the dock
    assert panel.minimumSizeHint().width() < 400
    assert panel.perm_label.is_elided() and panel.perm_label.full_text().endswith(text)
    # every pair is in the tooltip, eight followers a line
    tip = panel.perm_label.toolTip()
    assert tip.count("→") == 100 and len(tip.splitlines()) == 13
    assert f"F100→G{perm[-1] + 1}" in tip


def test_unlocalised_followers_are_named(panel):
    cost = random_cost(5, seed=3)
    cost[[1, 3]] = 0.0  # F2 and F4: the leader could not place them
    run = fake_run(cost)
    estimates = [SimpleNamespace() if i not in (1, 3) else None for i in range(5)]
    run.localization = SimpleNamespace(estimates=estimates)
    panel.set_run(run)
    assert panel.message_label.isVisible()
    assert panel.message_label.text().startswith("2 of 5 followers not localised by the scan")
    assert "(F2, F4)" in panel.message_label.text()
    # none localised: the run failed before the assignment, and the explorer says so
    run.cost = np.zeros((5, 5))
    run.assignment = assign(run.cost, "sum", "heap")
    run.localization = SimpleNamespace(estimates=[None] * 5)
    panel.set_run(run)
    assert "No assignment" in panel.answer_label.text()
    assert "failed before the assignment" in panel.answer_label.text()
    assert panel.model.rowCount() == 0 and panel.count() == 0
    assert not panel.perm_label.isVisible() and not panel.next_button.isEnabled()


def test_play_reaches_the_last_candidate(panel, qtbot):
    cost = random_cost(5, seed=4)
    panel.set_run(fake_run(cost))
    panel.set_rate(2000)
    panel.play()
    assert panel.is_playing()
    qtbot.waitUntil(lambda: not panel.is_playing(), timeout=5000)
    assert panel.current() == 119
    panel.play()  # from the end it starts again
    assert panel.current() == 0
    panel.pause()
    assert not panel.play_button.isChecked()


def test_above_heap_limit_shows_exact_answer(panel):
    cost = random_cost(12, seed=1)
    run = fake_run(cost)
    panel.set_run(run)
    assert panel.message_label.isVisible()
    assert panel.message_label.text() == (
        "N = 12 is above the Heap limit (11): exact solver's answer shown"
    )
    assert panel.model.rowCount() == 1
    assert panel.count() == 0
    assert _cell(panel.model, 0, M.COL_PERM) == perm_compact(tuple(run.assignment.goal_of))
    assert _cell(panel.model, 0, M.COL_SUM) == f"{run.assignment.sum_cost:.2f}"
    assert not panel.next_button.isEnabled()
    panel.step(1)
    assert panel.current() is None
    assert not panel.plot.isVisible()


def test_no_run(panel):
    panel.set_run(None)
    assert panel.model.rowCount() == 0
    panel.step()
    assert panel.current() is None
    panel.play()
    assert not panel.is_playing()


def test_real_run(panel):
    run = simulate(default_scenario(), rng=np.random.default_rng(0))
    panel.set_run(run)
    n = run.cost.shape[0]
    assert panel.model.rowCount() == math.factorial(n)
    perms, sums, _ = brute(np.asarray(run.cost))
    panel.set_current(5)
    assert panel.current_candidate()[0] == perms[5]
    chosen = panel.model.chosen
    assert panel.model.candidate(chosen)[0] == tuple(run.assignment.goal_of)
    assert sums[chosen] == pytest.approx(run.assignment.sum_cost)
    panel.grab()
