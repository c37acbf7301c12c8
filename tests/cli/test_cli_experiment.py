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


@pytest.mark.parametrize("preset", ["fig10a", "fig10b", "fig10c"])
def test_presets_run(tmp_path, preset) -> None:
    out = tmp_path / f"{preset}.csv"
    argv = ["experiment", "--preset", preset, "--trials", "1", "--out", str(out), "--quiet"]
    if preset == "fig10c":
        argv += ["--robots", "3"]  # keep the test short: one robot count, all steps
    assert cli.main([*argv, "--workers", "1"]) == 0
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    grid = dict(ex.PRESETS[preset])
    if preset == "fig10c":
        grid["robots"] = (3,)
    expected = 1
    for vals in grid.values():
        expected *= len(vals)
    assert len(rows) == expected
    assert {r["method"] for r in rows} == {"least-power", "minimum-time", "cluster-matching"}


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
