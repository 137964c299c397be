"""Replaying a campaign's worst landings over the bus: each of the K worst variants re-landed by the
three node processes, in lock step and in scaled real time, beside the engine's result. A bus
landing that differs from the engine by more than 1 % in stop time or distance is flagged."""

from __future__ import annotations

import logging
from pathlib import Path

from abs_hil.analysis.runfolder import new_run_dir, write_json
from abs_hil.campaign.spec import Campaign, scenario_of
from abs_hil.config.scenario import from_mapping
from abs_hil.exit_status import ExitStatus

log = logging.getLogger(__name__)

TOLERANCE = 0.01
EFFICIENCY = ("antiskid_efficiency_torque", "antiskid_efficiency_slip")
# A real-time replay that the host stalled (exit 5) takes the rig's own remedy, a lower time scale:
# at most this many more tries, each at half the scale before (the vcan tests do the same).
RETRIES = 2


def replay(c: Campaign, result: dict, k: int, out_dir: Path, caught: list | None = None) -> list[dict]:
    from abs_hil.rig.calibration import TimeScale, resolve_time_scale
    from abs_hil.rig.orchestrator import run_rig

    rows: list[dict] = []
    scale = None
    out_dir.mkdir(parents=True, exist_ok=True)
    for w in result["worst"][:k]:
        variant = {key: w[key] for key in c.vary}
        scn = scenario_of(c, variant)
        for mode in ("lockstep", "realtime"):
            if caught:
                break
            s_mode = from_mapping(scn.as_dict(), [f"clock.mode={mode}"])
            if mode == "realtime" and scale is None:
                scale = resolve_time_scale(s_mode, out_dir / "calibration")   # one scale for every replay
            # (a real-time try the host stalled is landed again at half the scale, and the replays
            # after it keep the lower scale: the host is busier)
            tries: list[dict] = []
            while True:
                suffix = f"-{len(tries) + 1}" if tries else ""
                run_dir = new_run_dir(f"landing{w['landing']}", mode,
                                      out_dir / f"landing{w['landing']}-{mode}{suffix}")
                summary, code = run_rig(s_mode, run_dir, progress=False,
                                        time_scale=scale if mode == "realtime" else None)
                if scale is None or mode != "realtime" or code != ExitStatus.REALTIME_NOT_HELD \
                        or len(tries) == RETRIES:
                    break
                tries.append({"time_scale": scale.value, "reason": summary.get("reason")})
                scale = TimeScale(scale.value / 2, "set", f"time scale {scale.value / 2:g} (half of "
                                  f"{scale.value:g}, where real time was not held)")
                log.info("replay landing %s: real time not held at %g; again at %g", w["landing"],
                         tries[-1]["time_scale"], scale.value)
            dev = {key: (summary[key] - w[key]) / w[key] if summary.get(key) is not None and w[key] else None
                   for key in ("stop_time_s", "stop_distance_m")}
            # A landing the engine did not stop either (exit 1) is compared like any other.
            flagged = code not in (ExitStatus.OK, ExitStatus.RESULT_FAILED) or \
                any(d is None or abs(d) > TOLERANCE for d in dev.values())
            rows.append({"landing": w["landing"], "mode": mode, "exit_code": code, "engine": {
                key: w.get(key) for key in ("stop_time_s", "stop_distance_m", "max_slip_after_1s", *EFFICIENCY)},
                "bus": {key: summary.get(key) for key in ("stop_time_s", "stop_distance_m", "max_slip_after_1s",
                                                          "realtime_held", "time_scale", *EFFICIENCY)},
                "deviation": dev, "flagged": flagged, "run_dir": str(run_dir), "tries": tries})
            log.info("replay landing %s %s: %s", w["landing"], mode,
                     "FLAGGED" if flagged else f"within {TOLERANCE:.0%} of the engine")
    write_json(out_dir / "replay.json", {"tolerance": TOLERANCE, "replays": rows})
    (out_dir / "replay.md").write_text(markdown(rows))
    return rows


def markdown(rows: list[dict]) -> str:
    lines = ["# Worst landings replayed over the bus", "",
             f"Each beside the engine's result; flagged: a bus landing more than {TOLERANCE:.0%} off in stop time "
             "or distance, or one that did not complete.", "",
             "Antiskid efficiency: AMC 25.109(c)(2)'s torque / slip method (docs/efficiency.md), the engine's from its "
             "arrays, the bus run's from its decoded bus log.", "",
             "| landing | mode | engine: stop | bus: stop | deviation (time, distance) | efficiency engine | "
             "efficiency bus | result |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        e, b, d = r["engine"], r["bus"], r["deviation"]
        bus = (f"{b['stop_time_s']:.2f} s / {b['stop_distance_m']:.1f} m" if b["stop_time_s"] is not None else "-")
        lines.append(f"| {r['landing']} | {r['mode']} | {e['stop_time_s']:.2f} s / {e['stop_distance_m']:.1f} m | "
                     f"{bus} | {_pct(d['stop_time_s'])}, {_pct(d['stop_distance_m'])} | {_efficiency(e)} | "
                     f"{_efficiency(b)} | "
                     f"{'FLAGGED (exit ' + str(r['exit_code']) + ')' if r['flagged'] else 'agrees'}"
                     f"{_tries(r)} |")
    return "\n".join(lines) + "\n"


def _tries(r: dict) -> str:
    """Where the host stalled a real-time replay first: the scales it was not held at."""
    tried = r.get("tries") or []
    if not tried:
        return ""
    scales = " nor ".join(f"{t['time_scale']:g}" for t in tried)
    last = r["bus"].get("time_scale")
    return (f"; at time scale {last:g}" if last is not None else "; then") + f", real time not held at {scales}"


def _efficiency(side: dict) -> str:
    return " / ".join("-" if side.get(k) is None else f"{side[k]:.3f}" for k in EFFICIENCY)


def _pct(d: float | None) -> str:
    return "-" if d is None else f"{d * 100:+.2f} %"
