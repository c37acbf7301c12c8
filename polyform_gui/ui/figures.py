"""Summary plots of an experiment CSV, drawn with pyqtgraph and exported headless.

One row of panels per swept variable (followers, spread, LIDAR step, ...): success %,
mean completion time of the successful trials with its 95 % confidence interval, and
mean efficiency; one line per method. Used by ``polyform figure`` and the Experiments
window.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .export import write_picture

# One colour per method, the same in every plot (colour-blind safe, Okabe-Ito).
METHOD_COLOURS = {
    "least-power": "#0072B2",
    "minimum-time": "#D55E00",
    "cluster-matching": "#009E73",
    "greedy": "#CC79A7",
}


def method_colour(method: str) -> str:
    return METHOD_COLOURS.get(method, "#555555")


PANELS = (
    ("success_pct", "success (%)", None),
    ("completion_mean", "completion time (s)", "completion_ci95"),
    ("efficiency_mean", "efficiency (%)", None),
)
LABELS = {
    "robots": "followers",
    "spread": "spread",
    "lidar.step_deg": "LIDAR step (°)",
    "lidar.noise_frac": "range noise (fraction)",
    "estimator": "estimator",
}
_NOT_X = {"method", "trial", "seed"}


def parse_rows(text: str) -> tuple[list[str], list[dict[str, Any]]]:
    """The experiment CSV's columns and typed rows."""
    reader = csv.DictReader(io.StringIO(text))
    rows = []
    for rec in reader:
        row: dict[str, Any] = {}
        for k, v in rec.items():
            if v in ("true", "false"):
                row[k] = v == "true"
            else:
                try:
                    row[k] = float(v) if v != "" else math.nan
                except ValueError:
                    row[k] = v
        rows.append(row)
    cols = list(reader.fieldnames or [])
    need = {"success", "completion_time", "efficiency", "trial"}
    if not need <= set(cols):
        missing = sorted(need - set(cols))
        raise ValueError(f"not an experiment CSV: missing column(s) {', '.join(missing)}")
    if not rows:
        raise ValueError("the CSV has no rows")
    return cols, rows


def swept_variables(cols: Sequence[str], rows: Sequence[dict[str, Any]]) -> list[str]:
    """Configuration columns (those before ``trial``) with more than one value."""
    config = cols[: cols.index("trial")]
    out = [c for c in config if c not in _NOT_X and len({repr(r[c]) for r in rows}) > 1]
    return out or [c for c in config if c not in _NOT_X][:1]


def summary(rows: Sequence[dict[str, Any]], x: str) -> dict[str, dict[Any, dict[str, float]]]:
    """Per method, per value of ``x``: success %, completion mean and CI, efficiency."""
    out: dict[str, dict[Any, dict[str, float]]] = {}
    groups: dict[tuple[str, Any], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((str(r.get("method", "all")), r[x]), []).append(r)
    for (m, xv), rs in groups.items():
        ok = np.array([r["completion_time"] for r in rs if r["success"]], dtype=float)
        ci = 1.96 * ok.std(ddof=1) / math.sqrt(len(ok)) if len(ok) > 1 else 0.0
        out.setdefault(m, {})[xv] = {
            "success_pct": 100.0 * sum(bool(r["success"]) for r in rs) / len(rs),
            "completion_mean": float(ok.mean()) if len(ok) else math.nan,
            "completion_ci95": float(ci),
            "efficiency_mean": float(np.mean([r["efficiency"] for r in rs])),
            "n": float(len(rs)),
        }
    return out


def success_range(values: Sequence[float]) -> tuple[float, float]:
    """The success axis: from a multiple of 5 below the lowest rate up to 100.

    Success rates of a few hundred trials sit within a few percent of 100; on a 0-100 axis
    every method's line would lie on the top edge.
    """
    finite = [float(v) for v in values if math.isfinite(float(v))]
    lo = min(finite, default=0.0)
    bottom = max(0.0, 5.0 * math.floor((lo - 1.0) / 5.0))
    return bottom, 100.0 + 0.04 * (100.0 - bottom)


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
            for m, by_x in sorted(data.items()):
                xv = np.array([pos[v] for v in values if v in by_x], dtype=float)
                yv = np.array([by_x[v][key] for v in values if v in by_x], dtype=float)
                colour = method_colour(m)
                good = np.isfinite(yv)
                if not good.any():
                    continue
                plot.plot(
                    xv[good],
                    yv[good],
                    pen=pg.mkPen(colour, width=2),
                    symbol="o",
                    symbolBrush=colour,
                    symbolPen=colour,
                    symbolSize=7,
                    name=m,
                )
                if err:
                    ev = np.array([by_x[v][err] for v in values if v in by_x], dtype=float)
                    plot.addItem(
                        pg.ErrorBarItem(
                            x=xv[good],
                            y=yv[good],
                            height=2 * ev[good],
                            beam=0.0,
                            pen=pg.mkPen(colour, width=1.5),
                        )
                    )
            if key == "success_pct":
                shown = [by_x[v][key] for by_x in data.values() for v in values if v in by_x]
                plot.setYRange(*success_range(shown), padding=0)
            elif key == "efficiency_mean":
                plot.setYRange(0, 102, padding=0)
        win.nextRow()
    return win


def export_widget_image(win: Any, out: str | os.PathLike[str], width: int | None = None) -> None:
    """Write ``win``'s scene to PNG or SVG by extension, through a temporary name."""
    target = Path(out)
    if target.suffix.lower() not in (".png", ".svg"):
        raise ValueError(f"--out: {target.name} must end in .png or .svg")
    if not target.parent.exists():
        raise OSError(f"folder {target.parent} does not exist")
    item = win.scene() if hasattr(win, "scene") else win
    write_picture(item, target, title=target.stem, width=width)


def figure_from_csv(text: str, out: str | os.PathLike[str], title: str = "") -> None:
    """Headless: draw the summary of an experiment CSV and write it to ``out``."""
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from PySide6 import QtWidgets

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    win = build_figure(text, title)
    win.show()
    app.processEvents()
    export_widget_image(win, out)
    win.close()
