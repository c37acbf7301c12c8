"""Pictures and animations: `polyform render` / `animate` and File → Export share one painter.

The SVG is drawn back with QSvgRenderer and compared with the PNG of the same state (a
tolerance, never bytes); robot sizes are measured in pixels against the arena's scale.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from PySide6 import QtCore, QtGui

from polyform_gui import cli
from polyform_gui.core.scenario import default_scenario
from polyform_gui.core.simulation import simulate
from polyform_gui.ui.arena import palette


def _array(image: QtGui.QImage) -> np.ndarray:
    image = image.convertToFormat(QtGui.QImage.Format.Format_RGB888)
    w, h, stride = image.width(), image.height(), image.bytesPerLine()
    buf = np.frombuffer(image.constBits(), dtype=np.uint8, count=stride * h)
    return buf.reshape(h, stride)[:, : 3 * w].reshape(h, w, 3).astype(float)


def _svg_as_image(path: Path, size: QtCore.QSize) -> QtGui.QImage:
    from PySide6.QtSvg import QSvgRenderer

    renderer = QSvgRenderer(str(path))
    assert renderer.isValid()
    image = QtGui.QImage(size, QtGui.QImage.Format.Format_ARGB32)
    image.fill(QtGui.QColor("white"))
    painter = QtGui.QPainter(image)
    renderer.render(painter)
    painter.end()
    return image


def _colour_mask(pixels: np.ndarray, hex_colour: str, tol: float = 18.0) -> np.ndarray:
    c = QtGui.QColor(hex_colour)
    target = np.array([c.red(), c.green(), c.blue()], dtype=float)
    return np.abs(pixels - target).max(axis=2) <= tol


def _disc_share(
    pixels: np.ndarray,
    centre: tuple[float, float],
    radius_px: float,
    hex_colour: str,
    at: float = 0.85,
) -> float:
    """Share of points on a circle of ``at`` radii around ``centre`` in the robot's colour
    (inside: the label sits in the middle, the outline at the rim)."""
    a = np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)
    xs = np.round(centre[0] + at * radius_px * np.cos(a)).astype(int)
    ys = np.round(centre[1] + at * radius_px * np.sin(a)).astype(int)
    return float(_colour_mask(pixels[ys, xs][None], hex_colour, tol=30.0).mean())


@pytest.mark.parametrize("phase", ["plan", "execute"])
def test_render_svg_matches_png(tmp_path: Path, phase: str) -> None:
    from polyform_gui.ui.export import offscreen_stack, show_moment, write_picture

    png, svg = tmp_path / "arena.png", tmp_path / "arena.svg"
    for out in (png, svg):
        args = ["render", "--phase", phase, "--time", "2", "--out", str(out), "--size", "500x500"]
        assert cli.main(args) == 0
    image = QtGui.QImage(str(png))
    assert (image.width(), image.height()) == (1000, 1000)  # 2x the view, for resolution
    a = _array(image)
    b = _array(_svg_as_image(svg, image.size()))
    assert np.abs(a - b).mean() < 4.0  # anti-aliasing and text hinting differ, nothing else
    # Blocks of 8 x 8 pixels: a shift or a change of scale shows here, hinting does not.
    blocks = (np.abs(a - b).reshape(125, 8, 125, 8, 3).mean(axis=(1, 3, 4)) > 40).mean()
    assert blocks < 0.002
    # Every robot is where the view maps its pose, at its radius, in both pictures.
    scenario = default_scenario()
    run = simulate(scenario)
    stack = offscreen_stack(scenario, run, (500, 500))
    show_moment(stack, phase, 2.0)
    poses = run.pose_at(2.0) if phase == "execute" else run.trajectory[0]
    p0, p1 = stack.view.data_to_widget(0.0, 0.0), stack.view.data_to_widget(100.0, 0.0)
    r_px = 2.0 * scenario.robot.radius * (p1.x() - p0.x()) / 100.0
    for i in range(1, len(poses)):
        q = stack.view.data_to_widget(float(poses[i, 0]), float(poses[i, 1]))
        centre = (2.0 * q.x(), 2.0 * q.y())
        for pixels in (a, b):
            # at one of three radii at least: the leader's estimate of the pose is drawn
            # over the disc as a dashed ring, wherever the estimate is
            share = max(
                _disc_share(pixels, centre, r_px, palette.robot_hex(i), at)
                for at in (0.65, 0.75, 0.85)
            )
            assert share > 0.6, i
    # And the PNG is what the same stack writes (File → Export's code path).
    again = tmp_path / "again.png"
    write_picture(stack.view, again)
    assert np.abs(_array(QtGui.QImage(str(again))) - a).mean() < 1.0


def test_render_draws_robots_at_true_scale(tmp_path: Path) -> None:
    from polyform_gui.ui.export import offscreen_stack, show_moment, write_picture

    scenario = default_scenario()
    run = simulate(scenario)
    stack = offscreen_stack(scenario, run, (600, 600))
    show_moment(stack, "plan", None)
    out = tmp_path / "arena.png"
    write_picture(stack.view, out, scale=1.0)
    # Pixels per cm from the view's own mapping of two arena points 100 cm apart.
    p0, p1 = stack.view.data_to_widget(0.0, 0.0), stack.view.data_to_widget(100.0, 0.0)
    ppc = (p1.x() - p0.x()) / 100.0
    pixels = _array(QtGui.QImage(str(out)))
    r_px = scenario.robot.radius * ppc
    for i in range(1, 6):
        q = stack.view.data_to_widget(*(float(v) for v in run.trajectory[0, i, :2]))
        centre = (float(q.x()), float(q.y()))
        colour = palette.robot_hex(i)
        # Inside the radius the robot's colour, a third of a radius outside it none.
        assert _disc_share(pixels, centre, r_px, colour, at=0.85) > 0.6, i
        assert _disc_share(pixels, centre, r_px, colour, at=1.35) < 0.15, i


def test_render_pdf_has_the_pictures_size(tmp_path: Path) -> None:
    out = tmp_path / "arena.pdf"
    assert cli.main(["render", "--phase", "assign", "--out", str(out), "--size", "480x360"]) == 0
    data = out.read_bytes()
    assert data.startswith(b"%PDF")
    # The page is the view's size at 96 pixels per inch: 480 x 360 px = 360 x 270 pt.
    box = data.split(b"/MediaBox")[1].split(b"]")[0].strip(b" [").split()
    assert [round(float(v)) for v in box] == [0, 0, 360, 270]


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["render", "--out", "x.bmp"], "x.bmp: use a name ending in .png, .svg, .pdf"),
        (["render", "--out", "x.png", "--size", "big"], "--size"),
        (["animate", "--out", "x.avi"], "--out: use a .mp4 or .gif name"),
        (["animate", "--out", "x.gif", "--fps", "0"], "--fps: must be above 0 (got 0.0)"),
    ],
)
def test_bad_render_arguments_give_one_line(tmp_path, monkeypatch, capsys, argv, needle) -> None:
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1
    assert list(work.iterdir()) == []


def _decode(path: Path) -> np.ndarray:
    """Every frame of an MP4 (ffmpeg's raw RGB output) or a GIF (Pillow), (n, h, w, 3)."""
    if path.suffix == ".gif":
        from PIL import Image, ImageSequence

        with Image.open(path) as gif:
            return np.stack([np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(gif)])
    import subprocess

    import imageio_ffmpeg

    # imageio's own readers leave the ffmpeg pipes to the garbage collector (a warning).
    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(path)]
    raw = subprocess.run(
        [*cmd, "-f", "rawvideo", "-pix_fmt", "rgb24", "-"], capture_output=True, check=True
    ).stdout
    w, h = 320, 240
    assert len(raw) % (w * h * 3) == 0
    return np.frombuffer(raw, dtype=np.uint8).reshape(-1, h, w, 3)


@pytest.mark.parametrize(("suffix", "phase", "fps"), [(".mp4", "execute", 8), (".gif", "scan", 5)])
def test_animate_writes_fps_times_duration_frames(tmp_path, suffix, phase, fps) -> None:
    out = tmp_path / f"run{suffix}"
    argv = ["animate", "--out", str(out), "--fps", str(fps), "--phase", phase]
    assert cli.main([*argv, "--size", "321x241", "--quiet"]) == 0
    frames = _decode(out)
    run = simulate(default_scenario())
    duration = 3.0 if phase == "scan" else float(run.times[-1] - run.times[0])
    assert frames.shape[0] == round(fps * duration)
    assert frames.shape[1:3] == (240, 320)  # even: H.264 needs it, the GIF keeps the same
    # The robots move: the first and last frames of the execution differ.
    assert np.abs(frames[0].astype(float) - frames[-1].astype(float)).mean() > 0.5


def test_cancelled_animation_leaves_nothing(tmp_path: Path) -> None:
    from polyform_gui.ui.export import animate_run

    scenario = default_scenario()
    out = tmp_path / "out" / "run.gif"
    out.parent.mkdir()
    seen: list[int] = []

    def progress(done: int, total: int) -> bool:
        seen.append(done)
        return done < 3

    result = animate_run(scenario, simulate(scenario), out, fps=5, size=(64, 64), progress=progress)
    assert result is None and seen == [1, 2, 3]
    assert list(out.parent.iterdir()) == []


def test_the_cli_hook_loads_no_qt_and_knows_every_phase() -> None:
    import subprocess
    import sys

    from polyform_gui.ui import commands, view_state

    assert commands.PHASES == view_state.PHASES
    code = "import sys; from polyform_gui import cli; cli.make_parser(); "
    code += "print(any(m.startswith('PySide6') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"  # `polyform run` stays as quick to start as before


@pytest.mark.parametrize("fps", [4.0, 25.0, 120.0])
def test_every_animation_frame_has_its_own_caption(fps) -> None:
    """Pillow merges identical GIF frames: the caption keeps each frame distinct, so a run
    that ends at rest still gives fps x duration frames."""
    from polyform_gui.ui.export import frame_caption

    r = simulate(default_scenario())
    frames = round(fps * float(r.times[-1] - r.times[0]))
    for phase in ("execute", "scan"):
        captions = [frame_caption(r, phase, k, frames, fps) for k in range(frames)]
        assert len(set(captions)) == frames, phase
    t0, t1 = float(r.times[0]), float(r.times[-1])
    decimals = max(2, int(np.ceil(np.log10(fps))) + 1)
    assert frame_caption(r, "execute", 3, frames, fps) == (
        f"t = {t0 + 3 * (t1 - t0) / (frames - 1):.{decimals}f} s"
    )
    # the first frame is the start, the last the run's end time
    assert frame_caption(r, "execute", 0, frames, fps) == f"t = {t0:.{decimals}f} s"
    assert frame_caption(r, "execute", frames - 1, frames, fps) == f"t = {t1:.{decimals}f} s"


# ---------------------------------------------------------------------- other renderers

RSVG = shutil.which("rsvg-convert")
PDFTOPPM = shutil.which("pdftoppm")


def _compare(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Mean absolute difference, and the share of 8 x 8 blocks whose mean differs by more
    than 40 levels (a shift, a wrong scale or a missing shape shows there; anti-aliasing
    and text hinting do not)."""
    h, w = (a.shape[0] // 8) * 8, (a.shape[1] // 8) * 8
    d = np.abs(a[:h, :w] - b[:h, :w])
    blocks = d.reshape(h // 8, 8, w // 8, 8, 3).mean(axis=(1, 3, 4))
    return float(d.mean()), float((blocks > 40).mean())


def _robot_discs_match(pixels: np.ndarray, stack, run, t: float | None) -> None:
    """Every follower's disc is where the view maps its pose, at its radius, in its
    colour, and nothing in its colour a third of a radius outside (no blown-up rings)."""
    poses = run.pose_at(t) if t is not None else run.trajectory[0]
    p0, p1 = stack.view.data_to_widget(0.0, 0.0), stack.view.data_to_widget(100.0, 0.0)
    r_px = run.scenario.robot.radius * (p1.x() - p0.x()) / 100.0
    for i in range(1, len(poses)):
        q = stack.view.data_to_widget(float(poses[i, 0]), float(poses[i, 1]))
        centre = (float(q.x()), float(q.y()))
        colour = palette.robot_hex(i)
        inside = max(_disc_share(pixels, centre, r_px, colour, at) for at in (0.5, 0.65, 0.8))
        assert inside > 0.6, i
        assert _disc_share(pixels, centre, r_px, colour, at=1.6) < 0.15, i


@pytest.mark.skipif(RSVG is None, reason="rsvg-convert (apt package librsvg2-bin) is absent")
@pytest.mark.parametrize(("phase", "t"), [("localise", None), ("assign", None), ("execute", 2.0)])
def test_svg_draws_in_librsvg_as_the_png(tmp_path: Path, phase: str, t: float | None) -> None:
    """The SVG rasterised by librsvg (rsvg-convert) is the PNG export, within the noise of
    anti-aliasing; before its transforms were baked, librsvg drew each robot as a ring 62
    pixels thick and the leader as a black octagon."""
    import subprocess

    from polyform_gui.ui.export import offscreen_stack, show_moment, write_picture

    scenario = default_scenario()
    run = simulate(scenario)
    stack = offscreen_stack(scenario, run, (600, 600))
    show_moment(stack, phase, t)
    png, svg, out = tmp_path / "a.png", tmp_path / "a.svg", tmp_path / "rsvg.png"
    write_picture(stack.view, png, scale=1.0)
    write_picture(stack.view, svg)
    text = svg.read_text(encoding="utf-8")
    assert "non-scaling-stroke" not in text  # nothing left for a renderer to ignore
    subprocess.run(
        [RSVG, "--background-color", "white", "-w", "600", "-h", "600", "-o", str(out), str(svg)],
        check=True,
        capture_output=True,
        timeout=60,
    )
    a, b = _array(QtGui.QImage(str(png))), _array(QtGui.QImage(str(out)))
    assert a.shape == b.shape
    mean, blocks = _compare(a, b)
    assert mean < 3.0 and blocks < 0.003, (mean, blocks)
    _robot_discs_match(b, stack, run, t if phase == "execute" else None)


@pytest.mark.skipif(RSVG is None, reason="rsvg-convert (apt package librsvg2-bin) is absent")
def test_svg_of_a_crowded_arena_in_librsvg(tmp_path: Path, runs_at_scale) -> None:
    import subprocess

    from polyform_gui.ui.export import offscreen_stack, show_moment, write_picture

    run = runs_at_scale(50)
    stack = offscreen_stack(run.scenario, run, (700, 700))
    show_moment(stack, "assign", None)
    png, svg, out = tmp_path / "a.png", tmp_path / "a.svg", tmp_path / "rsvg.png"
    write_picture(stack.view, png, scale=1.0)
    write_picture(stack.view, svg)
    subprocess.run(
        [RSVG, "--background-color", "white", "-w", "700", "-h", "700", "-o", str(out), str(svg)],
        check=True,
        capture_output=True,
        timeout=60,
    )
    mean, blocks = _compare(_array(QtGui.QImage(str(png))), _array(QtGui.QImage(str(out))))
    assert mean < 3.0 and blocks < 0.005, (mean, blocks)


@pytest.mark.skipif(PDFTOPPM is None, reason="pdftoppm (apt package poppler-utils) is absent")
def test_pdf_draws_in_poppler_as_the_png(tmp_path: Path) -> None:
    import subprocess

    from polyform_gui.ui.export import offscreen_stack, show_moment, write_picture

    scenario = default_scenario()
    run = simulate(scenario)
    stack = offscreen_stack(scenario, run, (600, 600))
    show_moment(stack, "execute", 2.0)
    png, pdf = tmp_path / "a.png", tmp_path / "a.pdf"
    write_picture(stack.view, png, scale=1.0)
    write_picture(stack.view, pdf)
    done = subprocess.run(
        [PDFTOPPM, "-r", "96", "-png", "-singlefile", str(pdf), str(tmp_path / "poppler")],
        check=True,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert "Error" not in done.stderr  # e.g. a closepath with no current point
    a, b = _array(QtGui.QImage(str(png))), _array(QtGui.QImage(str(tmp_path / "poppler.png")))
    assert a.shape == b.shape
    mean, blocks = _compare(a, b)
    assert mean < 3.0 and blocks < 0.003, (mean, blocks)
    _robot_discs_match(b, stack, run, 2.0)


def test_png_at_twice_the_size_is_the_picture_magnified(tmp_path: Path) -> None:
    """A 2x PNG is the 1x picture at twice the pixels: lines twice as thick too (a cosmetic
    pen painted at 2x stays one device pixel, which halved every line)."""
    from polyform_gui.ui.export import offscreen_stack, show_moment, write_picture

    scenario = default_scenario()
    stack = offscreen_stack(scenario, simulate(scenario), (400, 400))
    show_moment(stack, "plan", None)
    one, two = tmp_path / "one.png", tmp_path / "two.png"
    write_picture(stack.view, one, scale=1.0)
    write_picture(stack.view, two, scale=2.0)
    a = _array(QtGui.QImage(str(one)))
    b = _array(QtGui.QImage(str(two)))
    assert b.shape == (800, 800, 3)
    halved = b.reshape(400, 2, 400, 2, 3).mean(axis=(1, 3))
    mean, blocks = _compare(a, halved)
    assert mean < 3.0 and blocks < 0.003, (mean, blocks)
