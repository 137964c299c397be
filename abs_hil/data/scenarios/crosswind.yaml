# The paper's aircraft and touchdown (every key not set here takes its default, the paper's value,
# but for the low-speed dropout: the industry's 10 kt, not the paper's 0.1 m/s) on wet asphalt with a
# 30 kt crosswind from the left (15.4 m/s; within the A320's 38 kt demonstrated crosswind, as its
# FCOM is commonly quoted). The wind pushes the aircraft right and weathercocks its nose left, into the wind; the pilot
# keeps the centreline with the nose wheel. The aero coefficients (aero.side_force_coeff_per_rad,
# aero.yaw_moment_coeff_per_rad) act on the paper's air density of 0.155 kg/m^3, as printed in its
# Table 2, so the wind's forces are an eighth of what sea-level air would give.
name: crosswind

tire:
  model: burckhardt
  surface: wet_asphalt

wind:
  crosswind_mps: 15.4
