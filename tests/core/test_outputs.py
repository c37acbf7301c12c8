"""The output rules: checked first, temp-and-rename for files, in place for devices and
FIFOs, all or nothing, one clean error."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest

from polyform_gui.core import outputs


def test_a_regular_file_is_replaced_by_rename(tmp_path) -> None:
    p = tmp_path / "a.txt"
    p.write_text("old")
    inode = p.stat().st_ino
    outputs.write_text(p, "new")
    assert p.read_text() == "new" and p.stat().st_ino != inode  # a new file, renamed
    assert sorted(x.name for x in tmp_path.iterdir()) == ["a.txt"]  # no temporary left


def test_a_symlink_stays_and_its_file_is_replaced(tmp_path) -> None:
    real = tmp_path / "real.txt"
    real.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    outputs.write_text(link, "new")
    assert link.is_symlink() and real.read_text() == "new"


def test_a_fifo_is_written_in_place_and_never_replaced(tmp_path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    outputs.write_text(fifo, "through the pipe\n")
    reader.join(10)
    assert got == [b"through the pipe\n"]
    assert fifo.is_fifo()


def test_dev_null_is_written_in_place() -> None:
    target = outputs.check("/dev/null")
    assert target.in_place
    outputs.write_all([(target, "x" * 1000)])
    assert Path("/dev/null").is_char_device()


def test_a_full_device_gives_one_clean_error() -> None:
    with pytest.raises(outputs.OutputError, match=r"cannot write --json /dev/full: No space"):
        outputs.write_text("/dev/full", "x", label="--json")


def test_a_failed_write_leaves_every_file_and_no_temporary(tmp_path, monkeypatch) -> None:
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("old a")
    b.write_text("old b")
    targets = outputs.check_all([("--a", a), ("--b", b)])
    real_open = open
    calls = []

    def failing_open(name, mode="r", *args, **kwargs):
        fh = real_open(name, mode, *args, **kwargs)
        if "w" in mode and ".b.txt." in str(name):
            calls.append(name)
            fh.close()
            raise OSError(28, "No space left on device")
        return fh

    monkeypatch.setattr("builtins.open", failing_open)
    with pytest.raises(outputs.OutputError, match=r"--b .*b.txt: No space left"):
        outputs.write_all([(targets[0], "new a"), (targets[1], "new b")])
    monkeypatch.undo()
    assert calls
    assert a.read_text() == "old a" and b.read_text() == "old b"  # a was not renamed either
    assert sorted(x.name for x in tmp_path.iterdir()) == ["a.txt", "b.txt"]


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("", "empty"),
        ("{dir}", "folder"),
        ("{dir}/no/such/x.txt", "does not exist"),
        ("/proc/polyform-test.txt", "/proc"),
    ],
)
def test_check_refuses_before_writing(tmp_path, name, words) -> None:
    with pytest.raises(outputs.OutputError, match=words):
        outputs.check(name.replace("{dir}", str(tmp_path)))
    assert list(tmp_path.iterdir()) == []  # the probe file is gone too


def test_the_same_file_twice_is_refused(tmp_path) -> None:
    p = tmp_path / "x.txt"
    link = tmp_path / "y.txt"
    p.write_text("")
    link.symlink_to(p)
    with pytest.raises(outputs.OutputError, match="--b .*same file is also --a"):
        outputs.check_all([("--a", p), ("--b", link)])


def test_stdout_is_written_in_place(capsys) -> None:
    outputs.write_text("-", "to stdout\n")
    assert capsys.readouterr().out == "to stdout\n"


def test_a_picture_goes_through_a_temporary_file(tmp_path) -> None:
    def produce(tmp: str) -> None:
        assert Path(tmp).parent == tmp_path  # in the target's folder
        Path(tmp).write_bytes(b"PNG")

    outputs.write_with(tmp_path / "p.png", produce, suffix=".png")
    assert (tmp_path / "p.png").read_bytes() == b"PNG"

    def nothing(tmp: str) -> None:
        pass

    with pytest.raises(outputs.OutputError, match="nothing was written"):
        outputs.write_with(tmp_path / "q.png", nothing, suffix=".png")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["p.png"]
