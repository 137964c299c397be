#!/usr/bin/env python3
"""What one lock-step cycle costs, per process: system calls and context switches, against a bare
frame round of three processes on the same bus, measured in one run (one boot of the guest).

    scripts/vcan_exec.sh .venv/bin/python scripts/cycle_cost.py OUT_DIR [LABEL=CHECKOUT ...]

Each checkout (default: this one, as "after") lands two lock-step landings of different lengths;
figures per cycle are the difference between them over the difference in cycles, so start-up and
shut-down cancel out. Wall time and context switches come from plain runs (getrusage of the
waited-for processes, all threads); system calls from the same landings under `strace -f`
(which slows them, so they are counted, not timed). Writes OUT_DIR/cycle_cost.json and prints a
markdown table.
"""

from __future__ import annotations

import json
import re
import resource
import subprocess
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(HERE))
from abs_hil.stamp import stamp, stamp_line  # noqa: E402  (this checkout's, whatever the others are)
SPEEDS_MPS = (6.0, 12.0)           # two landings: ~1.6 s and ~3.3 s of braking
ROLES = {"plant_node": "plant", "controller_node": "controller", "actuator_node": "actuator",
         "abs_hil": "orchestrator + recorder"}


def landing(checkout: Path, out: Path, speed: float, strace: bool) -> dict:
    cmd = [sys.executable, "-m", "abs_hil", "run", "--quiet", "--set", "clock.mode=lockstep",
           "--set", f"initial.aircraft_speed_mps={speed}", "--set", f"initial.wheel_ground_speed_mps={speed}",
           "--out", str(out)]
    if strace:
        cmd = ["strace", "-f", "-qq", "-o", str(out) + ".strace", *cmd]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    proc = subprocess.run(cmd, cwd=checkout, env={**_env(checkout)}, capture_output=True, text=True, timeout=1800)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"cycle_cost: error: {checkout} landing at {speed} m/s failed: {proc.stderr.strip()[-300:]}")
    stats = json.loads((out / "stats.json").read_text())
    result = {"cycles": stats["bus"]["frames_by_message"]["PLANT_Speeds"], "wall_s": wall,
              "voluntary_ctx": after.ru_nvcsw - before.ru_nvcsw, "involuntary_ctx": after.ru_nivcsw - before.ru_nivcsw}
    if strace:
        result["syscalls"] = syscalls_by_role(Path(str(out) + ".strace"))
    return result


def _env(checkout: Path) -> dict:
    import os
    return {**os.environ, "PYTHONPATH": str(checkout)}


_LINE = re.compile(r"^(\d+)\s+(?:<\.\.\. )?([a-z_0-9]+)[( ]")


def syscalls_by_role(path: Path) -> dict:
    """System calls per process role in an `strace -f` log: threads are folded into the process
    whose execve names the role (clone results give each thread's parent)."""
    parent: dict[str, str] = {}
    role: dict[str, str] = {}
    counts: dict[str, Counter] = defaultdict(Counter)
    for line in path.read_text(errors="replace").splitlines():
        m = _LINE.match(line)
        if not m:
            continue
        tid, name = m.groups()
        if line.split()[1].startswith("<..."):
            continue                    # the second half of an interrupted call: counted once
        counts[tid][name] += 1
        if name in ("clone", "clone3", "fork", "vfork"):
            r = re.search(r"= (\d+)\s*$", line)
            if r:
                parent[r.group(1)] = tid
        if name == "execve":          # (its result may come on a later "resumed" line)
            for key, value in ROLES.items():
                if f'"{key}"' in line:
                    role[tid] = value
    out: dict[str, int] = Counter()
    for tid, c in counts.items():
        t, seen = tid, set()
        while t not in role and t in parent and t not in seen:
            seen.add(t)
            t = parent[t]
        r = role.get(t)
        if r is not None:
            out[r] += sum(c.values())
    return dict(out)


def per_cycle(short: dict, long: dict, key: str) -> float:
    return (long[key] - short[key]) / (long["cycles"] - short["cycles"])


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    checkouts = dict(a.split("=", 1) for a in argv[1:]) or {"after": str(HERE)}
    from abs_hil.bench import _ring_us
    result = {"stamp": stamp(), "bare_round_us": sorted(_ring_us(3, 300, 5))}
    for label, checkout in checkouts.items():
        runs = {}
        for s in SPEEDS_MPS:
            runs[s] = landing(Path(checkout), out / f"{label}-{s:g}", s, strace=False)
            runs[f"{s}-strace"] = landing(Path(checkout), out / f"{label}-{s:g}-strace", s, strace=True)
        short, long = runs[SPEEDS_MPS[0]], runs[SPEEDS_MPS[1]]
        ss, sl = runs[f"{SPEEDS_MPS[0]}-strace"], runs[f"{SPEEDS_MPS[1]}-strace"]
        roles = sorted(set(ss["syscalls"]) | set(sl["syscalls"]))
        result[label] = {
            "cycle_wall_us": per_cycle(short, long, "wall_s") * 1e6,
            "voluntary_ctx_per_cycle": per_cycle(short, long, "voluntary_ctx"),
            "involuntary_ctx_per_cycle": per_cycle(short, long, "involuntary_ctx"),
            "syscalls_per_cycle": {r: (sl["syscalls"].get(r, 0) - ss["syscalls"].get(r, 0))
                                   / (sl["cycles"] - ss["cycles"]) for r in roles},
            "runs": {str(k): v for k, v in runs.items()},
        }
    (out / "cycle_cost.json").write_text(json.dumps(result, indent=2) + "\n")
    md = markdown(result, list(checkouts))
    (out / "cycle_cost.md").write_text(md)
    print(md, end="")
    return 0


def markdown(result: dict, labels: list[str]) -> str:
    bare = result["bare_round_us"][len(result["bare_round_us"]) // 2]
    lines = ["# Cost of one lock-step cycle in system calls and context switches", "",
             stamp_line(result["stamp"]), "",
             f"A bare frame round three processes over vcan0 (the three hops of a cycle, nothing else): "
             f"{bare:.0f} us (median of 5 x 300 rounds). Per cycle, from two lock-step landings "
             f"({SPEEDS_MPS[0]:g} and {SPEEDS_MPS[1]:g} m/s) differenced (`scripts/cycle_cost.py`):", "",
             "| checkout | lock-step cycle (wall) | x bare round | context switches, all processes (voluntary / "
             "involuntary) | system calls: plant / controller / actuator / orchestrator + recorder |",
             "|---|---|---|---|---|"]
    for label in labels:
        r = result[label]
        sc = r["syscalls_per_cycle"]
        lines.append(f"| {label} | {r['cycle_wall_us']:.0f} us | {r['cycle_wall_us'] / bare:.1f}x | "
                     f"{r['voluntary_ctx_per_cycle']:.1f} / {r['involuntary_ctx_per_cycle']:.2f} | "
                     + " / ".join(f"{sc.get(k, 0):.1f}" for k in ("plant", "controller", "actuator",
                                                                   "orchestrator + recorder")) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
