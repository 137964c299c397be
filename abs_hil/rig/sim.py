"""The in-process landing: plant, controller and actuator with the rig's discrete timing.

The plant's frame cycle is plant_node/cycle.py's, the one the plant node runs on the bus; here its port
(`_InProcess`) hands the frames the controller and the actuator read to them in the same process:
  1. the plant reports V and w at t_k (the speed frame);
  2. the controller, every controller.period_s, turns them into a torque reference (held between);
  3. the actuator reports its measured torque at t_k and then advances to t_k+1 with that reference;
  4. the plant integrates t_k -> t_k+1 at dt_s with the measured torque held.
Directly, or through the DBC's encoding (`_Wire`): the bus's one difference, so that lock step over a
bus equals this landing exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from abs_hil.analysis.runfolder import write_json
from abs_hil.analysis.summary import summarize
from abs_hil.analysis.trace import BODY_COLUMNS, TRACE_COLUMNS, channel_columns, wheel_columns, write_trace_csv
from abs_hil.bus.wheel_frames import decoded_speeds, refs_signals, speeds_signals
from abs_hil.config.scenario import Scenario
from abs_hil.exit_status import ExitStatus
from abs_hil.node.link import MAX_TIME_REACHED
from actuator_node.brakes import Brakes
from actuator_node.model import ActuatorFeedback, make_actuator
from controller_node.ablf import ControlOutput
from controller_node.autobrake import autobrake_mode_code
from controller_node.channels import Channels
from controller_node.law import make_controller
from controller_node.reference_speed import InertialInput, WheelsReference, released_output
from controller_node.sensors import WheelNoise, without_noise
from plant_node.cycle import CycleSchedule, PlantCycle
from plant_node.inertial import InertialReference
from plant_node.plant import Plant, make_plant
from plant_node.states import AirGround


@dataclass
class Landing:
    trace: dict          # column -> np.ndarray, one row per frame cycle plus the stop instant
    stopped: bool
    reason: str
    inertial_failed_s: float | None = None     # when the inertial reference was declared failed


def run_landing(scn: Scenario, codec=None, sensed: Callable[[float, float, float], tuple[float, float]] | None = None,
                feedback: str | None = None, sensed_wheels: Sequence[int] | None = None,
                inertial_lost_s: float | None = None) -> Landing:
    """The landing in one process. With `codec` (abs_hil.bus.codec.Codec), every value that crosses the
    bus on the rig goes through its DBC encoding and back (speeds, torque reference, measured
    torque): the rig's one difference from the exact in-process landing, so that lock-step over a
    bus must then equal this landing exactly (tests/test_nodes_virtual.py). With `sensed`, the
    controller gets sensed(t, V, w) instead of (V, w): a sensor fault (abs_hil/rig/fault_matrix.py);
    with channels per wheel, on the sensors of the wheels numbered in `sensed_wheels` (None: every wheel).

    `feedback` (default `clock.plant_feedback`, where auto is answer: `sim` has no time scale) is the
    torque the plant integrates t_k -> t_k+1 with: answer, the actuator's answer to t_k, as lock step
    does; latest, the answer to t_k-1 (none before the first), as a plant node at time scale 1.0
    does: the same loop, so that such a landing can be held to this one.

    `inertial_lost_s`: with controller.reference_speed inertial, no inertial sample reaches the controller
    from this time on (the fault matrix's failed inertial reference: PLANT_Inertial lost at the controller).
    Once it is declared failed (controller_node/reference_speed.py's InertialInput), channels per wheel
    revert to the wheels' reference, and the single channel's antiskid goes inoperative."""
    if inertial_lost_s is not None and inertial_lost_s <= 0.0:
        raise ValueError("inertial_lost_s: the inertial reference must have given a sample first: > 0")
    if scn.controller.reference_speed == "wheels" and codec is not None and scn.controller.channels == "single":
        raise ValueError("the controller node has no wheels' reference: controller.reference_speed measured or "
                         "inertial")
    wire = _Wire(codec, int(autobrake_mode_code(scn.controller))) if codec is not None else None
    plant = make_plant(scn)
    cycle_s = scn.plant.frame_period_s
    schedule = CycleSchedule(scn.plant.steps_per_frame, cycle_s, round(scn.controller.period_s / cycle_s),
                             heat_every=None)       # no peer of the plant in process reads its heat frame
    irs = InertialReference(scn.inertial) if scn.controller.reference_speed == "inertial" else None
    port = _InProcess(scn, plant, wire, (feedback or scn.clock.plant_feedback) == "latest", sensed, sensed_wheels,
                      inertial_lost_s)
    out, _ = PlantCycle(plant, schedule, scn.plant.max_time_s, irs).run(port)
    reason = "stopped" if out.stopped else f"{MAX_TIME_REACHED} = {scn.plant.max_time_s} s"
    port.close(out)
    return Landing(port.trace(), out.stopped, reason, port.inertial.failed_at_s if port.inertial is not None else None)


class _InProcess:
    """The plant's cycle in one process (a PlantPort): the controller steps on the speeds as their frame
    would reach it, every controller.period_s (held between), and the actuator answers its reference
    at t_k; directly, or (`wire`) through the DBC's encoding. Every cycle adds a row to the trace.

    With controller.channels single the controller and the actuator give one torque, which acts on every
    braked wheel, from the slowest wheel that the plant reports (plant_node/plant.py, docs/aircraft.md);
    individual or paired, every wheel's speed goes to its channel (controller_node/channels.py) and every
    wheel has its own brake (actuator_node/brakes.py). The trace adds the body's lateral state and every
    wheel's figures, its channel's command among them."""

    def __init__(self, scn: Scenario, plant: Plant, wire: "_Wire | None", delayed: bool,
                 sensed: Callable[[float, float, float], tuple[float, float]] | None,
                 sensed_wheels: Sequence[int] | None, inertial_lost_s: float | None) -> None:
        self.plant, self.wire, self.delayed = plant, wire, delayed
        self.sensed, self.sensed_wheels, self.inertial_lost_s = sensed, sensed_wheels, inertial_lost_s
        cycle_s = scn.plant.frame_period_s
        self.count = count = len(plant.places)
        self.per_wheel = scn.controller.channels != "single"
        self.control_every = round(scn.controller.period_s / cycle_s)
        self.noise: WheelNoise | None = None
        if self.per_wheel:
            self.channels = Channels(scn.controller, scn.plant.stop_speed_mps, scn.controller.period_s, plant.places)
            self.brakes = Brakes(scn.actuator, cycle_s, count)
        else:
            single = scn.controller
            # reference_speed wheels: the sensors' noise in front of the reference and the channel
            if single.reference_speed == "wheels" and single.sensors.wheel_speed_noise_sd_radps > 0.0:
                self.noise, single = WheelNoise(single.sensors), without_noise(single)
            self.controller = make_controller(single, scn.plant.stop_speed_mps, scn.controller.period_s)
            self.actuator = make_actuator(scn.actuator, cycle_s)
        # reference_speed wheels with the single channel: the reference from every wheel, no scheduled release
        # (it would release every brake at once; the laws single takes release by their own cycles)
        self.wheels_ref = (WheelsReference(scn.controller.wheels_reference, scn.controller.model,
                                           scn.controller.period_s, [tuple(range(count))], count, scheduled=False)
                           if scn.controller.reference_speed == "wheels" and not self.per_wheel else None)
        self.inertial = (InertialInput(scn.controller.inertial_fusion_gain_per_s, scn.controller.period_s,
                                       scn.controller.inertial_timeout_s)
                         if scn.controller.reference_speed == "inertial" else None)
        self.irs_held: tuple[float, float] | None = None      # the newest the controller has received
        self.irs_fresh = False
        self.time_s = 0.0
        self.v_ref = 0.0        # the reference speed of the last control sample (REF_SPEED per wheel)
        self.command: ControlOutput | None = None
        self.commands: list[ControlOutput] = []
        self.fb: ActuatorFeedback | None = None
        self.slip_ref = 0.0
        self.answer: float | list[float] = 0.0
        self.held_nm: float | list[float] = 0.0     # latest: the torque of the previous cycle's answer
        self.reported = 0        # per wheel: the slowest wheel, whose channel the one-wheel columns show
        self.rows: list[tuple] = []
        self.extras: list[list[float]] = []   # the aircraft on its gear: BODY_COLUMNS, then each wheel's and channel's

    # -- the frames no peer in process reads --
    def begin(self, out) -> None:
        self.time_s = out.time_s

    def send_time(self, out, state) -> None:
        pass

    def send_heat(self) -> None:
        pass

    def release(self, k: int) -> None:
        pass

    def send_diag(self, out) -> None:
        pass

    def send_status(self) -> None:
        pass

    def end_cycle(self, cycles_run: int) -> None:
        pass

    # -- the controller's inputs --
    def send_inertial(self, sample: tuple[float, float]) -> None:
        if self.inertial_lost_s is not None and self.time_s >= self.inertial_lost_s - 1e-9:
            return
        self.irs_held = sample if self.wire is None else self.wire.inertial(sample)
        self.irs_fresh = True

    def send_speeds(self, k: int, out) -> None:
        if k % self.control_every != 0:
            return
        plant, wire, sensed = self.plant, self.wire, self.sensed
        v_ref = out.aircraft_speed_mps
        inertial = self.inertial
        if inertial is not None:
            fused = inertial.update(self.irs_held, self.irs_fresh)
            self.irs_fresh = False
            if fused is None:       # failed: the wheels' reference from the last fused value on, or
                from_mps = inertial.reference_mps       # the single channel's antiskid inoperative
                assert from_mps is not None     # inertial_lost_s > 0: the first sample came
                if self.per_wheel:
                    self.channels.revert_to_wheels(from_mps)
                else:
                    self.controller.fail_reference()
                v_ref = from_mps        # as the controller node has it: the last fused value
            else:
                v_ref = fused
        if self.per_wheel:
            speeds, pedals, wow = plant.wheel_speeds(), plant.brake_pedals(), out.weight_on_wheels
            if wire is not None:
                v_bus, speeds, pedals, wow = wire.wheel_speeds(out, speeds, pedals, plant.places)
                v_ref = v_ref if inertial is not None else v_bus
            if sensed is not None:      # the fault on these wheels' sensors
                speeds = [sensed(out.time_s, out.aircraft_speed_mps, w)[1]
                          if self.sensed_wheels is None or i + 1 in self.sensed_wheels else w
                          for i, w in enumerate(speeds)]
            self.commands = self.channels.step(v_ref, speeds, pedals=pedals, weight_on_wheels=wow)
            self.reported = min(range(self.count), key=speeds.__getitem__)
            command = self.commands[self.reported]
        else:
            v, w, wow = (v_ref, out.wheel_speed_radps, out.weight_on_wheels) if wire is None else wire.speeds(out)
            if wire is not None and inertial is not None:
                v = v_ref
            if sensed is not None:
                v, w = sensed(out.time_s, v, w)
            release = None
            wheels_ref = self.wheels_ref
            if wheels_ref is not None:
                # every wheel; under a sensor fault, the one sensor the single channel has
                speeds = plant.wheel_speeds() if sensed is None else [w] * self.count
                if self.noise is not None:
                    speeds = self.noise.apply(speeds)
                    w = min(speeds)     # select-low, as the plant's one wheel speed
                v, release = wheels_ref.update(speeds)
            command = self.controller.step(v, w, weight_on_wheels=wow)
            if wheels_ref is not None:
                held = released_output(command) if release is not None else None
                command = held or command
                wheels_ref.commit([command] * self.count, held is not None)
        if command.slip_ref > 0.0:      # ABLF's own sample; held, as the controller node does
            self.slip_ref = command.slip_ref
        self.command, self.v_ref = command, v_ref

    # -- the actuator's answer, and the trace --
    def torque(self, k: int, out) -> float | list[float]:
        command, wire = self.command, self.wire
        assert command is not None       # cycle 0 is a control sample
        if self.per_wheel:
            commands = self.commands
            refs = ([c.torque_ref_nm for c in commands] if wire is None
                    else wire.torque_refs(commands, self.v_ref))
            fbs = self.brakes.step(refs)
            fb = fbs[self.reported]
            answer: float | list[float] = ([f.torque_nm for f in fbs] if wire is None else
                                           [wire.torque_meas(f, i + 1) for i, f in enumerate(fbs)])
        else:
            fb = self.actuator.step(command.torque_ref_nm if wire is None else wire.torque_ref(command))
            answer = fb.torque_nm if wire is None else wire.torque_meas(fb)
        self.fb = fb
        self._row(out, command.torque_ref_nm, fb.torque_nm, fb.pressure_pa, fb.motor_current_a, int(command.mode), 1,
                  command.autobrake_state)
        if self.delayed:
            answer, self.held_nm = self.held_nm, answer
            if self.per_wheel and not isinstance(answer, list):      # none before the first answer
                answer = [answer] * self.count
        return answer

    def close(self, out) -> None:
        """The stop instant closes the trace with the torque that was acting."""
        command, fb = self.command, self.fb
        self._row(out, command.torque_ref_nm if command else 0.0, fb.torque_nm if fb else 0.0,
                  fb.pressure_pa if fb else 0.0, fb.motor_current_a if fb else 0.0, int(command.mode) if command else 0,
                  1, command.autobrake_state if command else 0)

    def trace(self) -> dict:
        data = np.array(self.rows, dtype=float)
        trace = {name: data[:, i] for i, name in enumerate(TRACE_COLUMNS)}
        gear = np.array(self.extras, dtype=float)
        names = BODY_COLUMNS + wheel_columns(self.count) + channel_columns(self.count)
        trace.update({name: gear[:, i] for i, name in enumerate(names)})
        return trace

    def _row(self, out, torque_ref_nm, torque_nm, pressure_pa, current_a, mode, valid, autobrake_state) -> None:
        self.rows.append((out.time_s, out.aircraft_speed_mps, out.wheel_ground_speed_mps, out.slip, out.mu,
                          torque_ref_nm, torque_nm, pressure_pa, current_a, out.distance_m, mode, valid, self.slip_ref,
                          autobrake_state))
        self.extras.append(self.plant.gear_row() + _channel_row(self.commands or [self.command] * self.count))


def _channel_row(commands: list) -> list[float]:
    """CHANNEL_FIELDS of each wheel, in number order."""
    row: list[float] = []
    for c in commands:
        row += (c.torque_ref_nm, float(c.status)) if c is not None else (0.0, 0.0)
    return row


def land_into(scn: Scenario, run_dir: Path) -> tuple[dict, int]:
    """Land in-process into `run_dir` (trace.csv, summary.json): (summary, exit code), as `run_rig`."""
    landing = run_landing(scn)
    write_trace_csv(run_dir / "trace.csv", landing.trace)
    summary = summarize(landing.trace, scn, stopped=landing.stopped, source="sim", reason=landing.reason)
    write_json(run_dir / "summary.json", summary)
    return summary, ExitStatus.OK if landing.stopped else ExitStatus.RESULT_FAILED


class _Wire:
    """Values as a receiver decodes them from their frames (DBC scaling and ranges)."""

    def __init__(self, codec, autobrake_mode: int) -> None:
        self.codec = codec
        self.autobrake_mode = autobrake_mode

    def _through(self, message: str, signals: dict) -> dict:
        return self.codec.decode(self.codec.encoder(message).encode(signals)).signals

    def speeds(self, out) -> tuple[float, float, bool]:
        s = self._through("PLANT_Speeds", {"AIRCRAFT_SPEED": out.aircraft_speed_mps,
                                           "WHEEL_SPEED": out.wheel_speed_radps,
                                           "AIR_GROUND": AirGround.of(out.weight_on_wheels)})
        return s["AIRCRAFT_SPEED"], s["WHEEL_SPEED"], s["AIR_GROUND"] == AirGround.GROUND

    def torque_ref(self, command) -> float:
        return self._through("CONTROLLER_TorqueRef", {"TORQUE_REF": command.torque_ref_nm, "MODE": int(command.mode),
                                                      "STATUS": int(command.status),
                                                      "AUTOBRAKE_STATE": command.autobrake_state,
                                                      "AUTOBRAKE_MODE": self.autobrake_mode})["TORQUE_REF"]

    def torque_meas(self, fb, brake: int | None = None) -> float:
        """Through ACTUATOR_Feedback, or (per-wheel channels) brake `brake`'s ACTUATOR_Feedback_N."""
        name = "ACTUATOR_Feedback" if brake is None else f"ACTUATOR_Feedback_{brake}"
        return self._through(name, {"PRESSURE": fb.pressure_pa, "TORQUE_MEAS": fb.torque_nm,
                                    "MOTOR_CURRENT": fb.motor_current_a, "STATUS": int(fb.status)})["TORQUE_MEAS"]

    def inertial(self, sample: tuple[float, float]) -> tuple[float, float]:
        s = self._through("PLANT_Inertial", {"GROUND_SPEED": sample[0], "ACCEL": sample[1]})
        return s["GROUND_SPEED"], s["ACCEL"]

    # -- per-wheel channels: the CAN FD frames (abs_hil/bus/wheel_frames.py) --
    def wheel_speeds(self, out, speeds, pedals, places) -> tuple[float, list[float], list[float], bool]:
        s = self._through("PLANT_WheelSpeeds", speeds_signals(out.aircraft_speed_mps, speeds, out.weight_on_wheels,
                                                              pedals, places))
        wheels, pedals_seen = decoded_speeds(s, places)
        return s["AIRCRAFT_SPEED"], wheels, pedals_seen, s["AIR_GROUND"] == AirGround.GROUND

    def torque_refs(self, commands, ref_speed_mps: float) -> list[float]:
        s = self._through("CONTROLLER_TorqueRefs", refs_signals(commands, self.autobrake_mode, ref_speed_mps))
        return [s[f"TORQUE_REF_{k}"] for k in range(1, len(commands) + 1)]
