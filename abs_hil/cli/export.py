"""`abs-hil export`: a run folder's bus log as a file for measurement tools (asammdf, CANape, CANoe)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_subparser(subparsers) -> None:
    p = subparsers.add_parser("export", help="write a run's bus log, decoded with the DBC, for measurement tools")
    p.add_argument("run_dir", metavar="RUN_DIR", help="run folder of `abs-hil run` (summary.json and bus.log or "
                   "bus.mf4)")
    fmt = p.add_mutually_exclusive_group(required=True)
    fmt.add_argument("--mf4", action="store_true", help="ASAM MDF4 of the DBC-decoded signals, one channel group "
                     "per message (asammdf's bus-logging extraction; needs abs-hil[mdf])")
    p.add_argument("--out", default=None, help="file to write, suffix .mf4 (default: RUN_DIR/bus_signals.mf4)")
    p.set_defaults(func=_do)


def _do(args: argparse.Namespace) -> int:
    from abs_hil.analysis.mdf import ExportError, export_signals
    from abs_hil.exit_status import ExitStatus

    try:
        export = export_signals(Path(args.run_dir), Path(args.out) if args.out else None)
    except ExportError as exc:
        print(f"abs-hil: error: {exc}", file=sys.stderr)
        return ExitStatus.BAD_INPUT
    print(f"{export.path}: {export.signals} signals of {len(export.messages)} messages "
          f"({', '.join(export.messages)}) from {export.source.name}")
    return ExitStatus.OK
