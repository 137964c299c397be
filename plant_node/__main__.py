"""The plant node: integrates the landing and sends the speed, diagnostic and time frames.

Real time: each cycle is released on an absolute monotonic deadline; the plant integrates with
the latest accepted torque feedback (held when it stops coming). Lock-step: the plant drives
the cycle; after its speed frame it waits for the actuator's feedback of that cycle.
"""

from __future__ import annotations

import math
import sys

from abs_hil import lazy_asammdf

if __name__ == "__main__":
    # A node never writes MF4: no asammdf (nor pandas) in its `import can` (+1.0 s of start-up and
    # +48 MB per node process). Only as a process: tests import this module beside asammdf's own test.
    lazy_asammdf.defer()
import time

from abs_hil.bus.wheel_frames import speeds_signals, wheel_frames
from abs_hil.exit_status import NodeExit
from abs_hil.node.clock import DeadlineClock, LateStart, Overrun
from abs_hil.node.link import (
    MAX_TIME_REACHED,
    STATUS_EVERY_CYCLES,
    NodeFailure,
    NodeLink,
    NodeState,
    RealtimeNotHeld,
    Stop,
    node_main,
    open_link,
    overrun_limits,
)
from plant_node.brake_heat import brake_heat_signals
from plant_node.inertial import InertialReference
from plant_node.plant import make_plant
from plant_node.states import AirGround, DiagStatus, LandingState, Region, region_of

PEERS = ("CONTROLLER_Status", "ACTUATOR_Status")
DIAG_EVERY_CYCLES = 10


def wait_for_peers(link: NodeLink, timeout_s: float) -> None:
    if not link.announce_until(lambda: all(p in link.latest for p in PEERS),
                               lambda: link.send("PLANT_SimTime", {"SIM_TIME": 0.0,
                                                                   "LANDING_STATE": LandingState.WAITING}),
                               timeout_s):
        missing = ", ".join(p.split("_")[0].lower() for p in PEERS if p not in link.latest)
        raise NodeFailure(f"no status frame from {missing} node within {timeout_s} s", link.stats())


def plant_feedback(key: str, time_scale: float) -> str:
    """`clock.plant_feedback` as the plant runs it: auto is latest at time scale 1.0, where the
    chain of three hops and two nodes' work does not fit in the plant's period beside its own,
    and answer when scaled, where it does and the loop then equals lock step's and sim's."""
    if key != "auto":
        return key
    return "latest" if time_scale >= 1.0 else "answer"


def run(scn, codec, args) -> dict:
    frames = wheel_frames(scn)
    feedbacks = frames.feedbacks     # single: one for every brake; per wheel: one per brake
    per_wheel = frames.per_wheel
    link = open_link("plant", scn, codec, (*feedbacks, *PEERS), args)
    plant = make_plant(scn)
    k_b = scn.controller.ablf.k_b     # k_c = lambda* + k_b of the surface under the wheel
    steps, lockstep = scn.plant.steps_per_frame, scn.clock.mode == "lockstep"
    # the brakes' heat at the DBC's cycle time (GenMsgCycleTime), in frame cycles
    heat_every = max(1, round(codec.cycle_time_s("PLANT_BrakeHeat") / scn.plant.frame_period_s))
    # controller.reference_speed inertial: the inertial reference's outputs, sampled at the control instants
    # as the in-process landing does and sent when they change (PLANT_Inertial)
    irs = InertialReference(scn.inertial) if scn.controller.reference_speed == "inertial" else None
    control_every = round(scn.controller.period_s / scn.plant.frame_period_s)
    irs_sent: tuple[float, float] | None = None
    last_v = plant.outputs().aircraft_speed_mps
    torque: float | list[float] = [0.0] * len(feedbacks) if per_wheel else 0.0
    reason, k = "stopped", 0
    holding = False    # actuator feedback timed out: the last torque is held and reported
    hold_cycles = 0
    answered = 0       # real time: the feedback count that says this cycle's answer has come
    accepted = link.accepted

    answered_each = [0] * len(feedbacks)     # per wheel: each brake's count

    if per_wheel:
        def feedback_came() -> bool:    # every brake's answer
            return all(accepted[n] >= a for n, a in zip(feedbacks, answered_each))
    else:
        def feedback_came() -> bool:    # made once, not per cycle: the loop is the hot path
            return accepted["ACTUATOR_Feedback"] >= answered

    # clock.plant_feedback latest: the torque is sampled at the release, from what the idle wait
    # received, so the cycle never waits on the chain; answer: once this cycle's answer has come.
    feedback = plant_feedback(scn.clock.plant_feedback, link.run.time_scale)
    sample_at_release = not lockstep and feedback == "latest"
    # latest: the releases after the first at which some brake's answer to the last cycle had not come
    # (no new feedback since the release before), so that the plant integrated on one a cycle older than
    # sim's latest loop: such a landing is no longer sim's, though no node missed a deadline
    late_feedback = 0
    seen = [0] * len(feedbacks)

    def sample_feedback(torque):
        """The newest accepted feedback's torque (held when feedback stops coming), and its E2E
        timeout and hold counted, for the status and diagnostic frames; per wheel, every brake's."""
        nonlocal holding, hold_cycles
        link.resumed_s = clock.resumed_s
        if per_wheel:
            held = False
            for i, name in enumerate(feedbacks):
                fb = link.latest.get(name)
                if fb is not None:
                    torque[i] = fb.signals["TORQUE_MEAS"]
                link.timed_out(name)
                held = link.stale(name, scn.e2e.timeout_cycles) or held
            holding = held
            hold_cycles += holding
            return torque
        fb = link.latest.get("ACTUATOR_Feedback")
        if fb is not None:
            torque = fb.signals["TORQUE_MEAS"]
        link.timed_out("ACTUATOR_Feedback")
        holding = link.stale("ACTUATOR_Feedback", scn.e2e.timeout_cycles)
        hold_cycles += holding
        return torque

    def send_diag(out, stopped: bool = False) -> None:
        lam = plant.friction.lambda_star
        region = Region.STOPPED if stopped else region_of(out.slip, lam, lam + k_b)
        # Corrupt feedback since the last diagnostic frame: E2E_ERROR, unless the torque is held.
        rejected = False
        for name in feedbacks:      # every one asked: "since the last frame"
            rejected = link.rejected_since_last(name) or rejected
        status = (DiagStatus.FEEDBACK_TIMEOUT_HOLD if holding else DiagStatus.E2E_ERROR if rejected
                  else DiagStatus.OK)
        link.send("PLANT_Diag", {"SLIP": out.slip, "MU": out.mu, "DISTANCE": out.distance_m,
                                 "REGION": region, "STATUS": status})

    def send_body() -> None:
        b = plant.body
        link.send("PLANT_Body", {"LATERAL_OFFSET": b.lateral_offset_m, "HEADING": math.degrees(b.heading_rad)})

    try:
        wait_for_peers(link, scn.clock.startup_timeout_s)
        link.freeze_memory()
        clock = DeadlineClock(scn.plant.frame_period_s, link.lateness, link.run, limits=overrun_limits(scn),
                              node="plant", landing_time=lambda: link.sim_time_s)
        period = scn.plant.frame_period_s
        if not lockstep:    # the landing's t = 0 is a release ahead, after a few uncounted cycles
            clock.start(scn.clock.warmup_cycles, scn.clock.start_lead_periods, idle=link.idle)
        link.begin_cycles()
        while True:
            out = plant.outputs()
            link.sim_time_s = out.time_s
            if out.stopped or out.time_s >= scn.plant.max_time_s or k == args.cycles:
                if k == args.cycles:
                    reason = "cycle limit"
                elif not out.stopped:
                    reason = f"{MAX_TIME_REACHED} = {scn.plant.max_time_s} s"
                final = LandingState.STOPPED if out.stopped else LandingState.ABORTED
                for _ in range(3):   # repeated, so every peer sees the end even if one frame is lost
                    link.send("PLANT_SimTime", {"SIM_TIME": out.time_s, "LANDING_STATE": final})
                    send_diag(out, stopped=out.stopped)
                    time.sleep(0.01)
                break
            # Time first: a log reader dates each speed frame from the PLANT_SimTime before it. Sent
            # before the release (the cycle's time is known once the last cycle has integrated), so
            # that the speeds, which the controller samples a quarter period after the release, are
            # the release's first frame: behind the time frame they missed it now and then at 1.0.
            if k % DIAG_EVERY_CYCLES == 0:
                link.send("PLANT_SimTime", {"SIM_TIME": out.time_s, "LANDING_STATE": LandingState.BRAKING})
            if irs is not None:     # before the release too: the controller has it with the speeds
                accel = (out.aircraft_speed_mps - last_v) / period     # over the last frame, as sim
                last_v = out.aircraft_speed_mps
                if k % control_every == 0:
                    sample = irs.sample(out.time_s, out.aircraft_speed_mps, accel)
                    if sample != irs_sent:
                        link.send("PLANT_Inertial", {"GROUND_SPEED": sample[0], "ACCEL": sample[1]})
                        irs_sent = sample
            if k % heat_every == heat_every // 2:   # before the release too, and apart from the time frames
                link.send("PLANT_BrakeHeat", brake_heat_signals(plant.brake_temp_c, scn.brakes.hot_threshold_c))
            if not lockstep:
                clock.wait(idle=link.idle)
                if sample_at_release:
                    link.now_s = clock.sim_time_s()
                    torque = sample_feedback(torque)
                    counts = [accepted[n] for n in feedbacks]
                    late_feedback += k > 0 and any(c == s for c, s in zip(counts, seen))
                    seen = counts
            if per_wheel:
                link.send("PLANT_WheelSpeeds", speeds_signals(out.aircraft_speed_mps, plant.wheel_speeds(),
                                                              out.weight_on_wheels, plant.brake_pedals(),
                                                              frames.places))
            else:
                link.send("PLANT_Speeds", {"AIRCRAFT_SPEED": out.aircraft_speed_mps,
                                           "WHEEL_SPEED": out.wheel_speed_radps,
                                           "AIR_GROUND": AirGround.of(out.weight_on_wheels)})
            if k % DIAG_EVERY_CYCLES == 0:
                send_diag(out)
                if per_wheel:
                    send_body()
            if k % STATUS_EVERY_CYCLES == 0:
                link.send_status("PLANT_Status", NodeState.RUN)

            if lockstep:
                link.now_s = k * period
                answers = []
                for name in feedbacks:
                    fb = link.wait_frame(name, scn.clock.frame_timeout_s)
                    if fb is None:
                        raise NodeFailure(f"lock-step: no {name} for cycle {k} within "
                                          f"{scn.clock.frame_timeout_s} s", link.stats(exit_reason="peer lost"))
                    answers.append(fb.signals["TORQUE_MEAS"])
                torque = answers if per_wheel else answers[0]
            elif not sample_at_release:
                # Sample the feedback once this cycle's answer to the speeds has come, and at the
                # latest late in the cycle (clock.feedback_sample), so that integrating t_k -> t_k+1
                # ends before the next release. The actuator sends one feedback per cycle, so the
                # sample is the same frame either way; taken as it comes, the integration has the
                # rest of the period instead of its last 15 %. Receives while it waits (E2E ages
                # from kernel timestamps).
                if per_wheel:
                    answered_each[:] = [accepted[n] + 1 for n in feedbacks]
                else:
                    answered = accepted["ACTUATOR_Feedback"] + 1
                clock.pause_until(scn.clock.feedback_sample, idle=link.idle, done=feedback_came)
                link.now_s = clock.sim_time_s() + scn.clock.feedback_sample * period
                torque = sample_feedback(torque)
            plant.advance(torque, steps)
            if not lockstep:
                clock.end_cycle()
            k += 1
            link.cycles_run = k
    except Stop:
        reason = "signal"
    except Overrun as exc:
        reason = "overrun"
        overrun = str(exc)
    except LateStart as exc:
        raise NodeFailure(str(exc), link.stats(exit_reason="late start"), exit_code=NodeExit.LATE_START) from None
    finally:
        link.close()
    out = plant.outputs()
    # (loop_wall_per_cycle_s, from link.stats, is what `clock.time_scale: auto` measures in lock-step)
    stats = link.stats(exit_reason=reason, sim_time_s=out.time_s, stop_distance_m=out.distance_m,
                       feedback_hold_cycles=hold_cycles, plant_feedback="lockstep" if lockstep else feedback,
                       late_feedback_cycles=late_feedback)
    if reason == "overrun":
        raise RealtimeNotHeld(overrun, stats)
    return stats


def main(argv=None) -> int:
    return node_main("plant", run, argv)


if __name__ == "__main__":
    sys.exit(main())
