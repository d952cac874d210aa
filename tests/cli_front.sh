#!/usr/bin/env bash
# End-to-end tests of the objectives and Pareto fronts of issue 16 against
# the installed binary ($SW): a front of speed against cost of transport
# (every point non-dominated, its design file re-evaluating with `sidewind
# eval` to the front's numbers, one point exported), the report drawing
# it, an objective of any quantity in optimize and in a case study (its
# best case the extreme of the stored column), and bad objectives (exit 2
# with file:line:column and a did-you-mean).  The front here is the
# shipped study's with fewer points (the valgrind stage runs this file);
# tests/test_front.c checks the shipped one against other algorithms.
set -euo pipefail

source "$(dirname "$0")/lib_cli.sh"
case $SW in */*) SW=$(cd "$(dirname "$SW")" && pwd)/$(basename "$SW") ;; esac
cd "$TMP"
sed -e "s|^design: .*|design: $SRC/designs/huang2023.yaml|" -e 's|^front: .*|front: {points: 5}|' \
    "$SRC/designs/study-front.yaml" >front.yaml

# ---- a front -----------------------------------------------------------------------
run optimize front.yaml -o fr
expect_rc "front" 0
expect_out "front" "Pareto front of maximize speed, minimize cost_of_transport on glass-beads-1mm"
expect_out "front" "5 non-dominated"
expect_out "front" "wrote          fr/{front.csv, front.json, points/point-NN.yaml}"
for p in 01 03 05; do
    run eval "fr/points/point-$p.yaml" --json
    expect_rc "eval point $p" 0
    cp "$TMP/out" "eval-$p.json"
done
pycheck "front: non-dominated points, each design file re-evaluating to its numbers" fr/front.csv fr/front.json \
    eval-01.json eval-03.json eval-05.json <<'PYEOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
j = json.load(open(sys.argv[2]))
assert len(rows) == 5 == len(j["points"]), (len(rows), len(j["points"]))
assert [o["quantity"] for o in j["objectives"]] == ["speed_mm_s", "cost_of_transport"]
v = [float(r["speed_mm_s"]) for r in rows]
c = [float(r["cost_of_transport"]) for r in rows]
for a in range(5):
    for b in range(5):
        if a != b:
            assert not (v[b] >= v[a] and c[b] <= c[a] and (v[b] > v[a] or c[b] < c[a])), (a, b)
assert v == sorted(v, reverse=True), v  # the fastest first
for k, p in zip(sys.argv[3:], [0, 2, 4]):
    e = json.load(open(k))
    # eval prints 10 significant digits, front.csv 10 as well
    assert abs(e["speed_mm_s"] - v[p]) <= 1e-9 * v[p], (e["speed_mm_s"], v[p])
    assert abs(e["cost_of_transport"] - c[p]) <= 1e-9 * c[p], (e["cost_of_transport"], c[p])
PYEOF
run export fr/points/point-03.yaml -o part3
expect_rc "export a point of the front" 0
run report fr/points/point-01.yaml --study fr -o front.html --no-renders --no-validation
expect_rc "report of a front" 0
pycheck "report: the front drawn and its five points listed" front.html <<'PYEOF'
import sys
t = open(sys.argv[1]).read()
assert 'aria-label="Study front: Pareto front"' in t
assert t.count("points/point-0") >= 5, t.count("points/point-0")
PYEOF

# ---- any quantity as objective ---------------------------------------------------------
sed -e "s|^design: .*|design: $SRC/designs/huang2023.yaml|" -e 's|^objective: .*|objective: minimize worst torque_Nm + 0.001 mass_g|' \
    "$SRC/designs/study-paper-robot.yaml" >torque.yaml
run optimize torque.yaml -o tq --max-evaluations 60
expect_rc "minimize a weighted sum" 0
expect_out "minimize a weighted sum" "study paper-robot: minimize worst torque_Nm + 0.001 mass_g on glass-beads-1mm"
expect_out "minimize a weighted sum" "best           objective = "
pycheck "the history's objective column is the sum of its terms" tq/history.csv tq/summary.json <<'PYEOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
s = json.load(open(sys.argv[2]))
assert s["objective"] == "minimize worst torque_Nm + 0.001 mass_g" and s["objective_quantity"] == "objective"
best = min(float(r["objective"]) for r in rows if r["feasible"] == "true" and r["objective"])
assert best == s["best_objective"] or abs(best - s["best_objective"]) <= 1e-9 * best, (best, s["best_objective"])
PYEOF
sed -e 's|^objective: .*|objective: minimize torqe_Nm|' torque.yaml >typo.yaml
run optimize typo.yaml -o typo
expect_rc "unknown objective quantity" 2
expect_err "unknown objective quantity" "typo.yaml:11:12:"
expect_err "unknown objective quantity" "did you mean 'torque_Nm'"
sed -e 's|^front: .*|front: {points: 1}|' front.yaml >onepoint.yaml
run optimize onepoint.yaml -o one
expect_rc "a front of one point" 2
expect_err "a front of one point" "front: points"
grep -v "cost_of_transport" front.yaml >oneobj.yaml
run optimize oneobj.yaml -o oneobj
expect_rc "objectives with one entry" 2
expect_err "objectives with one entry" "give two or three"

# ---- a case study ranks its cases by any stored quantity -------------------------------
cat >cases.yaml <<YEOF
name: torque-grid
design: $SRC/designs/huang2023.yaml
objective: minimize torque_Nm
variables:
  anchor.slope_deg: {min: 0, max: 30}
  motor.speed_rps: {min: 0.5, max: 3}
cases:
  - grid: 6
YEOF
rc=0
"$SW" study cases.yaml --db cases.db >"$TMP/out" 2>"$TMP/err" || rc=$?
expect_rc "case study minimizing the torque" 0
"$SW" study export cases.db --csv cases.csv --no-timing >/dev/null
"$SW" study info cases.db >info.txt
pycheck "the case study's best case has the least torque of its stored rows" cases.csv info.txt <<'PYEOF'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["status"] in ("ok", "stuck")]
assert len(rows) >= 30, len(rows)  # a case may find no steady state
best = min(rows, key=lambda r: float(r["torque_Nm"]))
info = open(sys.argv[2]).read()
want = f"objective  minimize torque_Nm: case {best['case']}, {float(best['torque_Nm']):.6g}"
assert want in info, (want, info)
PYEOF
sed -e 's|^objective: .*|objective: minimize amplitude_mm|' cases.yaml >nocol.yaml
rc=0
"$SW" study nocol.yaml --db nocol.db >"$TMP/out" 2>"$TMP/err" || rc=$?
expect_rc "case study objective without a stored column" 2
expect_err "case study objective without a stored column" "stores no column amplitude_mm"

finish
