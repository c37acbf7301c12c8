"""Many short labels (robot, goal and error labels) painted by one item, placed so that
none covers another.

A pyqtgraph `TextItem` per robot is a text document per robot, positioned and laid out
on every frame: with 50 robots that was a tenth of the frame. This item keeps one
`QStaticText` per distinct string (laid out once) and draws them all in one paint.

Placement is in pixels, at paint time, for the zoom on screen:

* ``"centre"``: each label centred on its point (a robot's name inside its disc);
* ``"auto"``: centred while the widest label fits the disc; else beside it, and then
  only the labels in ``priority`` and `always` (robots at 50-100 followers are a few
  pixels across: their names would bury the goals' numbers; zoom in and they return);
* ``"beside"``: each label beside its point, just outside a disc of ``radius`` (arena
  units, or `min_radius_px` if that is larger), at the first of eight places around it
  that covers neither a label already placed nor one of the discs to avoid
  (`set_avoid`); with an outward centre (`set_outward`) the places facing away from it
  come first (the goals' numbers sit outside the polygon, clear of the lines that come
  in to its vertices).

With `declutter` on, a label that cannot be placed clear of the others is left out, so
crowded scenes show a readable subset instead of a smear; the labels in ``priority``
(the selected and the hovered robot) are always drawn, first. `placed()` lists what the
last paint drew.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pyqtgraph as pg
import pyqtgraph.functions as fn
from PySide6 import QtCore, QtGui, QtWidgets

GAP_PX = 2.0  # between a disc's edge and a label beside it
# The eight places beside a point, anticlockwise from north-east.
_DIRECTIONS = np.array(
    [(math.cos(a), math.sin(a)) for a in np.radians([45, 135, 225, 315, 0, 90, 180, 270])]
)


def rects_overlap(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(len(a), len(b)) whether rectangles (x0, y0, x1, y1) of ``a`` and ``b`` overlap."""
    a = np.asarray(a, dtype=float).reshape(-1, 4)
    b = np.asarray(b, dtype=float).reshape(-1, 4)
    return (
        (a[:, None, 0] < b[None, :, 2])
        & (b[None, :, 0] < a[:, None, 2])
        & (a[:, None, 1] < b[None, :, 3])
        & (b[None, :, 1] < a[:, None, 3])
    )


def rects_cover_discs(rects: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """(len(rects), len(centres)) whether each rectangle covers part of each disc."""
    r = np.asarray(rects, dtype=float).reshape(-1, 4)
    c = np.asarray(centres, dtype=float).reshape(-1, 2)
    rad = np.broadcast_to(np.asarray(radii, dtype=float), (len(c),))
    nx = np.clip(c[None, :, 0], r[:, None, 0], r[:, None, 2])
    ny = np.clip(c[None, :, 1], r[:, None, 1], r[:, None, 3])
    return np.hypot(nx - c[None, :, 0], ny - c[None, :, 1]) < rad[None, :]


def place_labels(
    points: np.ndarray,
    sizes: np.ndarray,
    *,
    beside: float | None = None,
    avoid: tuple[np.ndarray, np.ndarray] | None = None,
    outward: np.ndarray | None = None,
    inward: bool = False,
    places: int = 8,
    priority: Sequence[int] = (),
    declutter: bool = True,
) -> dict[int, tuple[float, float, float, float]]:
    """Where each label goes, in the points' (pixel) coordinates, y down: ``{i: (x0, y0,
    x1, y1)}`` for the labels drawn.

    ``sizes[i]`` is label i's (width, height). ``beside=None`` centres labels on their
    points; a number places them outside a disc of that radius around the point (the
    eight places of `_DIRECTIONS`, those facing away from ``outward`` first, or towards
    it with ``inward``; only the first ``places`` of them are tried). ``avoid``
    is (centres, radii) of discs no label may cover (a label's own point is exempt).
    Labels in ``priority`` come first and are drawn even where they cannot be clear.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    wh = np.asarray(sizes, dtype=float).reshape(-1, 2)
    n = len(pts)
    if n == 0:
        return {}
    half = wh / 2.0
    if beside is None:
        cand = np.concatenate([pts - half, pts + half], axis=1)[:, None, :]  # (n, 1, 4)
    else:
        dirs = np.repeat(_DIRECTIONS[None], n, axis=0)  # (n, 8, 2), y up
        if outward is not None:
            away = pts - np.asarray(outward, dtype=float).reshape(1, 2)
            away[:, 1] *= -1.0  # pixels run down; the directions are drawn y up
            if inward:
                away = -away
            norm = np.hypot(away[:, 0], away[:, 1])
            away = np.where(norm[:, None] > 0, away / np.maximum(norm, 1e-12)[:, None], 0.0)
            order = np.argsort(-(dirs @ away[:, :, None])[:, :, 0], axis=1, kind="stable")
            dirs = np.take_along_axis(dirs, order[:, :, None], axis=1)
        dirs = dirs[:, : max(1, min(int(places), len(_DIRECTIONS)))]
        # The label's corner (or edge, along an axis) nearest to the point sits on the
        # circle of radius ``reach`` in the direction, the label beyond it: so it clears
        # the disc whatever its width.
        reach = beside + GAP_PX
        dx, dy = dirs[:, :, 0], -dirs[:, :, 1]  # in pixels, y down
        w, h = wh[:, None, 0], wh[:, None, 1]
        ex = pts[:, None, 0] + dx * reach
        ey = pts[:, None, 1] + dy * reach
        x0 = np.where(dx > 1e-9, ex, np.where(dx < -1e-9, ex - w, ex - w / 2.0))
        y0 = np.where(dy > 1e-9, ey, np.where(dy < -1e-9, ey - h, ey - h / 2.0))
        cand = np.stack([x0, y0, x0 + w, y0 + h], axis=2)
    c = cand.shape[1]
    blocked = np.zeros((n, c), dtype=bool)
    if avoid is not None and len(avoid[0]):
        centres, radii = avoid
        centres = np.asarray(centres, dtype=float).reshape(-1, 2)
        cover = rects_cover_discs(cand.reshape(-1, 4), centres, radii).reshape(n, c, -1)
        # a label may touch the disc it names (the robot's own, the goal's own ring)
        own = (
            np.hypot(pts[:, None, 0] - centres[None, :, 0], pts[:, None, 1] - centres[None, :, 1])
            < 0.5
        )
        cover &= ~own[:, None, :]
        blocked = cover.any(axis=2)
    prio = [int(i) for i in priority if 0 <= int(i) < n]
    order_all = prio + [i for i in range(n) if i not in set(prio)]
    kept = np.empty((0, 4))
    placed: dict[int, tuple[float, float, float, float]] = {}
    for i in order_all:
        chosen = None
        for j in range(c):
            rect = cand[i, j]
            if not declutter:
                chosen = rect
                break
            if blocked[i, j]:
                continue
            if len(kept) and rects_overlap(rect[None], kept).any():
                continue
            chosen = rect
            break
        if chosen is None and i in prio:
            chosen = cand[i, 0]
        if chosen is not None:
            placed[i] = (float(chosen[0]), float(chosen[1]), float(chosen[2]), float(chosen[3]))
            kept = np.vstack([kept, chosen[None]])
    return placed


class LabelsItem(pg.GraphicsObject):
    """Labels ``texts[i]`` at the points ``xy[i]`` (arena units), placed as the module
    says; ``colours`` may give each label its own colour, ``box`` a background."""

    def __init__(
        self,
        font: QtGui.QFont,
        colour: Any = "#ffffff",
        *,
        placement: str = "centre",
        box: Any = None,
        declutter: bool = False,
    ) -> None:
        super().__init__()
        if placement not in ("centre", "beside", "auto"):
            raise ValueError(f"placement must be 'centre', 'beside' or 'auto', not {placement!r}")
        self._font = QtGui.QFont(font)
        self._pen = QtGui.QPen(QtGui.QColor(colour))
        self._box = None if box is None else QtGui.QBrush(QtGui.QColor(box))
        self.placement = placement
        self.declutter = bool(declutter)
        self._xy = np.empty((0, 2))
        self._texts: list[str] = []
        self._colours: list[QtGui.QPen] | None = None
        self._static: dict[str, QtGui.QStaticText] = {}
        self._rect = QtCore.QRectF()
        self._radius = 0.0  # arena units
        self.min_radius_px = 0.0
        self._avoid: tuple[np.ndarray, np.ndarray] = (np.empty((0, 2)), np.empty(0))
        self._avoid_min_px = 0.0
        self._outward: np.ndarray | None = None
        self._inward = False
        self.places = 8  # "beside": how many of the places around a point to try
        self._priority: tuple[int, ...] = ()
        self._placed: list[tuple[int, str, QtCore.QRectF]] = []
        self._sizes: np.ndarray | None = None
        self._pixel: tuple[float, float] | None = None  # arena units per pixel, x and y
        # "auto" beside its disc: dark on a light box (inside: the colour given)
        self.beside_pen = QtGui.QPen(QtGui.QColor("#1b1b1f"))
        self.beside_box = QtGui.QBrush(QtGui.QColor(255, 255, 255, 210))
        self.mode = "centre" if placement == "auto" else placement  # as last laid out
        self.always: tuple[int, ...] = ()  # "auto" beside: drawn with the priority ones

    # -- data -----------------------------------------------------------------------------

    def set_colour(self, colour: Any) -> None:
        """The colour of every label without one of its own (``colours`` not given)."""
        colour = QtGui.QColor(colour)
        if colour != self._pen.color():
            self._pen = QtGui.QPen(colour)
            self.update()

    def set_labels(
        self, xy: np.ndarray, texts: Sequence[str], colours: Sequence[Any] | None = None
    ) -> None:
        """Labels ``texts[i]`` at ``xy[i]`` ((k, 2) arena units), each in ``colours[i]`` if
        given, else the item's colour; the same labels again change nothing."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        texts = list(texts)
        pens = None if colours is None else [QtGui.QPen(QtGui.QColor(c)) for c in colours]
        same_pens = (pens is None and self._colours is None) or (
            pens is not None
            and self._colours is not None
            and [p.color() for p in pens] == [p.color() for p in self._colours]
        )
        if (
            len(xy) == len(self._xy)
            and texts == self._texts
            and same_pens
            and np.array_equal(xy, self._xy)
        ):
            return
        self.prepareGeometryChange()
        if texts != self._texts:
            self._sizes = None
        self._xy, self._texts, self._colours = xy.copy(), texts, pens
        if len(xy):
            lo, hi = xy.min(axis=0), xy.max(axis=0)
            self._rect = QtCore.QRectF(lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        else:
            self._rect = QtCore.QRectF()
        self.update()

    def set_radius(self, radius: float) -> None:
        """The disc (arena units) a ``"beside"`` label keeps outside of."""
        if float(radius) != self._radius:
            self.prepareGeometryChange()
            self._radius = float(radius)
            self.update()

    def set_avoid(self, centres: np.ndarray, radius: float, min_px: float = 0.0) -> None:
        """Discs (arena units; at least ``min_px`` on screen) that no label may cover."""
        c = np.asarray(centres, dtype=float).reshape(-1, 2)
        c = c[np.isfinite(c).all(axis=1)]
        self._avoid = (c, np.full(len(c), float(radius)))
        self._avoid_min_px = float(min_px)
        self.update()

    def set_outward(self, centre: Sequence[float] | None, *, inward: bool = False) -> None:
        """Put ``"beside"`` labels on the side of their point away from ``centre`` (or
        facing it, ``inward``)."""
        new = None if centre is None else np.asarray(centre, dtype=float).reshape(2)
        same = (new is None and self._outward is None) or (
            new is not None and self._outward is not None and np.array_equal(new, self._outward)
        )
        if not same or inward != self._inward:
            self._outward, self._inward = new, bool(inward)
            self.update()

    def set_priority(self, indices: Sequence[int]) -> None:
        """Labels drawn first and always (the selected robot, the one under the mouse)."""
        prio = tuple(int(i) for i in indices)
        if prio != self._priority:
            self._priority = prio
            self.update()

    def labels(self) -> list[tuple[str, float, float]]:
        """(text, x, y) of every label given (drawn or not)."""
        return [(t, float(x), float(y)) for t, (x, y) in zip(self._texts, self._xy)]

    def placed(self) -> list[tuple[int, str, QtCore.QRectF]]:
        """(index, text, rectangle in the painter's pixels) of each label the last paint
        drew (a cached item paints into its pixmap: see `placed_in`)."""
        return list(self._placed)

    def placed_in(self, view: QtWidgets.QGraphicsView) -> list[tuple[int, str, QtCore.QRectF]]:
        """(index, text, rectangle in ``view``'s viewport pixels) of each label drawn as
        ``view`` shows the item now."""
        transform = self.deviceTransform(view.viewportTransform())
        where = self.layout(transform)
        return [
            (i, self._texts[i], QtCore.QRectF(x0, y0, x1 - x0, y1 - y0))
            for i, (x0, y0, x1, y1) in where.items()
        ]

    # -- layout ---------------------------------------------------------------------------

    def _text(self, text: str) -> QtGui.QStaticText:
        st = self._static.get(text)
        if st is None:
            st = QtGui.QStaticText(text)
            st.setTextFormat(QtCore.Qt.TextFormat.PlainText)
            st.prepare(QtGui.QTransform(), self._font)
            self._static[text] = st
        return st

    def sizes(self) -> np.ndarray:
        """(n, 2) width and height in pixels of each label (with its box's margin); made
        again only when the texts change, not at each frame."""
        if self._sizes is not None and len(self._sizes) == len(self._texts):
            return self._sizes
        margin = 4.0 if self._box is not None else 0.0
        out = np.empty((len(self._texts), 2))
        for k, text in enumerate(self._texts):
            size = self._text(text).size()
            out[k] = (size.width() + margin, size.height() + margin / 2)
        self._sizes = out
        return out

    def layout(self, transform: QtGui.QTransform) -> dict[int, tuple[float, float, float, float]]:
        """Where each drawn label goes under ``transform`` (arena units to pixels)."""
        if not self._texts:
            return {}
        pts = fn.transformCoordinates(transform, self._xy.T).T
        scale = math.hypot(transform.m11(), transform.m12())  # pixels per arena unit
        radius_px = max(self._radius * scale, self.min_radius_px)
        sizes = self.sizes()
        mode = self.placement
        if mode == "auto":
            mode = "centre" if sizes[:, 0].max() <= 2.0 * radius_px else "beside"
        self.mode = mode
        beside = radius_px if mode == "beside" else None
        keep = None
        if self.placement == "auto" and mode == "beside":
            keep = [i for i in (*self._priority, *self.always) if 0 <= i < len(self._texts)]
        avoid = None
        if len(self._avoid[0]):
            centres = fn.transformCoordinates(transform, self._avoid[0].T).T
            radii = np.maximum(self._avoid[1] * scale, self._avoid_min_px)
            avoid = (centres, radii)
        outward = None
        if self._outward is not None:
            outward = fn.transformCoordinates(transform, self._outward.reshape(2, 1)).T[0]
        if keep is not None:  # only these, in their own order
            keep = list(dict.fromkeys(keep))
            sub = place_labels(
                pts[keep],
                sizes[keep],
                beside=beside,
                avoid=avoid,
                outward=outward,
                inward=self._inward,
                places=self.places,
                priority=range(len(keep)),
                declutter=self.declutter,
            )
            return {keep[k]: rect for k, rect in sub.items()}
        return place_labels(
            pts,
            sizes,
            beside=beside,
            avoid=avoid,
            outward=outward,
            inward=self._inward,
            places=self.places,
            priority=self._priority,
            declutter=self.declutter,
        )

    # -- Qt -------------------------------------------------------------------------------

    def boundingRect(self) -> QtCore.QRectF:  # noqa: N802 - Qt's name
        """The points' rectangle and the reach of a label around them: half the widest
        label centred, or the disc and the whole widest label beside. Kept tight: it is
        the area Qt repaints when a label moves."""
        if not self._texts:
            return QtCore.QRectF()
        if self._pixel is None:  # once per change of view, not at each of Qt's calls
            self._pixel = (
                self.pixelLength(QtCore.QPointF(1.0, 0.0)) or 0.0,
                self.pixelLength(QtCore.QPointF(0.0, 1.0)) or 0.0,
            )
        px, py = self._pixel
        w, h = self.sizes().max(axis=0) + 2.0
        if self.placement == "centre":
            rx, ry = 0.5 * w * px, 0.5 * h * py
        else:  # beside (or "auto", which may be): the disc, the gap, then the label
            disc_x = max(self._radius, self.min_radius_px * px)
            disc_y = max(self._radius, self.min_radius_px * py)
            rx = disc_x + (GAP_PX + w) * px
            ry = disc_y + (GAP_PX + h) * py
        return self._rect.adjusted(-rx, -ry, rx, ry)

    def viewTransformChanged(self) -> None:  # noqa: N802 - pyqtgraph's name
        """Place the labels again on a zoom or pan: their sizes and gaps are in pixels."""
        self._pixel = None
        self.prepareGeometryChange()  # the padding is in pixels
        super().viewTransformChanged()

    def paint(self, painter: QtGui.QPainter, option: Any, widget: Any = None) -> None:
        """Lay the labels out for the zoom on screen (`layout`) and draw each placed one,
        on its box if it has one; `placed` then lists them."""
        self._placed = []
        if not self._texts:
            return
        where = self.layout(painter.transform())
        painter.resetTransform()
        painter.setFont(self._font)
        auto_beside = self.placement == "auto" and self.mode == "beside"
        box = self.beside_box if auto_beside else self._box
        margin = 2.0 if self._box is not None else 0.0
        for i, (x0, y0, x1, y1) in where.items():
            text = self._texts[i]
            if box is not None:
                painter.setPen(QtCore.Qt.PenStyle.NoPen)
                painter.setBrush(box)
                painter.drawRoundedRect(QtCore.QRectF(x0, y0, x1 - x0, y1 - y0), 2.0, 2.0)
            if auto_beside:
                painter.setPen(self.beside_pen)
            else:
                painter.setPen(self._colours[i] if self._colours is not None else self._pen)
            painter.drawStaticText(QtCore.QPointF(x0 + margin, y0 + margin / 2), self._text(text))
            self._placed.append((i, text, QtCore.QRectF(x0, y0, x1 - x0, y1 - y0)))
