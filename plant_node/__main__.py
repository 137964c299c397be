"""The plant node: the plant's frame cycle (plant_node/cycle.py) on the bus.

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
from plant_node.cycle import CycleSchedule, PlantCycle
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


class BusPort:
    """The plant's cycle (plant_node/cycle.py) on the bus: its frames through the link's DBC encoders,
    its release on the deadline clock (real time), and the torque feedback as the clock mode takes it:
    lock-step, this cycle's answer of every brake; real time, clock.plant_feedback's (the latest at the
    release, or this cycle's answer by clock.feedback_sample)."""

    def __init__(self, scn, link: NodeLink, plant, frames) -> None:
        self.scn, self.link, self.plant, self.frames = scn, link, plant, frames
        self.feedbacks = frames.feedbacks     # single: one for every brake; per wheel: one per brake
        self.per_wheel = frames.per_wheel
        self.lockstep = scn.clock.mode == "lockstep"
        self.period_s = scn.plant.frame_period_s
        self.k_b = scn.controller.ablf.k_b     # k_c = lambda* + k_b of the surface under the wheel
        self.clock: DeadlineClock | None = None      # real time: set once the peers are up
        self.torque_nm: float | list[float] = [0.0] * len(self.feedbacks) if self.per_wheel else 0.0
        self.holding = False    # actuator feedback timed out: the last torque is held and reported
        self.hold_cycles = 0
        # clock.plant_feedback latest: the torque is sampled at the release, from what the idle wait
        # received, so the cycle never waits on the chain; answer: once this cycle's answer has come.
        self.feedback = plant_feedback(scn.clock.plant_feedback, link.run.time_scale)
        self.sample_at_release = not self.lockstep and self.feedback == "latest"
        # latest: the releases after the first at which some brake's answer to the last cycle had not come
        # (no new feedback since the release before), so that the plant integrated on one a cycle older than
        # sim's latest loop: such a landing is no longer sim's, though no node missed a deadline
        self.late_feedback = 0
        self._seen = [0] * len(self.feedbacks)
        self._answered = [0] * len(self.feedbacks)    # real time: the counts that say this cycle's answer came
        accepted, names, answered = link.accepted, self.feedbacks, self._answered

        def feedback_came() -> bool:    # made once, not per cycle: the loop is the hot path
            return all(accepted[n] >= a for n, a in zip(names, answered))
        self._feedback_came = feedback_came

    # -- the frames --
    def send_time(self, out, state) -> None:
        self.link.send("PLANT_SimTime", {"SIM_TIME": out.time_s, "LANDING_STATE": state})

    def send_inertial(self, sample) -> None:
        self.link.send("PLANT_Inertial", {"GROUND_SPEED": sample[0], "ACCEL": sample[1]})

    def send_heat(self) -> None:
        self.link.send("PLANT_BrakeHeat", brake_heat_signals(self.plant.brake_temp_c, self.scn.brakes.hot_threshold_c))

    def send_speeds(self, k: int, out) -> None:
        if self.per_wheel:
            self.link.send("PLANT_WheelSpeeds", speeds_signals(out.aircraft_speed_mps, self.plant.wheel_speeds(),
                                                               out.weight_on_wheels, self.plant.brake_pedals(),
                                                               self.frames.places))
        else:
            self.link.send("PLANT_Speeds", {"AIRCRAFT_SPEED": out.aircraft_speed_mps,
                                            "WHEEL_SPEED": out.wheel_speed_radps,
                                            "AIR_GROUND": AirGround.of(out.weight_on_wheels)})

    def send_diag(self, out) -> None:
        self._diag(out, stopped=False)
        if self.per_wheel:
            b = self.plant.body
            self.link.send("PLANT_Body", {"LATERAL_OFFSET": b.lateral_offset_m, "HEADING": math.degrees(b.heading_rad)})

    def _diag(self, out, stopped: bool) -> None:
        link = self.link
        lam = self.plant.friction.lambda_star
        region = Region.STOPPED if stopped else region_of(out.slip, lam, lam + self.k_b)
        # Corrupt feedback since the last diagnostic frame: E2E_ERROR, unless the torque is held.
        rejected = False
        for name in self.feedbacks:      # every one asked: "since the last frame"
            rejected = link.rejected_since_last(name) or rejected
        status = (DiagStatus.FEEDBACK_TIMEOUT_HOLD if self.holding else DiagStatus.E2E_ERROR if rejected
                  else DiagStatus.OK)
        link.send("PLANT_Diag", {"SLIP": out.slip, "MU": out.mu, "DISTANCE": out.distance_m,
                                 "REGION": region, "STATUS": status})

    def send_status(self) -> None:
        self.link.send_status("PLANT_Status", NodeState.RUN)

    def finish(self, out, landing_state) -> None:
        for _ in range(3):   # repeated, so every peer sees the end even if one frame is lost
            self.send_time(out, landing_state)
            self._diag(out, stopped=out.stopped)
            time.sleep(0.01)

    # -- the clock and the torque --
    def begin(self, out) -> None:
        self.link.sim_time_s = out.time_s

    def release(self, k: int) -> None:
        if self.lockstep:
            return
        clock, link = self.clock, self.link
        assert clock is not None
        clock.wait(idle=link.idle)
        if self.sample_at_release:
            link.now_s = clock.sim_time_s()
            self.torque_nm = self._sample()
            counts = [link.accepted[n] for n in self.feedbacks]
            self.late_feedback += k > 0 and any(c == s for c, s in zip(counts, self._seen))
            self._seen = counts

    def torque(self, k: int, out) -> float | list[float]:
        link = self.link
        if self.lockstep:
            link.now_s = k * self.period_s
            answers = []
            for name in self.feedbacks:
                fb = link.wait_frame(name, self.scn.clock.frame_timeout_s)
                if fb is None:
                    raise NodeFailure(f"lock-step: no {name} for cycle {k} within "
                                      f"{self.scn.clock.frame_timeout_s} s", link.stats(exit_reason="peer lost"))
                answers.append(fb.signals["TORQUE_MEAS"])
            self.torque_nm = answers if self.per_wheel else answers[0]
        elif not self.sample_at_release:
            # Sample the feedback once this cycle's answer to the speeds has come, and at the
            # latest late in the cycle (clock.feedback_sample), so that integrating t_k -> t_k+1
            # ends before the next release. The actuator sends one feedback per cycle, so the
            # sample is the same frame either way; taken as it comes, the integration has the
            # rest of the period instead of its last 15 %. Receives while it waits (E2E ages
            # from kernel timestamps).
            clock = self.clock
            assert clock is not None
            self._answered[:] = [link.accepted[n] + 1 for n in self.feedbacks]
            clock.pause_until(self.scn.clock.feedback_sample, idle=link.idle, done=self._feedback_came)
            link.now_s = clock.sim_time_s() + self.scn.clock.feedback_sample * self.period_s
            self.torque_nm = self._sample()
        return self.torque_nm

    def end_cycle(self, cycles_run: int) -> None:
        if self.clock is not None:
            self.clock.end_cycle()
        self.link.cycles_run = cycles_run

    def _sample(self) -> float | list[float]:
        """The newest accepted feedback's torque (held when feedback stops coming), and its E2E
        timeout and hold counted, for the status and diagnostic frames; per wheel, every brake's."""
        link = self.link
        link.resumed_s = self.clock.resumed_s if self.clock is not None else link.resumed_s
        timeout_cycles = self.scn.e2e.timeout_cycles
        if self.per_wheel:
            torque = self.torque_nm
            assert isinstance(torque, list)
            held = False
            for i, name in enumerate(self.feedbacks):
                fb = link.latest.get(name)
                if fb is not None:
                    torque[i] = fb.signals["TORQUE_MEAS"]
                link.timed_out(name)
                held = link.stale(name, timeout_cycles) or held
            self.holding = held
            self.hold_cycles += held
            return torque
        fb = link.latest.get("ACTUATOR_Feedback")
        torque_nm = fb.signals["TORQUE_MEAS"] if fb is not None else self.torque_nm
        link.timed_out("ACTUATOR_Feedback")
        self.holding = link.stale("ACTUATOR_Feedback", timeout_cycles)
        self.hold_cycles += self.holding
        return torque_nm


def run(scn, codec, args) -> dict:
    frames = wheel_frames(scn)
    link = open_link("plant", scn, codec, (*frames.feedbacks, *PEERS), args)
    plant = make_plant(scn)
    # the brakes' heat at the DBC's cycle time (GenMsgCycleTime), in frame cycles
    schedule = CycleSchedule(scn.plant.steps_per_frame, scn.plant.frame_period_s,
                             control_every=round(scn.controller.period_s / scn.plant.frame_period_s),
                             heat_every=max(1, round(codec.cycle_time_s("PLANT_BrakeHeat") / scn.plant.frame_period_s)),
                             time_every=DIAG_EVERY_CYCLES, status_every=STATUS_EVERY_CYCLES)
    # controller.reference_speed inertial: the inertial reference's outputs, sampled at the control instants
    # as the in-process landing does and sent when they change (PLANT_Inertial)
    irs = InertialReference(scn.inertial) if scn.controller.reference_speed == "inertial" else None
    cycle = PlantCycle(plant, schedule, scn.plant.max_time_s, irs)
    port = BusPort(scn, link, plant, frames)
    reason = "stopped"
    try:
        wait_for_peers(link, scn.clock.startup_timeout_s)
        link.freeze_memory()
        clock = DeadlineClock(scn.plant.frame_period_s, link.lateness, link.run, limits=overrun_limits(scn),
                              node="plant", landing_time=lambda: link.sim_time_s)
        if port.lockstep:
            link.begin_cycles()
        else:   # the landing's t = 0 is a release ahead, after a few uncounted cycles
            clock.start(scn.clock.warmup_cycles, scn.clock.start_lead_periods, idle=link.idle)
            link.begin_cycles()
            port.clock = clock
        out, ended = cycle.run(port, max_cycles=args.cycles)
        reason = f"{MAX_TIME_REACHED} = {scn.plant.max_time_s} s" if ended == "max time" else ended
        port.finish(out, LandingState.STOPPED if out.stopped else LandingState.ABORTED)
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
                       feedback_hold_cycles=port.hold_cycles, late_feedback_cycles=port.late_feedback,
                       plant_feedback="lockstep" if port.lockstep else port.feedback)
    if reason == "overrun":
        raise RealtimeNotHeld(overrun, stats)
    return stats


def main(argv=None) -> int:
    return node_main("plant", run, argv)


if __name__ == "__main__":
    sys.exit(main())
