"""Compiled inner loops: the per-sweep work of the closed loop and identification's
free-space test, each a loop over what numpy did in many whole-array passes.

Every kernel here replaces one numpy expression and does the same floating-point
operations in the same order (the sums run in the order numpy's ``bincount`` ran them,
the dot products go through BLAS as numpy's do), so the results are the same bit for
bit where numpy's sin, cos, arctan2, arcsin and hypot are the C library's, as the
compiled ones are (x86 without AVX-512): the tests compare each with the numpy expression
it replaced, kept in ``tests/core/reference_kernels.py``, on random cases, and
``benchmarks/kernels.py`` prints the speed-up side by side.

numba compiles each kernel on its first call (about 15 s for all of them) and caches the
machine code beside this file, or in the user's cache directory when that is not
writable or the app is frozen; `warm` (``python -m polyform_gui.core.kernels``, which
``make`` runs after installing) does it once up front. The module is imported only by
the functions that call it, so ``polyform --help`` and a refused input never load numba.
"""

from __future__ import annotations

import ctypes
import math

import numba
import numpy as np
from numba.extending import get_cython_function_address

_CACHE = True


@numba.njit(cache=_CACHE, nogil=True)
def box_exit(  # pragma: no cover - compiled
    p: np.ndarray, rows: np.ndarray, local: np.ndarray, w: float, h: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(len(rows), beams): distance to the walls of [0, w] x [0, h] along each beam (the
    slab method); nan for a robot outside the arena, which needs the general segment
    test. Also each beam's direction (cosine, sine), for `cast_discs`."""
    m, nb = rows.shape[0], local.shape[0]
    out = np.empty((m, nb))
    cos_a = np.empty((m, nb))
    sin_a = np.empty((m, nb))
    for r in range(m):
        i = rows[r]
        ox, oy, th = p[i, 0], p[i, 1], p[i, 2]
        inside = ox >= 0.0 and ox <= w and oy >= 0.0 and oy <= h
        for k in range(nb):
            a = th + local[k]
            ux, uy = math.cos(a), math.sin(a)
            cos_a[r, k], sin_a[r, k] = ux, uy
            if not inside:
                out[r, k] = np.nan
                continue
            if ux > 0.0:
                tx = (w - ox) / ux
            elif ux < 0.0:
                tx = -ox / ux
            else:
                tx = np.inf
            if uy > 0.0:
                ty = (h - oy) / uy
            elif uy < 0.0:
                ty = -oy / uy
            else:
                ty = np.inf
            out[r, k] = min(tx, ty)
    return out, cos_a, sin_a


@numba.njit(cache=_CACHE, nogil=True)
def cast_discs(  # pragma: no cover - compiled
    p: np.ndarray,
    rows: np.ndarray,
    local: np.ndarray,
    radius: float,
    ranges: np.ndarray,
    target: np.ndarray,
    cos_a: np.ndarray,
    sin_a: np.ndarray,
) -> None:
    """Shorten ``ranges`` (len(rows), beams) in place to the nearest robot disc each beam
    hits, and set ``target`` to that robot. Only the beams within asin(r / D) (padded by
    1e-9) of a disc's bearing are intersected, as in `lidar.true_ranges`; a disc ties
    with a wall in the disc's favour and with another disc in the lower index's.
    ``cos_a``, ``sin_a`` are the beams' directions as `box_exit` gives them."""
    n, nb = p.shape[0], local.shape[0]
    step = 2.0 * math.pi / nb
    r2 = radius * radius
    best = np.empty(nb)
    for r in range(rows.shape[0]):
        i = rows[r]
        ox, oy, th = p[i, 0], p[i, 1], p[i, 2]
        best[:] = np.inf
        for j in range(n):
            if j == i:
                continue
            rx, ry = p[j, 0] - ox, p[j, 1] - oy
            c2 = (rx * rx + ry * ry) - r2
            if not c2 > 0.0:
                continue
            d = math.sqrt(c2 + r2)
            bearing = math.atan2(ry, rx) - th
            half = math.asin(min(1.0, radius / d)) + 1e-9
            lo = math.ceil((bearing - half) / step)
            cnt = math.floor((bearing + half) / step) - lo + 1
            cnt = min(max(cnt, 0), nb)
            for q in range(cnt):
                k = (lo + q) % nb
                ux, uy = cos_a[r, k], sin_a[r, k]
                b = ux * rx + uy * ry
                disc = b * b - c2
                if disc >= 0.0 and b > 0.0:
                    t = c2 / (b + math.sqrt(disc))
                    if t < best[k]:
                        best[k] = t
                        if t <= ranges[r, k]:
                            ranges[r, k] = t
                            target[r, k] = j
    return


@numba.njit(cache=_CACHE, nogil=True)
def sweep_ranges(  # pragma: no cover - compiled
    p: np.ndarray,
    local: np.ndarray,
    w: float,
    h: float,
    radius: float,
    kept_p: np.ndarray,
    walls: np.ndarray,
    cos_a: np.ndarray,
    sin_a: np.ndarray,
) -> tuple[np.ndarray, bool]:
    """Every robot's noise-free ranges in an arena without obstacles: `box_exit`, then
    `cast_discs`, as `lidar.true_ranges` calls them. The second value is False when a
    robot stands outside the arena: then the ranges are not all computed, and the
    caller asks `lidar.true_ranges`, which has the general test for it.

    ``kept_p`` (n, 3) and ``walls``, ``cos_a``, ``sin_a`` (n, beams) are the poses of the
    last call and `box_exit`'s answers for them, updated here in place: a robot whose
    pose is the same, bit for bit, keeps its row (a robot standing still; a nan pose is
    never the same), the others' rows are computed again."""
    n = p.shape[0]
    changed = np.empty(n, np.int64)
    m = 0
    for i in range(n):
        if not (p[i, 0] == kept_p[i, 0] and p[i, 1] == kept_p[i, 1] and p[i, 2] == kept_p[i, 2]):
            changed[m] = i
            m += 1
    rows = changed[:m]
    out, ca, sa = box_exit(p, rows, local, w, h)
    for r in range(m):
        i = rows[r]
        walls[i] = out[r]
        cos_a[i] = ca[r]
        sin_a[i] = sa[r]
        kept_p[i] = p[i]
    ranges = walls.copy()
    for i in range(n):
        if not (p[i, 0] >= 0.0 and p[i, 0] <= w and p[i, 1] >= 0.0 and p[i, 1] <= h):
            return ranges, False
    target = np.full(ranges.shape, -2, np.int64)  # every beam that returns meets a wall
    cast_discs(p, np.arange(n), local, radius, ranges, target, cos_a, sin_a)
    return ranges, True


@numba.njit(cache=_CACHE, nogil=True)
def apply_noise(  # pragma: no cover - compiled
    r: np.ndarray,
    z: np.ndarray,
    noise_frac: float,
    resolution: float,
    min_range: float,
    max_range: float,
) -> None:
    """`lidar.measure`'s arithmetic, in place, up to its dropout: each finite range plus
    ``noise_frac`` of itself times its normal draw ``z`` (when ``noise_frac`` > 0),
    rounded to ``resolution`` (when > 0), and lost (inf) outside [min, max]."""
    n, nb = r.shape[0], r.shape[1]
    for i in range(n):
        for k in range(nb):
            v = r[i, k]
            if math.isfinite(v):
                if noise_frac > 0:
                    v = v + noise_frac * v * z[i, k]
                if resolution > 0:
                    v = np.rint(v / resolution) * resolution
            if v < min_range or v > max_range:
                v = np.inf
            r[i, k] = v


@numba.njit(cache=_CACHE, nogil=True)
def gate_pairs(  # pragma: no cover - compiled
    scanners: np.ndarray,
    targets_of: np.ndarray,
    mean: np.ndarray,
    cov: np.ndarray,
    radius: float,
    max_range: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pairs `estimation.sightings` looks for hits of: (row k, scanner a, target b)
    for every True of ``targets_of`` in row order, with the relative position, distance
    and gate, kept where the target's disc lies beyond the scanner's and within range."""
    nk, n = targets_of.shape[0], targets_of.shape[1]
    total = 0
    for k in range(nk):
        for b in range(n):
            total += targets_of[k, b]
    kk = np.empty(total, np.int64)
    aa = np.empty(total, np.int64)
    bb = np.empty(total, np.int64)
    rel = np.empty((total, 2))
    dist = np.empty(total)
    gate = np.empty(total)
    m = 0
    for k in range(nk):
        a = scanners[k]
        for b in range(n):
            if not targets_of[k, b]:
                continue
            rx, ry = mean[b, 0] - mean[a, 0], mean[b, 1] - mean[a, 1]
            d = math.hypot(rx, ry)
            var = cov[a, 0, 0] + cov[a, 1, 1] + cov[b, 0, 0] + cov[b, 1, 1] + d * d * cov[a, 2, 2]
            g = 3.0 * math.sqrt(var) + 1.0
            g = radius if radius <= g else g  # np.minimum(radius, g), nan kept
            if radius + g < d and d - radius - g < max_range:
                kk[m], aa[m], bb[m] = k, a, b
                rel[m, 0], rel[m, 1] = rx, ry
                dist[m], gate[m] = d, g
                m += 1
    return kk[:m], aa[:m], bb[:m], rel[:m], dist[:m], gate[:m]


@numba.njit(cache=_CACHE, nogil=True)
def _range_rules_out(  # pragma: no cover - compiled
    rho: float,
    dist: float,
    radius: float,
    gate: float,
    noise_frac: float,
    sigma_floor: float,
    gate_sigma: float,
) -> bool:
    """Whether range ``rho`` alone keeps a beam's point out of `_gated_hit`'s gate around
    a disc whose centre is ``dist`` from the scanner: the point lies ``rho`` from the
    scanner, so at least |rho - dist| from the centre (the triangle inequality), and its
    residual is at least that less the radius. True only when that bound clears the gate
    by a margin far above the rounding of `_gated_hit`'s own arithmetic, so that every
    beam it rules out is one `_gated_hit` would have turned down."""
    sig = max(noise_frac * rho, sigma_floor)
    bound = radius + gate + gate_sigma * sig
    return abs(rho - dist) > bound + 1e-9 * (1.0 + rho + dist)


@numba.njit(cache=_CACHE, nogil=True)
def _gated_hit(  # pragma: no cover - compiled
    rho: float,
    beam: int,
    step: float,
    beam_dir: np.ndarray,
    have: np.ndarray,
    mean: np.ndarray,
    a: int,
    b: int,
    c: float,
    s: float,
    radius: float,
    gate: float,
    noise_frac: float,
    sigma_floor: float,
    gate_sigma: float,
) -> tuple[bool, float, float, float, float]:
    """Range ``rho`` on ``beam`` of scanner a (c, s: its heading's cosine and sine) as a
    hit on b's disc: (within the gate, local point qx, qy, residual: how far the point
    lies from the disc's edge, sigma). The beam's direction in the scanner's frame is
    computed when first asked for and kept in ``beam_dir`` (the same values as inline)."""
    if not have[beam]:
        ang = beam * step
        beam_dir[beam, 0], beam_dir[beam, 1] = math.cos(ang), math.sin(ang)
        have[beam] = True
    qx, qy = rho * beam_dir[beam, 0], rho * beam_dir[beam, 1]
    wx = mean[a, 0] + c * qx - s * qy
    wy = mean[a, 1] + s * qx + c * qy
    res = abs(math.hypot(wx - mean[b, 0], wy - mean[b, 1]) - radius)
    sig = max(noise_frac * rho, sigma_floor)
    return res <= gate + gate_sigma * sig, qx, qy, res, sig


@numba.njit(cache=_CACHE, nogil=True)
def sightings(  # pragma: no cover - compiled
    ranges: np.ndarray,
    kk: np.ndarray,
    aa: np.ndarray,
    bb: np.ndarray,
    rel: np.ndarray,
    dist: np.ndarray,
    gate: np.ndarray,
    mean: np.ndarray,
    radius: float,
    step: float,
    noise_frac: float,
    sigma_floor: float,
    gate_sigma: float,
    dropped: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The kept hits of `estimation.sightings` for its gated pairs (k = row of ``ranges``,
    scanner a, target b): (pair index, beam, local point q, sigma) in pair-then-beam order,
    one per (row, beam), the one whose residual is smallest (the first of equals).

    The pairs ``dropped`` are those whose every hit the caller will drop: their hits are
    not kept, but where one of them would have been a beam's hit (a smaller residual than
    the beam's best among the others, or an equal one from an earlier pair), that beam
    keeps no hit, as the caller's dropping it would leave it."""
    nb = ranges.shape[1]
    npair = kk.shape[0]
    lo = np.empty(npair, np.int64)
    cnt = np.empty(npair, np.int64)
    total = 0
    for t in range(npair):
        bearing = math.atan2(rel[t, 1], rel[t, 0]) - mean[aa[t], 2]
        half = math.asin(min(1.0, (radius + gate[t]) / dist[t]))
        lo[t] = math.ceil((bearing - half) / step)
        c = math.floor((bearing + half) / step) - lo[t] + 1
        cnt[t] = min(max(c, 0), nb)
        if not dropped[t]:
            total += cnt[t]
    c_pair = np.empty(total, np.int64)
    c_beam = np.empty(total, np.int64)
    c_q = np.empty((total, 2))
    c_sig = np.empty(total)
    c_res = np.empty(total)
    best = np.full((ranges.shape[0], nb), -1, np.int64)
    beam_dir = np.empty((nb, 2))  # each beam's direction, as `_gated_hit` needs it
    have = np.zeros(nb, np.bool_)
    m = 0
    for t in range(npair):
        if dropped[t]:
            continue
        a, b, row = aa[t], bb[t], kk[t]
        th = mean[a, 2]
        c, s = math.cos(th), math.sin(th)
        for u in range(cnt[t]):
            beam = (lo[t] + u) % nb
            rho = ranges[row, beam]
            if not math.isfinite(rho) or _range_rules_out(
                rho, dist[t], radius, gate[t], noise_frac, sigma_floor, gate_sigma
            ):
                continue
            ok, qx, qy, res, sig = _gated_hit(
                rho, beam, step, beam_dir, have, mean, a, b, c, s, radius, gate[t],
                noise_frac, sigma_floor, gate_sigma,
            )  # fmt: skip
            if not ok:
                continue
            c_pair[m], c_beam[m] = t, beam
            c_q[m, 0], c_q[m, 1] = qx, qy
            c_sig[m], c_res[m] = sig, res
            prev = best[row, beam]
            if prev < 0 or res < c_res[prev]:
                best[row, beam] = m
            m += 1
    for t in range(npair):  # where a dropped pair's hit would have won a beam
        if not dropped[t]:
            continue
        a, b, row = aa[t], bb[t], kk[t]
        th = mean[a, 2]
        c, s = math.cos(th), math.sin(th)
        for u in range(cnt[t]):
            beam = (lo[t] + u) % nb
            rho = ranges[row, beam]
            prev = best[row, beam]
            if prev < 0 or not math.isfinite(rho):
                continue
            if _range_rules_out(rho, dist[t], radius, gate[t], noise_frac, sigma_floor, gate_sigma):
                continue
            ok, _, _, res, _ = _gated_hit(
                rho, beam, step, beam_dir, have, mean, a, b, c, s, radius, gate[t],
                noise_frac, sigma_floor, gate_sigma,
            )  # fmt: skip
            if not ok:
                continue
            if res < c_res[prev] or (res == c_res[prev] and t < c_pair[prev]):
                best[row, beam] = -2  # that beam keeps nothing
    keep = np.zeros(m, np.bool_)
    for i in range(m):
        keep[i] = best[kk[c_pair[i]], c_beam[i]] == i
    sel = np.flatnonzero(keep)
    return c_pair[sel], c_beam[sel], c_q[sel], c_sig[sel]


@numba.njit(cache=_CACHE, nogil=True)
def sweep_hits(  # pragma: no cover - compiled
    ranges: np.ndarray,
    mean: np.ndarray,
    cov: np.ndarray,
    tracked: np.ndarray,
    cooperative: bool,
    radius: float,
    step: float,
    noise_frac: float,
    max_range: float,
    floor: float,
    follower_range: float,
    sigma_floor: float,
    gate_sigma: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The engine's hits of one sweep, as its numpy assembled them: every known robot
    (the leader and the tracked followers) looks for every other known one, through
    `gate_pairs` and `sightings`; each sigma widened by the range resolution's ``floor``
    (when > 0); hits between two followers farther than ``follower_range`` from the
    scanner dropped (when it is below ``max_range``). Leader-only (not ``cooperative``),
    the hits between two followers are all dropped, but a follower still claims the
    beams it explains best: a follower standing near the leader, as another sees them,
    keeps its returns from being taken for the leader's. Returns (a, b, q, sigma)."""
    n1 = mean.shape[0]
    known = tracked.copy()
    known[0] = True
    want = np.zeros((n1, n1), np.bool_)
    for i in range(n1):
        for j in range(n1):
            if i != j and known[i] and known[j]:
                want[i, j] = True
    nrows = 0
    for i in range(n1):
        if want[i].any():
            nrows += 1
    scanners = np.empty(nrows, np.int64)
    sub = np.empty((nrows, ranges.shape[1]))
    targets = np.empty((nrows, n1), np.bool_)
    k = 0
    for i in range(n1):
        if want[i].any():
            scanners[k] = i
            sub[k] = ranges[i]
            targets[k] = want[i]
            k += 1
    kk, aa, bb, rel, dist, gate = gate_pairs(scanners, targets, mean, cov, radius, max_range)
    if kk.shape[0] == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros(0)
    # A pair of followers each of whose hits lies beyond ``follower_range`` (their disc,
    # gate and the hit's own gate put together, with room for rounding) loses them all
    # below: `sightings` does not collect them, only what they would have displaced.
    # Leader-only, every pair of followers is dropped so.
    dropped = np.zeros(kk.shape[0], np.bool_)
    for t in range(kk.shape[0]):
        if aa[t] != 0 and bb[t] != 0:
            if not cooperative:
                dropped[t] = True
            elif follower_range < max_range:
                d = dist[t] - radius - gate[t]
                nearest = min(d - gate_sigma * sigma_floor, d / (1.0 + gate_sigma * noise_frac))
                dropped[t] = nearest > follower_range + 1e-9 * (1.0 + dist[t])
    pair, _, q, sig = sightings(
        sub, kk, aa, bb, rel, dist, gate, mean, radius, step, noise_frac, sigma_floor,
        gate_sigma, dropped,
    )  # fmt: skip
    m = pair.shape[0]
    keep = np.ones(m, np.bool_)
    if floor > 0:
        for h in range(m):
            sig[h] = math.hypot(sig[h], floor)
    if follower_range < max_range:
        for h in range(m):
            a, b = aa[pair[h]], bb[pair[h]]
            if a != 0 and b != 0 and math.hypot(q[h, 0], q[h, 1]) > follower_range:
                keep[h] = False
    idx = np.flatnonzero(keep)
    return aa[pair][idx], bb[pair][idx], q[idx], sig[idx]


@numba.njit(cache=_CACHE, nogil=True)
def _free_one(  # pragma: no cover - compiled
    ranges: np.ndarray,
    row: int,
    ox: float,
    oy: float,
    oth: float,
    x: float,
    y: float,
    u: float,
    radius: float,
    noise: float,
    floor: float,
) -> bool:
    """The strict test for one pair: scanner ``row`` at (ox, oy, oth), point (x, y)."""
    nb = ranges.shape[1]
    step = 2.0 * math.pi / nb
    rx = x - ox
    ry = y - oy
    d = math.hypot(rx, ry)
    lateral = radius - u
    if not (lateral > 0.0 and 2.0 * radius + u <= d):
        return False
    beta = math.atan2(ry, rx) - oth
    half = math.asin(min(1.0, max(lateral, 0.0) / max(d, 1e-12)))
    lo = math.ceil((beta - half) / step)
    cnt = math.floor((beta + half) / step) - lo + 1
    cnt = min(max(cnt, 0), nb)
    far = d + u + 0.5 * radius + 3.0 * (noise * d + floor)
    for q in range(cnt):
        rr = ranges[row, (lo + q) % nb]
        if math.isfinite(rr) and rr > far:
            return True
    return False


@numba.njit(cache=_CACHE, nogil=True)
def _hint_one(  # pragma: no cover - compiled
    ranges: np.ndarray,
    row: int,
    ox: float,
    oy: float,
    oth: float,
    x: float,
    y: float,
    radius: float,
    noise: float,
    floor: float,
    margin: float,
) -> bool:
    """The hint for one pair: the beam nearest the point's bearing reads beyond it."""
    nb = ranges.shape[1]
    step = 2.0 * math.pi / nb
    rx = x - ox
    ry = y - oy
    d = math.hypot(rx, ry)
    beta = math.atan2(ry, rx) - oth
    k = np.int64(np.rint(beta / step))
    off = abs(_wrap(beta - k * step))
    rr = ranges[row, k % nb]
    far = d + radius + 3.0 * (noise * d + floor)
    hint = d * math.sin(off) <= radius - margin and 2.0 * radius + margin <= d
    hint = hint and math.isfinite(rr) and rr > far + margin
    if hint and margin > 0.0:
        frac = beta / step - math.floor(beta / step)
        hint = abs(frac - 0.5) > 1e-6
    return hint


@numba.njit(cache=_CACHE, nogil=True)
def _says_free(  # pragma: no cover - compiled
    ranges: np.ndarray,
    row: int,
    o: np.ndarray,
    x: float,
    y: float,
    u: float,
    radius: float,
    noise: float,
    floor: float,
    strict: bool,
    margin: float,
) -> bool:
    """One pair's proof (``strict``) or hint, scanner ``row`` at pose ``o``."""
    if strict:
        return _free_one(ranges, row, o[0], o[1], o[2], x, y, u, radius, noise, floor)
    return _hint_one(ranges, row, o[0], o[1], o[2], x, y, radius, noise, floor, margin)


@numba.njit(cache=_CACHE, nogil=True)
def free_pairs(  # pragma: no cover - compiled
    ranges: np.ndarray,
    scanner: np.ndarray,
    pose: np.ndarray,
    pts: np.ndarray,
    unc: np.ndarray,
    radius: float,
    noise: float,
    floor: float,
    strict: bool,
    margin: float,
) -> np.ndarray:
    """`identification._Context.free_pairs` pair by pair: with ``strict``, does one of
    the beams that would hit a robot anywhere within ``unc[i]`` of ``pts[i]`` read
    clearly beyond it? Otherwise the hint: the beam nearest the point's bearing reads
    clearly beyond it, by ``margin`` against it, and (with ``margin`` > 0) the point is
    not halfway between two beams."""
    out = np.zeros(pts.shape[0], np.bool_)
    for i in range(pts.shape[0]):
        out[i] = _says_free(
            ranges, scanner[i], pose[i], pts[i, 0], pts[i, 1], unc[i],
            radius, noise, floor, strict, margin,
        )  # fmt: skip
    return out


@numba.njit(cache=_CACHE, nogil=True)
def free_any(  # pragma: no cover - compiled
    ranges: np.ndarray,
    scanner: np.ndarray,
    pose: np.ndarray,
    pts: np.ndarray,
    unc: np.ndarray,
    radius: float,
    noise: float,
    floor: float,
    strict: bool,
    margin: float,
) -> np.ndarray:
    """Per point, whether any of the scanners ``scanner`` (at ``pose``) proves it empty
    (or hints so): `free_pairs` over every (scanner, point) pair, then any over the
    scanners, stopping at the first that says so."""
    out = np.zeros(pts.shape[0], np.bool_)
    for i in range(pts.shape[0]):
        if strict and not radius - unc[i] > 0.0:
            continue  # no beam hits a robot anywhere within unc of the point: no proof
        for t in range(scanner.shape[0]):
            if _says_free(
                ranges, scanner[t], pose[t], pts[i, 0], pts[i, 1], unc[i],
                radius, noise, floor, strict, margin,
            ):  # fmt: skip
                out[i] = True
                break
    return out


@numba.njit(cache=_CACHE, nogil=True)
def beams_through_references(  # pragma: no cover - compiled
    ranges: np.ndarray,
    j: int,
    h_r: np.ndarray,
    q_r: np.ndarray,
    pose: np.ndarray,
    dtheta: np.ndarray,
    g_ac: np.ndarray,
    ref_xy: np.ndarray,
    ref_g: np.ndarray,
    bound: np.ndarray,
    radius: float,
    noise: float,
    floor: float,
    margin: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Robot j's beams, from each hypothesised pose ``pose[h]``, against the reference
    robots no claim of hypothesis h can match: the pairs (``h_r``, ``q_r``), grouped by
    h (``h_r`` non-decreasing), as `identification._not_refuted` tests them.

    Returns (proved, hints), one entry per hypothesis: whether one reference is proven
    empty (the strict `free_pairs`, its bound widened by ``margin``), and, for the
    hypotheses not so refuted, how many references the nearest beam hints empty (the
    loose `free_pairs` with ``margin``), counted no further than ``bound[h]``: the
    caller only asks whether the bound drops below 1, which the full count and the
    capped one answer alike. A pair's bound is sqrt(g_q^2 + (d dtheta_h)^2 + g_ac_h^2),
    d the distance from the hypothesised position to the reference."""
    nh = pose.shape[0]
    proved = np.zeros(nh, np.bool_)
    hints = np.zeros(nh, np.int64)
    n = h_r.shape[0]
    i = 0
    while i < n:
        h = h_r[i]
        e = i
        while e < n and h_r[e] == h:
            e += 1
        px, py, th = pose[h, 0], pose[h, 1], pose[h, 2]
        for t in range(i, e):
            q = q_r[t]
            d_un = math.hypot(ref_xy[q, 0] - px, ref_xy[q, 1] - py)
            u_un = math.sqrt(ref_g[q] ** 2 + (d_un * dtheta[h]) ** 2 + g_ac[h] ** 2)
            if _free_one(
                ranges, j, px, py, th, ref_xy[q, 0], ref_xy[q, 1],
                u_un * (1.0 + margin) + margin, radius, noise, floor,
            ):  # fmt: skip
                proved[h] = True
                break
        if not proved[h]:
            c = 0
            for t in range(i, e):
                if c >= bound[h]:
                    break
                q = q_r[t]
                if _hint_one(
                    ranges, j, px, py, th, ref_xy[q, 0], ref_xy[q, 1],
                    radius, noise, floor, margin,
                ):  # fmt: skip
                    c += 1
            hints[h] = c
        i = e
    return proved, hints


@numba.njit(cache=_CACHE, nogil=True)
def pairs_within(  # pragma: no cover - compiled
    px: np.ndarray, py: np.ndarray, refs: np.ndarray, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Every (point index, row of ``refs``) pair with ``hypot(px - x, py - y) <= radius``,
    point by point and, for each point, in no particular order of ``refs``: the points
    are looked up in a grid of cells at least ``radius`` wide over ``refs``. Points or
    refs that are not finite pair with nothing."""
    n_r = refs.shape[0]
    n_p = px.shape[0]
    if n_r == 0 or n_p == 0 or not radius >= 0.0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    x0 = y0 = np.inf
    x1 = y1 = -np.inf
    for q in range(n_r):
        x, y = refs[q, 0], refs[q, 1]
        if math.isfinite(x) and math.isfinite(y):
            x0, y0 = min(x0, x), min(y0, y)
            x1, y1 = max(x1, x), max(y1, y)
    if not x0 <= x1:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    # at most 256 cells a side, and a little wider than the radius, so a pair within it
    # is never more than one cell apart, however the divisions round
    cell = max(radius, (x1 - x0) / 256.0, (y1 - y0) / 256.0, 1e-9) * (1.0 + 1e-6)
    nx = int((x1 - x0) / cell) + 1
    ny = int((y1 - y0) / cell) + 1
    head = np.full(nx * ny, -1, np.int64)
    nxt = np.full(n_r, -1, np.int64)
    for q in range(n_r - 1, -1, -1):
        x, y = refs[q, 0], refs[q, 1]
        if math.isfinite(x) and math.isfinite(y):
            k = min(int((x - x0) / cell), nx - 1) * ny + min(int((y - y0) / cell), ny - 1)
            nxt[q] = head[k]
            head[k] = q
    out_p = np.empty(16, np.int64)
    out_q = np.empty(16, np.int64)
    m = 0
    for i in range(n_p):
        x, y = px[i], py[i]
        if not (x0 - cell <= x <= x1 + cell and y0 - cell <= y <= y1 + cell):
            continue  # also NaN: no ref within radius
        cx = int((x - x0) / cell + 1.0) - 1  # floor, for x a little left of x0 too
        cy = int((y - y0) / cell + 1.0) - 1
        for gx in range(max(cx - 1, 0), min(cx + 2, nx)):
            for gy in range(max(cy - 1, 0), min(cy + 2, ny)):
                q = head[gx * ny + gy]
                while q >= 0:
                    if math.hypot(x - refs[q, 0], y - refs[q, 1]) <= radius:
                        if m == out_p.shape[0]:
                            out_p = np.concatenate((out_p, np.empty(m, np.int64)))
                            out_q = np.concatenate((out_q, np.empty(m, np.int64)))
                        out_p[m] = i
                        out_q[m] = q
                        m += 1
                    q = nxt[q]
    return out_p[:m].copy(), out_q[:m].copy()


@numba.njit(cache=_CACHE, nogil=True)
def gauss_newton_terms(  # pragma: no cover - compiled
    x: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    q: np.ndarray,
    sigma: np.ndarray,
    sa: np.ndarray,
    sb: np.ndarray,
    radius: float,
    size: int,
    huber: float,
    min_incidence: float,
    transposed: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """(H, g) of one Gauss-Newton step of `estimation.correct`, before the priors.

    For each hit: its residual and Jacobian (`estimation._residuals`), its Huber weight,
    and its 5 slots (scanner a's x, y, theta at ``3 sa``, target b's x, y at ``3 sb``; a
    robot held fixed has slot -1, whose entries are 0 at column 0), summed into H and g
    hit by hit and slot by slot, the order in which ``np.bincount`` summed them.
    ``transposed``: H's transpose, the same sums (its ``.T`` is H in Fortran order, as
    LAPACK takes it without a copy)."""
    H = np.zeros((size, size))
    g = np.zeros(size)
    _gauss_newton_sums(H, g, transposed, x, a, b, q, sigma, sa, sb, radius, huber, min_incidence)
    return H, g


@numba.njit(cache=_CACHE, nogil=True)
def _gauss_newton_sums(  # pragma: no cover - compiled
    H: np.ndarray,
    g: np.ndarray,
    transposed: bool,
    x: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    q: np.ndarray,
    sigma: np.ndarray,
    sa: np.ndarray,
    sb: np.ndarray,
    radius: float,
    huber: float,
    min_incidence: float,
) -> None:
    """`gauss_newton_terms`' sums, added to ``H`` and ``g`` in place; ``transposed``
    adds entry (i, j) at [j, i], so that the C-order array's memory, read column-major
    as LAPACK reads it, holds H: the same additions in the same order either way."""
    cols = np.zeros(5, np.int64)
    vals = np.zeros(5)
    # each scanner's heading's cosine and sine, once (the same values as per hit)
    cos_t = np.empty(x.shape[0])
    sin_t = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        cos_t[i], sin_t[i] = math.cos(x[i, 2]), math.sin(x[i, 2])
    for h in range(a.shape[0]):
        ia, ib = a[h], b[h]
        c, s = cos_t[ia], sin_t[ia]
        q0, q1 = q[h, 0], q[h, 1]
        rx = c * q0 - s * q1
        ry = s * q0 + c * q1
        dx = x[ia, 0] + rx - x[ib, 0]
        dy = x[ia, 1] + ry - x[ib, 1]
        n = max(math.hypot(dx, dy), 1e-9)
        ux, uy = dx / n, dy / n
        e = n - radius
        qn = max(math.hypot(q0, q1), 1e-9)
        cos_inc = abs((rx * ux + ry * uy) / qn)
        sig = sigma[h] * max(cos_inc, min_incidence)
        ja0, ja1, ja2, jb0, jb1 = ux, uy, -ux * ry + uy * rx, -ux, -uy
        # where the estimate's beam meets the estimated disc: the range residual along
        # the beam, its derivatives at no more grazing an incidence than min_incidence
        # (`estimation._residuals`)
        bx, by = rx / qn, ry / qn
        cx, cy = x[ib, 0] - x[ia, 0], x[ib, 1] - x[ia, 1]
        bd = bx * cx + by * cy
        disc = bd * bd - (cx * cx + cy * cy - radius * radius)
        if disc > 0.0:
            t = bd - math.sqrt(disc)
            nx = (t * bx - cx) / radius
            ny = (t * by - cy) / radius
            nb = -max(abs(nx * bx + ny * by), min_incidence)
            if t > 0.0:
                e = t - qn
                sig = sigma[h] * (t / qn)
                # t's derivatives (implicit, from |c_a + t b - c_b| = r): -n / (n . b) in
                # c_a, n / (n . b) in c_b, -t (n . b_perp) / (n . b) in theta_a; n . b < 0
                ja0, ja1 = -nx / nb, -ny / nb
                ja2 = -t * (nx * -by + ny * bx) / nb
                jb0, jb1 = nx / nb, ny / nb
        az = abs(e / sig)
        w = (1.0 if az <= huber else huber / max(az, 1e-12)) / sig**2
        if sa[h] >= 0:
            cols[0], cols[1], cols[2] = 3 * sa[h], 3 * sa[h] + 1, 3 * sa[h] + 2
            vals[0], vals[1], vals[2] = ja0, ja1, ja2
        else:
            cols[0] = cols[1] = cols[2] = 0
            vals[0] = vals[1] = vals[2] = 0.0
        if sb[h] >= 0:
            cols[3], cols[4] = 3 * sb[h], 3 * sb[h] + 1
            vals[3], vals[4] = jb0, jb1
        else:
            cols[3] = cols[4] = 0
            vals[3] = vals[4] = 0.0
        we = w * e
        for r in range(5):
            g[cols[r]] += vals[r] * we
            wr = w * vals[r]
            if transposed:
                for k in range(5):
                    H[cols[k], cols[r]] += wr * vals[k]
            else:
                for k in range(5):
                    H[cols[r], cols[k]] += wr * vals[k]


# scipy's LAPACK, the library `estimation`'s potrf and potrs wrappers call, called here
# directly (Fortran: every argument by address, matrices column-major). The kernels take
# them as arguments: numba cannot cache a function that reads a ctypes pointer global.
_VOID = ctypes.c_void_p
DPOTRF = ctypes.CFUNCTYPE(None, _VOID, _VOID, _VOID, _VOID, _VOID)(
    get_cython_function_address("scipy.linalg.cython_lapack", "dpotrf")
)
DPOTRS = ctypes.CFUNCTYPE(None, _VOID, _VOID, _VOID, _VOID, _VOID, _VOID, _VOID, _VOID)(
    get_cython_function_address("scipy.linalg.cython_lapack", "dpotrs")
)
DGESV = ctypes.CFUNCTYPE(None, _VOID, _VOID, _VOID, _VOID, _VOID, _VOID, _VOID, _VOID)(
    get_cython_function_address("scipy.linalg.cython_lapack", "dgesv")
)


@numba.njit(cache=_CACHE, nogil=True)
def _all_finite(a: np.ndarray) -> bool:  # pragma: no cover - compiled
    for v in a.ravel():  # noqa: SIM110 - a loop numba compiles
        if not math.isfinite(v):
            return False
    return True


@numba.njit(cache=_CACHE, nogil=True)
def mirror_lower(a: np.ndarray) -> None:  # pragma: no cover - compiled
    """Copy the lower triangle of the square ``a`` onto its upper one, in place."""
    n = a.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            a[i, j] = a[j, i]


@numba.njit(cache=_CACHE, nogil=True)
def update_slots(  # pragma: no cover - compiled
    a: np.ndarray, b: np.ndarray, tracked: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """Which hits `estimation.correct` uses and where: the leader (robot 0) and every
    robot not ``tracked`` are held fixed; a hit is used when one side is free and the
    other free or the leader. Returns (the hits used, the free robots, each used hit's
    scanner slot and target slot (-1: fixed), whether two free robots see each other)."""
    n = tracked.shape[0]
    slot = np.full(n, -1, np.int64)
    m = 0
    for i in range(1, n):
        if tracked[i]:
            slot[i] = m
            m += 1
    free = np.empty(m, np.int64)
    for i in range(1, n):
        if tracked[i]:
            free[slot[i]] = i
    use = np.empty(a.shape[0], np.int64)
    k = 0
    coupled = False
    for h in range(a.shape[0]):
        fa, fb = slot[a[h]] >= 0, slot[b[h]] >= 0
        if (fa or fb) and (a[h] == 0 or fa) and (b[h] == 0 or fb):
            use[k] = h
            k += 1
            coupled = coupled or (fa and fb)
    use = use[:k]
    sa = np.empty(k, np.int64)
    sb = np.empty(k, np.int64)
    for i in range(k):
        sa[i], sb[i] = slot[a[use[i]]], slot[b[use[i]]]
    return use, free, sa, sb, coupled


@numba.njit(cache=_CACHE, nogil=True)
def joint_update(  # pragma: no cover - compiled
    mean: np.ndarray,
    prior_info: np.ndarray,
    free: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    q: np.ndarray,
    sigma: np.ndarray,
    sa: np.ndarray,
    sb: np.ndarray,
    radius: float,
    huber: float,
    min_incidence: float,
    iterations: int,
    blocks: bool,
    potrf,  # noqa: ANN001 - `DPOTRF`
    potrs,  # noqa: ANN001 - `DPOTRS`
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """`estimation.correct` where the followers are coupled: ``iterations`` Gauss-Newton
    steps (`gauss_newton_terms`, the priors ``prior_info`` added to the diagonal blocks,
    a Cholesky solve), then, if ``blocks``, the diagonal 3 x 3 blocks of the inverse
    (a solve against the identity), symmetrised. The same arithmetic as the numpy and
    scipy calls it replaces, in their order; ``np.einsum``'s three-term sums, as it sums
    them (two accumulators: j = 0 and 2, then j = 1).

    Returns (the new means, the blocks, the last Cholesky factor (upper, as the
    returned array's transpose, the lower triangle as LAPACK left it), status): status 1
    where numpy or scipy would have raised (a non-finite matrix or vector, a matrix not
    positive definite), and the caller asks them, to raise what they raise."""
    m = free.shape[0]
    size = 3 * m
    x = mean.copy()
    fac = np.empty((size, size))  # read column-major (fac.T)
    out = np.zeros((m, 3, 3))
    up = np.array([ord("U")], np.uint8)
    nn = np.array([size], np.int32)
    one = np.array([1], np.int32)
    info = np.zeros(1, np.int32)
    dx = np.empty(3)
    for _ in range(iterations):
        fac[:] = 0.0  # H, read column-major
        g = np.zeros(size)
        _gauss_newton_sums(fac, g, True, x, a, b, q, sigma, sa, sb, radius, huber, min_incidence)
        for i in range(m):
            k = free[i]
            for c in range(3):
                dx[c] = x[k, c] - mean[k, c]
            dx[2] = _wrap(dx[2])
            for r in range(3):
                acc0 = 0.0
                acc1 = 0.0
                acc0 += prior_info[i, r, 0] * dx[0]
                acc1 += prior_info[i, r, 1] * dx[1]
                acc0 += prior_info[i, r, 2] * dx[2]
                g[3 * i + r] = (acc0 + acc1) + g[3 * i + r]
                for c in range(3):
                    fac[3 * i + c, 3 * i + r] += prior_info[i, r, c]
        if not _all_finite(fac):
            return x, out, fac, 1
        potrf(up.ctypes, nn.ctypes, fac.ctypes, nn.ctypes, info.ctypes)
        if info[0] != 0 or not _all_finite(g) or not _all_finite(fac):
            return x, out, fac, 1
        potrs(up.ctypes, nn.ctypes, one.ctypes, fac.ctypes, nn.ctypes, g.ctypes, nn.ctypes,
                info.ctypes)  # fmt: skip
        for i in range(m):
            k = free[i]
            for c in range(3):
                x[k, c] = x[k, c] + -g[3 * i + c]
            x[k, 2] = _wrap(x[k, 2])
    if blocks:
        eye = np.zeros((size, size))
        for i in range(size):
            eye[i, i] = 1.0
        potrs(up.ctypes, nn.ctypes, nn.ctypes, fac.ctypes, nn.ctypes, eye.ctypes, nn.ctypes,
                info.ctypes)  # fmt: skip
        # eye, column-major, is now the inverse X: X[i, j] = eye[j, i]
        for i in range(m):
            for r in range(3):
                for c in range(3):
                    xrc = eye[3 * i + c, 3 * i + r]
                    xcr = eye[3 * i + r, 3 * i + c]
                    out[i, r, c] = 0.5 * (xrc + xcr)
    return x, out, fac, 0


@numba.njit(cache=_CACHE, nogil=True)
def update_distances(  # pragma: no cover - compiled
    prior_mean: np.ndarray,
    prior_cov: np.ndarray,
    post_mean: np.ndarray,
    gesv,  # noqa: ANN001
) -> tuple[np.ndarray, int]:
    """`estimation.update_distances`: each row's squared Mahalanobis distance from its
    prior to its posterior mean, the heading wrapped, through LAPACK's ``gesv`` (`DGESV`,
    the routine ``np.linalg.solve`` calls) and ``np.einsum``'s three-term sum. Status 1:
    a covariance is singular, and the caller asks numpy, which says what to do then."""
    m = prior_mean.shape[0]
    out = np.zeros(m)
    a = np.empty((3, 3))
    x = np.empty(3)
    dx = np.empty(3)
    three = np.array([3], np.int32)
    one = np.array([1], np.int32)
    piv = np.zeros(3, np.int32)
    info = np.zeros(1, np.int32)
    for i in range(m):
        for c in range(3):
            dx[c] = post_mean[i, c] - prior_mean[i, c]
        dx[2] = _wrap(dx[2])
        for r in range(3):
            x[r] = dx[r]
            for c in range(3):
                a[c, r] = prior_cov[i, r, c]  # column-major
        gesv(three.ctypes, one.ctypes, a.ctypes, three.ctypes, piv.ctypes, x.ctypes,
             three.ctypes, info.ctypes)  # fmt: skip
        if info[0] != 0:
            return out, 1
        acc0 = 0.0
        acc1 = 0.0
        acc0 += dx[0] * x[0]
        acc1 += dx[1] * x[1]
        acc0 += dx[2] * x[2]
        out[i] = acc0 + acc1
    return out, 0


@numba.njit(cache=_CACHE, nogil=True)
def merged_pairs(  # pragma: no cover - compiled
    xy: np.ndarray, limit: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pairs (i < j, in row order) of the points ``xy`` closer than ``limit``, with
    their distances (``np.hypot``'s), as ``np.nonzero(np.triu(d < limit, 1))`` finds
    them."""
    n = xy.shape[0]
    pa, pb, pd = [0], [0], [0.0]
    for i in range(n):
        for j in range(i + 1, n):
            d = math.hypot(xy[i, 0] - xy[j, 0], xy[i, 1] - xy[j, 1])
            if d < limit:
                pa.append(i)
                pb.append(j)
                pd.append(d)
    return np.array(pa[1:], np.int64), np.array(pb[1:], np.int64), np.array(pd[1:])


@numba.njit(cache=_CACHE, nogil=True)
def _nanmin_step(m: float, d: float) -> float:  # pragma: no cover - compiled
    """One step of ``np.min``: nan wins, as it does there."""
    if m != m or d != d:
        return np.nan
    return d if d < m else m


@numba.njit(cache=_CACHE, nogil=True)
def close_pairs(  # pragma: no cover - compiled
    xy: np.ndarray, limit: float
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """The smallest centre distance of the robots at ``xy`` (nan if one is nan, as
    ``np.min`` of `supervision.separations` gives it), and the pairs (a < b) closer than
    ``limit``, in row order, with their distances."""
    n = xy.shape[0]
    low = np.inf
    a_out = np.empty(0, np.int64)
    b_out = np.empty(0, np.int64)
    d_out = np.empty(0)
    pa, pb, pd = [], [], []
    for a in range(n):
        for b in range(a + 1, n):
            d = math.hypot(xy[a, 0] - xy[b, 0], xy[a, 1] - xy[b, 1])
            low = _nanmin_step(low, d)
            if d < limit:
                pa.append(a)
                pb.append(b)
                pd.append(d)
    if len(pa):
        a_out = np.array(pa, np.int64)
        b_out = np.array(pb, np.int64)
        d_out = np.array(pd)
    return low, a_out, b_out, d_out


@numba.njit(cache=_CACHE, nogil=True)
def crowding(  # pragma: no cover - compiled
    here: np.ndarray,
    future: np.ndarray,
    movers: np.ndarray,
    clear: float,
    hard: float,
    doubt: np.ndarray,
    slack: float,
) -> tuple[np.ndarray, np.ndarray]:
    """`supervision.crowding` (``doubt`` of length 0 for none): the closest approach of
    each mover's predicted positions to every other robot's (future) and standing
    (here) position, against ``hard`` and ``clear`` widened by the two doubts."""
    n, steps = future.shape[0], future.shape[1]
    vs_future = np.zeros((n, n), np.bool_)
    vs_standing = np.zeros((n, n), np.bool_)
    widen = doubt.shape[0] > 0
    for k in range(n):
        if not movers[k]:
            continue
        for j in range(n):
            if j == k:
                continue
            now = math.hypot(here[k, 0] - here[j, 0], here[k, 1] - here[j, 1])
            gs = np.inf
            gf = np.inf
            for t in range(steps):
                fx, fy = future[k, t, 0], future[k, t, 1]
                gs = _nanmin_step(gs, math.hypot(fx - here[j, 0], fy - here[j, 1]))
                gf = _nanmin_step(gf, math.hypot(fx - future[j, t, 0], fy - future[j, t, 1]))
            cl, hd = clear, hard
            if widen:
                extra = doubt[k] + doubt[j]
                cl, hd = clear + extra, hard + extra
            vs_standing[k, j] = (gs < hd and gs < now - 1e-9) or (gs < cl and gs < now - slack)
            vs_future[k, j] = (gf < hd and gf < now - 1e-9) or (gf < cl and gf < now - slack)
    return vs_future, vs_standing


@numba.njit(cache=_CACHE, nogil=True)
def fit_centre(  # pragma: no cover - compiled
    pts: np.ndarray, radius: float, start: np.ndarray
) -> np.ndarray:
    """`segmentation._fit_centre`: Gauss-Newton for min sum (|p_i - c| - r)^2 from
    ``start`` (the dot products through BLAS, as numpy's ``@`` does them)."""
    c = start.copy()
    m = pts.shape[0]
    ux = np.empty(m)
    uy = np.empty(m)
    f = np.empty(m)
    for _ in range(20):
        for i in range(m):
            dx, dy = pts[i, 0] - c[0], pts[i, 1] - c[1]
            n = math.hypot(dx, dy)
            n = n if n > 1e-12 else 1e-12
            f[i] = n - radius
            ux[i], uy[i] = dx / n, dy / n
        a, b, e = np.dot(ux, ux), np.dot(ux, uy), np.dot(uy, uy)
        gx, gy = np.dot(ux, f), np.dot(uy, f)
        det = a * e - b * b
        if det <= 1e-12 * max(a * e, 1e-300):
            break
        sx, sy = (e * gx - b * gy) / det, (a * gy - b * gx) / det
        c[0] += sx
        c[1] += sy
        if sx * sx + sy * sy < 1e-16:
            break
    return c


@numba.njit(cache=_CACHE, nogil=True)
def _block_sum(a: np.ndarray, lo: int, n: int) -> float:  # pragma: no cover - compiled
    """numpy's sum of at most 128 values: in order below 8, else eight running sums."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - (n % 8):
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@numba.njit(cache=_CACHE, nogil=True)
def _pairwise_sum(a: np.ndarray, lo: int, n: int) -> float:  # pragma: no cover - compiled
    """``np.sum(a[lo:lo + n])`` of a contiguous float64 array, as numpy adds it up: a
    block of up to 128 directly (`_block_sum`), a longer stretch as the sum of its two
    halves (the first a multiple of 8 long). The halving is numpy's recursion, run on
    an explicit stack: numba cannot load a cached recursive function."""
    if n <= 128:
        return _block_sum(a, lo, n)
    s_lo = np.empty(64, np.int64)
    s_n = np.empty(64, np.int64)
    s_stage = np.zeros(64, np.int64)
    s_left = np.empty(64)
    s_lo[0], s_n[0], top = lo, n, 1
    ret, have = 0.0, False
    while top > 0:
        f = top - 1
        m = s_n[f]
        half = m // 2
        half -= half % 8
        if have:  # a child of frame f has returned ret
            if s_stage[f] == 1:
                s_left[f], s_stage[f] = ret, 2
                s_lo[top], s_n[top], s_stage[top] = s_lo[f] + half, m - half, 0
                top += 1
                have = False
            else:
                ret = s_left[f] + ret
                top -= 1
            continue
        if m <= 128:
            ret = _block_sum(a, s_lo[f], m)
            top -= 1
            have = True
            continue
        s_stage[f] = 1
        s_lo[top], s_n[top], s_stage[top] = s_lo[f], half, 0
        top += 1
    return ret


@numba.njit(cache=_CACHE, nogil=True)
def np_mean(a: np.ndarray) -> float:  # pragma: no cover - compiled
    """``np.mean`` of a contiguous 1-D float64 array, bit for bit."""
    return _pairwise_sum(a, 0, a.shape[0]) / a.shape[0]


@numba.njit(cache=_CACHE, nogil=True)
def rms_to_circle(  # pragma: no cover - compiled
    pts: np.ndarray, cx: float, cy: float, radius: float
) -> float:
    """`segmentation._rms_to_circle`: the RMS distance of ``pts`` from the circle."""
    m = pts.shape[0]
    sq = np.empty(m)
    for i in range(m):
        e = math.hypot(pts[i, 0] - cx, pts[i, 1] - cy) - radius
        sq[i] = e * e
    return math.sqrt(np_mean(sq))


@numba.njit(cache=_CACHE, nogil=True)
def _extent(pts: np.ndarray) -> float:  # pragma: no cover - compiled
    """`segmentation._extent`: the largest distance from either end point."""
    m = pts.shape[0]
    if m < 2:
        return 0.0
    a = -np.inf
    b = -np.inf
    for i in range(m):
        a = max(a, math.hypot(pts[i, 0] - pts[0, 0], pts[i, 1] - pts[0, 1]))
        b = max(b, math.hypot(pts[i, 0] - pts[m - 1, 0], pts[i, 1] - pts[m - 1, 1]))
    return max(a, b)


@numba.njit(cache=_CACHE, nogil=True)
def accept_disc(  # pragma: no cover - compiled
    idx: np.ndarray,
    r_all: np.ndarray,
    a_all: np.ndarray,
    pts_all: np.ndarray,
    sig: np.ndarray,
    radius: float,
) -> tuple[int, int, float, float, float, float, float, float]:
    """The disc test of `segmentation._accept_disc` up to its last step: ``(lo, hi, rms,
    cx, cy, px, py, r_max)``, where ``idx[lo:hi]`` is the piece (trimmed at its ends) a
    disc fits, with the fit's RMS and centre, the fit's start (the shortest beam + r,
    eqs. 20-21) and the piece's longest range; ``lo = hi = -1`` if none does. Whether a
    straight line fits as well (a BLAS dot product in numpy) is left to the caller."""
    n = idx.shape[0]
    trims = max(0, n // 3)
    lo, hi = 0, n
    sqrt2 = math.sqrt(2.0)
    for _ in range(trims + 1):
        m = hi - lo
        cur = idx[lo:hi]
        pts = np.empty((m, 2))
        sg = np.empty(m)
        k_min = 0
        r_max = -np.inf
        s_max = -np.inf
        for i in range(m):
            pts[i, 0], pts[i, 1] = pts_all[cur[i], 0], pts_all[cur[i], 1]
            sg[i] = sig[cur[i]]
            if r_all[cur[i]] < r_all[cur[k_min]]:
                k_min = i
            r_max = max(r_max, r_all[cur[i]])
            s_max = max(s_max, sg[i])
        d = r_all[cur[k_min]] + radius  # eqs. 20-21, the fit's start
        paper = np.array([d * math.cos(a_all[cur[k_min]]), d * math.sin(a_all[cur[k_min]])])
        c = fit_centre(pts, radius, paper) if m >= 2 else paper
        res = np.empty(m)
        sq = np.empty(m)
        for i in range(m):
            res[i] = math.hypot(pts[i, 0] - c[0], pts[i, 1] - c[1]) - radius
            sq[i] = res[i] * res[i]
        rms = math.sqrt(np_mean(sq))
        tol = 3.0 * np_mean(sg)
        tol_len = 2.0 * radius + 3.0 * sqrt2 * s_max
        if rms <= tol and math.hypot(c[0], c[1]) >= r_max - tol and _extent(pts) <= tol_len:
            return lo, hi, rms, c[0], c[1], paper[0], paper[1], r_max
        if m < 3:
            break
        if abs(res[0]) >= abs(res[m - 1]):
            lo += 1
        else:
            hi -= 1
    return -1, -1, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan


@numba.njit(cache=_CACHE, nogil=True)
def discs(  # pragma: no cover - compiled
    flat: np.ndarray,
    starts: np.ndarray,
    r_all: np.ndarray,
    a_all: np.ndarray,
    pts_all: np.ndarray,
    sig: np.ndarray,
    radius: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Step 3 of `segmentation.segment_scan` for every piece ``flat[starts[p]:starts[p +
    1]]``: ``(code, lo, hi, fit, rms, residual)`` per piece. ``code`` 0 drops the piece
    (no disc fits, or it is hidden on both sides, or with 1-2 hits on one), 1 keeps
    ``flat[lo:hi]`` (`accept_disc`'s trimmed piece), 2 keeps it unless a straight line
    fits it as well as the disc (RMS ``rms``; the BLAS dot products of that test stay
    in numpy), and -1 or -2 say the same of a piece partly hidden (one edge nearer).
    ``fit`` (P, 2) is the circle-fit estimator's centre (`segmentation._centre`: the
    fit, or the shortest beam + r when the fit is unfit or 1-2 hits) and ``residual``
    the RMS distance of the piece from that circle."""
    P = starts.shape[0] - 1
    n = r_all.shape[0]
    code = np.zeros(P, np.int64)
    lo_out = np.zeros(P, np.int64)
    hi_out = np.zeros(P, np.int64)
    fit = np.full((P, 2), np.nan)
    rms_out = np.full(P, np.nan)
    resid = np.full(P, np.nan)
    for p in range(P):
        idx = flat[starts[p] : starts[p + 1]]
        lo, hi, rms, cx, cy, px, py, r_max = accept_disc(idx, r_all, a_all, pts_all, sig, radius)
        if lo < 0:
            continue
        cur = idx[lo:hi]
        m = hi - lo
        # `segmentation._edges`: the beam just outside each end, clearly nearer / beyond
        near = np.zeros(2, np.bool_)
        far = np.zeros(2, np.bool_)
        for side in range(2):
            edge = cur[0] if side == 0 else cur[m - 1]
            nb = (edge - 1) % n if side == 0 else (edge + 1) % n
            rn, re = r_all[nb], r_all[edge]
            margin = 0.5 * radius + 3.0 * sig[edge]
            near[side] = math.isfinite(rn) and rn < re - margin
            far[side] = (not math.isfinite(rn)) or rn > re + margin
        if (near[0] and near[1]) or ((near[0] or near[1]) and m < 3):
            continue
        c = 2 if (not (far[0] and far[1]) and m >= 3) else 1
        code[p] = -c if (near[0] or near[1]) else c
        lo_out[p], hi_out[p] = starts[p] + lo, starts[p] + hi
        rms_out[p] = rms
        # `segmentation._centre` ("fit"): the shortest beam + r, or the fit if it is fit
        fx, fy = px, py
        if m >= 3 and not (
            not (math.isfinite(cx) and math.isfinite(cy))
            or math.hypot(cx, cy) < r_max
            or math.hypot(cx - px, cy - py) > (2.0 * radius)
        ):
            fx, fy = cx, cy
        fit[p, 0], fit[p, 1] = fx, fy
        resid[p] = rms_to_circle(pts_all[cur], fx, fy, radius)
    return code, lo_out, hi_out, fit, rms_out, resid


@numba.njit(cache=_CACHE, nogil=True)
def steer(  # pragma: no cover - compiled
    xy: np.ndarray,
    s: np.ndarray,
    count: np.ndarray,
    corner: np.ndarray,
    progress: np.ndarray,
    spinning: np.ndarray,
    rows: np.ndarray,
    pose: np.ndarray,
    goal: np.ndarray,
    lookahead: float,
    v_max: np.ndarray,
    wheel_radius: float,
    axle: float,
    max_wheel_speed: float,
    window: int,
    span: int,
    slow_down: float,
    creep: float,
    aligned: float,
    turn_in_place: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """`guidance.steer` row by row: (v, w, cross-track, to goal); advances ``progress``
    and ``spinning`` in place."""
    K = xy.shape[1]
    m = rows.shape[0]
    v_out, w_out = np.empty(m), np.empty(m)
    cross_out, goal_out = np.empty(m), np.empty(m)
    turn_rate = 2.0 * wheel_radius * max_wheel_speed / axle
    for i in range(m):
        j = rows[i]
        px, py, pth = pose[i, 0], pose[i, 1], pose[i, 2]
        start = progress[j]
        near, best = -1, 0.0
        for u in range(window):
            p = min(start + u, K - 1)
            d = math.hypot(xy[j, p, 0] - px, xy[j, p, 1] - py)
            if d != d:  # np.argmin stops at the first nan
                near, best = p, d
                break
            if near < 0 or d < best:
                near, best = p, d
        progress[j] = near
        target_s = s[j, near] + lookahead
        idx = near
        for u in range(span):
            if s[j, min(near + u, K - 1)] < target_s:
                idx += 1
        idx = min(idx, count[j] - 1)
        idx = min(idx, corner[j, min(near + 1, K - 1)])
        if count[j] - 1 <= idx:
            tx, ty = goal[i, 0], goal[i, 1]
        else:
            tx, ty = xy[j, idx, 0], xy[j, idx, 1]
        dx, dy = tx - px, ty - py
        c, sn = math.cos(pth), math.sin(pth)
        xl, yl = c * dx + sn * dy, -sn * dx + c * dy
        l2 = max(xl * xl + yl * yl, 1e-12)
        alpha = math.atan2(yl, xl)
        to_goal = math.hypot(goal[i, 0] - px, goal[i, 1] - py)
        v = v_max[i] * min(max(to_goal / slow_down, creep), 1.0)
        w = 2.0 * yl / l2 * v
        spin = abs(alpha) > (aligned if spinning[j] else turn_in_place)
        spinning[j] = spin
        if spin:
            sign = 1.0 if alpha > 0.0 else (-1.0 if alpha < 0.0 else 0.0)
            w = sign * turn_rate * min(1.0, 2.0 * abs(alpha))
            v = 0.0
        half = 0.5 * w * axle
        peak = max(abs(v + half), abs(v - half)) / wheel_radius
        k = max_wheel_speed / max(peak, 1e-300) if peak > max_wheel_speed else 1.0
        v_out[i], w_out[i] = v * k, w * k
        cross_out[i], goal_out[i] = best, to_goal
    return v_out, w_out, cross_out, goal_out


_EPS = float(np.finfo(np.float64).eps)


@numba.njit(cache=_CACHE, nogil=True)
def _sinc(x: float) -> float:  # pragma: no cover - compiled
    """``np.sinc`` as numpy computes it: sin(pi x) / (pi x), eps in place of 0."""
    y = math.pi * x
    if y == 0.0:
        y = _EPS
    return math.sin(y) / y


@numba.njit(cache=_CACHE, nogil=True)
def predict_positions(  # pragma: no cover - compiled
    pose: np.ndarray, v: np.ndarray, w: np.ndarray, taus: np.ndarray
) -> np.ndarray:
    """`supervision.predict_positions`: (n, S, 2) positions after driving (v, w) for each
    of ``taus``, by `kinematics.integrate_poses`' arithmetic."""
    n, m = pose.shape[0], taus.shape[0]
    out = np.empty((n, m, 2))
    for i in range(n):
        for t in range(m):
            a = w[i] * taus[t]
            mid = pose[i, 2] + 0.5 * a
            chord = v[i] * taus[t] * _sinc(0.5 * a / math.pi)
            out[i, t, 0] = pose[i, 0] + chord * math.cos(mid)
            out[i, t, 1] = pose[i, 1] + chord * math.sin(mid)
    return out


@numba.njit(cache=_CACHE, nogil=True)
def _np_max0(x: float) -> float:  # pragma: no cover - compiled
    """``np.maximum(x, 0.0)``: nan stays nan, and -0.0 stays -0.0."""
    return x if (x >= 0.0 or x != x) else 0.0


@numba.njit(cache=_CACHE, nogil=True)
def arrivals(  # pragma: no cover - compiled
    mean: np.ndarray,
    goal: np.ndarray,
    cov: np.ndarray,
    state: np.ndarray,
    tracked: np.ndarray,
    closed: bool,
    stop: float,
    tol: float,
    confidence: float,
    wants_to_move: np.ndarray,
    on_vertex: np.ndarray,
    settling: int,
    arrived: int,
    moving: int,
) -> tuple[np.ndarray, np.ndarray]:
    """`simulation._Execution._check_arrivals`' state changes, made in ``state``: the
    tracked followers that arrive now and those whose estimate left the tolerance, each
    in index order. ``stop`` is the distance at which a mover stops (settles); closed
    loop, a settling follower arrives when its estimate is within ``tol`` by
    ``confidence`` standard deviations of its major axis (`simulation._major_sigma`)."""
    n = mean.shape[0]
    new = np.zeros(n, np.bool_)
    lost = np.zeros(n, np.bool_)
    for k in range(n):
        if not tracked[k]:
            continue
        d = math.hypot(mean[k, 0] - goal[k, 0], mean[k, 1] - goal[k, 1])
        st = state[k]
        reached = wants_to_move[st] and d <= stop
        if closed:
            c00, c01, c11 = cov[k, 0, 0], cov[k, 0, 1], cov[k, 1, 1]
            tr = c00 + c11
            det = c00 * c11 - c01 * c01
            major = 0.5 * tr + math.sqrt(_np_max0(0.25 * tr * tr - det))
            sure = d + confidence * math.sqrt(_np_max0(major)) <= tol
            settle = st == settling or reached
            if reached:
                st = settling
            arrive = settle and sure
            lost_it = on_vertex[st] and d > tol
        else:
            arrive = reached
            lost_it = False
        new[k] = arrive and st != arrived
        if arrive:
            st = arrived
        if lost_it:
            st = moving
        state[k] = st
        lost[k] = lost_it
    return np.flatnonzero(new), np.flatnonzero(lost)


@numba.njit(cache=_CACHE, nogil=True)
def _wrap(a: float) -> float:  # pragma: no cover - compiled
    """`geometry.wrap_angle`."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@numba.njit(cache=_CACHE, nogil=True)
def move_and_predict(  # pragma: no cover - compiled
    true: np.ndarray,
    mean: np.ndarray,
    cov: np.ndarray,
    tracked: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    z: np.ndarray,
    z_turn: np.ndarray,
    travelled: np.ndarray,
    axle: float,
    dt: float,
    travel: float,
    turn: float,
    trans: np.ndarray,
) -> None:
    """One tick's motion, in place: the wheel distances of (v, w) over ``dt``
    (`guidance.wheel_distances`), the slip drawn as ``z`` (2, n) and ``z_turn`` (n,)
    (`estimation.odometry_draw`), the true poses moved on their exact arcs and the
    distance added to ``travelled``; then every tracked robot's estimate predicted
    from the commanded distances (`estimation.predict`), and its prediction's Jacobian
    multiplied into ``trans`` (n, 3, 3; empty: not kept), the product since the last
    joint update (`estimation.predict_joint`)."""
    k2 = travel * travel
    F = np.zeros((3, 3))
    G = np.zeros((3, 2))
    Q = np.zeros((2, 2))
    for i in range(true.shape[0]):
        half = 0.5 * w[i] * axle
        dr, dl = (v[i] + half) * dt, (v[i] - half) * dt
        ar, al = abs(dr), abs(dl)
        r = dr + travel * math.sqrt(ar) * z[0, i]
        left = dl + travel * math.sqrt(al) * z[1, i]
        extra = z_turn[i] * turn * math.sqrt(abs(dr - dl) / axle)
        ds, dth = 0.5 * (r + left), (r - left) / axle + extra
        x0, y0, th0 = true[i, 0], true[i, 1], true[i, 2]
        a = dth * 1.0
        mid = th0 + 0.5 * a
        chord = ds * 1.0 * _sinc(0.5 * a / math.pi)
        x1, y1 = x0 + chord * math.cos(mid), y0 + chord * math.sin(mid)
        true[i, 0], true[i, 1], true[i, 2] = x1, y1, _wrap(th0 + a)
        travelled[i] += math.hypot(x1 - x0, y1 - y0)
        if not tracked[i]:
            continue
        ds, dth = 0.5 * (dr + dl), (dr - dl) / axle
        mx, my, mth = mean[i, 0], mean[i, 1], mean[i, 2]
        a = dth * 1.0
        mid = mth + 0.5 * a
        chord = ds * 1.0 * _sinc(0.5 * a / math.pi)
        mean[i, 0], mean[i, 1] = mx + chord * math.cos(mid), my + chord * math.sin(mid)
        mean[i, 2] = _wrap(mth + a)
        hd = 0.5 * dth
        mid = mth + hd
        chord = ds * _sinc(hd / math.pi)
        c, s = math.cos(mid), math.sin(mid)
        F[:] = 0.0
        F[0, 0] = F[1, 1] = F[2, 2] = 1.0
        F[0, 2] = -chord * s
        F[1, 2] = chord * c
        G[:] = 0.0
        G[0, 0], G[1, 0] = c, s
        G[0, 1], G[1, 1] = -0.5 * chord * s, 0.5 * chord * c
        G[2, 1] = 1.0
        Q[0, 0] = 0.25 * k2 * (ar + al)
        Q[1, 1] = k2 * (ar + al) / (axle * axle) + turn * turn * abs(dr - dl) / axle
        Q[0, 1] = Q[1, 0] = 0.5 * k2 * (ar - al) / axle
        cov[i] = np.dot(np.dot(F, cov[i]), F.T) + np.dot(np.dot(G, Q), G.T)
        if trans.shape[0] > 0:
            trans[i] = np.dot(F, trans[i])


@numba.njit(cache=_CACHE, nogil=True)
def _nan_to_num(x: float) -> float:  # pragma: no cover - compiled
    """``np.nan_to_num(x)``: nan to 0, infinities to the largest finite floats."""
    if x != x:
        return 0.0
    if x == np.inf:
        return 1.7976931348623157e308
    if x == -np.inf:
        return -1.7976931348623157e308
    return x


@numba.njit(cache=_CACHE, nogil=True)
def _before(ra: float, ia: int, rb: float, ib: int) -> bool:  # pragma: no cover - compiled
    """Whether (-ra, ia) sorts before (-rb, ib) as ``np.lexsort`` sorts (nan last)."""
    a, b = -ra, -rb
    if a != a:
        return b != b and ia < ib
    if b != b:
        return True
    return a < b or (a == b and ia < ib)


@numba.njit(cache=_CACHE, nogil=True)
def clear_to_move(  # pragma: no cover - compiled
    vs_future: np.ndarray, vs_standing: np.ndarray, movers: np.ndarray, remaining: np.ndarray
) -> np.ndarray:
    """`supervision.clear_to_move`: the movers cleared by the priority rule (the longest
    remaining travel first, ties by index)."""
    n = movers.shape[0]
    order = np.empty(n, np.int64)
    cnt = 0
    for i in range(n):  # insertion sort, stable: a few robots, mostly in order
        if not movers[i]:
            continue
        p = cnt
        while p > 0 and _before(remaining[i], i, remaining[order[p - 1]], order[p - 1]):
            order[p] = order[p - 1]
            p -= 1
        order[p] = i
        cnt += 1
    rank = np.full(n, n, np.int64)
    for r in range(cnt):
        rank[order[r]] = r
    conflicted = np.zeros(n, np.bool_)
    cleared = np.zeros(n, np.bool_)
    for k in range(n):
        for j in range(n):
            if vs_future[k, j] or vs_standing[k, j]:
                conflicted[k] = True
                break
        cleared[k] = movers[k] and not conflicted[k]
    for r in range(cnt):
        k = order[r]
        if not conflicted[k]:
            continue
        ok = True
        for j in range(n):
            before = cleared[j] and rank[j] < rank[k]
            if (vs_future[k, j] and before) or vs_standing[k, j]:
                ok = False
                break
        cleared[k] = ok
    return cleared


@numba.njit(cache=_CACHE, nogil=True)
def supervise(  # pragma: no cover - compiled
    mean: np.ndarray,
    tracked: np.ndarray,
    cov: np.ndarray,
    closed: bool,
    v: np.ndarray,
    w: np.ndarray,
    taus: np.ndarray,
    active: np.ndarray,
    s: np.ndarray,
    count: np.ndarray,
    progress: np.ndarray,
    v_max: float,
    unseen: np.ndarray,
    doubt_sigma: float,
    unseen_doubt: float,
    clear: float,
    hard: float,
    slack: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The leader's check of a scene without obstacles, as the engine's numpy made it:
    the known robots where the leader believes them (the others nan) and then the robots
    seen but not identified (``unseen``, standing), each mover's predicted positions,
    the doubts (closed loop: `doubt_sigma` standard deviations of the major axis), the
    remaining travel times, `crowding` and `clear_to_move`. Returns (cleared, the
    crowding of standing robots, here, remaining), rows of the known robots first."""
    n1, u, ns = mean.shape[0], unseen.shape[0], taus.shape[0]
    n = n1 + u
    here = np.empty((n, 3))
    pose = np.empty((n1, 3))
    for i in range(n1):
        for c in range(3):
            here[i, c] = mean[i, c] if (tracked[i] or i == 0) else np.nan
            pose[i, c] = _nan_to_num(here[i, c])
    for i in range(u):
        here[n1 + i, 0], here[n1 + i, 1], here[n1 + i, 2] = unseen[i, 0], unseen[i, 1], 0.0
    future = np.empty((n, ns, 2))
    ahead = predict_positions(pose, v, w, taus)
    doubt = np.zeros(n)
    remaining = np.zeros(n)
    movers = np.zeros(n, np.bool_)
    for i in range(n):
        for t in range(ns):
            if i < n1 and active[i]:
                future[i, t, 0], future[i, t, 1] = ahead[i, t, 0], ahead[i, t, 1]
            else:
                future[i, t, 0], future[i, t, 1] = here[i, 0], here[i, 1]
        if i >= n1:
            doubt[i] = unseen_doubt
            continue
        movers[i] = active[i]
        if closed and tracked[i]:
            c00, c01, c11 = cov[i, 0, 0], cov[i, 0, 1], cov[i, 1, 1]
            tr = c00 + c11
            det = c00 * c11 - c01 * c01
            major = 0.5 * tr + math.sqrt(_np_max0(0.25 * tr * tr - det))
            doubt[i] = doubt_sigma * math.sqrt(_np_max0(major))
        last = count[i] - 1 if count[i] - 1 > 0 else 0
        remaining[i] = (s[i, last] - s[i, progress[i]]) / v_max
    vs_future, vs_standing = crowding(here, future, movers, clear, hard, doubt, slack)
    return clear_to_move(vs_future, vs_standing, movers, remaining), vs_standing, here, remaining


@numba.njit(cache=_CACHE, nogil=True)
def leader_misses(  # pragma: no cover - compiled
    ranges0: np.ndarray,
    mean: np.ndarray,
    cov: np.ndarray,
    which: np.ndarray,
    radius: float,
    step: float,
    noise_frac: float,
    max_range: float,
) -> tuple[np.ndarray, np.ndarray]:
    """`estimation.leader_misses`: per follower of ``which``, the leader's beams through
    the inner half of its estimated disc that returned, and those that returned from
    beyond its far side."""
    m, nb = which.shape[0], ranges0.shape[0]
    returned = np.zeros(m, np.int64)
    through = np.zeros(m, np.int64)
    r2 = radius**2
    for i in range(m):
        k = which[i]
        rx, ry = mean[k, 0] - mean[0, 0], mean[k, 1] - mean[0, 1]
        d = math.hypot(rx, ry)
        sig = math.sqrt(_np_max0(cov[k, 0, 0] + cov[k, 1, 1]))
        if not (d > 2.0 * radius and d < max_range and sig <= 0.25 * radius):
            continue
        bearing = math.atan2(ry, rx) - mean[0, 2]
        half = math.asin(0.5 * radius / d)
        lo = int(math.ceil((bearing - half) / step))
        hi = int(math.floor((bearing + half) / step))
        back = 0
        seen = 0
        for j in range(lo, hi + 1):
            rho = ranges0[j % nb]
            if not math.isfinite(rho):
                continue
            phi = j * step - bearing
            across = d * math.sin(phi)
            entry = d * math.cos(phi) - math.sqrt(_np_max0(r2 - across * across))
            back += 1
            if rho > entry + radius + 3.0 * sig + 3.0 * noise_frac * entry:
                seen += 1
        returned[i], through[i] = back, seen
    return returned, through


def warm() -> None:
    """Compile (or load from the cache) every kernel, on small runs that call each one
    with the argument types the engine uses."""
    from dataclasses import replace

    from .choices import METHODS
    from .scenario import LocalizationSpec, Scenario, random_scenario
    from .simulation import simulate

    for k, mode in enumerate(("cooperative", "leader")):
        base = Scenario(localization=LocalizationSpec(mode))
        s = random_scenario(6, 200.0, np.random.default_rng(k), base=base)
        for method in METHODS if k == 0 else (s.method,):
            simulate(s, method)  # CAPT's per-robot speeds, too
        simulate(replace(s, motion=replace(s.motion, guidance="open-loop")), s.method)


if __name__ == "__main__":
    warm()
