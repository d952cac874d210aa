#!/usr/bin/env bash
# The subsystems depend on each other one way (docs/architecture.md):
#   base <- model <- {parts, mpm}; parts <- optimize <- {study, report} <- cli
#   tests/layering.sh SRC_DIR
# Every #include "folder/..." of a file under SRC_DIR/<folder>/ must name its
# own folder or one it may depend on; the CLI includes only public headers
# (sidewind/...) and its own.  A file outside any folder fails too.
set -euo pipefail
src=${1:?usage: layering.sh SRC_DIR}
declare -A may=(
    [base]="base"
    [model]="base model"
    [optimize]="base model parts optimize"
    [parts]="base model parts"
    [mpm]="base model mpm"
    [study]="base model optimize parts mpm study"
    [report]="base model optimize parts mpm study report"
    [cli]="cli"
)
bad=0 n=0
while IFS= read -r f; do
    rel=${f#"$src"/}
    folder=${rel%%/*}
    if [ "$folder" = "$rel" ] || [ -z "${may[$folder]+x}" ]; then
        echo "FAIL - $rel: not in a subsystem folder"
        bad=$((bad + 1))
        continue
    fi
    while IFS= read -r inc; do
        n=$((n + 1))
        to=${inc%%/*}
        [ "$to" = sidewind ] && continue
        case " ${may[$folder]} " in
            *" $to "*) ;;
            *) echo "FAIL - $rel includes \"$inc\": $folder may not depend on $to"; bad=$((bad + 1)) ;;
        esac
    done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f")
done < <(find "$src" -type f \( -name '*.c' -o -name '*.h' -o -name '*.cpp' \) | sort)
if [ "$bad" -eq 0 ]; then echo "ok   - $n includes under $src, every one downwards or within its folder"; fi
[ "$bad" -eq 0 ]
