#!/usr/bin/env bash
# End-to-end tests of `sidewind design show` and `sidewind terrain list|show`
# against the installed binary ($SW, set by ctest).
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"
DATA=$SRC/tests/data/io

# ---- design show ----------------------------------------------------------
run design show
expect_rc "design show" 0
expect_quiet "design show"
expect_out "design show" "name: huang2023"
expect_out "design show" "helix_angle_deg: 60"
expect_out "design show" "slope_holes_deg: [0, 7.5, 15, 22.5, 30]"
expect_out "design show" "mass_g: 245"
expect_out "design show" "# derived"
expect_out "design show" "#   amplitude_mm: 13.9261"

# the output loads back and shows the same thing
cp "$TMP/out" "$TMP/shown.yaml"
run design show "$TMP/shown.yaml"
expect_rc "design show <its own output>" 0
if cmp -s "$TMP/out" "$TMP/shown.yaml"; then ok "design show output is a fixed point"; else
    bad "design show output differs after reloading"
    diff "$TMP/shown.yaml" "$TMP/out" | head -10 | sed 's/^/    /'
fi

run design show "$SRC/designs/huang2023.yaml"
expect_rc "design show huang2023.yaml" 0
expect_out "design show huang2023.yaml" "coils: 2"

run design show "$DATA/partial.yaml"
expect_rc "design show partial.yaml" 0
expect_out "design show partial.yaml" "coils: 3"
expect_out "design show partial.yaml" "speed_rps: 2.25"
expect_out "design show partial.yaml" "name: partial"

run design show "$DATA/design.json"
expect_rc "design show design.json" 0
expect_out "design show design.json" "name: json-robot"

run design show --json
expect_rc "design show --json" 0
is_json "design show --json"
if python3 - "$TMP/out" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["name"] == "huang2023"
assert d["rod"]["helix_angle_deg"] == 60 and d["rod"]["coils"] == 2
assert d["anchor"]["slope_holes_deg"] == [0, 7.5, 15, 22.5, 30]
assert d["mass_g"] == 245
assert abs(d["derived"]["amplitude_mm"] - 13.926) < 1e-3
assert d["derived"]["slope_in_hole_set"] is True
assert isinstance(d["derived"]["shell_count"], int)
EOF
then ok "design show --json: keys and values"; else bad "design show --json: keys and values"; fi

# without its "derived" object the JSON output is a design file too
cp "$TMP/out" "$TMP/shown.json"
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("derived"); json.dump(d, open(sys.argv[2], "w"))' \
    "$TMP/shown.json" "$TMP/input.json"
run design show "$TMP/input.json" --json
expect_rc "design show <its own JSON>" 0
if cmp -s "$TMP/out" "$TMP/shown.json"; then ok "design show --json output is a fixed point"; else
    bad "design show --json output differs after reloading"
fi

run design show "$DATA/bad_unknown.yaml"
expect_rc "design show bad_unknown.yaml" 2
expect_err "design show bad_unknown.yaml" "bad_unknown.yaml:3:3: unknown key 'rod.helix_angel_deg'"
expect_err "design show bad_unknown.yaml" "did you mean 'rod.helix_angle_deg'?"

run design show "$DATA/bad_syntax.yaml"
expect_rc "design show bad_syntax.yaml" 2
expect_err "design show bad_syntax.yaml" "bad_syntax.yaml:3:2: "
if [ "$(wc -l <"$TMP/err")" -eq 1 ]; then ok "design show bad_syntax.yaml: one line of error"; else
    bad "design show bad_syntax.yaml: $(wc -l <"$TMP/err") lines on stderr (libfyaml printing?)"
fi

run design show "$DATA/bad_range.yaml"
expect_rc "design show bad_range.yaml" 2
expect_err "design show bad_range.yaml" "bad_range.yaml:2:14: rod.length_mm = -350 is out of range"

run design show "$DATA/nofit.yaml"
expect_rc "design show nofit.yaml" 2
expect_err "design show nofit.yaml" "the helix does not fit the shells"

run design show "$DATA/no-such-file.yaml"
expect_rc "design show missing file" 2
expect_err "design show missing file" "no-such-file.yaml: cannot open design file"

run design show "$DATA/empty.yaml"
expect_rc "design show empty.yaml" 2
expect_err "design show empty.yaml" "empty"

run design show --bogus
expect_rc "design show --bogus" 2
expect_err "design show --bogus" "unknown option '--bogus'"

run design show a.yaml b.yaml
expect_rc "design show two files" 2

run design frobnicate
expect_rc "design frobnicate" 2
expect_err "design frobnicate" "unknown subcommand 'frobnicate'"

run design
expect_rc "design (no subcommand)" 2

run design --help
expect_rc "design --help" 0
expect_out "design --help" "usage: sidewind design show"

run design show --help
expect_rc "design show --help" 0
expect_out "design show --help" "--json"

# ---- terrain list / show ----------------------------------------------------
run terrain list
expect_rc "terrain list" 0
expect_quiet "terrain list"
if [ "$(wc -l <"$TMP/out")" -eq 3 ]; then ok "terrain list: 3 lines"; else bad "terrain list: $(wc -l <"$TMP/out") lines"; fi
if grep -E '^glass-beads-1mm +zeta 0\.33 N/cm\^3 +dh_mode front +0\.8-1 mm glass beads' "$TMP/out" >/dev/null; then
    ok "terrain list: glass-beads-1mm line"; else bad "terrain list: glass-beads-1mm line"; fi
if grep -E '^poppy-seeds-lp +own coefficients +dh_mode front +Li et al\. 2013' "$TMP/out" >/dev/null; then
    ok "terrain list: poppy-seeds-lp line"; else bad "terrain list: poppy-seeds-lp line"; fi
expect_out "terrain list" "poppy-seeds-cp"

run terrain list extra
expect_rc "terrain list extra" 2

run terrain show glass-beads-1mm
expect_rc "terrain show glass-beads-1mm" 0
expect_out "terrain show glass-beads-1mm" "name: glass-beads-1mm"
expect_out "terrain show glass-beads-1mm" "zeta_N_per_cm3: 0.33"
expect_out "terrain show glass-beads-1mm" "gamma0_deg: 13.8"
expect_out "terrain show glass-beads-1mm" "dh_mode: \"front\""
# k as fitted by the MPM calibration (designs/terrains/glass-beads-1mm-mpm.yaml), wall friction 2/3 phi
expect_out "terrain show glass-beads-1mm" "dh_k: 1.0452266932963132"
expect_out "terrain show glass-beads-1mm" "wall_friction_deg: 16"

# its output is a terrain file
cp "$TMP/out" "$TMP/glass.yaml"
run terrain show "$TMP/glass.yaml"
expect_rc "terrain show <its own output>" 0
expect_out "terrain show <its own output>" "zeta_N_per_cm3: 0.33"

run terrain show poppy-seeds-cp --json
expect_rc "terrain show poppy-seeds-cp --json" 0
is_json "terrain show poppy-seeds-cp --json"
if python3 -c 'import json,sys; t=json.load(sys.stdin); assert t["coefficients"]["Cm11"] == 0.018 and t["rho_c_kg_per_m3"] == 638' <"$TMP/out"; then
    ok "terrain show --json: coefficients"; else bad "terrain show --json: coefficients"; fi

run terrain show glass-beads-1mm --json
is_json "terrain show glass-beads-1mm --json"

run terrain show "$SRC/designs/terrains/poppy-seeds-cp.yaml"
expect_rc "terrain show poppy-seeds-cp.yaml" 0
expect_out "terrain show poppy-seeds-cp.yaml" "Cm11: 0.018"

run terrain show nosuch
expect_rc "terrain show nosuch" 2
expect_err "terrain show nosuch" "unknown terrain 'nosuch'"
expect_err "terrain show nosuch" "and no such file"

run terrain show glass-beads-1mn
expect_rc "terrain show glass-beads-1mn" 2
expect_err "terrain show glass-beads-1mn" "did you mean 'glass-beads-1mm'?"

run terrain show "$DATA/terrain_both.yaml"
expect_rc "terrain show terrain_both.yaml" 2
expect_err "terrain show terrain_both.yaml" "terrain_both.yaml:3:1: give either zeta_N_per_cm3"

run terrain show
expect_rc "terrain show (no name)" 2

run terrain --help
expect_rc "terrain --help" 0
expect_out "terrain --help" "terrain list"

finish
