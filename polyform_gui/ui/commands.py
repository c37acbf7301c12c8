"""The ``render`` and ``animate`` subcommands of `polyform`, without importing Qt.

cli.py adds them to its parser; the implementation is ui/export.py's (the code File ->
Export runs), imported only when one of them runs, so `polyform run` never loads Qt.
"""

from __future__ import annotations

import importlib
from typing import Any

PHASES = ("scan", "localise", "assign", "plan", "execute")  # as ui/view_state.py


def _export() -> Any:
    # Imported by name: the Qt side is outside the type-checked part (core, cli, api).
    return importlib.import_module(".export", __package__)


def _render(args: Any) -> int:
    return int(_export().cli_render(args))


def _animate(args: Any) -> int:
    return int(_export().cli_animate(args))


def add_commands(sub: Any) -> None:
    """Add ``render`` and ``animate`` to an argparse subparsers object."""
    render = sub.add_parser("render", help="draw the arena of a run at one moment, headless")
    render.add_argument("scenario", nargs="?", help="scenario JSON (default: built-in)")
    render.add_argument("--phase", choices=PHASES, default="execute")
    render.add_argument(
        "--time",
        type=float,
        help="execute: seconds (default: the end); scan: share of the sweep 0-1; "
        "assign: Heap candidate index",
    )
    render.add_argument("--out", required=True, help="PNG, SVG or PDF to write")
    render.add_argument("--size", default="900x900", help="arena view in pixels, WxH")
    render.set_defaults(func=_render)
    anim = sub.add_parser("animate", help="write a run's execution or sweep as MP4 or GIF")
    anim.add_argument("scenario", nargs="?", help="scenario JSON (default: built-in)")
    anim.add_argument("--out", required=True, help="MP4 or GIF to write")
    anim.add_argument("--fps", type=float, default=25.0, help="frames per second")
    anim.add_argument("--phase", choices=("execute", "scan"), default="execute")
    anim.add_argument("--size", default="800x800", help="frame size WxH (made even)")
    anim.add_argument("--quiet", action="store_true", help="no progress bar")
    anim.set_defaults(func=_animate)
