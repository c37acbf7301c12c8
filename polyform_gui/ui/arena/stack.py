"""The arena view with all its layers, shown for one scenario, run and moment.

The main window and the headless `polyform render` / `polyform animate` build the same
`ArenaStack`, so what is exported is what the screen shows. Each layer says in which
phases it shows (``PHASES``); `ArenaStack.show` applies a phase, a time, a sweep and a
Heap candidate to all of them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

from polyform_gui.core.formation import FormationError, fitting_goals

from ..view_state import PHASES
from .beams import BeamsLayer
from .belief import BeliefLayer
from .estimates import EstimatesLayer
from .goals import GoalsLayer
from .obstacles import ObstaclesLayer
from .palette import robot_colour
from .paths import PathsLayer
from .robots import RobotsLayer
from .selection import SelectionLayer
from .trails import TrailsLayer
from .view import ArenaView

if TYPE_CHECKING:
    from polyform_gui.core.run import Run
    from polyform_gui.core.scenario import Scenario


EDITING = "edit"  # shown while there is no run
PIXMAP_CACHE_KB = 256 * 1024
# The phases in which a layer changes frame by frame (the sweep plays in Scan, the motion
# in Execute; robots and obstacles are dragged while editing); in any other it is still.
ANIMATED = {
    "robots": (*PHASES, EDITING),
    "obstacles": (EDITING,),
    "sweep": ("scan",),
    "trails": ("execute",),
    "belief": ("execute",),
    "selection": ("scan", "execute"),
}


@dataclass
class LayerEntry:
    """One line of the layer list: what it draws, in which phases, and the user's choice.

    ``parts`` lists the graphics items (called each time: labels come and go); ``pen`` is
    the legend's sample line; ``set_colour`` is None for layers in the robots' colours.
    A new kind of thing to show (an estimate's covariance, a follower's state) is one more
    layer class and one more entry here.
    """

    name: str
    title: str
    phases: tuple[str, ...]
    parts: Callable[[], list[Any]]
    pen: QtGui.QPen
    robot_colours: bool = False
    set_colour: Callable[[str], None] | None = None
    on: bool = True
    opacity: float = 1.0

    def colour(self) -> str:
        """The legend's colour as ``#rrggbb``."""
        return self.pen.color().name()


def _pen(colour: Any, style: QtCore.Qt.PenStyle, width: float = 2.0) -> QtGui.QPen:
    pen = QtGui.QPen(QtGui.QColor(colour), width)
    pen.setStyle(style)
    return pen


class ArenaStack:
    """An `ArenaView` and one instance of every arena layer."""

    def __init__(self, view: ArenaView | None = None) -> None:
        # Still layers are cached as pixmaps of the view's size (see `_apply_layers`);
        # Qt's default 10 MB of pixmap cache holds four of them at 800 x 800 and then
        # repaints every layer every frame.
        if QtGui.QPixmapCache.cacheLimit() < PIXMAP_CACHE_KB:
            QtGui.QPixmapCache.setCacheLimit(PIXMAP_CACHE_KB)
        self.view = view if view is not None else ArenaView()
        plot = self.view.plot_item
        for axis in plot.axes.values():  # axes and grid change only with the zoom
            axis["item"].setCacheMode(QtWidgets.QGraphicsItem.CacheMode.DeviceCoordinateCache)
        self.goals = GoalsLayer(plot)
        self.obstacles = ObstaclesLayer(plot)
        self.beams = BeamsLayer(plot)
        self.estimates = EstimatesLayer(plot)
        self.paths = PathsLayer(plot)
        self.trails = TrailsLayer(plot)
        self.robots = RobotsLayer(plot)
        self.belief = BeliefLayer(plot)
        self.selection = SelectionLayer(plot)
        self.scenario: Scenario | None = None
        self.run: Run | None = None
        self.phase: str | None = None
        self.entries = self._entries()

    def _entries(self) -> dict[str, LayerEntry]:
        ps = QtCore.Qt.PenStyle
        paths, goals = self.paths, self.goals

        def goal_colour(c: str) -> None:
            goals.colour = c

        def candidate_colour(c: str) -> None:
            pen = paths.candidate.opts["pen"]
            paths.candidate.setPen(_pen(c, pen.style(), pen.widthF()))

        rows = (
            LayerEntry(
                "robots",
                "Robots",
                (*PHASES, EDITING),
                self.robots.items,
                _pen(robot_colour(1), ps.SolidLine, 6),
                robot_colours=True,
            ),
            LayerEntry(
                "goals",
                "Formation (goals)",
                (*PHASES, EDITING),
                goals.items,
                _pen(goals.colour, ps.DotLine),
                set_colour=goal_colour,
            ),
            LayerEntry(
                "obstacles",
                "Obstacles",
                (*PHASES, EDITING),
                self.obstacles.items,
                _pen(self.obstacles.colour, ps.SolidLine),
                set_colour=self.obstacles.set_colour,
            ),
            LayerEntry(
                "sweep",
                "LIDAR sweep and returns",
                ("scan",),
                lambda: list(self.beams.items()),
                _pen(robot_colour(1), ps.SolidLine, 1),
                robot_colours=True,
            ),
            LayerEntry(
                "estimates",
                "Leader's estimates",
                ("localise",),
                self.estimates.items,
                _pen("#282832", ps.DashLine),
            ),
            LayerEntry(
                "candidates",
                "Heap candidate lines",
                ("assign",),
                lambda: [paths.candidate, paths.chosen],
                _pen(paths.candidate.opts["pen"].color(), ps.DashDotLine),
                set_colour=candidate_colour,
            ),
            LayerEntry(
                "paths",
                "Planned paths",
                ("plan", "execute"),
                lambda: [paths.paths, paths.circles, paths.tangents, paths.raster],
                _pen(robot_colour(1), ps.DashLine),
                robot_colours=True,
            ),
            LayerEntry(
                "belief",
                "Leader's belief (estimate, 1-σ ×20, state)",
                ("execute",),
                lambda: list(self.belief.items()),
                _pen("#282832", ps.DashLine),
            ),
            LayerEntry(
                "trails",
                "Trails, waits, collisions",
                ("execute",),
                lambda: list(self.trails.items()),
                _pen(robot_colour(1), ps.SolidLine, 2.5),
                robot_colours=True,
            ),
            LayerEntry(
                "selection",
                "Selected robot (its returns, its error ×k)",
                PHASES,
                lambda: list(self.selection.items()),
                _pen("#111111", ps.SolidLine, 2.5),
            ),
        )
        return {e.name: e for e in rows}

    @property
    def trails_on(self) -> bool:
        """Whether the trails layer is switched on in the layer list."""
        return self.entries["trails"].on

    @trails_on.setter
    def trails_on(self, on: bool) -> None:
        self.entries["trails"].on = bool(on)

    def set_layer(
        self,
        name: str,
        *,
        on: bool | None = None,
        opacity: float | None = None,
        colour: str | None = None,
    ) -> None:
        """The user's choice for layer ``name``: shown, opacity (0-1), colour."""
        entry = self.entries[name]
        if on is not None:
            entry.on = bool(on)
        if opacity is not None:
            entry.opacity = min(max(float(opacity), 0.0), 1.0)
        if colour is not None and entry.set_colour is not None:
            entry.set_colour(colour)
            entry.pen.setColor(QtGui.QColor(colour))
        self.show(self.phase, time=self.trails.time(), sweep=self.beams.state())

    def layer_shown(self, name: str) -> bool:
        """Whether layer ``name`` is drawn now (its phase and the user's choice)."""
        entry = self.entries[name]
        return entry.on and (self.phase or EDITING) in entry.phases

    def _apply_layers(self) -> None:
        phase = self.phase or EDITING
        cache = QtWidgets.QGraphicsItem.CacheMode
        for entry in self.entries.values():
            shown = entry.on and phase in entry.phases
            # A layer that stays still while this phase plays is painted once into a
            # pixmap and blitted each frame (with 50 robots, the dashed paths took half
            # the frame and a finished sweep's 18,000 rays and returns more than that).
            still = phase not in ANIMATED.get(entry.name, ())
            mode = cache.DeviceCoordinateCache if still else cache.NoCache
            for item in entry.parts():
                # A text item's words are a child item, cached on their own.
                for part in (item, getattr(item, "textItem", None)):
                    if part is not None and part.cacheMode() != mode:
                        part.setCacheMode(mode)
            if entry.name == "robots":
                self.robots.setVisible(shown)
            elif entry.name == "goals":
                self.goals.set_visible(shown)
            for item in entry.parts():
                if entry.name not in ("robots", "goals"):
                    item.setVisible(shown)
                item.setOpacity(entry.opacity)

    def set_scenario(self, scenario: Scenario) -> None:
        """The arena's walls and robot size; without a run, the robots where they stand."""
        self.scenario = scenario
        self.view.set_arena(scenario.arena.width, scenario.arena.height)
        self.obstacles.set_obstacles(scenario.obstacles)
        self.robots.set_radius(scenario.robot.radius)
        if self.run is None:
            self.robots.set_poses(scenario.poses())
            self._show_preview_goals()
            self._apply_layers()

    def set_run(self, run: Run | None, *, raster: bool = False) -> None:
        """Give every layer ``run`` (None: back to editing the scenario)."""
        self.run = run
        for layer in (
            self.beams,
            self.estimates,
            self.paths,
            self.trails,
            self.belief,
            self.selection,
        ):
            layer.set_run(run)
        self.paths.set_raster(raster)
        if run is not None:
            self.obstacles.set_obstacles(run.scenario.obstacles)
        elif self.scenario is not None:
            self.obstacles.set_obstacles(self.scenario.obstacles)
        if run is None:
            self.phase = None

    def _show_preview_goals(self) -> None:
        scenario = self.scenario
        if scenario is None:
            return
        try:
            goals = fitting_goals(scenario)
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
        if run is None:
            if self.scenario is not None:
                self.robots.set_poses(self.scenario.poses())
            self._show_preview_goals()
            self._apply_layers()
            return
        self.goals.set_goals(
            run.goals, run.scenario.robot.radius, preview=phase in ("scan", "localise")
        )
        # robots' names face the formation's centre, the goals' numbers face away
        goals = np.asarray(run.goals, dtype=float).reshape(-1, 2)
        self.robots.labels.set_outward(goals.mean(axis=0) if len(goals) > 2 else None, inward=True)
        if phase == "assign":
            chosen = tuple(int(g) for g in run.assignment.goal_of)
            self.paths.set_candidate_lines(tuple(candidate) if candidate else chosen)
        else:
            self.paths.set_candidate_lines(None)
        if phase == "scan":
            robot, beams = sweep if sweep is not None else (None, self.beams.n_beams)
            self.beams.show_sweep(robot, beams)
            sweep = (robot, beams)
        self.selection.show(phase, time, sweep)
        if phase == "execute":
            self.trails.set_time(time)
            self.belief.set_time(time)
            self.robots.set_poses(run.pose_at(time))
        else:
            self.robots.set_poses(np.asarray(run.trajectory[0]))
        self._apply_layers()

    def set_time(self, time: float) -> None:
        """Move the execution to ``time`` (trails always; robots when executing)."""
        if self.run is None:
            return
        self.trails.set_time(time)
        self.belief.set_time(time)
        if self.phase == "execute":
            self.robots.set_poses(self.run.pose_at(time))
            self.selection.show(self.phase, time)

    def set_hover(self, x: float | None, y: float | None) -> None:
        """The mouse at arena point (x, y) (None: off the arena): the robot and the goal
        under it show their labels, whatever those would cover."""
        if x is None or y is None:
            self.robots.set_hovered(None)
            self.goals.set_hovered(None)
            return
        robot = self.robots.robot_at(x, y, slack_px=3.0) if self.robots.isVisible() else None
        self.robots.set_hovered(robot)
        goal = None
        if robot is None and self.goals.isVisible():
            goal = self.goals.goal_at(x, y)
        self.goals.set_hovered(goal)

    def show_sweep(self, robot: int | None, beams: int) -> None:
        """Reveal the first ``beams`` beams of ``robot``'s sweep (None: every robot's)."""
        self.beams.show_sweep(robot, beams)
        self.selection.show(self.phase, self.trails.time(), (robot, beams))

    def set_selection(self, robot: object) -> None:
        """Highlight robot ``robot`` (None: no robot)."""
        index = robot if isinstance(robot, int) else None
        self.selection.set_selection(index)
        self.estimates.set_priority(index)
