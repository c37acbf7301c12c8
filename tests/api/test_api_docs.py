"""The API's documentation runs: docs/python-api.md's code, the docstrings' examples,
and every public function documents its parameters, return value and an example."""

from __future__ import annotations

import doctest
import inspect
import io
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from polyform_gui import __version__, api

ROOT = Path(__file__).resolve().parents[2]
GUIDE = ROOT / "docs" / "python-api.md"


def _blocks(text: str) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```$", text, re.S | re.M)


@pytest.mark.slow
@pytest.mark.timeout(900)  # two process pools and a Dask cluster
def test_the_guide_runs(tmp_path, monkeypatch, capsys) -> None:
    blocks = _blocks(GUIDE.read_text(encoding="utf-8"))
    assert len(blocks) >= 15
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "guide"}
    for k, code in enumerate(blocks):
        try:
            exec(compile(code, f"{GUIDE.name} block {k + 1}", "exec"), namespace)
        except Exception as exc:  # the block's number, then its own traceback
            raise AssertionError(f"block {k + 1} of {GUIDE.name} failed:\n{code}") from exc
    out = capsys.readouterr().out
    assert "lidar.stepdeg: is not a known field; did you mean lidar.step_deg? (got 2)" in out
    assert "ExperimentError - method: unknown 'bogus'" in out
    assert "ExperimentError - bogus.field: is not a known field" in out
    assert (tmp_path / "sweep.pdf").read_bytes().startswith(b"%PDF")
    assert (tmp_path / "triangle.png").stat().st_size > 1000
    assert 'format = "polyform-scenario"' in out


def test_the_docstring_examples_run(monkeypatch, tmp_path) -> None:
    monkeypatch.chdir(tmp_path)
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    globs = {"api": api, "io": io, "os": os}
    tests = [t for t in finder.find(api, globs=globs) if t.examples]
    assert len(tests) >= 20
    for t in tests:
        runner.run(t, out=lambda s: None)
    result = runner.summarize(verbose=False)
    assert result.failed == 0 and result.attempted > 50


def _public_functions() -> list[tuple[str, object]]:
    return [
        (name, obj)
        for name in api.__all__
        if inspect.isfunction(obj := getattr(api, name)) and obj.__module__ == api.__name__
    ]


def test_every_public_function_has_a_numpydoc_docstring() -> None:
    functions = _public_functions()
    assert len(functions) >= 18
    for name, func in functions:
        doc = inspect.getdoc(func) or ""
        params = [p for p in inspect.signature(func).parameters if not p.startswith("_")]
        needed = ["Returns\n-------", "Examples\n--------"]
        if params and name != "sweep_rows":  # sweep_rows takes sweep's, documented there
            needed.append("Parameters\n----------")
            documented = re.findall(r"^(\*{0,2}\w+)(?: :.*)?$", doc, re.M)
            for p in params:
                kind = inspect.signature(func).parameters[p].kind
                shown = {"VAR_KEYWORD": f"**{p}", "VAR_POSITIONAL": f"*{p}"}.get(kind.name, p)
                assert shown in documented, f"{name}: parameter {p} is not documented"
        for section in needed:
            assert section in doc, f"{name}: no {section.splitlines()[0]} section"
        assert ">>> " in doc, f"{name}: its Examples has no example"


def test_python_dash_m_is_the_command() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "polyform_gui", "--version"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0 and proc.stdout.strip() == f"polyform {__version__}"
