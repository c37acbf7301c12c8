"""Simulated RP LIDAR (eq. 9): a 360-degree sweep from the robot's heading, anticlockwise."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class LidarSpec:
    """What one robot's RP LIDAR is. Distances are in arena units (1 unit = 1 cm).

    Defaults model the RPLIDAR A1 datasheet: 1 degree resolution at 5.5 Hz, range
    0.15-12 m, range noise about 1 % of the range.
    """

    step_deg: float = 1.0
    min_range: float = 15.0
    max_range: float = 1200.0
    noise_frac: float = 0.01
    resolution: float = 0.0
    dropout: float = 0.0
    rate_hz: float = 5.5

    @property
    def n_beams(self) -> int:
        return int(round(360.0 / self.step_deg))

    @property
    def step_rad(self) -> float:
        return math.radians(self.step_deg)
