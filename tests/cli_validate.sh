#!/usr/bin/env bash
# End-to-end tests of `sidewind validate` (SPEC §8) against the installed
# binary ($SW, set by ctest): the outputs parse, the curves are what eval
# computes at the same points, and every verdict is the §8 rule applied to
# the reported curves (recomputed here in Python).  Only finding 1 (stuck
# at 0 deg) is asserted to hold.  With --experiments (issue 14): every row
# against sidewind eval, the residuals recomputed, bad files exit 2 with file:line.
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"
DATA=$SRC/tests/data/cli

run validate --help
expect_rc "validate --help" 0
expect_out "validate --help" "usage: sidewind validate"
expect_out "validate --help" "--sensitivity"
run --help
expect_out "--help" "validate [DESIGN]"

# ---- text ---------------------------------------------------------------------
run validate
expect_rc "validate" 0
expect_quiet "validate"
expect_out "validate" "finding | the paper"
expect_out "validate" "speed against slope at 1.5 rev/s"
expect_out "validate" "speed against motor speed at 15 deg"
expect_out "validate" "verdicts checked at twice the resolution (192 x 32 against 96 x 16"
if grep -qE '^1 +\|.*\| holds$' "$TMP/out"; then ok "validate: finding 1 holds"; else bad "validate: finding 1 does not hold"; fi
n=$(grep -cE '^(1|2|3|4|bound) +\|.*\| (holds|fails)' "$TMP/out" || true)
if [ "$n" -eq 5 ]; then ok "validate: four findings and the bound, each holds or fails"; else bad "validate: $n verdict rows, want 5"; fi
# the pointer to the analysis is there exactly when a verdict fails
nf=$(grep -cE '^(1|2|3|4|bound) +\|.*\| fails' "$TMP/out" || true)
if grep -q '^why a finding fails: docs/model.md' "$TMP/out"; then why=1; else why=0; fi
if { [ "$nf" -gt 0 ] && [ "$why" -eq 1 ]; } || { [ "$nf" -eq 0 ] && [ "$why" -eq 0 ]; }; then
    ok "validate: the 'why a finding fails' line iff a verdict fails ($nf fail)"
else
    bad "validate: $nf verdicts fail but the 'why' line is $([ "$why" -eq 1 ] && echo present || echo missing)"
fi

# ---- JSON: the verdicts are the rules on the reported curves ------------------
run validate --json
expect_rc "validate --json" 0
expect_quiet "validate --json"
is_json "validate --json"
cp "$TMP/out" "$TMP/v.json"
pycheck "validate --json: four findings, 13 + 6 points at both resolutions, verdicts = SPEC §8 rules" "$TMP/v.json" <<'EOF'
import json, math, sys
d = json.load(open(sys.argv[1]))
F = d["findings"]
assert [f["id"] for f in F] == [1, 2, 3, 4], [f["id"] for f in F]
rc = d["resolution_check"]
assert rc["checked"] is True and (rc["n_phi"], rc["n_psi"]) == (192, 32), rc
curves = {"base": d["curves"], "fine": d["curves_twice_resolution"]}
assert (curves["base"]["n_phi"], curves["base"]["n_psi"]) == (96, 16)
for c in curves.values():
    assert [p["slope_deg"] for p in c["slope"]] == [2.5 * i for i in range(13)]
    assert all(p["motor_rps"] == 1.5 for p in c["slope"])
    assert [p["motor_rps"] for p in c["motor"]] == [0.5 * (i + 1) for i in range(6)]
    assert all(p["slope_deg"] == 15 for p in c["motor"])

def v(p):  # mm/s, stuck = 0, None without a steady state
    if p["status"] == "no_steady_state": return None
    return 0.0 if p["stuck"] else p["speed_mm_s"]

def rules(c):
    s = {p["slope_deg"]: p for p in c["slope"]}
    m = {p["motor_rps"]: p for p in c["motor"]}
    r1 = s[0]["status"] == "stuck"
    r2 = all(s[a]["status"] == "ok" for a in (7.5, 15, 22.5, 30)) and v(s[15]) > v(s[7.5])
    vs = [v(p) for p in c["slope"]]
    if None in vs or max(vs) <= 0: r3 = False
    else:
        vmax = max(vs); at = 2.5 * vs.index(vmax)
        r3 = 15 <= at <= 20 and vs[12] <= 0.95 * vmax
    a, b, e = v(m[0.5]), v(m[2]), v(m[3])
    r4 = None not in (a, b, e) and b > 0 and b >= 2 * a and e <= 1.15 * b
    pts = [p for p in c["slope"] + c["motor"] if p["status"] != "no_steady_state"]
    rb = bool(pts) and all(p["speed_mm_s"] <= p["wave_bound_mm_s"] * (1 + 1e-9) for p in pts)
    return [r1, r2, r3, r4], rb

(b4, bb), (f4, fb) = rules(curves["base"]), rules(curves["fine"])
changed = 0
for f, rb, rf in zip(F + [d["wave_bound"]], b4 + [bb], f4 + [fb]):
    assert f["holds_base"] == rb, (f["id"], f["holds_base"], rb, f["numbers"])
    assert f["holds_twice_resolution"] == rf, (f["id"], f["holds_twice_resolution"], rf)
    assert f["holds"] == (rb and rf), f["id"]
    changed += rb != rf
    assert f["paper"] and f["rule"] and f["numbers"]
assert rc["verdicts_changed"] == changed
assert F[0]["holds"] is True, F[0]  # stuck at 0 deg
EOF

# the curve points are the steady states eval computes at the same inputs
run eval --json --slope 15 --rps 1.5
cp "$TMP/out" "$TMP/e15.json"
run eval --json --slope 22.5 --rps 1.5
cp "$TMP/out" "$TMP/e22.json"
run eval --json --slope 15 --rps 3
cp "$TMP/out" "$TMP/e3.json"
pycheck "validate --json: points = eval at 15 deg, 22.5 deg and 3 rev/s (1e-9 relative)" \
    "$TMP/v.json" "$TMP/e15.json" "$TMP/e22.json" "$TMP/e3.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
pts = [d["curves"]["slope"][6], d["curves"]["slope"][9], d["curves"]["motor"][5]]
for p, f in zip(pts, sys.argv[2:]):
    e = json.load(open(f))
    assert (p["slope_deg"], p["motor_rps"]) == (e["slope_deg"], e["motor_rps"]), (p, f)
    assert p["stuck"] == e["stuck"] and p["converged"] == e["converged"], (p, e)
    # both print 10 significant digits of the same solve
    for k in ("speed_mm_s", "stick_margin_mg", "wave_bound_mm_s"):
        a, b = p[k], e[k]
        assert abs(a - b) <= 1e-9 * max(abs(a), abs(b)) + 1e-12, (k, a, b)
EOF

# ---- CSV ----------------------------------------------------------------------
run validate --csv
expect_rc "validate --csv" 0
pycheck "validate --csv: 19 data rows, the JSON's numbers" "$TMP/out" "$TMP/v.json" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 19, len(rows)
assert [r["experiment"] for r in rows] == ["slope"] * 13 + ["motor"] * 6
d = json.load(open(sys.argv[2]))
for r, p in zip(rows, d["curves"]["slope"] + d["curves"]["motor"]):
    assert float(r["slope_deg"]) == p["slope_deg"] and float(r["motor_rps"]) == p["motor_rps"]
    assert r["status"] == p["status"] and r["stuck"] == str(p["stuck"]).lower()
    if p["speed_mm_s"] is not None: assert float(r["speed_mm_s"]) == p["speed_mm_s"]
    assert (r["n_phi"], r["n_psi"], r["n_phi_2x"], r["n_psi_2x"]) == ("96", "16", "192", "32")
EOF

# ---- sensitivity (at 24 x 4: 27 validate runs, kept short for the valgrind stage)
run validate --sensitivity --json --n-phi 24 --n-psi 4
expect_rc "validate --sensitivity --json" 0
is_json "validate --sensitivity --json"
cp "$TMP/out" "$TMP/s.json"
run validate --csv --sensitivity --n-phi 24 --n-psi 4
expect_rc "validate --csv --sensitivity" 0
pycheck "validate --sensitivity: the unchanged row and 13 parameters x -20/+20 %, CSV = JSON" "$TMP/out" "$TMP/s.json" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 27, len(rows)
assert rows[0]["parameter"] == "(unchanged)"
d = json.load(open(sys.argv[2]))
s = d["sensitivity"]
assert (s["n_phi"], s["n_psi"], s["resolution_check"]) == (24, 4, False), s
assert len(s["rows"]) == 26 and len(s["base"]) == 4
word = lambda h: "holds" if h else "fails"
# the unchanged row is validate's own verdicts at the base resolution
assert s["base"] == [f["holds_base"] for f in d["findings"]], (s["base"], d["findings"])
assert [rows[0]["finding%d" % k] for k in (1, 2, 3, 4)] == [word(h) for h in s["base"]]
assert [float(r["change_percent"]) for r in rows[1:]] == [-20, 20] * 13
for r, j in zip(rows[1:], s["rows"]):
    assert r["parameter"] == j["parameter"] and r["status"] == j["status"], (r, j)
    assert r["status"] in ("ok", "skipped", "invalid"), r
    if r["status"] == "ok":
        assert [r["finding%d" % k] for k in (1, 2, 3, 4)] == [word(h) for h in j["holds"]], (r, j)
        assert abs(float(r["varied"]) - float(r["base"]) * (1 + float(r["change_percent"]) / 100)) <= 1e-9 * float(r["base"])
# D = 32 mm cannot hold the paper's helix
r = [r for r in rows if r["parameter"] == "shell.outer_diameter_mm" and r["change_percent"] == "-20"][0]
assert r["status"] == "invalid" and "helix" in r["message"], r
EOF

# ---- no steady state: the verdicts fail with the reason, exit 0 ---------------
run validate "$DATA/heavy.yaml" --json
expect_rc "validate heavy.yaml (no steady state)" 0
pycheck "validate heavy.yaml: every finding fails and says why" "$TMP/out" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
for f in d["findings"]:
    assert f["holds"] is False and "no steady state" in f["numbers"], f
assert all(p["status"] == "no_steady_state" and p["speed_mm_s"] is None for p in d["curves"]["slope"])
EOF

# ---- measurements (issue 14): validate --experiments ------------------------------------------
# Rows of the embedded default over slope (stuck at 0 deg) and motor speed, and the paper's robot
# by its file with three coils (an override); measured 0.8 of the model, sd 0.1 of it plus 0.2 mm/s.
mkdir -p "$TMP/exp"
cp "$SRC/designs/huang2023.yaml" "$TMP/exp/"
sed 's/^  coils: 2 .*$/  coils: 3/' "$SRC/designs/huang2023.yaml" >"$TMP/exp/coils3.yaml"
if grep -q '^  coils: 3$' "$TMP/exp/coils3.yaml"; then ok "coils3.yaml: the paper's robot with three coils"
else bad "coils3.yaml: the sed did not apply"; fi
pycheck "experiments file for validate (from sidewind eval)" "$SW" "$TMP/exp" <<'EOF'
import json, subprocess, sys
sw, d = sys.argv[1], sys.argv[2]
rows = [('', '', None, 0, 1.5, 3), ('', '', None, 10, 1.5, 4), ('', '', None, 20, 1.5, 5), ('', '', None, 30, 1.5, 5),
        ('', '', None, 15, 0.75, 5), ('', '', None, 15, 2.5, 5), ('huang2023.yaml', '3', 'coils3.yaml', 15, 1.5, 6)]
out = ['design,slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials,stuck,rod.coils', '# a comment line']
key = []
for des, coils, f, s, m, n in rows:
    args = [sw, 'eval'] + ([d + '/' + f] if f else []) + ['--slope', str(s), '--rps', str(m), '--json']
    e = json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)
    v = e['speed_mm_s']
    out.append('%s,%g,%g,%s,%s,%d,%s,%s' % (des, s, m, '0' if e['stuck'] else '%.6f' % (0.8 * v),
                                             '0' if e['stuck'] else '%.6f' % (0.1 * v + 0.2), n,
                                             'true' if e['stuck'] else 'false', coils))
    key.append({'line': len(out), 'eval': args, 'stuck': e['stuck']})
assert key[0]['stuck'] and not any(k['stuck'] for k in key[1:]), key   # SPEC 8, finding 1
open(d + '/exp.csv', 'w').write('\n'.join(out) + '\n')
json.dump(key, open(d + '/key.json', 'w'))
EOF
run validate --experiments "$TMP/exp/exp.csv"
expect_rc "validate --experiments" 0
expect_quiet "validate --experiments"
expect_out "validate --experiments: the section" "against measurements: $TMP/exp/exp.csv (7 rows"
expect_out "validate --experiments: chi^2/dof" "chi^2/dof = "
expect_out "validate --experiments: the paper's findings too" "finding | the paper"
cp "$TMP/out" "$TMP/exp/text.out"
run validate --experiments "$TMP/exp/exp.csv" --json
expect_rc "validate --experiments --json" 0
pycheck "validate --experiments --json: every row; speed = sidewind eval --json (1e-9), residual by hand, chi^2, verdicts; the text the same" \
    "$TMP/out" "$TMP/exp/key.json" "$TMP/exp/exp.csv" "$TMP/exp/text.out" <<'EOF'
import json, math, re, subprocess, sys
v = json.load(open(sys.argv[1]))
key = json.load(open(sys.argv[2]))
lines = open(sys.argv[3]).read().splitlines()
head = lines[0].split(',')
x = v['experiments']
assert x['rows'] == len(key) == len(x['row']) and x['residuals'] == len(key), x
assert x['file'].endswith('/exp.csv') and re.fullmatch('[0-9a-f]{64}', x['sha256'])
import hashlib
assert x['sha256'] == hashlib.sha256(open(sys.argv[3], 'rb').read()).hexdigest()
chi2, ok = 0.0, 0
text = open(sys.argv[4]).read()
for r, k in zip(x['row'], key):
    assert r['line'] == k['line'], (r, k)
    w = dict(zip(head, lines[k['line'] - 1].split(',')))
    e = json.loads(subprocess.run(k['eval'], capture_output=True, text=True, check=True).stdout)
    assert abs(r['speed_mm_s'] - e['speed_mm_s']) <= 1e-9 * abs(e['speed_mm_s']) or r['speed_mm_s'] == e['speed_mm_s'] == 0, (r, e['speed_mm_s'])
    assert r['stuck'] == e['stuck'] and r['slope_deg'] == e['slope_deg'] and r['motor_rps'] == e['motor_rps'], r
    assert r['measured_speed_mm_s'] == float(w['speed_mm_s']) and r['sd_mm_s'] == float(w['sd_mm_s']) and r['trials'] == int(w['trials'])
    assert r['measured_stuck'] == (w['stuck'] == 'true')
    if not r['measured_stuck']:
        want = (e['speed_mm_s'] - float(w['speed_mm_s'])) / (float(w['sd_mm_s']) / math.sqrt(int(w['trials'])))
        assert abs(r['residual'] - want) <= 1e-9 * abs(want), (r, want)
        assert abs(r['sigma_mm_s'] - float(w['sd_mm_s']) / math.sqrt(int(w['trials']))) <= 1e-9 * r['sigma_mm_s'], r  # %.10g
    else:
        assert r['residual'] == 0 and e['stuck'], r   # stuck measured, stuck model
    assert r['verdict_ok'] == (r['measured_stuck'] == e['stuck']), r
    chi2 += r['residual'] ** 2; ok += r['verdict_ok']
    # the text row: line, measured and model speeds as printed (%.4f), the verdict
    m = re.search(r'^ +%d +(.*)$' % k['line'], text, re.M)
    assert m, k['line']
    cols = m.group(1).split()
    assert '%.4f' % e['speed_mm_s'] in cols and '%.4f' % float(w['speed_mm_s']) in cols, (cols, e['speed_mm_s'])
    assert cols[-1] == 'agree', cols
assert abs(x['chi2'] - chi2) <= 1e-9 * chi2 and abs(x['chi2_per_dof'] - chi2 / len(key)) <= 1e-9 * chi2, (x['chi2'], chi2)
assert x['verdicts_ok'] == ok == len(key) and x['stuck_ok'] == x['stuck_total'] == 1, x
assert 'rod.coils=3' in text
m = re.search(r'chi\^2/dof = (\S+) \(chi\^2 = (\S+) over 7 residuals; nothing fitted\); 7 of 7 rows agree', text)
assert m and abs(float(m.group(2)) - chi2) <= 1e-5 * chi2, m
EOF
printf 'design,slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials\n,10,1.5,5,1,3\n,20,1.5,8,1,3\n# comment\n,25,1.5,8,-2,3\n' >"$TMP/exp/bad-sd.csv"
printf 'design,slope_deg,motor_rps,speed_mm_s,trials\n,10,1.5,5,3\n' >"$TMP/exp/no-sd.csv"
expect_rejected "validate --experiments bad-sd.csv" 'finding|speed|[{]' validate --experiments "$TMP/exp/bad-sd.csv"
expect_err "validate --experiments bad-sd.csv: file and line" "bad-sd.csv:5:"
expect_rejected "validate --experiments no-sd.csv" 'finding|speed|[{]' validate --experiments "$TMP/exp/no-sd.csv" --json
expect_err "validate --experiments no-sd.csv: the header's file:line" "no-sd.csv:1:"
expect_rejected "validate --experiments missing file" 'finding|speed|[{]' validate --experiments "$TMP/exp/nope.csv"
expect_rejected "validate --experiments --csv" 'finding|speed|[{]' validate --experiments "$TMP/exp/exp.csv" --csv
expect_rejected "validate --experiments without a file" 'finding|speed|[{]' validate --experiments
run validate --help
expect_out "validate --help lists --experiments" "--experiments FILE"

# ---- bad input: exit 2, nothing on stdout ---------------------------------------
expect_rejected "validate --bogus" 'finding|speed|[{]' validate --bogus
expect_err "validate --bogus" "unknown option '--bogus'"
expect_rejected "validate --json --csv" 'finding|speed|[{]' validate --json --csv
expect_rejected "validate --n-phi 0" 'finding|speed|[{]' validate --n-phi 0
expect_rejected "validate --n-phi 7 (odd)" 'finding|speed|[{]' validate --n-phi 7
expect_rejected "validate --n-psi 1024 (twice is past the limit)" 'finding|speed|[{]' validate --n-psi 1024 --n-phi 8
expect_err "validate --n-psi 1024" "twice"
expect_rejected "validate --terrain nosuch" 'finding|speed|[{]' validate --terrain nosuch
expect_rejected "validate missing.yaml" 'finding|speed|[{]' validate "$TMP/missing.yaml"
expect_rejected "validate bad_yaml.yaml" 'finding|speed|[{]' validate "$DATA/bad_yaml.yaml"
expect_rejected "validate two designs" 'finding|speed|[{]' validate a.yaml b.yaml

finish
