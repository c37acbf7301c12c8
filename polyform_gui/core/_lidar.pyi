"""Types of the compiled module `_lidar` (``_lidar.pyx``)."""

import numpy as np
from numpy.typing import NDArray

def box_exit(
    p: NDArray[np.float64], rows: NDArray[np.int64], local: NDArray[np.float64], w: float, h: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]: ...
def cast_discs(
    p: NDArray[np.float64],
    rows: NDArray[np.int64],
    local: NDArray[np.float64],
    radius: float,
    ranges: NDArray[np.float64],
    target: NDArray[np.int64],
    cos_a: NDArray[np.float64],
    sin_a: NDArray[np.float64],
) -> None: ...
def sweep_ranges(
    p: NDArray[np.float64],
    local: NDArray[np.float64],
    w: float,
    h: float,
    radius: float,
    kept_p: NDArray[np.float64],
    walls: NDArray[np.float64],
    cos_a: NDArray[np.float64],
    sin_a: NDArray[np.float64],
) -> tuple[NDArray[np.float64], bool]: ...
def apply_noise(
    r: NDArray[np.float64],
    z: NDArray[np.float64],
    noise_frac: float,
    resolution: float,
    min_range: float,
    max_range: float,
) -> None: ...
