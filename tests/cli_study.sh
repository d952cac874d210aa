#!/usr/bin/env bash
# End-to-end tests of `sidewind study` (issue 6) against the installed
# binary: a 692-case study (designs/study-paper-grid.yaml) run straight,
# with 1 and 2 threads, killed with kill -9 and resumed, interrupted with
# SIGINT and resumed, as two shards merged by hand and under mpirun; failed
# cases recorded; foreign, corrupt and other-study databases refused.
# Databases are compared through their canonical dump: the export CSV
# without the timing column (cases, inputs, statuses, messages, outputs;
# numbers as the shortest text that reads back to the same double).
set -uo pipefail
source "$(dirname "$0")/lib_cli.sh"

STUDY=$SRC/designs/study-paper-grid.yaml
cd "$TMP" || exit 1

# runl ARGS...: run for long runs (the 60 s of `run` is too short under
# valgrind, scripts/test.sh, where every run is some 50 times slower)
runl() {
    rc=0
    "$SW" "$@" >"$TMP/out" 2>"$TMP/err" || rc=$?
}

# dump DB OUT: the canonical content of a database
dump() { "$SW" study export "$1" --csv "$2" --no-timing >/dev/null; }
same() { # what a b
    if cmp -s "$2" "$3"; then ok "$1"; else
        bad "$1"
        diff "$2" "$3" | head -4 | sed 's/^/    /'
    fi
}

# ---- the memcheck sample: a small study of every generator ---------------------
# The first run of `study`, the one the valgrind stage puts under memcheck
# (tests/lib_cli.sh): a 3 x 3 grid, 4 LHS cases, the 2 listed and a short
# optimization.  The 692-case runs below are the binary itself in every
# stage (under memcheck the straight run alone took 2-3 minutes).
sed -e "s#^design: .*#design: $SRC/designs/huang2023.yaml#" -e 's/^  - grid: 21 /  - grid: 3 /' \
    -e 's/lhs: {n: 200, seed: 7}/lhs: {n: 4, seed: 7}/' -e 's/max_evaluations: 60/max_evaluations: 8/' \
    "$STUDY" >small.yaml
runl study small.yaml --db small.db --jobs 2
expect_rc "a small study of every generator" 0
expect_out "a small study: the invalid case" "invalid 1"
dump small.db small.csv
n=$(($(wc -l <small.csv) - 1))
expect_out "a small study: every case done" "$n of $n cases done, $n results"
pycheck "a small study: grid, lhs, list and optimize cases" "$TMP/small.csv" <<'EOF'
import csv, sys
kinds = {}
for r in csv.DictReader(open(sys.argv[1])): kinds[r["kind"]] = kinds.get(r["kind"], 0) + 1
assert kinds["grid"] == 9 and kinds["lhs"] == 4 and kinds["list"] == 2 and 1 <= kinds["optimize"] <= 8, kinds
EOF

# ---- a straight run, its content and its values --------------------------------
SW_SAVED=$SW
SW=$SW_NATIVE
runl study "$STUDY" --db straight.db --jobs 2
SW=$SW_SAVED
expect_rc "straight run" 0
dump straight.db straight.csv
# 21 x 21 grid, 200 LHS, 2 listed, then the optimizer's evaluations (49 in
# the native build; a generic build's floating point may take another path)
N=$(($(wc -l <straight.csv) - 1))
expect_out "summary" "$N of $N cases done, $N results"
expect_out "summary counts" "invalid 1"
expect_out "summary best" "fastest"
pycheck "$N cases, one row each: grid, lhs, list and optimize cases" "$TMP/straight.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ids = [int(r["case"]) for r in rows]
assert ids == list(range(len(rows))), "cases 0..N-1 once each, in order"
kinds = {}
for r in rows: kinds[r["kind"]] = kinds.get(r["kind"], 0) + 1
assert kinds["grid"] == 441 and kinds["lhs"] == 200 and kinds["list"] == 2 and 20 <= kinds["optimize"] <= 60, kinds
EOF
pycheck "grid: 21 exact points per variable, the bounds included" "$TMP/straight.csv" <<'EOF'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["kind"] == "grid"]
s = sorted({float(r["anchor.slope_deg"]) for r in rows}); w = sorted({float(r["motor.speed_rps"]) for r in rows})
# independent: k * range / 20, to within one rounding of the computation
assert len(s) == 21 and len(w) == 21
assert all(abs(a - 30 * k / 20) < 1e-12 for k, a in enumerate(s)), s
assert all(abs(b - (0.5 + 2.5 * k / 20)) < 1e-12 for k, b in enumerate(w)), w
assert s[-1] == 30 and w[-1] == 3
EOF
pycheck "lhs: one case in each of the 200 strata of each variable" "$TMP/straight.csv" <<'EOF'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["kind"] == "lhs"]
for key, lo, hi in (("anchor.slope_deg", 0, 30), ("motor.speed_rps", 0.5, 3)):
    strata = sorted(int((float(r[key]) - lo) / (hi - lo) * 200) for r in rows)
    assert strata == list(range(200)), key
EOF
pycheck "the failed case is data: status invalid with the reason" "$TMP/straight.csv" <<'EOF'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["status"] == "invalid"]
assert len(rows) == 1 and rows[0]["kind"] == "list" and float(rows[0]["anchor.slope_deg"]) == 95, rows
assert "anchor.slope_deg = 95 is out of range" in rows[0]["message"], rows[0]["message"]
assert rows[0]["speed_mm_s"] == "", "no made-up number for a failed case"
# the left-out motor speed took the base design's 1.5 rev/s
assert float(rows[0]["motor.speed_rps"]) == 1.5
EOF
# a value against sidewind eval: the same solver on the same inputs gives the
# same bits; eval's JSON rounds to 10 significant digits, hence 1e-9
"$SW" eval --slope 30 --rps 1.5 --json >eval30.json
"$SW" eval --json >eval15.json
"$SW" eval --slope 0 --json >eval0.json
pycheck "grid cases (30 deg moving, 0 deg stuck; 1.5 rev/s) and listed case (15 deg) agree with sidewind eval" \
    "$TMP/straight.csv" "$TMP/eval30.json" "$TMP/eval15.json" "$TMP/eval0.json" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def find(kind, s, w):
    return [r for r in rows if r["kind"] == kind and float(r["anchor.slope_deg"]) == s and float(r["motor.speed_rps"]) == w][0]
e30, e15, e0 = json.load(open(sys.argv[2])), json.load(open(sys.argv[3])), json.load(open(sys.argv[4]))
r = find("grid", 30, 1.5)
assert r["status"] == "ok" and not e30["stuck"]
for k in ("speed_mm_s", "heading_deg", "sinkage_mm", "power_W", "cost_of_transport"):
    assert abs(float(r[k]) - e30[k]) <= 1e-9 * abs(e30[k]), (k, r[k], e30[k])
# the moments: the stored double, rounded to eval's 10 digits, is eval's number
for k in ("roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"):
    assert k in r and e30[k] is not None, k
    assert float("%.10g" % float(r[k])) == e30[k], (k, r[k], e30[k])
for f in rows:
    if f["status"] not in ("ok", "stuck"):
        assert all(f[k] == "" for k in ("roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR")), f
# the paper's 15 deg hole moves; at 0 deg the robot is stuck (SPEC §8 finding 1): the
# stuck case is a result, its stick margin eval's
r = find("list", 15, 1.5)
assert r["status"] == "ok" and not e15["stuck"]
for k in ("speed_mm_s", "heading_deg", "sinkage_mm", "power_W", "cost_of_transport"):
    assert abs(float(r[k]) - e15[k]) <= 1e-9 * abs(e15[k]), (k, r[k], e15[k])
r = find("grid", 0, 1.5)
assert e0["stuck"] and r["status"] == "stuck" and float(r["speed_mm_s"]) == 0
assert abs(float(r["stick_margin_mg"]) - e0["stick_margin_mg"]) <= 1e-9 * abs(e0["stick_margin_mg"])
EOF
if ls "$TMP"/.straight.tmp-* >/dev/null 2>&1; then bad "export left a temporary file"; else ok "export: no temporary file left"; fi
if [ -e straight.db-wal ]; then bad "a finished study left its write-ahead log"; else ok "finished database is one file"; fi

# ---- parallelism: the same content with 1 thread --------------------------------
SW=$SW_NATIVE
runl study "$STUDY" --db one.db --jobs 1 --quiet
SW=$SW_SAVED
expect_rc "one thread" 0
dump one.db one.csv
same "1 thread == 2 threads (bit-identical values)" straight.csv one.csv

# ---- no silent overwrite; resume of a finished study runs nothing -------------------
run study "$STUDY" --db straight.db
expect_rc "existing database without --resume" 2
expect_err "existing database" "--resume"
runl study "$STUDY" --db straight.db --resume
expect_rc "resume of a finished study" 0
expect_err "resume runs nothing" "ran 0 cases"
dump straight.db straight2.csv
same "resume of a finished study changes nothing" straight.csv straight2.csv

# ---- kill -9 mid-way, then resume (a finer resolution makes the run ~4 s) ---------
# Every run from here to the end of the SIGINT test is the native binary,
# in every stage: they are killed, locked and interrupted mid-way, which
# needs their timing known (the valgrind stage's sampling put some of them
# under memcheck and some not, and a shrunken study then finished before
# its kill); the study command is under memcheck in the runs above.
SW_SAVED=$SW
SW=$SW_NATIVE
res='model: {n_phi: 384, n_psi: 32}'
sed -e "s#^design: .*#design: $SRC/designs/huang2023.yaml#" -e "s/^seed: 1\$/seed: 1\n$res/" "$STUDY" >slow.yaml
count() { python3 -c "import sqlite3,sys; print(sqlite3.connect('file:'+sys.argv[1]+'?mode=ro', uri=True).execute('select count(*) from results').fetchone()[0])" "$1" 2>/dev/null || echo 0; }
"$SW" study slow.yaml --db slow-straight.db --jobs 2 --quiet
dump slow-straight.db slow-straight.csv
"$SW" study slow.yaml --db killed.db --jobs 2 --quiet &
pid=$!
for _ in $(seq 1 20000); do
    n=$(count killed.db)
    [ "$n" -ge 150 ] && break
    kill -0 "$pid" 2>/dev/null || break # it ended (or died) on its own
    sleep 0.01
done
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
n=$(count killed.db)
# the finer resolution changes the optimizer's path, hence its number of cases
total=$(count slow-straight.db)
if [ "$n" -ge 150 ] && [ "$n" -lt "$total" ]; then ok "killed with kill -9 mid-way ($n of $total results)"
else bad "kill -9 mid-way: $n of $total results"; fi
runl study slow.yaml --db killed.db --resume --jobs 2
expect_rc "resume after kill -9" 0
expect_err "resume runs only the rest" "ran $((total - n)) cases"
dump killed.db killed.csv
same "killed + resumed == straight (same cases, same values)" slow-straight.csv killed.csv
pycheck "every case stored once (results keyed by case and terrain)" "$TMP/killed.db" "$total" <<'EOF'
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
n = c.execute("select count(*) from cases").fetchone()[0]
assert n == int(sys.argv[2]), (n, sys.argv[2])  # the straight run's count
assert c.execute("select count(*), count(distinct case_id) from results").fetchone() == (n, n)
EOF

# ---- one writer a database (issue 19, finding 7) ------------------------------------
# a second study on the database of a running one: a fresh one finds it
# exists; a --resume is refused at once, naming the running process (the
# race of two fresh studies on one new database: test_study's
# test_one_writer); the lock goes with the run
"$SW" study slow.yaml --db lock.db --jobs 1 --quiet >lock.out 2>lock.err &
pid=$!
for _ in $(seq 1 20000); do
    [ -e lock.db.lock ] && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.01
done
runl study slow.yaml --db lock.db --quiet
expect_rc "a second study on a running one's database" 2
expect_err "a second study on a running one's database" "lock.db exists"
runl study slow.yaml --db lock.db --resume --quiet
expect_rc "--resume on a running study's database (busy: a runtime failure)" 1
expect_err_re "--resume on a running study's database" "lock.db is in use by process [0-9]+"
holder=$(sed -n 's/.*in use by process \([0-9]*\).*/\1/p' "$TMP/err" | head -1)
if [ -n "$holder" ] && kill -0 "$holder" 2>/dev/null; then ok "the process named runs"; else bad "the process named ($holder) is not running"; fi
kill -INT "$pid"
wait "$pid" || true
if [ -e lock.db.lock ]; then bad "the lock file is left after the run"; else ok "the lock file goes with its run"; fi
runl study slow.yaml --db lock.db --resume --jobs 2 --quiet
expect_rc "--resume once the first has stopped" 0

# ---- kill -9 while the plan is written (issue 19, finding 11) ---------------------------
# a million-case plan takes seconds to write into the new database's
# temporary file: killed as soon as that file appears, it and its journal
# are left; the next study on that database (holding its lock, so that no
# live writer's file is touched) removes them, and nothing else
cat >bigplan.yaml <<EOF
design: $SRC/designs/huang2023.yaml
terrains: [glass-beads-1mm]
objective: maximize speed
variables:
  anchor.slope_deg: {min: 0, max: 30}
  motor.speed_rps: {min: 0.5, max: 3}
cases:
  - grid: 1000
EOF
mkdir plandir
"$SW" study bigplan.yaml --db plandir/plan.db --quiet >/dev/null 2>&1 &
pid=$!
while ! ls -a plandir | grep -q '^\.plan\.tmp-' && kill -0 "$pid" 2>/dev/null; do sleep 0.01; done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
left=$(ls -a plandir | grep -c '^\.plan\.tmp-' || true)
if [ "$left" -ge 1 ]; then ok "kill -9 during the plan left its temporary file ($left files)"; else bad "kill -9 during the plan: no temporary file to clean (the kill came too late)"; fi
: >plandir/.plan.tmp-Keep1234.csv # another output's temporary file: not the database's
: >plandir/.other.tmp-Keep1234.db # another database's
cat >smallplan.yaml <<EOF
design: $SRC/designs/huang2023.yaml
terrains: [glass-beads-1mm]
objective: maximize speed
variables:
  motor.speed_rps: {min: 0.5, max: 3}
model: {n_phi: 24, n_psi: 4}
cases:
  - list: [{motor.speed_rps: 1}]
EOF
runl study smallplan.yaml --db plandir/plan.db --quiet
expect_rc "a study after the kill" 0
if ls -a plandir | grep -q '^\.plan\.tmp-[A-Za-z0-9]*\.db'; then bad "the killed plan's files are still there: $(ls -a plandir | tr '\n' ' ')"; else ok "the killed plan's temporary file and journal are gone"; fi
if [ -e plandir/.plan.tmp-Keep1234.csv ] && [ -e plandir/.other.tmp-Keep1234.db ]; then ok "other outputs' temporary files stay"; else bad "another output's temporary file was removed"; fi

# ---- SIGINT: a clean stop, exit 130, a message on how to resume ----------------------
"$SW" study slow.yaml --db int.db --jobs 2 --quiet >int.out 2>int.err &
pid=$!
for _ in $(seq 1 20000); do
    [ "$(count int.db)" -ge 100 ] && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.01
done
kill -INT "$pid"
rc=0
wait "$pid" || rc=$?
cp int.err "$TMP/err"
expect_rc "SIGINT" 130
expect_err "SIGINT says what is done" "cases are done and saved in int.db"
expect_err "SIGINT says how to resume" "--resume"
runl study slow.yaml --db int.db --resume --jobs 2 --quiet
expect_rc "resume after SIGINT" 0
dump int.db int.csv
same "interrupted + resumed == straight" slow-straight.csv int.csv
SW=$SW_SAVED

# ---- shards by hand and merge --------------------------------------------------------
runl study "$STUDY" --db s0.db --shard 0/2 --quiet
expect_rc "shard 0/2" 0
runl study "$STUDY" --db s1.db --shard 1/2 --quiet
expect_rc "shard 1/2" 0
run study merge merged.db s0.db s1.db
expect_rc "merge" 0
dump merged.db merged.csv
same "merged shards == one process" straight.csv merged.csv
run study merge twice.db s0.db s0.db
expect_rc "merge of one shard twice" 2
sed 's/seed: 7/seed: 9/' "$STUDY" | sed "s#^design: .*#design: $SRC/designs/huang2023.yaml#" >other.yaml
runl study other.yaml --db other.db --shard 1/2 --quiet --jobs 2
run study merge mixed.db s0.db other.db
expect_rc "merge of shards of different studies" 2
expect_err "merge of different studies" "holds another study"
# a merge makes a new database (issue 19, finding 6): an existing one (here
# the complete merged study) is kept unless --force; OUT spelt another way
# is still a shard; export's --csv may not be its own database
cp merged.db keep.db
run study merge merged.db s0.db
expect_rc "merge over a complete database" 2
expect_err "merge over a complete database" "merged.db exists; merge into a new file, or give --force"
same "merge over a complete database: the database kept" keep.db merged.db
run study merge --force merged.db s0.db s1.db
expect_rc "merge --force" 0
dump merged.db merged2.csv
same "merge --force: replaced by the same study" straight.csv merged2.csv
run study merge ./s0.db s0.db s1.db
expect_rc "merge: OUT ./s0.db is a shard" 2
expect_err "merge: OUT ./s0.db is a shard" "is also a shard"
run study export keep.db --csv ./keep.db
expect_rc "export --csv onto its own database" 2
expect_err "export --csv onto its own database" "is the database keep.db itself"
same "export --csv onto its own database: the database kept" keep.db merged.db

# ---- MPI: two ranks == one process ---------------------------------------------------
if command -v mpirun >/dev/null; then
    root=""
    [ "$(id -u)" -eq 0 ] && root=--allow-run-as-root
    rc=0
    # Open MPI keeps (and, dlopen'ing its components, hides from LeakSanitizer
    # and valgrind by module name) allocations until exit: leak checks stay
    # off for the MPI run only; the shard code it runs is leak-checked above
    ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0" mpirun $root --oversubscribe -n 2 \
        "${SW_REAL:-$SW}" study "$STUDY" --db mpi.db >mpi.out 2>"$TMP/err" || rc=$?
    expect_rc "mpirun -n 2" 0
    if grep -q "$N of $N cases done" mpi.out; then ok "MPI: rank 0 prints the merged summary"; else bad "MPI summary"; fi
    if ls mpi.db.shard-* >/dev/null 2>&1; then bad "MPI: shards left after the merge"; else ok "MPI: shards merged and removed"; fi
    dump mpi.db mpi.csv
    same "MPI 2 ranks == one process" straight.csv mpi.csv
else
    bad "mpirun not found (install openmpi-bin)"
fi

# ---- refused databases ----------------------------------------------------------------
head -c 8192 /dev/urandom >junk.db
run study info junk.db
expect_rc "random bytes" 2
expect_err "random bytes" "not a sidewind study database"
python3 -c "import sqlite3; c = sqlite3.connect('foreign.db'); c.execute('create table t(x)'); c.commit()"
run study export foreign.db --csv f.csv
expect_rc "foreign SQLite file" 2
expect_err "foreign SQLite file" "another application"
run study "$STUDY" --db foreign.db --resume
expect_rc "resume into a foreign SQLite file" 2
cp straight.db corrupt.db
python3 -c "
f = open('corrupt.db', 'r+b'); f.seek(4096); f.write(b'\xff' * 200); f.close()"   # page 2's b-tree header
run study info corrupt.db
expect_rc "corrupt database" 2
expect_err "corrupt database" "corrupt"
run report --study junk.db -o r.html --no-renders
expect_rc "report --study with a foreign file" 2
expect_err "report --study with a foreign file" "not a sidewind study database"
: >empty.db
run study info empty.db
expect_rc "empty file" 2
sed 's/seed: 7/seed: 8/' "$STUDY" | sed "s#^design: .*#design: $SRC/designs/huang2023.yaml#" >changed.yaml
run study changed.yaml --db straight.db --resume
expect_rc "resume with a changed study file" 2
expect_err "changed study" "the study file changed"

# ---- a database of schema version 1 (an older sidewind, without the moments) ------------
# tests/data/study/schema1.db: 4 cases on 2 terrains made by sidewind 0.1.0
cp "$SRC/tests/data/study/schema1.db" v1.db
run study info v1.db
expect_rc "study info of a schema-1 database" 0
expect_out "study info of a schema-1 database" "4 of 4 cases done, 8 results"
expect_out "study info says it is an older schema" "schema     version 1"
run study export v1.db --csv v1.csv --no-timing
expect_rc "study export of a schema-1 database" 0
pycheck "schema-1 export: every stored value as stored, the moment columns empty" "$TMP/v1.csv" "$TMP/v1.db" "$TMP/straight.csv" <<'EOF'
import csv, sqlite3, sys
rows = list(csv.DictReader(open(sys.argv[1])))
head = next(csv.reader(open(sys.argv[1])))
# the columns of a new database's export, in the same order
assert head[head.index("terrain"):] == next(csv.reader(open(sys.argv[3])))[next(csv.reader(open(sys.argv[3]))).index("terrain"):]
moments = ["roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"]
assert all(m in head for m in moments), head
db = sqlite3.connect("file:" + sys.argv[2] + "?mode=ro", uri=True)
cols = [c[1] for c in db.execute("pragma table_info(results)")]
assert not any(m in cols for m in moments), cols
assert len(rows) == 8
for r in rows:
    assert all(r[m] == "" for m in moments), r
    stored = db.execute("select * from results where case_id = ? and terrain = ?",
                        (int(r["case"]), ["glass-beads-1mm", "poppy-seeds-lp"].index(r["terrain"]))).fetchone()
    for c, v in zip(cols, stored):
        if c in ("case_id", "terrain", "elapsed_s"): continue
        want = "" if v is None else v
        got = r[c]
        if isinstance(want, (int, float)): got, want = float(got), float(want)
        assert got == want, (r["case"], c, got, want)
EOF
cat >v1study.yaml <<EOF
design: $SRC/designs/huang2023.yaml
objective: maximize speed
terrains: [glass-beads-1mm, poppy-seeds-lp]
variables:
  anchor.slope_deg: {min: 15, max: 30}
cases:
  - grid: 3
  - list:
      - {anchor.slope_deg: 95}
EOF
run study v1study.yaml --db v1.db --resume
expect_rc "resume of a schema-1 database" 2
expect_err "resume of a schema-1 database: why" "schema version 1, made by an older sidewind"
expect_err "resume of a schema-1 database: what to do" "run the study into a new database"
run study merge v1merged.db v1.db
expect_rc "merge of a schema-1 shard" 2
expect_err "merge of a schema-1 shard" "does not merge it"
if [ -e v1merged.db ]; then bad "merge of a schema-1 shard wrote a file"; else ok "merge of a schema-1 shard: nothing written"; fi
if cmp -s v1.db "$SRC/tests/data/study/schema1.db"; then ok "the schema-1 database is untouched"; else bad "the schema-1 database changed"; fi
run report --study v1.db -o v1.html --no-renders
expect_rc "report --study of a schema-1 database" 0

# ---- schema version 2 (before each case's mass and buildability margin) -----------------
# tests/data/study/schema2.db: the same study tiny, written by sidewind 0.1.0 at version 2
cp "$SRC/tests/data/study/schema2.db" v2.db
run study info v2.db
expect_rc "study info of a schema-2 database" 0
expect_out "study info says it is schema 2" "schema     version 2"
run study export v2.db --csv v2.csv --no-timing
expect_rc "study export of a schema-2 database" 0
pycheck "schema-2 export: the moments as stored, mass_g and buildability_margin empty" "$TMP/v2.csv" "$TMP/v2.db" <<'EOF'
import csv, sqlite3, sys
rows = list(csv.DictReader(open(sys.argv[1])))
db = sqlite3.connect("file:" + sys.argv[2] + "?mode=ro", uri=True)
cols = [c[1] for c in db.execute("pragma table_info(results)")]
assert "roll_moment_Nm" in cols and "mass_g" not in cols, cols
assert len(rows) == 8
moved = [r for r in rows if r["status"] == "ok"]
assert moved and all(r["roll_moment_Nm"] != "" for r in moved)
assert all(r["mass_g"] == "" and r["buildability_margin"] == "" for r in rows), rows[0]
EOF
run study v1study.yaml --db v2.db --resume
expect_rc "resume of a schema-2 database" 2
expect_err "resume of a schema-2 database: why" "each case's mass and buildability margin"
if cmp -s v2.db "$SRC/tests/data/study/schema2.db"; then ok "the schema-2 database is untouched"; else bad "the schema-2 database changed"; fi

# ---- each case's own mass: mass_g: auto weighs the parts of the case's design ------------
cat >massauto.yaml <<EOF
design: $SRC/designs/huang2023.yaml
set:
  mass_g: auto
objective: maximize speed
variables:
  rod.length_mm: {min: 300, max: 340}
cases:
  - grid: 3
EOF
run study massauto.yaml --db massauto.db --quiet
expect_rc "a study of mass_g: auto over the rod length" 0
dump massauto.db massauto.csv
for L in 300 320 340; do
    printf 'name: m%s\nrod:\n  length_mm: %s\nmass_g: auto\n' "$L" "$L" >"m$L.yaml"
    run eval "m$L.yaml" --json
    expect_rc "eval of the rod length $L with mass_g: auto" 0
    cp "$TMP/out" "m$L.json"
done
pycheck "each case's mass_g is eval's mass: auto of that design, and grows with the rod" "$TMP/massauto.csv" "$TMP/m300.json" "$TMP/m320.json" "$TMP/m340.json" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ev = [json.load(open(f)) for f in sys.argv[2:]]
m = [float(r["mass_g"]) for r in rows]
assert [float(r["rod.length_mm"]) for r in rows] == [300, 320, 340], rows
# the same number as eval's (its 10 printed digits)
for r, e in zip(rows, ev):
    assert abs(float(r["mass_g"]) - e["mass_g"]) <= 1e-9 * e["mass_g"], (r["mass_g"], e["mass_g"])
    assert float(r["buildability_margin"]) >= 0
assert m[0] < m[1] < m[2], m
EOF

# ---- a case whose parts cannot be built is no best case (as optimize enforces it) -------
cat >unbuildable.yaml <<EOF
design: $SRC/designs/huang2023.yaml
objective: maximize speed
variables:
  rod.diameter_mm: {min: 3, max: 6}
cases:
  - grid: 4
EOF
run study unbuildable.yaml --db unbuildable.db
expect_rc "a study over the rod diameter, 3 to 6 mm" 0
cp "$TMP/out" unbuildable.out
dump unbuildable.db unbuildable.csv
pycheck "the unbuildable cases are counted and the best is the fastest buildable case" "$TMP/unbuildable.csv" "$TMP/unbuildable.out" <<'EOF'
import csv, re, sys
rows = list(csv.DictReader(open(sys.argv[1])))
out = open(sys.argv[2]).read()
bad = [r for r in rows if r["buildability_margin"] != "" and float(r["buildability_margin"]) < 0]
good = [r for r in rows if r["status"] == "ok" and r["buildability_margin"] != "" and float(r["buildability_margin"]) >= 0]
assert bad and good, rows   # 6 mm does not pass the web's slot, 3 mm does
assert ("%d cases fail a buildability margin" % len(bad)) in out, out
best = max(good, key=lambda r: float(r["speed_mm_s"]))
m = re.search(r"objective +maximize speed: case (\d+)", out)
assert m and int(m.group(1)) == int(best["case"]), (m and m.group(1), best["case"], out)
EOF

# ---- study files: generators and their errors ------------------------------------------
cat >cases.csv <<'EOF'
motor.speed_rps, anchor.slope_deg
2, 25
1.25,
# a comment line
,30
EOF
cat >csv.yaml <<EOF
design: $SRC/designs/huang2023.yaml
objective: maximize speed
variables:
  anchor.slope_deg: {min: 0, max: 30}
  motor.speed_rps: {min: 0.5, max: 3}
cases:
  - csv: cases.csv
  - grid: {anchor.slope_deg: 2, motor.speed_rps: 3}
EOF
run study csv.yaml --db csv.db --quiet
expect_rc "csv and grid generators" 0
dump csv.db csvout.csv
pycheck "csv rows (left-out values: the base design's) then the 2 x 3 grid" "$TMP/csvout.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
x = [(r["kind"], float(r["anchor.slope_deg"]), float(r["motor.speed_rps"])) for r in rows]
assert x[:3] == [("csv", 25, 2), ("csv", 15, 1.25), ("csv", 30, 1.5)], x[:3]
assert x[3:] == [("grid", 0, 0.5), ("grid", 0, 1.75), ("grid", 0, 3), ("grid", 30, 0.5), ("grid", 30, 1.75), ("grid", 30, 3)], x[3:]
EOF
printf 'motor.speed_rps,rod.coils\n1,2\n' >bad.csv
sed 's/cases.csv/bad.csv/' csv.yaml >badcsv.yaml
expect_rejected "csv column that is not a variable" "speed_mm_s" study badcsv.yaml --db x.db
expect_err "csv column" "bad.csv:1: column 'rod.coils' is not one of the study's variables"
# the csv: generator reads any path it is given (issue 19, finding 13):
# a relative one may not leave the study file's folder, by '..' or by a
# link, and no message shows the file's text
mkdir -p sub outside
printf 'secret-header-line,x\nsecret-row,1\n' >outside/private.csv
sed 's|cases.csv|../outside/private.csv|' csv.yaml >sub/up.yaml
expect_rejected "csv: ../ out of the study's folder" "speed_mm_s" study sub/up.yaml --db x.db
expect_err "csv: ../ out of the study's folder" "is outside the study file's folder; give an absolute path"
ln -sf ../outside/private.csv sub/link.csv
sed 's|cases.csv|link.csv|' csv.yaml >sub/link.yaml
expect_rejected "csv: a link out of the study's folder" "speed_mm_s" study sub/link.yaml --db x.db
expect_err "csv: a link out of the study's folder" "is outside the study file's folder"
sed "s|cases.csv|$TMP/outside/private.csv|" csv.yaml >abs.yaml
expect_rejected "csv: an absolute path is read, its text not shown" "speed_mm_s" study abs.yaml --db x.db
expect_err "csv: an absolute path is read" "column 1 of the header is not a variable of the study"
if grep -q secret "$TMP/err"; then bad "csv: the file's header is not shown"; show_err; else ok "csv: the file's header is not shown"; fi
printf 'motor.speed_rps\nsecret-value\n' >outside/value.csv
sed "s|cases.csv|$TMP/outside/value.csv|" csv.yaml >absv.yaml
expect_rejected "csv: a bad value" "speed_mm_s" study absv.yaml --db x.db
expect_err "csv: a bad value" "value.csv:2: column 1 (motor.speed_rps): not a number"
if grep -q secret "$TMP/err"; then bad "csv: the bad value is not shown"; show_err; else ok "csv: the bad value is not shown"; fi
sed 's/- grid: {anchor.slope_deg: 2, motor.speed_rps: 3}/- lhs: {n: 0}/' csv.yaml >badlhs.yaml
expect_rejected "lhs n = 0" "speed_mm_s" study badlhs.yaml --db x.db
expect_err_re "lhs n = 0: file:line:col" "badlhs.yaml:8:[0-9]+: lhs.n = 0 is out of range"
sed 's/- grid: {anchor.slope_deg: 2, motor.speed_rps: 3}/- sobol: 3/' csv.yaml >badgen.yaml
expect_rejected "unknown generator" "speed_mm_s" study badgen.yaml --db x.db
expect_err "unknown generator" "unknown key 'cases[].sobol'"
sed '/^cases:/,$d' csv.yaml >nocases.yaml
expect_rejected "a study without cases" "speed_mm_s" study nocases.yaml --db x.db
expect_err "no cases" "has no cases"
# the shipped CSV study: the paper's 10 experimental points on 3 terrains
run study "$SRC/designs/study-paper-experiments.yaml" --db exp.db --quiet
expect_rc "shipped CSV study" 0
dump exp.db exp.csv
pycheck "shipped CSV study: 10 cases x 3 terrains, in the CSV's order" "$TMP/exp.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 30 and {r["terrain"] for r in rows} == {"glass-beads-1mm", "poppy-seeds-lp", "poppy-seeds-cp"}
assert [float(r["anchor.slope_deg"]) for r in rows[::3]][:5] == [0, 7.5, 15, 22.5, 30]
EOF
# sidewind optimize reads the same files and ignores the cases
run optimize csv.yaml -o opt --quiet
expect_rc "optimize reads a study file with cases" 0

# ---- global sensitivities (issue 16) --------------------------------------------
# study info names the indices; the run wrote straight.summary.json, whose
# counts and grid elementary effects are recomputed here from the CSV dump
# (the definition, independently: mean |dy/dx| over one-step grid
# neighbours that both have a speed; 1e-5: the JSON's 6 digits)
run study info straight.db
expect_rc "study info with sensitivities" 0
expect_out "sensitivity section" "first-order Sobol indices S1 (+- standard error) from the grid+lhs sample"
expect_out "speed's index named" "S1(anchor.slope_deg)"
pycheck "summary.json: sensitivity counts and grid elementary effects" "$TMP/straight.summary.json" "$TMP/straight.csv" <<'EOF'
import csv, json, sys
s = json.load(open(sys.argv[1]))["sensitivity"]
rows = [r for r in csv.DictReader(open(sys.argv[2])) if r["kind"] in ("grid", "lhs")]
t = s["terrains"][0]
good = [r for r in rows if r["status"] in ("ok", "stuck")]
assert s["sample"] == "grid+lhs" and s["sample_cases"] == len(rows), (s["sample_cases"], len(rows))
assert t["used"] == len(good) and t["excluded"] == len(rows) - len(good), t["excluded"]
sp = t["quantities"]["speed_mm_s"]
assert sum(v["S1"] for v in sp.values()) <= 1 + 4 * max(v["noise"] for v in sp.values())
g = {(float(r["anchor.slope_deg"]), float(r["motor.speed_rps"])): r for r in rows if r["kind"] == "grid"}
w = sorted({k[1] for k in g}); sl = sorted({k[0] for k in g})
ee = []
for a in sl:
    for j in range(len(w) - 1):
        r0, r1 = g[(a, w[j])], g[(a, w[j + 1])]
        if r0["status"] in ("ok", "stuck") and r1["status"] in ("ok", "stuck") and r0["speed_mm_s"] and r1["speed_mm_s"]:
            ee.append(abs(float(r1["speed_mm_s"]) - float(r0["speed_mm_s"])) / (w[j + 1] - w[j]))
m = sp["motor.speed_rps"]
assert m["ee_n"] == len(ee) and abs(m["ee_mu_star"] - sum(ee) / len(ee)) <= 1e-5 * m["ee_mu_star"], (m, sum(ee) / len(ee))
EOF

run report --study straight.db -o gsa.html --no-renders
expect_rc "report --study DB with sensitivities" 0
if grep -q "Global sensitivities</h4>" gsa.html && grep -q "S1 anchor.slope_deg" gsa.html; then
    ok "report: the study's global sensitivities table"
else bad "report: no global sensitivities table"; fi
# one variable on a full grid explains all of the variance: S1 = 1 exactly
run study info v1.db
expect_out "schema-1 database: sensitivities of its 3-point grid" "S1(anchor.slope_deg) 1.000"

finish
