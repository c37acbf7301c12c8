# PyInstaller spec: a one-folder build of the desktop app into dist/polyform/.
#
#     python -m PyInstaller --noconfirm --distpath dist --workpath build/pyinstaller \
#         packaging/polyform.spec
#
# (`make dist` runs this, with --clean.) PyInstaller builds for the platform it runs on;
# pyqtgraph's own hook (pyinstaller-hooks-contrib) collects its submodules and templates.
# ruff: noqa: F821  (Analysis, PYZ, EXE, COLLECT and SPECPATH are given by PyInstaller)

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
    # The compiled engine cimports LAPACK's routines from it, at run time.
    "scipy.linalg.cython_lapack",
]
# The engine's extension modules import one another (and numpy) from compiled code,
# where PyInstaller's analysis of Python imports does not look: every module of the
# package goes in.
from PyInstaller.utils.hooks import collect_submodules

hiddenimports += collect_submodules("polyform_gui")

# Qt modules and Python packages the app never uses: a smaller folder, a faster start.
excludes = [
    "tkinter",
    "PyQt5",
    "PyQt6",
    "PySide2",
    "IPython",
    "matplotlib",  # polyform figure's backend; the app's plots are pyqtgraph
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
]

# The executable's own icon exists on Windows and macOS only, where PyInstaller converts
# this PNG (with Pillow installed). Linux desktops take it from the .desktop file, and the
# window icon comes from icon.svg at run time on every platform.
icon = str(RESOURCES / "icon-256.png") if sys.platform in ("win32", "darwin") else None

a = Analysis(
    [str(HERE / "launch_gui.py")],
    pathex=[str(ROOT)],
    binaries=[],
    datas=datas,
    hiddenimports=hiddenimports,
    hookspath=[],
    runtime_hooks=[],
    excludes=excludes,
    noarchive=False,
)
pyz = PYZ(a.pure)
exe = EXE(
    pyz,
    a.scripts,
    [],
    exclude_binaries=True,
    name="polyform",
    icon=icon,
    console=False,
    debug=False,
    strip=False,
    upx=False,
)
COLLECT(
    exe,
    a.binaries,
    a.datas,
    strip=False,
    upx=False,
    name="polyform",
)
