"""The files shipped as ``polyform_gui.resources``, looked up by name.

Resources are plain files (no ``.qrc``) in the repository's top-level ``resources/``
folder, mapped to the package ``polyform_gui.resources`` at build time, and found through
`importlib.resources`, so they work from an editable install, an installed wheel and a
frozen (PyInstaller) build alike.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

RESOURCE_PACKAGE = "polyform_gui.resources"
SCENARIO_FOLDER = "scenarios"


def resource_path(name: str) -> Path:
    """The path of resource ``name`` (e.g. ``"icon.svg"``, ``"scenarios/crowded.json"``)."""
    root = resources.files(RESOURCE_PACKAGE)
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
    GUI's File → Open Sample menu and for ``polyform samples``.
    """
    folder = resource_path(SCENARIO_FOLDER)
    if not folder.is_dir():
        return []
    found = [(_title(p), p) for p in folder.glob("*.json") if p.is_file()]
    return sorted(found, key=lambda item: (item[0].casefold(), item[1].name))


def copy_samples(folder: str | Path) -> list[Path]:
    """Copy every sample scenario into ``folder`` (created if missing); the new paths.

    An existing file of the same name is replaced (each copy is written to a temporary
    name, then renamed).
    """
    from .core.scenario import atomic_write_text

    target = Path(folder)
    target.mkdir(parents=True, exist_ok=True)
    out = []
    for _, path in sample_scenarios():
        dest = target / path.name
        atomic_write_text(dest, path.read_text(encoding="utf-8"))
        out.append(dest)
    return out


__all__ = ["copy_samples", "resource_path", "sample_scenarios"]
