"""`abs-hil`: the rig's command line (sim, and the bus commands as they land)."""

from __future__ import annotations

import argparse
import sys
from typing import Any
from pathlib import Path

from .bus import BusError
from .calibration import CalibrationError
from .codec import DbcError
from .params import ScenarioError


def _scenario_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", nargs="?", default=None,
                   help="scenario YAML, or a name under scenarios/ (default: paper)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one value, e.g. --set controller.type=pbm (repeatable)")
    p.add_argument("--out", default=None, help="run folder (default: runs/<timestamp>-<scenario>-<controller>)")


def _sim_into(scn, run_dir: Path) -> tuple[dict, int]:
    """Land in-process into run_dir (trace.csv, summary.json); returns (summary, code) like run_rig."""
    from .runfolder import write_json
    from .sim import run_landing, write_trace_csv
    from .summary import summarize

    landing = run_landing(scn)
    write_trace_csv(run_dir / "trace.csv", landing.trace)
    summary = summarize(landing.trace, scn, stopped=landing.stopped, source="sim", reason=landing.reason)
    write_json(run_dir / "summary.json", summary)
    return summary, 0 if landing.stopped else 1


def cmd_sim(args: argparse.Namespace) -> int:
    from .runfolder import new_run_dir
    from .scenario import load_scenario
    from .summary import one_line

    scn = load_scenario(args.scenario, args.overrides)
    run_dir = new_run_dir(scn.name, scn.controller.type, args.out)
    summary, code = _sim_into(scn, run_dir)
    print(f"{one_line(summary)}  [{run_dir}]")
    return code


def cmd_run(args: argparse.Namespace) -> int:
    from .orchestrator import NODES, check_only, run_rig
    from .runfolder import new_run_dir
    from .scenario import load_scenario
    from .summary import one_line

    scn = load_scenario(args.scenario, args.overrides)
    only = tuple(n.strip() for n in args.only.split(",")) if args.only else NODES
    check_only(scn, only)          # before a run folder exists
    run_dir = new_run_dir(scn.name, scn.controller.type, args.out)
    summary, code = run_rig(scn, run_dir, progress=not args.quiet, only=only)
    print(f"{one_line(summary)}  [{run_dir}]")
    if code:
        print(f"abs-hil: error: run incomplete: {summary['reason']}", file=sys.stderr)
    return code


def cmd_plot(args: argparse.Namespace) -> int:
    from .figures import draw_all, load_run

    runs = []
    for d in args.run_dirs:
        d = Path(d)
        missing = [f for f in ("trace.csv", "summary.json") if not (d / f).is_file()]
        if missing:
            print(f"abs-hil: error: {d}: not a run folder (missing {', '.join(missing)})", file=sys.stderr)
            return 2
        runs.append(load_run(d))
    out = Path(args.out) if args.out else Path(args.run_dirs[0]) / "figures"
    for png in draw_all(runs, out):
        print(png)
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from .figures import load_run
    from .report import make_report, table3_markdown
    from .runfolder import new_run_dir
    from .scenario import load_scenario
    from .summary import one_line

    overrides = list(args.overrides) + (["clock.mode=lockstep"] if args.lockstep else [])
    scenarios = {c: load_scenario(args.scenario, overrides + [f"controller.type={c}"]) for c in ("ablf", "pbm")}
    name = scenarios["ablf"].name
    root = new_run_dir("compare", name, args.out)    # runs/<timestamp>-compare-<scenario>/
    from .orchestrator import interrupted, run_rig, stop_signals
    codes = {}
    with stop_signals() as caught:   # a signal ends the run under way, and no other starts
        if not args.sim:   # one time scale for both laws, measured once
            from .calibration import resolve_time_scale
            scale = resolve_time_scale(scenarios["ablf"], root / "calibration")
        for c, scn in scenarios.items():
            if caught:
                reason, codes[c] = interrupted(caught)
                print(f"abs-hil: error: {reason}: no {c} run", file=sys.stderr)
                continue
            run_dir = new_run_dir(name, c, root / c)
            if args.sim:
                summary, code = _sim_into(scn, run_dir)
            else:
                summary, code = run_rig(scn, run_dir, progress=not args.quiet, time_scale=scale)
            codes[c] = code
            print(f"{one_line(summary)}  [{run_dir}]", file=sys.stderr)
            if code:
                print(f"abs-hil: error: {c} run incomplete: {summary['reason']}", file=sys.stderr)
    missing = [c for c in codes if not (root / c / "trace.csv").is_file()]
    if missing:
        print(f"abs-hil: error: no trace from the {', '.join(missing)} run; no report", file=sys.stderr)
        return next((code for code in codes.values() if code), 1)
    rep = make_report(load_run(root / "ablf"), load_run(root / "pbm"), root, name)
    print(table3_markdown(rep))
    acc = rep["acceptance"]
    dev = rep["ablf_deviation_pct"]
    print(f"\nABLF vs paper: stop time {dev['stop_time_s']:+.1f} %, distance {dev['stop_distance_m']:+.1f} % "
          f"(tolerance {acc['tolerance_pct']:g} %): {'PASS' if acc['pass'] else 'FAIL'}  [{root / 'report.md'}]")
    return next((code for code in codes.values() if code), 0)


def cmd_faults(args: argparse.Namespace) -> int:
    import time as _time

    from .campaign import markdown, run_campaign
    from .runfolder import new_run_dir
    from .scenario import load_scenario

    scn = load_scenario(args.scenario, args.overrides)
    out = new_run_dir(scn.name, "faults", args.out)
    t0 = _time.monotonic()
    result = run_campaign(scn, out, args.only)
    print(markdown(result))
    print(f"abs-hil faults: {len(result['rows'])} rows in {_time.monotonic() - t0:.0f} s  [{out}]")
    return 0 if result["all_pass"] else 1


def cmd_bench(args: argparse.Namespace) -> int:
    from .bench import BenchConfig, run_bench

    overrides: dict[str, Any] = {"out_dir": Path(args.out), "bus": not args.no_bus}
    cfg = BenchConfig.quick(**overrides) if args.quick else BenchConfig(**overrides)
    if args.repeat:
        cfg.micro_repeats = cfg.landing_repeats = cfg.bus_repeats = args.repeat
    run_bench(cfg, stream=sys.stderr, profile=args.profile)
    print((cfg.out_dir / "results.md").read_text(), end="")
    print(f"[{cfg.out_dir / 'results.json'}, {cfg.out_dir / 'results.md'}]", file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="abs-hil", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("sim", help="land in one process with the rig's timing (no bus)")
    _scenario_args(p)
    p.set_defaults(func=cmd_sim)
    p = sub.add_parser("run", help="land over the CAN bus: three node processes and a recorder")
    _scenario_args(p)
    p.add_argument("--quiet", action="store_true", help="no live progress line")
    p.add_argument("--only", default=None, metavar="NODES",
                   help="start only these nodes (e.g. plant,actuator) and wait for the others on the bus: "
                        "a real ECU, or a node started by hand with --interface/--channel")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("plot", help="draw the paper's Figures 6-11 from run folders")
    p.add_argument("run_dirs", nargs="+", metavar="RUN_DIR", help="run folder with trace.csv and summary.json")
    p.add_argument("--out", default=None, help="figure folder (default: the first RUN_DIR's figures/)")
    p.set_defaults(func=cmd_plot)
    p = sub.add_parser("compare", help="land with ABLF and with PBM; Table 3 and Figures 6-11")
    _scenario_args(p)
    for a in p._actions:        # the shared --out, described for a comparison folder
        if a.dest == "out":
            a.help = "comparison folder (default: runs/<timestamp>-compare-<scenario>)"
    p.add_argument("--lockstep", action="store_true", help="bus runs in lock step (clock.mode=lockstep)")
    p.add_argument("--sim", action="store_true", help="land in-process (no bus) instead of over vcan0")
    p.add_argument("--quiet", action="store_true", help="no live progress line (bus runs)")
    p.set_defaults(func=cmd_compare)
    p = sub.add_parser("faults", help="the fault-injection matrix over the bus with ABLF (table in the run folder)")
    _scenario_args(p)
    p.add_argument("--only", action="append", default=None, metavar="TEXT",
                   help="run only rows whose name contains TEXT (repeatable)")
    p.set_defaults(func=cmd_faults)
    p = sub.add_parser("bench", help="measure model cost, real-time headroom, loop latency, deadline misses "
                                     "and bus load; write bench/results.json and results.md")
    p.add_argument("--out", default="bench", help="results folder (default: bench; run folders in its raw/)")
    p.add_argument("--repeat", type=int, default=0, metavar="N", help="repeats of every figure (default: 5 for "
                   "model, codec and platform figures, 3 for landings and bus runs)")
    p.add_argument("--quick", action="store_true", help="a smoke run: tiny counts, one repeat, short landings")
    p.add_argument("--no-bus", action="store_true", help="skip the vcan0 runs (lock step and real time)")
    p.add_argument("--profile", action="store_true", help="also profile an in-process landing with pyinstrument "
                   "(if installed) into raw/profile-landing.txt")
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, DbcError, BusError, CalibrationError) as exc:
        print(f"abs-hil: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("abs-hil: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
