"""dbc/abs_hil.dbc and abs_hil.bus.codec: layout, resolution, clipping, E2E protect, corrupt frames,
python-can filtering and the cantools command line."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import uuid

import can
import cantools
import pytest
from reference_crc import reference_crc8_sae_j1850

from abs_hil.bus.codec import DEFAULT_DBC_PATH, REQUIRED, WRAPPING_SIGNALS, Codec, DbcError, Frame, apply_crc
from abs_hil.bus.wheel_frames import INERTIAL_ONLY, PER_WHEEL_ONLY

# Hand-copied from the interface brief: name -> (id, DLC, cycle ms, sender).
EXPECTED_MESSAGES = {
    "PLANT_Speeds": (0x100, 7, 1, "PLANT"),
    "CONTROLLER_TorqueRef": (0x110, 5, 1, "CONTROLLER"),
    "ACTUATOR_Feedback": (0x120, 8, 1, "ACTUATOR"),
    "PLANT_Diag": (0x300, 8, 10, "PLANT"),
    "CONTROLLER_Diag": (0x320, 5, 20, "CONTROLLER"),
    "PLANT_SimTime": (0x310, 6, 10, "PLANT"),
    "PLANT_BrakeHeat": (0x312, 8, 500, "PLANT"),
    "PLANT_Status": (0x500, 8, 100, "PLANT"),
    "CONTROLLER_Status": (0x510, 8, 100, "CONTROLLER"),
    "ACTUATOR_Status": (0x520, 8, 100, "ACTUATOR"),
    # per-wheel channels: CAN FD frames (abs_hil/bus/wheel_frames.py)
    "PLANT_WheelSpeeds": (0x101, 20, 1, "PLANT"),
    "CONTROLLER_TorqueRefs": (0x111, 16, 1, "CONTROLLER"),
    **{f"ACTUATOR_Feedback_{k}": (0x120 + k, 8, 1, "ACTUATOR") for k in range(1, 5)},
    "PLANT_Body": (0x302, 8, 10, "PLANT"),
    "PLANT_Inertial": (0x102, 7, 20, "PLANT"),
}

# Enum signals and their value tables, from the brief.
EXPECTED_CHOICES = {
    ("PLANT_Speeds", "AIR_GROUND"): {0: "GROUND", 1: "AIR"},
    ("CONTROLLER_TorqueRef", "MODE"): {0: "OFF", 1: "ABLF", 2: "PBM", 3: "FAILSAFE", 4: "EXTERNAL"},
    ("CONTROLLER_TorqueRef", "STATUS"): {0: "OK", 1: "SPEED_TIMEOUT", 2: "SPEED_IMPLAUSIBLE",
                                         3: "LOCKED_WHEEL_RELEASE", 4: "LOW_SPEED_DROPOUT",
                                         5: "E2E_ERROR", 6: "SENSOR_FAILED", 7: "HYDROPLANE_RELEASE",
                                         8: "TOUCHDOWN_PROTECTION", 9: "REFERENCE_RELEASE",
                                         10: "REFERENCE_FAILED"},
    ("CONTROLLER_TorqueRef", "AUTOBRAKE_STATE"): {0: "OFF", 1: "ARMED", 2: "ACTIVE", 3: "DISARMED"},
    ("CONTROLLER_TorqueRef", "AUTOBRAKE_MODE"): {0: "NONE", 1: "LO", 2: "MED", 3: "MAX", 4: "RTO"},
    ("ACTUATOR_Feedback", "STATUS"): {0: "OK", 1: "REF_TIMEOUT_SAFE_RAMP", 2: "CURRENT_LIMIT",
                                      4: "E2E_ERROR"},
    ("PLANT_Diag", "REGION"): {0: "HEALTHY", 1: "LIGHT", 2: "DEEP", 3: "STOPPED"},
    ("PLANT_Diag", "STATUS"): {0: "OK", 1: "FEEDBACK_TIMEOUT_HOLD", 2: "E2E_ERROR"},
    ("PLANT_SimTime", "LANDING_STATE"): {0: "WAITING", 1: "BRAKING", 2: "STOPPED", 3: "ABORTED"},
    ("PLANT_BrakeHeat", "BRAKES_HOT"): {0: "NORMAL", 1: "HOT"},
    **{(status, "NODE_STATE"): {0: "INIT", 1: "RUN", 2: "DEGRADED", 3: "FAILSAFE"}
       for status in ("PLANT_Status", "CONTROLLER_Status", "ACTUATOR_Status")},
}

# One representative payload per message (physical values) for round trips.
SAMPLES = {
    "PLANT_Speeds": {"AIRCRAFT_SPEED": 70.0, "WHEEL_SPEED": 233.3, "AIR_GROUND": 1},
    "CONTROLLER_TorqueRef": {"TORQUE_REF": 12345.5, "MODE": 1, "STATUS": 3, "AUTOBRAKE_STATE": 2, "AUTOBRAKE_MODE": 4},
    "ACTUATOR_Feedback": {"PRESSURE": 10_500_000.0, "TORQUE_MEAS": 12001.0,
                          "MOTOR_CURRENT": -12.3, "STATUS": 2},
    "PLANT_Diag": {"SLIP": 0.1234, "MU": 0.5678, "DISTANCE": 812.34, "REGION": 2, "STATUS": 1},
    "PLANT_SimTime": {"SIM_TIME": 123.456789, "LANDING_STATE": 1},
    # a cold brake below 0 C, two warm, and one past BRAKES HOT
    "PLANT_BrakeHeat": {"BRAKE_TEMP_1": -12.0, "BRAKE_TEMP_2": 243.0, "BRAKE_TEMP_3": 250.0, "BRAKE_TEMP_4": 371.0,
                        "BRAKES_HOT": 1},
    # lambda* of dry asphalt, and a mu* above 1 (raw 10287: the top bit of its 14 is set)
    "CONTROLLER_Diag": {"SLIP_REF": 0.1712, "MU_STAR": 1.0287},
    # wheel 3 locked (0), a full left pedal and an eased right one
    "PLANT_WheelSpeeds": {"AIRCRAFT_SPEED": 70.0, "WHEEL_SPEED_1": 233.3, "WHEEL_SPEED_2": 190.25,
                          "WHEEL_SPEED_3": 0.0, "WHEEL_SPEED_4": 1048.5, "AIR_GROUND": 1,
                          "BRAKE_PEDAL_LEFT": 1.0, "BRAKE_PEDAL_RIGHT": 0.375},
    "CONTROLLER_TorqueRefs": {"TORQUE_REF_1": 12345.5, "TORQUE_REF_2": 0.0, "TORQUE_REF_3": 32767.5,
                              "TORQUE_REF_4": 1.5, "STATUS_1": 0, "STATUS_2": 3, "STATUS_3": 8, "STATUS_4": 6,
                              "MODE_1": 1, "MODE_2": 3, "MODE_3": 4, "MODE_4": 2, "AUTOBRAKE_STATE": 2,
                              "AUTOBRAKE_MODE": 4, "REF_SPEED": 71.234},
    **{f"ACTUATOR_Feedback_{k}": {"PRESSURE": 10_500_000.0, "TORQUE_MEAS": 12001.0 + k,
                                  "MOTOR_CURRENT": -12.3, "STATUS": 2} for k in range(1, 5)},
    # left of the centreline and the nose left: both negative
    "PLANT_Body": {"LATERAL_OFFSET": -12.345, "HEADING": -94.5},
    # at rest with a negative bias, decelerating
    "PLANT_Inertial": {"GROUND_SPEED": -0.0123, "ACCEL": -3.456},
    **{status: {"E2E_CRC_ERRORS": 7, "E2E_SEQ_ERRORS": 250, "E2E_TIMEOUTS": 1,
                "DEADLINE_MISSES": 40000, "FRAMES_LOST": 9, "NODE_STATE": 2}
       for status in ("PLANT_Status", "CONTROLLER_Status", "ACTUATOR_Status")},
}


@pytest.fixture
def codec() -> Codec:
    return Codec.load()


# -- the DBC ---------------------------------------------------------------------------------------

def test_dbc_loads_strictly_with_cantools():
    db = cantools.database.load_file(str(DEFAULT_DBC_PATH), database_format="dbc", strict=True)
    assert sorted(n.name for n in db.nodes) == ["ACTUATOR", "CONTROLLER", "PLANT"]
    assert {m.name for m in db.messages} == set(EXPECTED_MESSAGES)


def test_default_path_is_repo_dbc():
    assert DEFAULT_DBC_PATH.parts[-3:] == ("abs_hil", "data", "abs_hil.dbc")     # package data
    assert DEFAULT_DBC_PATH.is_file() and not DEFAULT_DBC_PATH.is_symlink()
    top = DEFAULT_DBC_PATH.parents[2] / "dbc" / "abs_hil.dbc"     # what the user sees: the same file
    assert top.resolve() == DEFAULT_DBC_PATH.resolve()


def test_every_required_message_and_signal_exists(codec):
    assert set(REQUIRED) == set(EXPECTED_MESSAGES)
    for name, signals in REQUIRED.items():
        message = codec.db.get_message_by_name(name)
        names = {s.name for s in message.signals}
        assert set(signals) | {"CHECKSUM", "COUNTER"} == names, name


@pytest.mark.parametrize("name", sorted(EXPECTED_MESSAGES))
def test_ids_dlc_cycle_sender(codec, name):
    frame_id, dlc, cycle_ms, sender = EXPECTED_MESSAGES[name]
    message = codec.db.get_message_by_name(name)
    assert (message.frame_id, message.length, message.senders) == (frame_id, dlc, [sender])
    assert not message.is_extended_frame
    assert message.cycle_time == cycle_ms
    assert codec.cycle_time_s(name) == pytest.approx(cycle_ms / 1000.0)
    assert codec.frame_id(name) == frame_id
    assert codec.name_of(frame_id) == name
    assert message.send_type == "Cyclic"
    assert message.comment


@pytest.mark.parametrize("name", sorted(EXPECTED_MESSAGES))
def test_e2e_layout_and_signal_metadata(codec, name):
    message = codec.db.get_message_by_name(name)
    sig = {s.name: s for s in message.signals}
    assert (sig["CHECKSUM"].start, sig["CHECKSUM"].length) == (0, 8)
    assert (sig["COUNTER"].start, sig["COUNTER"].length) == (8, 4)
    assert (sig["COUNTER"].minimum, sig["COUNTER"].maximum) == (0, 14)
    for s in message.signals:
        assert s.byte_order == "little_endian", s.name
        assert s.comment, f"{name}.{s.name} lacks CM_"
        assert s.minimum is not None and s.maximum is not None, s.name
        if s.name not in ("CHECKSUM", "COUNTER"):
            assert s.start >= 12, s.name
    # payload signals do not overlap and fit the DLC (cantools strict also checks this)
    bits = sorted((s.start, s.start + s.length) for s in message.signals)
    for (_, end), (start, _) in zip(bits, bits[1:]):
        assert end <= start
    assert bits[-1][1] <= 8 * message.length


def test_units_and_ranges(codec):
    def sig(m, s):
        return codec.db.get_message_by_name(m).get_signal_by_name(s)
    expected = {  # (message, signal): (unit, length, signed, scale, min, max) from the brief
        ("PLANT_Speeds", "AIRCRAFT_SPEED"): ("m/s", 20, False, 1e-4, 0, 104.8575),
        ("PLANT_Speeds", "WHEEL_SPEED"): ("rad/s", 20, False, 1e-3, 0, 1048.575),
        ("CONTROLLER_TorqueRef", "TORQUE_REF"): ("N.m", 16, False, 0.5, 0, 32767.5),
        ("ACTUATOR_Feedback", "PRESSURE"): ("Pa", 16, False, 500, 0, 32.7675e6),
        ("ACTUATOR_Feedback", "TORQUE_MEAS"): ("N.m", 16, False, 0.5, 0, 32767.5),
        ("ACTUATOR_Feedback", "MOTOR_CURRENT"): ("A", 12, True, 0.1, -204.8, 204.7),
        ("PLANT_Diag", "SLIP"): ("", 14, False, 1e-4, 0, 1),
        ("PLANT_Diag", "MU"): ("", 14, False, 1e-4, 0, 1.6383),
        ("PLANT_Diag", "DISTANCE"): ("m", 18, False, 0.02, 0, 5242.86),     # a 1.9 km campaign landing fits
        ("PLANT_SimTime", "SIM_TIME"): ("s", 32, False, 1e-6, 0, 4294.967295),
        ("CONTROLLER_Diag", "SLIP_REF"): ("", 14, False, 1e-4, 0, 1),
        ("CONTROLLER_Diag", "MU_STAR"): ("", 14, False, 1e-4, 0, 1.6383),
        ("PLANT_Status", "DEADLINE_MISSES"): ("", 16, False, 1, 0, 65535),
        ("PLANT_Status", "E2E_CRC_ERRORS"): ("", 8, False, 1, 0, 255),
    }
    for (m, s), (unit, length, signed, scale, lo, hi) in expected.items():
        x = sig(m, s)
        assert (x.unit or "", x.length, x.is_signed) == (unit, length, signed), s
        assert x.scale == pytest.approx(scale) and x.offset == 0, s
        assert (x.minimum, x.maximum) == (pytest.approx(lo), pytest.approx(hi)), s
        # the physical range is representable in the bit field
        raw_lo = -(2 ** (length - 1)) if signed else 0
        raw_hi = 2 ** (length - 1) - 1 if signed else 2 ** length - 1
        assert raw_lo * scale <= lo + 1e-9 and hi <= raw_hi * scale + 1e-9, s


def test_value_tables(codec):
    for (m, s), choices in EXPECTED_CHOICES.items():
        got = codec.db.get_message_by_name(m).get_signal_by_name(s).choices
        assert {int(k): str(v) for k, v in got.items()} == choices, (m, s)


def test_counts_say_they_wrap(codec):
    for name in ("PLANT_Status", "CONTROLLER_Status", "ACTUATOR_Status"):
        message = codec.db.get_message_by_name(name)
        for s in WRAPPING_SIGNALS:
            assert "wraps modulo" in message.get_signal_by_name(s).comment


def test_bus_load_below_40_percent(codec):
    # canbusload stuffed length of a standard frame: 47 + 8*DLC + floor((34 + 8*DLC - 1) / 4)
    def bits(dlc):
        return 47 + 8 * dlc + (34 + 8 * dlc - 1) // 4
    assert (bits(5), bits(6), bits(7), bits(8)) == (105, 115, 125, 135)  # by hand
    # the single channel's frames (per-wheel channels carry theirs on CAN FD: tests/test_wheel_frames.py;
    # PLANT_Inertial goes out with controller.reference_speed inertial only)
    load = sum(bits(m.length) * 1000.0 / m.cycle_time for m in codec.db.messages
               if m.name not in PER_WHEEL_ONLY | INERTIAL_ONLY)
    # 125k + 105k + 135k (1 ms) + 13.5k + 11.5k (10 ms) + 5.25k (20 ms) + 3 * 1.35k (100 ms) + 270 (500 ms)
    assert load == pytest.approx(399_570)
    assert load / 1e6 < 0.40
    assert "39.96 %" in codec.db.buses[0].comment


# -- encode / decode -------------------------------------------------------------------------------

def test_every_message_has_a_sample():
    missing, unknown = sorted(set(EXPECTED_MESSAGES) - set(SAMPLES)), sorted(set(SAMPLES) - set(EXPECTED_MESSAGES))
    assert not missing and not unknown, f"no sample for {missing}; samples of no message {unknown}"
    for name, values in SAMPLES.items():
        assert set(values) == set(REQUIRED[name]), name


@pytest.mark.parametrize("name", sorted(SAMPLES))
def test_round_trip(codec, name):
    enc = codec.encoder(name)
    msg = enc.encode(SAMPLES[name])
    frame_id, dlc, _, _ = EXPECTED_MESSAGES[name]
    assert (msg.arbitration_id, msg.dlc, len(msg.data), msg.is_extended_id) == (frame_id, dlc, dlc, False)
    frame = codec.decode(msg)
    assert isinstance(frame, Frame)
    assert (frame.name, frame.frame_id, frame.crc_ok, frame.dlc_ok, frame.counter) == \
        (name, frame_id, True, True, 0)
    assert set(frame.signals) == set(SAMPLES[name])
    message = codec.db.get_message_by_name(name)
    for s, value in SAMPLES[name].items():
        half_lsb = message.get_signal_by_name(s).scale / 2
        assert frame.signals[s] == pytest.approx(value, abs=half_lsb + 1e-9), s


def test_known_encoding_of_plant_speeds(codec):
    # V = 70 m/s -> raw 700000 = 0xAAE60 at bits 12..31; w = 233.3 rad/s -> raw 233300 = 0x38F54 at
    # bits 32..51; counter 0 -> byte 1 = 0x00 | (0x0 << 4). By hand: 00 E6 AA 54 8F 03 after the CRC.
    msg = codec.encoder("PLANT_Speeds").encode({"AIRCRAFT_SPEED": 70.0, "WHEEL_SPEED": 233.3, "AIR_GROUND": 0})
    assert bytes(msg.data[1:]) == bytes.fromhex("00E6AA548F03")
    assert msg.data[0] == 0x5F   # see tests/test_e2e.py::test_crc_of_our_frame
    # AIR_GROUND: GROUND is 0 (the bit clear, as every frame before the signal); AIR sets bit 52, bit 4 of byte 6
    air = codec.encoder("PLANT_Speeds").encode({"AIRCRAFT_SPEED": 70.0, "WHEEL_SPEED": 233.3, "AIR_GROUND": 1})
    assert bytes(air.data[2:]) == bytes.fromhex("E6AA548F13")      # (its counter is the next one)
    assert codec.decode(air).crc_ok and codec.decode(air).signals["AIR_GROUND"] == 1
    assert codec.decode(msg).signals["AIR_GROUND"] == 0


def test_known_encoding_of_controller_diag(codec):
    # SLIP_REF 0.1712 -> raw 1712 = 0x6B0 at bits 12..25; MU_STAR 1.0287 -> raw 10287 = 0x282F at
    # bits 26..39; counter 0 at bits 8..11. Payload 0x6B0 << 12 | 0x282F << 26 = 0xA0BC6B0000, so
    # bytes 1..4 are 00 6B BC A0; the CRC over data id 0x320 (20 03) and those four bytes.
    msg = codec.encoder("CONTROLLER_Diag").encode({"SLIP_REF": 0.1712, "MU_STAR": 1.0287})
    assert bytes(msg.data[1:]) == bytes.fromhex("006BBCA0")
    assert msg.data[0] == reference_crc8_sae_j1850(bytes.fromhex("2003006BBCA0"))
    frame = codec.decode(msg)
    assert frame.crc_ok and frame.signals == {"SLIP_REF": pytest.approx(0.1712, abs=1e-12),
                                              "MU_STAR": pytest.approx(1.0287, abs=1e-12)}


def test_known_encoding_of_the_autobrake_state_in_the_torque_reference(codec):
    # TORQUE_REF 100 N.m -> raw 200 at bits 12..27, MODE 1 at 28..30, STATUS 0 at 31..34,
    # AUTOBRAKE_STATE DISARMED (3) at 35..36, AUTOBRAKE_MODE RTO (4) at 37..39:
    # 200 << 12 | 1 << 28 | 3 << 35 | 4 << 37 = 0x98100C8000, bytes 1..4 = 80 0C 10 98.
    msg = codec.encoder("CONTROLLER_TorqueRef").encode({"TORQUE_REF": 100.0, "MODE": 1, "STATUS": 0,
                                                        "AUTOBRAKE_STATE": 3, "AUTOBRAKE_MODE": 4})
    assert bytes(msg.data[1:]) == bytes.fromhex("800C1098")
    assert msg.data[0] == reference_crc8_sae_j1850(bytes.fromhex("1001800C1098"))
    frame = codec.decode(msg)
    assert frame.crc_ok and (frame.signals["AUTOBRAKE_STATE"], frame.signals["AUTOBRAKE_MODE"]) == (3, 4)


def test_slip_resolution_over_grid(codec):
    enc = codec.encoder("PLANT_Speeds")
    radius = 0.3
    worst = 0.0
    for i in range(120):
        v = 5.0 + i * (104.8 - 5.0) / 119 + 0.0000317 * i       # off-grid values, 5..~104.8 m/s
        for j in range(41):
            w = (v / radius) * j / 40 * (1 - 1e-12)                 # 0 .. V/R (slip 1 .. 0)
            frame = codec.decode(enc.encode({"AIRCRAFT_SPEED": v, "WHEEL_SPEED": w, "AIR_GROUND": 0}))
            true = 1 - radius * w / v
            got = 1 - radius * frame.signals["WHEEL_SPEED"] / frame.signals["AIRCRAFT_SPEED"]
            worst = max(worst, abs(got - true))
    assert worst < 1e-3
    # the analytic bound: R/V*dw + R*w/V^2*dV <= 0.06*0.5e-3 + 0.2*0.5e-4 = 4e-5 at V = 5 m/s
    assert worst <= 4e-5 + 1e-12


def test_torque_resolution(codec):
    # TORQUE_REF has the DBC's 0.5 N.m step (the requirement is 1 N.m): k * 0.25 + 0.013 N.m lies
    # 0.013 above a step for even k (-> k * 0.25) and 0.237 below one for odd k (-> k * 0.25 + 0.25)
    enc = codec.encoder("CONTROLLER_TorqueRef")
    worst = 0.0
    for k in range(0, 32768 * 4, 7):
        torque = k * 0.25 + 0.013
        if torque > 32767.5:
            break
        frame = codec.decode(enc.encode({"TORQUE_REF": torque, "MODE": 1, "STATUS": 0, "AUTOBRAKE_STATE": 0,
                                         "AUTOBRAKE_MODE": 0}))
        nearest_step_nm = k * 0.25 + (0.25 if k % 2 else 0.0)
        assert frame.signals["TORQUE_REF"] == nearest_step_nm, torque
        worst = max(worst, abs(frame.signals["TORQUE_REF"] - torque))
    assert worst == pytest.approx(0.237, abs=1e-9)     # within half a step


@pytest.mark.parametrize("name, signal, value, expected", [
    ("CONTROLLER_TorqueRef", "TORQUE_REF", 40_000.0, 32767.5),
    ("CONTROLLER_TorqueRef", "TORQUE_REF", -10.0, 0.0),
    ("CONTROLLER_TorqueRef", "TORQUE_REF", math.inf, 32767.5),
    ("PLANT_Speeds", "AIRCRAFT_SPEED", 250.0, 104.8575),
    ("PLANT_Speeds", "WHEEL_SPEED", -0.001, 0.0),
    ("ACTUATOR_Feedback", "MOTOR_CURRENT", -300.0, -204.8),
    ("ACTUATOR_Feedback", "MOTOR_CURRENT", 300.0, 204.7),
    ("ACTUATOR_Feedback", "PRESSURE", 4e7, 32_767_500.0),
    ("PLANT_Diag", "SLIP", 1.2, 1.0),
    ("PLANT_Diag", "DISTANCE", 1923.9, 1923.9),      # the robustness campaign's longest landing: in range
    ("PLANT_Diag", "DISTANCE", 6000.0, 5242.86),
])
def test_values_clip_to_dbc_range(codec, name, signal, value, expected):
    signals = dict(SAMPLES[name], **{signal: value})
    frame = codec.decode(codec.encoder(name).encode(signals))
    assert frame.crc_ok
    assert frame.signals[signal] == pytest.approx(expected)
    for other, v in SAMPLES[name].items():   # neighbours untouched by the saturated field
        if other != signal:
            assert frame.signals[other] == pytest.approx(v, abs=0.5 * codec.db.get_message_by_name(
                name).get_signal_by_name(other).scale + 1e-9)


def test_status_counts_wrap_instead_of_clipping(codec):
    signals = dict(SAMPLES["PLANT_Status"], E2E_CRC_ERRORS=300, DEADLINE_MISSES=70_000,
                   FRAMES_LOST=256)
    frame = codec.decode(codec.encoder("PLANT_Status").encode(signals))
    assert frame.signals["E2E_CRC_ERRORS"] == 44        # 300 - 256
    assert frame.signals["DEADLINE_MISSES"] == 4464     # 70000 - 65536
    assert frame.signals["FRAMES_LOST"] == 0


def test_counter_runs_0_to_14_and_wraps(codec):
    enc = codec.encoder("PLANT_Speeds")
    assert enc.counter == 0
    counters = [codec.decode(enc.encode(SAMPLES["PLANT_Speeds"])).counter for _ in range(32)]
    assert counters == [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14] * 2 + [0, 1]
    assert enc.counter == 2


def test_encoder_is_one_per_message(codec):
    assert codec.encoder("PLANT_Speeds") is codec.encoder("PLANT_Speeds")
    assert codec.encoder("PLANT_Speeds") is not codec.encoder("PLANT_Diag")


def test_encode_raw_does_not_advance_and_allows_15(codec):
    enc = codec.encoder("CONTROLLER_TorqueRef")
    enc.encode(SAMPLES["CONTROLLER_TorqueRef"])
    frame = codec.decode(enc.encode_raw(SAMPLES["CONTROLLER_TorqueRef"], 9))
    assert (frame.counter, frame.crc_ok, enc.counter) == (9, True, 1)
    assert codec.decode(enc.encode_raw(SAMPLES["CONTROLLER_TorqueRef"], 15)).counter == 15
    with pytest.raises(ValueError):
        enc.encode_raw(SAMPLES["CONTROLLER_TorqueRef"], 16)


def test_recompute_crc_after_modifying_data(codec):
    enc = codec.encoder("CONTROLLER_TorqueRef")
    msg = enc.encode(SAMPLES["CONTROLLER_TorqueRef"])
    msg.data[3] ^= 0x04                     # flips a TORQUE_REF bit (bits 24..27 of byte 3)
    assert codec.decode(msg).crc_ok is False
    msg.data = enc.with_crc(msg.data)
    frame = codec.decode(msg)
    assert frame.crc_ok is True
    assert frame.signals["TORQUE_REF"] != pytest.approx(SAMPLES["CONTROLLER_TorqueRef"]["TORQUE_REF"])
    assert apply_crc(msg.arbitration_id, msg.data) == msg.data


def test_encode_refuses_nan_and_wrong_signal_sets(codec):
    enc = codec.encoder("CONTROLLER_TorqueRef")
    with pytest.raises(ValueError, match="TORQUE_REF is NaN"):
        enc.encode({"TORQUE_REF": math.nan, "MODE": 1, "STATUS": 0, "AUTOBRAKE_STATE": 0, "AUTOBRAKE_MODE": 0})
    with pytest.raises(ValueError, match="missing STATUS"):
        enc.encode({"TORQUE_REF": 1.0, "MODE": 1, "AUTOBRAKE_STATE": 0, "AUTOBRAKE_MODE": 0})
    with pytest.raises(ValueError, match="unknown TORQUE"):
        enc.encode({"TORQUE_REF": 1.0, "MODE": 1, "STATUS": 0, "AUTOBRAKE_STATE": 0, "AUTOBRAKE_MODE": 0, "TORQUE": 2})
    assert enc.counter == 0   # nothing was sent


# -- corrupt and foreign frames --------------------------------------------------------------------

@pytest.mark.parametrize("byte", range(7))
def test_any_corrupt_byte_fails_the_crc(codec, byte):
    msg = codec.encoder("PLANT_Speeds").encode(SAMPLES["PLANT_Speeds"])
    msg.data[byte] ^= 0x10
    frame = codec.decode(msg)
    assert (frame.name, frame.dlc_ok, frame.crc_ok) == ("PLANT_Speeds", True, False)


@pytest.mark.parametrize("length", [0, 1, 6, 8])
def test_wrong_dlc(codec, length):
    good = codec.encoder("PLANT_Speeds").encode(SAMPLES["PLANT_Speeds"])
    data = (bytes(good.data) + b"\x00")[:length]
    frame = codec.decode(can.Message(arbitration_id=0x100, data=data, is_extended_id=False))
    assert (frame.name, frame.dlc_ok, frame.crc_ok, frame.signals, frame.counter) == \
        ("PLANT_Speeds", False, False, {}, -1)


def test_unknown_and_foreign_ids(codec):
    assert codec.decode(can.Message(arbitration_id=0x133, data=bytes(8), is_extended_id=False)) is None
    assert codec.decode(can.Message(arbitration_id=0x100, data=bytes(7), is_extended_id=True)) is None
    assert codec.name_of(0x7FF) is None
    with pytest.raises(KeyError, match="NO_SUCH"):
        codec.frame_id("NO_SUCH")


def test_all_zero_frame_fails_the_crc(codec):
    frame = codec.decode(can.Message(arbitration_id=0x110, data=bytes(5), is_extended_id=False))
    assert frame.dlc_ok and not frame.crc_ok


# -- a damaged DBC ---------------------------------------------------------------------------------

def _without(text: str, frame_id: int, signal: str | None = None) -> str:
    out, skipping = [], False
    for line in text.splitlines():
        if signal is None:
            if line.startswith(f"BO_ {frame_id} "):
                skipping = True
                continue
            if skipping and line.startswith(" SG_"):
                continue
            skipping = False
            if re.search(rf"\b(BO_|SG_|VAL_) {frame_id}\b", line):
                continue
        elif re.match(rf"^ SG_ {signal} :", line) and skipping:
            continue
        elif line.startswith("BO_ "):
            skipping = line.startswith(f"BO_ {frame_id} ")
        elif re.search(rf"\b(SG_|VAL_) {frame_id} {signal}\b", line):
            continue
        out.append(line)
    return "\n".join(out) + "\n"


def test_dbc_missing_a_message(tmp_path):
    path = tmp_path / "abs_hil.dbc"
    path.write_text(_without(DEFAULT_DBC_PATH.read_text(), 256))
    with pytest.raises(DbcError) as err:
        Codec.load(path)
    assert str(err.value) == f"{path}: lacks message PLANT_Speeds"


def test_dbc_missing_a_signal(tmp_path):
    path = tmp_path / "abs_hil.dbc"
    path.write_text(_without(DEFAULT_DBC_PATH.read_text(), 288, "MOTOR_CURRENT"))
    with pytest.raises(DbcError) as err:
        Codec.load(path)
    assert str(err.value) == f"{path}: lacks signal MOTOR_CURRENT in ACTUATOR_Feedback"


def test_dbc_that_does_not_parse(tmp_path):
    path = tmp_path / "broken.dbc"
    path.write_text(DEFAULT_DBC_PATH.read_text().replace("BO_ 272 CONTROLLER_TorqueRef: 5",
                                                         "BO_ 272 CONTROLLER_TorqueRef 5"))
    with pytest.raises(DbcError) as err:
        Codec.load(path)
    assert str(err.value).startswith(f"{path}: cannot load: ")
    assert "\n" not in str(err.value)
    with pytest.raises(DbcError, match="cannot load"):
        Codec.load(tmp_path / "absent.dbc")


def test_dbc_with_counter_moved(tmp_path):
    path = tmp_path / "abs_hil.dbc"
    path.write_text(DEFAULT_DBC_PATH.read_text().replace(
        "BO_ 784 PLANT_SimTime: 6 PLANT\n SG_ CHECKSUM : 0|8@1+ (1,0) [0|255] \"\" Vector__XXX\n"
        " SG_ COUNTER : 8|4@1+", "BO_ 784 PLANT_SimTime: 6 PLANT\n SG_ CHECKSUM : 0|8@1+ (1,0) "
        "[0|255] \"\" Vector__XXX\n SG_ COUNTER : 46|2@1+"))
    with pytest.raises(DbcError, match="COUNTER in PLANT_SimTime must be unsigned 4 bit at start bit 8"):
        Codec.load(path)


def test_default_path_error_names_the_repo_relative_path(monkeypatch, tmp_path):
    import abs_hil.bus.codec as codec_module
    monkeypatch.setattr(codec_module, "REQUIRED", dict(REQUIRED, PLANT_Extra=("X",)))
    with pytest.raises(DbcError) as err:
        Codec.load()
    assert str(err.value) == "dbc/abs_hil.dbc: lacks message PLANT_Extra"


# -- python-can virtual bus with filters -----------------------------------------------------------

def test_virtual_bus_round_trip_with_filters(codec):
    channel = f"abs-hil-{uuid.uuid4().hex}"
    wanted = ["PLANT_Speeds", "ACTUATOR_Feedback"]
    filters = codec.can_filters(wanted)
    assert filters == [{"can_id": 0x100, "can_mask": 0x7FF, "extended": False},
                       {"can_id": 0x120, "can_mask": 0x7FF, "extended": False}]
    with can.Bus(interface="virtual", channel=channel) as tx, \
         can.Bus(interface="virtual", channel=channel, can_filters=filters) as rx:
        for name in SAMPLES:
            tx.send(codec.encoder(name).encode(SAMPLES[name]))
        tx.send(can.Message(arbitration_id=0x100, data=bytes(7), is_extended_id=True))  # 29-bit
        got = []
        while (msg := rx.recv(timeout=0.2)) is not None:
            got.append(codec.decode(msg))
    assert [f.name for f in got] == wanted            # the extended 0x100 is filtered out too
    assert all(f.crc_ok and f.dlc_ok for f in got)
    assert got[0].signals == pytest.approx(SAMPLES["PLANT_Speeds"], abs=1e-3)


def test_the_filters_keep_other_messages_out(codec):
    # Through python-can's public API: a bus opened with the codec's filters for PLANT_Speeds
    # never returns the PLANT_Diag sent before it (socketcan filters in the kernel, virtual in Python).
    channel = f"abs-hil-{uuid.uuid4().hex}"
    with can.Bus(interface="virtual", channel=channel) as tx, \
         can.Bus(interface="virtual", channel=channel,
                 can_filters=codec.can_filters(["PLANT_Speeds"])) as rx:
        tx.send(codec.encoder("PLANT_Diag").encode(SAMPLES["PLANT_Diag"]))
        tx.send(codec.encoder("PLANT_Speeds").encode(SAMPLES["PLANT_Speeds"]))
        first = rx.recv(2.0)
        assert first is not None and first.arbitration_id == 0x100
        assert rx.recv(0.1) is None


def test_empty_filter_list_is_refused(codec):
    # python-can reads can_filters=[] as "no filtering": receive everything. Refuse to build one.
    channel = f"abs-hil-{uuid.uuid4().hex}"
    with can.Bus(interface="virtual", channel=channel) as tx, \
         can.Bus(interface="virtual", channel=channel, can_filters=[]) as rx:
        tx.send(codec.encoder("PLANT_Speeds").encode(SAMPLES["PLANT_Speeds"]))
        assert rx.recv(timeout=0.2) is not None
    with pytest.raises(ValueError, match="at least one"):
        codec.can_filters([])


# -- the cantools command line ---------------------------------------------------------------------

def test_cantools_decode_reads_our_candump_log(codec, tmp_path):
    log = tmp_path / "frames.log"
    with can.CanutilsLogWriter(log, channel="vcan0") as writer:
        for t, name in enumerate(["PLANT_Speeds", "CONTROLLER_TorqueRef", "ACTUATOR_Feedback",
                                  "PLANT_Status"]):
            msg = codec.encoder(name).encode(SAMPLES[name])
            msg.timestamp = 1000.0 + t * 0.001
            writer.on_message_received(msg)
    lines = log.read_text()
    assert "vcan0 100#" in lines
    out = subprocess.run([sys.executable, "-m", "cantools", "decode", str(DEFAULT_DBC_PATH)],
                         input=lines, capture_output=True, text=True, timeout=60, check=True).stdout
    for text in ("PLANT_Speeds(", "AIRCRAFT_SPEED: 70.0 m/s", "WHEEL_SPEED: 233.3 rad/s",
                 "CONTROLLER_TorqueRef(", "TORQUE_REF: 12345.5 N.m", "MODE: ABLF",
                 "STATUS: LOCKED_WHEEL_RELEASE", "MOTOR_CURRENT: -12.3 A",
                 "PLANT_Status(", "NODE_STATE: DEGRADED", "DEADLINE_MISSES: 40000"):
        assert text in out, text
