"""The Linux download: ``dist/polyform-VERSION-linux-ARCH.tar.gz`` from ``dist/polyform``.

    python packaging/tarball.py [FOLDER]

The archive holds the folder as ``polyform/`` (``polyform``, ``polyform-gui`` and their
``_internal``), and beside the executables the desktop entry ``polyform.desktop``, the icon
``polyform.svg`` and a ``README.txt``. ``polyform/polyform-gui --install-desktop``
registers the entry (with ``Exec`` set to that executable's path), the icons and the
scenario file type for the user. Written under a temporary name, then renamed.
"""

from __future__ import annotations

import io
import os
import platform
import sys
import tarfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESOURCES = ROOT / "resources"

README = """Polyform {version}, the standalone app for Linux ({machine}); it needs no Python.

    ./polyform-gui                      the desktop app
    ./polyform --help                   the command line (run, experiment, figure, ...)
    ./polyform-gui --install-desktop    the menu entry, icons and scenario file type, for
                                        this user (into ~/.local/share); run it again after
                                        moving this folder

MP4 export runs the system's ffmpeg (install it: apt install ffmpeg, dnf install ffmpeg,
...), or the one the environment variable POLYFORM_FFMPEG names; GIF export needs nothing.
"""


def version() -> str:
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    return str(tomllib.loads(text)["project"]["version"])


def tarball_path(dist: Path) -> Path:
    return dist / f"polyform-{version()}-linux-{platform.machine()}.tar.gz"


def _add_bytes(tf: tarfile.TarFile, name: str, data: bytes) -> None:
    info = tarfile.TarInfo(name)
    info.size, info.mode = len(data), 0o644
    tf.addfile(info, io.BytesIO(data))


def write_tarball(folder: Path) -> Path:
    """Write the tarball of ``folder`` beside it; its path."""
    target = tarball_path(folder.parent)
    tmp = target.with_name(f".{target.name}.tmp")
    try:
        with tarfile.open(tmp, "w:gz", compresslevel=6) as tf:
            tf.add(folder, arcname="polyform")
            _add_bytes(
                tf, "polyform/polyform.desktop", (RESOURCES / "polyform.desktop").read_bytes()
            )
            _add_bytes(tf, "polyform/polyform.svg", (RESOURCES / "icon.svg").read_bytes())
            readme = README.format(version=version(), machine=platform.machine())
            _add_bytes(tf, "polyform/README.txt", readme.encode("utf-8"))
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    return target


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    folder = Path(args[0]) if args else ROOT / "dist" / "polyform"
    if not (folder / "_internal").is_dir():
        print(f"tarball.py: {folder} is no app folder (run `make dist`)", file=sys.stderr)
        return 2
    target = write_tarball(folder)
    print(f"{target} ({target.stat().st_size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
