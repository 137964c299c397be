"""Antiskid supervision around the law: data plausibility, fail-safe reversion, locked-wheel
protection and the low-speed dropout, as aircraft antiskid systems provide them.

- Speed data that time out (E2E) or are implausible (wheel faster than the aircraft, a speed
  jump no aircraft can make) revert the controller to FAILSAFE: a capped direct-braking torque,
  like an A320 alternate brake with its pressure cap. It recovers after a run of good samples.
- Locked-wheel protection: above a minimum speed, a wheel far below the reference is released.
- Below the dropout speed the antiskid is off (the paper: ABS off below 0.1 m/s).
"""

from __future__ import annotations

from .ablf import ControlOutput
from .modes import Mode, Status
from .params import FailsafeParams


class Supervisor:
    """Wraps a law's step(V, w) with the checks above; deterministic, no I/O."""

    def __init__(self, law, params: FailsafeParams, radius_m: float, law_mode: int):
        self.law, self.p, self.radius_m, self.law_mode = law, params, radius_m, law_mode
        self.failsafe = False
        self.good = 0
        self.last_speed: float | None = None

    def implausible(self, speed_mps: float, wheel_radps: float) -> bool:
        p = self.p
        bad = self.radius_m * wheel_radps > speed_mps + p.wheel_overspeed_mps
        if self.last_speed is not None and abs(speed_mps - self.last_speed) > p.max_speed_step_mps:
            bad = True
        return bad

    def step(self, speed_mps: float, wheel_radps: float, timed_out: bool = False) -> ControlOutput:
        p = self.p
        if timed_out:
            self.failsafe, self.good = True, 0
            return ControlOutput(p.failsafe_torque_nm, Mode.FAILSAFE, Status.SPEED_TIMEOUT)
        bad = self.implausible(speed_mps, wheel_radps)
        self.last_speed = speed_mps
        if bad:
            self.failsafe, self.good = True, 0
            return ControlOutput(p.failsafe_torque_nm, Mode.FAILSAFE, Status.SPEED_IMPLAUSIBLE)
        if self.failsafe:
            self.good += 1
            if self.good < p.recover_samples:
                return ControlOutput(p.failsafe_torque_nm, Mode.FAILSAFE, Status.OK)
            self.failsafe = False
        if speed_mps < p.low_speed_dropout_mps:
            return ControlOutput(0.0, Mode.OFF, Status.LOW_SPEED_DROPOUT)
        if speed_mps > p.locked_wheel_min_speed_mps and \
                self.radius_m * wheel_radps < (1.0 - p.locked_wheel_slip) * speed_mps:
            return ControlOutput(0.0, self.law_mode, Status.LOCKED_WHEEL_RELEASE)
        return self.law.step(speed_mps, wheel_radps)
