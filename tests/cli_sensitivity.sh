#!/usr/bin/env bash
# Sensitivities and active bounds at the optimum (issue 16) end to end: the
# paper-robot study's optimum is the corner of its ranges (30 deg, 3 rev/s,
# docs/optimize.md); the CLI summary and summary.json must name both active
# bounds with their slopes, the slopes must match the objective's one-sided
# difference quotient from two `sidewind eval` runs (an independent path:
# the design file and the evaluator, not the optimizer), and the study key
# `sensitivities: false` must switch them off.
set -euo pipefail

source "$(dirname "$0")/lib_cli.sh"
STUDIES=$SRC/designs

run optimize "$STUDIES/study-paper-robot.yaml" -o "$TMP/pr"
expect_rc "paper-robot study" 0
expect_out "CLI names the slope's active bound" "anchor.slope_deg at its upper bound 30: widen the range or accept it"
expect_out "CLI names the motor speed's active bound" "motor.speed_rps at its upper bound 3: widen the range or accept it"
expect_out "CLI gives the slope there" "speed_mm_s per unit of anchor.slope_deg"
expect_out "CLI's elasticities as sentences" "10 % more rod.helix_angle_deg changes speed_mm_s by"
expect_out "CLI says where the full table is" "summary.json (\"sensitivities\""
cp "$TMP/out" "$TMP/pr.txt"

# the slope into the range from the evaluator: best.yaml at the bound and
# 0.03 deg below it (1e-3 of the range: the first-order quotient's error is
# f'' x 0.015 deg ~1e-3 relative here, hence the 1 % tolerance)
run eval "$TMP/pr/best.yaml" --json
cp "$TMP/out" "$TMP/at.json"
sed 's/^\(  *slope_deg:\).*/\1 29.97/' "$TMP/pr/best.yaml" >"$TMP/below.yaml"
run eval "$TMP/below.yaml" --json
expect_rc "eval 0.03 deg below the bound" 0
cp "$TMP/out" "$TMP/below.json"
pycheck "summary.json: both bounds active, the slope matches the evaluator's difference quotient" \
    "$TMP/pr/summary.json" "$TMP/at.json" "$TMP/below.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
act = {a["name"]: a for a in s["active"]}
assert set(act) == {"anchor.slope_deg", "motor.speed_rps"}, act
for a in act.values():
    assert a["kind"] == "bound" and a["side"] == "upper", a
    assert "widen the range or accept it" in a["advice"], a
    assert a["multiplier"] > 0, a
def speed(path):
    d = json.load(open(path))
    r = d["results"][0] if "results" in d else d
    return r["speed_mm_s"]
q = (speed(sys.argv[2]) - speed(sys.argv[3])) / 0.03
m = act["anchor.slope_deg"]["multiplier"]
assert abs(m - q) < 1e-2 * abs(q), (m, q)
sens = s["sensitivities"]
assert sens["computed"] is True, sens
names = {p["name"] for p in sens["parameters"]}
for n in ("mass_g", "rod.length_mm", "terrain.zeta_N_per_cm3@glass-beads-1mm", "anchor.slope_deg"):
    assert n in names, n
PY

# sensitivities: false
sed 's/^seed: 1$/seed: 1\nsensitivities: false/' "$STUDIES/study-paper-robot.yaml" >"$TMP/nosens.yaml"
sed -i "s|^design: huang2023.yaml|design: $STUDIES/huang2023.yaml|" "$TMP/nosens.yaml"
run optimize "$TMP/nosens.yaml" -o "$TMP/ns"
expect_rc "sensitivities: false" 0
expect_out "sensitivities: false says so" "not computed (sensitivities: false, or --no-sensitivities)"
pycheck "sensitivities: false: summary.json still lists the bounds, without slopes" "$TMP/ns/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["sensitivities"]["computed"] is False
assert {a["name"] for a in s["active"]} == {"anchor.slope_deg", "motor.speed_rps"}
assert all(a["multiplier"] is None for a in s["active"])
PY
# --no-sensitivities: the same as the study key, and the search itself is
# untouched (its history is the default run's, bit for bit: the
# sensitivities only add evaluations after the search)
run optimize "$STUDIES/study-paper-robot.yaml" -o "$TMP/nsopt" --no-sensitivities
expect_rc "--no-sensitivities" 0
expect_out "--no-sensitivities says so" "not computed (sensitivities: false, or --no-sensitivities)"
cmp -s "$TMP/nsopt/history.csv" "$TMP/pr/history.csv" && ok "--no-sensitivities: history.csv is the default run's" ||
    bad "--no-sensitivities changed the search's history"
pycheck "--no-sensitivities: summary.json says not computed, same best" "$TMP/nsopt/summary.json" "$TMP/pr/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a["sensitivities"]["computed"] is False and b["sensitivities"]["computed"] is True
assert a["best"] == b["best"], (a["best"], b["best"])
PY
sed 's/^sensitivities: false/sensitivities: maybe/' "$TMP/nosens.yaml" >"$TMP/badsens.yaml"
run optimize "$TMP/badsens.yaml" -o "$TMP/bs"
expect_rc "sensitivities: maybe" 2
expect_err "sensitivities: maybe" "is not true or false"

finish
