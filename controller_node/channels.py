"""The antiskid channels (`controller.channels`): which braked wheels each supervised law commands.

- single: one channel for every wheel, fed the slowest wheel (select-low): the paper's assumption (v)
  that all wheels brake alike, and what the bus carries.
- individual: one channel per braked wheel, each fed its own wheel (the 737's normal brake system:
  "each main gear wheel with individual antiskid protection", 737 FCOM 14.20, as publicly mirrored).
- paired: one channel per pair of wheels, fed the slower wheel of the pair, its command shared by both
  (the 737's alternate system: "applied to main gear wheel pairs instead of individual wheels"; paired
  control in SAE AIR1739). The pairs are `controller.pairs`; by default the k-th wheel of the left gear
  with the k-th of the right, by number: 1-3 and 2-4 on four wheels, the 737's pairing (a left and a
  right wheel in each pair: a pair's command never brakes one side alone).

Where channels exist per wheel or per pair, the pairs also give locked-wheel protection between
partners (`controller.pair_locked_wheel`): a wheel turning slower than 30 % of its partner is released
above 25 kt (737NG figures). In individual mode that wheel's brake is released; in paired mode the
pair's, whose command its slower wheel sets anyway.

With `controller.reference_speed: wheels` every channel computes slip against one reference from all the
wheels (reference_speed.py's WheelsReference), and one channel at a time is released on a schedule so
that its wheel spins up and re-anchors it (docs/reference-speed.md).

Channels are deterministic: channels built alike that have had the same inputs since the start are
in the same state. So while every channel's input has been the same, one channel stands for all, and
at the first sample where they part it is copied into each (exact, not a model: a symmetric landing
costs one channel, and lands as `single` to the last bit).
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Sequence

from plant_node.gear import WheelPlace

from .ablf import ControlOutput
from .law import make_controller
from .modes import Status
from .params import ControllerParams
from .reference_speed import WheelsReference, released_output
from .sensors import WheelNoise, without_noise


def default_pairs(places: Sequence[WheelPlace]) -> tuple[tuple[int, int], ...]:
    """The k-th wheel of the left gear with the k-th of the right, by wheel number (1-3, 2-4 on four);
    () where the gears have different wheel counts (the scenario must then list its pairs)."""
    left = [p.number for p in places if p.gear == "left"]
    right = [p.number for p in places if p.gear == "right"]
    return tuple(zip(left, right)) if len(left) == len(right) else ()


def check_pairs(pairs: Sequence[Sequence[int]], count: int, key: str) -> str | None:
    """What is wrong with `pairs` for `count` wheels numbered 1..count (None: nothing)."""
    seen: set[int] = set()
    for i, pair in enumerate(pairs):
        if len(pair) != 2:
            return f"{key}[{i}]: {list(pair)} is not a pair of two wheel numbers"
        for number in pair:
            if not 1 <= number <= count:
                return f"{key}[{i}]: wheel {number} does not exist (the wheels are 1 to {count})"
            if number in seen:
                return f"{key}[{i}]: wheel {number} is in two pairs"
            seen.add(number)
    return None


def channel_groups(mode: str, places: Sequence[WheelPlace], pairs: Sequence[Sequence[int]]
                   ) -> list[tuple[int, ...]]:
    """The wheel indices (0-based, number order) each channel commands. In paired mode a wheel in no
    pair has a channel of its own."""
    count = len(places)
    if mode == "single":
        return [tuple(range(count))]
    if mode == "individual":
        return [(i,) for i in range(count)]
    groups = [tuple(n - 1 for n in pair) for pair in pairs]
    paired = {i for g in groups for i in g}
    return groups + [(i,) for i in range(count) if i not in paired]


def group_side(group: Sequence[int], places: Sequence[WheelPlace]) -> str | None:
    """The runway half a channel's wheels roll on, for ABLF's known runway (None: both halves, the
    lower friction where they differ, as the single channel's)."""
    gears = {places[i].gear for i in group}
    return gears.pop() if len(gears) == 1 else None


class Channels:
    """step(V, wheel speeds in number order, timed_out) -> one ControlOutput per wheel."""

    def __init__(self, params: ControllerParams, stop_speed_mps: float, period_s: float,
                 places: Sequence[WheelPlace]):
        self.count = len(places)
        pairs = params.pairs or default_pairs(places)
        self.groups = channel_groups(params.channels, places, pairs)
        self.group_of = [0] * self.count
        for g, group in enumerate(self.groups):
            for i in group:
                self.group_of[i] = g
        # the partner of each wheel, for the pairs' locked-wheel protection (not in single mode)
        self.partner: list[int | None] = [None] * self.count
        if params.channels != "single" and params.pair_locked_wheel.enabled:
            for a, b in pairs:
                self.partner[a - 1], self.partner[b - 1] = b - 1, a - 1
        self.locked = params.pair_locked_wheel
        self.pedal_nm = params.pedal_torque_nm
        # reference_speed wheels: the reference must see what the sensors read, so the noise goes in front
        self.noise = None
        if params.reference_speed == "wheels" and params.sensors.wheel_speed_noise_sd_radps > 0.0:
            self.noise = WheelNoise(params.sensors)
            params = without_noise(params)
        sides = [group_side(g, places) for g in self.groups]
        sided = any(seg.side != "both" for seg in params.model.runway.segments)
        noise = params.sensors.wheel_speed_noise_sd_radps > 0.0
        many = len(self.groups) > 1

        def build(g: int):
            p = params
            if noise and many:      # each channel's own sensor: its own noise stream
                p = dataclasses.replace(params, sensors=dataclasses.replace(
                    params.sensors, noise_seed=params.sensors.noise_seed + g))
            return make_controller(p, stop_speed_mps, period_s, side=sides[g] if sided else None)

        # One stands for all while the inputs agree, if the channels are built alike.
        alike = not (noise and many) and (not sided or len(set(sides)) == 1)
        self.one = build(0)
        self.channels = None if alike else [self.one] + [build(g) for g in range(1, len(self.groups))]
        self.reference = (WheelsReference(params.wheels_reference, params.model, period_s, self.groups, self.count)
                          if params.reference_speed == "wheels" else None)
        self.params, self.period_s = params, period_s

    def revert_to_wheels(self, from_mps: float) -> None:
        """The inertial reference has failed (reference_speed.InertialInput): from the next step on,
        every channel's slip is against the wheels' reference, with its scheduled releases, from the
        last fused reference down."""
        if self.reference is None:
            p = self.params
            self.reference = WheelsReference(p.wheels_reference, p.model, self.period_s, self.groups, self.count)
            self.reference.reference_mps = from_mps

    def step(self, speed_mps: float, wheel_speeds_radps: Sequence[float], timed_out: bool = False,
             pedals: Sequence[float] | None = None, weight_on_wheels: bool = True) -> list[ControlOutput]:
        """`pedals`: the pilot's brake pedal over each wheel, a fraction of full (None: full): each
        wheel's command is at most its pedal's share of controller.pedal_torque_nm, the pilot's
        command that the antiskid limits (differential braking, plant_node/lateral.py).
        `weight_on_wheels`: the main gear's air/ground state, every channel's (touchdown protection)."""
        if self.noise is not None:
            wheel_speeds_radps = self.noise.apply(wheel_speeds_radps)
        inputs = [min(wheel_speeds_radps[i] for i in g) for g in self.groups]     # select-low
        release = None
        if self.reference is not None:      # reference_speed wheels: V from the wheels themselves
            speed_mps, release = self.reference.update(wheel_speeds_radps)
        wow = weight_on_wheels
        if self.channels is None and all(w == inputs[0] for w in inputs):
            outs = [self.one.step(speed_mps, inputs[0], timed_out, wow)] * len(self.groups)
        else:
            if self.channels is None:   # the inputs part here: each channel from the one's state
                self.channels = [self.one] + [copy.deepcopy(self.one) for _ in self.groups[1:]]
            outs = [c.step(speed_mps, w, timed_out, wow) for c, w in zip(self.channels, inputs)]
        per_wheel = [outs[g] for g in self.group_of]
        lk = self.locked
        if speed_mps > lk.min_speed_mps:
            for i, j in enumerate(self.partner):
                if j is not None and wheel_speeds_radps[i] < lk.speed_ratio * wheel_speeds_radps[j]:
                    released = dataclasses.replace(per_wheel[i], torque_ref_nm=0.0,
                                                   status=Status.LOCKED_WHEEL_RELEASE)
                    for k in self.groups[self.group_of[i]]:     # the wheel's channel: itself, or its pair
                        per_wheel[k] = released
        applied = False
        if release is not None:     # the scheduled release of one channel, where its antiskid runs
            out = released_output(per_wheel[self.groups[release][0]])
            if out is not None:
                applied = True
                for k in self.groups[release]:
                    per_wheel[k] = out
        if pedals is not None:
            for i, share in enumerate(pedals):
                cap = share * self.pedal_nm
                if share < 1.0 and per_wheel[i].torque_ref_nm > cap:
                    per_wheel[i] = dataclasses.replace(per_wheel[i], torque_ref_nm=cap)
        if self.reference is not None:
            self.reference.commit(per_wheel, applied)
        return per_wheel
