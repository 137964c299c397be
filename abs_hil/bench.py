"""`abs-hil bench`: what the rig costs, measured and reported (never pass/fail).

Sections, each figure a median over repeated runs with min and max (the repeat count is in the
figure, `n`):
  models     Plant.advance per 20 us step; ABLF and PBM `step`; ideal and BLDC actuator `step`
             per 1 ms cycle; each also as a ratio to the time it simulates.
  codec      encode / decode per frame and the E2E CRC: the compiled layouts and the table CRC
             against cantools alone and crccheck's bit loop, in the same run.
  landing    abs_hil.sim.run_landing (paper scenario, BLDC): wall time over simulated time.
  lockstep   the same shorter landing in lock step: over vcan0 (three node processes and the
             recorder, `abs-hil run`), over python-can's `virtual` bus (the three node loops as
             threads of one process) and in-process: transport cost against model cost.
  realtime   real time at 1, 2 and 5 ms frames: per node deadline-miss rate and lateness
             p50/p99/max (the run folder's stats.json), and the closed-loop latency from the bus
             log (PLANT_Speeds -> the first ACTUATOR_Feedback after it, same cycle).
  bus load   frames/s and the share of 500 kbit/s and 1 Mbit/s at worst-case stuffed frame
             lengths, from the DBC's cycle times and from the recorded runs.
  platform   what the bus runs are made of on this machine: a clock read, a thread hand-off, a
             vcan send, a send -> receive.
Writes <out>/results.json and <out>/results.md (printed too); run folders go to <out>/raw/.
The vcan parts need a vcan0 (`make bench` runs the whole bench in the UML guest where the kernel
has no CAN); without one they are reported as skipped.
"""

from __future__ import annotations

import dataclasses
import json
import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from .stamp import commit, in_uml, machine_info
from .busload import frame_bits_worst_case, measured_load

SCHEMA = "abs-hil-bench/1"
BITRATES_BPS = (500_000, 1_000_000)
SPEEDS_NAME, FEEDBACK_NAME = "PLANT_Speeds", "ACTUATOR_Feedback"
NODES = ("plant", "controller", "actuator")

TARGETS = {
    "plant_us_per_step": 2.0,            # <=
    "landing_x_realtime": 5.0,           # >=
    "lockstep_vcan_x_realtime": 1.0,     # >=
    "realtime_1ms_miss_rate": 0.001,     # <=, every node
    "realtime_1ms_lateness_p99_s": 200e-6,   # <, every node
    "bus_load_share_1mbit": 0.40,        # <
}


@dataclass
class BenchConfig:
    out_dir: Path = Path("bench")
    micro_repeats: int = 5         # model, codec and platform figures
    landing_repeats: int = 3       # in-process landings
    bus_repeats: int = 3           # every bus run (lock step on vcan and virtual, each real-time period)
    plant_steps: int = 50_000
    step_calls: int = 5_000        # controller / actuator steps per repeat
    codec_calls: int = 5_000
    platform_calls: int = 2_000
    landing_sets: tuple[str, ...] = ()           # the paper landing
    bus_speed_mps: float = 30.0                  # the shorter landing of the bus runs
    virtual_sim_s: float = 2.0                   # virtual bus: the first seconds of it (slow in the guest)
    periods_s: tuple[float, ...] = (0.001, 0.002, 0.005)
    bus: bool = True                             # the vcan runs (skipped without a vcan0)
    run_timeout_s: float = 300.0

    @classmethod
    def quick(cls, **kw) -> "BenchConfig":
        """A smoke run (seconds): every section, tiny counts, one repeat, short landings."""
        base: dict[str, Any] = dict(micro_repeats=2, landing_repeats=1, bus_repeats=1, plant_steps=2_000,
                                    step_calls=200,
                    codec_calls=200, platform_calls=100, bus_speed_mps=5.0, virtual_sim_s=0.5,
                    landing_sets=("initial.aircraft_speed_mps=10", "initial.wheel_ground_speed_mps=10"))
        base.update(kw)
        return cls(**base)

    def bus_sets(self) -> list[str]:
        v = self.bus_speed_mps
        return [f"initial.aircraft_speed_mps={v}", f"initial.wheel_ground_speed_mps={v}"]

    def bus_label(self) -> str:
        return f"touchdown at {self.bus_speed_mps:g} m/s, ABLF, BLDC"


# -- statistics ----------------------------------------------------------------------------------

def spread(values: Iterable[float | None], unit: str = "", **extra) -> dict:
    """A figure over repeated runs: median, min, max and the repeat count n (None when empty)."""
    a = np.asarray([v for v in values if v is not None], dtype=float)
    out: dict[str, Any]
    if a.size == 0:
        out = {"median": None, "min": None, "max": None, "n": 0}
    else:
        out = {"median": float(np.median(a)), "min": float(a.min()), "max": float(a.max()), "n": int(a.size)}
    if unit:
        out["unit"] = unit
    out.update(extra)
    return out


def percentiles(samples: Iterable[float]) -> dict:
    """p50, p99 (linear interpolation, as the nodes' LatenessStats) and max of one run's samples."""
    a = np.asarray(list(samples), dtype=float)
    if a.size == 0:
        return {"p50": None, "p99": None, "max": None, "count": 0}
    return {"p50": float(np.percentile(a, 50)), "p99": float(np.percentile(a, 99)), "max": float(a.max()),
            "count": int(a.size)}


def _spread_of(runs: Sequence[dict], key: str, unit: str = "") -> dict:
    return spread((r.get(key) for r in runs), unit)


def vcan_up(channel: str = "vcan0") -> bool:
    try:
        flags = int(Path(f"/sys/class/net/{channel}/flags").read_text(), 16)
    except (OSError, ValueError):
        return False
    return bool(flags & 0x1)    # IFF_UP


# -- bus logs: closed-loop latency and measured load -------------------------------------------------

def log_frames(path: str | Path) -> list[tuple[float, int, int]]:
    """(timestamp, arbitration id, DLC) of every data frame of a recorded log, in log order."""
    import can
    out = []
    with can.LogReader(str(path)) as reader:
        for msg in reader:
            if not (msg.is_error_frame or msg.is_remote_frame):
                out.append((msg.timestamp, msg.arbitration_id, msg.dlc))
    return out


def closed_loop_latencies(frames: Iterable[tuple], speeds_id: int, feedback_id: int) -> tuple[list[float], int]:
    """For each speed frame, the time to the first feedback frame after it in the same cycle (before
    the next speed frame). Returns (latencies in s, speed frames without such a feedback)."""
    latencies: list[float] = []
    unmatched = 0
    pending = None
    for frame in frames:
        t, can_id = frame[0], frame[1]
        if can_id == speeds_id:
            if pending is not None:
                unmatched += 1
            pending = t
        elif can_id == feedback_id and pending is not None:
            latencies.append(t - pending)
            pending = None
    if pending is not None:
        unmatched += 1
    return latencies, unmatched


def latency_figures(frames: Sequence[tuple], speeds_id: int, feedback_id: int) -> dict:
    lat, unmatched = closed_loop_latencies(frames, speeds_id, feedback_id)
    p = percentiles(lat)
    return {"p50_s": p["p50"], "p99_s": p["p99"], "max_s": p["max"], "matched": p["count"], "unmatched": unmatched}


def measured_bus_load(frames: Sequence[tuple], window_id: int | None = None,
                      bitrates: Sequence[int] = BITRATES_BPS) -> dict:
    """Frames/s, worst-case bits/s and load shares of a recorded log. With `window_id`, over the
    window from the first to the last frame of that id (the landing, without start-up and end)."""
    if window_id is not None:
        times = [f[0] for f in frames if f[1] == window_id]
        if len(times) >= 2:
            lo, hi = times[0], times[-1]
            frames = [f for f in frames if lo <= f[0] <= hi]
    duration = frames[-1][0] - frames[0][0] if len(frames) >= 2 else 0.0
    load = measured_load((f[2] for f in frames), duration, bitrates[0])
    out = {"frames": load["frames"], "duration_s": duration, "frames_per_s": load["frames_per_s"],
           "bits_per_s": load["bits_per_s"]}
    for rate in bitrates:
        out[f"share_{rate}"] = out["bits_per_s"] / rate
    return out


def analytic_bus_load(codec, bitrates: Sequence[int] = BITRATES_BPS) -> dict:
    """Every DBC frame at its GenMsgCycleTime, at its worst-case stuffed length."""
    messages = []
    for m in sorted(codec.db.messages, key=lambda m: m.frame_id):
        rate = 1000.0 / m.cycle_time
        bits = frame_bits_worst_case(m.length, m.is_extended_frame)
        messages.append({"name": m.name, "id": m.frame_id, "dlc": m.length, "cycle_ms": m.cycle_time,
                         "frames_per_s": rate, "bits_worst_case": bits, "bits_per_s": bits * rate})
    out = {"messages": messages, "frames_per_s": sum(m["frames_per_s"] for m in messages),
           "bits_per_s": sum(m["bits_per_s"] for m in messages)}
    for rate in bitrates:
        out[f"share_{rate}"] = out["bits_per_s"] / rate
    return out


# -- timing helpers ----------------------------------------------------------------------------------

def _per_call_us(fn: Callable, args_seq: Sequence, calls: int) -> float:
    """Wall time of `calls` calls of fn(*args) cycling through args_seq, in us per call."""
    n = len(args_seq)
    seq = [args_seq[i % n] for i in range(calls)]
    t0 = time.perf_counter()
    for a in seq:
        fn(*a)
    return (time.perf_counter() - t0) / calls * 1e6


def _load(sets: Iterable[str] = ()):
    from .scenario import load_scenario
    return load_scenario(None, list(sets))


# -- sections ----------------------------------------------------------------------------------------

def bench_landing(cfg: BenchConfig) -> tuple[dict, dict]:
    """The in-process paper landing; returns (figures, the last landing's trace for the models)."""
    from .sim import run_landing
    scn = _load(cfg.landing_sets)
    walls: list[float] = []
    sims: list[float] = []
    trace: dict = {}
    stop: dict[str, Any] = {}
    for _ in range(cfg.landing_repeats):
        t0 = time.perf_counter()
        landing = run_landing(scn)
        walls.append(time.perf_counter() - t0)
        trace = landing.trace
        sims.append(float(trace["time_s"][-1]))
        stop = {"stop_time_s": sims[-1], "stop_distance_m": float(trace["distance_m"][-1]),
                "stopped": landing.stopped}
    out = {"scenario": f"{scn.name} scenario, touchdown at {scn.initial.aircraft_speed_mps:g} m/s, "
                       f"{scn.controller.type.upper()}, {scn.actuator.model.upper()}",
           "wall_s": spread(walls, "s"), "sim_s": spread(sims, "s"),
           "wall_per_sim": spread([w / s for w, s in zip(walls, sims)]),
           "x_realtime": spread([s / w for w, s in zip(walls, sims)], "x"), **stop}
    return out, trace


def _trace_inputs(trace: dict, scn) -> tuple[list, list]:
    speeds = list(zip(trace["aircraft_speed_mps"].tolist(),
                      (trace["wheel_ground_speed_mps"] / scn.wheel.radius_m).tolist()))
    refs = [(r,) for r in trace["torque_ref_nm"].tolist()]
    return speeds[:-1] or [(50.0, 150.0)], refs[:-1] or [(5000.0,)]


def bench_models(cfg: BenchConfig, trace: dict) -> dict:
    from actuator_node.model import make_actuator
    from controller_node.law import make_controller
    from .sim import make_plant
    scn = _load()
    steps = scn.plant.steps_per_frame
    frames = max(1, cfg.plant_steps // steps)
    torques = trace["torque_nm"].tolist()
    torques = (torques * (frames // max(1, len(torques)) + 1))[:frames]
    speeds, refs = _trace_inputs(trace, scn)
    out = {}

    per_step = []
    for _ in range(cfg.micro_repeats):
        plant = make_plant(scn)
        advance = plant.advance
        t0 = time.perf_counter()
        for tq in torques:
            advance(tq, steps)
        per_step.append((time.perf_counter() - t0) / (frames * steps) * 1e6)
    dt_us = scn.plant.dt_s * 1e6
    out["plant"] = {"what": f"Plant.advance, {frames} frames x {steps} steps, torque from the landing",
                    "us_per_step": spread(per_step, "us"), "period_us": dt_us,
                    "ratio": spread([c / dt_us for c in per_step])}

    for ctype in ("ablf", "pbm"):
        key = f"controller_{ctype}"
        try:
            s = _load([f"controller.type={ctype}"])
            costs = []
            for _ in range(cfg.micro_repeats):
                law = make_controller(s.controller, s.plant.stop_speed_mps, s.controller.period_s)
                costs.append(_per_call_us(law.step, speeds, cfg.step_calls))
        except Exception as exc:     # e.g. a law not in this checkout
            out[key] = {"skipped": f"{type(exc).__name__}: {exc}"}
            continue
        period_us = s.controller.period_s * 1e6
        out[key] = {"what": f"{ctype.upper()} step, speeds from the landing", "us_per_step": spread(costs, "us"),
                    "period_us": period_us, "ratio": spread([c / period_us for c in costs])}

    for model in ("ideal", "bldc"):
        s = _load([f"actuator.model={model}"])
        cycle = s.plant.frame_period_s
        costs = []
        for _ in range(cfg.micro_repeats):
            act = make_actuator(s.actuator, cycle)
            costs.append(_per_call_us(act.step, refs, cfg.step_calls))
        period_us = cycle * 1e6
        out[f"actuator_{model}"] = {"what": f"{model} actuator step per {cycle * 1e3:g} ms cycle, reference "
                                            f"from the landing", "us_per_step": spread(costs, "us"),
                                    "period_us": period_us, "ratio": spread([c / period_us for c in costs])}
    return out


HOT = (SPEEDS_NAME, "CONTROLLER_TorqueRef", FEEDBACK_NAME)


def bench_codec(cfg: BenchConfig) -> dict:
    """Encode and decode through the compiled layouts and through cantools alone; the table CRC and
    crccheck's loop. Same frames, same run."""
    import random

    import can

    from . import codec as codec_mod
    from .codec import Codec
    from .e2e import _crc_of_crccheck, crc_of

    rng = random.Random(6)
    fast, ref = Codec.load(), Codec.load()
    ref._use_layouts(False)
    per_msg: dict[str, dict] = {}
    hot: dict[str, list[float]] = {"encode_layout": [], "encode_cantools": [], "decode_layout": [],
                                   "decode_cantools": []}
    samples = {}
    for m in ref.db.messages:
        raw = bytes(rng.randrange(256) for _ in range(m.length))
        f = ref.decode(can.Message(arbitration_id=m.frame_id, data=raw, is_extended_id=False))
        assert f is not None          # every DBC message decodes
        samples[m.name] = f.signals
    runs: dict[tuple[str, str], list] = {}
    for _ in range(cfg.micro_repeats):
        for name, signals in samples.items():
            for path, codec, crc in (("layout", fast, crc_of), ("cantools", ref, _crc_of_crccheck)):
                codec_mod.crc_of = crc      # the reference path is the previous one: cantools + crccheck
                try:
                    enc = codec.encoder(name)
                    e = _per_call_us(enc.encode, [(signals,)], cfg.codec_calls)
                    msg = enc.encode(signals)
                    d = _per_call_us(codec.decode, [(msg,)], cfg.codec_calls)
                finally:
                    codec_mod.crc_of = crc_of
                runs.setdefault((name, f"encode_{path}"), []).append(e)
                runs.setdefault((name, f"decode_{path}"), []).append(d)
        for key in hot:
            hot[key].append(float(np.mean([runs[(n, key)][-1] for n in HOT])))
    for (name, key), vals in runs.items():
        per_msg.setdefault(name, {})[key] = spread(vals, "us")
    payload = bytes(range(1, 8))      # a DLC 8 frame's payload after the CRC byte
    crc_table = [_per_call_us(crc_of, [(0x120, payload)], cfg.codec_calls) for _ in range(cfg.micro_repeats)]
    crc_loop = [_per_call_us(_crc_of_crccheck, [(0x120, payload)], cfg.codec_calls)
                for _ in range(cfg.micro_repeats)]
    out = {"hot_frames": list(HOT), "per_message": per_msg,
           **{f"hot_{k}": spread(v, "us") for k, v in hot.items()},
           "crc_table": spread(crc_table, "us"), "crc_crccheck": spread(crc_loop, "us"),
           "kept": "layout + table CRC (identical to cantools + crccheck: tests/test_bench.py)"}
    return out


def bench_platform(cfg: BenchConfig, vcan: bool) -> dict:
    """The primitives a bus cycle is made of, on this machine (inside the guest: each system call
    traps to the host)."""
    out = {}
    n = cfg.platform_calls
    out["monotonic_us"] = spread([_per_call_us(time.monotonic, [()], n) for _ in range(cfg.micro_repeats)], "us")

    def handoff() -> float:
        n = max(20, cfg.platform_calls // 10)
        a: queue.Queue[float] = queue.Queue()
        b: queue.Queue[float] = queue.Queue()

        def echo():
            for _ in range(n):
                b.put(a.get())
        t = threading.Thread(target=echo, daemon=True)
        t.start()
        t0 = time.perf_counter()
        for i in range(n):
            a.put(i)
            b.get()
        dt = time.perf_counter() - t0
        t.join()
        return dt / (2 * n) * 1e6
    out["thread_handoff_us"] = spread([handoff() for _ in range(cfg.micro_repeats)], "us",
                                      what="queue.put -> queue.get in another thread, per hop")
    if not vcan:
        out["vcan"] = {"skipped": "no vcan0"}
        return out
    import can
    from can.interfaces.socketcan.socketcan import build_can_frame
    tx = can.Bus(interface="socketcan", channel="vcan0")
    rx = can.Bus(interface="socketcan", channel="vcan0")
    try:
        msg = can.Message(arbitration_id=0x7A0, data=bytes(8), is_extended_id=False)
        raw = build_can_frame(msg)
        m = max(50, n // 4)

        def drain():
            while rx.recv(0) is not None:
                pass

        def sends(fn) -> float:
            drain()
            t0 = time.perf_counter()
            for _ in range(m):
                fn()
            dt = time.perf_counter() - t0
            drain()
            return dt / m * 1e6

        def round_trip() -> float:
            drain()
            t0 = time.perf_counter()
            for _ in range(m):
                tx.send(msg, timeout=0.05)
                rx.recv(1.0)
            return (time.perf_counter() - t0) / m * 1e6
        out["bus_send_us"] = spread([sends(lambda: tx.send(msg, timeout=0.05)) for _ in range(cfg.micro_repeats)],
                                    "us", what="python-can bus.send(msg, timeout=0.05), as NodeLink sends")
        sock = getattr(tx, "socket")     # SocketcanBus's raw socket
        out["socket_send_us"] = spread([sends(lambda: sock.send(raw)) for _ in range(cfg.micro_repeats)],
                                       "us", what="the same frame through socket.send (one system call)")
        out["send_recv_us"] = spread([round_trip() for _ in range(cfg.micro_repeats)], "us",
                                     what="bus.send on one socket, bus.recv on another, per frame")
    finally:
        tx.shutdown()
        rx.shutdown()
    rounds = max(20, n // 10)
    out["process_hop_us"] = spread([r / 2 for r in _ring_us(2, rounds, cfg.micro_repeats)], "us",
                                   what="frame to another process and back over vcan0 (python-can send/recv "
                                        "both sides, no Notifier), per hop")
    out["ring3_us"] = spread(_ring_us(3, rounds, cfg.micro_repeats), "us",
                             what="a frame round three processes over vcan0: the hops of one lock-step cycle, "
                                  "without models, codec or recorder")
    return out


_ECHO = """
import sys, can
rx, tx, count = int(sys.argv[1], 16), int(sys.argv[2], 16), int(sys.argv[3])
bus = can.Bus(interface="socketcan", channel="vcan0",
              can_filters=[{"can_id": rx, "can_mask": 0x7FF, "extended": False}])
print("ready", flush=True)
for _ in range(count):
    m = bus.recv(10.0)
    if m is None:
        break
    bus.send(can.Message(arbitration_id=tx, data=m.data, is_extended_id=False), timeout=0.05)
bus.shutdown()
"""


def _ring_us(processes: int, n: int, repeats: int) -> list[float]:
    """A frame passed round a ring of `processes` processes (this one and processes - 1 echo
    children) over vcan0 with python-can send/recv, no Notifier: `repeats` times `n` rounds.
    Returns us per round. Two processes: a ping-pong (two hops); three: the three hops of one
    lock-step cycle (plant -> controller -> actuator -> plant) without any model or recorder."""
    import can
    ids = [0x7B0 + i for i in range(processes)]      # hop i carries ids[i]
    bus = can.Bus(interface="socketcan", channel="vcan0",
                  can_filters=[{"can_id": ids[-1], "can_mask": 0x7FF, "extended": False}])
    children = [subprocess.Popen([sys.executable, "-c", _ECHO, hex(ids[i]), hex(ids[i + 1]), str(n * repeats + 1)],
                                 stdout=subprocess.PIPE, text=True) for i in range(processes - 1)]
    out: list[float] = []
    try:
        if any(c.stdout is None or c.stdout.readline().strip() != "ready" for c in children):
            return out
        msg = can.Message(arbitration_id=ids[0], data=bytes(8), is_extended_id=False)
        bus.send(msg, timeout=0.05)          # warm-up
        if bus.recv(10.0) is None:
            return out
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(n):
                bus.send(msg, timeout=0.05)
                if bus.recv(10.0) is None:
                    return out
            out.append((time.perf_counter() - t0) / n * 1e6)
        return out
    finally:
        bus.shutdown()
        for c in children:
            try:
                c.wait(timeout=10)
            except subprocess.TimeoutExpired:
                c.kill()
                c.wait()


def _run_rig(sets: Sequence[str], out_dir: Path, timeout_s: float) -> dict:
    """One `abs-hil run` in a child process; its summary, stats and bus-log analysis."""
    shutil.rmtree(out_dir, ignore_errors=True)
    cmd = [sys.executable, "-m", "abs_hil", "run", "--quiet", "--out", str(out_dir)]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.monotonic()
    try:
        proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout_s)
        rc, err = proc.returncode, proc.stderr
    except subprocess.TimeoutExpired:
        rc, err = None, f"timed out after {timeout_s:.0f} s"
    run: dict[str, Any] = {"dir": str(out_dir), "sets": list(sets), "rc": rc, "elapsed_s": time.monotonic() - t0}
    try:
        run["summary"] = json.loads((out_dir / "summary.json").read_text())
        run["stats"] = json.loads((out_dir / "stats.json").read_text())
    except (OSError, ValueError):
        run["error"] = (err or "").strip().splitlines()[-1:] or ["no summary.json"]
        return run
    if rc != 0:
        run["error"] = (err or "").strip().splitlines()[-1:]
    s = run["summary"]
    if s.get("stopped"):
        run["sim_s"], run["wall_s"] = s.get("stop_time_s"), s.get("wall_time_s")
    _add_log_figures(run, out_dir / "bus.log")
    return run


def _ids():
    from .codec import Codec
    c = Codec.load()
    return c.frame_id(SPEEDS_NAME), c.frame_id(FEEDBACK_NAME)


def _add_log_figures(run: dict, log_path: Path) -> None:
    speeds_id, fb_id = _ids()
    frames = log_frames(log_path)
    run["latency"] = latency_figures(frames, speeds_id, fb_id)
    run["bus_load"] = measured_bus_load(frames, window_id=speeds_id)
    run["braking_wall_s"] = run["bus_load"]["duration_s"]


def _rate_figures(runs: list[dict]) -> dict:
    """Simulated seconds per wall second: whole run (start-up included) and braking window."""
    ok = [r for r in runs if r.get("sim_s") and r.get("wall_s")]
    whole = [r["sim_s"] / r["wall_s"] for r in ok]
    braking = [r["sim_s"] / r["braking_wall_s"] for r in ok if r.get("braking_wall_s")]
    return {"x_realtime": spread(whole, "x", what="simulated time / wall time of the run (for `abs-hil run`: "
                                                   "summary.json's stop_time_s / wall_time_s, start-up included)"),
            "x_realtime_braking": spread(braking, "x", what="simulated time / bus-log time from the first to "
                                                            "the last PLANT_Speeds (start-up excluded)"),
            "wall_s": spread([r["wall_s"] for r in ok], "s"),
            "sim_s": spread([r["sim_s"] for r in ok], "s"),
            "latency_p50_s": spread([r["latency"]["p50_s"] for r in ok], "s"),
            "latency_p99_s": spread([r["latency"]["p99_s"] for r in ok], "s"),
            "latency_max_s": spread([r["latency"]["max_s"] for r in ok], "s"),
            "failed": [{"dir": r["dir"], "rc": r["rc"], "error": r.get("error")} for r in runs if r not in ok]}


def _lean(run: dict) -> dict:
    """A run's record for results.json, without the whole scenario."""
    r = {k: v for k, v in run.items() if k not in ("summary", "stats")}
    if "summary" in run:
        s = run["summary"]
        r["summary"] = {k: s.get(k) for k in ("stopped", "stop_time_s", "stop_distance_m", "wall_time_s",
                                               "max_slip_after_1s", "reason")}
    if "stats" in run:
        r["nodes"] = {n: {k: v for k, v in st.items() if k in ("cycles", "deadline_misses", "miss_rate",
                                                                 "lateness_p50_s", "lateness_p99_s",
                                                                 "lateness_max_s", "crc_errors")}
                      for n, st in run["stats"].get("nodes", {}).items()}
    return r


def bench_lockstep(cfg: BenchConfig, vcan: bool) -> dict:
    sets = ["clock.mode=lockstep", *cfg.bus_sets()]
    out: dict[str, Any] = {"scenario": cfg.bus_label()}
    # in-process: the model cost alone
    from .sim import run_landing
    scn = _load(cfg.bus_sets())
    inproc, stops = [], []
    for _ in range(cfg.bus_repeats):
        t0 = time.perf_counter()
        landing = run_landing(scn)
        stops.append(float(landing.trace["time_s"][-1]))
        inproc.append(stops[-1] / (time.perf_counter() - t0))
    out["in_process"] = {"x_realtime": spread(inproc, "x"), "sim_s": spread(stops, "s")}
    # virtual bus, one process
    runs = [_lockstep_virtual(cfg, i) for i in range(cfg.bus_repeats)]
    out["virtual"] = {**_rate_figures(runs), "sim_limit_s": cfg.virtual_sim_s, "runs": [_lean(r) for r in runs]}
    if not vcan:
        out["vcan"] = {"skipped": "no vcan0 (run `make bench`, which runs in the UML guest where needed)"}
        return out
    runs = [_run_rig(sets, cfg.out_dir / "raw" / f"lockstep-{i}", cfg.run_timeout_s) for i in range(cfg.bus_repeats)]
    out["vcan"] = {**_rate_figures(runs), "runs": [_lean(r) for r in runs]}
    return out


def _lockstep_virtual(cfg: BenchConfig, i: int) -> dict:
    """The three node loops as threads on python-can's virtual bus, and a recorder
    (abs_hil/virtual_rig.py, as tests/test_nodes_virtual.py runs them)."""
    from .buslog import read_log
    from .codec import Codec
    from .summary import summarize
    from .virtual_rig import land_on_virtual_bus

    channel = f"abs-hil-bench-{os.getpid()}-{i}"
    sets = ["clock.mode=lockstep", *cfg.bus_sets(), "can.interface=virtual", f"can.channel={channel}",
            f"plant.max_time_s={cfg.virtual_sim_s}"]
    scn = _load(sets)
    codec = Codec.load()
    out_dir = cfg.out_dir / "raw" / f"virtual-{i}"
    shutil.rmtree(out_dir, ignore_errors=True)
    out_dir.mkdir(parents=True)
    log_path = out_dir / "bus.log"
    results, wall = land_on_virtual_bus(scn, codec, log_path)
    reason = str(results["plant"].get("exit_reason"))
    done = reason == "stopped" or reason.startswith("not stopped after plant.max_time_s")   # the planned end
    run: dict[str, Any] = {"dir": str(out_dir), "sets": sets, "rc": 0 if done else 1}
    if done:
        run["sim_s"], run["wall_s"] = results["plant"].get("sim_time_s"), wall
    else:
        run["error"] = [reason]
    log = read_log(log_path, codec, scn)
    summary = summarize(log.trace, scn, stopped=log.stopped, source="bus")
    summary["wall_time_s"] = wall
    run["summary"] = summary
    run["stats"] = {"nodes": results}
    _add_log_figures(run, log_path)
    return run


def _realtime_sets(period_s: float) -> list[str]:
    """Unscaled real time at this frame period, run to the end whatever it misses: the headroom figure."""
    return [f"plant.frame_period_s={period_s}", f"controller.period_s={period_s}", "clock.time_scale=1.0",
            "clock.overrun_policy=continue"]


def bench_realtime(cfg: BenchConfig, vcan: bool) -> dict:
    if not vcan:
        return {"skipped": "no vcan0 (run `make bench`, which runs in the UML guest where needed)"}
    runs: dict[float, list] = {p: [] for p in cfg.periods_s}
    for i in range(cfg.bus_repeats):        # interleaved, so a slow spell of the host hits every period
        for p in cfg.periods_s:
            sets = [*cfg.bus_sets(), *_realtime_sets(p)]
            runs[p].append(_run_rig(sets, cfg.out_dir / "raw" / f"realtime-{p * 1e3:g}ms-{i}", cfg.run_timeout_s))
    out: dict[str, Any] = {"scenario": cfg.bus_label(), "periods": []}
    for p, rs in runs.items():
        ok = [r for r in rs if "stats" in r]
        nodes = {}
        for n in NODES:
            st = [r["stats"]["nodes"].get(n, {}) for r in ok]
            # the grid's cycles over the landing (bus-log time from the first to the last speed frame):
            # a responder that falls behind skips cycles and counts each as a miss without running it,
            # so stats.json's misses / cycles run can exceed 1; misses / scheduled cycles cannot
            sched = [r["bus_load"]["duration_s"] / p for r in ok]
            nodes[n] = {"miss_rate": _spread_of(st, "miss_rate"),
                        "miss_per_scheduled": spread([s_.get("deadline_misses", 0) / c if c else None
                                                      for s_, c in zip(st, sched)]),
                        "lateness_p50_s": _spread_of(st, "lateness_p50_s", "s"),
                        "lateness_p99_s": _spread_of(st, "lateness_p99_s", "s"),
                        "lateness_max_s": _spread_of(st, "lateness_max_s", "s"),
                        "cycles": _spread_of(st, "cycles")}
        loads = [r["bus_load"] for r in ok]
        out["periods"].append({
            "period_s": p, "sets": _realtime_sets(p), "nodes": nodes,
            "latency_p50_s": spread([r["latency"]["p50_s"] for r in ok], "s"),
            "latency_p99_s": spread([r["latency"]["p99_s"] for r in ok], "s"),
            "latency_max_s": spread([r["latency"]["max_s"] for r in ok], "s"),
            "latency_unmatched": spread([r["latency"]["unmatched"] for r in ok]),
            "stop_time_s": spread([r["summary"]["stop_time_s"] for r in ok], "s"),
            "frames_per_s": _spread_of(loads, "frames_per_s"),
            **{f"share_{b}": _spread_of(loads, f"share_{b}") for b in BITRATES_BPS},
            # every frame's rate scales with 1/period: the share the same schedule would take at 1 ms
            "share_1000000_at_1ms": spread([ld["share_1000000"] * p / 1e-3 for ld in loads]),
            "runs": [_lean(r) for r in rs],
            "failed": [{"dir": r["dir"], "rc": r["rc"], "error": r.get("error")} for r in rs if "stats" not in r],
        })
    return out


# -- targets and the report --------------------------------------------------------------------------

def _med(fig) -> float | None:
    return fig.get("median") if isinstance(fig, dict) else None


def model_cost_per_cycle_us(res: dict) -> float | None:
    """What one 1 ms lock-step cycle computes, summed: 50 plant steps, an ABLF step, a BLDC step,
    three encodes and four decodes (each node one, plus the plant's feedback)."""
    try:
        m, c = res["models"], res["codec"]
        parts = (_med(m["plant"]["us_per_step"]), _med(m["controller_ablf"]["us_per_step"]),
                 _med(m["actuator_bldc"]["us_per_step"]), _med(c["hot_encode_layout"]), _med(c["hot_decode_layout"]))
        if any(x is None for x in parts):
            return None
        plant, ablf, bldc, enc, dec = (float(x) for x in parts if x is not None)
        return plant * 50 + ablf + bldc + 3 * enc + 4 * dec
    except (KeyError, TypeError):
        return None


def evaluate_targets(res: dict) -> list[dict]:
    """Each target: the figure, met or not (None: not measured), and what bounds it."""
    t = []
    plant = _med(res.get("models", {}).get("plant", {}).get("us_per_step"))
    t.append({"target": "plant <= 2 us per 20 us step", "value": plant, "unit": "us",
              "met": None if plant is None else plant <= TARGETS["plant_us_per_step"]})
    x = _med(res.get("landing", {}).get("x_realtime"))
    t.append({"target": "in-process landing >= 5x faster than real time", "value": x, "unit": "x",
              "met": None if x is None else x >= TARGETS["landing_x_realtime"]})
    vc = res.get("lockstep", {}).get("vcan", {})
    x = _med(vc.get("x_realtime"))
    where = "inside UML" if in_uml() else "native"
    t.append({"target": f"lock-step over vcan ({where}) >= real time", "value": x, "unit": "x",
              "met": None if x is None else x >= TARGETS["lockstep_vcan_x_realtime"]})
    rt = res.get("realtime", {})
    one = next((p for p in rt.get("periods", []) if abs(p["period_s"] - 1e-3) < 1e-9), None)
    if one:
        miss = max((_med(one["nodes"][n].get("miss_per_scheduled")) or _med(one["nodes"][n]["miss_rate"]) or 0.0)
                   for n in NODES)
        p99 = max((_med(one["nodes"][n]["lateness_p99_s"]) or 0.0) for n in NODES)
        t.append({"target": "real time at 1 ms: <= 0.1 % misses (worst node, per scheduled cycle)",
                  "value": miss * 100, "unit": "%",
                  "met": miss <= TARGETS["realtime_1ms_miss_rate"]})
        t.append({"target": "real time at 1 ms: p99 lateness < 200 us (worst node)", "value": p99 * 1e6,
                  "unit": "us", "met": p99 < TARGETS["realtime_1ms_lateness_p99_s"]})
    else:
        t.append({"target": "real time at 1 ms: <= 0.1 % misses, p99 lateness < 200 us", "value": None,
                  "unit": "", "met": None})
    share = res.get("bus_load", {}).get("analytic", {}).get("share_1000000")
    t.append({"target": "bus load < 40 % of 1 Mbit/s (DBC cycle times, worst-case stuffing)",
              "value": None if share is None else share * 100, "unit": "%",
              "met": None if share is None else share < TARGETS["bus_load_share_1mbit"]})
    return t


def _f(v, unit: str = "", digits: int = 3) -> str:
    """A number with 3 significant digits (whole numbers from 100 up), and its unit."""
    if v is None:
        return "—"
    if unit == "us" and abs(v) >= 1e4:
        v, unit = v / 1e3, "ms"
    if unit == "ms" and abs(v) >= 1e3:
        v, unit = v / 1e3, "s"
    s = f"{v:.0f}" if 100 <= abs(v) < 1e6 else f"{v:.{digits}g}"
    return f"{s} {unit}" if unit else s


def _cell(fig, factor: float = 1.0, unit: str = "") -> str:
    """median (min–max) of a figure, scaled by factor."""
    if not isinstance(fig, dict):
        return "—"
    if "skipped" in fig:
        return "skipped"
    if fig.get("median") is None:
        return "—"
    med, lo, hi = (fig[k] * factor for k in ("median", "min", "max"))
    if fig.get("n", 1) > 1:
        return f"{_f(med, unit)} ({_f(lo)}–{_f(hi)})"
    return _f(med, unit)


def _tcell(fig) -> str:
    """A figure in seconds, shown in us, ms or s by the size of its median."""
    med = fig.get("median") if isinstance(fig, dict) else None
    if med is None:
        return _cell(fig)
    if abs(med) < 1e-3:
        return _cell(fig, 1e6, "us")
    if abs(med) < 1.0:
        return _cell(fig, 1e3, "ms")
    return _cell(fig, 1.0, "s")


def render_markdown(results: dict) -> str:
    m = results["machine"]
    rep = results["repeats"]
    r = results["results"]
    L = ["# abs-hil bench", "",
         f"Machine: {m['cpu_model']}, {m['cores']} cores"
         + (f"; run in a UML guest ({m.get('guest_cpus')} CPU, {m['os']})" if m["environment"] == "UML guest"
            else f"; {m['os']}")
         + f". Python {m['python']} ({m['python_implementation']}). Commit {results.get('commit', 'unknown')}, "
           f"{results['created']}. Absolute times on machines of this kind vary about 3x from day to day: "
           "compare figures of one run with each other.", "",
         f"Every cell: median (min–max) over n repeats: models, codec and platform n = {rep['micro']}, "
         f"in-process landing n = {rep['landing']}, every bus run n = {rep['bus']}. "
         f"Whole bench: {results['elapsed_s']:.0f} s.", ""]

    L += ["## Model and codec cost", "",
          "| figure | cost per call | simulated / period | cost / period |", "|---|---|---|---|"]
    models = r.get("models", {})
    for key, label in (("plant", "plant: Plant.advance, per step"), ("controller_ablf", "controller: ABLF step"),
                       ("controller_pbm", "controller: PBM step"),
                       ("actuator_ideal", "actuator: ideal, per cycle"),
                       ("actuator_bldc", "actuator: BLDC, per cycle")):
        f = models.get(key, {})
        if "skipped" in f:
            L.append(f"| {label} | skipped: {f['skipped']} | | |")
            continue
        if not f:
            continue
        L.append(f"| {label} | {_cell(f['us_per_step'], 1, 'us')} | {_f(f['period_us'], 'us')} | "
                 f"{_cell(f['ratio'], 100, '%')} |")
    c = r.get("codec", {})
    if c:
        L.append(f"| encode, hot frames (mean of 3): now / before | {_cell(c['hot_encode_layout'], 1, 'us')}"
                 f" / {_cell(c['hot_encode_cantools'], 1, 'us')} | | |")
        L.append(f"| decode, hot frames (mean of 3): now / before | {_cell(c['hot_decode_layout'], 1, 'us')}"
                 f" / {_cell(c['hot_decode_cantools'], 1, 'us')} | | |")
        L.append(f"| E2E CRC-8, 7 payload bytes: table / crccheck | {_cell(c['crc_table'], 1, 'us')} / "
                 f"{_cell(c['crc_crccheck'], 1, 'us')} | | |")
        L += ["", "Codec per message, us: compiled layouts + table CRC (kept) / cantools + crccheck (before); "
                  "encode includes the can.Message, decode the Frame:", "",
              "| message | encode | decode |", "|---|---|---|"]
        for name, d in c["per_message"].items():
            L.append(f"| {name} | {_cell(d['encode_layout'])} / {_cell(d['encode_cantools'])} | "
                     f"{_cell(d['decode_layout'])} / {_cell(d['decode_cantools'])} |")
    per_cycle = model_cost_per_cycle_us(r)
    if per_cycle is not None:
        L += ["", f"Model + codec work of one 1 ms lock-step cycle (50 plant steps, ABLF, BLDC, 3 encodes, "
                  f"4 decodes): {per_cycle:.0f} us."]

    L += ["", "## Landings: simulated seconds per wall second", "",
          "| landing | how | x real time | wall | simulated |", "|---|---|---|---|---|"]
    ld = r.get("landing", {})
    if ld:
        L.append(f"| {ld['scenario']} | in-process (`abs_hil.sim.run_landing`) | {_cell(ld['x_realtime'], 1, 'x')} | "
                 f"{_cell(ld['wall_s'], 1, 's')} | {_cell(ld['sim_s'], 1, 's')} |")
    ls = r.get("lockstep", {})
    if ls:
        sc = ls["scenario"]
        L.append(f"| {sc} | in-process | {_cell(ls['in_process']['x_realtime'], 1, 'x')} | | |")
        lim = ls.get("virtual", {}).get("sim_limit_s")
        for key, how in (("virtual", "lock step, virtual bus, 3 node threads in 1 process"
                                     + (f" (its first {lim:g} s)" if lim else "")),
                         ("vcan", "lock step, vcan0, 3 node processes + recorder (`abs-hil run`)")):
            v = ls.get(key, {})
            if "skipped" in v:
                L.append(f"| {sc} | {how} | skipped: {v['skipped']} | | |")
                continue
            L.append(f"| {sc} | {how} | {_cell(v['x_realtime'], 1, 'x')}; braking only "
                     f"{_cell(v['x_realtime_braking'], 1, 'x')} | {_cell(v['wall_s'], 1, 's')} | "
                     f"{_cell(v['sim_s'], 1, 's')} |")
            for fail in v.get("failed", []):
                L.append(f"| | failed run {fail['dir']} | rc {fail['rc']}: {fail['error']} | | |")

    L += ["", "## Real time", ""]
    rt = r.get("realtime", {})
    if "skipped" in rt:
        L.append(f"Skipped: {rt['skipped']}.")
    elif rt:
        L += [f"{rt['scenario']}; per node from the run folder's stats.json.", "",
              "| period | node | deadline misses / cycles run (stats.json) | misses / scheduled cycles | cycles run "
              "| lateness p50 | p99 | max |", "|---|---|---|---|---|---|---|---|"]
        for p in rt["periods"]:
            for n in NODES:
                nd = p["nodes"][n]
                L.append(f"| {p['period_s'] * 1e3:g} ms | {n} | {_cell(nd['miss_rate'], 100, '%')} | "
                         f"{_cell(nd.get('miss_per_scheduled'), 100, '%')} | {_cell(nd['cycles'])} | "
                         f"{_tcell(nd['lateness_p50_s'])} | {_tcell(nd['lateness_p99_s'])} | "
                         f"{_tcell(nd['lateness_max_s'])} |")
        L += ["", "Scheduled cycles: bus-log time from the first to the last PLANT_Speeds over the period. "
                  "The controller and actuator skip the cycles they fall behind on and count each as a miss "
                  "without running it, so misses / cycles run can pass 100 %.", "",
              "The landing in real time (in-process it stops at "
              f"{_cell(ls.get('in_process', {}).get('sim_s'), 1, 's')}):", "",
              "| period | stop time | failed runs |", "|---|---|---|"]
        for p in rt["periods"]:
            L.append(f"| {p['period_s'] * 1e3:g} ms | {_cell(p['stop_time_s'], 1, 's')} | "
                     f"{'; '.join(str(f['error']) for f in p['failed']) or 'none'} |")

    L += ["", "## Closed-loop latency", "",
          "PLANT_Speeds sent -> the first ACTUATOR_Feedback after it (same cycle), bus-log timestamps. In real "
          "time the schedule releases the actuator 2 x `clock.response_offset` = 0.5 period after the plant, "
          "so there it measures how well the schedule holds; in lock step it is the bare round trip.", "",
          "| run | p50 | p99 | max | speed frames without feedback |", "|---|---|---|---|---|"]
    for key, label in (("virtual", "lock step, virtual bus"), ("vcan", "lock step, vcan0")):
        v = ls.get(key, {})
        if v and "skipped" not in v:
            L.append(f"| {label} | {_tcell(v['latency_p50_s'])} | {_tcell(v['latency_p99_s'])} | "
                     f"{_tcell(v['latency_max_s'])} | |")
    for p in rt.get("periods", []):
        L.append(f"| real time, {p['period_s'] * 1e3:g} ms | {_tcell(p['latency_p50_s'])} | "
                 f"{_tcell(p['latency_p99_s'])} | {_tcell(p['latency_max_s'])} | "
                 f"{_cell(p['latency_unmatched'])} |")

    L += ["", "## Bus load", "", "Worst-case stuffed frame lengths (`abs_hil.busload.frame_bits_worst_case`, "
          "as canbusload counts them; a DLC 8 standard frame is 135 bits).", "",
          "| source | frames/s | share of 500 kbit/s | share of 1 Mbit/s |", "|---|---|---|---|"]
    bl = r.get("bus_load", {})
    a = bl.get("analytic")
    if a:
        L.append(f"| DBC cycle times (analytic) | {a['frames_per_s']:.0f} | {a['share_500000'] * 100:.1f} % | "
                 f"{a['share_1000000'] * 100:.1f} % |")
    for p in rt.get("periods", []):
        L.append(f"| recorded, real time {p['period_s'] * 1e3:g} ms frames | {_cell(p['frames_per_s'])} | "
                 f"{_cell(p['share_500000'], 100, '%')} | {_cell(p['share_1000000'], 100, '%')}; at 1 ms: "
                 f"{_cell(p['share_1000000_at_1ms'], 100, '%')} |")
    v = ls.get("vcan", {})
    if v and "runs" in v:
        loads = [run["bus_load"] for run in v["runs"] if "bus_load" in run]
        L.append(f"| recorded, lock step on vcan0 (rate set by the loop) | {_cell(_spread_of(loads, 'frames_per_s'))} "
                 f"| {_cell(_spread_of(loads, 'share_500000'), 100, '%')} | "
                 f"{_cell(_spread_of(loads, 'share_1000000'), 100, '%')} |")

    pf = r.get("platform", {})
    if pf:
        L += ["", "## Platform primitives", "", "| primitive | cost |", "|---|---|",
              f"| time.monotonic() | {_cell(pf.get('monotonic_us'), 1, 'us')} |",
              "| thread hand-off (queue.put -> get in another thread) | "
              f"{_cell(pf.get('thread_handoff_us'), 1, 'us')} |"]
        if "bus_send_us" in pf:
            L += [f"| python-can bus.send on vcan0 (as the nodes send) | {_cell(pf['bus_send_us'], 1, 'us')} |",
                  f"| socket.send of the same frame | {_cell(pf['socket_send_us'], 1, 'us')} |",
                  f"| vcan0 send -> recv on a second socket | {_cell(pf['send_recv_us'], 1, 'us')} |",
                  f"| one hop to another process over vcan0 (ping-pong / 2) | {_cell(pf['process_hop_us'], 1, 'us')} |",
                  f"| a frame round 3 processes over vcan0 (one lock-step cycle's hops, nothing else) | "
                  f"{_cell(pf['ring3_us'], 1, 'us')} |"]

    L += ["", "## Targets", "", "| target | figure | met |", "|---|---|---|"]
    for t in results["targets"]:
        met = {True: "yes", False: "**no**", None: "not measured"}[t["met"]]
        L.append(f"| {t['target']} | {_f(t['value'], t['unit'])} | {met} |")
    notes = results.get("notes") or []
    if notes:
        L += ["", "Where a target is not met: what bounds it and what would move it.", ""]
        L += [f"- {n}" for n in notes]
    L += ["", "Analysis and profiles: docs/bench.md. Raw figures: results.json; run folders: raw/."]
    return "\n".join(L) + "\n"


def target_notes(res: dict, targets: list[dict]) -> list[str]:
    """What bounds each missed target, with this run's own numbers."""
    notes = []
    pf = res.get("platform", {})
    mono, send = _med(pf.get("monotonic_us")), _med(pf.get("bus_send_us"))
    ring = _med(pf.get("ring3_us"))
    per_cycle = model_cost_per_cycle_us(res)
    ls = res.get("lockstep", {})
    virt = _med(ls.get("virtual", {}).get("x_realtime_braking"))
    guest = in_uml()
    platform = (f"a bare frame round three processes over vcan0 (the three hops of a cycle, nothing else) "
                f"takes {_f(ring, 'us')}, a python-can send {_f(send, 'us')}, a clock read {_f(mono, 'us')}"
                if ring is not None else "no vcan0 primitives measured")
    for t in targets:
        if t["met"] is not False:
            continue
        name = t["target"]
        if name.startswith("plant"):
            notes.append(f"{name}: {_f(t['value'], 'us')}. Bound: the CPython interpreter (~35 bytecodes per "
                         "step in Plant.advance). Would move: a compiled step (numba/Cython) or PyPy.")
        elif name.startswith("in-process"):
            notes.append(f"{name}: {_f(t['value'], 'x')}. Bound: the BLDC actuator's 40 substeps per cycle and "
                         "the plant's 50 steps (see the model table). Would move: a coarser BLDC substep, PyPy.")
        elif name.startswith("lock-step"):
            x = _med(ls.get("vcan", {}).get("x_realtime_braking"))
            cyc = 1e3 / x if x else None
            notes.append(
                f"{name}: {_f(t['value'], 'x')} with start-up, {_f(x, 'x')} while braking: a 1 ms cycle takes "
                f"{_f(cyc, 'us')} of wall time, of which the model and codec work is {_f(per_cycle, 'us')}. "
                f"Bound: {'the guest' if guest else 'the host'}'s process wake-ups and system calls on one CPU: "
                f"{platform}; the recorder is a fourth process that receives every frame. The virtual bus (one "
                f"process, threads) is no way out here: {_f(virt, 'x')}, a thread hand-off costs "
                f"{_f(_med(pf.get('thread_handoff_us')), 'us')}. Would move: a native kernel with vcan (not measurable "
                "on this host; natively a clock read costs 0.04 us and a thread hand-off 5-40 us). The nodes "
                "receive on their own thread (no Notifier hand-off); what a cycle costs per process is in "
                "docs/cycle-cost.md.")
        elif "misses" in name:
            notes.append(
                f"{name}: {_f(t['value'], t['unit'])}. Bound: one period must hold the three hops ({platform}), "
                "the recorder's receives and every node's sleep and wake-up on one guest CPU: at 1 ms they do "
                "not fit and the nodes fall behind, at 5 ms they fit (table above). Would move: a native kernel "
                "with vcan; or, keeping the paper's 1 ms, a slower clock (clock.time_scale, auto by default: "
                "README, 'Real time on any machine').")
        elif "lateness" in name:
            notes.append(f"{name}: {_f(t['value'], t['unit'])}: the same bound as the misses; a node that falls "
                         "behind is late by the backlog, seconds by the end of the landing.")
        elif name.startswith("bus load"):
            notes.append(f"{name}: {_f(t['value'], '%')}. Bound: three 1 ms frames of DLC 5-8. Would move: "
                         "fewer or shorter frames, or CAN FD.")
    return notes


def run_bench(cfg: BenchConfig, stream=None, profile: bool = False) -> dict:
    from .codec import Codec
    t_start = time.monotonic()
    cfg.out_dir.mkdir(parents=True, exist_ok=True)
    vcan = cfg.bus and vcan_up()

    def say(text: str) -> None:
        if stream is not None:
            print(f"bench: {text} ({time.monotonic() - t_start:.0f} s)", file=stream, flush=True)

    res: dict = {}
    say("in-process landing")
    res["landing"], trace = bench_landing(cfg)
    say("model cost")
    res["models"] = bench_models(cfg, trace)
    say("codec cost")
    res["codec"] = bench_codec(cfg)
    say("platform primitives")
    res["platform"] = bench_platform(cfg, vcan)
    say("lock step (in-process, virtual bus" + (", vcan0)" if vcan else ")"))
    res["lockstep"] = bench_lockstep(cfg, vcan)
    say("real time" + ("" if vcan else ": skipped, no vcan0"))
    res["realtime"] = bench_realtime(cfg, vcan)
    res["bus_load"] = {"analytic": analytic_bus_load(Codec.load())}
    if profile:
        say("profile")
        res["profile"] = profile_landing(cfg)
    results: dict[str, Any] = {
        "schema": SCHEMA,
        "created": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "machine": machine_info(),
        "commit": commit(),
        "repeats": {"micro": cfg.micro_repeats, "landing": cfg.landing_repeats, "bus": cfg.bus_repeats},
        "config": {k: (str(v) if isinstance(v, Path) else v) for k, v in dataclasses.asdict(cfg).items()},
        "results": res,
    }
    results["targets"] = evaluate_targets(res)
    results["notes"] = target_notes(res, results["targets"])
    results["elapsed_s"] = time.monotonic() - t_start
    (cfg.out_dir / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    md = render_markdown(results)
    (cfg.out_dir / "results.md").write_text(md)
    return results


def profile_landing(cfg: BenchConfig) -> dict:
    """pyinstrument over one in-process landing, if installed (`pip install pyinstrument`)."""
    try:
        from pyinstrument import Profiler
    except ImportError:
        return {"skipped": "pyinstrument not installed (.venv/bin/pip install pyinstrument)"}
    from .sim import run_landing
    scn = _load(cfg.landing_sets)
    prof = Profiler(interval=0.0005)
    prof.start()
    run_landing(scn)
    prof.stop()
    path = cfg.out_dir / "raw" / "profile-landing.txt"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(prof.output_text(unicode=False, color=False, show_all=False))
    return {"landing": str(path)}
