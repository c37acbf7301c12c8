"""The layer list: each arena layer with its legend, shown or hidden, its opacity and colour.

As in napari or RViz: one row per kind of thing drawn. The legend sample is the layer's
own line style; layers drawn in the robots' colours say so instead of offering a colour.
A layer outside the current phase is greyed (it would show in its phases).
"""

from __future__ import annotations

from typing import Any

from PySide6 import QtCore, QtGui, QtWidgets

COL_LAYER, COL_OPACITY, COL_COLOUR = range(3)


def legend_icon(pen: QtGui.QPen, robot_colours: bool, size: QtCore.QSize) -> QtGui.QIcon:
    """A sample of the layer's line (several robot colours side by side when it has them)."""
    from ..arena.palette import robot_colour

    pixmap = QtGui.QPixmap(size)
    pixmap.fill(QtCore.Qt.GlobalColor.transparent)
    painter = QtGui.QPainter(pixmap)
    painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing)
    y = size.height() / 2
    if robot_colours:
        w = size.width() / 3
        for k in range(3):
            p = QtGui.QPen(pen)
            p.setColor(robot_colour(k + 1))
            painter.setPen(p)
            painter.drawLine(QtCore.QPointF(k * w + 1, y), QtCore.QPointF((k + 1) * w - 1, y))
    else:
        painter.setPen(pen)
        painter.drawLine(QtCore.QPointF(1, y), QtCore.QPointF(size.width() - 1, y))
    painter.end()
    return QtGui.QIcon(pixmap)


class LayersPanel(QtWidgets.QWidget):
    """Rows of an `ArenaStack`'s layers; edits go to ``stack.set_layer``.

    ``layerChanged(name)`` after the user changed a layer.
    """

    layerChanged = QtCore.Signal(str)

    def __init__(self, stack: Any, parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self.stack = stack
        self.table = QtWidgets.QTableWidget(len(stack.entries), 3)
        self.table.setHorizontalHeaderLabels(["layer", "opacity", "colour"])
        self.table.verticalHeader().hide()
        self.table.setIconSize(QtCore.QSize(36, 12))
        self.table.setSelectionMode(QtWidgets.QAbstractItemView.SelectionMode.NoSelection)
        # The layer's title takes what is left (elided, whole in its tooltip); opacity and
        # colour keep the width of their titles and their widest cell ("pacit" and
        # "robots" were all that showed of them in a narrow dock).
        header = self.table.horizontalHeader()
        header.setSectionResizeMode(COL_LAYER, QtWidgets.QHeaderView.ResizeMode.Stretch)
        bold = QtGui.QFont(header.font())
        bold.setBold(True)
        head = QtGui.QFontMetrics(bold)
        cells = self.table.fontMetrics()
        for col, samples in ((COL_OPACITY, ("opacity",)), (COL_COLOUR, ("colour", "robots'"))):
            header.setSectionResizeMode(col, QtWidgets.QHeaderView.ResizeMode.Fixed)
            widest = max(
                max(head.horizontalAdvance(t), cells.horizontalAdvance(t)) for t in samples
            )
            self.table.setColumnWidth(col, max(widest + 24, 72 if col == COL_OPACITY else 0))
        self.table.setTextElideMode(QtCore.Qt.TextElideMode.ElideRight)
        self.sliders: dict[str, QtWidgets.QSlider] = {}
        self.colour_buttons: dict[str, QtWidgets.QToolButton] = {}
        self._rows: dict[str, int] = {}
        for row, (name, entry) in enumerate(stack.entries.items()):
            self._rows[name] = row
            item = QtWidgets.QTableWidgetItem(entry.title)
            item.setFlags(QtCore.Qt.ItemFlag.ItemIsUserCheckable | QtCore.Qt.ItemFlag.ItemIsEnabled)
            item.setCheckState(
                QtCore.Qt.CheckState.Checked if entry.on else QtCore.Qt.CheckState.Unchecked
            )
            item.setToolTip(f"Show or hide: {entry.title} (phases: {', '.join(entry.phases)})")
            self.table.setItem(row, COL_LAYER, item)
            slider = QtWidgets.QSlider(QtCore.Qt.Orientation.Horizontal)
            slider.setRange(0, 100)
            slider.setValue(round(100 * entry.opacity))
            slider.setToolTip(f"Opacity of {entry.title}")
            slider.valueChanged.connect(lambda v, n=name: self._on_opacity(n, v))
            self.table.setCellWidget(row, COL_OPACITY, slider)
            self.sliders[name] = slider
            if entry.set_colour is not None:
                button = QtWidgets.QToolButton()
                button.setToolTip(f"Colour of {entry.title}")
                button.clicked.connect(lambda _=False, n=name: self._on_pick_colour(n))
                self.table.setCellWidget(row, COL_COLOUR, button)
                self.colour_buttons[name] = button
            else:
                fixed = QtWidgets.QTableWidgetItem("robots'" if entry.robot_colours else "—")
                fixed.setFlags(QtCore.Qt.ItemFlag.ItemIsEnabled)
                fixed.setToolTip(
                    "Drawn in each robot's own colour"
                    if entry.robot_colours
                    else "Drawn in the colours of what it marks"
                )
                self.table.setItem(row, COL_COLOUR, fixed)
        self.table.itemChanged.connect(self._on_item_changed)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addWidget(self.table)
        self.refresh()

    def refresh(self) -> None:
        """Rows back from the stack: checks, legends, colours, greyed outside their phase."""
        blocker = QtCore.QSignalBlocker(self.table)
        phase = self.stack.phase or "edit"
        for name, entry in self.stack.entries.items():
            row = self._rows[name]
            item = self.table.item(row, COL_LAYER)
            item.setCheckState(
                QtCore.Qt.CheckState.Checked if entry.on else QtCore.Qt.CheckState.Unchecked
            )
            item.setIcon(legend_icon(entry.pen, entry.robot_colours, self.table.iconSize()))
            active = phase in entry.phases
            item.setForeground(QtGui.QBrush(QtGui.QColor("#000000" if active else "#8a8f98")))
            button = self.colour_buttons.get(name)
            if button is not None:
                swatch = QtGui.QPixmap(16, 16)
                swatch.fill(QtGui.QColor(entry.colour()))
                button.setIcon(QtGui.QIcon(swatch))
            slider = self.sliders[name]
            slider.blockSignals(True)
            slider.setValue(round(100 * entry.opacity))
            slider.blockSignals(False)
        del blocker

    def ask_colour(self, current: str) -> str | None:
        """A colour from the user, or None (tests replace this)."""
        colour = QtWidgets.QColorDialog.getColor(QtGui.QColor(current), self, "Layer colour")
        return colour.name() if colour.isValid() else None

    def _on_item_changed(self, item: QtWidgets.QTableWidgetItem) -> None:
        if item.column() != COL_LAYER:
            return
        name = next(n for n, r in self._rows.items() if r == item.row())
        self.stack.set_layer(name, on=item.checkState() == QtCore.Qt.CheckState.Checked)
        self.layerChanged.emit(name)

    def _on_opacity(self, name: str, value: int) -> None:
        self.stack.set_layer(name, opacity=value / 100.0)
        self.layerChanged.emit(name)

    def _on_pick_colour(self, name: str) -> None:
        colour = self.ask_colour(self.stack.entries[name].colour())
        if colour is not None:
            self.stack.set_layer(name, colour=colour)
            self.refresh()
            self.layerChanged.emit(name)
