"""Plain data files (icons, the desktop entry, sample scenarios), looked up by name.

This folder sits beside ``polyform_gui/`` in the repository and is mapped to the package
``polyform_gui.resources`` at build time (``package-dir`` in pyproject.toml / setup.py),
so ``importlib.resources.files("polyform_gui.resources")`` finds the same files in an
editable install, an installed wheel and the standalone (PyInstaller) app.
"""
