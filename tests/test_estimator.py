"""The online estimate of lambda* (controller_node/estimator.py) on synthetic slip-mu traces: mu
measured from the deceleration, the fitted slope, and the search's convergence on every surface,
against values derived by hand from Burckhardt's coefficients."""

import math

import pytest

from controller_node.estimator import OptimalSlipEstimator
from controller_node.params import ControllerModel, EstimatorParams
from plant_node import dynamics
from plant_node.friction import BurckhardtFriction
from plant_node.params import AeroParams, AircraftParams
from plant_node.surfaces import BURCKHARDT

PERIOD_S = 1e-3


def test_friction_from_accel_by_hand():
    """At V = 0 (no aero forces, idle thrust 553 N): M = m g b - T_0 h_t = 15000*9.8*7.67 - 553*0.23
    = 1127362.81 N*m; with mu 0.5, n*N_1 = M / (a + b + mu h_c) = M / 10.6 = 106355.0 N, and
    dV/dt = (553 - 0.5 * 106355.0) / 15000 = -3.50830 m/s^2. The inversion gives mu 0.5 back."""
    ac, forces = AircraftParams(), dynamics.aero_forces(AeroParams(), 0.0)
    assert dynamics.gear_moment_nm(ac, forces) == pytest.approx(1127362.81)
    assert dynamics.main_gear_load_n(ac, forces, 0.5) == pytest.approx(1127362.81 / 10.6)
    assert dynamics.friction_from_accel(ac, forces, (553.0 - 0.5 * 1127362.81 / 10.6) / 15000.0) == \
        pytest.approx(0.5, rel=1e-12)


@pytest.mark.parametrize("speed_mps", [5.0, 40.0, 72.0])
@pytest.mark.parametrize("mu", [0.0, 0.05, 0.6, 1.2])
def test_friction_from_accel_inverts_eqs_1_and_4(speed_mps, mu):
    ac, forces = AircraftParams(), dynamics.aero_forces(AeroParams(), speed_mps)
    accel = dynamics.aircraft_accel_mps2(ac, forces, mu, dynamics.main_gear_load_n(ac, forces, mu))
    assert dynamics.friction_from_accel(ac, forces, accel) == pytest.approx(mu, abs=1e-12)


def seeking_slip(surface: str, target_slope: float) -> float:
    """Where d(mu)/d(lambda) = c1 c2 exp(-c2 lambda) - c3 = s: lambda = ln(c1 c2 / (c3 + s)) / c2."""
    c1, c2, c3 = BURCKHARDT[surface]
    return math.log(c1 * c2 / (c3 + target_slope)) / c2


def test_seeking_slips_by_hand():
    # 1.2801*23.99 = 30.7096, / 0.62 = 49.532, ln = 3.9026, / 23.99 = 0.16268; and so on
    assert seeking_slip("dry_asphalt", 0.1) == pytest.approx(0.16268, abs=1e-5)
    assert seeking_slip("wet_asphalt", 0.1) == pytest.approx(0.12335, abs=1e-5)
    assert seeking_slip("snow", 0.1) == pytest.approx(0.05006, abs=1e-5)
    assert seeking_slip("ice", 0.1) == pytest.approx(0.016423, abs=1e-5)


class SyntheticLanding:
    """The aircraft of eq. (4) decelerating on a surface at a slip set from outside, its V measured
    with the DBC's 1e-4 m/s resolution: what the estimator sees, without any wheel or law."""

    def __init__(self, surface: str, speed_mps: float = 70.0):
        self.ac, self.aero = AircraftParams(), AeroParams()
        self.curve = BurckhardtFriction(*BURCKHARDT[surface])
        self.speed_mps = speed_mps

    def measured_speed(self) -> float:
        return round(self.speed_mps, 4)

    def advance(self, slip: float) -> None:
        mu = self.curve.mu(slip)
        forces = dynamics.aero_forces(self.aero, self.speed_mps)
        load = dynamics.main_gear_load_n(self.ac, forces, mu)
        self.speed_mps += dynamics.aircraft_accel_mps2(self.ac, forces, mu, load) * PERIOD_S


def estimator(initial_slip=0.25, initial_mu=0.6, **params) -> OptimalSlipEstimator:
    return OptimalSlipEstimator(EstimatorParams(**params), ControllerModel(), PERIOD_S, initial_slip, initial_mu)


@pytest.mark.parametrize("slip", [0.10, 0.17, 0.25])
def test_the_fitted_slope_on_a_dithered_trace(slip):
    """The slip dithered by 0.01 at 15 Hz around a fixed point of dry asphalt; the target does not
    move (gain 0). After 0.5 s the measured mu is the curve's at the filtered slip within 0.005 at
    every sample, and the fitted slope, averaged over the next second, the curve's within 10 % (0.02 at the peak).
    (Sample by sample the slope is noisy where it is small: V's 1e-4 m/s steps, differentiated.)"""
    plant, est = SyntheticLanding("dry_asphalt"), estimator(gain_per_s=0.0)
    h = 1e-6
    true_slope = (plant.curve.mu(slip + h) - plant.curve.mu(slip - h)) / (2 * h)
    slopes = []
    for n in range(1500):
        s = slip + 0.01 * math.sin(2 * math.pi * 15.0 * n * PERIOD_S)
        seen = est.update(plant.measured_speed(), s)
        plant.advance(s)
        if n >= 500:
            assert seen.mu == pytest.approx(plant.curve.mu(seen.slip), abs=0.005)
            slopes.append(seen.slope)
    assert sum(slopes) / len(slopes) == pytest.approx(true_slope, rel=0.10, abs=0.02)


@pytest.mark.parametrize("surface", ["dry_asphalt", "wet_asphalt", "snow", "ice"])
def test_the_search_converges_where_the_slope_is_the_one_it_seeks(surface):
    """The slip follows the target and its dither exactly (an ideal regulation). From the paper's
    guess (0.25, 0.6) the target comes within 0.005 of the slip of slope 0.1 (by hand, above) in 1.5 s
    and stays there; that lies within 0.02 of the surface's lambda*, and mu* is found within 2 %."""
    plant, est = SyntheticLanding(surface), estimator()
    for n in range(3000):
        slip = est.lambda_star + est.dither
        est.update(plant.measured_speed(), slip)
        plant.advance(slip)
        if n >= 1500:
            assert est.lambda_star == pytest.approx(seeking_slip(surface, 0.1), abs=0.005)
    assert abs(seeking_slip(surface, 0.1) - plant.curve.lambda_star) < 0.02
    assert est.mu_star == pytest.approx(plant.curve.mu_star, rel=0.02)


def test_a_drop_in_friction_restarts_the_target_from_below():
    """Converged on dry asphalt, the aircraft runs onto ice: within 50 ms the target falls with the
    measured mu, below ice's lambda* (0.015); from 0.5 s on it stays within 0.02 of it, where ice's
    mu is flat (within 1 % of mu* from 0.015 up), and mu* is found within 2 %."""
    plant, est = SyntheticLanding("dry_asphalt"), estimator()
    for _ in range(2000):
        slip = est.lambda_star + est.dither
        est.update(plant.measured_speed(), slip)
        plant.advance(slip)
    assert est.lambda_star == pytest.approx(seeking_slip("dry_asphalt", 0.1), abs=0.005)
    plant.curve = BurckhardtFriction(*BURCKHARDT["ice"])
    lowest = 1.0
    for n in range(1000):
        slip = est.lambda_star + est.dither
        est.update(plant.measured_speed(), slip)
        plant.advance(slip)
        if n < 50:
            lowest = min(lowest, est.lambda_star)
        if n >= 500:
            assert est.lambda_star == pytest.approx(plant.curve.lambda_star, abs=0.02)
            assert est.mu_star == pytest.approx(plant.curve.mu_star, rel=0.02)
    assert lowest < plant.curve.lambda_star


def test_the_estimate_is_held_below_min_speed():
    plant, est = SyntheticLanding("snow", speed_mps=4.0), estimator()
    for _ in range(500):
        slip = est.lambda_star + est.dither
        est.update(plant.measured_speed(), slip)
        plant.advance(slip)
    assert (est.lambda_star, est.mu_star) == (0.25, 0.6)
