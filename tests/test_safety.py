"""Fail-safe transitions of the controller's supervision, and the fault paths between bus and node."""

import pytest

from abs_hil.bus.codec import Codec
from abs_hil.bus.e2e import E2EReceiver, E2EState
from abs_hil.config.faults import FaultParams
from abs_hil.node.inject import FaultPath
from controller_node.ablf import ControlOutput
from controller_node.modes import Mode, Status
from controller_node.params import ControllerParams, FailsafeParams
from controller_node.supervisor import Supervisor


class FixedLaw:
    def step(self, v, w):
        return ControlOutput(4000.0, Mode.ABLF, Status.OK)


def sup(**kw):
    return Supervisor(FixedLaw(), ControllerParams(failsafe=FailsafeParams(**kw)), Mode.ABLF)


def test_timeout_reverts_to_capped_failsafe_and_recovers():
    s = sup(recover_samples=3, failsafe_torque_nm=2500.0)
    assert s.step(50.0, 140.0).mode == Mode.ABLF
    out = s.step(50.0, 140.0, timed_out=True)
    assert (out.mode, out.status, out.torque_ref_nm) == (Mode.FAILSAFE, Status.SPEED_TIMEOUT, 2500.0)
    # good data again: FAILSAFE holds for recover_samples - 1 samples, then the law is back
    assert [s.step(50.0, 140.0).mode for _ in range(3)] == [Mode.FAILSAFE, Mode.FAILSAFE, Mode.ABLF]


def test_implausible_speeds_revert_to_failsafe():
    s = sup()
    out = s.step(30.0, 30.0 / 0.3 + 10.0)       # wheel 3 m/s faster than the aircraft
    assert (out.mode, out.status) == (Mode.FAILSAFE, Status.SPEED_IMPLAUSIBLE)
    s = sup()
    s.step(30.0, 80.0)
    out = s.step(35.0, 80.0)                      # +5 m/s in one sample
    assert (out.mode, out.status) == (Mode.FAILSAFE, Status.SPEED_IMPLAUSIBLE)


def test_locked_wheel_protection_and_low_speed_dropout():
    s = sup()
    out = s.step(40.0, 0.2 * 40.0 / 0.3)          # slip 0.8 above 12 m/s: release
    assert (out.torque_ref_nm, out.status) == (0.0, Status.LOCKED_WHEEL_RELEASE)
    assert sup().step(8.0, 0.0).status == Status.OK   # below the protection's speed the law decides
    out = sup().step(0.05, 0.1)          # below the dropout the pilot's command, ramped (tests/test_dropout.py)
    assert (out.mode, out.status) == (Mode.OFF, Status.LOW_SPEED_DROPOUT)


@pytest.fixture
def codec():
    return Codec.load()


def speeds(codec, v=30.0, w=80.0):
    return codec.encoder("PLANT_Speeds").encode({"AIRCRAFT_SPEED": v, "WHEEL_SPEED": w, "AIR_GROUND": 0})


def path(codec, t=5.0, **kw):
    return FaultPath([FaultParams(**kw)], codec, lambda: t)


def test_fault_window_and_message_filter(codec):
    p = path(codec, t=1.0, kind="loss", rate=1.0, start_s=2.0, end_s=3.0)
    assert len(p(speeds(codec))) == 1                   # before the window
    p = path(codec, t=2.5, kind="loss", rate=1.0, start_s=2.0, end_s=3.0, message="PLANT_Diag")
    assert len(p(speeds(codec))) == 1                   # another message
    p = path(codec, t=2.5, kind="loss", rate=1.0, start_s=2.0, end_s=3.0, message="PLANT_Speeds")
    assert p(speeds(codec)) == []


def test_random_and_burst_loss(codec):
    p = path(codec, kind="loss", rate=0.1, start_s=0.0, seed=3)
    passed = sum(len(p(speeds(codec))) for _ in range(5000))
    assert 4400 < passed < 4600                         # 10 % lost, binomial sd ~ 21
    p = path(codec, kind="burst_loss", burst_frames=3, burst_every_frames=10, start_s=0.0)
    pattern = [len(p(speeds(codec))) for _ in range(20)]
    assert pattern == [0, 0, 0] + [1] * 7 + [0, 0, 0] + [1] * 7


def test_duplicate_gives_e2e_states(codec):
    rx = E2EReceiver("PLANT_Speeds", 0.001)
    dup = path(codec, kind="duplicate", start_s=0.0)
    states = [rx.check(codec.decode(m), 0.0) for _ in range(3) for m in dup(speeds(codec))]
    assert states == [E2EState.INITIAL, E2EState.REPEATED, E2EState.OK, E2EState.REPEATED,
                      E2EState.OK, E2EState.REPEATED]


def test_every_late_frame_of_a_reorder_is_a_wrong_sequence(codec):
    rx = E2EReceiver("PLANT_Speeds", 0.001)            # max_delta_counter 3
    swap = path(codec, kind="reorder", start_s=0.0)
    frames = [m for _ in range(16) for m in swap(speeds(codec))]
    # sent 0, 1, ..., 14, 0 (the counter wraps 14 -> 0); each pair arrives swapped
    assert [codec.decode(m).counter for m in frames] == [1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 0, 14]
    states = [rx.check(codec.decode(m), 0.0) for m in frames]
    # The late frame of each pair steps back by one (delta 14): a wrong sequence, and the receiver
    # resyncs on it; the next pair's early frame is then 3 ahead (0 after 12 too): some lost.
    assert states[1::2] == [E2EState.WRONG_SEQUENCE] * 8
    assert states == [E2EState.INITIAL, E2EState.WRONG_SEQUENCE] + \
        [E2EState.OK_SOME_LOST, E2EState.WRONG_SEQUENCE] * 7


def test_corruptions(codec):
    bad_crc = path(codec, kind="corrupt_crc", start_s=0.0)(speeds(codec))[0]
    f = codec.decode(bad_crc)
    assert f.dlc_ok and not f.crc_ok
    wrong = path(codec, kind="corrupt_data", start_s=0.0)(speeds(codec, 30.0, 80.0))[0]
    f = codec.decode(wrong)
    assert f.crc_ok and f.signals["WHEEL_SPEED"] != pytest.approx(80.0, abs=0.01)   # valid CRC, wrong data
    short = path(codec, kind="wrong_dlc", start_s=0.0)(speeds(codec))[0]
    assert not codec.decode(short).dlc_ok


def test_stuck_and_noisy_sensor_keep_valid_frames(codec):
    stuck = path(codec, kind="stuck_sensor", node="plant", path="tx", value=50.0, start_s=0.0)
    f = codec.decode(stuck(speeds(codec, 30.0, 80.0))[0])
    assert f.crc_ok and f.signals["WHEEL_SPEED"] == pytest.approx(50.0) and f.signals["AIRCRAFT_SPEED"] == \
        pytest.approx(30.0)
    noisy = path(codec, kind="noisy_sensor", node="plant", path="tx", value=1.0, start_s=0.0)
    values = [codec.decode(noisy(speeds(codec, 30.0, 80.0))[0]).signals["WHEEL_SPEED"] for _ in range(400)]
    mean = sum(values) / len(values)
    sd = (sum((v - mean) ** 2 for v in values) / len(values)) ** 0.5
    assert mean == pytest.approx(80.0, abs=0.2) and sd == pytest.approx(1.0, rel=0.15)


def test_delay_line_delivers_later_in_order(codec):
    import time
    got = []
    p = FaultPath([FaultParams(kind="delay", delay_s=0.05, start_s=0.0)], codec, lambda: 1.0, got.append)
    t0 = time.monotonic()
    for v in (12.0, 11.0, 10.0):
        msg = speeds(codec, v)
        msg.timestamp = 100.0 + v          # a kernel receive timestamp
        assert p(msg) == []
    t1 = time.monotonic()
    due = p.next_due_s()
    assert t0 + 0.05 <= due <= t1 + 0.05              # the first frame's push + its delay
    assert p.release_due(due - 1e-6) == 0 and got == []   # not due yet
    assert p.release_due(t1 + 0.05) == 3                  # all due: out in the order they went in
    assert p.next_due_s() is None
    p.stop()
    assert [codec.decode(m).signals["AIRCRAFT_SPEED"] for m in got] == pytest.approx([12.0, 11.0, 10.0])
    assert [m.timestamp for m in got] == pytest.approx([112.05, 111.05, 110.05])   # aged by the delay


def test_fault_params_are_checked():
    from abs_hil.config.scenario import from_mapping
    from abs_hil.params import ScenarioError
    for fault, key in (({"kind": "stuck_sensor", "node": "controller"}, "kind"), ({"start_s": 3, "end_s": 1}, "end_s"),
                       ({"kind": "gremlins"}, "kind"), ({"kind": "kill", "node": "plant"}, "node")):
        with pytest.raises(ScenarioError, match=rf"^faults\[0\]\.{key}"):
            from_mapping({"faults": [fault]})


def test_deep_slip_episodes_and_matrix_shape():
    import numpy as np

    from abs_hil.rig.fault_matrix import deep_episodes, matrix
    t = np.arange(0.0, 1.0, 0.1)
    slip = np.array([0.2, 0.35, 0.4, 0.2, 0.2, 0.5, 0.5, 0.5, 0.2, 0.31])
    assert deep_episodes(t, slip, 0.3) == [(0.1, pytest.approx(0.3)), (0.5, pytest.approx(0.8)), (0.9, 0.9)]
    rows = matrix(0.005)
    kinds = {f["kind"] for _, _, faults, _ in rows for f in faults}
    assert kinds == {"loss", "burst_loss", "delay", "jitter", "duplicate", "reorder", "corrupt_crc",
                     "corrupt_data", "wrong_dlc", "babble", "kill", "stuck_sensor", "noisy_sensor"}
    delays = [f["delay_s"] for name, _, faults, _ in rows for f in faults if f["kind"] in ("delay", "jitter")]
    assert max(delays) == pytest.approx(0.010)          # up to 2 periods, as the acceptance asks
    from abs_hil.config.scenario import Scenario
    from abs_hil.rig.fault_matrix import with_faults
    for _, _, faults, sets in rows:                      # every row passes the scenario loader's checks
        assert [f.kind for f in with_faults(Scenario(), faults, sets).faults] == [f["kind"] for f in faults]
    each = [(name, sets) for name, _, _, sets in rows if sets and "PLANT_Inertial" not in name]
    assert len(each) == 3 and all(sets == ["controller.channels=individual"] for _, sets in each)
    inertial = [sets for name, _, faults, sets in rows if faults[0].get("message") == "PLANT_Inertial"]
    assert inertial == [["controller.reference_speed=inertial"],
                        ["controller.reference_speed=inertial", "controller.channels=individual"]]


def test_the_fault_matrix_cannot_take_an_invalid_fault():
    from abs_hil.config.scenario import Scenario
    from abs_hil.params import ScenarioError
    from abs_hil.rig.fault_matrix import with_faults
    with pytest.raises(ScenarioError, match=r"^faults\[0\]\.rate"):
        with_faults(Scenario(), [{"kind": "loss", "rate": 1.5}])      # FaultParams(**f) took it


def test_detection_is_credited_to_what_the_fault_must_cause(tmp_path):
    """A host stall's timeout that comes first is not the fault's detection (docs/faults.md once
    credited "controller E2E_TIMEOUTS after 0 ms" to a noisy sensor)."""
    import json

    import numpy as np

    from abs_hil.analysis.buslog import ANNUNCIATED
    from abs_hil.rig.fault_matrix import judge, matrix, must_annunciate
    names = {f"{m.split('_')[0].lower()} {n}" for (m, _), ns in ANNUNCIATED.items() for n in ns}
    names |= {f"{node} {c}" for node in ("plant", "controller", "actuator")
              for c in ("E2E_CRC_ERRORS", "E2E_SEQ_ERRORS", "E2E_TIMEOUTS", "FRAMES_LOST")}
    names |= {f"{n} wheel {k}" for n in list(names) for k in range(1, 5)}     # a channel per wheel's own
    for _, _, faults, _ in matrix(0.001):
        assert set(must_annunciate(faults[0])) <= names      # each one a real annunciation
    kill = [{"kind": "kill", "node": "controller", "start_s": 5.0, "end_s": 6.0}]
    assert must_annunciate(kill[0]) == ("actuator E2E_TIMEOUTS", "actuator REF_TIMEOUT_SAFE_RAMP")
    assert must_annunciate({"kind": "delay", "node": "controller"}) == ()
    (tmp_path / "stats.json").write_text(json.dumps({"nodes": {"plant": {"crc_errors": 0, "counter_errors": 0,
                                                                         "frames_lost": 0}}}))
    np.savetxt(tmp_path / "trace.csv", [[0.0, 0.1], [6.0, 0.1]], delimiter=",", header="time_s,slip", comments="")
    summary = {"bus_faults": [[5.001, "kill controller"]], "stopped": True, "k_c": 0.3, "stop_distance_m": 650.0,
               "stop_time_s": 17.8, "max_slip_after_1s": 0.26, "time_in_region_s": {"deep": 0.0},
               "events": [{"time_s": 5.001, "what": "plant E2E_TIMEOUTS"},          # a stall, first
                          {"time_s": 5.004, "what": "actuator REF_TIMEOUT_SAFE_RAMP"}]}
    summary["scenario"] = {"initial": {"aircraft_speed_mps": 72.0}}
    base = {"stopped": True, "stop_distance_m": 646.0, "stop_time_s": 17.75, "scenario": summary["scenario"]}
    row = judge("controller killed", "kill", kill, tmp_path, summary, base, 0.001)
    assert row["detected_by"] == "actuator REF_TIMEOUT_SAFE_RAMP"
    assert row["detection_latency_s"] == pytest.approx(0.003)
    assert row["first_other_annunciation"] == {"what": "plant E2E_TIMEOUTS", "after_s": 0.0}
    assert row["mean_decel_share"] == pytest.approx(17.75 / 17.8)
    assert row["pass"]
