"""The one error type of the input boundary: a field path, the bad value and the reason.

Every check of a scenario's values (scenario loading, the LIDAR spec, overrides from the
command line) raises `ScenarioError`, so every refusal reads the same way:
``lidar.step_deg: must divide 360 degrees (got 7.0)``, prefixed by the file when there is one.
"""

from __future__ import annotations

from typing import Any


class ScenarioError(ValueError):
    """A scenario that cannot be used; the message names the field path and the value."""

    def __init__(self, path: str, value: Any, reason: str, file: str = "") -> None:
        self.path = path
        self.value = value
        self.reason = reason
        self.file = file
        text = f"{path}: {reason} (got {show(value)})" if path else reason
        super().__init__(f"{file}: {text}" if file else text)

    def __reduce__(self) -> tuple[type[ScenarioError], tuple[str, Any, str, str]]:
        # what pickle rebuilds it from: a worker process's refusal reaches the parent
        # as itself, not as a broken pool (``ValueError``'s own reduce passes the
        # message alone, which ``__init__`` cannot take)
        return (type(self), (self.path, self.value, self.reason, self.file))


def show(value: Any) -> str:
    """A short ``repr`` for messages (long values are cut, so a message stays one line)."""
    text = repr(value)
    text = text.replace("\n", "\\n")
    return text if len(text) <= 60 else text[:57] + "..."
