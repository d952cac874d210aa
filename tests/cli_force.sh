#!/usr/bin/env bash
# End-to-end tests of `sidewind force` against the installed binary ($SW).
# A box written as ASCII STL, pushed into the sand: numbers sensible, units
# consistent (the same box in mm and in cm), the same box in other formats
# (binary STL, OBJ, 3MF); broken inputs exit 2 with a message.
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

# 5. the same box in other files (issue 18): binary STL (sidewind's own
#    reader), OBJ with quads and 3MF (through assimp, by the extension).
#    Exactly the same triangles for the binary STL (the ASCII box's
#    coordinates are integers), so the same numbers as the ASCII file to
#    the printed digits; the OBJ's quads split with other diagonals and the
#    3MF's transform give the same force to 1e-9 (no turn: uniform speed,
#    so every flat face's clipped part is exact whatever its diagonal).
python3 - "$TMP" <<'EOF'
import struct, sys, zipfile
d = sys.argv[1]
P = [((20.0 if i & 1 else 0.0), (30.0 if i & 2 else 0.0), (10.0 if i & 4 else -10.0)) for i in range(8)]
F = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
T = [t for q in F for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]
with open(d + "/box_bin.stl", "wb") as f:
    f.write(b"solid box".ljust(80, b" ") + struct.pack("<I", len(T)))
    for t in T:
        f.write(struct.pack("<12fH", 0, 0, 0, *(c for v in t for c in P[v]), 0))
with open(d + "/box.obj", "w") as f:
    f.write("".join("v %g %g %g\n" % p for p in P))
    f.write("".join("f %d %d %d %d\n" % tuple(i + 1 for i in q) for q in F))
def w3mf(name, transform):
    v = "".join('<vertex x="%g" y="%g" z="%g"/>' % p for p in P)
    t = "".join('<triangle v1="%d" v2="%d" v3="%d"/>' % t for t in T)
    m = ('<?xml version="1.0" encoding="UTF-8"?>\n<model unit="millimeter" xml:lang="en-US" '
         'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02"><resources>'
         '<object id="1" type="model"><mesh><vertices>%s</vertices><triangles>%s</triangles></mesh>'
         '</object></resources><build><item objectid="1" transform="%s"/></build></model>') % (v, t, transform)
    z = zipfile.ZipFile(d + "/" + name, "w")
    z.writestr("[Content_Types].xml", '<?xml version="1.0" encoding="UTF-8"?><Types xmlns="http://schemas.'
               'openxmlformats.org/package/2006/content-types"><Default Extension="rels" ContentType="application/'
               'vnd.openxmlformats-package.relationships+xml"/><Default Extension="model" ContentType="application/'
               'vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>')
    z.writestr("_rels/.rels", '<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.'
               'openxmlformats.org/package/2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="rel0" '
               'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')
    z.writestr("3D/3dmodel.model", m)
    z.close()
# the box moved to x in [20, 40]: by a translation, and by a mirror x -> 40 - x
# (a transform of negative determinant: the reader must reverse the winding)
w3mf("shift.3mf", "1 0 0 0 1 0 0 0 1 20 0 0")
w3mf("mirror.3mf", "-1 0 0 0 1 0 0 0 1 40 0 0")
EOF
args5=(--json --surface-z 0 --velocity 3,1,-2 --origin 30,15,0)
if "$SW" force "$TMP/box_mm.stl" "${args5[@]}" >"$TMP/r_ascii.json" 2>"$TMP/err" &&
   "$SW" force "$TMP/box_bin.stl" "${args5[@]}" >"$TMP/r_bin.json" 2>>"$TMP/err" &&
   "$SW" force "$TMP/box.obj" "${args5[@]}" >"$TMP/r_obj.json" 2>>"$TMP/err" &&
   "$SW" force "$TMP/shift.3mf" "${args5[@]}" >"$TMP/r_shift.json" 2>>"$TMP/err" &&
   "$SW" force "$TMP/mirror.3mf" "${args5[@]}" >"$TMP/r_mirror.json" 2>>"$TMP/err"; then
    if python3 - "$TMP" <<'EOF'
import json, sys
d = sys.argv[1]
r = {k: json.load(open("%s/r_%s.json" % (d, k))) for k in ("ascii", "bin", "obj", "shift", "mirror")}
assert r["bin"] == r["ascii"], (r["bin"], r["ascii"])
def close(a, b, key, tol):
    s = max(abs(x) for x in a[key])
    assert all(abs(x - y) <= tol * s for x, y in zip(a[key], b[key])), (key, a[key], b[key])
close(r["obj"], r["ascii"], "force_N", 1e-9)
assert r["obj"]["elements_total"] == 12, r["obj"]
close(r["mirror"], r["shift"], "force_N", 1e-9)
# the speed term sits at each triangle's centre of pressure: the mirror's
# other diagonals move the moment by ~3e-7 of itself (model, not reader)
close(r["mirror"], r["shift"], "moment_Nm", 1e-6)
# and the shifted box is another box: not the first one's moment
assert abs(r["shift"]["moment_Nm"][2] - r["ascii"]["moment_Nm"][2]) > 1e-6, r
EOF
    then ok "the box as binary STL, OBJ (quads), 3MF (shifted; mirrored): same force"
    else bad "formats: $(cat "$TMP"/r_*.json)"
    fi
else
    bad "formats: exit status ($(cat "$TMP/err"))"
fi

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
python3 - "$TMP" <<'EOF'
import struct, sys
d = sys.argv[1]
tri = struct.pack("<12fH", 0, 0, -1, 0, 0, 0, 1, 0, 0, 1, 1, float("inf"), 0)
open(d + "/inf.stl", "wb").write(b" " * 80 + struct.pack("<I", 1) + tri)
open(d + "/trailing.stl", "wb").write(b"solid x".ljust(80, b" ") + struct.pack("<I", 1) + tri + b"\n")
open(d + "/zero.stl", "wb").write(b"solid x".ljust(80, b" ") + struct.pack("<I", 0))
EOF
expect2 "Inf coordinate (binary)" "non-finite" "$TMP/inf.stl"
expect2 "binary STL with trailing bytes" "trailing data" "$TMP/trailing.stl"
expect2 "binary STL with zero facets" "zero triangles" "$TMP/zero.stl"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3\n' >"$TMP/lines.obj"
expect2 "OBJ without faces" "not 3" "$TMP/lines.obj"
printf 'ply\nnot really\n' >"$TMP/bad.ply"
expect2 "broken PLY" "not a readable mesh" "$TMP/bad.ply"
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
