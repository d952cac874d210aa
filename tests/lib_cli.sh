# shellcheck shell=bash
# Helpers shared by the end-to-end tests tests/cli_*.sh; each sources it with
#   source "$(dirname "$0")/lib_cli.sh"
# after setting its shell options. (Named lib_cli.sh, not cli_lib.sh, so that
# tests/CMakeLists.txt, which runs every tests/cli_*.sh, does not run it.)
#
# Sets SW (the binary under test, from the environment), SRC (the source
# tree), TMP (a scratch directory, removed on exit) and the check counters;
# a script ends with `finish`.

SW=${SW:?set SW to the installed sidewind binary}
# shellcheck disable=SC2034 # used by the scripts
SRC=${SW_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/sw_$(basename "$0" .sh).XXXXXX")
trap 'rm -rf "$TMP"' EXIT

# SW_VALGRIND (scripts/test.sh sets it for its valgrind stage): a valgrind
# command line every run of $SW goes through.  $SW becomes a wrapper script,
# so that scripts calling "$SW" directly are covered too; valgrind writes to
# one log per process (never to the program's stderr, which tests read), and
# `finish` fails the script if any log shows an error or a definite leak.
# SW_VALGRIND_EVERY=N (scripts/test.sh: 4) samples: in each script the
# first run of each command (eval, sweep, study export, ...) and every N-th
# run go through valgrind, the others run natively; a representative subset
# of every script, sized so that the stage fits the CI's time.  A run with
# SW_VALGRIND_ALL=1 in its environment always goes through valgrind (one
# whose timing a test scales for memcheck: an interrupt after a delay).
# SW_TIMES_LOG=FILE appends each run's end time, start time and arguments
# of the runs under valgrind (to find what dominates the valgrind stage).
# Those runs are then children of the wrapper, not exec'd: a signal or a
# kill -9 the test sends reaches the wrapper, not the program, so that
# cli_interrupt, cli_calibrate's SIGINT and cli_exit's row_int cannot be
# timed this way (the runs of SW_NATIVE are not logged).
# OMP_WAIT_POLICY=passive: valgrind runs one thread at a time, and OpenMP
# threads spinning at a barrier would only burn time.
if [ -n "${SW_VALGRIND:-}" ]; then
    mkdir -p "$TMP/vg/bin" "$TMP/vg/log"
    SW_REAL=$(cd "$(dirname "$SW")" && pwd)/$(basename "$SW")
    # Not under valgrind: what runs CGAL's Boolean operations (export, and
    # eval --mass auto, which meshes the parts).  CGAL's exact predicates
    # use interval arithmetic that switches the FPU rounding mode, which
    # valgrind does not emulate for SSE: the filters then give wrong answers
    # and CGAL crashes (a null pointer in Constrained_triangulation_2), which
    # says nothing about our code.  The asan stage checks those runs.
    cat >"$TMP/vg/bin/sidewind" <<EOF_VG
#!/bin/sh
[ "\$1" = export ] && exec "$SW_REAL" "\$@"
prev=
for a in "\$@"; do
    [ "\$prev" = --mass ] && [ "\$a" = auto ] && exec "$SW_REAL" "\$@"
    prev=\$a
done
n=\$(cat "$TMP/vg/count" 2>/dev/null || echo 0)
n=\$((n + 1))
echo "\$n" >"$TMP/vg/count"
case "\$1 \${2:-}" in
"study export"* | "study merge"* | "study info"* | "terrain "* | "design "*) cmd="\$1_\$2" ;;
*) cmd=\$1 ;;
esac
cmd=\$(printf '%s' "\$cmd" | tr -c 'a-z_' '_' | cut -c1-40)
if [ -e "$TMP/vg/seen/\$cmd" ] && [ -z "\${SW_VALGRIND_ALL:-}" ]; then
    [ \$((n % ${SW_VALGRIND_EVERY:-1})) -eq 0 ] || exec "$SW_REAL" "\$@"
else
    mkdir -p "$TMP/vg/seen" && : >"$TMP/vg/seen/\$cmd"
fi
if [ -z "${SW_TIMES_LOG:-}" ]; then
    OMP_WAIT_POLICY=passive exec $SW_VALGRIND --log-file="$TMP/vg/log/%p.log" "$SW_REAL" "\$@"
fi
t0=\$(date +%s.%N); rc=0
OMP_WAIT_POLICY=passive $SW_VALGRIND --log-file="$TMP/vg/log/%p.log" "$SW_REAL" "\$@" || rc=\$?
echo "\$(date +%s.%N) \$t0 \$*" >>"${SW_TIMES_LOG:-}"
exit \$rc
EOF_VG
    chmod +x "$TMP/vg/bin/sidewind"
    SW=$TMP/vg/bin/sidewind
fi
# the binary itself, never under valgrind: for runs whose timing a test
# relies on (a run killed mid-way must not finish first, whether or not the
# sampling puts it under memcheck)
SW_NATIVE=${SW_REAL:-$SW}
# chromium_run ARGS...: headless Chromium with a fresh profile; host names
# never resolve, so that nothing leaves the machine (Chromium's own updater
# would try; the report tests use it)
chromium_run() {
    local ud
    ud=$(mktemp -d "$TMP/chromium.XXXXXX")
    chromium --headless --no-sandbox --disable-gpu --disable-background-networking \
        --disable-component-update --disable-sync --no-first-run --disable-default-apps \
        --disable-extensions --no-pings --disable-domain-reliability --disable-breakpad \
        "--host-resolver-rules=MAP * ~NOTFOUND" --user-data-dir="$ud" "$@"
}
# No wall-clock limits inside the scripts (issue 19, finding 15: under load
# they fired on runs that were only slow): the work of each run is bounded
# by its size, and a true hang is caught by ctest's own timeout
# (scripts/test.sh sets it per stage, scaled for valgrind).
# vg_check: 0 unless a valgrind log (SW_VALGRIND) has errors or definite leaks
vg_check() {
    [ -n "${SW_VALGRIND:-}" ] || return 0
    local f n=0 bad_logs=0
    for f in "$TMP"/vg/log/*.log; do
        [ -e "$f" ] || continue
        n=$((n + 1))
        if grep -qE 'ERROR SUMMARY: [1-9]|definitely lost: [1-9]' "$f"; then
            bad_logs=$((bad_logs + 1))
            echo "valgrind: $(grep -m1 -E '^==[0-9]+== Command:' "$f")"
            grep -E '^==[0-9]+== (Invalid|Conditional|Use of|Syscall|Mismatched|.*definitely lost)' "$f" | head -5
            cp "$f" "${SW_VALGRIND_KEEP:-/tmp}/" 2>/dev/null || true
        fi
    done
    if [ "$bad_logs" -eq 0 ]; then ok "valgrind: $n runs, no errors, no definite leaks"
    else bad "valgrind: $bad_logs of $n runs with errors or definite leaks"; fi
}

pass=0
fail=0
ok() { pass=$((pass + 1)); echo "ok   - $1"; }
bad() { fail=$((fail + 1)); echo "FAIL - $1"; }
# finish: print the counts; fails if a check failed
finish() {
    vg_check
    echo "$pass passed, $fail failed"
    [ "$fail" -eq 0 ]
}

# run ARGS...: run $SW, keep stdout/stderr/exit code (never aborts)
run() {
    rc=0
    "$SW" "$@" >"$TMP/out" 2>"$TMP/err" || rc=$?
    golden_keep "$@"
}
# SW_GOLDEN_DIR (scripts/golden.sh sets it): every --json output of run is
# kept there, numbered per script, with this run's scratch directory written
# as $TMP, so that two builds' outputs can be compared byte for byte.
golden_n=0
golden_keep() {
    [ -n "${SW_GOLDEN_DIR:-}" ] || return 0
    local a
    for a in "$@"; do
        if [ "$a" = --json ]; then
            golden_n=$((golden_n + 1))
            local f
            f=$SW_GOLDEN_DIR/$(basename "$0" .sh).$(printf %03d $golden_n)
            printf '%s\n' "$*" | sed "s|$TMP|\$TMP|g" >"$f.args"
            sed "s|$TMP|\$TMP|g" "$TMP/out" >"$f.json"
            echo "$rc" >"$f.rc"
            return 0
        fi
    done
}
show_err() { sed 's/^/    stderr: /' "$TMP/err" | head -5; }
expect_rc() { # what wanted
    if [ "$rc" -eq "$2" ]; then ok "$1: exit $2"; else
        bad "$1: exit $rc, want $2"
        show_err
    fi
}
expect_out() { # what pattern (fixed string, in stdout)
    if grep -qF -- "$2" "$TMP/out"; then ok "$1: stdout has '$2'"; else bad "$1: stdout lacks '$2'"; fi
}
expect_err() { # what pattern (fixed string, in stderr)
    if grep -qF -- "$2" "$TMP/err"; then ok "$1: stderr has '$2'"; else
        bad "$1: stderr lacks '$2'"
        show_err
    fi
}
expect_err_re() { # what regex (extended, in stderr)
    if grep -qE -- "$2" "$TMP/err"; then ok "$1: stderr matches /$2/"; else
        bad "$1: stderr does not match /$2/"
        show_err
    fi
}
expect_quiet() { # what: nothing on stderr
    if [ ! -s "$TMP/err" ]; then ok "$1: stderr empty"; else bad "$1: stderr not empty"; show_err; fi
}
is_json() { # what
    if python3 -c 'import json,sys; json.load(sys.stdin)' <"$TMP/out" 2>/dev/null; then ok "$1: valid JSON"
    else bad "$1: not valid JSON"; head -5 "$TMP/out" | sed 's/^/    stdout: /'; fi
}
# pycheck WHAT ARGS... <<EOF: python asserts (argv[1:] = ARGS)
pycheck() {
    local what=$1
    shift
    local msg
    if msg=$(python3 - "$@" 2>&1); then ok "$what"; else
        bad "$what"
        echo "$msg" | tail -3 | sed 's/^/    /'
    fi
}
# stdout_full WHAT ARGS...: $SW ARGS with standard output on a full disk
# (/dev/full) exits 1 and says why (a write failure is a runtime failure)
stdout_full() {
    local what=$1
    shift
    rc=0
    "$SW" "$@" >/dev/full 2>"$TMP/err" || rc=$?
    expect_rc "$what > /dev/full" 1
    expect_err "$what > /dev/full" "sidewind: writing standard output: No space left on device"
}
# expect_rejected WHAT RESULT_RE ARGS...: $SW ARGS exits 2 (an input
# error; expect_unwritable: 1, an output that cannot be written), its
# stderr starts with "sidewind: ", and nothing on stdout matches the extended
# regex RESULT_RE (case-insensitive: what a result would look like)
expect_rejected() { expect_refused 2 "$@"; }
expect_unwritable() { expect_refused 1 "$@"; }
expect_refused() {
    local code=$1 what=$2 result_re=$3
    shift 3
    rc=0
    "$SW" "$@" >"$TMP/out" 2>"$TMP/err" || rc=$?
    expect_rc "$what" "$code"
    if head -n 1 "$TMP/err" | grep -q '^sidewind: '; then ok "$what: message starts with 'sidewind: '"; else
        bad "$what: stderr does not start with 'sidewind: '"
        show_err
    fi
    if grep -qiE -- "$result_re" "$TMP/out"; then
        bad "$what: stdout has something like a result"
        head -3 "$TMP/out" | sed 's/^/    stdout: /'
    else ok "$what: no result on stdout"; fi
}
