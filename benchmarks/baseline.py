"""Another revision of the project, checked out and built beside this one, for the
benchmarks that measure this code against the code before it in the same run.

    with baseline.tree("bd062ae") as tree:
        seconds = baseline.run_in(tree, "import polyform_gui; ...")

`tree` makes a detached git worktree of the revision in a temporary folder, builds its
extension modules in place if it has any, and removes it afterwards. `run_in` runs Python
code in a fresh interpreter (this one's, with its packages) that imports ``polyform_gui``
from that tree, and returns what the code printed as JSON.

``LAST_JIT_ENGINE`` is the last revision whose engine was compiled on first use by numba
(its kernels need ``pip install numba``; they compile once into numba's cache inside the
temporary tree, before anything is timed).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

LAST_JIT_ENGINE = "bd062ae"
ROOT = Path(__file__).resolve().parent.parent


@contextmanager
def tree(rev: str) -> Iterator[Path]:
    """A built checkout of ``rev`` in a temporary folder, for the ``with`` block."""
    with tempfile.TemporaryDirectory(prefix="polyform-baseline-") as tmp:
        where = Path(tmp) / "tree"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet", str(where), rev],
            check=True,
        )
        try:
            if any(where.joinpath("polyform_gui").rglob("*.pyx")):
                subprocess.run(
                    [sys.executable, "setup.py", "-q", "build_ext", "--inplace"],
                    cwd=where,
                    check=True,
                    capture_output=True,
                )
            yield where
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(where)],
                check=False,
            )


def run_in(where: Path, code: str, timeout: float = 3600.0) -> object:
    """Run ``code`` with ``polyform_gui`` imported from ``where``; its last printed line,
    parsed as JSON."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(where), str(where / "benchmarks")]))
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=where,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )
    if done.returncode != 0:
        raise RuntimeError(f"the baseline failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def imports_from(where: Path) -> str:
    """Where ``polyform_gui`` is imported from under `run_in` (a check that the
    baseline, not this tree, is measured)."""
    return str(run_in(where, "import json, polyform_gui; print(json.dumps(polyform_gui.__file__))"))
