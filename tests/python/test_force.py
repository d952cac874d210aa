"""force on a mesh: an array of triangles and the same mesh as an STL file
against `sidewind force --json` (10 significant digits: 1e-9), and the
mirror symmetry of a cube: moving along -x pushes back as +x does."""
import struct

import numpy as np

import sidewind
from conftest import close


def cube(centre, h):
    """The 12 triangles of a cube of half-size h (mm), outward winding."""
    v = np.array([[x, y, z] for x in (-h, h) for y in (-h, h) for z in (-h, h)], dtype=float) + centre
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return np.array([t for a, b, c, d in faces for t in ((v[a], v[b], v[c]), (v[a], v[c], v[d]))])


def write_stl(path, tris):
    with open(path, "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<12fH", 0, 0, 0, *t.ravel(), 0))


def test_force_matches_cli(sw, tmp_path):
    tris = cube(np.array([0.0, 0.0, -4.0]), 5.0)  # half buried
    stl = tmp_path / "cube.stl"
    write_stl(stl, tris)
    a = sidewind.force(tris, velocity=(3, 0, -1))
    b = sidewind.force(stl, velocity=(3, 0, -1))
    e = sw.json("force", stl, "--velocity", "3,0,-1")
    assert a.elements_total == b.elements_total == e["elements_total"] == 12
    for i in range(3):
        assert abs(b.force[i] - e["force_N"][i]) <= 1e-9 * abs(e["force_N"][i]) + 1e-15
        # the float32 STL holds these half-integers exactly: the array gives the same bits
        assert a.force[i] == b.force[i]
    assert close(b.power, e["power_W"], 1e-9)
    assert b.force[2] > 0 and b.force[0] < 0  # lifted while sinking, resisted while moving +x


def test_force_mirror_symmetry():
    tris = cube(np.array([0.0, 0.0, -4.0]), 5.0)
    plus = sidewind.force(tris, velocity=(2, 0, -1))
    minus = sidewind.force(tris, velocity=(-2, 0, -1))
    # the cube is symmetric under x -> -x: Fx flips, Fz and the power stay (to rounding)
    assert abs(plus.force[0] + minus.force[0]) <= 1e-12 * abs(plus.force[0])
    assert abs(plus.force[2] - minus.force[2]) <= 1e-12 * abs(plus.force[2])
    assert abs(plus.power - minus.power) <= 1e-12 * abs(plus.power)
