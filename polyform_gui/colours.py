"""The method and robot colours, one table for every picture: the app's charts
(pyqtgraph) and `polyform figure` (matplotlib) read the methods' here, the notebook
pictures (`polyform_gui.api.plot_run`, a run's SVG thumbnail) the robots' (the same as
the app's arena, ui/arena/palette.py; a test keeps the two equal).

Plain hex strings, no Qt: the command line draws its figures without loading Qt. The
scheme is dark or grey, away from every robot colour (ui/arena/palette.py), so a chart of
methods never reads as a chart of robots.
"""

from __future__ import annotations

import colorsys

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


#: The leader (dark slate), the followers' qualitative palette (cycled past 24, each
#: cycle a shade of its own) and the formation's vertices, as the app's arena draws them
#: (ui/arena/palette.py re-exports these).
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


#: Past the 24 colours, each further cycle's (lightness, hue turn in degrees). A
#: lightness below 1 is a share of the colour's own (darker); above 1, it moves the colour
#: (lightness - 1) of the way towards white, but never to less contrast with white
#: (WCAG's ratio) than the palest of the 24 has (about 2.0), so the hundredth robot is as
#: visible on the arena's near-white as any of the first 24.
_CYCLES = ((0.68, 0.0), (1.35, 12.0), (0.5, -12.0), (1.35, -24.0), (0.82, 24.0))


def _rgb(colour: str) -> tuple[float, float, float]:
    """The 0..1 channels of ``#rrggbb``."""
    r, g, b = (int(colour[k : k + 2], 16) / 255.0 for k in (1, 3, 5))
    return r, g, b


def _contrast_with_white(rgb: tuple[float, float, float]) -> float:
    """WCAG 2 contrast ratio of the sRGB colour ``rgb`` (0..1 channels) against white."""
    lin = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb]
    return 1.05 / (0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2] + 0.05)


_MIN_CONTRAST = min(_contrast_with_white(_rgb(c)) for c in FOLLOWERS)


def _shade(colour: str, cycle: int) -> str:
    """``colour`` in the shade of cycle ``cycle`` (1, 2, ...) of the follower palette."""
    light, turn = _CYCLES[(cycle - 1) % len(_CYCLES)]
    turn += 36.0 * ((cycle - 1) // len(_CYCLES))  # each further round turns the hue again
    hue, lum, sat = colorsys.rgb_to_hls(*_rgb(colour))
    hue = (hue + turn / 360.0) % 1.0
    lum = lum * light if light <= 1.0 else lum + (1.0 - lum) * (light - 1.0)
    rgb = colorsys.hls_to_rgb(hue, lum, sat)
    while _contrast_with_white(rgb) < _MIN_CONTRAST:  # too pale: darken in small steps
        lum -= 0.01
        rgb = colorsys.hls_to_rgb(hue, lum, sat)
    return "#" + "".join(f"{round(c * 255):02x}" for c in rgb)


def robot_hex(robot: int) -> str:
    """Hex colour of robot ``robot`` (0 is the leader, 1..N the followers): the 24
    colours, then for each further 24 a darker or lighter shade of them, hue turned."""
    if robot <= 0:
        return LEADER
    cycle, k = divmod(robot - 1, len(FOLLOWERS))
    return FOLLOWERS[k] if cycle == 0 else _shade(FOLLOWERS[k], cycle)
