# Rod geometry of the paper's robot: helix angle, number of coils and rod
# length, with the shells (40 mm, 35 mm inside) kept.  The helix must fit
# the shells (an implicit constraint: helix_clearance_mm >= 0), which ties
# the amplitude L cos(alpha) / (2 pi n) to the shell; the coils are a
# discrete set, each optimized on its own.  Anchors in the 22.5 deg hole
# (the paper robot moves at 16.4 mm/s there), motor at 1.5 rev/s.  The
# mass is the parts' own: each candidate is weighed as it would print.
#   sidewind optimize designs/study-geometry.yaml
name: geometry
design: huang2023.yaml
set:
  anchor.slope_deg: 22.5
  mass_g: auto   # each candidate weighs what its parts would print (a longer rod, more shells)
terrains: [glass-beads-1mm]
objective: maximize speed
variables:
  rod.helix_angle_deg: {min: 30, max: 85}
  rod.coils: [1, 2, 3]
  rod.length_mm: {min: 250, max: 500}
constraints:
  axial_length_mm: {max: 450}   # the robot's length along its axis
  # the helix must fit the shells (implicit: >= 0); the printed shell's web
  # needs more: the slot's corners (helix + rod + clearance by rod +
  # clearance) must stay 0.5 mm inside the wall (docs/parts.md), which for
  # these shells is a clearance of about 1.6 mm
  helix_clearance_mm: {min: 1.6}
algorithm: auto
local_algorithm: nlopt:LN_COBYLA
seed: 1
stop:
  max_evaluations: 400
  xtol: 1e-5
