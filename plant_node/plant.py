"""The landing plant: the aircraft on its braked main wheels, explicit Euler at `plant.dt_s`.

`Plant.advance(torque_nm, n_steps)` is the hot loop of the whole rig (885k steps per paper
landing). An aircraft whose wheels are identical, mirror-placed on the two gears, on a runway alike
under both gears, without crosswind, on the centreline and braked alike stays symmetric for ever:
its wheels turn alike and y = psi = 0. Such a landing is integrated as the paper writes it, one
wheel standing for all (eqs. (2), (1), (4), (5), (6), (7) inlined with precomputed constants; the
named functions in `dynamics.py` are the reference it is tested against, `derivatives`). Any other
landing is integrated wheel by wheel with the aircraft's lateral and yaw motion (gear.py,
lateral.py); for a symmetric one that integrator gives the same numbers to the last bit
(tests/test_aircraft.py), so the shortcut is exact, not a model. Brake heat (brake_heat.py) is kept
per brake on both paths.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass
from typing import Callable, Protocol, Sequence

from . import dynamics, gear, lateral
from .brake_heat import heat_sink_temperature_c
from .friction import BurckhardtFriction, FrictionCurve, PaperFriction, Runway, TableFriction
from .gear import WheelPlace, is_mirror_symmetric, wheel_places
from .params import (
    AeroParams,
    AircraftParams,
    BrakeParams,
    InitialParams,
    PlantParams,
    RunwayParams,
    SteeringParams,
    TireParams,
    WheelParams,
    WindParams,
)
from .thrust import ThrustSchedule, takeoff_aero


@dataclass
class PlantState:
    """The one-wheel state: the symmetric landing's, and what the plant reports of any landing (the
    aircraft's longitudinal speed, the slowest wheel, the CG's distance along the runway)."""
    time_s: float
    aircraft_speed_mps: float
    wheel_speed_radps: float
    distance_m: float
    stopped: bool = False


@dataclass
class BodyState:
    """The aircraft in the runway plane beyond the paper's x and V (0 while it is symmetric)."""
    lateral_offset_m: float = 0.0       # y, right of the centreline
    heading_rad: float = 0.0            # psi, nose right
    lateral_speed_mps: float = 0.0      # v, body axes
    yaw_rate_radps: float = 0.0         # r
    lateral_accel_mps2: float = 0.0     # a_y of the last step: the next step's load transfer
    steer_rad: float = 0.0              # the nose wheel's angle
    nose_load_n: float = 0.0


# What the in-process trace records of the aircraft on its gear (Plant.gear_row): the body, then per
# braked main wheel (numbered 1.., left outboard to right outboard) these.
BODY_FIELDS = ("y_m", "heading_rad", "yaw_rate_radps", "lateral_speed_mps", "steer_rad")
WHEEL_FIELDS = ("ground_speed_mps", "slip", "mu", "load_n", "lambda_star", "torque_nm", "brake_temp_c",
                "brake_energy_j", "mu_star")


@dataclass(frozen=True)
class WheelOutputs:
    """One braked main wheel at a frame instant."""
    number: int
    gear: str
    wheel_speed_radps: float
    wheel_ground_speed_mps: float
    slip: float
    mu: float
    load_n: float
    lambda_star: float
    torque_nm: float
    brake_energy_j: float
    brake_temp_c: float
    brakes_hot: bool


@dataclass(frozen=True)
class PlantOutputs:
    """What the plant reports at a frame instant: the sensors and the diagnostics."""
    time_s: float
    aircraft_speed_mps: float
    wheel_speed_radps: float
    wheel_ground_speed_mps: float
    slip: float
    mu: float
    distance_m: float
    stopped: bool
    weight_on_wheels: bool = True       # false in the air (plant.touchdown)


@dataclass(frozen=True)
class EulerConstants:
    """The integrator's constants: eqs. (1), (2), (4), (5) with their products taken once and the
    aero and thrust terms as polynomials in V, so that one step is few operations:
        n N_1           = (load0 + V (load1 + V load2)) / (ab + mu hc)           eqs. (1), (2)
        V + dt dV/dt    = V + (force0 + V (force1 + V force2) - mu n N_1) dt_per_m      eq. (4)
        w + dt dw/dt    = w wheel_keep + mu n N_1 wheel_mu - T_b wheel_torque           eq. (5)
    Plain arithmetic, so the vectorised engine takes it with arrays for fields, and its steps equal
    the scalar plant's bit for bit (tests/test_engine.py)."""
    load0: float
    load1: float
    load2: float
    ab: float
    hc: float
    force0: float
    force1: float
    force2: float
    dt_per_m: float
    wheel_keep: float
    wheel_mu: float
    wheel_torque: float
    radius_m: float


def euler_constants(ac: AircraftParams, aero: AeroParams, wheel: WheelParams, dt_s: float) -> EulerConstants:
    cs = aero.chute_drag_coeff * aero.chute_area_m2              # C_sx S_sx
    half_rho = 0.5 * aero.air_density_kgpm3
    ht, kt, t0 = ac.engine_arm_m, aero.engine_speed_coeff_n_per_mps, aero.engine_idle_thrust_n
    inv_i = 1.0 / wheel.inertia_kgm2
    return EulerConstants(
        load0=ac.mass_kg * ac.gravity_mps2 * ac.nose_gear_arm_m - t0 * ht,        # m g b - T_0 h_t
        load1=-kt * ht,
        load2=half_rho * (cs * ac.chute_arm_m - aero.lift_coeff * aero.lift_area_m2 * ac.nose_gear_arm_m),
        ab=ac.main_gear_arm_m + ac.nose_gear_arm_m, hc=ac.cg_height_m,
        force0=t0, force1=kt, force2=-half_rho * (aero.drag_coeff * aero.drag_area_m2 + cs),
        dt_per_m=dt_s / ac.mass_kg,
        wheel_keep=1.0 - wheel.viscous_drag_nms_per_rad * inv_i * dt_s,
        wheel_mu=wheel.radius_m / ac.main_wheel_count * inv_i * dt_s, wheel_torque=inv_i * dt_s,
        radius_m=wheel.radius_m)


def asymmetry(places: tuple[WheelPlace, ...], plant: PlantParams, runway: RunwayParams | None, wind: WindParams,
              initial: InitialParams) -> str | None:
    """The key that makes a landing other than symmetric (None: symmetric, one wheel stands for all)."""
    if not is_mirror_symmetric(places) or any(p.tire is not None or p.mu_scale != 1.0 for p in places):
        return "aircraft.wheels"
    if runway is not None and runway.sided:
        return "runway.segments"
    for key, value in (("wind.crosswind_mps", wind.crosswind_mps),
                       ("initial.lateral_offset_m", initial.lateral_offset_m),
                       ("initial.heading_deg", initial.heading_deg)):
        if value != 0.0:
            return key
    return None if plant.symmetric_shortcut else "plant.symmetric_shortcut"


class _Surfaces:
    """A wheel's runway: the two halves' profiles (gear.py's wheel, or the nose wheel), the half and the
    segment it is on."""

    def __init__(self, tire: TireParams, runway: RunwayParams | None, mu_scale: float, half: str):
        self.halves = {h: Runway(tire, runway, h, mu_scale) for h in ("left", "right")}
        self.half = half
        self.index = 0
        self.runway = self.halves[half]

    @property
    def curve(self) -> FrictionCurve:
        return self.runway.curves[self.index]

    def move_to(self, distance_m: float, lateral_m: float, one_step: bool = False) -> bool:
        """On to the surface under the wheel at (distance, offset right of the centreline); True if it
        changed. `one_step`: along the same half, one segment on at most (as the one-wheel loop does,
        a step at a time)."""
        half = "left" if lateral_m < 0.0 else "right"
        if one_step and half == self.half:
            index = min(self.index + 1, len(self.runway.starts_m) - 1)
        else:
            index = self.halves[half].index_at(distance_m)
        if half == self.half and index == self.index:
            return False
        self.half, self.index, self.runway = half, index, self.halves[half]
        return True


def _curve_constants(curve: FrictionCurve) -> tuple[int, float, float, float]:
    """(kind, three constants) of a curve for the inlined mu: 0 eq. (7), 1 Burckhardt, 2 any other (a
    table: its Pchip called, the one-wheel loop's arithmetic)."""
    if isinstance(curve, PaperFriction):
        return 0, curve._two_mu_ls, curve._ls2, 0.0
    if isinstance(curve, BurckhardtFriction):
        return 1, curve.c1, curve.c2, curve.c3
    return 2, 0.0, 0.0, 0.0


class Plant:
    def __init__(self, aircraft: AircraftParams, aero: AeroParams, wheel: WheelParams, tire: TireParams,
                 plant: PlantParams, initial: InitialParams, friction: FrictionCurve | None = None,
                 runway: RunwayParams | None = None, steering: SteeringParams | None = None,
                 wind: WindParams | None = None, brakes: BrakeParams | None = None):
        self.aircraft, self.aero, self.wheel, self.params = aircraft, aero, wheel, plant
        self.steering = steering or SteeringParams()
        self.wind = wind or WindParams()
        self.brakes = brakes or BrakeParams()
        self.runway_params = runway
        self.runway = Runway(tire, runway)
        if friction is not None:                # one given curve all the way (tests)
            self.runway.curves[:] = [friction]
            del self.runway.starts_m[1:]
        self.segment = 0                         # the runway segment under the (reported) wheel
        self.friction = self.runway.curves[0]
        # A rejected take-off (plant.rto): take-off thrust until the schedule idles it (thrust.py).
        self.idle_aero = aero
        self.thrust = ThrustSchedule(plant.rto) if plant.rto.reject_speed_mps is not None else None
        if self.thrust is not None:
            self.aero = takeoff_aero(aero, plant.rto.takeoff_thrust_n)
        self.constants = euler_constants(aircraft, self.aero, wheel, plant.dt_s)
        self.state = PlantState(0.0, initial.aircraft_speed_mps,
                                initial.wheel_ground_speed_mps / wheel.radius_m, 0.0)
        self.places: tuple[WheelPlace, ...] = wheel_places(aircraft, wheel)
        self.air_steps_left = plant.touchdown.steps(plant.dt_s)     # the touchdown phase's, in the air
        self.body = BodyState(initial.lateral_offset_m, math.radians(initial.heading_deg))
        self._tire, self._given_friction = tire, friction
        self.symmetric = asymmetry(self.places, plant, runway, self.wind, initial) is None
        count = len(self.places)
        start_c = self.brakes.initial_c if self.brakes.initial_c is not None else self.brakes.ambient_c
        self.brake_energy_j = [0.0] * count
        self.brake_temp_c = [start_c] * count
        self.torques_nm = [0.0] * count
        self.wheel_speeds_radps: list[float] = []     # the W wheels' speeds, once not symmetric
        self.surfaces: list[_Surfaces] = []
        if not self.symmetric:
            self._expand()

    # -- reference model, built from the named equations -------------------------------------
    def derivatives(self, speed_mps: float, wheel_radps: float, torque_nm: float) -> tuple[float, float, float]:
        """(dV/dt, dw/dt, lambda) at a state, from dynamics.py; the integrator must agree."""
        slip = dynamics.slip_ratio(speed_mps, self.wheel.radius_m * wheel_radps)
        mu = self.friction.mu(slip)
        forces = dynamics.aero_forces(self.aero, speed_mps)
        load = dynamics.main_gear_load_n(self.aircraft, forces, mu)
        dv = dynamics.aircraft_accel_mps2(self.aircraft, forces, mu, load)
        dw = dynamics.wheel_accel_radps2(self.wheel, wheel_radps, load / self.aircraft.main_wheel_count,
                                         mu, torque_nm)
        return dv, dw, slip

    def wheel_forces(self) -> dict:
        """Every force and rate of the W-wheel model at the present state, from the named equations
        (gear.py, lateral.py, dynamics.py): what the integrator inlines, and what the per-wheel outputs
        report. Keys: slip, mu, load_n, side_n (per wheel), main_load_n, nose_load_n, nose_side_n,
        steer_rad, force_x_n, force_y_n, moment_z_nm, and the derivatives du, dv, dr, dw (per wheel)."""
        ac, s, b = self.aircraft, self.state, self.body
        u, psi, vl, r = s.aircraft_speed_mps, b.heading_rad, b.lateral_speed_mps, b.yaw_rate_radps
        speeds = self.wheel_speeds_radps or [s.wheel_speed_radps] * len(self.places)
        curves = [sf.curve for sf in self.surfaces] if self.surfaces else [self.friction] * len(self.places)
        radius = self.wheel.radius_m
        slips = [dynamics.slip_ratio(u - r * p.y_m, radius * w) for p, w in zip(self.places, speeds)]
        mus = [c.mu(lam) for c, lam in zip(curves, slips)]
        forces = dynamics.aero_forces(self.aero, u)
        transfer = gear.lateral_load_transfer_n(ac.mass_kg, b.lateral_accel_mps2, ac.cg_height_m, ac.main_gear_track_m)
        counts = {g: sum(p.gear == g for p in self.places) for g in ("left", "right")}
        deltas = [(transfer if p.gear == "left" else -transfer) / counts[p.gear] for p in self.places]
        mean_mu = sum(p.static_share * mu for p, mu in zip(self.places, mus))
        main = gear.main_gear_load_wheels_n(dynamics.gear_moment_nm(ac, forces),
                                            ac.main_gear_arm_m + ac.nose_gear_arm_m, ac.cg_height_m, mean_mu,
                                            sum(mu * d for mu, d in zip(mus, deltas)))
        loads = [gear.wheel_load_n(p.static_share, main, d) for p, d in zip(self.places, deltas)]
        side = []
        for p, c, lam, mu, n in zip(self.places, curves, slips, mus, loads):
            alpha = lateral.slip_angle_rad(vl + r * p.x_m, u - r * p.y_m)
            limit = lateral.friction_ellipse_limit_n(c.mu_star, n, lateral.braking_utilisation(mu, c.mu_star, lam,
                                                                                                c.lambda_star))
            side.append(lateral.tyre_side_force_n(p.cornering_stiffness_per_rad, n, alpha, limit))
        nose = dynamics.nose_gear_load_n(ac, forces, main)
        st = self.steering
        steer = lateral.pilot_steering_rad(b.lateral_offset_m, psi, r, math.radians(st.lateral_gain_deg_per_m),
                                           st.heading_gain_deg_per_deg, st.yaw_rate_gain_deg_per_deg_s,
                                           math.radians(st.max_angle_deg))
        nose_mu = self._nose.curve.mu_star if self.surfaces else self.friction.mu_star
        nose_side = lateral.tyre_side_force_n(st.nose_cornering_stiffness_per_rad, nose,
                                              lateral.slip_angle_rad(vl + r * ac.nose_gear_arm_m, u) - steer,
                                              nose_mu * nose)
        a = self.aero
        cw_y, cw_n = lateral.crosswind_side_force_and_moment(a.air_density_kgpm3, a.lift_area_m2, a.reference_span_m,
                                                             a.side_force_coeff_per_rad, a.yaw_moment_coeff_per_rad,
                                                             u, vl, psi, self.wind.crosswind_mps)
        rudder = lateral.pilot_rudder_rad(steer, math.radians(st.max_angle_deg), math.radians(st.rudder_max_angle_deg))
        rd_y, rd_n = lateral.rudder_side_force_and_moment(a.air_density_kgpm3, a.lift_area_m2, a.reference_span_m,
                                                          a.rudder_side_force_coeff_per_rad,
                                                          a.rudder_yaw_moment_coeff_per_rad, u, vl, psi,
                                                          self.wind.crosswind_mps, rudder)
        cw_y, cw_n = cw_y + rd_y, cw_n + rd_n
        brake_x = [-mu * n for mu, n in zip(mus, loads)]
        fx = forces.thrust_n - forces.drag_n - forces.chute_n + sum(brake_x) - nose_side * math.sin(steer)
        fy = sum(side) + nose_side * math.cos(steer) + cw_y
        mz = (sum(p.x_m * fs - p.y_m * fb for p, fs, fb in zip(self.places, side, brake_x))
              + ac.nose_gear_arm_m * nose_side * math.cos(steer) + cw_n)
        du, dv, dr = lateral.body_accelerations(ac.mass_kg, ac.yaw_inertia_kgm2, u, vl, r, fx, fy, mz)
        dw = [dynamics.wheel_accel_radps2(self.wheel, w, n, mu, t)
              for w, n, mu, t in zip(speeds, loads, mus, self.torques_nm)]
        return {"slip": slips, "mu": mus, "load_n": loads, "side_n": side, "main_load_n": main, "nose_load_n": nose,
                "nose_side_n": nose_side, "steer_rad": steer, "rudder_rad": rudder, "rudder_moment_nm": rd_n,
                "force_x_n": fx, "force_y_n": fy, "moment_z_nm": mz,
                "du": du, "dv": dv, "dr": dr, "dw": dw}

    def outputs(self) -> PlantOutputs:
        """The one-wheel outputs the nodes carry: the aircraft's (longitudinal) speed and the slowest
        wheel, the one that a single antiskid channel must protect (select-low)."""
        s = self.state
        ground = self.wheel.radius_m * s.wheel_speed_radps
        if self.airborne:       # no tyre on the ground: no slip, no friction
            return PlantOutputs(s.time_s, s.aircraft_speed_mps, s.wheel_speed_radps, ground, 0.0, 0.0,
                                s.distance_m, s.stopped, False)
        slip = dynamics.slip_ratio(s.aircraft_speed_mps, ground)
        return PlantOutputs(s.time_s, s.aircraft_speed_mps, s.wheel_speed_radps, ground, slip,
                            self.friction.mu(slip), s.distance_m, s.stopped)

    @property
    def airborne(self) -> bool:
        """In the touchdown phase's air time (plant.touchdown.air_time_s): not weight on wheels."""
        return self.air_steps_left > 0

    def brake_pedals(self) -> list[float]:
        """The pilot's brake pedal over each wheel, a fraction of full, in number order (its gear's
        pedal: lateral.pilot_brake_pedals, from the present state)."""
        st, b = self.steering, self.body
        wanted = lateral.pilot_wanted_steering_rad(b.lateral_offset_m, b.heading_rad, b.yaw_rate_radps,
                                                   math.radians(st.lateral_gain_deg_per_m), st.heading_gain_deg_per_deg,
                                                   st.yaw_rate_gain_deg_per_deg_s)
        left, right = lateral.pilot_brake_pedals(wanted, math.radians(st.max_angle_deg),
                                                 st.differential_braking_per_deg)
        return [left if p.gear == "left" else right for p in self.places]

    def wheel_speeds(self) -> list[float]:
        """Every braked main wheel's angular speed, in number order: what per-wheel channels measure."""
        if self.symmetric:
            return [self.state.wheel_speed_radps] * len(self.places)
        return list(self.wheel_speeds_radps)

    def wheel_outputs(self) -> tuple[WheelOutputs, ...]:
        """Every braked main wheel at this instant (its load from the named equations)."""
        hot = self.brakes.hot_threshold_c
        if self.symmetric or self.airborne:     # every wheel the reported one, carrying an n-th of eq. (1)'s load
            o = self.outputs()
            forces = dynamics.aero_forces(self.aero, o.aircraft_speed_mps)
            load = 0.0 if self.airborne else dynamics.main_gear_load_n(self.aircraft, forces, o.mu) / len(self.places)
            if not self.symmetric:      # in the air, each its own speed, no slip, no friction, no load
                return tuple(WheelOutputs(p.number, p.gear, w, self.wheel.radius_m * w, 0.0, 0.0, 0.0,
                                          sf.curve.lambda_star, self.torques_nm[i], self.brake_energy_j[i],
                                          self.brake_temp_c[i], self.brake_temp_c[i] > hot)
                             for i, (p, w, sf) in enumerate(zip(self.places, self.wheel_speeds_radps,
                                                                self.surfaces)))
            lam = self.friction.lambda_star
            return tuple(WheelOutputs(p.number, p.gear, o.wheel_speed_radps, o.wheel_ground_speed_mps, o.slip, o.mu,
                                      load, lam, self.torques_nm[i], self.brake_energy_j[i], self.brake_temp_c[i],
                                      self.brake_temp_c[i] > hot)
                         for i, p in enumerate(self.places))
        f = self.wheel_forces()
        return tuple(WheelOutputs(p.number, p.gear, w, self.wheel.radius_m * w, f["slip"][i], f["mu"][i],
                                  f["load_n"][i], sf.curve.lambda_star, self.torques_nm[i], self.brake_energy_j[i],
                                  self.brake_temp_c[i], self.brake_temp_c[i] > hot)
                     for i, (p, w, sf) in enumerate(zip(self.places, self.wheel_speeds_radps, self.surfaces)))

    def gear_row(self) -> list[float]:
        """BODY_FIELDS, then WHEEL_FIELDS of each wheel in number order, at this instant: what the
        in-process trace records every frame (a symmetric aircraft's wheels all the reported one)."""
        b = self.body
        row = [b.lateral_offset_m, b.heading_rad, b.yaw_rate_radps, b.lateral_speed_mps, b.steer_rad]
        if self.symmetric:
            o = self.outputs()
            forces = dynamics.aero_forces(self.aero, o.aircraft_speed_mps)
            load = 0.0 if self.airborne else dynamics.main_gear_load_n(self.aircraft, forces, o.mu) / len(self.places)
            one = [o.wheel_ground_speed_mps, o.slip, o.mu, load, self.friction.lambda_star, self.torques_nm[0],
                   self.brake_temp_c[0], self.brake_energy_j[0], self.friction.mu_star]
            return row + one * len(self.places)
        for w, sf in zip(self.wheel_outputs(), self.surfaces):
            row += (w.wheel_ground_speed_mps, w.slip, w.mu, w.load_n, w.lambda_star, w.torque_nm, w.brake_temp_c,
                    w.brake_energy_j, sf.curve.mu_star)
        return row

    # -- the integrators ---------------------------------------------------------------------
    def advance(self, torque_nm: float | Sequence[float], n_steps: int) -> bool:
        """Integrate n_steps of dt_s with brake torque held (one torque for every brake, or one per
        wheel in number order); True once the aircraft has stopped.

        Braking ends when V drops below stop_speed_mps (the paper turns the ABS off there and the
        aircraft rolls to a stop by itself); the state then freezes at that instant.
        """
        if self.state.stopped:
            return True
        if self.thrust is not None and self.thrust.update(self.state.time_s, self.state.aircraft_speed_mps):
            self.aero = self.idle_aero
            self.constants = euler_constants(self.aircraft, self.aero, self.wheel, self.params.dt_s)
        if isinstance(torque_nm, (int, float)):
            torques = None
            torque = float(torque_nm)
        else:
            torques = [float(t) for t in torque_nm]
            if len(torques) != len(self.places):
                raise ValueError(f"{len(torques)} brake torques for {len(self.places)} braked wheels")
            torque = torques[0]
            if self.symmetric and any(t != torque for t in torques):
                self._expand()          # braked unequally: the wheels part from here on
        air = min(n_steps, self.air_steps_left)
        if air:                 # the touchdown phase: in the air first, then on the ground
            self._advance_airborne(torque, torques, air)
            n_steps -= air
            if not n_steps or self.state.stopped:
                return self.state.stopped
        t0 = self.state.time_s
        if self.symmetric:      # every brake alike: one brake's heat for all
            turned = self._advance_symmetric(torque, n_steps)
            if self.torques_nm[0] != torque:
                self.torques_nm = [torque] * len(self.places)
            energy, temp = self._brake_heat(torque, turned, self.brake_energy_j[0], self.brake_temp_c[0],
                                            self.state.time_s - t0)
            count = len(self.places)
            self.brake_energy_j, self.brake_temp_c = [energy] * count, [temp] * count
        else:
            self.torques_nm = torques if torques is not None else [torque] * len(self.places)
            self._heat(self._advance_wheels(self.torques_nm, n_steps), self.state.time_s - t0)
        return self.state.stopped

    def _advance_airborne(self, torque_nm: float, torques_nm: list[float] | None, n_steps: int) -> None:
        """n_steps of the air phase (plant.touchdown): eq. (4) without the tyres' mu N (aero and thrust
        only), eq. (5) without N R_g mu (viscous drag and the brake), the aircraft flying straight along
        its heading; each brake's heat from its wheel's turning, as on the ground."""
        s, b, k = self.state, self.body, self.constants
        dt, v_stop = self.params.dt_s, self.params.stop_speed_mps
        f0, f1, f2, dtm, keep = k.force0, k.force1, k.force2, k.dt_per_m, k.wheel_keep
        count = len(self.places)
        torques = torques_nm if torques_nm is not None else [torque_nm] * count
        ws = [s.wheel_speed_radps] if self.symmetric else list(self.wheel_speeds_radps)
        tbt = [t * k.wheel_torque for t in (torques[:1] if self.symmetric else torques)]
        turned = [0.0] * len(ws)
        v, x, y, t = s.aircraft_speed_mps, s.distance_m, b.lateral_offset_m, s.time_s
        cp, sp = math.cos(b.heading_rad), math.sin(b.heading_rad)
        t0 = t
        for _ in range(n_steps):
            x += v * cp * dt
            y += v * sp * dt
            v += ((v * f2 + f1) * v + f0) * dtm                         # dt dV/dt, eq. (4) with mu N = 0
            for j, w in enumerate(ws):
                turned[j] += w
                w = w * keep - tbt[j]                                  # w + dt dw/dt, eq. (5) with N = 0
                ws[j] = w if w > 0.0 else 0.0
            t += dt
            self.air_steps_left -= 1
            if v < v_stop:
                s.stopped = True
                break
        s.aircraft_speed_mps, s.distance_m, s.time_s, b.lateral_offset_m = v, x, t, y
        if self.symmetric:
            while x >= self.runway.next_start_m(self.segment):     # flown over: touch down on the surface below
                self.segment += 1
            self.friction = self.runway.curves[self.segment]
            s.wheel_speed_radps = ws[0]
            self.torques_nm = [torque_nm] * count
            energy, temp = self._brake_heat(torque_nm, turned[0], self.brake_energy_j[0], self.brake_temp_c[0],
                                            t - t0)
            self.brake_energy_j, self.brake_temp_c = [energy] * count, [temp] * count
        else:
            self.wheel_speeds_radps = ws
            self.torques_nm = torques
            self._heat(turned, t - t0)
            touch_x = -self.aircraft.main_gear_arm_m
            for p, sf in zip(self.places, self.surfaces):         # the surface under each wheel, as _expand
                sf.move_to(*lateral.point_on_runway_m(x, y, b.heading_rad, p.x_m, p.y_m, touch_x))
            self._nose.move_to(*lateral.point_on_runway_m(x, y, b.heading_rad, self.aircraft.nose_gear_arm_m, 0.0,
                                                          touch_x))
            self._report()

    def _heat(self, turned: list[float], duration_s: float) -> None:
        """Each brake's energy and heat-sink temperature after a frame."""
        for i, (torque, angle) in enumerate(zip(self.torques_nm, turned)):
            self.brake_energy_j[i], self.brake_temp_c[i] = self._brake_heat(
                torque, angle, self.brake_energy_j[i], self.brake_temp_c[i], duration_s)

    def _brake_heat(self, torque_nm: float, turned: float, energy_j: float, temp_c: float,
                    duration_s: float) -> tuple[float, float]:
        """One brake's (energy, temperature) after a frame: its torque's work T_b sum(w) dt over the
        wheel's turning, spread over the frame for the heat sink."""
        br = self.brakes
        energy = torque_nm * turned * self.params.dt_s
        temp = heat_sink_temperature_c(temp_c, br.ambient_c, energy, duration_s, br.heat_sink_mass_kg,
                                       br.specific_heat_j_per_kg_k, br.cooling_w_per_k)
        return energy_j + energy, temp

    def _advance_symmetric(self, torque_nm: float, n_steps: int) -> float:
        """The paper's one-wheel Euler loop; returns sum(w) over the steps, for the brake heat."""
        s = self.state
        dt = self.params.dt_s
        v_stop = self.params.stop_speed_mps
        k = self.constants
        l0, l1, l2, ab, hc, f0, f1, f2 = k.load0, k.load1, k.load2, k.ab, k.hc, k.force0, k.force1, k.force2
        dtm, keep, wmu, r = k.dt_per_m, k.wheel_keep, k.wheel_mu, k.radius_m
        tbt = torque_nm * k.wheel_torque
        v, w, x, t = s.aircraft_speed_mps, s.wheel_speed_radps, s.distance_m, s.time_s
        turned = 0.0
        exp = math.exp
        left = n_steps
        while left > 0:     # one pass per runway segment crossed
            fr = self.friction
            paper = isinstance(fr, PaperFriction)
            two_mu_ls, ls2 = (fr._two_mu_ls, fr._ls2) if isinstance(fr, PaperFriction) else (0.0, 0.0)
            burckhardt = isinstance(fr, BurckhardtFriction)
            c1, c2, c3 = (fr.c1, fr.c2, fr.c3) if isinstance(fr, BurckhardtFriction) else (0.0, 0.0, 0.0)
            table = isinstance(fr, TableFriction)
            breaks, pieces = (fr.breaks, fr.pieces) if isinstance(fr, TableFriction) else ([], [])
            # the table's piece under the slip, [lo, hi): looked up only when the slip leaves it
            lo = hi = 0.0
            b = a0 = a1 = a2 = a3 = 0.0
            last = len(breaks)
            mu_of = fr.mu
            x_next = self.runway.next_start_m(self.segment)
            crossed = False
            for i in range(left):
                lam = (v - r * w) / v
                if lam < 0.0:
                    lam = 0.0
                elif lam > 1.0:
                    lam = 1.0
                if paper:
                    mu = two_mu_ls * lam / (ls2 + lam * lam)
                elif burckhardt:
                    mu = c1 * (1.0 - exp(-c2 * lam)) - c3 * lam
                elif table:     # plant_node/pchip.py's Pchip.__call__, its piece kept
                    if not lo <= lam < hi:
                        j = bisect_right(breaks, lam)
                        b, a0, a1, a2, a3 = pieces[j]
                        lo = breaks[j - 1] if j else -math.inf
                        hi = breaks[j] if j < last else math.inf
                    tl = lam - b
                    mu = a0 + tl * (a1 + tl * (a2 + tl * a3))
                else:
                    mu = mu_of(lam)
                ml = mu * (((v * l2 + l1) * v + l0) / (mu * hc + ab))  # mu n N_1, eqs. (1), (2)
                dv_dt = (((v * f2 + f1) * v + f0) - ml) * dtm           # dt dV/dt, eq. (4)
                x += v * dt
                v += dv_dt
                turned += w
                w = w * keep + ml * wmu - tbt                          # w + dt dw/dt, eq. (5)
                if w < 0.0:   # the wheel cannot spin backwards: a locked wheel stays locked
                    w = 0.0
                t += dt
                if v < v_stop:
                    s.stopped = True
                    break
                if x >= x_next:     # onto the next surface from the next step on
                    crossed = True
                    break
            if not crossed:
                break
            left -= i + 1
            self.segment += 1
            self.friction = self.runway.curves[self.segment]
        s.aircraft_speed_mps, s.wheel_speed_radps, s.distance_m, s.time_s = v, w, x, t
        return turned

    def _expand(self) -> None:
        """From here on every wheel has its own state and surface (they start alike)."""
        self.symmetric = False
        s, b = self.state, self.body
        self.wheel_speeds_radps = [s.wheel_speed_radps] * len(self.places)
        touch_x = -self.aircraft.main_gear_arm_m
        self.surfaces = []
        for p in self.places:
            sf = _Surfaces(p.tire or self._tire, self.runway_params, p.mu_scale, p.gear)
            if self._given_friction is not None:
                for half in sf.halves.values():
                    half.curves[:] = [self._given_friction]
                    del half.starts_m[1:]
            sf.move_to(*lateral.point_on_runway_m(s.distance_m, b.lateral_offset_m, b.heading_rad, p.x_m, p.y_m,
                                                  touch_x))
            self.surfaces.append(sf)
        self._nose = _Surfaces(self._tire, self.runway_params, 1.0, "right")
        self._nose.move_to(*lateral.point_on_runway_m(s.distance_m, b.lateral_offset_m, b.heading_rad,
                                              self.aircraft.nose_gear_arm_m, 0.0, touch_x))
        self._report()

    def _report(self) -> None:
        """The one-wheel state and curve: the slowest wheel's."""
        speeds = self.wheel_speeds_radps
        j = min(range(len(speeds)), key=speeds.__getitem__)
        self.state.wheel_speed_radps = speeds[j]
        self.friction = self.surfaces[j].curve
        self.segment = self.surfaces[j].index

    def _advance_wheels(self, torques_nm: list[float], n_steps: int) -> list[float]:
        """W wheels, lateral and yaw motion: wheel_forces()' equations inlined, in the same order of
        operations as the one-wheel loop where they coincide (so that a symmetric aircraft's numbers are
        that loop's to the last bit: pairs of equal wheels summed, zeros added). Returns each wheel's
        sum(w) over the steps, for the brake heat."""
        s, b, ac = self.state, self.body, self.aircraft
        dt = self.params.dt_s
        v_stop = self.params.stop_speed_mps
        k = self.constants
        l0, l1, l2, ab, hc, f0, f1, f2 = k.load0, k.load1, k.load2, k.ab, k.hc, k.force0, k.force1, k.force2
        dtm, keep, radius = k.dt_per_m, k.wheel_keep, k.radius_m
        kw = radius * (1.0 / self.wheel.inertia_kgm2) * dt       # wheel_mu's R/I dt before the 1/n: the same bits
        places = self.places
        n = len(places)
        rng = range(n)
        xs = [p.x_m for p in places]
        ys = [p.y_m for p in places]
        shares = [p.static_share for p in places]
        corner = [p.cornering_stiffness_per_rad for p in places]
        left_j = [j for j in rng if places[j].gear == "left"]
        right_j = [j for j in rng if places[j].gear == "right"]
        # the lateral load transfer's share per wheel: + on the left gear, - on the right
        split = [(1.0 / len(left_j)) if places[j].gear == "left" else (-1.0 / len(right_j)) for j in rng]
        tbt = [t * k.wheel_torque for t in torques_nm]
        mass, iz, track = ac.mass_kg, ac.yaw_inertia_kgm2, ac.main_gear_track_m
        nose_x, touch_x = ac.nose_gear_arm_m, -ac.main_gear_arm_m
        weight = mass * ac.gravity_mps2
        lift_k = 0.5 * self.aero.air_density_kgpm3 * self.aero.lift_coeff * self.aero.lift_area_m2
        st = self.steering
        ky, kpsi = math.radians(st.lateral_gain_deg_per_m), st.heading_gain_deg_per_deg
        kr = st.yaw_rate_gain_deg_per_deg_s
        steer_max = math.radians(st.max_angle_deg)
        c_nose = st.nose_cornering_stiffness_per_rad
        rudder_per_steer = math.radians(st.rudder_max_angle_deg) / steer_max if steer_max > 0.0 else 0.0
        a = self.aero
        # lateral.rudder_side_force_and_moment's -q S C_Y_dr and -q S b C_n_dr, per q S and rudder radian
        cy_r, cn_r = -a.rudder_side_force_coeff_per_rad, -a.rudder_yaw_moment_coeff_per_rad * a.reference_span_m
        wind = self.wind.crosswind_mps
        half_rho_s = 0.5 * a.air_density_kgpm3 * a.lift_area_m2
        cy, cn_b = a.side_force_coeff_per_rad, a.yaw_moment_coeff_per_rad * a.reference_span_m
        atan2, sqrt, cos, sin, exp = math.atan2, math.sqrt, math.cos, math.sin, math.exp
        surfaces, nose_sf = self.surfaces, self._nose
        # each wheel's curve, flat: kind (0 eq. (7), 1 Burckhardt, 2 other), constants, mu*, lambda*, next start
        kind, c1, c2, c3 = [0] * n, [0.0] * n, [0.0] * n, [0.0] * n
        mu_of: list[Callable[[float], float]] = [c.curve.mu for c in surfaces]
        mstar, lstar, nxt = [0.0] * n, [0.0] * n, [0.0] * n

        slip_rows: list[list[tuple]] = []
        force_rows: list[list[tuple]] = []
        neg_corner = [-c for c in corner]

        def take_curve(j: int) -> None:
            sf = surfaces[j]
            c = sf.curve
            kind[j], c1[j], c2[j], c3[j] = _curve_constants(c)
            mu_of[j], mstar[j], lstar[j] = c.mu, c.mu_star, c.lambda_star
            nxt[j] = sf.runway.next_start_m(sf.index)

        def take_rows() -> None:
            """Each gear's wheels with their constants, one tuple per wheel for the steps' loops."""
            slip_rows[:] = [[(j, ys[j], shares[j], kind[j], c1[j], c2[j], c3[j], mu_of[j]) for j in half_j]
                            for half_j in gears]
            force_rows[:] = [[(j, xs[j], ys[j], shares[j], split[j], mstar[j], lstar[j], neg_corner[j], tbt[j])
                              for j in half_j] for half_j in gears]
        gears = (left_j, right_j)
        for j in rng:
            take_curve(j)
        take_rows()
        nose_mu_star = nose_sf.curve.mu_star
        nose_next = nose_sf.runway.next_start_m(nose_sf.index)
        ws = list(self.wheel_speeds_radps)
        turned = [0.0] * n
        lam = [0.0] * n
        mu = [0.0] * n
        u, x, t = s.aircraft_speed_mps, s.distance_m, s.time_s
        y, psi, vl, r = b.lateral_offset_m, b.heading_rad, b.lateral_speed_mps, b.yaw_rate_radps
        ay = b.lateral_accel_mps2
        steer = b.steer_rad
        nose_load = b.nose_load_n
        cp, sp = cos(psi), sin(psi)
        lefts = [sf.half == "left" for sf in surfaces]
        # Whether a wheel can reach another surface within this call: a point of the aircraft moves along
        # or across the runway by less than twice (|u| + |v|) times the span of the steps plus its arm times
        # the heading's change, (|r| + 1 rad/s) times it (the engine's bound, campaign/engine.py). If none
        # can, the per-step look is skipped: it would find nothing.
        span_s = n_steps * dt
        arm_m = max([abs(a) + abs(c) for a, c in zip(xs, ys)] + [abs(nose_x)])
        reach = 2.0 * (abs(u) + abs(vl)) * span_s + arm_m * (abs(r) + 1.0) * span_s
        # (the nose wheel apart: it runs on the centreline, near a split runway's line all the way)
        near = False
        for j in rng:
            dj = x + (xs[j] * (cp - 1.0) - ys[j] * sp)
            ej = y + xs[j] * sp + ys[j] * cp
            near = near or nxt[j] - dj <= reach or abs(ej) <= reach
        near_n = nose_next - (x + (nose_x * cp - touch_x)) <= reach or abs(y + nose_x * sp) <= reach
        for _ in range(n_steps):
            load_num = (u * l2 + l1) * u + l0                          # M of eq. (1), eq. (2)
            mean_mu = 0.0
            for rows in slip_rows:                                      # gear by gear: equal pairs sum exactly
                part = 0.0
                for j, yj, sh, kj, a1, a2, a3, mu_j in rows:
                    uj = u - r * yj
                    lj = (uj - radius * ws[j]) / uj                    # eq. (6)
                    if lj < 0.0:
                        lj = 0.0
                    elif lj > 1.0:
                        lj = 1.0
                    if kj == 0:
                        mj = a1 * lj / (a2 + lj * lj)                  # eq. (7)
                    elif kj == 1:
                        mj = a1 * (1.0 - exp(-a2 * lj)) - a3 * lj
                    else:
                        mj = mu_j(lj)
                    lam[j] = lj
                    mu[j] = mj
                    part += sh * mj
                mean_mu += part
            transfer = mass * ay * hc / track                          # gear.lateral_load_transfer_n
            mu_d = 0.0
            for mj, sj in zip(mu, split):
                mu_d += mj * (transfer * sj)
            main = (load_num - hc * mu_d) / (mean_mu * hc + ab)        # gear.main_gear_load_wheels_n
            brake = mean_mu * main + mu_d                              # sum_i mu_i N_i
            side = moment = 0.0
            for rows in force_rows:
                fs_sum = m_sum = 0.0
                for j, xj, yj, sh, sj, ms, ls, nc, tb in rows:
                    nj = sh * main + transfer * sj                     # gear.wheel_load_n
                    if nj < 0.0:
                        nj = 0.0
                    mj = mu[j]
                    fb = mj * nj
                    alpha = atan2(vl + r * xj, u - r * yj)             # lateral.slip_angle_rad
                    util = 1.0 if lam[j] > ls else mj / ms             # lateral.braking_utilisation
                    rest = 1.0 - util * util
                    limit = ms * nj * sqrt(rest) if rest > 0.0 else 0.0
                    fs = nc * nj * alpha                               # lateral.tyre_side_force_n, -C N alpha
                    fs = limit if fs > limit else (-limit if fs < -limit else fs)
                    fs_sum += fs
                    m_sum += xj * fs - yj * -fb                        # x F_y - y F_x, F_x = -mu N
                    w = ws[j]
                    turned[j] += w
                    w = w * keep + fb * kw - tb                        # w + dt dw/dt, eq. (5)
                    ws[j] = w if w > 0.0 else 0.0
                side += fs_sum
                moment += m_sum
            nose_load = weight - lift_k * u * u - main                 # eq. (1), second line
            steer = -(ky * y + kpsi * psi + kr * r)                    # lateral.pilot_steering_rad
            steer = steer_max if steer > steer_max else (-steer_max if steer < -steer_max else steer)
            fn = -c_nose * nose_load * (atan2(vl + r * nose_x, u) - steer)
            lim_n = nose_mu_star * nose_load
            fn = lim_n if fn > lim_n else (-lim_n if fn < -lim_n else fn)
            fn_y, fn_x = fn * cos(steer), -fn * sin(steer)
            rudder = steer * rudder_per_steer                          # lateral.pilot_rudder_rad
            if wind:                                                   # lateral.crosswind_side_force_and_moment
                ua, va = u - wind * sp, vl - wind * cp
                beta = atan2(va, ua)
                qs = half_rho_s * (ua * ua + va * va)
                fy = side + fn_y + (qs * cy * beta + qs * cy_r * rudder)
                mz = moment + nose_x * fn_y + (qs * cn_b * beta + qs * cn_r * rudder)
            else:       # the rudder alone: exactly 0 while the pilot holds no pedal
                qs = half_rho_s * (u * u + vl * vl)                    # lateral.rudder_side_force_and_moment
                fy = side + fn_y + qs * cy_r * rudder
                mz = moment + nose_x * fn_y + qs * cn_r * rudder
            du = (((u * f2 + f1) * u + f0) - brake + fn_x) * dtm       # dt F_x / m, eq. (4)
            x += (u * cp - vl * sp) * dt                               # lateral.runway_velocity_mps
            y += (u * sp + vl * cp) * dt
            psi += r * dt
            u_new = u + du + vl * r * dt                               # lateral.body_accelerations
            vl += fy * dtm - u * r * dt
            r += mz / iz * dt
            ay = fy / mass
            u = u_new
            t += dt
            if u < v_stop:
                s.stopped = True
                break
            cp, sp = cos(psi), sin(psi)
            if near:
                cp1 = cp - 1.0
                for j in rng:       # onto another surface: along the runway, or across the centreline
                    # lateral.point_on_runway_m, a main wheel's x being touch_x: exactly x while psi = 0
                    dj = x + (xs[j] * cp1 - ys[j] * sp)
                    ej = y + xs[j] * sp + ys[j] * cp
                    if dj >= nxt[j] or (ej < 0.0) != lefts[j]:
                        if surfaces[j].move_to(dj, ej, one_step=True):
                            take_curve(j)
                            take_rows()
                            lefts[j] = surfaces[j].half == "left"
            if near_n:
                dn = x + (nose_x * cp - touch_x)
                en = y + nose_x * sp
                if dn >= nose_next or (en < 0.0) != (nose_sf.half == "left"):
                    if nose_sf.move_to(dn, en, one_step=True):
                        nose_mu_star = nose_sf.curve.mu_star
                        nose_next = nose_sf.runway.next_start_m(nose_sf.index)
        s.aircraft_speed_mps, s.distance_m, s.time_s = u, x, t
        b.lateral_offset_m, b.heading_rad, b.lateral_speed_mps, b.yaw_rate_radps = y, psi, vl, r
        b.lateral_accel_mps2, b.steer_rad, b.nose_load_n = ay, steer, nose_load
        self.wheel_speeds_radps = ws
        self._report()
        return turned


class PlantSections(Protocol):
    """The sections of a scenario (abs_hil.config.scenario.Scenario) that make a plant; read-only,
    as the scenario is frozen."""
    @property
    def aircraft(self) -> AircraftParams: ...
    @property
    def aero(self) -> AeroParams: ...
    @property
    def wheel(self) -> WheelParams: ...
    @property
    def tire(self) -> TireParams: ...
    @property
    def plant(self) -> PlantParams: ...
    @property
    def initial(self) -> InitialParams: ...
    @property
    def runway(self) -> RunwayParams: ...
    @property
    def steering(self) -> SteeringParams: ...
    @property
    def wind(self) -> WindParams: ...
    @property
    def brakes(self) -> BrakeParams: ...


def make_plant(scn: PlantSections) -> Plant:
    return Plant(scn.aircraft, scn.aero, scn.wheel, scn.tire, scn.plant, scn.initial, runway=scn.runway,
                 steering=scn.steering, wind=scn.wind, brakes=scn.brakes)
