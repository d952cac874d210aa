# A Pareto front (issue 16): speed against cost of transport for the
# paper's robot on glass beads, over the slope of the hole and the motor
# speed (docs/optimize.md, "Pareto fronts").
#   sidewind optimize designs/study-front.yaml
# writes export/front/{front.csv, front.json, points/point-NN.yaml}; each
# point is a design file (`sidewind eval`, `sidewind export` take it) and
# `sidewind report --study export/front DESIGN` draws the front.
name: front
design: huang2023.yaml
terrains: [glass-beads-1mm]
objectives:
  - maximize speed
  - minimize cost_of_transport
front: {points: 12}
variables:
  anchor.slope_deg: {min: 0, max: 30}
  motor.speed_rps: {min: 0.5, max: 3}
algorithm: auto
seed: 1
