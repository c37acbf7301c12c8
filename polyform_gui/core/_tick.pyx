# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""The engine's tick: one compiled call moves every robot through one ``motion.dt``.

DESIGN's execution loop is a loop over ticks whose body is compiled and whose rare
events are Python's. `Tick.tick` is that body for the motion, in the order
`simulation._Execution.run` documents:

1. who wants to move (the states, and for a sequential method the queue's head and the
   robots let go early);
2. pure pursuit for each of them from the leader's estimate (`_guidance.steer_c`);
3. every ``supervision_interval``, the leader's check of a scene without obstacles
   (`_supervision.supervise_c`) and, when it changes nothing but who waits how long,
   its bookkeeping (who is cleared, at what speed, how long each has waited, how many
   checks in a row nobody could move);
4. the commands of those not cleared set to zero, the others held at the speed they
   were cleared at; the test for a follower too far off its path;
5. the wheel slip drawn (one ``standard_normal`` call of the run's generator filling a
   (3, n) array: the same values, in the same order, as ``standard_normal((2, n))``
   then ``standard_normal(n)``), the true robots moved on their exact arcs and the
   estimates predicted (`_kinematics.move_and_predict_c`);
6. the closest approach of any two true robots and whether any touch
   (`_supervision.close_pairs_c`);
7. unless a sweep completes in this tick, the arrival test (`_kinematics.arrivals_c`)
   and whether every follower is done.

The call stops and returns a code where Python has work to do, and Python calls it
again to go on from there (``resume``): nobody wants to move (closed loop: the run may
be over; open loop: a correction round), a check that changes more than waiting times
(a follower starts or stops waiting, one is to be routed round, a queued robot is in the
way; in a scene with obstacles every check), nobody able to move for `_DEADLOCK` checks,
a follower off its path. The code of a finished tick carries flags for what Python
records: two robots touching (or touching before, or obstacles to check), arrivals and
estimates that left the tolerance (their events), every follower done. Sweeps and their
corrections, identification searches, re-planning and the frames stay Python's.

The arrays the tick works on belong to the execution (`bind` takes them; Python binds
again whenever it has run, since it may have replaced some); the scratch arrays and the
results Python reads (`active`, ``v``, ``w``, ``cross``, the check's, the arrivals') are
the tick's own.

The boundary is where profiling put it. On seeded runs, Python between the compiled
steps cost about 0.1 ms of CPU a tick at 7 followers, three times the steps themselves;
the tick takes 7 us there and 0.1 ms at 100 followers (steering and the check the most
of it). What stays Python runs in 5-7 % of the ticks and is mostly re-planning around
standing robots, or is the sweep's correction, the largest cost of a tick that has one.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport NAN
from libc.stdint cimport int8_t, int64_t
from numpy cimport npy_bool

from polyform_gui.core._guidance cimport steer_c
from polyform_gui.core._kinematics cimport arrivals_c, move_and_predict_c
from polyform_gui.core._supervision cimport close_pairs_c, supervise_c

cnp.import_array()

# What a call returns: where it stopped for Python (below MOVED), or a finished tick.
cdef enum:
    _DONE = 1  # closed loop, nobody wants to move and every follower is done: the run ends
    _CORRECT = 2  # open loop, nobody wants to move: a correction round (then RESUME_ACTIVE)
    _SUPERVISE = 3  # the check is Python's (then RESUME_HOLD)
    _DEADLOCK = 4  # nobody could move for the deadlock's number of checks (then RESUME_HOLD)
    _REPLAN = 5  # a follower is off its path (then RESUME_MOVE)
    _MOVED = 16  # the tick moved every robot; flags below
    # flags of a finished tick
    _CONTACT = 32  # Python looks at contacts (robots touching now or before; obstacles)
    _ARRIVALS = 64  # arrivals or estimates that left the tolerance: `new` and `lost`
    _FINISHED = 128  # every follower is done (arrived or lost)
    _CHECKED = 256  # the arrival test ran (no sweep in this tick)
    # where a call starts
    _START = 0
    _RESUME_ACTIVE = 1  # after a correction round: who wants to move, again, and on
    _RESUME_HOLD = 2  # after Python's check: the commands held, then on
    _RESUME_MOVE = 3  # after re-planning: the motion, then on

DONE = _DONE
CORRECT = _CORRECT
SUPERVISE = _SUPERVISE
DEADLOCK = _DEADLOCK
REPLAN = _REPLAN
MOVED = _MOVED
CONTACT = _CONTACT
ARRIVALS = _ARRIVALS
FINISHED = _FINISHED
CHECKED = _CHECKED
START = _START
RESUME_ACTIVE = _RESUME_ACTIVE
RESUME_HOLD = _RESUME_HOLD
RESUME_MOVE = _RESUME_MOVE


cdef inline double _np_min(double a, double b) noexcept nogil:
    """``np.minimum(a, b)``: a nan of either wins."""
    return a if (a <= b or a != a) else b


cdef class Tick:
    """The tick of one execution: its constants, its scratch arrays, the views of the
    execution's arrays (`bind`), and the counters that live across ticks (``idle``,
    ``min_sep``, ``contacts_pending``)."""

    # constants
    cdef Py_ssize_t n1, every, window, span, patience, max_replans, deadlock
    cdef double dt, lookahead, wheel_radius, axle, max_wheel_speed, v_max
    cdef double slow_down, creep, aligned, turn_in_place, replan_distance
    cdef double travel, turn, clear, hard, slack, unseen_doubt
    cdef double[::1] _doubt_sigma, _priority
    cdef double stop, tol, confidence, contact
    cdef bint closed, hold, obstacles
    cdef int moving, waiting, settling, arrived
    cdef npy_bool[::1] wants_to_move, on_vertex, finished
    cdef double[::1] taus, vmax
    cdef int64_t[::1] queue
    cdef object normal
    cdef tuple _bound
    # the execution's arrays
    cdef double[:, ::1] true, mean, goal, unseen
    cdef double[:, :, ::1] cov, trans
    cdef npy_bool[::1] tracked, cleared, spinning, promoted
    cdef int8_t[::1] state
    cdef const double[:, :, ::1] xy
    cdef const double[:, ::1] s
    cdef const int64_t[::1] count, replans
    cdef const int64_t[:, ::1] corner
    cdef int64_t[::1] progress, waited
    cdef double[::1] cleared_speed, travelled, arrived_at
    # scratch and results
    cdef npy_bool[::1] _active, _go, _new, _lost
    cdef int64_t[::1] _rows
    cdef Py_ssize_t nrows
    cdef double[::1] _v, _w, _cross, _to_goal
    cdef double[:, ::1] _here
    cdef double[:, :, ::1] _future
    cdef double[::1] _doubt, _remaining
    cdef npy_bool[::1] _movers, _ok_all, _conflicted
    cdef npy_bool[:, ::1] _vs_future, _vs_standing
    cdef int64_t[::1] _order, _rank, _pa, _pb
    cdef double[::1] _pd
    cdef public object active, v, w, cross, ok_all, vs_standing, here, remaining, new, lost
    # per known robot, how many standard deviations of doubt the check adds (Python lowers
    # it for the robots of a deadlock: `simulation._Execution._relax_doubt`)
    cdef public object doubt_sigma
    # per known robot, seconds added to its remaining travel in the priority rule (Python
    # raises it for the robot another yields to: `simulation._Execution._yield`)
    cdef public object priority
    cdef object z
    # the Wi-Fi's commands (`comms.Link`): in flight (a ring of delay + 1 ticks' (v, w)),
    # the newest arrived per follower, the loss draws, and the scratch of the second
    # motion call (the leader's prediction from what it sent)
    cdef bint comms
    cdef Py_ssize_t cmd_delay
    cdef double cmd_loss
    cdef object comms_random
    cdef double[:, :, ::1] _ring
    cdef double[::1] _vh, _wh, _vp, _wp, _vq, _wq, _u, _scratch_travelled
    cdef double[:, ::1] _scratch_true, _scratch_mean
    cdef double[:, :, ::1] _scratch_cov, _no_trans
    cdef npy_bool[::1] _untracked
    cdef int64_t[::1] _cmd_sent, _cmd_lost
    cdef public long idle
    cdef public double min_sep
    cdef public bint contacts_pending

    def __init__(
        self, Py_ssize_t n1, *, rng, double dt, Py_ssize_t every, taus, bint closed,
        bint hold, bint obstacles, double lookahead, double wheel_radius, double axle,
        double max_wheel_speed, double v_max, vmax, Py_ssize_t window, Py_ssize_t span,
        double slow_down, double creep, double aligned, double turn_in_place,
        double replan_distance, double travel, double turn, double clear, double hard,
        double slack, double doubt_sigma, double unseen_doubt, Py_ssize_t patience,
        Py_ssize_t max_replans, Py_ssize_t deadlock, double stop, double tol,
        double confidence, double contact, wants_to_move, on_vertex, finished, queue,
        int moving, int waiting, int settling, int arrived, double min_sep, comms=None,
    ):
        self.n1 = n1
        self.normal = rng.standard_normal
        self.dt = dt
        self.every = every
        self.taus = np.ascontiguousarray(taus, dtype=np.float64)
        self.closed = closed
        self.hold = hold
        self.obstacles = obstacles
        self.lookahead = lookahead
        self.wheel_radius = wheel_radius
        self.axle = axle
        self.max_wheel_speed = max_wheel_speed
        self.v_max = v_max
        self.vmax = np.ascontiguousarray(vmax, dtype=np.float64)
        self.window = window
        self.span = span
        self.slow_down = slow_down
        self.creep = creep
        self.aligned = aligned
        self.turn_in_place = turn_in_place
        self.replan_distance = replan_distance
        self.travel = travel
        self.turn = turn
        self.clear = clear
        self.hard = hard
        self.slack = slack
        self.doubt_sigma = np.full(n1, doubt_sigma)
        self._doubt_sigma = self.doubt_sigma
        self.priority = np.zeros(n1)
        self._priority = self.priority
        self.unseen_doubt = unseen_doubt
        self.patience = patience
        self.max_replans = max_replans
        self.deadlock = deadlock
        self.stop = stop
        self.tol = tol
        self.confidence = confidence
        self.contact = contact
        self.wants_to_move = np.ascontiguousarray(wants_to_move, dtype=np.bool_)
        self.on_vertex = np.ascontiguousarray(on_vertex, dtype=np.bool_)
        self.finished = np.ascontiguousarray(finished, dtype=np.bool_)
        self.queue = np.ascontiguousarray(queue, dtype=np.int64)
        self.moving = moving
        self.waiting = waiting
        self.settling = settling
        self.arrived = arrived
        self.min_sep = min_sep
        self.idle = 0
        self.contacts_pending = False
        self.active = np.zeros(n1, np.bool_)
        self._active = self.active
        self._go = np.zeros(n1, np.bool_)
        self._rows = np.zeros(n1, np.int64)
        self.nrows = 0
        self.v = np.zeros(n1)
        self.w = np.zeros(n1)
        self.cross = np.zeros(n1)
        self._v = self.v
        self._w = self.w
        self._cross = self.cross
        self._to_goal = np.zeros(n1)
        self.new = np.zeros(n1, np.bool_)
        self.lost = np.zeros(n1, np.bool_)
        self._new = self.new
        self._lost = self.lost
        self.z = np.zeros((3, n1))
        self.comms = comms is not None
        if self.comms:
            self.cmd_delay, self.cmd_loss, self.comms_random, sent, lost = comms
            self._cmd_sent = sent
            self._cmd_lost = lost
            self._ring = np.zeros((self.cmd_delay + 1, n1, 2))
            self._vh = np.zeros(n1)
            self._wh = np.zeros(n1)
            self._vp = np.zeros(n1)
            self._wp = np.zeros(n1)
            self._vq = np.zeros(n1)
            self._wq = np.zeros(n1)
            self._u = np.zeros(n1)
            self._scratch_travelled = np.zeros(n1)
            self._scratch_true = np.zeros((n1, 3))
            self._scratch_mean = np.zeros((n1, 3))
            self._scratch_cov = np.zeros((n1, 3, 3))
            self._no_trans = np.zeros((0, 3, 3))
            self._untracked = np.zeros(n1, np.bool_)
        self._pa = np.zeros(0, np.int64)
        self._pb = np.zeros(0, np.int64)
        self._pd = np.zeros(0)
        self._check_space(0)

    def _check_space(self, Py_ssize_t u):
        """The check's arrays for n1 + u robots (u seen but not identified)."""
        cdef Py_ssize_t n = self.n1 + u, ns = self.taus.shape[0]
        self.here = np.zeros((n, 3))
        self.remaining = np.zeros(n)
        self.ok_all = np.zeros(n, np.bool_)
        self.vs_standing = np.zeros((n, n), np.bool_)
        self._here = self.here
        self._remaining = self.remaining
        self._ok_all = self.ok_all
        self._vs_standing = self.vs_standing
        self._future = np.zeros((n, ns, 2))
        self._doubt = np.zeros(n)
        self._movers = np.zeros(n, np.bool_)
        self._conflicted = np.zeros(n, np.bool_)
        self._vs_future = np.zeros((n, n), np.bool_)
        self._order = np.zeros(n, np.int64)
        self._rank = np.zeros(n, np.int64)

    def bind(
        self, true, mean, cov, tracked, state, goal, xy, s, count, corner, progress,
        spinning, cleared, cleared_speed, waited, replans, travelled, arrived_at, trans,
        unseen, promoted,
    ):
        """Take the execution's arrays (C-contiguous, of the engine's dtypes: the ones it
        changes in place cannot be copies); those bound already are kept."""
        cdef tuple now = (
            true, mean, cov, tracked, state, goal, xy, s, count, corner, progress, spinning,
            cleared, cleared_speed, waited, replans, travelled, arrived_at, trans, unseen,
            promoted,
        )
        cdef tuple was = self._bound
        cdef Py_ssize_t i
        for i in range(21):
            if was is not None and now[i] is was[i]:
                continue
            if i == 0:
                self.true = true
            elif i == 1:
                self.mean = mean
            elif i == 2:
                self.cov = cov
            elif i == 3:
                self.tracked = tracked
            elif i == 4:
                self.state = state
            elif i == 5:
                self.goal = goal
            elif i == 6:
                self.xy = xy
            elif i == 7:
                self.s = s
            elif i == 8:
                self.count = count
            elif i == 9:
                self.corner = corner
            elif i == 10:
                self.progress = progress
            elif i == 11:
                self.spinning = spinning
            elif i == 12:
                self.cleared = cleared
            elif i == 13:
                self.cleared_speed = cleared_speed
            elif i == 14:
                self.waited = waited
            elif i == 15:
                self.replans = replans
            elif i == 16:
                self.travelled = travelled
            elif i == 17:
                self.arrived_at = arrived_at
            elif i == 18:
                self.trans = trans
            elif i == 19:
                self.unseen = unseen
            else:
                self.promoted = promoted
        self._bound = now
        if self._here.shape[0] != self.n1 + self.unseen.shape[0]:
            self._check_space(self.unseen.shape[0])

    cdef void _who_moves(self) noexcept:
        """`active`: who wants to move; with a queue, its first such robot and those
        let go early that want to."""
        cdef Py_ssize_t k, i, n1 = self.n1
        cdef bint want
        if self.queue.shape[0] == 0:
            for k in range(n1):
                self._active[k] = self.wants_to_move[self.state[k]]
        else:
            for k in range(n1):
                self._active[k] = self.promoted[k] and self.wants_to_move[self.state[k]]
            for i in range(self.queue.shape[0]):
                k = self.queue[i]
                if self.wants_to_move[self.state[k]]:
                    self._active[k] = True
                    break
        self.nrows = 0
        for k in range(n1):
            if self._active[k]:
                self._rows[self.nrows] = k
                self.nrows += 1

    cdef bint _done(self) noexcept:
        cdef Py_ssize_t k
        for k in range(1, self.n1):
            if not self.finished[self.state[k]]:
                return False
        return True

    cdef int _check(self) noexcept:
        """The check of a scene without obstacles and its bookkeeping: SUPERVISE when it
        does more than that (Python's `_after_check` takes it from the arrays), DEADLOCK
        when nobody could move for too long, else 0."""
        cdef Py_ssize_t n1 = self.n1, n = self._here.shape[0], k, j
        cdef bint any_ok = False, any_active = False, python = False, blocked, go, stop
        cdef bint waiting
        supervise_c(
            self.mean, self.tracked, self.cov, self.closed, self._v, self._w, self.taus,
            self._active, self.s, self.count, self.progress, self.v_max, self.unseen,
            self._doubt_sigma, self._priority, self.unseen_doubt, self.clear, self.hard,
            self.slack,
            self._here, self._future, self._doubt, self._remaining, self._movers,
            self._vs_future, self._vs_standing, self._ok_all, self._order, self._rank,
            self._conflicted,
        )
        for k in range(n1):
            any_ok = any_ok or self._ok_all[k]
            any_active = any_active or self._active[k]
        for k in range(n1):
            if not self._active[k] or self._ok_all[k]:
                continue
            if any_ok and self.waited[k] < self.patience:
                continue
            # a stuck follower: the queue's rule, or the re-route round who stands
            if self.queue.shape[0] > 0 and not any_ok:
                python = True
                break
            if self.replans[k] >= self.max_replans:
                continue
            blocked = False
            for j in range(n):
                if self._vs_standing[k, j] and self._ok_all[j]:
                    blocked = True  # someone in the way is about to move
                    break
            if not blocked:
                python = True
                break
        if not python:
            for k in range(n1):
                go = self._active[k] and self._ok_all[k]
                stop = self._active[k] and not self._ok_all[k]
                waiting = self.state[k] == self.waiting
                if (go and waiting) or (stop and not waiting):
                    python = True  # a wait or a resume to record
                    break
        if python:
            return _SUPERVISE
        for k in range(n1):
            if self._active[k]:
                if self._ok_all[k]:
                    self.waited[k] = 0
                    self.state[k] = <int8_t>self.moving
                else:
                    self.waited[k] += 1
                    self.state[k] = <int8_t>self.waiting
            self.cleared[k] = self._ok_all[k]
            self.cleared_speed[k] = self._v[k] if self._ok_all[k] else 0.0
        self.idle = 0 if (any_ok or not any_active) else self.idle + 1
        if self.idle >= self.deadlock:
            return _DEADLOCK
        return 0

    def tick(self, Py_ssize_t tick, bint sweep, int resume=_START):
        """Tick ``tick`` (1, 2, ...) from ``resume``; ``sweep``: a sweep completes in it
        (Python then runs the arrival test after the correction). Returns a code."""
        cdef Py_ssize_t n1 = self.n1, i, k
        cdef double t = tick * self.dt
        cdef int code, flags = _MOVED
        cdef bint anyone, off = False
        cdef Py_ssize_t found
        cdef double low
        cdef double[:, ::1] z
        if resume == _START or resume == _RESUME_ACTIVE:
            self._who_moves()
            if resume == _START and self.nrows == 0:
                if not self.closed:
                    return _CORRECT
                if self._done():
                    return _DONE
                # nobody moves; followers settle on their vertices as sweeps come in
            for k in range(n1):
                self._v[k] = 0.0
                self._w[k] = 0.0
            steer_c(
                self.xy, self.s, self.count, self.corner, self.progress, self.spinning,
                self._rows[: self.nrows], True, self.mean, self.goal, self.lookahead,
                self.vmax, self.wheel_radius, self.axle, self.max_wheel_speed,
                self.window, self.span, self.slow_down, self.creep, self.aligned,
                self.turn_in_place, self._v, self._w, self._cross, self._to_goal,
            )
            if (tick - 1) % self.every == 0:
                if self.obstacles:
                    return _SUPERVISE
                code = self._check()
                if code:
                    return code
            resume = _RESUME_HOLD
        if resume == _RESUME_HOLD:
            for k in range(n1):
                self._go[k] = self.cleared[k] and self._active[k]
                if not self._go[k]:
                    self._v[k] = 0.0
                    self._w[k] = 0.0
                if self.hold:  # no faster than the last check cleared
                    self._v[k] = _np_min(self._v[k], self.cleared_speed[k])
            for i in range(self.nrows):
                k = self._rows[i]
                if self._cross[k] > self.replan_distance and self._go[k]:
                    return _REPLAN
        # the slip, drawn as `estimation.odometry_draw` draws it; then the motion and the
        # prediction (`estimation.predict`)
        self.normal(out=self.z)
        z = self.z
        if self.comms:
            self._send(tick)
            # the true robots drive the commands that arrived; the leader predicts from
            # the commands due to arrive now (it cannot know which were lost; its scratch
            # copy of the truth moves with them)
            move_and_predict_c(
                self.true, self._scratch_mean, self._scratch_cov, self._untracked, self._vh,
                self._wh, z[:2], z[2], self.travelled, self.axle, self.dt, self.travel,
                self.turn, self._no_trans,
            )  # fmt: skip
            move_and_predict_c(
                self._scratch_true, self.mean, self.cov, self.tracked, self._vp, self._wp,
                z[:2], z[2], self._scratch_travelled, self.axle, self.dt, self.travel,
                self.turn, self.trans,
            )  # fmt: skip
            self._loss_doubt()
        else:
            move_and_predict_c(
                self.true, self.mean, self.cov, self.tracked, self._v, self._w, z[:2], z[2],
                self.travelled, self.axle, self.dt, self.travel, self.turn, self.trans,
            )
        found = 0
        low = close_pairs_c(self.true, self.contact, self._pa, self._pb, self._pd, &found)
        if n1 > 1 and low < self.min_sep:
            self.min_sep = low
        if found > 0 or self.contacts_pending or self.obstacles:
            flags |= _CONTACT
        if sweep:
            return flags
        return flags | self._arrivals(t)

    cdef void _send(self, Py_ssize_t tick):
        """The commands of tick ``tick`` go out; those sent ``cmd_delay`` ticks ago
        arrive, each lost when its uniform draw is below the loss (one draw per robot
        and tick), and each follower drives the newest that arrived (`_vh`, `_wh`); the
        leader predicts each follower's motion from the command due now (`_vp`, `_wp`):
        it knows the delay, not which commands were lost."""
        cdef Py_ssize_t k, d = self.cmd_delay, slot = tick % (d + 1), back
        for k in range(self.n1):
            self._ring[slot, k, 0] = self._v[k]
            self._ring[slot, k, 1] = self._w[k]
        self.comms_random(out=np.asarray(self._u))
        if tick - d < 1:
            return  # nothing sent long enough ago: the followers stand
        back = (tick - d) % (d + 1)
        for k in range(1, self.n1):
            self._vp[k] = self._ring[back, k, 0]
            self._wp[k] = self._ring[back, k, 1]
            self._cmd_sent[k] += 1
            if self._u[k] < self.cmd_loss:
                self._cmd_lost[k] += 1
                continue
            self._vh[k] = self._ring[back, k, 0]
            self._wh[k] = self._ring[back, k, 1]

    cdef void _loss_doubt(self) noexcept:
        """The leader's doubt about a lost command: with probability ``cmd_loss`` the
        follower drove the command before instead of the one due, so each variance of
        its estimate grows by the loss times the square of what that would change in
        one tick (position by the speeds' difference, heading by the turn rates')."""
        cdef Py_ssize_t k
        cdef double dv, dw
        if self.cmd_loss <= 0.0:
            return
        for k in range(1, self.n1):
            dv = (self._vp[k] - self._vq[k]) * self.dt
            dw = (self._wp[k] - self._wq[k]) * self.dt
            self._vq[k] = self._vp[k]
            self._wq[k] = self._wp[k]
            if not self.tracked[k]:
                continue
            self.cov[k, 0, 0] += self.cmd_loss * dv * dv
            self.cov[k, 1, 1] += self.cmd_loss * dv * dv
            self.cov[k, 2, 2] += self.cmd_loss * dw * dw

    def arrivals(self, Py_ssize_t tick):
        """The arrival test of tick ``tick`` (after a sweep's correction): its flags."""
        return self._arrivals(tick * self.dt)

    cdef int _arrivals(self, double t) noexcept:
        """The arrival test, and who arrived when (`simulation._Execution._check_arrivals`):
        CHECKED, and ARRIVALS, FINISHED where they hold."""
        cdef Py_ssize_t k
        cdef int flags = _CHECKED
        arrivals_c(
            self.mean, self.goal, self.cov, self.state, self.tracked, self.closed,
            self.stop, self.tol, self.confidence, self.wants_to_move, self.on_vertex,
            self.settling, self.arrived, self.moving, self._new, self._lost,
        )
        for k in range(self.n1):
            if self._new[k]:
                flags |= _ARRIVALS
                self.arrived_at[k] = t
            if self._lost[k]:
                flags |= _ARRIVALS
                self.arrived_at[k] = NAN
                self.progress[k] = 0
        if self._done():
            flags |= _FINISHED
        return flags
