"""``polyform figure``: publication figures of an experiment CSV, through matplotlib.

One row of panels per swept variable (followers, spread, LIDAR step, ...): the success
rate with its Wilson 95 % interval, the mean completion time of the successful trials and
the mean efficiency of all trials, each with its Student-t 95 % interval (clipped at 0);
one line per method, told apart by colour (the app's method colours, one table in
`polyform_gui.colours`), marker and line style, so the figure survives greyscale
printing. PDF, SVG or PNG by the file's extension; no Qt and no display needed
(matplotlib's Agg/PDF/SVG canvases only).

The rows, the variable labels and the method colours here are shared with the app's
live (pyqtgraph) plots in `polyform_gui.ui.figures`; the CSV itself is read by
`polyform_gui.core.results`, the one reader of experiment CSVs.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Union

import numpy as np

from .colours import method_hex
from .core import outputs, results
from .core.stats import t_interval, wilson_interval

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from .core.results import Results

_MARKERS = ("o", "s", "^", "D", "v", "P", "X")
_LINESTYLES = ("-", "--", "-.", ":")


def method_colour(method: str) -> str:
    """A method's colour: the app's (polyform_gui/colours.py), so figures and charts agree."""
    return method_hex(method)


LABELS = {
    "robots": "followers",
    "spread": "spread",
    "lidar.step_deg": "LIDAR step (°)",
    "lidar.noise_frac": "range noise (fraction)",
    "lidar.max_range": "LIDAR range (scope)",
    "estimator": "estimator",
}
_NOT_X = {"method", "trial", "seed"}
FORMATS = (".pdf", ".svg", ".png")


#: What the figure functions draw from: a path of an experiment CSV, its text (a string
#: with a line break in it), checked `Results`, or a DataFrame (`polyform_gui.api.sweep`,
#: `polyform_gui.api.read_experiment`).
Source = Union[str, "os.PathLike[str]", "Results", "pd.DataFrame"]


def parse_rows(source: Source) -> tuple[list[str], list[dict[str, Any]]]:
    """The experiment's columns and rows for plotting: booleans, numbers as floats
    (missing: NaN) and text (``failure`` stays text, ``""`` on success).

    A CSV (path or text) is read by `polyform_gui.core.results` (the one reader, which
    also checks the cells and the provenance file); a DataFrame is taken as it is.
    """
    if _is_frame(source):
        cols, typed = _frame_rows(source)
    else:
        parsed = results.load(source)
        cols, typed = list(parsed.columns), parsed.rows
    rows = [{k: _plot_value(v) for k, v in r.items()} for r in typed]
    need = {"success", "completion_time", "efficiency", "trial"}
    if not need <= set(cols):
        missing = sorted(need - set(cols))
        raise results.ResultsError(f"not an experiment CSV: missing column(s) {', '.join(missing)}")
    if not rows:
        raise results.ResultsError("the CSV has no rows")
    return cols, rows


def _plot_value(v: Any) -> Any:
    if v is None:
        return math.nan
    if isinstance(v, int) and not isinstance(v, bool):
        return float(v)
    return v


def _is_frame(source: object) -> bool:
    return hasattr(source, "columns") and hasattr(source, "to_dict")


def _frame_rows(df: Any) -> tuple[list[str], list[dict[str, Any]]]:
    """A DataFrame's columns and rows as plain Python values (NA and NaN: None)."""
    cols = [str(c) for c in df.columns]
    rows = []
    for rec in df.to_dict("records"):
        row: dict[str, Any] = {}
        for k, v in rec.items():
            if hasattr(v, "item"):  # a numpy scalar
                v = v.item()
            if v is not None and not isinstance(v, str | bool | int | float):
                v = None  # pandas.NA, NaT
            row[str(k)] = v
        rows.append(row)
    return cols, rows


def swept_variables(cols: Sequence[str], rows: Sequence[dict[str, Any]]) -> list[str]:
    """Configuration columns (those before ``trial``) with more than one value."""
    config = cols[: cols.index("trial")]
    out = [c for c in config if c not in _NOT_X and len({repr(r[c]) for r in rows}) > 1]
    return out or [c for c in config if c not in _NOT_X][:1]


@dataclass(frozen=True)
class Point:
    """One plotted value with its 95 % interval and the trials behind it."""

    value: float
    low: float
    high: float
    n: int


# (key, axis label): what each panel shows.
PANELS = (
    ("success", "success (%)"),
    ("completion", "completion time (s)"),
    ("efficiency", "efficiency (%)"),
)


def _sorted_values(values: set[Any]) -> list[Any]:
    return sorted(values, key=lambda v: (isinstance(v, str), v))


def panel_points(rows: Sequence[dict[str, Any]], x: str) -> dict[str, dict[Any, dict[str, Point]]]:
    """Per method, per value of ``x``, per panel: the value and its interval.

    Success: the percentage of trials that succeeded, Wilson 95 %. Completion time: the
    mean over the successful trials, Student-t 95 %, low end clipped at 0. Efficiency: the
    mean over all trials, Student-t 95 %, low end clipped at 0.
    """
    groups: dict[tuple[str, Any], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((str(r.get("method", "all")), r[x]), []).append(r)
    out: dict[str, dict[Any, dict[str, Point]]] = {}
    for (method, xv), rs in groups.items():
        ok = [r for r in rs if r["success"]]
        lo, hi = wilson_interval(len(ok), len(rs))
        times = [float(r["completion_time"]) for r in ok]
        t_mean, t_lo, t_hi = t_interval(times)
        e_mean, e_lo, e_hi = t_interval(float(r["efficiency"]) for r in rs)
        out.setdefault(method, {})[xv] = {
            "success": Point(100.0 * len(ok) / len(rs), 100.0 * lo, 100.0 * hi, len(rs)),
            "completion": Point(t_mean, max(0.0, t_lo), t_hi, len(times)),
            "efficiency": Point(e_mean, max(0.0, e_lo), e_hi, len(rs)),
        }
    return out


# Print styling: small type, thin lines, no top/right spines; fonts embedded as text.
PRINT_STYLE: Any = {  # (Any: matplotlib types its keys as a Literal)
    "font.size": 8.0,
    "axes.titlesize": 8.0,
    "axes.labelsize": 8.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "legend.fontsize": 7.0,
    "axes.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "lines.linewidth": 1.2,
    "lines.markersize": 4.0,
    "errorbar.capsize": 2.0,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.35,
    "legend.frameon": False,
    "pdf.fonttype": 42,
    "ps.fonttype": 42,
    "svg.fonttype": "none",
    "svg.hashsalt": "polyform",  # the same CSV gives the same SVG bytes
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.02,
}
PANEL_WIDTH_IN = 2.35  # three panels fit a 7-inch two-column text width
PANEL_HEIGHT_IN = 1.9


#: The longest title above the panels, in characters (one line across three panels).
MAX_TITLE = 200


def check_title(title: str | None, label: str = "title") -> str:
    """``title`` when it can head the figure ("" for None): a string of one line, at
    most `MAX_TITLE` characters, whose ``$...$`` parts matplotlib's mathtext reads; else
    a ValueError naming ``label`` and the title."""
    if title is None:
        return ""
    if not isinstance(title, str):
        raise ValueError(f"{label}: must be a string (got {type(title).__name__})")
    if len(title) > MAX_TITLE:
        raise ValueError(f"{label}: at most {MAX_TITLE} characters (got {len(title)})")
    if "\n" in title or "\r" in title:
        raise ValueError(f"{label}: must be one line (got {title!r})")
    dollars = title.count("$") - title.count("\\$")
    if dollars > 0 and dollars % 2 == 0:  # matplotlib's test for mathtext in a text
        from matplotlib.mathtext import MathTextParser

        try:
            MathTextParser("path").parse(title)
        except (ValueError, RecursionError):
            raise ValueError(
                f"{label}: a $...$ part matplotlib's mathtext cannot read (write \\$ for a "
                f"dollar sign) (got {title!r})"
            ) from None
    return title


def build_figure(source: Source, title: str = "") -> Figure:
    """A matplotlib `Figure` of the summary panels of an experiment (a CSV's path or
    text, or a DataFrame: see `parse_rows`). No pyplot and no display: the figure is
    shown by a notebook as it is, or written with ``fig.savefig``. A ``title`` that
    `check_title` refuses raises its ValueError."""
    import matplotlib
    from matplotlib.figure import Figure

    title = check_title(title)

    cols, rows = parse_rows(source)
    xs = swept_variables(cols, rows)
    with matplotlib.rc_context(PRINT_STYLE):
        fig = Figure(
            figsize=(PANEL_WIDTH_IN * len(PANELS), PANEL_HEIGHT_IN * len(xs) + 0.3),
            layout="constrained",
        )
        axes = fig.subplots(len(xs), len(PANELS), squeeze=False)
        methods = sorted({str(r.get("method", "all")) for r in rows})
        for row_axes, x in zip(axes, xs):
            points = panel_points(rows, x)
            values = _sorted_values({r[x] for r in rows})
            numeric = all(isinstance(v, float) for v in values)  # numbers: floats
            pos = {v: (float(v) if numeric else float(i)) for i, v in enumerate(values)}
            # Methods side by side around each value, so their bars do not hide each other.
            gaps = np.diff(sorted(pos.values()))
            dodge = 0.06 * (float(gaps.min()) if gaps.size else 1.0)
            for ax, (key, label) in zip(row_axes, PANELS):
                for k, method in enumerate(methods):
                    by_x = points.get(method, {})
                    shown = [v for v in values if v in by_x and math.isfinite(by_x[v][key].value)]
                    if not shown:
                        continue
                    offset = dodge * (k - (len(methods) - 1) / 2.0)
                    px = np.array([pos[v] + offset for v in shown])
                    py = np.array([by_x[v][key].value for v in shown])
                    lo = np.array([by_x[v][key].low for v in shown])
                    hi = np.array([by_x[v][key].high for v in shown])
                    # A single trial has no interval: draw the point without a bar.
                    yerr = np.nan_to_num(np.vstack([py - lo, hi - py]), nan=0.0)
                    ax.errorbar(
                        px,
                        py,
                        yerr=yerr,
                        color=method_colour(method),
                        marker=_MARKERS[k % len(_MARKERS)],
                        linestyle=_LINESTYLES[k % len(_LINESTYLES)],
                        label=method,
                        elinewidth=0.8,
                    )
                ax.set_xlabel(LABELS.get(x, x))
                ax.set_ylabel(label)
                ax.grid(True)
                if numeric and len(values) <= 12:
                    ax.set_xticks(values, [f"{v:g}" for v in values])
                elif not numeric:
                    ax.set_xticks(list(pos.values()), [str(v) for v in values])
                if key == "success":
                    ax.set_ylim(top=100.0 + 0.04 * (100.0 - max(0.0, ax.get_ylim()[0])))
                else:
                    ax.set_ylim(bottom=0.0)
        handles, labels = axes[0][0].get_legend_handles_labels()
        if handles:
            fig.legend(handles, labels, loc="outside lower center", ncols=len(labels))
        if title:
            fig.suptitle(f"{title} ({len(rows)} trials; bars: 95 % intervals)")
    return fig


def figure_from_csv(source: Source, out: str | os.PathLike[str], title: str = "") -> Path:
    """Draw the summary of an experiment (see `parse_rows`) and write it to ``out`` (PDF,
    SVG or PNG, by its suffix; the same data gives the same bytes)."""
    import matplotlib

    target = Path(out)
    ext = target.suffix.lower()
    if ext not in FORMATS:
        raise ValueError(f"--out: {target.name} must end in .pdf, .svg or .png")
    outputs.check(target)  # before the drawing: a bad place is refused first
    fig = build_figure(source, title)
    # No creation dates: the same CSV gives the same file.
    meta: dict[str, Any] = {"pdf": {"CreationDate": None}, "svg": {"Date": None}}
    meta["png"] = {"Software": None}

    def produce(tmp: str) -> None:
        with matplotlib.rc_context(PRINT_STYLE):
            fig.savefig(tmp, format=ext[1:], dpi=300, metadata=meta[ext[1:]])

    # Temp-and-rename for a file, in place for a device or FIFO (core/outputs.py).
    outputs.write_with(target, produce, suffix=ext)
    return target
