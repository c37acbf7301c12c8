"""The method colours, one table for every picture: the app's charts (pyqtgraph) and
`polyform figure` (matplotlib) both read it, so a method has one colour everywhere.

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
