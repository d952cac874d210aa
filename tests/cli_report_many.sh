#!/usr/bin/env bash
# `sidewind report` with eight candidates (issue 17), checked where it matters: in the page
# headless Chromium lays out.  A script in a copy of the page records every SVG text
# element's laid-out box: no label overlaps another (the plot markers, glyphs at data points
# that may coincide by nature, are left out of that comparison) and every text lies inside
# its SVG's viewBox (nothing cut off); the legends (HTML) do not overlap and stay in their
# figures; file paths wrap only after a '/'.  From the page itself: design values shown to 6
# significant digits with the file's value in full in data-value and the tooltip,
# "show only the rows that differ" ticked with eight candidates (not with two), a study's
# invalid 95 deg case left out of the explored-points axis, and "not set" instead of
# "seed -1" / "tol nan" for what the study did not record.  Kept cheap (it runs under
# valgrind too): --no-renders, short sweeps at a coarse resolution.
set -euo pipefail

source "$(dirname "$0")/lib_cli.sh"
case $SW in */*) SW=$(cd "$(dirname "$SW")" && pwd)/$(basename "$SW") ;; esac


# ---- eight candidates: the paper's robot in each slope hole and at other motor speeds ---------
# in folders with long names, so that the candidates' file paths must wrap in the table header
D=$TMP/a-folder-with-a-rather-long-name/candidate-designs-for-the-comparison
mkdir -p "$D"
slopes=(0 7.5 15 22.5 30 15 22.5 30)
rps=(1.5 1.5339092210055727 1 2 2.5 3 1.25 0.75)
for i in 0 1 2 3 4 5 6 7; do
    sed -e "s/^name: huang2023\$/name: geometry-best-variant-$((i + 1))/" \
        -e "s/^  slope_deg: 15 .*\$/  slope_deg: ${slopes[i]}/" \
        -e "s/^  speed_rps: 1.5 .*\$/  speed_rps: ${rps[i]}/" \
        "$SRC/designs/huang2023.yaml" >"$D/variant-$((i + 1)).yaml"
done
if grep -q '^  speed_rps: 1.5339092210055727$' "$D/variant-2.yaml" && grep -q '^  slope_deg: 30$' "$D/variant-8.yaml" &&
    grep -q '^name: geometry-best-variant-8$' "$D/variant-8.yaml"
then ok "eight candidate designs made with sed"; else bad "the candidates' sed did not apply"; fi

# ---- a study folder as sidewind optimize writes it, by hand: two variables, one infeasible
# point, one invalid case at 95 deg (a slope no anchor has), and no seed, tolerance or counts
S=$TMP/hand-study
mkdir -p "$S"
cat >"$S/summary.json" <<'EOF'
{"study": "hand-study", "objective": "maximize speed_mm_s", "objective_quantity": "speed_mm_s",
 "evaluations": 6, "found": true, "feasible": true, "best_objective": 30.5, "best_evaluation": 4,
 "best_status": "ok", "best": {"anchor.slope_deg": 22.5, "motor.speed_rps": 2.5}}
EOF
cat >"$S/history.csv" <<'EOF'
index,combination,stage,anchor.slope_deg,motor.speed_rps,speed_mm_s,status
0,0,start,5,1,2.5,ok
1,0,start,10,1.5,10.25,ok
2,0,start,15,2,20.75,ok
3,0,global,95,2,,invalid
4,0,global,22.5,2.5,30.5,ok
5,0,local,30,3,28,infeasible
EOF

OUT=$TMP/many.html
OPTS=(--no-renders --slopes 0:30:5 --rps 0.5:3:0.5 --n-phi 48 --n-psi 8)
run report "$D"/variant-{1,2,3,4,5,6,7,8}.yaml --study "$S" "${OPTS[@]}" -o "$OUT"
expect_rc "report with eight candidates and a study" 0
run report "$D"/variant-{1,2}.yaml "${OPTS[@]}" --no-validation -o "$TMP/two.html"
expect_rc "report with two candidates" 0

# ---- the page's own text ---------------------------------------------------------------------
pycheck "candidates table: values shown to 6 significant digits, the file's value in data-value and the tooltip" \
    "$OUT" "$D/variant-2.yaml" <<'EOF'
import html, re, sys
page = open(sys.argv[1], encoding='utf-8').read()
page = re.search(r'<table class="cands">.*?</table>', page, re.S).group(0)
cells = re.findall(r'<td class="num(?: diff)?" data-design="(\d+)" data-key="([^"]+)" data-value="([^"]*)"'
                   r'(?: title="([^"]*)")?>([^<]*)</td>', page)
assert len(cells) > 8 * 40, len(cells)
num = re.compile(r'^-?(\d+)(?:\.(\d+))?(?:e[+-]?\d+)?$')
checked = 0
for d, key, value, title, shown in cells:
    value, title, shown = html.unescape(value), html.unescape(title), html.unescape(shown)
    if value.startswith('"') or value.startswith('[') or value == 'null' or not num.match(shown): continue
    m = num.match(shown)
    digits = (m.group(1).lstrip('0') + (m.group(2) or '')).lstrip('0').rstrip('0') if '.' in shown else m.group(1).strip('0')
    assert len(digits) <= 6, (key, shown)
    v = float(value)
    # the text is the value to 6 significant digits: within half a unit of the 6th digit
    assert abs(float(shown) - v) <= 5e-6 * abs(v) + 1e-300, (key, shown, value)
    assert title == ('' if shown == value else value) or title == value, (key, title, value, shown)
    checked += 1
assert checked > 8 * 30, checked
# the motor speed of the second candidate: its 17 digits in the file and the data, 1.53391 shown
c = [x for x in cells if x[0] == '1' and x[1] == 'motor.speed_rps']
assert c and c[0][2] == '1.5339092210055727' and c[0][4] == '1.53391' and c[0][3] == '1.5339092210055727', c
assert '1.5339092210055727</td>' not in page
EOF
pycheck "show only the rows that differ: ticked with eight candidates, not with two" "$OUT" "$TMP/two.html" <<'EOF'
import re, sys
for path, want in ((sys.argv[1], True), (sys.argv[2], False)):
    boxes = re.findall(r'<input type="checkbox" id="onlydiff"[^>]*>', open(path, encoding='utf-8').read())
    assert len(boxes) == 1, boxes
    assert (' checked' in boxes[0]) == want, (path, boxes[0])
EOF
pycheck "study: no -1 or nan for what it did not record (seed, tolerance, counts, resolution)" "$OUT" <<'EOF'
import html, re, sys
page = open(sys.argv[1], encoding='utf-8').read()
t = re.search(r'<table class="study">(.*?)</table>', page, re.S).group(1)
text = html.unescape(re.sub(r'<[^>]+>', ' ', t))
assert not re.search(r'(^|[\s(])-1\b|\bnan\b|\binf\b', text, re.I), text
assert 'seed not set' in text and 'tol not set' in text, text
EOF
pycheck "explored points: the invalid 95 deg case is outside the x axis (ticks of the valid points only), not drawn" "$OUT" <<'EOF'
import html, re, sys
page = open(sys.argv[1], encoding='utf-8').read()
svg = re.search(r'<svg class="plot"[^>]*aria-label="Study hand-study: explored points".*?</svg>', page, re.S).group(0)
texts = []
for m in re.finditer(r'<text[^>]*transform="matrix\(([^)]*)\)"[^>]*>(.*?)</text>', svg):
    a = [float(v) for v in m.group(1).split()]
    t = html.unescape(re.sub(r'<[^>]+>', '', m.group(2)))
    texts.append((round(a[4], 1), round(a[5], 1), t))
nums = [(x, y, float(t)) for x, y, t in texts if re.match(r'^-?\d+(\.\d+)?$', t)]
rows = {}
for x, y, v in nums: rows.setdefault(y, []).append(v)
xticks = max(rows.values(), key=len)   # the x axis: the most numbers on one line
assert len(xticks) >= 3, rows
# the valid points span 5-30 deg: the axis ends just past 30 (2 % margin), far from 95
assert max(xticks) <= 30 and min(xticks) <= 5, xticks
crosses = [t for x, y, t in texts if t == '\u00d7']
assert len(crosses) == 1, crosses   # the infeasible point; the invalid case is outside: not drawn
EOF
pycheck "file paths: the candidates' paths break only after '/' (<wbr>), never mid-word" "$OUT" <<'EOF'
import re, sys
page = open(sys.argv[1], encoding='utf-8').read()
spans = re.findall(r'<span class="file">((?:<span class="nw">[^<]*</span>(?:<wbr>)?)*)</span>', page)
assert len(spans) == 8, len(spans)
for s in spans:
    # parts that do not wrap, each ending at a '/', with a break opportunity between them
    parts = re.findall(r'<span class="nw">([^<]*)</span>', s)
    assert len(parts) > 3 and all(p.endswith('/') for p in parts[:-1]) and s.count('<wbr>') == len(parts) - 1, s
css = re.search(r'\.file\{[^}]*\}', page).group(0)
assert 'break-all' not in css and 'anywhere' not in css, css
EOF

# ---- in headless Chromium: the laid-out boxes of every text -----------------------------------
cat >"$TMP/boxes.js" <<'EOF'
(function () {
  var MARK = '\u25cf\u25a0\u25b2\u25c6\u25bc\u2605\u25cb\u00d7\u25c7\u25a1';   // the plots' marker glyphs
  function box(el) { var r = el.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; }
  var res = {svgs: [], legend: [], paths: []};
  document.querySelectorAll('svg.plot').forEach(function (s) {
    var e = {label: s.getAttribute('aria-label'), box: box(s), texts: []};
    s.querySelectorAll('text').forEach(function (t) {
      var c = t.textContent;
      e.texts.push({t: c, marker: c.length === 1 && MARK.indexOf(c) >= 0, box: box(t)});
    });
    res.svgs.push(e);
  });
  document.querySelectorAll('.legend .lg').forEach(function (l) {
    res.legend.push({t: l.textContent, box: box(l), fig: box(l.closest('figure'))});
  });
  // each header path: the character before every line break
  document.querySelectorAll('th span.file').forEach(function (sp) {
    var before = [], lastTop = null, prev = '';
    var w = document.createTreeWalker(sp, NodeFilter.SHOW_TEXT), n;
    while ((n = w.nextNode())) {
      for (var i = 0; i < n.data.length; i++) {
        var r = document.createRange(); r.setStart(n, i); r.setEnd(n, i + 1);
        var rs = r.getClientRects(); if (!rs.length) continue;
        if (lastTop !== null && rs[0].top > lastTop + 2) before.push(prev);
        lastTop = rs[0].top; prev = n.data[i];
      }
    }
    res.paths.push({t: sp.textContent, breaks: before});
  });
  var pre = document.createElement('pre'); pre.id = 'boxes'; pre.textContent = JSON.stringify(res);
  document.body.appendChild(pre);
})();
EOF
python3 - "$OUT" "$TMP/boxes.js" "$TMP/boxes.html" <<'EOF'
import sys
page = open(sys.argv[1], encoding='utf-8').read()
js = open(sys.argv[2], encoding='utf-8').read()
open(sys.argv[3], 'w', encoding='utf-8').write(page.replace('</body>', '<script>' + js + '</script></body>'))
EOF
rc=0
chromium_run --window-size=1366,900 --dump-dom "file://$TMP/boxes.html" >"$TMP/boxes.dom" 2>"$TMP/chromium.err" || rc=$?
expect_rc "chromium --dump-dom (the laid-out boxes)" 0
pycheck "chromium: in every plot no label overlaps another and every text lies inside its viewBox; legends clear" \
    "$TMP/boxes.dom" <<'EOF'
import html, json, re, sys
d = json.loads(html.unescape(re.search(r'<pre id="boxes">(.*?)</pre>', open(sys.argv[1], encoding='utf-8').read(), re.S).group(1)))
# the terrain's three plots, the paper's two, the study's convergence and explored points
assert len(d['svgs']) == 7, [s['label'] for s in d['svgs']]
TOL = 0.5   # px: a box edge rounded by layout; text closer than that does not collide
def overlap(a, b): return min(a[2], b[2]) - max(a[0], b[0]) > TOL and min(a[3], b[3]) - max(a[1], b[1]) > TOL
problems, labels = [], 0
for s in d['svgs']:
    B = s['box']
    for t in s['texts']:
        x = t['box']
        if x[0] < B[0] - TOL or x[1] < B[1] - TOL or x[2] > B[2] + TOL or x[3] > B[3] + TOL:
            problems.append(('cut off', s['label'], t['t']))
    lab = [t for t in s['texts'] if not t['marker']]
    labels += len(lab)
    for i in range(len(lab)):
        for j in range(i + 1, len(lab)):
            if overlap(lab[i]['box'], lab[j]['box']): problems.append(('overlap', s['label'], lab[i]['t'], lab[j]['t']))
assert not problems, problems[:6]
assert labels > 40, labels   # tick labels, axis labels, titles, the numbers on the cost curves
# the legends: every candidate in each terrain plot's legend, no entry over another, inside its figure
lg = d['legend']
for k in range(1, 9): assert sum(('geometry-best-variant-%d' % k) in l['t'] for l in lg) == 3, k
for i in range(len(lg)):
    a = lg[i]
    assert a['fig'][0] <= a['box'][0] and a['box'][2] <= a['fig'][2] and a['box'][3] <= a['fig'][3], a
    for b in lg[i + 1:]: assert not overlap(a['box'], b['box']), (a['t'], b['t'])
EOF
pycheck "chromium: the candidates' file paths wrap, and only after a '/'" "$TMP/boxes.dom" <<'EOF'
import html, json, re, sys
d = json.loads(html.unescape(re.search(r'<pre id="boxes">(.*?)</pre>', open(sys.argv[1], encoding='utf-8').read(), re.S).group(1)))
assert len(d['paths']) == 8, len(d['paths'])
assert sum(len(p['breaks']) for p in d['paths']) >= 8, d['paths']   # long enough to wrap
for p in d['paths']: assert all(c == '/' for c in p['breaks']), p
EOF

finish
