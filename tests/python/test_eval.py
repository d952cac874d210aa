"""Design, Terrain and eval against `sidewind eval --json` of the same design
(eval's JSON rounds to 10 significant digits: relative tolerance 1e-9) and
against the closed-form wave bound of SPEC §1."""
import math

import numpy as np
import pytest

import sidewind
from conftest import close


def test_eval_matches_cli(sw):
    d = sidewind.Design().set("anchor.slope_deg", 22.5).set("motor.speed_rps", 1.5)
    r = sidewind.eval(d)
    e = sw.json("eval", "--slope", 22.5, "--rps", 1.5)
    assert r.status == "ok" and r.message == ""
    compared = 0
    for k, v in e.items():
        if isinstance(v, bool):
            assert r[k] == float(v), k
        elif isinstance(v, (int, float)):
            assert close(r[k], v, 1e-9), (k, r[k], v)
        elif v is None:  # not applicable (no motor torque line)
            assert math.isnan(r[k]), k
        else:
            continue
        compared += 1
    assert compared >= 25, compared


def test_wave_bound_closed_form():
    d = sidewind.Design().set("anchor.slope_deg", 30).set("motor.speed_rps", 2)
    r = sidewind.eval(d)
    L, n = d["rod.length_mm"], d["rod.coils"]
    alpha, theta = math.radians(d["rod.helix_angle_deg"]), math.radians(30)
    bound = L * 2 * math.pi * 2 * math.cos(theta) * math.cos(alpha) / (2 * math.pi * n)
    # the same formula in other floating-point order: a few ulps
    assert close(r["wave_speed_bound_mm_s"], bound, 1e-12)
    assert 0 < r.speed <= bound


def test_design_file_round_trip(sw, tmp_path):
    d = sidewind.Design(anchor__slope_holes_deg=[0, 10, 20, 30], anchor__slope_deg=20, name="py-robot")
    d["motor.speed_rps"] = 2.25
    assert d.name == "py-robot" and d["anchor.slope_deg"] == 20 and d.get("motor.speed_rps") == 2.25
    path = tmp_path / "d.yaml"
    d.save(path)
    back = sidewind.Design.load(path)
    assert back.to_yaml() == d.to_yaml()
    assert sidewind.Design.from_yaml(path.read_text()).to_yaml() == d.to_yaml()
    e = sw.json("eval", path)  # the CLI reads the written file: the same speed
    assert close(sidewind.eval(back).speed, e["speed_mm_s"], 1e-9)
    assert e["design"] == "py-robot"
    assert set(sidewind.Design.keys()) >= {"rod.coils", "anchor.slope_deg", "mass_g", "name"}


def test_terrain(sw):
    names = sidewind.Terrain.presets()
    assert "glass-beads-1mm" in names and len(names) >= 2
    other = [n for n in names if n != "glass-beads-1mm"][0]
    t = sidewind.Terrain(other)
    assert t.name == other and "name:" in t.to_yaml()
    r = sidewind.eval(sidewind.Design(), t)
    assert close(r.speed, sw.json("eval", "--terrain", other)["speed_mm_s"], 1e-9)


def test_errors_carry_status_and_message():
    with pytest.raises(sidewind.SidewindError) as e:
        sidewind.Design().set("anchor.slope", 10)
    assert e.value.status == -4 and "anchor.slope" in e.value.message and "did you mean" in e.value.message
    with pytest.raises(sidewind.SidewindError) as e:
        sidewind.Design().set("rod.coils", -3)
    assert e.value.status == -5 and "rod.coils" in e.value.message
    with pytest.raises(sidewind.SidewindError) as e:
        sidewind.Design("/nonexistent/design.yaml")
    assert e.value.status == -3
    with pytest.raises(sidewind.SidewindError) as e:
        sidewind.Terrain("no-such-terrain")
    assert e.value.status < 0
    # a whole-design check: the helix no longer fits inside the shells
    with pytest.raises(sidewind.SidewindError) as e:
        sidewind.eval(sidewind.Design().set("shell.outer_diameter_mm", 12))
    assert e.value.status == -5


def test_sweep_matches_eval():
    d = sidewind.Design().set("anchor.slope_deg", 22.5)
    even = np.linspace(0.5, 3.0, 6)
    s = sidewind.sweep(d, {"motor.speed_rps": even}, jobs=2)
    assert s["speed_mm_s"].shape == (6,) and list(s.status) == ["ok"] * 6
    for i in (0, 2, 5):  # the library's grid start + i step: the value eval is given
        x = s["motor_rps"][i]
        assert close(x, even[i], 1e-15)
        v = sidewind.eval(d.copy().set("motor.speed_rps", x)).speed
        # the first case of the sweep is solved cold: the same bits as eval; the
        # others start from the case before (docs/model.md "Warm starts"): the
        # same state to both solves' polish, 2e-11 measured (test_solve_path),
        # while a step of the grid moves the speed by ~10 %
        if i == 0:
            assert s["speed_mm_s"][i] == v
        else:
            assert close(s["speed_mm_s"][i], v, 1e-9)
    uneven = np.array([0.5, 0.6, 2.0])  # solved point by point
    u = sidewind.sweep(d, {"motor.speed_rps": uneven})
    assert u["speed_mm_s"][2] == sidewind.eval(d.copy().set("motor.speed_rps", 2.0)).speed
    two = sidewind.sweep(d, {"anchor.slope_deg": [15, 30], "motor.speed_rps": [1, 2, 3]}, quantities=["speed_mm_s"])
    assert two["speed_mm_s"].shape == (2, 3)
    # a row's third case, warm-started from its second (as above)
    assert close(two["speed_mm_s"][1, 2],
                 sidewind.eval(d.copy().set("anchor.slope_deg", 30).set("motor.speed_rps", 3)).speed, 1e-9)
    # a key's range refused at one point is data, not an exception
    # (a shell too narrow for the helix: invalid design)
    bad = sidewind.sweep(d, {"shell.outer_diameter_mm": [d["shell.outer_diameter_mm"], 12]}, quantities=["speed_mm_s"])
    assert bad.status[1] == "invalid" and math.isnan(bad["speed_mm_s"][1]) and bad.status[0] == "ok"
