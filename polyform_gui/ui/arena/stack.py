"""The arena view with all its layers, shown for one scenario, run and moment.

The main window and the headless `polyform render` / `polyform animate` build the same
`ArenaStack`, so what is exported is what the screen shows. Each layer says in which
phases it shows (``PHASES``); `ArenaStack.show` applies a phase, a time, a sweep and a
Heap candidate to all of them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from polyform_gui.core.formation import FormationError, formation_goals

from .beams import BeamsLayer
from .estimates import EstimatesLayer
from .goals import GoalsLayer
from .paths import PathsLayer
from .robots import RobotsLayer
from .trails import TrailsLayer
from .view import ArenaView

if TYPE_CHECKING:
    from polyform_gui.core.run import Run
    from polyform_gui.core.scenario import Scenario

PHASES = ("scan", "localise", "assign", "plan", "execute")


class ArenaStack:
    """An `ArenaView` and one instance of every arena layer."""

    def __init__(self, view: ArenaView | None = None) -> None:
        self.view = view if view is not None else ArenaView()
        plot = self.view.plot_item
        self.goals = GoalsLayer(plot)
        self.beams = BeamsLayer(plot)
        self.estimates = EstimatesLayer(plot)
        self.paths = PathsLayer(plot)
        self.trails = TrailsLayer(plot)
        self.robots = RobotsLayer(plot)
        self.scenario: Scenario | None = None
        self.run: Run | None = None
        self.phase: str | None = None
        self.trails_on = True

    def set_scenario(self, scenario: Scenario) -> None:
        """The arena's walls and robot size; without a run, the robots where they stand."""
        self.scenario = scenario
        self.view.set_arena(scenario.arena.width, scenario.arena.height)
        self.robots.set_radius(scenario.robot.radius)
        if self.run is None:
            self.robots.set_poses(scenario.poses())
            self._show_preview_goals()

    def set_run(self, run: Run | None, *, raster: bool = False) -> None:
        """Give every layer ``run`` (None: back to editing the scenario)."""
        self.run = run
        for layer in (self.beams, self.estimates, self.paths, self.trails):
            layer.set_run(run)
        self.paths.set_raster(raster)
        if run is None:
            self.phase = None

    def _show_preview_goals(self) -> None:
        scenario = self.scenario
        if scenario is None:
            return
        try:
            goals = formation_goals(scenario)
        except FormationError:
            goals = None
        self.goals.set_goals(goals, scenario.robot.radius, preview=True)

    def show(
        self,
        phase: str | None,
        *,
        time: float = 0.0,
        sweep: tuple[int | None, int] | None = None,
        candidate: Sequence[int] | None = None,
    ) -> None:
        """Show ``phase`` of the run at execution ``time``, the ``sweep`` (robot or None,
        beams revealed) and the Heap ``candidate`` (None: the chosen assignment)."""
        if phase is not None and phase not in PHASES:
            raise ValueError(f"unknown phase {phase!r}; one of {', '.join(PHASES)}")
        run = self.run
        phase = phase if run is not None else None
        self.phase = phase
        self.beams.setVisible(phase == "scan")
        self.estimates.setVisible(phase == "localise")
        self.paths.setVisible(phase in ("assign", "plan", "execute"))
        for item in (self.paths.paths, self.paths.circles, self.paths.tangents, self.paths.raster):
            item.setVisible(phase in ("plan", "execute"))
        self.trails.setVisible(phase == "execute" and self.trails_on)
        if run is None:
            if self.scenario is not None:
                self.robots.set_poses(self.scenario.poses())
            self._show_preview_goals()
            return
        self.goals.set_goals(
            run.goals, run.scenario.robot.radius, preview=phase in ("scan", "localise")
        )
        if phase == "assign":
            chosen = tuple(int(g) for g in run.assignment.goal_of)
            self.paths.set_candidate_lines(tuple(candidate) if candidate else chosen)
        else:
            self.paths.set_candidate_lines(None)
        if phase == "scan":
            robot, beams = sweep if sweep is not None else (None, self.beams.n_beams)
            self.beams.show_sweep(robot, beams)
        if phase == "execute":
            self.trails.set_time(time)
            self.robots.set_poses(run.pose_at(time))
        else:
            self.robots.set_poses(np.asarray(run.trajectory[0]))

    def set_time(self, time: float) -> None:
        """Move the execution to ``time`` (trails always; robots when executing)."""
        if self.run is None:
            return
        self.trails.set_time(time)
        if self.phase == "execute":
            self.robots.set_poses(self.run.pose_at(time))
