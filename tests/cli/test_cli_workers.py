"""A sweep's worker processes: they end with the sweep's process, and one that dies is one
line naming its trial, with the rows kept for --resume.

The sweeps run in a subprocess of their own session, so every process they start (the
pool's workers, multiprocessing's resource tracker) can be found by its session id.
"""

from __future__ import annotations

import csv
import io
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from polyform_gui import cli
from polyform_gui.core import experiments as ex

GRID = ["--robots", "3", "--spread", "150", "--method", "greedy", "--trials", "30"]
SWEEP = ["experiment", *GRID, "--batch", "1", "--quiet"]
CODE = "import sys; from polyform_gui.cli import main; sys.exit(main(sys.argv[1:]))"


def _session(sid: int) -> list[int]:
    """The live (not zombie) processes of session ``sid``."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="utf-8") as fh:
                stat = fh.read()
        except OSError:
            continue  # gone meanwhile
        fields = stat[stat.rindex(")") + 2 :].split()
        state, session = fields[0], int(fields[3])
        if session == sid and state != "Z":
            found.append(int(entry))
    return found


def _workers(pid: int) -> list[int]:
    """The pool's worker processes: children of ``pid`` that are not the resource tracker."""
    out = []
    for child in _session(pid):
        try:
            with open(f"/proc/{child}/stat", encoding="utf-8") as fh:
                stat = fh.read()
            with open(f"/proc/{child}/cmdline", "rb") as fh:
                cmdline = fh.read()
        except OSError:
            continue
        ppid = int(stat[stat.rindex(")") + 2 :].split()[1])
        if ppid == pid and b"resource_tracker" not in cmdline:
            out.append(child)
    return out


def _start(out: Path, *extra: str, rows: int = 3) -> subprocess.Popen[str]:
    """A two-worker sweep to ``out`` in a session of its own, once ``rows`` rows are in."""
    proc = subprocess.Popen(
        [sys.executable, "-c", CODE, *SWEEP, "--workers", "2", *extra, "--out", str(out)],
        start_new_session=True,
        stderr=subprocess.PIPE,
        text=True,
    )
    partial = out.with_name(out.name + ".partial")
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        ready = partial.exists() and partial.read_text().count("\n") > rows
        if ready and len(_workers(proc.pid)) == 2:
            return proc
        time.sleep(0.05)
    proc.kill()
    raise AssertionError(f"the sweep did not get going: {proc.communicate()[1]}")


def _gone_within(sid: int, seconds: float) -> list[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        left = _session(sid)
        if not left:
            return []
        time.sleep(0.05)
    return _session(sid)


@pytest.fixture(scope="module")
def full(tmp_path_factory) -> bytes:
    """The uninterrupted sweep's CSV."""
    out = tmp_path_factory.mktemp("full") / "full.csv"
    assert cli.main([*SWEEP, "--workers", "1", "--out", str(out)]) == 0
    return out.read_bytes()


def test_sigkill_of_the_main_process_leaves_no_process_of_the_sweep(tmp_path, full) -> None:
    out = tmp_path / "r.csv"
    proc = _start(out)
    before = _session(proc.pid)
    assert len(before) >= 3  # the sweep, its two workers (and the resource tracker)
    os.kill(proc.pid, signal.SIGKILL)  # no chance to tell the workers anything
    proc.wait()
    proc.stderr.close()
    left = _gone_within(proc.pid, 5.0)
    for pid in left:  # do not leave them to the next test
        os.kill(pid, signal.SIGKILL)
    assert left == [], f"still running 5 s after the sweep was killed: {left} of {before}"
    # ... and the rows it wrote are resumed to the uninterrupted sweep's bytes.
    assert cli.main([*SWEEP, "--workers", "1", "--resume", "--out", str(out)]) == 0
    assert out.read_bytes() == full


def test_a_worker_ends_once_its_parent_has_gone() -> None:
    """The watchdog itself: told that its parent is a process that is not its parent (as
    after the parent died and the worker was handed to another), it ends the process."""
    code = (
        "import threading, time\n"
        "from polyform_gui.core import experiments as ex\n"
        "threading.Thread(target=ex._watch_parent, args=(1,), daemon=True).start()\n"
        "time.sleep(30)\n"
        "raise SystemExit(3)\n"
    )
    if os.getppid() == 1:
        pytest.skip("this test runs as a child of init")
    started = time.monotonic()
    done = subprocess.run([sys.executable, "-c", code], timeout=60, check=False)
    assert done.returncode == 0  # os._exit(0) by the watchdog, not the SystemExit(3)
    assert time.monotonic() - started < 20


def test_a_killed_worker_is_one_line_naming_it_with_the_rows_kept(tmp_path, full) -> None:
    out = tmp_path / "r.csv"
    proc = _start(out)
    victim = _workers(proc.pid)[0]
    os.kill(victim, signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == cli.EXIT_FAILED, err
    assert err.count("\n") == 1 and "Traceback" not in err and "BrokenProcessPool" not in err
    # The kill lands inside a trial or, the trials being short, between two: the line
    # says which. (test_a_method_that_ends_its_worker_process_is_named ends a worker
    # surely inside a trial, and checks that the line names the trial.)
    during = re.search(
        rf"worker process {victim} was killed by SIGKILL while it ran trial (\d+) of "
        r"robots=3, spread=150\.0, method=greedy",
        err,
    )
    between = f"worker process {victim} was killed by SIGKILL between trials" in err
    assert during or between, err
    if during:
        assert 0 <= int(during.group(1)) < 30
    assert "--resume" in err and str(out) in err
    # The rows finished before it are in the CSV, and the resume finishes the sweep.
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert 0 < len(rows) < 30
    assert f"{len(rows)} of 30 rows are in {out}" in err
    assert not out.with_name("r.csv.partial").exists()
    assert _gone_within(proc.pid, 5.0) == []
    assert cli.main([*SWEEP, "--workers", "1", "--resume", "--out", str(out)]) == 0
    assert out.read_bytes() == full


def _plugin(site: Path, name: str, body: str) -> None:
    """An installed plugin method ``name`` (a module and its dist-info) under ``site``."""
    module = f"polyform_test_{name.replace('-', '_')}"
    (site / f"{module}.py").write_text(f"def method(cost):\n{body}\n", encoding="utf-8")
    info = site / f"{module}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        f"Metadata-Version: 2.1\nName: {module}\nVersion: 0.1\n", encoding="utf-8"
    )
    (info / "entry_points.txt").write_text(
        f"[polyform.methods]\n{name} = {module}:method\n", encoding="utf-8"
    )


def test_a_method_that_ends_its_worker_process_is_named(tmp_path, monkeypatch, capsys) -> None:
    """``os._exit`` in a plugin method ends the worker that runs it (nothing can catch
    it): one line naming the worker's exit code and the trial, not a traceback."""
    from polyform_gui.core import plugins

    site = tmp_path / "site"
    site.mkdir()
    _plugin(site, "quits", "    import os\n    os._exit(7)")
    monkeypatch.syspath_prepend(str(site))  # the spawned workers get sys.path too
    plugins.reload()
    try:
        out = tmp_path / "r.csv"
        argv = ["experiment", "--robots", "3", "--method", "quits", "--trials", "2"]
        code = cli.main([*argv, "--workers", "2", "--batch", "1", "--quiet", "--out", str(out)])
    finally:
        plugins.reload()
    err = capsys.readouterr().err
    assert code == cli.EXIT_FAILED
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "exited with code 7 while it ran trial " in err and "method=quits" in err
    assert "0 of 2 rows are in" in err and "--resume" in err


def test_a_trial_that_raises_is_one_line_naming_it(tmp_path, monkeypatch, capsys) -> None:
    """A trial that raises something that is not a result (a bug) stops the sweep with
    one line naming the trial, and the rows finished are kept (the inline executor runs
    each batch as it is submitted, so trial 3's is finished too)."""
    real = ex.run_trial

    def buggy(base, config, trial, seed):  # noqa: ANN001, ANN202
        if trial == 2:
            raise ZeroDivisionError("division by zero")
        return real(base, config, trial, seed)

    monkeypatch.setattr(ex, "run_trial", buggy)
    out = tmp_path / "r.csv"
    argv = ["experiment", "--robots", "3", "--method", "greedy", "--trials", "4"]
    code = cli.main([*argv, "--workers", "1", "--batch", "1", "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == cli.EXIT_FAILED and err.count("\n") == 1
    assert "trial 2 of robots=3, spread=200.0, method=greedy raised ZeroDivisionError" in err
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert [r["trial"] for r in rows] == ["0", "1", "3"]
    assert "3 of 4 rows are in" in err
