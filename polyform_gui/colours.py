"""The method and robot colours, one table for every picture: the app's charts
(pyqtgraph) and `polyform figure` (matplotlib) read the methods' here, the notebook
pictures (`polyform_gui.api.plot_run`, a run's SVG thumbnail) the robots' (the same as
the app's arena, ui/arena/palette.py; a test keeps the two equal).

Plain hex strings, no Qt: the command line draws its figures without loading Qt. The
scheme is dark or grey, away from every robot colour (ui/arena/palette.py), so a chart of
methods never reads as a chart of robots.
"""

from __future__ import annotations

METHODS = {
    "least-power": "#064086",  # deep navy
    "minimum-time": "#662f4f",  # plum
    "cluster-matching": "#003919",  # forest
    "greedy": "#919191",  # grey
    "capt": "#6b4400",  # umber
}
OTHER_METHOD = "#555555"  # a plugin's method


def method_hex(method: str) -> str:
    """Hex colour of an assignment method, the same in every chart and figure."""
    return METHODS.get(method, OTHER_METHOD)


#: The leader (dark slate), the followers' qualitative palette (cycled past 24) and the
#: formation's vertices, as the app's arena draws them (ui/arena/palette.py).
LEADER = "#2b2d42"
FOLLOWERS = (
    "#0072b2",
    "#e69f00",
    "#009e73",
    "#cc79a7",
    "#56b4e9",
    "#d55e00",
    "#7a5195",
    "#8c6d1f",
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
GOAL = "#6c757d"


def robot_hex(robot: int) -> str:
    """Hex colour of robot ``robot`` (0 is the leader, 1..N the followers)."""
    return LEADER if robot == 0 else FOLLOWERS[(robot - 1) % len(FOLLOWERS)]
