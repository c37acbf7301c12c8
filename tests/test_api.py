"""The notebook API, its DataFrames' fixed dtypes, and the example script that uses them."""

from __future__ import annotations

import io
import re
import runpy
import sys
from decimal import Decimal
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from polyform_gui import api, cli
from polyform_gui.core import report
from polyform_gui.core import scenario as sc

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "docs" / "examples" / "notebook_api.py"


def test_the_example_script_runs(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setattr(sys, "argv", [str(EXAMPLE), str(tmp_path)])
    runpy.run_path(str(EXAMPLE), run_name="__main__")
    assert "wrote" in capsys.readouterr().out
    assert (tmp_path / "sweep.pdf").read_bytes().startswith(b"%PDF")
    rows = pd.read_csv(tmp_path / "sweep.csv")
    assert len(rows) == 2 * 2 * 3  # robots x methods x trials


def test_random_scenario_is_the_command_lines_layout(tmp_path) -> None:
    out = tmp_path / "r.json"
    assert (
        cli.main(["run", "--random", "5", "--spread", "150", "--seed", "4", "--json", str(out)])
        == 0
    )
    import json

    from_cli = sc.from_dict(json.loads(out.read_text(encoding="utf-8"))["scenario"])
    assert api.random_scenario(5, spread=150, seed=4) == from_cli


def test_make_scenario_takes_poses_and_dotted_settings() -> None:
    s = api.make_scenario((250, 250), [(200, 200), (300, 210, 1.5)], **{"lidar.step_deg": 2})
    assert s.followers[1] == sc.Pose(300.0, 210.0, 1.5) and s.lidar.step_deg == 2.0
    with pytest.raises(sc.ScenarioError, match="lidar.step_deg"):
        api.make_scenario((250, 250), [(200, 200)], **{"lidar.step_deg": 7})
    with pytest.raises(ValueError, match="a pose is"):
        api.make_scenario((250, 250), [(1.0,)])


def test_run_frames_have_fixed_dtypes_and_the_runs_numbers() -> None:
    run = api.simulate(api.sample("occlusion"))
    f = run.to_frames()
    assert dict(f["trajectory"].dtypes.astype(str)) == {
        "t": "float64",
        "robot": "int64",
        "x": "float64",
        "y": "float64",
        "theta": "float64",
    }
    fol = f["followers"]
    assert fol["robot"].dtype == "int64" and fol["est_x"].dtype == "float64"
    assert list(fol.columns) == list(report.FOLLOWER_COLUMNS) and len(fol) == len(run.followers)
    # every column is a number column except the text ones, which hold the CSV's words
    csv_rows = report.followers_csv(run).splitlines()[1:]
    for k, name in enumerate(report.FOLLOWER_COLUMNS):
        cells = [row.split(",")[k] for row in csv_rows]
        numeric = all(re.fullmatch(r"-?[0-9.e+-]*|nan|inf", c) for c in cells)
        assert (fol[name].dtype == "string") != numeric, name
    m = f["metrics"]
    assert m["success"].dtype == "bool" and m["failure"].dtype == "string"
    assert m["waits"].dtype == "int64" and len(m) == 1
    assert m["completion_time"].iloc[0] == pytest.approx(run.metrics.completion_time, abs=1e-9)
    # every pose of the run, in tick order, robot 0 first
    np.testing.assert_array_equal(
        f["trajectory"][["x", "y", "theta"]].to_numpy(), run.trajectory.reshape(-1, 3)
    )
    ev = f["events"]
    assert str(ev["other"].dtype) == "Int64" and ev["kind"].dtype == "string"
    assert len(ev) == len(run.events)


def test_trajectory_times_are_exact_ticks_in_csv_and_frame() -> None:
    run = api.simulate(sc.default_scenario())
    dt = Decimal(str(run.scenario.motion.dt))
    text = report.trajectory_csv(run)
    cells = [line.split(",", 1)[0] for line in text.splitlines()[1:]]
    for cell in set(cells):
        assert re.fullmatch(r"\d+(\.\d{1,2})?", cell), cell  # 0.95, never 0.9500000000000001
        assert Decimal(cell) % dt == 0
    df = pd.read_csv(io.StringIO(text))
    assert (df.t == 0.95).sum() == run.trajectory.shape[1]  # one row per robot at 0.95 s
    raw_ticks = np.round(run.times / run.scenario.motion.dt)
    assert np.allclose(sorted(set(df.t)), sorted(set(raw_ticks * 0.05)), atol=1e-9)


def test_failure_is_text_when_every_trial_succeeded(tmp_path) -> None:
    out = tmp_path / "s.csv"
    df = api.sweep({"robots": [3], "method": ["least-power"]}, trials=2, workers=1, out=out)
    assert df["success"].all() and df["failure"].dtype == "string"
    assert df["failure"].tolist() == ["", ""]
    again = api.read_experiment(out)
    assert again["failure"].dtype == "string" and again.equals(df)
    assert dict(again.dtypes.astype(str))["robots"] == "int64"
    assert dict(again.dtypes.astype(str))["spread"] == "float64"
    assert again["method"].dtype == "string" and again["trial"].dtype == "int64"
    # A plain read_csv needs to be told (documented in the data dictionary).
    plain = pd.read_csv(out, dtype={"failure": "string"}, keep_default_na=False)
    assert plain["failure"].tolist() == ["", ""]


def test_missing_pandas_is_one_clear_error(monkeypatch) -> None:
    import builtins

    real = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ImportError("no pandas here")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(ImportError, match=r"pip install 'polyform-sim\[frames\]'"):
        api.read_experiment(ROOT / "docs" / "fig10" / "fig10a.csv")


def test_sample_names_are_checked() -> None:
    with pytest.raises(ValueError, match="no sample named 'nope'"):
        api.sample("nope")
