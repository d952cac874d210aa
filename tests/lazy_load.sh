#!/usr/bin/env bash
# assimp, Ipopt and PLplot are loaded on first use (issue 18; src/base/dynlib.c):
# libsidewind.so does not list them as NEEDED (readelf -d), the commands that
# do not need them never map them, and each is mapped by the command that
# needs it.  MPI likewise (src/cli/mpi_glue.c): neither the library nor the
# program links libmpi, no command maps it outside mpirun, and under mpirun
# without the MPI module `study` fails with a message (exit 1, no crash).  What a process loads is what the dynamic loader reports
# (LD_DEBUG=files, "file=NAME [ns]; needed by / dynamically loaded by"),
# written to files of its own (LD_DEBUG_OUTPUT), apart from the program's
# stderr.  Usage: SW=.../bin/sidewind bash tests/lazy_load.sh LIBSIDEWIND.so
set -u
command -v python3 >/dev/null || { echo "python3 is needed"; exit 1; }
command -v readelf >/dev/null || { echo "readelf is needed"; exit 1; }
# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"
LIB=${1:?usage: lazy_load.sh LIBSIDEWIND.so}
DESIGNS=$SRC/designs
LAZY="libassimp libipopt libplplot libmpi"

# 1. not linked
needed=$(readelf -d "$LIB" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
case $needed in
*libc.so*) ok "readelf -d lists the NEEDED entries: $needed" ;;
*) bad "readelf -d $LIB: no NEEDED entries found (got '$needed')" ;;
esac
for l in $LAZY; do
    case " $needed" in
    *" $l."*) bad "libsidewind.so links $l (NEEDED)" ;;
    *) ok "libsidewind.so does not link $l" ;;
    esac
done
BIN=${SW_REAL:-$SW} # the program itself, also when lib_cli.sh wraps $SW (SW_VALGRIND)
needed=$(readelf -d "$BIN" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
case $needed in
*libsidewind.so*) ok "readelf -d of the program lists the NEEDED entries: $needed" ;;
*) bad "readelf -d $BIN: no libsidewind.so among the NEEDED entries (got '$needed')" ;;
esac
for l in $LAZY; do
    case " $needed" in
    *" $l."*) bad "the sidewind program links $l (NEEDED)" ;;
    *) ok "the sidewind program does not link $l" ;;
    esac
done

# Run sidewind ARGS... (its exit status must be 0) and put the base names of
# the shared objects it mapped into $TMP/loaded, one a line.
loaded() { # what args...
    local what=$1
    shift
    rm -rf "$TMP/ld" && mkdir "$TMP/ld"
    rc=0
    (cd "$TMP" && LD_DEBUG=files LD_DEBUG_OUTPUT="$TMP/ld/trace" "$SW" "$@") >"$TMP/out" 2>"$TMP/err" || rc=$?
    expect_rc "$what" 0
    cat "$TMP"/ld/trace.* 2>/dev/null | sed -n 's/.*[[:space:]]file=\([^ ]*\) \[.*/\1/p' | sed 's|.*/||' |
        sort -u >"$TMP/loaded"
}
# expect_loads WHAT "LIBS THAT MUST BE LOADED" ARGS...: the others of LAZY must not be
expect_loads() {
    local what=$1 want=$2 got
    shift 2
    loaded "$what" "$@"
    got=$(cat "$TMP/loaded")
    if ! grep -q '^libsidewind\.so' <<<"$got"; then
        bad "$what: the loader trace names no libsidewind.so (LD_DEBUG not honoured?)"
        return
    fi
    for l in $LAZY; do
        if grep -q "^$l\.so" <<<"$got"; then
            case " $want " in *" $l "*) ok "$what loads $l" ;; *) bad "$what loads $l" ;; esac
        else
            case " $want " in *" $l "*) bad "$what does not load $l" ;; *) ok "$what does not load $l" ;; esac
        fi
    done
}

# a 20 x 30 x 20 mm box as binary STL and as OBJ (quads)
python3 - "$TMP" <<'PY'
import struct, sys
d = sys.argv[1]
P = [((20.0 if i & 1 else 0.0), (30.0 if i & 2 else 0.0), (10.0 if i & 4 else -10.0)) for i in range(8)]
F = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
T = [t for q in F for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]
with open(d + "/box.stl", "wb") as f:
    f.write(b"box".ljust(80, b" ") + struct.pack("<I", len(T)))
    for t in T:
        f.write(struct.pack("<12fH", 0, 0, 0, *(c for v in t for c in P[v]), 0))
with open(d + "/box.obj", "w") as f:
    f.write("".join("v %g %g %g\n" % p for p in P))
    f.write("".join("f %d %d %d %d\n" % tuple(i + 1 for i in q) for q in F))
PY

# 2. what each command loads
expect_loads "force on a binary STL" "" force box.stl --surface-z 0
expect_loads "force on an OBJ" "libassimp" force box.obj --surface-z 0
expect_loads "eval" "" eval
expect_loads "design show" "" design show
expect_loads "optimize (auto: NLopt), 10 evaluations" "" \
    optimize "$DESIGNS/study-paper-robot.yaml" -o nl --max-evaluations 10 --no-sensitivities --quiet
expect_loads "optimize --algorithm ipopt, 10 evaluations" "libipopt" \
    optimize "$DESIGNS/study-paper-robot.yaml" -o ip --algorithm ipopt --max-evaluations 10 --no-sensitivities --quiet
cat >"$TMP/tiny.yaml" <<EOF_STUDY
name: tiny
design: $DESIGNS/huang2023.yaml
terrains: [glass-beads-1mm]
objective: maximize speed
variables:
  motor.speed_rps: {min: 1, max: 2}
algorithm: nlopt:LN_BOBYQA
stop:
  max_evaluations: 2
sensitivities: false
cases:
  - list:
      - {motor.speed_rps: 1.5}
EOF_STUDY
expect_loads "study of one case" "" study tiny.yaml --db tiny.db --jobs 1
expect_loads "report" "libplplot" report "$DESIGNS/huang2023.yaml" -o r.html

# 3. under mpirun (as the program sees it: OMPI_COMM_WORLD_SIZE set) with the
# MPI module gone, from a copy of the installation: a message, exit 1
prefix=$(cd "$(dirname "$BIN")/.." && pwd)
module=$(find "$prefix" -name 'sidewind-mpi.*' | head -n 1)
if [ -z "$module" ]; then
    ok "no MPI module installed (built without MPI): nothing to remove"
else
    mkdir -p "$TMP/inst"
    cp -a "$prefix/bin" "$TMP/inst/"
    libdir=$(dirname "$(dirname "$module")")
    cp -a "$libdir" "$TMP/inst/"
    rm -r "$TMP/inst/$(basename "$libdir")/sidewind"
    rc=0
    (cd "$TMP" && LC_ALL=C OMPI_COMM_WORLD_SIZE=2 OMPI_COMM_WORLD_RANK=0 "$TMP/inst/bin/sidewind" study tiny.yaml \
        --db nompi.db --jobs 1) >"$TMP/out" 2>"$TMP/err" || rc=$?
    expect_rc "study under mpirun without the MPI module" 1
    expect_err "study under mpirun without the MPI module" "needs its MPI module"
    expect_err "study under mpirun without the MPI module (the loader's reason)" "No such file"
fi
finish
