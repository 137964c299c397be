"""What the three node processes share: their link to the bus and their process wrapper.

`NodeLink` receives on the node's own thread: its loop calls `pump`, which takes the frames
from the bus (python-can `bus.recv`) and hands each to the link's `can.Listener`, which decodes
and E2E-checks it and keeps, per message, the latest accepted frame and (lock-step) a queue of
accepted frames. One thread owns all of the link's state, and no frame costs a thread hand-off:
in the UML guest a Notifier thread's hand-offs and their clock reads were most of a cycle's
system calls (docs/cycle-cost.md). E2E ages and timeouts are judged on the run's own clock
(simulated seconds): in real time the scaled clock of abs_hil/node/clock.py, in lock-step the node's
own cycle time (`now_s`). Sending goes through the DBC encoders. Both paths pass through the
scenario's faults for this node (`rx_faults`, `tx_faults`, abs_hil/node/inject.py), between the bus
and the node's logic; delayed frames wait in the fault path until a `pump` finds them due.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import json
import logging
import math
import resource
import signal
import sys
import threading
import time
from collections import Counter, deque
from enum import IntEnum
from pathlib import Path
from typing import Callable, Iterable, Mapping

import can

from abs_hil.bus.codec import Codec, DbcError, Frame
from abs_hil.bus.e2e import E2EReceiver, accepted
from abs_hil.bus.interface import BusError, open_bus, send_timeout_s
from abs_hil.bus.wheel_frames import wheel_frames
from abs_hil.config.scenario import Scenario, load_scenario
from abs_hil.console import configure_logging
from abs_hil.exit_status import NodeExit
from abs_hil.node.clock import (
    DeadlineClock,
    LatenessStats,
    Overrun,
    OverrunLimits,
    RunClock,
    drop_realtime_priority,
    set_cpu_affinity,
    set_realtime_priority,
)
from abs_hil.node.inject import fault_paths
from abs_hil.params import ScenarioError
from plant_node.states import LandingState

log = logging.getLogger(__name__)

STATUS_EVERY_CYCLES = 100      # node status frames at 100 ms with the 1 ms cycle
_ENDED = (int(LandingState.STOPPED), int(LandingState.ABORTED))    # plain ints: asked every cycle


class NodeState(IntEnum):
    """The *_Status frames' NODE_STATE (the DBC's value table; tests/test_enums.py holds them equal)."""
    INIT = 0
    RUN = 1
    DEGRADED = 2
    FAILSAFE = 3


class _Listener(can.Listener):
    def __init__(self, link: "NodeLink"):
        self.link = link

    def on_message_received(self, msg: can.Message) -> None:
        faults = self.link.rx_faults
        if faults is None:
            self.link.deliver(msg)
        else:
            for m in faults(msg):
                self.link.deliver(m)

    def on_error(self, exc: Exception) -> None:
        # The receive loop goes on after this: count every error, or a bug in decoding or in
        # the fault path would be silent frame loss (any error makes the run incomplete).
        self.link.receive_errors += 1
        if self.link.receive_errors == 1:     # where it came from, once; the count goes in the stats
            log.error("receive error (the run will be incomplete): %r", exc, exc_info=exc)
        self.link.bus_error = exc


class NodeLink:
    def __init__(self, node: str, scn: Scenario, codec: Codec, consumes: Iterable[str],
                 bus: can.BusABC | None = None, run_clock: RunClock | None = None,
                 stop: threading.Event | None = None):
        self.node = node
        self.stop = stop or threading.Event()    # set by the signal handler; `pump` ends the loop
        # Real time: simulated time on the scaled wall clock. Lock-step: the loop sets now_s.
        self.run = run_clock or RunClock.start(None, 1.0)
        self.now_s = 0.0          # the run's time (simulated s) of this node's current cycle
        self.resumed_s = -math.inf   # when this node last resumed after a stall of its own (simulated s)
        self.scn = scn
        self.codec = codec
        self.consumes = tuple(consumes)
        self.sim_time_s = 0.0     # the node's view of simulated time, for fault windows
        self.frames = wheel_frames(scn)     # the single channel's frames, or a frame per wheel (CAN FD)
        # Only the consumed ids pass the (kernel) filter: unknown ids never reach Python.
        self.bus = bus or open_bus(scn.can, codec.can_filters(self.consumes), fd=self.frames.fd)
        self.send_timeout_s = send_timeout_s(scn.can)
        # The DBC's cycle times are for the 1 ms base cycle; a longer frame period stretches them.
        scale = max(1.0, scn.plant.frame_period_s / codec.cycle_time_s("PLANT_Speeds"))
        e2e = scn.e2e
        self.receivers = {n: E2EReceiver(n, codec.cycle_time_s(n) * scale, e2e.max_delta_counter,
                                         e2e.timeout_cycles) for n in self.consumes}
        self.latest: dict[str, Frame] = {}
        self.lockstep = scn.clock.mode == "lockstep"
        self.queues: dict[str, deque[Frame]] = {n: deque() for n in self.consumes}
        self.first_arrival_s: dict[str, float] = {}          # monotonic time of the first accepted frame
        self.sent: Counter = Counter()
        self.received: Counter = Counter()
        self.accepted: Counter = Counter()
        self._armed_s: dict[str, float] = {}   # first `stale` query: its reference before any frame
        self._rejected: dict[str, int] = {}    # E2E rejections per message at the last query
        self._usage0: tuple | None = None      # (monotonic, getrusage) at the start of the cycle loop
        self._gc0: list[int] = []               # the collector's runs per generation at that start
        # `--profile FILE`: cProfile over the cycle loop only (begin_cycles to close), for `abs-hil bench`
        self.profiler: cProfile.Profile | None = None
        self.cycles_run = 0
        self.delivered = 0         # frames handed to `deliver` (after the receive faults)
        self.unknown_frames = 0
        self.send_errors = 0
        self.bus_error: Exception | None = None    # the last receive error
        self.receive_errors = 0
        self.lateness = LatenessStats()
        self.rx_faults, self.tx_faults = fault_paths(scn.faults, node, codec, lambda: self.sim_time_s,
                                                     self.deliver, self._send_raw, self.run.time_scale)
        self.listener = _Listener(self)
        self._fault_paths = tuple(p for p in (self.rx_faults, self.tx_faults) if p is not None)

    # -- receive (on the node's thread) ----------------------------------------------------------
    def pump(self, timeout_s: float = 0.0, drain: bool = True) -> int:
        """Receive: wait up to `timeout_s` for a frame and hand it to the listener, then (`drain`)
        every frame already queued; release the delayed frames that are due. Returns how many
        frames it handed to `deliver` (a frame held back by a delay fault comes when it is due).

        Called only from the node's loop, at points where it may stop: a stop signal ends the
        loop here (`Stop`), never inside a send.
        """
        if self.stop.is_set():
            raise Stop("signal")
        if self._fault_paths:
            due = self._next_due_s()
            if due is not None:
                timeout_s = max(0.0, min(timeout_s, due - time.monotonic()))
        before = self.delivered
        msg = self._recv(timeout_s)
        while msg is not None:
            try:
                self.listener(msg)
            except Exception as exc:     # as python-can's Notifier does: the listener is told
                self.listener.on_error(exc)
            msg = self._recv(0.0) if drain else None
        if self._fault_paths:
            self._release_due()
        return self.delivered - before

    def idle(self, timeout_s: float) -> int:
        """What a real-time node does while it waits for a release (`DeadlineClock.wait`): take
        one frame, or wait up to `timeout_s` for one. The clock calls it again while time is left,
        so it does not drain: that empty poll after each frame was a system call per frame. Called
        late (`timeout_s` 0), it takes every frame that has come."""
        return self.pump(timeout_s, drain=timeout_s <= 0.0)

    def announce_until(self, done: Callable[[], bool], announce: Callable[[], None], timeout_s: float,
                       every_s: float = 0.01) -> bool:
        """Start-up: `announce()` every `every_s` and receive in between, until `done()` or
        `timeout_s` has passed; whether it is done. Paced on the clock, not on arrivals: a node
        that announced itself per frame received would answer its peers' announcements with
        its own, a storm of start-up frames."""
        deadline = time.monotonic() + timeout_s
        next_s = time.monotonic()
        while not done():
            now = time.monotonic()
            if now > deadline:
                return False
            if now >= next_s:
                announce()
                next_s = now + every_s
            self.pump(max(0.0, next_s - now))
        return True

    def _recv(self, timeout_s: float) -> can.Message | None:
        try:
            return self.bus.recv(timeout_s)
        except can.CanError as exc:
            self.listener.on_error(exc)
            return None

    def _next_due_s(self) -> float | None:
        dues = [d for d in (p.next_due_s() for p in (self.rx_faults, self.tx_faults) if p is not None)
                if d is not None]
        return min(dues) if dues else None

    def _release_due(self) -> None:
        for p in (self.rx_faults, self.tx_faults):
            if p is not None:
                try:
                    p.release_due()
                except Exception as exc:
                    self.listener.on_error(exc)

    def deliver(self, msg: can.Message) -> None:
        self.delivered += 1
        frame = self.codec.decode(msg)
        if frame is None or frame.name not in self.receivers:
            self.unknown_frames += 1
            return
        # E2E ages run on the run's clock. Real time: the frame's kernel receive timestamp in
        # simulated time (free with each frame: a clock read costs a system call, ~80 us in the
        # UML guest). Lock-step: the node's current cycle.
        now = self.now_s if self.lockstep else self.run.frame_time_s(msg.timestamp or time.time())
        self.received[frame.name] += 1
        state = self.receivers[frame.name].check(frame, now)
        if accepted(state):
            self.latest[frame.name] = frame
            self.accepted[frame.name] += 1
            if frame.name == "PLANT_SimTime" and self.node != "plant":
                self.sim_time_s = frame.signals["SIM_TIME"]
            if self.lockstep:       # real time reads only the latest; its queue would only grow
                self.queues[frame.name].append(frame)
            if frame.name not in self.first_arrival_s:
                self.first_arrival_s[frame.name] = time.monotonic()   # on the schedule's clock

    def stale(self, name: str, cycles: float) -> bool:
        """No accepted `name` frame for more than `cycles` of this node's frame periods, at now_s.

        Judged at the cycle's scheduled time on the run's clock, and never across a stall of this
        node itself (`resumed_s`): a sender that could not run while this node could not either is
        not silent. How late the nodes were is the overrun policy's business (abs_hil/node/clock.py).
        """
        last = self.receivers[name].last_accepted_s
        reference = self._armed_s.setdefault(name, self.now_s) if last is None else last
        return self.now_s - max(reference, self.resumed_s) > cycles * self.scn.plant.frame_period_s

    def rejected_since_last(self, name: str) -> bool:
        """A `name` frame failed its E2E check (CRC, DLC, counter) since the last call: the node
        says E2E_ERROR in its own frame's STATUS, the annunciation a corrupt input must cause."""
        n = self.receivers[name].rejected
        new, self._rejected[name] = n > self._rejected.get(name, 0), n
        return new

    def timed_out(self, name: str) -> bool:
        """The E2E timeout of `name` at now_s (counted once per episode, for the status frame)."""
        return self.receivers[name].timed_out(self.now_s, not_before_s=self.resumed_s)

    def wait_frame(self, name: str, timeout_s: float, poll_s: float = 0.05) -> Frame | None:
        """Lock-step: the next accepted `name` frame, received on this thread. None if the
        landing ended first, or if no `name` frame came within `timeout_s` (a lost peer)."""
        q = self.queues[name]
        deadline = None       # read from the clock only when a frame is not there at once
        while not q:
            if landing_over(self):
                return None
            self.pump(poll_s, drain=False)
            if q:
                break
            now = time.monotonic()
            if deadline is None:
                deadline = now + timeout_s
            elif now > deadline:
                return None
        return q.popleft()

    # -- send ------------------------------------------------------------------------------------
    def send(self, name: str, signals: Mapping[str, float]) -> None:
        msg = self.codec.encoder(name).encode(signals)
        if self.tx_faults is None:
            self._send_raw(msg, name)
        else:
            for m in self.tx_faults(msg):
                self._send_raw(m, name)

    def _send_raw(self, msg: can.Message, name: str | None = None) -> None:
        try:
            self.bus.send(msg, timeout=self.send_timeout_s)
        except can.CanError:
            self.send_errors += 1   # a full queue drops this frame; counted, not fatal
            return
        # Frames that went out on the bus, by message: the recorder's log is checked against them.
        self.sent[name or self.codec.name_of(msg.arbitration_id)] += 1

    def send_status(self, message: str, node_state: int) -> None:
        self.send(message, {
            "E2E_CRC_ERRORS": sum(r.crc_errors for r in self.receivers.values()),
            "E2E_SEQ_ERRORS": sum(r.seq_errors for r in self.receivers.values()),
            "E2E_TIMEOUTS": sum(r.timeouts for r in self.receivers.values()),
            "DEADLINE_MISSES": self.lateness.misses,
            "FRAMES_LOST": sum(r.frames_lost for r in self.receivers.values()),
            "NODE_STATE": node_state,
        })

    # -- statistics and shutdown -----------------------------------------------------------------
    def freeze_memory(self) -> None:
        """Everything allocated so far (modules, the DBC, the models) leaves the garbage collector's
        view: a full collection over it takes tens of milliseconds in the UML guest, a stall that
        at real-time priority holds up every node on the CPU. Done once the node is ready, before
        its first cycle is due (it made the plant's first real-time cycle ~20 ms late).

        The encoders of the frames this node sends are built here too, not at their first send
        (each compiles its layout: a few ms that made each node's first cycle late), and each
        encodes once, unsent, with its counter untouched, so that its first frame is no colder
        than the others."""
        for message in self.codec.db.messages:
            if self.node.upper() in message.senders:
                encoder = self.codec.encoder(message.name)
                encoder.encode_raw(dict.fromkeys(encoder.signal_names, 0.0), encoder.counter)
        gc.collect()
        gc.freeze()

    def begin_cycles(self) -> None:
        """Mark the start of the node's cycle loop: CPU time and context switches are counted from here."""
        self._usage0 = (time.monotonic(), resource.getrusage(resource.RUSAGE_SELF))
        self._gc0 = [g["collections"] for g in gc.get_stats()]
        if self.profiler is not None:
            self.profiler.enable()

    def cycle_costs(self) -> dict:
        """Per cycle of the loop: wall time, CPU time and context switches (all the process's threads)."""
        if self._usage0 is None or not self.cycles_run:
            return {}
        t0, r0 = self._usage0
        r1, n = resource.getrusage(resource.RUSAGE_SELF), self.cycles_run
        return {"loop_cycles": n, "loop_wall_per_cycle_s": (time.monotonic() - t0) / n,
                "cpu_per_cycle_s": (r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime) / n,
                "voluntary_ctx_switches_per_cycle": (r1.ru_nvcsw - r0.ru_nvcsw) / n,
                "involuntary_ctx_switches_per_cycle": (r1.ru_nivcsw - r0.ru_nivcsw) / n,
                # Suspects of a stall inside the node itself: page faults, and the collector's runs
                # (gen 2 should stay 0: freeze_memory took everything before the loop out of its view).
                "page_faults": {"minor": r1.ru_minflt - r0.ru_minflt, "major": r1.ru_majflt - r0.ru_majflt},
                "gc_collections": {f"gen{i}": g["collections"] - c0
                                   for i, (g, c0) in enumerate(zip(gc.get_stats(), self._gc0))}}

    def stats(self, **extra) -> dict:
        e2e = {n: r.stats() for n, r in self.receivers.items()}
        crc = sum(r.crc_errors for r in self.receivers.values())
        seq = sum(r.seq_errors for r in self.receivers.values())
        lost = sum(r.frames_lost for r in self.receivers.values())
        return {"node": self.node, "clock": self.scn.clock.mode, "frames_sent": dict(self.sent),
                "frames_received": dict(self.received), "unknown_frames": self.unknown_frames,
                "send_errors": self.send_errors, "bus_error": repr(self.bus_error) if self.bus_error else "",
                "receive_errors": self.receive_errors,
                "crc_errors": crc, "counter_errors": seq,
                "frames_lost": lost, "e2e": e2e, "faults_injected": self._injected(),
                **self.lateness.summary(), **self.cycle_costs(), **extra}

    def _injected(self) -> int:
        return sum(p.injected for p in (self.rx_faults, self.tx_faults) if p is not None)

    def close(self) -> None:
        if self.profiler is not None:
            self.profiler.disable()
        for p in (self.rx_faults, self.tx_faults):
            if p is not None:
                p.stop()
        self.bus.shutdown()


class Stop(Exception):
    """Ends a node loop at its next receive after SIGTERM/SIGINT (`NodeLink.pump`), so the node
    reports and exits cleanly; the signal handler itself only sets a flag."""


def stop_on_signals() -> threading.Event:
    """SIGTERM and SIGINT set the returned event and nothing more: a handler that raised could
    fire inside `bus.send` or in the middle of writing the statistics."""
    stop = threading.Event()

    def on_signal(_signum, _frame):
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    return stop


def build_parser(node: str) -> argparse.ArgumentParser:
    """A node process's arguments; `build_parser(node).parse_args([])` gives the defaults (in-process runs)."""
    parser = argparse.ArgumentParser(prog=f"python -m {node}_node")
    parser.add_argument("scenario", nargs="?", default=None)
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--stats", default=None, help="write the node's statistics (JSON) here")
    parser.add_argument("--epoch", type=float, default=None,
                        help="real time: the shared schedule's origin on CLOCK_MONOTONIC (the orchestrator "
                             "gives every node the same one, so their cycles keep fixed phases)")
    parser.add_argument("--cycles", type=int, default=None,
                        help="plant: end the landing (ABORTED) after this many braking cycles, as a calibration "
                             "burst does")
    parser.add_argument("--brakes", default=None, metavar="N,N",
                        help="actuator, per-wheel channels: serve only these brakes (wheel numbers, e.g. 1,2), so "
                             "that another node or a real EMA controller serves the others; the node serving brake 1 "
                             "sends ACTUATOR_Status (default: every brake)")
    bus = parser.add_argument_group("bus", "override the scenario's can: section, e.g. a real adapter: "
                                    "--interface pcan --channel PCAN_USBBUS1 --bitrate 1000000")
    bus.add_argument("--interface", default=None, help="python-can interface (can.interface)")
    bus.add_argument("--channel", default=None, help="python-can channel (can.channel)")
    bus.add_argument("--bitrate", type=int, default=None, help="bit/s, for adapters that set it (can.bitrate_bps)")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log more: -v this project's debug records, -vv python-can's too")
    parser.add_argument("--time-scale", type=float, default=None,
                        help="real time: simulated seconds per wall second, as the orchestrator resolved it "
                             "(default: the scenario's clock.time_scale, 1.0 where that is auto)")
    parser.add_argument("--profile", default=None, metavar="FILE",
                        help="write a cProfile of the node's cycle loop (pstats format) here; it slows every "
                             "Python call, so its times are for shares, its call counts exact")
    return parser


# The plant's end at plant.max_time_s: the landing ran its whole time without stopping. That is the
# landing's result (the run's summary says "not stopped" and `abs-hil run` exits 1), not a node failure.
MAX_TIME_REACHED = "not stopped after plant.max_time_s"


def ended_as_planned(exit_reason: str) -> bool:
    """A node's loop ended the way a landing ends, so the node exits 0."""
    return exit_reason in ("stopped", "landing ended", "signal", "cycle limit") or \
        exit_reason.startswith(MAX_TIME_REACHED)


def node_main(node: str, run: Callable[[Scenario, Codec, argparse.Namespace], dict],
              argv: list[str] | None = None) -> int:
    """Parse the node's arguments, run its loop, write its statistics; one line on any error."""
    args = build_parser(node).parse_args(argv)
    configure_logging(f"{node}_node", args.verbose)
    for key, value in (("interface", args.interface), ("channel", args.channel), ("bitrate_bps", args.bitrate)):
        if value is not None:
            args.overrides.append(f"can.{key}={value}")
    args.stop = stop_on_signals()
    try:
        scn = load_scenario(args.scenario, args.overrides)
        codec = Codec.load(scn.can.dbc_path or None)
        args.affinity = set_cpu_affinity(getattr(scn.clock.cpus, node), f"clock.cpus.{node}")
        args.priority = (set_realtime_priority(scn.clock.realtime_priority) if scn.clock.mode == "realtime"
                         else "off")
        stats: dict | None
        try:
            stats = run(scn, codec, args)
        finally:
            # Off real-time priority before the statistics are written: that must not delay peers.
            drop_realtime_priority()
        stats["scheduling"] = args.priority
        stats["cpus"] = args.affinity
        code = NodeExit.OK if ended_as_planned(str(stats.get("exit_reason"))) else NodeExit.UNPLANNED_END
    except (ScenarioError, DbcError, BusError) as exc:
        print(f"{node}_node: error: {exc}", file=sys.stderr)
        return NodeExit.BAD_INPUT
    except NodeFailure as exc:
        print(f"{node}_node: error: {exc}", file=sys.stderr)
        stats, code = exc.stats, exc.exit_code
        if stats is not None:
            stats["scheduling"] = getattr(args, "priority", "off")
    if args.stats and stats is not None:
        Path(args.stats).write_text(json.dumps(stats, indent=2) + "\n")
    profiler = getattr(args, "profiler", None)
    if args.profile and profiler is not None:
        profiler.dump_stats(args.profile)
    timing = getattr(args, "timing", None)
    if args.stats and timing is not None and timing.samples:
        # Per cycle, where the late ones were: <node>_stats.json -> <node>_timing.csv
        timing.write_csv(Path(args.stats[:-len("_stats.json")] + "_timing.csv"))
    return code


class NodeFailure(Exception):
    """A node cannot go on (a peer never came up, a lock-step frame never arrived)."""
    exit_code: NodeExit = NodeExit.PEER_LOST

    def __init__(self, message: str, stats: dict | None = None, exit_code: NodeExit | None = None):
        super().__init__(message)
        self.stats = stats
        if exit_code is not None:
            self.exit_code = exit_code


class RealtimeNotHeld(NodeFailure):
    """The overrun policy `stop` ended the node: it did not keep its real-time schedule."""
    exit_code = NodeExit.REALTIME_NOT_HELD


def landing_over(link: NodeLink) -> bool:
    """The plant has announced STOPPED or ABORTED in its PLANT_SimTime frame."""
    f = link.latest.get("PLANT_SimTime")
    return f is not None and f.signals["LANDING_STATE"] in _ENDED


def respond(link: NodeLink, input_name: str, status_message: str | None, period_s: float,
            on_cycle: Callable[[Frame | None, int], None], node_state: Callable[[], int],
            hops: int, epoch_s: float | None) -> str:
    """The loop of a node that answers another's frames (the controller, the actuator).

    Until the first input frame it announces itself with INIT status frames (the plant waits
    for them). Then, per cycle k: real time, on its own deadline with the latest input;
    lock-step, once per input frame as it arrives. Ends when the plant announces the end. With
    `status_message` None it sends no status frame: an actuator node serving some of the brakes
    beside the one that sends ACTUATOR_Status.
    `hops` is this node's place in the chain after the plant (controller 1, actuator 2).
    """
    scn = link.scn
    link.freeze_memory()      # ready before the first input: its cycle then starts on time

    def announce() -> None:
        if status_message:
            link.send_status(status_message, NodeState.INIT)

    if not link.announce_until(lambda: input_name in link.first_arrival_s or landing_over(link), announce,
                               scn.clock.startup_timeout_s):
        raise NodeFailure(f"no {input_name} frame within {scn.clock.startup_timeout_s} s",
                          link.stats(exit_reason="peer lost"))
    lockstep = scn.clock.mode == "lockstep"
    clock = None
    if not lockstep:
        # Time-triggered schedule on the plant's grid (epoch + k*period, scaled): this node's
        # cycle is released `hops` response offsets after the plant's, so the chain plant ->
        # controller -> actuator -> plant closes within one period, as in lock-step (the plant
        # samples the feedback late in its cycle).
        offset = scn.clock.response_offset * period_s
        phase = hops * offset
        if epoch_s is None:   # started by hand: infer the plant's grid from the first input frame
            phase = link.run.sim_s(link.first_arrival_s.get(input_name, time.monotonic())) + offset
        clock = DeadlineClock(period_s, link.lateness, link.run, phase_s=phase, skip_missed=True,
                              limits=overrun_limits(scn), node=link.node, landing_time=lambda: link.sim_time_s)
    k = 0
    link.begin_cycles()
    while not landing_over(link):
        if lockstep:
            link.now_s = k * period_s
            frame = link.wait_frame(input_name, scn.clock.frame_timeout_s)
            if frame is None:
                if landing_over(link):
                    break
                raise NodeFailure(f"lock-step: no {input_name} frame within {scn.clock.frame_timeout_s} s",
                                  link.stats(exit_reason="peer lost"))
        else:
            assert clock is not None
            clock.wait(idle=link.idle)    # receives while it waits; E2E ages from kernel timestamps
            link.now_s, link.resumed_s = clock.sim_time_s(), clock.resumed_s
            frame = link.latest.get(input_name)
        on_cycle(frame, k)
        if k % STATUS_EVERY_CYCLES == 0 and status_message:   # None: another node sends it
            link.send_status(status_message, node_state())
        if clock is not None:
            clock.end_cycle()
        k += 1
        link.cycles_run = k
    return "landing ended"


def serve(link: NodeLink, *args, **kwargs) -> dict:
    """`respond` until the landing ends or a signal stops the node; close the link; its statistics."""
    try:
        reason = respond(link, *args, **kwargs)
    except Stop:
        reason = "signal"
    except Overrun as exc:
        link.close()
        raise RealtimeNotHeld(str(exc), link.stats(exit_reason="overrun")) from None
    finally:
        link.close()
    return link.stats(exit_reason=reason)


def overrun_limits(scn: Scenario) -> OverrunLimits:
    c = scn.clock
    return OverrunLimits(c.overrun_policy, c.max_overruns, c.max_lateness_periods)


def open_link(node: str, scn: Scenario, codec: Codec, consumes: Iterable[str], args: argparse.Namespace) -> NodeLink:
    """The node process's link, on the run clock its arguments give; node_main writes its timing."""
    link = NodeLink(node, scn, codec, consumes, run_clock=run_clock(scn, args), stop=getattr(args, "stop", None))
    args.timing = link.lateness
    if getattr(args, "profile", None):
        link.profiler = args.profiler = cProfile.Profile()
    listening = getattr(args, "listening", None)
    if listening is not None:   # a caller starting nodes on threads: this one now receives every frame
        listening.set()
    return link


def run_clock(scn: Scenario, args: argparse.Namespace) -> RunClock:
    """The node's run clock: the orchestrator's epoch and resolved time scale, or (started by
    hand) a clock from now at the scenario's scale (1.0 where the scenario says auto)."""
    scale = args.time_scale
    if scale is None:
        scale = scn.clock.time_scale if isinstance(scn.clock.time_scale, float) else 1.0
    return RunClock.start(args.epoch, scale)
