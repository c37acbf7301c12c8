"""Types of the compiled module `_identification` (``_identification.pyx``)."""

import numpy as np
from numpy.typing import NDArray

def _free_one(
    ranges: NDArray[np.float64],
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
) -> bool: ...
def _hint_one(
    ranges: NDArray[np.float64],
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
) -> bool: ...
def _says_free(
    ranges: NDArray[np.float64],
    row: int,
    o: NDArray[np.float64],
    x: float,
    y: float,
    u: float,
    radius: float,
    noise: float,
    floor: float,
    strict: bool,
    margin: float,
) -> bool: ...
def free_pairs(
    ranges: NDArray[np.float64],
    scanner: NDArray[np.int64],
    pose: NDArray[np.float64],
    pts: NDArray[np.float64],
    unc: NDArray[np.float64],
    radius: float,
    noise: float,
    floor: float,
    strict: bool,
    margin: float,
) -> NDArray[np.bool_]: ...
def free_any(
    ranges: NDArray[np.float64],
    scanner: NDArray[np.int64],
    pose: NDArray[np.float64],
    pts: NDArray[np.float64],
    unc: NDArray[np.float64],
    radius: float,
    noise: float,
    floor: float,
    strict: bool,
    margin: float,
) -> NDArray[np.bool_]: ...
def beams_through_references(
    ranges: NDArray[np.float64],
    j: int,
    h_r: NDArray[np.int64],
    q_r: NDArray[np.int64],
    pose: NDArray[np.float64],
    dtheta: NDArray[np.float64],
    g_ac: NDArray[np.float64],
    ref_xy: NDArray[np.float64],
    ref_g: NDArray[np.float64],
    bound: NDArray[np.int64],
    radius: float,
    noise: float,
    floor: float,
    margin: float,
) -> tuple[NDArray[np.bool_], NDArray[np.int64]]: ...
def pairs_within(
    px: NDArray[np.float64], py: NDArray[np.float64], refs: NDArray[np.float64], radius: float
) -> tuple[NDArray[np.int64], NDArray[np.int64]]: ...
def refine(
    p0: NDArray[np.float64],
    w_b: NDArray[np.float64],
    s_b: NDArray[np.float64],
    pm: NDArray[np.float64],
    q: NDArray[np.float64],
    s_s: NDArray[np.float64],
    radius: float,
) -> tuple[NDArray[np.float64], float] | None: ...
