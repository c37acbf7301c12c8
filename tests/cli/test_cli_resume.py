"""`--resume` only adds rows: a sweep that would drop rows of the CSV is refused, saying
what differs, and leaves every file as it was; a symlinked --out is one sweep with the
file it points to."""

from __future__ import annotations

import csv
import fcntl
import io
import json
import os
from pathlib import Path

import pytest

from polyform_gui import cli

BASE = ["experiment", "--method", "greedy", "--seed", "3", "--workers", "1", "--quiet"]
# The first sweep: 2 robot counts x 2 spreads x 2 trials = 8 rows.
FIRST = ["--robots", "2,3", "--spread", "150,200", "--trials", "2"]


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _rows(path: Path) -> list[tuple[str, str, str]]:
    rows = csv.DictReader(io.StringIO(path.read_text()))
    return [(r["robots"], r["spread"], r["trial"]) for r in rows]


@pytest.fixture
def swept(tmp_path) -> Path:
    out = tmp_path / "r.csv"
    assert cli.main([*BASE, *FIRST, "--out", str(out)]) == 0
    assert len(_rows(out)) == 8
    return out


@pytest.mark.parametrize(
    ("grid", "said"),
    [
        # a robot count fewer
        (["--robots", "3", "--spread", "150,200", "--trials", "2"], "robots 2 there"),
        # a spread fewer
        (["--robots", "2,3", "--spread", "200", "--trials", "2"], "spread 150.0 there"),
        # a trial fewer
        (["--robots", "2,3", "--spread", "150,200", "--trials", "1"], "trials 2 there, 1 here"),
        # one value swapped for another: as many rows, but not the same ones
        (["--robots", "2,4", "--spread", "150,200", "--trials", "2"], "robots 3 there"),
        # more trials but a robot count fewer: rows would still be lost
        (["--robots", "2", "--spread", "150,200", "--trials", "5"], "robots 3 there"),
    ],
)
def test_a_narrower_resume_is_refused_and_changes_nothing(swept, capsys, grid, said) -> None:
    before = _files(swept.parent)
    capsys.readouterr()
    assert cli.main([*BASE, *grid, "--resume", "--out", str(swept)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "resume" in err and str(swept) in err and said in err and "only adds rows" in err
    assert _files(swept.parent) == before


@pytest.mark.parametrize(
    ("extra", "said"),
    [
        (["--seed", "4"], "seed 3 there, 4 here"),
        (["--grid", "lidar.step_deg=1,2"], "grid fields robots,spread,method there"),
    ],
)
def test_another_experiment_is_refused(swept, capsys, extra, said) -> None:
    before = _files(swept.parent)
    argv = [*BASE, *FIRST, *extra, "--resume", "--out", str(swept)]
    capsys.readouterr()
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and said in err
    assert _files(swept.parent) == before


def test_a_wider_resume_adds_rows_and_keeps_every_old_one(swept, tmp_path) -> None:
    old = swept.read_text().splitlines()[1:]
    wider = ["--robots", "2,3,4", "--spread", "150,200", "--trials", "3"]
    assert cli.main([*BASE, *wider, "--resume", "--out", str(swept)]) == 0
    # The same bytes as the wider sweep run from scratch, and every old row among them.
    fresh = tmp_path / "fresh" / "r.csv"
    fresh.parent.mkdir()
    assert cli.main([*BASE, *wider, "--out", str(fresh)]) == 0
    assert swept.read_bytes() == fresh.read_bytes()
    assert set(old) <= set(swept.read_text().splitlines())
    assert len(_rows(swept)) == 3 * 2 * 3
    prov = json.loads(swept.with_name("r.csv.provenance.json").read_text())
    assert prov["trials"] == 3 and prov["grid"]["robots"] == [2, 3, 4]


def test_a_narrower_partial_file_is_refused_too(swept, capsys) -> None:
    """A killed wider sweep's .partial rows are kept the same way as the CSV's."""
    partial = swept.with_name("r.csv.partial")
    wider = ["--robots", "2,3", "--spread", "150,200", "--trials", "3"]
    # What a killed sweep of 3 trials leaves: its header, rows, provenance.
    text = swept.read_text()
    partial.write_text(text)
    prov = json.loads(swept.with_name("r.csv.provenance.json").read_text())
    prov["trials"] = 3
    swept.with_name("r.csv.partial.provenance.json").write_text(json.dumps(prov))
    before = _files(swept.parent)
    capsys.readouterr()
    assert cli.main([*BASE, *FIRST, "--resume", "--out", str(swept)]) == 2
    err = capsys.readouterr().err
    assert "r.csv.partial" in err and "trials 3 there, 2 here" in err
    assert _files(swept.parent) == before
    assert cli.main([*BASE, *wider, "--resume", "--out", str(swept)]) == 0
    assert len(_rows(swept)) == 12 and not partial.exists()


# --------------------------------------------------------------------------- symlinks


@pytest.fixture
def linked(tmp_path) -> tuple[Path, Path]:
    real = tmp_path / "data" / "real.csv"
    real.parent.mkdir()
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    return real, link


def test_a_sweep_through_a_link_names_its_files_after_the_file(linked) -> None:
    real, link = linked
    assert cli.main([*BASE, *FIRST, "--out", str(link)]) == 0
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert sorted(p.name for p in real.parent.iterdir()) == [
        "real.csv",
        "real.csv.provenance.json",
    ]
    assert sorted(p.name for p in link.parent.iterdir()) == ["data", "link.csv"]
    prov = json.loads(real.with_name("real.csv.provenance.json").read_text())
    assert prov["rows"] == 8
    # Resumed through the file or through the link: the same sweep, the same provenance.
    wider = ["--robots", "2,3", "--spread", "150,200", "--trials", "3"]
    assert cli.main([*BASE, *wider, "--resume", "--out", str(real)]) == 0
    prov = json.loads(real.with_name("real.csv.provenance.json").read_text())
    assert prov["trials"] == 3 and prov["rows"] == 12
    assert cli.main([*BASE, *wider, "--resume", "--out", str(link)]) == 0
    assert len(_rows(real)) == 12


def test_a_sweep_through_the_link_refuses_one_through_the_file(linked, capsys) -> None:
    import signal
    import subprocess
    import sys
    import time

    real, link = linked
    code = "import sys; from polyform_gui.cli import main; sys.exit(main(sys.argv[1:]))"
    slow = ["--robots", "3", "--spread", "150", "--trials", "200", "--batch", "1"]
    proc = subprocess.Popen([sys.executable, "-c", code, *BASE, *slow, "--out", str(link)])
    try:
        partial = real.with_name("real.csv.partial")  # named after the file, not the link
        deadline = time.monotonic() + 120
        while not partial.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert partial.exists() and Path(f"{real}.lock").exists()
        assert not Path(f"{link}.lock").exists() and not Path(f"{link}.partial").exists()
        assert cli.main([*BASE, *slow, "--out", str(real)]) == 2
        err = capsys.readouterr().err
        assert f"another sweep (process {proc.pid}) is writing {real}" in err
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()


def test_a_held_lock_of_the_file_refuses_a_sweep_through_the_link(linked, capsys) -> None:
    real, link = linked
    fd = os.open(f"{real}.lock", os.O_RDWR | os.O_CREAT)
    os.write(fd, b"4242\n")
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        code = cli.main([*BASE, *FIRST, "--out", str(link)])
    finally:
        os.close(fd)
    err = capsys.readouterr().err
    assert code == 2 and "another sweep (process 4242)" in err and str(real) in err
    assert not real.exists() and not Path(f"{link}.lock").exists()
