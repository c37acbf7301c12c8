"""One timeline for the whole run: the sweep, then the execution, under one cursor.

The x axis is time in seconds from the start of the execution; before 0 a shaded span
stands for the LIDAR sweep (drawn at least `SWEEP_SHARE` of the run wide, so there is
room to scrub into it: its position there is the share of the sweep revealed). Per-robot
plots over time share the axis: each follower's distance to its goal, its speed, its
wheel speeds (eqs. 4–8 solved for the wheels from the executed motion) and how far the
leader's estimate of it is from the truth, with a tick at every LIDAR sweep. A row of
buttons chooses the plots shown; each keeps a readable height (the panel scrolls when
they do not fit).

The curves cost nothing during playback: each plot's curves are one `TrackCurves` item,
built once per run, downsampled to the plot's width in pixels (the minimum and the
maximum of every pixel column, so no peak is lost) and clipped to the x range shown,
and painted into a pixmap that is only redrawn when the view or the selection changes.
Playback moves one cursor line per plot. Dragging a cursor writes the view state (into
the sweep it shows Scan at that share of the sweep, after 0 Execute at that time); the
view state's time and sweep move the cursors. A new per-robot quantity over time is one
more entry in `TRACKS`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
import pyqtgraph.functions as fn
from PySide6 import QtCore, QtGui, QtWidgets

from ..arena.palette import robot_colour

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

SWEEP_SHARE = 0.08  # the sweep's span before 0, at least this share of the run
VIEW_MIN_HEIGHT = 60  # pixels of a plot's curves, however many robots
PLOT_MIN_HEIGHT = VIEW_MIN_HEIGHT + 20  # with its title
AXIS_HEIGHT = 40  # the time axis under the last plot: ticks and "time (s)"
DEFAULT_TRACKS = ("distance", "error")
THIN, THICK = 1.2, 3.0


def _velocities(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """Forward speed v and turn rate w of every robot between ticks, (T, N + 1) each."""
    t = np.asarray(run.times, dtype=float)
    traj = np.asarray(run.trajectory, dtype=float)
    if len(t) < 2:
        zeros = np.zeros(traj.shape[:2])
        return zeros, zeros
    dt = np.diff(t)[:, None]
    d = np.diff(traj[:, :, :2], axis=0)
    heading = traj[:-1, :, 2]
    v = (d[..., 0] * np.cos(heading) + d[..., 1] * np.sin(heading)) / dt
    dth = (np.diff(traj[:, :, 2], axis=0) + np.pi) % (2 * np.pi) - np.pi
    w = dth / dt
    # Values hold from a tick to the next; the last tick repeats the last step.
    return np.vstack([v, v[-1:]]), np.vstack([w, w[-1:]])


def distance_to_goal(run: Run) -> np.ndarray:
    """Each follower's distance to its goal at every tick, (T, N)."""
    goals = np.asarray(run.goals, dtype=float)
    goal_of = np.asarray(run.assignment.goal_of, dtype=int)
    xy = np.asarray(run.trajectory, dtype=float)[:, 1:, :2]
    return np.hypot(*(xy - goals[goal_of][None]).transpose(2, 0, 1))


def speed(run: Run) -> np.ndarray:
    """Each follower's forward speed (units/s) at every tick, (T, N)."""
    return _velocities(run)[0][:, 1:]


def wheel_speeds(run: Run) -> np.ndarray:
    """Right then left wheel angular speeds (rad/s) of each follower, (T, 2N): eqs. 4–8,
    v = R (wr + wl) / 2 and w = R (wr - wl) / L, solved for wr and wl."""
    v, w = _velocities(run)
    geom = run.scenario.robot
    r, half = float(geom.wheel_radius), 0.5 * float(geom.axle_length)
    right = (v + w * half) / r
    left = (v - w * half) / r
    return np.hstack([right[:, 1:], left[:, 1:]])


def estimate_error(run: Run) -> np.ndarray:
    """Distance from the leader's estimate of each follower to the truth at every tick,
    (T, N); NaN where the leader has no estimate (a follower it never localised)."""
    if run.estimates is None:
        return np.full((len(run.times), len(run.followers)), np.nan)
    est = np.asarray(run.estimates, dtype=float)[:, 1:, :2]
    xy = np.asarray(run.trajectory, dtype=float)[:, 1:, :2]
    return np.hypot(*(est - xy).transpose(2, 0, 1))


@dataclass(frozen=True)
class Track:
    """One plot of the timeline: ``values(run)`` is (T, N) or (T, 2N) for two per robot."""

    name: str
    title: str
    label: str
    values: Callable[[Run], np.ndarray]
    two_per_robot: bool = False


TRACKS: tuple[Track, ...] = (
    Track("distance", "To goal", "distance to goal (cm)", distance_to_goal),
    Track("speed", "Speed", "speed (cm/s)", speed),
    Track("wheels", "Wheels", "wheel speeds (rad/s): right solid, left dashed", wheel_speeds, True),
    Track("error", "Estimate error", "estimate error (cm); triangles: sweeps", estimate_error),
)


def peak_decimate(
    t: np.ndarray, values: np.ndarray, x0: float, x1: float, pixels: int
) -> tuple[np.ndarray, np.ndarray]:
    """The samples of ``values`` ((T, K) over times ``t``) that a plot ``pixels`` wide
    showing ``[x0, x1]`` needs: the ticks in view (and one either side), and where they
    are more than two a pixel, each run of ticks replaced by its minimum and its maximum
    (NaN only where the whole run is NaN), so every peak stays drawn.
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float)
    if len(t) == 0 or v.size == 0:
        return t, v.reshape(len(t), -1) if v.size else np.zeros((len(t), 0))
    i0 = max(int(np.searchsorted(t, x0, side="left")) - 1, 0)
    i1 = min(int(np.searchsorted(t, x1, side="right")) + 1, len(t))
    t, v = t[i0:i1], v[i0:i1]
    pixels = max(int(pixels), 1)
    k = int(np.ceil(len(t) / pixels))
    if k <= 2:
        return t, v
    bins = len(t) // k
    head = v[: bins * k].reshape(bins, k, -1)
    lo = np.fmin.reduce(head, axis=1)
    hi = np.fmax.reduce(head, axis=1)
    xs = np.repeat(t[: bins * k : k], 2)
    ys = np.stack([lo, hi], axis=1).reshape(2 * bins, -1)
    # the ticks after the last whole bin, as they are
    return np.concatenate([xs, t[bins * k :]]), np.concatenate([ys, v[bins * k :]])


class TrackCurves(pg.GraphicsObject):
    """Every robot's curve of one track, painted by one item from a cached pixmap.

    ``robots[j]`` owns column j of the values; ``dashed[j]`` draws it dashed. The item is
    cached in device coordinates: a cursor passing over it blits the pixmap instead of
    stroking the curves again; the pixmap is remade when the view moves, the window
    (`set_window`) changes or a robot is highlighted.
    """

    def __init__(self) -> None:
        super().__init__()
        self.setCacheMode(QtWidgets.QGraphicsItem.CacheMode.DeviceCoordinateCache)
        self._t = np.zeros(0)
        self._v = np.zeros((0, 0))
        self.robots: list[int] = []
        self.dashed: list[bool] = []
        self._paths: list[QtGui.QPainterPath] = []
        self._rect = QtCore.QRectF()
        self._x_bounds = (0.0, 0.0)
        self._y_bounds = (0.0, 0.0)
        self._window: tuple[float, float, int] = (0.0, 0.0, 0)
        self._selected: int | None = None
        self.points_drawn = 0  # samples in the paths (all curves)

    def set_data(
        self,
        t: np.ndarray,
        values: np.ndarray,
        robots: Sequence[int],
        dashed: Sequence[bool] | None = None,
    ) -> None:
        """Curves ``values[:, j]`` over ``t`` for ``robots[j]`` (columns with no finite
        value are left out: nothing to draw)."""
        t = np.asarray(t, dtype=float)
        v = np.asarray(values, dtype=float)
        v = v.reshape(len(t), -1) if v.size else np.zeros((len(t), len(robots)))
        dashed = list(dashed) if dashed is not None else [False] * v.shape[1]
        keep = np.isfinite(v).any(axis=0) if len(t) else np.zeros(v.shape[1], dtype=bool)
        self.prepareGeometryChange()
        self._t, self._v = t, v[:, keep]
        self.robots = [int(r) for r, k in zip(robots, keep) if k]
        self.dashed = [bool(d) for d, k in zip(dashed, keep) if k]
        finite = self._v[np.isfinite(self._v)]
        if len(t) and finite.size:
            self._x_bounds = (float(t[0]), float(t[-1]))
            self._y_bounds = (float(finite.min()), float(finite.max()))
            (x0, x1), (y0, y1) = self._x_bounds, self._y_bounds
            self._rect = QtCore.QRectF(x0, y0, max(x1 - x0, 1e-9), max(y1 - y0, 1e-9))
        else:
            self._x_bounds = self._y_bounds = (0.0, 0.0)
            self._rect = QtCore.QRectF()
        self._build()

    def values(self) -> tuple[np.ndarray, np.ndarray]:
        """The times and the (T, K) values drawn, column j for ``robots[j]``."""
        return self._t, self._v

    def set_window(self, x0: float, x1: float, pixels: int) -> None:
        """The x range shown and the plot's width in pixels: the curves are remade for them."""
        window = (float(x0), float(x1), max(int(pixels), 1))
        if window != self._window:
            self._window = window
            self._build()

    def _build(self) -> None:
        x0, x1, pixels = self._window
        if pixels <= 1 or x1 <= x0:  # not laid out yet: the whole run at a nominal width
            x0, x1, pixels = -np.inf, np.inf, 1000
        xs, ys = peak_decimate(self._t, self._v, x0, x1, pixels)
        self._paths = []
        self.points_drawn = 0
        for j in range(ys.shape[1] if ys.ndim == 2 else 0):
            y = ys[:, j]
            ok = np.isfinite(y)
            if ok.sum() < 1:
                self._paths.append(QtGui.QPainterPath())
                continue
            self._paths.append(fn.arrayToQPath(xs, y, connect="finite"))
            self.points_drawn += int(ok.sum())
        self.update()

    def pen(self, j: int) -> QtGui.QPen:
        """The pen of column ``j``: its robot's colour, thicker when that robot is selected."""
        robot = self.robots[j]
        pen = QtGui.QPen(robot_colour(robot), THICK if robot == self._selected else THIN)
        pen.setCosmetic(True)
        if self.dashed[j]:
            pen.setStyle(QtCore.Qt.PenStyle.DashLine)
        return pen

    def set_selected(self, robot: int | None) -> None:
        """Draw ``robot``'s curves thicker and on top (None: none)."""
        if robot != self._selected:
            self._selected = robot
            self.update()

    def boundingRect(self) -> QtCore.QRectF:  # noqa: N802 - Qt's name
        """The extent of the curves: the run's time span by the values' range."""
        return self._rect

    def dataBounds(  # noqa: N802 - pyqtgraph's name
        self, ax: int, frac: float = 1.0, orthoRange: Any = None
    ) -> tuple[float, float] | tuple[None, None]:
        """The range of times (``ax`` 0) or values (``ax`` 1) for the plot's auto-range;
        (None, None) when there is nothing finite to show."""
        if self._rect.isNull():
            return (None, None)
        return self._x_bounds if ax == 0 else self._y_bounds

    def paint(self, painter: QtGui.QPainter, option: Any, widget: Any = None) -> None:
        """Stroke every column's curve with its pen; the selected robot's last, on top."""
        painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, True)
        order = sorted(range(len(self._paths)), key=lambda j: self.robots[j] == self._selected)
        for j in order:
            path = self._paths[j]
            if not path.isEmpty():
                painter.setPen(self.pen(j))
                painter.drawPath(path)


class TimeAxis(pg.AxisItem):
    """Seconds from the start of the execution; the sweep's span before 0 reads "scan"
    (when there is room for the word between the plot's edge and the 0)."""

    SWEEP_WORD = "scan"

    def __init__(self) -> None:
        super().__init__("bottom")
        self.enableAutoSIPrefix(False)
        self.sweep_span = 0.0

    def tickValues(self, minVal: float, maxVal: float, size: float) -> list[Any]:  # noqa: N802, N803
        """pyqtgraph's ticks for times from 0 on, plus one tick in the middle of the sweep's span
        before 0 when its word fits."""
        levels = [
            (spacing, [v for v in values if v >= -1e-9])
            for spacing, values in super().tickValues(max(minVal, 0.0), maxVal, size)
        ]
        mid = -0.5 * self.sweep_span
        if self.sweep_span > 0 and minVal <= mid <= maxVal and maxVal > minVal:
            fm = QtGui.QFontMetrics(self.style.get("tickFont") or QtGui.QFont())
            span_px = self.sweep_span * size / (maxVal - minVal)
            word = fm.horizontalAdvance(self.SWEEP_WORD)
            zero = fm.horizontalAdvance("0")
            if span_px >= word + zero + 6:  # the word, clear of the 0 label
                levels.insert(0, (self.sweep_span, [mid]))
        return levels

    def tickStrings(self, values: list[float], scale: float, spacing: float) -> list[str]:  # noqa: N802
        """The word ``scan`` for the sweep's tick, else pyqtgraph's numbers."""
        if self.sweep_span > 0 and spacing == self.sweep_span:
            return [self.SWEEP_WORD for _ in values]
        return super().tickStrings(values, scale, spacing)


def _beyond(y_range: Sequence[float]) -> tuple[float, float]:
    """A y range as tall again above and below ``y_range``: a cursor spanning it covers
    the view with room for a little panning."""
    y0, y1 = float(y_range[0]), float(y_range[1])
    h = abs(y1 - y0)
    return y0 - h, y1 + h


class CursorLine(pg.GraphicsObject):
    """A vertical line at x = ``value()``, dragged with the mouse.

    pyqtgraph's `InfiniteLine` marks its whole view box for repainting whenever it moves;
    this one marks only the strip it leaves and the strip it enters, so a cursor moving
    at 60 frames a second costs a few columns of pixels, not the plot.
    ``sigPositionChanged(self)`` follows every change of position (drags included).
    """

    sigPositionChanged = QtCore.Signal(object)
    HALF_WIDTH_PX = 5.0  # the strip it repaints and the reach of a grab, either side

    def __init__(self, pen: QtGui.QPen, hover_pen: QtGui.QPen) -> None:
        super().__init__()
        self._pen, self._hover_pen = QtGui.QPen(pen), QtGui.QPen(hover_pen)
        for p in (self._pen, self._hover_pen):
            p.setCosmetic(True)
        self._hover = False
        self._px: float | None = None  # arena units a pixel, while the view stands
        self._span = (0.0, 1.0)
        self.setAcceptHoverEvents(True)
        # A move would otherwise tell the view box its bounds changed, and the view box
        # (auto-ranging y) repaints itself whole.
        self.setFlag(self.GraphicsItemFlag.ItemSendsGeometryChanges, False)

    def value(self) -> float:
        """The line's x position (seconds on the time axis; negative in the sweep's span)."""
        return float(self.pos().x())

    def setValue(self, x: float) -> None:  # noqa: N802 - as InfiniteLine's
        """Move the line to ``x``; emits ``sigPositionChanged`` on a change."""
        if float(x) != self.pos().x():
            self.setPos(float(x), 0.0)
            self.sigPositionChanged.emit(self)

    def set_span(self, y0: float, y1: float) -> None:
        """The y range the line runs over (the view's)."""
        if (y0, y1) != self._span:
            self.prepareGeometryChange()
            self._span = (float(y0), float(y1))

    def boundingRect(self) -> QtCore.QRectF:  # noqa: N802 - Qt's name
        """The strip `HALF_WIDTH_PX` pixels either side of the line, over its vertical span."""
        if self._px is None:  # once per change of view, not at each of Qt's calls
            self._px = self.pixelLength(QtCore.QPointF(1.0, 0.0)) or 0.0
        w = self.HALF_WIDTH_PX * self._px
        y0, y1 = self._span
        return QtCore.QRectF(-w, y0, 2.0 * w, y1 - y0)

    def viewTransformChanged(self) -> None:  # noqa: N802 - pyqtgraph's name
        """Measure the pixel again on a zoom: the strip's width is in pixels."""
        self._px = None
        self.prepareGeometryChange()
        super().viewTransformChanged()

    def paint(self, painter: QtGui.QPainter, option: Any, widget: Any = None) -> None:
        """Draw the line, in the hover pen while the mouse is over it."""
        painter.setPen(self._hover_pen if self._hover else self._pen)
        y0, y1 = self._span
        painter.drawLine(QtCore.QPointF(0.0, y0), QtCore.QPointF(0.0, y1))

    def hoverEvent(self, ev: Any) -> None:  # noqa: N802 - pyqtgraph's name
        """Take left-button drags while the mouse is over the line, and show the hover pen."""
        hover = not ev.isExit() and ev.acceptDrags(QtCore.Qt.MouseButton.LeftButton)
        if hover != self._hover:
            self._hover = hover
            self.update()

    def mouseDragEvent(self, ev: Any) -> None:  # noqa: N802 - pyqtgraph's name
        """Follow a left-button drag: the line's x goes where the mouse is."""
        if ev.button() != QtCore.Qt.MouseButton.LeftButton:
            ev.ignore()
            return
        ev.accept()
        self.setValue(float(self.mapToParent(ev.pos()).x()))


class TimelinePanel(QtWidgets.QWidget):
    """Linked per-robot plots over time with one cursor; writes and follows a `ViewState`."""

    def __init__(self, view: Any, parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self.view = view
        self._run: Run | None = None
        self._scan_seconds = 0.0
        self._span = 0.0  # the sweep's width on the axis (at least SWEEP_SHARE of the run)
        self._beams = 0
        self._moving = False
        self.graphics = pg.GraphicsLayoutWidget()
        self.graphics.setBackground("w")
        self.plots: dict[str, pg.PlotItem] = {}
        self.tracks: dict[str, TrackCurves] = {}
        self.cursors: dict[str, CursorLine] = {}
        self.scan_regions: dict[str, pg.LinearRegionItem] = {}
        self.buttons: dict[str, QtWidgets.QToolButton] = {}
        self._shown = [name for name in DEFAULT_TRACKS]
        # when a LIDAR sweep completed (the leader re-localised everyone), as ticks on the
        # estimate-error plot's zero line
        self.sweep_marks = pg.ScatterPlotItem(
            symbol="t1", size=7, pen=None, brush=pg.mkBrush(70, 70, 90, 200)
        )
        tick_font = QtGui.QFont()
        tick_font.setPointSizeF(max(tick_font.pointSizeF() - 1.0, 7.0))
        self._rebuild_timer = QtCore.QTimer(self)
        self._rebuild_timer.setSingleShot(True)
        self._rebuild_timer.setInterval(0)
        self._rebuild_timer.timeout.connect(self._fit_curves)
        chooser = QtWidgets.QHBoxLayout()
        chooser.setContentsMargins(4, 2, 4, 0)
        chooser.setSpacing(2)
        shown_label = QtWidgets.QLabel("Plots:")
        chooser.addWidget(shown_label)
        first: pg.PlotItem | None = None
        for track in TRACKS:
            axis = TimeAxis()
            plot = pg.PlotItem(axisItems={"bottom": axis})
            plot.setTitle(track.label, size="8pt", color="#333")
            plot.showGrid(x=True, y=True, alpha=0.2)
            plot.setMouseEnabled(x=True, y=False)
            plot.hideButtons()
            plot.setMenuEnabled(False)
            plot.getViewBox().setMinimumHeight(VIEW_MIN_HEIGHT)
            left = plot.getAxis("left")
            left.setWidth(52)
            left.enableAutoSIPrefix(False)
            left.setStyle(tickFont=tick_font, maxTickLevel=1)
            axis.setStyle(tickFont=tick_font)
            plot.setLabel("bottom", "time (s)", color="#333", size="8pt")
            if first is None:
                first = plot
            else:
                plot.setXLink(first)
            region = pg.LinearRegionItem(movable=False, brush=pg.mkBrush(120, 140, 170, 50))
            region.setZValue(-10)
            plot.addItem(region, ignoreBounds=True)
            curves = TrackCurves()
            plot.addItem(curves)
            cursor = CursorLine(pg.mkPen("#222", width=1.5), pg.mkPen("#f2a900", width=3))
            cursor.sigPositionChanged.connect(self._on_cursor_dragged)
            plot.getViewBox().sigYRangeChanged.connect(
                lambda _vb, r, c=cursor: c.set_span(*_beyond(r))
            )
            cursor.setZValue(30)
            plot.addItem(cursor, ignoreBounds=True)
            plot.getViewBox().sigXRangeChanged.connect(self._schedule_fit)
            plot.getViewBox().sigResized.connect(self._schedule_fit)
            self.plots[track.name] = plot
            self.tracks[track.name] = curves
            self.cursors[track.name] = cursor
            self.scan_regions[track.name] = region
            button = QtWidgets.QToolButton()
            button.setText(track.title)
            button.setCheckable(True)
            button.setChecked(track.name in self._shown)
            button.setToolTip(f"Show or hide the plot: {track.label}")
            button.toggled.connect(lambda on, n=track.name: self.show_track(n, on))
            chooser.addWidget(button)
            self.buttons[track.name] = button
        chooser.addStretch(1)
        self.plots["error"].addItem(self.sweep_marks)
        # Everything but the cursor stays still while a run plays: painted once into a
        # pixmap, blitted where the cursor passes.
        still = QtWidgets.QGraphicsItem.CacheMode.DeviceCoordinateCache
        for plot in self.plots.values():
            for axis in plot.axes.values():
                axis["item"].setCacheMode(still)
            plot.titleLabel.setCacheMode(still)
        for region in self.scan_regions.values():
            region.setCacheMode(still)
        self.sweep_marks.setCacheMode(still)
        self.scroll = QtWidgets.QScrollArea()
        self.scroll.setWidgetResizable(True)
        self.scroll.setFrameShape(QtWidgets.QFrame.Shape.NoFrame)
        self.scroll.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.scroll.setWidget(self.graphics)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.setSpacing(0)
        layout.addLayout(chooser)
        layout.addWidget(self.scroll, 1)
        self.graphics.setToolTip(
            "Each follower over time, in its colour; drag the cursor (the shaded span before "
            "0 is the LIDAR sweep) or press Space and the arrows; the wheel zooms the time"
        )
        self._lay_out()
        view.timeChanged.connect(self._on_time)
        view.sweepChanged.connect(self._on_sweep)
        view.selectionChanged.connect(self._on_selection)
        self.set_run(None)

    # -- plots shown ----------------------------------------------------------------------

    def shown_tracks(self) -> list[str]:
        """The names of the plots shown, top to bottom."""
        return list(self._shown)

    def show_track(self, name: str, on: bool = True) -> None:
        """Show or hide the plot of track ``name`` (at least one stays shown)."""
        if name not in self.plots:
            raise ValueError(f"unknown track {name!r}; one of {', '.join(self.plots)}")
        if on:
            shown = [t.name for t in TRACKS if t.name in self._shown or t.name == name]
        else:
            shown = [n for n in self._shown if n != name] or [name]  # one plot stays
        if shown != self._shown:
            self._shown = shown
            self._lay_out()
        for n, b in self.buttons.items():
            blocker = QtCore.QSignalBlocker(b)
            b.setChecked(n in self._shown)
            del blocker

    def _lay_out(self) -> None:
        layout = self.graphics.ci
        for plot in self.plots.values():
            if plot in layout.items:
                layout.removeItem(plot)
            plot.setVisible(False)
        for row, name in enumerate(self._shown):
            plot = self.plots[name]
            layout.addItem(plot, row=row, col=0)
            plot.setVisible(True)
            last = row == len(self._shown) - 1
            plot.getAxis("bottom").setStyle(showValues=last)
            plot.showLabel("bottom", last)
        self.graphics.setMinimumHeight(PLOT_MIN_HEIGHT * len(self._shown) + AXIS_HEIGHT)
        self._schedule_fit()

    # -- run ------------------------------------------------------------------------------

    def set_run(self, run: Run | None) -> None:
        """Draw ``run``'s tracks once (None clears them); the cursor goes to the view's time."""
        self._run = run
        if run is None or len(run.times) == 0:
            self._scan_seconds, self._span, self._beams = 0.0, 0.0, 0
            for track in self.tracks.values():
                track.set_data(np.zeros(0), np.zeros((0, 0)), [])
            self.sweep_marks.setData([], [])
            for name, region in self.scan_regions.items():
                region.setVisible(False)
                self.plots[name].getAxis("bottom").sweep_span = 0.0
            # back to the start, as a new run will be shown
            self.plots[TRACKS[0].name].setXRange(0.0, 1.0, padding=0.01)
            self._place(0.0)
            return
        t = np.asarray(run.times, dtype=float)
        t_end = float(t[-1])
        self._scan_seconds = 1.0 / float(run.scenario.lidar.rate_hz)
        self._span = max(self._scan_seconds, SWEEP_SHARE * max(t_end, self._scan_seconds))
        self._beams = max((len(s.ranges) for s in run.scans), default=0)
        n = len(run.followers)
        for track in TRACKS:
            values = track.values(run)
            robots = [1 + (j % n) for j in range(values.shape[1])] if n else []
            dashed = [track.two_per_robot and j >= n for j in range(values.shape[1])]
            self.tracks[track.name].set_data(t, values, robots, dashed)
        sweeps = np.asarray(run.sweep_times if run.sweep_times is not None else [], dtype=float)
        self.sweep_marks.setData(sweeps, np.zeros_like(sweeps))
        for name, region in self.scan_regions.items():
            region.setRegion((-self._span, 0.0))
            region.setVisible(True)
            self.plots[name].getAxis("bottom").sweep_span = self._span
        self.plots[TRACKS[0].name].setXRange(-self._span, max(t_end, 1e-6), padding=0.01)
        for plot in self.plots.values():
            plot.enableAutoRange(axis="y")
        self._on_selection(self.view.selection)
        self._schedule_fit()
        if self.view.phase == "scan":
            self._on_sweep(*self.view.sweep)
        else:
            self._place(self.view.time)

    def sweep_span(self) -> float:
        """The sweep's width on the time axis (x from -span to 0)."""
        return self._span

    def _schedule_fit(self, *_: object) -> None:
        self._rebuild_timer.start()

    def _fit_curves(self) -> None:
        """Each shown plot's curves remade for its x range and width in pixels."""
        for name in self._shown:
            vb = self.plots[name].getViewBox()
            (x0, x1), _ = vb.viewRange()
            self.tracks[name].set_window(x0, x1, round(vb.width()))

    # -- cursor ---------------------------------------------------------------------------

    def cursor_time(self) -> float:
        """The time the cursor marks (seconds; negative in the sweep's span before 0)."""
        return float(self.cursors[self._shown[0]].value())

    def _place(self, x: float) -> None:
        self._moving = True
        try:
            for name in self._shown:
                self.cursors[name].setValue(x)
        finally:
            self._moving = False

    def _on_time(self, t: float) -> None:
        if self.view.phase != "scan":
            self._place(t)

    def _on_sweep(self, robot: object, beams: int) -> None:
        if self.view.phase == "scan" and self._beams:
            self._place(-self._span * (1.0 - beams / self._beams))

    def _on_cursor_dragged(self, line: CursorLine) -> None:
        if self._moving or self._run is None:
            return
        x = float(line.value())
        self._place(x)
        if x < 0.0 and self._span > 0:
            share = min(max(1.0 + x / self._span, 0.0), 1.0)
            self.view.set_phase("scan")
            self.view.set_sweep(None, round(share * self._beams))
        else:
            t_end = float(self._run.times[-1])
            self.view.set_phase("execute")
            self.view.set_time(min(max(x, 0.0), t_end))

    def _on_selection(self, index: object) -> None:
        for track in self.tracks.values():
            track.set_selected(index if isinstance(index, int) else None)

    def sizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt's name
        """600 pixels wide; as high as two plots at their minimum and the time axis."""
        return QtCore.QSize(600, 2 * PLOT_MIN_HEIGHT + AXIS_HEIGHT + 30)
