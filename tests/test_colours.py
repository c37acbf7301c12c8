"""One method colour scheme: `polyform figure` (matplotlib) draws each method in the
colour the app's charts use, and the scheme stays away from the robot colours."""

from __future__ import annotations

import os
import subprocess
import sys

from matplotlib.colors import to_hex

from polyform_gui.figure import build_figure

HEADER = "robots,spread,method,trial,seed,success,failure,completion_time,efficiency\n"
METHODS = ("cluster-matching", "greedy", "least-power", "minimum-time")


def _csv() -> str:
    rows = [HEADER]
    for m in METHODS:
        for robots in (3, 5):
            for k in range(2):
                rows.append(f"{robots},150.0,{m},{k},{k},true,,{4.0 + k},{60.0 + k}\n")
    return "".join(rows)


def test_figure_lines_use_the_apps_method_colours() -> None:
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from polyform_gui.ui.arena import palette  # the app's charts read this

    fig = build_figure(_csv())
    seen: dict[str, set[str]] = {}
    for ax in fig.axes:
        for line in ax.get_lines():
            label = str(line.get_label())
            if label in METHODS:
                seen.setdefault(label, set()).add(to_hex(line.get_color()))
        for container in ax.containers:  # errorbar containers carry the method's label
            label = str(container.get_label())
            if label in METHODS:
                seen.setdefault(label, set()).add(to_hex(container.lines[0].get_color()))
    assert set(seen) == set(METHODS)
    for method in METHODS:
        assert seen[method] == {palette.method_hex(method).lower()}, method
    # And they are not robot colours.
    robots = {palette.robot_hex(i).lower() for i in range(0, 30)}
    assert not robots & {palette.method_hex(m).lower() for m in METHODS}


def test_the_colour_table_loads_without_qt() -> None:
    code = (
        "import sys, polyform_gui.colours, polyform_gui.figure; "
        "sys.exit(any(m.startswith(('PySide6', 'pyqtgraph')) for m in sys.modules))"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
