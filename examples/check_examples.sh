#!/usr/bin/env bash
# Runs one example (c, python or shell) as a test and checks one of its
# numbers against `sidewind eval` (the same solver on the same inputs gives
# the same bits; eval's JSON rounds to 10 significant digits, hence a
# relative tolerance of 1e-9).  Used by tests/study.cmake:
#   SW=... EXAMPLE_C=... SIDEWIND_LIB=... bash examples/check_examples.sh c|python|shell
set -uo pipefail
source "$(dirname "$0")/../tests/lib_cli.sh"
cd "$TMP" || exit 1

# close A B: |A - B| <= 1e-9 |B|
close() { python3 -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(abs(a - b) > 1e-9 * abs(b))" "$1" "$2"; }
eval_speed() { "$SW" eval "$@" --json | python3 -c "import json, sys; print(json.load(sys.stdin)['speed_mm_s'])"; }

case "${1:-}" in
c)
    rc=0
    "${EXAMPLE_C:?}" api.db >out.txt 2>"$TMP/err" || rc=$?
    expect_rc "C example" 0
    # the grid's middle case: 25 deg, 1.5 rev/s
    line=$(awk '$2 == "grid" && $3 == 25 && $4 == 1.5' out.txt)
    [ -n "$line" ] && ok "C example: the 25 deg, 1.5 rev/s case is in its table" || bad "C example: no 25 deg, 1.5 rev/s row"
    want=$(eval_speed --slope 25 --rps 1.5)
    got=$(echo "$line" | awk '{print $6}')
    if close "$got" "$want"; then ok "C example: speed $got mm/s == sidewind eval $want"; else bad "C example: $got vs eval $want"; fi
    [ "$(grep -c -E '^[0-9]+ ' out.txt)" -eq 13 ] && ok "C example: 13 cases (3 x 3 grid + 4 LHS)" || bad "C example: case count"
    run study info api.db
    expect_rc "C example's database reads with the CLI" 0
    expect_out "C example's database" "13 of 13 cases done"
    ;;
python)
    rc=0
    python3 "$SRC/examples/sweep.py" 11 >out.txt 2>"$TMP/err" || rc=$?
    expect_rc "Python example" 0
    [ "$(grep -c -E '^ *[0-9.]+ (ok|stuck)' out.txt)" -eq 11 ] && ok "Python example: 11 rows" || bad "Python example: rows"
    line=$(awk '$1 == "1.500"' out.txt)
    want=$(eval_speed --slope 22.5 --rps 1.5)
    got=$(echo "$line" | awk '{print $3}')
    if close "$got" "$want"; then ok "Python example: 1.5 rev/s speed $got == sidewind eval $want"; else bad "Python example: $got vs eval $want"; fi
    # the wave bound: no row may exceed L w cos(theta) cos(alpha) / (2 pi n) (SPEC §1)
    pycheck "Python example: every speed within the wave bound" "$TMP/out.txt" <<'PY'
import math, sys
L, a, n, th = 350.0, math.radians(60), 2, math.radians(22.5)
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) == 5 and f[1] in ("ok", "stuck"):
        bound = L * 2 * math.pi * float(f[0]) * math.cos(th) * math.cos(a) / (2 * math.pi * n)
        assert float(f[2]) <= bound, line
PY
    ;;
shell)
    rc=0
    SW="$SW" DESIGNS="$SRC/designs" bash "$SRC/examples/pipeline.sh" pipe >out.txt 2>"$TMP/err" || rc=$?
    expect_rc "shell example" 0
    for f in eval.json optimize/best.yaml study.db study.csv parts/parts.json report.html; do
        [ -s "pipe/$f" ] && ok "shell example wrote $f" || bad "shell example: no $f"
    done
    grep -q "paper-grid" pipe/report.html && ok "report shows the study database" || bad "report lacks the study"
    pycheck "shell example: the study's 22.5 deg, 1.5 rev/s case == sidewind eval; the 15 deg case moves as eval says" \
        "$TMP/pipe/study.csv" "$(eval_speed --slope 22.5 --rps 1.5)" "$TMP/pipe/eval.json" <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) > 643  # 441 grid + 200 LHS + 2 listed + the optimizer's
r = [r for r in rows if r["kind"] == "grid" and float(r["anchor.slope_deg"]) == 22.5 and float(r["motor.speed_rps"]) == 1.5][0]
assert abs(float(r["speed_mm_s"]) - float(sys.argv[2])) <= 1e-9 * float(sys.argv[2]), (r["speed_mm_s"], sys.argv[2])
e = json.load(open(sys.argv[3]))
r = [r for r in rows if r["kind"] == "list" and float(r["anchor.slope_deg"]) == 15][0]
# the paper's robot moves in its 15 deg hole (SPEC §8 finding 2)
assert not e["stuck"] and r["status"] == "ok", (e["stuck"], r["status"])
assert abs(float(r["speed_mm_s"]) - e["speed_mm_s"]) <= 1e-9 * e["speed_mm_s"], (r["speed_mm_s"], e["speed_mm_s"])
PY
    ;;
*)
    echo "usage: check_examples.sh c|python|shell" >&2
    exit 2
    ;;
esac
finish
