"""The plant's frame cycle, defined once for every transport.

Cycle k (t_k = k * plant.frame_period_s), in the order the bus imposes:
  1. the time frame (every `time_every` cycles), the inertial reference's sample at the control
     instants (sent when it changed) and the brakes' heat: all known before the release;
  2. the release (real time over a bus: the cycle's deadline);
  3. the speed frame, then the diagnostic (and body) frames and the status;
  4. the torque to integrate with, as the port has it (the actuator's answer to t_k, or the latest);
  5. the plant integrates t_k -> t_k+1 with that torque held.
The port carries these to the peers: `abs_hil/rig/sim.py` has two (direct, and through the DBC's
encoding) that step the controller and the actuator in the same process, `plant_node/__main__.py`
the bus. The vectorised engine (abs_hil/campaign/engine.py) runs this order on arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, Sequence

from plant_node.inertial import InertialReference
from plant_node.plant import Plant, PlantOutputs
from plant_node.states import LandingState


class PlantPort(Protocol):
    """Where the cycle's frames go and its torque comes from."""

    def begin(self, out: PlantOutputs) -> None: ...

    def send_time(self, out: PlantOutputs, state: LandingState) -> None: ...

    def send_inertial(self, sample: tuple[float, float]) -> None: ...

    def send_heat(self) -> None: ...

    def release(self, k: int) -> None: ...

    def send_speeds(self, k: int, out: PlantOutputs) -> None: ...

    def send_diag(self, out: PlantOutputs) -> None: ...

    def send_status(self) -> None: ...

    def torque(self, k: int, out: PlantOutputs) -> float | Sequence[float]: ...

    def end_cycle(self, cycles_run: int) -> None: ...


@dataclass(frozen=True)
class CycleSchedule:
    """Every how many frame cycles each frame goes out (the DBC's cycle times, in frame cycles)."""
    steps_per_frame: int          # plant steps of plant.dt_s in one frame cycle
    frame_period_s: float
    control_every: int            # controller.period_s in frame cycles: the inertial reference's samples
    heat_every: int | None        # PLANT_BrakeHeat (None: not sent, no peer reads it)
    time_every: int = 10          # PLANT_SimTime, and PLANT_Diag (and PLANT_Body) in the same cycles
    status_every: int = 100       # PLANT_Status


class PlantCycle:
    """The plant and its cycle; `run` lands through a port until the aircraft stops, the time runs
    out (`max_time_s`) or `max_cycles` have run."""

    def __init__(self, plant: Plant, schedule: CycleSchedule, max_time_s: float,
                 inertial: InertialReference | None = None) -> None:
        self.plant = plant
        self.schedule = schedule
        self.max_time_s = max_time_s
        self.inertial = inertial
        self.cycles = 0

    def run(self, port: PlantPort, max_cycles: int | None = None) -> tuple[PlantOutputs, str]:
        """(the outputs at the end, why it ended: "stopped", "max time" or "cycle limit")."""
        plant, sch, irs = self.plant, self.schedule, self.inertial
        steps, period, control_every, heat_every = (sch.steps_per_frame, sch.frame_period_s, sch.control_every,
                                                    sch.heat_every)
        time_every, status_every = sch.time_every, sch.status_every
        heat_phase = heat_every // 2 if heat_every is not None else -1
        irs_sent: tuple[float, float] | None = None
        last_v = plant.outputs().aircraft_speed_mps     # the acceleration the inertial reference measures
        k = 0
        while True:
            out = plant.outputs()
            port.begin(out)
            if out.stopped or out.time_s >= self.max_time_s or k == max_cycles:
                self.cycles = k
                return out, ("stopped" if out.stopped else "cycle limit" if k == max_cycles else "max time")
            # Before the release: the cycle's time is known once the last cycle has integrated, and
            # the controller has the inertial sample with the speeds.
            if k % time_every == 0:
                port.send_time(out, LandingState.BRAKING)
            if irs is not None:
                accel = (out.aircraft_speed_mps - last_v) / period     # over the last frame
                last_v = out.aircraft_speed_mps
                if k % control_every == 0:
                    sample = irs.sample(out.time_s, out.aircraft_speed_mps, accel)
                    if sample != irs_sent:
                        port.send_inertial(sample)
                        irs_sent = sample
            if heat_every is not None and k % heat_every == heat_phase:     # apart from the time frames
                port.send_heat()
            port.release(k)
            port.send_speeds(k, out)
            if k % time_every == 0:
                port.send_diag(out)
            if k % status_every == 0:
                port.send_status()
            plant.advance(port.torque(k, out), steps)
            k += 1
            port.end_cycle(k)
