"""The API from the installed wheel, outside the repository: short reprs, plots without
Qt, a registered method on two workers from a script without a main guard, a Dask client
giving the process pool's frame, and ``python -m polyform_gui``."""

from __future__ import annotations

import importlib.util
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# A wheel, a venv, two process pools and a Dask cluster: minutes on a loaded machine.
pytestmark = [pytest.mark.slow, pytest.mark.timeout(1200)]


def _wheel_helpers():
    # the wheel and its venv are made as tests/packaging/test_wheel.py makes them
    spec = importlib.util.spec_from_file_location(
        "_wheel_helpers", ROOT / "tests" / "packaging" / "test_wheel.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


SCRIPT = """
import io
import sys

import polyform_gui
from polyform_gui import api

assert "site-packages" in polyform_gui.__file__, polyform_gui.__file__
run = api.simulate(api.sample("occlusion"))
print("repr", len(repr(run)), "<svg" in run._repr_html_())
api.plot_run(run, time=1.0).figure.savefig(io.BytesIO(), format="png")
print("qt", sorted(m for m in sys.modules if m.startswith(("PySide6", "pyqtgraph"))))


def reverse(cost):
    return list(range(len(cost)))[::-1]


api.register_method("reverse", reverse)
grid = {"followers": [3], "method": ["least-power", "reverse"]}
pooled = api.sweep(grid, trials=2, workers=2)
inline = api.sweep(grid, trials=2, workers=1)
print("pool == inline", pooled.equals(inline), len(pooled), pooled["success"].all())
pooled.to_pickle("pooled.pkl")
"""

# Dask's LocalCluster starts its worker processes by running the script again, so this
# one has the guard (the sweep's own pools above do not need it).
DASK = """
import pandas as pd
from distributed import Client, LocalCluster

from polyform_gui import api


def reverse(cost):
    return list(range(len(cost)))[::-1]


if __name__ == "__main__":
    api.register_method("reverse", reverse)
    grid = {"followers": [3], "method": ["least-power", "reverse"]}
    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        dashboard_address=None,
        scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
    ) as cluster, Client(cluster) as client:
        on_dask = api.sweep(grid, trials=2, executor=client)
    print("dask == pool", on_dask.equals(pd.read_pickle("pooled.pkl")))
"""


def test_the_api_from_the_wheel(tmp_path) -> None:
    helpers = _wheel_helpers()
    installed = helpers.Installed(tmp_path / "wheel")
    version = installed.python_code("import polyform_gui; print(polyform_gui.__version__)")
    out = helpers._run(
        [installed.python, "-m", "polyform_gui", "--version"], installed.work, installed.env
    ).stdout
    assert out.strip() == f"polyform {version.strip()}"
    script = installed.work / "no_main_guard.py"
    script.write_text(textwrap.dedent(SCRIPT), encoding="utf-8")
    out = helpers._run([installed.python, script], installed.work, installed.env).stdout
    dask = installed.work / "on_dask.py"
    dask.write_text(textwrap.dedent(DASK), encoding="utf-8")
    out += helpers._run([installed.python, dask], installed.work, installed.env).stdout
    lines = dict(line.split(" ", 1) for line in out.splitlines() if " " in line)
    length, svg = lines["repr"].split()
    assert int(length) < 300 and svg == "True"
    assert lines["qt"] == "[]"
    assert lines["pool"] == "== inline True 4 True"
    assert lines["dask"] == "== pool True"
