"""`--shard K/N`: run the K-th of N shares of the selected tests, so that `make integration` can
run the vcan tests in N UML guests at once (one per core; each guest has one CPU).

Tests that share a module-scoped fixture stay in one share, so each fixture's landing runs once.
Shares are balanced by each test's `cost` marker (seconds of wall time in the guest, measured;
1 where a test has none), longest first onto the lightest share. A share may get no test when N
exceeds the selection's groups; pytest then exits 5, and scripts/vcan_tests.sh accepts that only
while the shares together ran tests.

And one fixture the fault rows' tests share: `paper_summary`, the fault-free paper landing.
"""

from __future__ import annotations

import pytest


def pytest_addoption(parser):
    parser.addoption("--shard", default=None, metavar="K/N",
                     help="run only the K-th (1..N) of N balanced shares of the selected tests")


def pytest_configure(config):
    config.addinivalue_line("markers", "cost(seconds): a test's wall time in the guest, for balancing --shard")


def parse_shard(text: str) -> tuple[int, int]:
    k_text, sep, n_text = text.partition("/")
    try:
        k, n = int(k_text), int(n_text)
    except ValueError:
        k = n = 0
    if not sep or not 1 <= k <= n:
        raise pytest.UsageError(f"--shard: {text!r} is not K/N with 1 <= K <= N")
    return k, n


def item_cost(item) -> float:
    marker = item.get_closest_marker("cost")
    return float(marker.args[0]) if marker else 1.0


def group_key(item) -> str:
    """Tests using one of their module's module-scoped fixtures form one group per module."""
    fixtures = getattr(item, "_fixtureinfo", None)
    defs = fixtures.name2fixturedefs if fixtures else {}
    shared = sorted(name for name, fdefs in defs.items() if fdefs and fdefs[-1].scope == "module")
    return f"{item.module.__name__}::{','.join(shared)}" if shared else item.nodeid


def assign_shares(groups: dict[str, float], n: int) -> list[list[str]]:
    """Longest-processing-time first: each group onto the share with the least cost so far."""
    shares: list[list[str]] = [[] for _ in range(n)]
    totals = [0.0] * n
    for key in sorted(groups, key=lambda g: (-groups[g], g)):
        i = min(range(n), key=lambda j: (totals[j], j))
        shares[i].append(key)
        totals[i] += groups[key]
    return shares


def pytest_collection_modifyitems(config, items):
    spec = config.getoption("--shard")
    if not spec:
        return
    k, n = parse_shard(spec)
    groups: dict[str, float] = {}
    for item in items:
        key = group_key(item)
        groups[key] = groups.get(key, 0.0) + item_cost(item)
    mine = set(assign_shares(groups, n)[k - 1])
    keep = [item for item in items if group_key(item) in mine]
    config.hook.pytest_deselected(items=[item for item in items if group_key(item) not in mine])
    items[:] = keep


@pytest.fixture(scope="session")
def paper_summary():
    """The fault-free paper landing's summary, in process, once per worker: what the fault-matrix rows
    landed in one process are measured against (25.735(e)'s share of its mean deceleration)."""
    from abs_hil.analysis.summary import summarize
    from abs_hil.config.scenario import load_scenario
    from abs_hil.rig.sim import run_landing
    scn = load_scenario("paper")
    landing = run_landing(scn)
    return summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
