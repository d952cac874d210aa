#!/usr/bin/env bash
# End-to-end tests of `sidewind export` (and `eval --mass auto`) against the
# installed binary ($SW): the files and the manifest agree, every format
# writes, bad designs exit 2 with the reason, an unwritable folder exits 1,
# an interrupted export leaves no partial file, and, when PrusaSlicer is
# installed (scripts/install-deps.sh installs it), every part slices without
# repair.
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"

# expect_input_error WHAT ARGS...: exit 2, "sidewind: " message, nothing like a result on stdout
expect_input_error() { expect_rejected "$1" 'triangles|volume|parts.json' "${@:2}"; }

design() { # file yaml-text
    printf '%s\n' "$2" >"$TMP/$1"
}

# ---- the default design -------------------------------------------------------
run export --help
expect_rc "export --help" 0
expect_out "export --help" "usage: sidewind export"
expect_out "export --help" "--tolerance"

run export -o "$TMP/e"
expect_rc "export default" 0
expect_quiet "export default"
expect_out "export default" "checks         every mesh closed, 2-manifold, outward, no self-intersections"
# the design's printer (250 x 210 x 210 mm) takes the paper's 331 mm rod in two segments
for f in rod_1 rod_2 shell head_anchor tail_anchor; do
    if [ -s "$TMP/e/$f.stl" ]; then ok "export default: $f.stl written"; else bad "export default: $f.stl missing"; fi
done
pycheck "manifest matches the files" "$TMP/e" <<'EOF'
import json, os, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "parts.json")))
assert m["design"] == "huang2023" and m["shell_count"] == 23, m["shell_count"]
names = [p["name"] for p in m["parts"]]
assert names == ["rod_1", "rod_2", "shell", "head_anchor", "tail_anchor"], names
for p in m["parts"]:
    size = os.path.getsize(os.path.join(d, p["file"]))
    assert size == 84 + 50 * p["triangles"], (p["file"], size, p["triangles"])   # binary STL
    assert p["checks"]["closed"] and p["checks"]["manifold"] and p["checks"]["outward"]
    assert not p["checks"]["self_intersecting"] and p["volume_mm3"] > 0
    assert "no self-intersections" in p["checks_passed"]
    assert abs(p["mass_g"] - p["volume_mm3"] * 1.24e-3) < 1e-4 * p["mass_g"]
    assert p["count"] == (23 if p["name"] == "shell" else 1)
sh = sorted([p for p in m["parts"] if p["name"] == "shell"][0]["bbox_mm"]["size"])   # in its print pose
# 40 across (nodes at 0, 90, 180, 270 deg); the print length less at most the tolerance at each lug end
assert abs(sh[1] - 40) < 1e-3 and abs(sh[2] - 40) < 1e-3, sh
assert 0 <= m["shell"]["print_length_mm"] - sh[0] <= 2 * m["tolerance_mm"] + 1e-4, (sh, m["shell"])
assert m["bend"]["allowed_deg"] >= m["bend"]["needed_deg"] > 19, m["bend"]
t = m["mass_g"]
assert abs(t["total"] - t["printed"] - 95) < 1e-6 and 100 < t["printed"] < 200, t
# the hole in use: the design's 15 deg, the only one
assert [h["slope_deg"] for h in m["anchor_holes"] if h["in_use"]] == [15], m["anchor_holes"]
# the buildability margins (issue 15): every rule holds, and three by hand from the design's numbers
g = m["margins"]
assert len(g) >= 25 and all(v is None or v >= 0 for v in g.values()), g
assert abs(g["shell.lug_layer"] - ((2.5 - 0.3) / 2 - 0.6)) < 1e-9, g["shell.lug_layer"]  # (wall - clearance)/2 - 0.6 mm
sl, sn = m["shell"]["slot_mm"]
ri = (40 - 2 * 2.5) / 2
assert abs(g["rod.web_slot"] - ((ri - 0.5) - (sl * sl / 4 + sn * sn / 4) ** 0.5)) < 1e-5, g["rod.web_slot"]  # web rim - slot corner
assert abs(g["shell.bend"] - (m["bend"]["allowed_deg"] - m["bend"]["needed_deg"])) < 1e-3, g["shell.bend"]
EOF
expect_out "export default" "anchors        the end shells pinned in the 15 deg hole"
expect_out "export default" 'rules hold (parts.json "margins")'

run export --json -o "$TMP/j"
expect_rc "export --json" 0
is_json "export --json"
expect_out "export --json" '"shell_count": 23'

# default folder: export/<design name>/
mkdir -p "$TMP/cwd"
(cd "$TMP/cwd" && "$SW" export >/dev/null 2>&1) && [ -s "$TMP/cwd/export/huang2023/parts.json" ] &&
    ok "default folder export/huang2023/" || bad "default folder export/huang2023/ not written"

# ---- every format ---------------------------------------------------------------
for fmt in stl 3mf obj ply; do
    ext=$fmt
    [ "$fmt" = stl ] && ext=stl
    run export -o "$TMP/f_$fmt" --format "$fmt"
    expect_rc "export --format $fmt" 0
    pycheck "format $fmt: files and manifest" "$TMP/f_$fmt" "$fmt" "$ext" "$TMP/e" <<'EOF'
import json, os, sys
d, fmt, ext, ref = sys.argv[1:5]
m = json.load(open(os.path.join(d, "parts.json")))
r = json.load(open(os.path.join(ref, "parts.json")))
assert m["format"] == fmt
for p, q in zip(m["parts"], r["parts"]):
    assert p["file"].endswith("." + ext) and os.path.getsize(os.path.join(d, p["file"])) > 0, p["file"]
    assert p["triangles"] == q["triangles"], (p["name"], p["triangles"], q["triangles"])
    assert abs(p["volume_mm3"] - q["volume_mm3"]) < 1e-6 * q["volume_mm3"]
EOF
done
pycheck "3mf is a zip with a model" "$TMP/f_3mf/shell.3mf" <<'EOF'
import sys, zipfile
z = zipfile.ZipFile(sys.argv[1])
assert z.testzip() is None and "3D/3dmodel.model" in z.namelist(), z.namelist()
assert z.read("3D/3dmodel.model").count(b"<triangle ") > 1000
EOF

# ---- print plate ------------------------------------------------------------------
run export -o "$TMP/plate" --bed 220x220
expect_rc "export --bed 220x220" 0
expect_out "export --bed" "shell_plate_1"
pycheck "plate: 23 shells on one 220 x 220 plate" "$TMP/plate" <<'EOF'
import json, os, sys
m = json.load(open(os.path.join(sys.argv[1], "parts.json")))
pl = [p for p in m["parts"] if p["plate"]]
sh = [p for p in m["parts"] if p["name"] == "shell"][0]
assert len(pl) == 1 and pl[0]["triangles"] == 23 * sh["triangles"], pl
assert pl[0]["checks"]["components"] == 23
s = pl[0]["bbox_mm"]["size"]
assert s[0] <= 220 and s[1] <= 220, s
EOF
expect_input_error "bed smaller than a shell" export -o "$TMP/x" --bed 30x30
expect_err "bed smaller than a shell" "the shell (40.0 mm across, "
expect_err "bed smaller than a shell" "[margin printer.shell_fit = -10 mm"
expect_input_error "bed lower than the anchors" export -o "$TMP/x" --bed 250x210x25
expect_err "bed lower than the anchors" "[margin printer.anchor_fit = "
# a web of 1e-300 mm reached CGAL and spun for minutes, deaf to SIGTERM
# (issue 19, finding 4): refused before any mesh, at once
expect_input_error "a web of 1e-300 mm" export -o "$TMP/x" --set shell.web_mm=1e-300
expect_err "a web of 1e-300 mm" "[margin shell.web_print = -0.8 mm"
# a foot of 1e-300 mm reached CGAL, whose check found the anchor
# self-intersecting (exit 1 after the meshing): refused before, exit 2
expect_input_error "a foot of 1e-300 mm" export -o "$TMP/x" --set anchor.foot_thickness_mm=1e-300
expect_err "a foot of 1e-300 mm" "[margin anchor.plate_print = -0.8 mm"
# a rod of 1e-300 (or 1e-20) mm crashed CGAL (SIGSEGV in gmp under its
# coplanar-faces intersection), one of 1e-9 mm spun in it (issue 19,
# findings 3, 4): refused before any mesh; the weight of such a design
# (mass_g: auto, the parts' volume model) is computed without meshing, in
# eval and in a study
for dia in 1e-300 1e-20 1e-9; do
    expect_input_error "a rod of $dia mm" export -o "$TMP/x" --set rod.diameter_mm=$dia
    expect_err "a rod of $dia mm" "[margin rod.joint_pin_wall = "
done
run eval --set rod.diameter_mm=1e-300 --mass auto --n-phi 24 --n-psi 4
expect_rc "eval --mass auto of a rod of 1e-300 mm" 0
cat >"$TMP/tinyrod.yaml" <<EOF
name: tinyrod
design: $SRC/designs/huang2023.yaml
set: {mass_g: auto, rod.diameter_mm: 1e-300}
terrains: [glass-beads-1mm]
objective: maximize speed
variables:
  motor.speed_rps: {min: 0.5, max: 3}
model: {n_phi: 24, n_psi: 4}
cases:
  - list: [{motor.speed_rps: 1}, {motor.speed_rps: 2}]
EOF
run study "$TMP/tinyrod.yaml" --db "$TMP/tinyrod.db" --quiet
expect_rc "a study of a rod of 1e-300 mm with mass_g: auto" 0
for bad_bed in 250 250x 0x210 250x210x0 1x2x3x4 250x-1; do
    expect_input_error "--bed $bad_bed" export -o "$TMP/x" --bed "$bad_bed"
    expect_err "--bed $bad_bed" "XxY or XxYxZ"
done

# ---- the user's printer: the rod split to fit the bed (issue 15) ---------------------
run export "$SRC/designs/huang2023.yaml" -o "$TMP/b250" --bed 250x210
expect_rc "export --bed 250x210" 0
expect_out "export --bed 250x210" "rod joints     2 segments, 1 half-lap joint (12 mm laps)"
expect_out "export --bed 250x210" "checked for 0.02 N m (assumed: the motor has no torque line)"
pycheck "--bed 250x210: rod segments that fit the bed" "$TMP/b250" <<'EOF'
import json, math, os, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "parts.json")))
assert m["printer"]["bed_mm"] == [250, 210, 210], m["printer"]   # z: the design's printer
sp = m["rod_split"]
assert sp["segments"] == 2 and len(sp["joints_s_mm"]) == 1, sp
assert sp["pins"]["count"] == 2 and sp["pins"]["diameter_mm"] == 1.75 and "how_to_join" in sp, sp
assert sp["joint_capacity_Nm"] >= sp["torque_Nm"] == 0.02 and sp["torque_assumed"], sp
segs = [p for p in m["parts"] if p.get("segment")]
assert [p["name"] for p in segs] == ["rod_1", "rod_2"] and [p["segment"] for p in segs] == [1, 2], segs
def room(w, h, bx, by):   # the most room a w x h box leaves on the bed at any turn (0.01 deg steps)
    return max(min(bx - (w * math.cos(a) + h * math.sin(a)), by - (w * math.sin(a) + h * math.cos(a)))
               for a in (i * 0.01 * math.pi / 180 for i in range(9001)))
for p in segs:
    sx, sy, sz = p["bbox_mm"]["size"]
    # as written: within 250 x 210 (or turned 90 deg), or the box fits turned; 210 mm high at most
    assert (sx <= 250 and sy <= 210) or (sx <= 210 and sy <= 250) or room(sx, sy, 250, 210) >= 0, p["bbox_mm"]
    assert sz <= 210 and p["bed"]["room_mm"] >= 0, p
    assert p["checks"]["closed"] and p["checks"]["manifold"] and not p["checks"]["self_intersecting"], p
    assert p["checks"]["components"] == 1 and p["count"] == 1
# one piece would not fit: the two segments together are longer than the bed's diagonal
assert sum(max(p["bbox_mm"]["size"]) for p in segs) > math.hypot(250, 210), segs
g = m["margins"]
assert g["rod.joint_pin_wall"] > 0 and g["rod.joint_torque"] > 0 and g["printer.rod_fit"] >= 0, g
assert abs(g["rod.joint_pin_wall"] - (2.0 - (1.75 + 0.3) / 2 - 2 * 0.4)) < 1e-9, g   # rod r - hole r - 2 nozzles
EOF
design strong.yaml "motor:
  stall_torque_Nm: 0.4
  no_load_rps: 3"
expect_input_error "joints weaker than the motor" export "$TMP/strong.yaml" -o "$TMP/x" --bed 250x210
# the line's torque at the design's 1.5 rev/s: 0.4 (1 - 1.5 / 3) = 0.2 N m
expect_err "joints weaker than the motor" "the rod's joints do not carry 0.2 N m (motor.stall_torque_Nm's line at motor.speed_rps)"
expect_err "joints weaker than the motor" "[margin rod.joint_torque = -"
run export -o "$TMP/b400" --bed 400x400x250
expect_rc "export --bed 400x400x250" 0
pycheck "--bed 400x400x250: the rod in one piece" "$TMP/b400" <<'EOF'
import json, os, sys
m = json.load(open(os.path.join(sys.argv[1], "parts.json")))
assert m["printer"]["bed_mm"] == [400, 400, 250] and m["rod_split"] == {"segments": 1}, (m["printer"], m["rod_split"])
assert [p["name"] for p in m["parts"] if not p["plate"]] == ["rod", "shell", "head_anchor", "tail_anchor"]
assert m["margins"]["rod.joint_torque"] is None   # the joints' rules do not apply
EOF

# ---- bad designs and options: exit 2 with the reason ---------------------------------
design thick.yaml "rod:
  diameter_mm: 6.5"
expect_input_error "rod thicker than the web" export "$TMP/thick.yaml" -o "$TMP/x"
expect_err "rod thicker than the web" "thicker than the web allows"
expect_err_re "rod thicker than the web" "slot [0-9.]+ x [0-9.]+ mm"
expect_err_re "rod thicker than the web names its margin" "\[margin rod.web_slot = -[0-9.]+ mm; "
expect_err "rod thicker than the web: the study constraint that holds it" "a study holds it with the constraint margin.rod.web_slot_mm: {min: 0}]"
design negc.yaml "shell:
  clearance_mm: -0.2"
expect_input_error "negative clearance" export "$TMP/negc.yaml" -o "$TMP/x"
expect_err "negative clearance" "shell.clearance_mm = -0.2 is out of range"
design zeroc.yaml "shell:
  clearance_mm: 0"
expect_input_error "zero clearance" export "$TMP/zeroc.yaml" -o "$TMP/x"
expect_err "zero clearance" "need a clearance"
design wide.yaml "shell:
  wall_mm: 4.5"
expect_input_error "helix wider than the shell's inside" export "$TMP/wide.yaml" -o "$TMP/x"
expect_err "helix wider than the shell's inside" "does not fit the shells"
design tight.yaml "rod:
  coils: 3.5"
expect_input_error "chain cannot bend" export "$TMP/tight.yaml" -o "$TMP/x"
expect_err_re "chain cannot bend" "cannot bend as far as the wave needs: [0-9.]+ deg .* allows [0-9.]+ deg"
expect_input_error "unknown format" export --format step -o "$TMP/x"
expect_err "unknown format" "stlb, stl, 3mf, obj or ply"
expect_input_error "tolerance 0" export --tolerance 0 -o "$TMP/x"
expect_input_error "tolerance not a number" export --tolerance fine -o "$TMP/x"
expect_input_error "unknown option" export --frobnicate
if [ ! -e "$TMP/x/parts.json" ]; then ok "rejected designs write no manifest"; else bad "a rejected design wrote parts.json"; fi

# ---- runtime failure: the folder cannot be made --------------------------------------
: >"$TMP/file"
run export -o "$TMP/file/sub"
expect_rc "unwritable folder" 1
expect_err "unwritable folder" "not a folder"

# ---- interrupted exports: no partial file ---------------------------------------------
# SIGINT / SIGTERM: the export stops at its next step and removes its
# temporary files (exit 130); SIGKILL: temporaries may stay (hidden names)
# but every file under a final name is complete.
check_folder() { # what dir rc allow_temps
    python3 - "$2" "$3" "$4" <<'EOF'
import json, os, sys
d, rc, allow_temps = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
names = os.listdir(d) if os.path.isdir(d) else []
temps = [n for n in names if ".tmp-" in n]
assert allow_temps or not temps, temps
for n in names:
    if n.endswith(".stl") and ".tmp-" not in n:
        size = os.path.getsize(os.path.join(d, n))
        with open(os.path.join(d, n), "rb") as f:
            f.seek(80)
            count = int.from_bytes(f.read(4), "little")
        assert size == 84 + 50 * count and count > 0, (n, size, count)   # complete
if "parts.json" in names:
    m = json.load(open(os.path.join(d, "parts.json")))
    assert all(p["file"] in names for p in m["parts"])
assert (rc == 0) == ("parts.json" in names) or rc == 137, (rc, names)
EOF
}
for sig in INT TERM KILL; do
    for delay in 0.05 0.2 0.4; do
        d="$TMP/int_${sig}_$delay"
        rc=0
        "$SW" export -o "$d" >/dev/null 2>&1 &
        pid=$!
        sleep "$delay"
        kill -s "$sig" "$pid" 2>/dev/null || true
        wait "$pid" || rc=$?
        case "$sig:$rc" in
        # TERM:143: the signal came before the handler was installed (a loaded
        # machine can take longer than 0.05 s to start); check_folder still applies
        INT:0 | INT:130 | TERM:0 | TERM:130 | TERM:143 | KILL:0 | KILL:137) ;;
        *) bad "SIG$sig after ${delay}s: exit $rc" ;;
        esac
        if msg=$(check_folder "SIG$sig" "$d" "$rc" "$([ "$sig" = KILL ] && echo 1 || echo 0)" 2>&1); then
            ok "SIG$sig after ${delay}s (exit $rc): no partial file"
        else
            bad "SIG$sig after ${delay}s (exit $rc): $(echo "$msg" | tail -1)"
        fi
    done
done

# ---- eval --mass auto -------------------------------------------------------------------
run eval --mass auto
expect_rc "eval --mass auto" 0
expect_out "eval --mass auto" "mass (auto)"
if grep -qE "mass \(auto\) +2[0-9]{2}\.[0-9] g" "$TMP/out"; then ok "eval --mass auto: printed parts + motor ~ 200 g"
else bad "eval --mass auto: $(grep mass "$TMP/out")"; fi
expect_input_error "eval --mass 12" eval --mass 12

# ---- provenance (issue 15): STL headers and the design's hash -------------------------------
# the hash is of the design's canonical text, what `design show` prints
"$SW" design show >"$TMP/design.txt"
design paper.yaml "name: paper
rod:
  length_mm: 300"
"$SW" design show "$TMP/paper.yaml" >"$TMP/design_file.txt"
run export "$TMP/paper.yaml" -o "$TMP/prov"
expect_rc "export paper.yaml" 0
pycheck "STL headers name tool, design, part and hash; parts.json has the design's SHA-256" "$TMP/e" "$TMP/design.txt" \
    "$TMP/prov" "$TMP/design_file.txt" "$TMP/f_3mf" <<'EOF'
import hashlib, json, os, sys, zipfile
for d, text in ((sys.argv[1], sys.argv[2]), (sys.argv[3], sys.argv[4])):
    m = json.load(open(os.path.join(d, "parts.json")))
    h = hashlib.sha256(open(text, "rb").read()).hexdigest()   # Python's SHA-256, not the library's
    assert m["design_sha256"] == h, (d, m["design_sha256"], h)
    for p in m["parts"]:
        head = open(os.path.join(d, p["file"]), "rb").read(80)
        want = "%s design %s part %s sha256 %s" % (m["generator"], m["design"], p["name"], h[:12])
        assert head.rstrip(b"\0").decode() == want and not head.startswith(b"solid"), (p["file"], head, want)
z = zipfile.ZipFile(os.path.join(sys.argv[5], "shell.3mf")).read("3D/3dmodel.model").decode()
assert '<metadata name="Description">sidewind ' in z and " part shell sha256 " in z, z[:400]
EOF

# ---- slicer settings beside the parts (issue 15, slicer.c) ---------------------------------
# a PrusaSlicer config per part from the design's printer (here not the default one; a finer nozzle,
# as a coarser one's strokes leave the anchors' engraved hole labels no room) and its print stats
design p6.yaml "name: p6
printer:
  nozzle_mm: 0.3
  layer_mm: 0.15
  bed_x_mm: 300
  bed_y_mm: 280
  bed_z_mm: 250"
run export "$TMP/p6.yaml" -o "$TMP/p6"
expect_rc "export p6.yaml" 0
if grep -qE "^  slicer +rod.ini: brim [0-9]+ mm, supports; shell.ini: brim [0-9]+ mm" "$TMP/out"; then
    ok "export p6.yaml: the slicer line"
else bad "export p6.yaml: no slicer line: $(grep slicer "$TMP/out")"; fi
pycheck "slicer settings: the design's printer, supports as parts.json says, a brim only under 100 mm^2" \
    "$TMP/p6" 0.3 0.15 "0x0,300x0,300x280,0x280" 250 "$TMP/e" 0.4 0.2 "0x0,250x0,250x210,0x210" 210 <<'EOF'
import json, os, sys
a = sys.argv[1:]
for d, nozzle, layer, bed, height in (a[0:5], a[5:10]):
    m = json.load(open(os.path.join(d, "parts.json")))
    for p in m["parts"]:
        if p["plate"]: continue
        ini = dict(l.strip().split(" = ", 1) for l in open(os.path.join(d, p["print_settings"])) if " = " in l and l[0] != "#")
        want = {"nozzle_diameter": nozzle, "layer_height": layer, "first_layer_height": layer,
                "bed_shape": bed, "max_print_height": height}
        assert all(ini[k] == v for k, v in want.items()), (d, p["name"], ini, want)
        sup = p["print"]["supports_needed"]
        assert ini["support_material"] == ("1" if sup else "0"), (p["name"], ini)
        assert (ini.get("support_material_threshold"), ini.get("support_material_auto")) == (("45", "1") if sup else (None, None))
        big = p["print"]["first_layer_mm2"] >= 100
        assert (float(ini["brim_width"]) == 0) == big and p["brim_mm"] == float(ini["brim_width"]), (p["name"], ini, p)
        assert big or 3 <= p["brim_mm"] <= 10 and ini["brim_type"] == "outer_only", (p["name"], ini)
    # the anchors stand on their base (over 1800 mm^2): no brim
    assert all(p["brim_mm"] == 0 for p in m["parts"] if p["name"].endswith("anchor")), m["parts"]
EOF
pycheck "3mf: PrusaSlicer's object settings (Metadata/Slic3r_PE_model.config) as the .ini says" "$TMP/f_3mf" <<'EOF'
import json, os, sys, zipfile
import xml.etree.ElementTree as ET
d = sys.argv[1]
m = json.load(open(os.path.join(d, "parts.json")))
for p in m["parts"]:
    z = zipfile.ZipFile(os.path.join(d, p["file"]))
    obj = ET.fromstring(z.read("Metadata/Slic3r_PE_model.config")).find("object")
    meta = {e.get("key"): e.get("value") for e in obj.findall("metadata")}
    ini = dict(l.strip().split(" = ", 1) for l in open(os.path.join(d, p["print_settings"])) if " = " in l and l[0] != "#")
    for k in ("layer_height", "brim_width", "support_material", "support_material_threshold", "brim_type"):
        assert meta.get(k) == ini.get(k), (p["name"], k, meta.get(k), ini.get(k))
    vol = obj.find("volume")   # one volume over every triangle
    assert (vol.get("firstid"), vol.get("lastid")) == ("0", str(p["triangles"] - 1)), (p["name"], vol.attrib)
EOF

# ---- a slicer, as a user would -------------------------------------------------------------
if command -v prusa-slicer >/dev/null; then
    export HOME="$TMP/home"
    mkdir -p "$HOME"
    for f in rod_1 rod_2 shell head_anchor tail_anchor b250/rod_1 b250/rod_2; do
        case $f in b250/*) stl="$TMP/$f.stl" ;; *) stl="$TMP/e/$f.stl" ;; esac
        info=$(prusa-slicer --info "$stl" 2>/dev/null || true)
        # manifold, and none of the fields PrusaSlicer prints when it had to
        # repair the mesh (open edges, fixed/removed/added/reversed facets)
        if echo "$info" | grep -q "^manifold = yes" &&
            ! echo "$info" | grep -qE "^(open_edges|needed_repair|degenerate_facets|edges_fixed|facets_removed|facets_added|facets_reversed|backwards_edges) = ([1-9]|yes)"; then
            ok "prusa-slicer --info $f.stl: manifold, no repair"
        else bad "prusa-slicer --info $f.stl: $(echo "$info" | grep -v '\[trace\]' | tr '\n' ' ')"; fi
        # on the printer's bed, 250 x 210 mm: the rod's segments fit it
        out="$TMP/$(echo "$f" | tr / _).gcode"
        if prusa-slicer --export-gcode --bed-shape 0x0,250x0,250x210,0x210 --max-print-height 210 "$stl" \
            --output "$out" >"$TMP/slice.log" 2>&1 && grep -q "^G1" "$out"; then ok "prusa-slicer slices $f.stl on a 250 x 210 bed"
        else bad "prusa-slicer could not slice $f.stl: $(grep -v trace "$TMP/slice.log" | tail -1)"; fi
    done
    # the control: the whole rod (331 mm) is refused on that bed ("Objects could not fit on the bed")
    if prusa-slicer --export-gcode --bed-shape 0x0,250x0,250x210,0x210 "$TMP/b400/rod.stl" \
        --output "$TMP/whole.gcode" >"$TMP/slice.log" 2>&1; then bad "prusa-slicer sliced the whole rod on a 250 x 210 bed"
    elif grep -q "could not fit on the bed" "$TMP/slice.log"; then ok "prusa-slicer: the whole rod does not fit a 250 x 210 bed"
    else bad "prusa-slicer failed on the whole rod otherwise: $(grep -v trace "$TMP/slice.log" | tail -1)"; fi
    # the print pose (issue 15): each part's first layer as PrusaSlicer extrudes it, against
    # parts.json's; supports where PrusaSlicer generates them at the same 45 deg threshold
    for f in rod_1 rod_2 shell head_anchor tail_anchor; do
        if prusa-slicer --export-gcode --first-layer-height 0.2 --layer-height 0.2 --skirts 0 \
            --support-material --support-material-threshold 45 "$TMP/e/$f.stl" --output "$TMP/p_$f.gcode" \
            >"$TMP/slice.log" 2>&1; then
            pycheck "$f.stl: first layer and supports as PrusaSlicer slices it" "$TMP/e" "$f" "$TMP/p_$f.gcode" <<'EOF'
import json, math, os, re, sys
d, name, gcode = sys.argv[1:4]
p = [q for q in json.load(open(os.path.join(d, "parts.json")))["parts"] if q["name"] == name][0]["print"]
# layer 1: every extruding move but the support's, each line's length times its spacing
# (width - height (1 - pi/4), PrusaSlicer's flow model: the strip a line covers beside
# the next) from the ;WIDTH/;HEIGHT/;TYPE annotations; the same from the filament pushed
# (E, 1.75 mm) over the layer's 0.2 mm: the two must agree
x = y = e = 0.0; w = h = None; layer = 0; typ = ""; area = vol = 0.0; support = False
for line in open(gcode):
    if line.startswith(";LAYER_CHANGE"): layer += 1; continue
    if line.startswith(";WIDTH:"): w = float(line[7:]); continue
    if line.startswith(";HEIGHT:"): h = float(line[8:]); continue
    if line.startswith(";TYPE:"):
        typ = line[6:].strip(); support |= typ.startswith("Support material"); continue
    if line.startswith("G92"):
        g = re.search(r"E([-\d.]+)", line); e = float(g.group(1)) if g else e; continue
    if not line.startswith("G1 "): continue
    nx, ny, ne = x, y, e
    for t in line.split(";")[0].split()[1:]:
        if t[0] == "X": nx = float(t[1:])
        elif t[0] == "Y": ny = float(t[1:])
        elif t[0] == "E": ne = float(t[1:])
    L = math.hypot(nx - x, ny - y)
    if layer == 1 and ne > e and L > 0 and not typ.startswith("Support material"):
        area += L * (w - h * (1 - math.pi / 4)); vol += (ne - e) * math.pi * 1.75 ** 2 / 4
    x, y, e = nx, ny, ne
assert abs(vol / 0.2 - area) < 1e-3 * area + 0.05, (area, vol / 0.2)
# the slicer's lines follow the outline within a fraction of their width (0.4 mm nozzle,
# 0.8 mm first-layer lines): on the anchors' and the shell's sections (50..2300 mm^2)
# within 3 % (measured 0.6..1.6 %); the rod lies on thin strips (under 1 mm wide, the
# lines' own width), which it fills to within 0.05 mm a side over their 15..25 mm: 1.5 mm^2
ref = p["first_layer_mm2"]
assert abs(area - ref) <= 0.03 * ref + 1.5, (name, "PrusaSlicer", area, "parts.json", ref)
assert p["supports_needed"] == support, (name, p, "PrusaSlicer generates support:", support)
print("%s: first layer %.2f mm^2 (PrusaSlicer %.2f), overhang %.1f mm^2, supports %s (PrusaSlicer %s)"
      % (name, ref, area, p["overhang_mm2"], p["supports_needed"], support), file=sys.stderr)
EOF
        else bad "prusa-slicer could not slice $f.stl with supports: $(grep -v trace "$TMP/slice.log" | tail -1)"; fi
    done
    # each part sliced with its own settings file (issue 15): PrusaSlicer reads every key (its G-code
    # echoes the config), layer 1's part + brim (not the support) reaches 100 mm^2, supports and brim as asked
    # (b250: the issue's `export designs/huang2023.yaml --bed 250x210`); the 3MF alone, which
    # carries the object settings (brim, supports, layer height; the first layer's height is
    # the printer's, given here)
    for df in e/rod_1 e/rod_2 e/shell e/head_anchor e/tail_anchor b250/shell f_3mf/shell; do
        f=${df#*/}
        case $df in
        f_3mf/*) args=(--first-layer-height 0.2 --export-gcode "$TMP/$df.3mf") ;;
        *) args=(--load "$TMP/$df.ini" --export-gcode "$TMP/$df.stl") ;;
        esac
        if prusa-slicer --skirts 0 "${args[@]}" --output "$TMP/l_${df/\//_}.gcode" >"$TMP/slice.log" 2>&1; then
            pycheck "$df with its settings: first layer >= 100 mm^2, the settings as written" "$TMP/${df%/*}" "$f" \
                "$TMP/l_${df/\//_}.gcode" <<'EOF'
import json, math, os, re, sys
d, name, gcode = sys.argv[1:4]
p = [q for q in json.load(open(os.path.join(d, "parts.json")))["parts"] if q["name"] == name][0]
ini = dict(l.strip().split(" = ", 1) for l in open(os.path.join(d, p["print_settings"])) if " = " in l and l[0] != "#")
echo = dict(l[2:].rstrip("\n").split(" = ", 1) for l in open(gcode) if l.startswith("; ") and " = " in l)
if p["format"] != "3mf":   # a 3MF's object settings are not echoed with the print's
    assert all(echo.get(k) == v for k, v in ini.items()), [(k, v, echo.get(k)) for k, v in ini.items() if echo.get(k) != v]
# layer 1's extruded area as the pose block measures it (line length x spacing), by type
x = y = e = 0.0; w = h = None; layer = 0; typ = ""; area = {}; support = False
for line in open(gcode):
    if line.startswith(";LAYER_CHANGE"): layer += 1; continue
    if line.startswith(";WIDTH:"): w = float(line[7:]); continue
    if line.startswith(";HEIGHT:"): h = float(line[8:]); continue
    if line.startswith(";TYPE:"):
        typ = line[6:].strip(); support |= typ.startswith("Support material"); continue
    if line.startswith("G92"):
        g = re.search(r"E([-\d.]+)", line); e = float(g.group(1)) if g else e; continue
    if not line.startswith("G1 "): continue
    nx, ny, ne = x, y, e
    for t in line.split(";")[0].split()[1:]:
        if t[0] == "X": nx = float(t[1:])
        elif t[0] == "Y": ny = float(t[1:])
        elif t[0] == "E": ne = float(t[1:])
    L = math.hypot(nx - x, ny - y)
    if layer == 1 and ne > e and L > 0:
        area[typ] = area.get(typ, 0) + L * (w - h * (1 - math.pi / 4))
    x, y, e = nx, ny, ne
brim = area.get("Skirt/Brim", 0.0)   # all brim: --skirts 0
part = sum(v for k, v in area.items() if k != "Skirt/Brim" and not k.startswith("Support material"))
# the issue's done-when: the part and its brim hold >= 100 mm^2 of the bed (the support's own
# first layer, 480 mm^2 under the shell, is not counted: it breaks away)
assert part + brim >= 100, (name, "part", part, "brim", brim, p["brim_mm"])
assert (brim > 0) == (p["brim_mm"] > 0), (name, brim, p["brim_mm"])
assert support == p["print"]["supports_needed"], (name, support)
print("%s: layer 1 part %.1f + brim %.1f mm^2 (%g mm brim, estimated %.1f), supports %s"
      % (name, part, brim, p["brim_mm"], p["brim_estimate_mm2"], support), file=sys.stderr)
EOF
        else bad "prusa-slicer could not slice $df with its settings: $(grep -v trace "$TMP/slice.log" | tail -1)"; fi
    done
    if prusa-slicer --export-gcode "$TMP/f_3mf/shell.3mf" --output "$TMP/s3.gcode" >"$TMP/slice.log" 2>&1; then
        ok "prusa-slicer slices shell.3mf"
    else bad "prusa-slicer could not slice shell.3mf"; fi
else
    echo "note - prusa-slicer is not installed: the slicing checks did not run (scripts/install-deps.sh installs it)"
fi

finish
