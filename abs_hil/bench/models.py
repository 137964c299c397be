"""Model and codec cost: plant step, control laws, actuators, encode/decode and the E2E CRC; the
in-process landing."""

from __future__ import annotations

import time
from typing import Any, Iterable

import numpy as np

from abs_hil.bench.config import FEEDBACK_NAME, SPEEDS_NAME, BenchConfig
from abs_hil.bench.stats import per_call_us, spread


def paper_scenario(sets: Iterable[str] = ()):
    from abs_hil.config.scenario import load_scenario
    return load_scenario(None, list(sets))


def bench_landing(cfg: BenchConfig) -> tuple[dict, dict]:
    """The in-process paper landing; returns (figures, the last landing's trace for the models)."""
    from abs_hil.rig.sim import run_landing
    scn = paper_scenario(cfg.landing_sets)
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
    from plant_node.plant import make_plant
    scn = paper_scenario()
    steps = scn.plant.steps_per_frame
    frames = max(1, cfg.plant_steps // steps)
    torques = trace["torque_nm"].tolist()
    torques = (torques * (frames // max(1, len(torques)) + 1))[:frames]
    speeds, refs = _trace_inputs(trace, scn)
    out = {}

    dt_us = scn.plant.dt_s * 1e6

    def plant_row(plant_scn, per_wheel: bool, what: str) -> dict:
        per_step = []
        for _ in range(cfg.micro_repeats):
            plant = make_plant(plant_scn)
            advance, n = plant.advance, len(plant.places)
            t0 = time.perf_counter()
            for tq in torques:
                advance([tq] * n if per_wheel else tq, steps)
            per_step.append((time.perf_counter() - t0) / (frames * steps) * 1e6)
        return {"what": what.format(n=n), "us_per_step": spread(per_step, "us"), "period_us": dt_us,
                "ratio": spread([c / dt_us for c in per_step])}
    out["plant"] = plant_row(scn, False, f"Plant.advance, {frames} frames x {steps} steps, torque from the landing")
    # The aircraft on its gear: four wheels, each its own state on scenarios/split_mu.yaml's split
    # runway, with the lateral and yaw motion (the plant node's step with a channel per wheel)
    from abs_hil.config.scenario import load_scenario
    out["plant_wheels"] = plant_row(load_scenario("split_mu"), True,
                                    f"Plant.advance on split_mu, {{n}} wheels, {frames} frames x {steps} steps, "
                                    f"each wheel the paper landing's torque")

    for ctype in ("ablf", "pbm"):
        key = f"controller_{ctype}"
        try:
            s = paper_scenario([f"controller.type={ctype}"])
            costs = []
            for _ in range(cfg.micro_repeats):
                law = make_controller(s.controller, s.plant.stop_speed_mps, s.controller.period_s)
                costs.append(per_call_us(law.step, speeds, cfg.step_calls))
        except Exception as exc:     # e.g. a law not in this checkout
            out[key] = {"skipped": f"{type(exc).__name__}: {exc}"}
            continue
        period_us = s.controller.period_s * 1e6
        out[key] = {"what": f"{ctype.upper()} step, speeds from the landing", "us_per_step": spread(costs, "us"),
                    "period_us": period_us, "ratio": spread([c / period_us for c in costs])}

    for model in ("ideal", "bldc"):
        s = paper_scenario([f"actuator.model={model}"])
        cycle = s.plant.frame_period_s
        costs = []
        for _ in range(cfg.micro_repeats):
            act = make_actuator(s.actuator, cycle)
            costs.append(per_call_us(act.step, refs, cfg.step_calls))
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

    from abs_hil.bus import codec as codec_mod
    from abs_hil.bus.codec import Codec
    from abs_hil.bus.e2e import _crc_of_crccheck, crc_of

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
                    e = per_call_us(enc.encode, [(signals,)], cfg.codec_calls)
                    msg = enc.encode(signals)
                    d = per_call_us(codec.decode, [(msg,)], cfg.codec_calls)
                finally:
                    codec_mod.crc_of = crc_of
                runs.setdefault((name, f"encode_{path}"), []).append(e)
                runs.setdefault((name, f"decode_{path}"), []).append(d)
        for key in hot:
            hot[key].append(float(np.mean([runs[(n, key)][-1] for n in HOT])))
    for (name, key), vals in runs.items():
        per_msg.setdefault(name, {})[key] = spread(vals, "us")
    payload = bytes(range(1, 8))      # a DLC 8 frame's payload after the CRC byte
    crc_table = [per_call_us(crc_of, [(0x120, payload)], cfg.codec_calls) for _ in range(cfg.micro_repeats)]
    crc_loop = [per_call_us(_crc_of_crccheck, [(0x120, payload)], cfg.codec_calls)
                for _ in range(cfg.micro_repeats)]
    out = {"hot_frames": list(HOT), "per_message": per_msg,
           **{f"hot_{k}": spread(v, "us") for k, v in hot.items()},
           "crc_table": spread(crc_table, "us"), "crc_crccheck": spread(crc_loop, "us"),
           "kept": "layout + table CRC (identical to cantools + crccheck: tests/test_bench.py)"}
    return out


def profile_landing(cfg: BenchConfig) -> dict:
    """pyinstrument over one in-process landing, if installed (`pip install pyinstrument`)."""
    try:
        from pyinstrument import Profiler
    except ImportError:
        return {"skipped": "pyinstrument not installed (.venv/bin/pip install pyinstrument)"}
    from abs_hil.rig.sim import run_landing
    scn = paper_scenario(cfg.landing_sets)
    prof = Profiler(interval=0.0005)
    prof.start()
    run_landing(scn)
    prof.stop()
    path = cfg.out_dir / "raw" / "profile-landing.txt"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(prof.output_text(unicode=False, color=False, show_all=False))
    return {"landing": str(path)}
