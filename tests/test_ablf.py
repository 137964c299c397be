"""Law (27) by hand, g(x) > 0, the closed-loop error dynamics it promises, and the slip reference
that follows a moving target."""

import pytest

from abs_hil.config.scenario import load_scenario
from abs_hil.params import ScenarioError
from controller_node.ablf import AblfController, ablf_torque_nm, barrier_gain
from controller_node.modes import Status
from controller_node.params import ControllerModel, ControllerParams
from controller_node.slip_model import SlipModel
from plant_node.params import AeroParams, AircraftParams, InitialParams, PlantParams, TireParams, WheelParams
from plant_node.plant import Plant


def test_barrier_gain_switches_at_zero():
    assert barrier_gain(-0.25, 0.3, 0.05) == pytest.approx(0.09 - 0.0625)
    assert barrier_gain(0.0, 0.3, 0.05) == pytest.approx(0.09)          # q(0) = 0
    assert barrier_gain(0.02, 0.3, 0.05) == pytest.approx(0.0025 - 0.0004)


def test_law_27_hand_value():
    # u = (-f - k z (k_a^2 - z^2)) / g with f = -0.003, g = 3.4722e-4, z = -0.25
    g = 0.3 / (72.0 * 12.0)
    u = ablf_torque_nm(-0.003, g, -0.25, 100.0, 0.3, 0.05)
    assert u == pytest.approx((0.003 + 100 * 0.25 * 0.0275) / g)        # 1988.64 N*m
    assert u == pytest.approx(1988.64, abs=0.01)


@pytest.mark.parametrize("speed", [0.1, 1.0, 36.0, 72.0, 100.0])
def test_g_positive(speed):
    assert SlipModel(ControllerModel()).g(speed) > 0


@pytest.mark.parametrize("speed,ground,torque", [(72.0, 72.0, 1000.0), (40.0, 30.0, 4700.0),
                                                 (10.0, 6.0, 2000.0), (2.0, 1.5, 500.0)])
def test_f_and_g_reproduce_slip_rate_eq9(speed, ground, torque):
    """d(lambda)/dt = f + g*T_b equals (8) computed from the plant's dV/dt and dw/dt."""
    plant = Plant(AircraftParams(), AeroParams(), WheelParams(), TireParams(), PlantParams(),
                  InitialParams(aircraft_speed_mps=speed, wheel_ground_speed_mps=ground))
    w = ground / 0.3
    dv, dw, lam = plant.derivatives(speed, w, torque)
    lam_rate = ((1 - lam) * dv - 0.3 * dw) / speed                     # eq. (8)
    model = SlipModel(ControllerModel())
    assert model.f(speed, w) + model.g(speed) * torque == pytest.approx(lam_rate, rel=1e-9)


def test_saturation_and_low_speed_dropout():
    c = AblfController(ControllerParams(), stop_speed_mps=0.1)
    assert c.step(0.05, 0.0).torque_ref_nm == 0.0
    # beyond the barrier (slip >= k_c, here a locked wheel) law (27) would flip sign: release
    out = c.step(30.0, 0.0)
    assert out.torque_ref_nm == 0.0 and out.status == Status.LOCKED_WHEEL_RELEASE
    assert c.step(30.0, 0.69 * 30.0 / 0.3).torque_ref_nm == 0.0            # slip 0.31 > k_c
    # released, the wheel stays released until the slip is back at the reference (0.25) ...
    v = 30.0
    w = v * (1 - 0.28) / c.params.model.wheel.radius_m
    assert c.step(v, w).status == Status.LOCKED_WHEEL_RELEASE
    assert c.step(v, v * (1 - 0.24) / 0.3).status == Status.OK
    # ... and then, inside the barrier above lambda* (slip 0.28) the step is law (27) itself, unclipped ...
    raw = ablf_torque_nm(c.model.f(v, w), c.model.g(v), 0.28 - 0.25, 100.0, 0.3, 0.05)
    assert 0.0 < raw < 20000.0 and c.step(v, w).torque_ref_nm == pytest.approx(raw)
    # ... and where law (27) asks for a negative torque (a large f), the output is clipped to 0
    c.model.f = lambda v_, w_: 1e6
    assert ablf_torque_nm(1e6, c.model.g(v), 0.03, 100.0, 0.3, 0.05) < 0.0 and c.step(v, w).torque_ref_nm == 0.0
    capped = AblfController(ControllerParams(torque_max_nm=1500.0), 0.1)
    assert capped.step(72.0, 240.0).torque_ref_nm == 1500.0              # unsaturated value 1989 N*m


def _closed_loop(v0=72.0, seconds=3.0):
    """Ideal actuator, 1 ms ZOH, matched model: (t, lambda, T) at each control sample."""
    plant = Plant(AircraftParams(), AeroParams(), WheelParams(), TireParams(), PlantParams(),
                  InitialParams(aircraft_speed_mps=v0, wheel_ground_speed_mps=v0))
    c = AblfController(ControllerParams(), 0.1)
    rows = []
    while plant.state.time_s < seconds and not plant.state.stopped:
        o = plant.outputs()
        u = c.step(o.aircraft_speed_mps, o.wheel_speed_radps).torque_ref_nm
        rows.append((o.time_s, o.slip, u))
        plant.advance(u, 50)
    return rows


def test_closed_loop_error_dynamics_match_design():
    """For z <= 0 and unsaturated torque, dz/dt = -k z (k_a^2 - z^2) within discretisation error."""
    rows = _closed_loop()
    checked = 0
    for (t0, l0, u0), (t1, l1, _) in zip(rows, rows[1:]):
        z = l0 - 0.25
        if z > 0 or not (0 < u0 < 20000) or z > -1e-3:
            continue
        measured = (l1 - l0) / (t1 - t0)
        designed = -100.0 * z * (0.09 - z * z)
        # one 1 ms sample of the designed rate: error O(dt * d2z/dt2), a few percent near the start
        assert measured == pytest.approx(designed, rel=0.05, abs=2e-3)
        checked += 1
    assert checked > 500


def test_slip_stays_below_kc_and_settles():
    rows = _closed_loop(seconds=3.0)
    assert max(slip for _, slip, _ in rows) < 0.3
    late = [slip for t, slip, _ in rows if t >= 1.0]
    assert max(abs(slip - 0.25) for slip in late) < 0.01


@pytest.mark.parametrize("v0", [20.0, 45.0, 72.0, 95.0])
@pytest.mark.parametrize("mu_star", [0.3, 0.6, 0.9])
def test_slip_bound_over_a_sweep_of_speeds_and_mu(v0, mu_star):
    """Matched model, ideal actuator, the rig's 1 ms timing: the barrier holds at every speed."""
    from abs_hil.config.scenario import load_scenario
    from abs_hil.rig.sim import run_landing
    scn = load_scenario(None, [f"initial.aircraft_speed_mps={v0}", f"initial.wheel_ground_speed_mps={v0}",
                               f"tire.mu_star={mu_star}", "actuator.model=ideal"])
    landing = run_landing(scn)
    t, slip = landing.trace["time_s"], landing.trace["slip"]
    assert landing.stopped
    assert slip.max() < scn.deep_slip_threshold
    assert abs(slip[t >= 1.0] - 0.25).max() < 0.01


def _on_a_new_surface(slip: float):
    """A known-knowledge controller at 60 m/s, one sample before and one after its integrated
    distance crosses onto wet asphalt at 0.12 m (lambda* 0.170 -> 0.131)."""
    scn = load_scenario("patches", ["runway.segments=[{from_m: 0.12, tire: {model: burckhardt, "
                                    "surface: wet_asphalt}}]"])
    c = AblfController(scn.controller, scn.plant.stop_speed_mps)
    v = 60.0
    w = v * (1.0 - slip) / scn.wheel.radius_m
    c.step(v, w)
    c.step(v, w)        # 0.12 m: the next sample is on wet
    return c, v, w


def test_the_reference_follows_a_new_target_at_its_rate_with_the_rate_fed_forward():
    """lambda* jumps from 0.170 to 0.131 (the slip at 0.18); the reference moves by reference_rate_per_s * period_s =
    0.001 a sample, and the law is (27) with d(lambda_ref)/dt = -1 /s fed forward:
    u = (-f + d(lambda_ref)/dt - k z B(z)) / g, z measured from this sample's reference."""
    c, v, w = _on_a_new_surface(0.18)
    dry = c.slip_ref
    out = c.step(v, w)
    assert c.lambda_star == pytest.approx(0.1308, abs=1e-4)
    assert out.slip_ref == dry and c.slip_ref == pytest.approx(dry - 0.001)
    z = 0.18 - dry
    want = ablf_torque_nm(c.model.f(v, w) - (-0.001 / 1e-3), c.model.g(v), z, 100.0, 0.3, 0.05)
    assert out.torque_ref_nm == pytest.approx(want)
    for _ in range(100):
        c.step(v, w)
    assert c.slip_ref == pytest.approx(c.lambda_star)      # 0.039 at 0.001 a sample: there by 39 samples


def test_a_slip_already_on_its_way_becomes_the_reference():
    """A slip between the reference (0.170) and the new target (0.131) is taken as the reference:
    ramping from behind it would carry the gap along."""
    c, v, w = _on_a_new_surface(0.15)
    out = c.step(v, w)
    assert out.slip_ref == pytest.approx(0.15) and c.slip_ref == pytest.approx(0.149)


def test_estimated_knowledge_needs_a_gain_that_pulls_the_slip_back_from_above():
    with pytest.raises(ScenarioError, match=r"controller.ablf.k_per_s: 100.0 is too weak for knowledge "
                                            r"'estimated'.*k_per_s >= 2000 with k_b = 0.05"):
        load_scenario("patches", ["controller.knowledge=estimated"])
    load_scenario("patches", ["controller.knowledge=estimated", "controller.ablf.k_per_s=2000"])
    with pytest.raises(ScenarioError, match="controller.estimator.max_slip: 0.3 must stay below ablf.k_a"):
        load_scenario("patches", ["controller.knowledge=estimated", "controller.ablf.k_per_s=3000",
                                  "controller.estimator.max_slip=0.3"])
