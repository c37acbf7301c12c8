"""What one run produces: plain frozen data that the GUI shows and the CLI writes.

`polyform_gui.core.simulation.simulate` builds a `Run`; nothing else does. Robot index 0
is the leader and 1..N the followers, everywhere (trajectory columns, events); follower
tuples (``followers``, ``paths``) are indexed 0..N-1 for followers 1..N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .assignment import Assignment, HeapTrace
from .comms import CommsLog
from .identification import Localization
from .lidar import Scan
from .routing import Route
from .scenario import Scenario

if TYPE_CHECKING:
    from .frames import RunFrames


@dataclass(frozen=True)
class Event:
    """Something the leader's supervision saw: ``kind`` is one of `EVENT_KINDS`."""

    t: float
    kind: str
    robot: int
    other: int | None = None
    detail: str = ""


#: ``lost``: a tracked follower's estimate fell on another's disc; it is looked for again;
#: ``capt`` (t = 0, robot 0): a CAPT run's collision-free condition, held or not, in words;
#: ``formation`` (t = 0, robot 0): the rotation ``formation.rotation = "best"`` chose;
#: ``obstacle``: a robot's disc began to overlap an obstacle (its index in the detail);
#: ``deadlock`` (robot 0): nobody could move for a while, and how the leader resolves it.
EVENT_KINDS = (
    "wait",
    "resume",
    "replan",
    "collision",
    "arrival",
    "failure",
    "found",
    "lost",
    "capt",
    "formation",
    "obstacle",
    "deadlock",
)

#: A follower's state at a tick (`Run.states`): what the leader is doing with it.
STATE_CODES = {
    "moving": 1,
    "waiting": 2,
    "replanning": 3,
    "settling": 4,  # stopped on its vertex, the leader not yet sure enough
    "arrived": 5,
    "lost": 6,  # never localised: the leader cannot guide it
    "leader": 0,
}


@dataclass(frozen=True)
class FollowerResult:
    """One follower's part of the run."""

    robot: int
    true_pose: tuple[float, float, float]
    estimated_pose: tuple[float, float, float] | None
    goal_index: int
    goal: tuple[float, float]
    path_length: float
    arrival_time: float  # nan when it never arrived
    waits: int
    final_pose: tuple[float, float, float]
    final_estimate: tuple[float, float, float] | None = None
    final_covariance: tuple[tuple[float, ...], ...] | None = None  # 3 x 3, of (x, y, theta)
    state: str = ""
    replans: int = 0


@dataclass(frozen=True)
class Metrics:
    """The run's summary; the names are the JSON report's and the CSV columns'."""

    success: bool
    failure: str
    completion_time: float
    total_path_length: float
    collisions: int
    min_separation: float
    waits: int
    efficiency: float
    ideal_time: float
    localised: int
    localisation_error_mean: float
    localisation_error_max: float
    heading_error_mean: float
    sum_cost: float
    max_cost: float
    localisation_error_p95: float = math.nan
    arrival_error_mean: float = math.nan  # leader's final estimate vs truth
    arrival_error_p95: float = math.nan
    believed_arrived: int = 0
    truly_arrived: int = 0
    sweeps: int = 0
    replans: int = 0
    obstacle_contacts: int = 0

    def __repr__(self) -> str:
        """``Metrics(success=..., completion_time=..., ...)``: the main values, not every field."""
        from .display import metrics_repr

        return metrics_repr(self)

    def _repr_html_(self) -> str:
        from .display import metrics_html

        return metrics_html(self)


@dataclass(frozen=True)
class Run:
    """Everything of DESIGN.md section 1, from the scans to the metrics."""

    scenario: Scenario
    method: str
    solver: str
    scans: tuple[Scan, ...]
    localization: Localization
    goals: np.ndarray  # (N, 2)
    cost: np.ndarray  # (N, N): cost[i, g], follower i+1 to goal g, from the leader's estimates
    assignment: Assignment
    trace: HeapTrace | None  # all Heap candidates' sum/max when the Heap search ran
    paths: tuple[Route | None, ...]  # first-round routes, in the leader's frame
    times: np.ndarray  # (T,)
    trajectory: np.ndarray  # (T, N + 1, 3): x, y, theta of every robot at every tick
    events: tuple[Event, ...]
    followers: tuple[FollowerResult, ...]
    metrics: Metrics
    timings: dict[str, float] = field(default_factory=dict)
    # the leader's belief at every tick: means (T, N + 1, 3) and covariances (T, N + 1, 3, 3)
    # (the leader's own row is its pose, covariance 0; NaN for a follower never localised)
    estimates: np.ndarray | None = None
    covariances: np.ndarray | None = None
    states: np.ndarray | None = None  # (T, N + 1) int8 `STATE_CODES`
    sweep_times: np.ndarray | None = None  # when sweeps completed (0 is the first scan)
    comms: CommsLog | None = None  # what crossed the Wi-Fi; None for the ideal link

    def __repr__(self) -> str:
        """One line (method, followers, outcome, time, efficiency), not the arrays inside."""
        from .display import run_repr

        return run_repr(self)

    def _repr_html_(self) -> str:
        """Jupyter's view: the main numbers beside an SVG picture of the final state."""
        from .display import run_html

        return run_html(self)

    def to_frames(self) -> RunFrames:
        """pandas DataFrames of this run (see `polyform_gui.core.frames.run_frames`)."""
        from .frames import run_frames

        return run_frames(self)

    def pose_at(self, t: float) -> np.ndarray:
        """All robots' poses at time ``t`` (the last tick at or before it), (N + 1, 3)."""
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        return np.asarray(self.trajectory[min(max(k, 0), len(self.times) - 1)])
