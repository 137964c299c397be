"""The aircraft on its gear (docs/aircraft.md): W braked main wheels on two main gears, each with its
own state, load share, surface and torque; against hand-computed values, and the equivalence with the
paper's one-wheel landing."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from abs_hil.config.scenario import load_scenario
from abs_hil.params import ScenarioError, build
from abs_hil.rig.sim import run_landing
from plant_node import dynamics, gear
from plant_node.friction import Runway
from plant_node.params import AeroParams, AircraftParams, RunwayParams, TireParams, WheelParams
from plant_node.plant import make_plant

ROOT = Path(__file__).resolve().parent.parent
AC, AE = AircraftParams(), AeroParams()
WET = {"model": "burckhardt", "surface": "wet_asphalt"}
ICE = {"model": "burckhardt", "surface": "ice"}
DRY = {"model": "burckhardt", "surface": "dry_asphalt"}
# M of eq. (1) at 72 m/s: 110775.6 N (tests/test_dynamics.py, by hand) times a + b = 9.19 m
MOMENT_72 = 110775.6 * 9.19


def test_the_default_aircraft_has_two_wheels_on_each_gear_mirror_placed():
    places = gear.wheel_places(AC, WheelParams())
    assert [(p.number, p.gear) for p in places] == [(1, "left"), (2, "left"), (3, "right"), (4, "right")]
    # track 4 m, wheels 0.6 m apart: 2 +- 0.3 m from the centreline, 1.52 m behind the CG
    assert [p.y_m for p in places] == pytest.approx([-2.3, -1.7, 1.7, 2.3])
    assert all(p.x_m == -1.52 for p in places)
    assert places[0].y_m == -places[3].y_m and places[1].y_m == -places[2].y_m     # exact mirror images
    assert sum(p.static_share for p in places) == 1.0
    assert gear.is_mirror_symmetric(places)


def test_listed_wheels_take_their_gear_and_offsets():
    ac = build(AircraftParams, {"main_wheel_count": 3, "wheels": [{"gear": "left"}, {"gear": "right"},
                                                                  {"gear": "right", "offset_m": 1.0}]}, "aircraft")
    places = gear.wheel_places(ac, WheelParams())
    # one wheel on the left gear carries half the main load; the right gear's two a quarter each
    assert [p.static_share for p in places] == [0.5, 0.25, 0.25]
    assert [p.y_m for p in places] == pytest.approx([-2.0, 2.0 - 0.3, 3.0])
    assert not gear.is_mirror_symmetric(places)
    assert gear.gear_wheel_offsets_m(3, 0.5) == [0.5, 0.0, -0.5]


def test_lateral_load_transfer_by_hand():
    # m a_y h_c / t = 15000 * 2 * 2.82 / 4 = 21150 N onto the left gear, off the right
    assert gear.lateral_load_transfer_n(15000.0, 2.0, 2.82, 4.0) == pytest.approx(21150.0)
    assert gear.lateral_load_transfer_n(15000.0, -2.0, 2.82, 4.0) == pytest.approx(-21150.0)


def test_eq1_with_a_friction_coefficient_per_wheel_by_hand():
    f = dynamics.aero_forces(AE, 72.0)
    moment = dynamics.gear_moment_nm(AC, f)
    assert moment == pytest.approx(MOMENT_72, abs=2.0)
    # equal wheels, no transfer: eq. (1) itself
    assert gear.main_gear_load_wheels_n(moment, 9.19, 2.82, 0.6, 0.0) == pytest.approx(
        dynamics.main_gear_load_n(AC, f, 0.6), rel=1e-12)
    # left wheels mu 0.6, right 0.2, shares 1/4: mean 0.4, N_m = M / (9.19 + 0.4 * 2.82) = 98665.2 N
    assert gear.main_gear_load_wheels_n(moment, 9.19, 2.82, 0.4, 0.0) == pytest.approx(98665.2, abs=2.0)
    # with a_y = 2 m/s^2: d = +-21150/2 per wheel, sum mu_i d_i = 2 (0.6 - 0.2) 10575 = 8460 N:
    # N_m = (M - 2.82 * 8460) / 10.318 = 96353.8 N
    main = gear.main_gear_load_wheels_n(moment, 9.19, 2.82, 0.4, 8460.0)
    assert main == pytest.approx(96353.8, abs=2.0)
    loads = [gear.wheel_load_n(0.25, main, d) for d in (10575.0, 10575.0, -10575.0, -10575.0)]
    assert loads[0] == pytest.approx(0.25 * 96353.8 + 10575.0, abs=1.0)      # 34663.4 N
    assert sum(loads) == pytest.approx(main, rel=1e-12)                      # the shares sum to the gear load
    assert (loads[0] + loads[1]) - (loads[2] + loads[3]) == pytest.approx(2 * 21150.0)
    mus = (0.6, 0.6, 0.2, 0.2)
    # the pitch balance of eq. (1): N_m (a + b) + h_c sum mu_i N_i = M
    assert main * 9.19 + 2.82 * sum(m * n for m, n in zip(mus, loads)) == pytest.approx(moment, rel=1e-12)
    assert gear.wheel_load_n(0.25, 1000.0, -600.0) == 0.0      # a lifted wheel carries nothing


def test_segments_with_a_side_change_that_half_only():
    runway = build(RunwayParams, {"segments": [{"from_m": 0, "side": "left", "tire": WET},
                                               {"from_m": 150, "side": "left", "tire": ICE},
                                               {"from_m": 300, "tire": {}}]}, "runway")
    dry = build(TireParams, DRY)
    left, right, seen = (Runway(dry, runway, side) for side in ("left", "right", None))
    assert left.starts_m == [0.0, 150.0, 300.0] and right.starts_m == [0.0, 300.0]
    assert [round(c.mu_star, 3) for c in left.curves] == [0.801, 0.05, 0.6]
    assert [round(c.mu_star, 3) for c in right.curves] == [1.17, 0.6]
    # one channel's view: the half with the lower peak, under the slowest wheel
    assert [round(c.mu_star, 3) for c in seen.curves] == [0.801, 0.05, 0.6]
    worn = Runway(dry, runway, "right", mu_scale=0.5)
    assert worn.curves[0].mu_star == pytest.approx(0.5 * right.curves[0].mu_star)


@pytest.mark.parametrize("segments,message", [
    ([{"from_m": 0.0, "tire": WET}], r"runway.segments\[0\].from_m: 0 must lie beyond touchdown"),
    ([{"from_m": 100.0, "side": "left"}, {"from_m": 50.0}], r"runway.segments\[1\].from_m: 50 must lie beyond "
                                                            r"segments\[0\] at 100 m"),
    ([{"from_m": 100.0, "side": "middle"}], r"runway.segments\[0\].side: 'middle' is not one of both, left, right"),
])
def test_bad_segments_are_refused_naming_the_key(segments, message):
    with pytest.raises(ScenarioError, match=message):
        build(RunwayParams, {"segments": segments}, "runway")
    # a right segment before a left one is in order: each half has its own
    build(RunwayParams, {"segments": [{"from_m": 100.0, "side": "right"}, {"from_m": 50.0, "side": "left"}]}, "runway")


@pytest.mark.parametrize("sets,key", [
    (["aircraft.main_wheel_count=2", "aircraft.wheels=[{gear: left}, {}]"], "aircraft.wheels[1].gear: a braked main "
                                                                           "wheel on no gear"),
    (["aircraft.main_wheel_count=2", "aircraft.wheels=[{gear: left}, {gear: nose}]"], "aircraft.wheels[1].gear"),
    (["aircraft.main_wheel_count=2", "aircraft.wheels=[{gear: left}, {gear: left}]"], "aircraft.wheels: no wheel on "
                                                                                      "the right"),
    (["aircraft.wheels=[{gear: left}, {gear: right}]"], "aircraft.wheels: 2 wheels listed"),
    (["aircraft.main_wheel_count=3"], "aircraft.main_wheel_count"),
    (["runway.segments=[{from_m: 10, side: middle}]"], "runway.segments[0].side"),
    (["runway.segments=[{from_m: 10, sides: left}]"], "runway.segments[0].sides: unknown key"),
])
def test_the_cli_refuses_a_bad_aircraft_or_runway_in_one_line(sets, key, tmp_path):
    args = [a for s in sets for a in ("--set", s)]
    proc = subprocess.run([sys.executable, "-m", "abs_hil", "sim", *args, "--out", str(tmp_path / "r")],
                          capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"abs-hil: error: {key}"), proc.stderr
    assert not (tmp_path / "r").exists()


def test_a_symmetric_aircraft_takes_the_one_wheel_loop_and_any_other_each_wheel():
    assert make_plant(load_scenario("paper")).symmetric
    assert make_plant(load_scenario("patches")).symmetric
    for sets in (["plant.symmetric_shortcut=false"], ["wind.crosswind_mps=5"], ["initial.lateral_offset_m=1"],
                 ["runway.segments=[{from_m: 10, side: left, tire: {}}]"],
                 ["aircraft.wheels=[{gear: left, mu_scale: 0.8}, {gear: left}, {gear: right}, {gear: right}]"]):
        assert not make_plant(load_scenario("paper", sets)).symmetric, sets
    # mirrored listed wheels are symmetric too
    assert make_plant(load_scenario("paper", ["aircraft.wheels=[{gear: left}, {gear: left}, {gear: right}, "
                                              "{gear: right}]"])).symmetric


def test_unequal_torques_part_the_wheels_and_the_slowest_is_reported():
    plant = make_plant(load_scenario("paper", ["initial.aircraft_speed_mps=40", "initial.wheel_ground_speed_mps=40"]))
    assert plant.symmetric
    plant.advance(2000.0, 50)
    plant.advance([2000.0, 2000.0, 2000.0, 2000.0], 50)       # alike: still one wheel for all
    assert plant.symmetric
    plant.advance([2000.0, 6000.0, 2000.0, 2000.0], 50)
    assert not plant.symmetric
    w = plant.wheel_speeds_radps
    assert w[1] < min(w[0], w[2], w[3])      # (the others part a little too: the aircraft yaws left)
    assert plant.body.heading_rad < 0.0
    out = plant.outputs()
    assert out.wheel_speed_radps == w[1]                      # select-low: the one channel protects wheel 2
    # the wheel's own slip is of its own speed over the ground, u - r y: a hair off the CG's
    assert plant.wheel_outputs()[1].slip == pytest.approx(out.slip, rel=1e-4)
    with pytest.raises(ValueError, match="3 brake torques for 4 braked wheels"):
        plant.advance([1.0, 2.0, 3.0], 1)


def test_one_step_of_the_wheel_integrator_is_the_named_equations():
    """From an asymmetric state (split surfaces, yawing, drifting, steering), one step equals the Euler
    step of `wheel_forces`, built from gear.py, lateral.py and dynamics.py."""
    scn = load_scenario("paper", ["runway.segments=[{from_m: 0, side: left, tire: {model: burckhardt, "
                                  "surface: wet_asphalt}}]", "wind.crosswind_mps=8", "initial.aircraft_speed_mps=50",
                                  "initial.wheel_ground_speed_mps=45", "initial.lateral_offset_m=1.5",
                                  "initial.heading_deg=2"])
    plant = make_plant(scn)
    plant.advance([3000.0, 1000.0, 4000.0, 2500.0], 200)       # under way, each wheel its own
    s, b = plant.state, plant.body
    before = (s.aircraft_speed_mps, b.lateral_speed_mps, b.yaw_rate_radps, list(plant.wheel_speeds_radps))
    assert b.yaw_rate_radps != 0.0 and b.lateral_speed_mps != 0.0
    f = plant.wheel_forces()
    dt = scn.plant.dt_s
    plant.advance(plant.torques_nm, 1)
    assert s.aircraft_speed_mps == pytest.approx(before[0] + dt * f["du"], rel=1e-12)
    assert b.lateral_speed_mps == pytest.approx(before[1] + dt * f["dv"], rel=1e-9, abs=1e-12)
    assert b.yaw_rate_radps == pytest.approx(before[2] + dt * f["dr"], rel=1e-9, abs=1e-12)
    for w, w0, dw in zip(plant.wheel_speeds_radps, before[3], f["dw"]):
        assert w == pytest.approx(max(0.0, w0 + dt * dw), rel=1e-12)
    assert b.steer_rad == pytest.approx(f["steer_rad"], rel=1e-12)


@pytest.mark.slow
def test_the_four_wheel_integrator_lands_the_paper_landing_bit_for_bit():
    """Equivalence: identical wheels, a uniform runway, no crosswind: the W-wheel integrator (the
    shortcut off) lands the paper scenario as the one-wheel loop, every trace column equal to the last
    bit, y = psi = 0 exactly, and the paper's figures of today: 17.75284 s / 646.0327 m (BLDC)."""
    fast = run_landing(load_scenario("paper"))
    full = run_landing(load_scenario("paper", ["plant.symmetric_shortcut=false"]))
    assert fast.stopped and full.stopped
    assert set(fast.trace) == set(full.trace)
    for name in fast.trace:
        assert np.array_equal(fast.trace[name], full.trace[name]), name
    assert not np.any(full.trace["y_m"]) and not np.any(full.trace["heading_rad"])
    assert round(float(full.trace["time_s"][-1]), 5) == 17.75284
    assert round(float(full.trace["distance_m"][-1]), 4) == 646.0327
    for i in (2, 3, 4):
        assert np.array_equal(full.trace["wheel1_slip"], full.trace[f"wheel{i}_slip"])


@pytest.mark.slow
def test_the_four_wheel_integrator_lands_runway_patches_bit_for_bit():
    """The same over four surface changes (the patches' surfaces, closer), with the ideal actuator, from 45 m/s."""
    sets = ["actuator.model=ideal", "initial.aircraft_speed_mps=45", "initial.wheel_ground_speed_mps=45",
            "runway.segments=[{from_m: 40, tire: {model: burckhardt, surface: wet_asphalt}}, {from_m: 70, tire: "
            "{model: burckhardt}}, {from_m: 90, tire: {model: burckhardt, surface: ice}}, {from_m: 120, tire: "
            "{model: burckhardt}}]"]
    fast = run_landing(load_scenario("patches", sets))
    full = run_landing(load_scenario("patches", sets + ["plant.symmetric_shortcut=false"]))
    assert float(fast.trace["distance_m"][-1]) > 125.0        # past the last change
    for name in fast.trace:
        assert np.array_equal(fast.trace[name], full.trace[name]), name
