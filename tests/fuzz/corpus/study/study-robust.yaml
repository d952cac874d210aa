# Robust design: the paper's robot on three granular media at once --
# its glass beads and the loosely and closely packed poppy seeds of Li et
# al. (2013) -- maximizing the worst of the three speeds, over the anchor
# slope (0-30 deg, the paper's range of holes) and the motor speed.
# The poppy seeds' C and gamma0 are placeholders (see the presets).
#   sidewind optimize designs/study-robust.yaml
name: robust
design: huang2023.yaml
terrains:
  - glass-beads-1mm
  - poppy-seeds-lp
  - poppy-seeds-cp
objective: maximize worst_case_speed
variables:
  anchor.slope_deg: {min: 0, max: 30}
  motor.speed_rps: {min: 0.5, max: 3}
algorithm: auto
local_algorithm: nlopt:LN_COBYLA
global_samples: 32
seed: 1
stop:
  max_evaluations: 400
  xtol: 1e-5
