"""Pictures of what is on screen, as PNG, SVG or PDF, and animations of a run.

One painting routine serves every format: the scene rectangle of a view (or item) is
rendered with `QGraphicsScene.render` onto a paint device whose logical size is that
rectangle's size in pixels, so the SVG and the PDF have the geometry of the PNG and of the
screen (a PNG is only painted at a higher device-pixel ratio for resolution). pyqtgraph's
own exporters are not used: its SVG exporter rewrites Qt's path data and garbles the
arena (shifted box, robots drawn as rings), and its image exporter rescales data-sized
symbols, which drew robots at twice their radius.

Everything is written to a temporary name in the target folder and renamed, so a failed
write leaves the target as it was.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from PySide6 import QtCore, QtGui, QtWidgets

from polyform_gui.core import outputs

PICTURE_SUFFIXES = (".png", ".svg", ".pdf")
ANIMATION_SUFFIXES = (".mp4", ".gif")
SCREEN_DPI = 96.0


def _scene_and_source(item: Any) -> tuple[QtWidgets.QGraphicsScene, QtCore.QRectF]:
    """The scene to render and the rectangle of it that is the picture."""
    if isinstance(item, QtWidgets.QGraphicsView):
        item.scene().update()
        return item.scene(), QtCore.QRectF(item.mapToScene(item.viewport().rect()).boundingRect())
    if isinstance(item, QtWidgets.QGraphicsScene):
        return item, item.itemsBoundingRect()
    return item.scene(), item.sceneBoundingRect()


def picture_size(item: Any) -> QtCore.QSize:
    """The picture's logical size in pixels (that of the view or item on screen)."""
    _, source = _scene_and_source(item)
    return source.size().toSize()


def paint(item: Any, painter: QtGui.QPainter) -> None:
    """Paint ``item``'s picture at (0, 0), one logical pixel per scene unit."""
    scene, source = _scene_and_source(item)
    painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing)
    painter.setRenderHint(QtGui.QPainter.RenderHint.TextAntialiasing)
    target = QtCore.QRectF(0.0, 0.0, source.width(), source.height())
    # Items cached as pixmaps for the screen (arena/stack.py) are painted as themselves:
    # vectors in an SVG or PDF, exact pixels at any scale.
    no_cache = QtWidgets.QGraphicsItem.CacheMode.NoCache
    cached = [(it, it.cacheMode()) for it in scene.items() if it.cacheMode() != no_cache]
    for it, _ in cached:
        it.setCacheMode(no_cache)
    try:
        scene.render(painter, target, source, QtCore.Qt.AspectRatioMode.IgnoreAspectRatio)
    finally:
        for it, mode in cached:
            it.setCacheMode(mode)


def render_image(item: Any, scale: float = 1.0) -> QtGui.QImage:
    """``item``'s picture as an image ``scale`` times its logical size (white background)."""
    size = picture_size(item)
    image = QtGui.QImage(
        max(1, round(size.width() * scale)),
        max(1, round(size.height() * scale)),
        QtGui.QImage.Format.Format_ARGB32_Premultiplied,
    )
    image.setDevicePixelRatio(scale)
    image.fill(QtGui.QColor("white"))
    painter = QtGui.QPainter(image)
    try:
        paint(item, painter)
    finally:
        painter.end()
    return image


@contextmanager
def temporary_target(path: str | os.PathLike[str], suffixes: tuple[str, ...]) -> Iterator[str]:
    """A temporary file beside ``path`` that becomes ``path`` when the block succeeds, by
    the output rules of `core.outputs` (a device, FIFO or standard output is written in
    place, never replaced; an empty result is a failed write)."""
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in suffixes:
        raise ValueError(f"{target.name}: use a name ending in {', '.join(suffixes)}")
    with outputs.writing(path, suffix=suffix) as tmp:
        yield tmp


def _write_svg(item: Any, filename: str, title: str) -> None:
    from PySide6.QtSvg import QSvgGenerator

    size = picture_size(item)
    generator = QSvgGenerator()
    generator.setFileName(filename)
    generator.setSize(size)
    generator.setViewBox(QtCore.QRect(0, 0, size.width(), size.height()))
    generator.setResolution(round(SCREEN_DPI))
    generator.setTitle(title)
    _paint_on(generator, item, "SVG")


def _write_pdf(item: Any, filename: str, title: str) -> None:
    size = picture_size(item)
    writer = QtGui.QPdfWriter(filename)
    writer.setResolution(round(SCREEN_DPI))
    points = QtCore.QSizeF(size.width(), size.height()) * (72.0 / SCREEN_DPI)
    writer.setPageSize(QtGui.QPageSize(points, QtGui.QPageSize.Unit.Point, "picture"))
    writer.setPageMargins(QtCore.QMarginsF(0, 0, 0, 0))
    writer.setTitle(title)
    _paint_on(writer, item, "PDF")


def _paint_on(device: QtGui.QPaintDevice, item: Any, kind: str) -> None:
    painter = QtGui.QPainter()
    if not painter.begin(device):
        raise OSError(f"the {kind} file could not be opened")
    try:
        paint(item, painter)
    finally:
        painter.end()


def write_picture(
    item: Any,
    path: str | os.PathLike[str],
    *,
    title: str = "",
    width: int | None = None,
    scale: float | None = None,
) -> None:
    """Write ``item``'s picture (a view, scene or pyqtgraph item) to ``path``.

    The format follows the extension: .png (``scale`` times the logical size, or ``width``
    pixels wide; 2x by default), .svg or .pdf (vector, the logical size). Raises
    ``ValueError`` for another extension and ``OSError`` when the file cannot be written;
    a failed write leaves nothing behind and the target untouched.
    """
    with temporary_target(path, PICTURE_SUFFIXES) as tmp:
        suffix = Path(tmp).suffix
        if suffix == ".png":
            if scale is None:
                logical = max(1, picture_size(item).width())
                scale = (width / logical) if width else 2.0
            if not render_image(item, scale).save(tmp, "PNG"):
                raise OSError("the image could not be written")
        elif suffix == ".svg":
            _write_svg(item, tmp, title)
        else:
            _write_pdf(item, tmp, title)


# ---------------------------------------------------------------------- animations


def animation_frames(duration: float, fps: float) -> int:
    """Frames in an animation of ``duration`` seconds at ``fps``: fps x duration, at least 1."""
    return max(1, round(duration * fps))


def even_size(width: int, height: int) -> tuple[int, int]:
    """The nearest even size not larger than (width, height): H.264 needs even sides."""
    return max(2, width - width % 2), max(2, height - height % 2)


class _Cancelled(Exception):
    """Raised inside the temporary-file block so the partial file is removed."""


def write_animation(
    path: str | os.PathLike[str],
    frames: int,
    draw: Callable[[int], QtGui.QImage],
    *,
    fps: float,
    progress: Callable[[int, int], bool | None] | None = None,
) -> int | None:
    """Write ``frames`` images from ``draw(k)`` to an MP4 or GIF, one frame at a time.

    Frames are streamed to the writer (imageio with its bundled ffmpeg for MP4, Pillow for
    GIF), never held together in memory. ``progress(done, total)`` is called after each
    frame; returning False cancels: the partial file is deleted, the target is left as it
    was and None is returned. Otherwise returns the number of frames written.
    """
    try:
        import imageio.v2 as imageio
    except ImportError:  # pragma: no cover - the animation extra is missing
        raise OSError(
            "animation export needs imageio and imageio-ffmpeg: "
            "pip install 'polyform-sim[animation]'"
        ) from None
    import numpy as np

    written = 0
    try:
        with temporary_target(path, ANIMATION_SUFFIXES) as tmp:
            if tmp.endswith(".mp4"):
                writer = imageio.get_writer(
                    tmp,
                    format="FFMPEG",
                    mode="I",
                    fps=fps,
                    codec="libx264",
                    quality=8,
                    macro_block_size=1,
                    pixelformat="yuv420p",
                    ffmpeg_log_level="error",
                )
            else:
                writer = imageio.get_writer(
                    tmp, format="GIF", mode="I", duration=1000.0 / fps, loop=0
                )
            try:
                for k in range(frames):
                    image = draw(k).convertToFormat(QtGui.QImage.Format.Format_RGB888)
                    w, h = image.width(), image.height()
                    stride = image.bytesPerLine()
                    buf = np.frombuffer(image.constBits(), dtype=np.uint8, count=stride * h)
                    rgb = buf.reshape(h, stride)[:, : 3 * w].reshape(h, w, 3)
                    writer.append_data(rgb.copy())
                    written += 1
                    if progress is not None and progress(written, frames) is False:
                        raise _Cancelled
            finally:
                writer.close()
    except _Cancelled:
        return None
    return written


# ---------------------------------------------------------------------- headless


def ensure_application() -> QtWidgets.QApplication:
    """The running QApplication, or a new one (offscreen when there is no display)."""
    app = QtWidgets.QApplication.instance()
    if app is None:
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
        import pyqtgraph as pg

        app = QtWidgets.QApplication(["polyform"])
        pg.setConfigOptions(antialias=True, background="w", foreground="k")
    return app  # type: ignore[return-value]


def parse_size(text: str) -> tuple[int, int]:
    """``"WxH"`` as (W, H), both at least 16 pixels."""
    w, sep, h = text.lower().partition("x")
    try:
        size = (int(w), int(h))
    except ValueError:
        size = (0, 0)
    if not sep or min(size) < 16:
        raise ValueError(f"--size: use WIDTHxHEIGHT in pixels, each at least 16 (got {text!r})")
    return size


def offscreen_stack(scenario: Any, run: Any, size: tuple[int, int]) -> Any:
    """An `ArenaStack` of ``size`` pixels showing ``run``, never shown on screen."""
    from .arena.stack import ArenaStack

    ensure_application()
    stack = ArenaStack()
    view = stack.view
    view.setAttribute(QtCore.Qt.WidgetAttribute.WA_DontShowOnScreen, True)
    view.resize(*size)
    view.show()
    stack.set_scenario(scenario)
    stack.set_run(run)
    QtWidgets.QApplication.processEvents()
    view.reset_zoom()
    return stack


def show_moment(stack: Any, phase: str, time: float | None) -> None:
    """Show ``phase`` at ``time``: seconds of execution, the share (0–1) of the sweep
    revealed for scan, the Heap candidate's index for assign (as ``polyform-gui --time``)."""
    run = stack.run
    if phase == "scan":
        share = 1.0 if time is None else min(max(time, 0.0), 1.0)
        stack.show("scan", sweep=(None, int(round(share * stack.beams.n_beams))))
    elif phase == "assign" and time is not None and run.trace is not None:
        from itertools import islice

        from polyform_gui.core.assignment import heap_permutations

        k = min(max(int(time), 0), len(run.trace.sums) - 1)
        perm = next(islice(heap_permutations(len(run.goals)), k, None))
        stack.show("assign", candidate=perm)
    else:
        t = float(run.times[-1]) if time is None else float(time)
        stack.show(phase, time=t)
    QtWidgets.QApplication.processEvents()


def render_scenario(
    scenario: Any,
    path: str | os.PathLike[str],
    *,
    phase: str = "execute",
    time: float | None = None,
    size: tuple[int, int] = (900, 900),
    run: Any = None,
) -> None:
    """Simulate ``scenario`` (unless ``run`` is given) and write the arena at ``phase`` and
    ``time`` to ``path`` (.png, .svg, .pdf): the picture File → Export writes."""
    if run is None:
        from polyform_gui.core.simulation import simulate

        run = simulate(scenario)
    stack = offscreen_stack(scenario, run, size)
    show_moment(stack, phase, time)
    write_picture(stack.view, path, title=f"Polyform arena: {scenario.name or 'scenario'}")


SWEEP_SECONDS = 3.0  # a sweep replays in this long, as in the app's playback


def animation_duration(run: Any, phase: str) -> float:
    """Seconds the animation lasts: the run's execution, or the sweep's replay."""
    return SWEEP_SECONDS if phase == "scan" else float(run.times[-1] - run.times[0])


def draw_frame(stack: Any, phase: str, k: int, frames: int, fps: float) -> None:
    """Put the arena at frame ``k`` of ``frames``."""
    run = stack.run
    if phase == "scan":
        beams = stack.beams.n_beams
        stack.show("scan", sweep=(None, round(beams * (k + 1) / frames)))
    else:
        t = min(float(run.times[0]) + k / fps, float(run.times[-1]))
        if stack.phase != "execute":
            stack.show("execute", time=t)
        else:
            stack.set_time(t)


def frame_caption(run: Any, phase: str, k: int, frames: int, fps: float) -> str:
    """What frame ``k`` shows: the execution's time, or how far the sweep is. Every frame's
    differs from the one before, so a GIF writer (Pillow merges identical frames into one
    longer frame) keeps fps x duration frames, as an MP4 does."""
    if phase == "scan":
        return f"sweep {k + 1}/{frames}"
    t = float(run.times[0]) + k / fps
    decimals = max(2, math.ceil(math.log10(fps)) + 1) if fps > 0 else 2
    return f"t = {t:.{decimals}f} s"


def stamp(image: QtGui.QImage, text: str) -> None:
    """``text`` in the top-left corner of ``image``, dark on a light box."""
    painter = QtGui.QPainter(image)
    try:
        painter.setRenderHint(QtGui.QPainter.RenderHint.TextAntialiasing, True)
        font = QtGui.QFont()
        font.setPixelSize(max(8, round(image.height() / image.devicePixelRatio() / 32)))
        painter.setFont(font)
        box = painter.fontMetrics().boundingRect(text).adjusted(-3, -2, 3, 2)
        box.moveTopLeft(QtCore.QPoint(2, 2))
        painter.fillRect(box, QtGui.QColor(255, 255, 255, 220))
        painter.setPen(QtGui.QColor("#111111"))
        painter.drawText(box, int(QtCore.Qt.AlignmentFlag.AlignCenter), text)
    finally:
        painter.end()


def _check_animation(phase: str, fps: float) -> None:
    if phase not in ("execute", "scan"):
        raise ValueError(f"--phase: animate execute or scan (got {phase!r})")
    if not fps > 0:
        raise ValueError(f"--fps: must be above 0 (got {fps})")


def animate_run(
    scenario: Any,
    run: Any,
    path: str | os.PathLike[str],
    *,
    phase: str = "execute",
    fps: float = 25.0,
    size: tuple[int, int] = (800, 800),
    progress: Callable[[int, int], bool | None] | None = None,
) -> int | None:
    """Write ``run``'s execution (or its sweep) to an MP4 or GIF of ``size`` (made even),
    fps x duration frames; returns the frames written, None when ``progress`` cancelled."""
    _check_animation(phase, fps)
    stack = offscreen_stack(scenario, run, even_size(*size))
    frames = animation_frames(animation_duration(run, phase), fps)

    def draw(k: int) -> QtGui.QImage:
        draw_frame(stack, phase, k, frames, fps)
        image = render_image(stack.view, 1.0)
        stamp(image, frame_caption(run, phase, k, frames, fps))
        return image

    return write_animation(path, frames, draw, fps=fps, progress=progress)


# ---------------------------------------------------------------------- the command line


def _cli_scenario(args: Any) -> Any:
    from polyform_gui.core import scenario as sc

    return sc.load(args.scenario) if args.scenario else sc.default_scenario()


def cli_render(args: Any) -> int:
    """``polyform render [SCENARIO] --phase P --time T --out arena.png|svg|pdf [--size WxH]``."""
    name = Path(args.out).name
    if Path(name).suffix.lower() not in PICTURE_SUFFIXES:
        raise ValueError(f"--out: {name}: use a name ending in {', '.join(PICTURE_SUFFIXES)}")
    scenario = _cli_scenario(args)
    render_scenario(
        scenario, args.out, phase=args.phase, time=args.time, size=parse_size(args.size)
    )
    return 0


def cli_animate(args: Any) -> int:
    """``polyform animate [SCENARIO] --out run.mp4|run.gif [--fps F] [--phase execute|scan]
    [--size WxH]``, with a progress bar on stderr."""
    from tqdm import tqdm

    from polyform_gui.core.simulation import simulate

    if Path(args.out).suffix.lower() not in ANIMATION_SUFFIXES:
        raise ValueError(f"--out: use a .mp4 or .gif name (got {args.out!r})")
    size = parse_size(args.size)
    _check_animation(args.phase, args.fps)
    scenario = _cli_scenario(args)
    run = simulate(scenario)
    with tqdm(total=1, unit="frame", disable=args.quiet, leave=False) as bar:

        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        frames = animate_run(
            scenario, run, args.out, phase=args.phase, fps=args.fps, size=size, progress=progress
        )
    if not args.quiet:
        print(f"{frames} frames in {args.out}", file=sys.stderr)
    return 0
