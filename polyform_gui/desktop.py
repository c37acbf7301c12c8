"""``polyform-gui --install-desktop``: the menu entry, icons and scenario file type.

Writes into the freedesktop.org user folders (``$XDG_DATA_HOME``, default
``~/.local/share``): ``applications/polyform.desktop`` (with ``Exec`` pointing at this
installation's ``polyform-gui``), the icons under ``icons/hicolor/``, and the MIME type
``application/x-polyform-scenario`` (JSON whose ``format`` is ``"polyform-scenario"``, or
any ``*.polyform.json``) under ``mime/packages/``; then it refreshes the desktop's caches
when their tools exist. No Qt needed. Each file goes to a temporary name, then is renamed.
"""

from __future__ import annotations

import logging
import os
import shutil
import subprocess
import sys
from pathlib import Path

from .core.scenario import atomic_write_text
from .samples import resource_path

MIME_TYPE = "application/x-polyform-scenario"
ICON_SIZES = (16, 32, 48, 64, 128, 256)

log = logging.getLogger("polyform.desktop")


def data_home() -> Path:
    """``$XDG_DATA_HOME`` when it is set to an absolute path, else ``~/.local/share``."""
    value = os.environ.get("XDG_DATA_HOME", "")
    return Path(value) if value and Path(value).is_absolute() else Path.home() / ".local/share"


def gui_command() -> str:
    """This installation's ``polyform-gui`` (beside the running Python), else the name."""
    here = Path(sys.executable).parent
    for name in ("polyform-gui", "polyform-gui.exe"):
        if (here / name).is_file():
            return str(here / name)
    return shutil.which("polyform-gui") or "polyform-gui"


def exec_quote(arg: str) -> str:
    """An argument quoted for a .desktop ``Exec`` line (Desktop Entry spec 1.5): in double
    quotes, and ``"`$\\`` escaped by a backslash, which the file's own string escaping
    then doubles."""
    if arg and not any(ch in arg for ch in " \t\n\"'\\><~|&;$*?#()`"):
        return arg
    escaped = "".join("\\\\" + ch if ch in '"`$\\' else ch for ch in arg)
    return f'"{escaped}"'


def desktop_entry(command: str) -> str:
    """The shipped .desktop text with ``Exec`` set to ``command``."""
    lines = resource_path("polyform.desktop").read_text(encoding="utf-8").splitlines()
    out = [f"Exec={exec_quote(command)} %f" if ln.startswith("Exec=") else ln for ln in lines]
    return "\n".join(out) + "\n"


def _copy(src: Path, dest: Path) -> Path:
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = dest.with_name(f".{dest.name}.tmp")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dest)
    return dest


def install_desktop(root: Path | None = None, *, refresh: bool = True) -> list[Path]:
    """Install the desktop entry, icons and MIME type under ``root``; the files written."""
    root = data_home() if root is None else Path(root)
    written = []
    entry = root / "applications" / "polyform.desktop"
    entry.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(entry, desktop_entry(gui_command()))
    written.append(entry)
    hicolor = root / "icons" / "hicolor"
    for size in ICON_SIZES:
        dest = hicolor / f"{size}x{size}" / "apps" / "polyform.png"
        written.append(_copy(resource_path(f"icon-{size}.png"), dest))
    written.append(_copy(resource_path("icon.svg"), hicolor / "scalable" / "apps" / "polyform.svg"))
    mime = root / "mime" / "packages" / "polyform-scenario.xml"
    written.append(_copy(resource_path("polyform-scenario.xml"), mime))
    if refresh:
        for tool, arg in (
            ("update-mime-database", root / "mime"),
            ("update-desktop-database", root / "applications"),
        ):
            exe = shutil.which(tool)
            if exe:
                result = subprocess.run([exe, str(arg)], capture_output=True, check=False)
                log.info("%s %s -> %d", tool, arg, result.returncode)
    return written
