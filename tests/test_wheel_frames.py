"""Per-wheel channels over the bus: the CAN FD frames of abs_hil/bus/wheel_frames.py, the nodes that
send and read them, a node serving some of the brakes, and what a bus run's summary makes of them."""

import threading

import can
import pytest
from lockstep_landing import lockstep_equals_sim

from abs_hil.analysis.buslog import read_log
from abs_hil.analysis.summary import bus_wheel_figures, summarize
from abs_hil.bench.buslog import analytic_per_wheel_bus_load
from abs_hil.bus.codec import Codec
from abs_hil.bus.interface import BusError, check_fd_mtu
from abs_hil.bus.load import fd_frame_time_s, frame_bits_worst_case
from abs_hil.bus.wheel_frames import check_bus_wheels, decoded_speeds, refs_signals, speeds_signals, wheel_frames
from abs_hil.config.scenario import load_scenario
from abs_hil.node.link import build_parser
from abs_hil.params import ScenarioError
from abs_hil.rig import virtual as virtual_rig
from abs_hil.rig.buslogs import BusLogs
from abs_hil.rig.sim import run_landing
from actuator_node.__main__ import served_brakes
from controller_node.ablf import ControlOutput
from controller_node.modes import Mode, Status
from plant_node.gear import wheel_places

SPLIT = ("initial.aircraft_speed_mps=8", "initial.wheel_ground_speed_mps=8", "clock.mode=lockstep",
         "can.interface=virtual", "actuator.model=ideal")


def split(channel, *extra):
    return load_scenario("scenarios/split_mu.yaml", [*SPLIT, f"can.channel={channel}", *extra])


def test_which_frames_carry_the_wheels():
    single = wheel_frames(load_scenario(None, []))
    assert (single.per_wheel, single.fd, single.speeds, single.refs, single.feedbacks) == (
        False, False, "PLANT_Speeds", "CONTROLLER_TorqueRef", ("ACTUATOR_Feedback",))
    assert single.feedback(3) == "ACTUATOR_Feedback"       # one frame for every brake
    each = wheel_frames(load_scenario(None, ["controller.channels=paired"]))
    assert (each.per_wheel, each.fd, each.speeds, each.refs, each.count) == (
        True, True, "PLANT_WheelSpeeds", "CONTROLLER_TorqueRefs", 4)
    assert each.feedbacks == tuple(f"ACTUATOR_Feedback_{k}" for k in range(1, 5))
    assert each.feedback(3) == "ACTUATOR_Feedback_3"


def test_the_per_wheel_frames_are_can_fd_with_bit_rate_switching():
    codec = Codec.load()
    for name in ("PLANT_WheelSpeeds", "CONTROLLER_TorqueRefs", "ACTUATOR_Feedback_2"):
        enc = codec.encoder(name)
        msg = enc.encode(dict.fromkeys(enc.signal_names, 0.0))
        assert msg.is_fd and msg.bitrate_switch and len(msg.data) == codec.db.get_message_by_name(name).length
        assert codec.decode(msg).crc_ok
    msg = codec.encoder("PLANT_Speeds").encode({"AIRCRAFT_SPEED": 1.0, "WHEEL_SPEED": 2.0, "AIR_GROUND": 0})
    assert not msg.is_fd and not msg.bitrate_switch and msg.dlc == 7


def test_speed_signals_by_wheel_number_and_gear():
    places = wheel_places(load_scenario(None, []).aircraft, load_scenario(None, []).wheel)
    assert [p.gear for p in places] == ["left", "left", "right", "right"]
    s = speeds_signals(70.0, [200.0, 201.0, 202.0, 203.0], True, [1.0, 1.0, 0.25, 0.25], places)
    assert s["WHEEL_SPEED_1"] == 200.0 and s["WHEEL_SPEED_4"] == 203.0
    assert (s["BRAKE_PEDAL_LEFT"], s["BRAKE_PEDAL_RIGHT"], s["AIR_GROUND"]) == (1.0, 0.25, 0)
    speeds, pedals = decoded_speeds(s, places)
    assert speeds == [200.0, 201.0, 202.0, 203.0] and pedals == [1.0, 1.0, 0.25, 0.25]
    # two wheels: the other signals are 0, and the frame encodes as the DBC has it
    two = load_scenario(None, ["aircraft.main_wheel_count=2"])
    s2 = speeds_signals(10.0, [30.0, 31.0], False, [0.5, 1.0], wheel_places(two.aircraft, two.wheel))
    assert (s2["WHEEL_SPEED_3"], s2["WHEEL_SPEED_4"], s2["BRAKE_PEDAL_LEFT"], s2["AIR_GROUND"]) == (0.0, 0.0, 0.5, 1)
    codec = Codec.load()
    back = codec.decode(codec.encoder("PLANT_WheelSpeeds").encode(s)).signals
    assert back["BRAKE_PEDAL_RIGHT"] == 0.25 and back["WHEEL_SPEED_2"] == pytest.approx(201.0, abs=5e-4)


def test_reference_signals_per_wheel():
    outs = [ControlOutput(torque_ref_nm=100.0 * k, mode=Mode.ABLF, status=Status.OK if k != 2 else Status.SENSOR_FAILED)
            for k in range(1, 4)]
    s = refs_signals(outs, 2, 55.5)
    assert [s[f"TORQUE_REF_{k}"] for k in range(1, 5)] == [100.0, 200.0, 300.0, 0.0]
    assert [s[f"STATUS_{k}"] for k in range(1, 5)] == [0, int(Status.SENSOR_FAILED), 0, 0]
    assert [s[f"MODE_{k}"] for k in range(1, 5)] == [int(Mode.ABLF)] * 3 + [0]
    assert (s["AUTOBRAKE_MODE"], s["REF_SPEED"]) == (2, 55.5)


def test_the_bus_refuses_what_its_frames_cannot_carry(tmp_path):
    six = load_scenario(None, ["controller.channels=individual", "aircraft.main_wheel_count=6"])
    with pytest.raises(ScenarioError, match="^aircraft.wheels: the bus carries 4 braked wheels"):
        check_bus_wheels(six)
    check_bus_wheels(load_scenario(None, ["aircraft.main_wheel_count=6"]))      # single: one frame for all
    for mtu, refused in ((16, True), (72, False)):
        (tmp_path / "vcan9").mkdir(exist_ok=True)
        (tmp_path / "vcan9" / "mtu").write_text(f"{mtu}\n")
        if refused:
            with pytest.raises(BusError, match="MTU 16 carries classical CAN only.*mtu 72"):
                check_fd_mtu("vcan9", str(tmp_path))
        else:
            check_fd_mtu("vcan9", str(tmp_path))


def test_served_brakes():
    assert served_brakes(None, 4) == [1, 2, 3, 4]
    assert served_brakes("3,1", 4) == [1, 3]
    for bad in ("0", "5", "1,1", "a", ""):
        with pytest.raises(ScenarioError, match="^--brakes: "):
            served_brakes(bad, 4)


@pytest.mark.parametrize("channels", ["individual", "paired"])
def test_lockstep_per_wheel_over_a_bus_equals_sim_with_the_dbc_encoding_exactly(tmp_path, channels):
    """A frame per wheel: with every value DBC-encoded as the bus carries it, `sim` lands the landing of
    the three nodes in lock step to the last bit, on a split runway where the wheels' commands part."""
    scn = split(f"pw-{channels}", f"controller.channels={channels}")
    results, landing, codec = lockstep_equals_sim(scn, tmp_path)
    refs = [landing.trace[f"wheel{k}_torque_ref_nm"] for k in range(1, 5)]
    if channels == "individual":
        assert max(abs(refs[0] - refs[2])) > 100.0      # the sides' commands parted: per wheel for real
    else:       # the pairs 1-3 and 2-4 share their slower wheel's command
        assert (refs[0] == refs[2]).all() and (refs[1] == refs[3]).all()
    log = read_log(tmp_path / "bus.log", codec, scn)
    cycles = log.frames["PLANT_WheelSpeeds"]
    assert cycles > 1000 and log.frames["PLANT_Speeds"] == 0 and log.frames["ACTUATOR_Feedback"] == 0
    assert all(log.frames[f"ACTUATOR_Feedback_{k}"] == cycles for k in range(1, 5))
    assert log.frames["CONTROLLER_TorqueRefs"] == cycles
    assert sum(log.crc_errors.values()) == 0 and sum(log.counter_errors.values()) == 0
    # the summary's per-wheel figures from the bus, against the same landing in process
    bus = summarize(log.trace, scn, stopped=log.stopped, source="bus")
    bus.update(bus_wheel_figures(log.trace, log.wheel_rows, scn))
    sim = summarize(landing.trace, scn, stopped=True, source="sim")
    assert bus["max_abs_y_m"] == pytest.approx(sim["max_abs_y_m"], abs=0.01)        # 10 ms samples, 1 mm
    assert bus["max_abs_psi_deg"] == pytest.approx(sim["max_abs_psi_deg"], abs=0.05)
    assert bus["runway_excursion"] is sim["runway_excursion"] is False
    # The bus's slip is against the aircraft's speed, the plant's against each wheel's own (the yaw rate
    # moves a wheel 3.8 m off the axis): at 8 m/s that is some tens of ms of deep slip.
    for b, s in zip(bus["wheels"], sim["wheels"]):
        assert b["wheel"] == s["wheel"]
        assert b["deep_slip_s"] == pytest.approx(s["deep_slip_s"], abs=0.05)
        assert b["max_slip_after_1s"] == pytest.approx(s["max_slip_after_1s"], abs=0.01)


def test_two_actuator_nodes_each_serving_two_brakes_land_as_one(tmp_path):
    """`--brakes`: a node serves some of the brakes (a real EMA controller could take the others); two
    nodes serving 1,2 and 3,4 land exactly as one node serving all four."""
    import actuator_node.__main__ as actuator_main
    import controller_node.__main__ as controller_main
    import plant_node.__main__ as plant_main

    scn = split("pw-split-brakes", "controller.channels=individual")
    codec = Codec.load()
    recorder = can.Bus(interface="virtual", channel=scn.can.channel)
    logs = BusLogs(tmp_path / "bus.log", ("log",), codec.path)
    notifier = can.Notifier(recorder, list(logs.live))
    results = {}

    def node(name, module, argv, listening=None):
        args = build_parser(name).parse_args(argv)
        args.listening = listening
        try:
            results[name] = module.run(scn, codec, args)
        except Exception as exc:
            results[name] = {"exit_reason": f"{type(exc).__name__}: {exc}"}

    # The node serving 3,4 sends no status frame, so the plant cannot wait for it: the plant starts only
    # once that node receives (else, on a busy host, it missed cycle 0's references, and the plant waited).
    listening = threading.Event()
    threads = [threading.Thread(target=node, args=a, daemon=True)
               for a in (("actuator34", actuator_main, ["--brakes", "3,4"], listening),
                         ("actuator", actuator_main, ["--brakes", "1,2"]), ("controller", controller_main, []))]
    for t in threads:
        t.start()
    assert listening.wait(30), results
    node("plant", plant_main, [])
    for t in threads:
        t.join(10)
    notifier.stop()
    logs.stop_live()
    recorder.shutdown()
    assert results["plant"]["exit_reason"] == "stopped", results
    assert results["actuator"]["brakes"] == [1, 2] and results["actuator34"]["brakes"] == [3, 4]
    # only the node serving brake 1 sends ACTUATOR_Status; each sends its brakes' feedback
    assert "ACTUATOR_Status" in results["actuator"]["frames_sent"]
    assert "ACTUATOR_Status" not in results["actuator34"]["frames_sent"]
    assert set(results["actuator34"]["frames_sent"]) == {"ACTUATOR_Feedback_3", "ACTUATOR_Feedback_4"}
    landing = run_landing(scn, codec=codec)
    assert results["plant"]["sim_time_s"] == landing.trace["time_s"][-1]
    assert results["plant"]["stop_distance_m"] == landing.trace["distance_m"][-1]


def test_the_per_wheel_bus_load_by_hand():
    """docs/bus.md's figure: the CAN FD frames with bit-rate switching at 1 / 5 Mbit/s, the slow frames
    classical, worst case stuffed, under half of the bus's time."""
    load = analytic_per_wheel_bus_load(Codec.load(), 1e6, 5e6)
    fd = 1000 * (fd_frame_time_s(20, 1e6, 5e6) + fd_frame_time_s(16, 1e6, 5e6) + 4 * fd_frame_time_s(8, 1e6, 5e6))
    slow = (100 * (2 * frame_bits_worst_case(8) + frame_bits_worst_case(6)) + 50 * frame_bits_worst_case(5)
            + 10 * 3 * frame_bits_worst_case(8) + 2 * frame_bits_worst_case(8)) / 1e6
    assert load["share"] == pytest.approx(fd + slow)
    assert 0.40 < load["share"] < 0.50
    names = {m["name"] for m in load["messages"]}
    assert "PLANT_Speeds" not in names and "PLANT_WheelSpeeds" in names and "PLANT_Body" in names


def test_a_brake_that_stops_responding_over_the_per_wheel_bus(tmp_path):
    """The fault matrix's "brake 2 stops responding" (abs_hil/rig/fault_matrix.py), from 0.3 s here: the
    torque brake 2 reports (and the plant applies) stuck at 0. The other three stop the aircraft, keeping
    14 CFR 25.735(e)'s half of the fault-free mean deceleration."""
    from abs_hil.rig.fault_matrix import keeps_single_failure_decel, matrix, with_faults
    row = next(r for r in matrix(1e-3) if r[0].startswith("brake 2 stops responding"))
    fault = dict(row[2][0], start_s=0.3)
    base_scn = load_scenario(None, [*SPLIT[:-1], "can.channel=pw-brake", *row[3]])
    scn = with_faults(base_scn, [fault])
    codec = Codec.load()
    results, _ = virtual_rig.land_on_virtual_bus(scn, codec, tmp_path / "bus.log")
    assert results["plant"]["exit_reason"] == "stopped"
    log = read_log(tmp_path / "bus.log", codec, scn)
    faulty = summarize(log.trace, scn, stopped=log.stopped, source="bus")
    base = run_landing(base_scn, codec=codec)
    fault_free = summarize(base.trace, base_scn, stopped=True, source="sim")
    assert faulty["stop_distance_m"] > 1.1 * fault_free["stop_distance_m"]     # a quarter of the braking gone
    share, ok = keeps_single_failure_decel(faulty, fault_free)
    assert ok and 0.5 <= share < 0.95
    with can.LogReader(str(tmp_path / "bus.log")) as reader:
        torques = [(f.signals["TORQUE_MEAS"], f.name) for f in map(codec.decode, reader)
                   if f is not None and f.name in ("ACTUATOR_Feedback_1", "ACTUATOR_Feedback_2")]
    late = torques[len(torques) // 2:]          # well after the onset
    assert all(t == 0.0 for t, name in late if name == "ACTUATOR_Feedback_2")
    assert max(t for t, name in late if name == "ACTUATOR_Feedback_1") > 1000.0
