"""How runs, metrics and scenarios show themselves: one-line reprs and notebook HTML.

``repr(run)`` is one short line (method, followers, outcome, completion time), not the
arrays inside; ``run._repr_html_()`` (what Jupyter shows) is a small table of the metrics
beside an SVG picture of the final state, drawn here as plain SVG text (no Qt, no
matplotlib). Floats are shown to 4 significant digits (`short`), so a time that is a sum
of ticks reads ``4.85``, not ``4.8500000000000005``; the values themselves are untouched.
"""

from __future__ import annotations

import html
import math
from collections.abc import Iterable, Sequence
from dataclasses import fields
from typing import TYPE_CHECKING, Any

import numpy as np

from . import libm
from .obstacles import CircleObstacle, PolygonObstacle, SegmentObstacle

if TYPE_CHECKING:
    from .run import Metrics, Run
    from .scenario import Scenario

#: Longest failure text a one-line repr quotes (the rest is cut with "...").
FAILURE_CHARS = 80
#: Points per robot path in the SVG picture (a long run's trajectory is thinned to this).
SVG_PATH_POINTS = 120


def short(value: Any) -> str:
    """A number for display: 4 significant digits, whole above 10,000, ``nan`` for none.

    >>> short(4.8500000000000005), short(96.42857), short(123456.7), short(float("nan"))
    ('4.85', '96.43', '123457', 'nan')
    """
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        return str(value)
    if isinstance(value, int | np.integer):
        return str(int(value))
    v = float(value)
    if not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if abs(v) >= 1e4:
        return f"{v:.0f}"
    return f"{v:.4g}"


def _cut(text: str, n: int = FAILURE_CHARS) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


# --------------------------------------------------------------------------- one line


def outcome(m: Metrics) -> str:
    """``success in 4.85 s`` or ``failed after 120 s: F2 was not localised``."""
    if m.success:
        return f"success in {short(m.completion_time)} s"
    why = f": {_cut(m.failure)}" if m.failure else ""
    return f"failed after {short(m.completion_time)} s{why}"


def run_repr(run: Run) -> str:
    """``<Run least-power/heap: 5 followers, success in 4.85 s, efficiency 72.4 %>``."""
    m = run.metrics
    how = f"{run.method}/{run.solver}" if run.solver else run.method
    extra = f", {_plural(m.collisions, 'collision')}" if m.collisions else ""
    return (
        f"<Run {how}: {_plural(run.scenario.n_followers, 'follower')}, {outcome(m)}, "
        f"efficiency {short(m.efficiency)} %{extra}>"
    )


#: The metrics a one-line `Metrics` repr shows (the HTML table shows them all).
_KEY_METRICS = (
    "success",
    "completion_time",
    "efficiency",
    "collisions",
    "waits",
    "min_separation",
    "localised",
    "localisation_error_mean",
    "total_path_length",
)


def metrics_repr(m: Metrics) -> str:
    """``Metrics(success=True, completion_time=4.85, efficiency=72.4, ...)``: the main
    values, floats to 4 digits, the failure text cut."""
    parts = [f"{name}={short(getattr(m, name))}" for name in _KEY_METRICS]
    if m.failure:
        parts.insert(1, f"failure={_cut(m.failure, 60)!r}")
    return f"Metrics({', '.join(parts)}, ...)"


def scenario_repr(s: Scenario) -> str:
    """``<Scenario 'five followers': 5 followers, arena 500 x 500, least-power/heap, ...>``."""
    name = f" {_cut(s.name, 40)!r}" if s.name else ""
    obstacles = f", {_plural(len(s.obstacles), 'obstacle')}" if s.obstacles else ""
    return (
        f"<Scenario{name}: {_plural(s.n_followers, 'follower')}, arena "
        f"{short(s.arena.width)} x {short(s.arena.height)}, {s.method}/{s.solver}, "
        f"{s.formation.shape} formation, {s.motion.guidance}, seed {s.seed}{obstacles}>"
    )


# --------------------------------------------------------------------------- HTML

_TABLE_STYLE = "border-collapse:collapse;font-size:12px;margin:0"
_CELL = "padding:1px 8px;text-align:left;border:none"


def _table(rows: Iterable[tuple[str, Any]], caption: str = "") -> str:
    body = "".join(
        f'<tr><th style="{_CELL};font-weight:600">{html.escape(k)}</th>'
        f'<td style="{_CELL}">{html.escape(short(v))}</td></tr>'
        for k, v in rows
    )
    cap = (
        f'<caption style="text-align:left;font-weight:600;padding:2px 0">'
        f"{html.escape(caption)}</caption>"
        if caption
        else ""
    )
    return f'<table style="{_TABLE_STYLE}">{cap}{body}</table>'


def _side_by_side(left: str, right: str) -> str:
    return (
        '<div style="display:flex;gap:16px;align-items:flex-start">'
        f"<div>{left}</div><div>{right}</div></div>"
    )


def metrics_html(m: Metrics) -> str:
    """Every metric in a two-column table."""
    return _table(((f.name, getattr(m, f.name)) for f in fields(m)), "Metrics")


def run_html(run: Run) -> str:
    """The run's main numbers beside an SVG picture of its final state."""
    m = run.metrics
    rows: list[tuple[str, Any]] = [
        ("method", run.method),
        ("solver", run.solver or "-"),
        ("followers", run.scenario.n_followers),
        ("outcome", "success" if m.success else "failed"),
    ]
    if m.failure:
        rows.append(("failure", _cut(m.failure, 120)))
    rows += [
        ("completion time (s)", m.completion_time),
        ("efficiency (%)", m.efficiency),
        ("collisions", m.collisions),
        ("waits", m.waits),
        ("min separation", m.min_separation),
        ("localised", f"{m.localised} of {run.scenario.n_followers}"),
        ("localisation error (mean)", m.localisation_error_mean),
        ("total path", m.total_path_length),
        ("sum / max cost", f"{short(m.sum_cost)} / {short(m.max_cost)}"),
        ("ticks", len(run.times)),
    ]
    return _side_by_side(_table(rows, "Run"), svg_picture(run.scenario, run))


def scenario_html(s: Scenario) -> str:
    """The scenario's main settings beside an SVG picture of where it starts."""
    rows: list[tuple[str, Any]] = [
        ("name", s.name or "-"),
        ("followers", s.n_followers),
        ("obstacles", len(s.obstacles)),
        ("arena", f"{short(s.arena.width)} x {short(s.arena.height)}"),
        ("method / solver", f"{s.method} / {s.solver}"),
        ("formation", s.formation.shape),
        ("guidance", s.motion.guidance),
        ("localisation", s.localization.mode),
        ("estimator", s.estimator),
        ("LIDAR step (deg)", s.lidar.step_deg),
        ("profile", s.profile),
        ("seed", s.seed),
    ]
    return _side_by_side(_table(rows, "Scenario"), svg_picture(s))


# --------------------------------------------------------------------------- SVG


def _colours() -> tuple[str, Sequence[str], str]:
    from polyform_gui.colours import FOLLOWERS, GOAL, LEADER

    return LEADER, FOLLOWERS, GOAL


def _thin(points: np.ndarray, n: int) -> np.ndarray:
    """At most ``n`` points of a path, its first and last kept."""
    if len(points) <= n:
        return points
    keep = np.unique(np.linspace(0, len(points) - 1, n).round().astype(int))
    return np.asarray(points[keep], dtype=float)


def _num(v: float) -> str:
    return f"{v:.1f}".rstrip("0").rstrip(".")


def _view(s: Scenario, run: Run | None, poses: np.ndarray) -> tuple[float, float, float, float]:
    """The part of the arena worth showing: everything drawn, 4 radii around, in the
    arena (a small layout in a large arena is not a dot in the middle)."""
    pts = [poses[:, :2]]
    if run is not None:
        pts += [np.asarray(run.trajectory[:, :, :2], dtype=float).reshape(-1, 2), run.goals]
    for ob in s.obstacles:
        if isinstance(ob, CircleObstacle):
            pts.append(np.array([[ob.x - ob.r, ob.y - ob.r], [ob.x + ob.r, ob.y + ob.r]]))
        elif isinstance(ob, PolygonObstacle):
            pts.append(np.asarray(ob.points, dtype=float))
        elif isinstance(ob, SegmentObstacle):
            pts.append(np.asarray([ob.a, ob.b], dtype=float))
    xy = np.vstack([p.reshape(-1, 2) for p in pts if len(p)])
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    w, h = float(s.arena.width), float(s.arena.height)
    if not len(xy):
        return 0.0, 0.0, w, h
    pad = 4.0 * float(s.robot.radius)
    x0, y0 = np.maximum(xy.min(axis=0) - pad, 0.0)
    x1, y1 = np.minimum(xy.max(axis=0) + pad, [w, h])
    if x1 <= x0 or y1 <= y0:
        return 0.0, 0.0, w, h
    return float(x0), float(y0), float(x1), float(y1)


def svg_picture(s: Scenario, run: Run | None = None, size: int = 220) -> str:
    """An SVG picture of the arena: obstacles, robots (the leader dark), and for a run
    its goals, the paths driven and where every robot ended. ``size`` is the width in
    pixels; y points up as in the arena."""
    leader, followers, goal_colour = _colours()
    w, h = float(s.arena.width), float(s.arena.height)
    r = float(s.robot.radius)
    poses = np.asarray(run.trajectory[-1], dtype=float) if run is not None else s.poses()
    x0, y0, x1, y1 = _view(s, run, poses)
    vw, vh = x1 - x0, y1 - y0
    stroke = max(vw, vh) / size  # about one pixel
    px_h = size * vh / vw
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{px_h:.0f}" '
        f'viewBox="{_num(x0)} {_num(-y1)} {_num(vw)} {_num(vh)}">',
        '<g transform="scale(1 -1)">',  # y up, as in the arena
        f'<rect x="{_num(x0)}" y="{_num(y0)}" width="{_num(vw)}" height="{_num(vh)}" '
        'fill="#fbfbfb"/>',
        f'<rect x="0" y="0" width="{_num(w)}" height="{_num(h)}" fill="none" '
        f'stroke="#444" stroke-width="{2 * stroke:.2f}"/>',
    ]
    for ob in s.obstacles:
        if isinstance(ob, CircleObstacle):
            parts.append(
                f'<circle cx="{_num(ob.x)}" cy="{_num(ob.y)}" r="{_num(ob.r)}" fill="#c9ccd1"/>'
            )
        elif isinstance(ob, PolygonObstacle):
            pts = " ".join(f"{_num(x)},{_num(y)}" for x, y in ob.points)
            parts.append(f'<polygon points="{pts}" fill="#c9ccd1"/>')
        elif isinstance(ob, SegmentObstacle):
            (ax, ay), (bx, by) = ob.a, ob.b
            parts.append(
                f'<line x1="{_num(ax)}" y1="{_num(ay)}" x2="{_num(bx)}" y2="{_num(by)}" '
                f'stroke="#8a8f96" stroke-width="{3 * stroke:.2f}"/>'
            )
    if run is not None:
        for g in np.asarray(run.goals, dtype=float):
            parts.append(
                f'<circle cx="{_num(g[0])}" cy="{_num(g[1])}" r="{_num(r)}" fill="none" '
                f'stroke="{goal_colour}" stroke-width="{stroke:.2f}" '
                f'stroke-dasharray="{2 * stroke:.2f}"/>'
            )
        for k in range(run.trajectory.shape[1]):
            path = _thin(np.asarray(run.trajectory[:, k, :2], dtype=float), SVG_PATH_POINTS)
            colour = leader if k == 0 else followers[(k - 1) % len(followers)]
            pts = " ".join(f"{_num(x)},{_num(y)}" for x, y in path)
            parts.append(
                f'<polyline points="{pts}" fill="none" stroke="{colour}" '
                f'stroke-width="{1.5 * stroke:.2f}" stroke-opacity="0.7"/>'
            )
    for k, (x, y, th) in enumerate(poses):
        colour = leader if k == 0 else followers[(k - 1) % len(followers)]
        hx, hy = x + r * libm.fcos(th), y + r * libm.fsin(th)
        parts.append(
            f'<circle cx="{_num(x)}" cy="{_num(y)}" r="{_num(r)}" fill="{colour}" '
            f'fill-opacity="0.85"/>'
            f'<line x1="{_num(x)}" y1="{_num(y)}" x2="{_num(hx)}" y2="{_num(hy)}" '
            f'stroke="#fff" stroke-width="{1.5 * stroke:.2f}"/>'
        )
    parts.append("</g></svg>")
    return "".join(parts)
