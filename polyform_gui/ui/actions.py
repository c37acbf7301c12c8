"""Every action of the main window and every menu, as one declarative table.

`ACTIONS` names each action once: its text (with its mnemonic), the window method it
calls, its shortcut, tooltip, icon and whether it is a toggle. `MENUS` lays them out;
``-`` is a separator, ``@name`` a part the window fills itself (recent files, samples,
the phases, the docks' toggles), and a nested tuple a submenu. `build` makes the QActions
(``window.act_<name>``) and the menus from the two tables.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from PySide6 import QtGui, QtWidgets

Key = QtGui.QKeySequence.StandardKey
Px = QtWidgets.QStyle.StandardPixmap


PHASE_TITLES = {
    "scan": "Scan",
    "localise": "Localise",
    "assign": "Assign",
    "plan": "Plan",
    "execute": "Execute",
}
PHASE_TIPS = {
    "scan": "Scan (step 1): every robot's RP LIDAR sweep (eq. 9), animated beam by beam.",
    "localise": "Localise (step 1): the leader's estimate of every follower (eqs. 10–21), "
    "matrices A and B.",
    "assign": "Assign (step 2): goals and Heap's permutations (eqs. 22–25, 37–38).",
    "plan": "Plan (step 3): visible-tangent paths and their rasters (eqs. 26–36).",
    "execute": "Execute (step 4): the supervised motion, played back.",
}


@dataclass(frozen=True)
class ActionSpec:
    """One action: ``window.act_<name>`` calls ``window.<slot>()`` (``(on)`` for toggles)."""

    name: str
    text: str
    slot: str
    keys: tuple[str | QtGui.QKeySequence.StandardKey, ...] = ()
    tip: str = ""
    toggle: bool = False
    checked: bool = False
    icon: QtWidgets.QStyle.StandardPixmap | None = None


# One action a line: the table reads across (hence the long lines).
# fmt: off
ACTIONS: tuple[ActionSpec, ...] = (
    ActionSpec("new", "&New", "new_document", (Key.New,), "Start again from the built-in scenario.", icon=Px.SP_FileIcon),
    ActionSpec("open", "&Open…", "open_dialog", (Key.Open,), "Open a scenario file.", icon=Px.SP_DialogOpenButton),
    ActionSpec("open_scans", "Open s&cans…", "open_scans_dialog", ("Ctrl+Shift+O",), "Replay real LIDAR logs (ROS bags, RPLIDAR CSV, scan JSON) through the leader's localisation."),
    ActionSpec("save", "&Save", "save", (Key.Save,), "Save the scenario.", icon=Px.SP_DialogSaveButton),
    ActionSpec("save_as", "Save &As…", "save_as", ("Ctrl+Shift+S",), "Save the scenario under a new name."),
    ActionSpec("export_report", "Report &JSON…", "export_report", tip="The run's full report as JSON."),
    ActionSpec("export_followers", "&Followers CSV…", "export_followers", tip="One row per follower."),
    ActionSpec("export_trajectory", "&Trajectory CSV…", "export_trajectory", tip="Every robot's pose at every tick."),
    ActionSpec("export_png", "Arena &PNG…", "export_png", tip="The arena as on screen, as a picture (twice the pixels)."),
    ActionSpec("export_svg", "Arena &SVG…", "export_svg", tip="The arena as on screen, as a vector drawing."),
    ActionSpec("export_pdf", "Arena P&DF…", "export_pdf", tip="The arena as on screen, as a PDF page."),
    ActionSpec("export_animation", "&Animation (MP4, GIF)…", "export_animation", ("Ctrl+Shift+E",), "The execution, or the sweep when Scan is shown, as a video or an animated GIF."),
    ActionSpec("quit", "&Quit", "close", (Key.Quit, "Ctrl+Q"), "Quit Polyform."),
    ActionSpec("add", "&Add follower", "_on_add_mode_toggled", ("A",), "Click the arena to place a follower (or Ctrl-click at any time).", toggle=True),
    ActionSpec("delete", "&Delete selected", "delete_selected", (Key.Delete,), "Delete the selected follower or obstacle."),
    ActionSpec("tool_circle", "Draw &circle obstacle", "_on_circle_tool", ("C",), "Press at the centre of a circle obstacle and drag out its radius.", toggle=True),
    ActionSpec("tool_polygon", "Draw &polygon obstacle", "_on_polygon_tool", ("P",), "Click the vertices of a polygon obstacle; Enter or a double click closes it, Esc gives it up.", toggle=True),
    ActionSpec("tool_segment", "Draw s&egment obstacle", "_on_segment_tool", ("S",), "Press at one end of a wall segment and drag to the other.", toggle=True),
    ActionSpec("tool_points", "Draw formation p&oints", "_on_points_tool", ("F",), "Click one vertex per follower, then Enter: the formation becomes these points.", toggle=True),
    ActionSpec("randomise", "Rando&mise…", "_on_randomise_requested", tip="Scatter the robots at random."),
    ActionSpec("run_all", "Run &all", "run_all", ("F5",), "Simulate scan to execute, then play it back.", icon=Px.SP_MediaPlay),
    ActionSpec("compare", "&Compare methods", "compare_methods", ("F6",), "Run every assignment method on this scenario."),
    ActionSpec("cancel", "Cance&l", "cancel", ("Esc",), "Stop the running simulation.", icon=Px.SP_BrowserStop),
    ActionSpec("experiments", "&Experiments…", "show_experiments", ("Ctrl+E",), "Sweep settings over many seeded trials (the paper's Fig. 10 and more)."),
    ActionSpec("play", "&Play / pause", "toggle_play", ("Space",), "Play or pause the sweep (Scan) or the execution."),
    ActionSpec("step_forward", "Step &forward", "step_forward", ("Right",), "One frame on: a beam of the sweep, a tick of the execution."),
    ActionSpec("step_back", "Step &back", "step_back", ("Left",), "One frame back."),
    ActionSpec("reset_layout", "&Reset layout", "reset_layout", tip="Put every panel back where it started."),
    ActionSpec("zoom", "&Zoom to arena", "zoom_to_arena", ("Ctrl+0",), "Show the whole arena."),
    ActionSpec("fit", "&Fit to robots", "fit_to_robots", ("Ctrl+9",), "Zoom to the robots and the goals."),
    ActionSpec("raster", "Ra&ster points", "_on_raster_toggled", tip="Show each path's DDA raster (eqs. 26–36); robots steer through it when motion.path = raster.", toggle=True),
    ActionSpec("trails", "&Trails", "_on_trails_toggled", tip="Show the robots' trails while executing.", toggle=True, checked=True),
    ActionSpec("shortcuts", "&Keyboard shortcuts", "show_shortcuts", (Key.HelpContents,), "Every shortcut of the window."),
    ActionSpec("about", "&About Polyform", "about", tip="The version and the paper."),
)
# fmt: on

MenuItem = str | tuple[str, tuple[Any, ...]]
MENUS: tuple[tuple[str, tuple[MenuItem, ...]], ...] = (
    (
        "&File",
        (
            "new",
            "open",
            "@recent",
            "@samples",
            "open_scans",
            "save",
            "save_as",
            "-",
            (
                "&Export",
                (
                    "export_report",
                    "export_followers",
                    "export_trajectory",
                    "-",
                    "export_png",
                    "export_svg",
                    "export_pdf",
                    "-",
                    "export_animation",
                ),
            ),
            "-",
            "quit",
        ),
    ),
    (
        "&Edit",
        (
            "@undo",
            "-",
            "add",
            "delete",
            "randomise",
            "-",
            "tool_circle",
            "tool_polygon",
            "tool_segment",
            "-",
            "tool_points",
        ),
    ),
    ("&Run", ("@phases", "-", "run_all", "compare", "cancel", "-", "experiments")),
    ("&Playback", ("play", "step_forward", "step_back")),
    ("&View", ("@docks", "-", "raster", "trails", "zoom", "fit", "-", "reset_layout")),
    ("&Help", ("shortcuts", "about")),
)


def make_action(window: Any, spec: ActionSpec) -> QtGui.QAction:
    """The QAction of ``spec``, its slot looked up on ``window`` when it fires (so a test
    may replace the method)."""
    action = QtGui.QAction(spec.text, window)
    if spec.keys:
        # A standard key may mean nothing on a platform (Quit on Windows) or the same as a
        # key also listed (Ctrl+Q on Linux): each sequence once, the empty ones dropped.
        keys: list[QtGui.QKeySequence] = []
        for k in spec.keys:
            seq = QtGui.QKeySequence(k)
            if not seq.isEmpty() and seq not in keys:
                keys.append(seq)
        action.setShortcuts(keys)
    if spec.tip:
        action.setStatusTip(spec.tip)
        action.setToolTip(spec.tip)
    if spec.icon is not None:
        action.setIcon(window.style().standardIcon(spec.icon))
    if spec.toggle:
        action.setCheckable(True)
        action.setChecked(spec.checked)
        action.toggled.connect(lambda on, s=spec.slot: getattr(window, s)(on))
    else:
        action.triggered.connect(lambda _=False, s=spec.slot: getattr(window, s)())
    return action


def build(window: Any, specials: dict[str, Any]) -> None:
    """Make ``window.act_<name>`` for every action and the menu bar from `MENUS`.

    ``specials[name](menu)`` fills an ``@name`` entry of a menu.
    """
    for spec in ACTIONS:
        setattr(window, f"act_{spec.name}", make_action(window, spec))

    def fill(menu: QtWidgets.QMenu, items: tuple[MenuItem, ...]) -> None:
        for item in items:
            if isinstance(item, tuple):
                fill(menu.addMenu(item[0]), item[1])
            elif item == "-":
                menu.addSeparator()
            elif item.startswith("@"):
                specials[item[1:]](menu)
            else:
                menu.addAction(getattr(window, f"act_{item}"))

    bar = window.menuBar()
    for title, items in MENUS:
        fill(bar.addMenu(title), items)


def shortcut_rows(bar: QtWidgets.QMenuBar) -> list[tuple[str, str]]:
    """(action, keys) of every action with a shortcut in the menus of ``bar``, in menu
    order, then the mouse gestures of the arena."""
    rows: list[tuple[str, str]] = []
    seen: set[int] = set()

    def walk(items: list[QtGui.QAction]) -> None:
        for action in items:
            if action.menu() is not None:
                walk(action.menu().actions())
                continue
            if id(action) in seen:
                continue
            seen.add(id(action))
            keys = ", ".join(
                k.toString(QtGui.QKeySequence.SequenceFormat.NativeText) for k in action.shortcuts()
            )
            if keys:
                rows.append((action.text().replace("&", "").rstrip("…"), keys))

    walk(bar.actions())
    return rows + [
        ("Move a robot", "drag it"),
        ("Turn a robot", "Shift + drag it"),
        ("Add a follower", "Ctrl + click empty space"),
        ("Move an obstacle", "drag it (right click: delete)"),
        ("Close a polygon, apply formation points", "Enter or double click"),
        ("Take the last vertex back", "Backspace"),
        ("Give up the shape being drawn, then the tool", "Esc"),
        ("Pan / zoom", "drag empty space / wheel"),
    ]
