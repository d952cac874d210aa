#!/usr/bin/env bash
# End-to-end tests of the output layer (include/sidewind/file.h,
# docs/hardening.md "Output paths"; issue 19): links planted at the
# temporary names older versions derived from the pid are never followed,
# an output that is a link, a device, a FIFO or a folder is written as
# the table says (never replaced by a regular file), and a full disk
# (/dev/full) is a failure, exit 1, with the system's reason.
set -euo pipefail

# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"
DATA=$SRC/tests/data
VARY=(--vary anchor.slope_deg=10:20:5)
cd "$TMP"

# The file a planted link points to: it must keep these bytes.
VICTIM=$TMP/victim.txt
printf 'precious\n' >"$VICTIM"
victim_intact() { # what
    if [ -f "$VICTIM" ] && [ ! -L "$VICTIM" ] && printf 'precious\n' | cmp -s - "$VICTIM"; then
        ok "$1: the link's target untouched"
    else bad "$1: the link's target was written: $(head -c 80 "$VICTIM" | tr -d '\000' | tr '\n' ' ')"; fi
}

# planted_run DIR "NAME..." ARGS...: run $SW ARGS (as `run` does) after
# planting, in DIR, links to $VICTIM at every temporary name the old code
# gave DIR/NAME in this process: ".STEM.tmp-PID-N.EXT" (N = 0..40,
# base/fsutil.c before issue 19; with "-journal" for a database) and
# "NAME.tmp.PID", ".NAME.tmp.PID" (the forms issue 19 found elsewhere).
# The pid is the program's: os.execv keeps it (and valgrind runs its
# program in the same process).  The interpreter itself, not a version
# manager's shim (a shell script that takes 0.4 s to start it).
PY=$(python3 -c 'import sys; print(sys.executable)')
planted_run() {
    local dir=$1 names=$2
    shift 2
    rc=0
    "$PY" -c '
import os, sys
d, names, victim = sys.argv[1], sys.argv[2].split(), sys.argv[3]
pid = os.getpid()
for name in names:
    stem, _, ext = name.rpartition(".")
    stem, ext = (stem, "." + ext) if stem else (name, "")
    links = [f".{stem}.tmp-{pid}-{n}{ext}{j}" for n in range(41) for j in ("", "-journal")]
    for link in links + [f"{name}.tmp.{pid}", f".{name}.tmp.{pid}"]:
        os.symlink(victim, os.path.join(d, link))
os.execv(sys.argv[4], sys.argv[4:])' "$dir" "$names" "$VICTIM" "$SW" "$@" >"$TMP/out" 2>"$TMP/err" || rc=$?
}

# the links planted are still links to the victim (nothing renamed them)
links_left() { # what dir
    local n
    n=$(find "$2" -maxdepth 1 -type l -lname "$VICTIM" | wc -l)
    if [ "$n" -gt 0 ] && [ -z "$(find "$2" -maxdepth 1 -name '*tmp*' ! -type l)" ]; then
        ok "$1: $n planted links left alone, no temporary file left"
    else bad "$1: $n planted links; left: $(find "$2" -maxdepth 1 -name '*tmp*' ! -type l | head -3)"; fi
}

# The independent reference: the table on standard output (no file involved).
run sweep "${VARY[@]}"
expect_rc "sweep to stdout" 0
cp "$TMP/out" ref.csv
[ "$(wc -l <ref.csv)" -eq 4 ] && ok "reference table: header and 3 rows" || bad "reference table: $(wc -l <ref.csv) lines"
same_as_ref() { # what file
    if cmp -s "$2" ref.csv; then ok "$1: the table written is the one on stdout"; else bad "$1: $2 differs from stdout's table"; fi
}

# ---- links planted at the old temporary names --------------------------------
mkdir sw
planted_run sw "t.csv" sweep "${VARY[@]}" --csv sw/t.csv
expect_rc "sweep --csv, links planted" 0
victim_intact "sweep --csv"
same_as_ref "sweep --csv, links planted" sw/t.csv
links_left "sweep --csv" sw

mkdir ex
parts="parts.json rod_1.stl rod_2.stl rod.stl shell.stl head_anchor.stl tail_anchor.stl"
parts="$parts rod_1.ini rod_2.ini rod.ini shell.ini head_anchor.ini tail_anchor.ini"
planted_run ex "$parts" export -o ex
expect_rc "export, links planted" 0
victim_intact "export"
pycheck "export, links planted: every part the manifest names is a whole binary STL" ex <<'EOF'
import json, os, struct, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "parts.json")))
files = [p["file"] for p in m["parts"]]
assert files, m
for f in files:
    p = os.path.join(d, f)
    assert os.path.isfile(p) and not os.path.islink(p), f
    b = open(p, "rb").read()
    n = struct.unpack_from("<I", b, 80)[0]
    assert len(b) == 84 + 50 * n and n > 0, (f, len(b), n)
EOF
links_left "export" ex

cat >o.yaml <<EOF
design: $SRC/designs/huang2023.yaml
objective: maximize speed
variables:
  motor.speed_rps: {min: 0.5, max: 3}
stop: {max_evaluations: 4}
EOF
mkdir opt
planted_run opt "best.yaml history.csv summary.json" optimize o.yaml -o opt --no-sensitivities
expect_rc "optimize, links planted" 0
victim_intact "optimize"
pycheck "optimize, links planted: history rows = summary's evaluations" opt/summary.json opt/history.csv <<'EOF'
import csv, json, sys
s = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == s["evaluations"] > 0, (len(rows), s["evaluations"])
EOF

cat >s.yaml <<EOF
design: $SRC/designs/huang2023.yaml
objective: maximize speed
terrains: [glass-beads-1mm]
variables:
  anchor.slope_deg: {min: 15, max: 30}
cases:
  - grid: 2
EOF
mkdir db
planted_run db "st.db st.summary.json" study s.yaml --db db/st.db
expect_rc "study --db, links planted" 0
victim_intact "study --db"
planted_run db "st.csv" study export db/st.db --csv db/st.csv
expect_rc "study export --csv, links planted" 0
victim_intact "study export --csv"
pycheck "study export: the 2 cases of the grid, slopes 15 and 30" db/st.csv <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert sorted(float(r["anchor.slope_deg"]) for r in rows) == [15.0, 30.0], rows
EOF
links_left "study" db

# ---- an output that is a symbolic link -----------------------------------------
mkdir ln ln/real
ln -s real/t.csv ln/t.csv
printf 'old\n' >ln/real/t.csv
chmod 600 ln/real/t.csv
run sweep "${VARY[@]}" --csv ln/t.csv
expect_rc "--csv through my own link" 0
[ -L ln/t.csv ] && ok "own link: still a link" || bad "own link: replaced by a file"
same_as_ref "own link: the file it names" ln/real/t.csv
[ "$(stat -c %a ln/real/t.csv)" = 600 ] && ok "own link: the target keeps its mode 600" ||
    bad "own link: mode $(stat -c %a ln/real/t.csv)"
ln -s real/new.csv ln/dangling.csv
run sweep "${VARY[@]}" --csv ln/dangling.csv
expect_rc "--csv through a link to a missing file" 0
[ -L ln/dangling.csv ] && same_as_ref "dangling link: the file created where it points" ln/real/new.csv ||
    bad "dangling link: replaced"

if [ "$(id -u)" -eq 0 ] && id nobody >/dev/null 2>&1; then
    # another user's link in my folder (as one planted in a shared folder): not followed
    ln -s "$VICTIM" ln/theirs.csv
    chown -h nobody ln/theirs.csv
    run sweep "${VARY[@]}" --csv ln/theirs.csv
    expect_rc "--csv at another user's link" 1
    expect_err "--csv at another user's link" "symbolic link of another user"
    victim_intact "another user's link"
    [ -L ln/theirs.csv ] && ok "another user's link: left as it was" || bad "another user's link: replaced"
else
    ok "another user's link: skipped (needs root and the user nobody)"
fi

# ---- devices, FIFOs, folders -----------------------------------------------------
is_char() { # what path major:minor (status 1 when it is not)
    if [ -c "$2" ] && [ ! -L "$2" ] && [ "$(stat -c '%t:%T' "$2")" = "$3" ]; then
        ok "$1: $2 is still the character device $3"
    else
        bad "$1: $2 is no longer the character device $3: $(ls -l "$2")"
        return 1
    fi
}
# dev_cases WHAT FULL NULL STDOUT: the device cases on these paths
dev_cases() {
    local what=$1 full=$2 null=$3 out=$4 safe=0
    run sweep "${VARY[@]}" --csv "$full"
    expect_rc "--csv $what full" 1
    expect_err "--csv $what full" "$full: cannot write: No space left on device"
    is_char "--csv $what full" "$full" 1:7 || safe=1
    run study export "$DATA/study/schema2.db" --csv "$full"
    expect_rc "study export --csv $what full" 1
    expect_err "study export --csv $what full" "No space left on device"
    is_char "study export --csv $what full" "$full" 1:7 || safe=1
    run sweep "${VARY[@]}" --csv "$null"
    expect_rc "--csv $what null" 0
    is_char "--csv $what null" "$null" 1:3 || safe=1
    # /dev/stdout: through the shell's descriptor, so that >> appends
    printf 'first line\n' >log.txt
    rc=0
    "$SW" sweep "${VARY[@]}" --csv "$out" >>log.txt 2>"$TMP/err" || rc=$?
    expect_rc "--csv $what stdout >> log" 0
    if [ "$(head -n 1 log.txt)" = "first line" ] && tail -n +2 log.txt | cmp -s - ref.csv; then
        ok "--csv $what stdout >> log: appended after the log's line"
    else bad "--csv $what stdout >> log: $(head -c 80 log.txt | tr '\n' ' ')"; fi
    if [ -L "$out" ] && [ "$(readlink "$out")" = /proc/self/fd/1 ]; then ok "--csv $what stdout: $out is still the link"
    else bad "--csv $what stdout: $out replaced"; safe=1; fi
    return $safe
}
# First on copies in $TMP (mknod needs root): a binary that would replace a
# device (as before issue 19) replaces only a copy, and the system's
# devices are then not tried.  Without root, renaming over them fails anyway.
ln -s /proc/self/fd/1 stdout
if mknod full c 1 7 2>/dev/null && mknod null c 1 3; then
    if dev_cases copy "$TMP/full" "$TMP/null" "$TMP/stdout"; then dev_cases /dev /dev/full /dev/null /dev/stdout || true
    else bad "not tried on /dev/full, /dev/null, /dev/stdout: the copies were replaced"; fi
else
    dev_cases /dev /dev/full /dev/null /dev/stdout || true
fi

# an output inside a folder, a link of mine to /dev/full: written in place,
# the failure named by the output's own name (renaming over it would
# replace only the link in $TMP, never the device)
mkdir optfull
ln -s /dev/full optfull/best.yaml
run optimize o.yaml -o optfull --no-sensitivities --quiet
expect_rc "optimize, best.yaml a link to /dev/full" 1
expect_err "optimize, best.yaml a link to /dev/full" "optfull/best.yaml: cannot write: No space left on device"
[ -L optfull/best.yaml ] && ok "optimize: best.yaml still the link" || bad "optimize: best.yaml replaced"
is_char "optimize, best.yaml a link to /dev/full" /dev/full 1:7 || true

# optimize's three files are replaced together or not at all (issue 19,
# finding 8): a run that cannot write its history (a full device, here
# /dev/full behind a link) leaves the other run's best.yaml and
# summary.json as they were, and no temporary file
run optimize o.yaml -o optunit --no-sensitivities --quiet
expect_rc "optimize into a new folder" 0
sum_before=$(cat optunit/best.yaml optunit/summary.json | sha256sum)
rm optunit/history.csv
ln -s /dev/full optunit/history.csv
sed 's/max_evaluations: [0-9]*/max_evaluations: 7/' o.yaml >o7.yaml
run optimize o7.yaml -o optunit --no-sensitivities --quiet
expect_rc "optimize, history.csv on a full device" 1
expect_err "optimize, history.csv on a full device" "optunit/history.csv: cannot write: No space left on device"
if [ "$(cat optunit/best.yaml optunit/summary.json | sha256sum)" = "$sum_before" ]; then
    ok "optimize, history.csv on a full device: best.yaml and summary.json of the run before, untouched"
else bad "optimize, history.csv on a full device: a mixed folder"; fi
if ls -A optunit | grep -q tmp; then bad "optimize: temporary files left"; ls -A optunit | sed 's/^/    /'; else ok "optimize: no temporary file left"; fi

mkfifo pipe.csv
cat pipe.csv >from_pipe.csv & # released below if no writer came
reader=$!
run sweep "${VARY[@]}" --csv pipe.csv
# release the reader if no writer came (opening a FIFO read-write never
# blocks), or kill it if the FIFO was replaced (it waits on the old one)
{ : <>pipe.csv; } 2>/dev/null || true
[ -p pipe.csv ] || kill "$reader" 2>/dev/null || true
wait "$reader" || true
expect_rc "--csv FIFO" 0
[ -p pipe.csv ] && ok "--csv FIFO: still a FIFO" || bad "--csv FIFO: replaced"
same_as_ref "--csv FIFO: what its reader got" from_pipe.csv

mkdir folder.csv
run sweep "${VARY[@]}" --csv folder.csv
expect_rc "--csv a folder" 1
expect_err "--csv a folder" "is a folder"
[ -d folder.csv ] && [ -z "$(ls -A folder.csv)" ] && ok "--csv a folder: left empty" || bad "--csv a folder: changed"

# ---- standard output on a full disk: exit 1 with the reason --------------------
stdout_full "eval --json" eval --json
stdout_full "sweep (a table past stdio's buffer)" sweep --vary anchor.slope_deg=0:40:0.5
stdout_full "study info" study info "$DATA/study/schema2.db"
stdout_full "optimize --quantities" optimize --quantities
stdout_full "design show" design show
stdout_full "--version" --version
is_char "standard output" /dev/full 1:7

finish
