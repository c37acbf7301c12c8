"""The files in ``resources/`` (``polyform_gui.resources``): samples, icons, the .desktop file."""

from __future__ import annotations

import configparser
import importlib.util
import struct
from pathlib import Path

import numpy as np
import pytest

from polyform_gui.core import scenario as sc
from polyform_gui.core.simulation import simulate
from polyform_gui.samples import resource_path, sample_scenarios

ROOT = Path(__file__).resolve().parent.parent
SAMPLE_FILES = {
    "paper-five-followers.json",
    "paper-seven-followers.json",
    "occlusion.json",
    "crowded.json",
    "obstacles.json",
    *(f"shape-{s}.json" for s in ("circle", "line", "column", "wedge", "grid", "points")),
}
ICON_SIZES = (16, 32, 48, 64, 128, 256)


def _make_samples():
    """packaging/make_samples.py, the script the sample files are written by."""
    path = ROOT / "packaging" / "make_samples.py"
    spec = importlib.util.spec_from_file_location("make_samples", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_sample_scenarios_lists_every_sample_sorted_by_title() -> None:
    found = sample_scenarios()
    assert {p.name for _, p in found} == SAMPLE_FILES
    titles = [t for t, _ in found]
    assert titles == sorted(titles, key=str.casefold)
    for title, path in found:
        assert path.is_file() and path.parent == resource_path("scenarios")
        assert title == sc.load(path).name and title


def test_resource_path_finds_files_by_name() -> None:
    assert resource_path("icon.svg").is_file()
    assert resource_path("scenarios/crowded.json") == resource_path("scenarios") / "crowded.json"
    assert resource_path("scenarios/crowded.json").is_file()


@pytest.mark.parametrize("name", sorted(SAMPLE_FILES))
def test_sample_loads_validates_and_runs_to_success(name: str) -> None:
    s = sc.load(resource_path(f"scenarios/{name}"))
    assert sc.validate(s) is s
    run = simulate(s, "least-power")
    assert run.metrics.success, run.metrics.failure
    assert run.localization.n_localised == s.n_followers
    assert run.metrics.collisions == 0


@pytest.mark.parametrize("name", sorted(SAMPLE_FILES))
def test_sample_file_is_what_the_generator_writes(name: str) -> None:
    make = _make_samples().SAMPLES[name]
    assert sc.load(resource_path(f"scenarios/{name}")) == make(), (
        f"{name} is not what packaging/make_samples.py makes now; run that script again"
    )


def test_seven_followers_succeeds_with_every_method() -> None:
    s = sc.load(resource_path("scenarios/paper-seven-followers.json"))
    assert s.n_followers == 7
    for method in sc.METHODS:
        run = simulate(s, method)
        assert run.metrics.success, f"{method}: {run.metrics.failure}"


def test_occlusion_places_the_hidden_follower_by_relay() -> None:
    s = sc.load(resource_path("scenarios/occlusion.json"))
    run = simulate(s, "least-power")
    hidden = _make_samples().OCCLUDED
    est = run.localization.estimates[hidden - 1]
    assert est is not None and est.how == "relay"
    assert est.via not in (None, 0)
    true = s.followers[hidden - 1]
    assert np.hypot(est.x - true.x, est.y - true.y) < s.robot.radius


def test_crowded_packs_eight_or_nine_followers_in_a_120_square() -> None:
    s = sc.load(resource_path("scenarios/crowded.json"))
    assert 8 <= s.n_followers <= 9
    xy = s.poses()[:, :2]
    assert np.all(np.ptp(xy, axis=0) <= 120.0)


def _png_header(path: Path) -> tuple[int, int, int]:
    """Width, height and colour type from a PNG's IHDR chunk."""
    data = path.read_bytes()[:26]
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", path
    width, height = struct.unpack(">II", data[16:24])
    return width, height, data[25]


@pytest.mark.parametrize("size", ICON_SIZES)
def test_icon_png_has_its_size_and_transparency(size: int) -> None:
    width, height, colour_type = _png_header(resource_path(f"icon-{size}.png"))
    assert (width, height) == (size, size)
    assert colour_type == 6  # RGBA: the rounded corners are transparent


def test_desktop_file_launches_the_gui() -> None:
    parser = configparser.ConfigParser(interpolation=None)
    parser.optionxform = str
    parser.read(resource_path("polyform.desktop"), encoding="utf-8")
    entry = parser["Desktop Entry"]
    assert entry["Type"] == "Application"
    assert entry["Name"] == "Polyform"
    assert entry["Exec"] == "polyform-gui %f"
    assert entry["Icon"] == "polyform"
    assert entry["Categories"] == "Education;Science;"
    assert entry["MimeType"].rstrip(";") == "application/x-polyform-scenario"
