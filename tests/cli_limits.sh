#!/usr/bin/env bash
# Size limits at the command line (issue 8, docs/hardening.md): each bound
# is accepted at the bound and refused one step past it, with exit 2 and a
# message that names the limit.  "Accepted at the bound" is shown without
# running a huge job: the case right at the bound is made to fail on
# something else (a value out of range), so the message proves that the
# count itself passed.  The library-side bounds are in tests/test_limits.c.
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"

# ---- sweep: 1000000 values of one key, 1000000 cases in all ------------------
# slope 90 + 0.5 k, k = 0 .. 999999: exactly 1e6 values (0.5 is exact in
# binary, so the count is not a rounding matter), all out of range
run sweep --vary anchor.slope_deg=90:500089.5:0.5
expect_rc "sweep of 1000000 values" 2
expect_err "sweep of 1000000 values (count accepted, value refused)" "anchor.slope_deg = 90 is out of range"
run sweep --vary anchor.slope_deg=90:500090:0.5
expect_rc "sweep of 1000001 values" 2
expect_err "sweep of 1000001 values" "1000001 values is more than 1000000"
# two keys: 1000 x 1000 accepted, 1000 x 1001 refused
run sweep --vary anchor.slope_deg=90:589.5:0.5 --vary motor.speed_rps=1:500.5:0.5
expect_rc "sweep of 1000 x 1000 cases" 2
expect_err "sweep of 1000 x 1000 cases (count accepted, value refused)" "is out of range"
run sweep --vary anchor.slope_deg=90:589.5:0.5 --vary motor.speed_rps=1:501:0.5
expect_rc "sweep of 1000 x 1001 cases" 2
expect_err "sweep of 1000 x 1001 cases" "1001000 cases is more than 1000000"
# a range whose count overflows every integer type: refused, not wrapped
run sweep --vary anchor.slope_deg=0:1e300:1e-300
expect_rc "sweep of 1e600 values" 2
expect_err "sweep of 1e600 values" "is more than 1000000"

# ---- resolution: 4 n_phi n_psi + 16 <= 20000000 elements ----------------------
# at the bound a solve needs 1.7 GiB and minutes, so only the refusal is run
# here (tests/test_limits.c checks the bound itself is accepted)
run eval --n-phi 4999998 --n-psi 1
expect_rc "eval at 20000008 elements" 2
expect_err "eval at 20000008 elements" "the limit is 20000000"
run eval --n-phi 4 --n-psi 1025
expect_rc "eval --n-psi 1025" 2
expect_err "eval --n-psi 1025" "n_psi <= 1024"
run eval --n-phi 100000001
expect_rc "eval --n-phi 1e8 + 1" 2
run eval --n-phi 99999999999999999999
expect_rc "eval --n-phi past long" 2
# the message says what is wrong with the number (issue 19, finding 10)
expect_err "eval --n-phi past long" "--n-phi 99999999999999999999 is too large: give 1 to 100000000"
run eval --n-phi 2147483646
expect_err "eval --n-phi 2^31 - 2" "--n-phi 2147483646 is too large"
run eval --tol 1e-320
expect_rc "eval --tol 1e-320 (a denormal)" 2
expect_err "eval --tol 1e-320 (a denormal)" "--tol 1e-320 is too small"
run eval --tol 1e999
expect_err "eval --tol 1e999" "--tol 1e999 is too large"
run eval --tol banana
expect_err "eval --tol banana" "--tol needs a positive number"

# ---- threads, evaluations ---------------------------------------------------------
if [ -z "${SW_VALGRIND:-}" ]; then # valgrind runs at most 500 threads
    run sweep --vary anchor.slope_deg=0:30:15 --jobs 4096
    expect_rc "sweep --jobs 4096" 0
fi
run sweep --vary anchor.slope_deg=0:30:15 --jobs 4097
expect_rc "sweep --jobs 4097" 2
expect_err "sweep --jobs 4097" "1..4096"
run optimize "$SRC/designs/study-paper-robot.yaml" --max-evaluations 100000001 -o "$TMP/o"
expect_rc "optimize --max-evaluations 1e8 + 1" 2
expect_err "optimize --max-evaluations 1e8 + 1" "1..1e8"

# ---- report sweeps: 1001 points ----------------------------------------------------------
run report --slopes 0:62.5:0.0625 --no-renders -o "$TMP/r.html" --n-phi 4 --n-psi 1 --rps 1:2:1 --terrain no-such-terrain
expect_rc "report of 1001 slopes" 2
expect_err "report of 1001 slopes (count accepted, terrain refused)" "no-such-terrain"
run report --slopes 0:62.5625:0.0625 --no-renders -o "$TMP/r.html"
expect_rc "report of 1002 slopes" 2
expect_err "report of 1002 slopes" "at most 1001 per sweep"

# ---- input files: 16 MiB ------------------------------------------------------------------
# exactly 16 MiB (a design and a comment filling it) loads; one byte more is refused
python3 - "$TMP/big.yaml" "$TMP/bigger.yaml" <<'PY'
import sys
n = 16 << 20
head = b"name: big\n#"
body = head + b"x" * (n - len(head) - 1) + b"\n"
open(sys.argv[1], "wb").write(body)
open(sys.argv[2], "wb").write(body[:-1] + b"x\n")
PY
run design show "$TMP/big.yaml"
expect_rc "design of 16 MiB" 0
expect_out "design of 16 MiB" "name: big"
run design show "$TMP/bigger.yaml"
expect_rc "design of 16 MiB + 1 byte" 2
expect_err "design of 16 MiB + 1 byte" "larger than the limit of 16777216 bytes"

# ---- meshes: 50000000 triangles -----------------------------------------------------------
# a sparse binary STL declaring one triangle past the limit: refused from its
# header, before anything is read or allocated
python3 - "$TMP/huge.stl" <<'PY'
import struct, sys
n = 50000000 + 1
with open(sys.argv[1], "wb") as f:
    f.write(b"binary".ljust(80, b" ") + struct.pack("<I", n))
    f.truncate(84 + 50 * n)
PY
run force "$TMP/huge.stl"
expect_rc "force on 50000001 triangles" 2
expect_err "force on 50000001 triangles" "more than the limit of 50000000"

finish
