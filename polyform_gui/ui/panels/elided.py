"""A one-line label that elides what does not fit, so its width never grows with the text.

A permutation of 100 followers is about 400 characters: in a plain `QLabel` it made the
dock, and then the window, as wide as the text. This label asks for a few characters of
width at most, shows as much as fits with "…", and keeps the whole text in its tooltip.
"""

from __future__ import annotations

from PySide6 import QtCore, QtGui, QtWidgets

MIN_CHARS = 12  # the minimum width, in average characters


class ElidedLabel(QtWidgets.QLabel):
    """A plain-text label drawn on one line, elided at the right when too long."""

    def __init__(self, text: str = "", parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self._full = ""
        self._tip = ""
        self.setTextFormat(QtCore.Qt.TextFormat.PlainText)
        self.setSizePolicy(
            QtWidgets.QSizePolicy.Policy.Ignored, QtWidgets.QSizePolicy.Policy.Preferred
        )
        self.set_full_text(text)

    def set_full_text(self, text: str, tip: str = "") -> None:
        """Show ``text`` (elided to the width); the tooltip is ``tip`` or the whole text."""
        self._full = text
        self._tip = tip
        self.setToolTip(tip or text)
        self._elide()

    def full_text(self) -> str:
        """The whole text, as `set_full_text` was given it."""
        return self._full

    def is_elided(self) -> bool:
        """Whether the text shown is cut short."""
        return self.text() != self._full

    def _elide(self) -> None:
        fm = self.fontMetrics()
        width = max(self.contentsRect().width(), 0)
        shown = fm.elidedText(self._full, QtCore.Qt.TextElideMode.ElideRight, width)
        if shown != super().text():
            super().setText(shown)

    def resizeEvent(self, ev: QtGui.QResizeEvent) -> None:  # noqa: N802 - Qt's name
        """Elide the text again for the new width."""
        super().resizeEvent(ev)
        self._elide()

    def minimumSizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt's name
        """`MIN_CHARS` average characters wide, one line high."""
        fm = self.fontMetrics()
        return QtCore.QSize(fm.averageCharWidth() * MIN_CHARS, fm.height())

    def sizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt's name
        """As wide as the whole text, at most 60 average characters; one line high."""
        fm = self.fontMetrics()
        width = min(fm.horizontalAdvance(self._full), fm.averageCharWidth() * 60)
        return QtCore.QSize(max(width, self.minimumSizeHint().width()), fm.height())
