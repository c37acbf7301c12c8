"""Runs and sweeps as pandas DataFrames with fixed dtypes (``pip install 'polyform-sim[frames]'``).

pandas is optional: it is imported only when a frame is asked for, and a missing pandas
is one clear `ImportError`. The dtypes never depend on the data: a ``failure`` column with
every trial successful is still text (``""``), an ``arrival_time`` that is missing
everywhere is still float (NaN), an event without an ``other`` robot is ``<NA>`` in an
``Int64`` column.
"""

from __future__ import annotations

import csv
import io
import math
import os
import typing
from collections.abc import Iterable, Mapping
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

from .report import FOLLOWER_COLUMNS, TRAJECTORY_COLUMNS, followers_csv, tick_times
from .run import Metrics, Run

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


def run_frames(run: Run) -> dict[str, Any]:
    """``{"followers", "trajectory", "events", "metrics"}`` DataFrames of one run.

    ``trajectory`` has one row per tick and robot (robot 0 is the leader), ``t`` rounded to
    the tick as in the trajectory CSV; ``metrics`` is one row.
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
            "t": [e.t for e in run.events],
            "kind": [e.kind for e in run.events],
            "robot": [e.robot for e in run.events],
            "other": [e.other for e in run.events],
            "detail": [e.detail for e in run.events],
        },
        columns=list(EVENT_DTYPES),
    ).astype(EVENT_DTYPES)
    m = {f.name: [getattr(run.metrics, f.name)] for f in fields(Metrics)}
    metrics = pd.DataFrame(m).astype(metric_dtypes())
    return {"followers": followers, "trajectory": traj, "events": events, "metrics": metrics}


def _column_dtype(values: list[str]) -> str:
    filled = [v for v in values if v != ""]
    try:
        if filled and all(float(v) == int(v) for v in filled):
            return "int64" if len(filled) == len(values) else "Int64"
    except ValueError:
        pass
    try:
        for v in filled:
            float(v)
        return "float64" if filled else TEXT
    except ValueError:
        return TEXT


def experiment_frame(source: str | os.PathLike[str] | Iterable[Mapping[str, Any]]) -> Any:
    """An experiment as a DataFrame: a CSV file written by ``polyform experiment`` (a path),
    or rows as `polyform_gui.core.experiments.run_experiment` yields them.

    Grid columns (before ``trial``) are int64, float64 or text by their values; ``trial``
    and ``seed`` are int64; the metrics have the dtypes of `metric_dtypes` (``failure`` is
    text, ``""`` on success).
    """
    pd = _pandas()
    if isinstance(source, str | os.PathLike):
        text = Path(source).read_text(encoding="utf-8")
        records = list(csv.DictReader(io.StringIO(text)))
        columns = list(csv.DictReader(io.StringIO(text)).fieldnames or [])
    else:
        from .experiments import _cell

        rows = list(source)
        columns = list(rows[0]) if rows else []
        records = [{k: _cell(r.get(k)) for k in columns} for r in rows]
    if "trial" not in columns:
        raise ValueError("not an experiment: no trial column")
    metrics = metric_dtypes()
    dtypes: dict[str, str] = {}
    for name in columns:
        if name in metrics:
            dtypes[name] = metrics[name]
        elif name in ("trial", "seed"):
            dtypes[name] = "int64"
        else:
            dtypes[name] = _column_dtype([r[name] for r in records])
    data: dict[str, list[Any]] = {}
    for name in columns:
        kind = dtypes[name]
        cells = [r[name] for r in records]
        if kind == "bool":
            data[name] = [c == "true" for c in cells]
        elif kind == TEXT:
            data[name] = cells
        elif kind in ("int64", "Int64"):
            data[name] = [int(float(c)) if c != "" else None for c in cells]
        else:
            data[name] = [float(c) if c != "" else math.nan for c in cells]
    return pd.DataFrame(data, columns=columns).astype(dtypes)
