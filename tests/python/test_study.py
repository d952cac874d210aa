"""study and optimize on small study files: each case read back as numpy
arrays equals eval of the same design (the same solver, bits); the
optimizer's best design, evaluated again, gives the objective its summary
reports and is at least as fast as every grid point it saw."""
import json

import numpy as np
import pytest

import sidewind
from conftest import close

STUDY = """name: py-test
set: {anchor.slope_deg: 22.5}
objective: maximize speed
model: {n_phi: 24, n_psi: 8}
variables:
  motor.speed_rps: {min: 0.5, max: 3}
cases:
  - grid: 4
"""


def test_study_arrays_match_eval(sw, tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(STUDY)
    with sidewind.study(f, tmp_path / "s.db", jobs=1) as db:
        assert db.name == "py-test" and len(db) == 4 and db.done == 4
        assert db.variables == ["motor.speed_rps"] and db.terrains == ["glass-beads-1mm"]
        a = db.arrays()
        rows = db.records()
        s = db.summary()
    np.testing.assert_allclose(a["motor.speed_rps"], np.linspace(0.5, 3, 4), rtol=1e-15, atol=0)  # the grid's own rounding
    assert list(a["status"]) == ["ok"] * 4 and list(a["kind"]) == ["grid"] * 4
    d = sidewind.Design().set("anchor.slope_deg", 22.5).set("motor.speed_rps", a["motor.speed_rps"][2])
    assert a["speed_mm_s"][2] == sidewind.eval(d, n_phi=24, n_psi=8).speed
    assert np.array_equal(a["objective"], a["speed_mm_s"])  # one terrain, maximize speed
    assert rows[3]["speed_mm_s"] == a["speed_mm_s"][3] and rows[3]["status"] == "ok"
    assert s["objective"]["id"] == int(np.argmax(a["speed_mm_s"]))
    # the CLI reads the same database
    assert "4 of 4 cases done" in sw("study", "info", tmp_path / "s.db")
    with pytest.raises(sidewind.SidewindError) as e:  # it exists: not without resume
        sidewind.study(f, tmp_path / "s.db")
    assert e.value.status == -1 and "--db" not in e.value.message
    sidewind.study(f, tmp_path / "s.db", resume=True).close()


def test_optimize(tmp_path):
    f = tmp_path / "o.yaml"
    f.write_text(STUDY.replace("cases:\n  - grid: 4\n", "stop: {max_evaluations: 20}\nsensitivities: false\n"))
    r = sidewind.optimize(f, tmp_path / "out")
    assert r.feasible and (tmp_path / "out" / "history.csv").exists()
    assert json.loads((tmp_path / "out" / "summary.json").read_text()) == r.summary
    best = r.best["motor.speed_rps"]
    again = sidewind.eval(r.best, n_phi=24, n_psi=8).speed
    assert close(again, r.summary["best_objective"], 1e-9), (again, r.summary["best_objective"])
    grid = sidewind.sweep(r.best, {"motor.speed_rps": np.linspace(0.5, 3, 4)}, n_phi=24, n_psi=8,
                          quantities=["speed_mm_s"])
    assert again >= np.nanmax(grid["speed_mm_s"]) - 1e-9 and best == r.summary["best"]["motor.speed_rps"]
