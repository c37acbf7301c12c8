"""Which ffmpeg MP4 export runs, and what happens without one (the standalone app ships
none): an MP4 is refused before any work with what to install; a GIF is written all the
same. The real ffmpeg here is the one inside imageio-ffmpeg's wheel (the test extra)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from polyform_gui import cli
from polyform_gui.ui import export

imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
REAL_FFMPEG = imageio_ffmpeg.get_ffmpeg_exe()
ANIMATE = ["animate", "--phase", "scan", "--fps", "4", "--size", "64x64", "--quiet"]


@pytest.fixture
def no_ffmpeg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """No POLYFORM_FFMPEG, no imageio-ffmpeg, and a PATH with no ffmpeg on it."""
    bare = tmp_path / "bin"
    bare.mkdir()
    monkeypatch.delenv(export.FFMPEG_VARIABLE, raising=False)
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails
    monkeypatch.setenv("PATH", str(bare))
    return bare


def _frames_of_mp4(path: Path) -> int:
    proc = subprocess.run(
        [REAL_FFMPEG, "-v", "error", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "gray", "-"],
        capture_output=True,
        check=True,
    )
    assert len(proc.stdout) % (64 * 64) == 0
    return len(proc.stdout) // (64 * 64)


def test_without_ffmpeg_none_is_found(no_ffmpeg: Path) -> None:
    assert export.find_ffmpeg() is None


def test_an_mp4_without_ffmpeg_is_refused_before_the_run_naming_what_to_install(
    no_ffmpeg: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    ran: list[object] = []
    monkeypatch.setattr(
        "polyform_gui.core.simulation.simulate", lambda *a, **k: ran.append(a) or None
    )
    out = tmp_path / "run.mp4"
    assert cli.main([*ANIMATE, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    for needle in ("MP4 export needs ffmpeg", "apt install ffmpeg", "imageio-ffmpeg",
                   export.FFMPEG_VARIABLE, "GIF"):  # fmt: skip
        assert needle in err
    assert not out.exists() and ran == []


def test_a_gif_needs_no_ffmpeg(no_ffmpeg: Path, tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "sweep.gif"
    assert cli.main([*ANIMATE, "--out", str(out)]) == 0
    with Image.open(out) as gif:
        assert gif.format == "GIF" and gif.n_frames == 12  # 4 fps x the 3 s sweep
    assert export.find_ffmpeg() is None


def test_an_ffmpeg_on_path_is_used(no_ffmpeg: Path, tmp_path: Path) -> None:
    (no_ffmpeg / "ffmpeg").symlink_to(REAL_FFMPEG)
    assert export.find_ffmpeg() == str(no_ffmpeg / "ffmpeg")
    out = tmp_path / "sweep.mp4"
    assert cli.main([*ANIMATE, "--out", str(out)]) == 0
    assert _frames_of_mp4(out) == 12


def test_polyform_ffmpeg_names_the_one_used_first(
    no_ffmpeg: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    other = tmp_path / "elsewhere"
    other.mkdir()
    (other / "my-ffmpeg").symlink_to(REAL_FFMPEG)
    (no_ffmpeg / "ffmpeg").symlink_to(REAL_FFMPEG)
    monkeypatch.setenv(export.FFMPEG_VARIABLE, str(other / "my-ffmpeg"))
    assert export.find_ffmpeg() == str(other / "my-ffmpeg")


@pytest.mark.parametrize("value", ["/no/such/ffmpeg", "not-on-path-ffmpeg"])
def test_a_polyform_ffmpeg_that_is_no_executable_is_refused_naming_it(
    no_ffmpeg: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys, value: str
) -> None:
    monkeypatch.setenv(export.FFMPEG_VARIABLE, value)
    out = tmp_path / "run.mp4"
    assert cli.main([*ANIMATE, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{export.FFMPEG_VARIABLE}={value!r}" in err and not out.exists()


def test_imageio_ffmpeg_comes_before_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(export.FFMPEG_VARIABLE, raising=False)
    bare = tmp_path / "bin"
    bare.mkdir()
    (bare / "ffmpeg").symlink_to(REAL_FFMPEG)
    monkeypatch.setenv("PATH", str(bare) + os.pathsep + os.environ.get("PATH", ""))
    assert export.find_ffmpeg() == REAL_FFMPEG


def test_the_windows_export_offers_gif_first_without_ffmpeg(
    no_ffmpeg: Path, tmp_path: Path, qtbot, gui_thread_gc: None
) -> None:
    from polyform_gui.ui.main_window import MainWindow

    window = MainWindow(remember_settings=False)
    window.show_error = lambda title, text: pytest.fail(f"{title}: {text}")
    qtbot.addWidget(window)
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        assert window.run_all(play=False)
    asked: list[tuple[str, str]] = []

    def ask(title: str, kinds: str, name: str) -> str:
        asked.append((kinds, name))
        return ""  # the dialog cancelled: what it offered is the point here

    window.ask_save_path = ask
    assert not window.export_animation()
    ((kinds, name),) = asked
    assert kinds.split(";;") == ["Animated GIF (*.gif)", "MP4 video (*.mp4)"]
    assert name.endswith(".gif")
    (no_ffmpeg / "ffmpeg").symlink_to(REAL_FFMPEG)  # with one, MP4 comes first again
    assert not window.export_animation()
    assert asked[1][0].startswith("MP4 video") and asked[1][1].endswith(".mp4")
    window.task.wait()
