"""Types of the compiled module `_guidance` (``_guidance.pyx``)."""

import numpy as np
from numpy.typing import NDArray

def steer(
    xy: NDArray[np.float64],
    s: NDArray[np.float64],
    count: NDArray[np.int64],
    corner: NDArray[np.int64],
    progress: NDArray[np.int64],
    spinning: NDArray[np.bool_],
    rows: NDArray[np.int64],
    pose: NDArray[np.float64],
    goal: NDArray[np.float64],
    lookahead: float,
    v_max: NDArray[np.float64],
    wheel_radius: float,
    axle: float,
    max_wheel_speed: float,
    window: int,
    span: int,
    slow_down: float,
    creep: float,
    aligned: float,
    turn_in_place: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]: ...
