"""One reader of experiment CSVs for summary, figure, frames and read_experiment; the
standard CSV writer for the reports; times written rounded to the tick."""

from __future__ import annotations

import csv
import io
import json
import math
from decimal import Decimal

import numpy as np
import pytest

from polyform_gui import api
from polyform_gui.core import report, results
from polyform_gui.core import summary as sm
from polyform_gui.core.frames import experiment_frame
from polyform_gui.core.run import Metrics
from polyform_gui.figure import parse_rows

METRICS = ",".join(results.METRIC_COLUMNS)


def _row(success: bool, failure: str, time: str) -> str:
    cells = {name: "0" for name in results.METRIC_COLUMNS}
    cells.update(
        success="true" if success else "false",
        failure=failure,
        completion_time=time,
        efficiency="50.5" if success else "0.0",
        total_path_length="100.25",
        min_separation="",
    )
    return ",".join(cells[c] for c in results.METRIC_COLUMNS)


# Hand-made: one success (empty failure), one failure whose reason holds a comma.
TEXT = (
    f"robots,spread,method,trial,seed,{METRICS}\n"
    f"3,150.0,greedy,0,11,{_row(True, '', '4.85')}\n"
    f"3,150.0,greedy,1,12,{_row(False, chr(34) + 'F1 lost, F2 late' + chr(34), '')}\n"
)


def test_every_reader_types_the_cells_alike(tmp_path) -> None:
    path = tmp_path / "e.csv"
    path.write_text(TEXT, encoding="utf-8")
    _, srows = sm.parse_csv(TEXT)
    _, frows = parse_rows(TEXT)
    _, prows = parse_rows(path)
    df = api.read_experiment(path)
    typed = results.read(path).rows
    # failure: text everywhere, "" on success
    want = ["", "F1 lost, F2 late"]
    assert [r["failure"] for r in srows] == want
    assert [r["failure"] for r in frows] == [r["failure"] for r in prows] == want
    assert df["failure"].tolist() == ["", "F1 lost, F2 late"]
    assert str(df["failure"].dtype) == "string"
    # a number never measured: missing everywhere (None typed, NaN for numbers)
    assert typed[1]["completion_time"] is None
    assert math.isnan(srows[1]["completion_time"]) and math.isnan(frows[1]["completion_time"])
    assert math.isnan(df["completion_time"].iloc[1]) and math.isnan(df["min_separation"].iloc[0])
    assert [r["success"] for r in srows] == [True, False] == df["success"].tolist()
    assert srows[0]["robots"] == 3 and df["robots"].tolist() == [3, 3]
    assert srows[0]["completion_time"] == 4.85 == df["completion_time"].iloc[0]
    assert experiment_frame(results.parse(TEXT)).equals(df)


def test_a_cell_the_csv_module_cannot_read_is_one_line(tmp_path) -> None:
    text = f"robots,spread,method,trial,seed,{METRICS}\n3,150.0,greedy,0,1,{'x' * 200_000}\n"
    for read in (lambda: results.parse(text, "big.csv"), lambda: sm.parse_csv(text)):
        with pytest.raises(api.ResultsError, match=r"line 2: not valid CSV \(field larger"):
            read()


def test_report_csvs_quote_what_needs_quoting() -> None:
    rows = [(1, 'a "quoted", text', 0.1 + 0.2, None, math.nan), (2, "plain", 1.5, 3, 4.0)]
    text = report._csv(("k", "s", "x", "n", "y"), rows)
    back = list(csv.reader(io.StringIO(text)))
    assert back == [
        ["k", "s", "x", "n", "y"],
        ["1", 'a "quoted", text', "0.30000000000000004", "", ""],
        ["2", "plain", "1.5", "3", "4.0"],
    ]


def test_tick_time_rounds_only_what_is_a_tick() -> None:
    assert report.tick_time(sum([0.05] * 239), 0.05) == 11.95  # the sum is 11.950000000000001
    assert sum([0.05] * 239) != 11.95
    assert report.tick_time(3.0 + 1 / 5.5, 0.05) == round(3.0 + 1 / 5.5, 9)  # between ticks
    assert math.isnan(report.tick_time(math.nan, 0.05))
    for k in range(0, 3000, 7):
        t = sum([0.05] * k)
        assert Decimal(repr(report.tick_time(t, 0.05))) == k * Decimal("0.05")


def test_the_report_and_the_rows_write_times_on_the_tick() -> None:
    run = api.simulate(api.default_scenario())
    dt = Decimal(repr(run.scenario.motion.dt))
    data = json.loads(report.report_json(run))
    times = [data["metrics"]["completion_time"]] + [e["t"] for e in data["events"]]
    times += [f["arrival_time"] for f in data["followers"] if f["arrival_time"] is not None]
    on_tick = [t for t in times if abs(t / float(dt) - round(t / float(dt))) < 1e-6]
    assert len(on_tick) > 5
    for t in on_tick:
        assert Decimal(repr(t)) % dt == 0, t
    assert report.metrics_dict(run)["completion_time"] == data["metrics"]["completion_time"]
    # the frame's metrics are the CSV's
    m = run.to_frames()["metrics"]
    assert m["completion_time"].iloc[0] == data["metrics"]["completion_time"]
    assert isinstance(run.metrics, Metrics)
    raw = run.metrics.completion_time
    assert abs(raw - data["metrics"]["completion_time"]) < 1e-9
    fol = run.to_frames()["followers"]
    assert np.allclose(fol["arrival_time"], [f.arrival_time for f in run.followers], atol=1e-9)
