"""The rig end to end: three real node processes on a real vcan0 (native, or in the UML guest).

Run through `scripts/vcan_exec.sh` (make test does): these tests skip nowhere silently; they
fail when vcan0 is missing.
"""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from realtime_retry import land_with_the_rigs_remedy

from abs_hil.analysis.buslog import read_log
from abs_hil.analysis.summary import summarize
from abs_hil.bus.codec import Codec
from abs_hil.config.scenario import load_scenario
from abs_hil.rig.sim import run_landing
from controller_node.modes import Mode

pytestmark = pytest.mark.vcan
# cost(s): wall seconds in the UML guest (vcan_tests.sh --durations=0, 2026-12-17 17:15, two guests on an
# otherwise idle 2-core host), for balancing the shares
ROOT = Path(__file__).resolve().parent.parent
# A short landing (2.5 s from 10 m/s) for the tests of how the rig starts, ends and fails.
SHORT = ["--set", "initial.aircraft_speed_mps=10", "--set", "initial.wheel_ground_speed_mps=10"]
# The real-time landing: from 16 m/s (4.0 s, against the paper's 17.8 s) it brakes through the
# approach to the optimal slip, the tracking, the dropout and the stop, at less than a quarter of the
# wall time at the scales the guests hold (0.03-0.1). The paper's own landing goes over the bus in
# lock step (lockstep_run), and is held there to Table 3.
REALTIME = ["--set", "initial.aircraft_speed_mps=16", "--set", "initial.wheel_ground_speed_mps=16"]
# The shortest landing that still stops (1.3 s from 5 m/s), where only the frames' contents matter.
TINY = ["--set", "initial.aircraft_speed_mps=5", "--set", "initial.wheel_ground_speed_mps=5"]


def abs_hil(*args, timeout=600, cwd=ROOT, env=None):
    return subprocess.run([sys.executable, "-m", "abs_hil", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd, env=env)


def run_rig(tmp_path, name, *sets):
    out = tmp_path / name
    proc = abs_hil("run", "--quiet", *sets, "--out", str(out))
    assert proc.returncode == 0, proc.stderr + proc.stdout
    return out, json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def lockstep_run(tmp_path_factory):
    return run_rig(tmp_path_factory.mktemp("lockstep"), "ablf", "--set", "clock.mode=lockstep")


@pytest.fixture(scope="module")
def realtime_run(tmp_path_factory):
    """A real-time landing at the scale calibration picks (clock.time_scale auto).

    Should the host get busier after calibration, the rig stops the run (exit 5) and says so:
    the stalled-plant tests below hold that. The remedy it names is a lower time scale, and this
    fixture takes it, at most twice, at half the scale each time; each try is kept in `tries`.
    """
    _, out, summary, tries = land_with_the_rigs_remedy(
        lambda sets, out: abs_hil("run", "--quiet", *REALTIME, *sets, "--out", str(out)),
        tmp_path_factory.mktemp("realtime"), "ablf")
    summary["tries"] = tries
    return out, summary


def test_vcan0_is_a_real_socketcan_link():
    import can
    with can.Bus(interface="socketcan", channel="vcan0") as a, \
            can.Bus(interface="socketcan", channel="vcan0", can_filters=[{"can_id": 0x7AB, "can_mask": 0x7FF}]) as b:
        a.send(can.Message(arbitration_id=0x7AB, data=b"\x01\x02", is_extended_id=False))
        got = b.recv(2.0)
    assert got is not None and got.arbitration_id == 0x7AB and bytes(got.data) == b"\x01\x02"


@pytest.mark.cost(61)
def test_lockstep_over_the_bus_equals_sim(lockstep_run):
    run_dir, bus = lockstep_run
    scn = load_scenario(None)
    landing = run_landing(scn, codec=Codec.load())     # sim with the bus's DBC encoding
    sim = summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
    assert sim["stop_time_s"] == pytest.approx(17.0, rel=0.05)            # Table 3's ABLF row
    assert sim["stop_distance_m"] == pytest.approx(625.0, rel=0.05)
    assert bus["stopped"] and bus["source"] == "bus" and bus["clock"] == "lockstep"
    assert bus["realtime_held"] is None and bus["time_scale"] is None     # not paced on a clock
    # Equal to the DBC's resolution of the figures the log carries (SIM_TIME 1 us, DISTANCE 0.02 m).
    assert bus["stop_time_s"] == pytest.approx(sim["stop_time_s"], abs=1e-6)
    assert bus["stop_distance_m"] == pytest.approx(sim["stop_distance_m"], abs=0.01)
    assert bus["max_slip_after_1s"] < bus["k_c"]
    assert bus["time_in_region_s"]["deep"] == 0.0


def test_lockstep_log_is_complete_and_clean(lockstep_run):
    run_dir, _ = lockstep_run
    scn = load_scenario(run_dir / "scenario.yaml")
    log = read_log(run_dir / "bus.log", Codec.load(), scn)
    stats = json.loads((run_dir / "stats.json").read_text())
    assert sum(log.crc_errors.values()) == 0
    assert sum(log.counter_errors.values()) == 0, log.counter_errors   # every counter step is +1
    plant = stats["nodes"]["plant"]
    # the recorder saw every frame the nodes sent
    for node in stats["nodes"].values():
        for name, n in node["frames_sent"].items():
            assert log.frames[name] == n, (name, log.frames[name], n)
    cycles = round(plant["sim_time_s"] / scn.plant.frame_period_s)
    for name in ("PLANT_Speeds", "CONTROLLER_TorqueRef", "ACTUATOR_Feedback"):
        assert abs(log.frames[name] - cycles) <= 2
    for node in ("plant", "controller", "actuator"):
        assert stats["nodes"][node]["crc_errors"] == 0 and stats["nodes"][node]["counter_errors"] == 0


@pytest.mark.cost(96)
def test_realtime_landing_matches_sim(realtime_run):
    """Scaled real time lands like the deterministic model (the paper's landing from 16 m/s; the
    lock-step test holds the whole landing to the paper's figures).

    The time scale is whatever calibration found this machine holds (clock.time_scale auto); the
    scenario's periods stay the paper's 1 ms. Real time held means every node kept its schedule,
    so the landing equals `sim` within 1 %, without fail-safe and without recorder losses.
    """
    run_dir, s = realtime_run
    assert s["stopped"] and s["clock"] == "realtime"
    assert s["realtime_held"] is True and 0 < s["time_scale"] <= 1.0
    assert "(auto)" in s["time_scale_reason"] or len(s["tries"]) > 1     # a retry runs at the scale it sets
    assert s["scenario"]["plant"]["frame_period_s"] == 1e-3
    scn = load_scenario(run_dir / "scenario.yaml")
    landing = run_landing(scn)
    sim = summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
    assert s["scenario"]["initial"]["aircraft_speed_mps"] == 16.0
    assert sim["stop_time_s"] == pytest.approx(3.99, abs=0.05)     # measured in sim (3.985 s / 32.96 m)
    assert s["stop_time_s"] == pytest.approx(sim["stop_time_s"], rel=0.01)
    assert s["stop_distance_m"] == pytest.approx(sim["stop_distance_m"], rel=0.01)
    assert s["max_slip_after_1s"] < s["k_c"] and s["time_in_region_s"]["deep"] == 0.0
    assert s["recorder_lost_frames"] == 0 and s["log_counter_breaks"] == 0
    stats = json.loads((run_dir / "stats.json").read_text())
    assert stats["nodes"]["controller"]["samples_by_mode"].get("FAILSAFE", 0) == 0
    trace = np.genfromtxt(run_dir / "trace.csv", delimiter=",", names=True)
    assert not (trace["mode"] == Mode.FAILSAFE).any()       # no MODE=FAILSAFE in any logged reference


def test_realtime_messages_at_their_cycle_times(realtime_run):
    run_dir, _ = realtime_run
    scn = load_scenario(run_dir / "scenario.yaml")
    codec = Codec.load()
    log = read_log(run_dir / "bus.log", codec, scn)
    time_scale = json.loads((run_dir / "summary.json").read_text())["time_scale"]
    for name in ("PLANT_Speeds", "CONTROLLER_TorqueRef", "ACTUATOR_Feedback", "PLANT_Diag", "PLANT_SimTime"):
        ts = np.asarray(log.timestamps[name]) * time_scale      # bus timestamps on the scaled clock
        gaps = np.diff(ts[len(ts) // 10: -len(ts) // 10])   # steady state, away from start and stop
        assert np.median(gaps) == pytest.approx(codec.cycle_time_s(name), rel=0.2), name
    stats = json.loads((run_dir / "stats.json").read_text())
    assert 0 < stats["bus"]["share"] < 0.4
    for node in ("plant", "controller", "actuator"):
        st = stats["nodes"][node]
        assert st["cycles"] > 1000 and st["time_scale"] == time_scale and st["realtime_breach"] is None
        assert st["crc_errors"] == 0


@pytest.mark.cost(34)
def test_candump_piped_through_cantools_decode_shows_our_signals(tmp_path):
    dump = tmp_path / "candump.txt"
    with open(dump, "w") as f:
        candump = subprocess.Popen(["candump", "-L", "vcan0"], stdout=f)
        try:
            time.sleep(0.3)
            proc = abs_hil("run", "--quiet", *TINY, "--set", "clock.mode=lockstep", "--out", str(tmp_path / "r"))
        finally:
            candump.terminate()
            candump.wait(5)
    assert proc.returncode == 0, proc.stderr
    decoded = subprocess.run([sys.executable, "-m", "cantools", "decode", str(ROOT / "dbc/abs_hil.dbc")],
                             stdin=open(dump), capture_output=True, text=True, timeout=300).stdout
    for text in ("PLANT_Speeds(", "AIRCRAFT_SPEED:", "CONTROLLER_TorqueRef(", "TORQUE_REF:", "ACTUATOR_Feedback(",
                 "TORQUE_MEAS:", "PLANT_Diag(", "SLIP:", "PLANT_SimTime("):
        assert text in decoded
    # the run folder's own log decodes offline too
    own = subprocess.run([sys.executable, "-m", "cantools", "decode", str(ROOT / "dbc/abs_hil.dbc")],
                         stdin=open(tmp_path / "r" / "bus.log"), capture_output=True, text=True, timeout=300)
    assert "LANDING_STATE: 'STOPPED'" in own.stdout or "LANDING_STATE: STOPPED" in own.stdout


def one_error_line(proc, *needles):
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr, proc.stderr
    errors = [line for line in lines if "error:" in line]
    assert len(errors) == 1, proc.stderr
    for n in needles:
        assert n in errors[0], errors[0]


@pytest.mark.cost(3)
def test_missing_bus_is_one_line(tmp_path):
    proc = abs_hil("run", "--quiet", *SHORT, "--set", "can.channel=vcan9", "--out", str(tmp_path / "r"), timeout=60)
    one_error_line(proc, "vcan9", "up_vcan.sh")


@pytest.mark.cost(3)
def test_dbc_lacking_a_message_is_refused(tmp_path):
    text = (ROOT / "dbc/abs_hil.dbc").read_text()
    trimmed = tmp_path / "trimmed.dbc"
    trimmed.write_text(text.replace("BO_ 288 ACTUATOR_Feedback", "BO_ 288 ACTUATOR_Feedbock"))
    proc = abs_hil("run", "--quiet", *SHORT, "--set", f"can.dbc_path={trimmed}", "--out", str(tmp_path / "r"),
                   timeout=60)
    one_error_line(proc, "ACTUATOR_Feedback")


@pytest.mark.cost(13)
def test_a_landing_that_runs_out_of_time_is_not_stopped_not_a_dead_node(tmp_path):
    """The plant's end at plant.max_time_s is the landing's result: exit 1 and 'not stopped', the
    summary complete, no node reported dead."""
    proc = abs_hil("run", "--quiet", *SHORT, "--set", "clock.mode=lockstep", "--set", "plant.max_time_s=0.3",
                   "--out", str(tmp_path / "r"), timeout=300)
    assert proc.returncode == 1, proc.stderr
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["reason"] == "not stopped after plant.max_time_s = 0.3 s" and not summary["stopped"]
    assert "died" not in proc.stderr and "died" not in summary["reason"]
    assert summary["stop_time_s"] == pytest.approx(0.3, abs=2e-3)


@pytest.mark.cost(7)
def test_node_dying_at_startup_is_reported(tmp_path):
    """A controller that exits at start-up: the run ends, names it and its exit code, no hang."""
    fake = tmp_path / "fake"
    (fake / "controller_node").mkdir(parents=True)
    (fake / "controller_node" / "__init__.py").write_text("")
    (fake / "controller_node" / "__main__.py").write_text(
        "import sys\nprint('controller_node: error: boom')\nsys.exit(7)\n")
    env = dict(os.environ, PYTHONPATH=str(fake))
    t0 = time.monotonic()
    proc = abs_hil("run", "--quiet", *SHORT, "--out", str(tmp_path / "r"), cwd=fake, env=env, timeout=120)
    assert time.monotonic() - t0 < 60
    assert proc.returncode == 3
    assert "controller node died (exit code 7)" in proc.stderr
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["incomplete"] and "controller node died" in summary["reason"]


def _pid_of(node: str, run_dir: Path, timeout_s: float = 120) -> int:
    """The PID of the rig's `node` process for this run folder (its --stats path names it)."""
    deadline = time.monotonic() + timeout_s
    marker = str(run_dir / f"{node}_stats.json")
    while time.monotonic() < deadline:
        for p in Path("/proc").iterdir():
            if p.name.isdigit():
                try:
                    args = (p / "cmdline").read_bytes().split(b"\0")
                except OSError:
                    continue
                if f"{node}_node".encode() in args and marker.encode() in args:
                    return int(p.name)
        time.sleep(0.05)
    raise AssertionError(f"no {node} process for {run_dir}")


def _plant_wall_period_s(pid: int) -> float:
    """The plant's period in wall seconds: the paper's 1 ms over the time scale on its command line
    (`--time-scale`, what calibration picked for this run)."""
    args = Path(f"/proc/{pid}/cmdline").read_bytes().decode().split("\0")
    return 1e-3 / float(args[args.index("--time-scale") + 1])


def _stall_plant_mid_landing(run_dir: Path, proc: subprocess.Popen, stall_s: float = 1.0) -> None:
    """SIGSTOP the plant once the landing is under way, SIGCONT it stall_s of wall time later, or
    30 of its periods (past clock.max_lateness_periods, 20) where those are longer: a guest that
    calibrated beside a busy one ran at 0.019, 53 ms a period, and 1 s was 19 of them."""
    import signal
    pid = _pid_of("plant", run_dir)
    stall_s = max(stall_s, 30 * _plant_wall_period_s(pid))
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:   # braking frames on the bus
        if (run_dir / "bus.log").exists() and (run_dir / "bus.log").stat().st_size > 100_000:
            break
        time.sleep(0.05)
    os.kill(pid, signal.SIGSTOP)
    time.sleep(stall_s)
    os.kill(pid, signal.SIGCONT)


def _stalled_run(tmp_path, *sets):
    out = tmp_path / "r"
    proc = subprocess.Popen([sys.executable, "-m", "abs_hil", "run", "--quiet", *SHORT, *sets, "--out", str(out)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _stall_plant_mid_landing(out, proc)
        stdout, stderr = proc.communicate(timeout=600)
    finally:
        if proc.poll() is None:
            proc.kill()
    return proc.returncode, stdout, stderr, json.loads((out / "summary.json").read_text())


@pytest.mark.cost(59)
def test_a_stalled_plant_stops_the_run_and_says_so(tmp_path):
    """Overrun policy stop (the default): a plant stopped for 1 s of wall time ends the run with a
    non-zero exit, one error line naming the node and its lateness, and an incomplete summary."""
    rc, _, stderr, s = _stalled_run(tmp_path)
    assert rc == 5, stderr
    assert "Traceback" not in stderr
    errors = [line for line in stderr.splitlines() if "error:" in line]
    assert len(errors) == 1, stderr
    assert "real time not held: plant node woke" in errors[0] and "periods" in errors[0]
    assert "t_sim" in errors[0] and "clock.time_scale" in errors[0]
    assert s["incomplete"] and not s["stopped"] and "real time not held" in s["reason"]
    assert s["realtime_held"] is False and s["realtime_breach"]["node"] == "plant"
    assert s["realtime_breach"]["lateness_periods"] > s["scenario"]["clock"]["max_lateness_periods"]


@pytest.mark.cost(66)
def test_a_stalled_plant_under_continue_lands_and_says_real_time_was_not_held(tmp_path):
    # A fixed scale, not calibrated: under policy continue no lateness ends the run, so a host
    # slower than this scale needs still lands, and says so as the stall does
    rc, stdout, stderr, s = _stalled_run(tmp_path, "--set", "clock.overrun_policy=continue",
                                         "--set", "clock.time_scale=0.05")
    assert rc == 0, stderr
    assert s["stopped"] and s["realtime_held"] is False and s["realtime_breach"]["node"] == "plant"
    assert s["overruns"]["plant"]["lateness_max_s"] >= 0.5      # the stall, in wall time
    assert "real time NOT HELD" in stdout and "plant" in stdout


@pytest.mark.cost(22)
def test_an_external_controller_takes_its_place_on_the_bus(tmp_path):
    """`abs-hil run --only plant,actuator` starts two nodes and waits; a controller started by hand
    on the same bus (`--interface socketcan --channel vcan0`, as a real ECU would join) closes
    the loop, and the landing equals the rig's own lock-step landing."""
    sets = ["--set", "clock.mode=lockstep", *TINY]
    out = tmp_path / "external"
    rig = subprocess.Popen([sys.executable, "-m", "abs_hil", "run", "--quiet", "--only", "plant,actuator", *sets,
                            "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        ctrl = subprocess.run([sys.executable, "-m", "controller_node", "--interface", "socketcan",
                               "--channel", "vcan0", "--stats", str(tmp_path / "ecu_stats.json"), *sets],
                              capture_output=True, text=True, timeout=600, cwd=ROOT)
        rig_out, rig_err = rig.communicate(timeout=600)
    finally:
        if rig.poll() is None:
            rig.kill()
    assert ctrl.returncode == 0, ctrl.stderr
    assert rig.returncode == 0, rig_err + rig_out
    assert "waiting for the external controller node" in rig_err
    assert not (out / "controller_stats.json").exists()                 # the rig did not start one
    ecu = json.loads((tmp_path / "ecu_stats.json").read_text())
    assert ecu["exit_reason"] == "landing ended" and ecu["frames_sent"]["CONTROLLER_TorqueRef"] > 1000
    s = json.loads((out / "summary.json").read_text())
    scn = load_scenario(out / "scenario.yaml")
    landing = run_landing(scn, codec=Codec.load())
    sim = summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
    assert s["stopped"] and s["stop_time_s"] == pytest.approx(sim["stop_time_s"], abs=1e-6)
    assert s["stop_distance_m"] == pytest.approx(sim["stop_distance_m"], abs=0.01)


@pytest.mark.cost(26)
def test_a_law_from_outside_the_project_lands_over_the_bus(tmp_path):
    """examples/threshold_abs.py, copied to a folder outside the checkout and run from there,
    through controller.type: the controller node loads it and sends MODE=EXTERNAL."""
    elsewhere = tmp_path / "my_laws"
    elsewhere.mkdir()
    law = elsewhere / "threshold_abs.py"
    law.write_text((ROOT / "examples" / "threshold_abs.py").read_text())
    out = tmp_path / "r"
    proc = abs_hil("run", "--quiet", *TINY, "--set", "clock.mode=lockstep", "--set",
                   f"controller.type={law}:ThresholdAbs", "--set", "controller.params.slip_setpoint=0.15",
                   "--out", str(out), cwd=elsewhere)
    assert proc.returncode == 0, proc.stderr + proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stopped"] and summary["recorder_lost_frames"] == 0
    log = read_log(out / "bus.log", Codec.load(), load_scenario(out / "scenario.yaml"))
    # every row once the controller's first frame is in (the log's first speed frame comes before it)
    braking = (log.trace["time_s"] >= 0.01) & (log.trace["aircraft_speed_mps"] > 1.0)
    assert set(log.trace["mode"][braking].astype(int)) == {int(Mode.EXTERNAL)}
    assert log.trace["torque_ref_nm"].max() > 1000.0      # it braked


@pytest.mark.cost(116)
def test_a_campaigns_worst_landing_replays_over_the_bus(tmp_path):
    """`abs-hil campaign --replay 1`: the worst variant re-landed by the three node processes, in lock
    step (equal to the engine but for the DBC's resolution) and in real time (held, or said: exit 5)."""
    campaign = tmp_path / "tiny.yaml"
    campaign.write_text("name: tiny\nn: 2\nseed: 5\n"
                        "set: {actuator.model: ideal, initial.aircraft_speed_mps: 6, "
                        "initial.wheel_ground_speed_mps: 6}\n"
                        "vary: {aircraft.mass_kg: {uniform: [12000, 18000]}}\n")
    out = tmp_path / "o"
    proc = abs_hil("campaign", str(campaign), "--replay", "1", "--jobs", "1", "--out", str(out))
    replays = json.loads((out / "replay" / "replay.json").read_text())["replays"]
    assert [r["mode"] for r in replays] == ["lockstep", "realtime"], proc.stderr
    lock, real = replays
    # The bus summary's distance is PLANT_Diag's DISTANCE, at the DBC's 0.02 m: up to 0.01 m off, 2.2e-3
    # of these 4.9 m landings (sim: 4.898-4.903 m); the stop time is the plant's own, within one 20 us
    # integration step (measured: 20 us, the engine's step of the stop against the plant's).
    assert not lock["flagged"] and abs(lock["deviation"]["stop_distance_m"]) < 0.011 / 4.89
    step_s = lock["engine"]["stop_time_s"] * abs(lock["deviation"]["stop_time_s"])
    assert step_s <= 20e-6 * 1.001, step_s
    if real["exit_code"] == 5:            # real time not held on a busy host: flagged and said
        assert real["flagged"] and proc.returncode == 1 and "disagrees" in proc.stderr
    else:
        assert not real["flagged"] and real["bus"]["realtime_held"] and proc.returncode == 0, proc.stderr


@pytest.mark.cost(33)
def test_per_wheel_channels_over_vcan0_land_as_sim_on_can_fd_frames(tmp_path):
    """Per-wheel channels on split friction over a real vcan0 (MTU 72): the CAN FD frames go out and
    decode, a feedback frame per brake per cycle, and the lock-step landing is sim's with the DBC
    encoding to the last bit (the plant node's own stop time and distance)."""
    assert (Path("/sys/class/net/vcan0/mtu").read_text().strip()) == "72"
    sets = ["--set", "controller.channels=individual", "--set", "actuator.model=ideal", "--set", "clock.mode=lockstep",
            "--set", "initial.aircraft_speed_mps=12", "--set", "initial.wheel_ground_speed_mps=12"]
    run_dir, bus = run_rig(tmp_path, "split", "scenarios/split_mu.yaml", *sets)
    scn = load_scenario(str(run_dir / "scenario.yaml"))
    codec = Codec.load()
    landing = run_landing(scn, codec=codec)
    plant = json.loads((run_dir / "plant_stats.json").read_text())
    assert plant["sim_time_s"] == landing.trace["time_s"][-1]
    assert plant["stop_distance_m"] == landing.trace["distance_m"][-1]
    log = read_log(run_dir / "bus.log", codec, scn)
    cycles = log.frames["PLANT_WheelSpeeds"]
    assert cycles > 1000 and log.frames["PLANT_Speeds"] == 0
    assert all(log.frames[f"ACTUATOR_Feedback_{k}"] == cycles for k in range(1, 5))
    assert sum(log.crc_errors.values()) == 0 and sum(log.counter_errors.values()) == 0
    with open(run_dir / "bus.log") as f:      # candump's CAN FD notation: id##flags data, 20 bytes
        fd = [line.split()[2] for line in f if " 101##" in line]
    assert fd and all(len(frame.split("##")[1]) == 1 + 2 * 20 for frame in fd[:10])
    sim = summarize(landing.trace, scn, stopped=True, source="sim")
    assert [w["wheel"] for w in bus["wheels"]] == [1, 2, 3, 4]
    assert bus["max_abs_psi_deg"] == pytest.approx(sim["max_abs_psi_deg"], abs=0.05) and bus["max_abs_psi_deg"] > 0.5
    assert bus["runway_excursion"] is False
