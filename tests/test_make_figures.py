"""docs/fig10/make_figures.py: sweeps, plots and the manual's tables in one command (tiny run)."""

from __future__ import annotations

import csv
import importlib.util
import io
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _script():
    spec = importlib.util.spec_from_file_location(
        "make_figures", ROOT / "docs/fig10/make_figures.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_one_tiny_regeneration_fills_the_page_between_its_markers(tmp_path) -> None:
    mf = _script()
    page = tmp_path / "results.md"
    page.write_text(f"intro\n{mf.BEGIN}\nold tables\n{mf.END}\nrest\n", encoding="utf-8")
    out = tmp_path / "fig10"
    argv = ["--trials", "1", "--presets", "fig10a", "--profiles", "paper", "--workers", "1"]
    assert mf.main([*argv, "--out", str(out), "--page", str(page)]) == 0
    text = (out / "paper" / "fig10a.csv").read_text(encoding="utf-8")
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == 9  # 3 spreads x 3 methods x 1 trial
    assert (out / "paper" / "fig10a.png").stat().st_size > 1000
    text = page.read_text(encoding="utf-8")
    assert text.startswith("intro\n") and text.endswith(f"{mf.END}\nrest\n")
    assert "old tables" not in text
    assert "Profile `paper`: estimator paper, range noise 0.0" in text
    assert "![Fig. 10(a): five followers, spreads 100, 150, 200](fig10/paper/fig10a.png)" in text
    assert "| least-power | 3 |" in text and "| least-power vs minimum-time | 3 |" in text
