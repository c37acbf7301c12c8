"""The Wi-Fi between the leader and its followers (`scenario.CommsSpec`).

Two kinds of message cross it. At every sweep each follower sends its scan to the
leader; at every tick the leader sends each follower its wheel command. Each message is
lost with probability ``comms.loss`` and otherwise arrives ``comms.delay_s`` later
(commands: rounded to whole ticks of ``motion.dt``). `Link` keeps the sweeps in flight
with the leader's estimates of the instant each was taken, and the leader fuses a sweep
when its followers' scans have arrived (`Link.fuse`: the correction of that instant,
carried forward by the motion it predicted since), a lost scan missing from it;
the compiled tick (`_tick.Tick`, given `Link.commands`) keeps the commands in flight and
drives each follower with the newest that has arrived. Both draw their losses from the
link's own generator (`Link.rng`, seeded by the scenario's seed and `STREAM`), one
uniform number per follower and message round, so a run's sensor noise and wheel slip
are those of the ideal link. The ideal link (0, 0) makes no `Link` at all: the engine
runs as without one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import libm
from .scenario import CommsSpec

#: The second word of the link generator's seed (the first is the scenario's seed).
STREAM = 0x57F1


@dataclass(frozen=True)
class CommsLog:
    """What crossed the link in one run, per robot (row 0, the leader, stays 0): scans
    sent and lost, scans the leader used, the time the newest scan it used was taken
    (nan: none yet), scans still in flight at the end, commands sent and lost, and the
    command delay in ticks."""

    delay_s: float
    loss: float
    scans_sent: NDArray[np.int64]
    scans_lost: NDArray[np.int64]
    scans_used: NDArray[np.int64]
    last_scan: NDArray[np.float64]
    scans_pending: NDArray[np.int64]
    commands_sent: NDArray[np.int64]
    commands_lost: NDArray[np.int64]
    command_delay_ticks: int


def command_delay_ticks(delay_s: float, dt: float) -> int:
    """A command's delay in ticks: ``delay_s / dt`` rounded to the nearest whole tick."""
    return int(math.floor(delay_s / dt + 0.5))


class Link:
    """The link of one run with ``n1`` robots (leader first)."""

    def __init__(self, spec: CommsSpec, n1: int, seed: int, dt: float) -> None:
        self.delay = float(spec.delay_s)
        self.loss = float(spec.loss)
        self.n1 = n1
        self.rng = np.random.default_rng(np.random.SeedSequence([int(seed), STREAM]))
        self.command_delay = command_delay_ticks(self.delay, dt)
        # sweeps in flight, oldest first: (arrives at, taken at, the ranges with the lost
        # scans inf, the leader's estimates and covariances when it was taken)
        self.pending: list[tuple[float, float, Any, Any, Any]] = []
        self.scans_sent = np.zeros(n1, dtype=np.int64)
        self.scans_lost = np.zeros(n1, dtype=np.int64)
        self.scans_used = np.zeros(n1, dtype=np.int64)
        self.last_scan = np.full(n1, np.nan)
        # the compiled tick counts the commands into these (`_tick.Tick`)
        self.commands_sent = np.zeros(n1, dtype=np.int64)
        self.commands_lost = np.zeros(n1, dtype=np.int64)

    def commands(self) -> tuple[int, float, object, NDArray[np.int64], NDArray[np.int64]]:
        """What the compiled tick needs for the commands: the delay in ticks, the loss,
        the generator's ``random`` (filling an array in place) and the two counters."""
        return (
            self.command_delay,
            self.loss,
            self.rng.random,
            self.commands_sent,
            self.commands_lost,
        )

    def post(
        self,
        t: float,
        ranges: NDArray[np.float64],
        mean: NDArray[np.float64],
        cov: NDArray[np.float64],
    ) -> None:
        """A sweep taken at ``t``: the followers' scans go out (one uniform draw per
        follower, lost below ``loss``: its row becomes inf, no return), and the leader
        keeps its own scan and its estimates of that instant until they arrive."""
        n1 = ranges.shape[0]
        u = np.asarray(self.rng.random(n1), dtype=np.float64)
        row = ranges.copy()
        for k in range(1, n1):
            self.scans_sent[k] += 1
            if u[k] < self.loss:
                self.scans_lost[k] += 1
                row[k] = np.inf
        self.pending.append((t + self.delay, t, row, mean.copy(), cov.copy()))

    def due(self, t: float, posting: bool) -> bool:
        """Whether a sweep reaches the leader at ``t`` (``posting``: one is taken now)."""
        if posting and self.delay == 0.0:
            return True
        return bool(self.pending) and self.pending[0][0] <= t + 1e-9

    def fuse(
        self,
        t: float,
        sense: Any,
        mean: NDArray[np.float64],
        cov: NDArray[np.float64],
        tracked: NDArray[np.bool_],
    ) -> tuple[NDArray[np.float64], ...]:
        """The oldest sweep in flight has arrived: the leader corrects its estimates of
        the instant the sweep was taken (``sense.correct``; a follower found since then
        has no estimate of that instant and takes no part) and carries the correction
        forward to ``t`` by what it predicted since: each robot's position and heading
        change since then is added to the corrected pose, and the variances it added
        since (the diagonal's growth, at least 0) to the corrected covariance. Returns
        the sweep's ranges (lost scans inf), the estimates and covariances now, and the
        corrected estimates and covariances of the sweep's instant."""
        _, taken, ranges, m0, c0 = self.pending.pop(0)
        # the followers tracked now that the leader knew when the sweep was taken: one
        # found since (no estimate of that instant) takes no part in its correction
        both = tracked & np.isfinite(m0).all(axis=1)
        both[0] = False
        x, p, _ = sense.correct(ranges, m0, c0, both, wide=False)
        out = mean.copy()
        new_cov = cov.copy()
        rows = np.flatnonzero(both)
        out[rows, :2] = x[rows, :2] + (mean[rows, :2] - m0[rows, :2])
        turn = mean[rows, 2] - m0[rows, 2]
        out[rows, 2] = libm.arctan2(libm.sin(x[rows, 2] + turn), libm.cos(x[rows, 2] + turn))
        grow = np.maximum(np.diagonal(cov[rows] - c0[rows], axis1=1, axis2=2), 0.0)
        new_cov[rows] = p[rows] + grow[:, :, None] * np.eye(3)[None]
        # the sweeps still in flight were taken after this one: the estimates kept of
        # their instants move by the same correction, which they would otherwise make
        # again, and their covariances become this correction's plus what the leader
        # added between the two instants
        for _, _, _, m1, c1 in self.pending:
            m1[rows] += out[rows] - mean[rows]
            step = np.maximum(np.diagonal(c1[rows] - c0[rows], axis1=1, axis2=2), 0.0)
            c1[rows] = p[rows] + step[:, :, None] * np.eye(3)[None]
        for k in range(1, self.n1):
            if np.isfinite(ranges[k]).any():
                self.scans_used[k] += 1
                self.last_scan[k] = taken
        return ranges, out, new_cov, x, p

    def log(self) -> CommsLog:
        """What crossed the link so far, as a `CommsLog`."""
        pending = np.zeros(self.n1, dtype=np.int64)
        for _, _, ranges, _, _ in self.pending:
            pending[1:] += np.isfinite(ranges[1:]).any(axis=1)
        return CommsLog(
            self.delay,
            self.loss,
            self.scans_sent.copy(),
            self.scans_lost.copy(),
            self.scans_used.copy(),
            self.last_scan.copy(),
            pending,
            self.commands_sent.copy(),
            self.commands_lost.copy(),
            self.command_delay,
        )
