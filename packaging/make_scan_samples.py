"""Write the sample LIDAR logs in ``resources/scans/`` (simulated, not recorded).

    python packaging/make_scan_samples.py          # write the files, then check them
    python packaging/make_scan_samples.py --check  # only check the committed files

Both samples are the sweeps of one seeded simulated scene, the built-in scenario
(`scenario.default_scenario`: a leader and five followers in a 500 x 500 arena), written
in the formats of real robots:

- ``formation-bag/``: a ROS 2 bag (sqlite3) written with ``rosbags``, one
  ``sensor_msgs/LaserScan`` topic per robot (``/leader/scan``, ``/f1/scan`` ... ``/f5/scan``),
  two sweeps each, in metres, 360 readings from ``angle_min`` 0 anticlockwise;
- ``rplidar/*.csv``: one RPLIDAR CSV per robot (``leader.csv``, ``f1.csv`` ...), as the
  ``rplidar`` package logs it: ``scan, quality, angle_deg, distance_mm``, clockwise
  degrees that jitter and do not fall on whole degrees, millimetres, and 5 % of the
  readings lost (quality 0, distance 0), two revolutions each.

``README.txt`` beside them names the scene, the seeds and the true poses. The check
replays both samples and fails when an estimate is farther from the truth than the
LIDAR resolves.
"""

from __future__ import annotations

import argparse
import math
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

from polyform_gui.core import lidar
from polyform_gui.core import replay as rp
from polyform_gui.core import scenario as sc

FOLDER = Path(__file__).resolve().parent.parent / "resources" / "scans"
BAG = "formation-bag"
CSV_FOLDER = "rplidar"
SEED = 7  # the sensor noise of the sweeps
SWEEPS = 2
LASERSCAN = "sensor_msgs/msg/LaserScan"
# A range on this grid (in cm) is a multiple of 2^-10 m, exact in a LaserScan's float32.
RESOLUTION = 25.0 / 256.0
DROPOUT = 0.05


def scene() -> sc.Scenario:
    """The simulated scene the samples are the sweeps of."""
    return sc.default_scenario()


def names(n_followers: int) -> list[str]:
    return ["leader"] + [f"f{k}" for k in range(1, n_followers + 1)]


def truth_in_leader_frame(s: sc.Scenario) -> np.ndarray:
    """Every follower's true pose in the leader's frame (x forward, y left), cm and rad."""
    poses = s.poses()
    x0, y0, t0 = poses[0]
    c, si = math.cos(t0), math.sin(t0)
    out = []
    for x, y, t in poses[1:]:
        dx, dy = x - x0, y - y0
        out.append(
            (c * dx + si * dy, -si * dx + c * dy, (t - t0 + math.pi) % (2 * math.pi) - math.pi)
        )
    return np.array(out)


def write_bag(folder: Path, s: sc.Scenario, rng: np.random.Generator) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    spec = lidar.LidarSpec(step_deg=1.0, noise_frac=s.lidar.noise_frac, resolution=RESOLUTION)
    arena = (s.arena.width, s.arena.height)
    sweeps = [lidar.sweep_all(s.poses(), s.robot.radius, spec, arena, rng) for _ in range(SWEEPS)]
    with Writer(folder, version=9) as w:
        for i, name in enumerate(names(s.n_followers)):
            conn = w.add_connection(f"/{name}/scan", LASERSCAN, typestore=ts)
            for k in range(SWEEPS):
                scan = sweeps[k][i]
                ranges = np.asarray(scan.ranges / 100.0, dtype=np.float32)  # cm -> m
                stamp = T["builtin_interfaces/msg/Time"](sec=k, nanosec=0)
                msg = T[LASERSCAN](
                    header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=f"{name}/laser"),
                    angle_min=0.0,
                    angle_max=float(math.radians(359.0)),
                    angle_increment=float(math.radians(1.0)),
                    time_increment=0.0,
                    scan_time=0.2,
                    range_min=s.lidar.min_range / 100.0,
                    range_max=s.lidar.max_range / 100.0,
                    ranges=ranges,
                    intensities=np.zeros(0, dtype=np.float32),
                )
                w.write(conn, k * 10**9 + i, ts.serialize_cdr(msg, LASERSCAN))


def write_csvs(folder: Path, s: sc.Scenario, rng: np.random.Generator) -> None:
    """One RPLIDAR CSV per robot. Each revolution is simulated on a 0.1-degree grid and a
    reading is the range of the grid direction nearest the angle written, so every row is
    a true (noisy) range."""
    folder.mkdir(parents=True)
    fine = lidar.LidarSpec(step_deg=0.1, noise_frac=s.lidar.noise_frac)
    arena = (s.arena.width, s.arena.height)
    for i, name in enumerate(names(s.n_followers)):
        rows = ["scan,quality,angle_deg,distance_mm"]
        for rev in range(SWEEPS):
            scan = lidar.sweep_one(s.poses(), i, s.robot.radius, fine, arena, rng)
            m = int(rng.integers(350, 370))
            cw = (rng.uniform(0, 1) + np.arange(m) * 360.0 / m + rng.uniform(-0.05, 0.05, m)) % 360
            k = np.rint(((360.0 - cw) % 360.0) / 0.1).astype(int) % 3600  # anticlockwise beam
            cw = (360.0 - k * 0.1) % 360.0
            mm = np.round(scan.ranges[k] * 10.0 / 0.25) * 0.25
            quality = np.full(k.shape, 47)
            lost = (rng.random(k.shape) < DROPOUT) | ~np.isfinite(mm)
            quality[lost], mm[lost] = 0, 0.0
            rows += [
                f"{rev + 1},{q},{a:.4f},{d:.2f}" for a, d, q in zip(cw, mm, quality, strict=True)
            ]
        (folder / f"{name}.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")


def readme(s: sc.Scenario) -> str:
    truth = truth_in_leader_frame(s)
    lines = [
        "SIMULATED LIDAR LOGS (not recorded on a robot)",
        "",
        "Made by packaging/make_scan_samples.py from the built-in scenario",
        f"(polyform_gui.core.scenario.default_scenario(): {s.n_followers} followers,",
        f"a {s.arena.width:g} x {s.arena.height:g} cm arena, robot radius {s.robot.radius:g} cm),",
        f"sensor noise seed {SEED} (numpy.random.default_rng({SEED})), range noise",
        f"{100 * s.lidar.noise_frac:g} % of the range.",
        "",
        f"{BAG}/  ROS 2 bag, sensor_msgs/LaserScan on /leader/scan, /f1/scan ...",
        f"        /f{s.n_followers}/scan,",
        f"        {SWEEPS} sweeps each, 360 readings of 1 degree from angle_min 0, metres.",
        f"{CSV_FOLDER}/  RPLIDAR CSV per robot (leader.csv, f1.csv ...): scan, quality, angle_deg",
        f"        (clockwise), distance_mm; {SWEEPS} revolutions each, jittering angles,",
        f"        {100 * DROPOUT:g} % of readings lost (quality 0, distance 0).",
        "",
        "The followers' true poses in the leader's frame (x forward, y left; cm, rad):",
    ]
    for k, (x, y, t) in enumerate(truth, start=1):
        lines.append(f"  f{k}: {x:8.2f} {y:8.2f} {t:7.4f}")
    lines += [
        "",
        "Replay them with:",
        f"  polyform replay {BAG} --leader /leader/scan",
        f"  polyform replay {CSV_FOLDER}/*.csv --leader {CSV_FOLDER}/leader.csv",
        "",
    ]
    return "\n".join(lines)


def check(folder: Path) -> list[str]:
    """What is wrong with the samples in ``folder`` (nothing: an empty list)."""
    s = scene()
    truth = truth_in_leader_frame(s)
    d = np.hypot(truth[:, 0], truth[:, 1])
    # half a beam across the line of sight, plus 4 range sigmas and the grid along it
    tol = d * math.radians(1.0) / 2 + 4 * s.lidar.noise_frac * d + 1.0
    problems = []
    csvs = sorted((folder / CSV_FOLDER).glob("*.csv"))
    for label, paths, leader in (
        ("bag", [folder / BAG], "/leader/scan"),
        ("csv", csvs, str(folder / CSV_FOLDER / "leader.csv")),
    ):
        rep = rp.replay(rp.open_scans(paths, leader), radius=s.robot.radius)
        by_name = {
            Path(f.source).stem if label == "csv" else f.source.split("/")[1]: f
            for f in rep.followers
        }
        for k in range(1, s.n_followers + 1):
            f = by_name.get(f"f{k}")
            if f is None or not f.localised:
                problems.append(f"{label}: f{k} not localised ({f.reason if f else 'missing'})")
                continue
            err = math.hypot(f.x - truth[k - 1, 0], f.y - truth[k - 1, 1])
            if err > tol[k - 1]:
                problems.append(f"{label}: f{k} {err:.2f} cm from the truth (> {tol[k - 1]:.2f})")
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check the committed files")
    args = parser.parse_args(argv)
    if not args.check:
        s = scene()
        rng = np.random.default_rng(SEED)
        with tempfile.TemporaryDirectory(dir=FOLDER.parent) as tmp:
            out = Path(tmp) / "scans"
            out.mkdir()
            write_bag(out / BAG, s, rng)
            write_csvs(out / CSV_FOLDER, s, rng)
            (out / "README.txt").write_text(readme(s), encoding="utf-8")
            if FOLDER.exists():
                shutil.rmtree(FOLDER)
            out.rename(FOLDER)
    problems = check(FOLDER)
    for p in problems:
        print(p, file=sys.stderr)
    if not problems:
        print(f"the samples in {FOLDER.name}/ replay within the LIDAR's resolution")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
