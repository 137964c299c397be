"""The rig's own remedy where a real-time landing lost real time: the landing again at half the
time scale, at most twice (the vcan real-time fixture and the native udp_multicast landing)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable


def land_with_the_rigs_remedy(land: Callable[[list[str], Path], object], root: Path, name: str,
                              behind: Callable[[dict], dict] = lambda s: {}):
    """`land(sets, out)` a real-time run into `root/name-N` until it ends 0 and `behind(summary)`
    (what made the landing no longer sim's, e.g. skipped cycles per node) is all zero, at most three
    tries; exit 5 must say "real time not held" in one line. Returns (proc, out, summary, tries):
    the last try's, and each try's (scale, exit code, reason, behind)."""
    sets: list[str] = []
    tries = []
    for attempt in range(3):
        out = root / f"{name}-{attempt}"
        proc = land(sets, out)
        summary = json.loads((out / "summary.json").read_text())
        late = behind(summary)
        tries.append((summary.get("time_scale"), proc.returncode, summary["reason"], late))
        if proc.returncode == 5:
            assert "real time not held" in proc.stderr and "Traceback" not in proc.stderr
        elif not any(late.values()):
            break
        sets = ["--set", f"clock.time_scale={summary['time_scale'] / 2:.3g}"]
    assert proc.returncode == 0, f"{tries}\n{proc.stderr}{proc.stdout}"
    return proc, out, summary, tries
