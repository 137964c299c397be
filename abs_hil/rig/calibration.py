"""The time scale of a real-time run, and the verdict on whether real time was held.

`clock.time_scale: auto` measures, before the landing, what this machine and bus can hold. It aims
for real time (1.0) and scales down only where that does not hold:

1. A short lock-step burst of the real rig (the three node processes and the recorder, on the same
   bus) gives the wall time and the CPU time of one whole cycle, plant -> controller -> actuator
   -> plant.
2. Where the rig's CPU per cycle fits this process's CPUs within one period, a burst of the
   real-time cycle itself at 1.0 (`clock.calibration_realtime_cycles`, overruns recorded, not
   fatal) decides: 1.0 is kept when every node missed at most `clock.calibration_max_miss_rate`
   of its deadlines and woke at most `clock.calibration_max_p99_lateness_periods` late at p99.
3. Otherwise the scale is the fastest at which the lock-step cycle takes at most
   `clock.calibration_utilisation` of a wall period, rounded down to two significant digits, and
   its line says why 1.0 was not kept.

The default utilisation 0.2 leaves room for what a real-time cycle costs beyond a lock-step one:
each node sleeps to its deadline and wakes on a timer, reads the clock for its schedule, and drains
its socket. Measured in the guest (2026-12-16, one boot): the nodes' CPU per cycle summed to 0.93 ms
in the lock-step burst (1.41 ms of wall time per cycle) and to 1.95 ms in the real-time landing
that followed; at 0.4 of the lock-step cycle the real-time nodes needed over half of each period
and the run did not hold real time with the host busy.
"""

from __future__ import annotations

import json
import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path

from abs_hil.config.scenario import Scenario, from_mapping
from abs_hil.exit_status import ExitStatus

log = logging.getLogger(__name__)


class CalibrationError(Exception):
    """The calibration burst did not run; the message says why (and the exit code is the burst's)."""

    def __init__(self, message: str, exit_code: int = ExitStatus.BAD_INPUT):
        super().__init__(message)
        self.exit_code = exit_code


@dataclass(frozen=True)
class TimeScale:
    value: float       # simulated seconds per wall second
    source: str        # "auto", "set" or "lockstep"
    line: str          # what was picked and why, for the user and summary.json


def resolve_time_scale(scn: Scenario, work_dir: Path) -> TimeScale:
    """The scenario's time scale: lock-step needs none, a number is taken, auto is measured."""
    if scn.clock.mode != "realtime":
        return TimeScale(1.0, "lockstep", "lock-step: nodes pace on each other's frames, not on a clock")
    if not isinstance(scn.clock.time_scale, str):
        v = float(scn.clock.time_scale)
        return TimeScale(v, "set", f"time scale {v:g} (set by clock.time_scale)")
    ts = calibrate(scn, work_dir)
    log.info("%s", ts.line)
    return ts


def calibrate(scn: Scenario, work_dir: Path) -> TimeScale:
    c = scn.clock
    period = scn.plant.frame_period_s
    # Exit 6 (the recorder lost frames) is a measurement too: the burst measures the nodes' cycle,
    # and the scale it picks leaves the recorder 1 / calibration_utilisation times the time (seen
    # over udp_multicast on a loaded host: 45 frames lost, the whole calibration failed).
    _, lock = _burst(scn, work_dir / "lockstep", ["clock.mode=lockstep"], c.calibration_cycles,
                     TimeScale(1.0, "lockstep", "calibration"),
                     accept=(ExitStatus.OK, ExitStatus.RESULT_FAILED, ExitStatus.RECORDER_LOST_FRAMES))
    plant = lock["plant"]
    try:
        cycles, wall_s = int(plant["loop_cycles"]), float(plant["loop_wall_per_cycle_s"]) * int(plant["loop_cycles"])
    except (ValueError, KeyError) as exc:
        raise CalibrationError(f"time scale auto: the calibration burst left no plant statistics ({exc}); "
                               f"see {work_dir}, or set clock.time_scale to a number") from None
    if cycles < c.calibration_cycles // 2 or wall_s <= 0:
        raise CalibrationError(f"time scale auto: the calibration burst ran {cycles} of {c.calibration_cycles} "
                               f"cycles; see {work_dir}, or set clock.time_scale to a number")
    scaled = pick_scale(wall_s / cycles, period, c.calibration_utilisation, cycles)
    if scaled.value >= 1.0 or c.calibration_realtime_cycles == 0:
        return scaled
    cpu_s = sum(float(st.get("cpu_per_cycle_s") or 0.0) for st in lock.values())
    cpus = len(os.sched_getaffinity(0))
    n = c.calibration_realtime_cycles

    def fits(value: float, margin: float = 1.0) -> bool:   # the rig's CPU per cycle within the CPUs' wall period
        return margin * cpu_s <= cpus * period / value
    if not fits(1.0):
        why_one = (f"1.0 not tried: the rig's CPU per lock-step cycle, {cpu_s * 1e3:.2f} ms, exceeds {cpus} "
                   f"CPU{'s' if cpus > 1 else ''} x the {period * 1e3:g} ms period")
    else:
        held, what = _realtime_burst(scn, work_dir / "realtime", 1.0)
        if held:
            return TimeScale(1.0, "auto", f"time scale 1.0 (auto): real time, held in a {n}-cycle burst at 1.0 "
                                          f"({what})")
        why_one = f"1.0 not kept: {what}" + ("" if what.startswith("start-up failure") else
                                             f" in a {n}-cycle burst at 1.0")
    # Between 1.0 and the lock-step-sized scale: a real-time burst at each of a few, the first that
    # holds, where twice the lock-step CPU fits (a real-time cycle costs about that: 2.1x in the UML
    # guest, which so never spends a burst on a scale it cannot hold)
    tried: list[str] = []
    for value in (v for v in c.calibration_scales if v > scaled.value and fits(v, margin=2.0)):
        held, what = _realtime_burst(scn, work_dir / f"realtime-{value:g}", value)
        if held:
            return TimeScale(value, "auto", f"time scale {value:g} (auto): held in a {n}-cycle burst at {value:g} "
                                            f"({what}); {why_one}" + "".join(f"; nor {t}" for t in tried))
        tried.append(f"{value:g}: {what}")
    return _why_not_one(scaled, why_one + "".join(f"; nor {t}" for t in tried))


def _realtime_burst(scn: Scenario, work_dir: Path, value: float) -> tuple[bool, str]:
    """A real-time burst at time scale `value` (policy continue): whether it held within the bounds,
    and the figures, or the first reason, that say so."""
    c = scn.clock
    burst, real = _burst(scn, work_dir, ["clock.mode=realtime", "clock.overrun_policy=continue"],
                         c.calibration_realtime_cycles, TimeScale(value, "set", f"calibration at {value:g}"),
                         accept=(ExitStatus.OK, ExitStatus.RESULT_FAILED, ExitStatus.RECORDER_LOST_FRAMES,
                                 ExitStatus.LATE_START))
    if burst["reason"].startswith("start-up failure"):
        return False, burst["reason"]
    held, what = realtime_burst_verdict(real, scn.plant.frame_period_s / value, c.calibration_max_miss_rate,
                                        c.calibration_max_p99_lateness_periods)
    lost = int(burst.get("recorder_lost_frames") or 0)
    if lost:        # exit 6: the recorder did not keep up, so the log would be incomplete
        held, what = False, f"the recorder lost {lost} frames{'; ' + what if not held else ''}"
    return held, what


def _burst(scn: Scenario, work_dir: Path, sets: list[str], cycles: int, time_scale: TimeScale,
           accept: tuple[int, ...] = (ExitStatus.OK, ExitStatus.RESULT_FAILED)) -> tuple[dict, dict[str, dict]]:
    """Land the whole rig for `cycles` plant cycles (ended ABORTED by design): the run's summary and
    each node's statistics. `accept`: the exit codes that are a measurement (1: the burst ends
    ABORTED by design), not a failure."""
    from abs_hil.rig.orchestrator import NODES, run_rig  # the same launch, bus and recorder as the landing

    probe = from_mapping(scn.as_dict(), [*sets, "faults=[]", "can.log_formats=[log]"])
    work_dir.mkdir(parents=True, exist_ok=True)
    summary, code = run_rig(probe, work_dir, progress=False, time_scale=time_scale,
                            node_args={"plant": ["--cycles", str(cycles)]})
    if code not in accept:
        raise CalibrationError(f"time scale auto: calibration burst failed: {summary['reason']} (see {work_dir})",
                               code)
    try:
        return summary, {n: json.loads((work_dir / f"{n}_stats.json").read_text()) for n in NODES}
    except (OSError, ValueError) as exc:
        raise CalibrationError(f"time scale auto: the calibration burst left no node statistics ({exc}); "
                               f"see {work_dir}, or set clock.time_scale to a number") from None


def realtime_burst_verdict(nodes: dict[str, dict], period_s: float, max_miss_rate: float,
                           max_p99_lateness_periods: float) -> tuple[bool, str]:
    """Whether a real-time burst held within the bounds, and the figures that say so (the worst
    excess over a bound when it did not). `period_s`: the wall period (the simulated one / scale).
    The plant's releases that found the last cycle's answer not yet come (`late_feedback_cycles`, at
    clock.plant_feedback latest) count against the same share as a missed deadline: either way the
    plant integrated on a torque a cycle older than sim's loop, and the landing is no longer sim's."""
    worst = []
    late_share = 0.0
    for n, st in sorted(nodes.items()):
        miss, p99 = float(st.get("miss_rate") or 0.0), float(st.get("lateness_p99_s") or 0.0)
        if miss > max_miss_rate:
            worst.append((miss / max_miss_rate, f"the {n} node missed {miss * 100:.2g} % of its deadlines "
                                                f"(limit {max_miss_rate * 100:.2g} %)"))
        late = float(st.get("late_feedback_cycles") or 0) / max(1, int(st.get("cycles") or 0))
        late_share = max(late_share, late)
        if late > max_miss_rate:
            worst.append((late / max_miss_rate, f"the {n} node's feedback came after its release at {late * 100:.2g} "
                                                f"% of its cycles (limit {max_miss_rate * 100:.2g} %)"))
        if p99 > max_p99_lateness_periods * period_s:
            worst.append((p99 / (max_p99_lateness_periods * period_s),
                          f"the {n} node woke {p99 * 1e6:.0f} us late at p99 (limit "
                          f"{max_p99_lateness_periods * period_s * 1e6:.0f} us)"))
    if worst:     # the worst excess first, and how many more there were: one readable line
        worst.sort(key=lambda w: -w[0])
        more = f" (and {len(worst) - 1} more over a limit)" if len(worst) > 1 else ""
        return False, worst[0][1] + more
    misses = max(float(st.get("miss_rate") or 0.0) for st in nodes.values())
    p99 = max(float(st.get("lateness_p99_s") or 0.0) for st in nodes.values())
    stale = f", late feedback at {late_share * 100:.2g} % of the plant's cycles" if late_share else ""
    return True, f"misses at most {misses * 100:.2g} % per node, p99 lateness at most {p99 * 1e6:.0f} us{stale}"


def _why_not_one(scaled: TimeScale, why: str) -> TimeScale:
    return TimeScale(scaled.value, scaled.source, f"{scaled.line}; {why}")


def pick_scale(cycle_wall_s: float, period_s: float, utilisation: float, cycles: int) -> TimeScale:
    """The fastest scale (<= 1) at which one rig cycle takes `utilisation` of a wall period."""
    raw = min(1.0, utilisation * period_s / cycle_wall_s)
    digits = 10.0 ** (math.floor(math.log10(raw)) - 1)
    value = round(math.floor(raw / digits + 1e-9) * digits, 12)
    share = cycle_wall_s * value / period_s
    return TimeScale(value, "auto",
                     f"time scale {value:g} (auto): one lock-step cycle of the rig took {cycle_wall_s * 1e3:.2f} ms "
                     f"of wall time for a {period_s * 1e3:g} ms period ({cycles} cycles measured), so at {value:g} "
                     f"it fills {share:.0%} of each wall period (clock.calibration_utilisation "
                     f"{utilisation:g})")


# late_feedback_cycles: the plant's only (plant_node/__main__.py), at clock.plant_feedback latest
BREACH_KEYS = ("cycles", "deadline_misses", "skipped_cycles", "max_consecutive_misses", "miss_rate",
               "lateness_sim_p99_s", "lateness_sim_max_s", "lateness_p99_s", "lateness_max_s", "exec_p99_s",
               "late_feedback_cycles")


def fault_reactions(nodes: dict[str, dict], ramp_cycles_allowed: float) -> str:
    """The fail-safe reactions that change the braking, if any: any controller FAILSAFE sample (it
    caps the torque at once), or an actuator safe ramp longer than `ramp_cycles_allowed` (a ramp of
    a few cycles moves the torque by tens of N*m: the mark of a peer a few periods late, which the
    rig's jitter in the guest produces, not of a lost controller)."""
    parts = []
    for n, st in sorted(nodes.items()):
        if st.get("samples_by_mode", {}).get("FAILSAFE"):
            parts.append(f"{n} FAILSAFE {st['samples_by_mode']['FAILSAFE']} samples")
        if (st.get("safe_ramp_cycles") or 0) > ramp_cycles_allowed:
            parts.append(f"{n} safe ramp {st['safe_ramp_cycles']} cycles")
    return ", ".join(parts)


def realtime_verdict(scn: Scenario, nodes: dict[str, dict], time_scale: TimeScale | None) -> dict:
    """summary.json's real-time keys: held or not, the scale and why, and overruns per node."""
    if scn.clock.mode != "realtime":
        return {"realtime_held": None, "time_scale": None,
                "time_scale_reason": time_scale.line if time_scale else "lock-step", "overruns": {}}
    breaches = sorted((st["realtime_breach"] for st in nodes.values() if st.get("realtime_breach")),
                      key=lambda b: b["wall_time_s"])   # the first one is the cause, the rest may follow
    if not breaches and not scn.faults:
        reaction = fault_reactions(nodes, scn.e2e.timeout_cycles)
        if reaction:
            # No fault was injected, yet a node reacted as to one: a peer's frames stopped for
            # longer than its timeout while the reacting node itself ran on time. That is a node
            # stalled alone, under the lateness limit but not under its peers' timeouts.
            late = max(nodes, key=lambda n: nodes[n].get("lateness_max_s") or 0.0)
            st = nodes[late]
            periods = (st.get("lateness_max_s") or 0.0) * st.get("time_scale", 1.0) / scn.plant.frame_period_s
            breaches = [{"node": late, "sim_time_s": None, "wall_time_s": None,
                         "lateness_s": st.get("lateness_max_s"), "lateness_periods": periods,
                         "what": f"stalled its peers into fault reactions without a fault ({reaction}; its longest "
                                 f"lateness {(st.get('lateness_max_s') or 0.0) * 1e3:.1f} ms, {periods:.1f} periods)"}]
    return {"realtime_held": not breaches,
            "time_scale": time_scale.value if time_scale else None,
            "time_scale_reason": time_scale.line if time_scale else "",
            "realtime_breach": breaches[0] if breaches else None,
            "overruns": {n: {k: st.get(k) for k in BREACH_KEYS} for n, st in nodes.items()}}
