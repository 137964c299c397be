# ABLF and PBM over touchdown speed, mass, runway friction, model mismatch, wheel-speed noise and
# latency: 1,000 variants, each landed with both laws in the vectorised engine (the ideal actuator with
# the BLDC's fitted lag: the engine does not model the BLDC).
#   abs-hil campaign campaigns/robustness.yaml
name: robustness
base: paper
n: 1000
seed: 2026
set:
  actuator.model: ideal
  actuator.ideal_lag_s: 0.0098    # the BLDC's in-band steps, fitted (scripts/actuator_step.py): the paper
                                  # landing 645.9 m against the BLDC's 646.0 m (PBM 907.6 against 904.4 m)
  plant.max_time_s: 60.0          # a landing that has not stopped by then counts as not stopped
  controller.ablf.k_a: 0.4        # the barrier's lower side must exceed every lambda* the law targets (up to 0.345)
vary:
  controller.type: {grid: [ablf, pbm]}
  initial.aircraft_speed_mps: {uniform: [50, 80]}
  initial.wheel_ground_speed_mps: {same: initial.aircraft_speed_mps}
  aircraft.mass_kg: {uniform: [12000, 18000]}
  tire.mu_star: {uniform: [0.3, 0.8]}
  tire.lambda_star: {uniform: [0.1, 0.3]}
  # model mismatch: the controller's own curve, off the runway's by up to 15 %
  controller.model.tire.mu_star: {relative: [tire.mu_star, 0.85, 1.15]}
  controller.model.tire.lambda_star: {relative: [tire.lambda_star, 0.85, 1.15]}
  # the controller's sensors: wheel-speed noise (its own stream per draw, the same for both laws)
  # and 0-3 control periods of latency
  controller.sensors.wheel_speed_noise_sd_radps: {uniform: [0.0, 0.3]}
  controller.sensors.noise_seed: {draw: 0}
  controller.sensors.latency_periods: {choice: [0, 1, 2, 3]}
