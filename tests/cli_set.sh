#!/usr/bin/env bash
# End-to-end tests of `--set KEY=VALUE` (issue 16) on every command that
# takes a design: eval, sweep, export, report, validate, design show.  The
# reference of each check is independent of --set: the same command on a
# design file edited with sed (the key written into the file), or the file
# reader's own message for the same mistake in a file.
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"
BASE=$SRC/designs/huang2023.yaml
# every model run at a small resolution: the comparisons are of two runs
# of the same design, exact at any resolution
RES=(--n-phi 24 --n-psi 4)

# same WHAT FILE_A FILE_B: byte-identical files
same() {
    if cmp -s "$2" "$3"; then ok "$1: byte-identical"; else
        bad "$1: differ"
        diff "$2" "$3" | head -6 | sed 's/^/    /'
    fi
}
# differ WHAT FILE_A FILE_B: the setting changed something (else the
# comparison above would prove nothing)
differ() {
    if cmp -s "$2" "$3"; then bad "$1: the same as without --set"; else ok "$1: not the output without --set"; fi
}
# edit OUT SED_SCRIPT: a copy of huang2023.yaml edited by sed, which must change it
edit() {
    sed "$2" "$BASE" >"$1"
    if cmp -s "$BASE" "$1"; then bad "edit '$2' changed nothing in the design file"; fi
}
# file_msg FILE: the design file reader's message for FILE without
# "sidewind: FILE:LINE:COL: " (what --set must say after its own prefix)
file_msg() { { "$SW" design show "$1" 2>&1 >/dev/null || true; } | sed -E 's/^sidewind: [^:]*:[0-9]+:[0-9]+: //'; }

mkdir -p "$TMP/base" "$TMP/c3"
cp "$BASE" "$TMP/base/huang2023.yaml"
edit "$TMP/c3/huang2023.yaml" 's/^  coils: 2 /  coils: 3 /'
B=$TMP/base/huang2023.yaml
C3=$TMP/c3/huang2023.yaml

# ---- help ---------------------------------------------------------------------------
for cmd in eval sweep export report validate "design show"; do
    # shellcheck disable=SC2086 # "design show" is two words
    run $cmd --help
    expect_rc "$cmd --help" 0
    expect_out "$cmd --help" "--set KEY=VALUE"
done

# ---- eval: byte-identical to the edited file -------------------------------------------
run eval "$B" --set rod.coils=3 --json
expect_rc "eval --set rod.coils=3" 0
expect_quiet "eval --set rod.coils=3"
cp "$TMP/out" "$TMP/e_set.json"
run eval "$C3" --json
cp "$TMP/out" "$TMP/e_file.json"
run eval "$B" --json
cp "$TMP/out" "$TMP/e_base.json"
same "eval --json --set rod.coils=3 vs the file with coils: 3" "$TMP/e_set.json" "$TMP/e_file.json"
differ "eval --json --set rod.coils=3" "$TMP/e_set.json" "$TMP/e_base.json"
run eval "$B" --set=rod.coils=3 --json
cp "$TMP/out" "$TMP/e_eq.json"
same "eval --set=rod.coils=3 (the --opt=value form)" "$TMP/e_eq.json" "$TMP/e_file.json"
run eval "$B" --set rod.coils=3
cp "$TMP/out" "$TMP/e_set.txt"
run eval "$C3"
same "eval (text) --set rod.coils=3 vs the file" "$TMP/e_set.txt" "$TMP/out"

# repeated key: the last wins
run eval "$B" --set rod.coils=5 --set rod.coils=3 --json
same "eval --set rod.coils=5 --set rod.coils=3 (the last wins)" "$TMP/out" "$TMP/e_file.json"
# the design is validated once every key is set: coils 6 alone bends the
# body too tightly, 6 then 3 is the valid coils-3 design
run eval "$B" --set rod.coils=6 --json
expect_rc "eval --set rod.coils=6 (invalid alone)" 2
expect_err "eval --set rod.coils=6" "bends too tightly"
run eval "$B" --set rod.coils=6 --set rod.coils=3 --json
expect_rc "eval --set rod.coils=6 --set rod.coils=3" 0
same "eval --set rod.coils=6 --set rod.coils=3: validated after both" "$TMP/out" "$TMP/e_file.json"

# --slope / --rps and --set of the same key: command-line order
edit "$TMP/s22.yaml" 's/^  slope_deg: 15 /  slope_deg: 22.5 /'
edit "$TMP/s30.yaml" 's/^  slope_deg: 15 /  slope_deg: 30 /'
run eval "$TMP/s22.yaml" --json
cp "$TMP/out" "$TMP/e_s22.json"
run eval "$TMP/s30.yaml" --json
cp "$TMP/out" "$TMP/e_s30.json"
run eval "$B" --slope 30 --set anchor.slope_deg=22.5 --json
same "eval --slope 30 --set anchor.slope_deg=22.5 (the --set, later, wins)" "$TMP/out" "$TMP/e_s22.json"
run eval "$B" --set anchor.slope_deg=22.5 --slope 30 --json
same "eval --set anchor.slope_deg=22.5 --slope 30 (the --slope, later, wins)" "$TMP/out" "$TMP/e_s30.json"
edit "$TMP/r25.yaml" 's/^  speed_rps: 1.5 /  speed_rps: 2.5 /'
run eval "$TMP/r25.yaml" --json
cp "$TMP/out" "$TMP/e_r25.json"
run eval "$B" --rps 1 --set motor.speed_rps=2.5 --json
same "eval --rps 1 --set motor.speed_rps=2.5" "$TMP/out" "$TMP/e_r25.json"

# every kind of key: a list, a string, mass_g: auto (weighed after the
# settings: the mass of the coils-3 parts, as the file with both says)
edit "$TMP/holes.yaml" 's/^  slope_holes_deg: .*/  slope_holes_deg: [0, 15, 30]/; s/^  slope_deg: 15 /  slope_deg: 30 /'
run eval "$TMP/holes.yaml" --json
cp "$TMP/out" "$TMP/e_holes.json"
run eval "$B" --set "anchor.slope_holes_deg=[0, 15, 30]" --set anchor.slope_deg=30 --json
same "eval --set anchor.slope_holes_deg=[0, 15, 30] (a list key)" "$TMP/out" "$TMP/e_holes.json"
edit "$TMP/named.yaml" 's/^name: huang2023/name: my-robot/'
run eval "$TMP/named.yaml" --json
cp "$TMP/out" "$TMP/e_named.json"
run eval "$B" --set name=my-robot --json
same "eval --set name=my-robot (a string key)" "$TMP/out" "$TMP/e_named.json"
edit "$TMP/auto3.yaml" 's/^  coils: 2 /  coils: 3 /; s/^mass_g: .*/mass_g: auto/'
run eval "$TMP/auto3.yaml" --json
cp "$TMP/out" "$TMP/e_auto3.json"
run eval "$B" --set mass_g=auto --set rod.coils=3 --json
same "eval --set mass_g=auto --set rod.coils=3: weighed as set" "$TMP/out" "$TMP/e_auto3.json"
differ "eval --set mass_g=auto --set rod.coils=3 (vs coils 3, mass given)" "$TMP/out" "$TMP/e_file.json"

# ---- sweep, validate, design show -------------------------------------------------------
run sweep "$B" --set rod.coils=3 --vary anchor.slope_deg=0:30:15 "${RES[@]}"
expect_rc "sweep --set rod.coils=3" 0
cp "$TMP/out" "$TMP/sw_set.csv"
run sweep "$C3" --vary anchor.slope_deg=0:30:15 "${RES[@]}"
same "sweep --set rod.coils=3 vs the file" "$TMP/sw_set.csv" "$TMP/out"
run sweep "$B" --vary anchor.slope_deg=0:30:15 "${RES[@]}"
differ "sweep --set rod.coils=3" "$TMP/sw_set.csv" "$TMP/out"

run validate "$B" --set rod.coils=3 --json "${RES[@]}"
expect_rc "validate --set rod.coils=3" 0
cp "$TMP/out" "$TMP/v_set.json"
run validate "$C3" --json "${RES[@]}"
same "validate --json --set rod.coils=3 vs the file" "$TMP/v_set.json" "$TMP/out"
run validate "$B" --json "${RES[@]}"
differ "validate --json --set rod.coils=3" "$TMP/v_set.json" "$TMP/out"

for fmt in yaml json; do
    j=()
    [ "$fmt" = json ] && j=(--json)
    run design show "$B" --set rod.coils=3 "${j[@]}"
    expect_rc "design show --set rod.coils=3 ($fmt)" 0
    cp "$TMP/out" "$TMP/d_set.$fmt"
    run design show "$C3" "${j[@]}"
    same "design show ($fmt) --set rod.coils=3 vs the file" "$TMP/d_set.$fmt" "$TMP/out"
done

# every key of the design, each 1 % off its default (whole-number keys
# kept), set on the embedded default by --set, against the same values in
# a file: the reader of both is the design file's, key by key
"$SW" design show >"$TMP/default.yaml"
pycheck "every key: a design file and its --set arguments" "$TMP/default.yaml" "$TMP/every.yaml" "$TMP/every.args" <<'PY'
import re, sys
src, out, argf = sys.argv[1:4]
sec, lines, args = None, [], []
for line in open(src):
    if line.startswith("#"):
        continue
    m = re.match(r"^(\s*)([A-Za-z_0-9]+):\s*(.*?)\s*(#.*)?$", line.rstrip("\n"))
    ind, k, v = m.group(1), m.group(2), m.group(3)
    if not ind and v == "":
        sec = k
        lines.append(k + ":")
        continue
    full = sec + "." + k if ind else k
    if k == "name":
        v = "every-key"
    elif v.startswith("["):
        v = "[" + ", ".join(repr(round(float(x) * 1.01, 6)) for x in v[1:-1].split(",")) + "]"
    elif full not in ("motor.coupling", "motor.screw_count", "rod.coils"):
        v = repr(round(float(v) * 1.01, 6))
    lines.append(ind + k + ": " + v)
    args += ["--set", full + "=" + v]
assert len(args) >= 80, len(args)  # 41 keys today, a --set and its value each
open(out, "w").write("\n".join(lines) + "\n")
open(argf, "w").write("\n".join(args) + "\n")
PY
mapfile -t every <"$TMP/every.args"
run design show "$TMP/every.yaml"
expect_rc "design show of the every-key file" 0
cp "$TMP/out" "$TMP/every_file.yaml"
run design show "${every[@]}"
expect_rc "design show with ${#every[@]} arguments of --set" 0
same "design show --set of every key vs the file" "$TMP/out" "$TMP/every_file.yaml"
differ "design show --set of every key" "$TMP/out" "$TMP/default.yaml"

# ---- report: --set applies to every candidate ---------------------------------------------
# Both runs from a folder holding huang2023.yaml (the page names the file
# as given), the same file twice (two candidates); the only lines that may
# differ are the command line and the timings.
export SOURCE_DATE_EPOCH=0
REP=("${RES[@]}" --slopes 0:30:15 --rps 1:2:1 --no-renders --no-validation --quiet)
# run_in DIR ARGS...: run from DIR, as `run`
run_in() {
    local d=$1
    shift
    rc=0
    (cd "$d" && "$SW" "$@") >"$TMP/out" 2>"$TMP/err" || rc=$?
}
run_in "$TMP/base" report huang2023.yaml huang2023.yaml --set rod.coils=3 -o "$TMP/r_set.html" "${REP[@]}"
expect_rc "report --set rod.coils=3" 0
run_in "$TMP/c3" report huang2023.yaml huang2023.yaml -o "$TMP/r_file.html" "${REP[@]}"
expect_rc "report of the file" 0
run_in "$TMP/base" report huang2023.yaml huang2023.yaml -o "$TMP/r_base.html" "${REP[@]}"
expect_rc "report without --set" 0
for f in r_set r_file r_base; do
    grep -vE '^<p>This page: <code>sidewind report|^<p class="note">sidewind [0-9.]+, generated' "$TMP/$f.html" \
        >"$TMP/$f.cut" || true
done
same "report (two candidates) --set rod.coils=3 vs the file, less command line and timings" "$TMP/r_set.cut" "$TMP/r_file.cut"
differ "report --set rod.coils=3" "$TMP/r_set.cut" "$TMP/r_base.cut"
if grep -qF -- "--set rod.coils=3" "$TMP/r_set.html"; then ok "report: the page's command line has the --set"
else bad "report: the page's command line lacks the --set"; fi

# ---- export: the manifest of the design as set ---------------------------------------------
# The meshes are compared through the manifest: the design's hash, its 36
# margins (computed from the design alone: equal exactly) and the masses
# (from the meshes: equal to 1e-9 relative; the mesh's vertex order, hence
# the last digits of a volume, depends on the heap's history in CGAL, not
# on the design).  design_sha256 is the SHA-256 of the design's resolved
# YAML (src/parts/provenance.c), i.e. of `design show` of the edited file.
EXP=(--tolerance 0.1 --angle 30)
OMP_NUM_THREADS=1 run export "$B" --set rod.coils=3 -o "$TMP/x_set" "${EXP[@]}"
expect_rc "export --set rod.coils=3" 0
OMP_NUM_THREADS=1 run export "$C3" -o "$TMP/x_file" "${EXP[@]}"
expect_rc "export of the file" 0
"$SW" design show "$C3" >"$TMP/c3_show.yaml"
"$SW" design show "$B" >"$TMP/base_show.yaml"
pycheck "export --set rod.coils=3: parts.json as the file's (hash, margins, masses)" \
    "$TMP/x_set/parts.json" "$TMP/x_file/parts.json" "$TMP/c3_show.yaml" "$TMP/base_show.yaml" <<'PY'
import hashlib, json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
c3, base = (hashlib.sha256(open(p, "rb").read()).hexdigest() for p in sys.argv[3:5])
assert a["design_sha256"] == b["design_sha256"] == c3, (a["design_sha256"], b["design_sha256"], c3)
assert c3 != base
assert a["design"] == b["design"]
assert a["margins"] == b["margins"]
for k in ("printed", "motor", "total"):
    x, y = a["mass_g"][k], b["mass_g"][k]
    assert abs(x - y) <= 1e-9 * abs(y), (k, x, y)
assert [p["name"] for p in a["parts"]] == [p["name"] for p in b["parts"]]
PY

# ---- mistakes: exit 2, the file reader's message after "--set KEY=VALUE: " -------------------
expect_set_error() { # WHAT MESSAGE ARGS...: exit 2, no result, stderr has MESSAGE
    local what=$1 msg=$2
    shift 2
    expect_rejected "$what" 'speed|sinkage|[{]|design:' "$@"
    expect_err "$what" "$msg"
}
printf 'rod:\n  coil: 3\n' >"$TMP/typo.yaml"
printf 'rod:\n  coils: abc\n' >"$TMP/abc.yaml"
printf 'rod:\n  coils: 0.5\n' >"$TMP/low.yaml"
m_typo=$(file_msg "$TMP/typo.yaml")
m_abc=$(file_msg "$TMP/abc.yaml")
m_low=$(file_msg "$TMP/low.yaml")
case $m_typo in *"did you mean 'rod.coils'"*) ok "the file reader suggests rod.coils for rod.coil" ;;
*) bad "the file reader's message for rod.coil: '$m_typo'" ;; esac
case $m_low in *"out of range"*) ok "the file reader gives the range of rod.coils" ;;
*) bad "the file reader's message for coils 0.5: '$m_low'" ;; esac
for cmd in eval sweep export report validate "design show"; do
    extra=()
    [ "$cmd" = sweep ] && extra=(--vary anchor.slope_deg=0:30:15)
    # shellcheck disable=SC2086 # "design show" is two words
    expect_set_error "$cmd --set rod.coil=3" "--set rod.coil=3: $m_typo" $cmd "$B" --set rod.coil=3 "${extra[@]}"
done
expect_set_error "eval --set rod.coils=abc" "--set rod.coils=abc: $m_abc" eval "$B" --set rod.coils=abc
expect_set_error "eval --set rod.coils=0.5" "--set rod.coils=0.5: $m_low" eval "$B" --set rod.coils=0.5
expect_set_error "eval --set rod.coils (no '=')" "--set needs KEY=VALUE" eval "$B" --set rod.coils
expect_set_error "eval --set =3 (no key)" "--set needs KEY=VALUE" eval "$B" --set =3
expect_set_error "eval --set (no value)" "--set needs KEY=VALUE" eval "$B" --set
expect_set_error "eval --set rod=3 (a section)" "'rod' is a section" eval "$B" --set rod=3
expect_set_error "eval --set holes not ascending" "strictly ascending" eval "$B" --set "anchor.slope_holes_deg=[0, 15, 10]"
expect_set_error "eval --slope 95" "sidewind: anchor.slope_deg = 95 is out of range" eval "$B" --slope 95

finish
