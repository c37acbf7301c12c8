"""The files shipped in ``polyform_gui/resources``, looked up by name.

Resources are plain files inside the package (no ``.qrc``), found through
`importlib.resources`, so they work from a source tree, an installed wheel and a frozen
(PyInstaller) build alike.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

SCENARIO_FOLDER = "scenarios"


def resource_path(name: str) -> Path:
    """The path of resource ``name`` (e.g. ``"icon.svg"``, ``"scenarios/crowded.json"``)."""
    root = resources.files("polyform_gui") / "resources"
    for part in Path(name).parts:
        root = root / part
    return Path(str(root))


def _title(path: Path) -> str:
    try:
        name = json.loads(path.read_text(encoding="utf-8")).get("name", "")
    except (OSError, ValueError, AttributeError):
        name = ""
    return name.strip() if isinstance(name, str) and name.strip() else path.stem


def sample_scenarios() -> list[tuple[str, Path]]:
    """The sample scenarios as ``(title, path)``, sorted by title.

    The title is the scenario's ``name`` (the file name's stem when it has none). For the
    GUI's File → Open Sample menu and for ``polyform run`` examples.
    """
    folder = resource_path(SCENARIO_FOLDER)
    if not folder.is_dir():
        return []
    found = [(_title(p), p) for p in folder.glob("*.json") if p.is_file()]
    return sorted(found, key=lambda item: (item[0].casefold(), item[1].name))
