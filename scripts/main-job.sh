#!/usr/bin/env bash
# The main job on the embedded default, the paper's robot on glass beads:
# check the model against the paper's findings, optimize its anchor slope
# and motor speed, export the optimized design's printable parts, and write
# the report comparing it with the paper's robot.
# Outputs under export/ (kept out of git).
set -euo pipefail
cd "$(dirname "$0")/.."
SW=./build/sidewind
$SW validate                                          # the paper's findings (SPEC §8): holds/fails, exit 0 either way
$SW eval                                              # the paper's robot as printed (15 deg, 1.5 rev/s)
$SW optimize designs/study-paper-robot.yaml           # -> export/paper-robot/{best.yaml,history.csv,summary.json}
$SW export export/paper-robot/best.yaml               # -> export/paper-robot-best/ (parts + parts.json)
$SW export                                            # -> export/huang2023/ (the paper's robot, for the report)
$SW report designs/huang2023.yaml export/paper-robot/best.yaml --study export/paper-robot \
    -o export/paper-robot/report.html                 # one self-contained page
echo "main job done: export/paper-robot/report.html"
