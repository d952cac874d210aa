#!/usr/bin/env bash
# The whole test job, what CI (.ci/run) runs (docs/hardening.md):
#   1. release   Release build in ./build, the full ctest suite;
#   2. asan      AddressSanitizer + UndefinedBehaviorSanitizer build in
#                ./build-asan, the full ctest suite (every report fails);
#   3. valgrind  plain build in ./build-vg (no -march=native: valgrind 3.19
#                cannot run AVX-512 code), the CLI end-to-end tests
#                (tests/cli_*.sh) with a representative subset of the runs
#                of sidewind under memcheck (in each script the first run
#                of each command and every 4th run: tests/lib_cli.sh):
#                zero errors and zero definite leaks.  Not cli_export:
#                export runs CGAL, which never runs under valgrind (lib_cli.sh
#                says why), so the script was 2 minutes of native exports
#                here; the asan stage checks it.
# No test has a wall-clock limit of its own: a hang is caught by ctest's
# timeout per test, set here per stage (the sanitizers and valgrind run
# the same work 3-30 times slower).
# Every stage runs even if an earlier one failed; the exit status is
# non-zero if any failed, and the last line is the summary of the stages.
# SW_TEST_STAGES="release asan" runs a subset.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
JOBS=$(nproc)
STAGES=${SW_TEST_STAGES:-release asan valgrind}
SUPP=$ROOT/tests/lsan.supp

passed=0
failed=0
summary=()

# stage NAME COMMAND...: run, time and record one stage
stage() {
    local name=$1 t0 rc=0
    shift
    t0=$(date +%s)
    echo "=== test.sh: stage $name ($(date -u +%H:%M:%S) UTC)"
    "$@" || rc=$?
    local dt=$(($(date +%s) - t0))
    if [ "$rc" -eq 0 ]; then
        passed=$((passed + 1))
        summary+=("$name: passed in ${dt} s")
    else
        failed=$((failed + 1))
        summary+=("$name: FAILED (exit $rc) in ${dt} s")
    fi
    echo "=== test.sh: stage $name: exit $rc after ${dt} s"
}

configure_build() { # DIR CMAKE_ARGS...
    local dir=$1
    shift
    cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null && cmake --build "$dir" -j "$JOBS"
}

release() {
    bash scripts/build.sh && ctest --test-dir build --output-on-failure -j 2 --timeout 900
}

asan() {
    configure_build build-asan -DSIDEWIND_NATIVE=OFF -DSIDEWIND_SANITIZE=ON || return
    # Programs that are not built with ASan but load the ASan-built
    # libsidewind.so (python3 with ctypes) need the runtime preloaded: a
    # python3 first on PATH does that, with leak checking off (the
    # interpreter's own allocations at exit are not ours).
    local asan_rt real_py shim=$ROOT/build-asan/asan-bin
    asan_rt=$(gcc -print-file-name=libasan.so)
    real_py=$(PATH=${PATH#"$shim:"} command -v python3) || { echo "test.sh: no python3" >&2; return 1; }
    mkdir -p "$shim"
    cat >"$shim/python3" <<EOF_PY
#!/bin/sh
LD_PRELOAD="$asan_rt\${LD_PRELOAD:+:\$LD_PRELOAD}" ASAN_OPTIONS="\${ASAN_OPTIONS:-}:detect_leaks=0" exec "$real_py" "\$@"
EOF_PY
    chmod +x "$shim/python3"
    # the library's own tests keep leak checking on; see tests/lsan.supp
    # for the third-party leaks (Open MPI, fontconfig) that are suppressed
    PATH="$shim:$PATH" SW_ASAN_PRELOAD="$asan_rt" \
        ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:check_initialization_order=1" \
        UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
        LSAN_OPTIONS="suppressions=$SUPP:print_suppressions=0" \
        ctest --test-dir build-asan --output-on-failure -j 2 --timeout 2700
}

valgrind_cli() {
    configure_build build-vg -DSIDEWIND_NATIVE=OFF || return
    mkdir -p build-vg/valgrind-failures
    # tests/lib_cli.sh wraps $SW in this; external programs (prusa-slicer,
    # chromium, python3) are not wrapped
    SW_VALGRIND_EVERY=4 SW_VALGRIND="valgrind --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite --show-leak-kinds=definite --num-callers=30 --suppressions=$ROOT/tests/valgrind.supp" \
        SW_VALGRIND_KEEP="$ROOT/build-vg/valgrind-failures" \
        ctest --test-dir build-vg --output-on-failure -j 2 --timeout 3600 -R '^(install_stage|cli_)' -E '^cli_export$'
}

for s in $STAGES; do
    case $s in
        release) stage release release ;;
        asan) stage asan asan ;;
        valgrind) stage valgrind valgrind_cli ;;
        *) echo "test.sh: unknown stage '$s'" >&2; failed=$((failed + 1)) ;;
    esac
done
echo "=== test.sh summary"
for l in "${summary[@]}"; do echo "  $l"; done
echo "test.sh ran the stages: $STAGES"
echo "stages: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
