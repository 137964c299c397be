"""The vectorised engine lands each variant as the scalar in-process landing does: stop time and
distance within 0.1 %, max slip within 0.005 (measured: equal to the printed digits), and its array
forms of slip, friction and the barrier equal the scalar functions. On runway segments and on the
aircraft on its gear (split surfaces, crosswind, lateral and yaw motion), bit for bit: every figure
the engine reports equals `run_landing`'s summary to the last bit, but for those that are sums over
the trace's rows (slip RMSE, time in each region, the efficiencies), which numpy's pairwise sum and
the engine's running sum take in another order: those agree to 1e-10."""

import math
import random
from pathlib import Path

import numpy as np
import pytest

from abs_hil.analysis.summary import summarize
from abs_hil.campaign.engine import Friction, barrier_gain, land_batch, slip_of, supported
from abs_hil.config.scenario import load_scenario
from abs_hil.params import ScenarioError
from abs_hil.rig.sim import run_landing
from controller_node import ablf
from plant_node.dynamics import slip_ratio
from plant_node.friction import make_friction
from plant_node.params import TireParams, TireTable
from plant_node.plant import make_plant
from plant_node.surfaces import BURCKHARDT

ROOT = Path(__file__).resolve().parent.parent


# summary.json's figures that the engine reports as sums over the rows, in its own order (see above)
SUMMED = ("slip_rmse_after_1s", "antiskid_efficiency_torque", "antiskid_efficiency_slip")


def assert_same_landing(engine: dict, scalar: dict, label: object) -> None:
    """The engine's summary of a landing against the scalar landing's: equal to the bit, the sums to 1e-10."""
    for key, value in engine.items():
        if key == "time_in_region_s":
            for region, t in value.items():
                assert t == pytest.approx(scalar[key][region], rel=1e-10, abs=1e-12), (label, key, region)
        elif key in SUMMED and value is not None:
            assert value == pytest.approx(scalar[key], rel=1e-10), (label, key)
        else:
            assert value == scalar[key], (label, key, value, scalar[key])


def test_numpy_transcendentals_are_maths_to_the_bit():
    """The aircraft on its gear takes numpy's arctan2, sin, cos, exp and sqrt on arrays where the scalar
    plant takes math's: on this machine (numpy's x86-64-v3 loops) they are equal to the bit, over the
    ranges the plant feeds them and in arrays of every length (SIMD bodies and tails)."""
    rng = np.random.default_rng(7)
    for n in (1, 3, 4, 7, 8, 17, 1000):
        for scale in (1e-6, 1e-3, 0.05, 0.5, 3.0):
            x = rng.normal(0.0, scale, n)
            u = rng.uniform(0.05, 90.0, n)
            for f, g, args in ((np.sin, math.sin, (x,)), (np.cos, math.cos, (x,)),
                               (np.exp, math.exp, (-300.0 * np.abs(x),)),
                               (np.sqrt, math.sqrt, (np.abs(x),)), (np.arctan2, math.atan2, (x, u)),
                               (np.arctan2, math.atan2, (x * 50.0, u))):
                assert f(*args).tolist() == [g(*a) for a in zip(*(v.tolist() for v in args))], (f, n, scale)


def test_array_slip_is_eq_6():
    v = np.array([10.0, 10.0, 10.0, 0.0, 5.0])
    g = np.array([10.0, 7.5, 12.0, 1.0, 0.0])
    assert list(slip_of(v, g)) == [slip_ratio(a, b) for a, b in zip(v, g)]


TABLE = TireTable(slip=(0.0, 0.05, 0.1, 0.2, 0.6, 1.0), mu=(0.0, 0.6, 0.85, 0.8, 0.6, 0.5))
SHORT_TABLE = TireTable(slip=(0.05, 0.3, 0.9), mu=(0.2, 0.5, 0.4))        # held outside [0.05, 0.9]


def test_array_friction_is_each_curve():
    tires = [TireParams(), TireParams(mu_scale=0.7)] + [TireParams(model="burckhardt", surface=s) for s in BURCKHARDT]
    tires += [TireParams(model="table", table=TABLE), TireParams(model="table", table=SHORT_TABLE, mu_scale=0.8)]
    fr = Friction.of(tires)
    for lam in (0.0, 0.01, 0.05, 0.1, 0.25, 0.6, 0.95, 1.0):
        got = fr.mu(np.full(len(tires), lam))
        assert list(got) == pytest.approx([make_friction(t).mu(lam) for t in tires], rel=1e-12, abs=1e-15)
    assert list(fr.lambda_star) == [make_friction(t).lambda_star for t in tires]


def test_array_barrier_is_eq_19():
    z = np.array([-0.2, -0.01, 0.0, 0.01, 0.04])
    assert list(barrier_gain(z, np.full(5, 0.3), np.full(5, 0.05))) == pytest.approx(
        [ablf.barrier_gain(x, 0.3, 0.05) for x in z])


def _variant(rng: random.Random, speeds_mps: tuple[float, float] = (15.0, 30.0), max_time_s: float = 8.0) -> list[str]:
    v = rng.uniform(*speeds_mps)
    sets = ["actuator.model=ideal", f"initial.aircraft_speed_mps={v}", f"initial.wheel_ground_speed_mps={v}",
            f"plant.max_time_s={max_time_s}",   # a variant that has not stopped by then ends as aborted, in both
            f"aircraft.mass_kg={rng.uniform(12000, 18000)}", f"actuator.ideal_lag_s={rng.choice([0.0, 0.01, 0.03])}"]
    if rng.random() < 0.5:
        sets += [f"tire.mu_star={rng.uniform(0.4, 0.8)}", f"tire.lambda_star={rng.uniform(0.15, 0.28)}"]
    else:
        sets += ["tire.model=burckhardt", f"tire.surface={rng.choice(['dry_asphalt', 'wet_asphalt', 'snow'])}",
                 f"tire.mu_scale={rng.uniform(0.8, 1.0)}"]
    if rng.random() < 0.3:      # model mismatch: the controller's own curve
        sets += ["controller.model.tire.model=paper", "controller.model.tire.surface=dry_asphalt",
                 "controller.model.tire.mu_scale=1.0", f"controller.model.tire.mu_star={rng.uniform(0.4, 0.8)}",
                 f"controller.model.tire.lambda_star={rng.uniform(0.12, 0.28)}"]
    if rng.random() < 0.4:      # the controller's sensors: wheel-speed noise, latency
        sets += [f"controller.sensors.wheel_speed_noise_sd_radps={rng.uniform(0.02, 0.3)}",
                 f"controller.sensors.noise_seed={rng.randrange(1000)}"]
    if rng.random() < 0.4:
        sets += [f"controller.sensors.latency_periods={rng.randint(1, 3)}"]
    law = rng.random()
    if law < 0.1:
        sets += ["controller.type=off", "plant.max_time_s=2"]
    elif law < 0.55:
        sets += ["controller.type=pbm", f"controller.pbm.reference={rng.choice(['measured', 'estimated'])}",
                 f"controller.pbm.slip_speed_setpoint_mps={rng.uniform(4.0, 8.0)}"]
    return sets


@pytest.mark.slow
def test_twenty_random_variants_equal_the_scalar_landing():
    """Both laws, both curves, lags, model mismatch, sensor noise and latency, the supervisor; 24
    variants (seed 12)."""
    rng = random.Random(12)
    scenarios = [load_scenario(None, _variant(rng)) for _ in range(24)]
    assert {s.controller.type for s in scenarios} == {"ablf", "pbm", "off"}
    batch = land_batch(scenarios)
    for i, scn in enumerate(scenarios):
        landing = run_landing(scn)
        s = summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
        e = batch.summary(i)
        assert e["stopped"] == s["stopped"], i
        assert e["stop_time_s"] == pytest.approx(s["stop_time_s"], rel=1e-3), i
        assert e["stop_distance_m"] == pytest.approx(s["stop_distance_m"], rel=1e-3), i
        assert e["max_slip_after_1s"] == pytest.approx(s["max_slip_after_1s"], abs=0.005), i
        assert e["slip_rmse_after_1s"] == pytest.approx(s["slip_rmse_after_1s"], abs=1e-4), i
        for region in ("healthy", "light", "deep"):
            assert e["time_in_region_s"][region] == pytest.approx(s["time_in_region_s"][region], abs=2e-3), i
        assert e["peak_torque_nm"] == pytest.approx(s["peak_torque_nm"], rel=1e-6), i
        for key in ("antiskid_efficiency_torque", "antiskid_efficiency_slip"):   # None for a law that never brakes
            assert e[key] == (None if s[key] is None else pytest.approx(s[key], abs=1e-3)), (i, key)


@pytest.mark.slow
def test_the_array_step_is_the_scalar_plants_step_bit_for_bit():
    """The engine's two integrators, the array one (every landing at once) and the scalar plants
    (a small batch, and each landing's last frame), give the same numbers to the last bit, so the
    engine may hand a landing from one to the other at any frame."""
    rng = random.Random(5)
    # From 8-16 m/s for at most 4 s: every phase of a landing (approach, tracking, dropout, stop, and
    # the end at plant.max_time_s) in a third of the frames
    scenarios = [load_scenario(None, _variant(rng, (8.0, 16.0), 4.0)) for _ in range(12)]
    arrays = land_batch(scenarios, scalar_below=0)
    scalar = land_batch(scenarios, scalar_below=len(scenarios) + 1)
    for i in range(len(scenarios)):
        assert arrays.summary(i) == scalar.summary(i), i


def test_the_array_table_is_the_scalar_table_bit_for_bit():
    tires = [TireParams(model="table", table=TABLE), TireParams(model="table", table=SHORT_TABLE), TireParams()]
    fr = Friction.of(tires)
    curves = [make_friction(t) for t in tires]
    for lam in np.linspace(0.0, 1.0, 2001).tolist() + list(TABLE.slip) + list(SHORT_TABLE.slip):
        got = fr.mu(np.full(len(tires), lam))
        assert got.tolist() == [c.mu(lam) for c in curves], lam


@pytest.mark.slow
def test_a_batch_with_tables_lands_as_the_scalar_landing():
    """Tables among the other curves, as the plant's curve and as the controller's own (mismatch),
    both laws: the array step equals the scalar plants' bit for bit, and the batch the scalar landing."""
    table = ["tire.model=table", f"tire.table.slip={list(TABLE.slip)}", f"tire.table.mu={list(TABLE.mu)}"]
    base = ["actuator.model=ideal", "initial.aircraft_speed_mps=10", "initial.wheel_ground_speed_mps=10",
            "plant.max_time_s=3"]        # the mismatched one creeps (docs/knowledge.md) and ends at 3 s
    variants = [table, table + ["tire.mu_scale=0.7", "controller.type=pbm"], ["tire.model=burckhardt"], [],
                ["tire.model=burckhardt", "controller.model.tire.model=table",
                 f"controller.model.tire.table.slip={list(TABLE.slip)}",
                 f"controller.model.tire.table.mu={list(TABLE.mu)}"]]
    scenarios = [load_scenario(None, base + v) for v in variants]
    arrays = land_batch(scenarios, scalar_below=0)
    scalar = land_batch(scenarios, scalar_below=len(scenarios) + 1)
    for i, scn in enumerate(scenarios):
        assert arrays.summary(i) == scalar.summary(i), i
        landing = run_landing(scn)
        s = summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
        assert arrays.summary(i)["stopped"] == s["stopped"], i
        assert arrays.summary(i)["stop_time_s"] == pytest.approx(s["stop_time_s"], rel=1e-3), i
        assert arrays.summary(i)["stop_distance_m"] == pytest.approx(s["stop_distance_m"], rel=1e-3), i


def test_a_batch_asked_to_stop_ends_early_with_what_has_ended():
    sets = ["actuator.model=ideal", "plant.max_time_s=20"]
    short = load_scenario(None, sets + ["initial.aircraft_speed_mps=5", "initial.wheel_ground_speed_mps=5"])
    long = load_scenario(None, sets)
    ended: list[int] = []
    asked = iter(range(10**6))
    batch = land_batch([short, long], on_end=lambda at, _: ended.extend(int(i) for i in at),
                       should_stop=lambda: next(asked) >= 3)        # after 1.5 s of landing
    assert ended == [0] and list(batch.ended) == [True, False]
    assert batch.summary(0)["stopped"] and 0.0 < batch.summary(0)["stop_time_s"] < 1.5


@pytest.mark.parametrize("sets,key", [
    (["actuator.model=ideal", f"controller.type={ROOT / 'examples' / 'threshold_abs.py'}:ThresholdAbs"],
     "is not in the vectorised engine"),
    ([], "actuator.model: bldc is not in the vectorised engine"),
    (["actuator.model=ideal", "controller.knowledge=estimated", "controller.ablf.k_per_s=3000"],
     "controller.knowledge: estimated is not in the vectorised engine"),
    (["actuator.model=ideal", "plant.rto.reject_speed_mps=80"],
     "plant.rto.reject_speed_mps: a rejected take-off"),
    (["actuator.model=ideal", "controller.brake_command=autobrake"],
     "controller.brake_command: autobrake is not in the vectorised engine"),
    (["actuator.model=ideal", "controller.channels=individual"],
     "controller.channels: individual is not in the vectorised engine"),
    (["actuator.model=ideal", "controller.channels=paired"], "controller.channels: paired is not in the vectorised"),
    (["actuator.model=ideal", "wind.crosswind_mps=5", "tire.model=table", f"tire.table.slip={list(TABLE.slip)}",
      f"tire.table.mu={list(TABLE.mu)}"], "tire.model: table: a table curve on an aircraft other than symmetric"),
    (["actuator.model=ideal", "runway.segments=[{from_m: 5, side: left, tire: {model: table, table: "
      f"{{slip: {list(TABLE.slip)}, mu: {list(TABLE.mu)}}}}}}}]"], r"runway.segments\[0\].tire.model: table: a table"),
    (["actuator.model=ideal", "aircraft.wheels=[{gear: left, tire: {model: table, table: "
      f"{{slip: {list(TABLE.slip)}, mu: {list(TABLE.mu)}}}}}}}, {{gear: left}}, {{gear: right}}, {{gear: right}}]"],
     r"aircraft.wheels\[0\].tire.model: table: a table"),
])
def test_what_the_engine_does_not_model_is_refused_in_one_line(sets, key):
    with pytest.raises(ScenarioError, match=key):
        land_batch([load_scenario(None, sets)])


def test_a_table_curve_lands_in_the_engine_on_the_symmetric_aircraft_and_with_segments():
    """What the refusal above leaves in: a table across both halves, on the one-wheel aircraft."""
    sets = ["actuator.model=ideal", "runway.segments=[{from_m: 5, tire: {model: table, table: "
            f"{{slip: {list(TABLE.slip)}, mu: {list(TABLE.mu)}}}}}}}]"]
    supported(load_scenario(None, sets))


def test_a_batch_shares_its_time_step():
    a = load_scenario(None, ["actuator.model=ideal"])
    b = load_scenario(None, ["actuator.model=ideal", "plant.dt_s=1e-5"])
    with pytest.raises(ScenarioError, match="plant.dt_s: must be the same for every landing"):
        land_batch([a, b])


SURFACES = ("dry_asphalt", "wet_asphalt", "snow", "ice")


def _tire(rng: random.Random) -> str:
    """A random surface: a Burckhardt curve, or the paper's eq. (7) with its own peak."""
    if rng.random() < 0.7:
        return f"{{model: burckhardt, surface: {rng.choice(SURFACES)}}}"
    return f"{{model: paper, mu_star: {rng.uniform(0.2, 0.8):.4f}, lambda_star: {rng.uniform(0.1, 0.25):.4f}}}"


def _segments(rng: random.Random, sides: tuple[str, ...]) -> str:
    """runway.segments: on each half a few random surfaces at random distances (5-40 m: the landings
    below roll 10-35 m), or across both."""
    segs = []
    for side in sides:
        at = 0.0 if side != "both" and rng.random() < 0.5 else rng.uniform(2.0, 10.0)
        for _ in range(rng.randint(1, 3)):
            segs.append((at, f"{{from_m: {at:.3f}, side: {side}, tire: {_tire(rng)}}}"))
            at += rng.uniform(3.0, 15.0)
    return "runway.segments=[" + ", ".join(seg for _, seg in sorted(segs, key=lambda s: s[0])) + "]"


def _law(rng: random.Random) -> list[str]:
    sets = [f"actuator.ideal_lag_s={rng.choice([0.0, 0.01])}", f"controller.knowledge={rng.choice(['known', 'fixed'])}"]
    if rng.random() < 0.3:
        sets += [f"controller.sensors.wheel_speed_noise_sd_radps={rng.uniform(0.02, 0.2)}",
                 f"controller.sensors.noise_seed={rng.randrange(1000)}",
                 f"controller.sensors.latency_periods={rng.randint(0, 2)}"]
    law = rng.random()
    if law < 0.1:
        sets += ["controller.type=off"]
    elif law < 0.45:
        sets += ["controller.type=pbm", f"controller.pbm.reference={rng.choice(['measured', 'estimated'])}"]
    return sets


def _base(rng: random.Random) -> list[str]:
    v = rng.uniform(6.0, 13.0)       # the slower ones stop inside plant.max_time_s: the stop step, landed again
    return ["actuator.model=ideal", f"initial.aircraft_speed_mps={v}", f"initial.wheel_ground_speed_mps={v}",
            "plant.max_time_s=2.5", f"aircraft.mass_kg={rng.uniform(12000, 18000)}", f"tire={_tire(rng)}"]


@pytest.mark.slow
def test_runway_segments_land_bit_for_bit_as_the_scalar_landing():
    """Segments across both halves (the symmetric aircraft, one wheel standing for all): the plant's
    surface by its distance, ABLF's known runway (its target and the reference's ramp), the figures by
    the surface under the wheel; 8 variants (seed 31), the array step and the scalar plants alike."""
    rng = random.Random(31)
    scenarios = [load_scenario(None, _base(rng) + _law(rng) + [_segments(rng, ("both",))]) for _ in range(8)]
    assert all(s.runway.segments and not s.runway.sided for s in scenarios)
    arrays = land_batch(scenarios, scalar_below=0)
    scalar = land_batch(scenarios, scalar_below=len(scenarios) + 1)
    for i, scn in enumerate(scenarios):
        landing = run_landing(scn)
        assert arrays.summary(i) == scalar.summary(i), i
        assert_same_landing(arrays.summary(i), summarize(landing.trace, scn, stopped=landing.stopped, source="sim"), i)


def _four_wheels(rng: random.Random) -> list[str]:
    """A four-wheel variant on a split runway (each half its own segments) with a crosswind; now and
    then a lateral start, a worn tyre, the pilot's gains."""
    sets = _base(rng) + _law(rng) + [_segments(rng, ("left", "right") + (("both",) if rng.random() < 0.3 else ())),
                                     f"wind.crosswind_mps={rng.uniform(-15.0, 15.0)}"]
    if rng.random() < 0.3:
        sets += [f"initial.lateral_offset_m={rng.uniform(-3.0, 3.0)}", f"initial.heading_deg={rng.uniform(-3.0, 3.0)}"]
    if rng.random() < 0.3:
        sets += [f"aircraft.wheels=[{{gear: left, mu_scale: {rng.uniform(0.6, 1.0)}}}, {{gear: left}}, "
                 f"{{gear: right}}, {{gear: right, tire: {_tire(rng)}}}]"]
    if rng.random() < 0.3:
        sets += [f"steering.lateral_gain_deg_per_m={rng.uniform(0.5, 4.0)}",
                 f"steering.max_angle_deg={rng.uniform(3, 8)}"]
    return sets


@pytest.fixture(scope="module")
def four_wheels():
    """22 four-wheel variants (seed 19), each on its own split runway in its own crosswind, both laws and
    none, and two symmetric ones (a group of their own): landed in one batch on the arrays, and each by
    `run_landing`. Two tests read them (the same worker: their xdist group)."""
    rng = random.Random(19)
    scenarios = [load_scenario(None, _four_wheels(rng)) for _ in range(22)]
    scenarios += [load_scenario(None, _base(rng) + _law(rng)) for _ in range(2)]
    batch = land_batch(scenarios, scalar_below=0)
    scalar = []
    for scn in scenarios:
        landing = run_landing(scn)
        scalar.append(summarize(landing.trace, scn, stopped=landing.stopped, source="sim"))
    return scenarios, batch, scalar


@pytest.mark.slow
@pytest.mark.xdist_group("four_wheels")
def test_random_four_wheel_variants_on_split_runways_in_crosswind_land_bit_for_bit(four_wheels):
    """The acceptance of issue 19 item 7: the 22 four-wheel variants and the two symmetric ones landed
    on the arrays, each equal to `run_landing` to the bit."""
    scenarios, batch, scalar = four_wheels
    assert sum(s.runway.sided and s.wind.crosswind_mps != 0.0 for s in scenarios) == 22
    assert {s.controller.type for s in scenarios} == {"ablf", "pbm", "off"}
    stopped = 0
    for i, s in enumerate(scalar):
        assert_same_landing(batch.summary(i), s, i)
        stopped += s["stopped"]
        assert s["max_abs_y_m"] > 0.0 or i >= 22, i        # each asymmetric one moved sideways
    assert 0 < stopped < len(scenarios)     # some stopped (their stop step), some ran to plant.max_time_s


@pytest.mark.slow
@pytest.mark.xdist_group("four_wheels")
def test_the_wheels_array_step_is_the_scalar_plants_step_bit_for_bit(four_wheels):
    """On the aircraft on its gear too, the array step and the scalar plants (a small batch, a
    landing's last frame) are the same to the last bit: the engine hands a landing over at any frame.
    The first 6 of the four-wheel variants through the scalar plants, against their rows of the arrays."""
    scenarios, arrays, _ = four_wheels
    scalar = land_batch(scenarios[:6], scalar_below=7)
    assert sum(arrays.summary(i)["stopped"] for i in range(6)) > 0     # the stop step among them
    for i in range(6):
        assert arrays.summary(i) == scalar.summary(i), i


INTERLEAVED = ("aircraft.wheels=[{gear: left, mu_scale: 0.8}, {gear: right}, {gear: left}, "
               "{gear: right, mu_scale: 0.9}]")


def _against_the_scalar(scenarios) -> None:
    batch = land_batch(scenarios, scalar_below=0)
    for i, scn in enumerate(scenarios):
        landing = run_landing(scn)
        scalar = summarize(landing.trace, scn, stopped=landing.stopped, source="sim")
        assert scalar["max_abs_y_m"] > 0.0, i
        assert_same_landing(batch.summary(i), scalar, i)


@pytest.mark.slow
def test_wheels_numbered_across_the_gears_land_bit_for_bit():
    """The gear-by-gear sums where a gear's wheels are not one block of numbers (the engine's general
    path: wheels listed left, right, left, right) and with three wheels a gear, against `run_landing`."""
    six = "aircraft.wheels=[{gear: left}, {gear: right}, {gear: left}, {gear: right}, {gear: left}, {gear: right}]"
    common = ["plant.max_time_s=3", "wind.crosswind_mps=8", "actuator.model=ideal"]
    scenarios = [load_scenario("scenarios/split_mu.yaml", [INTERLEAVED, *common]),
                 load_scenario("scenarios/split_mu.yaml", [six, "aircraft.main_wheel_count=6", *common])]
    assert [p.gear for p in make_plant(scenarios[0]).places] == ["left", "right", "left", "right"]
    assert len(make_plant(scenarios[1]).places) == 6
    _against_the_scalar(scenarios)


@pytest.mark.slow
def test_pbm_on_a_split_runway_without_crosswind_lands_bit_for_bit():
    """PBM's bias rise as pbm.py takes it, (rise e) period: with rise period taken first it rounded an ulp
    apart at 0.035 s, and the landing parted at 0.655 s."""
    _against_the_scalar([load_scenario("scenarios/split_mu.yaml", ["plant.max_time_s=1", "actuator.model=ideal",
                                                                   "controller.type=pbm"])])
