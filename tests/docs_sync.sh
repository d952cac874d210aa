#!/usr/bin/env bash
# shellcheck disable=SC2016 # the backquotes in this file are Markdown, not shell
# Docs that cannot drift (issue 17): README.md and docs/*.md agree with the
# installed binary.  scripts/docs.py --check regenerates the design-key
# table (`sidewind design keys --markdown`) and the README's command table
# (`sidewind --help` and each command's --help), compares them with the
# files, and runs the checks its header lists (options per command, terrain
# keys, eval's JSON keys, key defaults, transcripts, paths, links, the map
# of src/).  A file of its own (not cli_*.sh) because it tests the docs, not
# the binary's memory safety: the valgrind stage, which runs cli_*.sh, leaves
# it out.  The binary's outputs are asked once (docs.py --cache).
#
# The independent checks: `design keys` against `design show` (the YAML
# writer, another path through the key table); the docs' claim that every
# command reads --option=value; and the checker against copies of the docs
# with one drift put in on purpose each, which it must report by name.
set -u
# shellcheck source=tests/lib_cli.sh
source "$(dirname "$0")/lib_cli.sh"

DOCS="$SRC/scripts/docs.py"

# 1. The docs in the tree agree with the binary.
if out=$(python3 "$DOCS" --check --sw "$SW" --root "$SRC" --cache "$TMP/cache.json" 2>&1); then
    ok "docs.py --check: README.md and docs/cli.md agree with the binary"
else
    bad "docs.py --check: the docs differ from the binary (run scripts/docs.py)"
    echo "$out" | head -40 | sed 's/^/    /'
fi

# 2. design keys lists the keys design show writes, with the same values:
#    the YAML of the embedded default is read back by section.
run design keys
cp "$TMP/out" "$TMP/keys.txt"
expect_rc "design keys" 0
run design show
cp "$TMP/out" "$TMP/show.yaml"
pycheck "design keys: every key of design show, with the default's value, and no other" \
    "$TMP/keys.txt" "$TMP/show.yaml" <<'EOF'
import re, sys
keys = {}
for line in open(sys.argv[1]):
    # key, type, range ("-" or "(0, 90)"), default (a word or "[0, 7.5, ...]"), meaning
    m = re.match(r"^(\S+)\s+(\S+)\s+(-|[\[(][^\])]*[\])])\s+(\[[^\]]*\]|\S+)\s", line)
    assert m, line
    keys[m.group(1)] = m.group(4)
show = {}
section = None
for line in open(sys.argv[2]):
    if line.startswith("#") or not line.strip():
        continue
    m = re.match(r"^( *)([A-Za-z_0-9]+):\s*(.*?)\s*(#.*)?$", line)
    if not m:
        continue
    indent, key, value = m.group(1), m.group(2), m.group(3)
    if not indent and value == "":
        section = key
        continue
    show[(section + "." if indent else "") + key] = value
    if not indent:
        section = None
assert set(keys) == set(show), (sorted(set(keys) ^ set(show)))
for k, v in show.items():
    assert keys[k] == v, (k, keys[k], v)
EOF

# docs/cli.md, Conventions: every command reads --option=value as --option
# value, split at the first "=" (design show: no solve, the same bytes).
run design show --set rod.coils=3 --json
cp "$TMP/out" "$TMP/spaced.json"
run design show --set=rod.coils=3 --json
if [ "$rc" -eq 0 ] && cmp -s "$TMP/out" "$TMP/spaced.json" && grep -q '"coils": 3' "$TMP/out"; then
    ok "--set=KEY=VALUE is --set KEY=VALUE (docs/cli.md, Conventions)"
else bad "--set=KEY=VALUE differs from --set KEY=VALUE (rc $rc)"; fi

# 3. The checker catches drift: copies of the docs, each with one drift.
mkdir -p "$TMP/root/docs" "$TMP/root/scripts"
cp "$SRC/README.md" "$TMP/root/"
cp "$SRC"/docs/*.md "$TMP/root/docs/"
for d in src designs tests scripts include examples python; do
    [ -e "$SRC/$d" ] && ln -s "$SRC/$d" "$TMP/root/$d"
done
drift() { # what file sed-expression expected-text
    local what=$1 file=$2 expr=$3 want=$4
    cp "$SRC/$file" "$TMP/root/$file"
    sed -i "$expr" "$TMP/root/$file"
    if cmp -s "$SRC/$file" "$TMP/root/$file"; then
        bad "$what: the drift was not put in (the docs changed?)"
    elif out=$(python3 "$DOCS" --check --sw "$SW" --root "$TMP/root" --cache "$TMP/cache.json" 2>&1); then
        bad "$what: docs.py --check passed"
    elif ! grep -qF -- "$want" <<<"$out"; then
        bad "$what: docs.py --check did not say '$want'"
        echo "$out" | head -10 | sed 's/^/    /'
    else
        ok "$what: docs.py --check fails, naming it"
    fi
    cp "$SRC/$file" "$TMP/root/$file"
}
drift "a design key left out of docs/cli.md" docs/cli.md '/^| `motor.screw_count` |/d' '+| `motor.screw_count` |'
drift "eval --mass left out of README's command table" README.md \
    '/^| `sidewind eval/s/ `--mass[^`]*`//' '+| `sidewind eval'
drift "an option left out of docs/cli.md's eval section" docs/cli.md \
    's/--yaw\b/--yawx/g' 'lists --yaw, its section (eval) does not'
drift "a terrain key left out of docs/cli.md's table" docs/cli.md \
    '/^| `wall_friction_deg` |/d' 'terrain key `wall_friction_deg`'
drift "a path that does not exist" docs/model.md \
    '1a See `src/model/no_such_file.c`.' 'names src/model/no_such_file.c, which does not exist'
drift "a source file left out of docs/architecture.md's map" docs/architecture.md \
    's/`names.c` the parts/the parts/' 'src/parts/names.c is not in the map of src/parts/'
drift "a file in the map that does not exist" docs/architecture.md \
    's/^| version.c |/| version.c, versions.c |/' 'src/base/ names versions.c, which does not exist'
drift "a stale line in the README's design show transcript" README.md \
    's/^  coils: 2  /  coils: 3  /' 'the transcript of `sidewind design show` differs'
drift "a stale error message in the README's transcript" README.md \
    's/^\(sidewind: anchor.slope_deg = 95 is out of\) range/\1 the range/' 'the transcript of `sidewind eval --slope 95` differs'
drift "a stale default in docs/parts.md's key table" docs/parts.md \
    's/^| `printer.nozzle_mm` | 0.4 |/| `printer.nozzle_mm` | 0.5 |/' 'printer.nozzle_mm: the table says 0.5, the library 0.4'
drift "a stale value in the README's terrain table" README.md \
    's/| 1.8, 13.8 |$/| 1.8, 13.9 |/' 'C, gamma0_deg: the table says 13.9, the library 13.8'
drift "a link to a heading that was renamed" docs/validate.md \
    's/^## Against measurements/## Against the measurements/' 'the link (validate.md#against-measurements---experiments-file) names no heading'
drift "an eval JSON key left out of docs/cli.md" docs/cli.md \
    '/^| `power_W` |/d' "eval's JSON key \`power_W\` is not in its table"

finish
