"""The plant's landing states, regions and diagnostic status, as the DBC's value tables define
them (tests/test_enums.py holds every enum equal to its table)."""

from __future__ import annotations

from enum import IntEnum
from typing import TYPE_CHECKING

if TYPE_CHECKING:       # numpy only where called: not in the node processes' start-up
    import numpy as np


class LandingState(IntEnum):
    WAITING = 0
    BRAKING = 1
    STOPPED = 2
    ABORTED = 3


class AirGround(IntEnum):
    """PLANT_Speeds.AIR_GROUND: GROUND is weight on wheels (0, what a frame without the bit says)."""
    GROUND = 0
    AIR = 1

    @classmethod
    def of(cls, weight_on_wheels: bool) -> "AirGround":
        return cls.GROUND if weight_on_wheels else cls.AIR


class DiagStatus(IntEnum):
    """PLANT_Diag.STATUS."""
    OK = 0
    FEEDBACK_TIMEOUT_HOLD = 1
    E2E_ERROR = 2


class BrakesHot(IntEnum):
    """PLANT_BrakeHeat.BRAKES_HOT."""
    NORMAL = 0
    HOT = 1


class Region(IntEnum):
    HEALTHY = 0
    LIGHT = 1
    DEEP = 2
    STOPPED = 3


def region_of(slip: float, lambda_star: float, k_c: float) -> Region:
    """Fig. 3's region of one slip value: healthy up to lambda*, light up to k_c, deep above (NaN
    deep, as in `regions_of`). Plain comparisons: the plant classifies every diagnostic frame, and
    numpy on one value cost tens of us of its real-time cycle."""
    return Region.HEALTHY if slip <= lambda_star else Region.LIGHT if slip <= k_c else Region.DEEP


def regions_of(slip: np.ndarray, lambda_star: float | np.ndarray, k_c: float | np.ndarray) -> np.ndarray:
    """Fig. 3's region (Region values) of every slip value: the one classification (lambda* and k_c
    one value, or one per slip value)."""
    import numpy as np
    return np.where(slip <= lambda_star, Region.HEALTHY, np.where(slip <= k_c, Region.LIGHT, Region.DEEP))
