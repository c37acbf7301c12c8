"""Types of the compiled module `_segmentation` (``_segmentation.pyx``)."""

import numpy as np
from numpy.typing import NDArray

def fit_centre(
    pts: NDArray[np.float64], radius: float, start: NDArray[np.float64]
) -> NDArray[np.float64]: ...
def _block_sum(a: NDArray[np.float64], lo: int, n: int) -> float: ...
def _pairwise_sum(a: NDArray[np.float64], lo: int, n: int) -> float: ...
def np_mean(a: NDArray[np.float64]) -> float: ...
def rms_to_circle(pts: NDArray[np.float64], cx: float, cy: float, radius: float) -> float: ...
def _extent(pts: NDArray[np.float64]) -> float: ...
def accept_disc(
    idx: NDArray[np.int64],
    r_all: NDArray[np.float64],
    a_all: NDArray[np.float64],
    pts_all: NDArray[np.float64],
    sig: NDArray[np.float64],
    radius: float,
) -> tuple[int, int, float, float, float, float, float, float]: ...
def discs(
    flat: NDArray[np.int64],
    starts: NDArray[np.int64],
    r_all: NDArray[np.float64],
    a_all: NDArray[np.float64],
    pts_all: NDArray[np.float64],
    sig: NDArray[np.float64],
    radius: float,
) -> tuple[
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
]: ...
def segment(
    r_all: NDArray[np.float64],
    a_all: NDArray[np.float64],
    radius: float,
    range_noise: float,
    range_floor: float,
    max_gap: int,
    dropout: float,
) -> tuple[
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.bool_],
    NDArray[np.float64],
    NDArray[np.float64],
]: ...
