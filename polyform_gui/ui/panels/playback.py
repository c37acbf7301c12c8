"""Playback of a run: the LIDAR sweep beam by beam, then the execution tick by tick.

Both clocks advance by wall time (QElapsedTimer) times the chosen speed, so a run plays
at the right pace whatever the frame rate; the timer only decides how often we look.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from PySide6 import QtCore, QtWidgets

from ..arena.palette import robot_label

if TYPE_CHECKING:
    from polyform_gui.core.run import Run

SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
SWEEP_SECONDS = 3.0
# A frame every 15 ms: one is ready in each 16.7 ms of a 60 Hz display even when the
# timer fires a millisecond late.
FRAME_MS = 15
READOUT_MS = 100  # the slider and the time label while playing
MODES = ("sweep", "execute")


def _speed_text(speed: float) -> str:
    return f"{speed:g}×"


class PlaybackPanel(QtWidgets.QWidget):
    """Sweep and execute playback with play/pause, stepping and scrubbing.

    ``timeChanged(float)``: the execution time shown. ``sweepChanged(object, int)``: the
    sweep shown, as (robot index or None for all robots, beams revealed). ``modeChanged``
    (str): the user switched between the "sweep" and "execute" tabs.
    After ``set_run`` the panel stands at t = 0 and at the complete sweep of all robots
    (without emitting; the layers' ``set_run`` shows the same).
    """

    timeChanged = QtCore.Signal(float)
    sweepChanged = QtCore.Signal(object, int)
    modeChanged = QtCore.Signal(str)

    def __init__(self, parent: QtWidgets.QWidget | None = None) -> None:
        super().__init__(parent)
        self._run: Any | None = None
        self._times = np.zeros(1)
        self._t = 0.0
        self._t_end = 0.0
        self._n_robots = 0
        self._n_beams = 0
        self._beam_pos = 0.0
        self._mode = "execute"
        self._clock = QtCore.QElapsedTimer()
        self._readout = QtCore.QElapsedTimer()  # since the slider and label were last set
        self._readout.start()
        self._timer = QtCore.QTimer(self)
        self._timer.setTimerType(QtCore.Qt.TimerType.PreciseTimer)
        self._timer.setInterval(FRAME_MS)
        self._timer.timeout.connect(self._on_tick)

        style = self.style()
        sp = QtWidgets.QStyle.StandardPixmap
        self._icon_play = style.standardIcon(sp.SP_MediaPlay)
        self._icon_pause = style.standardIcon(sp.SP_MediaPause)

        def button(icon: Any, tip: str) -> QtWidgets.QToolButton:
            b = QtWidgets.QToolButton()
            b.setIcon(icon)
            b.setToolTip(tip)
            b.setAutoRaise(True)
            return b

        # execute page
        self.play_button = button(self._icon_play, "Play / pause (execution)")
        self.play_button.setCheckable(True)
        self.step_button = button(style.standardIcon(sp.SP_MediaSeekForward), "Step one tick")
        self.reset_button = button(style.standardIcon(sp.SP_MediaSkipBackward), "Back to t = 0")
        self.speed_combo = QtWidgets.QComboBox()
        for s in SPEEDS:
            self.speed_combo.addItem(_speed_text(s), s)
        self.speed_combo.setCurrentIndex(SPEEDS.index(1.0))
        self.speed_combo.setToolTip("Playback speed")
        self.time_slider = QtWidgets.QSlider(QtCore.Qt.Orientation.Horizontal)
        self.time_slider.setTickPosition(QtWidgets.QSlider.TickPosition.TicksBelow)
        self.time_slider.setToolTip("Scrub through the run")
        self.time_label = QtWidgets.QLabel()
        # A fixed width: the text changes at every frame, and a label whose size hint
        # follows its digits makes the dock lay itself out again each time.
        digits = self.time_label.fontMetrics().horizontalAdvance("t = 00000.00 s / 00000.00 s")
        self.time_label.setFixedWidth(max(150, digits + 8))
        self.time_label.setAlignment(
            QtCore.Qt.AlignmentFlag.AlignRight | QtCore.Qt.AlignmentFlag.AlignVCenter
        )
        self.play_button.toggled.connect(self._on_play_toggled)
        self.step_button.clicked.connect(self._on_step)
        self.reset_button.clicked.connect(self._on_reset)
        self.time_slider.valueChanged.connect(self._on_time_slider)
        self.speed_combo.currentIndexChanged.connect(self._on_speed_changed)

        execute = QtWidgets.QWidget()
        ex = QtWidgets.QHBoxLayout(execute)
        ex.setContentsMargins(0, 0, 0, 0)
        for w in (self.reset_button, self.play_button, self.step_button, self.speed_combo):
            ex.addWidget(w)
        ex.addWidget(self.time_slider, 1)
        ex.addWidget(self.time_label)

        # sweep page
        self.sweep_play_button = button(self._icon_play, "Play / pause (sweep)")
        self.sweep_play_button.setCheckable(True)
        self.robot_combo = QtWidgets.QComboBox()
        self.robot_combo.setToolTip("Whose sweep to replay")
        self.rate_spin = QtWidgets.QSpinBox()
        self.rate_spin.setRange(1, 100_000)
        self.rate_spin.setValue(120)
        self.rate_spin.setSuffix(" beams/s")
        self.rate_spin.setToolTip("Sweep replay rate")
        self.beam_slider = QtWidgets.QSlider(QtCore.Qt.Orientation.Horizontal)
        self.beam_slider.setToolTip("Beams revealed")
        self.beam_label = QtWidgets.QLabel()
        self.beam_label.setFixedWidth(max(150, digits + 8))
        self.beam_label.setAlignment(
            QtCore.Qt.AlignmentFlag.AlignRight | QtCore.Qt.AlignmentFlag.AlignVCenter
        )
        self.sweep_play_button.toggled.connect(self._on_play_toggled)
        self.robot_combo.currentIndexChanged.connect(self._on_robot_changed)
        self.beam_slider.valueChanged.connect(self._on_beam_slider)

        sweep = QtWidgets.QWidget()
        sw = QtWidgets.QHBoxLayout(sweep)
        sw.setContentsMargins(0, 0, 0, 0)
        for w in (self.robot_combo, self.sweep_play_button, self.rate_spin):
            sw.addWidget(w)
        sw.addWidget(self.beam_slider, 1)
        sw.addWidget(self.beam_label)

        self.mode_tabs = QtWidgets.QTabBar()
        self.mode_tabs.addTab("Sweep")
        self.mode_tabs.addTab("Execute")
        self.mode_tabs.setExpanding(False)
        self.mode_tabs.currentChanged.connect(self._on_mode_tab)
        self.pages = QtWidgets.QStackedWidget()
        self.pages.addWidget(sweep)
        self.pages.addWidget(execute)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(4, 2, 4, 2)
        layout.setSpacing(2)
        layout.addWidget(self.mode_tabs)
        layout.addWidget(self.pages)
        self.set_run(None)
        self.set_mode("execute")

    # -- public ---------------------------------------------------------------------------

    def set_run(self, run: Run | None) -> None:
        """Load ``run``: time 0, the complete sweep of all robots, paused."""
        self.pause()
        self._run = run
        times = getattr(run, "times", None)
        times = np.zeros(1) if times is None else np.asarray(times, dtype=float).reshape(-1)
        self._times = times if times.size else np.zeros(1)
        self._t = float(self._times[0])
        self._t_end = float(self._times[-1])
        scans = getattr(run, "scans", None) or ()
        self._n_robots = len(scans)
        self._n_beams = max((len(s.ranges) for s in scans), default=0)
        self._beam_pos = float(self._n_beams)
        widgets = (self.time_slider, self.robot_combo, self.beam_slider, self.rate_spin)
        for w in widgets:
            w.blockSignals(True)
        try:
            self.time_slider.setRange(0, len(self._times) - 1)
            self.time_slider.setTickInterval(max(1, len(self._times) // 20))
            self.time_slider.setValue(0)
            self.robot_combo.clear()
            self.robot_combo.addItem("All", None)
            for i in range(self._n_robots):
                self.robot_combo.addItem(robot_label(i), i)
            self.beam_slider.setRange(0, self._n_beams)
            self.beam_slider.setValue(self._n_beams)
            if self._n_beams:
                self.rate_spin.setValue(max(1, round(self._n_beams / SWEEP_SECONDS)))
        finally:
            for w in widgets:
                w.blockSignals(False)
        enabled = run is not None
        for w in (self.play_button, self.step_button, self.reset_button, self.time_slider):
            w.setEnabled(enabled)
        for w in (self.sweep_play_button, self.robot_combo, self.beam_slider, self.rate_spin):
            w.setEnabled(enabled and self._n_beams > 0)
        self._update_labels()

    def set_mode(self, mode: str) -> None:
        """Switch between ``"sweep"`` and ``"execute"`` (pauses playing)."""
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        self.pause()
        self._mode = mode
        self.mode_tabs.blockSignals(True)
        self.mode_tabs.setCurrentIndex(MODES.index(mode))
        self.mode_tabs.blockSignals(False)
        self.pages.setCurrentIndex(MODES.index(mode))

    def mode(self) -> str:
        """``"sweep"`` or ``"execute"``."""
        return self._mode

    def play(self) -> None:
        """Play the current mode from where it stands (from the start if at the end)."""
        if self._run is None:
            return
        if self._mode == "execute":
            if self._t >= self._t_end:
                self._set_time(float(self._times[0]))
        else:
            if self._n_beams == 0:
                return
            if self._beam_pos >= self._n_beams:
                self._set_beams(0.0)
        self._clock.start()
        self._timer.start()
        self._sync_play_buttons()

    def pause(self) -> None:
        """Stop playing."""
        self._timer.stop()
        self._sync_play_buttons()
        if self._run is not None:  # the read-out shows where the playback stopped
            self._set_time(self._t, emit=False)

    def is_playing(self) -> bool:
        """Whether a clock is running."""
        return self._timer.isActive()

    def seek(self, t: float) -> None:
        """Show time ``t`` (clamped to the run) and emit ``timeChanged``."""
        self._set_time(float(t))

    def seek_end(self) -> None:
        """Show the end of the run."""
        self.pause()
        self._set_time(self._t_end)

    def time(self) -> float:
        """The execution time shown."""
        return self._t

    def end_time(self) -> float:
        """The run's last time."""
        return self._t_end

    def speed(self) -> float:
        """Playback speed factor."""
        return float(self.speed_combo.currentData())

    def set_speed(self, speed: float) -> None:
        """Choose the nearest of `SPEEDS`."""
        k = int(np.argmin([abs(s - speed) for s in SPEEDS]))
        self.speed_combo.setCurrentIndex(k)

    def sweep_state(self) -> tuple[int | None, int]:
        """(robot or None, beams revealed)."""
        return self.robot_combo.currentData(), int(self._beam_pos)

    def set_sweep(self, robot: int | None, beams: int) -> None:
        """Show ``beams`` beams of ``robot``'s sweep (None: all) and emit ``sweepChanged``."""
        k = self.robot_combo.findData(robot) if robot is not None else 0
        self.robot_combo.blockSignals(True)
        self.robot_combo.setCurrentIndex(max(k, 0))
        self.robot_combo.blockSignals(False)
        self._set_beams(float(beams))

    def step(self, k: int = 1) -> None:
        """Pause and move ``k`` frames (back when negative): ticks of the execution, beams
        of the sweep."""
        self.pause()
        if self._mode == "sweep":
            self._set_beams(float(int(self._beam_pos) + k))
            return
        i = int(np.searchsorted(self._times, self._t, side="right")) - 1
        i = min(max(i + k, 0), len(self._times) - 1)
        self._set_time(float(self._times[i]))

    def set_sweep_rate(self, beams_per_second: int) -> None:
        """Sweep replay rate."""
        self.rate_spin.setValue(int(beams_per_second))

    # -- internals ------------------------------------------------------------------------

    def _set_time(self, t: float, *, emit: bool = True, playing: bool = False) -> None:
        t = min(max(t, float(self._times[0])), self._t_end)
        self._t = t
        # While playing, the slider and the time read out ten times a second: redrawn
        # at every frame they cost a tenth of the frame and no one reads them that fast.
        if not playing or self._readout.elapsed() >= READOUT_MS or t >= self._t_end:
            self._readout.start()
            k = int(np.searchsorted(self._times, t, side="right")) - 1
            k = min(max(k, 0), len(self._times) - 1)
            if t >= self._t_end:
                k = len(self._times) - 1
            self.time_slider.blockSignals(True)
            self.time_slider.setValue(k)
            self.time_slider.blockSignals(False)
            self._update_labels()
        if emit:
            self.timeChanged.emit(self._t)

    def _set_beams(self, beams: float) -> None:
        self._beam_pos = min(max(beams, 0.0), float(self._n_beams))
        self.beam_slider.blockSignals(True)
        self.beam_slider.setValue(int(self._beam_pos))
        self.beam_slider.blockSignals(False)
        self._update_labels()
        self.sweepChanged.emit(self.robot_combo.currentData(), int(self._beam_pos))

    def _update_labels(self) -> None:
        self.time_label.setText(f"t = {self._t:.2f} s / {self._t_end:.2f} s")
        self.beam_label.setText(f"beam {int(self._beam_pos)} / {self._n_beams}")

    def _sync_play_buttons(self) -> None:
        playing = self._timer.isActive()
        for b, mode in ((self.play_button, "execute"), (self.sweep_play_button, "sweep")):
            on = playing and self._mode == mode
            b.blockSignals(True)
            b.setChecked(on)
            b.setIcon(self._icon_pause if on else self._icon_play)
            b.blockSignals(False)

    # -- slots ----------------------------------------------------------------------------

    def _on_tick(self) -> None:
        elapsed = self._clock.restart() / 1000.0
        if self._mode == "execute":
            t = self._t + elapsed * self.speed()
            if t >= self._t_end:
                self._set_time(self._t_end)
                self.pause()
            else:
                self._set_time(t, playing=True)
        else:
            pos = self._beam_pos + elapsed * self.rate_spin.value()
            if pos >= self._n_beams:
                self._set_beams(float(self._n_beams))
                self.pause()
            else:
                self._set_beams(pos)

    def _on_play_toggled(self, on: bool) -> None:
        if on:
            self.play()
        else:
            self.pause()

    def _on_step(self) -> None:
        self.pause()
        k = int(np.searchsorted(self._times, self._t, side="right"))
        self._set_time(float(self._times[min(k, len(self._times) - 1)]))

    def _on_reset(self) -> None:
        self.pause()
        self._set_time(float(self._times[0]))

    def _on_time_slider(self, value: int) -> None:
        self._set_time(float(self._times[min(max(value, 0), len(self._times) - 1)]))

    def _on_speed_changed(self, _index: int) -> None:
        self._clock.restart()

    def _on_beam_slider(self, value: int) -> None:
        self._set_beams(float(value))

    def _on_robot_changed(self, _index: int) -> None:
        self._set_beams(self._beam_pos)

    def _on_mode_tab(self, index: int) -> None:
        self.set_mode(MODES[index])
        self.modeChanged.emit(self._mode)
