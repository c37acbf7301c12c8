"""The entry point: arguments, screenshots, the first-frame smoke test, bad files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from PySide6 import QtGui

from polyform_gui.core.scenario import default_scenario, save
from polyform_gui.ui import app


def picture_size(path: Path) -> tuple[int, int]:
    image = QtGui.QImage(str(path))
    assert not image.isNull()
    return image.width(), image.height()


def test_parse_args_defaults() -> None:
    args = app.parse_args([])
    assert args.scenario is None and args.screenshot is None
    assert args.phase == "execute" and args.time is None and not args.compare


def test_bad_phase_is_rejected(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        app.parse_args(["--phase", "dance"])
    assert "invalid choice" in capsys.readouterr().err


def test_icon_is_a_resource() -> None:
    assert Path(app.icon_path()).read_text(encoding="utf-8").lstrip().startswith("<svg")


@pytest.mark.parametrize(
    "extra",
    [
        ["--phase", "execute", "--time", "1.0"],
        ["--phase", "scan", "--time", "0.4"],
        ["--phase", "assign"],
        ["--compare", "--phase", "plan"],
    ],
)
def test_screenshot_writes_a_png(qapp: object, tmp_path: Path, extra: list[str]) -> None:
    shot = tmp_path / "shot.png"
    assert app.main(["--screenshot", str(shot), "--size", "1400x900", *extra]) == 0
    width, height = picture_size(shot)
    assert width >= 1000 and height >= 700
    assert shot.stat().st_size > 20_000


def test_screenshot_of_a_file(qapp: object, tmp_path: Path) -> None:
    scenario = tmp_path / "mine.json"
    save(default_scenario(), scenario)
    shot = tmp_path / "shot.png"
    assert app.main([str(scenario), "--screenshot", str(shot)]) == 0
    assert shot.is_file()


def test_a_screenshot_of_a_bad_file_is_refused_and_draws_nothing(
    qapp: object, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # A script must be able to tell: exit 2, one line naming the file, no picture (not
    # a picture of the built-in scenario).
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2", encoding="utf-8")
    shot = tmp_path / "shot.png"
    assert app.main([str(bad), "--screenshot", str(shot)]) == 2
    err = capsys.readouterr().err
    assert "bad.json" in err and "not valid JSON" in err and err.count("\n") == 1
    assert not shot.exists()


def test_quit_after_first_frame_as_a_program(tmp_path: Path) -> None:
    # In a fresh interpreter: QApplication.exec() may run only once per process here.
    env = dict(
        os.environ,
        QT_QPA_PLATFORM="offscreen",
        POLYFORM_QUIT_AFTER_FIRST_FRAME="1",
        XDG_CONFIG_HOME=str(tmp_path),
    )
    done = subprocess.run(
        [sys.executable, "-W", "error", "-m", "polyform_gui.ui.app"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
