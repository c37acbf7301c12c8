"""The arena's colours: one scheme shared by every layer and panel.

The leader is drawn dark (slate); followers take a qualitative palette (Okabe-Ito,
colour-blind safe, readable on the light background) that cycles past eight robots.
"""

from __future__ import annotations

from PySide6 import QtGui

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
)
GOAL = "#6c757d"
COLLISION = "#d62828"
WAIT = "#f4a261"
CHOSEN = "#111111"
CANDIDATE = "#9aa5b1"
NOT_LOCALISED = "#d62828"


def robot_hex(i: int) -> str:
    """Hex colour of robot ``i`` (0 = leader, 1..N followers)."""
    if i <= 0:
        return LEADER
    return FOLLOWERS[(i - 1) % len(FOLLOWERS)]


def robot_colour(i: int, alpha: int = 255) -> QtGui.QColor:
    """Colour of robot ``i`` (0 = leader, 1..N followers), optionally translucent."""
    c = QtGui.QColor(robot_hex(i))
    c.setAlpha(alpha)
    return c


def robot_label(i: int) -> str:
    """Short name of robot ``i``: "L" for the leader, "F1".."FN" for followers."""
    return "L" if i <= 0 else f"F{i}"
