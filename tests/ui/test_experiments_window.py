"""The Experiments window: grid editing, background runs, cancel, exports, opening a trial."""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import threading
from collections.abc import Iterator
from concurrent.futures import Executor, ThreadPoolExecutor
from pathlib import Path

import pyqtgraph as pg
import pytest
from PySide6.QtCore import QSettings, Qt

from polyform_gui.core import experiments as ex
from polyform_gui.ui.experiments import (
    LAST_FOLDER_KEY,
    ExperimentsWindow,
    format_ints,
    parse_robots,
    sweep,
)

TIMEOUT = 120_000  # ms; the machine running the tests may be busy


@pytest.fixture
def win(qtbot: object) -> Iterator[ExperimentsWindow]:
    """A shown Experiments window whose message boxes are recorded, not shown."""
    pg.setConfigOptions(antialias=True, background="w", foreground="k")
    w = ExperimentsWindow()
    w.errors = []
    w.show_error = lambda title, text: w.errors.append((title, text))
    qtbot.addWidget(w)
    w.resize(1300, 850)
    w.show()
    qtbot.waitExposed(w)
    yield w
    w.shutdown()
    w.close()


def _set_grid(
    w: ExperimentsWindow,
    *,
    robots: str,
    spread: str,
    methods: list[str],
    trials: int,
    steps: str = "",
    executor: str = "inline",
) -> None:
    w.robots_edit.setText(robots)
    w.spread_edit.setText(spread)
    w.step_edit.setText(steps)
    w.set_methods(methods)
    w.trials_spin.setValue(trials)
    w.executor_combo.setCurrentIndex(w.executor_combo.findData(executor))


def _run(qtbot: object, w: ExperimentsWindow) -> str:
    """Press Run and wait for the end; returns how it ended."""
    with qtbot.waitSignal(w.runEnded, timeout=TIMEOUT) as ended:
        qtbot.mouseClick(w.run_button, Qt.MouseButton.LeftButton)
    return str(ended.args[0])


def _independent_csv(exp: ex.Experiment) -> str:
    rows = [r for prog in ex.run_experiment(exp) for r in prog.rows]
    return ex.rows_to_csv(exp, rows)


def test_fields_parse_and_format() -> None:
    assert parse_robots("3-5,7") == [3, 4, 5, 7]
    assert format_ints([3, 4, 5, 6, 7]) == "3-7"
    assert format_ints([3, 5, 7]) == "3,5,7"
    with pytest.raises(ex.ExperimentError, match="empty range '7-3'"):
        parse_robots("7-3")
    with pytest.raises(ex.ExperimentError, match="'x'"):
        parse_robots("3,x")


def test_preset_fills_the_grid_and_the_size_is_live(win: ExperimentsWindow) -> None:
    win.preset_combo.setCurrentText("fig10c")
    assert win.robots_edit.text() == "3-7"
    assert win.step_edit.text() == "1,2,3"
    assert win.grid() == {k: list(v) for k, v in ex.PRESETS["fig10c"].items()}
    win.preset_combo.setCurrentText("fig10a")
    win.trials_spin.setValue(200)
    assert win.size_label.text() == "Size: 9 configurations × 200 trials = 1800 runs"
    win.spread_edit.setText("100,150")
    assert win.preset_combo.currentText() == "custom"
    assert win.size_label.text() == "Size: 6 configurations × 200 trials = 1200 runs"
    win.spread_edit.setText("100,150,200")
    assert win.preset_combo.currentText() == "fig10a"
    win.solver_combo.setCurrentText("heap + exact")
    assert win.size_label.text().startswith("Size: 18 configurations")
    assert win.grid()["solver"] == ["heap", "exact"]
    for w in (
        win.robots_edit,
        win.spread_edit,
        win.step_edit,
        win.methods_list,
        win.solver_combo,
        win.estimator_combo,
        win.trials_spin,
        win.seed_spin,
        win.workers_spin,
        win.executor_combo,
        win.preset_combo,
        win.run_button,
        win.cancel_button,
        win.export_csv_button,
        win.export_plots_button,
    ):
        assert w.toolTip(), w


def test_fig10a_run_fills_the_tables_and_exports_the_cli_bytes(
    win: ExperimentsWindow, qtbot: object, tmp_path: Path
) -> None:
    win.preset_combo.setCurrentText("fig10a")
    win.trials_spin.setValue(1)
    win.seed_spin.setValue(1)
    win.executor_combo.setCurrentIndex(win.executor_combo.findData("inline"))
    assert win.size_label.text() == "Size: 9 configurations × 1 trial = 9 runs"

    assert _run(qtbot, win) == "finished"
    assert not win.errors
    assert win.summary_model.rowCount() == 9
    assert all(win.summary_model.stats(i)["trials"] == 1 for i in range(9))
    assert win.rows_model.rowCount() == 9
    assert win.progress_bar.value() == win.progress_bar.maximum() == 9
    assert "Finished: 9 rows" in win.status_label.text()
    # The success panel holds the rates and their Wilson intervals (one trial each: 0 or
    # 100 %, the interval of 1 of 1 reaching down to 20.7 %), with a bar for each.
    rates = [100.0 * (r["success"] == "true") for r in csv.DictReader(io.StringIO(win.csv_text()))]
    success_views = [
        next(iter(series.values())).curve.getViewBox()
        for _, key, _, series in win.plots._panels
        if key == "success_pct"
    ]
    z = 1.959963984540054
    low = 100.0 / (1.0 + z * z)  # Wilson's lower end for 1 success in 1 trial
    for view in success_views:
        y0, y1 = view.viewRange()[1]
        assert y0 == (0.0 if min(rates) < 96 else 5.0 * math.floor((low - 1.0) / 5.0))
        assert y1 > 100.0
    bars = [
        s.bars for _, key, _, series in win.plots._panels if key == "success_pct"
        for s in series.values()
    ]  # fmt: skip
    assert bars and all(b is not None and b.isVisible() for b in bars)
    assert not any(note.isVisible() for note in win.plots.notes)  # every panel has data
    # A zoom of the user's survives a redraw with the same rates.
    success_views[0].setYRange(40.0, 60.0, padding=0)
    win.plots.update_rows(win._plain)
    assert success_views[0].viewRange()[1] == pytest.approx([40.0, 60.0])

    exp = ex.make_experiment(ex.PRESETS["fig10a"], trials=1, seed=1)
    assert win.current_experiment == exp
    out = tmp_path / "fig10a.csv"
    win.ask_save_path = lambda *args: str(out)
    qtbot.mouseClick(win.export_csv_button, Qt.MouseButton.LeftButton)
    assert out.read_bytes() == _independent_csv(exp).encode("utf-8")
    assert QSettings().value(LAST_FOLDER_KEY) == str(tmp_path.resolve())

    win.ask_save_path = lambda *args: str(tmp_path / "plots.png")
    qtbot.mouseClick(win.export_plots_button, Qt.MouseButton.LeftButton)
    assert (tmp_path / "plots.png").stat().st_size > 10_000
    assert not win.errors
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "settings") == [
        "fig10a.csv",
        "fig10a.csv.provenance.json",  # the CSV's provenance, as the command line writes it
        "plots.png",
    ]


def test_plots_export_as_svg(win: ExperimentsWindow, qtbot: object, tmp_path: Path) -> None:
    _set_grid(win, robots="3", spread="150", methods=["least-power"], trials=1)
    assert _run(qtbot, win) == "finished"
    assert win.write_plots(tmp_path / "plots.svg"), win.errors
    assert "<svg" in (tmp_path / "plots.svg").read_text(encoding="utf-8")


def test_cancel_keeps_complete_rows_and_run_resumes(
    win: ExperimentsWindow, qtbot: object, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The sweep is held before its fourth trial until Cancel is clicked, so the cancel
    # always lands mid-sweep however fast the trials run.
    gate = threading.Event()
    real_make_executor = sweep.make_executor

    def held_executor(spec: str, workers: int) -> tuple[Executor, object]:
        inner, close = real_make_executor(spec, workers)
        submitted = 0

        class Held(Executor):
            def submit(self, fn, /, *args, **kwargs):
                nonlocal submitted
                submitted += 1
                if submitted > 3:
                    assert gate.wait(TIMEOUT / 1000), "the test never clicked Cancel"
                return inner.submit(fn, *args, **kwargs)

        return Held(), close

    monkeypatch.setattr(sweep, "make_executor", held_executor)
    win.cancel_button.clicked.connect(gate.set)  # after the window's own handler
    _set_grid(win, robots="3", spread="150", methods=["least-power"], trials=12)
    with qtbot.waitSignal(win.runStarted, timeout=5000):
        assert win.start()
    assert win.cancel_button.isEnabled() and not win.run_button.isEnabled()
    qtbot.waitUntil(lambda: len(win.rows) >= 2, timeout=TIMEOUT)
    assert not win.start()  # one sweep at a time
    # The views follow the rows while the sweep runs (throttled, not only at the end).
    qtbot.waitUntil(lambda: win.summary_model.stats(0) is not None, timeout=TIMEOUT)
    assert "elapsed" in win.eta_label.text()
    with qtbot.waitSignal(win.runEnded, timeout=TIMEOUT) as ended:
        qtbot.mouseClick(win.cancel_button, Qt.MouseButton.LeftButton)
    assert ended.args == ["cancelled"]
    kept = len(win.rows)
    assert 2 <= kept < 12
    assert f"Cancelled: {kept} of 12 rows kept" in win.status_label.text()
    assert win.rows_model.rowCount() == kept
    assert win.summary_model.stats(0)["trials"] == kept

    out = tmp_path / "partial.csv"
    assert win.write_csv(out)
    exp = win.current_experiment
    back = ex.read_csv(exp, out.read_text(encoding="utf-8"))
    assert len(back) == kept
    assert {r["trial"] for r in back} == set(range(kept))  # inline runs trials in order
    for r in back:
        assert isinstance(r["success"], bool)
        assert r["completion_time"] is not None and r["efficiency"] is not None

    # Run on the same grid runs only the rest; the result is the whole sweep.
    assert _run(qtbot, win) == "finished"
    assert len(win.rows) == 12
    full = _independent_csv(exp)
    assert win.csv_text() == full
    # Every kept row is, byte for byte, the row the whole sweep has.
    assert set(out.read_text(encoding="utf-8").splitlines()) <= set(full.splitlines())


def test_a_bad_grid_is_refused_before_any_work(win: ExperimentsWindow, qtbot: object) -> None:
    _set_grid(win, robots="3", spread="150", methods=["least-power"], trials=1, steps="1,7")
    with qtbot.assertNotEmitted(win.runStarted, wait=100):
        qtbot.mouseClick(win.run_button, Qt.MouseButton.LeftButton)
    text = win.status_label.text()
    assert "lidar.step_deg" in text and "7" in text and text.startswith("Not started")
    assert not win.task.running and not win.rows and win.current_experiment is None

    win.step_edit.setText("")
    win.robots_edit.setText("3,x")
    assert "'x'" in win.size_label.text()
    assert not win.start()
    assert "robots: 'x' is not a number" in win.status_label.text()

    win.robots_edit.setText("3")
    win.set_methods([])
    assert not win.start()
    assert "method" in win.status_label.text()

    win.set_methods(["greedy"])
    win.executor_combo.setCurrentIndex(win.executor_combo.findData("dask"))
    win.address_edit.setText("no port here")
    assert not win.start()
    assert "'no port here'" in win.status_label.text()
    assert not win.errors and not win.task.running


def test_double_click_opens_the_trial(win: ExperimentsWindow, qtbot: object) -> None:
    _set_grid(win, robots="4", spread="150", methods=["least-power", "greedy"], trials=2)
    assert _run(qtbot, win) == "finished"
    exp = win.current_experiment
    win.tabs.setCurrentWidget(win.rows_view)
    view = win.rows_view
    assert view.model().rowCount() == 4
    rect = view.visualRect(view.model().index(3, 0))
    with qtbot.waitSignal(win.openScenario, timeout=5000) as opened:
        # A real double-click is a click, then the double-click event.
        qtbot.mouseClick(view.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())
        qtbot.mouseDClick(view.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())
    scenario = opened.args[0]
    row = win.rows_model.row(3)
    config = tuple((c, row[c]) for c in exp.columns)
    expected, seed = ex.trial_scenario(exp.base, config, row["trial"], exp.seed)
    assert seed == row["seed"]
    assert scenario.followers == expected.followers
    assert scenario.method == row["method"] == "greedy"
    # The seed the table shows is named where the trial opens, beside the noise seed.
    assert f"layout seed {row['seed']}" in scenario.name
    assert f"noise seed {scenario.seed}" in scenario.name
    assert win.rows_model.headers[len(exp.columns) + 1] == "layout seed"

    view.selectRow(0)
    assert win.open_button.isEnabled()
    with qtbot.waitSignal(win.openScenario, timeout=5000) as opened:
        qtbot.mouseClick(win.open_button, Qt.MouseButton.LeftButton)
    first = win.rows_model.row(0)
    config = tuple((c, first[c]) for c in exp.columns)
    want = ex.trial_scenario(exp.base, config, first["trial"], exp.seed)[0]
    assert dataclasses.replace(opened.args[0], name=want.name) == want


def test_export_to_an_unwritable_folder_shows_a_message(
    win: ExperimentsWindow, qtbot: object, tmp_path: Path
) -> None:
    win.ask_save_path = lambda *args: str(tmp_path / "x.csv")
    qtbot.mouseClick(win.export_csv_button, Qt.MouseButton.LeftButton)
    assert win.errors and "no rows" in win.errors[-1][1]
    win.errors.clear()

    _set_grid(win, robots="3", spread="150", methods=["least-power"], trials=1)
    assert _run(qtbot, win) == "finished"
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("a file, not a folder", encoding="utf-8")
    for folder in (tmp_path / "missing", blocker):
        for name in ("rows.csv", "plots.png", "plots.svg"):
            target = folder / name
            write = win.write_csv if name.endswith(".csv") else win.write_plots
            assert not write(target)
            title, text = win.errors[-1]
            assert title.startswith("Cannot export") and str(target) in text
    assert len(win.errors) == 6
    assert sorted(p.name for p in tmp_path.iterdir()) == ["not-a-folder", "settings"]
    assert blocker.read_text(encoding="utf-8") == "a file, not a folder"
    assert QSettings().value(LAST_FOLDER_KEY) is None


def test_settings_are_remembered(qtbot: object) -> None:
    first = ExperimentsWindow()
    qtbot.addWidget(first)
    _set_grid(
        first, robots="3,5", spread="120", methods=["minimum-time", "greedy"], trials=7, steps="2"
    )
    first.seed_spin.setValue(42)
    first.estimator_combo.setCurrentText("paper")
    first.close()

    second = ExperimentsWindow()
    qtbot.addWidget(second)
    assert second.robots_edit.text() == "3,5"
    assert second.spread_edit.text() == "120"
    assert second.step_edit.text() == "2"
    assert second.checked_methods() == ["minimum-time", "greedy"]
    assert second.trials_spin.value() == 7 and second.seed_spin.value() == 42
    assert second.estimator_combo.currentText() == "paper"
    assert second.executor_combo.currentData() == "inline"
    assert second.preset_combo.currentText() == "custom"
    assert second.grid()["estimator"] == ["paper"]
    second.close()


def test_a_two_worker_process_pool_gives_the_same_bytes(
    win: ExperimentsWindow, qtbot: object
) -> None:
    _set_grid(
        win,
        robots="3",
        spread="150",
        methods=["least-power", "cluster-matching"],
        trials=2,
        executor="process",
    )
    win.workers_spin.setValue(2)
    assert _run(qtbot, win) == "finished"
    assert not win.errors
    assert win.csv_text() == _independent_csv(win.current_experiment)


def test_cancel_is_prompt_while_a_batch_is_slow(
    win: ExperimentsWindow, qtbot: object, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A batch on a busy cluster can take minutes; Cancel and closing must not wait for it.
    gate = threading.Event()
    pool = ThreadPoolExecutor(1)

    class Slow(Executor):
        def submit(self, fn, /, *args, **kwargs):
            return pool.submit(lambda: (gate.wait(30), fn(*args, **kwargs))[1])

    def slow_executor(spec: str, workers: int) -> tuple[Executor, object]:
        return Slow(), lambda: pool.shutdown(wait=False, cancel_futures=True)

    monkeypatch.setattr(sweep, "make_executor", slow_executor)
    _set_grid(win, robots="3", spread="150", methods=["least-power"], trials=2, executor="process")
    try:
        assert win.start()
        qtbot.wait(300)  # the sweep is now waiting on its first batch
        # The batch is held for 30 s; the cancel must not wait for it.
        with qtbot.waitSignal(win.runEnded, timeout=5000) as ended:
            qtbot.mouseClick(win.cancel_button, Qt.MouseButton.LeftButton)
        assert ended.args == ["cancelled"]
        assert not gate.is_set() and win.rows == []
    finally:
        gate.set()
        pool.shutdown(wait=True)


@pytest.mark.parametrize("preset", ["fig10b", "fig10c"])
def test_the_other_presets_run_from_the_window(
    win: ExperimentsWindow, qtbot: object, preset: str
) -> None:
    win.preset_combo.setCurrentText(preset)
    win.trials_spin.setValue(1)
    win.executor_combo.setCurrentIndex(win.executor_combo.findData("inline"))
    assert _run(qtbot, win) == "finished"
    exp = ex.make_experiment(ex.PRESETS[preset], trials=1, seed=win.seed_spin.value())
    assert len(win.rows) == exp.size
    assert win.csv_text() == _independent_csv(exp)


def test_summary_table_shows_student_t_and_wilson_intervals(qtbot: object) -> None:
    from scipy import stats as st

    from polyform_gui.core.experiments import make_experiment
    from polyform_gui.ui.experiments.models import SUMMARY_STATS, SummaryModel

    exp = make_experiment({"robots": [3], "spread": [150.0]}, trials=2)
    rows = [
        {"robots": 3, "spread": 150.0, "trial": t, "success": True, "completion_time": ct,
         "efficiency": 50.0, "total_path_length": 100.0}
        for t, ct in enumerate((5.0, 7.6))
    ]  # fmt: skip
    model = SummaryModel()
    model.reset(exp)
    model.update(rows)
    col = {key: 2 + i for i, (key, _) in enumerate(SUMMARY_STATS)}
    text = model.data(model.index(0, col["completion"]))
    high = 6.3 + st.t.ppf(0.975, 1) * 1.3  # was "6.30 ± 2.55" with 1.96 s / sqrt(n)
    assert text == f"6.30 [0.00, {high:.2f}]"
    low = 100 * st.binomtest(2, 2).proportion_ci(method="wilson").low
    assert model.data(model.index(0, col["success_pct"])) == f"100.0 [{low:.1f}, 100.0]"
