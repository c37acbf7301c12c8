"""Entry script of the standalone build, behind both of its executables.

The bundle holds two executables built from this one script and sharing one ``_internal``
folder: ``polyform`` runs the command line (``polyform_gui.cli.main``) and
``polyform-gui`` the desktop app (``polyform_gui.ui.app.main``); each tells which it is by
its own file name.

With ``POLYFORM_SELF_CHECK=1`` either prints, as JSON, which command it is, where the
frozen app finds its resources (the sample scenarios and the icons) and the version, and
exits; the smoke test reads that.
"""

import json
import multiprocessing
import os
import sys
from pathlib import Path

GUI_NAMES = ("polyform-gui",)


def command_name() -> str:
    """``polyform-gui`` or ``polyform``, from this executable's name (``.exe`` dropped)."""
    stem = Path(sys.executable).stem.lower()
    return "polyform-gui" if stem in GUI_NAMES else "polyform"


def self_check() -> int:
    from PySide6 import QtGui, QtWidgets

    import polyform_gui
    from polyform_gui.samples import resource_path, sample_scenarios
    from polyform_gui.ui.app import icon_path

    app = QtWidgets.QApplication(sys.argv[:1])  # noqa: F841 (QIcon needs an application)
    report = {
        "command": command_name(),
        "version": polyform_gui.__version__,
        "samples": [[title, str(path)] for title, path in sample_scenarios()],
        "icon_svg": str(resource_path("icon.svg")),
        "app_icon": icon_path(),
        "app_icon_loads": not QtGui.QIcon(icon_path()).pixmap(32, 32).isNull(),
    }
    print(json.dumps(report))
    return 0


def main() -> int:
    if os.environ.get("POLYFORM_SELF_CHECK") == "1":
        return self_check()
    if command_name() == "polyform-gui":
        from polyform_gui.ui.app import main as gui_main

        return gui_main()
    from polyform_gui.cli import main as cli_main

    return cli_main()


if __name__ == "__main__":
    # Experiment sweeps use a "spawn" process pool; in a frozen app each worker re-runs this
    # executable, and freeze_support() turns it into a worker instead of a second command.
    multiprocessing.freeze_support()
    sys.exit(main())
