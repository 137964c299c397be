"""`abs-hil`: the rig's command line, one module per subcommand (as cantools' subparsers)."""

from __future__ import annotations

import argparse
import sys

from abs_hil.bus.codec import DbcError
from abs_hil.bus.interface import BusError
from abs_hil.cli import bench, campaign, compare, export, faults, plot, run, sim, surfaces
from abs_hil.console import configure_logging
from abs_hil.exit_status import ExitStatus
from abs_hil.params import ScenarioError
from abs_hil.rig.calibration import CalibrationError

SUBCOMMANDS = (sim, run, plot, export, compare, faults, campaign, bench, surfaces)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="abs-hil", description=__doc__)
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log more: -v the rig's debug records (node commands), -vv python-can's too")
    subparsers = parser.add_subparsers(dest="command", required=True)
    for subcommand in SUBCOMMANDS:
        subcommand.add_subparser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    configure_logging("abs-hil", args.verbose)
    try:
        return args.func(args)
    except (ScenarioError, DbcError, BusError, CalibrationError) as exc:
        print(f"abs-hil: error: {exc}", file=sys.stderr)
        return ExitStatus.BAD_INPUT
    except KeyboardInterrupt:
        print("abs-hil: interrupted", file=sys.stderr)
        return ExitStatus.SIGINT


if __name__ == "__main__":
    sys.exit(main())
