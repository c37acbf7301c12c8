"""Profiles: named sets of scenario field values, applied like ``--set``.

``polyform`` is our default: every value below is the scenario's default. ``paper`` is
what the paper assumes (its Visual Basic simulation, in pixels): its disc-centre
estimator (eqs. 16-21, ``estimator = "paper"``) and exact ranges (a pixel simulator's
LIDAR has no range noise). Both profiles name the same fields, so switching from one to
the other sets every field a profile owns, whatever was chosen before.

A profile is chosen with ``--profile`` on ``polyform run`` and ``polyform experiment``,
in the app's Scenario panel, or by a scenario file's top-level ``"profile"`` field (the
profile's values then stand in for the defaults, and the file's own fields win). The
table is plain data so that the README can show it as it is (`markdown_table`).

Step 4 (guidance and supervision): the paper steers each follower in closed loop from
the leader's repeated localisation, with the leader alone localising. The fields that
choose this belong in `PROFILES` beside the others, one entry per profile (see the
comment there); the README's table and `settings_line` pick them up from there.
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
#: Step 4 fields of the closed-loop engine go here, one line each:
#:   "motion.guidance": ("closed-loop", "closed-loop", "..."),
#:   "localization.mode": ("cooperative", "leader", "..."),
#:   "robot.odometry_noise": (<our default>, 0.0, "..."),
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
}

PROFILES: dict[str, Profile] = {
    "polyform": Profile(
        "polyform",
        "our default: the RPLIDAR A1's noise and the circle-fit estimator",
        {k: v[0] for k, v in _TABLE.items()},
    ),
    "paper": Profile(
        "paper",
        "what the paper assumes: its estimator (eqs. 16-21) and exact ranges",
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
    if guidance is None:  # the open-loop engine: plans driven blind, then corrections
        guidance = f"open loop, up to {s.motion.max_corrections} correction rounds"
    parts = [
        f"estimator {value('estimator')}",
        f"range noise {value('lidar.noise_frac')}",
        f"goal tolerance {value('motion.goal_tolerance')}",
        f"guidance {guidance}",
    ]
    mode = value("localization.mode")
    if mode is not None:
        parts.append(f"localisation {mode}")
    return f"Profile `{name}`: " + ", ".join(parts) + "."
