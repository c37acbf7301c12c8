"""The bad-input corpus: every case is refused with exit code 2 and one line that names the
field, file or path, and every file that was there before is byte-identical afterwards
(nothing is created, replaced or removed).

The cases run in this process (``cli.main`` and ``app.main``), in a fresh folder holding a
few "victim" files that a careless refusal would clobber. Cases are plain rows of
``CASES``: ``(id, command line, expected words, setup)``; ``{dir}`` in an argument is the
case's folder.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import pytest

from polyform_gui import cli
from polyform_gui.core import scenario as sc
from polyform_gui.ui import app

# --------------------------------------------------------------------------- fixtures

DEFAULT = sc.to_dict(sc.default_scenario())
VICTIMS = {
    "out.json": b'{"keep": "me"}\n',
    "out.csv": b"keep,me\n1,2\n",
    "t.csv": b"t,robot\n",
    "shot.png": b"not really a png, but keep it\n",
}


def _scenario_with(path: str, value_json: str) -> str:
    """The default scenario's JSON with the field at dotted ``path`` set to raw JSON."""
    data = json.loads(json.dumps(DEFAULT))
    marker = "__MARK__"
    node = data
    keys = path.split(".")
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = marker
    else:
        node[last] = marker
    return json.dumps(data, indent=1).replace(f'"{marker}"', value_json)


def _write(name: str, text: str | bytes) -> Callable[[Path], None]:
    def setup(d: Path) -> None:
        p = d / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text, encoding="utf-8")

    return setup


def _setups(*fns: Callable[[Path], None]) -> Callable[[Path], None]:
    def setup(d: Path) -> None:
        for f in fns:
            f(d)

    return setup


def _none(d: Path) -> None:
    pass


# --------------------------------------------------------------------------- the table

CASES: list[tuple[str, list[str], list[str], Callable[[Path], None]]] = []


def case(
    cid: str, argv: list[str], words: list[str], setup: Callable[[Path], None] = _none
) -> None:
    CASES.append((cid, argv, words, setup))


# 1. Every numeric field of a scenario file, given the wrong kind of value.
NUMERIC = [
    "leader.x",
    "leader.y",
    "leader.theta",
    "followers.0.x",
    "followers.2.theta",
    "arena.width",
    "arena.height",
    "robot.radius",
    "robot.wheel_radius",
    "robot.axle_length",
    "robot.max_wheel_speed",
    "robot.turn_radius",
    "lidar.step_deg",
    "lidar.min_range",
    "lidar.max_range",
    "lidar.noise_frac",
    "lidar.resolution",
    "lidar.dropout",
    "lidar.rate_hz",
    "formation.rotation_deg",
    "motion.dt",
    "motion.supervision_interval",
    "motion.safety_margin",
    "motion.goal_tolerance",
    "motion.time_limit",
    "motion.max_corrections",
    "seed",
]
BAD_KINDS = [
    ("bool", "true", "must be"),
    ("string", '"5"', "must be"),
    ("overflow", "1e999", "finite"),
    ("hugeint", "1" + "0" * 400, "too large"),
    ("null", "null", "is required"),
]


def _shown(path: str) -> str:
    # followers.0.x is reported as followers[0].x
    parts = path.split(".")
    out = parts[0]
    for p in parts[1:]:
        out += f"[{p}]" if p.isdigit() else f".{p}"
    return out


for field in NUMERIC:
    for kind, raw, why in BAD_KINDS:
        if field in ("seed", "motion.max_corrections") and kind == "overflow":
            why = "must be a whole number"
        case(
            f"file-{field}-{kind}",
            ["run", "{dir}/bad.json"],
            ["bad.json", _shown(field), why],
            _write("bad.json", _scenario_with(field, raw)),
        )

# 2. Values of the right kind outside their documented range.
RANGES = [
    ("lidar.step_deg", "1e-9", "at least 0.1"),
    ("lidar.step_deg", "7", "must divide 360"),
    ("lidar.step_deg", "0", "positive"),
    ("lidar.step_deg", "-1", "positive"),
    ("lidar.max_range", "1e9", "at most"),
    ("lidar.max_range", "10", "must exceed"),
    ("lidar.min_range", "-1", "non-negative"),
    ("lidar.noise_frac", "-0.1", "non-negative"),
    ("lidar.noise_frac", "5", "at most 1"),
    ("lidar.dropout", "1", "[0, 1)"),
    ("lidar.rate_hz", "0", "0.1..1000"),
    ("lidar.rate_hz", "1e-9", "0.1..1000"),
    ("lidar.rate_hz", "1e9", "0.1..1000"),
    ("lidar.resolution", "-1", "non-negative"),
    ("motion.dt", "1e-9", "ticks"),
    ("motion.dt", "0", "positive"),
    ("motion.time_limit", "1e12", "at most"),
    ("motion.max_corrections", "101", "0..100"),
    ("motion.max_corrections", "-1", "0..100"),
    ("motion.safety_margin", "-2", "non-negative"),
    ("arena.width", "1e9", "at most"),
    ("arena.width", "0", "positive"),
    ("arena.height", "-500", "positive"),
    ("robot.radius", "0", "positive"),
    ("robot.radius", "1e9", "at most"),
    ("robot.max_wheel_speed", "1e12", "at most"),
    ("robot.turn_radius", "-1", "non-negative"),
    ("seed", "-1", "0..2**63-1"),
    ("seed", str(2**64), "0..2**63-1"),
    ("formation.radius", "-5", "positive"),
    ("formation.radius", "1e9", "at most"),
    ("formation.shape", '"star"', "polygon"),
    ("formation.fit", '"squeeze"', "refuse, shift"),
    ("formation.centre", "[1]", "list of 2"),
    ("formation.centre", "[1e999, 2]", "finite"),
    ("followers.0.x", "5000", "outside the arena"),
    ("followers.1", '{"x": 175.7, "y": 172.7}', "overlaps"),
    ("method", '"fastest"', "least-power"),
    ("solver", '"magic"', "heap, exact"),
    ("estimator", '"guess"', "fit, paper"),
    ("name", '"' + "n" * 500 + '"', "at most 200"),
    ("version", "true", "unsupported"),
    ("version", "2", "unsupported"),
    ("format", '"something-else"', "polyform-scenario"),
    ("followers", "[]", "at least 1"),
    ("followers", "{}", "must be a list"),
    ("leader", "[1, 2]", "must be an object"),
]
for k, (field, raw, why) in enumerate(RANGES):
    case(
        f"range-{k}-{field}",
        ["run", "{dir}/bad.json"],
        ["bad.json", _shown(field), why],
        _write("bad.json", _scenario_with(field, raw)),
    )

# 2b. Obstacles: each malformed one is named by its index and field.
OBSTACLES = [
    ("nan-r", '[{"type": "circle", "x": 400, "y": 400, "r": 1e999}]', "obstacles[0].r", "finite"),
    (
        "negative-r",
        '[{"type": "circle", "x": 400, "y": 400, "r": -3}]',
        "obstacles[0].r",
        "positive",
    ),
    ("zero-r", '[{"type": "circle", "x": 400, "y": 400, "r": 0}]', "obstacles[0].r", "positive"),
    ("string-x", '[{"type": "circle", "x": "4", "y": 400, "r": 3}]', "obstacles[0].x", "number"),
    ("outside", '[{"type": "circle", "x": 495, "y": 400, "r": 20}]', "obstacles[0].x", "outside"),
    (
        "on-robot",
        '[{"type": "circle", "x": 180, "y": 175, "r": 8}]',
        "obstacles[0]",
        "followers[0]",
    ),
    (
        "on-leader",
        '[{"type": "segment", "a": [280, 278], "b": [300, 278]}]',
        "obstacles[0]",
        "leader",
    ),
    ("unknown-type", '[{"type": "star", "x": 1, "y": 1}]', "obstacles[0].type", "circle, polygon"),
    ("no-type", '[{"x": 400, "y": 400, "r": 3}]', "obstacles[0].type", "missing"),
    (
        "extra-field",
        '[{"type": "circle", "x": 400, "y": 400, "r": 3, "h": 1}]',
        "obstacles[0].h",
        "known",
    ),
    ("not-object", "[[400, 400, 3]]", "obstacles[0]", "object"),
    ("not-list", '{"type": "circle"}', "obstacles", "list"),
    (
        "two-points",
        '[{"type": "polygon", "points": [[400, 400], [450, 450]]}]',
        "obstacles[0].points",
        "at least 3",
    ),
    (
        "bowtie",
        '[{"type": "polygon", "points": [[400, 400], [450, 450], [450, 400], [400, 450]]}]',
        "obstacles[0].points",
        "not simple",
    ),
    (
        "point-arity",
        '[{"type": "polygon", "points": [[400, 400], [450, 450, 1], [450, 400]]}]',
        "obstacles[0].points[1]",
        "list of 2",
    ),
    (
        "segment-arity",
        '[{"type": "segment", "a": [400], "b": [450, 450]}]',
        "obstacles[0].a",
        "list of 2",
    ),
    (
        "segment-point",
        '[{"type": "segment", "a": [400, 400], "b": [400, 400]}]',
        "obstacles[0].b",
        "same point",
    ),
    (
        "segment-outside",
        '[{"type": "segment", "a": [400, 400], "b": [400, 600]}]',
        "obstacles[0].b",
        "outside the arena",
    ),
    (
        "second-bad",
        '[{"type": "circle", "x": 400, "y": 400, "r": 3}, {"type": "circle", "x": 60, "y": 60}]',
        "obstacles[1].r",
        "missing",
    ),
]
for name, raw, field, why in OBSTACLES:
    case(
        f"obstacle-{name}",
        ["run", "{dir}/bad.json"],
        ["bad.json", field, why],
        _write("bad.json", _scenario_with("obstacles", raw)),
    )
_WITH_CIRCLE = replace(sc.default_scenario(), obstacles=(sc.CircleObstacle(400.0, 400.0, 3.0),))
case(
    "obstacle-nan-toml",
    ["run", "{dir}/bad.toml"],
    ["bad.toml", "obstacles[0].r", "finite", "nan"],
    _write("bad.toml", sc.dumps(_WITH_CIRCLE, "toml").replace("r = 3.0", "r = nan")),
)
case(
    "obstacle-nan-yaml",
    ["run", "{dir}/bad.yaml"],
    ["bad.yaml", "obstacles[0].x", "finite", "nan"],
    _write("bad.yaml", sc.dumps(_WITH_CIRCLE, "yaml").replace("x: 400.0", "x: .nan")),
)
case("obstacle-count-negative", ["run", "--obstacles", "-1"], ["--obstacles", "0..500"])
case("obstacle-count-word", ["run", "--obstacles", "many"], ["--obstacles", "whole number"])
case(
    "obstacle-count-grid",
    ["experiment", "--robots", "3", "--obstacles", "2,x", "--out", "{dir}/o.csv"],
    ["--obstacles", "x"],
)
case(
    "obstacle-count-too-many",
    ["experiment", "--robots", "3", "--obstacles", "9999", "--out", "{dir}/o.csv"],
    ["obstacles", "9999"],
)
case(
    "obstacle-on-vertex",
    ["run", "{dir}/bad.json"],
    ["formation: vertex 1", "obstacles[0]"],
    _write(
        "bad.json",
        _scenario_with("obstacles", '[{"type": "circle", "x": 350, "y": 280, "r": 10}]'),
    ),
)

# 3. Files that are not scenarios at all.
many = [{"x": 20.0 + 25 * (i % 19), "y": 20.0 + 25 * (i // 19), "theta": 0} for i in range(501)]
STRUCTURE = [
    ("deep", "[" * 100_000 + "]" * 100_000, "nested deeper"),
    ("big", " " * 1_100_000 + "{}", "too large"),
    ("notjson", "{not json", "not valid JSON"),
    ("empty", "", "not valid JSON"),
    ("array", "[1, 2]", "must be a JSON object"),
    ("nan", json.dumps(DEFAULT).replace('"seed": 0', '"seed": NaN'), "seed: "),
    ("infinity", json.dumps(DEFAULT).replace('"seed": 0', '"seed": -Infinity'), "seed: "),
    ("unknown", json.dumps({**DEFAULT, "colour": "red"}), "colour"),
    (
        "nofollowers",
        json.dumps({k: v for k, v in DEFAULT.items() if k != "followers"}),
        "followers",
    ),
    ("seed5000", json.dumps(DEFAULT).replace('"seed": 0', '"seed": ' + "7" * 5000), "seed"),
    ("toomany", json.dumps({**DEFAULT, "followers": many}), "at most 500"),
]
for name, text, why in STRUCTURE:
    case(f"struct-{name}", ["run", "{dir}/bad.json"], ["bad.json", why], _write("bad.json", text))
case(
    "struct-latin1",
    ["run", "{dir}/bad.json"],
    ["bad.json", "not UTF-8"],
    _write("bad.json", json.dumps(DEFAULT).replace("five", "f\u00e9").encode("latin-1")),
)
case("struct-missing", ["run", "{dir}/nothere.json"], ["nothere.json", "cannot read"])
case(
    "struct-folder",
    ["run", "{dir}/adir.json"],
    ["adir.json", "folder"],
    lambda d: (d / "adir.json").mkdir(),
)
TOML = sc.dumps(sc.default_scenario(), "toml")
YAML = sc.dumps(sc.default_scenario(), "yaml")
TEXT_FORMATS = [
    ("toml-syntax", "bad.toml", "seed = \n", "not valid TOML"),
    ("toml-step", "bad.toml", TOML.replace("step_deg = 1.0", "step_deg = 7.0"), "lidar.step_deg"),
    ("toml-bool", "bad.toml", TOML.replace("width = 500.0", "width = true"), "arena.width"),
    ("toml-inf", "bad.toml", TOML.replace("width = 500.0", "width = inf"), "finite"),
    ("toml-seed", "bad.toml", TOML.replace("seed = 0", "seed = " + "9" * 5000), "digits"),
    ("toml-unknown", "bad.toml", TOML + "\n[extra]\na = 1\n", "extra"),
    ("toml-date", "bad.toml", TOML.replace("seed = 0", "seed = 1979-05-27"), "seed"),
    ("yaml-syntax", "bad.yaml", "a: [1\n", "not valid YAML"),
    ("yaml-alias", "bad.yaml", "x: &a [1]\ny: *a\n", "aliases"),
    ("yaml-yes", "bad.yml", YAML.replace("seed: 0", "seed: yes"), "seed"),
    ("yaml-dt", "bad.yaml", YAML.replace("dt: 0.05", "dt: 1.0e-9"), "motion.dt"),
    ("yaml-deep", "bad.yaml", "a: " + "[" * 5000 + "]" * 5000, "nested deeper"),
    ("yaml-nan", "bad.yaml", YAML.replace("width: 500.0", "width: .nan"), "finite"),
    ("yaml-list", "bad.yaml", "- 1\n- 2\n", "must be a JSON object"),
    # Only numbers are checked for length: the field a long one is given is named.
    (
        "toml-width-huge",
        "bad.toml",
        TOML.replace("width = 500.0", "width = 1" + "0" * 59),
        "arena.width",
    ),
    ("yaml-seed-45", "bad.yaml", YAML.replace("seed: 0", "seed: " + "4" * 45), "seed"),
    ("yaml-seed-5000", "bad.yaml", YAML.replace("seed: 0", "seed: " + "4" * 5000), "digits"),
    (
        "toml-seed-underscores",
        "bad.toml",
        TOML.replace("seed = 0", "seed = 1" + "_000" * 20),
        "seed",
    ),
]
for cid, name, text, why in TEXT_FORMATS:
    case(f"format-{cid}", ["run", f"{{dir}}/{name}"], [name, why], _write(name, text))


def _ringed_text(rotation: str) -> str:
    """Five followers whose polygon (radius 60 round the leader) eight discs of radius 25,
    60 from the leader, ring all round: no rotation keeps every vertex clear."""
    import math

    from polyform_gui.core.obstacles import CircleObstacle

    base = sc.default_scenario()
    at = [
        (250 + 60 * math.cos(math.radians(45 * k)), 250 + 60 * math.sin(math.radians(45 * k)))
        for k in range(8)
    ]
    far = [
        (250 + 150 * math.cos(math.radians(72 * k)), 250 + 150 * math.sin(math.radians(72 * k)))
        for k in range(5)
    ]
    s = replace(
        base,
        leader=sc.Pose(250.0, 250.0, 0.0),
        followers=tuple(sc.Pose(x, y, 0.0) for x, y in far),
        obstacles=tuple(CircleObstacle(x, y, 25.0) for x, y in at),
        formation=replace(base.formation, rotation=rotation),
    )
    return sc.dumps(s)


# A vertex on an obstacle: the fix offered is one not already taken.
case(
    "formation-ringed-best",
    ["run", "{dir}/r.json"],
    ["none of the 72 rotations", "move the centre"],
    _write("r.json", _ringed_text("best")),
)
case(
    "formation-ringed-fixed",
    ["run", "{dir}/r.json"],
    ["obstacles[0]", 'set formation.rotation = "best"'],
    _write("r.json", _ringed_text("fixed")),
)

# 4. `run` arguments and outputs.
LONG = "1" * 5000
RUN_ARGS = [
    ("seed-word", ["--seed", "x"], ["--seed"]),
    ("seed-long", ["--seed", LONG], ["--seed", "5000 characters"]),
    ("seed-negative", ["--seed", "-1"], ["--seed", "0..9223372036854775807"]),
    ("seed-float", ["--seed", "1.5"], ["--seed"]),
    ("random-zero", ["--random", "0"], ["--random", "1..500"]),
    ("random-many", ["--random", "501"], ["--random", "1..500"]),
    ("random-word", ["--random", "abc"], ["--random"]),
    ("spread-inf", ["--random", "5", "--spread", "inf"], ["--spread", "finite"]),
    ("spread-nan", ["--random", "5", "--spread", "nan"], ["--spread", "finite"]),
    ("spread-zero", ["--random", "5", "--spread", "0"], ["--spread"]),
    ("spread-word", ["--random", "5", "--spread", "wide"], ["--spread"]),
    ("spread-arena", ["--random", "300", "--spread", "5000"], ["arena", "500 x 500"]),
    ("spread-small", ["--random", "40", "--spread", "40"], ["spread", "too small"]),
    ("set-noeq", ["--set", "lidar.step_deg"], ["--set", "FIELD=VALUE"]),
    ("set-unknown", ["--set", "lidar.colour=1"], ["lidar.colour", "not a known field"]),
    ("set-step", ["--set", "lidar.step_deg=0"], ["lidar.step_deg", "positive"]),
    ("set-index", ["--set", "followers.99.x=1"], ["followers.99", "no such index"]),
    ("set-version", ["--set", "version=2"], ["version", "not a known field"]),
    ("set-seed-long", ["--set", "seed=" + LONG], ["seed", "too large"]),
    ("set-dt", ["--set", "motion.dt=1e-9"], ["motion.dt", "ticks"]),
    ("set-random-arena", ["--random", "5", "--set", "arena.width=1e9"], ["arena.width"]),
    ("method", ["--method", "fastest"], ["method", "fastest"]),
    ("solver", ["--solver", "magic"], ["--solver"]),
    ("both", ["{dir}/out.json", "--random", "3"], ["not both"]),
    ("option", ["--frobnicate"], ["unrecognized arguments"]),
    ("json-empty", ["--json", ""], ["--json", "empty"]),
    ("json-folder", ["--json", "{dir}"], ["--json", "folder"]),
    ("json-nodir", ["--json", "{dir}/missing/r.json"], ["--json", "does not exist"]),
    ("json-proc", ["--json", "/proc/polyform-report.json"], ["--json", "/proc"]),
    ("followers-nodir", ["--followers", "{dir}/no/f.csv"], ["--followers", "does not exist"]),
    (
        "traj-nodir-keeps-json",
        ["--json", "{dir}/out.json", "--trajectory", "{dir}/missing-dir/t.csv"],
        ["--trajectory", "missing-dir"],
    ),
    (
        "same-file",
        ["--json", "{dir}/out.json", "--followers", "{dir}/out.json"],
        ["--followers", "same file", "--json"],
    ),
    ("stdout-twice", ["--json", "-", "--trajectory", "-"], ["--trajectory", "same file"]),
    ("readonly", ["--json", "{dir}/ro.json"], ["--json", "ro.json"]),
]
QUICK = ["--set", "motion.time_limit=2"]


def _readonly(d: Path) -> None:
    p = d / "ro.json"
    p.write_text("old\n")
    p.chmod(0o444)


for cid, extra, words in RUN_ARGS:
    setup = _readonly if cid == "readonly" else _none
    if cid == "readonly" and os.geteuid() == 0:
        continue  # root may write a read-only file; /proc covers an unwritable place
    case(f"run-{cid}", ["run", *extra], words, setup)
# These run the scenario (briefly), then the write fails: still exit 2, one line.
case("run-json-devfull", ["run", *QUICK, "--json", "/dev/full"], ["--json /dev/full", "space"])
case(
    "run-traj-devfull-keeps-json",
    ["run", *QUICK, "--json", "{dir}/out.json", "--trajectory", "/dev/full"],
    ["--trajectory /dev/full", "space"],
)

# 5. `experiment`.
SMALL = ["--robots", "2", "--spread", "150", "--method", "greedy", "--trials", "2"]
SMALL += ["--seed", "1", "--workers", "1", "--quiet"]
SWEPT = [*SMALL, "--spread", "150,200"]  # the grid of the finished sweep the cases resume
EXP_ARGS = [
    ("trials-zero", ["--robots", "3", "--trials", "0"], ["--trials"]),
    ("trials-word", ["--robots", "3", "--trials", "many"], ["--trials"]),
    ("trials-huge", ["--robots", "3", "--trials", "10000000"], ["--trials", "1..1000000"]),
    ("rows-too-many", ["--robots", "1-500", "--trials", "10000"], ["trials", "5000000 rows"]),
    ("seed-negative", ["--robots", "3", "--seed", "-1"], ["--seed"]),
    ("seed-long", ["--robots", "3", "--seed", LONG], ["--seed", "5000 characters"]),
    ("robots-zero", ["--robots", "0"], ["--robots", "1..500"]),
    ("robots-open", ["--robots", "3-"], ["--robots", "3-"]),
    ("robots-empty", ["--robots", "7-3"], ["--robots", "empty range"]),
    ("robots-huge", ["--robots", "1-100000000"], ["--robots"]),
    ("robots-word", ["--robots", "few"], ["--robots", "few"]),
    ("spread-inf", ["--robots", "3", "--spread", "inf"], ["--spread", "finite"]),
    ("spread-word", ["--robots", "3", "--spread", "wide"], ["--spread", "wide"]),
    ("spread-negative", ["--robots", "3", "--spread", "-5"], ["spread", "positive"]),
    ("step", ["--robots", "3", "--lidar-step", "7"], ["lidar.step_deg", "divide 360"]),
    ("step-tiny", ["--robots", "3", "--lidar-step", "1e-9"], ["lidar.step_deg", "0.1"]),
    ("noise", ["--robots", "3", "--noise", "-1"], ["lidar.noise_frac"]),
    ("method", ["--robots", "3", "--method", "fastest"], ["method", "fastest"]),
    ("solver", ["--robots", "3", "--solver", "magic"], ["solver", "magic"]),
    ("estimator", ["--robots", "3", "--estimator", "guess"], ["estimator", "guess"]),
    ("grid-unknown", ["--grid", "lidar.colour=1,2"], ["lidar.colour"]),
    ("grid-noeq", ["--grid", "lidar.step_deg"], ["--grid"]),
    ("grid-result", ["--grid", "success=1,2"], ["success", "result column"]),
    ("grid-layout", ["--grid", "followers=1,2"], ["followers", "cannot be swept"]),
    ("grid-repeat", ["--robots", "3,3"], ["robots", "repeated"]),
    ("grid-dt", ["--robots", "3", "--grid", "motion.dt=1e-9"], ["motion.dt"]),
    ("heap-limit", ["--robots", "12"], ["Heap limit"]),
    ("nothing", [], ["nothing to sweep"]),
    ("workers", ["--robots", "3", "--workers", "0"], ["--workers"]),
    ("batch", ["--robots", "3", "--batch", "0"], ["--batch"]),
    ("executor", ["--robots", "3", "--executor", "carrier-pigeon"], ["executor"]),
    ("base-missing", ["--robots", "3", "--base", "{dir}/nobase.json"], ["nobase.json"]),
    ("base-bad", ["--robots", "3", "--base", "{dir}/bad.json"], ["bad.json", "lidar.step_deg"]),
    ("preset", ["--preset", "fig99"], ["--preset"]),
    ("spread-cramped", ["--robots", "60", "--spread", "60", "--solver", "exact"], ["spread"]),
]
bad_base = _write("bad.json", _scenario_with("lidar.step_deg", "7"))
for cid, extra, words in EXP_ARGS:
    case(f"exp-{cid}", ["experiment", *extra, "--out", "{dir}/r.csv"], words, bad_base)
OUT_CASES = [
    ("out-folder", "{dir}/adir", ["--out", "folder"]),
    ("out-devnull", "/dev/null", ["--out", "regular file"]),
    ("out-stdout", "-", ["--out", "regular file"]),
    ("out-empty", "", ["--out", "empty"]),
    ("out-nodir", "{dir}/missing/r.csv", ["--out", "does not exist"]),
    ("out-proc", "/proc/polyform-r.csv", ["--out", "/proc"]),
]
for cid, out, words in OUT_CASES:
    case(
        f"exp-{cid}",
        ["experiment", "--robots", "3", "--out", out],
        words,
        lambda d: (d / "adir").mkdir(),
    )


def _done_sweep(d: Path) -> None:
    shutil.copy(SWEEP["csv"], d / "r.csv")
    shutil.copy(SWEEP["prov"], d / "r.csv.provenance.json")


def _edited(edit: Callable[[str], str], prov: Callable[[dict], dict] | None = None):
    def setup(d: Path) -> None:
        _done_sweep(d)
        p = d / "r.csv"
        p.write_text(edit(p.read_text()))
        if prov is not None:
            q = d / "r.csv.provenance.json"
            q.write_text(json.dumps(prov(json.loads(q.read_text()))))

    return setup


def _cell_edit(line: int, column: str, value: str) -> Callable[[str], str]:
    def edit(text: str) -> str:
        lines = text.splitlines()
        head = lines[0].split(",")
        cells = lines[line - 1].split(",")
        cells[head.index(column)] = value
        lines[line - 1] = ",".join(cells)
        return "\n".join(lines) + "\n"

    return edit


def _cut(text: str) -> str:
    lines = text.splitlines()
    lines[1] = lines[1][: len(lines[1]) // 2]
    return "\n".join(lines) + "\n"


RESUME = [
    (
        "other-seed",
        ["--seed", "2"],
        _done_sweep,
        ["r.csv", "another experiment", "seed 1 there, 2 here"],
    ),
    (
        "other-base",
        ["--base", "{dir}/base.json"],
        _setups(_done_sweep, _write("base.json", _scenario_with("lidar.noise_frac", "0"))),
        ["r.csv", "base scenario"],
    ),
    (
        "other-program",
        [],
        _edited(lambda t: t, lambda p: {**p, "program": "polyform 0.0.1"}),
        ["r.csv", "program polyform 0.0.1 there"],
    ),
    ("maybe", [], _edited(_cell_edit(2, "success", "maybe")), ["r.csv", "line 2", "success"]),
    (
        "time-word",
        [],
        _edited(_cell_edit(3, "completion_time", "soon")),
        ["r.csv", "line 3", "completion_time"],
    ),
    (
        "time-nan",
        [],
        _edited(_cell_edit(2, "completion_time", "nan")),
        ["r.csv", "line 2", "finite"],
    ),
    ("trial-word", [], _edited(_cell_edit(2, "trial", "first")), ["r.csv", "line 2", "trial"]),
    ("seed-cell", [], _edited(_cell_edit(2, "seed", "12345")), ["r.csv", "layout seed 12345"]),
    ("cut-row", [], _edited(_cut), ["r.csv", "line 2", "cells"]),
    (
        "columns",
        [],
        _edited(lambda t: t.replace(",success,", ",succes,", 1)),
        ["r.csv", "line 1"],
    ),
    (
        "no-provenance",
        [],
        lambda d: shutil.copy(SWEEP["csv"], d / "r.csv"),
        ["r.csv", "no provenance"],
    ),
    (
        "bad-provenance",
        [],
        _setups(_done_sweep, _write("r.csv.provenance.json", "{nope")),
        ["r.csv.provenance.json", "not valid JSON"],
    ),
    (
        "provenance-format",
        [],
        _edited(lambda t: t, lambda p: {**p, "format": "x"}),
        ["r.csv.provenance.json", "format"],
    ),
    (
        "provenance-grid",
        [],
        _edited(lambda t: t, lambda p: {**p, "grid": {"robots": [2]}}),
        ["r.csv", "grid"],
    ),
    (
        "duplicate-row",
        [],
        _edited(lambda t: t + t.splitlines()[1] + "\n"),
        ["r.csv", "line 6", "repeats the row of line 2"],
    ),
    (
        "not-utf8",
        [],
        _edited(lambda t: t),
        ["r.csv", "not UTF-8"],
    ),
]
for cid, extra, setup, words in RESUME:
    if cid == "not-utf8":
        setup = _setups(_done_sweep, lambda d: (d / "r.csv").write_bytes(b"robots\xff\n"))
    case(
        f"resume-{cid}",
        ["experiment", *SWEPT, *extra, "--resume", "--out", "{dir}/r.csv"],
        words,
        setup,
    )

# 6. `figure`.
FIGURE = [
    ("json", _write("r.csv", json.dumps(DEFAULT)), ["r.csv", "line 1", "not an experiment CSV"]),
    ("missing", _none, ["r.csv", "cannot read"]),
    ("folder", lambda d: (d / "r.csv").mkdir(), ["r.csv", "folder"]),
    ("latin1", _write("r.csv", b"robots,caf\xe9\n"), ["r.csv", "not UTF-8"]),
    ("empty", _write("r.csv", ""), ["r.csv", "line 1", "empty"]),
    ("header-only", _edited(lambda t: t.splitlines()[0] + "\n"), ["r.csv", "no rows"]),
    ("cut-row", _edited(lambda t: t[: len(t) - 30]), ["r.csv", "line 5", "cells"]),
    ("maybe", _edited(_cell_edit(3, "success", "maybe")), ["r.csv", "line 3", "success"]),
    ("nul", _edited(lambda t: t.replace("greedy", "gre\x00dy", 1)), ["r.csv", "NUL"]),
    ("method", _edited(_cell_edit(2, "method", "fastest")), ["r.csv", "line 2", "method"]),
    ("robots", _edited(_cell_edit(2, "robots", "-1")), ["r.csv", "line 2", "robots"]),
    ("time-inf", _edited(_cell_edit(2, "completion_time", "inf")), ["r.csv", "line 2", "finite"]),
    ("waits", _edited(_cell_edit(2, "waits", "2.5")), ["r.csv", "line 2", "waits"]),
    ("columns", _edited(lambda t: t.replace(",efficiency,", ",eff,", 1)), ["r.csv", "line 1"]),
    (
        "prov-grid",
        _edited(lambda t: t, lambda p: {**p, "grid": {"robots": [2], "spread": [150.0]}}),
        ["r.csv", "line 1", "provenance"],
    ),
    (
        "prov-trials",
        _edited(lambda t: t, lambda p: {**p, "trials": 1}),
        ["r.csv", "line 3", "trials"],
    ),
    (
        "prov-value",
        _edited(_cell_edit(2, "spread", "175.0")),
        ["r.csv", "line 2", "spread", "grid"],
    ),
    ("prov-json", _setups(_done_sweep, _write("r.csv.provenance.json", "[")), ["provenance"]),
    ("dup", _edited(lambda t: t + t.splitlines()[2] + "\n"), ["r.csv", "line 6", "line 3"]),
]
for cid, setup, words in FIGURE:
    case(f"figure-{cid}", ["figure", "{dir}/r.csv", "--out", "{dir}/f.png"], words, setup)
case(
    "figure-out-txt",
    ["figure", "{dir}/r.csv", "--out", "{dir}/f.txt"],
    ["--out", ".pdf, .svg or .png"],
    _done_sweep,
)
case(
    "figure-out-nodir",
    ["figure", "{dir}/r.csv", "--out", "{dir}/no/f.png"],
    ["--out", "does not exist"],
    _done_sweep,
)
case(
    "figure-out-folder",
    ["figure", "{dir}/r.csv", "--out", "{dir}/adir.png"],
    ["--out", "folder"],
    _setups(_done_sweep, lambda d: (d / "adir.png").mkdir()),
)

# 8. `summary`: the same reader as `figure`, and its own options.
for cid, setup, words in FIGURE:
    case(f"summary-{cid}", ["summary", "{dir}/r.csv"], words, setup)


def _long_cell(text: str) -> str:
    """A failure cell longer than the csv module's field limit (128 KiB)."""
    return _cell_edit(3, "failure", "x" * 140_000)(text)


def _unclosed(text: str) -> str:
    """A quote opened on line 2 and never closed: the rest of a large file is one cell."""
    lines = text.splitlines()
    lines[1] = lines[1].replace(",greedy,", ',"greedy,', 1)
    return "\n".join(lines + [lines[2]] * 2_000) + "\n"


CSV_SYNTAX = [
    ("long-cell", _edited(_long_cell), ["r.csv", "line", "not valid CSV", "field limit"]),
    ("unclosed-quote", _edited(_unclosed), ["r.csv", "line", "not valid CSV"]),
    ("long-header", _edited(lambda t: "y" * 140_000 + "," + t), ["r.csv", "line 1", "CSV"]),
    ("quote-header", _edited(lambda t: '"robots' + t), ["r.csv", "line 1"]),
    ("crlf-cut", _edited(lambda t: t.replace("\n", "\r\n")[:-40]), ["r.csv", "line"]),
]
for cid, setup, words in CSV_SYNTAX:
    case(f"summary-{cid}", ["summary", "{dir}/r.csv"], words, setup)
    case(f"figure-{cid}", ["figure", "{dir}/r.csv", "--out", "{dir}/f.png"], words, setup)
    if cid != "crlf-cut":  # a resume drops a cut last line: what a killed sweep leaves
        case(
            f"resume-{cid}",
            ["experiment", *SWEPT, "--resume", "--out", "{dir}/r.csv"],
            words,
            setup,
        )
SUMMARY_ARGS = [
    ("by-empty", ["--by", ""], ["--by", "names no column"]),
    ("by-commas", ["--by", ",,"], ["--by", "names no column"]),
    ("by-trial", ["--by", "trial"], ["--by", "'trial'", "configuration column"]),
    ("by-metric", ["--by", "success"], ["--by", "'success'"]),
    ("by-unknown", ["--by", "robots,colour"], ["--by", "'colour'"]),
    ("by-twice", ["--by", "robots,robots"], ["--by", "twice"]),
    ("by-long", ["--by", "z" * 5000], ["--by", "5000 characters"]),
    ("format", ["--format", "html"], ["--format"]),
    ("table", ["--table", "all"], ["--table"]),
    ("profile", ["--profile", "bogus"], ["--profile", "bogus"]),
    ("path-empty", [""], ["CSV", "empty"]),
]
for cid, extra, words in SUMMARY_ARGS:
    argv = ["summary", *extra] if cid == "path-empty" else ["summary", "{dir}/r.csv", *extra]
    case(f"summary-{cid}", argv, words, _done_sweep)
case("figure-path-empty", ["figure", "", "--out", "{dir}/f.png"], ["CSV", "empty"])
case("figure-out-empty", ["figure", "{dir}/r.csv", "--out", ""], ["--out"], _done_sweep)
case(
    "summary-paired-one-method",
    ["summary", "{dir}/r.csv", "--table", "paired", "--by", "robots"],
    ["--table paired", "one method (greedy)", "two"],
    _done_sweep,
)

# 9. `render` and `animate`: every float, size and path they take.
BAD_FLOATS = [
    ("nan", "nan", "finite"),
    ("NaN", "NaN", "finite"),
    ("inf", "inf", "finite"),
    ("neg-inf", "-inf", "finite"),
    ("infinity", "Infinity", "finite"),
    ("overflow", "1e400", "finite"),
    ("word", "soon", "invalid float"),
    ("empty", "", "invalid float"),
    ("hex", "0x10", "invalid float"),
    ("comma", "1,5", "invalid float"),
]
for phase in ("execute", "scan", "assign"):
    for cid, value, why in [*BAD_FLOATS, ("neg", "-5", "at least 0"), ("tiny-neg", "-1e-9", "")]:
        case(
            f"render-time-{phase}-{cid}",
            ["render", "--phase", phase, f"--time={value}", "--out", "{dir}/a.png"],
            ["--time", why],
        )
for cid, value, why in [
    *BAD_FLOATS,
    ("zero", "0", "above 0"),
    ("neg-zero", "-0", "above 0"),
    ("neg", "-1", "above 0"),
    ("slow", "0.05", "at least 0.1"),
    ("tiny", "1e-300", "at least 0.1"),
    ("fast", "241", "at most 240"),
    ("huge", "1e9", "at most 240"),
]:
    case(
        f"animate-fps-{cid}", ["animate", f"--fps={value}", "--out", "{dir}/a.gif"], ["--fps", why]
    )
BAD_SIZES = [
    "abc",
    "0x0",
    "8x8",
    "15x900",
    "900x15",
    "100000x100000",
    "8193x100",
    "800x",
    "x800",
    "-800x600",
    "800x-600",
    "1e3x1e3",
    "800*600",
    "800x600x2",
    "",
    " ",
    "9" * 40 + "x10",
]
for command, out in (("render", "a.png"), ("animate", "a.gif")):
    for k, size in enumerate(BAD_SIZES):
        case(
            f"{command}-size-{k}",
            [command, "--size", size, "--out", f"{{dir}}/{out}"],
            ["--size"],
        )
    bad_outs = [
        (
            "suffix",
            f"{{dir}}/a.{'bmp' if command == 'render' else 'avi'}",
            [".png" if command == "render" else ".mp4"],
        ),
        ("no-suffix", "{dir}/a", ["use a"]),
        ("folder", f"{{dir}}/adir.{out.split('.')[1]}", ["--out", "folder"]),
        ("nodir", f"{{dir}}/no/{out}", ["--out", "does not exist"]),
        ("proc", f"/proc/polyform-{out}", ["--out", "/proc"]),
        ("empty", "", ["--out"]),
    ]
    for cid, path, words in bad_outs:
        case(
            f"{command}-out-{cid}",
            [command, "--out", path],
            words,
            lambda d: (d / "adir.png").mkdir() or (d / "adir.gif").mkdir(),
        )
    case(
        f"{command}-scenario-bad",
        [command, "{dir}/bad.json", "--out", f"{{dir}}/{out}"],
        ["bad.json", "lidar.step_deg"],
        bad_base,
    )
    case(
        f"{command}-scenario-missing",
        [command, "{dir}/gone.json", "--out", f"{{dir}}/{out}"],
        ["gone.json", "cannot read"],
    )
    case(
        f"{command}-scenario-empty", [command, "", "--out", f"{{dir}}/{out}"], ["SCENARIO", "empty"]
    )
    case(f"{command}-phase", [command, "--phase", "dance", "--out", f"{{dir}}/{out}"], ["--phase"])

# 10. `--resume` only adds rows: a sweep smaller than the CSV's is refused, naming it.
NARROWER = [
    ("trials", ["--trials", "1"], ["trials 2 there, 1 here"]),
    ("spread", ["--spread", "150"], ["spread 200.0 there"]),
    ("robots", ["--robots", "3"], ["robots 2 there"]),
    ("method", ["--method", "least-power"], ["method greedy there"]),
    ("swapped", ["--spread", "150,250"], ["spread 200.0 there"]),
]
for cid, extra, words in NARROWER:
    case(
        f"resume-narrower-{cid}",
        ["experiment", *SWEPT, *extra, "--resume", "--out", "{dir}/r.csv"],
        ["r.csv", "only adds rows", *words],
        _done_sweep,
    )


def _wider_partial(d: Path) -> None:
    """What a killed sweep of 3 trials leaves beside the finished one of 2."""
    _done_sweep(d)
    shutil.copy(SWEEP["csv"], d / "r.csv.partial")
    prov = json.loads(Path(SWEEP["prov"]).read_text())
    (d / "r.csv.partial.provenance.json").write_text(json.dumps({**prov, "trials": 3}))


case(
    "resume-narrower-partial",
    ["experiment", *SWEPT, "--resume", "--out", "{dir}/r.csv"],
    ["r.csv.partial", "trials 3 there, 2 here"],
    _wider_partial,
)

# 11. `samples --copy`: all or nothing.
SAMPLES = [
    ("empty", "", ["--copy", "empty"]),
    ("blank", "  ", ["--copy", "empty"]),
    ("file", "{dir}/out.csv", ["out.csv", "not a folder"]),
    ("under-file", "{dir}/out.csv/x", ["out.csv", "not a folder"]),
    ("sample-folder", "{dir}/t", ["crowded.json", "folder"]),
    ("proc", "/proc/polyform-samples", ["/proc/polyform-samples"]),
]
for cid, path, words in SAMPLES:
    case(
        f"samples-{cid}",
        ["samples", "--copy", path],
        words,
        lambda d: (d / "t" / "crowded.json").mkdir(parents=True),
    )

# 12. The log file: refused before the run.
LOG_FILES = [
    ("full", "/dev/full", ["--log-file", "/dev/full", "No space left"]),
    ("folder", "{dir}", ["--log-file", "folder"]),
    ("nodir", "{dir}/no/run.log", ["--log-file", "run.log"]),
    ("proc", "/proc/polyform.log", ["--log-file", "/proc"]),
    ("empty", "", ["--log-file", "empty"]),
]
for cid, path, words in LOG_FILES:
    for verbosity in ([], ["-v"], ["-vv"]):
        case(
            f"log-{cid}-{len(''.join(verbosity))}",
            [*verbosity, "--log-file", path, "run", "--json", "{dir}/out.json"],
            words,
        )

# 13. Every other float option, every whole-number option and every path option.
for flag, prefix in (
    ("--spread", ["run", "--random", "3"]),
    ("--spread", ["experiment", "--robots", "3"]),
    ("--lidar-step", ["experiment", "--robots", "3"]),
    ("--noise", ["experiment", "--robots", "3"]),
):
    for cid, value, why in BAD_FLOATS:
        if prefix[0] == "experiment" and cid in ("comma", "empty"):
            continue  # a list: "1,5" is two values, "" no value
        why = (
            "finite"
            if why == "finite"
            else ("not a number" if prefix[0] == "experiment" else "not a number")
        )
        case(
            f"float-{prefix[0]}{flag}-{cid}",
            [
                *prefix,
                f"{flag}={value}",
                "--out" if prefix[0] == "experiment" else "--json",
                "{dir}/r",
            ],
            [flag, why],
        )
for flag, said in (
    ("--spread", "spread: empty"),
    ("--lidar-step", "lidar.step_deg: empty"),
    ("--noise", "lidar.noise_frac: empty"),
    ("--robots", "--robots: ''"),
    ("--method", "method: empty"),
    ("--obstacles", "obstacles: empty"),
):
    case(
        f"list-empty-{flag}",
        ["experiment", "--robots", "3", flag, "", "--out", "{dir}/r.csv"],
        [said],
    )
BAD_WHOLE = [
    ("empty", ""),
    ("blank", " "),
    ("half", "1.5"),
    ("exp", "1e3"),
    ("hex", "0x10"),
    ("super", "\u00b2"),
    ("signs", "+-1"),
    ("long", "9" * 25),
    ("word", "ten"),
]
WHOLE_OPTIONS = [
    ("run", "--seed"),
    ("run", "--random"),
    ("run", "--obstacles"),
    ("experiment", "--trials"),
    ("experiment", "--seed"),
    ("experiment", "--workers"),
    ("experiment", "--batch"),
]
for command, flag in WHOLE_OPTIONS:
    for cid, value in BAD_WHOLE:
        extra = ["--robots", "3", "--out", "{dir}/r.csv"] if command == "experiment" else []
        case(f"whole-{command}{flag}-{cid}", [command, *extra, flag, value], [flag])
case("run-scenario-empty", ["run", ""], ["SCENARIO", "empty"])
case("run-method-empty", ["run", "--method", ""], ["method"])
case(
    "exp-base-empty",
    ["experiment", "--robots", "3", "--base", "", "--out", "{dir}/r.csv"],
    ["--base", "empty"],
)
case(
    "exp-executor-empty",
    ["experiment", "--robots", "3", "--executor", "", "--out", "{dir}/r.csv"],
    ["executor"],
)

# 7. The app's non-interactive modes.
APP = [
    ("size-word", ["--screenshot", "{dir}/s.png", "--size", "abc"], ["--size", "abc"]),
    ("size-zero", ["--screenshot", "{dir}/s.png", "--size", "0x0"], ["--size", "200..8192"]),
    ("size-huge", ["--screenshot", "{dir}/s.png", "--size", "100000x100000"], ["--size"]),
    ("size-half", ["--screenshot", "{dir}/s.png", "--size", "800x"], ["--size"]),
    ("size-neg", ["--screenshot", "{dir}/s.png", "--size", "-800x600"], ["--size"]),
    ("time-nan", ["--screenshot", "{dir}/s.png", "--time", "nan"], ["--time", "finite"]),
    ("time-inf", ["--screenshot", "{dir}/s.png", "--time", "inf"], ["--time", "finite"]),
    ("time-neg", ["--screenshot", "{dir}/s.png", "--time", "-1"], ["--time"]),
    ("time-word", ["--screenshot", "{dir}/s.png", "--time", "later"], ["--time", "later"]),
    ("phase", ["--screenshot", "{dir}/s.png", "--phase", "dance"], ["--phase"]),
    ("bad-step", ["{dir}/bad.json", "--screenshot", "{dir}/s.png"], ["bad.json", "lidar"]),
    ("missing", ["{dir}/gone.json", "--screenshot", "{dir}/s.png"], ["gone.json", "cannot read"]),
    ("folder", ["{dir}/adir", "--screenshot", "{dir}/s.png"], ["adir", "folder"]),
    ("keeps-png", ["{dir}/bad.json", "--screenshot", "{dir}/shot.png"], ["bad.json"]),
    ("shot-txt", ["--screenshot", "{dir}/s.txt"], ["--screenshot", ".png"]),
    ("shot-nodir", ["--screenshot", "{dir}/no/s.png"], ["--screenshot", "does not exist"]),
    ("shot-folder", ["--screenshot", "{dir}/adir.png"], ["--screenshot", "folder"]),
    ("shot-empty", ["--screenshot", ""], ["--screenshot"]),
    # A robot to select that the scenario has: 0 (the leader) to its number of followers.
    (
        "select-past",
        ["--screenshot", "{dir}/s.png", "--select", "99"],
        ["--select 99", "5 followers"],
    ),
    ("select-neg", ["--screenshot", "{dir}/s.png", "--select=-3"], ["--select", "'-3'"]),
    ("select-huge", ["--screenshot", "{dir}/s.png", "--select", "9" * 20], ["--select", "9" * 20]),
    ("select-word", ["--screenshot", "{dir}/s.png", "--select", "F2"], ["--select", "'F2'"]),
    ("select-float", ["--screenshot", "{dir}/s.png", "--select", "1.5"], ["--select", "'1.5'"]),
    (
        "select-past-file",
        ["{dir}/five.json", "--screenshot", "{dir}/s.png", "--select", "6"],
        ["--select 6", "5 followers"],
    ),
]
app_setup = _setups(
    bad_base,
    lambda d: (d / "adir").mkdir(),
    lambda d: (d / "adir.png").mkdir(),
    _write("five.json", sc.dumps(sc.default_scenario())),
)
for cid, argv, words in APP:
    case(f"app-{cid}", ["@app", *argv], words, app_setup)
case(
    "app-quit-after-first-frame",
    ["@app-smoke", "{dir}/bad.json"],
    ["bad.json"],
    bad_base,
)


# --------------------------------------------------------------------------- polyform replay
# Real LIDAR logs (docs/real-scans.md): the shipped samples (a ROS 2 bag, an RPLIDAR CSV
# set, both simulated), made bad one way each. `--json {dir}/out.json` is asked for every
# time: a refused replay must leave the victim as it was.

SCANS = Path(__file__).resolve().parents[2] / "resources" / "scans"
REPLAY_OUT = ["--json", "{dir}/out.json"]


def _copy_sample(name: str, to: str) -> Callable[[Path], None]:
    def setup(d: Path) -> None:
        src = SCANS / name
        if src.is_dir():
            shutil.copytree(src, d / to)
        else:
            shutil.copyfile(src, d / to)

    return setup


def _csv_set(skip: tuple[str, ...] = ()) -> Callable[[Path], None]:
    """The sample RPLIDAR CSVs in {dir}/csv/, without the files named in ``skip``."""

    def setup(d: Path) -> None:
        (d / "csv").mkdir()
        for p in sorted((SCANS / "rplidar").glob("*.csv")):
            if p.name not in skip:
                shutil.copyfile(p, d / "csv" / p.name)

    return setup


def _ros2_bag(d: Path, name: str, topics: dict[str, tuple[str, list[bytes]]]) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    with Writer(d / name, version=9) as w:
        for topic, (kind, raws) in topics.items():
            conn = w.add_connection(topic, kind, typestore=ts)
            for k, raw in enumerate(raws):
                w.write(conn, (k + 1) * 10**9, raw)


def _laserscan_raw(n: int) -> bytes:
    """One LaserScan of ``n`` readings over the circle, every range 1.5 m."""
    import math

    import numpy as np
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    kind = "sensor_msgs/msg/LaserScan"
    msg = T[kind](
        header=T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="laser"
        ),
        angle_min=0.0,
        angle_max=2 * math.pi * (n - 1) / n,
        angle_increment=2 * math.pi / n,
        time_increment=0.0,
        scan_time=0.2,
        range_min=0.15,
        range_max=12.0,
        ranges=np.full(n, 1.5, dtype=np.float32),
        intensities=np.zeros(0, dtype=np.float32),
    )
    return bytes(ts.serialize_cdr(msg, kind))


def _strings_bag(d: Path) -> None:
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    raw = bytes(ts.serialize_cdr(ts.types["std_msgs/msg/String"](data="hi"), "std_msgs/msg/String"))
    _ros2_bag(d, "chatter", {"/chatter": ("std_msgs/msg/String", [raw])})


def _mixed_step_bag(d: Path) -> None:
    kind = "sensor_msgs/msg/LaserScan"
    _ros2_bag(
        d,
        "mixed",
        {
            "/leader/scan": (kind, [_laserscan_raw(360)]),
            "/f1/scan": (kind, [_laserscan_raw(720)]),
            "/f2/scan": (kind, [_laserscan_raw(360)]),
        },
    )


def _scans_json(beams: list[int]) -> str:
    robots = [{"name": f"r{k}", "sweeps": [{"ranges": [150.0] * n}]} for k, n in enumerate(beams)]
    return json.dumps({"format": "polyform-scans", "version": 1, "robots": robots})


CSVS = [f"{{dir}}/csv/{n}.csv" for n in ("leader", "f1", "f2", "f3", "f4", "f5")]
LEADER_CSV = ["--leader", "{dir}/csv/leader.csv"]
REPLAY = [
    # a file that is not a bag
    ("text-as-bag", ["{dir}/t.bag", "--leader", "x"], ["t.bag", "not a readable ROS bag"],
     _write("t.bag", "not a bag at all\n")),
    ("png-as-db3", ["{dir}/shot.db3", "--leader", "x"], ["shot.db3", "not a readable ROS bag"],
     _write("shot.db3", b"\x89PNG\r\n\x1a\n" + b"\0" * 64)),
    ("folder-not-a-bag", ["{dir}/adir", "--leader", "x"],
     ["adir", "folder without metadata.yaml: not a ROS 2 bag"], lambda d: (d / "adir").mkdir()),
    ("unknown-format", ["{dir}/scan.dat", "--leader", "x"], ["scan.dat", "cannot tell its format"],
     _write("scan.dat", "0 1 2\n")),
    ("missing-log", ["{dir}/gone.bag", "--leader", "x"], ["gone.bag", "no such file"], _none),
    # a bag with no LaserScan topic
    ("bag-no-laserscan", ["{dir}/chatter", "--leader", "/chatter"],
     ["chatter", "no sensor_msgs/LaserScan topic", "/chatter (std_msgs/msg/String)"],
     _strings_bag),
    # a --leader topic absent
    ("leader-absent", ["{dir}/bag", "--leader", "/robot9/scan"],
     ["--leader: /robot9/scan is none of the logs' robots", "/leader/scan", "/f5/scan"],
     _copy_sample("formation-bag", "bag")),
    ("leader-file-absent", [*CSVS, "--leader", "{dir}/csv/f9.csv"],
     ["--leader: ", "f9.csv is none of the logs' robots"], _csv_set()),
    # a CSV with missing columns
    ("csv-missing-distance", [*CSVS[:5], "{dir}/csv/f5.csv", *LEADER_CSV],
     ["f5.csv: line 1: missing column distance_mm", "scan, quality, angle_deg"],
     _setups(_csv_set(skip=("f5.csv",)),
             _write("csv/f5.csv", "scan,quality,angle_deg\n1,47,0.5\n"))),
    ("csv-missing-quality", [*CSVS[:5], "{dir}/csv/f5.csv", *LEADER_CSV],
     ["f5.csv: line 1: missing column quality"],
     _setups(_csv_set(skip=("f5.csv",)),
             _write("csv/f5.csv", "scan,angle_deg,distance_mm\n1,0.5,1500\n"))),
    # mismatched beam counts
    ("bag-mismatched-beams", ["{dir}/mixed", "--leader", "/leader/scan"],
     ["mismatched beam counts", "/f1/scan 720 beams", "give --step"], _mixed_step_bag),
    ("json-mismatched-beams", ["{dir}/m.json", "--leader", "r0"],
     ["mismatched beam counts", "r1 720 beams", "give --step"],
     _write("m.json", _scans_json([360, 720, 360]))),
    # one robot's log missing
    ("log-missing-followers", [*CSVS[:5], *LEADER_CSV, "--followers", "5"],
     ["followers: --followers says 5 followers and the logs hold 4", "is a robot's"],
     _csv_set(skip=("f5.csv",))),
    ("log-missing-scenario", [*CSVS[:5], *LEADER_CSV, "--scenario", "{dir}/five.json"],
     ["followers:", "5 followers and the logs hold 4", "is a robot's"],
     _setups(_csv_set(skip=("f5.csv",)),
             _write("five.json", json.dumps(DEFAULT)))),
    ("leader-log-alone", ["{dir}/csv/leader.csv", *LEADER_CSV],
     ["leader.csv", "is the only robot"], _csv_set()),
]  # fmt: skip
for cid, argv, words, setup in REPLAY:
    case(f"replay-{cid}", ["replay", *argv, *REPLAY_OUT], words, setup)


# --------------------------------------------------------------------------- limits and collisions
# A LIDAR step too large for one beam, a heading beyond what the engine reduces exactly,
# NaN in a JSON file (named by its field), Heap's search asked for by name above its
# limit, an unreadable figure title, a Dask address that is not one; and a command whose
# output, or --log-file, is a file it reads.

SCEN = _write("s.json", json.dumps(DEFAULT))
BAD = ["run", "{dir}/bad.json"]
LIMITS = [
    ("step-huge-file", BAD, ["lidar.step_deg", "at most 360"], ("lidar.step_deg", "1e12")),
    ("step-361-set", ["run", "--set", "lidar.step_deg=361"], ["lidar.step_deg", "at most 360"]),
    ("step-huge-sweep",
     ["experiment", *SMALL, "--lidar-step", "1e12", "--out", "{dir}/out.csv"],
     ["lidar.step_deg", "at most 360"]),
    ("step-huge-replay", ["replay", *CSVS, *LEADER_CSV, "--step", "1e12", *REPLAY_OUT],
     ["--step", "at most"]),
    ("radius-huge-replay", ["replay", *CSVS, *LEADER_CSV, "--radius", "1e308", *REPLAY_OUT],
     ["--radius", "at most"]),
    ("heading-huge", BAD, ["leader.theta", "1e+06"], ("leader.theta", "1e15")),
    ("heading-huge-follower", BAD, ["followers[1].theta", "1e+06"],
     ("followers.1.theta", "-1e308")),
    ("nan-named", BAD, ["followers[0].x", "nan"], ("followers.0.x", "NaN")),
    ("heap-named", ["run", "--random", "12", "--solver", "heap"],
     ["--solver heap", "Heap limit (11)"]),
    ("title-mathtext", ["figure", "{dir}/r.csv", "--out", "{dir}/f.png", "--title", "$x^$"],
     ["--title", "mathtext"]),
    ("title-long", ["figure", "{dir}/r.csv", "--out", "{dir}/f.png", "--title", "t" * 201],
     ["--title", "at most 200"]),
    ("spread-without-random", ["run", "--spread", "150"], ["--spread", "only with --random"]),
    ("empty-item-step",
     ["experiment", *SMALL, "--lidar-step", "1,,2", "--out", "{dir}/out.csv"],
     ["--lidar-step", "an empty item in '1,,2'"]),
    ("empty-item-method", ["experiment", *SMALL[:4], "--method", "greedy,", *SMALL[6:],
                           "--out", "{dir}/out.csv"], ["--method", "an empty item"]),
    ("dask-address",
     ["experiment", *SMALL, "--executor", "dask://:x", "--out", "{dir}/out.csv"],
     ["executor", "dask://HOST:PORT"]),
]  # fmt: skip
for cid, argv, words, *file in LIMITS:
    if file:
        setup = _write("bad.json", _scenario_with(*file[0]))
    else:
        setup = _csv_set() if "replay" in argv else (_done_sweep if "figure" in argv else _none)
    case(f"limit-{cid}", argv, words, setup)
COLLISIONS = [
    ("log-on-scenario", ["--log-file", "{dir}/s.json", "run", "{dir}/s.json"],
     ["--log-file", "SCENARIO"], SCEN),
    ("log-on-output", ["--log-file", "{dir}/out.json", "run", "--json", "{dir}/out.json"],
     ["--log-file", "--json"], _none),
    ("log-on-csv", ["--log-file", "{dir}/r.csv", "summary", "{dir}/r.csv"],
     ["--log-file", "CSV"], _done_sweep),
    ("log-on-provenance", ["--log-file", "{dir}/r.csv.provenance.json", "summary", "{dir}/r.csv"],
     ["--log-file", "provenance"], _done_sweep),
    ("log-on-sweep",
     ["--log-file", "{dir}/out.csv", "experiment", *SMALL, "--out", "{dir}/out.csv"],
     ["--log-file", "--out"], _none),
    ("log-on-log", ["--log-file", "{dir}/csv/leader.csv", "replay", *CSVS, *LEADER_CSV],
     ["--log-file", "LOG"], _csv_set()),
    ("json-on-scenario", ["run", "{dir}/s.json", "--json", "{dir}/s.json"],
     ["--json", "the same file as SCENARIO"], SCEN),
    ("trajectory-on-scenario", ["run", "{dir}/s.json", "--trajectory", "{dir}/./s.json"],
     ["--trajectory", "SCENARIO"], SCEN),
    ("out-on-base", ["experiment", *SMALL, "--base", "{dir}/s.json", "--out", "{dir}/s.json"],
     ["--out", "--base"], SCEN),
    ("json-on-log", ["replay", *CSVS, *LEADER_CSV, "--json", "{dir}/csv/f1.csv"],
     ["--json", "LOG"], _csv_set()),
]  # fmt: skip
COLLISIONS += [
    ("app-log-on-scenario", ["@app", "--log-file", "{dir}/s.json", "{dir}/s.json"],
     ["--log-file", "SCENARIO"], SCEN),
    ("app-screenshot-on-scenario",
     ["@app", "{dir}/s.json", "--screenshot", "{dir}/s.json"], ["--screenshot", "SCENARIO"], SCEN),
    ("app-log-on-screenshot",
     ["@app", "--log-file", "{dir}/shot.png", "--screenshot", "{dir}/shot.png"],
     ["--log-file", "--screenshot"], _none),
]  # fmt: skip
for cid, argv, words, setup in COLLISIONS:
    case(f"collision-{cid}", argv, words, setup)


# --------------------------------------------------------------------------- the runner

SWEEP: dict[str, Path] = {}


@pytest.fixture(scope="module", autouse=True)
def finished_sweep(tmp_path_factory) -> None:
    """One small real sweep (4 trials), copied into the cases that resume or plot it."""
    d = tmp_path_factory.mktemp("sweep")
    out = d / "r.csv"
    argv = ["experiment", *SWEPT, "--out", str(out)]
    assert cli.main(argv) == 0
    SWEEP.update(csv=out, prov=d / "r.csv.provenance.json")


def _snapshot(d: Path) -> dict[str, bytes | None]:
    out: dict[str, bytes | None] = {}
    for p in sorted(d.rglob("*")):
        out[str(p.relative_to(d))] = None if p.is_dir() else p.read_bytes()
    return out


def test_the_corpus_is_large() -> None:
    assert len(CASES) >= 500
    assert len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize(
    ("argv", "words", "setup"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_refused_cleanly(tmp_path, capsys, monkeypatch, argv, words, setup) -> None:
    for name, data in VICTIMS.items():
        (tmp_path / name).write_bytes(data)
    setup(tmp_path)
    before = _snapshot(tmp_path)
    args = [a.replace("{dir}", str(tmp_path)) for a in argv]
    monkeypatch.chdir(tmp_path)
    try:
        if args[0] == "@app":
            code = app.main(args[1:])
        elif args[0] == "@app-smoke":
            monkeypatch.setenv("POLYFORM_QUIT_AFTER_FIRST_FRAME", "1")
            code = app.main(args[1:])
        else:
            code = cli.main(args)
    except SystemExit as exc:  # argparse's refusals
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.endswith("\n") and err.count("\n") == 1, f"not one line: {err!r}"
    assert "Traceback" not in err
    for w in words:
        assert w in err, f"{w!r} not in {err!r}"
    assert _snapshot(tmp_path) == before, "a refusal changed the files"
    if os.path.exists(tmp_path / "ro.json"):
        (tmp_path / "ro.json").chmod(0o644)


def test_a_held_lock_refuses_a_second_sweep(tmp_path, capsys) -> None:
    (tmp_path / "out.csv").write_bytes(VICTIMS["out.csv"])
    lock = tmp_path / "r.csv.lock"
    fd = os.open(lock, os.O_RDWR | os.O_CREAT)
    os.write(fd, b"4242\n")
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        before = _snapshot(tmp_path)
        code = cli.main(["experiment", *SMALL, "--out", str(tmp_path / "r.csv")])
        err = capsys.readouterr().err
    finally:
        os.close(fd)
    assert code == 2 and err.count("\n") == 1
    assert "another sweep (process 4242)" in err and "r.csv" in err
    assert _snapshot(tmp_path) == before
