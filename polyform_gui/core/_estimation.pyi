"""Types of the compiled module `_estimation` (``_estimation.pyx``): arrays in (float64,
int64 or bool, made C-contiguous on the way in), numpy arrays out."""

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

F = NDArray[np.float64]
I = NDArray[np.int64]

def gate_pairs(
    scanners: ArrayLike,
    targets_of: ArrayLike,
    mean: ArrayLike,
    cov: ArrayLike,
    radius: float,
    max_range: float,
) -> tuple[I, I, I, F, F, F]: ...
def _range_rules_out(
    rho: float,
    dist: float,
    radius: float,
    gate: float,
    noise_frac: float,
    sigma_floor: float,
    gate_sigma: float,
) -> bool: ...
def _gated_hit(
    rho: float,
    beam: int,
    step: float,
    beam_dir: F,
    have: NDArray[np.bool_],
    mean: ArrayLike,
    a: int,
    b: int,
    c: float,
    s: float,
    radius: float,
    gate: float,
    noise_frac: float,
    sigma_floor: float,
    gate_sigma: float,
) -> tuple[bool, float, float, float, float]: ...
def sightings(
    ranges: ArrayLike,
    kk: ArrayLike,
    aa: ArrayLike,
    bb: ArrayLike,
    rel: ArrayLike,
    dist: ArrayLike,
    gate: ArrayLike,
    mean: ArrayLike,
    radius: float,
    step: float,
    noise_frac: float,
    sigma_floor: float,
    gate_sigma: float,
    dropped: ArrayLike,
) -> tuple[I, I, F, F]: ...
def sweep_hits(
    ranges: ArrayLike,
    mean: ArrayLike,
    cov: ArrayLike,
    tracked: ArrayLike,
    cooperative: bool,
    radius: float,
    step: float,
    noise_frac: float,
    max_range: float,
    floor: float,
    follower_range: float,
    sigma_floor: float,
    gate_sigma: float,
) -> tuple[I, I, F, F]: ...
def _gauss_newton_sums(
    H: F,
    g: F,
    transposed: bool,
    x: ArrayLike,
    a: ArrayLike,
    b: ArrayLike,
    q: ArrayLike,
    sigma: ArrayLike,
    sa: ArrayLike,
    sb: ArrayLike,
    radius: float,
    huber: float,
    min_incidence: float,
    upper: bool = False,
) -> None: ...
def gauss_newton_terms(
    x: ArrayLike,
    a: ArrayLike,
    b: ArrayLike,
    q: ArrayLike,
    sigma: ArrayLike,
    sa: ArrayLike,
    sb: ArrayLike,
    radius: float,
    size: int,
    huber: float,
    min_incidence: float,
    transposed: bool = False,
) -> tuple[F, F]: ...
def _all_finite(a: ArrayLike) -> bool: ...
def mirror_lower(a: F) -> None: ...
def update_slots(a: ArrayLike, b: ArrayLike, tracked: ArrayLike) -> tuple[I, I, I, I, bool]: ...
def update_distances(
    prior_mean: ArrayLike, prior_cov: ArrayLike, post_mean: ArrayLike, gesv: Any = None
) -> tuple[F, int]: ...
def joint_update(
    mean: ArrayLike,
    prior_info: ArrayLike,
    free: ArrayLike,
    a: ArrayLike,
    b: ArrayLike,
    q: ArrayLike,
    sigma: ArrayLike,
    sa: ArrayLike,
    sb: ArrayLike,
    radius: float,
    huber: float,
    min_incidence: float,
    iterations: int,
    blocks: bool,
    potrf: Any = None,
    potrs: Any = None,
) -> tuple[F, F, F, int]: ...
def correct(
    mean: F,
    cov: F,
    a: ArrayLike,
    b: ArrayLike,
    q: ArrayLike,
    sigma: ArrayLike,
    radius: float,
    tracked: ArrayLike,
    iterations: int,
    huber: float,
    min_incidence: float,
    block_inverse_from: int,
) -> tuple[F, F, int]: ...
def predict_joint(joint: ArrayLike, cov: ArrayLike, trans: ArrayLike) -> F: ...
def correct_joint(
    mean: F,
    cov: F,
    joint: F,
    a: ArrayLike,
    b: ArrayLike,
    q: ArrayLike,
    sigma: ArrayLike,
    radius: float,
    tracked: ArrayLike,
    iterations: int,
    huber: float,
    min_incidence: float,
) -> tuple[F, F, F, int]: ...
def correct_sweep(
    ranges: ArrayLike,
    mean: F,
    cov: F,
    tracked: ArrayLike,
    joint: F | None,
    trans: F,
    cooperative: bool,
    radius: float,
    step: float,
    noise_frac: float,
    max_range: float,
    floor: float,
    follower_range: float,
    sigma_floor: float,
    gate_sigma: float,
    huber: float,
    min_incidence: float,
    iterations: int,
    block_inverse_from: int,
) -> tuple[F, F, F | None, int]: ...
def merged_pairs(xy: ArrayLike, limit: float) -> tuple[I, I, F]: ...
def leader_misses(
    ranges0: ArrayLike,
    mean: ArrayLike,
    cov: ArrayLike,
    which: ArrayLike,
    radius: float,
    step: float,
    noise_frac: float,
    max_range: float,
) -> tuple[I, I]: ...
def track_checks(
    tracked: ArrayLike,
    mean: ArrayLike,
    cov: ArrayLike,
    prior_mean: ArrayLike,
    prior_cov: ArrayLike,
    ranges0: ArrayLike,
    at_mean: ArrayLike,
    at_cov: ArrayLike,
    merged: float,
    gate: float,
    miss_beams: int,
    radius: float,
    step: float,
    noise_frac: float,
    max_range: float,
) -> bool: ...
