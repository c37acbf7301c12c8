"""The desktop application's entry point."""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    import pyqtgraph as pg
    from PySide6 import QtWidgets

    from polyform_gui.core.scenario import default_scenario

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(sys.argv[:1])
    s = default_scenario()
    w = pg.PlotWidget(title="Polyform")
    w.setAspectLocked(True)
    w.setXRange(0, s.arena.width)
    w.setYRange(0, s.arena.height)
    xy = s.poses()[:, :2]
    w.plot(xy[:, 0], xy[:, 1], pen=None, symbol="o", symbolSize=20)
    w.resize(800, 800)
    w.show()
    return app.exec()
