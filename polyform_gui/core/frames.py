"""Runs and sweeps as pandas DataFrames with fixed dtypes (``pip install 'polyform-sim[frames]'``).

pandas is optional: it is imported only when a frame is asked for, and a missing pandas
is one clear `ImportError`. The dtypes never depend on the data: a ``failure`` column with
every trial successful is still text (``""``), an ``arrival_time`` that is missing
everywhere is still float (NaN), an event without an ``other`` robot is ``<NA>`` in an
``Int64`` column.
"""

from __future__ import annotations

import io
import math
import os
import typing
from collections.abc import Iterable, Mapping
from dataclasses import fields
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np

from . import results
from .report import (
    FOLLOWER_COLUMNS,
    TRAJECTORY_COLUMNS,
    followers_csv,
    tick_time,
    tick_times,
    written_metrics,
)
from .results import Results
from .run import Metrics, Run

if TYPE_CHECKING:
    import pandas as pd

TEXT = "string"
_HINT_DTYPES = {bool: "bool", int: "int64", float: "float64", str: TEXT}


def _pandas() -> Any:
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("DataFrames need pandas: pip install 'polyform-sim[frames]'") from None
    return pd


def metric_dtypes() -> dict[str, str]:
    """The dtype of every metric column, from the `Metrics` dataclass."""
    hints = typing.get_type_hints(Metrics)
    return {f.name: _HINT_DTYPES[hints[f.name]] for f in fields(Metrics)}


FOLLOWER_DTYPES = {
    name: (
        "int64"
        if name in ("robot", "goal_index", "waits", "replans")
        else "string"
        if name == "state"
        else "float64"
    )
    for name in FOLLOWER_COLUMNS
}
TRAJECTORY_DTYPES = {
    name: ("int64" if name == "robot" else "float64") for name in TRAJECTORY_COLUMNS
}
EVENT_DTYPES = {"t": "float64", "kind": TEXT, "robot": "int64", "other": "Int64", "detail": TEXT}


class RunFrames(TypedDict):
    """The DataFrames of one run (`run_frames`), by name."""

    followers: pd.DataFrame
    trajectory: pd.DataFrame
    events: pd.DataFrame
    metrics: pd.DataFrame


def run_frames(run: Run) -> RunFrames:
    """``{"followers", "trajectory", "events", "metrics"}`` DataFrames of one run.

    ``followers`` holds the followers CSV's columns; ``trajectory`` has one row per tick
    and robot (robot 0 is the leader); ``metrics`` is one row. Times (``t``,
    ``arrival_time``, ``completion_time``) are rounded to the tick as in the CSVs and the
    JSON report (`polyform_gui.core.report.tick_time`).
    """
    pd = _pandas()
    followers = pd.read_csv(io.StringIO(followers_csv(run)), dtype=FOLLOWER_DTYPES)
    times = tick_times(run)
    n_robots = run.trajectory.shape[1]
    traj = pd.DataFrame(
        {
            "t": np.repeat(times, n_robots),
            "robot": np.tile(np.arange(n_robots, dtype=np.int64), len(times)),
            "x": run.trajectory[:, :, 0].ravel(),
            "y": run.trajectory[:, :, 1].ravel(),
            "theta": run.trajectory[:, :, 2].ravel(),
        }
    ).astype(TRAJECTORY_DTYPES)
    events = pd.DataFrame(
        {
            "t": [tick_time(e.t, run.scenario.motion.dt) for e in run.events],
            "kind": [e.kind for e in run.events],
            "robot": [e.robot for e in run.events],
            "other": [e.other for e in run.events],
            "detail": [e.detail for e in run.events],
        },
        columns=list(EVENT_DTYPES),
    ).astype(EVENT_DTYPES)
    written = written_metrics(run)
    m = {f.name: [getattr(written, f.name)] for f in fields(Metrics)}
    metrics = pd.DataFrame(m).astype(metric_dtypes())
    return RunFrames(followers=followers, trajectory=traj, events=events, metrics=metrics)


def _column_dtype(values: list[Any]) -> str:
    """A grid column's dtype from its typed values (`polyform_gui.core.results`)."""
    filled = [v for v in values if v is not None]
    if not filled:
        return TEXT
    if all(isinstance(v, bool) for v in filled):
        return "bool" if len(filled) == len(values) else "boolean"
    if all(isinstance(v, int) and not isinstance(v, bool) for v in filled):
        return "int64" if len(filled) == len(values) else "Int64"
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in filled):
        return "float64"
    return TEXT


def experiment_frame(
    source: str | os.PathLike[str] | Results | Iterable[Mapping[str, Any]],
) -> pd.DataFrame:
    """An experiment as a DataFrame: a CSV file written by ``polyform experiment`` (a
    path, read and checked by `polyform_gui.core.results.read`), checked `Results`, or
    typed rows (as `polyform_gui.core.results.parse` gives them).

    Grid columns (before ``trial``) are int64, float64, bool or text by their values;
    ``trial`` and ``seed`` are int64; the metrics have the dtypes of `metric_dtypes`
    (``failure`` is text, ``""`` on success; a number never measured is NaN).
    """
    pd = _pandas()
    if isinstance(source, str | os.PathLike | Results):
        parsed = results.load(source)
        columns, records = list(parsed.columns), parsed.rows
    else:
        records = [dict(r) for r in source]
        columns = list(records[0]) if records else []
    if "trial" not in columns:
        raise results.ResultsError("not an experiment: no trial column")
    metrics = metric_dtypes()
    dtypes: dict[str, str] = {}
    for name in columns:
        if name in metrics:
            dtypes[name] = metrics[name]
        elif name in ("trial", "seed"):
            dtypes[name] = "int64"
        else:
            dtypes[name] = _column_dtype([r.get(name) for r in records])
    data: dict[str, list[Any]] = {}
    for name in columns:
        kind = dtypes[name]
        cells = [r.get(name) for r in records]
        if kind in ("int64", "bool") and any(c is None for c in cells):
            raise results.ResultsError(f"{name}: a row has no value (it must be a {kind})")
        if kind == "float64":
            data[name] = [math.nan if c is None else float(c) for c in cells]
        elif kind == TEXT:
            data[name] = ["" if c is None else str(c) for c in cells]
        else:
            data[name] = cells
    return pd.DataFrame(data, columns=columns).astype(dtypes)
