"""`abs-hil faults`: the fault-injection matrix over the bus with ABLF."""

from __future__ import annotations

import argparse
import time

from abs_hil.cli.args import scenario_args
from abs_hil.exit_status import ExitStatus


def add_subparser(subparsers) -> None:
    p = subparsers.add_parser("faults", help="the fault-injection matrix over the bus with ABLF "
                                             "(table in the run folder)")
    scenario_args(p)
    p.add_argument("--only", action="append", default=None, metavar="TEXT",
                   help="run only rows whose name contains TEXT (repeatable)")
    p.set_defaults(func=_do)


def _do(args: argparse.Namespace) -> int:
    from abs_hil.analysis.runfolder import new_run_dir
    from abs_hil.config.scenario import load_scenario
    from abs_hil.rig.fault_matrix import markdown, run_fault_matrix

    scn = load_scenario(args.scenario, args.overrides)
    out = new_run_dir(scn.name, "faults", args.out)
    t0 = time.monotonic()
    result = run_fault_matrix(scn, out, args.only)
    print(markdown(result))
    print(f"abs-hil faults: {len(result['rows'])} rows in {time.monotonic() - t0:.0f} s  [{out}]")
    return ExitStatus.OK if result["all_pass"] else ExitStatus.RESULT_FAILED
