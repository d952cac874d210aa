#!/usr/bin/env python3
"""Example (b): drive libsidewind from Python with the sidewind package
(python/, docs/python.md): sweep the motor speed of the paper's robot in
its 22.5 deg hole and print a table.

The library runs the sweep as a study (a grid over one variable) into a
SQLite database; the cases are read back as numpy arrays.

    python3 -m venv --system-site-packages .venv && .venv/bin/pip install ./python
    .venv/bin/python examples/sweep.py [POINTS]

The package finds libsidewind by itself (SIDEWIND_LIB overrides)."""
import math
import os
import sys
import tempfile

import sidewind


def main():
    points = int(sys.argv[1]) if len(sys.argv) > 1 else 11
    with tempfile.TemporaryDirectory() as tmp:
        study = os.path.join(tmp, "sweep.yaml")
        with open(study, "w") as f:  # the embedded design (no design: key), 22.5 deg hole
            f.write("name: python-sweep\n"
                    "set: {anchor.slope_deg: 22.5}\n"
                    "objective: maximize speed\n"
                    "variables:\n  motor.speed_rps: {min: 0.5, max: 3}\n"
                    f"cases:\n  - grid: {points}\n")
        try:
            with sidewind.study(study, os.path.join(tmp, "sweep.db")) as db:
                cases = db.arrays()
                done = db.done
        except sidewind.SidewindError as e:
            sys.exit(f"sweep.py: {e.message}")
    print(f"# sidewind {sidewind.library_version()}: paper robot, 22.5 deg hole, glass beads; {done} cases")
    print(f"{'rps':>6} {'status':<8} {'speed_mm_s':>14} {'heading_deg':>12} {'cost_of_transport':>18}")
    fmt = lambda x: "nan" if math.isnan(x) else f"{x:.10g}"
    for rps, status, speed, heading, cot in zip(cases["motor.speed_rps"], cases["status"], cases["speed_mm_s"],
                                                cases["heading_deg"], cases["cost_of_transport"]):
        print(f"{rps:6.3f} {status:<8} {fmt(speed):>14} {fmt(heading):>12} {fmt(cot):>18}")


if __name__ == "__main__":
    main()
