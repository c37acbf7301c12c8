"""Standard output and the log file, as coreutils treat them: output that cannot be
written is said once ("polyform: write error: REASON", exit code 1), a reader that left
(a broken pipe) ends the command quietly (141, as a shell sees SIGPIPE), and a log file
that cannot be written is refused before the run (exit code 2).

Each case runs `polyform` in a subprocess, since it is about the real descriptors.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

CODE = "import sys; from polyform_gui.cli import main; sys.exit(main(sys.argv[1:]))"
QUICK = ["--set", "motion.time_limit=1"]


def _polyform(argv: list[str], stdout: object = None, **kw: object) -> tuple[int, str]:
    done = subprocess.run(
        [sys.executable, "-c", CODE, *argv],
        stdout=stdout,
        stderr=subprocess.PIPE,
        text=True,
        timeout=300,
        check=False,
        **kw,
    )
    return done.returncode, done.stderr


def _closed_stdout() -> None:
    os.close(1)


@pytest.fixture
def full():
    with open("/dev/full", "w") as fh:
        yield fh


@pytest.mark.parametrize(
    "argv",
    [
        ["--version"],
        ["--help"],
        ["run", "--help"],
        ["experiment", "--help"],
        ["samples"],
        ["run", *QUICK],
        ["run", *QUICK, "--json", "-"],
        ["run", *QUICK, "--trajectory", "/dev/stdout"],
    ],
    ids=lambda a: " ".join(a),
)
def test_a_full_stdout_is_one_write_error(full, argv) -> None:
    code, err = _polyform(argv, stdout=full)
    assert code == 1, err
    assert err == "polyform: write error: No space left on device\n"


@pytest.mark.parametrize(
    "argv",
    [["--version"], ["run", "--help"], ["samples"], ["run", "--json", "-", *QUICK]],
    ids=lambda a: " ".join(a),
)
def test_a_closed_stdout_is_one_write_error(argv) -> None:
    code, err = _polyform(argv, preexec_fn=_closed_stdout)
    assert code == 1, err
    assert err == "polyform: write error: Bad file descriptor\n"


def test_a_closed_stdout_is_refused_before_the_run(tmp_path) -> None:
    """--json - with no standard output: refused before the scenario runs (no --followers
    file is written)."""
    argv = ["run", "--json", "-", "--followers", str(tmp_path / "f.csv")]
    code, err = _polyform(argv, preexec_fn=_closed_stdout)
    assert code == 1 and err == "polyform: write error: Bad file descriptor\n"
    assert list(tmp_path.iterdir()) == []


def test_commands_that_write_nothing_to_stdout_do_not_need_it(tmp_path) -> None:
    out = tmp_path / "r.csv"
    argv = ["experiment", "--robots", "2", "--method", "greedy", "--trials", "1", "--quiet"]
    code, err = _polyform([*argv, "--workers", "1", "--out", str(out)], preexec_fn=_closed_stdout)
    assert code == 0 and err == "" and out.stat().st_size > 0


def test_a_reader_that_leaves_ends_the_command_quietly(tmp_path) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-c", CODE, "run", "--help"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    proc.stdout.close()  # as `| head -c0` would
    with proc.stderr:
        err = proc.stderr.read()
    assert proc.wait(timeout=60) == 141
    assert err == ""


@pytest.mark.parametrize(
    ("path", "said"),
    [
        ("/dev/full", "--log-file: cannot write /dev/full: No space left on device"),
        ("{dir}", "it is a folder"),
        ("{dir}/no/such/run.log", "No such file or directory"),
    ],
)
def test_a_log_file_that_cannot_be_written_is_refused_before_the_run(tmp_path, path, said) -> None:
    log = path.replace("{dir}", str(tmp_path))
    out = tmp_path / "r.json"
    code, err = _polyform(["-v", "--log-file", log, "run", *QUICK, "--json", str(out)])
    assert code == 2, err
    assert err.count("\n") == 1 and said in err and "Logging error" not in err
    assert not out.exists()


def test_a_log_file_gets_every_line(tmp_path) -> None:
    log = tmp_path / "run.log"
    code, err = _polyform(["--log-file", str(log), "run", *QUICK, "--json", str(tmp_path / "r")])
    assert code == 0 and err == ""
    lines = log.read_text().splitlines()
    assert "DEBUG polyform: polyform " in lines[0] and "--log-file" in lines[0]
    assert any("INFO polyform: scenario" in line for line in lines)


def test_a_full_stderr_does_not_change_the_exit_code(tmp_path, full) -> None:
    done = subprocess.run(
        [sys.executable, "-c", CODE, "run", "--seed", "x"], stderr=full, timeout=60, check=False
    )
    assert done.returncode == 2
    out = tmp_path / "r.json"
    done = subprocess.run(
        [sys.executable, "-c", CODE, "-v", "run", *QUICK, "--json", str(out)],
        stderr=full,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0 and out.stat().st_size > 0
