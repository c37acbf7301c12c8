"""Lines in their robots' colours, many robots to one graphics item."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import pyqtgraph as pg
import pyqtgraph.functions as fn
from PySide6 import QtCore, QtGui

from .palette import robot_colour

HISTORY_CHUNK = 4  # samples stroked live before they join the cached history


def _polygon(points: np.ndarray) -> QtGui.QPolygonF:
    """A (k, 2) array as a polygon, filled through its buffer."""
    poly = fn.create_qpolygonf(len(points))
    fn.ndarray_from_qpolygonf(poly)[:] = points
    return poly


class ColouredPolylines(pg.GraphicsObject):
    """One polyline per robot, each with its own pen, painted by one item.

    A curve item has one pen, so trails in their robots' colours would otherwise take one
    item per robot; this keeps the layer at one item and builds each path only when the
    data change (not on every repaint).
    """

    def __init__(
        self,
        width: float = 2.0,
        alpha: int = 220,
        style: QtCore.Qt.PenStyle = QtCore.Qt.PenStyle.SolidLine,
    ) -> None:
        super().__init__()
        self._width = width
        self._alpha = alpha
        self._style = style
        self._paths: list[QtGui.QPainterPath] = []
        self._pens: dict[int, QtGui.QPen] = {}
        self._owners: list[int] = []
        self._lines: list[np.ndarray] = []
        self._rect = QtCore.QRectF()
        self._growing: np.ndarray | None = None  # set_growing's samples
        self._kept = 0
        self._cut = 0  # samples in the history (the pixmap, with the pending pieces)
        self._paths_cut = 0  # samples in self._paths
        self._lo = self._hi = np.zeros(2)
        self._live = np.empty((0, 0, 2))
        self._history_key: tuple[float, ...] | None = None
        self._history_pixmap: QtGui.QPixmap | None = None
        self._pending: list[np.ndarray] = []  # history pieces not yet on the pixmap
        self._tails = np.empty((0, 4))  # per robot: last kept sample -> the tail point

    def pen(self, robot: int) -> QtGui.QPen:
        """The pen robot ``robot``'s line is drawn with (its colour, this item's style)."""
        if robot not in self._pens:
            pen = QtGui.QPen(robot_colour(robot, self._alpha), self._width)
            pen.setCosmetic(True)
            pen.setStyle(self._style)
            self._pens[robot] = pen
        return self._pens[robot]

    def set_lines(self, lines: Sequence[np.ndarray], owners: Iterable[int]) -> None:
        """One (k, 2) polyline per robot in ``owners``, in that robot's colour; NaN rows
        break a line."""
        self.prepareGeometryChange()
        self._growing = None
        self._lines = [np.asarray(line, dtype=float).reshape(-1, 2) for line in lines]
        self._owners = [int(i) for i in owners]
        self._paths = []
        for line in self._lines:
            good = np.isfinite(line).all(axis=1)
            if good.sum() < 2:
                self._paths.append(QtGui.QPainterPath())
                continue
            self._paths.append(fn.arrayToQPath(line[:, 0], line[:, 1], connect="finite"))
        finite = np.concatenate(self._lines) if self._lines else np.empty((0, 2))
        finite = finite[np.isfinite(finite).all(axis=1)]
        if len(finite):
            lo, hi = finite.min(axis=0), finite.max(axis=0)
            self._rect = QtCore.QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        else:
            self._rect = QtCore.QRectF()
        self.update()

    def set_growing(
        self, samples: np.ndarray, kept: int, tail: np.ndarray, restart: bool = False
    ) -> None:
        """Lines that grow as a playback goes on: robot r's is its first ``kept`` rows of
        ``samples`` (robots, samples, 2), then ``tail[r]``.

        The history (up to a checkpoint) is one path per robot, painted into a pixmap
        that is blitted while the view does not move; only the last few samples and the
        tail are stroked each frame. Moving forward extends the history every
        `HISTORY_CHUNK` samples; going back, or ``restart``, builds it anew.
        """
        n = len(samples)
        kept = max(int(kept), 1)
        tail = np.asarray(tail, dtype=float)
        if restart or kept < self._cut or len(self._owners) != n or self._growing is None:
            self._growing = samples
            self._cut = kept
            self._paths_cut = 0  # the paths are made when first painted
            self._history_key = None
            self._pending = []
            first = samples[:, :kept].reshape(-1, 2)
            self._lo, self._hi = first.min(axis=0), first.max(axis=0)
        elif kept - self._cut >= HISTORY_CHUNK:
            chunk = samples[:, self._cut - 1 : kept]
            self._pending.append(chunk)  # painted onto the history pixmap as it is
            flat = chunk.reshape(-1, 2)
            self._lo = np.minimum(self._lo, flat.min(axis=0))
            self._hi = np.maximum(self._hi, flat.max(axis=0))
            self._cut = kept
        before = self._live
        self._kept = kept
        self._owners = list(range(n))
        self._tails = np.concatenate([samples[:, kept - 1], tail], axis=1)
        # The live part: from the checkpoint's sample to the tail.
        self._live = np.concatenate([samples[:, self._cut - 1 : kept], tail[:, None]], axis=1)
        self._lines = []
        lo = np.minimum(self._lo, self._live.reshape(-1, 2).min(axis=0))
        hi = np.maximum(self._hi, self._live.reshape(-1, 2).max(axis=0))
        rect = QtCore.QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        if rect != self._rect or before.shape != self._live.shape or self._pending:
            self.prepareGeometryChange()
            self._rect = rect
            self.update()
            return
        # A playback frame: only the live parts moved. Repaint where they were and are
        # (per robot, a few pixels), not the whole extent of every trail.
        moved = np.concatenate([before, self._live], axis=1)
        changed = (before != self._live).any(axis=(1, 2))
        pad = 4.0 * (self.pixelLength(QtCore.QPointF(1.0, 0.0)) or 0.0)
        for part in moved[changed]:
            p_lo, p_hi = part.min(axis=0) - pad, part.max(axis=0) + pad
            self.update(QtCore.QRectF(p_lo[0], p_lo[1], p_hi[0] - p_lo[0], p_hi[1] - p_lo[1]))

    def _history_paths(self) -> list[QtGui.QPainterPath]:
        """One path per robot of its samples up to the checkpoint (standing still adds
        no point), made when a full repaint or an export needs them."""
        if self._growing is not None and self._paths_cut != self._cut:
            self._paths = []
            for line in self._growing[:, : self._cut]:
                moved = np.ones(len(line), dtype=bool)
                moved[1:] = (line[1:] != line[:-1]).any(axis=1)
                line = line[moved]
                path = QtGui.QPainterPath()
                if len(line) > 1:  # a robot that never moved has no line (and a lone
                    # move-to is a closepath without a current point in a PDF)
                    path.moveTo(float(line[0, 0]), float(line[0, 1]))
                    path.addPath(fn.arrayToQPath(line[:, 0], line[:, 1], connect="all"))
                self._paths.append(path)
            self._paths_cut = self._cut
        return self._paths

    def _history(self, painter: QtGui.QPainter, widget: Any) -> QtGui.QPixmap:
        """The history paths as the view shows them now, painted once per view change."""
        t = painter.transform()
        dpr = float(widget.devicePixelRatioF())
        size = widget.size()
        key = (
            t.m11(), t.m12(), t.m21(), t.m22(), t.dx(), t.dy(),
            size.width(), size.height(), dpr, len(self._pens),
        )  # fmt: skip
        if key == self._history_key and self._history_pixmap is not None:
            if self._pending:  # the view is as it was: add the new pieces only
                p = QtGui.QPainter(self._history_pixmap)
                p.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, True)
                p.setTransform(t)
                for chunk in self._pending:
                    for line, robot in zip(chunk, self._owners):
                        if (line[1:] != line[:-1]).any():
                            p.setPen(self.pen(robot))
                            p.drawPolyline(_polygon(line))
                p.end()
                self._pending = []
        else:
            pix = QtGui.QPixmap(
                max(1, round(size.width() * dpr)), max(1, round(size.height() * dpr))
            )
            pix.setDevicePixelRatio(dpr)
            pix.fill(QtCore.Qt.GlobalColor.transparent)
            p = QtGui.QPainter(pix)
            p.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, True)
            p.setTransform(t)
            for path, robot in zip(self._history_paths(), self._owners):
                if not path.isEmpty():
                    p.setPen(self.pen(robot))
                    p.drawPath(path)
            p.end()
            self._history_pixmap, self._history_key = pix, key
            self._pending = []
        return self._history_pixmap

    def getData(self) -> tuple[np.ndarray, np.ndarray]:  # noqa: N802 - like a curve's
        """Every robot's points, robot after robot, a NaN row between them."""
        if self._growing is not None:
            g, k = self._growing, self._kept
            lines = [np.vstack([g[r, :k], self._tails[r, 2:]]) for r in range(len(g))]
            rows = np.concatenate([np.vstack([ln, np.full((1, 2), np.nan)]) for ln in lines])
            return rows[:, 0], rows[:, 1]
        if not self._lines:
            return np.empty(0), np.empty(0)
        rows = np.concatenate([np.vstack([line, np.full((1, 2), np.nan)]) for line in self._lines])
        return rows[:, 0], rows[:, 1]

    def boundingRect(self) -> QtCore.QRectF:  # noqa: N802 - Qt's name
        """The extent of every polyline, in arena units."""
        return self._rect

    def paint(self, painter: QtGui.QPainter, option: object, widget: Any = None) -> None:
        """Stroke each robot's polyline with its pen. Growing trails blit their history from a
        cached pixmap (vector paths in an export) and stroke only the live part."""
        painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, True)
        if self._growing is None:
            for path, robot in zip(self._paths, self._owners):
                if not path.isEmpty():
                    painter.setPen(self.pen(robot))
                    painter.drawPath(path)
            return
        if widget is not None and getattr(self, "_exportOpts", False) is False:
            history = self._history(painter, widget)
            painter.save()
            painter.resetTransform()
            painter.drawPixmap(0, 0, history)
            painter.restore()
        else:  # an export: vectors
            for path, robot in zip(self._history_paths(), self._owners):
                if not path.isEmpty():
                    painter.setPen(self.pen(robot))
                    painter.drawPath(path)
        for live, robot in zip(self._live, self._owners):
            if (live[1:] != live[:-1]).any():  # a robot standing still draws nothing
                painter.setPen(self.pen(robot))
                painter.drawPolyline(_polygon(live))
