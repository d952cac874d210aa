#!/usr/bin/env bash
# End-to-end tests of `sidewind force` against the installed binary ($SW).
# A box written as ASCII STL, pushed into the sand: numbers sensible, units
# consistent (the same box in mm and in cm); broken inputs exit 2 with a
# message.
set -u
command -v python3 >/dev/null || { echo "python3 is needed"; exit 1; }
# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"

# box x in [0, 20], y in [0, 30], z in [-10, 10] in mm (or the same / 10 in cm),
# outward winding (counter-clockwise seen from outside)
write_box() { # file scale
    python3 - "$1" "$2" <<'EOF'
import sys
path, s = sys.argv[1], float(sys.argv[2])
lo, hi = (0.0, 0.0, -10.0), (20.0, 30.0, 10.0)
P = [((hi[0] if i & 1 else lo[0]) * s, (hi[1] if i & 2 else lo[1]) * s, (hi[2] if i & 4 else lo[2]) * s)
     for i in range(8)]
# faces as outward counter-clockwise quads
F = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
with open(path, "w") as f:
    f.write("solid box\n")
    for q in F:
        for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
            f.write(" facet normal 0 0 0\n  outer loop\n")
            for v in t:
                f.write("   vertex %.9g %.9g %.9g\n" % P[v])
            f.write("  endloop\n endfacet\n")
    f.write("endsolid box\n")
EOF
}

write_box "$TMP/box_mm.stl" 1
write_box "$TMP/box_cm.stl" 0.1

# 1. straight down, 10 mm deep (the bottom face at depth 10 mm, z = -10 mm
#    with the surface at 0): F_z = zeta * area * depth for a flat plate pushed
#    down (alpha_z(0, 90) = zeta), plus the speed term lambda rho_c v^2 area
if "$SW" force "$TMP/box_mm.stl" --json --surface-z 0 >"$TMP/mm.json" 2>"$TMP/err"; then
    if python3 - "$TMP/mm.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
fz = r["force_N"][2]
want = 0.33e6 * (0.02 * 0.03) * 0.010 + 1.0 * 1500 * 1e-6 * (0.02 * 0.03)
assert abs(fz - want) <= 1e-6 * want, (fz, want)
assert abs(r["force_N"][0]) < 1e-9 and abs(r["force_N"][1]) < 1e-9, r
assert abs(r["power_W"] - fz * 1e-3) <= 1e-9, r          # -F.v, v = -1 mm/s
assert r["elements_total"] == 12 and r["elements_active"] == 2, r
assert r["terrain"] == "glass-beads-1mm" and r["units"] == "mm", r
# moment about the origin: the force acts at the bottom's centre (10, 15) mm
m = r["moment_Nm"]
assert abs(m[0] - 0.015 * fz) < 1e-9 and abs(m[1] + 0.010 * fz) < 1e-9, m
EOF
    then ok "box in mm: force, power, moment as a plate pushed down"
    else bad "box in mm: unexpected numbers: $(cat "$TMP/mm.json")"
    fi
else
    bad "box in mm: exit status $? ($(cat "$TMP/err"))"
fi

# 2. the same box in cm with --units cm, and an oblique turning motion given
#    in each unit: the same force and moment
args_mm=(--surface-z 3 --velocity 5,-2,-4 --omega 0.3,-0.2,0.5 --origin 10,15,0)
args_cm=(--units cm --surface-z 0.3 --velocity 0.5,-0.2,-0.4 --omega 0.3,-0.2,0.5 --origin 1,1.5,0)
if "$SW" force "$TMP/box_mm.stl" --json "${args_mm[@]}" >"$TMP/a.json" 2>"$TMP/err" &&
   "$SW" force "$TMP/box_cm.stl" --json "${args_cm[@]}" >"$TMP/b.json" 2>>"$TMP/err"; then
    if python3 - "$TMP/a.json" "$TMP/b.json" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
fa, fb = a["force_N"], b["force_N"]
scale = max(abs(x) for x in fa)
assert scale > 1e-3, fa
# the cm file's floats differ from the mm file's by one rounding: 1e-6
for k in range(3):
    assert abs(fa[k] - fb[k]) <= 1e-6 * scale, (fa, fb)
    assert abs(a["moment_Nm"][k] - b["moment_Nm"][k]) <= 1e-6 * scale * 0.03, (a, b)
assert abs(a["power_W"] - b["power_W"]) <= 1e-6 * abs(a["power_W"]), (a, b)
assert b["units"] == "cm"
EOF
    then ok "box in mm and in cm (--units cm): same force"
    else bad "mm vs cm: $(cat "$TMP/a.json") vs $(cat "$TMP/b.json")"
    fi
else
    bad "mm vs cm: exit status ($(cat "$TMP/err"))"
fi

# 3. human output names the quantities and the terrain
if out=$("$SW" force "$TMP/box_mm.stl" --terrain poppy-seeds-lp 2>&1) &&
   grep -q "force:" <<<"$out" && grep -q "moment:" <<<"$out" && grep -q "power:" <<<"$out" &&
   grep -q "poppy-seeds-lp" <<<"$out" && grep -q "2 active of 12" <<<"$out"; then
    ok "human output"
else
    bad "human output: $out"
fi

# 4. --help
if "$SW" force --help | grep -q "usage: sidewind force"; then ok "--help"; else bad "--help"; fi

# Broken inputs: exit 2 and a "sidewind: ..." message naming the problem.
expect2() { # name pattern args...
    local name=$1 pat=$2
    shift 2
    run force "$@"
    if [ $rc -eq 2 ] && grep -q "^sidewind: " "$TMP/err" && grep -qi -- "$pat" "$TMP/err" && [ ! -s "$TMP/out" ]; then
        ok "$name"
    else
        bad "$name: exit $rc, stderr: $(cat "$TMP/err"), stdout: $(cat "$TMP/out")"
    fi
}

expect2 "missing file" "no such file" "$TMP/nope.stl"
: >"$TMP/empty.stl"
expect2 "empty file" "empty" "$TMP/empty.stl"
python3 - "$TMP/trunc.stl" <<'EOF'
import struct, sys
# binary STL declaring 5 triangles, with only 2 present; the header starts
# with "solid" as exporters write it
tri = struct.pack("<12fH", 0, 0, -1, 0, 0, 0, 0, 1, 0, 1, 1, 0, 0)
open(sys.argv[1], "wb").write(b"solid exported".ljust(80, b" ") + struct.pack("<I", 5) + tri * 2)
EOF
expect2 "truncated binary STL" "truncated" "$TMP/trunc.stl"
python3 - "$TMP/nan.stl" <<'EOF'
import struct, sys
tri = struct.pack("<12fH", 0, 0, -1, 0, 0, 0, 0, float("nan"), 0, 1, 1, 0, 0)
open(sys.argv[1], "wb").write(b" " * 80 + struct.pack("<I", 1) + tri)
EOF
expect2 "NaN coordinate (binary)" "non-finite" "$TMP/nan.stl"
sed 's/vertex 0 0 -10/vertex 0 nan -10/' "$TMP/box_mm.stl" >"$TMP/nan_ascii.stl"
expect2 "NaN coordinate (ASCII)" "non-finite" "$TMP/nan_ascii.stl"
expect2 "bad --units" "units" "$TMP/box_mm.stl" --units inch
expect2 "bad --velocity" "velocity" "$TMP/box_mm.stl" --velocity 1,2
expect2 "bad --velocity number" "velocity" "$TMP/box_mm.stl" --velocity 1,x,2
expect2 "bad --surface-z" "surface-z" "$TMP/box_mm.stl" --surface-z 1e999
expect2 "unknown option" "unknown option" "$TMP/box_mm.stl" --speed 3
expect2 "no mesh" "no mesh" --json
expect2 "unknown terrain" "terrain" "$TMP/box_mm.stl" --terrain quicksand

finish
