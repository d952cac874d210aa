"""The ctypes mirrors in sidewind/_ffi.py against the C compiler: a program
built against the staged headers prints sizeof and every field's offsetof
of each mirrored struct (and the sizes behind the opaque buffers), and each
must equal what ctypes computes.  A struct changed in a header fails here
before it corrupts memory in a script."""
import ctypes
import os
import shutil
import subprocess

import pytest

from sidewind import _ffi
from conftest import clean_env

MIRRORS = {"sw_design": _ffi.Design, "sw_terrain": _ffi.Terrain, "sw_model_options": _ffi.ModelOptions,
           "sw_steady_result": _ffi.SteadyResult, "sw_mesh": _ffi.Mesh, "sw_rigid_motion": _ffi.RigidMotion,
           "sw_body_force": _ffi.BodyForce, "sw_mesh_force_options": _ffi.MeshForceOptions,
           "sw_sweep_axis": _ffi.SweepAxis, "sw_sweep_case": _ffi.SweepCase,
           "sw_sweep_options": _ffi.SweepOptions, "sw_parts_options": _ffi.PartsOptions,
           "sw_report_options": _ffi.ReportOptions, "sw_opt_quantity_info": _ffi.OptQuantityInfo,
           "sw_key_info": _ffi.KeyInfo, "sw_study_best": _ffi.StudyBest, "sw_study_summary": _ffi.StudySummary}
C_NAMES = {"lambda_": "lambda"}


def test_struct_layout(tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc")
    if not cc:
        pytest.skip("no C compiler")
    lines, want = [], []
    for cname, py in MIRRORS.items():
        lines.append(f'printf("{cname} %zu\\n", sizeof({cname}));')
        want.append(f"{cname} {ctypes.sizeof(py)}")
        for f, *_ in py._fields_:
            lines.append(f'printf("{cname}.{f} %zu\\n", offsetof({cname}, {C_NAMES.get(f, f)}));')
            want.append(f"{cname}.{f} {getattr(py, f).offset}")
    lines.append('printf("problem %%d\\n", sizeof(sw_problem) <= %d);' % _ffi.PROBLEM_BYTES)
    lines.append('printf("base %zu\\n", offsetof(sw_problem, base));')
    lines.append('printf("export %%d\\n", sizeof(sw_export_result) <= %d);' % _ffi.EXPORT_RESULT_BYTES)
    want += ["problem 1", f"base {_ffi.PROBLEM_BASE_OFFSET}", "export 1"]
    src = tmp_path / "layout.c"
    src.write_text("#include <stddef.h>\n#include <stdio.h>\n#include <sidewind/sidewind.h>\n"
                   "int main(void)\n{\n" + "\n".join(lines) + "\nreturn 0;\n}\n")
    inc = os.path.join(os.environ["SW_STAGE"], "include")
    subprocess.run([cc, "-std=c17", "-I", inc, str(src), "-o", str(tmp_path / "layout")], check=True,
                   env=clean_env())
    got = subprocess.run([str(tmp_path / "layout")], check=True, capture_output=True, text=True,
                         env=clean_env()).stdout.split("\n")[:-1]
    assert got == want
    assert len(want) > 150
