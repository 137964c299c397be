"""The low-speed dropout (the pilot's command, ramped) and the wheel-speed transducer monitor (stuck,
noisy, implausible; latched, degraded brake), by hand and on synthetic inputs; then the landings:
the engine equal to the scalar landing, no failed sensor on any clean shipped landing, the issue's
acceptance landings and the fault matrix's sensor rows in one process."""

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from abs_hil.analysis.summary import summarize
from abs_hil.campaign.engine import land_batch
from abs_hil.config.scenario import load_scenario
from abs_hil.rig import fault_matrix
from abs_hil.rig.sim import run_landing
from controller_node.ablf import ControlOutput
from controller_node.modes import Mode, Status
from controller_node.params import ControllerParams, SensorCheckParams
from controller_node.sensors import unit_noise
from controller_node.supervisor import SensorMonitor, Supervisor, ramp_toward

ROOT = Path(__file__).resolve().parent.parent
KT = 1852.0 / 3600.0
T = 1e-3


class FixedLaw:
    def step(self, v, w):
        return ControlOutput(4000.0, Mode.ABLF, Status.OK)


def sup(**kw) -> Supervisor:
    return Supervisor(FixedLaw(), ControllerParams(**kw), Mode.ABLF)


def rolling(v):
    """The wheel speed of a wheel rolling at slip 0.1 (R_g = 0.3 m)."""
    return 0.9 * v / 0.3


# -- the dropout ------------------------------------------------------------------------------

def test_the_default_dropout_is_10_kt():
    assert ControllerParams().dropout_speed_mps == pytest.approx(5.144, abs=1e-3)
    assert load_scenario("paper").controller.dropout_speed_mps == 0.1      # the paper's own assumption


def test_ramp_toward_moves_by_at_most_the_step():
    assert ramp_toward(4000.0, 20000.0, 10.0) == 4010.0
    assert ramp_toward(4000.0, 3000.0, 10.0) == 3990.0
    assert ramp_toward(4000.0, 4004.0, 10.0) == 4004.0


def test_below_the_dropout_the_pilots_command_is_reached_by_a_ramp():
    # 10 000 N*m/s at 1 ms: 10 N*m a sample, from the law's 4000 N*m to the pedal's 4035 N*m
    s = sup(pedal_torque_nm=4035.0, pedal_ramp_nm_per_s=10000.0, period_s=T)
    assert s.step(5.2, rolling(5.2)).torque_ref_nm == 4000.0
    outs = [s.step(v, rolling(v)) for v in (5.1, 5.0, 4.9, 4.8, 4.7)]
    assert [o.torque_ref_nm for o in outs] == [4010.0, 4020.0, 4030.0, 4035.0, 4035.0]
    assert {(o.mode, o.status) for o in outs} == {(Mode.OFF, Status.LOW_SPEED_DROPOUT)}
    # and down, from a released wheel's 0 toward a light pedal
    s = sup(pedal_torque_nm=15.0, period_s=T)
    assert [s.step(1.0, rolling(1.0)).torque_ref_nm for _ in range(3)] == [10.0, 15.0, 15.0]


def test_a_dropout_at_or_above_touchdown_is_refused_in_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "abs_hil", "sim", "--set", "controller.dropout_speed_mps=72",
                           "--out", str(tmp_path / "r")], capture_output=True, text=True, cwd=ROOT, timeout=60)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and "Traceback" not in proc.stderr
    assert lines[0].startswith("abs-hil: error: controller.dropout_speed_mps: 72.0 m/s is not below the touchdown")


def test_the_old_dropout_key_is_gone():
    from abs_hil.params import ScenarioError
    with pytest.raises(ScenarioError, match=r"^controller\.failsafe\.low_speed_dropout_mps: unknown key"):
        load_scenario("paper", ["controller.failsafe.low_speed_dropout_mps=0.1"])


# -- the sensor monitor ----------------------------------------------------------------------

def monitor(**kw) -> SensorMonitor:
    return SensorMonitor(dataclasses.replace(SensorCheckParams(), **kw), T)


def test_stuck_is_the_given_number_of_repeats_above_the_check_speed():
    m = monitor(stuck_samples=200)
    assert not any(m.update(50.0, 100.0, False) for _ in range(200))     # the first has nothing to repeat
    assert m.update(50.0, 100.0, False)                                 # the 200th repeat
    m = monitor(stuck_samples=200)
    assert not any(m.update(5.0, 0.0, False) for _ in range(1000))      # below 10 kt: not checked
    m = monitor(stuck_samples=3)
    for w in (100.0, 100.0, 100.0, 99.999, 99.999, 99.999):            # one change starts the count again
        assert not m.update(50.0, w, False)


def test_noisy_is_the_mean_square_of_second_differences_against_6_sd_squared():
    # w_k = a k^2 has every second difference 2a: the running mean square tends to (2a)^2, and the
    # limit sd 0.6 rad/s means (2a)^2 = 6 * 0.36 = 2.16
    limit = math.sqrt(6.0) * 0.6
    for share, failed in ((0.99, False), (1.01, True)):
        m = monitor(noise_sd_limit_radps=0.6)
        a = share * limit / 2.0
        got = [m.update(50.0, 500.0 - a * k * k, False) for k in range(3000)]
        assert got[-1] is failed
    assert 0.6 < m.noise_sd_radps < 0.601         # frozen where it first passed the limit: latched


def test_noise_of_sd_1_is_found_and_of_sd_03_is_not():
    def first_failure(sd, n=20000):
        m = monitor()
        for k in range(n):
            if m.update(50.0, 150.0 - 0.013 * k + sd * unit_noise(0, k), False):
                return k
        return None
    assert first_failure(0.3) is None
    k = first_failure(1.0)
    assert k is not None and k < 100          # within 0.1 s of the noise's start


def test_samples_lost_for_a_while_are_no_noise_and_no_stuck_sensor():
    """A speed timeout (the speed frames lost for 1 s over the bus) breaks the run of successive samples:
    the wheel's change over the gap is not a second difference of noise. The fault matrix's "speed frames
    lost totally for 1 s" row declared the sensor failed as the frames came back, and braked the rest of
    the landing degraded (925 m against 646 m, 2026-12-18)."""
    s = sup(period_s=T)
    # braking at slip 0.25 (R 0.3 m), then 1 s of no new sample
    assert all(s.step(50.0 - 0.004 * k, 125.0 - 0.013 * k).status == Status.OK for k in range(1000))
    for _ in range(1000):
        assert s.step(46.0, 112.0, timed_out=True).status == Status.SPEED_TIMEOUT
    # back, the wheel near free rolling (the fail-safe's light torque): 40 rad/s faster than its last
    # sample, a second difference of 40 rad/s that as noise would be far over the limit
    after = [s.step(49.0 - 0.004 * k, 160.0 - 0.013 * k) for k in range(200)]
    assert not any(o.status == Status.SENSOR_FAILED for o in after)
    assert after[-1].status == Status.OK and after[-1].mode != Mode.FAILSAFE
    # a noisy sensor after such a gap is still found
    k = next(k for k in range(2000) if s.step(48.0, 150.0 + unit_noise(0, k)).status == Status.SENSOR_FAILED)
    assert k < 100


def test_implausible_for_the_given_number_of_samples_is_failed():
    # (the overspeed itself is the supervisor's check: here given; the wheel speed itself moves smoothly)
    m = monitor(implausible_samples=200)
    w = iter(200.0 - 0.01 * k for k in range(1000))
    assert not any(m.update(50.0, next(w), True) for _ in range(199))
    assert not m.update(50.0, next(w), False)                          # one plausible sample: again from 0
    assert not any(m.update(50.0, next(w), True) for _ in range(199))
    assert m.update(50.0, next(w), True)


def test_a_failed_sensor_latches_antiskid_inop_and_ramps_to_the_capped_pedal():
    s = sup(period_s=T, sensor_check=SensorCheckParams(stuck_samples=3, failed_torque_nm=4025.0))
    outs = [s.step(50.0 - 0.004 * k, 150.0) for k in range(8)]         # the wheel reads the same
    assert [o.torque_ref_nm for o in outs[:3]] == [4000.0] * 3            # the law, while not yet stuck
    assert [(o.mode, o.status) for o in outs[3:]] == [(Mode.FAILSAFE, Status.SENSOR_FAILED)] * 5
    assert [o.torque_ref_nm for o in outs[3:]] == [4010.0, 4020.0, 4025.0, 4025.0, 4025.0]
    # latched: good data, a speed timeout, the dropout change nothing
    assert s.step(40.0, rolling(40.0)).status == Status.SENSOR_FAILED
    assert s.step(40.0, rolling(40.0), timed_out=True).status == Status.SENSOR_FAILED
    assert s.step(1.0, rolling(1.0)).torque_ref_nm == 4025.0
    # the cap never exceeds the pilot's own command
    assert sup(pedal_torque_nm=3000.0).failed_nm == 3000.0


def test_sensor_failed_is_in_the_dbc_and_annunciated():
    from abs_hil.analysis.buslog import annunciations
    from abs_hil.bus.codec import Codec
    got = annunciations(Codec.load())[("CONTROLLER_TorqueRef", "STATUS")]
    assert got[Status.SENSOR_FAILED] == "controller SENSOR_FAILED"


# -- landings --------------------------------------------------------------------------------

@pytest.mark.slow
def test_the_engine_lands_the_dropout_and_a_failed_sensor_as_the_scalar_landing():
    base = ["actuator.model=ideal", "initial.aircraft_speed_mps=15", "initial.wheel_ground_speed_mps=15",
            "controller.dropout_speed_mps=5.144"]
    variants = [base, base + ["controller.type=pbm"],
                base + ["controller.sensors.wheel_speed_noise_sd_radps=1.0"],
                base + ["controller.type=pbm", "controller.sensors.wheel_speed_noise_sd_radps=1.0"],
                base + ["controller.pedal_ramp_nm_per_s=2000", "controller.pedal_torque_nm=3000"]]
    scenarios = [load_scenario(None, sets) for sets in variants]
    batch = land_batch(scenarios)
    for i, scn in enumerate(scenarios):
        landing = run_landing(scn)
        s = summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
        e = batch.summary(i)
        assert (e["stopped"], e["stop_time_s"], e["stop_distance_m"]) == \
            (s["stopped"], s["stop_time_s"], s["stop_distance_m"]), i
        assert e["peak_torque_nm"] == s["peak_torque_nm"], i
        failed = Mode.FAILSAFE in set(landing.trace["mode"].astype(int))
        assert failed == (i in (2, 3)), i           # the noisy ones, and only they, fail their sensor


SHIPPED = ["paper", "dry", "wet", "snow", "patches"]


@pytest.mark.slow
@pytest.mark.parametrize("law", ["ablf", "pbm"])
@pytest.mark.parametrize("name", SHIPPED)
def test_no_clean_shipped_landing_fails_its_sensor(name, law):
    landing = run_landing(load_scenario(name, [f"controller.type={law}"]))
    assert landing.stopped
    assert Mode.FAILSAFE not in set(landing.trace["mode"].astype(int))


def longest_below(trace, speed_mps=1.0, after_s=1.0) -> float:
    """The longest phase after `after_s` in which V stays below `speed_mps`."""
    t, v = trace["time_s"], trace["aircraft_speed_mps"]
    low = (t >= after_s) & (v < speed_mps)
    longest, start = 0.0, None
    for ti, lo in zip(t, low):
        if lo and start is None:
            start = ti
        elif not lo and start is not None:
            longest, start = max(longest, ti - start), None
    return max(longest, t[-1] - start) if start is not None else longest


@pytest.fixture(scope="module")
def acceptance():
    """Paper, sim, BLDC, the industry dropout; wheel-speed noise sd 0, 0.3 and 1.0 rad/s."""
    out = {}
    for sd in (0.0, 0.3, 1.0):
        scn = load_scenario("paper", ["controller.dropout_speed_mps=5.144",
                                      f"controller.sensors.wheel_speed_noise_sd_radps={sd}"])
        out[sd] = run_landing(scn)
    return out


@pytest.mark.slow
def test_acceptance_noise_03_within_5_percent(acceptance):
    clean, noisy = acceptance[0.0], acceptance[0.3]
    assert clean.stopped and noisy.stopped
    t0, t = clean.trace["time_s"][-1], noisy.trace["time_s"][-1]
    assert abs(t / t0 - 1.0) <= 0.05
    assert Mode.FAILSAFE not in set(noisy.trace["mode"].astype(int))       # not declared failed
    assert longest_below(noisy.trace) <= 1.0 and longest_below(clean.trace) <= 1.0


@pytest.mark.slow
def test_acceptance_noise_1_failed_and_keeps_half_the_mean_deceleration(acceptance):
    clean, noisy = acceptance[0.0], acceptance[1.0]
    assert noisy.stopped
    t0, t = clean.trace["time_s"][-1], noisy.trace["time_s"][-1]
    within_25 = abs(t / t0 - 1.0) <= 0.25
    failed = Mode.FAILSAFE in set(noisy.trace["mode"].astype(int))
    v0 = noisy.trace["aircraft_speed_mps"][0]
    assert within_25 or (failed and (v0 / t) / (v0 / t0) >= fault_matrix.SINGLE_FAILURE_DECEL_SHARE)
    assert longest_below(noisy.trace) <= 1.0


def _sensor_rows() -> list[tuple[str, list[dict], list[str]]]:
    """The fault matrix's wheel-speed sensor rows (stuck and noisy, one channel and a channel per wheel)."""
    period_s = load_scenario("paper").plant.frame_period_s
    return [(name, faults, sets) for name, _, faults, sets in fault_matrix.matrix(period_s)
            if faults[0]["kind"] in ("stuck_sensor", "noisy_sensor") and faults[0]["node"] == "plant"]


def test_the_fault_matrix_has_five_sensor_rows():
    rows = _sensor_rows()
    assert {f[0]["kind"] for _, f, _ in rows} == {"stuck_sensor", "noisy_sensor"} and len(rows) == 5


# A row each (about 5 s of CPU for one channel, 25 s for a channel per wheel): pytest-xdist spreads
# them over the workers; the fault-free landing once per worker (conftest.py's paper_summary)
@pytest.mark.slow
@pytest.mark.parametrize("row, faults, sets", [pytest.param(*r, id=r[0]) for r in _sensor_rows()])
def test_the_fault_matrix_sensor_rows_pass_in_one_process(row, faults, sets, paper_summary):
    s = fault_matrix.land_sensor_fault(fault_matrix.with_faults(load_scenario("paper"), [], sets), faults)
    share, ok = fault_matrix.keeps_single_failure_decel(s, paper_summary)
    assert s["stopped"] and ok, (row, share)


def test_the_single_failure_criterion_is_half_the_fault_free_mean_deceleration():
    scn = {"initial": {"aircraft_speed_mps": 72.0}}
    base = {"stopped": True, "stop_time_s": 18.0, "scenario": scn}         # 4 m/s^2
    assert fault_matrix.mean_deceleration_mps2(base) == 4.0
    assert fault_matrix.keeps_single_failure_decel({**base, "stop_time_s": 36.0}, base) == (0.5, True)
    assert fault_matrix.keeps_single_failure_decel({**base, "stop_time_s": 36.1}, base)[1] is False
    assert fault_matrix.keeps_single_failure_decel({**base, "stopped": False}, base) == (0.0, False)


def test_sensor_fault_in_one_process_is_what_inject_does():
    sensed = fault_matrix.sensor_fault([{"kind": "stuck_sensor", "value": 133.0, "start_s": 5.0, "end_s": 6.0}])
    assert sensed(4.999, 53.0, 140.0) == (53.0, 140.0)
    assert sensed(5.0, 53.0, 140.0) == (53.0, 133.0)
    assert sensed(6.0, 50.0, 120.0) == (50.0, 120.0)
    noisy = fault_matrix.sensor_fault([{"kind": "noisy_sensor", "value": 1.0, "start_s": 0.0}])
    w = np.array([noisy(0.0, 50.0, 100.0)[1] for _ in range(4000)])
    assert w.std() == pytest.approx(1.0, rel=0.05) and w.mean() == pytest.approx(100.0, abs=0.1)
    with pytest.raises(ValueError, match="loss: only wheel-speed sensor faults"):
        fault_matrix.sensor_fault([{"kind": "loss", "start_s": 0.0}])
