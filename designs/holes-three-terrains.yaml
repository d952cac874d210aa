# Which mounting holes to print on the head anchor (issue 16): the paper's
# robot on its glass beads and on both poppy-seed presets of Li et al.
# 2013, three holes, the motor run anywhere in the paper's 0.5-3 rev/s.
#   sidewind holes designs/holes-three-terrains.yaml    (docs/holes.md)
name: holes-three-terrains
design: huang2023.yaml
terrains:
  - {terrain: glass-beads-1mm, weight: 2, motor_rps: {min: 0.5, max: 3}}  # the paper's substrate counts double
  - {terrain: poppy-seeds-lp, weight: 1, motor_rps: {min: 0.5, max: 3}}
  - {terrain: poppy-seeds-cp, weight: 1, motor_rps: {min: 0.5, max: 3}}
k: 3
objective: mean
grid: {step_deg: 0.25}   # the slopes: the anchor's buildable range (0 to 89.99 deg)
motor: {samples: 4, iterations: 6}   # each V_t: 4 motor speeds, then 6 golden-section steps
