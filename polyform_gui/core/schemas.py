"""JSON Schemas of the scenario and report files, generated from the dataclasses.

The schemas ship as ``polyform_gui/schemas/scenario.schema.json`` and
``report.schema.json`` (draft 2020-12). They are generated here from `Scenario` and its
parts, and from `Metrics`, `FollowerResult` and `Event` as `polyform_gui.core.report`
writes them, with every field's unit and meaning from `FIELDS` (the data dictionary,
docs/data-dictionary.md, is generated from the same table). Regenerate after changing a
dataclass or the report writer (a test fails until the files match):

    python -m polyform_gui.core.schemas            # rewrite the checked-in files
    python -m polyform_gui.core.schemas --check    # exit 1 if they are out of date
"""

from __future__ import annotations

import argparse
import json
import sys
import types
import typing
from dataclasses import MISSING, fields, is_dataclass
from pathlib import Path
from typing import Any

from . import report, scenario
from .run import Event, FollowerResult, Metrics

DRAFT = "https://json-schema.org/draft/2020-12/schema"
BASE_ID = "https://github.com/polyform-sim/polyform/schemas/"
SCHEMA_DIR = Path(__file__).resolve().parent.parent / "schemas"
DOC_PATH = Path(__file__).resolve().parents[2] / "docs" / "data-dictionary.md"

U = "unit"  # arena length unit: 1 unit = 1 cm (the paper's pixel)

# (unit, meaning) of every field, by its dotted name in the file (``[]`` for list items).
FIELDS: dict[str, tuple[str, str]] = {
    # ---- scenario
    "leader": ("", "the leader's pose; the formation is centred on it by default"),
    "followers": ("", "the followers' poses, at least one"),
    "pose.x": (U, "position, x"),
    "pose.y": (U, "position, y"),
    "pose.theta": ("rad", "heading, anticlockwise from +x"),
    "arena.width": (U, "arena width; the walls are visible to the LIDAR"),
    "arena.height": (U, "arena height"),
    "robot.radius": (U, "every robot is a disc of this radius"),
    "robot.wheel_radius": (U, "wheel radius R of eqs. 4-8"),
    "robot.axle_length": (U, "axle length L of eqs. 4-8"),
    "robot.max_wheel_speed": ("rad/s", "wheel speed limit; top speed is R times this"),
    "robot.turn_radius": (U, "the planner's turn circles (0 turns in place)"),
    "lidar.step_deg": ("deg", "angular step between beams; must divide 360"),
    "lidar.min_range": (U, "shortest range the LIDAR reports"),
    "lidar.max_range": (U, "longest range the LIDAR reports"),
    "lidar.noise_frac": ("fraction", "range noise standard deviation as a fraction of range"),
    "lidar.resolution": (U, "range quantisation step (0 = none)"),
    "lidar.dropout": ("probability", "chance that a return is lost"),
    "lidar.rate_hz": ("Hz", "sweeps per second (a re-scan takes 1/rate_hz s)"),
    "formation.shape": (
        "",
        "goal shape: polygon, circle (the polygon around the leader), line, column, wedge, "
        "grid or points",
    ),
    "formation.radius": (U, "polygon and circle: circumradius; null = automatic"),
    "formation.rotation_deg": (
        "deg",
        "polygon: angle of the first vertex; other shapes: the formation's direction",
    ),
    "formation.centre": (U, "[x, y] of the centre; null = the leader's position"),
    "formation.fit": ("", "a formation leaving the arena: refuse, or shift it inside"),
    "formation.spacing": (
        U,
        "distance between neighbouring followers; null = 2.5 robot diameters "
        "(the polygon: its side when no radius is given)",
    ),
    "formation.rotation": (
        "",
        "fixed (rotation_deg) or best (the cheapest of 72 rotations for the method)",
    ),
    "formation.points": (
        U,
        "shape points: [[x, y], ...] relative to the centre, one per follower",
    ),
    "motion.dt": ("s", "integration tick"),
    "motion.supervision_interval": ("s", "how often the leader checks every pose"),
    "motion.safety_margin": (U, "a follower waits rather than come closer than 2r + margin"),
    "motion.goal_tolerance": (U, "how close to its vertex a follower must end"),
    "motion.time_limit": ("s", "a run still going then has failed"),
    "motion.max_corrections": (
        "count",
        "open loop: re-scan and correction rounds after the first move",
    ),
    "motion.guidance": ("", "closed-loop (re-localise and steer at every sweep) or open-loop"),
    "motion.lookahead": (U, "pure-pursuit distance along the path"),
    "motion.replan_distance": (U, "a follower further than this off its path is re-planned"),
    "motion.arrival_sigma": (
        "sigma",
        "arrived when the estimate plus this many standard deviations (major axis) is "
        "within the goal tolerance; 0: the estimate alone",
    ),
    "motion.path": (
        "",
        "continuous (steer along the planned arcs and lines) or raster (through the points "
        "of the path's DDA raster, eqs. 26-36)",
    ),
    "localization.mode": ("", "leader (sightings involving the leader) or cooperative (all)"),
    "localization.follower_range": (
        U,
        "a follower's hits on other followers farther than this are left out of the joint "
        "update (far hits pin the heading hard and match least surely); at least "
        "lidar.max_range: all used",
    ),
    "localization.matrix": (
        "",
        "estimator paper only: leader (the leader's sightings place each follower) or paper "
        "(A from every follower's scan: a follower the leader does not see is placed "
        "through one that sees it)",
    ),
    "localization.radius": (
        "",
        "estimator paper only: the radius eqs. 20-21 add, known (robot.radius) or estimated "
        "by eq. 19 from the leader's first sweep",
    ),
    "localization.d": (
        "",
        "estimator paper only: d in eqs. 20-21, range (the chosen beam's range to its hit, "
        "d + r reaches the centre) or centre (as the paper defines it: r too far)",
    ),
    "comms.delay_s": (
        "s",
        "Wi-Fi delay of every message: followers' scans to the leader, the leader's wheel "
        "commands to the followers (0: at once)",
    ),
    "comms.loss": (
        "probability",
        "chance that one message (a follower's scan of a sweep, one tick's command) is lost; "
        "in [0, 1)",
    ),
    "robot.odometry_noise.travel": (
        "unit^0.5",
        "wheel slip: sd of a wheel's distance error after 1 unit, growing as sqrt(distance)",
    ),
    "robot.odometry_noise.turn": (
        "rad^0.5",
        "extra heading error: sd after turning 1 rad, growing as sqrt(angle)",
    ),
    "obstacles": (
        "",
        "obstacles the LIDAR sees and the paths avoid: circles, simple polygons, segments",
    ),
    "obstacles.type": ("", "circle, polygon or segment"),
    "obstacles.x": (U, "circle: centre, x"),
    "obstacles.y": (U, "circle: centre, y"),
    "obstacles.r": (U, "circle: radius"),
    "obstacles.points": (U, "polygon: [[x, y], ...], at least 3, edges not crossing"),
    "obstacles.a": (U, "segment: [x, y] of one end"),
    "obstacles.b": (U, "segment: [x, y] of the other end"),
    "estimator": ("", "disc centre from the returns: fit (circle fit) or paper (eqs. 16-21)"),
    "method": ("", "assignment method: a built-in one or a registered plugin's name"),
    "solver": ("", "heap (exhaustive, the paper's) or exact (polynomial)"),
    "seed": ("", "the sensor-noise seed"),
    "name": ("", "a title for the scenario"),
    "profile": ("", "polyform (ours) or paper: its values stand in for the defaults"),
    # ---- metrics (report "metrics", experiment CSV columns)
    "success": ("", "every follower at its vertex, no collision, within the time limit"),
    "failure": ("text", "why not, in words; empty on success"),
    "completion_time": ("s", "the last follower's arrival (the run's end when it failed)"),
    "total_path_length": (U, "distance travelled by all followers"),
    "collisions": ("count", "contacts between discs, counted once per contact"),
    "min_separation": (U, "smallest centre-to-centre distance between any two robots"),
    "waits": ("count", "times a follower was told to wait"),
    "efficiency": ("%", "100 x ideal_time / completion_time; 0 when the run failed"),
    "ideal_time": ("s", "straight-line minimum-time bound at top speed"),
    "localised": ("count", "followers the leader found"),
    "localisation_error_mean": (U, "mean position error of the first estimates"),
    "localisation_error_max": (U, "largest position error of the first estimates"),
    "heading_error_mean": ("deg", "mean heading error of the first estimates"),
    "sum_cost": (U, "the chosen assignment's sum of distances (eq. 24)"),
    "max_cost": (U, "the chosen assignment's largest distance (eq. 37)"),
    "localisation_error_p95": (U, "95th percentile position error of the first estimates"),
    "arrival_error_mean": (U, "mean error of the leader's final estimates"),
    "arrival_error_p95": (U, "95th percentile error of the leader's final estimates"),
    "believed_arrived": ("count", "followers the leader is sure are within tolerance"),
    "truly_arrived": ("count", "followers truly within tolerance at the end"),
    "sweeps": ("count", "LIDAR sweeps taken, the first one included"),
    "replans": ("count", "re-plans of all followers"),
    "obstacle_contacts": (
        "count",
        "contacts between a robot's disc and an obstacle, counted once per contact",
    ),
    # ---- report
    "report.method": ("", "the method that ran"),
    "report.solver": ("", "heap or exact; empty for the baselines, which use none"),
    "report.seed": ("", "the scenario's sensor-noise seed"),
    "report.goals": (U, "[[x, y], ...]: the formation's vertices"),
    "report.cost_matrix": (U, "C[i][g]: follower i+1 to vertex g, from the estimates (eq. 22)"),
    "assignment.goal_of": ("index", "the vertex of each follower"),
    "assignment.objective": ("", "sum, max, or empty for the baselines"),
    "assignment.candidates_evaluated": ("count", "permutations scanned (n! for Heap)"),
    "assignment.order": ("index", "the movement order when followers move one by one"),
    "localization.A": (U, "A[i][j]: distance of robot j as robot i measured it (eq. 10)"),
    "localization.B": ("rad", "B[i][j]: bearing of robot j in robot i's frame (eq. 11)"),
    "follower.robot": ("index", "robot index (1..N; 0 is the leader)"),
    "follower.name": ("", "F1, F2, ..."),
    "follower.true_pose": ("unit, unit, rad", "[x, y, theta] at the start"),
    "follower.estimated_pose": ("unit, unit, rad", "the leader's first estimate; null if lost"),
    "follower.goal_index": ("index", "its vertex"),
    "follower.goal": (U, "[x, y] of its vertex"),
    "follower.path_length": (U, "distance it travelled"),
    "follower.arrival_time": ("s", "when it arrived; null if never"),
    "follower.waits": ("count", "times it was told to wait"),
    "follower.final_pose": ("unit, unit, rad", "[x, y, theta] at the end"),
    "follower.final_estimate": ("unit, unit, rad", "the leader's last estimate; null if lost"),
    "follower.final_covariance": (
        "unit^2, unit rad, rad^2",
        "3 x 3 covariance of that estimate over (x, y, theta); null if lost",
    ),
    "follower.state": ("", "moving, waiting, replanning, settling, arrived or lost, at the end"),
    "follower.replans": ("count", "times it was re-planned"),
    "event.t": ("s", "when"),
    "event.kind": (
        "",
        "wait, resume, replan, collision, arrival, failure, found (a follower not "
        "identified at the start, identified while the others drive), lost (a "
        "follower's estimate fell on another's disc: it stops and is looked for again), "
        "capt, formation or obstacle (a robot's disc began to overlap an obstacle)",
    ),
    "event.robot": ("index", "the robot it concerns"),
    "event.other": ("index", "the other robot, if any"),
    "event.detail": ("text", "what happened, in words"),
    # ---- CSV files
    "trajectory.t": ("s", "time, an exact multiple of motion.dt (rounded to the tick)"),
    "trajectory.robot": ("index", "robot index (0 is the leader)"),
    "trajectory.x": (U, "position, x"),
    "trajectory.y": (U, "position, y"),
    "trajectory.theta": ("rad", "heading, anticlockwise from +x"),
    "experiment.trial": ("index", "trial number within its configuration"),
    "experiment.seed": ("", "the trial's layout seed"),
}


def describe(key: str) -> dict[str, str]:
    """The JSON Schema ``description`` of field ``key`` (`FIELDS`), its unit in brackets."""
    unit, text = FIELDS[key]
    return {"description": f"{text} [{unit}]" if unit else text}


def _leaf(hint: Any, nullable_numbers: bool) -> dict[str, Any]:
    if hint is bool:
        return {"type": "boolean"}
    if hint is int:
        return {"type": "integer"}
    if hint is float:
        return {"type": ["number", "null"]} if nullable_numbers else {"type": "number"}
    if hint is str:
        return {"type": "string"}
    raise TypeError(f"no schema for {hint!r}")


def _type(hint: Any, path: str, nullable_numbers: bool) -> dict[str, Any]:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        inner = [a for a in args if a is not type(None)]
        if len(inner) > 1:  # the obstacle shapes, told apart by their "type"
            return {"oneOf": [_type(a, path, nullable_numbers) for a in inner]}
        return {"anyOf": [_type(inner[0], path, nullable_numbers), {"type": "null"}]}
    if isinstance(hint, type) and is_dataclass(hint):
        return {"$ref": f"#/$defs/{hint.__name__}"}
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return {"type": "array", "items": _type(args[0], path, nullable_numbers)}
        items = [_type(a, path, nullable_numbers) for a in args]
        return {
            "type": "array",
            "prefixItems": items,
            "minItems": len(items),
            "maxItems": len(items),
        }
    return _leaf(hint, nullable_numbers)


CHOICES = {
    "estimator": scenario.ESTIMATORS,
    "solver": scenario.SOLVERS,
    "profile": scenario.PROFILES,
    "motion.guidance": scenario.GUIDANCES,
    "localization.mode": scenario.LOCALIZATION_MODES,
    "localization.matrix": scenario.MATRICES,
    "localization.radius": scenario.RADII,
    "localization.d": scenario.D_READINGS,
    "motion.path": scenario.PATHS,
    "formation.shape": scenario.SHAPES,
    "formation.fit": scenario.FITS,
    "formation.rotation": scenario.ROTATIONS,
}


def _object(
    cls: type,
    prefix: str,
    *,
    nullable_numbers: bool,
    defaults: bool,
    required_all: bool = False,
    skip: tuple[str, ...] = (),
) -> dict[str, Any]:
    hints = typing.get_type_hints(cls)
    props: dict[str, Any] = {}
    required = []
    for f in fields(cls):
        if f.name in skip:
            continue
        key = f"{prefix}.{f.name}" if prefix else f.name
        spec = _type(hints[f.name], key, nullable_numbers)
        spec.update(describe(key) if key in FIELDS else {})
        choices = CHOICES.get(key)
        if choices:
            spec["enum"] = list(choices)
        if defaults and f.default is not MISSING and not isinstance(f.default, tuple):
            spec["default"] = f.default
        props[f.name] = spec
        if required_all or (f.default is MISSING and f.default_factory is MISSING):
            required.append(f.name)
    out: dict[str, Any] = {"type": "object", "properties": props, "additionalProperties": False}
    if required:
        out["required"] = required
    if cls.__doc__:
        out["title"] = cls.__doc__.strip().splitlines()[0]
    return out


def _dataclass_args(hint: Any) -> list[type]:
    """The dataclasses a field's type refers to (through Optional and tuples)."""
    if isinstance(hint, type) and is_dataclass(hint):
        return [hint]
    return [c for a in typing.get_args(hint) for c in _dataclass_args(a)]


def scenario_parts() -> dict[type, str]:
    """Every dataclass inside `Scenario`, however deep, with its dotted path in the file
    (``Pose`` is ``pose``: the leader and every follower)."""
    out: dict[type, str] = {scenario.Pose: "pose"}

    def walk(cls: type, prefix: str) -> None:
        hints = typing.get_type_hints(cls)
        for f in fields(cls):
            for part in _dataclass_args(hints[f.name]):
                if part not in out:
                    out[part] = f"{prefix}.{f.name}" if prefix else f.name
                    walk(part, out[part])

    walk(scenario.Scenario, "")
    return out


def scenario_field_names() -> list[str]:
    """The dotted names of every leaf field of a scenario file, in file order."""
    names: list[str] = []

    def walk(cls: type, prefix: str) -> None:
        hints = typing.get_type_hints(cls)
        for f in fields(cls):
            key = f"{prefix}.{f.name}" if prefix else f.name
            parts = _dataclass_args(hints[f.name])
            if parts and parts[0] is not scenario.Pose:
                if typing.get_origin(hints[f.name]) is tuple:
                    names.append(key)  # a list of parts: the list, then its items' fields
                for part in parts:
                    walk(part, key)
                names[:] = list(dict.fromkeys(names))  # the obstacle shapes share "type"
            else:
                names.append(key)

    walk(scenario.Pose, "pose")
    walk(scenario.Scenario, "")
    return names


def scenario_schema() -> dict[str, Any]:
    """The schema of a scenario file (the format of `polyform_gui.core.scenario`)."""
    defs: dict[str, Any] = {}
    for cls, prefix in scenario_parts().items():
        defs[cls.__name__] = _object(cls, prefix, nullable_numbers=False, defaults=True)
    body = _object(scenario.Scenario, "", nullable_numbers=False, defaults=True)
    props = {
        "format": {"const": scenario.FORMAT},
        "version": {"const": scenario.VERSION},
        **body["properties"],
    }
    props["followers"]["minItems"] = 1
    for name in ("leader", "followers", "obstacles"):
        props[name].update(describe(name))
    for kind, cls in scenario.OBSTACLE_TYPES.items():
        shape = defs[cls.__name__]
        shape["properties"]["type"] = {"const": kind, **describe("obstacles.type")}
        shape["required"] = ["type", *shape.get("required", [])]
    return {
        "$schema": DRAFT,
        "$id": BASE_ID + "scenario.schema.json",
        "title": "Polyform scenario",
        "description": "A leader, its followers and every setting a run needs. Lengths in "
        "arena units (1 unit = 1 cm), times in seconds, theta in radians anticlockwise "
        "from +x, *_deg fields in degrees.",
        "type": "object",
        "properties": props,
        "required": ["format", "version", "followers"],
        "additionalProperties": False,
        "$defs": defs,
    }


def _numbers(rank: int, key: str) -> dict[str, Any]:
    """An array of numbers (``rank`` 1) or of rows of numbers (2); null where missing."""
    spec: dict[str, Any] = {"type": ["number", "null"]}
    for _ in range(rank):
        spec = {"type": "array", "items": spec}
    return {**spec, **describe(key)}


def report_schema() -> dict[str, Any]:
    """The schema of `polyform_gui.core.report.report_json` (``polyform run --json``)."""
    from .assignment import Assignment

    metrics = _object(Metrics, "", nullable_numbers=True, defaults=False, required_all=True)
    follower = _object(
        FollowerResult, "follower", nullable_numbers=True, defaults=False, required_all=True
    )
    follower["properties"] = {
        "robot": follower["properties"]["robot"],
        "name": {"type": "string", **describe("follower.name")},
        **{k: v for k, v in follower["properties"].items() if k != "robot"},
    }
    follower["required"] = list(follower["properties"])
    event = _object(Event, "event", nullable_numbers=True, defaults=False, required_all=True)
    event["properties"]["kind"]["enum"] = list(_event_kinds())
    assignment = _object(
        Assignment,
        "assignment",
        nullable_numbers=True,
        defaults=False,
        required_all=True,
        skip=("goal_of", "order", "method"),
    )
    ints = {"type": "array", "items": {"type": "integer", "minimum": 0}}
    assignment["properties"] = {
        "goal_of": {**ints, **describe("assignment.goal_of")},
        **assignment["properties"],
        "order": {"anyOf": [ints, {"type": "null"}], **describe("assignment.order")},
    }
    assignment["required"] = list(assignment["properties"])
    scen = scenario_schema()
    defs = dict(scen.pop("$defs"))
    for name in ("$schema", "$id"):
        scen.pop(name)
    defs.update(Scenario=scen, Metrics=metrics, Follower=follower, Event=event)
    defs["Assignment"] = assignment
    props: dict[str, Any] = {
        "format": {"const": report.REPORT_FORMAT},
        "version": {"const": report.REPORT_VERSION},
        "method": {"type": "string", **describe("report.method")},
        "solver": {"type": "string", **describe("report.solver")},
        "seed": {"type": "integer", **describe("report.seed")},
        "scenario": {"$ref": "#/$defs/Scenario"},
        "goals": _numbers(2, "report.goals"),
        "cost_matrix": _numbers(2, "report.cost_matrix"),
        "assignment": {"$ref": "#/$defs/Assignment"},
        "localization": {
            "type": "object",
            "properties": {
                "A": _numbers(2, "localization.A"),
                "B": _numbers(2, "localization.B"),
            },
            "required": ["A", "B"],
            "additionalProperties": False,
        },
        "followers": {"type": "array", "items": {"$ref": "#/$defs/Follower"}},
        "events": {"type": "array", "items": {"$ref": "#/$defs/Event"}},
        "metrics": {"$ref": "#/$defs/Metrics"},
    }
    return {
        "$schema": DRAFT,
        "$id": BASE_ID + "report.schema.json",
        "title": "Polyform run report",
        "description": "One run, from the scans to the metrics (polyform run --json). Missing "
        "numbers (never arrived, not localised, unseen) are null.",
        "type": "object",
        "properties": props,
        "required": list(props),
        "additionalProperties": False,
        "$defs": defs,
    }


def _event_kinds() -> tuple[str, ...]:
    from .run import EVENT_KINDS

    return EVENT_KINDS


SCHEMAS = {"scenario.schema.json": scenario_schema, "report.schema.json": report_schema}


def schema_text(name: str) -> str:
    """Schema ``name`` (a key of `SCHEMAS`) as indented JSON text ending in a newline."""
    return json.dumps(SCHEMAS[name](), indent=2, ensure_ascii=False) + "\n"


def load_schema(name: str) -> dict[str, Any]:
    """A shipped schema (``"scenario"`` or ``"report"``), read through importlib.resources."""
    from importlib import resources

    file = resources.files("polyform_gui").joinpath("schemas", f"{name}.schema.json")
    out: dict[str, Any] = json.loads(file.read_text(encoding="utf-8"))
    return out


# --------------------------------------------------------------------------- the data dictionary


def _rows(keys: list[str], strip: str = "") -> list[str]:
    out = []
    for key in keys:
        unit, text = FIELDS[key]
        name = key[len(strip) :] if strip and key.startswith(strip) else key
        out.append(f"| `{name}` | {unit or '—'} | {text} |")
    return out


def data_dictionary() -> str:
    """docs/data-dictionary.md: every field of the files Polyform writes, with its unit."""
    from .experiments import KEY_COLUMNS, METRIC_COLUMNS

    head = "| field | unit | meaning |\n|---|---|---|"
    scen = [k for k in scenario_field_names() if k in FIELDS]
    in_scenario = set(scen)
    parts = [
        "# Data dictionary",
        "",
        "Every field of the files Polyform reads and writes, with its unit. Generated by",
        "`python -m polyform_gui.core.schemas` from the same table as the JSON Schemas",
        "(`polyform_gui/schemas/*.schema.json`, which carry the units in their",
        "descriptions); a test fails when this file is out of date.",
        "",
        "`unit` is the arena length unit: 1 unit = 1 cm, the paper's pixel. Angles named",
        "`theta` are radians anticlockwise from +x; fields ending in `_deg` are degrees.",
        "Missing numbers are `null` in JSON and empty cells in CSV. Text columns",
        '(`failure`, `method`, ...) are text even when empty: `failure` is `""` on',
        "success. pandas reads an all-empty column as float, so read an experiment with",
        "`polyform_gui.api.read_experiment(path)` (fixed dtypes), or with",
        '`pandas.read_csv(path, dtype={"failure": "string"}, keep_default_na=False)`.',
        "",
        "## Scenario file (`scenario.schema.json`)",
        "",
        "`pose` is any `{x, y, theta}`: the leader and each follower.",
        "",
        head,
        *_rows(scen),
        "",
        "## Metrics: the report's `metrics` and the experiment CSV's columns",
        "",
        head,
        *_rows(list(METRIC_COLUMNS)),
        "",
        "## Experiment CSV (`polyform experiment --out`)",
        "",
        "The grid's fields in grid order (their units as in the scenario file; `robots` is",
        "the number of followers, `spread` the side of the random square in units), then:",
        "",
        head,
        *_rows([f"experiment.{c}" for c in KEY_COLUMNS], "experiment."),
        "",
        "then every metric above.",
        "",
        "## Report (`report.schema.json`, `polyform run --json`)",
        "",
        head,
        *_rows([k for k in FIELDS if k.split(".")[0] in _REPORT and k not in in_scenario]),
        "",
        "## Trajectory CSV (`polyform run --trajectory`)",
        "",
        head,
        *_rows([f"trajectory.{c}" for c in report.TRAJECTORY_COLUMNS], "trajectory."),
        "",
        "## Followers CSV (`polyform run --followers`)",
        "",
        "`"
        + ",".join(report.FOLLOWER_COLUMNS)
        + "`: the report's follower fields flattened (`true_x, true_y, true_theta` ...;"
        " `est_error` is the estimate's position error in units).",
        "",
    ]
    return "\n".join(parts)


_REPORT = ("report", "assignment", "localization", "follower", "event")


def generated_files() -> dict[Path, str]:
    """Every generated file (the schemas and the data dictionary page) and its text."""
    out = {SCHEMA_DIR / name: schema_text(name) for name in SCHEMAS}
    out[DOC_PATH] = data_dictionary()
    return out


def main(argv: list[str] | None = None) -> int:
    """Write the generated files, or with ``--check`` only compare them.

    Returns 1 when ``--check`` finds a file out of date (naming it), else 0.
    """
    parser = argparse.ArgumentParser(description="write or check the schemas and data dictionary")
    parser.add_argument("--check", action="store_true", help="exit 1 if a file is out of date")
    args = parser.parse_args(argv)
    stale = []
    for path, text in generated_files().items():
        current = path.read_text(encoding="utf-8") if path.exists() else None
        if current == text:
            continue
        stale.append(path)
        if not args.check:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
    for path in stale:
        print(f"{'out of date' if args.check else 'wrote'}: {path.name}")
    return 1 if args.check and stale else 0


if __name__ == "__main__":
    sys.exit(main())
