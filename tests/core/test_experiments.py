"""Sweeps: seeds, identical CSVs across executors, cancel and resume, bad grids."""

from __future__ import annotations

import csv
import io
import threading
from concurrent.futures import Executor, ThreadPoolExecutor
from decimal import Decimal

import pytest

from polyform_gui.core import experiments as ex
from polyform_gui.core import scenario as S
from polyform_gui.core.simulation import simulate

GRID = {"robots": [3, 4], "spread": [150.0], "method": ["least-power", "cluster-matching"]}


def _csv(exp: ex.Experiment, executor=None, **kw) -> str:
    rows = []
    for prog in ex.run_experiment(exp, executor, **kw):
        rows += prog.rows
    return ex.rows_to_csv(exp, rows)


@pytest.fixture(scope="module")
def exp() -> ex.Experiment:
    return ex.make_experiment(GRID, trials=3, seed=7)


@pytest.fixture(scope="module")
def inline_csv(exp) -> str:
    return _csv(exp)


def test_rows_and_columns(exp, inline_csv) -> None:
    rows = list(csv.DictReader(io.StringIO(inline_csv)))
    assert len(rows) == 2 * 2 * 3 == exp.size
    assert list(rows[0])[:5] == ["robots", "spread", "method", "trial", "seed"]
    assert {"success", "completion_time", "efficiency"} <= set(rows[0])
    keys = [(r["robots"], r["method"], r["trial"]) for r in rows]
    assert len(set(keys)) == len(keys)


def test_a_row_reruns_alone(exp, inline_csv) -> None:
    row = list(csv.DictReader(io.StringIO(inline_csv)))[7]
    config = (("robots", int(row["robots"])), ("spread", 150.0), ("method", row["method"]))
    s, seed = ex.trial_scenario(exp.base, config, int(row["trial"]), exp.seed)
    assert seed == int(row["seed"])
    run = simulate(s)
    # the CSV writes the time rounded to the tick: k * dt in decimal
    ticks = round(run.metrics.completion_time / s.motion.dt)
    assert abs(run.metrics.completion_time - ticks * s.motion.dt) < 1e-9
    assert Decimal(row["completion_time"]) == ticks * Decimal(repr(s.motion.dt))
    assert run.method == row["method"] and s.n_followers == int(row["robots"])


def test_trials_are_paired_across_methods(exp) -> None:
    a, _ = ex.trial_scenario(
        exp.base, (("robots", 4), ("spread", 150.0), ("method", "least-power")), 2, 7
    )
    b, _ = ex.trial_scenario(
        exp.base, (("robots", 4), ("spread", 150.0), ("method", "greedy")), 2, 7
    )
    assert a.followers == b.followers and a.seed == b.seed
    c, _ = ex.trial_scenario(
        exp.base, (("robots", 4), ("spread", 150.0), ("method", "greedy")), 1, 7
    )
    assert c.followers != a.followers


def test_two_workers_same_bytes(exp, inline_csv) -> None:
    pool, close = ex.make_executor("process", 2)
    try:
        assert _csv(exp, pool, batch_size=2) == inline_csv
    finally:
        close()


def test_dask_local_cluster_same_bytes(exp, inline_csv) -> None:
    pytest.importorskip("distributed")
    executor, close = ex.make_executor("dask-local", 2)
    try:
        assert _csv(exp, executor, batch_size=3) == inline_csv
    finally:
        close()


def test_dask_local_cluster_starts_while_the_dashboard_port_is_taken(exp, inline_csv) -> None:
    """Two sweeps at once (or any program on Dask's default 8787) must not stop a third."""
    import socket

    pytest.importorskip("distributed")
    blocker = socket.socket()
    try:
        blocker.bind(("0.0.0.0", 8787))
        blocker.listen(1)
    except OSError:
        pass  # already taken by someone else: the case itself
    try:
        executor, close = ex.make_executor("dask-local", 1)
        try:
            assert _csv(exp, executor, batch_size=3) == inline_csv
        finally:
            close()
    finally:
        blocker.close()


def test_cancel_then_resume_gives_the_same_bytes(exp, inline_csv) -> None:
    gen = ex.run_experiment(exp, batch_size=2)
    first = next(gen).rows + next(gen).rows
    gen.close()  # what Ctrl+C and the GUI's Cancel do
    assert len(first) == 4
    partial = ex.rows_to_csv(exp, first)
    back = ex.read_csv(exp, partial)
    rest = []
    for prog in ex.run_experiment(exp, skip=ex.done_keys(exp, back)):
        rest += prog.rows
    assert len(rest) == exp.size - 4
    assert ex.rows_to_csv(exp, back + rest) == inline_csv


class GatedExecutor(Executor):
    """Runs tasks on a thread, each one only after ``gate`` opens (a slow cluster)."""

    def __init__(self) -> None:
        self.gate = threading.Event()
        self._pool = ThreadPoolExecutor(1)

    def submit(self, fn, /, *args, **kwargs):
        return self._pool.submit(lambda: (self.gate.wait(30), fn(*args, **kwargs))[1])

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self.gate.set()
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)


def test_poll_yields_while_a_batch_is_slow(exp, inline_csv) -> None:
    executor = GatedExecutor()
    try:
        gen = ex.run_experiment(exp, executor, batch_size=4, poll=0.01)
        first = next(gen)  # nothing can finish before the gate opens
        assert first.rows == [] and first.done == 0 and first.total == exp.size
        executor.gate.set()
        rows = [r for prog in gen for r in prog.rows]
    finally:
        executor.shutdown()
    assert ex.rows_to_csv(exp, rows) == inline_csv


def test_without_poll_a_slow_batch_yields_nothing_early(exp) -> None:
    executor = GatedExecutor()
    got: list[ex.Progress] = []
    gen = ex.run_experiment(exp, executor, batch_size=4)
    reader = threading.Thread(target=lambda: got.append(next(gen)))
    try:
        reader.start()
        reader.join(0.3)
        assert reader.is_alive() and not got  # still waiting on the gate
    finally:
        executor.gate.set()
        reader.join(30)
    assert got and len(got[0].rows) == 4
    gen.close()
    executor.shutdown()


@pytest.mark.parametrize(
    ("grid", "needle"),
    [
        ({"robots": [3], "colour": ["red"]}, "colour"),
        ({"robots": []}, "robots: empty"),
        ({"robots": [3], "lidar.step_deg": [7.0]}, "lidar.step_deg"),
        ({"robots": [12], "method": ["least-power"], "solver": ["heap"]}, "Heap limit"),
        ({"robots": [3], "method": ["fastest"]}, "fastest"),
        ({"robots": [0]}, "robots: 0"),
        ({"robots": [40], "spread": [60.0], "solver": ["exact"]}, "spread"),
    ],
)
def test_bad_grids_refused_up_front(grid, needle) -> None:
    with pytest.raises(ex.ExperimentError, match=needle):
        ex.make_experiment(grid, trials=1)


def test_presets_are_the_papers(exp) -> None:
    assert ex.PRESETS["fig10a"]["robots"] == (5,)
    assert ex.PRESETS["fig10b"]["robots"] == (7,)
    assert ex.PRESETS["fig10c"]["lidar.step_deg"] == (1.0, 2.0, 3.0)
    for grid in ex.PRESETS.values():
        ex.make_experiment(grid, trials=1)


def test_base_scenario_settings_reach_the_trials() -> None:
    base = S.apply_overrides(S.default_scenario(), {"robot.turn_radius": "0"})
    e = ex.make_experiment({"robots": [3], "lidar.noise_frac": [0.0, 0.02]}, trials=1, base=base)
    rows = [r for p in ex.run_experiment(e) for r in p.rows]
    assert {r["lidar.noise_frac"] for r in rows} == {0.0, 0.02}
    s, _ = ex.trial_scenario(base, e.configurations()[1], 0, e.seed)
    assert s.robot.turn_radius == 0.0 and s.lidar.noise_frac == 0.02


def test_a_swept_field_changes_the_runs() -> None:
    # Noise-free ranges at a 1-degree step localise to rounding; 2 % noise does not. The
    # rows must show the effect, not just echo the grid value.
    e = ex.make_experiment({"robots": [4], "lidar.noise_frac": [0.0, 0.02]}, trials=3)
    rows = [r for p in ex.run_experiment(e) for r in p.rows]
    clean = [r["localisation_error_mean"] for r in rows if r["lidar.noise_frac"] == 0.0]
    noisy = [r["localisation_error_mean"] for r in rows if r["lidar.noise_frac"] == 0.02]
    assert max(clean) < 0.01 < min(noisy)
