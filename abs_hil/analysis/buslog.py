"""Reading a recorded bus log back into a landing trace, decoded with the DBC.

Each PLANT_Speeds frame is one plant cycle. Its simulated time is that of the last
PLANT_SimTime frame (sent before the speed frame of every tenth cycle) plus one frame period
per speed frame since; the other columns hold the latest value decoded before it, except that
a PLANT_Diag (sent after the speed frame of every tenth cycle) sets mu and distance of its own
cycle's row and marks it `mu_sampled`. The stop
instant and distance come from the plant's STOPPED PLANT_SimTime and the PLANT_Diag after it.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import can
import numpy as np

from abs_hil.analysis.trace import TRACE_COLUMNS
from abs_hil.bus.codec import Codec
from abs_hil.bus.e2e import counter_step
from abs_hil.config.scenario import Scenario
from plant_node.dynamics import slip_ratio
from plant_node.gear import wheel_places
from plant_node.states import AirGround, LandingState


@dataclass
class DecodedLog:
    trace: dict                       # TRACE_COLUMNS -> np.ndarray
    stopped: bool
    end_state: str                    # WAITING, BRAKING, STOPPED, ABORTED
    frames: Counter = field(default_factory=Counter)         # per message name
    crc_errors: Counter = field(default_factory=Counter)
    counter_errors: Counter = field(default_factory=Counter)  # counter steps other than +1
    unknown_frames: int = 0
    dlcs: list = field(default_factory=list)                 # of the classical frames
    fd_lengths: list = field(default_factory=list)           # of the CAN FD frames (per-wheel channels)
    first_timestamp: float = 0.0
    last_timestamp: float = 0.0
    timestamps: dict = field(default_factory=dict)           # name -> list of bus timestamps
    events: list = field(default_factory=list)   # (sim time s, what) for every annunciated fault on the bus
    # (sim time s, [brakes 1..4 in C], BRAKES_HOT) of every PLANT_BrakeHeat frame
    brake_heat: list = field(default_factory=list)
    # per-wheel channels, per speed frame: (every wheel's speed rad/s, every wheel's (torque reference
    # N m, channel status), every brake's measured torque N m, the body's (lateral offset m, heading rad)),
    # each as last sent
    wheel_rows: list = field(default_factory=list)


# What a node annunciates on the bus, by message and signal: the value-table names that are a
# fault (CURRENT_LIMIT, LOW_SPEED_DROPOUT, TOUCHDOWN_PROTECTION, REFERENCE_RELEASE and the modes other than
# FAILSAFE are normal running).
ANNUNCIATED = {
    ("CONTROLLER_TorqueRef", "STATUS"): ("SPEED_TIMEOUT", "SPEED_IMPLAUSIBLE", "LOCKED_WHEEL_RELEASE", "E2E_ERROR",
                                            "SENSOR_FAILED", "HYDROPLANE_RELEASE", "REFERENCE_FAILED"),
    ("CONTROLLER_TorqueRef", "MODE"): ("FAILSAFE",),
    ("CONTROLLER_TorqueRef", "AUTOBRAKE_STATE"): ("DISARMED",),     # a pedal input took over (or a failed sensor)
    ("ACTUATOR_Feedback", "STATUS"): ("REF_TIMEOUT_SAFE_RAMP", "E2E_ERROR"),
    ("PLANT_Diag", "STATUS"): ("FEEDBACK_TIMEOUT_HOLD", "E2E_ERROR"),
    # the controller running on a reversion: the wheels' reference after the inertial one failed
    ("CONTROLLER_Status", "NODE_STATE"): ("DEGRADED",),
}
# Per-wheel channels (abs_hil/bus/wheel_frames.py): the same, wheel by wheel
for _k in range(1, 5):
    ANNUNCIATED[("CONTROLLER_TorqueRefs", f"STATUS_{_k}")] = ANNUNCIATED[("CONTROLLER_TorqueRef", "STATUS")]
    ANNUNCIATED[("CONTROLLER_TorqueRefs", f"MODE_{_k}")] = ANNUNCIATED[("CONTROLLER_TorqueRef", "MODE")]
    ANNUNCIATED[(f"ACTUATOR_Feedback_{_k}", "STATUS")] = ANNUNCIATED[("ACTUATOR_Feedback", "STATUS")]
ANNUNCIATED[("CONTROLLER_TorqueRefs", "AUTOBRAKE_STATE")] = ANNUNCIATED[("CONTROLLER_TorqueRef", "AUTOBRAKE_STATE")]


def annunciations(codec: Codec) -> dict[tuple[str, str], dict[int, str]]:
    """(message, signal) -> {raw value: "node NAME"}, the values from the DBC's value tables."""
    out = {}
    for (message, signal), names in ANNUNCIATED.items():
        table: Mapping = codec.db.get_message_by_name(message).get_signal_by_name(signal).choices or {}
        choices = {str(v): int(k) for k, v in table.items()}
        node = message.split("_")[0].lower()
        wheel = message.rpartition("_")[2] if message.startswith("ACTUATOR_Feedback_") else signal.rpartition("_")[2]
        where = f" wheel {wheel}" if wheel.isdigit() else ""
        out[(message, signal)] = {choices[n]: f"{node} {n}{where}" for n in names}
    return out
_MU, _DISTANCE, _SAMPLED = (TRACE_COLUMNS.index(c) for c in ("mu", "distance_m", "mu_sampled"))
_STATUS_COUNTS = ("E2E_CRC_ERRORS", "E2E_SEQ_ERRORS", "E2E_TIMEOUTS", "FRAMES_LOST")


def read_log(path: str | Path, codec: Codec, scn: Scenario) -> DecodedLog:
    period = scn.plant.frame_period_s
    radius = scn.wheel.radius_m
    rows = []
    anchor_t, since = 0.0, 0
    ref = {"TORQUE_REF": 0.0, "MODE": 0, "AUTOBRAKE_STATE": 0}
    fb = {"TORQUE_MEAS": 0.0, "PRESSURE": 0.0, "MOTOR_CURRENT": 0.0}
    diag = {"DISTANCE": 0.0, "MU": 0.0, "SLIP": 0.0}
    belief = {"SLIP_REF": 0.0}
    stop_t = None
    end_state = "WAITING"
    log = DecodedLog({}, False, end_state)
    last_counter: dict[str, int] = {}
    last_status: dict[str, Mapping[str, float]] = {}
    active: set = set()
    announced = annunciations(codec)
    first = True
    per_wheel = scn.controller.channels != "single"
    count = len(wheel_places(scn.aircraft, scn.wheel))
    wheel_refs = [(0.0, 0)] * count      # per wheel: (torque reference, channel status)
    wheel_meas = [0.0] * count
    body = (0.0, 0.0)
    shown = 0                            # the slowest wheel, whose figures the one-wheel columns show
    with can.LogReader(str(path)) as reader:
        for msg in reader:
            if first:
                log.first_timestamp, first = msg.timestamp, False
            log.last_timestamp = msg.timestamp
            (log.fd_lengths if msg.is_fd else log.dlcs).append(msg.dlc)
            frame = codec.decode(msg)
            if frame is None:
                log.unknown_frames += 1
                continue
            name = frame.name
            log.frames[name] += 1
            log.timestamps.setdefault(name, []).append(msg.timestamp)
            if not (frame.crc_ok and frame.dlc_ok):
                log.crc_errors[name] += 1
                continue
            prev = last_counter.get(name)
            if prev is not None and counter_step(prev, frame.counter) != 1:
                log.counter_errors[name] += 1
            last_counter[name] = frame.counter
            s = frame.signals
            now_t = stop_t if stop_t is not None else anchor_t + since * period
            for (msg_name, sig), names in announced.items():
                if msg_name == name:
                    what = names.get(int(s[sig]))
                    if what and what not in active:
                        log.events.append((now_t, what))
                    active.difference_update(v for v in names.values() if v != what)
                    if what:
                        active.add(what)
            if name.endswith("_Status"):
                before = last_status.get(name)
                if before is not None:
                    for sig in _STATUS_COUNTS:
                        if s[sig] != before[sig]:
                            log.events.append((now_t, f"{name.split('_')[0].lower()} {sig}"))
                last_status[name] = s
            if name == "PLANT_Speeds":
                if stop_t is not None:
                    continue
                v, w = s["AIRCRAFT_SPEED"], s["WHEEL_SPEED"]
                ground = radius * w
                # in the air no tyre is on the ground: no slip, as the plant reports it in process
                slip = 0.0 if s["AIR_GROUND"] == AirGround.AIR else slip_ratio(v, ground)
                rows.append([anchor_t + since * period, v, ground, slip, diag["MU"], ref["TORQUE_REF"],
                             fb["TORQUE_MEAS"], fb["PRESSURE"], fb["MOTOR_CURRENT"], diag["DISTANCE"], ref["MODE"],
                             0.0, belief["SLIP_REF"], ref["AUTOBRAKE_STATE"]])
                since += 1
            elif name == "PLANT_WheelSpeeds":
                if stop_t is not None:
                    continue
                v = s["AIRCRAFT_SPEED"]
                speeds = [s[f"WHEEL_SPEED_{k}"] for k in range(1, count + 1)]
                shown = min(range(count), key=speeds.__getitem__)
                ground = radius * speeds[shown]
                slip = 0.0 if s["AIR_GROUND"] == AirGround.AIR else slip_ratio(v, ground)
                rows.append([anchor_t + since * period, v, ground, slip, diag["MU"], ref["TORQUE_REF"],
                             fb["TORQUE_MEAS"], fb["PRESSURE"], fb["MOTOR_CURRENT"], diag["DISTANCE"], ref["MODE"],
                             0.0, belief["SLIP_REF"], ref["AUTOBRAKE_STATE"]])
                log.wheel_rows.append((speeds, list(wheel_refs), list(wheel_meas), body))
                since += 1
            elif name == "PLANT_Body":
                body = (s["LATERAL_OFFSET"], math.radians(s["HEADING"]))
            elif name == "CONTROLLER_TorqueRefs":
                wheel_refs = [(s[f"TORQUE_REF_{k}"], int(s[f"STATUS_{k}"])) for k in range(1, count + 1)]
                ref.update(TORQUE_REF=s[f"TORQUE_REF_{shown + 1}"], MODE=s[f"MODE_{shown + 1}"],
                           AUTOBRAKE_STATE=s["AUTOBRAKE_STATE"])
            elif per_wheel and name.startswith("ACTUATOR_Feedback_"):
                brake = int(name.rpartition("_")[2])
                if brake <= count:
                    wheel_meas[brake - 1] = s["TORQUE_MEAS"]
                if brake == shown + 1:
                    fb.update(s)
            elif name == "PLANT_SimTime":
                state = LandingState(int(s["LANDING_STATE"]))
                if stop_t is None:
                    anchor_t, since = s["SIM_TIME"], 0
                    end_state = state.name
                    if state in (LandingState.STOPPED, LandingState.ABORTED):
                        stop_t = s["SIM_TIME"]
            elif name == "PLANT_Diag":
                diag.update(s)
                if stop_t is not None and rows and rows[-1][0] < stop_t:
                    # the stop instant closes the trace, as in the in-process landing
                    last = rows[-1]
                    rows.append([stop_t, last[1], last[2], last[3], s["MU"], ref["TORQUE_REF"], fb["TORQUE_MEAS"],
                                 fb["PRESSURE"], fb["MOTOR_CURRENT"], s["DISTANCE"], ref["MODE"], 1.0,
                                 belief["SLIP_REF"], ref["AUTOBRAKE_STATE"]])
                elif stop_t is None and since > 0:
                    # The plant sends a cycle's PLANT_Diag right after that cycle's PLANT_Speeds:
                    # the row just written is its own instant. Later rows hold it until the next.
                    rows[-1][_MU] = s["MU"]
                    rows[-1][_DISTANCE] = s["DISTANCE"]
                    rows[-1][_SAMPLED] = 1.0
            elif name == "CONTROLLER_TorqueRef":
                ref.update(s)
            elif name == "CONTROLLER_Diag":
                belief.update(s)
            elif name == "PLANT_BrakeHeat":
                log.brake_heat.append((now_t, [s[f"BRAKE_TEMP_{i}"] for i in range(1, 5)], bool(s["BRAKES_HOT"])))
            elif name == "ACTUATOR_Feedback":
                fb.update(s)
    data = np.array(rows, dtype=float).reshape(-1, len(TRACE_COLUMNS))
    log.trace = {c: data[:, i] for i, c in enumerate(TRACE_COLUMNS)}
    log.stopped = end_state == "STOPPED"
    log.end_state = end_state
    return log
