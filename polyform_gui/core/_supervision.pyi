"""Types of the compiled module `_supervision` (``_supervision.pyx``)."""

import numpy as np
from numpy.typing import NDArray

def predict_positions(
    pose: NDArray[np.float64],
    v: NDArray[np.float64],
    w: NDArray[np.float64],
    taus: NDArray[np.float64],
) -> NDArray[np.float64]: ...
def close_pairs(
    xy: NDArray[np.float64], limit: float
) -> tuple[float, NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]: ...
def crowding(
    here: NDArray[np.float64],
    future: NDArray[np.float64],
    movers: NDArray[np.bool_],
    clear: float,
    hard: float,
    doubt: NDArray[np.float64],
    slack: float,
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]: ...
def clear_to_move(
    vs_future: NDArray[np.bool_],
    vs_standing: NDArray[np.bool_],
    movers: NDArray[np.bool_],
    remaining: NDArray[np.float64],
) -> NDArray[np.bool_]: ...
def supervise(
    mean: NDArray[np.float64],
    tracked: NDArray[np.bool_],
    cov: NDArray[np.float64],
    closed: bool,
    v: NDArray[np.float64],
    w: NDArray[np.float64],
    taus: NDArray[np.float64],
    active: NDArray[np.bool_],
    s: NDArray[np.float64],
    count: NDArray[np.int64],
    progress: NDArray[np.int64],
    v_max: float,
    unseen: NDArray[np.float64],
    doubt_sigma: float | NDArray[np.float64],
    unseen_doubt: float,
    clear: float,
    hard: float,
    slack: float,
    priority: float | NDArray[np.float64] = ...,
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.float64], NDArray[np.float64]]: ...
def _sinc(x: float) -> float: ...
def _nanmin_step(m: float, d: float) -> float: ...
def _nan_to_num(x: float) -> float: ...
def _before(ra: float, ia: int, rb: float, ib: int) -> bool: ...
