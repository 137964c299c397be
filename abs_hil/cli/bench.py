"""`abs-hil bench`: what the rig costs, measured and reported."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from abs_hil.exit_status import ExitStatus


def add_subparser(subparsers) -> None:
    p = subparsers.add_parser("bench", help="measure model cost, real-time headroom, loop latency, deadline "
                                            "misses and bus load; write bench/results.json and results.md")
    p.add_argument("--out", default="bench", help="results folder (default: bench; run folders in its raw/)")
    p.add_argument("--repeat", type=int, default=0, metavar="N", help="repeats of every figure (default: 5 for "
                   "model, codec and platform figures, 3 for landings and bus runs)")
    p.add_argument("--quick", action="store_true", help="a smoke run: tiny counts, one repeat, short landings")
    p.add_argument("--no-bus", action="store_true",
                   help="skip the bus runs (vcan0: lock step and real time; udp_multicast)")
    p.add_argument("--only", default=None, metavar="SECTION,...", help="measure only these sections "
                   "(landing, models, codec, engine, platform, lockstep, realtime, native)")
    p.add_argument("--skip", default=None, metavar="SECTION,...", help="measure all but these sections")
    p.add_argument("--profile", action="store_true", help="also profile an in-process landing with pyinstrument "
                   "(if installed) into raw/profile-landing.txt")
    p.set_defaults(func=_do)


def _do(args: argparse.Namespace) -> int:
    from abs_hil.bench import BenchConfig, run_bench
    from abs_hil.bench.config import SECTIONS
    from abs_hil.params import ScenarioError

    overrides: dict[str, Any] = {"out_dir": Path(args.out), "bus": not args.no_bus}
    for flag, value in (("--only", args.only), ("--skip", args.skip)):
        names = [] if value is None else [v.strip() for v in value.split(",") if v.strip()]
        unknown = [v for v in names if v not in SECTIONS]
        if unknown:
            raise ScenarioError(f"{flag}: unknown section {unknown[0]!r} (one of {', '.join(SECTIONS)})")
        if value is not None:
            keep = names if flag == "--only" else [s for s in overrides.get("sections", SECTIONS) if s not in names]
            overrides["sections"] = tuple(s for s in SECTIONS if s in keep)
    cfg = BenchConfig.quick(**overrides) if args.quick else BenchConfig(**overrides)
    if args.repeat:
        cfg.micro_repeats = cfg.landing_repeats = cfg.bus_repeats = args.repeat
    run_bench(cfg, stream=sys.stderr, profile=args.profile)
    print((cfg.out_dir / "results.md").read_text(), end="")
    print(f"[{cfg.out_dir / 'results.json'}, {cfg.out_dir / 'results.md'}]", file=sys.stderr)
    return ExitStatus.OK
