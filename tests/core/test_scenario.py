"""Scenario: immutability, JSON round trip, validation messages, random layouts."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polyform_gui.core import scenario as S


def test_default_follows_the_paper() -> None:
    s = S.default_scenario()
    assert (s.arena.width, s.arena.height) == (500.0, 500.0)
    assert s.n_followers == 5
    assert s.lidar.step_deg == 1.0
    assert s.poses().shape == (6, 3)


def test_scenario_is_frozen() -> None:
    s = S.default_scenario()
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.seed = 3  # type: ignore[misc]


@given(
    n=st.integers(1, 9),
    spread=st.sampled_from([100.0, 150.0, 200.0, 400.0]),
    seed=st.integers(0, 2**32 - 1),
)
@settings(max_examples=40, deadline=None)
def test_random_round_trips_exactly(n: int, spread: float, seed: int) -> None:
    s = S.random_scenario(n, spread, np.random.default_rng(seed))
    again = S.loads(S.dumps(s))
    assert again == s
    assert S.dumps(again) == S.dumps(s)


def test_save_and_load_file(tmp_path) -> None:
    s = S.random_scenario(4, 150, np.random.default_rng(5))
    path = tmp_path / "a.json"
    S.save(s, path)
    assert S.load(path) == s
    assert not [p for p in tmp_path.iterdir() if p.name != "a.json"]  # no temp left behind


def test_random_layout_stays_in_square_and_apart() -> None:
    rng = np.random.default_rng(11)
    for spread in (100.0, 150.0, 200.0):
        for _ in range(20):
            s = S.random_scenario(7, spread, rng)
            xy = s.poses()[:, :2]
            assert np.all(np.abs(xy - 250.0) <= spread / 2 + 1e-9)
            d = np.hypot(*(xy[:, None] - xy[None, :]).transpose(2, 0, 1))
            d[np.diag_indices(8)] = np.inf
            assert d.min() >= 3 * s.robot.radius


def test_same_generator_state_gives_same_scenario() -> None:
    a = S.random_scenario(6, 200, np.random.default_rng(42))
    b = S.random_scenario(6, 200, np.random.default_rng(42))
    assert S.dumps(a) == S.dumps(b)


def test_random_refuses_impossible_spread() -> None:
    with pytest.raises(S.ScenarioError, match="spread"):
        S.random_scenario(30, 40, np.random.default_rng(0), max_tries=2000)


def test_a_dense_square_that_jams_is_placed_by_starting_again() -> None:
    # Ten robots 30 apart in a 100-square fit (a hexagonal lattice holds 16), but plain
    # sequential sampling from this seed leaves no room for the last one.
    rng = np.random.default_rng(3)
    s = S.random_scenario(9, 100.0, rng)
    xy = s.poses()[:, :2]
    assert np.all(np.abs(xy - 250.0) <= 50.0 + 1e-9)
    d = np.hypot(*(xy[:, None] - xy[None, :]).transpose(2, 0, 1))
    d[np.diag_indices(10)] = np.inf
    assert d.min() >= 3 * s.robot.radius


def test_a_square_that_always_jams_is_refused_after_its_restarts() -> None:
    class Counting:
        def __init__(self) -> None:
            self.rng, self.draws = np.random.default_rng(0), 0

        def uniform(self, lo: float, hi: float, size: object = None) -> object:
            self.draws += 1
            return self.rng.uniform(lo, hi, size)

    # 36 robots 30 apart fit a 150-square by area, but random placement jams long before.
    rng = Counting()
    with pytest.raises(S.ScenarioError, match=r"spread: too small to place 36 robots 30 apart"):
        S.random_scenario(35, 150.0, rng, max_tries=200, max_restarts=2)  # type: ignore[arg-type]
    # Three attempts (two restarts), each ending after 200 rejections in a row; a try
    # draws x and y, and an attempt places at most 35 robots before its failing one.
    tries = rng.draws // 2
    assert 3 * (1 + 200) <= tries <= 3 * (36 * 201)


def test_a_layout_too_big_by_area_is_refused_without_sampling() -> None:
    class NoDraws:
        def uniform(self, *args: object, **kwargs: object) -> float:
            raise AssertionError("sampled a layout that cannot fit")

    # 25 discs of radius 15 cover 17,671, more than the 130-square they must lie in (16,900).
    with pytest.raises(S.ScenarioError, match=r"spread: too small to place 25 robots 30 apart"):
        S.random_scenario(24, 100.0, NoDraws())  # type: ignore[arg-type]


def _doc() -> dict:
    return json.loads(S.dumps(S.default_scenario()))


def _bad(mutate) -> S.ScenarioError:
    doc = _doc()
    mutate(doc)
    with pytest.raises(S.ScenarioError) as info:
        S.loads(json.dumps(doc))
    return info.value


def test_not_json() -> None:
    with pytest.raises(S.ScenarioError, match="not valid JSON"):
        S.loads("{ nope")


def test_wrong_version() -> None:
    err = _bad(lambda d: d.update(version=7))
    assert err.path == "version" and "7" in str(err)


def test_wrong_format() -> None:
    err = _bad(lambda d: d.update(format="something"))
    assert err.path == "format"


def test_missing_field() -> None:
    err = _bad(lambda d: d["followers"][1].pop("y"))
    assert err.path == "followers[1].y" and "missing" in str(err)


def test_missing_followers() -> None:
    err = _bad(lambda d: d.pop("followers"))
    assert err.path == "followers"


def test_mistyped_field() -> None:
    err = _bad(lambda d: d["lidar"].update(step_deg="two"))
    assert err.path == "lidar.step_deg" and "'two'" in str(err)


def test_bool_is_not_a_number() -> None:
    err = _bad(lambda d: d["robot"].update(radius=True))
    assert err.path == "robot.radius"


def test_unknown_field() -> None:
    err = _bad(lambda d: d["lidar"].update(stepdeg=2))
    assert err.path == "lidar.stepdeg" and "not a known field" in str(err)


def test_nan_rejected() -> None:
    # NaN and Infinity are not JSON: refused, naming the field that holds one
    s = S.default_scenario()
    k = next(i for i, p in enumerate(s.followers) if p.x == 175.7)
    for constant in ("NaN", "Infinity", "-Infinity"):
        text = S.dumps(s).replace('"x": 175.7', f'"x": {constant}', 1)
        with pytest.raises(S.ScenarioError, match="finite") as info:
            S.loads(text)
        assert info.value.path == f"followers[{k}].x"


def test_nan_in_code_rejected() -> None:
    s = S.default_scenario()
    with pytest.raises(S.ScenarioError) as info:
        S.validate(dataclasses.replace(s, leader=S.Pose(math.nan, 250.0)))
    assert info.value.path == "leader.x"


def test_robot_outside_arena() -> None:
    err = _bad(lambda d: d["followers"][2].update(x=612.5))
    assert err.path == "followers[2].x" and "612.5" in str(err) and "outside" in str(err)


def test_robot_touching_wall_is_outside() -> None:
    err = _bad(lambda d: d["leader"].update(y=5.0))
    assert err.path == "leader.y"


def test_overlap() -> None:
    def move(d: dict) -> None:
        d["followers"][3].update(x=d["followers"][0]["x"] + 12.0, y=d["followers"][0]["y"])

    err = _bad(move)
    assert err.path == "followers[3]" and "overlaps followers[0]" in str(err)


def test_no_followers() -> None:
    err = _bad(lambda d: d.update(followers=[]))
    assert err.path == "followers" and "at least 1" in str(err)


def test_step_must_divide_360() -> None:
    err = _bad(lambda d: d["lidar"].update(step_deg=7.0))
    assert err.path == "lidar.step_deg" and "divide" in str(err)


def test_unknown_method() -> None:
    err = _bad(lambda d: d.update(method="fastest"))
    assert err.path == "method" and "least-power" in str(err)


def test_load_names_the_file(tmp_path) -> None:
    p = tmp_path / "broken.json"
    p.write_text("[1, 2")
    with pytest.raises(S.ScenarioError, match="broken.json"):
        S.load(p)
    with pytest.raises(S.ScenarioError, match="cannot read"):
        S.load(tmp_path / "absent.json")


def test_overrides_by_dotted_path() -> None:
    s = S.apply_overrides(
        S.default_scenario(),
        {"lidar.step_deg": "2", "followers.0.x": "120", "formation.centre": "[240, 260]"},
    )
    assert s.lidar.step_deg == 2.0
    assert s.followers[0].x == 120.0
    assert s.formation.centre == (240.0, 260.0)
    with pytest.raises(S.ScenarioError, match="lidar.stp"):
        S.apply_overrides(s, {"lidar.stp": "2"})
    with pytest.raises(S.ScenarioError, match="followers.9"):
        S.apply_overrides(s, {"followers.9.x": "2"})


def test_edits_are_validated_copies() -> None:
    s = S.default_scenario()
    moved = s.with_robot(2, S.Pose(100.0, 100.0, 1.0))
    assert moved.followers[1] == S.Pose(100.0, 100.0, 1.0)
    assert s.followers[1] != moved.followers[1]
    with pytest.raises(S.ScenarioError):
        s.with_robot(0, S.Pose(700.0, 100.0))
    assert s.with_follower_added(S.Pose(60.0, 60.0)).n_followers == 6
    assert s.with_follower_removed(1).followers == s.followers[1:]


def test_core_never_imports_qt() -> None:
    code = (
        "import sys, polyform_gui.core, pkgutil, importlib\n"
        "for m in pkgutil.iter_modules(polyform_gui.core.__path__):\n"
        "    importlib.import_module('polyform_gui.core.' + m.name)\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in "
        "('PySide6', 'PyQt5', 'PyQt6', 'pyqtgraph', 'shiboken6')]\n"
        "print(bad)\n"
        "sys.exit(1 if bad else 0)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_saved_files_get_umask_permissions(tmp_path) -> None:
    import os
    import stat

    umask = os.umask(0o022)
    try:
        p = tmp_path / "s.json"
        S.save(S.default_scenario(), p)
        assert stat.S_IMODE(p.stat().st_mode) == 0o644
    finally:
        os.umask(umask)


def test_file_errors_name_the_file_then_the_field(tmp_path) -> None:
    p = tmp_path / "typo.json"
    doc = _doc()
    doc["lidar"]["step_deg"] = "a"
    p.write_text(json.dumps(doc))
    with pytest.raises(S.ScenarioError) as info:
        S.load(p)
    assert str(info.value).startswith(f"{p}: lidar.step_deg: must be a number")
    assert info.value.path == "lidar.step_deg" and info.value.file == str(p)


@pytest.mark.parametrize("fmt", ["toml", "yaml"])
def test_long_runs_of_digits_in_strings_and_comments_are_the_strings_business(fmt) -> None:
    text = S.dumps(S.default_scenario(), fmt)
    name = "a" + "_" * 45 + "1" * 60  # a name may hold any run of digits and underscores
    comment = "# " + "9" * 5000 + "\n"
    if fmt == "toml":
        text = comment + text.replace('name = "five followers"', f'name = "{name}"')
    else:
        text = comment + text.replace("name: five followers", f"name: '{name}'")
    assert S.loads(text, fmt).name == name


@pytest.mark.parametrize("fmt", ["toml", "yaml"])
@pytest.mark.parametrize(("field", "digits"), [("seed", 45), ("arena.width", 400), ("seed", 4000)])
def test_a_number_too_long_names_its_field(fmt, field, digits) -> None:
    text = S.dumps(S.default_scenario(), fmt)
    big = "1" + "0" * (digits - 1)
    key, old = {"seed": ("seed", "0"), "arena.width": ("width", "500.0")}[field]
    sep = " = " if fmt == "toml" else ": "
    assert f"{key}{sep}{old}" in text
    text = text.replace(f"{key}{sep}{old}", f"{key}{sep}{big}", 1)
    with pytest.raises(S.ScenarioError) as err:
        S.loads(text, fmt)
    assert err.value.path == field
    assert f"{digits} digits" in str(err.value)


@pytest.mark.parametrize("fmt", ["toml", "yaml"])
def test_a_number_past_pythons_limit_is_refused_with_its_line(fmt) -> None:
    text = S.dumps(S.default_scenario(), fmt)
    sep = " = " if fmt == "toml" else ": "
    lines = text.splitlines()
    line = next(i for i, t in enumerate(lines) if t.startswith(f"seed{sep}")) + 1
    text = text.replace(f"seed{sep}0", f"seed{sep}" + "7" * 5000, 1)
    with pytest.raises(S.ScenarioError, match=rf"line {line}: a number of more than \d+ digits"):
        S.loads(text, fmt)
