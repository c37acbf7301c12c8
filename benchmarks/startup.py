"""How fast the command line answers `--help` and refuses a bad input, against an eager
import of the whole pipeline (what the command line did before its imports were lazy).

Each case runs in a fresh interpreter (best of 5); the eager line imports the pipeline
first, then does the same thing, so the ratio is what the lazy imports save.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

EAGER = "import polyform_gui.core.simulation, polyform_gui.core.report; "


def best_of(code: str, n: int = 5) -> float:
    best = float("inf")
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], capture_output=True, check=False)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        bad = Path(d) / "bad.json"
        bad.write_text("{}")
        cases = {
            "polyform --help": "['--help']",
            "polyform run --seed x": "['run', '--seed', 'x']",
            "polyform run bad.json": f"['run', {str(bad)!r}]",
            "polyform run --set rate=0": "['run', '--set', 'lidar.rate_hz=0']",
        }
        print(f"{'command':28} {'lazy':>8} {'eager':>8} {'ratio':>6}")
        for name, argv in cases.items():
            call = (
                "import sys; from polyform_gui import cli\n"
                f"try:\n    sys.exit(cli.main({argv}))\nexcept SystemExit as e:\n"
                "    sys.exit(e.code)"
            )
            lazy = best_of(call)
            eager = best_of(EAGER + "\n" + call)
            print(f"{name:28} {lazy * 1e3:6.0f}ms {eager * 1e3:6.0f}ms {eager / lazy:5.1f}x")


if __name__ == "__main__":
    main()
