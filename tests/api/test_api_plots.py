"""Plots from the API with matplotlib only: one run, and a sweep's Fig. 10 panels."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from matplotlib.patches import Circle

from polyform_gui import api


@pytest.fixture(scope="module")
def run() -> api.Run:
    return api.simulate(api.sample("obstacles"))


def _at(run: api.Run, t: float) -> np.ndarray:
    """The poses at ``t`` by a plain scan of the ticks (the last one at or before t)."""
    k = 0
    for i, ti in enumerate(run.times):
        if ti <= t:
            k = i
    return run.trajectory[k]


@pytest.mark.parametrize("t", [0.0, 1.0, 2.52, None])
def test_robots_are_drawn_where_they_were(run, t) -> None:
    ax = api.plot_run(run, time=t)
    want = run.trajectory[-1] if t is None else _at(run, t)
    r = run.scenario.robot.radius
    robots = [p for p in ax.patches if isinstance(p, Circle) and p.get_fill() and p.radius == r]
    robots = [p for p in robots if p.get_facecolor()[3] > 0.5 and p.get_edgecolor() is not None]
    centres = np.array([p.center for p in robots])[-len(want) :]
    np.testing.assert_allclose(centres, want[:, :2])
    rings = [p for p in ax.patches if isinstance(p, Circle) and not p.get_fill()]
    assert len(rings) == run.scenario.n_followers  # each follower's vertex
    np.testing.assert_allclose(sorted(p.center for p in rings), sorted(map(tuple, run.goals)))
    # the paths stop at t: each robot's line ends where the robot is
    lines = [ln for ln in ax.lines if len(ln.get_xdata()) > 2]
    if t not in (0.0,):
        ends = np.array([[ln.get_xdata()[-1], ln.get_ydata()[-1]] for ln in lines])
        np.testing.assert_allclose(ends, want[:, :2])
    assert ax.get_xlim() == (0.0, run.scenario.arena.width)


def test_plot_run_draws_into_given_axes_and_refuses_a_bad_time(run) -> None:
    from matplotlib.figure import Figure

    fig = Figure()
    a, b = fig.subplots(1, 2)
    assert api.plot_run(run, ax=b, time=1.0, legend=True) is b and not a.patches
    assert [t.get_text() for t in b.get_legend().get_texts()][:2] == ["leader", "F1"]
    with pytest.raises(ValueError, match="time: must be a finite number"):
        api.plot_run(run, time=float("nan"))


def test_plot_run_needs_no_qt() -> None:
    code = textwrap.dedent(
        """
        import io, sys
        from polyform_gui import api
        run = api.simulate(api.sample("occlusion"))
        ax = api.plot_run(run, time=1.5)
        ax.figure.savefig(io.BytesIO(), format="png")
        fig = api.plot_experiment(api.sweep({"followers": [3, 4]}, trials=2, workers=1))
        fig.savefig(io.BytesIO(), format="svg")
        html = run._repr_html_()
        qt = sorted(m for m in sys.modules if m.startswith(("PySide6", "PyQt", "pyqtgraph")))
        print("qt modules:", qt, "pyplot:", "matplotlib.pyplot" in sys.modules)
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "qt modules: [] pyplot: False" in proc.stdout


def test_plot_experiment_takes_a_frame_or_a_path(tmp_path) -> None:
    out = tmp_path / "s.csv"
    df = api.sweep(
        {"followers": [3, 4], "method": ["least-power", "greedy"]}, trials=2, workers=1, out=out
    )
    for source in (df, out, str(out), out.read_text(encoding="utf-8")):
        fig = api.plot_experiment(source, title="t")
        assert len(fig.axes) == 3
        success, completion, _ = fig.axes

        def series(ax):  # method -> (x, y) of its error-bar line
            out = {}
            for c in ax.containers:
                line = c.lines[0]
                out[c.get_label()] = (np.asarray(line.get_xdata()), np.asarray(line.get_ydata()))
            return out

        rates = series(success)
        assert set(rates) == {"least-power", "greedy"}
        for method, (x, y) in rates.items():
            want = df[df["method"] == method].groupby("robots")["success"].mean() * 100
            np.testing.assert_allclose(y, want.to_numpy())
            np.testing.assert_allclose(np.round(x), want.index.to_numpy())
        means = df[df.success].groupby(["method", "robots"])["completion_time"].mean()
        got = {
            (method, round(xi)): yi
            for method, (x, y) in series(completion).items()
            for xi, yi in zip(x, y)
        }
        assert got == pytest.approx(dict(means.items()))
    png = tmp_path / "f.png"
    from polyform_gui.figure import figure_from_csv

    figure_from_csv(df, png)
    first = png.read_bytes()
    figure_from_csv(out, png)
    assert png.read_bytes() == first  # the frame and its CSV draw the same picture
