"""abs_hil.bench computes what it reports correctly (not how fast anything is), and the codec's
compiled layouts and table CRC give exactly what cantools and crccheck give."""

from __future__ import annotations

import json
import math
import random

import can
import cantools
import pytest

from abs_hil.bench import run_bench
from abs_hil.bench.buslog import (
    analytic_bus_load,
    closed_loop_latencies,
    latency_figures,
    log_frames,
    measured_bus_load,
)
from abs_hil.bench.config import NODES, SCHEMA, BenchConfig
from abs_hil.bench.report import evaluate_targets, target_notes
from abs_hil.bench.stats import percentiles, spread
from abs_hil.bus.codec import E2E_SIGNALS, Codec, _Layout
from abs_hil.bus.e2e import _crc_of_crccheck, crc_of
from abs_hil.bus.load import fd_frame_bits_worst_case, fd_frame_time_s, fd_length, frame_bits_worst_case

# -- bus load ----------------------------------------------------------------------------------------

def test_worst_case_frame_lengths_by_hand():
    assert frame_bits_worst_case(8) == 47 + 64 + 97 // 4 == 135
    assert frame_bits_worst_case(0) == 47 + 33 // 4 == 55
    assert frame_bits_worst_case(7) == 47 + 56 + 89 // 4 == 125


def test_can_fd_frame_lengths_by_hand():
    # nominal: 17 bits SOF..BRS + 16 // 4 stuff + 13 (CRC delimiter, ACK, EOF, IFS) = 34
    # 8 bytes: 5 + 64 = 69 stuffable + 17 stuff + 4 stuff count + CRC-17 + 6 fixed stuff = 113
    assert fd_frame_bits_worst_case(8) == (34, 113)
    # 32 bytes: 261 + 65 + 4 + CRC-21 + 7 fixed stuff = 358
    assert fd_frame_bits_worst_case(32) == (34, 358)
    assert fd_frame_bits_worst_case(8, extended=True) == (36 + 35 // 4 + 13, 113)
    assert fd_frame_time_s(32, 1e6, 5e6) == pytest.approx(34e-6 + 358 / 5e6)
    assert [fd_length(n) for n in (0, 8, 9, 13, 17, 25, 33, 64)] == [0, 8, 12, 16, 20, 32, 48, 64]
    with pytest.raises(ValueError):
        fd_length(65)
    with pytest.raises(ValueError):
        fd_frame_bits_worst_case(10)


def test_analytic_bus_load_of_the_dbc_by_hand():
    load = analytic_bus_load(Codec.load())
    # 1 ms: Speeds DLC 7 (125 bits), TorqueRef DLC 5 (47 + 40 + 73 // 4 = 105), Feedback DLC 8 (135);
    # 10 ms: Diag DLC 8 (135), SimTime DLC 6 (47 + 48 + 81 // 4 = 115); 20 ms: CONTROLLER_Diag DLC 5
    # (105); 100 ms: three Status DLC 8; 500 ms: PLANT_BrakeHeat DLC 8.
    bits = 1000 * (125 + 105 + 135) + 100 * (135 + 115) + 50 * 105 + 10 * 3 * 135 + 2 * 135
    assert bits == 399_570
    assert load["frames_per_s"] == pytest.approx(3 * 1000 + 2 * 100 + 50 + 3 * 10 + 2)
    assert load["bits_per_s"] == pytest.approx(bits)
    assert load["share_1000000"] == pytest.approx(0.39957)
    assert load["share_500000"] == pytest.approx(0.79914)
    assert {m["name"]: m["bits_worst_case"] for m in load["messages"]}["CONTROLLER_TorqueRef"] == 105


def test_measured_bus_load_over_the_speed_frame_window():
    # start-up status frame, then 11 speed frames 1 ms apart with a DLC 8 frame after each, then one more
    frames = [(0.0, 0x520, 8)]
    for k in range(11):
        frames += [(1.0 + k * 1e-3, 0x100, 7), (1.0 + k * 1e-3 + 2e-4, 0x120, 8)]
    frames.append((2.0, 0x510, 8))
    load = measured_bus_load(frames, window_id=0x100)
    # window: first to last speed frame (10 ms); inside it 11 speed frames and 10 feedback frames
    assert load["frames"] == 21
    assert load["duration_s"] == pytest.approx(0.010)
    assert load["frames_per_s"] == pytest.approx(2100)
    assert load["bits_per_s"] == pytest.approx((11 * 125 + 10 * 135) / 0.010)
    assert load["share_1000000"] == pytest.approx((11 * 125 + 10 * 135) / 0.010 / 1e6)
    whole = measured_bus_load(frames)
    assert whole["frames"] == 24 and whole["duration_s"] == pytest.approx(2.0)


# -- statistics ----------------------------------------------------------------------------------

def test_spread_is_median_with_min_max_and_count():
    assert spread([3.0, 1.0, 2.0], "us") == {"median": 2.0, "min": 1.0, "max": 3.0, "n": 3, "unit": "us"}
    assert spread([4.0, 1.0])["median"] == 2.5
    assert spread([None, 5.0])["n"] == 1
    assert spread([]) == {"median": None, "min": None, "max": None, "n": 0}


def test_percentiles_interpolate_like_the_nodes():
    p = percentiles(range(1, 101))
    assert p == {"p50": 50.5, "p99": pytest.approx(99.01), "max": 100.0, "count": 100}
    assert percentiles([])["count"] == 0


# -- closed-loop latency on a crafted log -------------------------------------------------------------

def test_latency_matcher_on_a_crafted_candump_log(tmp_path):
    lines = [
        "(100.000000) vcan0 520#0000000000000000",   # status: ignored
        "(100.001000) vcan0 100#00000000000000",     # speeds, cycle 1
        "(100.001200) vcan0 110#0000000000",         # torque ref
        "(100.001500) vcan0 120#0000000000000000",   # feedback: 500 us
        "(100.002000) vcan0 100#00000000000000",     # speeds, cycle 2: no feedback before the next
        "(100.003000) vcan0 100#00000000000000",     # speeds, cycle 3
        "(100.003300) vcan0 120#0000000000000000",   # feedback: 300 us
        "(100.003400) vcan0 120#0000000000000000",   # a second feedback: not the first, ignored
        "(100.004000) vcan0 100#00000000000000",     # speeds, cycle 4
        "(100.004900) vcan0 120#0000000000000000",   # feedback: 900 us
        "(100.005000) vcan0 100#00000000000000",     # speeds, cycle 5: the log ends without feedback
    ]
    path = tmp_path / "bus.log"
    path.write_text("\n".join(lines) + "\n")
    frames = log_frames(path)
    assert [f[1] for f in frames][:4] == [0x520, 0x100, 0x110, 0x120]
    assert frames[1][2] == 7
    lat, unmatched = closed_loop_latencies(frames, 0x100, 0x120)
    assert lat == pytest.approx([500e-6, 300e-6, 900e-6], abs=1e-9)
    assert unmatched == 2
    fig = latency_figures(frames, 0x100, 0x120)
    assert fig["p50_s"] == pytest.approx(500e-6, abs=1e-9)
    assert fig["max_s"] == pytest.approx(900e-6, abs=1e-9)
    assert fig["matched"] == 3 and fig["unmatched"] == 2


def test_feedback_before_any_speed_frame_is_not_a_latency():
    lat, unmatched = closed_loop_latencies([(0.0, 0x120), (1.0, 0x100), (1.5, 0x120)], 0x100, 0x120)
    assert lat == [0.5] and unmatched == 0


# -- the results file ----------------------------------------------------------------------------

def _figures(node, path=""):
    """Every {median, min, max, n} figure in a results tree."""
    if isinstance(node, dict):
        if {"median", "min", "max", "n"} <= node.keys():
            yield path, node
        for k, v in node.items():
            yield from _figures(v, f"{path}.{k}")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _figures(v, f"{path}[{i}]")


def test_results_schema_of_a_quick_run(tmp_path):
    results = run_bench(BenchConfig.quick(out_dir=tmp_path, bus=False))
    on_disk = json.loads((tmp_path / "results.json").read_text())
    assert on_disk["schema"] == SCHEMA == results["schema"]
    m = on_disk["machine"]
    assert m["cpu_model"] and m["cores"] >= 1 and m["python"].count(".") == 2
    assert on_disk["repeats"] == {"micro": 2, "landing": 1, "bus": 1}
    r = on_disk["results"]
    for key in ("plant", "plant_wheels", "controller_ablf", "actuator_ideal", "actuator_bldc"):
        assert r["models"][key]["us_per_step"]["n"] == 2
        assert r["models"][key]["us_per_step"]["median"] > 0
    assert r["models"]["plant"]["period_us"] == pytest.approx(20.0)
    assert r["landing"]["x_realtime"]["median"] > 0 and r["landing"]["stopped"]
    assert r["codec"]["hot_decode_layout"]["n"] == 2
    assert set(r["codec"]["per_message"]) == {m.name for m in Codec.load().db.messages}
    assert r["lockstep"]["virtual"]["x_realtime"]["n"] == 1
    assert r["lockstep"]["virtual"]["latency_p50_s"]["median"] > 0
    assert "skipped" in r["lockstep"]["vcan"] and "skipped" in r["realtime"] and "skipped" in r["native"]
    assert r["bus_load"]["analytic"]["share_1000000"] == pytest.approx(0.39957)
    figures = list(_figures(on_disk))
    assert len(figures) > 30
    for path, fig in figures:
        if fig["n"]:
            assert fig["min"] <= fig["median"] <= fig["max"], path
        else:                                   # an empty figure says nothing, as None
            assert fig["median"] is fig["min"] is fig["max"] is None, path
    assert sum(fig["n"] > 0 for _, fig in figures) > 30     # and most of them were measured
    targets = {t["target"]: t for t in on_disk["targets"]}
    plant = targets["plant <= 2 us per 20 us step"]
    assert plant["met"] is (plant["value"] <= 2.0)            # judged from its own figure
    assert any(t["met"] is None for t in targets.values())      # the skipped bus parts
    md = (tmp_path / "results.md").read_text()
    assert m["cpu_model"] in md and f"Python {m['python']}" in md
    assert "| plant: Plant.advance, per step |" in md and "## Targets" in md
    assert "| plant: four wheels on split_mu, per step |" in md
    assert "4 wheels" in r["models"]["plant_wheels"]["what"]


def test_targets_and_notes_from_crafted_figures():
    def fig(v):
        return spread([v])
    res = {"models": {"plant": {"us_per_step": fig(2.5)}},
           "landing": {"x_realtime": fig(6.0)},
           "lockstep": {"vcan": {"x_realtime": fig(0.25), "x_realtime_braking": fig(0.3)}},
           "realtime": {"periods": [{"period_s": 1e-3, "nodes": {
               n: {"miss_rate": fig(0.0005), "lateness_p99_s": fig(150e-6 if n != "actuator" else 300e-6)}
               for n in NODES}}]},
           "bus_load": {"analytic": {"share_1000000": 0.39}, "per_wheel_fd": {"share": 0.51}}}
    met = {t["target"].split(" ")[0] + (" p99" if "p99" in t["target"] else ""): t["met"]
           for t in evaluate_targets(res)}
    assert met == {"plant": False, "in-process": True, "lock-step": False, "real": True, "real p99": False,
                   "bus": True, "per-wheel": False}
    notes = target_notes(res, evaluate_targets(res))
    assert len(notes) == 4 and notes[0].startswith("plant")


# -- the codec's compiled layouts equal cantools --------------------------------------------------------

N_RANDOM = 4000   # per message and direction: 32 000 random frames each way


@pytest.fixture(scope="module")
def codecs():
    fast, ref = Codec.load(), Codec.load()
    ref._use_layouts(False)
    return fast, ref


def test_every_dbc_message_has_a_layout(codecs):
    fast, ref = codecs
    assert all(info.layout is not None for info in fast._rx.values())
    assert all(info.layout is None for info in ref._rx.values())
    assert fast.encoder("PLANT_Speeds")._layout is not None and ref.encoder("PLANT_Speeds")._layout is None


def test_layout_decode_equals_cantools_on_random_payloads(codecs):
    fast, ref = codecs
    rng = random.Random(1)
    for m in fast.db.messages:
        layout = _Layout.build(m)
        for i in range(N_RANDOM):
            data = bytes(rng.randrange(256) for _ in range(m.length))
            if i < 2:
                data = bytes([0xFF * i] * m.length)   # all zeros, all ones
            expected = m.decode_simple(data, decode_choices=False, scaling=True, allow_truncated=False,
                                       allow_excess=False)
            counter, signals = layout.decode(data)
            assert counter == expected.pop("COUNTER") and type(counter) is int
            del expected["CHECKSUM"]
            assert list(signals) == list(expected), m.name          # same keys, same order
            for k, v in expected.items():
                assert signals[k] == v and type(signals[k]) is type(v), (m.name, k, data.hex())
            msg = can.Message(arbitration_id=m.frame_id, data=data, is_extended_id=False, timestamp=float(i))
            assert fast.decode(msg) == ref.decode(msg)


def _random_physical(sig, rng):
    """A value of every kind an encoder meets: on the grid, between grid points (exact halves too),
    at and beyond the DBC range, integers for integer signals."""
    scale, offset = sig.conversion.scale, sig.conversion.offset
    lo, hi = sig.minimum, sig.maximum
    kind = rng.randrange(6)
    if kind == 0:
        return rng.choice((lo, hi))
    if kind == 1:
        return rng.uniform(lo - (hi - lo) * 0.1, hi + (hi - lo) * 0.1)     # clipped by the encoder
    raw = rng.randrange(round((lo - offset) / scale), round((hi - offset) / scale) + 1)
    if kind == 2 and scale == 1 and offset == 0:
        return raw                                                        # an int, as enums are sent
    frac = rng.choice((0.0, 0.5, -0.5, rng.uniform(-0.5, 0.5)))
    return (raw + frac) * scale + offset


def test_encoder_bytes_equal_cantools_on_random_values(codecs):
    fast, ref = codecs
    rng = random.Random(2)
    for m in fast.db.messages:
        fe, re_ = Codec.load().encoder(m.name), Codec.load().encoder(m.name)
        re_._layout = None
        sigs = [s for s in m.signals if s.name not in E2E_SIGNALS]
        for _ in range(N_RANDOM):
            values = {s.name: _random_physical(s, rng) for s in sigs}
            a, b = fe.encode(values), re_.encode(values)
            assert bytes(a.data) == bytes(b.data), (m.name, values)
            assert (a.arbitration_id, a.dlc, a.is_extended_id) == (b.arbitration_id, b.dlc, b.is_extended_id)


def test_layout_encode_equals_cantools_over_every_raw_field(codecs):
    fast, _ = codecs
    rng = random.Random(3)
    for m in fast.db.messages:
        layout = _Layout.build(m)
        for _ in range(N_RANDOM):
            values = {}
            for s in m.signals:
                raw = rng.randrange(1 << s.length) - ((1 << (s.length - 1)) if s.is_signed else 0)
                values[s.name] = s.conversion.raw_to_scaled(raw, False)
            assert layout.encode(values) == m.encode(values, scaling=True, padding=False, strict=False), m.name


def test_layout_leaves_what_it_does_not_cover_to_cantools(codecs):
    fast, ref = codecs
    m = fast.db.get_message_by_name("CONTROLLER_TorqueRef")
    layout = _Layout.build(m)
    base = {"CHECKSUM": 0, "COUNTER": 3, "TORQUE_REF": 100.0, "MODE": 1, "STATUS": 0, "AUTOBRAKE_STATE": 0,
            "AUTOBRAKE_MODE": 0}
    assert layout.encode({**base, "STATUS": 16}) is None          # raw beyond its 4-bit field
    assert layout.encode({**base, "TORQUE_REF": -1.0}) is None     # raw below 0
    assert layout.encode({**base, "MODE": "ABLF"}) is None         # not a number
    # Through the encoders (past their clipping), such a value takes cantools' path, with cantools'
    # outcome: the same in both codecs, and the one this value gives, found by hand, not whatever
    # a wrong name would raise alike in both. Counter 3, TORQUE_REF 100 N.m -> raw 200 at bits
    # 12..27, MODE "PBM" -> 2 at bits 28..30 (base has 1), STATUS 0: payload 0x200C8300, bytes
    # 1..4 = 83 0C 20 00.
    payload = bytes.fromhex("830C2000")
    crc = _bitwise_crc8_sae_j1850(bytes((0x10, 0x01)) + payload)     # data id 0x110, low byte first
    expected = [({**base, "STATUS": 16}, (OverflowError, "16 out of range")),   # 4-bit field: 0..15
                ({**base, "MODE": "PBM"}, bytes((crc,)) + payload),
                ({**base, "TORQUE_REF": math.inf}, (OverflowError, "infinity"))]
    for values, outcome in expected:
        vals = {k: v for k, v in values.items() if k not in E2E_SIGNALS}
        for codec in (fast, ref):
            if isinstance(outcome, bytes):
                assert bytes(codec.encoder(m.name)._message(dict(vals), 3).data) == outcome, values
            else:
                kind, words = outcome
                with pytest.raises(kind, match=words):
                    codec.encoder(m.name)._message(dict(vals), 3)


DBC_UNCOVERED = """VERSION ""
BS_:
BU_: A
BO_ 1 BigEndian: 3 A
 SG_ CHECKSUM : 0|8@1+ (1,0) [0|255] "" A
 SG_ COUNTER : 8|4@1+ (1,0) [0|14] "" A
 SG_ X : 23|4@0+ (1,0) [0|15] "" A
BO_ 2 Muxed: 3 A
 SG_ CHECKSUM : 0|8@1+ (1,0) [0|255] "" A
 SG_ COUNTER : 8|4@1+ (1,0) [0|14] "" A
 SG_ M M : 12|4@1+ (1,0) [0|15] "" A
 SG_ Y m0 : 16|8@1+ (1,0) [0|255] "" A
BO_ 3 NoE2E: 1 A
 SG_ Z : 0|8@1+ (1,0) [0|255] "" A
"""


def test_no_layout_for_big_endian_multiplexed_or_unprotected_messages():
    db = cantools.database.load_string(DBC_UNCOVERED, database_format="dbc")
    for name in ("BigEndian", "Muxed", "NoE2E"):
        assert _Layout.build(db.get_message_by_name(name)) is None, name


# -- the table CRC equals crccheck --------------------------------------------------------------------

from reference_crc import reference_crc8_sae_j1850 as _bitwise_crc8_sae_j1850  # noqa: E402  (the one reference)


def test_table_crc_equals_crccheck_for_every_id_and_random_payloads():
    rng = random.Random(4)
    for frame_id in range(0x800):
        for length in range(8):
            payload = bytes(rng.randrange(256) for _ in range(length))
            assert crc_of(frame_id, payload) == _crc_of_crccheck(frame_id, payload), (frame_id, payload)
    for b in range(256):
        assert crc_of(0x120, bytes([b])) == _crc_of_crccheck(0x120, bytes([b]))
    for _ in range(2000):
        frame_id = rng.randrange(0x10000)
        payload = bytearray(rng.randrange(256) for _ in range(rng.randrange(64)))
        expected = _bitwise_crc8_sae_j1850(bytes([frame_id & 0xFF, frame_id >> 8]) + payload)
        assert crc_of(frame_id, payload) == _crc_of_crccheck(frame_id, payload) == expected


def test_the_engine_benchs_variants_are_the_loaders():
    """The bench builds its N variants without the loader (7 ms each); they must be what
    `--set aircraft.mass_kg=...` gives, the controller's model copy included."""
    from abs_hil.bench.engine import bench_variant
    from abs_hil.config.scenario import load_scenario
    sets = ["actuator.model=ideal", "initial.aircraft_speed_mps=30", "initial.wheel_ground_speed_mps=30"]
    base = load_scenario(None, sets)
    assert bench_variant(base, 13500.0) == load_scenario(None, sets + ["aircraft.mass_kg=13500.0"])
    assert bench_variant(base, 13500.0, 0.01) == load_scenario(None, sets + ["aircraft.mass_kg=13500.0",
                                                                              "plant.max_time_s=0.01"])


def test_a_profiles_functions_fall_in_their_layers(tmp_path):
    """abs-hil bench's native profile: each function by its file, built-ins by name; times per cycle."""
    import cProfile

    from abs_hil.bench.native import layer_of, summarize_profile
    assert layer_of(("/x/site-packages/can/interfaces/udp_multicast/bus.py", 1, "recv")) == "python-can"
    assert layer_of(("~", 0, "<built-in method select.select>")) == "waiting (select, sleep)"
    assert layer_of(("~", 0, "<method 'recvmsg' of '_socket.socket' objects>")) == "socket calls"
    assert layer_of(("/w/abs_hil/bus/codec.py", 1, "decode")) == "codec and E2E"
    assert layer_of(("<abs_hil.codec layout PLANT_Speeds>", 5, "encode")) == "codec and E2E"
    assert layer_of(("/w/abs_hil/node/link.py", 1, "pump")) == "node link and clock"
    assert layer_of(("/w/plant_node/__main__.py", 1, "run")) == "node glue (__main__)"
    assert layer_of(("/w/plant_node/plant.py", 1, "advance")) == "models"
    prof = cProfile.Profile()
    prof.enable()
    sum(abs(i) for i in range(20000))
    prof.disable()
    prof.dump_stats(tmp_path / "p.pstats")
    got = summarize_profile(tmp_path / "p.pstats", cycles=10)
    assert got["cycles"] == 10 and got["work_us_per_cycle"] > 0
    assert got["calls_per_cycle"]["<built-in method builtins.abs>"] == 2000.0     # 20000 calls / 10 cycles


def test_the_encoder_sends_plain_numbers_through_its_compiled_frame_and_the_rest_the_long_way(monkeypatch):
    """`Encoder.encode`: plain finite numbers (ints, floats, IntEnums) go through the
    layout's compiled `encode_frame` (no dict of values, no cantools); a NaN, a missing or unknown
    signal take the long way, which raises as it always did."""
    from abs_hil.bus.codec import Encoder
    from controller_node.modes import Mode
    codec = Codec.load()
    enc = codec.encoder("CONTROLLER_TorqueRef")
    long_way = []
    message = Encoder._message

    def counted(self, values, counter):
        long_way.append(self.name)
        return message(self, values, counter)
    monkeypatch.setattr(Encoder, "_message", counted)
    ab = {"AUTOBRAKE_STATE": 0, "AUTOBRAKE_MODE": 0}
    a = enc.encode({"TORQUE_REF": 1234.5, "MODE": Mode.ABLF, "STATUS": 0, **ab})
    b = enc.encode({"TORQUE_REF": 99999.0, "MODE": 1, "STATUS": 0, **ab})     # clipped to the DBC range
    assert long_way == [] and a.dlc == b.dlc == 5
    assert codec.decode(b).signals["TORQUE_REF"] == codec._by_name["CONTROLLER_TorqueRef"].get_signal_by_name(
        "TORQUE_REF").maximum
    with pytest.raises(ValueError, match="NaN"):
        enc.encode({"TORQUE_REF": float("nan"), "MODE": 1, "STATUS": 0, **ab})
    with pytest.raises(ValueError, match="missing STATUS"):
        enc.encode({"TORQUE_REF": 1.0, "MODE": 1, **ab})
    with pytest.raises(ValueError, match="unknown SPEED"):
        enc.encode({"TORQUE_REF": 1.0, "MODE": 1, "SPEED": 2.0, **ab})
    assert long_way == []                                  # each was refused before it was packed
    assert [codec.decode(m).counter for m in (a, b)] == [0, 1]     # the refused frames took no count
    wide = Codec.load().encoder("CONTROLLER_TorqueRef")
    wide._layout = None                 # no layout (cantools alone): the long way, the same bytes
    assert bytes(wide.encode({"TORQUE_REF": 1234.5, "MODE": 1, "STATUS": 0, **ab}).data) == bytes(a.data)
    assert long_way == ["CONTROLLER_TorqueRef"]


def test_the_four_wheel_campaign_has_a_target_of_its_own():
    res = {"engine": {"one_process": [{"n": 10, "batch_peak_bytes": 1e6}], "scenario_bytes": 1e3,
                      "campaign": {"x_scalar": 25.0}, "wheels_campaign": {"x_scalar": 12.5}}}
    targets = {t["target"].split(" (")[0]: t for t in evaluate_targets(res)}
    assert targets["engine campaign >= 20x the scalar landing"]["met"] is True
    wheels = targets["engine four-wheel campaign"]
    assert wheels["value"] == 12.5 and wheels["met"] is False
    notes = target_notes(res, evaluate_targets(res))
    assert len(notes) == 1 and notes[0].startswith("engine four-wheel campaign") and "12.5" in notes[0]
