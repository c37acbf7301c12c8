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
from contextlib import contextmanager, suppress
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


def paint(item: Any, painter: QtGui.QPainter, *, vector: bool = False) -> None:
    """Paint ``item``'s picture at (0, 0), one logical pixel per scene unit.

    ``vector`` (SVG, PDF): pyqtgraph's items are put in their export mode, so every
    marker is drawn as a shape (on screen they are stamped from pixmaps).
    """
    scene, source = _scene_and_source(item)
    painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing)
    painter.setRenderHint(QtGui.QPainter.RenderHint.TextAntialiasing)
    target = QtCore.QRectF(0.0, 0.0, source.width(), source.height())
    # Items cached as pixmaps for the screen (arena/stack.py) are painted as themselves:
    # vectors in an SVG or PDF, exact pixels at any scale.
    no_cache = QtWidgets.QGraphicsItem.CacheMode.NoCache
    cached = [(it, it.cacheMode()) for it in scene.items() if it.cacheMode() != no_cache]
    for it in scene.items():  # pyqtgraph's own exporters do the same
        if vector and hasattr(it, "setExportMode"):
            it.setExportMode(True, {"antialias": True, "resolutionScale": 1.0})
    for it, _ in cached:
        it.setCacheMode(no_cache)
    try:
        if isinstance(item, QtWidgets.QGraphicsView) and hasattr(item, "draw_arena_background"):
            # the view's own background (the arena's fill and grid): not part of the scene
            painter.save()
            painter.translate(-source.topLeft())
            item.draw_arena_background(painter)
            painter.restore()
        scene.render(painter, target, source, QtCore.Qt.AspectRatioMode.IgnoreAspectRatio)
    finally:
        for it, mode in cached:
            it.setCacheMode(mode)
        for it in scene.items():
            if vector and hasattr(it, "setExportMode"):
                it.setExportMode(False)


def render_image(item: Any, scale: float = 1.0) -> QtGui.QImage:
    """``item``'s picture as an image ``scale`` times its logical size (white background).

    At 1x the scene is painted straight into the image (the screen's pixels). At any
    other scale it is drawn from the picture's SVG (`svg_text`): a cosmetic pen (every
    pyqtgraph pen) is one device pixel wide whatever the scale, so painted at 2x every
    line came out half as thick as on screen; the SVG has real stroke widths.
    """
    size = picture_size(item)
    width, height = max(1, round(size.width() * scale)), max(1, round(size.height() * scale))
    image = QtGui.QImage(width, height, QtGui.QImage.Format.Format_ARGB32_Premultiplied)
    image.fill(QtGui.QColor("white"))
    if abs(scale - 1.0) < 1e-9:
        painter = QtGui.QPainter(image)
        try:
            paint(item, painter)
        finally:
            painter.end()
        return image
    from PySide6.QtSvg import QSvgRenderer

    renderer = QSvgRenderer(QtCore.QByteArray(svg_text(item).encode("utf-8")))
    painter = QtGui.QPainter(image)
    try:
        painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing)
        painter.setRenderHint(QtGui.QPainter.RenderHint.TextAntialiasing)
        renderer.render(painter, QtCore.QRectF(0.0, 0.0, width, height))
    finally:
        painter.end()
    image.setDevicePixelRatio(scale)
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


def svg_text(item: Any, title: str = "") -> str:
    """``item``'s picture as an SVG document: Qt's SVG with its transforms baked into the
    geometry (`polyform_gui.ui.svg`), so that every renderer draws what Qt draws."""
    from PySide6.QtSvg import QSvgGenerator

    from .svg import bake_transforms

    size = picture_size(item)
    buffer = QtCore.QBuffer()
    buffer.open(QtCore.QIODevice.OpenModeFlag.WriteOnly)
    generator = QSvgGenerator()
    generator.setOutputDevice(buffer)
    generator.setSize(size)
    generator.setViewBox(QtCore.QRect(0, 0, size.width(), size.height()))
    generator.setResolution(round(SCREEN_DPI))
    generator.setTitle(title)
    _paint_on(generator, item, "SVG")
    buffer.close()
    return bake_transforms(bytes(buffer.data().data()).decode("utf-8"))


def _svg_into(item: Any, device: QtCore.QIODevice, title: str) -> None:
    device.write(svg_text(item, title).encode("utf-8"))


def _pdf_into(item: Any, device: QtCore.QIODevice, title: str) -> None:
    size = picture_size(item)
    writer = QtGui.QPdfWriter(device)
    writer.setResolution(round(SCREEN_DPI))
    points = QtCore.QSizeF(size.width(), size.height()) * (72.0 / SCREEN_DPI)
    writer.setPageSize(QtGui.QPageSize(points, QtGui.QPageSize.Unit.Point, "picture"))
    writer.setPageMargins(QtCore.QMarginsF(0, 0, 0, 0))
    writer.setTitle(title)
    _paint_on(writer, item, "PDF")
    del writer  # the PDF is finished when its writer goes


def _paint_on(device: QtGui.QPaintDevice, item: Any, kind: str) -> None:
    painter = QtGui.QPainter()
    if not painter.begin(device):
        raise OSError(f"the {kind} picture could not be drawn")
    try:
        paint(item, painter, vector=True)
    finally:
        painter.end()


def picture_bytes(
    item: Any,
    suffix: str,
    *,
    title: str = "",
    width: int | None = None,
    scale: float | None = None,
) -> bytes:
    """``item``'s picture encoded as ``suffix`` says (.png, .svg, .pdf), in memory: the
    file is then written by `core.outputs`, which names the path and the reason when
    that fails (a full disk), where Qt's encoders say neither."""
    buffer = QtCore.QBuffer()
    buffer.open(QtCore.QIODevice.OpenModeFlag.WriteOnly)
    if suffix == ".png":
        if scale is None:
            logical = max(1, picture_size(item).width())
            scale = (width / logical) if width else 2.0
        image = render_image(item, scale)
        if image.isNull() or not image.save(buffer, "PNG"):
            raise OSError(f"the {image.width()} x {image.height()} image could not be made")
    elif suffix == ".svg":
        _svg_into(item, buffer, title)
    else:
        _pdf_into(item, buffer, title)
    buffer.close()
    data = bytes(buffer.data().data())
    if not data:
        raise OSError(f"the {suffix[1:].upper()} picture came out empty")
    return data


def write_picture(
    item: Any,
    path: str | os.PathLike[str],
    *,
    title: str = "",
    width: int | None = None,
    scale: float | None = None,
    label: str = "",
) -> None:
    """Write ``item``'s picture (a view, scene or pyqtgraph item) to ``path``.

    The format follows the extension: .png (``scale`` times the logical size, or ``width``
    pixels wide; 2x by default), .svg or .pdf (vector, the logical size). Raises
    ``ValueError`` for another extension and ``OSError`` when the file cannot be written
    (one line naming the path, and ``label``, the option that gave it, and the reason);
    a failed write leaves nothing behind and the target untouched (`core.outputs`).
    """
    suffix = Path(path).suffix.lower()
    if suffix not in PICTURE_SUFFIXES:
        raise ValueError(f"{Path(path).name}: use a name ending in {', '.join(PICTURE_SUFFIXES)}")
    target = outputs.check(path, label=label)
    data = picture_bytes(item, suffix, title=title, width=width, scale=scale)
    outputs.write_all([(target, data)])


# ---------------------------------------------------------------------- animations


def animation_frames(duration: float, fps: float) -> int:
    """Frames in an animation of ``duration`` seconds at ``fps``: fps x duration, at least 1."""
    return max(1, round(duration * fps))


def even_size(width: int, height: int) -> tuple[int, int]:
    """The nearest even size not larger than (width, height): H.264 needs even sides."""
    return max(2, width - width % 2), max(2, height - height % 2)


class _Cancelled(Exception):
    """Raised inside the temporary-file block so the partial file is removed."""


#: Frames in one animation at most (about an hour of rendering; lower --fps for more).
MAX_FRAMES = 100_000


#: The environment variable naming the ffmpeg executable MP4 export runs.
FFMPEG_VARIABLE = "POLYFORM_FFMPEG"

#: What to install for MP4 export when no ffmpeg is found (GIF export needs none).
FFMPEG_MISSING = (
    "MP4 export needs ffmpeg, and none was found: install ffmpeg (Debian or Ubuntu: "
    "apt install ffmpeg; Fedora: dnf install ffmpeg; macOS: brew install ffmpeg; Windows: "
    "winget install ffmpeg) so that it is on PATH, or pip install imageio-ffmpeg, or set "
    f"{FFMPEG_VARIABLE} to its path; GIF export works without it"
)


def find_ffmpeg() -> str | None:
    """The ffmpeg that MP4 export runs, or None when there is none.

    In this order: the path in ``$POLYFORM_FFMPEG`` (refused with a message naming it when
    it is no executable file); the binary inside imageio-ffmpeg's wheel, when that package is
    installed (the ``animation`` extra); ``ffmpeg`` on ``PATH`` (the standalone app carries no
    ffmpeg of its own, so there it is the system's)."""
    import shutil

    named = os.environ.get(FFMPEG_VARIABLE, "")
    if named:
        found = shutil.which(named)
        if found is None:
            raise OSError(f"{FFMPEG_VARIABLE}={named!r}: no such executable file")
        return found
    try:
        import imageio_ffmpeg
    except ImportError:
        pass
    else:
        with suppress(RuntimeError):  # its binary missing and no system one
            return str(imageio_ffmpeg.get_ffmpeg_exe())
    return shutil.which("ffmpeg")


def check_animation_encoder(path: str | os.PathLike[str]) -> str | None:
    """What writing ``path`` (.mp4 or .gif) needs, checked before any work: the ffmpeg an
    MP4 goes through (returned), Pillow for a GIF (None returned). A missing one is an
    ``OSError`` saying what to install."""
    if Path(path).suffix.lower() == ".gif":
        try:
            import PIL  # noqa: F401 - a dependency of matplotlib, so normally installed
        except ImportError:  # pragma: no cover - Pillow is always there with matplotlib
            raise OSError("GIF export needs Pillow: pip install pillow") from None
        return None
    exe = find_ffmpeg()
    if exe is None:
        raise OSError(FFMPEG_MISSING)
    return exe


class _Ffmpeg:
    """H.264 in an MP4 through ffmpeg (`find_ffmpeg`): raw RGB frames on
    its stdin, its messages kept in a file, so a failure (a full disk) is one error with
    ffmpeg's reason, and its exit status is checked (an unfinished file is never kept)."""

    def __init__(self, path: str, fps: float, exe: str) -> None:
        self.path, self.fps, self.exe = path, fps, exe
        self.proc: Any = None
        self.log: Any = None
        self.size: tuple[int, int] | None = None

    def _start(self, width: int, height: int) -> None:
        import subprocess
        import tempfile
        from fractions import Fraction

        rate = Fraction(self.fps).limit_denominator(10_000)
        cmd = [self.exe, "-y", "-f", "rawvideo", "-vcodec", "rawvideo"]
        cmd += ["-s", f"{width}x{height}", "-pix_fmt", "rgb24", "-r", str(rate), "-i", "-"]
        cmd += ["-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p", "-crf", "10"]
        cmd += ["-v", "error", self.path]
        self.log = tempfile.TemporaryFile()  # noqa: SIM115 - closed by close/abort
        self.size = (width, height)
        # its own session: Ctrl+C reaches this process, which stops ffmpeg (abort)
        self.proc = subprocess.Popen(
            cmd,
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=self.log,
            start_new_session=True,
        )

    def append(self, rgb: Any) -> None:
        h, w = rgb.shape[:2]
        if self.proc is None:
            self._start(w, h)
        try:
            self.proc.stdin.write(rgb.tobytes())
        except OSError:  # ffmpeg stopped (a full disk): its own reason
            raise self._failure() from None

    def close(self) -> None:
        if self.proc is None:
            return
        with suppress(OSError):
            self.proc.stdin.close()
        if self.proc.wait() != 0:
            raise self._failure()
        self.log.close()

    def abort(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        if self.proc is not None and self.proc.stdin is not None:
            with suppress(OSError):  # its pipe, or a cancelled export leaves it open
                self.proc.stdin.close()
        if self.log is not None:
            self.log.close()

    def _failure(self) -> OSError:
        import re

        self.abort_wait()
        self.log.seek(0)
        lines = self.log.read().decode("utf-8", "replace").splitlines()
        self.log.close()
        said = [re.sub(r"^\[[^]]*\] *", "", line).strip() for line in lines if line.strip()]
        code = self.proc.returncode
        if said:
            return OSError(f"ffmpeg: {said[-1]}")
        if code is not None and code < 0:
            import signal

            name = signal.Signals(-code).name if -code in signal.valid_signals() else -code
            meaning = " (file size limit exceeded)" if name == "SIGXFSZ" else ""
            return OSError(f"ffmpeg was killed by {name}{meaning}")
        return OSError(f"ffmpeg stopped with exit status {code}")

    def abort_wait(self) -> None:
        with suppress(OSError):
            self.proc.stdin.close()
        try:
            self.proc.wait(timeout=30)
        except Exception:  # noqa: BLE001 - it is stopped either way
            self.proc.kill()
            self.proc.wait()


def _rgb(image: QtGui.QImage) -> Any:
    import numpy as np

    image = image.convertToFormat(QtGui.QImage.Format.Format_RGB888)
    w, h = image.width(), image.height()
    stride = image.bytesPerLine()
    buf = np.frombuffer(image.constBits(), dtype=np.uint8, count=stride * h)
    return buf.reshape(h, stride)[:, : 3 * w].reshape(h, w, 3).copy()


class _GifFrames:
    """A GIF's frames reduced to their palettes on a thread of their own as they come, so
    the frames are painted on the GUI thread while the last ones are reduced. `finish`
    encodes the file in memory; `abort` drops what was queued and returns at once:
    nothing is encoded for a cancelled export (Pillow, through imageio, quantised every
    captured frame at the close: 16 s on the GUI thread for the frames of a long run)."""

    QUEUE_FRAMES = 4

    def __init__(self, fps: float) -> None:
        import queue
        import threading

        self._fps = fps
        self._queue: queue.Queue[Any] = queue.Queue(maxsize=self.QUEUE_FRAMES)
        self._stop = threading.Event()
        self._error: BaseException | None = None
        self._frames: list[Any] = []
        self._thread = threading.Thread(target=self._run, name="gif-frames", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        from PIL import Image

        try:
            while not self._stop.is_set():
                frame = self._queue.get()
                if frame is None:
                    return
                image = Image.fromarray(frame, "RGB")
                self._frames.append(image.convert("P", palette=Image.Palette.ADAPTIVE, colors=256))
        except BaseException as exc:  # noqa: BLE001 - handed to the painting thread
            self._error = exc

    def put(self, frame: Any) -> None:
        """Queue one (h, w, 3) uint8 frame (waits while the thread is that far behind)."""
        import queue

        while True:
            if self._error is not None:
                raise OSError(f"the animation could not be encoded: {self._error}")
            try:
                self._queue.put(frame, timeout=0.1)
                return
            except queue.Full:
                if not self._thread.is_alive():
                    raise OSError("the animation's encoder stopped") from None

    def finish(self) -> bytes:
        """The GIF, every frame queued in it."""
        import io

        self._queue.put(None)
        self._thread.join()
        if self._error is not None:
            raise OSError(f"the animation could not be encoded: {self._error}")
        if not self._frames:
            raise OSError("the animation has no frames")
        data = io.BytesIO()
        first, *rest = self._frames
        first.save(
            data,
            format="GIF",
            save_all=True,
            append_images=rest,
            duration=1000.0 / self._fps,
            loop=0,
        )
        return data.getvalue()

    def abort(self) -> None:
        """Stop now: the frames queued are dropped, nothing more is encoded."""
        import queue

        self._stop.set()
        while True:  # unblock the thread if it waits for a frame
            try:
                self._queue.get_nowait()
            except queue.Empty:
                break
        with suppress(queue.Full):
            self._queue.put_nowait(None)
        self._thread.join()
        self._frames = []


def write_animation(
    path: str | os.PathLike[str],
    frames: int,
    draw: Callable[[int], QtGui.QImage],
    *,
    fps: float,
    progress: Callable[[int, int], bool | None] | None = None,
    label: str = "",
) -> int | None:
    """Write ``frames`` images from ``draw(k)`` to an MP4 or GIF, one frame at a time.

    An MP4's frames are streamed to ffmpeg (`find_ffmpeg`), never held
    together in memory; a GIF's are reduced to their palettes by Pillow on a thread of
    their own (`_GifFrames`), then the GIF is made in memory and written.
    ``progress(done, total)`` is called after each frame; returning False cancels at once,
    nothing more encoded: the partial file is deleted, the target is left as it was and
    None is returned. Otherwise
    returns the number of frames written. A failed write (a full disk) is one ``OSError``
    naming the path, and ``label`` (the option that gave it), and the reason; nothing is
    left behind.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise ValueError(f"{Path(path).name}: use a name ending in {', '.join(ANIMATION_SUFFIXES)}")
    exe = check_animation_encoder(path)  # before any frame
    target = outputs.check(path, label=label)

    def each_frame(put: Callable[[Any], None]) -> bool:
        for k in range(frames):
            put(_rgb(draw(k)))
            if progress is not None and progress(k + 1, frames) is False:
                return False
        return True

    if suffix == ".gif":
        gif = _GifFrames(fps)
        try:
            if not each_frame(gif.put):
                gif.abort()
                return None
            data = gif.finish()
        except BaseException:
            gif.abort()
            raise
        outputs.write_all([(target, data)])
        return frames
    try:
        with outputs.writing(path, suffix=suffix, label=label) as tmp:
            assert exe is not None
            mp4 = _Ffmpeg(tmp, fps, exe)
            try:
                if not each_frame(mp4.append):
                    raise _Cancelled
                mp4.close()
            except OSError as exc:
                raise outputs.OutputError(
                    f"cannot write {target.describe()}: {exc.strerror or exc}"
                ) from None
            finally:
                mp4.abort()
    except _Cancelled:
        return None
    return frames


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
    label: str = "",
) -> None:
    """Simulate ``scenario`` (unless ``run`` is given) and write the arena at ``phase`` and
    ``time`` to ``path`` (.png, .svg, .pdf): the picture File → Export writes."""
    if run is None:
        from polyform_gui.core.simulation import simulate

        run = simulate(scenario)
    stack = offscreen_stack(scenario, run, size)
    show_moment(stack, phase, time)
    title = f"Polyform arena: {scenario.name or 'scenario'}"
    write_picture(stack.view, path, title=title, label=label)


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
        t = frame_time(run, k, frames)
        if stack.phase != "execute":
            stack.show("execute", time=t)
        else:
            stack.set_time(t)


def frame_time(run: Any, k: int, frames: int) -> float:
    """The execution time frame ``k`` of ``frames`` shows: from the run's start to its end
    (the last frame is the formation as it ends), evenly spaced."""
    t0, t1 = float(run.times[0]), float(run.times[-1])
    if frames <= 1:
        return t1
    return min(t0 + (t1 - t0) * k / (frames - 1), t1)


def frame_caption(run: Any, phase: str, k: int, frames: int, fps: float) -> str:
    """What frame ``k`` shows: the execution's time, or how far the sweep is. Every frame's
    differs from the one before, so a GIF writer (Pillow merges identical frames into one
    longer frame) keeps fps x duration frames, as an MP4 does."""
    if phase == "scan":
        return f"sweep {k + 1}/{frames}"
    t = frame_time(run, k, frames)
    decimals = max(2, math.ceil(math.log10(fps)) + 1) if fps > 0 else 2
    return f"t = {t:.{decimals}f} s"


def stamp(image: QtGui.QImage, text: str, inside: QtCore.QRectF | None = None) -> None:
    """``text`` in the top-right corner of ``inside`` (the plot area, in the image's
    logical pixels; default the whole image), dark on a light box: inside the plot it
    covers no axis label."""
    painter = QtGui.QPainter(image)
    try:
        painter.setRenderHint(QtGui.QPainter.RenderHint.TextAntialiasing, True)
        font = QtGui.QFont()
        font.setPixelSize(max(8, round(image.height() / image.devicePixelRatio() / 32)))
        painter.setFont(font)
        box = painter.fontMetrics().boundingRect(text).adjusted(-3, -2, 3, 2)
        area = inside if inside is not None else QtCore.QRectF(image.rect())
        box.moveTopRight(QtCore.QPoint(int(area.right()) - 3, int(area.top()) + 3))
        painter.fillRect(box, QtGui.QColor(255, 255, 255, 220))
        painter.setPen(QtGui.QColor("#111111"))
        painter.drawText(box, int(QtCore.Qt.AlignmentFlag.AlignCenter), text)
    finally:
        painter.end()


def plot_area(view: Any) -> QtCore.QRectF:
    """The arena's plot area (inside the axes) in the view's picture, logical pixels."""
    _, source = _scene_and_source(view)
    box = view.plot_item.getViewBox().sceneBoundingRect()
    return box.translated(-source.topLeft())


def _check_animation(phase: str, fps: float) -> None:
    if phase not in ("execute", "scan"):
        raise ValueError(f"--phase: animate execute or scan (got {phase!r})")
    if not fps > 0 or not math.isfinite(fps):
        raise ValueError(f"--fps: must be a finite number above 0 (got {fps})")


def animate_run(
    scenario: Any,
    run: Any,
    path: str | os.PathLike[str],
    *,
    phase: str = "execute",
    fps: float = 25.0,
    size: tuple[int, int] = (800, 800),
    progress: Callable[[int, int], bool | None] | None = None,
    label: str = "",
) -> int | None:
    """Write ``run``'s execution (or its sweep) to an MP4 or GIF of ``size`` (made even),
    fps x duration frames (at most `MAX_FRAMES`); returns the frames written, None when
    ``progress`` cancelled."""
    _check_animation(phase, fps)
    duration = animation_duration(run, phase)
    frames = animation_frames(duration, fps)
    if frames > MAX_FRAMES:
        raise ValueError(
            f"--fps: {fps:g} frames per second for {duration:g} s is {frames} frames; "
            f"at most {MAX_FRAMES} are written (a lower --fps gives fewer)"
        )
    stack = offscreen_stack(scenario, run, even_size(*size))

    def draw(k: int) -> QtGui.QImage:
        draw_frame(stack, phase, k, frames, fps)
        image = render_image(stack.view, 1.0)
        stamp(image, frame_caption(run, phase, k, frames, fps), plot_area(stack.view))
        return image

    return write_animation(path, frames, draw, fps=fps, progress=progress, label=label)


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
    size = parse_size(args.size)
    outputs.check(args.out, label="--out")  # before the run
    render_scenario(scenario, args.out, phase=args.phase, time=args.time, size=size, label="--out")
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
    outputs.check(args.out, label="--out")  # before the run
    check_animation_encoder(args.out)  # an MP4 without ffmpeg: said before the run
    scenario = _cli_scenario(args)
    run = simulate(scenario)
    with tqdm(total=1, unit="frame", disable=args.quiet, leave=False) as bar:

        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        frames = animate_run(
            scenario,
            run,
            args.out,
            phase=args.phase,
            fps=args.fps,
            size=size,
            progress=progress,
            label="--out",
        )
    if not args.quiet:
        print(f"{frames} frames in {args.out}", file=sys.stderr)
    return 0
