"""Profiles: named sets of scenario field values, applied like ``--set``.

``polyform`` is our default: every value below is the scenario's default. ``paper`` is
what the paper assumes (its Visual Basic simulation, in pixels): its disc-centre
estimator (eqs. 16-21, ``estimator = "paper"``) at the first look and at every sweep
after, with no filter (`paper_localisation`), A from the followers' scans, the radius
estimated by eq. 19, the DDA raster driven, and exact ranges (a pixel simulator's LIDAR
has no range noise). Both profiles name the same fields, so switching from one to
the other sets every field a profile owns, whatever was chosen before.

A profile is chosen with ``--profile`` on ``polyform run`` and ``polyform experiment``,
in the app's Scenario panel, or by a scenario file's top-level ``"profile"`` field (the
profile's values then stand in for the defaults, and the file's own fields win). The
table is plain data so that the README can show it as it is (`markdown_table`).

Step 4 (guidance and supervision): the paper steers each follower in closed loop from
the leader's repeated localisation, with the leader alone localising, and its simulated
robots move exactly as commanded: ``paper`` sets ``motion.guidance = "closed-loop"``,
``localization.mode = "leader"`` and no odometry noise. The README's table and
`settings_line` are made from `_TABLE`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

DEFAULT = "polyform"


@dataclass(frozen=True)
class Profile:
    """A profile: what it stands for, and its field values (dotted path -> value)."""

    name: str
    description: str
    fields: Mapping[str, Any]


#: field -> (polyform value, paper value, why), one line per field, in README order.
#: A field the engine grows that a profile should set goes here, one line for both.
_TABLE: dict[str, tuple[Any, Any, str]] = {
    "estimator": (
        "fit",
        "paper",
        "disc centre from a cluster of returns: circle fit to all hits, or the paper's "
        "eqs. 16-21 (beam lines, then the chosen beam's range plus the radius)",
    ),
    "lidar.noise_frac": (
        0.01,
        0.0,
        "range noise, a fraction of the range: the RPLIDAR A1's ~1 %, or exact ranges "
        "as in the paper's pixel simulation",
    ),
    "motion.guidance": (
        "closed-loop",
        "closed-loop",
        "Step 4: the leader re-localises every follower at each sweep and steers it from "
        "the estimate (both profiles; open-loop is ours, for comparison)",
    ),
    "localization.mode": (
        "cooperative",
        "leader",
        "who localises: every robot's sightings solved jointly, or the leader's own, "
        "as the paper has it",
    ),
    "localization.matrix": (
        "leader",
        "paper",
        "with the paper's estimator, whose sightings place a follower at each sweep: the "
        "leader's alone, or A (eq. 10) from every follower's scan, so a follower the leader "
        "does not see is placed through one that sees it",
    ),
    "localization.radius": (
        "known",
        "estimated",
        "with the paper's estimator, the radius eqs. 20-21 add: the robots' known radius, "
        "or the leader's estimate by eq. 19 from its first sweep",
    ),
    "localization.d": (
        "range",
        "range",
        "with the paper's estimator, d in eqs. 20-21: the beam's range to its hit, so that "
        "d + r reaches the centre (both profiles: d as the paper defines it, the distance "
        "to the centre, is the option `centre`, and puts every follower r too far)",
    ),
    "motion.arrival_sigma": (
        4.0,
        0.0,
        "a follower has arrived when its estimate plus this many standard deviations is "
        "within the goal tolerance, or (0) when its estimate is, as the paper has no "
        "covariance",
    ),
    "motion.path": (
        "continuous",
        "raster",
        "what a follower steers along: the planned arcs and lines, or their DDA raster "
        "(eqs. 26-36), the rounded points the paper computes the path with",
    ),
    "robot.odometry_noise.travel": (
        0.05,
        0.0,
        "wheel slip along the path (std. dev. after one unit travelled): a real "
        "drive's, or none (the paper's simulation moves robots exactly)",
    ),
    "robot.odometry_noise.turn": (
        0.02,
        0.0,
        "wheel slip in heading per radian turned: a real drive's, or none",
    ),
}

PROFILES: dict[str, Profile] = {
    "polyform": Profile(
        "polyform",
        "our default: the RPLIDAR A1's noise, the circle fit, cooperative localisation",
        {k: v[0] for k, v in _TABLE.items()},
    ),
    "paper": Profile(
        "paper",
        "what the paper assumes: its estimator (eqs. 16-21) at every sweep, no filter, "
        "A from the followers' scans, the radius by eq. 19, the DDA raster, exact ranges "
        "and motion",
        {k: v[1] for k, v in _TABLE.items()},
    ),
}

NAMES = tuple(PROFILES)


def profile(name: str) -> Profile:
    """The profile called ``name``; KeyError names the choices."""
    try:
        return PROFILES[name]
    except KeyError:
        raise KeyError(f"unknown profile {name!r} (one of {', '.join(NAMES)})") from None


def field_tree(name: str) -> dict[str, Any]:
    """The profile's fields as a nested dict in the scenario file's shape."""
    tree: dict[str, Any] = {}
    for dotted, value in profile(name).fields.items():
        node = tree
        *parents, last = dotted.split(".")
        for key in parents:
            node = node.setdefault(key, {})
        node[last] = value
    return tree


def _show(value: Any) -> str:
    if isinstance(value, str):
        return f"`{value}`"
    if isinstance(value, float) and value == int(value):
        return f"{value:g}"
    return str(value)


def markdown_table() -> str:
    """The README's table: one line per field, one column per profile."""
    names = list(PROFILES)
    lines = [
        "| field | " + " | ".join(f"`{n}`" for n in names) + " | what it sets |",
        "|---|" + "---|" * len(names) + "---|",
    ]
    for dotted, (*values, why) in _TABLE.items():
        lines.append(f"| `{dotted}` | " + " | ".join(_show(v) for v in values) + f" | {why} |")
    return "\n".join(lines) + "\n"


def settings_line(name: str, swept: Sequence[str] = ()) -> str:
    """One line naming a sweep's profile, estimator, noise, tolerance and guidance.

    Values come from the default scenario with the profile applied; a field in ``swept``
    (a CSV's configuration columns) is said to be swept instead.
    """
    from .scenario import apply_profile, default_scenario

    s = apply_profile(default_scenario(), name)

    def value(path: str) -> Any:
        if path in swept:
            return "swept"
        node: Any = s
        for key in path.split("."):
            node = getattr(node, key, None)
        return node

    guidance = value("motion.guidance")
    if guidance == "open-loop":  # plans driven blind, then correction rounds
        guidance = f"open-loop, up to {s.motion.max_corrections} correction rounds"
    noise = s.robot.odometry_noise
    parts = [
        f"estimator {value('estimator')}",
        f"range noise {value('lidar.noise_frac')}",
        f"goal tolerance {value('motion.goal_tolerance')}",
        f"guidance {guidance}",
    ]
    parts.append(f"localisation {value('localization.mode')}")
    parts.append(f"odometry noise {noise.travel:g} / {noise.turn:g}")
    return f"Profile `{name}`: " + ", ".join(parts) + "."
