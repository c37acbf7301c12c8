"""The colours of the app: robots, methods and marks, one scheme for every view.

The leader is drawn dark (slate). Followers take a qualitative palette of 24 colours:
Okabe-Ito's first (colour-blind safe) and then colours picked one by one as far as
possible, in CIELAB, from every colour already taken, the leader and the arena; the
nearest two are about 26 Delta-E apart. Past 24 the palette cycles, each cycle a darker
or lighter shade (polyform_gui/colours.py), never paler than the palest of the 24.
Methods have their own scheme (polyform_gui/colours.py, shared with `polyform figure`),
dark or grey, away from every robot colour, so a chart of methods never reads as a chart
of robots.
"""

from __future__ import annotations

from PySide6 import QtGui

# The method and robot schemes live outside the Qt side, for `polyform figure` and the
# notebook pictures; re-exported here.
from polyform_gui.colours import FOLLOWERS as FOLLOWERS
from polyform_gui.colours import LEADER as LEADER
from polyform_gui.colours import METHODS as METHODS
from polyform_gui.colours import OTHER_METHOD as OTHER_METHOD
from polyform_gui.colours import method_hex as method_hex
from polyform_gui.colours import robot_hex as robot_hex

METHOD_SYMBOLS = {
    "least-power": "o",
    "minimum-time": "s",
    "cluster-matching": "t",
    "greedy": "d",
    "capt": "p",
}
GOAL = "#6c757d"
COLLISION = "#d62828"
WAIT = "#f4a261"
CHOSEN = "#111111"
CANDIDATE = "#9aa5b1"
NOT_LOCALISED = "#d62828"
# Obstacles: the walls' slate for edges and segments, a light stone fill, away from every
# robot colour and from the formation's grey (which is only ever an outline).
OBSTACLE = "#495057"
OBSTACLE_FILL_ALPHA = 70  # of the edge colour, over the arena's near-white


def robot_colour(i: int, alpha: int = 255) -> QtGui.QColor:
    """Colour of robot ``i`` (0 = leader, 1..N followers), optionally translucent."""
    c = QtGui.QColor(robot_hex(i))
    c.setAlpha(alpha)
    return c


def robot_label(i: int) -> str:
    """Short name of robot ``i``: "L" for the leader, "F1".."FN" for followers."""
    return "L" if i <= 0 else f"F{i}"


def method_symbol(method: str) -> str:
    """pyqtgraph symbol of a method's markers (shape tells methods apart without colour)."""
    return METHOD_SYMBOLS.get(method, "o")
