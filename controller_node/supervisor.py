"""Antiskid supervision around the law: data plausibility, fail-safe reversion, locked-wheel
protection, wheel-speed transducer monitoring and the low-speed dropout, as aircraft antiskid
systems provide them.

- Speed data that time out (E2E) or are implausible (wheel faster than the aircraft, a speed
  jump no aircraft can make) revert the controller to FAILSAFE: a capped direct-braking torque,
  like an A320 alternate brake with its pressure cap. It recovers after a run of good samples.
- A wheel-speed sensor found stuck, noisy or lastingly implausible (`SensorMonitor`) is declared
  failed for the rest of the landing: that wheel's antiskid is inoperative (STATUS SENSOR_FAILED,
  MODE FAILSAFE) and its brake gets the pilot's command capped at `sensor_check.failed_torque_nm`.
- A failed reference speed (`fail_reference`: the inertial reference lost, with the single channel, which
  has no wheels' reference to revert to) makes the antiskid inoperative the same way, for every brake
  (STATUS REFERENCE_FAILED, MODE FAILSAFE): with channels per wheel the channels revert to the wheels'
  reference instead (channels.py).
- Locked-wheel protection: above a minimum speed, a wheel far below the reference is released:
  a slip threshold (R_g*w below (1 - locked_wheel_slip) V_x), so a band that narrows with speed.
- Hydroplane protection (`controller.protections`, 737NG): a wheel more than a fixed speed (50 kt)
  below the reference is released (STATUS HYDROPLANE_RELEASE): a speed difference, not a slip, so
  at high speed it releases at a lower slip than the locked-wheel check (25.7 m/s at 72 m/s is slip
  0.36), and below 50 kt it cannot act. The locked-wheel check runs first: a wheel both locked and
  hydroplaning reports LOCKED_WHEEL_RELEASE, as before; either way the torque is 0.
- Touchdown protection (`controller.protections`, 737NG): the brake released (STATUS
  TOUCHDOWN_PROTECTION) while not weight on wheels (WOW), and after touchdown until the wheel's rim
  speed has been above 70 kt for 0.7 s, or 3 s of continuous WOW, whichever first. It arms when the
  controller sees the aircraft in the air: a landing that starts on the ground (the paper's, and
  every caller that gives no WOW) starts after it. It runs before the dropout (the wheels' reference
  speed is 0 in the air) and the locked-wheel and hydroplane checks (a wheel not spun up is below
  both): it is their cause. In the air the sensor monitor does not run: a wheel at rest in the air
  is not a stuck transducer.
- Below the dropout speed the antiskid is off and the wheel gets the pilot's command
  (`controller.pedal_torque_nm`); 10 kt by default, the paper's 0.1 m/s in scenarios/paper.yaml.

The order in one sample: a failed sensor, a speed timeout, implausible data, the fail-safe's
recovery, touchdown protection, the dropout, the locked wheel, hydroplaning, then the law.

Wherever the antiskid hands the brake over (the dropout, a failed sensor) the torque moves from
the last command to the new one at `controller.pedal_ramp_nm_per_s`: no step.

With `controller.brake_command: autobrake` (autobrake.py) the autobrake's torque stands in for the
pilot's command: the law's torque is limited to it (antiskid priority), below the dropout the wheel
gets it instead of the pedal's; when it disarms, the pedal's command is reached from the last one at
`pedal_ramp_nm_per_s` (a lower command, e.g. an antiskid release, at once). A failed wheel-speed
sensor (antiskid inoperative) disarms it.
"""

from __future__ import annotations

import dataclasses

from .ablf import ControlOutput
from .autobrake import Autobrake
from .modes import AutobrakeState, Mode, Status
from .params import ControllerParams, SensorCheckParams

# The second difference of white noise of sd s has variance (1 + 4 + 1) s^2.
SECOND_DIFFERENCE_VARIANCE = 6.0


def ramp_toward(last_nm: float, target_nm: float, max_step_nm: float) -> float:
    """`last_nm` moved toward `target_nm` by at most `max_step_nm`."""
    step = target_nm - last_nm
    return last_nm + (max_step_nm if step > max_step_nm else max(step, -max_step_nm))


class SensorMonitor:
    """One wheel's speed transducer: stuck, noisy or implausible against the reference; latched.

    - stuck: `stuck_samples` successive samples each bit for bit equal to the one before, while V_x
      is above `min_speed_mps` (a rolling wheel's speed changes every sample: at 1 m/s^2 and
      R_g = 0.3 m by 3.3 mrad/s a millisecond, three DBC quanta of 1 mrad/s);
    - noisy: the running mean square of the second differences w_k - 2 w_k-1 + w_k-2 (time constant
      `noise_window_s`) above 6 `noise_sd_limit_radps`^2, what white noise of that sd gives; the
      wheel's own dynamics give far less (docs/faults.md has the bound and the clean landings' values);
    - implausible: `implausible_samples` successive samples of the wheel faster than the aircraft.
    """

    def __init__(self, p: SensorCheckParams, period_s: float):
        self.p = p
        self.alpha = min(1.0, period_s / p.noise_window_s)
        self.limit_mean_square = SECOND_DIFFERENCE_VARIANCE * p.noise_sd_limit_radps ** 2
        self.previous: float | None = None
        self.before: float | None = None
        self.repeats = 0             # successive samples equal to the one before (while checked)
        self.mean_square = 0.0       # of the second differences
        self.overspeed = 0           # successive implausibly fast samples
        self.failed = False

    def update(self, speed_mps: float, wheel_radps: float, overspeed: bool, on_ground: bool = True) -> bool:
        """Take one sample; True once the sensor is failed (it stays failed). Not `on_ground` (in the air,
        where a wheel at rest is no stuck sensor and its spin-up no noise) no check, and the history
        starts again at touchdown."""
        if self.failed:
            return True
        if not on_ground:
            self.restart()
            return False
        p = self.p
        checked = speed_mps > p.min_speed_mps
        self.repeats = self.repeats + 1 if checked and wheel_radps == self.previous else 0
        if self.before is not None and self.previous is not None:
            d2 = wheel_radps - 2.0 * self.previous + self.before
            self.mean_square += self.alpha * (d2 * d2 - self.mean_square)
        self.before, self.previous = self.previous, wheel_radps
        self.overspeed = self.overspeed + 1 if overspeed else 0
        self.failed = checked and (self.repeats >= p.stuck_samples or self.mean_square > self.limit_mean_square
                                   or self.overspeed >= p.implausible_samples)
        return self.failed

    def restart(self) -> None:
        """The history starts again: its checks take successive samples (a second difference across a
        gap of lost samples is the wheel's change over the gap, not noise)."""
        self.previous = self.before = None
        self.repeats = self.overspeed = 0

    @property
    def noise_sd_radps(self) -> float:
        """The running mean square as the sd of the white noise that would give it."""
        return (self.mean_square / SECOND_DIFFERENCE_VARIANCE) ** 0.5


class Supervisor:
    """Wraps a law's step(V, w) with the checks above; deterministic, no I/O."""

    def __init__(self, law, params: ControllerParams, law_mode: int, autobrake: Autobrake | None = None):
        self.law, self.law_mode = law, law_mode
        self.autobrake = autobrake
        self.handing_over = False      # the autobrake disarmed: the pedal's command not reached yet
        self.p = params.failsafe
        self.protections = params.protections
        self.radius_m = params.model.wheel.radius_m
        self.dropout_speed_mps = params.dropout_speed_mps
        self.pedal_nm = params.pedal_torque_nm
        self.failed_nm = min(params.pedal_torque_nm, params.sensor_check.failed_torque_nm)
        self.ramp_step_nm = params.pedal_ramp_nm_per_s * params.period_s
        self.monitor = SensorMonitor(params.sensor_check, params.period_s)
        self.reference_failed = False
        self.failsafe = False
        self.good = 0
        self.last_speed: float | None = None
        self.last_torque_nm = 0.0      # the last command, where a hand-over ramps from
        pr = params.protections
        # touchdown protection: armed in the air; on the ground, successive samples of WOW and of spin-up
        self.touchdown_armed = False
        self.ground_samples = self.spun_samples = 0
        self.ground_limit = round(pr.touchdown_ground_s / params.period_s)
        self.spun_limit = round(pr.touchdown_spin_up_s / params.period_s)

    def fail_reference(self) -> None:
        """The reference ground speed is lost for the rest of the landing: antiskid inoperative (the
        autobrake, which needs it, disarmed), the brake degraded as a failed sensor's."""
        if not self.reference_failed and self.autobrake is not None:
            self.autobrake.disarm()
        self.reference_failed = True

    def overspeed(self, speed_mps: float, wheel_radps: float) -> bool:
        return self.radius_m * wheel_radps > speed_mps + self.p.wheel_overspeed_mps

    def hydroplaning(self, speed_mps: float, wheel_radps: float) -> bool:
        """Hydroplane protection: the wheel's rim speed more than the delta below the reference."""
        p = self.protections
        return p.hydroplane_enabled and self.radius_m * wheel_radps < speed_mps - p.hydroplane_speed_delta_mps

    def speed_jump(self, speed_mps: float) -> bool:
        return self.last_speed is not None and abs(speed_mps - self.last_speed) > self.p.max_speed_step_mps

    def touchdown_protecting(self, wheel_radps: float, weight_on_wheels: bool) -> bool:
        """Touchdown protection at this sample: True while the brake must stay released."""
        p = self.protections
        if not p.touchdown_enabled:
            return False
        if not weight_on_wheels:      # in the air (again, after a bounce): the count starts over
            self.touchdown_armed, self.ground_samples, self.spun_samples = True, 0, 0
            return True
        if not self.touchdown_armed:
            return False
        self.ground_samples += 1
        spun = self.radius_m * wheel_radps > p.touchdown_spin_up_speed_mps
        self.spun_samples = self.spun_samples + 1 if spun else 0
        # the first sample on the ground (above 70 kt) is 0 s of WOW (of spin-up)
        if self.ground_samples - 1 >= self.ground_limit or (spun and self.spun_samples - 1 >= self.spun_limit):
            self.touchdown_armed = False
        return self.touchdown_armed

    def step(self, speed_mps: float, wheel_radps: float, timed_out: bool = False,
             weight_on_wheels: bool = True) -> ControlOutput:
        ab = self.autobrake
        if ab is None:
            out = self._decide(speed_mps, wheel_radps, timed_out, None, weight_on_wheels)
        else:
            was = ab.state
            valid = not timed_out and not self.speed_jump(speed_mps)   # a speed the filter may take
            limit = ab.step(speed_mps if valid else None)
            if ab.state == AutobrakeState.DISARMED and was != AutobrakeState.DISARMED:
                self.handing_over = True
            out = self._decide(speed_mps, wheel_radps, timed_out, limit, weight_on_wheels)
            ab.commit(out.torque_ref_nm)
            out = dataclasses.replace(out, autobrake_state=int(ab.state))
        self.last_torque_nm = out.torque_ref_nm
        return out

    def _limited(self, out: ControlOutput, limit_nm: float | None) -> ControlOutput:
        """The law's output with the autobrake's limit, or on the way to the pedal's command."""
        law_nm = out.torque_ref_nm
        torque = law_nm if limit_nm is None else min(law_nm, limit_nm)
        if self.handing_over:
            torque = min(torque, self.last_torque_nm + self.ramp_step_nm)
            self.handing_over = torque < law_nm
        return out if torque == law_nm else dataclasses.replace(out, torque_ref_nm=torque)

    def _decide(self, speed_mps: float, wheel_radps: float, timed_out: bool, limit_nm: float | None,
                weight_on_wheels: bool) -> ControlOutput:
        p = self.p
        if self.monitor.failed:
            return self._sensor_failed()
        if self.reference_failed:
            return self._sensor_failed(Status.REFERENCE_FAILED)
        if timed_out:       # no new sample: the monitor starts again on the next
            self.monitor.restart()
            self.failsafe, self.good = True, 0
            return ControlOutput(p.failsafe_torque_nm, Mode.FAILSAFE, Status.SPEED_TIMEOUT)
        overspeed = self.overspeed(speed_mps, wheel_radps)
        bad = overspeed or self.speed_jump(speed_mps)
        self.last_speed = speed_mps
        if self.monitor.update(speed_mps, wheel_radps, overspeed, weight_on_wheels):
            if self.autobrake is not None:
                self.autobrake.disarm()
            return self._sensor_failed()
        if bad:
            self.failsafe, self.good = True, 0
            return ControlOutput(p.failsafe_torque_nm, Mode.FAILSAFE, Status.SPEED_IMPLAUSIBLE)
        if self.failsafe:
            self.good += 1
            if self.good < p.recover_samples:
                return ControlOutput(p.failsafe_torque_nm, Mode.FAILSAFE, Status.OK)
            self.failsafe = False
        # touchdown protection before the dropout: with controller.reference_speed wheels the reference is
        # the wheels' own speed, 0 in the air, far below the dropout (with a measured V the order is moot)
        if self.touchdown_protecting(wheel_radps, weight_on_wheels):
            return ControlOutput(0.0, self.law_mode, Status.TOUCHDOWN_PROTECTION)
        if speed_mps < self.dropout_speed_mps:
            command_nm = self.pedal_nm if limit_nm is None else min(self.pedal_nm, limit_nm)
            return ControlOutput(ramp_toward(self.last_torque_nm, command_nm, self.ramp_step_nm),
                                 Mode.OFF, Status.LOW_SPEED_DROPOUT)
        if speed_mps > p.locked_wheel_min_speed_mps and \
                self.radius_m * wheel_radps < (1.0 - p.locked_wheel_slip) * speed_mps:
            return ControlOutput(0.0, self.law_mode, Status.LOCKED_WHEEL_RELEASE)
        if self.hydroplaning(speed_mps, wheel_radps):
            return ControlOutput(0.0, self.law_mode, Status.HYDROPLANE_RELEASE)
        out = self.law.step(speed_mps, wheel_radps)
        return out if self.autobrake is None else self._limited(out, limit_nm)

    def _sensor_failed(self, status: Status = Status.SENSOR_FAILED) -> ControlOutput:
        """Antiskid inoperative on this wheel: the pilot's command through the cap, ramped."""
        return ControlOutput(ramp_toward(self.last_torque_nm, self.failed_nm, self.ramp_step_nm),
                             Mode.FAILSAFE, status)
