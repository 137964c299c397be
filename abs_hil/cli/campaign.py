"""`abs-hil campaign`: many landings over scenario variants, landed by the vectorised engine."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from abs_hil.exit_status import ExitStatus


def add_subparser(subparsers) -> None:
    p = subparsers.add_parser("campaign", help="land the variants of a campaign file (campaigns/*.yaml) with the "
                                               "vectorised engine; statistics, worst cases and figures")
    p.add_argument("file", help="campaign YAML (campaigns/robustness.yaml)")
    p.add_argument("--n", type=int, default=None, help="random variants (default: the file's n)")
    p.add_argument("--out", default=None, help="results folder (default: runs/<timestamp>-campaign-<name>)")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), help="processes (default: 2)")
    p.add_argument("--executor", default=None, metavar="dask://HOST:PORT",
                   help="spread the chunks over an existing dask.distributed cluster (pip install "
                        "'abs-hil[dask]'); default: --jobs local processes")
    p.add_argument("--scalar", action="store_true", help="land the same variants one after another with the "
                   "scalar in-process landing instead (the engine's throughput reference)")
    p.add_argument("--replay", type=int, default=0, metavar="K", help="then re-land the K worst variants over "
                   "the bus (vcan0), in lock step and in real time, beside the engine's result")
    p.set_defaults(func=_do)


def _do(args: argparse.Namespace) -> int:
    from abs_hil.analysis.runfolder import new_run_dir
    from abs_hil.campaign.run import run_campaign
    from abs_hil.campaign.spec import read_campaign
    from abs_hil.params import ScenarioError

    if args.n is not None and args.n < 1:
        raise ScenarioError(f"--n: {args.n} must be at least 1")
    if args.jobs < 1:
        raise ScenarioError(f"--jobs: {args.jobs} must be at least 1")
    c = read_campaign(args.file)
    out = new_run_dir("campaign", c.name, args.out)
    if args.replay < 0:
        raise ScenarioError(f"--replay: {args.replay} must be at least 0")
    executor = cluster_executor(args.executor) if args.executor else None
    result = run_campaign(c, Path(out), args.n, args.jobs, scalar=args.scalar, executor=executor)
    print((Path(out) / "campaign.md").read_text(), end="")
    print(f"[{Path(out) / 'campaign.md'}]")
    if "interrupted" in result:
        print(f"abs-hil: error: {result['interrupted']} landed; the run folder holds them", file=sys.stderr)
        return ExitStatus.SIGINT if "SIGINT" in result["interrupted"] else ExitStatus.SIGTERM
    if not args.replay:
        return ExitStatus.OK
    from abs_hil.campaign.replay import replay
    from abs_hil.rig.orchestrator import interrupted, stop_signals
    with stop_signals() as caught:
        rows = replay(c, result, args.replay, Path(out) / "replay", caught)
    print((Path(out) / "replay" / "replay.md").read_text() if (Path(out) / "replay" / "replay.md").is_file()
          else "", end="")
    if caught:
        reason, code = interrupted(caught)
        print(f"abs-hil: error: {reason}: the replay is incomplete", file=sys.stderr)
        return code
    if any(r["flagged"] for r in rows):
        print("abs-hil: error: a bus replay disagrees with the engine (replay/replay.md)", file=sys.stderr)
        return ExitStatus.RESULT_FAILED
    return ExitStatus.OK


def cluster_executor(url: str):
    """A concurrent.futures executor on a dask.distributed scheduler at dask://HOST:PORT."""
    from abs_hil.params import ScenarioError
    if not url.startswith("dask://"):
        raise ScenarioError(f"--executor: {url!r} is not dask://HOST:PORT")
    try:
        from distributed import Client
    except ImportError:
        raise ScenarioError("--executor: dask.distributed is not installed (pip install 'abs-hil[dask]')") from None
    try:
        client = Client("tcp://" + url[len("dask://"):], timeout=10)
    except (OSError, TimeoutError) as exc:
        raise ScenarioError(f"--executor: cannot reach the dask scheduler at {url} ({exc})") from None
    return client.get_executor()
