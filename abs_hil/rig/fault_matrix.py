"""`abs-hil faults`: the fault-injection matrix over the bus with ABLF, and its table.

Each row lands the same scenario in real time with one fault (abs_hil/node/inject.py) and is judged
from its decoded bus log against the fault-free run: detected (by which check, how long after
onset), fail-safe engaged (node statistics) and annunciated (on the bus), stopped, distance,
peak slip, deep slip, frames lost or rejected, and the mean deceleration that every single failure
must keep (14 CFR 25.735(b)(1)).

The wheel-speed sensor rows also land in one process (`land_sensor_fault`, the sensor fault applied
to what the controller reads), so that their pass criteria can be checked without a bus.
"""

from __future__ import annotations

import json
import logging
import random
import re
from pathlib import Path
from typing import Callable

import numpy as np

from abs_hil.analysis.efficiency import efficiency_class
from abs_hil.analysis.runfolder import write_json
from abs_hil.analysis.single_failure import (
    SINGLE_FAILURE_DECEL_SHARE,
    deceleration_share,
    meets_single_failure_criterion,
    stop_mean_deceleration_mps2,
)
from abs_hil.analysis.stamp import stamp, stamp_line
from abs_hil.analysis.summary import summarize
from abs_hil.analysis.trace import read_trace_csv
from abs_hil.config.scenario import Scenario, from_mapping
from abs_hil.rig.calibration import resolve_time_scale
from abs_hil.rig.orchestrator import run_rig, stop_signals
from abs_hil.rig.sim import run_landing

log = logging.getLogger(__name__)

ONSET_S = 5.0        # every fault starts here (mid-braking, about 53 m/s)
WINDOW_S = 1.0       # faults with an end last this long
FAILSAFE_EVENTS = ("controller FAILSAFE", "actuator REF_TIMEOUT_SAFE_RAMP", "plant FEEDBACK_TIMEOUT_HOLD",
                   "controller LOCKED_WHEEL_RELEASE")
DEEP_ANNUNCIATION_S = 0.2
STUCK_AT_RADPS = 133.0   # about the paper wheel's speed at the onset (V = 53 m/s at slip 0.25): held there


# The rows of one wheel's failure: a channel and a brake per wheel (the per-wheel frames, docs/bus.md).
# The paper's aircraft is symmetric, so its fault-free landing is the single channel's (tests/test_channels.py).
EACH_WHEEL = ["controller.channels=individual"]
# The rows of the inertial reference's failure: the reference from it (controller.reference_speed inertial,
# whose fault-free landing is within 0.2 % of the measured one in distance: docs/reference-speed.md)
INERTIAL = ["controller.reference_speed=inertial"]


def matrix(period_s: float) -> list[tuple[str, str, list[dict], list[str]]]:
    """(row name, acceptance class, faults, scenario --set lines) for every row; times in simulated seconds."""
    on, off = ONSET_S, ONSET_S + WINDOW_S
    speeds = {"node": "controller", "path": "rx", "message": "PLANT_Speeds", "start_s": on}
    wheel_1 = {"node": "plant", "path": "tx", "message": "PLANT_WheelSpeeds", "signal": "WHEEL_SPEED_1", "start_s": on}
    rows = [
        ("speed frames lost 1 %", "within3", [{"kind": "loss", "rate": 0.01, **speeds}]),
        ("speed frames lost 10 %", "within3", [{"kind": "loss", "rate": 0.10, **speeds}]),
        ("speed frames lost in bursts (10 of 100)", "stops", [{"kind": "burst_loss", "burst_frames": 10,
                                                             "burst_every_frames": 100, **speeds}]),
        ("speed frames lost totally for 1 s", "stops", [{"kind": "loss", "rate": 1.0, **speeds, "end_s": off}]),
        ("speed frames delayed 1 period", "within3", [{"kind": "delay", "delay_s": period_s, **speeds}]),
        ("speed frames delayed 2 periods", "within3", [{"kind": "delay", "delay_s": 2 * period_s, **speeds}]),
        ("speed frames jitter 0..2 periods", "within3", [{"kind": "jitter", "delay_s": period_s, **speeds}]),
        ("speed frames duplicated", "within3", [{"kind": "duplicate", **speeds}]),
        ("speed frames reordered (pairs swapped)", "within3", [{"kind": "reorder", **speeds}]),
        ("feedback payload corrupted, bad CRC, 1 s", "stops", [{"kind": "corrupt_crc", "node": "plant", "path": "rx",
                                                               "message": "ACTUATOR_Feedback", "start_s": on,
                                                               "end_s": off}]),
        ("speed payload corrupted, valid CRC, 1 s", "stops", [{"kind": "corrupt_data", **speeds, "end_s": off}]),
        ("torque reference with wrong DLC, 1 s", "stops", [{"kind": "wrong_dlc", "node": "actuator", "path": "rx",
                                                            "message": "CONTROLLER_TorqueRef", "start_s": on,
                                                            "end_s": off}]),
        ("babbling node (cangen, ids 0x000 and 0x7FF), 1 s", "stops", [{"kind": "babble", "start_s": on,
                                                                        "end_s": off}]),
        ("controller killed, restarted after 1 s", "kill", [{"kind": "kill", "node": "controller", "start_s": on,
                                                             "end_s": off}]),
        ("actuator killed, restarted after 1 s", "stops", [{"kind": "kill", "node": "actuator", "start_s": on,
                                                            "end_s": off}]),
        ("wheel-speed sensor stuck at 0 for 1 s", "stops", [{"kind": "stuck_sensor", "node": "plant", "path": "tx",
                                                             "message": "PLANT_Speeds", "signal": "WHEEL_SPEED",
                                                             "value": 0.0, "start_s": on, "end_s": off}]),
        ("wheel-speed sensor stuck at its value", "stops", [{"kind": "stuck_sensor", "node": "plant", "path": "tx",
                                                            "message": "PLANT_Speeds", "signal": "WHEEL_SPEED",
                                                            "value": STUCK_AT_RADPS, "start_s": on}]),
        ("wheel-speed sensor noisy (sd 1 rad/s)", "stops", [{"kind": "noisy_sensor", "node": "plant", "path": "tx",
                                                             "message": "PLANT_Speeds", "signal": "WHEEL_SPEED",
                                                             "value": 1.0, "start_s": on}]),
    ]
    each = [
        # one wheel of a pair (1-3): 14 CFR 25.735(e)'s single failure on a brake system with a channel per wheel
        ("wheel 1's speed sensor stuck at its value, a channel per wheel", "stops",
         [{"kind": "stuck_sensor", **wheel_1, "value": STUCK_AT_RADPS}]),
        ("wheel 1's speed sensor noisy (sd 1 rad/s), a channel per wheel", "stops",
         [{"kind": "noisy_sensor", **wheel_1, "value": 1.0}]),
        # the brake's torque (what the plant applies, as its actuator reports it) gone: a brake that stops
        # responding; nothing in the rig compares a brake's torque with its command, so no check can see it
        ("brake 2 stops responding (no torque), a channel per wheel", "stops",
         [{"kind": "stuck_sensor", "node": "actuator", "path": "tx", "message": "ACTUATOR_Feedback_2",
           "signal": "TORQUE_MEAS", "value": 0.0, "start_s": on}]),
    ]
    # PLANT_Inertial lost for good at the controller: declared failed after controller.inertial_timeout_s;
    # the single channel's antiskid goes inoperative (REFERENCE_FAILED, MODE FAILSAFE), channels per wheel
    # revert to the wheels' reference (A320: the highest wheel speed, its fall capped; NODE_STATE DEGRADED)
    lost = {"kind": "loss", "rate": 1.0, "node": "controller", "path": "rx", "message": "PLANT_Inertial", "start_s": on}
    inertial = [("inertial reference lost (PLANT_Inertial), one channel", "stops", [lost], INERTIAL),
                ("inertial reference lost (PLANT_Inertial), a channel per wheel", "stops", [lost],
                 INERTIAL + EACH_WHEEL)]
    return [(n, k, f, []) for n, k, f in rows] + [(n, k, f, EACH_WHEEL) for n, k, f in each] + inertial


def event_kind(what: str) -> str:
    """An annunciation without the wheel it names ("controller SENSOR_FAILED wheel 1" -> "controller
    SENSOR_FAILED"): with a channel per wheel each wheel annunciates its own (abs_hil/analysis/buslog.py)."""
    return re.sub(r" wheel \d+$", "", what)


def mean_deceleration_mps2(summary: dict) -> float:
    """The mean deceleration of the landing roll (abs_hil/analysis/single_failure.py)."""
    return stop_mean_deceleration_mps2(summary)


def keeps_single_failure_decel(summary: dict, base: dict) -> tuple[float, bool]:
    """(the mean deceleration as a share of the fault-free one, whether it is at least 25.735(b)(1)'s 50 %)."""
    return deceleration_share(summary, base), meets_single_failure_criterion(summary, base)


# What a node does when an input stops coming (abs_hil/analysis/buslog.py ANNUNCIATED), by node.
TIMEOUT_REACTIONS = {"controller": ("controller SPEED_TIMEOUT", "controller FAILSAFE"),
                     "actuator": ("actuator REF_TIMEOUT_SAFE_RAMP",),
                     "plant": ("plant FEEDBACK_TIMEOUT_HOLD",)}
# Who receives what a sensor fault on the plant's transmit path hits.
SENSOR_READER = "controller"


def must_annunciate(fault: dict) -> tuple[str, ...]:
    """The annunciations that `fault` itself must cause: a row's detection is credited to these
    alone, not to whatever comes first after the onset (a host stall's E2E timeout, say).
    Empty where no check can see the fault: a constant delay keeps the counter sequence and
    stays under the E2E timeout, and the kernel filter keeps a babbler's ids from every node."""
    kind = fault["kind"]
    node = fault.get("node", "controller")
    e2e = lambda *what: tuple(f"{node} {w}" for w in what)     # noqa: E731
    if fault.get("message") == "PLANT_Inertial":       # not a timeout of the speeds: the reference's reversion
        return ("controller DEGRADED", "controller REFERENCE_FAILED")
    if kind in ("loss", "burst_loss"):
        return e2e("E2E_ERROR", "E2E_SEQ_ERRORS", "FRAMES_LOST", "E2E_TIMEOUTS") + TIMEOUT_REACTIONS[node]
    if kind in ("jitter", "duplicate", "reorder"):
        return e2e("E2E_ERROR", "E2E_SEQ_ERRORS", "FRAMES_LOST")
    if kind in ("corrupt_crc", "wrong_dlc"):
        return e2e("E2E_ERROR", "E2E_CRC_ERRORS", "E2E_TIMEOUTS") + TIMEOUT_REACTIONS[node]
    if kind in ("stuck_sensor", "noisy_sensor") and node != "plant":
        return ()         # a brake's own measurement: nothing compares it with the command
    if kind in ("corrupt_data", "stuck_sensor", "noisy_sensor"):   # only the law's plausibility checks
        reader = node if kind == "corrupt_data" else SENSOR_READER
        signal = fault.get("signal", "WHEEL_SPEED")
        wheel = f" wheel {signal.rpartition('_')[2]}" if signal.startswith("WHEEL_SPEED_") else ""
        return tuple(f"{reader} {w}{wheel}" for w in ("SPEED_IMPLAUSIBLE", "SENSOR_FAILED", "LOCKED_WHEEL_RELEASE",
                                                        "FAILSAFE"))
    if kind == "kill":     # the killed node's peer times out on its frames
        peer = {"controller": "actuator", "actuator": "plant"}[node]
        return (f"{peer} E2E_TIMEOUTS",) + TIMEOUT_REACTIONS[peer]
    return ()             # delay, babble


def deep_episodes(t: np.ndarray, slip: np.ndarray, k_c: float) -> list[tuple[float, float]]:
    """(start, end) of each run of samples above k_c."""
    out, start = [], None
    for ti, deep in zip(t, slip > k_c):
        if deep and start is None:
            start = ti
        elif not deep and start is not None:
            out.append((start, ti))
            start = None
    if start is not None:
        out.append((start, float(t[-1])))
    return out


def judge(name: str, kind: str, faults: list[dict], run_dir: Path, summary: dict, base: dict,
          period_s: float) -> dict:
    stats = json.loads((run_dir / "stats.json").read_text())
    onset = min(f["start_s"] for f in faults)
    # Bus faults start when the orchestrator sees the plant's time pass start_s: use that instant.
    started = [t for t, what in summary.get("bus_faults", []) if not what.startswith("end")]
    if started and all(f["kind"] in ("kill", "babble") for f in faults):
        onset = min(started)
    events = [e for e in summary.get("events", []) if e["time_s"] >= onset - 1e-9]
    expected = tuple(dict.fromkeys(w for f in faults for w in must_annunciate(f)))
    first = next((e for e in events if e["what"] in expected), None)
    other = next((e for e in events if e["what"] not in expected), None)
    nodes = stats["nodes"].values()
    engaged = any(n.get("samples_by_mode", {}).get("FAILSAFE", 0) or n.get("safe_ramp_cycles", 0) or
                  n.get("feedback_hold_cycles", 0) or n.get("samples_by_status", {}).get("LOCKED_WHEEL_RELEASE", 0)
                  for n in nodes)
    annunciated = any(event_kind(e["what"]) in FAILSAFE_EVENTS for e in events)
    trace = read_trace_csv(run_dir / "trace.csv")
    after = trace["time_s"] >= 1.0
    k_c = summary["k_c"]
    long_deep = [(a, b) for a, b in deep_episodes(trace["time_s"][after], trace["slip"][after], k_c)
                 if b - a > DEEP_ANNUNCIATION_S]
    all_events = summary.get("events", [])
    # SENSOR_FAILED and REFERENCE_FAILED are latched: from the first frame each stands on the bus in every
    # torque reference, the antiskid-inoperative annunciation, so a deep slip after it (a degraded brake
    # can lock the wheel) is annunciated.
    failed_at = next((e["time_s"] for e in all_events if event_kind(e["what"]) in
                      (f"{SENSOR_READER} SENSOR_FAILED", f"{SENSOR_READER} REFERENCE_FAILED")), None)
    deep_ok = all(any(a - DEEP_ANNUNCIATION_S <= e["time_s"] <= b for e in all_events)
                  or (failed_at is not None and failed_at <= a) for a, b in long_deep)
    rejected = sum(n["crc_errors"] + n["counter_errors"] for n in nodes)
    lost = sum(n["frames_lost"] for n in nodes)
    dist = summary["stop_distance_m"]
    change = dist / base["stop_distance_m"] - 1.0
    latency = first["time_s"] - onset if first else None
    decel_share, decel_ok = keeps_single_failure_decel(summary, base)
    ok = summary["stopped"] and deep_ok and decel_ok
    if kind == "within3":
        ok = ok and abs(change) <= 0.03
    if kind == "kill":
        ok = ok and latency is not None and latency <= 5 * period_s + 1e-9
    return {
        "fault": name, "faults": faults, "detected": first is not None, "must_annunciate": list(expected),
        "detected_by": first["what"] if first else "", "detection_latency_s": latency,
        "first_other_annunciation": ({"what": other["what"], "after_s": other["time_s"] - onset} if other else None),
        "failsafe_engaged": bool(engaged), "annunciated": annunciated, "stopped": summary["stopped"],
        "stop_time_s": summary["stop_time_s"], "stop_distance_m": dist, "distance_change": change,
        "mean_decel_mps2": mean_deceleration_mps2(summary), "mean_decel_share": decel_share,
        "meets_single_failure_criterion": decel_ok,
        "antiskid_efficiency_torque": summary.get("antiskid_efficiency_torque"),
        "antiskid_efficiency_slip": summary.get("antiskid_efficiency_slip"),
        "peak_slip_after_1s": summary["max_slip_after_1s"], "deep_slip_s": summary["time_in_region_s"]["deep"],
        "deep_over_200ms_annunciated": deep_ok, "frames_lost": lost, "frames_rejected": rejected,
        "acceptance": kind, "pass": bool(ok), "run_dir": str(run_dir),
    }


def with_faults(scn: Scenario, faults: list[dict], sets: list[str] | None = None) -> Scenario:
    """`scn` with these faults (and a row's --set lines), through the scenario loader: every range and
    choice is checked."""
    return from_mapping({**scn.as_dict(), "faults": faults}, sets or [])


def selected_rows(period_s: float, only: list[str] | None = None,
                  shard: tuple[int, int] = (1, 1)) -> list[tuple[int, tuple[str, str, list[dict], list[str]]]]:
    """(number, row) of the matrix's rows that run: those whose name contains a text of `only` (None:
    every row), and of those, shard (k, n)'s share: every n-th from its k-th, so that n guests side by
    side each land about as many long rows."""
    k, n = shard
    picked = [(i, row) for i, row in enumerate(matrix(period_s), start=1) if not only or any(o in row[0] for o in only)]
    return picked[k - 1::n]


def run_fault_matrix(scn: Scenario, out_dir: Path, only: list[str] | None = None,
                     shard: tuple[int, int] = (1, 1)) -> dict:
    scn = from_mapping(scn.as_dict(), ["controller.type=ablf", "clock.mode=realtime", "faults=[]"])
    period = scn.plant.frame_period_s
    picked = selected_rows(period, only, shard)
    with stop_signals() as caught:    # a signal ends the row under way, and no other starts
        # one time scale for every row, measured on the costliest cycle among the rows that will run: every
        # row's --set lines at once (a brake per wheel: four actuator models once the commands part; the
        # inertial reference: one frame more)
        sets = list(dict.fromkeys(line for _, (_, _, _, row_sets) in picked for line in row_sets))
        scale = resolve_time_scale(with_faults(scn, [], sets), out_dir / "calibration")
        base_summary, _ = run_rig(scn, _mkdir(out_dir / "00-fault-free"), progress=False, time_scale=scale)
        rows = []
        for i, (name, kind, faults, sets) in picked:
            if caught:
                break
            run_dir = _mkdir(out_dir / f"{i:02d}-{faults[0]['kind']}")
            summary, _ = run_rig(with_faults(scn, faults, sets), run_dir, progress=False, time_scale=scale)
            row = {**judge(name, kind, faults, run_dir, summary, base_summary, period), "row": i}
            rows.append(row)
            log.info("%s  %s: %s", "pass" if row["pass"] else "FAIL", name, ", ".join(_cells(row)[1:-1]))
    result = {"scenario": scn.name, "frame_period_s": period, "onset_s": ONSET_S, "stamp": stamp(),
              "time_scale": scale.value, "time_scale_reason": scale.line,
              "fault_free": {**{k: base_summary[k] for k in ("stopped", "stop_time_s", "stop_distance_m",
                                                             "max_slip_after_1s")},
                             "mean_decel_mps2": mean_deceleration_mps2(base_summary),
                             **{k: base_summary.get(k) for k in ("antiskid_efficiency_torque",
                                                                 "antiskid_efficiency_slip")}},
              "fault_free_events": len(base_summary.get("events", [])),
              "rows": rows, "interrupted": caught[0] if caught else "",
              "all_pass": not caught and all(r["pass"] for r in rows)}
    if shard != (1, 1):
        result["shard"] = list(shard)
    write_matrix(out_dir, result)
    return result


def write_matrix(out_dir: Path, result: dict) -> str:
    """faults.json and faults.md of a matrix (a run's or the shards' merge) into `out_dir`: the table."""
    table = markdown(result)
    write_json(out_dir / "faults.json", result)
    (out_dir / "faults.md").write_text(table)
    return table


def merge_fault_matrices(parts: list[dict]) -> dict:
    """One matrix from the shards' (`run_fault_matrix(..., shard=(k, n))`, side by side in guests of
    their own): their rows in matrix order, each judged against its own shard's fault-free landing at
    its own shard's time scale, which the result keeps per shard (`shards`). Shards of different
    commits or scenarios are refused."""
    if not parts:
        raise ValueError("no shard to merge")
    first = parts[0]
    for p in parts[1:]:
        for key in ("scenario", "frame_period_s", "onset_s"):
            if p[key] != first[key]:
                raise ValueError(f"the shards differ in {key}: {first[key]} and {p[key]}")
        if p["stamp"]["commit"] != first["stamp"]["commit"]:
            raise ValueError(f"the shards ran at different commits: {first['stamp']['commit']} and "
                             f"{p['stamp']['commit']}")
    shards = [{k: p.get(k) for k in ("shard", "stamp", "time_scale", "time_scale_reason", "fault_free",
                                     "fault_free_events", "interrupted")} for p in parts]
    rows = sorted((r for p in parts for r in p["rows"]), key=lambda r: r.get("row", 0))
    return {**{k: first[k] for k in ("scenario", "frame_period_s", "onset_s", "stamp", "time_scale",
                                     "time_scale_reason", "fault_free", "fault_free_events")},
            "shards": shards, "rows": rows,
            "interrupted": "; ".join(p["interrupted"] for p in parts if p["interrupted"]),
            "all_pass": all(p["all_pass"] for p in parts)}


def sensor_fault(faults: list[dict]) -> Callable[[float, float, float], tuple[float, float]]:
    """What the controller reads under these wheel-speed sensor faults, in one process: (t, V, w) ->
    (V, w) as inject.py changes WHEEL_SPEED (stuck at `value`, or plus Gaussian noise of sd `value`
    from the fault's own seeded stream), never below 0, which the DBC cannot carry."""
    for f in faults:
        if f["kind"] not in ("stuck_sensor", "noisy_sensor") or not f.get("signal", "WHEEL_SPEED").startswith(
                "WHEEL_SPEED"):
            raise ValueError(f"{f['kind']}: only wheel-speed sensor faults land in one process")
    rngs = [random.Random(f.get("seed", 1)) for f in faults]

    def sensed(t: float, v: float, w: float) -> tuple[float, float]:
        for f, rng in zip(faults, rngs):
            if f["start_s"] <= t < f.get("end_s", 1e9):
                w = f["value"] if f["kind"] == "stuck_sensor" else max(0.0, w + rng.gauss(0.0, f["value"]))
        return v, w
    return sensed


def land_sensor_fault(scn: Scenario, faults: list[dict]) -> dict:
    """The landing of `scn` in one process with these wheel-speed sensor faults: its summary. A fault on
    WHEEL_SPEED_N (a channel per wheel) hits wheel N's sensor alone."""
    wheels = sorted({int(f["signal"].rpartition("_")[2]) for f in faults
                     if f.get("signal", "").startswith("WHEEL_SPEED_")})
    landing = run_landing(scn, sensed=sensor_fault(faults), sensed_wheels=wheels or None)
    return summarize(landing.trace, scn, stopped=landing.stopped, source="sim", reason=landing.reason)


def land_inertial_fault(scn: Scenario, faults: list[dict]) -> dict:
    """The landing of `scn` in one process with the inertial reference lost at the controller (a loss
    of PLANT_Inertial at rate 1, for good): its summary, and when the reference was declared failed."""
    onsets = [f["start_s"] for f in faults if f.get("message") == "PLANT_Inertial" and f["kind"] == "loss"
              and f.get("rate", 1.0) == 1.0 and "end_s" not in f]
    if len(onsets) != len(faults):
        raise ValueError("only the inertial reference lost for good (PLANT_Inertial, loss at rate 1, no end) lands "
                         "in one process here")
    landing = run_landing(scn, inertial_lost_s=min(onsets))
    summary = summarize(landing.trace, scn, stopped=landing.stopped, source="sim", reason=landing.reason)
    return {**summary, "inertial_failed_at_s": landing.inertial_failed_s}


def _mkdir(p: Path) -> Path:
    p.mkdir(parents=True, exist_ok=True)
    return p


def _cells(r: dict) -> list[str]:
    lat = f"{r['detection_latency_s'] * 1e3:.0f} ms" if r["detection_latency_s"] is not None else "-"
    yn = lambda b: "yes" if b else "no"   # noqa: E731
    detected = (("by " + r["detected_by"] + f" after {lat}") if r["detected"] else
                "no" if r.get("must_annunciate", True) else "not by design")
    decel = (f"{r['mean_decel_mps2']:.2f} m/s² ({r['mean_decel_share'] * 100:.0f} %)"
             if "mean_decel_share" in r else "-")
    # a row written before the criterion had its own key: from the share
    meets = r.get("meets_single_failure_criterion",
                  r["mean_decel_share"] >= SINGLE_FAILURE_DECEL_SHARE if "mean_decel_share" in r else None)
    return [r["fault"], detected,
            yn(r["failsafe_engaged"]), yn(r["annunciated"]), yn(r["stopped"]),
            f"{r['stop_distance_m']:.1f} m ({r['distance_change'] * 100:+.1f} %)", decel,
            "-" if meets is None else yn(meets), _efficiency_cell(r),
            f"{r['peak_slip_after_1s']:.3f}",
            f"{r['deep_slip_s'] * 1e3:.0f} ms", f"{r['frames_lost']} / {r['frames_rejected']}",
            "pass" if r["pass"] else "FAIL"]


def _efficiency_cell(r: dict) -> str:
    """Torque method / slip method (AMC 25.109(c)(2)), and the 25.109(c)(2) class the torque figure reaches."""
    e_t, e_s = r.get("antiskid_efficiency_torque"), r.get("antiskid_efficiency_slip")
    if e_t is None and e_s is None:
        return "-"
    f = lambda e: "-" if e is None else f"{e:.2f}"  # noqa: E731
    return f"{f(e_t)} / {f(e_s)} ({efficiency_class(e_t)})"


def _fault_free_line(ff: dict) -> str:
    return (f"{ff['stop_time_s']:.2f} s, {ff['stop_distance_m']:.1f} m, max slip after 1 s "
            f"{ff['max_slip_after_1s']:.3f}")


def markdown(result: dict) -> str:
    shards = result.get("shards")
    if shards:      # side by side in guests of their own: each shard's scale and fault-free landing
        where = [f"{len(shards)} shards side by side, each in a UML guest of its own; each row at its shard's "
                 "time scale, against its shard's fault-free landing:",
                 *(f"- shard {s['shard'][0]} of {s['shard'][1]}: {s['time_scale_reason']}; fault-free "
                   f"{_fault_free_line(s['fault_free'])}" for s in shards), ""]
        fault_free = f"Every fault starts at t = {result['onset_s']} s."
    else:
        where = [f"Every row at {result['time_scale_reason']}.", ""] if "stamp" in result else []
        fault_free = (f"Fault-free: {_fault_free_line(result['fault_free'])}. Every fault starts at t = "
                      f"{result['onset_s']} s.")
    lines = [f"# Fault-injection matrix: {result['scenario']}, ABLF, real time, "
             f"{result['frame_period_s'] * 1e3:.0f} ms frames",
             "",
             *([stamp_line(result["stamp"])] if "stamp" in result else []), *where,
             fault_free,
             f"The fault-free run itself shows {result.get('fault_free_events', 0)} annunciations. \"Detected\" "
             "names the first annunciation after the onset of those the fault itself must cause "
             "(`must_annunciate` in abs_hil/rig/fault_matrix.py: for a kill the peer's timeout, for a bad CRC the "
             "receiver's CRC count and E2E_ERROR); any other annunciation is not credited (faults.json has "
             "the first one per row). \"Not by design\": no check can see that fault (a constant delay "
             "under the E2E timeout; a babbler's ids, which the kernel filter keeps from every node).",
             "For the sensor faults the slip figures are those the faulty sensor reports (the logged speed frames).",
             "Pass: the aircraft stops, any deep slip over 200 ms is annunciated, and the mean deceleration "
             "(touchdown speed / stop time) keeps at least 50 % of the fault-free one (14 CFR 25.735(b)(1), "
             "single failure); loss, delay, jitter, duplicates and reordering also keep the distance within 3 %; "
             "a killed controller is detected within 5 frame periods.",
             "",
             "25.735 single failure: the mean deceleration (V0 - V_end) / t_stop, to rest, keeps at least 50 % of the "
             "fault-free one (abs_hil/analysis/single_failure.py). Antiskid efficiency: AMC 25.109(c)(2)'s torque "
             "method / slip method over the braked phase, and the 14 CFR 25.109(c)(2) class whose default (0.30, "
             "0.50, 0.80) the torque figure reaches (docs/efficiency.md).",
             "",
             "| fault | detected | fail-safe | annunciated | stopped | distance (vs fault-free) | mean deceleration "
             "(vs fault-free) | 25.735 single failure | antiskid efficiency (torque / slip) | peak slip after 1 s "
             "| deep slip | frames lost / rejected | result |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += ["| " + " | ".join(_cells(r)) + " |" for r in result["rows"]]
    return "\n".join(lines) + "\n"
