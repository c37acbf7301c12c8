"""Smoke test of the built artefacts (`make dist-test`; run `make dist` first).

    python packaging/smoke_test.py [--app FOLDER] [--skip-app] [--skip-wheel] [--keep]

What it expects comes from the source tree, not from lists written here: the samples are
the files in ``resources/scenarios``, the commands those of ``polyform --help`` as
``polyform_gui.cli.make_parser`` builds it, the version the one in ``pyproject.toml``.

1. The standalone app: on Linux the tarball ``dist/polyform-VERSION-linux-ARCH.tar.gz``,
   unpacked into a scratch folder (as a user would), elsewhere the folder
   ``dist/polyform`` (or ``--app FOLDER``). Both executables, ``polyform`` and
   ``polyform-gui``, share its one ``_internal`` folder; each says its version; every
   command of ``polyform`` answers ``--help``; ``polyform samples`` lists every sample and
   ``polyform run`` runs each; a small sweep runs on two worker processes and is
   summarised (``figure`` says that matplotlib is not in the app); the replays that
   resources/scans/README.txt gives run on the app's copies; ``render`` writes a PNG and
   ``animate`` a GIF, and an MP4 without ffmpeg is refused with what to install;
   the app finds its samples and icon inside itself, starts offscreen and quits after its
   first frame, and renders a screenshot; ``--install-desktop`` registers the entry,
   pointing at this ``polyform-gui``, and the icons. The first ``polyform run --random 5``
   and ``polyform-gui --screenshot`` under an empty HOME (no caches) are timed, with the
   machine's load at the time.
2. The wheel (``dist/polyform_sim-*.whl``) installs into a fresh venv, outside the source
   tree; there ``sample_scenarios()`` finds the samples inside the installed package,
   ``polyform run`` runs each one, and ``polyform-gui --screenshot`` writes a PNG.

Every child gets a timeout, an offscreen Qt platform and a throwaway settings folder.
Exit code 0 when every check passed, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import struct
import subprocess
import sys
import tarfile
import tempfile
import time
import tomllib
import venv
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DIST = ROOT / "dist"
APP_TIMEOUT = 120.0
PIP_TIMEOUT = 900.0
EXE_SUFFIX = ".exe" if os.name == "nt" else ""


def expected_version() -> str:
    """The version written in pyproject.toml."""
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    return str(tomllib.loads(text)["project"]["version"])


def expected_samples() -> list[str]:
    """The sample scenarios' names: the files in resources/scenarios."""
    return sorted(p.stem for p in (ROOT / "resources" / "scenarios").glob("*.json"))


def expected_commands() -> list[str]:
    """The commands of ``polyform``, from the parser the source tree builds."""
    sys.path.insert(0, str(ROOT))
    try:
        from polyform_gui.cli import make_parser
    finally:
        sys.path.remove(str(ROOT))
    parser = make_parser()
    for action in parser._actions:  # noqa: SLF001 - argparse keeps its subparsers only here
        if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
            return sorted(action.choices)
    raise Failed("polyform's parser has no commands")


def tarball_name(version: str) -> str:
    """The Linux tarball's file name (packaging/tarball.py writes it)."""
    return f"polyform-{version}-linux-{platform.machine()}.tar.gz"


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


def _check_picture(path: Path) -> None:
    if not path.is_file() or path.read_bytes()[:8] != b"\x89PNG\r\n\x1a\n":
        raise Failed(f"no PNG at {path}")


def _check_screenshot(path: Path) -> None:
    if not path.is_file():
        raise Failed(f"no screenshot at {path}")
    w, h = png_size(path)
    if w < 200 or h < 200:
        raise Failed(f"screenshot {path} is only {w}x{h}")
    print(f"    screenshot {w}x{h}, {path.stat().st_size} bytes")


def check_frozen_resources(gui: Path, scratch: Path, work: Path) -> Path:
    """The frozen app finds its samples and icon through importlib.resources, inside itself.

    Returns the path of a sample scenario in the bundle.
    """
    env = _env(scratch, POLYFORM_SELF_CHECK="1")
    info = json.loads(_run([str(gui)], env, work, APP_TIMEOUT).stdout.strip().splitlines()[-1])
    if info["command"] != "polyform-gui" or info["version"] != expected_version():
        raise Failed(f"{gui.name} says it is {info['command']} {info['version']}")
    paths = [Path(p) for _, p in info["samples"]]
    names = sorted(p.stem for p in paths)
    if names != expected_samples():
        raise Failed(f"sample_scenarios() in the frozen app found {names}")
    outside = [p for p in paths if gui.parent.resolve() not in p.resolve().parents]
    if outside:
        raise Failed(f"the frozen app read samples from outside its folder: {outside}")
    if not info["app_icon_loads"]:
        raise Failed(f"the frozen app cannot load its icon {info['app_icon']}")
    print(f"    frozen: {len(paths)} samples and the icon found inside {gui.parent.name}/")
    return paths[names.index("occlusion")] if "occlusion" in names else paths[0]


def unpack_tarball(scratch: Path) -> Path:
    """The Linux tarball, unpacked into ``scratch``; the app folder in it."""
    tarball = DIST / tarball_name(expected_version())
    if not tarball.is_file():
        raise Failed(f"no tarball {tarball} (run `make dist` first)")
    with tarfile.open(tarball) as tf:
        names = tf.getnames()
        for name in ("polyform/polyform", "polyform/polyform-gui", "polyform/polyform.desktop"):
            if name not in names:
                raise Failed(f"{tarball.name} lacks {name}")
        tf.extractall(scratch, filter="tar")
    print(f"    {tarball.name}: {tarball.stat().st_size / 1e6:.1f} MB, {len(names)} entries")
    return scratch / "polyform"


def check_commands(cli: Path, scratch: Path, work: Path) -> None:
    """``polyform``: its version, every command's --help, samples, run, a sweep, pictures."""
    env = _env(scratch)
    version = _run([str(cli), "--version"], env, work, APP_TIMEOUT).stdout.strip()
    if version != f"polyform {expected_version()}":
        raise Failed(f"polyform --version says {version!r}")
    usage = _run([str(cli), "--help"], env, work, APP_TIMEOUT).stdout
    commands = expected_commands()
    missing = [c for c in commands if c not in usage]
    if missing:
        raise Failed(f"polyform --help does not list {missing}")
    for command in commands:
        _run([str(cli), command, "--help"], env, work, APP_TIMEOUT)
    listed = _run([str(cli), "samples"], env, work, APP_TIMEOUT).stdout
    unlisted = [name for name in expected_samples() if name not in listed]
    if unlisted:
        raise Failed(f"polyform samples does not list {unlisted}")
    copied = work / "samples"
    _run([str(cli), "samples", "--copy", str(copied)], env, work, APP_TIMEOUT)
    names = sorted(p.stem for p in copied.glob("*.json"))
    if names != expected_samples():
        raise Failed(f"polyform samples --copy wrote {names}")
    for name in names:
        report = work / f"{name}.report.json"
        _run([str(cli), "run", str(copied / f"{name}.json"), "--json", str(report)], env, work,
             APP_TIMEOUT)  # fmt: skip
        if "metrics" not in json.loads(report.read_text(encoding="utf-8")):
            raise Failed(f"polyform run {name}: its report has no metrics")
    print(f"    {len(commands)} commands answer --help; {len(names)} samples run")

    rows = work / "sweep.csv"
    sweep = [str(cli), "experiment", "--robots", "3-4", "--trials", "2", "--workers", "2"]
    _run([*sweep, "--out", str(rows)], env, work, APP_TIMEOUT)
    lines = rows.read_text(encoding="utf-8").strip().splitlines()
    if len(lines) < 5:  # a header and 2 robot counts x 2 trials
        raise Failed(f"the sweep wrote {len(lines)} lines to {rows.name}")
    _run([str(cli), "summary", str(rows)], env, work, APP_TIMEOUT)
    # matplotlib is left out of the app (packaging/polyform.spec): figure says so, and how
    # to get it, and writes nothing.
    figure = work / "sweep.png"
    proc = subprocess.run(
        [str(cli), "figure", str(rows), "--out", str(figure)], env=env, cwd=work,
        capture_output=True, text=True, timeout=APP_TIMEOUT, check=False,
    )  # fmt: skip
    if proc.returncode != 2 or "pip install matplotlib" not in proc.stderr or figure.exists():
        raise Failed(f"figure in the app: exit {proc.returncode}, {proc.stderr.strip()!r}")
    arena = work / "arena.png"
    _run([str(cli), "render", "--phase", "plan", "--out", str(arena)], env, work, APP_TIMEOUT)
    _check_picture(arena)
    gif = work / "sweep.gif"
    cmd = [str(cli), "animate", "--phase", "scan", "--fps", "4", "--size", "200x200"]
    _run([*cmd, "--out", str(gif)], env, work, APP_TIMEOUT)
    if gif.read_bytes()[:6] not in (b"GIF87a", b"GIF89a"):
        raise Failed(f"{gif.name} is not a GIF")
    check_mp4(cli, cmd, scratch, work)


def expected_replays() -> list[list[str]]:
    """The ``polyform replay`` commands that resources/scans/README.txt gives for the
    shipped scan samples, as argument lists (after ``polyform``), relative to that folder."""
    readme = ROOT / "resources" / "scans" / "README.txt"
    if not readme.is_file():
        return []
    lines = readme.read_text(encoding="utf-8").splitlines()
    return [ln.split()[1:] for ln in lines if ln.strip().startswith("polyform replay ")]


def check_replays(cli: Path, folder: Path, scratch: Path, work: Path) -> None:
    """Each replay command of the shipped scan samples, on the copies inside the app."""
    scans = folder / "_internal" / "polyform_gui" / "resources" / "scans"
    commands = expected_replays()
    for args in commands:
        argv = []
        for arg in args:  # the README's globs, as a shell would expand them
            if any(ch in arg for ch in "*?["):
                argv += sorted(str(p.relative_to(scans)) for p in scans.glob(arg))
            else:
                argv.append(arg)
        report = work / "replay.json"
        _run([str(cli), *argv, "--json", str(report)], _env(scratch), scans, APP_TIMEOUT)
        if not json.loads(report.read_text(encoding="utf-8")):
            raise Failed(f"polyform {' '.join(args)}: an empty report")
    print(f"    {len(commands)} replays of the shipped scan samples")


def check_mp4(cli: Path, cmd: list[str], scratch: Path, work: Path) -> None:
    """The bundle carries no ffmpeg: without one on PATH an MP4 is refused before the run,
    naming what to install; with the system's (when this machine has one) it is written."""
    mp4 = work / "run.mp4"
    bare = work / "no-ffmpeg"
    bare.mkdir()
    env = _env(scratch, PATH=str(bare))
    env.pop("POLYFORM_FFMPEG", None)
    proc = subprocess.run(
        [*cmd, "--out", str(mp4)], env=env, cwd=work, capture_output=True, text=True,
        timeout=APP_TIMEOUT, check=False,
    )  # fmt: skip
    if proc.returncode != 2 or "install ffmpeg" not in proc.stderr or mp4.exists():
        raise Failed(f"an MP4 without ffmpeg: exit {proc.returncode}, {proc.stderr.strip()!r}")
    print(f"    without ffmpeg: {proc.stderr.strip()[:100]}...")
    system = shutil.which("ffmpeg")
    if system is None:
        print("    (no ffmpeg on this machine: the MP4 through the system's is not tried)")
        return
    _run([*cmd, "--out", str(mp4)], _env(scratch), work, APP_TIMEOUT)
    head = mp4.read_bytes()[:12]
    if head[4:8] != b"ftyp":
        raise Failed(f"{mp4.name} from {system} is not an MP4")
    print(f"    MP4 through {system}: {mp4.stat().st_size} bytes")


def check_desktop(gui: Path, scratch: Path, work: Path) -> None:
    """``polyform-gui --install-desktop`` registers this bundle's polyform-gui and icons."""
    data = scratch / "data"
    _run([str(gui), "--install-desktop"], _env(scratch, XDG_DATA_HOME=str(data)), work,
         APP_TIMEOUT)  # fmt: skip
    entry = (data / "applications" / "polyform.desktop").read_text(encoding="utf-8")
    execs = [line for line in entry.splitlines() if line.startswith("Exec=")]
    if len(execs) != 1 or str(gui) not in execs[0]:
        raise Failed(f"the desktop entry starts {execs}, not {gui}")
    icons = sorted((data / "icons" / "hicolor").rglob("polyform.*"))
    shipped = sorted((ROOT / "resources").glob("icon*.*"))
    if len(icons) != len(shipped):
        raise Failed(f"--install-desktop wrote {len(icons)} icons for {len(shipped)} shipped")
    print(f"    desktop entry: {execs[0]}; {len(icons)} icons")


def load_average() -> str:
    try:
        one, five, _ = os.getloadavg()
    except OSError:  # Windows
        return "load average unknown"
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def check_first_start(cli: Path, gui: Path, scratch: Path) -> None:
    """The first run and picture of a new user account: an empty HOME, no caches, timed."""
    home = scratch / "home"
    home.mkdir()
    env = _env(scratch, HOME=str(home), USERPROFILE=str(home))
    for name in ("XDG_CONFIG_HOME", "XDG_CACHE_HOME", "XDG_DATA_HOME", "MPLCONFIGDIR"):
        env.pop(name, None)
    work = home / "work"
    work.mkdir()
    times = {}
    for label, cmd in (
        ("polyform run --random 5", [str(cli), "run", "--random", "5"]),
        ("polyform-gui --screenshot", [str(gui), "--screenshot", str(work / "first.png")]),
    ):
        started = time.perf_counter()
        _run(cmd, env, work, APP_TIMEOUT)
        times[label] = time.perf_counter() - started
    _check_picture(work / "first.png")
    said = "; ".join(f"{label}: {took:.1f} s" for label, took in times.items())
    print(f"    first start, empty HOME: {said} ({load_average()})")


def check_app(folder: Path, scratch: Path) -> None:
    """Both executables of the one folder work, as a user would call them."""
    if sys.platform.startswith("linux") and folder == DIST / "polyform":
        folder = unpack_tarball(scratch / "unpacked")
    cli, gui = folder / f"polyform{EXE_SUFFIX}", folder / f"polyform-gui{EXE_SUFFIX}"
    for exe in (cli, gui):
        if not exe.is_file():
            raise Failed(f"no executable at {exe} (run `make dist` first)")
    internal = [p.name for p in folder.iterdir() if p.is_dir()]
    if internal != ["_internal"]:
        raise Failed(f"{folder.name}/ holds the folders {internal}, not one _internal")
    work = scratch / "app"
    work.mkdir()
    check_first_start(cli, gui, scratch)
    gui_version = _run([str(gui), "--version"], _env(scratch), work, APP_TIMEOUT).stdout.strip()
    if gui_version != f"polyform-gui {expected_version()}":
        raise Failed(f"polyform-gui --version says {gui_version!r}")
    check_commands(cli, scratch, work)
    check_replays(cli, folder, scratch, work)
    _run([str(gui)], _env(scratch, POLYFORM_QUIT_AFTER_FIRST_FRAME="1"), work, APP_TIMEOUT)
    sample = check_frozen_resources(gui, scratch, work)
    shot = work / "shot.png"
    cmd = [str(gui), str(sample), "--screenshot", str(shot), "--size", "1200x800"]
    _run(cmd, _env(scratch), work, APP_TIMEOUT)
    _check_screenshot(shot)
    if sys.platform.startswith("linux"):
        check_desktop(gui, scratch, work)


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
    if names != expected_samples():
        raise Failed(f"sample_scenarios() in the venv found {names}, expected {expected_samples()}")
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
    parser.add_argument(
        "--app",
        type=Path,
        default=DIST / "polyform",
        help="the app's folder (default: dist/polyform, on Linux through its tarball)",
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
