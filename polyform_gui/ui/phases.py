"""The window's phase and playback commands, all through the view state.

A mixin of `MainWindow`: Run → Scan … Execute, the Playback menu (Space, the arrows),
View → Fit to robots and the layer toggles. Each writes to the `ViewState` (or to the
playback panel, which writes to it); the arena, the timeline and the panels follow.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from PySide6 import QtCore

from .view_state import PHASES


class PhaseCommands:
    """Phases, time, sweep and candidate commands of the main window (see `MainWindow`)."""

    document: Any
    view: Any
    runner: Any
    stack: Any
    arena: Any
    playback_panel: Any
    playback_dock: Any
    permutations_dock: Any
    matrices_dock: Any
    layers_panel: Any
    phase_actions: Any
    act_trails: Any
    beams_layer: Any
    paths_layer: Any
    robots_layer: Any
    goals_layer: Any

    # ================================================================== phases

    @property
    def phase(self) -> str | None:
        """The phase on show, or None while editing (no run)."""
        return self.view.phase

    def show_phase(self, phase: str, *, play: bool = False) -> None:
        """Show ``phase``'s layers of the current run, simulating first if there is none.

        ``play`` starts the phase's animation (the sweep for Scan, the motion for Execute).
        """
        if phase not in PHASES:
            raise ValueError(f"unknown phase {phase!r}; one of {', '.join(PHASES)}")
        if self.document.run is None:
            self._check_phase(None)
            self.runner.show_when_done(phase, play=play)
            return
        if self.view.phase == "scan" and phase != "scan" and self.playback_panel.is_playing():
            # A sweep still playing would pull the view back to Scan at its next beam.
            self.playback_panel.pause()
        if phase in ("scan", "execute"):
            blocker = QtCore.QSignalBlocker(self.playback_panel)
            self.playback_panel.set_mode("sweep" if phase == "scan" else "execute")
            del blocker
            self.playback_dock.show()
        self.view.set_phase(phase)
        if play and phase in ("scan", "execute"):
            self.playback_panel.play()

    def _check_phase(self, phase: str | None) -> None:
        for name, action in self.phase_actions.items():
            blocker = QtCore.QSignalBlocker(action)
            action.setChecked(name == phase)
            del blocker

    def _on_phase_changed(self, phase: object) -> None:
        self._check_phase(phase if isinstance(phase, str) else None)
        if phase in ("scan", "execute") and self.document.run is not None:
            mode = "sweep" if phase == "scan" else "execute"
            if self.playback_panel.mode() != mode:
                blocker = QtCore.QSignalBlocker(self.playback_panel)
                self.playback_panel.set_mode(mode)
                del blocker
        self._apply_phase()
        self.layers_panel.refresh()
        if phase == "assign":
            self.permutations_dock.show()
            self.permutations_dock.raise_()
        if phase == "localise":
            self.matrices_dock.show()
            self.matrices_dock.raise_()

    def _apply_phase(self) -> None:
        """Every layer as the view state says (a phase, a candidate, the trails toggle)."""
        view = self.view
        self.stack.trails_on = self.act_trails.isChecked()
        self.stack.show(view.phase, time=view.time, sweep=view.sweep, candidate=view.candidate)

    def show_time(self, t: float) -> None:
        """Show the run at time ``t`` (the Execute phase's playback position)."""
        self.playback_panel.seek(t)

    def show_sweep(self, robot: int | None, beams: int) -> None:
        """Reveal the first ``beams`` beams of ``robot``'s sweep (None = every robot)."""
        self.playback_panel.set_sweep(robot, beams)

    def _on_view_time(self, t: float) -> None:
        if self.playback_panel.time() != t:  # the timeline moved it: the playback follows
            self.playback_panel.seek(t)

    def _on_sweep_changed(self, robot: object, beams: int) -> None:
        if self.document.run is None:
            return
        if self.playback_panel.sweep_state() != (robot, beams):
            self.playback_panel.set_sweep(robot if isinstance(robot, int) else None, beams)
        if self.view.phase != "scan":
            self.view.set_phase("scan")
        self.stack.show_sweep(robot if isinstance(robot, int) else None, int(beams))

    def _on_playback_mode_changed(self, mode: str) -> None:
        if self.document.run is not None:
            self.show_phase("scan" if mode == "sweep" else "execute")

    def _on_candidate_changed(self, perm: object) -> None:
        if self.view.phase == "assign":
            self._apply_phase()

    def toggle_play(self) -> None:
        """Space: play or pause the phase's animation (the sweep, or the execution)."""
        if self.document.run is None:
            return
        if self.view.phase not in ("scan", "execute"):
            self.show_phase("execute")
        if self.playback_panel.is_playing():
            self.playback_panel.pause()
        else:
            self.playback_panel.play()

    def step_forward(self) -> None:
        """Right arrow: one beam (Scan) or one tick (otherwise) on."""
        self._step(1)

    def step_back(self) -> None:
        """Left arrow: one beam or one tick back."""
        self._step(-1)

    def _step(self, k: int) -> None:
        if self.document.run is None:
            return
        if self.view.phase not in ("scan", "execute"):
            self.show_phase("execute")
        self.playback_panel.step(k)

    def zoom_to_arena(self) -> None:
        """Show the whole arena with a small margin."""
        self.arena.reset_zoom()

    def fit_to_robots(self) -> None:
        """Zoom to the robots, the goals and the obstacles (a crowded scene fills a fifth
        of the arena)."""
        from polyform_gui.core.obstacles import bounds

        poses = self.robots_layer.poses
        points = [poses[:, :2]] if len(poses) else []
        if len(self.goals_layer.goals):
            points.append(self.goals_layer.goals)
        for o in self.document.scenario.obstacles:
            x0, y0, x1, y1 = bounds(o)
            points.append(np.array([[x0, y0], [x1, y1]], dtype=float))
        if points:
            self.arena.fit(np.concatenate(points), margin=3.0 * self.robots_layer.radius)

    def _on_raster_toggled(self, on: bool) -> None:
        self.paths_layer.set_raster(on)

    def _on_trails_toggled(self, on: bool) -> None:
        self._apply_phase()
        self.layers_panel.refresh()

    def _on_layer_changed(self, name: str) -> None:
        if name == "trails":
            blocker = QtCore.QSignalBlocker(self.act_trails)
            self.act_trails.setChecked(self.stack.trails_on)
            del blocker
