"""What the window shows of the current run: one model, with a signal per part.

Panels write here (the playback writes the time, the permutation explorer the candidate,
the arena editor the selection) and the views listen; nothing asks another widget for its
state. Setters emit only on a real change, so a view that writes back what it was told
makes no loop. A new run puts everything back to the start (`reset`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from PySide6.QtCore import QObject, Signal

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

PHASES = ("scan", "localise", "assign", "plan", "execute")


class ViewState(QObject):
    """Phase, execution time, sweep, Heap candidate, selected robot and method comparison."""

    phaseChanged = Signal(object)  # str | None: None while editing (no run)
    timeChanged = Signal(float)  # seconds of execution
    sweepChanged = Signal(object, int)  # (robot or None for all, beams revealed)
    candidateChanged = Signal(object)  # tuple perm (perm[i] = goal of follower i+1) or None
    selectionChanged = Signal(object)  # robot index or None
    comparisonChanged = Signal(object)  # {method: Run} or None

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._phase: str | None = None
        self._time = 0.0
        self._sweep: tuple[int | None, int] = (None, 0)
        self._candidate: tuple[int, ...] | None = None
        self._selection: int | None = None
        self._comparison: dict[str, Run] | None = None

    # -- reading --------------------------------------------------------------------------

    @property
    def phase(self) -> str | None:
        """The phase shown (one of `PHASES`), or None while editing (no run)."""
        return self._phase

    @property
    def time(self) -> float:
        """The execution time shown, in seconds from the start of the motion."""
        return self._time

    @property
    def sweep(self) -> tuple[int | None, int]:
        """``(robot, beams)``: whose sweep is revealed (None: every robot's) and how many beams."""
        return self._sweep

    @property
    def candidate(self) -> tuple[int, ...] | None:
        """The Heap candidate shown: ``perm[i]`` is the goal of follower i + 1; None for the
        run's assignment."""
        return self._candidate

    @property
    def selection(self) -> int | None:
        """The selected robot (0 = leader), or None."""
        return self._selection

    @property
    def comparison(self) -> dict[str, Run] | None:
        """The runs of Compare methods by method name, or None."""
        return self._comparison

    # -- writing --------------------------------------------------------------------------

    def set_phase(self, phase: str | None) -> None:
        """Show ``phase`` (one of `PHASES`, or None); `ValueError` for any other value."""
        if phase is not None and phase not in PHASES:
            raise ValueError(f"unknown phase {phase!r}; one of {', '.join(PHASES)}")
        if phase != self._phase:
            self._phase = phase
            self.phaseChanged.emit(phase)

    def set_time(self, t: float) -> None:
        """Show the execution at ``t`` seconds."""
        t = float(t)
        if t != self._time:
            self._time = t
            self.timeChanged.emit(t)

    def set_sweep(self, robot: int | None, beams: int) -> None:
        """Reveal the first ``beams`` beams of ``robot``'s sweep (None: of every robot's)."""
        sweep = (robot if isinstance(robot, int) else None, int(beams))
        if sweep != self._sweep:
            self._sweep = sweep
            self.sweepChanged.emit(*sweep)

    def set_candidate(self, perm: Any) -> None:
        """Show Heap candidate ``perm`` (a sequence of goal indices), or None for none."""
        cand = None if perm is None else tuple(int(g) for g in perm)
        if cand != self._candidate:
            self._candidate = cand
            self.candidateChanged.emit(cand)

    def set_selection(self, index: int | None) -> None:
        """Select robot ``index`` (0 = leader), or None for none."""
        if index != self._selection:
            self._selection = index
            self.selectionChanged.emit(index)

    def set_comparison(self, runs: dict[str, Run] | None) -> None:
        """Show the methods' runs ``runs`` ({method: Run}), or None for none."""
        if runs is not self._comparison:
            self._comparison = runs
            self.comparisonChanged.emit(runs)

    def reset(self, run: Run | None) -> None:
        """Back to the start of ``run``: time 0, the whole sweep, no candidate; editing
        (no phase) without a run. The selection stays (it is the scenario's, not the run's)."""
        if run is None:
            self.set_phase(None)
        self.set_candidate(None)
        self.set_time(0.0 if run is None or not len(run.times) else float(run.times[0]))
        beams = max((len(s.ranges) for s in run.scans), default=0) if run is not None else 0
        self.set_sweep(None, beams)
