"""`polyform experiment` and `polyform figure` from the command line's main()."""

from __future__ import annotations

import csv
import io

import pytest
from PySide6 import QtGui

from polyform_gui import cli
from polyform_gui.core import experiments as ex

SMALL = ["--robots", "3", "--spread", "150", "--method", "least-power,greedy", "--trials", "3"]
SMALL += ["--batch", "2"]


def test_free_grid_writes_sorted_csv(tmp_path) -> None:
    out = tmp_path / "r.csv"
    assert cli.main(["experiment", *SMALL, "--out", str(out), "--workers", "1", "--quiet"]) == 0
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert [(r["method"], r["trial"]) for r in rows] == [
        ("least-power", "0"),
        ("least-power", "1"),
        ("least-power", "2"),
        ("greedy", "0"),
        ("greedy", "1"),
        ("greedy", "2"),
    ]
    assert not (tmp_path / "r.csv.partial").exists()


@pytest.mark.parametrize("preset", ["fig10a", "fig10b", "fig10c", "fig10d"])
def test_presets_run(tmp_path, preset) -> None:
    out = tmp_path / f"{preset}.csv"
    argv = ["experiment", "--preset", preset, "--trials", "1", "--out", str(out), "--quiet"]
    if preset == "fig10c":
        argv += ["--robots", "3"]  # keep the test short: one robot count, all steps
    if preset == "fig10d":
        argv += ["--robots", "3", "--grid", "lidar.max_range=60,300"]  # the two ends
    assert cli.main([*argv, "--workers", "1"]) == 0
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    # fig10a/b: 3 spreads x 3 methods; fig10c (one robot count here): 3 steps x 3 methods;
    # fig10d here: 2 ranges x 3 methods.
    assert len(rows) == (6 if preset == "fig10d" else 9)
    assert {r["method"] for r in rows} == {"least-power", "minimum-time", "cluster-matching"}
    if preset == "fig10d":
        assert [float(r["lidar.max_range"]) for r in rows[::3]] == [60.0, 300.0]


def test_interrupt_then_resume_same_bytes(tmp_path, monkeypatch) -> None:
    full = tmp_path / "full.csv"
    assert cli.main(["experiment", *SMALL, "--out", str(full), "--workers", "1", "--quiet"]) == 0

    real = ex.run_experiment

    def interrupted(*args, **kwargs):
        gen = real(*args, **kwargs)
        yield next(gen)
        raise KeyboardInterrupt

    out = tmp_path / "part.csv"
    monkeypatch.setattr(ex, "run_experiment", interrupted)
    code = cli.main(["experiment", *SMALL, "--out", str(out), "--workers", "1", "--quiet"])
    assert code == 130
    partial_rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert 0 < len(partial_rows) < 6
    monkeypatch.setattr(ex, "run_experiment", real)
    argv = ["experiment", *SMALL, "--out", str(out), "--workers", "1", "--quiet", "--resume"]
    assert cli.main(argv) == 0
    assert out.read_bytes() == full.read_bytes()


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--robots", "3", "--grid", "colour=red"], "colour"),
        (["--robots", "5-3"], "empty range"),
        (["--robots", "3", "--lidar-step", "7"], "lidar.step_deg"),
        (["--robots", "12", "--method", "least-power", "--solver", "heap"], "Heap limit"),
        (["--robots", "x"], "--robots"),
        (["--robots", "3", "--executor", "carrier-pigeon"], "carrier-pigeon"),
    ],
)
def test_bad_grids_exit_2_before_work(tmp_path, extra, needle, capsys) -> None:
    out = tmp_path / "x.csv"
    assert cli.main(["experiment", *extra, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1
    assert not out.exists()


def test_figure_png(tmp_path) -> None:
    data = tmp_path / "r.csv"
    assert cli.main(["experiment", *SMALL, "--out", str(data), "--workers", "1", "--quiet"]) == 0
    png = tmp_path / "fig.png"
    assert cli.main(["figure", str(data), "--out", str(png)]) == 0
    img = QtGui.QImage(str(png))
    assert img.width() > 600 and img.height() > 200
    assert cli.main(["figure", str(tmp_path / "none.csv"), "--out", str(png)]) == 2
    data.write_text("a,b\n1,2\n")
    assert cli.main(["figure", str(data), "--out", str(png)]) == 2


def test_a_killed_sweep_resumes_from_its_partial_file(tmp_path) -> None:
    import os
    import signal
    import subprocess
    import sys
    import time

    grid = ["--robots", "3", "--spread", "150", "--method", "greedy", "--trials", "40"]
    full = tmp_path / "full.csv"
    argv = ["experiment", *grid, "--batch", "1", "--workers", "1", "--quiet"]
    assert cli.main([*argv, "--out", str(full)]) == 0
    out = tmp_path / "killed.csv"
    partial = tmp_path / "killed.csv.partial"
    code = "import sys; from polyform_gui.cli import main; sys.exit(main(sys.argv[1:]))"
    proc = subprocess.Popen([sys.executable, "-c", code, *argv, "--out", str(out)])
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if partial.exists() and partial.read_text().count("\n") >= 4:
                break
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)  # no chance to tidy up
    finally:
        proc.wait()
    assert not out.exists() and partial.exists()
    assert partial.read_text().startswith("robots,spread,method,trial,seed,")
    assert cli.main([*argv, "--out", str(out), "--resume"]) == 0
    assert out.read_bytes() == full.read_bytes()
    assert not partial.exists()


def test_resume_with_fewer_trials_is_refused_and_deletes_nothing(tmp_path, capsys) -> None:
    out = tmp_path / "r.csv"
    base = ["experiment", "--robots", "3", "--spread", "150", "--method", "greedy"]
    assert cli.main([*base, "--trials", "3", "--out", str(out), "--quiet", "--workers", "1"]) == 0
    before = out.read_bytes()
    capsys.readouterr()
    argv = [*base, "--trials", "2", "--out", str(out), "--quiet", "--workers", "1", "--resume"]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "trials 3 there, 2 here" in err
    assert out.read_bytes() == before


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--robots", "3", "--grid", "seed=1,2"], "result column"),
        (["--robots", "3", "--grid", "leader.x=100,400"], "cannot be swept"),
        (["--robots", "3", "--batch", "0"], "--batch"),
        (["--robots", "3", "--workers", "0"], "--workers"),
    ],
)
def test_grids_that_would_vary_nothing_are_refused(tmp_path, extra, needle, capsys) -> None:
    with pytest.raises(SystemExit) as info:
        raise SystemExit(cli.main(["experiment", *extra, "--out", str(tmp_path / "x.csv")]))
    assert info.value.code == 2
    assert needle in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_followers_and_its_former_name_robots_are_one_option(tmp_path, capsys) -> None:
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    common = ["--spread", "150", "--method", "least-power", "--trials", "2", "--seed", "3"]
    assert (
        cli.main(["experiment", "--followers", "3,4", *common, "--out", str(a), "--workers", "1"])
        == 0
    )
    assert (
        cli.main(["experiment", "--robots", "3,4", *common, "--out", str(b), "--workers", "1"]) == 0
    )
    assert a.read_bytes() == b.read_bytes()
    rows = list(csv.DictReader(io.StringIO(a.read_text(encoding="utf-8"))))
    assert sorted({int(r["robots"]) for r in rows}) == [3, 4] and len(rows) == 4
    capsys.readouterr()
    for flag in ("--followers", "--robots"):
        assert cli.main(["experiment", flag, "0", "--out", str(tmp_path / "c.csv")]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"polyform: error: {flag}: '0' is outside"), err
