"""Faults end to end on a real vcan0: loss, corruption, a babbling node and a killed controller in
one landing, each detected and annunciated on the bus; and a run killed mid-landing."""

import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import can
import pytest

from abs_hil.analysis.buslog import read_log
from abs_hil.bus.codec import Codec
from abs_hil.config.scenario import load_scenario

pytestmark = pytest.mark.vcan
# cost(s): wall seconds in the UML guest (vcan_tests.sh --durations=0, 2026-12-17 17:15, two guests on an
# otherwise idle 2-core host), for balancing the shares
ROOT = Path(__file__).resolve().parent.parent

FAULTS = """
name: faulty
initial: {aircraft_speed_mps: 16.0, wheel_ground_speed_mps: 16.0}   # 5.1 s unfaulted, above the dropout to 2.9 s
faults:
  - {kind: loss, node: controller, path: rx, message: PLANT_Speeds, rate: 1.0, start_s: 0.4, end_s: 0.7}
  - {kind: corrupt_crc, node: plant, path: rx, message: ACTUATOR_Feedback, start_s: 1.0, end_s: 1.3}
  - {kind: babble, start_s: 1.6, end_s: 2.0}
  - {kind: kill, node: controller, start_s: 2.3, end_s: 2.7}
"""


@pytest.fixture(scope="module")
def faulty_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("faults")
    (d / "faulty.yaml").write_text(FAULTS)
    out = d / "run"
    proc = subprocess.run([sys.executable, "-m", "abs_hil", "run", str(d / "faulty.yaml"), "--quiet",
                           "--out", str(out)],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr + proc.stdout
    return out, json.loads((out / "summary.json").read_text())


def ref_timeout_gaps_cycles(log_path, period_s):
    """For each time the actuator's feedback turns to REF_TIMEOUT_SAFE_RAMP: (its simulated time, the
    PLANT_Speeds frames (cycles) between the last good CONTROLLER_TorqueRef and that feedback frame)."""
    codec = Codec.load()
    timeout_status = codec.db.get_message_by_name("ACTUATOR_Feedback").get_signal_by_name("STATUS") \
        .conversion.choice_to_number("REF_TIMEOUT_SAFE_RAMP")
    cycles, last_ref, in_timeout, gaps = 0, None, False, []
    anchor_s, anchor_cycles = 0.0, 0
    with can.LogReader(str(log_path)) as reader:
        for msg in reader:
            frame = codec.decode(msg)
            if frame is None or not (frame.crc_ok and frame.dlc_ok):
                continue
            if frame.name == "PLANT_SimTime":          # dates the speed frames after it, as read_log does
                anchor_s, anchor_cycles = frame.signals["SIM_TIME"], cycles
            elif frame.name == "PLANT_Speeds":
                cycles += 1
            elif frame.name == "CONTROLLER_TorqueRef":
                last_ref = cycles
            elif frame.name == "ACTUATOR_Feedback":
                now_timeout = frame.signals["STATUS"] == timeout_status
                if now_timeout and not in_timeout and last_ref is not None:
                    gaps.append((anchor_s + (cycles - anchor_cycles - 1) * period_s, cycles - last_ref))
                in_timeout = now_timeout
    return gaps


def late_places(run_dir, t0_s, t1_s, period_s, gap_periods):
    """How many places the plant's and the actuator's frames can have moved among each other's on
    the bus over the landing's window [t0_s, t1_s], from each node's own record of its cycles
    (<node>_timing.csv). The actuator's cycles are released `gap_periods` after the plant's
    (2 x clock.response_offset), so a plant frame L periods late passes floor(L + 1 - gap) actuator
    frames, and an actuator frame L periods late floor(L + gap) plant frames."""
    def late_periods(node, origin_s=None):
        with open(run_dir / f"{node}_timing.csv") as f:
            rows = [tuple(map(float, line.split(","))) for line in list(f)[1:]]
        scale = json.loads((run_dir / f"{node}_stats.json").read_text())["time_scale"]
        origin_s = rows[0][0] if origin_s is None else origin_s   # the plant's first counted cycle: t = 0
        late_s = max((late for release, late, _ in rows if t0_s <= (release - origin_s) * scale <= t1_s),
                     default=0.0)
        return late_s * scale / period_s, origin_s

    plant, origin_s = late_periods("plant")
    actuator, _ = late_periods("actuator", origin_s)
    return math.floor(plant + 1 - gap_periods) + math.floor(actuator + gap_periods)


def events_between(summary, t0, t1):
    return [e["what"] for e in summary["events"] if t0 <= e["time_s"] <= t1]


@pytest.mark.cost(113)
def test_every_fault_detected_and_the_aircraft_stops(faulty_run):
    out, s = faulty_run
    assert s["stopped"]
    # total loss of speed frames: the controller's E2E timeout, then FAILSAFE on the bus
    assert "controller FAILSAFE" in events_between(s, 0.4, 0.8)
    # corrupt feedback: the plant's CRC check counts it (its status frame) and it holds the torque
    seen = events_between(s, 1.0, 1.6)
    assert "plant E2E_CRC_ERRORS" in seen and "plant FEEDBACK_TIMEOUT_HOLD" in seen
    # killed controller: the actuator annunciates it and ramps to its safe torque
    killed_at = next(t for t, what in s["bus_faults"] if what == "kill controller")   # as the orchestrator did it
    assert any(e["what"] == "actuator REF_TIMEOUT_SAFE_RAMP" and killed_at <= e["time_s"] <= killed_at + 0.5
               for e in s["events"])
    # ... within its timeout of the controller's last frame. Counted in plant cycles on the bus, from the
    # frame, not from the kill: how long a dying process takes to stop sending is the host's business.
    scn = load_scenario(out / "scenario.yaml")
    timeout = scn.e2e.timeout_cycles
    # (Only the kill's episode: a host that stalls one node alone makes episodes of its own.)
    period_s = scn.plant.frame_period_s
    gaps = ref_timeout_gaps_cycles(out / "bus.log", period_s)
    kill_at, kill_gap = next(((t, g) for t, g in gaps if t >= killed_at - 0.002), (None, None))
    assert kill_gap is not None, gaps
    # -1/+1: a frame's place within its cycle on the bus; +1: the cycle that notices (measured: 3).
    # A host that made the plant or the actuator late there reorders their frames by as many places
    # as their own timing says (once a fresh clone counted 6: plant 0.73, actuator 1.09 periods late).
    window = (kill_at - (timeout + 3) * period_s, kill_at + period_s)
    slack = late_places(out, *window, period_s, gap_periods=2 * scn.clock.response_offset)
    assert timeout - 1 - slack <= kill_gap <= timeout + 2 + slack, (gaps, slack)
    assert [f[1] for f in s["bus_faults"]] == ["babble", "end babble", "kill controller", "end kill"]


def test_babble_was_on_the_bus_and_filtered_out(faulty_run):
    out, s = faulty_run
    scn = load_scenario(out / "scenario.yaml")
    log = read_log(out / "bus.log", Codec.load(), scn)
    assert log.unknown_frames > 1000                       # cangen's flood is in the recording
    stats = json.loads((out / "stats.json").read_text())
    for node in ("plant", "actuator"):
        assert stats["nodes"][node]["unknown_frames"] == 0  # the kernel filter kept it from the nodes
    assert stats["nodes"]["controller-restart1"]["exit_reason"] == "landing ended"


@pytest.mark.cost(21)
def test_run_killed_mid_landing_keeps_a_decodable_log_and_says_so(tmp_path):
    out = tmp_path / "run"
    # in lock step: the run ends the same way at any clock, without calibration or a scaled wall time
    proc = subprocess.Popen([sys.executable, "-m", "abs_hil", "run", "--quiet", "--set", "clock.mode=lockstep",
                             "--out", str(out)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:      # wait until the landing is under way on the bus
        if (out / "bus.log").exists() and (out / "bus.log").stat().st_size > 200_000:
            break
        time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143
    assert "interrupted by SIGTERM" in err and "Traceback" not in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["incomplete"] and not summary["stopped"] and "SIGTERM" in summary["reason"]
    with can.LogReader(str(out / "bus.log")) as reader:
        frames = list(reader)
    codec = Codec.load()
    decoded = [codec.decode(m) for m in frames]
    assert len(frames) > 1000 and all(f is not None and f.crc_ok for f in decoded)
    assert 0.5 < summary["stop_time_s"] < 15.0          # the trace runs up to the kill
