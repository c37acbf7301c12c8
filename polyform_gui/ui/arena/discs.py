"""Discs sized in arena units, painted from pre-rendered sprites.

A pyqtgraph scatter in data units (``pxMode=False``) strokes and fills every disc as a
path on every frame (a tenth of a 50-robot frame for the robots alone); in pixel units
(``pxMode=True``) it stamps pre-rendered sprites in one call. `UnitDiscs` is the latter,
with its pixel size kept equal to a size in arena units as the view zooms, so what is
drawn is the same. Painted for an export (no widget: an SVG, a PDF, a picture at another
resolution), it draws each disc as a vector, as a data-unit scatter does.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pyqtgraph as pg

MIN_ROBOT_PX = 9.0  # a robot's (and a goal's) smallest disc on screen, however far out


class PassiveScatter(pg.ScatterPlotItem):
    """A scatter that leaves every click to the view box behind it.

    pyqtgraph's scatter takes a click on any of its points for itself; in the arena the
    markers over a robot (its belief ring, a wait, a tangent point) then swallowed the
    click that should select the robot (Execute: "No robot selected")."""

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 - pyqtgraph's name
        """Leave the click to the view box behind (the arena's editors and panning)."""
        ev.ignore()


class CachedBoundsScatter(PassiveScatter):
    """A passive scatter whose bounding rectangle is worked out once per change of data
    or view, not at each of the dozens of times Qt asks for it in a frame (pyqtgraph's
    maps two pixel vectors every time: a tenth of a 100-robot frame)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self._bounds_cache: Any = None
        super().__init__(*args, **kwargs)

    def _forget_bounds(self) -> None:
        self._bounds_cache = None

    def boundingRect(self) -> Any:  # noqa: N802 - Qt's name
        """The scatter's bounding rectangle, worked out once per change of data or view."""
        if self._bounds_cache is None:
            self._bounds_cache = super().boundingRect()
        return self._bounds_cache

    def prepareGeometryChange(self) -> None:  # noqa: N802 - Qt's name
        """Forget the cached bounds, then announce the change of geometry."""
        self._bounds_cache = None
        super().prepareGeometryChange()

    def setData(self, *args: Any, **kwargs: Any) -> None:  # noqa: N802 - pyqtgraph's name
        """Set the points as pyqtgraph does, forgetting the cached bounds."""
        self._bounds_cache = None
        super().setData(*args, **kwargs)

    def viewTransformChanged(self) -> None:  # noqa: N802 - pyqtgraph's name
        """Forget the cached bounds on a zoom or pan (their padding is in pixels)."""
        self._bounds_cache = None
        super().viewTransformChanged()

    def _updateMaxSpotSizes(self, **kwargs: Any) -> None:  # noqa: N802 - pyqtgraph's name
        self._bounds_cache = None  # the padding follows the largest marker
        super()._updateMaxSpotSizes(**kwargs)

    def clear(self) -> None:
        """Remove every point, forgetting the cached bounds."""
        self._bounds_cache = None
        super().clear()


class UnitDiscs(CachedBoundsScatter):
    """A scatter whose symbols are ``size_units`` across in arena units, at any zoom,
    and never fewer than ``min_px`` pixels (a robot at 100 followers stays a disc)."""

    def __init__(self, min_px: float = 0.0, **kwargs: Any) -> None:
        super().__init__(pxMode=True, **kwargs)
        self._units = 10.0
        self.min_px = float(min_px)

    def px_per_unit(self) -> float:
        """Screen pixels per arena unit at the view's zoom now (1.0 before it is in a view)."""
        vb = self.getViewBox()
        if vb is None:
            return 1.0
        sx, _ = vb.viewPixelSize()
        return 1.0 / sx if sx and math.isfinite(sx) and sx > 0 else 1.0

    def set_units_size(self, size_units: float) -> float:
        """Set the symbols' size in arena units; returns it in pixels now."""
        self._units = float(size_units)
        return self.size_px()

    def size_px(self) -> float:
        """The symbols' size in pixels now: ``size_units`` at this zoom, at least ``min_px``."""
        return max(self._units * self.px_per_unit(), self.min_px)

    def size_units(self) -> float:
        """The drawn size in arena units (larger than asked when held at ``min_px``)."""
        return self.size_px() / self.px_per_unit()

    def move(self, x: Any, y: Any) -> None:
        """New centres for the same discs (same count, sizes and styles): the styles'
        sprites are kept, where `setData` would look every one of them up again."""
        if len(x) != len(self.data):
            raise ValueError(f"move: {len(x)} points for {len(self.data)} discs")
        self.data["x"] = x
        self.data["y"] = y
        self._bounds_cache = None
        self.prepareGeometryChange()
        self.informViewBoundsChanged()
        self.bounds = [None, None]
        self.invalidate()
        self.sigPlotChanged.emit(self)

    def viewTransformChanged(self) -> None:  # noqa: N802 - pyqtgraph's name
        """Resize the symbols to the new zoom, so that they stay ``size_units`` across."""
        self._bounds_cache = None
        if len(self.data):
            self.setSize(self.size_px())
        super().viewTransformChanged()

    def paint(self, p: Any, option: Any, widget: Any = None) -> None:
        """Stamp the discs from pyqtgraph's sprite atlas on screen, else paint as pyqtgraph
        does; painted without a widget (rendered to an image), antialiased as in an export."""
        if widget is None and self._exportOpts is False:
            self._exportOpts = {"antialias": True, "resolutionScale": 1.0}
            try:
                super().paint(p, option, widget)
            finally:
                self._exportOpts = False
            return
        if not self._stamp(p, widget):
            super().paint(p, option, widget)

    def _stamp(self, p: Any, widget: Any) -> bool:
        """Stamp every disc from pyqtgraph's sprite atlas, as its own paint does for the
        screen, without first working out which discs are in view (that took more time
        than the stamping; the painter clips what is not). False when this cannot be done
        here (an export, a change of pixel ratio, a pyqtgraph without the atlas): then
        pyqtgraph paints."""
        atlas = getattr(self, "fragmentAtlas", None)
        frags = getattr(self, "_pixmapFragments", None)
        if (
            self._exportOpts is not False
            or not self.opts.get("useCache", False)
            or atlas is None
            or frags is None
            or widget is None
            or widget.devicePixelRatioF() != atlas.devicePixelRatio()
        ):
            return False
        n = len(self.data)
        if n == 0:
            return True
        t = p.transform()
        x, y = self.data["x"], self.data["y"]
        sr = np.ascontiguousarray(self.data["sourceRect"])  # a field of the records
        dpr = atlas.devicePixelRatio()
        p.resetTransform()
        frags.resize(n)
        out = frags.ndarray()
        out[:, 0] = t.m11() * x + t.m21() * y + t.dx()
        out[:, 1] = t.m12() * x + t.m22() * y + t.dy()
        out[:, 2:6] = np.frombuffer(sr, dtype=int).reshape((-1, 4))
        out[:, 6:10] = (1.0 / dpr, 1.0 / dpr, 0.0, 1.0)
        np.clip(out[:, 0:2], -(2.0**30), 2.0**30, out=out[:, 0:2])
        p.drawPixmapFragments(*frags.drawargs(), atlas.pixmap)
        return True
