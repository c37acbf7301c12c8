"""The shipped JSON Schemas: generated from the code, up to date, and they mean something."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from schema_check import schema_validator

from polyform_gui import cli
from polyform_gui.core import scenario as sc
from polyform_gui.core import schemas
from polyform_gui.core.experiments import METRIC_COLUMNS
from polyform_gui.core.report import report_dict
from polyform_gui.core.simulation import simulate
from polyform_gui.samples import sample_scenarios

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("path", sorted(schemas.generated_files()), ids=lambda p: p.name)
def test_checked_in_file_matches_the_code(path: Path) -> None:
    expected = schemas.generated_files()[path]
    assert path.read_text(encoding="utf-8") == expected, (
        f"{path.name} is out of date: run python -m polyform_gui.core.schemas"
    )


def test_check_mode_reports_a_stale_file(tmp_path, monkeypatch, capsys) -> None:
    stale = tmp_path / "scenario.schema.json"
    stale.write_text("{}\n", encoding="utf-8")
    monkeypatch.setattr(schemas, "generated_files", lambda: {stale: "{ }\n"})
    assert schemas.main(["--check"]) == 1
    assert "out of date: scenario.schema.json" in capsys.readouterr().out
    assert stale.read_text(encoding="utf-8") == "{}\n"  # --check writes nothing


@pytest.mark.parametrize("title,path", sample_scenarios(), ids=lambda v: getattr(v, "name", ""))
def test_every_sample_validates(title: str, path: Path) -> None:
    data = json.loads(path.read_text(encoding="utf-8"))
    assert not list(schema_validator("scenario").iter_errors(data))


def _errors(data: dict) -> list[str]:
    return [e.message for e in schema_validator("scenario").iter_errors(data)]


def test_the_scenario_schema_rejects_what_the_loader_rejects() -> None:
    good = sc.to_dict(sc.default_scenario())
    assert _errors(good) == []
    cases = [
        ({**good, "lidar": {**good["lidar"], "step_deg": "1"}}, "lidar.step_deg"),
        ({**good, "colour": "red"}, "colour"),
        ({**good, "followers": []}, "followers"),
        ({**good, "format": "other"}, "format"),
        ({**good, "solver": "magic"}, "solver"),
        ({**good, "followers": [{"x": 1.0}]}, "followers[0].y"),
        ({**good, "formation": {**good["formation"], "centre": [1.0]}}, "formation.centre"),
    ]
    for data, field in cases:
        assert _errors(data), f"the schema accepts a bad {field}"
        with pytest.raises(sc.ScenarioError):
            sc.from_dict(data)


def test_units_are_in_the_schema_descriptions() -> None:
    schema = schemas.load_schema("scenario")
    dt = schema["$defs"]["MotionSpec"]["properties"]["dt"]
    assert dt["description"].endswith("[s]") and dt["default"] == 0.05
    theta = schema["$defs"]["Pose"]["properties"]["theta"]
    assert theta["description"].endswith("[rad]")
    metrics = schemas.load_schema("report")["$defs"]["Metrics"]["properties"]
    assert list(metrics) == list(METRIC_COLUMNS)
    assert metrics["heading_error_mean"]["description"].endswith("[deg]")
    assert metrics["completion_time"]["type"] == ["number", "null"]


def test_a_fresh_report_validates_and_a_broken_one_does_not(tmp_path) -> None:
    out = tmp_path / "r.json"
    assert cli.main(["run", "--random", "4", "--seed", "2", "--json", str(out)]) == 0
    data = json.loads(out.read_text(encoding="utf-8"))
    validator = schema_validator("report")
    assert not list(validator.iter_errors(data))
    broken = {**data, "metrics": {**data["metrics"], "waits": 1.5}}
    assert list(validator.iter_errors(broken))
    missing = {k: v for k, v in data.items() if k != "goals"}
    assert list(validator.iter_errors(missing))


def test_a_run_with_a_lost_follower_validates() -> None:
    # Follower 2 hidden behind follower 1: nulls where the leader saw nothing.
    s = sc.load(ROOT / "resources" / "scenarios" / "occlusion.json")
    data = report_dict(simulate(s))  # checked against the schema by conftest as well
    assert not list(schema_validator("report").iter_errors(data))


def test_the_data_dictionary_names_every_column() -> None:
    text = (ROOT / "docs" / "data-dictionary.md").read_text(encoding="utf-8")
    for column in (*METRIC_COLUMNS, "trial", "seed", "t", "theta", "lidar.step_deg", "motion.dt"):
        assert f"`{column}`" in text


def _refs(node) -> list[str]:
    if isinstance(node, dict):
        own = [node["$ref"]] if isinstance(node.get("$ref"), str) else []
        return own + [r for v in node.values() for r in _refs(v)]
    if isinstance(node, list):
        return [r for v in node for r in _refs(v)]
    return []


@pytest.mark.parametrize("name", ["scenario", "report"])
def test_every_ref_resolves(name: str) -> None:
    schema = schemas.load_schema(name)
    refs = set(_refs(schema))
    assert refs, "no $ref at all"
    for ref in refs:
        assert ref.startswith("#/$defs/") and ref.split("/")[-1] in schema["$defs"], ref


def test_every_scenario_field_has_its_unit_and_meaning() -> None:
    missing = [k for k in schemas.scenario_field_names() if k not in schemas.FIELDS]
    assert not missing, f"add these to schemas.FIELDS: {missing}"
    # nested parts (robot.odometry_noise) are described too, not only the top level
    robot = schemas.load_schema("scenario")["$defs"]["RobotGeometry"]["properties"]
    assert robot["odometry_noise"] == {"$ref": "#/$defs/OdometryNoise"}
    noise = schemas.load_schema("scenario")["$defs"]["OdometryNoise"]["properties"]
    assert noise["travel"]["description"].endswith("[unit^0.5]")
