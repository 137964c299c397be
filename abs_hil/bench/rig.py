"""Bus runs: lock-step over vcan0, over python-can's virtual bus and in-process, and real time at each frame period."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Sequence

from abs_hil.bench.buslog import latency_figures, log_frames, measured_bus_load
from abs_hil.bench.config import BITRATES_BPS, FEEDBACK_NAME, NODES, SPEEDS_NAME, BenchConfig
from abs_hil.bench.models import paper_scenario
from abs_hil.bench.stats import spread, spread_of
from abs_hil.node.link import MAX_TIME_REACHED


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
    from abs_hil.bus.codec import Codec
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
    from abs_hil.rig.sim import run_landing
    scn = paper_scenario(cfg.bus_sets())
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
    (abs_hil/rig/virtual.py, as tests/test_nodes_virtual.py runs them)."""
    from abs_hil.analysis.buslog import read_log
    from abs_hil.analysis.summary import summarize
    from abs_hil.bus.codec import Codec
    from abs_hil.rig.virtual import land_on_virtual_bus

    channel = f"abs-hil-bench-{os.getpid()}-{i}"
    sets = ["clock.mode=lockstep", *cfg.bus_sets(), "can.interface=virtual", f"can.channel={channel}",
            f"plant.max_time_s={cfg.virtual_sim_s}"]
    scn = paper_scenario(sets)
    codec = Codec.load()
    out_dir = cfg.out_dir / "raw" / f"virtual-{i}"
    shutil.rmtree(out_dir, ignore_errors=True)
    out_dir.mkdir(parents=True)
    log_path = out_dir / "bus.log"
    results, wall = land_on_virtual_bus(scn, codec, log_path)
    reason = str(results["plant"].get("exit_reason"))
    done = reason == "stopped" or reason.startswith(MAX_TIME_REACHED)   # the planned end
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
            nodes[n] = {"miss_rate": spread_of(st, "miss_rate"),
                        "miss_per_scheduled": spread([s_.get("deadline_misses", 0) / c if c else None
                                                      for s_, c in zip(st, sched)]),
                        "lateness_p50_s": spread_of(st, "lateness_p50_s", "s"),
                        "lateness_p99_s": spread_of(st, "lateness_p99_s", "s"),
                        "lateness_max_s": spread_of(st, "lateness_max_s", "s"),
                        "cycles": spread_of(st, "cycles")}
        loads = [r["bus_load"] for r in ok]
        out["periods"].append({
            "period_s": p, "sets": _realtime_sets(p), "nodes": nodes,
            "latency_p50_s": spread([r["latency"]["p50_s"] for r in ok], "s"),
            "latency_p99_s": spread([r["latency"]["p99_s"] for r in ok], "s"),
            "latency_max_s": spread([r["latency"]["max_s"] for r in ok], "s"),
            "latency_unmatched": spread([r["latency"]["unmatched"] for r in ok]),
            "stop_time_s": spread([r["summary"]["stop_time_s"] for r in ok], "s"),
            "frames_per_s": spread_of(loads, "frames_per_s"),
            **{f"share_{b}": spread_of(loads, f"share_{b}") for b in BITRATES_BPS},
            # every frame's rate scales with 1/period: the share the same schedule would take at 1 ms
            "share_1000000_at_1ms": spread([ld["share_1000000"] * p / 1e-3 for ld in loads]),
            "runs": [_lean(r) for r in rs],
            "failed": [{"dir": r["dir"], "rc": r["rc"], "error": r.get("error")} for r in rs if "stats" not in r],
        })
    return out
