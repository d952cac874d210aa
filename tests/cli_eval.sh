#!/usr/bin/env bash
# End-to-end tests of `sidewind eval` (and `--help`, `--version`, unknown
# commands) against the installed binary ($SW, set by ctest).
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"
DATA=$SRC/tests/data/cli

# save NAME: keep the last run's stdout as $TMP/NAME.json
save() { cp "$TMP/out" "$TMP/$1.json"; }
# expect_input_error WHAT ARGS...: exit 2, "sidewind: " message, no result on stdout
expect_input_error() { expect_rejected "$1" 'speed|sinkage|[{]' "${@:2}"; }

# ---- --help, --version, unknown command --------------------------------------
run --help
expect_rc "--help" 0
expect_out "--help" "usage: sidewind <command>"
expect_out "--help" "eval"
expect_out "--help" "sweep"

run eval --help
expect_rc "eval --help" 0
expect_out "eval --help" "usage: sidewind eval"
expect_out "eval --help" "--slope"
expect_out "eval --help" "--rps"
expect_out "eval --help" "--json"

version=$(sed -nE 's/^project\(sidewind VERSION ([0-9.]+).*/\1/p' "$SRC/CMakeLists.txt")
run --version
expect_rc "--version" 0
if [ -n "$version" ] && [ "$(cat "$TMP/out")" = "sidewind $version" ]; then ok "--version: prints 'sidewind $version'"
else bad "--version: prints '$(head -c 100 "$TMP/out")', want 'sidewind $version'"; fi

expect_input_error "unknown command" frobnicate
expect_err "unknown command" "unknown command 'frobnicate'"

run
expect_rc "no command" 2

# ---- eval of the embedded default --------------------------------------------
run eval
expect_rc "eval (no design)" 0
expect_quiet "eval (no design)"
expect_out "eval (no design)" "huang2023"
expect_out "eval (no design)" "glass-beads-1mm"

run eval --json
expect_rc "eval --json" 0
expect_quiet "eval --json"
is_json "eval --json"
save default

run eval --json --slope 0
expect_rc "eval --slope 0" 0
save s0
run eval --json --slope 22.5
expect_rc "eval --slope 22.5" 0
save s22
run eval --json --slope 30 --rps 2.5
expect_rc "eval --slope 30 --rps 2.5" 0
save s30
run eval --json --slope 12
expect_rc "eval --slope 12" 0
save s12
run eval --json --slope 15
expect_rc "eval --slope 15" 0
save s15
run eval --json --terrain poppy-seeds-cp --slope 22.5
expect_rc "eval --terrain poppy-seeds-cp" 0
save cp

# Every key of the issue, with its JSON type, in every result.
pycheck "eval --json: every key with the right type" \
    "$TMP/default.json" "$TMP/s0.json" "$TMP/s22.json" "$TMP/s30.json" "$TMP/s12.json" "$TMP/s15.json" "$TMP/cp.json" <<'EOF'
import json, math, sys
numbers = ["speed_mm_s", "heading_deg", "lateral_speed_mm_s", "axial_speed_mm_s",
           "body_lengths_per_cycle", "ride_height_mm", "sinkage_mm", "wave_bound_mm_s",
           "power_W", "torque_Nm", "cost_of_transport", "residual_N", "slope_deg", "motor_rps"]
bools = ["exceeds_wave_bound", "stuck", "converged", "slope_in_hole_set"]
for f in sys.argv[1:]:
    d = json.load(open(f))
    for k in numbers:
        assert k in d, f"{f}: no key {k}"
        v = d[k]
        # a stuck robot's cost of transport is infinite: null is its honest spelling
        if k == "cost_of_transport" and d.get("stuck") is True and v is None:
            continue
        assert isinstance(v, (int, float)) and not isinstance(v, bool), f"{f}: {k} = {v!r} is not a number"
        assert math.isfinite(v), f"{f}: {k} = {v!r}"
    for k in bools:
        assert k in d, f"{f}: no key {k}"
        assert isinstance(d[k], bool), f"{f}: {k} = {d[k]!r} is not true/false"
    assert "iterations" in d, f"{f}: no key iterations"
    assert isinstance(d["iterations"], int) and not isinstance(d["iterations"], bool) and d["iterations"] >= 0, \
        f"{f}: iterations = {d['iterations']!r} is not a count"
    assert isinstance(d.get("terrain"), str), f"{f}: terrain = {d.get('terrain')!r}"
EOF

pycheck "eval --json: converged, within the wave bound" \
    "$TMP/default.json" "$TMP/s0.json" "$TMP/s22.json" "$TMP/s30.json" "$TMP/s12.json" "$TMP/s15.json" "$TMP/cp.json" <<'EOF'
import json, sys
for f in sys.argv[1:]:
    d = json.load(open(f))
    assert d["converged"] is True, f"{f}: converged = {d['converged']}"
    assert d["exceeds_wave_bound"] is False, f"{f}: exceeds_wave_bound = {d['exceeds_wave_bound']}"
    assert 0 <= d["speed_mm_s"] <= d["wave_bound_mm_s"], f"{f}: speed {d['speed_mm_s']} vs bound {d['wave_bound_mm_s']}"
    assert d["residual_N"] >= 0, f"{f}: residual {d['residual_N']}"
    assert d["sinkage_mm"] > 0, f"{f}: sinkage {d['sinkage_mm']}"
EOF

pycheck "eval --json: speed = hypot(lateral, axial)" \
    "$TMP/default.json" "$TMP/s0.json" "$TMP/s22.json" "$TMP/s30.json" "$TMP/cp.json" <<'EOF'
import json, math, sys
for f in sys.argv[1:]:
    d = json.load(open(f))
    v, h = d["speed_mm_s"], math.hypot(d["lateral_speed_mm_s"], d["axial_speed_mm_s"])
    assert abs(v - h) <= 1e-6 * max(abs(v), abs(h)), f"{f}: speed {v} vs hypot {h}"
    if v > 0:  # heading: the direction of (axial, lateral) travel
        hd = math.degrees(math.atan2(d["lateral_speed_mm_s"], d["axial_speed_mm_s"]))
        dd = (d["heading_deg"] - hd + 180) % 360 - 180
        assert abs(dd) < 1e-4, f"{f}: heading {d['heading_deg']} vs atan2 {hd}"
EOF

pycheck "eval --json: body_lengths_per_cycle = speed / rps / (350 sin 60 mm)" \
    "$TMP/default.json" "$TMP/s0.json" "$TMP/s22.json" "$TMP/s30.json" "$TMP/cp.json" <<'EOF'
import json, math, sys
X = 350 * math.sin(math.radians(60))
for f in sys.argv[1:]:
    d = json.load(open(f))
    want = d["speed_mm_s"] / d["motor_rps"] / X
    got = d["body_lengths_per_cycle"]
    assert abs(got - want) <= 1e-6 * max(abs(got), abs(want)), f"{f}: {got} vs {want}"
EOF

pycheck "eval --json: wave_bound = L w cos(theta) cos(alpha) / (2 pi n)" \
    "$TMP/default.json" "$TMP/s0.json" "$TMP/s22.json" "$TMP/s30.json" "$TMP/s12.json" "$TMP/s15.json" "$TMP/cp.json" <<'EOF'
import json, math, sys
L, alpha, n = 350.0, math.radians(60), 2
for f in sys.argv[1:]:
    d = json.load(open(f))
    w = 2 * math.pi * d["motor_rps"]
    want = L * w * math.cos(math.radians(d["slope_deg"])) * math.cos(alpha) / (2 * math.pi * n)
    got = d["wave_bound_mm_s"]
    assert abs(got - want) <= 1e-6 * want, f"{f}: {got} vs {want}"
EOF

pycheck "eval: the inputs used are reported (defaults 15 deg, 1.5 rev/s; --slope, --rps)" \
    "$TMP/default.json" "$TMP/s0.json" "$TMP/s22.json" "$TMP/s30.json" "$TMP/s12.json" <<'EOF'
import json, sys
want = [(15, 1.5), (0, 1.5), (22.5, 1.5), (30, 2.5), (12, 1.5)]
for f, (s, r) in zip(sys.argv[1:], want):
    d = json.load(open(f))
    assert d["slope_deg"] == s and d["motor_rps"] == r, f"{f}: slope {d['slope_deg']}, rps {d['motor_rps']}"
    if f.endswith("default.json"):
        assert d["terrain"] == "glass-beads-1mm", d["terrain"]
EOF

pycheck "eval --slope 0: stuck, speed 0" "$TMP/s0.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["stuck"] is True, f"stuck = {d['stuck']}"
assert d["speed_mm_s"] == 0 and d["lateral_speed_mm_s"] == 0 and d["axial_speed_mm_s"] == 0, d["speed_mm_s"]
assert d["body_lengths_per_cycle"] == 0
EOF

pycheck "eval --slope 22.5: moves, heading within 45 deg of 90 (sidewinds)" "$TMP/s22.json" "$TMP/s30.json" <<'EOF'
import json, sys
for f in sys.argv[1:]:
    d = json.load(open(f))
    assert d["stuck"] is False, f"{f}: stuck"
    assert d["speed_mm_s"] > 0, f"{f}: speed {d['speed_mm_s']}"
    assert abs(d["heading_deg"] - 90) < 45, f"{f}: heading {d['heading_deg']}"
    assert abs(d["lateral_speed_mm_s"]) > abs(d["axial_speed_mm_s"]), f"{f}: not lateral"
    assert d["power_W"] > 0 and d["torque_Nm"] > 0 and d["cost_of_transport"] > 0, f"{f}: power {d['power_W']}"
EOF

pycheck "eval --json: power, torque = P / w" "$TMP/s22.json" "$TMP/s30.json" <<'EOF'
import json, math, sys
for f in sys.argv[1:]:
    d = json.load(open(f))
    w = 2 * math.pi * d["motor_rps"]
    assert abs(d["torque_Nm"] - d["power_W"] / w) <= 1e-6 * d["torque_Nm"], f"{f}: torque {d['torque_Nm']}"
    # cost of transport P / (m g |v|), m = 245 g
    cot = d["power_W"] / (0.245 * 9.80665 * d["speed_mm_s"] * 1e-3)
    assert abs(d["cost_of_transport"] - cot) <= 1e-4 * cot, f"{f}: CoT {d['cost_of_transport']} vs {cot}"
EOF

pycheck "eval: slope_in_hole_set false at 12 deg, true at 15, 0, 22.5" \
    "$TMP/s12.json" "$TMP/s15.json" "$TMP/s0.json" "$TMP/s22.json" <<'EOF'
import json, sys
want = [False, True, True, True]
for f, w in zip(sys.argv[1:], want):
    d = json.load(open(f))
    assert d["slope_in_hole_set"] is w, f"{f}: slope_in_hole_set = {d['slope_in_hole_set']}"
EOF
run eval --slope 12
expect_rc "eval --slope 12 (text)" 0
expect_out "eval --slope 12 (text)" "not in the hole set"

pycheck "eval --terrain poppy-seeds-cp: terrain key, a different result" "$TMP/cp.json" "$TMP/s22.json" <<'EOF'
import json, sys
cp, gb = (json.load(open(f)) for f in sys.argv[1:])
assert cp["terrain"] == "poppy-seeds-cp", f"terrain = {cp['terrain']!r}"
assert cp["sinkage_mm"] != gb["sinkage_mm"], "same sinkage as on glass beads"
EOF

# a terrain file by path
cat >"$TMP/dense.yaml" <<'EOF'
name: dense-test
zeta_N_per_cm3: 0.66
EOF
run eval --json --slope 22.5 --terrain "$TMP/dense.yaml"
expect_rc "eval --terrain FILE" 0
save dense
pycheck "eval --terrain FILE: terrain key is the file's name; stiffer sand, less sinkage" "$TMP/dense.json" "$TMP/s22.json" <<'EOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert a["terrain"] == "dense-test", a["terrain"]
assert 0 < a["sinkage_mm"] < b["sinkage_mm"], (a["sinkage_mm"], b["sinkage_mm"])
EOF

# a design file, and --slope / --rps override it
run eval "$DATA/slope22.yaml" --json
expect_rc "eval slope22.yaml" 0
save f22
run eval "$DATA/slope22.yaml" --json --slope 30 --rps 1
expect_rc "eval slope22.yaml --slope 30 --rps 1" 0
save f30
pycheck "eval DESIGN: the file's slope and speed are used, options override them" "$TMP/f22.json" "$TMP/f30.json" <<'EOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert a["slope_deg"] == 22.5 and a["motor_rps"] == 2, (a["slope_deg"], a["motor_rps"])
assert b["slope_deg"] == 30 and b["motor_rps"] == 1, (b["slope_deg"], b["motor_rps"])
assert a.get("design") in (None, "slope22"), a.get("design")
EOF

# --n-phi and --n-psi each set their own resolution
run eval --json --slope 22.5 --n-phi 16 --n-psi 8
expect_rc "eval --n-phi 16 --n-psi 8" 0
save r16
run eval --json --slope 22.5 --n-phi 128 --n-psi 8
expect_rc "eval --n-phi 128 --n-psi 8" 0
save r128
pycheck "eval: --n-phi changes the result at fixed --n-psi" "$TMP/r16.json" "$TMP/r128.json" <<'EOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert a["converged"] and b["converged"]
assert (a["speed_mm_s"], a["sinkage_mm"]) != (b["speed_mm_s"], b["sinkage_mm"]), \
    "--n-phi 16 and --n-phi 128 give identical results: is --n-phi ignored?"
EOF

# ---- rate independence (lambda = 0, dh_k = 0) end to end ------------------------
cat >"$TMP/ri.yaml" <<'EOF'
name: ri
lambda: 0
dh_k: 0
dh_mode: off
EOF
ri_files=()
for r in 0.5 1.5 3; do
    run eval --json --terrain "$TMP/ri.yaml" --slope 25 --rps "$r"
    expect_rc "eval --terrain ri.yaml --slope 25 --rps $r" 0
    save "ri$r"
    ri_files+=("$TMP/ri$r.json")
done
pycheck "rate independence: speed / rps and sinkage the same at 0.5, 1.5, 3 rev/s" "${ri_files[@]}" <<'EOF'
import json, sys
ds = [json.load(open(f)) for f in sys.argv[1:]]
for d, r in zip(ds, [0.5, 1.5, 3]):
    assert d["terrain"] == "ri" and d["motor_rps"] == r and d["converged"] is True
    assert d["stuck"] is False and d["speed_mm_s"] > 0, f"{r} rev/s: does not move"
q = [d["speed_mm_s"] / d["motor_rps"] for d in ds]
for x in q[1:]:
    assert abs(x - q[0]) <= 1e-6 * q[0], f"speed/rps {q}"
s = [d["sinkage_mm"] for d in ds]
for x in s[1:]:
    assert abs(x - s[0]) <= 1e-9 * s[0], f"sinkage {s}"
EOF

# ---- roll and yaw moments: the library's values --------------------------------
# steady_check (tests/steady_check.c, SW_STEADY_CHECK set by ctest) solves the
# same case with sw_steady_solve() and prints the moments to 17 digits; eval
# prints them to 10 (%.10g), and the m g R values are the same division
moment_cases=("default" "s0:--slope 0" "s22:--slope 22.5" "s30:--slope 30 --rps 2.5"
              "cp:--terrain poppy-seeds-cp --slope 22.5" "f22:$DATA/slope22.yaml")
if [ -z "${SW_STEADY_CHECK:-}" ] || [ ! -x "$SW_STEADY_CHECK" ]; then
    bad "SW_STEADY_CHECK (the build's tests/steady_check) is not set: ctest sets it"
else
    for c in "${moment_cases[@]}"; do
        name=${c%%:*}
        args=""
        [ "$c" != "$name" ] && args=${c#*:}
        # shellcheck disable=SC2086 # the arguments are words
        "$SW_STEADY_CHECK" $args >"$TMP/lib_$name.json"
    done
    pycheck "eval --json: roll/yaw moments (N m and m g R) equal sw_steady_solve's" "$TMP" "${moment_cases[@]%%:*}" <<'EOF'
import json, sys
tmp = sys.argv[1]
for name in sys.argv[2:]:
    e = json.load(open(f"{tmp}/{name}.json"))
    lib = json.load(open(f"{tmp}/lib_{name}.json"))
    assert lib["status"] == 0 and lib["converged"] is e["converged"] and lib["stuck"] is e["stuck"], (name, lib, e["stuck"])
    mgr = lib["mass_kg"] * 9.80665 * 0.5 * lib["shell_diameter_m"]
    for m in ("roll_moment", "yaw_moment"):
        v = lib[m + "_Nm"]
        assert m + "_Nm" in e and m + "_mgR" in e, (name, m)
        if v is None:
            assert e[m + "_Nm"] is None and e[m + "_mgR"] is None, (name, m, e[m + "_Nm"])
            continue
        assert e[m + "_Nm"] == float("%.10g" % v), (name, m, e[m + "_Nm"], v)
        assert e[m + "_mgR"] == float("%.10g" % (v / mgr)), (name, m, e[m + "_mgR"], v / mgr)
# a moving robot on sand feels the moments (the solver computes them)
for name in ("s22", "s30", "cp"):
    e = json.load(open(f"{tmp}/{name}.json"))
    assert e["roll_moment_Nm"] is not None and e["yaw_moment_Nm"] is not None, (name, "no moments for a moving robot")
EOF
    run eval --slope 22.5
    expect_rc "eval --slope 22.5 (text)" 0
    pycheck "eval text: one 'moments' line, roll and yaw as the library's (%.4g N m, %.3g m g R)" "$TMP/out" "$TMP/lib_s22.json" <<'EOF'
import json, sys
txt = open(sys.argv[1]).read()
lib = json.load(open(sys.argv[2]))
lines = [l for l in txt.splitlines() if l.strip().startswith("moments")]
assert len(lines) == 1, lines
mgr = lib["mass_kg"] * 9.80665 * 0.5 * lib["shell_diameter_m"]
want = "roll %.4g N m (%.3g m g R), yaw %.4g N m (%.3g m g R)" % (
    lib["roll_moment_Nm"], lib["roll_moment_Nm"] / mgr, lib["yaw_moment_Nm"], lib["yaw_moment_Nm"] / mgr)
assert lines[0].split(None, 1)[1] == want, (lines[0], want)
EOF
fi

# ---- bad input: exit 2, a "sidewind: " message --------------------------------
expect_input_error "eval --bogus" eval --bogus
expect_err "eval --bogus" "--bogus"
expect_input_error "eval --slope abc" eval --slope abc
expect_input_error "eval --slope (no value)" eval --slope
expect_input_error "eval --slope 90" eval --slope 90
expect_input_error "eval --slope -1" eval --slope -1
expect_input_error "eval --slope inf" eval --slope inf
expect_input_error "eval --rps 0" eval --rps 0
expect_input_error "eval --rps -1" eval --rps -1
expect_input_error "eval --rps nan" eval --rps nan
expect_input_error "eval missing design" eval "$TMP/no-such-design.yaml"
expect_err "eval missing design" "no-such-design.yaml"
expect_input_error "eval two designs" eval "$DATA/slope22.yaml" "$DATA/slope22.yaml"
expect_input_error "eval YAML error" eval "$DATA/bad_yaml.yaml"
expect_err "eval YAML error" "bad_yaml.yaml:4:2: "
expect_input_error "eval unknown terrain" eval --terrain glass-beads
expect_err "eval unknown terrain" "glass-beads"
expect_err "eval unknown terrain" "did you mean 'glass-beads-1mm'"
expect_input_error "eval --terrain (no value)" eval --terrain
expect_input_error "eval --n-phi 3" eval --n-phi 3
expect_err_re "eval --n-phi 3" 'n[-_]phi'
expect_input_error "eval --n-phi 0" eval --n-phi 0
expect_input_error "eval --n-psi 0" eval --n-psi 0
expect_input_error "eval --n-phi abc" eval --n-phi abc
t0=$(date +%s)
expect_input_error "eval --n-phi 100000000 --n-psi 1000" eval --n-phi 100000000 --n-psi 1000
expect_err_re "eval --n-phi 100000000 --n-psi 1000" '[0-9] ?(GiB|GB|MiB|MB|TiB|TB|bytes)'
if [ $(($(date +%s) - t0)) -le 10 ]; then ok "huge resolution refused quickly"; else bad "huge resolution took $(($(date +%s) - t0)) s"; fi
expect_input_error "eval --n-psi 100000000 --n-phi 1000" eval --n-psi 100000000 --n-phi 1000

# ---- runtime failure: no steady state → exit 1 with the reason ---------------------
run eval "$DATA/heavy.yaml"
expect_rc "eval heavy.yaml (1000 kg)" 1
expect_err "eval heavy.yaml (1000 kg)" "sidewind: "
expect_err "eval heavy.yaml (1000 kg)" "no steady state"
expect_err "eval heavy.yaml (1000 kg)" "cannot carry the weight"
run eval "$DATA/heavy.yaml" --json
expect_rc "eval heavy.yaml --json" 1
expect_err "eval heavy.yaml --json" "cannot carry the weight"
# never a made-up number: if a JSON result is printed, it says it did not
# converge and gives no speed, ride height, sinkage or power
pycheck "eval heavy.yaml --json: no made-up numbers" "$TMP/out" <<'EOF'
import json, sys
txt = open(sys.argv[1]).read()
if txt.strip():
    d = json.loads(txt)
    assert d.get("converged") is False, f"converged = {d.get('converged')}"
    assert d.get("stuck") is not True, "a sinking robot is reported stuck"
    for k in ["speed_mm_s", "lateral_speed_mm_s", "axial_speed_mm_s", "body_lengths_per_cycle",
              "ride_height_mm", "sinkage_mm", "power_W", "torque_Nm", "cost_of_transport",
              "roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"]:
        assert d.get(k) is None, f"{k} = {d.get(k)!r} although no steady state exists"
    for k in ["roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"]:
        assert k in d, f"no key {k} (null when there is no steady state)"
EOF

# ---- --yaw free: the turning radius is speed / |yaw rate|, the yaw moment balanced ----
run eval --yaw free --json
expect_rc "eval --yaw free --json" 0
pycheck "eval --yaw free: turning radius = speed / |yaw rate|, yaw moment balanced" "$TMP/out" <<'EOF'
import json, math, sys
d = json.load(open(sys.argv[1]))
w = math.radians(d["yaw_rate_deg_s"])
assert w != 0, "no yaw rate"
r = d["turning_radius_mm"]
assert abs(r - d["speed_mm_s"] / abs(w)) <= 1e-8 * r, (r, d["speed_mm_s"] / abs(w))
assert abs(d["yaw_moment_mgR"]) <= 1e-9, d["yaw_moment_mgR"]
EOF
run eval --json
pycheck "eval without --yaw: no yaw keys" "$TMP/out" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert "yaw_rate_deg_s" not in d and "turning_radius_mm" not in d
EOF
run eval --yaw free
expect_out "eval --yaw free (text)" "turning        radius"
expect_input_error "eval --yaw sideways" eval --yaw sideways

finish
