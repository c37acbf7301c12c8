"""The wheel over a form scrolls it; it changes a field only once that field has focus.

Otherwise turning the wheel over a dock edits whatever spin box lies under the pointer
(twelve notches took the robot radius from 10 to 16, and cleared the run). Used by every
dock with editable fields (the Scenario form, the robot inspector).
"""

from __future__ import annotations

from collections.abc import Iterable

from PySide6 import QtCore, QtWidgets


class WheelGuard(QtCore.QObject):
    """Sends wheel events over an unfocused field to ``scroll``'s scroll bar instead."""

    def __init__(
        self, scroll: QtWidgets.QAbstractScrollArea, fields: Iterable[QtWidgets.QWidget]
    ) -> None:
        super().__init__(scroll)
        self.scroll = scroll
        for w in fields:
            w.setFocusPolicy(QtCore.Qt.FocusPolicy.StrongFocus)
            w.installEventFilter(self)

    @staticmethod
    def fields_of(widget: QtWidgets.QWidget) -> list[QtWidgets.QWidget]:
        """Every spin box and combo box inside ``widget``."""
        return [
            *widget.findChildren(QtWidgets.QAbstractSpinBox),
            *widget.findChildren(QtWidgets.QComboBox),
        ]

    def eventFilter(self, obj: QtCore.QObject, event: QtCore.QEvent) -> bool:  # noqa: N802
        """Send a wheel event over an unfocused field to the scroll area's scroll bar (so that
        scrolling the panel does not change values); True when it was sent there."""
        if (
            event.type() == QtCore.QEvent.Type.Wheel
            and isinstance(obj, QtWidgets.QWidget)
            and not obj.hasFocus()
        ):
            QtCore.QCoreApplication.sendEvent(self.scroll.verticalScrollBar(), event)
            return True
        return super().eventFilter(obj, event)
