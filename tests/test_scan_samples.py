"""The sample LIDAR logs in ``resources/scans/``: simulated, labelled so, what
packaging/make_scan_samples.py makes, and replayed near the scene's true poses."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from polyform_gui.core import replay as rp  # noqa: E402
from polyform_gui.core import scenario as sc  # noqa: E402
from polyform_gui.samples import resource_path  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FOLDER = resource_path("scans")


def _maker():
    path = ROOT / "packaging" / "make_scan_samples.py"
    spec = importlib.util.spec_from_file_location("make_scan_samples", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _bag_messages(path: Path) -> dict[str, list[np.ndarray]]:
    from rosbags.highlevel import AnyReader

    out: dict[str, list[np.ndarray]] = {}
    with AnyReader([path]) as reader:
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            out.setdefault(conn.topic, []).append(np.asarray(msg.ranges))
    return out


def test_the_samples_are_labelled_as_simulated() -> None:
    text = (FOLDER / "README.txt").read_text(encoding="utf-8")
    assert text.startswith("SIMULATED LIDAR LOGS (not recorded on a robot)")
    assert "default_scenario()" in text and "seed 7" in text
    assert "packaging/make_scan_samples.py" in text
    assert sorted(p.name for p in (FOLDER / "rplidar").glob("*.csv")) == sorted(
        ["leader.csv", *(f"f{k}.csv" for k in range(1, 6))]
    )


def test_the_samples_are_what_the_script_makes(tmp_path: Path) -> None:
    make = _maker()
    s = make.scene()
    rng = np.random.default_rng(make.SEED)
    make.write_bag(tmp_path / "bag", s, rng)
    make.write_csvs(tmp_path / "csv", s, rng)
    for p in sorted((FOLDER / "rplidar").glob("*.csv")):
        assert (tmp_path / "csv" / p.name).read_bytes() == p.read_bytes(), p.name
    shipped, fresh = _bag_messages(FOLDER / "formation-bag"), _bag_messages(tmp_path / "bag")
    assert sorted(shipped) == ["/f1/scan", "/f2/scan", "/f3/scan", "/f4/scan", "/f5/scan"] + [
        "/leader/scan"
    ]
    for topic, msgs in shipped.items():
        assert len(msgs) == 2
        for a, b in zip(msgs, fresh[topic], strict=True):
            assert np.array_equal(a, b), topic


@pytest.mark.parametrize("kind", ["bag", "csv"])
def test_the_samples_replay_near_the_true_poses(kind: str) -> None:
    """Each follower within what a 1-degree LIDAR with 1 % range noise resolves of the
    pose the scenario gives it (in the leader's frame, by hand)."""
    s = sc.default_scenario()
    (x0, y0, t0), rest = s.poses()[0], s.poses()[1:]
    c, si = math.cos(t0), math.sin(t0)
    if kind == "bag":
        rep = rp.replay(rp.open_scans([FOLDER / "formation-bag"], "/leader/scan"), radius=10.0)
    else:
        csvs = sorted((FOLDER / "rplidar").glob("*.csv"))
        rep = rp.replay(rp.open_scans(csvs, str(FOLDER / "rplidar" / "leader.csv")), radius=10.0)
    # /fK/scan in the bag, .../fK.csv in the CSV set
    by_name = {
        (f.source.split("/")[1] if kind == "bag" else Path(f.source).stem): f for f in rep.followers
    }
    for k, (x, y, t) in enumerate(rest, start=1):
        f = by_name[f"f{k}"]
        assert f.localised, f.reason
        tx, ty = c * (x - x0) + si * (y - y0), -si * (x - x0) + c * (y - y0)
        d = math.hypot(tx, ty)
        tol = d * math.radians(1.0) / 2 + 4 * 0.01 * d + 1.0
        assert math.hypot(f.x - tx, f.y - ty) <= tol, (k, f.x, f.y, tx, ty)
        dt = (f.theta - (t - t0) + math.pi) % (2 * math.pi) - math.pi
        assert abs(dt) <= math.radians(2.0), (k, f.theta, t - t0)
