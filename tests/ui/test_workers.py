"""The background task: progress, result, failure and cancel of a core generator."""

from __future__ import annotations

import gc
import threading
import time
from collections.abc import Generator

from polyform_gui.ui import workers
from polyform_gui.ui.workers import Task


def counting(n: int, delay: float = 0.0) -> Generator[tuple[str, float], None, int]:
    for k in range(n):
        if delay:
            time.sleep(delay)
        yield ("count", k / n)
    return n * 10


class StuckJob:
    """A job factory: the job yields once, then blocks in one long step until `release`."""

    def __init__(self, late: str = "after", result: object = None) -> None:
        self.entered, self.release, self.ended = (threading.Event() for _ in range(3))
        self.late, self.result = late, result

    def __call__(self) -> Generator[tuple[str, float], None, object]:
        yield ("start", 0.0)
        self.entered.set()
        self.release.wait(30)
        self.ended.set()
        yield (self.late, 0.5)
        return self.result

    def let_go(self, task: Task, msecs: int) -> bool:
        """Start the job on ``task``, wait until it is stuck, then `Task.wait` ``msecs``."""
        task.start(self)
        assert self.entered.wait(5)
        return task.wait(msecs)


def test_result_and_progress(qtbot: object) -> None:
    task = Task()
    seen: list[tuple[str, float]] = []
    task.progress.connect(lambda p, f: seen.append((p, f)))
    with qtbot.waitSignal(task.finished, timeout=5000) as blocker:
        task.start(lambda: counting(4))
    assert blocker.args == [40]
    assert not task.running
    qtbot.waitUntil(lambda: len(seen) == 4)
    assert seen[0] == ("count", 0.0)


def test_runs_off_the_gui_thread(qtbot: object) -> None:
    where: list[threading.Thread] = []

    def gen() -> Generator[tuple[str, float], None, None]:
        where.append(threading.current_thread())
        yield ("x", 0.0)

    task = Task()
    with qtbot.waitSignal(task.finished, timeout=5000):
        task.start(gen)
    assert where and where[0] is not threading.main_thread()


def test_failure_is_reported(qtbot: object) -> None:
    def broken() -> Generator[tuple[str, float], None, None]:
        yield ("a", 0.0)
        raise ValueError("no formation here")

    task = Task()
    with qtbot.waitSignal(task.failed, timeout=5000) as blocker:
        task.start(broken)
    assert "no formation here" in blocker.args[0]
    assert not task.running


def test_cancel_stops_at_the_next_yield(qtbot: object) -> None:
    closed = threading.Event()

    def endless() -> Generator[tuple[str, float], None, None]:
        try:
            while True:
                time.sleep(0.005)
                yield ("spin", 0.5)
        finally:
            closed.set()

    task = Task()
    with qtbot.waitSignal(task.progress, timeout=5000):
        task.start(endless)
    with qtbot.waitSignal(task.cancelled, timeout=5000):
        task.cancel()
    assert closed.is_set() and not task.running
    # A new job can start after a cancel.
    with qtbot.waitSignal(task.finished, timeout=5000):
        task.start(lambda: counting(2))


def test_wait_abandons_a_running_job(qtbot: object) -> None:
    task = Task()
    got: list[object] = []
    task.finished.connect(got.append)
    task.start(lambda: counting(1000, 0.002))
    assert task.wait(5000)
    assert not task.running
    qtbot.wait(20)
    assert got == []


def test_a_step_longer_than_the_wait_is_let_go_not_destroyed(qtbot: object) -> None:
    # Destroying a QThread that still runs aborts the process; `wait` must let it finish.
    job = StuckJob()
    task = Task()
    assert job.let_go(task, 100) is False  # the step is still blocked
    assert not task.running  # a new job may start
    qtbot.wait(50)  # deferred deletes run here; a destroyed running thread would abort
    job.release.set()
    assert job.ended.wait(5)
    qtbot.waitUntil(lambda: not workers._ABANDONED, timeout=5000)


def test_cycles_are_collected_on_the_gui_thread_only(qtbot: object) -> None:
    # The conftest runs a GuiGarbageCollector, as the application does.
    assert not gc.isenabled()
    where: set[str] = set()

    def note(phase: str, info: dict) -> None:
        if phase == "start":
            where.add(threading.current_thread().name)

    def churn() -> Generator[tuple[str, float], None, int]:
        for k in range(20):
            for _ in range(20_000):
                a: list = []
                a.append(a)  # a cycle only the collector frees
            yield ("churn", k / 20)
        return 0

    gc.callbacks.append(note)
    try:
        task = Task()
        with qtbot.waitSignal(task.finished, timeout=30_000):
            task.start(churn)
        qtbot.waitUntil(lambda: bool(where), timeout=5000)  # the timer collected
    finally:
        gc.callbacks.remove(note)
    assert where == {threading.main_thread().name}


def test_a_job_let_go_cannot_speak_for_the_next_one(qtbot: object) -> None:
    job = StuckJob(late="old late", result="old")  # its late progress comes mid next job

    def next_job() -> Generator[tuple[str, float], None, str]:
        for k in range(40):
            time.sleep(0.01)
            yield ("new", k / 40)
        return "new"

    task = Task()
    phases: list[str] = []
    task.progress.connect(lambda phase, _: phases.append(phase))
    ends: list[tuple[str, object]] = []
    task.finished.connect(lambda r: ends.append(("finished", r)))
    task.cancelled.connect(lambda: ends.append(("cancelled", None)))
    assert job.let_go(task, 100) is False
    with qtbot.waitSignal(task.finished, timeout=10_000):
        task.start(next_job)
        job.release.set()  # the old job now sends its late progress and its cancel
    qtbot.waitUntil(lambda: not workers._ABANDONED, timeout=5000)
    qtbot.wait(50)
    assert ends == [("finished", "new")]
    assert "old late" not in phases


def test_the_worker_is_freed_when_its_thread_ends(qtbot: object) -> None:
    import weakref

    task = Task()
    with qtbot.waitSignal(task.finished, timeout=5000):
        task.start(lambda: counting(3))
        ref = weakref.ref(task._worker)
    qtbot.waitUntil(lambda: (gc.collect(), ref() is None)[1], timeout=5000)


def test_waiting_for_jobs_let_go_before_exit(qtbot: object) -> None:
    job = StuckJob()
    task = Task()
    assert job.let_go(task, 50) is False
    assert workers.wait_for_abandoned(50) is False  # app.main then leaves with os._exit
    job.release.set()
    assert workers.wait_for_abandoned(5000) is True
    assert not workers._ABANDONED
