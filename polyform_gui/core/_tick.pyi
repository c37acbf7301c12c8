"""Types of the compiled module `_tick` (``_tick.pyx``)."""

import numpy as np
from numpy.typing import NDArray

DONE: int
CORRECT: int
SUPERVISE: int
DEADLOCK: int
REPLAN: int
MOVED: int
CONTACT: int
ARRIVALS: int
FINISHED: int
CHECKED: int
START: int
RESUME_ACTIVE: int
RESUME_HOLD: int
RESUME_MOVE: int

class Tick:
    active: NDArray[np.bool_]
    v: NDArray[np.float64]
    w: NDArray[np.float64]
    cross: NDArray[np.float64]
    ok_all: NDArray[np.bool_]
    vs_standing: NDArray[np.bool_]
    here: NDArray[np.float64]
    remaining: NDArray[np.float64]
    new: NDArray[np.bool_]
    lost: NDArray[np.bool_]
    doubt_sigma: NDArray[np.float64]
    priority: NDArray[np.float64]
    idle: int
    min_sep: float
    contacts_pending: bool
    def __init__(
        self,
        n1: int,
        *,
        rng: np.random.Generator,
        dt: float,
        every: int,
        taus: NDArray[np.float64],
        closed: bool,
        hold: bool,
        obstacles: bool,
        lookahead: float,
        wheel_radius: float,
        axle: float,
        max_wheel_speed: float,
        v_max: float,
        vmax: NDArray[np.float64],
        window: int,
        span: int,
        slow_down: float,
        creep: float,
        aligned: float,
        turn_in_place: float,
        replan_distance: float,
        travel: float,
        turn: float,
        clear: float,
        hard: float,
        slack: float,
        doubt_sigma: float,
        unseen_doubt: float,
        patience: int,
        max_replans: int,
        deadlock: int,
        stop: float,
        tol: float,
        confidence: float,
        contact: float,
        wants_to_move: NDArray[np.bool_],
        on_vertex: NDArray[np.bool_],
        finished: NDArray[np.bool_],
        queue: NDArray[np.int64],
        moving: int,
        waiting: int,
        settling: int,
        arrived: int,
        min_sep: float,
        comms: tuple[int, float, object, NDArray[np.int64], NDArray[np.int64]] | None = ...,
    ) -> None: ...
    def bind(
        self,
        true: NDArray[np.float64],
        mean: NDArray[np.float64],
        cov: NDArray[np.float64],
        tracked: NDArray[np.bool_],
        state: NDArray[np.int8],
        goal: NDArray[np.float64],
        xy: NDArray[np.float64],
        s: NDArray[np.float64],
        count: NDArray[np.int64],
        corner: NDArray[np.int64],
        progress: NDArray[np.int64],
        spinning: NDArray[np.bool_],
        cleared: NDArray[np.bool_],
        cleared_speed: NDArray[np.float64],
        waited: NDArray[np.int64],
        replans: NDArray[np.int64],
        travelled: NDArray[np.float64],
        arrived_at: NDArray[np.float64],
        trans: NDArray[np.float64],
        unseen: NDArray[np.float64],
        promoted: NDArray[np.bool_],
    ) -> None: ...
    def tick(self, tick: int, sweep: bool, resume: int = ...) -> int: ...
    def arrivals(self, tick: int) -> int: ...
