"""The window's files: open, save, recent files, samples, exports, and its settings.

A mixin of `MainWindow` (it uses the window's document, arena, view state and status
bar). Everything that asks the user something goes through one method (`show_error`,
`ask_unsaved`, `ask_open_path`, `ask_save_path`) so tests can replace it; every file is
written to a temporary name and renamed.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from PySide6 import QtCore, QtGui, QtWidgets
from PySide6.QtCore import QSettings, Qt

from polyform_gui.core import scenario as sc
from polyform_gui.core.scenario import ScenarioError, atomic_write_text

from .export import write_picture

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

DEFAULT_SIZE = (1500, 940)
# Room for a window manager's title bar and borders before the window is first shown
# (afterwards the real frame is measured).
FRAME_ALLOWANCE = (16, 40)
MAX_RECENT = 8
SCENARIO_FILTER = "Polyform scenario (*.json *.toml *.yaml *.yml);;All files (*)"
SCENARIO_SUFFIXES = (".json", ".toml", ".yaml", ".yml")


class FileCommands:
    """File menu commands and settings of the main window (see `MainWindow`)."""

    document: Any
    arena: Any
    view: Any
    recent_menu: QtWidgets.QMenu
    remember_settings: bool
    docks: tuple[QtWidgets.QDockWidget, ...]
    _default_state: QtCore.QByteArray
    layout_note: str
    export_dialog: QtWidgets.QProgressDialog | None = None  # while an animation is written
    quit_after_export = False  # Quit was asked for during the export: close once it stops
    act_quit: QtGui.QAction

    # ================================================================== settings

    def _restore_settings(self) -> None:
        """The window's last geometry and dock layout, unless they do not fit the screen
        it opens on now (a window remembered from a larger screen, or docks laid out for
        one): then the default layout, sized to the screen."""
        if not self.remember_settings:
            return
        s = QSettings()
        geometry = s.value("window/geometry")
        state = s.value("window/state")
        restored = False
        if isinstance(geometry, QtCore.QByteArray) and not geometry.isEmpty():
            restored = self.restoreGeometry(geometry) or restored
        if isinstance(state, QtCore.QByteArray) and not state.isEmpty():
            restored = self.restoreState(state) or restored
        if restored and not self.fits_screen():
            self.restoreState(self._default_state)
            for dock in self.docks:
                dock.show()
            self.fit_to_screen()
            self.layout_note = (
                "The saved window layout did not fit this screen; the default layout is shown."
            )

    def _save_settings(self) -> None:
        if not self.remember_settings:
            return
        s = QSettings()
        s.setValue("window/geometry", self.saveGeometry())
        s.setValue("window/state", self.saveState())
        s.sync()

    def recent_files(self) -> list[str]:
        """The recently opened or saved scenario files, newest first (at most 8)."""
        value = QSettings().value("recentFiles", [])
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list | tuple):  # a corrupt settings file: start afresh
            return []
        return [v for v in value if isinstance(v, str) and v][:MAX_RECENT]

    def _add_recent(self, path: Path) -> None:
        name = str(path.resolve())
        files = [name] + [f for f in self.recent_files() if f != name]
        s = QSettings()
        s.setValue("recentFiles", files[:MAX_RECENT])
        s.setValue("lastFolder", str(path.resolve().parent))
        self._rebuild_recent_menu()

    def last_folder(self) -> str:
        """The folder of the last file opened or saved (the home folder at first)."""
        folder = QSettings().value("lastFolder", "")
        return str(folder) if folder and Path(str(folder)).is_dir() else str(Path.home())

    def _rebuild_recent_menu(self) -> None:
        self.recent_menu.clear()
        files = self.recent_files()
        for k, name in enumerate(files, start=1):
            action = self.recent_menu.addAction(f"&{k} {Path(name).name}")
            action.setToolTip(name)
            action.setStatusTip(name)
            action.triggered.connect(lambda _=False, n=name: self.open_path(n))
        if files:
            self.recent_menu.addSeparator()
            self.recent_menu.addAction("Clear list", self._on_clear_recent)
        self.recent_menu.setEnabled(bool(files))

    def _on_clear_recent(self) -> None:
        QSettings().setValue("recentFiles", [])
        self._rebuild_recent_menu()

    def reset_layout(self) -> None:
        """Every dock back in its first place, all of them shown, in a window that fits
        the screen it is on."""
        self.restoreState(self._default_state)
        for dock in self.docks:
            dock.show()
        self.fit_to_screen()
        self._schedule_stray_check()

    # ================================================================== screen and layout

    def available_geometry(self) -> QtCore.QRect:
        """The part of the screen the window is on (or would open on) left to windows."""
        screen = self.screen() or QtGui.QGuiApplication.primaryScreen()
        if screen is None:  # no screen at all (some offscreen set-ups): the default size
            return QtCore.QRect(0, 0, *DEFAULT_SIZE)
        return screen.availableGeometry()

    def fits_screen(self) -> bool:
        """Whether the window, and the smallest its docks allow, fit on its screen."""
        avail = self.available_geometry()
        frame = self.frameGeometry()
        smallest = self.minimumSizeHint()
        return (
            avail.contains(frame.topLeft())
            and frame.width() <= avail.width()
            and frame.height() <= avail.height()
            and smallest.width() <= avail.width()
            and smallest.height() <= avail.height()
        )

    def fit_to_screen(self) -> None:
        """The default size, or the screen's where that is smaller, placed on the screen."""
        avail = self.available_geometry()
        layout = self.layout()
        if layout is not None:  # the minimum of the docks as they are now, not as they were
            layout.invalidate()
            layout.activate()
        # the frame (title bar, borders) is outside the size; leave it room
        extra = self.frameGeometry().size() - self.geometry().size()
        if not self.isVisible() or extra.width() <= 0:
            extra = QtCore.QSize(FRAME_ALLOWANCE[0], FRAME_ALLOWANCE[1])
        width = min(DEFAULT_SIZE[0], avail.width() - extra.width())
        height = min(DEFAULT_SIZE[1], avail.height() - extra.height())
        self.resize(max(width, 200), max(height, 200))
        frame = self.frameGeometry()
        if not avail.contains(frame):
            frame.moveCenter(avail.center())
            frame.moveTopLeft(
                QtCore.QPoint(max(frame.left(), avail.left()), max(frame.top(), avail.top()))
            )
            self.move(frame.topLeft())

    def hide_stray_tab_bars(self) -> int:
        """Hide the tab bars Qt leaves behind, drawn over the arena, when one dock area
        holds two groups of tabbed docks: a tab bar belongs right under one of the docks
        it names. Returns how many were hidden."""
        hidden = 0
        docks = [d for d in self.docks if d.isVisible() and not d.isFloating()]
        for bar in self.findChildren(QtWidgets.QTabBar):
            if bar.parent() is not self or not bar.isVisible():
                continue
            titles = {bar.tabText(i) for i in range(bar.count())}
            g = bar.geometry()
            under_its_dock = any(
                d.windowTitle() in titles
                and abs(d.geometry().bottom() + 1 - g.top()) <= 8
                and d.geometry().left() - 8 <= g.left() <= d.geometry().right()
                for d in docks
            )
            if not under_its_dock:
                bar.hide()
                hidden += 1
        return hidden

    def _schedule_stray_check(self, *_: object) -> None:
        QtCore.QTimer.singleShot(0, self.hide_stray_tab_bars)

    # ================================================================== dialogs (testable)

    def show_error(self, title: str, text: str) -> None:
        """Tell the user something failed (tests replace this to read the message)."""
        QtWidgets.QMessageBox.warning(self, title, text)

    def ask_unsaved(self) -> str:
        """Ask what to do with unsaved changes: "save", "discard" or "cancel"."""
        box = QtWidgets.QMessageBox(self)
        box.setIcon(QtWidgets.QMessageBox.Icon.Warning)
        box.setWindowTitle("Unsaved changes")
        box.setText(f"Save the changes to {self.document.display_name()}?")
        box.setInformativeText("Your changes will be lost if you don't save them.")
        buttons = QtWidgets.QMessageBox.StandardButton
        box.setStandardButtons(buttons.Save | buttons.Discard | buttons.Cancel)
        box.setDefaultButton(buttons.Save)
        answer = box.exec()
        return {buttons.Save: "save", buttons.Discard: "discard"}.get(buttons(answer), "cancel")

    def ask_open_path(self) -> str | None:
        """A scenario file to open, or None."""
        name, _ = QtWidgets.QFileDialog.getOpenFileName(
            self, "Open scenario", self.last_folder(), SCENARIO_FILTER
        )
        return name or None

    def ask_save_path(self, title: str, name_filter: str, suggested: str) -> str | None:
        """Where to write a file, or None."""
        start = str(Path(self.last_folder()) / suggested)
        name, _ = QtWidgets.QFileDialog.getSaveFileName(self, title, start, name_filter)
        return name or None

    def confirm_discard(self) -> bool:
        """True when unsaved changes may go (saved first if the user asks)."""
        if not self.document.modified:
            return True
        answer = self.ask_unsaved()
        if answer == "save":
            return self.save()
        return answer == "discard"

    # ================================================================== files

    def new_document(self) -> bool:
        """File ▸ New: the built-in scenario, untitled."""
        if not self.confirm_discard():
            return False
        self._cancel_task()
        self.document.new()
        self._on_message("New scenario.")
        return True

    def open_dialog(self) -> bool:
        """File ▸ Open: ask about unsaved changes, pick a scenario file and open it."""
        if not self.confirm_discard():
            return False
        name = self.ask_open_path()
        return self.open_path(name, confirmed=True) if name else False

    def open_path(self, path: str | os.PathLike[str], *, confirmed: bool = False) -> bool:
        """Open a scenario file; a bad file is reported and nothing changes."""
        if not confirmed and not self.confirm_discard():
            return False
        p = Path(path)
        scenario = self._load_or_report(p, "Cannot open scenario")
        if scenario is None:
            return False
        self._cancel_task()
        self.document.new(scenario, p)
        self._add_recent(p)
        self._on_message(f"Opened {p}.")
        return True

    def open_sample(self, path: str | os.PathLike[str]) -> bool:
        """Open a bundled sample as a new, untitled scenario (Save asks where)."""
        if not self.confirm_discard():
            return False
        scenario = self._load_or_report(Path(path), "Cannot open sample")
        return scenario is not None and self.open_scenario(scenario, confirmed=True)

    def _load_or_report(self, path: Path, title: str) -> sc.Scenario | None:
        """The scenario in ``path``, or None after telling the user why not."""
        try:
            return sc.load(path)
        except ScenarioError as exc:
            self.show_error(title, f"Cannot open {path.name}:\n\n{exc}")
            return None

    def open_scenario(self, scenario: sc.Scenario, *, confirmed: bool = False) -> bool:
        """Show ``scenario`` as a new, untitled document (samples, experiment rows)."""
        if not confirmed and not self.confirm_discard():
            return False
        self._cancel_task()
        self.document.new(scenario, None, title=scenario.name or None)
        self._on_message(f"Opened {scenario.name or 'scenario'}.")
        return True

    def _build_samples_menu(self, menu: QtWidgets.QMenu) -> None:
        from polyform_gui.samples import sample_scenarios

        for title, path in sample_scenarios():
            action = menu.addAction(title)
            action.setStatusTip(f"Open the sample scenario {path.name}.")
            action.triggered.connect(lambda _=False, p=path: self.open_sample(p))
        self.samples_menu = menu

    def save(self) -> bool:
        """File ▸ Save: to the document's file, or ask for one (Save As) when it has none."""
        if self.document.path is None:
            return self.save_as()
        return self._save_to(self.document.path)

    def save_as(self) -> bool:
        """File ▸ Save As: ask for a file name and save the scenario there."""
        suggested = self.document.display_name()
        if not suggested.endswith(".json"):
            suggested = (self.document.scenario.name or "scenario").replace(" ", "-") + ".json"
        name = self.ask_save_path("Save scenario", SCENARIO_FILTER, suggested)
        if not name:
            return False
        return self._save_to(Path(name))

    def _save_to(self, path: Path) -> bool:
        try:
            self.document.save(path)
        except (OSError, ScenarioError) as exc:
            self.show_error("Cannot save scenario", f"Cannot save {path}:\n\n{exc}")
            return False
        self._add_recent(path)
        self._on_message(f"Saved {path}.")
        return True

    # ================================================================== export

    def _require_run(self, what: str) -> Run | None:
        run = self.document.run
        if run is None:
            self.show_error(f"Cannot export {what}", "There is no run yet: press Run all (F5).")
        return run

    def _export_text(
        self, what: str, suffix: str, name_filter: str, make: Callable[[Run], str]
    ) -> bool:
        run = self._require_run(what)
        if run is None:
            return False
        base = self.document.path.stem if self.document.path else "polyform"
        target = self.ask_save_path(f"Export {what}", name_filter, f"{base}{suffix}")
        if not target:
            return False
        return self.write_text_export(Path(target), make(run), what)

    def write_text_export(self, path: Path, text: str, what: str) -> bool:
        """Write ``text`` atomically; a failure is reported and leaves nothing behind."""
        try:
            atomic_write_text(path, text)
        except OSError as exc:
            self.show_error(f"Cannot export {what}", f"Cannot write {path}:\n\n{exc}")
            return False
        QSettings().setValue("lastFolder", str(path.resolve().parent))
        self._on_message(f"Exported {what} to {path}.")
        return True

    def export_report(self) -> bool:
        """File ▸ Export ▸ Report JSON: the run's full report."""
        from polyform_gui.core.report import report_json

        return self._export_text("report", "-report.json", "JSON (*.json)", report_json)

    def export_followers(self) -> bool:
        """File ▸ Export ▸ Followers CSV: one row per follower of the run."""
        from polyform_gui.core.report import followers_csv

        return self._export_text("followers", "-followers.csv", "CSV (*.csv)", followers_csv)

    def export_trajectory(self) -> bool:
        """File ▸ Export ▸ Trajectory CSV: every robot's pose at every tick."""
        from polyform_gui.core.report import trajectory_csv

        return self._export_text("trajectory", "-trajectory.csv", "CSV (*.csv)", trajectory_csv)

    def export_png(self) -> bool:
        """File ▸ Export ▸ Arena PNG: the arena as on screen, at twice its pixels."""
        return self._export_picture("PNG", ".png", "PNG image (*.png)")

    def export_svg(self) -> bool:
        """File ▸ Export ▸ Arena SVG: the arena as on screen, as a vector drawing."""
        return self._export_picture("SVG", ".svg", "SVG drawing (*.svg)")

    def export_pdf(self) -> bool:
        """File ▸ Export ▸ Arena PDF: the arena as on screen, on a PDF page."""
        return self._export_picture("PDF", ".pdf", "PDF document (*.pdf)")

    def export_animation(self) -> bool:
        """File ▸ Export ▸ Animation: the execution (or the sweep, from Scan) as MP4/GIF."""
        run = self._require_run("animation")
        if run is None:
            return False
        from .export import find_ffmpeg

        base = self.document.path.stem if self.document.path else "polyform"
        try:
            mp4 = find_ffmpeg() is not None
        except OSError:  # a POLYFORM_FFMPEG that names no program: said when MP4 is chosen
            mp4 = False
        # Without ffmpeg (the standalone app carries none) GIF is offered first.
        kinds = ["MP4 video (*.mp4)", "Animated GIF (*.gif)"]
        target = self.ask_save_path(
            "Export animation",
            ";;".join(kinds if mp4 else kinds[::-1]),
            base + (".mp4" if mp4 else ".gif"),
        )
        if not target:
            return False
        phase = "scan" if self.view.phase == "scan" else "execute"
        return self.write_animation(Path(target), phase=phase)

    def write_animation(
        self,
        path: Path,
        *,
        phase: str = "execute",
        fps: float = 25.0,
        size: tuple[int, int] = (800, 800),
    ) -> bool:
        """Write the run's animation frame by frame, with a progress dialog and Cancel."""
        from .export import animate_run

        run = self.document.run
        if run is None:
            return False
        title = "Export animation"
        dialog = QtWidgets.QProgressDialog(
            f"Writing the frames of {path.name}…", "Cancel", 0, 100, self
        )
        dialog.setWindowTitle(title)
        dialog.setWindowModality(Qt.WindowModality.WindowModal)
        dialog.setMinimumDuration(300)
        # wide enough for its title in a window manager's title bar, and for the file name
        fm = dialog.fontMetrics()
        dialog.setMinimumWidth(max(380, fm.horizontalAdvance(title) + 200))
        self.export_dialog = dialog
        self.quit_after_export = False

        def on_quit() -> None:  # Ctrl+Q while the dialog is up: stop, then quit
            self.quit_after_export = True
            dialog.cancel()

        for seq in self.act_quit.shortcuts():  # the window's Quit keys, heard by the dialog
            quit_key = QtGui.QShortcut(seq, dialog)
            quit_key.setContext(Qt.ShortcutContext.WindowShortcut)
            quit_key.activated.connect(on_quit)

        def progress(done: int, total: int) -> bool:
            dialog.setMaximum(total)
            dialog.setValue(done)
            QtWidgets.QApplication.processEvents()
            return not dialog.wasCanceled()

        try:
            frames = animate_run(
                run.scenario, run, path, phase=phase, fps=fps, size=size, progress=progress
            )
        except (ValueError, OSError) as exc:
            self.show_error("Cannot export animation", f"Cannot write {path}:\n\n{exc}")
            return False
        finally:
            dialog.reset()
            dialog.deleteLater()
            self.export_dialog = None
        if frames is None:
            self._on_message("Animation export cancelled; nothing was written.")
            if self.quit_after_export:
                QtCore.QTimer.singleShot(0, self.close)
            return False
        QSettings().setValue("lastFolder", str(path.resolve().parent))
        self._on_message(f"Exported {frames} frames to {path}.")
        return True

    def _export_picture(self, kind: str, suffix: str, name_filter: str) -> bool:
        base = self.document.path.stem if self.document.path else "arena"
        target = self.ask_save_path(f"Export arena {kind}", name_filter, base + suffix)
        if not target:
            return False
        return self.write_arena_picture(Path(target))

    def write_arena_picture(self, path: Path) -> bool:
        """Render the arena as on screen to ``path`` (.png, .svg or .pdf), atomically."""
        try:
            write_picture(self.arena, path, title=f"Polyform arena: {self.document.display_name()}")
        except ValueError as exc:
            self.show_error("Cannot export arena", str(exc))
            return False
        except OSError as exc:
            self.show_error("Cannot export arena", f"Cannot write {path}:\n\n{exc}")
            return False
        self._on_message(f"Exported the arena to {path}.")
        return True
