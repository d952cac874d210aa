#!/usr/bin/env bash
# sidewind terrain fit end to end (issue 14, docs/experiments.md): bad
# experiments files exit 2 with the row's file:line; a fit writes a terrain
# that every command loads, whose provenance names the experiments file's
# sha256 as coreutils computes it; the printed rows are sidewind eval's
# numbers on the fitted terrain, and the residuals and chi^2 are what the
# rows give by hand; the shipped synthetic data cannot separate C from
# gamma0 and the output says so.
set -uo pipefail
source "$(dirname "$0")/lib_cli.sh"
cd "$TMP" || exit 1
pass=0 fail=0
csv=$SRC/designs/experiments-synthetic.csv
coarse=(--n-phi 24 --n-psi 4) # the rows' checks hold at any resolution; valgrind runs this script

run terrain fit --help
expect_rc "help" 0
expect_out "help" "--fit KEY[=LO:HI]"

# ---- bad input: exit 2, the row's file:line[:column], nothing on stdout ----
printf 'slope_deg,speed_mm_s\n15,10\n' >nosd.csv
expect_rejected "missing column" "chi2" terrain fit nosd.csv --fit dh_k
expect_err "missing column" "nosd.csv:1: missing column sd_mm_s"
printf 'slope_deg,speed_mm_s,sd_mm_s\n15,10,1\n20,12,-1\n' >neg.csv
expect_rejected "negative sd" "chi2" terrain fit neg.csv --fit dh_k
expect_err "negative sd" "neg.csv:3:7: sd_mm_s = -1 is negative"
printf 'slope_deg,rod.coil,speed_mm_s,sd_mm_s\n15,2,10,1\n' >key.csv
expect_rejected "unknown design key" "chi2" terrain fit key.csv --fit dh_k
expect_err "unknown design key" "key.csv:1:11: unknown column 'rod.coil' (did you mean 'rod.coils'?)"
printf 'rod:\n  coils: two\n' >broken.yaml
{
    echo "design,slope_deg,speed_mm_s,sd_mm_s"
    for s in 10 12 14 16 18 20; do echo ",$s,5,1"; done
    echo "broken.yaml,22,11,1"
} >row7.csv
expect_rejected "a design that fails on row 7" "chi2" terrain fit row7.csv --fit dh_k
expect_err "a design that fails on row 7" "row7.csv:8:1: design 'broken.yaml': "
expect_err "a design that fails on row 7" "broken.yaml:2:10"
expect_rejected "no --fit" "chi2" terrain fit "$csv"
expect_err "no --fit" "give the terrain keys to fit with --fit"
expect_rejected "unknown key" "chi2" terrain fit "$csv" --fit gama0_deg
expect_err "unknown key" "did you mean 'gamma0_deg'"
expect_rejected "bad bounds" "chi2" terrain fit "$csv" --fit dh_k=2:1
expect_rejected "bounds outside the key's range" "chi2" terrain fit "$csv" --fit gamma0_deg=95:99 "${coarse[@]}"
expect_err "bounds outside the key's range" "gamma0_deg: the bounds [95, 99] are empty or outside"
expect_rejected "zeta of a terrain with its own set" "chi2" terrain fit "$csv" --fit zeta_N_per_cm3 --terrain poppy-seeds-lp
expect_err "zeta of a terrain with its own set" "fit 'coefficients'"
expect_rejected "missing file" "chi2" terrain fit nothere.csv --fit dh_k
run terrain fit "$csv" --fit dh_k -o nodir/fit.yaml
expect_rc "an output that cannot be written: a runtime failure, before the fit" 1
expect_err "an output that cannot be written" "nodir"
expect_rejected "unknown option" "chi2" terrain fit "$csv" --fit dh_k --bogus

# ---- a fit: the terrain file, its provenance, the rows ----------------------
SOURCE_DATE_EPOCH=1797465600 run terrain fit "$csv" --fit dh_k=0.1:3 "${coarse[@]}" -o fitted.yaml --json --quiet
expect_rc "fit dh_k" 0
is_json "fit dh_k"
cp "$TMP/out" fit.json
sum=$(sha256sum "$csv" | cut -d' ' -f1)
run terrain show fitted.yaml --json
expect_rc "the fitted terrain loads" 0
pycheck "provenance: the experiments file's sha256 (coreutils), the key, chi2/dof, the date" "$TMP/out" fit.json "$sum" <<'PY'
import json, sys
t = json.load(open(sys.argv[1])); f = json.load(open(sys.argv[2])); s = sys.argv[3]
src = t["source"]
assert f["sha256"] == s, (f["sha256"], s)
assert "sha256 " + s in src and "dh_k" in src and "2026-12-17" in src and "experiments-synthetic.csv" in src, src
assert "chi2/dof %.4g" % f["chi2_per_dof"] in src, src
assert t["name"] == "fitted"
assert t["wall_friction_deg"] == 16 and "K0" not in t  # not fitted: the preset's (2/3 phi), K0 from Jaky
assert abs(t["dh_k"] - f["keys"][0]["value"]) <= 1e-9 * f["keys"][0]["value"]
PY
pycheck "residuals and chi2 from the rows by hand; dof = rows - keys" fit.json <<'PY'
import json, math, sys
f = json.load(open(sys.argv[1]))
chi2 = 0
for r in f["rows"]:
    if r["measured_stuck"]:
        assert r["stuck"] and r["residual"] == 0, r  # stuck in the model too: satisfied
        continue
    sig = r["sd_mm_s"] / math.sqrt(r["trials"])
    assert abs(r["sigma_mm_s"] - sig) <= 1e-9 * sig
    assert r["stuck"] is False and r["stick_slip"] is False, r
    want = (r["speed_mm_s"] - r["measured_speed_mm_s"]) / sig
    assert abs(r["residual"] - want) <= 1e-6 * max(1, abs(want)), (r, want)
    chi2 += r["residual"] ** 2
assert abs(chi2 - f["chi2"]) <= 1e-6 * f["chi2"], (chi2, f["chi2"])
assert f["dof"] == len(f["rows"]) - 1 and abs(f["chi2_per_dof"] - f["chi2"] / f["dof"]) < 1e-9
assert f["verdicts_total"] == 12 and f["stuck_total"] == 2
PY
# row 3 of the file (line 10: 15 deg, 1.5 rev/s) is sidewind eval on the fitted terrain
run eval --terrain fitted.yaml --slope 15 --rps 1.5 "${coarse[@]}" --json
expect_rc "eval on the fitted terrain" 0
pycheck "the row's model speed is sidewind eval's on the fitted terrain" "$TMP/out" fit.json <<'PY'
import json, sys
e = json.load(open(sys.argv[1])); f = json.load(open(sys.argv[2]))
row = [r for r in f["rows"] if r["slope_deg"] == 15 and r["motor_rps"] == 1.5][0]
assert abs(e["speed_mm_s"] - row["speed_mm_s"]) <= 1e-9 * e["speed_mm_s"], (e["speed_mm_s"], row)
PY

# the text form: the table and the verdicts
run terrain fit "$csv" --fit dh_k=0.1:3 "${coarse[@]}" --quiet
expect_rc "fit, text" 0
expect_out "fit, text" "verdicts: 12 of 12 rows reproduced (measured stuck: 2 of 2)"
expect_out "fit, text" "chi2/dof"

# ---- the shipped data cannot separate C from gamma0 (docs/experiments.md) ----
if [ -z "${SW_VALGRIND:-}" ]; then # a 3-key fit: ~40 solves of every row
    run terrain fit "$csv" --fit C,gamma0_deg,dh_k --n-phi 48 --n-psi 8 --json --quiet
    expect_rc "C, gamma0, dh_k" 0
    pycheck "C and gamma0 correlated above 0.95, and the note says so" "$TMP/out" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))
assert abs(f["correlation"][0][1]) > 0.95, f["correlation"]
assert "C and gamma0_deg cannot be separated by these data" in f["note"], f["note"]
assert f["chi2"] < f["chi2_start"]
PY
fi
finish
