"""The braked main wheels on their two gears: where each sits, its share of the main-gear load, and
the load each carries once braking friction differs from wheel to wheel and the aircraft accelerates
sideways (docs/aircraft.md).

Axes are the aircraft's: x forward, y right, z down, about the CG; the main gears are a (= aircraft.
main_gear_arm_m) behind it, the nose gear b ahead. Wheels are numbered from 1, left outboard to
right outboard as on the A320 and the 737, and `aircraft.wheels[i]` is wheel i + 1.
"""

from __future__ import annotations

from dataclasses import dataclass

from .params import GEARS, AircraftParams, MainWheelSpec, TireParams, WheelParams


@dataclass(frozen=True)
class WheelPlace:
    """One braked main wheel where it is on the aircraft, and what is its own."""
    number: int                 # 1, 2, ... left outboard to right outboard (the list order)
    gear: str                   # left or right
    x_m: float                  # forward of the CG (the main gears: -a)
    y_m: float                  # right of the CG
    static_share: float         # of the main-gear load: half the gear's, split evenly between its wheels
    cornering_stiffness_per_rad: float
    tire: TireParams | None     # this wheel's curve where no segment applies (None: the scenario's tire)
    mu_scale: float


def gear_wheel_offsets_m(count: int, spacing_m: float) -> list[float]:
    """Lateral offsets from a gear's centreline, positive outboard, of `count` wheels `spacing_m` apart
    and centred on it, outboard first: 2 wheels at 0.6 m -> [0.3, -0.3]."""
    return [(0.5 * (count - 1) - i) * spacing_m for i in range(count)]


def wheel_places(aircraft: AircraftParams, wheel: WheelParams) -> tuple[WheelPlace, ...]:
    """Every braked main wheel of `aircraft`, in number order. Without `aircraft.wheels`, main_wheel_count
    identical wheels, half on each gear."""
    specs = aircraft.wheels or tuple(MainWheelSpec(gear=g) for g in GEARS
                                     for _ in range(aircraft.main_wheel_count // 2))
    on_gear = {g: [i for i, s in enumerate(specs) if s.gear == g] for g in GEARS}
    evenly: dict[int, float] = {}
    for g in GEARS:     # numbered left to right: the left gear's outboard first, the right gear's inboard first
        offsets = gear_wheel_offsets_m(len(on_gear[g]), aircraft.wheel_spacing_m)
        evenly.update(zip(on_gear[g], offsets if g == "left" else offsets[::-1]))
    half_track = 0.5 * aircraft.main_gear_track_m
    places = []
    for i, spec in enumerate(specs):
        outboard = spec.offset_m if spec.offset_m is not None else evenly[i]
        # mirror images: the left wheel's y is exactly the negated right one's
        y = -(half_track + outboard) if spec.gear == "left" else half_track + outboard
        places.append(WheelPlace(
            number=i + 1, gear=spec.gear, x_m=-aircraft.main_gear_arm_m, y_m=y,
            static_share=0.5 / len(on_gear[spec.gear]),
            cornering_stiffness_per_rad=(spec.cornering_stiffness_per_rad if spec.cornering_stiffness_per_rad
                                         is not None else wheel.cornering_stiffness_per_rad),
            tire=spec.tire, mu_scale=spec.mu_scale))
    return tuple(places)


def is_mirror_symmetric(places: tuple[WheelPlace, ...]) -> bool:
    """Every wheel has an identical twin at its mirror image across the centreline (so that identical
    wheels on a uniform runway make no yaw moment and no side force)."""
    def key(p: WheelPlace, y: float) -> tuple:
        return (p.x_m, y, p.static_share, p.cornering_stiffness_per_rad, p.tire, p.mu_scale)
    return sorted(key(p, p.y_m) for p in places) == sorted(key(p, -p.y_m) for p in places)


def lateral_load_transfer_n(mass_kg: float, lateral_accel_mps2: float, cg_height_m: float, track_m: float) -> float:
    """Load moved onto the left gear (off the right) by a lateral acceleration a_y (positive to the
    right): the roll moment m a_y h_c of the CG above the ground, reacted by the two main gears a track
    t apart (the nose gear, on the centreline, takes none): N_L - N_R = 2 m a_y h_c / t, so each gear
    moves m a_y h_c / t."""
    return mass_kg * lateral_accel_mps2 * cg_height_m / track_m


def main_gear_load_wheels_n(moment_nm: float, arms_m: float, cg_height_m: float, mean_mu: float,
                            transfer_mu_n: float) -> float:
    """Eq. (1) with a friction coefficient per wheel: the TOTAL main-gear load N_m from the pitch
    balance N_m (a + b) + h_c sum_i mu_i N_i = M, with wheel loads N_i = s_i N_m + d_i (static shares
    s_i, lateral transfer d_i): N_m = (M - h_c sum_i mu_i d_i) / (a + b + h_c sum_i s_i mu_i).
    `mean_mu` is sum_i s_i mu_i, `transfer_mu_n` is sum_i mu_i d_i. With equal wheels and no transfer it
    is eq. (1) itself."""
    return (moment_nm - cg_height_m * transfer_mu_n) / (mean_mu * cg_height_m + arms_m)


def wheel_load_n(static_share: float, main_load_n: float, transfer_n: float) -> float:
    """One wheel's load N_i = s_i N_m + d_i, never below 0 (a wheel lifted off carries nothing)."""
    n = static_share * main_load_n + transfer_n
    return n if n > 0.0 else 0.0
