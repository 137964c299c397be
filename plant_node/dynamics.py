"""The paper's landing equations (1)-(7) as small functions in SI units.

Each function is one equation (or one line of it), named for what it returns. The plant's
integrator (`plant.py`) inlines the same arithmetic for speed; a test holds the two equal.
"""

from __future__ import annotations

from dataclasses import dataclass

from .params import AeroParams, AircraftParams, WheelParams


@dataclass(frozen=True)
class AeroForces:
    drag_n: float    # F_x
    lift_n: float    # F_y
    chute_n: float   # F_s
    thrust_n: float  # T_0


def dynamic_pressure_pa(air_density_kgpm3: float, speed_mps: float) -> float:
    return 0.5 * air_density_kgpm3 * speed_mps * speed_mps


def aero_forces(aero: AeroParams, speed_mps: float) -> AeroForces:
    """Eq. (2): drag, lift, parachute drag and idle thrust at aircraft speed V."""
    q = dynamic_pressure_pa(aero.air_density_kgpm3, speed_mps)
    return AeroForces(
        drag_n=q * aero.drag_coeff * aero.drag_area_m2,
        lift_n=q * aero.lift_coeff * aero.lift_area_m2,
        chute_n=q * aero.chute_drag_coeff * aero.chute_area_m2,
        thrust_n=aero.engine_idle_thrust_n + aero.engine_speed_coeff_n_per_mps * speed_mps,
    )


def gear_moment_nm(ac: AircraftParams, forces: AeroForces) -> float:
    """Eq. (1)'s moment about the nose gear of weight, lift, parachute and thrust: M, with
    n*N_1 (a + b + mu h_c) = M."""
    return (ac.mass_kg * ac.gravity_mps2 * ac.nose_gear_arm_m - forces.lift_n * ac.nose_gear_arm_m
            + forces.chute_n * ac.chute_arm_m - forces.thrust_n * ac.engine_arm_m)


def main_gear_load_n(ac: AircraftParams, forces: AeroForces, mu: float) -> float:
    """Eq. (1) solved for the TOTAL main-gear load n*N_1, with F_f = mu*N_1 per wheel."""
    return gear_moment_nm(ac, forces) / (ac.main_gear_arm_m + ac.nose_gear_arm_m + mu * ac.cg_height_m)


def friction_from_accel(ac: AircraftParams, forces: AeroForces, accel_mps2: float) -> float:
    """Eqs. (1) and (4) solved for mu: the friction coefficient that gives the aircraft deceleration
    dV/dt. With D = T_0 - F_x - F_s - m dV/dt = mu*n*N_1 and n*N_1 = M/(a + b + mu h_c) (eq. 1),
    mu = D (a + b) / (M - D h_c)."""
    moment = gear_moment_nm(ac, forces)
    braking_n = forces.thrust_n - forces.drag_n - forces.chute_n - ac.mass_kg * accel_mps2
    return braking_n * (ac.main_gear_arm_m + ac.nose_gear_arm_m) / (moment - braking_n * ac.cg_height_m)


def nose_gear_load_n(ac: AircraftParams, forces: AeroForces, main_load_n: float) -> float:
    """Eq. (1), second line: N_2 = m*g_a - F_y - n*N_1."""
    return ac.mass_kg * ac.gravity_mps2 - forces.lift_n - main_load_n


def aircraft_accel_mps2(ac: AircraftParams, forces: AeroForces, mu: float, main_load_n: float) -> float:
    """Eq. (4): dV/dt = (T_0 - F_x - F_s)/m - mu*(n*N_1)/m."""
    return (forces.thrust_n - forces.drag_n - forces.chute_n - mu * main_load_n) / ac.mass_kg


def wheel_accel_radps2(wheel: WheelParams, wheel_speed_radps: float, wheel_load_n: float, mu: float,
                       brake_torque_nm: float) -> float:
    """Eq. (5), one main wheel: I dw/dt = -B w + N_1 R_g mu - T_b."""
    return (-wheel.viscous_drag_nms_per_rad * wheel_speed_radps
            + wheel_load_n * wheel.radius_m * mu - brake_torque_nm) / wheel.inertia_kgm2


def slip_ratio(aircraft_speed_mps: float, wheel_ground_speed_mps: float) -> float:
    """Eq. (6): lambda = (V - R_g w)/V, clamped to [0, 1] (and 0 at standstill)."""
    if aircraft_speed_mps <= 0.0:
        return 0.0
    s = (aircraft_speed_mps - wheel_ground_speed_mps) / aircraft_speed_mps
    return 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
