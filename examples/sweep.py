#!/usr/bin/env python3
"""Example (b): drive libsidewind.so from Python with ctypes (standard
library only): sweep the motor speed of the paper's robot in its 22.5 deg
hole and print a table.

The library runs the sweep as a study (a grid over one variable) into a
SQLite database; the values are read back through the library's reader.

    SIDEWIND_LIB=/usr/local/lib/libsidewind.so python3 examples/sweep.py [POINTS]

SIDEWIND_LIB names the shared library (default: libsidewind.so.0 on the
loader's path)."""
import ctypes
import math
import os
import sys
import tempfile

lib = ctypes.CDLL(os.environ.get("SIDEWIND_LIB", "libsidewind.so.0"))
lib.sw_errmsg.restype = ctypes.c_char_p
lib.sw_version.restype = ctypes.c_char_p
lib.sw_study_run_file.argtypes = [ctypes.POINTER(ctypes.c_long), ctypes.c_char_p, ctypes.c_char_p,
                                  ctypes.c_int, ctypes.c_int]
lib.sw_study_db_open.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_char_p]
lib.sw_study_db_free.argtypes = [ctypes.c_void_p]
lib.sw_study_db_case_count.argtypes = [ctypes.c_void_p]
lib.sw_study_db_case_count.restype = ctypes.c_long
lib.sw_study_db_value.argtypes = [ctypes.POINTER(ctypes.c_double), ctypes.c_char_p, ctypes.c_size_t,
                                  ctypes.c_void_p, ctypes.c_long, ctypes.c_int, ctypes.c_char_p]


def check(status, what):
    if status != 0:
        sys.exit(f"sweep.py: {what}: {lib.sw_errmsg().decode()}")


def main():
    points = int(sys.argv[1]) if len(sys.argv) > 1 else 11
    with tempfile.TemporaryDirectory() as tmp:
        study = os.path.join(tmp, "sweep.yaml")
        db = os.path.join(tmp, "sweep.db")
        with open(study, "w") as f:  # the embedded design (no design: key), 22.5 deg hole
            f.write("name: python-sweep\n"
                    "set: {anchor.slope_deg: 22.5}\n"
                    "objective: maximize speed\n"
                    "variables:\n  motor.speed_rps: {min: 0.5, max: 3}\n"
                    f"cases:\n  - grid: {points}\n")
        done = ctypes.c_long()
        check(lib.sw_study_run_file(ctypes.byref(done), study.encode(), db.encode(), 0, 0), "study")
        handle = ctypes.c_void_p()
        check(lib.sw_study_db_open(ctypes.byref(handle), db.encode()), "open")
        print(f"# sidewind {lib.sw_version().decode()}: paper robot, 22.5 deg hole, glass beads; {done.value} cases")
        print(f"{'rps':>6} {'status':<8} {'speed_mm_s':>14} {'heading_deg':>12} {'cost_of_transport':>18}")
        status = ctypes.create_string_buffer(32)

        def value(case, column):
            v = ctypes.c_double()
            check(lib.sw_study_db_value(ctypes.byref(v), status, 32, handle, case, 0, column.encode()), column)
            return v.value

        for case in range(lib.sw_study_db_case_count(handle)):
            rps = value(case, "motor.speed_rps")
            speed, heading, cot = value(case, "speed_mm_s"), value(case, "heading_deg"), value(case, "cost_of_transport")
            fmt = lambda x: "nan" if math.isnan(x) else f"{x:.10g}"
            print(f"{rps:6.3f} {status.value.decode():<8} {fmt(speed):>14} {fmt(heading):>12} {fmt(cot):>18}")
        lib.sw_study_db_free(handle)


if __name__ == "__main__":
    main()
