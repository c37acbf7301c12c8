"""`polyform samples --copy DIR` is all or nothing: every sample, or no file and no folder
it made, and one line naming the path when it cannot."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from polyform_gui import cli
from polyform_gui.samples import sample_scenarios

NAMES = sorted(p.name for _, p in sample_scenarios())


def _tree(folder: Path) -> dict[str, bytes | None]:
    return {
        str(p.relative_to(folder)): None if p.is_dir() else p.read_bytes()
        for p in sorted(folder.rglob("*"))
    }


def test_there_are_samples_to_copy() -> None:
    assert len(NAMES) >= 5


def test_copy_writes_every_sample_byte_for_byte(tmp_path, capsys) -> None:
    target = tmp_path / "a" / "b"
    assert cli.main(["samples", "--copy", str(target)]) == 0
    assert sorted(p.name for p in target.iterdir()) == NAMES
    for _, src in sample_scenarios():
        assert (target / src.name).read_bytes() == src.read_bytes()
    assert capsys.readouterr().out.splitlines() == [str(target / n) for n in NAMES]


@pytest.mark.parametrize("path", ["", " "])
def test_an_empty_folder_name_is_refused(tmp_path, monkeypatch, capsys, path) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(["samples", "--copy", path]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == "polyform: error: --copy: the folder path is empty\n"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("blocker", [NAMES[0], NAMES[len(NAMES) // 2], NAMES[-1]])
def test_a_folder_named_like_a_sample_stops_every_copy(tmp_path, capsys, blocker) -> None:
    target = tmp_path / "t"
    (target / blocker).mkdir(parents=True)
    (target / "mine.txt").write_text("keep\n")
    before = _tree(tmp_path)
    assert cli.main(["samples", "--copy", str(target)]) == 2
    err = capsys.readouterr().err
    assert err == f"polyform: error: cannot write --copy {target / blocker}: it is a folder\n"
    assert _tree(tmp_path) == before


def test_a_file_in_the_way_of_the_folder_is_refused(tmp_path, capsys) -> None:
    (tmp_path / "f").write_text("x")
    assert cli.main(["samples", "--copy", str(tmp_path / "f" / "g")]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert _tree(tmp_path) == {"f": b"x"}


def test_an_existing_copy_is_replaced(tmp_path) -> None:
    (tmp_path / NAMES[0]).write_text("old\n")
    assert cli.main(["samples", "--copy", str(tmp_path)]) == 0
    assert json.loads((tmp_path / NAMES[0]).read_text())  # the sample, not "old"


def _limited() -> None:
    import resource
    import signal

    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    total = sum(p.stat().st_size for _, p in sample_scenarios())
    largest = max(p.stat().st_size for _, p in sample_scenarios())
    # room for all but the largest sample: the copy fails part way
    resource.setrlimit(resource.RLIMIT_FSIZE, (largest - 1, total))


def test_a_full_disk_leaves_no_copy_and_no_folder(tmp_path) -> None:
    target = tmp_path / "new" / "samples"
    code = "import sys; from polyform_gui.cli import main; sys.exit(main(sys.argv[1:]))"
    done = subprocess.run(
        [sys.executable, "-c", code, "samples", "--copy", str(target)],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=_limited,
        env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"},
        check=False,
    )
    assert done.returncode == 2, done.stderr
    assert done.stdout == ""
    assert done.stderr.count("\n") == 1 and "File too large" in done.stderr
    assert f"cannot write --copy {target}/" in done.stderr
    assert list(tmp_path.iterdir()) == []  # not even the folders it made
