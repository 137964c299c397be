"""The targets met or not, and results.md."""

from __future__ import annotations

import os

from abs_hil.analysis.stamp import in_uml
from abs_hil.bench.config import NODES, TARGETS
from abs_hil.bench.stats import spread_of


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
    native = (res.get("native") or {}).get("plain", {}).get("nodes")
    if native:       # the same targets, at time scale 1.0 over udp_multicast on the host
        miss = max((_med(f["miss_per_scheduled"]) or 0.0) for f in native.values())
        p99 = max((_med(f["lateness_p99_s"]) or 0.0) for f in native.values())
        t.append({"target": "native real time at 1.0 (udp_multicast): <= 0.1 % misses (worst node)",
                  "value": miss * 100, "unit": "%", "met": miss <= TARGETS["realtime_1ms_miss_rate"]})
        t.append({"target": "native real time at 1.0 (udp_multicast): p99 lateness < 200 us (worst node)",
                  "value": p99 * 1e6, "unit": "us", "met": p99 < TARGETS["realtime_1ms_lateness_p99_s"]})
    camp = (res.get("engine") or {}).get("campaign")
    if res.get("engine"):
        x = camp["x_scalar"] if camp else None
        t.append({"target": "engine campaign >= 20x the scalar landing (same variants, 2 processes)", "value": x,
                  "unit": "x", "met": None if x is None else x >= TARGETS["engine_x_scalar"]})
        wheels = res["engine"].get("wheels_campaign")
        if wheels:
            x = wheels["x_scalar"]
            t.append({"target": "engine four-wheel campaign (split runway, crosswind) >= 20x the scalar landing "
                                "(same variants, 2 processes)", "value": x, "unit": "x",
                      "met": x >= TARGETS["engine_x_scalar"]})
        eng = res["engine"]
        big = max(eng["one_process"], key=lambda row: row["n"])
        mem = (big["batch_peak_bytes"] + big["n"] * eng["scenario_bytes"]) / 1e9
        t.append({"target": f"engine memory for {big['n']} landings (batch and scenarios) < 2 GB", "value": mem,
                  "unit": "GB", "met": mem < TARGETS["engine_memory_gb_10k"] if big["n"] >= 10000 else None})
    share = res.get("bus_load", {}).get("analytic", {}).get("share_1000000")
    t.append({"target": "bus load < 40 % of 1 Mbit/s (DBC cycle times, worst-case stuffing)",
              "value": None if share is None else share * 100, "unit": "%",
              "met": None if share is None else share < TARGETS["bus_load_share_1mbit"]})
    fd = res.get("bus_load", {}).get("per_wheel_fd", {}).get("share")
    t.append({"target": "per-wheel channels' bus load < 50 % (CAN FD 1 / 5 Mbit/s, DBC cycle times, worst case)",
              "value": None if fd is None else fd * 100, "unit": "%",
              "met": None if fd is None else fd < TARGETS["bus_load_share_per_wheel_fd"]})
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
    for key, label in (("plant", "plant: Plant.advance, per step"),
                       ("plant_wheels", "plant: four wheels on split_mu, per step"),
                       ("controller_ablf", "controller: ABLF step"),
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
    eng = r.get("engine", {})
    if eng:
        L += ["", "## Vectorised engine", "",
              f"Landings per second of `land_batch` in one process against the scalar landing's "
              f"({eng['scalar_landings_per_s']:.2f}/s over {eng['scalar_landings']} landings one after another), "
              f"touchdown {eng['touchdown_mps']:g} m/s, ABLF, ideal actuator, the same run. Memory: tracemalloc's "
              f"peak while the batch lands; each loader-built scenario holds another "
              f"{eng['scenario_bytes'] / 1e3:.1f} kB:", "",
              "| N | wall | landings/s | x scalar | batch peak | with N scenarios |", "|---|---|---|---|---|---|"]
        L += [f"| {row['n']} | {row['wall_s']:.2f} s | {row['landings_per_s']:.2f} | {row['x_scalar']:.1f} | "
              f"{row['batch_peak_bytes'] / 1e6:.1f} MB | "
              f"{(row['batch_peak_bytes'] + row['n'] * eng['scenario_bytes']) / 1e6:.1f} MB |"
              for row in eng["one_process"]]
        for camp in (eng.get("campaign"), eng.get("wheels_campaign")):
            if not camp:
                continue
            L += ["", f"Campaign `{camp['file'].rsplit('/', 1)[-1]}`: {camp['landings']} landings "
                  f"({camp['simulated_s']:.0f} s simulated) in {camp['wall_s']:.1f} s on {camp['jobs']} processes, "
                  f"{camp['landings_per_s']:.2f} landings/s. The scalar landing, over a random sample of "
                  f"{camp['scalar_sample']} of the same variants one after another: "
                  f"{camp['scalar_sample_wall_s']:.1f} s for {camp['scalar_sample_simulated_s']:.0f} s simulated "
                  f"({camp['scalar_sample_landings_per_s']:.2f} landings/s in the sample); "
                  f"per simulated second over the campaign's "
                  f"{camp['scalar_landings_per_s']:.2f} landings/s. The engine: "
                  f"**{camp['x_scalar']:.1f}x** the scalar landing."]
        L.append("")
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
        L.append(f"| {ld['scenario']} | in-process (`abs_hil.rig.sim.run_landing`) | "
                 f"{_cell(ld['x_realtime'], 1, 'x')} | {_cell(ld['wall_s'], 1, 's')} | {_cell(ld['sim_s'], 1, 's')} |")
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

    L += ["", "## Bus load", "", "Worst-case stuffed frame lengths (`abs_hil.bus.load.frame_bits_worst_case`, "
          "as canbusload counts them; a DLC 8 standard frame is 135 bits).", "",
          "| source | frames/s | share of 500 kbit/s | share of 1 Mbit/s |", "|---|---|---|---|"]
    bl = r.get("bus_load", {})
    a = bl.get("analytic")
    if a:
        L.append(f"| DBC cycle times (analytic) | {a['frames_per_s']:.0f} | {a['share_500000'] * 100:.1f} % | "
                 f"{a['share_1000000'] * 100:.1f} % |")
    fd = bl.get("per_wheel_fd")
    if fd:
        L.append(f"| DBC cycle times, per-wheel channels (CAN FD {fd['nominal_bps'] / 1e6:g} / "
                 f"{fd['data_bps'] / 1e6:g} Mbit/s, share of the bus's time) | {fd['frames_per_s']:.0f} | - | "
                 f"{fd['share'] * 100:.1f} % |")
    for p in rt.get("periods", []):
        L.append(f"| recorded, real time {p['period_s'] * 1e3:g} ms frames | {_cell(p['frames_per_s'])} | "
                 f"{_cell(p['share_500000'], 100, '%')} | {_cell(p['share_1000000'], 100, '%')}; at 1 ms: "
                 f"{_cell(p['share_1000000_at_1ms'], 100, '%')} |")
    v = ls.get("vcan", {})
    if v and "runs" in v:
        loads = [run["bus_load"] for run in v["runs"] if "bus_load" in run]
        L.append(f"| recorded, lock step on vcan0 (rate set by the loop) | {_cell(spread_of(loads, 'frames_per_s'))} "
                 f"| {_cell(spread_of(loads, 'share_500000'), 100, '%')} | "
                 f"{_cell(spread_of(loads, 'share_1000000'), 100, '%')} |")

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

    if "native" in r:
        from abs_hil.bench.native import render_native
        L += render_native(r["native"])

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
        if name.startswith("engine campaign"):
            notes.append(f"{name}: {_f(t['value'], 'x')}. Bound: numpy's fixed cost per call (30 calls a step) "
                         "once a batch has shrunk to its long landings, and the landings that never stop, which "
                         "run to plant.max_time_s on the scalar plants. Would move: a compiled step.")
        elif name.startswith("per-wheel"):
            notes.append(f"{name}: {_f(t['value'], '%')}. Bound: a feedback frame per brake every 1 ms, each with "
                         "its nominal-rate arbitration and end. Would move: the four feedbacks in one 32-byte FD "
                         "frame (docs/bus.md), at the cost of one node serving every brake.")
        elif name.startswith("engine four-wheel"):
            notes.append(f"{name}: {_f(t['value'], 'x')}. Bound: numpy's arctan2 (libm's, per element: six a step "
                         "and landing) and about 200 calls a step on the wheel-by-wheel arrays. Would move: a "
                         "compiled step.")
        elif name.startswith("plant"):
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
        elif name.startswith("native"):
            nodes = (res.get("native") or {}).get("plain", {}).get("nodes", {})
            cpu = {n: _med(f.get("cpu_per_cycle_s")) for n, f in nodes.items()}
            total = sum(v for v in cpu.values() if v) * 1e6
            notes.append(
                f"{name}: {_f(t['value'], t['unit'])}. Bound: the CPU the three nodes take per 1 ms cycle, "
                + ", ".join(f"{n} {_f((v or 0) * 1e6, 'us')}" for n, v in cpu.items())
                + f" ({_f(total, 'us')} in all, beside the recorder's receives of every frame), on "
                f"{os.cpu_count()} CPUs shared with whatever else runs; python-can's receive path (udp_multicast "
                "delivers every frame to every node: no kernel filter) and the models are the largest shares "
                "of a cycle (the profile above). Would move: an idle machine with a core per node "
                "(clock.cpus), fewer frames per cycle, a compiled plant step and BLDC model.")
        elif "misses" in name:
            notes.append(
                f"{name}: {_f(t['value'], t['unit'])}. Bound: one period must hold the three hops ({platform}), "
                "the recorder's receives and every node's sleep and wake-up on one guest CPU: at 1 ms they do "
                "not fit and the nodes fall behind, at 5 ms they fit (table above). Would move: a native kernel "
                "with vcan; or, keeping the paper's 1 ms, a slower clock (clock.time_scale, auto by default: "
                "docs/bus.md, 'Real time on any machine').")
        elif "lateness" in name:
            notes.append(f"{name}: {_f(t['value'], t['unit'])}: the same bound as the misses; a node that falls "
                         "behind is late by the backlog, seconds by the end of the landing.")
        elif name.startswith("bus load"):
            notes.append(f"{name}: {_f(t['value'], '%')}. Bound: three 1 ms frames of DLC 5-8. Would move: "
                         "fewer or shorter frames, or CAN FD.")
    return notes
