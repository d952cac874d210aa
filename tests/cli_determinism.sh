#!/usr/bin/env bash
# Determinism (issue 8, docs/hardening.md): the same inputs give
# bit-identical outputs across runs and thread counts (OMP_NUM_THREADS=1
# vs 2, --jobs), for eval, sweep, force, optimize, report and export, except
# where the output records the run itself (wall time, the command line),
# which is compared after taking those fields out.  The one known exception
# is checked for what does hold: export with more than one thread writes the
# same solids (manifest identical: triangle counts, volumes, masses, checks)
# but CGAL's triangulation of the shell and tail anchor can differ in its
# diagonals and order (docs/hardening.md).  Runs against $SW.
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"

same() { # what file1 file2
    if cmp -s "$2" "$3"; then ok "$1: bit-identical"; else
        bad "$1: outputs differ"
        cmp "$2" "$3" | head -2 | sed 's/^/    /'
    fi
}
# out FILE THREADS ARGS...: $SW ARGS with OMP_NUM_THREADS=THREADS, stdout to FILE
out() {
    local f=$1 n=$2
    shift 2
    rc=0
    OMP_NUM_THREADS=$n "$SW" "$@" >"$f" 2>"$TMP/err" || rc=$?
    [ "$rc" -eq 0 ] || { bad "$* (OMP_NUM_THREADS=$n): exit $rc"; show_err; }
}

# ---- eval, sweep, force -----------------------------------------------------------
for sl in 15 22.5; do
    out "$TMP/e1" 1 eval --slope "$sl" --json
    out "$TMP/e1b" 1 eval --slope "$sl" --json
    out "$TMP/e2" 2 eval --slope "$sl" --json
    same "eval --slope $sl, two runs" "$TMP/e1" "$TMP/e1b"
    same "eval --slope $sl, 1 vs 2 threads" "$TMP/e1" "$TMP/e2"
done
sweep_args=(sweep --vary anchor.slope_deg=15:30:7.5 --vary motor.speed_rps=1:2:0.5)
out "$TMP/s1" 1 "${sweep_args[@]}"
out "$TMP/s2" 2 "${sweep_args[@]}"
out "$TMP/s3" 2 "${sweep_args[@]}" --jobs 2
same "sweep, 1 vs 2 threads" "$TMP/s1" "$TMP/s2"
same "sweep, --jobs 2" "$TMP/s1" "$TMP/s3"
python3 - "$TMP/box.stl" <<'PY'
import struct, sys
# a 20 x 10 x 6 mm box, outward winding
v = [(x, y, z) for x in (0, 20) for y in (0, 10) for z in (-3, 3)]
q = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
t = [tri for a, b, c, d in q for tri in ((a, b, c), (a, c, d))]
with open(sys.argv[1], "wb") as f:
    f.write(b"box".ljust(80, b" ") + struct.pack("<I", len(t)))
    for tri in t:
        f.write(struct.pack("<3f", 0, 0, 0))
        for i in tri: f.write(struct.pack("<3f", *v[i]))
        f.write(b"\0\0")
PY
out "$TMP/f1" 1 force "$TMP/box.stl" --json --velocity 10,2,-1 --omega 0.1,0,0.3
out "$TMP/f2" 2 force "$TMP/box.stl" --json --velocity 10,2,-1 --omega 0.1,0,0.3
same "force, 1 vs 2 threads" "$TMP/f1" "$TMP/f2"

if [ -n "${SW_VALGRIND:-}" ]; then
    # under valgrind the rest (optimize, report, export) is minutes per run;
    # valgrind's point is memory errors, which the other tests cover there
    finish
    exit $?
fi

# ---- optimize: the same seed gives the same history ----------------------------------
for n in 1 2; do
    out "$TMP/o$n.out" "$n" optimize "$SRC/designs/study-paper-robot.yaml" -o "$TMP/o$n" --quiet
done
same "optimize best.yaml, 1 vs 2 threads" "$TMP/o1/best.yaml" "$TMP/o2/best.yaml"
same "optimize history.csv, 1 vs 2 threads" "$TMP/o1/history.csv" "$TMP/o2/history.csv"
grep -v '"wall_time_s"' "$TMP/o1/summary.json" >"$TMP/o1.sum"
grep -v '"wall_time_s"' "$TMP/o2/summary.json" >"$TMP/o2.sum"
same "optimize summary.json without wall_time_s, 1 vs 2 threads" "$TMP/o1.sum" "$TMP/o2.sum"

# ---- report: the page, less the line of timings and the command line ---------------------
for n in 1 2; do
    mkdir -p "$TMP/r$n"
    (cd "$TMP/r$n" && SOURCE_DATE_EPOCH=0 OMP_NUM_THREADS=$n "$SW" report -o page.html --no-renders -q) || bad "report ($n threads)"
    sed -e 's/<p class="note">sidewind [^<]*//' "$TMP/r$n/page.html" >"$TMP/r$n.cut"
done
same "report page (timings cut), 1 vs 2 threads" "$TMP/r1.cut" "$TMP/r2.cut"

# ---- export -------------------------------------------------------------------------------
for k in a b; do
    OMP_NUM_THREADS=1 "$SW" export -o "$TMP/x1$k" >/dev/null 2>"$TMP/err" || bad "export 1 thread"
done
# every file written (the rod in its segments, the slicer settings)
n=0
for p in "$TMP"/x1a/*.stl "$TMP"/x1a/*.ini; do
    [ -e "$p" ] || continue
    f=$(basename "$p")
    n=$((n + 1))
    same "export $f, two runs on 1 thread" "$p" "$TMP/x1b/$f"
done
[ "$n" -ge 10 ] && ok "export wrote $n part and settings files" || bad "export wrote $n part and settings files, want >= 10"

same "export parts.json, two runs on 1 thread" "$TMP/x1a/parts.json" "$TMP/x1b/parts.json"
OMP_NUM_THREADS=2 "$SW" export -o "$TMP/x2" >/dev/null 2>"$TMP/err" || bad "export 2 threads"
# the manifest holds file names, triangle counts, volumes, masses, boxes and
# checks: the same solids; the per-part build time is the one run field
pycheck "export on 2 threads: the same manifest as on 1 (less build times)" "$TMP/x1a/parts.json" "$TMP/x2/parts.json" <<'PY'
import json, sys
def load(p):
    m = json.load(open(p))
    def strip(o):
        if isinstance(o, dict): return {k: strip(v) for k, v in o.items() if "second" not in k and "time" not in k}
        if isinstance(o, list): return [strip(v) for v in o]
        return o
    return strip(m)
a, b = load(sys.argv[1]), load(sys.argv[2])
assert a == b, "manifests differ"
PY

finish
