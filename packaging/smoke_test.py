"""Smoke test of the built artefacts (`make dist-test`; run `make dist` first).

    python packaging/smoke_test.py [--app PATH] [--skip-app] [--skip-wheel] [--keep]

1. The standalone app (``dist/polyform/polyform``, or ``--app PATH``, e.g. the
   ``polyform-gui`` script of a venv) starts offscreen with
   ``POLYFORM_QUIT_AFTER_FIRST_FRAME=1`` and exits 0; then it renders a screenshot of a
   sample scenario that ships inside the bundle.
2. The wheel (``dist/polyform_sim-*.whl``) installs into a fresh venv, outside the source tree;
   there ``sample_scenarios()`` finds the samples inside the installed package, ``polyform
   run`` runs each one, and ``polyform-gui --screenshot`` writes a PNG.

Every child gets a timeout, an offscreen Qt platform and a throwaway settings folder.
Exit code 0 when every check passed, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import venv
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DIST = ROOT / "dist"
APP_TIMEOUT = 120.0
PIP_TIMEOUT = 900.0
SAMPLES = ("crowded", "occlusion", "paper-five-followers", "paper-seven-followers")


class Failed(Exception):
    """A check that did not pass; the message says which and why."""


def _env(scratch: Path, **extra: str) -> dict[str, str]:
    env = dict(os.environ)
    for name in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "POLYFORM_QUIT_AFTER_FIRST_FRAME"):
        env.pop(name, None)
    config = scratch / "config"
    config.mkdir(parents=True, exist_ok=True)
    env.update(
        QT_QPA_PLATFORM="offscreen",
        XDG_CONFIG_HOME=str(config),  # QSettings writes here, not into the real home
        XDG_RUNTIME_DIR=str(scratch),
        **extra,
    )
    return env


def _run(
    cmd: list[str], env: dict[str, str], cwd: Path, timeout: float
) -> subprocess.CompletedProcess[str]:
    started = time.perf_counter()
    try:
        proc = subprocess.run(
            cmd, env=env, cwd=cwd, capture_output=True, text=True, timeout=timeout, check=False
        )
    except subprocess.TimeoutExpired:
        raise Failed(f"{Path(cmd[0]).name}: no exit within {timeout:.0f} s: {cmd}") from None
    took = time.perf_counter() - started
    print(f"    {Path(cmd[0]).name} {' '.join(cmd[1:])[:90]} -> {proc.returncode} ({took:.1f} s)")
    if proc.returncode != 0:
        tail = (proc.stdout + proc.stderr).strip().splitlines()[-15:]
        raise Failed(f"exit code {proc.returncode} from {cmd}:\n      " + "\n      ".join(tail))
    return proc


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from a PNG's header (no Qt needed)."""
    head = path.read_bytes()[:24]
    if len(head) < 24 or head[:8] != b"\x89PNG\r\n\x1a\n":
        raise Failed(f"{path} is not a PNG")
    return struct.unpack(">II", head[16:24])


def _check_screenshot(path: Path) -> None:
    if not path.is_file():
        raise Failed(f"no screenshot at {path}")
    w, h = png_size(path)
    if w < 200 or h < 200:
        raise Failed(f"screenshot {path} is only {w}x{h}")
    print(f"    screenshot {w}x{h}, {path.stat().st_size} bytes")


def check_frozen_resources(app: Path, scratch: Path, work: Path) -> Path:
    """The frozen app finds its samples and icon through importlib.resources, inside itself.

    Returns the path of a sample scenario in the bundle.
    """
    env = _env(scratch, POLYFORM_SELF_CHECK="1")
    info = json.loads(_run([str(app)], env, work, APP_TIMEOUT).stdout.strip().splitlines()[-1])
    paths = [Path(p) for _, p in info["samples"]]
    names = sorted(p.stem for p in paths)
    if names != sorted(SAMPLES):
        raise Failed(f"sample_scenarios() in the frozen app found {names}")
    outside = [p for p in paths if app.parent.resolve() not in p.resolve().parents]
    if outside:
        raise Failed(f"the frozen app read samples from outside its folder: {outside}")
    if not info["app_icon_loads"]:
        raise Failed(f"the frozen app cannot load its icon {info['app_icon']}")
    print(f"    frozen: {len(paths)} samples and the icon found inside {app.parent.name}/")
    return paths[names.index("occlusion")]


def check_app(app: Path, scratch: Path) -> None:
    """The executable starts, shows its window and quits with 0; it renders a sample."""
    if not app.is_file():
        raise Failed(f"no executable at {app} (run `make dist` first)")
    work = scratch / "app"
    work.mkdir()
    _run([str(app)], _env(scratch, POLYFORM_QUIT_AFTER_FIRST_FRAME="1"), work, APP_TIMEOUT)
    if (app.parent / "_internal").is_dir():
        sample = check_frozen_resources(app, scratch, work)
    else:  # e.g. --app .venv/bin/polyform-gui
        sample = ROOT / "resources" / "scenarios" / "occlusion.json"
    shot = work / "shot.png"
    cmd = [str(app), str(sample), "--screenshot", str(shot), "--size", "1200x800"]
    _run(cmd, _env(scratch), work, APP_TIMEOUT)
    _check_screenshot(shot)


def _newest_wheel() -> Path:
    wheels = sorted(DIST.glob("polyform_sim-*.whl"), key=lambda p: p.stat().st_mtime)
    if not wheels:
        raise Failed(f"no wheel in {DIST} (run `make dist` first)")
    return wheels[-1]


def check_wheel_contents(wheel: Path) -> None:
    """Every resource file is in the wheel, and nothing from the tests or benchmarks is."""
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
    source = ROOT / "resources"
    wanted = {
        "polyform_gui/resources/" + p.relative_to(source).as_posix()
        for p in source.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts
    }
    missing = sorted(wanted - names)
    if missing:
        raise Failed(f"{wheel.name} lacks resources: {missing}")
    stray = sorted(n for n in names if n.split("/")[0] in ("tests", "benchmarks", "packaging"))
    if stray:
        raise Failed(f"{wheel.name} carries files that are not the package: {stray[:5]}")
    print(f"    {wheel.name}: {len(names)} files, {len(wanted)} of them resources")


def check_wheel(scratch: Path) -> None:
    """The wheel installs into a fresh venv and works there, resources included."""
    wheel = _newest_wheel()
    check_wheel_contents(wheel)
    target = scratch / "venv"
    print(f"    fresh venv, installing {wheel.name}")
    venv.EnvBuilder(with_pip=True, clear=True).create(target)
    bindir = target / ("Scripts" if os.name == "nt" else "bin")
    python = bindir / "python"
    work = scratch / "wheel"
    work.mkdir()  # outside the source tree, so the repo's polyform_gui cannot be imported
    env = _env(scratch)
    pip = [str(python), "-m", "pip", "install", "--disable-pip-version-check", "--quiet"]
    _run([*pip, str(wheel)], env, work, PIP_TIMEOUT)

    probe = (
        "import json, polyform_gui; from polyform_gui.samples import sample_scenarios, "
        "resource_path; print(json.dumps({'package': polyform_gui.__file__, "
        "'samples': [(t, str(p)) for t, p in sample_scenarios()], "
        "'icon': str(resource_path('icon-16.png')), "
        "'desktop': str(resource_path('polyform.desktop'))}))"
    )
    info = json.loads(_run([str(python), "-c", probe], env, work, APP_TIMEOUT).stdout)
    package = Path(info["package"]).resolve()
    if ROOT in package.parents:
        raise Failed(f"the venv imported the source tree ({package}), not the wheel")
    samples = [Path(p) for _, p in info["samples"]]
    names = sorted(p.stem for p in samples)
    if names != sorted(SAMPLES):
        raise Failed(f"sample_scenarios() in the venv found {names}, expected {list(SAMPLES)}")
    for key in ("icon", "desktop"):
        if not Path(info[key]).is_file():
            raise Failed(f"resource {info[key]} is missing from the installed wheel")
    print(f"    {len(samples)} samples in the installed package: {', '.join(names)}")

    polyform = bindir / "polyform"
    for path in samples:
        _run([str(polyform), "run", str(path)], env, work, APP_TIMEOUT)
    gui = bindir / "polyform-gui"
    _run([str(gui)], _env(scratch, POLYFORM_QUIT_AFTER_FIRST_FRAME="1"), work, APP_TIMEOUT)
    shot = work / "out.png"
    _run([str(gui), "--screenshot", str(shot)], env, work, APP_TIMEOUT)
    _check_screenshot(shot)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    exe = "polyform.exe" if os.name == "nt" else "polyform"
    parser.add_argument(
        "--app",
        type=Path,
        default=DIST / "polyform" / exe,
        help="the executable to start (default: dist/polyform/polyform)",
    )
    parser.add_argument("--skip-app", action="store_true", help="skip the executable's check")
    parser.add_argument("--skip-wheel", action="store_true", help="skip the fresh-venv check")
    parser.add_argument("--keep", action="store_true", help="keep the scratch folder")
    args = parser.parse_args(argv)

    checks = []
    if not args.skip_app:
        checks.append((f"standalone app {args.app}", lambda s: check_app(args.app.resolve(), s)))
    if not args.skip_wheel:
        checks.append(("wheel in a fresh venv", check_wheel))
    scratch = Path(tempfile.mkdtemp(prefix="polyform-smoke-"))
    failures = 0
    try:
        for number, (title, check) in enumerate(checks):
            print(f"== {title}")
            started = time.perf_counter()
            sub = scratch / f"check-{number}"
            sub.mkdir()
            try:
                check(sub)
            except Failed as exc:
                failures += 1
                print(f"FAIL {title}: {exc}")
            else:
                print(f"ok   {title} ({time.perf_counter() - started:.1f} s)")
    finally:
        if args.keep:
            print(f"scratch folder kept: {scratch}")
        else:
            shutil.rmtree(scratch, ignore_errors=True)
    passed = len(checks) - failures
    print(f"{passed} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
