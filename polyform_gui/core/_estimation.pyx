# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""The closed loop's per-sweep estimation, compiled: hits, gating, the Gauss-Newton /
Huber correction, the joint or per-follower update and the covariance (`estimation`).

One call, `correct_sweep`, does a whole sweep's correction: every known robot's hits on
every other (`sweep_hits`), then either one 3 x 3 update per follower and its blocks
(`correct`, leader-only localisation, or a team beyond `estimation.JOINT_UP_TO`) or the
full filter over every tracked follower (`predict_joint`, then `correct_joint`). A
second call, `track_checks`, tells whether the sweep's track-integrity checks forget
anyone (two estimates on one disc, an update that moved too far, a follower the leader's
beams saw through); where it does, Python does that work. Python
chooses the mode and keeps the filter's state (`simulation._Sensor`); the
functions below it are also callable one by one, each with the signature and results
of the numpy, scipy or numba code it replaced.

Arithmetic. Every result is the same bits on every CPU, and each sum runs in a fixed
order:

- The loops (hits, gates, residuals, the normal equations' sums hit by hit and slot by
  slot, the angle wrap with Python's float modulo) do the operations of the numpy they
  replaced, in its order, with the engine's sin, cos, atan2, asin, hypot (``pf_math.h``).
- ``np.einsum`` without ``optimize`` (the priors' three-term products, `update_distances`)
  is numpy's own loop, emulated: two lanes (its SSE2 vectors, no fused multiply-add),
  eight terms at a time, the lanes added at the end (`_einsum_dot`).
- `predict_joint`'s products are each a chain of fused multiply-adds, exact on every
  CPU: the FMA instruction where the CPU has it, else the C library's ``fma``
  (`pf_predict_joint`).
- The linear algebra (the 3 x 3 solves and inverses, the Cholesky factor, solve and
  inverse of the normal matrices and of the prior, the prior's information times the
  step) is `_linalg`'s: plain loops in a fixed order, no BLAS or LAPACK, whose kernels
  (and so their last bits) OpenBLAS picks by the CPU. The covariance blocks come from the
  inverse of the factor (`_inverse_blocks_p`) at every team size.
"""

import numpy as np

cimport cython
cimport numpy as cnp
from libc.math cimport M_PI, ceil, copysign, fabs, floor, fmod, isfinite, sqrt
from libc.stdlib cimport free, malloc
from libc.string cimport memcpy, memset

from polyform_gui.core._pfmath cimport (
    pf_sincos as sincos,
    pf_asin as asin,
    pf_atan2 as atan2,
    pf_cos as cos,
    pf_hypot as hypot,
    pf_sin as sin,
)
from polyform_gui.core._linalg cimport (
    chol_factor,
    chol_inverse,
    chol_inverse_blocks,
    chol_solve,
    dot,
    solve3,
)

cnp.import_array()

ctypedef cnp.int64_t i64

cdef enum:
    _DENSE = 0  # H[i, j] at i * size + j
    _DENSE_T = 1  # H[i, j] at j * size + i: the C array's memory is H, column-major
    _BLOCKS = 2  # only the diagonal 3 x 3 blocks, block k at 9 k
    # as _DENSE_T, but a finite hit adds to the memory's upper triangle alone (row <=
    # column), all that `_linalg.chol_factor` and the solves after it read; each entry
    # there gets the same additions in the same order as under _DENSE_T
    _UPPER_T = 3

cdef double _TWO_PI = 2.0 * M_PI


# ---------------------------------------------------------------- scalar helpers


cdef inline double _max(double a, double b) noexcept nogil:
    """Python's ``max(a, b)``: b only where b > a (nan in a stays)."""
    return b if b > a else a


cdef inline double _min(double a, double b) noexcept nogil:
    """Python's ``min(a, b)``: b only where b < a."""
    return b if b < a else a


cdef inline double _pymod(double a, double b) noexcept nogil:
    """Python's (and numpy's) float ``a % b``: the sign of b."""
    cdef double m = fmod(a, b)
    if m != 0.0:  # nan is true, as in Python
        if (b < 0.0) != (m < 0.0):
            m += b
    else:
        m = copysign(0.0, b)
    return m


@cython.cdivision(True)
cdef inline Py_ssize_t _imod(Py_ssize_t a, Py_ssize_t n) noexcept nogil:
    """Python's integer ``a % n`` for n > 0."""
    cdef Py_ssize_t r = a % n
    if r < 0:
        r += n
    return r


cdef double wrap(double a) noexcept nogil:
    """`geometry.wrap_angle`: (a + pi) % 2 pi - pi."""
    return _pymod(a + M_PI, _TWO_PI) - M_PI


cdef inline double _np_max0(double x) noexcept nogil:
    """``np.maximum(x, 0.0)``: nan stays nan, and -0.0 stays -0.0."""
    return x if (x >= 0.0 or x != x) else 0.0


cdef inline double _einsum_dot(const double* x, Py_ssize_t sx, const double* y,
                               Py_ssize_t sy, Py_ssize_t n) noexcept nogil:
    """``np.einsum``'s sum of x[k] y[k] over k (numpy's contiguous two-operand reduction,
    ``sum_of_products_contig_contig_outstride0_two``, at two lanes without fused
    multiply-add): lane l sums the terms k = l mod 2, eight terms at a time as
    x0 y0 + (x2 y2 + (x4 y4 + (x6 y6 + lane))), then the rest one pair at a time; the
    lanes are added last, and the total to the zeroed output."""
    cdef double l0 = 0.0
    cdef double l1 = 0.0
    cdef Py_ssize_t k = 0
    while n - k >= 8:
        l0 = x[k * sx] * y[k * sy] + (x[(k + 2) * sx] * y[(k + 2) * sy] + (
            x[(k + 4) * sx] * y[(k + 4) * sy] + (x[(k + 6) * sx] * y[(k + 6) * sy] + l0)))
        l1 = x[(k + 1) * sx] * y[(k + 1) * sy] + (x[(k + 3) * sx] * y[(k + 3) * sy] + (
            x[(k + 5) * sx] * y[(k + 5) * sy] + (x[(k + 7) * sx] * y[(k + 7) * sy] + l1)))
        k += 8
    while k < n:
        l0 = x[k * sx] * y[k * sy] + l0
        if k + 1 < n:
            l1 = x[(k + 1) * sx] * y[(k + 1) * sy] + l1
        k += 2
    return 0.0 + (l0 + l1)


cdef extern from *:
    """
    /* Whole-matrix passes in vector registers where the CPU has AVX2 (pf_clones.h),
       each element by itself, so the bits are the same either way. pf_all_finite: x - x
       is +0.0 (all bits zero) for every finite x and a NaN for an infinity or a NaN, so
       the OR of those bits is zero exactly when every entry is finite. pf_add_into:
       dst[i] = dst[i] + src[i]. pf_sym_gather: P[i, j] = 0.5 (J[idx[i], idx[j]] +
       J[idx[j], idx[i]]), in tiles, so that the transposed reads stay in the cache. */
    #include <stdint.h>
    #include <string.h>
    #include "pf_clones.h"
    PF_CLONES_AVX2 static int pf_all_finite(const double* __restrict a, Py_ssize_t n) {
        uint64_t bad = 0;
        for (Py_ssize_t i = 0; i < n; i++) {
            double z = a[i] - a[i];
            uint64_t b;
            memcpy(&b, &z, sizeof b);
            bad |= b;
        }
        return bad == 0;
    }
    PF_CLONES_AVX2 static void pf_add_into(double* __restrict dst, const double* __restrict src,
                                          Py_ssize_t n) {
        for (Py_ssize_t i = 0; i < n; i++)
            dst[i] = dst[i] + src[i];
    }
    static void pf_sym_gather(const double* __restrict J, Py_ssize_t nj,
                              const npy_int64* __restrict idx, Py_ssize_t size,
                              double* __restrict P) {
        const Py_ssize_t T = 32;
        for (Py_ssize_t i0 = 0; i0 < size; i0 += T) {
            Py_ssize_t i1 = i0 + T < size ? i0 + T : size;
            for (Py_ssize_t j0 = 0; j0 < size; j0 += T) {
                Py_ssize_t j1 = j0 + T < size ? j0 + T : size;
                for (Py_ssize_t i = i0; i < i1; i++) {
                    const double* row = J + idx[i] * nj;
                    for (Py_ssize_t j = j0; j < j1; j++)
                        P[i * size + j] = 0.5 * (row[idx[j]] + J[idx[j] * nj + idx[i]]);
                }
            }
        }
    }
    """
    bint _all_finite_p "pf_all_finite"(const double* a, Py_ssize_t n) noexcept nogil
    void _add_into "pf_add_into"(double* dst, const double* src, Py_ssize_t n) noexcept nogil
    void _sym_gather "pf_sym_gather"(const double* J, Py_ssize_t nj, const i64* idx,
                                     Py_ssize_t size, double* P) noexcept nogil


def _linalg_error(msg):
    from numpy.linalg import LinAlgError

    return LinAlgError(msg)


_NOT_FINITE = "array must not contain infs or NaNs"


def _not_pd(int info):
    return _linalg_error(f"{info}-th leading minor of the array is not positive definite")


cdef inline object _u8(object a):
    """A bool (or 0/1) array's bytes, as the uint8 memoryviews take them."""
    arr = np.ascontiguousarray(a)
    if arr.dtype != np.bool_ and arr.dtype != np.uint8:
        arr = arr.astype(np.bool_)
    return arr.view(np.uint8)


cdef inline object _f64(object a):
    return np.ascontiguousarray(a, dtype=np.float64)


cdef inline object _i64(object a):
    return np.ascontiguousarray(a, dtype=np.int64)


# The data of an array made here (C-contiguous, of the type named), for the loops to
# index without a typed memoryview: acquiring one costs thousands of instructions, some
# 70 a sweep. The array's variable keeps the memory alive.
cdef inline double* _dp(object a):
    return <double*>cnp.PyArray_DATA(<cnp.ndarray>a)


cdef inline i64* _ip(object a):
    return <i64*>cnp.PyArray_DATA(<cnp.ndarray>a)


cdef inline unsigned char* _bp(object a):
    return <unsigned char*>cnp.PyArray_DATA(<cnp.ndarray>a)


# ---------------------------------------------------------------- hits


cdef tuple gate_pairs_c(const i64[::1] scanners, const unsigned char[:, ::1] targets_of,
                        const double[:, ::1] mean, const double[:, :, ::1] cov,
                        double radius, double max_range):
    cdef Py_ssize_t nk = targets_of.shape[0], n = targets_of.shape[1]
    cdef Py_ssize_t total = 0, k, b, m = 0
    cdef i64 a
    cdef double rx, ry, d, var, g
    for k in range(nk):
        for b in range(n):
            total += targets_of[k, b]
    kk_a = np.empty(total, np.int64)
    aa_a = np.empty(total, np.int64)
    bb_a = np.empty(total, np.int64)
    rel_a = np.empty((total, 2))
    dist_a = np.empty(total)
    gate_a = np.empty(total)
    cdef i64* kk = _ip(kk_a)
    cdef i64* aa = _ip(aa_a)
    cdef i64* bb = _ip(bb_a)
    cdef double* rel = _dp(rel_a)
    cdef double* dist = _dp(dist_a)
    cdef double* gate = _dp(gate_a)
    for k in range(nk):
        a = scanners[k]
        for b in range(n):
            if not targets_of[k, b]:
                continue
            rx = mean[b, 0] - mean[a, 0]
            ry = mean[b, 1] - mean[a, 1]
            d = hypot(rx, ry)
            var = cov[a, 0, 0] + cov[a, 1, 1] + cov[b, 0, 0] + cov[b, 1, 1] + d * d * cov[a, 2, 2]
            g = 3.0 * sqrt(var) + 1.0
            g = radius if radius <= g else g  # np.minimum(radius, g), nan kept
            if radius + g < d and d - radius - g < max_range:
                kk[m] = k
                aa[m] = a
                bb[m] = b
                rel[2 * m] = rx
                rel[2 * m + 1] = ry
                dist[m] = d
                gate[m] = g
                m += 1
    return kk_a[:m], aa_a[:m], bb_a[:m], rel_a[:m], dist_a[:m], gate_a[:m]


def gate_pairs(scanners, targets_of, mean, cov, double radius, double max_range):
    """The pairs `estimation.sightings` looks for hits of: (row k, scanner a, target b)
    for every True of ``targets_of`` in row order, with the relative position, distance
    and gate, kept where the target's disc lies beyond the scanner's and within range."""
    return gate_pairs_c(_i64(scanners), _u8(targets_of), _f64(mean), _f64(cov), radius,
                        max_range)


cdef bint range_rules_out(double rho, double dist, double radius, double gate,
                          double noise_frac, double sigma_floor,
                          double gate_sigma) noexcept nogil:
    cdef double sig = _max(noise_frac * rho, sigma_floor)
    cdef double bound = radius + gate + gate_sigma * sig
    return fabs(rho - dist) > bound + 1e-9 * (1.0 + rho + dist)


def _range_rules_out(double rho, double dist, double radius, double gate,
                     double noise_frac, double sigma_floor, double gate_sigma):
    """Whether range ``rho`` alone keeps a beam's point out of `_gated_hit`'s gate around
    a disc whose centre is ``dist`` from the scanner: the point lies ``rho`` from the
    scanner, so at least |rho - dist| from the centre (the triangle inequality), and its
    residual is at least that less the radius. True only when that bound clears the gate
    by a margin far above the rounding of `_gated_hit`'s own arithmetic, so that every
    beam it rules out is one `_gated_hit` would have turned down."""
    return range_rules_out(rho, dist, radius, gate, noise_frac, sigma_floor, gate_sigma)


cdef inline bint _gated_hit_c(double rho, Py_ssize_t beam, double step, double* beam_dir,
                              unsigned char* have, const double[:, ::1] mean, Py_ssize_t a,
                              Py_ssize_t b, double c, double s, double radius, double gate,
                              double noise_frac, double sigma_floor, double gate_sigma,
                              double* qx, double* qy, double* res,
                              double* sig) noexcept nogil:
    cdef double ang, wx, wy
    if not have[beam]:
        ang = beam * step
        sincos(ang, &beam_dir[2 * beam + 1], &beam_dir[2 * beam])
        have[beam] = True
    qx[0] = rho * beam_dir[2 * beam]
    qy[0] = rho * beam_dir[2 * beam + 1]
    wx = mean[a, 0] + c * qx[0] - s * qy[0]
    wy = mean[a, 1] + s * qx[0] + c * qy[0]
    res[0] = fabs(hypot(wx - mean[b, 0], wy - mean[b, 1]) - radius)
    sig[0] = _max(noise_frac * rho, sigma_floor)
    return res[0] <= gate + gate_sigma * sig[0]


def _gated_hit(double rho, Py_ssize_t beam, double step, beam_dir, have, mean,
               Py_ssize_t a, Py_ssize_t b, double c, double s, double radius, double gate,
               double noise_frac, double sigma_floor, double gate_sigma):
    """Range ``rho`` on ``beam`` of scanner a (c, s: its heading's cosine and sine) as a
    hit on b's disc: (within the gate, local point qx, qy, residual: how far the point
    lies from the disc's edge, sigma). The beam's direction in the scanner's frame is
    computed when first asked for and kept in ``beam_dir`` (n, 2) and ``have`` (n,)
    (both C-contiguous, written in place)."""
    cdef double[:, ::1] bd = beam_dir
    cdef unsigned char[::1] hv = np.asarray(have).view(np.uint8)
    cdef double qx, qy, res, sig
    ok = _gated_hit_c(rho, beam, step, &bd[0, 0], &hv[0], _f64(mean), a, b, c, s, radius,
                      gate, noise_frac, sigma_floor, gate_sigma, &qx, &qy, &res, &sig)
    return bool(ok), qx, qy, res, sig


cdef tuple sightings_c(const double* ranges, Py_ssize_t nrows, Py_ssize_t nb,
                       Py_ssize_t npair, const i64* kk, const i64* aa, const i64* bb,
                       const double* rel, const double* dist, const double* gate,
                       const double[:, ::1] mean, double radius, double step,
                       double noise_frac, double sigma_floor, double gate_sigma,
                       const unsigned char* dropped):
    """`sightings` on C arrays: ``ranges`` (nrows, nb), ``rel`` (npair, 2), the rest one
    entry a pair."""
    cdef Py_ssize_t t, u, beam, total = 0, m = 0, i, row, a, b, cnum, prev
    cdef double bearing, half, th, c, s, rho, qx, qy, res, sig
    cdef i64 lo_t
    lo_a = np.empty(npair, np.int64)
    cnt_a = np.empty(npair, np.int64)
    cdef i64* lo = _ip(lo_a)
    cdef i64* cnt = _ip(cnt_a)
    for t in range(npair):
        bearing = atan2(rel[2 * t + 1], rel[2 * t]) - mean[aa[t], 2]
        half = asin(_min(1.0, (radius + gate[t]) / dist[t]))
        lo[t] = <i64>ceil((bearing - half) / step)
        cnum = <i64>floor((bearing + half) / step) - lo[t] + 1
        cnum = cnum if cnum > 0 else 0
        cnt[t] = cnum if cnum < nb else nb
        if not dropped[t]:
            total += cnt[t]
    c_pair_a = np.empty(total, np.int64)
    c_beam_a = np.empty(total, np.int64)
    c_q_a = np.empty((total, 2))
    c_sig_a = np.empty(total)
    c_res_a = np.empty(total)
    best_a = np.full((nrows, nb), -1, np.int64)
    beam_dir_a = np.empty((nb, 2))
    have_a = np.zeros(nb, np.uint8)
    cdef i64* c_pair = _ip(c_pair_a)
    cdef i64* c_beam = _ip(c_beam_a)
    cdef double* c_q = _dp(c_q_a)
    cdef double* c_sig = _dp(c_sig_a)
    cdef double* c_res = _dp(c_res_a)
    cdef i64* best = _ip(best_a)  # (nrows, nb)
    cdef double* bdp = _dp(beam_dir_a) if nb > 0 else NULL
    cdef unsigned char* hvp = _bp(have_a) if nb > 0 else NULL
    for t in range(npair):
        if dropped[t]:
            continue
        a = aa[t]
        b = bb[t]
        row = kk[t]
        th = mean[a, 2]
        sincos(th, &s, &c)
        for u in range(cnt[t]):
            beam = _imod(lo[t] + u, nb)
            rho = ranges[row * nb + beam]
            if not isfinite(rho) or range_rules_out(
                rho, dist[t], radius, gate[t], noise_frac, sigma_floor, gate_sigma
            ):
                continue
            if not _gated_hit_c(rho, beam, step, bdp, hvp, mean, a, b, c, s, radius,
                                gate[t], noise_frac, sigma_floor, gate_sigma, &qx, &qy,
                                &res, &sig):
                continue
            c_pair[m] = t
            c_beam[m] = beam
            c_q[2 * m] = qx
            c_q[2 * m + 1] = qy
            c_sig[m] = sig
            c_res[m] = res
            prev = best[row * nb + beam]
            if prev < 0 or res < c_res[prev]:
                best[row * nb + beam] = m
            m += 1
    for t in range(npair):  # where a dropped pair's hit would have won a beam
        if not dropped[t]:
            continue
        a = aa[t]
        b = bb[t]
        row = kk[t]
        th = mean[a, 2]
        sincos(th, &s, &c)
        for u in range(cnt[t]):
            beam = _imod(lo[t] + u, nb)
            rho = ranges[row * nb + beam]
            prev = best[row * nb + beam]
            if prev < 0 or not isfinite(rho):
                continue
            if range_rules_out(rho, dist[t], radius, gate[t], noise_frac, sigma_floor,
                               gate_sigma):
                continue
            if not _gated_hit_c(rho, beam, step, bdp, hvp, mean, a, b, c, s, radius,
                                gate[t], noise_frac, sigma_floor, gate_sigma, &qx, &qy,
                                &res, &sig):
                continue
            if res < c_res[prev] or (res == c_res[prev] and t < c_pair[prev]):
                best[row * nb + beam] = -2  # that beam keeps nothing
    cdef Py_ssize_t nkeep = 0
    for i in range(m):
        if best[kk[c_pair[i]] * nb + c_beam[i]] == i:
            nkeep += 1
    pair_a = np.empty(nkeep, np.int64)
    beam_a = np.empty(nkeep, np.int64)
    q_a = np.empty((nkeep, 2))
    sig_a = np.empty(nkeep)
    cdef i64* o_pair = _ip(pair_a)
    cdef i64* o_beam = _ip(beam_a)
    cdef double* o_q = _dp(q_a)
    cdef double* o_sig = _dp(sig_a)
    cdef Py_ssize_t j = 0
    for i in range(m):
        if best[kk[c_pair[i]] * nb + c_beam[i]] == i:
            o_pair[j] = c_pair[i]
            o_beam[j] = c_beam[i]
            o_q[2 * j] = c_q[2 * i]
            o_q[2 * j + 1] = c_q[2 * i + 1]
            o_sig[j] = c_sig[i]
            j += 1
    return pair_a, beam_a, q_a, sig_a


def sightings(ranges, kk, aa, bb, rel, dist, gate, mean, double radius, double step,
              double noise_frac, double sigma_floor, double gate_sigma, dropped):
    """The kept hits of `estimation.sightings` for its gated pairs (k = row of ``ranges``,
    scanner a, target b): (pair index, beam, local point q, sigma) in pair-then-beam order,
    one per (row, beam), the one whose residual is smallest (the first of equals).

    The pairs ``dropped`` are those whose every hit the caller will drop: their hits are
    not kept, but where one of them would have been a beam's hit (a smaller residual than
    the beam's best among the others, or an equal one from an earlier pair), that beam
    keeps no hit, as the caller's dropping it would leave it."""
    ranges, kk, aa, bb = _f64(ranges), _i64(kk), _i64(aa), _i64(bb)
    rel, dist, gate, dropped = _f64(rel), _f64(dist), _f64(gate), _u8(dropped)
    if ranges.ndim != 2 or rel.shape != (kk.shape[0], 2):
        raise ValueError("ranges must be (rows, beams) and rel (pairs, 2)")
    for name, arr in (("aa", aa), ("bb", bb), ("dist", dist), ("gate", gate),
                      ("dropped", dropped)):
        if arr.shape != kk.shape:
            raise ValueError(f"{name} must have one entry a pair ({kk.shape[0]})")
    return sightings_c(_dp(ranges), ranges.shape[0], ranges.shape[1], kk.shape[0], _ip(kk),
                       _ip(aa), _ip(bb), _dp(rel), _dp(dist), _dp(gate), _f64(mean),
                       radius, step, noise_frac, sigma_floor, gate_sigma, _bp(dropped))


cdef tuple sweep_hits_c(const double[:, ::1] ranges, const double[:, ::1] mean,
                        const double[:, :, ::1] cov, const unsigned char[::1] tracked,
                        bint cooperative, double radius, double step, double noise_frac,
                        double max_range, double floor, double follower_range,
                        double sigma_floor, double gate_sigma):
    cdef Py_ssize_t n1 = mean.shape[0], i, j, k, t, h, nrows = 0, m, nkeep
    cdef double d, nearest
    cdef i64 a, b
    known_a = np.zeros(n1, np.uint8)
    cdef unsigned char* known = _bp(known_a)
    for i in range(n1):
        known[i] = tracked[i]
    if n1 > 0:
        known[0] = True
    cdef Py_ssize_t nknown = 0
    for i in range(n1):
        nknown += known[i]
    # a known robot wants every other known one: its row has a target when two are known
    for i in range(n1):
        if known[i] and nknown >= 2:
            nrows += 1
    scanners_a = np.empty(nrows, np.int64)
    targets_a = np.zeros((nrows, n1), np.uint8)
    cdef i64* scanners = _ip(scanners_a)
    cdef unsigned char* targets = _bp(targets_a)
    k = 0
    for i in range(n1):
        if known[i] and nknown >= 2:
            scanners[k] = i
            for j in range(n1):
                targets[k * n1 + j] = i != j and known[j]
            k += 1
    kk_a, aa_a, bb_a, rel_a, dist_a, gate_a = gate_pairs_c(scanners_a, targets_a, mean, cov,
                                                           radius, max_range)
    cdef const i64* aa = _ip(aa_a)
    cdef const i64* bb = _ip(bb_a)
    cdef const double* dist = _dp(dist_a)
    cdef const double* gate = _dp(gate_a)
    cdef Py_ssize_t npair = aa_a.shape[0]
    if npair == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros(0)
    # A pair of followers each of whose hits lies beyond ``follower_range`` (their disc,
    # gate and the hit's own gate put together, with room for rounding) loses them all
    # below: `sightings_c` does not collect them, only what they would have displaced.
    # Leader-only, every pair of followers is dropped so.
    dropped_a = np.zeros(npair, np.uint8)
    cdef unsigned char* dropped = _bp(dropped_a)
    for t in range(npair):
        if aa[t] != 0 and bb[t] != 0:
            if not cooperative:
                dropped[t] = True
            elif follower_range < max_range:
                d = dist[t] - radius - gate[t]
                nearest = _min(d - gate_sigma * sigma_floor, d / (1.0 + gate_sigma * noise_frac))
                dropped[t] = nearest > follower_range + 1e-9 * (1.0 + dist[t])
    # the rows of ``ranges`` are the scanners themselves (one row per robot)
    cdef const double* rp = &ranges[0, 0] if ranges.shape[0] * ranges.shape[1] else NULL
    pair_a, _, q_a, sig_a = sightings_c(rp, ranges.shape[0], ranges.shape[1], npair, aa, aa, bb,
                                        _dp(rel_a), dist, gate, mean, radius, step,
                                        noise_frac, sigma_floor, gate_sigma, dropped)
    cdef const i64* pair = _ip(pair_a)
    cdef const double* q = _dp(q_a)
    cdef double* sig = _dp(sig_a)
    m = pair_a.shape[0]
    keep_a = np.ones(m, np.uint8)
    cdef unsigned char* keep = _bp(keep_a)
    if floor > 0:
        for h in range(m):
            sig[h] = hypot(sig[h], floor)
    nkeep = m
    if follower_range < max_range:
        for h in range(m):
            a = aa[pair[h]]
            b = bb[pair[h]]
            if a != 0 and b != 0 and hypot(q[2 * h], q[2 * h + 1]) > follower_range:
                keep[h] = False
                nkeep -= 1
    oa_a = np.empty(nkeep, np.int64)
    ob_a = np.empty(nkeep, np.int64)
    oq_a = np.empty((nkeep, 2))
    os_a = np.empty(nkeep)
    cdef i64* oa = _ip(oa_a)
    cdef i64* ob = _ip(ob_a)
    cdef double* oq = _dp(oq_a)
    cdef double* osg = _dp(os_a)
    j = 0
    for h in range(m):
        if keep[h]:
            oa[j] = aa[pair[h]]
            ob[j] = bb[pair[h]]
            oq[2 * j] = q[2 * h]
            oq[2 * j + 1] = q[2 * h + 1]
            osg[j] = sig[h]
            j += 1
    return oa_a, ob_a, oq_a, os_a


def sweep_hits(ranges, mean, cov, tracked, bint cooperative, double radius, double step,
               double noise_frac, double max_range, double floor, double follower_range,
               double sigma_floor, double gate_sigma):
    """The engine's hits of one sweep: every known robot (the leader and the tracked
    followers) looks for every other known one, through `gate_pairs` and `sightings`;
    each sigma widened by the range resolution's ``floor`` (when > 0); hits between two
    followers farther than ``follower_range`` from the scanner dropped (when it is below
    ``max_range``). Leader-only (not ``cooperative``), the hits between two followers are
    all dropped, but a follower still claims the beams it explains best: a follower
    standing near the leader, as another sees them, keeps its returns from being taken
    for the leader's. Returns (a, b, q, sigma)."""
    return sweep_hits_c(_f64(ranges), _f64(mean), _f64(cov), _u8(tracked), cooperative,
                        radius, step, noise_frac, max_range, floor, follower_range,
                        sigma_floor, gate_sigma)


# ---------------------------------------------------------------- normal equations


cdef inline void _add(double* H, Py_ssize_t size, int layout, Py_ssize_t i, Py_ssize_t j,
                      double v) noexcept nogil:
    if layout == _DENSE:
        H[i * size + j] += v
    elif layout == _DENSE_T or layout == _UPPER_T:
        H[j * size + i] += v
    else:
        # i, j >= 0: C's division is the floor
        if i // 3 == j // 3:
            H[(i // 3) * 9 + (i % 3) * 3 + (j % 3)] += v


cdef inline void _rotate5(Py_ssize_t* cols, double* vals) noexcept nogil:
    # (a0, a1, a2, b0, b1) -> (b0, b1, a0, a1, a2)
    cdef Py_ssize_t c3 = cols[3], c4 = cols[4]
    cdef double v3 = vals[3], v4 = vals[4]
    cols[4] = cols[2]
    cols[3] = cols[1]
    cols[2] = cols[0]
    cols[0] = c3
    cols[1] = c4
    vals[4] = vals[2]
    vals[3] = vals[1]
    vals[2] = vals[0]
    vals[0] = v3
    vals[1] = v4


@cython.cdivision(True)
cdef int _gn_sums(double* H, Py_ssize_t size, int layout, double* g,
                  const double[:, ::1] x, const i64[::1] a, const i64[::1] b,
                  const double[:, ::1] q, const double[::1] sigma, const i64[::1] sa,
                  const i64[::1] sb, double radius, double huber,
                  double min_incidence, double* qn_buf, bint qn_ready) noexcept nogil:
    """`gauss_newton_terms`' sums into ``H`` (its ``layout``) and ``g``, hit by hit and
    slot by slot as ``np.bincount`` summed them. A slot of a robot held fixed adds
    (+-0) * its row to column 0: where every term of the hit is finite that adds nothing
    (no sum here is ever -0.0: each starts at +0.0), and is skipped. C division (no zero
    check): every denominator is at least 1e-9, the radius, 0.3 or a positive sigma.
    ``qn_buf`` (one per hit, or NULL): each hit's range |q| (at least 1e-9), kept from
    the first step of a correction for the next (``qn_ready``)."""
    cdef Py_ssize_t n = x.shape[0], h, r, k, i, na, rs, cstr, base
    cdef i64 ia, ib
    cdef double c, s, q0, q1, rx, ry, dx, dy, nn, ux, uy, e, qn, cos_inc, sig
    cdef double ja0, ja1, ja2, jb0, jb1, bx, by, cx, cy, bd, disc, t, nx, ny, nb, az, w, we, wr
    cdef Py_ssize_t cols[5]
    cdef double vals[5]
    cdef Py_ssize_t c0, c1, c2, c3, c4
    cdef double v0, v1, v2, v3, v4
    cdef double* cs = <double*>malloc(2 * (n if n > 0 else 1) * sizeof(double))
    if cs == NULL:
        return -1
    for i in range(n):
        sincos(x[i, 2], &cs[2 * i + 1], &cs[2 * i])
    for h in range(a.shape[0]):
        ia = a[h]
        ib = b[h]
        c = cs[2 * ia]
        s = cs[2 * ia + 1]
        q0 = q[h, 0]
        q1 = q[h, 1]
        rx = c * q0 - s * q1
        ry = s * q0 + c * q1
        dx = x[ia, 0] + rx - x[ib, 0]
        dy = x[ia, 1] + ry - x[ib, 1]
        nn = _max(hypot(dx, dy), 1e-9)
        ux = dx / nn
        uy = dy / nn
        e = nn - radius
        if qn_ready:
            qn = qn_buf[h]
        else:
            qn = _max(hypot(q0, q1), 1e-9)
            if qn_buf != NULL:
                qn_buf[h] = qn
        cos_inc = fabs((rx * ux + ry * uy) / qn)
        sig = sigma[h] * _max(cos_inc, min_incidence)
        ja0 = ux
        ja1 = uy
        ja2 = -ux * ry + uy * rx
        jb0 = -ux
        jb1 = -uy
        # where the estimate's beam meets the estimated disc: the range residual along
        # the beam, its derivatives at no more grazing an incidence than min_incidence
        # (`estimation._residuals`)
        bx = rx / qn
        by = ry / qn
        cx = x[ib, 0] - x[ia, 0]
        cy = x[ib, 1] - x[ia, 1]
        bd = bx * cx + by * cy
        disc = bd * bd - (cx * cx + cy * cy - radius * radius)
        if disc > 0.0:
            t = bd - sqrt(disc)
            nx = (t * bx - cx) / radius
            ny = (t * by - cy) / radius
            nb = -_max(fabs(nx * bx + ny * by), min_incidence)
            if t > 0.0:
                e = t - qn
                sig = sigma[h] * (t / qn)
                ja0 = -nx / nb
                ja1 = -ny / nb
                ja2 = -t * (nx * -by + ny * bx) / nb
                jb0 = nx / nb
                jb1 = ny / nb
        az = fabs(e / sig)
        w = (1.0 if az <= huber else huber / _max(az, 1e-12)) / (sig * sig)
        we = w * e
        if (isfinite(w) and isfinite(we) and isfinite(ja0) and isfinite(ja1)
                and isfinite(ja2) and isfinite(jb0) and isfinite(jb1)):
            na = 0
            if sa[h] >= 0:
                cols[0] = 3 * sa[h]
                cols[1] = 3 * sa[h] + 1
                cols[2] = 3 * sa[h] + 2
                vals[0] = ja0
                vals[1] = ja1
                vals[2] = ja2
                na = 3
            if sb[h] >= 0:
                cols[na] = 3 * sb[h]
                cols[na + 1] = 3 * sb[h] + 1
                vals[na] = jb0
                vals[na + 1] = jb1
                na += 2
            if layout == _BLOCKS:
                for r in range(na):
                    g[cols[r]] += vals[r] * we
                    wr = w * vals[r]
                    for k in range(na):
                        _add(H, size, layout, cols[r], cols[k], wr * vals[k])
                continue
            if layout == _UPPER_T:
                if na == 5 and sa[h] > sb[h]:  # the target's columns come first
                    _rotate5(cols, vals)
                # the columns ascending: entry (row cols[k], column cols[r]) for k <= r,
                # the value (w vals[r]) vals[k], as _DENSE_T adds it
                if na == 5:  # unrolled
                    c0 = cols[0] * size
                    c1 = cols[1] * size
                    c2 = cols[2] * size
                    c3 = cols[3] * size
                    c4 = cols[4] * size
                    v0 = vals[0]
                    v1 = vals[1]
                    v2 = vals[2]
                    v3 = vals[3]
                    v4 = vals[4]
                    g[cols[0]] += v0 * we
                    g[cols[1]] += v1 * we
                    g[cols[2]] += v2 * we
                    g[cols[3]] += v3 * we
                    g[cols[4]] += v4 * we
                    wr = w * v0
                    H[cols[0] + c0] += wr * v0
                    wr = w * v1
                    H[cols[1] + c0] += wr * v0
                    H[cols[1] + c1] += wr * v1
                    wr = w * v2
                    H[cols[2] + c0] += wr * v0
                    H[cols[2] + c1] += wr * v1
                    H[cols[2] + c2] += wr * v2
                    wr = w * v3
                    H[cols[3] + c0] += wr * v0
                    H[cols[3] + c1] += wr * v1
                    H[cols[3] + c2] += wr * v2
                    H[cols[3] + c3] += wr * v3
                    wr = w * v4
                    H[cols[4] + c0] += wr * v0
                    H[cols[4] + c1] += wr * v1
                    H[cols[4] + c2] += wr * v2
                    H[cols[4] + c3] += wr * v3
                    H[cols[4] + c4] += wr * v4
                    continue
                for r in range(na):
                    g[cols[r]] += vals[r] * we
                    wr = w * vals[r]
                    for k in range(r + 1):
                        H[cols[r] + cols[k] * size] += wr * vals[k]
                continue
            rs = size if layout == _DENSE else 1
            cstr = 1 if layout == _DENSE else size
            if na == 5:  # both robots free (the common case): the loop below, unrolled
                for r in range(5):
                    g[cols[r]] += vals[r] * we
                    wr = w * vals[r]
                    base = cols[r] * rs
                    H[base + cols[0] * cstr] += wr * vals[0]
                    H[base + cols[1] * cstr] += wr * vals[1]
                    H[base + cols[2] * cstr] += wr * vals[2]
                    H[base + cols[3] * cstr] += wr * vals[3]
                    H[base + cols[4] * cstr] += wr * vals[4]
                continue
            for r in range(na):
                g[cols[r]] += vals[r] * we
                wr = w * vals[r]
                base = cols[r] * rs
                for k in range(na):
                    H[base + cols[k] * cstr] += wr * vals[k]
            continue
        # a term is not finite: every slot, the fixed ones at column 0, as numba did
        if sa[h] >= 0:
            cols[0] = 3 * sa[h]
            cols[1] = 3 * sa[h] + 1
            cols[2] = 3 * sa[h] + 2
            vals[0] = ja0
            vals[1] = ja1
            vals[2] = ja2
        else:
            cols[0] = 0
            cols[1] = 0
            cols[2] = 0
            vals[0] = 0.0
            vals[1] = 0.0
            vals[2] = 0.0
        if sb[h] >= 0:
            cols[3] = 3 * sb[h]
            cols[4] = 3 * sb[h] + 1
            vals[3] = jb0
            vals[4] = jb1
        else:
            cols[3] = 0
            cols[4] = 0
            vals[3] = 0.0
            vals[4] = 0.0
        for r in range(5):
            g[cols[r]] += vals[r] * we
            wr = w * vals[r]
            for k in range(5):
                _add(H, size, layout, cols[r], cols[k], wr * vals[k])
    free(cs)
    return 0


def _gauss_newton_sums(H, g, bint transposed, x, a, b, q, sigma, sa, sb, double radius,
                       double huber, double min_incidence, bint upper=False):
    """`gauss_newton_terms`' sums, added to ``H`` and ``g`` (C-contiguous float64) in
    place; ``transposed`` adds entry (i, j) at [j, i], so that the C-order array's
    memory, read column-major as LAPACK reads it, holds H: the same additions in the
    same order either way. ``upper`` (with ``transposed``): a finite hit's terms only
    where the memory's row is at most its column, as `correct_joint` sums them for the
    factor, which reads no more."""
    cdef double[:, ::1] Hv = H
    cdef double[::1] gv = g
    cdef Py_ssize_t size = Hv.shape[0]
    if size == 0:
        return
    if upper and not transposed:
        raise ValueError("upper sums are of the transposed layout")
    if _gn_sums(&Hv[0, 0], size, (_UPPER_T if upper else _DENSE_T) if transposed else _DENSE,
                &gv[0], _f64(x),
                _i64(a), _i64(b), _f64(q), _f64(sigma), _i64(sa), _i64(sb), radius, huber,
                min_incidence, NULL, False) != 0:
        raise MemoryError()


def gauss_newton_terms(x, a, b, q, sigma, sa, sb, double radius, Py_ssize_t size,
                       double huber, double min_incidence, bint transposed=False):
    """(H, g) of one Gauss-Newton step of `estimation.correct`, before the priors.

    For each hit: its residual and Jacobian (`estimation._residuals`), its Huber weight,
    and its 5 slots (scanner a's x, y, theta at ``3 sa``, target b's x, y at ``3 sb``; a
    robot held fixed has slot -1, whose entries are 0 at column 0), summed into H and g
    hit by hit and slot by slot, the order in which ``np.bincount`` summed them.
    ``transposed``: H's transpose, the same sums (its ``.T`` is H in Fortran order, as
    LAPACK takes it without a copy)."""
    H = np.zeros((size, size))
    g = np.zeros(size)
    _gauss_newton_sums(H, g, transposed, x, a, b, q, sigma, sa, sb, radius, huber,
                       min_incidence)
    return H, g


# ---------------------------------------------------------------- small helpers


def _all_finite(a):
    """Whether every entry of ``a`` is finite."""
    cdef double[::1] v = np.ascontiguousarray(a, dtype=np.float64).reshape(-1)
    if v.shape[0] == 0:
        return True
    return bool(_all_finite_p(&v[0], v.shape[0]))


def mirror_lower(double[:, ::1] a):
    """Copy the lower triangle of the square ``a`` onto its upper one, in place."""
    cdef Py_ssize_t n = a.shape[0], i, j
    for i in range(n):
        for j in range(i + 1, n):
            a[i, j] = a[j, i]


cdef void _mirror_lower_p(double* a, Py_ssize_t n) noexcept nogil:
    cdef Py_ssize_t i, j
    for i in range(n):
        for j in range(i + 1, n):
            a[i * n + j] = a[j * n + i]


cdef tuple update_slots_c(const i64[::1] a, const i64[::1] b,
                          const unsigned char[::1] tracked):
    cdef Py_ssize_t n = tracked.shape[0], i, h, k = 0, m = 0
    cdef bint fa, fb, coupled = False
    slot_a = np.full(n, -1, np.int64)
    cdef i64* slot = _ip(slot_a)
    for i in range(1, n):
        if tracked[i]:
            slot[i] = m
            m += 1
    free_a = np.empty(m, np.int64)
    cdef i64* fr = _ip(free_a)
    for i in range(1, n):
        if tracked[i]:
            fr[slot[i]] = i
    use_a = np.empty(a.shape[0], np.int64)
    cdef i64* use = _ip(use_a)
    for h in range(a.shape[0]):
        fa = slot[a[h]] >= 0
        fb = slot[b[h]] >= 0
        if (fa or fb) and (a[h] == 0 or fa) and (b[h] == 0 or fb):
            use[k] = h
            k += 1
            coupled = coupled or (fa and fb)
    use_a = use_a[:k]  # the same memory's first k
    sa_a = np.empty(k, np.int64)
    sb_a = np.empty(k, np.int64)
    cdef i64* sa = _ip(sa_a)
    cdef i64* sb = _ip(sb_a)
    for i in range(k):
        sa[i] = slot[a[use[i]]]
        sb[i] = slot[b[use[i]]]
    return use_a, free_a, sa_a, sb_a, coupled


def update_slots(a, b, tracked):
    """Which hits `estimation.correct` uses and where: the leader (robot 0) and every
    robot not ``tracked`` are held fixed; a hit is used when one side is free and the
    other free or the leader. Returns (the hits used, the free robots, each used hit's
    scanner slot and target slot (-1: fixed), whether two free robots see each other)."""
    return update_slots_c(_i64(a), _i64(b), _u8(tracked))


# ---------------------------------------------------------------- LAPACK


cdef int _gesv3(const double* A, Py_ssize_t row_stride, const double* rhs, int nrhs,
                double* out) noexcept nogil:
    """The solution of one 3 x 3 system ``A`` (rows ``row_stride`` apart) by Gaussian
    elimination with partial pivoting (`_linalg.solve3`), on ``rhs`` (3 x nrhs,
    column-major; NULL: the identity, so ``out`` is the inverse), the solution left
    column-major in ``out``. Returns 0, or k >= 1 where the k-th pivot is zero."""
    cdef double b[9]
    cdef int r, c, info
    for r in range(3):
        for c in range(nrhs):
            if rhs == NULL:
                b[r * nrhs + c] = 1.0 if r == c else 0.0
            else:
                b[r * nrhs + c] = rhs[c * 3 + r]
    info = solve3(A, row_stride, b, nrhs)
    for r in range(3):
        for c in range(nrhs):
            out[c * 3 + r] = b[r * nrhs + c]
    return info


cdef int _inv3_blocks(const double* src, Py_ssize_t stride, const i64* which, Py_ssize_t m,
                      double* out) noexcept nogil:
    """``np.linalg.inv`` of the 3 x 3 blocks src[which[i]] (9 doubles apart by
    ``stride``; which NULL: 0..m-1), into out (m, 3, 3) C order. Returns the first
    nonzero info (a singular block: numpy raises), else 0."""
    cdef double sol[9]
    cdef Py_ssize_t i, k
    cdef int r, c, info, bad = 0
    for i in range(m):
        k = which[i] if which != NULL else i
        info = _gesv3(src + k * stride, 3, NULL, 3, sol)
        if info != 0 and bad == 0:
            bad = info
        for r in range(3):
            for c in range(3):
                out[i * 9 + r * 3 + c] = sol[c * 3 + r]
    return bad


cdef inline double _update_distance(const double* pm, const double* pc,
                                    const double* qm) noexcept nogil:
    """One row of `update_distances`: prior mean ``pm`` (3), its covariance ``pc``
    (3 x 3, C order), posterior mean ``qm`` (3)."""
    cdef double dx[3]
    cdef double sol[3]
    cdef double acc0, acc1
    cdef int c
    for c in range(3):
        dx[c] = qm[c] - pm[c]
    dx[2] = wrap(dx[2])
    if _gesv3(pc, 3, dx, 1, sol) != 0:
        return 0.0
    acc0 = 0.0
    acc1 = 0.0
    acc0 += dx[0] * sol[0]
    acc1 += dx[1] * sol[1]
    acc0 += dx[2] * sol[2]
    return acc0 + acc1


def update_distances(prior_mean, prior_cov, post_mean, gesv=None):
    """`estimation.update_distances`: each row's squared Mahalanobis distance from its
    prior to its posterior mean, the heading wrapped, through a 3 x 3 solve with partial
    pivoting (`_linalg.solve3`) and ``np.einsum``'s three-term sum; 0 for a row whose
    covariance is singular (an exactly zero pivot). Returns (distances, 0): the status is
    kept for the callers. (``gesv``: ignored.)"""
    cdef const double[:, ::1] pm = _f64(prior_mean), qm = _f64(post_mean)
    cdef const double[:, :, ::1] pc = _f64(prior_cov)
    cdef Py_ssize_t m = pm.shape[0], i
    out_a = np.zeros(m)
    cdef double[::1] out = out_a
    for i in range(m):
        out[i] = _update_distance(&pm[i, 0], &pc[i, 0, 0], &qm[i, 0])
    return out_a, 0


cdef int _joint_steps(double[:, ::1] x, const double[:, ::1] mean, const double* prior_info,
                      const i64[::1] free_, const i64[::1] a, const i64[::1] b,
                      const double[:, ::1] q, const double[::1] sigma, const i64[::1] sa,
                      const i64[::1] sb, double radius, double huber, double min_incidence,
                      int iterations, double* fac, double* g, int* info) noexcept nogil:
    """`joint_update`'s Gauss-Newton steps in ``x``: ``fac`` (size x size) ends as the
    last Cholesky factor (`_linalg.chol_factor`: U in the upper triangle), ``g`` as the
    last step (negated). Returns 0, or 1 a non-finite matrix, 2 not positive definite
    (``info``), 3 a non-finite right-hand side."""
    cdef Py_ssize_t m = free_.shape[0], i, k
    cdef int size = <int>(3 * m), r, c, it
    cdef double dx[3]
    cdef double acc0, acc1
    cdef double* qn = <double*>malloc((a.shape[0] if a.shape[0] > 0 else 1) * sizeof(double))
    if qn == NULL:
        return -1
    for it in range(iterations):
        memset(fac, 0, size * size * sizeof(double))  # H, read column-major
        memset(g, 0, size * sizeof(double))
        if _gn_sums(fac, size, _DENSE_T, g, x, a, b, q, sigma, sa, sb, radius, huber,
                    min_incidence, qn, it > 0) != 0:
            free(qn)
            return -1
        for i in range(m):
            k = free_[i]
            for c in range(3):
                dx[c] = x[k, c] - mean[k, c]
            dx[2] = wrap(dx[2])
            for r in range(3):
                acc0 = 0.0
                acc1 = 0.0
                acc0 += prior_info[i * 9 + r * 3 + 0] * dx[0]
                acc1 += prior_info[i * 9 + r * 3 + 1] * dx[1]
                acc0 += prior_info[i * 9 + r * 3 + 2] * dx[2]
                g[3 * i + r] = (acc0 + acc1) + g[3 * i + r]
                for c in range(3):
                    fac[(3 * i + c) * size + 3 * i + r] += prior_info[i * 9 + r * 3 + c]
        if not _all_finite_p(fac, size * size):
            free(qn)
            return 1
        info[0] = chol_factor(fac, size)
        if info[0] != 0:
            free(qn)
            return 2
        if not _all_finite_p(g, size):
            free(qn)
            return 3
        chol_solve(fac, size, g)
        for i in range(m):
            k = free_[i]
            for c in range(3):
                x[k, c] = x[k, c] + -g[3 * i + c]
            x[k, 2] = wrap(x[k, 2])
    free(qn)
    return 0


cdef int _inverse_blocks_p(double* fac, Py_ssize_t m, double* out) noexcept nogil:
    """The diagonal 3 x 3 blocks of inv(H) from its Cholesky factor ``fac`` (overwritten):
    with V = inv(U), block i is the product of V's three rows of block i with their own
    transpose (`_linalg.chol_inverse_blocks`), symmetric to the bit. Returns 0, -1 out
    of memory, or k >= 1: U's k-th diagonal entry is 0."""
    cdef double* row = <double*>malloc((3 * m if m > 0 else 1) * sizeof(double))
    cdef int info
    if row == NULL:
        return -1
    info = chol_inverse_blocks(fac, 3 * m, out, row)
    free(row)
    return info


cdef int _solve_blocks(const double* fac, Py_ssize_t m, double* out) noexcept nogil:
    """`_inverse_blocks_p` of a copy of ``fac`` (which stays as it is)."""
    cdef Py_ssize_t size = 3 * m
    cdef double* tmp = <double*>malloc((size * size if size > 0 else 1) * sizeof(double))
    cdef int info
    if tmp == NULL:
        return -1
    memcpy(tmp, fac, size * size * sizeof(double))
    info = _inverse_blocks_p(tmp, m, out)
    free(tmp)
    return info


def joint_update(mean, prior_info, free, a, b, q, sigma, sa, sb, double radius,
                 double huber, double min_incidence, int iterations, bint blocks,
                 potrf=None, potrs=None):
    """`estimation.correct` where the followers are coupled: ``iterations`` Gauss-Newton
    steps (`gauss_newton_terms`, the priors ``prior_info`` added to the diagonal blocks,
    a Cholesky solve), then, if ``blocks``, the diagonal 3 x 3 blocks of the inverse
    (a solve against the identity), symmetrised. The same arithmetic as the numpy and
    scipy calls it replaces, in their order; ``np.einsum``'s three-term sums, as it sums
    them (two accumulators: j = 0 and 2, then j = 1). (``potrf``, ``potrs``: ignored,
    the compiled code calls LAPACK itself.)

    Returns (the new means, the blocks, the last Cholesky factor (upper, as the
    returned array's transpose, the lower triangle as LAPACK left it), status): status 1
    where numpy or scipy would have raised (a non-finite matrix or vector, a matrix not
    positive definite), and the caller asks them, to raise what they raise."""
    cdef const double[:, :, ::1] pinf = _f64(prior_info)
    cdef const i64[::1] fr = _i64(free)
    cdef Py_ssize_t m = fr.shape[0], size = 3 * m
    x_a = np.array(mean, dtype=np.float64, order="C")
    cdef double[:, ::1] x = x_a
    fac_a = np.empty((size, size))
    out_a = np.zeros((m, 3, 3))
    g_a = np.zeros(size)
    cdef double[:, ::1] fac = fac_a
    cdef double[:, :, ::1] out = out_a
    cdef double[::1] g = g_a
    cdef int info = 0, status
    if m == 0:
        return x_a, out_a, fac_a, 0
    status = _joint_steps(x, _f64(mean), &pinf[0, 0, 0], fr, _i64(a), _i64(b), _f64(q),
                          _f64(sigma), _i64(sa), _i64(sb), radius, huber, min_incidence,
                          iterations, &fac[0, 0], &g[0], &info)
    if status < 0:
        raise MemoryError()
    if status != 0:
        return x_a, out_a, fac_a, 1
    if blocks:
        status = _solve_blocks(&fac[0, 0], m, &out[0, 0, 0])
        if status < 0:
            raise MemoryError()
        if status != 0:
            return x_a, out_a, fac_a, 1
    return x_a, out_a, fac_a, 0


# ---------------------------------------------------------------- corrections


cdef tuple correct_blocks_c(const double[:, ::1] mean, const double[:, :, ::1] cov,
                            const i64[::1] a, const i64[::1] b, const double[:, ::1] q,
                            const double[::1] sigma, double radius,
                            const unsigned char[::1] tracked, int iterations, double huber,
                            double min_incidence, Py_ssize_t block_inverse_from):
    """`estimation.correct`. Returns (None, None, 0) when no hit is used (the caller keeps
    its own ``mean`` and ``cov``)."""
    use_a, free_a, sa_a, sb_a, coupled = update_slots_c(a, b, tracked)
    cdef const i64[::1] use = use_a, fr = free_a
    cdef Py_ssize_t k = use.shape[0], m = fr.shape[0], size = 3 * m, i, h, j, r, c, it
    if k == 0:
        return None, None, 0
    # the used hits
    ua_a = np.empty(k, np.int64)
    ub_a = np.empty(k, np.int64)
    uq_a = np.empty((k, 2))
    us_a = np.empty(k)
    cdef i64[::1] ua = ua_a, ub = ub_a
    cdef double[:, ::1] uq = uq_a
    cdef double[::1] us = us_a
    for i in range(k):
        h = use[i]
        ua[i] = a[h]
        ub[i] = b[h]
        uq[i, 0] = q[h, 0]
        uq[i, 1] = q[h, 1]
        us[i] = sigma[h]
    cdef const i64[::1] sa = sa_a, sb = sb_a
    # the priors' information, np.linalg.inv(cov[free])
    pinf_a = np.empty((m, 3, 3))
    cdef double[:, :, ::1] pinf = pinf_a
    if _inv3_blocks(&cov[0, 0, 0], 9, &fr[0], m, &pinf[0, 0, 0]) != 0:
        raise _linalg_error("Singular matrix")
    x_a = np.array(mean, dtype=np.float64, order="C")
    cdef double[:, ::1] x = x_a
    new_cov_a = np.array(cov, dtype=np.float64, order="C")
    cdef double[:, :, ::1] new_cov = new_cov_a
    cdef int info = 0, status
    cdef double blk[9]
    cdef double sol[9]
    cdef double rhs[3]
    cdef double dx[3]
    cdef double acc0, acc1
    cdef double[:, ::1] facv
    cdef double[::1] gvv
    cdef double[:, :, ::1] blv
    cdef int bad
    if coupled:
        fac_a = np.empty((size, size))
        g_a = np.zeros(size)
        blocks_a = np.zeros((m, 3, 3))
        facv = fac_a
        gvv = g_a
        blv = blocks_a
        status = _joint_steps(x, mean, &pinf[0, 0, 0], fr, ua, ub, uq, us, sa, sb, radius,
                              huber, min_incidence, iterations, &facv[0, 0], &gvv[0], &info)
        if status < 0:
            raise MemoryError()
        if status == 1 or status == 3:
            raise ValueError(_NOT_FINITE)
        if status == 2:
            raise _not_pd(info)
        if iterations <= 0:  # H is zero: scipy's cho_factor says so
            raise _not_pd(1)
        info = _inverse_blocks_p(&facv[0, 0], m, &blv[0, 0, 0])
        if info < 0:
            raise MemoryError()
        if info != 0:
            raise _linalg_error(f"the factor is singular at its {info}-th diagonal entry")
        new_cov_a[free_a] = blocks_a
        return x_a, new_cov_a, k
    # one 3 x 3 update per follower: H's diagonal blocks
    Hb_a = np.zeros((m, 3, 3))
    g_a = np.zeros(size)
    cdef double[::1] qnb = np.empty(k)
    cdef double[:, :, ::1] Hb = Hb_a
    cdef double[::1] g = g_a
    for it in range(iterations):
        Hb[:, :, :] = 0.0
        g[:] = 0.0
        if _gn_sums(&Hb[0, 0, 0], size, _BLOCKS, &g[0], x, ua, ub, uq, us, sa, sb, radius,
                    huber, min_incidence, &qnb[0], it > 0) != 0:
            raise MemoryError()
        bad = 0
        for i in range(m):
            j = fr[i]
            for c in range(3):
                dx[c] = x[j, c] - mean[j, c]
            dx[2] = wrap(dx[2])
            for r in range(3):
                # np.einsum("mij,mj->mi", prior_info, dx), then + g_hits
                acc0 = 0.0
                acc1 = 0.0
                acc0 += pinf[i, r, 0] * dx[0]
                acc1 += pinf[i, r, 1] * dx[1]
                acc0 += pinf[i, r, 2] * dx[2]
                rhs[r] = (acc0 + acc1) + g[3 * i + r]
                for c in range(3):
                    Hb[i, r, c] = Hb[i, r, c] + pinf[i, r, c]
            info = _gesv3(&Hb[i, 0, 0], 3, rhs, 1, sol)
            if info != 0:
                bad = 1
            for c in range(3):
                dx[c] = sol[c]
            for c in range(3):
                x[j, c] = x[j, c] + -dx[c]
        if bad:
            raise _linalg_error("Singular matrix")
        for i in range(m):
            j = fr[i]
            x[j, 2] = wrap(x[j, 2])
    # np.linalg.inv(H[ii, jj]), symmetrised
    if _inv3_blocks(&Hb[0, 0, 0], 9, NULL, m, &Hb[0, 0, 0]) != 0:
        raise _linalg_error("Singular matrix")
    for i in range(m):
        j = fr[i]
        for r in range(3):
            for c in range(3):
                blk[r * 3 + c] = Hb[i, r, c]
        for r in range(3):
            for c in range(3):
                new_cov[j, r, c] = 0.5 * (blk[r * 3 + c] + blk[c * 3 + r])
    return x_a, new_cov_a, k


def correct(mean, cov, a, b, q, sigma, double radius, tracked, int iterations,
            double huber, double min_incidence, Py_ssize_t block_inverse_from):
    """`estimation.correct` on the hits (a, b, q, sigma): (new means, new covariances,
    the number of hits used); with no hit used, ``mean`` and ``cov`` themselves."""
    x, c, used = correct_blocks_c(_f64(mean), _f64(cov), _i64(a), _i64(b), _f64(q),
                                  _f64(sigma), radius, _u8(tracked), iterations, huber,
                                  min_incidence, block_inverse_from)
    if x is None:
        return mean, cov, 0
    return x, c, used


cdef extern from *:
    """
    /* predict_joint's products, row of blocks by row of blocks: first t = trans[i] times
       the block row i of joint (3 x 3n), then each cross block t[:, 3j:3j+3] trans[j]^T.
       Each entry is one chain of fused multiply-adds from the first term's product,
       plus 0.0, as OpenBLAS's Haswell dgemm kernel computed it (numpy's einsum before
       it): -0.0 becomes +0.0. A fused multiply-add is exact (one rounding), so the FMA
       instruction (GCC compiles the function for it too, and picks that code where the
       CPU has FMA) and the C library's fma (the other compilers, and the CPUs without
       it) give the same bits, and vector registers change nothing (pf_clones.h). */
    #include "pf_clones.h"
    PF_CLONES_FMA static void pf_predict_joint(const double* __restrict joint,
                                               const double* __restrict cov,
                                               const double* __restrict trans, Py_ssize_t n,
                                               double* __restrict out, double* __restrict t) {
        Py_ssize_t size = 3 * n;
        for (Py_ssize_t i = 0; i < n; i++) {
            const double* ti = trans + 9 * i;
            const double* j0 = joint + 3 * i * size;
            const double* j1 = j0 + size;
            const double* j2 = j1 + size;
            for (int a = 0; a < 3; a++) {
                double t0 = ti[3 * a], t1 = ti[3 * a + 1], t2 = ti[3 * a + 2];
                double* ta = t + a * size;
                for (Py_ssize_t c = 0; c < size; c++)
                    ta[c] = PF_FMA(t2, j2[c], PF_FMA(t1, j1[c], t0 * j0[c])) + 0.0;
            }
            double* orow = out + 3 * i * size;
            for (Py_ssize_t j = 0; j < n; j++) {
                if (j == i) {
                    for (int a = 0; a < 3; a++)
                        for (int d = 0; d < 3; d++)
                            orow[a * size + 3 * j + d] = cov[9 * i + 3 * a + d];
                    continue;
                }
                const double* tj = trans + 9 * j;
                for (int a = 0; a < 3; a++) {
                    const double* ta = t + a * size + 3 * j;
                    for (int d = 0; d < 3; d++)
                        orow[a * size + 3 * j + d] =
                            PF_FMA(tj[3 * d + 2], ta[2],
                                   PF_FMA(tj[3 * d + 1], ta[1], tj[3 * d] * ta[0])) + 0.0;
                }
            }
        }
    }
    """
    void _predict_joint "pf_predict_joint"(const double* joint, const double* cov,
                                           const double* trans, Py_ssize_t n, double* out,
                                           double* t) noexcept nogil


cdef object predict_joint_c(const double[:, ::1] joint, const double[:, :, ::1] cov,
                            const double[:, :, ::1] trans):
    """`predict_joint`: cross block (i, j) = trans[i] joint[i, j] trans[j]^T, as numpy's
    ``einsum(..., optimize=...)`` computed it: two batched matrix products (numpy's
    ``matmul``, one BLAS ``dgemm`` per batch), first t = trans[i] joint[i, j], then
    t trans[j]^T, each entry a three-term fused chain (`pf_predict_joint`); the diagonal
    blocks are ``cov``'s."""
    cdef Py_ssize_t n = cov.shape[0], size = 3 * n
    if (joint.shape[0] != size or joint.shape[1] != size or cov.shape[1] != 3
            or cov.shape[2] != 3 or trans.shape[0] != n or trans.shape[1] != 3
            or trans.shape[2] != 3):
        raise ValueError(f"cov and trans must be ({n}, 3, 3) and joint ({size}, {size})")
    out_a = np.empty((size, size))
    if n == 0:
        return out_a
    cdef double[:, ::1] out = out_a
    cdef double* t = <double*>malloc(3 * size * sizeof(double))
    if t == NULL:
        raise MemoryError()
    _predict_joint(&joint[0, 0], &cov[0, 0, 0], &trans[0, 0, 0], n, &out[0, 0], t)
    free(t)
    return out_a


def predict_joint(joint, cov, trans):
    """The full covariance predicted from the last update's ``joint`` (3n, 3n) to now:
    robot i's motion since then is the product ``trans[i]`` (3 x 3) of its ticks'
    Jacobians, so the cross block (i, j) is trans[i] joint[i, j] trans[j]^T, and the
    diagonal blocks are ``cov``'s."""
    return predict_joint_c(_f64(joint), _f64(cov), _f64(trans))


cdef int _spd_inverse_p(double* A, int size, int* info) noexcept nogil:
    """`estimation._spd_inverse` in place: ``A`` (size x size, its upper triangle used)
    becomes the inverse, both triangles, symmetric to the bit (`_linalg.chol_factor`,
    then `_linalg.chol_inverse`). Returns 0; 1 a non-finite entry (ValueError); 2 not
    positive definite, 3 a singular factor (LinAlgError; ``info`` says where); -1 out
    of memory."""
    cdef double* row
    if not _all_finite_p(A, <Py_ssize_t>size * size):
        return 1
    info[0] = chol_factor(A, size)
    if info[0] > 0:
        return 2
    row = <double*>malloc((size if size > 0 else 1) * sizeof(double))
    if row == NULL:
        return -1
    info[0] = chol_inverse(A, size, row)
    free(row)
    if info[0] != 0:
        return 3
    return 0


def _spd_error(int status, int info):
    if status < 0:
        return MemoryError()
    if status == 1:
        return ValueError(_NOT_FINITE)
    if status == 2:
        return _not_pd(info)
    return _linalg_error(f"the factor is singular at its {info}-th diagonal entry")


cdef tuple correct_joint_c(const double[:, ::1] mean, const double[:, :, ::1] cov,
                           object joint, const i64[::1] a, const i64[::1] b,
                           const double[:, ::1] q, const double[::1] sigma, double radius,
                           const unsigned char[::1] tracked, int iterations, double huber,
                           double min_incidence):
    """`estimation.correct_joint`, writing the posterior into ``joint`` (C-contiguous
    float64, 3n x 3n) in place. Returns (None, None, None, 0) when no hit is used."""
    use_a, free_a, sa_a, sb_a, _ = update_slots_c(a, b, tracked)
    cdef const i64* use = _ip(use_a)
    cdef const i64* fr = _ip(free_a)
    cdef Py_ssize_t k = use_a.shape[0], m = free_a.shape[0], i, h, j, r, c, it, kk, ii
    cdef int size = <int>(3 * m), status, info = 0
    if k == 0:
        return None, None, None, 0
    cdef cnp.ndarray ja = joint
    if (ja.ndim != 2 or ja.shape[0] != 3 * mean.shape[0] or ja.shape[1] != ja.shape[0]
            or cnp.PyArray_TYPE(ja) != cnp.NPY_DOUBLE or not cnp.PyArray_IS_C_CONTIGUOUS(ja)):
        raise ValueError("joint must be the full covariance: C-contiguous float64, 3n x 3n")
    cdef Py_ssize_t nj = ja.shape[1]
    cdef double* J = _dp(ja)
    ua_a = np.empty(k, np.int64)
    ub_a = np.empty(k, np.int64)
    uq_a = np.empty((k, 2))
    us_a = np.empty(k)
    cdef i64[::1] ua = ua_a, ub = ub_a
    cdef double[:, ::1] uq = uq_a
    cdef double[::1] us = us_a
    for i in range(k):
        h = use[i]
        ua[i] = a[h]
        ub[i] = b[h]
        uq[i, 0] = q[h, 0]
        uq[i, 1] = q[h, 1]
        us[i] = sigma[h]
    cdef const i64[::1] sa = sa_a, sb = sb_a
    idx_a = np.empty(size, np.int64)
    cdef i64* idx = _ip(idx_a)
    for i in range(m):
        for c in range(3):
            idx[3 * i + c] = 3 * fr[i] + c
    # the prior's information: the inverse of the tracked followers' block, symmetrised
    P_a = np.empty((size, size))
    cdef double* P = _dp(P_a)
    _sym_gather(J, nj, idx, size, P)
    status = _spd_inverse_p(P, size, &info)
    if status == 1 or status < 0:
        raise _spd_error(status, info)
    if status != 0:  # cross blocks that no longer fit the blocks: the blocks alone
        memset(P, 0, <size_t>size * size * sizeof(double))
        for i in range(m):
            kk = fr[i]
            for r in range(3):
                for c in range(3):
                    # column-major: the matrix's (r, c) at [c, r]
                    P[(3 * i + c) * size + 3 * i + r] = cov[kk, r, c]
        status = _spd_inverse_p(P, size, &info)
        if status != 0:
            raise _spd_error(status, info)
    x_a = np.array(mean, dtype=np.float64, order="C")
    cdef double[:, ::1] x = x_a
    Ht_a = np.empty((size, size))
    g_a = np.empty(size)
    gh_a = np.empty(size)
    dx_a = np.empty(size)
    qn_a = np.empty(k)
    cdef double* Ht = _dp(Ht_a)
    cdef double* g = _dp(g_a)
    cdef double* gh = _dp(gh_a)
    cdef double* dxv = _dp(dx_a)
    cdef double* qnb = _dp(qn_a)
    cdef int iters = iterations if iterations > 1 else 1
    for it in range(iters):
        # H's transpose plus prior_info: the memory's upper triangle (what the factor
        # reads), read column-major, is H + prior_info there; below it, prior_info alone
        memset(Ht, 0, <size_t>size * size * sizeof(double))
        memset(gh, 0, <size_t>size * sizeof(double))
        if _gn_sums(Ht, size, _UPPER_T, gh, x, ua, ub, uq, us, sa, sb, radius,
                    huber, min_incidence, qnb, it > 0) != 0:
            raise MemoryError()
        for i in range(m):
            kk = fr[i]
            for c in range(3):
                dxv[3 * i + c] = x[kk, c] - mean[kk, c]
            dxv[3 * i + 2] = wrap(dxv[3 * i + 2])
        # prior_info @ dx (row by row, left to right), + g_hits
        for i in range(size):
            g[i] = dot(P + i * size, 1, dxv, 1, size) + gh[i]
        _add_into(Ht, P, <Py_ssize_t>size * size)
        if not _all_finite_p(Ht, <Py_ssize_t>size * size):
            raise ValueError(_NOT_FINITE)
        info = chol_factor(Ht, size)
        if info > 0:
            raise _not_pd(info)
        if iterations == 0:
            break
        if not _all_finite_p(g, size):
            raise ValueError(_NOT_FINITE)
        chol_solve(Ht, size, g)
        for i in range(m):
            kk = fr[i]
            for c in range(3):
                x[kk, c] = x[kk, c] + -g[3 * i + c]
            x[kk, 2] = wrap(x[kk, 2])
    # the posterior: the whole inverse, both triangles
    cdef double* row = <double*>malloc((size if size > 0 else 1) * sizeof(double))
    if row == NULL:
        raise MemoryError()
    info = chol_inverse(Ht, size, row)
    free(row)
    if info != 0:
        raise _linalg_error(f"the factor is singular at its {info}-th diagonal entry")
    for i in range(size):
        ii = idx[i]
        for j in range(size):
            J[ii * nj + idx[j]] = Ht[i * size + j]
    new_cov_a = np.array(cov, dtype=np.float64, order="C")
    cdef double* new_cov = _dp(new_cov_a)
    for i in range(m):
        kk = fr[i]
        for r in range(3):
            for c in range(3):
                new_cov[9 * kk + 3 * r + c] = Ht[(3 * i + r) * size + 3 * i + c]
    return x_a, new_cov_a, joint, k


def correct_joint(mean, cov, joint, a, b, q, sigma, double radius, tracked,
                  int iterations, double huber, double min_incidence):
    """`estimation.correct_joint` on the hits (a, b, q, sigma): (new means, new
    covariance blocks, new full covariance (a new array), the number of hits used); with
    no hit used, ``mean``, ``cov`` and ``joint`` themselves."""
    out = np.array(joint, dtype=np.float64, order="C")
    x, c, j, used = correct_joint_c(_f64(mean), _f64(cov), out, _i64(a), _i64(b), _f64(q),
                                    _f64(sigma), radius, _u8(tracked), iterations, huber,
                                    min_incidence)
    if x is None:
        return mean, cov, joint, 0
    return x, c, j, used


def correct_sweep(ranges, mean, cov, tracked, joint, trans, bint cooperative,
                  double radius, double step, double noise_frac, double max_range,
                  double floor, double follower_range, double sigma_floor,
                  double gate_sigma, double huber, double min_incidence, int iterations,
                  Py_ssize_t block_inverse_from):
    """One sweep's correction, from the ranges to the posterior: the hits
    (`sweep_hits`), then with ``joint`` None one update per follower and its covariance
    blocks (`correct`), else the full filter: the full covariance predicted from
    ``joint`` through ``trans`` (`predict_joint`; ``trans`` is then reset to the
    identity, in place) and corrected with every tracked follower together
    (`correct_joint`). Returns (means, covariance blocks, full covariance or None, the
    number of hits used); with no hit used, ``mean`` and ``cov`` themselves (and the
    predicted full covariance)."""
    cdef const double[:, ::1] mv = _f64(mean)
    cdef const double[:, :, ::1] cv = _f64(cov)
    cdef const unsigned char[::1] tv = _u8(tracked)
    a, b, q, sig = sweep_hits_c(_f64(ranges), mv, cv, tv, cooperative, radius, step,
                                noise_frac, max_range, floor, follower_range, sigma_floor,
                                gate_sigma)
    if joint is None:
        x, c, used = correct_blocks_c(mv, cv, a, b, q, sig, radius, tv, iterations, huber,
                                      min_incidence, block_inverse_from)
        if x is None:
            return mean, cov, None, 0
        return x, c, None, used
    cdef double[:, :, ::1] tr = trans
    pred = predict_joint_c(_f64(joint), cv, tr)
    cdef Py_ssize_t i, r, cc
    for i in range(tr.shape[0]):
        for r in range(3):
            for cc in range(3):
                tr[i, r, cc] = 1.0 if r == cc else 0.0
    x, c, nj, used = correct_joint_c(mv, cv, pred, a, b, q, sig, radius, tv, iterations,
                                     huber, min_incidence)
    if x is None:
        return mean, cov, pred, 0
    return x, c, nj, used


# ---------------------------------------------------------------- track integrity


def merged_pairs(xy, double limit):
    """The pairs (i < j, in row order) of the points ``xy`` closer than ``limit``, with
    their distances (``np.hypot``'s), as ``np.nonzero(np.triu(d < limit, 1))`` finds
    them."""
    cdef const double[:, ::1] p = _f64(xy)
    cdef Py_ssize_t n = p.shape[0], i, j, m = 0, cap = 16
    cdef double d
    pa_a = np.empty(cap, np.int64)
    pb_a = np.empty(cap, np.int64)
    pd_a = np.empty(cap)
    cdef i64[::1] pa = pa_a, pb = pb_a
    cdef double[::1] pd = pd_a
    for i in range(n):
        for j in range(i + 1, n):
            d = hypot(p[i, 0] - p[j, 0], p[i, 1] - p[j, 1])
            if d < limit:
                if m == cap:
                    cap *= 2
                    pa_a = np.concatenate((pa_a, np.empty(cap - m, np.int64)))
                    pb_a = np.concatenate((pb_a, np.empty(cap - m, np.int64)))
                    pd_a = np.concatenate((pd_a, np.empty(cap - m)))
                    pa = pa_a
                    pb = pb_a
                    pd = pd_a
                pa[m] = i
                pb[m] = j
                pd[m] = d
                m += 1
    return pa_a[:m].copy(), pb_a[:m].copy(), pd_a[:m].copy()


cdef void _leader_miss(const double[::1] rg, const double[:, ::1] mn,
                       const double[:, :, ::1] cv, Py_ssize_t k, double radius, double step,
                       double noise_frac, double max_range, i64* returned,
                       i64* through) noexcept nogil:
    """`leader_misses` for follower k: its beams that returned, and those that saw
    through it, into ``returned`` and ``through`` (left alone where not looked at)."""
    cdef Py_ssize_t nb = rg.shape[0], jj
    cdef i64 lo, hi, back, seen
    cdef double r2 = radius * radius, rx, ry, d, sig, bearing, half, rho, phi, across, entry
    rx = mn[k, 0] - mn[0, 0]
    ry = mn[k, 1] - mn[0, 1]
    d = hypot(rx, ry)
    sig = sqrt(_np_max0(cv[k, 0, 0] + cv[k, 1, 1]))
    if not (d > 2.0 * radius and d < max_range and sig <= 0.25 * radius):
        return
    bearing = atan2(ry, rx) - mn[0, 2]
    half = asin(0.5 * radius / d)
    lo = <i64>ceil((bearing - half) / step)
    hi = <i64>floor((bearing + half) / step)
    back = 0
    seen = 0
    for jj in range(lo, hi + 1):
        rho = rg[_imod(jj, nb)]
        if not isfinite(rho):
            continue
        phi = jj * step - bearing
        across = d * sin(phi)
        entry = d * cos(phi) - sqrt(_np_max0(r2 - across * across))
        back += 1
        if rho > entry + radius + 3.0 * sig + 3.0 * noise_frac * entry:
            seen += 1
    returned[0] = back
    through[0] = seen


def leader_misses(ranges0, mean, cov, which, double radius, double step, double noise_frac,
                  double max_range):
    """`estimation.leader_misses`: per follower of ``which``, the leader's beams through
    the inner half of its estimated disc that returned, and those that returned from
    beyond its far side."""
    cdef const double[::1] rg = _f64(ranges0)
    cdef const double[:, ::1] mn = _f64(mean)
    cdef const double[:, :, ::1] cv = _f64(cov)
    cdef const i64[::1] wh = _i64(which)
    cdef Py_ssize_t m = wh.shape[0], i
    returned_a = np.zeros(m, np.int64)
    through_a = np.zeros(m, np.int64)
    cdef i64[::1] returned = returned_a, through = through_a
    for i in range(m):
        _leader_miss(rg, mn, cv, wh[i], radius, step, noise_frac, max_range, &returned[i],
                     &through[i])
    return returned_a, through_a


def track_checks(tracked, mean, cov, prior_mean, prior_cov, ranges0, at_mean, at_cov,
                 double merged, double gate, i64 miss_beams, double radius, double step,
                 double noise_frac, double max_range):
    """Would a sweep's track-integrity checks forget anyone? True when two tracked
    followers' estimates (``mean``) are closer than ``merged`` (`merged_pairs`), or when
    a tracked follower's update moved it by more than ``gate`` (`update_distances` from
    ``prior_mean``, ``prior_cov``) or at least ``miss_beams`` of the leader's beams, and
    half of those that returned, saw through it (`leader_misses` on ``ranges0`` with
    ``at_mean``, ``at_cov``): the same arithmetic as those, in one call, so that the
    sweeps where nobody is forgotten (nearly all) cost no Python.
    (`simulation._Execution._forget_merged` and `_forget_inconsistent` then do the
    work when it is True.)"""
    cdef const unsigned char[::1] tr = _u8(tracked)
    cdef const double[:, ::1] mn = _f64(mean), pm = _f64(prior_mean), am = _f64(at_mean)
    cdef const double[:, :, ::1] pc = _f64(prior_cov), ac = _f64(at_cov)
    cdef const double[::1] rg = _f64(ranges0)
    cdef Py_ssize_t n = tr.shape[0], i, j, a, b, m = 0
    cdef i64 back, seen
    if mn.shape[0] != n or pm.shape[0] != n or am.shape[0] != n or pc.shape[0] != n \
            or ac.shape[0] != n or _f64(cov).shape[0] != n:
        raise ValueError("tracked, the means and the covariances must have a row per robot")
    fol_a = np.empty(n, np.int64)
    cdef i64[::1] fol = fol_a
    for i in range(1, n):
        if tr[i]:
            fol[m] = i
            m += 1
    for i in range(m):
        a = fol[i]
        for j in range(i + 1, m):
            b = fol[j]
            if hypot(mn[a, 0] - mn[b, 0], mn[a, 1] - mn[b, 1]) < merged:
                return True
    for i in range(m):
        a = fol[i]
        if _update_distance(&pm[a, 0], &pc[a, 0, 0], &mn[a, 0]) > gate:
            return True
        back = 0
        seen = 0
        _leader_miss(rg, am, ac, a, radius, step, noise_frac, max_range, &back, &seen)
        if seen >= miss_beams and 2 * seen >= back:
            return True
    return False
