"""Run the core's long generators off the GUI thread, with progress and cancel.

The core does long work as a generator that yields ``(phase, fraction)`` and returns its
result (DESIGN.md section 4). `Task` drives such a generator on a `QThread`, relays each
yield as `Task.progress`, and stops at the next yield after `Task.cancel`.
"""

from __future__ import annotations

import gc
import threading
import traceback
from collections.abc import Callable, Generator
from typing import Any

from PySide6.QtCore import QCoreApplication, QObject, QThread, QTimer, Signal, Slot

GeneratorFactory = Callable[[], Generator[Any, Any, Any]]

# Threads whose job outlived `Task.wait`, kept referenced until they end.
_ABANDONED: set[tuple[QThread, QObject]] = set()


class _Worker(QObject):
    """Lives on the worker thread; runs one generator to its end, a cancel, or an error.

    Every signal carries the job's number, so a `Task` can tell a late signal from a job
    it has let go (see `Task.wait`) from its current job's.
    """

    progress = Signal(int, str, float)
    finished = Signal(int, object)
    failed = Signal(int, str)
    cancelled = Signal(int)

    def __init__(self, job: int, factory: GeneratorFactory, stop: threading.Event) -> None:
        super().__init__()
        self._job = job
        self._factory = factory
        self._stop = stop

    @Slot()
    def run(self) -> None:
        job = self._job
        try:
            gen = self._factory()
            while True:
                if self._stop.is_set():
                    gen.close()
                    self.cancelled.emit(job)
                    return
                try:
                    item = next(gen)
                except StopIteration as stop:
                    self.finished.emit(job, stop.value)
                    return
                phase, fraction = _as_progress(item)
                self.progress.emit(job, phase, fraction)
        except Exception as exc:  # noqa: BLE001 - every failure is reported, not raised
            detail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
            self.failed.emit(job, detail)


def _as_progress(item: Any) -> tuple[str, float]:
    if isinstance(item, tuple) and len(item) == 2:
        return str(item[0]), float(item[1])
    return str(item), float("nan")


def wait_for_abandoned(msecs: int = 5_000) -> bool:
    """Give jobs let go by `Task.wait` time to end (they are asked to stop); True if all did.

    Called before the application exits: destroying a `QThread` that still runs aborts the
    process, so a caller that gets False should leave with ``os._exit``.
    """
    for thread, _ in list(_ABANDONED):
        if not thread.wait(msecs):
            return False
    QCoreApplication.sendPostedEvents()  # deliver the releases the threads' ends queued
    return True


class Task(QObject):
    """One background job at a time: ``start(factory)``, then one of the end signals.

    ``factory`` is a zero-argument callable returning the generator; it is called on the
    worker thread, so the generator's set-up runs there too. Signals arrive on the thread
    that owns the `Task` (the GUI thread).
    """

    progress = Signal(str, float)
    finished = Signal(object)
    failed = Signal(str)
    cancelled = Signal()
    runningChanged = Signal(bool)

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._thread: QThread | None = None
        self._worker: _Worker | None = None
        self._stop = threading.Event()
        self._job = 0

    @property
    def running(self) -> bool:
        """Whether a job is under way (its thread not yet ended)."""
        return self._thread is not None

    def start(self, factory: GeneratorFactory) -> None:
        """Run the generator made by ``factory``; `RuntimeError` if a job is already running."""
        if self._thread is not None:
            raise RuntimeError("a task is already running")
        self._stop = threading.Event()
        self._job += 1
        thread = QThread()
        worker = _Worker(self._job, factory, self._stop)
        worker.moveToThread(thread)
        thread.started.connect(worker.run)
        # The worker lives on its thread: it is deleted there, as the thread ends.
        thread.finished.connect(worker.deleteLater)
        worker.progress.connect(self._on_progress)
        worker.finished.connect(self._on_finished)
        worker.failed.connect(self._on_failed)
        worker.cancelled.connect(self._on_cancelled)
        self._thread, self._worker = thread, worker
        thread.start()
        self.runningChanged.emit(True)

    def cancel(self) -> None:
        """Ask the job to stop at its next yield (`cancelled` follows); no-op when idle."""
        self._stop.set()

    def wait(self, msecs: int = 10_000) -> bool:
        """Cancel and block until the thread has ended (for closing the window).

        A job still inside one long step after ``msecs`` is let go: its thread is kept
        until the step returns, and whatever it sends afterwards is ignored.
        """
        if self._thread is None:
            return True
        self._stop.set()
        self._thread.quit()  # leaves the thread's event loop once the job has returned
        done = bool(self._thread.wait(msecs))
        if done:
            self._cleanup()
        else:
            self._abandon()
        self.runningChanged.emit(False)
        return done

    # The worker's signals are queued to this thread, so these run on the GUI thread. A
    # signal from another job than the current one (one let go by `wait`) is dropped.

    def _current(self, job: int) -> bool:
        return self._thread is not None and job == self._job

    def _on_progress(self, job: int, phase: str, fraction: float) -> None:
        if self._current(job) and not self._stop.is_set():
            self.progress.emit(phase, fraction)

    def _on_finished(self, job: int, result: object) -> None:
        if self._current(job):
            self._end()
            self.finished.emit(result)

    def _on_failed(self, job: int, message: str) -> None:
        if self._current(job):
            self._end()
            self.failed.emit(message)

    def _on_cancelled(self, job: int) -> None:
        if self._current(job):
            self._end()
            self.cancelled.emit()

    def _end(self) -> None:
        if self._thread is not None:
            self._thread.quit()
            self._thread.wait()
        self._cleanup()
        self.runningChanged.emit(False)

    def _abandon(self) -> None:
        """Let go of a job still inside a long step without destroying its thread.

        Deleting a running `QThread` aborts the process, so the thread is kept here until
        the step returns (the stop flag is already set) and deleted then.
        """
        thread, worker = self._thread, self._worker
        assert thread is not None and worker is not None
        entry = (thread, worker)
        _ABANDONED.add(entry)

        def release() -> None:
            if entry in _ABANDONED:
                _ABANDONED.discard(entry)
                thread.deleteLater()

        thread.finished.connect(release)
        if thread.isFinished():  # it ended between the wait and the connect
            release()
        self._thread = None
        self._worker = None

    def _cleanup(self) -> None:
        if self._thread is not None:
            self._thread.deleteLater()
        self._thread = None
        self._worker = None


class GuiGarbageCollector(QObject):
    """Collect reference cycles on the GUI thread only, on a timer.

    Python's collector runs in whichever thread happens to allocate when a threshold is
    crossed. Worker threads allocate the most, so unreachable Qt wrappers (closed windows,
    replaced plot items) would be destroyed there, off the thread that owns them, which
    Qt does not allow and which can crash or deadlock against the GUI thread. Automatic
    collection is therefore switched off and this timer runs the same generational
    collection on the GUI thread (pyqtgraph's ``GarbageCollector`` does the same).
    `stop` puts automatic collection back as it was. This covers cycles only: an object
    whose last reference a worker drops is still freed there, so workers hold no Qt
    objects.
    """

    def __init__(self, interval_ms: int = 500, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._threshold = gc.get_threshold()
        self._was_enabled = gc.isenabled()
        self._timer = QTimer(self)
        self._timer.setInterval(interval_ms)
        self._timer.timeout.connect(self.check)
        gc.disable()
        self._timer.start()

    @Slot()
    def check(self) -> None:
        """Collect the generations whose counts are above Python's own thresholds."""
        c0, c1, c2 = gc.get_count()
        t0, t1, t2 = self._threshold
        if c0 > t0:
            generation = 2 if (c1 > t1 and c2 > t2) else 1 if c1 > t1 else 0
            gc.collect(generation)

    def stop(self) -> None:
        """Stop the timer; automatic collection is as it was before this collector."""
        self._timer.stop()
        if self._was_enabled:
            gc.enable()
