"""The notebook API: scenarios, runs, sweeps and plots in a few calls, without the app.

    >>> from polyform_gui import api
    >>> s = api.random_scenario(5, spread=150, seed=4)
    >>> run = api.simulate(s, method="minimum-time")
    >>> run                                  # doctest: +ELLIPSIS
    <Run minimum-time/heap: 5 followers, success in ... s, efficiency ... %>
    >>> frames = run.to_frames()             # pandas: followers, trajectory, events, metrics
    >>> df = api.sweep({"followers": [3, 4], "method": ["least-power", "greedy"]},
    ...                trials=2, workers=1)
    >>> len(df)
    8

Everything here is the same core the app and the ``polyform`` command run, so the same
scenario and seed give the same numbers in all three. DataFrames need pandas
(``pip install 'polyform-sim[frames]'``) and plots matplotlib; neither needs Qt.

Every refusal of bad input is a `PolyformError` (and a `ValueError`): `ScenarioError` for
a scenario or one of its fields (an unknown method or solver too), `ExperimentError` for a
sweep's grid, `PluginError` for a user method, `ResultsError` for a results file,
`FormationError` for a formation that cannot be set up (a vertex off the arena, on the
leader or on an obstacle).
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import types
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from dataclasses import replace
from multiprocessing.context import SpawnContext, SpawnProcess
from pathlib import Path
from typing import TYPE_CHECKING, Any, Union, cast

import numpy as np

from . import samples as _samples
from .core import experiments as _ex
from .core import plugins as _plugins
from .core import scenario as _sc
from .core.choices import SOLVERS
from .core.errors import (
    ExperimentError,
    FormationError,
    PluginError,
    PolyformError,
    ResultsError,
    ScenarioError,
)
from .core.frames import RunFrames, experiment_frame
from .core.frames import run_frames as _run_frames
from .core.run import Metrics, Run
from .core.scenario import Pose, Scenario

if TYPE_CHECKING:
    import pandas as pd
    from distributed import Client
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .core.results import Results

__all__ = [
    "ExperimentError",
    "FormationError",
    "Metrics",
    "PluginError",
    "PolyformError",
    "Pose",
    "ResultsError",
    "Run",
    "RunFrames",
    "Scenario",
    "ScenarioError",
    "copy_samples",
    "default_scenario",
    "default_workers",
    "load_scenario",
    "make_scenario",
    "method_names",
    "plot_experiment",
    "plot_run",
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
    "unregister_method",
]

PoseLike = Pose | Sequence[float]
#: A seed as numpy's SPEC 7 takes it: an int, a `numpy.random.Generator` (its stream is
#: drawn from), or None (fresh entropy from the operating system).
SeedLike = int | np.random.Generator | None
#: What `sweep` runs on: None (the default pool), ``"process"``, ``"inline"``,
#: ``"dask-local"``, ``"dask://HOST:PORT"``, any `concurrent.futures.Executor`, or a
#: ``dask.distributed.Client``.
ExecutorLike = Union[str, Executor, "Client", None]  # noqa: UP007 - a name only typing knows
#: An experiment to plot: a CSV path, CSV text, checked `Results`, or a DataFrame.
ExperimentSource = Union[str, "os.PathLike[str]", "Results", "pd.DataFrame"]  # noqa: UP007

# Seeds drawn from a Generator (or from fresh entropy) fall in the range random layouts
# draw theirs from, so every seed a run records can be typed back in.
_DRAWN_SEED_LIMIT = 2**31 - 1


def _pose(p: PoseLike, field: str = "") -> Pose:
    if isinstance(p, Pose):
        return p
    if isinstance(p, str | bytes):
        raise ScenarioError(field, p, "a pose is (x, y) or (x, y, theta) of numbers")
    try:
        values = [float(v) for v in p]
    except (TypeError, ValueError, OverflowError):
        raise ScenarioError(field, p, "a pose is (x, y) or (x, y, theta) of numbers") from None
    if len(values) not in (2, 3):
        raise ScenarioError(field, list(p), "a pose is (x, y) or (x, y, theta)")
    return Pose(*values)


def _check_seed(seed: object, field: str) -> None:
    if seed is None or isinstance(seed, np.random.Generator):
        return
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ScenarioError(field, seed, "must be an int, a numpy Generator or None")


def _seed(seed: SeedLike, field: str) -> int:
    """An int seed from an int, a Generator (drawn from) or None (fresh entropy)."""
    _check_seed(seed, field)
    if isinstance(seed, int | np.integer):
        return int(seed)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng()
    return int(rng.integers(0, _DRAWN_SEED_LIMIT))


# --------------------------------------------------------------------------- scenarios


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read a scenario file, checked field by field.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.json``, ``.toml``, ``.yaml`` or ``.yml`` file (the format of
        ``polyform run``; any other suffix is read as JSON).

    Returns
    -------
    Scenario
        The scenario, validated.

    Raises
    ------
    ScenarioError
        When the file cannot be read or a field is wrong; the message names the file,
        the field's dotted path and the value.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> api.save_scenario(api.default_scenario(), folder / "five.toml")
    >>> api.load_scenario(folder / "five.toml") == api.default_scenario()
    True
    """
    return _sc.load(path)


def save_scenario(scenario: Scenario, path: str | os.PathLike[str]) -> None:
    """Write a scenario file in the format its suffix names, through a temporary name.

    Parameters
    ----------
    scenario : Scenario
        What to write (validated first).
    path : str or os.PathLike
        ``.json`` (the default for any other suffix), ``.toml``, ``.yaml`` or ``.yml``.

    Returns
    -------
    None

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "five.json"
    >>> api.save_scenario(api.default_scenario(), target)
    >>> target.read_text().startswith('{\\n  "format": "polyform-scenario"')
    True
    """
    _sc.save(scenario, path)


def sample(name: str) -> Scenario:
    """A bundled sample scenario by file name or stem.

    Parameters
    ----------
    name : str
        ``"occlusion"`` or ``"occlusion.json"``; `sample_scenarios` lists them.

    Returns
    -------
    Scenario

    Raises
    ------
    ValueError
        When there is no sample of that name (the message lists them).

    Examples
    --------
    >>> api.sample("occlusion").n_followers
    5
    """
    for _, path in _samples.sample_scenarios():
        if name in (path.name, path.stem):
            return _sc.load(path)
    names = ", ".join(p.stem for _, p in _samples.sample_scenarios())
    raise ValueError(f"no sample named {name!r} (there are {names})")


def sample_scenarios() -> list[tuple[str, Path]]:
    """The bundled sample scenarios.

    Returns
    -------
    list of (str, pathlib.Path)
        Each sample's title and file, by file name.

    Examples
    --------
    >>> title, path = api.sample_scenarios()[0]
    >>> path.suffix
    '.json'
    """
    return _samples.sample_scenarios()


def copy_samples(folder: str | os.PathLike[str]) -> list[Path]:
    """Copy the bundled samples into a folder (made if missing), to edit them.

    Parameters
    ----------
    folder : str or os.PathLike

    Returns
    -------
    list of pathlib.Path
        The files written.

    Examples
    --------
    >>> import tempfile
    >>> copied = api.copy_samples(tempfile.mkdtemp())
    >>> len(copied) == len(api.sample_scenarios())
    True
    """
    from .core.outputs import OutputError

    if not isinstance(folder, str | os.PathLike) or not os.fspath(folder).strip():
        raise OutputError(f"folder: a folder's path, not {folder!r}")
    return _samples.copy_samples(Path(folder))


def default_scenario() -> Scenario:
    """The built-in scenario: five followers scattered around a leader.

    Returns
    -------
    Scenario

    Examples
    --------
    >>> api.default_scenario()  # doctest: +ELLIPSIS
    <Scenario 'five followers': 5 followers, arena 500 x 500, least-power/heap, ...>
    """
    return _sc.default_scenario()


def make_scenario(
    leader: PoseLike,
    followers: Sequence[PoseLike],
    *,
    base: Scenario | None = None,
    **settings: Any,
) -> Scenario:
    """A scenario from poses and dotted-path settings.

    Parameters
    ----------
    leader : Pose or (x, y) or (x, y, theta)
        The leader's pose (theta in radians, anticlockwise from +x; default 0).
    followers : sequence of poses
        One pose per follower, in the same forms.
    base : Scenario, optional
        Where every other setting comes from (default: ``Scenario()``).
    **settings
        Fields by their dotted JSON path, ``method="minimum-time"``,
        ``**{"lidar.step_deg": 2}``.

    Returns
    -------
    Scenario
        Validated.

    Raises
    ------
    ScenarioError
        A bad pose, an unknown field (named by its whole path) or a bad value.

    Examples
    --------
    >>> s = api.make_scenario((250, 250), [(200, 200), (300, 210, 1.57)],
    ...                       method="minimum-time", **{"lidar.step_deg": 2})
    >>> s.n_followers, s.method, s.lidar.step_deg
    (2, 'minimum-time', 2.0)
    """
    if isinstance(followers, str | bytes) or not isinstance(followers, Iterable):
        raise ScenarioError("followers", followers, "must be a sequence of poses")
    s = replace(
        base or _sc.Scenario(),
        leader=_pose(leader, "leader"),
        followers=tuple(_pose(p, f"followers[{i}]") for i, p in enumerate(followers)),
    )
    # the settings first (an arena made larger for the poses, say), then every check
    return _sc.apply_overrides(s, settings) if settings else _sc.validate(s)


def random_scenario(
    followers: int | None = None,
    spread: float = 200.0,
    seed: SeedLike = 0,
    *,
    base: Scenario | None = None,
    n_followers: int | None = None,
) -> Scenario:
    """A random layout: a leader and its followers placed in a square.

    Parameters
    ----------
    followers : int
        How many followers (1-500).
    spread : float, default 200
        The side of the square, centred in the arena, the robots are drawn in.
    seed : int, numpy.random.Generator or None, default 0
        An int draws the same layout as ``polyform run --random N --spread S --seed K``;
        a Generator is drawn from (so one generator can make many layouts); None draws
        from fresh entropy. The scenario's own (sensor noise) seed is drawn too.
    base : Scenario, optional
        Every setting other than the robots (default: ``Scenario()``).
    n_followers : int, optional
        The former name of ``followers``; deprecated.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        When the robots cannot fit (the message says which limit).

    Examples
    --------
    >>> api.random_scenario(5, spread=150, seed=4) == api.random_scenario(5, 150, 4)
    True
    >>> import numpy as np
    >>> rng = np.random.default_rng(7)
    >>> a, b = api.random_scenario(3, seed=rng), api.random_scenario(3, seed=rng)
    >>> a.followers != b.followers
    True
    """
    if n_followers is not None:
        import warnings

        warnings.warn(
            "random_scenario(n_followers=...) is deprecated; use followers=...",
            DeprecationWarning,
            stacklevel=2,
        )
        if followers is not None:
            raise TypeError("random_scenario: give followers, not both it and n_followers")
        followers = n_followers
    if followers is None:
        raise TypeError("random_scenario: the number of followers is required")
    if isinstance(followers, bool) or not isinstance(followers, int | np.integer):
        raise ScenarioError("followers", followers, "must be a whole number of followers")
    if isinstance(spread, bool) or not isinstance(spread, int | float | np.integer | np.floating):
        raise ScenarioError("spread", spread, "must be a number")
    _check_seed(seed, "seed")
    if isinstance(seed, int | np.integer) and not 0 <= seed <= _sc.MAX_SEED:
        raise ScenarioError("seed", seed, f"must be in 0..{_sc.MAX_SEED}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    return _sc.random_scenario(int(followers), float(spread), rng, base=base)


# --------------------------------------------------------------------------- runs


def _check_choice(method: str | None, solver: str | None) -> None:
    if method is not None and method not in _plugins.method_names():
        raise ScenarioError(
            "method", method, f"is not a known method ({', '.join(_plugins.method_names())})"
        )
    if solver is not None and solver not in SOLVERS:
        raise ScenarioError("solver", solver, f"is not a known solver ({', '.join(SOLVERS)})")


def simulate(
    scenario: Scenario,
    method: str | None = None,
    *,
    solver: str | None = None,
    seed: SeedLike | None = None,
) -> Run:
    """Run the whole pipeline: scan, localise, assign, plan, execute.

    Parameters
    ----------
    scenario : Scenario
    method : str, optional
        An assignment method (`method_names`); default the scenario's.
    solver : {"heap", "exact"}, optional
        Default the scenario's.
    seed : int or numpy.random.Generator, optional
        The sensor-noise and wheel-slip seed. Default (None): the scenario's own
        ``seed``, so a scenario always gives the same run. A Generator is drawn from
        for an int seed, which the run's scenario records.

    Returns
    -------
    Run
        Everything the run made; ``repr`` is one line, ``run.metrics`` the summary,
        ``run.to_frames()`` its tables as DataFrames.

    Raises
    ------
    ScenarioError
        An unknown method or solver, or a scenario that cannot run.

    Examples
    --------
    >>> run = api.simulate(api.sample("occlusion"))
    >>> run.metrics.success, run.scenario.n_followers
    (True, 5)
    >>> api.simulate(api.default_scenario(), "bogus")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    polyform_gui.core.errors.ScenarioError: method: is not a known method (least-power, ...
    """
    from .core.simulation import heap_refusal
    from .core.simulation import simulate as _simulate

    if not isinstance(scenario, Scenario):
        raise ScenarioError(
            "scenario", type(scenario).__name__, "must be a Scenario (load_scenario, make_scenario)"
        )
    _check_choice(method, solver)
    why = heap_refusal(scenario.n_followers, method or scenario.method, solver)
    if why is not None:
        raise ScenarioError("solver", solver, f"{why}; use solver='exact'")
    if seed is not None:
        scenario = _sc.validate(replace(scenario, seed=_seed(seed, "seed")))
    return _simulate(scenario, method, solver=solver)


def run_frames(run: Run) -> RunFrames:
    """A run's tables as pandas DataFrames with fixed dtypes (``run.to_frames()``).

    Parameters
    ----------
    run : Run

    Returns
    -------
    RunFrames
        A dict of ``followers`` (the followers CSV), ``trajectory`` (one row per tick and
        robot, robot 0 the leader), ``events`` and ``metrics`` (one row). Times are
        rounded to the tick, as in the CSVs.

    Examples
    --------
    >>> frames = api.run_frames(api.simulate(api.sample("occlusion")))
    >>> sorted(frames)
    ['events', 'followers', 'metrics', 'trajectory']
    >>> str(frames["trajectory"]["robot"].dtype)
    'int64'
    """
    return _run_frames(run)


# --------------------------------------------------------------------------- methods


def register_method(name: str, func: Callable[[np.ndarray], Any]) -> None:
    """Add an assignment method in this process, as an installed plugin would.

    Parameters
    ----------
    name : str
        Its name for ``method=`` and sweep grids (not a built-in method's).
    func : callable
        ``func(cost) -> goal_of``: ``cost[i, g]`` is the distance from follower i+1 to
        vertex g; ``goal_of[i]`` is follower i+1's vertex.

    Returns
    -------
    None

    Notes
    -----
    `sweep` sends the methods its grid uses to its worker processes (by value, with
    cloudpickle), so a method defined in a notebook or a script works with any number
    of workers; one that cannot be pickled is refused before the sweep starts.

    Examples
    --------
    >>> api.register_method("reverse", lambda cost: list(range(len(cost)))[::-1])
    >>> api.simulate(api.sample("occlusion"), "reverse").method
    'reverse'
    >>> api.unregister_method("reverse")
    """
    _plugins.register_method(name, func)


def unregister_method(name: str) -> None:
    """Remove a method added with `register_method` (nothing if there is none).

    Parameters
    ----------
    name : str

    Returns
    -------
    None

    Examples
    --------
    >>> api.unregister_method("never-registered")
    """
    _plugins.unregister_method(name)


def method_names() -> tuple[str, ...]:
    """Every assignment method: the built-in ones, then plugins' and registered ones.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> api.method_names()[:3]
    ('least-power', 'minimum-time', 'cluster-matching')
    """
    return _plugins.method_names()


# --------------------------------------------------------------------------- sweeps


def default_workers() -> int:
    """The number of worker processes a sweep uses by default: one per core, as
    ``polyform experiment``.

    Returns
    -------
    int

    Examples
    --------
    >>> api.default_workers() == (os.cpu_count() or 1)
    True
    """
    return os.cpu_count() or 1


_MAIN_LOCK = threading.Lock()


@contextlib.contextmanager
def _main_hidden() -> Iterator[None]:
    """While a worker process starts, `__main__` is an empty module: a spawned child
    then does not run the caller's script again (which is what makes a script without
    an ``if __name__ == "__main__":`` guard start its sweep again in every worker). The
    workers need nothing of it: the trials are the package's functions, and methods
    registered in the caller travel by value (`_WithMethods`)."""
    with _MAIN_LOCK:
        main = sys.modules.get("__main__")
        sys.modules["__main__"] = types.ModuleType("__main__")
        try:
            yield
        finally:
            if main is not None:
                sys.modules["__main__"] = main


class _MainlessProcess(SpawnProcess):
    def start(self) -> None:
        with _main_hidden():
            super().start()


class _MainlessSpawn(SpawnContext):
    """The spawn context, its processes started without the caller's `__main__`."""

    Process = _MainlessProcess


def _mainless(executor: Executor) -> Executor:
    """Our own process pool starts its workers without the caller's script."""
    from concurrent.futures import ProcessPoolExecutor

    if isinstance(executor, ProcessPoolExecutor) and hasattr(executor, "_mp_context"):
        # the pool starts its processes lazily, from this context, at the first submits
        executor._mp_context = _MainlessSpawn()
    return executor


_carried: dict[str, tuple[bytes, int]] = {}  # in a worker: method name -> (its pickle, pid)


def _call_with_methods(
    blob: bytes, parent: int, fn: Callable[..., Any], *args: Any, **kwargs: Any
) -> Any:
    """In a worker: register the caller's methods (once per process), then run ``fn``."""
    if os.getpid() != parent:
        import pickle

        for name, func in cast(dict[str, Any], pickle.loads(blob)).items():
            if _carried.get(name, (b"", 0))[0] != blob:
                _plugins.register_method(name, func)
                _carried[name] = (blob, parent)
    return fn(*args, **kwargs)


class _WithMethods(Executor):
    """An executor that sends the methods registered in this process with every task."""

    def __init__(self, inner: Executor, blob: bytes) -> None:
        self._inner = inner
        self._blob = blob

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        return self._inner.submit(_call_with_methods, self._blob, os.getpid(), fn, *args, **kwargs)


def _registered_methods(exp: _ex.Experiment) -> dict[str, Callable[[np.ndarray], Any]]:
    """The methods of the sweep that exist only in this process (`register_method`)."""
    grid = dict(exp.grid)
    used = set(grid.get("method", (exp.base.method,)))
    return {name: f for name, f in _plugins._registered.items() if name in used}


def _carry_methods(exp: _ex.Experiment, executor: Executor) -> Executor:
    """``executor``, or one that carries the sweep's registered methods to its workers;
    a method that cannot travel is refused now, with the reason."""
    methods = _registered_methods(exp)
    if not methods or isinstance(executor, _ex.InlineExecutor | ThreadPoolExecutor):
        return executor  # the same process: the registry is already there
    try:
        import cloudpickle
    except ImportError:  # pragma: no cover - a dependency of the package
        raise PluginError(
            f"method {sorted(methods)[0]}: added with register_method, it can reach worker "
            "processes only with cloudpickle (pip install cloudpickle); or run with workers=1"
        ) from None
    try:
        blob: bytes = cloudpickle.dumps(methods)
    except Exception as exc:  # noqa: BLE001 - whatever stops the method from pickling
        names = ", ".join(sorted(methods))
        raise PluginError(
            f"method {names}: added with register_method, it cannot be sent to worker "
            f"processes ({type(exc).__name__}: {exc}); run with workers=1, or install it "
            f"as a plugin (entry point group {_plugins.GROUP})"
        ) from None
    return _WithMethods(executor, blob)


def _is_dask_client(obj: object) -> bool:
    return type(obj).__module__.split(".")[0] == "distributed" and hasattr(obj, "get_executor")


def _executor(
    executor: ExecutorLike, workers: int | None
) -> tuple[Executor, Callable[[], None], str]:
    """The executor to run on, how to close it (only what we opened), and its name."""
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1
    ):
        raise ExperimentError(f"workers: must be a whole number >= 1 (got {workers!r})")
    if executor is None or isinstance(executor, str):
        spec = executor
        n = workers or default_workers()
        if spec is None and n == 1:
            return _ex.InlineExecutor(), lambda: None, "inline"
        pool, close = _ex.make_executor(spec or "process", n)
        return _mainless(pool), close, spec or "process"
    if isinstance(executor, Executor):
        return executor, lambda: None, type(executor).__name__
    if _is_dask_client(executor):
        return cast(Executor, cast(Any, executor).get_executor()), lambda: None, "dask"
    raise ExperimentError(
        "executor: must be None, 'process', 'inline', 'dask-local', 'dask://HOST:PORT', "
        f"a concurrent.futures.Executor or a dask.distributed Client (got {executor!r})"
    )


def _grid(grid: Mapping[str, Sequence[Any]]) -> dict[str, Sequence[Any]]:
    """The grid with ``followers`` as the CSV's ``robots`` column (both names work)."""
    out = dict(grid)
    if "followers" in out:
        if "robots" in out:
            raise ExperimentError("followers: give followers or robots (the same), not both")
        out = {("robots" if k == "followers" else k): v for k, v in out.items()}
    for name, values in out.items():
        if isinstance(values, str | bytes) or not isinstance(values, Sequence | np.ndarray):
            raise ExperimentError(f"{name}: must be a list of values (got {values!r})")
    return {
        k: [v.item() if isinstance(v, np.generic) else v for v in vals] for k, vals in out.items()
    }


def sweep_rows(
    grid: Mapping[str, Sequence[Any]],
    trials: int = 20,
    seed: SeedLike = 1,
    *,
    base: Scenario | None = None,
    workers: int | None = None,
    executor: ExecutorLike = None,
    progress: bool = False,
    out: str | os.PathLike[str] | None = None,
) -> list[dict[str, Any]]:
    """Run a sweep (as ``polyform experiment``); its rows as dicts, sorted by key.

    Takes the arguments of `sweep`, which gives the same rows as a DataFrame.

    Returns
    -------
    list of dict
        One dict per row (configuration, ``trial``, ``seed``, then every metric), typed
        as `read_experiment` types the CSV (a value never measured is None).

    Examples
    --------
    >>> rows = api.sweep_rows({"followers": [3]}, trials=2, workers=1)
    >>> [(r["robots"], r["trial"], r["success"]) for r in rows]
    [(3, 0, True), (3, 1, True)]
    """
    exp = _ex.make_experiment(_grid(grid), trials, _seed(seed, "seed"), base)
    pool, close, _ = _executor(executor, workers)
    try:
        runner = _carry_methods(exp, pool)
        rows = _run(exp, runner, progress)
    finally:
        close()
    if out is not None:
        _ex.write_results(out, exp, rows)  # the CSV and its provenance file
    return _ex.read_csv(exp, _ex.rows_to_csv(exp, rows))


def _run(exp: _ex.Experiment, executor: Executor, progress: bool) -> list[dict[str, Any]]:
    from concurrent.futures.process import BrokenProcessPool

    from tqdm.auto import tqdm

    rows: list[dict[str, Any]] = []
    gen = _ex.run_experiment(exp, executor)
    try:
        with tqdm(total=exp.size, unit="trial", desc="sweep", disable=not progress) as bar:
            for prog in gen:
                rows.extend(prog.rows)
                bar.update(len(prog.rows))
    except BrokenProcessPool as exc:
        raise ExperimentError(
            "the executor's worker processes stopped before the sweep ended "
            f"({exc}); a process pool made by the caller from a script needs the script's "
            'work under if __name__ == "__main__": (executor=None and "process" do not)'
        ) from exc
    finally:
        gen.close()
    return rows


def sweep(
    grid: Mapping[str, Sequence[Any]],
    trials: int = 20,
    seed: SeedLike = 1,
    *,
    base: Scenario | None = None,
    workers: int | None = None,
    executor: ExecutorLike = None,
    progress: bool = False,
    out: str | os.PathLike[str] | None = None,
) -> pd.DataFrame:
    """Run a sweep, as ``polyform experiment``: a grid of settings x seeded trials.

    Parameters
    ----------
    grid : mapping of str to sequence
        Each swept field and its values: ``followers`` (the number of followers; the
        CSV column is ``robots``, a name the grid takes too), ``spread``, ``obstacles``,
        ``method``, ``solver``, or any scenario field by its dotted path
        (``lidar.step_deg``, ``robot.turn_radius``). Every trial of every method and
        setting has the same layout (paired trials).
    trials : int, default 20
        Seeded trials per configuration.
    seed : int, numpy.random.Generator or None, default 1
        The experiment's seed (an int; a Generator is drawn from, None draws from fresh
        entropy); the layouts come from it, and the provenance file records it.
    base : Scenario, optional
        Every setting the grid does not sweep (default: the built-in scenario).
    workers : int, optional
        Worker processes; default one per core (`default_workers`), as the command
        line. 1 runs in this process.
    executor : None, str, concurrent.futures.Executor or dask.distributed.Client
        None: a process pool of ``workers`` (this process when 1); ``"process"``,
        ``"inline"``, ``"dask-local"``, ``"dask://HOST:PORT"`` as ``--executor``; or any
        executor or Dask client of yours (not shut down here). Pools made here start
        their workers without re-running the calling script, so a script needs no
        ``if __name__ == "__main__":`` guard.
    progress : bool, default False
        Show a progress bar (tqdm: a widget in a notebook, text elsewhere).
    out : str or os.PathLike, optional
        Also write the CSV and its provenance file, byte for byte as the command would.

    Returns
    -------
    pandas.DataFrame
        One row per (configuration, trial), sorted by key, with the dtypes of
        `read_experiment`; the same whichever executor ran it.

    Raises
    ------
    ExperimentError
        A bad grid, trials, seed, workers or executor, before any trial runs.
    PluginError
        A method added with `register_method` that cannot be sent to the workers.

    Examples
    --------
    >>> df = api.sweep({"followers": [3, 4], "method": ["least-power", "greedy"]},
    ...                trials=2, workers=1)
    >>> df.groupby("method")["success"].mean().to_dict()
    {'greedy': 1.0, 'least-power': 1.0}
    """
    rows = sweep_rows(
        grid,
        trials,
        seed,
        base=base,
        workers=workers,
        executor=executor,
        progress=progress,
        out=out,
    )
    return experiment_frame(rows)


def read_experiment(path: str | os.PathLike[str]) -> pd.DataFrame:
    """An experiment CSV (``polyform experiment --out``) as a DataFrame.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV; its provenance file beside it, when there is one, is checked too.

    Returns
    -------
    pandas.DataFrame
        Fixed dtypes: grid columns by their values, ``trial``/``seed`` int64,
        ``success`` bool, ``failure`` text (``""`` on success), counts int64, the rest
        float64 (NaN where missing).

    Raises
    ------
    ResultsError
        A file that is not an experiment CSV of this version, naming the file and line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "s.csv"
    >>> df = api.sweep({"followers": [3]}, trials=2, workers=1, out=out)
    >>> api.read_experiment(out).equals(df)
    True
    """
    return experiment_frame(Path(path))


# --------------------------------------------------------------------------- plots


def _new_axes(figsize: tuple[float, float]) -> Axes:
    """Axes of a new figure: through pyplot when the caller uses it (a notebook shows
    it then), else a bare matplotlib Figure (no GUI backend, so never Qt)."""
    if "matplotlib.pyplot" in sys.modules or "ipykernel" in sys.modules:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=figsize)
    else:
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize)
    return fig.add_subplot()


def plot_run(
    run: Run,
    ax: Axes | None = None,
    time: float | None = None,
    *,
    paths: bool = True,
    goals: bool = True,
    legend: bool = False,
) -> Axes:
    """Draw a run with matplotlib: the arena, obstacles, paths, goals and robots.

    Parameters
    ----------
    run : Run
    ax : matplotlib.axes.Axes, optional
        Where to draw; default a new figure's.
    time : float, optional
        The moment shown (seconds): robots where they were then, paths up to then.
        Default the end of the run.
    paths : bool, default True
        Draw the paths driven (up to ``time``).
    goals : bool, default True
        Draw the formation's vertices (dashed circles, each follower's in its colour).
    legend : bool, default False
        Label the leader and followers.

    Returns
    -------
    matplotlib.axes.Axes

    Notes
    -----
    No Qt: the figure is a plain matplotlib one (pyplot's only when pyplot is already in
    use, as in a notebook). Colours are the app's.

    Examples
    --------
    >>> ax = api.plot_run(api.simulate(api.sample("occlusion")), time=1.0)
    >>> ax.get_title()
    'least-power: 5 followers at t = 1 s'
    >>> ax.figure.savefig(io.BytesIO(), format="png")
    """
    import math

    from matplotlib.patches import Circle, Polygon, Rectangle

    from .colours import GOAL, robot_hex
    from .core.display import short
    from .core.obstacles import CircleObstacle, PolygonObstacle, SegmentObstacle

    s = run.scenario
    r = s.robot.radius
    end = float(run.times[-1]) if len(run.times) else 0.0
    t = end if time is None else float(time)
    if not math.isfinite(t):
        raise ValueError(f"time: must be a finite number of seconds (got {time!r})")
    if ax is None:
        ax = _new_axes((5.0, 5.0 * s.arena.height / s.arena.width))
    ax.add_patch(Rectangle((0, 0), s.arena.width, s.arena.height, fill=False, ec="#444444", lw=1.2))
    for ob in s.obstacles:
        if isinstance(ob, CircleObstacle):
            ax.add_patch(Circle((ob.x, ob.y), ob.r, color="#c9ccd1", lw=0))
        elif isinstance(ob, PolygonObstacle):
            ax.add_patch(Polygon(list(ob.points), closed=True, color="#c9ccd1", lw=0))
        elif isinstance(ob, SegmentObstacle):
            ax.plot([ob.a[0], ob.b[0]], [ob.a[1], ob.b[1]], color="#8a8f96", lw=2.5)
    k_end = int(np.searchsorted(run.times, t, side="right"))
    poses = run.pose_at(t)
    goal_of = {f.robot: f.goal_index for f in run.followers}
    for k in range(run.trajectory.shape[1]):
        colour = robot_hex(k)
        if paths and k_end > 1:
            xy = run.trajectory[:k_end, k, :2]
            ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.2, alpha=0.7)
        if goals and k in goal_of:
            g = run.goals[goal_of[k]]
            ax.add_patch(Circle((g[0], g[1]), r, fill=False, ec=colour, ls="--", lw=0.9))
        x, y, th = (float(v) for v in poses[k])
        label = ("leader" if k == 0 else f"F{k}") if legend else None
        ax.add_patch(Circle((x, y), r, color=colour, alpha=0.9, label=label, lw=0))
        ax.plot([x, x + r * math.cos(th)], [y, y + r * math.sin(th)], color="white", lw=1.2)
    if goals and not goal_of and len(run.goals):
        ax.scatter(run.goals[:, 0], run.goals[:, 1], marker="x", color=GOAL)
    ax.set_aspect("equal")
    ax.set_xlim(0, s.arena.width)
    ax.set_ylim(0, s.arena.height)
    ax.set_title(f"{run.method}: {s.n_followers} followers at t = {short(t)} s")
    if legend:
        ax.legend(loc="upper right", fontsize="small")
    return ax


def plot_experiment(source: ExperimentSource, *, title: str = "") -> Figure:
    """Fig. 10-style panels of a sweep: success, completion time and efficiency.

    One row of panels per swept variable, one line per method, 95 % intervals (Wilson
    for success, Student-t for the means); what ``polyform figure`` draws.

    Parameters
    ----------
    source : str, os.PathLike, pandas.DataFrame or Results
        An experiment CSV's path, a DataFrame of `sweep` or `read_experiment`, or CSV
        text.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
        Save it with ``fig.savefig("sweep.pdf")``; no Qt.

    Examples
    --------
    >>> df = api.sweep({"followers": [3, 4]}, trials=2, workers=1)
    >>> fig = api.plot_experiment(df, title="two sizes")
    >>> len(fig.axes)
    3
    """
    from .figure import build_figure

    return build_figure(source, title)
