#!/usr/bin/env bash
# End-to-end tests of `sidewind report` against the installed binary ($SW,
# set by ctest): a report over two designs (the paper's robot and the
# optimizer's best) and two terrains with a study and exported parts; the
# page is one self-contained file (nothing external referenced, and headless
# Chromium requests nothing), it renders (a screenshot that is not blank and
# shows the plots), its numbers equal `sidewind eval --json` and `sidewind
# design show --json`; a design without a steady state; a tolerant parts
# manifest; bad inputs exit 2 and leave no file; with an experiments file (issue 14), the error
# bars where the rows are (against PLplot's axes) and drawn where Chromium lays them out, the
# table of rows against sidewind eval, and bad experiments files exit 2 with their file:line.
set -euo pipefail

source "$(dirname "$0")/lib_cli.sh"
case $SW in */*) SW=$(cd "$(dirname "$SW")" && pwd)/$(basename "$SW") ;; esac
# the designs are copied, so that no export/ folder of the source tree is found beside them
mkdir -p "$TMP/designs"
cp "$SRC/designs/huang2023.yaml" "$SRC/designs/study-paper-robot.yaml" "$TMP/designs/"
DESIGNS=$TMP/designs
# the paper's robot in its 0 deg hole, where it is stuck (SPEC §8 finding 1): the report's
# first candidate, so that the tables show one stuck and one moving design
sed -e 's/^name: huang2023$/name: huang2023-0deg/' -e 's/^  slope_deg: 15 .*$/  slope_deg: 0/' \
    "$DESIGNS/huang2023.yaml" >"$DESIGNS/huang2023-0deg.yaml"
if grep -q '^  slope_deg: 0$' "$DESIGNS/huang2023-0deg.yaml" && grep -q '^name: huang2023-0deg$' "$DESIGNS/huang2023-0deg.yaml"
then ok "huang2023-0deg.yaml: the paper's robot in its 0 deg hole"; else bad "huang2023-0deg.yaml: the sed did not apply"; fi

# ---- helpers: a PNG decoder and an HTML table reader (python3's standard library only) ------
cat >"$TMP/rcheck.py" <<'EOF'
import html.parser, json, re, struct, subprocess, sys, zlib

def png_decode(data):
    assert data[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
    pos, idat, w = 8, b'', None
    while pos < len(data):
        n, = struct.unpack('>I', data[pos:pos + 4]); t = data[pos + 4:pos + 8]; body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if t == b'IHDR':
            w, h, bd, ct, _, _, il = struct.unpack('>IIBBBBB', body)
            assert bd == 8 and ct in (2, 6) and il == 0, (bd, ct, il)
            bpp = 3 if ct == 2 else 4
        elif t == b'IDAT': idat += body
        elif t == b'IEND': break
    raw = zlib.decompress(idat); stride = w * bpp; rows = []; prev = bytearray(stride); i = 0
    for _ in range(h):
        f = raw[i]; line = bytearray(raw[i + 1:i + 1 + stride]); i += 1 + stride
        if f == 1:
            for x in range(bpp, stride): line[x] = (line[x] + line[x - bpp]) & 255
        elif f == 2:
            for x in range(stride): line[x] = (line[x] + prev[x]) & 255
        elif f == 3:
            for x in range(stride): line[x] = (line[x] + ((line[x - bpp] if x >= bpp else 0) + prev[x]) // 2) & 255
        elif f == 4:
            for x in range(stride):
                a = line[x - bpp] if x >= bpp else 0; b = prev[x]; c = prev[x - bpp] if x >= bpp else 0
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        else: assert f == 0, f
        rows.append(bytes(line)); prev = line
    return w, h, bpp, rows

class Page(html.parser.HTMLParser):
    """Every tag with its attributes, and every table cell with its table's attributes."""
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tags, self.cells, self.tables, self.cell, self.text = [], [], [], None, []
    def handle_starttag(self, tag, attrs):
        a = dict(attrs); self.tags.append((tag, a))
        if tag == 'table': self.tables.append(a)
        if tag in ('td', 'th'): self.cell = dict(a, _tag=tag, _table=dict(self.tables[-1]) if self.tables else {}); self.text = []
    def handle_endtag(self, tag):
        if tag in ('td', 'th') and self.cell is not None:
            self.cell['_text'] = ' '.join(''.join(self.text).split()); self.cells.append(self.cell); self.cell = None
        if tag == 'table' and self.tables: self.tables.pop()
    def handle_data(self, d):
        if self.cell is not None: self.text.append(d)

def page(path):
    p = Page(); p.feed(open(path, encoding='utf-8').read()); p.close(); return p

def same_value(s, v):
    """data-value s (as eval --json prints it) against a JSON value v."""
    if s == 'null': return v is None
    if s in ('true', 'false'): return v is (s == 'true')
    return v is not None and not isinstance(v, bool) and float(s) == float(v)

NUM = re.compile(r'^-?\d+(?:\.(\d+))?(?:e([+-]?\d+))?')
def shown_matches(t, v):
    """The text shown is v rounded to the digits shown (or says why there is no number)."""
    if isinstance(v, bool): return t == ('yes' if v else 'no')
    m = NUM.match(t)
    if not m:
        return v is None or t.startswith('\u2014 (stuck)')
    dec = len(m.group(1) or ''); e = int(m.group(2) or 0)
    unit = 10.0 ** (e - dec)
    return v is not None and abs(float(m.group(0)) - float(v)) <= 0.5 * unit * (1 + 1e-9) + 1e-300

def sw(*args):
    r = subprocess.run([SW] + list(args), capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr

SW = None
EOF

run report --help
expect_rc "report --help" 0
expect_out "report --help" "usage: sidewind report"
expect_out "report --help" "--study DIR"
run --help
expect_out "sidewind --help lists report" "report DESIGN..."

# ---- inputs: a study (the optimized design) and its printable parts --------------------------
run optimize "$DESIGNS/study-paper-robot.yaml" -o "$TMP/study"
expect_rc "optimize the paper robot (the second candidate)" 0
BEST=$TMP/study/best.yaml
parts=0
if "$SW" export "$BEST" -o "$TMP/study" >"$TMP/export.out" 2>"$TMP/export.err" &&
    [ -f "$TMP/study/parts.json" ]; then
    parts=1
    ok "export the best design's parts beside it (parts.json)"
else
    bad "sidewind export failed: the report's parts section is tested with the synthetic manifest only"
    sed 's/^/    /' "$TMP/export.err" | head -3
fi

# ---- the report: two designs, two terrains, a study --------------------------------------------
OUT=$TMP/page/report.html
mkdir -p "$TMP/page"
t0=$(date +%s.%N)
run report "$DESIGNS/huang2023-0deg.yaml" "$BEST" --terrain glass-beads-1mm --terrain poppy-seeds-lp \
    --study "$TMP/study" -o "$OUT"
t1=$(date +%s.%N)
expect_rc "report over two designs and two terrains" 0
expect_quiet "report (PLplot and the library print nothing)"
expect_out "report" "wrote $OUT"
if [ -s "$OUT" ]; then ok "report: the page exists"; else bad "report: no page"; fi
if [ "$(ls -A "$TMP/page")" = "report.html" ]; then ok "report: no temporary file left beside the page"
else bad "report: the folder holds $(ls -A "$TMP/page" | tr '\n' ' ')"; fi
pycheck "report: takes less than 15 s (two designs, two terrains, the default sweeps, renders)" "$t0" "$t1" <<'EOF'
import sys
assert float(sys.argv[2]) - float(sys.argv[1]) < 15 or "SW_VALGRIND" in __import__("os").environ, float(sys.argv[2]) - float(sys.argv[1])  # memcheck: 20-50x slower
EOF

pycheck "page is self-contained: every src/href is data: or #fragment, no script, link, @import, url(file), http" \
    "$TMP/rcheck.py" "$OUT" <<'EOF'
import re, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
text = open(sys.argv[2], encoding='utf-8').read()
p = rcheck.page(sys.argv[2])
refs = 0
for tag, a in p.tags:
    assert tag not in ('script', 'link', 'iframe', 'object', 'embed', 'base', 'frame', 'audio', 'video', 'source'), tag
    for k, v in a.items():
        if k in ('src', 'href', 'xlink:href', 'srcset', 'poster', 'data', 'action', 'background', 'formaction'):
            refs += 1
            assert v is not None and (v.startswith('data:') or v.startswith('#')), (tag, k, (v or '')[:80])
        assert not (k.startswith('on')), (tag, k)  # no event handlers (no script)
assert refs > 10, refs
for m in re.finditer(r'url\(\s*([^)]*)\)', text):
    assert m.group(1).strip('\'" ').startswith('#'), m.group(0)
assert '@import' not in text
assert not re.search(r'(?i)https?://', text), re.search(r'(?i).{40}https?://.{40}', text).group(0)
assert not re.search(r'(?i)file:/', text)
assert text.count('<svg') >= 8, text.count('<svg')          # 3 per terrain, 2 for the study
assert '<?xml' not in text and 'DOCTYPE svg' not in text
EOF

pycheck "numbers in the steady-state tables equal sidewind eval --json (2 designs x 2 terrains)" \
    "$TMP/rcheck.py" "$OUT" "$SW" "$DESIGNS/huang2023-0deg.yaml" "$BEST" <<'EOF'
import json, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
rcheck.SW = sys.argv[3]
designs = sys.argv[4:6]
terrains = ['glass-beads-1mm', 'poppy-seeds-lp']
p = rcheck.page(sys.argv[2])
results = [c for c in p.cells if c['_table'].get('class') == 'results' and 'data-key' in c]
glance = [c for c in p.cells if c['_table'].get('class') == 'glance' and 'data-key' in c]
checked = 0
for k, t in enumerate(terrains):
    tab = [c for c in results if c['_table'].get('data-terrain') == str(k)]
    assert tab and tab[0]['_table'].get('data-terrain-name') == t, t
    for i, d in enumerate(designs):
        rc, out, err = rcheck.sw('eval', d, '--terrain', t, '--json')
        assert rc == 0, (d, t, rc, err)
        e = json.loads(out)
        cells = {c['data-key']: c for c in tab if c.get('data-design') == str(i)}
        want = ['speed_mm_s', 'body_lengths_per_cycle', 'heading_deg', 'sinkage_mm', 'power_W', 'torque_Nm',
                'cost_of_transport', 'wave_bound_mm_s', 'converged', 'stuck', 'stick_margin_mg', 'residual_N',
                'lateral_speed_mm_s', 'axial_speed_mm_s', 'ride_height_mm', 'foot_depth_mm', 'iterations',
                'evaluations', 'exceeds_wave_bound', 'torque_margin_Nm', 'slope_deg', 'motor_rps',
                'roll_moment_Nm', 'roll_moment_mgR', 'yaw_moment_Nm', 'yaw_moment_mgR']
        want += [k for k in ('mass_g',) if k in e]   # eval's newer keys
        for key in want:
            assert key in cells, (d, t, key)
            c = cells[key]
            assert rcheck.same_value(c['data-value'], e[key]), (d, t, key, c['data-value'], e[key])
            assert rcheck.shown_matches(c['_text'], e[key]), (d, t, key, c['_text'], e[key])
            checked += 1
        g = [c for c in glance if c.get('data-design') == str(i) and c.get('data-terrain') == str(k)]
        assert len(g) == 1 and rcheck.same_value(g[0]['data-value'], e['speed_mm_s']), (d, t)
        if e['stuck']:
            assert 'stuck' in cells['speed_mm_s']['_text'] and 'stuck' in g[0]['_text'], (d, t)
        else:
            assert rcheck.shown_matches(g[0]['_text'].split()[0], e['speed_mm_s'])
# the paper robot is stuck at 0 deg on glass beads (SPEC §8 finding 1), the optimized one moves
assert [c for c in results if c['data-key'] == 'stuck' and c.get('data-design') == '0'][0]['data-value'] == 'true'
assert [c for c in results if c['data-key'] == 'stuck' and c.get('data-design') == '1'][0]['data-value'] == 'false'
assert checked >= 2 * 2 * 26, checked
EOF

pycheck "candidates table: every key of design show --json, the same values; differences from the first highlighted" \
    "$TMP/rcheck.py" "$OUT" "$SW" "$DESIGNS/huang2023-0deg.yaml" "$BEST" <<'EOF'
import json, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
rcheck.SW = sys.argv[3]
p = rcheck.page(sys.argv[2])
cand = [c for c in p.cells if c['_table'].get('class') == 'cands' and 'data-key' in c]
flat = []
for i, d in enumerate(sys.argv[4:6]):
    rc, out, err = rcheck.sw('design', 'show', d, '--json')
    assert rc == 0, err
    j = json.loads(out); f = {}
    for k, v in j.items():
        if isinstance(v, dict):
            for k2, v2 in v.items(): f[k + '.' + k2] = v2
        else: f[k] = v
    flat.append(f)
    cells = {c['data-key']: c for c in cand if c['data-design'] == str(i)}
    for k, v in f.items():
        if k.startswith('derived.'):   # design show's derived values (rounded there): in the derived rows
            k = k[len('derived.'):]
            assert k in cells, ('derived quantity missing from the table', k)
            got = json.loads(cells[k]['data-value'])
            assert abs(got - v) <= 1e-6 * max(1, abs(v)), (k, got, v)
            continue
        assert k in cells, ('key missing from the table', k)
        got = json.loads(cells[k]['data-value'])
        assert got == v, (k, got, v)
# differences: slope and motor speed differ (the study's variables), the helix does not
for k in [k for k in f if not k.startswith('derived.')]:
    c1 = [c for c in cand if c['data-key'] == k and c['data-design'] == '1'][0]
    differs = flat[0][k] != flat[1][k]
    assert ('diff' in c1['class'].split()) == differs, (k, c1['class'], flat[0][k], flat[1][k])
    c0 = [c for c in cand if c['data-key'] == k and c['data-design'] == '0'][0]
    assert 'diff' not in c0['class'].split()
assert flat[0]['anchor.slope_deg'] != flat[1]['anchor.slope_deg']
# derived quantities are there too
keys = {c['data-key'] for c in cand}
for k in ['amplitude_mm', 'wave_speed_bound_mm_s', 'helix_clearance_mm', 'shell_count', 'min_bend_radius_mm']:
    assert k in keys, k
EOF

pycheck "study and parts sections: convergence and explored-points plots, the manifest table, two renders per part" \
    "$TMP/rcheck.py" "$OUT" "$TMP/study" "$parts" <<'EOF'
import base64, html, json, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
text = open(sys.argv[2], encoding='utf-8').read()
study = text[text.index('id="studies"'):text.index('id="parts"')]
assert study.count('<svg class="plot"') == 2, study.count('<svg class="plot"')   # (the legends' samples are SVGs too)
study = html.unescape(study)   # PLplot writes the plots' text as character references
assert study.count('<svg class="plot"') == 2, study.count('<svg class="plot"')
s = json.load(open(sys.argv[3] + '/summary.json'))
assert 'Study paper-robot' in study and s['stop_reason'] in study
assert 'evaluation (history order)' in study and 'anchor.slope (deg)' in study and 'motor.speed (rev/s)' in study
for c in s['constraints']:
    assert c['quantity'] in study
p = rcheck.page(sys.argv[2])
if sys.argv[4] == '1':
    m = json.load(open(sys.argv[3] + '/parts.json'))
    rows = [c for c in p.cells if c['_table'].get('class') == 'manifest' and c['_tag'] == 'td']
    names = [c['_text'] for c in rows[::10]]
    assert names == [q['name'] for q in m['parts']], (names, [q['name'] for q in m['parts']])
    for q, r in zip(m['parts'], [rows[10 * k:10 * k + 10] for k in range(len(m['parts']))]):
        assert int(r[3]['_text']) == q['count'] and int(r[4]['_text']) == q['triangles'], (q['name'], r[3]['_text'])
        assert abs(float(r[6]['_text']) - q['mass_g']) <= 0.01 * q['mass_g'], (q['name'], r[6]['_text'])
        # as printed: the manifest's pose and first layer, to the mm^2 shown
        pr = q['print']
        assert pr['pose'] in r[8]['_text'] and ('first layer %.0f mm' % pr['first_layer_mm2']) in r[8]['_text'], r[8]
        assert r[9]['_text'].startswith('printable'), r[9]
        assert ('with supports' in r[9]['_text']) == pr['supports_needed'], (q['name'], r[9]['_text'])
    parts_sec = open(sys.argv[2], encoding='utf-8').read().split('id="parts"', 1)[1]
    assert 'every buildability margin holds and every part fits the %g &times; %g &times; %g mm bed' % tuple(
        m['printer']['bed_mm']) in parts_sec
    imgs = [a['src'] for t, a in p.tags if t == 'img']
    assert len(imgs) == 2 * len([q for q in m['parts'] if not q['plate']]), len(imgs)
    for src in imgs:
        assert src.startswith('data:image/png;base64,')
        w, h, bpp, px = rcheck.png_decode(base64.b64decode(src.split(',', 1)[1]))
        colours = {row[i:i + 3] for row in px for i in range(0, len(row), 3 * 7)}
        assert w == 560 and h >= 150 and len(colours) > 20, (w, h, len(colours))  # shaded, not flat
EOF

# ---- in headless Chromium: nothing requested, not blank, the plots drawn -----------------------
rc=0
chromium_run --log-net-log="$TMP/net.json" --dump-dom "file://$OUT" >"$TMP/dom.html" 2>"$TMP/chromium.err" || rc=$?
expect_rc "chromium --dump-dom" 0
if grep -q 'id="end"' "$TMP/dom.html"; then ok "chromium loaded the whole page"; else bad "chromium: page incomplete"; fi
pycheck "chromium: the page requests nothing (Chromium's net log has no request from the page)" "$TMP/net.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
types = {v: k for k, v in d['constants']['logEventTypes'].items()}
starts = [e['params'] for e in d['events'] if types.get(e['type']) == 'URL_REQUEST_START_JOB' and e.get('params', {}).get('url')]
from_page = [p['url'] for p in starts if p.get('initiator') != 'not an origin']   # Chromium's own: 'not an origin'
assert not from_page, from_page[:5]
EOF
rc=0
chromium_run --hide-scrollbars --window-size=1366,4400 --screenshot="$TMP/shot.png" "file://$OUT" \
    >/dev/null 2>>"$TMP/chromium.err" || rc=$?
expect_rc "chromium --screenshot" 0
pycheck "screenshot: not blank (many colours, much ink) and the plot lines drawn in the candidates' colours" \
    "$TMP/rcheck.py" "$TMP/shot.png" <<'EOF'
import sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
w, h, bpp, rows = rcheck.png_decode(open(sys.argv[2], 'rb').read())
assert (w, h) == (1366, 4400), (w, h)
colours, ink, blue, orange, n = set(), 0, 0, 0, 0
for row in rows:
    for i in range(0, len(row), bpp):
        r, g, b = row[i], row[i + 1], row[i + 2]
        colours.add((r, g, b)); n += 1
        if r + g + b < 600: ink += 1
        if abs(r - 0) < 30 and abs(g - 114) < 30 and abs(b - 178) < 30: blue += 1      # candidate 1
        if abs(r - 213) < 30 and abs(g - 94) < 30 and abs(b - 0) < 40: orange += 1    # candidate 2
assert len(colours) > 200, len(colours)
assert ink > 0.02 * n, (ink, n)
assert blue > 600 and orange > 600, (blue, orange)   # far more than the legend swatches: the curves
EOF

# ---- a design without a steady state: no number made up -----------------------------------------
run report "$DESIGNS/huang2023.yaml" "$SRC/tests/data/cli/heavy.yaml" -o "$TMP/heavy.html" --slopes 10:30:5 --rps 1:2:0.5
expect_rc "report with a design the sand cannot carry" 0
pycheck "heavy design: 'no steady state', its table cells equal eval --json (null), the other candidate's numbers stay" \
    "$TMP/rcheck.py" "$TMP/heavy.html" "$SW" "$SRC/tests/data/cli/heavy.yaml" <<'EOF'
import json, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
rcheck.SW = sys.argv[3]
rc, out, err = rcheck.sw('eval', sys.argv[4], '--json')
assert rc == 1, rc
e = json.loads(out)
p = rcheck.page(sys.argv[2])
cells = {c['data-key']: c for c in p.cells if c['_table'].get('class') == 'results' and c.get('data-design') == '1'
         and 'data-key' in c}
assert cells['speed_mm_s']['data-value'] == 'null' and cells['speed_mm_s']['_text'] == '\u2014'
for k, c in cells.items():
    if k == 'message': assert c['_text'] == e['message']; continue
    assert rcheck.same_value(c['data-value'], e[k]), (k, c['data-value'], e[k])
    assert rcheck.shown_matches(c['_text'], e[k]), (k, c['_text'], e[k])
text = open(sys.argv[2], encoding='utf-8').read()
assert 'no steady state' in text and 'the sand cannot carry the weight' in text
EOF

# ---- a tolerant parts manifest beside a design: missing fields, a failed check, a missing file -----
mkdir -p "$TMP/synth"
cat >"$TMP/synth/synth.yaml" <<'EOF'
name: synth
anchor:
  slope_deg: 22.5
EOF
python3 - "$TMP/synth" <<'EOF'
import struct, sys
d = sys.argv[1]
# a 10 mm cube, binary STL, outward facets
v = [(0,0,0),(10,0,0),(10,10,0),(0,10,0),(0,0,10),(10,0,10),(10,10,10),(0,10,10)]
f = [(0,2,1),(0,3,2),(4,5,6),(4,6,7),(0,1,5),(0,5,4),(1,2,6),(1,6,5),(2,3,7),(2,7,6),(3,0,4),(3,4,7)]
with open(d + '/cube.stl', 'wb') as o:
    o.write(b'cube'.ljust(80, b' ') + struct.pack('<I', len(f)))
    for t in f:
        o.write(struct.pack('<3f', 0, 0, 0))
        for k in t: o.write(struct.pack('<3f', *v[k]))
        o.write(b'\0\0')
open(d + '/parts.json', 'w').write('''{"design": "synth", "parts": [
 {"name": "cube", "file": "cube.stl", "count": 3, "triangles": 12, "volume_mm3": 1000,
  "checks": {"closed": true, "manifold": true, "self_intersecting": true}},
 {"name": "ghost", "file": "ghost.stl"},
 {"name": "plate", "file": "plate.stl", "plate": true}]}''')
EOF
run report "$TMP/synth/synth.yaml" -o "$TMP/synth.html" --slopes 10:30:10 --rps 1:2:0.5
expect_rc "report with a hand-written parts manifest beside the design" 0
pycheck "tolerant manifest: unknown fields shown as such, the failed check, the missing file, the cube rendered" \
    "$TMP/rcheck.py" "$TMP/synth.html" <<'EOF'
import base64, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
p = rcheck.page(sys.argv[2])
rows = [c for c in p.cells if c['_table'].get('class') == 'manifest' and c['_tag'] == 'td']
assert [c['_text'] for c in rows[::10]] == ['cube', 'ghost', 'plate'], [c['_text'] for c in rows[::10]]
cube, ghost = rows[0:10], rows[10:20]
assert cube[3]['_text'] == '3' and cube[4]['_text'] == '12' and 'self-intersecting' in cube[9]['_text']
assert cube[6]['_text'] == '\u2014' and ghost[4]['_text'] == '\u2014' and ghost[9]['_text'] == 'not given'
assert cube[8]['_text'] == '\u2014'  # no "print" in this manifest
text = open(sys.argv[2], encoding='utf-8').read()
assert 'not rendered' in text and 'ghost.stl' in text.split('not rendered', 1)[1][:200]
imgs = [a['src'] for t, a in p.tags if t == 'img']
assert len(imgs) == 2, len(imgs)
for src in imgs:
    w, h, bpp, px = rcheck.png_decode(base64.b64decode(src.split(',', 1)[1]))
    colours = {row[i:i + 3] for row in px for i in range(0, len(row), 3)}
    assert len(colours) >= 4, len(colours)   # background, three lit faces, edges
EOF

# ---- honest badges (issue 15): printable only when every margin holds and every part fits
# the design's printer, else what fails in export's words; parts of another version of a
# design are not called printable ----------------------------------------------------------
mkdir -p "$TMP/small"
printf 'name: small\nprinter:\n  bed_x_mm: 35\n  bed_y_mm: 35\n' >"$TMP/small/small.yaml"
run export "$TMP/small/small.yaml" -o "$TMP/small/refused"
expect_rc "export refuses a design whose shell does not fit its printer" 2
expect_err "export: which margin fails" "[margin printer.shell_fit = -5 mm"
cp "$TMP/err" "$TMP/small/export.err"
run export "$TMP/small/small.yaml" -o "$TMP/small" --bed 300x300x300
expect_rc "export of the same design for a larger bed" 0
run report "$TMP/small/small.yaml" --parts "$TMP/small" -o "$TMP/small.html" --no-renders --slopes 10:30:10 --rps 1:2:1
expect_rc "report of parts the design's own printer cannot print" 0
pycheck "the report says not printable, in export's words, and no part is badged printable" \
    "$TMP/rcheck.py" "$TMP/small.html" "$TMP/small/export.err" <<'EOF'
import html, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
p = rcheck.page(sys.argv[2])
text = html.unescape(open(sys.argv[2], encoding='utf-8').read().split('id="parts"', 1)[1])
# export's error (after any plausibility warnings it printed first: a 35 mm bed looks like cm)
words = [l for l in open(sys.argv[3]).read().splitlines()
         if l.startswith('sidewind: ') and not l.startswith('sidewind: warning:')][-1].split('sidewind: ', 1)[1]
assert 'not printable' in text and words in text, words
rows = [c for c in p.cells if c['_table'].get('class') == 'manifest' and c['_tag'] == 'td']
badges = [c['_text'] for c in rows[9::10]]
assert badges and not any(b.startswith('printable') for b in badges), badges
assert 'fails printer.shell_fit' in badges, badges
EOF
sed -e 's/^  bed_x_mm: 35/  bed_x_mm: 300/' -e 's/^  bed_y_mm: 35/  bed_y_mm: 300\nshell:\n  clearance_mm: 0.35/' \
    "$TMP/small/small.yaml" >"$TMP/small/changed.yaml"
run report "$TMP/small/changed.yaml" --parts "$TMP/small" -o "$TMP/changed.html" --no-renders --slopes 10:30:10 --rps 1:2:1
expect_rc "report of a changed design beside the old parts" 0
expect_file_has() { if grep -qF -- "$3" "$2"; then ok "$1"; else bad "$1: '$3' not in $2"; fi; }
expect_file_has "the old parts are not this design's" "$TMP/changed.html" "exported from another version of the design"

# ---- bad inputs: exit 2 (an unwritable output: 1), no file, an existing page untouched ------------
mkdir -p "$TMP/bad"
printf 'old page\n' >"$TMP/bad/keep.html"
expect_rejected "missing design" "wrote" report "$TMP/nope.yaml" -o "$TMP/bad/a.html"
expect_err "missing design" "nope.yaml"
expect_rejected "unknown terrain" "wrote" report "$DESIGNS/huang2023.yaml" --terrain moon-dust -o "$TMP/bad/keep.html"
expect_rejected "invalid design file" "wrote" report "$SRC/tests/data/cli/bad_yaml.yaml" -o "$TMP/bad/a.html"
touch "$TMP/bad/file"
expect_unwritable "output inside a file (unwritable path)" "wrote" report "$DESIGNS/huang2023.yaml" -o "$TMP/bad/file/r.html"
expect_unwritable "output in a missing folder" "wrote" report "$DESIGNS/huang2023.yaml" -o "$TMP/bad/no/such/r.html"
expect_unwritable "output is a folder" "wrote" report "$DESIGNS/huang2023.yaml" -o "$TMP/bad"
expect_rejected "missing study folder" "wrote" report "$DESIGNS/huang2023.yaml" --study "$TMP/nostudy" -o "$TMP/bad/a.html"
mkdir -p "$TMP/badstudy" && printf '{"study": "x"}\n' >"$TMP/badstudy/summary.json"
expect_rejected "study folder without a valid summary" "wrote" report "$DESIGNS/huang2023.yaml" --study "$TMP/badstudy" -o "$TMP/bad/a.html"
expect_rejected "parts of another design" "wrote" report "$DESIGNS/huang2023.yaml" --parts "$TMP/synth" -o "$TMP/bad/a.html"
expect_rejected "bad slope sweep" "wrote" report "$DESIGNS/huang2023.yaml" --slopes 10:95:1 -o "$TMP/bad/a.html"
expect_rejected "bad motor sweep" "wrote" report "$DESIGNS/huang2023.yaml" --rps 0:3 -o "$TMP/bad/a.html"
expect_rejected "unknown option" "wrote" report "$DESIGNS/huang2023.yaml" --colour red
if [ "$(ls -A "$TMP/bad" | sort | tr '\n' ' ')" = "file keep.html " ] && [ "$(cat "$TMP/bad/keep.html")" = "old page" ]; then
    ok "bad inputs: no page and no temporary file written, the existing page untouched"
else bad "bad inputs: the folder holds $(ls -A "$TMP/bad" | tr '\n' ' ')"; fi

# ---- the default: the issue's command (two designs, the default terrain), and its time ------------
mkdir -p "$TMP/cwd"
rc=0
t0=$(date +%s.%N)
(cd "$TMP/cwd" && "$SW" report "$DESIGNS/huang2023.yaml" "$BEST") >"$TMP/out" 2>"$TMP/err" || rc=$?
t1=$(date +%s.%N)
expect_rc "report DESIGN DESIGN (default output report.html)" 0
if [ -s "$TMP/cwd/report.html" ]; then ok "default output: report.html in the current folder"; else bad "no report.html"; fi
pycheck "default report: one terrain (glass-beads-1mm), the best design's study and parts found, under 10 s" \
    "$TMP/cwd/report.html" "$t0" "$t1" "$parts" <<'EOF'
import sys
t = open(sys.argv[1], encoding='utf-8').read()
assert 'data-terrain-name="glass-beads-1mm"' in t and 'data-terrain="1"' not in t
assert 'id="studies"' in t and 'Study paper-robot' in t           # best.yaml beside its summary.json
assert sys.argv[4] != '1' or 'class="manifest"' in t               # parts.json beside best.yaml
assert float(sys.argv[3]) - float(sys.argv[2]) < 10 or "SW_VALGRIND" in __import__("os").environ  # memcheck: 20-50x slower
EOF

# ---- "Against the paper": the first design on the first terrain, as sidewind validate judges it
# (validate replaces the slope and motor speed point by point: the 0 deg hole does not matter) ----
pycheck "against the paper: the heading, four findings rows and the bound; verdicts and numbers of validate --json" \
    "$TMP/rcheck.py" "$OUT" "$SW" "$DESIGNS/huang2023-0deg.yaml" "$TMP/dom.html" <<'EOF'
import html, json, re, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
rcheck.SW = sys.argv[3]
text = open(sys.argv[2], encoding='utf-8').read()
sec = text[text.index('<section id="paper">'):]
sec = sec[:sec.index('</section>')]
assert re.search(r'<h2>\d+\. Against the paper</h2>', sec), sec[:200]
assert '<a href="#paper">Against the paper</a>' in text
assert text.index('id="paper"') < text.index('id="studies"') < text.index('id="parts"')
rows = re.findall(r'<tr class="(finding|bound)" data-finding="(\d)" data-holds="(\w+)" data-holds-base="(\w+)" '
                  r'data-holds-fine="(\w+)">(.*?)</tr>', sec)
assert [r[0] for r in rows] == ['finding'] * 4 + ['bound'], [r[0] for r in rows]
rc, out, err = rcheck.sw('validate', sys.argv[4], '--terrain', 'glass-beads-1mm', '--json')
assert rc == 0, (rc, err)
v = json.loads(out)
assert v['resolution_check']['checked'] is True
for (kind, fid, holds, hb, hf, row), f in zip(rows, v['findings'] + [v['wave_bound']]):
    assert int(fid) == f['id'], (fid, f['id'])
    want = tuple(json.dumps(f[k]) for k in ('holds', 'holds_base', 'holds_twice_resolution'))
    assert (holds, hb, hf) == want, (fid, holds, hb, hf, want)
    assert '>%s</span>' % ('holds' if f['holds'] else 'fails') in row.split('class="verdict"')[1], (fid, row[-200:])
    base = html.unescape(re.search(r'<span data-numbers="base">(.*?)</span>', row).group(1))
    assert base == f['numbers'], (fid, base, f['numbers'])
    fine = re.search(r'data-numbers="fine">at 192 x 32: (.*?)</span>', row)
    shown = html.unescape(fine.group(1)) if fine else f['numbers']   # shown only where it differs
    assert shown == f['numbers_twice_resolution'], (fid, shown, f['numbers_twice_resolution'])
m = re.search(r'data-resolution-check="true" data-verdicts-changed="(\d+)"', sec)
assert m and int(m.group(1)) == v['resolution_check']['verdicts_changed'], m
assert ('none changed' in sec) == (v['resolution_check']['verdicts_changed'] == 0)
assert sec.count('<svg class="plot"') == 2, sec.count('<svg class="plot"')
dom = open(sys.argv[5], encoding='utf-8').read()     # Chromium's DOM of the page (loaded above)
assert 'id="paper"' in dom and dom.count('class="finding"') == 4
EOF
run report "$DESIGNS/huang2023.yaml" --no-validation -o "$TMP/noval.html" --slopes 10:30:10 --rps 1:2:0.5 --no-renders
expect_rc "report --no-validation" 0
if grep -q 'id="paper"\|#paper' "$TMP/noval.html"; then bad "report --no-validation: the section is there"
else ok "report --no-validation: no section \"Against the paper\", no link to it"; fi
run report --help
expect_out "report --help lists --no-validation" "--no-validation"

# ---- measurements (issue 14): report --experiments -----------------------------------------------
# Two candidates: the paper's robot and the same robot at 300 g.  The rows: the robot over slope
# at 1.5 rev/s (stuck at 0 deg) and over motor speed at 15 deg; the 300 g robot by its file and as
# an override of the paper's (both belong to it); a row of the embedded default (the paper's robot:
# belongs to it); rows that belong to no candidate (200 g; another slope and motor speed at once).
# The measured means are 0.75 of `sidewind eval`'s speed and the sd 0.12 of it, so that every bar
# (0.63-0.87 of the model) lies clear of the model's curve at its x.
EXP=$TMP/designs
sed -e 's/^name: huang2023$/name: huang2023-300g/' -e 's/^mass_g: .*$/mass_g: 300/' \
    "$DESIGNS/huang2023.yaml" >"$EXP/huang2023-300g.yaml"
sed -e 's/^name: huang2023$/name: huang2023-200g/' -e 's/^mass_g: .*$/mass_g: 200/' \
    "$DESIGNS/huang2023.yaml" >"$EXP/huang2023-200g.yaml"
if grep -q '^mass_g: 300$' "$EXP/huang2023-300g.yaml" && grep -q '^mass_g: 200$' "$EXP/huang2023-200g.yaml"
then ok "huang2023-300g.yaml, huang2023-200g.yaml: the paper's robot at 300 g and 200 g"
else bad "the mass sed did not apply"; fi
pycheck "experiments file: rows made from sidewind eval (measured 0.75 of the model, sd 0.12 of it)" \
    "$TMP/rcheck.py" "$SW" "$EXP" <<'EOF'
import json, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
rcheck.SW = sys.argv[2]
d = sys.argv[3]
# (design column, mass_g override or '', the file eval solves, slope, motor, trials)
rows = [('huang2023.yaml', '', 'huang2023.yaml', 0, 1.5, 3),
        ('huang2023.yaml', '', 'huang2023.yaml', 12.5, 1.5, 4),
        ('huang2023.yaml', '', 'huang2023.yaml', 20, 1.5, 5),
        ('huang2023.yaml', '', 'huang2023.yaml', 30, 1.5, 5),
        ('huang2023.yaml', '', 'huang2023.yaml', 15, 1.5, 5),             # the design point: on both plots
        ('huang2023.yaml', '', 'huang2023.yaml', 15, 0.75, 5),
        ('huang2023.yaml', '', 'huang2023.yaml', 15, 2.0, 6),
        ('huang2023.yaml', '', 'huang2023.yaml', 15, 3.0, 5),
        ('', '', None, 25, 1.5, 5),                                    # the embedded default
        ('huang2023-300g.yaml', '', 'huang2023-300g.yaml', 17.5, 1.5, 5),  # (not at the other's slopes:
        ('huang2023.yaml', '300', 'huang2023-300g.yaml', 27.5, 1.5, 5),    # no bar over another)
        ('huang2023.yaml', '200', 'huang2023-200g.yaml', 15, 1.5, 5),  # no candidate's
        ('huang2023.yaml', '', 'huang2023.yaml', 20, 2.5, 5)]          # neither plot's
out = ['# measured speeds for the report test: 0.75 of the model, sd 0.12 of it',
       'design,slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials,stuck,mass_g']
key = []
for des, mass, f, s, m, n in rows:
    args = ['eval'] + ([d + '/' + f] if f else []) + ['--slope', str(s), '--rps', str(m), '--json']
    rc, o, err = rcheck.sw(*args)
    assert rc == 0, (args, err)
    e = json.loads(o)
    if e['stuck']:
        out.append('%s,%g,%g,0,0,%d,true,%s' % (des, s, m, n, mass))
    else:
        v = e['speed_mm_s']
        out.append('%s,%g,%g,%.6f,%.6f,%d,false,%s' % (des, s, m, 0.75 * v, 0.12 * v, n, mass))
    key.append({'line': len(out), 'eval_file': (d + '/' + f) if f else None, 'slope': s, 'motor': m, 'eval': e})
assert out[2].endswith(',true,'), out[2]   # the paper's robot is stuck at 0 deg (SPEC 8, finding 1)
assert sum(o.count(',true,') for o in out) == 1, out
open(d + '/exp.csv', 'w').write('\n'.join(out) + '\n')
json.dump(key, open(d + '/exp-key.json', 'w'))
EOF
mkdir -p "$TMP/xpage"
XOUT=$TMP/xpage/experiments.html
run report "$DESIGNS/huang2023.yaml" "$EXP/huang2023-300g.yaml" --terrain glass-beads-1mm --terrain poppy-seeds-lp \
    --experiments "$EXP/exp.csv" --no-validation --no-renders --slopes 0:35:2.5 --rps 0.5:3.5:0.25 -o "$XOUT"
expect_rc "report --experiments (two candidates, two terrains, 12 rows)" 0
expect_quiet "report --experiments"

# the bars against PLplot's own axes: the y tick labels (text at the tick's height) give the map
# from mm/s to the SVG's y, the x tick labels the map from deg or rev/s to x; a bar's ends must be
# mean +- sd on that map within one SVG unit (the page draws an 820-unit plot in ~600 px: a unit
# is under a pixel), its x the row's slope or motor speed, its colour its candidate's
cat >"$TMP/xcheck.py" <<'EOF'
import csv, html, json, re, sys

COLOUR = {0: '#0072b2', 1: '#d55e00'}   # the report's palette: candidates 1 and 2

def rows_of(path):
    lines = open(path).read().splitlines()
    out, n = {}, 0
    for i, l in enumerate(lines, 1):
        if l.startswith('#'): continue
        n += 1
        if n == 1: head = l.split(','); continue
        out[i] = dict(zip(head, l.split(',')))
    return out

def belongs(row, cand, var):
    """The row's design (design column, mass override) is the candidate's but for `var`."""
    if row['design'] == '': des = 'huang2023.yaml'           # the embedded default is the paper's robot
    else: des = row['design']
    mass = {'huang2023.yaml': 245, 'huang2023-300g.yaml': 300}[des]
    if row['mass_g']: mass = float(row['mass_g'])
    if mass != cand['mass']: return False
    other = 'motor_rps' if var == 'slope_deg' else 'slope_deg'
    return float(row[other]) == cand[other]

CANDS = [{'mass': 245, 'slope_deg': 15, 'motor_rps': 1.5}, {'mass': 300, 'slope_deg': 15, 'motor_rps': 1.5}]

def svgs(text):
    """The report's plots by their id prefix (t0-slope, t0-rps, t0-cot, ...)."""
    out = {}
    for svg in re.findall(r'<svg class="plot".*?</svg>', text, re.S):
        m = re.search(r'id="(t\d-(?:slope|rps|cot))-', svg)
        if m: out[m.group(1)] = svg
    return out

def texts(svg):
    """(x, y, text) of every text element, in PLplot's flipped coordinates."""
    out = []
    for m in re.finditer(r'<text[^>]*transform="matrix\(([^)]*)\)"[^>]*>(.*?)</text>', svg, re.S):
        a = [float(v) for v in m.group(1).split()]
        out.append((a[4], a[5], html.unescape(re.sub(r'<[^>]+>', '', m.group(2))), a))
    return out

def axis_maps(svg):
    num = [(x, y, float(t)) for x, y, t, a in texts(svg) if re.fullmatch(r'-?\d+(\.\d+)?', t) and a[0] == 1.0]
    def fit(pts):
        n = len(pts); sx = sum(p for p, _ in pts); sy = sum(q for _, q in pts)
        sxx = sum(p * p for p, _ in pts); sxy = sum(p * q for p, q in pts)
        b = (n * sxy - sx * sy) / (n * sxx - sx * sx); a = (sy - b * sx) / n
        assert max(abs(a + b * p - q) for p, q in pts) < 0.05, pts   # the ticks are evenly placed
        return lambda v: a + b * v
    byx, byy = {}, {}
    for x, y, v in num:
        byx.setdefault(round(x, 1), []).append((v, y)); byy.setdefault(round(y, 1), []).append((v, x))
    ylab = max(byx.values(), key=len); xlab = max(byy.values(), key=len)
    assert len(ylab) >= 3 and len(xlab) >= 3, (ylab, xlab)
    return fit(xlab), fit(ylab)

def bars(svg):
    out = []
    for m in re.finditer(r'<path class="errbar" data-tag="(\d+)" stroke="(#[0-9a-f]{6})"[^>]* d="M([\d.]+) ([\d.]+)V([\d.]+)M', svg):
        out.append((int(m.group(1)), m.group(2), float(m.group(3)), float(m.group(4)), float(m.group(5))))
    return out
EOF
pycheck "error bars: on each terrain's slope and motor plots exactly the candidates' moving rows, ends at mean +- sd within 1 unit" \
    "$TMP/xcheck.py" "$XOUT" "$EXP/exp.csv" <<'EOF'
import sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); from xcheck import *
text = open(sys.argv[2], encoding='utf-8').read()
rows = rows_of(sys.argv[3])
plots = svgs(text)
assert set(plots) >= {'t0-slope', 't0-rps', 't1-slope', 't1-rps'}, sorted(plots)
total = 0
for k in (0, 1):
    for var, name, lo, hi in (('slope_deg', 't%d-slope' % k, 0, 35), ('motor_rps', 't%d-rps' % k, 0.5, 3.5)):
        svg = plots[name]
        xmap, ymap = axis_maps(svg)
        want = sorted((line, i) for line, r in rows.items() for i, c in enumerate(CANDS)
                      if belongs(r, c, var) and r['stuck'] == 'false' and lo <= float(r[var]) <= hi)
        got = bars(svg)
        assert len(got) == len(want), (name, len(got), want)
        used = set()
        for tag, colour, x, ylo, yhi in got:
            r = rows[tag]
            i = [i for line, i in want if line == tag and (line, i) not in used and COLOUR[i] == colour]
            assert i, (name, tag, colour)
            used.add((tag, i[0]))
            mean, sd = float(r['speed_mm_s']), float(r['sd_mm_s'])
            assert abs(x - xmap(float(r[var]))) <= 1, (name, tag, x, xmap(float(r[var])))
            assert abs(ylo - ymap(mean - sd)) <= 1 and abs(yhi - ymap(mean + sd)) <= 1, (name, tag, ylo, yhi, ymap(mean - sd), ymap(mean + sd))
        total += len(got)
        # the measured means: a diamond (PLplot's glyph) at the bar's centre
        dia = [(x, y) for x, y, t, a in texts(svg) if t == '\u25c7']
        for tag, colour, x, ylo, yhi in got:
            assert any(abs(dx - x) <= 1 and abs(dy - (ylo + yhi) / 2) <= 1 for dx, dy in dia), (name, tag)
        # the measured stuck rows: a square at 0 (the legend's one is below the plot)
        stuck = [(line, i) for line, r in rows.items() for i, c in enumerate(CANDS)
                 if belongs(r, c, var) and r['stuck'] == 'true' and lo <= float(r[var]) <= hi]
        sq = [(x, y) for x, y, t, a in texts(svg) if t == '\u25a1' and y > ymap(0) - 10]
        assert len(sq) == len(stuck), (name, sq, stuck)
        for (x, y), (line, i) in zip(sorted(sq), sorted(stuck, key=lambda s: float(rows[s[0]][var]))):
            assert abs(x - xmap(float(rows[line][var]))) <= 1 and abs(y - ymap(0)) <= 1, (name, line, x, y)
assert total == 2 * (7 + 4), total   # slope: 4 of the robot + the default + 300 g file and override; motor: 4
assert 'errbar' not in ''.join(v for k, v in plots.items() if 'cot' in k)
EOF

pycheck "against measurements: per terrain, every row; model speed = sidewind eval --json (1e-9), residual, chi^2, verdicts" \
    "$TMP/rcheck.py" "$XOUT" "$SW" "$EXP/exp.csv" "$EXP/exp-key.json" <<'EOF'
import json, math, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
rcheck.SW = sys.argv[3]
text = open(sys.argv[2], encoding='utf-8').read()
sec = text[text.index('<section id="measurements">'):]
sec = sec[:sec.index('</section>')]
assert '<a href="#measurements">Against measurements</a>' in text
assert text.index('id="terrain-2"') < text.index('id="measurements"') < text.index('id="parts"')
lines = open(sys.argv[4]).read().splitlines()
head = lines[1].split(',')
csvrows = {i: dict(zip(head, l.split(','))) for i, l in enumerate(lines, 1) if i > 2}
key = json.load(open(sys.argv[5]))
p = rcheck.page(sys.argv[2])
for k, t in enumerate(['glass-beads-1mm', 'poppy-seeds-lp']):
    cells = [c for c in p.cells if c['_table'].get('class') == 'experiments' and c['_table'].get('data-terrain') == str(k)
             and 'data-key' in c]
    assert cells and cells[0]['_table']['data-terrain-name'] == t
    # the cells in row order: each row starts with its line
    rows, cur = [], None
    for c in cells:
        if c['data-key'] == 'line': cur = {}; rows.append(cur)
        cur[c['data-key']] = c
    assert [int(r['line']['data-value']) for r in rows] == sorted(csvrows), [r['line']['data-value'] for r in rows]
    chi2, ok, stuck_ok = 0.0, 0, 0
    for r, kk in zip(rows, key):
        line = int(r['line']['data-value'])
        assert line == kk['line']
        w = csvrows[line]
        if t == 'glass-beads-1mm':   # eval's default terrain: the run that made the file
            e = kk['eval']
        else:
            args = ['eval'] + ([kk['eval_file']] if kk['eval_file'] else []) + ['--slope', str(kk['slope']), '--rps',
                    str(kk['motor']), '--terrain', t, '--json']
            rc, out, err = rcheck.sw(*args)
            assert rc == 0, (args, err)
            e = json.loads(out)
        model = float(r['speed_mm_s']['data-value'])
        assert abs(model - e['speed_mm_s']) <= 1e-9 * max(abs(e['speed_mm_s']), 1e-300) or model == e['speed_mm_s'] == 0, (t, line, model, e['speed_mm_s'])
        assert rcheck.shown_matches(r['speed_mm_s']['_text'].replace(' (stuck)', ''), e['speed_mm_s']), (t, line, r['speed_mm_s']['_text'])
        assert r['stuck']['data-value'] == json.dumps(e['stuck']), (t, line)
        assert float(r['slope_deg']['data-value']) == e['slope_deg'] and float(r['motor_rps']['data-value']) == e['motor_rps']
        assert float(r['measured_speed_mm_s']['data-value']) == float(w['speed_mm_s'])
        assert float(r['sd_mm_s']['data-value']) == float(w['sd_mm_s']) and int(r['trials']['data-value']) == int(w['trials'])
        res = float(r['residual']['data-value'])
        mstuck = w['stuck'] == 'true'
        if not mstuck and not e['stuck']:   # (model - measured) / (sd / sqrt(n)), by hand
            want = (e['speed_mm_s'] - float(w['speed_mm_s'])) / (float(w['sd_mm_s']) / math.sqrt(int(w['trials'])))
            assert abs(res - want) <= 1e-6 * abs(want), (t, line, res, want)
        if mstuck and e['stuck']: assert res == 0, (t, line, res)
        agree = mstuck == e['stuck']
        assert r['verdict_ok']['data-value'] == json.dumps(agree), (t, line)
        assert ('agree' == r['verdict_ok']['_text']) == agree, (t, line, r['verdict_ok']['_text'])
        chi2 += res * res; ok += agree; stuck_ok += agree and mstuck
    import re
    m = re.search(r'<p data-terrain="%d" data-chi2="([^"]+)" data-residuals="(\d+)" data-verdicts-ok="(\d+)" '
                  r'data-rows="(\d+)" data-stuck-ok="(\d+)" data-stuck-total="(\d+)">' % k, sec)
    assert m, t
    assert abs(float(m.group(1)) - chi2) <= 1e-6 * chi2, (t, m.group(1), chi2)   # the cells' residuals, 10 digits each
    assert (int(m.group(2)), int(m.group(3)), int(m.group(4)), int(m.group(5)), int(m.group(6))) == \
        (len(rows), ok, len(rows), stuck_ok, 1), (t, m.groups())
# the summary line names the file and a chi^2 per terrain
summ = text[text.index('id="summary"'):text.index('id="candidates"')]
assert 'Against measurements' in summ and 'exp.csv' in summ and summ.count('/dof') == 2
EOF

# ---- the bars in headless Chromium: where the page lays them out, they are drawn --------------------
# A copy of the page with a script that writes each bar's rectangle into an attribute (read with
# --dump-dom) and two screenshots of that copy at the same window size, one with the bars hidden by
# a style: at every bar's place the shot shows the candidate's colour and differs from the hidden one.
python3 - "$XOUT" "$TMP/xpage" <<'EOF'
import sys
t = open(sys.argv[1], encoding='utf-8').read()
js = ('<script>document.documentElement.setAttribute("data-bars", JSON.stringify(Array.from('
      'document.querySelectorAll("path.errbar")).map(function(e){var r=e.getBoundingClientRect();'
      'return [e.getAttribute("data-tag"), e.getAttribute("stroke"), r.left, r.top + window.scrollY, r.width, r.height];})));</script>')
open(sys.argv[2] + '/rects.html', 'w', encoding='utf-8').write(t.replace('</body>', js + '</body>'))
open(sys.argv[2] + '/shown.html', 'w', encoding='utf-8').write(t)
open(sys.argv[2] + '/hidden.html', 'w', encoding='utf-8').write(t.replace('</style>', 'path.errbar{visibility:hidden}</style>', 1))
EOF
rc=0
chromium_run --hide-scrollbars --window-size=1366,7000 --dump-dom "file://$TMP/xpage/rects.html" >"$TMP/xpage/rects.dom" 2>>"$TMP/chromium.err" || rc=$?
expect_rc "chromium --dump-dom (the bars' rectangles)" 0
for v in shown hidden; do
    rc=0
    chromium_run --hide-scrollbars --window-size=1366,7000 --screenshot="$TMP/xpage/$v.png" "file://$TMP/xpage/$v.html" \
        >/dev/null 2>>"$TMP/chromium.err" || rc=$?
    expect_rc "chromium --screenshot ($v bars)" 0
done
pycheck "chromium: every error bar laid out (22) and drawn in its candidate's colour where it is laid out" \
    "$TMP/rcheck.py" "$TMP/xpage" <<'EOF'
import html, json, re, sys
sys.path.insert(0, sys.argv[1].rsplit('/', 1)[0]); import rcheck
d = sys.argv[2]
dom = open(d + '/rects.dom', encoding='utf-8').read()
bars = json.loads(html.unescape(re.search(r'data-bars="([^"]*)"', dom).group(1)))
assert len(bars) == 22, len(bars)
def decode_until(path, ymax):
    """rcheck.png_decode, only as far as row ymax (the PNG's rows depend on the ones above)."""
    import struct, zlib
    data = open(path, 'rb').read(); pos, idat = 8, b''
    while pos < len(data):
        n, = struct.unpack('>I', data[pos:pos + 4]); t = data[pos + 4:pos + 8]; body = data[pos + 8:pos + 8 + n]; pos += 12 + n
        if t == b'IHDR': w, h, bd, ct, _, _, il = struct.unpack('>IIBBBBB', body)
        elif t == b'IDAT': idat += body
    bpp = 3 if ct == 2 else 4
    raw = zlib.decompressobj().decompress(idat, (ymax + 2) * (w * bpp + 1))
    cut = len(raw) - len(raw) % (w * bpp + 1)
    fake = b'\x89PNG\r\n\x1a\n' + struct.pack('>I', 13) + b'IHDR' + struct.pack('>IIBBBBB', w, cut // (w * bpp + 1), 8, ct, 0, 0, 0) + b'\0' * 4
    z = zlib.compress(raw[:cut], 1)
    fake += struct.pack('>I', len(z)) + b'IDAT' + z + b'\0' * 4 + struct.pack('>I', 0) + b'IEND' + b'\0' * 4
    return rcheck.png_decode(fake)
ymax = int(max(b[3] + b[5] for b in bars)) + 4
assert ymax < 7000, ymax   # all within the window of the screenshots
shots = {v: decode_until(d + '/%s.png' % v, ymax) for v in ('shown', 'hidden')}
for tag, stroke, x, y, bw, bh in bars:
    assert 4 < bh and 6 < bw < 20, (tag, bw, bh)   # a bar with its caps (10 SVG units wide)
    want = tuple(int(stroke[i:i + 2], 16) for i in (1, 3, 5))
    # a quarter of the way down from the top cap: on the bar, clear of the mean's diamond.  The bar
    # is 1.8 SVG units, ~1.3 px: anti-aliased, one pixel across it is at least half covered, i.e. a
    # blend a*colour + (1 - a)*white with a >= 0.5 (fitted per pixel; the misfit shows another colour)
    cx, cy = x + bw / 2, y + bh * 0.25
    best, differs = (0, 999), False
    for v in ('shown', 'hidden'):
        w, h, bpp, rows = shots[v]
        for yy in range(int(cy) - 1, int(cy) + 2):
            for xx in range(int(cx) - 2, int(cx) + 3):
                px = tuple(rows[yy][xx * bpp:xx * bpp + 3])
                if v == 'shown':
                    den = sum((255 - c) ** 2 for c in want)
                    a = sum((255 - p) * (255 - c) for p, c in zip(px, want)) / den
                    misfit = max(abs(255 - a * (255 - c) - p) for p, c in zip(px, want))
                    if a > best[0] and misfit <= 25: best = (a, misfit)
                else:
                    differs |= px != tuple(shots['shown'][3][yy][xx * bpp:xx * bpp + 3])
    assert best[0] >= 0.5, (tag, stroke, best)
    assert differs, tag
EOF

# ---- a bad experiments file: exit 2 with its file:line, no page --------------------------------------
printf 'design,slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials\n,10,1.5,5,1,3\n# a comment\n,20,1.5,8,-1,3\n' >"$EXP/bad-sd.csv"
printf 'design,slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials\n,10,1.5,5,1,3\nnope.yaml,20,1.5,8,1,3\n' >"$EXP/bad-design.csv"
printf 'design,slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials,rod.colour\n,10,1.5,5,1,3,2\n' >"$EXP/bad-key.csv"
for f in bad-sd:4 bad-design:3 bad-key:1; do
    expect_rejected "report --experiments ${f%%:*}.csv" "wrote" report "$DESIGNS/huang2023.yaml" --experiments "$EXP/${f%%:*}.csv" \
        --no-validation --no-renders -o "$TMP/bad/x.html"
    expect_err "report --experiments ${f%%:*}.csv: the file and line" "${f%%:*}.csv:${f##*:}:"
done
if [ ! -e "$TMP/bad/x.html" ]; then ok "bad experiments files: no page written"; else bad "a page was written for a bad experiments file"; fi
run report --help
expect_out "report --help lists --experiments" "--experiments FILE"

# ---- the study's optimum: active bounds and sensitivities (issue 16) ---------------------------
pycheck "report: the study's active bounds with their slopes and the largest elasticities, as summary.json says" \
    "$OUT" "$TMP/study/summary.json" <<'PY'
import html, json, math, re, sys
text = html.unescape(open(sys.argv[1]).read()).replace("\xa0", " ")
s = json.load(open(sys.argv[2]))
sec = text[text.index('At the optimum: active bounds and sensitivities'):text.index('id="parts"')]
assert len(s["active"]) == 2, s["active"]
for a in s["active"]:
    assert a["advice"] in sec, a["advice"]
    m = a["multiplier"]  # as the page writes it: 4 significant digits, fixed notation
    shown = "%.*f" % (max(0, 3 - math.floor(math.log10(abs(m)))), m)
    assert shown in sec, (shown, m)
top = max((p for p in s["sensitivities"]["parameters"] if p["kind"] != "variable" and p["elasticity"] is not None),
          key=lambda p: abs(p["elasticity"]))
want = "10 %% more %s changes %s by" % (top["name"], s["objective_quantity"])
assert want in re.sub("<[^>]+>", "", sec), want
assert sec.count("<tr>") >= len(s["sensitivities"]["parameters"]), sec.count("<tr>")
PY

finish
