"""The window with a replayed bag, as a PNG: docs/screenshots/replay-localise.png.

    xvfb-run -a -s "-screen 0 1600x1000x24" python packaging/scan_screenshot.py [PNG]

File > Open scans of the sample bag (resources/scans/formation-bag, leader /leader/scan),
then the Localise phase with the Matrices dock in front, fitted to the robots.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(argv: list[str]) -> int:
    from PySide6 import QtCore, QtWidgets

    from polyform_gui.core import outputs
    from polyform_gui.samples import resource_path
    from polyform_gui.ui.app import set_application_names
    from polyform_gui.ui.main_window import MainWindow

    target = argv[0] if argv else str(ROOT / "docs" / "screenshots" / "replay-localise.png")
    app = QtWidgets.QApplication([])
    set_application_names()
    window = MainWindow(remember_settings=False)
    window.show_error = lambda title, text: print(f"{title}: {text}", file=sys.stderr)
    window.resize(1600, 1000)
    window.show()
    loop = QtCore.QEventLoop()
    window.runner.finished.connect(lambda *_: loop.quit())
    window.runner.failed.connect(lambda *_: loop.quit())
    if not window.open_scans([resource_path("scans/formation-bag")], "/leader/scan", radius=10):
        return 1
    loop.exec()
    if window.document.run is None:
        return 1
    window.show_phase("localise")
    window.fit_to_robots()
    for _ in range(5):
        app.processEvents()
    image = window.grab()
    window.document.undo_stack.setClean()
    window.close()

    def produce(tmp: str) -> None:
        if not image.save(tmp, "PNG"):
            raise OSError("the image could not be encoded")

    outputs.write_with(target, produce, suffix=".png", label="screenshot")
    print(target)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
