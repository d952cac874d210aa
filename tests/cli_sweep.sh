#!/usr/bin/env bash
# End-to-end tests of `sidewind sweep` against the installed binary ($SW,
# set by ctest).
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"
DATA=$SRC/tests/data/cli

# expect_input_error WHAT ARGS...: exit 2, "sidewind: " message, no result on
# stdout, and no CSV (nor temporary file) left in $TMP/csvdir
expect_input_error() {
    rm -rf "$TMP/csvdir"
    mkdir "$TMP/csvdir"
    expect_rejected "$1" 'speed|sinkage|slope_deg,' "${@:2}"
    if [ -z "$(ls -A "$TMP/csvdir")" ]; then ok "$1: no file written"; else
        bad "$1: left $(ls -A "$TMP/csvdir" | tr '\n' ' ')"
    fi
}

run sweep --help
expect_rc "sweep --help" 0
expect_out "sweep --help" "usage: sidewind sweep"
expect_out "sweep --help" "--vary"
expect_out "sweep --help" "--csv"

# ---- one key, to a CSV file -----------------------------------------------------
mkdir "$TMP/one"
run sweep --vary anchor.slope_deg=0:30:7.5 --csv "$TMP/one/slope.csv"
expect_rc "sweep slope 0:30:7.5 --csv" 0
if [ "$(ls -A "$TMP/one")" = "slope.csv" ]; then ok "sweep --csv: only the CSV in its directory (no temp file)"; else
    bad "sweep --csv: directory holds: $(ls -A "$TMP/one" | tr '\n' ' ')"
fi
if grep -qiE 'speed|slope_deg,' "$TMP/out"; then bad "sweep --csv: table also on stdout"; else ok "sweep --csv: nothing on stdout"; fi

# the same cases one by one with eval
eval_files=()
for s in 0 7.5 15 22.5 30; do
    run eval --slope "$s" --json
    expect_rc "eval --slope $s --json" 0
    cp "$TMP/out" "$TMP/eval$s.json"
    eval_files+=("$TMP/eval$s.json")
done

pycheck "sweep CSV: header = the varied key, then eval's JSON keys" "$TMP/one/slope.csv" "$TMP/eval15.json" <<'EOF'
import csv, json, sys
rows = list(csv.reader(open(sys.argv[1])))
head = rows[0]
assert head[0] == "anchor.slope_deg", head[0]
assert len(set(head)) == len(head), f"duplicate columns {head}"
j = json.load(open(sys.argv[2]))
need = ["speed_mm_s", "heading_deg", "lateral_speed_mm_s", "axial_speed_mm_s", "body_lengths_per_cycle",
        "ride_height_mm", "sinkage_mm", "wave_bound_mm_s", "exceeds_wave_bound", "power_W", "torque_Nm",
        "cost_of_transport", "stuck", "converged", "iterations", "residual_N", "slope_deg", "motor_rps",
        "roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"]
missing = [k for k in need if k not in head]
assert not missing, f"header lacks {missing}"
# the columns eval also has come in eval's order
common = [k for k in head[1:] if k in j]
assert common == [k for k in j if k in common], f"order differs from eval --json: {common}"
EOF

pycheck "sweep CSV: has every key the issue lists for eval (incl. slope_in_hole_set, terrain)" "$TMP/one/slope.csv" <<'EOF'
import csv, sys
head = next(csv.reader(open(sys.argv[1])))
issue = ["speed_mm_s", "heading_deg", "lateral_speed_mm_s", "axial_speed_mm_s", "body_lengths_per_cycle",
         "ride_height_mm", "sinkage_mm", "wave_bound_mm_s", "exceeds_wave_bound", "power_W", "torque_Nm",
         "cost_of_transport", "stuck", "converged", "iterations", "residual_N", "slope_deg", "motor_rps",
         "terrain", "slope_in_hole_set"]
missing = [k for k in issue if k not in head]
assert not missing, f"header lacks {missing}"
EOF

pycheck "sweep CSV: 5 rows, slopes 0 7.5 15 22.5 30, all converged" "$TMP/one/slope.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 5, f"{len(rows)} rows"
assert [float(r["anchor.slope_deg"]) for r in rows] == [0, 7.5, 15, 22.5, 30], [r["anchor.slope_deg"] for r in rows]
for r in rows:
    assert float(r["slope_deg"]) == float(r["anchor.slope_deg"]), r["slope_deg"]
    assert float(r["motor_rps"]) == 1.5, r["motor_rps"]
    assert r["converged"].strip().lower() in ("1", "true"), f"converged = {r['converged']!r}"
    assert r["exceeds_wave_bound"].strip().lower() in ("0", "false"), r["exceeds_wave_bound"]
EOF

pycheck "sweep CSV: every row's speed equals eval --slope X (1e-9 relative)" "$TMP/one/slope.csv" "${eval_files[@]}" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
evs = [json.load(open(f)) for f in sys.argv[2:]]
assert len(rows) == len(evs), (len(rows), len(evs))
for r, e in zip(rows, evs):
    assert float(r["anchor.slope_deg"]) == e["slope_deg"]
    for k in ["speed_mm_s", "sinkage_mm", "lateral_speed_mm_s", "wave_bound_mm_s"]:
        a, b = float(r[k]), e[k]
        assert abs(a - b) <= 1e-9 * max(abs(a), abs(b)), f"slope {e['slope_deg']}: {k} sweep {a} eval {b}"
    # the moments: the same solve, so eval's 10 digits are the sweep's value rounded
    for k in ["roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"]:
        if e[k] is None:
            assert r[k] == "", f"slope {e['slope_deg']}: {k} sweep {r[k]!r}, eval null"
        else:
            assert float("%.10g" % float(r[k])) == e[k], f"slope {e['slope_deg']}: {k} sweep {r[k]} eval {e[k]}"
    st = r["stuck"].strip().lower() in ("1", "true")
    assert st == e["stuck"], f"slope {e['slope_deg']}: stuck sweep {r['stuck']} eval {e['stuck']}"
EOF

pycheck "sweep CSV: stuck at 0 deg, moving at 30 deg" "$TMP/one/slope.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert rows[0]["stuck"].strip().lower() in ("1", "true") and float(rows[0]["speed_mm_s"]) == 0
assert rows[-1]["stuck"].strip().lower() in ("0", "false") and float(rows[-1]["speed_mm_s"]) > 0
EOF

# an existing CSV is replaced
run sweep --vary anchor.slope_deg=20:30:10 --csv "$TMP/one/slope.csv"
expect_rc "sweep --csv over an existing file" 0
pycheck "sweep --csv over an existing file: replaced (2 rows)" "$TMP/one/slope.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2, len(rows)
EOF
if [ "$(ls -A "$TMP/one")" = "slope.csv" ]; then ok "sweep --csv over an existing file: no temp file"; else
    bad "sweep --csv over an existing file: directory holds: $(ls -A "$TMP/one" | tr '\n' ' ')"
fi

# ---- two keys ----------------------------------------------------------------------
run sweep --vary anchor.slope_deg=20:30:5 --vary motor.speed_rps=1:2:0.5 --csv "$TMP/two.csv"
expect_rc "sweep two keys" 0
pycheck "sweep two keys: 9 rows over the 3 x 3 grid, both keys first" "$TMP/two.csv" <<'EOF'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
head, rows = rows[0], rows[1:]
assert head[:2] == ["anchor.slope_deg", "motor.speed_rps"], head[:2]
assert len(rows) == 9, f"{len(rows)} rows"
grid = sorted((float(r[0]), float(r[1])) for r in rows)
assert grid == sorted((s, w) for s in (20, 25, 30) for w in (1, 1.5, 2)), grid
d = [dict(zip(head, r)) for r in rows]
for r in d:
    assert float(r["slope_deg"]) == float(r["anchor.slope_deg"]) and float(r["motor_rps"]) == float(r["motor.speed_rps"]), r
EOF
# one cell against eval
run eval --slope 25 --rps 1.5 --json
expect_rc "eval --slope 25 --rps 1.5" 0
cp "$TMP/out" "$TMP/e25.json"
pycheck "sweep two keys: the (25, 1.5) row equals eval --slope 25 --rps 1.5" "$TMP/two.csv" "$TMP/e25.json" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
e = json.load(open(sys.argv[2]))
r = [r for r in rows if float(r["anchor.slope_deg"]) == 25 and float(r["motor.speed_rps"]) == 1.5]
assert len(r) == 1, len(r)
a, b = float(r[0]["speed_mm_s"]), e["speed_mm_s"]
assert abs(a - b) <= 1e-9 * max(abs(a), abs(b)), (a, b)
EOF

# ---- to stdout -----------------------------------------------------------------------
run sweep --vary anchor.slope_deg=0:30:7.5
expect_rc "sweep to stdout" 0
cp "$TMP/out" "$TMP/stdout.csv"
pycheck "sweep to stdout: a CSV of 5 rows, same as the file" "$TMP/stdout.csv" <<'EOF'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
assert rows[0][0] == "anchor.slope_deg" and "speed_mm_s" in rows[0], rows[0][:3]
assert len(rows) == 6, f"{len(rows)} lines"
assert all(len(r) == len(rows[0]) for r in rows), "ragged rows"
EOF

# a design file and a terrain
run sweep "$DATA/slope22.yaml" --vary anchor.slope_deg=20:25:5 --terrain poppy-seeds-cp --jobs 2
expect_rc "sweep DESIGN --terrain poppy-seeds-cp --jobs 2" 0
cp "$TMP/out" "$TMP/cp.csv"
run eval "$DATA/slope22.yaml" --slope 25 --terrain poppy-seeds-cp --json
expect_rc "eval DESIGN --slope 25 --terrain poppy-seeds-cp" 0
cp "$TMP/out" "$TMP/cp25.json"
pycheck "sweep DESIGN --terrain: uses the design's 2 rev/s and the terrain" "$TMP/cp.csv" "$TMP/cp25.json" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
e = json.load(open(sys.argv[2]))
assert len(rows) == 2 and all(float(r["motor_rps"]) == 2 for r in rows), [r["motor_rps"] for r in rows]
a, b = float(rows[1]["speed_mm_s"]), e["speed_mm_s"]
assert abs(a - b) <= 1e-9 * max(abs(a), abs(b)), (a, b)
EOF

# cases without a steady state: a row that says so, with no made-up numbers
run sweep "$DATA/heavy.yaml" --vary anchor.slope_deg=15:30:15 --csv "$TMP/heavy.csv"
if [ "$rc" -eq 0 ] || [ "$rc" -eq 1 ]; then ok "sweep heavy.yaml: exit $rc (a table, not an input error)"; else
    bad "sweep heavy.yaml: exit $rc"; show_err; fi
pycheck "sweep heavy.yaml: rows say no steady state, give no speed, sinkage or power" "$TMP/heavy.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2, len(rows)
for r in rows:
    assert r["converged"].strip().lower() in ("0", "false"), f"converged = {r['converged']!r}"
    for k in ["speed_mm_s", "lateral_speed_mm_s", "axial_speed_mm_s", "ride_height_mm", "sinkage_mm", "power_W",
              "roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"]:
        assert r[k].strip() in ("", "nan", "NaN", "null"), f"{k} = {r[k]!r} although no steady state exists"
EOF

# ---- bad input: exit 2, a "sidewind: " message, no file --------------------------------
C=$TMP/csvdir/x.csv
expect_input_error "sweep without --vary" sweep --csv "$C"
expect_input_error "sweep --bogus" sweep --vary anchor.slope_deg=0:30:5 --bogus --csv "$C"
expect_err "sweep --bogus" "--bogus"
expect_input_error "sweep --vary without '='" sweep --vary anchor.slope_deg --csv "$C"
expect_input_error "sweep --vary unknown key" sweep --vary anchor.slop_deg=0:30:5 --csv "$C"
expect_err "sweep --vary unknown key" "anchor.slop_deg"
expect_err "sweep --vary unknown key" "did you mean 'anchor.slope_deg'"
expect_input_error "sweep --vary STOP < START" sweep --vary anchor.slope_deg=30:0:5 --csv "$C"
expect_input_error "sweep --vary step 0" sweep --vary anchor.slope_deg=0:30:0 --csv "$C"
expect_input_error "sweep --vary step -5" sweep --vary anchor.slope_deg=0:30:-5 --csv "$C"
expect_input_error "sweep --vary not numbers" sweep --vary anchor.slope_deg=0:abc:5 --csv "$C"
expect_input_error "sweep --vary two numbers" sweep --vary anchor.slope_deg=0:30 --csv "$C"
expect_input_error "sweep --vary out of range (90 deg)" sweep --vary anchor.slope_deg=60:90:15 --csv "$C"
expect_input_error "sweep --vary rps 0" sweep --vary motor.speed_rps=0:2:1 --csv "$C"
expect_input_error "sweep three --vary" sweep --vary anchor.slope_deg=0:30:15 --vary motor.speed_rps=1:2:1 \
    --vary mass_g=200:300:100 --csv "$C"
expect_input_error "sweep the same key twice" sweep --vary anchor.slope_deg=0:30:15 --vary anchor.slope_deg=0:30:15 --csv "$C"
expect_input_error "sweep missing design" sweep "$TMP/no-such.yaml" --vary anchor.slope_deg=0:30:15 --csv "$C"
expect_input_error "sweep YAML error" sweep "$DATA/bad_yaml.yaml" --vary anchor.slope_deg=0:30:15 --csv "$C"
expect_err "sweep YAML error" "bad_yaml.yaml:4:2: "
expect_input_error "sweep unknown terrain" sweep --vary anchor.slope_deg=0:30:15 --terrain glass-beads --csv "$C"
expect_err "sweep unknown terrain" "did you mean 'glass-beads-1mm'"
expect_input_error "sweep --n-phi 3" sweep --vary anchor.slope_deg=0:30:15 --n-phi 3 --csv "$C"
t0=$(date +%s)
expect_input_error "sweep --n-phi 100000000 --n-psi 1000" sweep --vary anchor.slope_deg=0:30:15 \
    --n-phi 100000000 --n-psi 1000 --csv "$C"
expect_err_re "sweep --n-phi 100000000 --n-psi 1000" '[0-9] ?(GiB|GB|MiB|MB|TiB|TB|bytes)'
if [ $(($(date +%s) - t0)) -le 10 ]; then ok "sweep: huge resolution refused quickly"; else bad "sweep: huge resolution took $(($(date +%s) - t0)) s"; fi
expect_input_error "sweep --jobs 0" sweep --vary anchor.slope_deg=0:30:15 --jobs 0 --csv "$C"
# an output that cannot be written is a runtime failure (exit 1, README), found before any case is computed
run sweep --vary anchor.slope_deg=0:30:7.5 --csv /nonexistent/dir/x.csv
expect_rc "sweep --csv into a missing directory" 1
expect_err "sweep --csv into a missing directory" "/nonexistent/dir/x.csv"

# a failed sweep leaves an existing CSV alone
mkdir -p "$TMP/keep"
echo "old" >"$TMP/keep/k.csv"
run sweep --vary anchor.slope_deg=60:90:15 --csv "$TMP/keep/k.csv"
expect_rc "failed sweep over an existing CSV" 2
if [ "$(cat "$TMP/keep/k.csv")" = "old" ] && [ "$(ls -A "$TMP/keep")" = "k.csv" ]; then
    ok "failed sweep: existing CSV untouched, no temp file"; else bad "failed sweep: existing CSV changed or temp file left"; fi

finish
