"""api.sweep: executors, workers, progress, registered methods in workers, names, seeds."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import threading
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from polyform_gui import api
from polyform_gui.core import experiments as ex

ROOT = Path(__file__).resolve().parents[2]
GRID = {"followers": [3], "method": ["least-power", "greedy"]}


@pytest.fixture(scope="module")
def inline() -> pd.DataFrame:
    return api.sweep(GRID, trials=2, workers=1)


def far_first(cost: np.ndarray) -> list[int]:
    """The farthest follower picks first, its nearest free vertex (a plain loop)."""
    order = sorted(range(len(cost)), key=lambda i: -min(cost[i]))
    free, goal_of = list(range(cost.shape[1])), [0] * len(cost)
    for i in order:
        g = min(free, key=lambda g: cost[i][g])
        free.remove(g)
        goal_of[i] = g
    return goal_of


def test_workers_default_to_one_per_core_as_the_command_line(monkeypatch) -> None:
    monkeypatch.setattr(os, "cpu_count", lambda: 3)
    pool, close, name = api._executor(None, None)
    try:
        assert isinstance(pool, ProcessPoolExecutor) and pool._max_workers == 3
        assert name == "process"
    finally:
        close()
    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    pool, close, name = api._executor(None, None)
    assert isinstance(pool, ex.InlineExecutor) and name == "inline"
    assert api.default_workers() == 1


def test_any_executor_gives_the_same_frame(inline) -> None:
    with ThreadPoolExecutor(2) as pool:
        threaded = api.sweep(GRID, trials=2, executor=pool)
    pd.testing.assert_frame_equal(threaded, inline)
    assert len(inline) == 4 and inline["success"].all()
    assert list(inline["robots"]) == [3, 3, 3, 3]


def test_bad_executors_and_workers_are_refused_up_front() -> None:
    with pytest.raises(api.ExperimentError, match="executor: must be None"):
        api.sweep(GRID, trials=1, executor=42)
    with pytest.raises(api.ExperimentError, match="executor: unknown 'bogus'"):
        api.sweep(GRID, trials=1, executor="bogus")
    with pytest.raises(api.ExperimentError, match="workers: must be a whole number >= 1"):
        api.sweep(GRID, trials=1, workers=0)


def test_progress_shows_a_bar(capsys) -> None:
    api.sweep({"followers": [3]}, trials=3, workers=1, progress=True)
    err = capsys.readouterr().err
    assert "sweep" in err and "3/3" in err
    api.sweep({"followers": [3]}, trials=1, workers=1)
    assert capsys.readouterr().err == ""


def test_followers_is_the_grid_key_robots_its_column() -> None:
    a = api.sweep_rows({"followers": [3, 4]}, trials=1, workers=1)
    b = api.sweep_rows({"robots": [3, 4]}, trials=1, workers=1)
    assert a == b and [r["robots"] for r in a] == [3, 4]
    with pytest.raises(api.ExperimentError, match="followers: give followers or robots"):
        api.sweep({"followers": [3], "robots": [4]}, trials=1)
    with pytest.raises(api.ExperimentError, match="method: must be a list of values"):
        api.sweep({"method": "greedy"}, trials=1)


def test_grid_key_errors_name_the_key() -> None:
    with pytest.raises(api.ExperimentError, match=r"^bogus\.field: is not a known field"):
        api.sweep({"bogus.field": [1]}, trials=1, workers=1)
    with pytest.raises(api.ExperimentError, match=r"^robot: is a group of fields.*followers"):
        api.sweep({"robot": [5]}, trials=1, workers=1)
    with pytest.raises(api.ExperimentError, match=r"lidar\.stepdeg: .*mean lidar\.step_deg"):
        api.sweep({"lidar.stepdeg": [2]}, trials=1, workers=1)


def test_a_generator_seed_is_drawn_from(inline) -> None:
    drawn = int(np.random.default_rng(5).integers(0, 2**31 - 1))
    a = api.sweep_rows({"followers": [3]}, trials=1, seed=np.random.default_rng(5), workers=1)
    b = api.sweep_rows({"followers": [3]}, trials=1, seed=drawn, workers=1)
    assert a == b
    assert a[0]["seed"] == ex.trial_seed(drawn, 3, 200.0, 0)
    with pytest.raises(api.ScenarioError, match="seed: must be an int, a numpy Generator"):
        api.sweep({"followers": [3]}, trials=1, seed=1.5)  # type: ignore[arg-type]
    with pytest.raises(api.ScenarioError, match="seed"):
        api.sweep({"followers": [3]}, trials=1, seed=True)


def test_an_unpicklable_registered_method_is_refused_before_any_trial() -> None:
    lock = threading.Lock()

    def locked(cost):
        with lock:
            return list(range(len(cost)))

    api.register_method("locked", locked)
    try:
        with pytest.raises(api.PluginError, match="locked: added with register_method, it cannot"):
            api.sweep({"method": ["locked"]}, trials=1, executor=_Refusing())
        # in this process it needs no pickling
        rows = api.sweep_rows({"followers": [3], "method": ["locked"]}, trials=1, workers=1)
        assert rows[0]["success"] and rows[0]["method"] == "locked"
    finally:
        api.unregister_method("locked")


class _Refusing(Executor):  # an executor of someone else's: must never be used
    def submit(self, *args, **kwargs):  # pragma: no cover - the refusal comes first
        raise AssertionError("a trial was submitted")


_SCRIPT = """
import numpy as np
from polyform_gui import api

print("the script's body ran", flush=True)


def far_first(cost):
    order = sorted(range(len(cost)), key=lambda i: -min(cost[i]))
    free, goal_of = list(range(cost.shape[1])), [0] * len(cost)
    for i in order:
        g = min(free, key=lambda g: cost[i][g])
        free.remove(g)
        goal_of[i] = g
    return goal_of


api.register_method("far-first", far_first)
df = api.sweep({GRID}, trials=2, workers=2, executor={EXECUTOR})
df.to_csv({OUT!r}, index=False)
"""


def _run_script(tmp_path: Path, executor: str) -> tuple[pd.DataFrame, str]:
    out = tmp_path / "rows.csv"
    grid = {"followers": [3], "method": ["least-power", "far-first"]}
    script = tmp_path / "unguarded.py"  # no if __name__ == "__main__": guard
    script.write_text(
        textwrap.dedent(_SCRIPT).format(GRID=grid, EXECUTOR=executor, OUT=str(out)),
        encoding="utf-8",
    )
    proc = subprocess.run(
        [sys.executable, str(script)],
        capture_output=True,
        text=True,
        timeout=240,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return pd.read_csv(out, keep_default_na=False), proc.stdout


def test_a_script_without_main_guard_sweeps_with_registered_methods(tmp_path) -> None:
    df, stdout = _run_script(tmp_path, "None")
    # the workers did not run the script again (it would have printed, and swept, again)
    assert stdout.count("the script's body ran") == 1
    api.register_method("far-first", far_first)
    try:
        here = api.sweep_rows(
            {"followers": [3], "method": ["least-power", "far-first"]}, trials=2, workers=1
        )
    finally:
        api.unregister_method("far-first")
    assert list(df["method"]) == [r["method"] for r in here]
    assert list(df["success"]) == [r["success"] for r in here] == [True] * 4
    assert list(df["sum_cost"]) == [r["sum_cost"] for r in here]
    assert list(df["completion_time"]) == [r["completion_time"] for r in here]
    # the method ran in the workers: its assignment is its own (not least power's)
    fl = [r for r in here if r["method"] == "far-first"]
    lp = [r for r in here if r["method"] == "least-power"]
    assert all(a["sum_cost"] >= b["sum_cost"] - 1e-9 for a, b in zip(fl, lp))


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_a_dask_client_gives_the_process_pools_frame(tmp_path) -> None:
    distributed = pytest.importorskip("distributed")
    grid = {"followers": [3, 4], "method": ["least-power", "far-first"]}
    api.register_method("far-first", far_first)
    try:
        pooled = api.sweep(grid, trials=2, workers=2, executor="process")
        with (
            distributed.LocalCluster(
                n_workers=2,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
            ) as cluster,
            distributed.Client(cluster) as client,
        ):
            on_dask = api.sweep(grid, trials=2, executor=client)
            assert client.status == "running"  # not closed by the sweep
    finally:
        api.unregister_method("far-first")
    pd.testing.assert_frame_equal(on_dask, pooled)
    assert set(on_dask["method"]) == {"least-power", "far-first"} and on_dask["success"].all()
