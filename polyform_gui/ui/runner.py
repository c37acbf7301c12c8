"""The window's background work: one run, or every method compared, on a worker thread.

`Runner` owns the `Task`, remembers which scenario a task started from (a result for a
scenario edited since is dropped, with a message) and which phase to show when it ends.
The window shows progress from ``runner.task`` and reacts to ``finished``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from PySide6.QtCore import QObject, Signal

from polyform_gui.core.formation import FormationError, fitting_goals

from .workers import Task

if TYPE_CHECKING:
    from polyform_gui.core.run import Run
    from polyform_gui.core.scenario import Scenario

    from .document import Document


def run_summary(run: Run) -> str:
    """One line on a finished run for the status bar."""
    m = run.metrics
    verdict = "formation reached" if m.success else f"failed: {m.failure}"
    return (
        f"{run.method}: {verdict} in {m.completion_time:.2f} s, "
        f"total path {m.total_path_length:.0f} cm, {m.waits} waits, "
        f"{m.collisions} collisions."
    )


class Runner(QObject):
    """Simulate (``run``) or compare methods (``compare``) for a `Document`.

    ``finished(kind, result, phase, play)``: ``kind`` is "run" (result: a Run) or
    "compare" (result: {method: Run}), for the scenario still in the document; then show
    ``phase`` (and play it when ``play``). ``error(title, text)`` asks the window to tell
    the user; ``message(text)`` is for the status bar.
    """

    finished = Signal(str, object, str, bool)
    failed = Signal(str)
    error = Signal(str, str)
    message = Signal(str)

    def __init__(self, document: Document, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.document = document
        self.task = Task(self)
        self._kind = ""
        self._scenario: Scenario | None = None
        self._phase: str | None = None
        self._play = False
        self.task.finished.connect(self._on_finished)
        self.task.failed.connect(self._on_failed)
        self.task.cancelled.connect(self._on_cancelled)

    @property
    def running(self) -> bool:
        """Whether a run or a comparison is under way."""
        return self.task.running

    def run(self, phase: str = "execute", *, play: bool = False) -> bool:
        """Simulate the document's scenario; then show ``phase``. False if it did not start."""
        from polyform_gui.core.simulation import simulate_steps

        scenario = self.document.scenario
        return self._start("run", scenario, lambda: simulate_steps(scenario), phase, play)

    def compare(self, *, play: bool = False) -> bool:
        """Run every assignment method on the scenario, to be shown side by side."""
        from polyform_gui.core.simulation import compare_methods

        scenario = self.document.scenario
        return self._start("compare", scenario, lambda: compare_methods(scenario), "execute", play)

    def replay(self, factory: Callable[[], Any], phase: str = "localise") -> bool:
        """Read and replay real scans (File > Open scans): ``factory`` makes the generator;
        its result goes to ``finished`` as kind "replay", for whatever document is open
        then. False if it did not start."""
        if self.task.running:
            self.message.emit("A simulation is already running (Esc cancels it).")
            return False
        self._kind, self._scenario, self._phase, self._play = "replay", None, phase, False
        self.task.start(factory)
        return True

    def show_when_done(self, phase: str, *, play: bool = False) -> bool:
        """Show ``phase`` once there is a run: after the running task, or after a new run."""
        if self.task.running:
            self._phase, self._play = phase, play
            return True
        return self.run(phase, play=play)

    def cancel(self) -> None:
        """Ask the running task to stop (it ends at its next progress step)."""
        if self.task.running:
            self.task.cancel()

    def wait(self) -> None:
        """Cancel and wait for the running task (before the document changes under it)."""
        if self.task.running:
            self.task.wait()

    def _start(
        self,
        kind: str,
        scenario: Scenario,
        factory: Callable[[], Any],
        phase: str,
        play: bool,
    ) -> bool:
        if self.task.running:
            self.message.emit("A simulation is already running (Esc cancels it).")
            return False
        try:
            fitting_goals(scenario)
        except FormationError as exc:
            self.error.emit("Cannot run", str(exc))
            return False
        self._kind, self._scenario, self._phase, self._play = kind, scenario, phase, play
        self.task.start(factory)
        return True

    def _on_finished(self, result: object) -> None:
        scenario, self._scenario = self._scenario, None
        phase, self._phase = self._phase or "execute", None
        if self._kind != "replay" and scenario != self.document.scenario:
            self.message.emit("The scenario changed during the run; its result was dropped.")
            return
        self.finished.emit(self._kind, result, phase, self._play)

    def _on_failed(self, message: str) -> None:
        self._phase, self._scenario = None, None
        title = "Cannot open scans" if self._kind == "replay" else "Simulation failed"
        self.error.emit(title, message)
        self.message.emit(f"{title}: {message}")
        self.failed.emit(message)

    def _on_cancelled(self) -> None:
        self._phase, self._scenario = None, None
        if self._kind == "replay":
            self.message.emit("Opening the scans cancelled; the document is unchanged.")
        else:
            self.message.emit("Simulation cancelled.")
