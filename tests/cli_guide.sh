#!/usr/bin/env bash
# A CLI that guides (issue 17): the top help lists every command and
# subcommand the dispatcher takes and each one's --help is its own; a file
# of the wrong kind is recognised and the command that reads it named;
# values that look like a unit slip get a warning; and the small things
# (--format STL, optimize --quiet, "1 thread", anchor.slope, a terrain typo
# in a study, lhs: 10).  Every run here stops at a file's load or is a
# study of one case: cheap under valgrind too.
set -uo pipefail
source "$(dirname "$0")/lib_cli.sh"
case "$SW" in /*) ;; *) SW=$PWD/$SW ;; esac
cd "$SRC" || exit 2 # the files by the relative paths their own comments use

# ---- 1. the top help lists every command and subcommand ----------------------------
run --help
expect_rc "--help" 0
cp "$TMP/out" "$TMP/top.txt"
# "  eval [DESIGN]  ..." -> "eval"; "  terrain list  ..." -> "terrain list"
awk '/^commands:/ {on = 1; next} on && /^$/ {on = 0} on && /^  [a-z]/ {
       if ($2 ~ /^[a-z]+$/) print $1 " " $2; else print $1 }' "$TMP/top.txt" | sort -u >"$TMP/listed"
[ "$(wc -l <"$TMP/listed")" -ge 11 ] && ok "top help: $(wc -l <"$TMP/listed") entries parsed" || bad "top help: entries not parsed"
# the dispatcher's commands (main.c's table) and subcommands (cmd_*.c's
# strcmp(argv[1], "X")), read from the source: each must be listed
grep -o '{"[a-z]*", cmd_[a-z_]*}' src/cli/main.c | sed 's/{"\([a-z]*\)".*/\1/' | sort -u >"$TMP/cmds"
[ "$(wc -l <"$TMP/cmds")" -ge 11 ] && ok "main.c: $(wc -l <"$TMP/cmds") commands" || bad "main.c: commands not found"
while read -r c; do
    grep -qE "^$c( |\$)" "$TMP/listed" && ok "top help lists $c" || bad "top help does not list command $c"
done <"$TMP/cmds"
grep -ho 'strcmp(argv\[1\], "[a-z]*")' src/cli/cmd_*.c | sed 's/.*"\([a-z]*\)")/\1/' | sort -u >"$TMP/subs"
while read -r s; do
    grep -qE "^[a-z]+ $s\$" "$TMP/listed" && ok "top help lists subcommand $s" || bad "top help does not list subcommand $s"
done <"$TMP/subs"
for s in "terrain calibrate" "study info" "study export" "study merge"; do # the issue's examples
    grep -qx "$s" "$TMP/listed" && ok "top help lists $s" || bad "top help does not list $s"
done
# each listed entry's --help: exit 0, and its own usage line first.  terrain
# list and show share one help (src/cli/cmd_design.c): their line is in its
# usage block.
while read -r e; do
    # shellcheck disable=SC2086 # e is "cmd" or "cmd sub"
    run $e --help
    expect_rc "$e --help" 0
    first=$(head -1 "$TMP/out")
    case "$e" in
    "terrain list" | "terrain show")
        awk 'NR == 1 || /^ +sidewind/ {print} /^$/ {exit}' "$TMP/out" | grep -q "sidewind $e" &&
            ok "$e --help: its usage line" || bad "$e --help: no usage line of its own: $first" ;;
    *)
        case "$first" in
        "usage: sidewind $e" | "usage: sidewind $e "*) ok "$e --help: starts with its own usage line" ;;
        *) bad "$e --help: starts with '$first'" ;;
        esac ;;
    esac
done <"$TMP/listed"

# ---- 2. a file of the wrong kind ---------------------------------------------------------
# The command a shipped file is for is the one its own header comment runs
# ("#   sidewind optimize designs/study-paper-robot.yaml").
for_file() { sed -n 's/^#   \(sidewind [a-z]* '"${1//\//\\/}"'\).*/\1/p' "$1" | head -1; }
wrong() { # what want-phrase advice: rc 2, the kind and the advice, no did-you-mean
    expect_rc "$1" 2
    expect_err "$1" "$2"
    expect_err "$1" "run \`$3\`"
    if grep -q 'did you mean' "$TMP/err"; then bad "$1: a did-you-mean over the wrong kind's keys"; else ok "$1: no did-you-mean"; fi
}
S=designs/study-paper-robot.yaml G=designs/study-paper-grid.yaml H=designs/holes-three-terrains.yaml D=designs/huang2023.yaml
adv_s=$(for_file $S) adv_g=$(for_file $G) adv_h=$(for_file $H)
[ "$adv_s" = "sidewind optimize $S" ] && [ "$adv_g" = "sidewind study $G" ] && [ "$adv_h" = "sidewind holes $H" ] &&
    ok "the shipped files name their commands" || bad "header commands: '$adv_s' '$adv_g' '$adv_h'"
run design show $D
expect_rc "design show $D (it is a design)" 0
# under valgrind (SW_VALGRIND) one of them: they share one loader (cli_load_design)
cmds=(eval "sweep --vary rod.coils=1:2:1" "design show" export validate report)
[ -n "${SW_VALGRIND:-}" ] && cmds=(eval)
for c in "${cmds[@]}"; do
    # shellcheck disable=SC2086
    run $c $S
    wrong "$c on a study file" "$S is a study file, not a design" "$adv_s"
done
run eval $G
wrong "eval on a case study" "$G is a case study, not a design" "$adv_g"
run design show $H
wrong "design show on a hole-set problem" "$H is a hole-set problem, not a design" "$adv_h"
for c in optimize holes study; do
    run $c $D
    wrong "$c on a design file" "$D is a design file, not a" "sidewind eval $D"
done
run study $S
expect_rc "study on a study without cases" 2
expect_err "study on a study without cases" "run \`$adv_s\`"
run optimize $H
wrong "optimize on a hole-set problem" "$H is a hole-set problem, not a study" "$adv_h"
run holes $S
wrong "holes on a study file" "$S is a study file, not a hole-set problem" "$adv_s"
T=designs/terrains/poppy-seeds-cp.yaml
run terrain show $T
expect_rc "terrain show $T (it is a terrain)" 0
run eval $T
expect_rc "eval on a terrain file" 2
expect_err "eval on a terrain file" "$T is a terrain file, not a design: give it with --terrain $T"
run eval --terrain $D
wrong "eval --terrain on a design file" "$D is a design file, not a terrain" "sidewind eval $D"
run validate --experiments $D
wrong "validate --experiments on a design file" "$D is a design file, not an experiments file" "sidewind eval $D"
X=designs/experiments-synthetic.csv
run eval $X
wrong "eval on an experiments file" "$X is an experiments file, not a design" "sidewind validate --experiments $X"
# a design with a typo is still a design: its did-you-mean stays
printf 'rod:\n  coil: 3\n' >"$TMP/typo.yaml"
run eval "$TMP/typo.yaml"
expect_rc "a design's own typo" 2
expect_err "a design's own typo" "did you mean 'rod.coils'"

# ---- 3. plausibility warnings --------------------------------------------------------------
# each value of the issue, one at a time, with the conversion it suspects
# worked out here (awk), the design still loaded (exit 0)
plaus() { # section key value suspect unit factor target-unit
    local f="$TMP/p-$2.yaml" full=$2 want
    [ -n "$1" ] && full=$1.$2
    if [ -n "$1" ]; then printf '%s:\n  %s: %s\n' "$1" "$2" "$3" >"$f"; else printf '%s: %s\n' "$2" "$3" >"$f"; fi
    [ "$full" = anchor.slope_deg ] && printf '  slope_holes_deg: [%s, 15]\n' "$3" >>"$f"
    want=$(awk -v v="$3" -v k="$6" 'BEGIN {printf "%.3g", v * k}')
    run design show "$f"
    expect_rc "$full: $3 loads (a warning, not an error)" 0
    expect_err "$full: $3" "sidewind: warning: $full = $3: $4? $3 $5 = $want $7"
}
plaus anchor slope_deg 0.3927 radians rad 57.29577951308232 deg   # 22.5 deg
plaus motor speed_rps 94 rad/s rad/s 0.15915494309189535 rev/s    # 1/(2 pi): 15 rev/s
plaus motor speed_rps 90 rad/s rad/s 0.15915494309189535 rev/s
plaus motor speed_rps 900 rpm rpm 0.016666666666666666 rev/s      # over 20 rev/s even as rad/s
plaus "" mass_g 0.245 kg kg 1000 g
plaus printer bed_y_mm 0.21 metres m 1000 mm  # (a rod in m fails: it bends too tightly)
plaus printer bed_x_mm 25 centimetres cm 10 mm
plaus motor body_diameter_mm 2.5 centimetres cm 10 mm
run design show "$TMP/p-slope_deg.yaml"
expect_err "a hole's slope in radians" "anchor.slope_holes_deg[0] = 0.3927: radians? 0.3927 rad = 22.5 deg"
# the paper's robot, every shipped design and the base design of every
# shipped study: no warning (a study stops at a bad --algorithm, after its
# base design's check)
run design show
expect_rc "the embedded default" 0
grep -q warning "$TMP/err" && bad "the embedded default warns" || ok "the embedded default: no warning"
shipped=(designs/*.yaml)
[ -n "${SW_VALGRIND:-}" ] && shipped=(designs/huang2023.yaml designs/study-paper-robot.yaml) # the values are the same there
for f in "${shipped[@]}"; do
    case "$(for_file "$f")" in
    "sidewind optimize "* | "sidewind study "*) run optimize "$f" --algorithm not-one ;;
    "sidewind holes "*) # no set: here; its design file, relative to it
        grep -q '^set:' "$f" && bad "$f has a set: this loop does not check"
        run design show "$(dirname "$f")/$(sed -n 's/^design: *\([^ #]*\).*/\1/p' "$f")" ;;
    *) run design show "$f" ;;
    esac
    grep -q warning "$TMP/err" && { bad "$f warns"; show_err; } || ok "$f: no warning"
done
# the warning reaches the commands through a study's base design too
sed "s|^design: .*|design: $TMP/p-mass_g.yaml|" $S >"$TMP/s-kg.yaml"
run optimize "$TMP/s-kg.yaml" --algorithm not-one
expect_err "a study's base design in kg" "sidewind: warning: mass_g = 0.245: kg?"

# ---- 4. the small things ------------------------------------------------------------------------
# --format in any case: the parser takes STL and 3MF and stops at the next,
# bad, option (no export is run); a format it does not know is still refused
for f in STL 3MF Ply; do
    run export --format $f --tolerance nope
    expect_rc "export --format $f (then a bad --tolerance)" 2
    expect_err "export --format $f is taken" "--tolerance needs a number"
done
run export --format STLX
expect_rc "export --format STLX" 2
expect_err "export --format STLX" "unknown part format 'STLX'"

# optimize --quiet: nothing on stdout, the files written; a study of one
# case with --jobs 1: "1 thread"
cat >"$TMP/tiny.yaml" <<EOF
name: tiny
design: $SRC/$D
terrains: [glass-beads-1mm]
objective: maximize speed
variables:
  motor.speed_rps: {min: 1, max: 2}
algorithm: nlopt:LN_BOBYQA
stop:
  max_evaluations: 2
sensitivities: false
cases:
  - list:
      - {motor.speed_rps: 1.5}
EOF
run optimize "$TMP/tiny.yaml" -o "$TMP/tiny" --quiet
expect_rc "optimize --quiet" 0
[ ! -s "$TMP/out" ] && ok "optimize --quiet: nothing on stdout" || { bad "optimize --quiet printed"; head -3 "$TMP/out"; }
[ -s "$TMP/tiny/best.yaml" ] && ok "optimize --quiet: best.yaml written" || bad "optimize --quiet: no best.yaml"
run study "$TMP/tiny.yaml" --db "$TMP/tiny.db" --jobs 1
expect_rc "study of one case, --jobs 1" 0
expect_err "study --jobs 1" "with 1 thread in"
grep -q "1 threads" "$TMP/err" && bad "study: '1 threads'" || ok "study: no '1 threads'"

# anchor.slope: the key with its unit left out, anchor.slope_deg
run eval --set anchor.slope=20
expect_rc "--set anchor.slope" 2
expect_err "--set anchor.slope" "did you mean 'anchor.slope_deg'"
printf 'anchor:\n  slope: 20\n' >"$TMP/slope.yaml"
run eval "$TMP/slope.yaml"
expect_err "anchor: slope: in a file" "did you mean 'anchor.slope_deg'"

# a sweep over a list key: said so, not "did you mean" the key itself
run sweep --vary anchor.slope_holes_deg=0:30:5
expect_rc "sweep --vary a list key" 2
expect_err "sweep --vary a list key" "is a design key of a list, not a number"
grep -q "did you mean 'anchor.slope_holes_deg'" "$TMP/err" && bad "sweep suggests the key it was given" ||
    ok "sweep --vary a list key: no did-you-mean of itself"

# a terrain typo in a study and a case study: did you mean
sed -e "s|^design: .*|design: $SRC/$D|" -e 's/- glass-beads-1mm/- glass-bead-1mm/' $S >"$TMP/typo-s.yaml"
sed -e "s|^design: .*|design: $SRC/$D|" -e 's/- glass-beads-1mm/- glass-bead-1mm/' $G >"$TMP/typo-g.yaml"
grep -q glass-bead-1mm "$TMP/typo-s.yaml" && grep -q glass-bead-1mm "$TMP/typo-g.yaml" && ok "terrain typos made" ||
    bad "the terrain edit did not apply"
run optimize "$TMP/typo-s.yaml"
expect_rc "optimize: a terrain typo" 2
expect_err "optimize: a terrain typo" "did you mean 'glass-beads-1mm'"
run study "$TMP/typo-g.yaml" --db "$TMP/typo.db"
expect_rc "study: a terrain typo" 2
expect_err "study: a terrain typo" "did you mean 'glass-beads-1mm'"

# lhs: 10 -> the right form, with its number
sed -e "s|^design: .*|design: $SRC/$D|" -e 's/- lhs: {n: 200, seed: 7}/- lhs: 10/' $G >"$TMP/lhs.yaml"
grep -q 'lhs: 10$' "$TMP/lhs.yaml" && ok "lhs: 10 made" || bad "the lhs edit did not apply"
run study "$TMP/lhs.yaml" --db "$TMP/lhs.db"
expect_rc "lhs: 10" 2
expect_err "lhs: 10" "e.g. '- lhs: {n: 10, seed: 1}'"

finish
