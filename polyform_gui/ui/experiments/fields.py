"""The grid editor's fields and the tables' cells: parsing and formatting."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from PySide6 import QtGui

from ...core.experiments import (
    Experiment,
    ExperimentError,
    Row,
)
from ..figures import LABELS

DASH = "—"

# The numeric metrics a row may carry as None (non-finite in the run), read as nan.
_NUMERIC_METRICS = (
    "completion_time",
    "efficiency",
    "total_path_length",
    "min_separation",
    "ideal_time",
)


def parse_robots(text: str) -> list[int]:
    """Numbers of followers: ``"3-7"``, ``"3,5,7"`` or a mix such as ``"3-5,7"``."""
    out: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        lo, sep, hi = part.partition("-")
        try:
            a, b = (int(lo), int(hi)) if sep else (int(part), int(part))
        except ValueError:
            raise ExperimentError(f"robots: {part!r} is not a number or a range like 3-7") from None
        if b < a:
            raise ExperimentError(f"robots: empty range {part!r}")
        out.extend(range(a, b + 1))
    if not out:
        raise ExperimentError("robots: give at least one number of followers, e.g. 3-7")
    return out


def parse_numbers(name: str, text: str, *, required: bool = True) -> list[float]:
    """A comma-separated list of numbers (``name`` is how the message names the field)."""
    out: list[float] = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        try:
            out.append(float(part))
        except ValueError:
            raise ExperimentError(f"{name}: {part!r} is not a number") from None
    if required and not out:
        raise ExperimentError(f"{name}: give at least one value")
    return out


def format_ints(values: Sequence[int]) -> str:
    """``[3, 4, 5, 7]`` as ``"3-5,7"`` (runs of three or more become ranges)."""
    vals = list(values)
    parts: list[str] = []
    i = 0
    while i < len(vals):
        j = i
        while j + 1 < len(vals) and vals[j + 1] == vals[j] + 1:
            j += 1
        if j - i >= 2:
            parts.append(f"{vals[i]}-{vals[j]}")
        else:
            parts.extend(str(v) for v in vals[i : j + 1])
        i = j + 1
    return ",".join(parts)


def format_numbers(values: Sequence[float]) -> str:
    """``[100.0, 150.0]`` as ``"100,150"``."""
    return ",".join(f"{float(v):g}" for v in values)


def executor_spec(kind: str, address: str) -> str:
    """The `make_executor` spec of an executor choice; a bad Dask address is refused."""
    if kind != "dask":
        return kind
    addr = address.strip().removeprefix("dask://").removeprefix("tcp://")
    host, sep, port = addr.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ExperimentError(
            f"executor: {address.strip()!r} is not a Dask scheduler address like localhost:8786"
        )
    return f"dask://{host}:{port}"


def _num(value: Any) -> float:
    return math.nan if value is None else float(value)


def plain_row(row: Row) -> Row:
    """A row for the summaries: None metrics as nan, so means and CIs can be taken."""
    out = dict(row)
    for name in _NUMERIC_METRICS:
        if name in out:
            out[name] = _num(out[name])
    return out


def format_duration(seconds: float) -> str:
    """``seconds`` as ``m:ss``, or ``h:mm:ss`` from an hour on (rounded; negative as 0)."""
    s = int(round(max(seconds, 0.0)))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def format_value(value: Any, digits: int) -> str:
    """A value as a table shows it: floats to ``digits`` decimals, booleans as yes/no,
    None, a non-finite float and an empty string as a dash."""
    if value is None:
        return DASH
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return DASH if not math.isfinite(value) else f"{value:.{digits}f}"
    return str(value) if value != "" else DASH


def cell_text(name: str, value: Any) -> str:
    """The text of a column ``name``'s cell: the spread and the LIDAR step in shortest
    form (``2.5``), anything else by `format_value` with 2 decimals."""
    if isinstance(value, float) and name in ("spread", "lidar.step_deg"):
        return f"{value:g}"
    return format_value(value, 2)


def column_label(name: str) -> str:
    """A configuration column's header (``lidar.step_deg`` → ``LIDAR step (°)``)."""
    return LABELS.get(name, name)


def swatch(colour: str) -> QtGui.QIcon:
    """A 12 x 12 pixel icon filled with ``colour`` (a method's colour beside its name)."""
    pix = QtGui.QPixmap(12, 12)
    pix.fill(QtGui.QColor(colour))
    return QtGui.QIcon(pix)


def plotted_variables(exp: Experiment) -> list[str]:
    """The grid fields the plots put on their x axes: those swept, method aside."""
    names = [n for n, vals in exp.grid if n != "method" and len(vals) > 1]
    return names or [n for n, _ in exp.grid if n != "method"][:1]
