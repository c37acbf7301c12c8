"""The whole pipeline: scan -> localise -> goals -> cost -> assign -> plan -> execute.

`simulate` is the one function that makes a `Run`; the GUI shows it and the CLI writes it.
`simulate_steps` is the same pipeline as a generator that yields ``(phase, fraction)`` and
returns the Run, so a GUI worker or a progress bar can follow it and stop it.

After the first round of motion the leader scans again, re-localises every follower by
tracking (it knows where it sent them) and sends back any follower whose estimate is more
than half the goal tolerance from its vertex, up to ``MotionSpec.max_corrections`` times.
Coarser LIDAR steps give worse estimates and so more and longer corrections: this is how
the LIDAR step reaches the formation time (the paper's Fig. 10(c)).
"""

from __future__ import annotations

import math
import time
from collections.abc import Generator

import numpy as np

from . import identification as loc
from . import plugins
from .assignment import HEAP_LIMIT, Assignment, HeapTrace, assign, heap_trace
from .formation import formation_goals
from .lidar import Scan, sweep_all
from .routing import Route, route
from .run import Event, FollowerResult, Metrics, Run
from .scenario import METHODS, Scenario, validate
from .supervision import Leg, RoundResult, execute_round, min_separation
from .tracking import track

# Heap traces (every candidate's sum and max) are kept for the GUI up to this many followers.
RUN_TRACE_LIMIT = 9

_OBJECTIVE = {"least-power": "sum", "minimum-time": "max"}

Progress = tuple[str, float]


def simulate(
    scenario: Scenario,
    method: str | None = None,
    rng: np.random.Generator | None = None,
    *,
    solver: str | None = None,
) -> Run:
    """Run the pipeline end to end (see `simulate_steps`)."""
    gen = simulate_steps(scenario, method, rng, solver=solver)
    while True:
        try:
            next(gen)
        except StopIteration as stop:
            return stop.value


def resolve_solver(n: int, method: str, solver: str) -> str:
    """The solver actually used: Heap's search falls back to exact above `HEAP_LIMIT`."""
    if method not in _OBJECTIVE:
        return method
    return "exact" if solver == "exact" or n > HEAP_LIMIT else "heap"


def cost_matrix(positions: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """C[i, g]: distance from follower i to goal g (eq. 22)."""
    return np.hypot(
        positions[:, None, 0] - goals[None, :, 0], positions[:, None, 1] - goals[None, :, 1]
    )


def simulate_steps(
    scenario: Scenario,
    method: str | None = None,
    rng: np.random.Generator | None = None,
    *,
    solver: str | None = None,
) -> Generator[Progress, None, Run]:
    """The pipeline as a generator of ``(phase, fraction)``; its return value is the Run.

    ``method`` and ``solver`` default to the scenario's; ``rng`` (the sensor noise) to
    ``numpy.random.default_rng(scenario.seed)``. The same scenario and seed give the same
    Run, bit for bit.
    """
    validate(scenario)
    method = scenario.method if method is None else method
    if method not in METHODS and not plugins.is_plugin(method):
        raise ValueError(f"method: unknown {method!r}; choose one of {', '.join(METHODS)}")
    solver = scenario.solver if solver is None else solver
    if solver not in ("heap", "exact"):
        raise ValueError(f"solver: unknown {solver!r}; choose heap or exact")
    rng = np.random.default_rng(scenario.seed) if rng is None else rng
    n = scenario.n_followers
    r = scenario.robot.radius
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[name] = timings.get(name, 0.0) + now - clock
        clock = now

    arena = (scenario.arena.width, scenario.arena.height)
    true0 = scenario.poses()
    goals = formation_goals(scenario)
    yield ("scan", 0.0)
    scans = tuple(sweep_all(true0, r, scenario.lidar, arena, rng))
    lap("scan")
    yield ("localise", 0.0)
    located = loc.localize(scans, r, scenario.estimator, range_noise=scenario.lidar.noise_frac)
    lap("localise")
    estimates = located.estimates

    yield ("assign", 0.0)
    est_xy = np.array([(e.x, e.y) if e is not None else (np.nan, np.nan) for e in estimates])
    cost = cost_matrix(np.nan_to_num(est_xy), goals)
    # A follower the leader could not find costs nothing anywhere: it gets whichever
    # vertex is left over and cannot be sent there, so the run reports it as failed.
    cost[np.isnan(est_xy[:, 0])] = 0.0
    used = resolve_solver(n, method, solver)
    if method in _OBJECTIVE:
        assignment = assign(cost, _OBJECTIVE[method], used)
    # -- user methods (core/plugins.py); their failures raise a one-line PluginError
    elif plugins.is_plugin(method):
        assignment = plugins.plugin_assign(method, cost)
    # --
    else:
        assignment = assign(cost, "sum", method)
    trace: HeapTrace | None = heap_trace(cost) if used == "heap" and n <= RUN_TRACE_LIMIT else None
    lap("assign")

    yield ("plan", 0.0)
    # What the leader believes: its own pose, its estimates, and nothing (NaN) for a
    # follower it could not find, which is then no obstacle it knows to keep clear of.
    believed0 = np.full_like(true0, np.nan)
    believed0[0] = true0[0]
    for i, e in enumerate(estimates):
        if e is not None:
            believed0[i + 1] = (e.x, e.y, e.theta)
    paths: list[Route | None] = []
    for i in range(n):
        if estimates[i] is None:
            paths.append(None)
            continue
        g = goals[assignment.goal_of[i]]
        paths.append(_route_around_leader(scenario, tuple(believed0[i + 1]), g))
    lap("plan")

    yield ("execute", 0.0)
    legs = [Leg(i + 1, p, tuple(true0[i + 1])) for i, p in enumerate(paths) if p is not None]
    sequential = (
        [k + 1 for k in assignment.order]
        if method == "cluster-matching" and assignment.order
        else None
    )
    times: list[float] = [0.0]
    frames: list[np.ndarray] = [true0.copy()]
    events: list[Event] = []
    travelled = np.zeros(n + 1)
    waits = np.zeros(n + 1, dtype=int)
    finished = np.full(n + 1, np.nan)
    min_sep = min_separation(true0)
    collisions = 0
    failure = ""
    contacts: set[tuple[int, int]] = set()
    t = 0.0
    true = true0.copy()
    believed = believed0.copy()
    rounds = 0
    while legs:
        rounds += 1
        run_gen = execute_round(
            scenario, true, believed, legs, t, sequential=sequential, contacts=contacts
        )
        while True:
            try:
                frac = next(run_gen)
                yield ("execute", min(0.99, frac))
            except StopIteration as stop:
                res: RoundResult = stop.value
                break
        times.extend(res.times[1:])
        frames.extend(res.poses[1:])
        events.extend(res.events)
        for k, d in res.travelled.items():
            travelled[k] += d
        for k, w in res.waits.items():
            waits[k] += w
        for k, ft in res.finished_at.items():
            finished[k] = ft
        min_sep = min(min_sep, res.min_separation)
        collisions += res.collisions
        true = frames[-1].copy()
        t = res.end_time
        if res.failure:
            failure = res.failure
            break
        if rounds > scenario.motion.max_corrections:
            break
        # The leader looks again (one sweep's time) and sends back whoever is off target.
        t += 1.0 / scenario.lidar.rate_hz
        times.append(t)
        frames.append(true.copy())
        rescans = sweep_all(true, r, scenario.lidar, arena, rng)
        prior = [
            (float(believed_end[0]), float(believed_end[1]), float(believed_end[2]))
            for believed_end in _believed_ends(believed, legs)
        ]
        tracked = track(
            rescans, r, scenario.estimator, prior, range_noise=scenario.lidar.noise_frac
        )
        believed = np.full_like(true, np.nan)
        believed[0] = true[0]
        legs = []
        sequential = None
        for i in range(n):
            if paths[i] is None:
                continue
            e = tracked[i]
            if e is None:
                believed[i + 1] = prior[i + 1]
                continue
            believed[i + 1] = (e.x, e.y, e.theta)
            g = goals[assignment.goal_of[i]]
            if math.hypot(e.x - g[0], e.y - g[1]) > scenario.motion.goal_tolerance / 2.0:
                p = _route_around_leader(scenario, (e.x, e.y, e.theta), g)
                legs.append(Leg(i + 1, p, tuple(true[i + 1])))
    lap("execute")

    trajectory = np.array(frames)
    run_times = np.array(times)
    followers, metrics = _summarise(
        scenario,
        goals,
        assignment,
        located,
        paths,
        trajectory,
        travelled,
        waits,
        finished,
        min_sep,
        collisions,
        failure,
        t,
    )
    yield ("done", 1.0)
    return Run(
        scenario=scenario,
        method=method,
        solver=used,
        scans=scans,
        localization=located,
        goals=goals,
        cost=cost,
        assignment=assignment,
        trace=trace,
        paths=tuple(paths),
        times=run_times,
        trajectory=trajectory,
        events=tuple(events),
        followers=followers,
        metrics=metrics,
        timings=timings,
    )


def _route_around_leader(scenario: Scenario, start: tuple[float, ...], goal: np.ndarray) -> Route:
    """The visible-tangent route from ``start`` to ``goal`` that keeps clear of the leader,
    which stands still in the formation's middle (Step 3; see `routing`)."""
    r = scenario.robot.radius
    parts = route(
        (float(start[0]), float(start[1]), float(start[2])),
        (float(goal[0]), float(goal[1])),
        scenario.robot.turn_radius,
        [(scenario.leader.x, scenario.leader.y)],
        2.0 * r + scenario.motion.safety_margin + 1.0,
        (scenario.arena.width, scenario.arena.height),
        r + 1.0,
    )
    return Route(parts)


def _believed_ends(believed: np.ndarray, legs: list[Leg]) -> list[np.ndarray]:
    """Where the leader believes every robot is once ``legs`` are done (robot 0 first)."""
    out = [row.copy() for row in believed]
    for leg in legs:
        out[leg.robot] = np.array(leg.route.pose_at(leg.route.length))
    return out


def ideal_time(scenario: Scenario, goals: np.ndarray) -> float:
    """Straight-line bound at top speed for the exact minimum-time assignment on the
    true positions: no run can finish sooner."""
    true_xy = scenario.poses()[1:, :2]
    best = assign(cost_matrix(true_xy, goals), "max", "exact")
    return best.max_cost / (scenario.robot.wheel_radius * scenario.robot.max_wheel_speed)


def _summarise(
    scenario: Scenario,
    goals: np.ndarray,
    assignment: Assignment,
    located: loc.Localization,
    paths: list[Route | None],
    trajectory: np.ndarray,
    travelled: np.ndarray,
    waits: np.ndarray,
    finished: np.ndarray,
    min_sep: float,
    collisions: int,
    failure: str,
    end_time: float,
) -> tuple[tuple[FollowerResult, ...], Metrics]:
    n = scenario.n_followers
    estimates = located.estimates
    true0 = scenario.poses()
    final = trajectory[-1]
    tol = scenario.motion.goal_tolerance
    followers = []
    arrivals = []
    reasons = [failure] if failure else []
    for i in range(n):
        g = goals[assignment.goal_of[i]]
        off = math.hypot(final[i + 1, 0] - g[0], final[i + 1, 1] - g[1])
        arrived = paths[i] is not None and off <= tol and not math.isnan(finished[i + 1])
        if paths[i] is None:
            reasons.append(f"F{i + 1} was not localised")
        elif not arrived:
            reasons.append(f"F{i + 1} ended {off:.2f} from its vertex")
        arrival = float(finished[i + 1]) if arrived else math.nan
        arrivals.append(arrival)
        e = estimates[i]
        followers.append(
            FollowerResult(
                robot=i + 1,
                true_pose=(float(true0[i + 1, 0]), float(true0[i + 1, 1]), float(true0[i + 1, 2])),
                estimated_pose=None if e is None else (e.x, e.y, e.theta),
                goal_index=int(assignment.goal_of[i]),
                goal=(float(g[0]), float(g[1])),
                path_length=float(travelled[i + 1]),
                arrival_time=arrival,
                waits=int(waits[i + 1]),
                final_pose=(float(final[i + 1, 0]), float(final[i + 1, 1]), float(final[i + 1, 2])),
            )
        )
    if collisions:
        reasons.append(f"{collisions} collision{'s' if collisions > 1 else ''}")
    success = not reasons
    completion = max(arrivals) if success else float(end_time)
    ideal = ideal_time(scenario, goals)
    efficiency = 100.0 * ideal / completion if success and completion > 0 else 0.0
    if success and completion == 0:
        efficiency = 100.0
    pos_err, head_err = loc.localization_errors(located, true0[1:])
    found = ~np.isnan(pos_err)
    metrics = Metrics(
        success=success,
        failure="; ".join(dict.fromkeys(reasons)),
        completion_time=float(completion),
        total_path_length=float(travelled[1:].sum()),
        collisions=int(collisions),
        min_separation=float(min_sep),
        waits=int(waits.sum()),
        efficiency=float(efficiency),
        ideal_time=float(ideal),
        localised=int(found.sum()),
        localisation_error_mean=float(pos_err[found].mean()) if found.any() else math.nan,
        localisation_error_max=float(pos_err[found].max()) if found.any() else math.nan,
        heading_error_mean=float(np.degrees(head_err[found]).mean()) if found.any() else math.nan,
        sum_cost=float(assignment.sum_cost),
        max_cost=float(assignment.max_cost),
    )
    return tuple(followers), metrics


def compare_methods(
    scenario: Scenario, methods: tuple[str, ...] = METHODS
) -> Generator[Progress, None, dict[str, Run]]:
    """Every method on the same scenario and seed; yields progress, returns the runs."""
    runs: dict[str, Run] = {}
    for k, m in enumerate(methods):
        gen = simulate_steps(scenario, m)
        while True:
            try:
                _, frac = next(gen)
                yield (m, (k + frac) / len(methods))
            except StopIteration as stop:
                runs[m] = stop.value
                break
    return runs


__all__ = [
    "RUN_TRACE_LIMIT",
    "Run",
    "Scan",
    "compare_methods",
    "cost_matrix",
    "ideal_time",
    "resolve_solver",
    "simulate",
    "simulate_steps",
]
