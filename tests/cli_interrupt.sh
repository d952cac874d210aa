#!/usr/bin/env bash
# No lost or partial output (issue 8): a long sweep and a long export
# interrupted by SIGINT or SIGTERM leave no partial or temporary file, exit
# 130 and say what they finished; an output that cannot be written is a
# runtime failure (exit 1), never a silent loss.  Runs against $SW.
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"

# How long to let a command work before the signal.  The command must be
# past its start-up (signal handlers installed) and still far from done:
# under valgrind (SW_VALGRIND) start-up takes about 1.5 s idle: 5 s, and a
# signal that still comes too early is sent again after twice the delay
# (15 s made the interrupts 150 s of the valgrind stage).
if [ -n "${SW_VALGRIND:-}" ]; then delay=5; else delay=1.5; fi
stage_delay=$delay

# interrupt SIG ARGS...: start $SW ARGS, send SIG after $delay s, wait;
# sets rc, stdout in $TMP/out, stderr in $TMP/err.
# A background command of a non-interactive shell starts with SIGINT
# ignored; if the signal came before the program installed its handler (a
# loaded machine under valgrind: start-up took more than the delay), it was
# ignored and the run went on for hours.  env --default-signal starts it
# with the default action instead: a signal that early kills it (no
# "interrupted" message), and the run is tried again with twice the delay.
interrupt() {
    local sig=$1 d=$delay try pid
    shift
    for try in 1 2 3; do
        SW_VALGRIND_ALL=1 env --default-signal=INT,TERM,HUP "$SW" "$@" >"$TMP/out" 2>"$TMP/err" &
        pid=$!
        sleep "$d"
        local t_sig t_end
        t_sig=$(date +%s.%N)
        kill -s "$sig" "$pid" 2>/dev/null || true
        rc=0
        wait "$pid" || rc=$?
        t_end=$(date +%s.%N)
        # how long the stop took (printed, not checked: the machine's load decides)
        echo "# $1 SIG$sig: exit $rc $(awk -v a="$t_sig" -v b="$t_end" 'BEGIN { printf "%.3f", b - a }') s after the signal"
        grep -q "interrupted" "$TMP/err" && return 0
        [ "$rc" -eq $((128 + $(kill -l "$sig"))) ] || return 0 # it ended otherwise: the checks say how
        echo "# SIG$sig came before the handler was installed (try $try, ${d} s): again, with twice the delay"
        # what the killed run left is not the interrupted run's to clean up
        find "$TMP" -maxdepth 1 -name '.*.tmp-*' -delete
        d=$(awk -v d="$d" 'BEGIN { print 2 * d }')
    done
}

# ---- a long sweep -----------------------------------------------------------
# 15001 cases: ~5 s natively on 2 cores, minutes under valgrind
for sig in INT TERM; do
    csv="$TMP/sweep_$sig.csv"
    interrupt "$sig" sweep --vary anchor.slope_deg=0:30:0.002 --csv "$csv"
    expect_rc "sweep SIG$sig" 130
    expect_err_re "sweep SIG$sig" "^sidewind: interrupted after [0-9]+ of 15001 cases; nothing written to $csv\$"
    left=$(find "$TMP" -maxdepth 1 -name "sweep_$sig.csv*" | wc -l)
    if [ "$left" -eq 0 ]; then ok "sweep SIG$sig: no table, no temporary file"; else
        bad "sweep SIG$sig: left $(ls "$TMP"/sweep_"$sig".csv*)"
    fi
done
# to stdout: not a line of the table may come out (a cut table looks whole)
interrupt INT sweep --vary anchor.slope_deg=0:30:0.002
expect_rc "sweep to stdout SIGINT" 130
if [ ! -s "$TMP/out" ]; then ok "sweep to stdout SIGINT: nothing on stdout"; else bad "sweep to stdout SIGINT: stdout has $(wc -l <"$TMP/out") lines"; fi
# an earlier complete table survives an interrupted rerun (rename, not rewrite)
run sweep --vary anchor.slope_deg=0:30:15 --csv "$TMP/keep.csv"
expect_rc "sweep small table" 0
cp "$TMP/keep.csv" "$TMP/keep.ref"
interrupt TERM sweep --vary anchor.slope_deg=0:30:0.002 --csv "$TMP/keep.csv"
expect_rc "sweep over an old table, SIGTERM" 130
if cmp -s "$TMP/keep.csv" "$TMP/keep.ref"; then ok "the old table is untouched"; else bad "the old table changed"; fi

# ---- a long export ----------------------------------------------------------
# finer than the default tolerance: seconds of meshing per part.  export
# never runs under valgrind (tests/lib_cli.sh says why), so its timing is
# the same in every stage.
tol=0.002
delay=1.5
# An export's files are replaced together when all are written (issue 19):
# interrupted, it leaves nothing of its own, and an old export in the
# folder stays as it was, file for file.
run export -o "$TMP/export_old" --tolerance 0.05 --angle 20
expect_rc "export to keep" 0
cp -r "$TMP/export_old" "$TMP/export_ref"
for sig in INT TERM; do
    d="$TMP/export_$sig"
    interrupt "$sig" export -o "$d" --tolerance "$tol"
    expect_rc "export SIG$sig" 130
    expect_err_re "export SIG$sig" "^sidewind: interrupted: nothing written in $d/\$"
    if [ ! -e "$d" ] || [ -z "$(ls -A "$d")" ]; then ok "export SIG$sig: no file, no temporary file"; else
        bad "export SIG$sig: left $(ls -A "$d" | tr '\n' ' ')"
    fi
done
interrupt TERM export -o "$TMP/export_old" --tolerance "$tol"
expect_rc "export over an old one, SIGTERM" 130
if diff -r "$TMP/export_old" "$TMP/export_ref" >/dev/null; then ok "export over an old one, SIGTERM: the old export is untouched, file for file"
else bad "export over an old one, SIGTERM: the folder changed"; diff -r "$TMP/export_old" "$TMP/export_ref" | head -5; fi

# ---- a long terrain fit: nothing written ------------------------------------------
# a global search of 100000 evaluations: hours, interrupted after $delay s
for sig in INT TERM; do
    out="$TMP/fit_$sig.yaml"
    delay=$stage_delay # the export above set 1.5 s: under valgrind that is before the handler
    interrupt "$sig" terrain fit "$SRC/designs/experiments-synthetic.csv" --fit C,dh_k --global-evals 100000 -o "$out" --quiet
    expect_rc "terrain fit SIG$sig" 130
    expect_err "terrain fit SIG$sig" "interrupted; nothing written"
    if [ ! -e "$out" ] && ! ls -a "$TMP" | grep -q "fit_$sig.tmp"; then ok "terrain fit SIG$sig: no file, no temporary file"
    else bad "terrain fit SIG$sig: something was written"; ls -a "$TMP" | sed 's/^/    /'; fi
done

# ---- one policy for every command that computes (issue 19, finding 11) -----------
# SIGHUP as SIGINT and SIGTERM (a study died with 129 and left its WAL);
# optimize stopped by any of them at its next evaluation, nothing written
# (it installed no handler: 143 on TERM)
interrupt HUP sweep --vary anchor.slope_deg=0:30:0.002 --csv "$TMP/sweep_HUP.csv"
expect_rc "sweep SIGHUP" 130
expect_err "sweep SIGHUP" "interrupted after"
cat >"$TMP/long-study.yaml" <<STUDY
design: $SRC/designs/huang2023.yaml
objective: maximize speed
variables:
  anchor.slope_deg: {min: 0, max: 30}
  motor.speed_rps: {min: 0.5, max: 3}
cases:
  - lhs: {n: 200000}
STUDY
interrupt HUP study "$TMP/long-study.yaml" --db "$TMP/long.db" --quiet
expect_rc "study SIGHUP" 130
expect_err "study SIGHUP" "cases are done and saved in"
if ls "$TMP"/long.db-wal >/dev/null 2>&1; then bad "study SIGHUP: the WAL was left"; else ok "study SIGHUP: no WAL left"; fi
# the geometry study with 20 starts a combination: ~20 s natively, in
# small batches (a batch of evaluations finishes before the run stops: the
# progress report after it is where the signal is seen)
sed -e "s|^design: .*|design: $SRC/designs/huang2023.yaml|" -e 's/max_evaluations: [0-9]*/max_evaluations: 100000/' \
    "$SRC/designs/study-geometry.yaml" >"$TMP/long-opt.yaml"
echo "starts: 20" >>"$TMP/long-opt.yaml"
for sig in INT TERM; do
    interrupt "$sig" optimize "$TMP/long-opt.yaml" -o "$TMP/opt_$sig" --no-sensitivities --quiet
    expect_rc "optimize SIG$sig" 130
    expect_err_re "optimize SIG$sig" "^sidewind: interrupted after [0-9]+ evaluations; nothing written to $TMP/opt_$sig\$"
    if [ -z "$(ls -A "$TMP/opt_$sig" 2>/dev/null)" ]; then ok "optimize SIG$sig: nothing written"; else
        bad "optimize SIG$sig: left $(ls -A "$TMP/opt_$sig")"; fi
done

# ---- an output that cannot be written: exit 1 (runtime), not 2 -----------------
mkdir -p "$TMP/ro"
touch "$TMP/file"
run sweep --vary anchor.slope_deg=0:30:15 --csv "$TMP/file/table.csv"
expect_rc "sweep --csv into a file's path" 1
expect_err "sweep --csv into a file's path" "cannot write"
run export -o "$TMP/file/parts"
expect_rc "export -o under a file" 1
run optimize "$SRC/designs/study-paper-robot.yaml" -o "$TMP/file/opt" --max-evaluations 4 --quiet
expect_rc "optimize -o under a file" 1
# and an input that cannot be read stays an input error (2)
run eval "$TMP/missing.yaml"
expect_rc "eval of a missing file" 2

finish
