"""Sweeps: a grid over scenario fields x seeded trials, on any executor (Fig. 10 and more).

An `Experiment` is a grid (field -> values) and a number of trials. Every trial's layout
comes from a seed derived from (experiment seed, robots, spread, trial index) only, so all
methods, LIDAR steps and other settings of one trial are compared on the *same* robots
(paired trials; the differences between methods are then not sampling noise). A row is
keyed by (configuration, trial) and holds the configuration, the seed and the run's
metrics; any row can be re-run alone (`run_trial`) and gives the same numbers.

`run_experiment` is a generator that yields `Progress` items as rows finish on an
in-process executor, a process pool, or a Dask cluster; closing it cancels what has not
started. `write_csv` writes the rows sorted by key, so the file is the same bytes whatever
ran them and in whatever order they finished.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import signal
import threading
import time
import zlib
from collections.abc import Callable, Generator, Iterable, Mapping, Sequence
from concurrent.futures import (
    FIRST_COMPLETED,
    BrokenExecutor,
    Executor,
    Future,
    ProcessPoolExecutor,
    wait,
)
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from . import outputs, results
from .assignment import HEAP_LIMIT
from .choices import METHODS
from .errors import ExperimentError, PluginError
from .obstacles import MAX_OBSTACLES
from .plugins import is_plugin, method_names
from .scenario import (
    MAX_SEED,
    SOLVERS,
    Scenario,
    ScenarioError,
    apply_overrides,
    default_scenario,
    obstacle_rng,
    random_scenario,
    with_random_obstacles,
)

LAYOUT_FIELDS = ("robots", "spread")
#: The grid field of random obstacles: K per trial (`scenario.with_random_obstacles`),
#: drawn from the trial's layout seed, so every K of one trial has the same robots.
OBSTACLE_FIELD = "obstacles"
RUN_FIELDS = ("method", "solver")
METRIC_COLUMNS = results.METRIC_COLUMNS
KEY_COLUMNS = results.KEY_COLUMNS

Row = dict[str, Any]


class SweepError(RuntimeError):
    """A sweep that stopped part way: a trial raised, or a worker process died. The
    message is one line naming the trial; the rows yielded before it are complete."""


class TrialError(SweepError):
    """A trial raised something that is not a result (a bug, not a failed run)."""

    def __init__(self, message: str, detail: str = "") -> None:
        super().__init__(message)
        self.detail = detail  # the trial's traceback, for the debug log

    def __reduce__(self) -> tuple[Any, ...]:  # whole across a process boundary
        """Pickle whole (message and detail) across a process boundary."""
        return (TrialError, (str(self), self.detail))


class WorkerLost(SweepError):
    """A worker process of the pool died (killed, or a trial ended its process)."""


@dataclass(frozen=True)
class Experiment:
    """A grid over scenario fields x ``trials`` seeded trials.

    ``grid`` maps a field to its values: ``robots`` (followers), ``spread``,
    ``obstacles`` (random obstacles per trial), ``method``, ``solver``, or any scenario
    field by its dotted JSON path (``lidar.step_deg``,
    ``lidar.noise_frac``, ``estimator``, ``robot.turn_radius`` ...).
    """

    grid: tuple[tuple[str, tuple[Any, ...]], ...]
    trials: int = 200
    seed: int = 1
    base: Scenario = field(default_factory=default_scenario)

    @property
    def columns(self) -> tuple[str, ...]:
        """The grid's varied settings, in the CSV's column order."""
        return tuple(name for name, _ in self.grid)

    def configurations(self) -> list[tuple[tuple[str, Any], ...]]:
        """Every combination of the grid's values, as (name, value) pairs, in sweep order."""
        names = self.columns
        values = [vals for _, vals in self.grid]
        out = []
        for combo in _product(values):
            out.append(tuple(zip(names, combo)))
        return out

    def row_keys(self) -> list[tuple[tuple[tuple[str, Any], ...], int]]:
        """(configuration, trial) of every row the sweep makes, in order."""
        return [(c, t) for c in self.configurations() for t in range(self.trials)]

    @property
    def size(self) -> int:
        """Rows in the whole sweep: configurations times trials."""
        return len(self.configurations()) * self.trials


def _product(values: Sequence[Sequence[Any]]) -> Iterable[tuple[Any, ...]]:
    if not values:
        yield ()
        return
    for head in values[0]:
        for rest in _product(values[1:]):
            yield (head, *rest)


def make_experiment(
    grid: Mapping[str, Sequence[Any]],
    trials: int = 200,
    seed: int = 1,
    base: Scenario | None = None,
) -> Experiment:
    """Build and check an experiment; every problem raises `ExperimentError` up front."""
    if base is not None and not isinstance(base, Scenario):
        raise ExperimentError(f"base: must be a Scenario or None (got {type(base).__name__})")
    base = base or default_scenario()
    if isinstance(trials, bool) or not isinstance(trials, int | np.integer):
        raise ExperimentError(f"trials: must be a whole number (got {trials!r})")
    if trials < 1:
        raise ExperimentError(f"trials: must be at least 1 (got {trials})")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ExperimentError(f"seed: must be a whole number (got {seed!r})")
    if not 0 <= seed <= MAX_SEED:
        raise ExperimentError(f"seed: must be in 0..{MAX_SEED} (got {seed})")
    items: list[tuple[str, tuple[Any, ...]]] = []
    for name, vals in grid.items():
        vals = tuple(vals)
        if not vals:
            raise ExperimentError(f"{name}: empty list of values")
        if len(set(map(repr, vals))) != len(vals):
            raise ExperimentError(f"{name}: repeated values in {list(vals)}")
        items.append((name, vals))
    grid_d = dict(items)
    for name in LAYOUT_FIELDS:
        if name not in grid_d:
            default = 5 if name == "robots" else 200.0
            items.insert(LAYOUT_FIELDS.index(name), (name, (default,)))
    exp = Experiment(grid=tuple(items), trials=int(trials), seed=int(seed), base=base)
    _check(exp)
    return exp


# Scenario fields a trial's layout overwrites: sweeping them would vary nothing.
_LAYOUT_OWNED = ("leader", "followers", "seed", "name")


#: Rows per sweep (configurations x trials): the row keys and rows are held in memory.
MAX_ROWS = 1_000_000


def _check(exp: Experiment) -> None:
    configs = math.prod(len(vals) for _, vals in exp.grid)
    if configs * exp.trials > MAX_ROWS:
        raise ExperimentError(
            f"trials: {configs} configurations x {exp.trials} trials is "
            f"{configs * exp.trials} rows; at most {MAX_ROWS:,} are allowed"
        )
    for name, _ in exp.grid:
        if name in KEY_COLUMNS or name in METRIC_COLUMNS:
            raise ExperimentError(f"{name}: is a result column, not a field that can be swept")
        if name.split(".")[0] in _LAYOUT_OWNED:
            raise ExperimentError(
                f"{name}: every trial draws its own layout and seed, so it cannot be swept"
            )
    for name, vals in exp.grid:
        if name == "robots":
            for v in vals:
                if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                    raise ExperimentError(f"robots: {v!r} is not a number of followers (>= 1)")
        elif name == "spread":
            for v in vals:
                if not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
                    raise ExperimentError(f"spread: {v!r} must be a positive number")
        elif name == "method":
            for v in vals:
                # a plugin is imported only when its name is asked for
                if not isinstance(v, str) or (v not in METHODS and not is_plugin(v)):
                    raise ExperimentError(f"method: unknown {v!r} ({', '.join(method_names())})")
        elif name == "solver":
            for v in vals:
                if v not in SOLVERS:
                    raise ExperimentError(f"solver: unknown {v!r} ({', '.join(SOLVERS)})")
        elif name == OBSTACLE_FIELD:
            for v in vals:
                if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= MAX_OBSTACLES:
                    raise ExperimentError(
                        f"obstacles: {v!r} is not a number of obstacles (0..{MAX_OBSTACLES})"
                    )
        else:
            for v in vals:
                try:
                    apply_overrides(exp.base, {name: v})
                except ScenarioError as err:
                    raise ExperimentError(str(err)) from None
    grid = dict(exp.grid)
    solvers = grid.get("solver", (exp.base.solver,))
    methods = grid.get("method", (exp.base.method,))
    heap_methods = {"least-power", "minimum-time"} & set(methods)
    if "heap" in solvers and heap_methods:
        too_many = [n for n in grid["robots"] if n > HEAP_LIMIT]
        if too_many:
            raise ExperimentError(
                f"robots: {too_many[0]} followers is above the Heap limit ({HEAP_LIMIT}); "
                "use --solver exact"
            )
    # One layout per (robots, spread) must be possible: try trial 0 of each.
    for n in grid["robots"]:
        for spread in grid["spread"]:
            try:
                random_scenario(n, float(spread), np.random.default_rng(0), base=exp.base)
            except ScenarioError as err:
                raise ExperimentError(f"robots {n}, spread {spread:g}: {err}") from None


def trial_seed(seed: int, robots: int, spread: float, trial: int) -> int:
    """The layout seed of one trial: the same for every method and setting (paired)."""
    tag = zlib.crc32(f"robots={robots};spread={float(spread)!r}".encode())
    ss = np.random.SeedSequence([seed, tag, trial])
    return int(ss.generate_state(1, dtype=np.uint32)[0])


def trial_scenario(
    base: Scenario, config: tuple[tuple[str, Any], ...], trial: int, seed: int
) -> tuple[Scenario, int]:
    """The scenario of one row (and its layout seed); also what the GUI opens for a row."""
    cfg = dict(config)
    own = (*LAYOUT_FIELDS, *RUN_FIELDS, OBSTACLE_FIELD)
    overrides = {k: v for k, v in cfg.items() if k not in own}
    s = apply_overrides(base, overrides) if overrides else base
    ts = trial_seed(seed, int(cfg["robots"]), float(cfg["spread"]), trial)
    if OBSTACLE_FIELD in cfg:
        s = replace(s, obstacles=())  # the trial's own field replaces the base's
    s = random_scenario(int(cfg["robots"]), float(cfg["spread"]), np.random.default_rng(ts), base=s)
    if OBSTACLE_FIELD in cfg:
        k = int(cfg[OBSTACLE_FIELD])
        s = with_random_obstacles(s, k, obstacle_rng(ts), float(cfg["spread"]))
    s = replace(
        s,
        method=cfg.get("method", s.method),
        solver=cfg.get("solver", s.solver),
        name=f"trial {trial} of " + ", ".join(f"{k}={v}" for k, v in config),
    )
    return s, ts


def run_trial(base: Scenario, config: tuple[tuple[str, Any], ...], trial: int, seed: int) -> Row:
    """One row: the configuration, trial, seed and the run's metrics."""
    from .formation import FormationError
    from .report import metrics_dict
    from .simulation import simulate

    cfg = dict(config)
    row: Row = dict(config)
    row["trial"] = trial
    row["seed"] = trial_seed(seed, int(cfg["robots"]), float(cfg["spread"]), trial)
    try:
        s, _ = trial_scenario(base, config, trial, seed)
        run = simulate(s)
    except PluginError as exc:  # a user method's failure is this trial's result
        row.update(failed_metrics(str(exc)))
        return row
    except (ScenarioError, FormationError) as exc:
        # A trial that cannot be set up (its layout does not fit, its formation leaves
        # the arena) is a failed row with its reason, never the end of the sweep.
        row.update(failed_metrics(f"cannot set up: {exc}"))
        return row
    row.update(metrics_dict(run))
    return row


def failed_metrics(reason: str) -> dict[str, Any]:
    """The metrics of a trial that never ran: failed, with its reason; nothing measured
    (empty cells), efficiency 0 as for any failed run, every count 0."""
    out: dict[str, Any] = dict.fromkeys(METRIC_COLUMNS)
    out.update(success=False, failure=reason.replace("\n", " "), efficiency=0.0)
    out.update(dict.fromkeys(results.INT_COLUMNS, 0))  # counts: nothing happened
    return out


def warm_up() -> int:
    """Import the whole pipeline in a worker (spawned workers start empty); its pid."""
    from . import simulation  # noqa: F401

    return os.getpid()


def describe_trial(config: tuple[tuple[str, Any], ...], trial: int) -> str:
    """``trial 3 of robots=5, spread=150.0, method=greedy``: how messages name a row."""
    return f"trial {trial} of " + ", ".join(f"{k}={v}" for k, v in config)


def _run_batch(
    base: Scenario,
    batch: list[tuple[tuple[tuple[str, Any], ...], int]],
    seed: int,
    keys: Sequence[int] = (),
) -> list[Row]:
    """The rows of ``batch``; ``keys`` (the rows' indexes in `Experiment.row_keys`) are
    posted to this worker's slot as each trial starts, so the sweep can name the trial a
    dead worker was running (`SweepPool.casualties`)."""
    rows = []
    try:
        for k, (c, t) in enumerate(batch):
            _post(keys[k] if k < len(keys) else -1)
            try:
                rows.append(run_trial(base, c, t, seed))
            except (Exception, SystemExit) as exc:  # noqa: BLE001 - named, not fatal here
                import traceback

                raise TrialError(
                    f"{describe_trial(c, t)} raised {type(exc).__name__}: {exc}",
                    "".join(traceback.format_exception(exc)),
                ) from None
    finally:
        _post(-1)
    return rows


def row_key(row: Mapping[str, Any], columns: Sequence[str]) -> tuple[Any, ...]:
    """The key of a result row: its grid values as text, then its trial number."""
    return (*(str(row[c]) for c in columns), int(row["trial"]))


@dataclass(frozen=True)
class Progress:
    """What the runner reports each time a batch of rows finishes."""

    rows: list[Row]
    done: int
    total: int


class InlineExecutor(Executor):
    """Runs each task when submitted, in this process (``--workers 1``'s cheap cousin)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        """Run ``fn`` now, in this process; a future already done (result or exception)."""
        fut: Future[Any] = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller via the future
            fut.set_exception(exc)
        return fut


def run_experiment(
    exp: Experiment,
    executor: Executor | None = None,
    *,
    skip: set[tuple[Any, ...]] | None = None,
    batch_size: int = 8,
    max_pending: int | None = None,
    poll: float | None = None,
    retries: int = 3,
) -> Generator[Progress, None, None]:
    """Run every (configuration, trial) not in ``skip`` (keys as `row_key` makes them).

    Yields a `Progress` with the rows of each finished batch. With ``poll`` (seconds) it
    also yields a `Progress` with no rows whenever that long passes with no batch done, so
    a caller that stops at yields (the GUI's worker) can be cancelled while a slow batch
    runs. Closing the generator (``gen.close()``, or a cancelled GUI worker) cancels the
    batches not started and waits for none of them; the rows already yielded are complete.
    A batch whose worker was lost (a Dask worker that died or left, `lost_worker`) is
    submitted again, up to ``retries`` times; any other error ends the sweep: a trial that
    raises (not a failed run: a bug) as `TrialError`, a process of a pool that died (killed,
    or a trial that ended its process) as `WorkerLost`, each one line naming the trial.
    """
    executor = executor or InlineExecutor()
    skip = skip or set()
    keyed = [
        (k, (c, t))
        for k, (c, t) in enumerate(exp.row_keys())
        if (*(str(v) for _, v in c), t) not in skip
    ]
    todo = [ct for _, ct in keyed]
    index = [k for k, _ in keyed]
    total = len(todo)
    starts = range(0, len(todo), batch_size)
    batches = [(todo[i : i + batch_size], index[i : i + batch_size]) for i in starts]
    limit = max_pending or max(4, 4 * (os.cpu_count() or 1))
    pending: set[Future[Any]] = set()
    Job = tuple[list[tuple[tuple[tuple[str, Any], ...], int]], list[int]]
    batch_of: dict[Future[Any], tuple[Job, int]] = {}
    done = 0
    queue: list[tuple[Job, int]] = [(b, 0) for b in reversed(batches)]
    try:
        while queue or pending:
            while queue and len(pending) < limit:
                (batch, keys), attempt = queue.pop()
                fut = executor.submit(_run_batch, exp.base, batch, exp.seed, keys)
                batch_of[fut] = ((batch, keys), attempt)
                pending.add(fut)
            finished, pending = wait(pending, timeout=poll, return_when=FIRST_COMPLETED)
            if not finished:
                yield Progress(rows=[], done=done, total=total)
            failure: BaseException | None = None
            for fut in finished:  # every finished batch's rows first, then the failure
                job, attempt = batch_of.pop(fut)
                try:
                    rows = fut.result()
                except BrokenExecutor:
                    # A process of the pool died, and the pool with it.
                    failure = failure or WorkerLost(_loss(exp, executor, job[1]))
                    continue
                except Exception as exc:
                    if lost_worker(exc) and attempt < retries:
                        queue.append((job, attempt + 1))  # run it again, elsewhere
                        continue
                    failure = failure or exc
                    continue
                done += len(rows)
                yield Progress(rows=rows, done=done, total=total)
            if failure is not None:
                raise failure
    finally:
        for fut in pending:
            fut.cancel()


def _loss(exp: Experiment, executor: Executor, batch_keys: Sequence[int]) -> str:
    """One line on a broken process pool: which worker died, how, running which trial."""
    keys = exp.row_keys()

    def name(k: int) -> str:
        return describe_trial(*keys[k]) if 0 <= k < len(keys) else "no trial"

    if isinstance(executor, SweepPool):
        lost = executor.casualties()
        if lost:
            return "; ".join(
                f"worker process {pid} {_how(code)} while it ran {name(k)}"
                if k >= 0
                else f"worker process {pid} {_how(code)} between trials"
                for pid, code, k in lost
            )
    if batch_keys:
        return f"a worker process died while it ran one of {name(batch_keys[0])} and its batch"
    return "a worker process died"


def _how(code: int | None) -> str:
    if code is None:
        return "died"
    if code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with code {code}"


#: Exceptions that mean "the worker running this task went away", not "the task failed".
_LOST_WORKER = {
    ("distributed.scheduler", "KilledWorker"),
    ("distributed.comm.core", "CommClosedError"),
    ("distributed.client", "FutureCancelledError"),
    ("concurrent.futures._base", "CancelledError"),
    ("asyncio.exceptions", "CancelledError"),
}


def lost_worker(exc: BaseException) -> bool:
    """True when ``exc`` says a worker was lost (Dask's KilledWorker, a closed comm, a
    future cancelled under it) rather than that the trial itself raised."""
    return any((type(e).__module__, type(e).__name__) in _LOST_WORKER for e in _chain(exc))


def _chain(exc: BaseException) -> Iterable[BaseException]:
    cur: BaseException | None = exc
    seen = 0
    while cur is not None and seen < 10:
        yield cur
        cur = cur.__cause__ or cur.__context__
        seen += 1


def csv_columns(exp: Experiment) -> tuple[str, ...]:
    """The experiment CSV's header: the grid's columns, the trial keys, the metrics."""
    return (*exp.columns, *KEY_COLUMNS, *METRIC_COLUMNS)


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def rows_to_csv(exp: Experiment, rows: Iterable[Row]) -> str:
    """The CSV text of ``rows``, sorted by key (configuration in grid order, then trial)."""
    cols = csv_columns(exp)
    order = {c: i for i, c in enumerate(exp.configurations())}

    def key(row: Row) -> tuple[int, int]:
        cfg = tuple((name, _typed(name, row[name], exp)) for name in exp.columns)
        return (order[cfg], int(row["trial"]))

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for row in sorted(rows, key=key):
        w.writerow([_cell(row.get(c)) for c in cols])
    return buf.getvalue()


def _typed(name: str, value: Any, exp: Experiment) -> Any:
    """A grid value as the grid holds it (CSV cells come back as strings)."""
    for v in dict(exp.grid)[name]:
        if v == value or _cell(v) == str(value) or str(v) == str(value):
            return v
    raise ExperimentError(f"{name}: value {value!r} is not in this experiment's grid")


def provenance(exp: Experiment, rows: int = 0) -> dict[str, Any]:
    """The record that says which experiment made a CSV (see `polyform_gui.core.results`)."""
    from .scenario import to_dict

    return results.provenance_record(
        seed=exp.seed,
        trials=exp.trials,
        grid={name: list(vals) for name, vals in exp.grid},
        base_sha256=results.scenario_digest(to_dict(exp.base)),
        rows=rows,
    )


def provenance_json(exp: Experiment, rows: int = 0) -> str:
    """The provenance record (`provenance`) of a sweep of ``rows`` rows, as JSON text."""
    return json.dumps(provenance(exp, rows), indent=2) + "\n"


def write_results(path: str | os.PathLike[str], exp: Experiment, rows: Sequence[Row]) -> None:
    """The CSV and its provenance file, both or neither (`outputs.write_all`)."""
    targets = outputs.check_all([("", path), ("", results.provenance_path(path))])
    outputs.write_all(
        [(targets[0], rows_to_csv(exp, rows)), (targets[1], provenance_json(exp, len(rows)))]
    )


def read_csv(
    exp: Experiment,
    text: str,
    *,
    found: Mapping[str, Any] | None = None,
    source: str = "",
    drop_cut_last_line: bool = False,
) -> list[Row]:
    """Rows of a CSV this experiment wrote (for ``--resume``), checked cell by cell.

    ``found`` is the CSV's provenance record: when it belongs to another experiment
    (another seed, base scenario, program version or grid fields) the CSV is refused,
    saying what differs, and so it is when this experiment is smaller (fewer trials, a
    grid value fewer: `narrower`), since its rows would be lost: a resume only adds rows.
    A row outside this grid or these trials, or whose layout seed is not this
    experiment's, is refused.
    """
    where = f"{source}: " if source else ""
    if found is not None:
        diff = results.differences(found, provenance(exp))
        if diff:
            raise ExperimentError(f"resume: {where}is from another experiment ({'; '.join(diff)})")
        lost = narrower(found, exp)
        if lost:
            raise ExperimentError(
                f"resume: {where}holds rows this sweep would drop ({'; '.join(lost)}); "
                "a resume only adds rows: ask for at least its grid and trials, "
                "or write to another --out"
            )
    parsed = results.parse(
        text, source, provenance=found, drop_cut_last_line=drop_cut_last_line, complete=True
    )
    if parsed.config_columns != exp.columns:
        raise ExperimentError(
            f"resume: {where}its grid columns ({', '.join(parsed.config_columns)}) are not "
            f"this experiment's ({', '.join(exp.columns)})"
        )
    grid = dict(exp.grid)
    rows = []
    for rec in parsed.rows:
        row: Row = {}
        for name in exp.columns:
            match = [v for v in grid[name] if results.same_value(v, rec[name])]
            if not match:
                raise ExperimentError(
                    f"resume: {where}a row has {name} {rec[name]!r}, which this sweep's grid "
                    f"({', '.join(map(str, grid[name]))}) does not hold; a resume only adds rows"
                )
            row[name] = match[0]
        if rec["trial"] >= exp.trials:
            raise ExperimentError(
                f"resume: {where}a row has trial {rec['trial']}, beyond this sweep's "
                f"{exp.trials} trials; a resume only adds rows"
            )
        want = trial_seed(exp.seed, int(row["robots"]), float(row["spread"]), rec["trial"])
        if rec["seed"] != want:
            raise ExperimentError(
                f"resume: {where}trial {rec['trial']} of "
                f"{', '.join(f'{k}={row[k]}' for k in exp.columns)} has layout seed "
                f"{rec['seed']}, not this experiment's {want} (made with another --seed?)"
            )
        row.update({k: rec[k] for k in (*KEY_COLUMNS, *METRIC_COLUMNS)})
        rows.append(row)
    return rows


def narrower(found: Mapping[str, Any], exp: Experiment) -> list[str]:
    """What a CSV's provenance record holds that ``exp`` does not: fewer trials, or grid
    values it lacks (each a phrase, e.g. ``trials 3 there, 2 here``); empty when ``exp``
    has every row of the record's experiment."""
    out = []
    trials = found.get("trials")
    if isinstance(trials, int) and trials > exp.trials:
        out.append(f"trials {trials} there, {exp.trials} here")
    grid = dict(exp.grid)
    for name, vals in (found.get("grid") or {}).items():
        mine = grid.get(name, ())
        gone = [v for v in vals if not any(results.same_value(v, m) for m in mine)]
        if gone:
            out.append(
                f"{name} {','.join(map(str, gone))} there, not among this sweep's "
                f"{','.join(map(str, mine))}"
            )
    return out


def done_keys(exp: Experiment, rows: Iterable[Row]) -> set[tuple[Any, ...]]:
    """The `row_key` of every row in ``rows`` (what a resumed sweep skips)."""
    return {(*(str(r[c]) for c in exp.columns), int(r["trial"])) for r in rows}


class SweepLock:
    """``OUT.lock`` held while a sweep writes ``OUT``: a second sweep on the same ``--out``
    is refused, naming the process that holds it. The lock is an advisory ``flock`` on the
    file, so a sweep that was killed leaves no stale lock (the file may stay; it is free)."""

    def __init__(self, out: str | os.PathLike[str]) -> None:
        self.path = f"{os.fspath(out)}.lock"
        self._fd: int | None = None

    def __enter__(self) -> SweepLock:
        """Take the lock (an exclusive ``flock`` on POSIX), or refuse: another sweep writes here."""
        fcntl: Any
        try:
            import fcntl
        except ImportError:  # not POSIX: an exclusive create is the lock
            fcntl = None
        while True:
            try:
                flags = os.O_RDWR | os.O_CREAT | (0 if fcntl else os.O_EXCL)
                fd = os.open(self.path, flags, 0o644)
            except FileExistsError:
                raise ExperimentError(self._held()) from None
            except OSError as exc:
                raise ExperimentError(f"cannot lock {self.path}: {exc.strerror or exc}") from None
            if fcntl is None:
                break
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise ExperimentError(self._held()) from None
            # The holder before us may have removed the file after we opened it: only a
            # lock on the file that is still at the path counts.
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def _held(self) -> str:
        try:
            with open(self.path, encoding="utf-8", errors="replace") as fh:
                pid = fh.read(32).strip()
        except OSError:
            pid = ""
        who = f" (process {pid})" if pid.isdigit() else ""
        return (
            f"another sweep{who} is writing {self.path.removesuffix('.lock')}; "
            f"wait for it or remove {self.path} if no sweep is running"
        )

    def __exit__(self, *exc: object) -> None:
        """Release the lock and remove its file."""
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.path)
            os.close(self._fd)
            self._fd = None


# --------------------------------------------------------------------------- presets

_PAPER_METHODS = ("least-power", "minimum-time", "cluster-matching")

PRESETS: dict[str, dict[str, tuple[Any, ...]]] = {
    # Fig. 10(a): five followers, the three spreads, the three algorithms.
    "fig10a": {"robots": (5,), "spread": (100.0, 150.0, 200.0), "method": _PAPER_METHODS},
    # Fig. 10(b): the same with seven followers.
    "fig10b": {"robots": (7,), "spread": (100.0, 150.0, 200.0), "method": _PAPER_METHODS},
    # Fig. 10(c): the LIDAR's angular step, 3 to 7 followers, spread 200.
    "fig10c": {
        "robots": (3, 4, 5, 6, 7),
        "spread": (200.0,),
        "lidar.step_deg": (1.0, 2.0, 3.0),
        "method": _PAPER_METHODS,
    },
    # The paper's second parameter, the "scope" of the RP LIDAR (the furthest distance it
    # covers; lidar.max_range), which its Fig. 10 does not sweep: five followers, spread 200.
    "fig10d": {
        "robots": (5,),
        "spread": (200.0,),
        "lidar.max_range": (60.0, 100.0, 150.0, 200.0, 300.0),
        "method": _PAPER_METHODS,
    },
}


# --------------------------------------------------------------------------- summaries


def summarise(rows: Sequence[Row], by: Sequence[str]) -> list[dict[str, Any]]:
    """Per group of ``by`` values, in first-appearance order: trials, success % with its
    Wilson 95 % interval, completion time of the successful trials with its Student-t
    95 % interval, efficiency and total path (see `summary.group_summary`)."""
    from .summary import group_summary

    return group_summary(rows, by)


# --------------------------------------------------------------------------- executors

#: How often a worker process looks whether the process that started it is still there.
PARENT_POLL_SECONDS = 0.2

# In a worker of a SweepPool: (the pool's shared slots, this worker's slot index).
_slot: tuple[Any, int] | None = None


def _watch_parent(parent: int) -> None:
    """A worker's watchdog thread: end the process once its parent is gone.

    A worker blocks on its pool's task pipe, and it holds that pipe's write end itself, so
    a parent that was killed outright (SIGKILL, or a crash) would never give it an end of
    file: it would wait for good. When the parent dies the worker is handed to another
    process (init, or a subreaper), so ``os.getppid()`` stops being the parent's pid.
    """
    while True:
        time.sleep(PARENT_POLL_SECONDS)
        if os.getppid() != parent:
            os._exit(0)  # nobody is left to take a result; run no more Python


def _worker_init(parent: int, slots: Any) -> None:
    """Each worker of a `SweepPool`: start the watchdog, claim a slot in ``slots``."""
    global _slot
    # Ctrl+C is the sweep's to handle: it stops the pool, which terminates the workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(
        target=_watch_parent, args=(parent,), name="polyform-parent-watch", daemon=True
    ).start()
    with slots.get_lock():
        for i in range(0, len(slots), 2):
            if slots[i] == 0:
                slots[i], slots[i + 1] = os.getpid(), -1
                _slot = (slots, i)
                break


def _post(key: int) -> None:
    """Say in this worker's slot which row (`Experiment.row_keys` index) it runs now."""
    if _slot is not None:
        slots, i = _slot
        slots[i + 1] = key


class SweepPool(ProcessPoolExecutor):
    """The process pool of a sweep: spawned workers that end when the sweep's process
    dies (`_watch_parent`), and that post the row they run to a shared slot, so a worker
    that dies is named with its trial (`casualties`)."""

    def __init__(self, workers: int) -> None:
        import multiprocessing

        # spawn, not fork: the GUI runs sweeps from a process that has Qt threads.
        ctx = multiprocessing.get_context("spawn")
        self.slots = ctx.Array("q", 2 * workers)  # (pid, row index) per worker
        super().__init__(
            max_workers=workers,
            mp_context=ctx,
            initializer=_worker_init,
            initargs=(os.getpid(), self.slots),
        )

    def stop(self) -> None:
        """Shut the pool down now: batches not started are cancelled and the workers
        are terminated, not waited for (their rows not yet received are not kept, so a
        resume runs them again); what is left of them is reaped before this returns."""
        # (shutdown forgets the processes and the thread that reaps them: keep them)
        procs = list((getattr(self, "_processes", None) or {}).values())
        manager = getattr(self, "_executor_manager_thread", None)
        self.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            if proc.is_alive():
                proc.terminate()
        if manager is not None:
            manager.join(timeout=10)

    def casualties(self, wait: float = 2.0) -> list[tuple[int, int | None, int]]:
        """After the pool broke: ``(pid, exit code, row index or -1)`` of each worker that
        died of its own accord (the pool terminates the others with SIGTERM), or of every
        worker that was running a row when no such one is found."""
        procs = dict(getattr(self, "_processes", None) or {})
        deadline = time.monotonic() + wait
        while any(p.exitcode is None for p in procs.values()) and time.monotonic() < deadline:
            time.sleep(0.02)
        with self.slots.get_lock():
            posted = {self.slots[i]: self.slots[i + 1] for i in range(0, len(self.slots), 2)}
        codes = {pid: p.exitcode for pid, p in procs.items()}
        dead = [pid for pid, code in codes.items() if code is not None and code != -signal.SIGTERM]
        if not dead:
            dead = [pid for pid, k in posted.items() if pid and k >= 0]
        return [(pid, codes.get(pid), posted.get(pid, -1)) for pid in sorted(dead)]


_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def make_executor(spec: str | None, workers: int | None) -> tuple[Executor, Callable[[], None]]:
    """An executor from a command-line spec, and how to shut it down.

    ``None``/``"process"``: a process pool, one worker per core (or ``workers``);
    ``"inline"`` (or ``workers == 1`` with no spec): this process; ``"dask://HOST:PORT"``:
    a running Dask scheduler through ``distributed.Client``; ``"dask-local"``: an
    in-process Dask ``LocalCluster`` with ``workers`` worker processes.
    """
    if spec in (None, "process"):
        n = workers or os.cpu_count() or 1
        if n == 1 and spec is None:
            return InlineExecutor(), lambda: None
        # One BLAS thread per worker: the workers already use every core, and small
        # matrices in several threaded BLAS pools at once only contend. Workers inherit
        # the environment when they start (lazily), so it is put back on close.
        saved = {k: os.environ.get(k) for k in _THREAD_VARS}
        os.environ.update(dict.fromkeys(_THREAD_VARS, "1"))
        pool = SweepPool(n)

        def close_pool() -> None:
            pool.stop()
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v

        return pool, close_pool
    if spec == "inline":
        return InlineExecutor(), lambda: None
    if spec.startswith("dask://") or spec == "dask-local":
        try:
            import distributed
        except ImportError:
            raise ExperimentError(
                f"executor: {spec!r} needs Dask; "
                "install it with pip install 'polyform-sim[cluster]'"
            ) from None
        # Dask's own annotations leave these calls untyped: use them as Any.
        dask_api: Any = distributed
        Client, LocalCluster = dask_api.Client, dask_api.LocalCluster
        if spec == "dask-local":
            cluster = LocalCluster(
                n_workers=workers or os.cpu_count() or 1,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                # no dashboard, and the scheduler's HTTP endpoints on any free local
                # port: two sweeps at once must not compete for the default 8787
                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
            )
            client = Client(cluster)

            def close() -> None:
                client.close()
                cluster.close()

            return client.get_executor(), close
        host, sep, port = spec.removeprefix("dask://").rpartition(":")
        if not (sep and host and port.isascii() and port.isdigit()) or not 0 < int(port) < 65536:
            raise ExperimentError(
                f"executor: {spec!r} is not dask://HOST:PORT (a host, then a port 1..65535)"
            )
        address = "tcp://" + spec.removeprefix("dask://")
        try:
            client = Client(address, timeout=10)
        except (OSError, ValueError) as exc:
            raise ExperimentError(f"executor: cannot reach {spec}: {exc}") from None
        return client.get_executor(), client.close
    raise ExperimentError(
        f"executor: unknown {spec!r} (process, inline, dask-local or dask://HOST:PORT)"
    )
