"""`abs-hil plot`: the paper's Figures 6-11 from run folders."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from abs_hil.exit_status import ExitStatus


def add_subparser(subparsers) -> None:
    p = subparsers.add_parser("plot", help="draw the paper's Figures 6-11 from run folders")
    p.add_argument("run_dirs", nargs="+", metavar="RUN_DIR", help="run folder with trace.csv and summary.json")
    p.add_argument("--out", default=None, help="figure folder (default: the first RUN_DIR's figures/)")
    p.set_defaults(func=_do)


def _do(args: argparse.Namespace) -> int:
    from abs_hil.analysis.figures import draw_all, load_run

    runs = []
    for d in args.run_dirs:
        d = Path(d)
        missing = [f for f in ("trace.csv", "summary.json") if not (d / f).is_file()]
        if missing:
            print(f"abs-hil: error: {d}: not a run folder (missing {', '.join(missing)})", file=sys.stderr)
            return ExitStatus.BAD_INPUT
        runs.append(load_run(d))
    out = Path(args.out) if args.out else Path(args.run_dirs[0]) / "figures"
    for png in draw_all(runs, out):
        print(png)
    return ExitStatus.OK
