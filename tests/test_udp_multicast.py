"""The rig natively, without kernel CAN: the three node processes over python-can's udp_multicast
interface, in a private network namespace (scripts/netns_exec.sh), so the frames reach no network.

Run by `make test` on the host after the vcan tests (never in the UML guest, never at idle
priority: they are real-time landings). Needs msgpack (the test extra) and a network namespace
(root, or unprivileged user namespaces); where none can be made the test says so and skips.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from realtime_retry import land_with_the_rigs_remedy

from abs_hil.analysis.summary import summarize
from abs_hil.bus.codec import Codec
from abs_hil.config.scenario import load_scenario
from abs_hil.rig.sim import run_landing

pytestmark = pytest.mark.native_bus
ROOT = Path(__file__).resolve().parent.parent
UDP = ["--set", "can.interface=udp_multicast", "--set", "can.channel=239.74.163.2"]
SHORT = ["--set", "initial.aircraft_speed_mps=15", "--set", "initial.wheel_ground_speed_mps=15"]


def in_netns(*args, timeout=600):
    proc = subprocess.run([str(ROOT / "scripts" / "netns_exec.sh"), *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)
    if proc.returncode == 125 and "netns_exec: error: cannot create a network namespace" in proc.stderr:
        pytest.skip(proc.stderr.strip())
    return proc


def test_three_nodes_over_udp_multicast_land_as_sim_in_real_time(tmp_path):
    """At the scale calibration picks natively, the landing holds real time and equals `sim`
    within 0.1 % in stop time and distance: the `sim` of the loop the plant closed (at 1.0 the
    plant integrates on the latest feedback, one period later: clock.plant_feedback auto)."""
    # A controller or actuator that falls a whole period behind skips a cycle (a control sample, a
    # brake step not taken): that landing is no longer sim's. Calibration's burst can hold a scale the
    # landing then does not (seen at 0.5: the controller 0.3-0.8 % misses and 9-11 skipped samples,
    # +0.18 % and +0.35 % in stop time; the plant's own misses, 0.13-0.19 % at 0.18-0.25, left the
    # landing sim's to the microsecond). The test then takes the vcan real-time fixture's remedy, at
    # most twice: the landing again at half the scale; each try is kept in `tries`. So too where the
    # rig stopped the run (exit 5, real time not held: seen, the actuator stalled 16.5 ms at 0.5).
    # At 1.0 the plant takes the latest feedback at its release, so there a controller or actuator
    # late for a deadline, skipped or not, gave the plant an answer a cycle older (seen on a fresh
    # clone: calibration kept 1.0, the actuator missed 2 of 3755 deadlines, +0.24 % in stop time).
    # No deadline missed, the answer can still come after the plant's release (seen: 0 misses, +0.18 %
    # in distance): the plant counts those releases, late_feedback_cycles.
    def behind(s: dict) -> dict:
        counted = "deadline_misses" if s["time_scale"] >= 1.0 else "skipped_cycles"
        late = {f"{n} {counted}": s["overruns"][n][counted] for n in ("controller", "actuator")}
        if s["time_scale"] >= 1.0:
            late["plant late_feedback_cycles"] = s["overruns"]["plant"]["late_feedback_cycles"]
        return late

    _, out, s, tries = land_with_the_rigs_remedy(
        lambda sets, out: in_netns(sys.executable, "-m", "abs_hil", "run", "--quiet", *UDP, *SHORT, *sets,
                                   "--out", str(out)), tmp_path, "udp", behind)
    assert not any(behind(s).values()), tries
    assert s["stopped"] and s["clock"] == "realtime" and s["realtime_held"] is True
    assert s["scenario"]["can"]["interface"] == "udp_multicast"
    assert "(auto)" in s["time_scale_reason"] or len(tries) > 1, tries    # a retry runs at the scale it sets
    assert s["recorder_lost_frames"] == 0 and s["log_counter_breaks"] == 0
    stats = json.loads((out / "stats.json").read_text())
    feedback = stats["nodes"]["plant"]["plant_feedback"]
    assert feedback == ("latest" if s["time_scale"] == 1.0 else "answer")
    scn = load_scenario(out / "scenario.yaml")
    landing = run_landing(scn, codec=Codec.load(), feedback=feedback)
    sim = summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
    assert s["stop_time_s"] == pytest.approx(sim["stop_time_s"], rel=1e-3)
    # the bus distance is PLANT_Diag's, rounded to the DBC's 0.02 m: up to 0.01 m off sim's on its own
    assert abs(s["stop_distance_m"] - sim["stop_distance_m"]) <= 1e-3 * sim["stop_distance_m"] + 0.01
    for node in ("plant", "controller", "actuator"):
        assert stats["nodes"][node]["crc_errors"] == 0 and stats["nodes"][node]["realtime_breach"] is None


def test_a_channel_that_is_no_multicast_address_is_one_clear_line(tmp_path):
    """A channel that is no multicast address is one clear line, not a traceback."""
    proc = in_netns(sys.executable, "-m", "abs_hil", "run", "--quiet", *SHORT, "--set", "can.interface=udp_multicast",
                    "--set", "can.channel=not-an-address", "--out", str(tmp_path / "r"), timeout=120)
    assert proc.returncode != 0 and "Traceback" not in proc.stderr, proc.stderr
    errors = [line for line in proc.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and "udp_multicast:not-an-address" in errors[0], proc.stderr


KERNEL_FILTER = """
import os, socket, time
import can
from can.interfaces.udp_multicast.utils import unpack_message
from abs_hil.bus.codec import Codec
from abs_hil.bus.interface import open_bus
from abs_hil.config.scenario import CanParams
params = CanParams(interface="udp_multicast", channel="239.74.163.2")
codec = Codec.load()
node = open_bus(params, codec.can_filters(["CONTROLLER_TorqueRef", "PLANT_SimTime"]))
sender = open_bus(params)
for i in (0x100, 0x110, 0x120, 0x310, 0x500, 0x7FF, 0x110):
    sender.send(can.Message(arbitration_id=i, is_extended_id=False, data=b"\\x00" * 5))
time.sleep(0.1)
# The socket itself, below python-can's own filter: what the kernel delivered
raw = socket.socket(fileno=os.dup(node.fileno()))
raw.setblocking(False)
ids = []
while True:
    try:
        ids.append(unpack_message(raw.recv(4096)).arbitration_id)
    except BlockingIOError:
        break
print(",".join(hex(i) for i in ids))
"""


def test_the_kernel_drops_the_frames_a_node_does_not_consume(tmp_path):
    """Over udp_multicast a node's socket receives only the ids of its filters (the kernel drops the
    rest, as SocketCAN's filters do), and every frame of those ids."""
    proc = in_netns(sys.executable, "-c", KERNEL_FILTER, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["0x110,0x310,0x110"], proc.stdout


def test_the_bench_native_section_measures_each_node_at_one(tmp_path):
    """`abs-hil bench --only native` (make bench runs it in a namespace too): each node's misses and
    lateness at 1.0, plain and pinned, what auto picks, and a profile of every node by layer."""
    out = tmp_path / "bench"
    proc = in_netns(sys.executable, "-m", "abs_hil", "bench", "--quick", "--only", "native", "--out", str(out))
    assert proc.returncode == 0, proc.stderr + proc.stdout
    native = json.loads((out / "results.json").read_text())["results"]["native"]
    assert "skipped" not in native, native
    runs = ["plain", "pinned", "answer"] if len(os.sched_getaffinity(0)) > 1 else ["plain", "answer"]
    for label in runs:
        # At 1.0 this host misses deadlines and the recorder may lose frames (exit 6: the log is
        # incomplete), as docs/realtime.md measures; the landing's deviation from sim is a figure
        # here, not a bound (policy continue). The nodes' own figures are measured either way.
        landing = native[label]["landing"]
        assert all(f["rc"] == 6 for f in landing["failed"]), landing
        assert "sim_stop_time_s" not in landing or landing["stop_time_dev"]["n"] == 1, landing
        for node in ("plant", "controller", "actuator"):
            fig = native[label]["nodes"][node]
            assert fig["miss_per_scheduled"]["n"] == 1 and 0 <= fig["miss_per_scheduled"]["median"] <= 1
            assert 0 < fig["exec_p50_s"]["median"] <= fig["exec_p99_s"]["median"]
    assert native["auto"]["rc"] in (0, 5) and 0 < native["auto"]["time_scale"] <= 1
    for node in ("plant", "controller", "actuator"):
        prof = native["profile"]["nodes"][node]
        assert prof["cycles"] > 100 and prof["work_us_per_cycle"] > 0 and "models" in prof["us_per_cycle"]
    assert "### Real time at 1.0 on a native bus (udp_multicast)" in (out / "results.md").read_text()
