# PyInstaller spec: a one-folder build of both commands into dist/polyform/.
#
#     python -m PyInstaller --noconfirm --distpath dist --workpath build/pyinstaller \
#         packaging/polyform.spec
#
# (`make dist` runs this, with --clean.) PyInstaller builds for the platform it runs on;
# pyqtgraph's own hook (pyinstaller-hooks-contrib) collects its submodules and templates.
# The folder holds two executables, `polyform` (the command line, a console program) and
# `polyform-gui` (the desktop app), made from one analysis of packaging/launch.py: they
# share the one `_internal` folder, and each tells which it is from its own name.
# packaging/sizes.py prints what each part of the folder costs.
# ruff: noqa: F821  (Analysis, PYZ, EXE, COLLECT and SPECPATH are given by PyInstaller)

import os
import sys
from pathlib import Path

HERE = Path(SPECPATH)
ROOT = HERE.parent
RESOURCES = ROOT / "resources"

# resources/ (top level in the repository) is the package polyform_gui.resources, as in
# the wheel: its files stay plain files at polyform_gui/resources inside the bundle, where
# importlib.resources (polyform_gui.samples.resource_path) looks for them. The schemas are
# package data of polyform_gui, and the distribution's metadata carries the version
# (polyform_gui.__version__ reads it through importlib.metadata).
datas = [
    (str(RESOURCES), "polyform_gui/resources"),
    (str(ROOT / "polyform_gui" / "schemas"), "polyform_gui/schemas"),
]
try:
    from PyInstaller.utils.hooks import copy_metadata

    datas += copy_metadata("polyform-sim")
except Exception:  # noqa: BLE001 - not installed: the app then says version 0+unknown
    pass

hiddenimports = [
    # The resources package is only ever reached through importlib.resources.
    "polyform_gui.resources",
    # QIcon loads icon.svg through Qt's SVG icon engine, which needs the QtSvg library.
    "PySide6.QtSvg",
    # pyqtgraph's curves import these by name (importlib) when the module loads.
    "PySide6.QtOpenGL",
    "PySide6.QtOpenGLWidgets",
]
# The engine's extension modules import one another (and numpy) from compiled code,
# where PyInstaller's analysis of Python imports does not look: every module of the
# package goes in.
from PyInstaller.utils.hooks import collect_submodules

hiddenimports += collect_submodules("polyform_gui")
# rosbags imports its message types (one module per ROS distribution) and its
# (de)serialisers by name (importlib), when a bag is read: all of it goes in.
hiddenimports += collect_submodules("rosbags")

# Qt modules and Python packages the app never uses: a smaller folder, a faster start.
excludes = [
    "tkinter",
    "PyQt5",
    "PyQt6",
    "PySide2",
    "IPython",
    "pandas",
    "pytest",
    "_pytest",
    "hypothesis",
    "dask",
    "distributed",
    "yaml",  # only numpy.__config__.show() would use it
    "PySide6.QtTest",
    "pyqtgraph.opengl",  # 3-D views, unused (and PyOpenGL is not installed)
    "pyqtgraph.examples",  # pyqtgraph imports it inside a try, for its own tests
    "PySide6.Qt3DAnimation",
    "PySide6.Qt3DCore",
    "PySide6.Qt3DExtras",
    "PySide6.Qt3DInput",
    "PySide6.Qt3DLogic",
    "PySide6.Qt3DRender",
    "PySide6.QtBluetooth",
    "PySide6.QtCharts",
    "PySide6.QtDataVisualization",
    "PySide6.QtDesigner",
    "PySide6.QtGraphs",
    "PySide6.QtHelp",
    "PySide6.QtLocation",
    "PySide6.QtMultimedia",
    "PySide6.QtMultimediaWidgets",
    "PySide6.QtNetworkAuth",
    "PySide6.QtNfc",
    "PySide6.QtPdf",
    "PySide6.QtPdfWidgets",
    "PySide6.QtPositioning",
    "PySide6.QtQml",
    "PySide6.QtQuick",
    "PySide6.QtQuick3D",
    "PySide6.QtQuickControls2",
    "PySide6.QtQuickWidgets",
    "PySide6.QtRemoteObjects",
    "PySide6.QtScxml",
    "PySide6.QtSensors",
    "PySide6.QtSerialBus",
    "PySide6.QtSerialPort",
    "PySide6.QtSpatialAudio",
    "PySide6.QtSql",
    "PySide6.QtStateMachine",
    "PySide6.QtTextToSpeech",
    "PySide6.QtUiTools",
    "PySide6.QtWebChannel",
    "PySide6.QtWebEngineCore",
    "PySide6.QtWebEngineQuick",
    "PySide6.QtWebEngineWidgets",
    "PySide6.QtWebSockets",
    "PySide6.QtWebView",
    # MP4 export runs the system's ffmpeg (polyform_gui.ui.export.find_ffmpeg); the 165 MB
    # binary inside imageio-ffmpeg's wheel stays out. GIF export needs only Pillow.
    "imageio",
    "imageio_ffmpeg",
    # the engine before the compiled one, kept in a development venv for benchmarks/
    "numba",
    "llvmlite",
    # Qt bindings the app never imports (it renders SVG through QtSvg alone)
    "PySide6.QtNetwork",
    "PySide6.QtPrintSupport",
    "PySide6.QtXml",
    "PySide6.QtConcurrent",
    "PySide6.QtDBus",
    "PySide6.QtSvgWidgets",
]

# scipy's subpackages that nothing in the app loads: those a fresh interpreter has not
# imported after importing every module of polyform_gui (scipy.stats, .optimize, .sparse
# and .linalg bring in what they need, e.g. .special and .integrate). Derived here, so a
# new import in the app is followed by the next build.
import json
import subprocess

_PROBE = """
import importlib, json, pkgutil, sys
import polyform_gui, scipy
for m in pkgutil.walk_packages(polyform_gui.__path__, 'polyform_gui.'):
    importlib.import_module(m.name)
loaded = {n.split('.')[1] for n in sys.modules if n.startswith('scipy.')}
every = {m.name for m in pkgutil.iter_modules(scipy.__path__) if not m.name.startswith('_')}
print(json.dumps(sorted(every - loaded)))
"""
_env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
unused_scipy = json.loads(
    subprocess.run(
        [sys.executable, "-c", _PROBE], check=True, capture_output=True, text=True, env=_env
    ).stdout
)
print(f"polyform.spec: leaving out scipy's {', '.join(unused_scipy)}")
excludes += [f"scipy.{name}" for name in unused_scipy]
# test suites shipped inside the packages
excludes += ["numpy.tests", "scipy.conftest", "pyqtgraph.tests", "PIL.ImageQt"]
# Development tools that optional imports of the packages would pull in (scipy's
# docstring tools import sphinx, numpy's test helpers psutil, Cython's build tools
# setuptools): found in the venv that builds, never used by the app.
excludes += [
    "sphinx",
    "sphinxcontrib",
    "docutils",
    "babel",
    "alabaster",
    "jinja2",
    "pygments",
    "Cython",
    "pyximport",
    "setuptools",
    "pkg_resources",
    "psutil",
    "mypy",
    "ruff",
    "jsonschema",
    "requests",
    "readline",
    # `polyform figure`'s publication plots (matplotlib with kiwisolver, contourpy and its
    # fonts, 16 MB): figure says what to install. The app's own plots are pyqtgraph.
    # (rosbags stays: File > Open scans and `polyform replay` read the shipped ROS 2 bag.)
    "matplotlib",
    "mpl_toolkits",
    # the manual's notebook kernel, in the build venv for `make docs`
    "ipykernel",
    "jupyter_client",
    "jupyter_core",
    "zmq",
    "tornado",
    "nbformat",
    "nbclient",
    "myst_nb",
    # Pillow's AVIF, WebP and colour-management codecs (their libraries are 7 MB): the app
    # writes GIFs and reads nothing through Pillow; PNG and GIF are in its core module.
    "PIL._avif",
    "PIL.AvifImagePlugin",
    "PIL._webp",
    "PIL.WebPImagePlugin",
    "PIL._imagingcms",
    "PIL.ImageCms",
    "PIL._imagingtk",
    "PIL.ImageTk",
    # OpenSSL (libssl and libcrypto, 6 MB): the app opens no network connection, and
    # hashlib has its own digests without it.
    "ssl",
    "_ssl",
    "_hashlib",
]

# Files the hooks collect that the app never opens: Qt's translations of its own dialogs
# (the app's text is English); plugins of Qt parts excluded above, which would pull their
# libraries back in; on Linux the platforms that need no display server (framebuffer,
# EGL full screen, VNC, Vulkan display; offscreen and minimal stay) with their input
# plugins, and the GTK 3 look (it brings GTK, GDK, Pango, Cairo and ATK, 25 MB: Qt draws
# its own widgets; dialogs still go through the desktop portal).
_DROP_PARTS = {
    "translations",
    "qmltooling",
    "designer",
    "sqldrivers",
    "multimedia",
    "egldeviceintegrations",
    "generic",
}
_DROP_PREFIXES = (
    "libqtvirtualkeyboard",
    "libqpdf",
    "libqtquick",
    "libqgtk3",
    "libqeglfs",
    "libqlinuxfb",
    "libqminimalegl",
    "libqvkkhrdisplay",
    "libqvnc",
    "libqt6eglfs",
    # image formats the app never reads (it loads PNG, built into Qt, and SVG)
    "libqtiff",
    "libqwebp",
    "libqicns",
    "libqtga",
    "libqwbmp",
)


def keep(dest):
    parts = Path(dest).parts
    if any(part in _DROP_PARTS for part in parts):
        return False
    name = parts[-1].lower()
    if name.startswith(_DROP_PREFIXES):
        return False
    return not any(part == "tests" for part in parts)

# PyInstaller's own stripping would strip every binary, the ones `strip` breaks included;
# strip_binaries() below does it on Linux, checked file by file. macOS and Windows
# binaries stay as they are (signatures).
STRIP = False

# The executable's own icon exists on Windows and macOS only, where PyInstaller converts
# this PNG (with Pillow installed). Linux desktops take it from the .desktop file, and the
# window icon comes from icon.svg at run time on every platform.
icon = str(RESOURCES / "icon-256.png") if sys.platform in ("win32", "darwin") else None

a = Analysis(
    [str(HERE / "launch.py")],
    pathex=[str(ROOT)],
    binaries=[],
    datas=datas,
    hiddenimports=hiddenimports,
    hookspath=[],
    runtime_hooks=[],
    excludes=excludes,
    noarchive=False,
)
a.binaries = [entry for entry in a.binaries if keep(entry[0])]
a.datas = [entry for entry in a.datas if keep(entry[0])]


# Linux: libraries a manylinux wheel may expect of the system (the policy's list) are
# expected of it by the app too, as PySide6's wheel does, and libdbus-1 (Qt's D-Bus link;
# docs/install.md lists it for bare systems). Every other library is bundled.
SYSTEM_LIBRARIES = {
    "libc.so.6",
    "libm.so.6",
    "libdl.so.2",
    "librt.so.1",
    "libpthread.so.0",
    "libgcc_s.so.1",
    "libstdc++.so.6",
    "libX11.so.6",
    "libXext.so.6",
    "libXrender.so.1",
    "libICE.so.6",
    "libSM.so.6",
    "libGL.so.1",
    "libgobject-2.0.so.0",
    "libgthread-2.0.so.0",
    "libglib-2.0.so.0",
    "libresolv.so.2",
    "libexpat.so.1",
    "libz.so.1",
    "libutil.so.1",
    "libnsl.so.1",
    "libcrypt.so.1",
    "libdbus-1.so.3",
}


def _needed(path):
    """The DT_NEEDED entries of an ELF file (readelf -d): the libraries it links directly."""
    import re

    out = subprocess.run(["readelf", "-d", str(path)], capture_output=True, text=True).stdout
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", out)


def prune_libraries(binaries):
    """Linux: the shared libraries no kept binary needs, and the system's (above).

    PyInstaller copies to the top of _internal the system libraries of every binary it
    collects, those of the plugins dropped above too, and the Qt libraries of PySide6/Qt/lib
    whether a module uses them or not. Kept: the extension modules, the Qt plugins, and the
    libraries these link (directly, or through a kept library), and libpython, which the
    executables load."""

    def prunable(dest):
        dest = dest.replace("\\", "/")
        return "/" not in dest or dest.startswith("PySide6/Qt/lib/")

    by_name = {Path(dest).name: src for dest, src, _kind in binaries if prunable(dest)}
    needed = set()
    todo = [src for dest, src, _kind in binaries if not prunable(dest)]
    while todo:
        for name in _needed(todo.pop()):
            if name in by_name and name not in needed and name not in SYSTEM_LIBRARIES:
                needed.add(name)
                todo.append(by_name[name])
    kept = []
    for entry in binaries:
        dest = entry[0]
        name = Path(dest).name
        if not prunable(dest) or name.startswith("libpython") or name in needed:
            kept.append(entry)
    dropped = sorted({e[0] for e in binaries} - {e[0] for e in kept})
    print(f"polyform.spec: {len(dropped)} libraries left to the system or unused: {', '.join(dropped)}")
    return kept


def _loads_aligned(path):
    """Whether each loadable segment of an ELF file keeps its offset congruent to its
    address modulo its alignment, as the dynamic loader demands: `strip` breaks that in
    some libraries that auditwheel's patchelf rewrote (numpy's and scipy's OpenBLAS)."""
    import struct

    with open(path, "rb") as f:
        head = f.read(64)
        if head[:4] != b"\x7fELF" or head[4] != 2:  # 64-bit ELF only; leave others be
            return False
        (phoff,) = struct.unpack_from("<Q", head, 32)
        phentsize, phnum = struct.unpack_from("<HH", head, 54)
        f.seek(phoff)
        table = f.read(phentsize * phnum)
    for i in range(phnum):
        kind, _flags, off, vaddr, _paddr, _filesz, _memsz, align = struct.unpack_from(
            "<IIQQQQQQ", table, i * phentsize
        )
        if kind == 1 and align > 1 and off % align != vaddr % align:  # PT_LOAD
            return False
    return True


def strip_binaries(binaries, into):
    """Linux: each binary's debugging symbols and symbol table stripped (`strip`), on a copy
    under ``into``; the copy is taken only when it is smaller and still loads (aligned
    segments), else the original stays."""
    import shutil

    tool = shutil.which("strip")
    if tool is None:
        print("polyform.spec: no strip on PATH, the binaries keep their symbols")
        return binaries
    out, saved = [], 0
    for dest, src, kind in binaries:
        copy = Path(into) / dest
        copy.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, copy)
        done = subprocess.run([tool, str(copy)], capture_output=True, check=False)
        smaller = Path(src).stat().st_size - copy.stat().st_size
        if done.returncode == 0 and smaller > 0 and _loads_aligned(copy):
            out.append((dest, str(copy), kind))
            saved += smaller
        else:
            out.append((dest, src, kind))
    print(f"polyform.spec: stripping saved {saved / 1e6:.1f} MB")
    return out


if sys.platform.startswith("linux"):
    a.binaries = prune_libraries(a.binaries)
    a.binaries = strip_binaries(a.binaries, Path(workpath) / "stripped")
pyz = PYZ(a.pure)


def executable(name, console):
    return EXE(
        pyz,
        a.scripts,
        [],
        exclude_binaries=True,
        name=name,
        icon=icon,
        console=console,
        debug=False,
        strip=STRIP,
        upx=False,
    )


coll = COLLECT(
    executable("polyform", console=True),
    executable("polyform-gui", console=False),
    a.binaries,
    a.datas,
    strip=STRIP,
    upx=False,
    name="polyform",
)

# Files of the same bytes become one file under several names (hard links; copies where the
# file system has none): where the console flag means nothing (Linux) the two executables,
# the archive of Python modules inside each included (each still tells which it is by its
# name), and the libgfortran and libquadmath that numpy and scipy each bring.
import filecmp
from collections import defaultdict

_by_size = defaultdict(list)
for _path in sorted(Path(coll.name).rglob("*")):
    if _path.is_file() and not _path.is_symlink() and _path.stat().st_size >= 65536:
        _by_size[_path.stat().st_size].append(_path)
_linked = 0
for _paths in _by_size.values():
    _first = {}
    for _path in _paths:
        _same = next((f for f in _first if filecmp.cmp(f, _path, shallow=False)), None)
        if _same is None:
            _first[_path] = True
            continue
        _tmp = _path.with_name(f".{_path.name}.tmp")
        try:
            os.link(_same, _tmp)
            os.replace(_tmp, _path)
            _linked += _path.stat().st_size
            print(f"polyform.spec: {_path.relative_to(coll.name)} is a hard link of {_same.name}")
        except OSError as exc:
            _tmp.unlink(missing_ok=True)
            print(f"polyform.spec: {_path.name} stays a copy ({exc})")
print(f"polyform.spec: hard links save {_linked / 1e6:.1f} MB")
