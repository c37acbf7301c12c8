"""Entry script of the standalone build: the same ``main`` as the ``polyform-gui`` command.

With ``POLYFORM_SELF_CHECK=1`` it prints, as JSON, where the frozen app finds its resources
(the sample scenarios and the icons) and exits; the smoke test reads that.
"""

import json
import multiprocessing
import os
import sys


def self_check() -> int:
    from PySide6 import QtGui, QtWidgets

    from polyform_gui.samples import resource_path, sample_scenarios
    from polyform_gui.ui.app import icon_path

    app = QtWidgets.QApplication(sys.argv[:1])  # noqa: F841 (QIcon needs an application)
    report = {
        "samples": [[title, str(path)] for title, path in sample_scenarios()],
        "icon_svg": str(resource_path("icon.svg")),
        "app_icon": icon_path(),
        "app_icon_loads": not QtGui.QIcon(icon_path()).pixmap(32, 32).isNull(),
    }
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    # Experiment sweeps use a "spawn" process pool; in a frozen app each worker re-runs this
    # executable, and freeze_support() turns it into a worker instead of a second window.
    multiprocessing.freeze_support()
    if os.environ.get("POLYFORM_SELF_CHECK") == "1":
        sys.exit(self_check())
    from polyform_gui.ui.app import main

    sys.exit(main())
