#!/usr/bin/env bash
# Example (c): the whole chain with the installed binary, from a design to
# a report: evaluate the paper's robot, optimize its slope and motor speed,
# run the slope x motor-speed study into a database and export it as CSV,
# export the printable parts of the best design, and write one HTML report
# that compares the paper's robot with the best design and shows the study.
#
#   bash examples/pipeline.sh [OUT]        (default OUT: ./pipeline-out)
#
# SW names the binary (default: sidewind on PATH); DESIGNS the folder of the
# shipped designs (default: the repository's designs/ beside this script).
set -euo pipefail
SW=${SW:-sidewind}
DESIGNS=${DESIGNS:-$(cd "$(dirname "$0")/../designs" && pwd)}
OUT=${1:-pipeline-out}
mkdir -p "$OUT"

echo "== 1. eval: the paper's robot as printed (15 deg hole, 1.5 rev/s)"
"$SW" eval "$DESIGNS/huang2023.yaml" --json >"$OUT/eval.json"
"$SW" eval "$DESIGNS/huang2023.yaml" --slope 22.5

echo "== 2. optimize: the best anchor slope and motor speed"
"$SW" optimize "$DESIGNS/study-paper-robot.yaml" -o "$OUT/optimize" --quiet

echo "== 3. study: every case of the slope x motor-speed plane into a database, then CSV"
rm -f "$OUT/study.db"
"$SW" study "$DESIGNS/study-paper-grid.yaml" --db "$OUT/study.db" --quiet
"$SW" study info "$OUT/study.db"
"$SW" study export "$OUT/study.db" --csv "$OUT/study.csv"

echo "== 4. export: the printable parts of the best design"
"$SW" export "$OUT/optimize/best.yaml" -o "$OUT/parts"

echo "== 5. report: the paper's robot vs the best design, with the study"
"$SW" report "$DESIGNS/huang2023.yaml" "$OUT/optimize/best.yaml" --study "$OUT/study.db" \
    --parts "$OUT/parts" -o "$OUT/report.html"
echo "done: $OUT/{eval.json, optimize/, study.db, study.csv, parts/, report.html}"
