#!/usr/bin/env bash
# Runs one example (c, python or shell) as a test and checks one of its
# numbers against `sidewind eval` (the same solver on the same inputs gives
# the same bits; eval's JSON rounds to 10 significant digits, hence a
# relative tolerance of 1e-9).  Used by tests/study.cmake:
#   SW=... EXAMPLE_C=... SW_PYTHON=... bash examples/check_examples.sh c|c-pkgconfig|python|shell
# (synth, issue 14: EXAMPLE_SYNTH=... regenerates designs/experiments-synthetic.csv
# and checks it against the shipped file and, without noise, against eval)
set -uo pipefail
source "$(dirname "$0")/../tests/lib_cli.sh"
cd "$TMP" || exit 1

# close A B: |A - B| <= 1e-9 |B|
close() { python3 -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(abs(a - b) > 1e-9 * abs(b))" "$1" "$2"; }
eval_speed() { "$SW" eval "$@" --json | python3 -c "import json, sys; print(json.load(sys.stdin)['speed_mm_s'])"; }

case "${1:-}" in
c | c-pkgconfig)
    if [ "$1" = c-pkgconfig ]; then
        # issue 17: built as a user builds it, against the staged install with
        # pkg-config's flags (whose Libs carry -Wl,-rpath), and run with no
        # LD_LIBRARY_PATH: the rpath alone finds libsidewind.so.0
        stage=$(dirname "$(dirname "$SW")")
        rc=0
        flags=$(PKG_CONFIG_PATH="$stage/lib/pkgconfig" pkg-config --cflags --libs sidewind 2>"$TMP/err") || rc=$?
        expect_rc "pkg-config --cflags --libs sidewind" 0
        rc=0
        # shellcheck disable=SC2086 # word splitting of the flags is wanted
        cc -std=c17 ${EXAMPLE_CFLAGS:-} "$SRC/examples/study_api.c" $flags -o study_api 2>"$TMP/err" || rc=$?
        expect_rc "C example builds with pkg-config's flags" 0
        readelf -d study_api | grep -E 'R(UN)?PATH' | grep -q "$stage/lib" \
            && ok "C example: its rpath is the installed libdir" || bad "C example: no rpath to $stage/lib"
        EXAMPLE_C=$TMP/study_api
        unset LD_LIBRARY_PATH
    fi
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
    # the package's interpreter (SW_PYTHON: the venv of tests/python/run.sh)
    env -u SIDEWIND_LIB "${SW_PYTHON:-python3}" "$SRC/examples/sweep.py" 11 >out.txt 2>"$TMP/err" || rc=$?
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
synth)
    # issue 14: the generator of the shipped synthetic experiments
    truth="$SRC/designs/terrains/synthetic-truth.yaml"
    shipped="$SRC/designs/experiments-synthetic.csv"
    rc=0
    "${EXAMPLE_SYNTH:?}" "$truth" 14 1 >gen.csv 2>"$TMP/err" || rc=$?
    expect_rc "synthetic experiments: seed 14, noise 1" 0
    rc=0
    "$EXAMPLE_SYNTH" "$truth" 14 0 >exact.csv 2>"$TMP/err" || rc=$?
    expect_rc "synthetic experiments: noise 0" 0
    rc=0
    "$EXAMPLE_SYNTH" "$truth" 14 >/dev/null 2>"$TMP/err" || rc=$?
    expect_rc "synthetic experiments: a missing argument" 2
    # the shipped file is the generator's output: the same header and flags,
    # every number within 1e-4 mm/s, one unit of the printed 4th decimal (a
    # platform's libm may round log/cos differently in the last bit, which
    # can move a printed digit by one); the '#' comments are not compared
    pycheck "synthetic experiments: the shipped file is the generator's output (seed 14, noise 1)" \
        "$shipped" "$TMP/gen.csv" <<'PY'
import sys
def rows(path):
    lines = [l.rstrip("\n") for l in open(path)]
    return lines, [l.split(",") for l in lines if l and not l.startswith("#")]
comments, a = rows(sys.argv[1])
_, b = rows(sys.argv[2])
text = "\n".join(l for l in comments if l.startswith("#"))
assert "SYNTHETIC" in text and "not a measurement" in text and "seed 14 and noise scale 1" in text, text
assert a[0] == "design,slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials,stuck".split(","), a[0]
assert a[0] == b[0] and len(a) == len(b) == 13, (len(a), len(b))
for ra, rb in zip(a[1:], b[1:]):
    assert len(ra) == len(rb) == 7, (ra, rb)
    assert ra[0] == rb[0] == "" and ra[6] == rb[6] and ra[6] in ("true", "false"), (ra, rb)
    for x, y in zip(ra[1:6], rb[1:6]):
        assert abs(float(x) - float(y)) <= 1.0001e-4, (ra, rb)
PY
    # the exact rows against sidewind eval, an independent path to the same
    # model (the CLI's loaders and solve): the same stuck verdicts; moving
    # speeds within 0.5e-4 (the example rounds to 4 decimals) + 1e-8 (eval's
    # 10 significant digits of a speed under 100 mm/s); sd = 0.3 + 0.08 v
    while IFS=, read -r _ slope rps _ _ _ _; do
        "$SW" eval --terrain "$truth" --slope "$slope" --rps "$rps" --json >>evals.json 2>"$TMP/err"
    done < <(grep -v '^#' exact.csv | tail -n +2)
    pycheck "synthetic experiments: noise 0 gives sidewind eval's speeds and stuck verdicts, 12 conditions" \
        "$TMP/exact.csv" "$TMP/evals.json" <<'PY'
import json, sys
rows = [l.rstrip("\n").split(",") for l in open(sys.argv[1]) if not l.startswith("#")][1:]
text = open(sys.argv[2]).read()  # eval's JSON objects one after the other, each over many lines
dec, i, evals = json.JSONDecoder(), 0, []
while i < len(text):
    while i < len(text) and text[i].isspace(): i += 1
    if i < len(text):
        e, i = dec.raw_decode(text, i)
        evals.append(e)
want = [(s, 1.5) for s in (0, 7.5, 15, 22.5, 30)] + [(15, m) for m in (0.5, 0.75, 1.0, 2.0, 2.5, 3.0, 3.5)]
assert [(float(r[1]), float(r[2])) for r in rows] == want, rows
assert len(evals) == 12, len(evals)
for r, e in zip(rows, evals):
    assert e["slope_deg"] == float(r[1]) and e["motor_rps"] == float(r[2]), (r, e["slope_deg"], e["motor_rps"])
    assert int(r[5]) == 5, r
    assert (r[6] == "true") == e["stuck"], (r, e["stuck"])
    if e["stuck"]:
        assert float(r[3]) == 0 and float(r[4]) == 0, r
    else:
        v = e["speed_mm_s"]
        assert abs(float(r[3]) - v) <= 0.5e-4 + 1e-8, (r, v)
        assert abs(float(r[4]) - (0.3 + 0.08 * v)) <= 0.5e-4 + 1e-8, (r, v)
PY
    # the shipped noise has the documented size: z = (mean - v) / (sd/sqrt 5)
    # over the k moving rows is chi^2 with k degrees of freedom; its 0.1 %
    # and 99.9 % quantiles by Wilson-Hilferty (accurate to ~1 % for k >= 5,
    # far inside the band) bound the sum of z^2
    pycheck "synthetic experiments: the shipped noise is N(0, sd/sqrt(5)) by a chi^2 test (0.1 %..99.9 %)" \
        "$shipped" "$TMP/exact.csv" <<'PY'
import math, sys
rd = lambda p: [l.rstrip("\n").split(",") for l in open(p) if not l.startswith("#")][1:]
a, b = rd(sys.argv[1]), rd(sys.argv[2])
zs = [(float(x[3]) - float(y[3])) / (float(y[4]) / math.sqrt(5)) for x, y in zip(a, b) if y[6] == "false"]
k = len(zs)
assert k >= 5, k
q = lambda z: k * (1 - 2 / (9 * k) + z * math.sqrt(2 / (9 * k))) ** 3
s = sum(z * z for z in zs)
assert q(-3.090) < s < q(3.090), (s, q(-3.090), q(3.090))
assert all(x[3] == "0.0000" and x[4] == "0.0000" for x in a if x[6] == "true"), a
PY
    ;;
*)
    echo "usage: check_examples.sh c|c-pkgconfig|python|shell|synth" >&2
    exit 2
    ;;
esac
finish
