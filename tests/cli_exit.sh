#!/usr/bin/env bash
# The exit-status rule of docs/cli.md, held over every command (issue 19,
# finding 10): 0 ok; 1 runtime, every write failure included (a full disk,
# an output under a file, a database another process writes, no steady
# state); 2 usage or input; 130 interrupted.
#
# Each row runs one command and checks its status and the first word of its
# message.  Write failures are made without root's blind spots (root writes
# into read-only folders): /dev/full (ENOSPC: the system's own full disk),
# and an output path under a regular file (ENOTDIR).  Interrupts are made
# without a clock: the command starts with SIGINT already pending and
# blocked (a blocked signal stays pending across exec), and the CLI
# unblocks it when it installs its handler, so the signal arrives at that
# exact point, before any work, in every run.
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"

DESIGNS=$SRC/designs
PY=$(command -v python3)
cd "$TMP"
echo x >afile # a regular file: outputs "under" it cannot be written (ENOTDIR)

# row WANT WHAT ARGS...: run sidewind ARGS, expect exit WANT
row() {
    local want=$1 what=$2
    shift 2
    rc=0
    "$SW" "$@" >"$TMP/out" 2>"$TMP/err" || rc=$?
    expect_rc "$what" "$want"
    if [ "$want" -ne 0 ] && ! head -n 1 "$TMP/err" | grep -q '^sidewind: '; then
        bad "$what: no 'sidewind: ' message"
        show_err
    fi
}
# row_int WHAT ARGS...: interrupted (SIGINT pending from the start)
row_int() {
    local what=$1
    shift
    rc=0
    "$PY" -c 'import os, signal, sys
signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT])
os.kill(os.getpid(), signal.SIGINT)
os.execv(sys.argv[1], sys.argv[1:])' "$SW" "$@" >"$TMP/out" 2>"$TMP/err" || rc=$?
    expect_rc "$what" 130
    expect_err "$what: says so" "interrupted"
}

# small inputs of each kind
cat >study.yaml <<EOF
name: tiny
design: $DESIGNS/huang2023.yaml
terrains: [glass-beads-1mm]
objective: maximize speed
variables:
  motor.speed_rps: {min: 0.5, max: 3}
model: {n_phi: 24, n_psi: 4}
stop: {max_evaluations: 4}
global_samples: 2
cases:
  - list: [{motor.speed_rps: 1}, {motor.speed_rps: 2}]
EOF
cat >holes.yaml <<'EOF'
name: small
terrains:
  - {terrain: glass-beads-1mm, weight: 1}
k: 1
grid: {step_deg: 10, slope_min_deg: 10, slope_max_deg: 40}
EOF
cat >stuck.yaml <<'EOF'
name: heavy
mass_g: 50000
EOF
STL=$TMP/cube.stl # a 20 mm cube, binary STL (12 triangles, outward)
"$PY" - "$STL" <<'EOF_PY'
import struct, sys
v = [(x, y, z) for x in (0, 20) for y in (0, 20) for z in (0, 20)]
quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
with open(sys.argv[1], "wb") as f:
    f.write(b"cube".ljust(80, b" ") + struct.pack("<I", len(tris)))
    for t in tris:
        f.write(struct.pack("<3f", 0, 0, 0))
        for i in t:
            f.write(struct.pack("<3f", *v[i]))
        f.write(b"\0\0")
EOF_PY
CSV=$DESIGNS/experiments-synthetic.csv
COARSE=(--n-phi 24 --n-psi 4)
# the smallest drag calibrate accepts (4 cells a diameter: 0.3 s natively;
# the coarse 8 took 210 s of the valgrind stage under memcheck): the exit
# status is the check here, cli_calibrate checks what it computes
MPM=(--resolution 4 --speeds 100,260 --distance 1 --quiet)

# ---- 0: each command, working ------------------------------------------------------
row 0 "eval" eval --json "${COARSE[@]}"
row 0 "sweep" sweep --vary motor.speed_rps=1:2:1 "${COARSE[@]}"
row 0 "force" force "$STL" --json
row 0 "design show" design show
row 0 "design keys" design keys
row 0 "terrain list" terrain list
row 0 "terrain show" terrain show glass-beads-1mm
row 0 "terrain calibrate" terrain calibrate glass-beads-1mm "${MPM[@]}" -o cal.yaml
row 0 "terrain fit" terrain fit "$CSV" --fit dh_k "${COARSE[@]}" -o fit.yaml --quiet
row 0 "optimize" optimize study.yaml -o opt --no-sensitivities --quiet
row 0 "holes" holes holes.yaml -o holes --quiet
row 0 "export" export -o parts
row 0 "report" report "$DESIGNS/huang2023.yaml" -o report.html --no-renders "${COARSE[@]}"
row 0 "study" study study.yaml --db s.db --quiet
row 0 "study export" study export s.db --csv s.csv
row 0 "study info" study info s.db
row 0 "study merge" study merge m.db s.db
row 0 "validate" validate
row 0 "help" --help
row 0 "version" --version

# ---- 2: usage (an option no command has) and input (a file that is not there) --------
for c in eval sweep force "design show" "design keys" "terrain list" "terrain show" "terrain calibrate" \
    "terrain fit" optimize holes export report study "study export" "study info" "study merge" validate; do
    # shellcheck disable=SC2086 # the command's words
    row 2 "$c: unknown option" $c --no-such-option
done
row 2 "no command" no-such-command
row 2 "eval: missing design" eval nothere.yaml
row 2 "sweep: missing design" sweep nothere.yaml --vary motor.speed_rps=1:2:1
row 2 "force: missing mesh" force nothere.stl
row 2 "design show: missing design" design show nothere.yaml
row 2 "terrain show: missing terrain" terrain show nothere.yaml
row 2 "terrain calibrate: unknown terrain" terrain calibrate nothere "${MPM[@]}"
row 2 "terrain fit: missing experiments" terrain fit nothere.csv --fit dh_k
row 2 "optimize: missing study" optimize nothere.yaml
row 2 "holes: missing problem" holes nothere.yaml
row 2 "export: missing design" export nothere.yaml
row 2 "report: missing design" report nothere.yaml -o r.html
row 2 "study: missing study" study nothere.yaml
row 2 "study export: missing database" study export nothere.db --csv x.csv
row 2 "study info: missing database" study info nothere.db
row 2 "study merge: missing shard" study merge out.db nothere.db
row 2 "validate: missing design" validate nothere.yaml
row 2 "eval: value out of range" eval --slope 95
row 2 "sweep: fraction for an integer key" sweep --vary motor.coupling=1:2:0.5

# ---- 1: runtime -------------------------------------------------------------------
row 1 "eval: no steady state" eval stuck.yaml
for c in "eval --json" "sweep --vary motor.speed_rps=1:2:1" "force $STL" "design show" "design keys" \
    "terrain list" "terrain show glass-beads-1mm" "study info s.db" "validate"; do
    # shellcheck disable=SC2086
    stdout_full "$c" $c
done
row 1 "sweep --csv /dev/full" sweep --vary motor.speed_rps=1:2:1 --csv /dev/full
expect_err "sweep --csv /dev/full: the reason" "No space left on device"
row 1 "study export --csv /dev/full" study export s.db --csv /dev/full
expect_err "study export --csv /dev/full: the reason" "No space left on device"
row 1 "terrain calibrate -o under a file" terrain calibrate glass-beads-1mm "${MPM[@]}" -o afile/c.yaml
row 1 "terrain fit -o under a file" terrain fit "$CSV" --fit dh_k "${COARSE[@]}" -o afile/f.yaml --quiet
row 1 "optimize -o under a file" optimize study.yaml -o afile/opt --no-sensitivities --quiet
row 1 "holes -o under a file" holes holes.yaml -o afile/h --quiet
row 1 "export -o under a file" export -o afile/p
row 1 "report -o under a file" report "$DESIGNS/huang2023.yaml" -o afile/r.html --no-renders
row 1 "study --db under a file" study study.yaml --db afile/s.db --quiet
row 1 "study merge into a file's folder" study merge afile/m.db s.db
# a database another process is writing: its lock held (the pid is named)
"$PY" - "$TMP/busy.db.lock" "$SW" study study.yaml --db busy.db --quiet >"$TMP/out" 2>"$TMP/err" <<'EOF_PY' && rc=0 || rc=$?
import fcntl, os, subprocess, sys
with open(sys.argv[1], "w") as f:
    fcntl.lockf(f, fcntl.LOCK_EX)
    sys.exit(subprocess.run(sys.argv[2:]).returncode)
EOF_PY
expect_rc "study --db busy (locked by another process)" 1
expect_err "study --db busy: the other process" "is in use by process"

# ---- 130: interrupted, every command that computes -------------------------------
if [ -z "${SW_VALGRIND:-}" ]; then # (valgrind's own signal handling: not the CLI's)
    row_int "eval" eval "${COARSE[@]}"
    row_int "sweep" sweep --vary motor.speed_rps=1:2:1 "${COARSE[@]}"
    row_int "terrain calibrate" terrain calibrate glass-beads-1mm "${MPM[@]}" -o int-cal.yaml
    row_int "terrain fit" terrain fit "$CSV" --fit dh_k "${COARSE[@]}" -o int-fit.yaml --quiet
    row_int "optimize" optimize study.yaml -o int-opt --no-sensitivities --quiet
    row_int "holes" holes holes.yaml -o int-holes --quiet
    row_int "export" export -o int-parts
    row_int "report" report "$DESIGNS/huang2023.yaml" -o int.html --no-renders "${COARSE[@]}"
    row_int "study" study study.yaml --db int.db --quiet
    for f in int-cal.yaml int-fit.yaml int-opt int-holes int-parts/parts.json int.html; do
        if [ -e "$f" ]; then bad "interrupted: $f was written"; else ok "interrupted: no $f"; fi
    done
fi

finish
