"""The controller's reference ground speed, `controller.reference_speed`: what every law computes
slip against, and the supervision's speed.

- `measured`: the aircraft's true ground speed from the plant, in every speed frame (the paper's
  assumption; scenarios/paper.yaml keeps it).
- `inertial`: the inertial reference's ground speed and longitudinal acceleration (plant_node/
  inertial.py: each with its bias, noise, rate and latency), fused by a complementary filter: the
  acceleration integrated, pulled towards the ground speed at `controller.inertial_fusion_gain_per_s`,

      dV_ref/dt = a_meas + K (V_meas - V_ref)

  so that the speed's noise is filtered above K and the acceleration's bias gives a steady error of
  bias / K only; the ground speed's latency L puts the reference about -a L (at -3 m/s^2 and 50 ms,
  0.15 m/s) above the aircraft (A320: the reference from the inertial reference's acceleration;
  docs/aircraft.md). With no new inertial sample for `controller.inertial_timeout_s` it is declared
  failed (`InertialInput`) and the controller reverts (docs/reference-speed.md).
- `wheels`: no aircraft speed from outside. The fastest wheel's R_g*w, up at once, down at most at a
  cap that follows the deceleration the brakes command (eq. (4) with the tyres' forces from eq. (5)
  and the commanded torques) or a fixed one (the A320's 1.7 m/s^2); a scheduled release of one
  channel at a time lets its wheel spin up to free rolling and re-anchors the reference on it
  (`controller.wheels_reference`, docs/reference-speed.md: the design, its sources, what is refused).
"""

from __future__ import annotations

import dataclasses
from collections import deque
from typing import Callable, Sequence

from plant_node import dynamics
from plant_node.friction import make_friction
from plant_node.params import WheelParams

from .ablf import ControlOutput
from .modes import Status
from .params import ControllerModel, WheelsReferenceParams


def complementary_step_mps(reference_mps: float, speed_mps: float, accel_mps2: float, gain_per_s: float,
                           period_s: float) -> float:
    """One control period of dV_ref/dt = a + K (V_meas - V_ref), explicit."""
    return reference_mps + period_s * (accel_mps2 + gain_per_s * (speed_mps - reference_mps))


class InertialFusion:
    """update(ground speed, acceleration) -> the reference, starting at the first ground speed."""

    def __init__(self, gain_per_s: float, period_s: float):
        self.gain_per_s, self.period_s = gain_per_s, period_s
        self.reference_mps: float | None = None

    def update(self, speed_mps: float, accel_mps2: float) -> float:
        if self.reference_mps is None:
            self.reference_mps = speed_mps
        else:
            self.reference_mps = complementary_step_mps(self.reference_mps, speed_mps, accel_mps2, self.gain_per_s,
                                                        self.period_s)
        return self.reference_mps


class InertialInput:
    """`controller.reference_speed: inertial` with the inertial reference watched. Each control sample
    gives the newest inertial sample and whether it is new since the last control sample (a
    PLANT_Inertial frame has come). While samples come, the reference is their fusion (InertialFusion).
    After more than `controller.inertial_timeout_s` of control samples without a new one, the inertial
    reference is declared failed, for good (a source declared failed is not taken back mid-stop), and
    update() gives None. The caller reverts: channels per wheel to the wheels' reference
    (Channels.revert_to_wheels) from the last fused value (A320: without the inertial reference, the
    highest wheel speed with its fall capped); the single channel, which cannot re-anchor such a
    reference, to antiskid inoperative (Supervisor.fail_reference)."""

    def __init__(self, gain_per_s: float, period_s: float, timeout_s: float):
        self.fusion = InertialFusion(gain_per_s, period_s)
        self.limit = round(timeout_s / period_s)      # control samples without a new inertial sample
        self.missed = 0
        self.failed = False
        self.failed_sample: int | None = None     # the control sample at which it was declared failed
        self.sample = 0

    @property
    def reference_mps(self) -> float | None:
        return self.fusion.reference_mps

    @property
    def failed_at_s(self) -> float | None:
        """When it was declared failed, from the first control sample (None: it was not)."""
        return None if self.failed_sample is None else self.failed_sample * self.fusion.period_s

    def update(self, sample: tuple[float, float] | None, fresh: bool) -> float | None:
        """The fused reference, or None once the inertial reference has failed. `sample` None: none has
        ever come (counted as missed, the reference not yet there: the caller's fail-safe)."""
        self.sample += 1
        if not self.failed:
            self.missed = 0 if fresh and sample is not None else self.missed + 1
            if self.missed > self.limit:
                self.failed, self.failed_sample = True, self.sample - 1
        if self.failed or sample is None:
            return None
        return self.fusion.update(*sample)


# --- controller.reference_speed wheels -------------------------------------------------------------------

def wheel_reference_step_mps(reference_mps: float, fastest_mps: float, cap_mps2: float, period_s: float) -> float:
    """One control period of the wheels' reference: up with the fastest wheel's R_g*w at once, down at
    most cap * period (a skidding wheel slows faster than the aircraft can: it does not take the
    reference down with it)."""
    fallen_mps = reference_mps - cap_mps2 * period_s
    return fastest_mps if fastest_mps > fallen_mps else fallen_mps


def tyre_force_n(wheel: WheelParams, brake_torque_nm: float, wheel_speed_radps: float,
                 wheel_accel_radps2: float) -> float:
    """Eq. (5) solved for one wheel's tyre force N_1 mu = (T_b + I dw/dt + B w) / R_g: the brake's torque,
    less what decelerates the wheel itself (plus what spins it up, where released)."""
    return (brake_torque_nm + wheel.inertia_kgm2 * wheel_accel_radps2
            + wheel.viscous_drag_nms_per_rad * wheel_speed_radps) / wheel.radius_m


def tyre_force_limit_n(model: ControllerModel, speed_mps: float, mu_max: float) -> float:
    """The most one main wheel's tyre can give: mu_max N_1, N_1 from eq. (1) at that friction. A locked
    wheel's brake holds more torque than its tyre transmits: its T_b / R_g is no tyre force."""
    forces = dynamics.aero_forces(model.aero, speed_mps)
    return mu_max * dynamics.main_gear_load_n(model.aircraft, forces, mu_max) / model.aircraft.main_wheel_count


def brakes_decel_mps2(model: ControllerModel, speed_mps: float, tyre_forces_n: Sequence[float]) -> float:
    """The deceleration the brakes command: eq. (4), -dV/dt = (mu n N_1 + F_x + F_s - T_0) / m, with
    mu n N_1 the sum of every braked wheel's tyre force and the aero forces of the controller's model
    copy at V."""
    forces = dynamics.aero_forces(model.aero, speed_mps)
    return (sum(tyre_forces_n) + forces.drag_n + forces.chute_n - forces.thrust_n) / model.aircraft.mass_kg


def released_output(out: ControlOutput) -> ControlOutput | None:
    """A channel's output with its scheduled release (torque 0, STATUS REFERENCE_RELEASE), where its
    antiskid is running (STATUS OK); None where the supervision already decides (dropout, fail-safe, a
    protection): the release only takes the place of the law."""
    if out.status != Status.OK:
        return None
    return dataclasses.replace(out, torque_ref_nm=0.0, status=Status.REFERENCE_RELEASE)


class ReleaseSchedule:
    """The scheduled releases, one channel at a time, in turn. A release starts `gap` samples after the
    previous one ended (the first `gap` samples after the start); it ends when its wheel has spun up
    (after at least `min` samples, the wheel's rim acceleration at or below `spun_up_accel_mps2`: it has
    stopped gaining on the aircraft), which re-anchors the reference, or after `max` samples without."""

    def __init__(self, gap_samples: int, min_samples: int, max_samples: int, spun_up_accel_mps2: float,
                 channel_count: int):
        self.gap, self.min, self.max = gap_samples, min_samples, max_samples
        self.spun_up_accel_mps2 = spun_up_accel_mps2
        self.count = channel_count
        self.next_start = gap_samples
        self.turn = 0                   # releases so far: the next one is channel turn % count
        self.channel: int | None = None     # the channel released now
        self.started = 0

    def step(self, sample: int, rim_accel_mps2: Callable[[int], float | None]) -> tuple[int | None, bool]:
        """(the channel released at `sample` (None: none), whether its wheel spun up at this sample: the
        release is over and the reference anchors on it). `rim_accel_mps2(channel)`: the channel's
        fastest wheel's rim acceleration (None: not known yet)."""
        if self.gap <= 0:
            return None, False
        if self.channel is None:
            if sample < self.next_start:
                return None, False
            self.channel, self.started = self.turn % self.count, sample
            self.turn += 1
        channel, age = self.channel, sample - self.started
        accel = rim_accel_mps2(channel)
        spun = age >= self.min and accel is not None and accel <= self.spun_up_accel_mps2
        if spun or age >= self.max:
            self.end(sample)
            return None, spun
        return channel, False

    def end(self, sample: int) -> None:
        """The release over at `sample` (spun up, timed out, or not applied: the antiskid is not running)."""
        self.channel = None
        self.next_start = sample + self.gap


class WheelsReference:
    """`controller.reference_speed: wheels`, over every braked wheel of every channel (`groups`: each
    channel's wheel indices). Each control sample: `update(wheel speeds)` gives the reference and the
    channel to release now; the caller applies the release (`released_output`) and hands every wheel's
    output back with `commit`, for the next sample's cap."""

    def __init__(self, p: WheelsReferenceParams, model: ControllerModel, period_s: float,
                 groups: Sequence[Sequence[int]], wheel_count: int, scheduled: bool = True):
        self.p, self.model, self.period_s = p, model, period_s
        self.groups = [tuple(g) for g in groups]
        self.window = max(1, round(p.accel_window_s / period_s))
        self.schedule = ReleaseSchedule(round(p.release_gap_s / period_s) if scheduled and p.release_gap_s > 0 else 0,
                                        max(self.window, round(p.release_min_s / period_s)),
                                        round(p.release_max_s / period_s), p.spun_up_accel_mps2, len(self.groups))
        self.sample = 0
        self.reference_mps: float | None = None
        self.history: deque[list[float]] = deque(maxlen=self.window + 1)     # every wheel's rim speed
        self.torques_nm = [0.0] * wheel_count
        self.failed: set[int] = set()       # wheels whose sensor is declared failed: not in the reference
        self.releasing: int | None = None   # the channel released at this sample
        self.cap_mps2 = 0.0
        # the highest peak friction of the model copy's surfaces: what bounds each tyre's force in the cap
        self.mu_max = max(make_friction(t).mu_star for t in [model.tire] + [seg.tire for seg in model.runway.segments])
        self.anchors: list[tuple[int, float]] = []     # (sample, anchor - reference) of each re-anchoring

    def rim_accel_mps2(self, wheel: int) -> float | None:
        """The wheel's R_g dw/dt over the last accel_window_s (None: not that long yet)."""
        if len(self.history) <= self.window:
            return None
        return (self.history[-1][wheel] - self.history[0][wheel]) / (self.window * self.period_s)

    def cap_now_mps2(self, speed_mps: float, wheel_speeds_radps: Sequence[float]) -> float:
        p = self.p
        if p.cap == "fixed":
            return p.fixed_cap_mps2
        wheel = self.model.wheel
        limit_n = tyre_force_limit_n(self.model, speed_mps, self.mu_max)
        forces = [min(limit_n, max(0.0, tyre_force_n(wheel, t, w, (self.rim_accel_mps2(i) or 0.0) / wheel.radius_m)))
                  for i, (t, w) in enumerate(zip(self.torques_nm, wheel_speeds_radps))]
        return max(0.0, brakes_decel_mps2(self.model, speed_mps, forces)) + p.cap_margin_mps2

    def _fastest(self, wheels: Sequence[int]) -> int | None:
        usable = [i for i in wheels if i not in self.failed]
        return max(usable, key=lambda i: self.history[-1][i]) if usable else None

    def update(self, wheel_speeds_radps: Sequence[float]) -> tuple[float, int | None]:
        """This sample's reference ground speed and the channel whose scheduled release is now (None)."""
        radius_m = self.model.wheel.radius_m
        self.history.append([radius_m * w for w in wheel_speeds_radps])
        fastest = self._fastest(range(len(wheel_speeds_radps)))
        fastest_mps = self.history[-1][fastest] if fastest is not None else 0.0
        if self.reference_mps is None:
            ref = fastest_mps
        else:
            self.cap_mps2 = self.cap_now_mps2(self.reference_mps, wheel_speeds_radps)
            ref = wheel_reference_step_mps(self.reference_mps, fastest_mps, self.cap_mps2, self.period_s)

        def channel_accel(channel: int) -> float | None:
            i = self._fastest(self.groups[channel])
            return None if i is None else self.rim_accel_mps2(i)

        was = self.schedule.channel
        self.releasing, spun = self.schedule.step(self.sample, channel_accel)
        if spun and was is not None:
            i = self._fastest(self.groups[was])
            if i is not None:       # free rolling: the reference re-anchored on it, up or down
                self.anchors.append((self.sample, self.history[-1][i] - ref))
                ref = self.history[-1][i]
        self.sample += 1
        self.reference_mps = ref
        return ref, self.releasing

    def commit(self, outputs: Sequence[ControlOutput], released: bool) -> None:
        """Every wheel's output of this sample; `released`: the scheduled release was applied (where it
        was not, the antiskid is not running on that channel: the release is called off)."""
        self.torques_nm = [o.torque_ref_nm for o in outputs]
        if self.releasing is not None and not released:
            self.schedule.end(self.sample - 1)
        self.failed |= {i for i, o in enumerate(outputs) if o.status == Status.SENSOR_FAILED}
