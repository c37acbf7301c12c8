"""The same scenario and seed give the same bytes whichever code paths numpy picks.

numpy dispatches sin, cos, arctan2, arcsin, hypot, exp … to vectorised code of its own
where the CPU has AVX-512, and these differ from the C library's in the last bits. The
engine decides with the C library's (`core.libm`, the compiled modules), so a sweep run
with those numpy paths switched off (``NPY_DISABLE_CPU_FEATURES``) must write the same
bytes as one run with them on. On a CPU without AVX-512 both runs take the same paths
and the test still checks that two processes agree.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

OFF = "X86_V4 AVX512_ICL AVX512_SPR"


def _polyform(args: list[str], env_extra: dict[str, str]) -> None:
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    env.update(env_extra)
    code = "import sys; from polyform_gui.cli import main; sys.exit(main(sys.argv[1:]))"
    done = subprocess.run(
        [sys.executable, "-c", code, *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]


@pytest.mark.slow
def test_a_sweep_gives_the_same_bytes_with_numpys_avx512_paths_off(tmp_path: Path) -> None:
    outs = []
    for k, extra in enumerate(({}, {"NPY_DISABLE_CPU_FEATURES": OFF})):
        out = tmp_path / f"sweep{k}.csv"
        _polyform(
            [
                "experiment", "--robots", "7,10", "--spread", "150,200",
                "--method", "least-power,minimum-time", "--trials", "2", "--seed", "5",
                "--executor", "inline", "--quiet", "--out", str(out),
            ],
            extra,
        )  # fmt: skip
        outs.append(out.read_bytes())
    assert outs[0].count(b"\n") == 1 + 2 * 2 * 2 * 2  # the header and every row
    assert outs[0] == outs[1]


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["cooperative", "leader"])
def test_a_run_report_gives_the_same_bytes_with_numpys_avx512_paths_off(
    tmp_path: Path, mode: str
) -> None:
    reports = []
    for k, extra in enumerate(({}, {"NPY_DISABLE_CPU_FEATURES": OFF})):
        out = tmp_path / f"run{k}"
        _polyform(
            [
                "run", "--random", "12", "--spread", "200", "--seed", "11",
                "--set", f"localization.mode={mode}", "--obstacles", "2",
                "--json", str(out.with_suffix(".json")),
                "--trajectory", str(out.with_suffix(".csv")),
            ],
            extra,
        )  # fmt: skip
        reports.append(out.with_suffix(".json").read_bytes() + out.with_suffix(".csv").read_bytes())
    assert reports[0] == reports[1]
