"""``polyform replay``: real sweeps through the leader's localisation from the command
line, and every kind of bad log refused with one line and exit code 2.

The logs are made here: a ROS 2 bag of a known layout swept by the simulator's LIDAR
(written with rosbags), RPLIDAR CSV rows and scan JSON by hand.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from polyform_gui import cli
from polyform_gui.core import lidar
from polyform_gui.core import scenario as sc

LAYOUT = np.array(
    [
        [200.0, 200.0, 0.4],
        [300.0, 230.0, 1.2],
        [150.0, 300.0, -2.0],
        [120.0, 140.0, 2.9],
        [260.0, 110.0, -0.7],
    ]
)
ARENA = (400.0, 400.0)
R = 10.0
LASERSCAN = "sensor_msgs/msg/LaserScan"


def _store():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def _laserscan(ts, ranges_m, inc: float = 2 * math.pi / 360, angle_min: float = 0.0):
    T = ts.types
    r = np.asarray(ranges_m, dtype=np.float32)
    return T[LASERSCAN](
        header=T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="laser"
        ),
        angle_min=angle_min,
        angle_max=angle_min + inc * (r.shape[0] - 1),
        angle_increment=inc,
        time_increment=0.0,
        scan_time=0.18,
        range_min=0.15,
        range_max=12.0,
        ranges=r,
        intensities=np.zeros(0, dtype=np.float32),
    )


def _bag(path: Path, scans: dict[str, list], extra: dict | None = None) -> Path:
    """A ROS 2 bag: LaserScan ``scans`` {topic: [messages]}, ``extra`` {topic: (type, msgs)}."""
    from rosbags.rosbag2 import Writer

    ts = _store()
    with Writer(path, version=9) as w:
        for topic, msgs in scans.items():
            conn = w.add_connection(topic, LASERSCAN, typestore=ts)
            for k, m in enumerate(msgs):
                w.write(conn, (k + 1) * 10**9, ts.serialize_cdr(m, LASERSCAN))
        for topic, (kind, msgs) in (extra or {}).items():
            conn = w.add_connection(topic, kind, typestore=ts)
            for k, m in enumerate(msgs):
                w.write(conn, (k + 1) * 10**9, ts.serialize_cdr(m, kind))
    return path


def _scene_bag(path: Path, seed: int = 0) -> Path:
    spec = lidar.LidarSpec(noise_frac=0.01)
    scans = lidar.sweep_all(LAYOUT, R, spec, ARENA, np.random.default_rng(seed))
    ts = _store()
    return _bag(
        path, {f"/robot{i}/scan": [_laserscan(ts, s.ranges / 100.0)] for i, s in enumerate(scans)}
    )


def _truth() -> np.ndarray:
    x0, y0, t0 = LAYOUT[0]
    c, s = math.cos(t0), math.sin(t0)
    rows = []
    for x, y, t in LAYOUT[1:]:
        rows.append((c * (x - x0) + s * (y - y0), -s * (x - x0) + c * (y - y0), t - t0))
    return np.array(rows)


def _check_poses(followers: list[dict]) -> None:
    """Within half a 1-degree beam at the distance plus a range sigma, the heading within
    a step (as tests/core/test_replay.py reasons)."""
    assert len(followers) == 4
    for f, (x, y, th) in zip(followers, _truth(), strict=True):
        assert f["localised"] is True and f["reason"] is None
        d = math.hypot(x, y)
        assert math.hypot(f["x"] - x, f["y"] - y) <= d * math.radians(0.5) + 0.01 * d + 0.5
        assert abs((f["theta"] - th + math.pi) % (2 * math.pi) - math.pi) <= math.radians(1)
        assert f["sigma"] is None or 0 <= f["sigma"] < R


def test_replay_prints_the_poses_and_writes_json(tmp_path: Path, capsys) -> None:
    bag = _scene_bag(tmp_path / "scene")
    out = tmp_path / "poses.json"
    assert cli.main(["replay", str(bag), "--leader", "/robot0/scan", "--json", str(out)]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0].startswith("leader /robot0/scan (/robot0/scan: message 0); 360 beams")
    assert [line.split()[0] for line in text[2:]] == [f"/robot{i}/scan" for i in (1, 2, 3, 4)]
    data = json.loads(out.read_text())
    assert data["format"] == "polyform-replay" and data["leader"] == "/robot0/scan"
    assert data["step_deg"] == 1.0 and data["beams"] == 360 and data["radius"] == R
    assert [f["source"] for f in data["followers"]] == [f"/robot{i}/scan" for i in (1, 2, 3, 4)]
    _check_poses(data["followers"])
    # the printed table shows the same numbers
    for line, f in zip(text[2:], data["followers"], strict=True):
        cols = line.split()
        assert float(cols[1]) == pytest.approx(f["x"], abs=0.006)
        assert float(cols[3]) == pytest.approx(f["theta"], abs=6e-5)


def test_replay_json_to_stdout_and_scenario_settings(tmp_path: Path, capsys) -> None:
    bag = _scene_bag(tmp_path / "scene", seed=1)
    s = sc.default_scenario()
    scen = tmp_path / "s.json"
    sc.save(s, scen)
    # the default scenario has a different number of followers than these four logs
    rc = cli.main(["replay", str(bag), "--leader", "/robot0/scan", "--scenario", str(scen)])
    err = capsys.readouterr().err
    assert rc == 2 and f"has {s.n_followers} followers and the logs hold 4 (/robot1/scan" in err
    s4 = sc.random_scenario(4, 200.0, np.random.default_rng(0))
    sc.save(sc.apply_overrides(s4, {"lidar.step_deg": 2.0}), scen)
    rc = cli.main(["replay", str(bag), "--leader", "/robot0/scan", "--scenario", str(scen)])
    rc2 = cli.main(["replay", str(bag), "--leader", "/robot0/scan", "--json", "-", "--step", "2"])
    assert rc == rc2 == 0
    out = capsys.readouterr().out
    table, js = out.split("\n", 2)[:2], out[out.index("{") :]
    assert "180 beams, a 2-degree step" in table[0]
    data = json.loads(js)
    assert data["beams"] == 180 and all(r["binned"] for r in data["robots"])
    assert all(f["localised"] for f in data["followers"])


# --------------------------------------------------------------------------- bad input


def _write(name: str, text: str | bytes) -> Callable[[Path], None]:
    def setup(d: Path) -> None:
        p = d / name
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text)

    return setup


def _rows(revolutions: int = 2, bad: tuple[int, str] | None = None) -> str:
    """RPLIDAR rows, one per whole degree; ``bad`` = (row number, replacement line)."""
    lines = ["scan,quality,angle_deg,distance_mm"]
    lines += [f"{s},20,{d},1500" for s in range(revolutions) for d in range(360)]
    if bad is not None:
        lines[bad[0]] = bad[1]
    return "\n".join(lines) + "\n"


def _files(**texts: str) -> Callable[[Path], None]:
    def setup(d: Path) -> None:
        for name, text in texts.items():
            (d / f"{name}.csv" if "." not in name else d / name).write_text(text)

    return setup


def _scan_json(robots: list[dict]) -> str:
    return json.dumps({"format": "polyform-scans", "version": 1, "robots": robots})


def _ring(name: str, n: int = 360) -> dict:
    return {"name": name, "sweeps": [{"ranges": [150.0] * n}]}


def _bag_setup(name: str, **kwargs) -> Callable[[Path], None]:
    def setup(d: Path) -> None:
        ts = _store()
        String = ts.types["std_msgs/msg/String"]
        chatter = {"/chatter": ("std_msgs/msg/String", [String(data="hi")])}
        if kwargs.get("scene"):
            _scene_bag(d / name)
        elif kwargs.get("strings"):
            _bag(d / name, {}, chatter)
        elif kwargs.get("mixed"):  # the scene, and a bag of a LaserScan and a String topic
            _scene_bag(d / "scene")
            _bag(d / name, {"/scan": [_laserscan(ts, np.full(360, 1.5))]}, chatter)
        elif kwargs.get("empty_topic"):
            _bag(d / name, {"/scan": [], "/other": [_laserscan(ts, np.full(360, 1.5))]})
        elif kwargs.get("truncated"):
            from rosbags.rosbag1 import Writer

            with Writer(d / "whole.bag") as w:
                conn = w.add_connection("/scan", LASERSCAN, typestore=ts)
                w.write(conn, 1, ts.serialize_ros1(_laserscan(ts, np.full(360, 1.5)), LASERSCAN))
            raw = (d / "whole.bag").read_bytes()
            (d / "whole.bag").unlink()
            (d / name).write_bytes(raw[: len(raw) // 2])
        elif kwargs.get("zero_increment"):
            _bag(d / name, {"/scan": [_laserscan(ts, np.full(360, 1.5), inc=0.0)]})

    return setup


LEAD = ["--leader", "L"]
# (id, arguments after "replay" ({d} is the case's folder), words the line must hold, setup)
CASES: list[tuple[str, list[str], list[str], Callable[[Path], None] | None]] = [
    ("missing file", ["{d}/nope.bag", *LEAD], ["nope.bag", "no such file"], None),
    (
        "unknown format",
        ["{d}/scan.txt", *LEAD],
        ["scan.txt", "cannot tell its format"],
        _write("scan.txt", "hello"),
    ),
    (
        "text as bag",
        ["{d}/t.bag", *LEAD],
        ["t.bag", "not a readable ROS bag"],
        _write("t.bag", "not a bag at all"),
    ),
    (
        "truncated bag",
        ["{d}/cut.bag", *LEAD],
        ["cut.bag", "not a readable ROS bag"],
        _bag_setup("cut.bag", truncated=True),
    ),
    ("folder not a bag", ["{d}", *LEAD], ["folder without metadata.yaml"], None),
    (
        "no laserscan topic",
        ["{d}/chat", *LEAD],
        ["chat", "no sensor_msgs/LaserScan topic", "/chatter (std_msgs/msg/String)"],
        _bag_setup("chat", strings=True),
    ),
    (
        "empty topic",
        ["{d}/e", *LEAD],
        ["e: /scan: the topic has no messages"],
        _bag_setup("e", empty_topic=True),
    ),
    (
        "zero increment",
        ["{d}/z", *LEAD],
        ["z: /scan: message 0: angle_increment: must not be 0 (got 0.0)"],
        _bag_setup("z", zero_increment=True),
    ),
    (
        "leader absent",
        ["{d}/scene", "--leader", "/robot9/scan"],
        ["--leader: /robot9/scan is none of the logs' robots", "/robot0/scan"],
        _bag_setup("scene", scene=True),
    ),
    (
        "leader of another type",
        ["{d}/scene", "{d}/chat", "--leader", "/chatter"],
        ["chat: --leader /chatter: the topic is std_msgs/msg/String, not sensor_msgs/msg/Laser"],
        _bag_setup("chat", mixed=True),
    ),
    (
        "one robot only",
        ["{d}/a.csv", "--leader", "{d}/a.csv"],
        ["a.csv", "is the only robot"],
        _write("a.csv", _rows()),
    ),
    (
        "log given twice",
        ["{d}/a.csv", "{d}/a.csv", "--leader", "{d}/a.csv"],
        ["a.csv", "is given twice"],
        _write("a.csv", _rows()),
    ),
    (
        "csv missing column",
        ["{d}/m.csv", *LEAD],
        ["m.csv: line 1: missing column distance_mm", "scan, quality, angle_deg"],
        _write("m.csv", "scan,quality,angle_deg\n0,10,1.0\n"),
    ),
    (
        "csv not a number",
        ["{d}/x.csv", *LEAD],
        ["x.csv: line 5: distance_mm: must be a number (got 'far')"],
        _write("x.csv", _rows(bad=(4, "0,20,3,far"))),
    ),
    (
        "csv nan angle",
        ["{d}/n.csv", *LEAD],
        ["n.csv: line 3: angle_deg: must be a finite number (got nan)"],
        _write("n.csv", _rows(bad=(2, "0,20,nan,1500"))),
    ),
    (
        "csv negative distance",
        ["{d}/n.csv", *LEAD],
        ["n.csv: line 4: distance_mm: must be >= 0 (got -3.0)"],
        _write("n.csv", _rows(bad=(3, "0,20,2,-3"))),
    ),
    (
        "csv short row",
        ["{d}/s.csv", *LEAD],
        ["s.csv: line 4: 2 fields, the header has 4"],
        _write("s.csv", _rows(bad=(3, "0,20"))),
    ),
    (
        "csv scan goes back",
        ["{d}/b.csv", *LEAD],
        ["b.csv: line 400: scan: goes back from 1: the rows must be in recording order (got 0)"],
        _write("b.csv", _rows(bad=(399, "0,20,5,1500"))),
    ),
    (
        "csv scan not whole",
        ["{d}/w.csv", *LEAD],
        ["w.csv: line 2: scan: must be a whole number >= 0 (got '1e999')"],
        _write("w.csv", _rows(bad=(1, "1e999,20,0,1500"))),
    ),
    (
        "csv field too long",
        ["{d}/f.csv", *LEAD],
        ["f.csv: line 2: not a CSV row (field larger than field limit"],
        _write("f.csv", 'scan,quality,angle_deg,distance_mm\n0,1,2,"' + "9" * 200_000 + '"\n'),
    ),
    (
        "json huge number",
        ["{d}/h.json", *LEAD],
        ["h.json: robots[0].sweeps[0].ranges[1]: is too large"],
        _write("h.json", _scan_json([{"name": "L", "sweeps": [{"ranges": [1, 10**400]}]}])),
    ),
    ("csv empty", ["{d}/e.csv", *LEAD], ["e.csv: the CSV has no rows"], _write("e.csv", "")),
    (
        "csv header only",
        ["{d}/h.csv", *LEAD],
        ["h.csv: the CSV has a header and no rows"],
        _write("h.csv", "scan,quality,angle_deg,distance_mm\n"),
    ),
    (
        "csv binary",
        ["{d}/bin.csv", *LEAD],
        ["bin.csv: line 1: not UTF-8 text (byte 0xff)"],
        _write("bin.csv", b"\xff\xfe\x00garbage"),
    ),
    (
        "csv incomplete",
        ["{d}/q.csv", *LEAD],
        ["q.csv: no complete revolution"],
        _write("q.csv", "".join(f"0,10,{a},900\n" for a in range(100))),
    ),
    (
        "json malformed",
        ["{d}/m.json", *LEAD],
        ["m.json: line 1: not valid JSON"],
        _write("m.json", '{"format": '),
    ),
    (
        "json wrong format",
        ["{d}/w.json", *LEAD],
        ["w.json: format: must be 'polyform-scans' (got 'polyform-report')"],
        _write("w.json", '{"format": "polyform-report", "version": 1}'),
    ),
    (
        "json range not a number",
        ["{d}/r.json", *LEAD],
        ["r.json: robots[1].sweeps[0].ranges[2]: must be a number or null (got 'a')"],
        _write(
            "r.json",
            _scan_json([_ring("L"), {"name": "F", "sweeps": [{"ranges": [1, 2, "a", 4]}]}]),
        ),
    ),
    (
        "json nan angle",
        ["{d}/a.json", *LEAD],
        ["a.json: robots[0].sweeps[0].angles[1]: must be a finite number (got nan)"],
        _write(
            "a.json",
            '{"format": "polyform-scans", "version": 1, "robots": [{"name": "L", '
            '"sweeps": [{"ranges": [1, 2], "angles": [0, NaN]}]}]}',
        ),
    ),
    (
        "json angles length",
        ["{d}/l.json", *LEAD],
        ["l.json: robots[0].sweeps[0].angles: has 1 values for 2 ranges"],
        _write(
            "l.json", _scan_json([{"name": "L", "sweeps": [{"ranges": [1, 2], "angles": [0]}]}])
        ),
    ),
    (
        "mismatched beam counts",
        ["{d}/mix.json", *LEAD],
        ["mismatched beam counts: L, G 360 beams; F 720 beams: give --step"],
        _write("mix.json", _scan_json([_ring("L"), _ring("F", 720), _ring("G")])),
    ),
    (
        "too sparse to bin",
        ["{d}/L.csv", "{d}/F.csv", "--leader", "{d}/L.csv"],
        ["F.csv: scan 0: readings 3 degrees apart cannot be binned onto a 1-degree step"],
        _files(L=_rows(), F="".join(f"0,9,{a + 0.5},900\n" for a in range(0, 360, 3))),
    ),
    (
        "off the step with --no-bin",
        ["{d}/L.csv", "{d}/F.csv", "--leader", "{d}/L.csv", "--no-bin"],
        ["F.csv: scan 0: reading 0: angle 359.5 degrees is not on the 1-degree step"],
        _files(L=_rows(), F="".join(f"0,9,{a + 0.5},900\n" for a in range(360))),
    ),
    (
        "sweep beyond the log",
        ["{d}/L.csv", "{d}/F.csv", "--leader", "{d}/L.csv", "--sweep", "2"],
        ["L.csv: has 2 complete sweep(s); --sweep 2"],
        _files(L=_rows(), F=_rows(3)),
    ),
    (
        "step not dividing 360",
        ["{d}/L.csv", "{d}/F.csv", "--leader", "{d}/L.csv", "--step", "7"],
        ["step: must divide 360 degrees (got 7.0)"],
        _files(L=_rows(), F=_rows()),
    ),
    (
        "a robot's log missing",
        ["{d}/L.csv", "{d}/F.csv", "--leader", "{d}/L.csv", "--followers", "2"],
        ["followers: --followers says 2 followers and the logs hold 1 (", "F.csv): is a robot's"],
        _files(L=_rows(), F=_rows()),
    ),
    (
        "negative radius",
        ["{d}/L.csv", *LEAD, "--radius", "-1"],
        ["--radius", "must be a positive finite number (got '-1')"],
        None,
    ),
    (
        "bad scenario",
        ["{d}/L.csv", "{d}/F.csv", "--leader", "{d}/L.csv", "--scenario", "{d}/s.json"],
        ["s.json: format: must be 'polyform-scenario'"],
        _files(L=_rows(), F=_rows(), **{"s.json": json.dumps({"robot": {"radius": -5}})}),
    ),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, capsys, case) -> None:
    _, args, words, setup = case
    d = tmp_path / "case"
    d.mkdir()
    if setup is not None:
        setup(d)
    before = sorted(p.name for p in d.iterdir())
    out = tmp_path / "out.json"
    argv = ["replay", *(a.replace("{d}", str(d)) for a in args), "--json", str(out)]
    try:
        rc = cli.main(argv)
    except SystemExit as exc:  # argparse refusals
        rc = exc.code
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert rc == 2, cap.err
    assert len(lines) == 1, cap.err
    assert "Traceback" not in cap.err and cap.out == ""
    for w in words:
        assert w.replace("{d}", str(d)) in lines[0], lines[0]
    assert not out.exists()
    assert sorted(p.name for p in d.iterdir()) == before
