# The paper's robot (Huang, Ming, Yin) on its glass beads: which anchor
# slope and motor speed make it fastest?  The paper's holes span 0-30 deg
# and its motor runs at 0.5-3 rev/s; here both are continuous (a printed
# anchor can have its hole anywhere).  The paper found the best slope
# between 15 and 20 deg; see docs/optimize.md for what the model finds.
#   sidewind optimize designs/study-paper-robot.yaml
name: paper-robot
design: huang2023.yaml          # relative to this file
terrains:
  - glass-beads-1mm
objective: maximize speed
variables:
  anchor.slope_deg: {min: 0, max: 30}
  motor.speed_rps: {min: 0.5, max: 3}
algorithm: auto                 # Latin hypercube, then the local polish
local_algorithm: nlopt:LN_COBYLA
global_samples: 32
seed: 1
stop:
  max_evaluations: 400
  xtol: 1e-5                    # fraction of each variable's range
