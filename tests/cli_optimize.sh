#!/usr/bin/env bash
# End-to-end tests of `sidewind optimize` against the installed binary ($SW,
# set by ctest): the example studies, the output files (the best design
# re-evaluates to the reported objective with `sidewind eval`), Ipopt's
# silence, the default output folder, bad study files (exit 2 with
# file:line:col, nothing written) and a study without a feasible design
# (exit 1, outputs written).
set -euo pipefail

source "$(dirname "$0")/lib_cli.sh"
STUDIES=$SRC/designs
# some runs change folder: an absolute path to the binary
case $SW in */*) SW=$(cd "$(dirname "$SW")" && pwd)/$(basename "$SW") ;; esac

run optimize --help
expect_rc "optimize --help" 0
expect_out "optimize --help" "usage: sidewind optimize STUDY.yaml"
expect_out "optimize --help" "--algorithm"
run --help
expect_out "sidewind --help lists optimize" "optimize STUDY.yaml"

run optimize --quantities
expect_rc "optimize --quantities" 0
for q in amplitude_mm min_bend_radius_mm shell_count helix_clearance_mm torque_margin_Nm speed_mm_s mass_g rod.length_mm \
    roll_moment_Nm roll_moment_mgR yaw_moment_Nm yaw_moment_mgR; do
    expect_out "optimize --quantities" "$q"
done

# ---- the paper-robot study, into a given folder -------------------------------------
run optimize "$STUDIES/study-paper-robot.yaml" -o "$TMP/pr"
expect_rc "paper-robot study" 0
expect_quiet "paper-robot study (stderr is not a terminal: no progress line)"
expect_out "paper-robot study" "best           speed_mm_s"
if [ "$(ls -A "$TMP/pr" | sort | tr '\n' ' ')" = "best.yaml history.csv summary.json " ]; then
    ok "paper-robot study: best.yaml, history.csv, summary.json and nothing else (no temporary files)"
else bad "paper-robot study: folder holds $(ls -A "$TMP/pr" | tr '\n' ' ')"; fi
cp "$TMP/out" "$TMP/pr.txt"

run eval "$TMP/pr/best.yaml" --json
expect_rc "eval best.yaml" 0
cp "$TMP/out" "$TMP/pr-eval.json"
run design show "$TMP/pr/best.yaml"
expect_rc "design show best.yaml (a design file as is)" 0
run eval --slope 30 --rps 3 --json # the corner of the ranges, evaluated directly
expect_rc "eval --slope 30 --rps 3" 0
cp "$TMP/out" "$TMP/pr-corner.json"

pycheck "paper-robot: summary, history, and the best design re-evaluates to the objective" \
    "$TMP/pr/summary.json" "$TMP/pr/history.csv" "$TMP/pr-eval.json" "$TMP/pr-corner.json" <<'EOF'
import csv, json, sys
s = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
e = json.load(open(sys.argv[3]))
corner = json.load(open(sys.argv[4]))
for k in ["best_objective", "constraints", "algorithm", "evaluations", "wall_time_s", "stop_reason", "best", "feasible"]:
    assert k in s, f"summary lacks {k}"
assert s["feasible"] is True
assert len(rows) == s["evaluations"], (len(rows), s["evaluations"])
assert e["speed_mm_s"] == s["best_objective"] or abs(e["speed_mm_s"] - s["best_objective"]) <= 1e-9 * s["best_objective"], \
    (e["speed_mm_s"], s["best_objective"])
assert abs(e["slope_deg"] - s["best"]["anchor.slope_deg"]) < 1e-9
# the best design's results list the moments as eval does (N m and m g R)
b0 = s["best_results"][0]
for k in ["speed_mm_s", "sinkage_mm", "power_W", "roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"]:
    assert k in b0, f"best_results lacks {k}"
    assert e[k] is not None and b0[k] is not None, (k, e[k], b0[k])
    assert abs(b0[k] - e[k]) <= 1e-9 * abs(e[k]), (k, b0[k], e[k])
assert abs(e["motor_rps"] - s["best"]["motor.speed_rps"]) < 1e-9
assert all(c["holds"] for c in s["constraints"]), s["constraints"]
head = list(rows[0].keys())
for k in ["anchor.slope_deg", "motor.speed_rps", "speed_mm_s", "status", "message", "helix_clearance_mm"]:
    assert k in head, f"history lacks {k}"
assert {r["status"] for r in rows} <= {"ok", "stuck", "infeasible", "invalid", "no_steady_state"}
best = max(float(r["speed_mm_s"]) for r in rows if r["status"] in ("ok", "stuck"))
assert best == s["best_objective"] or abs(best - s["best_objective"]) < 1e-9
# the model: speed rises with slope and with motor speed up to the ranges' ends
# (docs/optimize.md): the best is the corner, 30 deg and 3 rev/s, as eval gives it
assert s["best"]["anchor.slope_deg"] > 29.9, s["best"]
assert s["best"]["motor.speed_rps"] > 2.99, s["best"]
assert s["best_at_bound"] == {"anchor.slope_deg": "upper", "motor.speed_rps": "upper"}, s["best_at_bound"]
assert not corner["stuck"] and corner["converged"], corner
assert abs(s["best_objective"] - corner["speed_mm_s"]) <= 1e-4 * corner["speed_mm_s"], (s["best_objective"], corner["speed_mm_s"])
assert s["wall_time_s"] < 10 or "SW_VALGRIND" in __import__("os").environ  # memcheck: 20-50x slower
EOF

# the same seed: the same history
run optimize "$STUDIES/study-paper-robot.yaml" -o "$TMP/pr2" --no-sensitivities
if cmp -s "$TMP/pr/history.csv" "$TMP/pr2/history.csv"; then ok "paper-robot study twice: the same history"
else bad "paper-robot study twice: histories differ"; fi
run optimize "$STUDIES/study-paper-robot.yaml" -o "$TMP/pr3" --seed 5 --no-sensitivities
if cmp -s "$TMP/pr/history.csv" "$TMP/pr3/history.csv"; then bad "--seed 5: the same history as seed 1"
else ok "--seed 5: another history"; fi

# ---- Ipopt: the same optimum, and nothing printed by Ipopt -----------------------------
mkdir "$TMP/cwd"
printf 'print_level 5\n' >"$TMP/cwd/ipopt.opt" # must not be read
rc=0
(cd "$TMP/cwd" && "$SW" optimize "$STUDIES/study-paper-robot.yaml" -o "$TMP/ip" --algorithm ipopt --no-sensitivities) \
    >"$TMP/out" 2>"$TMP/err" || rc=$?
expect_rc "paper-robot study with ipopt" 0
expect_quiet "ipopt run"
if grep -qiE 'This program contains Ipopt|EXIT:|\*\*\*\*|Number of nonzeros|Ipopt version' "$TMP/out"; then
    bad "ipopt run: Ipopt's own output on stdout"
    head -3 "$TMP/out" | sed 's/^/    stdout: /'
else ok "ipopt run: no Ipopt output on stdout"; fi
pycheck "ipopt reaches the auto optimum (0.5 %)" "$TMP/pr/summary.json" "$TMP/ip/summary.json" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert b["algorithm"] == "ipopt"
assert abs(a["best_objective"] - b["best_objective"]) <= 0.005 * a["best_objective"], (a["best_objective"], b["best_objective"])
EOF

# ---- NLopt by name ------------------------------------------------------------------------
for alg in nlopt:LN_BOBYQA nlopt:GN_ORIG_DIRECT_L nlopt:LD_SLSQP; do
    run optimize "$STUDIES/study-paper-robot.yaml" -o "$TMP/$alg" --algorithm "$alg" --no-sensitivities
    expect_rc "paper-robot study with $alg" 0
    expect_out "paper-robot study with $alg" "algorithm      $alg"
done

# ---- geometry (discrete coils) and robust (three terrains) studies, default folder ----------
mkdir "$TMP/work"
rc=0
(cd "$TMP/work" && "$SW" optimize "$STUDIES/study-geometry.yaml" --no-sensitivities) >"$TMP/out" 2>"$TMP/err" || rc=$?
expect_rc "geometry study" 0
expect_out "geometry study" "enumerated: all 3 combinations"
if [ -f "$TMP/work/export/geometry/best.yaml" ]; then ok "geometry study: default folder export/geometry/"
else bad "geometry study: no export/geometry/best.yaml"; fi
run design show "$TMP/work/export/geometry/best.yaml" --json
expect_rc "geometry best design loads (the helix fits: the loader validates it)" 0
pycheck "geometry: constraints hold, three runs" "$TMP/work/export/geometry/summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["feasible"] and all(c["holds"] for c in s["constraints"]), s["constraints"]
assert s["combinations"] == {"total": 3, "run": 3}
assert len(s["runs"]) == 3
assert s["best_objective"] == max(r["best_objective"] for r in s["runs"] if r["best_objective"] is not None)
ax = [c for c in s["constraints"] if c["quantity"] == "axial_length_mm"][0]
assert ax["value"] <= 450
EOF

rc=0
(cd "$TMP/work" && "$SW" optimize "$STUDIES/study-robust.yaml" -o rob --no-sensitivities) >"$TMP/out" 2>"$TMP/err" || rc=$?
expect_rc "robust study" 0
expect_out "robust study" "worst_case_speed_mm_s"
pycheck "robust: the objective is the smallest of the three speeds" "$TMP/work/rob/summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
sp = [r["speed_mm_s"] for r in s["best_results"]]
assert len(sp) == 3 and len(s["terrains"]) == 3
assert abs(min(sp) - s["best_objective"]) <= 1e-9 * s["best_objective"], (sp, s["best_objective"])
EOF

# ---- a study with no feasible design: exit 1, the outputs still written ---------------------
cat >"$TMP/infeasible.yaml" <<EOF
design: $STUDIES/huang2023.yaml
objective: maximize speed
variables:
  motor.speed_rps: {min: 0.5, max: 3}
constraints:
  speed_mm_s: {min: 1000}
stop: {max_evaluations: 60}
EOF
run optimize "$TMP/infeasible.yaml" -o "$TMP/inf" --no-sensitivities
expect_rc "infeasible study" 1
expect_err "infeasible study" "no feasible design found"
pycheck "infeasible study: summary says so" "$TMP/inf/summary.json" "$TMP/inf/history.csv" <<'EOF'
import csv, json, sys
s = json.load(open(sys.argv[1]))
assert s["feasible"] is False
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == s["evaluations"] and all(r["feasible"] == "false" for r in rows)
EOF

# ---- bad study files and options: exit 2, file:line:col, nothing written ---------------------
# expect_bad WHAT REGEX FILE-CONTENT
expect_bad() {
    printf '%s' "$3" >"$TMP/bad.yaml"
    rm -rf "$TMP/badout"
    expect_rejected "$1" 'best|speed' optimize "$TMP/bad.yaml" -o "$TMP/badout"
    expect_err_re "$1" "$2"
    if [ -e "$TMP/badout" ]; then bad "$1: output folder created"; else ok "$1: nothing written"; fi
}
ok_vars=$'objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n'
expect_bad "unknown top key" "bad.yaml:4:1: unknown key 'algoritm' \(did you mean 'algorithm'\?\)" "${ok_vars}algoritm: auto
"
expect_bad "unknown design key" "bad.yaml:3:3: unknown design key 'rod.lenght_mm' \(did you mean 'rod.length_mm'\?\)" \
    $'objective: maximize speed\nvariables:\n  rod.lenght_mm: {min: 300, max: 400}\n'
expect_bad "bound out of the key's range" "bad.yaml:3:35: .*out of range" \
    $'objective: maximize speed\nvariables:\n  anchor.slope_deg: {min: 0, max: 95}\n'
expect_bad "not a number" "bad.yaml:3:36: .*expected a number" \
    $'objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: fast}\n'
expect_bad "unknown objective" "bad.yaml:1:12: .*unknown quantity 'sped'" \
    $'objective: maximize sped\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n'
expect_bad "unknown NLopt algorithm" "bad.yaml:4:12: .*did you mean 'nlopt:LN_COBYLA'" "${ok_vars}algorithm: nlopt:LN_COBYLAA
"
expect_bad "unknown constraint quantity" "bad.yaml:5:3: unknown quantity 'amplitude' \(did you mean 'amplitude_mm'\?\)" \
    "${ok_vars}constraints:
  amplitude: {max: 10}
"
expect_bad "missing design file" "bad.yaml:4:9: design: .*cannot open" "${ok_vars}design: nope.yaml
"
expect_bad "unknown terrain" "bad.yaml:4:12: terrain 'sand' is neither a preset" "${ok_vars}terrains: [sand]
"
expect_bad "YAML syntax" "bad.yaml:[0-9]+:[0-9]+: " $'objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3\n'
expect_bad "no variables" "bad.yaml:1:1: no variables" $'objective: maximize speed\n'
expect_bad "empty file" "bad.yaml: the study file is empty" $'# nothing\n'

expect_rejected "missing study file" 'best|speed' optimize "$TMP/none.yaml"
expect_err "missing study file" "cannot open study file"
expect_rejected "no study file" 'best|speed' optimize
expect_rejected "bad --algorithm" 'best|speed' optimize "$STUDIES/study-paper-robot.yaml" -o "$TMP/x" --algorithm nlopt:NOPE
expect_err "bad --algorithm" "NLopt has no algorithm 'NOPE'"
expect_rejected "unknown option" 'best|speed' optimize "$STUDIES/study-paper-robot.yaml" --frobnicate
expect_rejected "bad --max-evaluations" 'best|speed' optimize "$STUDIES/study-paper-robot.yaml" --max-evaluations 0

finish
