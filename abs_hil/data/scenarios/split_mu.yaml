# The paper's aircraft and touchdown (every key not set here takes its default, the paper's value,
# but for the low-speed dropout: the industry's 10 kt, not the paper's 0.1 m/s) on a split-friction
# runway: dry asphalt under the right gear all the way; under the left, wet asphalt with an icy
# stretch from 150 m to 400 m (Burckhardt's surfaces, abs-hil surfaces). The unequal braking yaws the
# aircraft; the pilot steers against it with the nose wheel (steering.*). One antiskid channel brakes
# every wheel alike from the slowest wheel (select-low), which is on the left half here.
name: split_mu

tire:                     # the right half (and the left, but for its segments)
  model: burckhardt
  surface: dry_asphalt

runway:
  segments:
    - {from_m: 0.0, side: left, tire: {model: burckhardt, surface: wet_asphalt}}
    - {from_m: 150.0, side: left, tire: {model: burckhardt, surface: ice}}
    - {from_m: 400.0, side: left, tire: {model: burckhardt, surface: wet_asphalt}}
