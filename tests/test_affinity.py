"""clock.cpus: each node (and the recorder's thread) on the CPUs the scenario names; a CPU this
process may not use is refused in one line naming the key, before anything starts."""

import os
import subprocess
import sys

import pytest

from abs_hil.config.scenario import load_scenario
from abs_hil.node.clock import check_cpus, set_cpu_affinity
from abs_hil.params import ScenarioError
from abs_hil.rig.orchestrator import NODES, check_only

pytestmark = pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="no CPU affinity on this OS")


def test_default_is_any_cpu_and_sets_nothing():
    scn = load_scenario(None)
    assert scn.clock.cpus.plant == () and set_cpu_affinity((), "clock.cpus.plant") == "any"


def test_a_cpu_this_process_may_not_use_is_refused_naming_the_key():
    missing = max(os.sched_getaffinity(0)) + 1
    with pytest.raises(ScenarioError, match=rf"clock.cpus.actuator: CPU {missing} is not available here"):
        check_cpus((missing,), "clock.cpus.actuator")
    scn = load_scenario(None, [f"clock.cpus.recorder=[{missing}]"])
    with pytest.raises(ScenarioError, match="clock.cpus.recorder"):
        check_only(scn, NODES)           # abs-hil run checks it before the first node starts


def test_negative_cpu_is_out_of_range():
    with pytest.raises(ScenarioError, match=r"clock.cpus.plant: CPU -1 is out of range"):
        load_scenario(None, ["clock.cpus.plant=[-1]"])


def test_a_thread_is_pinned_where_told():
    cpu = min(os.sched_getaffinity(0))
    code = ("import os; from abs_hil.node.clock import set_cpu_affinity; "
            f"print(set_cpu_affinity(({cpu},), 'clock.cpus.plant')); print(sorted(os.sched_getaffinity(0)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == f"CPUs {cpu}" and out[1] == f"[{cpu}]"
