"""Where a figure came from: the commit, the machine (CPU, cores, native or UML guest, kernel) and the date.

Every result the docs quote is stamped with this, since absolute times on the machines of this
project vary about 3x from one day to the next. Inside the UML guest /proc/cpuinfo says "UML":
the host's model and core count come in through ABS_HIL_HOST_CPU / ABS_HIL_HOST_CORES, which
scripts/vcan_exec.sh sets.
"""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def in_uml() -> bool:
    return os.environ.get("ABS_HIL_IN_UML") == "1"


def _cpuinfo_model(path: str = "/proc/cpuinfo") -> str:
    try:
        for line in Path(path).read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_info() -> dict:
    """CPU model and cores, Python, OS (kernel), native or UML guest."""
    uml = in_uml()
    info = {
        "cpu_model": os.environ.get("ABS_HIL_HOST_CPU") or _cpuinfo_model(),
        "cores": int(os.environ.get("ABS_HIL_HOST_CORES") or os.cpu_count() or 1),
        "python": platform.python_version(),
        "python_implementation": platform.python_implementation(),
        "os": f"{platform.system()} {platform.release()}",
        "environment": "UML guest" if uml else "native",
    }
    if uml:
        info["guest_cpus"] = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
        info["guest_cpu_model"] = _cpuinfo_model()
    return info


# Where results are written, not code: `make docs` writes them step by step, and a result written
# by one step must not mark the next step's run as made by a changed checkout.
RESULT_DIRS = ("docs", "bench")


def commit(root: Path = ROOT) -> str:
    """The checkout's commit (short), with '+changes' when the work tree differs from it outside
    the results (RESULT_DIRS)."""
    def git(*args: str) -> str:
        try:
            return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                                  timeout=10).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    head = git("rev-parse", "--short", "HEAD") or "unknown"
    changed = git("status", "--porcelain", "--untracked-files=no", "--", ".",
                  *(f":(exclude){d}" for d in RESULT_DIRS))
    return head + ("+changes" if changed else "")


def stamp() -> dict:
    return {"commit": commit(), "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": machine_info()}


def stamp_line(s: dict | None = None) -> str:
    """One line for a markdown document: commit, machine and date."""
    s = s or stamp()
    m = s["machine"]
    where = (f"UML guest ({m.get('guest_cpus', 1)} CPU, {m['os']}) on" if m["environment"] == "UML guest"
             else f"native ({m['os']}),")
    return (f"Measured at commit {s['commit']} on {s['date']}: {where} {m['cpu_model']}, {m['cores']} cores; "
            "absolute times on machines of this kind vary about 3x from day to day.")
