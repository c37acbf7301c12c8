"""The desktop application: ``polyform-gui [SCENARIO.json] [--screenshot PNG] ...``.

With ``--screenshot`` the window is shown, the scenario is simulated, the chosen phase and
time are put on screen, the window is rendered to the PNG and the program exits (0 on
success). ``POLYFORM_QUIT_AFTER_FIRST_FRAME=1`` quits with 0 as soon as the window has
been shown (a smoke test for packaged builds). ``--version`` and ``--install-desktop``
need no display (Qt is not even imported).
"""

from __future__ import annotations

import argparse
import os
import sys
import typing
from importlib import resources
from pathlib import Path

ORGANISATION = "Polyform"
APPLICATION = "Polyform"
PHASE_CHOICES = ("scan", "localise", "assign", "plan", "execute")


def set_application_names() -> None:
    """The names `QSettings` files its values under (set once, before any settings use)."""
    from PySide6.QtCore import QCoreApplication

    QCoreApplication.setOrganizationName(ORGANISATION)
    QCoreApplication.setOrganizationDomain("polyform.invalid")
    QCoreApplication.setApplicationName(APPLICATION)


def icon_path() -> str:
    """The application icon's file, looked up by name among the package resources."""
    return str(resources.files("polyform_gui.resources").joinpath("icon.svg"))


#: Screenshot sizes allowed, in pixels per side (larger ones exhaust the image memory).
SIZE_RANGE = (200, 8192)


def _size(text: str) -> tuple[int, int]:
    w, sep, h = text.strip().lower().partition("x")
    lo, hi = SIZE_RANGE
    if not (sep and w.isdigit() and h.isdigit() and len(w) <= 6 and len(h) <= 6):
        raise argparse.ArgumentTypeError(f"{text[:40]!r} is not WIDTHxHEIGHT, e.g. 1600x1000")
    size = int(w), int(h)
    if not all(lo <= v <= hi for v in size):
        raise argparse.ArgumentTypeError(f"each side must be in {lo}..{hi} pixels (got {text})")
    return size


def _time(text: str) -> float:
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text[:40]!r} is not a number") from None
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0 (got {text[:40]})")
    return value


def _robot(text: str) -> int:
    """A robot number: 0 (the leader) or a follower's 1, 2, ... (the scenario's count is
    checked once it is loaded)."""
    t = text.strip()
    if not (t.isdigit() and len(t) <= 6):
        raise argparse.ArgumentTypeError(
            f"{text[:40]!r} is not a robot number: 0 (the leader) or 1, 2, ... (F1, F2, ...)"
        )
    return int(t)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> typing.NoReturn:
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())}\n")


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The ``polyform-gui`` command line, ``argv`` without the program's name. A bad
    argument exits with status 2 and a one-line message."""
    from polyform_gui import __version__
    from polyform_gui.cli import add_logging_options

    parser = _Parser(
        prog="polyform-gui",
        description="Leader-follower static polygon formation simulator.",
    )
    parser.add_argument("--version", action="version", version=f"polyform-gui {__version__}")
    parser.add_argument(
        "--install-desktop",
        action="store_true",
        help="install the menu entry, icons and scenario file type for this user "
        "($XDG_DATA_HOME, default ~/.local/share) and exit",
    )
    add_logging_options(parser)
    parser.add_argument(
        "scenario", nargs="?", help="a scenario JSON, TOML or YAML file (default: built-in)"
    )
    parser.add_argument(
        "--screenshot", metavar="PNG", help="simulate, render the window to PNG and exit"
    )
    parser.add_argument(
        "--phase",
        choices=PHASE_CHOICES,
        default="execute",
        help="the phase the screenshot shows (default: execute)",
    )
    parser.add_argument(
        "--time",
        type=_time,
        default=None,
        metavar="T",
        help="execute: seconds into the motion (default: the end); "
        "scan: the share of the sweep revealed, 0..1 (default: 1)",
    )
    parser.add_argument(
        "--compare", action="store_true", help="run every method first (Compare methods)"
    )
    parser.add_argument(
        "--raise",
        dest="raise_docks",
        action="append",
        default=[],
        metavar="DOCK",
        help="bring a dock to the front for the screenshot: layers, matrices, metrics, ... "
        "(repeatable)",
    )
    parser.add_argument(
        "--select",
        type=_robot,
        metavar="ROBOT",
        help="select robot ROBOT (1 = F1) for the screenshot",
    )
    parser.add_argument(
        "--fit", action="store_true", help="zoom the arena to the robots for the screenshot"
    )
    parser.add_argument(
        "--size",
        type=_size,
        default=(1600, 1000),
        metavar="WxH",
        help="window size for the screenshot (default: 1600x1000)",
    )
    return parser.parse_args(argv)


def _configure_pyqtgraph() -> None:
    import pyqtgraph as pg

    pg.setConfigOptions(antialias=True, background="w", foreground="k")


def main(argv: list[str] | None = None) -> int:
    """Run the application; returns the exit code."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    from polyform_gui.cli import CliError, check_collisions, configure_logging

    try:
        check_collisions(args)
        configure_logging(args.verbose, args.log_file)
    except CliError as exc:
        print(f"polyform-gui: error: {exc}", file=sys.stderr)
        return 2
    if args.install_desktop:
        from polyform_gui.desktop import install_desktop

        try:
            written = install_desktop()
        except OSError as exc:
            from polyform_gui.desktop import data_home

            where = data_home()
            source = "$XDG_DATA_HOME" if os.environ.get("XDG_DATA_HOME") else "the default"
            print(
                f"polyform-gui: error: --install-desktop: cannot write under {where} "
                f"({source}): {exc.strerror or exc}"
                + (f" ({exc.filename})" if exc.filename else ""),
                file=sys.stderr,
            )
            return 1
        for path in written:
            print(path)
        return 0
    batch = args.screenshot is not None or os.environ.get("POLYFORM_QUIT_AFTER_FIRST_FRAME") == "1"
    if batch:
        # Non-interactive: a scenario that cannot be opened, or a picture that cannot be
        # written, ends the program with one line and exit code 2, before any window.
        problem = _check_batch_inputs(args)
        if problem:
            print(f"polyform-gui: error: {problem}", file=sys.stderr)
            return 2
    from PySide6 import QtGui, QtWidgets

    app = QtWidgets.QApplication.instance()
    if app is None:
        app = QtWidgets.QApplication(sys.argv[:1])
    set_application_names()
    app.setWindowIcon(QtGui.QIcon(icon_path()))
    _configure_pyqtgraph()
    from .workers import GuiGarbageCollector, wait_for_abandoned

    collector = GuiGarbageCollector(parent=app)  # cycles are freed on this thread only
    try:
        code = _open_and_run(app, args)
    finally:
        collector.stop()
        collector.deleteLater()
    if not wait_for_abandoned():
        # A job still inside one long step cannot be interrupted, and destroying its
        # thread would abort: leave without running destructors (files are already
        # written, each through a temporary name).
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


def _check_batch_inputs(args: argparse.Namespace) -> str:
    """Why a non-interactive run cannot start ("" when it can)."""
    from polyform_gui.core import outputs
    from polyform_gui.core.scenario import ScenarioError, load

    if args.screenshot is not None:
        try:
            outputs.check(args.screenshot, label="--screenshot")
        except OSError as exc:
            return str(exc)
        if Path(args.screenshot).suffix.lower() != ".png":
            return f"--screenshot {args.screenshot}: must end in .png"
    from polyform_gui.core.scenario import default_scenario

    scenario = default_scenario()
    if args.scenario:
        try:
            scenario = load(args.scenario)
        except ScenarioError as exc:
            return f"cannot open {exc}" if exc.file else str(exc)
    n = scenario.n_followers
    if getattr(args, "select", None) is not None and args.select > n:
        return (
            f"--select {args.select}: the scenario has {n} followers; choose 0 (the leader) to {n}"
        )
    return ""


def _open_and_run(app: object, args: argparse.Namespace) -> int:
    """Open the window on the scenario asked for and run until it closes."""
    from PySide6 import QtCore

    from polyform_gui.core.scenario import ScenarioError, load

    from .main_window import MainWindow

    # A screenshot must look the same on every machine: no remembered layout.
    window = MainWindow(remember_settings=args.screenshot is None)
    if args.screenshot is not None:
        window.resize(*args.size)
    load_error = ""
    if args.scenario:
        path = Path(args.scenario)
        try:
            window.document.new(load(path), path)
        except ScenarioError as exc:
            load_error = f"Cannot open {path.name}; starting with the built-in scenario.\n\n{exc}"

    if os.environ.get("POLYFORM_QUIT_AFTER_FIRST_FRAME") == "1":
        window.show()
        QtCore.QTimer.singleShot(0, app.quit)
        app.exec()
        window.document.undo_stack.setClean()
        window.close()
        return 0

    if args.screenshot is not None:
        if load_error:
            print(load_error, file=sys.stderr)
        return _screenshot(app, window, args)

    window.show()
    if load_error:
        QtCore.QTimer.singleShot(0, lambda: window.show_error("Cannot open scenario", load_error))
    QtCore.QTimer.singleShot(0, window.run_all)
    code = app.exec()
    return int(code)


def _screenshot(app: object, window: object, args: argparse.Namespace) -> int:
    """Simulate, show the requested phase and time, save the window as a PNG."""
    from PySide6 import QtCore, QtWidgets

    result: dict[str, object] = {}
    loop = QtCore.QEventLoop()

    def finished(run: object) -> None:
        result["run"] = run
        loop.quit()

    def failed(message: str) -> None:
        result["error"] = message
        loop.quit()

    window.show_error = lambda title, text: print(f"{title}: {text}", file=sys.stderr)
    window.runFinished.connect(finished)
    window.runFailed.connect(failed)
    window.show()
    QtWidgets.QApplication.processEvents()
    started = window.compare_methods() if args.compare else window.run_all(play=False)
    if not started:
        return 1
    loop.exec()
    if "error" in result:
        print(f"polyform-gui: the simulation failed: {result['error']}", file=sys.stderr)
        return 1
    run = result["run"]
    window.show_phase(args.phase)
    if args.phase == "execute":
        window.show_time(float(run.times[-1]) if args.time is None else args.time)
    elif args.phase == "scan":
        share = 1.0 if args.time is None else min(max(args.time, 0.0), 1.0)
        window.show_sweep(None, int(round(share * window.beams_layer.n_beams)))
    elif args.phase == "assign" and args.time is not None:
        window.permutation_panel.set_current(int(args.time))
    for name in args.raise_docks:
        dock = getattr(window, f"{name}_dock", None)
        if dock is None:
            print(f"polyform-gui: --raise: no dock {name!r}", file=sys.stderr)
            return 2
        dock.show()
        dock.raise_()
    if args.select is not None:
        window.editor.select(args.select)
    if args.fit:
        window.fit_to_robots()
    for _ in range(3):
        QtWidgets.QApplication.processEvents()
    image = window.grab()
    window.document.undo_stack.setClean()
    window.close()
    from polyform_gui.core import outputs

    def produce(tmp: str) -> None:
        if not image.save(tmp, "PNG"):
            raise OSError("the image could not be encoded")

    try:
        outputs.write_with(args.screenshot, produce, suffix=".png", label="--screenshot")
    except OSError as exc:
        print(f"polyform-gui: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
