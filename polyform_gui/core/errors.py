"""The errors Polyform raises on bad input: one base class, one subclass per kind.

`PolyformError` is the base of every refusal of the package's own (catch it to catch them
all); each kind is also a `ValueError`, so code that catches ``ValueError`` keeps working:

- `ScenarioError`: a scenario, or a field of one, that cannot be used (a file, an
  override, an unknown method or solver); its message names the field path and the value:
  ``lidar.step_deg: must divide 360 degrees (got 7.0)``, prefixed by the file when there
  is one;
- `ExperimentError`: a sweep that cannot run (its grid, trials or seed), raised before any
  work starts;
- `PluginError`: a plugin method that failed, or answered something that is not an
  assignment;
- `ResultsError`: an experiment CSV or its provenance file that cannot be read; one line
  naming the file and the line;
- `FormationError`: a formation that cannot be used (vertices too close, outside the
  arena, on the leader or on an obstacle), naming the field or the vertex and the value.
"""

from __future__ import annotations

from typing import Any


class PolyformError(Exception):
    """The base class of every error Polyform raises on bad input."""


class ScenarioError(PolyformError, ValueError):
    """A scenario that cannot be used; the message names the field path and the value."""

    def __init__(self, path: str, value: Any, reason: str, file: str = "") -> None:
        self.path = path
        self.value = value
        self.reason = reason
        self.file = file
        text = f"{path}: {reason} (got {show(value)})" if path else reason
        super().__init__(f"{file}: {text}" if file else text)

    def __reduce__(self) -> tuple[type[ScenarioError], tuple[str, Any, str, str]]:
        """What pickle rebuilds the error from (class and the four fields), so that a worker
        process's refusal reaches the parent as itself, not as a broken pool (``ValueError``'s
        own reduce passes the message alone, which ``__init__`` cannot take)."""
        return (type(self), (self.path, self.value, self.reason, self.file))


class ExperimentError(PolyformError, ValueError):
    """A grid that cannot run; raised before any work starts, naming the value."""


class PluginError(PolyformError, ValueError):
    """A plugin method failed or answered something that is not an assignment."""


class ResultsError(PolyformError, ValueError):
    """A results file that cannot be used; one line naming the file and the line."""


class FormationError(PolyformError, ValueError):
    """A formation that cannot be used: vertices too close, outside the arena, on the
    leader or on an obstacle. The message names the field or the vertex and the value."""


def show(value: Any) -> str:
    """A short ``repr`` for messages (long values are cut, so a message stays one line)."""
    text = repr(value)
    text = text.replace("\n", "\\n")
    return text if len(text) <= 60 else text[:57] + "..."
