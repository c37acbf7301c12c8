"""The whole pipeline: scan -> localise -> goals -> cost -> assign -> plan -> execute.

`simulate` is the one function that makes a `Run`; the GUI shows it and the CLI writes it.
`simulate_steps` is the same pipeline as a generator that yields ``(phase, fraction)`` and
returns the Run, so a GUI worker or a progress bar can follow it and stop it.

Execution (the paper's Step 4) is one loop over ticks of ``motion.dt``:

1. every ``supervision_interval`` the leader clears followers to move (`supervision`);
2. cleared followers are steered along their paths from the leader's estimate
   (`guidance`, pure pursuit within the wheel limits); the true robots move with the
   commanded wheel speeds perturbed by wheel slip (`estimation.odometry_draw`), the
   estimates are predicted from the commanded ones (`estimation.predict`);
3. every ``1 / lidar.rate_hz`` seconds all robots complete a sweep. A sweep is modelled
   as taken at its end: every beam sees the world as it is at the end of the tick in
   which the sweep completes (the smear of a robot moving during the 0.18 s of a real
   sweep is ignored). With ``motion.guidance = "closed-loop"`` the leader corrects every
   estimate from it (`estimation.sightings` and `estimation.correct`, leader-only or
   cooperative per ``localization.mode``);
4. a follower more than ``motion.replan_distance`` off its path is re-planned from its
   estimate; one whose estimate is within a quarter of the goal tolerance of its vertex
   stops, and it has arrived once the leader is sure of it: the estimate's distance to
   the vertex plus ``motion.arrival_sigma`` (default `CONFIDENCE_SIGMA`) standard
   deviations (major axis) is within the tolerance. An arrived follower whose estimate
   later leaves the tolerance moves again;
5. closed loop only: a follower the leader could not identify at the start (hidden in a
   crowd, or ambiguous) is looked for again in the sweeps of `SEARCH_TIMES` (1, 2, 4, 8 …
   s), through the followers it already tracks (`identification.localize` with their
   estimates as anchors), as the others drive away and uncover it; once found it is
   tracked and sent to the vertex it was assigned (event ``found``). Until then
   supervision keeps clear of every robot the first sweep saw that is none of those the
   leader knows, where it was seen (`_unseen_robots`);
6. closed loop only: after each correction the leader checks that it still tracks the
   robot it believes it does (`estimation.update_distances`, `estimation.leader_misses`).
   A filter following the wrong robot (two followers swapped at identification) stays
   confident, but gives itself away as soon as the robots move: the correction moves
   the estimate farther than its predicted covariance allows (each robot drives on the
   other's commands), or the estimate drives on where no robot is and the leader's own
   beams pass through it. Either way the leader forgets the follower, which stops, and
   looks for it again as for one never identified (`_forget_inconsistent`).

With ``"open-loop"`` the plan is driven blind on the predicted estimate (no sweep while
followers move); when every follower believes it has arrived the leader sweeps once,
re-localises every follower from that sweep alone, and sends back whoever is more than
half the tolerance off, up to ``motion.max_corrections`` rounds: the engine before the
closed loop, kept for comparison.

Where the loop runs (DESIGN's "its body is compiled, Python handles the rare events"):
one call of the compiled tick (`_tick.Tick.tick`) does a tick's motion for every robot,
steps 1 and 2 and the arrival test of step 4 (who moves, steering, the check and its
bookkeeping, the held commands, the slip, the motion and the prediction, the closest
approach and whether robots touch). It returns to Python only where Python has work:
the check's events (a follower starts or stops waiting, is routed round the robots in its
way, a queued robot goes early; in a scene with obstacles every check), a deadlock, a
follower off its path, contacts to record, arrivals to record; and Python runs the
sweeps and their corrections (step 3, `_Sensor`), the checks of what a correction
found (step 6), the searches (step 5), the correction rounds of the open loop, every
re-plan and the frames. Profiled on seeded runs of 7 and 100 followers, the tick takes
about 7 us and 0.1 ms of CPU, and Python steps in within it at 5-7 % of the ticks (the
check's events, mostly re-routes); of what remains, the sweep's correction is most.

A run succeeds when every follower was localised, the leader believes every one arrived,
and every true position is within the tolerance of its vertex, with no collision.
"""

from __future__ import annotations

import math
import time
from collections.abc import Generator
from typing import TypeVar

import numpy as np

from . import (
    _estimation,
    _kinematics,
    _supervision,
    _tick,
    capt,
    estimation,
    guidance,
    libm,
    paper_localisation,
    plugins,
)
from . import identification as loc
from .assignment import HEAP_LIMIT, Assignment, HeapTrace, assign, heap_trace
from .comms import Link
from .estimation import Hits
from .formation import ROTATION_STEPS, best_rotation, fitting_goals
from .guidance import make_polylines, polyline, replace_line
from .lidar import Scan, measure, sweep_all, true_ranges
from .obstacles import ObstacleField
from .planning import Path
from .routing import Inflated, Route, plan_path, route
from .run import STATE_CODES, Event, FollowerResult, Metrics, Run
from .scenario import METHODS, Scenario, validate
from .supervision import (
    MAX_REPLANS,
    PATIENCE,
    SLACK,
    blockers,
    clear_to_move,
    crowding,
    crowding_fixed,
    lookahead,
    predict_positions,
    separations,
    wait_for_cycle,
)

# Heap traces (every candidate's sum and max) are kept for the GUI up to this many followers.
RUN_TRACE_LIMIT = 9
# How many standard deviations of the estimate the leader wants inside the tolerance.
CONFIDENCE_SIGMA = 4.0
# Two tracked estimates closer than this many radii sit on one disc (`_forget_merged`).
_MERGED = 1.0
# How many standard deviations of doubt the supervision adds to a pair's clearance.
DOUBT_SIGMA = 2.0
# A follower stops when its estimate is within this fraction of the tolerance of its vertex.
STOP_FRACTION = 0.25
# Starting uncertainty of an identified follower, before its first correction: the
# identification's estimate is the linearisation point, not a measurement.
_SIGMA0_XY = 5.0
_SIGMA0_THETA = 0.35
# Supervision intervals in which no follower could move before the run is a deadlock.
_DEADLOCK = 40
#: Between two supervision checks a follower drives no faster than it was cleared at,
#: the speed the check predicted its motion with. Without it one cleared while turning
#: on the spot (speed 0) set off at full speed at the next tick, toward a robot the check
#: had never seen it approach (Fig. 10(b), cluster matching, spread 100, trial 177: a
#: contact). False drives each tick's steering unchecked until the next check.
HOLD_CLEARED_SPEED = True
#: Closed loop: when (s) the leader looks again for followers it has not identified;
#: after the last, every doubling of the time.
SEARCH_TIMES = (1.0, 2.0, 4.0, 8.0)
#: Closed loop: the doubt (in robot radii) about where a robot seen but not identified is.
_UNSEEN_DOUBT = 0.25
#: Routes keep r + motion.safety_margin + this from every obstacle (as they keep 2 r +
#: margin + 1 from standing robots); supervision stops a follower at r + margin.
OBSTACLE_ROUTE_EXTRA = 1.0
#: When nobody has been able to move for `_DEADLOCK` supervision intervals, each
#: follower that wants to is routed around the standing robots with this much more room
#: than routes keep (2 r + margin + 1 + this), up to `DEADLOCK_REROUTES` times a run,
#: before the run fails. A route that passes a standing robot 1 unit beyond where
#: supervision stops a follower can be cut by pure pursuit by more than that (up to 1.5
#: units), and supervision then stops it at every attempt. Only a run that would end in a
#: deadlock changes.
DEADLOCK_ROOM = 1.0
DEADLOCK_REROUTES = 2
#: Then, at each further deadlock, the robots of it are kept apart by half the doubt
#: they were (`DOUBT_SIGMA` standard deviations, then 1, 0.5 ...), this many times a run.
DOUBT_RELAXATIONS = 4
#: A cycle of waits (`supervision.wait_for_cycle`) among followers that want to move is
#: resolved, before the doubt is relaxed, by one of them backing off (`_yield`): to a
#: place this far beyond the clearance from the others' routes, the next of the cycle
#: then ranked ahead by `YIELD_PRIORITY` seconds, at most `MAX_YIELDS` times a run.
YIELD_ROOM = 2.0
YIELD_PRIORITY = 1000.0
MAX_YIELDS = 2
#: Re-planned routes keep 2 r + motion.safety_margin + this from standing robots.
_ROUTE_ROOM = 1.0
#: At each deadlock the leader looks again, at the next sweep, for the followers it has
#: lost or never found (`_search`), whatever the resolution: one lost stops where it was
#: lost, may stand in the way, and is otherwise looked for only at doubling intervals
#: (a follower lost at 36 s, next at 72 s). False: the schedule alone.
DEADLOCK_SEARCH = True

_OBJECTIVE = {"least-power": "sum", "minimum-time": "max"}

MOVING, WAITING, REPLANNING, SETTLING, ARRIVED, LOST, LEADER = (
    STATE_CODES[k]
    for k in ("moving", "waiting", "replanning", "settling", "arrived", "lost", "leader")
)

# Which states want to move, and which stand on their vertex.
_WANTS_TO_MOVE = np.zeros(8, dtype=bool)
_WANTS_TO_MOVE[[MOVING, WAITING, REPLANNING]] = True
_ON_VERTEX = np.zeros(8, dtype=bool)
_ON_VERTEX[[SETTLING, ARRIVED]] = True
# The states in which a follower is done: arrived, or lost to the leader.
_FINISHED = np.zeros(8, dtype=bool)
_FINISHED[[ARRIVED, LOST]] = True

Progress = tuple[str, float]
_T = TypeVar("_T")


def simulate(
    scenario: Scenario,
    method: str | None = None,
    rng: np.random.Generator | None = None,
    *,
    solver: str | None = None,
) -> Run:
    """Run the pipeline end to end (see `simulate_steps`)."""
    return drain(simulate_steps(scenario, method, rng, solver=solver))


def drain(gen: Generator[object, None, _T]) -> _T:
    """Run a generator to its end and return its return value."""
    while True:
        try:
            next(gen)
        except StopIteration as stop:
            value: _T = stop.value
            return value


_BLAS_LIMITED = False


def _one_blas_thread() -> None:
    """Limit BLAS to one thread in this process, once.

    Every matrix here is small (at most 3N = 300 unknowns); a threaded BLAS spends more
    on waking its threads than on the work, and on a busy machine far more (a 20-follower
    run took 33 s instead of 3.9 s with two BLAS threads on two loaded cores). One thread
    also makes every result independent of the machine's thread count, bit for bit.
    """
    global _BLAS_LIMITED
    if not _BLAS_LIMITED:
        from threadpoolctl import threadpool_limits  # type: ignore[import-untyped]

        threadpool_limits(1, user_api="blas")
        _BLAS_LIMITED = True


def resolve_solver(n: int, method: str, solver: str) -> str:
    """The solver actually used: Heap's search falls back to exact above `HEAP_LIMIT`;
    the baselines use none (``""``)."""
    if method not in _OBJECTIVE:
        return ""
    return "exact" if solver == "exact" or n > HEAP_LIMIT else "heap"


def heap_refusal(n: int, method: str, solver: str | None) -> str | None:
    """Why Heap's search, asked for by name (``solver``), cannot run: ``n`` followers
    above `HEAP_LIMIT` for a method it solves; None when it can, or was not asked for.
    A scenario's own ``solver`` falls back to exact there (`resolve_solver`); a command
    or call that names the solver is refused instead."""
    if solver == "heap" and method in _OBJECTIVE and n > HEAP_LIMIT:
        return f"{n} followers is above the Heap limit ({HEAP_LIMIT})"
    return None


def cost_matrix(positions: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """C[i, g]: distance from follower i to goal g (eq. 22)."""
    cost: np.ndarray = libm.hypot(
        positions[:, None, 0] - goals[None, :, 0], positions[:, None, 1] - goals[None, :, 1]
    )
    return cost


class _Clock:
    def __init__(self) -> None:
        self.timings: dict[str, float] = {}
        self._t = time.perf_counter()

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self.timings[name] = self.timings.get(name, 0.0) + now - self._t
        self._t = now


def simulate_steps(
    scenario: Scenario,
    method: str | None = None,
    rng: np.random.Generator | None = None,
    *,
    solver: str | None = None,
) -> Generator[Progress, None, Run]:
    """The pipeline as a generator of ``(phase, fraction)``; its return value is the Run.

    ``method`` and ``solver`` default to the scenario's; ``rng`` (sensor noise and wheel
    slip) to ``numpy.random.default_rng(scenario.seed)``. The same scenario and seed give
    the same Run, bit for bit.
    """
    validate(scenario)
    _one_blas_thread()
    method = scenario.method if method is None else method
    if method not in METHODS and not plugins.is_plugin(method):
        raise ValueError(f"method: unknown {method!r}; choose one of {', '.join(METHODS)}")
    solver = scenario.solver if solver is None else solver
    if solver not in ("heap", "exact"):
        raise ValueError(f"solver: unknown {solver!r}; choose heap or exact")
    rng = np.random.default_rng(scenario.seed) if rng is None else rng
    n = scenario.n_followers
    r = scenario.robot.radius
    clock = _Clock()

    arena = (scenario.arena.width, scenario.arena.height)
    true0 = scenario.poses()
    goals = fitting_goals(scenario)
    yield ("scan", 0.0)
    field = ObstacleField.of(scenario.obstacles)
    fixed = _fixed_obstacles(scenario, field)
    scans = tuple(sweep_all(true0, r, scenario.lidar, arena, rng, obstacles=field))
    clock.lap("scan")
    yield ("localise", 0.0)
    located = loc.localize(
        scans,
        r,
        scenario.estimator,
        range_noise=scenario.lidar.noise_frac,
        clutter=bool(scenario.obstacles),
        dropout=scenario.lidar.dropout,
        min_range=scenario.lidar.min_range,
    )
    tracked = np.zeros(n + 1, dtype=bool)
    mean = np.full((n + 1, 3), np.nan)
    mean[0] = true0[0]
    cov = np.zeros((n + 1, 3, 3))
    for i, e in enumerate(located.estimates):
        if e is not None:
            tracked[i + 1] = True
            mean[i + 1] = (e.x, e.y, e.theta)
            cov[i + 1] = np.diag(
                [_SIGMA0_XY * _SIGMA0_XY, _SIGMA0_XY * _SIGMA0_XY, _SIGMA0_THETA * _SIGMA0_THETA]
            )
    sense = _Sensor(scenario)
    ranges = np.array([s.ranges for s in scans])
    mean, cov, _ = sense.correct(ranges, mean, cov, tracked, wide=False)
    est0 = mean.copy()
    clock.lap("localise")

    yield ("assign", 0.0)
    est_xy = est0[1:, :2]
    if scenario.formation.rotation == "best":  # the cheapest rotation, from the estimates
        turned, goals = best_rotation(scenario, np.where(tracked[1:, None], est_xy, np.nan), method)
    cost = cost_matrix(np.nan_to_num(est_xy), goals)
    # A follower the leader could not find costs nothing anywhere: it gets whichever
    # vertex is left over and cannot be sent there, so the run reports it as failed.
    cost[~tracked[1:]] = 0.0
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
    clock.lap("assign")

    yield ("plan", 0.0)
    goal_xy = np.full((n + 1, 2), np.nan)
    goal_xy[1:] = goals[assignment.goal_of]
    turn_radius = 0.0 if method == "capt" else scenario.robot.turn_radius
    paths: list[Route | None] = [
        _route_around_leader(scenario, tuple(est0[i + 1]), goal_xy[i + 1], turn_radius, fixed)
        if tracked[i + 1]
        else None
        for i in range(n)
    ]
    speed = capt.speeds(scenario, paths, STOP_FRACTION) if method == "capt" else None
    clock.lap("plan")

    yield ("execute", 0.0)
    sequential = (
        [k + 1 for k in assignment.order]
        if method == "cluster-matching" and assignment.order
        else None
    )
    ex = _Execution(
        scenario, sense, rng, true0, mean, cov, tracked, goal_xy, paths, sequential, speed
    )
    if ex.closed:
        ex.unseen = _unseen_robots(located, est0, tracked, r, sense.near(ranges))
    if scenario.formation.rotation == "best":
        why = f"rotation {turned:g} deg, the cheapest of {ROTATION_STEPS} for {method}"
        ex.events.append(Event(0.0, "formation", 0, None, why))
    if method == "capt":
        held = capt.condition(true0[1:, :2], goals, r)
        ex.events.append(Event(0.0, "capt", 0, None, held.detail()))
    for frac in ex.run(clock):
        yield ("execute", min(0.99, frac))
    clock.lap("execute")

    followers, metrics = _summarise(scenario, goals, assignment, located, est0, ex)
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
        times=np.array(ex.times),
        trajectory=np.array(ex.frames),
        events=tuple(ex.events),
        followers=followers,
        metrics=metrics,
        timings=clock.timings,
        estimates=np.array(ex.est_frames),
        covariances=np.array(ex.cov_frames),
        states=np.array(ex.state_frames, dtype=np.int8),
        sweep_times=np.array(ex.sweep_times),
        comms=None if ex.link is None else ex.link.log(),
    )


class _Sensor:
    """Sweeps and corrections with the scenario's LIDAR and localisation mode."""

    def __init__(self, scenario: Scenario) -> None:
        self.s = scenario
        self.spec = scenario.lidar
        self.arena = (scenario.arena.width, scenario.arena.height)
        self.r = scenario.robot.radius
        self.cooperative = scenario.localization.mode == "cooperative"
        self.paper = scenario.estimator == "paper"
        self.r_paper: float | None = None  # the radius eqs. 20-21 add (`correct`)
        self.follower_range = scenario.localization.follower_range
        self.field = ObstacleField.of(scenario.obstacles)
        self.step = self.spec.step_rad
        floor = self.spec.resolution / math.sqrt(12.0)
        self.noise = self.spec.noise_frac
        self.floor = floor
        self.local = np.ascontiguousarray(self.spec.angles)  # the beams' angles, once
        # `_estimation.sweep_hits`' settings after (ranges, mean, cov, tracked)
        self._hit_args = (
            self.cooperative, float(self.r), float(self.step), float(self.noise),
            float(self.spec.max_range), float(self.floor), float(self.follower_range),
            estimation._SIGMA_FLOOR, estimation._HIT_GATE_SIGMA,
        )  # fmt: skip
        # `kernels.sweep_ranges`' last poses and their walls' ranges and beam directions
        self._kept: tuple[np.ndarray, ...] | None = None
        # the cooperative filter's full covariance at its last update, and each robot's
        # motion Jacobians multiplied since (`estimation.correct_joint`, `predict_joint`)
        self.joint: np.ndarray | None = None
        self.trans = np.zeros((0, 3, 3))

    def _start_joint(self, n: int) -> None:
        self.joint = np.zeros((3 * n, 3 * n))
        self.trans = np.tile(np.eye(3), (n, 1, 1))

    def decouple(self, k: int) -> None:
        """Robot k's estimate starts again (forgotten, or found): no cross covariance."""
        if self.joint is not None:
            self.joint[3 * k : 3 * k + 3, :] = 0.0
            self.joint[:, 3 * k : 3 * k + 3] = 0.0
            self.trans[k] = np.eye(3)

    def sweep(self, poses: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Every robot's measured ranges (n + 1, beams) at ``poses``: `lidar.true_ranges`
        and `lidar.measure`, in an arena without obstacles with every robot inside it in
        two compiled passes (`_lidar.sweep_ranges`, `_lidar.apply_noise`) between the
        same draws; the walls' ranges of a robot standing where it stood at the last
        sweep are those of the last sweep."""
        from . import _lidar

        spec = self.spec
        if self.field.empty:
            p = np.ascontiguousarray(poses, dtype=np.float64)
            n, nb = p.shape[0], self.local.shape[0]
            if self._kept is None or self._kept[0].shape[0] != n:
                self._kept = (np.full((n, 3), np.nan), *(np.empty((n, nb)) for _ in range(3)))
            r, inside = _lidar.sweep_ranges(p, self.local, *self.arena, self.r, *self._kept)
            if inside:
                noisy = spec.noise_frac > 0
                z = rng.standard_normal(r.shape) if noisy else np.zeros((0, 0))
                _lidar.apply_noise(
                    r, z, spec.noise_frac, spec.resolution, spec.min_range, spec.max_range
                )
                if spec.dropout > 0:
                    r[rng.random(r.shape) < spec.dropout] = np.inf
                return r
        true_r, _ = true_ranges(poses, self.r, spec, self.arena, obstacles=self.field)
        return measure(true_r, spec, rng)

    def near(self, ranges: np.ndarray) -> tuple[np.ndarray, np.ndarray, float] | None:
        """`_unseen_robots`' ``near`` for a sweep's ``ranges``: the paper's estimator
        takes a disc seen as two arcs inside the minimum range for one
        (`paper_localisation.join_near`); None for the fit, whose circle fits each arc
        onto the one disc."""
        return (ranges, self.local, self.spec.min_range) if self.paper else None

    def hits(
        self, ranges: np.ndarray, mean: np.ndarray, cov: np.ndarray, tracked: np.ndarray
    ) -> Hits:
        """The sweep's hits on the robots the leader knows (`estimation.sightings` for
        every pair it looks at, then the resolution's floor and the followers' range):
        one compiled pass, `_estimation.sweep_hits`."""
        a, b, q, sigma = _estimation.sweep_hits(ranges, mean, cov, tracked, *self._hit_args)
        return Hits(a, b, q, sigma)

    def correct(
        self,
        ranges: np.ndarray,
        mean: np.ndarray,
        cov: np.ndarray,
        tracked: np.ndarray,
        *,
        wide: bool,
    ) -> tuple[np.ndarray, np.ndarray, int]:
        """One sweep's correction; ``wide`` forgets the prior first (open loop's one-shot
        re-localisation: only the current sweep counts). One compiled call,
        `_estimation.correct_sweep`, from the ranges to the posterior: the hits
        (`hits`), then leader-only (every hit involves the leader) or beyond
        `estimation.JOINT_UP_TO` one filter per follower (`estimation.correct`), else
        the full filter (`estimation.predict_joint` from the Jacobians multiplied since
        the last sweep, which start again at the identity, and
        `estimation.correct_joint`)."""
        if wide:
            cov = cov.copy()
            cov[tracked] = np.diag(
                [_SIGMA0_XY * _SIGMA0_XY, _SIGMA0_XY * _SIGMA0_XY, _SIGMA0_THETA * _SIGMA0_THETA]
            )
        if self.paper:  # eqs. 16-21 from this sweep alone, no filter (`paper_localisation`)
            if self.r_paper is None:  # eq. 19 from the leader's first sweep, or as known
                self.r_paper = self.r
                if self.s.localization.radius == "estimated":
                    self.r_paper = paper_localisation.estimate_radius(
                        ranges[0], self.local, self.r, step=self.step
                    )
            return paper_localisation.relocalise(
                ranges, mean, cov, tracked, self.local, self.r_paper, step=self.step,
                noise=self.noise, floor=self.floor, matrix=self.s.localization.matrix,
                dropout=self.spec.dropout, shape_radius=self.r, d=self.s.localization.d,
                min_range=self.spec.min_range,
            )  # fmt: skip
        blocks = not self.cooperative or int(tracked.sum()) > estimation.JOINT_UP_TO
        if blocks:
            if self.cooperative:  # the blocks alone (see `estimation.JOINT_UP_TO`)
                self.joint = None
        elif self.joint is None or wide or self.joint.shape[0] != 3 * mean.shape[0]:
            self._start_joint(mean.shape[0])
        x, new_cov, joint, used = _estimation.correct_sweep(
            ranges, mean, cov, tracked, None if blocks else self.joint, self.trans,
            *self._hit_args, estimation._HUBER, estimation._MIN_INCIDENCE, 2,
            estimation.BLOCK_INVERSE_FROM,
        )  # fmt: skip
        if not blocks:
            self.joint = joint
        return x, new_cov, used


class _Execution:
    """Step 4: the tick loop of the module docstring, recording what happens."""

    def __init__(
        self,
        s: Scenario,
        sense: _Sensor,
        rng: np.random.Generator,
        true0: np.ndarray,
        mean: np.ndarray,
        cov: np.ndarray,
        tracked: np.ndarray,
        goal_xy: np.ndarray,
        paths: list[Route | None],
        sequential: list[int] | None,
        speed: np.ndarray | None = None,
    ) -> None:
        self.s, self.sense, self.rng = s, sense, rng
        # the Wi-Fi (`comms.Link`); None for the ideal link, which changes nothing
        self.link = None if s.comms.ideal else Link(s.comms, true0.shape[0], s.seed, s.motion.dt)
        self.speed = speed  # per robot top speed (CAPT's synchrony); None: the wheels' limit
        self.n1 = true0.shape[0]
        self.true = true0.copy()
        self.mean, self.cov = mean, cov
        self.tracked = tracked
        self.goal = goal_xy
        self.routes: list[Route | None] = [None, *paths]
        self.raster = s.motion.path == "raster"  # follow the DDA raster (eqs. 26-36)
        self.span = guidance.RASTER_SPAN if self.raster else 1
        self.lines = make_polylines(
            [polyline(p, self.raster) for p in self.routes], self.n1, self.span
        )
        self.queue = list(sequential) if sequential else []
        self.promoted: set[int] = set()  # queued robots let go early: they were in the way
        self._promoted_mask = np.zeros(self.n1, dtype=bool)  # the same, for the tick
        self.closed = s.motion.guidance == "closed-loop"
        self.state = np.where(tracked, MOVING, LOST).astype(np.int8)
        self.state[0] = LEADER
        self.cleared = np.zeros(self.n1, dtype=bool)
        # the speed each follower was cleared at, at the last check: none drives faster
        # until the next (`run`)
        self.cleared_speed = np.zeros(self.n1)
        self.waited = np.zeros(self.n1, dtype=np.int64)
        self.replans = np.zeros(self.n1, dtype=np.int64)
        self.wait_count = np.zeros(self.n1, dtype=np.int64)
        self.travelled = np.zeros(self.n1)
        self.arrived_at = np.full(self.n1, np.nan)
        self.times: list[float] = [0.0]
        self.frames: list[np.ndarray] = [self.true.copy()]
        self.est_frames: list[np.ndarray] = [mean.copy()]
        self.cov_frames: list[np.ndarray] = [cov.copy()]
        self.state_frames: list[np.ndarray] = [self.state.copy()]
        self.sweep_times: list[float] = [0.0]
        self.events: list[Event] = []
        self.collisions = 0
        self.in_contact: set[tuple[int, int]] = set()
        d = separations(self.true)
        self.min_sep = float(d.min()) if self.n1 > 1 else math.inf
        self.failure = ""
        self.hard = 2.0 * s.robot.radius + 0.5 * s.motion.safety_margin
        self.corrections = 0
        self.deadlock_reroutes = 0
        self.doubt_relaxations = 0
        # per robot, how many standard deviations of doubt the supervision adds (lowered
        # for the robots of a deadlock: `_resolve_deadlock`); the tick's own array
        self.doubt_sigma = np.full(self.n1, DOUBT_SIGMA)
        # per robot, seconds added to its remaining travel in the priority rule (raised
        # for the robot another yields to: `_yield`); the tick's own array
        self.priority = np.zeros(self.n1)
        self.yields = 0
        self.end_time = 0.0
        self.search_at = SEARCH_TIMES[0]
        # robots seen but not identified (standing still until found): obstacles
        self.unseen = np.zeros((0, 2))
        # the scene's obstacles: contacts with them, and inflated for routes
        self.field = sense.field
        self.fixed = _fixed_obstacles(s, self.field)
        self.obstacle_contacts = 0
        self.touching: set[tuple[int, int]] = set()

    # ------------------------------------------------------------------ the loop

    def run(self, clock: _Clock | None) -> Generator[float, None, None]:
        """The tick loop; ``clock`` (if any) is told where the time goes.

        Each tick is one call of the compiled tick (`_tick.Tick.tick`: who moves,
        steering, the check, the held commands, the slip, the motion and the
        prediction, the contacts' test, the arrival test), which stops where Python has
        work to do and is called again to go on; Python then records what the tick
        flagged, runs the sweep and its correction when one completes, and records the
        frame."""
        lap = clock.lap if clock is not None else _no_lap
        s = self.s
        m = s.motion
        g = s.robot
        dt = m.dt
        every = max(1, round(m.supervision_interval / dt))
        horizon = every * dt
        if self.link is not None:
            # a command the leader sends now is driven a delay later: the check looks that
            # much further ahead (what it clears now, the follower drives until then)
            horizon += self.link.command_delay * dt
        taus = lookahead(horizon)
        clear = 2.0 * g.radius + m.safety_margin
        v_max = g.wheel_radius * g.max_wheel_speed
        period = 1.0 / s.lidar.rate_hz
        next_sweep = period
        tol = m.goal_tolerance
        expect = max(1.0, float(np.nanmax(self.lines.length)) / v_max) if self.n1 > 1 else 1.0
        ticker = self._make_tick(taus, clear, v_max, tol)
        self._check_arrivals(0.0, tol)
        n_ticks = int(math.floor(m.time_limit / dt + 1e-9))
        for tick in range(1, n_ticks + 1):
            t = tick * dt
            sensed = self.closed and t >= next_sweep - 1e-9
            # a sweep is fused when it is taken, or over the Wi-Fi when it has arrived
            sweep = sensed if self.link is None else self.link.due(t, sensed)
            code = ticker.tick(tick, sweep)
            while code < _tick.MOVED:  # Python's part of the tick, then the tick goes on
                if code == _tick.DONE:
                    break
                if code == _tick.CORRECT:
                    if not self._correction_round(t, tol):
                        break
                    resume = _tick.RESUME_ACTIVE
                elif code == _tick.REPLAN:
                    active = ticker.active.copy()
                    rows = np.flatnonzero(active)
                    self._replan_if_off(t - dt, rows, ticker.cross[rows], self.cleared & active)
                    resume = _tick.RESUME_MOVE
                else:  # SUPERVISE, DEADLOCK: the check's rare events
                    if not self._check_events(ticker, code, t - dt, taus, clear, v_max):
                        break
                    resume = _tick.RESUME_HOLD
                self._bind(ticker)
                code = ticker.tick(tick, sweep, resume)
            if code < _tick.MOVED:
                break
            lap("execute: tick")
            if code & _tick.CONTACT:
                self._contacts(t)
                ticker.contacts_pending = bool(self.in_contact or self.touching)
            if sensed:
                next_sweep += period
                ranges = self.sense.sweep(self.true, self.rng)
                if self.link is not None:
                    self.link.post(t, ranges, self.mean, self.cov)
            if sweep:
                prior_mean, prior_cov = self.mean, self.cov
                seen = None  # the posterior of the sweep's instant, when that was earlier
                if self.link is None:
                    self.mean, self.cov, _ = self.sense.correct(
                        ranges, self.mean, self.cov, self.tracked, wide=False
                    )
                else:
                    ranges, self.mean, self.cov, *at = self.link.fuse(
                        t, self.sense, self.mean, self.cov, self.tracked
                    )
                    seen = (at[0], at[1])
                if self.sense.paper:  # two sweeps' estimates, each with its own error
                    prior_cov = prior_cov + self.cov
                self.sweep_times.append(t)
                if self._track_checks(prior_mean, prior_cov, ranges[0], seen):
                    self._forget_merged(t, period)
                    self._forget_inconsistent(t, period, prior_mean, prior_cov, ranges[0], seen)
                if t >= self.search_at - 1e-9 and not self.tracked[1:].all():
                    self._search(t, ranges)
                self._bind(ticker)
                code |= ticker.arrivals(tick)
                lap("execute: sense")
            if code & _tick.ARRIVALS:
                self._arrival_events(t, np.flatnonzero(ticker.new), np.flatnonzero(ticker.lost))
            self._record(t)
            self.end_time = t
            lap("execute: record")
            if tick % 20 == 0:
                yield min(1.0, t / (2.0 * expect))
            if self.closed and code & _tick.FINISHED:
                break
        else:
            if not self._done():
                self._fail(self.end_time, f"time limit of {m.time_limit:g} s reached")
        self.min_sep = ticker.min_sep

    # ------------------------------------------------------------------ pieces

    def _make_tick(self, taus: np.ndarray, clear: float, v_max: float, tol: float) -> _tick.Tick:
        """The compiled tick of this execution, with the module's settings as they are
        now, bound to its arrays."""
        m, g = self.s.motion, self.s.robot
        odo = g.odometry_noise
        vmax = np.full(self.n1, v_max) if self.speed is None else self.speed
        ticker = _tick.Tick(
            self.n1, rng=self.rng, dt=m.dt, every=max(1, round(m.supervision_interval / m.dt)),
            taus=taus, closed=self.closed, hold=HOLD_CLEARED_SPEED,
            obstacles=not self.field.empty, lookahead=m.lookahead,
            wheel_radius=g.wheel_radius, axle=g.axle_length, max_wheel_speed=g.max_wheel_speed,
            v_max=v_max, vmax=vmax, window=guidance._WINDOW,
            span=int(math.ceil(m.lookahead / guidance.SAMPLE)) + 2,
            slow_down=guidance._SLOW_DOWN, creep=guidance._CREEP, aligned=guidance.ALIGNED,
            turn_in_place=guidance.TURN_IN_PLACE, replan_distance=m.replan_distance,
            travel=odo.travel, turn=odo.turn, clear=clear, hard=self.hard, slack=SLACK,
            doubt_sigma=DOUBT_SIGMA, unseen_doubt=_UNSEEN_DOUBT * g.radius, patience=PATIENCE,
            max_replans=MAX_REPLANS, deadlock=_DEADLOCK, stop=STOP_FRACTION * tol, tol=tol,
            confidence=m.arrival_sigma, contact=2.0 * g.radius - 1e-9,
            wants_to_move=_WANTS_TO_MOVE, on_vertex=_ON_VERTEX, finished=_FINISHED,
            queue=np.array(self.queue, dtype=np.int64), moving=MOVING, waiting=WAITING,
            settling=SETTLING, arrived=ARRIVED, min_sep=self.min_sep,
            comms=None if self.link is None else self.link.commands(),
        )  # fmt: skip
        ticker.contacts_pending = bool(self.in_contact or self.touching)
        ticker.doubt_sigma[:] = self.doubt_sigma
        self.doubt_sigma = ticker.doubt_sigma  # one array: Python lowers it in place
        ticker.priority[:] = self.priority
        self.priority = ticker.priority
        self._bind(ticker)
        return ticker

    def _bind(self, ticker: _tick.Tick) -> None:
        """Hand the tick the arrays it works on: Python may have replaced some (a
        correction returns new estimates, a re-plan new polylines ...)."""
        lines = self.lines
        assert lines.spinning is not None
        if self._promoted_mask.sum() != len(self.promoted):  # robots are only ever added
            self._promoted_mask[list(self.promoted)] = True
        ticker.bind(
            self.true, self.mean, self.cov, self.tracked, self.state, self.goal, lines.xy,
            lines.s, lines.count, lines.corner, lines.progress, lines.spinning, self.cleared,
            self.cleared_speed, self.waited, self.replans, self.travelled, self.arrived_at,
            self.sense.trans, np.ascontiguousarray(self.unseen, dtype=np.float64),
            self._promoted_mask,
        )  # fmt: skip

    def _check_events(
        self,
        ticker: _tick.Tick,
        code: int,
        t: float,
        taus: np.ndarray,
        clear: float,
        v_max: float,
    ) -> bool:
        """The check at ``t`` where the tick left it to Python (``code``): SUPERVISE, its
        consequences from the tick's arrays (with obstacles, the whole check), then who
        is cleared at what speed and the count of checks nobody could move in; either
        way a deadlock's re-route. False: the run failed in a deadlock."""
        active = ticker.active.copy()
        waits = ticker.vs_standing.copy()
        if code == _tick.SUPERVISE:
            if self.field.empty:
                ok = self._after_check(
                    t, active, ticker.ok_all.copy(), ticker.vs_standing.copy(),
                    ticker.here.copy(), ticker.remaining.copy(),
                )  # fmt: skip
            else:
                ok = self._supervise(t, active, ticker.v, ticker.w, taus, clear, v_max)
                waits = self._waits
            self.cleared_speed = np.where(ok, ticker.v, 0.0)
            ticker.idle = 0 if ok.any() or not active.any() else ticker.idle + 1
        if ticker.idle >= _DEADLOCK and self._resolve_deadlock(t, active, waits):
            ticker.idle = 0
        if ticker.idle >= _DEADLOCK:
            names = ", ".join(f"F{k}" for k in np.flatnonzero(active))
            self._fail(t, f"deadlock at t = {t:.2f} s: {names} cannot move without a contact")
            return False
        return True

    def _done(self) -> bool:
        return bool(_FINISHED[self.state[1:]].all())

    def _supervise(
        self,
        t: float,
        active: np.ndarray,
        v: np.ndarray,
        w: np.ndarray,
        taus: np.ndarray,
        clear: float,
        v_max: float,
    ) -> np.ndarray:
        """The leader's check at ``t`` of the followers ``active`` driving (v, w), and
        what follows from it (`_after_check`); returns who is cleared."""
        if self.field.empty:
            ok_all, vs_s, here, remaining = _supervision.supervise(
                self.mean, self.tracked, self.cov, self.closed, v, w, taus, active,
                self.lines.s, self.lines.count, self.lines.progress, v_max,
                np.ascontiguousarray(self.unseen, dtype=np.float64), self.doubt_sigma,
                _UNSEEN_DOUBT * self.s.robot.radius, clear, self.hard, SLACK, self.priority,
            )  # fmt: skip
        else:
            ok_all, vs_s, here, remaining = self._crowding_with_obstacles(
                active, v, w, taus, clear, v_max
            )
        return self._after_check(t, active, ok_all, vs_s, here, remaining)

    def _after_check(
        self,
        t: float,
        active: np.ndarray,
        ok_all: np.ndarray,
        vs_s: np.ndarray,
        here: np.ndarray,
        remaining: np.ndarray,
    ) -> np.ndarray:
        """What a check (`_supervise`'s arrays) sets off: a follower stuck for long is
        routed round who stands in its way, queued robots in the way of the one moving
        go too, waits and resumes are recorded, and the cleared go."""
        self._waits = vs_s
        ok = ok_all[: self.n1]
        remaining = remaining[: self.n1]
        stuck = np.flatnonzero(active & ~ok)
        if stuck.size:
            if ok.any():
                stuck = stuck[self.waited[stuck] >= PATIENCE]
            stuck = stuck[np.lexsort((stuck, -remaining[stuck]))]
        if self.queue and stuck.size and not ok.any():
            # one at a time, but queued robots in the way of the one moving go too
            head = int(stuck[0])
            wanting = _WANTS_TO_MOVE[self.state]
            ahead = [
                int(j)
                for j in blockers(head, vs_s, here)
                if j < self.n1 and wanting[j] and j in self.queue and j not in self.promoted
            ]
            if ahead:
                self.promoted.update(ahead)
                stuck = stuck[:0]
        for k in stuck:
            if self.replans[k] >= MAX_REPLANS:
                continue
            if np.any(ok_all[blockers(int(k), vs_s, here)]):
                continue  # someone in the way is about to move: wait for them
            standing = np.flatnonzero(~ok_all & (np.arange(ok_all.size) != k))
            self._reroute(t, int(k), here[standing, :2], 0.0, "around standing robots")
            if not ok.any():
                break  # nobody moves: one goes round the others, and they wait for it
        go, stop = active & ok, active & ~ok
        waiting = self.state == WAITING
        for j in np.flatnonzero((go & waiting) | (stop & ~waiting)).tolist():
            if ok[j]:
                self.events.append(Event(t, "resume", j))
            else:
                self.wait_count[j] += 1
                self.events.append(Event(t, "wait", j, None, "too close ahead"))
        self.waited[go] = 0
        self.waited[stop] += 1
        self.state[go] = MOVING
        self.state[stop] = WAITING
        self.cleared = ok
        return ok

    def _crowding_with_obstacles(
        self,
        active: np.ndarray,
        v: np.ndarray,
        w: np.ndarray,
        taus: np.ndarray,
        clear: float,
        v_max: float,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """`_supervision.supervise` in a scene with obstacles: obstacles are robots that never
        move, so who would crowd one stands this interval, and the others are judged
        against where it stands."""
        here = np.where(
            self.tracked[:, None] | (np.arange(self.n1) == 0)[:, None], self.mean, np.nan
        )
        future = predict_positions(np.nan_to_num(here), v, w, taus)
        future[~active] = here[~active, None, :2]
        doubt = self._doubt()
        remaining = self.lines.remaining() / v_max + self.priority
        r = self.s.robot.radius
        margin = self.s.motion.safety_margin
        fixed = crowding_fixed(
            here, future, active, self.field.clearance, r + margin, r + 0.5 * margin, doubt
        )
        movers = active & ~fixed
        future[fixed] = here[fixed, None, :2]
        u = self.unseen.shape[0]
        if u:
            # robots seen but not identified stand where they were seen, rows n1...
            here = np.vstack((here, np.column_stack((self.unseen, np.zeros(u)))))
            future = np.concatenate(
                (future, np.repeat(self.unseen[:, None, :], future.shape[1], axis=1))
            )
            doubt = np.concatenate((doubt, np.full(u, _UNSEEN_DOUBT * self.s.robot.radius)))
            remaining = np.concatenate((remaining, np.zeros(u)))
            movers = np.concatenate((movers, np.zeros(u, dtype=bool)))
        vs_f, vs_s = crowding(here[:, :2], future, movers, clear, self.hard, doubt)
        ok_all = clear_to_move(vs_f, vs_s, movers, remaining)
        return ok_all, vs_s, here, remaining

    def _doubt(self) -> np.ndarray:
        """Per robot, `doubt_sigma` (`DOUBT_SIGMA`, less after a deadlock) standard
        deviations of the leader's position estimate (major axis).

        Closed loop only: open loop drives blind on dead reckoning, as the engine before
        the closed loop did, and its doubt would only grow until nobody could move."""
        if not self.closed:
            return np.zeros(self.n1)
        return np.where(self.tracked, self.doubt_sigma * _major_sigma(self.cov), 0.0)

    def _reroute(
        self,
        t: float,
        k: int,
        obstacles: np.ndarray,
        turn: float,
        why: str,
        room: float = _ROUTE_ROOM,
        via: tuple[float, float] | None = None,
    ) -> None:
        """Re-plan follower ``k``'s route from its estimate to its vertex (through
        ``via`` first, if given) around the standing robots ``obstacles`` (kept 2 r +
        margin + ``room``) and the scene's obstacles, backing off first from one it is
        too close to."""
        s = self.s
        r = s.robot.radius
        clear = 2.0 * r + s.motion.safety_margin
        start = (float(self.mean[k, 0]), float(self.mean[k, 1]), float(self.mean[k, 2]))
        first: list[Path] = []
        obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
        obs = obs[np.isfinite(obs).all(axis=1)]
        if len(obs) and turn == 0.0:
            # Inside the room the route keeps from someone (robots stop at about the
            # clearance): back off straight away from the nearest one first, or every
            # way round starts by grazing it (or, from deeper inside a deadlock's wider
            # room, by closing in on it).
            d = libm.hypot(obs[:, 0] - start[0], obs[:, 1] - start[1])
            j = int(np.argmin(d))
            if 0.0 < d[j] < clear + room:
                away = (np.array(start[:2]) - obs[j]) / d[j]
                esc = np.array(start[:2]) + (clear + (room + 1.0) - d[j]) * away
                w, h = s.arena.width, s.arena.height
                free = self.field.empty or self.field.clearance(esc)[0] > r + s.motion.safety_margin
                if r < esc[0] < w - r and r < esc[1] < h - r and free:
                    first = [plan_path(start, (float(esc[0]), float(esc[1])), 0.0)]
                    start = first[0].pose_at(first[0].length)
        if not self.field.empty:
            # Closer to an obstacle than routes keep (supervision stopped it there): back
            # off straight away from it first, as from a robot.
            grow = r + s.motion.safety_margin + OBSTACLE_ROUTE_EXTRA
            here = np.array(start[:2])
            gap = float(self.field.clearance(here)[0])
            if gap < grow:
                esc = here + (grow + 1.0 - gap) * self.field.away(here)[0]
                w, h = s.arena.width, s.arena.height
                if (
                    r < esc[0] < w - r
                    and r < esc[1] < h - r
                    and (self.field.clearance(esc)[0] > grow)
                ):
                    first.append(plan_path(start, (float(esc[0]), float(esc[1])), 0.0))
                    start = first[-1].pose_at(first[-1].length)
        if via is not None:
            size = (s.arena.width, s.arena.height)
            first += route(start, via, turn, obstacles, clear + room, size, r + 1.0, self.fixed)
            start = first[-1].pose_at(first[-1].length)
        parts = first + route(
            start,
            (float(self.goal[k, 0]), float(self.goal[k, 1])),
            turn,
            obstacles,
            clear + room,
            (s.arena.width, s.arena.height),
            r + 1.0,
            self.fixed,
        )
        rt = Route(parts)
        self.routes[k] = rt
        self.lines = replace_line(self.lines, k, polyline(rt, self.raster), self.span)
        self.replans[k] += 1
        self.waited[k] = 0
        self.state[k] = REPLANNING
        self.events.append(Event(t, "replan", k, None, f"{len(parts)} parts, {why}"))

    def _resolve_deadlock(self, t: float, active: np.ndarray, waits: np.ndarray) -> bool:
        """Nobody has moved for `_DEADLOCK` intervals (``waits``: the last check's
        wait-for graph, [k, j] when k cannot move for j standing where it is). The
        resolutions, the first that is left each time: everyone who wants to move is
        routed round the others, with more room each time (`DEADLOCK_REROUTES` times); a
        sequential method's queue gives way (every queued follower that wants to move
        goes); the robots of the deadlock are kept apart by half the doubt they were and
        routed round the others again, room for their doubts included
        (`DOUBT_RELAXATIONS` times). False: none is left, the run fails. Whichever it
        is, a follower the leader has lost (or never found) is looked for again at the
        next sweep (`_search`): it stopped where it was lost, and may be in the way."""
        if DEADLOCK_SEARCH and self.closed and not self.tracked[1:].all():
            self.search_at = min(self.search_at, t)
        if self._reroute_deadlocked(t, active):
            return True
        if self.queue:
            wanting = _WANTS_TO_MOVE[self.state]
            late = [j for j in self.queue if wanting[j] and j not in self.promoted]
            if late:
                self.promoted.update(late)
                names = ", ".join(f"F{j}" for j in late)
                self.events.append(
                    Event(t, "deadlock", 0, None, f"the queue gives way: {names} go too")
                )
                return True
        if self._yield(t, active, waits):
            return True
        return self._relax_doubt(t, active, waits)

    def _yield(self, t: float, active: np.ndarray, waits: np.ndarray) -> bool:
        """A cycle of waits among the followers that want to move: the one of it with the
        lowest priority (least remaining travel) backs off along the way it came, to a
        place at least `YIELD_ROOM` beyond the clearance (widened by its doubt and the
        largest of theirs) from the route ahead of every other robot of the cycle
        (`_place_aside`), then goes on to its vertex; the next
        robot of the cycle goes first from then on
        (`YIELD_PRIORITY` seconds added to its remaining travel in the priority rule);
        at most `MAX_YIELDS` times a run. False: no cycle, no such place, or no more."""
        if self.yields >= MAX_YIELDS:
            return False
        n1 = self.n1
        ring = wait_for_cycle(waits[:n1, :n1] & active[:, None] & active[None, :])
        if len(ring) < 2:
            return False
        rem = self.lines.remaining()
        k = min(ring, key=lambda i: (self.priority[i], rem[i], -i))
        ahead = ring[(ring.index(k) + 1) % len(ring)]
        s = self.s
        r = s.robot.radius
        clear = 2.0 * r + s.motion.safety_margin
        lines = self.lines
        ways = []
        for j in ring:
            if j == k:
                continue
            a, b = int(lines.progress[j]), max(int(lines.count[j]), 1)
            ways.append(lines.xy[j, a:b])
            ways.append(self.mean[j : j + 1, :2])
        way = np.vstack(ways)
        doubt = self._doubt()
        most = max(float(doubt[j]) for j in ring if j != k)
        back = self._place_aside(k, way, clear + YIELD_ROOM + float(doubt[k]) + most)
        if back is None:
            return False
        self.yields += 1
        self.priority[ahead] += YIELD_PRIORITY
        known = self.tracked.copy()
        known[0] = True
        known[k] = False
        standing = np.vstack((self.mean[known, :2], self.unseen))
        self._reroute(t, k, standing, 0.0, "backing off", _ROUTE_ROOM, back)
        cycle = " -> ".join(f"F{i}" for i in ring)
        why = f"a cycle of waits ({cycle}): F{k} backs off, F{ahead} goes first"
        self.events.insert(len(self.events) - 1, Event(t, "deadlock", 0, None, why))
        return True

    def _place_aside(self, k: int, way: np.ndarray, room: float) -> tuple[float, float] | None:
        """Where follower ``k`` can wait out of the way: at least ``room`` from every
        point of ``way`` (the others' routes ahead), inside the arena, clear of the
        scene's obstacles and of the standing robots, and not where it stands. Tried in
        order: its estimates from the latest back (every fifth frame: the way it came),
        each where it was and then ``room`` to one side of it in eight directions (east
        first, anticlockwise); None if none is."""
        s = self.s
        r = s.robot.radius
        w, h = s.arena.width, s.arena.height
        known = self.tracked.copy()
        known[0] = True
        known[k] = False
        others = np.vstack((self.mean[known, :2], self.unseen))
        clear = 2.0 * r + s.motion.safety_margin
        steps = [(0.0, 0.0)] + [
            (room * libm.cos(a), room * libm.sin(a)) for a in np.arange(8) * (np.pi / 4)
        ]
        here = self.mean[k, :2]
        seen: set[tuple[float, float]] = set()
        for frame in reversed(self.est_frames[::5]):
            p = frame[k, :2]
            if not np.isfinite(p).all():
                break
            for dx, dy in steps:
                q = (float(p[0] + dx), float(p[1] + dy))
                key = (round(q[0], 0), round(q[1], 0))
                if key in seen:
                    continue
                seen.add(key)
                if float(libm.hypot(q[0] - here[0], q[1] - here[1])) < 1.0:
                    continue  # where it stands: that is no way out
                if not (r + 1.0 < q[0] < w - r - 1.0 and r + 1.0 < q[1] < h - r - 1.0):
                    continue
                if float(libm.hypot(way[:, 0] - q[0], way[:, 1] - q[1]).min()) < room:
                    continue
                if (
                    len(others)
                    and float(libm.hypot(others[:, 0] - q[0], others[:, 1] - q[1]).min())
                    < clear + YIELD_ROOM
                ):
                    continue
                grow = r + s.motion.safety_margin + OBSTACLE_ROUTE_EXTRA + 1.0
                if not self.field.empty and self.field.clearance(np.array([q]))[0] < grow:
                    continue
                return q
        return None

    def _relax_doubt(self, t: float, active: np.ndarray, waits: np.ndarray) -> bool:
        """Halve the doubt the supervision adds for the robots of a deadlock (the
        followers that want to move, the robots they wait for, and those of the wait-for
        cycle if there is one), then route each follower that wants to move round the
        others with room for its doubt and the largest of theirs; at most
        `DOUBT_RELAXATIONS` times a run. False: no more."""
        if self.doubt_relaxations >= DOUBT_RELAXATIONS:
            return False
        n1 = self.n1
        ring = wait_for_cycle(waits[:n1, :n1] & active[:, None])
        involved = active | waits[:n1][active].any(axis=0)[:n1]
        involved[ring] = True
        involved[0] = False
        self.doubt_relaxations += 1
        self.doubt_sigma[involved] *= 0.5
        names = ", ".join(f"F{k}" for k in np.flatnonzero(involved))
        cycle = " (a cycle of waits: " + " -> ".join(f"F{k}" for k in ring) + ")" if ring else ""
        why = f"{names} kept apart by half the doubt{cycle}"
        self.events.append(Event(t, "deadlock", 0, None, why))
        doubt = self._doubt()
        rounds = DEADLOCK_REROUTES + self.doubt_relaxations
        for k in np.flatnonzero(active).tolist():
            others, standing = self._standing_but(k)
            most = float(doubt[others].max()) if others.any() else 0.0
            if self.unseen.shape[0]:
                most = max(most, _UNSEEN_DOUBT * self.s.robot.radius)
            room = _ROUTE_ROOM + DEADLOCK_ROOM * rounds + float(doubt[k]) + most
            self._reroute(t, k, standing, 0.0, f"around standing robots, {room:.3g} units "
                          "of room with their doubts: nobody could move", room)  # fmt: skip
        return True

    def _reroute_deadlocked(self, t: float, active: np.ndarray) -> bool:
        """Nobody has moved for `_DEADLOCK` intervals: route every follower that wants to
        move around all the others where they stand, with `DEADLOCK_ROOM` more room for
        each time this happened, at most `DEADLOCK_REROUTES` times. False: no more."""
        if self.deadlock_reroutes >= DEADLOCK_REROUTES:
            return False
        self.deadlock_reroutes += 1
        room = _ROUTE_ROOM + DEADLOCK_ROOM * self.deadlock_reroutes
        for k in np.flatnonzero(active).tolist():
            _, standing = self._standing_but(k)
            why = f"around standing robots, {room:g} units of room: nobody could move"
            self._reroute(t, k, standing, 0.0, why, room)
        return True

    def _standing_but(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The robots a deadlock's re-route of follower k goes round: which of the known
        robots (the leader and the tracked followers) are the others, and where those
        and the unseen points stand."""
        others = self.tracked.copy()
        others[0] = True
        others[k] = False
        return others, np.vstack((self.mean[others, :2], self.unseen))

    def _replan_if_off(self, t: float, rows: np.ndarray, cross: np.ndarray, go: np.ndarray) -> None:
        off = rows[(cross > self.s.motion.replan_distance) & go[rows]]
        for k in off:
            leader = np.array([[self.s.leader.x, self.s.leader.y]])
            self._reroute(t, int(k), leader, self.s.robot.turn_radius, "off its path")
            self.state[k] = MOVING

    def _check_arrivals(self, t: float, tol: float) -> None:
        """A mover whose estimate is within `STOP_FRACTION` of the tolerance stops and
        settles; closed loop, it arrives when the estimate is within the tolerance by
        ``motion.arrival_sigma`` of its major axis, and it drives again when the estimate
        leaves the tolerance. Open loop, stopping is arriving. (`_kinematics.arrivals`.)"""
        new_arrivals, lost_it = _kinematics.arrivals(
            self.mean, self.goal, self.cov, self.state, self.tracked, self.closed,
            STOP_FRACTION * tol, tol, self.s.motion.arrival_sigma, _WANTS_TO_MOVE, _ON_VERTEX,
            SETTLING, ARRIVED, MOVING,
        )  # fmt: skip
        self.arrived_at[new_arrivals] = t
        self.arrived_at[lost_it] = np.nan
        self.lines.progress[lost_it] = 0
        self._arrival_events(t, new_arrivals, lost_it)

    def _arrival_events(self, t: float, new_arrivals: np.ndarray, lost_it: np.ndarray) -> None:
        """The events of the arrival test's state changes (indices, in index order)."""
        for k in new_arrivals.tolist():
            self.events.append(Event(t, "arrival", int(k)))
        for k in lost_it.tolist():
            self.events.append(Event(t, "replan", int(k), None, "estimate left the tolerance"))

    def _search(self, t: float, ranges: np.ndarray) -> None:
        """Look for the followers not identified yet in this sweep, through the tracked
        ones (their estimates are the anchors); who is found is tracked and sent off."""
        later = [v for v in SEARCH_TIMES if v > t + 1e-9]
        self.search_at = later[0] if later else 2.0 * t
        spec = self.sense.spec
        none = np.full(ranges.shape[1], -1, dtype=np.int64)
        lead = (float(self.mean[0, 0]), float(self.mean[0, 1]), float(self.mean[0, 2]))
        unknown = (math.nan, math.nan, math.nan)
        scans = [
            Scan(spec.angles, ranges[i], none, lead if i == 0 else unknown) for i in range(self.n1)
        ]
        anchors = {
            int(k): (float(self.mean[k, 0]), float(self.mean[k, 1]), float(self.mean[k, 2]))
            for k in np.flatnonzero(self.tracked)
            if k > 0
        }
        located = loc.localize(
            scans, self.s.robot.radius, self.s.estimator, range_noise=spec.noise_frac,
            anchors=anchors, clutter=bool(self.s.obstacles), dropout=spec.dropout,
            min_range=spec.min_range,
        )  # fmt: skip
        for j, e in enumerate(located.estimates, start=1):
            if e is None or self.tracked[j]:
                continue
            self.tracked[j] = True
            self.mean[j] = (e.x, e.y, e.theta)
            self.cov[j] = np.diag(
                [_SIGMA0_XY * _SIGMA0_XY, _SIGMA0_XY * _SIGMA0_XY, _SIGMA0_THETA * _SIGMA0_THETA]
            )
            self.sense.decouple(j)
            rt = _route_around_leader(self.s, tuple(self.mean[j]), self.goal[j], None, self.fixed)
            self.routes[j] = rt
            self.lines = replace_line(self.lines, j, polyline(rt, self.raster), self.span)
            self.state[j] = MOVING
            how = "directly" if e.via is None else f"through F{e.via}"
            self.events.append(Event(t, "found", j, e.via, f"identified {how}"))
        # where the robots not identified stand now, from this sweep: one never found
        # stands where the first sweep saw it, but one forgotten stopped where it was,
        # which its estimate may not say (`_forget_inconsistent`)
        known = self.tracked.copy()
        known[0] = True
        self.unseen = _unseen_robots(
            located, self.mean, known, self.s.robot.radius, self.sense.near(ranges)
        )

    def _track_checks(
        self,
        prior_mean: np.ndarray,
        prior_cov: np.ndarray,
        ranges0: np.ndarray,
        seen: tuple[np.ndarray, np.ndarray] | None,
    ) -> bool:
        """Would `_forget_merged` or `_forget_inconsistent` forget anyone after this
        sweep? One compiled call with their arithmetic (`_estimation.track_checks`);
        they run, in that order, only where it says so."""
        sense = self.sense
        at_mean, at_cov = (self.mean, self.cov) if seen is None else seen
        found = _estimation.track_checks(
            self.tracked, self.mean, self.cov, prior_mean, prior_cov, ranges0, at_mean, at_cov,
            _MERGED * self.s.robot.radius, estimation.CONSISTENCY_GATE, estimation.MISS_BEAMS,
            sense.r, sense.step, sense.noise, sense.spec.max_range,
        )  # fmt: skip
        return bool(found)

    def _forget_inconsistent(
        self,
        t: float,
        period: float,
        prior_mean: np.ndarray,
        prior_cov: np.ndarray,
        ranges0: np.ndarray,
        seen: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """Followers the leader no longer believes it tracks: this sweep moved the
        estimate by more than `estimation.CONSISTENCY_GATE` (the robot seen where this
        one was expected moves otherwise than this one was told to), or at least
        `estimation.MISS_BEAMS` of the leader's beams, and half of those that returned,
        saw through the estimated disc (the leader's sweep ``ranges0``; nobody there;
        the discs where the sweep's posterior ``seen`` puts them, for a sweep taken
        earlier over the Wi-Fi, else where they are now). The leader forgets them as
        `_forget_merged` does: they stop, the others keep clear of them, and `_search`
        looks for them."""
        fol = np.flatnonzero(self.tracked)
        fol = fol[fol > 0]
        if fol.size == 0:
            return
        d2 = estimation.update_distances(prior_mean[fol], prior_cov[fol], self.mean[fol])
        sense = self.sense
        at_mean, at_cov = (self.mean, self.cov) if seen is None else seen
        back, through = estimation.leader_misses(
            ranges0, at_mean, at_cov, fol, sense.r, sense.step, sense.noise,
            sense.spec.max_range,
        )  # fmt: skip
        moved = d2 > estimation.CONSISTENCY_GATE
        absent = (through >= estimation.MISS_BEAMS) & (2 * through >= back)
        if not (moved | absent).any():
            return
        gone = []
        for i in np.flatnonzero(moved | absent).tolist():
            k = int(fol[i])
            if moved[i]:
                why = f"a sweep moved its estimate {math.sqrt(d2[i]):.1f} sigma"
            else:
                why = f"{through[i]} of the leader's {back[i]} beams there saw through it"
            self.events.append(Event(t, "lost", k, None, why + ": not the robot believed"))
            gone.append(k)
        self._forget(gone)
        if self.sense.paper:
            # No filter follows a wrong robot here: a sweep that moved an estimate that
            # far is eqs. 16-21 off (a disc partly hidden, say), and the robot may stand
            # where it was expected as well as where this sweep put it. Until the next
            # search re-reads the sweep, the others keep clear of both.
            was = [prior_mean[int(fol[i]), :2] for i in np.flatnonzero(moved)]
            if was:
                self.unseen = np.vstack((self.unseen, np.array(was)))
        self.search_at = min(self.search_at, t + period)

    def _forget(self, gone: list[int]) -> None:
        for k in gone:
            self.sense.decouple(k)
            self.tracked[k] = False
            self.cleared[k] = False  # found again, it waits for supervision to clear it
            self.state[k] = LOST
            self.arrived_at[k] = np.nan
            self.unseen = np.vstack((self.unseen, self.mean[k : k + 1, :2]))

    def _forget_merged(self, t: float, period: float) -> None:
        """Two tracked estimates on one disc (centres closer than `_MERGED` radii): two
        robots cannot stand there, so one estimate has followed the other robot's hits
        (after a contact, say). The leader cannot tell which, so it forgets both: they
        stop where they are, the others keep clear of them there, and the next sweep
        looks for them again (`_search`)."""
        fol = np.flatnonzero(self.tracked)
        fol = fol[fol > 0]
        if fol.size < 2:
            return
        xy = np.ascontiguousarray(self.mean[fol, :2])
        a, b, d = _estimation.merged_pairs(xy, _MERGED * self.s.robot.radius)
        if a.size == 0:
            return
        gone: list[int] = []
        for i, j, dij in zip(a.tolist(), b.tolist(), d.tolist(), strict=True):
            for k, other in ((fol[i], fol[j]), (fol[j], fol[i])):
                k, other = int(k), int(other)
                self.events.append(
                    Event(t, "lost", k, other, f"estimates {dij:.2f} apart, on one disc")
                )
                if k not in gone:
                    gone.append(k)
        self._forget(gone)
        self.search_at = min(self.search_at, t + period)

    def _correction_round(self, t: float, tol: float) -> bool:
        """Open loop: one sweep, a fresh re-localisation, and who is off goes back."""
        if self.corrections >= self.s.motion.max_corrections:
            return False
        self.corrections += 1
        ranges = self.sense.sweep(self.true, self.rng)
        self.mean, self.cov, _ = self.sense.correct(
            ranges, self.mean, self.cov, self.tracked, wide=True
        )
        self.sweep_times.append(t)
        fol = np.flatnonzero(self.tracked)
        d = libm.hypot(self.mean[fol, 0] - self.goal[fol, 0], self.mean[fol, 1] - self.goal[fol, 1])
        back = fol[d > 0.5 * tol]
        leader = np.array([[self.s.leader.x, self.s.leader.y]])
        for k in back:
            self.arrived_at[k] = np.nan
            self._reroute(t, int(k), leader, self.s.robot.turn_radius, "correction round")
            self.state[k] = MOVING
        return bool(back.size > 0)

    def _contacts(self, t: float) -> None:
        """Contacts between robots, and with obstacles, that begin now (events); the
        closest approach is the tick's (``min_sep``)."""
        _, a_in, b_in, d_in = _supervision.close_pairs(
            np.ascontiguousarray(self.true[:, :2]), 2.0 * self.s.robot.radius - 1e-9
        )
        if a_in.size == 0 and not self.in_contact and not self.touching and self.field.empty:
            return  # no contact now, none before: nothing to record
        d = dict(zip(zip(a_in.tolist(), b_in.tolist(), strict=True), d_in.tolist(), strict=True))
        now = set(d)
        for a, b in sorted(now - self.in_contact):
            self.collisions += 1
            self.events.append(Event(t, "collision", b, a, f"centres {d[a, b]:.2f} apart"))
        self.in_contact = now
        if self.touching or (
            not self.field.empty
            and self.field.clearance(self.true[:, :2]).min() < self.s.robot.radius - 1e-9
        ):
            gap = self.field.per_obstacle(self.true[:, :2])
            touch = gap < self.s.robot.radius - 1e-9
            pairs = set(zip(*(x.tolist() for x in np.nonzero(touch)), strict=True))
            for k, j in sorted(pairs - self.touching):
                self.obstacle_contacts += 1
                why = f"obstacle {j}: the centre {max(gap[k, j], 0.0):.2f} from it"
                self.events.append(Event(t, "obstacle", k, None, why))
            self.touching = pairs

    def _record(self, t: float) -> None:
        self.times.append(t)
        self.frames.append(self.true.copy())
        self.est_frames.append(self.mean.copy())
        self.cov_frames.append(self.cov.copy())
        self.state_frames.append(self.state.copy())

    def _fail(self, t: float, why: str) -> None:
        self.failure = why
        self.events.append(Event(t, "failure", 0, None, why))


def execute(
    scenario: Scenario,
    goals: np.ndarray,
    *,
    believed: np.ndarray | None = None,
    rng: np.random.Generator | None = None,
) -> _Execution:
    """Step 4 alone, from the scenario's true poses: follower j drives to ``goals[j - 1]``
    on the leader's visible-tangent route, the leader believing the poses ``believed``
    (default: the truth; NaN rows are followers it does not know, which it cannot guide
    and which are no obstacle it knows of). Returns the finished execution (``times``,
    ``frames``, ``events``, ``failure``, ``collisions``, ...), for tests and notebooks."""
    validate(scenario)
    _one_blas_thread()
    true0 = scenario.poses()
    mean = true0.copy() if believed is None else np.array(believed, dtype=float)
    n1 = true0.shape[0]
    tracked = np.isfinite(mean).all(axis=1)
    tracked[0] = False
    cov = np.zeros((n1, 3, 3))
    cov[tracked] = np.diag([1e-4, 1e-4, 1e-6])
    goal_xy = np.full((n1, 2), np.nan)
    goal_xy[1:] = goals
    fixed = _fixed_obstacles(scenario, ObstacleField.of(scenario.obstacles))
    paths = [
        _route_around_leader(scenario, tuple(mean[k]), goal_xy[k], None, fixed)
        if tracked[k]
        else None
        for k in range(1, n1)
    ]
    rng = np.random.default_rng(scenario.seed) if rng is None else rng
    ex = _Execution(
        scenario, _Sensor(scenario), rng, true0, mean, cov, tracked, goal_xy, paths, None
    )
    drain(ex.run(None))
    return ex


def _unseen_robots(
    located: loc.Localization,
    est: np.ndarray,
    tracked: np.ndarray,
    radius: float,
    near: tuple[np.ndarray, np.ndarray, float] | None = None,
) -> np.ndarray:
    """(k, 2): robots a sweep saw (clusters of the leader's and the localised followers'
    scans, carried into the arena with their estimates) that are none of the robots the
    leader knows; one point per robot (points within r of each other merge). Followers
    not localised stand still until found, so supervision keeps clear of them there.
    ``near`` (the paper's estimator: the sweep's ranges, the beams' angles and the
    minimum range): a disc a scanner saw as two arcs, its face inside the minimum
    range, is one robot where `paper_localisation` puts it, not two beside it; and of
    points that merge, one from a disc seen whole is kept before one from a disc partly
    hidden (whose centre eqs. 16-21 put up to r to one side)."""
    known = tracked.copy()
    known[0] = True
    if known.all():
        return np.zeros((0, 2))
    pts: list[tuple[float, float]] = []
    hidden: list[tuple[float, float]] = []
    for i in np.flatnonzero(known):
        x, y, th = est[i]
        c, s = libm.fcos(th), libm.fsin(th)
        seen = list(located.clusters[i])
        if near is not None:
            seen = paper_localisation.join_near(seen, near[0][i], near[1], radius, near[2])
        for cl in seen:
            u, w = cl.centre_local
            (hidden if near is not None and cl.partial else pts).append(
                (x + c * u - s * w, y + s * u + c * w)
            )
    pts += hidden
    kept: list[tuple[float, float]] = []
    ref = est[known, :2]
    for p in pts:
        if np.min(libm.hypot(ref[:, 0] - p[0], ref[:, 1] - p[1])) <= 1.5 * radius:
            continue  # a robot the leader knows
        if all(math.hypot(p[0] - q[0], p[1] - q[1]) > radius for q in kept):
            kept.append(p)
    return np.array(kept, dtype=float).reshape(-1, 2)


def _no_lap(name: str) -> None:
    pass


def _major_sigma(cov: np.ndarray) -> np.ndarray:
    """The standard deviation along the major axis of each (x, y) block of ``cov``."""
    cxy = cov[:, :2, :2]
    tr = cxy[:, 0, 0] + cxy[:, 1, 1]
    det = cxy[:, 0, 0] * cxy[:, 1, 1] - cxy[:, 0, 1] ** 2
    major = 0.5 * tr + np.sqrt(np.maximum(0.25 * tr * tr - det, 0.0))
    return np.asarray(np.sqrt(np.maximum(major, 0.0)))


def _route_around_leader(
    scenario: Scenario,
    start: tuple[float, ...],
    goal: np.ndarray,
    turn_radius: float | None = None,
    fixed: Inflated | None = None,
) -> Route:
    """The visible-tangent route from ``start`` to ``goal`` that keeps clear of the leader,
    which stands still in the formation's middle (Step 3; see `routing`), and of the
    scene's obstacles ``fixed`` (inflated, `_fixed_obstacles`); ``turn_radius``
    defaults to the robots' (CAPT's straight lines use 0: a turn in place, then the line)."""
    r = scenario.robot.radius
    parts = route(
        (float(start[0]), float(start[1]), float(start[2])),
        (float(goal[0]), float(goal[1])),
        scenario.robot.turn_radius if turn_radius is None else turn_radius,
        [(scenario.leader.x, scenario.leader.y)],
        2.0 * r + scenario.motion.safety_margin + 1.0,
        (scenario.arena.width, scenario.arena.height),
        r + 1.0,
        fixed,
    )
    return Route(parts)


def _fixed_obstacles(scenario: Scenario, field: ObstacleField) -> Inflated | None:
    """The scene's obstacles grown by r + margin + `OBSTACLE_ROUTE_EXTRA` for routes."""
    if field.empty:
        return None
    grow = scenario.robot.radius + scenario.motion.safety_margin + OBSTACLE_ROUTE_EXTRA
    return Inflated.of(field, grow)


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
    est0: np.ndarray,
    ex: _Execution,
) -> tuple[tuple[FollowerResult, ...], Metrics]:
    n = scenario.n_followers
    true0 = scenario.poses()
    final = ex.true
    tol = scenario.motion.goal_tolerance
    followers = []
    arrivals = []
    reasons = [ex.failure] if ex.failure else []
    err0 = np.full(n, np.nan)
    err1 = np.full(n, np.nan)
    for i in range(n):
        k = i + 1
        g = goals[assignment.goal_of[i]]
        off = math.hypot(final[k, 0] - g[0], final[k, 1] - g[1])
        believed = ex.state[k] == ARRIVED
        arrived = bool(ex.tracked[k]) and off <= tol and believed
        if not ex.tracked[k]:
            reasons.append(f"F{k} was not localised")
        elif not believed:
            reasons.append(f"F{k} did not arrive (it ended {off:.2f} from its vertex)")
        elif not arrived:
            reasons.append(f"F{k} ended {off:.2f} from its vertex, believed within tolerance")
        arrival = float(ex.arrived_at[k]) if arrived else math.nan
        arrivals.append(arrival)
        if ex.tracked[k]:
            err0[i] = math.hypot(est0[k, 0] - true0[k, 0], est0[k, 1] - true0[k, 1])
            err1[i] = math.hypot(ex.mean[k, 0] - final[k, 0], ex.mean[k, 1] - final[k, 1])
        e = located.estimates[i]
        followers.append(
            FollowerResult(
                robot=k,
                true_pose=_pose(true0[k]),
                estimated_pose=None if e is None else _pose(est0[k]),
                goal_index=int(assignment.goal_of[i]),
                goal=(float(g[0]), float(g[1])),
                path_length=float(ex.travelled[k]),
                arrival_time=arrival,
                waits=int(ex.wait_count[k]),
                final_pose=_pose(final[k]),
                final_estimate=None if not ex.tracked[k] else _pose(ex.mean[k]),
                final_covariance=None
                if not ex.tracked[k]
                else tuple(tuple(float(v) for v in row) for row in ex.cov[k]),
                state=_state_name(int(ex.state[k])),
                replans=int(ex.replans[k]),
            )
        )
    if ex.collisions:
        reasons.append(f"{ex.collisions} collision{'s' if ex.collisions > 1 else ''}")
    if ex.obstacle_contacts:
        n_c = ex.obstacle_contacts
        reasons.append(f"{n_c} obstacle contact{'s' if n_c > 1 else ''}")
    success = not reasons
    completion = max(arrivals) if success else float(ex.end_time)
    ideal = ideal_time(scenario, goals)
    efficiency = 100.0 * ideal / completion if success and completion > 0 else 0.0
    if success and completion == 0:
        efficiency = 100.0
    pos_err, head_err = loc.localization_errors(located, true0[1:])
    found = ~np.isnan(err0)
    truly = sum(
        1
        for i in range(n)
        if ex.tracked[i + 1]
        and math.hypot(*(final[i + 1, :2] - goals[assignment.goal_of[i]])) <= tol
    )
    metrics = Metrics(
        success=success,
        failure="; ".join(dict.fromkeys(reasons)),
        completion_time=float(completion),
        total_path_length=float(ex.travelled[1:].sum()),
        collisions=int(ex.collisions),
        min_separation=float(ex.min_sep),
        waits=int(ex.wait_count.sum()),
        efficiency=float(efficiency),
        ideal_time=float(ideal),
        localised=int(found.sum()),
        localisation_error_mean=_mean(err0),
        localisation_error_max=float(np.nanmax(err0)) if found.any() else math.nan,
        heading_error_mean=float(np.degrees(np.nanmean(head_err)))
        if (~np.isnan(pos_err)).any()
        else math.nan,
        sum_cost=float(assignment.sum_cost),
        max_cost=float(assignment.max_cost),
        localisation_error_p95=_p95(err0),
        arrival_error_mean=_mean(err1),
        arrival_error_p95=_p95(err1),
        believed_arrived=int(np.sum(ex.state[1:] == ARRIVED)),
        truly_arrived=int(truly),
        sweeps=len(ex.sweep_times),
        replans=int(ex.replans.sum()),
        obstacle_contacts=int(ex.obstacle_contacts),
    )
    return tuple(followers), metrics


def _pose(p: np.ndarray) -> tuple[float, float, float]:
    return (float(p[0]), float(p[1]), float(p[2]))


def _mean(x: np.ndarray) -> float:
    ok = ~np.isnan(x)
    return float(x[ok].mean()) if ok.any() else math.nan


def _p95(x: np.ndarray) -> float:
    ok = ~np.isnan(x)
    return float(np.percentile(x[ok], 95)) if ok.any() else math.nan


def _state_name(code: int) -> str:
    return next(k for k, v in STATE_CODES.items() if v == code)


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
    "CONFIDENCE_SIGMA",
    "RUN_TRACE_LIMIT",
    "Run",
    "Scan",
    "compare_methods",
    "cost_matrix",
    "drain",
    "ideal_time",
    "resolve_solver",
    "simulate",
    "simulate_steps",
]
