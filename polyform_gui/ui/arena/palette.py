"""The colours of the app: robots, methods and marks, one scheme for every view.

The leader is drawn dark (slate). Followers take a qualitative palette of 24 colours:
Okabe-Ito's first (colour-blind safe) and then colours picked one by one as far as
possible, in CIELAB, from every colour already taken, the leader and the arena; the
nearest two are about 26 Delta-E apart. Past 24 the palette cycles with a lighter tint.
Methods have their own scheme (polyform_gui/colours.py, shared with `polyform figure`),
dark or grey, away from every robot colour, so a chart of methods never reads as a chart
of robots.
"""

from __future__ import annotations

from PySide6 import QtGui

# The method scheme lives outside the Qt side, for `polyform figure`; re-exported here.
from polyform_gui.colours import METHODS as METHODS
from polyform_gui.colours import OTHER_METHOD as OTHER_METHOD
from polyform_gui.colours import method_hex as method_hex

LEADER = "#2b2d42"
FOLLOWERS = (
    "#0072b2",  # blue
    "#e69f00",  # orange
    "#009e73",  # bluish green
    "#cc79a7",  # reddish purple
    "#56b4e9",  # sky blue
    "#d55e00",  # vermillion
    "#7a5195",  # violet
    "#8c6d1f",  # ochre
    "#93c62f",
    "#e42750",
    "#2e70f0",
    "#cf6eec",
    "#dc248f",
    "#f1a28e",
    "#aabe7d",
    "#2c6606",
    "#8c443f",
    "#06d16d",
    "#4ac7cb",
    "#baaeee",
    "#6f3cb8",
    "#c3ba0e",
    "#b11909",
    "#a5255b",
)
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


def robot_hex(i: int) -> str:
    """Hex colour of robot ``i`` (0 = leader, 1..N followers)."""
    if i <= 0:
        return LEADER
    cycle, k = divmod(i - 1, len(FOLLOWERS))
    if cycle == 0:
        return FOLLOWERS[k]
    return QtGui.QColor(FOLLOWERS[k]).lighter(100 + 25 * cycle).name()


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
