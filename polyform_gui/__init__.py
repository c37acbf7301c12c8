"""Polyform: leader-follower static polygon formation simulator.

The distribution is ``polyform-sim`` (not on the package index yet: ``make dist`` builds
its wheel); the import package is ``polyform_gui``. The notebook API is `polyform_gui.api`.
"""

from importlib import metadata as _metadata

DISTRIBUTION = "polyform-sim"

try:
    # The version is written once, in pyproject.toml; the installed metadata carries it.
    __version__ = _metadata.version(DISTRIBUTION)
except _metadata.PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"

__all__ = ["DISTRIBUTION", "__version__"]
