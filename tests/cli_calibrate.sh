#!/usr/bin/env bash
# sidewind terrain calibrate (issue 7) at coarse resolution: a valid terrain
# file that `terrain show` loads back with the fitted dh_k, JSON
# measurements, snapshots, and exit 2 with a message for bad input.
set -u
source "$(dirname "$0")/lib_cli.sh"

# the smallest drags calibrate accepts (4 cells per diameter), two speeds,
# short: 0.3 s natively, plus 1.6 s for the --zeta plate.  This first run is
# the one the valgrind stage puts under memcheck (tests/lib_cli.sh), where
# it costs 80 s; at the coarse 8 cells it cost 4 minutes
SMALL=(--resolution 4 --speeds 100,260 --distance 1 --quiet)
FAST=(--resolution coarse --speeds 100,260 --distance 1 --quiet)

run terrain calibrate glass-beads-1mm "${SMALL[@]}" -o "$TMP/gb.yaml" --json --lambda --zeta \
    --snapshots "$TMP/png" --snapshot-format png --snapshot-every 0.2
expect_rc "calibrate preset, --lambda, --zeta, PNG snapshots" 0
expect_err "--zeta summary" "zeta from a"
p=$(ls "$TMP/png" 2>/dev/null | grep -c '\.png$')
if [ "$p" -ge 2 ] && head -c 4 "$TMP/png/settle_0000.png" | od -An -c | grep -q 'P   N   G'; then
    ok "PNG snapshots ($p)"; else bad "PNG snapshots: $p files"; fi
is_json "calibrate --json"
cp "$TMP/out" "$TMP/gb.json"
k=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["dh_k"])' "$TMP/out" 2>/dev/null)
res=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["dh_k_residual_mm"])' "$TMP/out" 2>/dev/null)
if [ -s "$TMP/gb.yaml" ]; then ok "output file written"; else bad "no output file"; fi
ls -a "$TMP" | grep -q '\.tmp' && bad "temp file left behind" || ok "no temp file left"

# the written terrain loads back and carries the fitted k and its residual
run terrain show "$TMP/gb.yaml" --json
expect_rc "terrain show of the output" 0
got=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["dh_k"])' "$TMP/out" 2>/dev/null)
if python3 -c 'import sys; a,b=float(sys.argv[1]),float(sys.argv[2]); sys.exit(0 if abs(a-b)<=1e-5*max(1,abs(a)) else 1)' "$k" "$got" 2>/dev/null
then ok "dh_k round-trips ($k)"; else bad "dh_k $got in the file, $k fitted"; fi
gotr=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["dh_k_residual_mm"])' "$TMP/out" 2>/dev/null)
if python3 -c 'import sys; a,b=float(sys.argv[1]),float(sys.argv[2]); sys.exit(0 if abs(a-b)<=1e-5*max(1,abs(a)) else 1)' "$res" "$gotr" 2>/dev/null
then ok "dh_k_residual_mm in terrain show --json ($gotr)"; else bad "residual: $gotr in show --json, $res fitted"; fi
run terrain show "$TMP/gb.yaml"
expect_out "residual in the file" "dh_k_residual_mm"
lj=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["lambda"])' "$TMP/gb.json" 2>/dev/null)
lf=$(sed -n 's/^lambda: *\([0-9.e+-]*\).*/\1/p' "$TMP/out")
if [ -n "$lj" ] && python3 -c 'import sys; a,b=float(sys.argv[1]),float(sys.argv[2]); sys.exit(0 if abs(a-b)<=1e-5*abs(a) and a != 1 else 1)' "$lj" "$lf"
then ok "--lambda wrote the fitted lambda ($lf)"; else bad "--lambda: JSON '$lj', file '$lf'"; fi
# --zeta rewrote zeta from the plate penetration
z=$(sed -n 's/^zeta_N_per_cm3: *\([0-9.e+-]*\).*/\1/p' "$TMP/out")
if python3 -c 'import sys; z=float(sys.argv[1]); sys.exit(0 if 0 < z < 10 and z != 0.33 else 1)' "$z" 2>/dev/null
then ok "--zeta wrote a fitted zeta ($z N/cm^3)"; else bad "--zeta: zeta_N_per_cm3 '$z'"; fi

expect_out "material in the file" "friction_angle_deg"
# the file calibrates again (the output is a valid input), at the coarse
# preset: natively in every stage (the same code as the run above, which
# the valgrind stage checks)
SW_SAVED=$SW
SW=$SW_NATIVE
run terrain calibrate "$TMP/gb.yaml" "${FAST[@]}" --speeds 260 --fit origin \
    --snapshots "$TMP/snaps" --snapshot-every 0.05
SW=$SW_SAVED
expect_rc "calibrate a calibrated file, coarse, snapshots" 0
expect_out "YAML on stdout without -o" "dh_k:"
run terrain calibrate poppy-seeds-cp --zeta "${FAST[@]}"
expect_rc "--zeta on an own coefficient set" 2
n=$(ls "$TMP/snaps" 2>/dev/null | grep -c '\.csv$')
if [ "$n" -ge 2 ]; then ok "snapshots written ($n)"; else bad "snapshots: $n files"; fi
head -1 "$TMP/snaps/settle_0000.csv" 2>/dev/null | grep -q '^x_m,y_m' && ok "snapshot CSV header" || bad "snapshot CSV header"

# Ctrl-C during a (default-resolution, minutes long) run: exit 130, no file.
# The signal goes once the first snapshot is written (the simulation is
# running, its handler installed), not after a number of seconds (under
# load the handler was not yet there)
rc=0
"$SW" terrain calibrate glass-beads-1mm -o "$TMP/int.yaml" --snapshots "$TMP/intsnap" --snapshot-every 0.01 \
    >"$TMP/out" 2>"$TMP/err" &
pid=$!
while [ -z "$(ls "$TMP/intsnap" 2>/dev/null)" ] && kill -0 "$pid" 2>/dev/null; do sleep 0.05; done
kill -INT "$pid" 2>/dev/null || true
wait "$pid" || rc=$?
expect_rc "SIGINT" 130
expect_err "SIGINT message" "interrupted"
if [ -e "$TMP/int.yaml" ] || ls -a "$TMP" | grep -q '^\.int'; then bad "SIGINT left a file"; else ok "SIGINT: nothing written"; fi

# bad input: exit 2 with a message, nothing written
run terrain calibrate no-such-terrain "${FAST[@]}" -o "$TMP/x.yaml"
expect_rc "unknown terrain" 2
expect_err "unknown terrain message" "no-such-terrain"
[ -e "$TMP/x.yaml" ] && bad "output written for bad input" || ok "nothing written for bad input"
run terrain calibrate glass-beads-1mm --speeds 100,-5
expect_rc "negative speed" 2
expect_err "speed message" "--speeds"
run terrain calibrate glass-beads-1mm --speeds 100
expect_rc "intercept fit with one speed" 2
expect_err "fit message" "2 speeds"
run terrain calibrate glass-beads-1mm --resolution 2
expect_rc "resolution too coarse" 2
run terrain calibrate glass-beads-1mm --cfl 1.5
expect_rc "cfl above 1" 2
run terrain calibrate glass-beads-1mm --resolution coarse --dt 0.01
expect_rc "dt above the stability bound" 2
expect_err "stability message" "stability bound"
run terrain calibrate glass-beads-1mm --bogus
expect_rc "unknown option" 2
run terrain calibrate
expect_rc "no terrain" 2
printf 'friction_angle_deg: 75\n' >"$TMP/bad.yaml"
run terrain calibrate "$TMP/bad.yaml" "${FAST[@]}"
expect_rc "friction angle out of range in the file" 2
expect_err "file position" "bad.yaml:1"
run terrain calibrate --help
expect_rc "help" 0
expect_out "help text" "--speeds"

finish
