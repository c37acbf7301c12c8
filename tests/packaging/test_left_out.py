"""What the standalone app leaves out (packaging/polyform.spec) is said, not a traceback:
``polyform figure`` without matplotlib names what to install and writes nothing."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from polyform_gui import cli


def test_figure_without_matplotlib_says_what_to_install(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    rows = tmp_path / "rows.csv"
    assert cli.main(["experiment", "--robots", "3", "--trials", "1", "--workers", "1",
                     "--executor", "inline", "--out", str(rows), "--quiet"]) == 0  # fmt: skip
    capsys.readouterr()
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name.split(".")[0] == "matplotlib" else real(name, *a),
    )
    out = tmp_path / "fig.png"
    assert cli.main(["figure", str(rows), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "matplotlib" in err and "pip install matplotlib" in err
    assert not out.exists()
