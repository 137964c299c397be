"""controller.reference_speed inertial: the inertial reference's channels (plant_node/inertial.py)
and the complementary filter (controller_node/reference_speed.py), by hand, and the landing."""

import pytest

from abs_hil.config.scenario import load_scenario
from abs_hil.params import ScenarioError
from abs_hil.rig import fault_matrix
from abs_hil.rig.sim import run_landing
from controller_node.modes import Status
from controller_node.reference_speed import InertialFusion, InertialInput, complementary_step_mps
from plant_node.inertial import InertialChannel


def test_a_channel_samples_at_its_rate_adds_its_bias_and_delivers_after_its_latency():
    ch = InertialChannel(bias=1.0, noise_sd=0.0, rate_hz=10.0, latency_s=0.05, seed=0)
    assert ch.sample(0.0, 100.0) == 101.0       # before touchdown the unit ran: the touchdown value
    assert ch.sample(0.1, 90.0) == 101.0        # the sample of t = 0 (delivered at 0.05); 0.1's is on its way
    assert ch.sample(0.12, 88.0) == 101.0
    assert ch.sample(0.15, 85.0) == 91.0        # t = 0.1's sample, 50 ms late
    noisy = InertialChannel(bias=0.0, noise_sd=0.5, rate_hz=1000.0, latency_s=0.0, seed=3)
    values = [noisy.sample(k * 1e-3, 50.0) for k in range(1, 2001)]
    mean = sum(values) / len(values)
    sd = (sum((v - mean) ** 2 for v in values) / len(values)) ** 0.5
    assert mean == pytest.approx(50.0, abs=0.05) and sd == pytest.approx(0.5, rel=0.1)


def test_the_complementary_filter_by_hand():
    # 50 + 0.001 * (-3 + 2 * (49 - 50)) = 49.995
    assert complementary_step_mps(50.0, 49.0, -3.0, 2.0, 1e-3) == pytest.approx(49.995, abs=1e-12)
    # a steady acceleration bias b at constant speed leaves the reference b / K above it: 0.1 / 2 = 0.05
    f = InertialFusion(2.0, 1e-3)
    for _ in range(20000):
        ref = f.update(40.0, 0.1)
    assert ref == pytest.approx(40.05, abs=1e-6)


@pytest.mark.slow
def test_the_inertial_reference_lands_within_2_percent_of_the_measured_speed():
    """From 40 m/s with the default sensor errors (measured on the full paper landing: 646.9 m against
    646.0 m, +0.14 %; on patches 503.1 m against 504.7 m)."""
    sets = ["initial.aircraft_speed_mps=40", "initial.wheel_ground_speed_mps=40", "actuator.model=ideal"]
    measured = run_landing(load_scenario("paper", sets))
    inertial = run_landing(load_scenario("paper", sets + ["controller.reference_speed=inertial"]))
    assert inertial.stopped
    d_m, d_i = float(measured.trace["distance_m"][-1]), float(inertial.trace["distance_m"][-1])
    assert d_i == pytest.approx(d_m, rel=0.02) and d_i != d_m
    # a biased ground speed (+1 m/s) makes the antiskid see slip that is not there: it brakes less
    biased = run_landing(load_scenario("paper", sets + ["controller.reference_speed=inertial",
                                                        "inertial.ground_speed.bias_mps=1.0"]))
    assert float(biased.trace["distance_m"][-1]) > d_i


@pytest.mark.parametrize("channels", ["single", "individual"])
def test_the_inertial_reference_over_a_bus_lands_as_sim_with_the_dbc_encoding_exactly(tmp_path, channels):
    """PLANT_Inertial carries the inertial reference's outputs when they change; the controller node
    fuses them as `sim` does: lock step equals `sim` with the DBC encoding to the last bit."""
    from lockstep_landing import lockstep_equals_sim

    from abs_hil.analysis.buslog import read_log
    scn = load_scenario("paper", ["controller.reference_speed=inertial", "actuator.model=ideal", "clock.mode=lockstep",
                                  "initial.aircraft_speed_mps=10", "initial.wheel_ground_speed_mps=10",
                                  "can.interface=virtual", f"can.channel=irs-{channels}",
                                  f"controller.channels={channels}"])
    results, landing, codec = lockstep_equals_sim(scn, tmp_path)
    measured = run_landing(load_scenario(None, ["actuator.model=ideal", "initial.aircraft_speed_mps=10",
                                                "initial.wheel_ground_speed_mps=10"]), codec=codec)
    assert measured.trace["distance_m"][-1] != landing.trace["distance_m"][-1]     # the reference mattered
    frames = read_log(tmp_path / "bus.log", codec, scn).frames
    # sent when an output changes: the speed at 20 Hz, the acceleration at 50 Hz, some instants shared
    seconds = landing.trace["time_s"][-1]
    assert 50 * seconds - 3 <= frames["PLANT_Inertial"] <= 70 * seconds + 3


# --- the inertial reference lost: declared failed, and the reversion -------------------------------------

def test_the_inertial_reference_is_declared_failed_after_its_timeout_and_stays_failed():
    # 10 ms samples, 0.1 s timeout: ten samples without a new inertial sample are waited out, the 11th fails
    watch = InertialInput(2.0, 0.01, 0.1)
    assert watch.update((50.0, -3.0), True) == 50.0                 # the first sample starts the reference
    # 50 + 0.01 * (-3 + 2 * (50 - 50)) = 49.97: the held sample, integrated on
    assert watch.update((50.0, -3.0), False) == pytest.approx(49.97, abs=1e-12)
    for _ in range(9):
        assert watch.update((50.0, -3.0), False) is not None
    assert not watch.failed and watch.missed == 10
    assert watch.update((50.0, -3.0), False) is None and watch.failed and watch.failed_sample == 11
    assert watch.update((49.0, -3.0), True) is None and watch.failed      # latched: a late frame is not taken back
    fresh = InertialInput(2.0, 0.01, 0.1)
    for k in range(30):         # a new sample every second sample keeps it alive
        assert fresh.update((50.0, 0.0), k % 2 == 0) is not None
    assert not fresh.failed
    never = InertialInput(2.0, 0.01, 0.1)
    assert [never.update(None, False) for _ in range(11)] == [None] * 11 and never.failed   # none ever came


def test_an_inertial_timeout_within_a_sample_period_is_refused_naming_the_key():
    with pytest.raises(ScenarioError, match=r"controller.inertial_timeout_s: 0.02 s is not longer than the inertial "
                                            r"reference's sample period, 1 / 50.0 Hz"):
        load_scenario("paper", ["controller.reference_speed=inertial", "controller.inertial_timeout_s=0.02"])
    load_scenario("paper", ["controller.inertial_timeout_s=0.02"])       # measured: no inertial reference to time


def _inertial_rows():
    period_s = load_scenario("paper").plant.frame_period_s
    return [(name, faults, sets) for name, _, faults, sets in fault_matrix.matrix(period_s)
            if faults[0].get("message") == "PLANT_Inertial"]


@pytest.mark.slow
@pytest.mark.parametrize("row, faults, sets", [pytest.param(*r, id=r[0]) for r in _inertial_rows()])
def test_the_fault_matrix_inertial_rows_pass_in_one_process(row, faults, sets, paper_summary):
    """The paper landing with PLANT_Inertial lost from 5 s: declared failed 0.1 s after the last frame
    (PLANT_Inertial comes every 20 ms), then the single channel's antiskid inoperative or the channels
    on the wheels' reference; either way it stops keeping 25.735(e)'s half of the fault-free mean
    deceleration (measured: one channel 29.4 s / 936.7 m, 60 %; a channel per wheel 18.5 s / 653.7 m, 96 %)."""
    assert len(_inertial_rows()) == 2
    s = fault_matrix.land_inertial_fault(fault_matrix.with_faults(load_scenario("paper"), [], sets), faults)
    onset = faults[0]["start_s"]
    assert onset + 0.1 - 0.02 < s["inertial_failed_at_s"] <= onset + 0.1 + 1e-3 + 1e-9
    share, ok = fault_matrix.keeps_single_failure_decel(s, paper_summary)
    assert s["stopped"] and ok, (row, share)
    with pytest.raises(ValueError, match="only the inertial reference lost for good"):
        fault_matrix.land_inertial_fault(load_scenario("paper"), faults + [{**faults[0], "end_s": 6.0}])


@pytest.mark.parametrize("channels", ["single", "individual"])
def test_a_lost_inertial_reference_over_a_bus_lands_as_sim_and_is_annunciated(tmp_path, channels):
    """PLANT_Inertial dropped at the controller's receive path from 1.01 s (between two frames): the
    controller node declares the reference failed as `sim` does, lock step equals `sim` with the DBC
    encoding to the last bit, and the bus shows it: with one channel every torque reference's STATUS
    REFERENCE_FAILED (MODE FAILSAFE), with a channel per wheel the controller's NODE_STATE DEGRADED."""
    from lockstep_landing import lockstep_equals_sim

    from abs_hil.analysis.buslog import read_log
    lost = {"kind": "loss", "rate": 1.0, "node": "controller", "path": "rx", "message": "PLANT_Inertial",
            "start_s": 1.01}
    base = ["controller.reference_speed=inertial", "actuator.model=ideal", "initial.aircraft_speed_mps=10",
            "initial.wheel_ground_speed_mps=10", f"controller.channels={channels}"]
    scn = fault_matrix.with_faults(load_scenario("paper", base), [lost], [
        "clock.mode=lockstep", "can.interface=virtual", f"can.channel=irs-lost-{channels}"])
    results, landing, codec = lockstep_equals_sim(scn, tmp_path, inertial_lost_s=1.01)
    intact = run_landing(load_scenario("paper", base), codec=codec)
    assert landing.inertial_failed_s == pytest.approx(1.101, abs=1e-9)    # the last frame at 1.00 s, + 0.1 s
    assert results["controller"]["inertial_failed_at_s"] == landing.inertial_failed_s
    assert intact.inertial_failed_s is None
    # the reversion mattered: against the same landing with its inertial reference intact
    assert abs(landing.trace["distance_m"][-1] / intact.trace["distance_m"][-1] - 1.0) > 1e-3
    events = {what for _, what in read_log(tmp_path / "bus.log", codec, scn).events}
    statuses = results["controller"]["samples_by_status"]
    if channels == "single":        # antiskid inoperative: MODE FAILSAFE, and the node's state with it
        assert {"controller REFERENCE_FAILED", "controller FAILSAFE"} <= events
        assert statuses[Status.REFERENCE_FAILED.name] > 0
    else:                           # the antiskid runs on, on the wheels' reference: the node degraded
        assert "controller DEGRADED" in events and "controller FAILSAFE" not in events
        assert Status.REFERENCE_FAILED.name not in statuses


def test_the_engine_refuses_the_inertial_reference_in_one_line():
    from abs_hil.campaign.engine import supported
    scn = load_scenario("paper", ["controller.reference_speed=inertial", "actuator.model=ideal"])
    with pytest.raises(ScenarioError, match="controller.reference_speed: inertial is not in the vectorised engine"):
        supported(scn)
    with pytest.raises(ScenarioError, match="controller.reference_speed: 'wheeled' is not one of measured, inertial, "
                                            "wheels"):
        load_scenario("paper", ["controller.reference_speed=wheeled"])
