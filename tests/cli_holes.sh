#!/usr/bin/env bash
# End-to-end tests of `sidewind holes` (issue 16) against the installed
# binary ($SW, set by ctest): --help, a small problem (two terrains, a 5 deg
# grid, the design's motor speed: light enough for the valgrind stage)
# whose outputs parse, whose holes.yaml loads back with the chosen holes and
# exports an anchor with those holes (parts.json), whose grid.csv agrees
# with `sidewind eval` at a grid slope; the shipped three-terrain problem
# (not under valgrind: ~12000 steady solves); bad problem files and options
# (exit 2, file:line:col, did-you-mean); SIGINT (exit 130, nothing written).
set -euo pipefail

source "$(dirname "$0")/lib_cli.sh"
case $SW in */*) SW=$(cd "$(dirname "$SW")" && pwd)/$(basename "$SW") ;; esac

run holes --help
expect_rc "holes --help" 0
expect_out "holes --help" "usage: sidewind holes PROBLEM.yaml"
run --help
expect_out "sidewind --help lists holes" "holes PROBLEM.yaml"

cat >"$TMP/small.yaml" <<'EOF'
name: small
terrains:
  - {terrain: glass-beads-1mm, weight: 1}
  - {terrain: poppy-seeds-cp, weight: 1}
k: 2
grid: {step_deg: 5, slope_min_deg: 10, slope_max_deg: 70}
EOF
run holes "$TMP/small.yaml" -o "$TMP/small" --jobs 2
expect_rc "small problem" 0
expect_quiet "small problem (stderr is not a terminal: no progress line)"
expect_out "small problem" "holes          "
expect_out "small problem" "hole 3 "
if [ "$(ls -A "$TMP/small" | sort | tr '\n' ' ')" = "grid.csv holes.json holes.yaml " ]; then
    ok "small problem: grid.csv, holes.json, holes.yaml and nothing else"
else bad "small problem: folder holds $(ls -A "$TMP/small" | tr '\n' ' ')"; fi

pycheck "holes.json: k holes, one pick per terrain, the objective their weighted mean" "$TMP/small/holes.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
b = r["best"]
assert b["k"] == 2 and len(b["holes_deg"]) == 2 and b["holes_deg"] == sorted(b["holes_deg"]), b
assert len(b["terrains"]) == 2
for t in b["terrains"]:
    assert b["holes_deg"][t["hole"]] == t["slope_deg"], t
mean = sum(t["speed_mm_s"] for t in b["terrains"]) / 2  # weights 1, 1
assert abs(b["objective_mm_s"] - mean) <= 1e-9 * max(1, mean), (b["objective_mm_s"], mean)
assert r["next"]["k"] == 3 and abs(r["gain_mm_s"] - (r["next"]["objective_mm_s"] - b["objective_mm_s"])) < 1e-7  # 10 digits written
assert r["built"]["buildable"] is True
assert r["grid"]["max_rows"] >= 2 or abs(b["holes_deg"][1] - b["holes_deg"][0]) >= r["grid"]["gap_deg"] - 1e-9
EOF

# holes.yaml loads back (design show) with the holes of holes.json
run design show "$TMP/small/holes.yaml" --json
expect_rc "design show holes.yaml" 0
cp "$TMP/out" "$TMP/show.json"
pycheck "holes.yaml carries anchor.slope_holes_deg and a slope among them" "$TMP/show.json" "$TMP/small/holes.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
r = json.load(open(sys.argv[2]))
txt = json.dumps(d)
holes = r["best"]["holes_deg"]
def find(o, key):
    if isinstance(o, dict):
        for k, v in o.items():
            if k == key: return v
            f = find(v, key)
            if f is not None: return f
    return None
got = find(d, "slope_holes_deg")
assert got is not None and [round(x, 9) for x in got] == [round(x, 9) for x in holes], (got, holes)
s = find(d, "slope_deg")
assert any(abs(s - h) < 1e-9 for h in holes), (s, holes)
EOF

# the grid's speed at a grid slope equals eval's on the anchor with that hole alone
slope=$(python3 -c 'import csv,sys; rows=list(csv.DictReader(open(sys.argv[1]))); print(rows[4]["slope_deg"])' "$TMP/small/grid.csv")
run eval --set "anchor.slope_holes_deg=[$slope]" --set "anchor.slope_deg=$slope" --terrain poppy-seeds-cp --json
expect_rc "eval at a grid slope" 0
cp "$TMP/out" "$TMP/eval.json"
pycheck "grid.csv against sidewind eval (the same solve: 1e-9 relative)" "$TMP/small/grid.csv" "$TMP/eval.json" <<'EOF'
import csv, json, sys
row = list(csv.DictReader(open(sys.argv[1])))[4]
e = json.load(open(sys.argv[2]))
def find(o, key):
    if isinstance(o, dict):
        for k, v in o.items():
            if k == key: return v
            f = find(v, key)
            if f is not None: return f
    if isinstance(o, list):
        for v in o:
            f = find(v, key)
            if f is not None: return f
    return None
v = find(e, "speed_mm_s")
g = float(row["speed_mm_s:poppy-seeds-cp"])
assert v is not None and abs(v - g) <= 1e-9 * max(1, abs(g)), (v, g)
EOF

# the design exports, its head anchor with the chosen holes
run export "$TMP/small/holes.yaml" -o "$TMP/exp"
expect_rc "export holes.yaml" 0
expect_out "export holes.yaml" "anchors        the end shells pinned in the"
pycheck "parts.json lists the chosen holes, the slope's in use" "$TMP/exp/parts.json" "$TMP/small/holes.json" <<'EOF'
import json, sys
m = json.load(open(sys.argv[1]))
r = json.load(open(sys.argv[2]))
holes = r["best"]["holes_deg"]
got = [h["slope_deg"] for h in m["anchor_holes"]]
assert [round(x, 6) for x in got] == [round(x, 6) for x in holes], (got, holes)
assert sum(1 for h in m["anchor_holes"] if h["in_use"]) == 1
EOF

# the shipped problem: three terrains, k = 3 (not under memcheck)
if [ -z "${SW_VALGRIND:-}" ]; then
    # ~12000 solves: 21 s here on a loaded machine, three times that under
    # AddressSanitizer, so a limit of its own rather than run's 60 s
    rc=0
    "$SW" holes "$SRC/designs/holes-three-terrains.yaml" -o "$TMP/three" --quiet \
        >"$TMP/out" 2>"$TMP/err" || rc=$?
    expect_rc "shipped three-terrain problem" 0
    expect_out "shipped three-terrain problem" "on poppy-seeds-lp"
    pycheck "shipped problem: 3 holes, the 4th-hole pass, buildable" "$TMP/three/holes.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["best"]["k"] == 3 and r["next"]["k"] == 4 and r["built"]["buildable"] is True
assert all(t["speed_mm_s"] > 0 for t in r["best"]["terrains"])
EOF
fi

# SIGINT stops the run at its next progress report: exit 130, nothing written
if [ -n "${SW_VALGRIND:-}" ]; then delay=15; else delay=1.5; fi
rc=0
SW_VALGRIND_ALL=1 "$SW" holes "$SRC/designs/holes-three-terrains.yaml" -o "$TMP/int" --quiet >/dev/null 2>&1 & # the delay is memcheck's
pid=$!
sleep "$delay"
kill -INT "$pid" 2>/dev/null || true
wait "$pid" || rc=$?
[ "$rc" -eq 130 ] && ok "SIGINT: exit 130" || bad "SIGINT: exit $rc, want 130"
[ ! -e "$TMP/int" ] && ok "SIGINT: nothing written" || bad "SIGINT: output written"

# ---- errors -------------------------------------------------------------------------------
printf 'terrains: [glass-beads-1mm]\ngrid: {stepdeg: 1}\n' >"$TMP/typo.yaml"
expect_rejected "unknown grid key" 'holes  ' holes "$TMP/typo.yaml" -o "$TMP/typo"
expect_err_re "unknown grid key" "typo.yaml:2:[0-9]+: .*did you mean 'step_deg'"
[ ! -e "$TMP/typo" ] && ok "unknown grid key: nothing written" || bad "unknown grid key: output written"
printf 'terrains: [sand-of-mars]\n' >"$TMP/terrain.yaml"
expect_rejected "unknown terrain" 'holes  ' holes "$TMP/terrain.yaml"
expect_err "unknown terrain" "neither a preset"
expect_rejected "bad -k" 'holes  ' holes "$TMP/small.yaml" -k 0
expect_rejected "unknown option" 'holes  ' holes "$TMP/small.yaml" --frobnicate
expect_rejected "no file" 'holes  ' holes

finish
