"""`polyform run` end to end, through the installed console script's main()."""

from __future__ import annotations

import csv
import io
import itertools
import json
import math

import pytest

from polyform_gui import cli
from polyform_gui.core import scenario as S


def test_run_default_json_to_stdout(capsys) -> None:
    assert cli.main(["run", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("method", "goals", "cost_matrix", "assignment", "followers", "metrics"):
        assert key in doc
    assert set(doc["assignment"]) >= {"goal_of", "sum_cost", "max_cost", "candidates_evaluated"}
    assert set(doc["metrics"]) >= {
        "success",
        "completion_time",
        "total_path_length",
        "collisions",
        "min_separation",
        "waits",
        "efficiency",
    }
    f = doc["followers"][0]
    assert set(f) >= {"true_pose", "estimated_pose", "goal", "path_length", "arrival_time"}
    assert len(doc["goals"]) == 5 and doc["metrics"]["success"] is True
    goal = doc["goals"][doc["assignment"]["goal_of"][0]]
    assert f["goal"] == goal
    # The goals are the regular pentagon about the leader (auto radius 60), by hand.
    lx, ly = doc["scenario"]["leader"]["x"], doc["scenario"]["leader"]["y"]
    for k, (gx, gy) in enumerate(doc["goals"]):
        a = 2 * math.pi * k / 5
        assert math.isclose(gx, lx + 60 * math.cos(a), abs_tol=1e-9)
        assert math.isclose(gy, ly + 60 * math.sin(a), abs_tol=1e-9)
    # Least power: the reported sum is the brute-force minimum over the cost matrix.
    cost = doc["cost_matrix"]
    best = min(sum(cost[i][p[i]] for i in range(5)) for p in itertools.permutations(range(5)))
    assert math.isclose(doc["assignment"]["sum_cost"], best, rel_tol=1e-9)


def test_run_writes_files_and_set_overrides(tmp_path, capsys) -> None:
    out, traj, fol = tmp_path / "r.json", tmp_path / "t.csv", tmp_path / "f.csv"
    code = cli.main(
        [
            "run",
            "--method",
            "minimum-time",
            "--set",
            "lidar.step_deg=2",
            "--json",
            str(out),
            "--trajectory",
            str(traj),
            "--followers",
            str(fol),
        ]
    )
    assert code == 0
    assert "minimum-time" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert doc["scenario"]["lidar"]["step_deg"] == 2.0 and doc["method"] == "minimum-time"
    rows = list(csv.reader(io.StringIO(traj.read_text())))
    assert rows[0] == ["t", "robot", "x", "y", "theta"]
    assert len(rows) - 1 == 6 * len({r[0] for r in rows[1:]})
    frows = list(csv.DictReader(io.StringIO(fol.read_text())))
    assert len(frows) == 5
    assert math.isclose(float(frows[0]["path_length"]), doc["followers"][0]["path_length"])


def test_random_layout(capsys) -> None:
    assert cli.main(["run", "--random", "4", "--spread", "150", "--seed", "3", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["scenario"]["followers"]) == 4


def test_scenario_file(tmp_path, capsys) -> None:
    p = tmp_path / "s.json"
    S.save(S.default_scenario(), p)
    assert cli.main(["run", str(p), "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out)["scenario"]["name"] == "five followers"


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["run", "--method", "fastest"], "fastest"),
        (["run", "--set", "lidar.step_deg=7"], "lidar.step_deg"),
        (["run", "--set", "nonsense"], "FIELD=VALUE"),
        (["run", "--set", "lidar.stepp=2"], "lidar.stepp"),
        (["run", "missing-file.json"], "missing-file.json"),
        (["run", "--random", "4", "--spread", "10"], "spread"),
        (["run", "--json", "/nonexistent-dir/x.json"], "cannot write"),
    ],
)
def test_bad_input_is_one_line_exit_2(argv, needle, capsys) -> None:
    with pytest.raises(SystemExit) as info:
        raise SystemExit(cli.main(argv))
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_bad_json_file(tmp_path, capsys) -> None:
    p = tmp_path / "bad.json"
    p.write_text('{"format": "polyform-scenario", "version": 1, "followers": [{"x": 1e9}]}')
    assert cli.main(["run", str(p)]) == 2
    err = capsys.readouterr().err
    assert "bad.json" in err and "followers[0]" in err
