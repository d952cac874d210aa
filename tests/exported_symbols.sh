#!/usr/bin/env bash
# The shared library exports the public API and nothing else (issue 13):
#   tests/exported_symbols.sh LIBSIDEWIND.so INCLUDE_DIR
# The list of defined dynamic symbols (nm -D) must equal the list of sw_
# functions and objects the public headers declare (read from the
# preprocessed umbrella header, so that macros and comments do not count).
# Independent of the version script that makes the list: a symbol the script
# lets through without a declaration, or a declared function the library
# does not define (or hides), fails.
set -euo pipefail
lib=${1:?usage: exported_symbols.sh LIB INCLUDE_DIR}
inc=${2:?usage: exported_symbols.sh LIB INCLUDE_DIR}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
nm -D --defined-only "$lib" | awk '{print $NF}' | sed 's/@.*//' | sort -u >"$tmp/exported"
# declarations: a name sw_... followed by ( or [ (functions, arrays) or by
# ; after "extern" (other objects); typedef'd function types are (*name)
gcc -E -P -I"$inc" -x c "$inc/sidewind/sidewind.h" >"$tmp/pp"
{
    grep -oE '\bsw_[A-Za-z0-9_]+[[:space:]]*[(\[]' "$tmp/pp" | sed -E 's/[[:space:]]*[(\[]$//'
    grep -E '^[[:space:]]*extern[^(]*\bsw_[A-Za-z0-9_]+[[:space:]]*;' "$tmp/pp" | grep -oE '\bsw_[A-Za-z0-9_]+[[:space:]]*;' | sed -E 's/[[:space:]]*;$//'  || true
} | sort -u >"$tmp/all"
# static inline functions of the headers (the quantities table) are the
# caller's code, not the library's: not exported
grep -oE 'static inline [^(]*\bsw_[A-Za-z0-9_]+[[:space:]]*\(' "$tmp/pp" | grep -oE 'sw_[A-Za-z0-9_]+' | sort -u >"$tmp/inline" || true
comm -23 "$tmp/all" "$tmp/inline" >"$tmp/declared"
n_exp=$(wc -l <"$tmp/exported")
n_dec=$(wc -l <"$tmp/declared")
extra=$(comm -23 "$tmp/exported" "$tmp/declared")
missing=$(comm -13 "$tmp/exported" "$tmp/declared")
rc=0
if [ -n "$extra" ]; then
    echo "FAIL - exported but not declared in include/sidewind/ ($(echo "$extra" | wc -l)):"
    echo "$extra" | head -40 | sed 's/^/    /'
    rc=1
fi
if [ -n "$missing" ]; then
    echo "FAIL - declared in include/sidewind/ but not exported ($(echo "$missing" | wc -l)):"
    echo "$missing" | head -40 | sed 's/^/    /'
    rc=1
fi
[ "$rc" -eq 0 ] && echo "ok   - $n_exp exported symbols = $n_dec declared in the public headers"
exit "$rc"
