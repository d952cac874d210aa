# The paper's experimental points as a study: each of its anchor holes at
# 1.5 rev/s and its motor-speed series in the 15 deg hole, read from
# study-paper-experiments.csv, on glass beads and, for comparison, on both
# poppy-seed presets (one result row per case and terrain).
#   sidewind study designs/study-paper-experiments.yaml
#   sidewind study export export/paper-experiments/study.db --csv experiments.csv
name: paper-experiments
design: huang2023.yaml
terrains: [glass-beads-1mm, poppy-seeds-lp, poppy-seeds-cp]
objective: maximize worst_case_speed
variables:
  anchor.slope_deg: holes               # the paper's holes, 0-30 deg
  motor.speed_rps: {min: 0.5, max: 3}
cases:
  - csv: study-paper-experiments.csv    # relative to this file
