"""Plugin methods (entry-point group polyform.methods): found, run, checked, and their
errors reported, not fatal. The example plugin in docs/examples/plugin is made visible to
importlib.metadata through a dist-info folder on sys.path (the wheel test installs it for
real with pip)."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest

from polyform_gui import cli
from polyform_gui.core import experiments as ex
from polyform_gui.core import plugins
from polyform_gui.core import scenario as sc
from polyform_gui.core.simulation import simulate

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "docs" / "examples" / "plugin"


def install_by_path(site: Path, name: str = "far-first", value: str = "") -> None:
    """A dist-info folder that declares the example's entry point, as pip would write it."""
    info = site / "polyform_example_plugin-0.1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: polyform-example-plugin\nVersion: 0.1.0\n", encoding="utf-8"
    )
    target = value or "polyform_example_plugin:far_first"
    (info / "entry_points.txt").write_text(
        f"[polyform.methods]\n{name} = {target}\n", encoding="utf-8"
    )


@pytest.fixture
def example_plugin(tmp_path, monkeypatch):
    install_by_path(tmp_path / "site")
    monkeypatch.syspath_prepend(str(EXAMPLE))
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    plugins.reload()
    yield
    plugins.reload()


@pytest.fixture
def registered():
    names: list[str] = []

    def add(name, func):
        plugins.register_method(name, func)
        names.append(name)

    yield add
    for name in names:
        plugins.unregister_method(name)


def far_first_by_brute_force(cost: np.ndarray) -> list[int]:
    """The example's rule written again plainly: by rounds, over every free pair."""
    n = len(cost)
    goal_of, free, todo = [-1] * n, set(range(n)), set(range(n))
    while todo:
        best = None
        for i in sorted(todo):
            g = min(sorted(free), key=lambda g: cost[i, g])
            if best is None or cost[i, g] > cost[best[0], best[1]]:
                best = (i, g)
        goal_of[best[0]] = best[1]
        free.discard(best[1])
        todo.discard(best[0])
    return goal_of


def test_the_example_plugin_is_a_method_everywhere(example_plugin, tmp_path, capsys) -> None:
    assert "far-first" in plugins.method_names()
    assert (
        "far-first" in cli.make_parser()._subparsers._group_actions[0].choices["run"].format_help()
    )
    out = tmp_path / "r.json"
    assert (
        cli.main(
            ["run", "--random", "6", "--seed", "3", "--method", "far-first", "--json", str(out)]
        )
        == 0
    )
    report = json.loads(out.read_text(encoding="utf-8"))
    assert report["method"] == "far-first" and report["solver"] == ""  # a method, no solver
    cost = np.array(report["cost_matrix"], dtype=float)
    expected = far_first_by_brute_force(cost)
    assert report["assignment"]["goal_of"] == expected
    picked = cost[np.arange(len(cost)), expected]
    assert report["assignment"]["sum_cost"] == pytest.approx(picked.sum())
    assert report["assignment"]["max_cost"] == pytest.approx(picked.max())


def test_a_sweep_compares_a_plugin_with_a_built_in_method(example_plugin) -> None:
    exp = ex.make_experiment({"robots": [4], "method": ["least-power", "far-first"]}, 2, 5)
    rows = [r for p in ex.run_experiment(exp, ex.InlineExecutor()) for r in p.rows]
    by = {(r["method"], r["trial"]): r for r in rows}
    assert len(by) == 4
    for t in range(2):
        lp, ff = by[("least-power", t)], by[("far-first", t)]
        assert lp["seed"] == ff["seed"]  # the same layout for both
        assert ff["sum_cost"] >= lp["sum_cost"] - 1e-9  # least power is the minimum sum


def test_a_plugin_that_cannot_load_is_left_out_with_a_warning(
    tmp_path, monkeypatch, caplog
) -> None:
    install_by_path(tmp_path / "site", "broken", "no_such_module_xyz:f")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    plugins.reload()
    try:
        assert "broken" not in plugins.method_names()
        assert "ModuleNotFoundError" in plugins.load_errors["broken"]
    finally:
        plugins.reload()


@pytest.mark.parametrize(
    ("answer", "message"),
    [
        (lambda c: [0] * len(c), "not a permutation of 0..4"),
        (
            lambda c: list(range(len(c) - 1)),
            "returned shape (4,), expected one vertex for each of 5",
        ),
        (lambda c: [0.5] * len(c), "non-integer"),
        (lambda c: 1 / 0, "failed: ZeroDivisionError: division by zero"),
    ],
)
def test_bad_answers_are_one_line_errors(registered, capsys, answer, message) -> None:
    registered("bad", answer)
    assert cli.main(["run", "--method", "bad"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("polyform: error: method bad") and message in err and "\n" not in err


def test_a_float_permutation_is_accepted(registered) -> None:
    registered("floats", lambda c: np.arange(len(c), dtype=float)[::-1])
    run = simulate(sc.default_scenario(), "floats")
    assert run.assignment.goal_of.tolist() == [4, 3, 2, 1, 0]


def test_a_failing_plugin_fails_its_trials_not_the_sweep(registered) -> None:
    registered("boom", lambda c: 1 / 0)
    exp = ex.make_experiment({"robots": [3], "method": ["greedy", "boom"]}, 2, 1)
    rows = [r for p in ex.run_experiment(exp, ex.InlineExecutor()) for r in p.rows]
    assert len(rows) == 4
    for r in rows:
        if r["method"] == "boom":
            assert r["success"] is False and "ZeroDivisionError" in r["failure"]
            assert r["completion_time"] is None
        else:
            assert r["completion_time"] > 0
    text = ex.rows_to_csv(exp, rows)
    assert ex.read_csv(exp, text) == sorted(
        rows, key=lambda r: (r["method"] != "greedy", r["trial"])
    )


def test_a_plugin_cannot_take_a_built_in_name() -> None:
    with pytest.raises(ValueError, match="built-in"):
        plugins.register_method("greedy", lambda c: list(range(len(c))))


# --------------------------------------------------------------------------- exits


def _module_plugin(site: Path, name: str, module: str, source: str) -> None:
    """An installed plugin ``name`` whose module ``module`` has ``source`` (under ``site``)."""
    site.mkdir(parents=True, exist_ok=True)
    (site / f"{module}.py").write_text(source, encoding="utf-8")
    info = site / f"{module}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        f"Metadata-Version: 2.1\nName: {module}\nVersion: 0.1\n", encoding="utf-8"
    )
    (info / "entry_points.txt").write_text(
        f"[polyform.methods]\n{name} = {module}:method\n", encoding="utf-8"
    )


@pytest.fixture
def exits_on_import(tmp_path, monkeypatch):
    """An installed plugin that calls sys.exit(3) when imported, and a working one."""
    import sys

    site = tmp_path / "site"
    _module_plugin(site, "quitter", "polyform_quits_on_import", "import sys\nsys.exit(3)\n")
    _module_plugin(
        site,
        "reverse",
        "polyform_reverse_method",
        "def method(cost):\n    return list(range(len(cost)))[::-1]\n",
    )
    monkeypatch.syspath_prepend(str(site))
    plugins.reload()
    yield
    plugins.reload()
    for m in ("polyform_quits_on_import", "polyform_reverse_method"):
        sys.modules.pop(m, None)


@pytest.mark.parametrize("code", ["0", "None", "'bye'"])
def test_sys_exit_in_a_method_is_a_plugin_error(registered, capsys, code) -> None:
    def leaves(cost):
        raise SystemExit(eval(code))

    registered("leaves", leaves)
    assert cli.main(["run", "--method", "leaves"]) == 2
    err = capsys.readouterr().err
    assert err == f"polyform: error: method leaves failed: it called sys.exit({eval(code)!r})\n"


def test_sys_exit_in_a_method_fails_its_trials_in_a_sweep(registered, tmp_path, capsys) -> None:
    registered("leaves", lambda c: exec("raise SystemExit(0)"))
    out = tmp_path / "r.csv"
    argv = ["experiment", "--robots", "3", "--method", "greedy,leaves", "--trials", "2"]
    assert cli.main([*argv, "--workers", "1", "--quiet", "--out", str(out)]) == 0
    rows = {(r["method"], r["trial"]): r for r in csv.DictReader(io.StringIO(out.read_text()))}
    assert len(rows) == 4
    for t in ("0", "1"):
        assert rows[("greedy", t)]["success"] == "true"
        assert rows[("leaves", t)]["success"] == "false"
        assert "it called sys.exit(0)" in rows[("leaves", t)]["failure"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.csv.provenance.json"]


def test_a_plugin_that_exits_on_import_is_never_imported_for_built_ins(
    exits_on_import, tmp_path, capsys
) -> None:
    import sys

    out = tmp_path / "r.csv"
    argv = ["experiment", "--robots", "3", "--method", "greedy,least-power", "--trials", "1"]
    assert cli.main([*argv, "--workers", "1", "--quiet", "--out", str(out)]) == 0
    assert cli.main(["run", "--method", "greedy", "--set", "motion.time_limit=2"]) == 0
    assert "polyform_quits_on_import" not in sys.modules
    assert "polyform_reverse_method" not in sys.modules
    assert len(list(csv.DictReader(io.StringIO(out.read_text())))) == 2
    # The working plugin is imported alone when it is named, and works.
    assert cli.main(["run", "--method", "reverse", "--set", "motion.time_limit=2"]) == 0
    assert "polyform_reverse_method" in sys.modules
    assert "polyform_quits_on_import" not in sys.modules
    capsys.readouterr()


def test_naming_a_plugin_that_exits_on_import_is_one_line(exits_on_import, capsys) -> None:
    assert cli.main(["run", "--method", "quitter"]) == 2
    err = capsys.readouterr().err.splitlines()
    # the warning of the plugin that cannot load, then the refusal naming the method
    assert err[-1].startswith("polyform: error: method") and "quitter" in err[-1]
    assert any("cannot be loaded" in line and "exits on import (3)" in line for line in err)
    assert "quitter" not in plugins.method_names() and "reverse" in plugins.method_names()
    assert plugins.load_errors["quitter"] == "exits on import (3)"
