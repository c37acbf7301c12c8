"""One error hierarchy: PolyformError and its kinds, all ValueErrors, all exported."""

from __future__ import annotations

import pickle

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
