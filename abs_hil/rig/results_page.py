"""docs/results.md, generated: every table from a committed run, each with its run's commit, machine and date.

Two steps, both in `make docs`:
  python -m abs_hil.rig.results_page --sim    the in-process landings the page quotes -> docs/sim/sim.json
  python -m abs_hil.rig.results_page          docs/results.md from the committed runs: docs/sim/sim.json,
                                              docs/paper/report.json, bench/native/results.json,
                                              docs/campaigns/robustness/campaign.json and .md (its
                                              table of the laws as it stands), docs/faults.md
The page quotes no figure that these files do not hold; tests/test_generated_docs.py holds the committed
page equal to what they give, and docs/sim/sim.json's paper landing to today's `sim`.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from abs_hil.analysis.runfolder import write_json
from abs_hil.analysis.stamp import stamp, stamp_line
from abs_hil.analysis.summary import summarize
from abs_hil.config.scenario import load_scenario
from abs_hil.rig.sim import run_landing

ROOT = Path(__file__).resolve().parents[2]
SIM_JSON = Path("docs/sim/sim.json")
PAGE = Path("docs/results.md")

# (key, what the page calls it, scenario, --set lines): the in-process landings the page quotes
SIM_LANDINGS: tuple[tuple[str, str, str | None, tuple[str, ...]], ...] = (
    ("ideal", "`abs-hil sim --set actuator.model=ideal`", None, ("actuator.model=ideal",)),
    ("bldc", "`abs-hil sim` (BLDC actuator)", None, ()),
    ("pbm", "`abs-hil sim --set controller.type=pbm` (BLDC; paper-row gains, `docs/pbm.md`)", None,
     ("controller.type=pbm",)),
    ("pbm_mid", "`abs-hil sim --set controller.type=pbm --set controller.pbm.slip_speed_setpoint_mps=7.5` "
     "(PBM's mid-speed tuning)", None, ("controller.type=pbm", "controller.pbm.slip_speed_setpoint_mps=7.5")),
    *((f"split_{law}_{mode}", f"{law} {mode}", "scenarios/split_mu.yaml",
       (f"controller.type={law}", f"controller.channels={mode}"))
      for law in ("ablf", "pbm") for mode in ("single", "individual", "paired")),
)
SUMMARY_KEYS = ("stopped", "stop_time_s", "stop_distance_m", "max_slip_after_1s", "time_in_region_s", "max_abs_y_m",
                "max_abs_psi_deg", "peak_brake_temp_c", "brakes_hot", "runway_excursion",
                "antiskid_efficiency_torque", "antiskid_efficiency_slip")


def sim_figures() -> dict:
    """Land SIM_LANDINGS in process: their summaries' figures, stamped."""
    rows = {}
    for key, label, path, sets in SIM_LANDINGS:
        scn = load_scenario(path, list(sets))
        landing = run_landing(scn)
        s = summarize(landing.trace, scn, stopped=landing.stopped, source="sim", reason=landing.reason)
        rows[key] = {"label": label, "scenario": path or "scenarios/paper.yaml", "sets": list(sets),
                     **{k: s.get(k) for k in SUMMARY_KEYS}}
    return {"stamp": stamp(), "landings": rows}


def _load(root: Path, rel: str) -> dict | None:
    p = root / rel
    return json.loads(p.read_text()) if p.is_file() else None


def _pct(a: float, b: float) -> str:
    return f"{(a / b - 1.0) * 100:+.1f} %"


def _deep(row: dict) -> float:
    return float((row.get("time_in_region_s") or {}).get("deep", 0.0))


def _sim_section(sim: dict, paper: dict | None) -> list[str]:
    rows = sim["landings"]
    out = ["## In one process (`abs-hil sim`)", "",
           "The rig's discrete timing in one process: 20 us plant step, 1 ms frames and control. "
           + stamp_line(sim["stamp"]).replace("Measured at", "Landed at").split(";")[0] + ".", "",
           "| command | stop time | stop distance | max slip after 1 s | deep slip |", "|---|---|---|---|---|"]
    if paper is not None:
        p = paper["paper"]["ablf"]
        out.append(f"| paper (Table 3), ABLF | {p['stop_time_s']:g} s | {p['stop_distance_m']:g} m | — | none |")
    for key in ("ideal", "bldc", "pbm", "pbm_mid"):
        r = rows[key]
        out.append(f"| {r['label']} | {r['stop_time_s']:.2f} s | {r['stop_distance_m']:.1f} m | "
                   f"{r['max_slip_after_1s']:.4f} | {_deep(r):.2f} s |")
    if paper is not None:
        p, b = paper["paper"]["ablf"], rows["bldc"]
        out += ["", f"The BLDC landing is {_pct(b['stop_time_s'], p['stop_time_s'])} in time and "
                f"{_pct(b['stop_distance_m'], p['stop_distance_m'])} in distance from the paper's ABLF row: what "
                "this model gives with these parameters (an independent explicit-Euler run gives 17.7 s / 645 m, "
                "`../shared/notes/model-errata.md`). Lock step over a bus equals `sim` with the DBC's encoding to "
                "1 us and 0.01 m (tests/test_nodes_virtual.py, tests/test_rig_vcan.py)."]
    return out


def _paper_section(rep: dict) -> list[str]:
    a, b, p = rep["ablf"], rep["pbm"], rep["paper"]

    def yes(v: bool) -> str:
        return "yes" if v else "no"
    ratios = rep["ratios_pbm_over_ablf"]
    scale = (f"time scale {a['time_scale']:g} / {b['time_scale']:g}, "
             f"{'held' if a['realtime_held'] and b['realtime_held'] else 'NOT held'}")
    return ["## ABLF against PBM over the bus (Table 3, Figures 6-11)", "",
            "`make compare` (`scripts/vcan_exec.sh .venv/bin/python -m abs_hil compare`) lands the paper scenario "
            "with both laws over vcan0 in real time and writes `report.md`, `report.json` and the figures; "
            f"`docs/paper/` holds one such run ({scale}, {a['actuator'].upper()} actuator). "
            + stamp_line(rep["stamp"]), "",
            "| | ABLF (rig) | PBM (rig) | ABLF (paper) | PBM (paper) |", "|---|---|---|---|---|",
            f"| tracks lambda* without steady-state error | {yes(a['tracks_slip'])} | {yes(b['tracks_slip'])} | "
            f"{yes(p['ablf']['tracks_slip'])} | {yes(p['pbm']['tracks_slip'])} |",
            f"| tracks mu* without steady-state error | {yes(a['tracks_mu'])} | {yes(b['tracks_mu'])} | "
            f"{yes(p['ablf']['tracks_mu'])} | {yes(p['pbm']['tracks_mu'])} |",
            f"| stop time | {a['stop_time_s']:.2f} s | {b['stop_time_s']:.2f} s | {p['ablf']['stop_time_s']:g} s | "
            f"{p['pbm']['stop_time_s']:g} s |",
            f"| stop distance | {a['stop_distance_m']:.1f} m | {b['stop_distance_m']:.1f} m | "
            f"{p['ablf']['stop_distance_m']:g} m | {p['pbm']['stop_distance_m']:g} m |",
            f"| only healthy and light regions | {yes(a['only_healthy_light'])} | "
            f"{yes(b['only_healthy_light'])}{'' if b['only_healthy_light'] else f' ({_deep(b):.1f} s deep)'} | "
            f"{yes(p['ablf']['only_healthy_light'])} | {yes(p['pbm']['only_healthy_light'])} |",
            f"| antiskid efficiency, torque / slip method (AMC 25.109(c)(2), docs/efficiency.md) | "
            f"{a['antiskid_efficiency_torque']:.3f} / {a['antiskid_efficiency_slip']:.3f} | "
            f"{b['antiskid_efficiency_torque']:.3f} / {b['antiskid_efficiency_slip']:.3f} | | |",
            f"| PBM/ABLF time, distance | | {ratios['stop_time_s']['rig']:.2f}, {ratios['stop_distance_m']['rig']:.2f} "
            f"| | {ratios['stop_time_s']['paper']:.2f}, {ratios['stop_distance_m']['paper']:.2f} |", "",
            f"ABLF is {_pct(a['stop_time_s'], p['ablf']['stop_time_s'])} / "
            f"{_pct(a['stop_distance_m'], p['ablf']['stop_distance_m'])} from the paper's ABLF row, PBM "
            f"{_pct(b['stop_time_s'], p['pbm']['stop_time_s'])} / "
            f"{_pct(b['stop_distance_m'], p['pbm']['stop_distance_m'])} from its PBM row. PBM's gains "
            "(`docs/pbm.md`) keep the classic structure (a constant slip-velocity set point of 5 m/s, bias "
            "modulation, lead); they brake less hard than the mid-speed tuning in the table above.", "",
            *(f"![Fig. {n}](paper/figures/{f})" for n, f in
              ((6, "fig6_slip.png"), (7, "fig7_mu.png"), (8, "fig8_speeds.png"), (9, "fig9_distance.png"),
               (10, "fig10_torque.png"), (11, "fig11_contour.png"))), "",
            "Fig. 11 plots the (slip, mu) pairs of the PLANT_Diag instants only: each pair is of one instant. "
            "`abs-hil plot RUN_DIR ...` draws the same figures for any run folder, `sim` runs included."]


def _native_section(bench: dict) -> list[str]:
    nat = bench["results"]["native"]
    plain, m = nat["plain"], bench["machine"]
    us = 1e6

    def cell(d: dict, k: str) -> float:
        return d[k]["median"] * us
    out = ["## Real time at 1.0 on a native bus (udp_multicast)", "",
           f"`make bench`'s native part (`abs-hil bench --only native`, in a network namespace of its own): "
           f"{nat['scenario']}; medians of {bench['repeats']['bus']} landings, each node where the OS puts it. "
           f"Commit {bench['commit']}, {bench['created'][:16]} UTC, {m['cpu_model']}, {m['cores']} cores, "
           f"{m['environment']}.", "",
           "| node | misses / scheduled | lateness p50 / p99 / max | execution p50 / p99 |", "|---|---|---|---|"]
    for n, st in plain["nodes"].items():
        out.append(f"| {n} | {st['miss_per_scheduled']['median'] * 100:.3f} % | {cell(st, 'lateness_p50_s'):.0f} / "
                   f"{cell(st, 'lateness_p99_s'):.0f} / {cell(st, 'lateness_max_s'):.0f} us | "
                   f"{cell(st, 'exec_p50_s'):.0f} / {cell(st, 'exec_p99_s'):.0f} us |")
    land = plain.get("landing") or {}
    if land:
        out += ["", f"The landing against `sim` of the same loop ({land['sim_stop_time_s']:.3f} s / "
                f"{land['sim_stop_distance_m']:.1f} m): stop time {land['stop_time_dev']['median'] * 100:+.3f} %, "
                f"distance {land['stop_distance_dev']['median'] * 100:+.3f} % (medians)."]
    auto = nat.get("auto") or {}
    if auto.get("reason"):
        out += ["", f"`clock.time_scale: auto` there picks {float(auto['time_scale'])}: {auto['reason']}."]
    out += ["", "docs/realtime.md holds what was cut to get there and the loaded-host runs."]
    return out


def _split_section(sim: dict) -> list[str]:
    rows = sim["landings"]

    def cell(r: dict) -> str:
        parts = [f"{r['stop_time_s']:.2f} s / {r['stop_distance_m']:.1f} m", f"{r['max_abs_y_m']:.2f} m",
                 f"{r['max_abs_psi_deg']:.2f} deg", f"{r['peak_brake_temp_c']:.0f} C"]
        if r["brakes_hot"]:
            parts.append("BRAKES HOT")
        if r["runway_excursion"]:
            parts.append("OFF THE RUNWAY")
        return ", ".join(parts) if r["stopped"] else f"not stopped ({r['stop_distance_m']:.0f} m)"
    out = ["## The aircraft on its gear: split friction by channel mode", "",
           "`abs-hil sim scenarios/split_mu.yaml --set controller.channels=individual` (or `single`, `paired`; in "
           "process, BLDC; dry asphalt on the right, wet with an icy stretch from 150 m to 400 m on the left). Each "
           "cell: stop time / distance, max abs(y), max abs(psi), peak brake temperature; docs/aircraft.md has every "
           "law, the crosswind, the figures per wheel and the same landings over vcan0 in lock step (equal to these, "
           "as lock step equals `sim` with the DBC's encoding).", "",
           "| law | single (default) | individual | paired (1-3, 2-4) |", "|---|---|---|---|"]
    for law, name in (("ablf", "ABLF"), ("pbm", "PBM")):
        cells = [cell(rows[f"split_{law}_{mode}"]) for mode in ("single", "individual", "paired")]
        out.append(f"| {name} | " + " | ".join(cells) + " |")
    return out


def _campaign_section(c: dict, md: str) -> list[str]:
    """The campaign report's own table of the laws (abs_hil/campaign/run.py writes it), as it stands."""
    lines = md.splitlines()
    first = next((i for i, line in enumerate(lines) if line.startswith("| law |")), None)
    table = []
    if first is not None:
        for line in lines[first:]:
            if not line.startswith("|"):
                break
            table.append(line)
    return ["## The robustness campaign", "",
            f"`make campaign` (`campaigns/robustness.yaml`, {c['landings']} landings in the vectorised engine, "
            f"{c['wall_s']:.1f} s; `docs/campaigns/robustness/`, docs/campaigns.md). " + stamp_line(c["stamp"]), "",
            *table]


def _faults_section(md: str) -> list[str]:
    stamp_m = re.search(r"^Measured at commit .*$", md, re.M)
    results = re.findall(r"\| (pass|FAIL|fail)\s*\|\s*$", md, re.M)
    passed = sum(1 for r in results if r == "pass")
    return ["## The fault-injection matrix", "",
            f"`make faults` (docs/faults.md): {passed} of {len(results)} rows pass. "
            + (stamp_m.group(0) if stamp_m else "")]


def render(root: Path = ROOT) -> str:
    """docs/results.md from the committed runs under `root`."""
    sim = _load(root, str(SIM_JSON))
    paper = _load(root, "docs/paper/report.json")
    bench = _load(root, "bench/native/results.json")
    campaign = _load(root, "docs/campaigns/robustness/campaign.json")
    campaign_md = root / "docs/campaigns/robustness/campaign.md"
    faults = root / "docs/faults.md"
    lines = ["# Results", "",
             "Generated by `make docs` (`python -m abs_hil.rig.results_page`) from the committed runs; each section "
             "names its run's commit, machine and date. Absolute times on machines of this kind vary about 3x from "
             "day to day: compare figures of one run with each other.", ""]
    for section in ((_sim_section(sim, paper) if sim else None), (_paper_section(paper) if paper else None),
                    (_native_section(bench) if bench else None), (_split_section(sim) if sim else None),
                    (_campaign_section(campaign, campaign_md.read_text()) if campaign and campaign_md.is_file()
                     else None),
                    (_faults_section(faults.read_text()) if faults.is_file() else None)):
        if section:
            lines += [*section, ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m abs_hil.rig.results_page", description=__doc__.splitlines()[0])
    ap.add_argument("--sim", action="store_true", help=f"land the page's in-process landings into {SIM_JSON} first")
    args = ap.parse_args(argv)
    if args.sim:
        (ROOT / SIM_JSON).parent.mkdir(parents=True, exist_ok=True)
        write_json(ROOT / SIM_JSON, sim_figures())
    (ROOT / PAGE).write_text(render())
    print(f"wrote {PAGE}" + (f" and {SIM_JSON}" if args.sim else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
