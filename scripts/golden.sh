#!/usr/bin/env bash
# Golden outputs of a build, for comparing two versions of the code byte for
# byte (docs/architecture.md, "Moving code"):
#   scripts/golden.sh OUT_DIR
# builds this checkout in ./build-golden (Release, tests on), then writes into
# OUT_DIR
#   main/      the main job's outputs: its stdout, stderr and every file it
#              writes under export/ (run in a scratch copy of the tree);
#   cli/       every --json output of the CLI end-to-end tests (tests/cli_*.sh,
#              through lib_cli.sh's run), numbered per script, with its
#              arguments and exit code;
#   logs/      the tests' own logs (not outputs: they hold timings and PIDs).
# Compare two versions with  diff -r OLD/main NEW/main; diff -r OLD/cli NEW/cli
# (version strings, dates, wall-clock times and scratch folders are written
# as VERSION, TIME, N.T s, WORK and ROOT).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
OUT=${1:?usage: scripts/golden.sh OUT_DIR}
mkdir -p "$OUT/main" "$OUT/cli" "$OUT/logs"
OUT=$(cd "$OUT" && pwd)
cmake -S . -B build-golden -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build-golden -j "$(nproc)" >/dev/null
SW=$ROOT/build-golden/sidewind
VER=$("$SW" --version | awk '{print $NF}')
# what differs between two runs of the same build: the version string, dates,
# and wall-clock times ("in 0.22 s", "wall_time_s": ...)
norm() {
    sed -e "s|$VER|VERSION|g" \
        -e 's/[0-9]\{4\}-[0-9][0-9]-[0-9][0-9][T ][0-9][0-9]:[0-9][0-9]\(:[0-9][0-9]\)\{0,1\}Z\{0,1\}\( UTC\)\{0,1\}/TIME/g' \
        -e 's/"wall_time_s": [0-9.e+-]*/"wall_time_s": WALL/g' \
        -e 's/\([0-9]\)\.[0-9]\+ s\b/\1.T s/g' -e 's/\b[0-9]\+\.T s/N.T s/g' \
        -e "s|${WORK:-/nonexistent}|WORK|g" -e "s|$ROOT|ROOT|g"
}
# A mesh file as the solid it holds: CGAL triangulates the flat faces of the
# same solid differently from run to run of one build (the shell and the
# tail anchor: the same vertices and volume, other diagonals), so binary STL
# is compared as its triangle count, its set of vertices and its volume
# (10 significant digits; the runs differ in the 16th).
mesh_hash() {
    python3 - "$1" <<'EOF_PY'
import hashlib, struct, sys
b = open(sys.argv[1], "rb").read()
n = struct.unpack_from("<I", b, 80)[0] if len(b) >= 84 else -1
if len(b) == 84 + 50 * n:
    verts, vol = set(), 0.0
    for i in range(n):
        t = struct.unpack_from("<12f", b, 84 + 50 * i)
        a, c, d = t[3:6], t[6:9], t[9:12]
        verts.update((a, c, d))
        vol += (a[0] * (c[1] * d[2] - c[2] * d[1]) - a[1] * (c[0] * d[2] - c[2] * d[0])
                + a[2] * (c[0] * d[1] - c[1] * d[0])) / 6
    h = hashlib.sha256(repr(sorted(verts)).encode()).hexdigest()
    print("stl", n, "triangles", len(verts), "vertices", h, "volume %.10g" % vol)
else:
    print("bytes", hashlib.sha256(b).hexdigest())
EOF_PY
}

# the main job as scripts/main-job.sh runs it, in a scratch copy of the
# tree (designs/, scripts/, build -> build-golden), so export/ stays untouched
work=$(mktemp -d)
WORK=$work
trap 'rm -rf "$work"' EXIT
cp -r designs scripts "$work/"
mkdir -p "$work/export"
ln -s "$ROOT/build-golden" "$work/build"
bash "$work/scripts/main-job.sh" >"$OUT/main/stdout" 2>"$OUT/main/stderr" || echo "exit $?" >>"$OUT/main/stdout"
(cd "$work/export" && find . -type f | sort | while read -r f; do
    mkdir -p "$OUT/main/export/$(dirname "$f")"
    case $f in
        *.stl) mesh_hash "$f" >"$OUT/main/export/$f.sha256" ;;
        *.3mf|*.png|*.gz) sha256sum <"$f" >"$OUT/main/export/$f.sha256" ;;
        *) norm <"$f" >"$OUT/main/export/$f" ;;
    esac
done)
for f in "$OUT"/main/stdout "$OUT"/main/stderr; do norm <"$f" >"$f.n" && mv "$f.n" "$f"; done

# the CLI tests' --json outputs
rm -f "$OUT"/cli/*
cmake --install build-golden --prefix build-golden/stage >/dev/null
for t in tests/cli_*.sh; do
    SW=$ROOT/build-golden/stage/bin/sidewind SW_SOURCE_DIR=$ROOT SW_REFERENCE_DIR=$ROOT/../shared/reference \
        SW_STEADY_CHECK=$ROOT/build-golden/tests/steady_check SW_GOLDEN_DIR=$OUT/cli \
        bash "$t" >"$OUT/logs/$(basename "$t" .sh).log" 2>&1 || echo "golden.sh: $t failed" >&2
done
for f in "$OUT"/cli/*.json "$OUT"/cli/*.args; do norm <"$f" >"$f.n" && mv "$f.n" "$f"; done
echo "golden.sh: $(find "$OUT/main" -type f | wc -l) main-job files, $(ls "$OUT"/cli/*.json | wc -l) CLI --json outputs in $OUT"
