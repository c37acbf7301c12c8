"""A number field that never changes what was typed.

Qt's spin box keeps its value inside its range by itself: a value typed below the
minimum is dropped for the previous one when the field loses focus (a LIDAR step of 0
became 1°), and a keystroke that would pass the maximum is not taken (a minimum range of
5000 became 500). `CheckedSpinBox` accepts any number typed; its owner asks
`out_of_range` and refuses the value with a message naming the field, the value and the
range, and puts the field back. The arrows and the wheel stay inside the range.
"""

from __future__ import annotations

from PySide6 import QtCore, QtWidgets

WIDE = 1.0e15  # Qt's own range: wider than anything typed


class CheckedSpinBox(QtWidgets.QDoubleSpinBox):
    """A `QDoubleSpinBox` whose ``limits`` are checked by its owner, not enforced."""

    def __init__(
        self,
        minimum: float,
        maximum: float,
        decimals: int = 1,
        parent: QtWidgets.QWidget | None = None,
    ) -> None:
        super().__init__(parent)
        self.setDecimals(decimals)
        super().setRange(-WIDE, WIDE)
        self.limits = (float(minimum), float(maximum))
        self.setKeyboardTracking(False)

    def setRange(self, minimum: float, maximum: float) -> None:  # noqa: N802 - Qt's name
        """The range the owner checks (Qt's own stays wide)."""
        self.limits = (float(minimum), float(maximum))

    def out_of_range(self, value: float | None = None) -> bool:
        """Whether ``value`` (default: the field's) is outside ``limits``."""
        v = self.value() if value is None else float(value)
        lo, hi = self.limits
        eps = 0.5 * 10.0 ** (-self.decimals())
        return not (lo - eps <= v <= hi + eps)

    def range_text(self) -> str:
        """``0.1 to 45 °``: the limits as the field shows numbers."""
        lo, hi = self.limits
        return f"{self.textFromValue(lo)} to {self.textFromValue(hi)}{self.suffix()}"

    def stepBy(self, steps: int) -> None:  # noqa: N802 - Qt's name
        """Step by ``steps`` single steps, held within ``limits``."""
        lo, hi = self.limits
        self.setValue(min(max(self.value() + steps * self.singleStep(), lo), hi))

    def stepEnabled(self) -> QtWidgets.QAbstractSpinBox.StepEnabledFlag:  # noqa: N802
        """Enable the arrows by ``limits`` (Qt's own range stays wide)."""
        flags = QtWidgets.QAbstractSpinBox.StepEnabledFlag
        lo, hi = self.limits
        out = flags.StepNone
        if self.value() > lo:
            out |= flags.StepDownEnabled
        if self.value() < hi:
            out |= flags.StepUpEnabled
        return out

    def sizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt's name
        """As wide as the ``limits`` need, not Qt's wide range."""
        return self._hint(super().sizeHint())

    def minimumSizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt's name
        """As wide as the ``limits`` need, not Qt's wide range."""
        return self._hint(super().minimumSizeHint())

    def _hint(self, qt: QtCore.QSize) -> QtCore.QSize:
        """As wide as the limits need (Qt measures its own wide range)."""
        fm = self.fontMetrics()
        texts = [self.textFromValue(v) + self.suffix() + self.prefix() for v in self.limits]
        text_w = max(fm.horizontalAdvance(t) for t in texts)
        wide = max(
            fm.horizontalAdvance(self.textFromValue(v) + self.suffix()) for v in (-WIDE, WIDE)
        )
        return QtCore.QSize(max(qt.width() - wide + text_w, text_w + 24), qt.height())
