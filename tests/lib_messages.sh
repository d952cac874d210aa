#!/usr/bin/env bash
# Library messages never name CLI options (issue 17; STYLE.md: the library
# is called from C, Python and the CLI, and only the CLI has options).
#   tests/lib_messages.sh SRC_DIR
# Every C statement of the library (SRC_DIR minus cli/) that names an error
# status (SW_ERR_...) is taken whole, comments stripped, and each of its
# string literals must not hold an option such as --db or '--resume'.  The
# check checks itself first: a copy of a statement with an option must fail.
set -euo pipefail
src=${1:?usage: lib_messages.sh SRC_DIR}
python3 - "$src" <<'PY'
import os, re, sys

OPT = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]+")
STR = re.compile(r'"(?:[^"\\\n]|\\.)*"')

def strip_comments(text):
    out, i, n = [], 0, len(text)
    while i < n:
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(" " + "\n" * text.count("\n", i, j))  # line numbers kept
            i = j
        elif text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text[i] in "\"'":
            q, j = text[i], i + 1
            while j < n and text[j] != q:
                j += 2 if text[j] == "\\" else 1
            out.append(text[i:j + 1])
            i = j + 1
        else:
            out.append(text[i])
            i += 1
    return "".join(out)

def offenders(text):
    """(line, option) of every option in a string of a statement naming SW_ERR_."""
    code = strip_comments(text)
    # the statement's bounds are found where string contents are masked
    # (a message may hold ';', '{' or '}')
    masked = STR.sub(lambda m: '"' + "x" * (len(m.group()) - 2) + '"', code)
    found = []
    for m in re.finditer(r"\bSW_ERR_[A-Z]+\b", masked):
        start = max(masked.rfind(c, 0, m.start()) for c in ";{}") + 1
        end = masked.find(";", m.end())
        stmt = code[start:end if end >= 0 else len(code)]
        for s in STR.findall(stmt):
            for o in OPT.findall(s):
                found.append((code.count("\n", 0, m.start()) + 1, o))
    return sorted(set(found))

# the check of the check: the message issue 17 found, and a harmless one
bad = 'return sw__seterr(SW_ERR_INVALID, "%s exists; {resume} it " "(--resume) or give another database (--db)", p);'
good = '/* --db */ return sw__seterr(SW_ERR_INVALID, "%s exists: resume it, or give another database", p);'
assert [o for _, o in offenders(bad)] == ["--db", "--resume"], offenders(bad)
assert offenders(good) == [], offenders(good)

root, fails, files = sys.argv[1], 0, 0
for d, _, names in os.walk(root):
    if os.path.relpath(d, root).split(os.sep)[0] == "cli":
        continue
    for f in sorted(names):
        if not f.endswith((".c", ".cpp", ".h")):
            continue
        files += 1
        p = os.path.join(d, f)
        for line, o in offenders(open(p, encoding="utf-8").read()):
            print(f"FAIL - {os.path.relpath(p, root)}:{line}: a library message names the CLI option {o}")
            fails += 1
print(f"{'ok  ' if not fails else 'FAIL'} - {files} library files, {fails} messages naming a CLI option")
sys.exit(1 if fails else 0)
PY
