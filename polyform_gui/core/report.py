"""A Run as a JSON report and CSV tables, with stable names (the CLI's and GUI's exports).

Numbers are written with Python's shortest round-trip repr, so the same Run always gives
the same bytes; NaN and infinity (no value) are written as JSON ``null`` / empty CSV cells.
Times on the clock of the run (``completion_time``, a follower's ``arrival_time``, an
event's ``t``, the trajectory's ``t``) are written rounded to the tick (`tick_time`):
``4.85``, not the ``4.8500000000000005`` that 97 summed steps of 0.05 s give.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import asdict, replace
from typing import Any

import numpy as np

from .estimation import ellipse
from .run import Metrics, Run
from .scenario import to_dict

REPORT_FORMAT = "polyform-report"
REPORT_VERSION = 1

FOLLOWER_COLUMNS = (
    "robot",
    "true_x",
    "true_y",
    "true_theta",
    "est_x",
    "est_y",
    "est_theta",
    "est_error",
    "goal_index",
    "goal_x",
    "goal_y",
    "path_length",
    "arrival_time",
    "waits",
    "final_x",
    "final_y",
    "final_theta",
    "final_est_x",
    "final_est_y",
    "final_est_theta",
    "cov_xx",
    "cov_xy",
    "cov_yy",
    "cov_tt",
    "sigma_major",
    "sigma_minor",
    "sigma_angle",
    "state",
    "replans",
)
TRAJECTORY_COLUMNS = ("t", "robot", "x", "y", "theta")


def _clean(obj: Any) -> Any:
    """JSON-safe copy: numpy to Python, non-finite floats to None, tuples to lists."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, np.bool_ | bool):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


#: How close to a tick a time must be to be written as that tick (float error of summed
#: steps is about 1e-15 s per step; a time this far off a tick is not one).
TICK_TOLERANCE = 1e-9


def tick_time(t: float, dt: float) -> float:
    """A time of the run as written: the nearest tick ``k * dt`` (to 9 decimals, so the
    float nearest the decimal) when ``t`` is within `TICK_TOLERANCE` of it, else ``t``
    rounded to 9 decimals (1 ns). NaN and infinity are kept.

    >>> tick_time(97 * 0.05, 0.05), 97 * 0.05
    (4.85, 4.8500000000000005)
    """
    t = float(t)
    if not math.isfinite(t) or not dt > 0:
        return t
    on_tick = round(round(t / dt) * dt, 9)
    return on_tick if abs(t - on_tick) <= TICK_TOLERANCE else round(t, 9)


def written_metrics(run: Run) -> Metrics:
    """The run's metrics as the report and the CSVs write them: the completion time
    rounded to the tick (`tick_time`), every other value as it is."""
    m = run.metrics
    return replace(m, completion_time=tick_time(m.completion_time, run.scenario.motion.dt))


def metrics_dict(run: Run) -> dict[str, Any]:
    """The run's metrics by their report names (times rounded to the tick)."""
    out: dict[str, Any] = _clean(asdict(written_metrics(run)))
    return out


def report_dict(run: Run) -> dict[str, Any]:
    """Everything a reader needs to check the run, as plain JSON data."""
    a = run.assignment
    dt = run.scenario.motion.dt
    followers = []
    for f in run.followers:
        followers.append(
            {
                "robot": f.robot,
                "name": f"F{f.robot}",
                "true_pose": f.true_pose,
                "estimated_pose": f.estimated_pose,
                "goal_index": f.goal_index,
                "goal": f.goal,
                "path_length": f.path_length,
                "arrival_time": tick_time(f.arrival_time, dt),
                "waits": f.waits,
                "final_pose": f.final_pose,
                "final_estimate": f.final_estimate,
                "final_covariance": f.final_covariance,
                "state": f.state,
                "replans": f.replans,
            }
        )
    out: dict[str, Any] = _clean(
        {
            "format": REPORT_FORMAT,
            "version": REPORT_VERSION,
            "method": run.method,
            "solver": run.solver,
            "seed": run.scenario.seed,
            "scenario": to_dict(run.scenario),
            "goals": run.goals,
            "cost_matrix": run.cost,
            "assignment": {
                "goal_of": a.goal_of,
                "sum_cost": a.sum_cost,
                "max_cost": a.max_cost,
                "objective": a.objective,
                "candidates_evaluated": a.candidates_evaluated,
                "order": a.order,
            },
            "localization": {"A": run.localization.A, "B": run.localization.B},
            "followers": followers,
            "events": [{**asdict(e), "t": tick_time(e.t, dt)} for e in run.events],
            "metrics": asdict(written_metrics(run)),
        }
    )
    return out


def report_json(run: Run) -> str:
    """The run's report (`report_dict`) as indented JSON text ending in a newline.

    NaN and infinity are refused (``ValueError``), since they are not JSON; missing numbers
    are already null in the report.
    """
    return json.dumps(report_dict(run), indent=2, allow_nan=False) + "\n"


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float | np.floating):
        v = float(v)
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def _csv(columns: tuple[str, ...], rows: list[tuple[Any, ...]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    w.writerows([_cell(v) for v in row] for row in rows)
    return buf.getvalue()


def followers_csv(run: Run) -> str:
    """One row per follower: truth, estimate, goal, path and arrival."""
    rows = []
    dt = run.scenario.motion.dt
    for f in run.followers:
        est: tuple[float | None, ...] = f.estimated_pose or (None, None, None)
        err = (
            math.hypot(f.estimated_pose[0] - f.true_pose[0], f.estimated_pose[1] - f.true_pose[1])
            if f.estimated_pose
            else None
        )
        rows.append(
            (
                f.robot,
                *f.true_pose,
                *est,
                err,
                f.goal_index,
                *f.goal,
                f.path_length,
                tick_time(f.arrival_time, dt),
                f.waits,
                *f.final_pose,
                *(f.final_estimate or (None, None, None)),
                *_covariance_cells(f.final_covariance),
                f.state,
                f.replans,
            )
        )
    return _csv(FOLLOWER_COLUMNS, rows)


def tick_times(run: Run) -> list[float]:
    """The run's times rounded to the tick: exact multiples of ``motion.dt``.

    Summed steps carry float error (19 x 0.05 is 0.9500000000000001), so ``t == 0.95``
    would find nothing; each time becomes its tick number times dt, written with at most
    9 decimals (the float nearest to that decimal). A time between ticks (a re-scan lasts
    1/rate_hz) goes to the nearest tick.
    """
    dt = run.scenario.motion.dt
    return [round(round(float(t) / dt) * dt, 9) for t in run.times]


def _covariance_cells(cov: tuple[tuple[float, ...], ...] | None) -> tuple[Any, ...]:
    """xx, xy, yy, theta-theta and the 1-sigma ellipse (major, minor, angle in rad)."""
    if cov is None:
        return (None,) * 7
    c = np.array(cov, dtype=float)
    major, minor, angle = ellipse(c[:2, :2])
    return (c[0, 0], c[0, 1], c[1, 1], c[2, 2], major, minor, angle)


def trajectory_csv(run: Run) -> str:
    """``t,robot,x,y,theta`` for every tick and robot (robot 0 is the leader); ``t`` is
    rounded to the tick (`tick_times`)."""
    rows = []
    for t, frame in zip(tick_times(run), run.trajectory):
        for k, (x, y, th) in enumerate(frame):
            rows.append((t, k, float(x), float(y), float(th)))
    return _csv(TRAJECTORY_COLUMNS, rows)
