"""The antilock controller node: speed frames in, torque reference frames out.

The law runs every controller.period_s and its output is held (zero-order hold) and sent
every plant cycle, so the actuator sees one reference per cycle in either clock mode.
"""

from __future__ import annotations

import sys

from abs_hil import lazy_asammdf

if __name__ == "__main__":
    # A node never writes MF4: no asammdf (nor pandas) in its `import can` (+1.0 s of start-up and
    # +48 MB per node process). Only as a process: tests import this module beside asammdf's own test.
    lazy_asammdf.defer()
from collections import Counter

from abs_hil.bus.wheel_frames import decoded_speeds, refs_signals, wheel_frames
from abs_hil.node.link import NodeState, node_main, open_link, serve
from abs_hil.params import ScenarioError
from plant_node.states import AirGround

from .autobrake import autobrake_mode_code
from .channels import Channels
from .law import make_controller
from .modes import Mode, Status
from .reference_speed import InertialInput


def reference_of(scn, link):
    """controller.reference_speed over the bus: (s, timed_out) -> (the reference ground speed at this
    control sample, timed_out), from the speed frame's signals `s` (measured: AIRCRAFT_SPEED) or from the
    newest PLANT_Inertial, fused (inertial, controller_node/reference_speed.py). While no inertial frame
    has come, the sample is as if the speeds had not come: timed out, the supervisor's fail-safe. Once
    the inertial reference is declared failed (no new frame for controller.inertial_timeout_s), the
    reference is None: the caller reverts (channels per wheel to the wheels' reference, the single
    channel to antiskid inoperative). Returns (that callable, the InertialInput or None)."""
    if scn.controller.reference_speed != "inertial":
        return (lambda s, timed_out: (s["AIRCRAFT_SPEED"], timed_out)), None
    watch = InertialInput(scn.controller.inertial_fusion_gain_per_s, scn.controller.period_s,
                          scn.controller.inertial_timeout_s)
    receiver = link.receivers["PLANT_Inertial"]
    seen: list[float | None] = [None]      # the accept time of the newest frame at the last control sample

    def inertial(s, timed_out):
        frame = link.latest.get("PLANT_Inertial")
        fresh = receiver.last_accepted_s is not None and receiver.last_accepted_s != seen[0]
        seen[0] = receiver.last_accepted_s
        sample = (frame.signals["GROUND_SPEED"], frame.signals["ACCEL"]) if frame is not None else None
        fused = watch.update(sample, fresh)
        if fused is None and not watch.failed:
            return 0.0, True
        return fused, timed_out
    return inertial, watch


def run(scn, codec, args) -> dict:
    if scn.controller.reference_speed == "wheels" and scn.controller.channels == "single":
        # one channel's wheels' reference is in sim's loop only; per wheel the channels compute it
        raise ScenarioError("controller.reference_speed: wheels with controller.channels single is not in the "
                            "controller node: land it with abs-hil sim, or with channels per wheel")
    frames = wheel_frames(scn)
    inertial = ("PLANT_Inertial",) if scn.controller.reference_speed == "inertial" else ()
    link = open_link("controller", scn, codec, (frames.speeds, "PLANT_SimTime", *inertial), args)
    reference, watch = reference_of(scn, link)
    if frames.per_wheel:
        return run_channels(scn, codec, args, link, reference, watch)
    law = make_controller(scn.controller, scn.plant.stop_speed_mps, scn.controller.period_s)
    every = round(scn.controller.period_s / scn.plant.frame_period_s)
    held = {"TORQUE_REF": 0.0, "MODE": Mode.OFF, "STATUS": 0, "AUTOBRAKE_STATE": 0,
            "AUTOBRAKE_MODE": int(autobrake_mode_code(scn.controller))}
    # What ABLF believes of the runway, held from its last own sample (the supervisor's outputs carry none).
    belief = {"SLIP_REF": 0.0, "MU_STAR": 0.0}
    diag_every = max(1, round(codec.cycle_time_s("CONTROLLER_Diag") / scn.plant.frame_period_s))
    modes: Counter[str] = Counter()
    statuses: Counter[str] = Counter()     # control samples per mode and status, for the statistics
    speed_timeout_cycles = scn.controller.failsafe.speed_timeout_cycles

    def on_cycle(frame, k: int) -> None:
        # E2E counts the timeout (for the status frame); the law bridges a short gap.
        link.timed_out("PLANT_Speeds")
        if frame is not None and k % every == 0:
            timed_out = not link.lockstep and link.stale("PLANT_Speeds", speed_timeout_cycles)
            s = frame.signals
            v_ref, timed_out = reference(s, timed_out)
            if v_ref is None:       # the inertial reference failed: the antiskid inoperative, as sim
                law.fail_reference()
                v_ref = watch.reference_mps
            out = law.step(v_ref, s["WHEEL_SPEED"], timed_out, s["AIR_GROUND"] == AirGround.GROUND)
            held.update(TORQUE_REF=out.torque_ref_nm, MODE=out.mode, STATUS=out.status,
                        AUTOBRAKE_STATE=out.autobrake_state)
            if out.slip_ref > 0.0:
                belief.update(SLIP_REF=out.slip_ref, MU_STAR=out.mu_star)
            modes[Mode(out.mode).name] += 1
            statuses[Status(out.status).name] += 1
        rejected = link.rejected_since_last("PLANT_Speeds")     # asked every cycle: "since the last frame"
        if held["STATUS"] == Status.OK and rejected:
            link.send("CONTROLLER_TorqueRef", {**held, "STATUS": Status.E2E_ERROR})
        else:
            link.send("CONTROLLER_TorqueRef", held)
        if k % diag_every == 0:
            link.send("CONTROLLER_Diag", belief)

    def node_state() -> int:
        if held["MODE"] == Mode.FAILSAFE:
            return NodeState.FAILSAFE
        return NodeState.DEGRADED if watch is not None and watch.failed else NodeState.RUN

    stats = serve(link, "PLANT_Speeds", "CONTROLLER_Status", scn.plant.frame_period_s, on_cycle, node_state,
                  hops=1, epoch_s=args.epoch)
    return {**stats, "samples_by_mode": dict(modes), "samples_by_status": dict(statuses),
            **inertial_stats(watch)}


def inertial_stats(watch) -> dict:
    """The statistics' word on the inertial reference: when it was declared failed (None: it was not)."""
    if watch is None:
        return {}
    return {"inertial_failed_at_s": watch.failed_at_s}


def run_channels(scn, codec, args, link, reference, watch) -> dict:
    """Per-wheel channels: every wheel's speed from PLANT_WheelSpeeds to its channel
    (controller_node/channels.py), every wheel's reference in CONTROLLER_TorqueRefs."""
    frames = link.frames
    places = frames.places
    channels = Channels(scn.controller, scn.plant.stop_speed_mps, scn.controller.period_s, places)
    every = round(scn.controller.period_s / scn.plant.frame_period_s)
    mode_code = int(autobrake_mode_code(scn.controller))
    held = refs_signals([], mode_code, 0.0)
    belief = {"SLIP_REF": 0.0, "MU_STAR": 0.0}
    diag_every = max(1, round(codec.cycle_time_s("CONTROLLER_Diag") / scn.plant.frame_period_s))
    modes: Counter[str] = Counter()
    statuses: Counter[str] = Counter()     # control samples per wheel, mode and status
    speed_timeout_cycles = scn.controller.failsafe.speed_timeout_cycles
    failsafe = [False]

    def on_cycle(frame, k: int) -> None:
        link.timed_out(frames.speeds)
        if frame is not None and k % every == 0:
            timed_out = not link.lockstep and link.stale(frames.speeds, speed_timeout_cycles)
            s = frame.signals
            speeds, pedals = decoded_speeds(s, places)
            v_ref, timed_out = reference(s, timed_out)
            if v_ref is None:       # the inertial reference failed: the wheels' reference, as sim
                v_ref = watch.reference_mps
                channels.revert_to_wheels(v_ref)
            outs = channels.step(v_ref, speeds, timed_out, pedals=pedals,
                                 weight_on_wheels=s["AIR_GROUND"] == AirGround.GROUND)
            if channels.reference is not None and channels.reference.reference_mps is not None:
                v_ref = channels.reference.reference_mps     # wheels: the reference the channels computed
            held.update(refs_signals(outs, mode_code, v_ref))
            shown = outs[min(range(len(speeds)), key=speeds.__getitem__)]    # the slowest wheel's, as sim
            if shown.slip_ref > 0.0:
                belief.update(SLIP_REF=shown.slip_ref, MU_STAR=shown.mu_star)
            for out in outs:
                modes[Mode(out.mode).name] += 1
                statuses[Status(out.status).name] += 1
            failsafe[0] = any(out.mode == Mode.FAILSAFE for out in outs)
        if link.rejected_since_last(frames.speeds):
            sent = dict(held)
            for k_ in range(1, frames.count + 1):
                if sent[f"STATUS_{k_}"] == Status.OK:
                    sent[f"STATUS_{k_}"] = Status.E2E_ERROR
            link.send(frames.refs, sent)
        else:
            link.send(frames.refs, held)
        if k % diag_every == 0:
            link.send("CONTROLLER_Diag", belief)

    def node_state() -> int:
        if failsafe[0]:
            return NodeState.FAILSAFE
        return NodeState.DEGRADED if watch is not None and watch.failed else NodeState.RUN

    stats = serve(link, frames.speeds, "CONTROLLER_Status", scn.plant.frame_period_s, on_cycle, node_state,
                  hops=1, epoch_s=args.epoch)
    return {**stats, "samples_by_mode": dict(modes), "samples_by_status": dict(statuses),
            **inertial_stats(watch)}


def main(argv=None) -> int:
    return node_main("controller", run, argv)


if __name__ == "__main__":
    sys.exit(main())
