"""Packaging basics: the version's one source, --version, samples, the desktop entry."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
from importlib import metadata
from pathlib import Path

import pytest

import polyform_gui
from polyform_gui import cli
from polyform_gui.desktop import MIME_TYPE, install_desktop
from polyform_gui.samples import copy_samples, resource_path, sample_scenarios

ROOT = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def test_version_is_written_once_in_pyproject_and_read_back() -> None:
    project = PYPROJECT["project"]
    assert project["name"] == polyform_gui.DISTRIBUTION == "polyform-sim"
    assert metadata.version("polyform-sim") == project["version"] == polyform_gui.__version__
    init = (ROOT / "polyform_gui" / "__init__.py").read_text(encoding="utf-8")
    assert project["version"] not in init


@pytest.mark.parametrize("command", ["polyform", "polyform-gui"])
def test_both_commands_print_their_version_without_a_display(command: str) -> None:
    bindir = Path(sys.executable).parent
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "QT_QPA_PLATFORM")}
    proc = subprocess.run(
        [shutil.which(command, path=str(bindir)) or command, "--version"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"{command} {PYPROJECT['project']['version']}"


def test_pyproject_has_licence_classifiers_urls_and_an_index_description() -> None:
    project = PYPROJECT["project"]
    assert project["license"] == "MIT" and project["license-files"] == ["LICENSE"]
    licence = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert licence.startswith("MIT License") and "WITHOUT WARRANTY" in licence
    for version in ("3.11", "3.12", "3.13"):
        assert f"Programming Language :: Python :: {version}" in project["classifiers"]
    assert {"Source", "Issues", "Changelog"} <= set(project["urls"])
    description = (ROOT / project["readme"]["file"]).read_text(encoding="utf-8")
    # Not published yet: the description says so and installs from a built wheel.
    assert "make run" not in description and "not on the package index" in description
    assert "pip install dist/polyform_sim-" in description
    # No install hint anywhere names the unrelated "polyform" distribution.
    for path in [ROOT / "README.md", ROOT / "docs" / "pypi.md", *ROOT.glob("polyform_gui/**/*.py")]:
        text = path.read_text(encoding="utf-8")
        assert "install polyform " not in text and "'polyform[" not in text, path


def test_the_makefile_installs_the_build_requirements_pyproject_names() -> None:
    # the editable install builds without isolation (--no-build-isolation), in the venv
    # the Makefile filled with BUILD_REQS: a requirement only pyproject.toml names would
    # be missing from `make`'s build, one only the Makefile names from `pip install .`'s
    line = next(
        ln
        for ln in (ROOT / "Makefile").read_text(encoding="utf-8").splitlines()
        if ln.startswith("BUILD_REQS")
    )
    made = sorted(part.strip('"') for part in line.split(":=", 1)[1].split())
    assert made == sorted(PYPROJECT["build-system"]["requires"])


def test_samples_command_lists_every_sample(capsys) -> None:
    assert cli.main(["samples"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in out] == [p.name for _, p in sample_scenarios()]
    assert len(out) == len(list((ROOT / "resources" / "scenarios").glob("*.json"))) >= 4


def test_samples_copy_writes_identical_files_into_a_new_folder(tmp_path, capsys) -> None:
    target = tmp_path / "new" / "samples"
    assert cli.main(["samples", "--copy", str(target)]) == 0
    printed = capsys.readouterr().out.split()
    for name in sorted(p.name for p in (ROOT / "resources" / "scenarios").glob("*.json")):
        copied = target / name
        assert str(copied) in printed
        assert copied.read_bytes() == (ROOT / "resources" / "scenarios" / name).read_bytes()
    assert copy_samples(target)  # again: replaced, not refused


def test_samples_copy_onto_a_file_is_one_line(tmp_path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x", encoding="utf-8")
    assert cli.main(["samples", "--copy", str(blocker)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("polyform: error: cannot copy the samples") and "\n" not in err


def test_resources_come_from_the_top_level_folder_in_an_editable_install() -> None:
    assert resource_path("icon.svg").resolve() == (ROOT / "resources" / "icon.svg").resolve()


def test_install_desktop_writes_entry_icons_and_mime_type(tmp_path) -> None:
    written = install_desktop(tmp_path, refresh=False)
    entry = tmp_path / "applications" / "polyform.desktop"
    assert entry in written and all(p.is_file() for p in written)
    text = entry.read_text(encoding="utf-8")
    assert f"MimeType={MIME_TYPE};" in text and "application/json" not in text
    exec_line = next(ln for ln in text.splitlines() if ln.startswith("Exec="))
    assert exec_line.endswith(" %f") and "polyform-gui" in exec_line
    for size in (16, 256):
        png = tmp_path / "icons" / "hicolor" / f"{size}x{size}" / "apps" / "polyform.png"
        assert png.read_bytes() == resource_path(f"icon-{size}.png").read_bytes()
    mime = ET.parse(tmp_path / "mime" / "packages" / "polyform-scenario.xml").getroot()
    ns = {"m": "http://www.freedesktop.org/standards/shared-mime-info"}
    node = mime.find("m:mime-type", ns)
    assert node is not None and node.get("type") == MIME_TYPE
    match = node.find("m:magic/m:match", ns)
    sample = resource_path("scenarios/occlusion.json").read_text(encoding="utf-8")
    assert match is not None and match.get("value") in sample[:256]
    assert json.loads(sample)["format"] == "polyform-scenario"


def test_gui_install_desktop_option_uses_xdg_data_home(tmp_path) -> None:
    bindir = Path(sys.executable).parent
    env = dict(os.environ, XDG_DATA_HOME=str(tmp_path))
    proc = subprocess.run(
        [shutil.which("polyform-gui", path=str(bindir)) or "polyform-gui", "--install-desktop"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "applications" / "polyform.desktop").is_file()


def test_verbose_and_log_file(tmp_path, capsys) -> None:
    log = tmp_path / "polyform.log"
    assert cli.main(["-v", "--log-file", str(log), "samples", "--copy", str(tmp_path / "s")]) == 0
    copied = f"copied {len(sample_scenarios())} samples"  # one file per sample
    assert len(list((tmp_path / "s").glob("*.json"))) == len(sample_scenarios())
    assert copied in capsys.readouterr().err
    assert copied in log.read_text(encoding="utf-8")
    assert cli.main(["samples"]) == 0
    assert capsys.readouterr().err == ""  # quiet without -v


def test_exec_lines_quote_paths_as_the_desktop_spec_says() -> None:
    from polyform_gui.desktop import desktop_entry, exec_quote

    assert exec_quote("/usr/bin/polyform-gui") == "/usr/bin/polyform-gui"
    assert exec_quote("/home/a b/polyform-gui") == '"/home/a b/polyform-gui"'
    # "$" is escaped for the Exec parser (\$) and that backslash for the file (\\$).
    assert exec_quote("/opt/$x/polyform-gui") == '"/opt/\\\\$x/polyform-gui"'
    assert 'Exec="/home/a b/polyform-gui" %f' in desktop_entry("/home/a b/polyform-gui")


def test_install_desktop_under_a_file_says_where_and_why(tmp_path) -> None:
    blocker = tmp_path / "data"
    blocker.write_text("not a folder", encoding="utf-8")
    env = {**os.environ, "XDG_DATA_HOME": str(blocker)}
    bindir = Path(sys.executable).parent
    proc = subprocess.run(
        [shutil.which("polyform-gui", path=str(bindir)) or "polyform-gui", "--install-desktop"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1
    assert str(blocker) in proc.stderr and "XDG_DATA_HOME" in proc.stderr
    assert "Not a directory" in proc.stderr
    assert blocker.read_text(encoding="utf-8") == "not a folder"
