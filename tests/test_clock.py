"""The run clock and the overrun policy, on a fake monotonic clock (no test here depends on the host)."""

import pytest

import abs_hil.node.clock as clock_mod
from abs_hil.config.scenario import load_scenario
from abs_hil.node.clock import DeadlineClock, LatenessStats, Overrun, OverrunLimits, RunClock
from abs_hil.params import ScenarioError
from abs_hil.rig.calibration import pick_scale, realtime_verdict


class FakeTime:
    """time.monotonic/sleep/time for abs_hil.node.clock: time moves only when told to."""

    def __init__(self, t=100.0):
        self.t = t
        self.work_s = 0.0         # added by every sleep's wake-up: the cost of waking

    def monotonic(self):
        return self.t

    def time(self):
        return self.t + 1_000_000.0

    def sleep(self, s):
        self.t += s + self.work_s


@pytest.fixture
def fake(monkeypatch):
    ft = FakeTime()
    monkeypatch.setattr(clock_mod.time, "monotonic", ft.monotonic)
    monkeypatch.setattr(clock_mod.time, "sleep", ft.sleep)
    monkeypatch.setattr(clock_mod.time, "time", ft.time)
    return ft


def test_run_clock_scales_simulated_time_and_converts_kernel_timestamps(fake):
    run = RunClock.start(epoch_s=90.0, time_scale=0.1)
    assert run.now_sim_s() == pytest.approx(1.0)            # 10 s of wall time at 0.1
    assert run.wall_of_sim_s(2.5) == pytest.approx(115.0)
    # a frame stamped by the kernel (CLOCK_REALTIME) 4 s of wall time after the epoch
    assert run.frame_time_s(90.0 + 4.0 + 1_000_000.0) == pytest.approx(0.4)


def test_deadline_clock_paces_at_period_over_scale(fake):
    stats = LatenessStats()
    run = RunClock.start(epoch_s=fake.t, time_scale=0.25)
    clock = DeadlineClock(0.001, stats, run)
    assert clock.wall_period_s == pytest.approx(0.004)
    for _ in range(5):
        clock.wait()
        clock.end_cycle()
    assert fake.t == pytest.approx(100.0 + 4 * 0.004)      # the fifth release, 4 wall periods in
    assert clock.sim_time_s() == pytest.approx(0.005)
    s = stats.summary()
    assert s["deadline_misses"] == 0 and s["time_scale"] == 0.25 and s["realtime_breach"] is None


def test_lateness_beyond_the_limit_stops_the_run_and_says_who_when_and_how_much(fake):
    stats = LatenessStats()
    run = RunClock.start(epoch_s=fake.t, time_scale=0.5)
    clock = DeadlineClock(0.001, stats, run, limits=OverrunLimits("stop", 10, 5.0), node="plant",
                          landing_time=lambda: 3.25)
    clock.wait()
    clock.end_cycle()
    fake.t += 0.013          # a stall: the next release is 0.011 s (5.5 wall periods of 2 ms) ago
    with pytest.raises(Overrun) as e:
        clock.wait()
    msg = str(e.value)
    assert "plant node" in msg and "t_sim 3.250 s" in msg and "5.5 periods" in msg and "clock.time_scale" in msg
    assert stats.breach["node"] == "plant" and stats.breach["lateness_periods"] == pytest.approx(5.5)


def test_continue_policy_records_the_breach_and_goes_on(fake):
    stats = LatenessStats()
    run = RunClock.start(epoch_s=fake.t, time_scale=1.0)
    clock = DeadlineClock(0.001, stats, run, limits=OverrunLimits("continue", 3, 5.0), node="actuator")
    fake.work_s = 0.0015          # every cycle's work overruns its period by half
    for _ in range(6):
        clock.wait()
        fake.t += 0.0015
        clock.end_cycle()
    assert stats.breach is not None and "3 deadlines in a row" in stats.breach["what"]
    assert stats.misses == 6 and stats.max_consecutive == 6


def test_consecutive_misses_stop_the_run_under_stop(fake):
    stats = LatenessStats()
    run = RunClock.start(epoch_s=fake.t, time_scale=1.0)
    clock = DeadlineClock(0.001, stats, run, limits=OverrunLimits("stop", 3, 100.0), node="controller")
    with pytest.raises(Overrun, match="controller node missed 3 deadlines in a row"):
        for _ in range(10):
            clock.wait()
            fake.t += 0.0011
            clock.end_cycle()
    assert stats.misses == 3


def test_isolated_misses_are_counted_not_fatal(fake):
    stats = LatenessStats()
    run = RunClock.start(epoch_s=fake.t, time_scale=1.0)
    clock = DeadlineClock(0.001, stats, run, limits=OverrunLimits("stop", 2, 5.0))
    for k in range(10):
        clock.wait()
        fake.t += 0.0012 if k % 3 == 0 else 0.0001
        clock.end_cycle()
    assert stats.misses >= 3 and stats.max_consecutive == 1 and stats.breach is None


def test_skip_missed_joins_the_current_cycle_and_counts_each_skip(fake):
    for skip, expect_k in ((False, 0), (True, 5)):
        stats = LatenessStats()
        run = RunClock.start(epoch_s=fake.t, time_scale=1.0)
        clock = DeadlineClock(0.01, stats, run, skip_missed=skip, limits=OverrunLimits("continue", 10, 100.0))
        fake.t += 0.055                   # started on time, then stalled 55 ms
        clock.wait()
        assert clock.k == expect_k
        assert stats.misses == (5 if skip else 0)
        assert stats.summary()["miss_rate"] == (5 / 6 if skip else 0.0)   # 5 skipped + 1 run, 5 missed


def test_pick_scale_keeps_the_cycle_under_the_utilisation_and_never_above_one():
    slow = pick_scale(cycle_wall_s=7.1e-3, period_s=1e-3, utilisation=0.5, cycles=300)
    assert slow.value == pytest.approx(0.07)           # 0.5 / 7.1 = 0.0704 -> two digits, rounded down
    assert 7.1e-3 * slow.value / 1e-3 <= 0.5
    assert "0.07 (auto)" in slow.line and "7.10 ms" in slow.line
    fast = pick_scale(cycle_wall_s=0.2e-3, period_s=1e-3, utilisation=0.5, cycles=300)
    assert fast.value == 1.0


def test_time_scale_key_takes_a_number_or_auto_only():
    from abs_hil.params import ScenarioError
    assert load_scenario(None).clock.time_scale == "auto"
    assert load_scenario(None, ["clock.time_scale=0.2"]).clock.time_scale == 0.2
    for bad in ("fast", "0", "-1", "11"):
        with pytest.raises(ScenarioError, match="clock.time_scale"):
            load_scenario(None, [f"clock.time_scale={bad}"])
    with pytest.raises(ScenarioError, match="clock.overrun_policy"):
        load_scenario(None, ["clock.overrun_policy=ignore"])


def test_verdict_says_real_time_was_not_held_when_a_node_breached():
    scn = load_scenario(None)
    ok = {"cycles": 100, "deadline_misses": 0, "realtime_breach": None}
    bad = {"cycles": 100, "deadline_misses": 12,
           "realtime_breach": {"node": "plant", "what": "late", "wall_time_s": 3.0}}
    held = realtime_verdict(scn, {"plant": ok, "controller": ok}, None)
    assert held["realtime_held"] is True and held["overruns"]["plant"]["deadline_misses"] == 0
    lost = realtime_verdict(scn, {"plant": bad, "controller": ok}, None)
    assert lost["realtime_held"] is False and lost["realtime_breach"]["node"] == "plant"
    lock = realtime_verdict(load_scenario(None, ["clock.mode=lockstep"]), {"plant": bad}, None)
    assert lock["realtime_held"] is None


def test_verdict_names_the_first_breach_in_wall_time_not_in_file_order():
    scn = load_scenario(None)
    late = {"realtime_breach": {"node": "actuator", "what": "late after the plant stopped", "wall_time_s": 12.5}}
    first = {"realtime_breach": {"node": "plant", "what": "stalled", "wall_time_s": 12.4}}
    v = realtime_verdict(scn, {"actuator": late, "plant": first}, None)
    assert v["realtime_breach"]["node"] == "plant"


def test_a_stall_during_the_sleep_counts_as_lateness_and_marks_the_resume(fake):
    stats = LatenessStats()
    run = RunClock.start(epoch_s=fake.t, time_scale=0.1)
    clock = DeadlineClock(0.001, stats, run, skip_missed=True, limits=OverrunLimits("continue", 10, 10.0))
    clock.wait()
    clock.end_cycle()
    assert clock.resumed_s == -float("inf")
    fake.work_s = 0.035               # the next sleep wakes 35 ms (3.5 wall periods) late
    late = clock.wait()
    assert late == pytest.approx(0.035)
    assert clock.k == 4 and stats.skipped == 3      # joined the current cycle
    assert clock.resumed_s == pytest.approx(0.004)  # peers are judged from here, not across the stall
    fake.work_s = 0.2                 # 20 periods late: beyond the limit
    clock.end_cycle()
    clock.wait()
    assert stats.breach is not None and "periods, limit 10" in stats.breach["what"]


def test_fault_reactions_without_a_fault_mean_real_time_was_not_held():
    """A node stalled alone (under the lateness limit) that made its peers fail safe: not held."""
    scn = load_scenario(None)
    quiet = {"realtime_breach": None, "lateness_max_s": 0.005, "time_scale": 0.1}
    stalled = {"realtime_breach": None, "lateness_max_s": 0.097, "time_scale": 0.1}
    failsafe = {"realtime_breach": None, "lateness_max_s": 0.004, "time_scale": 0.1,
                "samples_by_mode": {"ABLF": 100, "FAILSAFE": 73}}
    v = realtime_verdict(scn, {"plant": stalled, "controller": failsafe, "actuator": quiet}, None)
    assert v["realtime_held"] is False and v["realtime_breach"]["node"] == "plant"
    assert "controller FAILSAFE 73 samples" in v["realtime_breach"]["what"]
    assert v["realtime_breach"]["lateness_periods"] == pytest.approx(9.7)
    # with a fault injected, fail-safe is the expected answer, not a rig failure
    faulty = load_scenario(None, ["faults=[{kind: loss, node: controller, path: rx, message: PLANT_Speeds, "
                                  "rate: 1.0, start_s: 1.0, end_s: 1.5}]"])
    assert realtime_verdict(faulty, {"plant": stalled, "controller": failsafe}, None)["realtime_held"] is True


def test_a_safe_ramp_of_a_few_cycles_is_jitter_a_longer_one_is_not():
    scn = load_scenario(None)        # e2e.timeout_cycles = 3
    plant = {"realtime_breach": None, "lateness_max_s": 0.017, "time_scale": 0.13}
    short = {"realtime_breach": None, "lateness_max_s": 0.015, "time_scale": 0.13, "safe_ramp_cycles": 1}
    long = dict(short, safe_ramp_cycles=4)
    assert realtime_verdict(scn, {"plant": plant, "actuator": short}, None)["realtime_held"] is True
    assert realtime_verdict(scn, {"plant": plant, "actuator": long}, None)["realtime_held"] is False


def test_waiting_on_the_socket_takes_frames_before_the_release(monkeypatch):
    """With `idle` (NodeLink.pump), a node waits for its release by receiving: each frame is
    taken as it comes, before the release, and the wait still ends at the release."""
    import types

    from abs_hil.node import clock as clock_mod
    now = [100.0]
    fake = types.SimpleNamespace(monotonic=lambda: now[0], sleep=lambda s: None, time=lambda: now[0])
    monkeypatch.setattr(clock_mod, "time", fake)
    timeouts = []

    def idle(timeout_s):               # a frame every 0.4 ms while waiting, else the full timeout
        timeouts.append(timeout_s)
        now[0] += min(timeout_s, 0.0004)
    run = clock_mod.RunClock(100.0, 1.0, 0.0)
    c = clock_mod.DeadlineClock(1e-3, clock_mod.LatenessStats(), run)
    c.k = 1                            # release at 100.001
    late = c.wait(idle=idle)
    assert late == pytest.approx(0.0, abs=1e-12) and len(timeouts) == 3      # 0.4 + 0.4 + 0.2 ms
    assert timeouts[0] == pytest.approx(1e-3) and timeouts[-1] == pytest.approx(0.2e-3)
    now[0] = 100.0025                  # the next release (100.002) has passed: one drain, no wait
    timeouts.clear()
    c.k = 2
    c.wait(idle=idle)
    assert timeouts == [0.0]


def test_a_clean_start_waits_out_the_warm_up_and_counts_from_a_release_ahead(fake):
    """The plant joins its grid 0.25 periods after a release; with a lead of 20 periods and 10 warm-up
    cycles its first counted cycle is release 21 (20.25 periods ahead, rounded up to the grid), the
    warm-up waits out releases 11..20, and none of it is in the statistics."""
    stats = LatenessStats()
    run = RunClock.start(epoch_s=fake.t, time_scale=0.5)          # wall period 2 ms
    fake.t += 0.0005                                              # ready a quarter period after release 0
    clock = DeadlineClock(0.001, stats, run, node="plant")
    clock.start(warmup_cycles=10, lead_periods=20.0)
    assert clock.k == 21
    assert fake.t == pytest.approx(100.0 + 20 * 0.002)            # woke for the last warm-up release
    assert stats.summary()["cycles"] == 0 and stats.misses == 0
    late = clock.wait()
    assert late == pytest.approx(0.0) and fake.t == pytest.approx(100.0 + 21 * 0.002)


def test_the_lead_is_at_least_the_warm_up_and_one_period(fake):
    run = RunClock.start(epoch_s=fake.t, time_scale=1.0)
    clock = DeadlineClock(0.001, LatenessStats(), run)
    clock.start(warmup_cycles=5, lead_periods=0.5)               # a lead shorter than the warm-up
    assert clock.k == 6 and fake.t == pytest.approx(100.005)     # releases 1..5 waited out, 6 counted


def test_a_node_still_busy_when_its_first_cycle_is_due_is_a_late_start_not_an_overrun(fake):
    from abs_hil.node.clock import LateStart
    run = RunClock.start(epoch_s=fake.t, time_scale=1.0)
    clock = DeadlineClock(0.001, LatenessStats(), run, node="plant")

    def slow_idle(timeout_s):     # each warm-up wait costs 3 ms: the 4 warm-up cycles end 12 ms on
        fake.t += max(timeout_s, 0.0) + 0.003
    with pytest.raises(LateStart, match=r"plant node late for its first cycle: the warm-up ended .* ms after"):
        clock.start(warmup_cycles=4, lead_periods=5.0, idle=slow_idle)
    assert clock.stats.breach is None and clock.stats.misses == 0


def test_a_burst_at_one_holds_within_both_bounds_and_says_the_worst_node_when_not():
    from abs_hil.rig.calibration import realtime_burst_verdict
    ok = {"plant": {"miss_rate": 0.0005, "lateness_p99_s": 150e-6},
          "controller": {"miss_rate": 0.0, "lateness_p99_s": 60e-6}}
    held, what = realtime_burst_verdict(ok, 1e-3, 0.001, 0.2)
    assert held and what == "misses at most 0.05 % per node, p99 lateness at most 150 us"
    late = dict(ok, actuator={"miss_rate": 0.0, "lateness_p99_s": 201e-6})        # 201 us > 0.2 ms
    held, what = realtime_burst_verdict(late, 1e-3, 0.001, 0.2)
    assert not held and what == "the actuator node woke 201 us late at p99 (limit 200 us)"
    missing = dict(ok, plant={"miss_rate": 0.0085, "lateness_p99_s": 479e-6})      # the plant at 1.0
    held, what = realtime_burst_verdict(missing, 1e-3, 0.001, 0.2)
    assert not held and what == "the plant node missed 0.85 % of its deadlines (limit 0.1 %) (and 1 more over a limit)"
    missing["plant"]["miss_rate"] = 0.0011                                        # 1.1x its limit, p99 2.4x
    held, what = realtime_burst_verdict(missing, 1e-3, 0.001, 0.2)
    assert not held and what == "the plant node woke 479 us late at p99 (limit 200 us) (and 1 more over a limit)"
    # releases whose feedback had not come (clock.plant_feedback latest) count against the misses' share
    stale = dict(ok, plant={"miss_rate": 0.0, "lateness_p99_s": 80e-6, "cycles": 2000, "late_feedback_cycles": 3})
    held, what = realtime_burst_verdict(stale, 1e-3, 0.001, 0.2)
    assert not held and what == "the plant node's feedback came after its release at 0.15 % of its cycles (limit 0.1 %)"
    stale["plant"]["late_feedback_cycles"] = 1
    held, what = realtime_burst_verdict(stale, 1e-3, 0.001, 0.2)
    assert held and what == ("misses at most 0 % per node, p99 lateness at most 80 us, late feedback at 0.05 % of "
                             "the plant's cycles")


def test_auto_keeps_one_where_the_burst_at_one_held_and_says_why_not_where_it_did_not(monkeypatch, tmp_path):
    """calibrate() on canned bursts: 1.0 where the real-time burst held; else the first of
    clock.calibration_scales (0.5, 0.25) whose burst held; else the lock-step scale, with the reason
    each was not kept or not tried."""
    from abs_hil.rig import calibration as cal
    lock = {"plant": {"loop_cycles": 300, "loop_wall_per_cycle_s": 2e-3, "cpu_per_cycle_s": 0.5e-3},
            "controller": {"cpu_per_cycle_s": 0.3e-3}, "actuator": {"cpu_per_cycle_s": 0.3e-3}}
    real = {v: {"plant": {"miss_rate": 0.0, "lateness_p99_s": 80e-6}, "controller": {"miss_rate": 0.0},
                "actuator": {"miss_rate": 0.0}} for v in (1.0, 0.5, 0.25)}
    summary = {"recorder_lost_frames": 0, "reason": "cycle limit"}
    bursts = []

    def burst(scn, work_dir, sets, cycles, time_scale, accept=(0, 1)):
        bursts.append((work_dir.name, cycles, time_scale.value))
        # a burst whose recorder lost frames (exit 6) still measured the nodes' cycle
        assert 6 in accept
        return ({}, lock) if work_dir.name == "lockstep" else (summary, real[time_scale.value])
    monkeypatch.setattr(cal, "_burst", burst)
    monkeypatch.setattr(cal.os, "sched_getaffinity", lambda pid: {0, 1})
    scn = load_scenario(None)
    ts = cal.calibrate(scn, tmp_path)
    assert ts.value == 1.0 and ts.source == "auto" and bursts == [("lockstep", 300, 1.0), ("realtime", 2000, 1.0)]
    assert ts.line.startswith("time scale 1.0 (auto): real time, held in a 2000-cycle burst at 1.0")
    real[1.0]["plant"]["miss_rate"] = 0.02
    bursts.clear()
    ts = cal.calibrate(scn, tmp_path)
    assert ts.value == 0.5 and bursts[1:] == [("realtime", 2000, 1.0), ("realtime-0.5", 2000, 0.5)]
    assert ts.line == ("time scale 0.5 (auto): held in a 2000-cycle burst at 0.5 (misses at most 0 % per node, p99 "
                       "lateness at most 80 us); 1.0 not kept: the plant node missed 2 % of its deadlines (limit "
                       "0.1 %) in a 2000-cycle burst at 1.0")
    # at 0.5 the wall period is 2 ms: 300 us late at p99 is within 0.2 periods there, not at 1.0
    real[0.5]["controller"]["lateness_p99_s"] = 300e-6
    assert cal.calibrate(scn, tmp_path).value == 0.5
    real[0.5]["controller"]["lateness_p99_s"] = 500e-6
    real[0.25]["actuator"]["miss_rate"] = 0.01
    ts = cal.calibrate(scn, tmp_path)
    assert ts.value == pytest.approx(0.1)              # 0.2 of 1 ms / 2 ms per lock-step cycle
    assert ts.line.endswith("; 1.0 not kept: the plant node missed 2 % of its deadlines (limit 0.1 %) "
                            "in a 2000-cycle burst at 1.0; nor 0.5: the controller node woke 500 us late at p99 "
                            "(limit 400 us); nor 0.25: the actuator node missed 1 % of its deadlines (limit 0.1 %)")
    real[1.0]["plant"]["miss_rate"], summary["recorder_lost_frames"] = 0.0, 12
    ts = cal.calibrate(scn, tmp_path)
    assert ts.value == pytest.approx(0.1) and "; 1.0 not kept: the recorder lost 12 frames in a 2000-cycle burst " \
                                              "at 1.0; nor 0.5: the recorder lost 12 frames; " in ts.line
    summary.update(recorder_lost_frames=0, reason="start-up failure: plant node late for its first cycle")
    ts = cal.calibrate(scn, tmp_path)
    assert ts.value == pytest.approx(0.1) and ts.line.endswith("; 1.0 not kept: start-up failure: plant node late for "
                                                               "its first cycle; nor 0.5: start-up failure: plant "
                                                               "node late for its first cycle; nor 0.25: start-up "
                                                               "failure: plant node late for its first cycle")
    summary["reason"] = "cycle limit"
    real[0.5]["controller"]["lateness_p99_s"] = 80e-6
    real[0.25]["actuator"]["miss_rate"] = 0.0
    monkeypatch.setattr(cal.os, "sched_getaffinity", lambda pid: {0})      # 1.1 ms of CPU on one CPU
    bursts.clear()
    # 1.0 does not fit one CPU; 0.5 would, but not twice the CPU (2.2 ms in a 2 ms period); 0.25 does, and holds
    ts = cal.calibrate(scn, tmp_path)
    assert ts.value == 0.25 and bursts == [("lockstep", 300, 1.0), ("realtime-0.25", 2000, 0.25)]
    assert ts.line.endswith("; 1.0 not tried: the rig's CPU per lock-step cycle, 1.10 ms, exceeds 1 CPU x the 1 ms "
                            "period")
    bursts.clear()
    ts = cal.calibrate(load_scenario(None, ["clock.calibration_scales=[]"]), tmp_path)
    assert ts.value == pytest.approx(0.1) and bursts == [("lockstep", 300, 1.0)]


def test_calibration_scales_must_fall_between_zero_and_one():
    for bad in ("[0.25, 0.5]", "[1.0]", "[0.5, 0.5]", "[0]"):
        with pytest.raises(ScenarioError, match="clock.calibration_scales"):
            load_scenario(None, [f"clock.calibration_scales={bad}"])


def test_the_feedback_pause_ends_when_its_frame_has_come_or_at_its_fraction():
    """pause_until(fraction, idle, done): the plant's wait for its feedback ends as soon as done()
    holds (the answer came), else at the fraction of the period; either way it is not work time."""
    import time
    period = 0.4          # long, so that a busy host cannot end the wait at the fraction first
    for answer_after in (2, None):
        clock = DeadlineClock(period, LatenessStats(), RunClock.start(None, 1.0))
        clock.wait()
        calls = []

        def idle(timeout_s):
            calls.append(timeout_s)
            time.sleep(min(timeout_s, 0.002))

        clock.pause_until(0.85, idle=idle, done=lambda: answer_after is not None and len(calls) >= answer_after)
        if answer_after is None:      # waited out the fraction of the period
            assert time.monotonic() >= clock.release_s(clock.k) + 0.85 * period
        else:                         # ended at the answer, with time left
            assert len(calls) == answer_after and min(calls) > 0.0
        clock.end_cycle()
        assert clock.stats.exec_samples[0] < 0.5 * period      # the pause (340 ms when waited out) is not work time
