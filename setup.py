"""Only what pyproject.toml cannot say: the top-level resources/ folder is the package
polyform_gui.resources (DESIGN.md's layout), beside the automatically found packages."""

from setuptools import find_packages, setup

setup(
    packages=[*find_packages(include=["polyform_gui", "polyform_gui.*"]), "polyform_gui.resources"],
    package_dir={"polyform_gui.resources": "resources"},
)
