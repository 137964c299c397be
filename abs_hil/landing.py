"""The plant's landing states, regions and diagnostic status, as the DBC's value tables define
them (tests/test_enums.py holds every enum equal to its table)."""

from enum import IntEnum


class LandingState(IntEnum):
    WAITING = 0
    BRAKING = 1
    STOPPED = 2
    ABORTED = 3


class DiagStatus(IntEnum):
    """PLANT_Diag.STATUS."""
    OK = 0
    FEEDBACK_TIMEOUT_HOLD = 1
    E2E_ERROR = 2


class Region(IntEnum):
    HEALTHY = 0
    LIGHT = 1
    DEEP = 2
    STOPPED = 3


def region_of(slip: float, lambda_star: float, k_c: float) -> Region:
    if slip <= lambda_star:
        return Region.HEALTHY
    return Region.LIGHT if slip <= k_c else Region.DEEP
