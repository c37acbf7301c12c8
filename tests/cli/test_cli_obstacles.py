"""Obstacles from the command line: the sample runs to success, random fields by seed."""

from __future__ import annotations

import csv
import json

from polyform_gui import cli
from polyform_gui.core import experiments as ex
from polyform_gui.samples import resource_path


def test_the_obstacle_sample_runs_to_success_from_the_command_line(capsys) -> None:
    path = resource_path("scenarios/obstacles.json")
    assert cli.main(["run", str(path), "--json", "-"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["metrics"]["success"] is True
    assert report["metrics"]["obstacle_contacts"] == 0
    kinds = sorted({o["type"] for o in report["scenario"]["obstacles"]})
    assert kinds == ["circle", "polygon", "segment"]
    assert cli.main(["run", str(path)]) == 0
    line = capsys.readouterr().out
    assert "success" in line and "obstacle contacts 0" in line


def test_random_obstacles_on_run_come_from_the_seed(capsys) -> None:
    def obstacles(seed: str) -> list:
        assert (
            cli.main(["run", "--random", "5", "--obstacles", "6", "--seed", seed, "--json", "-"])
            == 0
        )
        return json.loads(capsys.readouterr().out)["scenario"]["obstacles"]

    a, b, c = obstacles("3"), obstacles("3"), obstacles("4")
    assert len(a) == 6 and a == b and a != c


def test_an_experiment_sweeps_the_obstacle_count_on_paired_layouts(tmp_path) -> None:
    out = tmp_path / "o.csv"
    argv = ["experiment", "--robots", "4", "--obstacles", "0,3", "--trials", "2"]
    assert cli.main([*argv, "--workers", "1", "--quiet", "--out", str(out)]) == 0
    with out.open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["obstacles"] for r in rows] == ["0", "0", "3", "3"]
    assert "obstacle_contacts" in rows[0]
    # the same trial has the same layout seed whatever the count
    assert rows[0]["seed"] == rows[2]["seed"] and rows[1]["seed"] == rows[3]["seed"]
    exp = ex.make_experiment({"robots": [4], "obstacles": [0, 3]}, trials=2)
    (c0, c3) = exp.configurations()
    s0, _ = ex.trial_scenario(exp.base, c0, 1, exp.seed)
    s3, _ = ex.trial_scenario(exp.base, c3, 1, exp.seed)
    assert s0.followers == s3.followers and s0.seed == s3.seed
    assert len(s0.obstacles) == 0 and len(s3.obstacles) == 3
    again = tmp_path / "again.csv"
    assert cli.main([*argv, "--workers", "1", "--quiet", "--out", str(again)]) == 0
    assert again.read_bytes() == out.read_bytes()


def test_a_field_that_cannot_be_placed_is_a_failed_row() -> None:
    exp = ex.make_experiment({"robots": [5], "obstacles": [400]}, trials=1)
    row = ex.run_trial(exp.base, exp.configurations()[0], 0, exp.seed)
    assert row["success"] is False
    assert row["failure"].startswith("cannot set up: obstacles: cannot place obstacle")
