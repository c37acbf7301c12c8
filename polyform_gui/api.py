"""The notebook API: scenarios, runs and sweeps in a few calls, without the app.

    >>> from polyform_gui import api
    >>> s = api.random_scenario(5, spread=150, seed=4)
    >>> run = api.simulate(s, method="minimum-time")
    >>> run.metrics.success, round(run.metrics.completion_time, 2)   # doctest: +SKIP
    >>> frames = run.to_frames()          # pandas: followers, trajectory, events, metrics
    >>> df = api.sweep({"robots": [3, 5], "method": ["least-power", "greedy"]}, trials=4)

Everything here is the same core the app and the ``polyform`` command run, so the same
scenario and seed give the same numbers in all three. DataFrames need pandas
(``pip install 'polyform-sim[frames]'``); everything else does not.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from .core import experiments as _ex
from .core import scenario as _sc
from .core.frames import experiment_frame, run_frames
from .core.plugins import method_names, register_method
from .core.run import Run
from .core.scenario import Pose, Scenario, ScenarioError
from .core.simulation import simulate as _simulate
from .samples import copy_samples, sample_scenarios

__all__ = [
    "Pose",
    "Run",
    "Scenario",
    "ScenarioError",
    "copy_samples",
    "default_scenario",
    "load_scenario",
    "make_scenario",
    "method_names",
    "random_scenario",
    "read_experiment",
    "register_method",
    "run_frames",
    "sample",
    "sample_scenarios",
    "save_scenario",
    "simulate",
    "sweep",
    "sweep_rows",
]

PoseLike = Pose | Sequence[float]


def _pose(p: PoseLike) -> Pose:
    if isinstance(p, Pose):
        return p
    values = [float(v) for v in p]
    if len(values) not in (2, 3):
        raise ValueError(f"a pose is (x, y) or (x, y, theta) (got {list(p)!r})")
    return Pose(*values)


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """A scenario file (the format of ``polyform run``), checked field by field."""
    return _sc.load(path)


def save_scenario(scenario: Scenario, path: str | os.PathLike[str]) -> None:
    """Write a scenario file (through a temporary name)."""
    _sc.save(scenario, path)


def sample(name: str) -> Scenario:
    """A bundled sample by file name or stem: ``sample("occlusion")``."""
    for _, path in sample_scenarios():
        if name in (path.name, path.stem):
            return _sc.load(path)
    names = ", ".join(p.stem for _, p in sample_scenarios())
    raise ValueError(f"no sample named {name!r} (there are {names})")


def default_scenario() -> Scenario:
    """The built-in five-follower scenario."""
    return _sc.default_scenario()


def make_scenario(
    leader: PoseLike,
    followers: Iterable[PoseLike],
    *,
    base: Scenario | None = None,
    **settings: Any,
) -> Scenario:
    """A scenario from poses (``(x, y)`` or ``(x, y, theta)``) and dotted-path settings.

    ``make_scenario((250, 250), [(200, 200), (300, 210, 1.57)], method="minimum-time",
    **{"lidar.step_deg": 2})``; unknown or bad settings raise `ScenarioError`.
    """
    s = replace(
        base or _sc.Scenario(),
        leader=_pose(leader),
        followers=tuple(_pose(p) for p in followers),
    )
    s = _sc.validate(s)
    return _sc.apply_overrides(s, settings) if settings else s


def random_scenario(
    n_followers: int,
    spread: float = 200.0,
    seed: int = 0,
    *,
    base: Scenario | None = None,
) -> Scenario:
    """A random layout of ``n_followers`` in a ``spread``-sided square, drawn from ``seed``
    (the same layout ``polyform run --random N --spread S --seed K`` draws)."""
    return _sc.random_scenario(n_followers, spread, np.random.default_rng(seed), base=base)


def simulate(
    scenario: Scenario,
    method: str | None = None,
    *,
    solver: str | None = None,
    seed: int | None = None,
) -> Run:
    """Run the whole pipeline; ``seed`` (sensor noise) defaults to the scenario's."""
    if seed is not None:
        scenario = replace(scenario, seed=seed)
    return _simulate(scenario, method, solver=solver)


def sweep_rows(
    grid: Mapping[str, Sequence[Any]],
    trials: int = 20,
    seed: int = 1,
    *,
    base: Scenario | None = None,
    workers: int | None = 1,
    out: str | os.PathLike[str] | None = None,
) -> list[dict[str, Any]]:
    """Run a sweep (as ``polyform experiment``); its rows, sorted by key.

    ``grid`` maps ``robots``, ``spread``, ``method``, ``solver`` or any dotted scenario
    field to its values. ``workers=1`` runs in this process (methods added with
    `register_method` work only there), more uses a process pool (installed plugins work
    everywhere). ``out`` also writes the CSV and its provenance file, byte for byte as
    the command would.
    """
    exp = _ex.make_experiment(grid, trials, seed, base)
    executor: Executor
    if workers == 1:
        executor, close = _ex.InlineExecutor(), (lambda: None)
    else:
        executor, close = _ex.make_executor(None, workers)
    try:
        rows = [r for p in _ex.run_experiment(exp, executor) for r in p.rows]
    finally:
        close()
    if out is not None:
        _ex.write_results(out, exp, rows)  # the CSV and its provenance file
    return _ex.read_csv(exp, _ex.rows_to_csv(exp, rows))


def sweep(
    grid: Mapping[str, Sequence[Any]],
    trials: int = 20,
    seed: int = 1,
    *,
    base: Scenario | None = None,
    workers: int | None = 1,
    out: str | os.PathLike[str] | None = None,
) -> Any:
    """`sweep_rows` as a pandas DataFrame with the dtypes of `read_experiment`."""
    return experiment_frame(sweep_rows(grid, trials, seed, base=base, workers=workers, out=out))


def read_experiment(path: str | os.PathLike[str]) -> Any:
    """An experiment CSV (``polyform experiment --out``) as a DataFrame with fixed dtypes:
    grid columns by their values, ``trial``/``seed`` int64, ``success`` bool, ``failure``
    text (``""`` on success), counts int64, the rest float64 (NaN where missing)."""
    return experiment_frame(Path(path))
