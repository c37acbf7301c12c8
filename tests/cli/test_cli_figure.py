"""`polyform figure`: matplotlib PDF/SVG/PNG, Wilson and Student-t bars, no Qt."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from polyform_gui import cli
from polyform_gui.figure import build_figure, panel_points, parse_rows

HEADER = "robots,spread,method,trial,seed,success,failure,completion_time,efficiency\n"


def _csv() -> str:
    """Two methods x two follower counts; trial times and outcomes chosen by hand."""
    lines = [HEADER]
    outcomes = {
        ("least-power", 3): [(True, 5.0, 70.0), (True, 6.0, 60.0), (True, 7.0, 65.0)],
        ("least-power", 5): [(True, 8.0, 50.0), (False, 9.0, 10.0), (True, 10.0, 55.0)],
        ("minimum-time", 3): [(True, 4.0, 80.0), (True, 4.5, 75.0), (True, 5.5, 72.0)],
        ("minimum-time", 5): [(False, 0.0, 0.0), (False, 0.0, 0.0), (True, 1.0, 3.0)],
    }
    for (method, robots), trials in outcomes.items():
        for k, (ok, t, eff) in enumerate(trials):
            fail = "" if ok else "not localised"
            lines.append(f"{robots},150.0,{method},{k},{k},{str(ok).lower()},{fail},{t},{eff}\n")
    return "".join(lines)


def test_points_use_wilson_and_student_t_clipped_at_zero() -> None:
    _, rows = parse_rows(_csv())
    pts = panel_points(rows, "robots")
    lp5 = pts["least-power"][5.0]
    ci = stats.binomtest(2, 3).proportion_ci(method="wilson")
    assert lp5["success"].value == pytest.approx(200 / 3)
    assert (lp5["success"].low, lp5["success"].high) == pytest.approx((100 * ci.low, 100 * ci.high))
    times = np.array([8.0, 10.0])  # the successful trials only
    half = stats.t.ppf(0.975, 1) * times.std(ddof=1) / math.sqrt(2)
    assert lp5["completion"].value == 9.0
    assert lp5["completion"].high == pytest.approx(9.0 + half)
    assert lp5["completion"].low == 0.0  # 9 - 12.7 * 1 is below zero: clipped
    eff = np.array([0.0, 0.0, 3.0])
    e_half = stats.t.ppf(0.975, 2) * eff.std(ddof=1) / math.sqrt(3)
    mt5 = pts["minimum-time"][5.0]["efficiency"]
    assert (mt5.value, mt5.low, mt5.high) == pytest.approx((1.0, 0.0, 1.0 + e_half))
    one = pts["minimum-time"][5.0]["completion"]
    assert one.value == 1.0 and math.isnan(one.high)  # one success: no interval


def test_the_drawn_bars_are_the_intervals() -> None:
    fig = build_figure(_csv(), "t")
    ax_success = fig.axes[0]
    container = next(c for c in ax_success.containers if c.get_label() == "least-power")
    segments = container.lines[2][0].get_segments()
    ys = sorted((float(s[0][1]), float(s[1][1])) for s in segments)
    ci = stats.binomtest(2, 3).proportion_ci(method="wilson")
    assert ys[0] == pytest.approx((100 * ci.low, 100 * ci.high))


@pytest.mark.parametrize(
    ("ext", "magic"), [("pdf", b"%PDF"), ("svg", b"<?xml"), ("png", b"\x89PNG")]
)
def test_figure_command_writes_each_format(tmp_path, ext: str, magic: bytes) -> None:
    src = tmp_path / "x.csv"
    src.write_text(_csv(), encoding="utf-8")
    out = tmp_path / f"x.{ext}"
    assert cli.main(["figure", str(src), "--out", str(out)]) == 0
    assert out.read_bytes().startswith(magic)
    first = out.read_bytes()
    assert cli.main(["figure", str(src), "--out", str(out)]) == 0
    assert out.read_bytes() == first  # no dates inside: the same CSV, the same bytes
    assert not list(tmp_path.glob(".x.*"))  # no temporary left behind


def test_figure_refuses_other_extensions_in_one_line(tmp_path, capsys) -> None:
    src = tmp_path / "x.csv"
    src.write_text(_csv(), encoding="utf-8")
    assert cli.main(["figure", str(src), "--out", str(tmp_path / "x.jpg")]) == 2
    assert capsys.readouterr().err.strip() == (
        "polyform: error: --out: x.jpg must end in .pdf, .svg or .png"
    )


def test_figure_runs_without_qt(tmp_path) -> None:
    src = tmp_path / "x.csv"
    src.write_text(_csv(), encoding="utf-8")
    code = (
        "import sys; from polyform_gui import cli; "
        f"assert cli.main(['figure', {str(src)!r}, '--out', {str(tmp_path / 'x.pdf')!r}]) == 0; "
        "bad = sorted(m for m in sys.modules if m.startswith(('PySide6', 'pyqtgraph'))); "
        "assert not bad, bad"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "QT_QPA_PLATFORM")}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    assert Path(tmp_path / "x.pdf").stat().st_size > 1000
