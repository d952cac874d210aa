#!/usr/bin/env python3
"""Docs that cannot drift: regenerate the generated parts of README.md and
docs/cli.md from the sidewind binary, and check what cannot be generated.

A file of its own because the tables it writes come from the binary (the
library's key table through `sidewind design keys --markdown`, the command
list through `sidewind --help` and each command's --help), so that the docs
follow the code instead of a copy of it; tests/docs_sync.sh runs `--check`.

Generated blocks sit between marker comments, the text in between is
replaced:
    <!-- generated: NAME (scripts/docs.py) -->
    ...
    <!-- end generated -->
  design keys  docs/cli.md: `sidewind design keys --markdown`
  commands     README.md: one row per command of `sidewind --help`, its
               options from `sidewind COMMAND --help`

Checks (reported, fixed by hand):
  - every option a command's --help names appears in docs/cli.md's section
    for that command (its `## sidewind COMMAND` heading, or its
    "- `sidewind COMMAND" bullet);
  - every key `sidewind terrain show` prints for a preset is in the terrain
    key tables of docs/cli.md and README.md, and every key those tables name
    is one the terrain reader knows (no "unknown key");
  - every repository path named in README.md and docs/*.md (src/...,
    designs/..., tests/..., scripts/..., include/..., examples/...,
    python/..., docs/...) exists;
  - docs/architecture.md's map of src/ names files that exist, and every
    .c file of each folder;
  - docs/cli.md's table of `eval --json` keys is the binary's set of keys;
  - every relative link reaches a file that exists and, with #anchor, one
    of its headings (GitHub's anchors);
  - the numbers in the docs' tables of key defaults (a `default` or a
    `glass-beads-1mm` column) are the library's, to the digits shown;
  - the transcripts of `design show` and `terrain list|show` in README.md
    and docs/cli.md are what the binary prints, and so are those of input
    errors (`; echo "exit $?"` ending in exit 2).

usage: scripts/docs.py [--check] [--sw BINARY] [--root DIR] [--cache FILE]
  BINARY defaults to $SW, else ./build/sidewind (scripts/build.sh's), else
  `sidewind` on PATH.  Without --check the
  blocks are rewritten in place; with --check nothing is written, a unified
  diff is printed for each block that differs.  Exit 0 when the docs agree
  with the binary, 1 when they do not, 2 for a usage error.  --cache FILE:
  the binary's outputs are read from FILE if it exists, else written to it
  (for several checks against one binary).
"""
import argparse
import difflib
import json
import os
import re
import subprocess
import sys
import tempfile

MARK_END = "<!-- end generated -->"

# The page of a command in the README's table (a command not named here
# links to its section of docs/cli.md).
PAGES = {
    "optimize": "docs/optimize.md",
    "holes": "docs/holes.md",
    "export": "docs/parts.md",
    "report": "docs/report.md",
    "study": "docs/study.md",
    "terrain calibrate": "docs/mpm.md",
    "terrain fit": "docs/experiments.md",
    "validate": "docs/validate.md",
}

# Options every command has; the docs name them once, in Help and version.
COMMON_OPTIONS = {"-h", "--help"}


# The binary's outputs by argument list: each is asked once, and --cache
# FILE keeps them between runs (tests/docs_sync.sh checks several copies of
# the docs against one binary).
RUNS = {}


def run(sw, *args):
    key = "\0".join(args)
    if key not in RUNS:
        p = subprocess.run([sw, *args], capture_output=True, text=True)
        RUNS[key] = [p.returncode, p.stdout, p.stderr]
    return tuple(RUNS[key])


def marker(name):
    return "<!-- generated: %s (scripts/docs.py) -->" % name


# ---- parsing the binary's help ----------------------------------------------

def is_arg_word(w):
    """A usage word that is an argument, not a command word or description:
    DESIGN, [DESIGN], -o, KEY=START:STOP:STEP, DESIGN..., NAME|FILE."""
    return w[0] in "[-<" or w[0].isupper() or w[0].isdigit() or "=" in w


def parse_commands(top_help):
    """(command words, usage args, description) for each line of the top
    help's command list: a line indented by two spaces, after "commands:".
    The usage ends at a gap of two spaces or, without one, at the first
    lowercase word after an argument."""
    out = []
    in_list = False
    for line in top_help.splitlines():
        if re.match(r"^[A-Za-z].*:\s*$", line):
            in_list = line.lower().startswith(("commands", "subcommands"))
            continue
        if not in_list or not line.startswith("  ") or not line.strip():
            if in_list and line.strip() == "":
                continue
            if not line.startswith("  "):
                in_list = False
            continue
        body = line.strip()
        m = re.match(r"^(\S(?:.*?\S)?)\s{2,}(\S.*)$", body)
        usage, desc = (m.group(1), m.group(2)) if m else (body, "")
        words = usage.split()
        cmd = []
        i = 0
        while i < len(words) and not is_arg_word(words[i]):
            cmd.append(words[i])
            i += 1
        if not m:
            j = i
            while j < len(words) and is_arg_word(words[j]):
                j += 1
            desc = " ".join(words[j:])
            words = words[:j]
        args = words[i:]
        if cmd:
            out.append((cmd, args, desc))
    return out


def expand(cmd):
    """`terrain list|show` -> [["terrain", "list"], ["terrain", "show"]]."""
    res = [[]]
    for w in cmd:
        res = [r + [alt] for r in res for alt in w.split("|")]
    return res


OPT_RE = re.compile(r"(?<![\w\-/`'])(--[a-z][a-z0-9\-]*[a-z0-9]|-[a-zA-Z])(?![\w\-])")
META_RE = re.compile(r"^ ([A-Z][A-Za-z0-9_=:.,|/\[\]]*|[a-z0-9]+(?:[|,][a-z0-9]+)+|[a-z0-9]+(?=\]))(?=[\s,)\]]|$)")
CMD_WORD = re.compile(r"^[a-z][a-z\-]*$")


def clean_meta(m):
    """`KEY=VALUE]...` -> `KEY=VALUE`, `XxY[xZ]]` -> `XxY[xZ]`, `F,` -> `F`."""
    m = m.rstrip(",")
    while True:
        if m.endswith("...") and m[:-3].endswith("]"):
            m = m[:-3]
        elif m.endswith("]") and m.count("]") > m.count("["):
            m = m[:-1]
        else:
            return m


def other_command(prefix, words):
    """True when the line before an option names a command other than words
    (`sidewind study export DB --csv` in study's help, `mpirun -n`)."""
    hits = list(re.finditer(r"\b(sidewind|mpirun)\b", prefix))
    if not hits:
        return False
    last = hits[-1]
    if last.group(1) == "mpirun":
        return True
    named = []
    for w in prefix[last.end():].split():
        w = w.strip("()`'\",;:")
        if not CMD_WORD.match(w):
            break
        named.append(w)
    return named != list(words)


def help_options(text, words):
    """The options the --help text of command `words` names, in order:
    {option: [metavariable, alias]} (`--terrain` -> ["T", ""], `-o` -> ["DIR",
    "--output"]); -h/--help and options of other commands named in the text
    left out."""
    seen = {}
    for line in text.splitlines():
        alias = re.match(r"^\s+(-[a-zA-Z]), (--[a-z][a-z0-9\-]*)", line)
        for m in OPT_RE.finditer(line):
            opt = m.group(1)
            if opt in COMMON_OPTIONS or other_command(line[: m.start()], words):
                continue
            if alias and opt == alias.group(2):
                continue
            meta = META_RE.match(line[m.end():])
            meta = clean_meta(meta.group(1)) if meta else ""
            if opt not in seen:
                seen[opt] = [meta, ""]
            elif meta and not seen[opt][0]:
                seen[opt][0] = meta
            if alias and opt == alias.group(1):
                seen[opt][1] = alias.group(2)
                if not meta:
                    m2 = META_RE.match(line[alias.end():])
                    seen[opt][0] = seen[opt][0] or (clean_meta(m2.group(1)) if m2 else "")
    return seen


def command_help(sw, words):
    rc, out, err = run(sw, *words, "--help")
    return out if rc == 0 else out + err


# ---- generated blocks ---------------------------------------------------------

def md_code(s):
    return "`" + s.replace("|", "\\|") + "`"


def gen_commands(sw):
    rc, top, err = run(sw, "--help")
    if rc != 0:
        raise SystemExit("docs.py: %s --help failed: %s" % (sw, err.strip()))
    rows = ["| command | does | options |", "|---|---|---|"]
    for cmd, args, desc in parse_commands(top):
        opts = {}
        for words in expand(cmd):
            for o, (meta, alias) in help_options(command_help(sw, words), words).items():
                if o not in opts:
                    opts[o] = [meta, alias]
                elif meta and not opts[o][0]:
                    opts[o][0] = meta
        name = " ".join(cmd)
        page = PAGES.get(name) or PAGES.get(cmd[0])
        usage = md_code("sidewind " + " ".join(cmd + args))
        does = desc.replace("|", "\\|")
        if page:
            does += " ([%s](%s))" % (page, page)
        cells = " ".join(md_code(o + (", " + al if al else "") + (" " + m if m else ""))
                         for o, (m, al) in opts.items())
        rows.append("| %s | %s | %s |" % (usage, does, cells))
    rows.append("| `sidewind --help`, `sidewind COMMAND --help`, `sidewind --version` | help, version | |")
    return "\n".join(rows) + "\n"


def gen_design_keys(sw):
    rc, out, err = run(sw, "design", "keys", "--markdown")
    if rc != 0 or not out.startswith("|"):
        raise SystemExit("docs.py: %s design keys --markdown failed: %s" % (sw, err.strip()))
    return out


BLOCKS = [
    ("README.md", "commands", gen_commands),
    ("docs/cli.md", "design keys", gen_design_keys),
]


def replace_block(text, name, body, path):
    start = marker(name)
    i = text.find(start)
    if i < 0:
        raise SystemExit("docs.py: %s has no marker %s" % (path, start))
    j = text.find(MARK_END, i)
    if j < 0:
        raise SystemExit("docs.py: %s: %s has no %s" % (path, start, MARK_END))
    head = text[: i + len(start)] + "\n"
    return head + body + text[j:]


# ---- checks -------------------------------------------------------------------

def cli_sections(cli_md):
    """docs/cli.md's text for a command: {"eval": text, "terrain calibrate":
    text, ...}, from `## sidewind ...` headings and "- `sidewind ..." bullets."""
    sec = {}
    parts = re.split(r"^(## .*)$", cli_md, flags=re.M)
    for k in range(1, len(parts), 2):
        head, body = parts[k], parts[k + 1]
        m = re.match(r"## sidewind ([a-z][a-z |\-]*)", head)
        if m:
            words = [w for w in m.group(1).split() if w != "|"]
            if len(words) >= 2 and words[1] in ("list",) and "show" in words:
                for sub in ("list", "show"):
                    sec.setdefault(words[0] + " " + sub, "")
                    sec[words[0] + " " + sub] += body
            else:
                sec.setdefault(" ".join(words), "")
                sec[" ".join(words)] += body
        for b in re.split(r"^- ", body, flags=re.M)[1:]:
            for mb in re.finditer(r"`sidewind ([a-z][a-z \-]*?)(?: [A-Z\[`-]|`)", b):
                key = mb.group(1).strip()
                sec.setdefault(key, "")
                sec[key] += b
    return sec


def section_for(sec, words):
    """The longest documented command that is a prefix of words."""
    for n in range(len(words), 0, -1):
        key = " ".join(words[:n])
        if key in sec:
            return key, sec[key]
    return None, ""


def check_options(sw, root):
    problems = []
    with open(os.path.join(root, "docs/cli.md"), encoding="utf-8") as f:
        sec = cli_sections(f.read())
    rc, top, _ = run(sw, "--help")
    for cmd, _args, _desc in parse_commands(top):
        for words in expand(cmd):
            name = " ".join(words)
            key, text = section_for(sec, words)
            if key is None:
                problems.append("docs/cli.md: no section for `sidewind %s`" % name)
                continue
            for opt, (_meta, alias) in help_options(command_help(sw, words), words).items():
                names = [opt] + ([alias] if alias else [])
                if not any(re.search(r"(?<![\w\-])%s(?![\w\-])" % re.escape(o), text) for o in names):
                    problems.append("docs/cli.md: `sidewind %s --help` lists %s, its section (%s) does not"
                                    % (name, opt, key))
    return problems


def terrain_doc_keys(text, start_pat):
    """Backticked keys of the first table after a line matching start_pat."""
    m = re.search(start_pat, text, flags=re.M)
    if not m:
        return None
    keys = []
    started = False
    for line in text[m.end():].splitlines():
        if line.startswith("|"):
            started = True
            first = line.split("|")[1]
            keys += re.findall(r"`([A-Za-z_0-9]+):?`", first)
        elif started:
            break
    return keys


def check_terrain_keys(sw, root):
    problems = []
    rc, lst, _ = run(sw, "terrain", "list")
    printed = set()
    for line in lst.splitlines():
        if not line.strip():
            continue
        _, out, _ = run(sw, "terrain", "show", line.split()[0])
        for l in out.splitlines():
            m = re.match(r"^([A-Za-z_0-9]+):", l)
            if m:
                printed.add(m.group(1))
    docs = {
        "docs/cli.md": r"^## Terrain keys",
        "README.md": r"^\*\*Terrain files\*\*",
    }
    named = set()
    for path, pat in docs.items():
        with open(os.path.join(root, path), encoding="utf-8") as f:
            keys = terrain_doc_keys(f.read(), pat)
        if keys is None:
            problems.append("%s: no terrain key table" % path)
            continue
        named |= set(keys)
        for k in sorted(printed - set(keys)):
            problems.append("%s: terrain key `%s` (printed by terrain show) is not in its terrain key table"
                            % (path, k))
    with tempfile.TemporaryDirectory() as tmp:
        f = os.path.join(tmp, "t.yaml")
        for k in sorted(named - printed):
            tag = "terrain-file-with\0" + k
            if tag not in RUNS:
                with open(f, "w") as fh:
                    fh.write('%s: "@@"\n' % k)
                RUNS[tag] = list(run(sw, "terrain", "show", f))
                del RUNS["\0".join(("terrain", "show", f))]
            _, out, err = RUNS[tag]
            if "unknown key" in err:
                problems.append("docs: terrain key `%s` is unknown to the terrain reader: %s" % (k, err.strip()))
    return problems


PATH_RE = re.compile(r"(?<![\w./\-])((?:src|designs|tests|scripts|include|examples|python|docs)/[A-Za-z0-9_.+/\-]*[A-Za-z0-9_/])")


def check_paths(root):
    problems = []
    files = ["README.md"] + sorted("docs/" + f for f in os.listdir(os.path.join(root, "docs")) if f.endswith(".md"))
    for path in files:
        with open(os.path.join(root, path), encoding="utf-8") as fh:
            for n, line in enumerate(fh, 1):
                for m in PATH_RE.finditer(line):
                    p = m.group(1).rstrip("/.")
                    if re.search(r"[*<>]", line[m.start():m.end() + 1]):
                        continue
                    base = root if not path.startswith("docs/") or os.path.exists(os.path.join(root, p)) \
                        else os.path.join(root, "docs")
                    if not os.path.exists(os.path.join(base, p)):
                        problems.append("%s:%d: names %s, which does not exist" % (path, n, p))
    return problems


SRC_NAME_RE = re.compile(r"(?<![\w/.*])([A-Za-z0-9_*]+(?:/[A-Za-z0-9_*]+)*\.(?:c|h|cpp))\b")


def check_architecture(root):
    """docs/architecture.md's map: under each `### src/FOLDER/` heading,
    every file it names exists (in the folder, or sidewind/X.h under
    include/), and every .c/.cpp file of the folder is named (`cmd_*.c`
    names a pattern)."""
    import fnmatch
    problems = []
    path = "docs/architecture.md"
    with open(os.path.join(root, path), encoding="utf-8") as fh:
        parts = re.split(r"^(#{2,3} .*)$", fh.read(), flags=re.M)
    for k in range(1, len(parts), 2):
        m = re.match(r"^### (src/[a-z_/]+/)", parts[k])
        if not m:
            continue
        folder = m.group(1)
        names = set(SRC_NAME_RE.findall(parts[k + 1]))
        for n in sorted(names):
            if "*" in n:
                continue
            if not any(os.path.exists(os.path.join(root, d, n)) for d in (folder, "include", "")):
                problems.append("%s: %s names %s, which does not exist" % (path, folder, n))
        for dp, _dn, fn in os.walk(os.path.join(root, folder)):
            for f in fn:
                rel = os.path.relpath(os.path.join(dp, f), os.path.join(root, folder))
                if f.endswith((".c", ".cpp")) and not any(fnmatch.fnmatch(rel, n) for n in names):
                    problems.append("%s: %s%s is not in the map of %s" % (path, folder, rel, folder))
    return problems


# Transcripts checked against the binary: commands whose output involves no
# solve (a solve's last digits, e.g. its residual, may differ between builds).
EXACT_COMMANDS = (("design", "show"), ("design", "keys"), ("terrain", "list"), ("terrain", "show"))


def check_transcripts(sw, root):
    """Every `$ ./build/sidewind ARGS` transcript in README.md and
    docs/cli.md of a command in EXACT_COMMANDS (no pipe or redirection)
    shows what the binary prints, up to the block's end or the next `$`."""
    problems = []
    for path in ("README.md", "docs/cli.md"):
        with open(os.path.join(root, path), encoding="utf-8") as fh:
            lines = fh.read().split("\n")
        i = 0
        while i < len(lines):
            m = re.match(r"^\$ \./build/sidewind (.*?)(; echo \"exit \$\?\")?$", lines[i])
            if not m or re.search(r"[;|<>&]", m.group(1)):
                i += 1
                continue
            args = m.group(1).split()
            j = i + 1
            while j < len(lines) and not lines[j].startswith(("```", "$ ")):
                j += 1
            if m.group(2) and j > i + 1 and lines[j - 1] == "exit 2":
                # an input error: refused before any solve; stderr, then the exit
                # code (files the command names must be in the repository)
                if not all(a.startswith("-") or re.match(r"^[\d.]+$", a) or os.path.exists(os.path.join(root, a))
                           for a in args[1:]):
                    i = j
                    continue
                tag = "in-root\0" + "\0".join(args)
                if tag not in RUNS:
                    p = subprocess.run([os.path.abspath(sw) if os.sep in sw else sw, *args], capture_output=True,
                                       text=True, cwd=root)
                    RUNS[tag] = [p.returncode, p.stdout, p.stderr]
                rc, out, err = RUNS[tag]
                got = (out + err).rstrip("\n").split("\n") + ["exit %d" % rc]
                d = list(difflib.unified_diff(lines[i + 1:j], got, "%s:%d" % (path, i + 1), "sidewind", lineterm=""))
                if d:
                    problems.append("%s:%d: the transcript of `sidewind %s` differs from the binary's output:\n%s"
                                    % (path, i + 1, " ".join(args), "\n".join(d[:40])))
            elif tuple(args[:2]) in EXACT_COMMANDS:
                rc, out, err = run(sw, *args)
                got = out.rstrip("\n").split("\n")
                d = list(difflib.unified_diff(lines[i + 1:j], got, "%s:%d" % (path, i + 1), "sidewind", lineterm=""))
                if rc != 0 or d:
                    problems.append("%s:%d: the transcript of `sidewind %s` differs from the binary's output:\n%s"
                                    % (path, i + 1, " ".join(args), "\n".join(d[:40]) or err.strip()))
            i = j
    return problems


NUM_RE = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e-?\d+)?(?![\w.])")


def same_number(doc, actual):
    """doc (a number as the docs print it, maybe rounded) is actual rounded
    to doc's last digit."""
    m = re.match(r"^-?(\d+)(?:\.(\d+))?(?:e(-?\d+))?$", doc)
    ulp = 10.0 ** (-(len(m.group(2) or "")) + int(m.group(3) or 0))
    return abs(float(doc) - actual) <= 0.5 * ulp * (1 + 1e-9)


def library_defaults(sw):
    """{key: [numbers]}: the embedded design's numbers (design keys) and
    glass-beads-1mm's (terrain show), in file units."""
    vals = {}
    _, out, _ = run(sw, "design", "keys")
    for line in out.splitlines():
        m = re.match(r"^(\S+)\s+(\S+)\s+(-|[\[(][^\])]*[\])])\s+(\[[^\]]*\]|\S+)\s", line)
        if m and m.group(2) != "string":
            vals[("design", m.group(1))] = [float(x) for x in NUM_RE.findall(m.group(4))]
    _, out, _ = run(sw, "terrain", "show", "glass-beads-1mm")
    for line in out.splitlines():
        m = re.match(r"^([A-Za-z_0-9]+):\s*(-?[\d.e+-]+)\s*(#.*)?$", line)
        if m:
            vals[("terrain", m.group(1))] = [float(m.group(2))]
    return vals


def check_key_defaults(sw, root):
    """Tables of keys with a `default` column (design keys) or a
    `glass-beads-1mm` column (terrain keys), outside the generated blocks:
    the numbers a row gives, key by key in order, are the library's
    values (to the digits shown).  A row with fewer numbers than its keys
    have (prose, "absent") is left alone."""
    vals = library_defaults(sw)
    problems, checked = [], []
    files = ["README.md"] + sorted("docs/" + f for f in os.listdir(os.path.join(root, "docs"))
                                   if f.endswith(".md") and f not in ("report.md", "python.md"))
    for path in files:
        with open(os.path.join(root, path), encoding="utf-8") as fh:
            text = re.sub(r"<!-- generated: .*?<!-- end generated -->", "", fh.read(), flags=re.S)
        col, kind = None, None
        for n, line in enumerate(text.splitlines(), 1):
            if not line.startswith("|"):
                col = None
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if col is None:
                if cells and cells[0] in ("key", "keys"):
                    for i, c in enumerate(cells):
                        if c == "default":
                            col, kind = i, "design"
                        elif c == "glass-beads-1mm":
                            col, kind = i, "terrain"
                if col is None:
                    col = -1
                continue
            if col < 0 or col >= len(cells) or set(cells[0]) <= set("-: "):
                continue
            keys, section = [], ""
            for k in re.findall(r"`([A-Za-z_0-9.]+):?`", cells[0]):
                if "." in k:
                    section = k.split(".")[0] + "."
                elif kind == "design" and ("design", section + k) in vals:
                    k = section + k
                keys.append(k)
            # a design row names design keys only (a study file's `name` is not
            # one); a terrain row's keys without a number (K0 absent) add none
            if kind == "design" and any(("design", k) not in vals for k in keys):
                continue
            want = [v for k in keys for v in vals.get((kind, k), [])]
            if not want:
                continue
            checked.append(n)
            got = NUM_RE.findall(cells[col].replace("\u2212", "-"))
            if len(got) < len(want):
                continue
            for g, w in zip(got, want):
                if not same_number(g, w):
                    problems.append("%s:%d: %s: the table says %s, the library %.10g (%s)"
                                    % (path, n, ", ".join(keys), g, w, cells[col]))
                    break
    if len(checked) < 10:  # the docs hold ~20 such rows; fewer means the parser lost them
        problems.append("docs: only %d table rows of key defaults found to check" % len(checked))
    return problems


def heading_anchors(path):
    """The anchors GitHub gives the headings of a Markdown file: lower case,
    every character but letters, digits, '_', '-' and spaces dropped,
    spaces made '-', a repeated anchor numbered -1, -2, ..."""
    out, seen, in_code = set(), {}, False
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if line.startswith("```"):
                in_code = not in_code
            m = None if in_code else re.match(r"^#{1,6} (.*)$", line)
            if not m:
                continue
            a = re.sub(r"[^\w\- ]", "", m.group(1).strip().lower()).replace(" ", "-")
            if a in seen:
                seen[a] += 1
                out.add("%s-%d" % (a, seen[a]))
            else:
                seen[a] = 0
                out.add(a)
    return out


def check_links(root):
    """Every relative link of README.md and docs/*.md, `[text](FILE#anchor)`
    or `(#anchor)`, reaches a file that exists and a heading it has."""
    problems = []
    files = ["README.md"] + sorted("docs/" + f for f in os.listdir(os.path.join(root, "docs")) if f.endswith(".md"))
    anchors = {}
    for path in files:
        with open(os.path.join(root, path), encoding="utf-8") as fh:
            text = re.sub(r"```.*?```", "", fh.read(), flags=re.S)
        for m in re.finditer(r"\]\(([^)\s]+)\)", text):
            link = m.group(1)
            if re.match(r"^[a-z]+:", link):
                continue
            file, _, anchor = link.partition("#")
            target = os.path.normpath(os.path.join(root, os.path.dirname(path), file)) if file \
                else os.path.join(root, path)
            if not os.path.exists(target):
                problems.append("%s: the link (%s) names a file that does not exist" % (path, link))
            elif anchor and target.endswith(".md"):
                if target not in anchors:
                    anchors[target] = heading_anchors(target)
                if anchor not in anchors[target]:
                    problems.append("%s: the link (%s) names no heading of %s"
                                    % (path, link, os.path.relpath(target, root)))
    return problems


def check_eval_fields(sw, root):
    """docs/cli.md's table of `eval --json` keys (in its `## sidewind eval`
    section) names every key the binary's JSON has, and no other."""
    _, out, err = run(sw, "eval", "--json")
    try:
        have = set(json.loads(out))
    except ValueError:
        return ["docs: sidewind eval --json gave no JSON: %s" % err.strip()]
    with open(os.path.join(root, "docs/cli.md"), encoding="utf-8") as fh:
        text = fh.read()
    m = re.search(r"^## sidewind eval\n(.*?)^## ", text, flags=re.S | re.M)
    named, started = set(), False
    for line in (m.group(1) if m else "").splitlines():
        if line.startswith("| key | meaning |"):
            started = True
        elif started and line.startswith("|"):
            named |= set(re.findall(r"`([A-Za-z_0-9]+)`", line.split("|")[1]))
        elif started and named:
            break
    problems = ["docs/cli.md: eval's JSON key `%s` is not in its table of keys" % k for k in sorted(have - named)]
    problems += ["docs/cli.md: the eval key table names `%s`, which eval --json does not print" % k
                 for k in sorted(named - have)]
    return problems


def main():
    ap = argparse.ArgumentParser(description="regenerate or check the generated docs")
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 and print a diff if they differ")
    ap.add_argument("--sw", default=os.environ.get("SW"), help="the sidewind binary")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("--cache", help="keep the binary's outputs in this JSON file")
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    if not a.sw:
        built = os.path.join(root, "build", "sidewind")
        a.sw = built if os.access(built, os.X_OK) else "sidewind"
    if a.cache and os.path.exists(a.cache):
        with open(a.cache, encoding="utf-8") as f:
            RUNS.update(json.load(f))
    bad = 0
    for path, name, gen in BLOCKS:
        full = os.path.join(root, path)
        with open(full, encoding="utf-8") as f:
            old = f.read()
        if marker(name) not in old:
            bad = 1
            print("%s: no generated block '%s' (its marker %s is missing)" % (path, name, marker(name)))
            continue
        new = replace_block(old, name, gen(a.sw), path)
        if new == old:
            continue
        if a.check:
            bad = 1
            print("%s: the generated block '%s' differs from the binary's (run scripts/docs.py):" % (path, name))
            sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), new.splitlines(True),
                                                       "a/" + path, "b/" + path))
        else:
            with open(full, "w", encoding="utf-8") as f:
                f.write(new)
            print("docs.py: rewrote '%s' in %s" % (name, path))
    problems = check_options(a.sw, root) + check_terrain_keys(a.sw, root) + check_paths(root) \
        + check_architecture(root) + check_transcripts(a.sw, root) + check_key_defaults(a.sw, root) \
        + check_links(root) + check_eval_fields(a.sw, root)
    if a.cache and not os.path.exists(a.cache):
        with open(a.cache, "w", encoding="utf-8") as f:
            json.dump(RUNS, f)
    for p in problems:
        print(p)
    if problems:
        bad = 1
    return bad


if __name__ == "__main__":
    sys.exit(main())
