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

    All or nothing: every destination is checked first (an existing file of the same
    name is replaced; a folder or anything else of that name is refused), every copy is
    written to a temporary name, and only then are they renamed into place
    (`outputs.write_all`). A failure (a full disk) leaves no copy, no temporary file and
    no folder this call made; the error is one `OutputError` line naming the path.
    """
    import os

    from .core import outputs

    text = os.fspath(folder)
    if not text.strip():
        raise outputs.OutputError("--copy: the folder path is empty")
    target = Path(text)
    made: list[Path] = []  # folders this call creates, removed again on failure
    try:
        missing = []
        probe = target
        while not probe.exists() and not probe.is_symlink() and probe != probe.parent:
            missing.append(probe)
            probe = probe.parent
        if probe.exists() and not probe.is_dir():
            raise outputs.OutputError(f"cannot copy the samples to {text}: {probe} is not a folder")
        for d in reversed(missing):
            d.mkdir()
            made.append(d)
        samples = sample_scenarios()
        targets = outputs.check_all([("--copy", target / path.name) for _, path in samples])
        for t in targets:
            if t.in_place:  # a device or a FIFO is not replaced, nor written into
                raise outputs.OutputError(f"cannot write {t.describe()}: not a regular file")
        outputs.write_all([(t, path.read_bytes()) for t, (_, path) in zip(targets, samples)])
    except BaseException as exc:
        for d in reversed(made):
            try:
                d.rmdir()
            except OSError:
                break
        if isinstance(exc, OSError) and not isinstance(exc, outputs.OutputError):
            raise outputs.OutputError(
                f"cannot copy the samples to {text}: {exc.strerror or exc}"
            ) from None
        raise
    return [target / path.name for _, path in samples]


__all__ = ["copy_samples", "resource_path", "sample_scenarios"]
