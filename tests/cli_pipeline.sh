#!/usr/bin/env bash
# End to end, as scripts/main-job.sh runs it: optimize the paper robot, export
# the best design's parts, re-evaluate it, and report it beside the paper's
# robot.  The optimizer's best design must be taken as is by eval, export
# and report, and the numbers must agree between the outputs.
set -uo pipefail
source "$(dirname "$0")/lib_cli.sh"

run optimize "$SRC/designs/study-paper-robot.yaml" -o "$TMP/opt" --quiet
expect_rc "optimize the paper-robot study" 0
[ -f "$TMP/opt/best.yaml" ] && ok "best.yaml written" || bad "no best.yaml"

run eval "$TMP/opt/best.yaml" --json
expect_rc "eval the best design" 0
cp "$TMP/out" "$TMP/best.json"
if python3 - "$TMP/opt/summary.json" "$TMP/best.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); e = json.load(open(sys.argv[2]))
best = s["best_objective"]; v = e["speed_mm_s"]
sys.exit(0 if abs(best - v) <= 1e-9 * max(1.0, abs(best)) else 1)
PY
then ok "eval of best.yaml equals the study's best objective"; else bad "eval of best.yaml differs from summary.json"; fi

run export "$TMP/opt/best.yaml" -o "$TMP/parts"
expect_rc "export the best design" 0
if python3 - "$TMP/parts/parts.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
names = sorted(p["name"] for p in m["parts"])
# the rod whole, or split into the segments the printer's bed takes (rod_1, rod_2, ...)
rods = [n for n in names if n == "rod" or n.startswith("rod_")]
n_seg = m.get("rod_split", {}).get("segments", 1)
ok = [n for n in names if n not in rods] == ["head_anchor", "shell", "tail_anchor"]
ok = ok and (rods == ["rod"] if n_seg == 1 else rods == ["rod_%d" % (i + 1) for i in range(n_seg)])
ok = ok and all(p["checks"]["closed"] and p["checks"]["manifold"] and p["volume_mm3"] > 0 for p in m["parts"])
sys.exit(0 if ok else 1)
PY
then ok "the best design's four parts pass their checks"; else bad "parts.json of the best design"; fi

run report "$SRC/designs/huang2023.yaml" "$TMP/opt/best.yaml" --study "$TMP/opt" --parts "$TMP/parts" \
    -o "$TMP/report.html" --no-renders --quiet
expect_rc "report the two designs with the study and the parts" 0
# every src/href must be inline (data:) or an anchor (#): nothing loads from elsewhere
if [ -s "$TMP/report.html" ] && grep -q "paper-robot" "$TMP/report.html" &&
    ! grep -oiE "(src|href)=[\"'][^\"']*" "$TMP/report.html" | grep -viE "=[\"'](data:|#)" | grep -q .; then
    ok "report written, self-contained"
else bad "report missing or loads external resources"; fi

# ---- a geometry study's best design exports, with or without the hand-derived
# clearance the web needs (issue 15): the parts' buildability margins are an
# implicit constraint (buildability_margin >= 0) ---------------------------------
sed -e 's|^design: huang2023.yaml|design: '"$SRC"'/designs/huang2023.yaml|' \
    -e 's|helix_clearance_mm: {min: 1.6}|helix_clearance_mm: {min: 0}|' "$SRC/designs/study-geometry.yaml" >"$TMP/geo-free.yaml"
grep -q "helix_clearance_mm: {min: 0}" "$TMP/geo-free.yaml" && ok "study without the hand-derived clearance" ||
    bad "the study-geometry.yaml edit did not apply"
for study in "$SRC/designs/study-geometry.yaml" "$TMP/geo-free.yaml"; do
    name=$(basename "$study" .yaml)
    run optimize "$study" -o "$TMP/$name" --quiet --no-sensitivities
    expect_rc "optimize $name" 0
    pycheck "$name: buildability_margin >= 0 holds, implicit" "$TMP/$name/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
c = [c for c in s["constraints"] if c["quantity"] == "buildability_margin"]
assert len(c) == 1 and c[0]["implicit"] and c[0]["holds"], c
PY
    run export "$TMP/$name/best.yaml" -o "$TMP/$name/parts"
    expect_rc "export the best design of $name" 0
    expect_out "export the best design of $name" "checks         every mesh closed"
    # its mass is its own (the study says mass_g: auto): what the optimizer
    # weighed is what its meshed parts weigh, within the volume model's 0.5 %
    # (tests/test_volume), and not the base design's
    pycheck "$name: the best design's mass is its own parts' mass" "$TMP/$name/summary.json" \
        "$TMP/$name/parts/parts.json" "$TMP/$name/best.yaml" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); m = json.load(open(sys.argv[2]))
assert s["mass"]["source"].startswith("auto"), s["mass"]
w, built = s["mass"]["best_mass_g"], m["mass_g"]["total"]
assert abs(w - built) <= 0.005 * built, (w, built)
assert abs(w - 245.0) > 5, w   # the paper robot's 245 g would be the base design's, not this one's
assert "mass_g: auto" in open(sys.argv[3]).read()
PY
done
finish
