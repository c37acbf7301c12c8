"""Pictures of pyqtgraph items as PNG or SVG, written to a temporary name and renamed."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from PySide6 import QtCore, QtGui, QtWidgets

from polyform_gui.core import outputs


def _svg_with_qt(item: Any, filename: str, title: str) -> None:
    from PySide6.QtSvg import QSvgGenerator

    if isinstance(item, QtWidgets.QGraphicsScene):
        scene, source = item, item.itemsBoundingRect()
    else:
        scene, source = item.scene(), item.sceneBoundingRect()
    generator = QSvgGenerator()
    generator.setFileName(filename)
    generator.setSize(source.size().toSize())
    generator.setViewBox(QtCore.QRectF(0.0, 0.0, source.width(), source.height()))
    generator.setTitle(title)
    painter = QtGui.QPainter()
    if not painter.begin(generator):
        raise OSError("the SVG file could not be opened")
    try:
        painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing)
        scene.render(painter, QtCore.QRectF(0.0, 0.0, source.width(), source.height()), source)
    finally:
        painter.end()


def write_picture(
    item: Any, path: str | os.PathLike[str], *, title: str = "", width: int | None = None
) -> None:
    """Render a pyqtgraph item (or scene) to ``path``: PNG or SVG by the extension.

    Raises ``ValueError`` for another extension and ``OSError`` when the file cannot be
    written; a failed write leaves nothing behind and the target untouched.
    """
    import pyqtgraph.exporters as exporters

    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in (".png", ".svg"):
        raise ValueError(f"{target.name}: use a .png or .svg name")

    def produce(tmp: str) -> None:
        if suffix == ".png":
            exporter = exporters.ImageExporter(item)
            if width:
                exporter.parameters()["width"] = int(width)
            if exporter.export(tmp) is False:
                raise OSError("the image could not be written")
        else:
            try:
                exporters.SVGExporter(item).export(tmp)
            except (ValueError, IndexError):
                # pyqtgraph 0.14's exporter cannot parse the path data Qt 6.12 writes
                # (pyqtgraph#3495); Qt's own SVG generator still gives vector output.
                _svg_with_qt(item, tmp, title)

    # Through a temporary name, renamed over a regular file, copied into a device.
    outputs.write_with(target, produce, suffix=suffix)
