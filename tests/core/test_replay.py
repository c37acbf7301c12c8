"""Real sweeps in (core.replay): ROS 1 / ROS 2 LaserScan bags, RPLIDAR CSV logs and the
scan JSON, read back into `Scan` objects and localised.

The logs are made here from a known layout swept by the simulator's LIDAR
(`lidar.sweep_all` / `sweep_one`), written in each format's own convention by code of
this file (rosbags' writers for the bags; clockwise degrees and millimetres for the
CSV). The truth each replay is checked against is that layout, carried into the
leader's frame by hand.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from polyform_gui.core import lidar
from polyform_gui.core import replay as rp
from polyform_gui.core.identification import localize

# A leader and four followers in a 4 m square arena, each seen by the leader or by a
# follower the leader sees (the simulator localises all four from this layout).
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
NOISE = 0.01
# 25/256 cm: a range on this grid, in metres, is a multiple of 2^-10 and so exact in a
# LaserScan's float32 (and back): the bag holds the simulated ranges bit for bit.
RESOLUTION = 25.0 / 256.0
LASERSCAN = "sensor_msgs/msg/LaserScan"


def truth_in_leader_frame() -> np.ndarray:
    """The followers' poses relative to the leader (x forward, y left), by hand."""
    x0, y0, t0 = LAYOUT[0]
    c, s = math.cos(t0), math.sin(t0)
    out = []
    for x, y, t in LAYOUT[1:]:
        dx, dy = x - x0, y - y0
        dt = (t - t0 + math.pi) % (2 * math.pi) - math.pi
        out.append((c * dx + s * dy, -s * dx + c * dy, dt))
    return np.array(out)


def simulated(seed: int = 0, step_deg: float = 1.0) -> list[lidar.Scan]:
    spec = lidar.LidarSpec(step_deg=step_deg, noise_frac=NOISE, resolution=RESOLUTION)
    return lidar.sweep_all(LAYOUT, R, spec, ARENA, np.random.default_rng(seed))


def in_leader_frame(scans: list[lidar.Scan]) -> list[lidar.Scan]:
    """The same sweeps with the leader at the origin (what a replay localises from)."""
    return [
        lidar.Scan(s.angles, s.ranges, s.target, (0.0, 0.0, 0.0) if i == 0 else s.pose)
        for i, s in enumerate(scans)
    ]


def tolerances(step_deg: float = 1.0) -> tuple[np.ndarray, float]:
    """What the LIDAR can resolve, per follower: half a beam step across the line of
    sight at its distance from the leader plus one range sigma (1 % + 0.5 cm) along it;
    the heading from two bearings, each within half a step."""
    d = np.hypot(*truth_in_leader_frame()[:, :2].T)
    step = math.radians(step_deg)
    return d * step / 2 + NOISE * d + 0.5, step


def assert_near_truth(followers, n: int = 4, step_deg: float = 1.0) -> None:
    """The first ``n`` followers localised where the layout puts them, within what the
    LIDAR resolves (`tolerances`)."""
    truth = truth_in_leader_frame()[:n]
    assert len(followers) == n
    tol_xy, tol_th = tolerances(step_deg)
    for f, t, tol in zip(followers, truth, tol_xy[:n], strict=True):
        assert f.localised, f.reason
        assert math.hypot(f.x - t[0], f.y - t[1]) <= tol, (f.source, f.x, f.y, t)
        assert abs((f.theta - t[2] + math.pi) % (2 * math.pi) - math.pi) <= tol_th


# --------------------------------------------------------------------------- bag writing


def typestore(ros: int):
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS1_NOETIC if ros == 1 else Stores.ROS2_HUMBLE)


def laserscan(ts, ranges_m, angle_min: float, inc: float, sec: int, lo=0.15, hi=12.0):
    T = ts.types
    header_fields = {"stamp": T["builtin_interfaces/msg/Time"](sec=sec, nanosec=0)}
    if "seq" in T["std_msgs/msg/Header"].__dataclass_fields__:  # ROS 1's header
        header_fields["seq"] = sec
    ranges = np.asarray(ranges_m, dtype=np.float32)
    return T[LASERSCAN](
        header=T["std_msgs/msg/Header"](**header_fields, frame_id="laser"),
        angle_min=float(angle_min),
        angle_max=float(angle_min + inc * (ranges.shape[0] - 1)),
        angle_increment=float(inc),
        time_increment=0.0,
        scan_time=0.18,
        range_min=lo,
        range_max=hi,
        ranges=ranges,
        intensities=np.zeros(0, dtype=np.float32),
    )


def write_bag(path: Path, ros: int, topics: dict[str, list], extra: dict | None = None) -> Path:
    """A bag with ``topics`` {name: [LaserScan messages]}; ``extra`` {name: (type, msgs)}."""
    ts = typestore(ros)
    if ros == 1:
        from rosbags.rosbag1 import Writer

        writer, ser = Writer(path), ts.serialize_ros1
    else:
        from rosbags.rosbag2 import Writer

        writer, ser = Writer(path, version=9), ts.serialize_cdr
    with writer as w:
        for topic, msgs in topics.items():
            conn = w.add_connection(topic, LASERSCAN, typestore=ts)
            for k, m in enumerate(msgs):
                w.write(conn, (k + 1) * 10**9, ser(m, LASERSCAN))
        for topic, (kind, msgs) in (extra or {}).items():
            conn = w.add_connection(topic, kind, typestore=ts)
            for k, m in enumerate(msgs):
                w.write(conn, (k + 1) * 10**9, ser(m, kind))
    return path


# The LaserScan conventions a driver may use, as (angle_min, increment sign, reading k's
# beam of the simulated sweep): REP 103 anticlockwise from angle_min either way round.
CONVENTIONS = {
    "from_heading": (0.0, 1, lambda k, n: k),
    "from_minus_pi": (-math.pi, 1, lambda k, n: (k + n // 2) % n),
    "clockwise_order": (math.pi, -1, lambda k, n: (n // 2 - k) % n),
}


def scan_messages(ts, scan: lidar.Scan, convention: str, sweeps: int = 1) -> list:
    n = scan.n_beams
    angle_min, sign, beam = CONVENTIONS[convention]
    inc = np.float32(sign * 2 * math.pi / n)
    order = np.array([beam(k, n) for k in range(n)])
    ranges_m = scan.ranges[order] / 100.0  # cm -> m
    return [laserscan(ts, ranges_m, angle_min, float(inc), s) for s in range(sweeps)]


# --------------------------------------------------------------------------- ROS bags


def test_ros2_bag_round_trip_gives_the_in_memory_estimates(tmp_path: Path) -> None:
    scans = simulated(seed=1)
    ts = typestore(2)
    topics = {
        f"/robot{i}/scan": scan_messages(ts, s, "from_heading", 2) for i, s in enumerate(scans)
    }
    bag = write_bag(tmp_path / "scene", 2, topics)
    sset = rp.open_scans([bag], "/robot0/scan")
    assert sset.sources == tuple(topics)
    assert sset.step_deg == 1.0
    for got, want in zip(sset.scans, scans, strict=True):
        np.testing.assert_array_equal(got.ranges, want.ranges)  # float32 metres, exactly
        np.testing.assert_array_equal(got.angles, want.angles)
    rep = rp.replay(sset, R)
    mem = localize(in_leader_frame(scans), R, leader_pose=(0.0, 0.0, 0.0))
    for f, e in zip(rep.followers, mem.estimates, strict=True):
        assert e is not None and f.localised
        assert abs(f.x - e.x) <= 1e-9 and abs(f.y - e.y) <= 1e-9
        assert abs(f.theta - e.theta) <= 1e-9
    assert_near_truth(rep.followers)


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_ros1_bags_one_per_robot_in_each_convention(tmp_path: Path, convention: str) -> None:
    scans = simulated(seed=2)
    ts = typestore(1)
    paths = []
    for i, s in enumerate(scans):
        paths.append(
            write_bag(tmp_path / f"robot{i}.bag", 1, {"/scan": scan_messages(ts, s, convention)})
        )
    # the same topic in every bag: each robot is named by its file
    sset = rp.open_scans(paths, str(paths[0]))
    assert sset.sources == tuple(f"{p}:/scan" for p in paths)
    for got, want in zip(sset.scans, scans, strict=True):
        np.testing.assert_array_equal(got.ranges, want.ranges)
    rep = rp.replay(sset, R)
    mem = localize(in_leader_frame(scans), R, leader_pose=(0.0, 0.0, 0.0))
    for f, e in zip(rep.followers, mem.estimates, strict=True):
        assert e is not None
        assert max(abs(f.x - e.x), abs(f.y - e.y), abs(f.theta - e.theta)) <= 1e-9
    assert_near_truth(rep.followers)


def test_laserscan_units_and_invalid_returns(tmp_path: Path) -> None:
    """Metres to cm, and REP 117: +inf and above range_max are no return; NaN, -inf and
    below range_min are lost returns; angle_min + k * increment, anticlockwise."""
    n = 360
    r = np.full(n, np.inf)
    r[10] = 1.5  # 150 cm at 10 degrees left of the heading... after angle_min
    r[11] = np.nan
    r[12] = -np.inf
    r[13] = 0.1  # below range_min 0.15
    r[14] = 12.5  # above range_max 12
    r[15] = 12.0  # at range_max: kept
    ts = typestore(2)
    inc = np.float32(2 * math.pi / n)
    msg = laserscan(ts, r, math.radians(90.0), float(inc), 0)
    bag = write_bag(tmp_path / "one", 2, {"/scan": [msg]})
    (stream,) = rp.read_bag(bag)
    sweep = stream.sweeps[0]
    scan, binned = rp.to_scan(sweep, n)
    assert not binned.binned
    # reading k is at 90 + k degrees: beam 100 holds 150 cm, beam 105 1200 cm
    finite = np.flatnonzero(np.isfinite(scan.ranges))
    assert finite.tolist() == [100, 105]
    assert scan.ranges[100] == 150.0
    assert scan.ranges[105] == pytest.approx(1200.0, abs=1e-4)
    assert binned.lost == 3  # NaN, -inf, below range_min
    assert int(np.isnan(sweep.ranges).sum()) == 3
    assert int(np.isinf(sweep.ranges).sum()) == n - 3 - 2


def test_bag_messages_are_sweeps_in_order(tmp_path: Path) -> None:
    a, b = simulated(seed=3), simulated(seed=4)
    ts = typestore(2)
    topics = {
        f"/r{i}": scan_messages(ts, a[i], "from_heading") + scan_messages(ts, b[i], "from_heading")
        for i in range(len(a))
    }
    bag = write_bag(tmp_path / "two", 2, topics)
    second = rp.open_scans([bag / "two.db3"], "/r0", sweep=1)
    for got, want in zip(second.scans, b, strict=True):
        np.testing.assert_array_equal(got.ranges, want.ranges)
    with pytest.raises(rp.ScanError, match=r"/r0: has 2 complete sweep\(s\); --sweep 2"):
        rp.open_scans([bag], "/r0", sweep=2)


def test_rplidar_ros_laserscans_are_binned_onto_one_degree(tmp_path: Path) -> None:
    """The rplidar_ros driver's messages: n = 360 readings from -pi to +pi inclusive, so
    2 pi / 359 apart and on no whole-degree step; each reading is the simulated range
    of the 0.1-degree direction nearest its angle."""
    fine = lidar.LidarSpec(step_deg=0.1, noise_frac=NOISE)
    rng = np.random.default_rng(11)
    ts = typestore(2)
    inc = float(np.float32(2 * math.pi / 359))
    angles = -math.pi + inc * np.arange(360)
    k = np.rint(np.degrees(angles) / 0.1).astype(int) % 3600
    topics = {}
    for i in range(len(LAYOUT)):
        sweep = lidar.sweep_one(LAYOUT, i, R, fine, ARENA, rng)
        topics[f"/robot{i}/scan"] = [laserscan(ts, sweep.ranges[k] / 100.0, -math.pi, inc, 0)]
    bag = write_bag(tmp_path / "driver", 2, topics)
    sset = rp.open_scans([bag], "/robot0/scan")
    assert sset.step_deg == 1.0 and all(b.binned for b in sset.binning)
    # -pi and +pi are one direction: that beam keeps the nearer of its two readings
    assert all(b.merged >= 1 for b in sset.binning)
    assert_near_truth(rp.replay(sset, R).followers)


# --------------------------------------------------------------------------- RPLIDAR CSV


def rplidar_csv(path: Path, robot: int, rng: np.random.Generator, revolutions: int = 3) -> Path:
    """Robot ``robot``'s log as an RPLIDAR A1 writes it: about 360 readings a revolution
    at angles that do not fall on whole degrees and move from one revolution to the
    next, clockwise in degrees, distances in mm (to 0.25 mm), 5 % dropouts with quality
    0 and distance 0, and logging started a third of the way into the first revolution.

    Each revolution is simulated on a 0.1-degree grid and the reading is the range of
    the grid direction nearest the angle written, so every row is a true range."""
    fine = lidar.LidarSpec(step_deg=0.1, noise_frac=NOISE)
    rows = ["scan,quality,angle_deg,distance_mm"]
    for rev in range(revolutions):
        scan = lidar.sweep_one(LAYOUT, robot, R, fine, ARENA, rng)
        m = int(rng.integers(340, 380))
        cw = (rng.uniform(0, 1) + np.arange(m) * 360.0 / m + rng.uniform(-0.05, 0.05, m)) % 360
        if rev == 0:
            cw = cw[m // 3 :]
        k = np.rint(((360.0 - cw) % 360.0) / 0.1).astype(int) % 3600  # anticlockwise beam
        cw = (360.0 - k * 0.1) % 360.0
        mm = np.round(scan.ranges[k] * 10.0 / 0.25) * 0.25
        quality = np.full(k.shape, 47)
        lost = (rng.random(k.shape) < 0.05) | ~np.isfinite(mm)
        quality[lost], mm[lost] = 0, 0.0
        rows += [f"{rev},{q},{a:.4f},{d:.2f}" for a, d, q in zip(cw, mm, quality, strict=True)]
    path.write_text("\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rplidar_csv_scene_localises_within_the_lidar_resolution(tmp_path: Path, seed: int) -> None:
    rng = np.random.default_rng(seed)
    paths = [rplidar_csv(tmp_path / f"robot{i}.csv", i, rng) for i in range(len(LAYOUT))]
    sset = rp.open_scans(paths, str(paths[0]))
    assert sset.step_deg == 1.0  # no stated step: the A1's
    assert sset.skipped == (1,) * len(paths)  # the cut first revolution
    assert [sw.index for sw in sset.sweeps] == [1] * len(paths)
    assert all(b.binned for b in sset.binning)
    assert 0.0 < sset.dropout < 0.3
    rep = rp.replay(sset, R)
    assert_near_truth(rep.followers)


def test_rplidar_conventions_clockwise_degrees_millimetres(tmp_path: Path) -> None:
    """Hand-made revolutions: one reading per whole degree (clockwise), 2 m everywhere,
    except the rows looked at."""
    rows = ["angle_deg,distance_mm,quality,scan"]  # any column order
    for rev in range(3):
        for deg in range(360):
            d, q = 2000.0, 30
            if deg == 90:
                d = 1000.0  # clockwise 90 = anticlockwise 270: 100 cm
            elif deg == 10:
                q = 0  # a lost return, whatever its distance
            elif deg == 20:
                d = 0.0  # no measurement
            elif deg == 30:
                d = 100.0  # 10 cm: below the A1's 15 cm
            elif deg == 40:
                d = 13000.0  # beyond 12 m
            rows.append(f"{deg},{d},{q},{rev}")
    path = tmp_path / "hand.csv"
    path.write_text("\n".join(rows) + "\n")
    (stream,) = rp.read_rplidar_csv(path)
    assert stream.skipped == 0 and len(stream.sweeps) == 3
    scan, binned = rp.to_scan(stream.sweeps[0], 360)
    assert not binned.binned
    assert scan.ranges[270] == 100.0
    assert scan.ranges[0] == 200.0 and scan.ranges[1] == 200.0  # cw 359 = ccw 1
    # cw 10, 20, 30 -> ccw 350, 340, 330: lost; cw 40 -> ccw 320: no return
    assert np.isinf(scan.ranges[[350, 340, 330, 320]]).all()
    assert binned.lost == 3
    assert int(np.isfinite(scan.ranges).sum()) == 356


def test_rplidar_headerless_csv_and_incomplete_log(tmp_path: Path) -> None:
    path = tmp_path / "bare.csv"
    path.write_text("".join(f"0,15,{d * 2},1500\n" for d in range(90)))  # a quarter turn
    with pytest.raises(rp.ScanError, match="no complete revolution"):
        rp.read_rplidar_csv(path)
    path.write_text("".join(f"{s},15,{d},1500\n" for s in range(2) for d in range(360)))
    (stream,) = rp.read_rplidar_csv(path)
    assert [sw.index for sw in stream.sweeps] == [0, 1]
    np.testing.assert_array_equal(rp.to_scan(stream.sweeps[1], 360)[0].ranges, 150.0)


# --------------------------------------------------------------------------- scan JSON


def test_scan_json_round_trip_is_exact(tmp_path: Path) -> None:
    scans = simulated(seed=5)
    path = tmp_path / "scans.json"
    path.write_text(rp.scans_json(scans, ["L", "a", "b", "c", "d"]))
    sset = rp.open_scans([path], "L")
    for got, want in zip(sset.scans, scans, strict=True):
        np.testing.assert_array_equal(got.ranges, want.ranges)
    rep = rp.replay(sset, R)
    mem = localize(in_leader_frame(scans), R, leader_pose=(0.0, 0.0, 0.0))
    assert [(f.x, f.y, f.theta) for f in rep.followers] == [
        (e.x, e.y, e.theta) for e in mem.estimates if e is not None
    ]
    assert_near_truth(rep.followers)


def test_scan_json_without_angles_and_with_nulls(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    path.write_text(
        '{"format": "polyform-scans", "version": 1, "robots": [{"name": "x", "sweeps": '
        '[{"ranges": [100, null, 0, 50.5]}]}]}'
    )
    (stream,) = rp.read_scans_json(path)
    scan, b = rp.to_scan(stream.sweeps[0], 4)
    assert scan.ranges[0] == 100.0 and scan.ranges[3] == 50.5
    assert np.isinf(scan.ranges[1]) and np.isinf(scan.ranges[2])
    assert b.lost == 1  # the zero


# --------------------------------------------------------------------------- onto one step


def test_binning_keeps_the_nearest_return_of_each_beam() -> None:
    deg = np.radians
    sweep = rp.Sweep(
        angles=deg(np.array([0.4, 0.6, 1.2, 359.7, 2.0])),
        ranges=np.array([100.0, 90.0, 80.0, 70.0, np.nan]),
        index=0,
    )
    scan, b = rp.to_scan(sweep, 360)
    assert b.binned and b.merged == 2
    assert scan.ranges[0] == 70.0  # 0.4 and 359.7 degrees: the nearer
    assert scan.ranges[1] == 80.0  # 0.6 and 1.2 degrees
    assert np.isinf(scan.ranges[2])  # only a lost return there
    assert int(np.isfinite(scan.ranges).sum()) == 2


@given(
    st.lists(
        st.tuples(
            st.floats(0.0, 359.999, allow_nan=False),
            st.one_of(st.floats(1.0, 1000.0), st.just(math.inf), st.just(math.nan)),
        ),
        min_size=1,
        max_size=60,
    ),
    st.sampled_from([1.0, 2.0, 5.0, 45.0]),
)
def test_binning_matches_a_beam_by_beam_loop(readings, step_deg) -> None:
    # a reading halfway between two beams may go to either: leave ties out
    assume(all(abs((a / step_deg) % 1.0 - 0.5) > 1e-6 for a, _ in readings))
    n = int(round(360 / step_deg))
    a = np.radians(np.array([r[0] for r in readings]))
    r = np.array([x[1] for x in readings])
    sweep = rp.Sweep(angles=a, ranges=r, index=0, step=math.radians(step_deg))
    scan, _ = rp.to_scan(sweep, n)
    want = np.full(n, np.inf)
    for ang, rng in readings:
        # the beam whose centre is nearest, by angular distance round the circle
        dist = [abs((ang - k * step_deg + 180) % 360 - 180) for k in range(n)]
        k = int(np.argmin(dist))
        if math.isfinite(rng):
            want[k] = min(want[k], rng)
    np.testing.assert_array_equal(scan.ranges, want)


def test_sparse_readings_and_strict_step_are_refused() -> None:
    coarse = rp.Sweep(
        angles=np.radians(np.arange(144) * 2.5 + 0.3), ranges=np.full(144, 100.0), index=0
    )
    with pytest.raises(rp.ScanError, match=r"2.5 degrees apart cannot be binned onto a 1-degree"):
        rp.to_scan(coarse, 360)
    off = rp.Sweep(angles=np.radians(np.arange(360) + 0.3), ranges=np.full(360, 100.0), index=0)
    with pytest.raises(
        rp.ScanError, match=r"^sweep 0: reading 0: angle 0.3 degrees is not on the 1-degree"
    ):
        rp.to_scan(off, 360, binning=False)
    # on the step but every other beam: refused as well
    every_other = rp.Sweep(
        angles=np.radians(np.arange(0, 360, 2.0)), ranges=np.full(180, 1.0), index=0
    )
    with pytest.raises(rp.ScanError, match=r"readings 2 degrees apart cannot be binned"):
        rp.to_scan(every_other, 360)
    assert rp.to_scan(every_other, 180)[0].n_beams == 180
    # on the step, strictness changes nothing
    on = rp.Sweep(angles=np.radians(np.arange(360.0)), ranges=np.full(360, 100.0), index=0)
    assert not rp.to_scan(on, 360, binning=False)[1].binned


def test_mismatched_beam_counts_are_refused_unless_a_step_is_given(tmp_path: Path) -> None:
    one, half = simulated(seed=6, step_deg=1.0), simulated(seed=6, step_deg=0.5)
    path = tmp_path / "mixed.json"
    path.write_text(rp.scans_json([one[0], half[1], one[2], one[3], one[4]]))
    with pytest.raises(rp.ScanError, match=r"mismatched beam counts: .*F1 720 beams"):
        rp.open_scans([path], "leader")
    sset = rp.open_scans([path], "leader", step_deg=1.0)
    assert {s.n_beams for s in sset.scans} == {360}
    # 0.5-degree beams: the even ones are 1-degree beams, the odd ones fall between two
    assert sset.binning[1].binned and not sset.binning[0].binned
    f1 = sset.scans[1].ranges
    fine = half[1].ranges
    for k in (0, 90, 200):
        near = [fine[(2 * k + d) % 720] for d in (-1, 0, 1)]
        assert f1[k] >= min(near) and f1[k] <= fine[2 * k]


# --------------------------------------------------------------------------- sources


def test_leader_by_topic_file_or_label(tmp_path: Path) -> None:
    scans = simulated(seed=7)
    ts = typestore(2)
    a = write_bag(
        tmp_path / "a",
        2,
        {f"/r{i}": scan_messages(ts, scans[i], "from_heading") for i in (0, 1, 2)},
    )
    b = write_bag(tmp_path / "b", 2, {"/scan": scan_messages(ts, scans[3], "from_heading")})
    c = write_bag(
        tmp_path / "c.bag", 1, {"/scan": scan_messages(typestore(1), scans[4], "from_heading")}
    )
    streams = rp.read_logs([a, b, c])
    assert [s.source for s in streams] == ["/r0", "/r1", "/r2", f"{b}:/scan", f"{c}:/scan"]
    assert rp.find_leader(streams, "/r1") == 1
    assert rp.find_leader(streams, str(c)) == 4
    assert rp.find_leader(streams, f"{b}:/scan") == 3
    with pytest.raises(rp.ScanError, match=r"--leader: /scan is in several logs"):
        rp.find_leader(streams, "/scan")
    with pytest.raises(rp.ScanError, match=r"--leader: .*a holds 3 robots"):
        rp.find_leader(streams, str(a))
    rep = rp.replay(rp.scan_set(streams, 0), R)
    assert [f.source for f in rep.followers] == ["/r1", "/r2", f"{b}:/scan", f"{c}:/scan"]
    assert_near_truth(rep.followers)


def test_a_follower_that_cannot_be_placed_says_why(tmp_path: Path) -> None:
    """F4's sweep replaced: by a ring (a round room, no disc in it), then by its sweep
    of the empty arena (every robot gone from it: walls and corners only)."""
    scans = simulated(seed=8)
    ring = lidar.Scan(scans[4].angles, np.full(360, 150.0), scans[4].target, scans[4].pose)
    alone = lidar.sweep_one(LAYOUT[[4]], 0, R, lidar.LidarSpec(), ARENA, np.random.default_rng(0))
    path = tmp_path / "s.json"
    reasons = []
    for swap in (ring, alone):
        path.write_text(rp.scans_json([*scans[:4], swap]))
        rep = rp.replay(rp.open_scans([path], "leader"), R)
        assert [f.localised for f in rep.followers] == [True, True, True, False]
        last = rep.followers[-1]
        assert last.x is None and last.sigma is None
        data = rp.replay_dict(rep)["followers"][-1]
        assert data["localised"] is False and data["x"] is None
        assert data["reason"] == last.reason
        reasons.append(last.reason or "")
        assert_near_truth(rep.followers[:3], n=3)
    assert reasons[0].startswith("its sweep shows no robot-sized disc")
    # what is left of the empty arena's sweep matches no robot's sighting by distance
    assert "no mutual sighting" in reasons[1]


def test_arena_poses_put_the_estimates_around_a_placed_leader(tmp_path: Path) -> None:
    """Placing the leader where the layout has it gives back the layout's poses."""
    scans = simulated(seed=9)
    path = tmp_path / "s.json"
    path.write_text(rp.scans_json(scans))
    rep = rp.replay(rp.open_scans([path], "leader"), R)
    poses = rp.arena_poses(rep, tuple(LAYOUT[0]))
    np.testing.assert_array_equal(poses[0], LAYOUT[0])
    tol_xy, tol_th = tolerances()
    err = np.hypot(*(poses[1:, :2] - LAYOUT[1:, :2]).T)
    assert np.all(err <= tol_xy)
    dth = (poses[1:, 2] - LAYOUT[1:, 2] + math.pi) % (2 * math.pi) - math.pi
    assert np.all(np.abs(dth) <= tol_th)
    # each follower's returns drawn from its placed pose land where its true pose puts them
    placed = rp.placed_scans(rep, tuple(LAYOUT[0]))
    for got, true in zip(placed[1:], scans[1:], strict=True):
        d = np.hypot(*(got.points() - true.points()).T)
        reach = np.hypot(*true.points_local().T)
        bound = np.max(err) + reach * tol_th
        assert np.all(d <= bound)


def test_replay_steps_report_progress_and_return_the_replay(tmp_path: Path) -> None:
    rng = np.random.default_rng(4)
    paths = [rplidar_csv(tmp_path / f"robot{i}.csv", i, rng) for i in range(len(LAYOUT))]
    steps = rp.replay_steps(paths, str(paths[0]), R)
    seen = []
    while True:
        try:
            seen.append(next(steps))
        except StopIteration as done:
            rep = done.value
            break
    assert seen == [("read", i / 5) for i in range(5)] + [("localise", 0.0)]
    assert rep.scans.sources == tuple(str(p) for p in paths)
    assert_near_truth(rep.followers)
