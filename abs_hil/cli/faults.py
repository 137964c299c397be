"""`abs-hil faults`: the fault-injection matrix over the bus with ABLF."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from abs_hil.cli.args import scenario_args
from abs_hil.exit_status import ExitStatus
from abs_hil.params import ScenarioError


def add_subparser(subparsers) -> None:
    p = subparsers.add_parser("faults", help="the fault-injection matrix over the bus with ABLF "
                                             "(table in the run folder)")
    scenario_args(p)
    p.add_argument("--only", action="append", default=None, metavar="TEXT",
                   help="run only rows whose name contains TEXT (repeatable)")
    p.add_argument("--shard", default="1/1", metavar="K/N",
                   help="run the K-th of N shares of the rows (every N-th from the K-th), for N guests side by side")
    p.add_argument("--merge", nargs="+", default=None, metavar="RUN_DIR",
                   help="land nothing: merge the shards' run folders (their faults.json) into --out")
    p.set_defaults(func=_do)


def shard_of(text: str) -> tuple[int, int]:
    """K/N -> (K, N), or one line naming the option."""
    k, sep, n = text.partition("/")
    if not sep or not k.isdigit() or not n.isdigit() or not 1 <= int(k) <= int(n):
        raise ScenarioError(f"--shard: {text!r} is not K/N with 1 <= K <= N (e.g. 1/2)")
    return int(k), int(n)


def _do(args: argparse.Namespace) -> int:
    from abs_hil.analysis.runfolder import new_run_dir
    from abs_hil.config.scenario import load_scenario
    from abs_hil.rig.fault_matrix import markdown, merge_fault_matrices, run_fault_matrix, write_matrix

    if args.merge:
        parts = []
        for d in args.merge:
            path = Path(d) / "faults.json"
            if not path.is_file():
                raise ScenarioError(f"--merge: {d} holds no faults.json (a shard's run folder)")
            parts.append(json.loads(path.read_text()))
        try:
            result = merge_fault_matrices(parts)
        except ValueError as exc:
            raise ScenarioError(f"--merge: {exc}") from None
        out = Path(args.out or "runs/faults-merged")
        out.mkdir(parents=True, exist_ok=True)
        print(write_matrix(out, result))
        print(f"abs-hil faults: {len(result['rows'])} rows from {len(parts)} shards  [{out}]")
        return ExitStatus.OK if result["all_pass"] else ExitStatus.RESULT_FAILED
    shard = shard_of(args.shard)
    scn = load_scenario(args.scenario, args.overrides)
    out = new_run_dir(scn.name, "faults", args.out)
    t0 = time.monotonic()
    result = run_fault_matrix(scn, out, args.only, shard)
    print(markdown(result))
    print(f"abs-hil faults: {len(result['rows'])} rows in {time.monotonic() - t0:.0f} s  [{out}]")
    return ExitStatus.OK if result["all_pass"] else ExitStatus.RESULT_FAILED
