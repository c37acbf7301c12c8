"""One error hierarchy: PolyformError and its kinds, all ValueErrors, all exported."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

from polyform_gui import api
from polyform_gui.core import experiments, formation, plugins, results, scenario

KINDS = (
    api.ScenarioError,
    api.ExperimentError,
    api.PluginError,
    api.ResultsError,
    api.FormationError,
)


def test_every_kind_is_a_polyform_error_and_a_value_error() -> None:
    for kind in KINDS:
        assert issubclass(kind, api.PolyformError) and issubclass(kind, ValueError)
    # the modules that raise them raise these very classes
    assert scenario.ScenarioError is api.ScenarioError
    assert experiments.ExperimentError is api.ExperimentError
    assert plugins.PluginError is api.PluginError
    assert results.ResultsError is api.ResultsError
    assert formation.FormationError is api.FormationError
    assert {k.__name__ for k in KINDS} | {"PolyformError"} <= set(api.__all__)


def test_they_survive_pickling_whole() -> None:
    for err in (
        api.ScenarioError("lidar.step_deg", 7.0, "must divide 360 degrees", file="s.json"),
        api.ExperimentError("robots: 0 is not a number of followers (>= 1)"),
        api.PluginError("method x failed: ZeroDivisionError: division by zero"),
        api.ResultsError("a.csv: line 3: success: must be true or false (got 'maybe')"),
        api.FormationError("formation: vertex 1 at (847.0, 123.7) leaves the arena (500 x 500)"),
    ):
        back = pickle.loads(pickle.dumps(err))
        assert type(back) is type(err) and str(back) == str(err)
    assert str(pickle.loads(pickle.dumps(KINDS[0]("a", 1, "b")))) == "a: b (got 1)"


def test_unknown_method_and_solver_are_scenario_errors() -> None:
    s = api.default_scenario()
    with pytest.raises(api.ScenarioError, match=r"^method: is not a known method \(least"):
        api.simulate(s, "bogus")
    with pytest.raises(api.ScenarioError, match=r"^solver: is not a known solver \(heap, exact"):
        api.simulate(s, solver="fast")
    with pytest.raises(api.ScenarioError, match="method"):
        api.make_scenario((250, 250), [(200, 200)], method="bogus")
    with pytest.raises(api.ExperimentError, match="method: unknown 'bogus'"):
        api.sweep({"method": ["bogus"]}, trials=1)
    with pytest.raises(ValueError):  # what code that catches ValueError still sees
        api.simulate(s, "bogus")


def test_a_bad_pose_and_a_bad_results_file_are_polyform_errors(tmp_path) -> None:
    with pytest.raises(api.PolyformError, match="a pose is"):
        api.make_scenario((250, 250), [(1.0,)])
    bad = tmp_path / "x.csv"
    bad.write_text("a,b\n1,2\n", encoding="utf-8")
    with pytest.raises(api.ResultsError, match=r"x\.csv: line 1: not an experiment CSV"):
        api.read_experiment(bad)


def test_a_formation_that_cannot_be_set_up_is_a_polyform_error() -> None:
    s = api.make_scenario((250, 250), [(200, 200), (300, 300)])
    far = api.make_scenario((20, 20), [(200, 200), (300, 300)])  # the polygon leaves the arena
    api.simulate(s)  # fits
    with pytest.raises(api.PolyformError, match="leaves the arena") as err:
        api.simulate(far)
    assert isinstance(err.value, api.FormationError)


def test_heap_by_name_above_its_limit_and_a_non_scenario_are_refused() -> None:
    s = api.make_scenario((250, 250), [(60 + 35 * i, 60 + 30 * (i % 2)) for i in range(12)])
    with pytest.raises(api.ScenarioError, match=r"^solver: 12 followers is above the Heap limit"):
        api.simulate(s, solver="heap")
    assert api.simulate(s, "greedy", solver="heap").assignment is not None  # no Heap search
    with pytest.raises(api.ScenarioError, match=r"^scenario: must be a Scenario"):
        api.simulate("s.json")  # type: ignore[arg-type]


@pytest.mark.parametrize("name", [5, "", " ", "a,b", "a\nb", "least-power ", "-x"])
def test_a_method_name_that_is_not_a_word_is_refused(name) -> None:
    with pytest.raises(api.PluginError, match="is not a method name"):
        api.register_method(name, lambda *a: None)
    assert name not in api.method_names()


def test_copy_samples_refuses_an_empty_folder(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    for folder in ("", "  "):
        with pytest.raises(OSError, match="folder: a folder's path"):
            api.copy_samples(folder)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("title", "words"),
    [("$x^$", "mathtext"), ("t" * 201, "at most 200"), ("a\nb", "one line")],
)
def test_a_figure_title_that_cannot_be_drawn_is_refused(tmp_path, title, words) -> None:
    csv = tmp_path / "r.csv"
    api.sweep({"robots": [2], "method": ["greedy"]}, trials=2, out=csv, executor="inline")
    with pytest.raises(ValueError, match=f"^title: .*{words}"):
        api.plot_experiment(csv, title=title)
    # an odd dollar is text, an even pair mathtext that reads
    for fine in ("cost $5", "a $x^2$ b"):
        assert api.plot_experiment(csv, title=fine) is not None


@pytest.mark.parametrize(
    ("leader", "followers", "field"),
    [
        (("a", 250), [(100, 100)], "leader"),
        (None, [(100, 100)], "leader"),
        ((250, 250), None, "followers"),
        ((10**400, 2), [(100, 100)], "leader"),
        ((250, 250), [(100, 100), (1, 2, 3, 4)], "followers[1]"),
    ],
)
def test_make_scenario_names_a_pose_it_cannot_read(leader, followers, field) -> None:
    with pytest.raises(api.ScenarioError) as err:
        api.make_scenario(leader, followers)
    assert str(err.value).startswith(f"{field}: ")


def test_make_scenario_applies_its_settings_before_checking_the_poses() -> None:
    big = {"arena.width": 3000, "arena.height": 3000}
    s = api.make_scenario((1500, 1500), [(100, 100)], **big)
    assert (s.arena.width, s.leader.x) == (3000.0, 1500.0)
    with pytest.raises(api.ScenarioError, match=r"^leader\.x: robot is outside the arena"):
        api.make_scenario((1500, 1500), [(100, 100)])


@pytest.mark.parametrize(
    ("args", "field"),
    [((1.5,), "followers"), (("3",), "followers"), ((True,), "followers"),
     ((3, "x"), "spread"), ((3, 150, -1), "seed"), ((3, 150, 2**64), "seed")],
)  # fmt: skip
def test_random_scenario_names_the_argument_it_refuses(args, field) -> None:
    with pytest.raises(api.ScenarioError) as err:
        api.random_scenario(*args)
    assert str(err.value).startswith(f"{field}: ")


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"trials": 1.5}, "trials"), ({"trials": "1"}, "trials"), ({"trials": None}, "trials"),
     ({"trials": True}, "trials"), ({"workers": 1.5}, "workers"), ({"workers": "2"}, "workers"),
     ({"base": "s.json"}, "base"), ({"seed": 2**64}, "seed")],
)  # fmt: skip
def test_sweep_rows_names_the_argument_it_refuses(kwargs, field) -> None:
    args = {"trials": 1, "workers": 1, **kwargs}
    with pytest.raises(api.ExperimentError) as err:
        api.sweep_rows({"followers": [2], "method": ["greedy"]}, **args)
    assert str(err.value).startswith(f"{field}: ")


def test_figure_titles_at_the_edges(tmp_path) -> None:
    csv = tmp_path / "r.csv"
    api.sweep_rows(
        {"robots": [2], "method": ["greedy"]}, trials=np.int64(2), out=csv, executor="inline"
    )  # a numpy count is a count, in the provenance too
    assert json.loads((tmp_path / "r.csv.provenance.json").read_text())["trials"] == 2
    assert api.plot_experiment(csv, title=None) is not None  # None: no title
    deep = "$" + "{" * 40 + "x" + "}" * 40 + "$"
    with pytest.raises(ValueError, match="^title: .*mathtext"):
        api.plot_experiment(csv, title=deep)
    with pytest.raises(api.ScenarioError, match="^leader: a pose"):
        api.make_scenario("12", [(100, 100)])  # type: ignore[arg-type]
