"""Types of the compiled module `_kinematics` (``_kinematics.pyx``)."""

import numpy as np
from numpy.typing import NDArray

def move_and_predict(
    true: NDArray[np.float64],
    mean: NDArray[np.float64],
    cov: NDArray[np.float64],
    tracked: NDArray[np.bool_],
    v: NDArray[np.float64],
    w: NDArray[np.float64],
    z: NDArray[np.float64],
    z_turn: NDArray[np.float64],
    travelled: NDArray[np.float64],
    axle: float,
    dt: float,
    travel: float,
    turn: float,
    trans: NDArray[np.float64],
) -> None: ...
def arrivals(
    mean: NDArray[np.float64],
    goal: NDArray[np.float64],
    cov: NDArray[np.float64],
    state: NDArray[np.int8],
    tracked: NDArray[np.bool_],
    closed: bool,
    stop: float,
    tol: float,
    confidence: float,
    wants_to_move: NDArray[np.bool_],
    on_vertex: NDArray[np.bool_],
    settling: int,
    arrived: int,
    moving: int,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]: ...
def _sinc(x: float) -> float: ...
def _wrap(a: float) -> float: ...
def _np_max0(x: float) -> float: ...
