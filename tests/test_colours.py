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


def _wcag_contrast_with_white(hex_colour: str) -> float:
    # WCAG 2.x relative luminance, written out here from the definition.
    chans = [int(hex_colour[k : k + 2], 16) / 255 for k in (1, 3, 5)]
    lin = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in chans]
    y = 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]
    return (1.0 + 0.05) / (y + 0.05)


def test_every_follower_up_to_two_hundred_is_distinct_and_visible_on_white() -> None:
    from polyform_gui import colours

    base = min(_wcag_contrast_with_white(c) for c in colours.FOLLOWERS)
    shades = [colours.robot_hex(i) for i in range(1, 201)]
    assert len(set(shades)) == 200
    # No follower past the 24th is paler (less contrast with the arena's white) than
    # the palest of the 24, to the hex rounding of one step in 255.
    worst = min(shades, key=_wcag_contrast_with_white)
    assert _wcag_contrast_with_white(worst) >= base - 0.01, worst
    assert base >= 2.0


def test_the_arena_and_the_pictures_share_the_robot_colours() -> None:
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from polyform_gui import colours
    from polyform_gui.ui.arena import palette

    assert [palette.robot_hex(i) for i in range(0, 120)] == [
        colours.robot_hex(i) for i in range(0, 120)
    ]
