"""The controller's slip dynamics, eq. (9)-(10): d(lambda)/dt = f(x) + g(x)*T_b.

Computed from the measured aircraft and wheel speeds with the controller's own model copy,
using the same named equations as the plant (the model copy may differ in its values).
"""

from __future__ import annotations

from plant_node import dynamics
from plant_node.friction import make_friction

from .params import ControllerModel


class SlipModel:
    def __init__(self, model: ControllerModel):
        self.model = model
        self.friction = make_friction(model.tire)

    def g(self, speed_mps: float) -> float:
        """g(x) = R_g / (V I) > 0 for V > 0."""
        w = self.model.wheel
        return w.radius_m / (speed_mps * w.inertia_kgm2)

    def f(self, speed_mps: float, wheel_radps: float) -> float:
        """f(x) of eq. (10) with N_1 per wheel and the clamped slip of eq. (6)."""
        m = self.model
        slip = dynamics.slip_ratio(speed_mps, m.wheel.radius_m * wheel_radps)
        mu = self.friction.mu(slip)
        forces = dynamics.aero_forces(m.aero, speed_mps)
        load = dynamics.main_gear_load_n(m.aircraft, forces, mu)
        dv = dynamics.aircraft_accel_mps2(m.aircraft, forces, mu, load)
        wheel_torque = (-m.wheel.viscous_drag_nms_per_rad * wheel_radps
                        + load / m.aircraft.main_wheel_count * m.wheel.radius_m * mu)
        return (1.0 - slip) / speed_mps * dv - self.g(speed_mps) * wheel_torque
