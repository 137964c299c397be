"""The run's clock and node pacing: scaled real time, absolute deadlines, overrun detection.

Simulated time is what every scenario period is written in. In real time the nodes pace on
`RunClock`: simulated seconds = (CLOCK_MONOTONIC - epoch) * time_scale, so a 1 ms frame period
at time_scale 0.1 is released every 10 ms of wall time. E2E ages and timeouts are judged on the
same clock (`RunClock.frame_time_s` turns a frame's kernel receive timestamp into simulated
time without another clock read, which costs a system call in the UML guest).

`DeadlineClock` releases cycle k at epoch + (phase + k * period) / scale, measures each cycle's
lateness (wake-up after release) and execution time, and applies the overrun policy: a node
that stays late for `max_overruns` consecutive cycles, or wakes more than
`max_lateness_periods` after a release, has not held real time. Under `stop` it raises
`Overrun`, under `continue` the first such breach is recorded and the run goes on.
"""

from __future__ import annotations

import math
import os
import statistics
import time
from dataclasses import dataclass
from typing import Callable

from abs_hil.params import ScenarioError


def linear_percentiles(samples: list[float]) -> tuple[float, float, float]:
    """(p50, p99, max) of a node's samples, interpolated linearly between order statistics (numpy's
    default percentile, to its rounding; statistics' inclusive quantiles), 0 for none."""
    if not samples:
        return 0.0, 0.0, 0.0
    if len(samples) == 1:
        return samples[0], samples[0], samples[0]
    q = statistics.quantiles(samples, n=100, method="inclusive")
    return q[49], q[98], max(samples)


@dataclass(frozen=True)
class RunClock:
    """Simulated time on the wall clock: sim = (monotonic - epoch_s) * time_scale."""
    epoch_s: float                 # CLOCK_MONOTONIC instant of simulated time 0 (the schedule's origin)
    time_scale: float = 1.0        # simulated seconds per wall second
    # CLOCK_REALTIME - CLOCK_MONOTONIC, read once: SocketCAN stamps frames on the real-time clock.
    realtime_offset_s: float = 0.0

    @classmethod
    def start(cls, epoch_s: float | None, time_scale: float) -> "RunClock":
        mono = time.monotonic()
        return cls(mono if epoch_s is None else epoch_s, time_scale, time.time() - mono)

    def sim_s(self, monotonic_s: float) -> float:
        return (monotonic_s - self.epoch_s) * self.time_scale

    def now_sim_s(self) -> float:
        return self.sim_s(time.monotonic())

    def wall_of_sim_s(self, sim_s: float) -> float:
        """The CLOCK_MONOTONIC instant at which simulated time `sim_s` is due."""
        return self.epoch_s + sim_s / self.time_scale

    def frame_time_s(self, kernel_timestamp_s: float) -> float:
        """A received frame's kernel timestamp (CLOCK_REALTIME) in simulated time."""
        return self.sim_s(kernel_timestamp_s - self.realtime_offset_s)


@dataclass(frozen=True)
class OverrunLimits:
    policy: str = "stop"               # stop | continue
    max_overruns: int = 20             # consecutive cycles whose work ended after the next release
    max_lateness_periods: float = 20.0  # a wake-up later than this many periods after its release


def set_realtime_priority(priority: int) -> str:
    """SCHED_FIFO at `priority` for the calling thread and the threads it starts afterwards (not
    for child processes: SCHED_RESET_ON_FORK), so that nothing else on this CPU delays a cycle.
    Returns what was done, for the statistics; where the OS refuses, the node runs unprivileged."""
    if priority <= 0:
        return "off"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO | os.SCHED_RESET_ON_FORK, os.sched_param(priority))
    except (AttributeError, PermissionError, OSError) as exc:
        return f"not set ({getattr(exc, 'strerror', None) or exc})"
    return f"SCHED_FIFO {priority}"


def set_cpu_affinity(cpus: tuple[int, ...], key: str, tid: int = 0) -> str:
    """Restrict thread `tid` (0: the calling one) to `cpus`, for the statistics what was done;
    a CPU this process may not use is bad input (ScenarioError naming `key`)."""
    if not cpus:
        return "any"
    if not hasattr(os, "sched_setaffinity"):
        return "not set (no sched_setaffinity on this OS)"
    check_cpus(cpus, key)
    os.sched_setaffinity(tid, set(cpus))
    return "CPUs " + ",".join(map(str, sorted(set(cpus))))


def check_cpus(cpus: tuple[int, ...], key: str) -> None:
    """Every CPU in `cpus` is one this process may run on, or ScenarioError naming `key`."""
    if not cpus or not hasattr(os, "sched_getaffinity"):
        return
    allowed = os.sched_getaffinity(0)
    missing = sorted(set(cpus) - allowed)
    if missing:
        raise ScenarioError(f"{key}: CPU {missing[0]} is not available here (available: "
                            f"{', '.join(map(str, sorted(allowed)))})")


def drop_realtime_priority() -> None:
    """Back to ordinary scheduling (for the calling thread), e.g. once a node's cycles are over."""
    try:
        if os.sched_getscheduler(0) != os.SCHED_OTHER:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    except (AttributeError, OSError):
        pass


class Overrun(Exception):
    """Real time was not held (policy `stop`); the message says which node, when and by how much."""


LATE_START_WORDS = "late for its first cycle"    # in LateStart's message: how the rig tells it apart


class LateStart(Exception):
    """A node was not waiting when its first counted cycle was released: a start-up failure, not an
    overrun (nothing of the landing had run yet); the message says which node and by how much."""


class LatenessStats:
    """Per-cycle lateness and execution time of one node, kept whole (a landing is ~20k cycles).

    Times are wall seconds; `summary` also gives lateness in simulated seconds (x time_scale).
    """

    def __init__(self) -> None:
        self.samples: list[float] = []      # lateness of each wake-up, wall s
        self.release_s: list[float] = []    # each run cycle's release, wall s after the run's epoch
        self.exec_samples: list[float] = []  # wake-up to end of the cycle's work, wall s
        self.misses = 0
        self.skipped = 0     # cycles a node skipped to catch up (counted as misses too)
        self.consecutive = 0
        self.max_consecutive = 0
        self.breach: dict | None = None     # the first time the limits were exceeded
        self.time_scale = 1.0

    def add(self, lateness_s: float) -> None:
        self.samples.append(lateness_s)

    def miss(self, n: int = 1) -> None:
        self.misses += n
        self.consecutive += n
        self.max_consecutive = max(self.max_consecutive, self.consecutive)

    def write_csv(self, path) -> None:
        """One row per cycle run: its release's wall offset in the run, lateness and execution time."""
        n = min(len(self.samples), len(self.exec_samples), len(self.release_s))
        # no numpy in a node (its import is 1.3 s of start-up in the UML guest): numpy.savetxt's %.7g
        rows = zip(self.release_s[:n], self.samples[:n], self.exec_samples[:n])
        with open(path, "w") as f:
            f.write("release_wall_s,lateness_s,exec_s\n")
            f.writelines("%.7g,%.7g,%.7g\n" % row for row in rows)

    def summary(self) -> dict:
        out = {"cycles": len(self.samples), "skipped_cycles": self.skipped, "deadline_misses": self.misses,
               "max_consecutive_misses": self.max_consecutive, "time_scale": self.time_scale,
               "realtime_breach": self.breach}
        scheduled = len(self.samples) + self.skipped
        out["miss_rate"] = self.misses / scheduled if scheduled else 0.0
        for key, samples in (("lateness", self.samples), ("exec", self.exec_samples)):
            p50, p99, mx = linear_percentiles(samples)
            out.update({f"{key}_p50_s": p50, f"{key}_p99_s": p99, f"{key}_max_s": mx})
            if key == "lateness":
                s = self.time_scale
                out.update({"lateness_sim_p50_s": p50 * s, "lateness_sim_p99_s": p99 * s,
                            "lateness_sim_max_s": mx * s})
        return out


def _idle_until(target_s: float, idle: Callable[[float], object] | None, now: float,
                done: Callable[[], bool] | None = None) -> float:
    """From `now`, sleep, or call `idle(remaining)`, until CLOCK_MONOTONIC reaches `target_s` (or,
    with `idle`, until `done()`); returns the time then. Reached late, `idle(0)` still runs once:
    what came in meanwhile is taken."""
    if idle is None:
        if now < target_s:
            time.sleep(target_s - now)
            now = time.monotonic()
        return now
    if now >= target_s:
        idle(0.0)
        return time.monotonic()
    while now < target_s:
        idle(target_s - now)
        now = time.monotonic()
        if done is not None and done():
            break
    return now


class DeadlineClock:
    """Releases cycle k at simulated time phase_s + k * period_s on the run clock; never drifts.

    Lateness is how long after its release a cycle woke. A deadline miss is a cycle whose work
    ended after the next release (`end_cycle`). Late cycles are run, not skipped, unless
    `skip_missed`: the plant's simulated time must keep pace with the clock, while the
    controller and actuator only need the current cycle (each skipped cycle is a miss).
    """

    def __init__(self, period_s: float, stats: LatenessStats, run: RunClock, phase_s: float = 0.0,
                 skip_missed: bool = False, limits: OverrunLimits | None = None, node: str = "node",
                 landing_time: Callable[[], float] | None = None):
        self.period_s = period_s
        self.wall_period_s = period_s / run.time_scale
        self.stats = stats
        stats.time_scale = run.time_scale
        self.run = run
        self.phase_s = phase_s
        self.skip_missed = skip_missed
        self.limits = limits or OverrunLimits()
        self.node = node
        self.landing_time = landing_time    # the landing's simulated time, for the overrun message
        self._start = run.wall_of_sim_s(phase_s)
        self._woke = 0.0
        self._paused = 0.0
        self.resumed_s = -math.inf     # simulated time this node last resumed after a stall
        # A grid that began before this node did: join it at its next release.
        self.k = max(0, math.ceil((time.monotonic() - self._start) / self.wall_period_s))

    def start(self, warmup_cycles: int, lead_periods: float,
              idle: Callable[[float], object] | None = None) -> None:
        """A clean start: the first counted cycle is the first release at least `lead_periods`
        periods from now; the `warmup_cycles` releases before it are waited for (and received in,
        with `idle`) as every cycle is, but not counted. A node still busy with them when the first
        counted cycle is released raises `LateStart`. Call it once the node is ready (imports done,
        bus open, memory frozen: `NodeLink.freeze_memory`), just before its loop."""
        now = time.monotonic()
        lead_s = max(lead_periods, warmup_cycles + 1.0) * self.wall_period_s
        first = max(self.k, math.ceil((now + lead_s - self._start) / self.wall_period_s - 1e-9))
        for k in range(first - warmup_cycles, first):
            now = _idle_until(self.release_s(k), idle, now)
        self.k = first
        late = time.monotonic() - self.release_s(first)
        if late > 0:
            raise LateStart(f"{self.node} node {LATE_START_WORDS}: the warm-up ended {late * 1e3:.2f} ms "
                            f"after its release ({late / self.wall_period_s:.1f} periods of "
                            f"{self.wall_period_s * 1e3:.2f} ms); a start-up failure, not an overrun: raise "
                            f"clock.start_lead_periods, or lower clock.time_scale")

    def release_s(self, k: int) -> float:
        """CLOCK_MONOTONIC instant of cycle k's release."""
        return self._start + k * self.wall_period_s

    def sim_time_s(self, k: int | None = None) -> float:
        """Simulated time of cycle k's release (default: the current cycle)."""
        return self.phase_s + (self.k if k is None else k) * self.period_s

    def wait(self, idle: Callable[[float], object] | None = None) -> float:
        """Sleep to the next release; returns the lateness of this wake-up (wall s), a stall in
        the sleep included. A node that wakes a period or more late has itself not been running:
        `resumed_s` (simulated) marks that, so it does not take its peers' silence for a fault.

        `idle(timeout_s)`, if given, is what the node does instead of sleeping (`NodeLink.pump`:
        wait on its socket and take each frame as it comes), so its receiving is done in the
        idle time before the release, not in its working time after it.
        """
        release = self.release_s(self.k)
        now = _idle_until(release, idle, time.monotonic())
        late = now - release
        self.stats.add(late)
        self.stats.release_s.append(release - self.run.epoch_s)
        self._woke = now
        self._paused = 0.0
        if late > self.limits.max_lateness_periods * self.wall_period_s:
            self._breach(f"woke {late * 1e3:.1f} ms late ({late / self.wall_period_s:.1f} periods, limit "
                         f"{self.limits.max_lateness_periods:g})", now, late)
        if late >= self.wall_period_s:
            if self.skip_missed:
                # A node that acts on the latest input gains nothing from replaying missed cycles
                # back to back: it joins the current one, and each skipped cycle counts as a miss.
                behind = int(late / self.wall_period_s)
                self.k += behind
                self.stats.skipped += behind
                self.stats.miss(behind)
            self.resumed_s = self.sim_time_s()
        return late

    def pause_until(self, fraction: float, idle: Callable[[float], object] | None = None,
                    done: Callable[[], bool] | None = None) -> None:
        """Sleep (or `idle`, as in `wait`) to `fraction` of the current period (the plant's
        feedback sample), or until `done()` says what it waits for has come; not work time."""
        start = time.monotonic()     # one clock read: a system call in the UML guest
        self._paused += max(0.0, _idle_until(self.release_s(self.k) + fraction * self.wall_period_s, idle, start,
                                             done) - start)

    def end_cycle(self) -> None:
        self.k += 1
        now = time.monotonic()
        self.stats.exec_samples.append(now - self._woke - self._paused)
        if now > self.release_s(self.k):
            self.stats.miss()
            if self.stats.consecutive >= self.limits.max_overruns:
                late = now - self.release_s(self.k)
                self._breach(f"missed {self.stats.consecutive} deadlines in a row (limit "
                             f"{self.limits.max_overruns}; now {late * 1e3:.1f} ms behind)", now, late)
        else:
            self.stats.consecutive = 0

    def _breach(self, what: str, now: float, late_s: float) -> None:
        if self.stats.breach is not None:
            return
        sim = self.landing_time() if self.landing_time else self.sim_time_s()
        wall = now - self.run.epoch_s
        self.stats.breach = {"node": self.node, "sim_time_s": sim, "wall_time_s": wall, "lateness_s": late_s,
                             "lateness_periods": late_s / self.wall_period_s, "what": what}
        if self.limits.policy == "stop":
            raise Overrun(f"real time not held: {self.node} node {what} at t_sim {sim:.3f} s, {wall:.1f} s of "
                          f"wall time into the run (time scale {self.run.time_scale:g}, period "
                          f"{self.wall_period_s * 1e3:.2f} ms of wall time); lower clock.time_scale, or "
                          f"leave it at auto on an otherwise idle machine")
