"""What every arena layer shares: a few pyqtgraph items shown and hidden together."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any


class Layer:
    """A layer owns a handful of graphics items; ``items()`` lists them (override it when
    the set changes, as labels do)."""

    _visible: bool = True
    _items: list[Any]

    def items(self) -> Iterable[Any]:
        """The layer's graphics items."""
        return self._items

    def setVisible(self, visible: bool) -> None:  # noqa: N802 - Qt's spelling, like the items
        """Show or hide all of the layer's items."""
        self._visible = bool(visible)
        for item in self.items():
            item.setVisible(self._visible)

    def isVisible(self) -> bool:  # noqa: N802
        """Whether the layer is shown."""
        return self._visible
