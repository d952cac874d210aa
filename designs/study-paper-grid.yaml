# A design study of the paper's robot (Huang, Ming, Yin) on its glass beads:
# the whole slope x motor-speed plane, as a table of every case in a SQLite
# database, not only the optimum.  441 grid cases (21 slopes x 21 motor
# speeds), a 200-case Latin hypercube, two explicit cases (the paper's 15 deg
# hole at 1.5 rev/s, and a 95 deg slope that no design accepts: a failed case
# is recorded as data) and the optimizer's own evaluations.
#   sidewind study designs/study-paper-grid.yaml            # -> export/paper-grid/study.db
#   sidewind study export export/paper-grid/study.db --csv paper-grid.csv
name: paper-grid
design: huang2023.yaml          # relative to this file
terrains:
  - glass-beads-1mm
objective: maximize speed
variables:
  anchor.slope_deg: {min: 0, max: 30}
  motor.speed_rps: {min: 0.5, max: 3}
algorithm: auto                 # for the optimize generator below
global_samples: 16
seed: 1
stop:
  max_evaluations: 60
cases:
  - grid: 21                    # 21 points of each variable, ends included
  - lhs: {n: 200, seed: 7}
  - list:
      - {anchor.slope_deg: 15, motor.speed_rps: 1.5}
      - {anchor.slope_deg: 95}  # out of range: recorded as an invalid case
  - optimize: {}                # the study's auto optimization, every evaluation a case
