# A small grid around the paper scenario: touchdown speed, mass and the ABLF gain k.
# abs-hil campaign campaigns/paper-grid.yaml
name: paper-grid
base: paper
n: 1
seed: 1
set:
  actuator.model: ideal
  actuator.ideal_lag_s: 0.0098    # the BLDC's in-band steps, fitted (scripts/actuator_step.py): the paper
                                  # landing 645.9 m against the BLDC's 646.0 m (PBM 907.6 against 904.4 m)
vary:
  initial.aircraft_speed_mps: {grid: [66, 72, 78]}
  initial.wheel_ground_speed_mps: {same: initial.aircraft_speed_mps}
  aircraft.mass_kg: {grid: [13500, 15000, 16500]}
  controller.ablf.k_per_s: {grid: [50, 100, 200]}
