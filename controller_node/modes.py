"""Controller mode and status codes, as the DBC's value tables define them (tests/test_enums.py
holds them equal)."""

from enum import IntEnum


class Mode(IntEnum):
    OFF = 0
    ABLF = 1
    PBM = 2
    FAILSAFE = 3
    EXTERNAL = 4       # a law from outside the project (controller.type: module:Class)


class Status(IntEnum):
    OK = 0
    SPEED_TIMEOUT = 1
    SPEED_IMPLAUSIBLE = 2
    LOCKED_WHEEL_RELEASE = 3
    LOW_SPEED_DROPOUT = 4
    E2E_ERROR = 5
    SENSOR_FAILED = 6  # the wheel-speed transducer is declared failed: antiskid inoperative, brake degraded
    HYDROPLANE_RELEASE = 7     # the wheel far below the reference speed: released (controller.protections)
    TOUCHDOWN_PROTECTION = 8   # in the air, or not yet spun up after touchdown: released
    REFERENCE_RELEASE = 9      # scheduled: the wheel spins up to re-anchor the wheels' reference speed
    REFERENCE_FAILED = 10      # the reference ground speed lost (the inertial reference, single channel): degraded


class AutobrakeState(IntEnum):
    OFF = 0            # controller.brake_command: pedal
    ARMED = 1          # selected, not braking yet (before the onset; RTO: until a reject engages it)
    ACTIVE = 2         # braking to its target (MAX, RTO: full antiskid braking)
    DISARMED = 3       # a pedal input (or the antiskid lost): the pedal command applies


class AutobrakeMode(IntEnum):
    NONE = 0           # controller.brake_command: pedal
    LO = 1
    MED = 2
    MAX = 3
    RTO = 4
