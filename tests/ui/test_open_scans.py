"""File > Open scans: real LIDAR logs replayed in the window.

The expected values are computed with `core.replay` directly (reading the samples again,
localising them again), and the assignment by brute force over every permutation.
"""

from __future__ import annotations

import itertools
import math
import threading
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from polyform_gui.core import lidar  # noqa: E402
from polyform_gui.core import replay as rp  # noqa: E402
from polyform_gui.core import scenario as sc  # noqa: E402
from polyform_gui.core.formation import formation_goals  # noqa: E402
from polyform_gui.samples import resource_path  # noqa: E402
from polyform_gui.ui.main_window import MainWindow  # noqa: E402
from polyform_gui.ui.scans import OpenScansDialog, ScanRequest  # noqa: E402

BAG = resource_path("scans/formation-bag")
CSVS = sorted(resource_path("scans/rplidar").glob("*.csv"))
TIMEOUT = 60_000


def open_and_wait(window: MainWindow, qtbot: object, request: ScanRequest) -> None:
    """File > Open scans with ``request`` answered in the dialog; wait for the worker."""
    window.ask_open_scans = lambda: request
    with qtbot.waitSignal(window.runner.finished, timeout=TIMEOUT):
        assert window.act_open_scans.isEnabled()
        window.act_open_scans.trigger()
        assert window.task.running


def independent(paths: list[Path], leader: str, radius: float = 10.0) -> rp.Replay:
    return rp.replay(rp.open_scans(paths, leader), radius=radius)


def test_the_file_menu_has_open_scans(window: MainWindow) -> None:
    texts = [a.text().replace("&", "") for a in window.menuBar().actions()[0].menu().actions()]
    assert "Open scans…" in texts
    assert texts.index("Open scans…") == texts.index("Open Sample") + 1


def test_a_replayed_bag_localises_as_replay_does(window: MainWindow, qtbot: object) -> None:
    before = window.document.scenario
    open_and_wait(window, qtbot, ScanRequest((str(BAG),), "/leader/scan", 10.0, 0))
    assert window.errors == []
    doc = window.document
    run = doc.run
    assert run is not None and doc.scenario is not before
    assert window.phase == "localise"
    # marked as replayed: the title, the status bar's permanent note
    assert "replayed from formation-bag" in window.windowTitle()
    assert window.replay_label.isVisible() and "no ground truth" in window.replay_label.text()
    assert "5 of 5 localised" in window.statusBar().currentMessage()

    rep = independent([BAG], "/leader/scan")
    x0, y0, t0 = (doc.scenario.leader.x, doc.scenario.leader.y, doc.scenario.leader.theta)
    assert t0 == 0.0 and 0 < x0 < doc.scenario.arena.width and 0 < y0 < doc.scenario.arena.height
    est = run.localization.estimates
    assert len(est) == len(rep.followers) == doc.scenario.n_followers == 5
    for e, f in zip(est, rep.followers, strict=True):
        assert e is not None and f.localised
        assert e.x - x0 == pytest.approx(f.x, abs=1e-9)
        assert e.y - y0 == pytest.approx(f.y, abs=1e-9)
        assert e.theta == pytest.approx(f.theta, abs=1e-9)
        assert e.how == f.how
        # relays renumbered to the scenario's robots (the topics are /fK/scan = FK here)
        assert (e.via is None) == (f.via is None)
        if f.via is not None:
            assert f.via == f"/f{e.via}/scan"
    # the followers stand where the leader put them
    for p, f in zip(doc.scenario.followers, rep.followers, strict=True):
        assert (p.x - x0, p.y - y0) == pytest.approx((f.x, f.y), abs=1e-9)
    # the ghosts drawn are the estimates, and no label claims an error against a truth
    drawn = np.asarray(window.estimates_layer.fill.getData()).T
    assert np.allclose(drawn, [(x0 + f.x, y0 + f.y) for f in rep.followers], atol=1e-9)
    labels = window.estimates_layer.label_texts()
    assert all("σ" in t and "°" not in t for t in labels), labels
    assert "real scans" in window.metrics_panel.summary_text("localisation error mean")


def test_unsaved_changes_are_asked_about_once(window: MainWindow, qtbot: object) -> None:
    asked: list[int] = []
    window.ask_unsaved = lambda: asked.append(1) or "discard"
    window.document.move_robot(1, sc.Pose(100.0, 100.0, 0.0))
    open_and_wait(window, qtbot, ScanRequest((str(BAG),), "/leader/scan"))
    assert asked == [1] and window.document.run is not None
    assert not window.document.modified and window.document.scenario.n_followers == 5


def test_the_scan_phase_draws_the_real_returns(window: MainWindow, qtbot: object) -> None:
    open_and_wait(window, qtbot, ScanRequest((str(BAG),), "/leader/scan", 10.0, 0))
    window.show_phase("scan")
    beams = window.beams_layer
    beams.show_sweep(None, beams.n_beams)
    xy, owner = beams.hits.points()
    # the leader's returns: read from the bag by hand (LaserScan: metres, beam k at k
    # degrees from angle_min 0), around the leader's place
    from rosbags.highlevel import AnyReader

    with AnyReader([BAG]) as reader:
        conn = next(c for c in reader.connections if c.topic == "/leader/scan")
        msg = reader.deserialize(next(reader.messages(connections=[conn]))[2], conn.msgtype)
    ranges = np.asarray(msg.ranges, dtype=float) * 100.0
    k = np.arange(len(ranges))
    ok = np.isfinite(ranges) & (ranges >= msg.range_min * 100) & (ranges <= msg.range_max * 100)
    lead = window.document.scenario.leader
    # reading k is at angle_min + k * increment: k degrees, up to the float32 rounding
    assert msg.angle_min == 0.0 and abs(math.degrees(msg.angle_increment) - 1.0) < 1e-6
    angles = np.radians(k[ok])
    expected = np.column_stack(
        [lead.x + ranges[ok] * np.cos(angles), lead.y + ranges[ok] * np.sin(angles)]
    )
    assert np.allclose(xy[owner == 0], expected, atol=1e-6)
    # a follower's returns are drawn from where the leader believes it stands
    rep = independent([BAG], "/leader/scan")
    f = rep.followers[2]
    s = rep.scans.scans[3]
    hit = np.isfinite(s.ranges)
    th = f.theta + s.angles[hit]
    expected = np.column_stack(
        [lead.x + f.x + s.ranges[hit] * np.cos(th), lead.y + f.y + s.ranges[hit] * np.sin(th)]
    )
    assert np.allclose(xy[owner == 3], expected, atol=1e-6)


def test_assign_gives_each_real_follower_its_vertex(window: MainWindow, qtbot: object) -> None:
    open_and_wait(window, qtbot, ScanRequest((str(BAG),), "/leader/scan", 10.0, 0))
    run = window.document.run
    rep = independent([BAG], "/leader/scan")
    lead = window.document.scenario.leader
    xy = np.array([(lead.x + f.x, lead.y + f.y) for f in rep.followers])
    goals = formation_goals(window.document.scenario)
    # least power: the permutation of least total distance (eq. 24), by brute force
    best = min(
        itertools.permutations(range(len(goals))),
        key=lambda p: sum(math.dist(xy[i], goals[g]) for i, g in enumerate(p)),
    )
    assert tuple(int(g) for g in run.assignment.goal_of) == best
    window.show_phase("assign")
    window.show_phase("plan")
    assert window.phase == "plan" and window.stack.layer_shown("paths")


def test_an_rplidar_set_with_another_leader(window: MainWindow, qtbot: object) -> None:
    leader = next(p for p in CSVS if p.name == "f2.csv")
    open_and_wait(window, qtbot, ScanRequest(tuple(map(str, CSVS)), str(leader), 10.0, 0))
    assert window.errors == []
    doc = window.document
    rep = independent(CSVS, str(leader))
    assert rep.scans.sources[0] == str(leader)
    lead = doc.scenario.leader
    for e, f in zip(doc.run.localization.estimates, rep.followers, strict=True):
        assert (e.x - lead.x, e.y - lead.y, e.theta) == pytest.approx((f.x, f.y, f.theta), abs=1e-9)
    # the leader's sweep shown is f2.csv's, binned onto one degree
    assert np.array_equal(doc.run.scans[0].ranges, rep.scans.scans[0].ranges)
    assert "rplidar/f2.csv" in window.replayed.source_of(0)


def test_a_follower_not_localised_is_left_out_and_said_so(
    window: MainWindow, qtbot: object, tmp_path: Path
) -> None:
    s = sc.default_scenario()
    scans = lidar.sweep_all(
        s.poses(), s.robot.radius, s.lidar, (s.arena.width, s.arena.height),
        np.random.default_rng(3),
    )  # fmt: skip
    # F5's sweep: a round room 3 m across and nothing in it, so no robot-sized disc
    scans[5] = lidar.Scan(scans[5].angles, np.full(360, 300.0), scans[5].target, scans[5].pose)
    log = tmp_path / "scene.json"
    log.write_text(rp.scans_json(scans, ["L", "a", "b", "c", "d", "e"]))
    open_and_wait(window, qtbot, ScanRequest((str(log),), "L", 10.0, 0))
    rep = independent([log], "L")
    assert [f.localised for f in rep.followers] == [True, True, True, True, False]
    doc = window.document
    assert doc.scenario.n_followers == 4 and len(doc.run.localization.estimates) == 4
    assert len(doc.run.scans) == 5
    message = window.statusBar().currentMessage()
    assert "4 of 5 localised" in message and "Left out e: its sweep shows no robot-sized disc" in (
        message
    )


@pytest.mark.parametrize(
    ("name", "text", "words"),
    [
        ("junk.bag", "this is not a bag\n", "not a readable ROS bag"),
        ("robot.csv", "scan,quality,angle_deg\n1,47,0.5\n", "missing"),
    ],
)
def test_a_bad_log_is_refused_and_nothing_is_lost(
    window: MainWindow, qtbot: object, tmp_path: Path, name: str, text: str, words: str
) -> None:
    doc = window.document
    doc.move_robot(1, sc.Pose(100.0, 100.0, 0.0))  # an edit not saved
    scenario, title = doc.scenario, window.windowTitle()
    bad = tmp_path / name
    bad.write_text(text)
    logs = (str(bad),) if name.endswith(".bag") else (str(CSVS[0]), str(bad))
    open_and_wait(window, qtbot, ScanRequest(logs, str(CSVS[0]) if len(logs) > 1 else "x"))
    assert len(window.errors) == 1
    heading, message = window.errors[0]
    assert heading == "Cannot open scans"
    assert str(bad) in message and words in message and "\n" not in message
    assert doc.scenario is scenario and doc.modified and window.windowTitle() == title
    assert doc.undo_stack.canUndo()


def test_cancel_leaves_the_document(
    window: MainWindow, qtbot: object, monkeypatch: pytest.MonkeyPatch
) -> None:
    gate = threading.Event()
    read_log = rp.read_log

    def held(*args: object, **kwargs: object) -> object:
        assert gate.wait(30), "the test never let the read go"
        return read_log(*args, **kwargs)

    monkeypatch.setattr(rp, "read_log", held)
    doc = window.document
    scenario = doc.scenario
    window.ask_open_scans = lambda: ScanRequest((str(BAG),), "/leader/scan")
    with qtbot.waitSignal(window.task.cancelled, timeout=TIMEOUT):
        window.act_open_scans.trigger()
        assert window.task.running and window.progress.isVisible()
        window.act_cancel.trigger()
        gate.set()
    assert doc.scenario is scenario and doc.run is None
    assert "cancelled" in window.statusBar().currentMessage()
    assert window.errors == []


def test_the_dialog_lists_the_robots_of_the_logs(qtbot: object, tmp_path: Path) -> None:
    dialog = OpenScansDialog(radius=12.0)
    qtbot.addWidget(dialog)
    assert dialog.request() is None and not dialog.open_button.isEnabled()
    dialog.add_paths([BAG])
    combo = [dialog.leader.itemText(i) for i in range(dialog.leader.count())]
    assert combo == ["/leader/scan"] + [f"/f{k}/scan" for k in range(1, 6)]
    assert dialog.leader.currentText() == "/leader/scan" and dialog.open_button.isEnabled()
    dialog.leader.setCurrentText("/f3/scan")
    dialog.sweep.setValue(1)
    assert dialog.request() == ScanRequest((str(BAG),), "/f3/scan", 12.0, 1)
    # CSVs are one robot each, named by their file; the robot named leader is picked
    dialog.logs.clear()
    dialog.add_paths([*CSVS, CSVS[0]])  # the same log twice is listed once
    assert dialog.paths() == [str(p) for p in CSVS]
    assert dialog.leader.currentText().endswith("leader.csv")
    # a log that is not a bag: its problem is shown, Open stays off
    bad = tmp_path / "junk.bag"
    bad.write_text("no")
    dialog.add_paths([bad])
    assert str(bad) in dialog.problem.text() and not dialog.open_button.isEnabled()
