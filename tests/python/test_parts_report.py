"""export and report: every part the manifest lists is a binary STL whose
own header counts the triangles the manifest says (read here with struct,
not by the library); the report page is HTML naming both candidates with
the speed eval gives the second (the page's data-value, 10 significant
digits: 1e-9)."""
import os
import re
import struct

import sidewind


def test_export(tmp_path):
    d = sidewind.Design()
    # coarse meshes keep it cheap (the defaults take seconds)
    m = sidewind.export(d, tmp_path / "parts", tolerance_mm=0.2, angle_deg=30)  # binary STL (stlb)
    assert m["design"] == d.name and m["parts"]
    for p in m["parts"]:
        path = tmp_path / "parts" / p["file"]
        with open(path, "rb") as f:
            f.seek(80)
            (n,) = struct.unpack("<I", f.read(4))
        assert n == p["triangles"] and os.path.getsize(path) == 84 + 50 * n, p["file"]
        assert p["checks"]["closed"] and p["checks"]["manifold"]
    try:
        sidewind.export(d, tmp_path / "bad", format="obj-nope")
    except sidewind.SidewindError as e:
        assert e.status < 0 and "obj-nope" in e.message
    else:
        raise AssertionError("an unknown format was accepted")


def test_report(tmp_path):
    a = sidewind.Design()
    b = sidewind.Design(name="steep").set("anchor.slope_deg", 30)
    out = sidewind.report([a, b], tmp_path / "r.html", title="py report", date=0, n_phi=24, n_psi=8)
    html = open(out, encoding="utf-8").read()
    assert html.lstrip().lower().startswith("<!doctype html") and "py report" in html
    assert "huang2023" in html and "steep" in html
    speed = sidewind.eval(b, n_phi=24, n_psi=8).speed
    # the page keeps each number to 10 significant digits in data-value
    m = re.search(r'data-design="1" data-key="speed_mm_s" data-value="([^"]+)"', html)
    assert m and abs(float(m.group(1)) - speed) <= 1e-9 * speed, (m and m.group(1), speed)
