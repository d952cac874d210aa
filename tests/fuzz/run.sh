#!/usr/bin/env bash
# Run the libFuzzer harnesses one after the other (docs/hardening.md):
#   tests/fuzz/run.sh BUILD_DIR [SECONDS] [HARNESS...]
# BUILD_DIR is a -DSIDEWIND_FUZZ=ON build (CC=clang CXX=clang++).  Each
# harness runs SECONDS (default 600) under nice -n 19, in fork mode so that
# one finding does not end the run; its growing corpus lives in
# $SW_FUZZ_WORK/<name> (default /tmp/sidewind-fuzz), seeded from
# tests/fuzz/corpus/<name>; failing inputs are written to
# $SW_FUZZ_WORK/<name>-artifacts/.  Move each one, once fixed, into
# tests/fuzz/crashes/<name>/ (ctest replays it).  Per harness the last
# lines of the log give executions, coverage and findings.
set -uo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
BUILD=${1:?usage: run.sh BUILD_DIR [SECONDS] [HARNESS...]}
SECS=${2:-600}
shift $(($# >= 2 ? 2 : $#))
HARNESSES=${*:-design terrain study stl cli studydb experiments}
WORK=${SW_FUZZ_WORK:-/tmp/sidewind-fuzz}
mkdir -p "$WORK"
export LSAN_OPTIONS="suppressions=$HERE/../lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="fast_unwind_on_malloc=0:detect_leaks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
for h in $HARNESSES; do
    bin=$BUILD/tests/fuzz/fuzz_$h
    [ -x "$bin" ] || { echo "run.sh: no $bin" >&2; exit 2; }
    mkdir -p "$WORK/$h" "$WORK/$h-artifacts"
    max_len=4096
    [ "$h" = stl ] && max_len=20000 # a binary STL of a few hundred triangles
    [ "$h" = studydb ] && max_len=65536 # the seed database is 40 KiB
    echo "=== fuzz_$h: $SECS s from $(date -u +%H:%M:%S) UTC"
    # the CLI harness writes nothing, but the cwd keeps stray outputs contained
    (cd "$WORK/$h-artifacts" && nice -n 19 "$bin" -max_total_time="$SECS" -timeout=30 -rss_limit_mb=4096 \
        -max_len=$max_len -close_fd_mask=3 -print_final_stats=1 -fork=1 -ignore_crashes=1 \
        -ignore_timeouts=1 -ignore_ooms=1 -artifact_prefix="$WORK/$h-artifacts/" \
        "$WORK/$h" "$HERE/corpus/$h") >"$WORK/$h.log" 2>&1
    echo "=== fuzz_$h: exit $?; $(grep -cE '^==[0-9]+==ERROR|^SUMMARY' "$WORK/$h.log") reports; artifacts:"
    ls "$WORK/$h-artifacts" | head -20
    tail -3 "$WORK/$h.log"
done
