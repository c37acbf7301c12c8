"""The command line's boundary: --set before --random, outputs in place, provenance."""

from __future__ import annotations

import json

from polyform_gui import cli
from polyform_gui.core import results

QUICK = ["--set", "motion.time_limit=2"]


def test_set_applies_before_random_lays_robots_out(tmp_path) -> None:
    out = tmp_path / "r.json"
    argv = ["run", "--random", "30", "--spread", "1500", "--set", "arena.width=2000"]
    argv += ["--set", "arena.height=2000", *QUICK, "--solver", "exact", "--json", str(out)]
    assert cli.main(argv) == 0
    sc = json.loads(out.read_text())["scenario"]
    xs = [f["x"] for f in sc["followers"]]
    assert sc["arena"]["width"] == 2000.0 and max(xs) - min(xs) > 500


def test_trajectory_to_dev_stdout_is_printed(capfd) -> None:
    assert cli.main(["run", *QUICK, "--trajectory", "/dev/stdout"]) == 0
    out = capfd.readouterr().out
    assert out.startswith("t,robot,x,y,theta\n") and "followers:" not in out


def test_a_sweep_writes_its_provenance_and_resumes_a_larger_one(tmp_path, capsys) -> None:
    out = tmp_path / "g.csv"
    small = ["experiment", "--robots", "2", "--method", "greedy", "--seed", "4"]
    small += ["--workers", "1", "--out", str(out)]
    assert cli.main([*small, "--trials", "2", "--quiet"]) == 0
    prov = json.loads(results.provenance_path(out).read_text())
    assert prov["seed"] == 4 and prov["trials"] == 2 and prov["rows"] == 2
    assert list(prov["grid"]) == ["robots", "spread", "method"]
    assert prov["program"].startswith("polyform ") and len(prov["base_sha256"]) == 64
    first = out.read_text()
    # Three trials: the two rows are kept, one is run.
    assert cli.main([*small, "--trials", "3", "--resume"]) == 0
    assert "(1 run in" in capsys.readouterr().err
    text = out.read_text()
    assert text.startswith(first) and len(text.splitlines()) == 4
    assert results.read(out).provenance["trials"] == 3
    leftovers = sorted(p.name for p in tmp_path.iterdir())
    assert leftovers == ["g.csv", "g.csv.provenance.json"]  # no .partial, no .lock


def _modules_after(argv: list[str]) -> tuple[int, set[str], str]:
    """Run the command line on ``argv`` in a fresh interpreter: its exit code, the top-level
    packages and pipeline modules it loaded, its stderr."""
    import subprocess
    import sys

    code = (
        "import sys\nfrom polyform_gui import cli\n"
        f"try:\n    rc = cli.main({argv!r})\nexcept SystemExit as e:\n    rc = e.code\n"
        "mods = {m.split('.')[0] for m in sys.modules}\n"
        "mods |= {m for m in sys.modules if m.startswith('polyform_gui.core.')}\n"
        "print(rc)\nprint(' '.join(sorted(mods)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    rc, mods = out.stdout.strip().splitlines()[-2:]
    return int(rc), set(mods.split()), out.stderr


def test_help_and_refused_input_answer_before_the_heavy_imports() -> None:
    rc, mods, _ = _modules_after(["--help"])
    assert rc == 0 and "numpy" not in mods and "scipy" not in mods
    # a refused field of a scenario needs the scenario's checks, not scipy or the pipeline
    rc, mods, err = _modules_after(["run", "--set", "lidar.rate_hz=0"])
    assert rc == 2 and "lidar.rate_hz" in err
    assert "scipy" not in mods and "numba" not in mods
    assert "polyform_gui.core.simulation" not in mods
    # an unknown method is checked against the installed plugins too, and still refused
    rc, mods, err = _modules_after(["run", "--set", "method=no-such-method"])
    assert rc == 2 and "method" in err and "no-such-method" in err


def test_devices_named_twice_are_no_collision(tmp_path, capfd) -> None:
    # /dev/null as log and report, and the report on standard output beside a log on
    # standard error: written in place, never replaced, so not "the same file as"
    argv = ["--log-file", "/dev/null", "run", *QUICK, "--json", "/dev/null"]
    assert cli.main(argv) == 0
    capfd.readouterr()  # the run's summary line
    assert cli.main(["--log-file", "/dev/stderr", "run", *QUICK, "--json", "/dev/stdout"]) == 0
    out, err = capfd.readouterr()
    assert json.loads(out)["scenario"]["seed"] == 0 and "polyform" in err


def test_a_symlink_to_the_scenario_is_the_scenario(tmp_path, capsys) -> None:
    scen = tmp_path / "s.json"
    assert cli.main(["samples", "--copy", str(tmp_path / "samples")]) == 0
    scen.write_bytes((tmp_path / "samples" / "crowded.json").read_bytes())
    (tmp_path / "link.json").symlink_to(scen)
    before = scen.read_bytes()
    capsys.readouterr()
    assert cli.main(["run", str(scen), "--json", str(tmp_path / "link.json")]) == 2
    assert "the same file as SCENARIO" in capsys.readouterr().err
    assert scen.read_bytes() == before
