"""What the controller measures and when its command acts: wheel-speed sensor noise and a latency
of whole control periods (`controller.sensors`), in front of and behind the supervised law.

The noise is counter-based: sample k of stream `seed` is a fixed function of (seed, k), SplitMix64
hashes and plain arithmetic, so the scalar landing, the controller node on the bus and the
vectorised engine (on arrays) draw the very same numbers. It is approximately Gaussian: the sum of
four uniforms, scaled to unit variance (Irwin-Hall; bounded at +-2 sqrt(3) = +-3.46 sd), which
needs no transcendental function whose last bit could differ between libm and numpy.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from typing import TYPE_CHECKING, Sequence

if TYPE_CHECKING:       # numpy for the engine's arrays only: not in the controller node's start-up
    import numpy as np

from .ablf import ControlOutput
from .modes import Status
from .params import ControllerParams, SensorParams

_MASK = (1 << 64) - 1
_GOLDEN, _MIX1, _MIX2 = 0x9E3779B97F4A7C15, 0xBF58476D1CE4E5B9, 0x94D049BB133111EB
_TO_UNIT = 2.0 ** -53
_SCALE = math.sqrt(3.0)     # (sum of 4 U(0,1) - 2) has variance 1/3


def _splitmix(x: int) -> int:
    z = (x + _GOLDEN) & _MASK
    z = ((z ^ (z >> 30)) * _MIX1) & _MASK
    z = ((z ^ (z >> 27)) * _MIX2) & _MASK
    return z ^ (z >> 31)


def unit_noise(seed: int, k: int) -> float:
    """Sample k of stream `seed`: mean 0, variance 1 (see the module's docstring)."""
    base = ((seed & 0xFFFFFFFF) << 32) | ((4 * k) & 0xFFFFFFFF)
    total = 0.0
    for j in range(4):
        total += (_splitmix(base | j) >> 11) * _TO_UNIT
    return (total - 2.0) * _SCALE


def unit_noise_array(seed: np.ndarray, k: int) -> np.ndarray:
    """`unit_noise` of every stream in `seed` at sample k, bit for bit (tests/test_sensors.py)."""
    import numpy as np
    base = ((seed.astype(np.uint64) & np.uint64(0xFFFFFFFF)) << np.uint64(32)) | np.uint64((4 * k) & 0xFFFFFFFF)
    total = np.zeros(seed.shape)
    for j in range(4):
        z = (base | np.uint64(j)) + np.uint64(_GOLDEN)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(_MIX1)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(_MIX2)
        z = z ^ (z >> np.uint64(31))
        total += (z >> np.uint64(11)).astype(float) * _TO_UNIT
    return (total - 2.0) * _SCALE


class WheelNoise:
    """Every wheel's speed sensor noise, in front of the wheels' reference speed and the channels
    (`controller.reference_speed: wheels`, which must see what the sensors read): wheel i's stream is
    noise_seed + i, as each channel's own sensor in individual mode."""

    def __init__(self, p: SensorParams):
        self.p = p
        self.k = 0

    def apply(self, wheel_speeds_radps: Sequence[float]) -> list[float]:
        sd, seed, k = self.p.wheel_speed_noise_sd_radps, self.p.noise_seed, self.k
        self.k += 1
        return [w + sd * unit_noise(seed + i, k) for i, w in enumerate(wheel_speeds_radps)]


def without_noise(params: ControllerParams) -> ControllerParams:
    """The controller's parameters with the sensors' noise taken out (WheelNoise adds it in front)."""
    return dataclasses.replace(params, sensors=dataclasses.replace(params.sensors, wheel_speed_noise_sd_radps=0.0))


class Sensed:
    """The supervised law (step(V, w, timed_out) -> ControlOutput) as the rig's sensors and
    latency present it: w plus noise at every sample; the output of sample k acts at sample
    k + latency_periods (before the first one has come through: no torque)."""

    def __init__(self, inner, p: SensorParams, idle_mode: int):
        self.inner, self.p = inner, p
        self.k = 0
        self.queue: deque[ControlOutput] = deque(ControlOutput(0.0, idle_mode, Status.OK)
                                                 for _ in range(p.latency_periods))

    def fail_reference(self) -> None:
        self.inner.fail_reference()

    def step(self, speed_mps: float, wheel_radps: float, timed_out: bool = False,
             weight_on_wheels: bool = True) -> ControlOutput:
        sd = self.p.wheel_speed_noise_sd_radps
        if sd > 0.0:
            wheel_radps = wheel_radps + sd * unit_noise(self.p.noise_seed, self.k)
        self.k += 1
        out = self.inner.step(speed_mps, wheel_radps, timed_out, weight_on_wheels)
        if not self.p.latency_periods:
            return out
        self.queue.append(out)
        return self.queue.popleft()
