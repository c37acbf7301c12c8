"""Summary plots of an experiment CSV, drawn with pyqtgraph (the app's live plots).

One row of panels per swept variable (followers, spread, LIDAR step, ...): success %,
mean completion time of the successful trials with its 95 % confidence interval, and
mean efficiency; one line per method. The Experiments window's live plots; the
publication figures of ``polyform figure`` are drawn by `polyform_gui.figure` (matplotlib).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

# The CSV parsing and labels are shared with `polyform figure` (matplotlib); the method
# colours and markers are the app's one scheme (arena/palette.py).
from polyform_gui.core.stats import t_interval, wilson_interval
from polyform_gui.figure import LABELS, parse_rows, swept_variables

from .arena.palette import method_hex as method_colour
from .arena.palette import method_symbol
from .export import write_picture

# (value, axis label, its 95 % interval or None): Wilson's for the success rate,
# Student-t's for the mean completion time.
PANELS = (
    ("success_pct", "success (%)", "success_ci95"),
    ("completion_mean", "completion time (s)", "completion_ci95"),
    ("efficiency_mean", "efficiency (%)", None),
)
NO_DATA = "no data yet"


def summary(rows: Sequence[dict[str, Any]], x: str) -> dict[str, dict[Any, dict[str, float]]]:
    """Per method, per value of ``x``: success %, completion mean and CI, efficiency."""
    out: dict[str, dict[Any, dict[str, float]]] = {}
    groups: dict[tuple[str, Any], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((str(r.get("method", "all")), r[x]), []).append(r)
    for (m, xv), rs in groups.items():
        ok = np.array([r["completion_time"] for r in rs if r["success"]], dtype=float)
        mean, low, high = t_interval(ok)
        wins = sum(bool(r["success"]) for r in rs)
        s_low, s_high = wilson_interval(wins, len(rs))
        out.setdefault(m, {})[xv] = {
            "success_pct": 100.0 * wins / len(rs),
            "success_low": 100.0 * s_low,
            "success_high": 100.0 * s_high,
            "completion_mean": mean,
            # Student-t 95 % interval, clipped at 0 (so the bar can be lopsided)
            "completion_low": low,
            "completion_high": high,
            "completion_ci95": high - mean,
            "efficiency_mean": float(np.mean([r["efficiency"] for r in rs])),
            "n": float(len(rs)),
        }
    return out


def error_bars(
    by_x: dict[Any, dict[str, float]], xs: Sequence[Any], key: str = "completion_mean"
) -> tuple[Any, Any]:
    """Lengths above and below the value of panel ``key`` of its 95 % interval (0 if
    none): the success rate's Wilson interval, or the mean completion time's t interval,
    whose bar below stops at 0 s (a time cannot be negative though the interval of a few
    skewed trials can reach below it)."""
    if key == "success_pct":
        pct = np.array([by_x[v]["success_pct"] for v in xs], dtype=float)
        high = np.array([by_x[v]["success_high"] for v in xs], dtype=float)
        low = np.array([by_x[v]["success_low"] for v in xs], dtype=float)
        return np.nan_to_num(high - pct, nan=0.0), np.nan_to_num(pct - low, nan=0.0)
    mean = np.array([by_x[v]["completion_mean"] for v in xs], dtype=float)
    top = np.array([by_x[v]["completion_high"] for v in xs], dtype=float) - mean
    bottom = mean - np.array([by_x[v]["completion_low"] for v in xs], dtype=float)
    bottom = np.minimum(np.nan_to_num(bottom, nan=0.0), np.maximum(np.nan_to_num(mean), 0.0))
    return np.nan_to_num(top, nan=0.0), bottom


def success_range(values: Sequence[float], lows: Sequence[float] = ()) -> tuple[float, float]:
    """The success axis: from a multiple of 5 below the lowest rate (or the lowest end of
    its interval, ``lows``) up to a little above 100.

    Success rates of a few hundred trials sit within a few percent of 100; on a 0-100 axis
    every method's line would lie on the top edge. The room above 100 (a tenth of the
    span, at least 1) keeps markers at 100 whole; methods that share a rate are told apart
    by `dodge`, not by the axis.
    """
    finite = [float(v) for v in (*values, *lows) if math.isfinite(float(v))]
    lo = min(finite, default=0.0)
    bottom = max(0.0, 5.0 * math.floor((lo - 1.0) / 5.0))
    return bottom, 100.0 + max(1.0, 0.1 * (100.0 - bottom))


def placeholder(plot: Any, text: str = NO_DATA) -> Any:
    """A grey note centred in ``plot``'s view (shown while the plot has nothing to draw;
    hide it with ``setVisible``). It stays centred as the plot is resized."""
    import pyqtgraph as pg

    note = pg.TextItem(text, color="#8a8f98", anchor=(0.5, 0.5))
    vb = plot.getViewBox()
    note.setParentItem(vb)

    def centre(*_: Any) -> None:
        note.setPos(vb.rect().center())

    vb.sigResized.connect(centre)
    centre()
    return note


def dodge(methods: Sequence[str], step: float) -> dict[str, float]:
    """A small x offset per method, centred on 0, so lines and 95 % bars at the same value
    sit side by side instead of on top of each other (only one would show)."""
    n = len(methods)
    return {m: (k - 0.5 * (n - 1)) * step for k, m in enumerate(methods)}


def build_figure(text: str, title: str = "") -> Any:
    """A pyqtgraph GraphicsLayoutWidget with the summary panels (needs a QApplication)."""
    import pyqtgraph as pg

    cols, rows = parse_rows(text)
    xs = swept_variables(cols, rows)
    win = pg.GraphicsLayoutWidget()
    win.setBackground("w")
    win.resize(380 * len(PANELS), 300 * len(xs) + (40 if title else 0))
    if title:
        win.addLabel(f"{title} — {len(rows)} trials", colspan=len(PANELS), size="13pt", color="k")
        win.nextRow()
    for x in xs:
        data = summary(rows, x)
        values = sorted({r[x] for r in rows}, key=lambda v: (isinstance(v, str), v))
        numeric = all(isinstance(v, float) for v in values)
        pos = {v: (v if numeric else float(i)) for i, v in enumerate(values)}
        for key, label, err in PANELS:
            plot = win.addPlot()
            plot.showGrid(x=True, y=True, alpha=0.25)
            plot.setLabel("bottom", LABELS.get(x, x), color="k")
            plot.setLabel("left", label, color="k")
            for ax in ("left", "bottom"):
                plot.getAxis(ax).setPen("k")
                plot.getAxis(ax).setTextPen("k")
            if not numeric:
                plot.getAxis("bottom").setTicks([[(pos[v], str(v)) for v in values]])
            elif len(values) <= 12:
                # Ticks at the swept values only (no "3.5 followers").
                plot.getAxis("bottom").setTicks([[(v, f"{v:g}") for v in values]])
            if key == PANELS[0][0]:
                plot.addLegend(offset=(-5, -5), labelTextColor="k")
            gaps = np.diff(sorted(pos.values()))
            offsets = dodge(sorted(data), 0.08 * (float(gaps.min()) if len(gaps) else 1.0))
            for m, by_x in sorted(data.items()):
                xv = np.array([pos[v] for v in values if v in by_x], dtype=float) + offsets[m]
                yv = np.array([by_x[v][key] for v in values if v in by_x], dtype=float)
                colour = method_colour(m)
                good = np.isfinite(yv)
                if not good.any():
                    continue
                plot.plot(
                    xv[good],
                    yv[good],
                    pen=pg.mkPen(colour, width=2),
                    symbol=method_symbol(m),
                    symbolBrush=colour,
                    symbolPen=colour,
                    symbolSize=7,
                    name=m,
                )
                if err:
                    top, bottom = error_bars(by_x, [v for v in values if v in by_x], key)
                    plot.addItem(
                        pg.ErrorBarItem(
                            x=xv[good],
                            y=yv[good],
                            top=top[good],
                            bottom=bottom[good],
                            beam=0.0,
                            pen=pg.mkPen(colour, width=1.5),
                        )
                    )
            if key == "success_pct":
                shown = [by_x[v][key] for by_x in data.values() for v in values if v in by_x]
                lows = [
                    by_x[v]["success_low"] for by_x in data.values() for v in values if v in by_x
                ]
                plot.setYRange(*success_range(shown, lows), padding=0)
            elif key == "efficiency_mean":
                plot.setYRange(0, 102, padding=0)
        win.nextRow()
    return win


def export_widget_image(win: Any, out: str | os.PathLike[str], width: int | None = None) -> None:
    """Write ``win``'s scene to PNG or SVG by extension, through a temporary name."""
    target = Path(out)
    if target.suffix.lower() not in (".png", ".svg"):
        raise ValueError(f"--out: {target.name} must end in .png or .svg")
    item = win.scene() if hasattr(win, "scene") else win
    write_picture(item, target, title=target.stem, width=width)
