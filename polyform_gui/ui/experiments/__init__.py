"""The Experiments window and its parts.

``window`` is the window itself; ``fields`` parses and formats the grid editor's fields
and the tables' cells; ``sweep`` is what runs on the worker thread; ``models`` are the
summary and raw-rows tables; ``plots`` the live summary plots.
"""

from .fields import executor_spec, format_ints, format_numbers, parse_numbers, parse_robots
from .window import LAST_FOLDER_KEY, ExperimentsWindow

__all__ = [
    "LAST_FOLDER_KEY",
    "ExperimentsWindow",
    "executor_spec",
    "format_ints",
    "format_numbers",
    "parse_numbers",
    "parse_robots",
]
